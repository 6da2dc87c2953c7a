r"""The static HTML book of the notebooks, built offline from their stored outputs.

``python -m ptsmc book --out DIR [--edition instructor|student]`` (see :mod:`ptsmc_course.cli`).

The build stages a Sphinx source folder in a scratch directory: ``book/conf.py``, ``book/index.md``
(the toctree filled with the notebooks in reading order) and ``book/_static`` of the repository,
the notebooks (copies: otter-grader's raw markup cells dropped, the CDN stylesheet of matplotlib's
animation player unlinked, the notebook's set-up lines (``%config``, ``%matplotlib``, nbval markers)
taken out of the shown code, and the long assert-only Checks cells folded (``hide-input``); nothing
else changed), ``README.md`` and the repository pages of :data:`PAGES` (the course guide, the
``docs/`` pages, the benchmarks, the changelog; their links rewritten for the book by
:func:`relink`), the API reference (``book/api.md`` with the autosummary templates of
``book/_templates``) and the claims ledger ``data/results/claims.txt`` as a page of tables
(:func:`ledger_markdown`).

Two editions. ``instructor`` (the default) shows every notebook as stored, the exercise notebooks
with their solutions and tests. ``student`` shows the exercise notebooks (the otter master
notebooks) as the student edition has them (:func:`ptsmc_course.edition.student_notebook`:
skeletons, public tests only, no solution line, no hidden test), with the stored outputs of their
lesson cells, and every other notebook as stored; the build refuses if a solution or hidden-test
line of a master notebook is in the built pages (:func:`leaked_in_pages`).

Sphinx with myst-nb renders the stored outputs (``nb_execution_mode = "off"``: nothing is
executed) and runs with ``-W`` (any warning, a stale cross-reference of the API reference among
them, fails the build), MathJax 3 comes from the ``sphinx-mathjax-offline`` package, and no step
fetches anything: the result is checked for references to other hosts (:func:`external_references`)
before it is copied into ``DIR`` through :mod:`ptsmc._util.atomic` (every output checked against
the inputs first, all files renamed into place together).
"""

from __future__ import annotations

import contextlib
import posixpath
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from ptsmc._util.atomic import check_outputs, staged_outputs, write_bytes_atomic, write_text_atomic
from ptsmc.errors import InputError, SolverError

__all__ = ["EDITIONS", "PAGES", "reading_order", "staged_notebook", "external_references",
           "repository_pages", "relink", "ledger_markdown", "leaked_in_pages", "build_book"]

#: the book's editions
EDITIONS = ("instructor", "student")
# lines of a code cell that set the notebook up for its kernel or its tests, not for the reader
_SETUP_LINE = re.compile(r"^\s*(%(config|matplotlib)\b|#\s*NBVAL_\w+)")

_OTTER_MARKUP = re.compile(r"^\s*#\s*(ASSIGNMENT\s+CONFIG|(BEGIN|END)\s+(QUESTION|SOLUTION|TESTS))",
                           re.IGNORECASE)
# the Font Awesome 4 stylesheet that matplotlib's animation player (``to_jshtml``) links from a CDN;
# the theme's bundled Font Awesome (loaded on every page) draws the player's buttons instead
_PLAYER_CSS = re.compile(r"<link[^>]*href=[\"']https?://[^\"']*font-awesome[^\"']*[\"'][^>]*>",
                         re.IGNORECASE)
# src/href attributes that point at another host (http:, https:, protocol-relative //host)
_EXTERNAL = re.compile(r"""(?:src|href)\s*=\s*["']((?:https?:)?//[^"']+)["']""", re.IGNORECASE)
# JavaScript/CSS that loads from another host: url(...), import(...), fetch("http...")
_EXTERNAL_LOAD = re.compile(r"""(?:url\(|import\(|fetch\(|\.src\s*=\s*)["']?(https?://[^"')\s]+)""")


