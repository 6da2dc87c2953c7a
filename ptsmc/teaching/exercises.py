r"""Checkers for the classroom exercises of ``notebooks/07_exercises.ipynb``.

Each ``check_*`` function takes the notebook's variables, recomputes the expected answer with the
package (never with the student's code), and either prints one line ``Exercise N: correct`` or
raises :class:`ExerciseError` whose message names the variable, the expected value with its
tolerance, and a hint ("M12 at q2 = 0 should be 0.8, got 0.32 -- check the cos term"). A variable
still at its placeholder ``None`` gets "``name`` is None -- fill in the cell above".

==========  ===============================================  =====================================
exercise    the student provides                              checker
==========  ===============================================  =====================================
1           ``M_of(q2)``, ``M_bounds`` (Assumption 1)         :func:`check_inertia_bounds`
2           ``proposed_torque(t, q, dq, qd, dqd, ddqd, ...)``  :func:`check_proposed_law`
3           ``A_new(kp)``, ``A_new_poles``, ``any_hurwitz``    :func:`check_not_hurwitz`
4           ``P_lyap``, ``lmi_status``, ``gamma_bound``        :func:`check_lyapunov_lmi`
5           ``h_min``, ``h_paper_enough`` (condition 18)      :func:`check_smallest_h`
6           ``phi_choice``, ``rms_choice``, ``chat_choice``    :func:`check_boundary_layer`
==========  ===============================================  =====================================

The problem data of each exercise (the arm of exercise 1, the matrix of exercise 4, the trajectory
of exercise 5, the bounds of exercise 6) are module constants or functions here, so the notebook and
its checker read the same numbers. :func:`check_controller` is the reusable part of exercise 2: it
verifies any controller function against a reference law on a seeded batch of random states.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from ptsmc.control.controllers import Controller, ProposedController
from ptsmc.model.plant import InertiaBounds, Plant
from ptsmc.validate import integer, nonnegative_int

__all__ = [
    "ExerciseError",
    "check_controller",
    "check_inertia_bounds",
    "check_proposed_law",
    "check_not_hurwitz",
    "check_lyapunov_lmi",
    "check_smallest_h",
    "check_boundary_layer",
    "EX1_ARM",
    "EX1_Q2_RANGE",
    "EX3_KP_GRID",
    "EX4_A",
    "EX4_EPS",
    "EX5_Q0",
    "EX6_RMS_MAX",
    "EX6_CHATTERING_MAX",
    "EX6_SEED",
    "Trajectory",
    "exercise5_trajectory",
    "boundary_layer_metrics",
]


class ExerciseError(AssertionError):
    """A notebook answer is missing or wrong; the message says which variable and why."""


# --------------------------------------------------------------------------------------------
# Problem data
# --------------------------------------------------------------------------------------------

#: Exercise 1: a lighter arm than Table 2 [kg, m], with a joint-2 range of -60 deg .. 120 deg.
EX1_ARM = Plant(m1=4.0, m2=2.0, L1=0.6, L2=0.4, v1=0.0, v2=0.0, p1=0.0, p2=0.0)
EX1_Q2_RANGE = (-math.pi / 3, 2 * math.pi / 3)
#: Exercise 2 checks with the dataset's proposed gains (Remark 3) and, so that hard-coded
#: Remark 3 numbers are caught, with this second gain set
_EX2_OTHER_GAINS = {"kp": (3.0, 8.0), "h": (20.0, 40.0), "c": (2.0, 7.0), "phi": 0.1}
#: Exercise 3: the (kp1, kp2) pairs whose A_new poles are computed [N m/rad].
EX3_KP_GRID = ((0.5, 0.5), (5.0, 5.0), (55.0, 2.0), (1000.0, 10.0))
#: Exercise 4: a lightly damped joint, e'' + 0.5 e' + 2 e = 0, and the strictness margin.
EX4_A = np.array([[0.0, 1.0], [-2.0, -0.5]])
EX4_EPS = 1e-6
#: Exercise 5: the recorded closed loop uses the dataset's proposed gains (Remark 3); its
#: initial angles [rad] (at rest, 0.05 rad off the reference's start qd(0) = (0.3, 0.4)):
EX5_Q0 = (0.25, 0.45)
#: Exercise 6: bounds on max over joints of the RMS error [rad] and the chattering index [N m/s],
#: noise scenario, seed 0. Feasible for phi in about [0.47, 0.80] rad/s (see tests).
EX6_RMS_MAX = 2.5e-3
EX6_CHATTERING_MAX = 1000.0
EX6_SEED = 0

# tolerances, stated once
_RTOL = 1e-6  # relative, exercises 1, 3, 5
_ATOL = 1e-9  # absolute floor
_METRIC_RTOL = 0.02  # exercise 6: reported metrics vs the checker's re-simulation


# --------------------------------------------------------------------------------------------
# Small helpers
# --------------------------------------------------------------------------------------------


def _fail(n: int, msg: str):
    raise ExerciseError(f"Exercise {n}: {msg}")


def _ok(n: int) -> None:
    print(f"Exercise {n}: correct")


def _given(n: int, name: str, value):
    if value is None:
        _fail(n, f"{name} is None -- fill in the cell above")
    return value


def _g(x) -> str:
    """Short number format for messages."""
    arr = np.asarray(x)
    if arr.ndim == 0:
        v = arr.item()
        return f"{v:.6g}" if isinstance(v, float | int | np.floating) else repr(v)
    if np.iscomplexobj(arr):
        arr = np.round(arr, 6)
    text = np.array2string(arr + 0.0, precision=6, separator=", ", max_line_width=10_000)
    return text.replace("\n", "")


def _as_array(n: int, name: str, value, shape=None, dtype=float) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=dtype)
    except (TypeError, ValueError):
        _fail(n, f"{name} should be a numeric array, got {type(value).__name__} {value!r}")
    if shape is not None and arr.shape != shape:
        _fail(n, f"{name} should have shape {shape}, got {arr.shape}")
    if dtype is float and not np.all(np.isfinite(arr)):
        _fail(n, f"{name} should be finite, got {_g(arr)}")
    return arr


def _close(a, b, rtol=_RTOL, atol=_ATOL) -> bool:
    return bool(np.all(np.abs(np.asarray(a) - np.asarray(b))
                       <= atol + rtol * np.abs(np.asarray(b))))


def _call(n: int, name: str, fn: Callable, *args, **kwargs):
    if not callable(fn):
        _fail(n, f"{name} should be a function, got {type(fn).__name__}")
    try:
        return fn(*args, **kwargs)
    except ExerciseError:
        raise
    except Exception as exc:  # the student's code failed: say where
        _fail(n, f"calling {name} raised {type(exc).__name__}: {exc}")


# --------------------------------------------------------------------------------------------
# Exercise 1: inertia bounds of Assumption 1
# --------------------------------------------------------------------------------------------


def check_inertia_bounds(M_of, M_bounds, arm: Plant = EX1_ARM,
                         q2_range: tuple[float, float] = EX1_Q2_RANGE) -> None:
    """Exercise 1: ``M_of(q2)`` is M(q) of eq. (66) and ``M_bounds`` the bounds of eq. (11).

    Parameters
    ----------
    M_of : callable ``M_of(q2: float) -> array_like, shape (2, 2)``
        Inertia matrix of ``arm`` [kg m^2] at joint-2 angle ``q2`` [rad].
    M_bounds : mapping with keys ``"m11"``, ``"m12"``, ``"m22"``
        Each a pair ``(lower, upper)`` [kg m^2] over ``q2_range``.
    arm : Plant
        The arm of the exercise (default :data:`EX1_ARM`).
    q2_range : pair of float
        Joint-2 range [rad] (default :data:`EX1_Q2_RANGE`).

    Raises
    ------
    ExerciseError
        An entry differs from the package's value by more than rtol 1e-6 (abs 1e-9).
    """
    n = 1
    if not isinstance(arm, Plant):
        raise ValueError(f"arm must be a Plant, got {type(arm).__name__}")
    arm.inertia_bounds(q2_range)  # validates q2_range (a finite pair, low <= high)
    _given(n, "M_of", M_of)
    for q2, tag in ((math.pi / 2, "pi/2"), (0.0, "0"), (q2_range[1], "2 pi/3"),
                    (q2_range[0], "-pi/3"), (1.0, "1.0")):
        want = arm.mass_matrix([0.0, q2])
        got = _as_array(n, f"M_of({tag})", _call(n, "M_of", M_of, q2), shape=(2, 2))
        if not _close(got, got.T):
            _fail(n, f"M_of({tag}) should be symmetric (M12 = M21), got {_g(got)}")
        for (i, j), label in (((0, 0), "M11"), ((0, 1), "M12"), ((1, 1), "M22")):
            if not _close(got[i, j], want[i, j]):
                hint = ("check the constant part, (m1 + m2) L1^2 + m2 L2^2 for M11, m2 L2^2 "
                        "for M12 and M22" if tag == "pi/2" else "check the cos term")
                _fail(n, f"{label} at q2 = {tag} should be {want[i, j]:.6g}, got {got[i, j]:.6g} "
                         f"(rtol {_RTOL:g}) -- {hint}")
    _given(n, "M_bounds", M_bounds)
    if not isinstance(M_bounds, Mapping) or set(M_bounds) != {"m11", "m12", "m22"}:
        keys = sorted(M_bounds) if isinstance(M_bounds, Mapping) else type(M_bounds).__name__
        _fail(n, f"M_bounds should be a dict with keys 'm11', 'm12', 'm22', got {keys}")
    want_b = arm.inertia_bounds(q2_range)
    full_b = arm.inertia_bounds()
    for key in ("m11", "m12", "m22"):
        pair = _as_array(n, f"M_bounds[{key!r}]", M_bounds[key], shape=(2,))
        lo, hi = getattr(want_b, key)
        if pair[0] > pair[1]:
            _fail(n, f"M_bounds[{key!r}] should be (lower, upper), got lower {pair[0]:.6g} > "
                     f"upper {pair[1]:.6g}")
        for k, (got, want, side) in enumerate(((pair[0], lo, "lower"), (pair[1], hi, "upper"))):
            if _close(got, want):
                continue
            hint = "M is affine in cos q2: its extremes are where cos q2 is extreme on the range"
            if _close(got, getattr(full_b, key)[k]) and not _close(want, getattr(full_b, key)[k]):
                hint = ("that is the bound over all q2 (cos q2 = -1); on q2 in [-pi/3, 2 pi/3] "
                        "the smallest cos q2 is -0.5")
            _fail(n, f"{side} bound of {key.upper()}, M_bounds[{key!r}][{k}], should be "
                     f"{want:.6g}, got {got:.6g} (rtol {_RTOL:g}) -- {hint}")
    _ok(n)


# --------------------------------------------------------------------------------------------
# Exercise 2: the proposed law, and the reusable controller check
# --------------------------------------------------------------------------------------------


def _random_states(rng: np.random.Generator, n: int):
    """(q, dq, qd, dqd, ddqd), each (n, 2): angles over a turn, errors over five decades."""
    q = rng.uniform(-math.pi, math.pi, (n, 2))
    dq = rng.uniform(-3.0, 3.0, (n, 2))
    e = rng.choice([-1.0, 1.0], (n, 2)) * 10.0 ** rng.uniform(-5.0, -0.5, (n, 2))
    de = rng.choice([-1.0, 1.0], (n, 2)) * 10.0 ** rng.uniform(-5.0, 0.5, (n, 2))
    ddqd = rng.uniform(-1.0, 1.0, (n, 2))
    return q, dq, q + e, dq + de, ddqd


def check_controller(fn: Callable, reference, *, n_checks: int = 200, seed: int = 0,
                     rtol: float = 1e-9, atol: float = 1e-9, name: str = "controller",
                     exercise: int = 2, variants: Mapping[str, Callable] | None = None) -> None:
    """Check a controller function against a reference law on a seeded batch of random states.

    Parameters
    ----------
    fn : callable ``fn(t, q, dq, qd, dqd, ddqd) -> tau``
        The function under test; arguments of shape (2,) or (N, 2) [rad, rad/s, rad/s^2], ``t``
        a float [s]; must return torques [N m] of the same shape.
    reference : Controller or callable with the same signature
        The law ``fn`` must reproduce (e.g. ``ProposedController(...)``).
    n_checks : int
        Number of random states (>= 2); the first ``min(20, n_checks)`` are also checked one by
        one with inputs of shape (2,), and batched results must equal those single calls.
    seed : int
        Seed of the ``numpy.random.Generator`` (PCG64) drawing the states.
    rtol, atol : float
        Tolerance on each torque [N m]: ``|got - want| <= atol + rtol |want|``.
    name : str
        The function's name in messages.
    exercise : int
        Exercise number in messages.
    variants : mapping hint -> callable, optional
        Typical wrong laws (same signature); when ``fn`` matches one, its hint ends the message.

    Raises
    ------
    ExerciseError
        ``fn`` is None, not callable, raises, returns a wrong shape, or a wrong torque.
    ValueError
        ``n_checks`` < 2.
    """
    n = exercise
    _given(n, name, fn)
    if not callable(fn):
        _fail(n, f"{name} should be a function, got {type(fn).__name__}")
    integer(n_checks, "n_checks", 2)
    nonnegative_int(seed, "seed")
    for tol_name, tol in (("rtol", rtol), ("atol", atol)):
        if isinstance(tol, bool) or not isinstance(tol, int | float | np.floating) \
                or not (math.isfinite(tol) and tol >= 0):
            raise ValueError(f"{tol_name} must be a finite number >= 0, got {tol!r}")
    if not (isinstance(reference, Controller) or callable(reference)):
        raise ValueError(f"reference must be a Controller or a callable "
                         f"(t, q, dq, qd, dqd, ddqd) -> tau, got {type(reference).__name__}")
    ref = reference.torque if isinstance(reference, Controller) else reference
    rng = np.random.Generator(np.random.PCG64(seed))
    args = _random_states(rng, n_checks)
    t = float(rng.uniform(0.0, 5.0))
    want = np.asarray(ref(t, *args), dtype=float)
    got = _as_array(n, f"{name}(...) on a batch", _call(n, name, fn, t, *args))
    if got.shape != want.shape:
        _fail(n, f"{name} with inputs of shape (N, 2) = {args[0].shape} should return shape "
                 f"{want.shape}, got {got.shape} -- keep the batch axis first")

    def mismatch(k, g, w, how):
        q, dq, qd, dqd, _ = (a[k] for a in args)
        msg = (f"tau from {name} ({how}) at q = {_g(q)}, dq = {_g(dq)}, qd = {_g(qd)}, "
               f"dqd = {_g(dqd)} should be {_g(w)}, got {_g(g)} "
               f"(tolerance {atol:g} + {rtol:g} |tau|)")
        for hint, var in (variants or {}).items():
            v = np.asarray(var(t, *args), dtype=float)
            if _close(got, v, rtol, atol):
                msg += f" -- {hint}"
                break
        _fail(n, msg)

    for k in range(min(20, n_checks)):
        single = _as_array(n, f"{name}(...) on one state",
                           _call(n, name, fn, t, *(a[k] for a in args)))
        if single.shape != (2,):
            _fail(n, f"{name} with inputs of shape (2,) should return shape (2,), got "
                     f"{single.shape}")
        if not _close(single, want[k], rtol, atol):
            mismatch(k, single, want[k], "single state")
        if not _close(got[k], single, rtol, atol):
            _fail(n, f"{name} on a batch differs from {name} on one state at row {k}: "
                     f"{_g(got[k])} vs {_g(single)} -- rows must not interact")
    bad = np.flatnonzero(~np.all(np.abs(got - want) <= atol + rtol * np.abs(want), axis=1))
    if bad.size:
        mismatch(int(bad[0]), got[bad[0]], want[bad[0]], "batch")


def _proposed_variants(g: Mapping) -> dict[str, Callable]:
    kp, h, c, phi = (np.asarray(g[k], float) for k in ("kp", "h", "c", "phi"))

    def law(sign=1.0, switch=None, with_kp=True, swap=False, phi_mul=False):
        def f(t, q, dq, qd, dqd, ddqd):
            e, de = sign * (qd - q), sign * (dqd - dq)
            s = (e + c * de) if swap else (de + c * e)
            if switch is not None:
                sw = switch(s)
            else:
                sw = np.clip(s * phi if phi_mul else s / phi, -1.0, 1.0)
            return (kp * e if with_kp else 0.0) + h * sw
        return f

    return {
        "the sign is flipped: the paper's error is e = qd - q, not q - qd": law(sign=-1.0),
        "inside the boundary layer use sat(s / phi), not sign(s)": law(switch=np.sign),
        "the proportional term kp_i e_i is missing": law(with_kp=False),
        "the sliding variable is s = e' + c e (c multiplies e, not e')": law(swap=True),
        "sat takes s / phi, not s * phi": law(phi_mul=True),
        "the saturation is missing: sat(x) = min(1, max(-1, x))": law(switch=lambda s: s / phi),
    }


def _paper_gains(data) -> dict:
    """Return the proposed law's gains of a dataset as a dict kp, h, c, phi."""
    p = data.controller("proposed")
    return {"kp": p.kp, "h": p.h, "c": p.c, "phi": p.phi}


