r"""The claims ledger: each claim of the paper against measured numbers, by stated rules.

A claim is a :class:`ClaimSpec` in a registry (a dict key -> ClaimSpec, built with :func:`register`):
the paper's own sentence (``quote``, with its section), what is tested, the metric, and an
``evaluate`` function that turns one run's measurements into a list of :class:`Comparison` (a
number, a relation, a limit). The paper's words become one rule each, with the numbers of a
:class:`Thresholds` read from ``data/thresholds.toml`` (each with its reason there):

=========================  ======================================================================
word in the paper          rule (``Thresholds`` field)
=========================  ======================================================================
significantly, much,       two values differ significantly when one is at least ``significant``
no significant difference  (2) times the other; "no significant difference" is its negation
similar                    ratio within [1/``similar``, ``similar``] (1.5)
good accuracy              RMS error after the transient below ``negligible_error`` (1 mrad)
highly sensitive to noise  chattering index with noise / without noise >= ``sensitive`` (10);
                           "less sensitive" compares these ratios
chatters, high chattering  chattering index >= ``chatter_level`` (100 N m/s)
avoids chattering          chattering index below ``chatter_level``
quickest, better, smaller  the comparison itself (ratio < 1), on links with a visible transient
                           (some controller's peak error above ``negligible_error``)
=========================  ======================================================================

The chattering index
--------------------
The sampled torque's total variation per second (``chattering`` of
:mod:`ptsmc.simulation.metrics`) grows like 1/dt for a law that switches at every step, so the
ledger uses ``chattering_bw`` (:func:`ptsmc.audit.evidence.filtered_variation`): the total
variation per second of the torque seen through a first-order actuator of bandwidth
``Thresholds.actuator_bandwidth``. A torque slower than the actuator scores its total variation;
a torque switching at every step scores at most ``2 K / T_a``. For a sgn law this index still
grows as the step shrinks (PD-SMC, nominal, link 1: +50 % from 1 to 0.1 ms), because the
switching pattern itself depends on the step: the ledger runs every step from 1 to 0.1 ms, and
each claim's ``margin`` says how far its deciding comparisons stay from their limits over all of
them. Every claim that rests on a chattering index is also evaluated with the sampled-torque
index (``Claim.old_index_verdict``).

Runs and the aggregation rule
-----------------------------
:func:`ptsmc.audit.evidence.ledger_runs` simulates the section 6 batch for several noise
realisations at several RK4 steps. In one run a claim *holds* when **every** comparison it makes
holds (the paper states all of them). Across the runs:

* ``supported``: it holds in every run; ``refuted``: it holds in none;
* ``not established``: the comparisons are a *sufficient* condition for the claim
  (``ClaimSpec.sufficient``, e.g. a reaching condition) and it fails: the argument does not go
  through, the behaviour may still hold (the claim's note says what the simulations show);
* ``depends on seed`` / ``depends on step`` / ``depends on seed and step``: the outcome differs
  between noise realisations, between steps, or both;
* ``not checked``: an ingredient (e.g. the LMI solve) was not supplied.

Claims about the design (scope ``"design"``: the LMI, condition (18), the sampled loop) do not
depend on a run and are evaluated once. Claims of kind ``"extension"`` are findings the paper
does not claim (the arm in a vertical plane, the gains on a 1 kHz controller): the ledger lists
them apart and counts them apart.

Extending the ledger
--------------------
The paper's claims are :data:`ptsmc.audit.claims.PAPER_CLAIMS`, the extension findings
:data:`ptsmc.audit.claims.EXTENSION_CLAIMS`, both in :func:`ptsmc.audit.claims.paper_registry`.
A study of its own builds a registry with :func:`register` and passes it to
:func:`build_ledger`. ``evaluate(evidence, thresholds)`` reads ``evidence.paper`` (the run's
:class:`RunView`), ``evidence.arms`` and ``evidence.extras`` (anything the caller of
:func:`build_ledger` passed in ``extras``) and raises :class:`NotChecked` when its ingredient is
missing.
"""

from __future__ import annotations

import math
import textwrap
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np

from ptsmc.errors import DataError, InputError, InputTypeError

