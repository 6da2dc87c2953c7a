r"""Test scenarios of section 6: nominal, model uncertainty, feedback noise, external disturbance.

The choices the paper leaves open (initial state, noise model) are kept in ``data/scenarios.toml``
with the reasons; this module reads and validates them.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from ptsmc._config import (
    MAX_STEPS,
    check_keys,
    data_path,
    finite_float,
    nonnegative_float,
    pair,
    positive_float,
    read_toml,
)
from ptsmc._config import table as _table
from ptsmc.model.plant import Plant

__all__ = ["Scenario", "load_scenarios", "SCENARIO_NAMES", "NOISE_SIGNALS"]

SCENARIO_NAMES = ("nominal", "uncertainty", "noise", "disturbance")
NOISE_SIGNALS = ("q1", "q2", "dq1", "dq2")
_KEYS = ("description", "mass_scale", "length_scale", "noise_amplitude", "noise_hold",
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
    """

    name: str
    description: str = ""
    mass_scale: float = 1.0
    length_scale: float = 1.0
    noise_amplitude: float = 0.0
    noise_hold: float = 0.01
    noise_signals: tuple = NOISE_SIGNALS
    disturbance_amplitude: float = 0.0
    disturbance_frequency: float = 0.0
    duration: float = 5.0
    q0: tuple = (0.3, 0.4)
    dq0: tuple = (0.0, 0.0)
    transient: float = 1.0

    def __post_init__(self):
        s = object.__setattr__
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"name must be a non-empty string, got {self.name!r}")
        if not isinstance(self.description, str):
            raise ValueError(f"description must be a string, got {self.description!r}")
        s(self, "mass_scale", positive_float(self.mass_scale, "mass_scale"))
        s(self, "length_scale", positive_float(self.length_scale, "length_scale"))
        s(self, "noise_amplitude", nonnegative_float(self.noise_amplitude, "noise_amplitude"))
        s(self, "noise_hold", positive_float(self.noise_hold, "noise_hold"))
        if isinstance(self.noise_signals, str) or not isinstance(self.noise_signals, Iterable):
            raise ValueError(f"noise_signals must be a list of names from {NOISE_SIGNALS}, "
                             f"got {self.noise_signals!r}")
        sig = tuple(self.noise_signals)
        bad = [x for x in sig if x not in NOISE_SIGNALS]
        if bad or len(set(sig)) != len(sig):
            raise ValueError(f"noise_signals must be distinct names from {NOISE_SIGNALS}, got {sig}")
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
            raise ValueError(f"noise_hold = {self.noise_hold:g} s gives "
                             f"{self.duration / self.noise_hold:.3g} held samples over duration "
                             f"{self.duration:g} s; at most {MAX_STEPS:,} allowed")
        if self.transient >= self.duration:
            raise ValueError(f"transient must be < duration ({self.duration}), got {self.transient}")

    def true_plant(self, nominal: Plant) -> Plant:
        """The plant the arm really is in this scenario (the controllers' model stays nominal)."""
        if not isinstance(nominal, Plant):
            raise ValueError(f"nominal must be a Plant, got {type(nominal).__name__}")
        return nominal.perturbed(self.mass_scale, self.length_scale)

    def noise_mask(self) -> np.ndarray:
        """Float mask (4,) of the corrupted signals, order q1, q2, dq1, dq2."""
        return np.array([1.0 if n in self.noise_signals else 0.0 for n in NOISE_SIGNALS])

    def noise(self, seed: int, stream: int = 0, duration: float | None = None) -> np.ndarray:
        """Held noise samples, shape (n_hold, 4): sample j acts on [j*hold, (j+1)*hold).

        Drawn as ``Generator(SeedSequence([seed, stream])).uniform(-A, A)``, so the samples are a
        pure function of (seed, stream): rows with the same stream see the same noise.
        """
        duration = self.duration if duration is None else positive_float(duration, "duration")
        if duration / self.noise_hold > MAX_STEPS:
            raise ValueError(f"noise_hold = {self.noise_hold:g} s gives {duration / self.noise_hold:.3g} "
                             f"held samples over {duration:g} s; at most {MAX_STEPS:,} allowed")
        n_hold = int(math.floor(duration / self.noise_hold)) + 2
        if self.noise_amplitude == 0.0:
            return np.zeros((n_hold, 4))
        seed = _seed(seed, "seed")
        stream = _seed(stream, "stream")
        rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence([seed, stream])))
        a = self.noise_amplitude
        return rng.uniform(-a, a, size=(n_hold, 4)) * self.noise_mask()

    def disturbance(self, t) -> np.ndarray:
        """d(t) = a sin(w t) on each joint [N m]; ``t`` [s] finite, scalar or shape (T,).

        Returns shape (2,) or (T, 2).
        """
        try:
            t = np.asarray(t, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"t must be a finite number or 1-D array [s], got {t!r}") from None
        if t.ndim > 1 or not np.all(np.isfinite(t)):
            raise ValueError(f"t must be a finite number or 1-D array [s], got shape {t.shape}"
                             + ("" if t.ndim > 1 else f", values {t.tolist()}"))
        d = self.disturbance_amplitude * np.sin(self.disturbance_frequency * t)
        return np.stack([d, d], -1)


def _seed(value, name) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 0:
        raise ValueError(f"{name} must be a non-negative integer, got {value!r}")
    return int(value)


def load_scenarios(path=None) -> dict[str, Scenario]:
    """Scenarios of ``data/scenarios.toml``: each table over the ``[defaults]`` table."""
    path = data_path("scenarios.toml") if path is None else path
    doc = read_toml(path)
    defaults = dict(_table(doc.pop("defaults", {}), f"{path} [defaults]"))
    check_keys(defaults, _KEYS, f"{path} [defaults]")
    out = {}
    for name, table in doc.items():
        if not isinstance(table, dict):
            raise ValueError(f"{path}: {name!r} must be a table")
        check_keys(table, _KEYS, f"{path} [{name}]")
        try:
            out[name] = Scenario(name=name, **{**defaults, **table})
        except ValueError as exc:
            raise ValueError(f"{path} [{name}]: {exc}") from None
    missing = [n for n in SCENARIO_NAMES if n not in out]
    if missing and path == data_path("scenarios.toml"):
        raise ValueError(f"{path}: missing scenario(s) {', '.join(missing)}")
    return out
