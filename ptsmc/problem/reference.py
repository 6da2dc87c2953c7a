r"""Desired trajectory, eq. (67): ``qd1 = o1 + a1 sin(w t)``, ``qd2 = o2 + a2 cos(w t)``.

The paper's values are kept in ``data/scenarios.toml`` ``[reference]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba.extending import register_jitable

from ptsmc._util.validate import finite_array, finite_float, nonnegative_float

__all__ = ["Reference", "REFERENCE_FIELDS", "reference_terms"]

#: the parameters of a Reference, in the order of :meth:`Reference.as_array`
REFERENCE_FIELDS = ("o1", "o2", "a1", "a2", "w")


@register_jitable
def reference_terms(o1, o2, a1, a2, w, t):
    """(qd1, qd2, qd1', qd2', qd1'', qd2'') of eq. (67), elementwise in ``t`` (numpy and numba).

    Parameters
    ----------
    o1, o2, a1, a2, w : float
        Offsets [rad], amplitudes [rad] and angular frequency [rad/s].
    t : float or ndarray
        Time [s].

    Returns
    -------
    tuple of 6 float or ndarray
        Positions [rad], velocities [rad/s], accelerations [rad/s^2], joint 1 then joint 2.
    """
    s = np.sin(w * t)
    c = np.cos(w * t)
    return (o1 + a1 * s, o2 + a2 * c,
            a1 * w * c, -a2 * w * s,
            -a1 * w * w * s, -a2 * w * w * c)


@dataclass(frozen=True)
class Reference:
    """Reference of eq. (67): ``qd1 = o1 + a1 sin(w t)``, ``qd2 = o2 + a2 cos(w t)``.

    Parameters
    ----------
    o1, o2 : float
        Offsets [rad].
    a1, a2 : float
        Amplitudes [rad], >= 0.
    w : float
        Angular frequency [rad/s], >= 0.

    Notes
    -----
    No parameter has a default: the paper's are read from data (``load_dataset().reference``).
    """

    o1: float
    o2: float
    a1: float
    a2: float
    w: float

    def __post_init__(self):
        for name in ("o1", "o2"):
            object.__setattr__(self, name, finite_float(getattr(self, name), name))
        for name in ("a1", "a2", "w"):
            object.__setattr__(self, name, nonnegative_float(getattr(self, name), name))

    def as_array(self) -> np.ndarray:
        """Return the parameters as a float array in the order of :data:`REFERENCE_FIELDS`.

        Returns
        -------
        ndarray, shape (5,)
        """
        return np.array([self.o1, self.o2, self.a1, self.a2, self.w])

    def __call__(self, t):
        """Desired position, velocity and acceleration at time(s) ``t``, eq. (67).

        Parameters
        ----------
        t : float or array_like, shape (T,)
            Time [s].

        Returns
        -------
        qd, dqd, ddqd : ndarray, shape (2,) or (T, 2)
            [rad], [rad/s], [rad/s^2].

        Raises
        ------
        InputTypeError
            ``t`` is not numbers (a string, None).
        InputError
            ``t`` has more than one dimension, or an entry is not finite.
        """
        t = finite_array(t, "t", what="a number or a 1-D array [s]", max_ndim=1)
        r = reference_terms(self.o1, self.o2, self.a1, self.a2, self.w, t)
        return (np.stack(r[0:2], -1), np.stack(r[2:4], -1), np.stack(r[4:6], -1))

    def bounds(self) -> dict[str, np.ndarray]:
        """Upper bounds of |qd|, |qd'|, |qd''| per joint (used by Theorem 1's condition (18)).

        Returns
        -------
        dict of str to ndarray, shape (2,)
            ``"qd"`` [rad], ``"dqd"`` [rad/s], ``"ddqd"`` [rad/s^2].
        """
        a = np.array([self.a1, self.a2])
        return {"qd": np.abs([self.o1, self.o2]) + a, "dqd": a * self.w, "ddqd": a * self.w**2}
