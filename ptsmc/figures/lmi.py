"""Figures of the LMI notebooks (03, 04): poles, Lyapunov functions, the perturbation ratio."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure

from ptsmc.figures.style import LINE_WIDTH, SCREEN_DPI, SERIES_DASHES

__all__ = [
    "pole_figure",
    "lyapunov_figure",
    "ratio_figure",
]


def pole_figure(poles: Mapping[str, np.ndarray], title: str | None = None,
                symlog: bool = False) -> Figure:
    """Poles in the complex s-plane, one marker set per entry; the imaginary axis in black.

    Parameters
    ----------
    poles : mapping label -> array_like of complex
        E.g. ``{"A_new, kp = 5": ct.ss(A, ...).poles()}``.
    symlog : bool
        Symmetric-log real axis (for poles spread over decades, e.g. -5 and -1.6e3).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = Figure(figsize=(6.4, 4.2), dpi=SCREEN_DPI, layout="constrained")
    ax = fig.subplots()
    markers = "xo+sd^v"
    for k, (lab, p) in enumerate(poles.items()):
        p = np.atleast_1d(np.asarray(p, complex))
        ax.plot(p.real, p.imag, linestyle="none", marker=markers[k % len(markers)],
                markersize=9, markerfacecolor="none", markeredgewidth=1.6, label=lab)
    ax.axvline(0.0, color="black", linewidth=1.0)
    ax.axhline(0.0, color="0.5", linewidth=0.6)
    if symlog:
        ax.set_xscale("symlog", linthresh=1.0)
    ax.set_xlabel(r"Re $s$ [1/s]")
    ax.set_ylabel(r"Im $s$ [rad/s]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    fig.suptitle(title or "Poles")
    return fig


def lyapunov_figure(t, V, dV, labels: Sequence[str] = ("link 1", "link 2"),
                    band: float | None = None, title: str | None = None) -> Figure:
    r"""V_i = s_i^2/2 (log scale) and V_i' along a trajectory, eq. (15)-(17).

    Parameters
    ----------
    t : array_like, shape (T,)
        Time [s].
    V, dV : array_like, shape (T, k)
        V_i [rad^2/s^2] and V_i' [rad^2/s^3] per column.
    band : float, optional
        Level of V at the boundary layer, phi^2 / 2, drawn dotted.

    Returns
    -------
    matplotlib.figure.Figure
    """
    t = np.asarray(t, float)
    V = np.asarray(V, float).reshape(t.size, -1)
    dV = np.asarray(dV, float).reshape(t.size, -1)
    fig = Figure(figsize=(7.0, 5.2), dpi=SCREEN_DPI, layout="constrained")
    axs = fig.subplots(2, 1, sharex=True)
    for k in range(V.shape[1]):
        lab = labels[k] if k < len(labels) else f"column {k}"
        st = {"linewidth": LINE_WIDTH, "label": lab, "color": f"C{k}",
              "linestyle": SERIES_DASHES[k % len(SERIES_DASHES)]}
        axs[0].semilogy(t, np.maximum(V[:, k], 1e-300), **st)
        axs[1].plot(t, dV[:, k], **st)
    if band is not None:
        axs[0].axhline(band, color="black", linestyle=":", label=r"$\phi^2/2$ (boundary layer)")
    axs[1].axhline(0.0, color="black", linewidth=0.6)
    axs[0].set_ylabel(r"$V_i = s_i^2/2$ [rad$^2$/s$^2$]")
    axs[1].set_ylabel(r"$\dot V_i = s_i \dot s_i$ [rad$^2$/s$^3$]")
    axs[1].set_xlabel("time [s]")
    for ax in axs:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
    fig.suptitle(title or "Lyapunov function along the trajectory")
    return fig


def ratio_figure(t, ratio, gamma: float, labels: Sequence[str] | None = None,
                 title: str | None = None) -> Figure:
    r"""Measured ||g(x)|| / ||x|| along simulations against the certified gamma of eq. (35).

    Parameters
    ----------
    t : array_like, shape (T,)
        Time [s].
    ratio : array_like, shape (T,) or (T, k)
        The measured ratio [1/s] per trajectory (columns).
    gamma : float
        The certified bound [1/s], drawn dashed.

    Returns
    -------
    matplotlib.figure.Figure
    """
    t = np.asarray(t, float)
    ratio = np.asarray(ratio, float).reshape(t.size, -1)
    fig = Figure(figsize=(7.0, 3.6), dpi=SCREEN_DPI, layout="constrained")
    ax = fig.subplots()
    for k in range(ratio.shape[1]):
        lab = labels[k] if labels is not None and k < len(labels) else None
        ax.semilogy(t, ratio[:, k], linewidth=LINE_WIDTH, color=f"C{k}", label=lab,
                    linestyle=SERIES_DASHES[k % len(SERIES_DASHES)])
    ax.axhline(gamma, color="black", linestyle="--", label=rf"certified $\gamma$ = {gamma:.3g}")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(r"$\|g(x)\| / \|x\|$ [1/s]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    fig.suptitle(title or r"Perturbation ratio against the certified $\gamma$")
    return fig
