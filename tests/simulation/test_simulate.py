"""ptsmc.simulate: the compiled batch RK4 — accuracy, the step-size study, batching, failures.

Measured on this machine (numbers the tolerances below hold with margin):

* free frictionless arm, max kinetic-energy drift over 5 s: dt = 0.04 / 0.02 / 0.01 / 0.005 s
  -> 1.2e-7, 7.2e-9, 4.4e-10, 2.7e-11 J, drift ratios 16.6, 16.3, 16.2 (O(dt^4): 16);
* RK4 observed order (free arm, errors vs dt = 1e-4): 4.28, 4.16, 4.10;
* step study, proposed law, nominal, 5 s: dt = 1e-3 vs 2.5e-4 differ by at most 2.4e-7 rad in q
  and 3.4e-4 rad/s in q' (the latter in the first 0.05 s, the stiff reaching phase; 6.2e-5 rad/s
  after 0.1 s); the RK4 limit of this row is 1.776 ms;
* against ``simulate_reference`` (solve_ivp RK45, rtol 1e-8) over 0.6 s: 2.5e-7 rad in q,
  3.4e-4 rad/s in q' (again the first 0.05 s), 4.2e-7 rad/s after 0.1 s.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from helpers import PAPER, ctc_with, mentions, scenario_with

from ptsmc.audit.reproduce import paper_batch
from ptsmc.errors import DataError, InputError, InputTypeError, OutputError, SimulationError
from ptsmc.problem.controllers import ZeroController
from ptsmc.simulation.rows import Row, make_rows
from ptsmc.simulation.simulate import (
    CSV_COLUMNS,
    simulate,
    simulate_arms,
    simulate_named,
    simulate_reference,
    write_csv,
)
from ptsmc.simulation.steps import DEFAULT_DT, stable_step_limit

#: the proposed law with the Remark 3 gains of the packaged data
PROPOSED = PAPER.controllers["proposed"]


@pytest.fixture(scope="module")
def free_row(plant, scenarios):
    """The free, frictionless arm (tau = 0): a smooth ODE that conserves kinetic energy."""
    return Row(plant.frictionless(), ZeroController(), scenarios["nominal"])


@pytest.fixture(scope="module")
def batch_default(paper_result):
    """The 16-row reproduction batch (4 controllers x 4 scenarios) at DEFAULT_DT."""
    return paper_result


# ---- integrator accuracy ----------------------------------------------------------------


def test_energy_conserved_to_fourth_order(free_row):
    plant = free_row.plant
    drift = []
    for dt in (0.02, 0.01, 0.005):
        res = simulate(free_row, dt=dt, dq0=(1.0, -2.0))
        E = plant.kinetic_energy(res.q[0], res.dq[0])
        drift.append(np.abs(E - E[0]).max())
    ratios = np.array(drift[:-1]) / np.array(drift[1:])
    # O(dt^4): halving dt divides the drift by 2^4 = 16 (measured 16.3, 16.2)
    np.testing.assert_allclose(ratios, 16.0, rtol=0.1)
    assert drift[-1] < 1e-10   # measured 2.7e-11 J of E0 = 5.08 J


def test_energy_with_gravity_conserved_to_fourth_order(plant, scenarios):
    # vertical plane, frictionless, tau = 0: the double pendulum falls from q0 = (0.3, 0.4) rad and
    # swings through 3.6 rad; T + V is conserved up to the RK4 error, O(dt^4)
    arm = dataclasses.replace(plant.frictionless(), gravity=9.81)
    row = Row(arm, ZeroController(), scenarios["nominal"])
    drift = []
    for dt in (0.005, 0.0025, 0.00125):
        res = simulate(row, dt=dt, duration=2.0)
        E = arm.energy(res.q[0], res.dq[0])
        drift.append(np.abs(E - E[0]).max())
    assert np.ptp(res.q[0, :, 0]) > 3.0          # it really falls (potential energy exchanged)
    ratios = np.array(drift[:-1]) / np.array(drift[1:])
    np.testing.assert_allclose(ratios, 16.0, rtol=0.1)   # measured 16.7, 15.8
    assert drift[-1] < 1e-8                      # J, measured 2.6e-9 of E0 = 38.2 J


def test_ctc_with_the_gravity_model_linearises_the_vertical_arm(plant, scenarios):
    # exact model (gravity included): e'' + kv e' + kp e = 0, e(0) = 0, e'(0) = qd'(0) - 0 = (0.1, 0)
    # -> e1 = 0.1 t exp(-20 t) (double pole at -20), e2 = 0; without G^ the error settles near
    # M^-1 G / kp instead (measured 0.026 rad)
    arm = dataclasses.replace(plant, gravity=9.81)
    sc = scenarios["nominal"]
    exact = simulate(Row(arm, ctc_with(kp=(400.0, 400.0), kv=(40.0, 40.0), model=arm), sc))
    t = exact.t
    expected = np.stack([0.1 * t * np.exp(-20.0 * t), 0.0 * t], -1)
    np.testing.assert_allclose(exact.e[0], expected, rtol=0, atol=1e-10)   # measured 1.0e-11
    blind = simulate(Row(arm, ctc_with(kp=(400.0, 400.0), kv=(40.0, 40.0), model=plant), sc))
    assert np.abs(blind.e[0, t > 2.0]).max() > 0.02


def test_friction_dissipates_energy_monotonically(plant, scenarios):
    # dT/dt = -q'.F(q') = -(v q'^2 + p |q'|) < 0 while the arm moves (no gravity, tau = 0)
    res = simulate(Row(plant, ZeroController(), scenarios["nominal"]), duration=2.0,
                   dq0=(2.0, 3.0))
    q, dq = res.q[0], res.dq[0]
    # q2' changes sign twice (coupling): the Coulomb switch sgn(q2') is crossed, still monotone
    assert np.count_nonzero(np.diff(np.sign(dq[:, 1]))) == 2
    E = plant.kinetic_energy(q, dq)
    assert np.all(np.diff(E) < 0)
    # and the energy lost equals the work of friction (trapezoid of q'.F(q'), own numpy code)
    power = np.sum(dq * plant.friction(dq), axis=1)
    work = np.sum(0.5 * (power[1:] + power[:-1])) * res.dt
    assert E[0] - E[-1] == pytest.approx(work, rel=1e-6)


@pytest.mark.parametrize("controller", [ZeroController(), ctc_with(
    model=PAPER.plant.frictionless())], ids=["zero-torque", "ctc-frictionless-model"])
def test_rk4_fourth_order_convergence(plant, scenarios, controller):
    # smooth cases: frictionless plant, and no sgn/sat anywhere in the law
    row = Row(plant.frictionless(), controller, scenarios["nominal"])
    fine = simulate(row, dt=1e-4, dq0=(1.0, -2.0))
    dts = (0.02, 0.01, 0.005)
    err = [np.abs(simulate(row, dt=dt, dq0=(1.0, -2.0)).x[0]
                  - fine.x[0][::round(dt / 1e-4)]).max() for dt in dts]
    order = np.log2(np.array(err[:-1]) / np.array(err[1:]))
    assert np.all((order > 3.8) & (order < 4.4)), order   # measured 4.1-4.3


# ---- the step-size study behind DEFAULT_DT ----------------------------------------------


def test_default_step_agrees_with_a_four_times_finer_step(proposed_row):
    assert DEFAULT_DT == 1e-3
    a = simulate(proposed_row, dt=DEFAULT_DT)
    b = simulate(proposed_row, dt=DEFAULT_DT / 4)
    d = np.abs(a.x[0] - b.x[0][::4])
    assert d[:, :2].max() < 1e-6                  # rad,   measured 2.4e-7
    assert d[:, 2:].max() < 1e-3                  # rad/s, measured 3.4e-4 (reaching, t < 0.05 s)
    assert d[a.t >= 0.1, 2:].max() < 3e-4         # rad/s, measured 6.2e-5
    np.testing.assert_allclose(a.metrics, b.metrics[:, :, :], rtol=0.05, atol=1e-7)


# Measured max |difference| over the 4 scenarios (dt = 1e-3 vs 2.5e-4), q [rad] and q' [rad/s]:
# proposed 9.0e-6 / 3.4e-3 (noise row), ctc 4.5e-6 / 1.4e-4, smc 1.3e-6 / 1.8e-4,
# pdsmc 4.4e-4 / 9.5e-3: its sgn switching makes the chattering (and its rms, 3e-4 vs 3.6e-4
# itself) a property of the step: PD-SMC's chattering numbers are step-dependent by nature.
STEP_TOL = {"proposed": (3e-5, 1e-2), "ctc": (2e-5, 1e-3), "smc": (5e-6, 1e-3), "pdsmc": (1e-3, 3e-2)}


def test_step_study_on_the_whole_reproduction_batch(batch_default):
    fine = paper_batch(PAPER, dt=DEFAULT_DT / 4)
    for i, row in enumerate(batch_default.rows):
        d = np.abs(batch_default.x[i] - fine.x[i][::4])
        tq, tdq = STEP_TOL[row.controller.name]
        assert d[:, :2].max() < tq, row.label
        assert d[:, 2:].max() < tdq, row.label


def test_stable_step_limit_matches_the_linearisation(proposed_row, plant):
    # inside the boundary layer: tau = 5505 e + 1100 e', so at q2 = 0 (M = [[14, 2], [2, 1]])
    # x' = [[0, I], [-M^-1 Kp, -M^-1 (Kd + V)]] x; RK4 is stable on the real axis down to -2.785
    M = np.array([[14.0, 2.0], [2.0, 1.0]])
    A = np.block([[np.zeros((2, 2)), np.eye(2)],
                  [-np.linalg.solve(M, 5505 * np.eye(2)), -np.linalg.solve(M, 1100.1 * np.eye(2))]])
    lam = np.linalg.eigvals(A)
    assert np.all(np.abs(lam.imag) < 1e-9 * np.abs(lam).max())   # real eigenvalues here
    fastest = np.abs(lam).max()
    assert fastest == pytest.approx(1.57e3, rel=0.01)           # SPEC: about -1.6e3 1/s
    limit = stable_step_limit(proposed_row)
    assert limit == pytest.approx(2.7853 / fastest, rel=0.01)   # 1.776 ms
    assert 1e-3 < limit < 2e-3


def test_a_step_above_the_limit_is_refused(proposed_row):
    with pytest.raises(InputError, match=r"dt = 0.002 s is above the RK4 stability limit 0.00178 s "
                                         r"of row 0 \(proposed/nominal\)"):
        simulate(proposed_row, dt=2e-3)


def test_above_the_limit_the_boundary_layer_chatters_numerically(proposed_row):
    # sat() keeps the unstable step bounded, so nothing explodes: the torque chatters instead
    ok = simulate(proposed_row, record_every=0)
    bad = simulate(proposed_row, dt=2.5e-3, check_step=False, record_every=0)
    # measured at 2.5 ms: 48x (joint 1) and 1330x (joint 2) the chattering index at 1 ms
    assert np.all(bad.metric("chattering") > 20 * ok.metric("chattering"))


def test_stable_step_limit_other_laws(plant, controllers, scenarios):
    nom = scenarios["nominal"]
    assert stable_step_limit(Row(plant.frictionless(), ZeroController(), nom)) == math.inf
    for name in ("ctc", "smc", "pdsmc"):
        assert stable_step_limit(Row(plant, controllers[name], nom)) > DEFAULT_DT


# ---- batching ----------------------------------------------------------------------------


def test_batch_equals_rows_run_one_by_one(batch_default):
    for i, row in enumerate(batch_default.rows):
        alone = simulate(row)
        np.testing.assert_array_equal(alone.x[0], batch_default.x[i], err_msg=row.label)
        np.testing.assert_array_equal(alone.tau[0], batch_default.tau[i], err_msg=row.label)
        np.testing.assert_array_equal(alone.metrics[0], batch_default.metrics[i], err_msg=row.label)


def test_bit_identical_whatever_the_number_of_workers(batch_default):
    rows = batch_default.rows
    one = simulate(rows, workers=1)
    two = simulate(rows, workers=2)
    np.testing.assert_array_equal(one.x, two.x)
    np.testing.assert_array_equal(one.metrics, two.metrics)
    np.testing.assert_array_equal(one.x, batch_default.x)


def test_the_compiled_block_releases_the_gil():
    """What lets run_blocks' threads compute at once: _run_block is compiled with nogil."""
    from ptsmc.simulation._engine import kernel

    assert kernel._run_block.targetoptions.get("nogil") is True


