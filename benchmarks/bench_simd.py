"""ptsmc's batch kernel and the Monte Carlo command against the SIMD C limit, in one run.

Usage::

    gcc -O3 -march=native -ffast-math -fopenmp -o /tmp/limit_simd ../shared/bench/limit_simd.c -lm
    gcc -O3 -march=native -ffast-math -fopenmp -o /tmp/limit_simd_ctc benchmarks/limit_simd_ctc.c -lm
    gcc -O2 -march=native -o /tmp/limit ../shared/bench/limit_rk4.c -lm
    python benchmarks/bench_simd.py [--simd /tmp/limit_simd] [--rk4 /tmp/limit] [--rows 10000 50000]
                                    [--laws 10000 [--simd-ctc /tmp/limit_simd_ctc]]

Closed loop of the C references: proposed law, Table 2 plant with masses and lengths scaled
1.0 .. 1.1 across the rows, 5 s, RK4 dt = 1 ms. For each N the C reference (one OpenMP thread)
and ptsmc run back to back, ``--repeat`` times alternately, and the best of each is kept, so a load
change on the shared machine hits both; the printed ratios are ptsmc / C. Measured:

* kernel: ``simulate(rows, record_every=0, check_step=False, workers=w)`` (metrics accumulated,
  nothing recorded; the C reference computes no metrics);
* montecarlo: ``monte_carlo(N, data=..., controllers=["proposed"], workers=w)``, the command's work:
  drawing N perturbed arms (spread 10 %), the step check, the lane tables, the kernel, the result
  table (its arms differ from the C reference's scaling; the per-row work is the same law).
  ``benchmarks/profile_montecarlo.py`` tables where its time goes.

``--laws N`` tables one worker for every compared law in every scenario against ``limit_simd``
(the proposed law in C). CTC and SMC evaluate the nominal model (eq. 66, a second sin/cos) at every
stage on top of the arm's, work that C reference does not do; ``limit_simd_ctc`` (this folder, the
same batch layout with the computed-torque law, its law at the measured state so that it cannot
share the arm's sin/cos) is the C limit for the CTC rows, and the table's last line compares them.

Run it on an idle machine: ``uptime`` is printed first. The tables go to the ``bench_simd.py``
section of ``benchmarks/RESULTS.md`` (``--no-write``: printed only).
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import time

import numba
from results import Section, add_write_option

DURATION = 5.0
DT = 1e-3
STEPS = round(DURATION / DT)


def rows(n: int):
    from ptsmc.problem.dataset import load_dataset
    from ptsmc.simulation.rows import Row

    ds = load_dataset()
    nominal = ds.plant
    c = ds.controllers["proposed"]
    sc = ds.scenarios["nominal"]
    return [Row(nominal.perturbed(1 + 0.1 * j / n, 1 + 0.1 * j / n), c, sc) for j in range(n)]


def law_rows(n: int, law: str, scenario: str):
    """``rows(n)`` with another law and scenario (the same scaled arms)."""
    from ptsmc.problem.dataset import load_dataset
    from ptsmc.simulation.rows import Row

    ds = load_dataset()
    c = ds.controllers[law]
    sc = ds.scenarios[scenario]
    return [Row(ds.plant.perturbed(1 + 0.1 * j / n, 1 + 0.1 * j / n), c, sc) for j in range(n)]


def c_rate(binary: str, n: int) -> float:
    out = subprocess.run([binary, str(n)], capture_output=True, text=True, check=True,
                         env={**os.environ, "OMP_NUM_THREADS": "1"}).stdout
    m = re.search(r"([0-9.eE+]+) trajectory-steps/s", out)
    if not m:
        raise RuntimeError(f"cannot read the throughput from {binary}: {out!r}")
    return float(m.group(1))


def kernel_rate(rs, workers: int) -> float:
    from ptsmc.simulation.simulate import simulate

    t0 = time.perf_counter()
    simulate(rs, dt=DT, record_every=0, workers=workers, check_step=False)
    return len(rs) * STEPS / (time.perf_counter() - t0)


def montecarlo_rate(n: int, workers: int) -> float:
    from ptsmc.analysis.robustness.montecarlo import monte_carlo
    from ptsmc.problem.dataset import load_dataset

    ds = load_dataset()
    t0 = time.perf_counter()
    monte_carlo(n, seed=0, data=ds, controllers=["proposed"], workers=workers, progress=False)
    return n * STEPS / (time.perf_counter() - t0)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--simd", default="/tmp/limit_simd", help="limit_simd.c binary")
    ap.add_argument("--rk4", default="/tmp/limit", help="limit_rk4.c binary (scalar C, one core)")
    ap.add_argument("--rows", type=int, nargs="+", default=[10_000, 50_000])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--laws", type=int, default=0, metavar="N",
                    help="also table one worker per (law, scenario) on N rows (0: no table)")
    ap.add_argument("--simd-ctc", default="/tmp/limit_simd_ctc",
                    help="limit_simd_ctc.c binary (the CTC rows' C limit, with --laws)")
    add_write_option(ap)
    args = ap.parse_args(argv)
    sec = Section("bench_simd.py", "the batch kernel and monte_carlo against the SIMD C limit",
                  argv if argv is not None else sys.argv[1:])
    print("uptime:", subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip())
    print(f"numba {numba.__version__}, {numba.config.NUMBA_NUM_THREADS} threads; "
          f"{STEPS} RK4 steps per trajectory")
    from ptsmc.analysis.robustness.montecarlo import monte_carlo
    from ptsmc.simulation.simulate import simulate

    simulate(rows(2), record_every=0)                      # compile or load the kernel
    from ptsmc.problem.dataset import load_dataset

    monte_carlo(2, seed=0, data=load_dataset(), controllers=["proposed"], progress=False)
    rk4 = c_rate(args.rk4, 1000) if os.path.exists(args.rk4) else None
    if rk4:
        print(f"limit_rk4 (scalar C, one core, 1000 rows): {rk4:.3g} trajectory-steps/s")
    sec.text(f"Closed loop of `limit_simd.c`: proposed law, Table 2 arm scaled 1.0..1.1 across rows, "
             f"RK4 dt = {DT * 1e3:g} ms, {DURATION:g} s; best of {args.repeat} repeats, the C reference "
             f"(one OpenMP thread) and ptsmc back to back; ratios are ptsmc / C. The C reference "
             f"accumulates no metrics; ptsmc accumulates all eight.")
    table = {}
    for n in args.rows:
        rs = rows(n)
        best: dict[str, float] = {}
        for _ in range(args.repeat):
            for key in ("simd", "kernel1", "kernel2", "mc1", "mc2"):
                w = int(key[-1]) if key != "simd" else 1
                if w > numba.config.NUMBA_NUM_THREADS:
                    continue
                rate = (c_rate(args.simd, n) if key == "simd" else kernel_rate(rs, w)
                        if key.startswith("kernel") else montecarlo_rate(n, w))
                best[key] = max(best.get(key, 0.0), rate)
        simd = best["simd"]
        print(f"\nN = {n:,}: limit_simd one thread {simd:.3g} trajectory-steps/s")
        for key, label in (("kernel1", "kernel, 1 worker"), ("kernel2", "kernel, 2 workers"),
                           ("mc1", "montecarlo, 1 worker"), ("mc2", "montecarlo, 2 workers")):
            if key in best:
                extra = f"   x limit_rk4 {best[key] / rk4:6.1f}" if rk4 else ""
                print(f"  {label:<22} {best[key]:9.3g}   x limit_simd {best[key] / simd:5.2f}{extra}")
                table.setdefault(label, {})[n] = f"{best[key]:.3g} ({best[key] / simd:.2f}x)"
        table.setdefault("limit_simd.c (gcc -O3 -march=native -ffast-math, 1 OpenMP thread)", {})[n] = \
            f"{simd:.3g}"
        if "kernel2" in best:
            print(f"  two workers / one: kernel {best['kernel2'] / best['kernel1']:.2f}, "
                  f"montecarlo {best['mc2'] / best['mc1']:.2f}")
    head = ["trajectory-steps/s (x limit_simd)", *(f"N = {n:,}" for n in args.rows)]
    body = [[label, *(cells.get(n, "") for n in args.rows)] for label, cells in
            sorted(table.items(), key=lambda kv: not kv[0].startswith("limit"))]
    if rk4:
        body.append(["limit_rk4.c (scalar C, gcc -O2, one core, 1,000 rows)", f"{rk4:.3g}",
                     *[""] * (len(args.rows) - 1)])
    sec.table(head, body)
    if args.laws:
        law_table(args, args.laws, sec)
    sec.write(args.write)
    return 0


def law_table(args, n: int, sec: Section) -> None:
    """One worker, every compared law in every scenario of the data (best of ``--repeat``)."""
    from ptsmc.problem.controllers import COMPARED
    from ptsmc.problem.dataset import load_dataset

    scenarios = list(load_dataset().scenarios)
    simd = max(c_rate(args.simd, n) for _ in range(args.repeat))
    print(f"\nOne worker, N = {n:,} (x limit_simd one thread, {simd:.3g}):")
    print(f"  {'':<10}" + "".join(f"{s:>20}" for s in scenarios))
    ctc = {}
    body = []
    for law in COMPARED:
        cells = []
        for sc in scenarios:
            rs = law_rows(n, law, sc)
            rate = max(kernel_rate(rs, 1) for _ in range(args.repeat))
            cells.append(f"{rate:9.3g} ({rate / simd:4.2f}x)")
            if law == "ctc":
                ctc[sc] = rate
        print(f"  {law:<10}" + "".join(f"{c:>20}" for c in cells))
        body.append([law, *(c.strip() for c in cells)])
    if os.path.exists(args.simd_ctc):
        c_ctc = max(c_rate(args.simd_ctc, n) for _ in range(args.repeat))
        print(f"\nCTC against limit_simd_ctc (the same law in C, one thread, {c_ctc:.3g}):")
        print(f"  {'ctc':<10}" + "".join(f"{ctc[sc]:9.3g} ({ctc[sc] / c_ctc:4.2f}x)".rjust(20)
                                         for sc in scenarios))
        body.append([f"ctc x limit_simd_ctc ({c_ctc:.3g})",
                     *(f"{ctc[sc] / c_ctc:.2f}x" for sc in scenarios)])
    sec.table(["law", *scenarios], body,
              caption=f"Every compared law in every scenario of the data, one worker, N = {n:,}, best of "
                      f"{args.repeat} (x limit_simd at {simd:.3g} trajectory-steps/s).")


if __name__ == "__main__":
    sys.exit(main())
