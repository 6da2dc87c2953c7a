"""Shared fixtures: the packaged dataset (Table 2, the gains of gains.toml, the scenarios).

Fixtures build on each other: ``dataset`` -> ``plant``, ``controllers`` (nominal model),
``scenarios``, ``reference`` -> ``rows``.

The suite runs in parallel (pytest-xdist, ``-n auto --dist loadfile`` in pyproject.toml): each
test module and each notebook runs on one worker, in order (nbval's cells share a kernel); the
tests that read the session's one ``reproduce`` run (``reproduced``) all live in
``test_reproduce.py``, so that run happens once. As the workers start, a background process compiles
the batch kernel into numba's disk cache (as :func:`ptsmc.simulation.simulate.precompile` does, the
lane loops of each gravity flag in their own process) holding the kernel's cache lock, so no worker
compiles it: a worker's first simulation waits for the lock, then loads the cache (about half a
second; with a warm cache the background process only loads it too).
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import PAPER

from ptsmc.problem.dataset import Dataset
from ptsmc.problem.plant import Plant
from ptsmc.problem.reference import Reference
from ptsmc.simulation.rows import Row

#: the long modules and notebooks, longest first: the parallel run hands them out first, in this
#: order, and the many short modules after them, so that neither worker is left with a long file
#: at the end (``--no-loadscope-reorder`` in pyproject.toml keeps the order).
_LONG_FILES = (
    "tests/audit/test_reproduce.py",
    "tests/analysis/test_distributed.py",
    "notebooks/02_scenario_simulations.ipynb",
    "notebooks/06_monte_carlo_robustness.ipynb",
    "notebooks/08_digital_implementation.ipynb",
    "notebooks/09_gain_design.ipynb",
    "tests/cli/test_design_cli.py",
    "tests/course/test_edition.py",
    "tests/cli/test_cli.py",
    "tests/architecture/test_packaging.py",
    "tests/analysis/test_lmi.py",
    "tests/figures/test_style.py",
    "notebooks/01_independent_joint_modelling.ipynb",
    "notebooks/05_hurwitz_and_gamma_verification.ipynb",
    "notebooks/03_lyapunov_proof_checks.ipynb",
    "tests/figures/test_paper.py",
    "tests/simulation/test_simulate.py",
    "notebooks/07_exercises.ipynb",
    "tests/simulation/test_pylaw.py",
    "tests/simulation/test_precompile.py",
)


#: the files that run no simulation (found by logging the kernel's callers), longest
#: first: handed out first, they keep both workers busy while the background process compiles the
#: batch kernel (see pytest_sessionstart). A file missing here only runs later.
_NO_KERNEL = (
    "notebooks/04_schur_complement_lmi.ipynb",
    "tests/course/test_book.py",
    "tests/course/test_book_api.py",
    "tests/simulation/test_vecmath.py",
    "tests/architecture/test_architecture.py",
    "tests/problem/test_plant.py",
    "tests/analysis/test_sdp.py",
    "tests/figures/test_audit.py",
    "tests/problem/test_strict_data.py",
    "tests/architecture/test_docstrings.py",
    "tests/simulation/test_streams.py",
    "tests/architecture/test_api.py",
    "tests/course/test_notebook_text.py",
    "tests/problem/test_controllers.py",
    "tests/_util/test_validate.py",
    "tests/problem/test_reference.py",
    "tests/architecture/test_packaging.py",
)


def pytest_collection_modifyitems(config, items):
    """Order the files: ``_NO_KERNEL``, then the long ones longest first (``_LONG_FILES``), then
    the rest; the order within a file is kept."""
    def key(item):
        path = item.nodeid.split("::", 1)[0]
        if path in _NO_KERNEL:
            return (0, _NO_KERNEL.index(path))
        if path in _LONG_FILES:
            return (1, _LONG_FILES.index(path))
        return (2, 0)

    items.sort(key=key)


_PRECOMPILE = """
import time
t0 = time.perf_counter()
from ptsmc.simulation._engine import cache, kernel
with cache.cache_lock():
    print("locked", flush=True)
    kernel.compile_kernel({n}, locked=True)
