"""Tests of ptsmc.lmi: the paper's LMI (eq. 57-65), its audit, and the boundary-layer design."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import PAPER, mentions

from ptsmc.analysis.lmi import design as lmi_design
from ptsmc.analysis.lmi import paper as lmi_paper
from ptsmc.analysis.lmi import verify
from ptsmc.analysis.lmi.verify import check_certificate, is_hurwitz
from ptsmc.errors import InputError, InputTypeError
from ptsmc.problem.plant import InertiaBounds

LAW = PAPER.controllers["proposed"]
G4 = (LAW.kp, LAW.h, LAW.c, LAW.phi)          # the Remark 3 gains, from the packaged data

# ---- the paper's problem ---------------------------------------------------------------------

@pytest.mark.parametrize("kp", [(5.0, 5.0), (0.5, 2.0), (100.0, 100.0)], ids=["paper", "small", "big"])
def test_structured_paper_lmi_is_infeasible(kp):
    res = lmi_paper.paper_lmi(kp_structure=True, kp=kp)
    assert res.problem_status == "infeasible"
    assert not res.feasible and res.P is None and res.beta is None and res.gamma is None
    assert "infeasible" in res.reason
    with pytest.raises(lmi_paper.LMIInfeasible, match="has no certificate: cvxopt") as info:
        res.design()
    assert info.value.status["problemStatus"] == "infeasible"


def test_free_x_relaxation_is_not_a_p_controller():
    eps = 1e-6
    res = lmi_paper.paper_lmi_free_X(eps=eps)
    assert res.feasible
    assert res.beta == pytest.approx(eps, rel=1e-2)          # driven to its floor
    assert res.gamma == pytest.approx(1 / np.sqrt(res.beta))
    assert res.proportional is False
    assert np.abs(res.K[:2, :2]).max() > 1e3                  # K11 block: no torque can do this
    assert np.abs(res.K).max() > 1e4
    with pytest.raises(lmi_paper.LMIInfeasible, match="not a P controller"):
        res.design()


@pytest.mark.parametrize("eps, match", [(0.0, "eps must be > 0"), (-1.0, "eps must be > 0"),
                                        (float("nan"), "eps must be finite")])
def test_paper_lmi_bad_eps(eps, match):
    with pytest.raises(InputError, match=match):
        lmi_paper.paper_lmi(eps=eps)


def test_paper_lmi_bad_solver():
    with pytest.raises(InputError, match="solver must be one of"):
        lmi_paper.paper_lmi(solver="matlab")


def test_paper_lmi_bad_kp():
    with pytest.raises(InputError, match=r"kp\[1\] must be >= 0, got -1.0"):
        lmi_paper.paper_lmi(kp=(5.0, -1.0))


def test_paper_lmi_accepts_kp_zero_like_gains_toml():
    # gains.toml allows kp = 0 for the proposed law, so the audit must too: A_new then has a
    # double eigenvalue 0 (not Hurwitz), and the structured LMI has no certificate
    np.testing.assert_array_equal(lmi_paper.anew_eigenvalues(0.0), np.zeros(4))
    res = lmi_paper.paper_lmi(kp=(0.0, 0.0))
    assert not res.feasible


def test_solver_failure_becomes_status(monkeypatch):
    import picos

    def boom(self, **kwargs):
        raise ArithmeticError(21)

    monkeypatch.setattr(picos.Problem, "solve", boom)
    res = lmi_paper.paper_lmi(kp=LAW.kp)
    assert res.claimed_status == "solver error" and "ArithmeticError" in res.reason
    with pytest.raises(lmi_paper.LMIInfeasible, match="ArithmeticError"):
        lmi_design.certify_boundary_layer(*G4, PAPER.plant.inertia_bounds())


# ---- proof check -----------------------------------------------------------------------------

@pytest.mark.parametrize("kp", [0.01, 1.0, 5.0, 37.0, 1e4])
def test_anew_eigenvalues_are_imaginary(kp):
    ev = lmi_paper.anew_eigenvalues((kp, 2 * kp))
    np.testing.assert_allclose(ev.real, 0.0, atol=1e-9 * np.sqrt(kp))
    np.testing.assert_allclose(np.sort(np.abs(ev.imag)),
                               np.sqrt([kp, kp, 2 * kp, 2 * kp]), rtol=1e-10)
    assert not is_hurwitz(lmi_paper.anew((kp, 2 * kp)))


def test_eq49_fails_on_eigenvectors_for_any_p(rng):
    for kp in np.geomspace(0.1, 1e3, 9):
        R = rng.normal(size=(4, 4))
        P = R @ R.T + 0.1 * np.eye(4)
        gamma = rng.uniform(0.01, 10.0)
        vals = lmi_paper.eq49_on_eigenvectors(P, (kp, kp * 1.5), gamma)
        np.testing.assert_allclose(vals[:, 0], vals[:, 1], rtol=1e-8)
        assert np.all(vals[:, 1] > 1.0)                   # |v|^2 = 1 plus a positive term
        assert not check_certificate(lmi_paper.anew((kp, 1.5 * kp)), P, gamma).ok


# ---- the dual (Farkas) certificate, checked without the solver --------------------------------

@pytest.mark.parametrize("kp", [(5.0, 5.0), (0.5, 2.0), (1e3, 3.0)])
def test_dual_certificate_proves_infeasibility(kp):
    A = lmi_paper.anew(kp)
    d = lmi_paper.infeasibility_certificate(A)
    chk = lmi_paper.check_infeasibility_certificate(A, d)
    assert chk.valid and chk.objective == pytest.approx(1.0) and chk.residual < 1e-12
    assert abs(d.eigenvalue.real) < 1e-9 and np.allclose(d.W, 0.0, atol=1e-12)  # Re lambda = 0


def test_dual_certificate_for_a_non_diagonal_kp():
    # Kp not diagonal: eigenvalues leave the imaginary axis, but trace A_new = 0 keeps one with
    # Re >= 0, so the certificate needs the dual W of P > 0 (W = 2 Re(lambda) Re(v v*) != 0)
    Kp = np.array([[5.0, 3.0], [-2.0, 1.0]])
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Kp, np.zeros((2, 2))]])
    ev = np.linalg.eigvals(A)
    assert np.trace(A) == 0 and ev.real.max() > 0.1          # not +-j sqrt(kp) any more
    d = lmi_paper.infeasibility_certificate(A)
    assert np.linalg.eigvalsh(d.W).max() > 0.1
    assert lmi_paper.check_infeasibility_certificate(A, d).valid


def test_forged_dual_certificates_fail():
    A = lmi_paper.anew((5.0, 5.0))
    d = lmi_paper.infeasibility_certificate(A)
    bad_sign = lmi_paper.DualCertificate(-d.Z, d.W, 0.0, d.eigenvalue)
    assert not lmi_paper.check_infeasibility_certificate(A, bad_sign).valid
    # the certificate of A_new applied to a damped (Hurwitz) A: the identities fail
    damped = A.copy()
    damped[2:, 2:] = -np.eye(2)
    assert not lmi_paper.check_infeasibility_certificate(damped, d).valid
    with pytest.raises(InputError, match="A is Hurwitz"):
        lmi_paper.infeasibility_certificate(damped)


def _farkas_check(A, Z, W, u, tol):
    """The theorem of alternatives for F(P, beta) = F0 + F_P(P) + beta F_b < 0, P > 0, beta > 0,
    written here from its definition (notebook 04, section 3, step 4), numpy only."""
    A, Z, W = (np.asarray(x, float) for x in (A, Z, W))
    n = A.shape[0]
    ok = np.linalg.eigvalsh(Z).min() >= -tol and np.linalg.eigvalsh(W).min() >= -tol and u >= -tol
    for i in range(n):
        for j in range(i, n):
            E = np.zeros((n, n))
            E[i, j] = E[j, i] = 1.0
            FP = np.block([[E @ A + A.T @ E, E], [E, np.zeros((n, n))]])
            ok &= abs(np.sum(Z * FP) - np.sum(W * E)) <= tol
    ok &= abs(-np.trace(Z[n:, n:]) - u) <= tol          # <Z, F_b>, F_b = diag(0, -I)
    return bool(ok and np.trace(Z[:n, :n]) > tol)        # <Z, F0>, F0 = diag(I, 0)


def test_the_json_farkas_certificate_rechecks_from_the_json_alone(rng):
    import json

    from ptsmc.audit.lmi_report import lmi_summary

    out = json.loads(json.dumps(lmi_summary(LAW, PAPER.plant)))      # what --json prints
    p = out["paper"]
    assert p["status"] == "infeasible" and p["problem_status"] == "infeasible"
    cert = p["infeasibility_proof"]["certificate"]
    A, Z, W = (np.asarray(cert[k], float) for k in ("A", "Z", "W"))
    u = float(cert["u"])
    # the LMI's data: A is A_new = [[0, I], [-Kp, 0]] of the law's kp
    np.testing.assert_array_equal(A, np.block([[np.zeros((2, 2)), np.eye(2)],
                                               [-np.diag(LAW.kp), np.zeros((2, 2))]]))
    assert _farkas_check(A, Z, W, u, 1e-12)
    # what it proves: <Z, F(P, beta)> = <Z, F0> + <W, P> + u beta > 0 for every P > 0, beta > 0,
    # so no F(P, beta) is negative definite (Z >= 0, Z != 0)
    for _ in range(20):
        R = rng.normal(size=(4, 4))
        P = R @ R.T + 1e-3 * np.eye(4)
        beta = rng.uniform(1e-6, 10.0)
        F = np.block([[P @ A + A.T @ P + np.eye(4), P], [P, -beta * np.eye(4)]])
        assert np.sum(Z * F) == pytest.approx(np.trace(Z[:4, :4]) + np.sum(W * P) + u * beta)
        assert np.sum(Z * F) > 0 and np.linalg.eigvalsh(F).max() > 0
    # cvxopt's own Farkas ray, rechecked by the same hand-written code at the solver's accuracy
    res = lmi_paper.paper_lmi(kp=LAW.kp)
    d = res.solver_dual
    assert _farkas_check(A, d.Z, d.W, d.u, 1e-6)
    assert p["infeasibility_proof"]["solver_dual"]["valid"] is True


def test_the_closed_form_certificate_by_hand():
    # kp = (5, 7): the smaller gain's eigenvector v = (e1, j sqrt(5) e1) / sqrt(6):
    # Re(v v*) = diag(1, 0, 5, 0) / 6, W = 0 (Re lambda = 0), u = 0
    d = lmi_paper.diagonal_kp_certificate((5.0, 7.0))
    want = np.zeros((8, 8))
    want[0, 0], want[2, 2] = 1 / 6, 5 / 6
    np.testing.assert_allclose(d.Z, want, rtol=1e-15)
    assert np.all(d.W == 0) and d.u == 0 and d.eigenvalue == pytest.approx(1j * np.sqrt(5))
    assert _farkas_check(lmi_paper.anew((5.0, 7.0)), d.Z, d.W, d.u, 1e-12)
    assert not _farkas_check(lmi_paper.anew((7.0, 5.0)), d.Z, d.W, d.u, 1e-9)   # other joint


def test_solver_dual_is_refused_when_it_is_wrong():
    res = lmi_paper.paper_lmi(kp=(5.0, 5.0))
    d = res.solver_dual
    assert d is not None
    damped = lmi_paper.anew((5.0, 5.0))
    damped[2:, 2:] = -np.eye(2)
    assert not lmi_paper.check_infeasibility_certificate(damped, d, tol=1e-6).valid


# ---- the boundary-layer certificate, acceleration channel B = [0; I] -------------------------

# by hand, eq. (8) inside the layer (5505 N m/rad and 1100 N m s/rad for Remark 3)
KT, KD = LAW.kp[0] + LAW.h[0] * LAW.c[0] / LAW.phi, LAW.h[0] / LAW.phi
B_ACC = np.vstack([np.zeros((2, 2)), np.eye(2)])


def _loop(M):
    """A(M) for the Remark 3 gains, written out here (not lmi_design.closed_loop_A)."""
    Mi = np.linalg.inv(M)
    return np.block([[np.zeros((2, 2)), np.eye(2)], [-KT * Mi, -KD * Mi]])


def _sweep_hinf(A, B, W=None):
    """sup_w sigma_max(W (jw - A)^-1 B) by a dense log sweep refined around its peak (numpy)."""
    W = np.eye(4) if W is None else W
    w = np.concatenate([[0.0], np.geomspace(1e-2, 1e5, 3000)])
    s = np.array([np.linalg.norm(W @ np.linalg.solve(1j * x * np.eye(4) - A, B), 2) for x in w])
    k = int(np.argmax(s))
    fine = np.linspace(w[max(k - 1, 0)], w[min(k + 1, w.size - 1)], 2001)
    return max(s.max(), max(np.linalg.norm(W @ np.linalg.solve(1j * x * np.eye(4) - A, B), 2)
                            for x in fine))


def _box_samples(bounds, rng, n):
    lo = np.array([bounds.m11[0], bounds.m12[0], bounds.m22[0]])
    hi = np.array([bounds.m11[1], bounds.m12[1], bounds.m22[1]])
    for a, m, d in rng.uniform(lo, hi, (n, 3)):
        yield np.array([[a, m], [m, d]])


@pytest.fixture(scope="module")
def certificate(plant):
    """The Remark 3 gains (kp 5, h 55, c 5, phi 0.05) certified over the Table 2 inertia box."""
    return lmi_design.certify_boundary_layer(*G4,
                                             plant.inertia_bounds())


def test_boundary_layer_matrices_hand_computed():
    Abar, Kt, Kd = lmi_design.boundary_layer_matrices(*G4)
    np.testing.assert_allclose(np.diag(Kt), [KT, KT])
    np.testing.assert_allclose(np.diag(Kd), [KD, KD])
    np.testing.assert_allclose(Abar[2:, :2], -Kt)


def test_inertia_vertices_table2(plant):
    V = lmi_design.inertia_vertices(plant.inertia_bounds())
    assert V.shape == (4, 2, 2)              # m22 = 1 exactly: 2 x 2 x 1 vertices
    assert {(m[0, 0], m[0, 1]) for m in V} == {(10.0, 0.0), (10.0, 2.0), (14.0, 0.0), (14.0, 2.0)}


def test_inertia_vertices_reject_singular_box():
    b = InertiaBounds(m11=(1.0, 2.0), m12=(0.0, 2.0), m22=(1.0, 1.0), q2_range=(0.0, 1.0))
    with pytest.raises(InputError, match="not positive definite"):
        lmi_design.inertia_vertices(b)


def test_channel_is_the_acceleration_rows(certificate):
    np.testing.assert_array_equal(certificate.B, B_ACC)
    np.testing.assert_array_equal(lmi_design.channel_matrix("full"), np.eye(4))
    assert certificate.channel == "acceleration" and certificate.G.shape == (10, 4)


def test_certificate_holds_inside_the_whole_box(certificate, plant, rng):
    # own numpy code at random points of the Assumption 1 box (interior, not only the M(q2) edge):
    # the Schur block with g in units of gamma, and the H-inf norm of the perturbed loop
    cert = certificate
    assert np.linalg.eigvalsh(cert.P).min() > 0
    for M in _box_samples(plant.inertia_bounds(), rng, 60):
        A = _loop(M)
        S = np.block([[cert.P @ A + A.T @ cert.P + np.eye(4), cert.gamma * cert.P @ B_ACC],
                      [cert.gamma * B_ACC.T @ cert.P, -np.eye(2)]])
        assert np.linalg.eigvalsh(S).max() < 0
    for M in _box_samples(plant.inertia_bounds(), rng, 6):
        assert _sweep_hinf(_loop(M), B_ACC) < 1.0 / cert.gamma


def test_certificate_holds_in_a_box_with_varying_m22(rng):
    # a synthetic 3-D box (8 vertices): the interior is certified too
    b = InertiaBounds(m11=(8.0, 12.0), m12=(-1.0, 1.5), m22=(0.7, 1.4), q2_range=(0.0, 1.0))
    cert = lmi_design.certify_boundary_layer(*G4, b)
    assert cert.M_vertices.shape == (8, 2, 2)
    for M in _box_samples(b, rng, 60):
        A = _loop(M)
        S = np.block([[cert.P @ A + A.T @ cert.P + np.eye(4), cert.gamma * cert.P @ B_ACC],
                      [cert.gamma * B_ACC.T @ cert.P, -np.eye(2)]])
        assert np.linalg.eigvalsh(S).max() < 0


def test_ceiling_closed_form_equals_two_numerical_norms(plant):
    # closed form per inertia mode (lmi_design.channel_ceiling) = Hamiltonian H-inf (verify) =
    # a frequency sweep written here, at the vertex with the largest inertia
    b = plant.inertia_bounds()
    cf = lmi_design.channel_ceiling(*G4, b)
    M = np.array([[14.0, 2.0], [2.0, 1.0]])
    assert cf["lambda_max"] == pytest.approx(np.linalg.eigvalsh(M).max())
    assert cf["gamma"] == pytest.approx(1 / verify.hinf_norm(_loop(M), B_ACC).norm, rel=1e-9)
    assert cf["gamma"] == pytest.approx(1 / _sweep_hinf(_loop(M), B_ACC), rel=1e-6)
    assert cf["gamma_dc"] == pytest.approx(KT / cf["lambda_max"])       # s = 0: kt / lambda_max
    assert cf["gamma_dc"] == pytest.approx(verify.gamma_ceiling_dc(_loop(M), B_ACC))
    assert 19.0 < cf["omega"] < 20.0 and cf["gamma"] < cf["gamma_dc"] / 4   # the peak is not at DC
    # in a mode the peak is about kd / lambda (the damping), not kt / lambda
    assert cf["gamma"] == pytest.approx(KD / cf["lambda_max"], rel=1e-2)


def test_weighting_moves_gamma(plant):
    b = plant.inertia_bounds()
    pos = lmi_design.channel_ceiling(*G4, b, weight=(1.0, 0.0))
    assert pos["omega"] == 0.0 and pos["gamma"] == pytest.approx(pos["gamma_dc"])
    vel = lmi_design.channel_ceiling(*G4, b, weight=(0.0, 1.0))
    M = np.array([[14.0, 2.0], [2.0, 1.0]])
    W = np.diag([0.0, 0.0, 1.0, 1.0])
    assert vel["gamma"] == pytest.approx(1 / _sweep_hinf(_loop(M), B_ACC, W), rel=1e-6)
    cert = lmi_design.certify_boundary_layer(*G4, b, weight=(1.0, 0.0))
    assert cert.gamma < cert.ceiling == pytest.approx(pos["gamma"], rel=1e-9)
    assert cert.gamma > 3 * lmi_design.certify_boundary_layer(
        *G4, b).gamma              # position-only: a far larger gamma


def test_single_inertia_sdp_meets_the_bounded_real_lemma(plant):
    # for one M the LMI is exact: its optimum is 1/||(sI - A)^-1 B||_inf (frequency sweep here)
    M = plant.mass_matrix([0.0, 0.0])
    b = InertiaBounds((M[0, 0],) * 2, (M[0, 1],) * 2, (M[1, 1],) * 2, (0.0, 0.0))
    cert = lmi_design.certify_boundary_layer(*G4, b)
    assert cert.gamma_opt == pytest.approx(1 / _sweep_hinf(_loop(M), B_ACC), rel=2e-3)
    assert cert.gamma < cert.gamma_opt <= cert.ceiling * (1 + 1e-6)


def test_full_channel_contrast_is_below_one(plant):
    # B = I asks the loop to reject a perturbation of the kinematic row e' = e': gamma < 1 for any
    # gains, c'/sqrt(1 + c'^2) with c' = c + kp phi/h (hand derivation at s = 0)
    b = plant.inertia_bounds()
    for kp in (0.0, 50.0, 5000.0):
        cp = LAW.c[0] + kp * LAW.phi / LAW.h[0]
        A = _loop(np.array([[14.0, 2.0], [2.0, 1.0]]))
        A[2:, :2] *= (kp + LAW.h[0] * LAW.c[0] / LAW.phi) / KT
        assert 1 / _sweep_hinf(A, np.eye(4)) <= cp / np.sqrt(1 + cp**2) * (1 + 1e-9) < 1
    full = lmi_design.certify_boundary_layer(*G4, b, channel="full")
    assert full.gamma < 1 and full.B.shape == (4, 4)


def test_certificate_fails_for_perturbed_p(certificate):
    cert = certificate
    bad = cert.P + 50.0 * np.diag([1.0, 0.0, 0.0, 0.0])
    assert not check_certificate(cert.A, bad, cert.gamma, B=B_ACC).ok
    assert not check_certificate(cert.A, -cert.P, cert.gamma, B=B_ACC).ok
    assert not check_certificate(cert.A, cert.P, 1.01 * cert.ceiling, B=B_ACC).ok


def test_perturbed_plant_box_is_also_certified(plant):
    b = plant.perturbed(1.1, 1.1).inertia_bounds()
    cert = lmi_design.certify_boundary_layer(*G4, b)
    lam = max(np.linalg.eigvalsh(M).max() for M in cert.M_vertices)
    assert cert.gamma < cert.ceiling <= KD / lam                   # heavier arm: smaller gamma


@pytest.mark.parametrize("kw, match", [
    ({"phi": 0.0}, "phi must be > 0"), ({"h": (55.0, -1.0)}, r"h\[1\] must be >= 0"),
    ({"backoff": 0.0}, "backoff must be > 0"), ({"eps": -1.0}, "eps must be > 0"),
    ({"bounds": "box"}, "bounds must be an InertiaBounds"),
    ({"channel": "torque"}, "channel must be one of acceleration, full"),
    ({"weight": (0.0, 0.0)}, "weight must have a component > 0"),
    ({"weight": (-1.0, 1.0)}, r"weight\[0\] must be >= 0"),
])
def test_certify_bad_input(kw, match, plant):
    args = {"kp": LAW.kp, "h": LAW.h, "c": LAW.c, "phi": LAW.phi,
            "bounds": plant.inertia_bounds()} | kw
    with pytest.raises(InputError, match=match):
        lmi_design.certify_boundary_layer(**args)


def test_channel_ceiling_refuses_unequal_gains(plant):
    with pytest.raises(InputError, match="equal gains on both joints"):
        lmi_design.channel_ceiling((LAW.kp[0], LAW.kp[0] + 1), LAW.h, LAW.c, LAW.phi,
                                   plant.inertia_bounds())


@pytest.fixture(scope="module")
def design(plant):
    """The design over a small kp grid (given out of order), keeping the paper's kp."""
    return lmi_design.design_boundary_layer(LAW.h, LAW.c, LAW.phi, plant.inertia_bounds(),
                                            kp_grid=(50.0, 0.0), keep=LAW.kp[0])


