r"""The proposed law (eq. 5-8, Remark 3) and the three comparison controllers of section 6.

All controllers share one interface::

    tau = controller.torque(t, q, dq, qd, dqd, ddqd)

with ``q, dq`` the *measured* joint angles [rad] and velocities [rad/s] (noise is added before the
controller sees them), ``qd, dqd, ddqd`` the reference of eq. (67); every argument has shape
``(2,)`` or ``(N, 2)`` and ``tau`` [N m] has the same shape. Errors follow the paper:
``e = qd - q``, ``e' = qd' - q'`` (eq. 5-6), ``s = e' + c e`` (eq. 7).

The control laws themselves are the elementwise kernels ``*_terms`` below, dispatched by
:func:`control_from_trig`: plain numpy code, registered with numba, the one statement of each law
in ptsmc. :meth:`Controller.torque` calls them on arrays; the batch simulator
(:mod:`ptsmc.simulation._engine.kernel`) compiles them into its vectorised lane loops.
Model-based controllers (CTC, SMC) carry their own *nominal* model (a :class:`Plant`), which stays
nominal when the plant is perturbed (scenario 1). No gain has a default: the paper's (Remark 3) and
the comparison gains are read from ``data/gains.toml`` (``load_dataset().controllers``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import types
from numba.extending import overload, register_jitable

from ptsmc._util.validate import as_joint_array, check_keys, finite_array, instance, pair, positive_float
from ptsmc.errors import InputError, InputTypeError
from ptsmc.problem.elementwise import sat, sgn
from ptsmc.problem.names import COMPARED, CONTROLLER_NAMES  # every name; the paper's four
from ptsmc.problem.plant import Plant, inverse_dynamics_from_trig

__all__ = [
    "Controller",
    "ProposedController",
    "ComputedTorqueController",
    "SlidingModeController",
    "PDSMCController",
    "ZeroController",
    "CONTROLLER_NAMES",
    "CONTROLLER_LABELS",
    "COMPARED",
    "MODEL_BASED",
    "MODEL_BASED_CODES",
    "boundary_layer_gains",
    "gain_keys",
    "make_controller",
    "sat",
]

#: integer codes used by the compiled simulator
CODES = {name: i for i, name in enumerate(CONTROLLER_NAMES)}
#: the model-based laws: they carry a nominal model (a :class:`Plant`) and evaluate eq. (66),
#: with its angles, through it; the others read neither a model nor the measured angles' sines
MODEL_BASED = ("ctc", "smc")
#: the codes (:data:`CODES`) of :data:`MODEL_BASED`
MODEL_BASED_CODES = tuple(CODES[name] for name in MODEL_BASED)
N_GAINS = 8


# --------------------------------------------------------------------------------------------
# Elementwise laws (numpy and numba share these)
# --------------------------------------------------------------------------------------------


@register_jitable
def proposed_terms(kp1, kp2, h1, h2, c1, c2, phi, e1, e2, de1, de2):
    """Proposed law, eq. (8) with sgn -> sat(s/phi): tau_i = kp_i e_i + h_i sat(s_i / phi)."""
    s1 = de1 + c1 * e1
    s2 = de2 + c2 * e2
    return kp1 * e1 + h1 * sat(s1 / phi), kp2 * e2 + h2 * sat(s2 / phi)


@register_jitable
def ctc_acceleration(kp1, kp2, kv1, kv2, e1, e2, de1, de2, ddqd1, ddqd2):
    """Return the acceleration command of computed torque: qd'' + Kv e' + Kp e."""
    return ddqd1 + kv1 * de1 + kp1 * e1, ddqd2 + kv2 * de2 + kp2 * e2


@register_jitable
def smc_acceleration(c1, c2, de1, de2, ddqd1, ddqd2):
    """Return the equivalent-control acceleration of the standard SMC: qd'' + c e'."""
    return ddqd1 + c1 * de1, ddqd2 + c2 * de2


@register_jitable
def smc_switching(u1, u2, c1, c2, k1, k2, phi, e1, e2, de1, de2):
    """Add the switching term K sat(s / phi), s = e' + c e, to the model torque u."""
    return u1 + k1 * sat((de1 + c1 * e1) / phi), u2 + k2 * sat((de2 + c2 * e2) / phi)


