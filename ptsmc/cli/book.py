"""``python -m ptsmc book --out DIR``: the static HTML book of the notebooks (offline).

Renders the notebooks from their stored outputs (no re-execution), the README and the claims
ledger with Sphinx + myst-nb; see :mod:`ptsmc.teaching.book`.
"""

from __future__ import annotations

import argparse

from ptsmc.cli.args import check_output

__all__ = ["register"]


def _handler(args: argparse.Namespace) -> int:
    from ptsmc.teaching.book import build_book

    check_output(args.out, "--out", folder=True)
    index = build_book(args.out, src=args.src, book=args.book, readme=args.readme,
                       claims=args.claims)
    print(f"wrote the book to {args.out} (open {index})")
    return 0


def register(subparsers) -> None:
    """Add the ``book`` sub-command to an argparse ``subparsers`` object.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``ArgumentParser.add_subparsers``.
    """
    p = subparsers.add_parser("book", help="build the static HTML book of the notebooks")
    p.add_argument("--out", required=True, help="output folder (created)")
    p.add_argument("--src", default="notebooks", help="notebooks folder (default: ./notebooks)")
    p.add_argument("--book", default="book", help="book sources: conf.py, index.md (./book)")
    p.add_argument("--readme", default="README.md", help="README page (default: ./README.md)")
    p.add_argument("--claims", default="data/results/claims.txt",
                   help="claims ledger page (default: ./data/results/claims.txt)")
    p.set_defaults(func=_handler)
