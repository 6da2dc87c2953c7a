"""ptsmc_course.edition: otter assign makes the student edition and the autograder; nothing of
the solutions or the hidden tests survives; the autograder installs this repository's wheels on
Python 3.11 and reports manual questions as pending; the student's checks find a renamed notebook;
the CLI refuses bad input with exit status 2.

One ``otter assign`` of notebook 07 for the module (the wheels' build is replaced by two
placeholder files: CI builds the real ones and installs them); notebook 08's exercise is checked
on its master notebook (its tests' names, its answer cells). Grading with ``otter run`` (every
solutions notebook full marks, every blank student notebook 0, the planted mistakes their hints)
is ``course/grading_check.py``, run by CI after the test suite; the bad-input tests replace the
otter subprocess and take milliseconds.
"""

from __future__ import annotations

import ast
import json
import re
import subprocess
import zipfile
from pathlib import Path
from types import SimpleNamespace

import nbformat
import pytest
from helpers import ROOT_DIR
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook, new_raw_cell
from ptsmc_course import edition as ed
from ptsmc_course.edition import (
    hidden_test_lines,
    is_master_notebook,
    leaked_lines,
    manual_questions,
    notebook_grader,
    solution_lines,
    student_edition,
)

from ptsmc.cli.main import main
from ptsmc.errors import InputError, InputTypeError

NOTEBOOKS = ROOT_DIR / "notebooks"
SOLUTION_NB = NOTEBOOKS / "07_exercises.ipynb"
DIGITAL_NB = NOTEBOOKS / "08_digital_implementation.ipynb"
QUESTIONS = [f"ex{i}" for i in range(1, 8)]
WHEELS = ("ptsmc-0.1.0-py3-none-any.whl", "ptsmc_course-0.1.0-py3-none-any.whl")


@pytest.fixture(scope="module")
def solution_nb():
    return nbformat.read(SOLUTION_NB, as_version=4)


def _reading_notebook(path: Path) -> None:
    nb = new_notebook(cells=[new_markdown_cell("# B"), new_code_cell(
        "print(1)", execution_count=1, outputs=[nbformat.v4.new_output("stream", text="1\n")])])
    nbformat.write(nb, path)


def _placeholder_wheels(root, dest):
    out = Path(dest) / "wheels"
    out.mkdir(parents=True)
    for name in WHEELS:
        (out / name).write_bytes(b"PK placeholder")
    return sorted(out.glob("*.whl"))


@pytest.fixture(scope="module")
def edition(tmp_path_factory) -> Path:
    """The CLI on notebook 07 and a reading notebook: one otter assign for the whole module."""
    import contextlib
    import io

    src = tmp_path_factory.mktemp("src")
    (src / SOLUTION_NB.name).write_bytes(SOLUTION_NB.read_bytes())
    _reading_notebook(src / "b.ipynb")
    out = tmp_path_factory.mktemp("edition")
    printed = io.StringIO()
    with pytest.MonkeyPatch.context() as mp, contextlib.redirect_stdout(printed):
        mp.setattr(ed, "_build_wheels", _placeholder_wheels)
        assert main(["student-edition", "--src", str(src), "--out", str(out),
                     "--source", str(ROOT_DIR)]) == 0
    assert printed.getvalue().startswith(f"wrote 2 student notebook(s) to {out / 'student'}")
    return out


@pytest.fixture(scope="module")
def student_nb(edition):
    return nbformat.read(edition / "student" / SOLUTION_NB.name, as_version=4)


def _zip(edition, stem):
    return zipfile.ZipFile(edition / "autograder" / stem / f"{stem}-autograder.zip")


# --------------------------------------------------------------------------------------------
# The student edition
# --------------------------------------------------------------------------------------------


