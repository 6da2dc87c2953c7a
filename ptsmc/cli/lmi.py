"""``python -m ptsmc lmi``: the paper's LMI, its free-X relaxation and the verified design."""

from __future__ import annotations

import json
import sys

from ptsmc.cli.args import add_data_option, decimal, parse_pair

__all__ = ["register"]


def _handler(args) -> int:
    from ptsmc.audit.lmi_report import format_summary, lmi_summary
    from ptsmc.problem.controllers import ProposedController
    from ptsmc.problem.dataset import load_dataset

    data = load_dataset(args.data)
    law = data.controller("proposed")
    gains = {"kp": law.kp, "h": law.h, "c": law.c, "phi": law.phi}
    for key in ("kp", "h", "c"):
        text = getattr(args, key)
        if text is not None:
            gains[key] = parse_pair(text, f"--{key}")
    if args.phi is not None:
        gains["phi"] = args.phi
    tell = (lambda msg: print(msg, file=sys.stderr, flush=True)) if sys.stderr.isatty() else None
    out = lmi_summary(ProposedController(**gains), data.plant, eps=args.eps, solver=args.solver,
                      progress=tell)
    if args.json:
        print(json.dumps(out))
        return 0
    print(format_summary(out, eps=args.eps))
    return 0


def register(subparsers) -> None:
    """Add the ``lmi`` sub-command to an argparse ``subparsers`` object.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``ArgumentParser.add_subparsers``.
    """
    s = subparsers.add_parser("lmi", help="paper LMI audit and verified boundary-layer design",
                              description="The gains default to the proposed law's of the data "
                                          "folder (gains.toml [proposed]), the inertia box to its "
                                          "plant (plant.toml); --kp, --h, --c, --phi override.")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.add_argument("--eps", type=decimal, default=1e-6, help="strictness margin (> 0)")
    s.add_argument("--solver", default="cvxopt", help="picos solver (default cvxopt)")
    s.add_argument("--kp", default=None, help="KP1,KP2 (default: the data's)")
    s.add_argument("--h", default=None, help="H1,H2 (default: the data's)")
    s.add_argument("--c", default=None, help="C1,C2 (default: the data's)")
    s.add_argument("--phi", type=decimal, default=None, help="boundary layer (default: the data's)")
    add_data_option(s)
    s.set_defaults(func=_handler)
