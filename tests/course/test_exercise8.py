"""ptsmc_course.exercises.ex8_digital: the lowest stable rate, checked against hand-built loops.

The reference answers are computed here without ptsmc.analysis.digital: the student's function
written as the notebook's solution (python-control ``c2d`` of the 4-state linearised arm), and
for the decoupled gains of EX8_GAINS the scalar mode of the smallest inertia eigenvalue with its
ZOH written out by hand (frictionless: F = [[1, T], [0, 1]], G = [T^2 / (2m), T / m]).
"""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest
from ptsmc_course import exercises as ex
from ptsmc_course.exercises import ExerciseError
from scipy.optimize import brentq

from ptsmc.problem.dataset import load_dataset

DS = load_dataset()
PLANT = DS.plant


def _radius(gains, T, q2, delay):
    """Spectral radius of the sampled linear loop, built as the notebook's solution does."""
    kp, h, c = (np.asarray(gains[k], float) for k in ("kp", "h", "c"))
    Kp, Kd = np.diag(kp + h * c / gains["phi"]), np.diag(h / gains["phi"])
    Mi = np.linalg.inv(PLANT.mass_matrix(np.array([0.0, q2])))
    A = np.block([[np.zeros((2, 2)), np.eye(2)],
                  [np.zeros((2, 2)), -Mi @ np.diag([PLANT.v1, PLANT.v2])]])
    B = np.vstack([np.zeros((2, 2)), Mi])
    d = ct.c2d(ct.ss(A, B, np.eye(4), np.zeros((4, 2))), T, "zoh")
    K = np.hstack([Kp, Kd])
    Ad = d.A - d.B @ K if delay == 0 else np.block([[d.A, d.B], [-K, np.zeros((2, 2))]])
    return float(max(abs(np.linalg.eigvals(Ad))))


def lowest_rate(gains, q2, delay):
    """The student's function: grow T until unstable, then bisect to 0.01 % (memoised here)."""
    key = (tuple(sorted((k, tuple(np.ravel(v))) for k, v in gains.items())), q2, delay)
    if key not in _MEMO:
        _MEMO[key] = _lowest_rate(gains, q2, delay)
    return _MEMO[key]


_MEMO: dict = {}


def _lowest_rate(gains, q2, delay):
    lo = hi = 1e-5
    while _radius(gains, hi, q2, delay) < 1:
        lo, hi = hi, hi * 1.5
    while hi - lo > 1e-4 * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _radius(gains, mid, q2, delay) < 1 else (lo, mid)
    return 1 / lo


def _scalar_boundary(m, kp, kd, delay):
    """Largest stable T of m z'' = -kp z - kd z' sampled with ZOH (eigenvalues of a 2x2 / 3x3)."""
    def radius(T):
        F = np.array([[1.0, T], [0.0, 1.0]])
        G = np.array([[T * T / (2 * m)], [T / m]])
        K = np.array([[kp, kd]])
        A = F - G @ K if delay == 0 else np.block([[F, G], [-K, np.zeros((1, 1))]])
        return max(abs(np.linalg.eigvals(A)))

    T = 1e-5
    while radius(T) < 1:
        T *= 1.1
    return brentq(lambda x: radius(x) - 1, T / 1.1, T, xtol=1e-14)


@pytest.fixture(scope="module")
def hand():
    """The answers for EX8_GAINS (equal joints: the loop splits into the modes of M)."""
    g = ex.EX8_GAINS
    kp, kd = g["kp"][0] + g["h"][0] * g["c"][0] / g["phi"], g["h"][0] / g["phi"]
    assert (kp, kd) == (2005.0, 500.0)

    def m_min(q2):
        return float(np.linalg.eigvalsh(PLANT.mass_matrix(np.array([0.0, q2])))[0])

    return {"f_min": 1 / _scalar_boundary(m_min(0.0), kp, kd, 0),
            "f_min_delay": 1 / _scalar_boundary(m_min(0.0), kp, kd, 1),
            "at_pi": 1 / _scalar_boundary(m_min(math.pi), kp, kd, 0)}


def test_the_students_function_agrees_with_the_scalar_modes(hand):
    assert lowest_rate(ex.EX8_GAINS, 0.0, 0) == pytest.approx(hand["f_min"], rel=2e-3)
    assert lowest_rate(ex.EX8_GAINS, 0.0, 1) == pytest.approx(hand["f_min_delay"], rel=2e-3)
    assert lowest_rate(ex.EX8_GAINS, math.pi, 0) == pytest.approx(hand["at_pi"], rel=2e-3)


def test_exercise8_accepts_the_hand_answer(hand, capsys):
    ex.check_lowest_rate(lowest_rate, hand["f_min"], hand["f_min_delay"], 0.0, data=DS)
    ex.check_lowest_rate(lowest_rate, hand["f_min"] * 1.005, hand["f_min_delay"], -2 * math.pi,
                         data=DS, hidden=True)
    assert capsys.readouterr().out.count("Exercise 8: correct") == 2