def test_layout(edition):
    assert sorted(p.name for p in (edition / "student").iterdir()) == [SOLUTION_NB.name,
                                                                         "b.ipynb"]
    b = nbformat.read(edition / "student" / "b.ipynb", as_version=4)
    assert b.cells[1].outputs == [] and b.cells[1].execution_count is None
    stem = SOLUTION_NB.stem
    names = sorted(p.name for p in (edition / "autograder" / stem).iterdir())
    assert names == sorted([f"{stem}.ipynb", "otter_config.json", "requirements.txt",
                            f"{stem}-autograder.zip"])       # one name, no time stamp


def test_no_solution_line_survives(solution_nb, student_nb, edition):
    """Independently of ptsmc's own leak check: grep the student file for solution snippets."""
    text = (edition / "student" / SOLUTION_NB.name).read_text()
    for snippet in ["np.clip(s / phi", "np.block([[Z, I2]", "pc.SymmetricVariable",
                    "2 * math.sqrt(200.0)", "phi_choice = 0.6", "m_up * (c * np.abs",
                    "math.acos(min(cos_q2))", "(s^2 + k_{p1})", "lyap.solve(",
                    "extra_points=50", "gain_sets=[EX2_HIDDEN_GAINS]", "optimal=True",
                    "noise_seed=noise_seed", "EX1_HIDDEN_RANGES", "EX4_HIDDEN_A",
                    "hidden=True"]:
        assert snippet not in text, snippet
    assert leaked_lines(solution_nb, student_nb) == []


def test_stubs_are_skeletons(student_nb):
    src = "\n".join(c.source for c in student_nb.cells if c.cell_type == "code")
    for fn in ("M_of(q2)", "M_bounds_of(q2_lo, q2_hi)",
               "proposed_torque(t, q, dq, qd, dqd, ddqd, kp, h, c, phi)", "A_new(kp)",
               "lyapunov_lmi(A, eps)", "smallest_h(traj, kp, c)",
               "ctc_torque(t, q, dq, qd, dqd, ddqd)"):
        assert f"def {fn}:" in src
    assert src.count('raise NotImplementedError("Exercise') == 7
    for name in ("A_new_poles", "any_hurwitz", "h_paper_enough", "phi_choice", "rms_choice",
                 "chat_choice", "ctc_kp", "ctc_kv"):
        assert re.search(rf"^{name} = \.\.\.$", src, re.M), name
    assert "= None" not in src
    checks = re.findall(r'grader\.check\("(ex\d)"\)', src)
    assert checks == QUESTIONS
    assert all(c.outputs == [] for c in student_nb.cells if c.cell_type == "code")


def _prompt(cell_source: str) -> str:
    """An answer cell as otter gives it to the student: solution regions and lines replaced."""
    out, inside = [], False
    for line in cell_source.splitlines():
        if re.match(r"^\s*#\s*BEGIN\s+SOLUTION", line):
            inside = True
            continue
        if re.match(r"^\s*#\s*END\s+SOLUTION", line):
            inside = False
            continue
        if inside:
            continue
        m = re.match(r"^(\s*)(\w+) = .*# SOLUTION\s*$", line)
        out.append(f"{m.group(1)}{m.group(2)} = ..." if m else line)
    return "\n".join(out)


def _solution_cells(nb):
    inside = False
    for cell in nb.cells:
        if cell.cell_type == "raw" and re.match(r"^\s*#\s*(BEGIN|END)\s+SOLUTION", cell.source):
            inside = "BEGIN" in cell.source.upper()
        elif inside and cell.cell_type == "code":
            yield cell


