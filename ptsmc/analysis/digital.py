r"""The laws on a digital controller: zero-order hold, a one-sample computation delay, the z-plane.

The paper simulates continuous-time controllers with exact velocities. A real controller samples
the joints every ``T`` seconds, computes the law, and holds the torque until the next sample
(zero-order hold, ZOH); often the torque computed from the sample at ``t_k`` is only applied at
``t_{k+1}`` (a one-sample computation delay). This module asks, for each law's *linear region*
(inside any boundary layer, :meth:`ptsmc.problem.controllers.Controller.stiffness`), at which
sample periods the sampled loop stays stable.

The linearised arm (eq. 1 about a point of the trajectory with q2 frozen, velocities small, the
viscous friction V kept, the Coulomb friction and N(q, q') dropped) in the deviation state
``x = (q, q')`` is

.. math::  \dot x = A x + B \tau, \qquad A = \begin{bmatrix} 0 & I \\ 0 & -M^{-1} V \end{bmatrix},
           \quad B = \begin{bmatrix} 0 \\ M^{-1} \end{bmatrix},

and every law's linear region is ``tau = -K x`` with ``K = [Kp_eff, Kd_eff]`` (``e = -q``; for the
proposed law, eq. 8 inside the layer, ``Kp_eff = kp + h c / phi``, ``Kd_eff = h / phi``).
Over one sample period with the torque held, the exact discretisation (ZOH) is
``x_{k+1} = F x_k + G u_k`` with ``F = e^{A T}``, ``G = \int_0^T e^{A s} ds B``
(python-control ``c2d(sys, T, "zoh")``). The loop is then

- no delay: ``u_k = -K x_k``, ``x_{k+1} = (F - G K) x_k``;
- one-sample delay: ``u_k = -K x_{k-1}``, so the torque being applied is a state,
  ``[x_{k+1}; u_k] = [[F, G], [-K, 0]] [x_k; u_{k-1}]``.

It is asymptotically stable when every pole (eigenvalue) lies strictly inside the unit circle of
the z-plane, i.e. the spectral radius is below 1. As ``T -> 0`` the poles tend to ``e^{lambda T}``
of the continuous loop (and, with the delay, two extra poles at ``z = 0``).

A hand rule explains the numbers: the fastest mode of a stiff PD is the velocity loop
``m z_{k+1} = m z_k - T kd z_k`` of the smallest inertia eigenvalue ``m``. Without delay its pole
``1 - a`` (``a = T kd / m``) leaves the unit circle at ``a = 2``; with the delay the poles of
``z^2 - z + a`` have modulus ``sqrt(a)`` and leave it at ``a = 1``, at the angle 60 degrees
(an oscillation at ``f_s / 6``). The delay halves the largest stable period.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import control as ct
import numpy as np

from ptsmc._util.validate import finite_vector, instance, number_array, positive_float
from ptsmc.errors import InfeasibleError, InputError, InputTypeError
from ptsmc.problem.controllers import Controller, ProposedController
from ptsmc.problem.linear import Q2_GRID, linear_loop, linearised_arm, zoh
from ptsmc.problem.plant import Plant
from ptsmc.problem.scenario import Scenario
from ptsmc.simulation.rows import Row
from ptsmc.simulation.simulate import simulate

__all__ = [
    "Q2_GRID",
    "StabilityLimit",
    "linear_plant",
    "feedback_gain",
    "discrete_closed_loop",
    "discrete_poles",
    "spectral_radius",
    "spectral_radii",
    "largest_stable_period",
    "stability_limits",
    "critical_gain_scale",
    "redesign_boundary_layer",
    "saturation_describing_function",
    "limit_cycle_prediction",
    "oscillation",
    "velocity_quantum",
    "sampled",
    "RateSweep",
    "rate_sweep",
    "limit_cycle_run",
    "simulated_limit",
    "worst_gain_margin",
    "compare_designs",
    "hardware_study",
]

#: relative accuracy of the bisections on the sample period and on phi
_SEARCH_RTOL = 1e-5
#: the period scan starts at 0.01 / |fastest continuous pole| and grows by this factor
_SCAN_RATIO = 1.25


# --------------------------------------------------------------------------------------------
# Validation
# --------------------------------------------------------------------------------------------


def _plant(plant) -> Plant:
    return instance(plant, Plant, "plant")


def _controller(controller) -> Controller:
    return instance(controller, Controller, "controller")


def _delay(delay) -> int:
    if isinstance(delay, bool) or not isinstance(delay, int | np.integer):
        raise InputTypeError(f"delay must be 0 or 1 (samples), got {delay!r}")
    if delay not in (0, 1):
        raise InputError(f"delay must be 0 or 1 (samples), got {delay!r}")
    return int(delay)


def _q2(q2) -> float:
    try:
        x = float(q2)
    except (TypeError, ValueError):
        raise InputTypeError(f"q2 must be a finite angle [rad], got {q2!r}") from None
    if isinstance(q2, bool) or not math.isfinite(x):
        raise InputError(f"q2 must be a finite angle [rad], got {q2!r}")
    return x


# --------------------------------------------------------------------------------------------
# The linearised loop, continuous and sampled
# --------------------------------------------------------------------------------------------


def linear_plant(plant: Plant, q2: float) -> ct.StateSpace:
    """Linearise the arm of eq. (1) at joint angle ``q2``; return a python-control system.

    State ``x = (q1, q2, q1', q2')`` (deviations [rad, rad/s]), input ``tau`` [N m], output ``x``:
    ``A = [[0, I], [0, -M^-1 V]]``, ``B = [0; M^-1]`` with M(q2) of eq. (66) and the viscous
    friction ``V = diag(v1, v2)`` of the plant (:func:`ptsmc.problem.linear.linearised_arm`).
    N(q, q') (quadratic in the velocities) and the Coulomb friction (not differentiable at rest)
    are left out.

    Parameters
    ----------
    plant : Plant
        The arm as it really is.
    q2 : float
        Elbow angle [rad] at which M is frozen.

    Returns
    -------
    control.StateSpace
        Continuous-time, 4 states, 2 inputs, 4 outputs.
    """
    A, B = linearised_arm(_plant(plant), _q2(q2))
    return ct.ss(A, B, np.eye(4), np.zeros((4, 2)))


def feedback_gain(controller: Controller, q2: float) -> np.ndarray:
    """``K = [Kp_eff, Kd_eff]`` (2 x 4) of the law's linear region, ``tau = -K x`` (eq. 8 in the layer).

    From :meth:`Controller.stiffness` (the proposed law: ``kp + h c / phi`` and ``h / phi``;
    CTC, SMC: their nominal M^(q2) times their gains; PD-SMC: its PD part, the sgn term is not
    linear in any neighbourhood of s = 0).

    Parameters
    ----------
    controller : Controller
        Its linear region is :meth:`Controller.stiffness`.
    q2 : float
        Elbow angle [rad].

    Returns
    -------
    ndarray, shape (2, 4)
        ``[Kp_eff, Kd_eff]`` [N m/rad, N m s/rad].
    """
    controller, q2 = _controller(controller), _q2(q2)
    kp, kd = controller.stiffness(q2)
    return np.hstack([np.asarray(kp, float), np.asarray(kd, float)])


def discrete_closed_loop(plant: Plant, controller: Controller, q2: float, period: float,
                         delay: int = 0) -> np.ndarray:
    """Build the sampled closed loop's state matrix: ZOH discretisation and the law's linear region.

    ``F, G`` from :func:`ptsmc.problem.linear.zoh` of :func:`linear_plant` (the matrices of
    ``control.c2d(linear_plant(plant, q2), period, "zoh")``); with ``delay = 0``
    the loop is ``F - G K`` (4 x 4); with ``delay = 1`` (the torque computed from the sample at
    t_k is applied on [t_{k+1}, t_{k+2})) it is ``[[F, G], [-K, 0]]`` (6 x 6) in the state
    ``[x_k; u_{k-1}]``.

    Parameters
    ----------
    plant : Plant
    controller : Controller
    q2 : float
        Elbow angle [rad].
    period : float
        Sample period T [s], > 0.
    delay : {0, 1}
        Computation delay [samples].

    Returns
    -------
    ndarray, shape (4, 4) or (6, 6)
    """
    period, delay = positive_float(period, "period"), _delay(delay)
    K = feedback_gain(controller, q2)
    F, G = zoh(*linearised_arm(_plant(plant), _q2(q2)), period)
    if delay == 0:
        return F - G @ K
    return np.block([[F, G], [-K, np.zeros((2, 2))]])


def discrete_poles(plant: Plant, controller: Controller, q2: float, period: float,
                   delay: int = 0) -> np.ndarray:
    """Poles (z-plane) of :func:`discrete_closed_loop`, by python-control (``ss(...).poles()``).

    Parameters
    ----------
    plant : Plant
        The arm as it really is.
    controller : Controller
        Its linear region is :meth:`Controller.stiffness`.
    q2 : float
        Elbow angle [rad].
    period : float
        Sample period T [s], > 0.
    delay : {0, 1}
        Computation delay [samples].

    Returns
    -------
    ndarray of complex
        The poles (4 without delay, 6 with).
    """
    Acl = discrete_closed_loop(plant, controller, q2, period, delay)
    n = Acl.shape[0]
    sys = ct.ss(Acl, np.zeros((n, 1)), np.zeros((1, n)), np.zeros((1, 1)), positive_float(period, "period"))
    return np.asarray(sys.poles())


def spectral_radius(plant: Plant, controller: Controller, q2: float, period: float,
                    delay: int = 0) -> float:
    """Largest pole modulus of the sampled loop; below 1 means asymptotically stable.

    Parameters
    ----------
    plant : Plant
        The arm as it really is.
    controller : Controller
        Its linear region is :meth:`Controller.stiffness`.
    q2 : float
        Elbow angle [rad].
    period : float
        Sample period T [s], > 0.
    delay : {0, 1}
        Computation delay [samples].

    Returns
    -------
    float
        max |z| over the poles.
    """
    return float(np.max(np.abs(np.linalg.eigvals(
        discrete_closed_loop(plant, controller, q2, period, delay)))))


def spectral_radii(plant: Plant, controller: Controller, periods, delay: int = 0,
                   q2_grid: Sequence[float] = Q2_GRID) -> np.ndarray:
    """Spectral radius of the sampled loop for every period and angle, shape (P, Q).

    The same loop as :func:`discrete_closed_loop`, batched over the angles.

    Parameters
    ----------
    plant : Plant
    controller : Controller
    periods : array_like, shape (P,)
        Sample periods [s], > 0.
    delay : {0, 1}
        Computation delay [samples].
    q2_grid : sequence of float
        Elbow angles [rad].

    Returns
    -------
    ndarray, shape (P, Q)
        Per period and angle.

    Raises
    ------
    InputTypeError
        ``periods`` not numbers (a string, a bool, None), or a wrong plant or controller.
    InputError
        A period not positive and finite, an empty grid, or a delay other than 0 or 1.
    """
    plant, controller, delay = _plant(plant), _controller(controller), _delay(delay)
    grid = finite_vector(q2_grid, "q2_grid", "angles [rad]")
    T = number_array(periods, "periods", "numbers (sample periods [s])").reshape(-1)
    if T.size == 0 or not np.all(np.isfinite(T)) or np.any(T <= 0):
        raise InputError(f"periods must be positive finite sample periods [s], got {T.tolist()}")
    K = _gains(controller, grid)
    arm = linearised_arm(plant, grid)
    return np.stack([_radius(_loop(*zoh(*arm, t), K, delay)) for t in T])


# Batched internals (every angle of a grid at once): the ZOH of the linearised arm is
# ptsmc.problem.linear.zoh of ptsmc.problem.linear.linearised_arm, batched over the angles.


def _gains(controller: Controller, grid: np.ndarray, scale=1.0, keep=None) -> np.ndarray:
    """K (n, 2, 4) at every angle; ``keep + scale (K - keep)`` when scaled."""
    kp, kd = controller.stiffness(grid)
    K = np.concatenate([np.asarray(kp, float), np.asarray(kd, float)], -1)
    if keep is None:
        keep = np.zeros_like(K)
    return keep + np.asarray(scale, float).reshape(-1, 1, 1) * (K - keep)


def _loop(F: np.ndarray, G: np.ndarray, K: np.ndarray, delay: int) -> np.ndarray:
    if delay == 0:
        return F - G @ K
    n = F.shape[0]
    out = np.zeros((n, 6, 6))
    out[:, :4, :4] = F
    out[:, :4, 4:] = G
    out[:, 4:, :4] = -K
    return out


def _radius(A: np.ndarray) -> np.ndarray:
    return np.max(np.abs(np.linalg.eigvals(A)), axis=-1)


# --------------------------------------------------------------------------------------------
# The largest stable period
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class StabilityLimit:
    """The largest sample period at which a law's sampled linear loop is stable, over q2.

    Attributes
    ----------
    controller : str
        The controller's name.
    delay : int
        Computation delay [samples].
    period : float
        Worst case over ``q2_grid``: every period in (0, ``period``) is stable at every q2 of the
        grid [s].
    q2 : float
        The grid angle [rad] of the worst case.
    periods : ndarray
        The limit at each angle of ``q2_grid`` [s].
    q2_grid : ndarray
        Elbow angles [rad].
    """

    controller: str
    delay: int
    period: float
    q2: float
    periods: np.ndarray
    q2_grid: np.ndarray

    @property
    def rate(self) -> float:
        """The lowest stable sample rate 1 / period [Hz]."""
        return 1.0 / self.period


def largest_stable_period(plant: Plant, controller: Controller, delay: int = 0,
                          q2_grid: Sequence[float] = Q2_GRID) -> StabilityLimit:
    """Find the largest sample period at which the law's sampled linear loop is stable, over q2.

    At every angle of ``q2_grid`` the spectral radius of :func:`discrete_closed_loop` is scanned
    upward from ``T = 0.1 / |fastest continuous pole|`` (factor 1.25; the radius there is checked
    to be below 1) to its first value >= 1, and the crossing is bisected to a relative 1e-5.
    So every period from ``T = 0.1 / |fastest pole|`` up to the limit is stable at that angle
    (longer ones may regain stability in windows; they are not counted). An angle still stable
    at ``1000 / |fastest pole|`` gets ``inf``.

    Parameters
    ----------
    plant : Plant
        The arm as it really is.
    controller : Controller
        Its linear region is :meth:`Controller.stiffness`.
    delay : {0, 1}
        Computation delay [samples].
    q2_grid : sequence of float
        Elbow angles [rad]; default 0..pi in 5 degree steps (M depends on cos q2 only).

    Returns
    -------
    StabilityLimit

    Raises
    ------
    InfeasibleError
        The continuous linear loop is not asymptotically stable (e.g. the zero controller).
    """
    plant, controller, delay = _plant(plant), _controller(controller), _delay(delay)
    grid = finite_vector(q2_grid, "q2_grid", "angles [rad]")
    fast = np.empty(grid.size)
    for i, q2 in enumerate(grid):
        lam = np.linalg.eigvals(linear_loop(plant, controller, q2))
        if np.max(lam.real) >= 0.0:
            raise InfeasibleError(
                f"{controller.name}: the continuous linear loop at q2 = {q2:.4g} rad is not "
                f"asymptotically stable (largest real part of its poles {np.max(lam.real):.3g} "
                "1/s); no sample period makes the sampled loop stable")
        fast[i] = np.max(np.abs(lam))
    K = _gains(controller, grid)
    arm = linearised_arm(plant, grid)

    def rho(T):
        return _radius(_loop(*zoh(*arm, T), K, delay))

    T = 0.1 / fast
    r = rho(T)
    if np.any(r >= 1.0):
        i = int(np.argmax(r >= 1.0))
        raise InfeasibleError(f"{controller.name}: the sampled loop at q2 = {grid[i]:.4g} rad is "
                              f"unstable already at T = {T[i]:.3g} s (0.1 / |fastest pole|)")
    lo, hi = T.copy(), np.full(grid.size, np.inf)
    unbounded = np.zeros(grid.size, bool)
    while True:
        live = ~np.isfinite(hi)
        if not live.any():
            break
        T = np.where(live, lo * _SCAN_RATIO, lo)
        bad = rho(T) >= 1.0
        hi = np.where(live & bad, T, hi)
        lo = np.where(live & ~bad, T, lo)
        runaway = live & ~bad & (lo > 1e3 / fast)
        unbounded |= runaway
        hi = np.where(runaway, lo, hi)  # stable up to 1000 / |fastest pole|: no limit found
    while np.any(hi - lo > _SEARCH_RTOL * hi):
        mid = 0.5 * (lo + hi)
        bad = rho(mid) >= 1.0
        hi = np.where(bad, mid, hi)
        lo = np.where(bad, lo, mid)
    lo[unbounded] = np.inf
    i = int(np.argmin(lo))
    return StabilityLimit(controller.name, delay, float(lo[i]), float(grid[i]), lo, grid)


def stability_limits(plant: Plant, controllers: Mapping[str, Controller] | Sequence[Controller],
                     delays: Sequence[int] = (0, 1),
                     q2_grid: Sequence[float] = Q2_GRID) -> list[StabilityLimit]:
    """:func:`largest_stable_period` for every controller and delay (controller-major order).

    Parameters
    ----------
    plant : Plant
        The arm as it really is.
    controllers : mapping name -> Controller, or sequence of Controller
        The laws.
    delays : sequence of {0, 1}
        Computation delays [samples].
    q2_grid : sequence of float
        Elbow angles [rad].

    Returns
    -------
    list of StabilityLimit
        Controller-major, one per (controller, delay).
    """
    ctrls = list(controllers.values()) if isinstance(controllers, Mapping) else list(controllers)
    return [largest_stable_period(plant, c, d, q2_grid) for c in ctrls for d in delays]


# --------------------------------------------------------------------------------------------
# Redesign: a boundary layer chosen for a stated rate
# --------------------------------------------------------------------------------------------


def _sliding_keep(controller: ProposedController, n: int) -> np.ndarray:
    """Return the kp part of the proposed law's K (what the saturation leaves), (n, 2, 4)."""
    keep = np.zeros((n, 2, 4))
    keep[:, :, :2] = np.diag(controller.kp)
    return keep


def critical_gain_scale(plant: Plant, controller: Controller, q2: float, period: float,
                        delay: int = 0, *, sliding_only: bool = False) -> float:
    """Find the factor on the linear-region gain that puts the sampled loop on the unit circle.

    ``kappa`` such that ``K -> kappa K`` puts the largest pole on ``|z| = 1`` (the gain margin of
    the sampled loop when ``kappa > 1``). With ``sliding_only`` (proposed law) only the sliding
    term ``h sat(s / phi)``'s part of K is scaled and ``kp`` kept: what the saturation's
    describing function does when s leaves the layer. Bisection to a relative 1e-5; ``inf``
    if no factor up to 1e9 destabilises the loop.

    Parameters
    ----------
    plant : Plant
        The arm as it really is.
    controller : Controller
        Its linear region is :meth:`Controller.stiffness`.
    q2 : float
        Elbow angle [rad].
    period : float
        Sample period T [s], > 0.
    delay : {0, 1}
        Computation delay [samples].
    sliding_only : bool
        Scale only the sliding term's part of K (ProposedController).

    Returns
    -------
    float
        kappa (inf if no factor up to 1e9 destabilises the loop).
    """
    plant, controller = _plant(plant), _controller(controller)
    q2, period, delay = _q2(q2), positive_float(period, "period"), _delay(delay)
    grid = np.array([q2])
    keep = None
    if sliding_only:
        if not isinstance(controller, ProposedController):
            raise InputError("sliding_only needs a ProposedController")
        keep = _sliding_keep(controller, 1)
    F, G = zoh(*linearised_arm(plant, grid), period)

    def unstable(k):
        return bool(_radius(_loop(F, G, _gains(controller, grid, k, keep), delay))[0] >= 1.0)

    if unstable(1e-9):
        raise InfeasibleError(f"{controller.name}: the sampled loop at T = {period:g} s is "
                              "unstable even with a vanishing gain")
    lo, hi = 1e-9, 1.0
    while not unstable(hi):
        lo, hi = hi, 2.0 * hi
        if hi > 1e9:
            return math.inf
    while hi - lo > _SEARCH_RTOL * hi:
        mid = 0.5 * (lo + hi)
        if unstable(mid):
            hi = mid
        else:
            lo = mid
    return lo


def redesign_boundary_layer(plant: Plant, controller: ProposedController, period: float,
                            delay: int = 1, gain_margin: float = 2.0,
                            q2_grid: Sequence[float] = Q2_GRID) -> ProposedController:
    """Give the proposed law (eq. 8) the thinnest boundary layer implementable at a stated rate.

    Rule: keep kp, h and c (h is the switching gain Theorem 1 needs outside the layer); choose
    the smallest ``phi`` for which the sampled linear loop, with every gain of its linear region
    multiplied by ``gain_margin``, is stable at ``period`` with ``delay``, at every angle of
    ``q2_grid``. ``gain_margin = 2`` is the classical 6 dB; ``gain_margin = 1`` gives the
    stability boundary itself. Widening the layer lowers ``Kd_eff = h / phi`` and
    ``Kp_eff = kp + h c / phi``: it costs tracking accuracy, which the notebook measures.

    Parameters
    ----------
    plant : Plant
    controller : ProposedController
        The gains to keep (kp, h, c); its phi is the starting point of the search.
    period : float
        Sample period [s].
    delay : {0, 1}
        Computation delay [samples].
    gain_margin : float
        >= 1.
    q2_grid : sequence of float
        Elbow angles [rad].

    Returns
    -------
    ProposedController
        With the new phi (relative accuracy 1e-5); the input itself if it already complies.
    """
    plant = _plant(plant)
    if not isinstance(controller, ProposedController):
        raise InputTypeError(f"controller must be a ProposedController, got "
                         f"{type(controller).__name__}")
    period, delay = positive_float(period, "period"), _delay(delay)
    gain_margin = positive_float(gain_margin, "gain_margin")
    if gain_margin < 1.0:
        raise InputError(f"gain_margin must be >= 1, got {gain_margin!r}")
    grid = finite_vector(q2_grid, "q2_grid", "angles [rad]")
    F, G = zoh(*linearised_arm(plant, grid), period)

    def complies(phi):
        c = dataclasses.replace(controller, phi=phi)
        return bool(np.all(_radius(_loop(F, G, _gains(c, grid, gain_margin), delay)) < 1.0))

    if complies(controller.phi):
        return controller
    lo, hi = controller.phi, controller.phi * _SCAN_RATIO
    while not complies(hi):
        lo, hi = hi, hi * _SCAN_RATIO
        if hi > 1e6 * controller.phi:
            raise InfeasibleError(f"no boundary layer up to phi = {hi:.3g} rad/s makes the law "
                                  f"stable at T = {period:g} s with delay {delay}")
    while hi - lo > _SEARCH_RTOL * hi:
        mid = 0.5 * (lo + hi)
        if complies(mid):
            hi = mid
        else:
            lo = mid
    return dataclasses.replace(controller, phi=hi)


# --------------------------------------------------------------------------------------------
# What the nonlinear law does where the linear loop is unstable
# --------------------------------------------------------------------------------------------


def saturation_describing_function(amplitude) -> np.ndarray:
    """Evaluate the describing function of ``sat(x)`` (unit slope and limit) for a sine's amplitude.

    ``N(a) = 1`` for ``a <= 1``, else ``(2 / pi) (asin(1/a) + (1/a) sqrt(1 - 1/a^2))``: the
    equivalent gain of the saturation on the first harmonic.

    Parameters
    ----------
    amplitude : array_like
        Amplitude of the sine at the input, relative to the saturation's corner, > 0.

    Returns
    -------
    ndarray
        N(a), in (0, 1].

    Raises
    ------
    InputTypeError
        ``amplitude`` not numbers (a string, a bool, None).
    InputError
        An amplitude not positive and finite.
    """
    a = number_array(amplitude, "amplitude", "a number or an array of numbers")
    if not np.all(np.isfinite(a)) or np.any(a <= 0):
        raise InputError(f"amplitude must be positive and finite, got {a.tolist()}")
    r = np.minimum(1.0, 1.0 / a)
    return (2.0 / math.pi) * (np.arcsin(r) + r * np.sqrt(1.0 - r * r))


def limit_cycle_prediction(plant: Plant, controller: ProposedController, q2: float,
                           period: float, delay: int = 1) -> dict[str, float]:
    """Describing-function estimate of the proposed law's limit cycle on an unstable sampled loop.

    Where the sampled linear loop (inside the layer) is unstable, s grows until it leaves the
    boundary layer, and sat(s / phi) then acts on the first harmonic as the smaller gain
    ``N(a / phi) h / phi``. The oscillation settles where that gain puts the loop on the unit
    circle: ``N = kappa`` of :func:`critical_gain_scale` (sliding term only). Its frequency is
    the angle of the critical pole times ``f_s / (2 pi)``. Both joints are assumed to see the same
    equivalent gain (an approximation the notebook checks against the simulation).

    Returns
    -------
    dict
        ``kappa`` (critical scale, < 1 where the loop is unstable), ``frequency`` [Hz] and
        ``s_amplitude`` [rad/s] (amplitude a of s at which N(a / phi) = kappa; NaN if the loop
        is stable, kappa >= 1).

    Parameters
    ----------
    plant : Plant
        The arm as it really is.
    controller : Controller
        Its linear region is :meth:`Controller.stiffness`.
    q2 : float
        Elbow angle [rad].
    period : float
        Sample period T [s], > 0.
    delay : {0, 1}
        Computation delay [samples].
    """
    if not isinstance(controller, ProposedController):
        raise InputTypeError(f"controller must be a ProposedController, got "
                         f"{type(controller).__name__}")
    kappa = critical_gain_scale(plant, controller, q2, period, delay, sliding_only=True)
    grid = np.array([_q2(q2)])
    K = _gains(controller, grid, min(kappa, 1.0), _sliding_keep(controller, 1))
    z = np.linalg.eigvals(_loop(*zoh(*linearised_arm(plant, grid), period), K, delay))[0]
    zc = z[np.argmax(np.abs(z))]
    freq = abs(math.atan2(zc.imag, zc.real)) / (2.0 * math.pi * period)
    if kappa >= 1.0:
        return {"kappa": float(kappa), "frequency": float(freq), "s_amplitude": math.nan}
    lo, hi = 1.0, 2.0
    while saturation_describing_function(hi) > kappa:
        lo, hi = hi, 2.0 * hi
    while hi - lo > _SEARCH_RTOL * hi:
        mid = 0.5 * (lo + hi)
        if saturation_describing_function(mid) > kappa:
            lo = mid
        else:
            hi = mid
    return {"kappa": float(kappa), "frequency": float(freq),
            "s_amplitude": float(0.5 * (lo + hi) * controller.phi)}


def oscillation(t, y, t_from: float | None = None) -> dict[str, float]:
    """Amplitude and frequency of a sustained oscillation in a sampled signal.

    Over ``t >= t_from`` (default: the second half), the signal less its least-squares straight
    line is taken; the amplitude is half its peak-to-peak, the frequency the peak of its
    Hann-windowed FFT (zero-padded 8 times) and, as a cross-check, half the rate of its
    zero crossings.

    Parameters
    ----------
    t : array_like, shape (T,)
        Uniformly spaced times [s].
    y : array_like, shape (T,)
        The signal.
    t_from : float, optional
        Start of the analysed window [s].

    Returns
    -------
    dict
        ``amplitude`` (unit of y), ``frequency`` [Hz] (FFT peak), ``frequency_crossings`` [Hz].

    Raises
    ------
    InputTypeError
        ``t`` or ``y`` not numbers (a string, a bool, None).
    InputError
        Not 1-D of equal length >= 8, not finite, ``t`` not uniformly spaced, or fewer than 8
        samples after ``t_from``.
    """
    t = number_array(t, "t", "a 1-D array of numbers (times [s])")
    y = number_array(y, "y", "a 1-D array of numbers")
    if t.ndim != 1 or y.shape != t.shape or t.size < 8:
        raise InputError(f"t and y must be 1-D of equal length >= 8, got {t.shape} and {y.shape}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(y))):
        raise InputError("t and y must be finite")
    dt = np.diff(t)
    if np.any(dt <= 0) or np.ptp(dt) > 1e-6 * dt.mean():
        raise InputError("t must be increasing and uniformly spaced")
    t_from = t[t.size // 2] if t_from is None else float(t_from)
    w = t >= t_from
    if w.sum() < 8:
        raise InputError(f"fewer than 8 samples after t_from = {t_from} s")
    tw, yw = t[w], y[w]
    yw = yw - np.polyval(np.polyfit(tw, yw, 1), tw)
    n = yw.size
    spec = np.abs(np.fft.rfft(yw * np.hanning(n), 8 * n))
    spec[0] = 0.0
    freq = np.fft.rfftfreq(8 * n, dt.mean())[int(np.argmax(spec))]
    crossings = np.count_nonzero(np.signbit(yw[1:]) != np.signbit(yw[:-1]))
    return {"amplitude": float(0.5 * np.ptp(yw)), "frequency": float(freq),
            "frequency_crossings": float(crossings / (2.0 * (tw[-1] - tw[0])))}


def velocity_quantum(counts: int, period: float) -> float:
    """Smallest non-zero backward-difference velocity of an encoder: ``2 pi / (counts T)`` [rad/s].

    One count of an encoder with ``counts`` per turn, divided by the sample period: the velocity
    estimate jumps between multiples of this. Where it exceeds the boundary layer phi of the
    proposed law, the estimate alone throws s out of the layer.

    Parameters
    ----------
    counts : int
        Encoder counts per turn, > 0.
    period : float
        Sample period T [s], > 0.

    Returns
    -------
    float
        The velocity quantum [rad/s].
    """
    if isinstance(counts, bool) or not isinstance(counts, int | np.integer):
        raise InputTypeError(f"counts must be a positive integer (counts per turn), got {counts!r}")
    if counts <= 0:
        raise InputError(f"counts must be a positive integer (counts per turn), got {counts!r}")
    return 2.0 * math.pi / (int(counts) * positive_float(period, "period"))


# --------------------------------------------------------------------------------------------
# The nonlinear law on the sampled-data simulator
# --------------------------------------------------------------------------------------------


def sampled(scenario: Scenario, period: float, delay: int = 0, **changes) -> Scenario:
    """Copy ``scenario`` with the controller sampled every ``period`` [s] (ZOH, ``delay``).

    Further fields of :class:`ptsmc.problem.scenario.Scenario` (``torque_limit``,
    ``encoder_counts``, ``velocity_estimate``, ``velocity_cutoff``) can be set by keyword. The
    name says what changed, e.g. ``nominal@1000Hz+d1``.

    Parameters
    ----------
    scenario : Scenario
        The base test condition.
    period : float
        Sample period T [s], > 0.
    delay : {0, 1}
        Computation delay [samples].
    **changes
        Further Scenario fields (torque_limit, encoder_counts, velocity_estimate, velocity_cutoff).

    Returns
    -------
    Scenario
        The sampled copy.
    """
    instance(scenario, Scenario, "scenario")
    period, delay = positive_float(period, "period"), _delay(delay)
    name = f"{scenario.name}@{1.0 / period:.6g}Hz" + ("+d1" if delay else "")
    try:
        return dataclasses.replace(scenario, name=name, control_period=period,
                                   control_delay=delay, **changes)
    except TypeError as exc:
        raise InputError(f"unknown Scenario field in {sorted(changes)}: {exc}") from None


@dataclass(frozen=True)
class RateSweep:
    """Metrics of the nonlinear sampled-data loop against the sample rate.

    Attributes
    ----------
    controller : str
    delay : int
        Computation delay [samples].
    periods : ndarray, shape (R,)
        Sample periods [s] (whole multiples of ``dt``).
    dt : float
        RK4 step of the plant between samples [s].
    rms, peak_tau, chattering : ndarray, shape (R, 2)
        Per period and joint: RMS tracking error after the transient [rad], peak applied torque
        [N m], torque variation per second [N m/s] (:mod:`ptsmc.simulation.metrics`).
    failed : ndarray of bool, shape (R,)
        Rows whose state left the simulator's bounds (their metrics are NaN).
    continuous : dict
        The same metrics (shape (2,)) of the continuous-time law at the same ``dt``.
    """

    controller: str
    delay: int
    periods: np.ndarray
    dt: float
    rms: np.ndarray
    peak_tau: np.ndarray
    chattering: np.ndarray
    failed: np.ndarray
    continuous: dict

    @property
    def rates(self) -> np.ndarray:
        """Sample rates 1 / period [Hz]."""
        return 1.0 / self.periods


def rate_sweep(plant: Plant, controller: Controller, scenario: Scenario, multiples: Sequence[int],
               dt: float, delay: int = 0, *, duration: float | None = None,
               seed: int = 0) -> RateSweep:
    """Simulate the nonlinear loop (eq. 1 with the law) sampled every ``k dt`` for each k.

    One batch on :func:`ptsmc.simulation.simulate.simulate` (RK4 at ``dt`` between samples, ZOH,
    the scenario's torque limits and encoder), plus the continuous-time law at the same ``dt``.
    Metrics only, no trajectories.

    Parameters
    ----------
    plant : Plant
        The arm as it really is (already perturbed if the scenario says so).
    controller : Controller
    scenario : Scenario
        The base test condition (its own sampling settings are replaced).
    multiples : sequence of int
        Sample periods in steps: ``period = k dt``, each k >= 1.
    dt : float
        RK4 step [s].
    delay : {0, 1}
    duration : float, optional
        Simulated time [s]; default the scenario's.
    seed : int
        Noise seed (scenario 2).

    Returns
    -------
    RateSweep
        Metrics per period and of the continuous law.
    """
    dt, delay = positive_float(dt, "dt"), _delay(delay)
    ks = []
    for k in multiples:
        if isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 1:
            raise InputError(f"multiples must be integers >= 1 (sample period = k dt), got {k!r}")
        ks.append(int(k))
    if not ks:
        raise InputError("multiples must not be empty")
    rows = [Row(plant, controller, dataclasses.replace(scenario, control_period=0.0,
                                                       control_delay=0))]
    rows += [Row(plant, controller, sampled(scenario, k * dt, delay)) for k in ks]
    res = simulate(rows, duration=duration, dt=dt, seed=seed, record_every=0, on_failure="nan",
                   check_step=False)
    if res.failed[0]:
        raise InfeasibleError(f"{controller.name}: the continuous-time loop itself fails at "
                              f"dt = {dt:g} s")
    rms, peak, chat = (res.metric(m) for m in ("rms", "peak_tau", "chattering"))
    return RateSweep(controller.name, delay, np.array(ks) * dt, dt, rms[1:], peak[1:], chat[1:],
                     res.failed[1:].copy(),
                     {"rms": rms[0], "peak_tau": peak[0], "chattering": chat[0]})


def simulated_limit(sweep: RateSweep, factor: float = 10.0,
                    peak_factor: float = 3.0) -> tuple[float, float]:
    """Where the simulated loop stops misbehaving: a bracket (loud rate, quiet rate) [Hz].

    A run is *loud* when it failed, or its chattering index exceeds ``factor`` times the
    continuous-time law's on a joint (a sustained oscillation: the limit cycle of a saturating
    law), or its peak torque exceeds ``peak_factor`` times the continuous law's (a growing
    transient); *quiet* otherwise. Returns ``(loud, quiet)``: ``quiet`` is the lowest rate of the
    sweep such that it and every higher rate are quiet, ``loud`` the next lower rate of the
    sweep (NaN if the whole sweep is quiet; ``quiet`` is NaN if the fastest run is loud). The
    linear limit should lie between them, up to the slow decay of a barely stable loop within
    the simulated time.

    Parameters
    ----------
    sweep : RateSweep
        From :func:`rate_sweep`.
    factor : float
        Chattering index over the continuous law's that counts as loud.
    peak_factor : float
        Peak torque over the continuous law's that counts as loud.

    Returns
    -------
    tuple of float
        (loud rate, quiet rate) [Hz].
    """
    if not isinstance(sweep, RateSweep):
        raise InputTypeError(f"sweep must be a RateSweep, got {type(sweep).__name__}")
    factor = positive_float(factor, "factor")
    peak_factor = positive_float(peak_factor, "peak_factor")
    order = np.argsort(sweep.rates)[::-1]
    chat = np.maximum(sweep.continuous["chattering"], 1e-12)
    peak = np.maximum(sweep.continuous["peak_tau"], 1e-12)
    with np.errstate(invalid="ignore"):
        loud = (sweep.failed | np.any(~(sweep.chattering <= factor * chat), axis=1)
                | np.any(~(sweep.peak_tau <= peak_factor * peak), axis=1))
    quiet_rate, loud_rate = math.nan, math.nan
    for i in order:
        if loud[i]:
            loud_rate = float(sweep.rates[i])
            break
        quiet_rate = float(sweep.rates[i])
    return loud_rate, quiet_rate


def limit_cycle_run(plant: Plant, controller: Controller, scenario: Scenario, period: float,
                    delay: int, *, substeps: int = 4, duration: float = 2.0, t_from: float = 1.0,
                    seed: int = 0):
    """One recorded sampled-data run and the oscillation of s and tau in it.

    Returns
    -------
    result : SimulationResult
        Recorded every RK4 step (``dt = period / substeps``), over ``duration`` rounded to a
        whole number of sample periods.
    osc : dict
        ``"s"`` and ``"tau"``: per joint, :func:`oscillation` of ``s = e' + c e`` (c of the law,
        or 5 1/s if it has none) and of the applied torque, measured at the sample instants
        over ``t >= t_from``.

    Parameters
    ----------
    plant : Plant
        The arm as it really is.
    controller : Controller
        Its linear region is :meth:`Controller.stiffness`.
    scenario : Scenario
        The base test condition.
    period : float
        Sample period T [s], > 0.
    delay : {0, 1}
        Computation delay [samples].
    substeps : int
        RK4 steps per sample period, >= 1.
    duration : float
        Simulated time [s] (rounded to whole sample periods).
    t_from : float
        Start of the analysed window [s].
    seed : int
        Noise seed.
    """
    period = positive_float(period, "period")
    if isinstance(substeps, bool) or not isinstance(substeps, int) or substeps < 1:
        raise InputError(f"substeps must be an integer >= 1, got {substeps!r}")
    dt = period / substeps
    duration = max(1, round(positive_float(duration, "duration") / period)) * period  # whole samples
    row = Row(plant, controller, sampled(scenario, period, delay))
    res = simulate(row, duration=duration, dt=dt, seed=seed, check_step=False)
    c = np.asarray(getattr(controller, "c", (5.0, 5.0)), float)
    take = slice(0, None, substeps)  # the sample instants
    t = res.t[take]
    s = (res.de[0] + c * res.e[0])[take]
    tau = res.tau[0][take]
    osc = {"s": [oscillation(t, s[:, j], t_from) for j in range(2)],
           "tau": [oscillation(t, tau[:, j], t_from) for j in range(2)]}
    return res, osc


def worst_gain_margin(plant: Plant, controller: Controller, period: float, delay: int = 1,
                      q2_grid: Sequence[float] = Q2_GRID) -> float:
    """Return the smallest :func:`critical_gain_scale` over ``q2_grid``: the gain margin.

    Above 1 the loop is stable at every angle, with room for that factor on every gain of the
    linear region; below 1 it is unstable somewhere.

    Parameters
    ----------
    plant : Plant
        The arm as it really is.
    controller : Controller
        Its linear region is :meth:`Controller.stiffness`.
    period : float
        Sample period T [s], > 0.
    delay : {0, 1}
        Computation delay [samples].
    q2_grid : sequence of float
        Elbow angles [rad].

    Returns
    -------
    float
        The gain margin (< 1: unstable at some angle).
    """
    return float(min(critical_gain_scale(plant, controller, q2, period, delay)
                     for q2 in finite_vector(q2_grid, "q2_grid", "angles [rad]")))


def compare_designs(plant: Plant, laws: Mapping[str, ProposedController],
                    scenarios: Mapping[str, Scenario], period: float, delay: int = 1, *,
                    substeps: int = 4, seed: int = 0,
                    q2_grid: Sequence[float] = Q2_GRID) -> list[dict]:
    """Boundary-layer designs side by side: linear margins and simulated cost at one sample rate.

    For each law: its ``phi``, ``Kp_eff`` and ``Kd_eff`` (joint 1), the lowest stable rate with
    ``delay`` (worst over q2), the gain margin at ``period`` (:func:`worst_gain_margin`), and,
    for each scenario, the simulated RMS error after the transient (max over the joints) [rad],
    peak torque [N m] and chattering index [N m/s] of the continuous-time law and of the law
    sampled at ``period`` with ``delay`` (ZOH, RK4 at ``period / substeps``). One batch.

    Returns
    -------
    list of dict
        One per law: ``name``, ``phi``, ``kp_eff``, ``kd_eff``, ``rate_limit``, ``gain_margin``,
        and ``"continuous"`` / ``"sampled"``: dict scenario -> dict metric -> float.

    Parameters
    ----------
    plant : Plant
        The arm as it really is.
    laws : mapping name -> ProposedController
        The designs to compare.
    scenarios : mapping name -> Scenario
        The test conditions.
    period : float
        Sample period T [s], > 0.
    delay : {0, 1}
        Computation delay [samples].
    substeps : int
        RK4 steps per sample period, >= 1.
    seed : int
        Noise seed.
    q2_grid : sequence of float
        Elbow angles [rad].
    """
    plant = _plant(plant)
    period, delay = positive_float(period, "period"), _delay(delay)
    if isinstance(substeps, bool) or not isinstance(substeps, int) or substeps < 1:
        raise InputError(f"substeps must be an integer >= 1, got {substeps!r}")
    for name, law in laws.items():
        if not isinstance(law, ProposedController):
            raise InputTypeError(f"laws[{name!r}] must be a ProposedController, got "
                             f"{type(law).__name__}")
    rows, keys = [], []
    for name, law in laws.items():
        for sname, sc in scenarios.items():
            true = sc.true_plant(plant)
            rows.append(Row(true, law, dataclasses.replace(sc, control_period=0.0,
                                                           control_delay=0)))
            keys.append((name, "continuous", sname))
            rows.append(Row(true, law, sampled(sc, period, delay)))
            keys.append((name, "sampled", sname))
    res = simulate(rows, dt=period / substeps, seed=seed, record_every=0, on_failure="nan",
                   check_step=False)
    out = []
    for name, law in laws.items():
        kp, kd = law.stiffness(0.0)
        d = {"name": name, "phi": law.phi, "kp_eff": float(kp[0, 0]), "kd_eff": float(kd[0, 0]),
             "rate_limit": largest_stable_period(plant, law, delay, q2_grid).rate,
             "gain_margin": worst_gain_margin(plant, law, period, delay, q2_grid),
             "continuous": {}, "sampled": {}}
        out.append(d)
    index = {k: i for i, k in enumerate(keys)}
    for d in out:
        for kind in ("continuous", "sampled"):
            for sname in scenarios:
                i = index[(d["name"], kind, sname)]
                d[kind][sname] = {m: float(res.worse_joint(m)[i])
                                  for m in ("rms", "peak_tau", "chattering")}
    return out


def hardware_study(plant: Plant, laws: Mapping[str, Controller],
                   variants: Mapping[str, Scenario], dt: float, *,
                   duration: float | None = None, seed: int = 0) -> dict:
    """Every law in every scenario variant (e.g. + torque limits, + encoder), one batch.

    Parameters
    ----------
    plant : Plant
        The nominal arm (each variant perturbs it as its scenario says).
    laws : mapping name -> Controller
    variants : mapping label -> Scenario
        Sampled or continuous scenarios; their periods must be whole multiples of ``dt``.
    dt : float
        RK4 step [s].
    duration : float, optional
        Simulated time [s]; default the scenarios'.
    seed : int
        Noise seed.

    Returns
    -------
    dict
        ``(variant, law) -> {"rms", "peak_tau", "chattering": max over the joints, "failed": bool}``.
    """
    plant = _plant(plant)
    keys, rows = [], []
    for v, sc in variants.items():
        instance(sc, Scenario, f"variants[{v!r}]")
        for name, law in laws.items():
            rows.append(Row(sc.true_plant(plant), _controller(law), sc))
            keys.append((v, name))
    res = simulate(rows, dt=positive_float(dt, "dt"), duration=duration, seed=seed, record_every=0,
                   on_failure="nan", check_step=False)
    out = {}
    for i, key in enumerate(keys):
        d = {m: float(res.worse_joint(m)[i]) for m in ("rms", "peak_tau", "chattering")}
        d["failed"] = bool(res.failed[i])
        out[key] = d
    return out


# --------------------------------------------------------------------------------------------
# The claims ledger's row
# --------------------------------------------------------------------------------------------







