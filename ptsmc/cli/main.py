"""Command line: ``python -m ptsmc {simulate,reproduce,lmi,montecarlo}`` (and installed plugins).

Every error a user can cause (unknown names, malformed numbers, a bad step, bad TOML, an output
path that cannot be written, a repeated option) prints one line ``ptsmc: error: ...`` and exits
with status 2, without a traceback. Output paths are checked before any simulation runs. When the
reader of stdout goes away (``python -m ptsmc lmi | head -1``) the command stops quietly with
status 141 (128 + SIGPIPE, as a shell tool would). Ctrl-C exits with 130, SIGTERM with 143 and
SIGHUP (a closed terminal) with 129, each with one line on stderr and no temporary file left.

Each sub-command is one module of :data:`COMMANDS` with ``register(subparsers)``, adding its
parser with ``set_defaults(func=handler)``; a handler takes the parsed ``argparse.Namespace`` and
returns an exit status. Shared parsing lives in :mod:`ptsmc.cli.args`; no command module imports
this dispatcher. Other installed distributions add commands through the ``ptsmc.commands``
entry-point group (:data:`PLUGIN_GROUP`): each entry names a ``register(subparsers)`` function.
The course (``ptsmc-course``: ``student-edition``, ``book``) is one; the library names none of
them.

Start-up imports only what the command needs: the command modules import nothing numerical when
their parsers are built (the defaults a help text shows are imported when it is shown), each
handler imports its own work, and the entry points are read only when the command is not one of
the library's (``--help``, a plugin's command, a mistyped name).
"""

from __future__ import annotations

import argparse
import os
import signal
import sys

from ptsmc.cli import design, lmi, montecarlo, reproduce, simulate
from ptsmc.cli.args import Parser

__all__ = ["main", "build_parser", "COMMANDS", "PLUGIN_GROUP", "plugin_commands"]

#: the library's sub-command modules, in the order of ``--help``
COMMANDS = (simulate, reproduce, lmi, montecarlo, design)
#: the entry-point group through which installed distributions add sub-commands
PLUGIN_GROUP = "ptsmc.commands"


def plugin_commands() -> list:
    """Return the ``register(subparsers)`` functions of the :data:`PLUGIN_GROUP` entry points.

    Returns
    -------
    list of callable
        In the entry points' name order; empty when no distribution declares one.
    """
    from importlib.metadata import entry_points

    return [ep.load() for ep in sorted(entry_points(group=PLUGIN_GROUP), key=lambda e: e.name)]


def build_parser(commands=None, prog: str = "python -m ptsmc") -> argparse.ArgumentParser:
    """Return the command-line parser.

    Parameters
    ----------
    commands : sequence of callable, optional
        ``register(subparsers)`` functions; default those of :data:`COMMANDS` and then
        :func:`plugin_commands`.
    prog : str
        The program name shown in usage lines.

    Returns
    -------
    argparse.ArgumentParser
    """
    return _parser(commands, prog, plugins=True)


def _parser(commands, prog: str, plugins: bool) -> argparse.ArgumentParser:
    """:func:`build_parser`; ``plugins=False``: the library's commands only (no entry point read)."""
    p = Parser(prog=prog,
               description="Reproduce and audit Mary & Kara (2016): P + sliding-mode control of a "
                           "2-link arm. Bad input is one line 'ptsmc: error: ...' and exit status "
                           f"2. See '{prog} COMMAND --help'.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=Parser)
    if commands is None:
        commands = [m.register for m in COMMANDS] + (plugin_commands() if plugins else [])
    for register in commands:
        register(sub)
    return p


def _library_parser(argv: list, prog: str) -> argparse.ArgumentParser | None:
    """Return the library's commands' parser if ``argv`` starts with one of them, else None."""
    p = _parser(None, prog, plugins=False)
    sub = next(a for a in p._actions if isinstance(a, argparse._SubParsersAction))
    return p if argv and argv[0] in sub.choices else None


def main(argv=None, *, commands=None, prog: str = "python -m ptsmc") -> int:
    """Run one command; return its exit status.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``).
    commands : sequence of callable, optional
        As for :func:`build_parser`.
    prog : str
        As for :func:`build_parser`.

    Returns
    -------
    int
        0 ok; 2 a usage, input, data, output or computation error (any
        :class:`ptsmc.errors.PtsmcError`, printed as one line); 129 hung up (SIGHUP: the
        terminal was closed); 130 interrupted (Ctrl-C); 141 stdout closed; 143 terminated
        (SIGTERM). After a signal no temporary file is left.
    """
    from ptsmc._util.atomic import raise_on_signals

    try:
        with raise_on_signals():  # SIGTERM and SIGHUP unwind like Ctrl-C: no temporary file left
            return _run(argv, commands, prog)
    except KeyboardInterrupt:
        _say("ptsmc: interrupted")
        return 130
    except SystemExit as exc:
        word = {128 + signal.SIGTERM: "terminated", 128 + signal.SIGHUP: "hung up"}.get(exc.code)
        if word:
            _say(f"ptsmc: {word}")
        raise


def _say(line: str) -> None:
    """Print one line on stderr; quietly nothing if stderr is gone (a closed terminal)."""
    try:
        print(line, file=sys.stderr, flush=True)
    except (OSError, ValueError):
        pass


def _run(argv, commands, prog) -> int:
    from ptsmc.errors import PtsmcError

    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        parser = (_library_parser(argv, prog) if commands is None else None) \
            or build_parser(commands, prog)
        args = parser.parse_args(argv)
        status = int(args.func(args) or 0)
        sys.stdout.flush()  # a closed pipe shows here, not at interpreter exit
        return status
    except BrokenPipeError:
        # the reader of stdout left (``| head``): stop quietly; keep the exit flush quiet too
        try:
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        except (OSError, ValueError):  # stdout without a file descriptor (captured)
            pass
        return 141
    except (PtsmcError, ValueError, OSError) as exc:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"ptsmc: error: {msg}", file=sys.stderr)
        return 2
    except MemoryError as exc:
        msg = str(exc).splitlines()[0] if str(exc) else "allocation failed"
        print(f"ptsmc: error: out of memory ({msg}); lower the size of the run", file=sys.stderr)
        return 2