def _run_blocks_with(monkeypatch, fake, n, workers=2):
    """kernel.run_blocks over ``n`` blocks with _run_block replaced by ``fake`` (block b has
    F[b, 0] = b)."""
    from ptsmc.simulation._engine import kernel

    monkeypatch.setattr(kernel, "_run_block", fake)
    K = np.zeros((n, kernel.N_KFIELDS), np.int64)
    F = np.zeros((n, kernel.N_FIELDS * kernel.BLOCK))
    F[:, 0] = np.arange(n)
    IX = np.zeros((n, kernel.N_IFIELDS * kernel.BLOCK), np.int64)
    kernel.run_blocks(K, F, IX, None, None, None, 1.0, 1e-3, 1, 0.0, 0, None, None, None, None,
                      1e6, workers=workers)


def _run_fake_blocks(monkeypatch, ran, fail_at=None, exc=None, n=40, workers=2):
    """_run_blocks_with a recorder: block b is appended to ``ran`` as it starts, takes 2 ms, and
    block ``fail_at`` raises ``exc``."""
    import threading

    lock = threading.Lock()

    def fake(code, grav, nsub, F, IX, *rest):
        b = int(F[0])
        with lock:
            ran.append(b)
        if b == fail_at:
            raise exc
        threading.Event().wait(0.002)

    _run_blocks_with(monkeypatch, fake, n, workers)


