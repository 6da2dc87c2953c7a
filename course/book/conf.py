"""Sphinx configuration of the static book (``python -m ptsmc book --out DIR``).

Offline by construction: the notebooks are rendered from their stored outputs (myst-nb with
``nb_execution_mode = "off"``), the theme comes from PyPI (sphinx-book-theme), MathJax 3 is the
copy bundled in the ``sphinx-mathjax-offline`` package (copied into ``_static/mathjax``), and
ipywidgets' JavaScript, which myst-nb would load from a CDN, is not loaded (the gain explorer's
stored static figure is shown instead). ``ptsmc_course.book`` stages this folder together with
the notebooks, the README, the course guide and the claims ledger, and runs Sphinx on the staged
copy.
"""

project = "ptsmc"
author = "ptsmc contributors"
copyright = "the ptsmc contributors"  # noqa: A001 -- Sphinx's name for it

extensions = ["myst_nb", "sphinx.ext.mathjax", "sphinx-mathjax-offline"]

# notebooks: stored outputs only, never executed; a failing cell is shown as stored
nb_execution_mode = "off"
nb_ipywidgets_js = {}  # no require.js / html-manager from a CDN
nb_merge_streams = True
myst_enable_extensions = ["dollarmath", "amsmath"]
myst_heading_anchors = 3
suppress_warnings = ["myst.header", "mystnb.unknown_mime_type", "misc.highlighting_failure"]

exclude_patterns = ["_build", "**.ipynb_checkpoints"]
html_theme = "sphinx_book_theme"
html_title = "ptsmc: robust P + sliding-mode control, reproduced and audited"
html_theme_options = {
    "show_toc_level": 2,
    "use_download_button": False,
    "use_fullscreen_button": False,
    "use_repository_button": False,
    "navigation_with_keys": False,
}
# the course's reading fixes: wide outputs, equations and tables scroll (_static/ptsmc.css)
html_static_path = ["_static"]
html_css_files = ["ptsmc.css"]
html_last_updated_fmt = None
html_copy_source = False
html_show_sourcelink = False


def setup(app):
    """Load MathJax on every page: the sidebar shows notebook titles with math on all pages."""
    app.set_html_assets_policy("always")