def check_proposed_law(proposed_torque, n_checks: int = 200, seed: int = 0, *, data) -> None:
    """Exercise 2: ``proposed_torque`` implements eq. (8) with the boundary layer of Remark 3.

    Parameters
    ----------
    proposed_torque : callable
        ``proposed_torque(t, q, dq, qd, dqd, ddqd, kp, h, c, phi) -> tau``, arrays of shape (2,)
        or (N, 2); ``kp, h, c`` pairs, ``phi`` a float.
    n_checks, seed : int
        Size and seed of the random batch (see :func:`check_controller`).
    data : Dataset
        Gives the proposed law's gains (Remark 3), the first gain set checked.

    Raises
    ------
    ExerciseError
        A torque differs from :class:`~ptsmc.controllers.ProposedController` by more than
        1e-9 + 1e-9 |tau| N m, for the gains of Remark 3 or a second gain set.
    """
    n = 2
    _given(n, "proposed_torque", proposed_torque)
    for gains in (_paper_gains(data), _EX2_OTHER_GAINS):
        def fn(t, q, dq, qd, dqd, ddqd, _g=gains):
            return proposed_torque(t, q, dq, qd, dqd, ddqd, **_g)
        label = ", ".join(f"{k} = {v}" for k, v in gains.items())
        check_controller(fn, ProposedController(**gains), n_checks=n_checks, seed=seed,
                         name=f"proposed_torque with {label}", exercise=n,
                         variants=_proposed_variants(gains))
    _ok(n)


