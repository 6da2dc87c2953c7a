"""Layer 7, the command line: ``python -m ptsmc ...``."""

from ptsmc.cli.main import main

__all__ = ["main"]
