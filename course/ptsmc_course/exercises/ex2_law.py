"""Exercise 2: the proposed law, eq. (5)-(8) with the boundary layer of Remark 3."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np

from ptsmc.problem.controllers import ProposedController
from ptsmc_course.exercises.controller_check import check_controller
from ptsmc_course.exercises.feedback import Feedback
from ptsmc_course.exercises.problems import proposed_gains

__all__ = ["EX2_OTHER_GAINS", "EX2_HIDDEN_GAINS", "proposed_variants", "check_proposed_law"]

#: a second gain set the checker also uses, so that typed-in Remark 3 numbers are caught
EX2_OTHER_GAINS = {"kp": (3.0, 8.0), "h": (20.0, 40.0), "c": (2.0, 7.0), "phi": 0.1}
#: the gain set of the autograder's hidden test
EX2_HIDDEN_GAINS = {"kp": (0.5, 12.0), "h": (90.0, 7.0), "c": (11.0, 0.5), "phi": 0.02}


def proposed_variants(g: Mapping) -> dict[str, Callable]:
    """Typical wrong versions of eq. (8) for gains ``g``, keyed by the hint that names the slip.

    Parameters
    ----------
    g : mapping with ``kp``, ``h``, ``c`` (pairs) and ``phi`` (float)

    Returns
    -------
    dict hint -> callable ``(t, q, dq, qd, dqd, ddqd) -> tau``
    """
    kp, h, c, phi = (np.asarray(g[k], float) for k in ("kp", "h", "c", "phi"))

    def law(sign=1.0, switch=None, with_kp=True, swap=False, phi_mul=False):
        def f(t, q, dq, qd, dqd, ddqd):
            e, de = sign * (qd - q), sign * (dqd - dq)
            s = (e + c * de) if swap else (de + c * e)
            if switch is not None:
                sw = switch(s)
            else:
                sw = np.clip(s * phi if phi_mul else s / phi, -1.0, 1.0)
            return (kp * e if with_kp else 0.0) + h * sw
        return f

    return {
        "the sign is flipped: the paper's error is e = qd - q, not q - qd": law(sign=-1.0),
        "inside the boundary layer use sat(s / phi), not sign(s)": law(switch=np.sign),
        "the proportional term kp_i e_i is missing": law(with_kp=False),
        "the sliding variable is s = e' + c e (c multiplies e, not e')": law(swap=True),
        "sat takes s / phi, not s * phi": law(phi_mul=True),
        "the saturation is missing: sat(x) = min(1, max(-1, x))": law(switch=lambda s: s / phi),
    }


def check_proposed_law(proposed_torque, n_checks: int = 200, seed: int = 0, *, data,
                       gain_sets: Sequence[Mapping] | None = None, graded: bool = False) -> None:
    """Exercise 2: ``proposed_torque`` implements eq. (8) with the boundary layer of Remark 3.

    Parameters
    ----------
    proposed_torque : callable
        ``proposed_torque(t, q, dq, qd, dqd, ddqd, kp, h, c, phi) -> tau``, arrays of shape (2,)
        or (N, 2); ``kp, h, c`` pairs, ``phi`` a float.
    n_checks, seed : int
        Size and seed of the random batch (see :func:`check_controller`).
    data : ptsmc.problem.dataset.Dataset
        Gives the proposed law's gains (Remark 3), the first gain set checked.
    gain_sets : sequence of mappings, optional
        The gains to check with (default: the data set's and :data:`EX2_OTHER_GAINS`).
    graded : bool
        Graded mode: the hint, not the expected torque.

    Raises
    ------
    ExerciseError
        A torque differs from :class:`~ptsmc.problem.controllers.ProposedController` by more
        than 1e-9 + 1e-9 |tau| N m, for any of the gain sets.
    """
    fb = Feedback(2, graded)
    fb.given("proposed_torque", proposed_torque,
             "a function (t, q, dq, qd, dqd, ddqd, kp, h, c, phi) -> tau")
    sets = [proposed_gains(data), EX2_OTHER_GAINS] if gain_sets is None else list(gain_sets)
    for gains in sets:
        def fn(t, q, dq, qd, dqd, ddqd, _g=gains):
            return proposed_torque(t, q, dq, qd, dqd, ddqd, **_g)
        label = ", ".join(f"{k} = {v}" for k, v in gains.items())
        check_controller(fn, ProposedController(**gains), n_checks=n_checks, seed=seed,
                         name=f"proposed_torque with {label}", exercise=2,
                         variants=proposed_variants(gains), graded=graded)
    fb.ok()
