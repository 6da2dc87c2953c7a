r"""Test scenarios of section 6: nominal, model uncertainty, feedback noise, external disturbance.

The choices the paper leaves open (initial state, noise model) are kept in ``data/scenarios.toml``
with the reasons (read by :func:`ptsmc.dataset.load_dataset`); this module validates them.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from ptsmc.errors import InputError
from ptsmc.model.plant import Plant
from ptsmc.model.reference import Reference
from ptsmc.validate import (
    MAX_STEPS,
    finite_float,
    nonnegative_float,
    nonnegative_int,
    pair,
    positive_float,
)

__all__ = ["Scenario", "SCENARIO_NAMES", "SCENARIO_KEYS", "SCENARIO_REQUIRED", "NOISE_SIGNALS"]

#: the scenarios of section 6, in the paper's order (a data folder must define them)
SCENARIO_NAMES = ("nominal", "uncertainty", "noise", "disturbance")
NOISE_SIGNALS = ("q1", "q2", "dq1", "dq2")
#: the keys every scenario must have (in its table or in ``[defaults]``): no silent default
SCENARIO_REQUIRED = ("noise_hold", "duration", "q0", "dq0", "transient")
#: the keys a scenario table (or ``[defaults]``) of ``scenarios.toml`` may hold
SCENARIO_KEYS = ("description", "mass_scale", "length_scale", "noise_amplitude", "noise_hold",
         "noise_signals", "disturbance_amplitude", "disturbance_frequency", "duration", "q0",
         "dq0", "transient")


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

    Notes
    -----
    ``noise_hold``, ``duration``, ``q0``, ``dq0``, ``transient`` and ``reference`` are required
    keywords (the paper's choices are read from data); the others default to "absent" (no
    perturbation, no noise, no disturbance).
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

    def __post_init__(self):
        s = object.__setattr__
        if not isinstance(self.name, str) or not self.name:
            raise InputError(f"name must be a non-empty string, got {self.name!r}")
        if not isinstance(self.reference, Reference):
            raise InputError(f"reference must be a Reference, got {type(self.reference).__name__}")
        if not isinstance(self.description, str):
            raise InputError(f"description must be a string, got {self.description!r}")
        s(self, "mass_scale", positive_float(self.mass_scale, "mass_scale"))
        s(self, "length_scale", positive_float(self.length_scale, "length_scale"))
        s(self, "noise_amplitude", nonnegative_float(self.noise_amplitude, "noise_amplitude"))
        s(self, "noise_hold", positive_float(self.noise_hold, "noise_hold"))
        if isinstance(self.noise_signals, str) or not isinstance(self.noise_signals, Iterable):
            raise InputError(f"noise_signals must be a list of names from {NOISE_SIGNALS}, "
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
        if not isinstance(nominal, Plant):
            raise InputError(f"nominal must be a Plant, got {type(nominal).__name__}")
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
        try:
            t = np.asarray(t, dtype=float)
        except (TypeError, ValueError):
            raise InputError(f"t must be a finite number or 1-D array [s], got {t!r}") from None
        if t.ndim > 1 or not np.all(np.isfinite(t)):
            raise InputError(f"t must be a finite number or 1-D array [s], got shape {t.shape}"
                             + ("" if t.ndim > 1 else f", values {t.tolist()}"))
        d = self.disturbance_amplitude * np.sin(self.disturbance_frequency * t)
        return np.stack([d, d], -1)
