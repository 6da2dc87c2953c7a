"""ptsmc.exercises: every checker accepts the right answer and names the mistake in wrong ones."""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest
from helpers import mentions
from ptsmc_course import exercises as ex
from ptsmc_course.exercises import ExerciseError

from ptsmc.errors import InputError, InputTypeError
from ptsmc.problem.controllers import ProposedController
from ptsmc.problem.dataset import load_dataset

DS = load_dataset()  # the packaged Table 2 data set
LAW = DS.controller("proposed")  # Remark 3

# --------------------------------------------------------------------------------------------
# Exercise 1
# --------------------------------------------------------------------------------------------


def _M_of(arm=ex.EX1_ARM, cos_factor=2.0):
    def M_of(q2):
        cq = math.cos(q2)
        m11 = (arm.m1 + arm.m2) * arm.L1**2 + arm.m2 * arm.L2**2 + cos_factor * arm.m2 * arm.L1 \
            * arm.L2 * cq
        m12 = arm.m2 * arm.L2**2 + arm.m2 * arm.L1 * arm.L2 * cq
        return np.array([[m11, m12], [m12, arm.m2 * arm.L2**2]])
    return M_of


# hand computation: M11 = 2.48 + 0.96 cos q2, M12 = 0.32 + 0.48 cos q2, M22 = 0.32, cos in [-1/2, 1]
EX1_RIGHT = {"m11": (2.0, 3.44), "m12": (0.08, 0.8), "m22": (0.32, 0.32)}


def _bounds_of(arm=ex.EX1_ARM, interior=True, full=False):
    """M_bounds_of by hand: cos q2 is extreme at the ends or at a multiple of pi inside."""
    def M_bounds_of(lo, hi):
        qs = [lo, hi] + ([0.0, math.pi, -math.pi] if interior else [])
        cs = [math.cos(q) for q in qs if lo <= q <= hi]
        cmin, cmax = (-1.0, 1.0) if full else (min(cs), max(cs))
        a, b = arm.m2 * arm.L1 * arm.L2, (arm.m1 + arm.m2) * arm.L1**2 + arm.m2 * arm.L2**2
        m22 = arm.m2 * arm.L2**2
        return {"m11": (b + 2 * a * cmin, b + 2 * a * cmax),
                "m12": (m22 + a * cmin, m22 + a * cmax), "m22": (m22, m22)}
    return M_bounds_of


def test_exercise1_accepts_the_hand_computed_bounds(capsys):
    assert ex.check_inertia_bounds(_M_of(), _bounds_of()) is None
    assert ex.check_inertia_bounds(_M_of(), _bounds_of(), extra_points=50,
                                   extra_ranges=ex.EX1_HIDDEN_RANGES) is None
    assert capsys.readouterr().out == "Exercise 1: correct\n" * 2


def test_exercise1_bounds_agree_with_the_plant():
    b = ex.EX1_ARM.inertia_bounds(ex.EX1_Q2_RANGE)
    for key, (lo, hi) in EX1_RIGHT.items():
        assert getattr(b, key) == pytest.approx((lo, hi), abs=1e-12)
    got = _bounds_of()(*ex.EX1_Q2_RANGE)
    for key, pair in EX1_RIGHT.items():
        assert got[key] == pytest.approx(pair, abs=1e-12)


def test_exercise1_hidden_ranges_are_new_and_catch_the_endpoint_slip():
    assert tuple(ex.EX1_Q2_RANGE) not in ex.EX1_HIDDEN_RANGES
    # the notebook's range holds q2 = 0: an answer from the ends only fails there already, and
    # one of the hidden ranges holds 0 too, so that slip cannot pass the hidden test
    assert any(lo < 0 < hi for lo, hi in ex.EX1_HIDDEN_RANGES)
    assert any(not (lo < 0 < hi) for lo, hi in ex.EX1_HIDDEN_RANGES)


def _const(value):
    """An answer function that returns ``value`` whatever it is asked (typed-in numbers)."""
    return lambda *args: value


