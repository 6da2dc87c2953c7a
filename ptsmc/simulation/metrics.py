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
scores its slope, a switching one scores 2 K per switch. The trapezoid weights are dt/2 at
t_0 and t_K and dt between; "after the transient" means t_k >= transient (to 1e-12 s); with no
grid point after the transient rms and peak_e are NaN.

:func:`trajectory_metrics` is the reference definition in numpy, on a recorded trajectory; the
compiled engine accumulates the same sums while it steps (no trajectory kept) and is tested
against it. Every metric is "larger is worse"; the worse of the two joints of a metric is its
maximum over the joints (:func:`worse_of_joints`), NaN if either is NaN. Every result class
with a ``metrics`` array of shape (..., 8, 2) reads it through :class:`MetricTable`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ptsmc._util.csvfile import float_g, write_csv
from ptsmc._util.validate import joint as check_joint
from ptsmc._util.validate import number_array
from ptsmc.errors import InputError

__all__ = ["METRIC_NAMES", "METRIC_UNITS", "METRIC_UNIT", "METRIC_LABELS", "metric_axis_label", "N_METRICS",
           "M_IAE", "M_ISE", "M_ITAE", "M_RMS", "M_PEAK_E", "M_PEAK_TAU", "M_ENERGY",
           "M_CHATTERING", "TRANSIENT_TOLERANCE", "metric_index", "trajectory_metrics",
           "worse_of_joints", "select_joint", "MetricTable", "metrics_rows", "write_metrics_csv",
           "format_table"]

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
#: a grid point t_k counts as "after the transient" when t_k >= transient - this [s]
TRANSIENT_TOLERANCE = 1e-12


def metric_index(name: str) -> int:
    """Return the slot of a metric in the metric arrays (``metrics[..., slot, joint]``).

    Parameters
    ----------
    name : str
        One of :data:`METRIC_NAMES`.

    Returns
    -------
    int

    Raises
    ------
    InputError
        ``name`` is not a metric.
    """
    if not isinstance(name, str) or name not in METRIC_NAMES:
        raise InputError(f"unknown metric {name!r}; choose one of {', '.join(METRIC_NAMES)}")
    return METRIC_NAMES.index(name)


def trajectory_metrics(t, e, tau, transient: float) -> np.ndarray:
    """Compute every metric of the table above from a recorded trajectory (the reference definition).

    Parameters
    ----------
    t : array_like, shape (K + 1,)
        The step grid t_k = k dt [s], from 0, increasing, at least two points.
    e : array_like, shape (..., K + 1, 2)
        True tracking error e = qd - q of eq. (5) at the grid points [rad].
    tau : array_like, shape (..., K + 1, 2)
        Applied torque at the grid points [N m] (what the arm receives on [t_k, t_k+1)).
    transient : float
        Start of the window of rms and peak_e [s].

    Returns
    -------
    ndarray, shape (..., 8, 2)
        Metric (order :data:`METRIC_NAMES`) per joint; NaN propagates from e and tau.

    Raises
    ------
    InputTypeError
        ``t``, ``e`` or ``tau`` not numbers (a string, a bool, None, a ragged list).
    InputError
        Shapes that do not fit, or a grid that does not start at 0 and increase.
    """
    t = number_array(t, "t", "a 1-D array of numbers (times [s])")
    e = number_array(e, "e", "an array of numbers of shape (..., K + 1, 2)")
    tau = number_array(tau, "tau", "an array of numbers of shape (..., K + 1, 2)")
    if t.ndim != 1 or t.size < 2 or t[0] != 0.0 or not np.all(np.diff(t) > 0):
        raise InputError(f"t must be an increasing grid from 0 with at least two points, got "
                         f"shape {t.shape}")
    if e.shape[-2:] != (t.size, 2) or tau.shape != e.shape:
        raise InputError(f"e and tau must have shape (..., {t.size}, 2) like t, got {e.shape} "
                         f"and {tau.shape}")
    w = np.empty_like(t)                       # trapezoid weights: dt/2 at both ends, dt between
    w[0], w[-1] = 0.5 * (t[1] - t[0]), 0.5 * (t[-1] - t[-2])
    w[1:-1] = 0.5 * (t[2:] - t[:-2])
    w, tw = w[:, None], (w * t)[:, None]
    after = t >= transient - TRANSIENT_TOLERANCE
    ae = np.abs(e)
    out = np.empty(e.shape[:-2] + (N_METRICS, 2))
    out[..., M_IAE, :] = np.sum(w * ae, axis=-2)
    out[..., M_ISE, :] = np.sum(w * e * e, axis=-2)
    out[..., M_ITAE, :] = np.sum(tw * ae, axis=-2)
    if after.any():
        out[..., M_RMS, :] = np.sqrt(np.mean(e[..., after, :] ** 2, axis=-2))
        out[..., M_PEAK_E, :] = np.max(ae[..., after, :], axis=-2)
    else:
        out[..., M_RMS, :] = out[..., M_PEAK_E, :] = np.nan
    out[..., M_PEAK_TAU, :] = np.max(np.abs(tau), axis=-2)
    out[..., M_ENERGY, :] = np.sum(w * tau * tau, axis=-2)
    out[..., M_CHATTERING, :] = np.sum(np.abs(np.diff(tau, axis=-2)), axis=-2) / (t[-1] - t[0])
    return out


