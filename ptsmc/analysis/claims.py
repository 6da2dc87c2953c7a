r"""The claims ledger: each claim of the paper's sections 6-7 against measured numbers.

A claim is a :class:`ClaimSpec` in a registry (:data:`REGISTRY`, extended with :func:`register`):
its text, the metric it is measured by, and an ``evaluate`` function that turns one run's
measurements into a list of :class:`Comparison` (a number, a relation, a limit). The words the
paper uses ("significantly", "much smoother", "similar") become the explicit numbers of a
:class:`Thresholds`:

=====================  ==========================================================================
word in the paper      threshold (``Thresholds`` field, default)
=====================  ==========================================================================
no significant         every controller's steady-state RMS error below ``negligible_error``
difference / good      = 1 mrad: 1/40 of the +-0.04 rad error axes of Figs. 2b-8b, invisible there
accuracy
similar                ratio of the two values within [1/``similar``, ``similar``], 1.5
significantly / much   ratio of at least ``significant`` = 2
higher, smaller
sensitive to noise     chattering index under noise at least ``sensitive`` = 10 times the
                       noise-free (nominal) one
chatters               chattering index at least ``significant`` x that of every other controller,
                       and above ``chatter_level`` = 100 N m/s
avoids chattering      chattering index at most 1/``chatter_free`` = 1/10 of the sgn law's (PD-SMC)
quickest recovery      smallest recovery time, compared on the links with a visible transient:
                       some controller's transient peak |e| above ``negligible_error``
model free             the same gains, untuned, keep the RMS error below ``negligible_error`` on
                       arms the paper did not test (:func:`model_free_arms`)
=====================  ==========================================================================

The chattering index
--------------------
The sampled torque's total variation per second (``chattering`` of :mod:`ptsmc.metrics`) grows
like 1/dt for a law that switches at every step (PD-SMC's sgn: about 4.6e3 N m/s at 1 ms,
1.8e4 at 0.25 ms, nominal), so it measures the integrator, not the arm. The ledger uses
``chattering_bw`` (:func:`filtered_variation`): the total variation per second of the torque seen
through a first-order actuator of bandwidth ``Thresholds.actuator_bandwidth`` = 50 Hz. A torque
slower than the actuator scores as before; a switching one scores about ``2 K / T_a`` whatever
the step. Every claim that rests on a chattering index is also evaluated with the old one and the
ledger flags it (``Claim.old_index_verdict``).

Runs and the aggregation rule
-----------------------------
:func:`ledger_runs` simulates the section 6 batch for ``n_seeds`` noise realisations (seed s,
streams 0..n-1) at the steps dt, dt/2, dt/4, in one :func:`ptsmc.simulate.simulate` call per step.
In one run a claim *holds* when **every** comparison it makes holds (the paper states all of
them): a claim that holds in 1 of 6 comparisons does not hold. Across the runs:

* ``supported``: it holds in every run; ``refuted``: it holds in none;
* ``depends on seed``: the outcome differs between noise realisations at some step;
* ``depends on step``: the outcome differs between steps for some realisation;
* ``depends on seed and step``: both;
* ``not checked``: an ingredient (e.g. the LMI solve) was not supplied.

Claims about the design (scope ``"design"``: the LMI, condition (18)) do not depend on a run and
are evaluated once.

Extending the ledger
--------------------
Another module adds a claim with :func:`register` (or passes its own ``registry`` to
:func:`build_ledger`); ``evaluate(evidence, thresholds)`` reads ``evidence.paper`` (the run's
:class:`RunView`), ``evidence.arms`` and ``evidence.extras`` (anything the caller of
:func:`build_ledger` passed in ``extras``) and raises :class:`NotChecked` when its ingredient is
missing.
"""

from __future__ import annotations

import math
import textwrap
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields

import numpy as np
from numba import njit

from ptsmc.analysis.lmi_paper import anew
from ptsmc.control.controllers import COMPARED, CONTROLLER_LABELS
from ptsmc.simulation.metrics import METRIC_NAMES
from ptsmc.simulation.scenarios import SCENARIO_NAMES

__all__ = [
    "Thresholds",
    "Comparison",
    "NotChecked",
    "ClaimSpec",
    "REGISTRY",
    "register",
    "RunView",
    "Evidence",
    "ComparisonSummary",
    "Claim",
    "VERDICTS",
    "filtered_variation",
    "recovery_time",
    "aggregate",
    "ledger_runs",
    "model_free_arms",
    "build_ledger",
    "paper_ledger",
    "design_evidence",
    "format_ledger",
    "verdict_counts",
    "check_verdicts",
]

