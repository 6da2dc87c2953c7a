"""The commands as a user runs them, whole processes, against the peers, in one run.

Usage::

    gcc -O3 -march=native -ffast-math -fopenmp -o /tmp/limit_simd ../shared/bench/limit_simd.c -lm
    gcc -O2 -march=native -o /tmp/limit ../shared/bench/limit_rk4.c -lm
    python -m pip install -r benchmarks/peers.txt      # JAX, MuJoCo + mjbatch (optional)
    python benchmarks/bench_command.py [--simd /tmp/limit_simd] [--rk4 /tmp/limit] [--rows 50000]

One table per goal, each measured back to back (best of ``--repeat``, alternating, so that a load
change on a shared machine hits all):

* montecarlo: ``python -m ptsmc montecarlo --samples N --controllers proposed --scenario nominal
  --csv FILE`` as a whole process with 1 and 2 workers against ``limit_simd.c`` (one and two
  OpenMP threads; the same closed loop, no metrics, no file) and the peers of ``peers.py``
  (scalar C, JAX jit+vmap, MuJoCo with mjbatch, scipy solve_ivp); its start-up (the same command
  with 50 samples); in one process, the rows in memory against the rows written to the CSV (the
  formatting runs beside the simulation); goals: one worker >= 0.75x limit_simd, two workers
  >= 1.7x one;
* output: the float text of a 50,000-row file (24 floats a row), Python's ``repr`` against the
  compiled formatter (the same bytes);
* start-up: ``python -m ptsmc --help``, two argument errors and a 0.2 s ``simulate`` (goals
  0.3 s, 0.3 s and 1 s, warm: the kernel in numba's cache);
* reproduce: ``python -m ptsmc reproduce --out DIR --quiet`` warm, whole process (goal 6 s), and
  with ``--no-figures``; every file the same bytes on every run.

Run it on an idle machine: ``uptime`` is printed first and the load average goes into the section
(at the start and at the end). The tables go to the ``bench_command.py`` section of
``benchmarks/RESULTS.md`` (``--no-write``: printed only).
"""

from __future__ import annotations

import argparse
import hashlib
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import peers
from results import Section, add_write_option

PY = [sys.executable, "-m", "ptsmc"]
#: rows of the scalar C reference run at the start and at the end: the machine's speed then
SPEED_ROWS = 1000


def wall(cmd, env=None) -> float:
    """Wall time [s] of one process (its output discarded; a failure raises)."""
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   env=env)
    return time.perf_counter() - t0


def wall_status(cmd, status: int) -> float:
    """Wall time [s] of a process that must exit with ``status``."""
    t0 = time.perf_counter()
    got = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode
    if got != status:
        raise RuntimeError(f"{' '.join(cmd)} exited {got}, expected {status}")
    return time.perf_counter() - t0


def digest(folder: Path) -> str:
    """One hash of every file under ``folder`` (names and bytes)."""
    h = hashlib.sha256()
    for p in sorted(folder.rglob("*")):
        if p.is_file():
            h.update(str(p.relative_to(folder)).encode() + b"\0" + p.read_bytes())
    return h.hexdigest()


