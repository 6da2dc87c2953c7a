r"""Figures of the audit (notebooks 03 and 02).

The sliding variable against its boundary layer, the phase portrait, where condition (18)'s chain
loses finiteness, the chattering indices against the step, and the model-free experiment.

Every function returns a :class:`matplotlib.figure.Figure` (no pyplot state); lines differ by
style and marker as well as colour, so the figures read in greyscale.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure

from ptsmc._util.validate import positive_float
from ptsmc.figures.style import SCREEN_DPI

__all__ = [
    "reaching_end",
    "sliding_band_figure",
    "phase_portrait_figure",
    "coupling_radius_figure",
    "reaching_region_figure",
    "chattering_step_figure",
    "model_free_figure",
]

_STYLES = ("-", "--", "-.", ":")
_MARKERS = ("o", "s", "^", "D")
_GREYS = ("0.0", "0.35", "0.55", "0.7")


def reaching_end(t, s, phi: float) -> np.ndarray:
    """Per joint, the first time [s] at which ``|s_i| <= phi`` (``t[0]`` if it starts inside).

    Parameters
    ----------
    t : array_like, shape (T,)
    s : array_like, shape (T, 2)
        Sliding variable s = e' + c e (eq. 7) [rad/s].
    phi : float
        Boundary-layer width [rad/s], > 0.

    Returns
    -------
    ndarray, shape (2,)
        ``inf`` for a joint that never enters the layer.
    """
    t = np.asarray(t, float)
    s = np.asarray(s, float).reshape(t.size, -1)
    phi = positive_float(phi, "phi")
    inside = np.abs(s) <= phi
    return np.array([t[np.argmax(inside[:, j])] if inside[:, j].any() else np.inf
                     for j in range(s.shape[1])])


def sliding_band_figure(t, s, phi: float, *, t_max: float | None = None,
                        labels: Sequence[str] = ("link 1", "link 2"),
                        title: str | None = None) -> Figure:
    r"""``s_i(t)`` (symlog axis) against the boundary layer ``|s| <= phi``, reaching phase shaded.

    Replaces a log plot of ``V = s^2/2``, which runs down to 1e-300 where s is exactly 0. The
    symlog axis is linear within ``phi/50`` of zero and logarithmic outside, so the entry into
    the layer and the small residual ``s`` inside it are both visible.

    Parameters
    ----------
    t : array_like, shape (T,)
        Time [s].
    s : array_like, shape (T, 2)
        Sliding variable (eq. 7) [rad/s].
    phi : float
        Boundary layer [rad/s].
    t_max : float, optional
        Right end of the time axis [s].
    labels : sequence of str
        Joint names for the axis labels.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    t = np.asarray(t, float)
    s = np.asarray(s, float).reshape(t.size, -1)
    t_end = reaching_end(t, s, phi)
    fig = Figure(figsize=(7.0, 4.8), dpi=SCREEN_DPI, layout="constrained")
    axs = fig.subplots(s.shape[1], 1, sharex=True, squeeze=False)[:, 0]
    for j, ax in enumerate(axs):
        ax.axhspan(-phi, phi, color="0.88", zorder=0, label=rf"boundary layer $|s| \leq \phi$ = {phi:g}")
        ax.axhline(0.0, color="0.5", linewidth=0.6)
        if np.isfinite(t_end[j]) and t_end[j] > t[0]:
            ax.axvspan(t[0], t_end[j], color="0.7", alpha=0.5, hatch="//", fill=False,
                       label=f"reaching phase (until {t_end[j]:.3g} s)")
        elif np.isfinite(t_end[j]):
            ax.text(0.99, 0.92, "starts inside the layer: no reaching phase",
                    transform=ax.transAxes, ha="right", va="top", fontsize="small")
        ax.plot(t, s[:, j], color="black", linewidth=1.2, label=f"$s_{j + 1}(t)$")
        ax.set_yscale("symlog", linthresh=phi / 50)
        top = max(float(np.abs(s[:, j]).max()), phi) * 2
        ticks = [x for x in phi * 10.0 ** np.arange(1, -2, -1, dtype=float) if x <= top]
        ax.set_yticks([-x for x in ticks] + [0.0] + ticks[::-1],
                      [f"{-x:.3g}" for x in ticks] + ["0"] + [f"{x:.3g}" for x in ticks[::-1]])
        ax.set_ylim(-top, top)
        ax.set_ylabel(f"$s_{j + 1}$ [rad/s]\n({labels[j] if j < len(labels) else j})")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small", loc="lower right")
    axs[-1].set_xlabel("time [s]")
    if t_max is not None:
        axs[-1].set_xlim(t[0], t_max)
    fig.suptitle(title or r"Sliding variable $s = \dot e + c\,e$ and the boundary layer")
    return fig


