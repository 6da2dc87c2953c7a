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

This module adds, around ``otter assign`` (it does not re-implement it):

- the autograder's environment: the wheels of ``ptsmc`` and ``ptsmc-course`` built from this
  repository (``--source``, default the repository the installed ``ptsmc`` comes from) go into the
  autograder zip, and its requirements install them, with the pins of ``environment.txt`` for
  their dependencies, on the Python the master's config names (``python_version``, 3.11);
- the grading report (:mod:`ptsmc_course.otter_plugin`): one line per question with the first
  failing check, manual questions shown as pending with their points;
- a first cell that finds the notebook by its assignment name (:func:`notebook_grader`), so the
  checks work when the student renames or moves it; with ``install_from`` a cell before it that
  installs the course where it is missing (Colab);
- it runs ``otter assign --no-pdfs`` (in a subprocess, into a scratch folder) on every master
  notebook of ``--src`` and lays the result out as ``DIR/student/`` (the notebooks to hand out:
  otter's student notebooks, and every other notebook with its outputs cleared) and
  ``DIR/autograder/<notebook>/`` (the solutions notebook with the tests, ``otter_config.json`` and
  ``<notebook>-autograder.zip``, what ``otter run`` and Gradescope take);
- before anything is written to ``DIR`` it checks that no line of a solution or of a hidden test
  survives in a student notebook (:func:`leaked_lines`), and refuses (``InputError``) if one would;
- it checks every output against the inputs first (:func:`ptsmc._util.atomic.check_outputs`: no output
  may be a source notebook) and writes all files through :mod:`ptsmc._util.atomic`, all or nothing
  (:func:`ptsmc._util.atomic.staged_outputs`).
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
import tomllib
from collections.abc import Iterable
from pathlib import Path

from ptsmc._util.atomic import check_outputs, staged_outputs, write_bytes_atomic
from ptsmc.errors import InputError, InputTypeError

__all__ = ["is_master_notebook", "solution_lines", "hidden_test_lines", "leaked_lines",
           "manual_questions", "notebook_grader", "source_root", "student_notebook",
           "student_edition"]

#: the plugin that writes the grading report (:mod:`ptsmc_course.otter_plugin`)
REPORT_PLUGIN = "ptsmc_course.otter_plugin.GradingReport"
#: where Gradescope unpacks the autograder zip (the wheels' path in its requirements)
AUTOGRADER_SOURCE = "/autograder/source"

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
        raise InputTypeError(f"nb must be a notebook node (nbformat.read), got {type(nb).__name__}")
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
        raise InputError(f"source must name a folder or a notebook, got {src!r}")
    if isinstance(src, str | Path):
        path = Path(src)
        if not path.exists():
            raise InputError(f"source {str(path)!r} not found")
        paths = sorted(path.glob("*.ipynb")) if path.is_dir() else [path]
        if path.is_dir() and not paths:
            raise InputError(f"no notebooks (*.ipynb) in {str(path)!r}")
    else:
        if not all(isinstance(p, str | Path) for p in src):
            raise InputError(f"src must be a folder, a notebook or a list of notebook paths, "
                             f"got {src!r}")
        paths = [Path(p) for p in src]
        if not paths:
            raise InputError("no notebooks given")
        for p in paths:
            if not p.is_file():
                raise InputError(f"notebook {str(p)!r} not found")
    for p in paths:
        if p.suffix != ".ipynb":
            raise InputError(f"{str(p)!r} is not a notebook (*.ipynb)")
    seen: dict[str, Path] = {}
    for p in paths:
        if p.name in seen:
            raise InputError(f"two source notebooks are named {p.name!r} ({str(seen[p.name])!r} "
                             f"and {str(p)!r}); the second would overwrite the first")
        seen[p.name] = p
    return paths


def _read(p: Path):
    import nbformat

    try:
        return nbformat.read(p, as_version=4)
    except Exception as exc:  # noqa: BLE001 -- nbformat raises several types for a broken file
        raise InputError(f"{p}: not a readable notebook ({type(exc).__name__}: {exc})") from None


def _cleared(nb):
    """Make a reading copy: outputs, execution counts and run metadata removed."""
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
        if cell.cell_type == "code":
            cell.outputs = []
            cell.execution_count = None
    return nb


def _yaml_cell(cell) -> dict:
    """Parse the YAML of an otter raw cell (its first line is the marker)."""
    import yaml

    body = cell.source.split("\n", 1)[1] if "\n" in cell.source else ""
    data = yaml.safe_load(body) or {}
    if not isinstance(data, dict):
        raise InputError(f"otter cell {cell.source.splitlines()[0]!r}: its YAML is not a mapping")
    return data


def manual_questions(nb) -> dict[str, float]:
    """Return the manual (hand-graded) questions of a master notebook: name -> points.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        A master notebook.

    Returns
    -------
    dict
        In notebook order.
    """
    out: dict[str, float] = {}
    for cell in nb.cells:
        if cell.cell_type == "raw" and re.match(r"^\s*#\s*BEGIN\s+QUESTION\b", cell.source, re.I):
            q = _yaml_cell(cell)
            if q.get("manual"):
                out[str(q["name"])] = float(q.get("points", 0))
    return out


def source_root() -> Path:
    """Return the repository to build the autograder's wheels from.

    The checkout the installed ``ptsmc`` comes from (an editable install), else the working
    folder when it is the repository (an instructor in a clone, with ``pip install .``).

    Returns
    -------
    Path
        The folder with ``pyproject.toml`` (project ``ptsmc``) and ``course/pyproject.toml``.

    Raises
    ------
    InputError
        Neither is a checkout of the repository.
    """
    import ptsmc

    for root in (Path(ptsmc.__file__).resolve().parents[1], Path.cwd()):
        if _is_source(root):
            return root
    raise InputError(f"neither the folder ptsmc is installed in nor the working folder "
                     f"{str(Path.cwd())!r} is the ptsmc repository; pass --source with the "
                     f"repository folder (the autograder needs its wheels)")


def _is_source(root: Path) -> bool:
    try:
        name = tomllib.loads((root / "pyproject.toml").read_text())["project"]["name"]
    except (OSError, KeyError, tomllib.TOMLDecodeError):
        return False
    return name == "ptsmc" and (root / "course" / "pyproject.toml").is_file()


def _build_wheels(root: Path, dest: Path) -> list[Path]:
    """Build the wheels of ptsmc and ptsmc-course from a copy of ``root`` (the tree is untouched)."""
    copy = dest / "src"
    skip = shutil.ignore_patterns("__pycache__", "*.egg-info", "build", "results", ".ipynb*")
    copy.mkdir(parents=True)
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        if (root / name).is_file():
            shutil.copy2(root / name, copy / name)
    for name in ("ptsmc", "data", "course"):
        shutil.copytree(root / name, copy / name, ignore=skip)
    out = dest / "wheels"
    cmd = [sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "--wheel-dir", str(out),
           str(copy), str(copy / "course")]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wheels = sorted(out.glob("*.whl"))
    if proc.returncode != 0 or len(wheels) != 2:
        lines = [ln for ln in (proc.stderr or proc.stdout).strip().splitlines() if ln.strip()]
        raise InputError(f"building the wheels of {root} failed: "
                         f"{lines[-1] if lines else 'no message'}")
    return wheels


def _dependencies(root: Path) -> list[str]:
    """Names of the dependencies of ptsmc and ptsmc-course (their pyproject.toml files)."""
    names = []
    for path in (root / "pyproject.toml", root / "course" / "pyproject.toml"):
        for dep in tomllib.loads(path.read_text())["project"].get("dependencies", []):
            names.append(re.split(r"[\s\[<>=!~;]", dep, maxsplit=1)[0].lower())
    return [n for n in dict.fromkeys(names) if n not in ("ptsmc", "otter-grader")]


def _pins(root: Path) -> list[str]:
    """Return the pins of ``environment.txt`` for those dependencies (none without the file)."""
    path = root / "environment.txt"
    if not path.is_file():
        return []
    wanted = set(_dependencies(root))
    pins = []
    for line in path.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        m = re.match(r"^([A-Za-z0-9_.-]+)(\[[^\]]*\])?\s*==", line)
        if m and m.group(1).lower() in wanted:
            pins.append(line)
    return pins


def _configured(nb, requirements: list[str], files: list[str]):
    """Return a copy of a master notebook whose ASSIGNMENT CONFIG names the autograder's needs.

    The requirements (the wheels, the pins) and the files that go into the zip, and the grading
    report plugin with the notebook's manual questions; the config's other keys stay.
    """
    import copy

    import yaml

    nb = copy.deepcopy(nb)
    (cell,) = [c for c in nb.cells if c.cell_type == "raw" and _CONFIG.match(c.source)]
    config = _yaml_cell(cell)
    config["requirements"] = requirements
    config["autograder_files"] = [*config.get("autograder_files", []), *files]
    generate = config.get("generate")
    if generate:  # an autograder is made (generate: true or its options)
        generate = dict(generate) if isinstance(generate, dict) else {}
        plugins = [p for p in generate.get("plugins", [])
                   if not (p == REPORT_PLUGIN or (isinstance(p, dict) and REPORT_PLUGIN in p))]
        name = str(config.get("name") or "assignment")
        generate["plugins"] = [*plugins, {REPORT_PLUGIN: {"assignment": name,
                                                          "manual": manual_questions(nb)}}]
        config["generate"] = generate
    cell.source = "# ASSIGNMENT CONFIG\n" + yaml.safe_dump(config, sort_keys=False).strip()
    return nb


#: the first cell of a student notebook: otter's init cell, finding the notebook by its name
_INIT = """# Initialize Otter: the checks of this notebook (they find it by its assignment name, also
# when it is renamed or moved)
from ptsmc_course.edition import notebook_grader
grader = notebook_grader({name!r})"""

#: the cell before it with ``install_from``: the course installed where it is missing (Colab)
_INSTALL = """# Colab (or any Python without the course): install ptsmc and the course first
import importlib.util
if importlib.util.find_spec("ptsmc_course") is None:
    %pip install --quiet {source}"""


def _reinit(nb, name: str, install_from: str | None):
    """Replace otter's init cell (it opens the notebook by its file name) by :data:`_INIT`."""
    import nbformat

    for i, cell in enumerate(nb.cells):
        if cell.cell_type == "code" and cell.source.startswith("# Initialize Otter"):
            cell.source = _INIT.format(name=name)
            if install_from:
                extra = nbformat.v4.new_code_cell(_INSTALL.format(source=install_from))
                extra.metadata.update({"deletable": False, "editable": False,
                                       "tags": ["otter_ignore"]})
                nb.cells.insert(i, extra)
            return nb
    raise InputError(f"{name}: otter assign wrote no init cell (init_cell: true in the ASSIGNMENT "
                     f"CONFIG)")


class _NoGrader:
    """Stands in for otter's grader when the notebook is not found: every check says why."""

    def __init__(self, message: str):
        self.message = message

    def check(self, question: str, global_env=None):
        from ptsmc_course.exercises.feedback import ExerciseError

        raise ExerciseError(f"{question}: {self.message}")

    def __repr__(self) -> str:
        return f"no grader: {self.message}"


def notebook_grader(assignment: str, folder: str | Path | None = None):
    """Return otter's grader (``otter.Notebook``) of the notebook of ``assignment``.

    The student notebook's first cell calls it. otter reads the notebook's public tests from the
    notebook file, which it opens by name; this finds the file by its content instead, so the
    checks work when the student renames or moves the notebook: ``ASSIGNMENT.ipynb`` in
    ``folder`` (the kernel's working folder, which Jupyter sets to the notebook's), or else the
    one notebook there whose otter metadata names the assignment (copies of one notebook carry
    the same tests: the first, by name). Under ``otter run`` and Gradescope (otter's grading mode)
    it is otter's grader as is. When no notebook is found the result's ``check`` raises one line
    that says so, instead of an error in every check.

    Parameters
    ----------
    assignment : str
        The assignment name (the master notebook's ``name``).
    folder : str or Path, optional
        Where to look; default the working folder.

    Returns
    -------
    otter.Notebook or an object with ``check(question)``
    """
    import json

    import otter

    if getattr(otter.Notebook, "_grading_mode", False):
        return otter.Notebook()
    here = Path.cwd() if folder is None else Path(folder)
    exact = here / f"{assignment}.ipynb"
    candidates = [exact] if exact.is_file() else []
    for path in sorted(here.glob("*.ipynb")):
        if candidates:
            break
        try:
            meta = json.loads(path.read_text()).get("metadata", {}).get("otter", {})
        except (OSError, ValueError):
            continue
        if meta.get("assignment_name") == assignment and meta.get("tests"):
            candidates.append(path)
    if not candidates:
        return _NoGrader(f"no notebook of the assignment {assignment!r} in {str(here)!r} -- open "
                         f"the notebook from its own folder (the checks read its tests from it)")
    return otter.Notebook(str(candidates[0]))


def _otter_assign(master: Path, scratch: Path) -> Path:
    """Run ``otter assign --no-pdfs master scratch/<stem>``; return that result folder."""
    result = scratch / master.stem
    cmd = [sys.executable, "-m", "otter", "assign", "--no-pdfs", str(master.resolve()),
           str(result.resolve())]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=master.resolve().parent)
    if proc.returncode != 0:
        lines = [ln for ln in (proc.stderr or proc.stdout).strip().splitlines() if ln.strip()]
        raise InputError(f"{master}: otter assign failed: {lines[-1] if lines else 'no message'}")
    return result