def test_design_gamma_is_flat_in_kp(design):
    # acceleration channel: gamma is set by h/phi and the largest inertia. An independent H-inf
    # (a frequency sweep written here) at the heaviest vertex moves by < 1e-4 between kp = 0,
    # 5 and 50, and the SDP optimum sits just below the ceiling at every kp
    M = np.array([[14.0, 2.0], [2.0, 1.0]])
    sweep = []
    for k in design.kp_grid:
        kt = k + LAW.h[0] * LAW.c[0] / LAW.phi
        Mi = np.linalg.inv(M)
        sweep.append(1 / _sweep_hinf(np.block([[np.zeros((2, 2)), np.eye(2)],
                                               [-kt * Mi, -KD * Mi]]), B_ACC))
    assert np.ptp(sweep) < 1e-4 * max(sweep)
    np.testing.assert_allclose(design.gamma_ceiling, sweep, rtol=1e-6)
    assert np.all(design.gamma_opt <= design.gamma_ceiling * (1 + 1e-6))
    assert np.all(design.gamma_opt >= 0.97 * design.gamma_ceiling)


def test_the_lmi_does_not_determine_kp_so_the_design_keeps_the_paper_s(design, plant, rng):
    assert sorted(design.kp_grid) == [0.0, LAW.kp[0], 50.0]        # keep added to the grid
    assert design.equal.all() and design.kept and design.kp == LAW.kp[0]
    # the kept certificate, re-checked with own code (stiffness kp + h c / phi)
    cert = design.certificate
    for M in _box_samples(plant.inertia_bounds(), rng, 30):
        A = _loop(M)
        S = np.block([[cert.P @ A + A.T @ cert.P + np.eye(4), cert.gamma * cert.P @ B_ACC],
                      [cert.gamma * B_ACC.T @ cert.P, -np.eye(2)]])
        assert np.linalg.eigvalsh(S).max() < 0


