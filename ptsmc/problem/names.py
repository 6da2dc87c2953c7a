"""The controller names, importable without numpy or numba (the command line's parsers use them).

:mod:`ptsmc.problem.controllers` defines the laws and re-exports these names; this module imports
nothing, so ``python -m ptsmc --help`` and a command's argument errors need no numerical library.
"""

from __future__ import annotations

__all__ = ["CONTROLLER_NAMES", "COMPARED"]

#: every controller name that gains.toml and the command line accept
CONTROLLER_NAMES = ("proposed", "ctc", "smc", "pdsmc", "zero")
#: the controllers compared in section 6, in the paper's order
COMPARED = ("proposed", "ctc", "smc", "pdsmc")
