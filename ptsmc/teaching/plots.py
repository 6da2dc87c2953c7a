r"""The one plotting code path of ptsmc: the paper's figures and the notebooks' teaching plots.

Every function builds and returns a :class:`matplotlib.figure.Figure` created directly (no
``pyplot``): there is no global figure state, nothing to close, and no display is needed (PNG
files are written by the Agg canvas), so it runs headless in CI. Notebooks show a returned figure
by ending a cell with it (``%matplotlib inline`` registers the PNG formatter for ``Figure``).

Conventions across all figures: one colour per controller (:data:`CONTROLLER_COLORS`), the
desired trajectory dashed black (:data:`DESIRED_STYLE`), every axis labelled with quantity and
unit, and a title saying which paper figure is reproduced.

Paper figures (Mary & Kara 2016, section 6; the captions are the paper's)
--------------------------------------------------------------------------
======  ===========================================================  ================================
Fig.    paper caption                                                 file written by ``reproduce``
======  ===========================================================  ================================
1       schematic diagram of a 2-DOF manipulator on the horizontal    ``fig01_schematic.png``
        plane (drawn here from the Table 2 geometry at qd(0))
2       position (a), tracking error (b), torque (c) of link 1 under  ``fig02_uncertainty_link1.png``
        model uncertainty (masses and lengths +10 %)
3       the same for link 2, model uncertainty                        ``fig03_uncertainty_link2.png``
4       the same for link 1 under feedback noise                      ``fig04_noise_link1.png``
5       the same for link 2 under feedback noise                      ``fig05_noise_link2.png``
6       "a noise signal": the feedback noise over 0-200 s             ``fig06_noise_signal.png``
7       position, error, torque of link 1 under d(t) = 5 sin 3t N m   ``fig07_disturbance_link1.png``
8       the same for link 2, external disturbance                     ``fig08_disturbance_link2.png``
======  ===========================================================  ================================

The paper plots 0-2.5 s or 0-5 s; here every tracking figure spans the simulated 0-5 s
(``data/scenarios.toml``), and Fig. 6 shows the project's noise model (``data/scenarios.toml``:
uniform on [-A, A], A = 15e-3, held 10 ms) for signal q1 with the seed and stream of the batch.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ptsmc.control.controllers import CONTROLLER_LABELS
from ptsmc.model.plant import Plant
from ptsmc.model.reference import Reference
from ptsmc.simulation.scenarios import Scenario

__all__ = [
    "CONTROLLER_COLORS",
    "CONTROLLER_LABELS",
    "DESIRED_STYLE",
    "PaperFigure",
    "PAPER_FIGURES",
    "tracking_figure",
    "noise_figure",
    "schematic_figure",
    "paper_figure",
    "save_paper_figures",
    "inertia_figure",
    "coupling_figure",
    "pole_figure",
    "lyapunov_figure",
    "ratio_figure",
]

#: one colour per controller, the same in every figure
CONTROLLER_COLORS: dict[str, str] = {
    "proposed": "#d62728",  # red
    "ctc": "#1f77b4",       # blue
    "smc": "#2ca02c",       # green
    "pdsmc": "#9467bd",     # purple
    "zero": "#7f7f7f",      # grey
}
#: the desired trajectory of eq. (67): dashed black
DESIRED_STYLE: dict = {"color": "black", "linestyle": "--", "linewidth": 1.4, "label": "desired"}

_ORDER = ("ctc", "smc", "pdsmc", "proposed")  # drawing order: the proposed law on top
_LW = 1.1
_DPI = 110


@dataclass(frozen=True)
class PaperFigure:
    """One figure of the paper's section 6: what it shows and where ``reproduce`` writes it."""

    number: int
    kind: str          # "tracking", "noise" or "schematic"
    scenario: str      # scenario name of data/scenarios.toml ("" for the schematic)
    link: int          # 1 or 2 (0 when not per link)
    filename: str      # PNG file name in figures/
    caption: str       # the paper's caption

    @property
    def title(self) -> str:
        return f"Reproduces Fig. {self.number}\n{self.caption}"


def _track(n, scenario, link, what):
    return PaperFigure(n, "tracking", scenario, link, f"fig{n:02d}_{scenario}_link{link}.png",
                       f"position (a), tracking error (b) and torque (c) of link {link}, {what}")


#: Fig. number -> :class:`PaperFigure` (the mapping of the module docstring)
PAPER_FIGURES: dict[int, PaperFigure] = {
    1: PaperFigure(1, "schematic", "", 0, "fig01_schematic.png",
                   "2-DOF manipulator on the horizontal plane"),
    2: _track(2, "uncertainty", 1, "model uncertainty"),
    3: _track(3, "uncertainty", 2, "model uncertainty"),
    4: _track(4, "noise", 1, "feedback noise"),
    5: _track(5, "noise", 2, "feedback noise"),
    6: PaperFigure(6, "noise", "noise", 0, "fig06_noise_signal.png", "a noise signal"),
    7: _track(7, "disturbance", 1, "external disturbance"),
    8: _track(8, "disturbance", 2, "external disturbance"),
}


