"""List every ``raise`` statement of ptsmc/ and whether the test suite executes it.

STYLE.md: "A test for every raise, using pytest.raises(..., match=...)". This script reads a
coverage data file (line coverage of the whole suite, subprocesses included) and prints, for each
raise of the package, its place, the exception it raises and whether some test ran that line::

    coverage run --rcfile=RC -m pytest -n 0 -p no:nbval tests   # RC: source = ptsmc,
    coverage combine --rcfile=RC                                  # parallel, patch = subprocess
    python .ci/raise_coverage.py --data .coverage [--untested]

A raise inside a numba-compiled function runs as machine code that coverage does not see; those
are marked ``jit`` rather than counted as untested. A bare ``raise`` (re-raise) is skipped.
"""

from __future__ import annotations

import argparse
import ast
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _jitted(node: ast.FunctionDef) -> bool:
    """Tell whether a function is compiled by numba (``njit``, ``jit``, ``register_jitable``)."""
    for dec in node.decorator_list:
        target = dec.func if isinstance(dec, ast.Call) else dec
        name = target.attr if isinstance(target, ast.Attribute) else getattr(target, "id", "")
        if name in {"njit", "jit", "register_jitable", "generated_jit", "vectorize"}:
            return True
    return False


def raises(path: Path) -> list[tuple[int, str, bool]]:
    """Return ``(line, exception, in a jitted function)`` for each raise statement of ``path``."""
    tree = ast.parse(path.read_text())
    out = []

    def visit(node, jit):
        for child in ast.iter_child_nodes(node):
            inner = jit or (isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef)
                            and _jitted(child))
            if isinstance(child, ast.Raise) and child.exc is not None:
                exc = child.exc.func if isinstance(child.exc, ast.Call) else child.exc
                name = ast.unparse(exc)
                out.append((child.lineno, name, inner))
            visit(child, inner)

    visit(tree, False)
    return sorted(out)


def main(argv: list[str] | None = None) -> int:
    """Print the table; return 1 if some raise outside jitted code was never executed."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=".coverage", help="combined coverage data file")
    ap.add_argument("--untested", action="store_true", help="list only the untested raises")
    args = ap.parse_args(argv)
    import coverage

    data = coverage.CoverageData(basename=args.data)
    data.read()
    measured = {str(Path(f).resolve()): set(data.lines(f) or ()) for f in data.measured_files()}
    counts = {"tested": 0, "untested": 0, "jit": 0}
    for path in sorted((ROOT / "ptsmc").rglob("*.py")):
        lines = None
        for f, hit in measured.items():     # the data may come from a copy of the tree
            if f.endswith("/" + path.relative_to(ROOT).as_posix()):
                lines = hit
                break
        for lineno, exc, jit in raises(path):
            state = "jit" if jit else "tested" if lines and lineno in lines else "untested"
            counts[state] += 1
            if state != "tested" or not args.untested:
                print(f"{state:8} {path.relative_to(ROOT)}:{lineno}: raise {exc}")
    print(f"{sum(counts.values())} raises: {counts['tested']} tested, {counts['untested']} "
          f"untested, {counts['jit']} in jitted code", file=sys.stderr)
    return 1 if counts["untested"] else 0


if __name__ == "__main__":
    raise SystemExit(main())
