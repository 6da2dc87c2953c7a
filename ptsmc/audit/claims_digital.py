"""The extension finding "the gains of Remark 3 on a sampled controller" and its ingredient.

The paper's controller is continuous-time and makes no claim about sampling. The controller it
would run on is the ``[digital]`` scenario of ``data/scenarios.toml`` (its ``control_period``
and ``control_delay`` are the one source of the rate and the delay). :func:`ledger_extras`
computes, with :mod:`ptsmc.analysis.digital`, what decides stability of the ZOH-sampled
boundary-layer loop there: the lowest stable sample rate without and with the scenario's
delay, the spectral radius and its two parts (the slow sliding pole ``e^(-c T)``, present at
any rate, and the fast pole that the rate limit is about). :data:`LEDGER_CLAIM` judges it, as a
finding of kind ``"extension"`` (:func:`ptsmc.audit.claims.paper_registry` lists it apart).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ptsmc._util.validate import finite_vector, instance
from ptsmc.analysis.digital import Q2_GRID, discrete_poles, largest_stable_period, spectral_radii
from ptsmc.audit.ledger import ClaimSpec, Comparison
from ptsmc.errors import InputError, InputTypeError
from ptsmc.problem.controllers import ProposedController
from ptsmc.problem.plant import Plant
from ptsmc.problem.scenario import Scenario

__all__ = [
    "LEDGER_KEY",
    "ledger_extras",
    "LEDGER_CLAIM",
]

#: the key of the ledger's ingredient (``paper_ledger(..., extras=ledger_extras(...))``)
LEDGER_KEY = "digital_rate"


def ledger_extras(plant: Plant, controller: ProposedController, scenario: Scenario,
                  q2_grid: Sequence[float] = Q2_GRID) -> dict[str, dict]:
    """Compute the ingredient of the finding "the gains of Remark 3 on a sampled controller".

    The sampled linear loop of the proposed law inside its boundary layer (eq. 8 as the PD
    ``(kp + h c/phi) e + (h/phi) e'``) with ZOH at the scenario's control period, worst over
    ``q2_grid``, without delay and with the scenario's computation delay.

    Parameters
    ----------
    plant : Plant
        The arm as it really is.
    controller : ProposedController
        Its linear region is :meth:`Controller.stiffness`.
    scenario : Scenario
        A sampled scenario (``control_period > 0``; the packaged ``[digital]``): its period and
        delay are the ones judged.
    q2_grid : sequence of float
        Elbow angles [rad].

    Returns
    -------
    dict
        ``{LEDGER_KEY: {...}}`` for ``paper_ledger(..., extras=...)``: ``rate`` [Hz], ``delay``
        [samples], ``radius`` (no delay, delay), ``lowest_rate`` (no delay, delay) [Hz],
        ``slow_pole`` and ``fast_pole`` (the largest modulus, over the grid, of the pole nearest
        to and farthest from z = 1, without delay), ``sliding_pole`` ``e^(-c_min T)`` (the
        pole of s = 0 sampled, which the slow pole approximates).

    Raises
    ------
    InputTypeError
        ``controller`` is not a ProposedController or ``scenario`` not a Scenario.
    InputError
        The scenario is not sampled, or its delay is 0 (nothing to compare with).
    """
    if not isinstance(controller, ProposedController):
        raise InputTypeError(f"controller must be a ProposedController, got "
                             f"{type(controller).__name__}")
    instance(scenario, Scenario, "scenario")
    if not scenario.sampled:
        raise InputError(f"scenario {scenario.name!r} must be sampled (control_period > 0), got "
                         f"control_period = {scenario.control_period!r}")
    if scenario.control_delay < 1:
        raise InputError(f"scenario {scenario.name!r} must have a computation delay "
                         f"(control_delay >= 1), got {scenario.control_delay!r}")
    grid = finite_vector(q2_grid, "q2_grid", "angles [rad]")
    T, delay = float(scenario.control_period), int(scenario.control_delay)
    radius = tuple(float(spectral_radii(plant, controller, [T], d, grid).max()) for d in (0, delay))
    lowest = tuple(largest_stable_period(plant, controller, d, grid).rate for d in (0, delay))
    slow = fast = 0.0
    for q2 in grid:
        z = discrete_poles(plant, controller, float(q2), T, 0)
        slow = max(slow, float(np.abs(z[np.argmin(np.abs(z - 1.0))])))
        fast = max(fast, float(np.abs(z[np.argmax(np.abs(z - 1.0))])))
    return {LEDGER_KEY: {"rate": 1.0 / T, "delay": delay, "radius": radius, "lowest_rate": lowest,
                         "slow_pole": slow, "sliding_pole": math.exp(-min(controller.c) * T),
                         "fast_pole": fast, "scenario": scenario.name}}


def _ledger_evaluate(ev, th):
    d = ev.need(LEDGER_KEY)
    return [Comparison(f"lowest stable rate without delay [Hz] vs {d['rate']:g} Hz",
                       d["lowest_rate"][0], "<", d["rate"]),
            Comparison(f"lowest stable rate with a {d['delay']}-sample delay [Hz] vs "
                       f"{d['rate']:g} Hz", d["lowest_rate"][1], "<", d["rate"])]


def _ledger_note(ev, th):
    d = ev.need(LEDGER_KEY)
    return (f"scenario [{d['scenario']}] of scenarios.toml. Without delay the period may grow "
            f"by {d['rate'] / d['lowest_rate'][0] - 1:.0%} before the loop turns unstable; the "
            f"spectral radius there, {d['radius'][0]:.3g}, is the slow pole of the sliding "
            f"motion (about e^(-c T) = {d['sliding_pole']:.3g}), present at any rate, while the "
            f"pole the rate limit is about sits at |z| = {d['fast_pole']:.2g}. With the delay "
            f"the radius is "
            f"{d['radius'][1]:.3g}: the linear loop inside the layer is unstable and the "
            f"saturated law settles into a limit cycle (notebook 08)")


#: the ledger row of the gains of Remark 3 on a 1 kHz controller
LEDGER_CLAIM = ClaimSpec(
    key="remark3_1khz", section="extension: Remark 3 on a sampled controller",
    claim="The gains of Remark 3 can run on the controller of the [digital] scenario (ZOH at "
          "its control_period, with its computation delay).",
    metric="lowest sample rate at which the ZOH-sampled boundary-layer loop is stable, worst "
           "over q2 in [0, pi] [Hz]",
    criterion=lambda th: "the lowest stable rate is below the controller's rate, without delay "
                         "and with the scenario's delay (ptsmc.analysis.digital, notebook 08)",
    evaluate=_ledger_evaluate, scope="design", kind="extension", note=_ledger_note)
