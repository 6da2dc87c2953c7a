"""The paper's claims, each quoted and turned into a :class:`~ptsmc.audit.ledger.ClaimSpec`.

Every claim is an ``evaluate(evidence, thresholds)`` function turned into a ClaimSpec by the
decorator ``_claim`` (its key, the section, the paper's sentence, what is tested, the metric and
the rule). :data:`PAPER_CLAIMS` lists the claims of sections 6-7, Remark 3 and the abstract in
the paper's order; :data:`EXTENSION_CLAIMS` the findings the paper does not claim (the arm in a
vertical plane; the gains on a sampled controller, :mod:`ptsmc.audit.claims_digital`).
:func:`paper_registry` holds both; :func:`paper_ledger` runs everything: the runs
(:func:`ptsmc.audit.evidence.ledger_runs`), the design ingredients and
:func:`ptsmc.audit.ledger.build_ledger`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from ptsmc.analysis.lmi.paper import anew
from ptsmc.audit.claims_digital import LEDGER_CLAIM
from ptsmc.audit.evidence import SGN_LABEL, design_evidence, ledger_runs, recovery_time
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
from ptsmc.errors import InputError
from ptsmc.problem.controllers import COMPARED, CONTROLLER_LABELS

__all__ = [
    "PAPER_CLAIMS",
    "EXTENSION_CLAIMS",
    "paper_registry",
    "paper_ledger",
]

_NOISE_FREE = ("nominal", "uncertainty", "disturbance")
_TESTS = ("uncertainty", "noise", "disturbance")


def _n(c):
    return {SGN_LABEL: "proposed with sgn"}.get(c, CONTROLLER_LABELS.get(c, c))


def _claim(key, section, quote, claim, metric, criterion, scope="runs", chattering=False,
           kind="paper", sufficient=False, note=None):
    """Turn the decorated ``evaluate`` into the :class:`ClaimSpec` of claim ``key`` (a decorator)."""
    def deco(fn):
        return ClaimSpec(key, section, claim, metric, criterion, fn, scope, chattering, quote,
                         kind, sufficient, note)
    return deco


def _ratio(a, b):
    """Return a / b with 0/0 -> 1 and x/0 -> inf (no NaN in a comparison)."""
    a, b = float(a), float(b)
    if b == 0.0:
        return 1.0 if a == 0.0 else math.inf
    return a / b


def _g(x) -> str:
    return f"{float(x):.3g}"


# --------------------------------------------------------------------------------------------
# 6.1 Robustness to model uncertainties
# --------------------------------------------------------------------------------------------


@_claim("unc_steady_state", "6.1",
        "It is observed that the steady-state tracking performances have no significant "
        "difference for the four controllers.",
        "Under model uncertainty the steady-state tracking errors of the four controllers do not "
        "differ significantly.",
        "RMS error after the transient [rad]",
        lambda th: f"largest / smallest RMS error of the four controllers < {th.significant:g} "
                   "(the rule of 'significantly'), per link",
        note=lambda ev, th: (
            "every RMS error here is below "
            f"{th.negligible_error:g} rad (largest "
            f"{max(ev.paper.m('rms', c, 'uncertainty').max() for c in COMPARED):.2g}), "
            "invisible on the paper's error axes: the four differ by a factor, not by an amount "
            "a reader of Figs. 2b-3b could see. PD-SMC's error shrinks with the step (its sgn "
            "switching), which widens the ratio"))
def _unc_steady_state(ev, th):
    rms = np.array([ev.paper.m("rms", c, "uncertainty") for c in COMPARED])
    return [Comparison(f"largest / smallest RMS, link {j + 1} "
                       f"({_n(COMPARED[int(np.argmax(rms[:, j]))])} / "
                       f"{_n(COMPARED[int(np.argmin(rms[:, j]))])})",
                       _ratio(rms[:, j].max(), rms[:, j].min()), "<", th.significant)
            for j in (0, 1)]


@_claim("unc_ctc_fastest", "6.1",
        "In transient, CTC has the quickest recovery toward the desired track despite a small "
        "undershoot in position of link 1.",
        "Under model uncertainty CTC recovers from the initial mismatch faster than the others.",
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
        "Proposed control and PD-SMC have slightly better transient responses than that of SMC.",
        "Under model uncertainty the proposed law and PD-SMC have smaller transient errors than "
        "SMC.",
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
        "However, transient torque requirements by CTC and SMC are significantly higher than "
        "proposed control in link 1.",
        "Under model uncertainty CTC's and SMC's transient torque on link 1 is significantly "
        "higher than the proposed law's.",
        "peak |tau_1| [N m]",
        lambda th: f"peak |tau_1| of CTC / proposed and SMC / proposed >= {th.significant:g}")
def _unc_transient_torque(ev, th):
    pk = {c: ev.paper.m("peak_tau", c, "uncertainty")[0] for c in ("proposed", "ctc", "smc")}
    return [Comparison(f"{_n(c)} / proposed", _ratio(pk[c], pk["proposed"]), ">=", th.significant)
            for c in ("ctc", "smc")]


@_claim("unc_pdsmc_chatters", "6.1",
        "... the torque of PD-SMC method suffers from high chattering specially in transient "
        "period in link 2.",
        "Under model uncertainty PD-SMC's torque chatters, more on link 2 than on link 1.",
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


# --------------------------------------------------------------------------------------------
# 6.2 Robustness to random noise
# --------------------------------------------------------------------------------------------


def _sensitivity(ev, c, j):
    return _ratio(ev.chat(c, "noise")[j], ev.chat(c, "nominal")[j])


def _sensitive(ev, th, c):
    return [Comparison(f"{_n(c)} noise / nominal, link {j + 1}", _sensitivity(ev, c, j), ">=",
                       th.sensitive) for j in (0, 1)]


_Q62 = ("As expected, the results show the high sensitivity of CTC and PD-SMC to noise signal "
        "which leads to high variation on control signal")


@_claim("noise_ctc_sensitive", "6.2", _Q62 + ".",
        "CTC's torque variation is highly sensitive to feedback noise.",
        "chattering index with noise / without noise (nominal) [-]",
        lambda th: f"CTC's ratio >= {th.sensitive:g} on both links", chattering=True)
def _noise_ctc_sensitive(ev, th):
    return _sensitive(ev, th, "ctc")


@_claim("noise_pdsmc_sensitive", "6.2", _Q62 + ".",
        "PD-SMC's torque variation is highly sensitive to feedback noise.",
        "chattering index with noise / without noise (nominal) [-]",
        lambda th: f"PD-SMC's ratio >= {th.sensitive:g} on both links", chattering=True,
        note=lambda ev, th: (
            "PD-SMC's sgn term switches without noise already (nominal index "
            f"{_g(ev.chat('pdsmc', 'nominal')[0])} N m/s on link 1): its torque varies a lot, "
            "with or without noise"))
def _noise_pdsmc_sensitive(ev, th):
    return _sensitive(ev, th, "pdsmc")


@_claim("noise_smc_proposed_less_sensitive", "6.2",
        "... while SMC and proposed controller exhibit similar tracking performances and torque "
        "input variations that are less sensitive to noise.",
        "The torque variation of SMC and of the proposed law is less sensitive to feedback noise "
        "than that of CTC and PD-SMC.",
        "sensitivity: chattering index with noise / without noise (nominal) [-]",
        lambda th: "sensitivity of each of SMC, proposed / that of each of CTC, PD-SMC < 1, per "
                   "link (8 comparisons)",
        chattering=True)
def _noise_less_sensitive(ev, th):
    return [Comparison(f"{_n(a)} / {_n(b)}, link {j + 1}",
                       _ratio(_sensitivity(ev, a, j), _sensitivity(ev, b, j)), "<", 1.0)
            for a in ("smc", "proposed") for b in ("ctc", "pdsmc") for j in (0, 1)]


@_claim("noise_similar_tracking", "6.2",
        "... while SMC and proposed controller exhibit similar tracking performances ...",
        "Under feedback noise SMC and the proposed law track similarly.",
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
        "Figure 4 shows clearly the high ability of proposed controller scheme to suppress noise "
        "signal.",
        "Under feedback noise the proposed law has the smallest tracking error.",
        "RMS error after the transient [rad]",
        lambda th: "RMS of proposed / the smallest of the others' < 1, per link")
def _noise_suppression(ev, th):
    rms = {c: ev.paper.m("rms", c, "noise") for c in COMPARED}
    return [Comparison(f"proposed / best other, link {j + 1}",
                       _ratio(rms["proposed"][j], min(rms[c][j] for c in COMPARED[1:])), "<", 1.0)
            for j in (0, 1)]


@_claim("noise_smoother", "6.2",
        "It should be noted that torque input for each link has a much smoother variation under "
        "proposed control in comparison with CTC, SMC and PD-SMC as depicted in Figs. 4 and 5.",
        "Under feedback noise the proposed law's torque varies significantly less than each "
        "other controller's.",
        "chattering index with noise [N m/s]",
        lambda th: f"each other controller's / proposed >= {th.significant:g} (the rule of "
                   "'much'), per link (6 comparisons)", chattering=True,
        note=lambda ev, th: (
            "the noise moves the measured s by up to (1 + c) A, more than the boundary layer "
            "phi: at many noise steps the proposed torque jumps to +-h for a few milliseconds "
            "(notebook 02, section 4)"))
def _noise_smoother(ev, th):
    return [Comparison(f"{_n(c)} / proposed, link {j + 1}",
                       _ratio(ev.chat(c, "noise")[j], ev.chat("proposed", "noise")[j]), ">=",
                       th.significant) for c in COMPARED[1:] for j in (0, 1)]


# --------------------------------------------------------------------------------------------
# 6.3 Robustness to external disturbances, 7 Conclusion
# --------------------------------------------------------------------------------------------


@_claim("dist_accuracy", "6.3",
        "Tracking error variations in Figs. 7b and 8b reveal that proposed control has good "
        "accuracy.",
        "Under the external disturbance the proposed law tracks with good accuracy.",
        "RMS error after the transient [rad]",
        lambda th: f"proposed RMS error < {th.negligible_error:g} rad on both links")
def _dist_accuracy(ev, th):
    return [Comparison(f"RMS proposed, link {j + 1} [rad]",
                       ev.paper.m("rms", "proposed", "disturbance")[j], "<", th.negligible_error)
            for j in (0, 1)]


@_claim("dist_smaller_torque", "6.3",
        "In addition, torque input for the proposed approach is significantly smaller, "
        "especially for link 1 as in Fig. 7c.",
        "Under the external disturbance the proposed law needs significantly less torque on "
        "link 1 than each other controller.",
        "control energy: integral of tau_1^2 over 0-5 s [N^2 m^2 s]",
        lambda th: f"each other controller's link-1 energy / proposed's >= {th.significant:g}",
        note=lambda ev, th: (
            "every controller must cancel the same external torque d(t), so most of each torque "
            "is the same disturbance rejection"))
def _dist_smaller_torque(ev, th):
    en = {c: ev.paper.m("energy", c, "disturbance")[0] for c in COMPARED}
    return [Comparison(f"{_n(c)} / proposed", _ratio(en[c], en["proposed"]), ">=", th.significant)
            for c in COMPARED[1:]]


@_claim("concl_effort", "7",
        "... the proposed scheme can track the desired trajectory well, while it is more "
        "effective and robust than computed torque method and slightly better than SMC in terms "
        "of control effort required to get good tracking and steady-state error.",
        "The proposed law needs less control effort than CTC and than SMC in each test.",
        "control energy, both links summed, per scenario [N^2 m^2 s]",
        lambda th: "proposed / CTC and proposed / SMC < 1, per scenario (6 comparisons)")
def _concl_effort(ev, th):
    tot = {c: [ev.paper.m("energy", c, s).sum() for s in _TESTS] for c in ("proposed", "ctc", "smc")}
    return [Comparison(f"proposed / {_n(c)}, {s}", _ratio(tot["proposed"][k], tot[c][k]), "<", 1.0)
            for c in ("ctc", "smc") for k, s in enumerate(_TESTS)]


@_claim("concl_smooth_vs_pdsmc", "7",
        "Also, the proposed method is better than PD-SMC in terms of required torque because "
        "there is a considerable amount of chattering in control signal of PD-SMC method, while "
        "the control signal in proposed method is smooth.",
        "In each test PD-SMC's torque varies significantly more than the proposed law's.",
        "chattering index, per scenario [N m/s]",
        lambda th: f"PD-SMC / proposed >= {th.significant:g}, per scenario and link "
                   "(6 comparisons)", chattering=True)
def _concl_smooth(ev, th):
    return [Comparison(f"PD-SMC / proposed, {s}, link {j + 1}",
                       _ratio(ev.chat("pdsmc", s)[j], ev.chat("proposed", s)[j]), ">=",
                       th.significant) for s in _TESTS for j in (0, 1)]


@_claim("sat_avoids_chattering", "6",
        "The signum function is replaced by a saturation function with boundary values of "
        "+-0.05 to avoid chattering.",
        "With the gains of Remark 3, the saturation avoids the chattering that the same law "
        "with sgn has (tau = kp e + h sgn(s), same kp, h, c), without feedback noise.",
        "chattering index, noise-free scenarios [N m/s]",
        lambda th: f"the law with sat < {th.chatter_level:g} N m/s (does not chatter) and the "
                   f"law with sgn >= {th.chatter_level:g} N m/s (chatters), per scenario and link "
                   "(12 comparisons); with feedback noise see noise_smoother",
        chattering=True,
        note=lambda ev, th: (
            "matched gains: both laws have the kp, h and c of Remark 3, so the comparison "
            "isolates the sgn -> sat replacement. It says nothing about feedback noise, where the "
            "saturated law's torque jumps to +-h at the noise steps (noise_smoother)"))
def _sat_avoids(ev, th):
    out = []
    for s in _NOISE_FREE:
        for j in (0, 1):
            out.append(Comparison(f"with sat, {s}, link {j + 1} [N m/s]",
                                  ev.chat("proposed", s)[j], "<", th.chatter_level))
            out.append(Comparison(f"with sgn, {s}, link {j + 1} [N m/s]",
                                  ev.chat(SGN_LABEL, s)[j], ">=", th.chatter_level))
    return out


# --------------------------------------------------------------------------------------------
# Model free (abstract, Remark 1, 7) and the vertical-plane extension
# --------------------------------------------------------------------------------------------


def _arm_rms(ev, vertical: bool):
    arms = ev.arms
    if arms is None:
        raise NotChecked("the model-free experiment was not run")
    out = []
    for i, (c, arm) in enumerate(arms.labels):
        if c != "proposed" or arm == "nominal" or (arm == "vertical plane") != vertical:
            continue
        r = arms.metrics["rms"][i]
        if arms.failed is not None and arms.failed[i]:
            r = np.full(2, np.inf)
        out.append((arm, r))
    if not out:
        raise NotChecked("no such arm of the proposed law in the experiment")
    return out


def _model_free_note(ev, th):
    dt = f" ({ev.arms.dt * 1e3:g} ms at the ledger's largest step)" if ev.arms is not None else ""
    return ("the arms are simulated at a step of their own" + dt + ": the lighter arms are "
            "stiffer. Choosing h by condition (18) needs the arm's model bounds (m_ii, m_ij, n^+, "
            "g^+), so the design of the gains is not model free; the arm in a vertical plane, "
            "outside the paper's setting, is the extension finding vertical_plane")


@_claim("model_free", "abstract; Remark 1; 7",
        "The proposed control design procedure is model free, which means there is no need to "
        "determine the model of the manipulator in contrast with standard SMC.",
        "The gains of Remark 3, untuned, track on arms the paper did not test, in its setting "
        "(a horizontal plane).",
        "RMS error after the transient [rad] on the horizontal arms of the model-free experiment",
        lambda th: f"proposed RMS error < {th.negligible_error:g} rad on both links of every "
                   "off-nominal horizontal arm, and no run diverges (CTC and SMC keep the "
                   "nominal model and are shown beside, not judged)", note=_model_free_note)
def _model_free(ev, th):
    return [Comparison(f"{arm}, link {j + 1} [rad]", r[j], "<", th.negligible_error)
            for arm, r in _arm_rms(ev, vertical=False) for j in (0, 1)]


@_claim("vertical_plane", "extension: the arm in a vertical plane",
        "", "The gains of Remark 3, untuned, hold the arm in a vertical plane (gravity "
        "9.81 m/s^2, angles from the horizontal), which the paper excludes (section 6: the "
        "manipulator operates on a horizontal plane).",
        "RMS error after the transient [rad] of the proposed law on the vertical-plane arm",
        lambda th: f"proposed RMS error < {th.negligible_error:g} rad on both links",
        kind="extension",
        note=lambda ev, th: (
            "holding the arm near qd(0) needs a gravity torque of "
            f"{_g(ev.need('gravity_torque')[0])} N m on joint 1, against h = "
            f"{_g(ev.need('h')[0])} N m plus kp |e1|: the arm sags. A law without an integral or "
            "a gravity term cannot hold it near the reference"))
def _vertical_plane(ev, th):
    return [Comparison(f"{arm}, link {j + 1} [rad]", r[j], "<", th.negligible_error)
            for arm, r in _arm_rms(ev, vertical=True) for j in (0, 1)]


# --------------------------------------------------------------------------------------------
# The design (Remark 3, Theorem 1, Theorem 3)
# --------------------------------------------------------------------------------------------


def _kp_note(ev, th):
    lmi = ev.extras.get("lmi")
    text = ("A_new = [[0, I], [-Kp, 0]] has trace 0, so it is Hurwitz for no Kp: (60)-(61) with "
            "K = [[0, 0], [Kp, 0]] is infeasible for every Kp (a dual certificate proves it "
            "without the solver, notebook 04)")
    if lmi is not None:
        K = np.asarray(lmi["paper_free_X"]["K"], float)
        off = np.abs(K - np.diag(np.diag(K))).max() / np.abs(np.diag(K)).min()
        text += (f". With X free, as (64) is printed, K = P^-1 X is about "
                 f"{np.mean(np.diag(K)):.3g} I (off-diagonal entries below {_pow10(off):g} of "
                 "it): a uniform damping of every state, the kinematic rows included, that no "
                 "torque can produce, not a P gain. The boundary-layer certificate does not "
                 "determine kp either (its gamma is flat in kp, notebook 04)")
    return text


def _pow10(x: float) -> float:
    """Return the least power of ten above ``x`` (> 0): a bound stable under rounding noise."""
    return 10.0 ** math.ceil(math.log10(x)) if x > 0 else 0.0


@_claim("kp_from_lmi", "Remark 3",
        "MATLAB LMI toolbox is used to solve the inequalities in (60) and (61) for variables P "
        "and k. Resulting control parameters are kp1 = 5, kp2 = 5.",
        "kp = 5 comes from solving the LMI (60)-(61): A_new is Hurwitz (Theorem 2) and the LMI "
        "is feasible.",
        "max Re eig(A_new), A_new = [[0, I], [-Kp, 0]] (numpy); the solver's status of (60)-(61)",
        lambda th: "max Re eig(A_new) < 0, and the LMI solved as feasible (1 = yes) when supplied",
        scope="design", note=_kp_note)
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


def _box_text(ev):
    b = ev.need("error_box")
    return f"e_max = {b['e_max']:g} rad, e'_max = {b['de_max']:g} rad/s"


def _h18_note(ev, th):
    parts = []
    runs = ev.extras.get("condition18_runs")
    if runs:
        worst = max(runs, key=lambda s: runs[s].h_required[0])
        hr = runs[worst].h_required
        meets = "meets" if runs[worst].satisfied.all() else "misses"
        parts.append(f"(18) along the runs (each sample's measured q'', reaching phase "
                     f"included): least h = {_g(hr[0])}, {_g(hr[1])} N m ({worst}), which the "
                     f"paper's h {meets}")
    peak = ev.extras.get("condition18_peak")
    if peak is not None:
        parts.append(f"(18) with the runs' peak |q''| = {_g(peak.detail['ddq_max'][0])}, "
                     f"{_g(peak.detail['ddq_max'][1])} rad/s^2 at every grid state: least h = "
                     f"{_g(peak.h_required[0])}, {_g(peak.h_required[1])} N m, which the paper's h "
                     f"{'meets' if peak.satisfied.all() else 'misses on joint 1'}")
    text = (f"a priori the chain's h-to-h gain has spectral radius "
            f"{ev.need('condition18').detail['max_spectral_radius_B']:.3g} > 1 on the box "
            f"{_box_text(ev)}, and on any smaller one (notebook 03)")
    if parts:
        text += ("; the two other readings use accelerations produced by the tested h itself "
                 "(circular): shown, not counted. " + "; ".join(parts))
    return text


@_claim("h_satisfies_18", "Remark 3",
        "The values of robust gain h and slope of sliding surface c are selected to satisfy (18) "
        "as follows: (h1, c1) = (55, 5), (h2, c2) = (55, 5).",
        "h = (55, 55), c = (5, 5) satisfy condition (18) a priori: at every state of the error "
        "box, with |q''| bounded from the torque as the proof needs.",
        "least h of (18) a priori over the grid of states (theorem1.condition18_grid) [N m]",
        lambda th: f"least h_i <= the paper's h_i, per joint, over the error box e_max = "
                   f"{th.e_max:g} rad, e'_max = {th.de_max:g} rad/s",
        scope="design", note=_h18_note)
def _h_satisfies_18(ev, th):
    g = ev.need("condition18")
    return [Comparison(f"least h_{j + 1} of (18) a priori (inf: no finite h) vs h = {g.h[j]:g}",
                       g.h_required[j], "<=", g.h[j]) for j in (0, 1)]


def _reach_note(ev, th):
    r = ev.need("reaching")
    text = (f"joint 1 fails for a box-independent reason: with equal gains its margin is "
            f"(W11 - |W12|) h - a_1 and W11 - |W12| = (m22 - |m12|) / det M < 0 wherever "
            f"|m12| > m22 (|q2| < pi/2), however large h. The least pair "
            f"({_g(r.h_least[0])}, {_g(r.h_least[1])}) N m is for the box {_box_text(ev)} and "
            f"grows with it (notebook 02)")
    times = ev.extras.get("reaching_times")
    if times:
        t1 = max(float(v[0]) for v in times.values())
        inside = all(float(v[1]) == 0.0 for v in times.values())
        text += (f". The behaviour holds in the simulations: in every noise-free run s_1 enters "
                 f"the layer within {t1 * 1e3:.3g} ms"
                 + (" and s_2 starts inside it" if inside else ""))
    return text


@_claim("h_reaches", "Theorem 1; Remark 3",
        "... it is possible to select proper control parameters kpi, hi that guarantee stability "
        "of the closed-loop system ... Moreover the final tracking error and its derivative are "
        "both convergent to zero.",
        "Remark 3's h guarantees that s reaches the boundary layer from every state of the "
        "error box (what condition (18) is for).",
        "margin W_ii h_i - |W_ij| h_j - a_i of the sharper sufficient reaching condition over the "
        "grid (theorem1.reaching_lp) [rad/s^2]",
        lambda th: f"margin > 0 on both joints with the paper's h over the error box e_max = "
                   f"{th.e_max:g} rad, e'_max = {th.de_max:g} rad/s (a sufficient condition: "
                   "failing it is 'not established')",
        scope="design", sufficient=True, note=_reach_note)
def _h_reaches(ev, th):
    r = ev.need("reaching")
    return [Comparison(f"margin joint {j + 1} at h = ({r.h[0]:g}, {r.h[1]:g})",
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


#: the findings the paper does not claim (kind ``"extension"``), listed apart in the ledger
EXTENSION_CLAIMS: tuple[ClaimSpec, ...] = (_vertical_plane, LEDGER_CLAIM)


def paper_registry() -> dict[str, ClaimSpec]:
    """Return the ledger's registry: :data:`PAPER_CLAIMS`, then :data:`EXTENSION_CLAIMS`.

    Returns
    -------
    dict
        key -> ClaimSpec, in that order (a new dict on every call).
    """
    registry: dict[str, ClaimSpec] = {}
    for spec in (*PAPER_CLAIMS, *EXTENSION_CLAIMS):
        register(spec, registry)
    return registry


def paper_ledger(plant, controllers: Mapping, scenarios: Mapping, reference, *,
                 paper_lmi_status: str | None = None, lmi: Mapping | None = None, batch=None,
                 digital=None, thresholds: Thresholds | None = None,
                 registry: Mapping | None = None, extras: Mapping | None = None,
                 runs: Sequence[Evidence] | None = None, **run_kw) -> list[Claim]:
    """Build the whole ledger: the runs, the design ingredients, :func:`build_ledger`.

    Parameters
    ----------
    plant, controllers, scenarios : as in :func:`ptsmc.audit.evidence.ledger_runs`
    reference : Reference
        Eq. (67), for the grid of condition (18) and the reaching LP.
    paper_lmi_status : str, optional
        Solver status of the paper's LMI (60)-(61) (``ptsmc lmi``), for ``kp_from_lmi``.
    lmi : mapping, optional
        :func:`ptsmc.audit.lmi_report.lmi_summary`, for the note of ``kp_from_lmi``.
    batch : SimulationResult, optional
        The section 6 batch with trajectories: the readings of (18) along its noise-free runs
        and the reaching times (:func:`ptsmc.audit.evidence.design_evidence`).
    digital : Scenario, optional
        The sampled controller of the finding ``remark3_1khz`` (the data's ``[digital]``).
    thresholds, registry : as in :func:`ptsmc.audit.ledger.build_ledger`
    extras : mapping, optional
        More ingredients for registered claims (merged over the design ones).
    runs : sequence of Evidence, optional
        Runs already simulated by :func:`ptsmc.audit.evidence.ledger_runs` (then ``run_kw``
        must be empty).
    **run_kw
        Passed to :func:`ptsmc.audit.evidence.ledger_runs` (``n_seeds``, ``seed``, ``dt``,
        ``refinements``, ``arms``).

    Returns
    -------
    list of Claim
        As :func:`ptsmc.audit.ledger.build_ledger`.

    Raises
    ------
    InputError
        Both ``runs`` and ``ledger_runs`` arguments.
    """
    th = Thresholds.from_data() if thresholds is None else thresholds
    if runs is None:
        runs = ledger_runs(plant, controllers, scenarios, thresholds=th, **run_kw)
    elif run_kw:
        raise InputError(f"pass either runs or ledger_runs arguments, not both: {sorted(run_kw)}")
    law = controllers["proposed"]
    design = design_evidence(plant, law, reference, thresholds=th,
                             paper_lmi_status=paper_lmi_status, lmi=lmi, batch=batch,
                             digital=digital)
    return build_ledger(runs, thresholds=th,
                        registry=paper_registry() if registry is None else registry,
                        extras={**design, **(extras or {})})
