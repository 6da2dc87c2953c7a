"""The evidence of the claims ledger: the runs it measures and the measurements made on them.

:func:`ledger_runs` simulates the section 6 batch (and the proposed law with sgn in place of
sat, :func:`sgn_version`) over noise realisations and RK4 steps, and the model-free arms of
:func:`model_free_arms`, and wraps each run as an :class:`~ptsmc.audit.ledger.Evidence`;
:func:`design_evidence` computes the ingredients of the design claims (Theorem 1's condition
(18) in its three readings, the reaching LP, the sampled controller). :func:`filtered_variation`
(the chattering index through a first-order actuator) and :func:`recovery_time` are the two
measurements the ledger makes on recorded trajectories beyond the kernel's metrics;
:func:`step_values` reads one metric across the steps of the runs (the step study of notebook
02).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence

import numpy as np

from ptsmc._util.validate import number_array
from ptsmc.audit.ledger import Evidence, RunView, Thresholds
from ptsmc.errors import InputError, InputTypeError
from ptsmc.problem.controllers import COMPARED, PDSMCController, ProposedController
from ptsmc.problem.scenario import SCENARIO_NAMES
from ptsmc.simulation.metrics import METRIC_NAMES

__all__ = [
    "SGN_LABEL",
    "filtered_variation",
    "recovery_time",
    "sgn_version",
    "model_free_arms",
    "ledger_runs",
    "step_values",
    "design_evidence",
]

#: the row label of the proposed law with sgn in place of sat (:func:`sgn_version`)
SGN_LABEL = "proposed_sgn"
#: the noise-free scenarios of section 6
_NOISE_FREE = ("nominal", "uncertainty", "disturbance")


def filtered_variation(tau, dt: float, bandwidth: float) -> np.ndarray:
    r"""Total variation per second of the torque through a first-order actuator (``chattering_bw``).

    ``y' = (tau - y) / T_a``, ``T_a = 1 / (2 pi f_a)``, ``y(0) = tau(0)``, integrated exactly with
    ``tau`` held at its sample over each step: ``y_{k+1} = tau_k + (y_k - tau_k) exp(-dt / T_a)``;
    the index is ``sum_k |y_{k+1} - y_k| / (K dt)`` [N m/s]. A torque much slower than f_a scores
    its total variation per second (the sampled-torque index); a torque alternating between
    +-K at every sample scores ``2 K (1 - a) / ((1 + a) dt)``, ``a = exp(-dt / T_a)``, which tends
    to ``K / T_a`` as dt -> 0. (A switching law's pattern itself changes with the step, so its
    index still does: the ledger runs several steps.)

    Parameters
    ----------
    tau : array_like, shape (..., K + 1, 2)
        Torque sampled at every step, t_k = k dt [N m] (``simulate(..., record_every=1)``).
    dt : float
        Sample period [s], > 0.
    bandwidth : float
        Actuator cut-off f_a [Hz], > 0.

    Returns
    -------
    ndarray, shape (..., 2)

    Raises
    ------
    InputTypeError
        ``tau`` not numbers (a string, a bool, None, a ragged list).
    InputError
        A bad shape, a non-finite torque, or ``dt`` / ``bandwidth`` not a finite number > 0.
    """
    tau = number_array(tau, "tau", "an array of numbers of shape (..., K + 1, 2)")
    if tau.ndim < 2 or tau.shape[-1] != 2 or tau.shape[-2] < 2:
        raise InputError(f"tau must have shape (..., K + 1, 2) with K >= 1, got {tau.shape}")
    if not np.all(np.isfinite(tau)):
        raise InputError("tau must be finite")
    for name, v in (("dt", dt), ("bandwidth", bandwidth)):
        if isinstance(v, bool) or not isinstance(v, int | float | np.floating) \
                or not math.isfinite(v) or v <= 0:
            raise InputError(f"{name} must be a finite number > 0, got {v!r}")
    a = math.exp(-dt * 2.0 * math.pi * bandwidth)
    flat = np.ascontiguousarray(tau.reshape(-1, tau.shape[-2], 2))
    tv = _filtered_tv(flat, a)
    return tv.reshape(tau.shape[:-2] + (2,)) / (dt * (tau.shape[-2] - 1))


def _filtered_tv(tau, a):
    """Sum of |y_{k+1} - y_k| of the actuator filter per (row, joint); ``tau`` (n, T, J).

    The recurrence runs along time, vectorised over rows and joints, with the arithmetic of the
    docstring of :func:`filtered_variation` in that order (``tau_k + (y_k - tau_k) a``).
    """
    by_time = np.ascontiguousarray(np.moveaxis(tau, 1, 0))   # (T, n, J): one block per step
    y = by_time[0].copy()
    tv, y_new, step = np.zeros_like(y), np.empty_like(y), np.empty_like(y)
    for tk in by_time[:-1]:      # in place: no array made per step
        np.subtract(y, tk, out=y_new)
        y_new *= a
        y_new += tk
        np.subtract(y_new, y, out=step)
        tv += np.abs(step, out=step)
        y, y_new = y_new, y
    return tv


def recovery_time(t, e) -> np.ndarray:
    """Time [s] at which |e| first falls below 10 % of its peak, after the peak; per joint.

    Parameters
    ----------
    t : ndarray, shape (T,)
    e : ndarray, shape (T, 2)
        Tracking error over the transient window.

    Returns
    -------
    ndarray, shape (2,)
        ``inf`` for a joint that never comes back below 10 %.
    """
    out = np.empty(e.shape[1])
    for j in range(e.shape[1]):
        a = np.abs(e[:, j])
        k = int(np.argmax(a))
        below = np.flatnonzero(a[k:] <= 0.1 * a[k])
        out[j] = t[k + below[0]] if below.size else np.inf
    return out


def sgn_version(law: ProposedController) -> PDSMCController:
    """Eq. (8) with sgn, as the paper states it before Remark 3's saturation: ``kp e + h sgn(s)``.

    The same kp, h and c as ``law``; it is PD-SMC's form with ``kd = 0`` and ``K = h``
    (:class:`~ptsmc.problem.controllers.PDSMCController`), so that "replacing sgn by sat avoids
    chattering" is compared at matched gains.

    Parameters
    ----------
    law : ProposedController

    Returns
    -------
    PDSMCController

    Raises
    ------
    InputTypeError
        ``law`` is not a ProposedController.
    """
    if not isinstance(law, ProposedController):
        raise InputTypeError(f"law must be a ProposedController, got {type(law).__name__}")
    return PDSMCController(kp=law.kp, kd=(0.0, 0.0), k=law.h, c=law.c)


def _bandwidth_index(result, bandwidth) -> np.ndarray:
    """``chattering_bw`` of every row of a recorded result, NaN for failed rows (N, 2)."""
    bw = np.full((len(result.rows), 2), np.nan)
    if result.x.shape[1] < 2:
        return bw
    ok = np.isfinite(result.tau).all(axis=(1, 2))
    if ok.any():
        bw[ok] = filtered_variation(result.tau[ok], result.dt, bandwidth)
    return bw


def _view(result, idx, labels, seed, bw, e_all=None) -> RunView:
    met = {name: result.metrics[idx, k, :] for k, name in enumerate(METRIC_NAMES)}
    met["chattering_bw"] = bw[idx]
    if result.x.shape[1] == 0:
        e = np.zeros((len(idx), 0, 2))
    else:
        e = (result.e if e_all is None else e_all)[idx]
    return RunView(tuple(labels), met, result.t, e, result.transient, result.dt, seed,
                   result.failed[idx])


def model_free_arms(plant) -> dict:
    """Build the arms of the model-free experiment: name -> Plant (from ``plant``, the nominal).

    Masses (both links) and lengths (both links) scaled by 0.5, 0.7, 1.3, 1.5, one at a time;
    payloads of 0.5 and 1 kg at the tip (this point-mass model: added to m2); and, outside the
    paper's setting, the arm in a vertical plane (gravity 9.81 m/s^2, angles from the
    horizontal). The paper tested +10 % in a horizontal plane only. The controllers are not told:
    CTC and SMC keep their nominal model.

    Parameters
    ----------
    plant : Plant
        The nominal arm.

    Returns
    -------
    dict
        Name -> Plant, ``"nominal"`` first, ``"vertical plane"`` last.
    """
    arms = {"nominal": plant}
    for s in (0.5, 0.7, 1.3, 1.5):
        arms[f"mass x{s:g}"] = plant.perturbed(mass_scale=s)
    for s in (0.5, 0.7, 1.3, 1.5):
        arms[f"length x{s:g}"] = plant.perturbed(length_scale=s)
    for kg in (0.5, 1.0):
        arms[f"payload {kg:g} kg"] = dataclasses.replace(plant, m2=plant.m2 + kg)
    arms["vertical plane"] = dataclasses.replace(plant, gravity=9.81)
    return arms


def ledger_runs(plant, controllers: Mapping, scenarios: Mapping, *, n_seeds: int = 5,
                seed: int = 0, dt: float = 1e-3, refinements: Sequence[int] = (1, 2, 4, 10),
                arms: Mapping | None = None, thresholds: Thresholds | None = None
                ) -> list[Evidence]:
    """Simulate everything the ledger measures: one ``simulate`` call per step and experiment.

    The steps run from the default 1 ms down to 0.1 ms: the smooth laws' metrics do not move
    over that range, a switching law's do (notebook 02's step study), and a verdict holds
    only if it holds at every one of them.

    Parameters
    ----------
    plant : Plant
        The nominal arm (Table 2).
    controllers : mapping
        Name -> Controller, with ``proposed``, ``ctc``, ``smc``, ``pdsmc`` (model-based ones keep
        their nominal model); the proposed law with sgn (:func:`sgn_version`, row label
        :data:`SGN_LABEL`) runs beside them on the noise-free scenarios.
    scenarios : mapping
        Name -> Scenario, with ``nominal``, ``uncertainty``, ``noise``, ``disturbance``
        (:data:`~ptsmc.problem.scenario.SCENARIO_NAMES`; any other is not run: pass
        ``Dataset.paper_scenarios``).
    n_seeds : int
        Noise realisations, >= 1: streams 0..n-1 of ``seed``.
    seed : int
        Seed of the noise generator.
    dt : float
        Largest step [s]; the steps are ``dt / r`` for r in ``refinements``.
    refinements : sequence of int
        Step divisors, distinct integers >= 1.
    arms : mapping, optional
        Name -> Plant for the model-free experiment (default :func:`model_free_arms`); ``{}``
        skips it. Its step is ``min(dt, auto_step)`` / r for the two largest steps (lighter arms
        are stiffer).
    thresholds : Thresholds, optional
        For the actuator bandwidth of ``chattering_bw``; default ``data/thresholds.toml``.

    Returns
    -------
    list of Evidence
        Ordered by step (largest first), then realisation; the first is the reference run.

    Raises
    ------
    InputError
        Bad ``n_seeds`` or ``refinements``, or a missing controller or scenario.
    """
    from ptsmc.simulation.rows import Row
    from ptsmc.simulation.simulate import simulate
    from ptsmc.simulation.steps import auto_step

    th = Thresholds.from_data() if thresholds is None else thresholds
    if isinstance(n_seeds, bool) or not isinstance(n_seeds, int | np.integer) or n_seeds < 1:
        raise InputError(f"n_seeds must be an integer >= 1, got {n_seeds!r}")
    refs = list(refinements)
    if not refs or len(set(refs)) != len(refs) or any(
            isinstance(r, bool) or not isinstance(r, int | np.integer) or r < 1 for r in refs):
        raise InputError(f"refinements must be distinct integers >= 1, got {refinements!r}")
    refs = sorted(refs)
    missing = [c for c in COMPARED if c not in controllers]
    missing += [s for s in SCENARIO_NAMES if s not in scenarios]
    if missing:
        raise InputError(f"ledger_runs needs {', '.join(missing)}")
    rows, labels = [], []
    for c in COMPARED:
        for s in _NOISE_FREE:
            sc = scenarios[s]
            rows.append(Row(sc.true_plant(plant), controllers[c], sc))
            labels.append((c, s, None))
        for k in range(int(n_seeds)):
            sc = scenarios["noise"]
            rows.append(Row(sc.true_plant(plant), controllers[c], sc, noise_stream=k))
            labels.append((c, "noise", k))
    sgn = sgn_version(controllers["proposed"])
    for s in _NOISE_FREE:
        sc = scenarios[s]
        rows.append(Row(sc.true_plant(plant), sgn, sc))
        labels.append((SGN_LABEL, s, None))
    arms = model_free_arms(plant) if arms is None else dict(arms)
    arm_rows, arm_labels = [], []
    if arms:
        base = scenarios["nominal"]
        for c in ("proposed", "ctc", "smc"):
            for name, p in arms.items():
                arm_rows.append(Row(p, controllers[c], base))
                arm_labels.append((c, name))
        dt_arms = min(dt, auto_step(arm_rows, base.duration))
    out = []
    for n, r in enumerate(refs):
        res = simulate(rows, dt=dt / r, seed=seed, record_every=1)
        bw = _bandwidth_index(res, th.actuator_bandwidth)
        e_all = res.e
        arm_view = None
        if arms and n < 2:   # the arms' RMS errors move by < 1 % between these steps
            ra = simulate(arm_rows, dt=dt_arms / r, record_every=0, on_failure="nan")
            arm_view = _view(ra, np.arange(len(arm_rows)), arm_labels, 0,
                             np.full((len(arm_rows), 2), np.nan))
        for k in range(int(n_seeds)):
            idx = np.array([i for i, (_, _, st) in enumerate(labels) if st is None or st == k])
            out.append(Evidence(_view(res, idx, [labels[i][:2] for i in idx], k, bw, e_all),
                                arm_view))
    return out


def step_values(runs: Sequence[Evidence], metric: str, controller: str, case: str,
                seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """One metric of one (controller, case) across the steps of the ledger's runs.

    Parameters
    ----------
    runs : sequence of Evidence
        From :func:`ledger_runs`.
    metric : str
        A metric of :data:`ptsmc.simulation.metrics.METRIC_NAMES` or ``chattering_bw``.
    controller, case : str
        A row label of the runs (e.g. ``"pdsmc"``, ``"nominal"``).
    seed : int
        The noise realisation.

    Returns
    -------
    steps : ndarray, shape (S,)
        [s], largest first.
    values : ndarray, shape (S, 2)
        Per joint.

    Raises
    ------
    InputError
        No run of that realisation.
    """
    sel = sorted((r for r in runs if r.paper.seed == seed), key=lambda r: -r.paper.dt)
    if not sel:
        raise InputError(f"seed must be a noise realisation of the runs, got {seed!r}")
    return (np.array([r.paper.dt for r in sel]),
            np.array([r.paper.m(metric, controller, case) for r in sel]))


def design_evidence(plant, law, reference, *, thresholds: Thresholds | None = None,
                    paper_lmi_status: str | None = None, lmi: Mapping | None = None,
                    batch=None, digital=None) -> dict:
    """Compute the ingredients of the design claims and of the extension findings.

    Parameters
    ----------
    plant : Plant
    law : ProposedController
        The law of eq. (8) with ``kp``, ``h``, ``c``, ``phi``.
    reference : Reference
    thresholds : Thresholds, optional
        Its ``e_max``, ``de_max`` are the error box of condition (18) and the reaching LP;
        default ``data/thresholds.toml``.
    paper_lmi_status : str, optional
        The solver's problem status of the paper's LMI (60)-(61).
    lmi : mapping, optional
        :func:`ptsmc.audit.lmi_report.lmi_summary` (for the notes on kp).
    batch : SimulationResult, optional
        The section 6 batch with trajectories (:func:`ptsmc.audit.reproduce.paper_batch`): the
        reading of (18) along its noise-free runs, with their peak accelerations, and the
        reaching times.
    digital : Scenario, optional
        The sampled controller of the ``remark3_1khz`` finding (the packaged ``[digital]``).

    Returns
    -------
    dict
        The ``extras`` of :func:`ptsmc.audit.ledger.build_ledger`: ``kp``, ``h``,
        ``paper_lmi_status``,
        ``lmi``, ``error_box``, ``condition18`` (a priori), ``reaching``, ``condition18_runs``
        (along the runs), ``condition18_peak`` (the runs' peak |q''| on the grid),
        ``reaching_times``, ``gravity_torque`` (vertical plane, at qd(0)) and the sampled
        controller's ingredient (:func:`ptsmc.audit.claims_digital.ledger_extras`).
    """
    from ptsmc.analysis.theorem1 import (
        condition18_grid,
        condition18_runs,
        reaching_lp,
        reaching_time,
        sliding_derivative,
    )
    from ptsmc.audit.claims_digital import ledger_extras

    th = Thresholds.from_data() if thresholds is None else thresholds
    box = {"e_max": th.e_max, "de_max": th.de_max}
    gains = {"h": law.h, "kp": law.kp, "c": law.c, "reference": reference}
    qd0 = np.asarray(reference(np.array([0.0]))[0], float).reshape(-1)[:2]
    out = {
        "kp": law.kp, "h": law.h, "paper_lmi_status": paper_lmi_status, "lmi": lmi,
        "error_box": box,
        "condition18": condition18_grid(plant, **gains, **box),
        "reaching": reaching_lp(plant, **gains, **box),
        "gravity_torque": dataclasses.replace(plant, gravity=9.81).gravity_torque(qd0),
        "condition18_runs": None, "condition18_peak": None, "reaching_times": None,
    }
    if digital is not None:
        out.update(ledger_extras(plant, law, digital))
    if batch is not None:
        out["condition18_runs"] = condition18_runs(batch)
        idx = {s: batch.index("proposed", s) for s in _NOISE_FREE}
        peak = np.max([np.abs(batch.ddq[i]).max(axis=0) for i in idx.values()], axis=0)
        dmax = max(abs(batch.rows[i].scenario.disturbance_amplitude) for i in idx.values())
        out["condition18_peak"] = condition18_grid(plant, **gains, **box, ddq_max=peak,
                                                   d_max=(dmax, dmax))
        out["reaching_times"] = {
            s: reaching_time(batch.t, sliding_derivative(batch.e[i], batch.de[i], batch.dde[i],
                                                         law.c)[0], law.phi)
            for s, i in idx.items()}
    return out
