"""ptsmc.simulation.metrics: the numpy definition by hand, the kernel's running metrics against it.

The reference definition (:func:`trajectory_metrics`) is checked against values computed by hand
and against this file's own recomputation (eq. 67 and the trapezoid rule written out here); the
compiled kernel's accumulated metrics are checked against the definition on recorded runs of
every law in every scenario of the data set.
"""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest
from helpers import mentions, reference_with

from ptsmc.errors import InputError, InputTypeError
from ptsmc.problem.controllers import CONTROLLER_NAMES
from ptsmc.simulation.metrics import (
    METRIC_NAMES,
    format_table,
    metric_index,
    metrics_rows,
    select_joint,
    trajectory_metrics,
    worse_of_joints,
    write_metrics_csv,
)
from ptsmc.simulation.rows import Row, make_rows
from ptsmc.simulation.simulate import simulate


def trapezoid(y, dt):
    """Own trapezoid rule on a uniform grid (axis 0)."""
    return dt * (y.sum(axis=0) - 0.5 * (y[0] + y[-1]))


def recompute(t, x, tau, dt, transient, duration):
    """Every metric of METRIC_NAMES from a recorded run, shape (8, 2)."""
    qd = np.column_stack([0.3 + 0.1 * np.sin(t), 0.3 + 0.1 * np.cos(t)])   # eq. (67)
    e = qd - x[:, :2]
    after = t >= transient - 1e-12
    return np.array([
        trapezoid(np.abs(e), dt),
        trapezoid(e**2, dt),
        trapezoid(t[:, None] * np.abs(e), dt),
        np.sqrt(np.mean(e[after] ** 2, axis=0)),
        np.abs(e[after]).max(axis=0),
        np.abs(tau).max(axis=0),
        trapezoid(tau**2, dt),
        np.abs(np.diff(tau, axis=0)).sum(axis=0) / duration,
    ])


@pytest.fixture(scope="module")
def runs(plant, controllers, scenarios):
    rows = [Row(sc.true_plant(plant), controllers[c], sc) for c, sc in
            [("proposed", scenarios["disturbance"]), ("pdsmc", scenarios["noise"]),
             ("ctc", scenarios["uncertainty"]), ("smc", scenarios["nominal"])]]
    return simulate(rows, seed=11)


def test_metric_names():
    assert METRIC_NAMES == ("iae", "ise", "itae", "rms", "peak_e", "peak_tau", "energy", "chattering")


def test_kernel_metrics_equal_a_recomputation(runs):
    for i, row in enumerate(runs.rows):
        mine = recompute(runs.t, runs.x[i], runs.tau[i], runs.dt, runs.transient, 5.0)
        for k, name in enumerate(METRIC_NAMES):
            np.testing.assert_allclose(runs.metrics[i, k], mine[k], rtol=1e-10, atol=1e-15,
                                       err_msg=f"{row.label} {name}")


def test_the_definition_equals_the_recomputation(runs):
    """trajectory_metrics against this file's own eq. (67) and trapezoid rule."""
    got = trajectory_metrics(runs.t, runs.e, runs.tau, runs.transient)
    for i in range(len(runs.rows)):
        mine = recompute(runs.t, runs.x[i], runs.tau[i], runs.dt, runs.transient, 5.0)
        np.testing.assert_allclose(got[i], mine, rtol=1e-12, atol=1e-15)


