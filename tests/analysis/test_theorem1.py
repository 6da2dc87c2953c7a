"""Tests of ptsmc.theorem1: condition (18) and the reaching check V' = s s' < 0 (eq. 15-18)."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import mentions

from ptsmc.analysis import theorem1 as th
from ptsmc.audit.ledger import Thresholds
from ptsmc.errors import InputError, InputTypeError
from ptsmc.problem.plant import InertiaBounds
from ptsmc.problem.reference import Reference
from ptsmc.simulation.rows import Row
from ptsmc.simulation.simulate import simulate

#: the ledger's error box (data/thresholds.toml [error_box]): no default in theorem1
_TH = Thresholds.from_data()
BOX = {"e_max": _TH.e_max, "de_max": _TH.de_max}

STATE = dict(q=[[0.0, 0.0]], dq=[[1.0, 0.0]], ddq=[[0.5, -1.0]], ddqd=[[0.1, 0.0]],
             e=[[0.01, -0.02]], de=[[0.2, 0.3]])


def test_condition18_rhs_hand_computed(plant):
    # q2 = 0: N = 0; F = (0.1*1 + 0.1*sgn 1, 0) = (0.2, 0); m11 in [10, 14], |m12| <= 2, m22 = 1.
    # joint 1: 14 (5*0.2 + 0.1 + (0.2 + 2*|-1|)/10) - 5*0.01 = 18.43
    # joint 2:  1 (5*0.3 + 0.0 + (0.0 + 2*|0.5|)/1) - 5*0.02 = 2.4
    rhs = th.condition18_rhs(**STATE, plant=plant, kp=(5, 5), c=(5, 5))
    np.testing.assert_allclose(rhs, [[18.43, 2.4]], rtol=1e-12)
    more = th.condition18_rhs(**STATE, plant=plant, kp=(5, 5), c=(5, 5), eta=(1.0, 1.0), d_max=(5.0, 5.0))
    np.testing.assert_allclose(more - rhs, [[14 * 6 / 10, 6.0]], rtol=1e-12)


def test_condition18_batched_equals_looped(plant, rng):
    arrs = {k: rng.normal(size=(3, 7, 2)) for k in STATE}
    full = th.condition18_rhs(**arrs, plant=plant, kp=(5, 5), c=(5, 5))
    for i in range(3):
        one = th.condition18_rhs(**{k: v[i] for k, v in arrs.items()}, plant=plant, kp=(5, 5), c=(5, 5))
        np.testing.assert_allclose(full[i], one)


def test_condition18_bad_input(plant):
    bad = dict(STATE, e=[[0.0, 0.0, 0.0]])
    with pytest.raises(InputError, match=r"e must have shape \(2,\), \(T, 2\)"):
        th.condition18_rhs(**bad, plant=plant, kp=(5, 5), c=(5, 5))
    with pytest.raises(InputError, match="ddq must be finite"):
        th.condition18_rhs(**dict(STATE, ddq=[[np.nan, 0.0]]), plant=plant, kp=(5, 5), c=(5, 5))
    with pytest.raises(InputError, match=r"c\[0\] must be > 0"):
        th.condition18_rhs(**STATE, plant=plant, kp=(5, 5), c=(0.0, 5.0))
    with pytest.raises(InputTypeError, match="plant must be a Plant"):
        th.condition18_rhs(**STATE, plant="arm", kp=(5, 5), c=(5, 5))


@pytest.fixture(scope="module")
def trajectory(proposed_row: Row, reference):
    res = simulate(proposed_row, duration=2.0, dt=1e-3)
    _, _, ddqd = reference(res.t)
    ddq = proposed_row.plant.forward_dynamics(res.q[0], res.dq[0], res.tau[0])
    return res, ddq, ddqd


def test_condition18_along_simulation(trajectory, plant):
    res, ddq, ddqd = trajectory
    c18 = th.condition18_trajectory(res.q[0], res.dq[0], ddq, res.qd, res.dqd, ddqd, plant=plant,
                                    h=(55, 55), kp=(5, 5), c=(5, 5))
    assert c18.where == "trajectory" and c18.n_states == res.t.size
    rhs = th.condition18_rhs(res.q[0], res.dq[0], ddq, ddqd, res.e[0], res.de[0], plant=plant,
                             kp=(5, 5), c=(5, 5))
    np.testing.assert_array_equal(c18.h_required, rhs.max(axis=0))
    # hand, at t = 0: at rest on qd(0) = (0.3, 0.4): e = 0, e' = qd'(0) = (0.1, 0), N = F = 0
    # (sgn 0 = 0), tau = (h sat(0.1/0.05), h sat(0)) = (55, 0), q'' = M(0.4)^-1 tau with
    # M = [[12 + 2 cos 0.4, 1 + cos 0.4], [1 + cos 0.4, 1]]. Joint 1: 14 (5*0.1 + 0 + 2|q2''|/10);
    # joint 2: 1 (0 + |qd2''(0)| + 2|q1''| / 1) with qd2'' = -0.1 cos 0 = -0.1.
    cq = np.cos(0.4)
    M = np.array([[12 + 2 * cq, 1 + cq], [1 + cq, 1.0]])
    a = np.linalg.solve(M, [55.0, 0.0])
    np.testing.assert_allclose(ddq[0], a, rtol=1e-9)
    np.testing.assert_allclose(rhs[0], [14 * (0.5 + 2 * abs(a[1]) / 10), 0.1 + 2 * abs(a[0])],
                               rtol=1e-9)
    assert np.all(c18.satisfied == (55.0 > c18.h_required))


def test_reaching_along_simulation(trajectory):
    res, ddq, ddqd = trajectory
    rc = th.reaching_check(res.e[0], res.de[0], ddqd - ddq, c=(5, 5), phi=0.05)
    assert rc.ok and rc.n_outside.sum() > 0
    assert np.nanmax(rc.max_vdot) < 0


def test_reaching_check_hand_computed():
    e = [[0.0, 0.0], [0.0, 0.0]]
    de = [[0.1, 0.01], [0.1, -0.2]]      # s = de; only |s| > 0.05 counts
    dde = [[-1.0, 5.0], [2.0, 2.0]]      # s' = dde + 5 de; V' = s s' = (-0.05, *), (0.25, -0.2)
    rc = th.reaching_check(e, de, dde, c=(5, 5), phi=0.05)
    np.testing.assert_array_equal(rc.n_outside, [2, 1])
    np.testing.assert_allclose(rc.max_vdot, [0.25, -0.2])
    np.testing.assert_allclose(rc.fraction_negative, [0.5, 1.0])
    assert not rc.ok


def test_grid_given_ddq_matches_brute_force(plant, reference):
    res = th.condition18_grid(plant, h=(55, 55), kp=(5, 5), c=(5, 5), reference=reference,
                              ddq_max=(1.0, 1.0), q2_points=5, dq_points=3, **BOX)
    rb = reference.bounds()
    e, de = BOX["e_max"], BOX["de_max"]
    q2 = np.linspace(0.2 - e, 0.4 + e, 5)               # qd2 = 0.3 + 0.1 cos t: [0.2, 0.4]
    w1 = np.linspace(-(0.1 + de), 0.1 + de, 3)          # |qd_i'| <= 0.1
    w2 = np.linspace(-(0.1 + de), 0.1 + de, 3)
    best = np.full(2, -np.inf)
    for a in q2:
        for b in w1:
            for c in w2:
                r = th.condition18_rhs([0, a], [b, c], [1.0, 1.0], rb["ddqd"], [0.0, 0.0],
                                       [de, de], plant=plant, kp=(5, 5), c=(5, 5))
                best = np.maximum(best, r)
    np.testing.assert_allclose(res.h_required, best, rtol=1e-12)
    assert np.all(res.satisfied)


def test_grid_self_consistent_table2_has_no_finite_h(plant, reference):
    res = th.condition18_grid(plant, h=(55, 55), kp=(5, 5), c=(5, 5), reference=reference, **BOX)
    assert np.all(np.isinf(res.h_required)) and not res.satisfied.any()
    assert res.detail["max_spectral_radius_B"] > 1.0


def test_grid_without_coupling_is_finite(plant, reference):
    b = InertiaBounds((10.0, 14.0), (0.0, 0.0), (1.0, 1.0), (-np.pi, np.pi))
    kw = dict(h=(55, 55), kp=(5, 5), c=(5, 5), reference=reference, bounds=b, **BOX)
    res = th.condition18_grid(plant, **kw)
    direct = th.condition18_grid(plant, **kw, ddq_max=(0.0, 0.0))
    np.testing.assert_allclose(res.h_required, direct.h_required, rtol=1e-6)
    assert np.all(res.satisfied)


def test_grid_bad_input(plant, reference):
    with pytest.raises(InputError, match="q2_points must be an integer >= 2"):
        th.condition18_grid(plant, h=(55, 55), kp=(5, 5), c=(5, 5), reference=reference,
                            q2_points=1, **BOX)
    with pytest.raises(InputError, match="e_max must be > 0"):
        th.condition18_grid(plant, h=(55, 55), kp=(5, 5), c=(5, 5), reference=reference,
                            e_max=0.0, de_max=BOX["de_max"])
    with pytest.raises(TypeError, match="e_max"):      # no default: a choice the data states
        th.condition18_grid(plant, h=(55, 55), kp=(5, 5), c=(5, 5), reference=reference)


@pytest.fixture(scope="module")
def batch(paper_result):
    return paper_result


def test_condition18_runs_matches_trajectory_calls(batch):
    runs = th.condition18_runs(batch)
    assert list(runs) == ["nominal", "uncertainty", "disturbance"]      # noise rows left out
    i = batch.index("proposed", "disturbance")
    row = batch.rows[i]
    direct = th.condition18_trajectory(batch.q[i], batch.dq[i], batch.ddq[i], batch.qd, batch.dqd,
                                       batch.ddqd, h=(55, 55), kp=(5, 5), c=(5, 5),
                                       plant=row.plant, d_max=(5.0, 5.0))
    np.testing.assert_allclose(runs["disturbance"].h_required, direct.h_required, rtol=1e-12)
    # d_max enters (18) through m_ii^+ / m_ii^- (eq. 18 as printed): 5 N m x 14/10 on joint 1
    gap = runs["disturbance"].h_required - runs["nominal"].h_required
    np.testing.assert_allclose(gap, [5.0 * 14.0 / 10.0, 5.0], rtol=1e-9)
    assert all(r.satisfied.all() for r in runs.values())                # h = 55 holds here


def test_condition18_runs_bad_input(batch):
    with pytest.raises(InputError, match="no noise-free row of controller 'nobody'"):
        th.condition18_runs(batch, controller="nobody")
    with pytest.raises(InputError, match="controller 'ctc' has no h, c"):
        th.condition18_runs(batch, controller="ctc")


# ---- where the chain of (18) loses finiteness; the sharper reaching LP -------------------------


def test_coupling_radius_hand_computed(plant):
    # Table 2 at q2 = 0: M = [[14, 2], [2, 1]], det 10, W = [[0.1, -0.2], [-0.2, 1.4]].
    # exact chain: B = 2 [[|W21|, W22], [W11, |W12|]] = [[0.4, 2.8], [0.2, 0.4]],
    # eigenvalues 0.4 +- sqrt(2.8 * 0.2) = 0.4 +- 0.7483 -> rho = 1.1483 = 2 / (sqrt(14) - 2).
    # q2 = pi/2: M = [[12, 1], [1, 1]] -> rho = 1 / (sqrt(12) - 1) = 0.40496.
    r = th.coupling_radius(plant, [0.0, np.pi / 2])
    np.testing.assert_allclose(r["exact"], [0.4 + np.sqrt(0.56), 1 / (np.sqrt(12) - 1)], rtol=1e-12)
    np.testing.assert_allclose(r["closed_form"], r["exact"], rtol=1e-12)
    # paper's bounds: k = m_ii^+ m12^+ / m_ii^- = (14*2/10, 1*2/1) = (2.8, 2) times |W| swapped:
    # B = [[2.8*0.2, 2.8*1.4], [2*0.1, 2*0.2]] = [[0.56, 3.92], [0.2, 0.4]]
    lam = np.linalg.eigvals([[0.56, 3.92], [0.2, 0.4]])
    assert r["paper"][0] == pytest.approx(np.abs(lam).max(), rel=1e-12)
    assert r["paper"][0] > r["exact"][0] > 1.0          # finiteness already lost with exact m's


def test_chain_is_infinite_for_a_tiny_error_box(plant, reference):
    # the loss is in the bounding step (rho(B) > 1 at the reference's q2), not in the region size
    g = th.condition18_grid(plant, h=(55, 55), kp=(5, 5), c=(5, 5), reference=reference,
                            e_max=1e-6, de_max=1e-6)
    assert np.all(np.isinf(g.h_required)) and g.detail["max_spectral_radius_B"] > 1


def test_least_reaching_gain_one_state_is_abs_M_times_a():
    # hand: M = [[12, 2], [2, 1]], a = (1, 0.5) -> h = |M| a = (12 + 1, 2 + 0.5) = (13, 2.5)
    h = th.least_reaching_gain([[[12.0, 2.0], [2.0, 1.0]]], [[1.0, 0.5]])
    np.testing.assert_allclose(h, [13.0, 2.5], rtol=1e-9)
    # the sign of m12 does not matter (only |W_ij| enters)
    h2 = th.least_reaching_gain([[[12.0, -2.0], [-2.0, 1.0]]], [[1.0, 0.5]])
    np.testing.assert_allclose(h2, h, rtol=1e-9)


def test_least_reaching_gain_equals_fixed_point_iteration(rng):
    # second formulation: iterate h_i <- max_x (a_i + |W_ij| h_j) / W_ii from 0 (monotone, converges
    # to the least solution when it exists)
    S = 30
    q2 = rng.uniform(0.0, np.pi, S)
    M = np.stack([np.stack([12 + 2 * np.cos(q2), 1 + np.cos(q2)], -1),
                  np.stack([1 + np.cos(q2), np.ones(S)], -1)], -2)
    a = rng.uniform(0.1, 2.0, (S, 2))
    W = np.linalg.inv(M)
    h = np.zeros(2)
    for _ in range(5000):
        h = np.array([np.max((a[:, 0] + np.abs(W[:, 0, 1]) * h[1]) / W[:, 0, 0]),
                      np.max((a[:, 1] + np.abs(W[:, 1, 0]) * h[0]) / W[:, 1, 1])])
    np.testing.assert_allclose(th.least_reaching_gain(M, a), h, rtol=1e-6)


def test_reaching_lp_table2(plant, reference):
    res = th.reaching_lp(plant, h=(55, 55), kp=(5, 5), c=(5, 5), reference=reference, **BOX)
    assert np.all(np.isfinite(res.h_least)) and res.h_least[1] < res.h_least[0] < 55
    # equal gains fail on joint 1 wherever m12 > m22: W11 h - |W12| h = (m22 - m12) h / det < 0
    assert not res.satisfied and res.margin[0] < 0 < res.margin[1]
    # the least pair passes (up to the LP's tolerance), and a gain just below it does not
    up = th.reaching_lp(plant, h=res.h_least * (1 + 1e-6) + 1e-9, kp=(5, 5), c=(5, 5),
                        reference=reference, **BOX)
    down = th.reaching_lp(plant, h=res.h_least * (1 - 1e-3), kp=(5, 5), c=(5, 5),
                          reference=reference, **BOX)
    assert up.satisfied and not down.satisfied
    # a disturbance bound raises the least pair
    dist = th.reaching_lp(plant, h=(55, 55), kp=(5, 5), c=(5, 5), reference=reference,
                          d_max=(5.0, 5.0), **BOX)
    assert np.all(dist.h_least > res.h_least)


def test_reaching_lp_hand_computed():
    # frictionless arm held at q2 = pi/2 (reference with zero amplitude), a vanishing error box and
    # kp = 0: a_i = eta_i (+ Coriolis of |q'| <= 1e-9), so the least h is |M| eta with
    # M = [[12, 1], [1, 1]]: h = (12*1 + 1*2, 1*1 + 1*2) = (14, 3).
    from ptsmc.problem.plant import Plant
    p = Plant(10.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, gravity=0.0)
    ref = Reference(o1=0.0, o2=np.pi / 2, a1=0.0, a2=0.0, w=1.0)
    res = th.reaching_lp(p, h=(14.5, 3.1), kp=(0, 0), c=(5, 5), reference=ref, e_max=1e-9,
                         de_max=1e-9, q2_points=2, dq_points=2, eta=(1.0, 2.0))
    np.testing.assert_allclose(res.h_least, [14.0, 3.0], rtol=1e-6)
    assert res.satisfied
    # margins by hand: W = [[1, -1], [-1, 12]] / 11: (14.5 - 3.1)/11 - 1, (12*3.1 - 14.5)/11 - 2
    np.testing.assert_allclose(res.margin, [(14.5 - 3.1) / 11 - 1, (12 * 3.1 - 14.5) / 11 - 2],
                               atol=1e-6)


def test_reaching_lp_bad_input(plant, reference):
    with pytest.raises(InputTypeError, match="reference must be a Reference"):
        th.reaching_lp(plant, h=(55, 55), kp=(5, 5), c=(5, 5), reference=None, **BOX)
    with pytest.raises(InputTypeError, match="plant must be a Plant"):
        th.reaching_lp("arm", h=(55, 55), kp=(5, 5), c=(5, 5), reference=reference, **BOX)
    with pytest.raises(InputError, match="M must be positive definite"):
        th.least_reaching_gain([[[1.0, 2.0], [2.0, 1.0]]], [[1.0, 1.0]])
    with pytest.raises(InputError, match="M must have shape"):
        th.least_reaching_gain([[1.0, 2.0], [2.0, 1.0]], [[1.0, 1.0]])


# ---- the three readings of (18), named as the ledger names them --------------------------------


def test_condition18_with_the_runs_peak_accelerations(batch, plant, reference):
    """(18) with the runs' peak |q''| at every grid state: joint 1 needs more than h = 55.

    Independent of condition18_grid's vectorised code: the brute-force maximum of
    condition18_rhs (the printed right-hand side) over the same grid states."""
    rows = [batch.index("proposed", s) for s in ("nominal", "uncertainty", "disturbance")]
    peak = np.max([np.abs(batch.ddq[i]).max(axis=0) for i in rows], axis=0)
    g = th.condition18_grid(plant, h=(55, 55), kp=(5, 5), c=(5, 5), reference=reference,
                            ddq_max=peak, d_max=(5.0, 5.0), q2_points=7, dq_points=3, **BOX)
    rb = reference.bounds()
    e, de = BOX["e_max"], BOX["de_max"]
    best = np.full(2, -np.inf)
    for a in np.linspace(0.2 - e, 0.4 + e, 7):
        for b in np.linspace(-(0.1 + de), 0.1 + de, 3):
            for c in np.linspace(-(0.1 + de), 0.1 + de, 3):
                best = np.maximum(best, th.condition18_rhs(
                    [0, a], [b, c], peak, rb["ddqd"], [0.0, 0.0], [de, de], plant=plant,
                    kp=(5, 5), c=(5, 5), d_max=(5.0, 5.0)))
    np.testing.assert_allclose(g.h_required, best, rtol=1e-12)
    assert g.h_required[0] > 55 > g.h_required[1]       # fails joint 1 only
    along = th.condition18_runs(batch)                    # the pointwise reading: passes
    assert all(r.satisfied.all() for r in along.values())


# ---- where the exact-inertia chain regains finiteness; equal gains; the reaching time ----------


def test_coupling_crossing_by_hand(plant):
    # Table 2: m11 = 12 + 2 cos q2, m12 = 1 + cos q2, m22 = 1. rho = 1 where
    # sqrt(m11 m22) = 2 m12, i.e. 12 + 2c = 4 (1 + c)^2: 4 c^2 + 6 c - 8 = 0,
    # c = (-6 + sqrt(36 + 128)) / 8 (the root in [-1, 1])
    c = (-6 + np.sqrt(164.0)) / 8
    q2 = th.coupling_crossing(plant)
    assert q2 == pytest.approx(np.arccos(c), abs=1e-10)
    r = th.coupling_radius(plant, [q2 - 1e-6, q2, q2 + 1e-6])["exact"]
    assert r[0] > 1 > r[2] and r[1] == pytest.approx(1.0, abs=1e-8)
    # a 1-degree grid reads the last angle with rho >= 1 a degree early
    grid = th.coupling_radius(plant, np.linspace(0, np.pi, 181))
    assert grid["q2"][grid["exact"] >= 1].max() < q2 - 0.01
    with pytest.raises(InputError, match="q2_range must bracket rho = 1"):
        th.coupling_crossing(plant, q2_range=(1.0, 2.0))


def test_equal_gain_coefficients_by_hand(plant):
    # q2 = 0: M = [[14, 2], [2, 1]], det 10, W = [[0.1, -0.2], [-0.2, 1.4]]:
    # joint 1: 0.1 - 0.2 = (m22 - m12) / det = -0.1; joint 2: 1.4 - 0.2 = (m11 - m12) / det = 1.2
    # q2 = pi/2: m12 = 1 = m22: joint 1's coefficient is 0
    k = th.equal_gain_coefficients(plant, [0.0, np.pi / 2, 2.0])
    np.testing.assert_allclose(k[0], [-0.1, 1.2], rtol=1e-12)
    assert abs(k[1, 0]) < 1e-12 and k[2, 0] > 0            # cos q2 < 0: m12 < m22
    with pytest.raises(InputError, match="q2 must be a finite 1-D array"):
        th.equal_gain_coefficients(plant, [[0.0]])


def test_reaching_time_hand_computed():
    t = np.array([0.0, 0.1, 0.2, 0.3])
    s = np.array([[0.3, 0.0], [0.1, 0.2], [0.04, 0.01], [0.0, 0.0]])
    np.testing.assert_array_equal(th.reaching_time(t, s, 0.05), [0.2, 0.0])   # link 2 inside
    assert np.isinf(th.reaching_time(t, np.full((4, 2), 1.0), 0.05)).all()
    with pytest.raises(InputError, match="phi must be > 0"):
        th.reaching_time(t, s, 0.0)


def test_bounds_and_arrays_name_a_wrong_argument(plant):
    with pytest.raises(InputTypeError, match=mentions("bounds", "InertiaBounds", "dict")):
        th.coupling_radius(plant, [0.0], bounds={})
    bad = InertiaBounds(m11=(0.0, 14.0), m12=(0.0, 2.0), m22=(1.0, 1.0), q2_range=(-3.0, 3.0))
    with pytest.raises(InputError, match=mentions("bounds", "m11^-, m22^- > 0", "0.0")):
        th.coupling_radius(plant, [0.0], bounds=bad)
    with pytest.raises(InputError, match=mentions("q2", "1-D", "(1, 1)")):
        th.coupling_radius(plant, [[0.0]])
    with pytest.raises(InputError, match=mentions("M and a", "finite")):
        th.least_reaching_gain([[[1.0, 0.0], [0.0, 1.0]]], [[np.nan, 1.0]])
    state = {k: np.zeros((3, 2)) for k in ("q", "dq", "ddq", "ddqd", "e", "de")}
    with pytest.raises(InputTypeError, match=mentions("q", "numeric array", "str")):
        th.condition18_rhs(**{**state, "q": "abc"}, plant=plant, kp=(5, 5), c=(5, 5))
    for bad, got in (("5", "str"), ([["1", "2"]], "list"), (True, "bool"), ([[True, False]], "list"),
                     (np.zeros((3, 2), bool), "ndarray")):   # strings and bools are not numbers
        with pytest.raises(InputTypeError, match=mentions("q", "numeric array", got)):
            th.condition18_rhs(**{**state, "q": bad}, plant=plant, kp=(5, 5), c=(5, 5))
        with pytest.raises(InputTypeError, match=mentions("dde", "numeric array", got)):
            th.reaching_check(state["e"], state["de"], bad, (5, 5), 0.1)
        with pytest.raises(InputTypeError, match=mentions("ddqd", "numeric array", got)):
            th.condition18_trajectory(*[state["q"]] * 5, bad, h=(1, 1), kp=(5, 5), c=(5, 5),
                                      plant=plant)
    for bad in ("5", ["0.1", "0.2"], True, [True, False]):
        with pytest.raises(InputTypeError, match=mentions("q2", "numbers", repr(bad))):
            th.coupling_radius(plant, bad)
        with pytest.raises(InputTypeError, match=mentions("q2", "numbers", repr(bad))):
            th.equal_gain_coefficients(plant, bad)
        with pytest.raises(InputTypeError, match=mentions("t", "numbers", repr(bad))):
            th.reaching_time(bad, np.zeros((2, 2)), 0.1)
        with pytest.raises(InputTypeError, match=mentions("s", "numbers", repr(bad))):
            th.reaching_time([0.0, 0.1], bad, 0.1)
    M, a = [[[1.0, 0.0], [0.0, 1.0]]], [[1.0, 1.0]]
    for bad in ([[["1", "0"], ["0", "1"]]], [[[True, False], [False, True]]], "5", None):
        with pytest.raises(InputTypeError, match=mentions("M", "numbers", repr(bad))):
            th.least_reaching_gain(bad, a)
    for bad in ([["1", "1"]], [[True, True]], "5", None):
        with pytest.raises(InputTypeError, match=mentions("a", "numbers", repr(bad))):
            th.least_reaching_gain(M, bad)
    with pytest.raises(InputError, match=mentions("dq", "like q", "(4, 2)")):
        th.condition18_rhs(**{**state, "dq": np.zeros((4, 2))}, plant=plant, kp=(5, 5), c=(5, 5))


def test_condition18_runs_needs_recorded_trajectories(proposed_row):
    res = simulate(proposed_row, duration=0.01, record_every=0)
    with pytest.raises(InputError, match=mentions("no recorded trajectories", "record_every >= 1")):
        th.condition18_runs(res, controller="proposed")
