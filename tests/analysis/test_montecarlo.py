"""ptsmc.montecarlo: reproducible parameter draws, chunk/worker invariance, sweeps, CLI errors,
the spread from the data, the CSV target checks."""

from __future__ import annotations

import dataclasses
import math
import re
import subprocess
import sys
import time

import numpy as np
import pytest
from helpers import PAPER, data_file_with, mentions, proposed_with

from ptsmc._util.validate import default_workers
from ptsmc.analysis.robustness import montecarlo as mc
from ptsmc.analysis.robustness import sweep
from ptsmc.analysis.robustness.montecarlo import (
    PARAM_NAMES,
    MonteCarloResult,
    read_csv,
    write_csv,
)
from ptsmc.cli.main import main
from ptsmc.errors import DataError, InputError, InputTypeError, OutputError
from ptsmc.problem.controllers import COMPARED
from ptsmc.problem.dataset import DATA_FILES, load_dataset, packaged_data_folder
from ptsmc.problem.plant import Plant
from ptsmc.simulation.metrics import METRIC_NAMES
from ptsmc.simulation.rows import Row
from ptsmc.simulation.simulate import simulate
from ptsmc.simulation.steps import DEFAULT_DT, auto_step, stable_step_limits

#: the proposed law with the Remark 3 gains of the packaged data
PROPOSED = PAPER.controllers["proposed"]

SCENARIOS = PAPER.scenarios


# the computations take the dataset; these pass the packaged one
def monte_carlo(*args, **kw):
    return mc.monte_carlo(*args, data=PAPER, **kw)


def run_chunk(*args, **kw):
    return mc.run_chunk(*args, data=PAPER, **kw)


def gain_sweep(*args, **kw):
    return sweep.gain_sweep(*args, data=PAPER, **kw)


def compare_controllers(*args, **kw):
    return sweep.compare_controllers(*args, data=PAPER, **kw)


def draw_parameters(seed, start, stop, spread=0.1, nominal=PAPER.plant):
    return mc.draw_parameters(seed, start, stop, spread, nominal)

DUR = 1.5  # [s] (> the 1 s transient): short runs keep the module fast


@pytest.fixture(scope="module")
def small_run() -> MonteCarloResult:
    """12 samples x the 4 compared controllers, noise scenario (noise streams matter), 0.5 s."""
    return monte_carlo(12, seed=11, spread=0.1, scenario="noise", chunk=5, duration=DUR,
                       progress=False)


# ---- draws ---------------------------------------------------------------------------------


def test_draws_within_spread_and_cover_the_box():
    spread = 0.2
    p = draw_parameters(5, 0, 4000, spread)
    rel = p / PAPER.plant.as_array() - 1.0
    assert p.shape == (4000, len(PARAM_NAMES))
    assert np.all(np.abs(rel) <= spread)
    # uniform on [-spread, spread]: mean 0, variance spread^2 / 3, both ends reached
    np.testing.assert_allclose(rel.mean(axis=0), 0.0, atol=0.01)
    np.testing.assert_allclose(rel.var(axis=0), spread**2 / 3, rtol=0.08)
    assert np.all(rel.min(axis=0) < -0.99 * spread) and np.all(rel.max(axis=0) > 0.99 * spread)
    # independent parameters: correlations near 0
    corr = np.corrcoef(rel.T) - np.eye(len(PARAM_NAMES))
    assert np.abs(corr).max() < 0.06


def test_draws_are_a_function_of_seed_and_index():
    a = draw_parameters(3, 0, 10)
    b = draw_parameters(3, 6, 12)
    np.testing.assert_array_equal(a[6:], b[:4])
    assert not np.array_equal(draw_parameters(4, 0, 10), a)


def test_spread_zero_is_table2():
    np.testing.assert_array_equal(draw_parameters(0, 0, 3, 0.0), np.tile(PAPER.plant.as_array(), (3, 1)))


def test_parameter_and_noise_generators_differ():
    """SeedSequence([seed, i]) feeds the noise; the parameters use their own spawn key."""
    u = draw_parameters(2, 7, 8, 0.5)[0] / PAPER.plant.as_array() - 1.0
    noise = PAPER.scenarios["noise"].noise(2, 7)
    # with one shared generator the two would be the same uniform numbers, rescaled
    assert not np.allclose(u / 0.5, noise.ravel()[:8] / 0.015)


