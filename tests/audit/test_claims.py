"""Tests of the claims ledger: the verdict logic on constructed inputs, the thresholds file, the
chattering index, and the real ledger checked against hand derivations."""

from __future__ import annotations

import dataclasses
import math
import tomllib

import numpy as np
import pytest
from helpers import mentions

from ptsmc.audit import evidence
from ptsmc.audit import ledger as claims
from ptsmc.audit.claims import EXTENSION_CLAIMS, PAPER_CLAIMS, paper_registry
from ptsmc.audit.ledger import Comparison, Evidence, RunView, Thresholds
from ptsmc.errors import DataError, InputError, InputTypeError
from ptsmc.problem.dataset import DATA_FILES, OPTIONAL_FILES, packaged_data_folder
from ptsmc.simulation.metrics import METRIC_NAMES

CTRLS = ("proposed", "ctc", "smc", "pdsmc")
SCENS = ("nominal", "uncertainty", "noise", "disturbance")
LABELS = (tuple((c, s) for c in CTRLS for s in SCENS)
          + tuple((evidence.SGN_LABEL, s) for s in ("nominal", "uncertainty", "disturbance")))
TH = Thresholds.from_data()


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
    kw.setdefault("thresholds", TH)
    return {c.key: c for c in claims.build_ledger(evs, registry=reg, **kw)}


def spec(key="k", evaluate=None, **kw):
    """A claim of one comparison ``value >= 2`` (value from ``extras['v']``)."""
    ev = evaluate or (lambda e, th: [Comparison("v", e.need("v"), ">=", 2.0)])
    kw.setdefault("quote", "a sentence of the paper")
    return claims.ClaimSpec(key, "x", "claim", "metric", lambda th: "rule", ev, **kw)


# ---- the aggregation rule --------------------------------------------------------------------


@pytest.mark.parametrize("outcomes, sufficient, verdict", [
    ({(0, 1e-3): True, (1, 1e-3): True, (0, 5e-4): True, (1, 5e-4): True}, False, "supported"),
    ({(0, 1e-3): False, (1, 1e-3): False, (0, 5e-4): False, (1, 5e-4): False}, False, "refuted"),
    ({(0, 1e-3): False, (1, 1e-3): False}, True, "not established"),
    ({(0, 1e-3): True}, True, "supported"),
    ({(0, 1e-3): True, (1, 1e-3): False, (0, 5e-4): True, (1, 5e-4): False}, False,
     "depends on seed"),
    ({(0, 1e-3): True, (1, 1e-3): True, (0, 5e-4): False, (1, 5e-4): False}, False,
     "depends on step"),
    ({(0, 1e-3): True, (1, 1e-3): False, (0, 5e-4): False, (1, 5e-4): False}, False,
     "depends on seed and step"),
    ({(0, 1e-3): None, (1, 1e-3): True}, False, "supported"),
    ({(0, 1e-3): None}, False, "not checked"),
], ids=["all", "none", "sufficient-fails", "sufficient-holds", "seed", "step", "both",
        "unchecked-ignored", "unchecked"])
def test_aggregate(outcomes, sufficient, verdict):
    assert claims.aggregate(outcomes, sufficient) == verdict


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
    assert c.comparisons[1].verdict == "supported" and c.margin is None


def test_verdict_depends_on_step_like_a_1_over_dt_index():
    # the sampled-torque index of a switching law doubles when dt halves; the filtered one does not
    runs = [make_view(seed=k, dt=dt, **{"chattering__pdsmc__nominal": (4.0e3 * 1e-3 / dt,) * 2,
                                        "chattering__proposed__nominal": (1.0e3, 1.0e3),
                                        "chattering_bw__pdsmc__nominal": (2.0e3, 2.0e3),
                                        "chattering_bw__proposed__nominal": (10.0, 10.0)})
            for dt in (1e-3, 5e-4, 2.5e-4) for k in range(2)]
    only_nominal = {"k": spec(evaluate=lambda ev, th: [
        Comparison("PD-SMC / proposed", ev.chat("pdsmc", "nominal")[0]
                   / ev.chat("proposed", "nominal")[0], ">=", 10.0)], chattering=True)}
    c = {x.key: x for x in claims.build_ledger([Evidence(v) for v in runs], registry=only_nominal,
                                                thresholds=TH)}["k"]
    # filtered index 200 everywhere -> supported; sampled index 4, 8, 16 -> fails at 1 ms only
    assert c.verdict == "supported" and c.old_index_verdict == "depends on step"
    assert c.margin == pytest.approx(20.0)                         # 200 against 10