@pytest.mark.parametrize("M_of, bounds_of, match", [
    (None, _bounds_of(), r"Exercise 1: M_of is None -- fill in the cell above"),
    (_M_of(), None, r"M_bounds_of is None -- fill in the cell above"),
    (_M_of(cos_factor=1.0), _bounds_of(),
     r"M11 at q2 = 0 should be 3.44, got 2.96 .* check the cos"),
    (_M_of(arm=DS.plant), _bounds_of(),
     r"M11 at q2 = pi/2 should be 2.48, got 12 .* constant part"),
    (lambda q2: np.ones(3), _bounds_of(),
     r"M_of\(pi/2\) should have shape \(2, 2\), got shape \(3,\)"),
    (lambda q2: 1 / 0, _bounds_of(), r"calling M_of raised ZeroDivisionError"),
    (lambda q2: np.array([[1.0, 2.0], [0.0, 1.0]]), _bounds_of(), r"should be symmetric"),
    (_M_of(), _const({"m11": (2.0, 3.44)}), r"keys 'm11', 'm12', 'm22', got \['m11'\]"),
    (_M_of(), _const(None), r"M_bounds_of\(-1.0472, 2.0944\) is None"),
    (_M_of(), _bounds_of(full=True),
     r"lower bound of M11, M_bounds_of\(-1.0472, 2.0944\)\['m11'\]\[0\], should be 2, got "
     r"1.52 .* over all q2"),
    (_M_of(), _bounds_of(interior=False),
     r"upper bound of M11, .* should be 3.44, got 2.96 .* an end of the range"),
    (_M_of(), _const({**EX1_RIGHT, "m12": (0.8, 0.08)}), r"\(lower, upper\), got lower 0.8 > upper"),
    (_M_of(), _const({**EX1_RIGHT, "m22": (0.32, 0.4)}),
     r"upper bound of M22, .* should be 0.32, got 0.4"),
], ids=["M_of-none", "bounds-none", "cos-term", "table2-arm", "shape", "raises", "asymmetric",
        "keys", "returns-none", "full-range", "ends-only", "swapped", "m22"])
def test_exercise1_rejects(M_of, bounds_of, match):
    with pytest.raises(ExerciseError, match=match):
        ex.check_inertia_bounds(M_of, bounds_of)


def test_exercise1_hidden_ranges_catch_typed_in_bounds():
    """The notebook's bounds typed in as numbers pass the public test, not the hidden one."""
    typed = _const(EX1_RIGHT)
    ex.check_inertia_bounds(_M_of(), typed)
    with pytest.raises(ExerciseError, match=r"Exercise 1: the lower bound of M11, "
                                            r"M_bounds_of\(0.5, 2.5\)\['m11'\]\[0\], is not right"):
        ex.check_inertia_bounds(_M_of(), typed, extra_ranges=ex.EX1_HIDDEN_RANGES, graded=True)


def test_exercise_error_is_an_assertion_error():
    assert issubclass(ExerciseError, AssertionError)


# --------------------------------------------------------------------------------------------
# Exercise 2 and check_controller
# --------------------------------------------------------------------------------------------


def proposed_right(t, q, dq, qd, dqd, ddqd, kp, h, c, phi):
    e, de = np.asarray(qd) - q, np.asarray(dqd) - dq
    s = de + np.asarray(c) * e
    return np.asarray(kp) * e + np.asarray(h) * np.clip(s / phi, -1.0, 1.0)


def test_exercise2_accepts_the_law(capsys):
    ex.check_proposed_law(proposed_right, data=DS)
    assert capsys.readouterr().out == "Exercise 2: correct\n"


def _wrong(kind):
    def f(t, q, dq, qd, dqd, ddqd, kp, h, c, phi):
        e, de = np.asarray(qd) - q, np.asarray(dqd) - dq
        kp, h, c = (np.asarray(x) for x in (kp, h, c))
        if kind == "sign":
            return -proposed_right(t, q, dq, qd, dqd, ddqd, kp, h, c, phi)
        if kind == "sgn":
            return kp * e + h * np.sign(de + c * e)
        if kind == "no_kp":
            return h * np.clip((de + c * e) / phi, -1, 1)
        if kind == "swap":
            return kp * e + h * np.clip((e + c * de) / phi, -1, 1)
        if kind == "hardcoded":
            return proposed_right(t, q, dq, qd, dqd, ddqd, **ex.proposed_gains(DS))
        if kind == "single_only":
            return proposed_right(t, q, dq, qd, dqd, ddqd, kp, h, c, phi).ravel()[:2]
        if kind == "row_mix":
            out = proposed_right(t, q, dq, qd, dqd, ddqd, kp, h, c, phi)
            return out if out.ndim == 1 else out[::-1]
        raise AssertionError(kind)
    return f