def phase_portrait_figure(e, de, c, phi: float, *, t=None,
                          labels: Sequence[str] = ("link 1", "link 2"),
                          title: str | None = None) -> Figure:
    r"""Draw the canonical sliding-mode picture: ``(e_i, e_i')`` per joint, with the sliding line.

    Draws the sliding line ``s = e' + c e = 0``, the boundary layer ``|e' + c e| <= phi`` (shaded
    band between two parallel lines), the trajectory's reaching phase (before it first enters the
    band: solid, thick) and its sliding phase (dashed), the start (circle) and the end (square).

    Parameters
    ----------
    e, de : array_like, shape (T, 2)
        Tracking error [rad] and its rate [rad/s] (eq. 5-6).
    c : pair of float
        Sliding slopes [1/s] (eq. 7).
    phi : float
        Boundary layer [rad/s].
    t : array_like, shape (T,), optional
        Time [s], to print when the layer is reached.
    labels : sequence of str
        Joint names for the panel titles.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    e = np.asarray(e, float).reshape(-1, 2)
    de = np.asarray(de, float).reshape(-1, 2)
    c = np.broadcast_to(np.asarray(c, float), (2,))
    t = np.arange(e.shape[0], dtype=float) if t is None else np.asarray(t, float)
    s = de + c * e
    t_end = reaching_end(t, s, phi)
    fig = Figure(figsize=(7.6, 3.9), dpi=SCREEN_DPI, layout="constrained")
    axs = fig.subplots(1, 2)
    for j, ax in enumerate(axs):
        x, y = e[:, j], de[:, j]
        k = int(np.searchsorted(t, t_end[j])) if np.isfinite(t_end[j]) else x.size
        xr = max(np.abs(x).max(), phi / c[j] * 0.05) * 1.25
        yr = max(np.abs(y).max(), phi) * 1.25
        xs = np.linspace(-xr, xr, 3)
        ax.fill_between(xs, -c[j] * xs - phi, -c[j] * xs + phi, color="0.88", zorder=0,
                        label=r"boundary layer $|s| \leq \phi$")
        ax.plot(xs, -c[j] * xs, color="0.4", linewidth=1.0, linestyle=":",
                label=rf"sliding line $\dot e = -{c[j]:g}\,e$")
        if k > 0:
            ax.plot(x[:k + 1], y[:k + 1], color="black", linewidth=2.2, label="reaching phase")
        if k < x.size:
            ax.plot(x[k:], y[k:], color="0.3", linewidth=1.0, linestyle="--",
                    label="in the layer")
        ax.plot(x[0], y[0], "o", color="black", markerfacecolor="white", label="start")
        ax.plot(x[-1], y[-1], "s", color="black", markersize=4, label="end")
        ax.set_xlim(-xr, xr)
        ax.set_ylim(-yr, yr)
        ax.set_xlabel(f"$e_{j + 1}$ [rad]")
        ax.set_ylabel(rf"$\dot e_{j + 1}$ [rad/s]")
        when = ("starts in the layer" if np.isfinite(t_end[j]) and k == 0 else
                f"layer reached at {t_end[j]:.3g} s" if np.isfinite(t_end[j]) else "never reached")
        ax.set_title(f"{labels[j] if j < len(labels) else j}: {when}", fontsize="medium")
        ax.grid(True, alpha=0.3)
        ax.ticklabel_format(axis="x", style="sci", scilimits=(-2, 2))
    axs[0].legend(fontsize="x-small", loc="lower left")
    fig.suptitle(title or "Phase portrait: error and its rate, with the sliding line")
    return fig


def coupling_radius_figure(radius: Mapping, *, q2_band=None, title: str | None = None) -> Figure:
    r"""Spectral radius of (18)'s h-to-h gain against q2 (:func:`ptsmc.theorem1.coupling_radius`).

    Above 1 no finite h satisfies the a-priori chain.

    Parameters
    ----------
    radius : mapping
        :func:`ptsmc.theorem1.coupling_radius`: ``q2``, ``paper``, ``exact``.
    q2_band : pair of float, optional
        (low, high) [rad], shaded: the range the reference visits.
    title : str, optional
        Axes title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    q2 = np.asarray(radius["q2"], float)
    fig = Figure(figsize=(6.6, 3.6), dpi=SCREEN_DPI, layout="constrained")
    ax = fig.subplots()
    if q2_band is not None:
        ax.axvspan(*q2_band, color="0.88", zorder=0, label="q2 range of the reference (+- e_max)")
    ax.plot(q2, radius["paper"], color="black", linestyle="-", linewidth=1.6,
            label="(18) with Assumption 1's bounds (as printed)")
    ax.plot(q2, radius["exact"], color="0.35", linestyle="--", linewidth=1.6,
            label="(18) with the state's own m_ij (exact inertia)")
    ax.axhline(1.0, color="black", linewidth=0.8, linestyle=":")
    ax.text(q2[-1], 1.02, "finite h only below 1", ha="right", va="bottom", fontsize="small")
    ax.set_xlabel("$q_2$ [rad]")
    ax.set_ylabel(r"spectral radius $\rho(B)$ of $h \mapsto a + B h$ [-]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small", loc="upper right")
    ax.set_title(title or "Where the chain of condition (18) loses finiteness", fontsize="medium")
    return fig


