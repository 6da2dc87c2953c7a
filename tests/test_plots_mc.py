"""ptsmc.teaching.plots_mc: what each Monte Carlo / sweep figure draws is the data it is given."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import PAPER
from matplotlib.collections import QuadMesh
from scipy.stats import spearmanr

from ptsmc.analysis.montecarlo import PARAM_NAMES, gain_sweep, monte_carlo
from ptsmc.control.controllers import COMPARED, CONTROLLER_LABELS
from ptsmc.teaching import plots_mc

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
        labels = [t.get_text() for t in ax.get_xticklabels()]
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


def test_phi_tradeoff_figure_plots_each_sweeps_curve(sweep):
    fig = plots_mc.phi_tradeoff_figure({"nominal": sweep}, kp_index=1, h_index=1)
    ax = fig.axes[0]
    line = ax.lines[0]
    np.testing.assert_allclose(line.get_xdata(), sweep.metric("rms").max(axis=-1)[:, 1, 1])
    np.testing.assert_allclose(line.get_ydata(), sweep.metric("chattering").max(axis=-1)[:, 1, 1])
    assert [t.get_text() for t in ax.texts] == ["0.05", "0.2"]   # one label per phi
    assert ax.get_xscale() == ax.get_yscale() == "log"


def test_unknown_metric_is_refused(run):
    with pytest.raises(ValueError, match="unknown metric 'speed'"):
        plots_mc.distribution_figure(run, metrics=("speed",))
