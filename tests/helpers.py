"""Helpers shared by test modules (not fixtures).

``PAPER`` is the packaged dataset (Table 2, eq. (67), Remark 3, section 6). The ``*_with``
builders make a law or scenario that differs from the paper's in the given fields only, so a test
states what it changes and nothing of the paper is typed here. ``mentions`` is the ``match=`` of
a ``pytest.raises``: the facts an error message must state, not its whole sentence.
"""

from __future__ import annotations

import dataclasses
import re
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


def mentions(*facts: str) -> str:
    """A ``pytest.raises(..., match=...)`` pattern: the message states each of ``facts``.

    Each fact is literal text (no regex), found anywhere in the message, in any order; a fact
    that starts (ends) with a letter, digit or ``_`` must start (end) a word or number there, so
    ``"t"`` is the argument ``t``, not the t of "must", and ``"0.5"`` is not part of ``0.55`` nor
    ``"1"`` of ``1.5``. A test names what the message is for (the argument, file, table or key;
    the allowed range; the bad value), so the wording can change but a message that stops naming
    the argument fails::

        with pytest.raises(InputError, match=mentions("m1", "> 0", "-2.0")):
            plant_with(m1=-2.0)
    """
    if not facts:
        raise ValueError("mentions() needs at least one fact")
    looks = []
    for fact in facts:
        pattern = re.escape(fact)
        if re.match(r"\w", fact):
            pattern = r"(?<!\w)(?<!\d\.)" + pattern
        if re.search(r"\w\Z", fact):
            pattern += r"(?!\w|\.\d)"
        looks.append(rf"(?=[\s\S]*?{pattern})")
    return r"\A" + "".join(looks)