# --------------------------------------------------------------------------------------------
# Paper figures
# --------------------------------------------------------------------------------------------


def _check_link(link) -> int:
    if link not in (1, 2):
        raise ValueError(f"link must be 1 or 2, got {link!r}")
    return int(link)


def tracking_figure(result, scenario: str, link: int, controllers: Sequence[str] | None = None,
                    title: str | None = None, t_end: float | None = None) -> Figure:
    r"""Position vs desired (a), tracking error (b) and torque (c) of one link: Figs. 2-5, 7, 8.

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

    Returns
    -------
    Figure
        Three axes sharing the time axis; (a) holds the legend (desired + controllers).

    Raises
    ------
    ValueError
        ``link`` not 1 or 2, no recorded trajectories, or a controller missing in ``scenario``.
    """
    j = _check_link(link) - 1
    if result.x.shape[1] == 0:
        raise ValueError("result has no recorded trajectories; simulate with record_every >= 1")
    if controllers is None:
        controllers = [r.controller.name for r in result.rows if r.scenario.name == scenario]
        if not controllers:
            raise ValueError(f"no row of scenario {scenario!r} in this result")
    rows = {c: result.index(c, scenario) for c in controllers}
    t = result.t
    keep = slice(None) if t_end is None else t <= t_end
    fig = Figure(figsize=(7.0, 7.6), dpi=_DPI, layout="constrained")
    axs = fig.subplots(3, 1, sharex=True)
    axs[0].plot(t[keep], result.qd[keep, j], **DESIRED_STYLE)
    order = [c for c in _ORDER if c in rows] + [c for c in rows if c not in _ORDER]
    for c in order:
        i = rows[c]
        style = {"color": CONTROLLER_COLORS.get(c, None), "linewidth": _LW,
                 "label": CONTROLLER_LABELS.get(c, c)}
        axs[0].plot(t[keep], result.q[i, keep, j], **style)
        axs[1].plot(t[keep], result.e[i, keep, j], **style)
        axs[2].plot(t[keep], result.tau[i, keep, j], **style)
    n = link
    axs[0].set_ylabel(rf"$q_{n}$ [rad]")
    axs[1].set_ylabel(rf"$e_{n} = q_{{d{n}}} - q_{n}$ [rad]")
    axs[2].set_ylabel(rf"$\tau_{n}$ [N m]")
    axs[2].set_xlabel("time [s]")
    for ax, letter in zip(axs, "abc", strict=True):
        ax.grid(True, alpha=0.3)
        ax.text(0.01, 0.95, f"({letter})", transform=ax.transAxes, va="top", fontweight="bold")
    axs[1].axhline(0.0, color="black", linewidth=0.6)
    axs[0].legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=5, fontsize="small",
                  frameon=False)
    fig.suptitle(title or f"{scenario}: link {link}")
    return fig


def noise_figure(scenario: Scenario, seed: int = 0, stream: int = 0, duration: float = 200.0,
                 signal: str = "q1", title: str | None = None) -> Figure:
    """The held feedback noise of a scenario over ``duration`` seconds: Fig. 6 (0-200 s).

    Parameters
    ----------
    scenario : Scenario
        A scenario with ``noise_amplitude > 0`` (``noise`` of ``data/scenarios.toml``).
    seed, stream : int
        As in :meth:`Scenario.noise`; the batch of ``reproduce`` uses seed 0, stream 0, whose
        first 5 s are exactly the noise the controllers saw.
    duration : float
        Time span [s] (the paper: 200 s).
    signal : {"q1", "q2", "dq1", "dq2"}
        Which fed-back signal's noise to show.
    """
    names = ("q1", "q2", "dq1", "dq2")
    if signal not in names:
        raise ValueError(f"signal must be one of {names}, got {signal!r}")
    if scenario.noise_amplitude <= 0:
        raise ValueError(f"scenario {scenario.name!r} has no noise (noise_amplitude = 0)")
    k = names.index(signal)
    n = scenario.noise(seed, stream, duration)[:, k]
    t = np.arange(n.size) * scenario.noise_hold
    keep = t <= duration
    unit = "rad" if signal.startswith("q") else "rad/s"
    sym = {"q1": "q_1", "q2": "q_2", "dq1": r"\dot q_1", "dq2": r"\dot q_2"}[signal]
    fig = Figure(figsize=(7.0, 4.8), dpi=_DPI, layout="constrained")
    axs = fig.subplots(2, 1)
    zoom = t <= min(1.0, duration)
    for ax, sel, span in ((axs[0], keep, duration), (axs[1], zoom, min(1.0, duration))):
        ax.step(t[sel], n[sel], where="post", color="0.3", linewidth=0.4 if span > 10 else 1.0)
        for y in (-scenario.noise_amplitude, scenario.noise_amplitude):
            ax.axhline(y, color="black", linestyle=":", linewidth=0.8)
        ax.set_xlabel("time [s]")
        ax.set_ylabel(rf"noise on ${sym}$ [{unit}]")
        ax.set_xlim(0, span)
        ax.grid(True, alpha=0.3)
    axs[0].text(0.01, 0.95, "(a)", transform=axs[0].transAxes, va="top", fontweight="bold")
    axs[1].text(0.01, 0.95, "(b) first second", transform=axs[1].transAxes, va="top",
                fontweight="bold")
    a = scenario.noise_amplitude
    fig.suptitle(title or f"noise on {signal}: uniform on [-{a:g}, {a:g}], held "
                 f"{scenario.noise_hold * 1e3:g} ms")
    return fig


