"""Arguments the robustness studies share: controller names, a scenario by name, a joint number."""

from __future__ import annotations

from collections.abc import Iterable

from ptsmc.errors import InputError
from ptsmc.problem.controllers import CONTROLLER_NAMES
from ptsmc.problem.dataset import Dataset, check_dataset
from ptsmc.problem.scenario import Scenario

__all__ = ["controller_names", "scenario_of"]


def controller_names(names) -> tuple[str, ...]:
    """Return distinct controller names from a comma-separated string or a sequence.

    Parameters
    ----------
    names : str or iterable of str
        Names of :data:`ptsmc.problem.names.CONTROLLER_NAMES` (``"proposed,ctc"`` or
        ``["proposed", "ctc"]``).

    Returns
    -------
    tuple of str

    Raises
    ------
    InputError
        Not a string or a sequence, empty, an unknown name (the message lists the valid ones), or
        a name given twice.
    """
    if isinstance(names, str):
        names = [n.strip() for n in names.split(",")]
    if not isinstance(names, Iterable):
        raise InputError(f"controllers must be a comma-separated string or a sequence of names "
                         f"from {', '.join(CONTROLLER_NAMES)}, got {names!r}")
    names = tuple(names)
    if not names:
        raise InputError(f"controllers must name at least one of {', '.join(CONTROLLER_NAMES)}")
    bad = [n for n in names if n not in CONTROLLER_NAMES]
    if bad:
        raise InputError(f"unknown controller(s) {', '.join(map(repr, bad))}; "
                         f"choose from {', '.join(CONTROLLER_NAMES)}")
    if len(set(names)) != len(names):
        raise InputError(f"controllers must be distinct, got {', '.join(names)}")
    return names


def scenario_of(scenario, data: Dataset) -> Scenario:
    """Return ``scenario`` itself, or the scenario of that name in ``data``.

    Parameters
    ----------
    scenario : Scenario or str
        A scenario, or the name of a table of ``data``'s ``scenarios.toml``.
    data : Dataset
        Where a name is looked up (:meth:`ptsmc.problem.dataset.Dataset.scenario`).

    Returns
    -------
    Scenario

    Raises
    ------
    InputError
        An unknown name (the message lists the data set's names).
    """
    if isinstance(scenario, Scenario):
        return scenario
    return check_dataset(data).scenario(scenario)