@pytest.mark.parametrize("kind, match", [
    ("sign", r"the sign is flipped: the paper's error is e = qd - q"),
    ("sgn", r"use sat\(s / phi\), not sign\(s\)"),
    ("no_kp", r"the proportional term kp_i e_i is missing"),
    ("swap", r"s = e' \+ c e"),
    ("hardcoded", r"proposed_torque with kp = \(3.0, 8.0\).* should be"),
    ("single_only", r"should return shape \(200, 2\), got shape \(2,\) -- keep the batch axis first"),
    ("row_mix", r"single state\) at q = .* should be|differs from .* on one state"),
], ids=lambda x: x if x.isidentifier() else "")
def test_exercise2_rejects(kind, match):
    with pytest.raises(ExerciseError, match="Exercise 2: .*" + match):
        ex.check_proposed_law(_wrong(kind), data=DS)


def test_exercise2_rejects_none_and_non_callables():
    with pytest.raises(ExerciseError, match="proposed_torque is None -- fill in the cell above"):
        ex.check_proposed_law(None, data=DS)
    with pytest.raises(ExerciseError, match="calling proposed_torque.* raised TypeError"):
        ex.check_proposed_law(lambda t, q: q, data=DS)


def test_random_states_cover_both_sides_of_the_boundary_layer():
    rng = np.random.Generator(np.random.PCG64(0))
    q, dq, qd, dqd, _ = ex.random_states(rng, 200)
    s = np.abs((dqd - dq) + 5.0 * (qd - q))
    inside = s < 0.05
    assert 0.1 < inside.mean() < 0.9


def test_check_controller_with_a_controller_and_a_callable(capsys):
    law = ProposedController(kp=(1.0, 2.0), h=(55.0, 55.0), c=(5.0, 5.0), phi=0.2)

    def fn(t, q, dq, qd, dqd, ddqd):
        return proposed_right(t, q, dq, qd, dqd, ddqd, (1.0, 2.0), (55.0, 55.0), (5.0, 5.0), 0.2)

    ex.check_controller(fn, law, n_checks=50, seed=3)
    ex.check_controller(fn, law.torque, n_checks=50, seed=3)
    assert capsys.readouterr().out == ""          # silent: it is a building block
    with pytest.raises(ExerciseError, match=r"Exercise 7: tau from law"):
        ex.check_controller(fn, LAW, name="law", exercise=7)


def test_check_controller_rejects_bad_arguments():
    with pytest.raises(InputError, match=mentions("n_checks", "integer >= 2", "1")):
        ex.check_controller(lambda *a: a[1], LAW, n_checks=1)
    with pytest.raises(ExerciseError, match="controller should be a function, got int"):
        ex.check_controller(3, LAW)


def test_check_controller_is_reproducible_and_seeded():
    calls = []

    def spy(t, q, dq, qd, dqd, ddqd):
        calls.append(np.array(q, copy=True))
        return LAW.torque(t, q, dq, qd, dqd, ddqd)

    ex.check_controller(spy, LAW, n_checks=10, seed=5)
    first = calls[0]
    calls.clear()
    ex.check_controller(spy, LAW, n_checks=10, seed=5)
    np.testing.assert_array_equal(calls[0], first)


# --------------------------------------------------------------------------------------------
# Exercise 3
# --------------------------------------------------------------------------------------------


def A_new_right(kp):
    Z = np.zeros((2, 2))
    return np.block([[Z, np.eye(2)], [-np.diag(kp), Z]])


def _poles(fn=A_new_right):
    return [ct.ss(fn(kp), np.zeros((4, 1)), np.zeros((1, 4)), 0).poles() for kp in ex.EX3_KP_GRID]


def test_exercise3_accepts(capsys):
    ex.check_not_hurwitz(A_new_right, _poles(), False)
    assert capsys.readouterr().out == "Exercise 3: correct\n"


