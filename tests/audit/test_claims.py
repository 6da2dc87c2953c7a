"""Tests of ptsmc.claims: the verdict logic on constructed inputs, the index, the real ledger."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ptsmc.audit import evidence
from ptsmc.audit import ledger as claims
from ptsmc.audit.claims import paper_registry
from ptsmc.audit.ledger import Comparison, Evidence, RunView, Thresholds
from ptsmc.simulation.metrics import METRIC_NAMES

CTRLS = ("proposed", "ctc", "smc", "pdsmc")
SCENS = ("nominal", "uncertainty", "noise", "disturbance")
LABELS = tuple((c, s) for c in CTRLS for s in SCENS)


def make_view(seed=0, dt=1e-3, **values) -> RunView:
    """A run built by hand: every metric 1.0 unless ``values[(metric, ctrl, scen)] = (j1, j2)``."""
    met = {m: np.ones((len(LABELS), 2)) for m in (*METRIC_NAMES, "chattering_bw")}
    for key, v in values.items():
        m, c, s = key.split("__")
        met[m][LABELS.index((c, s))] = v
    t = np.linspace(0.0, 2.0, 201)
    e = np.zeros((len(LABELS), t.size, 2))
    return RunView(LABELS, met, t, e, 1.0, dt, seed, np.zeros(len(LABELS), bool))


def ledger_of(views, keys=None, **kw):
    evs = [v if isinstance(v, Evidence) else Evidence(v) for v in views]
    reg = paper_registry() if keys is None else {k: paper_registry()[k] for k in keys}
    return {c.key: c for c in claims.build_ledger(evs, registry=reg, **kw)}


# ---- the aggregation rule --------------------------------------------------------------------


@pytest.mark.parametrize("outcomes, verdict", [
    ({(0, 1e-3): True, (1, 1e-3): True, (0, 5e-4): True, (1, 5e-4): True}, "supported"),
    ({(0, 1e-3): False, (1, 1e-3): False, (0, 5e-4): False, (1, 5e-4): False}, "refuted"),
    ({(0, 1e-3): True, (1, 1e-3): False, (0, 5e-4): True, (1, 5e-4): False}, "depends on seed"),
    ({(0, 1e-3): True, (1, 1e-3): True, (0, 5e-4): False, (1, 5e-4): False}, "depends on step"),
    ({(0, 1e-3): True, (1, 1e-3): False, (0, 5e-4): False, (1, 5e-4): False},
     "depends on seed and step"),
    ({(0, 1e-3): None, (1, 1e-3): True}, "supported"),
    ({(0, 1e-3): None}, "not checked"),
], ids=["all", "none", "seed", "step", "both", "unchecked-ignored", "unchecked"])
def test_aggregate(outcomes, verdict):
    assert claims.aggregate(outcomes) == verdict


def test_one_of_six_comparisons_is_refuted_not_partly_supported():
    # noise_smoother: each other controller / proposed >= 2 on both links (6 comparisons);
    # proposed is 2x smoother than CTC on link 1 only
    view = make_view(**{"chattering_bw__proposed__noise": (1.0, 1.0),
                        "chattering_bw__ctc__noise": (5.0, 1.0)})
    c = ledger_of([view], ["noise_smoother"])["noise_smoother"]
    assert c.verdict == "refuted" and "partly supported" not in claims.VERDICTS
    assert [s.n_hold for s in c.comparisons] == [1, 0, 0, 0, 0, 0]
    good = make_view(**{f"chattering_bw__{n}__noise": (3.0, 3.0) for n in CTRLS[1:]})
    assert ledger_of([good], ["noise_smoother"])["noise_smoother"].verdict == "supported"


def test_verdict_depends_on_seed_and_reports_the_spread():
    runs = [make_view(seed=k, **{"rms__proposed__disturbance": (2e-3 if k == 3 else 1e-4, 1e-4)})
            for k in range(5)]
    c = ledger_of(runs, ["dist_accuracy"])["dist_accuracy"]
    assert c.verdict == "depends on seed" and (c.n_hold, c.n_runs) == (4, 5)
    s = c.comparisons[0]
    assert (s.low, s.high, s.n_hold, s.verdict) == (1e-4, 2e-3, 4, "depends on seed")
    assert c.comparisons[1].verdict == "supported"


def test_verdict_depends_on_step_like_a_1_over_dt_index():
    # the sampled-torque index of a switching law doubles when dt halves; the filtered one does not
    runs = []
    for dt in (1e-3, 5e-4, 2.5e-4):
        for k in range(2):
            runs.append(make_view(seed=k, dt=dt, **{
                "chattering__pdsmc__noise": (4.0e3 * 1e-3 / dt,) * 2,
                "chattering__pdsmc__nominal": (4.0e3 * 1e-3 / dt,) * 2,
                "chattering_bw__pdsmc__nominal": (2.0e3, 2.0e3),
                "chattering_bw__pdsmc__noise": (2.1e3, 2.1e3),
                "chattering__proposed__nominal": (1.0e3, 1.0e3),
                "chattering_bw__proposed__nominal": (10.0, 10.0)}))
    led = ledger_of(runs, ["sat_avoids_chattering"])
    c = led["sat_avoids_chattering"]
    # new index: nominal passes (200x), uncertainty/disturbance rows are all 1.0 -> fail: refuted
    assert c.verdict == "refuted"
    only_nominal = {"k": claims.ClaimSpec(
        "k", "x", "claim", "metric", lambda th: "rule",
        lambda ev, th: [Comparison("PD-SMC / proposed", ev.chat("pdsmc", "nominal")[0]
                                   / ev.chat("proposed", "nominal")[0], ">=", 10.0)],
        chattering=True)}
    c = {x.key: x for x in claims.build_ledger([Evidence(v) for v in runs],
                                                registry=only_nominal)}["k"]
    # new index 200 everywhere -> supported; old index 4, 8, 16 -> fails at 1 ms only
    assert c.verdict == "supported" and c.old_index_verdict == "depends on step"


def test_old_index_flag_in_the_text():
    view = make_view(**{"chattering_bw__ctc__noise": (50.0, 50.0),
                        "chattering__ctc__noise": (2.0, 2.0)})
    led = ledger_of([view], ["noise_ctc_sensitive"])
    c = led["noise_ctc_sensitive"]
    assert c.verdict == "supported" and c.old_index_verdict == "refuted"
    assert "refuted (CHANGED)" in claims.format_ledger(list(led.values()))


def test_recovery_compared_only_where_a_transient_is_visible():
    view = make_view()
    view.e[:, :, 0] = 0.0
    i, j = LABELS.index(("ctc", "uncertainty")), LABELS.index(("smc", "uncertainty"))
    t = view.t
    for k in range(len(LABELS)):                     # every controller: a 5 mrad peak on link 1
        view.e[k, :, 0] = 5e-3 * np.exp(-3 * t)
    view.e[i, :, 0] = 5e-3 * np.exp(-30 * t)         # CTC recovers fastest
    view.e[j, :, 1] = 1e-4                           # link 2: nothing visible
    c = ledger_of([view], ["unc_ctc_fastest"])["unc_ctc_fastest"]
    assert c.verdict == "supported" and len(c.comparisons) == 1
    assert "link 1" in c.comparisons[0].label
    # recovery to 10 %: ln(10)/30 = 0.0768 s (grid 0.01 s -> 0.08) vs ln(10)/3 = 0.768 (-> 0.77)
    assert c.comparisons[0].value == pytest.approx(0.08 / 0.77, rel=1e-9)
    hidden = ledger_of([view], ["unc_ctc_fastest"], thresholds=Thresholds(negligible_error=1.0))
    assert hidden["unc_ctc_fastest"].verdict == "not checked"


def test_model_free_needs_the_experiment_and_counts_a_diverged_arm():
    labels = (("proposed", "nominal"), ("proposed", "mass x1.5"), ("ctc", "mass x1.5"))
    met = {m: np.full((3, 2), 1e-4) for m in (*METRIC_NAMES, "chattering_bw")}
    arms = RunView(labels, met, np.zeros(0), np.zeros((3, 0, 2)), 1.0, 1e-3, 0,
                   np.array([False, False, True]))
    c = ledger_of([Evidence(make_view(), arms)], ["model_free"])["model_free"]
    assert c.verdict == "supported" and len(c.comparisons) == 2      # CTC rows are not judged
    failed = RunView(labels, met, arms.t, arms.e, 1.0, 1e-3, 0, np.array([False, True, False]))
    c = ledger_of([Evidence(make_view(), failed)], ["model_free"])["model_free"]
    assert c.verdict == "refuted" and c.comparisons[0].value == math.inf
    c = ledger_of([make_view()], ["model_free"])["model_free"]
    assert c.verdict == "not checked" and "not run" in c.note


def test_design_claims_from_extras():
    from types import SimpleNamespace as NS
    extras = {"kp": (5.0, 5.0), "paper_lmi_status": "infeasible",
              "condition18": NS(h_required=np.array([np.inf, np.inf]), h=np.array([55.0, 55.0])),
              "reaching": NS(h=np.array([55.0, 55.0]), h_least=np.array([44.8, 8.8]),
                             margin=np.array([-8.0, 60.0])),
              "condition18_runs": {"nominal": NS(h_required=np.array([43.1, 15.9]))}}
    led = ledger_of([make_view(), make_view(seed=1)], ["kp_from_lmi", "h_satisfies_18",
                                                         "h_reaches"], extras=extras)
    assert all(c.verdict == "refuted" and c.n_runs == 1 for c in led.values())   # once, not per run
    assert [s.n_hold for s in led["h_reaches"].comparisons] == [0, 1]
    assert "43.1, 15.9" in led["h_satisfies_18"].note and "circular" in led["h_satisfies_18"].note
    # trace(A_new) = 0: never Hurwitz. kp = 0: every eigenvalue 0 (hand), so max Re = 0, not < 0
    ok = dict(extras, kp=(0.0, 0.0), paper_lmi_status="optimal")
    c = ledger_of([make_view()], ["kp_from_lmi"], extras=ok)["kp_from_lmi"]
    assert c.comparisons[0].value == 0.0 and c.comparisons[1].n_hold == 1
    assert c.verdict == "refuted"
    assert ledger_of([make_view()], ["h_reaches"])["h_reaches"].verdict == "not checked"


# ---- the registry, thresholds, comparisons ---------------------------------------------------


def test_registry_can_be_extended_from_another_module():
    reg = paper_registry()
    spec = claims.ClaimSpec(
        "digital_1khz", "Remark 3", "The gains can be implemented at 1 kHz.",
        "spectral radius [-]", lambda th: "rho < 1",
        lambda ev, th: [Comparison("rho at 1 kHz", ev.need("digital_rho"), "<", 1.0)],
        scope="design")
    claims.register(spec, reg)
    with pytest.raises(ValueError, match="already registered"):
        claims.register(spec, reg)
    assert "digital_1khz" not in paper_registry()
    led = {c.key: c for c in claims.build_ledger([Evidence(make_view())], registry=reg,
                                                  extras={"digital_rho": 1.24})}
    assert led["digital_1khz"].verdict == "refuted"
    led = {c.key: c for c in claims.build_ledger([Evidence(make_view())], registry=reg)}
    assert led["digital_1khz"].verdict == "not checked" and "digital_rho" in led["digital_1khz"].note


def test_thresholds_and_comparison_validation():
    assert Thresholds().significant == 2.0
    with pytest.raises(ValueError, match="significant must be > 1"):
        Thresholds(significant=1.0)
    with pytest.raises(ValueError, match="negligible_error must be a finite number"):
        Thresholds(negligible_error=float("nan"))
    with pytest.raises(ValueError, match="op must be one of"):
        Comparison("x", 1.0, "==", 1.0)
    with pytest.raises(ValueError, match="must not be NaN"):
        Comparison("x", float("nan"), "<", 1.0)
    assert Comparison("x", math.inf, ">=", 2.0).holds and not Comparison("x", 1, "<", 1).holds
    with pytest.raises(ValueError, match="runs must be a non-empty sequence of Evidence"):
        claims.build_ledger([], registry={})
    with pytest.raises(ValueError, match="scope must be"):
        claims.ClaimSpec("k", "s", "c", "m", str, str, scope="sometimes")


def test_thresholds_change_the_verdict():
    view = make_view(**{f"rms__{c}__uncertainty": (5e-4, 5e-4) for c in CTRLS})
    assert ledger_of([view], ["unc_steady_state"])["unc_steady_state"].verdict == "supported"
    strict = ledger_of([view], ["unc_steady_state"], thresholds=Thresholds(negligible_error=1e-4))
    assert strict["unc_steady_state"].verdict == "refuted"


# ---- the step-independent chattering index -----------------------------------------------------


def test_filtered_variation_hand_computed():
    dt, f = 1e-3, 50.0
    a = math.exp(-dt * 2 * math.pi * f)
    # a unit step after the first sample: y = 0, 0, 1 - a, 1 - a^2, ... (monotone):
    # total variation 1 - a^(K-1) over K dt
    K = 10
    tau = np.zeros((K + 1, 2))
    tau[1:, 0] = 1.0
    tv = evidence.filtered_variation(tau, dt, f)
    assert tv[0] == pytest.approx((1 - a ** (K - 1)) / (K * dt), rel=1e-12) and tv[1] == 0.0


@pytest.mark.parametrize("dt", [1e-3, 2.5e-4, 1e-5])
def test_filtered_variation_of_switching_is_step_independent(dt):
    # +-K at every sample: steady ripple 2K(1-a)/(1+a) per sample (hand, from the fixed point
    # y_A = -K(1-a)/(1+a)); per second -> K / T_a = 2 pi f K as dt -> 0, while the sampled
    # index 2K/dt grows without bound.
    K, f, dur = 10.0, 50.0, 1.0
    n = int(round(dur / dt))
    tau = np.where(np.arange(n + 1) % 2 == 0, K, -K)[:, None] * np.ones(2)
    a = math.exp(-dt * 2 * math.pi * f)
    tv = evidence.filtered_variation(tau, dt, f)
    assert tv[0] == pytest.approx(2 * K * (1 - a) / (1 + a) / dt, rel=2e-2)
    assert tv[0] == pytest.approx(2 * math.pi * f * K, rel=0.04)
    sampled = np.abs(np.diff(tau[:, 0])).sum() / dur
    assert sampled == pytest.approx(2 * K / dt, rel=1e-9)


def test_filtered_variation_bad_input():
    with pytest.raises(ValueError, match="tau must have shape"):
        evidence.filtered_variation(np.zeros((1, 2)), 1e-3, 50.0)
    with pytest.raises(ValueError, match="bandwidth must be a finite number > 0"):
        evidence.filtered_variation(np.zeros((3, 2)), 1e-3, 0.0)
    with pytest.raises(ValueError, match="tau must be finite"):
        evidence.filtered_variation(np.full((3, 2), np.nan), 1e-3, 50.0)


def test_recovery_time():
    t = np.linspace(0, 1, 101)
    e = np.column_stack([np.exp(-10 * t), np.ones_like(t)])
    rec = evidence.recovery_time(t, e)
    assert rec[0] == pytest.approx(0.24, abs=0.011)      # ln(10)/10 = 0.23 on a 0.01 s grid
    assert rec[1] == np.inf


# ---- the real ledger -------------------------------------------------------------------------


@pytest.fixture(scope="module")
def runs(plant, controllers, scenarios):
    return evidence.ledger_runs(plant, controllers, scenarios, n_seeds=5)


def test_ledger_runs_cover_seeds_and_steps(runs):
    keys = [(r.paper.seed, r.paper.dt) for r in runs]
    assert sorted(set(keys)) == sorted((k, dt) for k in range(5) for dt in (1e-3, 5e-4, 2.5e-4))
    assert runs[0].paper.dt == 1e-3 and runs[0].paper.seed == 0
    # noise-free rows do not depend on the realisation, noise rows do
    a, b = runs[0].paper, runs[1].paper
    np.testing.assert_array_equal(a.m("rms", "ctc", "nominal"), b.m("rms", "ctc", "nominal"))
    assert not np.array_equal(a.m("rms", "ctc", "noise"), b.m("rms", "ctc", "noise"))
    assert runs[0].arms is not None and runs[-1].arms is None          # arms at dt and dt/2 only


def test_filtered_index_converges_while_the_old_one_doubles(runs):
    by_dt = {r.paper.dt: r.paper for r in runs if r.paper.seed == 0}
    old = [by_dt[d].m("chattering", "pdsmc", "nominal")[0] for d in (1e-3, 5e-4, 2.5e-4)]
    new = [by_dt[d].m("chattering_bw", "pdsmc", "nominal")[0] for d in (1e-3, 5e-4, 2.5e-4)]
    assert old[1] / old[0] > 1.8 and old[2] / old[1] > 1.8          # ~ 1/dt
    assert new[2] / new[1] < new[1] / new[0] < 1.3                   # increments shrink
    # a first-order low-pass (positive impulse response) never increases total variation
    for r in runs[:: 5]:
        assert np.all(r.paper.metrics["chattering_bw"] <= r.paper.metrics["chattering"] * (1 + 1e-12))
    # a smooth torque: both indices agree (proposed, nominal)
    p = by_dt[1e-3]
    np.testing.assert_allclose(p.m("chattering_bw", "proposed", "nominal"),
                               p.m("chattering", "proposed", "nominal"), rtol=0.05)


def test_paper_ledger_verdicts(runs, plant, controllers, reference):
    from ptsmc.analysis.theorem1 import condition18_grid, reaching_lp
    law = controllers["proposed"]
    led = {c.key: c for c in claims.build_ledger(runs, registry=paper_registry(), extras={
        "kp": law.kp, "paper_lmi_status": "infeasible",
        "condition18": condition18_grid(plant, h=law.h, kp=law.kp, c=law.c, reference=reference),
        "reaching": reaching_lp(plant, h=law.h, kp=law.kp, c=law.c, reference=reference)})}
    assert all(c.verdict in claims.VERDICTS for c in led.values())
    assert led["kp_from_lmi"].verdict == "refuted"            # A_new is never Hurwitz
    assert led["h_satisfies_18"].verdict == "refuted"         # the chain's least h is infinite
    assert led["h_reaches"].verdict == "refuted"              # (55, 55) fails the sharper LP
    assert led["unc_ctc_fastest"].n_runs == 15
    mf = led["model_free"]
    failing = {s.label for s in mf.comparisons if s.n_hold == 0}
    if "vertical plane" in evidence.model_free_arms(plant):
        # the 10 horizontal arms pass, the vertical one fails. Hand: holding the arm at
        # qd(0) = (0.3, 0.4) needs G1 = 11 g cos 0.3 + g cos 0.7 = 110.5 N m > h1 + kp1 |e1|
        # unless |e1| > (110.5 - 55) / 5 = 11 rad: the law cannot hold it near the reference.
        import dataclasses
        g1 = dataclasses.replace(plant, gravity=9.81).gravity_torque(np.array([0.3, 0.4]))[0]
        assert g1 == pytest.approx(11 * 9.81 * np.cos(0.3) + 9.81 * np.cos(0.7), rel=1e-12)
        assert g1 > 55
        assert mf.verdict == "refuted" and failing == {"vertical plane, link 1 [rad]",
                                                        "vertical plane, link 2 [rad]"}
        assert len(mf.comparisons) == 22 and mf.n_runs == 10     # 11 arms x 2 links; dt, dt/2
    else:   # a plant without a gravity term: the ten horizontal arms, all within 1 mrad
        assert mf.verdict == "supported" and not failing and len(mf.comparisons) == 20
    text = claims.format_ledger(list(led.values()))
    assert text.splitlines()[-1].startswith("summary: ")


def test_check_verdicts():
    led = list(ledger_of([make_view()], ["dist_accuracy", "model_free"]).values())
    claims.check_verdicts(led, refuted="dist_accuracy", not_checked=["model_free"])
    with pytest.raises(AssertionError, match="claim verdicts differ: dist_accuracy: expected "
                                             "'supported', got 'refuted'$"):
        claims.check_verdicts(led, supported=("dist_accuracy",))
    with pytest.raises(ValueError, match="verdict keyword must be one of supported, refuted, "
                                         "depends_on_seed"):
        claims.check_verdicts(led, partly_supported=("dist_accuracy",))
    with pytest.raises(ValueError, match=r"claim key\(s\) not in the ledger: 'no_such_claim'"):
        claims.check_verdicts(led, supported=("no_such_claim",))


def test_ledger_runs_batches_seeds_into_one_call_per_step(plant, controllers, scenarios,
                                                          monkeypatch):
    from ptsmc.simulation import simulate as sim

    calls = []
    real = sim.simulate

    def counting(rows, **kw):
        calls.append((len(rows), kw["dt"]))
        return real(rows, **kw)

    monkeypatch.setattr(sim, "simulate", counting)
    runs = evidence.ledger_runs(plant, controllers, scenarios, n_seeds=6, refinements=(1, 2),
                              arms={"nominal": plant})
    assert len(runs) == 12
    # one paper batch per step (4 controllers x (3 noise-free + 6 noise rows)), one arm batch per step
    assert calls == [(36, 1e-3), (3, 1e-3), (36, 5e-4), (3, 5e-4)]


def test_ledger_runs_bad_input(plant, controllers, scenarios):
    with pytest.raises(ValueError, match="n_seeds must be an integer >= 1"):
        evidence.ledger_runs(plant, controllers, scenarios, n_seeds=0)
    with pytest.raises(ValueError, match="refinements must be distinct integers >= 1"):
        evidence.ledger_runs(plant, controllers, scenarios, refinements=(1, 1))
    with pytest.raises(ValueError, match="ledger_runs needs pdsmc"):
        evidence.ledger_runs(plant, {k: v for k, v in controllers.items() if k != "pdsmc"}, scenarios)
