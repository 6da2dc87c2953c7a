"""The sampled-data controller, computation delay, torque limits and encoders of the simulator.

Semantics (ptsmc.problem.scenario) checked against hand computations and against an independent
numpy/scipy implementation (``simulate_reference``: solve_ivp sample by sample). Measured here:

* ZOH convergence, 1 s, dt = 1e-4 s: max |q_sampled - q_continuous| for T_s = 0.4, 0.2, 0.1 ms is
  1.28e-5, 6.4e-6, 3.2e-6 rad (CTC) and 8.5e-6, 4.2e-6, 2.1e-6 rad (proposed law): first order;
* kernel (RK4, dt = 1e-4 s) against simulate_reference (rtol 1e-11), frictionless arm, 1 kHz, delay,
  2^12 counts, differenced and filtered velocity, torque limits, noise, 0.3 s: see the test.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from helpers import mentions, pdsmc_with, proposed_with

from ptsmc.errors import InputError
from ptsmc.simulation.rows import Row
from ptsmc.simulation.simulate import simulate, simulate_reference


def _sc(scenarios, **kw):
    return dataclasses.replace(scenarios["nominal"], **kw)


@pytest.mark.parametrize("law", ["ctc", "proposed"])
def test_sampling_far_above_the_bandwidth_converges_to_the_continuous_loop(plant, controllers,
                                                                          scenarios, law):
    base = simulate(Row(plant, controllers[law], scenarios["nominal"]), dt=1e-4, duration=1.0)
    err = []
    for Ts in (4e-4, 2e-4, 1e-4):
        r = simulate(Row(plant, controllers[law], _sc(scenarios, control_period=Ts)), dt=1e-4,
                     duration=1.0)
        err.append(np.abs(r.q[0] - base.q[0]).max())
    ratios = np.array(err[:-1]) / np.array(err[1:])
    np.testing.assert_allclose(ratios, 2.0, rtol=0.05)      # ZOH: first order in T_s
    assert err[-1] < 5e-6                                   # rad, measured 2.1e-6 / 3.2e-6


@pytest.mark.parametrize("law", ["proposed", "ctc", "smc", "pdsmc"])
def test_kernel_matches_the_independent_sample_by_sample_reference(plant, controllers, scenarios,
                                                                   law):
    # every digital feature at once; frictionless so the arm's ODE is smooth between samples
    # (RK4 steps over a Coulomb switch with an O(dt) error, solve_ivp does not)
    arm = plant.frictionless()
    sc = _sc(scenarios, control_period=1e-3, control_delay=1, encoder_counts=2**12,
             velocity_estimate="difference", velocity_cutoff=200.0, torque_limit=(60.0, 20.0),
             noise_amplitude=1e-3)
    row = Row(arm, controllers[law], sc)
    ref = simulate_reference(row, duration=0.3, rtol=1e-11, atol=1e-13)
    k = simulate(row, dt=1e-4, duration=0.3, check_step=False)
    assert ref.t.size == 301 and np.allclose(k.t[::10], ref.t)
    np.testing.assert_allclose(k.x[0, ::10], ref.y.T, rtol=0, atol=1e-6)
    np.testing.assert_allclose(k.tau[0, ::10], ref.tau, rtol=0, atol=1e-4)


def test_zoh_holds_the_torque_between_samples(plant, controllers, scenarios):
    r = simulate(Row(plant, controllers["proposed"], _sc(scenarios, control_period=1e-3)),
                 dt=2.5e-4, duration=0.5)
    tau = r.tau[0].reshape(-1)[:-2].reshape(-1, 4, 2)   # 4 substeps per sample
    assert np.all(tau == tau[:, :1])                      # constant within each sample period
    assert np.count_nonzero(np.diff(tau[:, 0, 0])) > 400  # and it changes from sample to sample


def test_quantisation_and_differencing_by_hand(plant, scenarios):
    # a P law tau = kp (qd - q_m) exposes the measured position; PD with kd only (kp = k = 0)
    # exposes the velocity estimate: tau = kd (qd' - v)
    counts, Ts, kp, kd = 512, 1e-3, 100.0, 10.0
    D = 2 * math.pi / counts
    sc = _sc(scenarios, control_period=Ts, encoder_counts=counts, velocity_estimate="difference")
    rp = simulate(Row(plant, proposed_with(kp=(kp, kp), h=(0.0, 0.0)), sc), dt=1e-3, duration=0.5)
    q, tau = rp.q[0], rp.tau[0]
    qm = rp.qd - tau / kp
    np.testing.assert_allclose(qm, D * np.floor(q / D + 0.5), rtol=0, atol=1e-12)
    assert np.all(np.abs(qm - q) <= D / 2 + 1e-15)
    assert len(np.unique(np.round(qm[:, 0] / D, 6))) >= 3         # the arm moved over counts
    np.testing.assert_allclose(qm / D, np.round(qm / D), atol=1e-6)  # whole counts
    pd = pdsmc_with(kp=(0.0, 0.0), kd=(kd, kd), k=(0.0, 0.0), c=(1.0, 1.0))
    rv = simulate(Row(plant, pd, sc), dt=1e-3, duration=0.5)
    q = rv.q[0]
    v = rv.dqd - rv.tau[0] / kd
    qm = D * np.floor(q / D + 0.5)
    expected = np.vstack([np.zeros((1, 2)), np.diff(qm, axis=0) / Ts])   # v_0 = 0
    np.testing.assert_allclose(v, expected, rtol=0, atol=1e-9)
    # the first-order filter: v_f,k = v_f,k-1 + a (v_k - v_f,k-1), v_f,-1 = 0
    scf = dataclasses.replace(sc, velocity_cutoff=50.0)
    rf = simulate(Row(plant, pd, scf), dt=1e-3, duration=0.5)
    qm = D * np.floor(rf.q[0] / D + 0.5)
    raw = np.vstack([np.zeros((1, 2)), np.diff(qm, axis=0) / Ts])
    a = 1.0 - math.exp(-2 * math.pi * 50.0 * Ts)
    vf = np.zeros_like(raw)
    prev = np.zeros(2)
    for k_ in range(raw.shape[0]):
        prev = prev + a * (raw[k_] - prev)
        vf[k_] = prev
    np.testing.assert_allclose(rf.dqd - rf.tau[0] / kd, vf, rtol=0, atol=1e-9)


def test_one_sample_delay_applies_the_previous_command(plant, scenarios):
    kp, Ts = 100.0, 1e-3
    sc = _sc(scenarios, control_period=Ts, control_delay=1)
    r = simulate(Row(plant, proposed_with(kp=(kp, kp), h=(0.0, 0.0)), sc), dt=5e-4, duration=0.5)
    tau = r.tau[0][::2]                 # at the samples t_k
    q = r.q[0][::2]
    qd = r.qd[::2]
    np.testing.assert_array_equal(tau[0], 0.0)                      # nothing computed yet
    np.testing.assert_allclose(tau[1:], kp * (qd[:-1] - q[:-1]), rtol=1e-13, atol=1e-13)
    np.testing.assert_array_equal(r.tau[0][1], 0.0)                 # held over [0, T_s)


def test_torque_limits_clip_the_applied_torque(plant, controllers, scenarios):
    free = simulate(Row(plant, controllers["proposed"], scenarios["nominal"]), duration=1.0)
    lim = (30.0, 5.0)
    sat = simulate(Row(plant, controllers["proposed"], _sc(scenarios, torque_limit=lim)),
                   duration=1.0)
    peak = np.abs(sat.tau[0]).max(axis=0)
    assert np.all(peak <= lim) and peak[0] == lim[0]                # joint 1 saturates
    assert np.all(np.abs(free.tau[0]).max(axis=0) > lim)            # the free law asks more
    np.testing.assert_array_equal(sat.metric("peak_tau")[0], peak)
    # the applied torque is clip(law torque at the true state), row by row
    law = controllers["proposed"].torque(0.0, sat.q[0], sat.dq[0], sat.qd, sat.dqd, sat.ddqd)
    np.testing.assert_allclose(sat.tau[0], np.clip(law, -np.array(lim), np.array(lim)),
                               rtol=1e-12, atol=1e-12)


def test_mixed_batches_are_bit_identical_to_rows_run_alone(plant, controllers, scenarios):
    digital = _sc(scenarios, control_period=2e-3, control_delay=1, encoder_counts=4096,
                  velocity_estimate="difference", torque_limit=(80.0, 30.0))
    rows = [Row(plant, controllers[n], s, noise_stream=j) for j, n in
            enumerate(("proposed", "ctc", "smc", "pdsmc")) for s in (digital, scenarios["noise"],
                                                                       scenarios["nominal"])]
    batch = simulate(rows, duration=0.5, seed=3, workers=1)
    for workers in (1, 2):
        again = simulate(rows[::-1], duration=0.5, seed=3, workers=workers)
        np.testing.assert_array_equal(again.x[::-1], batch.x)
        np.testing.assert_array_equal(again.metrics[::-1], batch.metrics)
    for i in (0, 5, 10):
        alone = simulate(rows[i], duration=0.5, seed=3)
        np.testing.assert_array_equal(alone.x[0], batch.x[i])
        np.testing.assert_array_equal(alone.metrics[0], batch.metrics[i])


def test_rows_of_different_sample_periods_share_a_block_and_match_their_rows_run_alone(
        plant, controllers, scenarios):
    """A block may mix sample periods (kernel K_NSUB = -1, each lane its own I_NSUB): each lane
    then samples at its own steps, bit for bit as in a block of its period alone."""
    from ptsmc.simulation._engine import kernel
    from ptsmc.simulation._engine.pack import pack_rows

    periods = (1, 2, 3, 5, 8)
    rows = [Row(plant, controllers[n], _sc(scenarios, control_period=k * 1e-3, control_delay=d,
                                           encoder_counts=4096, velocity_estimate="difference"))
            for n in ("proposed", "ctc") for k in periods for d in (0, 1)]
    K = pack_rows(rows, 0, 0.3, 1e-3, None, None, rows[0].scenario.reference)[0]
    assert K.shape[0] == 2 and list(K[:, kernel.K_NSUB]) == [-1, -1]  # one block per law
    batch = simulate(rows, duration=0.3, workers=1)
    for i in range(len(rows)):
        alone = simulate(rows[i], duration=0.3)
        np.testing.assert_array_equal(alone.x[0], batch.x[i])
        np.testing.assert_array_equal(alone.tau[0], batch.tau[i])
        np.testing.assert_array_equal(alone.metrics[0], batch.metrics[i])
    # the periods really differ: the held torque changes at each row's own sample steps only
    for i, row in enumerate(rows):
        k = round(row.scenario.control_period / 1e-3)
        steps = np.flatnonzero(np.diff(batch.tau[i, :, 0]) != 0.0) + 1
        assert steps.size > 10 and np.all(steps % k == 0), (i, k)

def test_control_period_must_be_a_multiple_of_the_step(plant, controllers, scenarios):
    row = Row(plant, controllers["proposed"], _sc(scenarios, control_period=1.5e-3))
    with pytest.raises(InputError, match=mentions("row 0", "control_period = 0.0015 s",
                                                  "whole multiple", "dt = 0.001 s")):
        simulate(row)
    assert simulate(row, dt=5e-4, duration=0.03).t.size == 61