def test_exercise3_poles_are_on_the_imaginary_axis():
    for kp, p in zip(ex.EX3_KP_GRID, _poles(), strict=True):
        assert np.max(np.abs(p.real)) < 1e-9
        np.testing.assert_allclose(np.sort(np.abs(p.imag)),
                                   np.sort(np.sqrt(np.repeat(kp, 2))), rtol=1e-9)


@pytest.mark.parametrize("A_new, poles, hurwitz, match", [
    (lambda kp: -A_new_right(kp), _poles(), False, r"the sign is flipped"),
    (lambda kp: A_new_right(kp).T, _poles(), False, r"that is the transpose"),
    (lambda kp: np.block([[np.zeros((2, 2)), np.eye(2)], [np.diag(kp), np.zeros((2, 2))]]),
     _poles(), False, r"the lower-left block is -Kp, not \+Kp"),
    (A_new_right, _poles()[:2], False, r"A_new_poles should have 4 entries"),
    (A_new_right, [np.zeros(4)] * 4, False, r"A_new_poles for kp = \(0.5, 0.5\) should be \+-j sqrt"),
    (A_new_right, [np.linalg.eigvals(A_new_right(kp)) - 0.1 for kp in ex.EX3_KP_GRID], False,
     r"should be \+-j sqrt\(kp_i\)"),
    (A_new_right, _poles(), True, r"any_hurwitz should be False: det\(sI - A_new\)"),
    (A_new_right, _poles(), "no", r"any_hurwitz should be True or False, got 'no'"),
    (A_new_right, None, False, r"A_new_poles is None -- fill in the cell above"),
    (A_new_right, _poles(), None, r"any_hurwitz is None"),
], ids=["sign", "transpose", "plus-kp", "count", "zeros", "shifted", "hurwitz", "not-bool",
        "poles-none", "flag-none"])
def test_exercise3_rejects(A_new, poles, hurwitz, match):
    with pytest.raises(ExerciseError, match="Exercise 3: .*" + match):
        ex.check_not_hurwitz(A_new, poles, hurwitz)


# --------------------------------------------------------------------------------------------
# Exercise 4
# --------------------------------------------------------------------------------------------

A4 = ex.EX4_A
P_RIGHT = ct.lyap(A4.T, np.eye(2))          # minimal-trace P: A^T P + P A = -I exactly


def _gamma(P, A=A4):
    Q = -(A.T @ P + P @ A)
    return np.linalg.eigvalsh(Q).min() / (2 * np.linalg.eigvalsh(P).max())


def lyapunov_picos(A, eps):
    import picos as pc

    n = A.shape[0]
    Ac = pc.Constant("A", A)
    P = pc.SymmetricVariable("P", n)
    prob = pc.Problem()
    prob.set_objective("min", pc.trace(P))
    prob.add_constraint(Ac.T * P + P * Ac << -pc.Constant(np.eye(n)))
    prob.add_constraint(P >> eps * pc.Constant(np.eye(n)))
    status = prob.solve(solver="cvxopt", primals=None).claimedStatus
    Pv = np.array(P.value)
    return status, Pv, _gamma(Pv, A)


def test_exercise4_accepts_the_picos_solution(capsys):
    status, Pv, _ = lyapunov_picos(A4, ex.EX4_EPS)
    assert status == "optimal"
    np.testing.assert_allclose(Pv, P_RIGHT, atol=1e-5)        # the LMI optimum is the Lyapunov P
    ex.check_lyapunov_lmi(lyapunov_picos)
    ex.check_lyapunov_lmi(lyapunov_picos, A=ex.EX4_HIDDEN_A, optimal=True)
    assert capsys.readouterr().out == "Exercise 4: correct\n" * 2


def test_exercise4_hidden_matrix_is_a_new_hurwitz_matrix():
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(ex.EX4_HIDDEN_A).real), [-3, -2, -1],
                               rtol=1e-9)
    assert ex.EX4_HIDDEN_A.shape != ex.EX4_A.shape


def _answer(status="optimal", P=P_RIGHT, gamma=None):
    def lyapunov_lmi(A, eps):
        return status, P, _gamma(P) if gamma is None else gamma
    return lyapunov_lmi


