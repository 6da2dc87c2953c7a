"""ptsmc.plant: eq. (66) and Table 2 — structural properties, hand values, batching, bad input."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from helpers import data_file_with, mentions, plant_with
from hypothesis import given, settings
from hypothesis import strategies as st

from ptsmc.errors import DataError, InputError, InputTypeError
from ptsmc.problem.dataset import load_plant
from ptsmc.problem.plant import InertiaBounds, Plant

angle = st.floats(-10.0, 10.0, allow_nan=False)
speed = st.floats(-50.0, 50.0, allow_nan=False)
positive = st.floats(0.05, 20.0, allow_nan=False)
plants = st.builds(plant_with, m1=positive, m2=positive, L1=positive, L2=positive)


def test_table2_loaded_from_toml(plant):
    assert plant == plant_with(m1=10, m2=1, L1=1, L2=1, v1=0.1, v2=0.1, p1=0.1, p2=0.1)
    assert plant.as_array().tolist() == [10, 1, 1, 1, 0.1, 0.1, 0.1, 0.1]


# ---- structural properties (hypothesis) --------------------------------------------------


@settings(max_examples=200, deadline=None)
@given(p=plants, q1=angle, q2=angle)
def test_mass_matrix_symmetric_positive_definite(p, q1, q2):
    M = p.mass_matrix([q1, q2])
    assert M[0, 1] == M[1, 0]
    eig = np.linalg.eigvalsh(M)
    # det M = m1 m2 L1^2 L2^2 + m2^2 L1^2 L2^2 sin^2 q2 >= m1 m2 L1^2 L2^2 > 0
    assert eig.min() > 0
    det = p.m1 * p.m2 * p.L1**2 * p.L2**2 + (p.m2 * p.L1 * p.L2 * math.sin(q2)) ** 2
    # the eigenvalues carry rounding relative to the largest one (M can be ill-conditioned)
    assert np.prod(eig) == pytest.approx(det, abs=1e-13 * eig.max() ** 2, rel=1e-9)


@settings(max_examples=200, deadline=None)
@given(p=plants, q1=angle, q2=angle, w1=speed, w2=speed)
def test_mdot_minus_2c_is_skew_symmetric_and_c_factors_n(p, q1, q2, w1, w2):
    q, dq = [q1, q2], [w1, w2]
    C = p.coriolis_matrix(q, dq)
    S = p.mass_matrix_dot(q, dq) - 2.0 * C
    scale = p.m2 * p.L1 * p.L2 * (abs(w1) + abs(w2) + 1.0)
    np.testing.assert_allclose(S + S.T, 0.0, atol=1e-12 * scale)
    np.testing.assert_allclose(C @ np.array(dq), p.coriolis(q, dq), rtol=1e-12,
                               atol=1e-12 * scale * (abs(w1) + abs(w2)))


@settings(max_examples=50, deadline=None)
@given(q2=angle, w1=speed, w2=speed)
def test_mass_matrix_dot_is_the_time_derivative(plant, q2, w1, w2):
    # central difference of M(q(t)) along q(t) = q + t dq
    q, dq, h = np.array([0.3, q2]), np.array([w1, w2]), 1e-6
    fd = (plant.mass_matrix(q + h * dq) - plant.mass_matrix(q - h * dq)) / (2 * h)
    np.testing.assert_allclose(plant.mass_matrix_dot(q, dq), fd, atol=1e-6 * (1 + abs(w2)))


# ---- hand-computed values ---------------------------------------------------------------


@settings(max_examples=50, deadline=None)
@given(p=plants, q2=angle, w1=speed, w2=speed)
def test_coriolis_matrix_and_mdot_by_hand(p, q2, w1, w2):
    """The Christoffel C and M' of the point-mass arm, written out: hs = m2 L1 L2 sin q2."""
    hs = p.m2 * p.L1 * p.L2 * math.sin(q2)
    q, dq = [0.2, q2], [w1, w2]
    scale = 1e-12 * (abs(hs) + p.m2 * p.L1 * p.L2) * (abs(w1) + abs(w2) + 1.0)
    np.testing.assert_allclose(p.coriolis_matrix(q, dq),
                               [[-hs * w2, -hs * (w1 + w2)], [hs * w1, 0.0]], rtol=1e-12, atol=scale)
    np.testing.assert_allclose(p.mass_matrix_dot(q, dq),
                               [[-2 * hs * w2, -hs * w2], [-hs * w2, 0.0]], rtol=1e-12, atol=scale)


