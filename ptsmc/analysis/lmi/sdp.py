"""Shared SDP plumbing for the LMI modules: solver checks, bounded solves, status words."""

from __future__ import annotations

import contextlib
import signal
import threading

import numpy as np
import picos as pc

from ptsmc._util.validate import integer, pair, positive_float
from ptsmc.errors import InputError, InputTypeError, LMIInfeasible, SolverError

__all__ = ["LMIInfeasible", "SolverError", "N_JOINTS", "check_solver", "check_eps", "solve",
           "variable_value", "gain_pair", "MAX_ITERATIONS", "TIME_LIMIT"]

N_JOINTS = 2




# --------------------------------------------------------------------------------------------
# Helpers
# --------------------------------------------------------------------------------------------


def check_solver(solver) -> str:
    """Return ``solver`` if picos has it.

    Parameters
    ----------
    solver : str
        A picos solver name.

    Returns
    -------
    str

    Raises
    ------
    InputError
        Unknown solver (the message lists the available ones).
    """
    if not isinstance(solver, str):
        raise InputTypeError(f"solver must be a string, got {solver!r}")
    avail = pc.available_solvers()
    if solver not in avail:
        raise InputError(f"solver must be one of {', '.join(sorted(avail))}, got {solver!r}")
    return solver


def check_eps(eps) -> float:
    """Return the strictness margin eps as a float > 0.

    Parameters
    ----------
    eps : float
        The margin of the strict LMIs.

    Returns
    -------
    float
    """
    return positive_float(eps, "eps")


#: iteration budget of one interior-point solve (picos ``max_iterations``; without it picos
#: lets cvxopt run 1e6 iterations, which is what made ``ptsmc lmi --eps 0.1`` run for minutes).
#: The LMIs here converge in 10-40 iterations; 500 take under a second at their size.
MAX_ITERATIONS = 500
#: wall-time budget of one solve [s] (the LMIs here take well under 2 s each)
TIME_LIMIT = 60.0


class _Deadline(BaseException):
    """Raised by the SIGALRM handler of :func:`_deadline`.

    A BaseException: no solver's ``except Exception`` swallows it.
    """


@contextlib.contextmanager
def _deadline(seconds: float):
    """Interrupt the block after ``seconds`` of wall time (main thread, no other timer).

    cvxopt's interior-point loop is Python code, so the SIGALRM handler runs within one
    iteration. Off the main thread, or when the process already uses ITIMER_REAL, no timer is
    set and the iteration budget alone bounds the solve.
    """
    usable = (threading.current_thread() is threading.main_thread()
              and signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0))
    if not usable:
        yield False
        return

    def alarm(signum, frame):
        raise _Deadline()

    old = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield True
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, old)


def solve(problem: pc.Problem, solver: str, *, max_iterations: int | None = None,
          time_limit: float | None = None, stall: str = "raise",
          **options) -> tuple[dict, str]:
    """Solve a picos problem within an iteration and a wall-time budget.

    Parameters
    ----------
    problem : picos.Problem
    solver : str
        A picos solver name (see :func:`check_solver`).
    max_iterations : int, optional
        Interior-point iterations allowed, 1 .. 100000 (default :data:`MAX_ITERATIONS`, read
        at call time).
    time_limit : float, optional
        Wall time allowed [s], > 0 (default :data:`TIME_LIMIT`, read at call time); enforced
        with SIGALRM in the main thread (elsewhere ``max_iterations`` alone bounds the solve).
    stall : {"raise", "status"}
        What running out of iterations without converging does: raise :class:`SolverError`,
        or return the status words (``claimedStatus`` ``unknown``) with a reason saying so,
        for callers that retry with other settings.
    **options
        Further picos options.

    Returns
    -------
    status : dict
        ``claimedStatus``, ``problemStatus``, ``primalStatus`` as reported by picos (or
        ``failure`` / ``solver error``: a solver exception is a status, not a crash).
    reason : str
        Empty when optimal, else the solver's words.

    Raises
    ------
    SolverError
        The wall-time budget ran out, or (``stall="raise"``) the iteration budget did, without
        a solution; the message says which and how much was allowed.
    InputError
        Invalid ``max_iterations``, ``time_limit`` or ``stall``.
    """
    max_iterations = integer(MAX_ITERATIONS if max_iterations is None else max_iterations,
                             "max_iterations", 1, 100_000)
    time_limit = positive_float(TIME_LIMIT if time_limit is None else time_limit, "time_limit")
    if stall not in ("raise", "status"):
        raise InputError(f"stall must be 'raise' or 'status', got {stall!r}")
    try:
        with _deadline(time_limit):
            sol = problem.solve(solver=solver, primals=None, verbosity=0,
                                max_iterations=max_iterations, **options)
    except _Deadline:
        raise SolverError(f"{solver} did not finish within the time limit of {time_limit:g} s "
                          f"({max_iterations} iterations allowed); the problem is too large or "
                          f"ill-conditioned at these settings") from None
    except pc.SolutionFailure as exc:
        return {"claimedStatus": "failure", "problemStatus": "unknown",
                "primalStatus": "unknown"}, f"picos SolutionFailure: {exc}"
    except ArithmeticError as exc:
        return {"claimedStatus": "solver error", "problemStatus": "unknown",
                "primalStatus": "unknown"}, f"{solver} raised ArithmeticError: {exc!r}"
    except ValueError as exc:  # cvxopt's "Rank(A) < p ..." / "math domain error"
        return {"claimedStatus": "solver error", "problemStatus": "unknown",
                "primalStatus": "unknown"}, f"{solver} raised ValueError: {exc}"
    status = {"claimedStatus": str(sol.claimedStatus), "problemStatus": str(sol.problemStatus),
              "primalStatus": str(sol.primalStatus)}
    if status["claimedStatus"] == "optimal":
        return status, ""
    reason = (f"{solver}: claimedStatus={status['claimedStatus']}, "
              f"problemStatus={status['problemStatus']}, primalStatus={status['primalStatus']}")
    iterations = _iterations(sol)
    if iterations is not None and iterations >= max_iterations:
        reason = (f"{solver} stopped at the iteration limit ({max_iterations}) without "
                  f"converging ({reason})")
        if stall == "raise":
            raise SolverError(f"{reason}; the problem is ill-conditioned at these settings "
                              f"(for the LMIs here: try a smaller eps)")
    return status, reason


def _iterations(sol) -> int | None:
    """Return the iterations the solver reports (cvxopt's ``iterations``), or None."""
    info = getattr(sol, "info", None)
    raw = info.get("cvxopt_sol") if isinstance(info, dict) else None
    it = raw.get("iterations") if isinstance(raw, dict) else None
    return int(it) if isinstance(it, int) else None


def variable_value(var) -> np.ndarray | None:
    """Return a picos variable's value as a float array, or None when it is not valued.

    Parameters
    ----------
    var : picos variable
        A solved problem's variable.

    Returns
    -------
    ndarray or None
    """
    return np.array(var.value, dtype=float) if var.valued else None


def gain_pair(value, name, *, positive=False) -> np.ndarray:
    """Return a validated pair of gains as an array (>= 0, or > 0 with ``positive``).

    Parameters
    ----------
    value : float or pair of float
        The gains.
    name : str
        Their name, for the error message.
    positive : bool
        Require > 0.

    Returns
    -------
    ndarray, shape (2,)
    """
    return np.array(pair(value, name, positive=positive, nonnegative=not positive))
