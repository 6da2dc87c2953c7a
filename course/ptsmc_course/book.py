r"""The static HTML book of the notebooks, built offline from their stored outputs.

``python -m ptsmc book --out DIR`` (see :mod:`ptsmc_course.cli`).

The build stages a Sphinx source folder in a scratch directory: ``book/conf.py`` and
``book/index.md`` of the repository (the toctrees filled with the notebooks in reading order and
the repository pages), the book's own pages (``book/api.md``, the API reference, with the
autosummary templates of ``book/_templates``), the notebooks (copies: otter-grader's raw markup
cells dropped and the CDN stylesheet of matplotlib's animation player unlinked, nothing else
changed), ``README.md`` and the repository pages of :data:`PAGES` (links rewritten for the book by
:func:`relink`), and the claims ledger ``data/results/claims.txt`` as a page. Sphinx with
myst-nb renders the stored outputs (``nb_execution_mode = "off"``: nothing is executed), runs
with ``-W`` (any warning, a stale cross-reference of the API reference among them, fails the
build), MathJax 3 comes from the ``sphinx-mathjax-offline`` package, and no step fetches
anything: the result is checked for references to other hosts (:func:`external_references`)
before it is copied into ``DIR`` through :mod:`ptsmc._util.atomic` (every output checked against
the inputs first, all files renamed into place together).
"""

from __future__ import annotations

import contextlib
import posixpath
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from ptsmc._util.atomic import check_outputs, staged_outputs, write_bytes_atomic, write_text_atomic

