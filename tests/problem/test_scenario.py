"""ptsmc.scenarios: section 6's scenarios, the noise model, the disturbance, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import PAPER, mentions, plant_with, reference_with, scenario_with

from ptsmc.errors import DataError, InputError, InputTypeError
from ptsmc.problem.controllers import ZeroController
from ptsmc.problem.dataset import load_scenarios
from ptsmc.problem.scenario import NOISE_SIGNALS, SCENARIO_NAMES
from ptsmc.simulation.rows import Row, make_rows
from ptsmc.simulation.simulate import simulate


def test_the_four_scenarios(dataset):
    scenarios = dataset.paper_scenarios
    assert tuple(scenarios) == SCENARIO_NAMES
    assert tuple(dataset.scenarios) == (*SCENARIO_NAMES, "digital")     # notebook 08's, not the paper's
    for s in scenarios.values():
        assert (s.duration, s.q0, s.dq0, s.transient) == (5.0, (0.3, 0.4), (0.0, 0.0), 1.0)
    u, n, d = scenarios["uncertainty"], scenarios["noise"], scenarios["disturbance"]
    assert (u.mass_scale, u.length_scale, u.noise_amplitude, u.disturbance_amplitude) == (1.1, 1.1, 0, 0)
    assert (n.noise_amplitude, n.noise_hold, n.noise_signals) == (0.015, 0.01, NOISE_SIGNALS)
    assert (n.mass_scale, n.disturbance_amplitude) == (1.0, 0.0)
    assert (d.disturbance_amplitude, d.disturbance_frequency, d.noise_amplitude) == (5.0, 3.0, 0.0)
    nom = scenarios["nominal"]
    assert (nom.mass_scale, nom.length_scale, nom.noise_amplitude, nom.disturbance_amplitude) \
        == (1.0, 1.0, 0.0, 0.0)


def test_initial_position_is_on_the_reference(scenarios, reference):
    qd0, _, _ = reference(0.0)
    np.testing.assert_allclose(scenarios["nominal"].q0, qd0)


def test_uncertainty_changes_the_plant_only(plant, controllers, scenarios):
    rows = make_rows([controllers["ctc"], controllers["proposed"]], scenarios, plant)
    by = {(r.controller.name, r.scenario.name): r for r in rows}
    true = by["ctc", "uncertainty"].plant
    # masses and lengths +10 %, friction unchanged
    np.testing.assert_allclose(true.as_array(), [11.0, 1.1, 1.1, 1.1, 0.1, 0.1, 0.1, 0.1])
    # the controller keeps the nominal Table 2 model in every scenario
    for (name, _), r in by.items():
        if name == "ctc":
            assert r.controller.model == plant
    for s in ("nominal", "noise", "disturbance"):
        assert by["ctc", s].plant == plant


def test_noise_reproducible_per_seed_and_different_across_seeds(scenarios):
    n = scenarios["noise"]
    a, b, c = n.noise(1), n.noise(1), n.noise(2)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    # the stream is a second, independent key
    assert not np.allclose(n.noise(1, stream=1), a)
    np.testing.assert_array_equal(n.noise(1, stream=1), n.noise(1, stream=1))


def test_noise_bounds_shape_and_distribution(scenarios):
    n = scenarios["noise"]
    x = n.noise(7)
    # sample j acts on [j*hold, (j+1)*hold): floor(5 / 0.01) + 2 samples cover [0, 5]
    assert x.shape == (502, 4)
    A = 0.015
    assert np.all(np.abs(x) <= A)
    # uniform on [-A, A]: mean 0, std A/sqrt(3) (2008 samples: 4 sigma margins)
    assert abs(x.mean()) < 4 * A / math.sqrt(3) / math.sqrt(x.size)
    assert x.std() == pytest.approx(A / math.sqrt(3), rel=0.05)
    assert x.min() < -0.9 * A and x.max() > 0.9 * A


def test_noise_signals_mask():
    s = scenario_with("q-only", noise_amplitude=0.1, noise_signals=("q2",))
    x = s.noise(0)
    assert np.all(x[:, [0, 2, 3]] == 0) and np.all(x[:, 1] != 0)
    assert s.noise_mask().tolist() == [0, 1, 0, 0]
    assert np.all(scenario_with("quiet").noise(0) == 0)


def test_noise_hold_period_is_respected_by_the_simulator(plant, controllers, scenarios):
    # the torque the kernel recorded at t_k must be the law evaluated on x_k + noise[k // 10]
    # (hold = 10 ms = 10 steps of 1 ms), the noise sample index computed here in integers.
    sc = scenarios["noise"]
    c = controllers["proposed"]
    res = simulate(Row(plant, c, sc), seed=3, duration=1.0)
    k = np.arange(res.t.size)
    n = sc.noise(3, duration=1.0)[k // 10]
    qd, dqd, ddqd = res.qd, res.dqd, np.stack([-0.1 * np.sin(res.t), -0.1 * np.cos(res.t)], -1)
    x = res.x[0]
    tau = c.torque(res.t, x[:, :2] + n[:, :2], x[:, 2:] + n[:, 2:], qd, dqd, ddqd)
    np.testing.assert_allclose(res.tau[0], tau, rtol=1e-12, atol=1e-9)
    # and the noise really acts: the same run without noise differs
    quiet = simulate(Row(plant, c, scenarios["nominal"]), duration=1.0)
    assert np.abs(quiet.tau[0] - res.tau[0]).max() > 1.0


def test_noise_reaches_only_the_controller(plant, scenarios):
    # the free arm does not see the feedback noise: identical trajectories with and without it
    a = simulate(Row(plant, ZeroController(), scenarios["noise"]), seed=5, duration=1.0)
    b = simulate(Row(plant, ZeroController(), scenarios["nominal"]), duration=1.0)
    np.testing.assert_array_equal(a.x, b.x)


def test_disturbance_amplitude_and_frequency(plant, scenarios):
    d = scenarios["disturbance"]
    # d(t) = 5 sin(3 t): 5 at t = pi/6, -5 at pi/2, 0 at pi/3
    np.testing.assert_allclose(d.disturbance(math.pi / 6), [5.0, 5.0])
    np.testing.assert_allclose(d.disturbance([math.pi / 2, math.pi / 3]), [[-5, -5], [0, 0]], atol=1e-14)
    # in the simulator: free frictionless arm from rest. Over 0.1 s the arm barely moves
    # (|q - q0| < 4e-3 rad), so M(q) ~ M(q0), N ~ 0 and q' ~ M(q0)^-1 (5/3)(1 - cos 3t) (1, 1).
    fr = plant.frictionless()
    res = simulate(Row(fr, ZeroController(), d), duration=0.1, dt=1e-3)
    M0 = fr.mass_matrix(d.q0)
    impulse = 5.0 / 3.0 * (1 - np.cos(3 * res.t))
    expect = np.linalg.solve(M0, np.ones(2))[None] * impulse[:, None]
    np.testing.assert_allclose(res.dq[0][10:], expect[10:], rtol=1e-2)
    # a wrong frequency (2 rad/s) or amplitude (2.5 N m) would be far outside that tolerance
    assert abs(res.dq[0][-1, 0] / expect[-1, 0] - 1) < 1e-2
    # nominal: nothing happens to the free arm at rest
    assert np.all(simulate(Row(fr, ZeroController(), scenarios["nominal"]), duration=0.1).dq == 0)


@pytest.mark.parametrize("kw, facts", [
    ({"mass_scale": 0}, ("mass_scale", "> 0", "0.0")),
    ({"length_scale": -1.1}, ("length_scale", "> 0", "-1.1")),
    ({"noise_amplitude": -0.1}, ("noise_amplitude", ">= 0", "-0.1")),
    ({"noise_hold": 0.0}, ("noise_hold", "> 0", "0.0")),
    ({"noise_signals": ("q1", "q3")}, ("noise_signals", "distinct", "'q3'")),
    ({"noise_signals": ("q1", "q1")}, ("noise_signals", "distinct", "('q1', 'q1')")),
    ({"disturbance_amplitude": math.inf}, ("disturbance_amplitude", "finite", "inf")),
    ({"disturbance_frequency": -3.0}, ("disturbance_frequency", ">= 0", "-3.0")),
    ({"duration": 0.0}, ("duration", "> 0", "0.0")),
    ({"q0": (0.1, math.nan)}, ("q0[1]", "finite", "nan")),
    ({"dq0": (1, 2, 3)}, ("dq0", "a pair", "(3,)")),
    ({"transient": -1.0}, ("transient", ">= 0", "-1.0")),
    ({"transient": 5.0}, ("transient", "< duration (5.0)", "got 5.0")),
], ids=lambda x: str(x))
def test_scenario_rejects_bad_values(kw, facts):
    with pytest.raises(InputError, match=mentions(*facts)):
        scenario_with("bad", **kw)


@pytest.mark.parametrize("seed, exc", [(-1, InputError), (1.5, InputTypeError), ("1", InputTypeError),
                                       (True, InputTypeError), (None, InputTypeError)],
                         ids=["neg", "float", "str", "bool", "None"])
def test_noise_rejects_bad_seeds(scenarios, seed, exc):
    with pytest.raises(exc, match=mentions("seed", "integer >= 0", repr(seed))):
        scenarios["noise"].noise(seed)


def test_noise_rejects_bad_stream_and_duration(scenarios):
    with pytest.raises(InputError, match=mentions("stream", "integer >= 0", "-2")):
        scenarios["noise"].noise(0, stream=-2)
    with pytest.raises(InputError, match=mentions("duration", "> 0", "-1.0")):
        scenarios["noise"].noise(0, duration=-1.0)


#: a complete [defaults] table for hand-written scenario files
DEFAULTS = ("[defaults]\nduration = 2.0\nq0 = [0.3, 0.4]\ndq0 = 0.0\ntransient = 1.0\n"
            "noise_hold = 0.01\nnoise_signals = ['q1', 'q2', 'dq1', 'dq2']\n"
            "control_period = 0.0\ncontrol_delay = 0\ntorque_limit = [inf, inf]\n"
            "encoder_counts = 0\nvelocity_estimate = 'true'\nvelocity_cutoff = inf\n")


def table_a(**changes) -> str:
    """A scenario table ``[a]`` stating its own keys (SCENARIO_OWN_KEYS), with ``changes``."""
    own = {"description": "'a'", "mass_scale": 1.0, "length_scale": 1.0, "noise_amplitude": 0.0,
           "disturbance_amplitude": 0.0, "disturbance_frequency": 0.0, **changes}
    return "[a]\n" + "".join(f"{k} = {v}\n" for k, v in own.items())


def test_load_scenarios_bad_files(tmp_path):
    p = tmp_path / "s.toml"
    ref = PAPER.reference
    p.write_text(DEFAULTS + table_a(noise_amplitude=0.1))
    out = load_scenarios(p, ref)
    assert out["a"].duration == 2.0 and out["a"].noise_amplitude == 0.1   # defaults merged
    assert out["a"].reference == ref
    p.write_text("[defaults]\nduraton = 2.0\n")
    with pytest.raises(DataError, match=mentions("s.toml [defaults]", "unknown", "duraton",
                                                 "duration")):
        load_scenarios(p, ref)
    p.write_text(DEFAULTS + "[a]\nnoise = 0.1\n")
    with pytest.raises(DataError, match=mentions("s.toml [a]", "unknown", "noise",
                                                 "noise_amplitude")):
        load_scenarios(p, ref)
    p.write_text("a = 1.0\n")
    with pytest.raises(DataError, match=mentions("s.toml [a]", "a table", "float 1.0")):
        load_scenarios(p, ref)
    p.write_text(DEFAULTS + table_a(mass_scale=-1.0))
    with pytest.raises(DataError, match=mentions("s.toml [a]", "mass_scale", "> 0", "-1.0")):
        load_scenarios(p, ref)
    p.write_text(DEFAULTS + table_a(q0="[0.1, 0.2, 0.3]"))
    with pytest.raises(DataError, match=mentions("s.toml [a]", "q0", "a pair", "(3,)")):
        load_scenarios(p, ref)
    p.write_text("[a\n")
    with pytest.raises(DataError, match=mentions("s.toml", "invalid TOML")):
        load_scenarios(p, ref)
    # every scenario needs its initial state, duration, transient and noise hold: no default
    p.write_text("[defaults]\nduration = 2.0\n" + table_a(noise_amplitude=0.1))
    with pytest.raises(DataError, match=mentions(
            "s.toml [a]", "missing", "noise_hold, noise_signals, q0, dq0, transient, control_period, "
            "control_delay, torque_limit, encoder_counts, velocity_estimate, velocity_cutoff",
            "[defaults]", "nothing is defaulted")):
        load_scenarios(p, ref)
    # the reference of eq. (67) comes from the file when not given
    p.write_text(DEFAULTS + "[a]\n")
    with pytest.raises(DataError, match=mentions("s.toml", "missing", "[reference]")):
        load_scenarios(p)
    p.write_text(DEFAULTS + "[reference]\no1 = 0.0\no2 = 0.0\na1 = 1.0\na2 = 2.0\nw = 3.0\n"
                 + table_a())
    assert load_scenarios(p)["a"].reference == reference_with(o1=0.0, o2=0.0, a1=1.0, a2=2.0, w=3.0)
    p.write_text(DEFAULTS + "[reference]\no1 = 0.0\no2 = 0.0\na1 = 1.0\na2 = -2.0\nw = 3.0\n[a]\n")
    with pytest.raises(DataError, match=mentions("s.toml [reference]", "a2", ">= 0", "-2.0")):
        load_scenarios(p)
    p.write_text(DEFAULTS)
    with pytest.raises(DataError, match=mentions("s.toml", "no scenario")):
        load_scenarios(p, ref)


def test_true_plant_scales(scenarios):
    p = plant_with(m1=2, m2=4, L1=0.5, L2=2, v1=1, v2=1, p1=1, p2=1)
    t = scenario_with("x", mass_scale=2.0, length_scale=0.5).true_plant(p)
    np.testing.assert_allclose(t.as_array(), [4, 8, 0.25, 1, 1, 1, 1, 1])


@pytest.mark.parametrize("kw, exc, facts", [
    ({"name": 3}, InputTypeError, ("name", "string", "3")),
    ({"name": ""}, InputError, ("name", "non-empty", "''")),
    ({"description": 5}, InputTypeError, ("description", "string", "5")),
    ({"noise_signals": "q1"}, InputTypeError, ("noise_signals", "('q1', 'q2', 'dq1', 'dq2')", "'q1'")),
    ({"noise_signals": 5}, InputTypeError, ("noise_signals", "list of names", "5")),
    ({"noise_signals": None}, InputTypeError, ("noise_signals", "list of names", "None")),
    ({"noise_hold": 1e-300}, InputError, ("noise_hold", "5e+300", "10,000,000")),
], ids=["name-int", "name-empty", "description", "signals-str", "signals-int", "signals-None",
        "hold-tiny"])
def test_scenario_rejects_bad_types(kw, exc, facts):
    with pytest.raises(exc, match=mentions(*facts)):
        scenario_with(**{"name": "bad", **kw})


def test_scenario_methods_reject_bad_arguments(scenarios):
    with pytest.raises(InputTypeError, match=mentions("nominal", "Plant", "int")):
        scenarios["uncertainty"].true_plant(3)
    with pytest.raises(InputTypeError, match=mentions("t", "1-D array [s]", "'a'")):
        scenarios["disturbance"].disturbance("a")
    with pytest.raises(InputError, match=mentions("t", "finite", "nan")):
        scenarios["disturbance"].disturbance(math.nan)
    with pytest.raises(InputError, match=mentions("noise_hold", "1e+09 s", "10,000,000")):
        scenarios["noise"].noise(0, duration=1e9)


def test_load_scenarios_defaults_must_be_a_table(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text("defaults = 3\n[a]\n")
    with pytest.raises(DataError, match=mentions("s.toml [defaults]", "a table", "int 3")):
        load_scenarios(p, PAPER.reference)
    p.write_text(DEFAULTS + table_a(noise_signals="'q1'"))
    with pytest.raises(DataError, match=mentions("s.toml [a]", "noise_signals", "list of names",
                                                 "'q1'")):
        load_scenarios(p, PAPER.reference)


# ---- digital implementation keys ----------------------------------------------------------


def test_the_paper_scenarios_are_continuous_with_ideal_sensors_and_actuators(dataset):
    for s in dataset.paper_scenarios.values():
        assert (s.control_period, s.control_delay, s.torque_limit, s.encoder_counts,
                s.velocity_estimate, s.velocity_cutoff) == (0.0, 0, (math.inf, math.inf), 0,
                                                            "true", math.inf)
        assert not s.sampled and s.encoder_step == 0.0 and s.velocity_filter_gain == 1.0


def test_digital_settings_by_hand():
    s = scenario_with("d", control_period=1e-3, control_delay=1, torque_limit=(150, 50),
                 encoder_counts=2**16, velocity_estimate="difference", velocity_cutoff=100.0)
    assert s.sampled and s.torque_limit == (150.0, 50.0)
    assert s.encoder_step == pytest.approx(9.587379924285257e-05, rel=1e-15)   # 2 pi / 65536
    # a = 1 - exp(-2 pi 100 Hz 1 ms) = 1 - exp(-0.6283...) = 0.46651...
    assert s.velocity_filter_gain == pytest.approx(1.0 - math.exp(-0.2 * math.pi), rel=1e-15)
    assert scenario_with("one", torque_limit=80.0).torque_limit == (80.0, 80.0)


def test_digital_keys_load_from_toml(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text(DEFAULTS + table_a(
                     control_period=2e-3, control_delay=1, torque_limit="[100.0, inf]",
                     encoder_counts=4096, velocity_estimate='"difference"', velocity_cutoff=50.0))
    d = load_scenarios(p, PAPER.reference)["a"]
    assert (d.control_period, d.control_delay, d.torque_limit, d.encoder_counts,
            d.velocity_estimate, d.velocity_cutoff) == (2e-3, 1, (100.0, math.inf), 4096,
                                                        "difference", 50.0)


@pytest.mark.parametrize("kw, exc, facts", [
    ({"control_period": -1e-3}, InputError, ("control_period", ">= 0", "-0.001")),
    ({"control_period": math.nan}, InputError, ("control_period", "finite", "nan")),
    ({"control_period": 6.0}, InputError, ("control_period", "<= duration (5.0 s)", "6.0")),
    ({"control_period": 1e-12}, InputError, ("control_period", "5e+12 samples", "10,000,000")),
    ({"control_period": 1e-3, "control_delay": 2}, InputError, ("control_delay", "0, 1", "2")),
    ({"control_period": 1e-3, "control_delay": True}, InputTypeError,
     ("control_delay", "0, 1", "True")),
    ({"control_period": 1e-3, "control_delay": 1.0}, InputTypeError,
     ("control_delay", "0, 1", "1.0")),
    ({"control_delay": 1}, InputError, ("control_delay = 1", "sampled", "control_period > 0")),
    ({"encoder_counts": 4096}, InputError, ("encoder_counts = 4096", "control_period > 0")),
    ({"velocity_estimate": "difference"}, InputError,
     ("velocity_estimate = 'difference'", "control_period > 0")),
    ({"velocity_estimate": "kalman"}, InputError, ("velocity_estimate", "true, difference", "'kalman'")),
    ({"encoder_counts": -1}, InputError, ("encoder_counts", "integer >= 0", "-1")),
    ({"encoder_counts": 4096.0}, InputTypeError, ("encoder_counts", "integer >= 0", "4096.0")),
    ({"torque_limit": (0.0, 10.0)}, InputError, ("torque_limit", "> 0", "inf: no limit", "(0.0, 10.0)")),
    ({"torque_limit": (math.nan, 10.0)}, InputError, ("torque_limit", "> 0", "(nan, 10.0)")),
    ({"torque_limit": (-math.inf, 10.0)}, InputError, ("torque_limit", "> 0", "(-inf, 10.0)")),
    ({"torque_limit": "big"}, InputTypeError, ("torque_limit", "> 0", "'big'")),
    ({"torque_limit": (1.0, 2.0, 3.0)}, InputError, ("torque_limit", "a pair", "(1.0, 2.0, 3.0)")),
    ({"velocity_cutoff": 0.0}, InputError, ("velocity_cutoff", "> 0 [Hz]", "inf: no filter", "0.0")),
    ({"velocity_cutoff": math.nan}, InputError, ("velocity_cutoff", "> 0", "nan")),
    ({"velocity_cutoff": "50"}, InputTypeError, ("velocity_cutoff", "> 0", "'50'")),
    ({"control_period": 1e-3, "velocity_cutoff": 50.0}, InputError,
     ("velocity_cutoff = 50 Hz", "velocity_estimate = 'difference'")),
], ids=lambda x: str(x))
def test_digital_keys_reject_bad_values(kw, exc, facts):
    with pytest.raises(exc, match=mentions(*facts)):
        scenario_with("bad", **kw)


def test_a_scenario_needs_a_reference():
    with pytest.raises(InputTypeError, match=mentions("reference", "Reference", "str")):
        scenario_with("bad", reference="eq67")