def reading_order(folder: str | Path) -> list[Path]:
    """Return the notebooks of ``folder`` in reading order: by their two-digit number.

    Parameters
    ----------
    folder : str or Path
        The notebooks folder; each notebook's name starts with its two-digit number.

    Returns
    -------
    list of Path
        Sorted by name, i.e. by number (the notebooks are numbered in reading order).

    Raises
    ------
    InputError
        The folder does not exist or holds no notebook, or two notebooks share a number.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError(f"notebooks folder {str(folder)!r} not found")
    nbs = sorted(p for p in folder.glob("*.ipynb") if not p.name.startswith("."))
    if not nbs:
        raise InputError(f"no notebooks (*.ipynb) in {str(folder)!r}")
    by_number: dict[str, Path] = {}
    for p in nbs:
        number = p.name[:2]
        if number in by_number:
            raise InputError(f"two notebooks are numbered {number}: {by_number[number].name} and "
                             f"{p.name}")
        by_number[number] = p
    return nbs


def external_references(html_dir: str | Path) -> list[str]:
    """Find references to other hosts in the built pages: ``file: url`` for each, sorted.

    Scans every ``.html`` file's ``src``/``href`` attributes that a browser loads on its own
    (scripts, styles, images, iframes: ``<a href>`` links that a reader may follow are
    allowed) and every ``.js``/``.css`` file for ``url(...)``/``import(...)``/``fetch(...)`` of
    an ``http(s)`` address.

    Parameters
    ----------
    html_dir : str or Path
        The built book.

    Returns
    -------
    list of str
        ``"page: address"`` for each outside reference; empty for an offline book.
    """
    root = Path(html_dir)
    found = []
    for path in sorted(root.rglob("*")):
        if path.suffix not in (".html", ".js", ".css") or not path.is_file():
            continue
        text = path.read_text(errors="replace")
        if path.suffix == ".html":
            for tag in re.finditer(r"<(script|link|img|iframe|source|video|audio)\b[^>]*>", text,
                                   re.IGNORECASE):
                for m in _EXTERNAL.finditer(tag.group(0)):
                    if tag.group(1).lower() == "link" and "stylesheet" not in tag.group(0) \
                            and "preload" not in tag.group(0) and "icon" not in tag.group(0):
                        continue  # <link rel="canonical"/"next"...>: not loaded
                    found.append(f"{path.relative_to(root)}: {m.group(1)}")
        else:
            for m in _EXTERNAL_LOAD.finditer(text):
                found.append(f"{path.relative_to(root)}: {m.group(1)}")
    return sorted(set(found))


def _reader_source(source: str) -> str:
    """Drop the set-up lines (and the comments that explain them) from a cell's shown code."""
    lines = source.splitlines()
    keep = [True] * len(lines)
    for i, line in enumerate(lines):
        if _SETUP_LINE.match(line):
            keep[i] = False
            j = i - 1
            while j >= 0 and lines[j].lstrip().startswith("#") and keep[j]:
                keep[j] = False
                j -= 1
            j = i + 1  # the parenthesised remark that explains a marker, just below it
            while j < len(lines) and lines[j].lstrip().startswith("# ("):
                keep[j] = False
                j += 1
    return "\n".join(ln for ln, k in zip(lines, keep, strict=True) if k).strip("\n")


def _is_checks_cell(source: str) -> bool:
    """Tell a long cell of asserts: at least 8 code lines, half of them ``assert``."""
    lines = [ln.strip() for ln in source.splitlines() if ln.strip() and not ln.strip().startswith("#")]
    return len(lines) >= 8 and sum(ln.startswith("assert") for ln in lines) >= 0.5 * len(lines)


def _prepare(nb):
    """Make the reader's changes to a notebook node in place (see :func:`staged_notebook`)."""
    nb.cells = [c for c in nb.cells if not (c.cell_type == "raw" and _OTTER_MARKUP.match(c.source))]
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        tags = cell.metadata.setdefault("tags", [])
        shown = _reader_source(cell.source)
        if shown != cell.source.strip("\n"):
            cell.source = shown
            if not shown and "remove-input" not in tags:
                tags.append("remove-input")
        if _is_checks_cell(cell.source) and "hide-input" not in tags:
            tags.append("hide-input")
        for out in cell.get("outputs", []):
            html = out.get("data", {}).get("text/html")
            if html is not None:
                text = "".join(html) if isinstance(html, list) else html
                out["data"]["text/html"] = _PLAYER_CSS.sub("", text)
    return nb


