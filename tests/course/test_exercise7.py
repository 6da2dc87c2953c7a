"""Exercise 7: the student's law on the package's numpy RK4 equals the compiled kernel's run;
check_ctc accepts CTC and names typical slips."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from ptsmc_course import exercises as ex
from ptsmc_course.exercises import ExerciseError

from ptsmc.errors import InputError
from ptsmc.problem.controllers import ComputedTorqueController
from ptsmc.problem.dataset import load_dataset
from ptsmc.simulation.rows import make_rows
from ptsmc.simulation.simulate import simulate

DS = load_dataset()

KP = (200.0, 200.0)
KV = (2 * math.sqrt(200.0),) * 2


def ctc_law(kp=KP, kv=KV, model=None):
    """Computed torque written from the textbook formula (not the package's class)."""
    model = DS.plant if model is None else model
    kp, kv = np.asarray(kp), np.asarray(kv)

    def f(t, q, dq, qd, dqd, ddqd):
        v = ddqd + kv * (dqd - dq) + kp * (qd - q)
        Mv = np.einsum("...ij,...j->...i", model.mass_matrix(q), v)
        return Mv + model.coriolis(q, dq) + model.friction(dq)
    return f


def test_simulate_law_equals_the_compiled_kernel():
    """Same RK4, same noise, same metrics: the python loop reproduces the kernel to round-off.

    (The full 5 s table is compared by nbval in notebook 07; 1.5 s covers every term here.)
    """
    data = DS
    scs = [data.scenarios[s] for s in ("nominal", "uncertainty", "noise", "disturbance")]
    ctrl = ComputedTorqueController(kp=KP, kv=KV, model=data.plant)
    want = simulate(make_rows([ctrl], scs, data.plant), seed=3, record_every=0,
                    duration=1.5).metrics
    got = ex.simulate_law(ctrl.torque, scs, nominal=data.plant, seed=3, duration=1.5)
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-15)


def test_simulate_law_marks_a_diverging_row_nan():
    sc = DS.scenarios["nominal"]

    def push(t, q, dq, qd, dqd, ddqd):
        return 1e9 * np.ones_like(q)

    met = ex.simulate_law(push, [sc], nominal=DS.plant, duration=0.5)
    assert met.shape == (1, 8, 2) and np.all(np.isnan(met))


@pytest.mark.parametrize("kwargs, match", [
    ({"dt": 0.0}, r"dt must be > 0, got 0\.0"),
    ({"duration": 1.0005}, r"duration \(1\.0005 s\) must be a whole number of steps"),
    ({"seed": -1}, r"seed"),
])
def test_simulate_law_rejects_bad_options(kwargs, match):
    sc = DS.scenarios["nominal"]
    with pytest.raises(InputError, match=match):
        ex.simulate_law(ctc_law(), [sc], nominal=DS.plant, **kwargs)


def test_simulate_law_rejects_a_law_of_the_wrong_shape_and_no_scenario():
    sc = DS.scenarios["nominal"]

    def scalar_law(t, q, dq, qd, dqd, ddqd):
        return 0.0

    with pytest.raises(InputError, match=r"scalar_law: the law returned shape \(\) for inputs "
                                         r"of shape \(1, 2\)"):
        ex.simulate_law(scalar_law, [sc], nominal=DS.plant, duration=0.01)
    with pytest.raises(InputError, match="scenarios must hold at least one Scenario"):
        ex.simulate_law(ctc_law(), [], nominal=DS.plant)


def test_check_ctc_accepts_a_textbook_ctc(capsys):
    goal = ex.check_ctc(ctc_law(), KP, KV, data=DS)
    assert capsys.readouterr().out == "Exercise 7: correct\n"
    assert goal["rms_uncertainty"] < goal["rms_uncertainty_proposed"]
    assert goal["chattering_noise"] < goal["chattering_noise_proposed"]


@pytest.mark.parametrize("variant, match", [
    ("no_m", r"multiplied by the model's M\(q\)"),
    ("no_n", r"N\(q, q'\) of the model is missing"),
    ("no_f", r"F\(q'\) of the model is missing"),
    ("swap", r"Kp multiplies e and Kv multiplies e'"),
])
def test_check_ctc_names_typical_slips(variant, match):
    law = ex.ctc_variants(KP, KV, DS.plant)
    wrong = next(f for hint, f in law.items() if re.search(match, hint))
    with pytest.raises(ExerciseError, match=r"^Exercise 7: tau from ctc_torque .*" + match):
        ex.check_ctc(wrong, KP, KV, data=DS)


@pytest.mark.parametrize("kp, kv, match", [
    ((1600.0, 1600.0), (80.0, 80.0), r"chattering index with your gains is not below the "
                                     r"proposed law's \(3\.\d+e\+04 vs 7713 N m/s\)"),
    ((25.0, 25.0), (10.0, 10.0), r"RMS error with your gains is not below the proposed law's"),
    ((400.0, 400.0), (20.0, 20.0), r"oscillate \(damping ratio"),
    ((1e6, 1e6), (3000.0, 3000.0), r"beyond RK4's stability interval"),
    ((-1.0, 1.0), (1.0, 1.0), r"should be positive"),
])
def test_check_ctc_rejects_gains_that_miss_the_goal(kp, kv, match):
    with pytest.raises(ExerciseError, match=r"^Exercise 7: .*" + match):
        ex.check_ctc(ctc_law(kp, kv), kp, kv, data=DS)


def test_check_ctc_graded_mode_hides_the_numbers():
    kp, kv = (1600.0, 1600.0), (80.0, 80.0)
    with pytest.raises(ExerciseError) as info:
        ex.check_ctc(ctc_law(kp, kv), kp, kv, data=DS, graded=True)
    assert "7713" not in str(info.value) and "softer gains" in str(info.value)


def test_the_goal_band_is_a_real_choice():
    """Some critically damped gains pass, softer and stiffer ones fail (seed 0)."""
    data = DS
    prop = ex.goal_metrics(data.controller("proposed"), data=data)
    verdicts = []
    for kp in (25.0, 200.0, 1600.0):
        g = ex.goal_metrics(ComputedTorqueController(kp=(kp, kp), kv=(2 * math.sqrt(kp),) * 2,
                                                     model=data.plant), data=data)
        verdicts.append(g["rms_uncertainty"] < prop["rms_uncertainty"]
                        and g["chattering_noise"] < prop["chattering_noise"])
    assert verdicts == [False, True, False]


def test_the_table_of_a_stub_is_one_line():
    def ctc_torque(t, q, dq, qd, dqd, ddqd):
        raise NotImplementedError("Exercise 7: write the computed-torque law")

    with pytest.raises(ExerciseError, match=r"^Exercise 7: ctc_torque is not written yet"):
        ex.metrics_table_with(ctc_torque, "my CTC", data=DS)