P_WRONG = ct.lyap(A4, np.eye(2))             # solves A P + P A^T = -I: not a certificate for A
LP, LQ = np.linalg.eigvalsh(P_RIGHT), np.linalg.eigvalsh(np.eye(2))  # Q = I at the optimum


@pytest.mark.parametrize("fn, match", [
    (None, r"lyapunov_lmi is None -- fill in the cell above"),
    (lambda A, eps: None, r"lyapunov_lmi\(A, 1e-06\) for A = .* is None"),
    (lambda A, eps: (1, 2), r"should return a tuple \(status, P, gamma\), got tuple of length 2"),
    (_answer(status="infeasible"), r"the status from .* should be 'optimal'.* got 'infeasible'"),
    (_answer(status=None), r"the status from .* is None -- fill in the cell above"),
    (_answer(P=np.eye(3), gamma=0.1), r"P from .* should have shape \(2, 2\), got shape \(3, 3\)"),
    (_answer(P=np.array([[3.0, 1.0], [0.0, 1.5]]), gamma=0.1), r"P from .* should be symmetric"),
    (_answer(P=-P_RIGHT, gamma=0.1), r"P from .* should be positive definite"),
    (_answer(P=P_WRONG, gamma=0.1),
     r"A\^T P \+ P A should be negative definite.* lyap\(A.T, Q\)"),
    (_answer(gamma=None), None),
    (_answer(gamma=0.5), r"gamma from .* should be lambda_min\(Q\) / \(2 lambda_max\(P\)\).*"
                         r"eq. \(35\): lambda_min"),
    (_answer(gamma=1 / (2 * LP.min())), r"not the smallest"),
], ids=["none", "returns-none", "pair", "status", "status-none", "shape", "asym", "negdef",
        "transposed", "right", "gamma", "gamma-min"])
def test_exercise4_rejects(fn, match):
    if match is None:
        ex.check_lyapunov_lmi(fn)
        return
    with pytest.raises(ExerciseError, match="Exercise 4: .*" + match):
        ex.check_lyapunov_lmi(fn)


def test_exercise4_without_the_factor_2_gets_the_factor_2_hint():
    """gamma = lambda_min(Q) / lambda_max(P): right Q, right P, the 2 of eq. (35) left out."""
    no_two = LQ.min() / LP.max()                               # 1 / 3.152 for P = lyap(A^T, I)
    assert no_two == pytest.approx(2 * _gamma(P_RIGHT))
    for graded in (False, True):
        with pytest.raises(ExerciseError, match=r"Exercise 4: gamma from .* -- eq. \(35\) has a "
                                                r"factor 2 in the denominator") as err:
            ex.check_lyapunov_lmi(_answer(gamma=no_two), graded=graded)
        assert "for your P" not in str(err.value)


def test_exercise4_hidden_test_catches_a_P_typed_in_for_the_notebooks_A():
    typed = _answer()                                    # right for EX4_A, whatever A it gets
    ex.check_lyapunov_lmi(typed)
    with pytest.raises(ExerciseError, match=r"P from lyapunov_lmi\(A, 1e-06\) for A = \[\[0, 1, "
                                            r"0\].* should have shape \(3, 3\)"):
        ex.check_lyapunov_lmi(typed, A=ex.EX4_HIDDEN_A, optimal=True, graded=True)


def test_exercise4_matrix_is_hurwitz_and_the_wrong_P_is_positive_definite():
    assert np.all(np.linalg.eigvals(A4).real < 0)
    assert np.all(np.linalg.eigvalsh(P_WRONG) > 0)   # so the checker's message is the certificate


# --------------------------------------------------------------------------------------------
# Exercise 5
# --------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def traj():
    return ex.exercise5_trajectory(DS)