def _read(path: Path):
    import nbformat

    try:
        return nbformat.read(path, as_version=4)
    except Exception as exc:  # noqa: BLE001 -- nbformat raises several types for a broken file
        raise InputError(f"{path}: not a readable notebook ({type(exc).__name__}: {exc})") \
            from None


def staged_notebook(path: str | Path) -> bytes:
    """Return the notebook as the book shows it.

    Changes to a copy, nothing else: otter-grader's raw markup cells are dropped; the CDN
    stylesheet link of matplotlib's animation player is removed from HTML outputs (the theme's
    bundled Font Awesome draws its buttons), so the page loads nothing from outside; the set-up
    lines of a code cell (``%config``, ``%matplotlib``, ``# NBVAL_...`` markers, and the comment
    just above them) are taken out of the shown code, a cell left empty shows its outputs only
    (``remove-input``); a long cell of asserts (the Checks cell) is folded (``hide-input``).

    Parameters
    ----------
    path : str or Path
        A notebook.

    Returns
    -------
    bytes
        The staged copy, serialised (nbformat 4).
    """
    import nbformat

    return nbformat.writes(_prepare(_read(Path(path)))).encode()


def _with_lesson_outputs(student, master):
    """Give the student notebook's lesson cells the master's stored outputs (same source)."""
    from ptsmc_course.edition import _blocks

    stored: dict[str, list] = {}
    for cell, block in _blocks(master):
        if cell.cell_type == "code" and block is None:
            stored.setdefault(cell.source, []).append(cell)
    for cell in student.cells:
        if cell.cell_type == "code" and stored.get(cell.source):
            src = stored[cell.source].pop(0)
            cell.outputs = src.get("outputs", [])
            cell.execution_count = src.get("execution_count")
    return student


def _student_page(path: Path) -> bytes:
    import nbformat

    from ptsmc_course.edition import is_master_notebook, student_notebook

    master = _read(path)
    if not is_master_notebook(master):
        return staged_notebook(path)
    nb = _with_lesson_outputs(student_notebook(path), master)
    # the first cell sets up the checks for a kernel; a reader of the book has none
    nb.cells = [c for c in nb.cells if not (c.cell_type == "code"
                                            and "notebook_grader(" in c.source)]
    return nbformat.writes(_prepare(nb)).encode()


def _label(key: str) -> str:
    return "claim-" + re.sub(r"[^a-z0-9]+", "-", key.lower())


def _cell_text(text: str) -> str:
    return text.replace("|", "\\|").strip()


_CLAIM = re.compile(r"^\[(?P<section>[^\]]+)\]\s+(?P<key>\S+):\s+(?P<verdict>[A-Z][A-Z \-]*?)"
                    r"(?:\s+\((?P<runs>.*)\))?\s*$")


def _ledger_blocks(text: str):
    """Split the ledger text into claims (dicts) and the plain lines between them (str)."""
    items: list = []
    claim, pending = None, ""
    for line in text.splitlines():
        m = _CLAIM.match(line)
        if m:
            claim = {**m.groupdict(), "fields": [], "checks": []}
            items.append(claim)
            continue
        if claim is not None and line.startswith("  ") and line.strip():
            # format_ledger: two spaces, the label padded to 10 characters, the text; a
            # continuation or a comparison line has no label
            if line[2] != " ":
                claim["fields"].append([line[2:12].strip(), line[12:].strip()])
            elif re.search(r", holds \d+/\d+( \(.*\))?\s*$", line):
                claim["checks"].append((pending + " " + line.strip()).strip())
                pending = ""
            elif claim["checks"]:  # a comparison wrapped over two lines
                pending = (pending + " " + line.strip()).strip()
            elif claim["fields"]:
                claim["fields"][-1][1] += " " + line.strip()
            continue
        claim = None
        if line.strip():
            items.append(line.strip())
    return items


