"""ptsmc.edition: the student edition runs, every check fails with its checker's message, and
nothing of the solutions survives; the CLI refuses bad input with exit status 2."""

from __future__ import annotations

import json
from pathlib import Path

import nbformat
import pytest
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

from ptsmc.cli.main import main
from ptsmc.teaching.edition import EXERCISE_KEY, SOLUTION_TAG, solution_lines, student_edition

SOLUTION_NB = Path(__file__).resolve().parent.parent / "notebooks" / "07_exercises.ipynb"
N_EXERCISES = 6


def _strings(node):
    """Every string (keys included) inside a JSON structure."""
    if isinstance(node, str):
        yield node
    elif isinstance(node, dict):
        for k, v in node.items():
            yield k
            yield from _strings(v)
    elif isinstance(node, list):
        for v in node:
            yield from _strings(v)


@pytest.fixture(scope="module")
def solution_nb():
    return nbformat.read(SOLUTION_NB, as_version=4)


@pytest.fixture(scope="module")
def student_path(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("student")
    (path,) = student_edition([SOLUTION_NB], out)
    return path


@pytest.fixture(scope="module")
def executed(student_path):
    """The student edition run top to bottom in a fresh kernel, errors allowed."""
    from nbclient import NotebookClient

    nb = nbformat.read(student_path, as_version=4)
    NotebookClient(nb, timeout=120, allow_errors=True, kernel_name="python3",
                   resources={"metadata": {"path": str(student_path.parent)}}).execute()
    return nb


def _errors(cell):
    return [o for o in cell.get("outputs", []) if o.output_type == "error"]


def test_solution_edition_has_six_exercises_with_checks(solution_nb):
    sols = [c for c in solution_nb.cells if SOLUTION_TAG in c.metadata.get("tags", [])]
    checks = [c for c in solution_nb.cells if "check" in c.metadata.get("tags", [])]
    assert sorted({c.metadata[EXERCISE_KEY]["number"] for c in sols}) == list(range(1, 7))
    assert len(checks) == N_EXERCISES
    for c in checks:   # the stored outputs of the solution edition: every check passes
        assert [o.get("text") for o in c.outputs] == [c.outputs[0].text]
        assert c.outputs[0].text.endswith(": correct\n")


def test_every_check_cell_fails_with_its_checkers_message(executed):
    checks = [c for c in executed.cells if "check" in c.metadata.get("tags", [])]
    assert len(checks) == N_EXERCISES
    for n, cell in enumerate(checks, start=1):
        errs = _errors(cell)
        assert len(errs) == 1, cell.source
        assert errs[0].ename == "ExerciseError", (cell.source, errs[0].ename, errs[0].evalue)
        assert errs[0].evalue.startswith(f"Exercise {n}: ")
        assert "is None -- fill in the cell above" in errs[0].evalue


def test_only_check_cells_fail_and_no_name_error(executed):
    for cell in executed.cells:
        if cell.cell_type != "code":
            continue
        errs = _errors(cell)
        assert all(e.ename != "NameError" for e in errs), cell.source
        if "check" not in cell.metadata.get("tags", []):
            assert not errs, (cell.source, [e.evalue for e in errs])


def test_no_solution_line_survives(solution_nb, student_path):
    secret = solution_lines(solution_nb)
    assert len(secret) > 40                      # the comparison has something to compare
    doc = json.loads(student_path.read_text())
    strings = list(_strings(doc))
    student_lines = {ln.strip() for s in strings for ln in s.splitlines()}
    for line in secret:
        assert line not in student_lines, line
        if len(line) >= 12:
            assert not any(line in s for s in strings), line


def test_solution_metadata_and_outputs_are_stripped(student_path, solution_nb):
    doc = json.loads(student_path.read_text())
    text = student_path.read_text()
    assert f'"{SOLUTION_TAG}"' not in text and f'"{EXERCISE_KEY}"' not in text
    assert set(doc["metadata"]) <= {"kernelspec", "language_info"}
    for cell in doc["cells"]:
        assert "execution" not in cell["metadata"]
        if cell["cell_type"] == "code":
            assert cell["outputs"] == [] and cell["execution_count"] is None
    # the hints, written for the student, are kept in the stubs
    stubs = "\n".join("".join(c["source"]) for c in doc["cells"])
    for c in solution_nb.cells:
        if SOLUTION_TAG in c.metadata.get("tags", []):
            first_words = c.metadata[EXERCISE_KEY]["hint"].split()[:4]
            assert " ".join(first_words) in stubs


def test_stub_sets_each_name_to_none(student_path):
    nb = nbformat.read(student_path, as_version=4)
    stub = next(c.source for c in nb.cells if c.source.startswith("# Exercise 1:"))
    assert "M_of = None" in stub and "M_bounds = None" in stub


# --------------------------------------------------------------------------------------------
# Bad input, through the API and the CLI
# --------------------------------------------------------------------------------------------


def _write(path: Path, cells) -> Path:
    nb = new_notebook(cells=cells, metadata={"kernelspec": {"name": "python3",
                                                            "display_name": "Python 3",
                                                            "language": "python"}})
    path.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, path)
    return path