def numpy_draws(seed, start, stop, spread, nominal):
    """The parameters as the module docstring defines them: numpy's objects, one per sample."""
    return np.array([nominal.as_array() * (1.0 + np.random.Generator(np.random.PCG64(
        np.random.SeedSequence([seed, i], spawn_key=(1,)))).uniform(-spread, spread, 8))
        for i in range(start, stop)])


@pytest.mark.parametrize("seed, start, stop, spread", [(0, 0, 2000, 0.1), (11, 5, 17, 0.5),
                                                       (2**32 + 3, 0, 3, 0.1), (4, 7, 8, 0.0)],
                         ids=["2000", "offset", "seed-two-words", "spread0"])
def test_draws_are_numpys_generator_bit_for_bit(seed, start, stop, spread):
    np.testing.assert_array_equal(draw_parameters(seed, start, stop, spread),
                                  numpy_draws(seed, start, stop, spread, PAPER.plant))


# ---- runs ----------------------------------------------------------------------------------


def test_one_row_per_sample_and_controller(small_run):
    r = small_run
    assert len(r) == 12 * len(COMPARED) and r.n_samples == 12
    np.testing.assert_array_equal(r.sample, np.repeat(np.arange(12), 4))
    np.testing.assert_array_equal(r.controller, np.tile(COMPARED, 12))
    assert r.metrics.shape == (48, len(METRIC_NAMES), 2)
    # every controller of a sample sees the same drawn plant
    for s in range(12):
        rows = r.params[r.sample == s]
        assert np.all(rows == rows[0])
    np.testing.assert_array_equal(r.params[::4], draw_parameters(11, 0, 12, 0.1))
    assert not r.failed.any() and np.all(np.isfinite(r.metrics))


@pytest.mark.parametrize("chunk, workers", [(1, 1), (12, 2), (7, None)],
                         ids=["chunk1-w1", "chunk12-w2", "chunk7-default"])
def test_bit_identical_whatever_chunk_and_workers(small_run, chunk, workers):
    if workers is not None and workers > default_workers():
        pytest.skip("not enough threads")
    again = monte_carlo(12, seed=11, spread=0.1, scenario="noise", chunk=chunk, workers=workers,
                        duration=DUR, progress=False)
    assert again == small_run
    assert np.array_equal(again.metrics, small_run.metrics)  # bit for bit


def test_chunks_map_and_concat(small_run):
    parts = [run_chunk(11, a, b, scenario="noise", duration=DUR) for a, b in [(8, 12), (0, 3), (3, 8)]]
    assert MonteCarloResult.concat(parts) == small_run


def test_different_seed_differs(small_run):
    other = monte_carlo(12, seed=12, scenario="noise", duration=DUR, progress=False)
    assert other != small_run


def test_csv_is_exact_and_byte_identical(small_run, tmp_path):
    a = write_csv(small_run, tmp_path / "a.csv")
    again = monte_carlo(12, seed=11, scenario="noise", chunk=2, workers=1, duration=DUR,
                        progress=False)
    b = write_csv(again, tmp_path / "b.csv")
    assert a.read_bytes() == b.read_bytes()
    cols = read_csv(a)
    np.testing.assert_array_equal(cols["rms_1"], small_run.metric("rms")[:, 0])
    np.testing.assert_array_equal(cols["m1"], small_run.param("m1"))
    assert list(cols["controller"][:4]) == list(COMPARED)


def test_worst_rows_are_sorted(small_run):
    idx = small_run.worst("rms", "proposed", n=3)
    v = small_run.metric("rms").max(axis=1)[idx]
    assert np.all(np.diff(v) <= 0) and np.all(small_run.controller[idx] == "proposed")
    assert v[0] == small_run.metric("rms", "proposed").max()


def test_summary_is_a_table(small_run):
    text = small_run.summary()
    assert text.splitlines()[0].startswith("controller") and len(text.splitlines()) == 2 + 4


# ---- the array path equals the Row path ----------------------------------------------------


def row_path(data, seed, start, stop, controllers, scenario, *, spread=0.1, dt=DEFAULT_DT,
             gravity=None):
    """Samples start..stop-1 built the plain way, independently of run_chunk: a Plant and a Row per
    (sample, controller), numpy's generator objects, then :func:`simulate`."""
    g = data.plant.gravity if gravity is None else gravity
    params = numpy_draws(seed, start, stop, spread, data.plant)
    rows = [Row(scenario.true_plant(Plant(*p, gravity=g)), data.controllers[n], scenario,
                noise_stream=i)
            for i, p in zip(range(start, stop), params, strict=True) for n in controllers]
    res = simulate(rows, duration=DUR, dt=dt, seed=seed, record_every=0, on_failure="nan",
                   check_step=False)
    return params, res