def ledger_markdown(text: str) -> str:
    """Render the claims ledger (``format_ledger``'s text) as MyST markdown tables.

    A table of every claim (section, name, verdict, runs), then for each claim a table of its
    fields (claim, metric, criterion, note, ...) and one of its comparisons; lines outside the
    claims (a heading of a list, the summary) are kept as paragraphs.

    Parameters
    ----------
    text : str
        The ledger as written to ``claims.txt``.

    Returns
    -------
    str
    """
    items = _ledger_blocks(text)
    claims = [c for c in items if isinstance(c, dict)]
    out = ["| section | claim | verdict | runs |", "|---|---|---|---|"]
    out += [f"| {_cell_text(c['section'])} | {{ref}}`{c['key']} <{_label(c['key'])}>` | "
            f"**{_cell_text(c['verdict'])}** | {_cell_text(c['runs'] or '')} |" for c in claims]
    out.append("")
    for item in items:
        if isinstance(item, str):
            out += [_cell_text(item).replace("\\|", "|"), ""]
            continue
        out += [f"({_label(item['key'])})=", f"## [{item['section']}] {item['key']}: "
                f"{item['verdict']}", ""]
        if item["runs"]:
            out += [f"Runs: {item['runs']}.", ""]
        if item["fields"]:
            out += ["| | |", "|---|---|"]
            out += [f"| {name} | {_cell_text(value)} |" for name, value in item["fields"]]
            out.append("")
        if item["checks"]:
            out += ["| comparison |", "|---|"] + [f"| {_cell_text(c)} |" for c in item["checks"]]
            out.append("")
    return "\n".join(out)


#: the repository pages of the book (glob patterns relative to the repository, in book order)
PAGES = ("course/README.md", "docs/*.md", "benchmarks/README.md", "benchmarks/RESULTS.md",
         "CHANGELOG.md")


def repository_pages(root: str | Path) -> list[Path]:
    """Return the repository's markdown pages that the book shows beside the README, in order.

    The course guide, the ``docs/`` pages (sorted by name), the benchmarks' README and results,
    and the changelog: those of :data:`PAGES` that exist under ``root``.

    Parameters
    ----------
    root : str or Path
        The repository (the README's folder).

    Returns
    -------
    list of Path
        Paths relative to ``root``.
    """
    root = Path(root)
    found = []
    for pattern in PAGES:
        found += sorted(p.relative_to(root) for p in root.glob(pattern) if p.is_file())
    return found


_LINK = re.compile(r"\[([^\]]*)\]\(([^)\s]+)\)")


def relink(text: str, page: str, staged: dict[str, str]) -> str:
    """Rewrite a page's relative markdown links for the book's layout.

    Parameters
    ----------
    text : str
        The page, as written in the repository.
    page : str
        Its path relative to the repository (``docs/cli.md``).
    staged : dict of str to str
        Repository path -> path in the book's sources, for every page and notebook the book shows.

    Returns
    -------
    str
        A link to a file the book shows points at its page; a link to any other file of the
        repository becomes its text alone (the book does not carry that file); web links and
        anchors within the page are kept as they are.
    """
    here = posixpath.dirname(page)
    there = posixpath.dirname(staged[page])

    def repl(m: re.Match) -> str:
        label, target = m.group(1), m.group(2)
        if re.match(r"[a-z][a-z0-9+.-]*:|#", target, re.IGNORECASE):
            return m.group(0)
        path, _, anchor = target.partition("#")
        key = posixpath.normpath(posixpath.join(here, path))
        if key not in staged:
            return label
        new = posixpath.relpath(staged[key], there or ".")
        return f"[{label}]({new}{'#' + anchor if anchor else ''})"

    return _LINK.sub(repl, text)


#: files of the book folder that are not pages of the book
_NOT_STAGED = ("index.md", "browser_check.py", "__pycache__", ".ipynb_checkpoints")


