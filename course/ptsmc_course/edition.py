r"""Student edition and autograder of the notebooks, made by otter-grader's ``otter assign``.

``python -m ptsmc student-edition --out DIR [--src notebooks]`` (:mod:`ptsmc_course.cli`)

A notebook with exercises is an otter-grader *master notebook*: its first raw cell is
``# ASSIGNMENT CONFIG`` (YAML), and each exercise is fenced by otter's raw cells
``# BEGIN QUESTION`` ... ``# BEGIN SOLUTION`` ... ``# END SOLUTION`` ... ``# BEGIN TESTS`` ...
``# END TESTS`` ... ``# END QUESTION``. Inside solution cells, ``# BEGIN SOLUTION`` /
``# END SOLUTION`` comment regions and lines ending in ``# SOLUTION`` are what the student does
not see; test cells are otter's exception-based tests (one function that calls a checker of
:mod:`ptsmc_course.exercises` with ``graded=True``, and its call), hidden ones marked
``hidden: true`` in a ``BEGIN TEST CONFIG`` block. See otter-grader's documentation, "Creating
Assignments", for the format.

This module adds three things around ``otter assign`` and does not re-implement it:

- it runs ``otter assign --no-pdfs`` (in a subprocess, into a scratch folder) on every master
  notebook of ``--src`` and lays the result out as ``DIR/student/`` (the notebooks to hand out:
  otter's student notebooks, and every other notebook with its outputs cleared) and
  ``DIR/autograder/<notebook>/`` (otter's autograder notebook, ``otter_config.json`` and the
  autograder zip that ``otter run`` and Gradescope take);
- before anything is written to ``DIR`` it checks that no line of a solution or of a hidden test
  survives in a student notebook (:func:`leaked_lines`), and refuses (``ValueError``) if one would;
- it checks every output against the inputs first (:func:`ptsmc._util.atomic.check_outputs`: no output
  may be a source notebook) and writes all files through :mod:`ptsmc._util.atomic`, all or nothing
  (:func:`ptsmc._util.atomic.staged_outputs`).
"""

from __future__ import annotations

import re
import subprocess
import sys
import tempfile
from collections.abc import Iterable
from pathlib import Path

from ptsmc._util.atomic import check_outputs, staged_outputs, write_bytes_atomic

__all__ = ["is_master_notebook", "solution_lines", "hidden_test_lines", "leaked_lines",
           "student_edition"]

_CONFIG = re.compile(r"^\s*#\s*ASSIGNMENT\s+CONFIG", re.IGNORECASE)
_FENCE = re.compile(r"^\s*#\s*(BEGIN|END)\s+(SOLUTION|TESTS|QUESTION)\b", re.IGNORECASE)
_REGION = re.compile(r"^\s*#\s*(BEGIN|END)\s+SOLUTION\b", re.IGNORECASE)
_SOLUTION_LINE = re.compile(r"#\s*SOLUTION\s*$")
_HIDDEN = re.compile(r"^\s*hidden\s*:\s*true\b", re.IGNORECASE | re.MULTILINE)


def _meaningful(line: str) -> bool:
    """Tell whether a line is worth comparing: two letters or digits at least, not a fence."""
    return sum(ch.isalnum() for ch in line) >= 2 and not _REGION.match(line)


def is_master_notebook(nb) -> bool:
    """Whether a notebook node is an otter-grader master notebook (an ASSIGNMENT CONFIG cell).

    Parameters
    ----------
    nb : nbformat.NotebookNode

    Returns
    -------
    bool
    """
    return any(c.cell_type == "raw" and _CONFIG.match(c.source) for c in nb.cells)


def _blocks(nb):
    """Yield ``(cell, block)`` with ``block`` the innermost otter block: solution/tests/None."""
    stack: list[str] = []
    for cell in nb.cells:
        m = _FENCE.match(cell.source) if cell.cell_type == "raw" else None
        if m:
            kind = m.group(2).lower()
            if m.group(1).upper() == "BEGIN":
                stack.append(kind)
            elif stack and stack[-1] == kind:
                stack.pop()
            continue
        yield cell, (stack[-1] if stack and stack[-1] != "question" else None)


def solution_lines(nb) -> set[str]:
    """Return the stripped, meaningful lines of a master notebook that the student must not see.

    Markdown solution cells entirely; in code solution cells, the lines inside
    ``# BEGIN SOLUTION`` / ``# END SOLUTION`` comment regions and every line ending in
    ``# SOLUTION`` without that comment (the student gets ``name = ...`` instead).

    Parameters
    ----------
    nb : nbformat.NotebookNode
        A master notebook.

    Returns
    -------
    set of str
    """
    if not hasattr(nb, "cells"):
        raise ValueError(f"nb must be a notebook node (nbformat.read), got {type(nb).__name__}")
    out: set[str] = set()
    for cell, block in _blocks(nb):
        if block != "solution":
            continue
        if cell.cell_type == "markdown":
            out.update(s for s in (ln.strip() for ln in cell.source.splitlines())
                       if _meaningful(s))
            continue
        inside = False
        for line in cell.source.splitlines():
            m = _REGION.match(line)
            if m:
                inside = m.group(1).upper() == "BEGIN"
                continue
            s = line.strip()
            if inside and _meaningful(s):
                out.add(s)
            elif _SOLUTION_LINE.search(s):
                full = _SOLUTION_LINE.sub("", s).strip()  # the line as written, comment dropped
                if _meaningful(full):
                    out.add(full)
    return out