@pytest.mark.parametrize("workers", [1, 2, 3, 100])
def test_run_blocks_runs_each_block_once(monkeypatch, workers):
    ran = []
    _run_fake_blocks(monkeypatch, ran, workers=workers)
    assert sorted(ran) == list(range(40))


@pytest.mark.parametrize("exc", [ValueError("block 5 failed"), KeyboardInterrupt()],
                         ids=["error", "interrupt"])
def test_a_failing_block_stops_every_thread_and_is_raised(monkeypatch, exc):
    """Whichever of the two threads runs block 5, its exception reaches the caller, and the threads
    stop taking blocks: of 400 blocks of 2 ms, a handful run (the bound leaves room for a thread
    descheduled on a loaded machine between its exception and the stop flag)."""
    ran = []
    with pytest.raises(type(exc)) as info:
        _run_fake_blocks(monkeypatch, ran, fail_at=5, exc=exc, n=400)
    assert info.value is exc
    assert 5 in ran and len(ran) <= 40, ran


@pytest.mark.parametrize("where", ["main", "helper"])
def test_an_exception_in_either_thread_reaches_the_caller(monkeypatch, where):
    """The first block that the calling thread (or a helper thread) runs raises: run_blocks raises
    that very exception after joining every thread."""
    import threading

    exc = RuntimeError(f"failed in the {where} thread")
    lock = threading.Lock()
    ran = []

    def fake(code, grav, nsub, F, IX, *rest):
        on_main = threading.current_thread() is threading.main_thread()
        with lock:
            ran.append(int(F[0]))
        if on_main == (where == "main"):
            raise exc
        threading.Event().wait(0.002)

    with pytest.raises(RuntimeError) as info:
        _run_blocks_with(monkeypatch, fake, 200)
    assert info.value is exc and len(ran) < 200
    assert not any(t.name.startswith("ptsmc-blocks") for t in threading.enumerate()), \
        "a helper thread outlived run_blocks"


@pytest.mark.parametrize("workers", [0, -1, True, 1.5, "2"])
def test_run_blocks_bad_workers(workers):
    from ptsmc.errors import InputError
    from ptsmc.simulation._engine import kernel

    with pytest.raises(InputError, match="workers must be an integer >= 1, got"):
        kernel.run_blocks(np.zeros((1, 3), np.int64), None, None, None, None, None, 1.0, 1e-3, 1,
                          0.0, 0, None, None, None, None, 1e6, workers=workers)


def test_same_seed_same_result_other_seed_other_result(proposed_row, scenarios, plant, controllers):
    row = Row(plant, controllers["proposed"], scenarios["noise"])
    a, b, c = (simulate(row, seed=s, duration=1.0).x for s in (4, 4, 5))
    np.testing.assert_array_equal(a, b)
    assert np.abs(a - c).max() > 1e-6