def student_notebook(master: str | Path):
    """Return the student notebook otter assign makes of one master notebook (nothing written).

    The notebook as :func:`student_edition` hands it out (the first cell finds it by name), its
    outputs cleared; refused if a solution or hidden-test line would remain.

    Parameters
    ----------
    master : str or Path
        An otter master notebook.

    Returns
    -------
    nbformat.NotebookNode

    Raises
    ------
    InputError
        Not a master notebook, ``otter assign`` failing, or a leak.
    """
    master = Path(master)
    nb = _read(master)
    if not is_master_notebook(nb):
        raise InputError(f"{master}: not an otter master notebook (no ASSIGNMENT CONFIG cell)")
    with tempfile.TemporaryDirectory(prefix="ptsmc-edition-") as tmp:
        result = _otter_assign(master, Path(tmp))
        made = result / "student" / master.name
        if not made.is_file():
            raise InputError(f"{master}: otter assign wrote no student notebook {made.name}")
        handout = _read(made)
    leaks = leaked_lines(nb, handout)
    if leaks:
        raise InputError(f"{master}: {len(leaks)} solution or hidden-test line(s) would remain "
                         f"in the student edition, e.g. {leaks[0]!r}; reword that cell")
    return _cleared(_reinit(handout, master.stem, None))