VERDICTS = ("supported", "refuted", "depends on seed", "depends on step",
            "depends on seed and step", "not checked")
_OPS = {"<": np.less, "<=": np.less_equal, ">": np.greater, ">=": np.greater_equal}


# --------------------------------------------------------------------------------------------
# Thresholds, comparisons, the registry
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Thresholds:
    """The numbers that stand in for the paper's words (module docstring table).

    Parameters
    ----------
    negligible_error : float
        [rad], > 0.
    similar, significant, sensitive, chatter_free : float
        Ratios, > 1.
    chatter_level : float
        [N m/s], > 0.
    actuator_bandwidth : float
        Cut-off f_a [Hz] of the first-order actuator of the chattering index ``chattering_bw``.
    """

    negligible_error: float = 1e-3
    similar: float = 1.5
    significant: float = 2.0
    sensitive: float = 10.0
    chatter_level: float = 100.0
    chatter_free: float = 10.0
    actuator_bandwidth: float = 50.0

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) \
                    or not math.isfinite(v):
                raise ValueError(f"{f.name} must be a finite number, got {v!r}")
            lo = 1.0 if f.name in ("similar", "significant", "sensitive", "chatter_free") else 0.0
            if not v > lo:
                raise ValueError(f"{f.name} must be > {lo:g}, got {v!r}")
            object.__setattr__(self, f.name, float(v))


@dataclass(frozen=True)
class Comparison:
    """One comparison a claim makes: ``value op limit`` (e.g. a ratio ``>= 2``).

    Attributes
    ----------
    label : str
        What is compared, e.g. ``"CTC / proposed, link 1"``.
    value : float
    op : str
        ``"<"``, ``"<="``, ``">"`` or ``">="``.
    limit : float
    """

    label: str
    value: float
    op: str
    limit: float

    def __post_init__(self):
        if self.op not in _OPS:
            raise ValueError(f"op must be one of {', '.join(_OPS)}, got {self.op!r}")
        object.__setattr__(self, "value", float(self.value))
        object.__setattr__(self, "limit", float(self.limit))
        if math.isnan(self.value) or math.isnan(self.limit):
            raise ValueError(f"comparison {self.label!r}: value and limit must not be NaN")

    @property
    def holds(self) -> bool:
        """``value op limit`` (bool)."""
        return bool(_OPS[self.op](self.value, self.limit))


class NotChecked(Exception):
    """Raised by an ``evaluate`` function whose ingredient is missing (verdict "not checked")."""


@dataclass(frozen=True)
class ClaimSpec:
    """A claim of the paper and how it is measured.

    Attributes
    ----------
    key, section, claim, metric : str
        Identifier, where the paper says it, the claim (close to the paper's words), what is
        measured (with unit).
    criterion : callable
        ``criterion(thresholds) -> str``: the rule, in words, with the thresholds filled in.
    evaluate : callable
        ``evaluate(evidence, thresholds) -> list of Comparison``; raise :class:`NotChecked` when
        an ingredient is missing.
    scope : str
        ``"runs"`` (evaluated on every run: seeds x steps) or ``"design"`` (once).
    chattering : bool
        The claim rests on a chattering index: it is also evaluated with the old one.
    """

    key: str
    section: str
    claim: str
    metric: str
    criterion: Callable[[Thresholds], str]
    evaluate: Callable
    scope: str = "runs"
    chattering: bool = False

    def __post_init__(self):
        if self.scope not in ("runs", "design"):
            raise ValueError(f"scope must be 'runs' or 'design', got {self.scope!r}")
        if not (isinstance(self.key, str) and self.key.isidentifier()):
            raise ValueError(f"key must be an identifier, got {self.key!r}")
        if not (callable(self.evaluate) and callable(self.criterion)):
            raise ValueError(f"claim {self.key!r}: evaluate and criterion must be callable")


#: the built-in claims, in the paper's order (key -> ClaimSpec)
REGISTRY: dict[str, ClaimSpec] = {}


def register(spec: ClaimSpec, registry: dict | None = None) -> ClaimSpec:
    """Add a claim to ``registry`` (default :data:`REGISTRY`); a key may be registered once.

    Parameters
    ----------
    spec : ClaimSpec
    registry : dict, optional
        Default :data:`REGISTRY`.

    Returns
    -------
    ClaimSpec
        ``spec``, so that ``register(ClaimSpec(...))`` can stand at import time.

    Raises
    ------
    ValueError
        Not a ClaimSpec, or the key is already registered.
    """
    reg = REGISTRY if registry is None else registry
    if not isinstance(spec, ClaimSpec):
        raise ValueError(f"spec must be a ClaimSpec, got {type(spec).__name__}")
    if spec.key in reg:
        raise ValueError(f"claim {spec.key!r} is already registered")
    reg[spec.key] = spec
    return spec


