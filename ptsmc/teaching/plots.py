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
controller on one symmetric-log axis (errors span decades across controllers); (c) one small
torque panel per controller, each on its own scale, so PD-SMC's +-10 N m switching or the
proposed law's +-55 N m band no longer hide the others. The paper plots 0-2.5 s or 0-5 s; here
every tracking figure spans the simulated 0-5 s (``data/scenarios.toml``). Fig. 6
(:func:`noise_figure`) shows the project's noise model (uniform on [-A, A], A = 15e-3, held
10 ms) as a short time zoom, its histogram, its autocorrelation and its spectrum, each against
the value the model predicts.
"""

from __future__ import annotations

import io
import textwrap
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Arc
from matplotlib.ticker import FuncFormatter

from ptsmc._io import write_bytes_atomic
from ptsmc.control.controllers import CONTROLLER_LABELS
from ptsmc.errors import InputError
from ptsmc.model.plant import Plant
from ptsmc.model.reference import Reference
from ptsmc.simulation.scenarios import Scenario

__all__ = [
    "CONTROLLER_STYLES",
    "CONTROLLER_COLORS",
    "CONTROLLER_LABELS",
    "DESIRED_STYLE",
    "PaperFigure",
    "PAPER_FIGURES",
    "FIGURE_FORMATS",
    "controller_style",
    "tracking_figure",
    "noise_figure",
    "schematic_figure",
    "arm_animation",
    "paper_figure",
    "save_figure",
    "save_paper_figures",
    "figures_step",
    "inertia_figure",
    "coupling_figure",
    "pole_figure",
    "lyapunov_figure",
    "ratio_figure",
]

#: one style per controller, the same in every figure of ptsmc: colour (colour-blind safe
#: Okabe-Ito hues of different lightness), line style and marker, so that each curve can be told
#: apart in greyscale print as well as in colour
CONTROLLER_STYLES: dict[str, dict] = {
    "proposed": {"color": "#D55E00", "linestyle": "-", "marker": "o"},             # vermillion
    "ctc": {"color": "#0072B2", "linestyle": (0, (5, 2)), "marker": "s"},         # blue, dashed
    "smc": {"color": "#009E73", "linestyle": (0, (1, 1.5)), "marker": "^"},       # green, dotted
    "pdsmc": {"color": "#CC79A7", "linestyle": (0, (6, 2, 1, 2)), "marker": "D"},  # purple, dash-dot
    "zero": {"color": "#555555", "linestyle": (0, (2, 2)), "marker": "x"},        # grey
}
#: one colour per controller (the ``color`` of :data:`CONTROLLER_STYLES`)
CONTROLLER_COLORS: dict[str, str] = {k: v["color"] for k, v in CONTROLLER_STYLES.items()}
#: the desired trajectory of eq. (67): a thick light-grey line drawn under the controllers
DESIRED_STYLE: dict = {"color": "0.72", "linestyle": "-", "linewidth": 3.2, "label": "desired",
                       "zorder": 1}
#: the formats ``save_paper_figures`` writes: a 300-dpi raster and a vector file
FIGURE_FORMATS = ("png", "pdf")

_ORDER = ("ctc", "smc", "pdsmc", "proposed")  # drawing order: the proposed law on top
_LW = 1.1
_DPI = 110          # on screen (notebooks)
_FILE_DPI = 300     # PNG files
_N_MARKERS = 9      # markers per curve: enough to identify it, few enough not to clutter
#: dash patterns of numbered series (columns) in the teaching plots, for greyscale print
_SERIES_DASHES = ("-", (0, (5, 2)), (0, (1, 1.5)), (0, (6, 2, 1, 2)))


def controller_style(name: str, n_points: int | None = None, slot: int = 0) -> dict:
    """Matplotlib line keywords of controller ``name`` (:data:`CONTROLLER_STYLES`) plus its label.

    Parameters
    ----------
    name : str
        Controller name; an unknown name gets a neutral black style (still labelled).
    n_points : int, optional
        Number of points of the curve: markers are placed every ``n_points / 9`` points, each
        controller's shifted by ``slot`` so that markers of different curves do not coincide.
        ``None``: no markers.
    slot : int
        Position of the curve in its axes (0, 1, ...), for the marker shift.

    Returns
    -------
    dict
        Keywords for ``Axes.plot``: color, linestyle, linewidth, label (and the marker keys).
    """
    st = dict(CONTROLLER_STYLES.get(name, {"color": "black", "linestyle": "-", "marker": "."}))
    marker = st.pop("marker")
    out = {**st, "linewidth": _LW, "label": CONTROLLER_LABELS.get(name, name)}
    if n_points is not None and n_points > 1:
        every = max(1, n_points // _N_MARKERS)
        out.update(marker=marker, markersize=4.5, markevery=(int(slot * every / 4) % every, every),
                   markerfacecolor="white", markeredgewidth=1.0)
    return out


@dataclass(frozen=True)
class PaperFigure:
    """One figure of the paper: what it shows and the file stem ``reproduce`` writes it under.

    Attributes
    ----------
    number : int
        The paper's figure number.
    kind : {"tracking", "noise", "schematic"}
        Which function draws it.
    scenario : str
        Scenario name of ``data/scenarios.toml`` (``""`` for the schematic).
    link : int
        1 or 2 (0 when not per link).
    stem : str
        File name without extension (``reproduce`` adds one per :data:`FIGURE_FORMATS`).
    what : str
        What it shows: the figure's title.
    """

    number: int
    kind: str
    scenario: str
    link: int
    stem: str
    what: str

    @property
    def filename(self) -> str:
        """The PNG file name (``stem + ".png"``)."""
        return f"{self.stem}.png"

    @property
    def title(self) -> str:
        """The figure title: what is shown (no figure number)."""
        return self.what

    @property
    def caption(self) -> str:
        """The caption printed under the figure: the paper's figure number and the content."""
        if self.kind == "tracking":
            return (f"Fig. {self.number} (Mary & Kara 2016): position (a), tracking error (b) and "
                    f"torque (c) of link {self.link}, {self.what.split(': ', 1)[-1]}.")
        if self.kind == "noise":
            return (f"Fig. {self.number} (Mary & Kara 2016): a noise signal; here the noise model "
                    "of data/scenarios.toml, with its statistics.")
        return (f"Fig. {self.number} (Mary & Kara 2016): schematic of the 2-DOF manipulator on the "
                "horizontal plane, drawn from Table 2.")


