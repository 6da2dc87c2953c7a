"""The package's architecture: no private name crosses a module boundary, the layers hold.

The layers and the absence of import cycles are import-linter contracts (``pyproject.toml``,
``lint-imports`` in CI); this file checks what import-linter does not: private *names*.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "ptsmc"
MODULES = sorted(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)


def _private_imports(path: Path) -> list[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    bad = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("ptsmc"):
            for alias in node.names:
                if alias.name.startswith("_"):
                    bad.append(f"from {node.module} import {alias.name}")
    return bad


@pytest.mark.parametrize("path", MODULES, ids=[str(p.relative_to(PACKAGE)) for p in MODULES])
def test_no_private_name_is_imported_across_modules(path):
    assert _private_imports(path) == []


def test_the_check_can_fail(tmp_path):
    p = tmp_path / "m.py"
    p.write_text("from ptsmc.analysis.verify import _symmetric\nfrom ptsmc import _io\n")
    assert _private_imports(p) == ["from ptsmc.analysis.verify import _symmetric",
                                   "from ptsmc import _io"]
