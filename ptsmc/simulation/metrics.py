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
chattering     sum_k |tau_{k+1} - tau_k| / duration                     N m / s
=============  =====================================================  ============

The chattering index is the total variation of the sampled torque per second: a smooth torque
scores its slope, a switching one scores 2 K per switch.
"""

from __future__ import annotations

from pathlib import Path

from ptsmc._util.csvfile import float_g, write_csv

__all__ = ["METRIC_NAMES", "METRIC_UNITS", "METRIC_UNIT", "METRIC_LABELS", "metric_axis_label", "N_METRICS",
           "M_IAE", "M_ISE", "M_ITAE", "M_RMS", "M_PEAK_E", "M_PEAK_TAU", "M_ENERGY",
           "M_CHATTERING", "metrics_rows", "write_metrics_csv", "format_table"]

#: the eight metrics, in the order of the simulator's metric arrays and of the CSV columns
METRIC_NAMES = ("iae", "ise", "itae", "rms", "peak_e", "peak_tau", "energy", "chattering")
#: the unit of each metric of :data:`METRIC_NAMES`, in its order
METRIC_UNITS = ("rad s", "rad^2 s", "rad s^2", "rad", "rad", "N m", "N^2 m^2 s", "N m/s")
#: axis and table names of the metrics (matplotlib mathtext allowed)
METRIC_LABELS = {"iae": "IAE", "ise": "ISE", "itae": "ITAE", "rms": "RMS error after the transient",
                 "peak_e": "peak |e| after the transient", "peak_tau": r"peak $|\tau|$",
                 "energy": r"$\int \tau^2 dt$", "chattering": "chattering index"}
#: the unit of each metric by name
METRIC_UNIT = dict(zip(METRIC_NAMES, METRIC_UNITS, strict=True))
N_METRICS = len(METRIC_NAMES)
#: slot of each metric in the simulator's metric arrays (``SimulationResult.metrics[:, slot, :]``)
M_IAE = METRIC_NAMES.index("iae")
M_ISE = METRIC_NAMES.index("ise")
M_ITAE = METRIC_NAMES.index("itae")
M_RMS = METRIC_NAMES.index("rms")
M_PEAK_E = METRIC_NAMES.index("peak_e")
M_PEAK_TAU = METRIC_NAMES.index("peak_tau")
M_ENERGY = METRIC_NAMES.index("energy")
M_CHATTERING = METRIC_NAMES.index("chattering")


def metric_axis_label(name: str) -> str:
    """Return the axis label of a metric with its unit, e.g. ``"IAE [rad s]"``.

    Parameters
    ----------
    name : str
        One of :data:`METRIC_NAMES`.

    Returns
    -------
    str
    """
    from ptsmc.errors import InputError

    if name not in METRIC_NAMES:
        raise InputError(f"unknown metric {name!r}; choose one of {', '.join(METRIC_NAMES)}")
    return f"{METRIC_LABELS[name]} [{METRIC_UNIT[name]}]"


def metrics_rows(result) -> list[dict]:
    """Tabulate a result's metrics: one dict per (row, joint).

    Parameters
    ----------
    result : SimulationResult
        A batch run.

    Returns
    -------
    list of dict
        Keys ``controller``, ``scenario``, ``joint`` (1 or 2) and every name of
        :data:`METRIC_NAMES` (units :data:`METRIC_UNITS`).
    """
    out = []
    for i, r in enumerate(result.rows):
        for j in range(2):
            d = {"controller": r.controller.name, "scenario": r.scenario.name, "joint": j + 1}
            d.update({m: float(result.metrics[i, k, j]) for k, m in enumerate(METRIC_NAMES)})
            out.append(d)
    return out


def write_metrics_csv(result, path) -> Path:
    """Write :func:`metrics_rows` to a CSV file (6 significant digits, parent folders created).

    Parameters
    ----------
    result : SimulationResult
        A batch run.
    path : str or path-like
        The file (written atomically).

    Returns
    -------
    pathlib.Path
    """
    rows = metrics_rows(result)
    header = list(rows[0])
    return write_csv(Path(path), header, ([d[k] for k in header] for d in rows), float_g(6))


def format_table(result, metrics=("rms", "peak_e", "peak_tau", "chattering")) -> str:
    """Format the metrics as a fixed-width text table, 3 significant digits (stable under nbval).

    Parameters
    ----------
    result : SimulationResult
        A batch run.
    metrics : sequence of str
        The columns (names of :data:`METRIC_NAMES`).

    Returns
    -------
    str
        One line per (row, joint) under a header.
    """
    head = f"{'controller':<10} {'scenario':<12} {'joint':>5} " + " ".join(
        f"{m:>11}" for m in metrics)
    lines = [head, "-" * len(head)]
    for d in metrics_rows(result):
        lines.append(f"{d['controller']:<10} {d['scenario']:<12} {d['joint']:>5} "
                     + " ".join(f"{d[m]:>11.3g}" for m in metrics))
    return "\n".join(lines)