def test_the_definition_by_hand():
    t = np.array([0.0, 0.5, 1.0, 1.5, 2.0])
    e = np.zeros((5, 2))
    e[:, 0] = [1.0, -1.0, 2.0, 0.0, 1.0]
    tau = np.zeros((5, 2))
    tau[:, 0] = [0.0, 2.0, 2.0, -1.0, 0.0]
    tau[:, 1] = 3.0                                          # constant: no chattering
    m = trajectory_metrics(t, e, tau, transient=1.0)
    assert m.shape == (8, 2)
    want1 = {"iae": 2.0, "ise": 3.0, "itae": 1.75, "rms": math.sqrt(5 / 3), "peak_e": 2.0,
             "peak_tau": 2.0, "energy": 4.5, "chattering": 3.0}
    want2 = {"iae": 0.0, "ise": 0.0, "itae": 0.0, "rms": 0.0, "peak_e": 0.0, "peak_tau": 3.0,
             "energy": 18.0, "chattering": 0.0}
    for name in METRIC_NAMES:
        k = metric_index(name)
        assert m[k, 0] == pytest.approx(want1[name], rel=1e-15), name
        assert m[k, 1] == pytest.approx(want2[name], rel=1e-15, abs=1e-300), name
    # nothing after the transient: the windowed metrics are NaN, the others are not
    late = trajectory_metrics(t, e, tau, transient=2.5)
    assert np.isnan(late[[metric_index("rms"), metric_index("peak_e")]]).all()
    np.testing.assert_array_equal(late[metric_index("iae")], m[metric_index("iae")])
    # a batch axis in front: one row each
    both = trajectory_metrics(t, np.stack([e, -e]), np.stack([tau, tau]), 1.0)
    np.testing.assert_array_equal(both[0], m)
    np.testing.assert_array_equal(both[1], m)


@pytest.mark.parametrize("args, match", [
    ((np.array([0.0]), np.zeros((1, 2)), np.zeros((1, 2)), 0.0), r"t must be an increasing grid"),
    ((np.array([0.1, 0.2]), np.zeros((2, 2)), np.zeros((2, 2)), 0.0), r"t must be .* from 0"),
    ((np.array([0.0, 0.2, 0.1]), np.zeros((3, 2)), np.zeros((3, 2)), 0.0), r"t must be .*increas"),
    ((np.array([0.0, 0.1]), np.zeros((3, 2)), np.zeros((3, 2)), 0.0),
     r"e and tau must have shape \(\.\.\., 2, 2\) like t"),
    ((np.array([0.0, 0.1]), np.zeros((2, 2)), np.zeros((2, 1)), 0.0), r"e and tau must have shape"),
])
def test_the_definition_rejects_bad_input(args, match):
    with pytest.raises(InputError, match=match):
        trajectory_metrics(*args)


@pytest.mark.parametrize("bad", ["5", [["1", "2"], ["3", "4"]], True, [[True, False], [False, True]],
                                 None], ids=["str", "str-items", "bool", "bools", "None"])
def test_the_definition_refuses_strings_and_bools(bad):
    t, x = np.array([0.0, 0.1]), np.zeros((2, 2))
    for args, name in (((bad, x, x), "t"), ((t, bad, x), "e"), ((t, x, bad), "tau")):
        with pytest.raises(InputTypeError, match=mentions(name, "numbers", repr(bad))):
            trajectory_metrics(*args, 0.0)


def _every_law_in_every_scenario(plant, dataset, scenarios):
    laws = [dataset.controller(c) for c in CONTROLLER_NAMES]
    digital = [sc for sc in scenarios.values() if sc.sampled]
    continuous = [sc for sc in scenarios.values() if not sc.sampled]
    # the sampled scenarios on an RK4 step that divides their period (as reproduce runs them)
    dt = min(sc.control_period for sc in digital) / 4 if digital else None
    out = [simulate(make_rows(laws, continuous, plant), seed=7)]
    if digital:
        out.append(simulate(make_rows(laws, digital, plant), seed=7, dt=dt))
    return out


def test_the_kernel_accumulates_the_definition_for_every_law_and_scenario(plant, dataset,
                                                                           scenarios):
    """The compiled kernel's running sums equal trajectory_metrics of its recorded run."""
    runs = _every_law_in_every_scenario(plant, dataset, scenarios)
    seen = set()
    for res in runs:
        want = trajectory_metrics(res.t, res.e, res.tau, res.transient)
        for i, row in enumerate(res.rows):
            seen.add((row.controller.name, row.scenario.name))
            for k, name in enumerate(METRIC_NAMES):
                np.testing.assert_allclose(res.metrics[i, k], want[i, k], rtol=1e-10, atol=1e-15,
                                           err_msg=f"{row.label} {name}")
    assert seen == {(c, s) for c in CONTROLLER_NAMES for s in scenarios}


def test_the_kernel_and_the_definition_agree_without_a_window(plant, controllers, scenarios):
    """A run shorter than the transient: rms and peak_e NaN in both."""
    res = simulate(Row(plant, controllers["proposed"], scenarios["nominal"]), duration=0.5)
    want = trajectory_metrics(res.t, res.e, res.tau, res.transient)
    np.testing.assert_allclose(res.metrics, want, rtol=1e-10, atol=1e-15)
    assert np.isnan(res.metric("rms")).all() and np.isnan(res.metric("peak_e")).all()


