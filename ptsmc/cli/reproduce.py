"""``python -m ptsmc reproduce``: the section 6 batch, the LMI, the ledger and the figures."""

from __future__ import annotations

from ptsmc.cli.args import add_data_option, check_output

__all__ = ["register"]


def _handler(args) -> int:
    from ptsmc.audit.reproduce import reproduce
    from ptsmc.problem.dataset import load_dataset

    if args.out is not None:
        check_output(args.out, "--out", folder=True)
    reproduce(out=args.out, quiet=args.quiet, data=load_dataset(args.data),
              figures=not args.no_figures, processes=None)
    return 0


def register(subparsers) -> None:
    """Add the ``reproduce`` sub-command to an argparse ``subparsers`` object.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``ArgumentParser.add_subparsers``.
    """
    r = subparsers.add_parser("reproduce",
                              help="run every controller x scenario; write tables, figures")
    r.add_argument("--out", default=None, metavar="DIR",
                   help="folder to write into (DIR/data/results, DIR/figures); default the "
                        "repository when run from a source checkout, required otherwise")
    r.add_argument("--quiet", action="store_true", help="print nothing")
    r.add_argument("--no-figures", action="store_true",
                   help="write the tables, the LMI summary and the ledger only (the figures take "
                        "most of the time); figures already written are left as they are")
    add_data_option(r)
    r.set_defaults(func=_handler)
