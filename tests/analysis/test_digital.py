"""The sampled-data analysis: ZOH discretisation, delay, stability limits, redesign.

Expected values come from outside the code under test: the check numbers of SPEC (computed by an
earlier independent session), the discretisation by hand (the exponential of the augmented
matrix, and the closed form of the frictionless double integrator), and the Jury criterion on
the scalar modes the stiff PD decouples into.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from helpers import data_file_with, mentions
from scipy.linalg import expm
from scipy.optimize import brentq

from ptsmc.analysis import digital as dg
from ptsmc.audit import claims_digital
from ptsmc.errors import InfeasibleError, InputError, InputTypeError
from ptsmc.problem.controllers import ZeroController
from ptsmc.problem.dataset import packaged_data_folder


def _hand_zoh(plant, q2, T):
    """ZOH by hand: top block row of expm([[A, B], [0, 0]] T) (Van Loan)."""
    M = plant.mass_matrix(np.array([0.0, q2]))
    Mi = np.linalg.inv(M)
    aug = np.zeros((6, 6))
    aug[:2, 2:4] = np.eye(2)
    aug[2:4, 2:4] = -Mi @ np.diag([plant.v1, plant.v2])
    aug[2:4, 4:] = Mi
    E = expm(aug * T)
    return E[:4, :4], E[:4, 4:]


def _min_inertia(plant, q2):
    return float(np.linalg.eigvalsh(plant.mass_matrix(np.array([0.0, q2])))[0])


def _jury_boundary(m, kp, kd, delay):
    """Largest stable T of the scalar sampled loop m z'' = -kp z - kd z' (ZOH), by Jury's test.

    Frictionless ZOH: F = [[1, T], [0, 1]], G = [T^2 / (2 m), T / m]. The characteristic
    polynomial is written out by hand and tested with Jury's conditions, not with eigenvalues.
    """
    def stable(T):
        g1, g2 = T * T / (2 * m), T / m
        if delay == 0:
            # det(z I - F + G K): z^2 + a1 z + a0
            a1 = -2 + kp * g1 + kd * g2
            a0 = 1 - kd * g2 + kp * g1
            return abs(a0) < 1 and abs(a1) < 1 + a0
        # [[F, G], [-K, 0]]: z^3 - 2 z^2 + (1 + kp g1 + kd g2) z + (kp g1 - kd g2)
        a2, a1, a0 = -2.0, 1 + kp * g1 + kd * g2, kp * g1 - kd * g2
        # Jury for z^3 + a2 z^2 + a1 z + a0
        p1 = 1 + a2 + a1 + a0
        pm1 = -1 + a2 - a1 + a0
        return p1 > 0 and pm1 < 0 and abs(a0) < 1 and abs(a0 * a0 - 1) > abs(a0 * a2 - a1)

    T_hi = 1e-5
    while stable(T_hi):
        T_hi *= 1.1
    return brentq(lambda T: 1.0 if stable(T) else -1.0, T_hi / 1.1, T_hi, xtol=1e-14)


# ---- the discretisation ----------------------------------------------------------------------


@pytest.mark.parametrize("q2, T", [(0.0, 1e-3), (0.4, 1e-3), (2.0, 5e-3), (math.pi, 2e-4)])
def test_c2d_matches_hand_zoh(plant, controllers, q2, T):
    """python-control's ZOH (discrete_closed_loop) equals expm of the augmented matrix."""
    F, G = _hand_zoh(plant, q2, T)
    K = dg.feedback_gain(controllers["proposed"], q2)
    np.testing.assert_allclose(dg.discrete_closed_loop(plant, controllers["proposed"], q2, T, 0),
                               F - G @ K, rtol=1e-10, atol=1e-12)
    want = np.block([[F, G], [-K, np.zeros((2, 2))]])
    np.testing.assert_allclose(dg.discrete_closed_loop(plant, controllers["proposed"], q2, T, 1),
                               want, rtol=1e-10, atol=1e-12)


