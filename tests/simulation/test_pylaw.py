"""ptsmc.simulation.pylaw: Python laws on the engine's RK4, tested against the compiled engine.

The package's own laws run both ways, the compiled engine (:func:`simulate`) and numpy
(:func:`simulate_python` with each law's numpy ``torque``): trajectories and metrics agree to
round-off in every continuous-time scenario of the data set, with gravity and with torque limits;
failures are marked at the same step.
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest
from helpers import pdsmc_with, plant_with, proposed_with

from ptsmc.errors import InputError, InputTypeError, SimulationError
from ptsmc.problem.controllers import COMPARED, ComputedTorqueController
from ptsmc.simulation.pylaw import PythonLaw, simulate_python
from ptsmc.simulation.rows import Row, make_rows
from ptsmc.simulation.simulate import simulate
from ptsmc.simulation.steps import MAX_STATE


def _agree(py, want, rtol=1e-9):
    np.testing.assert_array_equal(py.t, want.t)
    np.testing.assert_array_equal(py.failed, want.failed)
    np.testing.assert_allclose(py.x, want.x, rtol=rtol, atol=1e-12)
    np.testing.assert_allclose(py.tau, want.tau, rtol=rtol, atol=1e-9)
    np.testing.assert_allclose(py.metrics, want.metrics, rtol=rtol, atol=1e-15)
    np.testing.assert_array_equal(py.qd, want.qd)


@pytest.fixture(scope="module")
def continuous(scenarios):
    return [sc for sc in scenarios.values() if not sc.sampled]


def test_every_compared_law_in_every_continuous_scenario(plant, controllers, continuous):
    rows = make_rows([controllers[c] for c in COMPARED], continuous, plant)
    assert {r.scenario.name for r in rows} >= {"nominal", "uncertainty", "noise", "disturbance"}
    kw = {"duration": 1.5, "seed": 5}           # past the 1 s transient: every metric is live
    _agree(simulate_python(rows, **kw), simulate(rows, **kw))


def test_a_python_function_equals_the_package_law_it_calls(plant, controllers, scenarios):
    ctc = controllers["ctc"]
    law = PythonLaw(ctc.torque, name="my ctc")
    sc = scenarios["noise"]
    mine = simulate_python([Row(plant, law, sc)], duration=1.2, seed=2, record_every=3)
    want = simulate(Row(plant, ctc, sc), duration=1.2, seed=2, record_every=3)
    _agree(mine, want)
    assert mine.rows[0].label == "my ctc/noise" and law.label == "my ctc"


def test_gravity_torque_limits_streams_and_initial_state(controllers, scenarios):
    """A vertical arm (CTC with a gravity model), torque limits, two noise streams, given q0."""
    arm = plant_with(gravity=9.81)
    ctc = ComputedTorqueController(kp=(100.0, 100.0), kv=(20.0, 20.0), model=arm)
    limited = dataclasses.replace(scenarios["noise"], torque_limit=(60.0, 20.0))
    rows = [Row(arm, ctc, limited, noise_stream=s) for s in (0, 1)]
    rows.append(Row(arm, proposed_with(), limited, noise_stream=1))
    kw = {"duration": 1.0, "seed": 9, "q0": (0.1, -0.2), "dq0": (0.0, 0.5)}
    py, want = simulate_python(rows, **kw), simulate(rows, **kw)
    _agree(py, want)
    assert np.abs(want.tau[:, :, 1]).max() == pytest.approx(20.0)      # the limit was active


def test_a_diverging_row_fails_at_the_engines_step(plant, scenarios):
    """The same step, NaN from it on, NaN metrics; the other rows untouched."""
    sc = scenarios["nominal"]
    wild = pdsmc_with(kd=(1e4, 1e4))          # kd dt / m = 14 > 2.79: beyond RK4's stable step
    rows = [Row(plant, wild, sc), Row(plant, proposed_with(), sc)]
    kw = {"duration": 0.5, "on_failure": "nan"}
    py = simulate_python(rows, **kw)
    want = simulate(rows, check_step=False, **kw)
    assert want.failed.tolist() == [True, False]
    _agree(py, want)
    first = int(np.argmax(np.isnan(want.x[0, :, 0])))
    assert first > 0 and np.isnan(py.x[0, first:]).all() and np.isfinite(py.x[0, :first]).all()
    assert np.isnan(py.metrics[0]).all() and np.isfinite(py.metric("iae")[1]).all()
    with pytest.raises(SimulationError, match=r"row 0 \(pdsmc/nominal\): state non-finite or "
                                              + re.escape(f"beyond {MAX_STATE:g} at t = ")):
        simulate_python(rows, duration=0.5)


def test_the_law_is_called_once_per_stage_on_the_batch(plant, scenarios):
    shapes = []

    def law(t, q, dq, qd, dqd, ddqd):
        shapes.append(q.shape)
        return np.zeros_like(q)

    f = PythonLaw(law)
    rows = [Row(plant, f, scenarios[s]) for s in ("nominal", "noise", "disturbance")]
    res = simulate_python(rows, duration=0.01, record_every=0)
    assert shapes == [(3, 2)] * (4 * 10 + 1)        # 4 stages per step, the last grid point once
    assert res.x.shape == (3, 0, 4) and res.t.shape == (0,) and res.metrics.shape == (3, 8, 2)


def test_the_engine_refuses_a_python_law(plant, scenarios):
    law = PythonLaw(lambda t, q, dq, qd, dqd, ddqd: 0 * q, name="mine")
    with pytest.raises(InputError, match=r"mine: the linear region .* simulate_python"):
        simulate(Row(plant, law, scenarios["nominal"]))
    with pytest.raises(InputTypeError, match=r"mine: a PythonLaw runs on .*simulate_python"):
        simulate(Row(plant, law, scenarios["nominal"]), check_step=False)


def _zero(t, q, dq, qd, dqd, ddqd):
    return np.zeros_like(q)


@pytest.mark.parametrize("make, kw, err, match", [
    (lambda p, s: [Row(p, PythonLaw(_zero), s["digital"])], {}, InputError,
     r"rows\[0\] \(python law/digital\): scenario 'digital' has a sampled controller"),
    (lambda p, s: [], {}, InputError, r"rows must contain at least one Row"),
    (lambda p, s: "rows", {}, InputTypeError, r"rows must be a Row or a sequence of Row, got str"),
    (lambda p, s: [Row(p, PythonLaw(_zero), s["nominal"]), 3], {}, InputTypeError,
     r"rows\[1\] must be a Row, got int"),
    (lambda p, s: [Row(p, PythonLaw(_zero), s["nominal"])], {"dt": -1.0}, InputError,
     r"dt must be > 0"),
    (lambda p, s: [Row(p, PythonLaw(_zero), s["nominal"])], {"duration": 0.0105}, InputError,
     r"duration \(0\.0105 s\) must be a whole number of steps dt = 0\.001 s"),
    (lambda p, s: [Row(p, PythonLaw(_zero), s["nominal"])], {"on_failure": "warn"}, InputError,
     r"on_failure must be 'raise' or 'nan', got 'warn'"),
    (lambda p, s: [Row(p, PythonLaw(_zero), s["nominal"])], {"record_every": -1}, InputError,
     r"record_every"),
    (lambda p, s: [Row(p, PythonLaw(_zero), s["nominal"])], {"seed": -2}, InputError, r"seed"),
    (lambda p, s: [Row(p, PythonLaw(_zero), s["nominal"])], {"reference": "eq67"}, InputTypeError,
     r"reference must be a Reference, got str"),
    (lambda p, s: [Row(p, PythonLaw(_zero), s["nominal"]),
                   Row(p, PythonLaw(_zero), dataclasses.replace(s["nominal"], duration=2.0))], {},
     InputError, r"rows have different durations"),
    (lambda p, s: [Row(p, PythonLaw(_zero), s["nominal"]),
                   Row(p, PythonLaw(_zero), dataclasses.replace(s["nominal"], transient=0.5))],
     {"duration": 1.0}, InputError, r"rows have different metric transients"),
    (lambda p, s: [Row(p, PythonLaw(lambda t, q, dq, qd, dqd, ddqd: q[:, :1]), s["nominal"])],
     {"duration": 0.01}, InputError,
     r"python law: the law returned shape \(1, 1\) for inputs of shape \(1, 2\)"),
    (lambda p, s: [Row(p, PythonLaw(lambda t, q, dq, qd, dqd, ddqd: "tau"), s["nominal"])],
     {"duration": 0.01}, InputTypeError, r"the law must return numbers"),
    (lambda p, s: [Row(p, PythonLaw(lambda t, q, dq, qd, dqd, ddqd: q >= 0), s["nominal"])],
     {"duration": 0.01}, InputTypeError, r"the law must return numbers .*got ndarray of bool"),
    (lambda p, s: [Row(p, PythonLaw(lambda t, q, dq, qd, dqd, ddqd: q.astype(str)), s["nominal"])],
     {"duration": 0.01}, InputTypeError, r"the law must return numbers .*got ndarray of <U"),
])
def test_bad_input_is_refused(plant, scenarios, make, kw, err, match):
    with pytest.raises(err, match=match):
        simulate_python(make(plant, scenarios), **kw)


@pytest.mark.parametrize("kw, err, match", [
    ({"function": 3}, InputTypeError, r"function must be callable .*got int"),
    ({"function": _zero, "name": ""}, InputError, r"name must be a non-empty string"),
    ({"function": _zero, "label": 5}, InputTypeError, r"label must be a string, got int"),
])
def test_python_law_validates_itself(kw, err, match):
    with pytest.raises(err, match=match):
        PythonLaw(**kw)


def test_a_python_law_is_a_controller_of_its_own(plant, scenarios):
    """Two laws of one function are two controllers (grouped by identity), with their names."""
    a, b = PythonLaw(_zero, name="a"), PythonLaw(_zero, name="b", label="B law")
    assert a != b and b.label == "B law" and a.label == "a"
    res = simulate_python([Row(plant, a, scenarios["nominal"]), Row(plant, b, scenarios["nominal"])],
                          duration=0.1)
    assert [r.label for r in res.rows] == ["a/nominal", "b/nominal"]
    np.testing.assert_array_equal(res.x[0], res.x[1])
    assert res.metric("peak_tau").tolist() == [[0.0, 0.0], [0.0, 0.0]]
    assert math.isfinite(res.metric("iae")[0, 0])
