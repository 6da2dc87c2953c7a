"""Figures of the sampled-data study (notebook 08): the z-plane, stability against rate, limit cycles.

Same conventions as :mod:`ptsmc.figures.paper`: each function builds and returns a
:class:`matplotlib.figure.Figure` (no ``pyplot`` state), one colour per controller plus one
marker per controller so that the curves stay apart in greyscale, solid lines without and dashed
lines with the one-sample computation delay, every axis labelled with quantity and unit.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure

from ptsmc._util.validate import joint
from ptsmc.analysis.digital import Q2_GRID, RateSweep, StabilityLimit, discrete_poles, spectral_radii
from ptsmc.figures.style import CONTROLLER_COLORS
from ptsmc.problem.controllers import CONTROLLER_LABELS, Controller
from ptsmc.problem.plant import Plant

__all__ = ["CONTROLLER_MARKERS", "DELAY_STYLES", "data_rate", "z_plane_figure", "radius_figure",
           "rate_sweep_figure", "limit_cycle_figure"]

#: one marker per controller (greyscale-readable beside the colours)
CONTROLLER_MARKERS = {"proposed": "o", "ctc": "s", "smc": "^", "pdsmc": "D", "zero": "x"}
#: line style per computation delay [samples]
DELAY_STYLES = {0: "-", 1: "--"}
_DELAY_NAMES = {0: "no delay", 1: "one-sample delay"}


def data_rate() -> float:
    """Return the sample rate [Hz] of the packaged ``[digital]`` scenario, 1 / control_period.

    Returns
    -------
    float
    """
    from ptsmc.problem.dataset import load_dataset

    return 1.0 / load_dataset().scenario("digital").control_period


def _rate(mark_rate):
    return data_rate() if mark_rate is None else float(mark_rate)


def z_plane_figure(plant: Plant, controller: Controller, q2: float,
                   rates: Sequence[float], mark_rate: float | None = None) -> Figure:
    """Poles of the sampled linear loop in the z-plane as the rate drops, without and with delay.

    One panel per delay; the unit circle (the stability boundary); each pole's shade is its
    sample rate (colour bar, a map whose lightness is monotonic, so it reads in greyscale); the
    poles at ``mark_rate`` are drawn as large open stars.

    Parameters
    ----------
    plant : Plant
        The arm as it really is.
    controller : Controller
        Its linear region is :meth:`Controller.stiffness`.
    q2 : float
        Elbow angle [rad].
    rates : sequence of float
        Sample rates [Hz].
    mark_rate : float, optional
        The rate [Hz] whose poles (or line) are marked; default the packaged ``[digital]``
        scenario's (:func:`data_rate`), the one source of the controller's rate.

    Returns
    -------
    matplotlib.figure.Figure
    """
    rates = np.sort(np.asarray(rates, float))[::-1]
    fig = Figure(figsize=(9.5, 4.2), layout="constrained")
    axs = fig.subplots(1, 2)
    th = np.linspace(0, 2 * np.pi, 400)
    norm = {"vmin": np.log10(rates.min()), "vmax": np.log10(rates.max()), "cmap": "cividis"}
    sc = None
    for ax, delay in zip(axs, (0, 1), strict=True):
        ax.plot(np.cos(th), np.sin(th), color="black", lw=1.0, label="unit circle |z| = 1")
        for f in rates:
            z = discrete_poles(plant, controller, q2, 1.0 / f, delay)
            sc = ax.scatter(z.real, z.imag, c=np.full(z.size, np.log10(f)), s=18,
                            edgecolors="black", linewidths=0.3, **norm)
        z = discrete_poles(plant, controller, q2, 1.0 / _rate(mark_rate), delay)
        ax.scatter(z.real, z.imag, marker="*", s=170, facecolors="none", edgecolors="black",
                   linewidths=1.1, label=f"poles at {_rate(mark_rate):g} Hz")
        ax.set_aspect("equal")
        ax.set_xlim(-1.7, 1.3)
        ax.set_ylim(-1.5, 1.5)
        ax.axhline(0, color="0.8", lw=0.6, zorder=0)
        ax.axvline(0, color="0.8", lw=0.6, zorder=0)
        ax.set_xlabel("Re z [-]")
        ax.set_ylabel("Im z [-]")
        ax.set_title(f"{CONTROLLER_LABELS.get(controller.name, controller.name)}, "
                     f"{_DELAY_NAMES[delay]}, q2 = {q2:.2g} rad", fontsize=10)
        ax.legend(loc="lower left", fontsize=8)
    cb = fig.colorbar(sc, ax=axs, shrink=0.8)
    ticks = [t for t in (100, 200, 500, 1000, 2000, 5000, 10000, 20000)
             if rates.min() <= t <= rates.max()]
    cb.set_ticks(np.log10(ticks), labels=[f"{t:g}" for t in ticks])
    cb.set_label("sample rate [Hz]")
    return fig


def radius_figure(plant: Plant, controllers: Mapping[str, Controller], rates: Sequence[float],
                  limits: Sequence[StabilityLimit] = (), mark_rate: float | None = None,
                  q2_grid: Sequence[float] = Q2_GRID) -> Figure:
    """Spectral radius of each law's sampled linear loop, worst over q2, against the sample rate.

    Solid: no delay; dashed: one-sample delay. Above the line |z| = 1 the loop is unstable. The
    crossing points of ``limits`` (:func:`ptsmc.analysis.digital.stability_limits`) are marked.

    Parameters
    ----------
    plant : Plant
        The arm as it really is.
    controllers : mapping name -> Controller, or sequence of Controller
        The laws.
    rates : sequence of float
        Sample rates [Hz].
    limits : sequence of StabilityLimit
        From :func:`ptsmc.analysis.digital.stability_limits`, marked on the figure.
    mark_rate : float, optional
        The rate [Hz] whose poles (or line) are marked; default the packaged ``[digital]``
        scenario's (:func:`data_rate`), the one source of the controller's rate.
    q2_grid : sequence of float
        Elbow angles [rad].

    Returns
    -------
    matplotlib.figure.Figure
    """
    rates = np.sort(np.asarray(rates, float))
    fig = Figure(figsize=(9.5, 4.2), layout="constrained")
    ax = fig.subplots()
    for name, ctrl in controllers.items():
        for delay in (0, 1):
            rho = spectral_radii(plant, ctrl, 1.0 / rates, delay, q2_grid).max(axis=1)
            ax.plot(rates, rho, DELAY_STYLES[delay], color=CONTROLLER_COLORS.get(name),
                    marker=CONTROLLER_MARKERS.get(name), markevery=6, markersize=5, lw=1.2,
                    label=f"{CONTROLLER_LABELS.get(name, name)}, {_DELAY_NAMES[delay]}")
    for lim in limits:
        if lim.controller in controllers:
            ax.plot(lim.rate, 1.0, marker=CONTROLLER_MARKERS.get(lim.controller),
                    color="black", markersize=7, markerfacecolor="white", zorder=5)
    ax.axhline(1.0, color="black", lw=1.0)
    mark_rate = _rate(mark_rate)
    ax.axvline(mark_rate, color="0.5", lw=0.8, ls=":")
    ax.text(mark_rate * 1.03, 0.86, f"{mark_rate:g} Hz", fontsize=8, color="0.3")
    ax.set_xscale("log")
    ax.set_ylim(0.8, 2.0)
    ax.set_xlabel("sample rate [Hz]")
    ax.set_ylabel("spectral radius, worst over q2 [-]")
    ax.set_title("sampled linear loop: unstable above 1 (open markers: the lowest stable rate)",
                 fontsize=10)
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig


def rate_sweep_figure(sweeps: Sequence[RateSweep], limits: Sequence[StabilityLimit] = ()) -> Figure:
    """Nonlinear simulation against the sample rate: RMS tracking error and chattering per joint.

    One line per sweep (solid: no delay, dashed: delay), the continuous-time law's value as a
    dotted horizontal line, the linear stability limit of the same law and delay as a vertical
    grey line of the same style. The chattering index (total variation of the torque per second)
    shows a limit cycle at once; diverged runs are marked with crosses.

    Parameters
    ----------
    sweeps : sequence of RateSweep
        From :func:`ptsmc.analysis.digital.rate_sweep`.
    limits : sequence of StabilityLimit
        From :func:`ptsmc.analysis.digital.stability_limits`, marked on the figure.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.ticker import FixedLocator, NullFormatter

    fig = Figure(figsize=(10.5, 6.0), layout="constrained")
    axs = fig.subplots(2, 2, sharex=True)
    marks = {0: "o", 1: "s"}
    lo = min(sw.rates.min() for sw in sweeps)
    hi = max(sw.rates.max() for sw in sweeps)
    for sw in sweeps:
        ok = ~sw.failed
        for j in range(2):
            for row, (key, vals) in enumerate((("rms", sw.rms), ("chattering", sw.chattering))):
                ax = axs[row, j]
                ax.plot(sw.rates[ok], vals[ok, j], DELAY_STYLES[sw.delay], color="black",
                        marker=marks[sw.delay], markersize=4, markerfacecolor="white",
                        label=f"{CONTROLLER_LABELS.get(sw.controller, sw.controller)}, "
                              f"{_DELAY_NAMES[sw.delay]}")
                if sw.failed.any():
                    ax.plot(sw.rates[sw.failed], np.full(sw.failed.sum(), np.nanmax(vals[ok, j])),
                            "x", color="black", label="diverged")
                if sw.delay == 0:
                    ax.axhline(sw.continuous[key][j], color="0.45", ls=":", lw=1.2,
                               label="continuous-time law")
    for lim in limits:
        for ax in axs.flat:
            ax.axvline(lim.rate, color="0.6", ls=DELAY_STYLES[lim.delay], lw=1.0)
    ticks = [t for t in (10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000) if lo <= t <= hi]
    for j in range(2):
        axs[0, j].set_ylabel(f"RMS error joint {j + 1}, t > 1 s [rad]")
        axs[1, j].set_ylabel(f"chattering index joint {j + 1} [N m/s]")
        axs[1, j].set_xlabel("sample rate [Hz] (grey verticals: linear stability limit)")
        for ax in axs[:, j]:
            ax.set_yscale("log")
            ax.set_xscale("log")
            ax.xaxis.set_major_locator(FixedLocator(ticks))
            ax.xaxis.set_minor_formatter(NullFormatter())
            ax.set_xticks(ticks, [f"{t:g}" for t in ticks])
            ax.grid(True, which="major", alpha=0.3)
    handles, labels = axs[1, 1].get_legend_handles_labels()
    keep = dict(zip(labels, handles, strict=True))
    axs[0, 0].legend(keep.values(), keep.keys(), fontsize=8, loc="upper right")
    return fig


