"""``python -m ptsmc reproduce``: the paper's section 6 in one command.

Runs the four compared controllers x the four scenarios of section 6 (``Dataset.paper_scenarios``)
as one batch, prints the metrics table and writes it to ``OUT/data/results/metrics.csv``; the
steps in ``STEPS`` add the LMI summary (``lmi.json``), the claims ledger (``claims.txt``), the
paper's figures (``OUT/figures/``) and, apart from the paper's outputs, the four controllers on
the ``digital`` scenario of ``scenarios.toml`` (``metrics_digital.csv``). Only the paper's four
scenarios enter the paper's table, ledger and figures: a scenario added to ``scenarios.toml``
changes none of them (the ledger's extension finding on a sampled controller reads the
``digital`` scenario's control period and delay, nothing else).

Which outputs rerun byte for byte: ``metrics.csv``, ``metrics_digital.csv`` and ``claims.txt``
(deterministic simulations, seeded noise, numbers printed at fixed precision) and ``lmi.json``
(:func:`ptsmc.audit.lmi_report.lmi_record`: each number at a stated precision at which the SDP
solver's output is the same on every machine; the solver's matrices are not stored).
``OUT`` defaults to the repository when ptsmc runs from a source checkout
(:func:`source_checkout`); an installed ptsmc needs an explicit folder.
"""

from __future__ import annotations

import contextlib
import functools
import json
import os
import sys
import time
from pathlib import Path

from ptsmc._util.atomic import check_outputs, staged_outputs, write_bytes_atomic, write_text_atomic
from ptsmc._util.validate import integer
from ptsmc.errors import DataError, InputTypeError, OutputError, PtsmcError
from ptsmc.figures.catalogue import FIGURE_FORMATS, PAPER_FIGURES
from ptsmc.problem.controllers import COMPARED
from ptsmc.problem.dataset import Dataset, check_dataset, data_folder_inputs, load_dataset
from ptsmc.simulation.metrics import format_table, write_metrics_csv
from ptsmc.simulation.rows import make_rows
from ptsmc.simulation.simulate import precompile, simulate
from ptsmc.simulation.steps import DEFAULT_DT

__all__ = ["reproduce", "paper_batch", "digital_batch", "source_checkout", "figures_step",
           "STEPS", "DIGITAL_SCENARIO", "DIGITAL_SUBSTEPS"]

#: the scenario of ``scenarios.toml`` whose table reproduce writes beside the paper's
DIGITAL_SCENARIO = "digital"
#: RK4 steps per controller sample in that table: dt = control_period / 4, the step of notebook
#: 08's sampled runs (``ptsmc.analysis.digital.limit_cycle_run``)
DIGITAL_SUBSTEPS = 4


def source_checkout() -> Path | None:
    """Return the repository root when ptsmc is imported from a source checkout, else None.

    A checkout is recognised by ``pyproject.toml``, ``data/plant.toml`` and ``ptsmc/`` side by
    side above the imported package (an editable install); an installed wheel has none of these.

    Returns
    -------
    pathlib.Path or None
    """
    root = Path(__file__).resolve().parents[2]      # ptsmc/audit/reproduce.py -> the checkout
    ok = ((root / "pyproject.toml").is_file() and (root / "data" / "plant.toml").is_file()
          and (root / "ptsmc" / "audit" / "reproduce.py").is_file())
    return root if ok else None


def paper_batch(data: Dataset, seed: int = 0, dt: float | None = None, record_every: int = 1):
    """Simulate the 4 compared controllers x 4 scenarios of section 6 as one batch (16 rows).

    Parameters
    ----------
    data : Dataset
        Plant, gains and scenarios (:func:`ptsmc.problem.dataset.load_dataset`).
    seed : int
        Noise seed.
    dt : float, optional
        RK4 step [s]; default :data:`ptsmc.simulation.steps.DEFAULT_DT`.
    record_every : int
        Record every k-th step (0: metrics only).

    Returns
    -------
    SimulationResult
        Rows controller-major in the order of ``COMPARED`` x ``SCENARIO_NAMES``
        (:attr:`ptsmc.problem.dataset.Dataset.paper_scenarios`; any other scenario of the data is not
        simulated).
    """
    check_dataset(data)
    rows = make_rows([data.controller(c) for c in COMPARED],
                     list(data.paper_scenarios.values()), data.plant)
    kw = {} if dt is None else {"dt": dt}
    return simulate(rows, seed=seed, record_every=record_every, **kw)


