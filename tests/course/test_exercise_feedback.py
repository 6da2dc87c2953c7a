"""ptsmc_course.exercises.feedback: one-line failures, graded mode, stub detection."""

from __future__ import annotations

import math

import numpy as np
import pytest
from ptsmc_course import exercises as ex
from ptsmc_course.exercises import ExerciseError, Feedback

from ptsmc.errors import InputError
from ptsmc.problem.dataset import load_dataset

DS = load_dataset()

EX1_RIGHT = {"m11": (2.0, 3.44), "m12": (0.08, 0.8), "m22": (0.32, 0.32)}


def _typed(value):
    """An answer function that returns ``value`` whatever it is asked."""
    return lambda *args: value


def _M_of(q2, arm=ex.EX1_ARM):
    cq = math.cos(q2)
    m11 = (arm.m1 + arm.m2) * arm.L1**2 + arm.m2 * arm.L2**2 + 2 * arm.m2 * arm.L1 * arm.L2 * cq
    m12 = arm.m2 * arm.L2**2 + arm.m2 * arm.L1 * arm.L2 * cq
    return np.array([[m11, m12], [m12, arm.m2 * arm.L2**2]])


def test_ipython_shows_the_message_only():
    err = ExerciseError("Exercise 1: M11 should be 3.44, got 2")
    assert err._render_traceback_() == ["Exercise 1: M11 should be 3.44, got 2"]


def test_ipython_uses_render_traceback_in_a_real_shell(capsys):
    """The IPython shell prints the one line, no 'Traceback' and no frame of ptsmc."""
    from IPython.core.interactiveshell import InteractiveShell

    shell = InteractiveShell.instance()
    shell.run_cell("from ptsmc_course import exercises as ex\n"
                   "ex.check_inertia_bounds(lambda q2: 1.0, None)")
    out = capsys.readouterr()
    text = out.out + out.err
    assert "Exercise 1: M_of(pi/2) should have shape (2, 2), got shape ()" in text
    assert "Traceback" not in text and "feedback.py" not in text


def test_fail_full_and_graded_messages():
    with pytest.raises(ExerciseError, match=r"^Exercise 3: x should be 2, got 1 -- look$"):
        Feedback(3).fail("x", want=2.0, got=1.0, hint="look")
    with pytest.raises(ExerciseError) as info:
        Feedback(3, graded=True).fail("x", want=2.0, got=1.0, hint="look", why=": 2 because")
    assert str(info.value) == "Exercise 3: x is not right (got 1) -- look"


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "1"])
def test_feedback_refuses_a_bad_number(bad):
    with pytest.raises(InputError, match="number must be an integer >= 1"):
        Feedback(bad)


def test_feedback_refuses_a_bad_graded_flag():
    with pytest.raises(InputError, match="graded must be True or False"):
        Feedback(1, graded="yes")


def _not_written(*args):
    raise NotImplementedError("write it")


def test_stubs_ellipsis_and_not_implemented():
    def M_of(q2):
        raise NotImplementedError("Exercise 1: write M(q) of eq. (66)")

    with pytest.raises(ExerciseError, match=r"^Exercise 1: M_of is not written yet: it raises "
                                            r"NotImplementedError \(Exercise 1: write M"):
        ex.check_inertia_bounds(M_of, ...)
    with pytest.raises(ExerciseError, match=r"^Exercise 1: M_bounds_of is still \.\.\. -- fill "
                                            r"in the cell above \(expected a function"):
        ex.check_inertia_bounds(_M_of, ...)
    with pytest.raises(ExerciseError, match=r"^Exercise 4: lyapunov_lmi is not written yet"):
        ex.check_lyapunov_lmi(_not_written)
    with pytest.raises(ExerciseError, match=r"^Exercise 5: smallest_h is not written yet"):
        ex.check_smallest_h(_not_written, ..., data=DS)
    with pytest.raises(ExerciseError, match=r"^Exercise 8: lowest_rate is not written yet"):
        ex.check_lowest_rate(_not_written, ..., ..., ..., data=DS)
    with pytest.raises(ExerciseError, match=r"A_new_poles is still \.\.\. .*one per kp"):
        ex.check_not_hurwitz(ex.a_new, ..., ...)
    with pytest.raises(ExerciseError, match=r"ctc_kp is still \.\.\. .*a pair \(kp1, kp2\)"):
        ex.check_ctc(lambda *a: None, ..., ..., data=DS)


