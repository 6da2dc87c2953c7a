"""Throughput of the batch RK4 simulator against scalar compiled C and scipy, in one run.

Usage::

    gcc -O2 -march=native -o /tmp/limit ../shared/bench/limit_rk4.c -lm   # optional
    python benchmarks/bench_montecarlo.py [/tmp/limit]      # or PTSMC_LIMIT_BIN=/tmp/limit

Prints, for the proposed law on the Table 2 plant (masses and lengths scaled 1.0 .. 1.1 across
the rows, as the C reference does), 5 s at dt = 1 ms:

* the batch simulator's throughput in RK4 trajectory-steps per second at N = 10,000 rows with
  1 and 2 worker threads (best of ``--repeat`` runs; the kernel call of ``simulate``, metrics
  accumulated, nothing recorded);
* scipy ``solve_ivp`` (RK45, rtol 1e-6) on a few trajectories, in equivalent 1 ms steps per second;
* the C reference's throughput and the ratios, when the binary is given;
* the compile time of the kernel in a fresh cache, and the time to load it from the cache;
* the time to re-simulate the four compared controllers x 5 s (the gain-slider function);
* with ``--memory``, the peak memory of ``monte_carlo`` at 10,000 samples x 1 controller.

Wall-clock numbers depend on what else runs on the machine: run it on an idle one. The table goes
to the ``bench_montecarlo.py`` section of ``benchmarks/RESULTS.md`` (``--no-write``: printed only).
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import textwrap
import time

import numba
from results import Section, add_write_option

from ptsmc.analysis.robustness.sweep import compare_controllers
from ptsmc.problem.controllers import COMPARED
from ptsmc.problem.dataset import load_dataset
from ptsmc.simulation.rows import Row
from ptsmc.simulation.simulate import simulate, simulate_reference

DATA = load_dataset()

DURATION = 5.0
DT = 1e-3


def rows(n: int) -> list[Row]:
    """n proposed-law rows, plant masses and lengths scaled 1.0 .. 1.1 (as limit_rk4.c)."""
    nominal = DATA.plant
    c = DATA.controllers["proposed"]
    sc = DATA.scenarios["nominal"]
    return [Row(nominal.perturbed(1 + 0.1 * j / n, 1 + 0.1 * j / n), c, sc) for j in range(n)]


def batch_throughput(n: int, workers: int, repeat: int) -> float:
    """Best RK4 trajectory-steps/s of ``simulate`` on n rows with ``workers`` threads."""
    rs = rows(n)
    simulate(rs[:2], record_every=0)  # compile or load the kernel
    steps = n * round(DURATION / DT)
    best = 0.0
    for _ in range(repeat):
        t0 = time.perf_counter()
        simulate(rs, dt=DT, record_every=0, workers=workers, check_step=False)
        best = max(best, steps / (time.perf_counter() - t0))
    return best


def scipy_throughput(n: int = 3) -> float:
    """solve_ivp (RK45, rtol 1e-6, scipy's default atol) in equivalent 1 ms steps per second."""
    rs = rows(n)
    t0 = time.perf_counter()
    for r in rs:
        sol = simulate_reference(r, rtol=1e-6, atol=1e-6, method="RK45")
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed: {sol.message}")
    return n * round(DURATION / DT) / (time.perf_counter() - t0)


def c_throughput(binary: str, n: int = 2000) -> float:
    out = subprocess.run([binary, str(n)], capture_output=True, text=True, check=True).stdout
    m = re.search(r"([0-9.eE+]+) trajectory-steps/s", out)
    if not m:
        raise RuntimeError(f"cannot read the throughput from {binary}: {out!r}")
    return float(m.group(1))


_COMPILE_SNIPPET = textwrap.dedent("""
    import time
    t0 = time.perf_counter()
    from ptsmc.problem.dataset import load_dataset
    from ptsmc.simulation.simulate import Row, simulate
    ds = load_dataset()
    row = Row(ds.plant, ds.controllers["proposed"], ds.scenarios["nominal"])
    t1 = time.perf_counter()
    simulate([row], record_every=0)
    t2 = time.perf_counter()
    simulate([row], record_every=0)
    t3 = time.perf_counter()
    print(t2 - t1 - (t3 - t2))
""")


def compile_times() -> tuple[float, float]:
    """(first call in a fresh numba cache, first call loading that cache) [s], in subprocesses."""
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        run = [sys.executable, "-c", _COMPILE_SNIPPET]
        fresh = float(subprocess.run(run, env=env, capture_output=True, text=True,
                                     check=True).stdout.split()[-1])
        cached = float(subprocess.run(run, env=env, capture_output=True, text=True,
                                      check=True).stdout.split()[-1])
    return fresh, cached


_MEMORY_SNIPPET = textwrap.dedent("""
    import resource, time, tracemalloc
    from ptsmc.analysis.robustness.montecarlo import monte_carlo
    from ptsmc.problem.dataset import load_dataset
    ds = load_dataset()
    monte_carlo(2, seed=0, data=ds, controllers=["proposed"])   # kernel loaded, imports done
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    tracemalloc.start()
    t0 = time.perf_counter()
    res = monte_carlo({n}, seed=0, data=ds, controllers=["proposed"], scenario="{scenario}",
                      progress=False)
    el = time.perf_counter() - t0
    cur, peak = tracemalloc.get_traced_memory()
    rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(peak / 2**20, rss0 / 1024, rss1 / 1024, el, int(res.failed.sum()))
""")


def memory(n: int, scenario: str) -> tuple[float, float, float, float, int]:
    """(tracemalloc peak, RSS before, peak RSS after [MiB], wall [s], failed) of monte_carlo."""
    out = subprocess.run([sys.executable, "-c", _MEMORY_SNIPPET.format(n=n, scenario=scenario)],
                         capture_output=True, text=True, check=True).stdout.split()
    return float(out[0]), float(out[1]), float(out[2]), float(out[3]), int(out[4])


def resimulate_time(repeat: int = 5) -> float:
    compare_controllers("noise", data=DATA)
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        compare_controllers("noise", data=DATA, proposed={"kp": (6.0, 6.0), "h": (50.0, 50.0)})
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("limit", nargs="?", default=os.environ.get("PTSMC_LIMIT_BIN"),
                    help="compiled limit_rk4.c binary (or env PTSMC_LIMIT_BIN)")
    ap.add_argument("--rows", type=int, default=10_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--memory", action="store_true", help="also measure monte_carlo's peak memory")
    add_write_option(ap)
    args = ap.parse_args(argv)
    sec = Section("bench_montecarlo.py", "the batch simulator against scalar compiled C and scipy",
                  argv if argv is not None else sys.argv[1:])
    body = []

    steps = round(DURATION / DT)
    print(f"closed loop: proposed law, Table 2 plant scaled 1.0..1.1, {DURATION:g} s, RK4 dt = {DT:g} s"
          f" ({steps} steps per trajectory); numba {numba.__version__}, "
          f"{numba.config.NUMBA_NUM_THREADS} threads available")
    fresh, cached = compile_times()
    print(f"kernel compile, fresh cache : {fresh:6.2f} s   (load from cache: {cached:.2f} s)")
    body += [["kernel compile, fresh numba cache", f"{fresh:.2f} s"],
             ["kernel load from the cache", f"{cached:.2f} s"]]
    thr = {}
    for w in (1, 2):
        if w > numba.config.NUMBA_NUM_THREADS:
            continue
        thr[w] = batch_throughput(args.rows, w, args.repeat)
        print(f"batch simulator, N = {args.rows}, workers = {w}: {thr[w]:.3g} trajectory-steps/s"
              f" ({w} thread(s) over the compiled blocks, which release the GIL)")
        body.append([f"batch simulator, N = {args.rows:,}, {w} worker(s)",
                     f"{thr[w]:.3g} trajectory-steps/s"])
    sp = scipy_throughput()
    print(f"scipy solve_ivp RK45 rtol 1e-6 (3 trajectories): {sp:.3g} equivalent 1 ms steps/s "
          f"({sp * DT:.1f} simulated s per wall s)")
    body.append(["scipy solve_ivp RK45 rtol 1e-6 (3 trajectories)",
                 f"{sp:.3g} equivalent 1 ms steps/s ({sp * DT:.1f} simulated s per s)"])
    ref = None
    if args.limit:
        ref = c_throughput(args.limit)
        print(f"compiled C reference ({args.limit} 2000, one core): {ref:.3g} trajectory-steps/s")
        body.append(["limit_rk4.c (scalar C, one core, 2,000 rows)", f"{ref:.3g} trajectory-steps/s"])
    print("ratios:")
    for w, v in thr.items():
        line = f"  batch workers={w} / solve_ivp = {v / sp:8.0f}x"
        if ref:
            line += f"   batch workers={w} / C one core = {v / ref:.2f}x"
        print(line)
        body.append([f"batch, {w} worker(s) / solve_ivp", f"{v / sp:.0f}x"])
        if ref:
            body.append([f"batch, {w} worker(s) / C one core", f"{v / ref:.2f}x"])
    if ref:
        print(f"  solve_ivp / C one core = {sp / ref:.2e}")
    resim = resimulate_time()
    print(f"re-simulate {len(COMPARED)} controllers x {DURATION:g} s (noise scenario, recorded every "
          f"5 ms): {resim * 1e3:.1f} ms")
    body.append([f"re-simulate {len(COMPARED)} controllers x {DURATION:g} s (noise, compare_controllers)",
                 f"{resim * 1e3:.1f} ms"])
    if args.memory:
        for sc in ("nominal", "noise"):
            peak, rss0, rss1, el, nf = memory(10_000, sc)
            print(f"monte_carlo 10,000 samples x 1 controller x 5 s, {sc}: tracemalloc peak "
                  f"{peak:.1f} MiB, max RSS {rss0:.0f} -> {rss1:.0f} MiB, {el:.2f} s, {nf} failed")
            body.append([f"monte_carlo 10,000 samples x 1 controller x 5 s, {sc}: memory",
                         f"tracemalloc peak {peak:.1f} MiB, max RSS {rss0:.0f} -> {rss1:.0f} MiB"])
    sec.text(f"The proposed law on the Table 2 arm scaled 1.0..1.1 across the rows, {DURATION:g} s at "
             f"RK4 dt = {DT:g} s; best of {args.repeat}.")
    sec.table(["measurement", "result"], body)
    sec.write(args.write)
    return 0


if __name__ == "__main__":
    sys.exit(main())