# --------------------------------------------------------------------------------------------
# Measurements of one run
# --------------------------------------------------------------------------------------------


def filtered_variation(tau, dt: float, bandwidth: float) -> np.ndarray:
    r"""Total variation per second of the torque through a first-order actuator (``chattering_bw``).

    ``y' = (tau - y) / T_a``, ``T_a = 1 / (2 pi f_a)``, ``y(0) = tau(0)``, integrated exactly with
    ``tau`` held at its sample over each step: ``y_{k+1} = tau_k + (y_k - tau_k) exp(-dt / T_a)``;
    the index is ``sum_k |y_{k+1} - y_k| / (K dt)`` [N m/s]. A torque much slower than f_a scores
    its total variation per second (the old index); one that switches between +-K faster than f_a
    scores about ``2 K / T_a``, independent of the step.

    Parameters
    ----------
    tau : array_like, shape (..., K + 1, 2)
        Torque sampled at every step, t_k = k dt [N m] (``simulate(..., record_every=1)``).
    dt : float
        Sample period [s], > 0.
    bandwidth : float
        Actuator cut-off f_a [Hz], > 0.

    Returns
    -------
    ndarray, shape (..., 2)
    """
    tau = np.asarray(tau, dtype=float)
    if tau.ndim < 2 or tau.shape[-1] != 2 or tau.shape[-2] < 2:
        raise ValueError(f"tau must have shape (..., K + 1, 2) with K >= 1, got {tau.shape}")
    if not np.all(np.isfinite(tau)):
        raise ValueError("tau must be finite")
    for name, v in (("dt", dt), ("bandwidth", bandwidth)):
        if isinstance(v, bool) or not isinstance(v, (int, float, np.floating)) \
                or not math.isfinite(v) or v <= 0:
            raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
    a = math.exp(-dt * 2.0 * math.pi * bandwidth)
    flat = np.ascontiguousarray(tau.reshape(-1, tau.shape[-2], 2))
    tv = _filtered_tv(flat, a)
    return tv.reshape(tau.shape[:-2] + (2,)) / (dt * (tau.shape[-2] - 1))


@njit(cache=True)
def _filtered_tv(tau, a):  # pragma: no cover - compiled
    n, T, J = tau.shape
    out = np.zeros((n, J))
    for i in range(n):
        for j in range(J):
            y = tau[i, 0, j]
            tv = 0.0
            for k in range(T - 1):
                y_new = tau[i, k, j] + (y - tau[i, k, j]) * a
                tv += abs(y_new - y)
                y = y_new
            out[i, j] = tv
    return out


def recovery_time(t, e) -> np.ndarray:
    """Time [s] at which |e| first falls below 10 % of its peak, after the peak; per joint.

    Parameters
    ----------
    t : ndarray, shape (T,)
    e : ndarray, shape (T, 2)
        Tracking error over the transient window.

    Returns
    -------
    ndarray, shape (2,)
        ``inf`` for a joint that never comes back below 10 %.
    """
    out = np.empty(e.shape[1])
    for j in range(e.shape[1]):
        a = np.abs(e[:, j])
        k = int(np.argmax(a))
        below = np.flatnonzero(a[k:] <= 0.1 * a[k])
        out[j] = t[k + below[0]] if below.size else np.inf
    return out


