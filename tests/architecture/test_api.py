"""The public API at the package root: each name resolves, is documented, and loads lazily."""

from __future__ import annotations

import inspect
import subprocess
import sys

import pytest
from helpers import ROOT_DIR

import ptsmc


@pytest.mark.parametrize("name", ptsmc.__all__)
def test_every_public_name_resolves_and_is_documented(name):
    obj = getattr(ptsmc, name)
    assert name in ptsmc.__doc__, f"{name} is not described in the package docstring"
    if inspect.isclass(obj) or inspect.isfunction(obj):
        assert inspect.getdoc(obj), f"{name} has no docstring"
        assert obj.__module__.startswith("ptsmc."), obj.__module__


def test_the_api_is_small_and_curated():
    assert 20 <= len(ptsmc.__all__) <= 32
    assert set(ptsmc.__all__) <= set(dir(ptsmc))


def test_unknown_names_raise_attribute_error():
    with pytest.raises(AttributeError, match="module 'ptsmc' has no attribute 'nope'"):
        ptsmc.nope  # noqa: B018


def test_import_ptsmc_is_cheap():
    """``import ptsmc`` loads none of the heavy dependencies until a name is used."""
    code = ("import sys, ptsmc; heavy = [m for m in ('numba', 'picos', 'matplotlib', 'scipy', "
            "'control') if m in sys.modules]; print(','.join(heavy))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_version_comes_from_the_package_metadata():
    import tomllib

    meta = tomllib.loads((ROOT_DIR / "pyproject.toml").read_text())
    assert ptsmc.__version__ == meta["project"]["version"]
