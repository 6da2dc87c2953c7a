"""Check any controller function against a reference law on a seeded batch of random states.

Used by exercise 2 (the proposed law) and exercise 7 (computed torque); instructors can use it
for their own exercises: ``check_controller(fn, ComputedTorqueController(...), exercise=8)``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

import numpy as np

from ptsmc._util.validate import integer, nonnegative_int
from ptsmc.errors import InputError, InputTypeError
from ptsmc.problem.controllers import Controller
from ptsmc_course.exercises.feedback import Feedback, close, fmt

__all__ = ["random_states", "check_controller"]


def random_states(rng: np.random.Generator, n: int):
    """``(q, dq, qd, dqd, ddqd)``, each shape (n, 2): angles over a turn, errors over 5 decades.

    Parameters
    ----------
    rng : numpy.random.Generator
        The seeded generator.
    n : int
        Number of states.

    Returns
    -------
    tuple of ndarray, shape (n, 2) each
        [rad], [rad/s], [rad], [rad/s], [rad/s^2].
    """
    q = rng.uniform(-math.pi, math.pi, (n, 2))
    dq = rng.uniform(-3.0, 3.0, (n, 2))
    e = rng.choice([-1.0, 1.0], (n, 2)) * 10.0 ** rng.uniform(-5.0, -0.5, (n, 2))
    de = rng.choice([-1.0, 1.0], (n, 2)) * 10.0 ** rng.uniform(-5.0, 0.5, (n, 2))
    ddqd = rng.uniform(-1.0, 1.0, (n, 2))
    return q, dq, q + e, dq + de, ddqd


def _check_options(n_checks, seed, rtol, atol, reference):
    integer(n_checks, "n_checks", 2)
    nonnegative_int(seed, "seed")
    for tol_name, tol in (("rtol", rtol), ("atol", atol)):
        if isinstance(tol, bool) or not isinstance(tol, int | float | np.floating) \
                or not (math.isfinite(tol) and tol >= 0):
            raise InputError(f"{tol_name} must be a finite number >= 0, got {tol!r}")
    if not (isinstance(reference, Controller) or callable(reference)):
        raise InputTypeError(f"reference must be a Controller or a callable "
                         f"(t, q, dq, qd, dqd, ddqd) -> tau, got {type(reference).__name__}")


def check_controller(fn: Callable, reference, *, n_checks: int = 200, seed: int = 0,
                     rtol: float = 1e-9, atol: float = 1e-9, name: str = "controller",
                     exercise: int = 2, variants: Mapping[str, Callable] | None = None,
                     graded: bool = False) -> None:
    """Check a controller function against a reference law on a seeded batch of random states.

    Parameters
    ----------
    fn : callable ``fn(t, q, dq, qd, dqd, ddqd) -> tau``
        The function under test; arguments of shape (2,) or (N, 2) [rad, rad/s, rad/s^2], ``t``
        a float [s]; must return torques [N m] of the same shape (batch axis first).
    reference : Controller or callable with the same signature
        The law ``fn`` must reproduce (e.g. ``ComputedTorqueController(...)``).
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
    graded : bool
        Graded mode: the message names the state and the hint, not the expected torque.

    Raises
    ------
    ExerciseError
        ``fn`` is a stub, not callable, raises, returns a wrong shape (the message names the
        expected shape), or a wrong torque.
    InputError
        A bad option (``n_checks`` < 2, a negative seed or tolerance, a bad ``reference``).
    """
    fb = Feedback(exercise, graded)
    fb.given(name, fn, "a function (t, q, dq, qd, dqd, ddqd) -> tau")
    if not callable(fn):
        fb.problem(f"{name} should be a function, got {type(fn).__name__}")
    _check_options(n_checks, seed, rtol, atol, reference)
    ref = reference.torque if isinstance(reference, Controller) else reference
    rng = np.random.Generator(np.random.PCG64(seed))
    args = random_states(rng, n_checks)
    t = float(rng.uniform(0.0, 5.0))
    want = np.asarray(ref(t, *args), dtype=float)
    batch = f"on a batch (inputs of shape {args[0].shape}, expected output shape {want.shape})"
    out = fb.call(name, fn, t, *args, where=batch)
    fb.given(f"{name}(...) {batch}", out, f"an array of shape {want.shape}")
    try:
        got = np.asarray(out, dtype=float)
    except (TypeError, ValueError):
        fb.problem(f"{name} {batch} returned {type(out).__name__}, not a numeric array")
    if got.shape != want.shape:
        hint = " (that is the transpose)" if got.shape == want.shape[::-1] else ""
        fb.problem(f"{name} with inputs of shape (N, 2) = {args[0].shape} should return shape "
                   f"{want.shape}, got shape {got.shape}{hint} -- keep the batch axis first and "
                   f"use numpy operations that broadcast over it")

    def mismatch(k, g, w, how):
        q, dq, qd, dqd, _ = (a[k] for a in args)
        hint = f"tolerance {atol:g} + {rtol:g} |tau|"
        for text, var in (variants or {}).items():
            v = np.asarray(var(t, *args), dtype=float)
            if close(got, v, rtol, atol):
                hint = text
                break
        fb.fail(f"tau from {name} ({how}) at q = {fmt(q)}, dq = {fmt(dq)}, qd = {fmt(qd)}, "
                f"dqd = {fmt(dqd)}", want=w, got=g, hint=hint)

    for k in range(min(20, n_checks)):
        single = fb.array(f"{name}(...) on one state",
                          fb.call(name, fn, t, *(a[k] for a in args),
                                  where="on one state (inputs of shape (2,))"),
                          shape=(2,), expect="an array of shape (2,)")
        if not close(single, want[k], rtol, atol):
            mismatch(k, single, want[k], "single state")
        if not close(got[k], single, rtol, atol):
            fb.problem(f"{name} on a batch differs from {name} on one state at row {k}: "
                       f"{fmt(got[k])} vs {fmt(single)} -- rows must not interact")
    if not np.all(np.isfinite(got)):
        fb.problem(f"{name} {batch} returned non-finite torques")
    bad = np.flatnonzero(~np.all(np.abs(got - want) <= atol + rtol * np.abs(want), axis=1))
    if bad.size:
        mismatch(int(bad[0]), got[bad[0]], want[bad[0]], "batch")