def test_mass_matrix_by_hand(plant):
    # Table 2 at q2 = pi/2 (cos = 0): M11 = (10+1)*1 + 1*1 + 0 = 12, M12 = 1 + 0 = 1, M22 = 1
    np.testing.assert_allclose(plant.mass_matrix([0.7, math.pi / 2]), [[12, 1], [1, 1]], atol=1e-15)
    # q2 = 0 (cos = 1): M11 = 11 + 1 + 2 = 14, M12 = 1 + 1 = 2
    np.testing.assert_allclose(plant.mass_matrix([0.0, 0.0]), [[14, 2], [2, 1]])
    # q2 = pi/3 (cos = 1/2): M11 = 12 + 1 = 13, M12 = 1.5
    np.testing.assert_allclose(plant.mass_matrix([0.0, math.pi / 3]), [[13, 1.5], [1.5, 1]])
    # m1 = 2, m2 = 3, L1 = 0.5, L2 = 2 at q2 = 0:
    # M11 = 5*0.25 + 3*4 + 2*3*0.5*2 = 1.25 + 12 + 6 = 19.25, M12 = 12 + 3 = 15, M22 = 12
    p = plant_with(m1=2, m2=3, L1=0.5, L2=2)
    np.testing.assert_allclose(p.mass_matrix([0.0, 0.0]), [[19.25, 15], [15, 12]])


def test_coriolis_by_hand(plant):
    # q2 = pi/2 (sin = 1), dq = (1, 2): n1 = -1*(2*1*2 + 2^2) = -8, n2 = 1*1^2 = 1
    np.testing.assert_allclose(plant.coriolis([0.0, math.pi / 2], [1.0, 2.0]), [-8.0, 1.0])
    # q2 = pi/6 (sin = 1/2), dq = (-2, 1): n1 = -0.5*(2*(-2)*1 + 1) = 1.5, n2 = 0.5*4 = 2
    np.testing.assert_allclose(plant.coriolis([0.0, math.pi / 6], [-2.0, 1.0]), [1.5, 2.0])
    # q2 = 0: no Coriolis/centrifugal torque at any speed
    np.testing.assert_allclose(plant.coriolis([1.0, 0.0], [3.0, -4.0]), [0.0, 0.0], atol=0)


def test_friction_by_hand(plant):
    # dq = (1, -2): f1 = 0.1*1 + 0.1*1 = 0.2, f2 = 0.1*(-2) + 0.1*(-1) = -0.3
    np.testing.assert_allclose(plant.friction([1.0, -2.0]), [0.2, -0.3])
    # at rest sgn(0) = 0: no friction torque
    assert plant.friction([0.0, 0.0]).tolist() == [0.0, 0.0]
    np.testing.assert_allclose(plant_with(v1=2, v2=0, p1=0, p2=3).friction([0.5, 0.5]), [1.0, 3.0])


def test_forward_dynamics_by_hand(plant):
    # q2 = pi/2, dq = (1, 2), tau = (1, 0): N = (-8, 1), F = (0.2, 0.3)
    # r = tau - N - F = (1 + 8 - 0.2, 0 - 1 - 0.3) = (8.8, -1.3); M = [[12, 1], [1, 1]], det 11
    # a1 = (1*8.8 - 1*(-1.3))/11 = 10.1/11, a2 = (12*(-1.3) - 1*8.8)/11 = -24.4/11
    a = plant.forward_dynamics([0.0, math.pi / 2], [1.0, 2.0], [1.0, 0.0])
    np.testing.assert_allclose(a, [10.1 / 11, -24.4 / 11], rtol=1e-14)
    # a disturbance adds to the torque
    a2 = plant.forward_dynamics([0.0, math.pi / 2], [1.0, 2.0], [0.5, -0.5], [0.5, 0.5])
    np.testing.assert_allclose(a2, a, rtol=1e-14)
    # and M a + N + F = tau holds at a random point
    q, dq, tau = np.array([0.1, 0.9]), np.array([-0.4, 1.3]), np.array([2.0, -3.0])
    acc = plant.forward_dynamics(q, dq, tau)
    np.testing.assert_allclose(plant.mass_matrix(q) @ acc + plant.coriolis(q, dq)
                               + plant.friction(dq), tau, rtol=1e-13)


