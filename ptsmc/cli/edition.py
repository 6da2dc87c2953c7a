"""``python -m ptsmc student-edition``: the notebooks without solutions, outputs cleared.

It takes no ``--data``: it copies notebooks and computes nothing.
"""

from __future__ import annotations

from ptsmc.cli.args import check_output

__all__ = ["register"]


def _handler(args) -> int:
    from ptsmc.teaching.edition import student_edition

    check_output(args.out, "--out", folder=True)
    paths = student_edition(args.src, args.out)
    print(f"wrote {len(paths)} student notebook(s) to {args.out}")
    return 0


def register(subparsers) -> None:
    """Add the ``student-edition`` sub-command to an argparse ``subparsers`` object.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``ArgumentParser.add_subparsers``.
    """
    p = subparsers.add_parser("student-edition",
                              help="write the notebooks without solutions, outputs cleared")
    p.add_argument("--out", required=True, help="output folder (not the source folder)")
    p.add_argument("--src", default="notebooks",
                   help="solution-edition folder or notebook (default: ./notebooks)")
    p.set_defaults(func=_handler)
