"""The paper's claims: each of sections 6-7, Remark 3 and the abstract as a :class:`ClaimSpec`.

Every claim is an ``evaluate(evidence, thresholds)`` function turned into a
:class:`~ptsmc.audit.ledger.ClaimSpec` by the decorator ``_claim`` (its key, the section, the
claim in the paper's words, the metric and the rule); :data:`PAPER_CLAIMS` lists them in the
paper's order and :func:`paper_registry` adds the 1 kHz row of
:mod:`ptsmc.audit.claims_digital`. :func:`paper_ledger` runs everything: the runs
(:func:`ptsmc.audit.evidence.ledger_runs`), the design ingredients and
:func:`ptsmc.audit.ledger.build_ledger`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from ptsmc.analysis.lmi.paper import anew
from ptsmc.audit.evidence import design_evidence, ledger_runs, recovery_time
from ptsmc.audit.ledger import (
    Claim,
    ClaimSpec,
    Comparison,
    Evidence,
    NotChecked,
    Thresholds,
    build_ledger,
    register,
)
from ptsmc.problem.controllers import COMPARED, CONTROLLER_LABELS

__all__ = [
    "PAPER_CLAIMS",
    "paper_registry",
    "paper_ledger",
]


def _n(c):
    return CONTROLLER_LABELS.get(c, c)


def _claim(key, section, claim, metric, criterion, scope="runs", chattering=False):
    """Turn the decorated ``evaluate`` into the :class:`ClaimSpec` of claim ``key`` (a decorator)."""
    def deco(fn):
        return ClaimSpec(key, section, claim, metric, criterion, fn, scope, chattering)
    return deco


def _ratio(a, b):
    """Return a / b with 0/0 -> 1 and x/0 -> inf (no NaN in a comparison)."""
    a, b = float(a), float(b)
    if b == 0.0:
        return 1.0 if a == 0.0 else math.inf
    return a / b


@_claim("unc_steady_state", "6.1",
        "Under model uncertainty the steady-state tracking of the four controllers shows no "
        "significant difference.",
        "RMS error after the transient [rad]",
        lambda th: f"every controller's RMS error < {th.negligible_error:g} rad on both links "
                   "(8 comparisons)")
def _unc_steady_state(ev, th):
    return [Comparison(f"RMS {_n(c)}, link {j + 1} [rad]", ev.paper.m("rms", c, "uncertainty")[j],
                       "<", th.negligible_error) for c in COMPARED for j in (0, 1)]


@_claim("unc_ctc_fastest", "6.1",
        "In transient, CTC has the quickest recovery toward the desired track.",
        "recovery time: |e| back below 10 % of its transient peak, over 0-1 s [s]",
        lambda th: "CTC's recovery time / the smallest of the others' < 1, on each link whose "
                   f"transient peak |e| exceeds {th.negligible_error:g} rad for some controller")
def _unc_ctc_fastest(ev, th):
    p = ev.paper
    rec = {c: p.window(recovery_time, c, "uncertainty") for c in COMPARED}
    pk = {c: p.window(lambda t, e: np.abs(e).max(axis=0), c, "uncertainty") for c in COMPARED}
    visible = [j for j in (0, 1) if max(pk[c][j] for c in COMPARED) > th.negligible_error]
    if not visible:
        raise NotChecked("no link has a visible transient")
    return [Comparison(f"CTC / fastest other, link {j + 1}",
                       _ratio(rec["ctc"][j], min(rec[c][j] for c in COMPARED if c != "ctc")),
                       "<", 1.0) for j in visible]


@_claim("unc_transient_vs_smc", "6.1",
        "Proposed control and PD-SMC have slightly better transient responses than SMC.",
        "IAE over the transient window 0-1 s [rad s]",
        lambda th: "IAE of proposed / SMC and PD-SMC / SMC < 1, per link (4 comparisons)")
def _unc_transient_vs_smc(ev, th):
    iae = {c: ev.paper.window(_iae, c, "uncertainty") for c in ("proposed", "smc", "pdsmc")}
    return [Comparison(f"{_n(c)} / SMC, link {j + 1}", _ratio(iae[c][j], iae["smc"][j]), "<", 1.0)
            for c in ("proposed", "pdsmc") for j in (0, 1)]


def _iae(t, e):
    """Integral of |e| over the window (trapezoid) [rad s], per joint."""
    a = np.abs(e)
    return np.sum(0.5 * (a[1:] + a[:-1]) * np.diff(t)[:, None], axis=0)


@_claim("unc_transient_torque", "6.1",
        "Transient torque of CTC and SMC is significantly higher than the proposed law's in link 1.",
        "peak |tau_1| [N m]",
        lambda th: f"peak |tau_1| of CTC / proposed and SMC / proposed >= {th.significant:g}")
def _unc_transient_torque(ev, th):
    pk = {c: ev.paper.m("peak_tau", c, "uncertainty")[0] for c in ("proposed", "ctc", "smc")}
    return [Comparison(f"{_n(c)} / proposed", _ratio(pk[c], pk["proposed"]), ">=", th.significant)
            for c in ("ctc", "smc")]


@_claim("unc_pdsmc_chatters", "6.1",
        "The torque of PD-SMC suffers from high chattering, especially in link 2.",
        "chattering index [N m/s], model uncertainty",
        lambda th: f"PD-SMC >= {th.chatter_level:g} N m/s and >= {th.significant:g} x every other "
                   "controller on both links, and link 2 / link 1 > 1 (9 comparisons)",
        chattering=True)
def _unc_pdsmc_chatters(ev, th):
    ch = {c: ev.chat(c, "uncertainty") for c in COMPARED}
    out = [Comparison(f"PD-SMC, link {j + 1} [N m/s]", ch["pdsmc"][j], ">=", th.chatter_level)
           for j in (0, 1)]
    out += [Comparison(f"PD-SMC / {_n(c)}, link {j + 1}", _ratio(ch["pdsmc"][j], ch[c][j]), ">=",
                       th.significant) for c in COMPARED if c != "pdsmc" for j in (0, 1)]
    out.append(Comparison("PD-SMC link 2 / link 1", _ratio(ch["pdsmc"][1], ch["pdsmc"][0]), ">",
                          1.0))
    return out


def _sensitivity(ev, th, c):
    return [Comparison(f"{_n(c)} noise / nominal, link {j + 1}",
                       _ratio(ev.chat(c, "noise")[j], ev.chat(c, "nominal")[j]), ">=", th.sensitive)
            for j in (0, 1)]


@_claim("noise_ctc_sensitive", "6.2",
        "CTC is highly sensitive to noise: high variation of the control signal.",
        "chattering index under noise / without noise (nominal) [-]",
        lambda th: f"CTC's ratio >= {th.sensitive:g} on both links", chattering=True)
def _noise_ctc_sensitive(ev, th):
    return _sensitivity(ev, th, "ctc")


@_claim("noise_pdsmc_sensitive", "6.2",
        "PD-SMC is highly sensitive to noise: high variation of the control signal.",
        "chattering index under noise / without noise (nominal) [-]",
        lambda th: f"PD-SMC's ratio >= {th.sensitive:g} on both links", chattering=True)
def _noise_pdsmc_sensitive(ev, th):
    return _sensitivity(ev, th, "pdsmc")


@_claim("noise_smc_proposed_less_sensitive", "6.2",
        "SMC and the proposed law give torque variations less sensitive to noise than CTC and "
        "PD-SMC.",
        "chattering index under noise [N m/s]",
        lambda th: "each of SMC, proposed / each of CTC, PD-SMC < 1, per link (8 comparisons)",
        chattering=True)
def _noise_less_sensitive(ev, th):
    return [Comparison(f"{_n(a)} / {_n(b)}, link {j + 1}",
                       _ratio(ev.chat(a, "noise")[j], ev.chat(b, "noise")[j]), "<", 1.0)
            for a in ("smc", "proposed") for b in ("ctc", "pdsmc") for j in (0, 1)]


@_claim("noise_similar_tracking", "6.2",
        "SMC and the proposed law exhibit similar tracking performance under noise.",
        "RMS error after the transient [rad]",
        lambda th: f"RMS proposed / SMC within [1/{th.similar:g}, {th.similar:g}] on both links "
                   "(4 comparisons)")
def _noise_similar(ev, th):
    r = [_ratio(ev.paper.m("rms", "proposed", "noise")[j], ev.paper.m("rms", "smc", "noise")[j])
         for j in (0, 1)]
    return ([Comparison(f"proposed / SMC, link {j + 1}", r[j], "<=", th.similar) for j in (0, 1)]
            + [Comparison(f"proposed / SMC, link {j + 1}", r[j], ">=", 1 / th.similar)
               for j in (0, 1)])


@_claim("noise_suppression", "6.2",
        "Fig. 4 shows clearly the high ability of the proposed scheme to suppress noise.",
        "RMS error after the transient [rad]",
        lambda th: "RMS of proposed / the smallest of the others' < 1, per link")
def _noise_suppression(ev, th):
    rms = {c: ev.paper.m("rms", c, "noise") for c in COMPARED}
    return [Comparison(f"proposed / best other, link {j + 1}",
                       _ratio(rms["proposed"][j], min(rms[c][j] for c in COMPARED[1:])), "<", 1.0)
            for j in (0, 1)]


@_claim("noise_smoother", "6.2",
        "The torque of each link varies much more smoothly under the proposed law than under "
        "CTC, SMC and PD-SMC.",
        "chattering index under noise [N m/s]",
        lambda th: f"each other controller's / proposed >= {th.significant:g}, per link "
                   "(6 comparisons)", chattering=True)
def _noise_smoother(ev, th):
    return [Comparison(f"{_n(c)} / proposed, link {j + 1}",
                       _ratio(ev.chat(c, "noise")[j], ev.chat("proposed", "noise")[j]), ">=",
                       th.significant) for c in COMPARED[1:] for j in (0, 1)]


@_claim("dist_accuracy", "6.3",
        "Under the external disturbance the proposed law has good accuracy.",
        "RMS error after the transient [rad]",
        lambda th: f"proposed RMS error < {th.negligible_error:g} rad on both links")
def _dist_accuracy(ev, th):
    return [Comparison(f"RMS proposed, link {j + 1} [rad]",
                       ev.paper.m("rms", "proposed", "disturbance")[j], "<", th.negligible_error)
            for j in (0, 1)]


@_claim("dist_smaller_torque", "6.3",
        "The torque of the proposed law is significantly smaller, especially for link 1.",
        "control energy: integral of tau_1^2 over 0-5 s [N^2 m^2 s]",
        lambda th: f"each other controller's link-1 energy / proposed's >= {th.significant:g}")
def _dist_smaller_torque(ev, th):
    en = {c: ev.paper.m("energy", c, "disturbance")[0] for c in COMPARED}
    return [Comparison(f"{_n(c)} / proposed", _ratio(en[c], en["proposed"]), ">=", th.significant)
            for c in COMPARED[1:]]


_TESTS = ("uncertainty", "noise", "disturbance")


@_claim("concl_effort", "7",
        "The proposed law is more effective than CTC and slightly better than SMC in the control "
        "effort needed for good tracking.",
        "control energy, both links summed, per scenario [N^2 m^2 s]",
        lambda th: "proposed / CTC and proposed / SMC < 1, per scenario (6 comparisons)")
def _concl_effort(ev, th):
    tot = {c: [ev.paper.m("energy", c, s).sum() for s in _TESTS] for c in ("proposed", "ctc", "smc")}
    return [Comparison(f"proposed / {_n(c)}, {s}", _ratio(tot["proposed"][k], tot[c][k]), "<", 1.0)
            for c in ("ctc", "smc") for k, s in enumerate(_TESTS)]


@_claim("concl_smooth_vs_pdsmc", "7",
        "PD-SMC's control signal chatters considerably while the proposed law's is smooth.",
        "chattering index, per scenario [N m/s]",
        lambda th: f"PD-SMC / proposed >= {th.significant:g}, per scenario and link "
                   "(6 comparisons)", chattering=True)
def _concl_smooth(ev, th):
    return [Comparison(f"PD-SMC / proposed, {s}, link {j + 1}",
                       _ratio(ev.chat("pdsmc", s)[j], ev.chat("proposed", s)[j]), ">=",
                       th.significant) for s in _TESTS for j in (0, 1)]


@_claim("sat_avoids_chattering", "Remark 3",
        "Replacing sgn by a saturation (Remark 3's boundary layer) avoids chattering.",
        "chattering index of the proposed law (sat) vs PD-SMC (sgn), noise-free scenarios [N m/s]",
        lambda th: f"PD-SMC / proposed >= {th.chatter_free:g} in nominal, uncertainty, "
                   "disturbance, per link (6 comparisons); under noise see noise_smoother",
        chattering=True)
def _sat_avoids(ev, th):
    return [Comparison(f"PD-SMC / proposed, {s}, link {j + 1}",
                       _ratio(ev.chat("pdsmc", s)[j], ev.chat("proposed", s)[j]), ">=",
                       th.chatter_free)
            for s in ("nominal", "uncertainty", "disturbance") for j in (0, 1)]


@_claim("model_free", "abstract, 7",
        "The proposed controller is model free: it needs no dynamic model of the plant.",
        "RMS error after the transient [rad] of the untuned gains on arms the paper did not test",
        lambda th: f"proposed RMS error < {th.negligible_error:g} rad on both links of every "
                   "off-nominal arm, and no run diverges (CTC and SMC keep the nominal model and "
                   "are shown beside, not judged)")
def _model_free(ev, th):
    arms = ev.arms
    if arms is None:
        raise NotChecked("the model-free experiment was not run")
    out = []
    for i, (c, arm) in enumerate(arms.labels):
        if c != "proposed" or arm == "nominal":
            continue
        r = arms.metrics["rms"][i]
        if arms.failed is not None and arms.failed[i]:
            r = np.full(2, np.inf)
        out += [Comparison(f"{arm}, link {j + 1} [rad]", r[j], "<", th.negligible_error)
                for j in (0, 1)]
    if not out:
        raise NotChecked("no off-nominal arm of the proposed law in the experiment")
    return out


@_claim("kp_from_lmi", "Remark 3",
        "Remark 3's kp comes from solving the LMI (60)-(61); A_new is then Hurwitz (Theorem 2).",
        "max Re eig(A_new), A_new = [[0, I], [-Kp, 0]] (numpy); the solver's status of (60)-(61)",
        lambda th: "max Re eig(A_new) < 0, and the LMI solved as feasible (1 = yes) when supplied",
        scope="design")
def _kp_from_lmi(ev, th):
    kp = np.asarray(ev.need("kp"), float)
    re = float(np.linalg.eigvals(anew(kp)).real.max())
    out = [Comparison(f"max Re eig(A_new), kp = {kp[0]:g}, {kp[1]:g}",
                      0.0 if abs(re) < 1e-12 else re, "<", 0.0)]
    status = ev.extras.get("paper_lmi_status")
    if status is not None:
        ok = str(status).strip().lower() in ("optimal", "feasible")
        out.append(Comparison(f"LMI (60)-(61) feasible (solver: {status})", float(ok), ">=", 1.0))
    return out


@_claim("h_satisfies_18", "Remark 3",
        "Remark 3's h and c satisfy condition (18) of Theorem 1.",
        "least h of (18) a priori over the grid of states, accelerations bounded from the torque "
        "(theorem1.condition18_grid) [N m]",
        lambda th: "least h_i <= the paper's h_i, per joint. The a-posteriori value along the "
                   "runs uses accelerations produced by that h itself (circular): shown, not counted",
        scope="design")
def _h_satisfies_18(ev, th):
    g = ev.need("condition18")
    return [Comparison(f"least h_{j + 1} of (18), grid (inf: none) vs h = {g.h[j]:g}",
                       g.h_required[j], "<=", g.h[j]) for j in (0, 1)]


@_claim("h_reaches", "Remark 3",
        "Remark 3's h makes the boundary layer reachable (what condition (18) is for).",
        "margin W_ii h_i - |W_ij| h_j - a_i of the sharper sufficient reaching condition over the "
        "grid (theorem1.reaching_lp), [rad/s^2]",
        lambda th: "margin > 0 on both joints with the paper's h (sufficient, not necessary)",
        scope="design")
def _h_reaches(ev, th):
    r = ev.need("reaching")
    return [Comparison(f"margin joint {j + 1} at h = ({r.h[0]:g}, {r.h[1]:g}) "
                       f"(least pair {r.h_least[0]:.3g}, {r.h_least[1]:.3g} N m)",
                       r.margin[j], ">", 0.0) for j in (0, 1)]


#: the claims of sections 6-7, Remark 3 and the abstract, in the paper's order
PAPER_CLAIMS: tuple[ClaimSpec, ...] = (
    _unc_steady_state,
    _unc_ctc_fastest,
    _unc_transient_vs_smc,
    _unc_transient_torque,
    _unc_pdsmc_chatters,
    _noise_ctc_sensitive,
    _noise_pdsmc_sensitive,
    _noise_less_sensitive,
    _noise_similar,
    _noise_suppression,
    _noise_smoother,
    _dist_accuracy,
    _dist_smaller_torque,
    _concl_effort,
    _concl_smooth,
    _sat_avoids,
    _model_free,
    _kp_from_lmi,
    _h_satisfies_18,
    _h_reaches,
)


def paper_registry() -> dict[str, ClaimSpec]:
    """Return the ledger's registry: :data:`PAPER_CLAIMS`, then the 1 kHz row.

    The row "the gains of Remark 3 can be implemented at 1 kHz" is
    :data:`ptsmc.audit.claims_digital.LEDGER_CLAIM` (its ingredient is
    :func:`ptsmc.audit.claims_digital.ledger_extras`).

    Returns
    -------
    dict
        key -> ClaimSpec, in that order (a new dict on every call).
    """
    from ptsmc.audit.claims_digital import LEDGER_CLAIM

    registry: dict[str, ClaimSpec] = {}
    for spec in (*PAPER_CLAIMS, LEDGER_CLAIM):
        register(spec, registry)
    return registry


def paper_ledger(plant, controllers: Mapping, scenarios: Mapping, reference, *,
                 paper_lmi_status: str | None = None, batch=None,
                 thresholds: Thresholds | None = None, registry: Mapping | None = None,
                 extras: Mapping | None = None, runs: Sequence[Evidence] | None = None,
                 **run_kw) -> list[Claim]:
    """Build the whole ledger: :func:`ledger_runs`, the design ingredients, :func:`build_ledger`.

    Parameters
    ----------
    plant, controllers, scenarios : as in :func:`ledger_runs`
    reference : Reference
        Eq. (67), for the grid of condition (18) and the reaching LP.
    paper_lmi_status : str, optional
        Solver status of the paper's LMI (60)-(61) (``ptsmc lmi``), for ``kp_from_lmi``.
    batch : SimulationResult, optional
        The section 6 batch with trajectories: its noise-free runs give the a-posteriori reading
        of (18) (:func:`ptsmc.analysis.theorem1.condition18_runs`), shown beside ``h_satisfies_18``.
    thresholds, registry : as in :func:`build_ledger`
    extras : mapping, optional
        More ingredients for registered claims (merged over the design ones,
        :func:`ptsmc.audit.evidence.design_evidence`).
    runs : sequence of Evidence, optional
        Runs already simulated by :func:`ledger_runs` (then ``run_kw`` must be empty).
    **run_kw
        Passed to :func:`ledger_runs` (``n_seeds``, ``seed``, ``dt``, ``refinements``, ``arms``).

    Returns
    -------
    list of Claim
        As :func:`build_ledger`.
    """
    if runs is None:
        runs = ledger_runs(plant, controllers, scenarios, thresholds=thresholds, **run_kw)
    elif run_kw:
        raise ValueError(f"pass either runs or ledger_runs arguments, not both: {sorted(run_kw)}")
    design = design_evidence(plant, controllers["proposed"], reference,
                             paper_lmi_status=paper_lmi_status, batch=batch)
    return build_ledger(runs, thresholds=thresholds,
                        registry=paper_registry() if registry is None else registry,
                        extras={**design, **(extras or {})})
