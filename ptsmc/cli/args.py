"""Shared command-line parsing: the one-line parser, numbers, number pairs, output paths, ``--data``.

Numbers on the command line are plain decimals: ASCII digits, an optional sign, point and
exponent (``10``, ``-0.5``, ``1e-3``; ``inf`` and ``nan`` are read so that the option's check
can name them). Python's ``float()`` and ``int()`` also take ``1_0`` (as 10), surrounding
blanks and other scripts' digits; :func:`decimal` and :func:`whole` refuse them. An option given
twice is refused instead of the last one silently winning.

A leaf module of :mod:`ptsmc.cli`: the command modules import it, it imports none of them (nor
the dispatcher :mod:`ptsmc.cli.main`).
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from ptsmc.errors import InputError

__all__ = ["UsageError", "Parser", "check_output", "data_inputs", "parse_pair", "pair_type",
           "decimal", "whole", "add_data_option", "add_scenario_option"]


class UsageError(InputError):
    """Bad command-line input; printed as one line, exit status 2."""


#: a plain decimal number (ASCII digits; ``inf``/``nan`` are read and left to the option's check)
_DECIMAL = re.compile(r"[+-]?(?:(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|inf|infinity|nan)",
                      re.IGNORECASE)
#: a plain whole number
_WHOLE = re.compile(r"[+-]?[0-9]+")


def decimal(text: str) -> float:
    """Read a plain decimal number (the ``type=`` of every float option).

    Parameters
    ----------
    text : str
        The option's value: ``10``, ``-0.5``, ``1e-3``, ``inf``, ``nan``.

    Returns
    -------
    float

    Raises
    ------
    argparse.ArgumentTypeError
        Anything else (``1_0``, ``" 1"``, ``0x10``, ``١٠``); argparse names the option.
    """
    if not isinstance(text, str) or not _DECIMAL.fullmatch(text):
        raise argparse.ArgumentTypeError(f"{text!r} is not a plain decimal number (digits with an "
                                         f"optional sign, point and exponent: 10, 0.5, 1e-3)")
    return float(text)


def whole(text: str) -> int:
    """Read a plain whole number (the ``type=`` of every integer option).

    Parameters
    ----------
    text : str
        The option's value: ``1000``, ``-3``.

    Returns
    -------
    int

    Raises
    ------
    argparse.ArgumentTypeError
        Anything else (``1_000``, ``1e3``, ``1.5``, ``" 5"``); argparse names the option.
    """
    if not isinstance(text, str) or not _WHOLE.fullmatch(text):
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number (digits with an "
                                         f"optional sign: 1000)")
    return int(text)


class _Once:
    """Mix-in of the store actions: an option given a second time is a usage error."""

    def __call__(self, parser, namespace, values, option_string=None):
        seen = namespace.__dict__.setdefault("_options_given", set())
        if self.dest in seen:
            parser.error(f"argument {'/'.join(self.option_strings)}: given more than once; "
                         f"give it once")
        seen.add(self.dest)
        super().__call__(parser, namespace, values, option_string)


class _StoreOnce(_Once, argparse._StoreAction):
    pass


class _StoreTrueOnce(_Once, argparse._StoreTrueAction):
    pass


class Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors raise :class:`UsageError` (one line, status 2).

    argparse takes "-0.1,0.2", "-1e-3" or "-inf" for an option; no option of ptsmc starts with
    "-" and a digit, ".digit", "inf" or "nan", so such an argument is a value (``--q0 -0.1,0.2``),
    parsed and checked by its option's type. Every option taking a value, and every flag, may be
    given once: ``--controller ctc --controller proposed`` is refused.

    ``help_values``, a callable returning a dict, fills ``{NAME}`` fields of the option helps
    when help is shown (:meth:`format_help`): the defaults shown are the library's own, imported
    only then.
    """

    def __init__(self, *args, help_values=None, **kwargs):
        super().__init__(*args, **kwargs)
        self._help_values = help_values
        self._negative_number_matcher = re.compile(r"^-(?:\.?\d|inf|nan)", re.IGNORECASE)
        self.register("action", None, _StoreOnce)
        self.register("action", "store", _StoreOnce)
        self.register("action", "store_true", _StoreTrueOnce)

    def parse_known_args(self, args=None, namespace=None):
        """Parse as argparse does; the record of the options given is not part of the result.

        Parameters
        ----------
        args : list of str, optional
        namespace : argparse.Namespace, optional

        Returns
        -------
        (argparse.Namespace, list of str)
        """
        ns, rest = super().parse_known_args(args, namespace)
        ns.__dict__.pop("_options_given", None)
        return ns, rest

    def format_help(self):
        """Return the help text; ``{NAME}`` fields of option helps filled from ``help_values``.

        A default that lives in a numerical module (``{DEFAULT_DT:g}``) is imported only when help
        is shown, so building the parser, parsing and argument errors import none of them.

        Returns
        -------
        str
        """
        if self._help_values is not None:
            values = self._help_values()
            for action in self._actions:
                if isinstance(action.help, str) and "{" in action.help:
                    action.help = action.help.format(**values)
            self._help_values = None
        return super().format_help()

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
    """Return the files of a data folder: inputs of a command, no output may be one of them.

    Parameters
    ----------
    folder : str or path-like, optional
        ``--data DIR``; default the packaged data folder.

    Returns
    -------
    list of pathlib.Path
        :func:`ptsmc.problem.dataset.data_folder_inputs`: the files the loaders read there,
        present or not (``bounds.toml``, ``montecarlo.toml`` too); for the packaged folder
        every file in it.
    """
    from ptsmc.problem.dataset import data_folder_inputs

    return data_folder_inputs(folder)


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
        Not two finite plain decimal numbers (:func:`decimal`) separated by a comma.
    """
    parts = text.split(",")
    if len(parts) != 2 or not all(_DECIMAL.fullmatch(p) for p in parts):
        raise UsageError(f"{name} must be two plain decimal numbers separated by a comma, got "
                         f"{text!r}")
    vals = tuple(float(p) for p in parts)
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
