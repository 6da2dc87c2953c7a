"""The gain design (ptsmc.analysis.design): each condition checked independently of the code
that chose the gains.

The expected values come from outside the design's code: the arm of eq. (66) written out here
from Table 2's numbers, the reaching LP built here and solved with scipy's linprog, the ZOH and
the spectral radius from python-control's ``c2d`` at the vertices and at random interior points
of the inertia box, the RK4 stability polynomial written out, and simulations with the package
simulator and with scipy's solve_ivp (``simulate_reference``).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import re

import control as ct
import numpy as np
import pytest
from helpers import PAPER, mentions
from scipy.optimize import linprog

from ptsmc.analysis import design as dz
from ptsmc.errors import DataError, InfeasibleError, InputError, InputTypeError, OutputError
from ptsmc.problem.dataset import packaged_data_folder
from ptsmc.simulation.rows import Row
from ptsmc.simulation.simulate import simulate, simulate_reference

BASE = PAPER.controllers["proposed"]
BOX = (0.05, 0.5)               # the error box of the checks (the ledger's, typed as a test input)
RATE, DELAY = 1000.0, 1
#: the design's defaults without the LMI's line search (kp kept) on a small reaching grid (its
#: binding states are the grid's corners, so the least h is that of any finer grid): cheap
Q2_POINTS, DQ_POINTS = 9, 3
DEFAULTS = dataclasses.replace(dz.load_design_defaults(), kp="keep", q2_points=Q2_POINTS,
                               dq_points=DQ_POINTS)


def _problem(**kw):
    args = {"error_box": BOX, "rate": RATE, "delay": DELAY, **kw}
    return dz.design_problem(kw.pop("plant", PAPER.plant), PAPER.reference, PAPER.scenarios,
                             **{k: v for k, v in args.items() if k != "plant"})


@pytest.fixture(scope="module")
def designed():
    return dz.design_gains(_problem(), BASE, DEFAULTS, certificate=False)


# ---- the arm, written out here (eq. 66, Table 2) -----------------------------------------


def _arm(mass=1.0, length=1.0):
    p = PAPER.plant
    return {"m1": p.m1 * mass, "m2": p.m2 * mass, "L1": p.L1 * length, "L2": p.L2 * length,
            "v": np.array([p.v1, p.v2]), "p": np.array([p.p1, p.p2])}


def _M(arm, q2):
    m1, m2, L1, L2 = arm["m1"], arm["m2"], arm["L1"], arm["L2"]
    c = np.cos(q2)
    m11 = (m1 + m2) * L1**2 + m2 * L2**2 + 2 * m2 * L1 * L2 * c
    m12 = m2 * L2**2 + m2 * L1 * L2 * c
    m22 = m2 * L2**2 + 0 * c
    return np.stack([np.stack([m11, m12], -1), np.stack([m12, m22], -1)], -2)


def _nf(arm, q2, w1, w2):
    k = arm["m2"] * arm["L1"] * arm["L2"] * np.sin(q2)
    n = np.stack([-k * (2 * w1 * w2 + w2**2), k * w1**2], -1)
    f = arm["v"] * np.stack([w1, w2], -1) + arm["p"] * np.sign(np.stack([w1, w2], -1))
    return n + f


#: the arms the packaged scenarios cover, with their disturbance bounds: the nominal arm (its
#: scenarios include the 5 N m disturbance) and the +10 % arm of scenario 1
ARMS = {"nominal": (_arm(), 5.0), "uncertainty": (_arm(1.1, 1.1), 0.0)}


def _states(q2_points, dq_points, e_max=BOX[0], de_max=BOX[1]):
    r = PAPER.reference
    q2 = np.linspace(r.o2 - r.a2 - e_max, r.o2 + r.a2 + e_max, q2_points)
    w1 = np.linspace(-(r.a1 * r.w + de_max), r.a1 * r.w + de_max, dq_points)
    w2 = np.linspace(-(r.a2 * r.w + de_max), r.a2 * r.w + de_max, dq_points)
    return [g.ravel() for g in np.meshgrid(q2, w1, w2, indexing="ij")]


def _reaching_rows(arm, d, kp, c, eta, q2_points, dq_points):
    """diag, off, a of W_ii h_i - |W_ij| h_j >= a_i at every state (the condition, by hand)."""
    r = PAPER.reference
    q2, w1, w2 = _states(q2_points, dq_points)
    W = np.linalg.inv(_M(arm, q2))
    nf = _nf(arm, q2, w1, w2)
    ddqd = np.array([r.a1 * r.w**2, r.a2 * r.w**2])
    a = (eta + np.asarray(c) * BOX[1] + ddqd + np.abs(np.einsum("sik,sk->si", W, nf))
         + np.einsum("sik,k->si", np.abs(W), np.asarray(kp) * BOX[0] + d))
    diag = np.stack([W[:, 0, 0], W[:, 1, 1]], -1)
    off = np.stack([np.abs(W[:, 0, 1]), np.abs(W[:, 1, 0])], -1)
    return diag, off, a


def _own_lp(kp, c, eta, q2_points=Q2_POINTS, dq_points=DQ_POINTS):
    rows, rhs = [], []
    for arm, d in ARMS.values():
        diag, off, a = _reaching_rows(arm, d, kp, c, eta, q2_points, dq_points)
        rows += [np.stack([-diag[:, 0], off[:, 0]], -1), np.stack([off[:, 1], -diag[:, 1]], -1)]
        rhs += [-a[:, 0], -a[:, 1]]
    lp = linprog([1, 1], A_ub=np.concatenate(rows), b_ub=np.concatenate(rhs),
                 bounds=[(0, None)] * 2, method="highs")
    assert lp.status == 0
    return lp.x


def _own_slack(h, kp, c, q2_points, dq_points):
    out = []
    for arm, d in ARMS.values():
        diag, off, a = _reaching_rows(arm, d, kp, c, 0.0, q2_points, dq_points)
        out.append(np.min(diag * h - off * np.asarray(h)[::-1] - a, axis=0))
    return np.min(out, axis=0)


# ---- reaching: the LP re-solved here ---------------------------------------------------------


def test_h_is_the_least_pair_of_the_reaching_lp_solved_here(designed):
    law = designed.law
    eta = (BOX[1] + np.asarray(law.c) * BOX[0]) / DEFAULTS.reach_time      # the margin asked
    h_own = _own_lp(law.kp, law.c, eta)
    np.testing.assert_allclose(dz.least_h(designed.problem, law.kp, law.c, eta, DEFAULTS), h_own,
                               rtol=1e-7)
    # the written h is that least pair rounded up to 4 significant digits, no more
    assert np.all(np.asarray(law.h) >= h_own * (1 - 1e-9))
    assert np.all(np.asarray(law.h) <= h_own * (1 + 1.1e-3))
    assert designed.set_by["h"] == "reaching"


def test_written_h_meets_the_reaching_margin_on_the_grid_and_a_finer_one(designed):
    law = designed.law
    eta = (BOX[1] + np.asarray(law.c) * BOX[0]) / DEFAULTS.reach_time
    coarse = _own_slack(law.h, law.kp, law.c, Q2_POINTS, DQ_POINTS)
    assert np.all(coarse >= eta)
    # the binding states are the ends of the q2 range and the corners of the speed box: the
    # packaged grid (25 x 9 x 9) and one finer still read the same margin
    for fine in ((25, 9), (97, 33)):
        np.testing.assert_allclose(_own_slack(law.h, law.kp, law.c, *fine), coarse, rtol=1e-9)
    reach = designed.conditions[0]
    assert reach.name == "reaching" and reach.holds
    np.testing.assert_allclose(reach.value, coarse, rtol=1e-9)


def test_the_paper_gains_fail_the_reaching_condition_on_joint_1():
    """Equal gains fail joint 1 wherever m12 > m22 (docs/findings.md); the margin read here."""
    cond = dz.check_conditions(BASE, _problem(), DEFAULTS)[0]
    own = _own_slack(BASE.h, BASE.kp, BASE.c, Q2_POINTS, DQ_POINTS)
    np.testing.assert_allclose(cond.value, own, rtol=1e-9)
    assert not cond.holds and own[0] < 0 < own[1]


# ---- the sampled loop: python-control at the box's vertices and inside it --------------------


def _box(arm):
    """Assumption 1's box of the arm, by hand: M is affine in cos q2, so its ends are q2 = 0, pi."""
    M0, Mpi = _M(arm, 0.0), _M(arm, math.pi)
    lo, hi = np.minimum(M0, Mpi), np.maximum(M0, Mpi)
    return [(lo[0, 0], hi[0, 0]), (lo[0, 1], hi[0, 1]), (lo[1, 1], hi[1, 1])]


