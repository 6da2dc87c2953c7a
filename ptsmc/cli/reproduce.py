"""``python -m ptsmc reproduce``: the section 6 batch, the LMI, the ledger and the figures."""

from __future__ import annotations

from ptsmc.cli.args import add_data_option, check_output

__all__ = ["register"]


def _handler(args) -> int:
    from ptsmc.dataset import load_dataset
    from ptsmc.reproduce import reproduce

    if args.out is not None:
        check_output(args.out, "--out", folder=True)
    reproduce(out=args.out, quiet=args.quiet, data=load_dataset(args.data))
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
    add_data_option(r)
    r.set_defaults(func=_handler)
