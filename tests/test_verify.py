"""Tests of ptsmc.verify: Hurwitz, Lyapunov (eq. 31-35), certificate and Schur checks."""

from __future__ import annotations

import numpy as np
import pytest

from ptsmc import verify

A_STABLE = np.array([[0.0, 1.0], [-2.0, -3.0]])  # poles -1, -2


def test_poles_control_and_numpy_agree():
    chk = verify.hurwitz_check(A_STABLE)
    assert chk.agree and chk.hurwitz
    np.testing.assert_allclose(np.sort(chk.poles_control.real), [-2.0, -1.0], atol=1e-12)
    np.testing.assert_allclose(np.sort(chk.poles_numpy.real), [-2.0, -1.0], atol=1e-12)
    assert chk.max_real == pytest.approx(-1.0)


@pytest.mark.parametrize("A, expected", [
    (A_STABLE, True),
    (np.array([[0.0, 1.0], [-4.0, 0.0]]), False),   # +-2j: marginal, not Hurwitz
    (np.array([[1.0, 0.0], [0.0, -1.0]]), False),
], ids=["stable", "marginal", "unstable"])
def test_is_hurwitz(A, expected):
    assert verify.is_hurwitz(A) is expected


def test_lyapunov_hand_computed():
    # A = -I: P A + A^T P = -2P = -Q  =>  P = Q / 2.
    Q = np.array([[2.0, 0.5], [0.5, 1.0]])
    P = verify.lyapunov_P(-np.eye(2), Q)
    np.testing.assert_allclose(P, Q / 2, atol=1e-12)


def test_lyapunov_residual_small(rng):
    A = rng.normal(size=(4, 4)) - 5 * np.eye(4)
    assert verify.is_hurwitz(A)
    P = verify.lyapunov_P(A)
    assert verify.lyapunov_residual(A, P) < 1e-10
    assert np.linalg.eigvalsh(P).min() > 0


def test_lyapunov_refuses_non_hurwitz():
    with pytest.raises(ValueError, match="A is not Hurwitz"):
        verify.lyapunov_P(np.array([[0.0, 1.0], [-4.0, 0.0]]))


def test_lyapunov_refuses_indefinite_q():
    with pytest.raises(ValueError, match="Q must be positive definite"):
        verify.lyapunov_P(A_STABLE, np.diag([1.0, -1.0]))


def test_gamma_bound_hand_computed():
    # eq. (35): lambda_min(Q) / (2 lambda_max(P)) = 1 / (2 * 4)
    assert verify.gamma_bound(np.diag([1.0, 4.0]), np.diag([1.0, 3.0])) == pytest.approx(0.125)


def test_gamma_bound_rejects_indefinite_p():
    with pytest.raises(ValueError, match="P must be positive definite"):
        verify.gamma_bound(np.diag([1.0, -4.0]), np.eye(2))


def test_check_certificate_hand_computed():
    # A = -I, P = I, gamma = 0.5: block [[-I, I], [I, -4I]] has eigenvalues (-5 +- sqrt(13))/2 < 0
    chk = verify.check_certificate(-np.eye(2), np.eye(2), 0.5)
    assert chk.ok
    assert chk.max_block_eig == pytest.approx((-5 + np.sqrt(13)) / 2)
    # eq. (49) here is (gamma^2 - 1) I: gamma = 1.5 breaks it
    assert not verify.check_certificate(-np.eye(2), np.eye(2), 1.5).ok


def test_check_certificate_rejects_non_definite_p():
    chk = verify.check_certificate(-np.eye(2), -np.eye(2), 0.1)
    assert not chk.ok and chk.P_eigs.min() < 0


@pytest.mark.parametrize("A, P, gamma, match", [
    (np.ones((2, 3)), np.eye(2), 1.0, "A must be a non-empty square matrix"),
    (np.eye(2), np.array([[1.0, 2.0], [0.0, 1.0]]), 1.0, "P must be symmetric"),
    (np.eye(2), np.eye(3), 1.0, r"P must have shape \(2, 2\)"),
    (np.array([[np.nan, 0.0], [0.0, 1.0]]), np.eye(2), 1.0, "A must be finite"),
    (np.eye(2), np.eye(2), 0.0, "gamma must be > 0"),
    (np.eye(2), np.eye(2), float("nan"), "gamma must be finite"),
], ids=["non-square", "non-symmetric", "wrong-size", "nan", "gamma0", "gamma-nan"])
def test_check_certificate_bad_input(A, P, gamma, match):
    with pytest.raises(ValueError, match=match):
        verify.check_certificate(A, P, gamma)


def test_schur_complement_demo_agrees(rng):
    for _ in range(50):
        R = rng.normal(size=(4, 4))
        S = -(R @ R.T) + rng.uniform(-1.0, 3.0) * np.eye(4)
        demo = verify.schur_complement_demo(S, 2)
        assert demo.agree
    neg = verify.schur_complement_demo(-np.eye(4) + 0.1 * np.ones((4, 4)), 2)
    assert neg.block_negative and neg.parts_negative and neg.parts_negative_d


def test_schur_complement_demo_bad_k():
    with pytest.raises(ValueError, match="k must be an integer with 0 < k < 4"):
        verify.schur_complement_demo(np.eye(4), 4)