@register_jitable
def pdsmc_terms(kp1, kp2, kd1, kd2, k1, k2, c1, c2, e1, e2, de1, de2):
    """PD-SMC [29]: tau = Kp e + Kd e' + K sgn(s), s = e' + c e (discontinuous, by design)."""
    return (kp1 * e1 + kd1 * de1 + k1 * sgn(de1 + c1 * e1),
            kp2 * e2 + kd2 * de2 + k2 * sgn(de2 + c2 * e2))


@register_jitable
def _proposed_law(g, n, gn, s2, c2, c1, c12, w1, w2, e1, e2, de1, de2, ddqd1, ddqd2):
    return proposed_terms(g[0], g[1], g[2], g[3], g[4], g[5], g[6], e1, e2, de1, de2)


@register_jitable
def _ctc_law(g, n, gn, s2, c2, c1, c12, w1, w2, e1, e2, de1, de2, ddqd1, ddqd2):
    a1, a2 = ctc_acceleration(g[0], g[1], g[2], g[3], e1, e2, de1, de2, ddqd1, ddqd2)
    return inverse_dynamics_from_trig(n[0], n[1], n[2], n[3], n[4], n[5], n[6], n[7], gn,
                                      s2, c2, c1, c12, w1, w2, a1, a2)


@register_jitable
def _smc_law(g, n, gn, s2, c2, c1, c12, w1, w2, e1, e2, de1, de2, ddqd1, ddqd2):
    a1, a2 = smc_acceleration(g[0], g[1], de1, de2, ddqd1, ddqd2)
    u1, u2 = inverse_dynamics_from_trig(n[0], n[1], n[2], n[3], n[4], n[5], n[6], n[7], gn,
                                        s2, c2, c1, c12, w1, w2, a1, a2)
    return smc_switching(u1, u2, g[0], g[1], g[2], g[3], g[4], e1, e2, de1, de2)


@register_jitable
def _pdsmc_law(g, n, gn, s2, c2, c1, c12, w1, w2, e1, e2, de1, de2, ddqd1, ddqd2):
    return pdsmc_terms(g[0], g[1], g[2], g[3], g[4], g[5], g[6], g[7], e1, e2, de1, de2)


@register_jitable
def _zero_law(g, n, gn, s2, c2, c1, c12, w1, w2, e1, e2, de1, de2, ddqd1, ddqd2):
    return 0.0 * e1, 0.0 * e2   # 0 * e: NaN in, NaN out


#: the laws by code (``CODES``), each f(g, n, gn, s2, c2, c1, c12, w1, w2, e1, e2, de1, de2,
#: ddqd1, ddqd2)
_LAWS = (_proposed_law, _ctc_law, _smc_law, _pdsmc_law, _zero_law)


def control_from_trig(code, g, n, gn, s2, c2, c1, c12, w1, w2, e1, e2, de1, de2, ddqd1, ddqd2):
    """Torque of the law ``code`` (see ``CODES``): the one dispatch of the five laws.

    Used by :meth:`Controller.torque` (numpy) and by the batch kernel, compiled: there ``code`` is a
    compile-time constant and only that law is compiled into the lane loop.

    Parameters
    ----------
    code : int
        Controller code (``CODES``).
    g : sequence of 8 floats
        Packed gains of the law (:meth:`Controller.packed`).
    n : sequence of floats
        Nominal model m1..p2 (the first 8 values are read) of the model-based laws (CTC, SMC);
        unused by the others.
    gn : float or None
        Gravity of the nominal model [m/s^2]; None: the law models no gravity (horizontal plane).
    s2, c2, c1, c12 : float or ndarray
        sin q2, cos q2, cos q1, cos(q1 + q2) of the *measured* angles (model-based laws only).
    w1, w2 : float or ndarray
        Measured joint velocities [rad/s].
    e1, e2, de1, de2 : float or ndarray
        Tracking errors qd - q [rad] and qd' - q' [rad/s].
    ddqd1, ddqd2 : float or ndarray
        Reference accelerations [rad/s^2].

    Returns
    -------
    tau1, tau2 : float or ndarray
        [N m].
    """
    return _LAWS[code](g, n, gn, s2, c2, c1, c12, w1, w2, e1, e2, de1, de2, ddqd1, ddqd2)


