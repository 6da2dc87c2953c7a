"""Tests of ptsmc.figures.audit: the figures build from real data and draw what they are given."""

from __future__ import annotations

import numpy as np

from ptsmc.analysis import theorem1
from ptsmc.figures import audit as pa


def test_figures_build(plant, reference):
    t = np.linspace(0, 1, 201)
    e = np.column_stack([0.1 * np.exp(-5 * t), -0.05 * np.exp(-5 * t)])
    de = -5 * e + np.column_stack([0.3 * np.exp(-40 * t), np.zeros_like(t)])
    s = de + 5 * e
    fig = pa.sliding_band_figure(t, s, 0.05, t_max=0.5)
    assert len(fig.axes) == 2 and fig.axes[0].get_yscale() == "symlog"
    fig = pa.phase_portrait_figure(e, de, (5, 5), 0.05, t=t)
    assert "layer reached at" in fig.axes[0].get_title() and "starts in" in fig.axes[1].get_title()
    rad = theorem1.coupling_radius(plant, np.linspace(0, np.pi, 13))
    assert len(pa.coupling_radius_figure(rad, q2_band=(0.15, 0.45)).axes) == 1
    lp = theorem1.reaching_lp(plant, h=(55, 55), kp=(5, 5), c=(5, 5), reference=reference,
                              q2_points=3, dq_points=3, e_max=0.05, de_max=0.5)
    assert len(pa.reaching_region_figure(lp.detail["constraints"], lp.h_least, lp.h, n=11).axes) == 1
    fig = pa.chattering_step_figure([1e-3, 5e-4], {"a": [1.0, 2.0]}, {"a": [1.0, 1.1]}, bandwidth=50)
    assert len(fig.axes) == 2
    fig = pa.step_study_figure([1e-3, 1e-4], {"x": {"a": [1.0, 2.0], "b": [3.0, 3.0]},
                                              "y": {"a": [1.0, 1.0], "b": [2.0, 2.0]}},
                               ylabel="index")
    assert len(fig.axes) == 2 and fig.axes[0].get_xscale() == "log"
    assert [ln.get_ydata().tolist() for ln in fig.axes[0].lines] == [[1.0, 2.0], [3.0, 3.0]]
    fig = pa.least_pair_figure([0.5, 1.0, 2.0], [[20, 4], [40, 8], [80, 16]], box=(0.05, 0.5),
                               h_paper=(55, 55))
    assert fig.axes[0].lines[0].get_ydata().tolist() == [20, 40, 80]
    fig = pa.model_free_figure(["x", "y"], {"p": np.array([[1e-4, 2e-4], [np.inf, 1e-4]])},
                               limit=1e-3)
    assert len(fig.axes) == 2