def worse_of_joints(values) -> np.ndarray:
    """Return the worse of the two joints: the maximum over the last axis (every metric: larger is worse).

    Parameters
    ----------
    values : array_like, shape (..., 2)
        A metric per joint.

    Returns
    -------
    ndarray, shape (...)
        NaN where either joint is NaN (a failed row stays failed).

    Raises
    ------
    InputError
        The last axis is not the two joints.
    """
    values = np.asarray(values)
    if values.ndim == 0 or values.shape[-1] != 2:
        raise InputError(f"values must have the two joints on the last axis, got shape "
                         f"{values.shape}")
    return np.max(values, axis=-1)


def select_joint(values, joint: int | None = None) -> np.ndarray:
    """Return one joint's values, or the worse of the two joints (:func:`worse_of_joints`).

    Parameters
    ----------
    values : array_like, shape (..., 2)
        A metric per joint.
    joint : {1, 2}, optional
        The joint; None: the worse of the two.

    Returns
    -------
    ndarray, shape (...)

    Raises
    ------
    InputError
        ``joint`` is not 1, 2 or None, or the last axis is not the two joints.
    """
    if joint is None:
        return worse_of_joints(values)
    return np.asarray(values)[..., check_joint(joint) - 1]


class MetricTable:
    """Read access to a ``metrics`` array of shape (..., 8, 2): metric (:data:`METRIC_NAMES`), joint.

    The one reading of the metrics that the results share (``SimulationResult``,
    ``MonteCarloResult``, ``GainSweep``, ``RobustnessMap``): a subclass holds ``metrics``.
    """

    metrics: np.ndarray

    def metric(self, name: str, joint: int | None = None) -> np.ndarray:
        """Return one metric, for both joints or one.

        Parameters
        ----------
        name : str
            One of :data:`METRIC_NAMES`.
        joint : {1, 2}, optional
            Only this joint.

        Returns
        -------
        ndarray, shape (..., 2), or (...) for one joint
            In the unit of :data:`METRIC_UNIT` ``[name]``.

        Raises
        ------
        InputError
            Unknown metric name or joint.
        """
        m = self.metrics[..., metric_index(name), :]
        return m if joint is None else select_joint(m, joint)

    def worse_joint(self, name: str) -> np.ndarray:
        """Return one metric of the worse of the two joints (:func:`worse_of_joints`).

        Parameters
        ----------
        name : str
            One of :data:`METRIC_NAMES`.

        Returns
        -------
        ndarray, shape (...)

        Raises
        ------
        InputError
            Unknown metric name.
        """
        return worse_of_joints(self.metric(name))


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
    return f"{METRIC_LABELS[METRIC_NAMES[metric_index(name)]]} [{METRIC_UNIT[name]}]"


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

