r"""Student edition of the notebooks: solution cells replaced by stubs, every output cleared.

``python -m ptsmc student-edition --out DIR [--src notebooks]``

The solution edition (the notebooks in the repository, run by nbval like every other) marks each
cell that holds an answer with the cell tag ``solution`` and a metadata entry::

    "exercise": {"number": 2, "names": ["proposed_torque"], "hint": "e = qd - q; ..."}

``names`` lists the variables the exercise's check cell reads (code cells only) and ``hint`` is a
short text written for the student, not taken from the solution. In the student edition:

- a solution code cell becomes a stub that sets each name to ``None`` under the hint, so the
  check cell below still runs and fails with its checker's message ("``M_bounds`` is None -- fill
  in the cell above"), never with a NameError; a solution markdown cell becomes an answer prompt;
- the ``solution`` tag and the ``exercise`` entry are removed, and so is per-cell run metadata
  (``execution``, ``collapsed``, ``scrolled``); notebook metadata keeps only ``kernelspec`` and
  ``language_info``;
- every code cell loses its outputs and execution count;
- before writing, the edition checks that no line of any solution cell survives in any cell,
  and refuses (``ValueError``) if one would.
"""

from __future__ import annotations

import ast
import textwrap
from collections.abc import Iterable
from pathlib import Path

__all__ = ["SOLUTION_TAG", "EXERCISE_KEY", "student_edition", "solution_lines"]

SOLUTION_TAG = "solution"
EXERCISE_KEY = "exercise"
_KEEP_NOTEBOOK_METADATA = ("kernelspec", "language_info")
_DROP_CELL_METADATA = ("execution", "collapsed", "scrolled", EXERCISE_KEY)


def _is_solution(cell) -> bool:
    return SOLUTION_TAG in cell.get("metadata", {}).get("tags", [])


def _meaningful(line: str) -> bool:
    """A line worth comparing: stripped, with at least two letters or digits."""
    return sum(ch.isalnum() for ch in line) >= 2


def solution_lines(nb) -> set[str]:
    """The stripped, meaningful source lines of every ``solution`` cell of a notebook node."""
    if not hasattr(nb, "cells"):
        raise ValueError(f"nb must be a notebook node (nbformat.read), got {type(nb).__name__}")
    out = set()
    for cell in nb.cells:
        if _is_solution(cell):
            out.update(s for s in (ln.strip() for ln in cell.source.splitlines()) if _meaningful(s))
    return out


def _exercise_info(cell, where: str) -> tuple[int, list[str], str]:
    info = cell.get("metadata", {}).get(EXERCISE_KEY)
    if not isinstance(info, dict):
        raise ValueError(f"{where}: a '{SOLUTION_TAG}' cell needs metadata "
                         f"'{EXERCISE_KEY}': {{'number': ..., 'names': [...], 'hint': ...}}")
    number, names, hint = info.get("number"), info.get("names", []), info.get("hint", "")
    if isinstance(number, bool) or not isinstance(number, int) or number < 1:
        raise ValueError(f"{where}: {EXERCISE_KEY}.number must be an integer >= 1, got {number!r}")
    if not isinstance(names, list) or not all(isinstance(n, str) and n.isidentifier()
                                              for n in names):
        raise ValueError(f"{where}: {EXERCISE_KEY}.names must be a list of identifiers, "
                         f"got {names!r}")
    if not isinstance(hint, str) or not hint.strip():
        raise ValueError(f"{where}: {EXERCISE_KEY}.hint must be a non-empty string")
    if cell.cell_type == "code":
        if not names:
            raise ValueError(f"{where}: {EXERCISE_KEY}.names must list the variables the check "
                             f"cell reads")
        defined = _defined_names(cell.source, where)
        missing = [n for n in names if n not in defined]
        if missing:
            raise ValueError(f"{where}: the solution does not define {', '.join(missing)} "
                             f"listed in {EXERCISE_KEY}.names")
    return number, names, hint.strip()


def _defined_names(source: str, where: str) -> set[str]:
    try:
        tree = ast.parse(source)
    except SyntaxError as exc:
        raise ValueError(f"{where}: solution cell is not valid Python ({exc.msg}, line "
                         f"{exc.lineno})") from None
    out = set()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef | ast.ClassDef):
            out.add(node.name)
        targets = (node.targets if isinstance(node, ast.Assign)
                   else [node.target] if isinstance(node, ast.AnnAssign | ast.AugAssign) else [])
        for t in targets:
            out.update(n.id for n in ast.walk(t) if isinstance(n, ast.Name))
    return out


def _stub(cell_type: str, number: int, names: list[str], hint: str) -> str:
    if cell_type == "markdown":
        return f"**Exercise {number}, your answer:** *write it here.*\n\n*Hint: {hint}*"
    wrapped = textwrap.wrap(f"Hint: {hint}", width=96)
    lines = [f"# Exercise {number}: replace each None below with your answer."]
    lines += [f"# {w}" for w in wrapped]
    lines += [f"{name} = None" for name in names]
    return "\n".join(lines)