def schematic_figure(plant: Plant, reference: Reference, q=None, title: str | None = None) -> Figure:
    """The arm on the horizontal plane at ``q`` (default qd(0)) and the reference's tip path: Fig. 1.

    Joint positions: elbow ``(L1 cos q1, L1 sin q1)``, tip ``elbow + L2 (cos(q1+q2), sin(q1+q2))``.
    """
    q = reference(0.0)[0] if q is None else np.asarray(q, float)
    if q.shape != (2,):
        raise ValueError(f"q must have shape (2,), got {q.shape}")
    t = np.linspace(0.0, 2 * np.pi / max(reference.w, 1e-9), 200)
    qd = reference(t)[0]

    def tip(q1, q2):
        ex, ey = plant.L1 * np.cos(q1), plant.L1 * np.sin(q1)
        return ex, ey, ex + plant.L2 * np.cos(q1 + q2), ey + plant.L2 * np.sin(q1 + q2)

    ex, ey, tx, ty = tip(q[0], q[1])
    _, _, px, py = tip(qd[:, 0], qd[:, 1])
    fig = Figure(figsize=(5.0, 4.2), dpi=_DPI, layout="constrained")
    ax = fig.subplots()
    ax.plot([0, ex, tx], [0, ey, ty], "-", color="0.25", linewidth=4, solid_capstyle="round")
    ax.plot([0, ex], [0, ey], "o", color="black", markersize=8)
    ax.plot([tx], [ty], "s", color="black", markersize=7)
    ax.plot(px, py, **{**DESIRED_STYLE, "label": "tip path of qd(t), eq. (67)"})
    ax.annotate(rf"$m_1$ = {plant.m1:g} kg, $L_1$ = {plant.L1:g} m", (ex / 2, ey / 2),
                textcoords="offset points", xytext=(20, -24), ha="center")
    ax.annotate(rf"$m_2$ = {plant.m2:g} kg, $L_2$ = {plant.L2:g} m", (tx, ty),
                textcoords="offset points", xytext=(-12, 4), ha="right")
    ax.annotate(rf"$q_1$ = {q[0]:.2f} rad", (0, 0), textcoords="offset points", xytext=(16, 18))
    ax.annotate(rf"$q_2$ = {q[1]:.2f} rad", (ex, ey), textcoords="offset points", xytext=(-8, 10),
                ha="right")
    span = plant.L1 + plant.L2
    ax.set_xlim(-0.15 * span, 1.05 * span)
    ax.set_ylim(-0.2 * span, 0.65 * span)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right", fontsize="small")
    fig.suptitle(title or "2-link arm on the horizontal plane")
    return fig


def paper_figure(number: int, result=None, *, data, seed: int = 0) -> Figure:
    """Paper figure ``number`` (1-8, see :data:`PAPER_FIGURES`) titled "Reproduces Fig. N: ...".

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
    """
    if number not in PAPER_FIGURES:
        raise ValueError(f"number must be one of {sorted(PAPER_FIGURES)}, got {number!r}")
    spec = PAPER_FIGURES[number]
    if spec.kind == "schematic":
        return schematic_figure(data.plant, data.reference, title=spec.title)
    if spec.kind == "noise":
        return noise_figure(data.scenario(spec.scenario), seed=seed, title=spec.title)
    if result is None:
        raise ValueError(f"Fig. {number} needs result (the section 6 batch)")
    return tracking_figure(result, spec.scenario, spec.link, title=spec.title)