@pytest.mark.parametrize("nb_path", [SOLUTION_NB, DIGITAL_NB], ids=["07", "08"])
def test_answer_cells_run_blank(nb_path):
    """A blank answer cell defines stubs and assigns ``...``: no statement that would use them.

    So running it raises nothing (no ``f"{f_min:.4g}"`` on Ellipsis); the check below it says
    "fill in the cell above".
    """
    cells = list(_solution_cells(nbformat.read(nb_path, as_version=4)))
    assert cells
    for cell in cells:
        body = ast.parse(_prompt(cell.source)).body
        stubs = {n.name for n in body if isinstance(n, ast.FunctionDef)}
        stubs |= {t.id for n in body if isinstance(n, ast.Assign) and isinstance(n.value, ast.Constant)
                  and n.value.value is Ellipsis for t in n.targets if isinstance(t, ast.Name)}
        for node in body:
            if isinstance(node, ast.FunctionDef):
                continue
            used = {n.id for n in ast.walk(node) if isinstance(n, ast.Name)
                    and isinstance(n.ctx, ast.Load)}
            assert not used & stubs, (ast.unparse(node), used & stubs)


def test_blank_answer_cells_of_the_edition_are_the_prompts(student_nb, solution_nb):
    """The student edition's answer cells are what _prompt makes of the master's (so the
    static check above reads what students get)."""
    answers = [c.source.strip() for c in student_nb.cells if c.cell_type == "code"
               and "otter_answer_cell" in c.metadata.get("tags", [])]
    prompts = [_prompt(c.source).strip() for c in _solution_cells(solution_nb)]
    assert [re.sub(r"\n{3,}", "\n\n", a) for a in answers] == \
        [re.sub(r"\n{3,}", "\n\n", p) for p in prompts]


@pytest.mark.parametrize("nb_path", [SOLUTION_NB, DIGITAL_NB], ids=["07", "08"])
def test_the_exercises_do_not_advertise_the_expected_values(nb_path):
    nb = nbformat.read(nb_path, as_version=4)
    cells = [c for c, block in ed._blocks(nb) if block not in ("solution", "tests")]
    text = "\n".join(c.source for c in cells)       # what the student edition shows
    assert "call the checker yourself" not in text and "graded=False" not in text
    code = "\n".join(c.source for c in cells if c.cell_type == "code")
    assert not re.search(r"\bcheck_(inertia_bounds|proposed_law|not_hurwitz|lyapunov_lmi|"
                         r"smallest_h|boundary_layer|ctc|lowest_rate)\(", code)


def test_public_tests_ship_hidden_tests_do_not(student_nb):
    tests = student_nb.metadata["otter"]["tests"]
    assert sorted(tests) == QUESTIONS
    for q, body in tests.items():
        assert "hidden=False" in body and "hidden=True" not in body, q
        assert "graded=True" in body


def test_the_autograder_keeps_the_hidden_tests(edition):
    with _zip(edition, SOLUTION_NB.stem) as z:
        tests = {n: z.read(n).decode() for n in z.namelist() if n.startswith("tests/")}
    assert sorted(Path(n).stem for n in tests) == QUESTIONS
    hidden = sum(body.count("@test_case(points=None, hidden=True)") for body in tests.values())
    assert hidden == 7 and "extra_ranges=EX1_HIDDEN_RANGES" in tests["tests/ex1.py"]
    assert "A=EX4_HIDDEN_A" in tests["tests/ex4.py"] and "hidden=True" in tests["tests/ex5.py"]


@pytest.mark.parametrize("nb_path", [SOLUTION_NB, DIGITAL_NB], ids=["07", "08"])
def test_tests_use_only_their_arguments_and_imports(nb_path):
    """otter runs a test in its own namespace: a test may not use a name of the notebook."""
    import builtins

    tests = [c for c, block in ed._blocks(nbformat.read(nb_path, as_version=4))
             if block == "tests" and c.cell_type == "code"]
    assert tests
    for cell in tests:
        (fn,) = [n for n in ast.parse(cell.source).body if isinstance(n, ast.FunctionDef)]
        known = {a.arg for a in fn.args.args} | set(dir(builtins))
        for node in ast.walk(fn):
            if isinstance(node, ast.Import | ast.ImportFrom):
                known |= {(a.asname or a.name).split(".")[0] for a in node.names}
            elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
                known.add(node.id)
            elif isinstance(node, ast.For) and isinstance(node.target, ast.Name):
                known.add(node.target.id)
        used = {n.id for n in ast.walk(fn) if isinstance(n, ast.Name)
                and isinstance(n.ctx, ast.Load)}
        assert used <= known, (fn.name, sorted(used - known))