#: every scenario of the data and two sampled-data ones (1 kHz with delay, encoder, limits and
#: noise; 500 Hz with a filtered difference velocity on the perturbed arm)
ALL_SCENARIOS = {
    **SCENARIOS,
    "digital-noise": dataclasses.replace(
        SCENARIOS["noise"], name="digital-noise", control_period=1e-3, control_delay=1,
        torque_limit=(13.0, 11.0), encoder_counts=65536, velocity_estimate="difference"),
    "digital-filtered": dataclasses.replace(
        SCENARIOS["uncertainty"], name="digital-filtered", control_period=2e-3,
        velocity_estimate="difference", velocity_cutoff=50.0, torque_limit=(20.0, 20.0)),
}


@pytest.mark.parametrize("name", list(ALL_SCENARIOS))
def test_run_chunk_equals_the_row_path_bit_for_bit(name):
    sc = ALL_SCENARIOS[name]
    got = run_chunk(9, 5, 14, controllers=COMPARED, scenario=sc, duration=DUR)
    params, ref = row_path(PAPER, 9, 5, 14, COMPARED, sc)
    assert np.array_equal(got.params, np.repeat(params, len(COMPARED), axis=0))
    assert np.array_equal(got.metrics, ref.metrics, equal_nan=True)
    assert np.array_equal(got.failed, ref.failed)
    assert not got.failed.any()


def test_failed_rows_match_the_row_path():
    """At dt = 0.125 s the CTC loop (double pole at -20 1/s) is beyond RK4's stability region:
    its rows explode, NaN in both paths; the other laws' rows stay bounded."""
    got = run_chunk(1, 0, 4, controllers=COMPARED, duration=DUR, dt=0.125, check_step=False)
    _, ref = row_path(PAPER, 1, 0, 4, COMPARED, SCENARIOS["nominal"], dt=0.125)
    assert got.failed[got.controller == "ctc"].all() and not got.failed.all()
    assert np.array_equal(got.failed, ref.failed)
    assert np.array_equal(got.metrics, ref.metrics, equal_nan=True)


@pytest.fixture(scope="module")
def vertical(tmp_path_factory):
    """A copy of the packaged data whose arm moves in a vertical plane (gravity = 9.81 m/s^2)."""
    folder = tmp_path_factory.mktemp("vertical")
    for f in DATA_FILES:
        (folder / f).write_text((packaged_data_folder() / f).read_text())
    (folder / "plant.toml").write_text(data_file_with("plant.toml", "plant", "gravity", "9.81"))
    return load_dataset(folder)


#: laws whose gravity kernels the suite compiles anyway (tests/test_simulate.py)
GRAVITY_LAWS = ("ctc", "zero")


def test_perturbed_arms_keep_the_nominal_gravity(vertical):
    assert vertical.plant.gravity == 9.81
    sc = vertical.scenarios["uncertainty"]
    got = mc.run_chunk(2, 0, 6, data=vertical, controllers=GRAVITY_LAWS, scenario=sc,
                       duration=DUR)
    _, ref = row_path(vertical, 2, 0, 6, GRAVITY_LAWS, sc)
    assert np.array_equal(got.metrics, ref.metrics)
    _, flat = row_path(vertical, 2, 0, 6, GRAVITY_LAWS, sc, gravity=0.0)
    zero = got.controller == "zero"   # the free arm falls only with gravity
    assert np.all(got.metric("rms")[zero] > 2 * flat.metrics[zero, METRIC_NAMES.index("rms")])


def test_the_step_check_corners_keep_the_nominal_gravity(vertical, monkeypatch):
    seen = []
    real = mc.stable_step_limits
    monkeypatch.setattr(mc, "stable_step_limits", lambda rows: seen.extend(rows) or real(rows))
    mc.monte_carlo(2, data=vertical, controllers=GRAVITY_LAWS, duration=DUR, progress=False)
    assert len(seen) == 16 * len(GRAVITY_LAWS)
    assert all(r.plant.gravity == 9.81 for r in seen)


# ---- sweep ---------------------------------------------------------------------------------


