"""The course's commands: ``student-edition`` (otter-grader) and ``book`` (Sphinx).

They run as ``python -m ptsmc_course COMMAND ...`` and, once the course is installed, as
``python -m ptsmc COMMAND ...`` too: the course declares them in the ``ptsmc.commands``
entry-point group of its ``pyproject.toml`` and the library's dispatcher adds every command of that
group (:func:`ptsmc.cli.main.build_parser`) without naming this package. Parsing and errors are
the library's (:mod:`ptsmc.cli.args`): one line ``ptsmc: error: ...``, exit status 2.
"""

from __future__ import annotations

import argparse
import importlib.util
from pathlib import Path

from ptsmc.cli.args import check_output
from ptsmc.errors import InputError

__all__ = ["register_edition", "register_book", "main"]


def _edition(args: argparse.Namespace) -> int:
    from ptsmc_course.edition import student_edition

    check_output(args.out, "--out", folder=True)
    if importlib.util.find_spec("otter") is None:
        raise InputError("otter-grader is not installed (python -m pip install ./course)")
    paths = student_edition(args.src, args.out, source=args.source,
                            install_from=args.install_from)
    out = Path(args.out)
    n_student = sum(1 for p in paths if p.parent == out / "student")
    print(f"wrote {n_student} student notebook(s) to {out / 'student'} and "
          f"{len(paths) - n_student} autograder file(s) to {out / 'autograder'}")
    return 0


def register_edition(subparsers) -> None:
    """Add the ``student-edition`` sub-command to an argparse ``subparsers`` object.

    Runs ``otter assign`` on every otter master notebook of ``--src`` (see
    :mod:`ptsmc_course.edition`), with the wheels of ``--source`` in each autograder. It takes no
    ``--data``: it transforms notebooks and computes nothing.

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
    p.add_argument("--source", default=None,
                   help="the ptsmc repository whose wheels the autograders install (default: the "
                        "checkout the installed ptsmc comes from)")
    p.add_argument("--install-from", default=None, metavar="PIP_ARGS",
                   help="pip arguments that install ptsmc and the course; every student notebook "
                        "then starts with a cell that installs them where they are missing "
                        "(Colab)")
    p.set_defaults(func=_edition)


def _book(args: argparse.Namespace) -> int:
    from ptsmc_course.book import build_book

    check_output(args.out, "--out", folder=True)
    index = build_book(args.out, src=args.src, book=args.book, readme=args.readme,
                       claims=args.claims, edition=args.edition, api=not args.no_api)
    print(f"wrote the book to {args.out} (open {index})")
    return 0


def register_book(subparsers) -> None:
    """Add the ``book`` sub-command to an argparse ``subparsers`` object.

    Renders the notebooks from their stored outputs (no re-execution), the README, the
    repository's pages (the course guide, docs/, the benchmarks, the changelog), the API
    reference and the claims ledger with Sphinx + myst-nb; ``--edition student`` shows the exercise
    notebooks as the student edition has them; see :mod:`ptsmc_course.book`.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``ArgumentParser.add_subparsers``.
    """
    p = subparsers.add_parser("book", help="build the static HTML book of the notebooks")
    p.add_argument("--out", required=True, help="output folder (created)")
    p.add_argument("--src", default="notebooks", help="notebooks folder (default: ./notebooks)")
    p.add_argument("--book", default="course/book",
                   help="book sources: conf.py, index.md (default: ./course/book)")
    p.add_argument("--readme", default="README.md", help="README page (default: ./README.md)")
    p.add_argument("--claims", default="data/results/claims.txt",
                   help="claims ledger page (default: ./data/results/claims.txt)")
    p.add_argument("--edition", choices=("instructor", "student"), default="instructor",
                   help="instructor: the exercises with their solutions (default); student: the "
                        "exercises as the student edition has them, no solution, no hidden test")
    p.add_argument("--no-api", action="store_true",
                   help="leave out the API reference (faster; CI builds it)")
    p.set_defaults(func=_book)


def main(argv=None) -> int:
    """Run one course command (``python -m ptsmc_course``); return its exit status.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        As :func:`ptsmc.cli.main.main`.
    """
    from ptsmc.cli.main import main as ptsmc_main

    return ptsmc_main(argv, commands=(register_edition, register_book),
                      prog="python -m ptsmc_course")