def test_old_index_flag_in_the_text():
    view = make_view(**{"chattering_bw__ctc__noise": (50.0, 50.0),
                        "chattering__ctc__noise": (2.0, 2.0)})
    led = ledger_of([view], ["noise_ctc_sensitive"])
    c = led["noise_ctc_sensitive"]
    assert c.verdict == "supported" and c.old_index_verdict == "refuted"
    assert "refuted (CHANGED)" in claims.format_ledger(list(led.values()))


def test_margin_by_hand():
    # supported: the smallest factor value / limit over comparisons and runs
    both = {"k": spec(evaluate=lambda ev, th: [Comparison("a", ev.need("a"), ">=", 2.0),
                                               Comparison("b", ev.need("b"), "<", 1.0)])}
    runs = [Evidence(make_view(seed=k)) for k in range(2)]
    c = claims.build_ledger(runs, registry=both, thresholds=TH, extras={"a": 6.0, "b": 0.25})[0]
    assert c.verdict == "supported" and c.margin == 3.0 and c.margin_label == "a"
    # refuted: per run, the factor by which every failing comparison would have to move (the
    # largest), then the nearest run
    c = claims.build_ledger(runs, registry=both, thresholds=TH, extras={"a": 0.5, "b": 2.0})[0]
    assert c.verdict == "refuted" and c.margin == 4.0 and c.margin_label == "a"   # 2/0.5 vs 2/1
    assert "factor of at least 4 (nearest: a)" in " ".join(claims.format_ledger([c]).split())
    # a comparison with limit 0 is not a ratio: no margin
    zero = {"k": spec(evaluate=lambda ev, th: [Comparison("m", -1.0, ">", 0.0)])}
    assert claims.build_ledger(runs, registry=zero, thresholds=TH)[0].margin is None


def test_recovery_compared_only_where_a_transient_is_visible():
    view = make_view()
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
    big = Thresholds(**{**_values(TH), "negligible_error": 1.0})
    hidden = ledger_of([view], ["unc_ctc_fastest"], thresholds=big)
    assert hidden["unc_ctc_fastest"].verdict == "not checked"


def _values(th):
    return {k: getattr(th, k) for k in (*claims.THRESHOLD_SCHEMA["thresholds"],
                                        *claims.THRESHOLD_SCHEMA["error_box"])}


# ---- one rule per word -----------------------------------------------------------------------


def test_no_significant_difference_is_the_ratio_rule_of_significantly():
    # every error below the negligible level, but one controller five times another: the rule of
    # "significantly" (a factor >= 2) calls that a significant difference
    small = make_view(**{f"rms__{c}__uncertainty": (5e-4 if c == "smc" else 1e-4, 1e-4)
                         for c in CTRLS})
    c = ledger_of([small], ["unc_steady_state"])["unc_steady_state"]
    assert c.verdict == "refuted" and c.comparisons[0].value == pytest.approx(5.0)
    assert "SMC / " in c.comparisons[0].label and "below 0.001 rad" in c.note
    close = make_view(**{f"rms__{c}__uncertainty": (1.5e-3, 2e-3) for c in CTRLS})
    assert ledger_of([close], ["unc_steady_state"])["unc_steady_state"].verdict == "supported"


def test_less_sensitive_compares_sensitivities():
    # SMC and proposed vary much under noise (1000) but were already at 500 without it
    # (sensitivity 2); CTC and PD-SMC go from 1 to 100 (sensitivity 100): less sensitive holds,
    # although their noise index is ten times larger
    vals = {}
    for c, (nom, noi) in {"smc": (500.0, 1000.0), "proposed": (500.0, 1000.0),
                          "ctc": (1.0, 100.0), "pdsmc": (1.0, 100.0)}.items():
        vals[f"chattering_bw__{c}__nominal"] = (nom, nom)
        vals[f"chattering_bw__{c}__noise"] = (noi, noi)
    c = ledger_of([make_view(**vals)], ["noise_smc_proposed_less_sensitive"])
    assert c["noise_smc_proposed_less_sensitive"].verdict == "supported"
    assert c["noise_smc_proposed_less_sensitive"].comparisons[0].value == pytest.approx(0.02)


