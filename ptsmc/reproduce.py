"""``python -m ptsmc reproduce``: the paper's section 6 in one command.

Runs the four controllers x four scenarios as one batch, prints the metrics table and writes it to
``data/results/metrics.csv``; the steps in ``STEPS`` add the LMI summary (``lmi.json``), the claims
ledger (``claims.txt``) and the paper's figures (``figures/``).
"""

from __future__ import annotations

import functools
import json
import sys
import time
from pathlib import Path

import numpy as np

from ptsmc._config import DATA_DIR, data_path
from ptsmc._io import check_outputs, staged_outputs, write_text_atomic
from ptsmc.control.controllers import load_controllers
from ptsmc.errors import PtsmcError
from ptsmc.model.plant import load_plant
from ptsmc.simulation.metrics import format_table, write_metrics_csv
from ptsmc.simulation.scenarios import SCENARIO_NAMES, load_scenarios
from ptsmc.simulation.simulate import make_rows, simulate
from ptsmc.teaching.plots import PAPER_FIGURES, figures_step

__all__ = ["reproduce", "paper_batch", "COMPARED"]

#: the controllers compared in section 6, in the paper's order
COMPARED = ("proposed", "ctc", "smc", "pdsmc")


def paper_batch(seed: int = 0, dt: float | None = None, record_every: int = 1):
    """Simulate the 4 controllers x 4 scenarios of section 6 as one batch (16 rows)."""
    nominal = load_plant()
    ctrls = load_controllers(model=nominal)
    scens = load_scenarios()
    rows = make_rows([ctrls[c] for c in COMPARED], [scens[s] for s in SCENARIO_NAMES], nominal)
    kw = {} if dt is None else {"dt": dt}
    return simulate(rows, seed=seed, record_every=record_every, **kw)


def _metrics_step(result, root: Path, say):
    path = write_metrics_csv(result, root / "data" / "results" / "metrics.csv")
    say(format_table(result))
    return [path]


@functools.cache
def _lmi_summary() -> dict:
    """The ``ptsmc lmi --json`` object for the paper's gains (solved once per process)."""
    from ptsmc.cli.lmi import lmi_summary

    return lmi_summary()


def _lmi_step(result, root: Path, say):
    from ptsmc.cli.lmi import format_summary

    out = _lmi_summary()
    path = root / "data" / "results" / "lmi.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(path, json.dumps(out, indent=1) + "\n")
    say(format_summary(out))
    return [path]


def _claims_step(result, root: Path, say):
    from ptsmc.analysis.claims import build_ledger, format_ledger
    from ptsmc.analysis.theorem1 import condition18_grid, condition18_runs

    law = result.rows[result.index("proposed", "nominal")].controller
    h_min = condition18_grid(load_plant(), h=law.h, kp=law.kp, c=law.c).h_required
    h_obs = max(float(np.max(r.h_required)) for r in condition18_runs(result).values())
    ledger = build_ledger(result, paper_lmi_status=_lmi_summary()["paper"]["problem_status"],
                          h_min=float(np.max(h_min)), h_paper=float(min(law.h)),
                          h_min_observed=h_obs)
    text = format_ledger(ledger)
    path = root / "data" / "results" / "claims.txt"
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(path, text + "\n")
    say(text.splitlines()[-1])
    return [path]


#: steps run after the batch: ``step(result, root, say) -> list of written paths``
STEPS = [_metrics_step, _lmi_step, _claims_step, figures_step]

#: the files each step writes, relative to the project root (checked before the run starts)
STEP_OUTPUTS = {
    _metrics_step: ["data/results/metrics.csv"],
    _lmi_step: ["data/results/lmi.json"],
    _claims_step: ["data/results/claims.txt"],
    figures_step: [f"figures/{f.filename}" for f in PAPER_FIGURES.values()],
}

#: what reproduce reads: no output may resolve to one of these
INPUTS = ("plant.toml", "gains.toml", "scenarios.toml")


def _progress_line(msg: str) -> None:
    """Progress on a terminal (stderr), so that stdout keeps only the results."""
    print(msg, file=sys.stderr, flush=True)


def output_paths(root) -> list[Path]:
    """Every file :func:`reproduce` writes under ``root`` (in the order it writes them)."""
    return [Path(root) / rel for step in STEPS for rel in STEP_OUTPUTS.get(step, ())]


def reproduce(out=None, quiet: bool = False, seed: int = 0) -> list[Path]:
    """Run the batch and every step; write the outputs as one set; return the written paths.

    Every output location is checked first (:func:`ptsmc._io.check_outputs`: writable, not an
    input, not inside the package, no two outputs the same file). The outputs are then
    rendered to temporary files beside their targets and renamed only when every step has
    succeeded (:func:`ptsmc._io.staged_outputs`): a failure or an interrupt before that leaves
    every previous output untouched; a failure during the renames leaves the previous set plus
    complete new files, and the error says which.

    Raises
    ------
    OutputError
        An output location is refused (before any work), or a file cannot be written.
    """
    root = DATA_DIR.parent if out is None else Path(out)
    say = (lambda *a: None) if quiet else print
    check_outputs([("--out", p) for p in output_paths(root)],
                  inputs=[data_path(n) for n in INPUTS], make_folders=True)
    tell = _progress_line if not quiet and sys.stderr.isatty() else (lambda msg: None)
    tell("reproduce: simulating the section 6 batch (a fresh environment first compiles the "
         "kernel, about 8 s)")
    t0 = time.perf_counter()
    result = paper_batch(seed=seed)
    say(f"simulated {len(result.rows)} closed loops x {result.t[-1]:g} s "
        f"(RK4, dt = {result.dt:g} s) in {time.perf_counter() - t0:.2f} s")
    try:
        with staged_outputs() as written:
            for k, step in enumerate(STEPS):
                tell(f"reproduce: step {k + 1}/{len(STEPS)}: {step.__name__.strip('_')}")
                step(result, root, say)
    except PtsmcError as exc:
        if not written:  # failed before any rename: say so, keep the error's type
            exc.args = (f"{exc.args[0] if exc.args else exc}; no output was replaced "
                        f"(every file keeps its previous content)", *exc.args[1:])
        raise
    for p in written:
        say(f"wrote {p}")
    return list(written)