def _track(n, scenario, link, what):
    return PaperFigure(n, "tracking", scenario, link, f"fig{n:02d}_{scenario}_link{link}",
                       f"Link {link}: {what}")


#: Fig. number -> :class:`PaperFigure` (the mapping of the module docstring)
PAPER_FIGURES: dict[int, PaperFigure] = {
    1: PaperFigure(1, "schematic", "", 0, "fig01_schematic",
                   "2-link arm on the horizontal plane"),
    2: _track(2, "uncertainty", 1, "model uncertainty"),
    3: _track(3, "uncertainty", 2, "model uncertainty"),
    4: _track(4, "noise", 1, "feedback noise"),
    5: _track(5, "noise", 2, "feedback noise"),
    6: PaperFigure(6, "noise", "noise", 0, "fig06_noise_signal", "Feedback noise"),
    7: _track(7, "disturbance", 1, "external disturbance"),
    8: _track(8, "disturbance", 2, "external disturbance"),
}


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
        of every controller on one axis in mrad (symmetric-log, linear near 0, when the
        controllers' errors differ by more than a factor 10); then per controller, in
        ``controllers`` order, (c) its torque over the run, scaled to the torque after the
        first 0.25 s (a larger initial peak is named in the panel title), and its torque zoom.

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
    order = [c for c in _ORDER if c in rows] + [c for c in rows if c not in _ORDER]
    n_ctrl = len(controllers)
    fig = Figure(figsize=(7.2, 5.2 + 1.3 * n_ctrl), dpi=_DPI, layout="constrained")
    gs = fig.add_gridspec(3 + n_ctrl, 2, width_ratios=[3.0, 1.15],
                          height_ratios=[0.12, 1.3, 1.4] + [1.0] * n_ctrl)
    ax_q = fig.add_subplot(gs[1, 0])
    ax_qz = fig.add_subplot(gs[1, 1])
    ax_e = fig.add_subplot(gs[2, :], sharex=ax_q)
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

    # (b) error, in mrad; symmetric log when the controllers differ by decades
    late = tk >= min(1.0, t_last / 2)
    errs = [result.e[rows[c], keep, j] for c in order]
    peak_all = max(float(np.max(np.abs(y))) for y in errs)
    late_peaks = [float(np.max(np.abs(y[late]))) for y in errs]
    small = min((p for p in late_peaks if p > 0), default=peak_all)
    for slot, (c, y) in enumerate(zip(order, errs, strict=True)):
        ax_e.plot(tk, y, **controller_style(c, y.size, slot))
    ax_e.axhline(0.0, color="black", linewidth=0.6)
    label = rf"$e_{n} = q_{{d{n}}} - q_{n}$ [mrad]"
    if small > 0 and peak_all > 10 * small:
        lin = 10.0 ** np.floor(np.log10(small))
        ax_e.set_yscale("symlog", linthresh=lin, linscale=0.6)
        label += "\n" + rf"symlog: linear within $\pm${lin * 1e3:g}"
    ax_e.yaxis.set_major_formatter(FuncFormatter(_mrad))
    ax_e.set_ylim(-1.3 * peak_all, 1.3 * peak_all)
    ax_e.set_ylabel(label, fontsize=9)

    # (c) one torque row per controller: the run and the zoom
    start = tk >= min(0.25, t_last / 2)
    window = (tk >= z0) & (tk <= z1)
    for ax, axz, c in zip(ax_tau, ax_tz, controllers, strict=True):
        y = result.tau[rows[c], keep, j]
        st = controller_style(c, y.size, order.index(c))
        ax.plot(tk, y, **st)
        axz.plot(tk[window], y[window], color=st["color"], linewidth=_LW, marker=".",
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
    for ax in [ax_q, ax_qz, ax_e, *ax_tau, *ax_tz]:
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
    fig = Figure(figsize=(7.2, 5.6), dpi=_DPI, layout="constrained")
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
    fig = Figure(figsize=(5.6, 4.6), dpi=_DPI, layout="constrained")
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
    """Paper figure ``number`` (1-8, see :data:`PAPER_FIGURES`), its caption under it.

    Parameters
    ----------
    number : int
        1 to 8.
    result : SimulationResult, optional
        The section 6 batch (:func:`ptsmc.reproduce.paper_batch`); needed for Figs. 2-5, 7, 8.
    data : Dataset
        Plant and reference (Fig. 1) and the noise scenario (Fig. 6):
        :func:`ptsmc.dataset.load_dataset`.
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


def save_figure(fig: Figure, path, dpi: int = _FILE_DPI) -> Path:
    """Render ``fig`` to bytes in the format of ``path``'s suffix and write it atomically.

    PDF and SVG files carry no creation date, so reruns write identical bytes.

    Parameters
    ----------
    fig : Figure
        The figure.
    path : str or path-like
        Target file, suffix ``.png``, ``.pdf`` or ``.svg``; its folder must exist.
    dpi : int
        Raster resolution [dots per inch] (PNG; the default 300 is print quality).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    InputError
        An unsupported suffix.
    OutputError
        The file cannot be written (from :func:`ptsmc._io.write_bytes_atomic`).
    """
    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    meta = {"png": {"Software": None}, "pdf": {"CreationDate": None, "Producer": None},
            "svg": {"Date": None}}
    if fmt not in meta:
        raise InputError(f"{path}: figure format must be .png, .pdf or .svg, got {path.suffix!r}")
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=dpi, metadata=meta[fmt])
    return write_bytes_atomic(path, buf.getvalue())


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
        Figure numbers; default all of :data:`PAPER_FIGURES`.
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


def figures_step(result, data, root: Path, say) -> list[Path]:
    """Write every paper figure into ``root/figures/`` as PNG and PDF (a ``reproduce`` step).

    Parameters
    ----------
    result : SimulationResult
        The section 6 batch.
    data : Dataset
        The data it was simulated from.
    root : pathlib.Path
        Output root.
    say : callable
        Progress printer (unused: the paths are reported by ``reproduce``).

    Returns
    -------
    list of pathlib.Path
    """
    return save_paper_figures(result, Path(root) / "figures", data=data)


def arm_animation(plant: Plant, result, row: int = 0, frames: int = 16, t_end: float = 3.0,
                  dpi: int = 64, title: str | None = None):
    r"""Animate the arm of eq. (66) following the reference: a simulated row, frame by frame.

    Each frame draws the arm at the simulated q(t) (dark, solid), the arm at the desired qd(t) of
    eq. (67) (light grey, under it) and the tip's path so far. Forward kinematics as in
    :func:`schematic_figure`. Embed it in a notebook with ``HTML(anim.to_jshtml())``: it then plays
    in a static view (GitHub, a static book) without a kernel.

    Parameters
    ----------
    plant : Plant
        The link lengths drawn (the simulated arm's).
    result : SimulationResult
        A batch with recorded trajectories.
    row : int
        The row animated.
    frames : int
        Number of frames, 2-200 (few frames keep the notebook light).
    t_end : float
        Last time shown [s], within the run.
    dpi : int
        Resolution of the frames [dots per inch], 20-200.
    title : str, optional
        Figure title; default names the row.

    Returns
    -------
    matplotlib.animation.FuncAnimation
        Frames at equal times from 0 to ``t_end``; the interval is real time.

    Raises
    ------
    InputError
        No recorded trajectories, ``row`` out of range, ``frames``/``dpi`` out of range, or
        ``t_end`` not in (0, the run's end].
    """
    from matplotlib.animation import FuncAnimation

    if result.x.shape[1] == 0:
        raise InputError("result has no recorded trajectories; simulate with record_every >= 1")
    if isinstance(row, bool) or not isinstance(row, (int, np.integer)) \
            or not 0 <= row < len(result.rows):
        raise InputError(f"row must be an index in [0, {len(result.rows)}), got {row!r}")
    if isinstance(frames, bool) or not isinstance(frames, (int, np.integer)) \
            or not 2 <= frames <= 200:
        raise InputError(f"frames must be an integer in [2, 200], got {frames!r}")
    if isinstance(dpi, bool) or not isinstance(dpi, (int, np.integer)) or not 20 <= dpi <= 200:
        raise InputError(f"dpi must be an integer in [20, 200], got {dpi!r}")
    if not (0.0 < float(t_end) <= float(result.t[-1])):
        raise InputError(f"t_end must be in (0, {float(result.t[-1]):g}] s, got {t_end!r}")
    t = result.t
    idx = np.searchsorted(t, np.linspace(0.0, float(t_end), frames))
    idx = np.minimum(idx, t.size - 1)

    def chain(q):
        q = np.asarray(q, float).reshape(-1, 2)
        ex, ey = plant.L1 * np.cos(q[:, 0]), plant.L1 * np.sin(q[:, 0])
        tx = ex + plant.L2 * np.cos(q[:, 0] + q[:, 1])
        ty = ey + plant.L2 * np.sin(q[:, 0] + q[:, 1])
        return ex, ey, tx, ty

    q = result.q[row]
    qd = result.qd
    _, _, px, py = chain(q[: idx[-1] + 1])
    span = plant.L1 + plant.L2
    fig = Figure(figsize=(4.2, 3.6), dpi=dpi, layout="constrained")
    ax = fig.subplots()
    ax.set_xlim(-0.15 * span, 1.05 * span)
    ax.set_ylim(-0.12 * span, 0.72 * span)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    (ghost,) = ax.plot([], [], "-", color="0.75", linewidth=7, solid_capstyle="round",
                       label="desired $q_d(t)$")
    (arm,) = ax.plot([], [], "o-", color="0.15", linewidth=3, markersize=6,
                     label="simulated $q(t)$")
    (trail,) = ax.plot([], [], "-", color=CONTROLLER_COLORS.get(
        result.rows[row].controller.name, "black"), linewidth=1.2, label="tip path")
    clock = ax.text(0.02, 0.96, "", transform=ax.transAxes, va="top", fontsize=9)
    ax.legend(loc="lower right", fontsize=7)
    fig.suptitle(title or result.rows[row].label, fontsize=10)

    def draw(k):
        i = idx[k]
        for line, qq in ((ghost, qd[i]), (arm, q[i])):
            ex, ey, tx, ty = chain(qq)
            line.set_data([0.0, ex[0], tx[0]], [0.0, ey[0], ty[0]])
        trail.set_data(px[: i + 1], py[: i + 1])
        clock.set_text(f"t = {t[i]:.2f} s")
        return ghost, arm, trail, clock

    interval = 1e3 * float(t_end) / max(frames - 1, 1)
    return FuncAnimation(fig, draw, frames=frames, interval=interval, blit=False, repeat=True)


# --------------------------------------------------------------------------------------------
# Notebook 01: the independent joint view
# --------------------------------------------------------------------------------------------


def inertia_figure(plant: Plant, q2_band: tuple[float, float] | None = None,
                   title: str | None = None) -> Figure:
    r"""Entries m_11, m_12, m_22 of M(q) over q2 in [-pi, pi] with the bounds of Assumption 1.

    The dotted lines are ``plant.inertia_bounds()`` (eq. 11); ``q2_band`` (e.g. the reference's
    range of q2, [0.2, 0.4] rad) is shaded.

    Parameters
    ----------
    plant : Plant
        The arm.
    q2_band : pair of float, optional
        A q2 range [rad] to shade.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    q2 = np.linspace(-np.pi, np.pi, 721)
    M = plant.mass_matrix_q2(q2)
    b = plant.inertia_bounds()
    fig = Figure(figsize=(7.0, 3.8), dpi=_DPI, layout="constrained")
    ax = fig.subplots()
    entries = (("m_{11}", M[:, 0, 0], b.m11, "#0072B2", "-"),
               ("m_{12}", M[:, 0, 1], b.m12, "#D55E00", "--"),
               ("m_{22}", M[:, 1, 1], b.m22, "#009E73", "-."))
    for name, y, (lo, hi), col, ls in entries:
        ax.plot(q2, y, color=col, linestyle=ls, linewidth=1.8, label=rf"${name}(q_2)$")
        for v in (lo, hi):
            ax.axhline(v, color=col, linestyle=":", linewidth=1.0)
    ax.plot([], [], color="black", linestyle=":", label=r"bounds $m_{ij}^\pm$, eq. (11)")
    if q2_band is not None:
        ax.axvspan(*q2_band, color="0.85", label=r"range of $q_{d2}(t)$")
    ax.set_xlabel(r"$q_2$ [rad]")
    ax.set_ylabel(r"$m_{ij}(q_2)$ [kg m$^2$]")
    ax.set_xlim(-np.pi, np.pi)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="center right", fontsize="small")
    fig.suptitle(title or "Inertia matrix entries and the bounds of Assumption 1")
    return fig


def coupling_figure(plant: Plant, reference: Reference, duration: float = 10.0,
                    title: str | None = None) -> Figure:
    r"""Coupling torque d_i of eq. (2)-(4) and its parts along the reference q = qd(t), eq. (67).

    One axis per joint: ``d_i`` (solid black) and its parts ``sum_{j != i} m_ij qd_j''``,
    ``n_i`` and ``f_i``; also ``m_ii qd_i''`` for scale. Computed by :meth:`Plant.coupling_torque`.

    Parameters
    ----------
    plant : Plant
        The arm.
    reference : Reference
        Eq. (67).
    duration : float
        Time span [s].
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    t = np.linspace(0.0, duration, 2001)
    qd, dqd, ddqd = reference(t)
    parts = plant.coupling_torque(qd, dqd, ddqd)
    fig = Figure(figsize=(7.6, 5.6), dpi=_DPI, layout="constrained")
    axs = fig.subplots(2, 1, sharex=True)

    def styles(n):
        return (("inertial", rf"$m_{{{n}{n}}}\,\ddot q_{{d{n}}}$",
                 {"color": "0.65", "linestyle": "-", "linewidth": 2.2}),
                ("cross", rf"$\sum_{{j\neq {n}}} m_{{{n}j}}\,\ddot q_{{dj}}$",
                 {"color": "#0072B2", "linestyle": "--"}),
                ("coriolis", rf"$n_{n}(q_d, \dot q_d)$", {"color": "#D55E00", "linestyle": ":",
                                                         "linewidth": 1.6}),
                ("friction", rf"$f_{n}(\dot q_d)$", {"color": "#009E73",
                                                     "linestyle": (0, (6, 1.5, 1, 1.5))}),
                ("d", rf"$d_{n}$ (coupling, eq. 4)", {"color": "black", "linewidth": 2.0}))

    for i, ax in enumerate(axs):
        for key, lab, st in styles(i + 1):
            ax.plot(t, parts[key][:, i], label=lab, **{"linewidth": 1.2, **st})
        ax.set_ylabel(rf"torque at joint {i + 1} [N m]")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="x-small",
                  frameon=False)
    axs[1].set_xlabel("time [s]")
    fig.suptitle(title or r"Coupling torque along the reference $q = q_d(t)$")
    return fig


# --------------------------------------------------------------------------------------------
# Notebooks 02 and 04: Lyapunov functions, poles, the gamma bound
# --------------------------------------------------------------------------------------------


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
    fig = Figure(figsize=(6.4, 4.2), dpi=_DPI, layout="constrained")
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
    fig = Figure(figsize=(7.0, 5.2), dpi=_DPI, layout="constrained")
    axs = fig.subplots(2, 1, sharex=True)
    for k in range(V.shape[1]):
        lab = labels[k] if k < len(labels) else f"column {k}"
        st = {"linewidth": _LW, "label": lab, "color": f"C{k}",
              "linestyle": _SERIES_DASHES[k % len(_SERIES_DASHES)]}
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
    fig = Figure(figsize=(7.0, 3.6), dpi=_DPI, layout="constrained")
    ax = fig.subplots()
    for k in range(ratio.shape[1]):
        lab = labels[k] if labels is not None and k < len(labels) else None
        ax.semilogy(t, ratio[:, k], linewidth=_LW, color=f"C{k}", label=lab,
                    linestyle=_SERIES_DASHES[k % len(_SERIES_DASHES)])
    ax.axhline(gamma, color="black", linestyle="--", label=rf"certified $\gamma$ = {gamma:.3g}")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(r"$\|g(x)\| / \|x\|$ [1/s]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    fig.suptitle(title or r"Perturbation ratio against the certified $\gamma$")
    return fig
