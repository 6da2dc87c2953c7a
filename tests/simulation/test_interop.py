"""ptsmc.interop: the arm, the laws and eq. (67) as python-control systems.

Measured agreement of ``ct.input_output_response`` (solve_ivp RK45, rtol 1e-8, atol 1e-10) with
ptsmc's RK4 at dt = 1e-3 on the proposed law over 0.6 s: 2.5e-7 rad in q, 3.4e-4 rad/s in q' and
0.38 N m in tau, all in the stiff reaching phase t < 0.05 s (tau = 1100 e' there); after 0.1 s
4.2e-7 rad/s and 2.9e-5 N m. The same numbers as scipy through ``simulate_reference``: the
difference is ptsmc's RK4 error, not python-control's.
"""

from __future__ import annotations

import control as ct
import numpy as np
import pytest
from helpers import mentions

from ptsmc.errors import InputTypeError
from ptsmc.problem.controllers import ZeroController
from ptsmc.simulation.interop import (
    REFERENCE_NAMES,
    STATE_NAMES,
    closed_loop,
    controller_system,
    plant_system,
    reference_system,
)
from ptsmc.simulation.rows import Row
from ptsmc.simulation.simulate import simulate


def test_plant_system_is_forward_dynamics(plant):
    sys = plant_system(plant)
    assert sys.input_labels == ["tau1", "tau2"]
    assert sys.state_labels == list(STATE_NAMES) and sys.output_labels == list(STATE_NAMES)
    x, u = np.array([0.1, 0.9, -0.4, 1.3]), np.array([2.0, -3.0])
    dx = sys.dynamics(0.0, x, u)
    np.testing.assert_array_equal(dx[:2], x[2:])
    np.testing.assert_array_equal(dx[2:], plant.forward_dynamics(x[:2], x[2:], u))
    np.testing.assert_array_equal(sys.output(0.0, x, u), x)
    dsys = plant_system(plant, disturbance=True)
    assert dsys.input_labels == ["tau1", "tau2", "d1", "d2"]
    # a disturbance d acts like the same extra torque
    np.testing.assert_allclose(dsys.dynamics(0.0, x, [1.0, -2.0, 1.0, -1.0]), dx, rtol=1e-14)


def test_controller_system_is_the_torque(controllers, reference):
    q, dq = np.array([0.2, 0.5]), np.array([0.1, -0.3])
    qd, dqd, ddqd = reference(0.7)
    for name, c in controllers.items():
        sys = controller_system(c)
        assert sys.nstates == 0 and sys.name == name
        assert sys.output_labels == ["tau1", "tau2"]
        out = sys.output(0.7, [], np.concatenate([q, dq, qd, dqd, ddqd]))
        np.testing.assert_array_equal(out, c.torque(0.7, q, dq, qd, dqd, ddqd))


def test_reference_system(reference):
    sys = reference_system(reference)
    assert sys.ninputs == 0 and sys.output_labels == list(REFERENCE_NAMES)
    np.testing.assert_array_equal(sys.output(1.3, [], []), np.concatenate(reference(1.3)))


def test_input_output_response_agrees_with_ptsmc(proposed_row):
    sys = closed_loop(proposed_row.controller, proposed_row.plant, reference=proposed_row.scenario.reference)
    assert sys.ninputs == 0 and sys.nstates == 4
    ours = simulate(proposed_row, duration=0.6)
    resp = ct.input_output_response(sys, ours.t, 0, [0.3, 0.4, 0.0, 0.0], solve_ivp_method="RK45",
                                    solve_ivp_kwargs={"rtol": 1e-8, "atol": 1e-10})
    y = resp.outputs.T
    d = np.abs(y[:, :4] - ours.x[0])
    dtau = np.abs(y[:, 4:] - ours.tau[0])
    late = ours.t >= 0.1
    assert d[:, :2].max() < 1e-6            # rad,   measured 2.5e-7
    assert d[:, 2:].max() < 1e-3            # rad/s, measured 3.4e-4 (t < 0.05 s)
    assert d[late, 2:].max() < 3e-6         # rad/s, measured 4.2e-7
    assert dtau.max() < 1.0                 # N m,   measured 0.38 (t < 0.05 s)
    assert dtau[late].max() < 3e-4          # N m,   measured 2.9e-5


def test_disturbance_input_matches_the_disturbance_scenario(plant, scenarios):
    # the free arm under d(t) = 5 sin(3 t) fed as an input signal
    sc = scenarios["disturbance"]
    ours = simulate(Row(plant.frictionless(), ZeroController(), sc), duration=0.5)
    sys = closed_loop(ZeroController(), plant.frictionless(), reference=sc.reference, disturbance=True)
    assert sys.input_labels == ["d1", "d2"]
    U = sc.disturbance(ours.t).T
    resp = ct.input_output_response(sys, ours.t, U, [*sc.q0, *sc.dq0],
                                    solve_ivp_kwargs={"rtol": 1e-10, "atol": 1e-12})
    # python-control interpolates U linearly between the 1 ms samples (error dt^2/8 |d''|):
    # measured 1.3e-6 rad/s in q2', 2.5e-7 rad in q2
    np.testing.assert_allclose(resp.outputs[:4].T, ours.x[0], atol=5e-6)


@pytest.mark.parametrize("call, facts", [
    (lambda: plant_system("arm"), ("plant", "Plant", "str")),
    (lambda: controller_system(42), ("controller", "Controller", "int")),
    (lambda: reference_system("eq67"), ("reference", "Reference", "str")),
], ids=["plant", "controller", "reference"])
def test_bad_input(call, facts):
    with pytest.raises(InputTypeError, match=mentions(*facts)):
        call()