@dataclass(frozen=True)
class RunView:
    """The measurements of one run: a batch of (controller, case) rows, one noise realisation.

    Built by :func:`ledger_runs` from simulations, or by hand (tests) from plain arrays.

    Attributes
    ----------
    labels : tuple of (str, str)
        (controller name, scenario or arm name) per row.
    metrics : dict
        Metric name -> array (N, 2): the simulator's :data:`ptsmc.metrics.METRIC_NAMES` and
        ``chattering_bw``.
    t : ndarray, shape (T,)
    e : ndarray, shape (N, T, 2)
        True tracking error [rad] (may be empty (N, 0, 2) if no claim needs windows).
    transient : float
        Start of "after the transient" [s].
    dt : float
        RK4 step [s].
    seed : int
        The noise realisation (stream) of this run.
    failed : ndarray of bool, shape (N,)
    """

    labels: tuple
    metrics: dict
    t: np.ndarray
    e: np.ndarray
    transient: float
    dt: float
    seed: int = 0
    failed: np.ndarray | None = None

    def index(self, controller: str, case: str) -> int:
        """Row of (controller, case); raises :class:`NotChecked` if absent.

        Parameters
        ----------
        controller, case : str
            Controller name and scenario (or arm) name.

        Returns
        -------
        int
        """
        try:
            return self.labels.index((controller, case))
        except ValueError:
            raise NotChecked(f"no row {controller}/{case} in this run") from None

    def m(self, name: str, controller: str, case: str) -> np.ndarray:
        """One metric of (controller, case).

        Parameters
        ----------
        name : str
            A metric of :data:`ptsmc.metrics.METRIC_NAMES` or ``chattering_bw``.
        controller, case : str

        Returns
        -------
        ndarray, shape (2,)
        """
        return np.asarray(self.metrics[name][self.index(controller, case)], float)

    def window(self, fn: Callable, controller: str, case: str, t0=0.0, t1=None) -> np.ndarray:
        """``fn(t, e)`` over ``t0 <= t <= t1`` (default: the transient window).

        Parameters
        ----------
        fn : callable
            ``fn(t (T,), e (T, 2)) -> ndarray (2,)``.
        controller, case : str
        t0, t1 : float
            Window [s]; ``t1`` default the scenario's transient.

        Returns
        -------
        ndarray, shape (2,)
        """
        if self.e.shape[1] == 0:
            raise ValueError("run has no recorded trajectories; simulate with record_every=1")
        i = self.index(controller, case)
        t1 = self.transient if t1 is None else t1
        sel = (self.t >= t0) & (self.t <= t1)
        return fn(self.t[sel], self.e[i, sel])


@dataclass(frozen=True)
class Evidence:
    """What an ``evaluate`` function sees: one run plus what the caller supplied.

    Attributes
    ----------
    paper : RunView
        The section 6 batch (4 controllers x 4 scenarios) of this run.
    arms : RunView or None
        The model-free experiment (:func:`model_free_arms`) at the same step, if run.
    extras : mapping
        Caller-supplied ingredients (``paper_lmi_status``, ``kp``, ``h``, ``condition18``,
        ``condition18_runs``, ``reaching``, or any key another module's claim reads).
    chattering : str
        ``"chattering_bw"`` (the ledger's index) or ``"chattering"`` (the old one).
    """

    paper: RunView
    arms: RunView | None = None
    extras: Mapping = field(default_factory=dict)
    chattering: str = "chattering_bw"

    def chat(self, controller: str, case: str) -> np.ndarray:
        """Return the chattering index in use (``self.chattering``) for (controller, scenario).

        Parameters
        ----------
        controller, case : str

        Returns
        -------
        ndarray, shape (2,)
            [N m/s].
        """
        return self.paper.m(self.chattering, controller, case)

    def need(self, key: str):
        """``extras[key]``; raises :class:`NotChecked` when it was not supplied.

        Parameters
        ----------
        key : str

        Returns
        -------
        object
        """
        if self.extras.get(key) is None:
            raise NotChecked(f"{key} not supplied")
        return self.extras[key]


# --------------------------------------------------------------------------------------------
# The claims of sections 6-7, Remark 3 and the abstract
# --------------------------------------------------------------------------------------------


def _n(c):
    return CONTROLLER_LABELS.get(c, c)


def _claim(key, section, claim, metric, criterion, scope="runs", chattering=False):
    """Register the decorated ``evaluate`` as the claim ``key`` (a decorator)."""
    def deco(fn):
        register(ClaimSpec(key, section, claim, metric, criterion, fn, scope, chattering))
        return fn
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


# --------------------------------------------------------------------------------------------
# Aggregation
# --------------------------------------------------------------------------------------------


def aggregate(outcomes: Mapping) -> str:
    """Aggregate per-run outcomes into a verdict, by the strict rule of the module docstring.

    Parameters
    ----------
    outcomes : mapping
        ``(seed, dt) -> bool`` (the claim holds in that run: every comparison holds) or ``None``
        (not checked in that run).

    Returns
    -------
    str
        One of :data:`VERDICTS`.
    """
    known = {k: bool(v) for k, v in outcomes.items() if v is not None}
    if not known:
        return "not checked"
    vals = set(known.values())
    if vals == {True}:
        return "supported"
    if vals == {False}:
        return "refuted"
    by_step: dict = {}
    by_seed: dict = {}
    for (seed, dt), v in known.items():
        by_step.setdefault(dt, set()).add(v)
        by_seed.setdefault(seed, set()).add(v)
    seed_dep = any(len(v) > 1 for v in by_step.values())
    step_dep = any(len(v) > 1 for v in by_seed.values())
    if seed_dep and step_dep:
        return "depends on seed and step"
    if seed_dep:
        return "depends on seed"
    if step_dep:
        return "depends on step"
    # every seed at one step and every step at one seed agree, yet outcomes differ: the runs
    # do not form a full grid (e.g. each seed at its own step)
    return "depends on seed and step"