# --------------------------------------------------------------------------------------------
# Exercise 3: A_new is never Hurwitz
# --------------------------------------------------------------------------------------------


def _a_new(kp) -> np.ndarray:
    """A_new = [[0, I], [-Kp, 0]] of eq. (42) for Kp = diag(kp) (:func:`ptsmc.analysis.lmi_paper.anew`)."""
    from ptsmc.analysis.lmi_paper import anew
    return anew(kp)


def _poles(A: np.ndarray) -> np.ndarray:
    """Poles of x' = A x with python-control (:func:`ptsmc.verify.poles`), not the student's code."""
    from ptsmc.analysis.verify import poles
    return poles(A)


def _same_multiset(got: np.ndarray, want: np.ndarray, tol: float) -> bool:
    rest = list(np.asarray(got, complex))
    for w in np.asarray(want, complex):
        if not rest:
            return False
        d = [abs(r - w) for r in rest]
        k = int(np.argmin(d))
        if d[k] > tol:
            return False
        rest.pop(k)
    return not rest


def check_not_hurwitz(A_new, A_new_poles, any_hurwitz, kp_grid=EX3_KP_GRID) -> None:
    """Exercise 3: A_new = [[0, I], [-Kp, 0]] has poles +-j sqrt(kp_i), never Hurwitz.

    Parameters
    ----------
    A_new : callable ``A_new(kp) -> ndarray, shape (4, 4)``
        The matrix of eq. (42) for ``kp = (kp1, kp2)`` [N m/rad].
    A_new_poles : sequence of array_like, shape (4,) each
        Poles of ``A_new(kp)`` for each ``kp`` in ``kp_grid``, in that order.
    any_hurwitz : bool
        Whether any kp > 0 makes A_new Hurwitz.
    kp_grid : sequence of pairs
        Default :data:`EX3_KP_GRID`.

    Raises
    ------
    ExerciseError
        Wrong matrix (rtol 1e-6), poles not within 1e-6 (1 + |p|) of python-control's
        ``ss(A).poles()``, or a wrong ``any_hurwitz``.
    """
    n = 3
    _given(n, "A_new", A_new)
    for kp in ((2.0, 7.0), *kp_grid):
        got = _as_array(n, f"A_new({kp})", _call(n, "A_new", A_new, kp), shape=(4, 4))
        want = _a_new(kp)
        if not _close(got, want):
            hint = ""
            if _close(got, -want):
                hint = " -- the sign is flipped"
            elif _close(got, want.T):
                hint = " -- that is the transpose: x = (q, q'), so row 1-2 is q' and row 3-4 is q''"
            _fail(n, f"A_new({kp}) should be [[0, I], [-Kp, 0]] = {_g(want)}, got {_g(got)}"
                     f"{hint}")
    _given(n, "A_new_poles", A_new_poles)
    try:
        poles_list = list(A_new_poles)
    except TypeError:
        _fail(n, f"A_new_poles should be a list with one array of 4 poles per kp in EX3_KP_GRID, "
                 f"got {type(A_new_poles).__name__}")
    if len(poles_list) != len(kp_grid):
        _fail(n, f"A_new_poles should have {len(kp_grid)} entries (one per kp in EX3_KP_GRID), "
                 f"got {len(poles_list)}")
    for kp, p in zip(kp_grid, poles_list, strict=True):
        got = _as_array(n, f"A_new_poles for kp = {kp}", p, shape=(4,), dtype=complex)
        want = _poles(_a_new(kp))
        tol = 1e-6 * (1.0 + float(np.max(np.abs(want))))
        if not _same_multiset(got, want, tol):
            _fail(n, f"A_new_poles for kp = {kp} should be +-j sqrt(kp_i) = {_g(want)}, got "
                     f"{_g(got)} (tolerance {tol:.2g}) -- use control.ss(A, B, C, D).poles()")
    _given(n, "any_hurwitz", any_hurwitz)
    if not isinstance(any_hurwitz, bool | np.bool_):
        _fail(n, f"any_hurwitz should be True or False, got {any_hurwitz!r}")
    if any_hurwitz:
        _fail(n, "any_hurwitz should be False: det(sI - A_new) = (s^2 + kp1)(s^2 + kp2), so the "
                 "poles are +-j sqrt(kp_i) with real part 0 for every kp; Hurwitz needs all real "
                 "parts < 0")
    _ok(n)