def test_sat_avoids_chattering_is_judged_at_matched_gains():
    vals = {f"chattering_bw__proposed__{s}": (10.0, 10.0) for s in ("nominal", "uncertainty",
                                                                    "disturbance")}
    vals |= {f"chattering_bw__{evidence.SGN_LABEL}__{s}": (500.0, 500.0)
             for s in ("nominal", "uncertainty", "disturbance")}
    c = ledger_of([make_view(**vals)], ["sat_avoids_chattering"])["sat_avoids_chattering"]
    assert c.verdict == "supported" and len(c.comparisons) == 12
    # the nearest: sgn's 500 against the level (x5), sat's 10 below it (x10)
    assert c.margin == pytest.approx(min(500.0 / TH.chatter_level, TH.chatter_level / 10.0))
    # the sgn law not chattering either: the saturation avoided nothing
    quiet = {**vals, f"chattering_bw__{evidence.SGN_LABEL}__nominal": (50.0, 50.0)}
    c = ledger_of([make_view(**quiet)], ["sat_avoids_chattering"])["sat_avoids_chattering"]
    assert c.verdict == "refuted"


def test_sgn_version_has_the_same_gains(controllers):
    law = controllers["proposed"]
    sgn = evidence.sgn_version(law)
    assert (sgn.kp, sgn.k, sgn.c, sgn.kd) == (law.kp, law.h, law.c, (0.0, 0.0))
    # outside the layer both laws give kp e + h sgn(s); inside, sat gives a fraction of h
    args = dict(t=0.0, q=[0.29, 0.39], dq=[0.0, 0.0], qd=[0.3, 0.4], dqd=[0.0, 0.0],
                ddqd=[0.0, 0.0])                        # e = 0.01, s = c e = 0.05 = phi
    np.testing.assert_allclose(sgn.torque(**args), law.torque(**args), rtol=1e-12)
    inside = dict(args, q=[0.299, 0.399])               # s = 0.005 < phi
    np.testing.assert_allclose(sgn.torque(**inside), 5 * 0.001 + 55.0 * np.ones(2), rtol=1e-12)
    np.testing.assert_allclose(law.torque(**inside), 5 * 0.001 + 55.0 * 0.1 * np.ones(2),
                               rtol=1e-12)
    with pytest.raises(InputTypeError, match="law must be a ProposedController"):
        evidence.sgn_version(controllers["ctc"])


# ---- model free: the paper's setting, and the vertical plane apart ----------------------------


def _arms(failed=(False, False, False, False), rms_vertical=1.0):
    labels = (("proposed", "nominal"), ("proposed", "mass x1.5"), ("ctc", "mass x1.5"),
              ("proposed", "vertical plane"))
    met = {m: np.full((4, 2), 1e-4) for m in (*METRIC_NAMES, "chattering_bw")}
    met["rms"][3] = rms_vertical
    return RunView(labels, met, np.zeros(0), np.zeros((4, 0, 2)), 1.0, 2.5e-4, 0, np.array(failed))


def test_model_free_is_judged_on_horizontal_arms_and_the_vertical_plane_apart():
    ex = {"gravity_torque": np.array([110.0, 7.0]), "h": (55.0, 55.0)}
    led = ledger_of([Evidence(make_view(), _arms())], ["model_free", "vertical_plane"], extras=ex)
    mf, vp = led["model_free"], led["vertical_plane"]
    assert mf.verdict == "supported" and len(mf.comparisons) == 2       # CTC rows not judged
    assert {s.label.split(",")[0] for s in mf.comparisons} == {"mass x1.5"}
    assert vp.verdict == "refuted" and vp.kind == "extension" and "110 N m" in vp.note
    failed = ledger_of([Evidence(make_view(), _arms(failed=(False, True, False, False)))],
                       ["model_free"], extras=ex)["model_free"]
    assert failed.verdict == "refuted" and failed.comparisons[0].value == math.inf
    assert ledger_of([make_view()], ["model_free"])["model_free"].verdict == "not checked"