def test_a_function_stub_with_ellipsis_body_names_the_expected_shape():
    def M_of(q2):
        ...

    with pytest.raises(ExerciseError, match=r"M_of\(pi/2\) is None .*expected a 2x2 array"):
        ex.check_inertia_bounds(M_of, _typed(EX1_RIGHT))


@pytest.mark.parametrize("check, args, value", [
    (ex.check_inertia_bounds, (_M_of, _typed({**EX1_RIGHT, "m11": (1.52, 3.44)})),
     "should be 2, got"),
    (ex.check_not_hurwitz, (ex.a_new, [np.zeros(4)] * 4, False), "0.707107j"),
    (lambda *a, **k: ex.check_smallest_h(*a, data=DS, **k),
     (_typed(np.array([200.0, 31.30])), False), "should be 245.1"),
], ids=["ex1", "ex3", "ex5"])
def test_graded_mode_gives_the_hint_not_the_expected_value(check, args, value):
    with pytest.raises(ExerciseError) as full:
        check(*args)
    with pytest.raises(ExerciseError) as graded:
        check(*args, graded=True)
    assert value in str(full.value) and value not in str(graded.value)
    assert "should be" not in str(graded.value)
    assert "is not right" in str(graded.value) and " -- " in str(graded.value)
    hint = str(full.value).rsplit(" -- ", 1)[1]
    assert str(graded.value).endswith(hint)


def test_graded_mode_of_the_controller_check_hides_the_torque():
    def wrong(t, q, dq, qd, dqd, ddqd, kp, h, c, phi):
        e, de = np.asarray(q) - qd, np.asarray(dq) - dqd  # sign flipped
        return np.asarray(kp) * e + np.asarray(h) * np.clip((de + np.asarray(c) * e) / phi, -1, 1)

    with pytest.raises(ExerciseError) as graded:
        ex.check_proposed_law(wrong, data=DS, graded=True)
    msg = str(graded.value)
    assert msg.startswith("Exercise 2: tau from proposed_torque") and "is not right (got" in msg
    assert "should be" not in msg and msg.endswith("not q - qd")


def test_a_batch_shape_mistake_names_the_expected_shape():
    def transposed(t, q, dq, qd, dqd, ddqd, kp, h, c, phi):
        e = np.asarray(qd) - q
        return (np.asarray(kp) * e).T

    with pytest.raises(ExerciseError, match=r"should return shape \(200, 2\), got shape "
                                            r"\(2, 200\) \(that is the transpose\)"):
        ex.check_proposed_law(transposed, data=DS)

    def scalar_math(t, q, dq, qd, dqd, ddqd, kp, h, c, phi):
        return np.array([math.cos(q[0]), 0.0])

    with pytest.raises(ExerciseError, match=r"calling proposed_torque.* on a batch \(inputs of "
                                            r"shape \(200, 2\), expected output shape \(200, 2\)\) "
                                            r"raised TypeError"):
        ex.check_proposed_law(scalar_math, data=DS)


def test_check_controller_takes_a_graded_flag_and_an_exercise_number():
    law = DS.controller("pdsmc")
    with pytest.raises(ExerciseError, match=r"^Exercise 8: tau from fn .* is not right"):
        ex.check_controller(lambda t, q, dq, qd, dqd, ddqd: 0.0 * q, law, name="fn",
                            exercise=8, graded=True)