# --------------------------------------------------------------------------------------------
# Exercise 4: a Lyapunov LMI and its certificate
# --------------------------------------------------------------------------------------------


def check_lyapunov_lmi(P_lyap, lmi_status, gamma_bound, A=EX4_A, eps: float = EX4_EPS) -> None:
    """Exercise 4: ``P_lyap`` certifies A^T P + P A < 0, P > 0, checked with numpy eigenvalues.

    Parameters
    ----------
    P_lyap : array_like, shape (n, n)
        The solver's P.
    lmi_status : str
        ``solution.claimedStatus`` of the picos solve; must be ``"optimal"``.
    gamma_bound : float
        eq. (35) for this P: ``lambda_min(Q) / (2 lambda_max(P))`` with ``Q = -(A^T P + P A)``.
    A : ndarray, shape (n, n)
        The Hurwitz matrix of the exercise (default :data:`EX4_A`).
    eps : float
        Strictness margin: eigenvalues of P must be >= eps / 2 and of A^T P + P A <= -eps / 2
        (half the margin, for solver round-off).

    Raises
    ------
    ExerciseError
        Wrong status, P not symmetric (abs 1e-8 max|P|), not positive definite, not a
        certificate, or ``gamma_bound`` off by more than rtol 1e-4.
    """
    n = 4
    if isinstance(eps, bool) or not isinstance(eps, int | float | np.floating) \
            or not (math.isfinite(eps) and eps > 0):
        raise ValueError(f"eps must be a finite number > 0, got {eps!r}")
    A = np.asarray(A, float)
    if A.ndim != 2 or A.shape[0] != A.shape[1] or not np.all(np.isfinite(A)):
        raise ValueError(f"A must be a finite square matrix, got shape {A.shape}")
    _given(n, "lmi_status", lmi_status)
    if str(lmi_status) != "optimal":
        _fail(n, f"lmi_status should be 'optimal' (picos solution.claimedStatus), got "
                 f"{lmi_status!r} -- read the status before reading P.value")
    _given(n, "P_lyap", P_lyap)
    P = _as_array(n, "P_lyap", P_lyap, shape=A.shape)
    scale = max(1.0, float(np.max(np.abs(P))))
    if not np.all(np.abs(P - P.T) <= 1e-8 * scale):
        _fail(n, f"P_lyap should be symmetric (|P - P^T| <= 1e-8 max|P|), got {_g(P)} -- "
                 f"use picos.SymmetricVariable")
    P = 0.5 * (P + P.T)
    lam_p = np.linalg.eigvalsh(P)
    if lam_p.min() < eps / 2:
        _fail(n, f"P_lyap should be positive definite (eigenvalues >= {eps / 2:g}), got "
                 f"eigenvalues {_g(lam_p)} -- add the constraint P >> eps I")
    L = A.T @ P + P @ A
    lam_l = np.linalg.eigvalsh(0.5 * (L + L.T))
    if lam_l.max() > -eps / 2:
        hint = ""
        Lw = A @ P + P @ A.T
        if np.linalg.eigvalsh(0.5 * (Lw + Lw.T)).max() < 0:
            hint = (" -- P solves A P + P A^T < 0, the transposed inequality (with "
                    "control.lyap, call lyap(A.T, Q))")
        _fail(n, f"A^T P + P A should be negative definite (eigenvalues <= {-eps / 2:g}), its "
                 f"eigenvalues for P_lyap are {_g(lam_l)}{hint}")
    _given(n, "gamma_bound", gamma_bound)
    from ptsmc.analysis.verify import gamma_bound as eq35
    gamma = eq35(P, -0.5 * (L + L.T))
    try:
        got = float(gamma_bound)
    except (TypeError, ValueError):
        _fail(n, f"gamma_bound should be a number, got {gamma_bound!r}")
    if not _close(got, gamma, rtol=1e-4):
        hint = ""
        if _close(got, float(np.min(-lam_l) / (2.0 * lam_p.min())), rtol=1e-4):
            hint = " -- divide by the largest eigenvalue of P, not the smallest"
        _fail(n, f"gamma_bound should be lambda_min(Q) / (2 lambda_max(P)) = {gamma:.6g} for your "
                 f"P (Q = -(A^T P + P A)), got {got:.6g} (rtol 1e-4){hint}")
    _ok(n)