def test_gain_sweep_shapes():
    g = gain_sweep([2.0, 5.0, 10.0], [30.0, 55.0], [0.05, 0.1], duration=DUR)
    assert g.metrics.shape == (2, 3, 2, len(METRIC_NAMES), 2)
    assert g.metric("rms").shape == (2, 3, 2, 2) and g.metric("rms", joint=1).shape == (2, 3, 2)
    assert g.failed.shape == (2, 3, 2) and not g.failed.any()
    # the sweep's paper point equals a plain simulation of the proposed law
    row = compare_controllers("nominal", controllers=["proposed"], record_every=0)
    full = gain_sweep([5.0], [55.0], [0.05])
    np.testing.assert_array_equal(full.metrics[0, 0, 0], row.metrics[0])


def test_phi_trades_chattering_for_tracking_under_noise():
    """Checked first (notebook 06): under feedback noise a wider boundary layer strictly lowers the
    chattering index; the RMS error sits on a noise floor up to phi ~ 0.05 and rises beyond.
    (On the nominal case chattering is flat up to phi ~ 0.1 and only then falls, so the noise
    case is the one with a monotone chattering curve.)"""
    phi = [0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0]
    g = gain_sweep([5.0], [55.0], phi, scenario="noise", duration=2.0)
    chat = g.metric("chattering").max(axis=-1)[:, 0, 0]
    rms = g.metric("rms").max(axis=-1)[:, 0, 0]
    assert np.all(np.diff(chat) < 0), chat
    assert np.all(np.diff(rms[2:]) > 0) and rms[-1] > 1.5 * rms.min(), rms


def test_gain_sweep_picks_a_stable_step_for_stiff_points():
    g = gain_sweep([5.0], [55.0], [0.01], duration=DUR)
    assert g.dt < 1e-3 and not g.failed.any()
    assert g.dt == auto_step([Row(PAPER.plant, proposed_with(phi=0.01), SCENARIOS["nominal"])], DUR)
    with pytest.raises(InputError, match="stability limit"):
        gain_sweep([5.0], [55.0], [0.01], dt=1e-3, duration=DUR)


def test_auto_step_halves_the_default_until_stable():
    nom = SCENARIOS["nominal"]
    assert auto_step([Row(PAPER.plant, PROPOSED, nom)], 5.0) == DEFAULT_DT  # limit 1.78 ms
    for phi in (0.02, 0.01, 0.002):
        rows = [Row(PAPER.plant, PROPOSED, nom), Row(PAPER.plant, proposed_with(phi=phi), nom)]
        dt = auto_step(rows, 5.0)
        k = math.log2(DEFAULT_DT / dt)
        assert k == int(k) and k >= 1                       # the 1 ms grid stays on the grid
        assert dt <= 0.8 * stable_step_limits(rows).min() < 2 * dt / 0.8 * 1.0001
    with pytest.raises(InputError, match=mentions("(proposed/nominal)", "dt <", "10,000,000")):
        auto_step([Row(PAPER.plant, proposed_with(h=1e6, phi=1e-6), nom)], 5.0)


@pytest.mark.parametrize("kw, match", [
    ({"kp_values": []}, "kp_values must be a non-empty"),
    ({"h_values": [-1.0]}, "h_values must be finite and >= 0"),
    ({"phi_values": [0.0]}, "phi_values must be > 0"),
    ({"scenario": "storm"}, "unknown scenario 'storm'"),
], ids=["empty-kp", "negative-h", "zero-phi", "scenario"])
def test_gain_sweep_bad_input(kw, match):
    args = {"kp_values": [5.0], "h_values": [55.0], "phi_values": [0.05], **kw}
    with pytest.raises(InputError, match=match):
        gain_sweep(**args)


def test_compare_controllers_overrides_only_the_given_gains():
    # its speed (the 0.5 s interactive budget) is measured in benchmarks/bench_montecarlo.py
    res = compare_controllers("noise", proposed={"kp": (8.0, 8.0), "phi": 0.1})
    assert [r.controller.name for r in res.rows] == list(COMPARED)
    assert res.rows[0].controller.kp == (8.0, 8.0) and res.rows[0].controller.h == (55.0, 55.0)


# ---- bad input -----------------------------------------------------------------------------


