"""Packaging: every subpackage ships, the data ship as ``ptsmc.data``, generated results do not."""

from __future__ import annotations

import tomllib

from helpers import ROOT_DIR

ROOT = ROOT_DIR


def _config() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]


def test_every_subpackage_is_listed():
    listed = set(_config()["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "ptsmc").rglob("__init__.py")
             if "__pycache__" not in p.parts}
    assert found <= listed, f"add {sorted(found - listed)} to [tool.setuptools] packages"
    assert "ptsmc.data" in listed and _config()["package-dir"] == {"ptsmc.data": "data"}


def test_only_the_data_files_ship_with_ptsmc_data():
    cfg = _config()
    assert cfg["package-data"] == {"ptsmc.data": ["*.toml"]}
    assert cfg["include-package-data"] is False     # data/results/ (generated) stays out
    assert (ROOT / "data" / "__init__.py").is_file()


def test_both_distributions_carry_the_bsd_3_clause_license():
    library = tomllib.loads((ROOT / "pyproject.toml").read_text())
    course = tomllib.loads((ROOT / "course" / "pyproject.toml").read_text())
    assert library["project"]["license"] == course["project"]["license"] == "BSD-3-Clause"
    assert library["project"]["license-files"] == ["LICENSE"]
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("BSD 3-Clause License") and "the ptsmc contributors" in text
    # an SPDX expression in project.license needs setuptools 77 (PEP 639)
    for meta in (library, course):
        assert meta["build-system"]["requires"] == ["setuptools>=77"]


def test_the_library_commands_import_no_course_notebook_or_book_tool(tmp_path):
    """simulate, lmi, montecarlo and reproduce, and a gain sweep without a scheduler, run without
    Jupyter, Sphinx, otter, Dask or sympy (all installed here, so an import of any of them would
    show)."""
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, str(ROOT / ".ci" / "check_base_install.py"), str(tmp_path)],
                          capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "data" / "results" / "metrics.csv").read_text().startswith("controller,")
