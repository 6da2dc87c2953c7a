"""Elementwise primitives shared by the numpy API and the compiled batch kernel.

The physics (:mod:`ptsmc.problem.plant`) and the control laws (:mod:`ptsmc.problem.controllers`) are
written once, as functions of scalars or arrays, and run in two worlds: called from Python on numpy
arrays, and compiled by numba inside the batch simulator's lane loops
(:mod:`ptsmc.simulation._engine.kernel`). The few non-arithmetic operations they need are defined here, each
with two implementations of one meaning:

* from Python, the numpy ufunc (``np.sign``, ``np.clip``, ``np.where``), elementwise on arrays;
* compiled for a float (numba ``@overload``), a branch-free LLVM ``select``, so that the lane loop
  around it vectorises (a branch or a libm call inside the loop would keep it scalar).

Both propagate NaN (a NaN argument gives NaN), so a diverging row reads the same in both worlds.
"""

from __future__ import annotations

import numpy as np
from numba import types
from numba.extending import intrinsic, overload

__all__ = ["select", "sgn", "sat", "clip"]


@intrinsic
def _select(typingctx, cond, a, b):
    """Emit LLVM ``select``: one instruction, no branch.

    numba's ``a if c else b`` makes basic blocks, which slow its compiler down on the large inlined
    lane loops and may block vectorisation.
    """
    if not isinstance(cond, types.Boolean) or a != b or not isinstance(a, types.Float | types.Integer):
        return None

    def codegen(context, builder, signature, args):
        return builder.select(args[0], args[1], args[2])

    return a(cond, a, b), codegen


def _is_float(x) -> bool:
    return isinstance(x, types.Float)


def select(cond, a, b):
    """Return ``a`` where ``cond`` else ``b`` (``np.where``; compiled: one LLVM ``select``).

    Parameters
    ----------
    cond : bool or ndarray of bool
    a, b : float or ndarray
        Compiled: two floats (or two integers) of one type.

    Returns
    -------
    float or ndarray
    """
    return np.where(cond, a, b)


@overload(select, inline="always")
def _select_jit(cond, a, b):
    if isinstance(cond, types.Boolean) and a == b and isinstance(a, types.Float | types.Integer):
        return lambda cond, a, b: _select(cond, a, b)
    return None


def sgn(x):
    """Sign function sgn(x) of eq. (8) and the Coulomb friction of eq. (66): 1, -1, or 0 at 0.

    Parameters
    ----------
    x : float or ndarray

    Returns
    -------
    float or ndarray
        ``np.sign(x)``: 1.0 for x > 0, -1.0 for x < 0, x itself for +-0 and NaN.
    """
    return np.sign(x)


@overload(sgn, inline="always")
def _sgn_jit(x):
    if _is_float(x):
        return lambda x: _select(x > 0.0, 1.0, _select(x < 0.0, -1.0, x))
    return lambda x: np.sign(x)


def sat(x):
    """Saturation sat(x) = min(1, max(-1, x)): the paper's replacement for sgn (Remark 3).

    Parameters
    ----------
    x : float or ndarray
        Argument (s / phi in eq. 8).

    Returns
    -------
    float or ndarray
        In [-1, 1] (NaN for NaN).
    """
    return np.minimum(1.0, np.maximum(-1.0, x))


@overload(sat, inline="always")
def _sat_jit(x):
    if _is_float(x):
        return lambda x: _select(x > 1.0, 1.0, _select(x < -1.0, -1.0, x))
    return lambda x: np.minimum(1.0, np.maximum(-1.0, x))


def clip(x, limit):
    """Actuator saturation clip(x, -limit, limit), ``limit > 0`` (``inf``: x unchanged).

    Parameters
    ----------
    x : float or ndarray
        Commanded torque [N m].
    limit : float or ndarray
        Torque limit [N m], > 0.

    Returns
    -------
    float or ndarray
        The applied torque (NaN for NaN).
    """
    return np.minimum(limit, np.maximum(-limit, x))


@overload(clip, inline="always")
def _clip_jit(x, limit):
    if _is_float(x) and _is_float(limit):
        return lambda x, limit: _select(x > limit, limit, _select(x < -limit, -limit, x))
    return lambda x, limit: np.minimum(limit, np.maximum(-limit, x))
