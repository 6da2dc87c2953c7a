"""Tests of ptsmc.theorem1: condition (18) and the reaching check V' = s s' < 0 (eq. 15-18)."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import PAPER

from ptsmc.analysis import theorem1 as th
from ptsmc.model.plant import InertiaBounds
from ptsmc.simulation.simulate import Row, simulate

LAW = PAPER.controllers["proposed"]


# the proposed law's gains and the reference of the dataset, unless a test gives its own
def condition18_rhs(*args, **kw):
    return th.condition18_rhs(*args, **{"kp": LAW.kp, "c": LAW.c, **kw})


def condition18_trajectory(*args, **kw):
    return th.condition18_trajectory(*args, **{"h": LAW.h, "kp": LAW.kp, "c": LAW.c, **kw})


def condition18_grid(*args, **kw):
    return th.condition18_grid(*args, **{"h": LAW.h, "kp": LAW.kp, "c": LAW.c,
                                         "reference": PAPER.reference, **kw})


STATE = dict(q=[[0.0, 0.0]], dq=[[1.0, 0.0]], ddq=[[0.5, -1.0]], ddqd=[[0.1, 0.0]],
             e=[[0.01, -0.02]], de=[[0.2, 0.3]])


def test_condition18_rhs_hand_computed(plant):
    # q2 = 0: N = 0; F = (0.1*1 + 0.1*sgn 1, 0) = (0.2, 0); m11 in [10, 14], |m12| <= 2, m22 = 1.
    # joint 1: 14 (5*0.2 + 0.1 + (0.2 + 2*|-1|)/10) - 5*0.01 = 18.43
    # joint 2:  1 (5*0.3 + 0.0 + (0.0 + 2*|0.5|)/1) - 5*0.02 = 2.4
    rhs = condition18_rhs(**STATE, plant=plant, kp=(5, 5), c=(5, 5))
    np.testing.assert_allclose(rhs, [[18.43, 2.4]], rtol=1e-12)
    more = condition18_rhs(**STATE, plant=plant, eta=(1.0, 1.0), d_max=(5.0, 5.0))
    np.testing.assert_allclose(more - rhs, [[14 * 6 / 10, 6.0]], rtol=1e-12)


def test_condition18_batched_equals_looped(plant, rng):
    arrs = {k: rng.normal(size=(3, 7, 2)) for k in STATE}
    full = condition18_rhs(**arrs, plant=plant)
    for i in range(3):
        one = condition18_rhs(**{k: v[i] for k, v in arrs.items()}, plant=plant)
        np.testing.assert_allclose(full[i], one)


def test_condition18_bad_input(plant):
    bad = dict(STATE, e=[[0.0, 0.0, 0.0]])
    with pytest.raises(ValueError, match=r"e must have shape \(2,\), \(T, 2\)"):
        condition18_rhs(**bad, plant=plant)
    with pytest.raises(ValueError, match="ddq must be finite"):
        condition18_rhs(**dict(STATE, ddq=[[np.nan, 0.0]]), plant=plant)
    with pytest.raises(ValueError, match=r"c\[0\] must be > 0"):
        condition18_rhs(**STATE, plant=plant, c=(0.0, 5.0))
    with pytest.raises(ValueError, match="plant must be a Plant"):
        condition18_rhs(**STATE, plant="arm")


@pytest.fixture(scope="module")
def trajectory(proposed_row: Row):
    res = simulate(proposed_row, duration=2.0, dt=1e-3)
    _, _, ddqd = PAPER.reference(res.t)
    ddq = proposed_row.plant.forward_dynamics(res.q[0], res.dq[0], res.tau[0])
    return res, ddq, ddqd


def test_condition18_along_simulation(trajectory, plant):
    res, ddq, ddqd = trajectory
    c18 = condition18_trajectory(res.q[0], res.dq[0], ddq, res.qd, res.dqd, ddqd, plant=plant)
    assert c18.where == "trajectory" and c18.n_states == res.t.size
    assert np.all(c18.h_required < 55.0) and np.all(c18.satisfied)
    assert 20.0 < c18.h_required[0] < 55.0         # joint 1 needs about 36 N m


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


def test_grid_given_ddq_matches_brute_force(plant):
    res = condition18_grid(plant, ddq_max=(1.0, 1.0), q2_points=5, dq_points=3)
    ref = PAPER.reference
    rb = ref.bounds()
    q2 = np.linspace(0.2 - 0.05, 0.4 + 0.05, 5)
    w1 = np.linspace(-(0.1 + 0.5), 0.1 + 0.5, 3)
    w2 = np.linspace(-(0.1 + 0.5), 0.1 + 0.5, 3)
    best = np.full(2, -np.inf)
    for a in q2:
        for b in w1:
            for c in w2:
                r = condition18_rhs([0, a], [b, c], [1.0, 1.0], rb["ddqd"], [0.0, 0.0],
                                       [0.5, 0.5], plant=plant)
                best = np.maximum(best, r)
    np.testing.assert_allclose(res.h_required, best, rtol=1e-12)
    assert np.all(res.satisfied)


def test_grid_self_consistent_table2_has_no_finite_h(plant):
    res = condition18_grid(plant)
    assert np.all(np.isinf(res.h_required)) and not res.satisfied.any()
    assert res.detail["max_spectral_radius_B"] > 1.0


def test_grid_without_coupling_is_finite(plant):
    b = InertiaBounds((10.0, 14.0), (0.0, 0.0), (1.0, 1.0), (-np.pi, np.pi))
    res = condition18_grid(plant, bounds=b)
    direct = condition18_grid(plant, bounds=b, ddq_max=(0.0, 0.0))
    np.testing.assert_allclose(res.h_required, direct.h_required, rtol=1e-6)
    assert np.all(res.satisfied)


def test_grid_bad_input(plant):
    with pytest.raises(ValueError, match="q2_points must be an integer >= 2"):
        condition18_grid(plant, q2_points=1)
    with pytest.raises(ValueError, match="e_max must be > 0"):
        condition18_grid(plant, e_max=0.0)


@pytest.fixture(scope="module")
def batch(paper_result):
    return paper_result


def test_condition18_runs_matches_trajectory_calls(batch):
    runs = th.condition18_runs(batch)
    assert list(runs) == ["nominal", "uncertainty", "disturbance"]      # noise rows left out
    i = batch.index("proposed", "disturbance")
    row = batch.rows[i]
    direct = condition18_trajectory(batch.q[i], batch.dq[i], batch.ddq[i], batch.qd, batch.dqd,
                                       batch.ddqd, h=(55, 55), kp=(5, 5), c=(5, 5),
                                       plant=row.plant, d_max=(5.0, 5.0))
    np.testing.assert_allclose(runs["disturbance"].h_required, direct.h_required, rtol=1e-12)
    # d_max enters (18) through m_ii^+ / m_ii^- (eq. 18 as printed): 5 N m x 14/10 on joint 1
    gap = runs["disturbance"].h_required - runs["nominal"].h_required
    np.testing.assert_allclose(gap, [5.0 * 14.0 / 10.0, 5.0], rtol=1e-9)
    assert all(r.satisfied.all() for r in runs.values())                # h = 55 holds here


def test_condition18_runs_bad_input(batch):
    with pytest.raises(ValueError, match="no noise-free row of controller 'nobody'"):
        th.condition18_runs(batch, controller="nobody")
    with pytest.raises(ValueError, match="controller 'ctc' has no h, c"):
        th.condition18_runs(batch, controller="ctc")
