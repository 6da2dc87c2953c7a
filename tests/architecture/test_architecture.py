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


# ---- one home for each named constant, the linear model, the ZOH, the RK4 step ---------------
# These scan the course as well as the library: the course is where second copies of the
# simulator's conventions were written (its exercises call the library instead).

COURSE = ROOT_DIR / "course" / "ptsmc_course"
SOURCES = MODULES + sorted(p for p in COURSE.rglob("*.py") if "__pycache__" not in p.parts)


def _rel(path: Path) -> str:
    return path.relative_to(ROOT_DIR).as_posix() if path.is_relative_to(ROOT_DIR) else path.name


def _constant_definitions(paths) -> dict[str, list[str]]:
    """Module-level ``NAME = value`` (``NAME`` upper case, a leading ``_`` dropped) -> the files.

    A value that is only another name (``EX7_DT = DEFAULT_DT``, ``MODEL_BASED = MODEL_BASED_CODES``)
    is an alias, not a definition. A private ``_NAME`` counts against a public ``NAME`` elsewhere;
    two private ``_NAME`` in two files are two module-local names.
    """
    public, private = {}, {}
    for path in paths:
        tree = ast.parse(path.read_text(), filename=str(path))
        for node in tree.body:
            if isinstance(node, ast.Assign):
                targets, value = node.targets, node.value
            elif isinstance(node, ast.AnnAssign) and node.value is not None:
                targets, value = [node.target], node.value
            else:
                continue
            if isinstance(value, ast.Name | ast.Attribute):
                continue
            for t in targets:
                if isinstance(t, ast.Name) and t.id.lstrip("_").isupper():
                    book = private if t.id.startswith("_") else public
                    book.setdefault(t.id.lstrip("_"), []).append(_rel(path))
    return {name: sorted(set(files) | set(private.get(name, ())))
            for name, files in public.items() if len(set(files) | set(private.get(name, ()))) > 1}


def test_each_named_constant_is_defined_once():
    assert _constant_definitions(SOURCES) == {}


def test_the_constant_check_can_fail(tmp_path):
    a, b, c = (tmp_path / f"{n}.py" for n in "abc")
    a.write_text("MAX_STATE = 1e6\n_RTOL = 1e-5\nLIMIT = 2\n")
    b.write_text("_MAX_STATE = 1e6\n_RTOL = 1e-6\nALIAS = LIMIT\n")
    c.write_text("LIMIT: int = 3\n")
    got = _constant_definitions([a, b, c])
    assert set(got) == {"MAX_STATE", "LIMIT"}


#: the one home of each idea, and the patterns (in code, not in comments or docstrings) of a
#: second copy of it
_ONE_HOME = {
    "the linear model [[0, I], [-M^-1 K, -M^-1 D]]": (
        ("ptsmc/problem/linear.py",),
        r"\[\s*(?:\.\.\.\s*,\s*|:\s*,\s*)?:\s*2\s*,\s*2\s*:\s*(?:4\s*)?\]\s*=\s*np\s*\.\s*eye\s*\("
        r"|block\s*\(\s*\[\s*\[\s*np\s*\.\s*zeros\s*\([^)]*\)\s*\)\s*,\s*np\s*\.\s*eye\s*\("),
    "the ZOH discretisation (expm, c2d)": (
        ("ptsmc/problem/linear.py",),
        r"\bexpm\b|\bc2d\b|\bcont2discrete\b"),
    "the RK4 step (dt / 6 (D1 + 2 D2 + 2 D3 + D4))": (
        ("ptsmc/simulation/_engine/kernel.py", "ptsmc/simulation/pylaw.py"),
        r"\bdt\s*/\s*6|\b2(?:\.0)?\s*\*\s*\w+\s*\)?\s*\+\s*2(?:\.0)?\s*\*\s*\w+"),
    "the elbow grid over [0, pi]": (
        ("ptsmc/problem/linear.py",),
        r"linspace\s*\(\s*0(?:\.0)?\s*,\s*(?:np|math)\s*\.\s*pi\b"),
    "the model-based laws": (
        ("ptsmc/problem/controllers.py",),
        r"\bcode\s+in\s*\(\s*1\s*,\s*2\s*\)|\bif\b[^:]*\bin\s*\(\s*\"ctc\"\s*,\s*\"smc\"\s*\)"),
}


def _second_copies(path: Path, rel: str) -> list[str]:
    code = _code_only_keep_strings(path)
    found = []
    for idea, (homes, pattern) in _ONE_HOME.items():
        if rel not in homes and re.search(pattern, code):
            found.append(idea)
    found += _module_grids(path) if rel not in _ONE_HOME["the elbow grid over [0, pi]"][0] else []
    return found


def _code_only_keep_strings(path: Path) -> str:
    """The source without comments and docstrings; other string literals kept (``"ctc"``)."""
    tree = ast.parse(path.read_text())
    docs = {(n.body[0].value.lineno, n.body[0].value.col_offset) for n in ast.walk(tree)
            if isinstance(n, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef)
            and n.body and isinstance(n.body[0], ast.Expr)
            and isinstance(n.body[0].value, ast.Constant) and isinstance(n.body[0].value.value, str)}
    out = []
    with path.open("rb") as f:
        for tok in tokenize.tokenize(f.readline):
            if tok.type in (tokenize.COMMENT, tokenize.ENCODING) or \
                    (tok.type == tokenize.STRING and tok.start in docs):
                continue
            out.append(tok.string)
    return " ".join(out)


