"""The book's API reference and pages: stale cross-references fail the build, repository pages
are staged with their links rewritten for the book.

The whole book (notebooks, pages, API reference) is built by ``test_book.py`` and by CI
(``python -m ptsmc book``, which runs Sphinx with ``-W``); here a two-page Sphinx project with the
book's own ``conf.py`` checks the nitpicky rules on a module written for the test.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import textwrap

import pytest
from helpers import ROOT_DIR
from ptsmc_course.book import PAGES, relink, repository_pages

BOOK = ROOT_DIR / "course" / "book"


def _sphinx(tmp_path, docstring: str) -> subprocess.CompletedProcess:
    """Build (dummy builder, -W) a page documenting a module whose docstring is ``docstring``,
    beside a module that defines ``Widget``."""
    src = tmp_path / "src"
    src.mkdir()
    shutil.copy(BOOK / "conf.py", src / "conf.py")
    shutil.copytree(BOOK / "_static", src / "_static")  # conf.py names its stylesheet
    (tmp_path / "widget_module.py").write_text(
        '"""Widgets."""\n\n__all__ = ["Widget"]\n\n\nclass Widget:\n    """A widget."""\n')
    (tmp_path / "stale_ref_module.py").write_text(f'"""{docstring}"""\n')
    (src / "index.md").write_text(textwrap.dedent("""\
        # Test

        ```{eval-rst}
        .. automodule:: widget_module
           :members:

        .. automodule:: stale_ref_module
        ```
        """))
    env = {"PYTHONPATH": str(tmp_path), "PATH": "/usr/bin:/bin"}
    return subprocess.run([sys.executable, "-m", "sphinx", "-b", "dummy", "-q", "-W", "--keep-going",
                           str(src), str(tmp_path / "out")], capture_output=True, text=True, env=env)


@pytest.mark.slow
def test_a_stale_ptsmc_reference_fails_the_build(tmp_path):
    """A module path that no longer exists, and a name that nothing defines, each fail it."""
    proc = _sphinx(tmp_path, "Uses :func:`ptsmc.metrics.summary`, :class:`ptsmc.plant.Plant` "
                             "and :func:`no_such_function`.")
    assert proc.returncode != 0
    for kind, name in (("func", "ptsmc.metrics.summary"), ("class", "ptsmc.plant.Plant"),
                       ("func", "no_such_function")):
        assert f"py:{kind} reference target not found: {name}" in proc.stderr


@pytest.mark.slow
def test_unqualified_names_other_packages_and_bars_pass(tmp_path):
    """``Widget`` resolves to the one documented object of that name in another module; numpy's
    names are not checked (no intersphinx offline); ``|x|`` is an absolute value."""
    proc = _sphinx(tmp_path, "Uses :class:`Widget`, :func:`numpy.linalg.solve` and |x| <= 1.")
    assert proc.returncode == 0, proc.stderr


NB = "02_scenario_simulations.ipynb"
STAGED = {"README.md": "readme.md", "docs/cli.md": "docs/cli.md", "CHANGELOG.md": "CHANGELOG.md",
          f"notebooks/{NB}": NB}


@pytest.mark.parametrize("page, text, want", [
    ("README.md", "[cli](docs/cli.md#montecarlo)", "[cli](docs/cli.md#montecarlo)"),
    ("README.md", f"[nb 02](notebooks/{NB})", f"[nb 02]({NB})"),
    ("docs/cli.md", "[the README](../README.md)", "[the README](../readme.md)"),
    ("docs/cli.md", "[history](../CHANGELOG.md)", "[history](../CHANGELOG.md)"),
    ("docs/cli.md", f"[nb](../notebooks/{NB})", f"[nb](../{NB})"),
    ("docs/cli.md", "[LICENSE](../LICENSE) and [g](guarantees.md)", "LICENSE and g"),
    ("docs/cli.md", "[w](https://example.org/x) [top](#usage)", "[w](https://example.org/x) [top](#usage)"),
], ids=["page", "notebook", "up-to-readme", "up", "up-to-notebook", "not-in-book", "web-and-anchor"])
def test_relink_points_links_at_the_staged_pages(page, text, want):
    assert relink(text, page, STAGED) == want


def test_the_repository_pages_of_the_book_exist_in_order():
    pages = [p.as_posix() for p in repository_pages(ROOT_DIR)]
    assert pages[0] == "course/README.md" and pages[-1] == "CHANGELOG.md"
    assert {"docs/cli.md", "docs/design.md", "docs/development.md", "benchmarks/RESULTS.md"} <= set(pages)
    assert all((ROOT_DIR / p).is_file() for p in pages) and len(PAGES) == 5
