"""Batch rows: one closed loop each (the real plant, a controller, a scenario)."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from ptsmc._util.validate import instance, nonnegative_int
from ptsmc.errors import InputError, InputTypeError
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
    its own nominal model. ``noise_stream`` (an integer >= 0) selects the noise realisation: rows
    with equal ``(seed, noise_stream)`` see identical noise (fair comparison of controllers).

    Raises
    ------
    InputTypeError
        ``plant``, ``controller`` or ``scenario`` of the wrong type, ``noise_stream`` not an
        integer.
    InputError
        ``noise_stream`` < 0.
    """

    plant: Plant
    controller: Controller
    scenario: Scenario
    noise_stream: int = 0

    def __post_init__(self):
        instance(self.plant, Plant, "plant")
        instance(self.controller, Controller, "controller")
        instance(self.scenario, Scenario, "scenario")
        object.__setattr__(self, "noise_stream", nonnegative_int(self.noise_stream, "noise_stream"))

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

    Raises
    ------
    InputTypeError
        ``nominal`` not a Plant; ``controllers`` or ``scenarios`` not a sequence (or dict) of
        Controller / Scenario objects (a name such as ``"proposed"`` is not one: look it up with
        :meth:`ptsmc.problem.dataset.Dataset.controller`); the message names the item.
    InputError
        ``controllers`` or ``scenarios`` empty.
    """
    instance(nominal, Plant, "nominal")
    cs = _objects(controllers, Controller, "controllers")
    ss = _objects(scenarios, Scenario, "scenarios")
    return [Row(sc.true_plant(nominal), c, sc) for c in cs for sc in ss]


def _objects(values, cls, name: str) -> list:
    """``values`` (a sequence, or a dict's values) as a non-empty list of ``cls`` instances."""
    if isinstance(values, Mapping):
        values = list(values.values())
    if isinstance(values, str | bytes) or not isinstance(values, Iterable):
        raise InputTypeError(f"{name} must be a sequence (or dict) of {cls.__name__}, got "
                             f"{type(values).__name__} {values!r}"[:200])
    items = list(values)
    if not items:
        raise InputError(f"{name} must hold at least one {cls.__name__}")
    for i, v in enumerate(items):
        if not isinstance(v, cls):
            raise InputTypeError(f"{name}[{i}] must be a {cls.__name__}, got "
                                 f"{type(v).__name__} {v!r}"[:200])
    return items