def reaching_region_figure(constraints: Mapping, h_least, h_paper, *, h_max: float = 120.0,
                           n: int = 97, title: str | None = None) -> Figure:
    r"""Draw the (h1, h2) plane: where the sharper reaching condition holds, its least pair, h.

    Parameters
    ----------
    constraints : mapping
        :func:`ptsmc.theorem1.reaching_constraints`: ``diag`` (S, 2) = W_ii, ``off`` (S, 2) =
        |W_ij| and ``a`` (S, 2); the condition is ``W_ii h_i - |W_ij| h_j > a_i`` at every state.
    h_least, h_paper : pair of float
        The least pair (:func:`ptsmc.theorem1.reaching_lp`) and the paper's gain [N m].
    h_max : float
        Axis range [N m].
    n : int
        Grid points per axis.
    title : str, optional
        Axes title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    hs = np.linspace(0.0, h_max, n)
    H1, H2 = np.meshgrid(hs, hs, indexing="xy")
    d, o, a = (np.asarray(constraints[k], float) for k in ("diag", "off", "a"))
    m1 = np.min(d[:, 0, None] * H1.ravel()[None] - o[:, 0, None] * H2.ravel()[None]
                - a[:, 0, None], axis=0).reshape(H1.shape)
    m2 = np.min(d[:, 1, None] * H2.ravel()[None] - o[:, 1, None] * H1.ravel()[None]
                - a[:, 1, None], axis=0).reshape(H1.shape)
    fig = Figure(figsize=(5.6, 4.6), dpi=SCREEN_DPI, layout="constrained")
    ax = fig.subplots()
    ok = (m1 > 0) & (m2 > 0)
    ax.contourf(H1, H2, ok.astype(float), levels=[0.5, 1.5], colors=["0.85"], hatches=["//"])
    ax.contour(H1, H2, m1, levels=[0.0], colors="black", linestyles="-", linewidths=1.2)
    ax.contour(H1, H2, m2, levels=[0.0], colors="black", linestyles="--", linewidths=1.2)
    ax.plot([], [], color="black", linestyle="-", label="joint 1 margin = 0")
    ax.plot([], [], color="black", linestyle="--", label="joint 2 margin = 0")
    ax.fill_between([], [], color="0.85", hatch="//", label="both joints reach (sufficient)")
    ax.plot(*h_least, "o", color="black", markerfacecolor="white",
            label=f"least pair ({h_least[0]:.3g}, {h_least[1]:.3g})")
    ax.plot(*h_paper, "X", color="black", markersize=9,
            label=f"paper's h = ({h_paper[0]:g}, {h_paper[1]:g})")
    ax.set_xlabel("$h_1$ [N m]")
    ax.set_ylabel("$h_2$ [N m]")
    ax.set_xlim(0, h_max)
    ax.set_ylim(0, h_max)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small", loc="upper left")
    ax.set_title(title or "Sharper reaching condition: the gains that pass", fontsize="medium")
    return fig


def chattering_step_figure(steps, old: Mapping, new: Mapping, *, bandwidth: float,
                           title: str | None = None) -> Figure:
    r"""Both chattering indices against the step, per controller (log-log).

    Parameters
    ----------
    steps : array_like, shape (S,)
        RK4 steps [s].
    old, new : mapping
        Controller label -> array (S,): the sampled-torque index ``chattering`` and the
        actuator-filtered ``chattering_bw`` [N m/s], at ``steps``.
    bandwidth : float
        The actuator cut-off of ``new`` [Hz] (for the legend).
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    steps = np.asarray(steps, float)
    fig = Figure(figsize=(7.6, 3.9), dpi=SCREEN_DPI, layout="constrained")
    axs = fig.subplots(1, 2, sharey=True)
    for ax, data, name in ((axs[0], old, "sampled torque (old index)"),
                           (axs[1], new, f"through a {bandwidth:g} Hz actuator (chattering_bw)")):
        for k, (lab, v) in enumerate(data.items()):
            # hollow larger markers behind a small filled first one, drawn on top: equal values
            # (e.g. two smooth laws at the same index) stay visible as nested markers
            ax.loglog(steps * 1e3, np.asarray(v, float), linestyle=_STYLES[k % 4],
                      marker=_MARKERS[k % 4], color=_GREYS[k % 4], label=lab,
                      markersize=9 if k else 5, markerfacecolor=_GREYS[k % 4] if k == 0 else "white",
                      zorder=10 - k)
        ax.set_xlabel("RK4 step dt [ms]")
        ax.set_title(name, fontsize="medium")
        ax.grid(True, which="both", alpha=0.3)
        ax.set_xticks(steps * 1e3, [f"{x * 1e3:g}" for x in steps])
        ax.minorticks_off()
        ax.invert_xaxis()
    axs[0].set_ylabel("total variation of the torque per second [N m/s]")
    fig.legend(*axs[0].get_legend_handles_labels(), fontsize="small", loc="outside lower center",
               ncol=len(old))
    fig.suptitle(title or "Chattering index against the step")
    return fig