def test_metrics_only_run_matches_recorded_run(batch_default):
    quiet = simulate(batch_default.rows, record_every=0)
    assert quiet.x.shape == (16, 0, 4) and quiet.t.shape == (0,)
    np.testing.assert_array_equal(quiet.metrics, batch_default.metrics)
    sparse = simulate(batch_default.rows[:2], record_every=10)
    np.testing.assert_array_equal(sparse.x, batch_default.x[:2, ::10])
    np.testing.assert_allclose(sparse.t, batch_default.t[::10], rtol=0, atol=1e-12)


# ---- behaviour ---------------------------------------------------------------------------


def test_proposed_law_tracks_the_nominal_reference(proposed_row):
    res = simulate(proposed_row)
    after = res.t >= 1.0
    assert np.abs(res.e[0][after]).max() < 1e-3     # rad, measured 2.5e-4
    # e and e' are the paper's: qd - q, qd' - q'
    qd = np.column_stack([0.3 + 0.1 * np.sin(res.t), 0.3 + 0.1 * np.cos(res.t)])
    np.testing.assert_allclose(res.e[0], qd - res.q[0], atol=1e-15)
    np.testing.assert_allclose(res.de[0][:, 0], 0.1 * np.cos(res.t) - res.dq[0][:, 0], atol=1e-15)


def test_matches_solve_ivp_reference(proposed_row):
    res = simulate(proposed_row, duration=0.6)
    sol = simulate_reference(proposed_row, duration=0.6, t_eval=res.t, rtol=1e-8, atol=1e-10)
    assert sol.success
    d = np.abs(sol.y.T - res.x[0])
    assert d[:, :2].max() < 1e-6                    # rad,   measured 2.5e-7
    assert d[:, 2:].max() < 1e-3                    # rad/s, measured 3.4e-4 (t < 0.05 s)
    assert d[res.t >= 0.1, 2:].max() < 3e-6         # rad/s, measured 4.2e-7


def test_initial_state_override(proposed_row):
    res = simulate(proposed_row, duration=0.01, q0=(0.1, 0.2), dq0=(0.5, -0.5))
    np.testing.assert_array_equal(res.x[0, 0], [0.1, 0.2, 0.5, -0.5])


# ---- failures ----------------------------------------------------------------------------


def test_exploding_state_raises_naming_time_and_row(plant, proposed_row):
    boom = scenario_with("boom", disturbance_amplitude=1e9, disturbance_frequency=1.0)
    rows = [proposed_row, Row(plant, ZeroController(), boom)]
    with pytest.raises(SimulationError, match=r"row 1 \(zero/boom\): state non-finite or beyond "
                                              r"1e\+06 at t = 0\.0\d+ s"):
        simulate(rows)


def test_unchecked_big_step_raises(plant, controllers, scenarios):
    row = Row(plant, controllers["ctc"], scenarios["nominal"])     # limit 0.128 s
    with pytest.raises(SimulationError, match=r"row 0 \(ctc/nominal\).* at t = \d\.\d{4} s"):
        simulate(row, dt=0.5, check_step=False)


@pytest.mark.parametrize("record_every", [1, 7])
def test_on_failure_nan_marks_the_row(plant, proposed_row, record_every):
    boom = scenario_with("boom", disturbance_amplitude=1e9, disturbance_frequency=1.0)
    rows = [proposed_row, Row(plant, ZeroController(), boom)]
    res = simulate(rows, on_failure="nan", record_every=record_every)   # row 1 fails at 7 ms
    assert res.failed.tolist() == [False, True]
    assert np.all(np.isfinite(res.metrics[0])) and np.all(np.isnan(res.metrics[1]))
    np.testing.assert_array_equal(res.x[0], simulate(proposed_row, record_every=record_every).x[0])
    x = res.x[1]
    bad = np.isnan(x).any(axis=1)
    first = int(np.argmax(bad))
    assert bad[first:].all() and not bad[:first].any()
    assert np.all(np.isnan(res.tau[1][first:]))
    # the state left the box at step 7 (t = 7 ms, see the test above): every record from that
    # step on is NaN and every earlier one is the real, finite state (never a fake zero)
    assert first == math.ceil(7 / record_every)
    np.testing.assert_array_equal(res.t[first - 1:first + 1] >= 0.007 - 1e-12, [False, True])
    if record_every == 1:
        assert np.abs(x[first - 1]).max() > 1e3      # the explosion under way


# ---- bad input ---------------------------------------------------------------------------