# --------------------------------------------------------------------------------------------
# Exercise 5: the smallest h of condition (18) on a trajectory
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Trajectory:
    """A recorded closed loop: every array has shape (T, 2) (joint axis last), ``t`` (T,) [s]."""

    t: np.ndarray
    q: np.ndarray  # [rad]
    dq: np.ndarray  # [rad/s]
    ddq: np.ndarray  # [rad/s^2], from the plant's forward dynamics with the applied torque
    qd: np.ndarray  # [rad], eq. (67)
    dqd: np.ndarray  # [rad/s]
    ddqd: np.ndarray  # [rad/s^2]
    tau: np.ndarray  # [N m]

    @property
    def e(self) -> np.ndarray:
        """Tracking error e = qd - q [rad], eq. (5)."""
        return self.qd - self.q

    @property
    def de(self) -> np.ndarray:
        """Error rate e' = qd' - q' [rad/s], eq. (6)."""
        return self.dqd - self.dq


@functools.lru_cache(maxsize=4)
def exercise5_trajectory(data) -> Trajectory:
    """Simulate exercise 5's trajectory: proposed law (Remark 3), nominal scenario, every 10 ms.

    Simulated with :func:`ptsmc.simulate.simulate` (RK4, dt = 1 ms) on the dataset's arm from rest
    at ``q0 = EX5_Q0`` (0.05 rad off the reference, so the kp |e| term of (18) matters);
    accelerations from :meth:`Plant.forward_dynamics` with the recorded torque.

    Parameters
    ----------
    data : Dataset
        Plant, proposed gains and the ``nominal`` scenario (:func:`ptsmc.dataset.load_dataset`).

    Returns
    -------
    Trajectory
    """
    from ptsmc.simulation.simulate import make_rows, simulate

    plant = data.plant
    sc = data.scenario("nominal")
    res = simulate(make_rows([data.controller("proposed")], [sc], nominal=plant),
                   record_every=10, q0=EX5_Q0, dq0=(0.0, 0.0))
    q, dq, tau = res.q[0], res.dq[0], res.tau[0]
    ddq = plant.forward_dynamics(q, dq, tau)
    qd, dqd, ddqd = sc.reference(res.t)
    arrays = [np.array(a, copy=True) for a in (res.t, q, dq, ddq, qd, dqd, ddqd, tau)]
    for a in arrays:
        a.setflags(write=False)
    return Trajectory(*arrays)