def test_extension_findings_are_listed_and_counted_apart():
    assert {s.kind for s in PAPER_CLAIMS} == {"paper"} and all(s.quote for s in PAPER_CLAIMS)
    assert {s.kind for s in EXTENSION_CLAIMS} == {"extension"}
    assert [s.key for s in EXTENSION_CLAIMS] == ["vertical_plane", "remark3_1khz"]
    view = make_view(**{"rms__proposed__disturbance": (1e-4, 1e-4)})
    led = list(ledger_of([Evidence(view, _arms())], ["dist_accuracy", "vertical_plane"],
                         extras={"gravity_torque": np.array([110.0, 7.0]), "h": (55.0, 55.0)})
               .values())
    text = claims.format_ledger(led)
    head, tail = text.split("Extension findings")
    assert "summary of the paper's claims: 1 supported" in head and "vertical_plane" not in head
    assert "vertical_plane: REFUTED" in tail and "summary of the extension findings: 1 refuted" in tail
    assert claims.verdict_counts(led)["refuted"] == 0
    assert claims.verdict_counts(led, "extension")["refuted"] == 1
    assert sum(claims.verdict_counts(led, None).values()) == 2
    assert '"Tracking error variations in Figs. 7b and 8b' in head      # the paper's words


# ---- the design claims, on constructed ingredients --------------------------------------------


def test_design_claims_from_extras():
    from types import SimpleNamespace as NS
    box = {"e_max": 1.0, "de_max": 2.0}
    extras = {"kp": (3.0, 3.0), "h": (7.0, 7.0), "paper_lmi_status": "infeasible",
              "error_box": box,
              "condition18": NS(h_required=np.array([np.inf, 4.0]), h=np.array([7.0, 7.0]),
                                detail={"max_spectral_radius_B": 1.5}),
              "reaching": NS(h=np.array([7.0, 7.0]), h_least=np.array([9.0, 2.0]),
                             margin=np.array([-1.0, 3.0])),
              "reaching_times": {"nominal": np.array([0.002, 0.0])}}
    led = ledger_of([make_view(), make_view(seed=1)], ["kp_from_lmi", "h_satisfies_18",
                                                         "h_reaches"], extras=extras)
    assert all(c.n_runs == 1 for c in led.values())                   # once, not per run
    assert led["kp_from_lmi"].verdict == "refuted"
    assert led["h_satisfies_18"].verdict == "refuted"                 # joint 1: no finite h
    r = led["h_reaches"]
    # a sufficient condition that fails establishes nothing: not "refuted"
    assert r.verdict == "not established" and [s.n_hold for s in r.comparisons] == [0, 1]
    assert "within 2 ms" in r.note and "(9, 2) N m" in r.note
    # trace(A_new) = 0: never Hurwitz. kp = 0: every eigenvalue 0 (hand), so max Re = 0, not < 0
    ok = dict(extras, kp=(0.0, 0.0), paper_lmi_status="optimal")
    c = ledger_of([make_view()], ["kp_from_lmi"], extras=ok)["kp_from_lmi"]
    assert c.comparisons[0].value == 0.0 and c.comparisons[1].n_hold == 1
    assert c.verdict == "refuted"
    assert ledger_of([make_view()], ["h_reaches"])["h_reaches"].verdict == "not checked"


# ---- the registry, the thresholds file, comparisons -------------------------------------------


def test_registry_can_be_extended_from_another_module():
    reg = paper_registry()
    s = spec("digital_row", scope="design", kind="extension", quote="")
    claims.register(s, reg)
    with pytest.raises(InputError, match="claim 'digital_row' is already registered"):
        claims.register(s, reg)
    with pytest.raises(InputTypeError, match="spec must be a ClaimSpec"):
        claims.register("spec", reg)
    assert "digital_row" not in paper_registry()
    led = {c.key: c for c in claims.build_ledger([Evidence(make_view())], registry=reg,
                                                  thresholds=TH, extras={"v": 1.24})}
    assert led["digital_row"].verdict == "refuted"
    led = {c.key: c for c in claims.build_ledger([Evidence(make_view())], registry=reg,
                                                  thresholds=TH)}
    assert led["digital_row"].verdict == "not checked" and "v not supplied" in led["digital_row"].note


