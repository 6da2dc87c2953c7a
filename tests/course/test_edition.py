"""ptsmc_course.edition: otter assign makes the student edition and the autograder; otter run
grades a correct submission with full marks and a wrong one with the checker's messages; nothing
of the solutions or the hidden tests survives; the CLI refuses bad input with exit status 2.

One ``otter assign`` for the module, then one process that grades both submissions with otter
run's own function (``otter.run.main``, what the ``otter run`` command calls), so otter's slow
import is paid once (the grading tests are marked slow); the bad-input tests replace the otter
subprocess.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest
from helpers import ROOT_DIR
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook, new_raw_cell
from ptsmc_course.edition import (
    hidden_test_lines,
    is_master_notebook,
    leaked_lines,
    solution_lines,
    student_edition,
)

from ptsmc.cli.main import main

SOLUTION_NB = ROOT_DIR / "notebooks" / "07_exercises.ipynb"
QUESTIONS = [f"ex{i}" for i in range(1, 8)]


@pytest.fixture(scope="module")
def solution_nb():
    return nbformat.read(SOLUTION_NB, as_version=4)


def _reading_notebook(path: Path) -> None:
    nb = new_notebook(cells=[new_markdown_cell("# B"), new_code_cell(
        "print(1)", execution_count=1, outputs=[nbformat.v4.new_output("stream", text="1\n")])])
    nbformat.write(nb, path)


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
    with contextlib.redirect_stdout(printed):
        assert main(["student-edition", "--src", str(src), "--out", str(out)]) == 0
    assert printed.getvalue().startswith(f"wrote 2 student notebook(s) to {out / 'student'} and 3 "
                                         f"autograder file(s)")
    return out


@pytest.fixture(scope="module")
def student_nb(edition):
    return nbformat.read(edition / "student" / SOLUTION_NB.name, as_version=4)


# --------------------------------------------------------------------------------------------
# The student edition
# --------------------------------------------------------------------------------------------


def test_layout_is_otters(edition):
    assert sorted(p.name for p in (edition / "student").iterdir()) == [SOLUTION_NB.name,
                                                                         "b.ipynb"]
    b = nbformat.read(edition / "student" / "b.ipynb", as_version=4)
    assert b.cells[1].outputs == [] and b.cells[1].execution_count is None
    auto = edition / "autograder" / SOLUTION_NB.stem
    names = sorted(p.name for p in auto.iterdir())
    assert SOLUTION_NB.name in names and "otter_config.json" in names
    assert any(re.fullmatch(r"07_exercises-autograder_.*\.zip", n) for n in names)


def test_no_solution_line_survives(solution_nb, student_nb, edition):
    """Independently of ptsmc's own leak check: grep the student file for solution snippets."""
    text = (edition / "student" / SOLUTION_NB.name).read_text()
    for snippet in ["np.clip(s / phi", "np.block([[Z, I2]", "pc.SymmetricVariable",
                    "2 * math.sqrt(200.0)", "phi_choice = 0.6", "m_up * (c * np.abs",
                    "M_hi = M_of(q2_range[1])", "(s^2 + k_{p1})", "lyap.solve(",
                    "extra_points=50", "gain_sets=[EX2_HIDDEN_GAINS]", "optimal=True",
                    "noise_seed=noise_seed"]:
        assert snippet not in text, snippet
    assert leaked_lines(solution_nb, student_nb) == []


def test_stubs_are_skeletons(student_nb):
    src = "\n".join(c.source for c in student_nb.cells if c.cell_type == "code")
    for fn in ("M_of(q2)", "proposed_torque(t, q, dq, qd, dqd, ddqd, kp, h, c, phi)",
               "A_new(kp)", "ctc_torque(t, q, dq, qd, dqd, ddqd)"):
        assert f"def {fn}:" in src
    assert src.count('raise NotImplementedError("Exercise') == 4
    for name in ("M_bounds", "A_new_poles", "any_hurwitz", "lmi_status", "P_lyap", "gamma_bound",
                 "h_min", "h_paper_enough", "phi_choice", "rms_choice", "chat_choice", "ctc_kp",
                 "ctc_kv"):
        assert re.search(rf"^{name} = \.\.\.$", src, re.M), name
    assert "= None" not in src
    checks = re.findall(r'grader\.check\("(ex\d)"\)', src)
    assert checks == QUESTIONS
    assert all(c.outputs == [] for c in student_nb.cells if c.cell_type == "code")


def test_public_tests_ship_hidden_tests_do_not(student_nb):
    tests = student_nb.metadata["otter"]["tests"]
    assert sorted(tests) == QUESTIONS
    for q, body in tests.items():
        assert "hidden=False" in body and "hidden=True" not in body, q
        assert "graded=True" in body


