"""Tests of ptsmc.lmi: the paper's LMI (eq. 57-65), its audit, and the boundary-layer design."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import PAPER, proposed_with

from ptsmc.analysis import lmi_design, lmi_paper
from ptsmc.analysis.verify import check_certificate, is_hurwitz, lyapunov_P
from ptsmc.model.plant import InertiaBounds

LAW = PAPER.controllers["proposed"]


def certify_boundary_layer(**kw):
    """certify_boundary_layer with the dataset's gains and inertia box, except ``kw``."""
    base = {"kp": LAW.kp, "h": LAW.h, "c": LAW.c, "phi": LAW.phi,
            "bounds": PAPER.plant.inertia_bounds()}
    return lmi_design.certify_boundary_layer(**{**base, **kw})


def design_boundary_layer(**kw):
    """design_boundary_layer with the dataset's h, c, phi and inertia box, except ``kw``."""
    base = {"h": LAW.h, "c": LAW.c, "phi": LAW.phi, "bounds": PAPER.plant.inertia_bounds()}
    return lmi_design.design_boundary_layer(**{**base, **kw})


def paper_lmi(**kw):
    """paper_lmi with the dataset's kp unless given."""
    return lmi_paper.paper_lmi(**{"kp": LAW.kp, **kw})


@pytest.fixture(scope="module")
def certificate():
    """The Remark 3 gains (kp 5, h 55, c 5, phi 0.05) certified over the Table 2 inertia box."""
    return certify_boundary_layer()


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
    with pytest.raises(ValueError, match=match):
        paper_lmi(eps=eps)


def test_paper_lmi_bad_solver():
    with pytest.raises(ValueError, match="solver must be one of"):
        paper_lmi(solver="matlab")


def test_paper_lmi_bad_kp():
    with pytest.raises(ValueError, match=r"kp\[1\] must be > 0"):
        lmi_paper.paper_lmi(kp=(5.0, 0.0))


def test_solver_failure_becomes_status(monkeypatch):
    import picos

    def boom(self, **kwargs):
        raise ArithmeticError(21)

    monkeypatch.setattr(picos.Problem, "solve", boom)
    res = paper_lmi()
    assert res.claimed_status == "solver error" and "ArithmeticError" in res.reason
    with pytest.raises(lmi_paper.LMIInfeasible, match="ArithmeticError"):
        certify_boundary_layer()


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


# ---- the corrected design --------------------------------------------------------------------

def test_boundary_layer_matrices_hand_computed():
    Abar, Kt, Kd = lmi_design.boundary_layer_matrices((5, 5), (55, 55), (5, 5), 0.05)
    np.testing.assert_allclose(np.diag(Kt), [5505.0, 5505.0])
    np.testing.assert_allclose(np.diag(Kd), [1100.0, 1100.0])
    np.testing.assert_allclose(Abar[2:, :2], -Kt)


def test_inertia_vertices_table2(plant):
    V = lmi_design.inertia_vertices(plant.inertia_bounds())
    assert V.shape == (4, 2, 2)              # m22 = 1 exactly: 2 x 2 x 1 vertices
    assert {(m[0, 0], m[0, 1]) for m in V} == {(10.0, 0.0), (10.0, 2.0), (14.0, 0.0), (14.0, 2.0)}


def test_inertia_vertices_reject_singular_box():
    b = InertiaBounds(m11=(1.0, 2.0), m12=(0.0, 2.0), m22=(1.0, 1.0), q2_range=(0.0, 1.0))
    with pytest.raises(ValueError, match="not positive definite"):
        lmi_design.inertia_vertices(b)


def test_certificate_passes_independent_check(certificate, plant):
    cert = certificate
    assert cert.status_stage2["claimedStatus"] == "optimal"
    assert cert.hurwitz and cert.lmi_max_eig < 0 and cert.finsler_max_eig < 0
    assert 0.9 < cert.gamma < cert.gamma_opt < 1.0       # gamma < 1 for any gains (docstring)
    for A in cert.A_vertices:
        assert check_certificate(A, cert.P, cert.gamma).ok
    # the proof covers the whole box, so also the true M(q2) of the arm, sampled:
    for q2 in np.linspace(-np.pi, np.pi, 37):
        A = lmi_design.closed_loop_A(plant.mass_matrix([0.0, q2]), (5, 5), (55, 55), (5, 5), 0.05)
        assert check_certificate(A, cert.P, cert.gamma).ok


def test_certificate_fails_for_perturbed_p(certificate, rng):
    cert = certificate
    bad = cert.P + 50.0 * np.diag([1.0, 0.0, 0.0, 0.0])
    assert not check_certificate(cert.A, bad, cert.gamma).ok
    assert not check_certificate(cert.A, -cert.P, cert.gamma).ok
    assert not check_certificate(cert.A, cert.P, 1.2).ok   # beyond the bounded-real limit


def test_gamma_opt_matches_bounded_real_lemma(plant):
    # for one inertia, min beta = ||(sI - A)^-1||_inf^2 (frequency sweep, independent of picos)
    M = plant.mass_matrix([0.0, 0.0])
    b = InertiaBounds((M[0, 0],) * 2, (M[0, 1],) * 2, (M[1, 1],) * 2, (0.0, 0.0))
    cert = certify_boundary_layer(bounds=b)
    A = lmi_design.closed_loop_A(M, (5, 5), (55, 55), (5, 5), 0.05)
    w = np.concatenate([[0.0], np.geomspace(1e-3, 1e5, 2000)])
    hinf = max(np.linalg.norm(np.linalg.inv(1j * x * np.eye(4) - A), 2) for x in w)
    assert cert.gamma_opt == pytest.approx(1 / hinf, rel=1e-3)
    # and the Lyapunov route of eq. (35) gives a smaller (valid) gamma
    assert 0 < lmi_gamma35(A) < cert.gamma_opt