def test_frictionless_zoh_closed_form(plant, controllers):
    """Without friction the arm is a double integrator: F = [[I, T I], [0, I]], G = [T^2/2; T] M^-1."""
    arm = plant.frictionless()
    T, q2 = 1e-3, 0.7
    Mi = np.linalg.inv(arm.mass_matrix(np.array([0.0, q2])))
    F = np.block([[np.eye(2), T * np.eye(2)], [np.zeros((2, 2)), np.eye(2)]])
    G = np.vstack([T * T / 2 * Mi, T * Mi])
    K = dg.feedback_gain(controllers["ctc"], q2)
    np.testing.assert_allclose(dg.discrete_closed_loop(arm, controllers["ctc"], q2, T),
                               F - G @ K, rtol=1e-9, atol=1e-12)


def test_spec_check_numbers(plant, controllers):
    """SPEC: PD 5505 e + 1100 e' at q2 = 0.4: radius 0.995 at 1 kHz, 1.24 with one-sample delay."""
    p = controllers["proposed"]
    kp, kd = p.stiffness(0.4)
    np.testing.assert_allclose(np.diag(kp), 5505.0)
    np.testing.assert_allclose(np.diag(kd), 1100.0)
    assert dg.spectral_radius(plant, p, 0.4, 1e-3, 0) == pytest.approx(0.995, abs=5e-4)
    assert dg.spectral_radius(plant, p, 0.4, 1e-3, 1) == pytest.approx(1.24, abs=5e-3)
    # SPEC: "above 1 from about 670 Hz without delay"; the crossing is in fact at 765 Hz
    assert dg.spectral_radius(plant, p, 0.4, 1 / 670, 0) > 1.0
    assert dg.spectral_radius(plant, p, 0.4, 1 / 770, 0) < 1.0 < \
        dg.spectral_radius(plant, p, 0.4, 1 / 760, 0)


def test_poles_tend_to_continuous(plant, controllers):
    """As T -> 0 the sampled poles tend to exp(lambda T), the error shrinking like T^2 or faster."""
    p, q2 = controllers["smc"], 1.0
    sys = dg.linear_plant(plant, q2)
    lam = np.linalg.eigvals(np.asarray(sys.A) - np.asarray(sys.B) @ dg.feedback_gain(p, q2))
    errs = []
    for T in (1e-4, 5e-5):
        z = dg.discrete_poles(plant, p, q2, T)
        want = np.exp(lam * T)
        errs.append(max(np.min(np.abs(z - w)) for w in want))
    assert errs[1] < errs[0] / 3.5


# ---- the largest stable period ---------------------------------------------------------------


@pytest.mark.parametrize("delay", [0, 1])
def test_limit_matches_jury_on_decoupled_modes(plant, controllers, delay):
    """Kp, Kd multiples of I: the loop splits into the modes of M; the smallest eigenvalue of M
    sets the limit, which Jury's test on the scalar polynomial gives independently."""
    p = controllers["proposed"]
    grid = np.array([0.0, 0.4, 1.5, math.pi])
    lim = dg.largest_stable_period(plant.frictionless(), p, delay, grid)
    kp, kd = 5505.0, 1100.0
    want = [_jury_boundary(_min_inertia(plant, q2), kp, kd, delay) for q2 in grid]
    np.testing.assert_allclose(lim.periods, want, rtol=3e-5)
    assert lim.q2 == 0.0  # the stretched arm has the smallest inertia eigenvalue
    # hand rule of the module docstring: T kd / m = 2 (no delay), = 1 (delay), within 1 %
    m = _min_inertia(plant, 0.0)
    assert lim.period == pytest.approx((2.0 if delay == 0 else 1.0) * m / kd, rel=1e-2)


@pytest.fixture(scope="module")
def limits(plant, controllers):
    """(name, delay) -> StabilityLimit of the four compared laws (gains of data/gains.toml)."""
    got = dg.stability_limits(plant, {n: controllers[n] for n in ("proposed", "ctc", "smc",
                                                                  "pdsmc")})
    return {(x.controller, x.delay): x for x in got}


def test_limit_brackets_the_radius(plant, controllers, limits):
    """Just below the limit the python-control loop is stable, just above it is not."""
    assert len(limits) == 8
    for (name, delay), lim in limits.items():
        assert dg.spectral_radius(plant, controllers[name], lim.q2, lim.period * 0.999,
                                  delay) < 1.0
        assert dg.spectral_radius(plant, controllers[name], lim.q2, lim.period * 1.001,
                                  delay) > 1.0
        assert lim.period == pytest.approx(lim.periods.min())
        assert lim.rate == pytest.approx(1.0 / lim.period)