def _radius_ct(arm, M, K, T, delay):
    """Spectral radius of the sampled loop at one inertia: python-control's c2d and poles."""
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [np.zeros((2, 2)), -Mi @ np.diag(arm["v"])]])
    B = np.vstack([np.zeros((2, 2)), Mi])
    d = ct.c2d(ct.ss(A, B, np.eye(4), np.zeros((4, 2))), T, "zoh")
    Ad, Bd = np.asarray(d.A), np.asarray(d.B)
    L = Ad - Bd @ K if delay == 0 else np.block([[Ad, Bd], [-K, np.zeros((2, 2))]])
    poles = ct.ss(L, np.zeros((L.shape[0], 1)), np.zeros((1, L.shape[0])), 0, T).poles()
    return float(np.max(np.abs(poles)))


def _K(law, scale=1.0):
    kt = np.asarray(law.kp) + np.asarray(law.h) * np.asarray(law.c) / law.phi
    kd = np.asarray(law.h) / law.phi
    return scale * np.hstack([np.diag(kt), np.diag(kd)])


def _box_points(arm, n):
    axes = [np.unique(np.linspace(lo, hi, n)) for lo, hi in _box(arm)]
    return [np.array([[a, m], [m, d]]) for a, m, d in itertools.product(*axes)]