def test_claimspec_validation():
    with pytest.raises(InputError, match="a paper claim needs the paper's words"):
        spec(quote="")
    with pytest.raises(InputError, match="scope must be"):
        spec(scope="sometimes")
    with pytest.raises(InputError, match="kind must be one of paper, extension"):
        spec(kind="other")
    with pytest.raises(InputError, match="key must be an identifier"):
        spec("two words")


def test_thresholds_come_from_the_data_file():
    # read independently of ptsmc's reader: the file's numbers are the ledger's
    doc = tomllib.loads((packaged_data_folder() / "thresholds.toml").read_text())
    for tab, keys in claims.THRESHOLD_SCHEMA.items():
        assert set(doc[tab]) == set(keys)
        for k in keys:
            assert getattr(TH, k) == doc[tab][k]["value"] and TH.reasons[k] == doc[tab][k]["reason"]
            assert len(TH.reasons[k]) > 40
    assert "thresholds.toml" in OPTIONAL_FILES and "thresholds.toml" not in DATA_FILES


def test_a_data_folder_without_thresholds_uses_the_packaged_ones(tmp_path):
    assert Thresholds.from_data(tmp_path) == Thresholds.from_data()
    own = Thresholds.from_data(_write(tmp_path, _replace("similar", _similar_line(1.25))))
    assert own.similar == 1.25 and Thresholds.from_data().similar != 1.25


def _write(tmp_path, edit):
    src = (packaged_data_folder() / "thresholds.toml").read_text().splitlines()
    (tmp_path / "thresholds.toml").write_text("\n".join(edit(src)) + "\n")
    return tmp_path


def _similar_line(value):
    """The packaged ``similar = {...}`` line with another value (reason and unit kept)."""
    line = next(ln for ln in (packaged_data_folder() / "thresholds.toml").read_text().splitlines()
                if ln.startswith("similar = "))
    head, rest = line.split("value = ", 1)
    return f"{head}value = {value}, " + rest.split(",", 1)[1].lstrip()


def _replace(key, new):
    return lambda lines: [new if ln.startswith(f"{key} = ") else ln for ln in lines
                          if new is not None or not ln.startswith(f"{key} = ")]


@pytest.mark.parametrize("edit, match", [
    (_replace("similar", None), r"\[thresholds\]: missing key\(s\) similar"),
    (lambda ls: ls + ["[extra]", 'x = {value = 1, unit = "", reason = "r"}'],
     r"thresholds.toml: unknown key\(s\) extra"),
    (_replace("significant", 'significant = {value = 2.0, unit = "", reason = ""}'),
     r"\[thresholds\] significant: reason must be a non-empty string"),
    (_replace("significant", 'significant = {value = 1.0, unit = "", reason = "why"}'),
     r"\[thresholds\] significant: significant must be > 1, got 1\.0"),
    (_replace("e_max", 'e_max = {value = -0.05, unit = "rad", reason = "why"}'),
     r"\[error_box\] e_max: e_max must be > 0"),
    (_replace("sensitive", 'sensitive = {value = "10", unit = "", reason = "why"}'),
     r"\[thresholds\] sensitive: value must be a number, got the string"),
    (_replace("sensitive", 'sensitive = {value = 10, reason = "why"}'),
     r"\[thresholds\] sensitive: missing key\(s\) unit"),
    (_replace("sensitive", 'sensitive = {value = 10, unit = "", reason = "why", note = "n"}'),
     r"\[thresholds\] sensitive: unknown key\(s\) note"),
    (_replace("sensitive", "sensitive = 10"), r"\[thresholds\] sensitive must be a table"),
    (_replace("sensitive", 'sensitive = {value = 10, unit = 3, reason = "why"}'),
     r"\[thresholds\] sensitive: unit must be a string, got 3"),
], ids=["missing", "unknown-table", "empty-reason", "ratio-1", "negative-box", "string",
        "no-unit", "extra-key", "bare-number", "unit-number"])
def test_a_bad_thresholds_file_is_a_data_error_naming_it(tmp_path, edit, match):
    folder = _write(tmp_path, edit)
    with pytest.raises(DataError, match=match):
        Thresholds.from_data(folder)


