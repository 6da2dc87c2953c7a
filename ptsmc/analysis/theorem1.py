r"""Theorem 1, eq. (15)-(18): the switching-gain condition and the reaching check V' = s s' < 0.

Reading of eq. (16)-(18) (the extraction scrambles them)
---------------------------------------------------------
Joint i sees ``m_ii q_i'' + sum_{j != i} m_ij q_j'' + n_i + f_i + g_i = tau_i`` (eq. 2-4), with
``s_i = e_i' + c_i e_i`` (eq. 7) and ``tau_i = kp_i e_i + h_i sgn(s_i)`` (eq. 8). Then

.. math::  \dot s_i = c_i \dot e_i + \ddot q_{di} - \frac{1}{m_{ii}}\Big(k_{pi} e_i
           + h_i\,\mathrm{sgn}(s_i) - \sum_{j\ne i} m_{ij}\ddot q_j - n_i - f_i - g_i\Big)
           \qquad (16)

and ``V_i = s_i^2 / 2`` (eq. 15) has ``V_i' = s_i s_i'``. The paper bounds every term by
Assumption 1 (eq. 11-14) and reads ``-s_i kp_i e_i`` as ``-|s_i| kp_i |e_i|``. That is valid
only when ``sgn e_i = sgn s_i``; it is kept here because it is the paper's condition. This gives
condition (18), used here as printed:

.. math::  h_i + k_{pi}|e_i| > m_{ii}^+\Big[c_i|\dot e_i| + |\ddot q_{di}| + \frac{1}{m_{ii}^-}
           \Big(\eta_i + n_i^+ + f_i^+ + g_i^+ + \sum_{j\ne i} m_{ij}^+ |\ddot q_{dj} - \ddot e_j|
           \Big)\Big]   \qquad (18)

with ``qd_j'' - e_j'' = q_j''``. Eq. (17) writes ``n_i^+`` where the extraction of (18) shows
``eta``. Here ``n_i^+`` is always included and ``eta_i >= 0`` is an optional extra reaching
margin (default 0). Bounds used: ``m_ii^+-`` and ``|m_ij|^+`` from
:meth:`ptsmc.problem.plant.Plant.inertia_bounds` (all q2 by default). Along a trajectory ``n_i^+`` and
``f_i^+`` are the state's own ``|n_i(q, q')|`` and ``|f_i(q')|``. ``g = 0`` (horizontal plane).
``d_max`` adds an external torque bound (scenario 3: 5 N m).

The condition is *implicit*: ``q_j''`` depends on the torque, hence on h. Along a simulated
trajectory the measured ``q''`` is used. On a grid (:func:`condition18_grid`) ``|q''|`` is either
given or bounded self-consistently by ``|M^-1| (|tau|_max + |N| + |F| + d)`` with
``|tau_i| <= kp_i e_max + h_i``. The smallest h is then the least solution of ``h >= a + B h``,
found by a linear program. It is infinite when no h satisfies that.

Where the chain loses finiteness, and what replaces it
------------------------------------------------------
For Table 2 the LP is infeasible for every error box: bounding ``m_ij q_j''`` through the
torque makes ``h >= a + B h`` with spectral radius ``rho(B) > 1`` over the reference's q2 range,
even with the state's exact inertia (:func:`coupling_radius`, closed form
``|m12| / (sqrt(m11 m22) - |m12|)``). :func:`reaching_lp` is a sharper sufficient reaching
condition that keeps the signed entries of ``M^-1`` per joint; it is linear in h and always has
a least pair. Evaluating (18) with the accelerations of a simulation run with the tested h
(:func:`condition18_runs`) is circular: an a-posteriori illustration, not a proof.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ptsmc._util.validate import instance, integer, number_array, pair, positive_float
from ptsmc.errors import InputError, InputTypeError
from ptsmc.problem.plant import InertiaBounds, Plant
from ptsmc.problem.reference import Reference

__all__ = [
    "Condition18Result",
    "ReachingCheck",
    "condition18_rhs",
    "condition18_trajectory",
    "condition18_grid",
    "condition18_runs",
    "coupling_radius",
    "coupling_crossing",
    "equal_gain_coefficients",
    "least_reaching_gain",
    "ReachingLP",
    "reaching_lp",
    "sliding_derivative",
    "reaching_check",
    "reaching_time",
]


def _arrays(names_values, allow_same=True):
    """Validate joint arrays of shape (T, 2) or (N, T, 2), all the same shape; return (M, 2) views."""
    shape = None
    out = []
    for name, val in names_values:
        try:
            arr = number_array(val, name)
        except InputTypeError:  # a string, a bool, None, a ragged list
            raise InputTypeError(f"{name} must be a numeric array of shape (T, 2) or (N, T, 2), "
                                 f"got {type(val).__name__}") from None
        if arr.ndim not in (1, 2, 3) or arr.shape[-1] != 2:
            raise InputError(f"{name} must have shape (2,), (T, 2) or (N, T, 2), got {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise InputError(f"{name} must be finite")
        if shape is None:
            shape = arr.shape
        elif arr.shape != shape:
            raise InputError(f"{name} must have shape {shape} like {names_values[0][0]}, "
                             f"got {arr.shape}")
        out.append(arr.reshape(-1, 2))
    return shape, out


def _bounds(plant: Plant, bounds: InertiaBounds | None) -> InertiaBounds:
    instance(plant, Plant, "plant")
    b = plant.inertia_bounds() if bounds is None else bounds
    if not isinstance(b, InertiaBounds):
        raise InputTypeError(f"bounds must be an InertiaBounds, got {type(b).__name__}")
    if b.m11[0] <= 0 or b.m22[0] <= 0:
        raise InputError(f"bounds must have m11^-, m22^- > 0, got {b.m11[0]}, {b.m22[0]}")
    return b


def _coeffs(b: InertiaBounds):
    mii_hi = np.array([b.m11[1], b.m22[1]])
    mii_lo = np.array([b.m11[0], b.m22[0]])
    mij = max(abs(b.m12[0]), abs(b.m12[1]))
    return mii_hi, mii_lo, mij


def condition18_rhs(q, dq, ddq, ddqd, e, de, *, plant: Plant, kp, c,
                    bounds: InertiaBounds | None = None, eta=(0.0, 0.0),
                    d_max=(0.0, 0.0)) -> np.ndarray:
    """Smallest h_i allowed by eq. (18) at each sample: its right-hand side minus ``kp_i |e_i|``.

    Parameters
    ----------
    q, dq, ddq : array_like, shape (T, 2) or (N, T, 2)
        Joint angles [rad], velocities [rad/s], accelerations [rad/s^2].
    ddqd : array_like, same shape
        Desired accelerations [rad/s^2].
    e, de : array_like, same shape
        Tracking error [rad] and its rate [rad/s] (eq. 5-6).
    plant : Plant
        Gives N, F and the inertia bounds.
    kp, c : pair of float
        Proportional gain [N m/rad] (>= 0) and sliding slope [1/s] (> 0).
    bounds : InertiaBounds, optional
        Assumption 1 bounds, default ``plant.inertia_bounds()``.
    eta, d_max : pair of float
        Extra margin and external-torque bound [N m], >= 0.

    Returns
    -------
    ndarray, same shape as ``q``
        Per sample and joint: h_i must exceed this value [N m].

    Raises
    ------
    InputTypeError
        An array that is not numbers (a string, a bool, None), or a wrong plant or bounds.
    InputError
        Arrays of other shapes, non-finite, or a gain out of range.
    """
    b = _bounds(plant, bounds)
    shape, (q, dq, ddq, ddqd, e, de) = _arrays(
        [("q", q), ("dq", dq), ("ddq", ddq), ("ddqd", ddqd), ("e", e), ("de", de)])
    kp = np.array(pair(kp, "kp", nonnegative=True))
    c = np.array(pair(c, "c", positive=True))
    eta = np.array(pair(eta, "eta", nonnegative=True))
    d_max = np.array(pair(d_max, "d_max", nonnegative=True))
    mii_hi, mii_lo, mij = _coeffs(b)
    n = np.abs(plant.coriolis(q, dq))
    f = np.abs(plant.friction(dq))
    coupling = mij * np.abs(ddq[:, ::-1])  # sum over j != i of m_ij^+ |q_j''|
    lumped = eta + n + f + d_max + coupling
    rhs = mii_hi * (c * np.abs(de) + np.abs(ddqd) + lumped / mii_lo)
    return (rhs - kp * np.abs(e)).reshape(shape)


@dataclass(frozen=True)
class Condition18Result:
    """Smallest h per joint satisfying eq. (18) on a set of states, and whether a given h does.

    Attributes
    ----------
    h_required : ndarray, shape (2,)
        Supremum over the states of the right-hand side minus ``kp |e|`` [N m] (inf: none).
    h : ndarray, shape (2,)
        The gain tested (Remark 3: 55, 55).
    satisfied : ndarray of bool, shape (2,)
        ``h > h_required`` per joint.
    n_states : int
    where : str
        "trajectory" or "grid".
    detail : dict
        Extra information (grid ranges, spectral radius of the coupling, argmax sample...).
    """

    h_required: np.ndarray
    h: np.ndarray
    satisfied: np.ndarray
    n_states: int
    where: str
    detail: dict = field(default_factory=dict, repr=False)


def condition18_trajectory(q, dq, ddq, qd, dqd, ddqd, *, h, kp, c, plant: Plant,
                           phi: float | None = None,
                           bounds: InertiaBounds | None = None, eta=(0.0, 0.0),
                           d_max=(0.0, 0.0)) -> Condition18Result:
    """Eq. (18) along a trajectory: the smallest h per joint and whether ``h`` satisfies it.

    Parameters
    ----------
    q, dq, ddq, qd, dqd, ddqd : array_like, shape (T, 2) or (N, T, 2)
        True joint state and accelerations, reference and its derivatives (e = qd - q).
    h : pair of float
        Switching gain to test [N m].
    phi : float, optional
        If given, only samples outside the boundary layer (some ``|s_i| > phi``, per joint) count:
        with sat the condition is only needed for reaching the layer.
    Other parameters as in :func:`condition18_rhs`.

    Returns
    -------
    Condition18Result

    Raises
    ------
    InputTypeError, InputError
        As :func:`condition18_rhs` (an array of strings or bools is an InputTypeError).
    """
    shape, _ = _arrays([("q", q), ("dq", dq), ("ddq", ddq), ("qd", qd), ("dqd", dqd),
                        ("ddqd", ddqd)])
    e = np.asarray(qd, float) - np.asarray(q, float)
    de = np.asarray(dqd, float) - np.asarray(dq, float)
    h = np.array(pair(h, "h", nonnegative=True))
    rhs = condition18_rhs(q, dq, ddq, ddqd, e, de, plant=plant, kp=kp, c=c, bounds=bounds,
                          eta=eta, d_max=d_max).reshape(-1, 2)
    if phi is not None:
        phi = positive_float(phi, "phi")
        cc = np.array(pair(c, "c", positive=True))
        s = (de + cc * e).reshape(-1, 2)
        rhs = np.where(np.abs(s) > phi, rhs, -np.inf)
    req = rhs.max(axis=0) if rhs.size else np.full(2, -np.inf)
    return Condition18Result(req, h, h > req, int(rhs.shape[0]), "trajectory",
                             {"argmax": rhs.argmax(axis=0).tolist() if rhs.size else None,
                              "outside_layer_only": phi is not None})


def _grid_states(ref: Reference, e_max: float, de_max: float, q2_points: int, dq_points: int):
    """States of the grid of :func:`condition18_grid` and :func:`reaching_lp`: (q, q') (S, 2) each."""
    rb = ref.bounds()
    q2 = np.linspace(ref.o2 - ref.a2 - e_max, ref.o2 + ref.a2 + e_max, q2_points)
    w1 = np.linspace(-(rb["dqd"][0] + de_max), rb["dqd"][0] + de_max, dq_points)
    w2 = np.linspace(-(rb["dqd"][1] + de_max), rb["dqd"][1] + de_max, dq_points)
    G2, W1, W2 = np.meshgrid(q2, w1, w2, indexing="ij")
    qq = np.stack([np.zeros(G2.size), G2.ravel()], -1)
    dq = np.stack([W1.ravel(), W2.ravel()], -1)
    return qq, dq, q2, w1, w2


def _grid_args(plant, reference, e_max, de_max, q2_points, dq_points):
    instance(plant, Plant, "plant")
    if not isinstance(reference, Reference):
        raise InputTypeError(f"reference must be a Reference, got {type(reference).__name__}")
    e_max = positive_float(e_max, "e_max")
    de_max = positive_float(de_max, "de_max")
    for name, v in (("q2_points", q2_points), ("dq_points", dq_points)):
        integer(v, name, 2)
    return e_max, de_max


def condition18_grid(plant: Plant, *, h, kp, c, reference: Reference, e_max: float,
                     de_max: float, ddq_max=None, q2_points: int = 25,
                     dq_points: int = 9, bounds: InertiaBounds | None = None,
                     eta=(0.0, 0.0), d_max=(0.0, 0.0)) -> Condition18Result:
    """Eq. (18) over a grid of states within the workspace and reference bounds.

    Grid: ``q2`` over ``[min qd2 - e_max, max qd2 + e_max]`` and ``q1', q2'`` over
    ``|q_i'| <= max|qd_i'| + de_max``. The remaining quantities enter (18) monotonically and take
    their worst values exactly: ``|e_i'| = de_max``, ``|qd_i''| = max|qd_i''|``, ``|e_i| = 0``
    (no ``kp |e|`` credit). With ``ddq_max`` given, ``|q_j''| <= ddq_max_j``. Otherwise
    ``|q''| <= |M(q)^-1| (kp e_max + h + |N| + |F| + d_max)`` entrywise, evaluated at each grid
    state, and the least h with ``h >= a(x) + B(x) h`` at every state comes from a linear
    program (inf when infeasible, e.g. when the coupling gain ``B`` has spectral radius >= 1).

    Parameters
    ----------
    plant : Plant
        N, F and (default) the inertia bounds.
    h, kp, c : pair of float
        Gain to test [N m], proportional gain [N m/rad], sliding slope [1/s].
    reference : Reference
        Eq. (67): the q2 range and the bounds of qd', qd''.
    e_max, de_max : float
        Error box [rad], [rad/s], > 0 (no default: a choice the paper leaves open; the ledger's
        is ``[error_box]`` of ``data/thresholds.toml``).
    ddq_max : pair of float, optional
        Given bound of |q''| [rad/s^2] instead of the self-consistent one.
    q2_points, dq_points : int
        Grid points (>= 2).
    bounds : InertiaBounds, optional
        Assumption 1 bounds, default ``plant.inertia_bounds()``.
    eta, d_max : pair of float
        Extra margin and external-torque bound [N m], >= 0.

    Returns
    -------
    Condition18Result
        ``detail`` holds the ranges, ``ddq_max`` mode and ``max spectral radius`` of B.
    """
    from scipy.optimize import linprog

    e_max, de_max = _grid_args(plant, reference, e_max, de_max, q2_points, dq_points)
    b = _bounds(plant, bounds)
    ref = reference
    h = np.array(pair(h, "h", nonnegative=True))
    kp_ = np.array(pair(kp, "kp", nonnegative=True))
    c_ = np.array(pair(c, "c", positive=True))
    eta_ = np.array(pair(eta, "eta", nonnegative=True))
    d_ = np.array(pair(d_max, "d_max", nonnegative=True))
    rb = ref.bounds()
    qq, dq, q2, w1, w2 = _grid_states(ref, e_max, de_max, q2_points, dq_points)
    n = np.abs(plant.coriolis(qq, dq))
    f = np.abs(plant.friction(dq))
    mii_hi, mii_lo, mij = _coeffs(b)
    base = mii_hi * (c_ * de_max + rb["ddqd"] + (eta_ + n + f + d_) / mii_lo)   # (S, 2)
    k = mii_hi * mij / mii_lo          # factor of |q_j''|, j != i
    detail = {"q2_range": [float(q2[0]), float(q2[-1])],
              "dq_max": [float(w1[-1]), float(w2[-1])], "e_max": e_max, "de_max": de_max}
    if ddq_max is not None:
        dd = np.array(pair(ddq_max, "ddq_max", nonnegative=True))
        req = (base + k * dd[::-1]).max(axis=0)
        detail["ddq_max"] = dd.tolist()
        return Condition18Result(req, h, h > req, int(base.shape[0]), "grid", detail)
    Winv = np.abs(np.linalg.inv(plant.mass_matrix(qq)))           # (S, 2, 2)
    rest = kp_ * e_max + n + f + d_                                  # torque bound minus h
    ddq_rest = np.einsum("sjk,sk->sj", Winv, rest)                   # (S, 2)
    a = base + k * ddq_rest[:, ::-1]                                 # (S, 2)
    B = np.empty_like(Winv)                                          # h_req = a + B h
    B[:, 0, :] = k[0] * Winv[:, 1, :]
    B[:, 1, :] = k[1] * Winv[:, 0, :]
    rho = float(np.max(np.abs(np.linalg.eigvals(B))))
    detail.update({"ddq_max": "self-consistent |M^-1| (kp e_max + h + |N| + |F| + d)",
                   "max_spectral_radius_B": rho})
    A_ub = (B - np.eye(2)[None]).reshape(-1, 2)
    b_ub = -a.reshape(-1)
    lp = linprog(np.ones(2), A_ub=A_ub, b_ub=b_ub, bounds=[(0, None), (0, None)],
                 method="highs")
    req = np.asarray(lp.x, float) if lp.status == 0 else np.full(2, np.inf)
    detail["lp_status"] = lp.message
    sat = bool(np.all(a + np.einsum("sij,j->si", B, h) < h))
    return Condition18Result(req, h, np.array([sat, sat]), int(a.shape[0]), "grid", detail)


# --------------------------------------------------------------------------------------------
# Where the paper's chain loses finiteness, and a sharper sufficient reaching condition
# --------------------------------------------------------------------------------------------


def coupling_radius(plant: Plant, q2, *, bounds: InertiaBounds | None = None) -> dict:
    r"""Spectral radius of the h-to-h gain of eq. (18)'s bounding chain, at given ``q2`` [rad].

    Eq. (18) bounds the coupling torque ``sum_{j != i} m_ij q_j''`` by ``m_ij^+ |q_j''|`` and,
    for an a-priori check, ``|q''|`` must itself be bounded from the torque:
    ``|q''| <= |M^-1| |tau|`` with ``|tau_k| <= h_k + ...``. Every h then reappears on the right
    of (18): ``h >= a + B h``. A finite h exists only when ``rho(B) < 1``. Two versions of B:

    * ``exact``: the chain with the state's own inertia (``m_ii^+ = m_ii^- = m_ii(q)``,
      ``m_ij^+ = |m_ij(q)|``), ``B = |m12| [[|W21|, W22], [W11, |W12|]]``, W = M^-1. Its radius
      has the closed form ``|m12| / (sqrt(m11 m22) - |m12|)`` (inf when the root is <= |m12|),
      so the chain is finite at a state iff ``2 |m12| < sqrt(m11 m22)``. It does not depend on
      the error box: the loss is in the step, not in the region.
    * ``paper``: with Assumption 1's bounds as printed in (18) (``m_ii^+ / m_ii^-`` in front of
      ``m_ij^+``), the B that :func:`condition18_grid` uses.

    Parameters
    ----------
    plant : Plant
    q2 : array_like, shape (S,)
        Elbow angles [rad].
    bounds : InertiaBounds, optional
        Assumption 1 bounds for the ``paper`` version, default ``plant.inertia_bounds()``.

    Returns
    -------
    dict
        ``q2`` (S,), ``exact`` (S,), ``paper`` (S,) spectral radii, ``closed_form`` (S,).

    Raises
    ------
    InputTypeError
        ``q2`` not numbers (a string, a bool, None), or a wrong plant or bounds.
    InputError
        ``q2`` not a finite 1-D array, or bounds with m11^- or m22^- <= 0.
    """
    b = _bounds(plant, bounds)
    q2 = np.atleast_1d(number_array(q2, "q2", "a 1-D array of numbers [rad]"))
    if q2.ndim != 1 or not np.all(np.isfinite(q2)):
        raise InputError(f"q2 must be a finite 1-D array [rad], got shape {q2.shape}")
    qq = np.stack([np.zeros_like(q2), q2], -1)
    M = plant.mass_matrix(qq)
    W = np.abs(np.linalg.inv(M))
    m12 = np.abs(M[:, 0, 1])
    B_ex = np.empty_like(W)
    B_ex[:, 0, :] = m12[:, None] * W[:, 1, :]
    B_ex[:, 1, :] = m12[:, None] * W[:, 0, :]
    mii_hi, mii_lo, mij = _coeffs(b)
    k = mii_hi * mij / mii_lo
    B_pa = np.empty_like(W)
    B_pa[:, 0, :] = k[0] * W[:, 1, :]
    B_pa[:, 1, :] = k[1] * W[:, 0, :]
    root = np.sqrt(M[:, 0, 0] * M[:, 1, 1])
    with np.errstate(divide="ignore"):
        closed = np.where(root > m12, m12 / np.maximum(root - m12, 1e-300), np.inf)
    return {"q2": q2, "exact": np.max(np.abs(np.linalg.eigvals(B_ex)), axis=-1),
            "paper": np.max(np.abs(np.linalg.eigvals(B_pa)), axis=-1), "closed_form": closed}


def coupling_crossing(plant: Plant, q2_range=(0.0, math.pi)) -> float:
    r"""Elbow angle where the exact-inertia chain of (18) regains finiteness: rho = 1 (a root).

    With the state's own inertia the chain's radius is ``|m12| / (sqrt(m11 m22) - |m12|)``
    (:func:`coupling_radius`), so ``rho = 1`` where ``f(q2) = sqrt(m11 m22) - 2 |m12| = 0``;
    ``rho > 1`` (no finite h) where ``f < 0``. The root is bracketed on ``q2_range`` and found
    with scipy's ``brentq`` (to 1e-12 rad), not read off a grid.

    Parameters
    ----------
    plant : Plant
    q2_range : pair of float
        Bracket [rad]; ``f`` must change sign on it (Table 2: f(0) < 0 < f(pi)).

    Returns
    -------
    float
        The crossing [rad].

    Raises
    ------
    InputError
        ``f`` has the same sign at both ends of ``q2_range`` (no crossing to find there).
    """
    from scipy.optimize import brentq

    _bounds(plant, None)
    lo, hi = pair(q2_range, "q2_range")

    def f(q2):
        M = plant.mass_matrix(np.array([0.0, q2]))
        return float(np.sqrt(M[0, 0] * M[1, 1]) - 2.0 * abs(M[0, 1]))

    if f(lo) * f(hi) > 0:
        raise InputError(f"q2_range must bracket rho = 1 (sqrt(m11 m22) - 2 |m12| changing sign), "
                         f"got {f(lo):.3g} at {lo:g} rad and {f(hi):.3g} at {hi:g} rad")
    return float(brentq(f, lo, hi, xtol=1e-12))


def equal_gain_coefficients(plant: Plant, q2) -> np.ndarray:
    r"""Coefficient of h in each joint's margin of :func:`reaching_lp` when ``h1 = h2 = h``.

    Joint i's margin is ``W_ii h_i - |W_ij| h_j - a_i`` (W = M^-1, ``a_i >= 0``); with equal gains
    it is ``(W_ii - |W_ij|) h - a_i``. For the 2-link arm ``W11 - |W12| = (m22 - |m12|) / det M``
    and ``W22 - |W21| = (m11 - |m12|) / det M``: joint 1's coefficient is negative wherever
    ``|m12| > m22``, and then no equal gain, however large, meets the condition there, for any
    error box.

    Parameters
    ----------
    plant : Plant
    q2 : array_like, shape (S,)
        Elbow angles [rad].

    Returns
    -------
    ndarray, shape (S, 2)
        ``(W11 - |W12|, W22 - |W21|)`` [1/(kg m^2)].

    Raises
    ------
    InputTypeError
        ``q2`` not numbers (a string, a bool, None), or ``plant`` not a Plant.
    InputError
        ``q2`` not a finite 1-D array.
    """
    _bounds(plant, None)
    q2 = np.atleast_1d(number_array(q2, "q2", "a 1-D array of numbers [rad]"))
    if q2.ndim != 1 or not np.all(np.isfinite(q2)):
        raise InputError(f"q2 must be a finite 1-D array [rad], got shape {q2.shape}")
    W = np.linalg.inv(plant.mass_matrix(np.stack([np.zeros_like(q2), q2], -1)))
    return np.stack([W[:, 0, 0] - np.abs(W[:, 0, 1]), W[:, 1, 1] - np.abs(W[:, 1, 0])], -1)


def least_reaching_gain(M, a) -> np.ndarray:
    r"""Least ``h >= 0`` with ``W_ii h_i - |W_ij| h_j >= a_i`` at every state, W = M^-1 (an LP).

    The constraints are those of :func:`reaching_lp`. At one state the least h is ``|M| a``
    (entrywise absolute value of M): with both rows binding,
    ``[[W11, -|W12|], [-|W21|, W22]]^-1 = det(M) [[W22, |W12|], [|W21|, W11]] = |M|``.
    Over several states each row ``h_i >= (a_i + |W_ij| h_j) / W_ii`` is nondecreasing in h, so a
    componentwise least solution exists; minimising ``h_1 + h_2`` (scipy ``linprog``, HiGHS)
    finds it.

    Parameters
    ----------
    M : array_like, shape (S, 2, 2)
        Inertia matrices (symmetric positive definite) at the states.
    a : array_like, shape (S, 2)
        Right-hand sides [rad/s^2].

    Returns
    -------
    ndarray, shape (2,)
        The least h [N m]; ``inf`` if the LP is infeasible (never for positive definite M).

    Raises
    ------
    InputTypeError
        ``M`` or ``a`` not numbers (a string, a bool, None, a ragged list).
    InputError
        Shapes that do not fit, non-finite entries, or an M not positive definite.
    """
    from scipy.optimize import linprog

    M = number_array(M, "M", "an array of numbers of shape (S, 2, 2)")
    a = number_array(a, "a", "an array of numbers of shape (S, 2)")
    if M.ndim != 3 or M.shape[1:] != (2, 2) or a.shape != (M.shape[0], 2):
        raise InputError(f"M must have shape (S, 2, 2) and a shape (S, 2), got {M.shape}, {a.shape}")
    if not (np.all(np.isfinite(M)) and np.all(np.isfinite(a))):
        raise InputError("M and a must be finite")
    if np.any(np.linalg.eigvalsh(0.5 * (M + np.swapaxes(M, 1, 2))) <= 0):
        raise InputError("M must be positive definite at every state")
    W = np.linalg.inv(M)
    rows = np.empty((M.shape[0], 2, 2))                   # -(W_ii h_i - |W_ij| h_j) <= -a_i
    rows[:, 0] = np.stack([-W[:, 0, 0], np.abs(W[:, 0, 1])], -1)
    rows[:, 1] = np.stack([np.abs(W[:, 1, 0]), -W[:, 1, 1]], -1)
    lp = linprog(np.ones(2), A_ub=rows.reshape(-1, 2), b_ub=-a.reshape(-1),
                 bounds=[(0, None), (0, None)], method="highs")
    return np.asarray(lp.x, float) if lp.status == 0 else np.full(2, np.inf)


@dataclass(frozen=True)
class ReachingLP:
    """Result of :func:`reaching_lp`.

    Attributes
    ----------
    h_least : ndarray, shape (2,)
        Least (h1, h2) [N m] for which the sufficient reaching condition holds on the grid.
    h : ndarray, shape (2,)
        The gain tested.
    satisfied : bool
        ``h`` meets the condition strictly at every grid state and on both joints.
    margin : ndarray, shape (2,)
        Smallest ``W_ii h_i - |W_ij| h_j - a_i`` over the states [rad/s^2], per joint.
    n_states : int
    detail : dict
        Grid ranges, the binding state per joint, and ``constraints``: ``diag`` (S, 2) = W_ii,
        ``off`` (S, 2) = |W_ij|, ``a`` (S, 2), so that the condition at a gain h is
        ``diag_i h_i - off_i h_j > a_i`` at every state.
    """

    h_least: np.ndarray
    h: np.ndarray
    satisfied: bool
    margin: np.ndarray
    n_states: int
    detail: dict = field(default_factory=dict, repr=False)


def reaching_lp(plant: Plant, *, h, kp, c, reference: Reference, e_max: float,
                de_max: float, q2_points: int = 25, dq_points: int = 9,
                eta=(0.0, 0.0), d_max=(0.0, 0.0)) -> ReachingLP:
    r"""Check a sharper sufficient reaching condition than eq. (18), keeping the signed ``M^-1``.

    Outside the boundary layer of joint i (``sat(s_i/phi) = sgn s_i``), with ``W = M(q)^-1`` and
    the law of eq. (8), eq. (1) gives (``n``, ``f`` the Coriolis and friction terms, d the
    external torque)

    .. math::  \mathrm{sgn}(s_i)\,\dot s_i = \mathrm{sgn}(s_i)\big(c_i\dot e_i + \ddot q_{di}
               - \textstyle\sum_k W_{ik}(k_{p,k} e_k - n_k - f_k + d_k)\big)
               - W_{ii} h_i - W_{ij} h_j\,\mathrm{sgn}(s_i)\,\mathrm{sat}(s_j/\phi).

    So ``s_i s_i' <= -eta_i |s_i|`` for every sign pattern, every ``|e_k| <= e_max``,
    ``|e_i'| <= de_max`` and ``|d_k| <= d_max_k`` when

    .. math::  W_{ii} h_i - |W_{ij}|\,h_j \ge a_i = \eta_i + c_i\dot e_{max} + |\ddot q_{di}|_{max}
               + \big|\textstyle\sum_k W_{ik}(n_k + f_k)\big|
               + \textstyle\sum_k |W_{ik}|\,(k_{p,k} e_{max} + d_{max,k}).

    Unlike (18) the torque enters the acceleration exactly (no bound of ``|q_j''|`` by the
    torque, no ``m_ii^+/m_ii^-``) and ``kp e`` is not taken as a credit. It is linear in h, so
    over the grid of :func:`condition18_grid` the least pair is a linear program
    (:func:`least_reaching_gain`). It is sufficient, not necessary.

    Parameters
    ----------
    plant : Plant
        The arm (true model: this check needs the model, not only bounds).
    h, kp, c : pair of float
        Gain to test [N m], proportional gain [N m/rad], sliding slope [1/s].
    reference : Reference
        Eq. (67); gives the q2 range and ``|qd'|``, ``|qd''|`` bounds.
    e_max, de_max, q2_points, dq_points, eta, d_max
        As in :func:`condition18_grid`.

    Returns
    -------
    ReachingLP
    """
    e_max, de_max = _grid_args(plant, reference, e_max, de_max, q2_points, dq_points)
    h = np.array(pair(h, "h", nonnegative=True))
    kp_ = np.array(pair(kp, "kp", nonnegative=True))
    c_ = np.array(pair(c, "c", positive=True))
    eta_ = np.array(pair(eta, "eta", nonnegative=True))
    d_ = np.array(pair(d_max, "d_max", nonnegative=True))
    rb = reference.bounds()
    qq, dq, q2, w1, w2 = _grid_states(reference, e_max, de_max, q2_points, dq_points)
    M = plant.mass_matrix(qq)
    W = np.linalg.inv(M)
    nf = plant.coriolis(qq, dq) + plant.friction(dq)
    a = (eta_ + c_ * de_max + rb["ddqd"] + np.abs(np.einsum("sik,sk->si", W, nf))
         + np.einsum("sik,k->si", np.abs(W), kp_ * e_max + d_))
    h_least = least_reaching_gain(M, a)
    constraints = {"diag": np.stack([W[:, 0, 0], W[:, 1, 1]], -1),
                   "off": np.stack([np.abs(W[:, 0, 1]), np.abs(W[:, 1, 0])], -1), "a": a}
    lhs = np.stack([W[:, 0, 0] * h[0] - np.abs(W[:, 0, 1]) * h[1],
                    W[:, 1, 1] * h[1] - np.abs(W[:, 1, 0]) * h[0]], -1)
    slack = lhs - a
    arg = slack.argmin(axis=0)
    detail = {"q2_range": [float(q2[0]), float(q2[-1])], "dq_max": [float(w1[-1]), float(w2[-1])],
              "e_max": e_max, "de_max": de_max,
              "binding_state": [{"q2": float(qq[k, 1]), "dq": dq[k].tolist()} for k in arg],
              "constraints": constraints}
    return ReachingLP(h_least, h, bool(np.all(slack > 0)), slack.min(axis=0), int(M.shape[0]),
                      detail)


def condition18_runs(result, controller: str = "proposed",
                     bounds: InertiaBounds | None = None) -> dict[str, Condition18Result]:
    """Eq. (18) a posteriori along every noise-free run of ``controller`` in a simulated batch.

    For each row of ``controller`` whose scenario has no measurement noise (Theorem 1 assumes
    exact measurements), :func:`condition18_trajectory` with the row's true plant, the row's gains
    ``kp, h, c``, its measured ``q''`` (:attr:`ptsmc.simulation.result.SimulationResult.ddq`) and
    ``d_max`` = the scenario's disturbance amplitude. Every sample counts (also inside the layer
    and the reaching phase). Circular as a proof (the accelerations were produced by the tested
    h): an a-posteriori illustration only.

    Parameters
    ----------
    result : SimulationResult
        A batch with recorded trajectories, e.g. :func:`ptsmc.audit.reproduce.paper_batch`.
    controller : str
        Controller name; its law must have ``kp``, ``h``, ``c`` (eq. 8).
    bounds : InertiaBounds, optional
        Assumption 1 bounds; default each row plant's own.

    Returns
    -------
    dict
        Scenario name -> :class:`Condition18Result`, in the batch's order.

    Raises
    ------
    InputError
        No recorded trajectories, no noise-free row of ``controller``, or a law without kp, h, c.
    """
    if result.x.shape[1] == 0:
        raise InputError("result has no recorded trajectories; simulate with record_every >= 1")
    out = {}
    ddq = result.ddq
    for i, row in enumerate(result.rows):
        if row.controller.name != controller or row.scenario.noise_amplitude != 0:
            continue
        law = row.controller
        missing = [k for k in ("kp", "h", "c") if not hasattr(law, k)]
        if missing:
            raise InputError(f"controller {controller!r} has no {', '.join(missing)}: "
                             "condition (18) is for the law of eq. (8)")
        d = row.scenario.disturbance_amplitude
        out[row.scenario.name] = condition18_trajectory(
            result.q[i], result.dq[i], ddq[i], result.qd, result.dqd, result.ddqd, h=law.h,
            kp=law.kp, c=law.c, plant=row.plant, bounds=bounds, d_max=(abs(d), abs(d)))
    if not out:
        raise InputError(f"result has no noise-free row of controller {controller!r}")
    return out


# --------------------------------------------------------------------------------------------
# Reaching: V' = s s' along trajectories
# --------------------------------------------------------------------------------------------


def sliding_derivative(e, de, dde, c) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``s = e' + c e`` (eq. 7), ``s' = e'' + c e'`` and ``V' = s s'`` (eq. 15), elementwise.

    Parameters
    ----------
    e, de, dde : array_like, shape (T, 2) or (N, T, 2)
        Error, its rate and its acceleration ``e'' = qd'' - q''``.

    Returns
    -------
    s, sdot, vdot : ndarray, same shape

    Raises
    ------
    InputTypeError
        An array that is not numbers (a string, a bool, None).
    InputError
        Arrays of other shapes, non-finite, or a slope c not > 0.
    """
    shape, (e, de, dde) = _arrays([("e", e), ("de", de), ("dde", dde)])
    c = np.array(pair(c, "c", positive=True))
    s = de + c * e
    sd = dde + c * de
    return s.reshape(shape), sd.reshape(shape), (s * sd).reshape(shape)


@dataclass(frozen=True)
class ReachingCheck:
    """V_i' = s_i s_i' on the samples outside the boundary layer ``|s_i| > phi``.

    Attributes
    ----------
    n_outside : ndarray of int, shape (2,)
    max_vdot : ndarray, shape (2,)
        Largest ``s s'`` outside the layer (nan if no sample is outside).
    fraction_negative : ndarray, shape (2,)
        Share of outside samples with ``s s' < 0``.
    ok : bool
        Every outside sample has ``s s' < 0``.
    """

    n_outside: np.ndarray
    max_vdot: np.ndarray
    fraction_negative: np.ndarray
    ok: bool


def reaching_check(e, de, dde, c, phi: float) -> ReachingCheck:
    """Numerical check of Theorem 1's ``V' = s s' < 0`` outside the boundary layer, eq. (15)-(17).

    Parameters
    ----------
    e, de, dde : array_like, shape (T, 2) or (N, T, 2)
        Error [rad], its rate [rad/s] and acceleration [rad/s^2].
    c : pair of float
        Sliding slopes [1/s] (eq. 7).
    phi : float
        Boundary layer [rad/s], > 0.

    Returns
    -------
    ReachingCheck
        NaN entries where a joint has no sample outside the layer (nothing to check).

    Raises
    ------
    InputTypeError, InputError
        As :func:`sliding_derivative`, or ``phi`` not a number > 0.
    """
    phi = positive_float(phi, "phi")
    s, _, vd = sliding_derivative(e, de, dde, c)
    s, vd = s.reshape(-1, 2), vd.reshape(-1, 2)
    out = np.abs(s) > phi
    n_out = out.sum(axis=0)
    mx = np.array([vd[out[:, i], i].max() if n_out[i] else np.nan for i in range(2)])
    frac = np.array([(vd[out[:, i], i] < 0).mean() if n_out[i] else np.nan for i in range(2)])
    ok = bool(np.all(vd[out] < 0))
    return ReachingCheck(n_out, mx, frac, ok)


def reaching_time(t, s, phi: float) -> np.ndarray:
    """Per joint, the first time [s] at which ``|s_i| <= phi`` (``t[0]`` if it starts inside).

    The end of the reaching phase of Theorem 1 with the boundary layer of Remark 3.

    Parameters
    ----------
    t : array_like, shape (T,)
        Time [s].
    s : array_like, shape (T, 2)
        Sliding variable s = e' + c e (eq. 7) [rad/s].
    phi : float
        Boundary-layer width [rad/s], > 0.

    Returns
    -------
    ndarray, shape (2,)
        ``inf`` for a joint that never enters the layer.

    Raises
    ------
    InputTypeError
        ``t`` or ``s`` not numbers (a string, a bool, None), or ``phi`` not a number.
    InputError
        ``phi`` not > 0.
    """
    phi = positive_float(phi, "phi")
    t = number_array(t, "t", "an array of numbers (times [s])")
    s = number_array(s, "s", "an array of numbers [rad/s]").reshape(t.size, -1)
    inside = np.abs(s) <= phi
    return np.array([t[np.argmax(inside[:, j])] if inside[:, j].any() else np.inf
                     for j in range(s.shape[1])])
