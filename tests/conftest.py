"""Shared fixtures: the paper's parameter set (Table 2), the gains of data/gains.toml, the scenarios.

Fixtures build on each other: ``plant`` -> ``controllers`` (nominal model) -> ``rows``.
"""

from __future__ import annotations

import numpy as np
import pytest

from ptsmc.control.controllers import load_controllers
from ptsmc.model.plant import Plant, load_plant
from ptsmc.model.reference import Reference
from ptsmc.simulation.scenarios import load_scenarios
from ptsmc.simulation.simulate import Row


@pytest.fixture(scope="session")
def plant() -> Plant:
    """The Table 2 arm, read from data/plant.toml."""
    return load_plant()


@pytest.fixture(scope="session")
def controllers(plant) -> dict:
    """All controllers with the gains of data/gains.toml, model-based ones on the nominal plant."""
    return load_controllers(model=plant)


@pytest.fixture(scope="session")
def scenarios() -> dict:
    """The four scenarios of data/scenarios.toml."""
    return load_scenarios()


@pytest.fixture(scope="session")
def reference() -> Reference:
    """Eq. (67)."""
    return Reference()


@pytest.fixture(scope="session")
def proposed_row(plant, controllers, scenarios) -> Row:
    """The proposed law, eq. (8), on the nominal plant and reference."""
    return Row(plant, controllers["proposed"], scenarios["nominal"])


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

