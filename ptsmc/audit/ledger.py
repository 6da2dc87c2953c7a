r"""The claims ledger: each claim of the paper's sections 6-7 against measured numbers.

A claim is a :class:`ClaimSpec` in a registry (a dict key -> ClaimSpec, built with :func:`register`):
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
The sampled torque's total variation per second (``chattering`` of :mod:`ptsmc.simulation.metrics`) grows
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
streams 0..n-1) at the steps dt, dt/2, dt/4, in one :func:`ptsmc.simulation.simulate.simulate` call per step.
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
The paper's claims are :data:`ptsmc.audit.claims.PAPER_CLAIMS` and
:func:`ptsmc.audit.claims.paper_registry` (that registry plus the 1 kHz row of
:mod:`ptsmc.audit.claims_digital`); a study of its own builds a registry with :func:`register` and
passes it to :func:`build_ledger`. ``evaluate(evidence, thresholds)`` reads ``evidence.paper`` (the run's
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

__all__ = [
    "Thresholds",
    "Comparison",
    "NotChecked",
    "ClaimSpec",
    "register",
    "RunView",
    "Evidence",
    "ComparisonSummary",
    "Claim",
    "VERDICTS",
    "aggregate",
    "build_ledger",
    "format_ledger",
    "verdict_counts",
    "check_verdicts",
]

#: the verdicts a claim can get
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


def register(spec: ClaimSpec, registry: dict) -> ClaimSpec:
    """Add a claim to ``registry``; a key may be registered once.

    Parameters
    ----------
    spec : ClaimSpec
    registry : dict
        key -> ClaimSpec, for :func:`build_ledger`.

    Returns
    -------
    ClaimSpec
        ``spec``.

    Raises
    ------
    ValueError
        Not a ClaimSpec, or the key is already registered.
    """
    if not isinstance(spec, ClaimSpec):
        raise ValueError(f"spec must be a ClaimSpec, got {type(spec).__name__}")
    if spec.key in registry:
        raise ValueError(f"claim {spec.key!r} is already registered")
    registry[spec.key] = spec
    return spec


# --------------------------------------------------------------------------------------------
# Measurements of one run
# --------------------------------------------------------------------------------------------












# --------------------------------------------------------------------------------------------
# The claims of sections 6-7, Remark 3 and the abstract
# --------------------------------------------------------------------------------------------






















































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


def build_ledger(runs: Sequence[Evidence], *, registry: Mapping,
                 thresholds: Thresholds | None = None, extras: Mapping | None = None) -> list[Claim]:
    """Evaluate every registered claim on every run and aggregate by the strict rule.

    Parameters
    ----------
    runs : sequence of Evidence
        From :func:`ledger_runs` (or built by hand); the first is the reference run shown in
        ``measured``. ``extras`` given here are added to each run's.
    thresholds : Thresholds, optional
        Default ``Thresholds()`` (the module docstring's table).
    registry : mapping
        key -> ClaimSpec (:func:`ptsmc.audit.claims.paper_registry` for the paper's claims).
    extras : mapping, optional
        Ingredients for design claims: ``kp``, ``paper_lmi_status``, ``condition18``
        (:class:`ptsmc.analysis.theorem1.Condition18Result` of the grid), ``condition18_runs`` (dict of
        a-posteriori results), ``reaching`` (:class:`ptsmc.analysis.theorem1.ReachingLP`), or a key
        another module's claim reads.

    Returns
    -------
    list of Claim
        In the registry's order.
    """
    th = Thresholds() if thresholds is None else thresholds
    if not isinstance(th, Thresholds):
        raise ValueError(f"thresholds must be a Thresholds, got {type(th).__name__}")
    reg = registry
    if not isinstance(reg, Mapping) or not all(isinstance(s, ClaimSpec) for s in reg.values()):
        raise ValueError("registry must be a mapping key -> ClaimSpec")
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


@dataclass(frozen=True)
class RunView:
    """The measurements of one run: a batch of (controller, case) rows, one noise realisation.

    Built by :func:`ledger_runs` from simulations, or by hand (tests) from plain arrays.

    Attributes
    ----------
    labels : tuple of (str, str)
        (controller name, scenario or arm name) per row.
    metrics : dict
        Metric name -> array (N, 2): the simulator's :data:`ptsmc.simulation.metrics.METRIC_NAMES` and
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
            A metric of :data:`ptsmc.simulation.metrics.METRIC_NAMES` or ``chattering_bw``.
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
