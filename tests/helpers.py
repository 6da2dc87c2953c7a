"""Helpers shared by test modules (not fixtures).

``PAPER`` is the packaged dataset (Table 2, eq. (67), Remark 3, section 6). The ``*_with``
builders make a law or scenario that differs from the paper's in the given fields only, so a test
states what it changes and nothing of the paper is typed here.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from ptsmc.problem.controllers import (
    ComputedTorqueController,
    PDSMCController,
    ProposedController,
    SlidingModeController,
)
from ptsmc.problem.dataset import load_dataset, packaged_data_folder
from ptsmc.problem.plant import Plant
from ptsmc.problem.reference import Reference
from ptsmc.problem.scenario import Scenario

#: the repository's root folder (the checkout the tests run in)
ROOT_DIR = Path(__file__).resolve().parent.parent
#: the packaged data set (the paper's numbers)
PAPER = load_dataset()


def _fields(obj, drop=()) -> dict:
    return {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj) if f.name not in drop}


def plant_with(**changes) -> Plant:
    """The Table 2 plant with ``changes``."""
    return Plant(**{**_fields(PAPER.plant), **changes})


def reference_with(**changes) -> Reference:
    """Eq. (67) with the paper's parameters except ``changes``."""
    return Reference(**{**_fields(PAPER.reference), **changes})


def proposed_with(**changes) -> ProposedController:
    """The proposed law with the Remark 3 gains except ``changes``."""
    return ProposedController(**{**_fields(PAPER.controllers["proposed"]), **changes})


def ctc_with(**changes) -> ComputedTorqueController:
    """CTC with the gains of gains.toml (nominal model Table 2) except ``changes``."""
    return ComputedTorqueController(**{**_fields(PAPER.controllers["ctc"]), **changes})


def smc_with(**changes) -> SlidingModeController:
    """SMC with the gains of gains.toml (nominal model Table 2) except ``changes``."""
    return SlidingModeController(**{**_fields(PAPER.controllers["smc"]), **changes})


def pdsmc_with(**changes) -> PDSMCController:
    """PD-SMC with the gains of gains.toml except ``changes``."""
    return PDSMCController(**{**_fields(PAPER.controllers["pdsmc"]), **changes})


def scenario_with(name: str = "test", **changes) -> Scenario:
    """A scenario with the nominal scenario's required fields (duration, q0, ..., reference) and
    no perturbation, noise or disturbance, except ``changes``."""
    nom = PAPER.scenarios["nominal"]
    base = {k: getattr(nom, k) for k in ("noise_hold", "duration", "q0", "dq0", "transient",
                                         "reference")}
    return Scenario(name=name, **{**base, **changes})


def data_file_with(name: str, table: str, key: str, value: str | None) -> str:
    """The text of the real ``data/<name>`` with ``key`` of ``[table]`` set to ``value``
    (a TOML literal) or, with ``value=None``, deleted: a complete file with one change."""
    out, current, done = [], None, False
    for line in (packaged_data_folder() / name).read_text().splitlines():
        s = line.strip()
        if s.startswith("[") and s.endswith("]"):
            current = s[1:-1]
        elif current == table and s.split("=")[0].strip() == key and "=" in s:
            done = True
            if value is not None:
                out.append(f"{key} = {value}")
            continue
        out.append(line)
    if not done:
        raise KeyError(f"{name} has no key {key} in [{table}]")
    return "\n".join(out) + "\n"