def test_exercise8_hidden_gains_are_new_and_unequal():
    assert ex.EX8_HIDDEN_GAINS != ex.EX8_GAINS
    assert ex.EX8_HIDDEN_GAINS["h"][0] != ex.EX8_HIDDEN_GAINS["h"][1]


def _typed(hand):
    """The package's numbers for the notebook's gains typed into a table, whatever it is asked."""
    from ptsmc_course.exercises.ex8_digital import _POINTS

    table = {(q2, d): lowest_rate(ex.EX8_GAINS, q2, d) for q2, d in _POINTS}
    return lambda gains, q2, delay: table.get((q2, delay), hand["f_min"])


def test_exercise8_hidden_test_catches_typed_in_numbers(hand):
    typed = _typed(hand)
    ex.check_lowest_rate(typed, hand["f_min"], hand["f_min_delay"], 0.0, data=DS)
    with pytest.raises(ExerciseError, match=r"^Exercise 8: lowest_rate\(gains=\{'kp': \(10.0, 3.0\).*"
                                            r"q2=0.3, delay=0\) is not right"):
        ex.check_lowest_rate(typed, hand["f_min"], hand["f_min_delay"], 0.0, data=DS,
                             hidden=True, graded=True)


def test_exercise8_names_the_notebooks_gains_used_for_others(hand):
    """A function that ignores its gains and uses EX8_GAINS: right here, wrong in the hidden test."""
    def fixed(gains, q2, delay):
        return lowest_rate(ex.EX8_GAINS, q2, delay)

    ex.check_lowest_rate(fixed, hand["f_min"], hand["f_min_delay"], 0.0, data=DS)
    with pytest.raises(ExerciseError, match=r"q2=0.3, delay=0\) is not right .* -- that is the rate "
                                            r"of EX8_GAINS: build the loop from the gains"):
        ex.check_lowest_rate(fixed, hand["f_min"], hand["f_min_delay"], 0.0, data=DS,
                             hidden=True, graded=True)


@pytest.mark.parametrize("change, match", [
    ({"f_min": None}, "f_min is None"),
    ({"f_min": ...}, "f_min is still ..."),
    ({"f_min": "fast"}, "f_min should be a number"),
    ({"f_min": True}, "f_min should be a number"),
    ({"f_min": math.nan}, "finite"),
    ({"f_min_delay": "f_min"}, "rate without delay"),
    ({"f_min": "f_min_delay"}, "rate with the delay"),
    ({"f_min": "at_pi"}, "scan q2"),
    ({"f_min": "period"}, "not the period"),
    ({"f_min": "angular"}, "not an angular frequency"),
    ({"f_min": "low"}, "unstable at that rate"),
    ({"f_min": "high"}, "already stable"),
    ({"q2_worst": 1.0}, "q2_worst should be 0 rad"),
])
def test_exercise8_hints_on_the_values(hand, change, match):
    special = {"f_min_delay": hand["f_min_delay"], "f_min": hand["f_min"], "at_pi": hand["at_pi"],
               "period": 1 / hand["f_min"], "angular": 2 * math.pi * hand["f_min"],
               "low": 0.9 * hand["f_min"], "high": 1.1 * hand["f_min"]}
    args = {"f_min": hand["f_min"], "f_min_delay": hand["f_min_delay"], "q2_worst": 0.0}
    for k, v in change.items():
        args[k] = special.get(v, v) if isinstance(v, str) and v in special else v
    with pytest.raises(ExerciseError, match=match):
        ex.check_lowest_rate(lowest_rate, data=DS, **args)


@pytest.mark.parametrize("wrong, match", [
    (lambda g, q2, d: 1 / lowest_rate(g, q2, d), r"lowest_rate\(EX8_GAINS, q2=0, delay=0\) .* "
                                                 r"not the period in s"),
    (lambda g, q2, d: lowest_rate(g, q2, 0), r"delay=1\) .* that is the rate without delay"),
    (lambda g, q2, d: None, r"lowest_rate\(EX8_GAINS, q2=0, delay=0\) is None"),
    (lambda g: 1.0, r"calling lowest_rate as lowest_rate\(EX8_GAINS, q2=0, delay=0\) raised "
                    r"TypeError"),
], ids=["period", "no-delay", "none", "signature"])
def test_exercise8_hints_on_the_function(hand, wrong, match):
    with pytest.raises(ExerciseError, match=r"^Exercise 8: .*" + match):
        ex.check_lowest_rate(wrong, hand["f_min"], hand["f_min_delay"], 0.0, data=DS)


def test_exercise8_graded_hides_the_value(hand):
    with pytest.raises(ExerciseError) as info:
        ex.check_lowest_rate(lowest_rate, 0.9 * hand["f_min"], hand["f_min_delay"], 0.0,
                             data=DS, graded=True)
    assert f"{hand['f_min']:.4g}" not in str(info.value)
    assert "is not right (got" in str(info.value) and "unstable at that rate" in str(info.value)
