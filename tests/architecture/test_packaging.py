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