def limit_cycle_figure(result, window: tuple[float, float], c: Sequence[float],
                       phi: float | None = None, prediction: Mapping | None = None,
                       prediction_joint: int = 2) -> Figure:
    """Plot s = e' + c e and the applied torque over a short window of one recorded run.

    ``phi`` draws the boundary layer +-phi on the s panels; ``prediction`` (from
    :func:`ptsmc.analysis.digital.limit_cycle_prediction`) the predicted amplitude of s on the
    panel of ``prediction_joint``, the joint of the critical mode the prediction describes.

    Parameters
    ----------
    result : SimulationResult
        One recorded run (:func:`ptsmc.analysis.digital.limit_cycle_run`).
    window : tuple of float
        (start, end) of the plotted window [s].
    c : sequence of float
        Sliding slope per joint [1/s].
    phi : float, optional
        Boundary layer [rad/s], drawn as +-phi.
    prediction : mapping, optional
        From :func:`ptsmc.analysis.digital.limit_cycle_prediction`.
    prediction_joint : {1, 2}
        The joint whose s the prediction describes (the fast mode's: 2 for the Table 2 arm,
        whose fast mode is mostly the elbow).

    Returns
    -------
    matplotlib.figure.Figure
    """
    prediction_joint = joint(prediction_joint, "prediction_joint")
    t = result.t
    w = (t >= window[0]) & (t <= window[1])
    s = result.de[0] + np.asarray(c, float) * result.e[0]
    fig = Figure(figsize=(10.5, 4.8), layout="constrained")
    axs = fig.subplots(2, 2, sharex=True)
    tm = (t[w] - window[0]) * 1e3
    for j in range(2):
        ax = axs[0, j]
        ax.plot(tm, s[w, j], color="black", lw=1.0, label="s (simulated)")
        if phi is not None:
            for sign in (1, -1):
                ax.axhline(sign * phi, color="0.5", ls="--", lw=0.9,
                           label="boundary layer +-phi" if sign > 0 else None)
        if prediction is not None and j == prediction_joint - 1 \
                and np.isfinite(prediction.get("s_amplitude", np.nan)):
            for sign in (1, -1):
                ax.axhline(sign * prediction["s_amplitude"], color="0.5", ls=":", lw=1.2,
                           label="describing function" if sign > 0 else None)
            ax.legend(fontsize=8, loc="upper right")
        ax.set_ylabel(f"s{j + 1} [rad/s]")
        ax.grid(True, alpha=0.3)
        ax = axs[1, j]
        ax.step(tm, result.tau[0][w, j], where="post", color="black", lw=1.0)
        ax.set_ylabel(f"applied tau{j + 1} [N m]")
        ax.set_xlabel(f"time after t = {window[0]:g} s [ms]")
        ax.grid(True, alpha=0.3)
    if prediction is None or prediction_joint != 1:
        axs[0, 0].legend(fontsize=8, loc="upper right")
    return fig