def test_thresholds_and_comparison_validation():
    with pytest.raises(InputError, match="significant must be > 1"):
        Thresholds(**{**_values(TH), "significant": 1.0})
    with pytest.raises(InputError, match="negligible_error must be a finite number"):
        Thresholds(**{**_values(TH), "negligible_error": float("nan")})
    with pytest.raises(TypeError, match="missing .*negligible_error"):  # no defaults in code
        Thresholds()
    with pytest.raises(InputError, match="op must be one of"):
        Comparison("x", 1.0, "==", 1.0)
    with pytest.raises(InputError, match="must not be NaN"):
        Comparison("x", float("nan"), "<", 1.0)
    assert Comparison("x", math.inf, ">=", 2.0).holds and not Comparison("x", 1, "<", 1).holds
    assert Comparison("x", 6.0, ">=", 2.0).factor == 3.0 and Comparison("x", 0.5, "<", 2.0).factor == 4.0
    assert Comparison("x", -1.0, "<", 0.0).factor is None
    with pytest.raises(InputTypeError, match="runs must be a non-empty sequence of Evidence"):
        claims.build_ledger([], registry={}, thresholds=TH)
    with pytest.raises(InputTypeError, match="thresholds must be a Thresholds"):
        claims.build_ledger([Evidence(make_view())], registry={}, thresholds={"a": 1})


def test_thresholds_change_the_verdict():
    view = make_view(**{"rms__proposed__disturbance": (5e-4, 5e-4)})
    assert ledger_of([view], ["dist_accuracy"])["dist_accuracy"].verdict == "supported"
    strict = Thresholds(**{**_values(TH), "negligible_error": 1e-4})
    assert ledger_of([view], ["dist_accuracy"], thresholds=strict)["dist_accuracy"].verdict == "refuted"


# ---- the chattering index through the actuator ------------------------------------------------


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


def test_filtered_variation_equals_scipy_lfilter(rng):
    # a second formulation: the same ZOH-exact first-order filter as a scipy IIR filter
    from scipy.signal import lfilter
    dt, f = 2.5e-4, 50.0
    tau = np.cumsum(rng.normal(size=(2001, 2)), axis=0)
    a = math.exp(-dt * 2 * math.pi * f)
    # y_{k+1} = a y_k + (1 - a) tau_k with y_0 = tau_0: the IIR filter (1 - a) z^-1 / (1 - a z^-1)
    # in transposed direct form, its state started at tau_0
    y = np.column_stack([lfilter([0.0, 1 - a], [1.0, -a], tau[:, j], zi=[tau[0, j]])[0]
                         for j in (0, 1)])
    want = np.abs(np.diff(y, axis=0)).sum(axis=0) / (dt * (tau.shape[0] - 1))
    np.testing.assert_allclose(evidence.filtered_variation(tau, dt, f), want, rtol=1e-9)


@pytest.mark.parametrize("dt", [1e-3, 2.5e-4, 1e-5])
def test_filtered_variation_of_a_torque_switching_at_every_sample(dt):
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
    with pytest.raises(InputError, match="tau must have shape"):
        evidence.filtered_variation(np.zeros((1, 2)), 1e-3, 50.0)
    with pytest.raises(InputError, match="bandwidth must be a finite number > 0"):
        evidence.filtered_variation(np.zeros((3, 2)), 1e-3, 0.0)
    with pytest.raises(InputError, match="tau must be finite"):
        evidence.filtered_variation(np.full((3, 2), np.nan), 1e-3, 50.0)
    for bad in ("5", [["1", "2"], ["3", "4"]], True, [[True, False], [False, True]], None):
        with pytest.raises(InputTypeError, match=mentions("tau", "numbers", repr(bad))):
            evidence.filtered_variation(bad, 1e-3, 50.0)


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
    assert sorted(set(keys)) == sorted((k, dt) for k in range(5)
                                       for dt in (1e-3, 5e-4, 2.5e-4, 1e-4))
    assert runs[0].paper.dt == 1e-3 and runs[0].paper.seed == 0
    # noise-free rows do not depend on the realisation, noise rows do
    a, b = runs[0].paper, runs[1].paper
    np.testing.assert_array_equal(a.m("rms", "ctc", "nominal"), b.m("rms", "ctc", "nominal"))
    assert not np.array_equal(a.m("rms", "ctc", "noise"), b.m("rms", "ctc", "noise"))
    assert (evidence.SGN_LABEL, "disturbance") in a.labels
    assert runs[0].arms is not None and runs[-1].arms is None          # arms at two steps only