@pytest.mark.parametrize("delay", [0, 1])
def test_limit_with_strong_friction(plant, controllers, delay):
    """The batched closed-form ZOH inside the search agrees with c2d also when V matters."""
    arm = dataclasses.replace(plant, v1=2.0, v2=3.0)
    for name in ("proposed", "smc"):
        lim = dg.largest_stable_period(arm, controllers[name], delay, [0.0, 1.0, 2.5])
        for q2, T in zip(lim.q2_grid, lim.periods, strict=True):
            assert dg.spectral_radius(arm, controllers[name], q2, T * 0.9999, delay) < 1.0
            assert dg.spectral_radius(arm, controllers[name], q2, T * 1.0001, delay) > 1.0


def test_delay_lowers_the_limit(limits):
    for name in ("proposed", "ctc", "smc", "pdsmc"):
        assert limits[name, 1].period < limits[name, 0].period


def test_proposed_law_at_1khz(limits):
    """The paper's gains: 1 kHz is enough without delay, not with a one-sample delay."""
    assert limits["proposed", 0].period > 1e-3 > limits["proposed", 1].period


def test_unstable_continuous_loop_is_refused(plant):
    with pytest.raises(InfeasibleError, match="not asymptotically stable"):
        dg.largest_stable_period(plant, ZeroController())


# ---- redesign --------------------------------------------------------------------------------


def test_redesign_rule(plant, controllers):
    """The thinnest layer that keeps the 6 dB margin at 1 kHz with the delay, and no thinner."""
    p = controllers["proposed"]
    r = dg.redesign_boundary_layer(plant, p, 1e-3, delay=1, gain_margin=2.0)
    assert (r.kp, r.h, r.c) == (p.kp, p.h, p.c) and r.phi > p.phi
    doubled = dataclasses.replace(p, phi=r.phi / 2.0)  # the same linear gains times 2
    assert dg.largest_stable_period(plant, doubled, 1).period > 1e-3
    thinner = dataclasses.replace(p, phi=r.phi / 2.0 * 0.999)
    assert dg.largest_stable_period(plant, thinner, 1).period < 1e-3
    # margin 1: the boundary; by the hand rule h / phi = m_min / T (within 1 %)
    b = dg.redesign_boundary_layer(plant, p, 1e-3, delay=1, gain_margin=1.0)
    assert b.phi == pytest.approx(p.h[0] * 1e-3 / _min_inertia(plant, 0.0), rel=1e-2)
    assert b.phi == pytest.approx(r.phi / 2.0, rel=1e-4)


def test_redesign_keeps_a_compliant_law(plant, controllers):
    p = dataclasses.replace(controllers["proposed"], phi=1.0)
    assert dg.redesign_boundary_layer(plant, p, 1e-3) is p


# ---- limit cycles ----------------------------------------------------------------------------


def test_describing_function():
    assert dg.saturation_describing_function(0.5) == 1.0
    assert dg.saturation_describing_function(1.0) == pytest.approx(1.0)
    a = np.array([2.0, 10.0, 1e3])
    n = dg.saturation_describing_function(a)
    assert np.all(np.diff(n) < 0)
    assert n[-1] == pytest.approx(4 / (math.pi * 1e3), rel=1e-6)
    # a = 2: (2/pi)(pi/6 + (1/2) sqrt(3)/2) = 0.609
    assert n[0] == pytest.approx(2 / math.pi * (math.pi / 6 + math.sqrt(3) / 4), rel=1e-12)


def test_limit_cycle_frequency_rule(plant, controllers):
    """Delay: the critical poles of z^2 - z + a sit at 60 degrees (f_s / 6); no delay: at z = -1."""
    p = controllers["proposed"]
    d1 = dg.limit_cycle_prediction(plant, p, 0.4, 1e-3, 1)
    assert 0 < d1["kappa"] < 1
    assert d1["frequency"] == pytest.approx(1000 / 6, rel=0.03)
    assert d1["s_amplitude"] > p.phi
    assert dg.saturation_describing_function(d1["s_amplitude"] / p.phi) == \
        pytest.approx(d1["kappa"], rel=1e-4)
    d0 = dg.limit_cycle_prediction(plant, p, 0.4, 1 / 600, 0)
    assert d0["frequency"] == pytest.approx(300.0, rel=1e-6)
    stable = dg.limit_cycle_prediction(plant, p, 0.4, 1e-3, 0)
    assert stable["kappa"] > 1 and math.isnan(stable["s_amplitude"])


