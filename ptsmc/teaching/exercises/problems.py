"""The problem data of the exercises that use the paper's arm, gains and scenarios.

The Table 2 arm, the Remark 3 gains, the scenarios and the reference of eq. (67) come from the
packaged data set (``data/``), loaded once per process; nothing of the paper is typed here.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

from ptsmc.control.controllers import Controller, ProposedController
from ptsmc.model.plant import Plant
from ptsmc.model.reference import Reference

__all__ = ["PaperData", "paper_data", "remark3_gains"]


@dataclass(frozen=True)
class PaperData:
    """The paper's data set as the exercises use it (the attributes of ``ptsmc.dataset``)."""

    plant: Plant
    controllers: dict
    scenarios: dict
    reference: Reference


@functools.lru_cache(maxsize=1)
def paper_data() -> PaperData:
    """The packaged Table 2 data set: plant, controllers (gains.toml), scenarios, reference."""
    try:  # issue 9's single loader, once it is on main
        from ptsmc.dataset import load_dataset
    except ImportError:  # pragma: no cover - until then, the per-file loaders
        from ptsmc.control.controllers import load_controllers
        from ptsmc.model.plant import load_plant
        from ptsmc.simulation.scenarios import load_scenarios

        plant = load_plant()
        return PaperData(plant=plant, controllers=load_controllers(model=plant),
                         scenarios=load_scenarios(), reference=Reference())
    ds = load_dataset()
    return PaperData(plant=ds.plant, controllers=dict(ds.controllers),
                     scenarios=dict(ds.scenarios), reference=ds.reference)


def remark3_gains() -> dict:
    """The proposed law's gains of Remark 3 as a dict ``kp, h, c`` (pairs) and ``phi`` (float)."""
    ctrl: Controller = paper_data().controllers["proposed"]
    if not isinstance(ctrl, ProposedController):  # pragma: no cover - data files are validated
        raise TypeError("the data set's 'proposed' controller is not a ProposedController")
    return {"kp": tuple(float(v) for v in ctrl.kp), "h": tuple(float(v) for v in ctrl.h),
            "c": tuple(float(v) for v in ctrl.c), "phi": float(ctrl.phi)}
