"""Figures of the Monte Carlo study (notebook 06): distributions, sensitivities, gain sweeps.

Same conventions as :mod:`ptsmc.figures.paper`: each function builds and returns a
:class:`matplotlib.figure.Figure` directly (no ``pyplot`` state, headless), one colour per
controller (:data:`ptsmc.figures.style.CONTROLLER_COLORS`), every axis labelled with quantity and unit.
"""

from __future__ import annotations

import numpy as np
from matplotlib.colors import LogNorm
from matplotlib.figure import Figure

from ptsmc.analysis.robustness.montecarlo import PARAM_NAMES, PARAM_UNITS, MonteCarloResult
from ptsmc.analysis.robustness.sweep import GainSweep
from ptsmc.figures.style import CONTROLLER_COLORS
from ptsmc.problem.controllers import CONTROLLER_LABELS
from ptsmc.simulation.metrics import METRIC_LABELS, METRIC_UNIT, metric_axis_label, select_joint

__all__ = ["distribution_figure", "sensitivity", "sensitivity_figure", "sweep_heatmaps",
           "phi_tradeoff_figure", "robustness_map_figure"]

def _label(metric: str) -> str:
    return metric_axis_label(metric)


def _joint_values(result: MonteCarloResult, metric: str, controller: str, joint):
    v = select_joint(result.metric(metric, controller), joint)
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
                        flierprops={"markersize": 2.5, "alpha": 0.5},
                        medianprops={"color": "black", "linewidth": 1.5})
        for patch, c in zip(bp["boxes"], names, strict=True):
            patch.set_facecolor(CONTROLLER_COLORS.get(c, "0.7"))
            patch.set_alpha(0.55)
        # one word per line: the labels stay inside their own box's slot, horizontal
        ax.set_xticks(range(1, len(names) + 1),
                      [CONTROLLER_LABELS.get(c, c).replace(" ", "\n") for c in names])
        ax.tick_params(axis="x", labelsize=8.5)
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
        ``{parameter: rho}`` in :data:`PARAM_NAMES <ptsmc.problem.plant.PLANT_FIELDS>` order (NaN if
        the metric is constant).
    """
    y = select_joint(result.metric(metric, controller), joint)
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
    y = select_joint(result.metric(metric, controller), joint)
    worst = result.worst(metric, controller, joint, n=n_worst)
    sel = np.flatnonzero(result.select(controller))
    ring = np.isin(sel, worst)
    col = CONTROLLER_COLORS.get(controller, "C0")
    for ax, p in zip(axs, params, strict=True):
        x = result.param(p, controller)
        dense = x.size > 2000  # many samples: smaller, lighter dots show the density
        ax.plot(x, y, ".", color=col, markersize=1.5 if dense else 3, alpha=0.3 if dense else 0.6)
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
        From :func:`ptsmc.analysis.robustness.sweep.gain_sweep`.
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
    fig.get_layout_engine().set(wspace=0.06)  # room between a colour bar's label and the next panel
    axs = fig.subplots(1, len(metrics), squeeze=False, sharey=True)[0]
    for k, (ax, m) in enumerate(zip(axs, metrics, strict=True)):
        v = select_joint(sweep.metric(m)[phi_index], joint)
        pos = v[np.isfinite(v) & (v > 0)]
        norm = LogNorm(pos.min(), pos.max()) if pos.size and pos.max() > pos.min() else None
        im = ax.pcolormesh(np.arange(sweep.h.size + 1) - 0.5, np.arange(sweep.kp.size + 1) - 0.5,
                           v, norm=norm, cmap="viridis", shading="flat")
        ax.set_xticks(range(sweep.h.size), [f"{x:g}" for x in sweep.h])
        ax.set_yticks(range(sweep.kp.size), [f"{x:g}" for x in sweep.kp])
        ax.set_xlabel(r"switching gain $h$ [N m]")
        if k == 0:
            ax.set_ylabel(r"proportional gain $k_p$ [N m/rad]")
        ax.set_title(f"({'abcdefgh'[k]}) {METRIC_LABELS[m]}", fontsize=9, loc="left")
        fig.colorbar(im, ax=ax, label=f"[{METRIC_UNIT[m]}]")
        if mark is not None and mark[0] in sweep.kp and mark[1] in sweep.h:
            a, b = mark
            ax.plot(list(sweep.h).index(b), list(sweep.kp).index(a), marker="*",
                    markersize=14, color="white", markeredgecolor="black", linestyle="none",
                    label=f"{mark_label} (kp = {a:g}, h = {b:g})")
    # the mark is named in the title: a legend inside the axes would hide grid cells
    named = "" if mark is None else (f"\nwhite star: {mark_label}, $k_p$ = {mark[0]:g}, "
                                     f"$h$ = {mark[1]:g}")
    fig.suptitle(rf"Proposed law over $(k_p, h)$, $\phi$ = {sweep.phi[phi_index]:g} rad/s, "
                 f"scenario '{sweep.scenario}'" + named)
    return fig


def phi_tradeoff_figure(sweeps: dict[str, GainSweep], kp_index: int = 0, h_index: int = 0,
                        x: str = "rms", y: str = "chattering",
                        mark_phi: float | None = None) -> Figure:
    r"""Tracking against chattering as the boundary layer phi of eq. (8) grows, per scenario.

    Three axes: (a) metric ``x`` against phi, (b) metric ``y`` against phi, (c) ``y`` against
    ``x`` (the trade-off curve), its ends labelled with their phi and an arrow in the direction
    of growing phi (labelling every point would stack the labels where the points bunch up;
    (a) and (b) give every phi). One line style and marker per scenario, so the curves stay
    apart in greyscale. Both metrics: the worse joint at ``(kp_index, h_index)`` of each sweep.

    Parameters
    ----------
    sweeps : dict of str to GainSweep
        One sweep over phi per scenario (label -> sweep), the same kp and h grid.
    kp_index, h_index : int
        The grid point shown.
    x, y : str
        Metric names (``METRIC_NAMES``).
    mark_phi : float, optional
        A phi [rad/s] to mark with a dotted line in (a) and (b), e.g. the data's
        (``law.phi``); nothing is marked by default.

    Returns
    -------
    matplotlib.figure.Figure
        Axes (a), (b), (c) in that order.
    """
    fig = Figure(figsize=(10.0, 3.8), layout="constrained")
    ax_x, ax_y, ax_t = fig.subplots(1, 3)
    styles = (("#0072B2", "-", "o"), ("#D55E00", "--", "s"), ("#009E73", ":", "^"))
    for k, (name, sw) in enumerate(sweeps.items()):
        col, ls, mk = styles[k % len(styles)]
        xv = sw.worse_joint(x)[:, kp_index, h_index]
        yv = sw.worse_joint(y)[:, kp_index, h_index]
        st = {"color": col, "linestyle": ls, "marker": mk, "markerfacecolor": "white",
              "label": f"scenario '{name}'"}
        ax_x.plot(sw.phi, xv, **st)
        ax_y.plot(sw.phi, yv, **st)
        ax_t.plot(xv, yv, **st)
        for i, (dx, dy), ha in ((0, (6, 6), "left"), (-1, (-6, -12), "right")):
            ax_t.annotate(rf"$\phi$ = {sw.phi[i]:g}", (xv[i], yv[i]), textcoords="offset points",
                          xytext=(dx, dy), ha=ha, fontsize=8, color=col)
        if xv.size > 1:
            m = xv.size // 2
            ax_t.annotate("", (xv[m], yv[m]), (xv[m - 1], yv[m - 1]),
                          arrowprops={"arrowstyle": "->", "color": col, "lw": 1.4})
    sw = next(iter(sweeps.values()))
    for ax in (ax_x, ax_y):
        ax.set_xscale("log")
        ax.set_xlabel(r"boundary layer $\phi$ [rad/s]")
        if mark_phi is not None:
            ax.axvline(mark_phi, color="0.5", linestyle=":", linewidth=1.0)
            ax.text(mark_phi, 1.0, r" paper $\phi$", transform=ax.get_xaxis_transform(),
                    fontsize=7, va="top", color="0.35")
    ax_x.set_ylabel(_label(x))
    ax_y.set_ylabel(_label(y))
    ax_t.set_xlabel(_label(x))
    ax_t.set_ylabel(_label(y))
    for ax, letter in zip((ax_x, ax_y, ax_t), "abc", strict=True):
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
        ax.set_title(f"({letter})", loc="left", fontsize=9)
    ax_t.set_xscale("log")
    ax_t.margins(0.15)
    ax_x.legend(loc="best", fontsize=8)
    fig.suptitle(rf"Boundary layer trade-off, proposed law $k_p$ = {sw.kp[kp_index]:g}, "
                 rf"$h$ = {sw.h[h_index]:g}", fontsize=11)
    return fig


def robustness_map_figure(rmap, mark: tuple[float, float] | None = None,
                          mark_label: str = "the paper's gains") -> Figure:
    r"""Map the proposed law over (kp, h): (a) RMS error, (b) chattering, (c) stream spread.

    (a) and (b): the worst over the noise streams of the worse joint, log colour scale with
    labelled contour lines (readable in greyscale); (c): the spread of the RMS error over the
    streams, (max - min) / max, which says how much of (a) is one noise draw's accident. The
    point ``mark`` (e.g. the Remark 3 gains of the data) is a white star.

    Parameters
    ----------
    rmap : RobustnessMap
        From :func:`ptsmc.analysis.robustness.map.robustness_map`.
    mark : pair of float, optional
        A (kp, h) point to mark, e.g. ``(law.kp[0], law.h[0])``; nothing is marked by default.
    mark_label : str
        What the mark is, for the title.

    Returns
    -------
    matplotlib.figure.Figure
        Axes (a), (b), (c), then their colour bars.
    """
    from matplotlib.colors import Normalize

    fig = Figure(figsize=(11.0, 3.9), layout="constrained")
    fig.get_layout_engine().set(wspace=0.06)  # room between a colour bar's label and the next panel
    axs = fig.subplots(1, 3, sharey=True)
    fields = ((rmap.worst("rms"), "rms", "worst over streams"),
              (rmap.worst("chattering"), "chattering", "worst over streams"),
              (rmap.stream_spread("rms"), None, "spread over streams"))
    for ax, (v, m, what), letter in zip(axs, fields, "abc", strict=True):
        pos = v[np.isfinite(v) & (v > 0)]
        if m is None:
            norm = Normalize(0.0, max(float(np.nanmax(v)), 1e-12))
            label = "(max - min) / max [-]"
            cmap = "cividis"
        else:
            norm = LogNorm(pos.min(), pos.max()) if pos.size and pos.max() > pos.min() else None
            label = f"[{METRIC_UNIT[m]}]"
            cmap = "viridis"
        im = ax.pcolormesh(rmap.h, rmap.kp, v, norm=norm, cmap=cmap, shading="nearest")
        if rmap.h[0] > 0:  # a geometric grid of h reads best on a log axis
            ax.set_xscale("log")
        fig.colorbar(im, ax=ax, label=label, shrink=0.95)
        if m is not None and norm is not None:
            lv = np.unique(np.round(np.geomspace(norm.vmin, norm.vmax, 6)[1:-1], 12))
            cs = ax.contour(rmap.h, rmap.kp, v, levels=lv, colors="white", linewidths=0.8)
            ax.clabel(cs, fontsize=7, fmt=lambda x: f"{x:.2g}")
        if mark is not None:
            ax.plot(mark[1], mark[0], marker="*", markersize=14, color="white",
                    markeredgecolor="black", linestyle="none")
        ax.set_xlabel(r"switching gain $h$ [N m]")
        ax.set_title(f"({letter}) {METRIC_LABELS.get(m, 'RMS error')}, {what}", fontsize=9,
                     loc="left")
    axs[0].set_ylabel(r"proportional gain $k_p$ [N m/rad]")
    fig.suptitle(rf"Proposed law over {rmap.kp.size} x {rmap.h.size} (kp, h), "
                 rf"$\phi$ = {rmap.phi:g} rad/s, scenario '{rmap.scenario}', "
                 f"{rmap.streams} noise streams ({rmap.kp.size * rmap.h.size * rmap.streams:,} "
                 "closed loops, worse joint)"
                 + ("" if mark is None else "\n" + rf"white star: {mark_label}, "
                    rf"$k_p$ = {mark[0]:g}, $h$ = {mark[1]:g}"), fontsize=10)
    return fig