def test_a_certificate_that_prefers_a_kp_is_followed(plant):
    # contrast channel B = I, where gamma rises with kp: by hand at s = 0 the ceiling is below
    # c'/sqrt(1 + c'^2), c' = c + kp phi / h, which grows with kp; with no tolerance the design
    # leaves keep = 0 for the grid's largest gamma
    d = lmi_design.design_boundary_layer(LAW.h, LAW.c, LAW.phi, plant.inertia_bounds(),
                                         kp_grid=(0.0, 50.0), gamma_rtol=0.0, channel="full",
                                         keep=0.0)
    assert d.gamma_opt[1] > d.gamma_opt[0]
    assert d.equal.tolist() == [False, True] and d.kp == 50.0 and not d.kept


@pytest.mark.parametrize("rtol, match", [(1.0, "gamma_rtol must be < 1"),
                                         (-0.1, "gamma_rtol must be >= 0"),
                                         (float("nan"), "gamma_rtol must be finite")])
def test_design_bad_tolerance(rtol, match, plant):
    with pytest.raises(InputError, match=match):
        lmi_design.design_boundary_layer(LAW.h, LAW.c, LAW.phi, plant.inertia_bounds(),
                                         kp_grid=(5.0,), gamma_rtol=rtol, keep=5.0)


