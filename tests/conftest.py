"""Shared fixtures: the packaged dataset (Table 2, the gains of gains.toml, the scenarios).

Fixtures build on each other: ``dataset`` -> ``plant``, ``controllers`` (nominal model),
``scenarios``, ``reference`` -> ``rows``.

The suite runs in parallel (pytest-xdist, ``-n auto --dist loadfile`` in pyproject.toml): each
test module and each notebook runs on one worker, in order (nbval's cells share a kernel); the
tests that read the session's one ``reproduce`` run (``reproduced``) all live in
``test_reproduce.py``, so that run happens once. Before the workers start, the controller compiles the
batch kernel of every (law, gravity) pair into numba's disk cache, one pair per process
(:func:`ptsmc.simulation.simulate.precompile`), so no two workers compile the same kernel; with a
warm cache this only loads it (about a second).
"""

from __future__ import annotations

import time

import numpy as np
import pytest
from helpers import PAPER

from ptsmc.dataset import Dataset
from ptsmc.model.plant import Plant
from ptsmc.model.reference import Reference
from ptsmc.simulation.simulate import Row


def pytest_sessionstart(session):
    """Precompile the batch kernels once for a parallel run (see the module docstring)."""
    config = session.config
    n = getattr(config.option, "numprocesses", None)
    if hasattr(config, "workerinput") or not isinstance(n, int) or n < 2 \
            or config.option.collectonly:
        return
    from ptsmc.simulation.simulate import precompile

    t0 = time.perf_counter()
    precompile(processes=n)
    reporter = config.pluginmanager.get_plugin("terminalreporter")
    if reporter is not None:
        reporter.write_line(f"ptsmc: batch kernels compiled or loaded in {time.perf_counter() - t0:.1f} s "
                            f"({n} processes)")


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

