"""Notebooks 01 and 06 read on their own: no internal documents, no stale comments, a map to ptsmc."""

from __future__ import annotations

import re

import nbformat
import pytest
from helpers import ROOT_DIR

NOTEBOOKS = ROOT_DIR / "notebooks"
OWN = ["01_independent_joint_modelling.ipynb", "06_monte_carlo_robustness.ipynb"]


def _cells(name):
    return nbformat.read(NOTEBOOKS / name, as_version=4).cells


@pytest.mark.parametrize("name", OWN)
def test_no_internal_references_and_a_map_to_the_package(name):
    cells = _cells(name)
    text = "\n".join(c.source for c in cells)
    assert not re.search(r"\bSPEC\b", text), "internal documents are not the reader's"
    assert "seconds to run" not in text
    intro = cells[0].source
    assert "**Where this lives in ptsmc**" in intro
    # every function named in the list is one the notebook's code really calls or imports
    code = "\n".join(c.source for c in cells if c.cell_type == "code")
    listed = re.findall(r"`([a-z_][a-z_0-9]*)`", intro.split("**Where this lives in ptsmc**")[1])
    assert listed
    missing = [f for f in listed if f not in code]
    assert not missing, f"listed but not used: {missing}"


def test_notebook_06_runs_the_full_study_and_shows_the_explorer_statically():
    cells = _cells("06_monte_carlo_robustness.ipynb")
    code = "\n".join(c.source for c in cells if c.cell_type == "code")
    assert re.search(r"^N_SAMPLES = 10_000\b", code, re.M)
    static = [c for c in cells if c.cell_type == "code" and "explorer_update(" in c.source
              and "NBVAL_IGNORE_OUTPUT" not in c.source]
    assert static and any("image/png" in o.get("data", {}) for o in static[0].outputs), \
        "the explorer's initial figure must be stored as a static PNG output"