def montecarlo_table(args, sec: Section, tmp: Path) -> None:
    n = args.rows
    steps = n * peers.STEPS
    mc = [*PY, "montecarlo", "--samples", str(n), "--seed", "0", "--controllers", "proposed",
          "--scenario", "nominal", "--quiet"]
    runs = {
        "simd1": lambda: peers.c_rate(args.simd, n, 1),
        "simd2": lambda: peers.c_rate(args.simd, n, 2),
        "mc1": lambda: steps / wall([*mc, "--workers", "1", "--csv", str(tmp / "w1.csv")]),
        "mc2": lambda: steps / wall([*mc, "--workers", "2", "--csv", str(tmp / "w2.csv")]),
        "start": lambda: 1 / wall([*PY, "montecarlo", "--samples", "50", "--seed", "0",
                                   "--controllers", "proposed", "--quiet", "--csv",
                                   str(tmp / "s.csv")]),
    }
    wall([*mc, "--workers", "1", "--csv", str(tmp / "warm.csv")])  # the kernel in the cache
    best: dict[str, float] = {}
    for _ in range(args.repeat):
        for key, run in runs.items():
            best[key] = max(best.get(key, 0.0), run())
    same = (tmp / "w1.csv").read_bytes() == (tmp / "w2.csv").read_bytes() == \
        (tmp / "warm.csv").read_bytes()
    inproc = in_process(n)
    rk4 = peers.c_rate(args.rk4, 2000)
    jax = peers.jax_rate(args.jax_rows)
    muj = peers.mujoco_rate(args.mujoco_rows, threads=2)
    sp = peers.scipy_rate()
    s1, s2 = best["simd1"], best["simd2"]
    start = 1 / best["start"]

    def cell(rate):
        return "not installed" if rate is None else f"{rate:.3g}"

    body = [
        ["limit_simd.c, 1 OpenMP thread (no metrics, no file)", cell(s1), "1.00x", ""],
        ["limit_simd.c, 2 OpenMP threads", cell(s2), f"{s2 / s1:.2f}x", f"{s2 / s1:.2f}x"],
        ["**ptsmc montecarlo, whole process, 1 worker** (goal >= 0.75x limit_simd)",
         cell(best["mc1"]), f"**{best['mc1'] / s1:.2f}x**", ""],
        ["**ptsmc montecarlo, whole process, 2 workers** (goal >= 1.7x one worker)",
         cell(best["mc2"]), f"{best['mc2'] / s1:.2f}x", f"**{best['mc2'] / best['mc1']:.2f}x**"],
        ["ptsmc in one process, rows in memory, 1 / 2 workers",
         f"{inproc['mem1']:.3g} / {inproc['mem2']:.3g}",
         f"{inproc['mem1'] / s1:.2f}x / {inproc['mem2'] / s1:.2f}x", ""],
        ["ptsmc in one process, to the CSV, 1 / 2 workers",
         f"{inproc['csv1']:.3g} / {inproc['csv2']:.3g}",
         f"{inproc['csv1'] / s1:.2f}x / {inproc['csv2'] / s1:.2f}x", ""],
        ["limit_rk4.c (scalar C, one core, 2,000 rows)", cell(rk4),
         "" if rk4 is None else f"{rk4 / s1:.2f}x", ""],
        [f"JAX jit+vmap+scan, float64, CPU ({args.jax_rows:,} rows)", cell(jax),
         "" if jax is None else f"{jax / s1:.3f}x", ""],
        [f"MuJoCo RK4 + mjbatch, 2 threads, law in numpy per step ({args.mujoco_rows:,} rows)",
         cell(muj), "" if muj is None else f"{muj / s1:.4f}x", ""],
        ["scipy solve_ivp RK45, rtol 1e-6 (3 rows; equivalent 1 ms steps)", cell(sp),
         f"{sp / s1:.5f}x", ""],
    ]
    sec.table(["trajectory-steps/s", "rate", "x limit_simd (1 thread)", "x one"], body, caption=(
        f"`montecarlo --samples {n:,} --controllers proposed --scenario nominal --csv FILE`, the "
        f"whole process (start-up, simulation, the file written) against the closed loop of "
        f"`limit_simd.c` on {n:,} rows; best of {args.repeat}, alternating. The files of 1 and 2 "
        f"workers are {'byte-identical' if same else 'NOT identical'}. Start-up (the same command, "
        f"50 samples): {start:.2f} s. Peers: {peers.versions()}."))


def in_process(n: int) -> dict[str, float]:
    """Trajectory-steps/s of monte_carlo (rows in memory) and monte_carlo_csv in one process."""
    code = f"""
import sys, tempfile, time
from ptsmc.analysis.robustness.montecarlo import monte_carlo, monte_carlo_csv
from ptsmc.problem.dataset import load_dataset
ds = load_dataset()
kw = dict(seed=0, data=ds, controllers=["proposed"], progress=False)
monte_carlo_csv(tempfile.mktemp(suffix=".csv"), 2, **kw)
out = []
for w in (1, 2):
    t0 = time.perf_counter(); monte_carlo({n}, workers=w, **kw); out.append(time.perf_counter() - t0)
    path = tempfile.mktemp(suffix=".csv")
    t0 = time.perf_counter(); monte_carlo_csv(path, {n}, workers=w, **kw)
    out.append(time.perf_counter() - t0)
print(*out)
"""
    t = [float(x) for x in subprocess.run([sys.executable, "-c", code], check=True,
                                          capture_output=True, text=True).stdout.split()]
    steps = n * peers.STEPS
    return {"mem1": steps / t[0], "csv1": steps / t[1], "mem2": steps / t[2], "csv2": steps / t[3]}


def output_table(sec: Section) -> None:
    import numpy as np

    from ptsmc._util.csvfile import repr_rows
    from ptsmc.analysis.robustness.montecarlo import monte_carlo
    from ptsmc.problem.dataset import load_dataset
    from ptsmc.simulation.floattext import float_rows

    res = monte_carlo(2000, seed=0, data=load_dataset(), controllers=["proposed"], progress=False)
    x = np.concatenate([res.params, res.metrics.reshape(len(res), -1)], axis=1)
    x = np.tile(x, (25, 1))  # 50,000 rows of the file's floats
    float_rows(x[:2])
    times = {}
    for name, fn in (("repr", repr_rows), ("compiled", float_rows)):
        best = float("inf")
        for _ in range(3):
            t0 = time.perf_counter()
            out = fn(x)
            best = min(best, time.perf_counter() - t0)
        times[name] = (best, out)
    same = times["repr"][1] == times["compiled"][1]
    sec.table(["float text of 50,000 rows x 24 floats (1.2 million values)", "wall [s]",
               "ns per value"],
              [["Python `repr` (`ptsmc._util.csvfile.repr_rows`)", f"{times['repr'][0]:.3f}",
                f"{times['repr'][0] / x.size * 1e9:.0f}"],
               [f"compiled Ryu (`ptsmc.simulation.floattext.float_rows`), "
                f"{'the same bytes' if same else 'DIFFERENT BYTES'}",
                f"{times['compiled'][0]:.3f}", f"{times['compiled'][0] / x.size * 1e9:.0f}"]],
              caption="Output: the floats of a montecarlo file, in one thread; the compiled "
                      "formatter runs without the GIL in the CSV writer's thread, beside the "
                      "simulation of the next chunk.")