def student_edition(src, out_dir, *, source: str | Path | None = None,
                    install_from: str | None = None) -> list[Path]:
    """Write the student edition (``out_dir/student``) and autograders (``out_dir/autograder``).

    Parameters
    ----------
    src : str, Path or iterable of paths
        A folder (its ``*.ipynb``, not recursive), one notebook, or a list of notebooks: the
        solution edition. Master notebooks (with an otter ASSIGNMENT CONFIG cell) go through
        ``otter assign``; the others are copied with their outputs cleared.
    out_dir : str or Path
        Destination folder (created); must not be, or hold, a source notebook's folder.
    source : str or Path, optional
        The repository whose ``ptsmc`` and ``ptsmc-course`` wheels the autograders install;
        default :func:`source_root`. Only needed when there is a master notebook.
    install_from : str, optional
        pip's argument for installing the course where it is missing (for example
        ``"ptsmc-course @ git+https://host/ptsmc#subdirectory=course ptsmc @ git+https://host/ptsmc"``):
        every student notebook then starts with a cell that runs ``%pip install`` with it when
        ``ptsmc_course`` cannot be imported (Colab). Default: no such cell.

    Returns
    -------
    list of Path
        Every file written, student notebooks first (in source order).

    Raises
    ------
    InputError
        Missing or empty source, no notebooks, two sources with one file name, an ``out_dir``
        that would overwrite a source, no repository to build the wheels from, ``otter assign``
        failing on a master notebook, or a solution or hidden-test line that would reach a
        student notebook.
    """
    import nbformat

    if not isinstance(src, str | Path) and not isinstance(src, Iterable):
        raise InputError(f"src must be a folder, a notebook or a list of notebook paths, "
                         f"got {type(src).__name__}")
    if not isinstance(out_dir, str | Path) or not str(out_dir).strip():
        raise InputError(f"--out must name a folder, got {out_dir!r}")
    if install_from is not None and (not isinstance(install_from, str) or not install_from.strip()
                                     or "\n" in install_from):
        raise InputError(f"--install-from must be one line of pip arguments, got {install_from!r}")
    paths = _collect(src if isinstance(src, str | Path) else list(src))
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {str(out)!r} exists and is not a folder")
    for p in paths:
        folder = p.resolve().parent
        for target in (out.resolve(), (out / "student").resolve()):
            if target == folder:
                raise InputError(f"--out {str(out)!r}: {str(target)!r} is the source folder of "
                                 f"{p.name}; the student edition would overwrite the solutions")
    books = [(p, _read(p)) for p in paths]  # every source readable before otter runs
    masters = [p for p, nb in books if is_master_notebook(nb)]
    root = None
    if masters:
        root = source_root() if source is None else Path(source)
        if not _is_source(root):
            raise InputError(f"--source {str(root)!r} is not the ptsmc repository (no "
                             f"pyproject.toml of ptsmc with course/pyproject.toml beside it)")
    student: list[tuple[str, bytes]] = []
    autograder: list[tuple[str, bytes]] = []
    with tempfile.TemporaryDirectory(prefix="ptsmc-edition-") as tmp:
        scratch = Path(tmp)
        wheels = _build_wheels(root, scratch / "build") if masters else []
        # otter puts the autograder files into the zip's files/ folder
        requirements = [*_pins(root), *(f"{AUTOGRADER_SOURCE}/files/{w.name}" for w in wheels)] \
            if masters else []
        for p, nb in books:
            if not is_master_notebook(nb):
                student.append((p.name, nbformat.writes(_cleared(nb)).encode()))
                continue
            here = scratch / "masters" / p.stem
            here.mkdir(parents=True)
            for w in wheels:
                shutil.copy2(w, here / w.name)
            configured = _configured(nb, requirements, [w.name for w in wheels])
            nbformat.write(configured, here / p.name)
            result = _otter_assign(here / p.name, scratch / "assigned")
            made = result / "student" / p.name
            if not made.is_file():
                raise InputError(f"{p}: otter assign wrote no student notebook {made.name}")
            handout = _read(made)
            leaks = leaked_lines(nb, handout)
            if leaks:
                raise InputError(f"{p}: {len(leaks)} solution or hidden-test line(s) would "
                                 f"remain in the student edition, e.g. {leaks[0]!r}; reword "
                                 f"that cell")
            handout = _reinit(handout, p.stem, install_from)
            student.append((p.name, nbformat.writes(_cleared(handout)).encode()))
            for f in sorted((result / "autograder").rglob("*")):
                if not f.is_file() or f.suffix == ".whl":
                    continue
                rel = f.relative_to(result / "autograder").as_posix()
                data = f.read_bytes()
                if f.suffix == ".zip":
                    rel = f"{p.stem}-autograder.zip"  # otter names it with the time of the run
                elif f.name == p.name:
                    data = nbformat.writes(_reinit(_read(f), p.stem, None)).encode()
                autograder.append((f"{p.stem}/{rel}", data))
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
