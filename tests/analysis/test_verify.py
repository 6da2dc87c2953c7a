"""Tests of ptsmc.verify: Hurwitz, Lyapunov (eq. 31-35), certificate, Schur and ||g||/||x|| checks."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from helpers import PAPER, mentions

from ptsmc.analysis.lmi import design as lmi_design
from ptsmc.analysis.lmi import paper as lmi_paper
from ptsmc.analysis.lmi import verify
from ptsmc.errors import InputError, InputTypeError
from ptsmc.simulation.result import SimulationResult
from ptsmc.simulation.rows import Row
from ptsmc.simulation.simulate import simulate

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
    with pytest.raises(InputError, match="A is not Hurwitz"):
        verify.lyapunov_P(np.array([[0.0, 1.0], [-4.0, 0.0]]))


def test_lyapunov_refuses_indefinite_q():
    with pytest.raises(InputError, match="Q must be positive definite"):
        verify.lyapunov_P(A_STABLE, np.diag([1.0, -1.0]))


def test_gamma_bound_hand_computed():
    # eq. (35): lambda_min(Q) / (2 lambda_max(P)) = 1 / (2 * 4)
    assert verify.gamma_bound(np.diag([1.0, 4.0]), np.diag([1.0, 3.0])) == pytest.approx(0.125)


def test_gamma_bound_rejects_indefinite_p():
    with pytest.raises(InputError, match="P must be positive definite"):
        verify.gamma_bound(np.diag([1.0, -4.0]), np.eye(2))


@pytest.mark.parametrize("a", [0.5, 2.0, 30.0])
def test_gamma_ceiling_is_exact_for_a_scaled_identity(a):
    # A = -a I: with P = p I eq. (49) reads -2 a p + gamma^2 p^2 + 1 < 0, feasible iff gamma < a
    A = -a * np.eye(3)
    assert verify.gamma_ceiling(A) == pytest.approx(a)
    assert verify.check_certificate(A, np.eye(3) / a, 0.999 * a).ok
    assert not verify.check_certificate(A, np.eye(3) / a, 1.001 * a).ok


def test_gamma_ceiling_of_a_non_hurwitz_matrix_is_zero():
    assert verify.gamma_ceiling(lmi_paper.anew((5.0, 5.0))) == 0.0
    with pytest.raises(InputError, match="A must be a non-empty square matrix"):
        verify.gamma_ceiling(np.ones((2, 3)))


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
    with pytest.raises(InputError, match=match):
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
    with pytest.raises(InputError, match="k must be an integer with 0 < k < 4"):
        verify.schur_complement_demo(np.eye(4), 4)


# ---- perturbation ratio ||g(x)|| / ||x|| along a trajectory, eq. (40)-(45) --------------------


def _hand_built_result(row, t, q, dq, ddq):
    """A SimulationResult whose recorded torque is the inverse dynamics of (q, q', q''), eq. (1)."""
    qd, dqd, ddqd = PAPER.reference(t)
    tau = row.plant.coupling_torque(q, dq, ddq)["tau"] - row.scenario.disturbance(t)
    return SimulationResult(rows=[row], t=t, x=np.concatenate([q, dq], axis=1)[None],
                            tau=tau[None], qd=qd, dqd=dqd, ddqd=ddqd, metrics=np.zeros((1, 8, 2)),
                            dt=float(t[1] - t[0]), transient=0.0, failed=np.zeros(1, bool))


@pytest.fixture
def linear_case(plant, controllers, scenarios, rng):
    """Random states, the perturbed plant, d(t) = 5 sin 3t, and x' = A(M(q)) x at every sample."""
    law = controllers["proposed"]
    row = Row(plant.perturbed(1.1, 1.1), law, scenarios["disturbance"])
    t = np.linspace(0.0, 2.0, 41)
    qd, dqd, ddqd = PAPER.reference(t)
    q, dq = qd + rng.uniform(-0.2, 0.2, (41, 2)), dqd + rng.uniform(-1.0, 1.0, (41, 2))
    x = np.concatenate([qd - q, dqd - dq], axis=1)
    A = lmi_design.closed_loop_A(row.plant.mass_matrix(q), law.kp, law.h, law.c, law.phi)
    dde = np.einsum("tij,tj->ti", A, x)[:, 2:]   # e'' of the linear loop
    return row, t, q, dq, ddqd - dde, x


def test_perturbation_ratio_vanishes_on_a_linear_trajectory(linear_case, controllers):
    row, t, q, dq, ddq, x = linear_case
    res = _hand_built_result(row, t, q, dq, ddq)
    np.testing.assert_allclose(res.ddq[0], ddq, rtol=1e-12, atol=1e-9)
    ratio = verify.perturbation_ratio(res, 0, controllers["proposed"])
    assert ratio.shape == (41,)
    # ||A x|| / ||x|| is of order 1e3 here: the residual is rounding
    assert np.all(ratio < 1e-8), ratio.max()


def test_perturbation_ratio_by_hand(linear_case, controllers):
    # add w = (3, -4) N m/kg to e'': g = (0, 0, 3, -4), ||g|| = 5 at every sample
    row, t, q, dq, ddq, x = linear_case
    qd, dqd, ddqd = PAPER.reference(t)
    q[7], dq[7], ddq[7], x[7] = qd[7], dqd[7], ddqd[7], 0.0     # x = 0 at sample 7
    res = _hand_built_result(row, t, q, dq, ddq - np.array([3.0, -4.0]))
    ratio = verify.perturbation_ratio(res, 0, controllers["proposed"])
    live = np.arange(41) != 7
    np.testing.assert_allclose(ratio[live], 5.0 / np.linalg.norm(x[live], axis=1), rtol=1e-9)
    assert ratio[7] == np.inf                    # g != 0 at x = 0: no gamma can bound it


def test_perturbation_ratio_uses_the_certificate_gains(linear_case, controllers):
    # the same trajectory measured against another A(M) (h = 80) is not linear any more
    row, t, q, dq, ddq, _ = linear_case
    res = _hand_built_result(row, t, q, dq, ddq)
    other = dataclasses.replace(controllers["proposed"], h=(80.0, 80.0))
    assert np.nanmin(verify.perturbation_ratio(res, 0, other)) > 1.0


def test_perturbation_ratio_bad_input(linear_case, controllers):
    row, t, q, dq, ddq, _ = linear_case
    res = _hand_built_result(row, t, q, dq, ddq)
    law = controllers["proposed"]
    with pytest.raises(InputError, match=r"row must be an integer in 0..0, got 1"):
        verify.perturbation_ratio(res, 1, law)
    with pytest.raises(InputError, match=r"row must be an integer in 0..0, got True"):
        verify.perturbation_ratio(res, True, law)
    with pytest.raises(InputTypeError, match=mentions("certificate", "kp, h, c, phi",
                                                      "ComputedTorqueController lacks h, c, phi")):
        verify.perturbation_ratio(res, 0, controllers["ctc"])
    empty = simulate(row, record_every=0)
    with pytest.raises(InputError, match="result has no recorded trajectories"):
        verify.perturbation_ratio(empty, 0, law)


# ---- H-infinity norm (Hamiltonian iteration) against hand derivations ------------------------


@pytest.mark.parametrize("k, d", [(4.0, 0.5), (25.0, 1.0), (100.0, 3.0)])
def test_hinf_norm_of_a_resonant_mode_by_hand(k, d):
    # G(s) = 1 / (s^2 + d s + k): for d^2 < 2k the peak is 1 / (d sqrt(k - d^2/4)) at
    # omega = sqrt(k - d^2/2) (maximise 1/|k - w^2 + j d w|)
    A = np.array([[0.0, 1.0], [-k, -d]])
    h = verify.hinf_norm(A, np.array([[0.0], [1.0]]), np.array([[1.0, 0.0]]))
    assert h.norm == pytest.approx(1.0 / (d * np.sqrt(k - d**2 / 4)), rel=1e-8)
    assert h.omega == pytest.approx(np.sqrt(k - d**2 / 2), rel=1e-3)


def test_hinf_norm_peak_at_dc_for_an_overdamped_mode():
    A = np.array([[0.0, 1.0], [-1.0, -10.0]])
    h = verify.hinf_norm(A, np.array([[0.0], [1.0]]), np.array([[1.0, 0.0]]))
    assert h.norm == pytest.approx(1.0, rel=1e-9) and h.omega == 0.0
    assert verify.gamma_ceiling_dc(A, np.array([[0.0], [1.0]]), np.array([[1.0, 0.0]])) == \
        pytest.approx(1.0)


def test_hinf_norm_refuses_bad_input():
    with pytest.raises(InputError, match="A is not Hurwitz"):
        verify.hinf_norm(lmi_paper.anew((5.0, 5.0)))
    with pytest.raises(InputError, match=r"B must have shape \(2, m\)"):
        verify.hinf_norm(-np.eye(2), np.ones((3, 1)))
    with pytest.raises(InputError, match=r"W must have shape \(p, 2\)"):
        verify.hinf_norm(-np.eye(2), None, np.ones((1, 3)))


def test_schur_block_with_a_channel_by_hand():
    # A = -I (2x2), P = I, B = [0; 1], gamma = 1: [[-I, PB], [B^T P, -1]] has eigenvalues
    # -1 (the first state) and those of [[-1, 1], [1, -1]]: 0 and -2, so not negative definite
    B = np.array([[0.0], [1.0]])
    S = verify.schur_block(-np.eye(2), np.eye(2), 1.0, B=B)
    np.testing.assert_allclose(np.linalg.eigvalsh(S), [-2.0, -1.0, 0.0], atol=1e-12)
    assert not verify.check_certificate(-np.eye(2), np.eye(2), 1.0, B=B).ok
    assert verify.check_certificate(-np.eye(2), np.eye(2), 0.9, B=B).ok


def test_ultimate_bound_bad_input(linear_case, controllers):
    row, t, q, dq, ddq, _ = linear_case
    res = _hand_built_result(row, t, q, dq, ddq)
    with pytest.raises(InputTypeError, match=mentions("certificate", "attribute P")):
        verify.ultimate_bound(res, 0, controllers["proposed"])


def test_ultimate_bound_integrates_the_comparison_lemma_by_hand(linear_case, controllers):
    # |g| = 5 at every sample (g = (0, 0, 3, -4) added to the linear loop), P = I, W = I,
    # gamma = 2: V' = -V + 25/4 has V(t) = e^-t V(0) + 25/4 (1 - e^-t) exactly (alpha = 1,
    # beta = 1/4), |x| <= sqrt(V), and the ultimate bound is 5 / gamma = 2.5
    from types import SimpleNamespace as NS

    row, t, q, dq, ddq, x = linear_case
    res = _hand_built_result(row, t, q, dq, ddq - np.array([3.0, -4.0]))
    law = controllers["proposed"]
    Ms = row.plant.mass_matrix(q)
    cert = NS(kp=law.kp, h=law.h, c=law.c, phi=law.phi, P=np.eye(4), gamma=2.0,
              B=np.vstack([np.zeros((2, 2)), np.eye(2)]), W=np.eye(4),
              M_vertices=np.stack([Ms.min(axis=0), Ms.max(axis=0)]))
    u = verify.ultimate_bound(res, 0, cert, t_late=1.0)
    np.testing.assert_allclose(u.g_norm, 5.0, rtol=1e-9)
    V = np.exp(-t) * (x[0] @ x[0]) + 25.0 / 4.0 * (1.0 - np.exp(-t))
    np.testing.assert_allclose(u.bound, np.sqrt(V), rtol=1e-9)
    assert u.steady == pytest.approx(2.5, rel=1e-9) and u.decay_rate == pytest.approx(1.0)
    assert u.s_bound == pytest.approx(np.sqrt(1 + max(law.c) ** 2) * 2.5) and u.in_box
