"""Tests of ptsmc.plots: every figure returns a Figure with labelled axes and the right lines."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest
from helpers import PAPER
from matplotlib.figure import Figure

from ptsmc.control.controllers import COMPARED
from ptsmc.reproduce import paper_batch
from ptsmc.teaching import plots


@pytest.fixture(scope="module")
def batch(paper_result):
    """The section 6 batch (16 rows x 5 s), simulated once for the session."""
    return paper_result


def _labelled(ax):
    return bool(ax.get_ylabel()) and "[" in ax.get_ylabel()


@pytest.mark.parametrize("number", [2, 3, 4, 5, 7, 8], ids=lambda n: f"fig{n}")
def test_tracking_figures_layout(batch, number):
    spec = plots.PAPER_FIGURES[number]
    fig = plots.paper_figure(number, batch, data=PAPER)
    assert isinstance(fig, Figure)
    axs = fig.axes
    assert len(axs) == 3
    assert all(_labelled(ax) for ax in axs)
    assert axs[-1].get_xlabel() == "time [s]"
    assert f"q_{spec.link}" in axs[0].get_ylabel()
    assert fig._suptitle.get_text().startswith(f"Reproduces Fig. {number}")
    # (a): desired + 4 controllers; (b), (c): 4 controllers (+ the zero line in (b))
    assert len(axs[0].get_lines()) == 1 + len(COMPARED)
    assert len(axs[2].get_lines()) == len(COMPARED)
    legend = [t.get_text() for t in axs[0].get_legend().get_texts()]
    assert legend[0] == "desired"
    assert sorted(legend[1:]) == sorted(plots.CONTROLLER_LABELS[c] for c in COMPARED)
    desired = axs[0].get_lines()[0]
    assert desired.get_linestyle() == "--"


def test_colours_are_fixed_per_controller(batch):
    seen = {}
    for number in (2, 5, 8):
        fig = plots.paper_figure(number, batch, data=PAPER)
        for ax in fig.axes:
            for line in ax.get_lines():
                lab = line.get_label()
                if lab in ("desired",) or lab.startswith("_"):
                    continue
                seen.setdefault(lab, set()).add(matplotlib.colors.to_hex(line.get_color()))
    by_label = {plots.CONTROLLER_LABELS[c]: plots.CONTROLLER_COLORS[c] for c in COMPARED}
    for lab, colours in seen.items():
        assert colours == {by_label[lab]}, lab
    assert len(set(plots.CONTROLLER_COLORS.values())) == len(plots.CONTROLLER_COLORS)


def test_noise_figure_matches_the_batch_noise(scenarios):
    sc = scenarios["noise"]
    fig = plots.paper_figure(6, data=PAPER)
    assert len(fig.axes) == 2 and all(_labelled(ax) for ax in fig.axes)
    x = fig.axes[0].get_lines()[0].get_ydata()
    # the 200 s signal starts with the very samples the 5 s batch used (seed 0, stream 0)
    short = sc.noise(0, 0, sc.duration)[:, 0]
    np.testing.assert_array_equal(np.asarray(x)[: short.size - 1], short[:-1])
    assert np.max(np.abs(x)) <= sc.noise_amplitude


def test_schematic_inertia_coupling_pole_figures(plant):
    for fig in (plots.paper_figure(1, data=PAPER), plots.inertia_figure(plant, q2_band=(0.2, 0.4)),
                plots.coupling_figure(plant, PAPER.reference), plots.pole_figure({"A": [1j, -1j, -2.0]}),
                plots.lyapunov_figure(np.arange(3.0), np.ones((3, 2)), np.zeros((3, 2)), band=0.1),
                plots.ratio_figure(np.arange(3.0), np.ones(3), 2.0)):
        assert isinstance(fig, Figure)
        assert all(ax.get_ylabel() for ax in fig.axes) and fig.axes[-1].get_xlabel()
    assert len(plots.inertia_figure(plant).axes[0].get_lines()) == 3 + 6 + 1


def test_coupling_figure_draws_the_plant_decomposition(plant, reference):
    fig = plots.coupling_figure(plant, reference, duration=10.0)
    t = np.linspace(0.0, 10.0, 2001)
    parts = plant.coupling_torque(*reference(t))
    for i, ax in enumerate(fig.axes):
        d_line = [ln for ln in ax.get_lines() if "coupling, eq. 4" in ln.get_label()]
        assert len(d_line) == 1
        np.testing.assert_array_equal(d_line[0].get_ydata(), parts["d"][:, i])


def test_errors_name_the_argument(batch, plant, scenarios):
    with pytest.raises(ValueError, match="link must be 1 or 2, got 3"):
        plots.tracking_figure(batch, "noise", 3)
    with pytest.raises(ValueError, match="number must be one of"):
        plots.paper_figure(9, batch, data=PAPER)
    with pytest.raises(ValueError, match="needs result"):
        plots.paper_figure(2, data=PAPER)
    with pytest.raises(ValueError, match="no row of scenario 'windy'"):
        plots.tracking_figure(batch, "windy", 1)
    with pytest.raises(ValueError, match="has no noise"):
        plots.noise_figure(scenarios["nominal"])
    with pytest.raises(ValueError, match="signal must be one of"):
        plots.noise_figure(scenarios["noise"], signal="q3")
    with pytest.raises(ValueError, match="q must have shape"):
        plots.schematic_figure(plant, PAPER.reference, q=[1.0, 2.0, 3.0])


def test_no_recorded_trajectories_is_an_error():
    r = paper_batch(PAPER, record_every=0)
    with pytest.raises(ValueError, match="no recorded trajectories"):
        plots.tracking_figure(r, "noise", 1)


def test_reproduce_step_writes_one_png_per_paper_figure(reproduced):
    root, written, _ = reproduced        # the session's one reproduce run
    paths = [p for p in written if p.parent == root / "figures"]
    names = sorted(p.name for p in paths)
    assert names == sorted(s.filename for s in plots.PAPER_FIGURES.values())
    assert "fig02_uncertainty_link1.png" in names and "fig06_noise_signal.png" in names
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_figures_step_is_registered():
    from ptsmc import reproduce

    assert plots.figures_step in reproduce.STEPS
