"""ptsmc.controllers: each law against a hand computation, batching, nominal models, bad input."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from helpers import (
    PAPER,
    ctc_with,
    data_file_with,
    mentions,
    pdsmc_with,
    plant_with,
    proposed_with,
    smc_with,
)

from ptsmc.errors import DataError, InputError, InputTypeError
from ptsmc.problem.controllers import (
    CODES,
    CONTROLLER_NAMES,
    MODEL_BASED,
    MODEL_BASED_CODES,
    ZeroController,
    gain_keys,
    make_controller,
    sat,
)
from ptsmc.problem.dataset import load_controllers, load_gain_reasons

# A point where M, N, F are easy by hand: q2 = pi/2, so M = [[12, 1], [1, 1]] (Table 2),
# and with dq = (0, 1): N = (-1*(2*0*1 + 1), 1*0) = (-1, 0), F = (0 + 0, 0.1 + 0.1) = (0, 0.2).
Q = np.array([0.2, math.pi / 2])
DQ = np.array([0.0, 1.0])
QD = np.array([0.3, math.pi / 2 + 0.1])   # e = qd - q = (0.1, 0.1)
DQD = np.array([0.1, 1.0])               # e' = qd' - q' = (0.1, 0.0)
DDQD = np.array([0.5, -0.5])


def torque(c, q=Q, dq=DQ, qd=QD, dqd=DQD, ddqd=DDQD):
    return c.torque(0.0, q, dq, qd, dqd, ddqd)


def test_gains_file_matches_the_paper_and_states_reasons(controllers):
    assert set(controllers) == set(CONTROLLER_NAMES)
    p = controllers["proposed"]
    assert (p.kp, p.h, p.c, p.phi) == ((5, 5), (55, 55), (5, 5), 0.05)   # Remark 3
    reasons = PAPER.gain_reasons
    assert all(len(reasons[n]) > 10 for n in CONTROLLER_NAMES)


def test_sat():
    np.testing.assert_array_equal(sat(np.array([-3.0, -1.0, -0.25, 0.0, 0.5, 1.0, 7.0])),
                                  [-1.0, -1.0, -0.25, 0.0, 0.5, 1.0, 1.0])


def test_proposed_saturated_by_hand():
    # s = e' + c e = (0.1 + 0.5, 0 + 0.5) = (0.6, 0.5); s/phi = (12, 10) -> sat = (1, 1)
    # tau = kp e + h sat = (5*0.1 + 55, 5*0.1 + 55) = (55.5, 55.5)
    np.testing.assert_allclose(torque(PAPER.controllers["proposed"]), [55.5, 55.5], rtol=1e-14)


def test_proposed_inside_boundary_layer_by_hand():
    # e = (1e-3, -2e-3), e' = (2e-3, 1e-3): s = (2e-3 + 5e-3, 1e-3 - 10e-3) = (7e-3, -9e-3)
    # s/phi = (0.14, -0.18): tau1 = 5e-3 + 55*0.14 = 7.705, tau2 = -10e-3 - 55*0.18 = -9.91
    # (= 5505 e + 1100 e': 5.505 + 2.2 = 7.705 and -11.01 + 1.1 = -9.91)
    q, dq = np.array([0.3, 0.4]), np.array([0.0, 0.0])
    t = PAPER.controllers["proposed"].torque(0.0, q, dq, q + [1e-3, -2e-3], [2e-3, 1e-3], [9.0, 9.0])
    np.testing.assert_allclose(t, [7.705, -9.91], rtol=1e-12)


def test_proposed_is_model_free():
    # no dependence on q itself or on qd'' at equal errors
    c = PAPER.controllers["proposed"]
    a = c.torque(0.0, [0.0, 0.0], [0.0, 0.0], [0.01, 0.02], [0.0, 0.0], [0.0, 0.0])
    b = c.torque(0.0, [2.0, -1.0], [3.0, 3.0], [2.01, -0.98], [3.0, 3.0], [50.0, -50.0])
    np.testing.assert_allclose(a, b, rtol=1e-12)


def test_ctc_by_hand(controllers):
    # a = qd'' + kv e' + kp e = (0.5 + 40*0.1 + 400*0.1, -0.5 + 0 + 400*0.1) = (44.5, 39.5)
    # M a = (12*44.5 + 39.5, 44.5 + 39.5) = (573.5, 84); + N + F = (573.5 - 1, 84 + 0.2)
    np.testing.assert_allclose(torque(controllers["ctc"]), [572.5, 84.2], rtol=1e-13)


def test_smc_by_hand(controllers):
    # a = qd'' + c e' = (0.5 + 0.5, -0.5 + 0) = (1, -0.5); M a = (12 - 0.5, 1 - 0.5) = (11.5, 0.5)
    # + N + F = (10.5, 0.7); s = (0.6, 0.5) -> sat = (1, 1); + K = 10: (20.5, 10.7)
    np.testing.assert_allclose(torque(controllers["smc"]), [20.5, 10.7], rtol=1e-13)
    # inside the layer: s1 = 0.01 -> 10 * 0.01/0.05 = 2 on top of the equivalent control
    c = PAPER.controllers["smc"]
    q, dq = np.array([0.0, math.pi / 2]), np.array([0.0, 0.0])
    # e = (0, 0), e' = (0.01, 0): a = (0.05, 0); M a = (0.6, 0.05); N = 0; F = (sgn(0)=0, 0)
    np.testing.assert_allclose(c.torque(0.0, q, dq, q, [0.01, 0.0], [0.0, 0.0]), [2.6, 0.05],
                               rtol=1e-12)


def test_pdsmc_by_hand(controllers):
    # tau = kp e + kd e' + k sgn(s) = (100*0.1 + 20*0.1 + 10, 100*0.1 + 0 + 10) = (22, 20)
    np.testing.assert_allclose(torque(controllers["pdsmc"]), [22.0, 20.0], rtol=1e-14)
    # sgn, not sat: a tiny s gives the full switching torque
    c = pdsmc_with(kp=0, kd=0, k=3, c=1)
    np.testing.assert_array_equal(c.torque(0, [0, 0], [0, 0], [1e-9, -1e-9], [0, 0], [0, 0]),
                                  [3.0, -3.0])


def test_zero_controller():
    assert torque(ZeroController()).tolist() == [0.0, 0.0]
    assert ZeroController().torque(0, np.ones((3, 2)), *([np.ones((3, 2))] * 4)).shape == (3, 2)


def test_model_based_laws_keep_their_nominal_model(plant, controllers, scenarios):
    # scenario 1 perturbs the plant only: the controller built on the nominal plant is unchanged
    true = scenarios["uncertainty"].true_plant(plant)
    assert true != plant
    assert controllers["ctc"].model == plant and controllers["smc"].model == plant
    # and the torque uses the model it was given, not anything else
    perturbed = ctc_with(model=true)
    assert not np.allclose(torque(perturbed), torque(controllers["ctc"]))


@pytest.mark.parametrize("name", CONTROLLER_NAMES)
def test_model_based_laws_are_those_whose_torque_reads_the_model(plant, controllers, name, rng):
    """MODEL_BASED (and its codes) name exactly the laws that need a model, whose torque moves
    with it and with the measured angles themselves (not only with the errors)."""
    args = [rng.uniform(-1, 1, (4, 2)) for _ in range(5)]
    shifted = [args[0] + 0.7, args[1], args[2] + 0.7, *args[3:]]   # q and qd moved: same e
    law = controllers[name]
    moves = not np.allclose(law.torque(0.0, *shifted), law.torque(0.0, *args), atol=1e-9)
    assert moves == (name in MODEL_BASED)
    if name in MODEL_BASED:
        other = dataclasses.replace(law, model=plant.perturbed(1.3, 0.9))
        assert not np.allclose(other.torque(0.0, *args), law.torque(0.0, *args))
        with pytest.raises(InputError, match=f"controller {name!r} is model based"):
            make_controller(name, **{k: getattr(law, k) for k in gain_keys(name)})
    assert (law.packed()[0] in MODEL_BASED_CODES) == (name in MODEL_BASED)
    assert MODEL_BASED_CODES == tuple(CODES[n] for n in MODEL_BASED)


@pytest.mark.parametrize("name", CONTROLLER_NAMES)
def test_batched_equals_looped(controllers, name, rng):
    c = controllers[name]
    args = [rng.uniform(-1, 1, (6, 2)) for _ in range(5)]
    batched = c.torque(0.0, *args)
    assert batched.shape == (6, 2)
    looped = np.stack([c.torque(0.0, *(a[i] for a in args)) for i in range(6)])
    np.testing.assert_allclose(batched, looped, rtol=1e-14, atol=1e-14)


@pytest.mark.parametrize("name", ["proposed", "ctc", "smc"])   # PD-SMC's sgn has no Jacobian
def test_stiffness_is_the_jacobian_inside_the_layer(controllers, name):
    # d tau / d e and d tau / d e' at e = e' = 0 (qd'' = 0, q' = 0, so N and F play no part)
    c = controllers[name]
    q = np.array([0.1, 0.7])
    kp, kd = c.stiffness(q[1])
    h = 1e-7
    J_e = np.column_stack([(c.torque(0, q, [0, 0], q + h * u, [0, 0], [0, 0])
                            - c.torque(0, q, [0, 0], q - h * u, [0, 0], [0, 0])) / (2 * h)
                           for u in np.eye(2)])
    J_de = np.column_stack([(c.torque(0, q, [0, 0], q, h * u, [0, 0])
                             - c.torque(0, q, [0, 0], q, -h * u, [0, 0])) / (2 * h)
                            for u in np.eye(2)])
    np.testing.assert_allclose(J_e, kp, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(J_de, kd, rtol=1e-5, atol=1e-6)


def test_proposed_stiffness_by_hand():
    kp, kd = PAPER.controllers["proposed"].stiffness(0.0)
    np.testing.assert_allclose(kp, np.diag([5505.0, 5505.0]))   # kp + h c / phi = 5 + 55*5/0.05
    np.testing.assert_allclose(kd, np.diag([1100.0, 1100.0]))   # h / phi


# ---- bad input --------------------------------------------------------------------------


@pytest.mark.parametrize("make, exc, facts", [
    (lambda: proposed_with(phi=0), InputError, ("phi", "> 0", "0.0")),
    (lambda: proposed_with(kp=(-1, 5)), InputError, ("kp[0]", ">= 0", "-1.0")),
    (lambda: proposed_with(c=(5, 0)), InputError, ("c[1]", "> 0", "0.0")),
    (lambda: proposed_with(h=(1, 2, 3)), InputError, ("h", "a pair", "(3,)")),
    (lambda: proposed_with(h=math.nan), InputError, ("h[0]", "finite", "nan")),
    (lambda: ctc_with(kv=(0, 1)), InputError, ("kv[0]", "> 0", "0.0")),
    (lambda: ctc_with(model="table2"), InputTypeError, ("model", "Plant", "str")),
    (lambda: smc_with(k=-1), InputError, ("k[0]", ">= 0", "-1.0")),
    (lambda: smc_with(model=None), InputTypeError, ("model", "Plant", "NoneType")),
    (lambda: pdsmc_with(kd=(1, -1)), InputError, ("kd[1]", ">= 0", "-1.0")),
    (lambda: make_controller("lqr"), InputError,
     ("controller", "'lqr'", "proposed, ctc, smc, pdsmc, zero")),
    (lambda: make_controller("ctc", kd=3), InputError, ("'ctc'", "unknown", "kd", "kp, kv")),
], ids=["phi", "kp", "c", "h-shape", "h-nan", "kv", "ctc-model", "k", "smc-model", "kd", "name",
        "key"])
def test_bad_gains(make, exc, facts):
    with pytest.raises(exc, match=mentions(*facts)):
        make()


def test_torque_rejects_bad_arrays():
    c = PAPER.controllers["proposed"]
    z = np.zeros(2)
    with pytest.raises(InputError, match=mentions("dqd", "(2,) like q", "(1, 2)")):
        c.torque(0, z, z, z, np.zeros((1, 2)), z)
    with pytest.raises(InputError, match=mentions("qd", "(2,) or (N, 2)", "(3,)")):
        c.torque(0, z, z, np.zeros(3), z, z)
    with pytest.raises(InputError, match=mentions("dq", "finite", "[nan, 0.0]")):
        c.torque(0, z, [np.nan, 0], z, z, z)


def test_load_controllers_bad_files(tmp_path):
    p = tmp_path / "g.toml"
    p.write_text("[proposed]\nkp = [5.0, 5.0]\nki = 1.0\n")
    with pytest.raises(DataError, match=mentions("g.toml [proposed]", "unknown", "ki", "kp")):
        load_controllers(p, PAPER.plant)
    p.write_text("[lqr]\nq = 1.0\n")
    with pytest.raises(DataError, match=mentions("g.toml", "unknown", "lqr", "proposed")):
        load_controllers(p, PAPER.plant)
    p.write_text(data_file_with("gains.toml", "ctc", "kp", "[400.0, -1.0]"))
    with pytest.raises(DataError, match=mentions("g.toml [ctc]", "kp[1]", "> 0", "-1.0")):
        load_controllers(p, PAPER.plant)
    p.write_text(data_file_with("gains.toml", "ctc", "kp", "'high'"))
    with pytest.raises(DataError, match=mentions("g.toml [ctc]", "kp", "a number", "'high'")):
        load_controllers(p, PAPER.plant)
    p.write_text("[ctc\n")
    with pytest.raises(DataError, match=mentions("g.toml", "invalid TOML")):
        load_controllers(p, PAPER.plant)
    # the data file is complete: a missing table or gain is an error, not a silent default
    p.write_text("")
    with pytest.raises(DataError, match=mentions("g.toml", "missing", "[proposed]")):
        load_controllers(p, PAPER.plant)
    p.write_text(data_file_with("gains.toml", "smc", "phi", None))
    with pytest.raises(DataError, match=mentions("g.toml [smc]", "missing", "phi")):
        load_controllers(p, PAPER.plant)
    p.write_text(data_file_with("gains.toml", "pdsmc", "reason", None))
    with pytest.raises(DataError, match=mentions("g.toml [pdsmc]", "missing", "reason")):
        load_controllers(p, PAPER.plant)
    p.write_text(data_file_with("gains.toml", "proposed", "kp", "[6.0, 7.0]"))
    cs = load_controllers(p, model=plant_with(m1=3.0))
    assert cs["ctc"].model.m1 == 3.0 and cs["proposed"].kp == (6.0, 7.0)


@pytest.mark.parametrize("make, exc, facts", [
    (lambda: make_controller(["ctc"]), InputError, ("controller", "['ctc']", "proposed, ctc")),
    (lambda: make_controller("proposed", model=3), InputTypeError, ("model", "Plant or None", "int")),
    (lambda: proposed_with(h=1e308, c=1e308, phi=1e-300), InputError,
     ("kp + h c / phi", "overflows", "h=[1e+308, 1e+308]", "phi=1e-300")),
    (lambda: smc_with(k=1e308, phi=1e-300), InputError,
     ("SlidingModeController", "overflows", "k=(1e+308, 1e+308)", "phi=1e-300")),
], ids=["name-list", "model-free-model", "proposed-overflow", "smc-overflow"])
def test_bad_controller_arguments(make, exc, facts):
    with pytest.raises(exc, match=mentions(*facts)):
        make()


def test_torque_and_stiffness_reject_non_finite_time_and_angle(controllers):
    z = np.zeros(2)
    with pytest.raises(InputError, match=mentions("t", "finite", "nan")):
        controllers["proposed"].torque(math.nan, z, z, z, z, z)
    with pytest.raises(InputTypeError, match=mentions("t", "number or array", "'a'")):
        controllers["proposed"].torque("a", z, z, z, z, z)
    with pytest.raises(InputError, match=mentions("q2", "finite", "nan")):
        controllers["ctc"].stiffness(math.nan)
    with pytest.raises(InputTypeError, match=mentions("q2", "number or array", "'a'")):
        controllers["pdsmc"].stiffness("a")


def test_gains_file_tables_and_reasons_are_checked(tmp_path):
    p = tmp_path / "g.toml"
    p.write_text("proposed = 3\n")
    with pytest.raises(DataError, match=mentions("g.toml [proposed]", "a table", "int 3")):
        load_controllers(p, PAPER.plant)
    with pytest.raises(DataError, match=mentions("g.toml [proposed]", "a table", "int 3")):
        load_gain_reasons(p)
    p.write_text(data_file_with("gains.toml", "ctc", "reason", "3"))
    with pytest.raises(DataError, match=mentions("g.toml [ctc]", "reason", "a string", "3")):
        load_controllers(p, PAPER.plant)


def test_make_controller_names_a_missing_gain():
    with pytest.raises(InputError, match=mentions("'proposed'", "missing", "phi")):
        make_controller("proposed", kp=5.0, h=55.0, c=5.0)