def lmi_gamma35(A):
    from ptsmc.analysis.verify import gamma_bound
    return gamma_bound(lyapunov_P(A), np.eye(4))


def test_perturbed_plant_box_is_also_certified():
    b = PAPER.plant.perturbed(1.1, 1.1).inertia_bounds()
    cert = certify_boundary_layer(bounds=b)
    assert cert.gamma > 0.9


@pytest.mark.parametrize("kw, match", [
    ({"phi": 0.0}, "phi must be > 0"), ({"h": (55.0, -1.0)}, r"h\[1\] must be >= 0"),
    ({"backoff": 0.0}, "backoff must be > 0"), ({"eps": -1.0}, "eps must be > 0"),
    ({"bounds": "box"}, "bounds must be an InertiaBounds"),
])
def test_certify_bad_input(kw, match):
    with pytest.raises(ValueError, match=match):
        certify_boundary_layer(**kw)


@pytest.fixture(scope="module")
def design():
    """The least-gain design over a small kp grid (given out of order), Remark 3 h, c, phi."""
    return design_boundary_layer(kp_grid=(50.0, 0.0, 5.0))


def test_design_gamma_meets_the_numpy_ceiling(design):
    # the SDP optimum is the bounded-real ceiling 1/||A^-1||_2 (numpy, no solver), and that
    # ceiling is below the closed form c'/sqrt(1 + c'^2), c' = c + kp phi/h (lmi docstring)
    assert np.all(np.isfinite(design.gamma_opt))
    np.testing.assert_allclose(design.gamma_opt, design.gamma_ceiling, rtol=1e-4)
    assert np.all(design.gamma_opt <= design.gamma_ceiling * (1 + 1e-6))
    cprime = 5.0 + design.kp_grid * 0.05 / 55.0
    assert np.all(design.gamma_ceiling <= cprime / np.sqrt(1 + cprime**2) * (1 + 1e-12))
    # flat in kp, but strictly increasing: "max gamma" would pick the grid's top value
    assert np.ptp(design.gamma_opt) < 1e-3 * design.gamma_opt.max()
    order = np.argsort(design.kp_grid)
    assert np.all(np.diff(design.gamma_opt[order]) > 0)


def test_design_prefers_least_gain_among_equal_certificates(design):
    assert design.equal.all() and design.gamma_rtol == 0.01
    assert design.kp == 0.0 and np.all(design.certificate.kp == 0.0)
    cert = design.certificate
    assert cert.hurwitz and cert.lmi_max_eig < 0 and cert.finsler_max_eig < 0
    for A in cert.A_vertices:
        assert check_certificate(A, cert.P, cert.gamma).ok


def test_design_without_tolerance_is_the_argmax():
    d = design_boundary_layer(kp_grid=(0.0, 50.0), gamma_rtol=0.0)
    assert d.equal.tolist() == [False, True] and d.kp == 50.0


@pytest.mark.parametrize("rtol, match", [(1.0, "gamma_rtol must be < 1"),
                                         (-0.1, "gamma_rtol must be >= 0"),
                                         (float("nan"), "gamma_rtol must be finite")])
def test_design_bad_tolerance(rtol, match):
    with pytest.raises(ValueError, match=match):
        design_boundary_layer(kp_grid=(5.0,), gamma_rtol=rtol)


def test_design_bad_grid():
    with pytest.raises(ValueError, match="kp_grid must be a non-empty sequence"):
        design_boundary_layer(kp_grid=())


def test_json_summary_shape():
    from ptsmc.analysis.lmi_report import lmi_summary
    out = lmi_summary(PAPER.controllers["proposed"], PAPER.plant)
    assert set(out) == {"paper", "paper_free_X", "design"}
    assert out["paper"]["problem_status"] == "infeasible" and out["paper"]["beta"] is None
    d = out["design"]
    assert np.array(d["A"]).shape == (4, 4) and np.array(d["P"]).shape == (4, 4)
    assert d["hurwitz"] is True and d["lmi_max_eig"] < 0
    assert check_certificate(np.array(d["A"]), np.array(d["P"]), d["gamma"]).ok


@pytest.mark.parametrize("source", ["paper", "design"], ids=["paper-kp", "designed-kp"])
def test_certified_gains_track_in_all_four_scenarios(source, scenarios, request):
    from ptsmc.simulation.simulate import make_rows, simulate

    kp = 5.0 if source == "paper" else request.getfixturevalue("design").kp

    rows = make_rows([proposed_with(kp=(kp, kp))], scenarios, PAPER.plant)
    res = simulate(rows, duration=5.0, dt=1e-3, seed=0)
    late = res.t >= 1.0
    for i, row in enumerate(rows):
        peak = np.abs(res.e[i][late]).max()
        bound = 1e-2 if row.scenario.name == "noise" else 2e-3     # [rad], after the 1 s transient
        assert peak < bound, f"{row.scenario.name}: max |e| = {peak:.3g} rad >= {bound} rad"