def test_oscillation_recovers_a_sine():
    t = np.arange(0, 1.0, 1e-4)
    y = 0.3 * np.sin(2 * np.pi * 166.0 * t + 0.4) + 0.05 * t + 1.0
    o = dg.oscillation(t, y, 0.2)
    assert o["amplitude"] == pytest.approx(0.3, rel=1e-2)  # the straight-line fit of a partial period
    assert o["frequency"] == pytest.approx(166.0, abs=0.5)
    assert o["frequency_crossings"] == pytest.approx(166.0, rel=1e-2)


def test_velocity_quantum():
    assert dg.velocity_quantum(2**16, 1e-3) == pytest.approx(2 * math.pi / 65.536)


# ---- bad input ---------------------------------------------------------------------------------


@pytest.mark.parametrize("kwargs, exc, facts", [
    ({"period": 0.0}, InputError, ("period", "> 0", "0.0")),
    ({"period": -1e-3}, InputError, ("period", "> 0", "-0.001")),
    ({"period": math.nan}, InputError, ("period", "finite", "nan")),
    ({"period": True}, InputTypeError, ("period", "a number", "True")),
    ({"period": "1ms"}, InputTypeError, ("period", "a number", "'1ms'")),
    ({"delay": 2}, InputError, ("delay", "0 or 1", "2")),
    ({"delay": True}, InputTypeError, ("delay", "0 or 1", "True")),
    ({"delay": 1.0}, InputTypeError, ("delay", "0 or 1", "1.0")),
    ({"q2": math.inf}, InputError, ("q2", "finite", "inf")),
    ({"q2": "x"}, InputTypeError, ("q2", "finite angle", "'x'")),
    ({"plant": "arm"}, InputTypeError, ("plant", "Plant", "str")),
    ({"controller": 3}, InputTypeError, ("controller", "Controller", "int")),
], ids=lambda x: str(x))
def test_bad_input(plant, controllers, kwargs, exc, facts):
    args = {"plant": plant, "controller": controllers["proposed"], "q2": 0.4, "period": 1e-3,
            "delay": 0} | kwargs
    with pytest.raises(exc, match=mentions(*facts)):
        dg.discrete_closed_loop(**args)


def test_bad_input_elsewhere(plant, controllers):
    p = controllers["proposed"]
    with pytest.raises(InputError, match=mentions("q2_grid", "non-empty", "[]")):
        dg.largest_stable_period(plant, p, 0, [])
    with pytest.raises(InputError, match=mentions("q2_grid", "finite", "[0.0, nan]")):
        dg.largest_stable_period(plant, p, 0, [0.0, math.nan])
    with pytest.raises(InputError, match=mentions("gain_margin", ">= 1", "0.5")):
        dg.redesign_boundary_layer(plant, p, 1e-3, gain_margin=0.5)
    with pytest.raises(InputTypeError, match=mentions("controller", "ProposedController",
                                                      "SlidingModeController")):
        dg.redesign_boundary_layer(plant, controllers["smc"], 1e-3)
    with pytest.raises(InputTypeError, match=mentions("controller", "ProposedController",
                                                      "ComputedTorqueController")):
        dg.limit_cycle_prediction(plant, controllers["ctc"], 0.4, 1e-3)
    with pytest.raises(InputError, match=mentions("amplitude", "positive", "[1.0, 0.0]")):
        dg.saturation_describing_function([1.0, 0.0])
    with pytest.raises(InputError, match=mentions("counts", "positive integer", "0")):
        dg.velocity_quantum(0, 1e-3)
    with pytest.raises(InputTypeError, match=mentions("counts", "positive integer", "2.5")):
        dg.velocity_quantum(2.5, 1e-3)
    t = np.arange(100) * 1e-3
    with pytest.raises(InputError, match="uniformly"):
        dg.oscillation(t ** 2, t)
    with pytest.raises(InputError, match="equal length"):
        dg.oscillation(t, t[:-1])
    with pytest.raises(InputError, match="fewer than 8"):
        dg.oscillation(t, t, t_from=0.098)


