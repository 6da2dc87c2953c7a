"""Throughput of ptsmc's batch simulator beside scipy solve_ivp and python-control.

Closed loop: the proposed law, eq. (8) with the gains of Remark 3, on the Table 2 plant with
masses and lengths scaled from 1.0 to 1.1 across the rows (as ``/work/shared/bench/limit_rk4.c``),
nominal reference eq. (67), 5 s simulated, RK4 dt = 1e-3 s (5,000 steps per trajectory).

Throughput is counted in trajectory-steps per second at dt = 1e-3; for the adaptive solvers
(solve_ivp RK45 rtol 1e-6, and python-control's input_output_response, which calls solve_ivp)
"steps" means simulated time / 1e-3, so the ratios are ratios of simulated seconds per wall second.
The first call of the compiled kernel in a process (compilation, or loading numba's on-disk cache)
is timed separately. "no step check" passes ``check_step=False``: it times the compiled kernel
alone, without the per-row RK4 stability check (an eigenvalue scan per distinct plant) that
``simulate`` runs in Python first.

Run:  python benchmarks/bench_simulate.py [--quick] [--no-write]

The table goes to the ``bench_simulate.py`` section of ``benchmarks/RESULTS.md``.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np
from results import Section, add_write_option
from scipy.integrate import solve_ivp

DT = 1e-3
DURATION = 5.0
STEPS = round(DURATION / DT)


def rows_for(n):
    import dataclasses

    from ptsmc.problem.dataset import load_dataset
    from ptsmc.simulation.rows import Row

    ds = load_dataset()
    sc = dataclasses.replace(ds.scenarios["nominal"], name="bench", duration=DURATION)
    ctrl = ds.controllers["proposed"]
    base = ds.plant
    return [Row(base.perturbed(1.0 + 0.1 * j / n, 1.0 + 0.1 * j / n), ctrl, sc) for j in range(n)]


def best_of(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def numpy_rhs(row):
    """The closed loop through ptsmc's numpy API (as in ``simulate_reference``)."""
    ref = row.scenario.reference

    def rhs(t, x):
        qd, dqd, ddqd = ref(t)
        tau = row.controller.torque(t, x[:2], x[2:], qd, dqd, ddqd)
        return np.r_[x[2:], row.plant.forward_dynamics(x[:2], x[2:], tau)]

    return rhs


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="N up to 1,000 only, one repeat")
    add_write_option(ap)
    args = ap.parse_args(argv)
    sec = Section("bench_simulate.py", "the batch simulator beside scipy solve_ivp and python-control",
                  argv if argv is not None else sys.argv[1:])

    from ptsmc._util.validate import default_workers

    t0 = time.perf_counter()
    from ptsmc.simulation.simulate import simulate
    t_import = time.perf_counter() - t0
    t0 = time.perf_counter()
    simulate(rows_for(1), dt=DT, record_every=0)
    t_first = time.perf_counter() - t0
    first = (f"ptsmc import {t_import:.2f} s; first simulate() call (compile or cache load + run) "
             f"{t_first:.2f} s; default worker threads {default_workers()}")
    print(first)

    results = []   # (label, trajectories, wall seconds)
    sizes = (1, 16, 1000) if args.quick else (1, 16, 1000, 10000)
    for n in sizes:
        rows = rows_for(n)
        for rec, check, tag in ((0, True, "metrics only"), (1, True, "recorded"),
                                (0, False, "metrics, no step check")):
            if n == 10000 and rec == 1:
                continue   # 10,000 x 5,001 x 6 doubles = 2.4 GB: metrics only at this size
            repeat = 1 if args.quick or n >= 1000 else 5
            wall = best_of(lambda rows=rows, rec=rec, check=check: simulate(
                rows, dt=DT, record_every=rec, check_step=check), repeat)
            results.append((f"ptsmc RK4, N = {n:>5} ({tag})", n, wall))

    row = rows_for(1)[0]
    x0 = np.array([0.3, 0.4, 0.0, 0.0])
    rhs = numpy_rhs(row)
    wall = best_of(lambda: solve_ivp(rhs, (0, DURATION), x0, method="RK45", rtol=1e-6), 1)
    results.append(("scipy solve_ivp RK45 rtol 1e-6, N = 1", 1, wall))

    import control as ct

    from ptsmc.simulation.interop import closed_loop

    loop = closed_loop(row.controller, row.plant, reference=row.scenario.reference)
    T = np.linspace(0.0, DURATION, 501)
    wall = best_of(lambda: ct.input_output_response(loop, T, 0, x0, solve_ivp_method="RK45",
                                                    solve_ivp_kwargs={"rtol": 1e-6}), 1)
    results.append(("python-control input_output_response, N = 1", 1, wall))

    ivp_rate = next(n * DURATION / w for lab, n, w in results if lab.startswith("scipy"))
    print(f"\n5 s trajectories, dt = {DT:g} s ({STEPS} steps each)\n")
    head = f"{'method':<52} {'wall [s]':>9} {'traj-steps/s':>13} {'sim-s/s':>10} {'x solve_ivp':>12}"
    print(head)
    print("-" * len(head))
    body = []
    for lab, n, w in results:
        sim_rate = n * DURATION / w
        print(f"{lab:<52} {w:>9.4f} {n * STEPS / w:>13.3g} {sim_rate:>10.4g} {sim_rate / ivp_rate:>12.4g}")
        body.append([lab, f"{w:.4f}", f"{n * STEPS / w:.3g}", f"{sim_rate:.4g}",
                     f"{sim_rate / ivp_rate:.4g}"])
    sec.text(f"The proposed law on the Table 2 arm scaled 1.0..1.1 across the rows, {DURATION:g} s at "
             f"dt = {DT:g} s ({STEPS} RK4 steps per trajectory); adaptive solvers counted in simulated "
             f"time / {DT:g} s. {first}.")
    sec.table(["method", "wall [s]", "trajectory-steps/s", "simulated s per s", "x solve_ivp"], body)
    sec.text("Aims: a 16-row batch over 5 s well under 1 s; at N = 10,000 at least 1,000x solve_ivp.")
    sec.write(args.write)


if __name__ == "__main__":
    main()