def _scenario_of(data: Dataset, name: str):
    """Return the scenario ``name`` of ``data`` (DataError naming the table if it is missing)."""
    if name not in data.scenarios:
        raise DataError(f"{Path(data.folder) / 'scenarios.toml'}: missing the scenario table "
                        f"[{name}] (reproduce writes its metrics beside the paper's; the "
                        f"packaged data/scenarios.toml has one to copy)")
    return data.scenarios[name]


def _scenarios_run(data: Dataset) -> list:
    """Every scenario reproduce simulates: the paper's four, then the digital one (DataError)."""
    return [*data.paper_scenarios.values(), _scenario_of(data, DIGITAL_SCENARIO)]


def digital_batch(data: Dataset, seed: int = 0, scenario: str = DIGITAL_SCENARIO):
    """Simulate the 4 compared controllers on the ``digital`` scenario, metrics only.

    Not a result of the paper: the paper's controllers are continuous-time. The RK4 step is the
    scenario's control period / :data:`DIGITAL_SUBSTEPS` (the plant integrated finely between
    samples; :data:`~ptsmc.simulation.steps.DEFAULT_DT` for a continuous scenario). A run
    whose state leaves the simulator's bounds gets NaN metrics instead of stopping the others.

    Parameters
    ----------
    data : Dataset
        Plant, gains and scenarios; ``scenarios.toml`` must hold the table ``[digital]``.
    seed : int
        Noise seed (used where the scenario has feedback noise).
    scenario : str
        The scenario's name.

    Returns
    -------
    SimulationResult
        One row per controller of ``COMPARED``, no recorded trajectory.

    Raises
    ------
    DataError
        The data folder has no such scenario.
    """
    sc = _scenario_of(check_dataset(data), scenario)
    dt = sc.control_period / DIGITAL_SUBSTEPS if sc.sampled else DEFAULT_DT
    rows = make_rows([data.controller(c) for c in COMPARED], [sc], data.plant)
    return simulate(rows, seed=seed, dt=dt, record_every=0, on_failure="nan")


def _results(root: Path) -> Path:
    folder = root / "data" / "results"
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def _metrics_step(result, data, root: Path, say):
    path = write_metrics_csv(result, _results(root) / "metrics.csv")
    say(format_table(result))
    return [path]


def _digital_step(result, data, root: Path, say):
    """Write the digital scenario's metrics table: beside the paper's, never in it."""
    digital = digital_batch(data)
    path = write_metrics_csv(digital, _results(root) / "metrics_digital.csv")
    sc = digital.rows[0].scenario
    say(f"\nNot the paper's: scenario {sc.name!r} of scenarios.toml ({sc.description}; RK4 "
        f"dt = {digital.dt:g} s)")
    say(format_table(digital))
    return [path]


@functools.cache
def _lmi_summary(data: Dataset) -> dict:
    """Return the ``ptsmc lmi --json`` object for the data's gains (solved once per process)."""
    from ptsmc.audit.lmi_report import lmi_summary

    return lmi_summary(data.controller("proposed"), data.plant)


def _lmi_step(result, data, root: Path, say):
    from ptsmc.audit.lmi_report import format_summary, lmi_record

    out = lmi_record(_lmi_summary(data))
    path = write_text_atomic(_results(root) / "lmi.json", json.dumps(out, indent=1) + "\n")
    say(format_summary(out))
    return [path]


def _claims_step(result, data, root: Path, say):
    from ptsmc.audit.claims import paper_ledger
    from ptsmc.audit.ledger import Thresholds, format_ledger

    lmi = _lmi_summary(data)
    ledger = paper_ledger(data.plant, data.controllers, data.paper_scenarios, data.reference,
                          paper_lmi_status=lmi["paper"]["problem_status"], lmi=lmi, batch=result,
                          digital=_scenario_of(data, DIGITAL_SCENARIO),
                          thresholds=Thresholds.from_data(data.folder))
    text = format_ledger(ledger)
    path = write_text_atomic(_results(root) / "claims.txt", text + "\n")
    say("\n".join(line for line in text.splitlines() if line.startswith("summary of ")))
    return [path]