def _module_grids(path: Path) -> list[str]:
    """Module-level ``NAME = linspace(...)`` of elbow angles (the name or an argument says q2/pi)."""
    found = []
    for node in ast.parse(path.read_text()).body:
        if not (isinstance(node, ast.Assign) and isinstance(node.value, ast.Call)):
            continue
        f = node.value.func
        if (f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", "")) != "linspace":
            continue
        words = ast.unparse(node).upper()
        if "Q2" in words or "PI" in words:
            found.append(f"the elbow grid over [0, pi] ({ast.unparse(node.targets[0])})")
    return found


@pytest.mark.parametrize("path", SOURCES, ids=[_rel(p) for p in SOURCES])
def test_each_idea_has_one_home(path):
    rel = _rel(path)
    assert _second_copies(path, rel) == [], f"{rel} restates what lives elsewhere"


def test_the_one_home_check_can_fail(tmp_path):
    """The copies this check was written against, as they were found."""
    copies = {
        "linear_plant": "A = np.zeros((4, 4))\nA[:2, 2:] = np.eye(2)\n",
        "_zoh": "aug = np.zeros((n, 6, 6))\naug[:, :2, 2:4] = np.eye(2)\nE = expm(aug * T)\n",
        "design": "Abar = np.block([[np.zeros((2, 2)), np.eye(2)], [-Kt, -Kd]])\n",
        "paper": "A_I = np.block([[np.zeros((n, n)), np.eye(n)], [Z, Z]])\n",
        "c2d": "d = ct.c2d(linear_plant(plant, q2), period, 'zoh')\n",
        "ex7": "q = q + dt / 6.0 * (dq + 2.0 * y + 2.0 * z + u)\n",
        "steps": "_RK4_GRID_Q2 = np.linspace(0.0, math.pi, 19)\n",
        "ex8": "_GRID = np.linspace(*EX8_Q2_RANGE, 37)\n",
        "codes": "if code in (1, 2):\n    pass\n",
        "names": "if name in (\"ctc\", \"smc\"):\n    pass\n",
    }
    for name, text in copies.items():
        p = tmp_path / f"{name}.py"
        p.write_text(f'"""expm, c2d, [[0, I], [-Kp, 0]] in a docstring are fine."""\n{text}')
        assert _second_copies(p, f"course/{name}.py"), name
    clean = tmp_path / "clean.py"
    clean.write_text('"""A = [[0, I], [0, 0]]; expm; dt / 6."""\nx = np.expm1(t) + np.linspace(0, 1, 5)\n'
                     "for c in (\"ctc\", \"smc\"):\n    pass\n")
    assert _second_copies(clean, "course/clean.py") == []


# ---- the worse of the two joints, once -------------------------------------------------------
# (library only: the course's exercises tell the student the rule in their own terms)

_WORSE = re.compile(r"metric\s*\([^()]*\)\s*(?:\[[^\]]*\]\s*)?\.\s*max\s*\(\s*(?:axis\s*=\s*-?1\s*)?\)"
                    r"|np\s*\.\s*max\s*\(\s*\w+\s*\.\s*metric\s*\(")


@pytest.mark.parametrize("path", MODULES, ids=[str(p.relative_to(PACKAGE)) for p in MODULES])
def test_the_worse_joint_rule_is_stated_once(path):
    if path.relative_to(PACKAGE).as_posix() == "simulation/metrics.py":
        return
    assert _WORSE.findall(_code_only(path)) == []


def test_the_worse_joint_check_can_fail(tmp_path):
    p = tmp_path / "m.py"
    p.write_text("v = self.metric(m, c).max(axis=1)\nw = float(np.max(res.metric(m)[i]))\n"
                 "x = res.metric('rms')[0].max()\ny = self.metric(name, joint).max(axis=0)\n")
    assert len(_WORSE.findall(_code_only(p))) == 3       # axis=0 (over streams) is another rule


# ---- Plant's methods build on the elementwise statement of eq. (66) -------------------------

_PARAMS = {"m1", "m2", "L1", "L2"}


def _plant_method_restatements(path: Path) -> list[str]:
    """Methods of classes in ``path`` whose arithmetic combines two or more of self.m1..L2."""
    found = []
    for cls in (n for n in ast.parse(path.read_text()).body if isinstance(n, ast.ClassDef)):
        for fn in (n for n in cls.body if isinstance(n, ast.FunctionDef)):
            for node in ast.walk(fn):
                if isinstance(node, ast.BinOp):
                    used = {a.attr for a in ast.walk(node) if isinstance(a, ast.Attribute)
                            and isinstance(a.value, ast.Name) and a.value.id == "self"
                            and a.attr in _PARAMS}
                    if len(used) >= 2:
                        found.append(f"{cls.name}.{fn.name}")
                        break
    return found


def test_plant_methods_derive_from_the_one_statement_of_eq66():
    assert _plant_method_restatements(PACKAGE / "problem" / "plant.py") == []


def test_the_plant_check_can_fail(tmp_path):
    p = tmp_path / "plant.py"
    p.write_text("class Plant:\n"
                 "    def coriolis_matrix(self, q):\n"
                 "        return self.m2 * self.L1 * self.L2 * q\n"
                 "    def potential_energy(self, q):\n"
                 "        return (self.m1 + self.m2) * g * self.L1 * q\n"
                 "    def perturbed(self, s):\n"
                 "        return self.m1 * s, self.L1 * s\n")
    assert _plant_method_restatements(p) == ["Plant.coriolis_matrix", "Plant.potential_energy"]
