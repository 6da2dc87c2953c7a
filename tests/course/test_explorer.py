"""Tests of ptsmc.explorer: the pure update behind the notebook-06 gain sliders, and the widget."""

from __future__ import annotations

import math

import pytest
from helpers import PAPER, mentions
from matplotlib.figure import Figure
from ptsmc_course import explorer as xp
from ptsmc_course.explorer import SLIDER_RANGES

from ptsmc.errors import InputError, InputTypeError
from ptsmc.problem.controllers import COMPARED, CONTROLLER_LABELS
from ptsmc.simulation.metrics import METRIC_NAMES


def explorer_update(*args, **kw):
    return xp.explorer_update(*args, data=PAPER, **kw)


def gain_explorer(*args, **kw):
    return xp.gain_explorer(PAPER, *args, **kw)

REMARK3 = {"kp": 5.0, "h": 55.0, "c": 5.0, "phi": 0.05}


@pytest.mark.parametrize("link", [1, 2])
def test_update_returns_the_paper_layout_and_metrics(link):
    fig, m = explorer_update(**REMARK3, scenario="disturbance", link=link)
    assert isinstance(fig, Figure)
    axs = fig.axes  # position, error and their zooms, then torque and its zoom per controller, legend
    assert len(axs) == 4 + 2 * len(COMPARED) + 1
    main = [axs[0], axs[2], *axs[4:-1:2]]
    assert all(f"_{link}" in ax.get_ylabel() and "[" in ax.get_ylabel() for ax in main)
    assert axs[-3].get_xlabel() == "time [s]"
    assert len(axs[0].get_lines()) == 1 + len(COMPARED)  # desired + the four controllers
    legend = [t.get_text() for t in axs[-1].get_legend().get_texts()]
    assert legend[0] == "desired"
    assert sorted(legend[1:]) == sorted(CONTROLLER_LABELS[c] for c in COMPARED)
    assert "h$ = 55" in fig._suptitle.get_text() and f"link {link}" in fig._suptitle.get_text()
    assert list(m) == list(METRIC_NAMES)
    assert all(math.isfinite(v) and v >= 0 for v in m.values())


def test_update_metrics_follow_h():
    """Raising the switching gain h lowers the RMS error and raises the chattering index."""
    out = [explorer_update(5.0, h, 5.0, 0.05, "disturbance", 1)[1] for h in (20.0, 55.0, 80.0)]
    rms = [m["rms"] for m in out]
    chat = [m["chattering"] for m in out]
    assert rms[0] > rms[1] > rms[2]
    assert chat[0] < chat[1] < chat[2]
    assert out[1]["peak_tau"] == pytest.approx(55.0, rel=0.01)  # saturated switching term


@pytest.mark.parametrize("kw, exc, facts", [
    ({"kp": -1.0}, InputError, ("kp[0]", ">= 0", "-1.0")),
    ({"c": 0.0}, InputError, ("c[0]", "> 0", "0.0")),
    ({"phi": 0.0}, InputError, ("phi", "> 0", "0.0")),
    ({"h": "a"}, InputTypeError, ("h", "a number", "'a'")),
    ({"scenario": "storm"}, InputError, ("scenario", "'storm'", "nominal, uncertainty")),
    ({"link": 3}, InputError, ("link", "1 or 2", "3")),
    ({"link": True}, InputTypeError, ("link", "1 or 2", "True")),
    ({"link": 1.0}, InputTypeError, ("link", "1 or 2", "1.0")),
])
def test_update_bad_input(kw, exc, facts):
    args = {**REMARK3, "scenario": "disturbance", "link": 1, **kw}
    with pytest.raises(exc, match=mentions(*facts)):
        explorer_update(**args)


def test_stiff_gains_run_with_a_finer_step():
    """h / phi = 2e4 is unstable at 1 ms (limit ~0.1 ms): the explorer halves the step instead."""
    fig, m = explorer_update(5.0, 200.0, 5.0, 0.01, "nominal", 1)
    title = fig._suptitle.get_text()
    assert "RK4 dt = 0.0625 ms: stiff layer" in title
    assert all(math.isfinite(v) for v in m.values()) and m["rms"] < 1e-3
    assert "RK4 dt" not in explorer_update(**REMARK3)[0]._suptitle.get_text()


def test_widget_defaults_are_the_gains_file():
    assert xp.default_gains(PAPER) == REMARK3  # data/gains.toml, Remark 3
    box = gain_explorer("noise", link=2)
    values = {c.description.split()[0]: c.value for c in box.kwargs_widgets}
    assert values == {**REMARK3, "scenario": "noise", "link": 2}
    dropdown = next(c for c in box.kwargs_widgets if c.description == "scenario")
    assert dropdown.options == ("nominal", "uncertainty", "noise", "disturbance")
    sliders = {c.description.split()[0]: c for c in box.kwargs_widgets}
    assert type(sliders["phi"]).__name__ == "FloatLogSlider"
    for name in ("kp", "h", "c"):
        lo, hi, _ = SLIDER_RANGES[name]
        assert (sliders[name].min, sliders[name].max) == (lo, hi)
        assert not sliders[name].continuous_update


@pytest.mark.parametrize("kw, exc, facts", [
    ({"scenario": "storm"}, InputError, ("scenario", "'storm'", "nominal")),
    # the dropdown offers the paper's four: notebook 08's [digital] is not one of them
    ({"scenario": "digital"}, InputError,
     ("scenario", "'digital'", "nominal, uncertainty, noise, disturbance")),
    ({"scenario": ["noise"]}, InputError, ("scenario", "['noise']")),
    ({"link": 0}, InputError, ("link", "1 or 2", "0"))])
def test_widget_bad_input(kw, exc, facts):
    with pytest.raises(exc, match=mentions(*facts)) as err:
        gain_explorer(**kw)
    assert "digital" not in str(err.value).split(";")[-1]  # the four it shows, not [digital]