@overload(control_from_trig, inline="always")
def _control_from_trig_jit(code, g, n, gn, s2, c2, c1, c12, w1, w2, e1, e2, de1, de2, ddqd1, ddqd2):
    if not isinstance(code, types.IntegerLiteral):
        return None   # the kernel passes a literal code (numba.literally); nothing else compiles it
    law = _LAWS[code.literal_value]

    def impl(code, g, n, gn, s2, c2, c1, c12, w1, w2, e1, e2, de1, de2, ddqd1, ddqd2):
        return law(g, n, gn, s2, c2, c1, c12, w1, w2, e1, e2, de1, de2, ddqd1, ddqd2)

    return impl


def control_terms(code, g, nom, q1, q2, w1, w2, qd1, qd2, dqd1, dqd2, ddqd1, ddqd2):
    """Torque of the law ``code`` at the measured state, numpy (see :func:`control_from_trig`).

    Parameters
    ----------
    code : int
        Controller code (``CODES``).
    g : ndarray, shape (8,)
        Packed gains.
    nom : ndarray, shape (9,) or (8,)
        Nominal model (zeros(8) for the model-free laws).
    q1, q2, w1, w2 : float or ndarray
        Measured angles [rad] and velocities [rad/s].
    qd1, qd2, dqd1, dqd2, ddqd1, ddqd2 : float or ndarray
        Reference, eq. (67).

    Returns
    -------
    tau1, tau2 : float or ndarray
        [N m].
    """
    e1, e2 = qd1 - q1, qd2 - q2
    de1, de2 = dqd1 - w1, dqd2 - w2
    if code in MODEL_BASED_CODES:
        s2, c2, c1, c12 = np.sin(q2), np.cos(q2), np.cos(q1), np.cos(q1 + q2)
    else:
        s2 = c2 = c1 = c12 = 0.0
    gn = float(nom[8]) if len(nom) > 8 else None
    return control_from_trig(code, g, nom, gn, s2, c2, c1, c12, w1, w2, e1, e2, de1, de2, ddqd1,
                             ddqd2)


# --------------------------------------------------------------------------------------------
# Controller objects
# --------------------------------------------------------------------------------------------


class Controller:
    """Common interface: ``torque(t, q, dq, qd, dqd, ddqd)``; see the module docstring."""

    name: ClassVar[str]
    label: ClassVar[str]

    def packed(self) -> tuple[int, np.ndarray, np.ndarray]:
        """(code, gains[8], nominal model) for the compiled simulator.

        The nominal model is :meth:`Plant.packed` (m1..p2, gravity; 9 values) for the model-based
        laws (CTC, SMC) and zeros(8) for the model-free ones, which carry no model parameter.
        """
        raise NotImplementedError

    def torque(self, t, q, dq, qd, dqd, ddqd) -> np.ndarray:
        """Joint torques of the law (eq. 8 for the proposed one); see the module docstring.

        Parameters
        ----------
        t : float or array_like
            Time [s], finite (validated although every law here is time-invariant).
        q, dq : array_like, shape (2,) or (N, 2)
            Measured joint angles [rad] and velocities [rad/s].
        qd, dqd, ddqd : array_like, same shape
            Reference of eq. (67) [rad, rad/s, rad/s^2].

        Returns
        -------
        ndarray, shape like ``q``
            [N m].
        """
        _finite(t, "t")
        arrs = [as_joint_array(a, n) for a, n in
                zip((q, dq, qd, dqd, ddqd), ("q", "dq", "qd", "dqd", "ddqd"), strict=True)]
        shape = arrs[0].shape
        for a, n in zip(arrs, ("q", "dq", "qd", "dqd", "ddqd"), strict=True):
            if a.shape != shape:
                raise InputError(f"{n} must have shape {shape} like q, got {a.shape}")
        code, g, nom = self.packed()
        cols = [a[..., j] for a in arrs for j in (0, 1)]
        t1, t2 = control_terms(code, g, nom, *cols)
        return np.stack(np.broadcast_arrays(t1, t2), -1)

    def stiffness(self, q2) -> tuple[np.ndarray, np.ndarray]:
        """Torque-space gains (Kp_eff, Kd_eff), shape (..., 2, 2), of the law's linear region.

        Near e = e' = 0 (inside any boundary layer) the law is tau ~ Kp_eff e + Kd_eff e' + ...;
        the simulator uses this to bound the stable RK4 step.

        Parameters
        ----------
        q2 : float or array_like
            Elbow angle(s) [rad] (the model-based laws' stiffness depends on M(q)).

        Returns
        -------
        Kp_eff, Kd_eff : ndarray, shape ``q2.shape + (2, 2)``
            [N m/rad], [N m s/rad].
        """
        raise NotImplementedError