def test_the_autograder_keeps_the_hidden_tests(edition):
    import zipfile

    auto = edition / "autograder" / SOLUTION_NB.stem
    (zp,) = auto.glob("*.zip")
    with zipfile.ZipFile(zp) as z:
        tests = {n: z.read(n).decode() for n in z.namelist() if n.startswith("tests/")}
    assert sorted(Path(n).stem for n in tests) == QUESTIONS
    hidden = sum(body.count("hidden=True") for body in tests.values())
    assert hidden == 6 and "extra_points=50" in tests["tests/ex1.py"]


# --------------------------------------------------------------------------------------------
# Autograding with otter run
# --------------------------------------------------------------------------------------------


def _wrong_submission(solution: Path, target: Path) -> None:
    """The solutions with two mistakes: ex1 the full-range bounds, ex2 e = q - qd (sign flipped)."""
    nb = nbformat.read(solution, as_version=4)
    n_edits = 0
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        if "M_bounds = bounds" in cell.source:
            cell.source = cell.source.replace(
                "M_bounds = bounds", 'M_bounds = {**bounds, "m11": (1.52, 3.44)}')
            n_edits += 1
        if "e = np.asarray(qd) - np.asarray(q)" in cell.source:
            cell.source = cell.source.replace(
                "e = np.asarray(qd) - np.asarray(q)", "e = np.asarray(q) - np.asarray(qd)"
            ).replace("de = np.asarray(dqd) - np.asarray(dq)", "de = np.asarray(dq) - np.asarray(dqd)")
            n_edits += 1
    assert n_edits == 2
    nbformat.write(nb, target)


#: ``otter run SUBMISSION -a ZIP -o OUT --no-logo`` for each (submission, out) pair, in one process
_GRADE = """
import sys
from otter.run import main
for submission, out in zip(sys.argv[2::2], sys.argv[3::2]):
    main(submission, autograder=sys.argv[1], output_dir=out, no_logo=True)
"""


def _otter_run(zip_path: Path, submissions: dict[str, Path], work: Path) -> dict:
    """Grade every submission with otter run in one subprocess; results.json of each, by key."""
    outs = {key: work / f"{key}-out" for key in submissions}
    args = []
    for key, sub in submissions.items():
        outs[key].mkdir()
        args += [str(sub), str(outs[key])]
    proc = subprocess.run([sys.executable, "-c", _GRADE, str(zip_path), *args],
                          capture_output=True, text=True, cwd=work, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return {key: json.loads((out / "results.json").read_text()) for key, out in outs.items()}


@pytest.fixture(scope="module")
def graded(edition, tmp_path_factory):
    auto = edition / "autograder" / SOLUTION_NB.stem
    (zp,) = auto.glob("*.zip")
    work = tmp_path_factory.mktemp("submissions")
    right = work / "right" / SOLUTION_NB.name
    wrong = work / "wrong" / SOLUTION_NB.name
    right.parent.mkdir()
    wrong.parent.mkdir()
    right.write_bytes((auto / SOLUTION_NB.name).read_bytes())
    _wrong_submission(auto / SOLUTION_NB.name, wrong)
    return _otter_run(zp, {"right": right, "wrong": wrong}, work)


def _scores(results: dict) -> dict:
    return {t["name"]: (t["score"], t["max_score"], t.get("output", ""))
            for t in results["tests"] if t["name"] in QUESTIONS}


@pytest.mark.slow
def test_a_correct_submission_gets_full_marks(graded):
    scores = _scores(graded["right"])
    assert sorted(scores) == QUESTIONS
    assert all(s == m and m > 0 for s, m, _ in scores.values()), scores


@pytest.mark.slow
def test_a_wrong_submission_fails_the_right_cells_with_the_checkers_message(graded):
    scores = _scores(graded["wrong"])
    for q in QUESTIONS[2:]:
        s, m, _ = scores[q]
        assert s == m, (q, scores[q])
    s1, m1, out1 = scores["ex1"]
    assert s1 == 0 and m1 == 2
    assert ("Exercise 1: the lower bound of M11, M_bounds['m11'][0], is not right (got 1.52) -- "
            "that is the bound over all q2") in out1
    assert "should be 2" not in out1  # graded mode: the hint, not the expected value
    s2, _, out2 = scores["ex2"]
    assert s2 == 0
    assert re.search(r"Exercise 2: tau from proposed_torque .* is not right \(got .*\) -- the "
                     r"sign is flipped", out2)
    assert "Traceback" not in out1 + out2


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
    _fake_otter(monkeypatch, [new_code_cell("answer = ..."), new_code_cell("answer = 41 + 1")])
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
    with pytest.raises(ValueError, match=match):
        student_edition(src, out)
    assert list(tmp_path.iterdir()) == []


def test_solution_lines_needs_a_notebook():
    with pytest.raises(ValueError, match="nb must be a notebook node .*got int"):
        solution_lines(3)
