"""The evidence of the claims ledger: the runs it measures and the measurements made on them.

:func:`ledger_runs` simulates the section 6 batch over noise realisations and RK4 steps (and the
model-free arms of :func:`model_free_arms`) and wraps each run as an
:class:`~ptsmc.audit.ledger.Evidence`; :func:`design_evidence` computes the ingredients of the
design claims (Theorem 1's condition (18), the reaching LP). :func:`filtered_variation` (the
chattering index through a first-order actuator) and :func:`recovery_time` are the two
measurements the ledger makes on recorded trajectories beyond the kernel's metrics.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from ptsmc.audit.ledger import Evidence, RunView, Thresholds
from ptsmc.problem.controllers import COMPARED
from ptsmc.problem.scenario import SCENARIO_NAMES
from ptsmc.simulation.metrics import METRIC_NAMES

__all__ = [
    "filtered_variation",
    "recovery_time",
    "model_free_arms",
    "ledger_runs",
    "design_evidence",
]


def filtered_variation(tau, dt: float, bandwidth: float) -> np.ndarray:
    r"""Total variation per second of the torque through a first-order actuator (``chattering_bw``).

    ``y' = (tau - y) / T_a``, ``T_a = 1 / (2 pi f_a)``, ``y(0) = tau(0)``, integrated exactly with
    ``tau`` held at its sample over each step: ``y_{k+1} = tau_k + (y_k - tau_k) exp(-dt / T_a)``;
    the index is ``sum_k |y_{k+1} - y_k| / (K dt)`` [N m/s]. A torque much slower than f_a scores
    its total variation per second (the old index); one that switches between +-K faster than f_a
    scores about ``2 K / T_a``, independent of the step.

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
    """
    tau = np.asarray(tau, dtype=float)
    if tau.ndim < 2 or tau.shape[-1] != 2 or tau.shape[-2] < 2:
        raise ValueError(f"tau must have shape (..., K + 1, 2) with K >= 1, got {tau.shape}")
    if not np.all(np.isfinite(tau)):
        raise ValueError("tau must be finite")
    for name, v in (("dt", dt), ("bandwidth", bandwidth)):
        if isinstance(v, bool) or not isinstance(v, (int, float, np.floating)) \
                or not math.isfinite(v) or v <= 0:
            raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
    a = math.exp(-dt * 2.0 * math.pi * bandwidth)
    flat = np.ascontiguousarray(tau.reshape(-1, tau.shape[-2], 2))
    tv = _filtered_tv(flat, a)
    return tv.reshape(tau.shape[:-2] + (2,)) / (dt * (tau.shape[-2] - 1))


def _filtered_tv(tau, a):
    """Sum of |y_{k+1} - y_k| of the actuator filter per (row, joint); ``tau`` (n, T, J).

    The recurrence runs along time, vectorised over rows and joints, with the arithmetic of the
    docstring of :func:`filtered_variation` in that order (``tau_k + (y_k - tau_k) a``).
    """
    y = tau[:, 0, :].copy()
    tv = np.zeros_like(y)
    for k in range(tau.shape[1] - 1):
        tk = tau[:, k, :]
        y_new = tk + (y - tk) * a
        tv += np.abs(y_new - y)
        y = y_new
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
    payloads of 0.5 and 1 kg at the tip (this point-mass model: added to m2); the arm in a
    vertical plane (gravity 9.81 m/s^2, angles from the horizontal). The paper tested +10 % in a
    horizontal plane only. The controllers are not told: CTC and SMC keep their nominal model.

    Parameters
    ----------
    plant : Plant
        The nominal arm.

    Returns
    -------
    dict
        Name -> Plant, ``"nominal"`` first.
    """
    import dataclasses

    arms = {"nominal": plant}
    for s in (0.5, 0.7, 1.3, 1.5):
        arms[f"mass x{s:g}"] = plant.perturbed(mass_scale=s)
    for s in (0.5, 0.7, 1.3, 1.5):
        arms[f"length x{s:g}"] = plant.perturbed(length_scale=s)
    for kg in (0.5, 1.0):
        arms[f"payload {kg:g} kg"] = dataclasses.replace(plant, m2=plant.m2 + kg)
    if hasattr(plant, "gravity"):
        arms["vertical plane"] = dataclasses.replace(plant, gravity=9.81)
    return arms