def save_paper_figures(result, folder, *, data, numbers: Sequence[int] | None = None,
                       seed: int = 0) -> list[Path]:
    """Write paper figures as PNG into ``folder`` (created); return the written paths.

    Each file is written atomically (:func:`ptsmc._io.atomic_write`): an interrupted or failed
    write leaves the previous figure in place.
    """
    from ptsmc._io import atomic_write

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for n in (sorted(PAPER_FIGURES) if numbers is None else numbers):
        fig = paper_figure(n, result, data=data, seed=seed)
        path = folder / PAPER_FIGURES[n].filename
        with atomic_write(path, "wb") as fh:
            fig.savefig(fh, format="png")
        out.append(path)
    return out


def figures_step(result, data, root: Path, say) -> list[Path]:
    """``reproduce`` step: every paper figure into ``root/figures/`` (see :data:`PAPER_FIGURES`)."""
    return save_paper_figures(result, Path(root) / "figures", data=data)


# --------------------------------------------------------------------------------------------
# Notebook 01: the independent joint view
# --------------------------------------------------------------------------------------------


def inertia_figure(plant: Plant, q2_band: tuple[float, float] | None = None,
                   title: str | None = None) -> Figure:
    r"""Entries m_11, m_12, m_22 of M(q) over q2 in [-pi, pi] with the bounds of Assumption 1.

    The dotted lines are ``plant.inertia_bounds()`` (eq. 11); ``q2_band`` (e.g. the reference's
    range of q2, [0.2, 0.4] rad) is shaded.
    """
    q2 = np.linspace(-np.pi, np.pi, 721)
    M = plant.mass_matrix_q2(q2)
    b = plant.inertia_bounds()
    fig = Figure(figsize=(7.0, 3.8), dpi=_DPI, layout="constrained")
    ax = fig.subplots()
    entries = (("m_{11}", M[:, 0, 0], b.m11, "C0"), ("m_{12}", M[:, 0, 1], b.m12, "C1"),
               ("m_{22}", M[:, 1, 1], b.m22, "C2"))
    for name, y, (lo, hi), col in entries:
        ax.plot(q2, y, color=col, linewidth=1.6, label=rf"${name}(q_2)$")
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
    """
    t = np.linspace(0.0, duration, 2001)
    qd, dqd, ddqd = reference(t)
    parts = plant.coupling_torque(qd, dqd, ddqd)
    fig = Figure(figsize=(7.0, 5.6), dpi=_DPI, layout="constrained")
    axs = fig.subplots(2, 1, sharex=True)

    def styles(n):
        return (("inertial", rf"$m_{{{n}{n}}}\,\ddot q_{{d{n}}}$", {"color": "0.6", "linestyle": "-."}),
                ("cross", rf"$\sum_{{j\neq {n}}} m_{{{n}j}}\,\ddot q_{{dj}}$", {"color": "C0"}),
                ("coriolis", rf"$n_{n}(q_d, \dot q_d)$", {"color": "C1"}),
                ("friction", rf"$f_{n}(\dot q_d)$", {"color": "C2"}),
                ("d", rf"$d_{n}$ (coupling, eq. 4)", {"color": "black", "linewidth": 2.0}))

    for i, ax in enumerate(axs):
        for key, lab, st in styles(i + 1):
            ax.plot(t, parts[key][:, i], label=lab, **{"linewidth": 1.2, **st})
        ax.set_ylabel(rf"torque at joint {i + 1} [N m]")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", ncol=3, fontsize="x-small", framealpha=0.9)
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
    """
    t = np.asarray(t, float)
    V = np.asarray(V, float).reshape(t.size, -1)
    dV = np.asarray(dV, float).reshape(t.size, -1)
    fig = Figure(figsize=(7.0, 5.2), dpi=_DPI, layout="constrained")
    axs = fig.subplots(2, 1, sharex=True)
    for k in range(V.shape[1]):
        lab = labels[k] if k < len(labels) else f"column {k}"
        axs[0].semilogy(t, np.maximum(V[:, k], 1e-300), linewidth=_LW, label=lab, color=f"C{k}")
        axs[1].plot(t, dV[:, k], linewidth=_LW, label=lab, color=f"C{k}")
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
    """
    t = np.asarray(t, float)
    ratio = np.asarray(ratio, float).reshape(t.size, -1)
    fig = Figure(figsize=(7.0, 3.6), dpi=_DPI, layout="constrained")
    ax = fig.subplots()
    for k in range(ratio.shape[1]):
        lab = labels[k] if labels is not None and k < len(labels) else None
        ax.semilogy(t, ratio[:, k], linewidth=_LW, color=f"C{k}", label=lab)
    ax.axhline(gamma, color="black", linestyle="--", label=rf"certified $\gamma$ = {gamma:.3g}")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(r"$\|g(x)\| / \|x\|$ [1/s]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    fig.suptitle(title or r"Perturbation ratio against the certified $\gamma$")
    return fig
