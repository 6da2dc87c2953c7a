"""Shared fixtures: the packaged dataset (Table 2, the gains of gains.toml, the scenarios).

Fixtures build on each other: ``dataset`` -> ``plant``, ``controllers`` (nominal model),
``scenarios``, ``reference`` -> ``rows``.

The suite runs in parallel (pytest-xdist, ``-n auto --dist loadfile`` in pyproject.toml): each
test module and each notebook runs on one worker, in order (nbval's cells share a kernel); the
tests that read the session's one ``reproduce`` run (``reproduced``) all live in
``test_reproduce.py``, so that run happens once. Before the workers start, the controller compiles the
batch kernel into numba's disk cache (:func:`ptsmc.simulation.simulate.precompile`, the lane loops
of each gravity flag in their own process), so no worker compiles it; with a warm cache this only
loads it (about a second).
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import PAPER

from ptsmc.dataset import Dataset
from ptsmc.model.plant import Plant
from ptsmc.model.reference import Reference
from ptsmc.simulation.simulate import Row

#: seconds each long module or notebook takes (measured, 2 workers on the idle 2-core machine,
#: 2026-12-15); the parallel run hands them out first, longest first, and the many short modules
#: after them, so that neither worker is left with a long file at the end. Only the order of the
#: files depends on these numbers (``--no-loadscope-reorder`` in pyproject.toml keeps it).
_LONG_FILES = {
    "notebooks/06_monte_carlo_robustness.ipynb": 24.5,
    "tests/test_edition.py": 20.3,
    "tests/test_reproduce.py": 19.2,
    "notebooks/05_scenario_simulations.ipynb": 11.8,
    "notebooks/08_digital_implementation.ipynb": 11.0,
    "tests/test_dataset.py": 10.3,
    "tests/test_distributed.py": 7.8,
    "notebooks/03_schur_complement_lmi.ipynb": 7.1,
    "tests/test_precompile.py": 6.7,
    "notebooks/07_exercises.ipynb": 6.0,
    "tests/test_plots.py": 5.1,
    "tests/test_lmi.py": 4.9,
    "tests/test_cli.py": 4.9,
    "notebooks/01_independent_joint_modelling.ipynb": 4.8,
    "notebooks/04_hurwitz_and_gamma_verification.ipynb": 4.8,
    "tests/test_book.py": 4.6,
    "notebooks/02_lyapunov_proof_checks.ipynb": 4.2,
}


def pytest_collection_modifyitems(config, items):
    """Put the long files first, longest first (see ``_LONG_FILES``); order within a file kept."""
    items.sort(key=lambda item: -_LONG_FILES.get(item.nodeid.split("::", 1)[0], 0.0))


def pytest_sessionstart(session):
    """Precompile the batch kernels once for a parallel run (see the module docstring)."""
    config = session.config
    n = getattr(config.option, "numprocesses", None)
    if hasattr(config, "workerinput") or not isinstance(n, int) or n < 2 \
            or config.option.collectonly:
        return
    from ptsmc.simulation.simulate import precompile

    seconds = precompile(processes=n)
    reporter = config.pluginmanager.get_plugin("terminalreporter")
    if reporter is not None:
        reporter.write_line(f"ptsmc: batch kernel compiled or loaded in {seconds:.1f} s")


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
    for the whole session (``ptsmc.reproduce.paper_batch``)."""
    from ptsmc.reproduce import paper_batch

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
    """Fail a test that leaves numpy's error state or numba's thread count changed."""
    import numba

    err = np.geterr()
    threads = numba.get_num_threads()
    yield
    assert np.geterr() == err, "test changed numpy's error state"
    assert numba.get_num_threads() == threads, "test changed numba's thread count"