__all__ = ["reading_order", "staged_notebook", "external_references", "repository_pages",
           "relink", "PAGES", "build_book"]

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
    ValueError
        The folder does not exist or holds no notebook, or two notebooks share a number.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise ValueError(f"notebooks folder {str(folder)!r} not found")
    nbs = sorted(p for p in folder.glob("*.ipynb") if not p.name.startswith("."))
    if not nbs:
        raise ValueError(f"no notebooks (*.ipynb) in {str(folder)!r}")
    by_number: dict[str, Path] = {}
    for p in nbs:
        number = p.name[:2]
        if number in by_number:
            raise ValueError(f"two notebooks are numbered {number}: {by_number[number].name} and "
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


def staged_notebook(path: str | Path) -> bytes:
    """Return the notebook as the book shows it.

    Two changes to a copy, nothing else: otter-grader's raw markup cells are dropped, and the
    CDN stylesheet link of matplotlib's animation player is removed from HTML outputs (the
    theme's bundled Font Awesome draws its buttons), so the page loads nothing from outside.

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

    path = Path(path)
    try:
        nb = nbformat.read(path, as_version=4)
    except Exception as exc:  # noqa: BLE001 -- nbformat raises several types for a broken file
        raise ValueError(f"{path}: not a readable notebook ({type(exc).__name__}: {exc})") \
            from None
    nb.cells = [c for c in nb.cells if not (c.cell_type == "raw" and _OTTER_MARKUP.match(c.source))]
    for cell in nb.cells:
        for out in cell.get("outputs", []):
            html = out.get("data", {}).get("text/html")
            if html is not None:
                text = "".join(html) if isinstance(html, list) else html
                out["data"]["text/html"] = _PLAYER_CSS.sub("", text)
    return nbformat.writes(nb).encode()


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


def _stage(src_dir: Path, book_dir: Path, readme: Path, claims: Path, stage: Path,
           api: bool = True) -> list[str]:
    for name in ("conf.py", "index.md"):
        if not (book_dir / name).is_file():
            raise ValueError(f"book sources: {str(book_dir / name)!r} not found")
    docs = []
    notebooks = reading_order(src_dir)
    for nb in notebooks:
        write_bytes_atomic(stage / nb.name, staged_notebook(nb))
        docs.append(nb.stem)
    write_text_atomic(stage / "conf.py", (book_dir / "conf.py").read_text())
    # the API reference (book/api.md) and its autosummary templates (book/_templates/)
    own = []
    if api and (book_dir / "api.md").is_file():
        for f in [book_dir / "api.md", *sorted((book_dir / "_templates").rglob("*"))]:
            if f.is_file():
                (stage / f.relative_to(book_dir)).parent.mkdir(parents=True, exist_ok=True)
                write_bytes_atomic(stage / f.relative_to(book_dir), f.read_bytes())
        own = ["api"]
    if not readme.is_file():
        raise ValueError(f"README {str(readme)!r} not found")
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
        raise ValueError(f"{book_dir / 'index.md'}: no {{notebooks}} placeholder for the toctree")
    index = index.replace("{notebooks}", "\n".join(docs))
    listed = [p.with_suffix("").as_posix() for p in pages] + own
    write_text_atomic(stage / "index.md", index.replace("{pages}", "\n".join(listed)))
    write_text_atomic(stage / "readme.md", relink(readme.read_text(), "README.md", staged))
    if not claims.is_file():
        raise ValueError(f"claims ledger {str(claims)!r} not found; run python -m ptsmc reproduce")
    ledger = claims.read_text()
    fence = "`" * max(3, 1 + max((len(m) for m in re.findall(r"`+", ledger)), default=0))
    write_text_atomic(
        stage / "claims.md",
        "# Claims ledger\n\nEach claim of the paper's sections 6-7 with the metric that tests it, "
        "the measured values, the criterion and the verdict, as written by "
        "`python -m ptsmc reproduce` to `data/results/claims.txt`.\n\n"
        f"{fence}text\n{ledger}\n{fence}\n")
    return docs


def build_book(out: str | Path, *, src: str | Path = "notebooks", book: str | Path = "book",
               readme: str | Path = "README.md",
               claims: str | Path = "data/results/claims.txt", api: bool = True) -> Path:
    """Build the static HTML book into ``out``; return the path of its ``index.html``.

    Parameters
    ----------
    out : str or Path
        Destination folder (created); must not hold any of the inputs.
    src : str or Path
        The notebooks (rendered from their stored outputs, in :func:`reading_order`).
    book : str or Path
        The book sources: ``conf.py`` and ``index.md`` (with a ``{notebooks}`` placeholder).
    readme, claims : str or Path
        The README and the claims ledger, each rendered as a page; the repository pages of
        :data:`PAGES` are found beside the README.
    api : bool
        Include the API reference (``book/api.md``: autosummary pages of every ptsmc module,
        built nitpicky). ``False`` builds the rest alone, faster.

    Returns
    -------
    Path
        ``out/index.html``.

    Raises
    ------
    ValueError
        A missing input, an ``out`` that is or holds an input folder, a Sphinx build that
        fails, or a built page that references another host.
    """
    out = Path(out)
    src_dir, book_dir = Path(src), Path(book)
    readme, claims = Path(readme), Path(claims)
    if not str(out).strip():
        raise ValueError("--out must name a folder")
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {str(out)!r} exists and is not a folder")
    for name, folder in (("--src", src_dir), ("book sources", book_dir)):
        o, f = out.resolve(), folder.resolve()
        if o == f or f.is_relative_to(o):
            raise ValueError(f"--out {str(out)!r} holds the {name} folder {str(folder)!r}; "
                             f"choose an empty folder elsewhere")
    for file in (readme, claims):
        if file.resolve().is_relative_to(out.resolve()):
            raise ValueError(f"--out {str(out)!r} holds the input {str(file)!r}")
    with tempfile.TemporaryDirectory(prefix="ptsmc-book-") as tmp:
        stage, html, doctrees = Path(tmp) / "src", Path(tmp) / "html", Path(tmp) / "doctrees"
        stage.mkdir()
        _stage(src_dir, book_dir, readme, claims, stage, api=api)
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
            raise ValueError(f"the Sphinx build failed: {shown}{more}")
        ext = external_references(html)
        if ext:
            raise ValueError(f"the built book references {len(ext)} outside address(es), e.g. "
                             f"{ext[0]}; it would not work offline")
        files = [f for f in sorted(html.rglob("*")) if f.is_file() and f.name != ".buildinfo"]
        outputs = [(out / f.relative_to(html), f) for f in files]
        root = readme.resolve().parent
        inputs = [*reading_order(src_dir), readme, claims, book_dir / "conf.py",
                  book_dir / "index.md", *(root / p for p in repository_pages(root))]
        check_outputs([("--out", t) for t, _ in outputs], inputs=inputs, make_folders=True)
        for target, _ in outputs:
            target.parent.mkdir(parents=True, exist_ok=True)
        with staged_outputs():  # all or nothing: renamed into place together at the end
            for target, f in outputs:
                write_bytes_atomic(target, f.read_bytes())
            write_text_atomic(out / ".nojekyll", "")
    return out / "index.html"
