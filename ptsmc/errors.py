"""The exceptions ptsmc raises, in one place.

Every error ptsmc raises on purpose is a :class:`PtsmcError` (``tests/architecture/
test_api_errors.py`` scans the modules for a bare ``raise ValueError`` and its kin). The subclasses also
derive from the built-in exception a caller would expect (``ValueError`` for bad input,
``TypeError`` too for a wrong type, ``RuntimeError`` for a failed computation), so
``except ValueError`` keeps working. The command line prints any of them as one line
``ptsmc: error: ...`` and exits with status 2.
"""

from __future__ import annotations

__all__ = [
    "PtsmcError",
    "InputError",
    "InputTypeError",
    "DataError",
    "OutputError",
    "InfeasibleError",
    "LMIInfeasible",
    "SolverError",
    "SimulationError",
]


class PtsmcError(Exception):
    """Base class of every error ptsmc raises on purpose."""


class InputError(PtsmcError, ValueError):
    """An argument or a value is invalid; the message names it, its allowed range and the value."""


class InputTypeError(InputError, TypeError):
    """An argument has the wrong type (``simulate(None)``); the message names it and the type.

    Both a ``TypeError`` (Python's convention for a wrong type) and a ``ValueError`` (as every
    other bad input), so either ``except`` catches it.
    """


class DataError(InputError):
    """A data file is missing or invalid, or a value is outside its plausibility bound.

    The data files: ``plant.toml``, ``gains.toml``, ``scenarios.toml``, and ``bounds.toml``,
    ``montecarlo.toml``. The message starts with the file (or the option or function whose value
    is out of bounds) and names the table and key.
    """


class OutputError(InputError):
    """An output path cannot or must not be written (the message names the path and why)."""


class InfeasibleError(PtsmcError, ValueError):
    """A problem has no solution: no certificate, no feasible gain."""


class LMIInfeasible(InfeasibleError):
    """No LMI certificate: the solver's status words (and the reason) say why.

    Parameters
    ----------
    message : str
        One line saying what was not certified.
    status : dict, optional
        ``claimedStatus``, ``problemStatus``, ``primalStatus`` as reported by picos (or
        ``"solver error"``).
    reason : str, optional
        The solver's words; defaults to ``message``.

    Attributes
    ----------
    status : dict
    reason : str
    """

    def __init__(self, message: str, status: dict | None = None, reason: str = ""):
        super().__init__(message)
        self.status = dict(status or {})
        self.reason = reason or message


class SolverError(PtsmcError, RuntimeError):
    """A numerical solver failed, stalled or ran past its iteration or time budget."""


class SimulationError(PtsmcError, RuntimeError):
    """The state of a simulated row became non-finite or exploded; the message names time and row."""