def test_the_zip_installs_this_repositorys_wheels_on_python_3_11(edition):
    """The environment Gradescope builds (environment.yml): Python 3.11, the pins, the wheels."""
    with _zip(edition, SOLUTION_NB.stem) as z:
        names = z.namelist()
        env = z.read("environment.yml").decode()
        config = json.loads(z.read("otter_config.json"))
    assert all(f"files/{w}" in names for w in WHEELS)
    assert "- python=3.11" in env
    for w in WHEELS:
        assert f"- /autograder/source/files/{w}" in env
    pins = [ln.strip() for ln in (ROOT_DIR / "environment.txt").read_text().splitlines()
            if ln.startswith(("numpy==", "control==", "numba=="))]
    assert len(pins) == 3 and all(f"- {p}" in env for p in pins)
    assert "sphinx" not in env and "dask" not in env and "ruff" not in env
    report = config["plugins"][0]["ptsmc_course.otter_plugin.GradingReport"]
    assert report == {"assignment": "07_exercises",
                      "manual": {"ex3_why": 1.0, "ex6_why": 1.0, "ex7_table": 1.0}}
    assert config["print_summary"] is False and config["force_public_test_summary"] is False


def test_the_first_cell_finds_the_notebook_by_its_name(student_nb, edition):
    first = student_nb.cells[0]
    assert "notebook_grader('07_exercises')" in first.source
    assert "otter.Notebook(" not in first.source
    solutions = nbformat.read(edition / "autograder" / "07_exercises" / "07_exercises.ipynb",
                              as_version=4)
    assert "notebook_grader('07_exercises')" in solutions.cells[0].source


def test_notebook_grader_finds_a_renamed_notebook(edition, tmp_path, monkeypatch):
    import otter

    monkeypatch.chdir(tmp_path)  # otter logs every grader it makes to ./.OTTER_LOG

    renamed = tmp_path / "07_exercises (copy of Jane).ipynb"
    renamed.write_bytes((edition / "student" / SOLUTION_NB.name).read_bytes())
    (tmp_path / "other.ipynb").write_text(json.dumps(new_notebook()))
    grader = notebook_grader("07_exercises", folder=tmp_path)
    assert isinstance(grader, otter.Notebook) and grader._notebook == str(renamed)
    exact = tmp_path / "07_exercises.ipynb"
    exact.write_bytes(renamed.read_bytes())
    assert notebook_grader("07_exercises", folder=tmp_path)._notebook == str(exact)


def test_notebook_grader_without_the_notebook_says_so_in_one_line(tmp_path, monkeypatch):
    from ptsmc_course.exercises import ExerciseError

    monkeypatch.chdir(tmp_path)
    grader = notebook_grader("07_exercises", folder=tmp_path)
    with pytest.raises(ExerciseError, match=r"^ex1: no notebook of the assignment '07_exercises' "
                                            r"in .* open the notebook from its own folder"):
        grader.check("ex1")


def test_manual_questions_of_the_masters(solution_nb):
    assert manual_questions(solution_nb) == {"ex3_why": 1.0, "ex6_why": 1.0, "ex7_table": 1.0}
    assert manual_questions(nbformat.read(DIGITAL_NB, as_version=4)) == {}


def test_install_cell_with_install_from(tmp_path, monkeypatch):
    src = _master(tmp_path)
    _fake_otter(monkeypatch, [new_code_cell("# Initialize Otter\nimport otter\n"
                                            "grader = otter.Notebook(\"a.ipynb\")"),
                              new_code_cell("answer = ...")])
    out = tmp_path / "out"
    student_edition(src, out, source=ROOT_DIR, install_from="ptsmc-course @ git+https://x/p")
    nb = nbformat.read(out / "student" / "a.ipynb", as_version=4)
    assert "%pip install --quiet ptsmc-course @ git+https://x/p" in nb.cells[0].source
    assert 'find_spec("ptsmc_course") is None' in nb.cells[0].source
    assert "otter_ignore" in nb.cells[0].metadata["tags"]
    assert "notebook_grader('a')" in nb.cells[1].source


