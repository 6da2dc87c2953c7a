"""``python -m ptsmc simulate``: one controller in one scenario, every step written to a CSV."""

from __future__ import annotations

import sys

from ptsmc.cli.args import (
    add_data_option,
    add_scenario_option,
    check_output,
    data_inputs,
    decimal,
    pair_type,
    whole,
)

__all__ = ["register"]


def _handler(args) -> int:
    from ptsmc._util.validate import check_steps
    from ptsmc.problem.dataset import check_plausible_overrides, load_dataset
    from ptsmc.simulation.simulate import simulate_named, write_csv
    from ptsmc.simulation.steps import DEFAULT_DT

    check_output(args.csv, "--csv", stdout=True, inputs=data_inputs(args.data))
    data = load_dataset(args.data)
    # overrides meet the bounds of the data files (--duration: the RK4 step count bounds it)
    for key in ("q0", "dq0"):
        check_plausible_overrides({key: getattr(args, key)}, data, where=f"--{key}")
    duration = data.scenario(args.scenario).duration if args.duration is None else args.duration
    dt = DEFAULT_DT if args.dt is None else args.dt
    check_steps(duration, dt, ("--duration", "--dt"))  # the CSV holds every step
    if sys.stderr.isatty() and duration / dt > 1e6:  # a long run: say so before it starts
        print(f"ptsmc: simulating {duration / dt:,.0f} RK4 steps and writing every one...",
              file=sys.stderr, flush=True)
    result = simulate_named(data, args.controller, args.scenario, duration=args.duration,
                            dt=args.dt, q0=args.q0, dq0=args.dq0, seed=args.seed)
    path = write_csv(sys.stdout if args.csv == "-" else args.csv, result)
    if args.csv != "-":  # with --csv - stdout is the CSV: nothing else goes there
        print(f"wrote {path}")
    return 0


def _help_values() -> dict:
    """Return the defaults the help shows (imported only when it is shown)."""
    from ptsmc.simulation.steps import DEFAULT_DT

    return {"DEFAULT_DT": DEFAULT_DT}


def register(subparsers) -> None:
    """Add the ``simulate`` sub-command to an argparse ``subparsers`` object.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``ArgumentParser.add_subparsers``.
    """
    from ptsmc.problem.names import CONTROLLER_NAMES

    s = subparsers.add_parser("simulate", help="simulate one controller in one scenario, write a CSV",
                              help_values=_help_values)
    s.add_argument("--controller", required=True, choices=CONTROLLER_NAMES)
    add_scenario_option(s, required=True)
    s.add_argument("--duration", type=decimal, default=None, help="[s], default the scenario's")
    s.add_argument("--dt", type=decimal, default=None, help="RK4 step [s], default {DEFAULT_DT:g}")
    s.add_argument("--q0", type=pair_type("--q0"), default=None,
                   help="initial angles Q1,Q2 [rad], default the scenario's")
    s.add_argument("--dq0", type=pair_type("--dq0"), default=None,
                   help="initial velocities W1,W2 [rad/s], default the scenario's")
    s.add_argument("--seed", type=whole, default=0, help="noise seed (scenario noise)")
    s.add_argument("--csv", required=True, help="output file, or - for standard output")
    add_data_option(s)
    s.set_defaults(func=_handler)