def _stage(src_dir: Path, book_dir: Path, readme: Path, claims: Path, stage: Path,
           edition: str, api: bool) -> list[str]:
    for name in ("conf.py", "index.md"):
        if not (book_dir / name).is_file():
            raise InputError(f"book sources: {str(book_dir / name)!r} not found")
    docs = []
    notebooks = reading_order(src_dir)
    for nb in notebooks:
        page = _student_page(nb) if edition == "student" else staged_notebook(nb)
        write_bytes_atomic(stage / nb.name, page)
        docs.append(nb.stem)
    # the book folder as it is (conf.py, _static, the API reference and its templates), the
    # index filled in
    skip = _NOT_STAGED if api else (*_NOT_STAGED, "api.md", "_templates")
    for item in sorted(book_dir.iterdir()):
        if item.name in skip:
            continue
        if item.is_dir():
            shutil.copytree(item, stage / item.name,
                            ignore=shutil.ignore_patterns(*_NOT_STAGED[2:]))
        else:
            write_bytes_atomic(stage / item.name, item.read_bytes())
    if not readme.is_file():
        raise InputError(f"README {str(readme)!r} not found")
    root = readme.resolve().parent
    pages = repository_pages(root)
    staged = {p.as_posix(): p.as_posix() for p in pages}
    staged["README.md"] = "readme.md"
    for nb in notebooks:
        with contextlib.suppress(ValueError):
            staged[nb.resolve().relative_to(root).as_posix()] = nb.name
    for p in pages:
        (stage / p).parent.mkdir(parents=True, exist_ok=True)
        write_text_atomic(stage / p, relink((root / p).read_text(), p.as_posix(), staged))
    index = (book_dir / "index.md").read_text()
    if "{notebooks}" not in index:
        raise InputError(f"{book_dir / 'index.md'}: no {{notebooks}} placeholder for the toctree")
    note = ("This is the **student edition**: the exercise notebooks are shown as students get "
            "them, without solutions and hidden tests." if edition == "student" else
            "This is the **instructor edition**: the exercise notebooks are shown with their "
            "solutions and tests (`--edition student` builds the book without them).")
    listed = [p.with_suffix("").as_posix() for p in pages] + (["api"] if api else [])
    write_text_atomic(stage / "index.md", index.replace("{notebooks}", "\n".join(docs))
                      .replace("{pages}", "\n".join(listed)).replace("{edition}", note))
    write_text_atomic(stage / "readme.md", relink(readme.read_text(), "README.md", staged))
    if not claims.is_file():
        raise InputError(f"claims ledger {str(claims)!r} not found; run python -m ptsmc reproduce")
    write_text_atomic(
        stage / "claims.md",
        "# Claims ledger\n\nEach claim with the metric that tests it, the measured values, the "
        "criterion and the verdict, as written by `python -m ptsmc reproduce` to "
        "`data/results/claims.txt`.\n\n" + ledger_markdown(claims.read_text()) + "\n")
    return docs


def _visible_text(html: str) -> str:
    """Return a page's text as a reader sees it (no tags, entities decoded, spaces collapsed)."""
    import html as html_mod

    text = re.sub(r"<(script|style)\b.*?</\1>", " ", html, flags=re.S | re.I)
    text = html_mod.unescape(re.sub(r"<[^>]+>", "", text))
    return re.sub(r"\s+", " ", text)


def leaked_in_pages(html_dir: str | Path, masters) -> list[str]:
    """Solution and hidden-test lines of the master notebooks found in their built pages.

    Parameters
    ----------
    html_dir : str or Path
        The built book.
    masters : iterable of Path
        The otter master notebooks; each one's page is ``<stem>.html``.

    Returns
    -------
    list of str
        ``"page: line"`` for each line found; empty for a student edition that keeps them.
    """
    from ptsmc_course.edition import _blocks, hidden_test_lines, solution_lines

    found = []
    for path in masters:
        nb = _read(Path(path))
        page = Path(html_dir) / f"{Path(path).stem}.html"
        text = _visible_text(page.read_text()) if page.is_file() else ""
        # a secret line that the lesson itself also shows (``ds = load_dataset()``) is no leak
        lesson = re.sub(r"\s+", " ", "\n".join(c.source for c, block in _blocks(nb)
                                                if block is None))
        for line in sorted(solution_lines(nb) | hidden_test_lines(nb)):
            key = re.sub(r"\s+", " ", line).strip()
            if key in text and key not in lesson:
                found.append(f"{page.name}: {line}")
    return found


