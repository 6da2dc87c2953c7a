"""numpydoc docstrings: every public function and method of ptsmc documents its parameters and
what it returns (``Parameters`` / ``Returns`` sections); ruff's D rules check the rest."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
from helpers import ROOT_DIR

PACKAGE = ROOT_DIR / "ptsmc"
MODULES = sorted(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)


def _own_nodes(fn):
    """The nodes of ``fn``'s body, not those of functions or classes nested in it."""
    stack = list(fn.body)
    while stack:
        node = stack.pop()
        yield node
        if not isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef | ast.Lambda):
            stack.extend(ast.iter_child_nodes(node))


def _problems(fn, qualname: str) -> list[str]:
    doc = ast.get_docstring(fn) or ""
    if not doc:
        return [f"{qualname}: no docstring"]
    if doc.startswith(("See :meth:", "See :func:")):        # an override documented by its base
        return []
    if any("property" in ast.unparse(d) for d in fn.decorator_list):
        return []
    out = []
    args = [a.arg for a in fn.args.posonlyargs + fn.args.args + fn.args.kwonlyargs
            if a.arg not in ("self", "cls")]
    if (args or fn.args.vararg or fn.args.kwarg) and "Parameters\n---" not in doc:
        out.append(f"{qualname}: no Parameters section")
    returns = any(isinstance(n, ast.Return) and n.value is not None
                  and not (isinstance(n.value, ast.Constant) and n.value.value is None)
                  for n in _own_nodes(fn))
    if returns and "Returns\n---" not in doc and "Yields\n---" not in doc:
        out.append(f"{qualname}: no Returns section")
    return out


def public_problems(path: Path) -> list[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    names = None
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "__all__"
                                                for t in node.targets):
            try:
                names = set(ast.literal_eval(node.value))
            except ValueError:      # computed (the package root): every non-private name
                names = None
    out = []
    for node in tree.body:
        public = not node.__dict__.get("name", "_").startswith("_") and (names is None
                                                                         or node.name in names)
        if isinstance(node, ast.FunctionDef) and public:
            out += _problems(node, node.name)
        elif isinstance(node, ast.ClassDef) and public:
            for sub in node.body:
                if isinstance(sub, ast.FunctionDef) and not sub.name.startswith("_"):
                    out += _problems(sub, f"{node.name}.{sub.name}")
    return out


@pytest.mark.parametrize("path", MODULES, ids=[str(p.relative_to(PACKAGE)) for p in MODULES])
def test_public_functions_have_parameters_and_returns(path):
    assert public_problems(path) == []


def test_the_check_can_fail(tmp_path):
    p = tmp_path / "m.py"
    p.write_text('__all__ = ["f", "C"]\n\ndef f(x):\n    """Do."""\n    return x\n\n'
                 'def _g(x):\n    return x\n\nclass C:\n    """C."""\n\n'
                 '    def m(self):\n        """Return."""\n\n        def inner():\n'
                 '            return 1\n        return None\n')
    assert public_problems(p) == ["f: no Parameters section", "f: no Returns section"]
