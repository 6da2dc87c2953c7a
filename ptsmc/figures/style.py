"""The one style of every ptsmc figure: a colour, line style and marker per controller.

Each controller keeps its colour (colour-blind safe Okabe-Ito hues of different lightness), line
style and marker in every figure, so curves can be told apart in greyscale print as well;
:func:`save_figure` writes a figure atomically (300-dpi PNG or vector PDF).
"""

from __future__ import annotations

import io
from pathlib import Path

from matplotlib.figure import Figure
from matplotlib.layout_engine import PlaceHolderLayoutEngine

from ptsmc._util.atomic import check_target, write_bytes_atomic
from ptsmc.errors import InputError, InputTypeError
from ptsmc.problem.controllers import CONTROLLER_LABELS

__all__ = [
    "DRAW_ORDER",
    "LINE_WIDTH",
    "SCREEN_DPI",
    "FILE_DPI",
    "N_MARKERS",
    "SERIES_DASHES",
    "CONTROLLER_STYLES",
    "CONTROLLER_COLORS",
    "DESIRED_STYLE",
    "controller_style",
    "freeze_layout",
    "LAYOUT_GRID",
    "save_figure",
]

#: one style per controller, the same in every figure of ptsmc: colour (colour-blind safe
#: Okabe-Ito hues of different lightness), line style and marker, so that each curve can be told
#: apart in greyscale print as well as in colour
CONTROLLER_STYLES: dict[str, dict] = {
    "proposed": {"color": "#D55E00", "linestyle": "-", "marker": "o"},             # vermillion
    "ctc": {"color": "#0072B2", "linestyle": (0, (5, 2)), "marker": "s"},         # blue, dashed
    "smc": {"color": "#009E73", "linestyle": (0, (1, 1.5)), "marker": "^"},       # green, dotted
    "pdsmc": {"color": "#CC79A7", "linestyle": (0, (6, 2, 1, 2)), "marker": "D"},  # purple, dash-dot
    "zero": {"color": "#555555", "linestyle": (0, (2, 2)), "marker": "x"},        # grey
}


#: one colour per controller (the ``color`` of :data:`CONTROLLER_STYLES`)
CONTROLLER_COLORS: dict[str, str] = {k: v["color"] for k, v in CONTROLLER_STYLES.items()}


#: the desired trajectory of eq. (67): a thick light-grey line drawn under the controllers
DESIRED_STYLE: dict = {"color": "0.72", "linestyle": "-", "linewidth": 3.2, "label": "desired",
                       "zorder": 1}


#: drawing order of the compared laws: the proposed law on top
DRAW_ORDER = ("ctc", "smc", "pdsmc", "proposed")
#: line width of a controller's curve [pt]
LINE_WIDTH = 1.1
#: resolution on screen (notebooks, the book) and of PNG files [dpi]
SCREEN_DPI = 110
FILE_DPI = 300
#: markers per curve: enough to identify it, few enough not to clutter
N_MARKERS = 9
#: dash patterns of numbered series (columns) in the teaching plots, for greyscale print
SERIES_DASHES = ("-", (0, (5, 2)), (0, (1, 1.5)), (0, (6, 2, 1, 2)))


def controller_style(name: str, n_points: int | None = None, slot: int = 0) -> dict:
    """Matplotlib line keywords of controller ``name`` (:data:`CONTROLLER_STYLES`) plus its label.

    Parameters
    ----------
    name : str
        Controller name; an unknown name gets a neutral black style (still labelled).
    n_points : int, optional
        Number of points of the curve: markers are placed every ``n_points / 9`` points, each
        controller's shifted by ``slot`` so that markers of different curves do not coincide.
        ``None``: no markers.
    slot : int
        Position of the curve in its axes (0, 1, ...), for the marker shift.

    Returns
    -------
    dict
        Keywords for ``Axes.plot``: color, linestyle, linewidth, label (and the marker keys).
    """
    st = dict(CONTROLLER_STYLES.get(name, {"color": "black", "linestyle": "-", "marker": "."}))
    marker = st.pop("marker")
    out = {**st, "linewidth": LINE_WIDTH, "label": CONTROLLER_LABELS.get(name, name)}
    if n_points is not None and n_points > 1:
        every = max(1, n_points // N_MARKERS)
        out.update(marker=marker, markersize=4.5, markevery=(int(slot * every / 4) % every, every),
                   markerfacecolor="white", markeredgewidth=1.0)
    return out


#: the figure-fraction grid the solved layout is rounded to before rendering (see save_figure)
LAYOUT_GRID = 1e-9


def freeze_layout(fig: Figure) -> None:
    """Solve ``fig``'s layout once and fix every axes' position, rounded to :data:`LAYOUT_GRID`.

    The constrained-layout solver (kiwisolver) can return positions that differ in the last bit
    from one solve to the next; a PNG does not show it, but a PDF or SVG writes the coordinates
    to ten digits. Rounded to 1e-9 of the figure (1e-8 inch on a 10-inch figure) the positions
    are the same on every solve, so every format renders the same drawing byte for byte. The
    figure's layout engine is switched off afterwards: a change made to the figure later is not
    laid out again.

    Parameters
    ----------
    fig : Figure
        The figure (its layout is solved here if it has a layout engine).
    """
    engine = fig.get_layout_engine()
    if engine is not None and not isinstance(engine, PlaceHolderLayoutEngine):
        # what Figure.draw does before it draws the artists: solve the layout, then place the
        # located axes and fit fixed-aspect ones into their boxes (drawing the artists too, as
        # draw_without_rendering does, adds nothing to the layout and a tenth to a figure's cost)
        engine.execute(fig)
        for ax in fig.get_axes():
            locator = ax.get_axes_locator()
            ax.apply_aspect(locator(ax, fig._get_renderer()) if locator else None)
        fig.set_layout_engine("none")  # None, or a placeholder that lays out nothing
    for ax in fig.get_axes():
        if ax.get_axes_locator() is None:  # located axes (insets) follow their parent
            box = [round(v / LAYOUT_GRID) * LAYOUT_GRID
                   for v in ax.get_position(original=False).bounds]
            ax.set_position(box, which="both")


def save_figure(fig: Figure, path, dpi: int = FILE_DPI) -> Path:
    """Render ``fig`` to bytes in the format of ``path``'s suffix and write it atomically.

    PDF and SVG files carry no creation date and the layout is fixed first
    (:func:`freeze_layout`), so reruns write identical bytes. The target is checked as the
    command line checks its outputs (:func:`ptsmc._util.atomic.check_target`: not an input, not
    in the package, no folder, device or link loop).

    Parameters
    ----------
    fig : Figure
        The figure.
    path : str or path-like
        Target file, suffix ``.png``, ``.pdf`` or ``.svg``; its folder must exist.
    dpi : int
        Raster resolution [dots per inch] (PNG; the default 300 is print quality).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    InputError
        An unsupported suffix.
    OutputError
        The target is refused, its folder is missing, or the file cannot be written (from
        :func:`ptsmc._util.atomic.write_bytes_atomic`).
    """
    if not isinstance(fig, Figure):
        raise InputTypeError(f"fig must be a matplotlib Figure, got {type(fig).__name__}")
    check_target(path, "path", make_folders=False)
    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    meta = {"png": {"Software": None}, "pdf": {"CreationDate": None, "Producer": None},
            "svg": {"Date": None}}
    if fmt not in meta:
        raise InputError(f"{path}: figure format must be .png, .pdf or .svg, got {path.suffix!r}")
    freeze_layout(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=dpi, metadata=meta[fmt])
    return write_bytes_atomic(path, buf.getvalue())