def _h_min_by_loop(traj, kp=(5.0, 5.0), c=(5.0, 5.0), m_up=(14.0, 1.0)):
    """Condition (18) evaluated sample by sample with scalars (independent of the vector code)."""
    m_lo, m12 = (10.0, 1.0), 2.0   # Table 2 over all q2 (SPEC)
    L = m2 = 1.0
    out = [0.0, 0.0]
    for k in range(traj.t.size):
        q2 = traj.q[k, 1]
        w1, w2 = traj.dq[k]
        n = (-m2 * L * L * (2 * w1 * w2 + w2 * w2) * math.sin(q2), m2 * L * L * w1 * w1 * math.sin(q2))
        f = (0.1 * w1 + 0.1 * np.sign(w1), 0.1 * w2 + 0.1 * np.sign(w2))
        for i in range(2):
            j = 1 - i
            rhs = m_up[i] * (c[i] * abs(traj.de[k, i]) + abs(traj.ddqd[k, i])
                             + (abs(n[i]) + abs(f[i]) + m12 * abs(traj.ddq[k, j])) / m_lo[i])
            out[i] = max(out[i], rhs - kp[i] * abs(traj.e[k, i]))
    return np.array(out)


def _smallest(fn=_h_min_by_loop, **kw):
    return lambda traj, kp, c: fn(traj, kp, c, **kw)


def test_exercise5_accepts_and_matches_a_scalar_loop(traj, capsys):
    h = _h_min_by_loop(traj)
    np.testing.assert_allclose(h, [245.14, 31.30], atol=0.01)
    ex.check_smallest_h(_smallest(), False, data=DS)  # h = 55 < 245: (18) fails in the reaching phase
    ex.check_smallest_h(_smallest(), False, data=DS, hidden=True)
    assert capsys.readouterr().out == "Exercise 5: correct\n" * 2


def test_exercise5_starts_off_the_reference_by_the_stated_offset(traj):
    """q(0) = qd(0) + EX5_START_OFFSET, qd(0) = (o1, o2 + a2) of eq. (67), at rest."""
    r = DS.reference
    qd0 = np.array([r.o1, r.o2 + r.a2])
    np.testing.assert_allclose(ex.exercise5_q0(DS), qd0 + ex.EX5_START_OFFSET, atol=1e-15)
    np.testing.assert_allclose(traj.q[0], qd0 + ex.EX5_START_OFFSET, atol=1e-15)
    np.testing.assert_allclose(traj.dq[0], 0.0, atol=0)


def test_exercise5_trajectory_is_read_only_and_consistent(traj):
    assert traj.q.shape == traj.ddq.shape == (501, 2)
    with pytest.raises(ValueError, match="read-only"):   # numpy's own error for a frozen array
        traj.q[0, 0] = 1.0
    np.testing.assert_allclose(traj.e, traj.qd - traj.q)


@pytest.mark.parametrize("variant, match", [
    ("no_kp", r"you did not subtract kp_i \|e_i\|"),
    ("own_ddq", r"other joint's acceleration"),
    ("no_inverse", r"divided by m_ii\^-"),
    ("lower_outside", r"multiplied by the upper bound m_ii\^\+"),
    ("no_upper", r"multiplied by m_ii\^\+ \(the factor in front is missing\)"),
])
def test_exercise5_rejects_typical_mistakes(traj, variant, match):
    h = ex.h_min_condition18(traj, DS.plant, (5.0, 5.0), (5.0, 5.0), variant)
    with pytest.raises(ExerciseError, match=r"Exercise 5: smallest_h\(traj, kp=\(5.0, 5.0\), "
                                            r"c=\(5.0, 5.0\)\)\[\d\] \(joint \d\) \[N m\] "
                                            r"should be .*" + match):
        ex.check_smallest_h(_const(h), True, data=DS)


def test_exercise5_without_the_upper_bound_factor_gets_that_hint(traj):
    """The scalar loop with m_ii^+ = 1: the student left the factor in front of the bracket out.

    Joint 1 differs (m11^+ = 14); joint 2's m22^+ is 1, so its value is right.
    """
    h = _h_min_by_loop(traj, m_up=(1.0, 1.0))
    right = _h_min_by_loop(traj)
    assert h[0] < right[0] / 5 and h[1] == pytest.approx(right[1], rel=1e-9)
    for graded in (False, True):
        with pytest.raises(ExerciseError, match=r"\[0\] \(joint 1\) .* -- the whole bracket of "
                                                r"\(18\) is multiplied by m_ii\^\+ ") as err:
            ex.check_smallest_h(_smallest(m_up=(1.0, 1.0)), False, data=DS, graded=graded)
        assert "take the maximum over all samples" not in str(err.value)


