"""The package's architecture: no private name crosses a module boundary, the layers hold.

The layers and the absence of import cycles are import-linter contracts (``pyproject.toml``,
``lint-imports`` in CI); this file checks what import-linter does not: private *names*, and
that eq. (66) and the elementwise primitives (sgn, sat, clip, select) are written once.
"""

from __future__ import annotations

import ast
import re
import tokenize
from pathlib import Path

import pytest
from helpers import ROOT_DIR

PACKAGE = ROOT_DIR / "ptsmc"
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
    p.write_text("from ptsmc.analysis.lmi.verify import _symmetric\nfrom ptsmc import _io\n")
    assert _private_imports(p) == ["from ptsmc.analysis.lmi.verify import _symmetric",
                                   "from ptsmc import _io"]


# ---- one source of truth for eq. (66) and the laws' primitives --------------------------------

#: products that only the statement of eq. (66) needs (M(q), N(q, q'), G(q))
_EQ66 = re.compile(r"\bL1\s*\*\s*L2\b|\bL2\s*\*\s*L2\b|\bL1\s*\*\s*L1\b")


def _code_only(path: Path) -> str:
    """The module's source without comments and string literals (docstrings)."""
    out = []
    with path.open("rb") as f:
        for tok in tokenize.tokenize(f.readline):
            if tok.type not in (tokenize.COMMENT, tokenize.STRING, tokenize.ENCODING):
                out.append(tok.string)
    return " ".join(out)


def _restatements(path: Path) -> list[str]:
    code = _code_only(path)
    found = _EQ66.findall(code)
    found += re.findall(r"\bdef\s+(_?(?:sat|sgn|sign|clip|select))\s*\((?!\s*self\b)", code)
    return found


@pytest.mark.parametrize("path", MODULES, ids=[str(p.relative_to(PACKAGE)) for p in MODULES])
def test_eq66_and_the_primitives_are_stated_once(path):
    rel = path.relative_to(PACKAGE).as_posix()
    if rel in ("problem/plant.py", "problem/elementwise.py"):
        return
    assert _restatements(path) == [], f"{rel} restates eq. (66) or a primitive of ptsmc.problem"


def test_the_restatement_check_can_fail(tmp_path):
    p = tmp_path / "m.py"
    p.write_text('"""L1 * L2 in a docstring is fine."""\nm11 = m2 * L1 * L2 * c2  # L2 * L2\n'
                 "def _sgn(x):\n    return x\nclass R:\n    def select(self, name):\n        pass\n")
    assert _restatements(p) == ["L1 * L2", "_sgn"]


def test_the_kernel_compiles_the_package_physics_and_laws():
    from ptsmc.simulation._engine import kernel

    assert kernel.forward_dynamics_from_trig.__module__ == "ptsmc.problem.plant"
    assert kernel.control_from_trig.__module__ == "ptsmc.problem.controllers"
