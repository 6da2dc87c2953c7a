"""ptsmc.problem.linear: the linearised arm, a law's linear loop, the ZOH and the elbow grid.

Expected values come from outside the module: matrices written out by hand, python-control's
``c2d`` (an independent implementation of the ZOH), the closed form of the frictionless double
integrator, and eigenvalues of decoupled scalar modes.
"""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest
from helpers import mentions, plant_with

from ptsmc.errors import InputError, InputTypeError
from ptsmc.problem.linear import (
    Q2_GRID,
    Q2_POINTS,
    closed_loop_matrix,
    input_matrix,
    linear_loop,
    linearised_arm,
    zoh,
)


def _by_hand(plant, q2):
    """A = [[0, I], [0, -M^-1 V]], B = [0; M^-1], M of eq. (66) written out for Table 2's form."""
    m1, m2, L1, L2 = plant.m1, plant.m2, plant.L1, plant.L2
    c = math.cos(q2)
    M = np.array([[(m1 + m2) * L1**2 + m2 * L2**2 + 2 * m2 * L1 * L2 * c, m2 * L2**2 + m2 * L1 * L2 * c],
                  [m2 * L2**2 + m2 * L1 * L2 * c, m2 * L2**2]])
    Mi = np.linalg.inv(M)
    A = np.zeros((4, 4))
    A[0, 2] = A[1, 3] = 1.0
    A[2:, 2:] = -Mi @ np.diag([plant.v1, plant.v2])
    return A, np.vstack([np.zeros((2, 2)), Mi]), M


def test_the_grid_is_five_degree_steps_over_half_a_turn():
    assert Q2_POINTS == 37 and Q2_GRID.shape == (37,)
    np.testing.assert_allclose(np.degrees(np.diff(Q2_GRID)), 5.0, rtol=1e-12)
    assert (Q2_GRID[0], Q2_GRID[-1]) == (0.0, math.pi)


def test_closed_loop_matrix_by_hand():
    M = np.array([[2.0, 1.0], [1.0, 1.0]])               # M^-1 = [[1, -1], [-1, 2]]
    A = closed_loop_matrix(M, [3.0, 4.0], np.array([[1.0, 0.0], [0.0, 2.0]]))
    want = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [-3, 4, -1, 2], [3, -8, 1, -4]], float)
    np.testing.assert_allclose(A, want, rtol=1e-15, atol=1e-15)
    # unit inertia, no damping: the paper's A_new of eq. (43), eigenvalues +-j sqrt(kp)
    lam = np.linalg.eigvals(closed_loop_matrix(np.eye(2), [4.0, 9.0], [0.0, 0.0]))
    np.testing.assert_allclose(sorted(lam.imag), [-3, -2, 2, 3], atol=1e-12)
    np.testing.assert_allclose(lam.real, 0.0, atol=1e-12)
    A = closed_loop_matrix(np.eye(2), [1.0, 1.0], [0.0, 0.0])
    assert not (np.signbit(A) & (A == 0.0)).any()        # no -0.0 (printed poles stay "0")


