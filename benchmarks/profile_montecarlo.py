"""Where a one-worker ``monte_carlo`` spends its time: a phase table.

Usage::

    python benchmarks/profile_montecarlo.py [--samples 10000] [--controllers proposed,ctc,smc,pdsmc]
                                            [--scenario nominal] [--workers 1] [--repeat 2]

Wraps the phases of :func:`ptsmc.analysis.robustness.montecarlo.monte_carlo` with ``time.perf_counter``
(no cProfile: its per-call overhead would inflate the Python phases) and prints, for the best of
``--repeat`` runs, each phase's wall time and share of the run:

* draw: the perturbed parameters (``draw_parameters``);
* true arms: the scenario's scaling and gravity on the drawn parameters (``_true_arms``);
* lane tables: ``simulate.pack`` (controller, scenario and plant fields, grouping into blocks),
  of which noise: the held feedback noise (``_noise_table``, noise scenario only);
* kernel: the ``run_blocks`` calls (the compiled blocks on their threads), and kernel tables
  (``kernel.tables``: the reference and the disturbance on the RK4 stage times);
* step check: RK4 stability at the corners of the parameter box (``_check_step``), once a run;
* rest: validation, result arrays, ``MonteCarloResult.concat``.

"serial" is everything but the kernel: the part a second worker thread does not speed up.
The machine's load average is printed first; run it on an idle machine. The table goes to the
``profile_montecarlo.py`` section of ``benchmarks/RESULTS.md`` (``--no-write``: printed only).
"""

from __future__ import annotations

import argparse
import collections
import functools
import os
import sys
import time

from results import Section, add_write_option

from ptsmc.analysis.robustness import montecarlo as mc
from ptsmc.problem.dataset import load_dataset
from ptsmc.simulation import simulate as sim
from ptsmc.simulation._engine import kernel, pack

TIMES: collections.defaultdict = collections.defaultdict(float)


def _timed(name, fn):
    @functools.wraps(fn)
    def wrapper(*args, **kw):
        t0 = time.perf_counter()
        try:
            return fn(*args, **kw)
        finally:
            TIMES[name] += time.perf_counter() - t0
    return wrapper


def _instrument() -> None:
    mc.draw_parameters = _timed("draw", mc.draw_parameters)
    mc._true_arms = _timed("true arms", mc._true_arms)
    mc._check_step = _timed("step check", mc._check_step)
    sim.pack = _timed("lane tables", sim.pack)
    pack._noise_table = _timed("  of which noise", pack._noise_table)
    kernel.tables = _timed("kernel tables", kernel.tables)
    kernel.run_blocks = _timed("kernel", kernel.run_blocks)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=10_000)
    ap.add_argument("--controllers", default="proposed,ctc,smc,pdsmc")
    ap.add_argument("--scenario", default="nominal")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--repeat", type=int, default=2)
    add_write_option(ap)
    args = ap.parse_args(argv)
    sec = Section("profile_montecarlo.py", "where a monte_carlo run spends its time",
                  argv if argv is not None else sys.argv[1:])
    print("load average:", " ".join(f"{x:.2f}" for x in os.getloadavg()))
    ds = load_dataset()
    run = functools.partial(mc.monte_carlo, data=ds, controllers=args.controllers,
                            scenario=args.scenario, workers=args.workers, progress=False)
    run(40)                                   # compile or load the kernels
    _instrument()
    best = None
    for _ in range(args.repeat):
        TIMES.clear()
        t0 = time.perf_counter()
        res = run(args.samples)
        TIMES["total"] = time.perf_counter() - t0
        if best is None or TIMES["total"] < best["total"]:
            best = dict(TIMES)
    total = best.pop("total")
    named = sum(v for k, v in best.items() if not k.startswith(" "))
    best["rest"] = total - named
    rows = len(res)
    steps = rows * round(res.duration / res.dt)
    summary = (f"monte_carlo({args.samples:,}, controllers={args.controllers}, "
               f"scenario={args.scenario}, workers={args.workers}): {rows:,} rows, {total:.3f} s, "
               f"{steps / total:.3g} trajectory-steps/s (kernel alone {steps / best['kernel']:.3g})")
    print(summary)
    body = []
    order = ("kernel", "kernel tables", "draw", "true arms", "lane tables", "  of which noise",
             "step check", "rest")
    for name in order:
        v = best.get(name, 0.0)
        print(f"  {name:<18} {v:8.3f} s {100 * v / total:6.1f} %")
        body.append([name.strip(), f"{v:.3f}", f"{100 * v / total:.1f}"])
    serial = total - best["kernel"]
    print(f"  {'serial':<18} {serial:8.3f} s {100 * serial / total:6.1f} %")
    body.append(["serial (all but the kernel)", f"{serial:.3f}", f"{100 * serial / total:.1f}"])
    sec.table(["phase", "wall [s]", "share [%]"], body, caption=f"Best of {args.repeat}: {summary}.")
    sec.write(args.write)
    return 0


if __name__ == "__main__":
    sys.exit(main())
