"""``python -m ptsmc student-edition``: otter-grader's student edition and autograder.

Runs ``otter assign`` on every otter master notebook of ``--src`` (see
:mod:`ptsmc.teaching.edition`). It takes no ``--data``: it transforms notebooks and computes
nothing.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

from ptsmc.cli.args import check_output

__all__ = ["register"]


def _handler(args) -> int:
    from ptsmc.teaching.edition import student_edition

    check_output(args.out, "--out", folder=True)
    if importlib.util.find_spec("otter") is None:
        raise ValueError("otter-grader is not installed (python -m pip install -r "
                         "environment.txt)")
    paths = student_edition(args.src, args.out)
    out = Path(args.out)
    n_student = sum(1 for p in paths if p.parent == out / "student")
    print(f"wrote {n_student} student notebook(s) to {out / 'student'} and "
          f"{len(paths) - n_student} autograder file(s) to {out / 'autograder'}")
    return 0


def register(subparsers) -> None:
    """Add the ``student-edition`` sub-command to an argparse ``subparsers`` object.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``ArgumentParser.add_subparsers``.
    """
    p = subparsers.add_parser("student-edition",
                              help="otter assign: student notebooks and autograders")
    p.add_argument("--out", required=True, help="output folder (not the source folder)")
    p.add_argument("--src", default="notebooks",
                   help="solution-edition folder or notebook (default: ./notebooks)")
    p.set_defaults(func=_handler)