def _collect(src) -> list[Path]:
    if isinstance(src, str) and not src.strip():
        raise ValueError(f"source must name a folder or a notebook, got {src!r}")
    if isinstance(src, str | Path):
        path = Path(src)
        if not path.exists():
            raise ValueError(f"source {str(path)!r} not found")
        paths = sorted(path.glob("*.ipynb")) if path.is_dir() else [path]
        if path.is_dir() and not paths:
            raise ValueError(f"no notebooks (*.ipynb) in {str(path)!r}")
    else:
        if not all(isinstance(p, str | Path) for p in src):
            raise ValueError(f"src must be a folder, a notebook or a list of notebook paths, "
                             f"got {src!r}")
        paths = [Path(p) for p in src]
        if not paths:
            raise ValueError("no notebooks given")
        for p in paths:
            if not p.is_file():
                raise ValueError(f"notebook {str(p)!r} not found")
    for p in paths:
        if p.suffix != ".ipynb":
            raise ValueError(f"{str(p)!r} is not a notebook (*.ipynb)")
    seen = {}
    for p in paths:
        if p.name in seen:
            raise ValueError(f"two source notebooks are named {p.name!r} ({str(seen[p.name])!r} "
                             f"and {str(p)!r}); the second would overwrite the first")
        seen[p.name] = p
    return paths


def _student_notebook(nb, where: str):
    """Transform one notebook node in place; return the number of stubbed cells."""
    secret = solution_lines(nb)
    stubbed = 0
    for k, cell in enumerate(nb.cells):
        md = cell.setdefault("metadata", {})
        if _is_solution(cell):
            number, names, hint = _exercise_info(cell, f"{where}, cell {k}")
            cell.source = _stub(cell.cell_type, number, names, hint)
            md["tags"] = [t for t in md.get("tags", []) if t != SOLUTION_TAG]
            stubbed += 1
        for key in _DROP_CELL_METADATA:
            md.pop(key, None)
        if not md.get("tags", True):
            md.pop("tags")
        if cell.cell_type == "code":
            cell.outputs = []
            cell.execution_count = None
    for key in list(nb.metadata):
        if key not in _KEEP_NOTEBOOK_METADATA:
            del nb.metadata[key]
    for k, cell in enumerate(nb.cells):
        for line in cell.source.splitlines():
            if line.strip() in secret:
                raise ValueError(f"{where}, cell {k}: the solution line {line.strip()!r} would "
                                 f"remain in the student edition; reword that cell")
    return stubbed


def student_edition(src, out_dir) -> list[Path]:
    """Write the student edition of notebooks to ``out_dir``.

    Parameters
    ----------
    src : str, Path or iterable of paths
        A folder (its ``*.ipynb``, not recursive), one notebook, or a list of notebooks: the
        solution edition.
    out_dir : str or Path
        Destination folder (created); must differ from every source notebook's folder.

    Returns
    -------
    list of Path
        The notebooks written, in source order.

    Raises
    ------
    ValueError
        Missing or empty source, no notebooks, two sources with one file name, an empty
        ``out_dir`` or one equal to a source folder, a solution cell without valid ``exercise``
        metadata, or a solution line that would leak.
    """
    import nbformat

    if not isinstance(src, str | Path) and not isinstance(src, Iterable):
        raise ValueError(f"src must be a folder, a notebook or a list of notebook paths, "
                         f"got {type(src).__name__}")
    if not isinstance(out_dir, str | Path) or not str(out_dir).strip():
        raise ValueError(f"--out must name a folder, got {out_dir!r}")
    paths = _collect(src if isinstance(src, str | Path) else list(src))
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {str(out)!r} exists and is not a folder")
    for p in paths:
        if out.resolve() == p.resolve().parent:
            raise ValueError(f"--out {str(out)!r} is the source folder; the student edition "
                             f"would overwrite the solutions")
    books = []
    for p in paths:
        try:
            nb = nbformat.read(p, as_version=4)
        except Exception as exc:  # nbformat raises several types for a broken file
            raise ValueError(f"{p}: not a readable notebook ({type(exc).__name__}: {exc})") \
                from None
        _student_notebook(nb, str(p))
        books.append((p, nb))
    from ptsmc._io import atomic_write, check_outputs

    targets = [out / p.name for p, _ in books]
    check_outputs([("--out", t) for t in targets], inputs=paths, make_folders=True)
    out.mkdir(parents=True, exist_ok=True)
    for (_, nb), target in zip(books, targets, strict=True):
        with atomic_write(target, "w") as fh:  # old or complete notebook, never torn
            nbformat.write(nb, fh)
    return targets
