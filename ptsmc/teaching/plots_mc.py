"""Figures of the Monte Carlo study (notebook 06): distributions, sensitivities, gain sweeps.

Same conventions as :mod:`ptsmc.plots`: each function builds and returns a
:class:`matplotlib.figure.Figure` directly (no ``pyplot`` state, headless), one colour per
controller (:data:`ptsmc.plots.CONTROLLER_COLORS`), every axis labelled with quantity and unit.
"""

from __future__ import annotations

import numpy as np
from matplotlib.colors import LogNorm
from matplotlib.figure import Figure

from ptsmc.analysis.montecarlo import PARAM_NAMES, PARAM_UNITS, GainSweep, MonteCarloResult
from ptsmc.control.controllers import CONTROLLER_LABELS
from ptsmc.simulation.metrics import METRIC_LABELS, metric_axis_label
from ptsmc.teaching.plots import CONTROLLER_COLORS

__all__ = ["distribution_figure", "sensitivity", "sensitivity_figure", "sweep_heatmaps",
           "phi_tradeoff_figure"]

def _label(metric: str) -> str:
    return metric_axis_label(metric)


def _joint_values(result: MonteCarloResult, metric: str, controller: str, joint):
    m = result.metric(metric, controller)
    v = m.max(axis=1) if joint is None else m[:, joint - 1]
    return v[np.isfinite(v)]


def distribution_figure(result: MonteCarloResult, metrics=("rms", "peak_tau", "chattering"),
                        joint: int | None = None, log=("rms", "chattering")) -> Figure:
    """Box plots (whiskers 5-95 %, outliers shown) of each metric per controller.

    ``joint=None`` plots the worse of the two joints of every sample; metrics in ``log`` use a
    logarithmic axis (they span decades across controllers).

    Parameters
    ----------
    result : MonteCarloResult
        A run.
    metrics : sequence of str
        One axis per metric.
    joint : {1, 2}, optional
        One joint instead of the worse one.
    log : sequence of str
        Metrics drawn on a log axis.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = Figure(figsize=(3.6 * len(metrics), 3.6), layout="constrained")
    axs = fig.subplots(1, len(metrics), squeeze=False)[0]
    names = list(result.controllers)
    for ax, m in zip(axs, metrics, strict=True):
        data = [_joint_values(result, m, c, joint) for c in names]
        bp = ax.boxplot(data, whis=(5, 95), widths=0.6, patch_artist=True,
                        flierprops={"markersize": 2.5, "alpha": 0.5})
        for patch, c in zip(bp["boxes"], names, strict=True):
            patch.set_facecolor(CONTROLLER_COLORS.get(c, "0.7"))
            patch.set_alpha(0.55)
        ax.set_xticks(range(1, len(names) + 1), [CONTROLLER_LABELS.get(c, c) for c in names],
                      rotation=20)
        ax.set_ylabel(_label(m))
        if m in log:
            ax.set_yscale("log")
        ax.grid(True, axis="y", alpha=0.3)
    which = "worse joint" if joint is None else f"joint {joint}"
    fig.suptitle(f"{result.n_samples} arms, parameters uniform within ±{result.spread:g} of "
                 f"the nominal arm, scenario '{result.scenario}' ({which})")
    return fig


def sensitivity(result: MonteCarloResult, metric: str = "rms", controller: str = "proposed",
                joint: int | None = None) -> dict[str, float]:
    """Spearman rank correlation of a metric with each drawn parameter, for one controller.

    Ranks make it insensitive to outliers and to monotone rescaling; |rho| near 1 means that
    parameter alone orders the samples.

    Parameters
    ----------
    result : MonteCarloResult
        A run.
    metric : str
        One of :data:`~ptsmc.simulation.metrics.METRIC_NAMES`.
    controller : str
        A controller of the run.
    joint : {1, 2}, optional
        One joint instead of the worse one.

    Returns
    -------
    dict of str to float
        ``{parameter: rho}`` in :data:`PARAM_NAMES` order (NaN if the metric is constant).
    """
    m = result.metric(metric, controller)
    y = m.max(axis=1) if joint is None else m[:, joint - 1]
    ok = np.isfinite(y)
    ry = _ranks(y[ok])
    out = {}
    for p in PARAM_NAMES:
        rx = _ranks(result.param(p, controller)[ok])
        out[p] = float(np.corrcoef(rx, ry)[0, 1]) if ry.std() > 0 else float("nan")
    return out


def _ranks(x):
    r = np.empty(len(x))
    r[np.argsort(x, kind="stable")] = np.arange(len(x))
    return r


def sensitivity_figure(result: MonteCarloResult, metric: str = "rms", controller: str = "proposed",
                       params=None, joint: int | None = None, n_worst: int = 5) -> Figure:
    """Plot the metric against each drawn parameter for one controller; worst samples ringed.

    Parameters
    ----------
    result : MonteCarloResult
        A run.
    metric : str
        One of :data:`~ptsmc.simulation.metrics.METRIC_NAMES`.
    controller : str
        A controller of the run.
    params : sequence of str, optional
        Parameters on the x axes (default the four with the largest |rho|).
    joint : {1, 2}, optional
        One joint instead of the worse one.
    n_worst : int
        How many worst samples to ring.

    Returns
    -------
    matplotlib.figure.Figure
    """
    rho = sensitivity(result, metric, controller, joint)
    params = sorted(PARAM_NAMES, key=lambda p: -abs(rho[p]))[:4] if params is None else params
    fig = Figure(figsize=(3.2 * len(params), 3.2), layout="constrained")
    axs = fig.subplots(1, len(params), squeeze=False, sharey=True)[0]
    m = result.metric(metric, controller)
    y = m.max(axis=1) if joint is None else m[:, joint - 1]
    worst = result.worst(metric, controller, joint, n=n_worst)
    sel = np.flatnonzero(result.select(controller))
    ring = np.isin(sel, worst)
    col = CONTROLLER_COLORS.get(controller, "C0")
    for ax, p in zip(axs, params, strict=True):
        x = result.param(p, controller)
        ax.plot(x, y, ".", color=col, markersize=3, alpha=0.6)
        ax.plot(x[ring], y[ring], "o", mfc="none", mec="black", markersize=7,
                label=f"{n_worst} worst")
        ax.set_xlabel(f"{p} [{PARAM_UNITS[PARAM_NAMES.index(p)]}]")
        ax.set_title(rf"Spearman $\rho$ = {rho[p]:+.2f}", fontsize=10)
        ax.grid(True, alpha=0.3)
    axs[0].set_ylabel(_label(metric))
    axs[0].legend(loc="best", fontsize=8)
    fig.suptitle(f"{CONTROLLER_LABELS.get(controller, controller)}: {METRIC_LABELS[metric]} "
                 f"against the drawn parameters")
    return fig


def sweep_heatmaps(sweep: GainSweep, metrics=("rms", "chattering"), phi_index: int = 0,
                   joint: int | None = None, mark: tuple[float, float] | None = None,
                   mark_label: str = "paper") -> Figure:
    """Plot heatmaps of metrics over the (kp, h) grid at one phi (log colour scale).

    Parameters
    ----------
    sweep : GainSweep
        From :func:`ptsmc.analysis.montecarlo.gain_sweep`.
    metrics : sequence of str
        One heatmap per metric (:data:`~ptsmc.simulation.metrics.METRIC_NAMES`).
    phi_index : int
        Which phi of the sweep.
    joint : {1, 2}, optional
        One joint instead of the worse of the two.
    mark : pair of float, optional
        A grid point (kp, h) to mark with a star, e.g. the Remark 3 gains of the data
        (``law.kp[0], law.h[0]``); nothing is marked by default.
    mark_label : str
        Legend text of the mark.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = Figure(figsize=(4.4 * len(metrics), 3.8), layout="constrained")
    axs = fig.subplots(1, len(metrics), squeeze=False)[0]
    for ax, m in zip(axs, metrics, strict=True):
        v = sweep.metric(m)[phi_index]
        v = v.max(axis=-1) if joint is None else v[..., joint - 1]
        pos = v[np.isfinite(v) & (v > 0)]
        norm = LogNorm(pos.min(), pos.max()) if pos.size and pos.max() > pos.min() else None
        im = ax.pcolormesh(np.arange(sweep.h.size + 1) - 0.5, np.arange(sweep.kp.size + 1) - 0.5,
                           v, norm=norm, cmap="viridis", shading="flat")
        ax.set_xticks(range(sweep.h.size), [f"{x:g}" for x in sweep.h])
        ax.set_yticks(range(sweep.kp.size), [f"{x:g}" for x in sweep.kp])
        ax.set_xlabel(r"switching gain $h$ [N m]")
        ax.set_ylabel(r"proportional gain $k_p$ [N m/rad]")
        fig.colorbar(im, ax=ax, label=_label(m))
        if mark is not None and mark[0] in sweep.kp and mark[1] in sweep.h:
            a, b = mark
            ax.plot(list(sweep.h).index(b), list(sweep.kp).index(a), "r*", markersize=12,
                    label=f"{mark_label} (kp = {a:g}, h = {b:g})")
            ax.legend(loc="lower right", fontsize=8)
    fig.suptitle(rf"Proposed law over $(k_p, h)$, $\phi$ = {sweep.phi[phi_index]:g} rad/s, "
                 f"scenario '{sweep.scenario}'")
    return fig