def _condition18_rhs(traj: Trajectory, plant: Plant, bounds: InertiaBounds, kp, c,
                     variant: str = "") -> np.ndarray:
    r"""Right side of eq. (18) minus kp_i |e_i| at every sample, shape (T, 2).

    The correct value is :func:`ptsmc.theorem1.condition18_rhs`. ``variant`` names a typical
    mistake (for hints only), made by feeding that same function the wrong ingredient:
    ``no_kp`` (kp = 0), ``own_ddq`` (the joint's own acceleration as the coupling term),
    ``no_inverse`` (no division by m_ii^-), ``lower_outside`` (m_ii^- in front of the bracket).
    """
    from ptsmc.analysis.theorem1 import condition18_rhs

    ddq = traj.ddq[:, ::-1] if variant == "own_ddq" else traj.ddq
    if variant == "no_inverse":
        bounds = InertiaBounds(m11=(1.0, bounds.m11[1]), m12=bounds.m12, m22=(1.0, bounds.m22[1]),
                               q2_range=bounds.q2_range)
    elif variant == "lower_outside":
        bounds = InertiaBounds(m11=(bounds.m11[0],) * 2, m12=bounds.m12, m22=(bounds.m22[0],) * 2,
                               q2_range=bounds.q2_range)
    return condition18_rhs(traj.q, traj.dq, ddq, traj.ddqd, traj.e, traj.de, plant=plant,
                           kp=(0.0, 0.0) if variant == "no_kp" else kp, c=c, bounds=bounds)