def model_free_figure(arms: Sequence[str], rms: Mapping, *, limit: float,
                      title: str | None = None) -> Figure:
    r"""RMS error after the transient per arm and controller (log axis), with the accuracy limit.

    Parameters
    ----------
    arms : sequence of str
        Arm names (x axis).
    rms : mapping
        Controller label -> array (len(arms), 2): RMS error per arm and link [rad]; ``inf`` or
        NaN for a run that diverged (drawn at the top as a cross).
    limit : float
        The ``negligible_error`` threshold [rad].
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = Figure(figsize=(8.0, 4.6), dpi=SCREEN_DPI, layout="constrained")
    axs = fig.subplots(2, 1, sharex=True)
    x = np.arange(len(arms))
    allv = np.concatenate([np.asarray(v, float).ravel() for v in rms.values()])
    fin = allv[np.isfinite(allv) & (allv > 0)]
    top = fin.max() * 3 if fin.size else 1.0
    floor = limit * 1e-4          # values below are drawn on the floor as a down triangle
    for j, ax in enumerate(axs):
        for k, (lab, v) in enumerate(rms.items()):
            v = np.asarray(v, float)[:, j]
            off = (k - (len(rms) - 1) / 2) * 0.2
            good = np.isfinite(v) & (v >= floor)
            low = np.isfinite(v) & (v < floor)
            ax.semilogy(x[good] + off, v[good], linestyle="none", marker=_MARKERS[k % 4],
                        color=_GREYS[k % 4], markerfacecolor="white" if k else _GREYS[k % 4],
                        label=lab)
            if low.any():
                ax.semilogy(x[low] + off, np.full(low.sum(), floor), linestyle="none", marker="v",
                            color=_GREYS[k % 4], label=f"{lab}: below {floor:g} rad")
            good = np.isfinite(v)
            if (~good).any():
                ax.semilogy(x[~good] + off, np.full((~good).sum(), top), linestyle="none",
                            marker="x", color=_GREYS[k % 4],
                            label=f"{lab}: diverged" if j == 0 else None)
        ax.axhline(limit, color="black", linestyle=":", linewidth=1.0,
                   label=f"accuracy limit {limit:g} rad")
        ax.set_ylim(floor / 2, top * 2)
        ax.set_ylabel(f"RMS $e_{j + 1}$ [rad]")
        ax.grid(True, which="both", alpha=0.3)
    h, lab = axs[0].get_legend_handles_labels()
    h1, lab1 = axs[1].get_legend_handles_labels()
    seen = dict(zip(lab, h, strict=True))
    seen.update({a: b for b, a in zip(h1, lab1, strict=True) if a not in seen})
    fig.legend(list(seen.values()), list(seen), fontsize="x-small", ncol=3, loc="outside lower center")
    axs[1].set_xticks(x, list(arms), rotation=30, ha="right", fontsize="small")
    fig.suptitle(title or "The same gains on arms the paper did not test")
    return fig