@pytest.mark.parametrize("kw, exc, facts", [
    ({"duration": 0.0}, InputError, ("duration", "> 0", "0.0")),
    ({"duration": math.nan}, InputError, ("duration", "finite", "nan")),
    ({"dt": 0.0}, InputError, ("dt", "> 0", "0.0")),
    ({"dt": -1e-3}, InputError, ("dt", "> 0", "-0.001")),
    ({"dt": math.inf}, InputError, ("dt", "finite", "inf")),
    ({"dt": 0.5, "duration": 0.1}, InputError, ("dt", "<= duration (0.1 s)", "0.5")),
    ({"dt": 3e-4, "duration": 1.0}, InputError, ("duration (1.0 s)", "whole number of steps",
                                                 "dt = 0.0003 s")),
    ({"q0": (0.1, 0.2, 0.3)}, InputError, ("q0", "a pair", "(3,)")),
    ({"dq0": (0.0, math.nan)}, InputError, ("dq0[1]", "finite", "nan")),
    ({"record_every": -1}, InputError, ("record_every", "integer >= 0", "-1")),
    ({"record_every": 1.5}, InputTypeError, ("record_every", "integer >= 0", "1.5")),
    ({"record_every": True}, InputTypeError, ("record_every", "integer >= 0", "True")),
    ({"on_failure": "ignore"}, InputError, ("on_failure", "'raise' or 'nan'", "'ignore'")),
    ({"workers": 0}, InputError, ("workers", "integer in 1..", "0")),
    ({"workers": 10_000}, InputError, ("workers", "integer in 1..", "10000")),
    ({"workers": 1.0}, InputTypeError, ("workers", "integer in 1..", "1.0")),
    ({"seed": -1}, InputError, ("seed", "integer >= 0", "-1")),
    ({"seed": 2.5}, InputTypeError, ("seed", "integer >= 0", "2.5")),
    ({"dt": 1e-300}, InputError, ("duration / dt", "5e+300", "10,000,000")),
    ({"duration": 1e9}, InputError, ("duration / dt", "1e+12", "10,000,000")),
    ({"seed": "7"}, InputTypeError, ("seed", "integer >= 0", "'7'")),
], ids=lambda x: str(x))
def test_simulate_rejects_bad_arguments(proposed_row, kw, exc, facts):
    with pytest.raises(exc, match=mentions(*facts)):
        simulate(proposed_row, **kw)


def test_simulate_rejects_bad_rows(proposed_row, plant, controllers, scenarios):
    with pytest.raises(InputError, match=mentions("rows", "at least one Row")):
        simulate([])
    with pytest.raises(InputTypeError, match=mentions("rows[1]", "a Row", "str")):
        simulate([proposed_row, "row"])
    short = scenario_with("short", duration=1.0, transient=0.5)
    with pytest.raises(InputError, match=mentions("durations", "[1.0, 5.0]", "duration=")):
        simulate([proposed_row, Row(plant, controllers["proposed"], short)])
    quick = scenario_with("quick-transient", transient=0.5)
    with pytest.raises(InputError, match=mentions("transients", "[0.5, 1.0] s")):
        simulate([proposed_row, Row(plant, controllers["proposed"], quick)])
    slow = scenario_with("slow-noise", noise_amplitude=0.01, noise_hold=0.02)
    with pytest.raises(InputError, match=mentions("noise_hold", "[0.01, 0.02]")):
        simulate([Row(plant, controllers["proposed"], scenarios["noise"]),
                  Row(plant, controllers["proposed"], slow)])
    with pytest.raises(InputTypeError, match=mentions("row", "a Row", "int")):
        simulate_reference(3)


# ---- the array form: simulate_arms ----------------------------------------------------------


@pytest.fixture(scope="module")
def three_arms(plant):
    """Three perturbed arms (the last with gravity), as Plants and as the (3, 9) array."""
    arms = [plant.perturbed(1.05, 0.95), plant, dataclasses.replace(plant.perturbed(0.9, 1.1),
                                                                   gravity=9.81)]
    return arms, np.array([p.packed() for p in arms])


@pytest.mark.parametrize("scenario", ["nominal", "noise", "disturbance"])
def test_simulate_arms_equals_the_rows(three_arms, controllers, scenarios, scenario):
    plants, arms = three_arms
    sc = scenarios[scenario]
    laws = [controllers["ctc"], controllers["zero"]]    # gravity kernels compiled elsewhere too
    streams = [4, 0, 4]
    metrics, failed = simulate_arms(arms, laws, sc, noise_streams=streams, duration=1.5, seed=3)
    rows = [Row(p, c, sc, noise_stream=s) for p, s in zip(plants, streams, strict=True)
            for c in laws]
    ref = simulate(rows, duration=1.5, seed=3, record_every=0)
    assert np.array_equal(metrics, ref.metrics) and np.array_equal(failed, ref.failed)


def test_simulate_arms_names_the_exploding_row(plant, controllers, scenarios):
    # dt = 0.15 s: the exact CTC loop (double pole at -20 1/s) is outside the RK4 region
    args = ([plant.packed()], [controllers["proposed"], controllers["ctc"]], scenarios["nominal"])
    with pytest.raises(SimulationError, match=r"row 1 \(arm 0, ctc/nominal\): state non-finite "
                                              r"or beyond 1e\+06 at t = "):
        simulate_arms(*args, dt=0.15, duration=15.0)
    metrics, failed = simulate_arms(*args, dt=0.15, duration=15.0, on_failure="nan")
    assert failed.tolist() == [False, True] and np.isnan(metrics[1]).all()


