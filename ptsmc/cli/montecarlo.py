"""``python -m ptsmc montecarlo``: the controllers on randomly perturbed arms, one CSV line each."""

from __future__ import annotations

import sys

from ptsmc.cli.args import (
    UsageError,
    add_data_option,
    add_scenario_option,
    check_output,
    data_inputs,
    decimal,
    whole,
)

__all__ = ["register"]


def _handler(args) -> int:
    from ptsmc.analysis.robustness.montecarlo import monte_carlo_csv
    from ptsmc.problem.dataset import load_dataset

    if args.connect_timeout is not None and args.scheduler is None:
        raise UsageError("--connect-timeout needs --scheduler (it bounds the connection to a Dask "
                         "scheduler; a run here connects to nothing)")
    check_output(args.csv, "--csv", stdout=True, inputs=data_inputs(args.data))  # before the run
    to_stdout = args.csv == "-"
    summary = monte_carlo_csv(sys.stdout if to_stdout else args.csv, args.samples, seed=args.seed,
                              spread=args.spread, data=load_dataset(args.data),
                              controllers=args.controllers, scenario=args.scenario,
                              workers=args.workers, chunk=args.chunk, progress=not args.quiet,
                              scheduler=args.scheduler, connect_timeout=args.connect_timeout,
                              allow_large=args.allow_large)
    say = (lambda *a: print(*a, file=sys.stderr)) if to_stdout else print  # stdout is the CSV
    if not args.quiet:
        say(summary.format())
        failed = sum(summary.failed.values())
        say(f"wrote {'standard output' if to_stdout else args.csv}: {args.samples} samples x "
            f"{len(summary.controllers)} controllers ({failed} failed); chunks simulated in "
            f"{summary.elapsed:.2f} s of worker time")
    return 0


def _help_values() -> dict:
    """Return the defaults the help shows (imported only when it is shown)."""
    from ptsmc.analysis.robustness.distributed import CONNECT_TIMEOUT
    from ptsmc.analysis.robustness.montecarlo import DEFAULT_CHUNK

    return {"DEFAULT_CHUNK": DEFAULT_CHUNK, "CONNECT_TIMEOUT": CONNECT_TIMEOUT}


def register(subparsers) -> None:
    """Add the ``montecarlo`` sub-command to an argparse ``subparsers`` object.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``ArgumentParser.add_subparsers``.
    """
    from ptsmc.problem.names import COMPARED, CONTROLLER_NAMES

    p = subparsers.add_parser(
        "montecarlo", help="run the controllers on randomly perturbed arms, write metrics CSV",
        help_values=_help_values,
        description="Each sample draws m1, m2, L1, L2, v1, v2, p1, p2 uniformly within +-spread "
                    "of the data's plant (Table 2); every controller runs on it; one CSV line per "
                    "(sample, controller). Same seed, byte-identical file, whatever --workers, "
                    "--chunk or --scheduler.")
    p.add_argument("--samples", type=whole, required=True, help="number of perturbed arms (>= 1)")
    p.add_argument("--seed", type=whole, required=True, help="seed (>= 0)")
    p.add_argument("--spread", type=decimal, default=None,
                   help="relative half-width, in [0, 1) (default: the data folder's "
                        "montecarlo.toml, the paper's 10 %%)")
    p.add_argument("--controllers", default=",".join(COMPARED),
                   help=f"comma-separated names from {','.join(CONTROLLER_NAMES)}")
    add_scenario_option(p, default="nominal")
    p.add_argument("--workers", type=whole, default=None,
                   help="threads here (default: all cores), or worker processes with "
                        "--scheduler local")
    p.add_argument("--chunk", type=whole, default=None,
                   help="samples per chunk (default {DEFAULT_CHUNK} here; planned from "
                        "--samples and the workers on Dask)")
    p.add_argument("--scheduler", default=None,
                   help="run the chunks on Dask: 'local' (a LocalCluster here) or a scheduler "
                        "address such as tcp://host:8786; same file, byte for byte")
    p.add_argument("--connect-timeout", type=decimal, default=None,
                   help="seconds the whole connection to the Dask scheduler may take, handshake "
                        "included (with --scheduler; default {CONNECT_TIMEOUT:g})")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no summary")
    p.add_argument("--allow-large", action="store_true",
                   help="run even if the run is estimated beyond 1 h here "
                        "(ptsmc.analysis.robustness.montecarlo.MAX_RUN_SECONDS)")
    p.add_argument("--csv", required=True, help="output file, or - for standard output")
    add_data_option(p)
    p.set_defaults(func=_handler)
