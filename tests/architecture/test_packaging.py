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