def figures_step(result, data, root: Path, say) -> list[Path]:
    """Write every paper figure into ``root/figures/``, one file per format (a ``reproduce`` step).

    Draws :data:`~ptsmc.figures.catalogue.PAPER_FIGURES` by
    :func:`ptsmc.figures.paper.save_paper_figures` in the formats of
    :data:`~ptsmc.figures.catalogue.FIGURE_FORMATS`; matplotlib is imported here, so that
    ``reproduce --no-figures`` runs without it.

    Parameters
    ----------
    result : SimulationResult
        The section 6 batch.
    data : Dataset
        The data it was simulated from.
    root : pathlib.Path
        Output root.
    say : callable
        Progress printer (unused: the paths are reported by ``reproduce``).

    Returns
    -------
    list of pathlib.Path
    """
    from ptsmc.figures.paper import save_paper_figures

    return save_paper_figures(result, Path(root) / "figures", data=data)


#: steps run after the batch: ``step(result, data, root, say) -> list of written paths``
STEPS = [_metrics_step, _lmi_step, _claims_step, figures_step, _digital_step]

#: the files each step writes, relative to the project root (checked before the run starts)
STEP_OUTPUTS = {
    _metrics_step: ["data/results/metrics.csv"],
    _lmi_step: ["data/results/lmi.json"],
    _claims_step: ["data/results/claims.txt"],
    figures_step: [f"figures/{f.stem}.{ext}" for f in PAPER_FIGURES.values()
                   for ext in FIGURE_FORMATS],
    _digital_step: ["data/results/metrics_digital.csv"],
}

#: the order in which the figure processes take the figures, by kind: the costly ones first
_KIND_ORDER = {"tracking": 0, "noise": 1, "schematic": 2}
#: what the figure processes draw from: the batch, its data and seed (set in each process)
_FIGURE_INPUT: dict = {}


def _figure_process_init(result, data, seed: int) -> None:
    """Give a figure process the batch it draws (inherited on fork, pickled on spawn)."""
    _FIGURE_INPUT.update(result=result, data=data, seed=seed)


def _render_figure(number: int) -> list[tuple[str, bytes]]:
    """Render paper figure ``number`` in a figure process: (file name, bytes) per format.

    The files are rendered by :func:`ptsmc.figures.paper.save_paper_figures` into a private
    temporary folder and read back; the parent writes them among its staged outputs.
    """
    import tempfile

    from ptsmc.figures.paper import save_paper_figures

    with tempfile.TemporaryDirectory(prefix="ptsmc-figure-") as tmp:
        paths = save_paper_figures(_FIGURE_INPUT["result"], tmp, data=_FIGURE_INPUT["data"],
                                   numbers=[number], seed=_FIGURE_INPUT["seed"])
        return [(p.name, p.read_bytes()) for p in paths]


def _start_figures(stack: contextlib.ExitStack, result, data, seed: int, processes: int) -> dict:
    """Start rendering every paper figure in ``processes`` processes; return number -> future.

    On POSIX the processes are forked from this one (the batch and the imported modules are
    shared, nothing is re-imported); elsewhere they are spawned. A figure is the same bytes
    whichever process draws it: matplotlib's Agg and PDF output depend only on the figure.
    """
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    method = "fork" if "fork" in multiprocessing.get_all_start_methods() and sys.platform != \
        "darwin" else "spawn"
    pool = ProcessPoolExecutor(processes, mp_context=multiprocessing.get_context(method),
                               initializer=_figure_process_init, initargs=(result, data, seed))
    stack.callback(pool.shutdown, wait=True, cancel_futures=True)
    # the costly ones first (time series of 5001 points, then noise, then the schematic), so no
    # process is left drawing a long figure alone at the end
    order = sorted(PAPER_FIGURES, key=lambda n: (_KIND_ORDER.get(PAPER_FIGURES[n].kind, 0), n))
    return {n: pool.submit(_render_figure, n) for n in order}


def _write_figures(futures: dict, root: Path) -> list[Path]:
    """Write the figures drawn in the other processes (staged, as the figure step writes)."""
    folder = Path(root) / "figures"
    folder.mkdir(parents=True, exist_ok=True)
    return [write_bytes_atomic(folder / name, data)
            for n in sorted(futures) for name, data in futures[n].result()]


def _progress_line(msg: str) -> None:
    """Progress on a terminal (stderr), so that stdout keeps only the results."""
    print(msg, file=sys.stderr, flush=True)


def _steps(figures: bool) -> list:
    if not isinstance(figures, bool):
        raise InputTypeError(f"figures must be True or False, got {figures!r}")
    return [step for step in STEPS if figures or step is not figures_step]


def output_paths(root, figures: bool = True) -> list[Path]:
    """Every file :func:`reproduce` writes under ``root``, in the order it writes them.

    ``figures=False``: without the figures (``reproduce --no-figures``).
    """
    return [Path(root) / rel for step in _steps(figures) for rel in STEP_OUTPUTS.get(step, ())]