def ledger_runs(plant, controllers: Mapping, scenarios: Mapping, *, n_seeds: int = 5,
                seed: int = 0, dt: float = 1e-3, refinements: Sequence[int] = (1, 2, 4),
                arms: Mapping | None = None, thresholds: Thresholds | None = None
                ) -> list[Evidence]:
    """Simulate everything the ledger measures: one ``simulate`` call per step and experiment.

    Parameters
    ----------
    plant : Plant
        The nominal arm (Table 2).
    controllers : mapping
        Name -> Controller, with ``proposed``, ``ctc``, ``smc``, ``pdsmc`` (model-based ones keep
        their nominal model).
    scenarios : mapping
        Name -> Scenario, with ``nominal``, ``uncertainty``, ``noise``, ``disturbance``
        (:data:`~ptsmc.problem.scenario.SCENARIO_NAMES`; any other is not run, e.g. the
        whole ``Dataset.scenarios``, but pass ``Dataset.paper_scenarios``).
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
        skips it. Its step is ``min(dt, auto_step)`` / r (lighter arms are stiffer).
    thresholds : Thresholds, optional
        For the actuator bandwidth of ``chattering_bw``.

    Returns
    -------
    list of Evidence
        Ordered by step (largest first), then realisation; the first is the reference run.
    """
    from ptsmc.simulation.rows import Row
    from ptsmc.simulation.simulate import simulate
    from ptsmc.simulation.steps import auto_step

    th = Thresholds() if thresholds is None else thresholds
    if isinstance(n_seeds, bool) or not isinstance(n_seeds, (int, np.integer)) or n_seeds < 1:
        raise ValueError(f"n_seeds must be an integer >= 1, got {n_seeds!r}")
    refs = list(refinements)
    if not refs or len(set(refs)) != len(refs) or any(
            isinstance(r, bool) or not isinstance(r, (int, np.integer)) or r < 1 for r in refs):
        raise ValueError(f"refinements must be distinct integers >= 1, got {refinements!r}")
    refs = sorted(refs)
    missing = [c for c in COMPARED if c not in controllers]
    missing += [s for s in SCENARIO_NAMES if s not in scenarios]
    if missing:
        raise ValueError(f"ledger_runs needs {', '.join(missing)}")
    rows, labels = [], []
    for c in COMPARED:
        for s in ("nominal", "uncertainty", "disturbance"):
            sc = scenarios[s]
            rows.append(Row(sc.true_plant(plant), controllers[c], sc))
            labels.append((c, s, None))
        for k in range(int(n_seeds)):
            sc = scenarios["noise"]
            rows.append(Row(sc.true_plant(plant), controllers[c], sc, noise_stream=k))
            labels.append((c, "noise", k))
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
        if arms and n < 2:   # RMS is not step-sensitive: the experiment runs at dt and dt/2
            ra = simulate(arm_rows, dt=dt_arms / r, record_every=0, on_failure="nan")
            arm_view = _view(ra, np.arange(len(arm_rows)), arm_labels, 0,
                             np.full((len(arm_rows), 2), np.nan))
        for k in range(int(n_seeds)):
            idx = np.array([i for i, (_, _, st) in enumerate(labels) if st is None or st == k])
            out.append(Evidence(_view(res, idx, [labels[i][:2] for i in idx], k, bw, e_all),
                                arm_view))
    return out


def design_evidence(plant, law, reference, *, paper_lmi_status: str | None = None,
                    batch=None) -> dict:
    """Compute the ingredients of the design claims (kp_from_lmi, h_satisfies_18, h_reaches, 1 kHz).

    Parameters
    ----------
    plant : Plant
    law : ProposedController
        The law of eq. (8) with ``kp``, ``h``, ``c``.
    reference : Reference
    paper_lmi_status : str, optional
    batch : SimulationResult, optional
        For the a-posteriori reading of (18) (:func:`ptsmc.analysis.theorem1.condition18_runs`).

    Returns
    -------
    dict
        ``kp``, ``paper_lmi_status``, ``condition18``, ``reaching``, ``condition18_runs`` and the
        1 kHz row's ingredient (:func:`ptsmc.audit.claims_digital.ledger_extras`): the
        ``extras`` of :func:`build_ledger`.
    """
    from ptsmc.analysis.theorem1 import condition18_grid, condition18_runs, reaching_lp
    from ptsmc.audit.claims_digital import ledger_extras

    return {
        **ledger_extras(plant, law),
        "kp": law.kp, "paper_lmi_status": paper_lmi_status,
        "condition18": condition18_grid(plant, h=law.h, kp=law.kp, c=law.c, reference=reference),
        "reaching": reaching_lp(plant, h=law.h, kp=law.kp, c=law.c, reference=reference),
        "condition18_runs": None if batch is None else condition18_runs(batch),
    }
