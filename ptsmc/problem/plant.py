r"""The planar 2-link arm of the paper: eq. (1)-(4), (66) and Table 2.

Model (point masses at the link tips):

.. math::  M(q)\,\ddot q + N(q, \dot q) + F(\dot q) + G(q) = \tau + d(t)

The paper's arm moves in a horizontal plane (G = 0, ``gravity = 0`` in ``data/plant.toml``). With
``gravity = g > 0`` the arm moves in a vertical plane, angles measured from the horizontal:
``G1 = (m1 + m2) g L1 cos q1 + m2 g L2 cos(q1 + q2)``, ``G2 = m2 g L2 cos(q1 + q2)``, the gradient of
the potential energy ``V = (m1 + m2) g L1 sin q1 + m2 g L2 sin(q1 + q2)``.

==========  ======  ==============================
parameter   unit    meaning
==========  ======  ==============================
m1, m2      kg      link (tip) masses
L1, L2      m       link lengths
v1, v2      N m s   viscous friction
p1, p2      N m     Coulomb friction
gravity     m/s^2   gravitational acceleration in the plane of motion (0: horizontal plane)
==========  ======  ==============================

The values of Table 2 live in ``data/plant.toml`` (read by :func:`ptsmc.problem.dataset.load_dataset`),
never in code.

Batch convention (everywhere in ptsmc): joint vectors have shape ``(2,)`` or ``(N, 2)`` (batch axis
first); matrices then have shape ``(2, 2)`` or ``(N, 2, 2)``.

The elementwise kernels ``inertia_terms``, ``coriolis_terms``, ``friction_terms``,
``gravity_terms``, ``acceleration_terms`` (and the ``*_from_cos`` / ``*_from_sin`` / ``*_from_trig``
forms, which take the sines and cosines as arguments) are the one statement of eq. (66) in ptsmc.
They use arithmetic and the primitives of :mod:`ptsmc.problem.elementwise` only, so they run on numpy
arrays from Python and compile, inlined, into the batch simulator's vectorised lane loops
(:mod:`ptsmc.simulation._engine.kernel`), which passes its own vectorisable sine and cosine.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
from numba.extending import register_jitable

from ptsmc._util.validate import (
    as_joint_array,
    check_complete,
    check_keys,
    finite_array,
    finite_float,
    nonnegative_float,
    positive_float,
)
from ptsmc._util.validate import table as as_table
from ptsmc.errors import InputError, InputTypeError
from ptsmc.problem.elementwise import sgn

__all__ = [
    "Plant",
    "InertiaBounds",
    "PLANT_FIELDS",
    "PLANT_TOML_FIELDS",
    "inertia_terms",
    "inertia_from_cos",
    "coriolis_terms",
    "coriolis_from_sin",
    "friction_terms",
    "gravity_terms",
    "gravity_from_cos",
    "acceleration_terms",
    "inverse_dynamics_from_trig",
    "forward_dynamics_from_trig",
]

# --------------------------------------------------------------------------------------------
# Elementwise kernels (numpy and numba share these)
# --------------------------------------------------------------------------------------------


@register_jitable
def inertia_terms(m1, m2, L1, L2, q2):
    """Entries (M11, M12, M22) of the inertia matrix, eq. (66); elementwise in ``q2``.

    Parameters
    ----------
    m1, m2, L1, L2 : float
        Link masses [kg] and lengths [m].
    q2 : float or ndarray
        Elbow angle [rad].

    Returns
    -------
    m11, m12, m22 : float or ndarray
        Shaped like ``q2`` [kg m^2].
    """
    return inertia_from_cos(m1, m2, L1, L2, np.cos(q2))


@register_jitable
def inertia_from_cos(m1, m2, L1, L2, c2):
    """Entries (M11, M12, M22) of eq. (66) given ``c2 = cos q2`` (the simulator's own cosine).

    Parameters
    ----------
    m1, m2, L1, L2 : float
        Link masses [kg] and lengths [m].
    c2 : float or ndarray
        cos q2.

    Returns
    -------
    m11, m12, m22 : float or ndarray
        Shaped like ``c2`` [kg m^2].
    """
    m2l2 = m2 * L2 * L2
    m12c = m2 * L1 * L2 * c2
    m11 = (m1 + m2) * L1 * L1 + m2l2 + 2.0 * m12c
    m12 = m2l2 + m12c
    m22 = m2l2 + 0.0 * c2
    return m11, m12, m22


@register_jitable
def coriolis_terms(m2, L1, L2, q2, dq1, dq2):
    """Coriolis/centrifugal vector N(q, q') = (n1, n2), eq. (66); elementwise.

    Parameters
    ----------
    m2, L1, L2 : float
        Mass of link 2 [kg] and link lengths [m].
    q2, dq1, dq2 : float or ndarray
        Elbow angle [rad] and joint velocities [rad/s].

    Returns
    -------
    n1, n2 : float or ndarray
        [N m].
    """
    return coriolis_from_sin(m2, L1, L2, np.sin(q2), dq1, dq2)


@register_jitable
def coriolis_from_sin(m2, L1, L2, s2, dq1, dq2):
    """Coriolis/centrifugal vector N of eq. (66) given ``s2 = sin q2``.

    Parameters
    ----------
    m2, L1, L2 : float
        Mass of link 2 [kg] and link lengths [m].
    s2 : float or ndarray
        sin q2.
    dq1, dq2 : float or ndarray
        Joint velocities [rad/s].

    Returns
    -------
    n1, n2 : float or ndarray
        [N m].
    """
    hs = m2 * L1 * L2 * s2
    n1 = -hs * (2.0 * dq1 * dq2 + dq2 * dq2)
    n2 = hs * dq1 * dq1
    return n1, n2


@register_jitable
def friction_terms(v1, v2, p1, p2, dq1, dq2):
    """Friction F(q') = (v1 q1' + p1 sgn q1', v2 q2' + p2 sgn q2'), eq. (66); elementwise.

    Parameters
    ----------
    v1, v2, p1, p2 : float
        Viscous [N m s] and Coulomb [N m] coefficients.
    dq1, dq2 : float or ndarray
        Joint velocities [rad/s].

    Returns
    -------
    f1, f2 : float or ndarray
        [N m].
    """
    return v1 * dq1 + p1 * sgn(dq1), v2 * dq2 + p2 * sgn(dq2)


@register_jitable
def gravity_terms(m1, m2, L1, L2, g, q1, q2):
    """Gravity vector G(q) = (G1, G2) of a vertical-plane arm, angles from the horizontal.

    ``G1 = (m1 + m2) g L1 cos q1 + m2 g L2 cos(q1 + q2)``, ``G2 = m2 g L2 cos(q1 + q2)``: the gradient
    of the potential energy of the two tip masses (see :meth:`Plant.potential_energy`). Zero for
    Table 2's horizontal plane (``g = 0``).

    Parameters
    ----------
    m1, m2, L1, L2 : float
        Link masses [kg] and lengths [m].
    g : float
        Gravitational acceleration in the arm's plane [m/s^2].
    q1, q2 : float or ndarray
        Joint angles [rad].

    Returns
    -------
    G1, G2 : float or ndarray
        [N m].
    """
    return gravity_from_cos(m1, m2, L1, L2, g, np.cos(q1), np.cos(q1 + q2))


@register_jitable
def gravity_from_cos(m1, m2, L1, L2, g, c1, c12):
    """Gravity vector G(q) given ``c1 = cos q1`` and ``c12 = cos(q1 + q2)``.

    Parameters
    ----------
    m1, m2, L1, L2 : float
        Link masses [kg] and lengths [m].
    g : float
        Gravitational acceleration in the arm's plane [m/s^2].
    c1, c12 : float or ndarray
        cos q1 and cos(q1 + q2).

    Returns
    -------
    G1, G2 : float or ndarray
        [N m].
    """
    g2 = m2 * g * L2 * c12
    return (m1 + m2) * g * L1 * c1 + g2, g2


@register_jitable
def acceleration_terms(m11, m12, m22, r1, r2):
    """Solve M a = r for a 2x2 symmetric M (exact closed form of ``np.linalg.solve``), eq. (1).

    Parameters
    ----------
    m11, m12, m22 : float or ndarray
        Entries of M [kg m^2].
    r1, r2 : float or ndarray
        Right-hand side [N m].

    Returns
    -------
    a1, a2 : float or ndarray
        The solution [rad/s^2].
    """
    det = m11 * m22 - m12 * m12
    return (m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det


@register_jitable
def inverse_dynamics_from_trig(m1, m2, L1, L2, v1, v2, p1, p2, g, s2, c2, c1, c12, w1, w2, a1, a2):
    """Torque M(q) a + N(q, q') + F(q') + G(q) that gives the acceleration ``a``, eq. (1) and (66).

    The model-based laws (CTC, SMC) evaluate it with their nominal model; the trigonometric values
    are arguments so that the batch kernel passes its own vectorisable sine and cosine.

    Parameters
    ----------
    m1, m2, L1, L2, v1, v2, p1, p2 : float
        Plant parameters (Table 2 units).
    g : float or None
        Gravitational acceleration in the arm's plane [m/s^2]. None: G is not evaluated (the
        horizontal plane; compiled, the gravity code is removed); 0 gives G = 0 as well.
    s2, c2, c1, c12 : float or ndarray
        sin q2, cos q2, cos q1, cos(q1 + q2).
    w1, w2 : float or ndarray
        Joint velocities [rad/s].
    a1, a2 : float or ndarray
        Joint accelerations [rad/s^2].

    Returns
    -------
    u1, u2 : float or ndarray
        Joint torques [N m].
    """
    m11, m12, m22 = inertia_from_cos(m1, m2, L1, L2, c2)
    n1, n2 = coriolis_from_sin(m2, L1, L2, s2, w1, w2)
    f1, f2 = friction_terms(v1, v2, p1, p2, w1, w2)
    u1 = m11 * a1 + m12 * a2 + n1 + f1
    u2 = m12 * a1 + m22 * a2 + n2 + f2
    if g is not None:
        g1, g2 = gravity_from_cos(m1, m2, L1, L2, g, c1, c12)
        u1 = u1 + g1
        u2 = u2 + g2
    return u1, u2


@register_jitable
def forward_dynamics_from_trig(m1, m2, L1, L2, v1, v2, p1, p2, g, s2, c2, c1, c12, w1, w2, u1, u2):
    """Joint accelerations q'' = M(q)^-1 (u - N - F - G) for the total torque ``u = tau + d``, eq. (1).

    Parameters
    ----------
    m1, m2, L1, L2, v1, v2, p1, p2 : float
        Plant parameters (Table 2 units).
    g : float or None
        Gravitational acceleration in the arm's plane [m/s^2]; None: G not evaluated (as
        :func:`inverse_dynamics_from_trig`).
    s2, c2, c1, c12 : float or ndarray
        sin q2, cos q2, cos q1, cos(q1 + q2).
    w1, w2 : float or ndarray
        Joint velocities [rad/s].
    u1, u2 : float or ndarray
        Total joint torques tau + d [N m].

    Returns
    -------
    a1, a2 : float or ndarray
        [rad/s^2].
    """
    m11, m12, m22 = inertia_from_cos(m1, m2, L1, L2, c2)
    n1, n2 = coriolis_from_sin(m2, L1, L2, s2, w1, w2)
    f1, f2 = friction_terms(v1, v2, p1, p2, w1, w2)
    r1 = u1 - n1 - f1
    r2 = u2 - n2 - f2
    if g is not None:
        g1, g2 = gravity_from_cos(m1, m2, L1, L2, g, c1, c12)
        r1 = r1 - g1
        r2 = r2 - g2
    return acceleration_terms(m11, m12, m22, r1, r2)


# --------------------------------------------------------------------------------------------
# Parameters
# --------------------------------------------------------------------------------------------

#: the parameters of a Plant, in the order of :meth:`Plant.as_array`
PLANT_FIELDS = ("m1", "m2", "L1", "L2", "v1", "v2", "p1", "p2")
#: units of :data:`PLANT_FIELDS`
PLANT_UNITS = ("kg", "kg", "m", "m", "N m s", "N m s", "N m", "N m")
#: every key of a ``[plant]`` table: the eight Table 2 parameters and the gravitational acceleration
PLANT_TOML_FIELDS = PLANT_FIELDS + ("gravity",)


def _vector(a, b) -> np.ndarray:
    """Stack two broadcastable float arrays on a new last axis: shape (..., 2) (Plant's vectors)."""
    out = np.empty(np.broadcast_shapes(np.shape(a), np.shape(b)) + (2,))
    out[..., 0] = a
    out[..., 1] = b
    return out


def _matrix(a11, a12, a21, a22) -> np.ndarray:
    """Assemble 2x2 matrices from broadcastable float entries: shape (..., 2, 2)."""
    shape = np.broadcast_shapes(np.shape(a11), np.shape(a12), np.shape(a21), np.shape(a22))
    out = np.empty(shape + (2, 2))
    out[..., 0, 0] = a11
    out[..., 0, 1] = a12
    out[..., 1, 0] = a21
    out[..., 1, 1] = a22
    return out


@dataclass(frozen=True)
class InertiaBounds:
    """Bounds m_ij^- <= m_ij(q) <= m_ij^+ of Assumption 1, eq. (11), over a q2 range [kg m^2]."""

    m11: tuple[float, float]
    m12: tuple[float, float]
    m22: tuple[float, float]
    q2_range: tuple[float, float]

    def lower(self) -> np.ndarray:
        """Return the matrix of lower bounds [[m11-, m12-], [m12-, m22-]].

        Returns
        -------
        ndarray, shape (2, 2)
            [kg m^2].
        """
        return np.array([[self.m11[0], self.m12[0]], [self.m12[0], self.m22[0]]])

    def upper(self) -> np.ndarray:
        """Return the matrix of upper bounds [[m11+, m12+], [m12+, m22+]].

        Returns
        -------
        ndarray, shape (2, 2)
            [kg m^2].
        """
        return np.array([[self.m11[1], self.m12[1]], [self.m12[1], self.m22[1]]])


@dataclass(frozen=True)
class Plant:
    """Table 2 arm, eq. (66): validated physical parameters (SI units).

    Parameters
    ----------
    m1, m2 : float
        Link masses [kg], > 0.
    L1, L2 : float
        Link lengths [m], > 0.
    v1, v2 : float
        Viscous friction coefficients [N m s], >= 0.
    p1, p2 : float
        Coulomb friction levels [N m], >= 0.
    gravity : float, keyword
        Gravitational acceleration g [m/s^2] in the plane of motion, >= 0, required: 0 for the
        paper's horizontal plane, 9.81 for a vertical plane (see :meth:`gravity_torque`). Data
        files state it (``data/plant.toml``).

    Raises
    ------
    InputError
        A parameter is not a finite number in its range, or M(q) is not positive definite.

    Notes
    -----
    No parameter has a default: the paper's values are read from data
    (``load_dataset().plant``).
    """

    m1: float
    m2: float
    L1: float
    L2: float
    v1: float
    v2: float
    p1: float
    p2: float
    gravity: float = field(kw_only=True)

    def __post_init__(self):
        for name in ("m1", "m2", "L1", "L2"):
            object.__setattr__(self, name, positive_float(getattr(self, name), name))
        for name in ("v1", "v2", "p1", "p2", "gravity"):
            object.__setattr__(self, name, nonnegative_float(getattr(self, name), name))
        # det M(q) = m1 m2 L1^2 L2^2 + m2^2 L1^2 L2^2 sin^2 q2: its minimum over q2 (at q2 = 0).
        with np.errstate(over="ignore", invalid="ignore"):
            m11, m12, m22 = inertia_terms(self.m1, self.m2, self.L1, self.L2, 0.0)
            det = m11 * m22 - m12 * m12
        if not all(math.isfinite(v) for v in (m11, m12, m22, det)):
            raise InputError(f"inertia matrix M(q) of {self} overflows (entries must be finite); "
                             f"use SI units of a realistic arm")
        if not (m11 > 0 and det > 0):
            raise InputError(f"inertia matrix M(q) of {self} is not positive definite")

    def __repr__(self) -> str:
        """Return ``Plant(m1=..., ..., p2=..., gravity=...)``: every field, so ``eval(repr(p)) == p``."""
        return f"Plant({', '.join(f'{f}={getattr(self, f)!r}' for f in PLANT_TOML_FIELDS)})"

    # ---- construction -------------------------------------------------------------------
    @classmethod
    def from_dict(cls, params: dict, where: str = "plant") -> Plant:
        """Build from a mapping with exactly the keys of :data:`PLANT_TOML_FIELDS`.

        Parameters
        ----------
        params : Mapping
            m1, m2, L1, L2, v1, v2, p1, p2, gravity (all required).
        where : str
            Prefix of the error message (e.g. the file and table).

        Returns
        -------
        Plant

        Raises
        ------
        InputError
            ``params`` is not a mapping, lacks a key, has an unknown key or a bad value.
        """
        check_keys(as_table(params, where), PLANT_TOML_FIELDS, where)
        check_complete(params, PLANT_TOML_FIELDS, where)
        try:
            return cls(**params)
        except ValueError as exc:
            raise InputError(f"{where}: {exc}") from None

    def perturbed(self, mass_scale: float = 1.0, length_scale: float = 1.0,
                  friction_scale: float = 1.0) -> Plant:
        """Return a copy with masses, lengths and friction coefficients scaled (scenario 1).

        Gravity is kept: it is the environment, not a parameter of the arm.

        Parameters
        ----------
        mass_scale, length_scale : float
            Factors on m1, m2 and on L1, L2, > 0.
        friction_scale : float
            Factor on v1, v2, p1, p2, >= 0.

        Returns
        -------
        Plant
        """
        ms = positive_float(mass_scale, "mass_scale")
        ls = positive_float(length_scale, "length_scale")
        fs = nonnegative_float(friction_scale, "friction_scale")
        return dataclasses.replace(
            self, m1=self.m1 * ms, m2=self.m2 * ms, L1=self.L1 * ls, L2=self.L2 * ls,
            v1=self.v1 * fs, v2=self.v2 * fs, p1=self.p1 * fs, p2=self.p2 * fs)

    def frictionless(self) -> Plant:
        """Return a copy with v = p = 0 (energy is then conserved under tau = 0).

        Returns
        -------
        Plant
        """
        return dataclasses.replace(self, v1=0.0, v2=0.0, p1=0.0, p2=0.0)

    def as_array(self) -> np.ndarray:
        """Return the eight Table 2 parameters as a float array, in the order of :data:`PLANT_FIELDS`.

        ``gravity`` is not included (see :meth:`packed`).

        Returns
        -------
        ndarray, shape (8,)
            m1, m2, L1, L2, v1, v2, p1, p2.
        """
        return np.array([getattr(self, f) for f in PLANT_FIELDS], dtype=float)

    def packed(self) -> np.ndarray:
        """Return all nine parameters for the compiled simulator.

        Returns
        -------
        ndarray, shape (9,)
            m1, m2, L1, L2, v1, v2, p1, p2, gravity (:data:`PLANT_TOML_FIELDS`).
        """
        return np.array([getattr(self, f) for f in PLANT_TOML_FIELDS], dtype=float)

    # ---- dynamics ---------------------------------------------------------------------------
    def mass_matrix(self, q) -> np.ndarray:
        """Inertia matrix M(q), eq. (66).

        Parameters
        ----------
        q : array_like, shape (2,) or (N, 2)
            Joint angles [rad].

        Returns
        -------
        ndarray, shape (2, 2) or (N, 2, 2)
            Symmetric positive definite M(q) [kg m^2].
        """
        q = as_joint_array(q, "q")
        return self.mass_matrix_q2(q[..., 1])

    def mass_matrix_q2(self, q2) -> np.ndarray:
        """Inertia matrix M(q) of eq. (66) as a function of q2 alone (M does not depend on q1).

        The one place where the entries of :func:`inertia_terms` are assembled into matrices.

        Parameters
        ----------
        q2 : float or array_like
            Elbow angle(s) [rad], finite.

        Returns
        -------
        ndarray, shape ``q2.shape + (2, 2)``
            [kg m^2].
        """
        q2 = finite_array(q2, "q2", what="a finite number or array [rad]")
        m11, m12, m22 = inertia_terms(self.m1, self.m2, self.L1, self.L2, q2)
        return _matrix(m11, m12, m12, m22)

    def coriolis(self, q, dq) -> np.ndarray:
        """Coriolis and centrifugal vector N(q, q'), eq. (66).

        Parameters
        ----------
        q, dq : array_like, shape (2,) or (N, 2)
            Joint angles [rad] and velocities [rad/s].

        Returns
        -------
        ndarray, shape like ``q``
            [N m].
        """
        q, dq = self._pair(q, dq)
        return _vector(*coriolis_terms(self.m2, self.L1, self.L2, q[..., 1], dq[..., 0], dq[..., 1]))

    def coriolis_matrix(self, q, dq) -> np.ndarray:
        r"""Matrix C(q, q') of the Christoffel symbols of M(q), eq. (66): N = C q', M' - 2C skew.

        .. math::  C_{ij} = \sum_k c_{ijk}\,\dot q_k, \qquad
                   c_{ijk} = \tfrac12 \left(\frac{\partial M_{ij}}{\partial q_k}
                   + \frac{\partial M_{ik}}{\partial q_j}
                   - \frac{\partial M_{jk}}{\partial q_i}\right),

        from the one statement of M (:func:`inertia_from_cos`; M depends on q2 only). For the
        point-mass arm ``C = m2 L1 L2 sin(q2) [[-q2', -(q1' + q2')], [q1', 0]]``.

        Parameters
        ----------
        q, dq : array_like, shape (2,) or (N, 2)
            Joint angles [rad] and velocities [rad/s].

        Returns
        -------
        ndarray, shape (2, 2) or (N, 2, 2)
            [kg m^2 / s].
        """
        q, dq = self._pair(q, dq)
        d11, d12, d22 = self._inertia_gradient(q[..., 1])
        w1, w2 = dq[..., 0], dq[..., 1]
        p = d11 * w1 + d12 * w2          # (dM/dq2 q')_1; its second entry enters C only via M'
        return _matrix(0.5 * d11 * w2, 0.5 * (d12 * w2 + p), 0.5 * (d12 * w2 - p), 0.5 * d22 * w2)

    def mass_matrix_dot(self, q, dq) -> np.ndarray:
        """Time derivative M'(q, q') = dM/dq2 * q2' of eq. (66) (M depends on q2 only).

        Parameters
        ----------
        q, dq : array_like, shape (2,) or (N, 2)
            Joint angles [rad] and velocities [rad/s].

        Returns
        -------
        ndarray, shape (2, 2) or (N, 2, 2)
            [kg m^2 / s].
        """
        q, dq = self._pair(q, dq)
        d11, d12, d22 = self._inertia_gradient(q[..., 1])
        w2 = dq[..., 1]
        return _matrix(d11 * w2, d12 * w2, d12 * w2, d22 * w2)

    def _inertia_gradient(self, q2):
        """Entries of dM/dq2 of eq. (66): M is affine in cos q2, so -sin q2 times its slope."""
        one = inertia_from_cos(self.m1, self.m2, self.L1, self.L2, 1.0)
        zero = inertia_from_cos(self.m1, self.m2, self.L1, self.L2, 0.0)
        s2 = np.sin(q2)
        return tuple(-s2 * (a - b) for a, b in zip(one, zero, strict=True))

    def friction(self, dq) -> np.ndarray:
        """Friction torque F(q') = v q' + p sgn(q'), eq. (66).

        Parameters
        ----------
        dq : array_like, shape (2,) or (N, 2)
            Joint velocities [rad/s].

        Returns
        -------
        ndarray, shape like ``dq``
            [N m].
        """
        dq = as_joint_array(dq, "dq")
        return _vector(*friction_terms(self.v1, self.v2, self.p1, self.p2, dq[..., 0], dq[..., 1]))

    def gravity_torque(self, q) -> np.ndarray:
        """Gravity torque G(q) [N m] (zero on the horizontal plane of Table 2).

        Parameters
        ----------
        q : array_like, shape (2,) or (N, 2)
            Joint angles [rad], from the horizontal.

        Returns
        -------
        ndarray, shape like ``q``
            [N m].
        """
        q = as_joint_array(q, "q")
        return _vector(*gravity_terms(self.m1, self.m2, self.L1, self.L2, self.gravity,
                                      q[..., 0], q[..., 1]))

    def forward_dynamics(self, q, dq, tau, disturbance=None) -> np.ndarray:
        """Joint accelerations q'' = M(q)^-1 (tau + d - N - F - G), eq. (1) with gravity.

        Parameters
        ----------
        q, dq : array_like, shape (2,) or (N, 2)
            Joint angles [rad] and velocities [rad/s].
        tau : array_like, same shape
            Joint torques [N m].
        disturbance : array_like, same shape, optional
            External torque d(t) [N m] (scenario 3).

        Returns
        -------
        ndarray, shape like ``q``
            [rad/s^2].
        """
        q, dq = self._pair(q, dq)
        tau = as_joint_array(tau, "tau")
        if tau.shape != q.shape:
            raise InputError(f"tau must have shape {q.shape}, got {tau.shape}")
        u = tau
        if disturbance is not None:
            d = as_joint_array(disturbance, "disturbance")
            if d.shape != q.shape:
                raise InputError(f"disturbance must have shape {q.shape}, got {d.shape}")
            u = tau + d
        q1, q2 = q[..., 0], q[..., 1]
        return _vector(*forward_dynamics_from_trig(
            *self.packed(), np.sin(q2), np.cos(q2), np.cos(q1), np.cos(q1 + q2),
            dq[..., 0], dq[..., 1], u[..., 0], u[..., 1]))

    def coupling_torque(self, q, dq, ddq) -> dict[str, np.ndarray]:
        r"""Independent joint decomposition, eq. (2)-(4): ``m_ii(q) q_i'' + d_i = tau_i``.

        Each joint is seen as a single inertia ``m_ii(q)`` driven by its torque and disturbed
        by the coupling torque ``d_i``, eq. (4):

        .. math::  d_i = \sum_{j \neq i} m_{ij}(q)\,\ddot q_j + n_i(q, \dot q) + f_i(\dot q) + g_i(q),

        so ``m_ii q_i'' + d_i`` equals ``tau_i = (M(q) q'' + N(q, q') + F(q') + G(q))_i`` of eq. (1)
        (``g_i = 0`` on the paper's horizontal plane).

        Parameters
        ----------
        q, dq, ddq : array_like, shape (2,) or (N, 2)
            Joint angles [rad], velocities [rad/s] and accelerations [rad/s^2], one shape.

        Returns
        -------
        dict of str to ndarray, each shaped like ``q`` [N m]
            ``"inertial"`` (m_ii q_i''), ``"cross"`` (sum_{j != i} m_ij q_j''), ``"coriolis"``
            (n_i), ``"friction"`` (f_i), ``"gravity"`` (g_i), ``"d"`` (cross + coriolis +
            friction + gravity, eq. 4) and
            ``"tau"`` (inertial + d, the torque of eq. 1).

        Raises
        ------
        InputError
            An argument is not finite or not of shape (2,) or (N, 2), or the shapes differ.
        """
        q, dq = self._pair(q, dq)
        ddq = as_joint_array(ddq, "ddq")
        if ddq.shape != q.shape:
            raise InputError(f"ddq must have shape {q.shape} like q, got {ddq.shape}")
        M = self.mass_matrix(q)
        inertial = np.diagonal(M, axis1=-2, axis2=-1) * ddq
        cross = np.einsum("...ij,...j->...i", M, ddq) - inertial
        cor = self.coriolis(q, dq)
        fr = self.friction(dq)
        gr = self.gravity_torque(q)
        d = cross + cor + fr + gr
        return {"inertial": inertial, "cross": cross, "coriolis": cor, "friction": fr,
                "gravity": gr, "d": d, "tau": inertial + d}

    def kinetic_energy(self, q, dq) -> np.ndarray:
        """Kinetic energy T = 1/2 q'^T M(q) q'.

        Parameters
        ----------
        q, dq : array_like, shape (2,) or (N, 2)
            Joint angles [rad] and velocities [rad/s].

        Returns
        -------
        float or ndarray, shape (N,)
            [J].
        """
        q, dq = self._pair(q, dq)
        M = self.mass_matrix(q)
        return 0.5 * np.einsum("...i,...ij,...j->...", dq, M, dq)

    def potential_energy(self, q) -> np.ndarray:
        """Potential energy V = (m1 + m2) g L1 sin q1 + m2 g L2 sin(q1 + q2) (0 at q1 = q1 + q2 = 0).

        Zero on the horizontal plane (``gravity = 0``); G(q) = dV/dq (:meth:`gravity_torque`),
        and V is built from the one statement of G (:func:`gravity_from_cos`).

        Parameters
        ----------
        q : array_like, shape (2,) or (N, 2)
            Joint angles [rad], from the horizontal.

        Returns
        -------
        float or ndarray, shape (N,)
            [J].
        """
        q = as_joint_array(q, "q")
        # G(q) of gravity_from_cos is a cos q1 + b cos(q1 + q2), b cos(q1 + q2): the gradient of
        # V = a sin q1 + b sin(q1 + q2), which is G1 with every cosine replaced by its sine
        return gravity_from_cos(self.m1, self.m2, self.L1, self.L2, self.gravity,
                                np.sin(q[..., 0]), np.sin(q[..., 0] + q[..., 1]))[0]

    def energy(self, q, dq) -> np.ndarray:
        """Total mechanical energy T + V: conserved when frictionless with tau = d = 0.

        Parameters
        ----------
        q, dq : array_like, shape (2,) or (N, 2)
            Joint angles [rad] and velocities [rad/s].

        Returns
        -------
        float or ndarray, shape (N,)
            [J].
        """
        return self.kinetic_energy(q, dq) + self.potential_energy(q)

    def inertia_bounds(self, q2_range: tuple[float, float] = (-math.pi, math.pi)) -> InertiaBounds:
        """Bounds of Assumption 1, eq. (11), over ``q2_range`` (exact: M is affine in cos q2).

        For Table 2 over all q2: M11 in [10, 14], M12 in [0, 2], M22 = 1.

        Parameters
        ----------
        q2_range : pair of float
            Range (low, high) of the elbow angle [rad]; default a full turn.

        Returns
        -------
        InertiaBounds

        Raises
        ------
        InputTypeError
            ``q2_range`` is a string, or an end is not a number.
        InputError
            ``q2_range`` is not two values, an end is not finite, or low > high.
        """
        if isinstance(q2_range, str | bytes):
            raise InputTypeError(f"q2_range must be a pair (low, high) of numbers [rad], got the "
                                 f"string {q2_range!r}")
        ends = np.asarray(q2_range, dtype=object)
        if ends.shape != (2,):
            raise InputError(f"q2_range must be a pair (low, high) of numbers [rad], "
                             f"got {q2_range!r}")
        lo, hi = (finite_float(v, f"q2_range[{i}]") for i, v in enumerate(ends))
        if lo > hi:
            raise InputError(f"q2_range must have low <= high, got ({lo}, {hi})")
        if hi - lo >= 2.0 * math.pi:  # a whole turn: cos q2 takes every value in [-1, 1]
            cands = [0.0, math.pi]
        else:  # the ends and the (at most three) multiples of pi between them
            cands = [lo, hi] + [k * math.pi for k in range(math.ceil(lo / math.pi),
                                                           math.floor(hi / math.pi) + 1)]
        c = np.cos(np.array(cands))
        cmin, cmax = float(c.min()), float(c.max())
        m11a, m12a, m22a = inertia_terms(self.m1, self.m2, self.L1, self.L2, np.arccos([cmin]))
        m11b, m12b, m22b = inertia_terms(self.m1, self.m2, self.L1, self.L2, np.arccos([cmax]))
        return InertiaBounds(m11=(float(m11a[0]), float(m11b[0])),
                             m12=(float(m12a[0]), float(m12b[0])),
                             m22=(float(m22a[0]), float(m22b[0])), q2_range=(lo, hi))

    def _pair(self, q, dq):
        q = as_joint_array(q, "q")
        dq = as_joint_array(dq, "dq")
        if q.shape != dq.shape:
            raise InputError(f"q and dq must have the same shape, got {q.shape} and {dq.shape}")
        return q, dq