def _finite(x, name: str) -> np.ndarray:
    """``x`` as a float array of finite entries (see :func:`~ptsmc._util.validate.finite_array`)."""
    return finite_array(x, name)


def _check_stiffness(ctrl, kp_eff, kd_eff) -> None:
    """Refuse non-finite linear-region gains (huge h / phi would overflow the simulator)."""
    if not (np.all(np.isfinite(kp_eff)) and np.all(np.isfinite(kd_eff))):
        raise InputError(f"{type(ctrl).__name__}: effective stiffness of the boundary layer "
                         f"overflows (gains over phi must stay finite), got {ctrl}")


def _diag(a, b, q2):
    q2 = _finite(q2, "q2")
    z = np.zeros(np.shape(q2) + (2, 2))
    z[..., 0, 0] = a
    z[..., 1, 1] = b
    return z


def boundary_layer_gains(kp, h, c, phi) -> tuple[np.ndarray, np.ndarray]:
    r"""Stiffness and damping of eq. (8) inside the boundary layer ``|s_i| <= phi``.

    There ``sat(s/phi) = s/phi`` and ``s = e' + c e`` (eq. 7), so the law is the PD

    .. math::  \tau_i = (k_{p,i} + h_i c_i / \phi)\, e_i + (h_i / \phi)\, \dot e_i
               = K_{t,i}\, e_i + K_{d,i}\, \dot e_i .

    The one definition of ``Kt``, ``Kd``: :meth:`ProposedController.stiffness` (the step limit of
    the simulator) and the boundary-layer LMI (:mod:`ptsmc.analysis.lmi.design`) both use it.

    Parameters
    ----------
    kp, h : pair of float
        Proportional gain [N m/rad] and switching gain [N m], >= 0 (h = 0: no layer, Kd = 0).
    c : pair of float
        Sliding slope [1/s], > 0.
    phi : float
        Boundary-layer width [rad/s], > 0.

    Returns
    -------
    kt, kd : ndarray, shape (2,)
        Diagonals of Kt [N m/rad] and Kd [N m s/rad].

    Raises
    ------
    InputError
        A gain out of range, or ``h / phi`` so large that Kt or Kd overflows.
    """
    kp = np.array(pair(kp, "kp", nonnegative=True))
    h = np.array(pair(h, "h", nonnegative=True))
    c = np.array(pair(c, "c", positive=True))
    phi = positive_float(phi, "phi")
    with np.errstate(over="ignore", invalid="ignore"):
        kt, kd = kp + h * c / phi, h / phi
    if not (np.all(np.isfinite(kt)) and np.all(np.isfinite(kd))):
        raise InputError(f"boundary-layer stiffness kp + h c / phi, h / phi overflows (gains over "
                         f"phi must stay finite), got kp={kp.tolist()}, h={h.tolist()}, "
                         f"c={c.tolist()}, phi={phi}")
    return kt, kd