from ptsmc.simulation.floattext import float_rows
float_rows([[0.5]])  # the CSV float formatter, under the lock again (the kernel's waiters first)
print(f"{{time.perf_counter() - t0:.1f}}", flush=True)
"""


def pytest_sessionstart(session):
    """Compile the batch kernel for a parallel run in a background process (module docstring).

    The process takes the kernel's cache lock before this returns, so the workers start (and
    collect, and run what needs no kernel) while it compiles; a worker's first simulation waits
    for the lock and then loads the cached kernel.
    """
    import subprocess
    import sys

    config = session.config
    n = getattr(config.option, "numprocesses", None)
    if hasattr(config, "workerinput") or not isinstance(n, int) or n < 2 \
            or config.option.collectonly:
        return
    proc = subprocess.Popen([sys.executable, "-c", _PRECOMPILE.format(n=n)],
                            stdout=subprocess.PIPE, text=True)
    proc.stdout.readline()  # "locked" (or "" if it failed: the workers then compile themselves)
    config.stash[_PRECOMPILE_KEY] = proc


_PRECOMPILE_KEY = pytest.StashKey()


def pytest_configure(config):
    """On a parallel run's workers: yield the CPU to the background compile (nice +5).

    The compile is what the workers' first simulations wait for; the priority only counts against
    other processes, so once it has finished the workers run as before (their notebook kernels and
    subprocesses inherit it too).

    In every process of the run, SIGINT and SIGHUP get the dispositions a terminal gives: a shell
    that starts the suite in the background without job control (``nohup``, ``cmd &`` in a
    script) hands both over ignored, every process started from here would inherit that, and the
    tests that press Ctrl-C or hang up on a command would wait for it in vain.
    """
    import os
    import signal

    for sig, handler in ((signal.SIGINT, signal.default_int_handler),
                         (signal.SIGHUP, signal.SIG_DFL)):
        if signal.getsignal(sig) == signal.SIG_IGN:
            signal.signal(sig, handler)
    if hasattr(config, "workerinput") and hasattr(os, "nice"):
        os.nice(5)


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    """Wait for the background compile and report it (see :func:`pytest_sessionstart`): a short
    run on a fresh install still finishes the compile, which the next run then loads."""
    proc = config.stash.get(_PRECOMPILE_KEY, None)
    if proc is None:
        return
    out = proc.communicate()[0].strip()
    if proc.returncode == 0:
        terminalreporter.write_line(f"ptsmc: batch kernel compiled or loaded in {out} s, "
                                    "in the background while the workers started")
    else:
        terminalreporter.write_line(f"ptsmc: background kernel compile failed (status "
                                    f"{proc.returncode}); the workers compiled it themselves")


@pytest.fixture(scope="session")
def dataset() -> Dataset:
    """The packaged data set (``load_dataset()``)."""
    return PAPER


@pytest.fixture(scope="session")
def plant(dataset) -> Plant:
    """The Table 2 arm, read from plant.toml."""
    return dataset.plant


@pytest.fixture(scope="session")
def controllers(dataset) -> dict:
    """All controllers with the gains of gains.toml, model-based ones on the nominal plant."""
    return dict(dataset.controllers)


@pytest.fixture(scope="session")
def scenarios(dataset) -> dict:
    """Every scenario of scenarios.toml: the four of section 6 and [digital]."""
    return dict(dataset.scenarios)


@pytest.fixture(scope="session")
def reference(dataset) -> Reference:
    """Eq. (67), from scenarios.toml [reference]."""
    return dataset.reference


@pytest.fixture(scope="session")
def proposed_row(plant, controllers, scenarios) -> Row:
    """The proposed law, eq. (8), on the nominal plant and reference."""
    return Row(plant, controllers["proposed"], scenarios["nominal"])


@pytest.fixture(scope="session")
def paper_result(dataset):
    """The section 6 batch (4 compared controllers x 4 scenarios x 5 s, recorded), simulated once
    for the whole session (``ptsmc.audit.reproduce.paper_batch``)."""
    from ptsmc.audit.reproduce import paper_batch

    return paper_batch(dataset, seed=0)


@pytest.fixture(scope="session")
def reproduced(tmp_path_factory):
    """One ``python -m ptsmc reproduce --out ROOT`` run for the session: (root, written paths,
    captured stdout)."""
    import contextlib
    import io
    from pathlib import Path

    from ptsmc.cli.main import main

    root = tmp_path_factory.mktemp("reproduce")
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        status = main(["reproduce", "--out", str(root)])
    out = buf.getvalue()
    assert status == 0, out
    paths = [Path(line[len("wrote "):]) for line in out.splitlines() if line.startswith("wrote ")]
    return root, paths, out


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20160221)


@pytest.fixture(autouse=True)
def _no_global_state_change():
    """Fail a test that leaves numpy's error state changed."""
    err = np.geterr()
    yield
    assert np.geterr() == err, "test changed numpy's error state"