def test_design_bad_grid(plant):
    with pytest.raises(InputError, match="kp_grid must be a non-empty sequence"):
        lmi_design.design_boundary_layer(LAW.h, LAW.c, LAW.phi, plant.inertia_bounds(), kp_grid=(),
                                         keep=5.0)
    with pytest.raises(InputError, match="keep must be >= 0"):
        lmi_design.design_boundary_layer(LAW.h, LAW.c, LAW.phi, plant.inertia_bounds(),
                                         kp_grid=(1.0,), keep=-1.0)
    for grid in (("5",), (True,), "5"):   # strings and bools are not read as numbers
        with pytest.raises(InputTypeError, match=mentions("kp_grid", "numbers")):
            lmi_design.design_boundary_layer(LAW.h, LAW.c, LAW.phi, plant.inertia_bounds(),
                                             kp_grid=grid, keep=5.0)


def test_json_summary_shape():
    from ptsmc.audit.lmi_report import lmi_summary
    out = lmi_summary(LAW, PAPER.plant)
    assert set(out) == {"paper", "paper_free_X", "design"}
    assert out["paper"]["status"] == "infeasible" and out["paper"]["beta"] is None
    assert out["paper"]["infeasibility_proof"]["certificate"]["check"]["valid"] is True
    d = out["design"]
    assert d["channel"] == "acceleration" and np.array(d["B"]).tolist() == B_ACC.tolist()
    assert np.array(d["A"]).shape == (4, 4) and np.array(d["P"]).shape == (4, 4)
    assert np.array(d["A_vertices"]).shape == (4, 4, 4) and np.array(d["M_vertices"]).shape == (4, 2, 2)
    assert d["hurwitz"] is True and d["lmi_max_eig"] < 0
    # re-check the JSON numbers with numpy at every vertex, rebuilding A(M) from M_vertices
    P, g = np.array(d["P"]), d["gamma"]
    for M, A in zip(np.array(d["M_vertices"]), np.array(d["A_vertices"]), strict=True):
        np.testing.assert_allclose(A, _loop(M), rtol=1e-12)
        S = np.block([[P @ A + A.T @ P + np.eye(4), g * P @ B_ACC], [g * B_ACC.T @ P, -np.eye(2)]])
        assert np.linalg.eigvalsh(S).max() < 0
    for A, ceil in zip(np.array(d["A_vertices"]), d["vertex_ceilings"], strict=True):
        assert ceil == pytest.approx(1 / _sweep_hinf(A, B_ACC), rel=1e-6)
    assert g < d["ceiling"] == min(d["vertex_ceilings"])