@pytest.mark.parametrize("arms, kw, exc, facts", [
    ("arm", {}, InputTypeError, ("arms", "array of numbers", "(A, 9)", "str")),
    ([["1"] * 9], {}, InputTypeError, ("arms", "array of numbers", "(A, 9)", "list")),
    (np.ones((1, 9), bool), {}, InputTypeError, ("arms", "array of numbers", "(A, 9)", "ndarray")),
    (True, {}, InputTypeError, ("arms", "array of numbers", "(A, 9)", "bool")),
    (np.ones((2, 8)), {}, InputError,
     ("arms", "(A, 9)", "m1, m2, L1, L2, v1, v2, p1, p2, gravity", "(2, 8)")),
    (np.ones((0, 9)), {}, InputError, ("arms", "A >= 1", "(0, 9)")),
    (np.r_[0.0, np.ones(8)][None], {}, InputError, ("arms[0, 0] (m1)", "> 0", "0.0")),
    (np.r_[np.ones(8), -9.81][None], {}, InputError, ("arms[0, 8] (gravity)", ">= 0", "-9.81")),
    (np.r_[np.ones(5), np.nan, np.ones(3)][None], {}, InputError, ("arms[0, 5] (v2)", "finite",
                                                                   "nan")),
    (np.r_[1.0, 1.0, 1e200, np.ones(6)][None], {}, InputError,
     ("arms[0]", "M(q)", "1e+200", "positive definite")),
    (np.ones((1, 9)), {"controllers": []}, InputError, ("controllers", "at least one Controller")),
    (np.ones((1, 9)), {"controllers": ["pd"]}, InputTypeError, ("controllers[0]", "Controller", "str")),
    (np.ones((1, 9)), {"scenario": "nominal"}, InputTypeError, ("scenario", "Scenario", "str")),
    (np.ones((2, 9)), {"noise_streams": [0]}, InputError, ("noise_streams", "(2,)", "(1,)")),
    (np.ones((1, 9)), {"noise_streams": [-1]}, InputError, ("noise_streams", ">= 0", "-1", "arm 0")),
    (np.ones((1, 9)), {"noise_streams": [0.5]}, InputTypeError, ("noise_streams", "integers",
                                                                 "float64")),
    (np.ones((1, 9)), {"on_failure": "ignore"}, InputError, ("on_failure", "'raise' or 'nan'",
                                                             "'ignore'")),
    (np.ones((1, 9)), {"dt": 3e-4, "duration": 1.0}, InputError, ("duration (1.0 s)",
                                                                  "whole number of steps")),
], ids=["type", "str-items", "bools", "bool", "columns", "empty", "mass", "gravity", "nan",
        "overflow", "no-laws", "law-type", "scenario", "streams-shape", "streams-negative",
        "streams-float", "on-failure", "steps"])
def test_simulate_arms_rejects_bad_input(controllers, scenarios, arms, kw, exc, facts):
    args = {"controllers": [controllers["zero"]], "scenario": scenarios["nominal"], **kw}
    with pytest.raises(exc, match=mentions(*facts)):
        simulate_arms(arms, args.pop("controllers"), args.pop("scenario"), **args)


@pytest.mark.parametrize("kw, facts", [
    ({"plant": "arm"}, ("plant", "Plant", "str")),
    ({"controller": None}, ("controller", "Controller", "NoneType")),
    ({"scenario": {"name": "x"}}, ("scenario", "Scenario", "dict")),
], ids=["plant", "controller", "scenario"])
def test_row_validates(plant, scenarios, kw, facts):
    args = {"plant": plant, "controller": PROPOSED, "scenario": scenarios["nominal"], **kw}
    with pytest.raises(InputTypeError, match=mentions(*facts)):
        Row(**args)


def test_result_accessors(batch_default):
    assert batch_default.index("smc", "noise") == 10
    assert batch_default.rows[10].label == "smc/noise"
    np.testing.assert_array_equal(batch_default.metric("rms"), batch_default.metrics[:, 3, :])
    with pytest.raises(InputError, match="unknown metric 'mse'; choose one of iae, ise"):
        batch_default.metric("mse")
    with pytest.raises(InputError, match="no row lqr/nominal in this result"):
        batch_default.index("lqr", "nominal")


# ---- accelerations q'' and e'' ------------------------------------------------------------


def test_ddq_is_forward_dynamics_row_by_row(batch_default, reference):
    r = batch_default
    assert r.ddq.shape == r.dde.shape == r.tau.shape == (16, r.t.size, 2)
    np.testing.assert_array_equal(r.ddqd, reference(r.t)[2])
    for i, row in enumerate(r.rows):
        d = row.scenario.disturbance(r.t)
        expected = row.plant.forward_dynamics(r.q[i], r.dq[i], r.tau[i], d)
        np.testing.assert_array_equal(r.ddq[i], expected, err_msg=row.label)
        np.testing.assert_array_equal(r.dde[i], r.ddqd - expected, err_msg=row.label)
    # the true (perturbed) plant and the disturbance d(t) are the ones used
    i = r.index("proposed", "disturbance")
    without_d = r.rows[i].plant.forward_dynamics(r.q[i], r.dq[i], r.tau[i])
    assert np.abs(r.ddq[i] - without_d).max() > 0.3
    j = r.index("proposed", "uncertainty")
    assert r.rows[j].plant != PAPER.plant
    nominal = PAPER.plant.forward_dynamics(r.q[j], r.dq[j], r.tau[j])
    assert np.abs(r.ddq[j] - nominal).max() > 0.01


def _fd_error(res, t0=0.1, quiet=0.03):
    """Max |central difference of q' - q''| per row, for t >= t0 and farther than ``quiet`` s from
    a sign change of q' (Coulomb friction makes q'' jump there; the stiff loop then rings)."""
    fd = (res.dq[:, 2:] - res.dq[:, :-2]) / (2 * res.dt)
    tm = res.t[1:-1]
    out = []
    for i in range(len(res.rows)):
        t_flip = res.t[1:][np.diff(np.sign(res.dq[i]), axis=0).any(axis=1)]
        near = (np.abs(tm[:, None] - t_flip[None, :]) < quiet).any(axis=1)
        ok = (tm >= t0) & ~near
        assert ok.mean() > 0.9
        out.append(np.abs(fd[i] - res.ddq[i, 1:-1])[ok].max())
    return np.array(out)