@dataclass(frozen=True)
class ComparisonSummary:
    """One comparison over the runs: the reference run's value and the spread."""

    label: str
    op: str
    limit: float
    value: float        # in the reference run (first run: seed 0, the largest step)
    low: float
    high: float
    n_hold: int
    n_runs: int
    verdict: str = ""   # this comparison alone, by :func:`aggregate`


@dataclass(frozen=True)
class Claim:
    """One line of the ledger.

    Attributes
    ----------
    key, section, claim, metric, criterion : str
    verdict : str
        One of :data:`VERDICTS`.
    comparisons : tuple of ComparisonSummary
    n_runs, n_hold : int
        Runs evaluated, runs in which every comparison holds.
    runs : str
        Which runs (e.g. "5 noise realisations x dt 1, 0.5, 0.25 ms").
    old_index_verdict : str or None
        For claims on a chattering index: the verdict with the old index (total variation of the
        sampled torque), which grows like 1/dt.
    note : str
        Why not checked, or extra context (e.g. the a-posteriori (18) value).
    """

    key: str
    section: str
    claim: str
    metric: str
    criterion: str
    verdict: str
    comparisons: tuple = ()
    n_runs: int = 0
    n_hold: int = 0
    runs: str = ""
    old_index_verdict: str | None = None
    note: str = ""

    @property
    def measured(self) -> str:
        """The comparisons as one line of text (reference run, 3 significant digits; str)."""
        return "; ".join(f"{c.label} {_g(c.value)}" for c in self.comparisons)


def _g(x) -> str:
    x = float(x)
    return "inf" if x == math.inf else "-inf" if x == -math.inf else f"{x:.3g}"


def _evaluate(spec, evs, th):
    """Per run: list of Comparison or None (not checked), and the reason."""
    res, why = [], ""
    for ev in evs:
        try:
            comps = list(spec.evaluate(ev, th))
        except NotChecked as exc:
            res.append(None)
            why = str(exc)
            continue
        if not comps:
            raise ValueError(f"claim {spec.key!r} returned no comparison")
        res.append(comps)
    return res, why


def _key(ev):
    return (ev.paper.seed, ev.paper.dt)