def test_exercise5_hidden_case_catches_typed_in_numbers(traj):
    typed = _const(_h_min_by_loop(traj))
    ex.check_smallest_h(typed, False, data=DS)
    with pytest.raises(ExerciseError, match=r"smallest_h\(traj, kp=\(20.0, 2.0\), c=\(3.0, 8.0\)\) "
                                            r"on a run from q\(0\) - qd\(0\) = \(0.08, -0.03\) "
                                            r"rad\[0\] \(joint 1\) \[N m\] is not right"):
        ex.check_smallest_h(typed, False, data=DS, hidden=True, graded=True)


def test_exercise5_rejects_wrong_flag_and_shapes(traj):
    h = _h_min_by_loop(traj)
    with pytest.raises(ExerciseError, match=r"h_paper_enough should be False: the paper's h"):
        ex.check_smallest_h(_const(h), True, data=DS)
    with pytest.raises(ExerciseError, match=r"smallest_h\(.*\) should have shape \(2,\), got "
                                            r"shape \(\)"):
        ex.check_smallest_h(_const(36.0), True, data=DS)
    with pytest.raises(ExerciseError, match=r"\[0\] \(joint 1\) \[N m\] should be 245.14"):
        ex.check_smallest_h(_const(h * [1.01, 1.0]), True, data=DS)
    with pytest.raises(ExerciseError, match=r"h_paper_enough should be True or False"):
        ex.check_smallest_h(_const(h), "yes", data=DS)
    with pytest.raises(ExerciseError, match=r"smallest_h is still \.\.\. -- fill in"):
        ex.check_smallest_h(..., ..., data=DS)


# --------------------------------------------------------------------------------------------
# Exercise 6
# --------------------------------------------------------------------------------------------


def test_exercise6_bounds_leave_a_feasible_band():
    phis = np.round(np.arange(0.3, 1.01, 0.05), 2)
    rms, chat = ex.boundary_layer_metrics(phis, data=DS)
    ok = (rms <= ex.EX6_RMS_MAX) & (chat <= ex.EX6_CHATTERING_MAX)
    band = phis[ok]
    assert band.size >= 5                                   # nonempty, and not a knife edge
    assert np.all(np.diff(np.flatnonzero(ok)) == 1)         # one interval
    assert band.min() <= 0.5 and band.max() >= 0.75
    assert np.all(np.diff(chat) < 0)                        # chattering falls with phi
    assert np.all(np.diff(rms) > 0)                         # RMS error grows with phi


def test_exercise6_accepts_a_feasible_phi(capsys):
    rms, chat = ex.boundary_layer_metrics([0.6], data=DS)
    ex.check_boundary_layer(0.6, rms[0], chat[0], data=DS)
    assert capsys.readouterr().out == "Exercise 6: correct\n"


@pytest.mark.parametrize("phi, match", [
    (0.05, r"chattering index is 7\d{3} N m/s, above the bound 1000 .*larger phi"),
    (0.005, r"chattering index is .* above the bound 1000"),          # stiff: smaller RK4 step
    (1.0, r"RMS error is 0.00328\d rad, above the bound 0.0025 rad .*smaller phi"),
    (None, r"phi_choice is None -- fill in the cell above"),
    (-0.1, r"phi_choice should be a finite number > 0"),
    ("wide", r"phi_choice should be a number"),
])
def test_exercise6_rejects_phi(phi, match):
    with pytest.raises(ExerciseError, match="Exercise 6: .*" + match):
        ex.check_boundary_layer(phi, 1.6e-3, 700.0, data=DS)


def test_exercise6_rejects_metrics_that_do_not_match_the_resimulation():
    rms, chat = (a[0] for a in ex.boundary_layer_metrics([0.6], data=DS))
    with pytest.raises(ExerciseError, match=r"rms_choice, the max over both joints.* -- simulate"):
        ex.check_boundary_layer(0.6, rms * 1.05, chat, data=DS)
    with pytest.raises(ExerciseError, match=r"chat_choice, the max over both joints .* should be 738.7"):
        ex.check_boundary_layer(0.6, rms, chat / 2, data=DS)
    with pytest.raises(ExerciseError, match=r"chat_choice is None"):
        ex.check_boundary_layer(0.6, rms, None, data=DS)