def test_coupling_torque_by_hand(plant):
    # q2 = pi/2, dq = (1, 2), ddq = (1, -1): M = [[12, 1], [1, 1]], N = (-8, 1), F = (0.2, 0.3)
    # inertial m_ii q_i'' = (12, -1), cross m_12 q_2'', m_21 q_1'' = (-1, 1)
    # d = cross + N + F = (-8.8, 2.3), tau = inertial + d = (3.2, 1.3) = M q'' + N + F
    parts = plant.coupling_torque([0.0, math.pi / 2], [1.0, 2.0], [1.0, -1.0])
    expected = {"inertial": [12.0, -1.0], "cross": [-1.0, 1.0], "coriolis": [-8.0, 1.0],
                "friction": [0.2, 0.3], "gravity": [0.0, 0.0], "d": [-8.8, 2.3],
                "tau": [3.2, 1.3]}
    assert sorted(parts) == sorted(expected)
    for key, value in expected.items():
        np.testing.assert_allclose(parts[key], value, rtol=1e-14, atol=1e-14, err_msg=key)


def test_coupling_torque_reassembles_eq1(plant, reference, rng):
    # along the reference (the torque a perfect tracker needs) and at random states
    q, dq, ddq = reference(rng.uniform(0, 10, 7))
    for args in ((q, dq, ddq), (rng.uniform(-3, 3, (7, 2)), rng.uniform(-5, 5, (7, 2)),
                                rng.uniform(-9, 9, (7, 2)))):
        parts = plant.coupling_torque(*args)
        M = plant.mass_matrix(args[0])
        tau = np.einsum("nij,nj->ni", M, args[2]) + plant.coriolis(*args[:2]) + plant.friction(args[1])
        np.testing.assert_allclose(parts["tau"], tau, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(parts["d"], parts["cross"] + parts["coriolis"] + parts["friction"])
        np.testing.assert_allclose(parts["inertial"], np.diagonal(M, axis1=1, axis2=2) * args[2])
        # and forward dynamics inverts it: the eq. (1) torque gives back q''
        np.testing.assert_allclose(plant.forward_dynamics(*args[:2], parts["tau"]), args[2],
                                   rtol=1e-10, atol=1e-10)


def test_kinetic_energy_by_hand(plant):
    # q2 = pi/2, dq = (1, 2): T = 1/2 (12*1 + 2*1*1*2 + 1*4) = 10
    assert plant.kinetic_energy([0.0, math.pi / 2], [1.0, 2.0]) == pytest.approx(10.0, rel=1e-15)


def test_inertia_bounds_table2(plant):
    b = plant.inertia_bounds()
    assert isinstance(b, InertiaBounds)
    # SPEC: M11 in [10, 14], M12 in [0, 2], M22 = 1 over all q2
    np.testing.assert_allclose([b.m11, b.m12, b.m22], [[10, 14], [0, 2], [1, 1]], atol=1e-12)
    np.testing.assert_allclose(b.lower(), [[10, 0], [0, 1]], atol=1e-12)
    np.testing.assert_allclose(b.upper(), [[14, 2], [2, 1]], atol=1e-12)
    # q2 in [0, pi/2]: cos in [0, 1] -> M11 in [12, 14], M12 in [1, 2]
    b2 = plant.inertia_bounds((0.0, math.pi / 2))
    np.testing.assert_allclose([b2.m11, b2.m12], [[12, 14], [1, 2]], atol=1e-12)
    # the bounds enclose M(q) on a fine grid
    q2 = np.linspace(0.0, math.pi / 2, 101)
    M = plant.mass_matrix(np.column_stack([0 * q2, q2]))
    assert np.all(M >= b2.lower() - 1e-12) and np.all(M <= b2.upper() + 1e-12)


def test_perturbed_and_frictionless(plant):
    p = plant.perturbed(1.1, 1.1)
    np.testing.assert_allclose(p.as_array(), [11, 1.1, 1.1, 1.1, 0.1, 0.1, 0.1, 0.1])
    f = plant.frictionless()
    assert (f.v1, f.v2, f.p1, f.p2) == (0, 0, 0, 0) and f.m1 == plant.m1
    assert plant.perturbed(friction_scale=2.0).p2 == pytest.approx(0.2)


# ---- gravity (vertical plane) -----------------------------------------------------------

G = 9.81


def test_table2_is_the_horizontal_plane(plant):
    assert plant.gravity == 0.0
    q = np.array([[0.3, 0.4], [-1.2, 2.5]])
    np.testing.assert_array_equal(plant.gravity_torque(q), 0.0)
    np.testing.assert_array_equal(plant.potential_energy(q), 0.0)


def test_gravity_torque_by_hand(plant):
    arm = dataclasses.replace(plant, gravity=G)
    # q = (0, 0): both links horizontal, G1 = (m1 + m2) g L1 + m2 g L2 = 12 g, G2 = m2 g L2 = g
    np.testing.assert_allclose(arm.gravity_torque([0.0, 0.0]), [12 * G, G], rtol=1e-15)
    # link 1 up, link 2 horizontal (q1 + q2 = 0): only link 2's lever arm counts on joint 1
    np.testing.assert_allclose(arm.gravity_torque([math.pi / 2, -math.pi / 2]), [G, G],
                               rtol=1e-14)
    # hanging straight down: no torque, V = -(m1 + m2) g L1 - m2 g L2 = -12 g
    np.testing.assert_allclose(arm.gravity_torque([-math.pi / 2, 0.0]), [0.0, 0.0], atol=1e-13)
    assert arm.potential_energy([-math.pi / 2, 0.0]) == pytest.approx(-12 * G, rel=1e-15)
    assert arm.energy([-math.pi / 2, 0.0], [0.0, 0.0]) == pytest.approx(-12 * G, rel=1e-15)


@settings(max_examples=50, deadline=None)
@given(p=plants, q1=angle, q2=angle)
def test_gravity_is_the_gradient_of_the_potential(p, q1, q2):
    arm = dataclasses.replace(p, gravity=G)
    h = 1e-6
    grad = [(arm.potential_energy([q1 + h, q2]) - arm.potential_energy([q1 - h, q2])) / (2 * h),
            (arm.potential_energy([q1, q2 + h]) - arm.potential_energy([q1, q2 - h])) / (2 * h)]
    scale = (p.m1 + p.m2) * G * p.L1 + p.m2 * G * p.L2
    np.testing.assert_allclose(arm.gravity_torque([q1, q2]), grad, rtol=0, atol=1e-7 * scale)


def test_forward_dynamics_with_gravity(plant, rng):
    arm = dataclasses.replace(plant, gravity=G)
    # at rest, tau = G(q) holds the arm (a = 0); tau = 0 lets it fall: M a = -G
    for q in rng.uniform(-3, 3, (5, 2)):
        np.testing.assert_allclose(arm.forward_dynamics(q, [0.0, 0.0], arm.gravity_torque(q)),
                                   [0.0, 0.0], atol=1e-12)
        a = arm.forward_dynamics(q, [0.0, 0.0], [0.0, 0.0])
        np.testing.assert_allclose(arm.mass_matrix(q) @ a, -arm.gravity_torque(q), rtol=1e-12,
                                   atol=1e-12)
    # released horizontal from rest: M(0) = [[14, 2], [2, 1]], G = (12 g, g) -> a = -M^-1 G
    np.testing.assert_allclose(arm.forward_dynamics([0.0, 0.0], [0.0, 0.0], [0.0, 0.0]),
                               [-G, G], rtol=1e-14)   # M^-1 G = (12g - 2g, -24g + 14g) / 10
    # eq. (2)-(4): the coupling decomposition carries G and reassembles eq. (1)
    q, dq, ddq = rng.uniform(-3, 3, (4, 2)), rng.uniform(-3, 3, (4, 2)), rng.uniform(-3, 3, (4, 2))
    parts = arm.coupling_torque(q, dq, ddq)
    np.testing.assert_allclose(parts["gravity"], arm.gravity_torque(q))
    np.testing.assert_allclose(arm.forward_dynamics(q, dq, parts["tau"]), ddq, rtol=1e-10,
                               atol=1e-10)


def test_gravity_is_kept_by_perturbed_and_frictionless(plant):
    arm = dataclasses.replace(plant, gravity=G)
    assert arm.perturbed(1.1, 1.1).gravity == G and arm.frictionless().gravity == G
    assert arm.as_array().size == 8                      # the Table 2 parameters only
    np.testing.assert_array_equal(arm.packed(), [10, 1, 1, 1, 0.1, 0.1, 0.1, 0.1, G])


@pytest.mark.parametrize("value, exc, facts", [(-9.81, InputError, (">= 0", "-9.81")),
                                               (math.nan, InputError, ("finite", "nan")),
                                               ("down", InputTypeError, ("a number", "'down'"))],
                         ids=["negative", "nan", "str"])
def test_plant_rejects_bad_gravity(value, exc, facts):
    with pytest.raises(exc, match=mentions("gravity", *facts)):
        plant_with(gravity=value)


def test_toml_gravity_key(tmp_path):
    p = tmp_path / "p.toml"
    p.write_text(data_file_with("plant.toml", "plant", "gravity", "9.81"))
    assert load_plant(p).gravity == 9.81
    p.write_text(data_file_with("plant.toml", "plant", "gravity", None))
    with pytest.raises(DataError, match=mentions("p.toml [plant]", "missing", "gravity")):
        load_plant(p)


# ---- batch convention -------------------------------------------------------------------


@pytest.mark.parametrize("gravity", [0.0, G], ids=["horizontal", "vertical"])
def test_batched_equals_looped(plant, rng, gravity):
    plant = dataclasses.replace(plant, gravity=gravity)
    q = rng.uniform(-3, 3, (7, 2))
    dq = rng.uniform(-5, 5, (7, 2))
    tau = rng.uniform(-20, 20, (7, 2))
    d = rng.uniform(-5, 5, (7, 2))
    cases = {
        "mass_matrix": ((q,), (7, 2, 2)),
        "coriolis": ((q, dq), (7, 2)),
        "coriolis_matrix": ((q, dq), (7, 2, 2)),
        "mass_matrix_dot": ((q, dq), (7, 2, 2)),
        "friction": ((dq,), (7, 2)),
        "forward_dynamics": ((q, dq, tau, d), (7, 2)),
        "kinetic_energy": ((q, dq), (7,)),
        "gravity_torque": ((q,), (7, 2)),
        "potential_energy": ((q,), (7,)),
        "energy": ((q, dq), (7,)),
    }
    for name, (args, shape) in cases.items():
        f = getattr(plant, name)
        batched = f(*args)
        assert batched.shape == shape, name
        looped = np.stack([f(*(a[i] for a in args)) for i in range(7)])
        # equal up to rounding (numpy may vectorise a batch with SIMD code paths)
        np.testing.assert_allclose(batched, looped, rtol=1e-14, atol=1e-14, err_msg=name)
        assert f(*(a[0] for a in args)).shape == shape[1:], name
    ddq = rng.uniform(-9, 9, (7, 2))
    batched = plant.coupling_torque(q, dq, ddq)
    for key, value in batched.items():
        assert value.shape == (7, 2), key
        looped = np.stack([plant.coupling_torque(q[i], dq[i], ddq[i])[key] for i in range(7)])
        np.testing.assert_allclose(value, looped, rtol=1e-14, atol=1e-14, err_msg=key)


# ---- bad input --------------------------------------------------------------------------


@pytest.mark.parametrize("field, value, exc, facts", [
    ("m1", 0.0, InputError, ("> 0", "0.0")),
    ("m2", -1.0, InputError, ("> 0", "-1.0")),
    ("L1", -0.5, InputError, ("> 0", "-0.5")),
    ("L2", 0, InputError, ("> 0", "0.0")),
    ("v1", -0.1, InputError, (">= 0", "-0.1")),
    ("v2", -1e-9, InputError, (">= 0", "-1e-09")),
    ("p1", -0.1, InputError, (">= 0", "-0.1")),
    ("p2", -2.0, InputError, (">= 0", "-2.0")),
    ("m1", math.nan, InputError, ("finite", "nan")),
    ("L2", math.inf, InputError, ("finite", "inf")),
    ("v1", "fast", InputTypeError, ("a number", "'fast'")),
    ("m2", True, InputTypeError, ("a number", "True")),
], ids=lambda x: str(x))
def test_plant_rejects_bad_parameters(field, value, exc, facts):
    with pytest.raises(exc, match=mentions(field, *facts)):
        plant_with(**{field: value})


def test_plant_rejects_numerically_singular_inertia():
    # det M(0) = m1 m2 L1^2 L2^2 = 1e-20 is lost to rounding next to M11 M22 = 4: M(0) = [[4, 2], [2, 1]]
    with pytest.raises(InputError, match=mentions("M(q)", "m1=1e-20", "positive definite")):
        plant_with(m1=1e-20)


def test_plant_is_frozen(plant):
    with pytest.raises(AttributeError):
        plant.m1 = 2.0


def test_perturbed_rejects_bad_scales(plant):
    with pytest.raises(InputError, match=mentions("mass_scale", "> 0", "-1.0")):
        plant.perturbed(mass_scale=-1)
    with pytest.raises(InputError, match=mentions("length_scale", "> 0", "0.0")):
        plant.perturbed(length_scale=0)
    with pytest.raises(InputError, match=mentions("friction_scale", ">= 0", "-0.5")):
        plant.perturbed(friction_scale=-0.5)


@pytest.mark.parametrize("call, facts", [
    (lambda p: p.mass_matrix([0.0, 1.0, 2.0]), ("q", "(2,) or (N, 2)", "(3,)")),
    (lambda p: p.mass_matrix([[0.0, np.nan]]), ("q", "finite", "nan")),
    (lambda p: p.coriolis([0.0, 0.0], np.zeros((3, 2))), ("q and dq", "same shape", "(3, 2)")),
    (lambda p: p.friction([np.inf, 0.0]), ("dq", "finite", "inf")),
    (lambda p: p.forward_dynamics([0, 0], [0, 0], np.zeros((2, 2))), ("tau", "(2,)", "(2, 2)")),
    (lambda p: p.forward_dynamics([0, 0], [0, 0], [0, 0], np.zeros((1, 2))),
     ("disturbance", "(2,)", "(1, 2)")),
    (lambda p: p.forward_dynamics([0, 0], [0, 0], [0, np.nan]), ("tau", "finite", "nan")),
    (lambda p: p.kinetic_energy(np.zeros((2, 2)), np.zeros((3, 2))),
     ("q and dq", "same shape", "(2, 2)", "(3, 2)")),
    (lambda p: p.coupling_torque([0.1, 0.2], [0, 0], [1.0, 2.0, 3.0]),
     ("ddq", "(2,) or (N, 2)", "(3,)")),
    (lambda p: p.coupling_torque(np.zeros((3, 2)), np.zeros((3, 2)), np.zeros((4, 2))),
     ("ddq", "(3, 2) like q", "(4, 2)")),
    (lambda p: p.coupling_torque([0, 0], np.zeros((2, 2)), [0, 0]),
     ("q and dq", "same shape", "(2, 2)")),
    (lambda p: p.coupling_torque([0, 0], [0, 0], [np.nan, 0]), ("ddq", "finite", "nan")),
    (lambda p: p.inertia_bounds((1.0, 0.0)), ("q2_range", "low <= high", "(1.0, 0.0)")),
    (lambda p: p.inertia_bounds((0.0, math.inf)), ("q2_range[1]", "finite", "inf")),
], ids=["q-shape", "q-nan", "dq-shape", "dq-inf", "tau-shape", "d-shape", "tau-nan", "T-shape",
        "ddq-shape", "ddq-batch", "coupling-dq", "ddq-nan", "range-order", "range-inf"])
def test_dynamics_reject_bad_arrays(plant, call, facts):
    with pytest.raises(InputError, match=mentions(*facts)):
        call(plant)


def test_from_dict_and_toml_bad_input(tmp_path):
    with pytest.raises(InputError, match=mentions("plant", "unknown", "mass", "m1, m2")):
        Plant.from_dict({"mass": 1.0})
    with pytest.raises(InputError, match=mentions("plant", "missing", "L1, L2, v1, v2, p1, p2")):
        Plant.from_dict({"m1": 1.0, "m2": 1.0})
    p = tmp_path / "p.toml"
    p.write_text(data_file_with("plant.toml", "plant", "m1", "2.0") + "L3 = 1.0\n")
    with pytest.raises(DataError, match=mentions("p.toml [plant]", "unknown", "L3")):
        load_plant(p)
    p.write_text("[arm]\nm1 = 2.0\n")
    with pytest.raises(DataError, match=mentions("p.toml", "unknown", "arm", "allowed: plant")):
        load_plant(p)
    p.write_text("")
    with pytest.raises(DataError, match=mentions("p.toml", "missing", "[plant]")):
        load_plant(p)
    p.write_text(data_file_with("plant.toml", "plant", "m1", "-2.0"))
    with pytest.raises(DataError, match=mentions("p.toml [plant]", "m1", "> 0", "-2.0")):
        load_plant(p)
    p.write_text("[plant\nm1 = 2.0\n")
    with pytest.raises(DataError, match=mentions("p.toml", "invalid TOML")):
        load_plant(p)
    p.write_text("[plant]\nm1 = 2.0\nm2 = 0.5\n")   # the file must be complete: no silent defaults
    with pytest.raises(DataError, match=mentions("p.toml [plant]", "missing",
                                                 "L1, L2, v1, v2, p1, p2, gravity")):
        load_plant(p)
    p.write_text(data_file_with("plant.toml", "plant", "m2", "0.5"))
    assert load_plant(p) == plant_with(m2=0.5)


def test_plant_rejects_an_overflowing_inertia_matrix():
    with pytest.raises(InputError, match=mentions("M(q)", "m1=1e+308", "overflows")):
        plant_with(m1=1e308, m2=1e308, L1=1e200, L2=1e200)


@pytest.mark.parametrize("q2_range, exc, facts", [
    ((0.0, 1.0, 2.0), InputError, ("q2_range", "(low, high)", "(0.0, 1.0, 2.0)")),
    ("ab", InputTypeError, ("q2_range", "(low, high)", "'ab'")),
    (("0", "1"), InputTypeError, ("q2_range[0]", "a number", "'0'")),
    ((False, True), InputTypeError, ("q2_range[0]", "a number", "False")),
    (3.0, InputError, ("q2_range", "(low, high)", "3.0")),
    ((math.nan, 1.0), InputError, ("q2_range[0]", "finite", "nan")),
], ids=["three", "str", "str-ends", "bool-ends", "scalar", "nan"])
def test_inertia_bounds_rejects_bad_ranges(plant, q2_range, exc, facts):
    with pytest.raises(exc, match=mentions(*facts)):
        plant.inertia_bounds(q2_range)


def test_inertia_bounds_of_a_huge_range_is_the_full_turn(plant):
    # used to build a list of every multiple of pi in the range (and run out of memory)
    b = plant.inertia_bounds((0.0, 1e300))
    full = plant.inertia_bounds()
    assert (b.m11, b.m12, b.m22) == (full.m11, full.m12, full.m22)


def test_toml_value_errors_name_the_file_and_table(tmp_path):
    p = tmp_path / "p.toml"
    p.write_text(data_file_with("plant.toml", "plant", "m1", "-2.0"))
    with pytest.raises(DataError, match=mentions("p.toml [plant]", "m1", "> 0", "-2.0")):
        load_plant(p)
    p.write_text("plant = 3\n")
    with pytest.raises(DataError, match=mentions("p.toml [plant]", "a table", "int 3")):
        load_plant(p)
    with pytest.raises(InputTypeError, match=mentions("plant", "a table", "list")):
        Plant.from_dict([1, 2])


def test_repr_names_every_field_and_round_trips(plant):
    assert repr(plant) == ("Plant(m1=10.0, m2=1.0, L1=1.0, L2=1.0, v1=0.1, v2=0.1, p1=0.1, p2=0.1, "
                           "gravity=0.0)")
    vertical = dataclasses.replace(plant, gravity=9.81)
    assert repr(vertical).endswith("p2=0.1, gravity=9.81)")
    assert eval(repr(vertical), {"Plant": Plant}) == vertical


def test_gravity_has_no_default():
    with pytest.raises(TypeError, match="gravity"):
        Plant(m1=10.0, m2=1.0, L1=1.0, L2=1.0, v1=0.1, v2=0.1, p1=0.1, p2=0.1)