@dataclass(frozen=True)
class ProposedController(Controller):
    """Proposed model-free law, eq. (8) with the boundary layer of Remark 3.

    ``tau_i = kp_i e_i + h_i sat(s_i / phi)``, ``s_i = e_i' + c_i e_i``. The paper replaces sgn by
    "a saturation function with boundary values of +-0.05", read here as phi = 0.05. Inside the
    layer the law is a stiff PD: ``tau = (kp + h c / phi) e + (h / phi) e'``
    (:func:`boundary_layer_gains`).

    Parameters
    ----------
    kp, h, c : pair of float
        Proportional gain [N m/rad] and switching gain [N m], >= 0, and sliding slope [1/s],
        > 0 (Remark 3; read from ``data/gains.toml``).
    phi : float
        Boundary-layer width [rad/s], > 0.
    """

    kp: tuple
    h: tuple
    c: tuple
    phi: float
    name: ClassVar[str] = "proposed"
    label: ClassVar[str] = "Proposed P+SMC"

    def __post_init__(self):
        object.__setattr__(self, "kp", pair(self.kp, "kp", nonnegative=True))
        object.__setattr__(self, "h", pair(self.h, "h", nonnegative=True))
        object.__setattr__(self, "c", pair(self.c, "c", positive=True))
        object.__setattr__(self, "phi", positive_float(self.phi, "phi"))
        boundary_layer_gains(self.kp, self.h, self.c, self.phi)  # refuses an overflowing layer

    def packed(self):
        """See :meth:`Controller.packed`."""
        g = np.zeros(N_GAINS)
        g[:7] = [*self.kp, *self.h, *self.c, self.phi]
        return CODES["proposed"], g, np.zeros(8)

    def stiffness(self, q2):
        """See :meth:`Controller.stiffness`."""
        kt, kd = boundary_layer_gains(self.kp, self.h, self.c, self.phi)
        return _diag(kt[0], kt[1], q2), _diag(kd[0], kd[1], q2)


@dataclass(frozen=True)
class ComputedTorqueController(Controller):
    """Computed torque control [28]: ``tau = M^(q)(qd'' + Kv e' + Kp e) + N^(q, q') + F^(q') + G^(q)``.

    Parameters
    ----------
    kp : pair of float
        Position gains [1/s^2], > 0.
    kv : pair of float
        Velocity gains [1/s], > 0.
    model : Plant
        The nominal model M^, N^, F^, kept when the real plant is perturbed.
    """

    kp: tuple
    kv: tuple
    model: Plant
    name: ClassVar[str] = "ctc"
    label: ClassVar[str] = "CTC"

    def __post_init__(self):
        object.__setattr__(self, "kp", pair(self.kp, "kp", positive=True))
        object.__setattr__(self, "kv", pair(self.kv, "kv", positive=True))
        instance(self.model, Plant, "model")

    def packed(self):
        """See :meth:`Controller.packed`."""
        g = np.zeros(N_GAINS)
        g[:4] = [*self.kp, *self.kv]
        return CODES["ctc"], g, self.model.packed()

    def stiffness(self, q2):
        """See :meth:`Controller.stiffness`."""
        M = self.model.mass_matrix_q2(_finite(q2, "q2"))
        return M @ np.diag(self.kp), M @ np.diag(self.kv)


@dataclass(frozen=True)
class SlidingModeController(Controller):
    """Standard SMC: ``tau = M^(q)(qd'' + c e') + N^ + F^ + G^ + K sat(s / phi)``, ``s = e' + c e``.

    Equivalent control from the nominal model plus a switching term in a boundary layer phi.

    Parameters
    ----------
    c : pair of float
        Sliding slope [1/s], > 0.
    k : pair of float
        Switching gain [N m], >= 0.
    phi : float
        Boundary layer [rad/s], > 0.
    model : Plant
        Nominal model.
    """

    c: tuple
    k: tuple
    phi: float
    model: Plant
    name: ClassVar[str] = "smc"
    label: ClassVar[str] = "SMC"

    def __post_init__(self):
        object.__setattr__(self, "c", pair(self.c, "c", positive=True))
        object.__setattr__(self, "k", pair(self.k, "k", nonnegative=True))
        object.__setattr__(self, "phi", positive_float(self.phi, "phi"))
        instance(self.model, Plant, "model")
        with np.errstate(over="ignore", invalid="ignore"):
            _check_stiffness(self, *self.stiffness(0.0))

    def packed(self):
        """See :meth:`Controller.packed`."""
        g = np.zeros(N_GAINS)
        g[:5] = [*self.c, *self.k, self.phi]
        return CODES["smc"], g, self.model.packed()

    def stiffness(self, q2):
        """See :meth:`Controller.stiffness`."""
        M = self.model.mass_matrix_q2(_finite(q2, "q2"))
        c, k = np.array(self.c), np.array(self.k)
        kd = M @ np.diag(c) + _diag(*(k / self.phi), q2)
        return _diag(*(k * c / self.phi), q2), kd