@pytest.mark.parametrize("q2", [0.0, 0.4, 2.0, math.pi])
def test_linearised_arm_by_hand(plant, q2):
    A, B = linearised_arm(plant, q2)
    A_h, B_h, M = _by_hand(plant, q2)
    np.testing.assert_allclose(A, A_h, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(B, B_h, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(input_matrix(M)[2:] @ M, np.eye(2), atol=1e-13)


def test_batched_equals_looped(plant, controllers):
    grid = np.array([0.0, 0.7, 2.9])
    A, B = linearised_arm(plant, grid)
    L = linear_loop(plant, controllers["smc"], grid)
    assert A.shape == (3, 4, 4) and B.shape == (3, 4, 2) and L.shape == (3, 4, 4)
    for i, q2 in enumerate(grid):
        a, b = linearised_arm(plant, q2)
        np.testing.assert_array_equal(A[i], a)
        np.testing.assert_array_equal(B[i], b)
        np.testing.assert_array_equal(L[i], linear_loop(plant, controllers["smc"], q2))


@pytest.mark.parametrize("name", ["proposed", "ctc", "smc", "pdsmc"])
def test_linear_loop_is_the_arm_closed_by_the_linear_region(plant, controllers, name):
    q2 = 0.9
    A, B = linearised_arm(plant, q2)
    kp, kd = controllers[name].stiffness(q2)
    np.testing.assert_allclose(linear_loop(plant, controllers[name], q2),
                               A - B @ np.hstack([kp, kd]), rtol=1e-12, atol=1e-9)


def test_linear_loop_of_the_proposed_law_has_the_modes_of_m(plant, controllers):
    """Kp, Kd multiples of I (V = 0): the modes are m z'' + kd z' + kp z = 0, m an eigenvalue of M."""
    arm = plant.frictionless()
    q2 = 0.4
    m = np.linalg.eigvalsh(arm.mass_matrix_q2(q2))
    kp, kd = 5505.0, 1100.0                         # Remark 3 inside the layer (SPEC)
    want = np.concatenate([np.roots([mi, kd, kp]) for mi in m])
    got = np.linalg.eigvals(linear_loop(arm, controllers["proposed"], q2))
    np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(want), rtol=1e-9)


@pytest.mark.parametrize("q2, T", [(0.0, 1e-3), (0.4, 1e-3), (2.0, 5e-3), (math.pi, 2e-4)])
def test_zoh_equals_python_control_c2d(plant, q2, T):
    A, B = linearised_arm(plant, q2)
    F, G = zoh(A, B, T)
    d = ct.c2d(ct.ss(A, B, np.eye(4), np.zeros((4, 2))), T, "zoh")
    np.testing.assert_allclose(F, d.A, rtol=1e-13, atol=1e-16)
    np.testing.assert_allclose(G, d.B, rtol=1e-13, atol=1e-18)


def test_zoh_of_the_frictionless_arm_is_the_double_integrator(plant):
    """F = [[I, T I], [0, I]], G = [T^2/2; T] M^-1 (by hand)."""
    arm, T, q2 = plant.frictionless(), 2e-3, 0.7
    F, G = zoh(*linearised_arm(arm, q2), T)
    Mi = np.linalg.inv(arm.mass_matrix_q2(q2))
    np.testing.assert_allclose(F, np.block([[np.eye(2), T * np.eye(2)],
                                            [np.zeros((2, 2)), np.eye(2)]]), atol=1e-15)
    np.testing.assert_allclose(G, np.vstack([T * T / 2 * Mi, T * Mi]), rtol=1e-12, atol=1e-18)


def test_zoh_of_a_scalar_lag():
    """x' = -a x + b u: F = e^{-aT}, G = b (1 - e^{-aT}) / a."""
    a, b, T = 3.0, 2.0, 0.1
    F, G = zoh([[-a]], [[b]], T)
    assert F[0, 0] == pytest.approx(math.exp(-a * T), rel=1e-14)
    assert G[0, 0] == pytest.approx(b * -math.expm1(-a * T) / a, rel=1e-13)


def test_zoh_batches_over_matrices_and_periods(plant):
    grid = np.array([0.0, 1.0, 2.5])
    T = np.array([1e-3, 2e-3, 4e-3])
    A, B = linearised_arm(plant, grid)
    F, G = zoh(A, B, T)
    F1, G1 = zoh(A, B, 1e-3)                      # one period for every matrix
    for i in range(3):
        f, g = zoh(A[i], B[i], T[i])
        np.testing.assert_array_equal(F[i], f)
        np.testing.assert_array_equal(G[i], g)
        np.testing.assert_array_equal(F1[i], zoh(A[i], B[i], 1e-3)[0])
    np.testing.assert_array_equal(G1[0], G[0])


@pytest.mark.parametrize("args, match", [
    (([[0.0, 1.0]], [[1.0]], 1e-3), r"A must have shape \(\.\.\., n, n\), got \(1, 2\)"),
    ((np.eye(2), np.ones((3, 1)), 1e-3), r"B must have shape \(\.\.\., 2, m\)"),
    ((np.eye(2), np.ones((2, 1)), 0.0), r"period must be positive and finite"),
    ((np.eye(2), np.ones((2, 1)), math.nan), r"period must be positive and finite"),
    (([[math.inf]], [[1.0]], 1e-3), r"A and B must be finite"),
])
def test_zoh_rejects_bad_input(args, match):
    with pytest.raises(InputError, match=match):
        zoh(*args)


@pytest.mark.parametrize("bad", ["5", [["1", "0"], ["0", "1"]], True, [[True, False], [False, True]],
                                 None], ids=["str", "str-items", "bool", "bools", "None"])
def test_linear_matrices_refuse_strings_and_bools(bad):
    A, B = np.eye(2), np.ones((2, 1))
    for args, name in (((bad, B, 1e-3), "A"), ((A, bad, 1e-3), "B"), ((A, B, bad), "period")):
        with pytest.raises(InputTypeError, match=mentions(name, "numbers", repr(bad))):
            zoh(*args)
    for args, name in (((bad, A, A), "M"), ((A, bad, A), "K"), ((A, A, bad), "D")):
        with pytest.raises(InputTypeError, match=mentions(name, "numbers", repr(bad))):
            closed_loop_matrix(*args)
    with pytest.raises(InputTypeError, match=mentions("M", "numbers", repr(bad))):
        input_matrix(bad)


@pytest.mark.parametrize("call, err, match", [
    (lambda p, c: closed_loop_matrix(np.eye(3), [1.0, 1.0], [1.0, 1.0]), InputError,
     r"M must have shape \(\.\.\., 2, 2\), got \(3, 3\)"),
    (lambda p, c: closed_loop_matrix(np.eye(2), [1.0, math.nan], [1.0, 1.0]), InputError,
     r"K must be finite"),
    (lambda p, c: input_matrix(np.ones(3)), InputError, r"M must have shape"),
    (lambda p, c: linearised_arm("arm", 0.0), InputTypeError, r"plant must be a Plant, got str"),
    (lambda p, c: linearised_arm(p, math.inf), InputError, r"q2 must be finite"),
    (lambda p, c: linear_loop(p, "pd", 0.0), InputTypeError,
     r"controller must be a Controller, got str"),
    (lambda p, c: linear_loop(3, c, 0.0), InputTypeError, r"plant must be a Plant, got int"),
])
def test_bad_input_is_refused(plant, controllers, call, err, match):
    with pytest.raises(err, match=match):
        call(plant, controllers["proposed"])


def test_viscous_friction_enters_the_damping(controllers):
    """linear_loop adds V to the law's damping: the trace of the velocity block drops by tr(M^-1 V)."""
    q2 = 1.0
    low, high = plant_with(v1=0.0, v2=0.0), plant_with(v1=2.0, v2=3.0)
    law = controllers["pdsmc"]
    d = np.trace(linear_loop(high, law, q2)[2:, 2:]) - np.trace(linear_loop(low, law, q2)[2:, 2:])
    Mi = np.linalg.inv(high.mass_matrix_q2(q2))
    assert d == pytest.approx(-np.trace(Mi @ np.diag([2.0, 3.0])), rel=1e-12)