def test_the_step_dependence_the_ledger_states(runs):
    """A sgn law's indices move with the step, the smooth laws' do not (the ledger's docstring).

    The filtered index of the smooth laws equals the sampled one within 5 % and does not move by
    1 % from 1 to 0.1 ms; PD-SMC's filtered index rises by more than 30 % over that range (so
    no verdict may rest on one step), and its sampled index about doubles per halving."""
    steps, old = evidence.step_values(runs, "chattering", "pdsmc", "nominal")
    _, new = evidence.step_values(runs, "chattering_bw", "pdsmc", "nominal")
    np.testing.assert_allclose(steps, [1e-3, 5e-4, 2.5e-4, 1e-4])
    assert 1.8 < old[1, 0] / old[0, 0] < 2.2 and 1.8 < old[2, 0] / old[1, 0] < 2.2
    assert new[-1, 0] / new[0, 0] > 1.3 and new[-1, 1] / new[0, 1] > 1.3
    for law in ("proposed", "ctc", "smc"):
        _, bw = evidence.step_values(runs, "chattering_bw", law, "nominal")
        _, tv = evidence.step_values(runs, "chattering", law, "nominal")
        assert np.ptp(bw, axis=0).max() < 0.01 * bw.min()
        np.testing.assert_allclose(bw, tv, rtol=0.05)
    # a first-order low-pass (positive impulse response) never increases total variation
    for r in runs[:: 5]:
        assert np.all(r.paper.metrics["chattering_bw"] <= r.paper.metrics["chattering"] * (1 + 1e-12))
    with pytest.raises(InputError, match="seed must be a noise realisation of the runs"):
        evidence.step_values(runs, "rms", "ctc", "nominal", seed=99)


def test_paper_ledger_verdicts(runs, plant, controllers, scenarios, reference, paper_result):
    from ptsmc.analysis.theorem1 import equal_gain_coefficients
    from ptsmc.audit.claims import paper_ledger

    law = controllers["proposed"]
    led = {c.key: c for c in paper_ledger(plant, controllers, scenarios, reference,
                                          paper_lmi_status="infeasible", batch=paper_result,
                                          digital=scenarios["digital"], runs=runs,
                                          thresholds=TH)}
    assert all(c.verdict in claims.VERDICTS for c in led.values())
    assert [c.kind for c in led.values()].count("extension") == 2
    # A_new = [[0, I], [-Kp, 0]] has trace 0: its eigenvalues cannot all have Re < 0
    assert led["kp_from_lmi"].verdict == "refuted"
    # the reaching condition is sufficient, and equal gains fail joint 1 where m12 > m22 (by
    # hand at q2 = 0.15, the box's lowest angle: (m22 - m12)/det < 0): not established
    assert equal_gain_coefficients(plant, [0.15])[0, 0] < 0
    assert led["h_reaches"].verdict == "not established"
    assert "within 19 ms" in led["h_reaches"].note          # s_1 reaches the layer in every run
    # the vertical arm: holding it at qd(0) = (0.3, 0.4) needs G1 = 11 g cos 0.3 + g cos 0.7 =
    # 110.5 N m, more than h1 + kp1 |e1| unless |e1| > (110.5 - 55) / 5 = 11 rad
    import dataclasses
    g1 = dataclasses.replace(plant, gravity=9.81).gravity_torque(np.array([0.3, 0.4]))[0]
    assert g1 == pytest.approx(11 * 9.81 * np.cos(0.3) + 9.81 * np.cos(0.7), rel=1e-12)
    assert g1 > law.h[0] + law.kp[0] * 1.0
    assert led["vertical_plane"].verdict == "refuted"
    assert led["model_free"].verdict == "supported" and len(led["model_free"].comparisons) == 20
    text = claims.format_ledger(list(led.values()))
    assert text.splitlines()[-1].startswith("summary of the extension findings: ")
    assert "summary of the paper's claims: " in text


