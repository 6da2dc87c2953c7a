"""Notebooks read on their own: no internal documents, no development history, units in the
tables, a map to ptsmc; notebook 08 frames its 1 kHz finding as an extension of the paper."""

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


HISTORY = re.compile(r"\bthe issue\b|issue's|\bissue \d|earlier version|previously|first measurement",
                     re.IGNORECASE)


@pytest.mark.parametrize("name", ["06_monte_carlo_robustness.ipynb", "07_exercises.ipynb",
                                  "08_digital_implementation.ipynb"])
def test_no_development_history(name):
    for cell in _cells(name):
        assert not HISTORY.search(cell.source), cell.source[:120]


def test_notebook_06_tables_have_units_and_no_memory_section():
    cells = _cells("06_monte_carlo_robustness.ipynb")
    text = "\n".join(c.source for c in cells)
    assert "tracemalloc" not in text and "peak memory" not in text
    summary = [c for c in cells if c.cell_type == "code" and "res.summary()" in c.source][0]
    out = "".join(o.get("text", "") for o in summary.outputs)
    for head in ("rms p50 [rad]", "peak_tau p95 [N m]", "chattering p50 [N m/s]"):
        assert head in out, head


def test_notebook_08_frames_the_1khz_row_as_an_extension_finding():
    cells = _cells("08_digital_implementation.ipynb")
    md = "\n".join(c.source for c in cells if c.cell_type == "markdown")
    assert "**extension finding**" in md and "not a refuted claim of the paper" in md
    assert "stable, barely" not in md and "0.995" not in md   # the radius is computed, not typed
    # the slow pole, the fast pole and the period margin are printed where they are explained
    out = "\n".join(o.get("text", "") for c in cells if c.cell_type == "code" for o in c.outputs)
    assert re.search(r"slowest pole 0\.99\d\d, e\^\(-c T\) = 0\.99\d\d", out)
    assert re.search(r"fast pole -0\.\d+: modulus 0\.\d\d", out)
    assert re.search(r"a period margin of \d+%", out)
    assert re.search(r"describing function 0\.\d+ rad/s \([+-]\d+%\)", out)