@pytest.mark.parametrize("graded", [False, True])
def test_exercise6_rms_in_mrad_is_recognised_as_a_unit_slip(graded):
    """RMS 1.67 mrad reported as 1.67 (mrad instead of rad): the factor 1000 is named."""
    rms, chat = (a[0] for a in ex.boundary_layer_metrics([0.6], data=DS))
    in_mrad = round(rms * 1e3, 2)                          # what a student prints and copies
    assert 1.6 < in_mrad < 1.7
    with pytest.raises(ExerciseError, match=r"Exercise 6: rms_choice, .* -- that is the RMS error "
                                            r"in mrad: report it in rad") as err:
        ex.check_boundary_layer(0.6, in_mrad, chat, data=DS, graded=graded)
    assert ("should be" in str(err.value)) is not graded
    with pytest.raises(ExerciseError, match=r"chat_choice, .* -- that is the chattering index in "
                                            r"kN m/s"):
        ex.check_boundary_layer(0.6, rms, chat / 1e3, data=DS, graded=graded)


# --------------------------------------------------------------------------------------------
# Bad arguments of the checkers (instructor-facing) and of the student's phi
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("call, exc, facts", [
    (lambda: ex.check_controller(LAW.torque, LAW, seed=-1), InputError,
     ("seed", "integer >= 0", "-1")),
    (lambda: ex.check_controller(LAW.torque, LAW, seed=1.5), InputTypeError,
     ("seed", "integer >= 0", "1.5")),
    (lambda: ex.check_controller(LAW.torque, LAW, rtol=-1.0), InputError,
     ("rtol", ">= 0", "-1.0")),
    (lambda: ex.check_controller(LAW.torque, LAW, atol=math.nan), InputError,
     ("atol", ">= 0", "nan")),
    (lambda: ex.check_controller(LAW.torque, 3), InputTypeError,
     ("reference", "Controller or a callable", "int")),
    (lambda: ex.boundary_layer_metrics(["a"], data=DS), InputError,
     ("phis", "> 0 [rad/s]", "['a']")),
    (lambda: ex.boundary_layer_metrics([[0.05, 0.1]], data=DS), InputError,
     ("phis", "1-D", "(1, 2)")),
    (lambda: ex.check_inertia_bounds(_M_of(), _bounds_of(), arm=3), InputTypeError,
     ("arm", "Plant", "int")),
    (lambda: ex.check_inertia_bounds(_M_of(), _bounds_of(), q2_range=(1.0,)), InputError,
     ("q2_range", "(low, high)", "(1.0,)")),
    (lambda: ex.check_inertia_bounds(_M_of(), _bounds_of(), extra_ranges=[(2.0, 1.0)]), InputError,
     ("q2_range", "low <= high", "(2.0, 1.0)")),
    (lambda: ex.check_inertia_bounds(_M_of(), _bounds_of(), extra_points=-1), InputError,
     ("extra_points", "integer >= 0", "-1")),
    (lambda: ex.check_lyapunov_lmi(lyapunov_picos, eps=-1.0), InputError,
     ("eps", "> 0", "-1.0")),
    (lambda: ex.check_lyapunov_lmi(lyapunov_picos, A=np.ones(3)), InputError,
     ("A", "square matrix", "(3,)")),
    (lambda: ex.exercise5_trajectory(DS, law=3), InputError,
     ("law", "ProposedController", "int")),
], ids=["seed-neg", "seed-float", "rtol", "atol", "reference", "phis-str", "phis-2d", "arm",
        "q2-range", "q2-order", "extra-points", "eps", "A-shape", "law"])
def test_checker_arguments_are_validated(call, exc, facts):
    with pytest.raises(exc, match=mentions(*facts)):
        call()


def test_boundary_layer_rejects_bool_and_unsimulable_phi():
    with pytest.raises(ExerciseError, match="Exercise 6: phi_choice should be a number "
                                            r"\[rad/s\], got True"):
        ex.check_boundary_layer(True, 1.0, 1.0, data=DS)
    with pytest.raises(ExerciseError, match="Exercise 6: phi_choice = 1e-300 cannot be simulated "
                                            r"\(.*RK4 steps.*\) -- a layer this thin is sgn-like"):
        ex.check_boundary_layer(1e-300, 1.0, 1.0, data=DS)
