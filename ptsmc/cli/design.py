"""``python -m ptsmc design``: certified gains of eq. (8) for the data folder's arm and hardware."""

from __future__ import annotations

import math
import sys
from pathlib import Path

from ptsmc.cli.args import (
    UsageError,
    add_data_option,
    check_output,
    data_inputs,
    decimal,
    pair_type,
    whole,
)

__all__ = ["register"]


def _handler(args) -> int:
    from ptsmc.analysis.design import DESIGN_FILE
    from ptsmc.audit.design_report import (
        GAINS_NAME,
        companion_files,
        companion_plan,
        design_comparison,
        design_for,
        format_report,
        report_json,
        write_design,
    )
    from ptsmc.errors import OutputError
    from ptsmc.problem.dataset import load_dataset, packaged_data_folder

    folder = packaged_data_folder() if args.data is None else Path(args.data)
    inputs = data_inputs(args.data) + [folder / DESIGN_FILE]
    check_output(args.out, "--out", inputs=inputs, make_folders=True)
    if Path(args.out).name != GAINS_NAME:
        raise OutputError(f"--out must name a file called {GAINS_NAME} (the file --data reads), "
                          f"got {args.out!r}")
    for name in companion_files(folder):  # the data folder's other files go beside it
        check_output(str(Path(args.out).parent / name), f"--out (its {name})", inputs=inputs,
                     make_folders=True)
    companion_plan(args.out, folder)      # refuses a folder that holds another arm's files
    if args.rate is not None and not (math.isfinite(args.rate) and args.rate > 0):
        raise UsageError(f"--rate must be a sample rate > 0 [Hz], got {args.rate!r}")
    if (args.rate is None) != (args.delay is None):
        given, missing = ("--rate", "--delay") if args.delay is None else ("--delay", "--rate")
        raise UsageError(f"{given} needs {missing}: a sampled controller states its rate [Hz] "
                         "and its computation delay (0 or 1 samples); give both or neither")
    if args.delay is not None and args.delay not in (0, 1):
        raise UsageError(f"--delay must be 0 or 1 (samples), got {args.delay}")
    for option, v in (("--error-box", args.error_box), ("--torque-limit", args.torque_limit)):
        if v is not None and not all(x > 0 for x in v):
            raise UsageError(f"{option} must be two numbers > 0, got {v[0]:g},{v[1]:g}")
    data = load_dataset(args.data)
    tell = (lambda msg: print(msg, file=sys.stderr, flush=True)) if sys.stderr.isatty() else None
    if tell:
        tell("ptsmc: designing (reaching LP, sampled loop, step limit, boundary-layer LMI)...")
    design = design_for(data, rate=args.rate, delay=args.delay, error_box=args.error_box,
                        torque_limit=args.torque_limit)
    if tell:
        tell("ptsmc: simulating the paper's gains and the design in every scenario...")
    report = design_comparison(data, design, seed=args.seed)
    written = write_design(args.out, design, data)
    report["wrote"] = [str(p) for p in written]
    if args.json:
        print(report_json(report))
        return 0
    print(format_report(report))
    print(f"\nwrote {', '.join(report['wrote'])}; run it with: python -m ptsmc simulate --data "
          f"{Path(args.out).parent} --controller proposed --scenario nominal --csv run.csv")
    return 0


def register(subparsers) -> None:
    """Add the ``design`` sub-command to an argparse ``subparsers`` object.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``ArgumentParser.add_subparsers``.
    """
    s = subparsers.add_parser(
        "design", help="design certified gains of eq. (8) for an arm and a controller; write "
                       "gains.toml",
        description="Chooses c, h (per joint), phi and kp of the proposed law for the data "
                    "folder's arm: h the least pair with which every state of the error box "
                    "reaches the boundary layer (Theorem 1's signed-M^-1 LP), phi the thinnest "
                    "layer whose sampled linear loop is stable at the rate and delay with the "
                    "gain margin of design.toml over the inertia box, within the torque limits "
                    "and the simulator's RK4 step limit; c and kp by the criteria of design.toml "
                    "(kp: the boundary-layer LMI's line search, which keeps the data folder's). "
                    "Prints each condition's margin and the design beside the data folder's gains "
                    "in the paper's scenarios and 'digital'. If no gains meet every condition, "
                    "one line says which fails and by how much (exit status 2). See "
                    "docs/design_command.md.")
    s.add_argument("--rate", type=decimal, default=None, metavar="HZ",
                   help="sample rate of the controller [Hz] (ZOH); default: the continuous-time "
                        "law (needs --delay)")
    s.add_argument("--delay", type=whole, default=None, metavar="SAMPLES",
                   help="computation delay, 0 or 1 samples (needs --rate)")
    s.add_argument("--error-box", type=pair_type("--error-box"), default=None, metavar="E,EDOT",
                   help="error box |e| <= E [rad], |e'| <= EDOT [rad/s] (default: the data "
                        "folder's thresholds.toml [error_box])")
    s.add_argument("--torque-limit", type=pair_type("--torque-limit"), default=None,
                   metavar="T1,T2", help="actuator limits [N m] (default: none stated)")
    s.add_argument("--seed", type=whole, default=0, help="noise seed of the compared runs")
    s.add_argument("--json", action="store_true", help="print the report as one JSON object")
    s.add_argument("--out", required=True, metavar="OUTDIR/gains.toml",
                   help="the gains file to write; the data folder's other files are copied "
                        "beside it where missing, so that --data OUTDIR runs the design")
    add_data_option(s)
    s.set_defaults(func=_handler)