def startup_table(args, sec: Section, tmp: Path) -> None:
    wall([*PY, "simulate", "--controller", "proposed", "--scenario", "nominal", "--duration",
          "0.2", "--csv", str(tmp / "s.csv")])
    cases = [
        ("`python -m ptsmc --help`", [*PY, "--help"], 0, 0.3),
        ("`python -m ptsmc simulate --controller bogus ...` (an argument error)",
         [*PY, "simulate", "--controller", "bogus", "--scenario", "nominal", "--csv", "x.csv"],
         2, 0.3),
        ("`python -m ptsmc montecarlo --samples 10` (a missing option)",
         [*PY, "montecarlo", "--samples", "10"], 2, 0.3),
        ("`python -m ptsmc simulate ... --duration 0.2 --csv FILE` (warm)",
         [*PY, "simulate", "--controller", "proposed", "--scenario", "nominal", "--duration",
          "0.2", "--csv", str(tmp / "s.csv")], 0, 1.0),
        ("`python -c pass` (the interpreter alone)", [sys.executable, "-c", "pass"], 0, None),
    ]
    best = {}
    for _ in range(args.repeat + 2):
        for label, cmd, status, _goal in cases:
            best[label] = min(best.get(label, float("inf")), wall_status(cmd, status))
    sec.table(["whole process", "wall [s]", "goal"],
              [[label, f"{best[label]:.3f}", "" if goal is None else
                f"< {goal:g} s: {'met' if best[label] < goal else 'NOT met'}"]
               for label, _c, _s, goal in cases],
              caption=f"Start-up, best of {args.repeat + 2}.")


def reproduce_table(args, sec: Section, tmp: Path) -> None:
    out = tmp / "reproduce"
    wall([*PY, "reproduce", "--out", str(out), "--quiet"])  # warm: kernel cached, folders made
    first = digest(out)
    best = {"full": float("inf"), "tables": float("inf")}
    same = True
    for _ in range(args.repeat):
        best["full"] = min(best["full"], wall([*PY, "reproduce", "--out", str(out), "--quiet"]))
        same = same and digest(out) == first
        best["tables"] = min(best["tables"], wall([*PY, "reproduce", "--out", str(out), "--quiet",
                                                   "--no-figures"]))
        same = same and digest(out) == first
    n_files = sum(1 for p in out.rglob("*") if p.is_file())
    sec.table(["`python -m ptsmc reproduce --out DIR --quiet`, warm", "wall [s]", "goal"],
              [["every output (4 tables, 8 figures as PNG and PDF), figures in 2 processes",
                f"{best['full']:.2f}", f"< 6 s: {'met' if best['full'] < 6 else 'NOT met'}"],
               ["`--no-figures` (the tables, the LMI summary, the ledger)",
                f"{best['tables']:.2f}", ""]],
              caption=f"reproduce, best of {args.repeat}; the {n_files} files are "
                      f"{'the same bytes on every run' if same else 'NOT the same on every run'}.")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--simd", default="/tmp/limit_simd", help="limit_simd.c binary")
    ap.add_argument("--rk4", default="/tmp/limit", help="limit_rk4.c binary (scalar C)")
    ap.add_argument("--rows", type=int, default=50_000, help="montecarlo samples (rows)")
    ap.add_argument("--jax-rows", type=int, default=1000)
    ap.add_argument("--mujoco-rows", type=int, default=256)
    ap.add_argument("--repeat", type=int, default=3)
    add_write_option(ap)
    args = ap.parse_args(argv)
    if not os.path.exists(args.simd):
        ap.error(f"{args.simd}: build limit_simd.c first (see the usage above)")
    print("uptime:", subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip())
    sec = Section("bench_command.py", "the commands as a user runs them, against the peers",
                  argv if argv is not None else sys.argv[1:])
    speed = peers.c_rate(args.rk4, SPEED_ROWS)
    if speed is not None:
        sec.text(f"The machine's speed, `limit_rk4.c` on {SPEED_ROWS:,} rows: {speed:.3g} "
                 "trajectory-steps/s at the start (on a shared host it drifts: compare the ratios "
                 "of one table, measured back to back).")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        montecarlo_table(args, sec, tmp)
        output_table(sec)
        startup_table(args, sec, tmp)
        reproduce_table(args, sec, tmp)
    speed = peers.c_rate(args.rk4, SPEED_ROWS)
    if speed is not None:
        sec.text(f"`limit_rk4.c` on {SPEED_ROWS:,} rows at the end: {speed:.3g} "
                 "trajectory-steps/s.")
    sec.write(args.write)
    return 0


if __name__ == "__main__":
    sys.exit(main())
