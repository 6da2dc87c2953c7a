"""Batch rows: one closed loop each (the real plant, a controller, a scenario)."""

from __future__ import annotations

from dataclasses import dataclass

from ptsmc.errors import InputError
from ptsmc.problem.controllers import Controller
from ptsmc.problem.plant import Plant
from ptsmc.problem.scenario import Scenario

__all__ = [
    "Row",
    "make_rows",
]


@dataclass(frozen=True)
class Row:
    """One closed loop of a batch: the real plant, the controller and the scenario.

    ``plant`` is the arm as it really is (already perturbed for scenario 1); the controller keeps
    its own nominal model. ``noise_stream`` selects the noise realisation: rows with equal
    ``(seed, noise_stream)`` see identical noise (fair comparison of controllers).
    """

    plant: Plant
    controller: Controller
    scenario: Scenario
    noise_stream: int = 0

    def __post_init__(self):
        if not isinstance(self.plant, Plant):
            raise ValueError(f"plant must be a Plant, got {type(self.plant).__name__}")
        if not isinstance(self.controller, Controller):
            raise ValueError(f"controller must be a Controller, got {type(self.controller).__name__}")
        if not isinstance(self.scenario, Scenario):
            raise ValueError(f"scenario must be a Scenario, got {type(self.scenario).__name__}")

    @property
    def label(self) -> str:
        """``"controller/scenario"``, e.g. ``"proposed/noise"`` (used in messages)."""
        return f"{self.controller.name}/{self.scenario.name}"


def make_rows(controllers, scenarios, nominal: Plant) -> list[Row]:
    """Every controller x scenario combination, the plant perturbed as each scenario says.

    Parameters
    ----------
    controllers : sequence of Controller (or dict name -> Controller)
        The laws.
    scenarios : sequence of Scenario (or dict name -> Scenario)
        The test conditions.
    nominal : Plant
        The nominal arm (``load_dataset().plant``); each row's plant is
        ``scenario.true_plant(nominal)``.

    Returns
    -------
    list of Row
        Controller-major order.
    """
    if not isinstance(nominal, Plant):
        raise InputError(f"nominal must be a Plant, got {type(nominal).__name__}")
    cs = list(controllers.values()) if isinstance(controllers, dict) else list(controllers)
    ss = list(scenarios.values()) if isinstance(scenarios, dict) else list(scenarios)
    return [Row(sc.true_plant(nominal), c, sc) for c in cs for sc in ss]