def hidden_test_lines(nb) -> set[str]:
    """Meaningful lines of hidden test cells that no public test cell also has.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        A master notebook.

    Returns
    -------
    set of str
    """
    hidden, public = set(), set()
    for cell, block in _blocks(nb):
        if block == "tests" and cell.cell_type == "code":
            lines = {s for s in (ln.strip() for ln in cell.source.splitlines()) if _meaningful(s)}
            (hidden if _HIDDEN.search(cell.source) else public).update(lines)
    return hidden - public


def leaked_lines(master, student) -> list[str]:
    """Solution and hidden-test lines of ``master`` found anywhere in ``student`` (cells, metadata).

    Parameters
    ----------
    master, student : notebook nodes
        The master notebook and the student notebook made from it.

    Returns
    -------
    list of str
        The leaked lines, sorted; empty when the student edition is clean.
    """
    secret = solution_lines(master) | hidden_test_lines(master)
    lines = {s.strip() for c in student.cells for s in c.source.splitlines()}
    lines |= {s.strip() for text in _strings(student.metadata) for s in text.splitlines()}
    lines |= {s.strip() for c in student.cells for text in _strings(c.metadata)
              for s in text.splitlines()}
    found = secret & lines
    return sorted(found)


def _strings(obj) -> list[str]:
    """Every string inside a JSON-like object (notebook metadata)."""
    if isinstance(obj, str):
        return [obj]
    if isinstance(obj, dict):
        return [s for v in obj.values() for s in _strings(v)]
    if isinstance(obj, list | tuple):
        return [s for v in obj for s in _strings(v)]
    return []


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
    seen: dict[str, Path] = {}
    for p in paths:
        if p.name in seen:
            raise ValueError(f"two source notebooks are named {p.name!r} ({str(seen[p.name])!r} "
                             f"and {str(p)!r}); the second would overwrite the first")
        seen[p.name] = p
    return paths


def _read(p: Path):
    import nbformat

    try:
        return nbformat.read(p, as_version=4)
    except Exception as exc:  # noqa: BLE001 -- nbformat raises several types for a broken file
        raise ValueError(f"{p}: not a readable notebook ({type(exc).__name__}: {exc})") from None


def _cleared(nb):
    """Make a reading copy: outputs, execution counts and run metadata removed."""
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
        if cell.cell_type == "code":
            cell.outputs = []
            cell.execution_count = None
    return nb


def _otter_assign(master: Path, scratch: Path) -> Path:
    """Run ``otter assign --no-pdfs master scratch/<stem>``; return that result folder."""
    result = scratch / master.stem
    cmd = [sys.executable, "-m", "otter", "assign", "--no-pdfs", str(master.resolve()),
           str(result.resolve())]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=master.resolve().parent)
    if proc.returncode != 0:
        lines = [ln for ln in (proc.stderr or proc.stdout).strip().splitlines() if ln.strip()]
        raise ValueError(f"{master}: otter assign failed: {lines[-1] if lines else 'no message'}")
    return result


def student_edition(src, out_dir) -> list[Path]:
    """Write the student edition (``out_dir/student``) and autograders (``out_dir/autograder``).

    Parameters
    ----------
    src : str, Path or iterable of paths
        A folder (its ``*.ipynb``, not recursive), one notebook, or a list of notebooks: the
        solution edition. Master notebooks (with an otter ASSIGNMENT CONFIG cell) go through
        ``otter assign``; the others are copied with their outputs cleared.
    out_dir : str or Path
        Destination folder (created); must not be, or hold, a source notebook's folder.

    Returns
    -------
    list of Path
        Every file written, student notebooks first (in source order).

    Raises
    ------
    ValueError
        Missing or empty source, no notebooks, two sources with one file name, an ``out_dir``
        that would overwrite a source, ``otter assign`` failing on a master notebook, or a
        solution or hidden-test line that would reach a student notebook.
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
        folder = p.resolve().parent
        for target in (out.resolve(), (out / "student").resolve()):
            if target == folder:
                raise ValueError(f"--out {str(out)!r}: {str(target)!r} is the source folder of "
                                 f"{p.name}; the student edition would overwrite the solutions")
    student: list[tuple[str, bytes]] = []
    autograder: list[tuple[str, bytes]] = []
    books = [(p, _read(p)) for p in paths]  # every source readable before otter runs
    with tempfile.TemporaryDirectory(prefix="ptsmc-edition-") as tmp:
        scratch = Path(tmp)
        for p, nb in books:
            if not is_master_notebook(nb):
                student.append((p.name, nbformat.writes(_cleared(nb)).encode()))
                continue
            result = _otter_assign(p, scratch)
            made = result / "student" / p.name
            if not made.is_file():
                raise ValueError(f"{p}: otter assign wrote no student notebook {made.name}")
            handout = _read(made)
            leaks = leaked_lines(nb, handout)
            if leaks:
                raise ValueError(f"{p}: {len(leaks)} solution or hidden-test line(s) would "
                                 f"remain in the student edition, e.g. {leaks[0]!r}; reword "
                                 f"that cell")
            student.append((p.name, nbformat.writes(_cleared(handout)).encode()))
            for f in sorted((result / "autograder").rglob("*")):
                if f.is_file():
                    rel = f.relative_to(result / "autograder")
                    autograder.append((f"{p.stem}/{rel.as_posix()}", f.read_bytes()))
    outputs = [(out / folder / name, data) for folder, files in
               (("student", student), ("autograder", autograder)) for name, data in files]
    # every target checked against the inputs before the first byte is written; then all or
    # nothing: the files are renamed into place together at the end of the block
    check_outputs([("--out", t) for t, _ in outputs], inputs=paths, make_folders=True)
    for target, _ in outputs:
        target.parent.mkdir(parents=True, exist_ok=True)
    with staged_outputs() as written:
        for target, data in outputs:
            write_bytes_atomic(target, data)
    return written