def phi_tradeoff_figure(sweeps: dict[str, GainSweep], kp_index: int = 0, h_index: int = 0,
                        x: str = "rms", y: str = "chattering") -> Figure:
    """Plot chattering against tracking error as the boundary layer phi grows, one curve per sweep.

    Parameters
    ----------
    sweeps : dict of str to GainSweep
        Label (e.g. the scenario) -> a sweep over phi.
    kp_index, h_index : int
        Which (kp, h) point of the sweeps.
    x, y : str
        Metrics on the axes.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = Figure(figsize=(6.4, 4.4), layout="constrained")
    ax = fig.subplots()
    for k, (name, sw) in enumerate(sweeps.items()):
        xv = sw.metric(x).max(axis=-1)[:, kp_index, h_index]
        yv = sw.metric(y).max(axis=-1)[:, kp_index, h_index]
        ax.plot(xv, yv, "o-", color=f"C{k}", label=f"scenario '{name}'")
        for f, a, b in zip(sw.phi, xv, yv, strict=True):
            ax.annotate(f"{f:g}", (a, b), textcoords="offset points", xytext=(4, 4), fontsize=7)
    sw = next(iter(sweeps.values()))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(_label(x))
    ax.set_ylabel(_label(y))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best")
    ax.set_title(rf"Boundary layer trade-off, proposed law $k_p$ = {sw.kp[kp_index]:g}, "
                 rf"$h$ = {sw.h[h_index]:g} (labels: $\phi$ [rad/s])", fontsize=10)
    return fig
