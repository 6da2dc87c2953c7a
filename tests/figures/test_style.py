"""ptsmc.figures.style.save_figure: a solved layout fixed on a grid, so every rerun writes the same
bytes in every format, and its target checked as the command line checks outputs."""

from __future__ import annotations

import pytest
from helpers import PAPER
from matplotlib.layout_engine import PlaceHolderLayoutEngine

from ptsmc.errors import InputTypeError, OutputError
from ptsmc.figures import paper as plots
from ptsmc.figures import style


@pytest.fixture(scope="module")
def batch(paper_result):
    return paper_result


def test_the_layout_is_solved_once_and_fixed_on_the_grid(batch, tmp_path):
    fig = plots.paper_figure(8, batch, data=PAPER)
    assert fig.get_layout_engine() is not None          # constrained layout, not yet solved
    style.save_figure(fig, tmp_path / "a.pdf")
    engine = fig.get_layout_engine()                    # fixed: every later format draws it
    assert engine is None or isinstance(engine, PlaceHolderLayoutEngine)
    g = style.LAYOUT_GRID
    for ax in fig.get_axes():
        x0, y0, w, h = ax.get_position().bounds
        assert x0 == round(x0 / g) * g and y0 == round(y0 / g) * g, ax   # on the 1e-9 grid
        assert abs(w - round(w / g) * g) < 1e-15 and abs(h - round(h / g) * g) < 1e-15, ax
    before = [ax.get_position().bounds for ax in fig.get_axes()]
    style.freeze_layout(fig)                            # fixed: freezing again changes nothing
    assert [ax.get_position().bounds for ax in fig.get_axes()] == before


@pytest.mark.parametrize("number", [1, 2])
def test_the_layout_solved_without_drawing_is_the_layout_a_draw_solves(batch, number):
    """freeze_layout solves the layout and places the axes without drawing the artists; a full
    draw (matplotlib's draw_without_rendering, which lays out first) puts every axes, the
    zoom insets of Fig. 2 and the equal-aspect arm of Fig. 1 included, at the same place."""
    import numpy as np

    fig, drawn = (plots.paper_figure(number, batch, data=PAPER) for _ in range(2))
    style.freeze_layout(fig)
    drawn.draw_without_rendering()
    got = np.array([ax.get_position(original=False).bounds for ax in fig.get_axes()])
    want = np.array([ax.get_position(original=False).bounds for ax in drawn.get_axes()])
    assert len(got) == len(want) >= 1
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-8)


def test_a_figure_drawn_again_writes_the_same_pdf_bytes(batch, tmp_path):
    """The layout solver's positions may differ in the last bit from one solve to the next
    (fig. 8, the tallest layout, did in about one draw in three); the PDF writes them to ten
    digits. Figs. 1 and 6 are drawn again in another process in test_reproduce.py."""
    pdfs = set()
    for k in range(5):
        fig = plots.paper_figure(8, batch, data=PAPER)
        pdfs.add(style.save_figure(fig, tmp_path / f"{k}.pdf").read_bytes())
    assert len(pdfs) == 1


def test_save_figure_checks_its_target(tmp_path):
    from ptsmc._util.atomic import package_folder
    from ptsmc.problem.dataset import packaged_data_folder

    fig = plots.paper_figure(1, data=PAPER)
    for target, match in [(packaged_data_folder() / "__init__.py", "is the input file"),
                          (package_folder() / "fig.png", "inside the installed ptsmc package"),
                          (tmp_path, "is a folder"),
                          (tmp_path / "missing" / "a.png", "does not exist")]:
        with pytest.raises(OutputError, match=f"path .*{match}"):
            style.save_figure(fig, target)
    with pytest.raises(InputTypeError, match="fig must be a matplotlib Figure, got str"):
        style.save_figure("fig", tmp_path / "a.png")