# ---- the nonlinear sampled-data simulator (kernel's simulate) --------------------------------


def _numpy_sampled(plant, law, scenario, duration, substeps):
    """An independent per-sample loop of the posted semantics: ZOH, delay, quantiser, difference,
    torque limit, RK4 substeps. Returns the sample times, true states and applied torques."""
    ref = scenario.reference
    Ts = scenario.control_period
    dt = Ts / substeps
    x = np.array([*scenario.q0, *scenario.dq0], float)
    lim = np.asarray(scenario.torque_limit, float)
    n = int(round(duration / Ts))
    q_prev = None
    pending = np.zeros(2)
    ts, xs, taus = [], [], []

    def f(x, tau):
        return np.r_[x[2:], plant.forward_dynamics(x[:2], x[2:], tau)]

    for k in range(n):
        t = k * Ts
        qd, dqd, ddqd = (a.reshape(2) for a in ref(np.array([t])))
        q, v = x[:2].copy(), x[2:].copy()
        if scenario.encoder_counts:
            d = 2 * np.pi / scenario.encoder_counts
            q = d * np.floor(q / d + 0.5)
        if scenario.velocity_estimate == "difference":
            v = np.zeros(2) if q_prev is None else (q - q_prev) / Ts
            q_prev = q
        cmd = law.torque(t, q, v, qd, dqd, ddqd)
        if scenario.control_delay:
            tau, pending = pending, cmd
        else:
            tau = cmd
        tau = np.clip(tau, -lim, lim)
        ts.append(t)
        xs.append(x.copy())
        taus.append(tau)
        for _ in range(substeps):
            k1 = f(x, tau)
            k2 = f(x + dt / 2 * k1, tau)
            k3 = f(x + dt / 2 * k2, tau)
            k4 = f(x + dt * k3, tau)
            x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return np.array(ts), np.array(xs), np.array(taus)


@pytest.mark.parametrize("changes", [
    {"control_delay": 0},
    {"control_delay": 1},
    {"control_delay": 1, "torque_limit": (13.0, 11.0)},
    {"control_delay": 1, "encoder_counts": 4096, "velocity_estimate": "difference"},
])
def test_simulator_matches_a_numpy_sampled_loop(plant, controllers, scenarios, changes):
    """kernel's sampled-data simulate() against the independent loop above, sample by sample."""
    from ptsmc.simulation.rows import Row
    from ptsmc.simulation.simulate import simulate

    sc = dataclasses.replace(scenarios["nominal"], control_period=1e-3, **changes)
    law = controllers["proposed"]
    res = simulate(Row(plant, law, sc), duration=0.2, dt=2.5e-4, check_step=False)
    t, x, tau = _numpy_sampled(plant, law, sc, 0.2, 4)
    np.testing.assert_allclose(res.t[::4][:t.size], t, atol=1e-12)
    np.testing.assert_allclose(res.x[0, ::4][:t.size], x, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res.tau[0, ::4][:t.size], tau, rtol=0, atol=1e-7)


def test_sampled_loop_converges_to_the_continuous_one(plant, controllers, scenarios):
    """Far above the bandwidth the ZOH loop tends to the continuous loop, first order in T."""
    from ptsmc.simulation.rows import Row
    from ptsmc.simulation.simulate import simulate

    law = controllers["ctc"]
    base = scenarios["nominal"]
    dt = 2.5e-5
    rows = [Row(plant, law, base)] + [Row(plant, law, dataclasses.replace(
        base, control_period=k * dt)) for k in (4, 8, 16)]
    res = simulate(rows, duration=1.0, dt=dt, check_step=False)
    err = [np.max(np.abs(res.q[i] - res.q[0])) for i in (1, 2, 3)]
    assert err[0] < 1e-5
    for a, b in zip(err, err[1:], strict=False):
        assert 1.7 < b / a < 2.3  # doubling T doubles the deviation


def _s_amplitude(plant, law, scenario, rate, delay, substeps=4, duration=1.5):
    _, osc = dg.limit_cycle_run(plant, law, scenario, 1.0 / rate, delay, substeps=substeps,
                                duration=duration, t_from=0.75)
    return max(o["amplitude"] for o in osc["s"])