@pytest.mark.parametrize("kw, match", [
    ({"samples": 0}, r"samples must be an integer >= 1, got 0"),
    ({"samples": 2.5}, r"samples must be an integer >= 1, got 2.5"),
    ({"spread": 1.0}, r"spread must be in \[0, 1\), got 1.0"),
    ({"spread": -0.1}, r"spread must be in \[0, 1\), got -0.1"),
    ({"controllers": ["proposed", "lqr"]}, r"unknown controller\(s\) 'lqr'; choose from proposed"),
    ({"controllers": []}, r"controllers must name at least one"),
    ({"scenario": "storm"}, r"unknown scenario 'storm'; choose one of nominal"),
    ({"workers": 0}, r"workers must be an integer in 1\.\.\d+ \(the CPUs this process may use\), got 0"),
    ({"chunk": 0}, r"chunk must be an integer >= 1, got 0"),
    ({"seed": -1}, r"seed must be an integer >= 0, got -1"),
], ids=["samples0", "samples-float", "spread1", "spread-neg", "controller", "no-controllers",
        "scenario", "workers0", "chunk0", "seed-neg"])
def test_bad_input(kw, match):
    args = {"samples": 2, "seed": 0, "duration": DUR, "progress": False, **kw}
    with pytest.raises(InputError, match=match):
        monte_carlo(**args)


def test_spread_too_wide_for_the_step():
    with pytest.raises(InputError, match="stability limit .* lower dt or spread"):
        monte_carlo(2, seed=0, spread=0.95, controllers=["proposed"], duration=DUR)


# ---- command line --------------------------------------------------------------------------


def test_cli_writes_identical_files(tmp_path, capsys):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    base = ["montecarlo", "--samples", "3", "--seed", "4", "--controllers", "proposed,smc",
            "--scenario", "noise", "--quiet"]
    assert main([*base, "--workers", "1", "--csv", str(a)]) == 0
    assert main([*base, "--chunk", "2", "--csv", str(b)]) == 0
    assert a.read_bytes() == b.read_bytes()
    cols = read_csv(a)
    assert list(cols["controller"]) == ["proposed", "smc"] * 3
    assert capsys.readouterr().out == ""


@pytest.mark.parametrize("args, fragment", [
    (["--samples", "0"], "samples must be an integer >= 1, got 0"),
    (["--samples", "2", "--spread", "1.5"], "spread must be in [0, 1), got 1.5"),
    (["--samples", "2", "--controllers", "proposed,foo"], "unknown controller(s) 'foo'"),
    (["--samples", "2", "--workers", "0"], "workers must be an integer in 1.."),
    (["--samples", "2", "--scenario", "storm"], "unknown scenario 'storm'"),
    (["--samples", "many"], "argument --samples: 'many' is not a whole number"),
    (["--samples", "1_000"], "argument --samples: '1_000' is not a whole number"),
    (["--samples", "2", "--connect-timeout", "3"], "--connect-timeout needs --scheduler"),
    (["--samples", "2", "--seed", "2"], "argument --seed: given more than once"),
], ids=["samples", "spread", "controllers", "workers", "scenario", "not-int", "underscore",
        "timeout-alone", "seed-twice"])