def build_book(out: str | Path, *, src: str | Path = "notebooks", book: str | Path = "book",
               readme: str | Path = "README.md", claims: str | Path = "data/results/claims.txt",
               edition: str = "instructor", api: bool = True) -> Path:
    """Build the static HTML book into ``out``; return the path of its ``index.html``.

    Parameters
    ----------
    out : str or Path
        Destination folder (created); must not hold any of the inputs.
    src : str or Path
        The notebooks (rendered from their stored outputs, in :func:`reading_order`).
    book : str or Path
        The book sources: ``conf.py``, ``index.md`` (with a ``{notebooks}`` placeholder and,
        optionally, ``{edition}``), ``_static`` and any page of their own.
    readme, claims : str or Path
        The README and the claims ledger, each rendered as a page; the repository pages of
        :data:`PAGES` (the course guide among them) are found beside the README.
    edition : {"instructor", "student"}
        See the module docstring.
    api : bool
        Include the API reference (``book/api.md``: autosummary pages of every ptsmc module,
        built nitpicky). ``False`` builds the rest alone, faster.

    Returns
    -------
    Path
        ``out/index.html``.

    Raises
    ------
    InputError
        A missing input, an unknown edition, an ``out`` that is or holds an input folder, a
        built page that references another host, or (student edition) a solution or
        hidden-test line in a built page.
    SolverError
        The Sphinx build fails.
    """
    from ptsmc_course.edition import is_master_notebook

    if edition not in EDITIONS:
        raise InputError(f"edition must be one of {', '.join(EDITIONS)}, got {edition!r}")
    out = Path(out)
    src_dir, book_dir = Path(src), Path(book)
    readme, claims = Path(readme), Path(claims)
    if not str(out).strip():
        raise InputError("--out must name a folder")
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {str(out)!r} exists and is not a folder")
    for name, folder in (("--src", src_dir), ("book sources", book_dir)):
        o, f = out.resolve(), folder.resolve()
        if o == f or f.is_relative_to(o):
            raise InputError(f"--out {str(out)!r} holds the {name} folder {str(folder)!r}; "
                             f"choose an empty folder elsewhere")
    for file in (readme, claims):
        if file.resolve().is_relative_to(out.resolve()):
            raise InputError(f"--out {str(out)!r} holds the input {str(file)!r}")
    with tempfile.TemporaryDirectory(prefix="ptsmc-book-") as tmp:
        stage, html, doctrees = Path(tmp) / "src", Path(tmp) / "html", Path(tmp) / "doctrees"
        stage.mkdir()
        _stage(src_dir, book_dir, readme, claims, stage, edition, api)
        # -W: any warning fails the build, a stale cross-reference of the API reference among them
        # (conf.py sets nitpicky); --keep-going reports them all
        cmd = [sys.executable, "-m", "sphinx", "-b", "html", "-q", "-W", "--keep-going", "-d",
               str(doctrees), str(stage), str(html)]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            lines = [ln for ln in (proc.stderr or proc.stdout).splitlines() if ln.strip()]
            problems = [ln for ln in lines if "WARNING" in ln or "ERROR" in ln]
            shown = problems[0] if problems else lines[-1] if lines else "no message"
            more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
            raise SolverError(f"the Sphinx build failed: {shown}{more}")
        ext = external_references(html)
        if ext:
            raise InputError(f"the built book references {len(ext)} outside address(es), e.g. "
                             f"{ext[0]}; it would not work offline")
        if edition == "student":
            masters = [p for p in reading_order(src_dir) if is_master_notebook(_read(p))]
            leaks = leaked_in_pages(html, masters)
            if leaks:
                raise InputError(f"the student edition of the book shows {len(leaks)} solution "
                                 f"or hidden-test line(s), e.g. {leaks[0]!r}")
        files = [f for f in sorted(html.rglob("*")) if f.is_file() and f.name != ".buildinfo"]
        outputs = [(out / f.relative_to(html), f) for f in files]
        root = readme.resolve().parent
        inputs = [*reading_order(src_dir), readme, claims,
                  *(f for f in book_dir.rglob("*") if f.is_file()),
                  *(root / p for p in repository_pages(root))]
        check_outputs([("--out", t) for t, _ in outputs], inputs=inputs, make_folders=True)
        for target, _ in outputs:
            target.parent.mkdir(parents=True, exist_ok=True)
        with staged_outputs():  # all or nothing: renamed into place together at the end
            for target, f in outputs:
                write_bytes_atomic(target, f.read_bytes())
            write_text_atomic(out / ".nojekyll", "")
    return out / "index.html"