def test_the_measured_perturbation_is_the_physics(plant, controllers, scenarios, certificate):
    """g of the certificate along a real run equals M^-1 (M qd'' + N + F - d) inside the layer,
    eq. (1) written out here for Table 2 (not the package's plant functions), and it does not
    vanish at x = 0."""
    from ptsmc.simulation.rows import make_rows
    from ptsmc.simulation.simulate import simulate

    res = simulate(make_rows([controllers["proposed"]], [scenarios["disturbance"]], plant),
                   duration=1.0, dt=1e-3, seed=0)
    u = verify.ultimate_bound(res, 0, certificate, t_late=0.5)
    q1, q2 = res.q[0].T
    w1, w2 = res.dq[0].T
    m1, m2, l1, l2, v, pc = 10.0, 1.0, 1.0, 1.0, 0.1, 0.1            # Table 2
    a = m2 * l1 * l2
    M = np.empty((res.t.size, 2, 2))
    M[:, 0, 0] = (m1 + m2) * l1**2 + m2 * l2**2 + 2 * a * np.cos(q2)
    M[:, 0, 1] = M[:, 1, 0] = m2 * l2**2 + a * np.cos(q2)
    M[:, 1, 1] = m2 * l2**2
    N = np.stack([-a * (2 * w1 * w2 + w2**2) * np.sin(q2), a * w1**2 * np.sin(q2)], -1)
    F = v * res.dq[0] + pc * np.sign(res.dq[0])
    d = 5.0 * np.sin(3.0 * res.t)[:, None] * np.ones(2)               # scenario 3
    w = np.einsum("tij,tj->ti", M, res.ddqd) + N + F - d
    g = np.linalg.solve(M, w[..., None])[..., 0]
    # inside the layer (|s_i| <= phi, both joints) the law is the PD of A(M) and g is exactly
    # M^-1 w; outside it the saturation is part of g (the reaching phase, the first 14 ms)
    s_ = res.de[0] + np.asarray(LAW.c) * res.e[0]
    inside = np.all(np.abs(s_) <= LAW.phi, axis=1)
    assert inside.mean() > 0.98 and not inside[0]
    np.testing.assert_allclose(u.g_norm[inside], np.linalg.norm(g[inside], axis=1), rtol=1e-6,
                               atol=1e-9)
    assert u.g_outside < 1e-9                        # the kinematic rows are exact: B = [0; I]
    late = res.t >= 0.5
    assert np.linalg.norm(g[late], axis=1).min() > 0.1     # g ~ M^-1 (M qd'' - d): not 0 at x = 0
    # the ultimate bound of the docstring, by hand from P, gamma and the late |g| (all inside)
    assert inside[late].all()
    P = certificate.P
    lam = np.linalg.eigvalsh(P)
    want = np.linalg.norm(g[late], axis=1).max() / certificate.gamma * np.sqrt(lam.max() / lam.min())
    assert u.steady == pytest.approx(want, rel=1e-6)
    assert u.in_box
    other = simulate(make_rows([controllers["proposed"]], [scenarios["nominal"]],
                               plant.perturbed(1.5, 1.0)), duration=0.2, dt=1e-3, seed=0)
    assert not verify.ultimate_bound(other, 0, certificate).in_box     # heavier arm: outside