def test_ddq_agrees_with_a_finite_difference_of_dq(batch_default):
    # away from the stiff start and the friction switches, the recorded q' has derivative q''
    # to O(dt^2); measured at dt = 1e-3: 4e-5 rad/s^2 at most, with |q''| of order 0.1-10
    r = batch_default
    rows = [r.rows[r.index(c, s)] for c, s in (("proposed", "nominal"), ("proposed", "disturbance"),
                                               ("ctc", "uncertainty"), ("smc", "nominal"))]
    assert _fd_error(simulate(rows, dt=r.dt)).max() < 1e-4
    # halving the step quarters the error (below dt = 5e-4, past the proposed law's stiff regime)
    coarse, fine = _fd_error(simulate(rows, dt=r.dt / 2)), _fd_error(simulate(rows, dt=r.dt / 4))
    assert np.all(coarse / fine > 3.0), coarse / fine


def test_ddq_nan_on_failed_rows_and_empty_without_records(plant, proposed_row):
    boom = scenario_with("boom", disturbance_amplitude=1e9, disturbance_frequency=1.0)
    res = simulate([proposed_row, Row(plant, ZeroController(), boom)], on_failure="nan")
    bad = np.isnan(res.x[1]).any(axis=1)
    assert bad.any() and np.isnan(res.ddq[1][bad]).all() and np.isfinite(res.ddq[1][~bad]).all()
    assert np.isfinite(res.ddq[0]).all()
    empty = simulate(proposed_row, record_every=0)
    assert empty.ddq.shape == empty.dde.shape == (1, 0, 2)


def test_make_rows_order(plant, controllers, dataset):
    rows = make_rows(controllers, dataset.paper_scenarios, plant)
    assert len(rows) == 5 * 4
    assert [r.label for r in rows[:5]] == ["proposed/nominal", "proposed/uncertainty",
                                          "proposed/noise", "proposed/disturbance", "ctc/nominal"]


def test_simulate_named_and_csv(tmp_path, batch_default):
    res = simulate_named(PAPER, "smc", "disturbance")
    np.testing.assert_array_equal(res.x[0], batch_default.x[batch_default.index("smc", "disturbance")])
    with pytest.raises(InputError, match="unknown controller 'pid'"):
        simulate_named(PAPER, "pid", "nominal")
    with pytest.raises(InputError, match="unknown scenario 'storm'"):
        simulate_named(PAPER, "ctc", "storm")
    path = write_csv(tmp_path / "out" / "r.csv", res)
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    assert open(path).readline().strip() == ",".join(CSV_COLUMNS)
    np.testing.assert_allclose(data[:, 1:5], res.x[0], rtol=1e-9, atol=1e-12)


# ---- every bad argument is a ptsmc.errors type naming it ------------------------------------


@pytest.mark.parametrize("kw, exc, match", [
    ({"on_failure": "bogus"}, InputError, "on_failure must be 'raise' or 'nan', got 'bogus'"),
    ({"on_failure": None}, InputError, "on_failure must be 'raise' or 'nan', got None"),
    ({"check_step": "no"}, InputTypeError, "check_step must be True or False, got 'no'"),
    ({"check_step": 0}, InputTypeError, "check_step must be True or False, got 0"),
    ({"dt": "0.001"}, InputTypeError, "dt must be a number, got the string '0.001'"),
    ({"duration": True}, InputTypeError, "duration must be a number, got True"),
    ({"duration": 0.2005}, InputError, r"duration \(0.2005 s\) must be a whole number of steps"),
    ({"seed": 1.0}, InputTypeError, "seed must be an integer >= 0, got 1.0"),
    ({"allow_large": "yes"}, InputTypeError, "allow_large must be True or False, got 'yes'"),
], ids=["on_failure", "on_failure-None", "check_step-str", "check_step-int", "dt-str",
        "duration-bool", "duration-steps", "seed-float", "allow_large"])
def test_simulate_names_the_bad_argument_with_its_error_type(proposed_row, kw, exc, match):
    with pytest.raises(exc, match=match):
        simulate(proposed_row, **kw)


def test_rows_of_different_durations_name_duration(proposed_row, plant, controllers):
    short = scenario_with("short", duration=2.0, transient=0.5)
    with pytest.raises(InputError, match=r"rows have different durations \[2.0, 5.0\]; pass "
                                         r"duration="):
        simulate([proposed_row, Row(plant, controllers["proposed"], short)])


@pytest.mark.parametrize("call", [
    lambda row, kw: simulate(row, duration=0.01, **kw),
    lambda row, kw: simulate_arms(row.plant.packed()[None], [row.controller], row.scenario,
                                  duration=0.01, **kw),
    lambda row, kw: simulate_named(PAPER, "zero", "nominal", duration=0.01, **kw),
], ids=["simulate", "simulate_arms", "simulate_named"])
@pytest.mark.parametrize("kw, match", [
    ({"q0": (40.0, 0.0)}, r"q0\[0\] = 40 rad is outside the plausible range \[-10, 10\] rad"),
    ({"q0": 11.0}, r"q0\[0\] = 11 rad is outside the plausible range"),
    ({"dq0": (0.0, -500.0)}, r"dq0\[1\] = -500 rad/s is outside the plausible range"),
], ids=["q0-40", "q0-scalar", "dq0"])
def test_python_overrides_meet_the_bounds_of_the_command_line(proposed_row, call, kw, match):
    """From Python as from ``simulate --q0 40,0``: 40 rad is refused, naming the bound."""
    with pytest.raises(DataError, match=match):
        call(proposed_row, kw)