@pytest.mark.parametrize("delay", [0, 1])
def test_linear_boundary_agrees_with_simulation(plant, controllers, scenarios, delay):
    """Tolerance 3 %: 3 % above the linear limit over the q2 the reference visits (qd2 in
    [0.2, 0.4] rad) the simulated s settles inside phi / 10; 3 % below the limit at the most
    favourable visited angle it keeps oscillating outside phi / 2 (a limit cycle)."""
    law = controllers["proposed"]
    visited = np.linspace(0.2, 0.4, 5)
    lim = dg.largest_stable_period(plant, law, delay, visited)
    hi_rate = 1.03 / lim.period
    lo_rate = 0.97 / lim.periods.max()
    quiet = _s_amplitude(plant, law, scenarios["nominal"], hi_rate, delay)
    loud = _s_amplitude(plant, law, scenarios["nominal"], lo_rate, delay)
    assert quiet < law.phi / 10
    assert loud > law.phi / 2


def test_limit_cycle_matches_the_prediction(plant, controllers, scenarios):
    """1 kHz with the delay: the simulated limit cycle sits at f_s / 6 (the nearest whole number
    of samples per period to the predicted frequency) and its amplitude in s is within 15 % of
    the describing function's (the agreement measured: the simulated amplitude lies 14 % below
    the prediction; the describing function keeps only the fundamental of a bang-bang torque)."""
    law = controllers["proposed"]
    _, osc = dg.limit_cycle_run(plant, law, scenarios["nominal"], 1e-3, 1, duration=2.0)
    pred = dg.limit_cycle_prediction(plant, law, 0.3, 1e-3, 1)
    j = int(np.argmax([o["amplitude"] for o in osc["s"]]))
    assert osc["s"][j]["frequency"] == pytest.approx(1000 / 6, rel=0.01)
    assert osc["s"][j]["frequency_crossings"] == pytest.approx(1000 / 6, rel=0.01)
    assert pred["frequency"] == pytest.approx(1000 / 6, rel=0.03)
    assert osc["s"][j]["amplitude"] == pytest.approx(pred["s_amplitude"], rel=0.15)
    assert osc["s"][j]["amplitude"] < pred["s_amplitude"]
    assert osc["tau"][j]["amplitude"] == pytest.approx(law.h[j], rel=0.05)  # bang-bang at +-h


# ---- the claims ledger's row -------------------------------------------------------------------


def _empty_run():
    from ptsmc.audit.ledger import Evidence, RunView

    return Evidence(RunView((), {}, np.zeros(0), np.zeros((0, 0, 2)), 1.0, 1e-3, 0,
                            np.zeros(0, bool)))


def test_ledger_row(plant, controllers, scenarios):
    """The extension finding on the [digital] controller: refuted for Remark 3 (the delay),
    supported for a wide layer; its rate and delay are the scenario's, nowhere else."""
    from ptsmc.audit.claims import paper_registry
    from ptsmc.audit.ledger import build_ledger, format_ledger

    assert paper_registry()["remark3_1khz"] is claims_digital.LEDGER_CLAIM
    assert claims_digital.LEDGER_CLAIM.kind == "extension"
    reg = {"remark3_1khz": claims_digital.LEDGER_CLAIM}
    law, sc = controllers["proposed"], scenarios["digital"]
    ex = claims_digital.ledger_extras(plant, law, sc)
    d = ex[claims_digital.LEDGER_KEY]
    assert d["rate"] == 1.0 / sc.control_period and d["delay"] == sc.control_delay
    from ptsmc.figures.digital import data_rate
    assert data_rate() == d["rate"]                 # notebook 08's marked rate: the same source
    assert d["radius"][0] < 1.0 < d["radius"][1]
    assert d["lowest_rate"][0] < d["rate"] < d["lowest_rate"][1]
    # the radius without delay is the slow sliding pole e^(-c T), present at any rate (hand);
    # the fast pole of the sampled PD is about 1 - T kd / m_min (frictionless ZOH, first order)
    assert d["radius"][0] == pytest.approx(d["slow_pole"], rel=1e-12)
    assert d["slow_pole"] == pytest.approx(math.exp(-law.c[0] * sc.control_period), rel=1e-4)
    m_min = _min_inertia(plant, 0.0)
    assert d["fast_pole"] == pytest.approx(abs(1 - sc.control_period * law.h[0] / law.phi / m_min),
                                           rel=0.05)
    [row] = build_ledger([_empty_run()], registry=reg, extras=ex)
    assert row.verdict == "refuted" and row.kind == "extension"
    text = " ".join(format_ledger([row]).split())
    assert "1-sample delay" in text and "about e^(-c T) = 0.995" in text
    assert "summary of the extension" in text
    wide = dataclasses.replace(law, phi=0.2)
    [row] = build_ledger([_empty_run()], registry=reg,
                         extras=claims_digital.ledger_extras(plant, wide, sc))
    assert row.verdict == "supported"
    [row] = build_ledger([_empty_run()], registry=reg)
    assert row.verdict == "not checked"
    with pytest.raises(InputError, match="scenario 'nominal' must be sampled"):
        claims_digital.ledger_extras(plant, law, scenarios["nominal"])


