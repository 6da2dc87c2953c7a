"""Shared SDP plumbing for the LMI modules: solver checks, status words, infeasibility."""

from __future__ import annotations

import numpy as np
import picos as pc

from ptsmc.errors import LMIInfeasible
from ptsmc.validate import pair, positive_float

__all__ = ["LMIInfeasible", "N_JOINTS", "check_solver", "check_eps", "solve", "variable_value",
           "gain_pair"]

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
    ValueError
        Unknown solver (the message lists the available ones).
    """
    if not isinstance(solver, str):
        raise ValueError(f"solver must be a string, got {solver!r}")
    avail = pc.available_solvers()
    if solver not in avail:
        raise ValueError(f"solver must be one of {', '.join(sorted(avail))}, got {solver!r}")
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


def solve(problem: pc.Problem, solver: str, **options) -> tuple[dict, str]:
    """Solve a picos problem; solver exceptions become a status, not a crash.

    Parameters
    ----------
    problem : picos.Problem
        The problem.
    solver : str
        A picos solver name.
    **options
        Passed to ``problem.solve``.

    Returns
    -------
    status : dict
        ``claimedStatus``, ``problemStatus``, ``primalStatus``.
    reason : str
        Empty when optimal, else the solver's words.
    """
    try:
        sol = problem.solve(solver=solver, primals=None, verbosity=0, **options)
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
    reason = "" if status["claimedStatus"] == "optimal" else (
        f"{solver}: claimedStatus={status['claimedStatus']}, "
        f"problemStatus={status['problemStatus']}, primalStatus={status['primalStatus']}")
    return status, reason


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
