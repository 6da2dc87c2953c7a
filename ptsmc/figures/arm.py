"""Figures of the arm model (notebook 01): the animation, the inertia bounds, the coupling torque."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ptsmc.errors import InputError
from ptsmc.figures.style import CONTROLLER_COLORS, SCREEN_DPI
from ptsmc.problem.plant import Plant
from ptsmc.problem.reference import Reference

__all__ = [
    "arm_animation",
    "inertia_figure",
    "coupling_figure",
]


#: the animation's width [in]: at the least resolution, ANIMATION_MIN_DPI, 480 px, readable in
#: the book (the frames are PNG images of fixed size)
ANIMATION_WIDTH = 4.8
#: the least resolution of the animation's frames [dots per inch]
ANIMATION_MIN_DPI = 100


def arm_animation(plant: Plant, result, row: int = 0, frames: int = 16, t_end: float = 3.0,
                  dpi: int = ANIMATION_MIN_DPI, title: str | None = None):
    r"""Animate the arm of eq. (66) following the reference: a simulated row, frame by frame.

    Each frame draws the arm at the simulated q(t) (dark, solid), the arm at the desired qd(t) of
    eq. (67) (light grey, under it) and the tip's path so far; the legend sits under the axes,
    clear of the arm. Forward kinematics as in :func:`schematic_figure`. Embed it in a notebook
    with ``HTML(anim.to_jshtml())``: it then plays in a static view (GitHub, a static book)
    without a kernel. The frames are :data:`ANIMATION_WIDTH` inches wide: 480 px at the least
    resolution.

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
        Resolution of the frames [dots per inch], 100-200 (:data:`ANIMATION_MIN_DPI`).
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
    if isinstance(dpi, bool) or not isinstance(dpi, (int, np.integer)) \
            or not ANIMATION_MIN_DPI <= dpi <= 200:
        raise InputError(f"dpi must be an integer in [{ANIMATION_MIN_DPI}, 200], got {dpi!r}")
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
    fig = Figure(figsize=(ANIMATION_WIDTH, 3.9), dpi=dpi, layout="constrained")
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
    fig.legend(handles=[ghost, arm, trail], loc="outside lower center", ncols=3, fontsize=8,
               frameon=False)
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
    fig = Figure(figsize=(7.0, 3.8), dpi=SCREEN_DPI, layout="constrained")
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
    fig = Figure(figsize=(7.6, 5.6), dpi=SCREEN_DPI, layout="constrained")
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