def reproduce(out=None, quiet: bool = False, seed: int = 0,
              data: Dataset | None = None, figures: bool = True,
              processes: int | None = 1) -> list[Path]:
    """Run the section 6 batch and every step of :data:`STEPS`; write the outputs as one set.

    Every output location is checked first (:func:`ptsmc._util.atomic.check_outputs`: writable, not an
    input, not inside the package, no two outputs the same file). The outputs are then
    rendered to temporary files beside their targets and renamed only when every step has
    succeeded (:func:`ptsmc._util.atomic.staged_outputs`): a failure or an interrupt before that leaves
    every previous output untouched; a failure during the renames leaves the previous set plus
    complete new files, and the error says which.

    Parameters
    ----------
    out : str or pathlib.Path, optional
        Folder to write into: ``out/data/results/`` and ``out/figures/``. Default the
        repository (:func:`source_checkout`); required when ptsmc is installed.
    quiet : bool
        Print nothing.
    seed : int
        Noise seed.
    data : Dataset, optional
        Default the packaged data (:func:`ptsmc.problem.dataset.load_dataset`).
    figures : bool
        False: skip :func:`figures_step` (the tables, LMI summary and ledger
        only, in about a fifth of the time; ``reproduce --no-figures``). The figures already in
        ``out/figures/`` are left as they are.
    processes : int or None
        Processes that compile the kernel when numba's cache does not hold it yet
        (:func:`ptsmc.simulation.simulate.precompile`) and that draw the figures while this one
        writes the tables, the LMI summary and the ledger (None: 2 on a machine with two or more
        CPUs; 1: everything in this process). The figures are the same bytes either way. More
        than 1 starts other interpreters (the figures' are forked on POSIX), which may re-import
        a plain script's ``__main__``: call it under ``if __name__ == "__main__":`` (the command
        line does).

    Returns
    -------
    list of pathlib.Path

    Raises
    ------
    InputTypeError
        ``figures`` not a bool.
    InputError
        ``processes`` not None or an integer >= 1 (from :func:`precompile`).
    OutputError
        No ``out`` outside a source checkout, an output location refused (before any work), or
        a file that cannot be written.
    """
    steps = _steps(figures)
    if out is None:
        root = source_checkout()
        if root is None:
            raise OutputError("ptsmc is installed, not run from a source checkout: give the "
                              "folder to write the results and figures into (reproduce --out DIR)")
    else:
        root = Path(out)
    data = load_dataset() if data is None else data
    _scenarios_run(data)  # a missing scenario table fails here, before any work
    from ptsmc.audit.ledger import Thresholds

    Thresholds.from_data(data.folder)  # and so does a bad thresholds.toml
    say = (lambda *a: None) if quiet else print
    check_outputs([("--out", p) for p in output_paths(root, figures)],
                  inputs=data_folder_inputs(data.folder), make_folders=True)
    tell = _progress_line if not quiet and sys.stderr.isatty() else (lambda msg: None)
    tell("reproduce: loading the compiled kernel (a fresh environment compiles it first: about "
         "11 s on two cores, 17 s on one)")
    n_proc = min(2, os.cpu_count() or 1) if processes is None else \
        integer(processes, "processes", 1)
    precompile(n_proc)
    tell("reproduce: simulating the section 6 batch")
    t0 = time.perf_counter()
    result = paper_batch(data, seed=seed)
    say(f"simulated {len(result.rows)} closed loops x {result.t[-1]:g} s "
        f"(RK4, dt = {result.dt:g} s) in {time.perf_counter() - t0:.2f} s")
    try:
        with contextlib.ExitStack() as stack:
            # the figure processes start before the outputs are staged: they write nothing
            drawn = _start_figures(stack, result, data, seed, n_proc) \
                if figures_step in steps and n_proc > 1 else None
            with staged_outputs() as written:
                for k, step in enumerate(steps):
                    tell(f"reproduce: step {k + 1}/{len(steps)}: {step.__name__.strip('_')}")
                    if step is figures_step and drawn is not None:
                        _write_figures(drawn, root)
                    else:
                        step(result, data, root, say)
    except PtsmcError as exc:
        if not written:  # failed before any rename: say so, keep the error's type
            exc.args = (f"{exc.args[0] if exc.args else exc}; no output was replaced "
                        f"(every file keeps its previous content)", *exc.args[1:])
        raise
    for p in written:
        say(f"wrote {p}")
    return list(written)