def _digital_table(key, value):
    """scenarios.toml with one key of [digital] set (a TOML literal) or deleted (None)."""
    return data_file_with("scenarios.toml", "digital", key, value)


@pytest.mark.parametrize("key, value, match", [
    ("mass_scale", None, r"\[digital\]: missing key\(s\) mass_scale \(every scenario states them"),
    ("description", None, r"\[digital\]: missing key\(s\) description"),
    # without its own control_period the table takes [defaults]' 0 (continuous): its delay and
    # encoder then have no sampled controller
    ("control_period", None, r"\[digital\]: control_delay = 1, encoder_counts = 65536, "
                             r"velocity_estimate = 'difference' needs a sampled controller "
                             r"\(control_period > 0\)"),
    ("control_period", "0.0", r"\[digital\]: control_delay = 1, encoder_counts = 65536.* needs a "
                              r"sampled controller"),
    ("control_period", "3e-3x", r"scenarios.toml: invalid TOML"),
    ("control_period", "2.0", r"\[digital\]: control_period = 2 s is outside the plausible range "
                              r"\[0, 1\] s"),
    ("control_delay", "2", r"\[digital\]: control_delay \[samples\] must be one of 0, 1, got 2"),
    ("encoder_counts", "-1", r"\[digital\]: encoder_counts must be an integer >= 0 .*got -1"),
    ("encoder_counts", "65536.0", r"\[digital\]: encoder_counts must be an integer >= 0"),
    ("torque_limit", "[13.0]", r"\[digital\]: torque_limit must be a number or a pair"),
    ("torque_limit", "[0.0, 11.0]", r"\[digital\]: torque_limit must be > 0 per joint"),
    ("velocity_estimate", '"kalman"', r"\[digital\]: velocity_estimate must be one of true, "
                                      r"difference, got 'kalman'"),
    ("velocity_cutoff", "0.0", r"\[digital\]: velocity_cutoff must be a number > 0"),
], ids=lambda x: str(x))
def test_a_bad_digital_table_is_a_data_error_naming_it(tmp_path, key, value, match):
    """The [digital] scenario is validated like every scenario of scenarios.toml."""
    from ptsmc.errors import DataError
    from ptsmc.problem.dataset import load_scenarios

    f = tmp_path / "scenarios.toml"
    f.write_text(_digital_table(key, value))
    with pytest.raises(DataError, match=match):
        load_scenarios(f)


def test_an_unknown_key_in_the_digital_table_is_refused(tmp_path):
    from ptsmc.errors import DataError
    from ptsmc.problem.dataset import load_scenarios

    f = tmp_path / "scenarios.toml"
    f.write_text((packaged_data_folder() / "scenarios.toml").read_text() + "sample_rate = 1000\n")
    with pytest.raises(DataError, match=r"\[digital\]: unknown key.*sample_rate"):
        load_scenarios(f)


def test_the_digital_scenario_is_the_nominal_task_on_hardware(dataset):
    """[digital] differs from [nominal] in its hardware keys only (and its name, description)."""
    nom, dig = dataset.scenarios["nominal"], dataset.scenarios["digital"]
    hardware = {"control_period", "control_delay", "torque_limit", "encoder_counts",
                "velocity_estimate", "velocity_cutoff"}
    differ = {f.name for f in dataclasses.fields(nom) if getattr(nom, f.name) != getattr(dig, f.name)}
    assert differ == {"name", "description"} | hardware - {"velocity_cutoff"}
    assert "digital" not in dataset.paper_scenarios