@dataclass(frozen=True)
class PDSMCController(Controller):
    """PD-SMC [29] (Ouyang, Acob, Pano 2014): ``tau = Kp e + Kd e' + K sgn(s)``, ``s = e' + c e``.

    The switching term uses sgn, as the paper's report of heavy chattering suggests.

    Parameters
    ----------
    kp, kd : pair of float
        PD gains [N m/rad], [N m s/rad], >= 0.
    k : pair of float
        Switching gain [N m], >= 0.
    c : pair of float
        Sliding slope [1/s], > 0.
    """

    kp: tuple
    kd: tuple
    k: tuple
    c: tuple
    name: ClassVar[str] = "pdsmc"
    label: ClassVar[str] = "PD-SMC"

    def __post_init__(self):
        for n in ("kp", "kd", "k"):
            object.__setattr__(self, n, pair(getattr(self, n), n, nonnegative=True))
        object.__setattr__(self, "c", pair(self.c, "c", positive=True))

    def packed(self):
        """See :meth:`Controller.packed`."""
        g = np.array([*self.kp, *self.kd, *self.k, *self.c], dtype=float)
        return CODES["pdsmc"], g, np.zeros(8)

    def stiffness(self, q2):
        """See :meth:`Controller.stiffness`."""
        return _diag(*self.kp, q2), _diag(*self.kd, q2)


@dataclass(frozen=True)
class ZeroController(Controller):
    """No torque: the free arm (for modelling checks and teaching)."""

    name: ClassVar[str] = "zero"
    label: ClassVar[str] = "zero torque"

    def packed(self):
        """See :meth:`Controller.packed`."""
        return CODES["zero"], np.zeros(N_GAINS), np.zeros(8)

    def stiffness(self, q2):
        """See :meth:`Controller.stiffness`."""
        return _diag(0.0, 0.0, q2), _diag(0.0, 0.0, q2)


_CLASSES = {cls.name: cls for cls in (ProposedController, ComputedTorqueController,
                                      SlidingModeController, PDSMCController, ZeroController)}
_GAIN_KEYS = {"proposed": ("kp", "h", "c", "phi"), "ctc": ("kp", "kv"),
              "smc": ("c", "k", "phi"), "pdsmc": ("kp", "kd", "k", "c"), "zero": ()}
#: display name of each controller (plots, tables, the claims ledger)
CONTROLLER_LABELS: dict[str, str] = {name: cls.label for name, cls in _CLASSES.items()}


def gain_keys(name: str) -> tuple[str, ...]:
    """Return the gains of the law called ``name`` (the keys of its ``gains.toml`` table).

    Parameters
    ----------
    name : str
        One of :data:`CONTROLLER_NAMES`.

    Returns
    -------
    tuple of str
    """
    if not isinstance(name, str) or name not in _CLASSES:
        raise InputError(f"unknown controller {name!r}; choose one of {', '.join(CONTROLLER_NAMES)}")
    return _GAIN_KEYS[name]


def make_controller(name: str, model: Plant | None = None, **gains) -> Controller:
    """Build a controller by name with the given gains.

    Parameters
    ----------
    name : str
        One of :data:`CONTROLLER_NAMES`.
    model : Plant, optional
        Nominal model of the model-based laws (``ctc``, ``smc``: required); validated when
        given for any law, not used by the others.
    **gains
        Exactly the gains of :func:`gain_keys` ``(name)``.

    Returns
    -------
    Controller

    Raises
    ------
    InputError
        Unknown name, unknown or missing gain, a gain out of range, or no model for ctc/smc.
    """
    check_keys(gains, gain_keys(name), f"gains of {name!r}")
    if model is not None and not isinstance(model, Plant):
        raise InputTypeError(f"model must be a Plant or None, got {type(model).__name__}")
    if name in MODEL_BASED:
        if model is None:
            raise InputError(f"controller {name!r} is model based: give its nominal model (a Plant)")
        gains["model"] = model
    missing = [k for k in gain_keys(name) if k not in gains]
    if missing:
        raise InputError(f"gains of {name!r}: missing {', '.join(missing)}")
    return _CLASSES[name](**gains)