def _solution(source, **info):
    c = new_code_cell(source)
    c.metadata["tags"] = [SOLUTION_TAG]
    if info:
        c.metadata[EXERCISE_KEY] = info
    return c


@pytest.fixture
def src(tmp_path) -> Path:
    cell = _solution("answer = 41 + 1", number=1, names=["answer"], hint="add two numbers")
    out = new_code_cell("print(answer)", execution_count=3,
                        outputs=[nbformat.v4.new_output("stream", text="42\n")])
    _write(tmp_path / "src" / "a.ipynb", [new_markdown_cell("# A"), cell, out])
    return tmp_path / "src"


def test_cli_writes_the_student_edition(src, tmp_path, capsys):
    assert main(["student-edition", "--src", str(src), "--out", str(tmp_path / "out")]) == 0
    assert "wrote 1 student notebook(s)" in capsys.readouterr().out
    nb = nbformat.read(tmp_path / "out" / "a.ipynb", as_version=4)
    assert "answer = None" in nb.cells[1].source and "41 + 1" not in nb.cells[1].source
    assert nb.cells[2].outputs == [] and nb.cells[2].execution_count is None


def test_api_accepts_a_single_notebook_and_returns_paths(src, tmp_path):
    assert student_edition(src / "a.ipynb", tmp_path / "o") == [tmp_path / "o" / "a.ipynb"]


@pytest.mark.parametrize("case, message", [
    ("missing", "source '.*nowhere' not found"),
    ("empty", r"no notebooks \(\*.ipynb\) in"),
    ("same", "is the source folder; the student edition would overwrite the solutions"),
    ("broken", "not a readable notebook"),
    ("no-meta", "a 'solution' cell needs metadata 'exercise'"),
    ("undefined", "the solution does not define missing listed in exercise.names"),
    ("leak", "the solution line 'answer = 41 \\+ 1' would remain in the student edition"),
    ("not-nb", r"is not a notebook \(\*.ipynb\)"),
])
def test_cli_bad_input_exits_2_with_one_line(case, message, src, tmp_path, capsys):
    s, out = src, tmp_path / "out"
    if case == "missing":
        s = tmp_path / "nowhere"
    elif case == "empty":
        s = tmp_path / "empty"
        s.mkdir()
    elif case == "same":
        out = src
    elif case == "broken":
        (src / "b.ipynb").write_text("{not json")
    elif case == "no-meta":
        _write(src / "b.ipynb", [_solution("x = 1")])
    elif case == "undefined":
        _write(src / "b.ipynb", [_solution("x = 1", number=2, names=["missing"], hint="h")])
    elif case == "leak":
        _write(src / "b.ipynb", [_solution("answer = 41 + 1", number=1, names=["answer"],
                                           hint="h"), new_code_cell("answer = 41 + 1")])
    elif case == "not-nb":
        s = src / "notes.txt"
        s.write_text("hi")
    assert main(["student-edition", "--src", str(s), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("ptsmc: error: ")
    assert pytest.importorskip("re").search(message, err), err
    if case != "same":
        assert not (out / "a.ipynb").exists()          # nothing half-written


def test_cli_requires_out(capsys):
    assert main(["student-edition"]) == 2
    assert "--out" in capsys.readouterr().err


@pytest.mark.parametrize("src, out, match", [
    (SOLUTION_NB, "", "--out must name a folder, got ''"),
    (SOLUTION_NB, None, "--out must name a folder, got None"),
    ("", "OUT", "source must name a folder or a notebook, got ''"),
    (3, "OUT", "src must be a folder, a notebook or a list of notebook paths, got int"),
    ([SOLUTION_NB, 3], "OUT", r"src must be a folder, a notebook or a list of notebook paths"),
    ([SOLUTION_NB, SOLUTION_NB.parent / "." / SOLUTION_NB.name], "OUT",
     "two source notebooks are named '07_exercises.ipynb'"),
], ids=["out-empty", "out-None", "src-empty", "src-int", "src-list-int", "src-same-name"])
def test_student_edition_rejects_bad_paths(tmp_path, monkeypatch, src, out, match):
    monkeypatch.chdir(tmp_path)  # an empty path would mean the current folder: keep it empty
    out = str(tmp_path / "student") if out == "OUT" else out
    with pytest.raises(ValueError, match=match):
        student_edition(src, out)
    assert list(tmp_path.iterdir()) == []


def test_solution_lines_needs_a_notebook():
    with pytest.raises(ValueError, match="nb must be a notebook node .*got int"):
        solution_lines(3)


def test_cli_empty_out_is_refused(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["student-edition", "--out", "", "--src", str(SOLUTION_NB)]) == 2
    assert capsys.readouterr().err.strip() == "ptsmc: error: --out must name a folder, got ''"
    assert list(tmp_path.iterdir()) == []