def test_standard_lmi_at_interior_points_agrees(certificate, plant, rng):
    # a second formulation, written here: the standard (non-descriptor) bounded-real LMI for one
    # frozen A(M) at random interior inertias. Its optimum is 1/||G_M||_inf (exact for one M) and
    # can only be larger than the common-P certificate's gamma over the whole box.
    import picos as pc

    for M in _box_samples(plant.inertia_bounds(), rng, 3):
        A = _loop(M)
        ceil = 1 / _sweep_hinf(A, B_ACC)
        s = ceil                                   # scale g so that beta is near 1
        P = pc.SymmetricVariable("P", 4)
        beta = pc.RealVariable("beta")
        prob = pc.Problem()
        prob.add_constraint(pc.block([[P * A + A.T * P + np.eye(4), P * (s * B_ACC)],
                                      [(s * B_ACC).T * P, -beta * np.eye(2)]]) << -1e-7 * np.eye(6))
        prob.add_constraint(P >> 1e-7 * np.eye(4))
        prob.set_objective("min", beta)
        prob.solve(solver="cvxopt", verbosity=0, primals=None, max_iterations=200)
        gamma_m = s / np.sqrt(float(beta.value))
        assert gamma_m == pytest.approx(ceil, rel=1e-2)
        assert certificate.gamma < gamma_m <= ceil * (1 + 1e-3)