def test_sampled_loop_is_stable_with_the_gain_margin_at_vertices_and_random_inertias(designed):
    law, gm, T = designed.law, DEFAULTS.gain_margin, 1.0 / RATE
    rng = np.random.default_rng(7)
    for arm, _ in ARMS.values():
        box = _box(arm)
        vertices = _box_points(arm, 2)
        inside = [np.array([[a, m], [m, d]]) for a, m, d in
                  (rng.uniform([b[0] for b in box], [b[1] for b in box]) for _ in range(12))]
        for M in vertices + inside:
            assert _radius_ct(arm, M, _K(law, gm), T, DELAY) < 1.0
            assert _radius_ct(arm, M, _K(law), T, DELAY) < 1.0


def test_phi_is_the_thinnest_layer_with_that_margin(designed):
    """0.1 % thinner, the loop with the gains doubled is unstable at a point of the box grid."""
    law, gm, T = designed.law, DEFAULTS.gain_margin, 1.0 / RATE
    thinner = dataclasses.replace(law, phi=law.phi * (1 - 1e-3))
    worst = max(_radius_ct(arm, M, _K(thinner, gm), T, DELAY) for arm, _ in ARMS.values()
                for M in _box_points(arm, DEFAULTS.box_points))
    assert worst >= 1.0
    assert designed.set_by["phi"] == "sampled"
    cond = designed.conditions[2]
    assert cond.name == "sampled" and cond.holds and gm <= float(cond.value) < gm * 1.01


def test_the_paper_gains_are_unstable_at_1khz_with_the_delay_somewhere_in_the_box():
    cond = dz.check_conditions(BASE, _problem(), DEFAULTS)[2]
    assert not cond.holds and float(cond.value) < 1.0
    arm = ARMS["nominal"][0]
    assert max(_radius_ct(arm, M, _K(BASE), 1.0 / RATE, DELAY) for M in _box_points(arm, 2)) > 1.0


def test_box_gain_margin_is_the_factor_that_puts_a_pole_on_the_unit_circle(designed):
    law, T = designed.law, 1.0 / RATE
    gm = dz.box_gain_margin(law, designed.problem, DEFAULTS.box_points)
    pts = [(arm, M) for arm, _ in ARMS.values() for M in _box_points(arm, DEFAULTS.box_points)]
    assert max(_radius_ct(a, M, _K(law, gm * (1 - 1e-4)), T, DELAY) for a, M in pts) < 1.0
    assert max(_radius_ct(a, M, _K(law, gm * (1 + 1e-4)), T, DELAY) for a, M in pts) >= 1.0