def _h_min_condition18(traj, plant, bounds, kp, c, variant="") -> np.ndarray:
    return np.maximum(_condition18_rhs(traj, plant, bounds, kp, c, variant).max(axis=0), 0.0)


def check_smallest_h(h_min, h_paper_enough, traj: Trajectory | None = None, *, data) -> None:
    """Exercise 5: ``h_min`` is the smallest h (per joint) meeting condition (18) on ``traj``.

    Condition (18), with the Table 2 inertia bounds of Assumption 1 over all q2 and the Coriolis,
    friction and acceleration terms evaluated on the trajectory::

        h_i + kp_i |e_i| > m_ii^+ [c_i |e_i'| + |qd_i''| + (|n_i| + |f_i| + m_ij^+ |q_j''|) / m_ii^-]

    so ``h_min_i = max over the samples of (right side - kp_i |e_i|)``, at least 0.

    Parameters
    ----------
    h_min : array_like, shape (2,)
        Smallest h_1, h_2 [N m] (the supremum of the strict inequality).
    h_paper_enough : bool
        Whether the paper's h = (55, 55) meets the condition on the whole trajectory.
    traj : Trajectory, optional
        Default :func:`exercise5_trajectory` ``(data)``.
    data : Dataset
        The arm (its inertia bounds) and the proposed gains.

    Raises
    ------
    ExerciseError
        ``h_min`` off by more than rtol 1e-6, or a wrong ``h_paper_enough``.
    """
    n = 5
    traj = exercise5_trajectory(data) if traj is None else traj
    if not isinstance(traj, Trajectory):
        raise ValueError(f"traj must be a Trajectory (see exercise5_trajectory), got "
                         f"{type(traj).__name__}")
    plant = data.plant
    bounds = plant.inertia_bounds()
    gains = _paper_gains(data)
    kp, c = gains["kp"], gains["c"]
    _given(n, "h_min", h_min)
    got = _as_array(n, "h_min", h_min, shape=(2,))
    want = _h_min_condition18(traj, plant, bounds, kp, c)
    hints = {
        "no_kp": "you did not subtract kp_i |e_i| (it is on the left side of (18))",
        "own_ddq": "the coupling term uses the other joint's acceleration q_j'', j != i",
        "no_inverse": "the coupling torques n_i + f_i + m_ij^+ |q_j''| are divided by m_ii^-",
        "lower_outside": "the bracket of (18) is multiplied by the upper bound m_ii^+",
    }
    for i in range(2):
        if _close(got[i], want[i]):
            continue
        hint = "take the maximum over all samples of the right side minus kp_i |e_i|"
        for v, text in hints.items():
            alt = _h_min_condition18(traj, plant, bounds, kp, c, v)[i]
            if not _close(alt, want[i]) and _close(got[i], alt):
                hint = text
                break
        _fail(n, f"h_min[{i}] (joint {i + 1}) should be {want[i]:.6g} N m, got {got[i]:.6g} "
                 f"(rtol {_RTOL:g}) -- {hint}")
    _given(n, "h_paper_enough", h_paper_enough)
    if not isinstance(h_paper_enough, bool | np.bool_):
        _fail(n, f"h_paper_enough should be True or False, got {h_paper_enough!r}")
    truth = bool(np.all(np.asarray(gains["h"]) > want))
    if bool(h_paper_enough) != truth:
        _fail(n, f"h_paper_enough should be {truth}: the paper's h = {gains['h']} vs the "
                 f"smallest h = {_g(want)} N m")
    _ok(n)


# --------------------------------------------------------------------------------------------
# Exercise 6: the boundary-layer experiment
# --------------------------------------------------------------------------------------------


def _step_for(controller: ProposedController, data) -> float:
    """1 ms, halved until below 0.95 x the RK4 stability limit of the row (small phi is stiff)."""
    from ptsmc.simulation.simulate import Row, auto_step

    sc = data.scenario("noise")
    return auto_step([Row(sc.true_plant(data.plant), controller, sc)], sc.duration, margin=0.95)