def test_simulate_named_uses_the_bounds_of_its_data_folder(tmp_path):
    from ptsmc.problem.dataset import DATA_FILES, load_dataset, packaged_data_folder

    src = packaged_data_folder()
    for f in DATA_FILES:
        (tmp_path / f).write_text((src / f).read_text())
    (tmp_path / "bounds.toml").write_text((src / "bounds.toml").read_text().replace(
        'q0 = {min = -10.0, max = 10.0, unit = "rad", reason = "',
        'q0 = {min = -20.0, max = 20.0, unit = "rad", reason = "widened to start far away; '))
    wide = load_dataset(tmp_path)
    res = simulate_named(wide, "zero", "nominal", duration=0.01, q0=(15.0, 0.0))
    assert res.q[0, 0].tolist() == [15.0, 0.0]
    with pytest.raises(DataError, match=r"q0\[0\] = 25 rad is outside the plausible range "
                                        r"\[-20, 20\] rad \(widened"):
        simulate_named(wide, "zero", "nominal", duration=0.01, q0=(25.0, 0.0))
    with pytest.raises(DataError, match=r"\[-10, 10\]"):   # the packaged bounds: refused
        simulate_named(PAPER, "zero", "nominal", duration=0.01, q0=(15.0, 0.0))


def test_simulate_named_start_override_is_the_override_of_simulate(proposed_row):
    a = simulate_named(PAPER, "proposed", "noise", duration=0.2, q0=(0.2, 0.5), dq0=(0.1, 0.0),
                       seed=4)
    row = Row(PAPER.plant, PROPOSED, PAPER.scenario("noise"))
    b = simulate(row, duration=0.2, q0=(0.2, 0.5), dq0=(0.1, 0.0), seed=4)
    assert np.array_equal(a.x, b.x) and np.array_equal(a.metrics, b.metrics, equal_nan=True)


def test_simulate_named_wants_a_dataset():
    with pytest.raises(InputTypeError, match="data must be a Dataset"):
        simulate_named(None, "zero", "nominal")


# ---- the memory of a batch, estimated before anything is allocated -----------------------


def test_estimate_batch_bytes_by_hand():
    from ptsmc.simulation.simulate import estimate_batch_bytes

    # 10 rows x (1200 B + 5001 records x 48 B) + 4 noisy rows x 502 held samples x 32 B
    assert estimate_batch_bytes(10, 5000, 1, 4, 502) == 10 * (1200 + 5001 * 48) + 4 * 502 * 32
    assert estimate_batch_bytes(10, 5000, 0) == 10 * 1200                  # metrics only
    assert estimate_batch_bytes(3, 5000, 1000) == 3 * (1200 + 6 * 48)     # every 1000th step
    with pytest.raises(InputError, match="n_rows must be an integer >= 1, got 0"):
        estimate_batch_bytes(0, 10)


def test_a_batch_too_large_is_refused_before_it_starts(proposed_row):
    from ptsmc.simulation.simulate import MAX_BATCH_BYTES, estimate_batch_bytes

    rows = [proposed_row] * 20_000      # 20,000 x 5001 recorded samples: about 4.5 GiB
    assert estimate_batch_bytes(len(rows), 5000, 1) > MAX_BATCH_BYTES
    with pytest.raises(InputError, match=r"batch too large: 20,000 rows x 5,000 RK4 steps \(5,001 "
                                         r"recorded samples each\) need about 4.49 GiB, more "
                                         r"than the 4 GiB allowed \(record_every=0 keeps metrics"):
        simulate(rows)
    arm = proposed_row.plant.packed()
    huge = np.broadcast_to(arm, (4_000_000, arm.size))              # metrics only: 4.5 GiB too
    with pytest.raises(InputError, match=r"batch too large: 4,000,000 rows .*\(metrics only\)"):
        simulate_arms(huge, [proposed_row.controller], proposed_row.scenario)


# ---- write_csv checks its target as simulate --csv does -----------------------------------


def test_write_csv_refuses_the_package_and_its_data(tmp_path):
    from ptsmc._util.atomic import package_folder
    from ptsmc.problem.dataset import packaged_data_folder

    res = simulate_named(PAPER, "zero", "nominal", duration=0.01)
    data = packaged_data_folder()
    (tmp_path / "link.csv").symlink_to(data / "plant.toml")
    for target, match in [(data / "plant.toml", "is the input file"),
                          (data / "bounds.toml", "is the input file"),
                          (data / "__init__.py", "is the input file"),
                          (tmp_path / "link.csv", "is the input file"),
                          (package_folder() / "out.csv", "inside the installed ptsmc package"),
                          ("a\0b.csv", "contains a NUL byte"),
                          (tmp_path, "is a folder; give a file name")]:
        before = {p: p.read_bytes() for p in data.iterdir() if p.is_file()}
        with pytest.raises(OutputError, match=f"path .*{match}"):
            write_csv(target, res)
        assert {p: p.read_bytes() for p in data.iterdir() if p.is_file()} == before
    assert write_csv(tmp_path / "new" / "ok.csv", res).is_file()   # folders are still created


def test_a_batch_shares_one_reference_and_takes_a_sequence_of_laws(proposed_row, plant, tmp_path):
    other = scenario_with("other-reference", reference=dataclasses.replace(PAPER.reference, w=2.0))
    with pytest.raises(InputError, match=mentions("different references", "w=2.0", "reference=")):
        simulate([proposed_row, Row(plant, proposed_row.controller, other)])
    with pytest.raises(InputTypeError, match=mentions("controllers", "a sequence of Controller")):
        simulate_arms(plant.packed()[None], proposed_row.controller, proposed_row.scenario)
    metrics_only = simulate(proposed_row, duration=0.01, record_every=0)
    with pytest.raises(InputError, match=mentions("no recorded trajectory", "record_every=0")):
        write_csv(tmp_path / "x.csv", metrics_only)
    assert not (tmp_path / "x.csv").exists()
