"""Exercise 7 (open-ended): your own computed-torque law, checked and placed in the table.

The student writes a computed-torque controller [28] with the package's controller interface,
``tau = ctc_torque(t, q, dq, qd, dqd, ddqd)`` (shapes (2,) or (N, 2), batch axis first), on the
nominal Table 2 model, with gains of their choice. :func:`check_ctc` verifies the law against
:class:`~ptsmc.problem.controllers.ComputedTorqueController` with the same gains on random
states, then checks the gains and the design goal (:func:`goal_metrics`, that class in the
compiled kernel). :func:`metrics_table_with` simulates the student's own function
(:func:`simulate_law`, the package's numpy RK4 for Python laws with the compiled kernel's
conventions) and prints the paper's comparison table with the student's row added.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from ptsmc.errors import InputError
from ptsmc.problem.controllers import ComputedTorqueController
from ptsmc.problem.scenario import SCENARIO_NAMES
from ptsmc.simulation.metrics import METRIC_NAMES, METRIC_UNITS
from ptsmc.simulation.pylaw import PythonLaw, simulate_python
from ptsmc.simulation.rows import Row
from ptsmc.simulation.steps import DEFAULT_DT
from ptsmc_course.exercises.controller_check import check_controller
from ptsmc_course.exercises.feedback import Feedback, fmt

__all__ = ["EX7_DT", "simulate_law", "law_metrics", "metrics_table_with", "ctc_variants",
           "goal_metrics", "check_ctc"]

#: RK4 step of :func:`simulate_law` [s], the package's default
EX7_DT = DEFAULT_DT
#: RK4 is stable for real eigenvalues with |lambda dt| < 2.785; keep a margin
_RK4_REAL_LIMIT = 2.5


def simulate_law(torque: Callable, scenarios: Sequence, *, nominal, dt: float = EX7_DT,
                 seed: int = 0, duration: float | None = None) -> np.ndarray:
    """Simulate a controller function on each scenario; metrics as the compiled kernel's.

    The package's simulator for Python laws, :func:`ptsmc.simulation.pylaw.simulate_python`:
    one batch over the scenarios (the function is called with arrays of shape (N, 2)), with the
    conventions of :func:`ptsmc.simulation.simulate.simulate` (the same RK4, noise, disturbance
    and metrics of :mod:`ptsmc.simulation.metrics`).

    Parameters
    ----------
    torque : callable ``(t, q, dq, qd, dqd, ddqd) -> tau``
        Arrays of shape (N, 2); ``t`` a float [s].
    scenarios : sequence of Scenario
        One row each; the real plant is ``scenario.true_plant(nominal)``, the reference of
        eq. (67) the scenarios' (all must share one).
    nominal : Plant
        The arm of the data set (Table 2).
    dt : float
        RK4 step [s], > 0.
    seed : int
        Noise seed (stream 0 on every row, as :func:`~ptsmc.simulation.rows.make_rows`).
    duration : float, optional
        [s], default the first scenario's (all must share it).

    Returns
    -------
    ndarray, shape (N, 8, 2)
        Metrics in the order of ``METRIC_NAMES`` per row and joint; NaN where the state left
        the simulator's bounds (the row diverged).
    """
    law = PythonLaw(torque, name=getattr(torque, "__name__", None) or "the law")
    scs = list(scenarios)
    if not scs:
        raise InputError("scenarios must hold at least one Scenario")
    rows = [Row(sc.true_plant(nominal), law, sc) for sc in scs]
    return simulate_python(rows, dt=dt, seed=seed, duration=duration, record_every=0,
                           on_failure="nan").metrics


def law_metrics(torque: Callable, scenario: str = "uncertainty", *, data, **kwargs) -> dict:
    """Metrics of a controller function in one named scenario (section 6), by :func:`simulate_law`.

    Parameters
    ----------
    torque : callable ``(t, q, dq, qd, dqd, ddqd) -> tau``
    scenario : str
        A scenario of ``data``.
    data : ptsmc.problem.dataset.Dataset
    **kwargs
        Passed to :func:`simulate_law` (``dt``, ``seed``, ``duration``).

    Returns
    -------
    dict
        Metric name (``METRIC_NAMES``) -> ndarray, shape (2,), per joint.
    """
    met = simulate_law(torque, [data.scenario(scenario)], nominal=data.plant, **kwargs)[0]
    return {m: met[i] for i, m in enumerate(METRIC_NAMES)}


def metrics_table_with(torque: Callable, label: str = "your law", *, data,
                       scenarios: Sequence[str] = SCENARIO_NAMES,
                       metrics: Sequence[str] = ("rms", "peak_tau", "chattering"),
                       seed: int = 0) -> str:
    """Tabulate section 6's comparison with one more row: ``torque`` (:func:`simulate_law`).

    The four compared laws come from the compiled kernel with the data set's gains; the extra
    row from the student's own function. Values are the maximum over the two joints.

    Parameters
    ----------
    torque : callable ``(t, q, dq, qd, dqd, ddqd) -> tau``
    label : str
        The extra row's name.
    data : ptsmc.problem.dataset.Dataset
        The arm, the compared laws with their gains, the scenarios.
    scenarios, metrics : sequence of str
        The table's scenarios (default the paper's four, :data:`SCENARIO_NAMES`) and metric
        columns.
    seed : int
        Noise seed.

    Returns
    -------
    str
        A fixed-width table, one line per (controller, scenario).
    """
    from ptsmc.simulation.rows import make_rows
    from ptsmc.simulation.simulate import simulate

    units = dict(zip(METRIC_NAMES, METRIC_UNITS, strict=True))
    from ptsmc.problem.controllers import COMPARED

    # a stub or a broken law: one line "Exercise 7: ..." before any simulation, not a traceback
    name = getattr(torque, "__name__", "the law")
    zeros = np.zeros((len(scenarios), 2))
    Feedback(7).call(name, torque, 0.0, zeros, zeros, zeros, zeros, zeros,
                     where=f"on a batch of shape {zeros.shape}")
    scs = [data.scenario(s) for s in scenarios]
    names = list(COMPARED)
    res = simulate(make_rows([data.controller(c) for c in names], scs, data.plant), seed=seed,
                   record_every=0)
    idx = [METRIC_NAMES.index(m) for m in metrics]
    own = simulate_law(torque, scs, nominal=data.plant, seed=seed)
    labels = [data.controllers[c].label for c in names]
    wl = max(len(x) for x in [*labels, label, "controller"]) + 2
    ws = max(len(s) for s in [*scenarios, "scenario"]) + 2
    heads = [f"{m} [{units[m]}]" for m in metrics]
    wm = max(12, *(len(h) for h in heads)) + 2
    lines = [f"{'controller':<{wl}}{'scenario':<{ws}}" + "".join(f"{h:>{wm}}" for h in heads)]
    for r, row in enumerate(res.rows):
        vals = res.metrics[r][idx].max(axis=1)
        lines.append(f"{labels[r // len(scs)]:<{wl}}{row.scenario.name:<{ws}}"
                     + "".join(f"{v:>{wm}.4g}" for v in vals))
    for s, sc in enumerate(scs):
        vals = own[s][idx].max(axis=1)
        lines.append(f"{label:<{wl}}{sc.name:<{ws}}" + "".join(f"{v:>{wm}.4g}" for v in vals))
    return "\n".join(lines)


def ctc_variants(kp, kv, model) -> dict[str, Callable]:
    """Typical wrong versions of computed torque [28], keyed by the hint that names the slip.

    Parameters
    ----------
    kp, kv : pair of float
        The gains [1/s^2], [1/s].
    model : Plant
        The nominal model M^, N^, F^.

    Returns
    -------
    dict hint -> callable ``(t, q, dq, qd, dqd, ddqd) -> tau``
    """
    kp, kv = np.asarray(kp, float), np.asarray(kv, float)

    def law(with_m=True, with_n=True, with_f=True, sign=1.0, swap=False):
        def f(t, q, dq, qd, dqd, ddqd):
            e, de = sign * (qd - q), sign * (dqd - dq)
            v = ddqd + (kp * de + kv * e if swap else kv * de + kp * e)
            tau = np.einsum("...ij,...j->...i", model.mass_matrix(q), v) if with_m else v
            if with_n:
                tau = tau + model.coriolis(q, dq)
            if with_f:
                tau = tau + model.friction(dq)
            return tau
        return f

    return {
        "the outer loop v = qd'' + Kv e' + Kp e must be multiplied by the model's M(q)":
            law(with_m=False),
        "the Coriolis/centrifugal term N(q, q') of the model is missing": law(with_n=False),
        "the friction term F(q') of the model is missing": law(with_f=False),
        "the sign is flipped: e = qd - q": law(sign=-1.0),
        "Kp multiplies e and Kv multiplies e' (not the other way round)": law(swap=True),
    }


def goal_metrics(controller, *, data, seed: int = 0) -> dict:
    """Compute the two numbers of exercise 7's goal for a package controller (compiled kernel).

    Parameters
    ----------
    controller : Controller
        A law of the package (:class:`ComputedTorqueController` with the student's gains).
    data : ptsmc.problem.dataset.Dataset
        The arm and the ``uncertainty`` and ``noise`` scenarios.
    seed : int
        Noise seed.

    Returns
    -------
    dict
        ``rms_uncertainty`` [rad]: RMS error after the transient in the ``uncertainty``
        scenario, and ``chattering_noise`` [N m/s]: chattering index in the ``noise`` scenario
        (noise seed ``seed``), each the maximum over the two joints.
    """
    from ptsmc.simulation.rows import make_rows
    from ptsmc.simulation.simulate import simulate

    scs = [data.scenario("uncertainty"), data.scenario("noise")]
    res = simulate(make_rows([controller], scs, data.plant), seed=seed, record_every=0)
    return {"rms_uncertainty": float(res.metric("rms")[0].max()),
            "chattering_noise": float(res.metric("chattering")[1].max())}


def check_ctc(ctc_torque, ctc_kp, ctc_kv, *, data, n_checks: int = 200, seed: int = 0,
              noise_seed: int = 0, graded: bool = False) -> dict:
    """Exercise 7: ``ctc_torque`` is computed torque, and its gains beat the proposed law twice.

    1. The law: ``tau = M^(q)(qd'' + Kv e' + Kp e) + N^(q, q') + F^(q')`` on the nominal
       Table 2 model, compared with :class:`ComputedTorqueController` (same gains) on
       ``n_checks`` seeded random states (:func:`check_controller`, 1e-9 + 1e-9 |tau| N m).
    2. The gains: positive pairs whose error dynamics ``e'' + kv e' + kp e = 0`` do not
       oscillate (kv_i >= 2 sqrt(kp_i)) and whose fastest pole times dt = 1 ms stays inside
       RK4's stability interval (2.5 of 2.785).
    3. The goal (:func:`goal_metrics`): a smaller RMS error than the proposed law in the
       ``uncertainty`` scenario *and* a smaller chattering index in the ``noise`` scenario
       (noise seed ``noise_seed``; the autograder's hidden test uses other seeds). Stiff gains
       win the first and lose the second: the feasible band is a design choice. Step 1 showed
       that the student's function equals :class:`ComputedTorqueController` with these gains, so
       the goal is simulated with that class in the compiled kernel (milliseconds);
       :func:`metrics_table_with` simulates the student's own function.

    Parameters
    ----------
    ctc_torque : callable ``(t, q, dq, qd, dqd, ddqd) -> tau``
    ctc_kp, ctc_kv : pair of float
        Position gains [1/s^2] and velocity gains [1/s].
    data : ptsmc.problem.dataset.Dataset
        The nominal model (the arm), the proposed law, the scenarios.
    n_checks, seed : int
        The random batch of step 1.
    noise_seed : int
        Noise seed of step 3.
    graded : bool
        Graded mode: the hint, not the expected value.

    Returns
    -------
    dict
        :func:`goal_metrics` of the student's gains and of the proposed law (``*_proposed``).

    Raises
    ------
    ExerciseError
        Any step fails; the message names the step.
    """
    fb = Feedback(7, graded)
    kp = fb.array("ctc_kp", ctc_kp, shape=(2,), expect="a pair (kp1, kp2) [1/s^2]")
    kv = fb.array("ctc_kv", ctc_kv, shape=(2,), expect="a pair (kv1, kv2) [1/s]")
    if np.any(kp <= 0) or np.any(kv <= 0):
        fb.problem(f"ctc_kp and ctc_kv should be positive, got {fmt(kp)} and {fmt(kv)}")
    ctc = ComputedTorqueController(kp=tuple(kp), kv=tuple(kv), model=data.plant)
    check_controller(ctc_torque, ctc, n_checks=n_checks, seed=seed, name="ctc_torque",
                     exercise=7, variants=ctc_variants(kp, kv, data.plant), graded=graded)
    if np.any(kv < 2.0 * np.sqrt(kp) * (1 - 1e-12)):
        fb.problem(f"with kv = {fmt(kv)} and kp = {fmt(kp)} the error dynamics e'' + kv e' + "
                   f"kp e = 0 oscillate (damping ratio kv / (2 sqrt(kp)) < 1) -- choose "
                   f"kv_i >= 2 sqrt(kp_i)")
    fastest = float(np.max((kv + np.sqrt(np.maximum(kv**2 - 4 * kp, 0.0))) / 2))
    if fastest * EX7_DT > _RK4_REAL_LIMIT:
        fb.problem(f"the fastest error pole, -{fastest:.4g} 1/s, times dt = {EX7_DT:g} s is "
                   f"beyond RK4's stability interval ({_RK4_REAL_LIMIT:g}) -- lower kv")
    own = goal_metrics(ctc, data=data, seed=noise_seed)
    prop = goal_metrics(data.controller("proposed"), data=data, seed=noise_seed)
    if not own["rms_uncertainty"] < prop["rms_uncertainty"]:
        what = "" if graded else (f" ({own['rms_uncertainty']:.3g} rad vs "
                                  f"{prop['rms_uncertainty']:.3g} rad)")
        fb.problem(f"in the 'uncertainty' scenario the RMS error with your gains is not below "
                   f"the proposed law's{what} -- stiffer gains (larger kp, kv >= 2 sqrt(kp))")
    if not own["chattering_noise"] < prop["chattering_noise"]:
        what = "" if graded else (f" ({own['chattering_noise']:.4g} vs "
                                  f"{prop['chattering_noise']:.4g} N m/s)")
        fb.problem(f"in the 'noise' scenario (seed {noise_seed}) the chattering index with your "
                   f"gains is not below the proposed law's{what} -- softer gains: the feedback "
                   f"multiplies the measurement noise by M(q) Kv and M(q) Kp")
    fb.ok()
    return {**own, **{f"{k}_proposed": v for k, v in prop.items()}}
