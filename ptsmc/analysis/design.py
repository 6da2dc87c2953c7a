r"""Gains of eq. (8) for an arm and a controller, each chosen by a stated condition and certified.

The law is ``tau_i = kp_i e_i + h_i sat(s_i / phi)``, ``s_i = e_i' + c_i e_i`` (eq. 5-8, Remark 3).
:func:`design_gains` chooses its gains for a :class:`DesignProblem` (the arms to cover, the
reference, the error box, the controller's rate, delay and torque limits) by the criteria and
margins of a :class:`DesignDefaults` (``data/design.toml``), and checks every condition again on
the gains it returns (:func:`check_conditions`, which also rates any other gains, the paper's):

``reaching`` (Theorem 1, eq. 15-18, in its sharper signed-``M^-1`` form)
    Outside the layer, at every state of the error box of every covered arm, with its
    disturbance bound, ``s_i s_i' <= -eta_i |s_i|`` with ``eta_i = (de_max + c_i e_max) /
    reach_time``: from the edge of the box the layer is reached within ``reach_time``. The
    condition is :func:`ptsmc.analysis.theorem1.reaching_lp`'s ``W_ii h_i - |W_ij| h_j >= a_i``
    (W = M^-1), linear in h: **h is the least pair** meeting it at every state of every arm, one
    linear program over all their states (:func:`least_h`). Its margin is the smallest
    ``W_ii h_i - |W_ij| h_j - a_i(eta = 0)`` [rad/s^2], asked to be at least ``eta_i``.
``torque``
    Over the box ``|tau_i| = |kp_i e_i + h_i sat| <= kp_i e_max + h_i``, which must not exceed
    the actuator's limit ``T_i`` (the reaching argument assumes the torque is not clipped).
    Margin ``T_i - kp_i e_max - h_i`` [N m].
``sampled``
    Inside the layer the law is the PD ``Kt = kp + h c / phi``, ``Kd = h / phi``
    (:func:`ptsmc.problem.controllers.boundary_layer_gains`). Sampled at the stated rate with a
    zero-order hold and the stated delay, on the linearised arm of :mod:`ptsmc.analysis.digital`
    (``[[F, G], [-K, 0]]`` with a one-sample delay), it must stay stable with every gain
    multiplied by ``gain_margin``, at every inertia M of the Assumption 1 box (eq. 11) of every
    covered arm (a grid of the box, its vertices included: :func:`inertia_box_grid`). **phi is
    the thinnest** that meets it (a bisection to 1e-5). Margin: the factor on the gains that
    puts the first pole on the unit circle (:func:`box_gain_margin`), asked to be at least
    ``gain_margin``. Without a stated rate the condition is not asked.
``step``
    The simulator's RK4 step :data:`ptsmc.simulation.steps.DEFAULT_DT` is within the stability
    limit of every covered arm's linear region (:func:`ptsmc.simulation.steps.stable_step_limits`),
    so that ``simulate``, ``montecarlo`` and ``reproduce`` run the gains; phi is widened if it
    is not. Margin: limit / step.

``c`` and ``kp`` follow their criteria (``keep``: the data folder's; a number; for kp ``lmi``:
the boundary-layer LMI's line search, :func:`ptsmc.analysis.lmi.design.design_boundary_layer`,
which keeps the data folder's kp unless it certifies a larger gamma by more than
``gamma_rtol``). The boundary-layer certificate is computed and reported for what it is
(:func:`boundary_layer_certificates`): a bound gamma on the perturbation the continuous-time loop
inside the layer tolerates over the inertia box; it is no condition of the design.

Where no gains meet every condition, :func:`design_gains` raises :class:`InfeasibleError` with
one line naming the condition and by how much it fails; it never relaxes a condition.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ptsmc._util.validate import (
    check_complete,
    check_keys,
    finite_vector,
    instance,
    integer,
    pair,
    positive_float,
    table,
)
from ptsmc.analysis.theorem1 import reaching_lp
from ptsmc.errors import DataError, InfeasibleError, InputError, InputTypeError, LMIInfeasible
from ptsmc.problem.controllers import ProposedController, boundary_layer_gains
from ptsmc.problem.linear import Q2_GRID, closed_loop_matrix, input_matrix, zoh
from ptsmc.problem.plant import InertiaBounds, Plant
from ptsmc.problem.reference import Reference
from ptsmc.problem.scenario import Scenario
from ptsmc.simulation.rows import Row
from ptsmc.simulation.steps import DEFAULT_DT, stable_step_limits

__all__ = [
    "DESIGN_FILE",
    "DESIGN_SCHEMA",
    "CONDITIONS",
    "DesignDefaults",
    "load_design_defaults",
    "Case",
    "DesignProblem",
    "design_problem",
    "Condition",
    "GainDesign",
    "inertia_box_grid",
    "reaching_rates",
    "least_h",
    "box_gain_margin",
    "arm_gain_margin",
    "thinnest_phi",
    "check_conditions",
    "boundary_layer_certificates",
    "design_gains",
]

#: the defaults file of the design, in a data folder or packaged (:func:`load_design_defaults`)
DESIGN_FILE = "design.toml"
#: its tables and keys
DESIGN_SCHEMA = {
    "criteria": ("c", "kp", "phi_continuous", "cover"),
    "margins": ("reach_time", "gain_margin"),
    "grids": ("q2_points", "dq_points", "box_points", "kp_grid", "gamma_rtol", "digits"),
}
#: the conditions of the design, in the order they are checked and reported
CONDITIONS = ("reaching", "torque", "sampled", "step")
#: relative accuracy of the bisections on phi and on the gain factor
_BISECT_RTOL = 1e-5
#: geometric step of the scans that bracket those bisections
_SCAN = 1.25
#: the widest boundary layer the search tries [rad/s] (the plausibility bound of phi)
_PHI_CAP = 1e3


# --------------------------------------------------------------------------------------------
# The defaults (data/design.toml)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class DesignDefaults:
    """The criteria, margins and grids of the design (``design.toml``), each with its reason.

    Attributes
    ----------
    c : str or tuple of float
        ``"keep"`` (the data folder's c) or a pair [1/s].
    kp : str or tuple of float
        ``"lmi"``, ``"keep"`` or a pair [N m/rad].
    phi_continuous : str or float
        ``"keep"`` or a width [rad/s]: phi when no sample rate is stated.
    cover : str
        ``"scenarios"`` (every scenario's arm and disturbance) or ``"nominal"``.
    reach_time : float
        [s], > 0: the reaching margin ``eta_i = (de_max + c_i e_max) / reach_time``.
    gain_margin : float
        >= 1: the factor on the linear-region gains the sampled loop must tolerate.
    q2_points, dq_points : int
        Grid of the reaching LP (>= 2).
    box_points : int
        Points per axis of the inertia box (>= 2).
    kp_grid : tuple of float
        The LMI's line search, >= 0.
    gamma_rtol : float
        In [0, 1): certificates within it count as equal.
    digits : int
        Significant digits of the written h and phi (>= 2).
    reasons : mapping
        Key -> why (from the file).
    source : str
        The file read (or ``"code"``).
    """

    c: str | tuple
    kp: str | tuple
    phi_continuous: str | float
    cover: str
    reach_time: float
    gain_margin: float
    q2_points: int
    dq_points: int
    box_points: int
    kp_grid: tuple
    gamma_rtol: float
    digits: int
    reasons: Mapping = field(default_factory=dict, compare=False, repr=False)
    source: str = field(default="code", compare=False, repr=False)

    def __post_init__(self):
        s = object.__setattr__
        s(self, "c", _criterion(self.c, "c", ("keep",), positive=True))
        s(self, "kp", _criterion(self.kp, "kp", ("lmi", "keep"), positive=False))
        if self.phi_continuous != "keep":
            s(self, "phi_continuous", positive_float(self.phi_continuous, "phi_continuous"))
        if self.cover not in ("scenarios", "nominal"):
            raise InputError(f"cover must be 'scenarios' or 'nominal', got {self.cover!r}")
        s(self, "reach_time", positive_float(self.reach_time, "reach_time"))
        gm = positive_float(self.gain_margin, "gain_margin")
        if gm < 1.0:
            raise InputError(f"gain_margin must be >= 1, got {gm!r}")
        s(self, "gain_margin", gm)
        for name in ("q2_points", "dq_points", "box_points"):
            s(self, name, integer(getattr(self, name), name, 2, 1001))
        s(self, "digits", integer(self.digits, "digits", 2, 17))
        grid = finite_vector(self.kp_grid, "kp_grid", "numbers >= 0")   # no strings, no bools
        if np.ndim(self.kp_grid) != 1:
            raise InputTypeError(f"kp_grid must be a list of numbers >= 0, got {self.kp_grid!r}")
        if np.any(grid < 0):
            raise InputError(f"kp_grid must be a non-empty list of finite numbers >= 0, "
                             f"got {self.kp_grid!r}")
        s(self, "kp_grid", tuple(grid.tolist()))
        rt = float(self.gamma_rtol) if isinstance(self.gamma_rtol, int | float) and \
            not isinstance(self.gamma_rtol, bool) else math.nan
        if not 0.0 <= rt < 1.0:
            raise InputError(f"gamma_rtol must be a number in [0, 1), got {self.gamma_rtol!r}")
        s(self, "gamma_rtol", rt)
        s(self, "reasons", dict(self.reasons))


def _criterion(value, name, words, positive):
    if isinstance(value, str):
        if value not in words:
            raise InputError(f"{name} must be {' or '.join(repr(w) for w in words)} or a number, "
                             f"got {value!r}")
        return value
    return pair(value, name, positive=positive, nonnegative=not positive)


def load_design_defaults(folder: str | Path | None = None) -> DesignDefaults:
    """Read the design's defaults: ``folder/design.toml`` if there is one, else the packaged one.

    Each entry is ``{value, unit, reason}`` (the form of ``thresholds.toml``); every table and
    key of :data:`DESIGN_SCHEMA` is required, none other is allowed, no reason may be empty.

    Parameters
    ----------
    folder : str or pathlib.Path, optional
        A data folder; default the packaged one (``ptsmc.data``).

    Returns
    -------
    DesignDefaults

    Raises
    ------
    DataError
        A missing or malformed file, table, key or entry, or a value out of its range (the
        message names the file, table and key).
    """
    from ptsmc.problem.dataset import packaged_data_folder, read_toml

    own = None if folder is None else Path(folder) / DESIGN_FILE
    path = own if own is not None and own.is_file() else packaged_data_folder() / DESIGN_FILE
    doc = read_toml(path)
    values, reasons = {}, {}
    try:
        check_keys(doc, DESIGN_SCHEMA, str(path))
        for tab, keys in DESIGN_SCHEMA.items():
            where = f"{path} [{tab}]"
            if tab not in doc:
                raise DataError(f"{path}: missing table [{tab}]")
            t = table(doc[tab], where)
            check_keys(t, keys, where)
            check_complete(t, keys, where)
            for key in keys:
                w = f"{where} {key}"
                entry = table(t[key], w)
                check_keys(entry, ("value", "unit", "reason"), w)
                check_complete(entry, ("value", "unit", "reason"), w)
                if not isinstance(entry["reason"], str) or not entry["reason"].strip():
                    raise DataError(f"{w}: reason must be a non-empty string (say why this "
                                    f"value), got {entry['reason']!r}")
                values[key], reasons[key] = entry["value"], entry["reason"]
    except DataError:
        raise
    except InputError as exc:
        raise DataError(str(exc) if str(exc).startswith(str(path)) else f"{path}: {exc}") \
            from None
    try:
        return DesignDefaults(**values, reasons=reasons, source=str(path))
    except InputError as exc:
        name = str(exc).split(" ", 1)[0].split("[")[0]
        tab = next((t for t, keys in DESIGN_SCHEMA.items() if name in keys), "?")
        raise DataError(f"{path} [{tab}] {name}: {exc}") from None


# --------------------------------------------------------------------------------------------
# What the design is for
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Case:
    """One arm the design covers, with the disturbance bound it must reject.

    Attributes
    ----------
    label : str
        The scenarios it stands for (``"nominal, noise, digital"``).
    plant : Plant
        The arm as it really is.
    d_max : float
        Bound of the external torque on each joint [N m], >= 0.
    scenario : Scenario
        One of its scenarios (the step limit needs a row).
    """

    label: str
    plant: Plant
    d_max: float
    scenario: Scenario


@dataclass(frozen=True)
class DesignProblem:
    """What the gains are designed for: the arms, the reference, the error box, the hardware.

    Attributes
    ----------
    cases : tuple of Case
        The covered arms (:func:`design_problem`).
    reference : Reference
        Eq. (67).
    e_max, de_max : float
        Error box [rad], [rad/s], > 0.
    rate : float or None
        Sample rate [Hz] of the controller (ZOH); None: the continuous-time law.
    delay : int
        Computation delay [samples], 0 or 1 (0 without a rate).
    torque_limit : tuple of float
        Per joint [N m], > 0 (inf: none stated).
    step : float
        The simulator's RK4 step the gains must be integrable at [s].
    """

    cases: tuple
    reference: Reference
    e_max: float
    de_max: float
    rate: float | None
    delay: int
    torque_limit: tuple
    step: float = DEFAULT_DT

    @property
    def period(self) -> float | None:
        """Sample period 1 / rate [s] (None for the continuous law)."""
        return None if self.rate is None else 1.0 / self.rate

    def describe(self) -> str:
        """Return one line: the rate, delay, torque limits and error box.

        Returns
        -------
        str
        """
        hw = "continuous-time law" if self.rate is None else \
            f"{self.rate:g} Hz, delay {self.delay} sample{'s' if self.delay != 1 else ''}"
        lim = "no torque limit stated" if not np.all(np.isfinite(self.torque_limit)) else \
            f"torque limits {self.torque_limit[0]:g}, {self.torque_limit[1]:g} N m"
        return (f"{hw}; {lim}; error box |e| <= {self.e_max:g} rad, |e'| <= {self.de_max:g} "
                f"rad/s; arms: {'; '.join(_case_text(c) for c in self.cases)}")


def _case_text(case: Case) -> str:
    return case.label + (f" (|d| <= {case.d_max:g} N m)" if case.d_max > 0 else "")


def design_problem(plant: Plant, reference: Reference, scenarios: Mapping[str, Scenario], *,
                   error_box, rate: float | None = None, delay: int | None = None,
                   torque_limit=None, cover: str = "scenarios",
                   step: float = DEFAULT_DT) -> DesignProblem:
    """Build the :class:`DesignProblem` for an arm, its scenarios and the stated hardware.

    Parameters
    ----------
    plant : Plant
        The nominal arm (eq. 66; ``data/plant.toml``).
    reference : Reference
        Eq. (67).
    scenarios : mapping name -> Scenario
        With ``cover="scenarios"`` each one's true arm (``Scenario.true_plant``) and disturbance
        amplitude is covered (arms that are equal are merged, with the largest disturbance).
    error_box : pair of float
        ``(e_max, de_max)`` [rad, rad/s], > 0.
    rate : float, optional
        Sample rate [Hz], > 0; None for the continuous-time law.
    delay : {0, 1}, optional
        Computation delay [samples]; required with ``rate``, not allowed without it.
    torque_limit : pair of float, optional
        Actuator limits [N m], > 0; None: no limit stated.
    cover : {"scenarios", "nominal"}
        What the design covers (``design.toml`` [criteria] cover).
    step : float
        The simulator's RK4 step [s] the gains must be integrable at.

    Returns
    -------
    DesignProblem

    Raises
    ------
    InputError
        A value out of range, a delay without a rate or a rate without a delay, no scenario.
    """
    instance(plant, Plant, "plant")
    if not isinstance(reference, Reference):
        raise InputTypeError(f"reference must be a Reference, got {type(reference).__name__}")
    e_max, de_max = pair(error_box, "error_box", positive=True)
    if rate is None:
        if delay not in (None, 0):
            raise InputError(f"delay = {delay!r} needs a sample rate (a continuous-time law has "
                             "no computation delay); give rate")
        delay = 0
    else:
        rate = positive_float(rate, "rate")
        if delay is None:
            raise InputError("rate needs delay (0 or 1 samples): the computation delay is a "
                             "property of the controller, not defaulted")
        if isinstance(delay, bool) or not isinstance(delay, int | np.integer):
            raise InputTypeError(f"delay must be 0 or 1 (samples), got {delay!r}")
        if delay not in (0, 1):
            raise InputError(f"delay must be 0 or 1 (samples), got {delay!r}")
        delay = int(delay)
    lim = (math.inf, math.inf) if torque_limit is None else \
        pair(torque_limit, "torque_limit", positive=True)
    if not isinstance(scenarios, Mapping) or not scenarios:
        raise InputError("scenarios must be a non-empty mapping name -> Scenario")
    if cover not in ("scenarios", "nominal"):
        raise InputError(f"cover must be 'scenarios' or 'nominal', got {cover!r}")
    groups: dict = {}
    for name, sc in scenarios.items():
        instance(sc, Scenario, f"scenarios[{name!r}]")
        if cover == "nominal":
            groups.setdefault(plant, ([], 0.0, sc))
            continue
        arm = sc.true_plant(plant)
        names, d, first = groups.get(arm, ([], 0.0, sc))
        groups[arm] = (names + [name], max(d, abs(sc.disturbance_amplitude)), first)
    cases = tuple(Case(", ".join(n) or "nominal plant", arm, float(d), sc)
                  for arm, (n, d, sc) in groups.items())
    return DesignProblem(cases, reference, e_max, de_max, rate, delay, lim,
                         positive_float(step, "step"))


# --------------------------------------------------------------------------------------------
# The conditions
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Condition:
    """One condition of the design on one set of gains, with its margin.

    Attributes
    ----------
    name : str
        One of :data:`CONDITIONS`.
    asked : bool
        False when the problem does not ask it (``sampled`` without a rate).
    holds : bool
        The condition holds with the margin asked (True when not asked).
    value : ndarray
        What was measured (per joint, or one number).
    required : ndarray
        What it must reach (``value >= required``).
    unit : str
    text : str
        One line: what was checked and how far from its limit it is.
    """

    name: str
    asked: bool
    holds: bool
    value: np.ndarray
    required: np.ndarray
    unit: str
    text: str

    def to_dict(self) -> dict:
        """JSON-ready form.

        Returns
        -------
        dict
        """
        return {"name": self.name, "asked": self.asked, "holds": self.holds,
                "value": np.asarray(self.value, float).tolist(),
                "required": np.asarray(self.required, float).tolist(), "unit": self.unit,
                "text": self.text}


def reaching_rates(problem: DesignProblem, c, reach_time: float) -> np.ndarray:
    """Return the reaching margin asked, ``eta_i = (de_max + c_i e_max) / reach_time`` [rad/s^2].

    ``de_max + c_i e_max`` bounds ``|s_i|`` over the error box; ``s_i s_i' <= -eta_i |s_i|``
    brings it into the layer within ``reach_time``.

    Parameters
    ----------
    problem : DesignProblem
    c : pair of float
        Sliding slopes [1/s].
    reach_time : float
        [s], > 0.

    Returns
    -------
    ndarray, shape (2,)
    """
    c = np.array(pair(c, "c", positive=True))
    return (problem.de_max + c * problem.e_max) / positive_float(reach_time, "reach_time")


def _reaching(problem, h, kp, c, eta, defaults):
    """:func:`ptsmc.analysis.theorem1.reaching_lp` on every case: a list of ReachingLP."""
    return [reaching_lp(case.plant, h=h, kp=kp, c=c, reference=problem.reference,
                        e_max=problem.e_max, de_max=problem.de_max,
                        q2_points=defaults.q2_points, dq_points=defaults.dq_points,
                        eta=tuple(eta), d_max=(case.d_max, case.d_max))
            for case in problem.cases]


def _constraints(problem, kp, c, defaults) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stack the reaching constraints ``diag_i h_i - off_i h_j >= a_i`` (eta = 0) of every case."""
    runs = _reaching(problem, (0.0, 0.0), kp, c, (0.0, 0.0), defaults)
    return tuple(np.concatenate([r.detail["constraints"][k] for r in runs])
                 for k in ("diag", "off", "a"))


def _slack(cons, h) -> np.ndarray:
    """Smallest ``diag_i h_i - off_i h_j - a_i`` over the states, per joint [rad/s^2]."""
    diag, off, a = cons
    h = np.asarray(h, float)
    return np.min(diag * h - off * h[::-1] - a, axis=0)


def _least(cons, eta) -> np.ndarray:
    """Solve for the least h with ``diag_i h_i - off_i h_j >= a_i + eta_i`` at every state (LP)."""
    from scipy.optimize import linprog

    diag, off, a = cons
    a = a + np.asarray(eta, float)
    # -(diag_0 h1 - off_0 h2) <= -a_0 ; -(diag_1 h2 - off_1 h1) <= -a_1
    rows = np.concatenate([np.stack([-diag[:, 0], off[:, 0]], -1),
                           np.stack([off[:, 1], -diag[:, 1]], -1)])
    lp = linprog(np.ones(2), A_ub=rows, b_ub=-np.concatenate([a[:, 0], a[:, 1]]),
                 bounds=[(0, None), (0, None)], method="highs")
    if lp.status != 0:
        raise InfeasibleError(f"reaching: the linear program for h has no solution ({lp.message})")
    return np.asarray(lp.x, float)


def least_h(problem: DesignProblem, kp, c, eta, defaults: DesignDefaults) -> np.ndarray:
    r"""Least ``(h1, h2)`` meeting the reaching condition with margin ``eta`` on every covered arm.

    The constraints ``W_ii h_i - |W_ij| h_j >= a_i + eta_i`` of
    :func:`ptsmc.analysis.theorem1.reaching_lp` at every state of every case, stacked into one
    linear program (minimise ``h1 + h2``, scipy ``linprog``/HiGHS). Each row is nondecreasing in
    the other joint's h, so the set of solutions has a componentwise least element and the LP
    finds it.

    Parameters
    ----------
    problem : DesignProblem
    kp, c : pair of float
        Proportional gain [N m/rad] and sliding slope [1/s].
    eta : pair of float
        Reaching margin [rad/s^2], >= 0.
    defaults : DesignDefaults
        Its grids.

    Returns
    -------
    ndarray, shape (2,)
        [N m].

    Raises
    ------
    InfeasibleError
        The LP has no solution (never for positive definite inertias).
    """
    return _least(_constraints(problem, kp, c, defaults), pair(eta, "eta", nonnegative=True))


def inertia_box_grid(bounds: InertiaBounds, points: int) -> np.ndarray:
    """Inertias of the Assumption 1 box (eq. 11) on a grid: ``points`` values per axis.

    The axes are ``m11``, ``m12``, ``m22`` between their bounds (a degenerate range is one
    value), the vertices included.

    Parameters
    ----------
    bounds : InertiaBounds
        The box, e.g. ``plant.inertia_bounds()``.
    points : int
        Values per axis, >= 2.

    Returns
    -------
    ndarray, shape (P, 2, 2)
        Symmetric positive definite matrices [kg m^2].

    Raises
    ------
    InfeasibleError
        A matrix of the box is not positive definite: the box holds singular inertias, and no
        loop can be checked over it (the message gives the vertex).
    """
    if not isinstance(bounds, InertiaBounds):
        raise InputTypeError(f"bounds must be an InertiaBounds, got {type(bounds).__name__}")
    points = integer(points, "points", 2)
    axes = [np.unique(np.linspace(lo, hi, points)) for lo, hi in
            (bounds.m11, bounds.m12, bounds.m22)]
    M = np.array([[[a, m], [m, d]] for a, m, d in itertools.product(*axes)], dtype=float)
    bad = np.linalg.eigvalsh(M).min(axis=1) <= 0
    if bad.any():
        v = M[int(np.argmax(bad))]
        raise InfeasibleError(
            f"sampled: the inertia box m11 in [{bounds.m11[0]:.4g}, {bounds.m11[1]:.4g}], m12 in "
            f"[{bounds.m12[0]:.4g}, {bounds.m12[1]:.4g}], m22 in [{bounds.m22[0]:.4g}, "
            f"{bounds.m22[1]:.4g}] kg m^2 holds the singular inertia [[{v[0, 0]:.4g}, "
            f"{v[0, 1]:.4g}], [{v[1, 0]:.4g}, {v[1, 1]:.4g}]]: Assumption 1's bounds of this "
            "arm are too loose for a loop over the box")
    return M


def _sampled_arms(problem: DesignProblem, box_points: int):
    """F, G (P, 4, 4), (P, 4, 2) of the ZOH of the linearised arm at every box inertia of every case."""
    return _box_zoh(tuple(case.plant for case in problem.cases), problem.period, box_points)


@functools.lru_cache(maxsize=16)
def _box_zoh(plants: tuple, period: float, box_points: int):
    """Compute the ZOH of :func:`_sampled_arms` once per arms, rate and grid (checked repeatedly)."""
    Fs, Gs = [], []
    for plant in plants:
        M = inertia_box_grid(plant.inertia_bounds(), box_points)
        V = np.diag([plant.v1, plant.v2])
        F, G = zoh(closed_loop_matrix(M, np.zeros(2), V), input_matrix(M), period)
        Fs.append(F)
        Gs.append(G)
    F, G = np.concatenate(Fs), np.concatenate(Gs)
    F.flags.writeable = False
    G.flags.writeable = False
    return F, G


def _radius(F, G, K, delay) -> np.ndarray:
    """Spectral radius of the sampled loop at every inertia: ``F - G K`` or ``[[F, G], [-K, 0]]``."""
    if delay == 0:
        return np.max(np.abs(np.linalg.eigvals(F - G @ K)), axis=-1)
    n = F.shape[0]
    L = np.zeros((n, 6, 6))
    L[:, :4, :4] = F
    L[:, :4, 4:] = G
    L[:, 4:, :4] = -K
    return np.max(np.abs(np.linalg.eigvals(L)), axis=-1)


def _gain(law: ProposedController) -> np.ndarray:
    kt, kd = boundary_layer_gains(law.kp, law.h, law.c, law.phi)
    return np.hstack([np.diag(kt), np.diag(kd)])


def _critical_scale(F, G, K, delay) -> float:
    """Smallest factor k on K with a pole on or outside the unit circle at some inertia.

    Scanned from k = 1 (up by 1.05 while stable, down while unstable) and bisected to 1e-5;
    ``inf`` if none up to 1e6, 0 if unstable down to 1e-6.
    """
    def stable(k):
        return bool(np.all(_radius(F, G, k * K, delay) < 1.0))

    k = 1.0
    if stable(k):
        while stable(k * 1.05):
            k *= 1.05
            if k > 1e6:
                return math.inf
        lo, hi = k, k * 1.05
    else:
        while not stable(k):
            k /= 1.05
            if k < 1e-6:
                return 0.0
        lo, hi = k, k * 1.05
    while hi - lo > _BISECT_RTOL * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return lo


def box_gain_margin(law: ProposedController, problem: DesignProblem, box_points: int) -> float:
    """Gain margin of the sampled linear region over the inertia box of every covered arm.

    The smallest factor on ``K = [Kt, Kd]`` (:func:`ptsmc.problem.controllers.boundary_layer_gains`)
    that puts a pole of the sampled loop (ZOH at ``problem.rate``, ``problem.delay``; the model
    of :mod:`ptsmc.analysis.digital`) on the unit circle, at some inertia of
    :func:`inertia_box_grid`: above 1 the loop is stable at every one of them with that room.

    Parameters
    ----------
    law : ProposedController
    problem : DesignProblem
        With a rate.
    box_points : int
        Grid of each box (>= 2).

    Returns
    -------
    float
        The margin (< 1: unstable at some inertia; 0: unstable for every factor tried).

    Raises
    ------
    InputError
        The problem states no rate.
    """
    if problem.rate is None:
        raise InputError("the sampled-loop margin needs a sample rate (problem.rate is None)")
    F, G = _sampled_arms(problem, box_points)
    return _critical_scale(F, G, _gain(law), problem.delay)


def arm_gain_margin(law: ProposedController, problem: DesignProblem) -> float:
    """Gain margin of the sampled linear region on the covered arms' own inertias (q2 grid).

    As :func:`box_gain_margin`, at ``M(q2)`` of each covered arm for q2 on
    :data:`ptsmc.problem.linear.Q2_GRID` (the inertias the arm really has; the box holds them
    and more): the reading of :func:`ptsmc.analysis.digital.worst_gain_margin`, over the arms.

    Parameters
    ----------
    law : ProposedController
    problem : DesignProblem
        With a rate.

    Returns
    -------
    float
    """
    if problem.rate is None:
        raise InputError("the sampled-loop margin needs a sample rate (problem.rate is None)")
    Fs, Gs = [], []
    for case in problem.cases:
        M = case.plant.mass_matrix_q2(Q2_GRID)
        V = np.diag([case.plant.v1, case.plant.v2])
        F, G = zoh(closed_loop_matrix(M, np.zeros(2), V), input_matrix(M), problem.period)
        Fs.append(F)
        Gs.append(G)
    return _critical_scale(np.concatenate(Fs), np.concatenate(Gs), _gain(law), problem.delay)


def _bisect_phi(ok, phi0: float, what: str) -> float:
    """Thinnest phi with ``ok(phi)`` (ok monotone from some phi on): bracket, then bisect."""
    hi = phi0
    while not ok(hi):
        hi *= _SCAN
        if hi > _PHI_CAP:
            raise InfeasibleError(what)
    lo = hi / _SCAN
    while ok(lo):
        hi, lo = lo, lo / _SCAN
        if lo < 1e-12:
            return hi
    while hi - lo > _BISECT_RTOL * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if ok(mid) else (mid, hi)
    return hi


def thinnest_phi(base: ProposedController, problem: DesignProblem, defaults: DesignDefaults,
                 condition: str) -> float:
    """Find the thinnest boundary layer phi meeting the ``sampled`` or the ``step`` condition.

    ``sampled``: the loop of :func:`box_gain_margin` stable with the gains times
    ``gain_margin`` at every box inertia (checked at 9 factors from 1 to ``gain_margin``).
    ``step``: ``problem.step`` within the RK4 limit of every covered arm. Kp, h and c are those
    of ``base``. Bracketed geometrically, bisected to 1e-5 (relative).

    Parameters
    ----------
    base : ProposedController
        The gains to keep (kp, h, c); its phi starts the search.
    problem : DesignProblem
    defaults : DesignDefaults
    condition : {"sampled", "step"}

    Returns
    -------
    float
        phi [rad/s].

    Raises
    ------
    InfeasibleError
        No phi up to 1e3 rad/s meets the condition (the message says which, with the best
        margin found).
    """
    if condition == "sampled":
        F, G = _sampled_arms(problem, defaults.box_points)
        scales = np.geomspace(1.0, defaults.gain_margin, 9)

        def ok(phi):
            K = _gain(dataclasses.replace(base, phi=phi))
            return all(np.all(_radius(F, G, k * K, problem.delay) < 1.0) for k in scales[::-1])

        def best():
            return _critical_scale(F, G, _gain(dataclasses.replace(base, phi=_PHI_CAP)),
                                   problem.delay)

        what = (f"sampled loop at {problem.rate:g} Hz with delay {problem.delay}")
        try:
            return _bisect_phi(ok, base.phi, what)
        except InfeasibleError:
            raise InfeasibleError(
                f"sampled: no boundary layer up to phi = {_PHI_CAP:g} rad/s keeps the {what} "
                f"stable with gain margin {defaults.gain_margin:g} over the inertia box (margin "
                f"{best():.3g} at phi = {_PHI_CAP:g}, short by "
                f"{defaults.gain_margin - best():.3g}); lower kp or raise the rate") from None
    if condition == "step":
        def ok(phi):
            return _step_limit(dataclasses.replace(base, phi=phi), problem) >= problem.step

        return _bisect_phi(ok, base.phi, "step")
    raise InputError(f"condition must be 'sampled' or 'step', got {condition!r}")


def _step_limit(law, problem) -> float:
    rows = [Row(case.plant, law, case.scenario) for case in problem.cases]
    return float(np.min(stable_step_limits(rows)))


def check_conditions(law: ProposedController, problem: DesignProblem,
                     defaults: DesignDefaults) -> list[Condition]:
    """Evaluate every condition of :data:`CONDITIONS` on the gains ``law``, each with its margin.

    Parameters
    ----------
    law : ProposedController
        Any gains of eq. (8): a design's, the paper's.
    problem : DesignProblem
    defaults : DesignDefaults
        The margins asked (``reach_time``, ``gain_margin``) and the grids.

    Returns
    -------
    list of Condition
        In the order of :data:`CONDITIONS`.
    """
    if not isinstance(law, ProposedController):
        raise InputTypeError(f"law must be a ProposedController, got {type(law).__name__}")
    eta = reaching_rates(problem, law.c, defaults.reach_time)
    runs = _reaching(problem, law.h, law.kp, law.c, (0.0, 0.0), defaults)
    slack = np.min([r.margin for r in runs], axis=0)
    worst = [problem.cases[int(np.argmin([r.margin[j] for r in runs]))].label for j in range(2)]
    reach = Condition(
        "reaching", True, bool(np.all(slack >= eta)), slack, eta, "rad/s^2",
        "reaching: the signed M^-1 LP over the error box, every covered arm and disturbance: "
        + "; ".join(f"joint {j + 1} rate {slack[j]:.4g} rad/s^2, asked {eta[j]:.4g} "
                    f"({_by(slack[j], eta[j])}; worst on {worst[j]})" for j in range(2)))
    torque = _torque(law, problem)
    if problem.rate is None:
        sampled = Condition("sampled", False, True, np.array(math.nan), np.array(math.nan), "",
                            "sampled: no sample rate stated (the continuous-time law): "
                            "not asked")
    else:
        gm = box_gain_margin(law, problem, defaults.box_points)
        sampled = Condition(
            "sampled", True, gm >= defaults.gain_margin, np.array(gm),
            np.array(defaults.gain_margin), "",
            f"sampled: the loop at {problem.rate:g} Hz, delay {problem.delay}, over the inertia "
            f"box: gain margin {gm:.4g}, asked {defaults.gain_margin:g} "
            f"({_by(gm, defaults.gain_margin, '')})")
    limit = _step_limit(law, problem)
    step = Condition(
        "step", True, limit >= problem.step, np.array(limit / problem.step), np.array(1.0), "",
        f"step: the simulator's RK4 step {problem.step * 1e3:g} ms against the stability limit "
        f"{limit * 1e3:.4g} ms of the linear region (limit / step = {limit / problem.step:.4g})")
    return [reach, torque, sampled, step]


def _by(value, required, unit="rad/s^2") -> str:
    d = float(value - required)
    u = f" {unit}" if unit else ""
    return f"met with {d:.3g}{u} to spare" if d >= 0 else f"short by {-d:.3g}{u}"


# --------------------------------------------------------------------------------------------
# The boundary-layer certificate (reported, not a condition)
# --------------------------------------------------------------------------------------------


def boundary_layer_certificates(law: ProposedController, problem: DesignProblem) -> list[dict]:
    """Compute the boundary-layer LMI certificate of ``law`` over each covered arm's inertia box.

    :func:`ptsmc.analysis.lmi.design.certify_boundary_layer` (acceleration channel, unweighted):
    the continuous-time loop inside the layer, ``x' = A(M) x + [0; I] g``, stays exponentially
    stable for every ``|g| <= gamma' |x|``, ``gamma' < gamma``, and every M(t) in the box. It
    says nothing of the sampled loop, of reaching the layer, or of kp (docs/findings.md).

    Parameters
    ----------
    law : ProposedController
    problem : DesignProblem

    Returns
    -------
    list of dict
        Per case: ``arm``, and ``gamma``, ``ceiling`` (the bounded-real ceiling) or ``error`` (why
        there is no certificate).
    """
    from ptsmc.analysis.lmi.design import certify_boundary_layer

    out = []
    for case in problem.cases:
        try:
            cert = certify_boundary_layer(law.kp, law.h, law.c, law.phi,
                                          case.plant.inertia_bounds())
            out.append({"arm": case.label, "gamma": cert.gamma, "ceiling": cert.ceiling})
        except (LMIInfeasible, InputError) as exc:
            out.append({"arm": case.label, "error": str(exc).splitlines()[0]})
    return out


def _kp_line_search(law, problem, defaults) -> tuple[tuple, str]:
    """Choose kp by the LMI's line search over every covered box: the data's unless one is better."""
    from ptsmc.analysis.lmi.design import design_boundary_layer

    keep = float(law.kp[0])
    if law.kp[0] != law.kp[1]:
        raise InputError(f"kp criterion 'lmi' needs equal kp on both joints (the line search "
                         f"sets kp1 = kp2), got {law.kp}")
    grid, gammas = None, []
    for case in problem.cases:
        try:
            d = design_boundary_layer(law.h, law.c, law.phi, case.plant.inertia_bounds(),
                                      defaults.kp_grid, keep=keep,
                                      gamma_rtol=defaults.gamma_rtol)
        except (LMIInfeasible, InputError) as exc:
            return law.kp, (f"kept at the data folder's {keep:g}: the LMI's line search has no "
                            f"certificate on {case.label} ({str(exc).splitlines()[0]})")
        grid = d.kp_grid
        gammas.append(d.gamma_opt)
    gammas = np.array(gammas)
    i_keep = int(np.flatnonzero(grid == keep)[0])
    if np.any(np.isnan(gammas[:, i_keep])):
        return law.kp, (f"kept at the data folder's {keep:g}: the LMI's line search finds no "
                        f"certificate there on some covered arm (the solver's stage 1 failed), "
                        f"so it gives no reason for another kp")
    worst = gammas.min(axis=0)            # the gamma certified on every arm (NaN: not on all)
    with np.errstate(invalid="ignore"):
        equal = worst >= (1.0 - defaults.gamma_rtol) * np.nanmax(worst)
    spread = (np.nanmax(worst) - np.nanmin(worst)) / np.nanmax(worst)
    if bool(equal[i_keep]):
        bound = 10.0 ** math.ceil(math.log10(spread)) if spread > 0 else 0.0
        return law.kp, (f"kept at the data folder's {keep:g}: the LMI's line search over kp = "
                        f"{', '.join(f'{k:g}' for k in grid)} certifies equal gammas (they differ "
                        f"by less than {bound:g} relative; gamma_rtol = {defaults.gamma_rtol:g})")
    best = float(grid[int(np.nanargmax(worst))])
    return (best, best), (f"{best:g}: the LMI's line search certifies gamma {np.nanmax(worst):.4g} "
                          f"there against {worst[i_keep]:.4g} at the data folder's {keep:g}")


# --------------------------------------------------------------------------------------------
# The design
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class GainDesign:
    """Gains of eq. (8) chosen for a :class:`DesignProblem`, why each, and what holds.

    Attributes
    ----------
    law : ProposedController
        The designed gains (as written: h and phi rounded up to ``defaults.digits``).
    set_by : dict
        ``kp``, ``h``, ``c``, ``phi`` -> what set it: a condition of :data:`CONDITIONS` or
        ``"criterion"`` (a criterion of ``design.toml``) or ``"lmi"`` (the line search).
    reasons : dict
        The same keys -> one sentence saying how.
    conditions : list of Condition
        Every condition evaluated on ``law`` (each asked one holds).
    certificates : list of dict
        :func:`boundary_layer_certificates` of ``law`` (empty if not computed).
    problem : DesignProblem
    defaults : DesignDefaults
    base : ProposedController
        The data folder's gains the criteria started from.
    """

    law: ProposedController
    set_by: dict
    reasons: dict
    conditions: list
    certificates: list
    problem: DesignProblem
    defaults: DesignDefaults
    base: ProposedController

    def to_dict(self) -> dict:
        """JSON-ready form.

        Returns
        -------
        dict
        """
        return {"gains": {"kp": list(self.law.kp), "h": list(self.law.h), "c": list(self.law.c),
                          "phi": self.law.phi},
                "set_by": dict(self.set_by), "reasons": dict(self.reasons),
                "conditions": [c.to_dict() for c in self.conditions],
                "certificates": list(self.certificates), "problem": self.problem.describe(),
                "defaults": self.defaults.source}


def _round_up(x: float, digits: int) -> float:
    """``x`` rounded up to ``digits`` significant digits (x > 0)."""
    if x <= 0 or not math.isfinite(x):
        return x
    r = float(f"{x:.{digits}g}")
    if r < x:
        e = math.floor(math.log10(abs(r))) - digits + 1
        r = float(f"{r + 10.0**e:.{digits}g}")
    return r


def _h_for(problem, kp, c, defaults):
    """Return the least h meeting the reaching margin, rounded up so that the written pair does too.

    Rounding one joint's h up lowers the other joint's margin (``- |W_ij| h_j``), so the LP is
    solved again with the margin raised by 2^k 10^-digits until the rounded pair meets the margin
    asked; the returned LP value is that of the margin asked.
    """
    eta = reaching_rates(problem, c, defaults.reach_time)
    cons = _constraints(problem, kp, c, defaults)
    h_lp = _least(cons, eta)
    for k in range(16):
        h = h_lp if k == 0 else _least(cons, eta * (1 + 2**k * 10.0**-defaults.digits))
        hr = tuple(_round_up(v, defaults.digits) for v in h)
        if np.all(_slack(cons, hr) >= eta):
            return hr, h_lp
    raise InfeasibleError("reaching: no h rounded to design.toml digits meets the margin asked; "
                          "raise digits")


def _phi_for(law, problem, defaults, set_by, reasons):
    """phi: the sampled condition's thinnest (or the kept one), widened for the step condition."""
    if problem.rate is not None:
        phi = thinnest_phi(law, problem, defaults, "sampled")
        set_by["phi"] = "sampled"
        reasons["phi"] = (f"the thinnest boundary layer with which the sampled loop at "
                          f"{problem.rate:g} Hz, delay {problem.delay}, is stable with gain "
                          f"margin {defaults.gain_margin:g} at every inertia of the box, rounded up")
    else:
        kept = defaults.phi_continuous == "keep"
        phi = law.phi if kept else defaults.phi_continuous
        set_by["phi"] = "criterion"
        reasons["phi"] = ("the data folder's phi, kept: no sample rate is stated to size the "
                          "layer (design.toml phi_continuous)" if kept else
                          "design.toml phi_continuous (no sample rate stated)")
    if _step_limit(dataclasses.replace(law, phi=phi), problem) < problem.step:
        first, phi = phi, thinnest_phi(dataclasses.replace(law, phi=phi), problem, defaults, "step")
        set_by["phi"] = "step"
        reasons["phi"] = (f"the thinnest boundary layer whose linear region the simulator's RK4 "
                          f"step of {problem.step * 1e3:g} ms integrates stably, rounded up (the "
                          f"{'sampled condition' if problem.rate else 'criterion'} alone gave "
                          f"phi = {first:.4g} rad/s)")
    return _round_up(phi, defaults.digits)


def _fail(conditions) -> None:
    for cond in conditions:
        if cond.asked and not cond.holds:
            raise InfeasibleError(cond.text)


def design_gains(problem: DesignProblem, base: ProposedController, defaults: DesignDefaults, *,
                 certificate: bool = True) -> GainDesign:
    """Choose c, h, phi and kp of eq. (8) for ``problem`` by the criteria of ``defaults``.

    In order: c by its criterion; kp by its criterion (``lmi``: a first pass with the data
    folder's kp, then the LMI's line search at that pass's h, c, phi; if it picks another kp, h
    and phi are chosen again for it); h the least pair of the reaching condition with its margin
    (:func:`least_h`); the torque condition on that h; phi the thinnest meeting the sampled
    condition (the data folder's when no rate is stated), widened if the step condition needs
    it. h and phi are rounded up to ``defaults.digits`` significant digits and every condition is
    evaluated again on the rounded gains (:func:`check_conditions`).

    Parameters
    ----------
    problem : DesignProblem
    base : ProposedController
        The data folder's gains (gains.toml [proposed]): what ``keep`` keeps.
    defaults : DesignDefaults
    certificate : bool
        Compute the boundary-layer certificate of the result (:func:`boundary_layer_certificates`).

    Returns
    -------
    GainDesign

    Raises
    ------
    InfeasibleError
        No gains meet every condition: one line naming the condition and by how much it fails.
    """
    if not isinstance(problem, DesignProblem):
        raise InputTypeError(f"problem must be a DesignProblem, got {type(problem).__name__}")
    if not isinstance(base, ProposedController):
        raise InputTypeError(f"base must be a ProposedController, got {type(base).__name__}")
    if not isinstance(defaults, DesignDefaults):
        raise InputTypeError(f"defaults must be a DesignDefaults, got {type(defaults).__name__}")
    set_by = {"c": "criterion", "kp": "criterion"}
    reasons = {"c": ("the data folder's sliding surface, kept (design.toml c)"
                     if defaults.c == "keep" else "design.toml c")}
    c = base.c if defaults.c == "keep" else defaults.c
    kp = base.kp if isinstance(defaults.kp, str) else defaults.kp
    reasons["kp"] = ("the data folder's kp, kept (design.toml kp)" if isinstance(defaults.kp, str)
                     else "design.toml kp")
    for attempt in range(2):
        h, h_lp = _h_for(problem, kp, c, defaults)
        eta = reaching_rates(problem, c, defaults.reach_time)
        set_by["h"] = "reaching"
        reasons["h"] = (f"the least pair with which every state of the error box of every "
                        f"covered arm reaches the layer at a rate of at least "
                        f"{eta[0]:.4g}, {eta[1]:.4g} rad/s^2 (LP value {h_lp[0]:.6g}, "
                        f"{h_lp[1]:.6g} N m, rounded up)")
        law = ProposedController(kp=kp, h=h, c=c, phi=base.phi)
        torque = _torque(law, problem)
        if torque.asked and not torque.holds:
            raise InfeasibleError(torque.text.replace(
                "torque: ", "torque: with h the least pair of the reaching condition, ", 1))
        law = dataclasses.replace(law, phi=_phi_for(law, problem, defaults, set_by, reasons))
        if defaults.kp != "lmi" or attempt == 1:
            break
        kp_new, why = _kp_line_search(law, problem, defaults)
        set_by["kp"], reasons["kp"] = "lmi", why
        if tuple(kp_new) == tuple(kp):
            break
        kp = tuple(kp_new)
    conditions = check_conditions(law, problem, defaults)
    _fail(conditions)
    certs = boundary_layer_certificates(law, problem) if certificate else []
    return GainDesign(law, set_by, reasons, conditions, certs, problem, defaults, base)


def _torque(law: ProposedController, problem: DesignProblem) -> Condition:
    """Evaluate the torque condition ``kp_i e_max + h_i <= T_i`` on both joints."""
    lim = np.array(problem.torque_limit, float)
    need = np.array(law.kp) * problem.e_max + np.array(law.h)
    stated = bool(np.all(np.isfinite(lim)))
    holds = bool(np.all(need <= lim))
    text = "torque: kp e_max + h = " + ", ".join(f"{v:.4g}" for v in need) + " N m"
    if not stated:
        text += " (no torque limit stated: not asked)"
    else:
        text += (" against limits " + ", ".join(f"{v:.4g}" for v in lim) + " N m ("
                 + "; ".join(f"joint {j + 1} {_over(need[j], lim[j])}" for j in range(2)) + ")")
        if not holds:
            text += "; lower c, shrink the error box or raise the limits"
    return Condition("torque", stated, holds, lim - need, np.zeros(2), "N m", text)


def _over(need: float, limit: float) -> str:
    return f"over by {need - limit:.4g} N m" if need > limit else \
        f"{limit - need:.3g} N m to spare"
