r"""Test scenarios of section 6: nominal, model uncertainty, feedback noise, external disturbance.

The choices the paper leaves open (initial state, noise model) are kept in ``data/scenarios.toml``
with the reasons (read by :func:`ptsmc.problem.dataset.load_dataset`); this module validates them.

Digital implementation (``data/scenarios.toml`` states every key in ``[defaults]``,
the paper's continuous controller with perfect measurements; absent in code means the same; its
``[digital]`` scenario, not one of :data:`SCENARIO_NAMES`, states a real controller's hardware):

``control_period`` [s]
    0: continuous-time controller, evaluated at every RK4 stage (the paper). T_s > 0: a sampled-data
    controller. At t_k = k T_s it reads the reference qd(t_k) and the measurement, computes u_k and a
    zero-order hold keeps the command constant until the next update; the plant and d(t) are still
    integrated with RK4 at the simulator's step ``dt`` (``T_s`` must be a whole multiple of it).
``control_delay`` [samples], 0 or 1
    0: u_k acts on [t_k, t_k+1). 1 (one-sample computation delay): u_k acts on [t_k+1, t_k+2);
    the command on [0, T_s) is 0 N m (nothing computed yet).
``torque_limit`` [N m], per joint, > 0 (``inf``: none)
    Actuator saturation: the applied torque is ``clip(command, -limit, limit)``, in continuous and
    sampled mode. The simulator's torque metrics and recorded torque are the applied torque.
``encoder_counts`` [counts per turn], integer >= 0 (0: exact position)
    Position quantised by a mid-tread quantiser, ``q_m = D floor(q / D + 1/2)``, ``D = 2 pi /
    counts`` (``|q_m - q| <= D / 2``, no bias).
``velocity_estimate``: ``"true"`` or ``"difference"``
    The fed-back velocity: the true q'(t_k), or the backward difference of the (quantised)
    positions ``v_k = (q_m,k - q_m,k-1) / T_s`` with ``q_m,-1 = q_m,0`` (so ``v_0 = 0``).
``velocity_cutoff`` [Hz], > 0 (``inf``: no filter)
    First-order low-pass on the differenced velocity, the pole matched at the sample rate:
    ``v_f,k = v_f,k-1 + a (v_k - v_f,k-1)``, ``a = 1 - exp(-2 pi f_c T_s)``, ``v_f,-1 = 0``.

Encoders and velocity differencing need a sampled controller (``control_period > 0``). The
additive noise of scenario 2 (the held sample at t_k) is added on top of q_m and v.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from ptsmc._util.validate import (
    MAX_STEPS,
    finite_array,
    finite_float,
    instance,
    nonnegative_float,
    nonnegative_int,
    pair,
    positive_float,
)
from ptsmc.errors import InputError, InputTypeError
from ptsmc.problem.plant import Plant
from ptsmc.problem.reference import Reference

__all__ = ["Scenario", "SCENARIO_NAMES", "SCENARIO_KEYS", "SCENARIO_TEXT_KEYS", "SCENARIO_REQUIRED",
           "NOISE_SIGNALS", "VELOCITY_ESTIMATES"]

#: the scenarios of section 6, in the paper's order (a data folder must define them): the only
#: ones the paper's reproduction runs (:attr:`ptsmc.problem.dataset.Dataset.paper_scenarios`)
SCENARIO_NAMES = ("nominal", "uncertainty", "noise", "disturbance")
NOISE_SIGNALS = ("q1", "q2", "dq1", "dq2")
VELOCITY_ESTIMATES = ("true", "difference")
#: the keys every scenario must have (in its table or in ``[defaults]``): no silent default
SCENARIO_REQUIRED = ("noise_hold", "duration", "q0", "dq0", "transient")
#: the keys a scenario table (or ``[defaults]``) of ``scenarios.toml`` may hold
SCENARIO_KEYS = ("description", "mass_scale", "length_scale", "noise_amplitude", "noise_hold",
         "noise_signals", "disturbance_amplitude", "disturbance_frequency", "duration", "q0",
         "dq0", "transient", "control_period", "control_delay", "torque_limit",
         "encoder_counts", "velocity_estimate", "velocity_cutoff")
#: the keys of :data:`SCENARIO_KEYS` whose values are not numbers (no plausibility bound)
SCENARIO_TEXT_KEYS = ("description", "noise_signals", "velocity_estimate")


@dataclass(frozen=True)
class Scenario:
    """One test condition of section 6.

    Parameters
    ----------
    name : str
        Identifier (``nominal``, ``uncertainty``, ``noise``, ``disturbance`` or your own).
    mass_scale, length_scale : float
        Factors applied to the *plant's* masses and lengths (scenario 1: 1.1 and 1.1), > 0.
    noise_amplitude : float
        Half-width A of the uniform feedback noise on [-A, A] (scenario 2: 15e-3), >= 0.
    noise_hold : float
        Zero-order-hold period of the noise [s], > 0.
    noise_signals : tuple of str
        Which fed-back signals are corrupted, a subset of ``("q1", "q2", "dq1", "dq2")``.
    disturbance_amplitude, disturbance_frequency : float
        d(t) = a sin(w t) [N m] on each joint (scenario 3: 5 N m, 3 rad/s).
    duration : float
        Simulated time [s], > 0.
    q0, dq0 : pair of float
        Initial joint angles [rad] and velocities [rad/s].
    transient : float
        Start [s] of the window used by "after the transient" metrics, 0 <= transient < duration.
    reference : Reference
        The desired trajectory, eq. (67).
    control_period : float
        Controller sample period T_s [s], >= 0; 0 = continuous-time controller (the paper).
    control_delay : int
        Computation delay [samples], 0 or 1 (1 needs ``control_period > 0``).
    torque_limit : pair of float
        Actuator saturation per joint [N m], > 0; ``inf`` = none.
    encoder_counts : int
        Encoder resolution [counts per turn], >= 0; 0 = exact positions (> 0 needs a sampled
        controller).
    velocity_estimate : {"true", "difference"}
        Fed-back velocity: exact, or backward difference of the encoder positions (sampled only).
    velocity_cutoff : float
        Cut-off [Hz] of the first-order filter on the differenced velocity, > 0; ``inf`` = none.

    See the module docstring for the exact sampled-data, hold, delay and encoder semantics.

    Notes
    -----
    ``noise_hold``, ``duration``, ``q0``, ``dq0``, ``transient`` and ``reference`` are required
    keywords (the paper's choices are read from data); the others default to "absent" (no
    perturbation, no noise, no disturbance, a continuous controller with exact measurements and
    unlimited actuators).
    """

    name: str
    description: str = ""
    mass_scale: float = 1.0
    length_scale: float = 1.0
    noise_amplitude: float = 0.0
    noise_hold: float = field(kw_only=True)
    noise_signals: tuple = NOISE_SIGNALS
    disturbance_amplitude: float = 0.0
    disturbance_frequency: float = 0.0
    duration: float = field(kw_only=True)
    q0: tuple = field(kw_only=True)
    dq0: tuple = field(kw_only=True)
    transient: float = field(kw_only=True)
    reference: Reference = field(kw_only=True)
    control_period: float = field(default=0.0, kw_only=True)
    control_delay: int = field(default=0, kw_only=True)
    torque_limit: tuple = field(default=(math.inf, math.inf), kw_only=True)
    encoder_counts: int = field(default=0, kw_only=True)
    velocity_estimate: str = field(default="true", kw_only=True)
    velocity_cutoff: float = field(default=math.inf, kw_only=True)

    def __post_init__(self):
        s = object.__setattr__
        if not isinstance(self.name, str):
            raise InputTypeError(f"name must be a non-empty string, got {self.name!r}")
        if not self.name:
            raise InputError(f"name must be a non-empty string, got {self.name!r}")
        if not isinstance(self.reference, Reference):
            raise InputTypeError(f"reference must be a Reference, got "
                                 f"{type(self.reference).__name__}")
        if not isinstance(self.description, str):
            raise InputTypeError(f"description must be a string, got {self.description!r}")
        s(self, "mass_scale", positive_float(self.mass_scale, "mass_scale"))
        s(self, "length_scale", positive_float(self.length_scale, "length_scale"))
        s(self, "noise_amplitude", nonnegative_float(self.noise_amplitude, "noise_amplitude"))
        s(self, "noise_hold", positive_float(self.noise_hold, "noise_hold"))
        if isinstance(self.noise_signals, str) or not isinstance(self.noise_signals, Iterable):
            raise InputTypeError(f"noise_signals must be a list of names from {NOISE_SIGNALS}, "
                                 f"got {self.noise_signals!r}")
        sig = tuple(self.noise_signals)
        bad = [x for x in sig if x not in NOISE_SIGNALS]
        if bad or len(set(sig)) != len(sig):
            raise InputError(f"noise_signals must be distinct names from {NOISE_SIGNALS}, got {sig}")
        s(self, "noise_signals", sig)
        s(self, "disturbance_amplitude",
          finite_float(self.disturbance_amplitude, "disturbance_amplitude"))
        s(self, "disturbance_frequency",
          nonnegative_float(self.disturbance_frequency, "disturbance_frequency"))
        s(self, "duration", positive_float(self.duration, "duration"))
        s(self, "q0", pair(self.q0, "q0"))
        s(self, "dq0", pair(self.dq0, "dq0"))
        s(self, "transient", nonnegative_float(self.transient, "transient"))
        if self.duration / self.noise_hold > MAX_STEPS:
            raise InputError(f"noise_hold = {self.noise_hold:g} s gives "
                             f"{self.duration / self.noise_hold:.3g} held samples over duration "
                             f"{self.duration:g} s; at most {MAX_STEPS:,} allowed")
        if self.transient >= self.duration:
            raise InputError(f"transient must be < duration ({self.duration}), got {self.transient}")
        self._check_digital()

    def _check_digital(self) -> None:
        s = object.__setattr__
        s(self, "control_period", nonnegative_float(self.control_period, "control_period"))
        if self.control_period > self.duration:
            raise InputError(f"control_period must be <= duration ({self.duration} s), "
                             f"got {self.control_period}")
        if self.control_period > 0 and self.duration / self.control_period > MAX_STEPS:
            raise InputError(f"control_period = {self.control_period:g} s gives "
                             f"{self.duration / self.control_period:.3g} samples over duration "
                             f"{self.duration:g} s; at most {MAX_STEPS:,} allowed")
        s(self, "control_delay", _int_in(self.control_delay, "control_delay [samples]", (0, 1)))
        s(self, "torque_limit", _limits(self.torque_limit, "torque_limit"))
        counts = self.encoder_counts
        what = "encoder_counts must be an integer >= 0 (counts per turn; 0 = exact positions)"
        if not _is_integer(counts):
            raise InputTypeError(f"{what}, got {counts!r}")
        if counts < 0:
            raise InputError(f"{what}, got {counts!r}")
        s(self, "encoder_counts", int(counts))
        if self.velocity_estimate not in VELOCITY_ESTIMATES:
            raise InputError(f"velocity_estimate must be one of {', '.join(VELOCITY_ESTIMATES)}, "
                             f"got {self.velocity_estimate!r}")
        fc = self.velocity_cutoff
        what = "velocity_cutoff must be a number > 0 [Hz] (inf: no filter)"
        if not _is_number(fc):
            raise InputTypeError(f"{what}, got {fc!r}")
        if not fc > 0:
            raise InputError(f"{what}, got {fc!r}")
        s(self, "velocity_cutoff", float(fc))
        if self.control_period == 0.0:
            need = [f"{k} = {v!r}" for k, v, off in (
                ("control_delay", self.control_delay, 0),
                ("encoder_counts", self.encoder_counts, 0),
                ("velocity_estimate", self.velocity_estimate, "true")) if v != off]
            if need:
                raise InputError(f"{', '.join(need)} needs a sampled controller "
                                 "(control_period > 0); the continuous controller has none")
        if self.velocity_cutoff != math.inf and self.velocity_estimate != "difference":
            raise InputError(f"velocity_cutoff = {self.velocity_cutoff:g} Hz filters the "
                             "differenced velocity: it needs velocity_estimate = 'difference'")

    @property
    def sampled(self) -> bool:
        """True for a sampled-data controller (``control_period > 0``)."""
        return self.control_period > 0.0

    @property
    def encoder_step(self) -> float:
        """Quantisation step D = 2 pi / encoder_counts [rad]; 0 for exact positions."""
        return 2.0 * math.pi / self.encoder_counts if self.encoder_counts else 0.0

    @property
    def velocity_filter_gain(self) -> float:
        """Filter coefficient a = 1 - exp(-2 pi f_c T_s) of the velocity low-pass; 1 = no filter."""
        if self.velocity_cutoff == math.inf or not self.sampled:
            return 1.0
        return -math.expm1(-2.0 * math.pi * self.velocity_cutoff * self.control_period)


    def true_plant(self, nominal: Plant) -> Plant:
        """Return the plant the arm really is in this scenario (the controllers' model stays nominal).

        Parameters
        ----------
        nominal : Plant
            The nominal arm (Table 2).

        Returns
        -------
        Plant
            ``nominal`` with masses x ``mass_scale`` and lengths x ``length_scale``.
        """
        instance(nominal, Plant, "nominal")
        if self.mass_scale == 1.0 and self.length_scale == 1.0:
            return nominal          # frozen: the same arm (saves a validation per Monte Carlo row)
        return nominal.perturbed(self.mass_scale, self.length_scale)

    def noise_mask(self) -> np.ndarray:
        """Mask of the corrupted signals.

        Returns
        -------
        ndarray, shape (4,)
            1.0 for each signal of ``noise_signals``, else 0.0, in the order q1, q2, dq1, dq2.
        """
        return np.array([1.0 if n in self.noise_signals else 0.0 for n in NOISE_SIGNALS])

    def noise(self, seed: int, stream: int = 0, duration: float | None = None) -> np.ndarray:
        """Held noise samples, shape (n_hold, 4): sample j acts on [j*hold, (j+1)*hold).

        Drawn as ``Generator(SeedSequence([seed, stream])).uniform(-A, A)``, so the samples are a
        pure function of (seed, stream): rows with the same stream see the same noise.

        Parameters
        ----------
        seed, stream : int
            >= 0.
        duration : float, optional
            Span to cover [s]; default the scenario's.

        Returns
        -------
        ndarray, shape (n_hold, 4)
            [rad] for q1, q2 and [rad/s] for dq1, dq2; zeros without noise.
        """
        duration = self.duration if duration is None else positive_float(duration, "duration")
        if duration / self.noise_hold > MAX_STEPS:
            raise InputError(f"noise_hold = {self.noise_hold:g} s gives {duration / self.noise_hold:.3g} "
                             f"held samples over {duration:g} s; at most {MAX_STEPS:,} allowed")
        n_hold = int(math.floor(duration / self.noise_hold)) + 2
        if self.noise_amplitude == 0.0:
            return np.zeros((n_hold, 4))
        seed = nonnegative_int(seed, "seed")
        stream = nonnegative_int(stream, "stream")
        rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence([seed, stream])))
        a = self.noise_amplitude
        return rng.uniform(-a, a, size=(n_hold, 4)) * self.noise_mask()

    def disturbance(self, t) -> np.ndarray:
        """External torque d(t) = a sin(w t) on each joint (scenario 3).

        Parameters
        ----------
        t : float or array_like, shape (T,)
            Time [s], finite.

        Returns
        -------
        ndarray, shape (2,) or (T, 2)
            [N m].
        """
        t = finite_array(t, "t", what="a finite number or 1-D array [s]", max_ndim=1)
        d = self.disturbance_amplitude * np.sin(self.disturbance_frequency * t)
        return np.stack([d, d], -1)


def _is_number(value) -> bool:
    """Tell whether ``value`` is a real number (a string, None or a bool is not one)."""
    return not isinstance(value, bool) and isinstance(value, int | float | np.floating | np.integer)


def _is_integer(value) -> bool:
    """Tell whether ``value`` is an integer (a bool is not one, nor the float ``4096.0``)."""
    return not isinstance(value, bool) and isinstance(value, int | np.integer)


def _int_in(value, name, allowed) -> int:
    what = f"{name} must be one of {', '.join(map(str, allowed))}"
    if not _is_integer(value):
        raise InputTypeError(f"{what}, got {value!r}")
    if value not in allowed:
        raise InputError(f"{what}, got {value!r}")
    return int(value)


def _limits(value, name) -> tuple:
    """Validate a pair of limits > 0 [N m]; ``inf`` (no limit) allowed, NaN not; scalar: both joints."""
    items = [value, value] if np.ndim(value) == 0 else list(value) if np.shape(value) == (2,) else None
    if items is None:
        raise InputError(f"{name} must be a number or a pair [N m] (inf: no limit), "
                         f"got {value!r}")
    out = []
    for v in items:
        if not _is_number(v):
            raise InputTypeError(f"{name} must be > 0 per joint [N m] (inf: no limit), got "
                                 f"{value!r}")
        if not v > 0:
            raise InputError(f"{name} must be > 0 per joint [N m] (inf: no limit), got {value!r}")
        out.append(float(v))
    return tuple(out)