def test_check_verdicts():
    led = list(ledger_of([make_view()], ["dist_accuracy", "model_free"]).values())
    claims.check_verdicts(led, refuted="dist_accuracy", not_checked=["model_free"])
    with pytest.raises(AssertionError, match="claim verdicts differ: dist_accuracy: expected "
                                             "'supported', got 'refuted'$"):
        claims.check_verdicts(led, supported=("dist_accuracy",))
    with pytest.raises(InputError, match="verdict keyword must be one of supported, refuted, "
                                         "not_established"):
        claims.check_verdicts(led, partly_supported=("dist_accuracy",))
    with pytest.raises(InputError, match=r"claim key\(s\) not in the ledger: 'no_such_claim'"):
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
    # one batch per step: 4 controllers x (3 noise-free + 6 noise rows) + the sgn law's 3 noise-free
    # rows; one arm batch per step
    assert calls == [(39, 1e-3), (3, 1e-3), (39, 5e-4), (3, 5e-4)]


def test_ledger_runs_bad_input(plant, controllers, scenarios):
    with pytest.raises(InputError, match="n_seeds must be an integer >= 1"):
        evidence.ledger_runs(plant, controllers, scenarios, n_seeds=0)
    with pytest.raises(InputError, match="refinements must be distinct integers >= 1"):
        evidence.ledger_runs(plant, controllers, scenarios, refinements=(1, 1))
    with pytest.raises(InputError, match="ledger_runs needs pdsmc"):
        evidence.ledger_runs(plant, {k: v for k, v in controllers.items() if k != "pdsmc"}, scenarios)


def test_the_ledger_names_what_is_wrong_with_its_arguments():
    with pytest.raises(InputError, match=mentions("'k'", "evaluate and criterion", "callable")):
        spec("k", evaluate=3)
    with pytest.raises(InputError, match=mentions("'k'", "note", "callable or None")):
        spec("k", note="a note")
    with pytest.raises(InputTypeError, match=mentions("registry", "ClaimSpec")):
        claims.build_ledger([Evidence(make_view())], registry={"k": 3}, thresholds=TH)
    with pytest.raises(InputTypeError, match=mentions("reasons", "a mapping", "list")):
        Thresholds(**{**_values(TH), "reasons": []})
    led = claims.build_ledger([Evidence(make_view())], registry=paper_registry(), thresholds=TH)
    with pytest.raises(InputError, match=mentions("kind", "paper, extension", "'all'")):
        claims.verdict_counts(led, kind="all")


def test_paper_ledger_takes_runs_or_their_arguments_not_both(plant, controllers, scenarios, reference):
    from ptsmc.audit.claims import paper_ledger
    with pytest.raises(InputError, match=mentions("runs", "ledger_runs", "not both", "n_seeds")):
        paper_ledger(plant, controllers, scenarios, reference, runs=[], n_seeds=2)


def test_digital_extras_name_a_wrong_argument(plant, controllers, scenarios):
    from ptsmc.audit.claims_digital import ledger_extras
    law = controllers["proposed"]
    with pytest.raises(InputTypeError, match=mentions("controller", "ProposedController",
                                                      "ComputedTorqueController")):
        ledger_extras(plant, controllers["ctc"], scenarios["digital"])
    with pytest.raises(InputTypeError, match=mentions("scenario", "Scenario", "str")):
        ledger_extras(plant, law, "digital")
    no_delay = dataclasses.replace(scenarios["digital"], control_delay=0)
    with pytest.raises(InputError, match=mentions("'digital'", "control_delay >= 1", "0")):
        ledger_extras(plant, law, no_delay)


def test_the_lmi_report_names_a_wrong_argument(plant, controllers):
    from ptsmc.audit.lmi_report import lmi_record, lmi_summary
    with pytest.raises(InputTypeError, match=mentions("law", "ProposedController", "str")):
        lmi_summary("proposed", plant)
    with pytest.raises(InputTypeError, match=mentions("plant", "Plant", "str")):
        lmi_summary(controllers["proposed"], "arm")
    with pytest.raises(InputError, match=mentions("out", "lmi_summary", "paper_free_X")):
        lmi_record({"paper": {}})


def test_a_claim_that_returns_no_comparison_is_an_error():
    reg = {"k": spec("k", evaluate=lambda e, th: [])}
    with pytest.raises(InputError, match=mentions("'k'", "no comparison")):
        claims.build_ledger([Evidence(make_view())], registry=reg, thresholds=TH)