def test_cli_one_line_errors(tmp_path, capsys, args, fragment):
    assert main(["montecarlo", "--seed", "1", "--csv", str(tmp_path / "x.csv"), *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("ptsmc: error: ") and fragment in err[0], err
    assert not (tmp_path / "x.csv").exists()


def test_cli_module_exit_status(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "ptsmc", "montecarlo", "--samples", "-3",
                           "--seed", "0", "--csv", str(tmp_path / "x.csv")],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stderr.strip() == "ptsmc: error: samples must be an integer >= 1, got -3"


@pytest.mark.parametrize("kw, match", [
    ({"controllers": 3}, r"controllers must be a comma-separated string or a sequence of names"),
    ({"controllers": None}, r"controllers must be a comma-separated string .*got None"),
    ({"scenario": ["nominal"]}, r"unknown scenario \['nominal'\]; choose one of nominal"),
    ({"dt": 1e-300}, r"duration / dt = 1.5 / 1e-300 = 1.5e\+300 RK4 steps; at most 10,000,000"),
    ({"dt": 5e-324}, r"duration / dt = .* = inf RK4 steps"),
    ({"workers": 1.0}, r"workers must be an integer in 1\.\.\d+ .*got 1.0"),
    ({"progress": "no"}, r"progress must be True, False or None, got 'no'"),
], ids=["controllers-int", "controllers-None", "scenario-list", "dt-tiny", "dt-denormal",
        "workers-float", "progress-str"])
def test_bad_input_types(kw, match):
    args = {"samples": 1, "seed": 0, "duration": DUR, "progress": False,
            "controllers": ["zero"], **kw}
    with pytest.raises(InputError, match=match):
        monte_carlo(**args)


@pytest.fixture(scope="module")
def zero_chunks():
    return [run_chunk(0, a, b, controllers="zero", duration=DUR) for a, b in ((0, 2), (1, 3),
                                                                            (3, 4))]


def test_concat_rejects_bad_parts(zero_chunks):
    first, overlapping, gapped = zero_chunks
    with pytest.raises(InputTypeError, match=mentions("parts", "MonteCarloResult", "int")):
        MonteCarloResult.concat(3)
    with pytest.raises(InputTypeError, match=mentions("parts", "all be MonteCarloResult", "int")):
        MonteCarloResult.concat([first, 3])
    with pytest.raises(InputError, match=mentions("starting at sample 1", "ending at sample 1",
                                                  "overlap")):
        MonteCarloResult.concat([first, overlapping])
    with pytest.raises(InputError, match=mentions("starting at sample 3", "ending at sample 1",
                                                  "gap")):
        MonteCarloResult.concat([gapped, first])
    joined = MonteCarloResult.concat([gapped, run_chunk(0, 2, 3, controllers="zero",
                                                        duration=DUR), first])
    assert joined.sample.tolist() == [0, 1, 2, 3]   # consecutive parts, in any order


def test_result_accessors_reject_bad_arguments(zero_chunks, tmp_path):
    res = zero_chunks[0]
    for joint in (1.0, True, 3):
        with pytest.raises(InputError, match=f"joint must be 1 or 2, got {joint!r}"):
            res.metric("rms", joint=joint)
    with pytest.raises(InputError, match="joint must be 1 or 2, got 0"):
        res.worst(controller="zero", joint=0)
    with pytest.raises(InputTypeError, match="result must be a MonteCarloResult, got int"):
        write_csv(3, tmp_path / "x.csv")
    with pytest.raises(InputError, match="nominal must be a Plant, got int"):
        draw_parameters(0, 0, 2, nominal=3)


@pytest.mark.parametrize("call, match", [
    (lambda: gain_sweep("a", [55.0]), r"kp_values must be a non-empty 1-D sequence of numbers, "
                                      r"got 'a'"),
    (lambda: gain_sweep([5.0], [55.0], dt=1e-300), r"duration / dt = 5 / 1e-300"),
    (lambda: gain_sweep([5.0], [1e9], [1e-9]),
     r"the stiffest row \(proposed/nominal\) needs dt < .* more than 10,000,000 RK4 steps"),
    (lambda: compare_controllers(proposed={"kq": 1.0}), r"proposed: unknown key\(s\) kq; allowed: c, "
                                                        r"h, kp, phi"),
    (lambda: compare_controllers(proposed=3), r"proposed must be a dict of gains .*got int"),
], ids=["sweep-str", "sweep-dt", "sweep-stiff", "compare-key", "compare-type"])
def test_sweep_and_compare_bad_input(call, match):
    with pytest.raises(InputError, match=match):
        call()


@pytest.mark.parametrize("bad", ["5", ["1", "2"], True, [True, False]],
                         ids=["str", "str-items", "bool", "bools"])
def test_gain_sweep_refuses_strings_and_bools(bad):
    for grids, name in (((bad, [55.0]), "kp_values"), (([5.0], bad), "h_values"),
                        (([5.0], [55.0], bad), "phi_values")):
        with pytest.raises(InputTypeError, match=mentions(name, "numbers", repr(bad))):
            gain_sweep(*grids)


def test_cli_checks_the_csv_path_before_running(tmp_path, capsys):
    assert main(["montecarlo", "--samples", "2", "--seed", "0", "--csv", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"ptsmc: error: --csv {str(tmp_path)!r} is a folder; give a file name"]


# --------------------------------------------------------------------------------------------
# Run-size estimates and bounds; read_csv of bad files
# --------------------------------------------------------------------------------------------


def test_estimate_run_by_hand():
    from ptsmc.analysis.robustness import montecarlo as mc

    est = mc.estimate_run(10, 4, 5.0, 1e-3, workers=1)
    assert (est.rows, est.steps, est.workers) == (40, 5000, 1)
    assert est.seconds == pytest.approx(40 * 5000 / mc.EST_STEPS_PER_SECOND)
    assert est.bytes == 40 * mc.EST_BYTES_PER_ROW
    assert not est.too_large
    big = mc.estimate_run(10**12, 4, 5.0, 1e-3, workers=1)
    assert big.too_large
    with pytest.raises(InputError, match=mentions("too large", "4,000,000,000,000 closed loops",
                                                  "5,000 RK4 steps", "days", "TiB", "1 h", "4 GiB",
                                                  "pass x")):
        mc.check_run_size(big, flag="x")
    mc.check_run_size(big, allow_large=True)  # asked for: no error


def test_huge_run_refused_before_it_starts(capsys):
    from ptsmc.cli.main import main

    t0 = time.perf_counter()
    assert main(["montecarlo", "--samples", "1000000000000", "--seed", "1", "--csv",
                 "/nonexistent-folder-is-checked-first/x.csv"]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["montecarlo", "--samples", "1000000000000", "--seed", "1", "--csv", "-"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("ptsmc: error: run too large: 4,000,000,000,000 closed loops")
    assert err.rstrip().endswith("(pass allow_large=True, --allow-large on the command line, to "
                                 "run it anyway, or lower the samples)")
    with pytest.raises(InputError, match="run too large"):
        monte_carlo(10**12, seed=1)
    with pytest.raises(InputTypeError, match="allow_large must be True or False, got 1"):
        monte_carlo(1, seed=1, allow_large=1)
    assert time.perf_counter() - t0 < 10


def test_csv_dash_writes_stdout(capsys):
    from ptsmc.cli.main import main

    assert main(["montecarlo", "--samples", "2", "--seed", "3", "--controllers", "zero",
                 "--csv", "-", "--quiet"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("sample,controller,scenario,m1,")
    assert [ln.split(",")[:2] for ln in lines[1:]] == [["0", "zero"], ["1", "zero"]]


@pytest.mark.parametrize("text, msg", [
    ("", "empty file (no header line)"),
    ("a,b\n1,2\n", "line 1 is not a ptsmc montecarlo header"),
], ids=["empty", "foreign"])
def test_read_csv_refuses_bad_files(tmp_path, text, msg):
    from ptsmc.errors import DataError

    p = tmp_path / "mc.csv"
    p.write_text(text)
    with pytest.raises(DataError, match=re.escape(f"{p}: {msg}")):
        read_csv(p)


def test_read_csv_names_the_bad_line(tmp_path):
    from ptsmc.errors import DataError

    res = monte_carlo(1, seed=0, controllers="zero", duration=0.01)
    p = write_csv(res, tmp_path / "mc.csv")
    lines = p.read_text().splitlines()
    p.write_text("\n".join([lines[0], lines[1].rsplit(",", 1)[0]]) + "\n")
    with pytest.raises(DataError, match=r"line 2 has 27 values, the header 28$"):
        read_csv(p)
    cells = lines[1].split(",")
    cells[3] = "ten"
    p.write_text("\n".join([lines[0], ",".join(cells)]) + "\n")
    with pytest.raises(DataError, match=r"line 2, column m1: 'ten' is not a number"):
        read_csv(p)
    with pytest.raises(DataError, match="no such file or directory"):
        read_csv(tmp_path / "missing.csv")
    with pytest.raises(InputTypeError, match="path must be a file name, got None"):
        read_csv(None)


# ---- the default spread is the data's ----------------------------------------------------


@pytest.fixture(scope="module")
def wide_box(tmp_path_factory):
    """A copy of the packaged data whose montecarlo.toml chooses spread = 0.2."""
    folder = tmp_path_factory.mktemp("wide_box")
    for f in DATA_FILES:
        (folder / f).write_text((packaged_data_folder() / f).read_text())
    (folder / "montecarlo.toml").write_text(
        "[montecarlo]\nspread = 0.2\nreason = \"a box twice as wide as the paper's 10 %\"\n")
    return folder


def test_the_default_spread_is_the_datas(wide_box):
    assert mc.monte_carlo(2, data=PAPER, controllers="zero", duration=DUR,
                          progress=False).spread == PAPER.montecarlo.spread
    ds = load_dataset(wide_box)
    res = mc.monte_carlo(3, seed=5, data=ds, controllers="zero", duration=DUR, progress=False)
    assert res.spread == 0.2
    np.testing.assert_array_equal(res.params, mc.draw_parameters(5, 0, 3, 0.2, ds.plant))
    chunk = mc.run_chunk(5, 0, 3, data=ds, controllers="zero", duration=DUR)
    assert chunk == res
    # an explicit spread still wins
    assert mc.monte_carlo(2, spread=0.05, data=ds, controllers="zero", duration=DUR,
                          progress=False).spread == 0.05


def test_cli_spread_default_follows_the_data_folder(wide_box, tmp_path):
    out = tmp_path / "mc.csv"
    assert main(["montecarlo", "--samples", "40", "--seed", "2", "--controllers", "zero",
                 "--quiet", "--data", str(wide_box), "--csv", str(out)]) == 0
    cols = read_csv(out)
    rel = cols["m1"] / PAPER.plant.m1 - 1
    assert np.abs(rel).max() <= 0.2 and np.abs(rel).max() > 0.1    # the 0.2 box, not 0.1


# ---- monte_carlo_csv checks its target (and its arguments) before any work ----------------


def test_monte_carlo_csv_refuses_the_data_before_any_work(wide_box, monkeypatch):
    def no_work(*a, **k):
        raise AssertionError("simulated before the target was checked")

    monkeypatch.setattr(mc, "run_chunk", no_work)
    ds = load_dataset(wide_box)
    for target in (packaged_data_folder() / "plant.toml", wide_box / "montecarlo.toml",
                   wide_box / "bounds.toml", packaged_data_folder() / "__init__.py"):
        existed = target.exists()
        before = target.read_bytes() if existed else None
        with pytest.raises(OutputError, match="path .* is the input file"):
            mc.monte_carlo_csv(target, 2, data=ds, controllers="zero", duration=DUR)
        assert target.exists() == existed and (not existed or target.read_bytes() == before)


def test_write_csv_refuses_the_packaged_data(zero_chunks):
    target = packaged_data_folder() / "plant.toml"
    before = target.read_bytes()
    with pytest.raises(OutputError, match="is the input file"):
        write_csv(zero_chunks[0], target)
    assert target.read_bytes() == before


@pytest.mark.parametrize("kw, match", [
    ({"connect_timeout": 3.0}, "connect_timeout needs scheduler="),
    ({"scheduler": "tcp://127.0.0.1:9", "workers": 2}, "workers has no effect on a remote Dask "
                                                       "scheduler"),
], ids=["timeout-without-scheduler", "workers-remote"])
def test_monte_carlo_csv_refuses_an_option_that_would_be_ignored(tmp_path, kw, match):
    with pytest.raises(InputError, match=match):
        mc.monte_carlo_csv(tmp_path / "x.csv", 2, data=PAPER, controllers="zero", duration=DUR,
                           **kw)
    assert not (tmp_path / "x.csv").exists()


def test_a_result_names_an_unknown_controller_or_parameter(small_run, tmp_path):
    known = ", ".join(small_run.controllers)
    with pytest.raises(InputError, match=mentions("controller", "'lqr'", known)):
        small_run.select("lqr")
    with pytest.raises(InputError, match=mentions("parameter", "'m3'", "m1")):
        small_run.param("m3")
    with pytest.raises(InputTypeError, match=mentions("allow_large", "True or False", "'yes'")):
        mc.monte_carlo_csv(tmp_path / "x.csv", 2, data=PAPER, controllers="zero", duration=DUR,
                           allow_large="yes")


def test_controller_names_are_distinct():
    from ptsmc.analysis.robustness.arguments import controller_names
    assert controller_names("proposed,ctc") == ("proposed", "ctc")
    with pytest.raises(InputError, match=mentions("controllers", "distinct", "ctc, ctc")):
        controller_names("ctc,ctc")


def test_a_binary_file_is_not_a_montecarlo_csv(tmp_path):
    p = tmp_path / "x.csv"
    p.write_bytes(b"\xff\xfe\x00binary")
    with pytest.raises(DataError, match=mentions("x.csv", "not a ptsmc montecarlo CSV")):
        read_csv(p)


def test_concat_refuses_consecutive_parts_of_different_runs(zero_chunks):
    first = zero_chunks[0]                                   # seed 0, samples 0..1
    other_seed = run_chunk(1, 2, 3, controllers="zero", duration=DUR)
    with pytest.raises(InputError, match=mentions("different runs", "seed")):
        MonteCarloResult.concat([first, other_seed])
