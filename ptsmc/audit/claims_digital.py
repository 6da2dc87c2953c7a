"""The ledger row "the gains of Remark 3 can be implemented at 1 kHz" and its ingredient.

:func:`ledger_extras` computes, with :mod:`ptsmc.analysis.digital`, the spectral radius of the
ZOH-sampled boundary-layer loop at the ledger's rate, without and with a one-sample delay;
:data:`LEDGER_CLAIM` judges it. :func:`ptsmc.audit.claims.paper_registry` puts the row last.
"""

from __future__ import annotations

from collections.abc import Sequence

from ptsmc._util.validate import finite_vector, positive_float
from ptsmc.analysis.digital import Q2_GRID, largest_stable_period, spectral_radii
from ptsmc.audit.ledger import ClaimSpec, Comparison
from ptsmc.errors import InputError
from ptsmc.problem.controllers import ProposedController
from ptsmc.problem.plant import Plant

__all__ = [
    "LEDGER_RATE",
    "LEDGER_KEY",
    "ledger_extras",
    "LEDGER_CLAIM",
]

#: the sample rate of "a usual controller" in the ledger's claim [Hz]
LEDGER_RATE = 1000.0


#: the key of the ledger's ingredient (``paper_ledger(..., extras=ledger_extras(...))``)
LEDGER_KEY = "digital_1khz"


def ledger_extras(plant: Plant, controller: ProposedController, rate: float = LEDGER_RATE,
                  q2_grid: Sequence[float] = Q2_GRID) -> dict[str, dict]:
    """Compute the ingredient of the ledger row "the gains of Remark 3 can be implemented at 1 kHz".

    The sampled linear loop of the proposed law inside its boundary layer (eq. 8 as the PD
    ``(kp + h c/phi) e + (h/phi) e'``) with ZOH at ``rate``, worst over ``q2_grid``, without and
    with a one-sample computation delay.

    Returns
    -------
    dict
        ``{LEDGER_KEY: {"rate", "radius": (no delay, delay), "lowest_rate": (no delay, delay)}}``
        for ``paper_ledger(..., extras=...)``.

    Parameters
    ----------
    plant : Plant
        The arm as it really is.
    controller : Controller
        Its linear region is :meth:`Controller.stiffness`.
    rate : float
        Sample rate [Hz] of the claim.
    q2_grid : sequence of float
        Elbow angles [rad].
    """
    if not isinstance(controller, ProposedController):
        raise InputError(f"controller must be a ProposedController, got "
                         f"{type(controller).__name__}")
    rate = positive_float(rate, "rate")
    grid = finite_vector(q2_grid, "q2_grid", "angles [rad]")
    radius = tuple(float(spectral_radii(plant, controller, [1.0 / rate], d, grid).max())
                   for d in (0, 1))
    lowest = tuple(largest_stable_period(plant, controller, d, grid).rate for d in (0, 1))
    return {LEDGER_KEY: {"rate": rate, "radius": radius, "lowest_rate": lowest}}


def _ledger_evaluate(ev, th):
    d = ev.need(LEDGER_KEY)
    return [Comparison(f"spectral radius at {d['rate']:g} Hz, no delay", d["radius"][0], "<", 1.0),
            Comparison(f"spectral radius at {d['rate']:g} Hz, one-sample delay", d["radius"][1],
                       "<", 1.0)]


#: the ledger row of the gains of Remark 3 on a 1 kHz controller
LEDGER_CLAIM = ClaimSpec(
    key="remark3_1khz", section="Remark 3",
    claim="The gains of Remark 3 can be implemented at 1 kHz (a sampled controller with "
          "zero-order hold; usually one sample of computation delay).",
    metric="spectral radius of the ZOH-sampled boundary-layer loop, worst over q2 in [0, pi] [-]",
    criterion=lambda th: "radius < 1 at 1 kHz without delay and with a one-sample delay "
                         "(ptsmc.analysis.digital, notebook 08)",
    evaluate=_ledger_evaluate, scope="design")
