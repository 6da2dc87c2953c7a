"""ptsmc.figures.montecarlo and ptsmc.analysis.robustness.map: figures draw their data, labels clear."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import PAPER, mentions
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import QuadMesh
from scipy.stats import spearmanr

from ptsmc.analysis.robustness.map import RobustnessMap, robustness_map
from ptsmc.analysis.robustness.montecarlo import PARAM_NAMES, monte_carlo
from ptsmc.analysis.robustness.sweep import gain_sweep
from ptsmc.errors import InputError, InputTypeError
from ptsmc.figures import montecarlo as plots_mc
from ptsmc.problem.controllers import COMPARED, CONTROLLER_LABELS, ProposedController
from ptsmc.simulation.metrics import METRIC_NAMES
from ptsmc.simulation.rows import Row
from ptsmc.simulation.simulate import simulate

DUR = 1.5  # [s], just past the 1 s transient


@pytest.fixture(scope="module")
def run():
    return monte_carlo(12, seed=3, spread=0.1, data=PAPER, duration=DUR, progress=False)


@pytest.fixture(scope="module")
def sweep():
    return gain_sweep([0.0, 5.0], [20.0, 55.0, 80.0], [0.05, 0.2], data=PAPER, duration=0.5)


def test_sensitivity_is_spearmans_rho(run):
    rho = plots_mc.sensitivity(run, "rms", "proposed")
    assert list(rho) == list(PARAM_NAMES)
    y = run.metric("rms", "proposed").max(axis=1)
    for p in PARAM_NAMES:                      # an independent implementation (scipy)
        want = spearmanr(run.param(p, "proposed"), y).statistic
        assert rho[p] == pytest.approx(want, abs=1e-12)
    # one joint instead of the worse one
    rho2 = plots_mc.sensitivity(run, "rms", "ctc", joint=2)
    want = spearmanr(run.param("L1", "ctc"), run.metric("rms", "ctc")[:, 1]).statistic
    assert rho2["L1"] == pytest.approx(want, abs=1e-12)


def test_distribution_figure_draws_one_box_per_controller(run):
    fig = plots_mc.distribution_figure(run, metrics=("rms", "peak_tau"))
    assert len(fig.axes) == 2
    for ax, m in zip(fig.axes, ("rms", "peak_tau"), strict=True):
        labels = [t.get_text().replace("\n", " ") for t in ax.get_xticklabels()]
        assert labels == [CONTROLLER_LABELS[c] for c in COMPARED]
        assert "[" in ax.get_ylabel() and "]" in ax.get_ylabel()        # a unit
        assert ax.get_yscale() == ("log" if m == "rms" else "linear")
        # each box's median line is the controller's median of the worse joint
        medians = [line.get_ydata()[0] for line in ax.lines[4::6]][:len(COMPARED)]
        want = [np.median(run.metric(m, c).max(axis=1)) for c in COMPARED]
        np.testing.assert_allclose(medians, want, rtol=1e-12)
    assert "12 arms" in fig._suptitle.get_text()


def test_sensitivity_figure_shows_the_strongest_parameters(run):
    rho = plots_mc.sensitivity(run, "rms", "proposed")
    fig = plots_mc.sensitivity_figure(run, "rms", "proposed", n_worst=3)
    top = sorted(PARAM_NAMES, key=lambda p: -abs(rho[p]))[:4]
    assert [ax.get_xlabel().split(" ")[0] for ax in fig.axes] == top
    for ax, p in zip(fig.axes, top, strict=True):
        assert ax.get_title() == rf"Spearman $\rho$ = {rho[p]:+.2f}"
        dots, ring = ax.lines[:2]
        np.testing.assert_array_equal(dots.get_xdata(), run.param(p, "proposed"))
        assert len(ring.get_xdata()) == 3                        # the n_worst ringed samples


def test_sweep_heatmaps_colour_the_sweep_and_mark_only_on_request(sweep):
    fig = plots_mc.sweep_heatmaps(sweep, metrics=("rms",), phi_index=1)
    ax = fig.axes[0]
    mesh = next(c for c in ax.collections if isinstance(c, QuadMesh))
    want = sweep.metric("rms")[1].max(axis=-1)                   # (kp, h) at phi = 0.2
    np.testing.assert_allclose(np.asarray(mesh.get_array()).reshape(want.shape), want)
    assert ax.get_legend() is None                               # nothing marked by default
    law = PAPER.controllers["proposed"]
    fig = plots_mc.sweep_heatmaps(sweep, metrics=("rms", "chattering"),
                                  mark=(law.kp[0], law.h[0]))
    for ax in fig.axes[:2]:
        star = [ln for ln in ax.lines if ln.get_marker() == "*"]
        assert len(star) == 1
        assert (star[0].get_xdata()[0], star[0].get_ydata()[0]) == (1, 1)   # h = 55, kp = 5
        assert ax.get_legend() is None       # named in the title: no legend over the grid cells
    assert "white star: paper, $k_p$ = 5, $h$ = 55" in fig._suptitle.get_text()


def test_unknown_metric_is_refused(run):
    with pytest.raises(InputError, match=mentions("metric", "'speed'", "iae, ise")):
        plots_mc.distribution_figure(run, metrics=("speed",))


def _boxes(fig, texts):
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    r = canvas.get_renderer()
    return [t.get_window_extent(r) for t in texts if t.get_text()]


def _no_overlap(boxes):
    for i, b in enumerate(boxes):
        for c in boxes[i + 1:]:
            assert not b.overlaps(c), (b, c)


@pytest.fixture(scope="module")
def small_mc():
    return monte_carlo(8, seed=3, data=PAPER, progress=False)


def test_box_plot_tick_labels_do_not_collide(small_mc):
    fig = plots_mc.distribution_figure(small_mc)
    for ax in fig.axes:
        labels = ax.get_xticklabels()
        assert [t.get_text().replace("\n", " ") for t in labels][0] == "Proposed P+SMC"
        _no_overlap(_boxes(fig, labels))


def test_phi_tradeoff_labels_do_not_collide():
    phi = [0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0]
    sweeps = {sc: gain_sweep([5.0], [55.0], phi, data=PAPER, scenario=sc, duration=2.0)
              for sc in ("nominal", "noise")}
    fig = plots_mc.phi_tradeoff_figure(sweeps, mark_phi=0.05)
    ax_x, ax_y, ax_t = fig.axes
    # (a), (b): one curve per scenario over phi, with the sweep's values
    for ax, m in ((ax_x, "rms"), (ax_y, "chattering")):
        lines = [ln for ln in ax.get_lines() if ln.get_label().startswith("scenario")]
        assert len(lines) == 2
        for ln, sw in zip(lines, sweeps.values(), strict=True):
            np.testing.assert_array_equal(ln.get_xdata(), phi)
            np.testing.assert_array_equal(ln.get_ydata(), sw.metric(m).max(axis=-1)[:, 0, 0])
    # (c): the end labels of both curves, none overlapping another
    texts = [t for t in ax_t.texts if t.get_text()]
    assert sorted(t.get_text() for t in texts) == sorted([r"$\phi$ = 0.01", r"$\phi$ = 1"] * 2)
    _no_overlap(_boxes(fig, texts))


@pytest.fixture(scope="module")
def small_map(plant, scenarios):
    return robustness_map(plant, scenarios["noise"], [0.0, 5.0, 20.0], [10.0, 55.0],
                          phi=0.05, c=(5.0, 5.0), streams=2, seed=7)


def test_robustness_map_rows_are_the_grid_and_the_streams(small_map, plant, scenarios):
    m = small_map
    assert isinstance(m, RobustnessMap)
    assert m.metrics.shape == (2, 3, 2, len(METRIC_NAMES), 2) and not m.failed.any()
    assert m.dt == 1e-3 and m.streams == 2 and m.phi == 0.05
    # one point re-simulated alone, stream 1: the same numbers (rows are independent)
    sc = scenarios["noise"]
    law = ProposedController(kp=(20.0, 20.0), h=(55.0, 55.0), c=(5.0, 5.0), phi=0.05)
    alone = simulate([Row(sc.true_plant(plant), law, sc, noise_stream=1)], seed=7, record_every=0)
    np.testing.assert_array_equal(m.metrics[1, 2, 1], alone.metrics[0])
    # different streams see different noise: the metrics differ
    assert not np.array_equal(m.metrics[0], m.metrics[1])
    rms = m.metric("rms")
    assert rms.shape == (2, 3, 2)
    np.testing.assert_array_equal(rms, m.metrics[..., METRIC_NAMES.index("rms"), :].max(axis=-1))
    np.testing.assert_array_equal(m.worst("rms"), rms.max(axis=0))
    spread = m.stream_spread("rms")
    assert np.all((spread > 0) & (spread < 1))
    np.testing.assert_allclose(spread, (rms.max(0) - rms.min(0)) / rms.max(0))


def test_robustness_map_without_noise_has_no_stream_spread(plant, scenarios):
    m = robustness_map(plant, scenarios["nominal"], [5.0], [55.0], phi=0.05, c=(5.0, 5.0),
                       streams=2)
    assert np.array_equal(m.metrics[0], m.metrics[1])
    assert np.all(m.stream_spread("rms") == 0.0)


@pytest.mark.parametrize("kw, match", [
    ({"kp_values": [5.0, 1.0]}, "kp_values must be strictly increasing"),
    ({"h_values": [-1.0]}, r"h_values must be finite and >= 0, got \[-1.0\]"),
    ({"h_values": []}, "h_values must be a non-empty 1-D sequence"),
    ({"streams": 0}, "streams must be an integer >= 1, got 0"),
    ({"seed": -1}, "seed must be an integer >= 0, got -1"),
    ({"kp_values": np.arange(1000.0), "h_values": np.arange(1.0, 201.0), "streams": 2},
     "400,000 loops; at most 200,000"),
])
def test_robustness_map_bad_input(plant, scenarios, kw, match):
    args = {"kp_values": [5.0], "h_values": [55.0], "phi": 0.05, "c": (5.0, 5.0), **kw}
    with pytest.raises(InputError, match=match):
        robustness_map(plant, scenarios["noise"], **args)


def test_robustness_map_accessors_reject_bad_names(small_map):
    with pytest.raises(InputError, match="unknown metric 'rmse'"):
        small_map.metric("rmse")
    with pytest.raises(InputError, match="joint must be 1 or 2, got 3"):
        small_map.metric("rms", joint=3)


def test_robustness_map_figure_draws_the_worst_stream(small_map):
    fig = plots_mc.robustness_map_figure(small_map, mark=(5.0, 55.0))
    mesh = [c for c in fig.axes[0].collections if hasattr(c, "get_array")][0]
    np.testing.assert_array_equal(np.asarray(mesh.get_array()).reshape(3, 2),
                                  small_map.worst("rms"))
    star = [ln for ln in fig.axes[0].get_lines() if ln.get_marker() == "*"][0]
    assert (star.get_xdata()[0], star.get_ydata()[0]) == (55.0, 5.0)
    assert fig.axes[0].get_xscale() == "log"  # h from 10 > 0
    assert all(ax.get_xlabel() == r"switching gain $h$ [N m]" for ax in fig.axes[:3])


def _colourbar_labels_clear_of_the_next_panel(fig, panels):
    """Each colour-bar label (drawn) ends at least 12 pt (a line of text) before the next panel."""
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    r = canvas.get_renderer()
    bars = [ax for ax in fig.axes if ax not in panels]
    assert len(bars) == len(panels)
    for bar, nxt in zip(bars[:-1], panels[1:], strict=True):
        label = bar.yaxis.label.get_window_extent(r)
        assert "[" in bar.yaxis.label.get_text()                          # a unit
        gap_pt = (nxt.get_tightbbox(r).x0 - label.x1) / fig.dpi * 72
        assert gap_pt >= 12, (bar.yaxis.label.get_text(), gap_pt)


def test_heatmap_colour_bar_labels_clear_of_the_next_panel(sweep):
    fig = plots_mc.sweep_heatmaps(sweep, metrics=("rms", "chattering"), mark=(5.0, 55.0))
    _colourbar_labels_clear_of_the_next_panel(fig, [a for a in fig.axes if a.get_xlabel()])


def test_robustness_map_colour_bar_labels_clear_of_the_next_panel(small_map):
    fig = plots_mc.robustness_map_figure(small_map, mark=(5.0, 55.0))
    _colourbar_labels_clear_of_the_next_panel(fig, fig.axes[:3])


def test_robustness_map_names_a_wrong_argument(plant, scenarios):
    kw = {"phi": 0.05, "c": (5.0, 5.0), "streams": 1}
    with pytest.raises(InputTypeError, match=mentions("nominal", "Plant", "str")):
        robustness_map("arm", scenarios["noise"], [5.0], [55.0], **kw)
    with pytest.raises(InputTypeError, match=mentions("scenario", "Scenario", "str")):
        robustness_map(plant, "noise", [5.0], [55.0], **kw)
    with pytest.raises(InputTypeError, match=mentions("a 1-D sequence of numbers", "'fast'")):
        robustness_map(plant, scenarios["noise"], "fast", [55.0], **kw)
    for grid in (["5"], [True], "5"):     # strings and bools are not read as numbers
        with pytest.raises(InputTypeError, match=mentions("kp_values", "1-D sequence of numbers")):
            robustness_map(plant, scenarios["noise"], grid, [55.0], **kw)
