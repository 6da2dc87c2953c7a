"""ptsmc.metrics: the kernel's running metrics against a recomputation from the recorded trajectory."""

from __future__ import annotations

import csv

import numpy as np
import pytest
from helpers import reference_with

from ptsmc.simulation.metrics import METRIC_NAMES, format_table, metrics_rows, write_metrics_csv
from ptsmc.simulation.rows import Row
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
