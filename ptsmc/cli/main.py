"""Command line: ``python -m ptsmc {simulate,reproduce,...}``.

Every error a user can cause (unknown names, malformed numbers, a bad step, bad TOML, an output
path that cannot be written) prints one line ``ptsmc: error: ...`` and exits with status 2,
without a traceback. Output paths are checked before any simulation runs. When the reader of
stdout goes away (``python -m ptsmc lmi | head -1``) the command stops quietly with status 141
(128 + SIGPIPE, as a shell tool would).

Sub-commands live next to the code they drive: each module in ``_EXTENSIONS`` provides
``register(subparsers)``, adding its parser with ``set_defaults(func=handler)``; a handler takes
the parsed ``argparse.Namespace`` and returns an exit status.
"""

from __future__ import annotations

import argparse
import importlib
import os
import re
import sys
from pathlib import Path

__all__ = ["main", "parse_pair", "check_output", "UsageError"]

#: modules that add sub-commands (``register(subparsers)``)
_EXTENSIONS: list[str] = ["ptsmc.teaching.edition", "ptsmc.analysis.montecarlo", "ptsmc.cli.lmi",
                         "ptsmc.cli.book"]


class UsageError(ValueError):
    """Bad command-line input; printed as one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # argparse takes "-0.1,0.2", "-1e-3" or "-inf" for an option; no option here starts
        # with "-" and a digit, ".digit", "inf" or "nan", so such an argument is a value
        # (``--q0 -0.1,0.2``), parsed and checked by its option's type.
        self._negative_number_matcher = re.compile(r"^-(?:\.?\d|inf|nan)", re.IGNORECASE)

    def error(self, message):  # one line, status 2 (argparse prints usage otherwise)
        raise UsageError(message)


def check_output(path: str, option: str, *, folder: bool = False) -> Path:
    """Refuse, before any work, an output path that cannot be written.

    ``path`` must be non-empty; for a file (``folder=False``) it must not be a folder, for a
    folder it must not be a file; its nearest existing parent must be a writable folder.
    Raises :class:`UsageError` naming ``option``.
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
    """Parse ``"a,b"`` into two finite floats, or raise UsageError naming ``name``."""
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


def _pair_type(name):
    def conv(text):
        try:
            return parse_pair(text, name)
        except UsageError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
    conv.__name__ = name
    return conv


def _simulate(args) -> int:
    from ptsmc.dataset import load_dataset
    from ptsmc.simulation.simulate import DEFAULT_DT, simulate_named, write_csv
    from ptsmc.validate import check_steps

    check_output(args.csv, "--csv")
    data = load_dataset(args.data)
    duration = data.scenario(args.scenario).duration if args.duration is None else args.duration
    dt = DEFAULT_DT if args.dt is None else args.dt
    check_steps(duration, dt, ("--duration", "--dt"))  # the CSV holds every step
    result = simulate_named(data, args.controller, args.scenario, duration=args.duration,
                            dt=args.dt, q0=args.q0, dq0=args.dq0, seed=args.seed)
    path = write_csv(args.csv, result)
    print(f"wrote {path}")
    return 0


def _reproduce(args) -> int:
    from ptsmc.dataset import load_dataset
    from ptsmc.reproduce import reproduce

    if args.out is not None:
        check_output(args.out, "--out", folder=True)
    reproduce(out=args.out, quiet=args.quiet, data=load_dataset(args.data))
    return 0


def add_data_option(parser) -> None:
    """Add ``--data DIR`` (the folder of plant.toml, gains.toml, scenarios.toml) to a parser."""
    parser.add_argument("--data", default=None, metavar="DIR",
                        help="folder with plant.toml, gains.toml, scenarios.toml (default: the "
                             "packaged Table 2 set)")


def build_parser() -> argparse.ArgumentParser:
    from ptsmc.control.controllers import CONTROLLER_NAMES

    p = _Parser(prog="python -m ptsmc", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    s = sub.add_parser("simulate", help="simulate one controller in one scenario, write a CSV")
    s.add_argument("--controller", required=True, choices=CONTROLLER_NAMES)
    s.add_argument("--scenario", required=True,
                   help="a scenario of the data folder (nominal, uncertainty, noise, disturbance)")
    s.add_argument("--duration", type=float, default=None, help="[s], default the scenario's")
    s.add_argument("--dt", type=float, default=None, help="RK4 step [s], default 1e-3")
    s.add_argument("--q0", type=_pair_type("--q0"), default=None,
                   help="initial angles Q1,Q2 [rad]")
    s.add_argument("--dq0", type=_pair_type("--dq0"), default=None,
                   help="initial velocities W1,W2 [rad/s]")
    s.add_argument("--seed", type=int, default=0, help="noise seed (scenario noise)")
    s.add_argument("--csv", required=True, help="output file")
    add_data_option(s)
    s.set_defaults(func=_simulate)

    r = sub.add_parser("reproduce", help="run every controller x scenario; write tables, figures")
    r.add_argument("--out", default=None, metavar="DIR",
                   help="folder to write into (DIR/data/results, DIR/figures); default the "
                        "repository when run from a source checkout, required otherwise")
    r.add_argument("--quiet", action="store_true")
    add_data_option(r)
    r.set_defaults(func=_reproduce)

    for mod in _EXTENSIONS:
        importlib.import_module(mod).register(sub)
    return p


def main(argv=None) -> int:
    """Entry point; returns the exit status (0 ok, 2 usage or input error)."""
    from ptsmc.errors import PtsmcError

    try:
        args = build_parser().parse_args(argv)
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
    except KeyboardInterrupt:
        print("ptsmc: interrupted", file=sys.stderr)
        return 130