def test_without_a_delay_the_layer_may_be_thinner():
    d0 = dz.design_gains(_problem(delay=0), BASE, DEFAULTS, certificate=False)
    d1 = dz.design_gains(_problem(delay=1), BASE, DEFAULTS, certificate=False)
    assert d0.law.phi < d1.law.phi
    arm = ARMS["nominal"][0]
    assert max(_radius_ct(arm, M, _K(d0.law, 2.0), 1e-3, 0) for M in _box_points(arm, 2)) < 1


# ---- the RK4 step ---------------------------------------------------------------------------


def _rk4_ok(law, dt):
    q2 = np.linspace(0.0, math.pi, 181)
    for arm, _ in ARMS.values():
        M = _M(arm, q2)
        Mi = np.linalg.inv(M)
        kt = np.diag(np.asarray(law.kp) + np.asarray(law.h) * np.asarray(law.c) / law.phi)
        kd = np.diag(np.asarray(law.h) / law.phi) + np.diag(arm["v"])
        A = np.zeros((q2.size, 4, 4))
        A[:, :2, 2:] = np.eye(2)
        A[:, 2:, :2] = -Mi @ kt
        A[:, 2:, 2:] = -Mi @ kd
        z = np.linalg.eigvals(A) * dt
        if np.any(np.abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24) > 1 + 1e-12):
            return False
    return True


def test_the_design_is_inside_the_rk4_limit_of_the_simulator(designed):
    assert _rk4_ok(designed.law, 1e-3)
    step = designed.conditions[3]
    assert step.name == "step" and step.holds and float(step.value) > 1


def test_at_10_khz_the_rk4_step_sets_phi():
    d = dz.design_gains(_problem(rate=10000.0), BASE, DEFAULTS, certificate=False)
    assert d.set_by["phi"] == "step"
    assert _rk4_ok(d.law, 1e-3)
    assert not _rk4_ok(dataclasses.replace(d.law, phi=d.law.phi * (1 - 2e-3)), 1e-3)


# ---- the torque limits and the infeasible requests ------------------------------------------


def test_a_torque_limit_that_fits_is_met_with_its_margin(designed):
    lim = (100.0, 30.0)
    d = dz.design_gains(_problem(torque_limit=lim), BASE, DEFAULTS, certificate=False)
    need = np.asarray(d.law.kp) * BOX[0] + np.asarray(d.law.h)
    cond = d.conditions[1]
    assert cond.asked and cond.holds and np.all(need <= lim)
    np.testing.assert_allclose(cond.value, np.asarray(lim) - need)
    assert d.law == designed.law          # the limit does not change the gains, it checks them


