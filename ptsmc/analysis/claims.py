r"""The claims ledger: each claim of the paper's sections 6-7 against a measured number.

:func:`build_ledger` turns the section 6 batch (:func:`ptsmc.reproduce.paper_batch`) into a list of
:class:`Claim`; every verdict is computed from the metrics (:mod:`ptsmc.metrics`) or the recorded
trajectories by the rule stated in the claim's ``criterion``, never typed by hand. The words the
paper uses ("significantly", "much smoother", "similar") are turned into explicit thresholds:

=====================  ==========================================================================
word in the paper      threshold used here
=====================  ==========================================================================
no significant         every controller's steady-state RMS error below ``NEGLIGIBLE_ERROR``
difference / good      = 1 mrad: 1/40 of the +-0.04 rad error axes of Figs. 2b-8b, invisible there
accuracy
similar                ratio of the two values within [1/``SIMILAR``, ``SIMILAR``], SIMILAR = 1.5
significantly / much   ratio of at least ``SIGNIFICANT`` = 2
higher, smaller
sensitive to noise     torque variation (chattering index) under noise at least
                       ``SENSITIVE`` = 10 times the noise-free (nominal) one
chatters               chattering index at least ``SIGNIFICANT`` x that of every other controller,
                       and above ``CHATTER_LEVEL`` = 100 N m/s
avoids chattering      chattering index at most 1/``CHATTER_FREE`` = 1/10 of the sgn law's (PD-SMC)
quickest recovery      smallest recovery time, compared on the links with a visible transient:
                       some controller's transient peak |e| above ``NEGLIGIBLE_ERROR``
=====================  ==========================================================================

Condition (18) is checked two ways (:func:`build_ledger`, ``h_min`` and ``h_min_observed``): a
priori over a grid of states with the accelerations bounded from the torque, as the proof needs,
and a posteriori along the simulated runs with their measured accelerations.

Verdicts: ``supported`` (every comparison the claim makes holds), ``refuted`` (none holds),
``partly supported`` (some hold: the ``measured`` text says which) and ``not checked`` (the
ingredient, e.g. an LMI solve, was not supplied).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ptsmc.analysis.lmi_paper import anew
from ptsmc.control.controllers import COMPARED, CONTROLLER_LABELS

__all__ = [
    "Claim",
    "VERDICTS",
    "build_ledger",
    "format_ledger",
    "verdict_counts",
    "check_verdicts",
    "NEGLIGIBLE_ERROR",
    "SIMILAR",
    "SIGNIFICANT",
    "SENSITIVE",
    "CHATTER_LEVEL",
    "CHATTER_FREE",
]

VERDICTS = ("supported", "partly supported", "refuted", "not checked")
NEGLIGIBLE_ERROR = 1e-3   # [rad]
SIMILAR = 1.5
SIGNIFICANT = 2.0
SENSITIVE = 10.0
CHATTER_LEVEL = 100.0     # [N m/s]
CHATTER_FREE = 10.0


@dataclass(frozen=True)
class Claim:
    """One line of the ledger.

    Attributes
    ----------
    key : str
        Short identifier, e.g. ``"noise_smoother"``.
    section : str
        Where the paper says it ("6.1", "6.2", "6.3", "7", "Remark 3").
    claim : str
        The claim, close to the paper's words.
    metric : str
        What is measured, with unit.
    measured : str
        The measured values, 3 significant digits.
    criterion : str
        The rule that turns the numbers into the verdict.
    verdict : str
        One of :data:`VERDICTS`.
    """

    key: str
    section: str
    claim: str
    metric: str
    measured: str
    criterion: str
    verdict: str


def _verdict(ok: list[bool]) -> str:
    n = sum(bool(x) for x in ok)
    return "supported" if n == len(ok) else "refuted" if n == 0 else "partly supported"


def _g(x) -> str:
    return f"{float(x):.3g}"


class _Metrics:
    """Accessors on a SimulationResult: metric(name, controller, scenario) -> (2,) per joint."""

    def __init__(self, result):
        self.r = result

    def m(self, name, ctrl, scen) -> np.ndarray:
        return self.r.metric(name)[self.r.index(ctrl, scen)]

    def window(self, fn: Callable, ctrl, scen, t0=0.0, t1=None) -> np.ndarray:
        r = self.r
        if r.x.shape[1] == 0:
            raise ValueError("result has no recorded trajectories; simulate with record_every >= 1")
        i = r.index(ctrl, scen)
        t1 = r.transient if t1 is None else t1
        sel = (r.t >= t0) & (r.t <= t1)
        return fn(r.t[sel], r.e[i, sel], r.tau[i, sel])


def _iae(t, e, tau):
    """Integral of |e| over the window (trapezoid) [rad s], per joint."""
    a = np.abs(e)
    return np.sum(0.5 * (a[1:] + a[:-1]) * np.diff(t)[:, None], axis=0)


def recovery_time(t, e) -> np.ndarray:
    """Time [s] at which |e| first falls below 10 % of its peak, after the peak; per joint.

    Parameters
    ----------
    t : ndarray, shape (T,)
    e : ndarray, shape (T, 2)
        Tracking error over the transient window.
    """
    out = np.empty(e.shape[1])
    for j in range(e.shape[1]):
        a = np.abs(e[:, j])
        k = int(np.argmax(a))
        below = np.flatnonzero(a[k:] <= 0.1 * a[k])
        out[j] = t[k + below[0]] if below.size else np.inf
    return out


def _per(vals: dict, fmt=_g) -> str:
    return "; ".join(f"{CONTROLLER_LABELS.get(c, c)} {fmt(v[0])}/{fmt(v[1])}" for c, v in vals.items())


def build_ledger(result, paper_lmi_status: str | None = None, h_min: float | None = None,
                 h_paper: float | None = None, h_min_observed: float | None = None) -> list[Claim]:
    """Every claim of sections 6-7 (and Remark 3) with the measured metric and a computed verdict.

    Parameters
    ----------
    result : SimulationResult
        The section 6 batch: controllers ``proposed, ctc, smc, pdsmc`` in scenarios ``nominal,
        uncertainty, noise, disturbance`` with recorded trajectories
        (:func:`ptsmc.reproduce.paper_batch`).
    paper_lmi_status : str, optional
        The solver's status for the paper's LMI (60)-(61) with the structure K = [[0, 0], [Kp, 0]]
        (e.g. ``"infeasible"`` from the LMI module). The claim "kp = 5 comes from the LMI" is
        always checked against the eigenvalues of A_new (numpy); the status is added when given.
    h_min : float, optional
        Smallest switching gain satisfying condition (18) of Theorem 1 a priori, over a grid of
        states (:func:`ptsmc.theorem1.condition18_grid`, accelerations bounded from the torque).
    h_paper : float, optional
        The paper's h (Remark 3); default the smaller h of the result's proposed law.
    h_min_observed : float, optional
        The same a posteriori, along the simulated runs with their measured accelerations
        (:func:`ptsmc.theorem1.condition18_runs`). With neither value the claim "h = 55 satisfies
        (18)" is ``not checked``; with both, each is one comparison of the verdict.

    Returns
    -------
    list of Claim
        In the paper's order. "x/y" in ``measured`` is joint 1 / joint 2.

    Raises
    ------
    ValueError
        A needed (controller, scenario) row is missing, or no trajectories were recorded.
    """
    M = _Metrics(result)
    out: list[Claim] = []

    def add(key, section, claim, metric, measured, criterion, verdict):
        out.append(Claim(key, section, claim, metric, measured, criterion, verdict))

    def table(name, scen, ctrls=COMPARED):
        return {c: M.m(name, c, scen) for c in ctrls}

    # ---- 6.1 model uncertainty ---------------------------------------------------------------
    rms = table("rms", "uncertainty")
    add("unc_steady_state", "6.1",
        "Under model uncertainty the steady-state tracking of the four controllers shows no "
        "significant difference.",
        "RMS error after the transient [rad]", _per(rms),
        f"every controller's RMS error < {NEGLIGIBLE_ERROR:g} rad on both links",
        _verdict([bool(np.all(v < NEGLIGIBLE_ERROR)) for v in rms.values()]))

    rec = {c: M.window(lambda t, e, tau: recovery_time(t, e), c, "uncertainty") for c in COMPARED}
    pk = {c: M.window(lambda t, e, tau: np.abs(e).max(axis=0), c, "uncertainty") for c in COMPARED}
    visible = [j for j in (0, 1) if max(pk[c][j] for c in COMPARED) > NEGLIGIBLE_ERROR]
    fastest = [min(rec, key=lambda c, j=j: rec[c][j]) for j in visible]
    add("unc_ctc_fastest", "6.1",
        "In transient, CTC has the quickest recovery toward the desired track.",
        "recovery time: |e| back below 10 % of its transient peak [s]; transient peak |e| [rad]",
        _per(rec) + "; peak " + _per(pk),
        f"CTC has the smallest recovery time on each link whose transient peak |e| exceeds "
        f"{NEGLIGIBLE_ERROR:g} rad for some controller (compared: "
        f"{', '.join(f'link {j + 1}' for j in visible) or 'none'})",
        _verdict([f == "ctc" for f in fastest]) if visible else "not checked")

    iae = {c: M.window(_iae, c, "uncertainty") for c in COMPARED}
    add("unc_transient_vs_smc", "6.1",
        "Proposed control and PD-SMC have slightly better transient responses than SMC.",
        "IAE over the transient window 0-1 s [rad s]", _per(iae),
        "proposed and PD-SMC each below SMC, per link (4 comparisons)",
        _verdict([bool(iae[c][j] < iae["smc"][j]) for c in ("proposed", "pdsmc") for j in (0, 1)]))

    peak = table("peak_tau", "uncertainty")
    add("unc_transient_torque", "6.1",
        "Transient torque of CTC and SMC is significantly higher than the proposed law's in link 1.",
        "peak |tau| [N m]", _per(peak),
        f"CTC and SMC peak |tau_1| >= {SIGNIFICANT:g} x the proposed law's",
        _verdict([bool(peak[c][0] >= SIGNIFICANT * peak["proposed"][0]) for c in ("ctc", "smc")]))

    ch = table("chattering", "uncertainty")
    others = [c for c in COMPARED if c != "pdsmc"]
    chat = [bool(ch["pdsmc"][j] >= CHATTER_LEVEL
                 and all(ch["pdsmc"][j] >= SIGNIFICANT * ch[c][j] for c in others)) for j in (0, 1)]
    add("unc_pdsmc_chatters", "6.1",
        "The torque of PD-SMC suffers from high chattering, especially in link 2.",
        "chattering index: total variation of tau per second [N m/s]", _per(ch),
        f"PD-SMC >= {CHATTER_LEVEL:g} N m/s and >= {SIGNIFICANT:g} x every other controller on "
        "both links, and higher on link 2 than on link 1",
        _verdict(chat + [bool(ch["pdsmc"][1] > ch["pdsmc"][0])]))

    # ---- 6.2 noise ---------------------------------------------------------------------------
    chn, ch0 = table("chattering", "noise"), table("chattering", "nominal")
    ratio = {c: chn[c] / np.maximum(ch0[c], 1e-300) for c in COMPARED}
    add("noise_ctc_sensitive", "6.2",
        "CTC is highly sensitive to noise: high variation of the control signal.",
        "chattering index under noise / without noise (nominal) [-]", _per(ratio),
        f"CTC's ratio >= {SENSITIVE:g} on both links",
        _verdict([bool(ratio["ctc"][j] >= SENSITIVE) for j in (0, 1)]))
    add("noise_pdsmc_sensitive", "6.2",
        "PD-SMC is highly sensitive to noise: high variation of the control signal.",
        "chattering index under noise / without noise (nominal) [-]", _per(ratio),
        f"PD-SMC's ratio >= {SENSITIVE:g} on both links",
        _verdict([bool(ratio["pdsmc"][j] >= SENSITIVE) for j in (0, 1)]))
    pairs = [bool(chn[a][j] < chn[b][j]) for a in ("smc", "proposed") for b in ("ctc", "pdsmc")
             for j in (0, 1)]
    add("noise_smc_proposed_less_sensitive", "6.2",
        "SMC and the proposed law give torque variations less sensitive to noise than CTC and PD-SMC.",
        "chattering index under noise [N m/s]", _per(chn),
        "each of SMC, proposed below each of CTC, PD-SMC, per link (8 comparisons)",
        _verdict(pairs))
    rmsn = table("rms", "noise")
    sim = rmsn["proposed"] / rmsn["smc"]
    add("noise_similar_tracking", "6.2",
        "SMC and the proposed law exhibit similar tracking performance under noise.",
        "RMS error after the transient [rad]", _per(rmsn),
        f"proposed / SMC within [1/{SIMILAR:g}, {SIMILAR:g}] on both links",
        _verdict([bool(1 / SIMILAR <= s <= SIMILAR) for s in sim]))
    add("noise_suppression", "6.2",
        "Fig. 4 shows clearly the high ability of the proposed scheme to suppress noise.",
        "RMS error after the transient [rad]", _per(rmsn),
        "the proposed law has the smallest RMS error of the four, per link",
        _verdict([min(rmsn, key=lambda c, j=j: rmsn[c][j]) == "proposed" for j in (0, 1)]))
    add("noise_smoother", "6.2",
        "The torque of each link varies much more smoothly under the proposed law than under "
        "CTC, SMC and PD-SMC.",
        "chattering index under noise [N m/s]", _per(chn),
        f"proposed <= 1/{SIGNIFICANT:g} of each other controller's, per link (6 comparisons)",
        _verdict([bool(chn["proposed"][j] * SIGNIFICANT <= chn[c][j])
                  for c in ("ctc", "smc", "pdsmc") for j in (0, 1)]))

    # ---- 6.3 disturbance ---------------------------------------------------------------------
    rmsd = table("rms", "disturbance")
    add("dist_accuracy", "6.3",
        "Under the external disturbance the proposed law has good accuracy.",
        "RMS error after the transient [rad]", _per(rmsd),
        f"proposed RMS error < {NEGLIGIBLE_ERROR:g} rad on both links",
        _verdict([bool(v < NEGLIGIBLE_ERROR) for v in rmsd["proposed"]]))
    en = table("energy", "disturbance")
    add("dist_smaller_torque", "6.3",
        "The torque of the proposed law is significantly smaller, especially for link 1.",
        "control energy: integral of tau^2 over 0-5 s [N^2 m^2 s]", _per(en),
        f"proposed energy on link 1 <= 1/{SIGNIFICANT:g} of each other controller's",
        _verdict([bool(en["proposed"][0] * SIGNIFICANT <= en[c][0]) for c in ("ctc", "smc", "pdsmc")]))

    # ---- 7 conclusion ------------------------------------------------------------------------
    tests = ("uncertainty", "noise", "disturbance")
    tot = {c: np.array([M.m("energy", c, s).sum() for s in tests]) for c in COMPARED}
    add("concl_effort", "7",
        "The proposed law is more effective than CTC and slightly better than SMC in the control "
        "effort needed for good tracking.",
        "control energy, both links summed, per scenario uncertainty/noise/disturbance [N^2 m^2 s]",
        "; ".join(f"{CONTROLLER_LABELS[c]} " + "/".join(_g(v) for v in tot[c]) for c in COMPARED),
        "proposed below CTC and below SMC, per scenario (6 comparisons)",
        _verdict([bool(tot["proposed"][k] < tot[c][k]) for c in ("ctc", "smc")
                  for k in range(len(tests))]))
    chs = {s: table("chattering", s, ("proposed", "pdsmc")) for s in tests}
    add("concl_smooth_vs_pdsmc", "7",
        "PD-SMC's control signal chatters considerably while the proposed law's is smooth.",
        "chattering index proposed vs PD-SMC, per scenario [N m/s]",
        "; ".join(f"{s}: proposed {_g(chs[s]['proposed'][0])}/{_g(chs[s]['proposed'][1])}, "
                  f"PD-SMC {_g(chs[s]['pdsmc'][0])}/{_g(chs[s]['pdsmc'][1])}" for s in tests),
        f"proposed <= 1/{SIGNIFICANT:g} of PD-SMC's, per scenario and link (6 comparisons)",
        _verdict([bool(chs[s]["proposed"][j] * SIGNIFICANT <= chs[s]["pdsmc"][j])
                  for s in tests for j in (0, 1)]))

    # ---- Remark 3 and the design -------------------------------------------------------------
    free = [s for s in ("nominal", "uncertainty", "disturbance")]
    sat_ok = [bool(M.m("chattering", "proposed", s)[j] * CHATTER_FREE
                   <= M.m("chattering", "pdsmc", s)[j])
              for s in free for j in (0, 1)]
    add("sat_avoids_chattering", "Remark 3",
        "Replacing sgn by a saturation of boundary +-0.05 avoids chattering.",
        "chattering index of the proposed law (sat) vs PD-SMC (sgn), noise-free scenarios [N m/s]",
        "; ".join(f"{s}: proposed {_g(M.m('chattering', 'proposed', s)[0])}/"
                  f"{_g(M.m('chattering', 'proposed', s)[1])}, PD-SMC "
                  f"{_g(M.m('chattering', 'pdsmc', s)[0])}/{_g(M.m('chattering', 'pdsmc', s)[1])}"
                  for s in free),
        f"proposed <= 1/{CHATTER_FREE:g} of PD-SMC's in nominal, uncertainty, disturbance "
        "(6 comparisons); under noise see 'noise_smoother'",
        _verdict(sat_ok))

    row = result.rows[result.index("proposed", "uncertainty")]
    nominal_slot = row.controller.packed()[2]
    add("model_free", "abstract, 7",
        "The proposed controller is model free: it needs no dynamic model of the plant.",
        "nominal-model parameters the law carries (slot of packed())",
        f"{int(np.count_nonzero(nominal_slot))} nonzero of {nominal_slot.size}",
        "no model parameter used", _verdict([not np.any(nominal_slot)]))

    kp = np.asarray(row.controller.kp, float)
    A = anew(kp)
    lam = np.linalg.eigvals(A)
    re_max = float(lam.real.max())
    re_shown = 0.0 if abs(re_max) < 1e-12 else re_max   # no "-0" from rounding noise
    meas = (f"kp = {_g(kp[0])}, {_g(kp[1])}: max Re eig(A_new) = {_g(re_shown)}"
            f" (eigenvalues +-j{_g(np.sqrt(kp[0]))}, +-j{_g(np.sqrt(kp[1]))})")
    ok = [bool(lam.real.max() < 0)]
    if paper_lmi_status is not None:
        meas += f"; solver status of LMI (60)-(61): {paper_lmi_status}"
        ok.append(paper_lmi_status.strip().lower() in ("optimal", "feasible"))
    add("kp_from_lmi", "Remark 3",
        "kp1 = kp2 = 5 comes from solving the LMI (60)-(61); A_new is then Hurwitz (Theorem 2).",
        "eigenvalues of A_new = [[0, I], [-Kp, 0]] (numpy); the solver's status when supplied",
        meas, "A_new Hurwitz (max Re < 0) and, when supplied, the LMI solved as feasible",
        _verdict(ok))

    law = result.rows[result.index("proposed", "nominal")].controller
    h_paper = float(min(law.h)) if h_paper is None else float(h_paper)
    law_c = float(min(law.c))
    given = [(name, v) for name, v in (("h_min", h_min), ("h_min_observed", h_min_observed))
             if v is not None]
    label = {"h_min": "a priori, grid of states", "h_min_observed": "a posteriori, along the noise-free runs"}
    add("h_satisfies_18", "Remark 3",
        f"h = {h_paper:g}, c = {law_c:g} satisfy condition (18) of Theorem 1.",
        "smallest sufficient h of condition (18) [N m]",
        "; ".join(f"{n} = {_g(v)}" + (f" ({label[n]})" if len(given) > 1 else "")
                  for n, v in given) or "not supplied",
        " and ".join(f"{n} <= {h_paper:g}" for n, _ in given) or f"h_min <= {h_paper:g}",
        _verdict([bool(v <= h_paper) for _, v in given]) if given else "not checked")
    return out


def verdict_counts(claims: list[Claim]) -> dict[str, int]:
    """Count the claims per verdict, in the order of :data:`VERDICTS`.

    Parameters
    ----------
    claims : list of Claim
        A ledger.

    Returns
    -------
    dict of str to int
    """
    return {v: sum(c.verdict == v for c in claims) for v in VERDICTS}


def check_verdicts(claims: list[Claim], **expected) -> None:
    """Assert the verdicts of named claims: ``check_verdicts(ledger, refuted=("kp_from_lmi",))``.

    Parameters
    ----------
    claims : list of Claim
        A ledger from :func:`build_ledger`.
    **expected : iterable of str
        One keyword per verdict, spelled with underscores (``supported``, ``partly_supported``,
        ``refuted``, ``not_checked``); its value lists the claim keys expected to carry it.

    Raises
    ------
    ValueError
        A keyword is not a verdict, or a key is not in the ledger.
    AssertionError
        Some claims carry another verdict; the message lists each key, expected and got.
    """
    by_key = {c.key: c.verdict for c in claims}
    wrong = []
    for word, keys in expected.items():
        verdict = word.replace("_", " ")
        if verdict not in VERDICTS:
            raise ValueError(f"verdict keyword must be one of "
                             f"{', '.join(v.replace(' ', '_') for v in VERDICTS)}, got {word!r}")
        keys = [keys] if isinstance(keys, str) else list(keys)
        unknown = [k for k in keys if k not in by_key]
        if unknown:
            raise ValueError(f"claim key(s) not in the ledger: {', '.join(map(repr, unknown))}")
        wrong += [f"{k}: expected {verdict!r}, got {by_key[k]!r}" for k in keys
                  if by_key[k] != verdict]
    if wrong:
        raise AssertionError("claim verdicts differ: " + "; ".join(wrong))


def format_ledger(claims: list[Claim], width: int = 100) -> str:
    """Format the ledger as plain text, one block per claim (stable under nbval: 3 digits).

    Parameters
    ----------
    claims : list of Claim
        A ledger.
    width : int
        Line width of the wrapped text.

    Returns
    -------
    str
        The blocks and a closing ``summary:`` line.
    """
    import textwrap

    def wrap(label, text):
        return textwrap.fill(text, width=width, initial_indent=f"  {label:<10}",
                             subsequent_indent=" " * 12)

    blocks = []
    for c in claims:
        blocks.append("\n".join([
            f"[{c.section}] {c.key}: {c.verdict.upper()}",
            wrap("claim", c.claim), wrap("metric", c.metric), wrap("measured", c.measured),
            wrap("criterion", c.criterion)]))
    counts = verdict_counts(claims)
    blocks.append("summary: " + ", ".join(f"{n} {v}" for v, n in counts.items()))
    return "\n\n".join(blocks)