def test_worse_of_the_joints():
    v = np.array([[1.0, 2.0], [5.0, -1.0], [math.nan, 3.0]])
    np.testing.assert_array_equal(worse_of_joints(v), [2.0, 5.0, math.nan])
    np.testing.assert_array_equal(select_joint(v, None), worse_of_joints(v))
    np.testing.assert_array_equal(select_joint(v, 2), [2.0, -1.0, 3.0])
    with pytest.raises(InputError, match=r"values must have the two joints on the last axis"):
        worse_of_joints(np.ones(3))
    for bad in (0, 3, True, 1.0):
        with pytest.raises(InputError, match=f"joint must be 1 or 2, got {bad!r}"):
            select_joint(v, bad)


def test_results_read_their_metrics_one_way(runs):
    np.testing.assert_array_equal(runs.metric("rms"), runs.metrics[:, metric_index("rms")])
    np.testing.assert_array_equal(runs.metric("rms", joint=2), runs.metrics[:, 3, 1])
    np.testing.assert_array_equal(runs.worse_joint("chattering"),
                                  np.maximum(runs.metrics[:, 7, 0], runs.metrics[:, 7, 1]))
    with pytest.raises(InputError, match=r"unknown metric 'mse'; choose one of iae"):
        runs.metric("mse")
    with pytest.raises(InputError, match=r"joint must be 1 or 2, got 0"):
        runs.metric("rms", joint=0)
    with pytest.raises(InputError, match=r"no row ctc/noise in this result"):
        runs.index("ctc", "noise")


def test_metrics_by_hand_on_a_constant_error(plant, scenarios):
    # the free arm held at rest away from the reference gives e(t) = qd(t) - q0 exactly, tau = 0
    from ptsmc.problem.controllers import ZeroController

    ref = reference_with(o1=0.5, o2=-0.2, a1=0.0, a2=0.0)            # qd = (0.5, -0.2) constant
    res = simulate(Row(plant, ZeroController(), scenarios["nominal"]), q0=(0.3, 0.4),
                   reference=ref, record_every=0)
    e = np.array([0.2, -0.6])                                    # qd - q0, arm stays at rest
    T = 5.0
    np.testing.assert_allclose(res.metric("iae")[0], np.abs(e) * T, rtol=1e-12)
    np.testing.assert_allclose(res.metric("ise")[0], e**2 * T, rtol=1e-12)
    np.testing.assert_allclose(res.metric("itae")[0], np.abs(e) * T**2 / 2, rtol=1e-12)
    np.testing.assert_allclose(res.metric("rms")[0], np.abs(e), rtol=1e-12)
    np.testing.assert_allclose(res.metric("peak_e")[0], np.abs(e), rtol=1e-12)
    for name in ("peak_tau", "energy", "chattering"):
        assert res.metric(name)[0].tolist() == [0.0, 0.0]


def test_metrics_rows_csv_and_table(runs, tmp_path):
    rows = metrics_rows(runs)
    assert len(rows) == 2 * len(runs.rows)
    assert rows[3]["controller"] == "pdsmc" and rows[3]["scenario"] == "noise" and rows[3]["joint"] == 2
    assert rows[3]["rms"] == runs.metrics[1, 3, 1]
    path = write_metrics_csv(runs, tmp_path / "deep" / "m.csv")
    with path.open() as fh:
        back = list(csv.DictReader(fh))
    assert list(back[0]) == ["controller", "scenario", "joint", *METRIC_NAMES]
    assert float(back[3]["rms"]) == pytest.approx(rows[3]["rms"], rel=1e-5)   # 6 significant digits
    table = format_table(runs).splitlines()
    assert table[0].split() == ["controller", "scenario", "joint", "rms", "peak_e", "peak_tau",
                                "chattering"]
    assert len(table) == 2 + len(rows)
    assert table[2].split()[:3] == ["proposed", "disturbance", "1"]
    np.testing.assert_array_equal(runs.metric("energy"), runs.metrics[:, 6])