def boundary_layer_metrics(phis, seed: int = EX6_SEED, *, data) -> tuple[np.ndarray, np.ndarray]:
    """Max over joints of the RMS error [rad] and of the chattering index [N m/s] for each phi.

    Proposed law with the dataset's gains (Remark 3) and boundary layer ``phi`` [rad/s], the
    ``noise`` scenario, the dataset's arm, noise seed ``seed``, RK4 at 1 ms (halved for very
    small phi, see the stability limit).

    Parameters
    ----------
    phis : float or sequence of float
        Boundary layers [rad/s], > 0.
    seed : int
        Noise seed.
    data : Dataset
        Plant, proposed gains, the ``noise`` scenario.

    Returns
    -------
    rms, chattering : ndarray, shape (len(phis),)
    """
    from ptsmc.simulation.simulate import make_rows, simulate

    try:
        arr = np.atleast_1d(np.asarray(phis, dtype=float))
    except (TypeError, ValueError):
        raise ValueError(f"phis must be a number or a 1-D sequence of numbers > 0 [rad/s], "
                         f"got {phis!r}") from None
    if arr.ndim != 1:
        raise ValueError(f"phis must be a number or a 1-D sequence, got shape {arr.shape}")
    phis = [float(p) for p in arr]
    sc = data.scenario("noise")
    g = _paper_gains(data)
    rms, chat = np.empty(len(phis)), np.empty(len(phis))
    for k, phi in enumerate(phis):
        ctrl = ProposedController(kp=g["kp"], h=g["h"], c=g["c"], phi=phi)
        res = simulate(make_rows([ctrl], [sc], data.plant), dt=_step_for(ctrl, data), seed=seed,
                       record_every=0,
                       check_step=False)
        rms[k] = res.metric("rms")[0].max()
        chat[k] = res.metric("chattering")[0].max()
    return rms, chat


def check_boundary_layer(phi_choice, rms_choice, chat_choice, *, data) -> None:
    """Exercise 6: ``phi_choice`` keeps chattering <= 1000 N m/s and RMS error <= 2.5 mrad.

    The checker re-simulates ``phi_choice`` (:func:`boundary_layer_metrics`: noise scenario,
    seed 0) and checks both bounds (:data:`EX6_CHATTERING_MAX`, :data:`EX6_RMS_MAX`, max over the
    two joints); the student's own measured metrics must agree with it within 2 %.

    Parameters
    ----------
    phi_choice : float
        Boundary layer [rad/s], > 0.
    rms_choice : float
        The student's max-over-joints RMS error for it [rad].
    chat_choice : float
        The student's max-over-joints chattering index for it [N m/s].
    data : Dataset
        Plant, proposed gains, the ``noise`` scenario.

    Raises
    ------
    ExerciseError
        A bound is violated or a reported metric disagrees with the re-simulation.
    """
    n = 6
    _given(n, "phi_choice", phi_choice)
    try:
        if isinstance(phi_choice, bool | np.bool_):
            raise TypeError
        phi = float(phi_choice)
    except (TypeError, ValueError):
        _fail(n, f"phi_choice should be a number [rad/s], got {phi_choice!r}")
    if not (math.isfinite(phi) and phi > 0):
        _fail(n, f"phi_choice should be a finite number > 0 [rad/s], got {phi}")
    try:
        rms, chat = (float(a[0]) for a in boundary_layer_metrics([phi], data=data))
    except ValueError as exc:  # a layer so thin that RK4 needs too many steps
        _fail(n, f"phi_choice = {phi:g} cannot be simulated ({exc}) -- a layer this thin "
                 f"is sgn-like and chatters far above the bound; choose a larger phi")
    if chat > EX6_CHATTERING_MAX:
        _fail(n, f"with phi_choice = {phi:g} the chattering index is {chat:.4g} N m/s, above the "
                 f"bound {EX6_CHATTERING_MAX:g} -- a wider boundary layer (larger phi) smooths "
                 f"the torque")
    if rms > EX6_RMS_MAX:
        _fail(n, f"with phi_choice = {phi:g} the RMS error is {rms:.4g} rad, above the bound "
                 f"{EX6_RMS_MAX:g} rad -- a narrower boundary layer (smaller phi) tracks tighter")
    for name, value, want, unit in (("rms_choice", rms_choice, rms, "rad"),
                                    ("chat_choice", chat_choice, chat, "N m/s")):
        _given(n, name, value)
        try:
            v = float(value)
        except (TypeError, ValueError):
            _fail(n, f"{name} should be a number [{unit}], got {value!r}")
        if not _close(v, want, rtol=_METRIC_RTOL):
            _fail(n, f"{name} should be the max over both joints for phi = {phi:g}, {want:.4g} "
                     f"{unit} (rtol {_METRIC_RTOL:g}), got {v:.4g} -- simulate the 'noise' "
                     f"scenario with seed {EX6_SEED} and take .metric(...).max()")
    _ok(n)