def build_ledger(runs: Sequence[Evidence], *, thresholds: Thresholds | None = None,
                 registry: Mapping | None = None, extras: Mapping | None = None) -> list[Claim]:
    """Evaluate every registered claim on every run and aggregate by the strict rule.

    Parameters
    ----------
    runs : sequence of Evidence
        From :func:`ledger_runs` (or built by hand); the first is the reference run shown in
        ``measured``. ``extras`` given here are added to each run's.
    thresholds : Thresholds, optional
        Default ``Thresholds()`` (the module docstring's table).
    registry : mapping, optional
        key -> ClaimSpec, default :data:`REGISTRY`.
    extras : mapping, optional
        Ingredients for design claims: ``kp``, ``paper_lmi_status``, ``condition18``
        (:class:`ptsmc.theorem1.Condition18Result` of the grid), ``condition18_runs`` (dict of
        a-posteriori results), ``reaching`` (:class:`ptsmc.theorem1.ReachingLP`), or a key
        another module's claim reads.

    Returns
    -------
    list of Claim
        In the registry's order.
    """
    th = Thresholds() if thresholds is None else thresholds
    if not isinstance(th, Thresholds):
        raise ValueError(f"thresholds must be a Thresholds, got {type(th).__name__}")
    reg = REGISTRY if registry is None else registry
    runs = list(runs)
    if not runs or not all(isinstance(r, Evidence) for r in runs):
        raise ValueError("runs must be a non-empty sequence of Evidence")
    if extras:
        runs = [Evidence(r.paper, r.arms, {**r.extras, **extras}, r.chattering) for r in runs]
    out = []
    for spec in reg.values():
        evs = runs if spec.scope == "runs" else runs[:1]
        res, why = _evaluate(spec, evs, th)
        outcomes = {_key(ev): (None if r is None else all(c.holds for c in r))
                    for ev, r in zip(evs, res, strict=True)}
        verdict = aggregate(outcomes)
        done = [r for r in res if r is not None]
        summ = ()
        keys = [_key(ev) for ev, r in zip(evs, res, strict=True) if r is not None]
        if done and all(len(r) == len(done[0]) for r in done):
            summ = tuple(
                ComparisonSummary(c.label, c.op, c.limit, c.value,
                                  min(r[k].value for r in done), max(r[k].value for r in done),
                                  sum(r[k].holds for r in done), len(done),
                                  aggregate({kk: r[k].holds for kk, r in zip(keys, done,
                                                                             strict=True)}))
                for k, c in enumerate(done[0]))
        old = None
        if spec.chattering:
            old_evs = [Evidence(e.paper, e.arms, e.extras, "chattering") for e in evs]
            old_res, _ = _evaluate(spec, old_evs, th)
            old = aggregate({_key(ev): (None if r is None else all(c.holds for c in r))
                             for ev, r in zip(old_evs, old_res, strict=True)})
        note = why if verdict == "not checked" else ""
        checked = [ev for ev, r in zip(evs, res, strict=True) if r is not None] or evs
        seeds = sorted({ev.paper.seed for ev in checked})
        steps = sorted({ev.paper.dt for ev in checked}, reverse=True)
        desc = (f"{len(seeds)} noise realisation{'s' if len(seeds) > 1 else ''} x dt "
                + ", ".join(f"{x * 1e3:g}" for x in steps) + " ms")
        if spec.key == "model_free" and done:
            arm_dt = sorted({ev.arms.dt for ev in checked}, reverse=True)
            note = ("the arms are simulated at their own steps, "
                    + ", ".join(f"{x * 1e3:g}" for x in arm_dt) + " ms (the lighter arms are "
                    "stiffer); choosing h by condition (18) would need the arm's model bounds "
                    "(m_ii, m_ij, n^+, g^+), so the design of h is not model free either")
        if spec.key == "h_satisfies_18" and runs[0].extras.get("condition18_runs"):
            post = runs[0].extras["condition18_runs"]
            hmax = np.max([r.h_required for r in post.values()], axis=0)
            note = ("a posteriori along the noise-free runs, every sample including the reaching "
                    f"phase: least h = {_g(hmax[0])}, {_g(hmax[1])} N m; circular (the "
                    "accelerations were produced by the tested h), an illustration only")
        out.append(Claim(spec.key, spec.section, spec.claim, spec.metric, spec.criterion(th),
                         verdict, summ, len(done), sum(bool(v) for v in outcomes.values()),
                         desc if spec.scope == "runs" else "design (once)", old, note))
    return out


def verdict_counts(claims: list[Claim]) -> dict[str, int]:
    """Count the claims per verdict, in the order of :data:`VERDICTS`.

    Parameters
    ----------
    claims : list of Claim

    Returns
    -------
    dict
        Verdict -> count (every verdict, zeros included).
    """
    return {v: sum(c.verdict == v for c in claims) for v in VERDICTS}


