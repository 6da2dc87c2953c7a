r"""The RK4 step: the default and the stability limit of each row's linearised closed loop.

Default step ``DEFAULT_DT = 1e-3`` s, chosen by the convergence study kept in
``tests/simulation/test_simulate.py``; inside the proposed law's boundary layer the loop is stiff
(eigenvalues near -1.6e3 1/s at q2 = 0), so RK4 is stable only below about 1.8 ms.
:func:`stable_step_limit` computes the limit for any row from the RK4 stability region
``|1 + z + z^2/2 + z^3/6 + z^4/24| <= 1``; :func:`ptsmc.simulation.simulate.simulate` refuses a
larger step.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ptsmc._util.validate import (
    MAX_STEPS,
)
from ptsmc.errors import InputError
from ptsmc.problem.linear import Q2_GRID, linear_loop
from ptsmc.simulation.rows import Row

__all__ = [
    "DEFAULT_DT",
    "MAX_STATE",
    "stable_step_limit",
    "stable_step_limits",
    "auto_step",
]

#: the RK4 step [s] of every run that does not name one
DEFAULT_DT = 1e-3
#: a state component beyond this magnitude counts as an explosion [rad, rad/s]: the row failed
MAX_STATE = 1e6


def _rk4_stable(z) -> np.ndarray:
    """``|R(z)| <= 1`` for the RK4 amplification factor R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24."""
    r = 1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z * (1.0 / 24.0))))
    return r.real * r.real + r.imag * r.imag <= 1.0 + 1e-12


def stable_step_limit(row: Row) -> float:
    """Largest RK4 step [s] for which the row's linearised closed loop is stable.

    The linear part of each law (``Controller.stiffness``: inside any boundary layer) gives
    ``e'' = -M(q)^-1 (Kp_eff e + (Kd_eff + V) e')`` (:func:`ptsmc.problem.linear.linear_loop`);
    its eigenvalues over :data:`ptsmc.problem.linear.Q2_GRID` (q2 in [0, pi]: M depends on cos q2
    only), scaled by dt, must lie in the RK4 stability region
    ``|1 + z + z^2/2 + z^3/6 + z^4/24| <= 1``. The limit is found by bisection (relative accuracy
    1e-4). It bounds the stiffness, not the accuracy. See :func:`stable_step_limits` for a batch.

    Parameters
    ----------
    row : Row
        The closed loop.

    Returns
    -------
    float
        [s]; ``inf`` when no step is unstable (e.g. the free arm).
    """
    return float(stable_step_limits([row])[0])


def stable_step_limits(rows: Sequence[Row]) -> np.ndarray:
    """Return :func:`stable_step_limit` of every row, vectorised over the distinct rows.

    Parameters
    ----------
    rows : sequence of Row
        The closed loops.

    Returns
    -------
    ndarray, shape (N,)
        [s].
    """
    keys: dict = {}
    index = np.empty(len(rows), np.int64)
    for i, r in enumerate(rows):
        index[i] = keys.setdefault((r.plant, r.controller), len(keys))
    A = np.zeros((len(keys), Q2_GRID.size, 4, 4))
    for k, (plant, ctrl) in enumerate(keys):
        A[k] = linear_loop(plant, ctrl, Q2_GRID)
    lam = np.linalg.eigvals(A).reshape(len(keys), -1)
    lam = np.where(np.abs(lam) > 1e-12, lam, 0.0)
    big = np.abs(lam).max(axis=1)
    limit = np.full(len(keys), math.inf)
    live = big > 0
    lam, big = lam[live], big[live]
    hi = 10.0 / big
    lo = np.zeros_like(hi)
    unbounded = np.all(_rk4_stable(lam * hi[:, None]), axis=1)
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        ok = np.all(_rk4_stable(lam * mid[:, None]), axis=1)
        lo = np.where(ok, mid, lo)
        hi = np.where(ok, hi, mid)
        if np.all(hi - lo < 1e-4 * hi):
            break
    out = np.where(unbounded, np.where(np.all(lam.real >= 0, axis=1), math.inf, 10.0 / big), lo)
    limit[live] = out
    return limit[index]


def auto_step(rows: Sequence[Row], duration: float, margin: float = 0.8) -> float:
    """Choose the RK4 step for rows that may be stiffer than the default: ``DEFAULT_DT / 2**k``.

    ``DEFAULT_DT`` when every row's :func:`stable_step_limits` allows it; otherwise the smallest
    k >= 1 with ``dt <= margin x`` the stiffest row's limit (a stiff boundary layer, large h / phi,
    needs a finer step). Halving keeps every 1 ms grid point on the grid.

    Parameters
    ----------
    rows : sequence of Row
        The closed loops.
    duration : float
        Simulated time [s].
    margin : float
        Fraction of the stiffest row's stability limit the step may use.

    Returns
    -------
    float
        The step [s].

    Raises
    ------
    InputError
        The step needs more than ``MAX_STEPS`` steps over ``duration``.
    """
    limits = stable_step_limits(rows)
    lim = float(limits.min())
    k = 0 if DEFAULT_DT <= lim else math.ceil(math.log2(DEFAULT_DT / (margin * lim)))
    dt = DEFAULT_DT / 2**k
    if duration / dt > MAX_STEPS:
        raise InputError(f"the stiffest row ({rows[int(np.argmin(limits))].label}) "
                         f"needs dt < {lim:.3g} s: more than {MAX_STEPS:,} RK4 steps over "
                         f"{duration:g} s; lower h or raise phi")
    return dt
