"""Exercise 6: the boundary-layer trade-off of Remark 3 (chattering against tracking)."""

from __future__ import annotations

import numpy as np

from ptsmc.errors import InputError
from ptsmc_course.exercises.feedback import Feedback, close
from ptsmc_course.exercises.problems import proposed_gains

__all__ = ["EX6_RMS_MAX", "EX6_CHATTERING_MAX", "EX6_SEED", "EX6_METRIC_RTOL",
           "boundary_layer_metrics", "check_boundary_layer"]

#: bound on the max over joints of the RMS error [rad] (noise scenario, seed EX6_SEED)
EX6_RMS_MAX = 2.5e-3
#: bound on the max over joints of the chattering index [N m/s]
EX6_CHATTERING_MAX = 1000.0
#: noise seed of the exercise
EX6_SEED = 0
#: tolerance between the student's reported metrics and the checker's re-simulation
EX6_METRIC_RTOL = 0.02


#: unit slips of the reported metrics: (factor on the right value, hint)
_UNIT_SLIPS = {
    "rms_choice": ((1e3, "that is the RMS error in mrad: report it in rad, as .metric('rms') "
                         "gives it"),
                   (1e-3, "that is the RMS error divided by 1000: report it in rad, as "
                          ".metric('rms') gives it")),
    "chat_choice": ((1e-3, "that is the chattering index in kN m/s: report it in N m/s, as "
                           ".metric('chattering') gives it"),
                    (1e3, "that is the chattering index times 1000: report it in N m/s, as "
                          ".metric('chattering') gives it")),
}


def _controller(data, phi: float):
    from ptsmc.problem.controllers import ProposedController

    g = proposed_gains(data)
    return ProposedController(kp=g["kp"], h=g["h"], c=g["c"], phi=phi)


def boundary_layer_metrics(phis, seed: int = EX6_SEED, *, data) -> tuple[np.ndarray, np.ndarray]:
    """Max over joints of the RMS error [rad] and of the chattering index [N m/s] for each phi.

    Proposed law with the Remark 3 gains and boundary layer ``phi`` [rad/s], the ``noise``
    scenario of the data set, Table 2 arm, noise seed ``seed``, RK4 at 1 ms halved until below
    0.95 times the stability limit (:func:`ptsmc.simulation.steps.auto_step`: a thin layer
    is stiff).

    Parameters
    ----------
    phis : float or sequence of float
        Boundary layers [rad/s], > 0.
    seed : int
        Noise seed.
    data : ptsmc.problem.dataset.Dataset
        The arm, the proposed gains and the ``noise`` scenario.

    Returns
    -------
    rms, chattering : ndarray, shape (len(phis),)
    """
    from ptsmc.simulation.rows import Row, make_rows
    from ptsmc.simulation.simulate import simulate
    from ptsmc.simulation.steps import auto_step

    try:
        arr = np.atleast_1d(np.asarray(phis, dtype=float))
    except (TypeError, ValueError):
        raise InputError(f"phis must be a number or a 1-D sequence of numbers > 0 [rad/s], "
                         f"got {phis!r}") from None
    if arr.ndim != 1:
        raise InputError(f"phis must be a number or a 1-D sequence, got shape {arr.shape}")
    sc = data.scenario("noise")
    rms, chat = np.empty(arr.size), np.empty(arr.size)
    for k, phi in enumerate(float(p) for p in arr):
        ctrl = _controller(data, phi)
        dt = auto_step([Row(sc.true_plant(data.plant), ctrl, sc)], sc.duration, margin=0.95)
        res = simulate(make_rows([ctrl], [sc], data.plant), dt=dt, seed=seed, record_every=0,
                       check_step=False)
        rms[k] = res.metric("rms")[0].max()
        chat[k] = res.metric("chattering")[0].max()
    return rms, chat


def check_boundary_layer(phi_choice, rms_choice, chat_choice, *, data, seed: int = EX6_SEED,
                         graded: bool = False) -> None:
    """Exercise 6: ``phi_choice`` keeps chattering <= 1000 N m/s and RMS error <= 2.5 mrad.

    The checker re-simulates ``phi_choice`` (:func:`boundary_layer_metrics`: noise scenario,
    ``seed``) and checks both bounds (:data:`EX6_CHATTERING_MAX`, :data:`EX6_RMS_MAX`, max over
    the two joints); the student's own measured metrics must agree with the re-simulation for
    :data:`EX6_SEED` within 2 %. The autograder's hidden test passes other seeds: a choice
    with no margin fails there.

    Parameters
    ----------
    phi_choice : float
        Boundary layer [rad/s], > 0.
    rms_choice : float
        The student's max-over-joints RMS error for it [rad].
    chat_choice : float
        The student's max-over-joints chattering index for it [N m/s].
    data : ptsmc.problem.dataset.Dataset
        The arm, the proposed gains and the ``noise`` scenario.
    seed : int
        Noise seed of the bound check.
    graded : bool
        Graded mode: the hint, not the checker's metrics.

    Raises
    ------
    ExerciseError
        A bound is violated or a reported metric disagrees with the re-simulation.
    """
    fb = Feedback(6, graded)
    phi = fb.scalar("phi_choice", phi_choice, "rad/s")
    if phi <= 0:
        fb.problem(f"phi_choice should be a finite number > 0 [rad/s], got {phi:g}")
    try:
        rms, chat = (float(a[0]) for a in boundary_layer_metrics([phi], seed=seed, data=data))
    except ValueError as exc:  # a layer so thin that RK4 needs too many steps
        fb.problem(f"phi_choice = {phi:g} cannot be simulated ({exc}) -- a layer this thin "
                   f"is sgn-like and chatters far above the bound; choose a larger phi")
    if chat > EX6_CHATTERING_MAX:
        val = "" if graded else f" {chat:.4g} N m/s,"
        fb.problem(f"with phi_choice = {phi:g} (noise seed {seed}) the chattering index is{val} "
                   f"above the bound {EX6_CHATTERING_MAX:g} N m/s -- a wider boundary layer "
                   f"(larger phi) smooths the torque")
    if rms > EX6_RMS_MAX:
        val = "" if graded else f" {rms:.4g} rad,"
        fb.problem(f"with phi_choice = {phi:g} (noise seed {seed}) the RMS error is{val} above "
                   f"the bound {EX6_RMS_MAX:g} rad -- a narrower boundary layer (smaller phi) "
                   f"tracks tighter")
    if seed != EX6_SEED:
        rms, chat = (float(a[0]) for a in boundary_layer_metrics([phi], seed=EX6_SEED, data=data))
    for name, value, want, unit in (("rms_choice", rms_choice, rms, "rad"),
                                    ("chat_choice", chat_choice, chat, "N m/s")):
        v = fb.scalar(name, value, unit)
        if not close(v, want, rtol=EX6_METRIC_RTOL):
            hint = (f"simulate the 'noise' scenario with seed {EX6_SEED} and take "
                    f".metric(...).max() over both joints")
            for factor, slip in _UNIT_SLIPS[name]:
                if close(v, factor * want, rtol=EX6_METRIC_RTOL):
                    hint = slip
                    break
            fb.fail(f"{name}, the max over both joints for phi = {phi:g} [{unit}],", want=want,
                    got=v, hint=f"{hint} (rtol {EX6_METRIC_RTOL:g})")
    fb.ok()