def test_torque_limits_follow_their_stated_rule(dataset):
    """The torque limits of scenarios.toml [digital]: at least twice what the paper's task needs
    (eq. 67 on the Table 2 arm, plus scenario 3's disturbance), below the proposed law's h (so
    they act)."""
    sc = dataset.scenarios["digital"]
    plant, ref = dataset.plant, sc.reference
    t = np.linspace(0.0, 2 * np.pi / ref.w, 4001)
    qd, dqd, ddqd = ref(t)
    need = np.abs(np.einsum("nij,nj->ni", plant.mass_matrix(qd), ddqd) + plant.coriolis(qd, dqd)
                  + plant.friction(dqd)).max(axis=0)
    d = dataset.scenarios["disturbance"].disturbance_amplitude
    lim = np.asarray(sc.torque_limit)
    assert np.all(lim >= 2 * (need + d))
    assert np.all(lim - 2 * (need + d) < 1.0)  # "rounded up to 1 N m"
    assert np.all(lim < np.asarray(dataset.controllers["proposed"].h))
    assert sc.control_period == 1e-3 and sc.control_delay == 1
    assert sc.encoder_counts == 2**16 and sc.velocity_estimate == "difference"


def test_every_study_names_a_wrong_argument(plant, controllers, scenarios):
    p = controllers["proposed"]
    with pytest.raises(InputError, match=mentions("periods", "positive finite", "[0.001, -1.0]")):
        dg.spectral_radii(plant, p, [1e-3, -1.0])
    with pytest.raises(InputError, match=mentions("t and y", "finite")):
        dg.oscillation(np.arange(10) * 1e-3, np.r_[np.zeros(9), np.nan])
    for bad in ("5", ["1e-3", "2e-3"], True, [True, False]):   # strings and bools are not numbers
        with pytest.raises(InputTypeError, match=mentions("periods", "numbers", repr(bad))):
            dg.spectral_radii(plant, p, bad)
        with pytest.raises(InputTypeError, match=mentions("amplitude", "numbers", repr(bad))):
            dg.saturation_describing_function(bad)
    t = np.arange(10) * 1e-3
    for bad in (t.astype(str), [True] * 10, None):
        with pytest.raises(InputTypeError, match=mentions("t", "numbers")):
            dg.oscillation(bad, t)
        with pytest.raises(InputTypeError, match=mentions("y", "numbers")):
            dg.oscillation(t, bad)
    with pytest.raises(InputTypeError, match=mentions("scenario", "Scenario", "str")):
        dg.sampled("nominal", 1e-3)
    with pytest.raises(InputError, match=mentions("unknown Scenario field", "sample_rate")):
        dg.sampled(scenarios["nominal"], 1e-3, sample_rate=5)
    with pytest.raises(InputError, match=mentions("multiples", "integers >= 1", "0")):
        dg.rate_sweep(plant, p, scenarios["nominal"], [1, 0], 1e-3)
    with pytest.raises(InputError, match=mentions("multiples", "empty")):
        dg.rate_sweep(plant, p, scenarios["nominal"], [], 1e-3)
    with pytest.raises(InputTypeError, match=mentions("sweep", "RateSweep", "dict")):
        dg.simulated_limit({})
    with pytest.raises(InputError, match=mentions("substeps", "integer >= 1", "0")):
        dg.limit_cycle_run(plant, p, scenarios["nominal"], 1e-3, 1, substeps=0)
    with pytest.raises(InputError, match=mentions("substeps", "integer >= 1", "0")):
        dg.compare_designs(plant, {"paper": p}, scenarios, 1e-3, substeps=0)
    with pytest.raises(InputTypeError, match=mentions("laws['ctc']", "ProposedController",
                                                      "ComputedTorqueController")):
        dg.compare_designs(plant, {"ctc": controllers["ctc"]}, scenarios, 1e-3)
    with pytest.raises(InputTypeError, match=mentions("variants['x']", "Scenario", "int")):
        dg.hardware_study(plant, {"paper": p}, {"x": 3}, 1e-4)
    with pytest.raises(InputError, match=mentions("sliding_only", "ProposedController")):
        dg.critical_gain_scale(plant, controllers["ctc"], 0.4, 1e-3, sliding_only=True)