__all__ = [
    "THRESHOLD_SCHEMA",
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
    "KINDS",
    "aggregate",
    "build_ledger",
    "format_ledger",
    "verdict_counts",
    "check_verdicts",
]

#: the verdicts a claim can get
VERDICTS = ("supported", "refuted", "not established", "depends on seed", "depends on step",
            "depends on seed and step", "not checked")
#: ``"paper"``: a claim the paper makes (quoted); ``"extension"``: a finding it does not claim
KINDS = ("paper", "extension")
_OPS = {"<": np.less, "<=": np.less_equal, ">": np.greater, ">=": np.greater_equal}


# --------------------------------------------------------------------------------------------
# Thresholds (data/thresholds.toml), comparisons, the registry
# --------------------------------------------------------------------------------------------

#: the tables and keys of ``thresholds.toml``, in the order of :class:`Thresholds`' fields
THRESHOLD_SCHEMA = {
    "thresholds": ("negligible_error", "similar", "significant", "sensitive", "chatter_level",
                   "actuator_bandwidth"),
    "error_box": ("e_max", "de_max"),
}
_RATIOS = ("similar", "significant", "sensitive")


@dataclass(frozen=True)
class Thresholds:
    """The numbers that stand in for the paper's words (module docstring), and the error box.

    No field has a default: the values and their reasons live in ``data/thresholds.toml``
    (:meth:`from_data`); a study of its own may build one with other numbers.

    Parameters
    ----------
    negligible_error : float
        [rad], > 0: "good accuracy", "visible transient".
    similar, significant, sensitive : float
        Ratios, > 1.
    chatter_level : float
        [N m/s], > 0: "chatters" / "avoids chattering".
    actuator_bandwidth : float
        Cut-off f_a [Hz] of the first-order actuator of the chattering index, > 0.
    e_max, de_max : float
        Error box [rad], [rad/s] of the design claims (condition (18), the reaching LP), > 0.
    reasons : mapping, optional
        Field -> why this number (from the data file).

    Raises
    ------
    InputError
        A field that is not a finite number, or out of its range (the message names it).
    """

    negligible_error: float
    similar: float
    significant: float
    sensitive: float
    chatter_level: float
    actuator_bandwidth: float
    e_max: float
    de_max: float
    reasons: Mapping = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self):
        for f in fields(self):
            if f.name == "reasons":
                continue
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, int | float | np.floating | np.integer) \
                    or not math.isfinite(v):
                raise InputError(f"{f.name} must be a finite number, got {v!r}")
            lo = 1.0 if f.name in _RATIOS else 0.0
            if not v > lo:
                raise InputError(f"{f.name} must be > {lo:g}, got {v!r}")
            object.__setattr__(self, f.name, float(v))
        if not isinstance(self.reasons, Mapping):
            raise InputTypeError(f"reasons must be a mapping, got {type(self.reasons).__name__}")
        object.__setattr__(self, "reasons", dict(self.reasons))

    @classmethod
    def from_data(cls, folder: str | Path | None = None) -> Thresholds:
        """Read ``thresholds.toml`` of a data folder strictly (every key, each with a reason).

        Parameters
        ----------
        folder : str or pathlib.Path, optional
            A data folder (as for :func:`ptsmc.problem.dataset.load_dataset`): its own
            ``thresholds.toml`` or, where it has none, the packaged one; default the packaged
            folder.

        Returns
        -------
        Thresholds

        Raises
        ------
        DataError
            Missing file, table or key, an unknown one, a malformed entry, an empty reason, or a
            value out of its range (the message names the file, table and key).
        """
        from ptsmc.problem.dataset import THRESHOLDS_FILE, data_file, load_thresholds

        path = data_file(folder, THRESHOLDS_FILE)
        doc = load_thresholds(path, THRESHOLD_SCHEMA)
        values, reasons, where = {}, {}, {}
        for tab, keys in THRESHOLD_SCHEMA.items():
            for k in keys:
                values[k], _, reasons[k] = doc[tab][k]
                where[k] = f"{path} [{tab}] {k}"
        try:
            return cls(**values, reasons=reasons)
        except InputError as exc:
            name = str(exc).split(" ", 1)[0]
            raise DataError(f"{where.get(name, path)}: {exc}") from None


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

    Raises
    ------
    InputError
        Unknown ``op``, or a NaN value or limit.
    """

    label: str
    value: float
    op: str
    limit: float

    def __post_init__(self):
        if self.op not in _OPS:
            raise InputError(f"op must be one of {', '.join(_OPS)}, got {self.op!r}")
        object.__setattr__(self, "value", float(self.value))
        object.__setattr__(self, "limit", float(self.limit))
        if math.isnan(self.value) or math.isnan(self.limit):
            raise InputError(f"comparison {self.label!r}: value and limit must not be NaN")

    @property
    def holds(self) -> bool:
        """``value op limit`` (bool)."""
        return bool(_OPS[self.op](self.value, self.limit))

    @property
    def factor(self) -> float | None:
        """How far the value is from the limit, as a factor (> 1: holds); None if not a ratio.

        ``value / limit`` for ``>``, ``>=`` and ``limit / value`` for ``<``, ``<=``, when both
        are positive and finite; otherwise None (e.g. a limit of 0).
        """
        v, lim = self.value, self.limit
        if not (v > 0 and lim > 0 and math.isfinite(v) and math.isfinite(lim)):
            return None
        return v / lim if self.op in (">", ">=") else lim / v


class NotChecked(Exception):
    """Raised by an ``evaluate`` function whose ingredient is missing (verdict "not checked")."""


@dataclass(frozen=True)
class ClaimSpec:
    """A claim of the paper (or an extension finding) and how it is measured.

    Attributes
    ----------
    key, section, claim, metric : str
        Identifier, where the paper says it, what is tested (close to the paper's words), what
        is measured (with unit).
    criterion : callable
        ``criterion(thresholds) -> str``: the rule, in words, with the thresholds filled in.
    evaluate : callable
        ``evaluate(evidence, thresholds) -> list of Comparison``; raise :class:`NotChecked` when
        an ingredient is missing.
    scope : str
        ``"runs"`` (evaluated on every run: seeds x steps) or ``"design"`` (once).
    chattering : bool
        The claim rests on a chattering index: it is also evaluated with the sampled-torque one.
    quote : str
        The paper's own words (required for ``kind="paper"``).
    kind : str
        ``"paper"`` or ``"extension"`` (:data:`KINDS`).
    sufficient : bool
        The comparisons are a sufficient condition for the claim, not the claim itself: failing
        them gives "not established", never "refuted".
    note : callable, optional
        ``note(evidence, thresholds) -> str``, evaluated on the reference run: what the verdict
        alone does not say (may raise :class:`NotChecked`: no note).

    Raises
    ------
    InputError
        A bad scope or kind, a key that is not an identifier, a paper claim without a quote,
        or ``evaluate`` / ``criterion`` not callable.
    """

    key: str
    section: str
    claim: str
    metric: str
    criterion: Callable[[Thresholds], str]
    evaluate: Callable
    scope: str = "runs"
    chattering: bool = False
    quote: str = ""
    kind: str = "paper"
    sufficient: bool = False
    note: Callable | None = None

    def __post_init__(self):
        if self.scope not in ("runs", "design"):
            raise InputError(f"scope must be 'runs' or 'design', got {self.scope!r}")
        if self.kind not in KINDS:
            raise InputError(f"kind must be one of {', '.join(KINDS)}, got {self.kind!r}")
        if not (isinstance(self.key, str) and self.key.isidentifier()):
            raise InputError(f"key must be an identifier, got {self.key!r}")
        if self.kind == "paper" and not (isinstance(self.quote, str) and self.quote.strip()):
            raise InputError(f"claim {self.key!r}: a paper claim needs the paper's words (quote)")
        if not (callable(self.evaluate) and callable(self.criterion)):
            raise InputError(f"claim {self.key!r}: evaluate and criterion must be callable")
        if self.note is not None and not callable(self.note):
            raise InputError(f"claim {self.key!r}: note must be callable or None")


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
    InputTypeError
        Not a ClaimSpec.
    InputError
        The key is already registered.
    """
    if not isinstance(spec, ClaimSpec):
        raise InputTypeError(f"spec must be a ClaimSpec, got {type(spec).__name__}")
    if spec.key in registry:
        raise InputError(f"claim {spec.key!r} is already registered")
    registry[spec.key] = spec
    return spec


# --------------------------------------------------------------------------------------------
# Aggregation
# --------------------------------------------------------------------------------------------


def aggregate(outcomes: Mapping, sufficient: bool = False) -> str:
    """Aggregate per-run outcomes into a verdict, by the strict rule of the module docstring.

    Parameters
    ----------
    outcomes : mapping
        ``(seed, dt) -> bool`` (the claim holds in that run: every comparison holds) or ``None``
        (not checked in that run).
    sufficient : bool
        The outcomes are those of a sufficient condition: failing everywhere is "not
        established", not "refuted".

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
        return "not established" if sufficient else "refuted"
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
    """One comparison over the runs: the reference run's value, the spread, how often it holds."""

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
        Which runs (e.g. "5 noise realisations x dt 1, 0.5, 0.25, 0.1 ms").
    old_index_verdict : str or None
        For claims on a chattering index: the verdict with the sampled-torque index.
    note : str
        Why not checked, or what the verdict alone does not say.
    quote : str
        The paper's words ("" for an extension finding).
    kind : str
        ``"paper"`` or ``"extension"``.
    margin : float or None
        For a supported claim, the smallest factor by which a comparison clears its limit over
        all runs (> 1); for a refuted or not-established one, the smallest factor by which the
        failing comparisons of some run would all have to move for the claim to hold there
        (> 1). None when a comparison is not a ratio, or the verdict depends on the run.
    margin_label : str
        The comparison that sets ``margin``.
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
    quote: str = ""
    kind: str = "paper"
    margin: float | None = None
    margin_label: str = ""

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
            raise InputError(f"claim {spec.key!r} returned no comparison")
        res.append(comps)
    return res, why


def _key(ev):
    return (ev.paper.seed, ev.paper.dt)


def _margin(done, verdict) -> tuple[float | None, str]:
    """Return the claim's margin (see :class:`Claim`) from its per-run comparison lists."""
    if not done or verdict.startswith("depends") or verdict == "not checked":
        return None, ""
    if verdict == "supported":
        best = (math.inf, "")
        for run in done:
            for c in run:
                f = c.factor
                if f is None:
                    return None, ""
                best = min(best, (f, c.label))
        return best
    best = (math.inf, "")
    for run in done:   # every run fails: how far is the nearest run from holding?
        need = (1.0, "")
        for c in run:
            if c.holds:
                continue
            f = c.factor
            if f is None:
                return None, ""
            need = max(need, (1.0 / f, c.label))
        best = min(best, need)
    return best


def build_ledger(runs: Sequence[Evidence], *, registry: Mapping,
                 thresholds: Thresholds | None = None, extras: Mapping | None = None) -> list[Claim]:
    """Evaluate every registered claim on every run and aggregate by the strict rule.

    Parameters
    ----------
    runs : sequence of Evidence
        From :func:`ptsmc.audit.evidence.ledger_runs` (or built by hand); the first is the
        reference run shown in ``measured``. ``extras`` given here are added to each run's.
    registry : mapping
        key -> ClaimSpec (:func:`ptsmc.audit.claims.paper_registry` for the paper's claims).
    thresholds : Thresholds, optional
        Default the packaged ``data/thresholds.toml`` (:meth:`Thresholds.from_data`).
    extras : mapping, optional
        Ingredients for design claims (:func:`ptsmc.audit.evidence.design_evidence`), or a key
        another module's claim reads.

    Returns
    -------
    list of Claim
        In the registry's order.

    Raises
    ------
    InputTypeError
        ``thresholds``, ``registry`` or ``runs`` of the wrong type.
    """
    th = Thresholds.from_data() if thresholds is None else thresholds
    if not isinstance(th, Thresholds):
        raise InputTypeError(f"thresholds must be a Thresholds, got {type(th).__name__}")
    reg = registry
    if not isinstance(reg, Mapping) or not all(isinstance(s, ClaimSpec) for s in reg.values()):
        raise InputTypeError("registry must be a mapping key -> ClaimSpec")
    runs = list(runs)
    if not runs or not all(isinstance(r, Evidence) for r in runs):
        raise InputTypeError("runs must be a non-empty sequence of Evidence")
    if extras:
        runs = [Evidence(r.paper, r.arms, {**r.extras, **extras}, r.chattering) for r in runs]
    out = []
    for spec in reg.values():
        evs = runs if spec.scope == "runs" else runs[:1]
        res, why = _evaluate(spec, evs, th)
        outcomes = {_key(ev): (None if r is None else all(c.holds for c in r))
                    for ev, r in zip(evs, res, strict=True)}
        verdict = aggregate(outcomes, spec.sufficient)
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
                             for ev, r in zip(old_evs, old_res, strict=True)}, spec.sufficient)
        note = why if verdict == "not checked" else ""
        if spec.note is not None and verdict != "not checked":
            try:
                note = spec.note(evs[0], th)
            except NotChecked:
                note = ""
        checked = [ev for ev, r in zip(evs, res, strict=True) if r is not None] or evs
        seeds = sorted({ev.paper.seed for ev in checked})
        steps = sorted({ev.paper.dt for ev in checked}, reverse=True)
        desc = (f"{len(seeds)} noise realisation{'s' if len(seeds) > 1 else ''} x dt "
                + ", ".join(f"{x * 1e3:g}" for x in steps) + " ms")
        margin, mlabel = _margin(done, verdict)
        out.append(Claim(spec.key, spec.section, spec.claim, spec.metric, spec.criterion(th),
                         verdict, summ, len(done), sum(bool(v) for v in outcomes.values()),
                         desc if spec.scope == "runs" else "design (once)", old, note,
                         spec.quote, spec.kind, margin, mlabel))
    return out


