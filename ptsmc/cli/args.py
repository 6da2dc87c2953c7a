"""Shared command-line parsing: the one-line parser, number pairs, output paths, ``--data``.

A leaf module of :mod:`ptsmc.cli`: the command modules import it, it imports none of them (nor
the dispatcher :mod:`ptsmc.cli.main`).
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from ptsmc.errors import InputError

__all__ = ["UsageError", "Parser", "check_output", "data_inputs", "parse_pair", "pair_type",
           "add_data_option", "add_scenario_option"]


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


def check_output(path: str, option: str, *, folder: bool = False, stdout: bool = False,
                 inputs=(), make_folders: bool = False) -> Path | None:
    """Refuse, before any work, an output path that cannot or must not be written.

    A front of :func:`ptsmc._util.atomic.check_outputs` for one output.

    Parameters
    ----------
    path : str
        The path given on the command line.
    option : str
        The option that gave it (named in the message).
    folder : bool
        The output is a folder (it may be missing: the command creates it).
    stdout : bool
        ``"-"`` means standard output.
    inputs : iterable of path, optional
        Files the command reads; default the packaged data files (:func:`data_inputs`).
    make_folders : bool
        The command creates missing folders above the file.

    Returns
    -------
    pathlib.Path or None
        None for standard output.

    Raises
    ------
    OutputError
        Empty name, a folder for a file (or a file for a folder), a device, read-only, missing
        or dangling folders, link loops, or a path resolving to an input file or into the
        ptsmc package (see :func:`ptsmc._util.atomic.check_outputs`).
    """
    from ptsmc._util.atomic import check_outputs

    inputs = list(inputs) or data_inputs()
    if folder:
        check_outputs(folders={option: path}, inputs=inputs)
        return Path(path)
    check_outputs({option: path}, inputs=inputs, stdout=[option] if stdout else [],
                  make_folders=make_folders)
    return None if stdout and path == "-" else Path(path)


def data_inputs(folder=None) -> list[Path]:
    """Return the data files a command reads from ``folder`` (no output may be one of them).

    Parameters
    ----------
    folder : str or path-like, optional
        ``--data DIR``; default the packaged data folder.

    Returns
    -------
    list of pathlib.Path
    """
    from ptsmc.problem.dataset import DATA_FILES, packaged_data_folder

    folder = packaged_data_folder() if folder is None else Path(folder)
    return [folder / n for n in DATA_FILES]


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


def add_scenario_option(parser: argparse.ArgumentParser, **kwargs) -> None:
    """Add ``--scenario NAME``: any scenario table of the data folder's ``scenarios.toml``.

    The names depend on ``--data``, so they are checked when the data is loaded
    (:meth:`ptsmc.problem.dataset.Dataset.scenario`: an unknown name is one line listing the valid ones),
    not by argparse's ``choices``.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        A sub-command's parser.
    **kwargs
        Passed to ``add_argument`` (``required=True`` or ``default=...``).
    """
    parser.add_argument("--scenario", metavar="NAME", **kwargs,
                        help="a scenario of the data folder's scenarios.toml (packaged: the "
                             "paper's nominal, uncertainty, noise, disturbance, and digital, a "
                             "1 kHz controller with delay, torque limits and encoders)")