# --------------------------------------------------------------------------------------------
# The grading report (an otter plugin)
# --------------------------------------------------------------------------------------------


def _result(name, score, possible, message=None):
    tcr = SimpleNamespace(passed=message is None, message=message)
    return SimpleNamespace(name=name, score=score, possible=possible, test_case_results=[tcr])


def test_grading_report_lines():
    from ptsmc_course.otter_plugin import report_lines

    files = {"ex1": _result("ex1", 2.0, 2.0),
             "ex2": _result("ex2", 1.0, 2.0, "Traceback\n  line\nExerciseError: Exercise 2: tau "
                                              "is not right (got 1) -- the sign is flipped")}
    results = SimpleNamespace(total=3.0, possible=4.0, test_files=list(files),
                              get_result=files.__getitem__)
    lines = report_lines("07_exercises", results, {"ex3_why": 1.0, "ex6_why": 2.0})
    assert lines[0] == "07_exercises: 3 of 4 autograded points; 3 points graded by hand, pending"
    assert lines[1].split() == ["question", "points", "first", "failing", "check"]
    assert lines[2].split() == ["ex1", "2", "/", "2"]
    assert lines[3].endswith("Exercise 2: tau is not right (got 1) -- the sign is flipped")
    assert re.match(r"^ex6_why\s+pending / 2\s+graded by hand", lines[5])


# --------------------------------------------------------------------------------------------
# Helpers and bad input
# --------------------------------------------------------------------------------------------


def _master(tmp_path: Path, extra=()) -> Path:
    cells = [
        new_raw_cell("# ASSIGNMENT CONFIG\nname: a\nexport_cell: false\ncheck_all_cell: false\n"
                     "run_tests: false\ngenerate: false\ntests:\n  ok_format: false"),
        new_raw_cell("# BEGIN QUESTION\nname: q1\npoints: 1"),
        new_markdown_cell("Set `answer`."),
        new_raw_cell("# BEGIN SOLUTION"),
        new_code_cell("# a number\nanswer = 41 + 1  # SOLUTION"),
        new_raw_cell("# END SOLUTION"),
        new_raw_cell("# BEGIN TESTS"),
        new_code_cell("def test_q1(answer):\n    assert answer == 42\n\n\ntest_q1(answer)"),
        new_code_cell('""" # BEGIN TEST CONFIG\nhidden: true\n""" # END TEST CONFIG\n'
                      'def test_q1_hidden(answer):\n    assert answer * 2 == 84\n\n\n'
                      'test_q1_hidden(answer)'),
        new_raw_cell("# END TESTS"),
        new_raw_cell("# END QUESTION"),
        *extra,
    ]
    nb = new_notebook(cells=cells)
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    folder = tmp_path / "src"
    folder.mkdir(exist_ok=True)
    nbformat.write(nb, folder / "a.ipynb")
    _reading_notebook(folder / "b.ipynb")
    return folder


def test_solution_and_hidden_lines_of_a_master(tmp_path):
    nb = nbformat.read(_master(tmp_path) / "a.ipynb", as_version=4)
    assert is_master_notebook(nb)
    assert solution_lines(nb) == {"answer = 41 + 1"}
    assert hidden_test_lines(nb) == {'""" # BEGIN TEST CONFIG', 'hidden: true',
                                     '""" # END TEST CONFIG', "def test_q1_hidden(answer):",
                                     "assert answer * 2 == 84", "test_q1_hidden(answer)"}


