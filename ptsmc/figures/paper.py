r"""The one plotting code path of ptsmc: the paper's figures and the notebooks' teaching plots.

Every function builds and returns a :class:`matplotlib.figure.Figure` created directly (no
``pyplot``): there is no global figure state, nothing to close, and no display is needed (PNG
and PDF files are rendered by the Agg and PDF canvases), so it runs headless in CI. Notebooks show
a returned figure by ending a cell with it (``%matplotlib inline`` registers the PNG formatter
for ``Figure``).

Conventions across all figures
------------------------------
- One style per controller (:data:`CONTROLLER_STYLES`): colour, line style *and* marker, so the
  curves stay apart in greyscale print; the desired trajectory is a thick light-grey line under
  them (:data:`DESIRED_STYLE`).
- Every axis is labelled with quantity and unit.
- Titles say what is shown; the paper's figure number is in the caption printed under the figure
  and in the file name, never in the title.

Paper figures (Mary & Kara 2016, section 6)
--------------------------------------------
======  ===========================================================  ==================================
Fig.    content                                                       files written by ``reproduce``
======  ===========================================================  ==================================
1       the 2-DOF arm on the horizontal plane (drawn from Table 2     ``fig01_schematic.{png,pdf}``
        at qd(0), angle arcs for q1 and q2, the tip path of eq. 67)
2       link 1 under model uncertainty (masses and lengths +10 %)     ``fig02_uncertainty_link1.{png,pdf}``
3       link 2, model uncertainty                                     ``fig03_uncertainty_link2.{png,pdf}``
4       link 1 under feedback noise                                   ``fig04_noise_link1.{png,pdf}``
5       link 2, feedback noise                                        ``fig05_noise_link2.{png,pdf}``
6       "a noise signal": the feedback noise model                    ``fig06_noise_signal.{png,pdf}``
7       link 1 under d(t) = 5 sin 3t N m                              ``fig07_disturbance_link1.{png,pdf}``
8       link 2, external disturbance                                  ``fig08_disturbance_link2.{png,pdf}``
======  ===========================================================  ==================================

Figs. 2-5, 7, 8 (:func:`tracking_figure`) show (a) the position against the desired one, with a
zoom of the first half second, where the controllers differ; (b) the tracking error of every
controller on one linear axis in mrad over the run, and beside it the same errors after the first
second on a linear axis of their own (the transient peaks would otherwise hide the steady state,
which can be decades smaller); (c) one small
torque panel per controller, each on its own scale, so PD-SMC's +-10 N m switching or the
proposed law's +-55 N m band do not hide the others. The paper plots 0-2.5 s or 0-5 s; here
every tracking figure spans the simulated 0-5 s (``data/scenarios.toml``). Fig. 6
(:func:`noise_figure`) shows the project's noise model (uniform on [-A, A], A = 15e-3, held
10 ms) as a short time zoom, its histogram, its autocorrelation and its spectrum, each against
the value the model predicts.
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Arc
from matplotlib.ticker import FuncFormatter

from ptsmc.errors import InputError
from ptsmc.figures.catalogue import FIGURE_FORMATS, PAPER_FIGURES
from ptsmc.figures.style import (
    DESIRED_STYLE,
    DRAW_ORDER,
    LINE_WIDTH,
    SCREEN_DPI,
    controller_style,
    save_figure,
)
from ptsmc.problem.controllers import CONTROLLER_LABELS
from ptsmc.problem.plant import Plant
from ptsmc.problem.reference import Reference
from ptsmc.problem.scenario import Scenario

__all__ = [
    "DESIRED_STYLE",
    "controller_style",
    "tracking_figure",
    "noise_figure",
    "schematic_figure",
    "paper_figure",
    "save_figure",
    "save_paper_figures",
]






# --------------------------------------------------------------------------------------------
# Paper figures
# --------------------------------------------------------------------------------------------


def _check_link(link) -> int:
    if isinstance(link, bool) or link not in (1, 2):
        raise InputError(f"link must be 1 or 2, got {link!r}")
    return int(link)


def _letter(ax, text):
    ax.text(0.008, 0.96, text, transform=ax.transAxes, va="top", ha="left", fontweight="bold",
            fontsize=9, bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 1})


def _caption(fig, text):
    """Print the caption under the figure (a figure x-label, so the layout leaves room)."""
    width = int(fig.get_figwidth() * 14)  # characters per line at 8.5 pt
    fig.supxlabel(textwrap.fill(text, width), fontsize=8.5, style="italic")


def _mrad(x, _pos):
    return f"{x * 1e3:g}"


def tracking_figure(result, scenario: str, link: int, controllers: Sequence[str] | None = None,
                    title: str | None = None, t_end: float | None = None,
                    caption: str | None = None, zoom: tuple[float, float] | None = None
                    ) -> Figure:
    r"""Position (a), tracking error (b) and torque (c) of one link: the paper's Figs. 2-5, 7, 8.

    The position q_i of eq. (1) under each controller against qd_i of eq. (67); the error
    e_i = qd_i - q_i (eq. 5); the torque tau_i (eq. 8 for the proposed law). Two columns: the
    whole run on the left, a zoom on the right.

    Parameters
    ----------
    result : SimulationResult
        A batch with recorded trajectories (``record_every >= 1``) holding a row for every
        controller in ``controllers`` in ``scenario``.
    scenario : str
        Scenario name (``"uncertainty"``, ``"noise"``, ``"disturbance"``, ``"nominal"``).
    link : {1, 2}
        The joint shown.
    controllers : sequence of str, optional
        Controller names; default every controller of ``scenario`` in the batch.
    title : str, optional
        Figure title; default names the scenario and link.
    t_end : float, optional
        Last time shown [s]; default the whole run.
    caption : str, optional
        Text printed under the figure (the paper figures put their number here).
    zoom : (float, float), optional
        Time window [s] of the torque zooms; default 0.1 s from the middle of the run, where
        switching and chattering can be seen sample by sample (dots: the recorded samples).

    Returns
    -------
    Figure
        Axes, in order: (a) position over the run, with the legend (a figure legend on top);
        (a) zoom of the first 0.2 s, where the controllers' transients differ; (b) the error
        of every controller on one linear axis in mrad over the run; (b) zoom: the errors
        after the first second (or the second half of a shorter run), linear, scaled to them;
        then per controller, in ``controllers`` order, (c) its torque over the run, scaled to
        the torque after the first 0.25 s (a larger initial peak is named in the panel title),
        and its torque zoom.

    Raises
    ------
    InputError
        ``link`` not 1 or 2, no recorded trajectories, a controller missing in ``scenario``, or
        a ``zoom`` window outside the run.
    """
    j = _check_link(link) - 1
    if result.x.shape[1] == 0:
        raise InputError("result has no recorded trajectories; simulate with record_every >= 1")
    if controllers is None:
        controllers = [r.controller.name for r in result.rows if r.scenario.name == scenario]
        if not controllers:
            raise InputError(f"no row of scenario {scenario!r} in this result")
    rows = {c: result.index(c, scenario) for c in controllers}
    t = result.t
    keep = slice(None) if t_end is None else t <= t_end
    tk = t[keep]
    t_last = float(tk[-1])
    if zoom is None:
        mid = round(t_last / 2, 1)
        zoom = (mid, min(mid + 0.1, t_last))
    z0, z1 = (float(v) for v in zoom)
    if not (tk[0] <= z0 < z1 <= t_last):
        raise InputError(f"zoom must be a window (t0, t1) inside [0, {t_last:g}] s, got {zoom!r}")
    order = [c for c in DRAW_ORDER if c in rows] + [c for c in rows if c not in DRAW_ORDER]
    n_ctrl = len(controllers)
    fig = Figure(figsize=(7.2, 5.2 + 1.3 * n_ctrl), dpi=SCREEN_DPI, layout="constrained")
    gs = fig.add_gridspec(3 + n_ctrl, 2, width_ratios=[3.0, 1.15],
                          height_ratios=[0.12, 1.3, 1.4] + [1.0] * n_ctrl)
    ax_q = fig.add_subplot(gs[1, 0])
    ax_qz = fig.add_subplot(gs[1, 1])
    ax_e = fig.add_subplot(gs[2, 0], sharex=ax_q)
    ax_ez = fig.add_subplot(gs[2, 1])
    ax_tau, ax_tz = [], []
    for k in range(n_ctrl):
        ax_tau.append(fig.add_subplot(gs[3 + k, 0], sharex=ax_q))
        ax_tz.append(fig.add_subplot(gs[3 + k, 1], sharex=ax_tz[0] if ax_tz else None))
    n = link

    # (a) position, and the first 0.2 s
    first = tk <= min(0.2, t_last)
    for ax, sel in ((ax_q, slice(None)), (ax_qz, first)):
        ax.plot(tk[sel], result.qd[keep, j][sel], **DESIRED_STYLE)
        for slot, c in enumerate(order):
            y = result.q[rows[c], keep, j][sel]
            ax.plot(tk[sel], y, **controller_style(c, y.size, slot))
    ax_q.set_ylabel(rf"$q_{n}$ [rad]")
    ax_qz.set_xlim(0.0, float(tk[first][-1]))
    ax_qz.set_title(f"(a) zoom: first {tk[first][-1]:g} s", fontsize=8, loc="left")
    ax_qz.set_xlabel("time [s]", fontsize=8)
    ax_qz.tick_params(labelsize=7)
    ax_leg = fig.add_subplot(gs[0, :])
    ax_leg.axis("off")
    handles, labels = ax_q.get_legend_handles_labels()
    ax_leg.legend(handles, labels, loc="center", ncol=len(order) + 1, fontsize="small",
                  frameon=False, handlelength=3.2, borderaxespad=0.0)

    # (b) error, in mrad, on linear axes: the run, and the part after the transient on its own
    # scale (a symmetric-log axis would turn the sinusoids into square waves)
    late = tk >= min(1.0, t_last / 2)
    errs = [result.e[rows[c], keep, j] for c in order]
    peak_all = max(float(np.max(np.abs(y))) for y in errs)
    peak_late = max(float(np.max(np.abs(y[late]))) for y in errs)
    for slot, (c, y) in enumerate(zip(order, errs, strict=True)):
        ax_e.plot(tk, y, **controller_style(c, y.size, slot))
        ax_ez.plot(tk[late], y[late], **controller_style(c, int(late.sum()), slot))
    for ax, peak in ((ax_e, peak_all), (ax_ez, peak_late)):
        ax.axhline(0.0, color="black", linewidth=0.6)
        ax.yaxis.set_major_formatter(FuncFormatter(_mrad))
        if peak > 0:
            ax.set_ylim(-1.3 * peak, 1.3 * peak)
    ax_e.set_ylabel(rf"$e_{n} = q_{{d{n}}} - q_{n}$ [mrad]", fontsize=9)
    ax_ez.set_xlim(float(tk[late][0]), t_last)
    ax_ez.set_title(f"(b) zoom: after {tk[late][0]:g} s, own scale", fontsize=8, loc="left")
    ax_ez.set_ylabel("[mrad]", fontsize=8)
    ax_ez.tick_params(labelsize=7)

    # (c) one torque row per controller: the run and the zoom
    start = tk >= min(0.25, t_last / 2)
    window = (tk >= z0) & (tk <= z1)
    for ax, axz, c in zip(ax_tau, ax_tz, controllers, strict=True):
        y = result.tau[rows[c], keep, j]
        st = controller_style(c, y.size, order.index(c))
        ax.plot(tk, y, **st)
        axz.plot(tk[window], y[window], color=st["color"], linewidth=LINE_WIDTH, marker=".",
                 markersize=2.5)  # the recorded samples, joined: no hold is implied
        lo, hi = float(y[start].min()), float(y[start].max())
        pad = max(0.08 * (hi - lo), 1e-3 * max(abs(lo), abs(hi), 1.0))
        ax.set_ylim(lo - pad, hi + pad)
        peak = float(y[np.argmax(np.abs(y))])
        name = CONTROLLER_LABELS.get(c, c)
        if peak > hi + pad or peak < lo - pad:
            t_peak = float(tk[np.argmax(np.abs(y))])
            name += f" (initial peak {peak:.3g} N m at t = {t_peak:.2g} s, off scale)"
        ax.set_title(name, fontsize=8.5, pad=2, loc="left")
        ax.set_ylabel(rf"$\tau_{n}$ [N m]", fontsize=9)
        axz.set_xlim(z0, z1)
        axz.tick_params(labelsize=7)
        ax.axhline(0.0, color="black", linewidth=0.5)
    ax_tz[0].set_title(f"(c) zoom: {z0:g}-{z1:g} s", fontsize=8, loc="left")
    ax_tau[-1].set_xlabel("time [s]")
    ax_tz[-1].set_xlabel("time [s]", fontsize=8)
    for ax in [ax_q, ax_qz, ax_e, ax_ez, *ax_tau, *ax_tz]:
        ax.grid(True, alpha=0.3)
    ax_q.set_title("(a)", loc="left", fontsize=9, fontweight="bold", pad=2)
    ax_e.set_title("(b)", loc="left", fontsize=9, fontweight="bold", pad=2)
    ax_tau[0].set_title("(c) " + ax_tau[0].get_title(loc="left"), loc="left", fontsize=8.5,
                        pad=2)
    ax_q.set_xlim(tk[0], t_last)
    for ax in (ax_q, *ax_tau[:-1]):
        ax.tick_params(labelbottom=False)
    for ax in ax_tz[:-1]:
        ax.tick_params(labelbottom=False)
    fig.suptitle(title or f"{scenario}: link {link}")
    if caption:
        _caption(fig, caption)
    return fig


def noise_figure(scenario: Scenario, seed: int = 0, stream: int = 0, duration: float = 200.0,
                 signal: str = "q1", title: str | None = None, caption: str | None = None,
                 zoom: float = 0.2) -> Figure:
    r"""Plot the held feedback noise of a scenario and its statistics: the paper's Fig. 6.

    The noise model (``data/scenarios.toml``): independent draws uniform on [-A, A], each held
    for ``T = noise_hold`` seconds. Panels: (a) the first ``zoom`` seconds; (b) the histogram
    over ``duration`` against the uniform density 1/(2A); (c) the autocorrelation against the
    model's triangle R(tau) = (A^2/3)(1 - |tau|/T) for |tau| < T, 0 beyond; (d) the one-sided
    power spectral density (Welch) against the model's 2 (A^2/3) T sinc^2(f T).

    Parameters
    ----------
    scenario : Scenario
        A scenario with ``noise_amplitude > 0`` (``noise`` of ``data/scenarios.toml``).
    seed, stream : int
        As in :meth:`Scenario.noise`; the batch of ``reproduce`` uses seed 0, stream 0, whose
        first 5 s are exactly the noise the controllers saw.
    duration : float
        Time span [s] of the statistics (the paper shows 200 s).
    signal : {"q1", "q2", "dq1", "dq2"}
        Which fed-back signal's noise to show.
    title, caption : str, optional
        Title (default names the model) and a caption printed under the figure.
    zoom : float
        Length [s] of the time zoom (a).

    Returns
    -------
    Figure
        Four axes (a)-(d); the first line of (a) is the held noise sampled on a grid of T/10.

    Raises
    ------
    InputError
        Unknown ``signal``, a scenario without noise, or ``zoom`` not in (0, duration].
    """
    names = ("q1", "q2", "dq1", "dq2")
    if signal not in names:
        raise InputError(f"signal must be one of {names}, got {signal!r}")
    if scenario.noise_amplitude <= 0:
        raise InputError(f"scenario {scenario.name!r} has no noise (noise_amplitude = 0)")
    if not (0.0 < zoom <= duration):
        raise InputError(f"zoom must be in (0, duration = {duration:g}] s, got {zoom!r}")
    from scipy.signal import welch

    k = names.index(signal)
    held = scenario.noise(seed, stream, duration)[:, k]
    T = scenario.noise_hold
    a = scenario.noise_amplitude
    var = a * a / 3.0
    sub = 10                                     # samples per hold on the plotting grid
    n_fine = int(round(duration / T)) * sub
    fs = sub / T
    x = np.repeat(held, sub)[:n_fine]            # the held signal sampled at T/10
    t = np.arange(n_fine) / fs
    unit = "rad" if signal.startswith("q") else "rad/s"
    sym = {"q1": "q_1", "q2": "q_2", "dq1": r"\dot q_1", "dq2": r"\dot q_2"}[signal]
    fig = Figure(figsize=(7.2, 5.6), dpi=SCREEN_DPI, layout="constrained")
    (ax_t, ax_h), (ax_r, ax_s) = fig.subplots(2, 2)

    zt = t < zoom
    ax_t.plot(t[zt], x[zt], color="black", linewidth=1.0, drawstyle="steps-post")
    for y in (-a, a):
        ax_t.axhline(y, color="0.4", linestyle=":", linewidth=0.8)
    ax_t.set_xlim(0.0, zoom)
    ax_t.set_xlabel("time [s]")
    ax_t.set_ylabel(rf"noise on ${sym}$ [{unit}]")
    ax_t.set_title(f"first {zoom:g} s (held {T * 1e3:g} ms)", fontsize=9)

    ax_h.hist(held[: int(round(duration / T))], bins=30, range=(-a, a), density=True,
              color="0.75", edgecolor="0.35", linewidth=0.5, label=f"{duration:g} s of draws")
    ax_h.axhline(1.0 / (2 * a), color="black", linestyle="--", linewidth=1.2,
                 label=r"model: $1/(2A)$")
    ax_h.set_xlabel(rf"noise value [{unit}]")
    ax_h.set_ylabel(f"density [1/{unit}]")
    ax_h.legend(fontsize="x-small", loc="lower center")
    ax_h.set_title("histogram", fontsize=9)

    xc = x - x.mean()
    max_lag = int(round(3 * T * fs))
    lags = np.arange(max_lag + 1)
    r = np.array([np.dot(xc[: n_fine - m], xc[m:]) / (n_fine - m) for m in lags])
    tau = lags / fs
    ax_r.plot(tau * 1e3, r / var, color="black", linewidth=1.2, marker="o", markersize=2.5,
              label="measured")
    ax_r.plot(tau * 1e3, np.clip(1.0 - tau / T, 0.0, None), color="0.5", linestyle="--",
              linewidth=1.4, label=r"model $1 - |\tau|/T$")
    ax_r.axhline(0.0, color="black", linewidth=0.5)
    ax_r.set_xlabel(r"lag $\tau$ [ms]")
    ax_r.set_ylabel(r"autocorrelation $R(\tau)/R_{\mathrm{model}}(0)$ [-]")
    ax_r.legend(fontsize="x-small")
    ax_r.set_title("autocorrelation", fontsize=9)

    f, p = welch(x, fs=fs, nperseg=min(n_fine, 4096))
    model = 2.0 * var * T * np.sinc(f * T) ** 2
    ax_s.semilogy(f[1:], p[1:], color="black", linewidth=0.9, label="measured (Welch)")
    ax_s.semilogy(f[1:], np.maximum(model[1:], 1e-3 * model[1]), color="0.5", linestyle="--",
                  linewidth=1.4, label=r"model $2\,(A^2/3)\,T\,\mathrm{sinc}^2(fT)$")
    ax_s.set_xlim(0.0, 3.0 / T)
    ax_s.set_ylim(1e-3 * model[1], 3 * model[1])
    ax_s.set_xlabel("frequency [Hz]")
    ax_s.set_ylabel(f"PSD [{unit}$^2$/Hz]")
    ax_s.legend(fontsize="x-small", loc="lower left")
    ax_s.set_title("power spectral density", fontsize=9)
    for ax, letter in zip((ax_t, ax_h, ax_r, ax_s), "abcd", strict=True):
        ax.grid(True, alpha=0.3)
        ax.set_title(f"({letter}) " + ax.get_title(), fontsize=9, loc="left")
        ax.set_title("")
    fig.suptitle(title or f"noise on {signal}: uniform on [-{a:g}, {a:g}] {unit}, held "
                 f"{T * 1e3:g} ms")
    if caption:
        _caption(fig, caption)
    return fig


def schematic_figure(plant: Plant, reference: Reference, q=None, title: str | None = None,
                     caption: str | None = None) -> Figure:
    """Draw the arm on the horizontal plane at ``q`` (default qd(0)), its angles and tip path.

    The geometry of eq. (66): point masses m1 at the elbow and m2 at the tip, elbow
    ``(L1 cos q1, L1 sin q1)``, tip ``elbow + L2 (cos(q1+q2), sin(q1+q2))``; q1 is measured from
    the x axis, q2 from the extension of link 1 (angle arcs); the dashed curve is the tip path
    along the reference of eq. (67). Drawn for the paper's Fig. 1.

    Parameters
    ----------
    plant : Plant
        Link lengths and masses (Table 2).
    reference : Reference
        The desired trajectory (eq. 67).
    q : array_like, shape (2,), optional
        Joint angles [rad] drawn; default ``reference(0)``.
    title, caption : str, optional
        Figure title and a caption under the figure.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    InputError
        ``q`` not of shape (2,).
    """
    q = reference(0.0)[0] if q is None else np.asarray(q, float)
    if q.shape != (2,):
        raise InputError(f"q must have shape (2,), got {q.shape}")
    t = np.linspace(0.0, 2 * np.pi / max(reference.w, 1e-9), 200)
    qd = reference(t)[0]
    L1, L2 = plant.L1, plant.L2

    def tip(q1, q2):
        ex, ey = L1 * np.cos(q1), L1 * np.sin(q1)
        return ex, ey, ex + L2 * np.cos(q1 + q2), ey + L2 * np.sin(q1 + q2)

    ex, ey, tx, ty = tip(q[0], q[1])
    _, _, px, py = tip(qd[:, 0], qd[:, 1])
    span = L1 + L2
    fig = Figure(figsize=(5.6, 4.6), dpi=SCREEN_DPI, layout="constrained")
    ax = fig.subplots()
    ax.plot([0.0, 0.45 * span], [0.0, 0.0], color="0.45", linestyle=(0, (3, 2)), linewidth=0.9)
    ax.plot([ex, ex + 0.3 * span * np.cos(q[0])], [ey, ey + 0.3 * span * np.sin(q[0])],
            color="0.45", linestyle=(0, (3, 2)), linewidth=0.9)
    ax.plot([0, ex, tx], [0, ey, ty], "-", color="0.25", linewidth=4, solid_capstyle="round",
            zorder=3)
    ax.plot(px, py, color="black", linestyle="--", linewidth=1.2,
            label="tip path along $q_d(t)$, eq. (67)")
    ax.plot([0], [0], marker="^", color="black", markersize=11, zorder=4)
    ax.plot([ex], [ey], "o", color="black", markersize=10, zorder=4)
    ax.plot([tx], [ty], "o", color="black", markersize=8, zorder=4)
    # angle arcs: q1 from the x axis at the base, q2 from link 1's extension at the elbow
    for (cx, cy), r, a0, da, lab in (((0.0, 0.0), 0.2 * span, 0.0, q[0], "q_1"),
                                     ((ex, ey), 0.2 * span, q[0], q[1], "q_2")):
        ax.add_patch(Arc((cx, cy), 2 * r, 2 * r, theta1=np.degrees(min(a0, a0 + da)),
                         theta2=np.degrees(max(a0, a0 + da)), color="black", linewidth=1.3))
        mid = a0 + da / 2
        ax.annotate(rf"${lab}$", (cx + 1.12 * r * np.cos(mid), cy + 1.12 * r * np.sin(mid)),
                    ha="left", va="center", fontsize=11)
    ax.text(0.02, 0.97, f"drawn at $q = q_d(0)$:\n$q_1$ = {q[0]:.2f} rad, $q_2$ = {q[1]:.2f} rad",
            transform=ax.transAxes, ha="left", va="top", fontsize=9,
            bbox={"facecolor": "white", "edgecolor": "0.6", "pad": 3})
    # link and mass labels, offset perpendicular to the links (outside the arm's angle)
    for (x0, y0, x1, y1, lab) in ((0.0, 0.0, ex, ey, rf"$L_1$ = {L1:g} m"),
                                  (ex, ey, tx, ty, rf"$L_2$ = {L2:g} m")):
        ang = np.arctan2(y1 - y0, x1 - x0)
        nx, ny = -np.sin(ang), np.cos(ang)
        ax.annotate(lab, ((x0 + x1) / 2, (y0 + y1) / 2), textcoords="offset points",
                    xytext=(8 * nx, 8 * ny), ha="right" if nx < 0 else "left",
                    va="bottom" if ny > 0 else "top", fontsize=9)
    ax.annotate(rf"$m_1$ = {plant.m1:g} kg", (ex, ey), textcoords="offset points",
                xytext=(10, -14), ha="left", va="top", fontsize=9)
    ax.annotate(rf"$m_2$ = {plant.m2:g} kg", (tx, ty), textcoords="offset points",
                xytext=(10, 4), ha="left", va="bottom", fontsize=9)
    ax.set_xlim(-0.12 * span, 1.08 * span)
    ax.set_ylim(-0.12 * span, max(0.62 * span, float(np.max(py)) + 0.08 * span))
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right", fontsize="small")
    fig.suptitle(title or "2-link arm on the horizontal plane")
    if caption:
        _caption(fig, caption)
    return fig


def paper_figure(number: int, result=None, *, data, seed: int = 0) -> Figure:
    """Paper figure ``number`` (1-8, :data:`~ptsmc.figures.catalogue.PAPER_FIGURES`), captioned.

    Parameters
    ----------
    number : int
        1 to 8.
    result : SimulationResult, optional
        The section 6 batch (:func:`ptsmc.audit.reproduce.paper_batch`); needed for Figs. 2-5, 7, 8.
    data : Dataset
        Plant and reference (Fig. 1) and the noise scenario (Fig. 6):
        :func:`ptsmc.problem.dataset.load_dataset`.
    seed : int
        Noise seed for Fig. 6 (the batch's).

    Returns
    -------
    Figure
        Titled with what it shows; the caption (``PAPER_FIGURES[number].caption``) under it.

    Raises
    ------
    InputError
        ``number`` not 1-8, or a tracking figure without ``result``.
    """
    if isinstance(number, bool) or number not in PAPER_FIGURES:
        raise InputError(f"number must be one of {sorted(PAPER_FIGURES)}, got {number!r}")
    spec = PAPER_FIGURES[number]
    if spec.kind == "schematic":
        return schematic_figure(data.plant, data.reference, title=spec.title,
                                caption=spec.caption)
    if spec.kind == "noise":
        return noise_figure(data.scenario(spec.scenario), seed=seed, title=spec.title,
                            caption=spec.caption)
    if result is None:
        raise InputError(f"Fig. {number} needs result (the section 6 batch)")
    detail = _scenario_detail(data.scenario(spec.scenario))
    return tracking_figure(result, spec.scenario, spec.link, title=spec.title + detail,
                           caption=spec.caption[:-1] + detail + ".")


def _scenario_detail(sc: Scenario) -> str:
    """Return the scenario's numbers, from its data: what Figs. 2-5, 7, 8 are under."""
    parts = []
    if sc.mass_scale != 1.0 or sc.length_scale != 1.0:
        parts.append(f"masses x {sc.mass_scale:g}, lengths x {sc.length_scale:g}")
    if sc.noise_amplitude > 0:
        parts.append(f"noise amplitude {sc.noise_amplitude:g}, held {sc.noise_hold * 1e3:g} ms")
    if sc.disturbance_amplitude != 0:
        parts.append(f"d(t) = {sc.disturbance_amplitude:g} sin({sc.disturbance_frequency:g} t) N m")
    return f" ({'; '.join(parts)})" if parts else ""




def save_paper_figures(result, folder, *, data, numbers: Sequence[int] | None = None,
                       seed: int = 0, formats: Sequence[str] = FIGURE_FORMATS) -> list[Path]:
    """Write paper figures into ``folder`` (created), one file per format; return the paths.

    Parameters
    ----------
    result : SimulationResult
        The section 6 batch.
    folder : str or path-like
        Output folder.
    data : Dataset
        For Figs. 1 and 6 (see :func:`paper_figure`).
    numbers : sequence of int, optional
        Figure numbers; default all of :data:`~ptsmc.figures.catalogue.PAPER_FIGURES`.
    seed : int
        The batch's noise seed (Fig. 6).
    formats : sequence of {"png", "pdf", "svg"}
        File formats; PNG at 300 dpi.

    Returns
    -------
    list of Path
        ``folder / f"{stem}.{format}"`` for every figure and format, in that order.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for n in (sorted(PAPER_FIGURES) if numbers is None else numbers):
        fig = paper_figure(n, result, data=data, seed=seed)
        for k, fmt in enumerate(formats):
            out.append(save_figure(fig, folder / f"{PAPER_FIGURES[n].stem}.{fmt}"))
            if k == 0:  # the layout is in inches: solved once, kept for the other formats
                fig.set_layout_engine("none")
    return out


# --------------------------------------------------------------------------------------------
# Notebook 01: the independent joint view
# --------------------------------------------------------------------------------------------






# --------------------------------------------------------------------------------------------
# Notebooks 03 and 05: Lyapunov functions, poles, the gamma bound
# --------------------------------------------------------------------------------------------






