r"""Tracking and effort metrics per joint, accumulated by the simulator on its step grid.

With grid points t_k = k dt, k = 0..K (K dt = duration), e = qd - q the *true* tracking error:

=============  =====================================================  ============
name           definition                                              unit
=============  =====================================================  ============
iae            integral |e| dt (trapezoid rule)                        rad s
ise            integral e^2 dt                                         rad^2 s
itae           integral t |e| dt                                       rad s^2
rms            sqrt(mean of e_k^2 over t_k >= transient)               rad
peak_e         max |e_k| over t_k >= transient                         rad
peak_tau       max |tau_k| over all t_k                                N m
energy         integral tau^2 dt (control energy)                      N^2 m^2 s
chattering     sum_k |tau_{k+1} - tau_k| / duration (total variation)   N m / s
=============  =====================================================  ============

The chattering index is the total variation of the sampled torque per second: a smooth torque
scores its slope, a switching one scores 2 K per switch.
"""

from __future__ import annotations

import csv
from pathlib import Path

__all__ = ["METRIC_NAMES", "METRIC_UNITS", "N_METRICS", "metrics_rows", "write_metrics_csv",
           "format_table"]

METRIC_NAMES = ("iae", "ise", "itae", "rms", "peak_e", "peak_tau", "energy", "chattering")
METRIC_UNITS = ("rad s", "rad^2 s", "rad s^2", "rad", "rad", "N m", "N^2 m^2 s", "N m/s")
N_METRICS = len(METRIC_NAMES)


def metrics_rows(result) -> list[dict]:
    """One dict per (row, joint): controller, scenario, joint, and every metric."""
    out = []
    for i, r in enumerate(result.rows):
        for j in range(2):
            d = {"controller": r.controller.name, "scenario": r.scenario.name, "joint": j + 1}
            d.update({m: float(result.metrics[i, k, j]) for k, m in enumerate(METRIC_NAMES)})
            out.append(d)
    return out


def write_metrics_csv(result, path) -> Path:
    """Write :func:`metrics_rows` to a CSV file atomically (parent folders created)."""
    from ptsmc._io import atomic_write

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = metrics_rows(result)
    with atomic_write(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        for d in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in d.items()})
    return path


def format_table(result, metrics=("rms", "peak_e", "peak_tau", "chattering")) -> str:
    """A fixed-width text table, 3 significant digits (stable under nbval)."""
    head = f"{'controller':<10} {'scenario':<12} {'joint':>5} " + " ".join(
        f"{m:>11}" for m in metrics)
    lines = [head, "-" * len(head)]
    for d in metrics_rows(result):
        lines.append(f"{d['controller']:<10} {d['scenario']:<12} {d['joint']:>5} "
                     + " ".join(f"{d[m]:>11.3g}" for m in metrics))
    return "\n".join(lines)