def check_verdicts(claims: list[Claim], **expected) -> None:
    """Assert the verdicts of named claims: ``check_verdicts(ledger, refuted=("kp_from_lmi",))``.

    Parameters
    ----------
    claims : list of Claim
        A ledger from :func:`build_ledger`.
    **expected : iterable of str
        One keyword per verdict, spelled with underscores (``supported``, ``refuted``,
        ``depends_on_seed``, ``depends_on_step``, ``depends_on_seed_and_step``, ``not_checked``);
        its value lists the claim keys expected to carry it.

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
    """Format the ledger as plain text, one block per claim (3 significant digits: nbval-stable).

    Each comparison line reads ``label: value op limit [low, high] holds k/n``: the value in the
    reference run, its range over the runs and the number of runs in which it holds.

    Parameters
    ----------
    claims : list of Claim
    width : int
        Line width for wrapping.

    Returns
    -------
    str
        One block per claim and a closing ``summary:`` line.
    """
    def wrap(label, text):
        return textwrap.fill(text, width=width, initial_indent=f"  {label:<10}",
                             subsequent_indent=" " * 12)

    blocks = []
    for c in claims:
        lines = [f"[{c.section}] {c.key}: {c.verdict.upper()}"
                 + (f" (holds in {c.n_hold} of {c.n_runs} runs: {c.runs})" if c.n_runs else ""),
                 wrap("claim", c.claim), wrap("metric", c.metric), wrap("criterion", c.criterion)]
        for s in c.comparisons:
            spread = "" if _g(s.low) == _g(s.high) else f" [{_g(s.low)}, {_g(s.high)}]"
            dep = f" ({s.verdict})" if s.verdict.startswith("depends") else ""
            lines.append(wrap("", f"{s.label}: {_g(s.value)} {s.op} {_g(s.limit)}{spread}, "
                                  f"holds {s.n_hold}/{s.n_runs}{dep}"))
        if c.old_index_verdict is not None:
            flag = "same" if c.old_index_verdict == c.verdict else "CHANGED"
            lines.append(wrap("old index", f"with the old chattering index (total variation of "
                                           f"the sampled torque): {c.old_index_verdict} ({flag})"))
        if c.note:
            lines.append(wrap("note", c.note))
        blocks.append("\n".join(lines))
    counts = verdict_counts(claims)
    blocks.append("summary: " + ", ".join(f"{n} {v}" for v, n in counts.items() if n))
    return "\n\n".join(blocks)


# --------------------------------------------------------------------------------------------
# Running the experiments
# --------------------------------------------------------------------------------------------


def _bandwidth_index(result, bandwidth) -> np.ndarray:
    """``chattering_bw`` of every row of a recorded result, NaN for failed rows (N, 2)."""
    bw = np.full((len(result.rows), 2), np.nan)
    if result.x.shape[1] < 2:
        return bw
    ok = np.isfinite(result.tau).all(axis=(1, 2))
    if ok.any():
        bw[ok] = filtered_variation(result.tau[ok], result.dt, bandwidth)
    return bw


def _view(result, idx, labels, seed, bw, e_all=None) -> RunView:
    met = {name: result.metrics[idx, k, :] for k, name in enumerate(METRIC_NAMES)}
    met["chattering_bw"] = bw[idx]
    if result.x.shape[1] == 0:
        e = np.zeros((len(idx), 0, 2))
    else:
        e = (result.e if e_all is None else e_all)[idx]
    return RunView(tuple(labels), met, result.t, e, result.transient, result.dt, seed,
                   result.failed[idx])


def model_free_arms(plant) -> dict:
    """Build the arms of the model-free experiment: name -> Plant (from ``plant``, the nominal).

    Masses (both links) and lengths (both links) scaled by 0.5, 0.7, 1.3, 1.5, one at a time;
    payloads of 0.5 and 1 kg at the tip (this point-mass model: added to m2); the arm in a
    vertical plane (gravity 9.81 m/s^2, angles from the horizontal). The paper tested +10 % in a
    horizontal plane only. The controllers are not told: CTC and SMC keep their nominal model.

    Parameters
    ----------
    plant : Plant
        The nominal arm.

    Returns
    -------
    dict
        Name -> Plant, ``"nominal"`` first.
    """
    import dataclasses

    arms = {"nominal": plant}
    for s in (0.5, 0.7, 1.3, 1.5):
        arms[f"mass x{s:g}"] = plant.perturbed(mass_scale=s)
    for s in (0.5, 0.7, 1.3, 1.5):
        arms[f"length x{s:g}"] = plant.perturbed(length_scale=s)
    for kg in (0.5, 1.0):
        arms[f"payload {kg:g} kg"] = dataclasses.replace(plant, m2=plant.m2 + kg)
    if hasattr(plant, "gravity"):
        arms["vertical plane"] = dataclasses.replace(plant, gravity=9.81)
    return arms


def ledger_runs(plant, controllers: Mapping, scenarios: Mapping, *, n_seeds: int = 5,
                seed: int = 0, dt: float = 1e-3, refinements: Sequence[int] = (1, 2, 4),
                arms: Mapping | None = None, thresholds: Thresholds | None = None
                ) -> list[Evidence]:
    """Simulate everything the ledger measures: one ``simulate`` call per step and experiment.

    Parameters
    ----------
    plant : Plant
        The nominal arm (Table 2).
    controllers : mapping
        Name -> Controller, with ``proposed``, ``ctc``, ``smc``, ``pdsmc`` (model-based ones keep
        their nominal model).
    scenarios : mapping
        Name -> Scenario, with ``nominal``, ``uncertainty``, ``noise``, ``disturbance``
        (:data:`~ptsmc.simulation.scenarios.SCENARIO_NAMES`; any other is not run, e.g. the
        whole ``Dataset.scenarios``, but pass ``Dataset.paper_scenarios``).
    n_seeds : int
        Noise realisations, >= 1 (the issue asks for >= 5): streams 0..n-1 of ``seed``.
    seed : int
        Seed of the noise generator.
    dt : float
        Largest step [s]; the steps are ``dt / r`` for r in ``refinements``.
    refinements : sequence of int
        Step divisors, distinct integers >= 1.
    arms : mapping, optional
        Name -> Plant for the model-free experiment (default :func:`model_free_arms`); ``{}``
        skips it. Its step is ``min(dt, auto_step)`` / r (lighter arms are stiffer).
    thresholds : Thresholds, optional
        For the actuator bandwidth of ``chattering_bw``.

    Returns
    -------
    list of Evidence
        Ordered by step (largest first), then realisation; the first is the reference run.
    """
    from ptsmc.simulation.simulate import Row, auto_step, simulate

    th = Thresholds() if thresholds is None else thresholds
    if isinstance(n_seeds, bool) or not isinstance(n_seeds, (int, np.integer)) or n_seeds < 1:
        raise ValueError(f"n_seeds must be an integer >= 1, got {n_seeds!r}")
    refs = list(refinements)
    if not refs or len(set(refs)) != len(refs) or any(
            isinstance(r, bool) or not isinstance(r, (int, np.integer)) or r < 1 for r in refs):
        raise ValueError(f"refinements must be distinct integers >= 1, got {refinements!r}")
    refs = sorted(refs)
    missing = [c for c in COMPARED if c not in controllers]
    missing += [s for s in SCENARIO_NAMES if s not in scenarios]
    if missing:
        raise ValueError(f"ledger_runs needs {', '.join(missing)}")
    rows, labels = [], []
    for c in COMPARED:
        for s in ("nominal", "uncertainty", "disturbance"):
            sc = scenarios[s]
            rows.append(Row(sc.true_plant(plant), controllers[c], sc))
            labels.append((c, s, None))
        for k in range(int(n_seeds)):
            sc = scenarios["noise"]
            rows.append(Row(sc.true_plant(plant), controllers[c], sc, noise_stream=k))
            labels.append((c, "noise", k))
    arms = model_free_arms(plant) if arms is None else dict(arms)
    arm_rows, arm_labels = [], []
    if arms:
        base = scenarios["nominal"]
        for c in ("proposed", "ctc", "smc"):
            for name, p in arms.items():
                arm_rows.append(Row(p, controllers[c], base))
                arm_labels.append((c, name))
        dt_arms = min(dt, auto_step(arm_rows, base.duration))
    out = []
    for n, r in enumerate(refs):
        res = simulate(rows, dt=dt / r, seed=seed, record_every=1)
        bw = _bandwidth_index(res, th.actuator_bandwidth)
        e_all = res.e
        arm_view = None
        if arms and n < 2:   # RMS is not step-sensitive: the experiment runs at dt and dt/2
            ra = simulate(arm_rows, dt=dt_arms / r, record_every=0, on_failure="nan")
            arm_view = _view(ra, np.arange(len(arm_rows)), arm_labels, 0,
                             np.full((len(arm_rows), 2), np.nan))
        for k in range(int(n_seeds)):
            idx = np.array([i for i, (_, _, st) in enumerate(labels) if st is None or st == k])
            out.append(Evidence(_view(res, idx, [labels[i][:2] for i in idx], k, bw, e_all),
                                arm_view))
    return out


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
        of (18) (:func:`ptsmc.theorem1.condition18_runs`), shown beside ``h_satisfies_18``.
    thresholds, registry : as in :func:`build_ledger`
    extras : mapping, optional
        More ingredients for registered claims (merged over the design ones).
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
    return build_ledger(runs, thresholds=thresholds, registry=registry,
                        extras={**design, **(extras or {})})


def design_evidence(plant, law, reference, *, paper_lmi_status: str | None = None,
                    batch=None) -> dict:
    """Compute the ingredients of the design claims (kp_from_lmi, h_satisfies_18, h_reaches).

    Parameters
    ----------
    plant : Plant
    law : ProposedController
        The law of eq. (8) with ``kp``, ``h``, ``c``.
    reference : Reference
    paper_lmi_status : str, optional
    batch : SimulationResult, optional
        For the a-posteriori reading of (18) (:func:`ptsmc.theorem1.condition18_runs`).

    Returns
    -------
    dict
        ``kp``, ``paper_lmi_status``, ``condition18``, ``reaching``, ``condition18_runs``: the
        ``extras`` of :func:`build_ledger`.
    """
    from ptsmc.analysis.theorem1 import condition18_grid, condition18_runs, reaching_lp

    return {
        "kp": law.kp, "paper_lmi_status": paper_lmi_status,
        "condition18": condition18_grid(plant, h=law.h, kp=law.kp, c=law.c, reference=reference),
        "reaching": reaching_lp(plant, h=law.h, kp=law.kp, c=law.c, reference=reference),
        "condition18_runs": None if batch is None else condition18_runs(batch),
    }