def test_the_lmi_builders_name_a_wrong_argument():
    with pytest.raises(InputError, match=mentions("M", "(2, 2) or (V, 2, 2)", "(3,)")):
        lmi_design.closed_loop_A(np.ones(3), (5, 5), (55, 55), (5, 5), 0.05)
    bounds = PAPER.plant.inertia_bounds()
    with pytest.raises(InputTypeError, match=mentions("kp_grid", "numbers", "'fast'")):
        lmi_design.design_boundary_layer((55, 55), (5, 5), 0.05, bounds, kp_grid="fast", keep=0.5)
    with pytest.raises(InputError, match=mentions("kp_structure=True", "needs kp")):
        lmi_paper.paper_lmi(kp_structure=True, kp=None)
    with pytest.raises(InputError, match=mentions("Q", "positive definite", "-1")):
        verify.gamma_bound(np.eye(2), np.diag([1.0, -1.0]))
    with pytest.raises(InputTypeError, match=mentions("B", "real numeric matrix", "'x'")):
        verify.hinf_norm(-np.eye(2), "x")
    with pytest.raises(InputError, match=mentions("B", "finite")):
        verify.hinf_norm(-np.eye(2), np.array([[np.nan], [1.0]]))
    with pytest.raises(InputTypeError, match=mentions("W", "real numeric matrix", "'x'")):
        verify.hinf_norm(-np.eye(2), None, "x")
    with pytest.raises(InputError, match=mentions("W", "finite")):
        verify.hinf_norm(-np.eye(2), None, np.array([[np.inf, 1.0]]))
    for bad in ("5", [["1", "0"], ["0", "1"]], True, [[True, False], [False, True]]):
        with pytest.raises(InputTypeError, match=mentions("B", "numeric matrix", repr(bad))):
            verify.hinf_norm(-np.eye(2), bad)
        with pytest.raises(InputTypeError, match=mentions("W", "numeric matrix", repr(bad))):
            verify.hinf_norm(-np.eye(2), None, bad)
        with pytest.raises(InputTypeError, match=mentions("A", "numeric matrix", repr(bad))):
            verify.hinf_norm(bad)
        with pytest.raises(InputTypeError, match=mentions("P", "numeric matrix", repr(bad))):
            verify.gamma_bound(bad, np.eye(2))
        with pytest.raises(InputTypeError, match=mentions("M", "numbers", repr(bad))):
            lmi_design.closed_loop_A(bad, (5, 5), (55, 55), (5, 5), 0.05)