def verdict_counts(claims: list[Claim], kind: str | None = "paper") -> dict[str, int]:
    """Count the claims per verdict, in the order of :data:`VERDICTS`.

    Parameters
    ----------
    claims : list of Claim
    kind : {"paper", "extension"} or None
        Count only the claims of this kind (default the paper's); None: every claim.

    Returns
    -------
    dict
        Verdict -> count (every verdict, zeros included).

    Raises
    ------
    InputError
        Unknown ``kind``.
    """
    if kind is not None and kind not in KINDS:
        raise InputError(f"kind must be one of {', '.join(KINDS)} or None, got {kind!r}")
    sel = [c for c in claims if kind is None or c.kind == kind]
    return {v: sum(c.verdict == v for c in sel) for v in VERDICTS}


def check_verdicts(claims: list[Claim], **expected) -> None:
    """Assert the verdicts of named claims: ``check_verdicts(ledger, refuted=("kp_from_lmi",))``.

    Parameters
    ----------
    claims : list of Claim
        A ledger from :func:`build_ledger`.
    **expected : iterable of str
        One keyword per verdict, spelled with underscores (``supported``, ``refuted``,
        ``not_established``, ``depends_on_seed``, ``depends_on_step``,
        ``depends_on_seed_and_step``, ``not_checked``); its value lists the claim keys expected
        to carry it.

    Raises
    ------
    InputError
        A keyword is not a verdict, or a key is not in the ledger.
    AssertionError
        Some claims carry another verdict; the message lists each key, expected and got.
    """
    by_key = {c.key: c.verdict for c in claims}
    wrong = []
    for word, keys in expected.items():
        verdict = word.replace("_", " ")
        if verdict not in VERDICTS:
            raise InputError(f"verdict keyword must be one of "
                             f"{', '.join(v.replace(' ', '_') for v in VERDICTS)}, got {word!r}")
        keys = [keys] if isinstance(keys, str) else list(keys)
        unknown = [k for k in keys if k not in by_key]
        if unknown:
            raise InputError(f"claim key(s) not in the ledger: {', '.join(map(repr, unknown))}")
        wrong += [f"{k}: expected {verdict!r}, got {by_key[k]!r}" for k in keys
                  if by_key[k] != verdict]
    if wrong:
        raise AssertionError("claim verdicts differ: " + "; ".join(wrong))


