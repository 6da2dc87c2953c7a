"""ptsmc_course.book: the static book has a page per notebook with all its figures, the course
guide, the README and the claims ledger (as tables), in reading order, and nothing that loads from
another host; the student edition shows the exercises without solutions and hidden tests.

The instructor build of the repository's notebooks (``book`` fixture) is the slow one; the
student edition is built from a small master notebook (``student_book``). CI builds both
editions of the whole book and opens every page in headless Chromium
(``course/book/browser_check.py``).
"""

from __future__ import annotations

import re
from pathlib import Path

import nbformat
import pytest
from helpers import ROOT_DIR
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook, new_output, new_raw_cell
from ptsmc_course.book import (
    _visible_text,
    build_book,
    external_references,
    leaked_in_pages,
    ledger_markdown,
    reading_order,
    staged_notebook,
)

from ptsmc.cli.main import main
from ptsmc.errors import InputError

ROOT = ROOT_DIR
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))


def _outputs(nb_path: Path, mime: str) -> list:
    nb = nbformat.read(nb_path, as_version=4)
    return [o["data"][mime] for c in nb.cells if c.cell_type == "code"
            for o in c.get("outputs", []) if mime in o.get("data", {})]


@pytest.fixture(scope="module")
def book(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("book")
    # api=False: the API reference (nitpicky) is built by CI's book step; test_book_api.py checks
    # its rules on a small project
    index = build_book(out, src=ROOT / "notebooks", book=ROOT / "course" / "book",
                       readme=ROOT / "README.md", claims=ROOT / "data/results/claims.txt", api=False)
    assert index == out / "index.html"
    return out


@pytest.mark.slow
@pytest.mark.parametrize("nb", NOTEBOOKS, ids=[p.stem[:2] for p in NOTEBOOKS])
def test_every_notebook_has_a_page_with_its_figures(book, nb):
    page = (book / f"{nb.stem}.html").read_text()
    title = nbformat.read(nb, as_version=4).cells[0].source.splitlines()[0].lstrip("# ")
    assert title.split(" ")[0] in page  # "01", "05", ...
    srcs = re.findall(r'<img [^>]*src="([^"]+)"', page)
    want = len(_outputs(nb, "image/png"))
    assert len(srcs) == want, (nb.name, len(srcs), want)
    for src in srcs:
        data = (book / src).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n", src


@pytest.mark.slow
@pytest.mark.parametrize("nb", NOTEBOOKS, ids=[p.stem[:2] for p in NOTEBOOKS])
def test_html_outputs_are_embedded(book, nb):
    """Stored HTML outputs (the animation's JavaScript player, tables) appear in the page."""
    page = (book / f"{nb.stem}.html").read_text()
    for html in _outputs(nb, "text/html"):
        text = "".join(html) if isinstance(html, list) else html
        ids = re.findall(r'id="([A-Za-z0-9_]{8,})"', text)
        probe = ids[0] if ids else text.strip()[:60]
        assert probe in page, (nb.name, probe)


@pytest.mark.slow
def test_pages_in_reading_order_and_reference_pages(book):
    index = (book / "index.html").read_text()
    toc = re.findall(r'href="(\d\d)_[a-z0-9_]+\.html"', index)
    order = sorted(p.name[:2] for p in NOTEBOOKS)     # numbered in reading order
    assert list(dict.fromkeys(toc)) == order
    for page in ("course/README", "readme", "docs/findings", "CHANGELOG", "claims"):
        assert f'href="{page}.html"' in index
    assert "instructor edition" in index
    claims = (book / "claims.html").read_text()
    ledger = (ROOT / "data/results/claims.txt").read_text()
    keys = re.findall(r"^\[[^\]]+\] (\S+): ", ledger, re.M)
    assert keys
    # a table of every claim, each linking to its own section with its tables
    assert claims.count("<table") >= 1 + len(keys)
    for key in keys:
        assert f'href="#claim-{key.replace("_", "-")}"' in claims, key
    assert "<pre>" not in claims.split("<table", 1)[1]  # no text dump of the ledger
    assert "Course guide" in (book / "course" / "README.html").read_text()
    assert "Quick start" in (book / "readme.html").read_text()


@pytest.mark.slow
def test_book_is_offline(book):
    assert external_references(book) == []
    assert (book / "_static" / "mathjax" / "tex-chtml.js").is_file()
    page = (book / "04_schur_complement_lmi.html").read_text()
    assert 'src="_static/mathjax/tex-chtml.js"' in page
    for page in book.glob("*.html"):
        assert "cdn.jsdelivr" not in page.read_text() and "unpkg.com" not in page.read_text()


@pytest.mark.slow
def test_set_up_lines_are_hidden_and_checks_folded(book):
    for page in book.glob("[0-9][0-9]_*.html"):
        text = page.read_text()
        assert "%config InlineBackend" not in text and "NBVAL_IGNORE_OUTPUT" not in text, page
    digital = (book / "08_digital_implementation.html").read_text()
    assert "all checks passed" in digital                 # the Checks cell's output is shown
    folded = [_visible_text(d) for d in re.findall(r"<details.*?</details>", digital, re.S)]
    assert any("np.exp(-law.c[1] * 1e-3)" in d for d in folded)     # the Checks cell, folded
    assert (book / "_static" / "ptsmc.css").is_file() and 'href="_static/ptsmc.css' in digital


@pytest.mark.slow
def test_otter_markup_is_not_in_the_book(book):
    page = (book / "07_exercises.html").read_text()
    assert "# BEGIN QUESTION" not in page and "# ASSIGNMENT CONFIG" not in page
    assert "test_ex1" in page  # the checks themselves are shown with their output
    assert "Exercise 1: correct" in page


def test_external_references_finds_scripts_styles_and_css_urls(tmp_path):
    (tmp_path / "a.html").write_text(
        '<script src="https://cdn.example.org/x.js"></script><a href="https://doi.org/x">doi</a>'
        '<link rel="stylesheet" href="//fonts.example.org/f.css"><img src="_images/a.png">')
    (tmp_path / "s.css").write_text("@font-face { src: url('https://fonts.example.org/f.woff') }")
    found = external_references(tmp_path)
    assert found == ["a.html: //fonts.example.org/f.css", "a.html: https://cdn.example.org/x.js",
                     "s.css: https://fonts.example.org/f.woff"]


def test_reading_order_is_the_numbers_order(tmp_path):
    for n in ("08_digital", "07_ex", "06_mc", "05_h", "04_lmi", "03_lyap", "02_sim", "01_model",
              "10_more", "09_extra", ".01_hidden"):
        (tmp_path / f"{n}.ipynb").write_text("{}")
    assert [p.name[:2] for p in reading_order(tmp_path)] == ["01", "02", "03", "04", "05", "06",
                                                             "07", "08", "09", "10"]


def test_reading_order_refuses_two_notebooks_with_one_number(tmp_path):
    (tmp_path / "01_a.ipynb").write_text("{}")
    (tmp_path / "01_b.ipynb").write_text("{}")
    with pytest.raises(InputError, match="two notebooks are numbered 01: 01_a.ipynb and 01_b"):
        reading_order(tmp_path)


@pytest.mark.parametrize("case, message", [
    ("out-file", "exists and is not a folder"),
    ("no-src", "notebooks folder '.*nowhere' not found"),
    ("empty-src", r"no notebooks \(\*.ipynb\) in"),
    ("out-holds-src", "holds the --src folder"),
    ("no-claims", "claims ledger '.*missing.txt' not found; run python -m ptsmc reproduce"),
    ("no-conf", "book sources: '.*conf.py' not found"),
])
def test_cli_bad_input_exits_2_with_one_line(case, message, tmp_path, capsys):
    args = {"--out": str(tmp_path / "out"), "--src": str(ROOT / "notebooks"),
            "--book": str(ROOT / "course" / "book"), "--readme": str(ROOT / "README.md"),
            "--claims": str(ROOT / "data/results/claims.txt")}
    if case == "out-file":
        (tmp_path / "f").write_text("x")
        args["--out"] = str(tmp_path / "f")
    elif case == "no-src":
        args["--src"] = str(tmp_path / "nowhere")
    elif case == "empty-src":
        (tmp_path / "empty").mkdir()
        args["--src"] = str(tmp_path / "empty")
    elif case == "out-holds-src":
        args["--out"] = str(ROOT)
    elif case == "no-claims":
        args["--claims"] = str(tmp_path / "missing.txt")
    elif case == "no-conf":
        (tmp_path / "b").mkdir()
        args["--book"] = str(tmp_path / "b")
    argv = ["book"] + [x for kv in args.items() for x in kv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("ptsmc: error: ")
    assert re.search(message, err), err
    assert not (tmp_path / "out").exists()


def test_staged_notebook_drops_otter_markup_and_the_players_cdn_stylesheet(tmp_path):
    player = ('<link rel="stylesheet"\nhref="https://maxcdn.bootstrapcdn.com/font-awesome/4.4.0/'
              'css/font-awesome.min.css">\n<div class="animation"><img id="_anim_imgabc123">'
              '<i class="fa fa-play"></i></div>')
    out = nbformat.v4.new_output("display_data", data={"text/html": player, "text/plain": "<A>"})
    nb = nbformat.v4.new_notebook(cells=[
        nbformat.v4.new_raw_cell("# ASSIGNMENT CONFIG\nname: a"),
        nbformat.v4.new_raw_cell("# BEGIN QUESTION\nname: q1"),
        nbformat.v4.new_raw_cell("plain raw text stays"),
        nbformat.v4.new_code_cell("anim", outputs=[out])])
    nbformat.write(nb, tmp_path / "a.ipynb")
    staged = nbformat.reads(staged_notebook(tmp_path / "a.ipynb").decode(), as_version=4)
    assert [c.source for c in staged.cells] == ["plain raw text stays", "anim"]
    html = staged.cells[1].outputs[0]["data"]["text/html"]
    assert "maxcdn" not in html and '<img id="_anim_imgabc123">' in html and "fa-play" in html


# ---- the student edition, from a small master notebook --------------------------------------


def _small_master(folder: Path) -> Path:
    folder.mkdir()
    cells = [
        new_raw_cell("# ASSIGNMENT CONFIG\nname: 02_quiz\nexport_cell: false\ncheck_all_cell: "
                     "false\nrun_tests: false\ngenerate: false\ntests:\n  ok_format: false"),
        new_markdown_cell("# 02 · A quiz"),
        new_code_cell("lesson = 6 * 7\nprint('the lesson prints', lesson)", execution_count=1,
                      outputs=[new_output("stream", text="the lesson prints 42\n")]),
        new_raw_cell("# BEGIN QUESTION\nname: q1\npoints: 1"),
        new_markdown_cell("Set `answer` to the lesson's number."),
        new_raw_cell("# BEGIN SOLUTION"),
        new_code_cell("# a number\nanswer = lesson + 0  # SOLUTION"),
        new_raw_cell("# END SOLUTION"),
        new_raw_cell("# BEGIN TESTS"),
        new_code_cell("def test_q1(answer):\n    assert answer == 42\n\n\ntest_q1(answer)"),
        new_code_cell('""" # BEGIN TEST CONFIG\nhidden: true\n""" # END TEST CONFIG\n'
                      "def test_q1_hidden(answer):\n    assert answer * 3 == 126\n\n\n"
                      "test_q1_hidden(answer)"),
        new_raw_cell("# END TESTS"),
        new_raw_cell("# END QUESTION"),
    ]
    nb = new_notebook(cells=cells)
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    nbformat.write(nb, folder / "02_quiz.ipynb")
    reading = new_notebook(cells=[new_markdown_cell("# 01 · Reading"), new_code_cell(
        "print(1)", execution_count=1, outputs=[new_output("stream", text="1\n")])])
    nbformat.write(reading, folder / "01_reading.ipynb")
    return folder


def _fake_assign(master, scratch):
    """What otter assign writes for the small master (otter itself runs in test_edition and CI)."""
    result = Path(scratch) / Path(master).stem
    (result / "student").mkdir(parents=True)
    nb = nbformat.read(master, as_version=4)
    cells = [new_code_cell("# Initialize Otter\nimport otter\ngrader = otter.Notebook(\"02_quiz.ipynb\")"),
             new_markdown_cell("# 02 · A quiz"),
             new_code_cell("lesson = 6 * 7\nprint('the lesson prints', lesson)"),
             new_markdown_cell("Set `answer` to the lesson's number."),
             new_code_cell("# a number\nanswer = ..."), new_code_cell('grader.check("q1")')]
    nbformat.write(new_notebook(cells=cells, metadata=nb.metadata), result / "student" / "02_quiz.ipynb")
    return result


def test_the_student_page_keeps_no_solution_and_no_hidden_test(tmp_path, monkeypatch):
    """The staged page of the student edition (what Sphinx renders; CI builds both editions of
    the whole book with otter and opens them in a browser)."""
    from ptsmc_course.book import _student_page

    monkeypatch.setattr("ptsmc_course.edition._otter_assign", _fake_assign)
    src = _small_master(tmp_path / "notebooks")
    nb = nbformat.reads(_student_page(src / "02_quiz.ipynb").decode(), as_version=4)
    text = "\n".join(c.source for c in nb.cells)
    assert "lesson + 0" not in text and "answer * 3 == 126" not in text and "test_q1" not in text
    assert "answer = ..." in text and 'grader.check("q1")' in text
    assert "notebook_grader(" not in text                  # the kernel's set-up is not shown
    assert "# BEGIN" not in text                           # no otter markup
    lesson = [c for c in nb.cells if c.cell_type == "code" and "lesson = 6 * 7" in c.source]
    assert lesson[0].outputs[0]["text"] == "the lesson prints 42\n"   # its stored output
    reading = nbformat.reads(_student_page(src / "01_reading.ipynb").decode(), as_version=4)
    assert reading.cells[1].outputs[0]["text"] == "1\n"


def test_the_leak_check_reads_highlighted_code(tmp_path):
    """A solution line split into highlighted tokens (as Sphinx writes code) is still found."""
    src = _small_master(tmp_path / "notebooks")
    (tmp_path / "02_quiz.html").write_text(
        '<pre><span class="n">answer</span> <span class="o">=</span> <span class="n">lesson'
        '</span> <span class="o">+</span> <span class="mi">0</span></pre>'
        "<p>assert answer * 3 &#61;&#61; 126</p>")
    found = leaked_in_pages(tmp_path, [src / "02_quiz.ipynb"])
    assert found == ["02_quiz.html: answer = lesson + 0", "02_quiz.html: assert answer * 3 == 126"]


def test_book_refuses_an_unknown_edition(tmp_path):
    with pytest.raises(InputError, match="edition must be one of instructor, student, got 'tutor'"):
        build_book(tmp_path / "out", edition="tutor")


LEDGER = """[6.1] unc_steady_state: SUPPORTED (holds in 15 of 15 runs: 5 noise realisations)
  claim     Under model uncertainty the steady-state tracking of the four controllers shows no
            significant difference.
  metric    RMS error after the transient [rad]
  criterion every controller's RMS error < 0.001 rad (8 comparisons)
            RMS CTC, link 1 [rad]: 6.32e-05 < 0.001, holds 15/15
            |e| of CTC, link 2 [rad]: 5.46e-05 < 0.001, holds 15/15

Extension findings (not claims of the paper)

[Remark 3] remark3_1khz: NOT ESTABLISHED (holds in 0 of 1 runs: design (once))
  claim     The gains of Remark 3 at 1 kHz.
  note      the fast pole

summary: 1 supported, 0 refuted
"""


def test_ledger_markdown_is_tables():
    md = ledger_markdown(LEDGER)
    lines = md.splitlines()
    assert lines[:2] == ["| section | claim | verdict | runs |", "|---|---|---|---|"]
    assert lines[2] == ("| 6.1 | {ref}`unc_steady_state <claim-unc-steady-state>` | **SUPPORTED** "
                        "| holds in 15 of 15 runs: 5 noise realisations |")
    assert "| **NOT ESTABLISHED** |" in lines[3]
    assert ("| claim | Under model uncertainty the steady-state tracking of the four controllers "
            "shows no significant difference. |") in lines
    assert "| criterion | every controller's RMS error < 0.001 rad (8 comparisons) |" in lines
    assert "| \\|e\\| of CTC, link 2 [rad]: 5.46e-05 < 0.001, holds 15/15 |" in lines
    assert "Extension findings (not claims of the paper)" in lines
    assert "(claim-remark3-1khz)=" in lines and "summary: 1 supported, 0 refuted" in lines
    assert "| note | the fast pole |" in lines


def test_staged_notebook_hides_set_up_lines_and_folds_the_checks(tmp_path):
    asserts = "\n".join(f"assert x > {k}" for k in range(8))
    nb = new_notebook(cells=[
        new_code_cell("# the figures lay themselves out\n%config InlineBackend.x = 1\n"
                      "%matplotlib inline\nimport numpy as np"),
        new_code_cell("# NBVAL_IGNORE_OUTPUT\n# (a random id)\nshow()"),
        new_code_cell("%matplotlib inline", outputs=[new_output("stream", text="shown\n")]),
        new_code_cell("x = 9\n" + asserts + "\nprint('all checks passed')")])
    nbformat.write(nb, tmp_path / "a.ipynb")
    staged = nbformat.reads(staged_notebook(tmp_path / "a.ipynb").decode(), as_version=4)
    assert [c.source for c in staged.cells[:3]] == ["import numpy as np", "show()", ""]
    assert "remove-input" in staged.cells[2].metadata["tags"]
    assert staged.cells[2].outputs[0]["text"] == "shown\n"            # the output stays
    assert "hide-input" in staged.cells[3].metadata["tags"]
    assert "hide-input" not in staged.cells[0].metadata.get("tags", [])