@pytest.mark.parametrize("kw, words", [
    ({"torque_limit": (13.0, 11.0)}, ("torque:", "joint 1", "over by")),
    ({"rate": 2.0}, ("sampled:", "2 Hz", "gain margin 2", "short by")),
    ({"plant": dataclasses.replace(PAPER.plant, m2=2.5)}, ("sampled:", "singular inertia")),
], ids=["torque", "rate too low", "singular box"])
def test_an_infeasible_request_is_one_line_naming_the_condition(kw, words):
    with pytest.raises(InfeasibleError) as exc:
        dz.design_gains(_problem(**kw), BASE, DEFAULTS, certificate=False)
    msg = str(exc.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg, (w, msg)


def test_the_torque_shortfall_is_the_one_computed_here():
    with pytest.raises(InfeasibleError, match=r"torque") as exc:
        dz.design_gains(_problem(torque_limit=(13.0, 11.0)), BASE, DEFAULTS, certificate=False)
    eta = (BOX[1] + np.asarray(BASE.c) * BOX[0]) / DEFAULTS.reach_time
    need = np.asarray(BASE.kp) * BOX[0] + _own_lp(BASE.kp, BASE.c, eta)
    over = [float(x) for x in re.findall(r"over by ([0-9.]+) N m", str(exc.value))]
    # the h of the message is the LP's rounded up to 4 significant digits
    np.testing.assert_allclose(over, need - (13.0, 11.0), rtol=0, atol=0.03)


# ---- what is kept, and the continuous law ----------------------------------------------------


def test_c_and_kp_are_the_data_folders_and_say_so(designed):
    assert designed.law.c == BASE.c and designed.law.kp == BASE.kp
    assert designed.set_by["c"] == designed.set_by["kp"] == "criterion"


def test_without_a_rate_the_sampled_condition_is_not_asked_and_phi_is_kept():
    d = dz.design_gains(_problem(rate=None, delay=None), BASE, DEFAULTS, certificate=False)
    sampled = d.conditions[2]
    assert not sampled.asked and "not asked" in sampled.text
    assert d.law.phi == BASE.phi and d.set_by["phi"] == "criterion"


def test_cover_nominal_designs_for_the_plant_alone():
    p = dz.design_problem(PAPER.plant, PAPER.reference, PAPER.scenarios, error_box=BOX,
                          rate=RATE, delay=DELAY, cover="nominal")
    assert len(p.cases) == 1 and p.cases[0].d_max == 0.0 and p.cases[0].plant == PAPER.plant
    d = dz.design_gains(p, BASE, dataclasses.replace(DEFAULTS, cover="nominal"),
                        certificate=False)
    # the ledger's least pair for this box without disturbance (docs/findings.md: 44.8, 8.75)
    # plus the reaching rate asked
    assert d.law.h[0] < 60 and d.law.h[1] < 15


# ---- re-simulated: the package simulator and scipy's solve_ivp -------------------------------


def test_from_the_edge_of_the_box_the_layer_is_reached_at_the_rate_asked(designed):
    """Continuous law, nominal arm, the 5 N m disturbance, started where |s| is largest."""
    law = designed.law
    sc = dataclasses.replace(PAPER.scenarios["disturbance"], duration=0.6, transient=0.1)
    qd, dqd, _ = PAPER.reference(np.array([0.0]))
    e0 = np.array([BOX[0], BOX[0]]) * 0.98
    de0 = np.array([BOX[1], BOX[1]]) * 0.98
    q0, dq0 = np.ravel(qd)[:2] - e0, np.ravel(dqd)[:2] - de0
    res = simulate(Row(PAPER.plant, law, sc), dt=1e-4, q0=q0, dq0=dq0)
    c = np.asarray(law.c)
    s = res.de[0] + c * res.e[0]
    sdot = res.dde[0] + c * res.de[0]
    eta = (BOX[1] + c * BOX[0]) / DEFAULTS.reach_time
    out = np.abs(s) > law.phi
    assert out[0].all()
    for j in range(2):
        assert np.all((s * sdot)[out[:, j], j] <= -eta[j] * np.abs(s[out[:, j], j]))
        assert np.argmax(~out[:, j]) * 1e-4 < DEFAULTS.reach_time
    ref = simulate_reference(Row(PAPER.plant, law, sc), q0=q0, dq0=dq0, t_eval=res.t,
                             rtol=1e-9, atol=1e-11)
    np.testing.assert_allclose(ref.y[:2].T, res.q[0], atol=1e-7)


def test_on_the_stated_hardware_the_design_settles_and_the_paper_gains_oscillate(designed):
    """1 kHz, one-sample delay, exact measurements: inside the layer after the transient."""
    from ptsmc.analysis.digital import sampled

    sc = sampled(dataclasses.replace(PAPER.scenarios["nominal"], duration=1.5, transient=0.5),
                 1.0 / RATE, DELAY)
    res = simulate([Row(PAPER.plant, designed.law, sc), Row(PAPER.plant, BASE, sc)],
                   dt=1.0 / (4 * RATE))
    late = res.t > 0.5
    for i, law in enumerate((designed.law, BASE)):
        s = res.de[i] + np.asarray(law.c) * res.e[i]
        inside = np.all(np.abs(s[late]) <= law.phi)
        assert inside == (i == 0)
    ref = simulate_reference(Row(PAPER.plant, designed.law, sc), duration=0.3)
    np.testing.assert_allclose(ref.y[:2].T, res.q[0][: ref.t.size * 4: 4], atol=1e-8)


# ---- bad input ------------------------------------------------------------------------------


@pytest.mark.parametrize("kw, exc, facts", [
    ({"rate": 0.0}, InputError, ("rate", "> 0", "0.0")),
    ({"rate": -5.0}, InputError, ("rate", "> 0", "-5.0")),
    ({"rate": math.nan}, InputError, ("rate", "finite", "nan")),
    ({"rate": math.inf}, InputError, ("rate", "finite", "inf")),
    ({"rate": "fast"}, InputTypeError, ("rate", "a number", "'fast'")),
    ({"delay": 2}, InputError, ("delay", "0 or 1", "2")),
    ({"delay": True}, InputTypeError, ("delay", "0 or 1", "True")),
    ({"delay": 1.0}, InputTypeError, ("delay", "0 or 1", "1.0")),
    ({"delay": None}, InputError, ("rate needs delay", "0 or 1")),
    ({"rate": None, "delay": 1}, InputError, ("delay = 1", "sample rate")),
    ({"error_box": (0.0, 0.5)}, InputError, ("error_box[0]", "> 0", "0.0")),
    ({"error_box": (0.05, math.nan)}, InputError, ("error_box[1]", "finite", "nan")),
    ({"error_box": (0.05, 0.5, 1.0)}, InputError, ("error_box", "a pair", "(3,)")),
    ({"torque_limit": (0.0, 5.0)}, InputError, ("torque_limit[0]", "> 0", "0.0")),
    ({"torque_limit": (5.0, -1.0)}, InputError, ("torque_limit[1]", "> 0", "-1.0")),
    ({"cover": "all"}, InputError, ("cover", "'scenarios' or 'nominal'", "'all'")),
], ids=lambda x: str(x))
def test_bad_problems_name_the_argument(kw, exc, facts):
    with pytest.raises(exc, match=mentions(*facts)):
        _problem(**kw)


def test_bad_arguments_of_the_design_name_their_type():
    p = _problem()
    with pytest.raises(InputTypeError, match=mentions("problem", "DesignProblem", "str")):
        dz.design_gains("p", BASE, DEFAULTS)
    with pytest.raises(InputTypeError, match=mentions("base", "ProposedController",
                                                      "ComputedTorqueController")):
        dz.design_gains(p, PAPER.controllers["ctc"], DEFAULTS)
    with pytest.raises(InputTypeError, match=mentions("defaults", "DesignDefaults", "dict")):
        dz.design_gains(p, BASE, {})
    with pytest.raises(InputTypeError, match=mentions("law", "ProposedController",
                                                      "SlidingModeController")):
        dz.check_conditions(PAPER.controllers["smc"], p, DEFAULTS)
    with pytest.raises(InputError, match=mentions("sample rate", "problem.rate is None")):
        dz.box_gain_margin(BASE, _problem(rate=None, delay=None), 3)


@pytest.mark.parametrize("field, value, facts", [
    ("c", "free", ("c", "'keep' or a number", "'free'")), ("kp", -1.0, ("kp[0]", ">= 0", "-1.0")),
    ("cover", "some", ("cover", "'scenarios' or 'nominal'", "'some'")),
    ("reach_time", 0.0, ("reach_time", "> 0", "0.0")),
    ("gain_margin", 0.5, ("gain_margin", ">= 1", "0.5")),
    ("box_points", 1, ("box_points", "2..1001", "1")), ("digits", 1, ("digits", "2..17", "1")),
    ("kp_grid", [], ("kp_grid", "non-empty", "[]")),
    ("kp_grid", [1.0, -2.0], ("kp_grid", ">= 0", "[1.0, -2.0]")),
    ("gamma_rtol", 1.0, ("gamma_rtol", "[0, 1)", "1.0")),
    ("phi_continuous", 0.0, ("phi_continuous", "> 0", "0.0")),
], ids=lambda x: str(x))
def test_bad_defaults_name_the_key(field, value, facts):
    with pytest.raises(InputError, match=mentions(*facts)):
        dataclasses.replace(DEFAULTS, **{field: value})


def _design_file_with(tmp_path, old: str, new: str):
    text = (packaged_data_folder() / dz.DESIGN_FILE).read_text()
    assert old in text
    (tmp_path / dz.DESIGN_FILE).write_text(text.replace(old, new, 1))
    return tmp_path


@pytest.mark.parametrize("old, new, match", [
    ("gain_margin = {value = 2.0,", "gain_margin = {value = 0.5,", r"\[margins\] gain_margin"),
    ("[grids]", "[grids]\nextra = {value = 1, unit = \"\", reason = \"x\"}", r"unknown key.*extra"),
    ("[margins]", "[margin]", r"unknown key"),
    ("digits = {value = 4, unit = \"\", reason = \"",
     "digits = {value = 4, unit = \"\", reason = \" \" , x = \"", r"digits"),
])
def test_a_bad_design_file_is_a_data_error_naming_file_and_key(tmp_path, old, new, match):
    folder = _design_file_with(tmp_path, old, new)
    with pytest.raises(DataError, match=match) as exc:
        dz.load_design_defaults(folder)
    assert str(folder / dz.DESIGN_FILE) in str(exc.value)


def test_an_empty_reason_is_refused(tmp_path):
    text = (packaged_data_folder() / dz.DESIGN_FILE).read_text()
    start = text.index('reach_time = {value = 1.0, unit = "s", reason = "') + len(
        'reach_time = {value = 1.0, unit = "s", reason = "')
    end = text.index('"}', start)
    (tmp_path / dz.DESIGN_FILE).write_text(text[:start] + text[end:])
    with pytest.raises(DataError, match=r"\[margins\] reach_time: reason must be a non-empty"):
        dz.load_design_defaults(tmp_path)


def test_the_packaged_defaults_are_read_where_a_folder_has_none(tmp_path):
    assert dz.load_design_defaults(tmp_path) == dz.load_design_defaults()
    assert dz.load_design_defaults(tmp_path).source.endswith("design.toml")


def test_the_problem_and_the_grids_name_a_wrong_argument():
    kw = {"error_box": (0.05, 0.5), "rate": 1000.0, "delay": 1}
    with pytest.raises(InputTypeError, match=mentions("plant", "Plant", "str")):
        dz.design_problem("arm", PAPER.reference, PAPER.paper_scenarios, **kw)
    with pytest.raises(InputTypeError, match=mentions("reference", "Reference", "NoneType")):
        dz.design_problem(PAPER.plant, None, PAPER.paper_scenarios, **kw)
    with pytest.raises(InputError, match=mentions("scenarios", "non-empty")):
        dz.design_problem(PAPER.plant, PAPER.reference, {}, **kw)
    with pytest.raises(InputTypeError, match=mentions("scenarios['x']", "Scenario", "int")):
        dz.design_problem(PAPER.plant, PAPER.reference, {"x": 3}, **kw)
    with pytest.raises(InputTypeError, match=mentions("bounds", "InertiaBounds", "tuple")):
        dz.inertia_box_grid((10.0, 14.0), 3)
    with pytest.raises(InputError, match=mentions("condition", "'sampled' or 'step'", "'torque'")):
        dz.thinnest_phi(BASE, _problem(), DEFAULTS, "torque")
    with pytest.raises(InputTypeError, match=mentions("kp_grid", "numbers", "3")):
        dataclasses.replace(DEFAULTS, kp_grid=3)
    for grid in (["0", "5"], [True, False], "05", [[0.0, 5.0]]):   # not read as numbers
        with pytest.raises(InputTypeError, match=mentions("kp_grid", "numbers")):
            dataclasses.replace(DEFAULTS, kp_grid=grid)


def test_a_design_file_without_a_table_is_a_data_error(tmp_path):
    (tmp_path / dz.DESIGN_FILE).write_text("")
    with pytest.raises(DataError, match=mentions(dz.DESIGN_FILE, "missing table")):
        dz.load_design_defaults(tmp_path)


def test_the_design_report_names_a_wrong_argument(tmp_path):
    from ptsmc.audit import design_report as dr
    with pytest.raises(InputTypeError, match=mentions("defaults", "DesignDefaults", "dict")):
        dr.design_for(PAPER, rate=1000.0, delay=1, defaults={})
    with pytest.raises(InputTypeError, match=mentions("design", "GainDesign", "str")):
        dr.design_comparison(PAPER, "design")
    with pytest.raises(InputTypeError, match=mentions("design", "GainDesign", "str")):
        dr.rate_tradeoff(PAPER, "design", [1000.0])
    with pytest.raises(OutputError, match=mentions("--out", dr.GAINS_NAME, "other.toml")):
        dr.write_design(tmp_path / "other.toml", None, PAPER)
    assert not (tmp_path / "other.toml").exists()