def _margin_text(c: Claim) -> str:
    if c.margin is None:
        return ""
    m = f"{c.margin:.3g}"
    if c.verdict == "supported":
        return (f"every comparison clears its limit by a factor of at least {m} over the runs "
                f"(closest: {c.margin_label})")
    return (f"in no run would the claim hold unless its failing comparisons moved by a factor "
            f"of at least {m} (nearest: {c.margin_label})")


def format_ledger(claims: list[Claim], width: int = 100) -> str:
    """Format the ledger as plain text: the paper's claims, then the extension findings.

    Each block gives the verdict, the paper's words, what is tested and how, then one line per
    comparison, ``label: value op limit [low, high] holds k/n`` (the value in the reference run,
    its range over the runs, the runs in which it holds), the margin and a note. Numbers have 3
    significant digits (stable under nbval).

    Parameters
    ----------
    claims : list of Claim
    width : int
        Line width for wrapping.

    Returns
    -------
    str
        The paper's claims with a ``summary of the paper's claims:`` line, then (if any) the
        extension findings with their own summary line.
    """
    def wrap(label, text):
        return textwrap.fill(text, width=width, initial_indent=f"  {label:<10}",
                             subsequent_indent=" " * 12)

    def block(c):
        lines = [f"[{c.section}] {c.key}: {c.verdict.upper()}"
                 + (f" (holds in {c.n_hold} of {c.n_runs} runs: {c.runs})" if c.n_runs else "")]
        if c.quote:
            lines.append(wrap("paper", f"\"{c.quote}\""))
        lines += [wrap("tested", c.claim), wrap("metric", c.metric), wrap("rule", c.criterion)]
        for s in c.comparisons:
            spread = "" if _g(s.low) == _g(s.high) else f" [{_g(s.low)}, {_g(s.high)}]"
            dep = f" ({s.verdict})" if s.verdict.startswith("depends") else ""
            lines.append(wrap("", f"{s.label}: {_g(s.value)} {s.op} {_g(s.limit)}{spread}, "
                                  f"holds {s.n_hold}/{s.n_runs}{dep}"))
        if c.margin is not None:
            lines.append(wrap("margin", _margin_text(c)))
        if c.old_index_verdict is not None:
            flag = "same" if c.old_index_verdict == c.verdict else "CHANGED"
            lines.append(wrap("old index", f"with the sampled-torque chattering index: "
                                           f"{c.old_index_verdict} ({flag})"))
        if c.note:
            lines.append(wrap("note", c.note))
        return "\n".join(lines)

    def summary(title, kind):
        counts = verdict_counts(claims, kind)
        return f"{title}: " + ", ".join(f"{n} {v}" for v, n in counts.items() if n)

    paper = [c for c in claims if c.kind == "paper"]
    ext = [c for c in claims if c.kind == "extension"]
    blocks = [block(c) for c in paper] + [summary("summary of the paper's claims", "paper")]
    if ext:
        blocks.append("Extension findings: questions the paper does not claim, judged by the same "
                      "rules and not counted among its claims")
        blocks += [block(c) for c in ext] + [summary("summary of the extension findings",
                                                     "extension")]
    return "\n\n".join(blocks)


