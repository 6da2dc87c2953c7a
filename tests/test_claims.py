"""Tests of ptsmc.claims: the ledger's verdicts follow from the metrics by the stated rules."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from helpers import PAPER

from ptsmc.analysis import claims
from ptsmc.reproduce import paper_batch
from ptsmc.simulation.metrics import METRIC_NAMES


@pytest.fixture(scope="module")
def batch(paper_result):
    return paper_result


@pytest.fixture(scope="module")
def ledger(batch):
    return {c.key: c for c in claims.build_ledger(batch)}


def _with_metric(result, name, controller, scenario, value):
    met = result.metrics.copy()
    met[result.index(controller, scenario), METRIC_NAMES.index(name), :] = value
    return dataclasses.replace(result, metrics=met)


def test_every_claim_has_a_known_verdict_and_text(ledger):
    assert len(ledger) >= 15
    for c in ledger.values():
        assert c.verdict in claims.VERDICTS
        assert c.claim and c.metric and c.measured and c.criterion


def test_known_verdicts_of_the_paper_batch(ledger):
    # facts that do not depend on tuning: A_new is never Hurwitz, the law carries no model
    assert ledger["kp_from_lmi"].verdict == "refuted"
    assert ledger["model_free"].verdict == "supported"
    assert ledger["h_satisfies_18"].verdict == "not checked"


def test_smoothness_verdict_follows_the_chattering_index(batch):
    smooth = _with_metric(batch, "chattering", "proposed", "noise", 1e-3)
    rough = _with_metric(batch, "chattering", "proposed", "noise", 1e9)
    get = {k: {c.key: c for c in claims.build_ledger(r)} for k, r in
           (("smooth", smooth), ("rough", rough))}
    assert get["smooth"]["noise_smoother"].verdict == "supported"
    assert get["rough"]["noise_smoother"].verdict == "refuted"


def test_steady_state_verdict_follows_the_rms_error(batch):
    bad = _with_metric(batch, "rms", "ctc", "uncertainty", 10 * claims.NEGLIGIBLE_ERROR)
    good = batch
    for c in ("proposed", "ctc", "smc", "pdsmc"):
        good = _with_metric(good, "rms", c, "uncertainty", 0.1 * claims.NEGLIGIBLE_ERROR)
    v = lambda r: {c.key: c for c in claims.build_ledger(r)}["unc_steady_state"].verdict  # noqa: E731
    assert v(good) == "supported"
    assert v(bad) == "partly supported"


def test_sensitivity_verdict_is_a_ratio_to_nominal(batch):
    r = _with_metric(batch, "chattering", "pdsmc", "nominal", 1.0)
    r = _with_metric(r, "chattering", "pdsmc", "noise", 100.0)
    led = {c.key: c for c in claims.build_ledger(r)}
    assert led["noise_pdsmc_sensitive"].verdict == "supported"
    assert "PD-SMC 100/100" in led["noise_pdsmc_sensitive"].measured


def test_optional_inputs(batch):
    led = {c.key: c for c in claims.build_ledger(batch, paper_lmi_status="infeasible", h_min=12.5)}
    assert "infeasible" in led["kp_from_lmi"].measured
    assert led["h_satisfies_18"].verdict == "supported"
    assert led["h_satisfies_18"].measured == "h_min = 12.5"
    led = {c.key: c for c in claims.build_ledger(batch, h_min=80.0)}
    assert led["h_satisfies_18"].verdict == "refuted"


@pytest.mark.parametrize("h_min, h_obs, verdict", [
    (np.inf, 43.0, "partly supported"), (50.0, 43.0, "supported"), (np.inf, 60.0, "refuted"),
    (None, 43.0, "supported"),
], ids=["a-posteriori-only", "both", "neither", "observed-only"])
def test_condition18_is_judged_a_priori_and_a_posteriori(batch, h_min, h_obs, verdict):
    c = {c.key: c for c in claims.build_ledger(batch, h_min=h_min, h_min_observed=h_obs)}
    c = c["h_satisfies_18"]
    assert c.verdict == verdict
    assert f"h_min_observed = {h_obs:g}" in c.measured and "h_min_observed <= 55" in c.criterion
    if h_min is not None:
        assert "(a priori, grid of states)" in c.measured and "h_min <= 55 and" in c.criterion


def test_recovery_is_compared_only_where_a_transient_is_visible(ledger, batch, monkeypatch):
    # link 2 starts on the reference: every transient peak there is below 1 mrad
    c = ledger["unc_ctc_fastest"]
    assert c.verdict == "supported" and "(compared: link 1)" in c.criterion
    monkeypatch.setattr(claims, "NEGLIGIBLE_ERROR", 1.0)      # no transient counts as visible
    c = {c.key: c for c in claims.build_ledger(batch)}["unc_ctc_fastest"]
    assert c.verdict == "not checked" and "(compared: none)" in c.criterion


def test_verdict_rule():
    assert claims._verdict([True, True]) == "supported"
    assert claims._verdict([True, False]) == "partly supported"
    assert claims._verdict([False]) == "refuted"


def test_recovery_time():
    t = np.linspace(0, 1, 101)
    e = np.column_stack([np.exp(-10 * t), np.ones_like(t)])
    rec = claims.recovery_time(t, e)
    assert rec[0] == pytest.approx(0.24, abs=0.011)
    assert rec[1] == np.inf


def test_format_ledger_is_plain_text(ledger):
    text = claims.format_ledger(list(ledger.values()))
    assert "kp_from_lmi: REFUTED" in text
    assert text.splitlines()[-1].startswith("summary: ")
    counts = claims.verdict_counts(list(ledger.values()))
    assert sum(counts.values()) == len(ledger)


def test_missing_trajectories_is_an_error():
    with pytest.raises(ValueError, match="no recorded trajectories"):
        claims.build_ledger(paper_batch(PAPER, record_every=0))


def test_check_verdicts(ledger):
    led = list(ledger.values())
    claims.check_verdicts(led, refuted=("kp_from_lmi",), supported=["model_free"],
                          not_checked="h_satisfies_18")
    claims.check_verdicts(led)                       # nothing expected, nothing to fail
    with pytest.raises(AssertionError, match="claim verdicts differ: kp_from_lmi: expected "
                                             "'supported', got 'refuted'; model_free: expected "
                                             "'refuted', got 'supported'$"):
        claims.check_verdicts(led, supported=("kp_from_lmi", "model_free"), refuted=["model_free"])


def test_check_verdicts_bad_input(ledger):
    led = list(ledger.values())
    with pytest.raises(ValueError, match="verdict keyword must be one of supported, partly_supported, "
                                         "refuted, not_checked, got 'wrong'"):
        claims.check_verdicts(led, wrong=("model_free",))
    with pytest.raises(ValueError, match=r"claim key\(s\) not in the ledger: 'no_such_claim'"):
        claims.check_verdicts(led, supported=("model_free", "no_such_claim"))
