"""Sphinx configuration of the static book (``python -m ptsmc book --out DIR``).

Offline by construction: the notebooks are rendered from their stored outputs (myst-nb with
``nb_execution_mode = "off"``), the theme comes from PyPI (sphinx-book-theme), MathJax 3 is the
copy bundled in the ``sphinx-mathjax-offline`` package (copied into ``_static/mathjax``), and
ipywidgets' JavaScript, which myst-nb would load from a CDN, is not loaded (the gain explorer's
stored static figure is shown instead). ``ptsmc_course.book`` stages this folder together with
the notebooks, the README, the course guide and the claims ledger, and runs Sphinx on the staged
copy.
"""

import re

project = "ptsmc"
author = "ptsmc contributors"
copyright = "the ptsmc contributors"  # noqa: A001 -- Sphinx's name for it

extensions = ["myst_nb", "sphinx.ext.mathjax", "sphinx-mathjax-offline"]

# The API reference (api.md): autosummary pages of every ptsmc module, rendered from the numpydoc
# docstrings. nitpicky: a cross-reference to a name that does not exist is a warning, and the
# build (sphinx -W, ptsmc_course.book) fails on it. Offline, so no intersphinx: references to
# other packages' names (numpy, scipy, python-control, the standard library) are not resolved and
# not checked; every ptsmc name is.
extensions += ["sphinx.ext.autodoc", "sphinx.ext.autosummary", "numpydoc"]
templates_path = ["_templates"]
autosummary_generate = True
autodoc_typehints = "none"          # the numpydoc sections state the types
numpydoc_show_class_members = False  # autodoc documents the members themselves
numpydoc_xref_param_type = False
nitpicky = True
# names of other packages and of Python itself are not checked (no intersphinx offline)
nitpick_ignore_regex = [(r"py:.*", r"(numpy|np|scipy|control|ct|picos|cvxopt|matplotlib|mpl|numba|"
                                   r"dask|distributed|tqdm|otter|nbformat|ipywidgets|os|sys|io|"
                                   r"pathlib|argparse|signal|subprocess|concurrent|collections|"
                                   r"typing|dataclasses|tempfile|importlib|contextlib|threading|"
                                   r"tomllib|fcntl|errno)(\..+)?"),
                        (r"py:.*", r"int|float|complex|str|bytes|bool|list|dict|tuple|set|None|"
                                   r"object|type|callable|iterable|sequence|mapping|"
                                   r"open|Path|Exception|[A-Za-z]*Error|KeyboardInterrupt")]


def _resolve_unqualified(app, env, node, contnode):
    """Resolve a ptsmc name written without its module (``:class:`Plant```) as ``.Plant`` would.

    Sphinx looks an unqualified name up in the current module only; this looks it up among every
    documented ptsmc object ending in ``.Plant`` (Sphinx's own ``.name`` search). A name written
    in full (``ptsmc....``) is not retried: if it does not exist, the build fails on it.
    """
    target = node.get("reftarget", "")
    if node.get("refdomain") != "py" or target.startswith("ptsmc.") or node.get("refspecific"):
        return None
    node["refspecific"] = True
    try:
        return env.get_domain("py").resolve_xref(env, node["refdoc"], app.builder, node["reftype"],
                                                 target, node, contnode)
    finally:
        node["refspecific"] = False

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


_LITERAL = re.compile(r"(``.+?``)")


def _escape_bars(app, what, name, obj, options, lines):
    """Escape ``|`` outside inline literals in a docstring, for Sphinx.

    The docstrings write absolute values and norms as ``|x|``, which reStructuredText would read
    as substitution references.
    """
    for i, line in enumerate(lines):
        if "|" in line:
            lines[i] = "".join(part if part.startswith("``") else part.replace("|", r"\|")
                               for part in _LITERAL.split(line))


def setup(app):
    """Connect the book's hooks.

    MathJax on every page (the sidebar shows notebook titles with math on all pages); unqualified
    ptsmc names resolved (:func:`_resolve_unqualified`); the docstrings' bars escaped
    (:func:`_escape_bars`).
    """
    app.set_html_assets_policy("always")
    app.connect("missing-reference", _resolve_unqualified)
    app.connect("autodoc-process-docstring", _escape_bars, priority=600)  # after numpydoc's