# --------------------------------------------------------------------------------------------
# The measurements of one run
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class RunView:
    """The measurements of one run: a batch of (controller, case) rows, one noise realisation.

    Built by :func:`ptsmc.audit.evidence.ledger_runs` from simulations, or by hand (tests) from
    plain arrays.

    Attributes
    ----------
    labels : tuple of (str, str)
        (controller name, scenario or arm name) per row.
    metrics : dict
        Metric name -> array (N, 2): the simulator's
        :data:`ptsmc.simulation.metrics.METRIC_NAMES` and ``chattering_bw``.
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

        Raises
        ------
        NotChecked
            The run has no recorded trajectories.
        """
        if self.e.shape[1] == 0:
            raise NotChecked("run has no recorded trajectories; simulate with record_every=1")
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
        The section 6 batch (4 controllers x 4 scenarios, and the proposed law with sgn) of
        this run.
    arms : RunView or None
        The model-free experiment (:func:`ptsmc.audit.evidence.model_free_arms`) at the same
        step, if run.
    extras : mapping
        Caller-supplied ingredients (:func:`ptsmc.audit.evidence.design_evidence`, or any key
        another module's claim reads).
    chattering : str
        ``"chattering_bw"`` (the ledger's index) or ``"chattering"`` (the sampled-torque one).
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