def _fake_otter(monkeypatch, student_cells):
    """Replace the otter subprocess by one that writes the given student notebook (fast)."""
    monkeypatch.setattr(ed, "_build_wheels", _placeholder_wheels)

    def run(cmd, **kwargs):
        result = Path(cmd[-1])
        (result / "student").mkdir(parents=True)
        (result / "autograder").mkdir()
        master = nbformat.read(cmd[-2], as_version=4)
        nbformat.write(new_notebook(cells=student_cells, metadata=master.metadata),
                       result / "student" / Path(cmd[-2]).name)
        return subprocess.CompletedProcess(cmd, 0, "", "")
    monkeypatch.setattr("ptsmc_course.edition.subprocess.run", run)


def test_a_leak_is_refused_before_anything_is_written(tmp_path, capsys, monkeypatch):
    """ptsmc's own guard behind otter: a solution line in a student cell stops everything."""
    src = _master(tmp_path)
    _fake_otter(monkeypatch, [new_code_cell("# Initialize Otter\nimport otter"),
                              new_code_cell("answer = ..."), new_code_cell("answer = 41 + 1")])
    out = tmp_path / "out"
    assert main(["student-edition", "--src", str(src), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "1 solution or hidden-test line(s) would remain" in err
    assert "'answer = 41 + 1'" in err and not out.exists()


@pytest.mark.parametrize("case, message", [
    ("missing", "source '.*nowhere' not found"),
    ("empty", r"no notebooks \(\*.ipynb\) in"),
    ("same", "is the source folder of a.ipynb; the student edition would overwrite"),
    ("same-student", "is the source folder of a.ipynb"),
    ("broken", "not a readable notebook"),
    ("otter-fails", "otter assign failed: ValueError: Unexpected key found in config"),
    ("not-nb", r"is not a notebook \(\*.ipynb\)"),
])
def test_cli_bad_input_exits_2_with_one_line(case, message, tmp_path, capsys, monkeypatch):
    src = _master(tmp_path)
    s, out = src, tmp_path / "out"
    if case == "missing":
        s = tmp_path / "nowhere"
    elif case == "empty":
        s = tmp_path / "empty"
        s.mkdir()
    elif case == "same":
        out = src
    elif case == "same-student":
        out = src.parent
        src.rename(src.parent / "student")
        s = src.parent / "student"
    elif case == "broken":
        (src / "c.ipynb").write_text("{not json")
    elif case == "otter-fails":
        monkeypatch.setattr(ed, "_build_wheels", _placeholder_wheels)

        def run(cmd, **kwargs):  # what otter assign says about a bad config key (no otter run)
            return subprocess.CompletedProcess(cmd, 1, "", "Traceback ...\nValueError: "
                                               "Unexpected key found in config: 'no_such_key'\n")
        monkeypatch.setattr("ptsmc_course.edition.subprocess.run", run)
    elif case == "not-nb":
        s = src / "notes.txt"
        s.write_text("hi")
    assert main(["student-edition", "--src", str(s), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("ptsmc: error: ")
    assert re.search(message, err), err
    if case != "same-student":
        assert not (out / "student" / "a.ipynb").exists()      # nothing half-written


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
    with pytest.raises(InputError, match=match):
        student_edition(src, out)
    assert list(tmp_path.iterdir()) == []


def test_solution_lines_needs_a_notebook():
    with pytest.raises(InputTypeError, match="nb must be a notebook node .*got int"):
        solution_lines(3)


@pytest.mark.parametrize("kwargs, match", [
    ({"source": "/nonexistent"}, r"--source '/nonexistent' is not the ptsmc repository"),
    ({"install_from": "a\nb"}, r"--install-from must be one line of pip arguments"),
    ({"install_from": " "}, r"--install-from must be one line"),
], ids=["source", "install-newline", "install-blank"])
def test_student_edition_rejects_bad_options(tmp_path, kwargs, match):
    with pytest.raises(InputError, match=match):
        student_edition(_master(tmp_path), tmp_path / "out", **kwargs)
    assert not (tmp_path / "out").exists()
