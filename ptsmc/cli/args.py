"""Shared command-line parsing: the one-line parser, number pairs, output paths, ``--data``.

A leaf module of :mod:`ptsmc.cli`: the command modules import it, it imports none of them (nor
the dispatcher :mod:`ptsmc.cli.main`).
"""

from __future__ import annotations

import argparse
import os
import re
from pathlib import Path

from ptsmc.errors import InputError

__all__ = ["UsageError", "Parser", "check_output", "parse_pair", "pair_type", "add_data_option"]


class UsageError(InputError):
    """Bad command-line input; printed as one line, exit status 2."""


class Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors raise :class:`UsageError` (one line, status 2).

    argparse takes "-0.1,0.2", "-1e-3" or "-inf" for an option; no option of ptsmc starts with
    "-" and a digit, ".digit", "inf" or "nan", so such an argument is a value (``--q0 -0.1,0.2``),
    parsed and checked by its option's type.
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"^-(?:\.?\d|inf|nan)", re.IGNORECASE)

    def error(self, message):
        """Raise :class:`UsageError` with argparse's message (instead of printing the usage).

        Parameters
        ----------
        message : str
            argparse's description of the mistake.
        """
        raise UsageError(message)


def check_output(path: str, option: str, *, folder: bool = False) -> Path:
    """Refuse, before any work, an output path that cannot be written.

    Parameters
    ----------
    path : str
        The path given on the command line; non-empty. For a file (``folder=False``) it must
        not be a folder, for a folder it must not be a file; its nearest existing parent must be
        a writable folder.
    option : str
        The option that gave it (named in the message).
    folder : bool
        The output is a folder.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    UsageError
        The path cannot be written.
    """
    if not path or not str(path).strip():
        raise UsageError(f"{option} must name a {'folder' if folder else 'file'}, got {path!r}")
    p = Path(path)
    if not folder and (p.is_dir() or str(path).endswith(os.sep)):
        raise UsageError(f"{option} {str(path)!r} is a folder; give a file name")
    if folder and p.exists() and not p.is_dir():
        raise UsageError(f"{option} {str(path)!r} exists and is not a folder")
    parent = p.parent if not folder else p
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise UsageError(f"{option} {str(path)!r}: {str(parent)!r} is a file, not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise UsageError(f"{option} {str(path)!r}: folder {str(parent)!r} is not writable")
    return p


def parse_pair(text: str, name: str) -> tuple[float, float]:
    """Parse ``"a,b"`` into two finite floats.

    Parameters
    ----------
    text : str
        The option's value.
    name : str
        The option (named in the message).

    Returns
    -------
    tuple of float

    Raises
    ------
    UsageError
        Not two finite numbers separated by a comma.
    """
    parts = text.split(",")
    if len(parts) != 2:
        raise UsageError(f"{name} must be two numbers separated by a comma, got {text!r}")
    try:
        vals = tuple(float(p) for p in parts)
    except ValueError:
        raise UsageError(f"{name} must be two numbers separated by a comma, got {text!r}") from None
    if not all(v == v and abs(v) != float("inf") for v in vals):
        raise UsageError(f"{name} must be finite, got {text!r}")
    return vals


def pair_type(name: str):
    """Return an argparse ``type=`` converter for a pair option (see :func:`parse_pair`).

    Parameters
    ----------
    name : str
        The option, e.g. ``"--q0"``.

    Returns
    -------
    callable
        ``str -> tuple of float``; raises ``argparse.ArgumentTypeError``.
    """
    def conv(text):
        try:
            return parse_pair(text, name)
        except UsageError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
    conv.__name__ = name
    return conv


def add_data_option(parser: argparse.ArgumentParser) -> None:
    """Add ``--data DIR``: the folder of ``plant.toml``, ``gains.toml``, ``scenarios.toml``.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        A sub-command's parser.
    """
    parser.add_argument("--data", default=None, metavar="DIR",
                        help="folder with plant.toml, gains.toml, scenarios.toml (default: the "
                             "packaged Table 2 set)")
