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
    """``solver`` if picos has it, else ``ValueError`` listing the available ones."""
    if not isinstance(solver, str):
        raise ValueError(f"solver must be a string, got {solver!r}")
    avail = pc.available_solvers()
    if solver not in avail:
        raise ValueError(f"solver must be one of {', '.join(sorted(avail))}, got {solver!r}")
    return solver


def check_eps(eps) -> float:
    """The strictness margin eps as a float > 0."""
    return positive_float(eps, "eps")


def solve(problem: pc.Problem, solver: str, **options) -> tuple[dict, str]:
    """Solve; return (status words, reason). Solver exceptions become a status, not a crash."""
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
    """A picos variable's value as a float array, or None when it is not valued."""
    return np.array(var.value, dtype=float) if var.valued else None


def gain_pair(value, name, *, positive=False) -> np.ndarray:
    """A validated pair of gains as an array (>= 0, or > 0 with ``positive``)."""
    return np.array(pair(value, name, positive=positive, nonnegative=not positive))
