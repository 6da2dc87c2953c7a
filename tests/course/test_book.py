"""ptsmc_course.book: the static book has a page per notebook with all its figures, the README
and the claims ledger, in reading order, and nothing that loads from another host.

The build (``book`` fixture) is one of the suite's long files; the browser check of the same
pages is ``course/book/browser_check.py`` (headless Chromium, run by CI).
"""

from __future__ import annotations

import re
from pathlib import Path

import nbformat
import pytest
from helpers import ROOT_DIR
from ptsmc_course.book import build_book, external_references, reading_order, staged_notebook

from ptsmc.cli.main import main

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
    assert "href=\"readme.html\"" in index and "href=\"claims.html\"" in index
    claims = (book / "claims.html").read_text()
    ledger = (ROOT / "data/results/claims.txt").read_text()
    first = ledger.splitlines()[0].split(":")[0]  # "[6.1] unc_steady_state"
    assert first in claims and ("SUPPORTED" in claims or "REFUTED" in claims)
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
    with pytest.raises(ValueError, match="two notebooks are numbered 01: 01_a.ipynb and 01_b"):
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
