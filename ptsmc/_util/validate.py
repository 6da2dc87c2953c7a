"""Validators shared by every layer: numbers, pairs, joint arrays, integers, table keys.

This module sits at the bottom of the package (it imports only :mod:`ptsmc.errors` and numpy), so
each check is defined once and every layer uses the same words for the same mistake. Every
function raises :class:`ptsmc.errors.InputError` (a ``ValueError``) naming the value it rejects:
:class:`ptsmc.errors.InputTypeError` (also a ``TypeError``) for a value of the wrong type (a string,
a bool or ``None`` where a number belongs), plain :class:`~ptsmc.errors.InputError` for a value of
the right type out of its range.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from ptsmc.errors import InputError, InputTypeError

__all__ = [
    "MAX_STEPS",
    "instance",
    "finite_float",
    "positive_float",
    "nonnegative_float",
    "pair",
    "as_joint_array",
    "number_array",
    "finite_array",
    "square_matrix",
    "symmetric_matrix",
    "check_steps",
    "integer",
    "nonnegative_int",
    "workers",
    "nesting_depth",
    "table",
    "check_keys",
    "check_complete",
]

#: most RK4 steps one simulation may take (duration / dt): 10,000 s at the default 1 ms step
MAX_STEPS = 10_000_000


def instance(value: Any, cls: type, name: str) -> Any:
    """Return ``value`` if it is a ``cls`` (a Plant, a Controller, a Scenario, ...).

    Parameters
    ----------
    value : object
    cls : type
        The class it must be an instance of.
    name : str
        The argument's name, for the message.

    Returns
    -------
    object
        ``value``.

    Raises
    ------
    InputTypeError
        ``value`` is not a ``cls``: "NAME must be a CLS, got TYPE".
    """
    if not isinstance(value, cls):
        raise InputTypeError(f"{name} must be a {cls.__name__}, got {type(value).__name__}")
    return value


def finite_float(value: Any, name: str) -> float:
    """Return ``value`` as a finite float.

    Parameters
    ----------
    value : Any
        A real number (``bool`` is refused).
    name : str
        What the value is, for the error message.

    Returns
    -------
    float

    Raises
    ------
    InputTypeError
        Not a number (a string, a bool or None is not one).
    InputError
        NaN / infinite, or an integer too large for a float.
    """
    if isinstance(value, bool):
        raise InputTypeError(f"{name} must be a number, got {value!r}")
    if isinstance(value, str | bytes | bytearray):  # m1 = "10" in a TOML file is a mistake
        raise InputTypeError(f"{name} must be a number, got the string {_short(value)} (write the "
                             f"number without quotes)")
    try:
        out = float(value)
    except OverflowError:
        digits = int(abs(int(value)).bit_length() * 0.30103) + 1 if isinstance(value, int) else 0
        got = f"an integer of about {digits} digits" if digits else _short(value)
        raise InputError(f"{name} must be a number a float can hold (|x| < 1.8e308), got {got}") \
            from None
    except (TypeError, ValueError):
        raise InputTypeError(f"{name} must be a number, got {_short(value)}") from None
    if not math.isfinite(out):
        raise InputError(f"{name} must be finite, got {out}")
    return out


def _short(value: Any, limit: int = 60) -> str:
    """``repr(value)``, cut to ``limit`` characters (a message stays one readable line)."""
    try:
        text = repr(value)
    except ValueError:  # an int beyond the str-conversion limit
        text = f"<{type(value).__name__}>"
    return text if len(text) <= limit else text[:limit - 5] + " ...>"


_KIND_WORDS = {"U": "strings", "S": "bytes", "V": "records", "b": "booleans"}


def nesting_depth(value: Any, limit: int = 64) -> int:
    """Count how deeply lists/tuples nest in ``value`` (0 for a scalar), up to ``limit``.

    Iterative, so a deeply nested TOML array gives a number, not a RecursionError.

    Parameters
    ----------
    value : Any
        A parsed TOML value.
    limit : int
        Stop counting here.

    Returns
    -------
    int
    """
    depth, level = 0, [value]
    while depth < limit:
        level = [v for x in level if isinstance(x, list | tuple) for v in x] \
            if any(isinstance(x, list | tuple) for x in level) else None
        if level is None:
            return depth
        depth += 1
    return depth


def positive_float(value: Any, name: str) -> float:
    """Return ``value`` as a finite float > 0 (see :func:`finite_float`).

    Parameters
    ----------
    value : Any
        The value to check.
    name : str
        What the value is, for the error message.

    Returns
    -------
    float
    """
    out = finite_float(value, name)
    if out <= 0:
        raise InputError(f"{name} must be > 0, got {out}")
    return out


def nonnegative_float(value: Any, name: str) -> float:
    """Return ``value`` as a finite float >= 0 (see :func:`finite_float`).

    Parameters
    ----------
    value : Any
        The value to check.
    name : str
        What the value is, for the error message.

    Returns
    -------
    float
    """
    out = finite_float(value, name)
    if out < 0:
        raise InputError(f"{name} must be >= 0, got {out}")
    return out


def finite_vector(value: Any, name: str, what: str = "numbers") -> np.ndarray:
    """Return a non-empty sequence of finite numbers as a 1-D float array.

    Parameters
    ----------
    value : array_like
        The numbers (any shape: flattened).
    name : str
        What the value is, for the error message.
    what : str
        What the numbers are, for the message (e.g. ``"angles [rad]"``).

    Returns
    -------
    ndarray, shape (n,), n >= 1

    Raises
    ------
    InputTypeError
        Not numbers.
    InputError
        Empty, or a value that is NaN or infinite.
    """
    try:
        raw = None if isinstance(value, str | bytes) else np.asarray(value)
    except (TypeError, ValueError):  # a ragged list
        raw = None
    if raw is None or raw.dtype.kind not in "iuf":  # strings, bools, None: not numbers
        raise InputTypeError(f"{name} must be a sequence of {what}, got {_short(value)}")
    out = raw.astype(float).reshape(-1)
    if out.size == 0 or not np.all(np.isfinite(out)):
        raise InputError(f"{name} must be a non-empty sequence of finite {what}, got "
                         f"{_short(out.tolist())}")
    return out


def joint(value: Any, name: str = "joint") -> int:
    """Return a joint number, 1 or 2.

    Parameters
    ----------
    value : int
        1 (the shoulder) or 2 (the elbow); a bool is refused.
    name : str
        What the value is, for the error message.

    Returns
    -------
    int

    Raises
    ------
    InputTypeError
        Not an integer (a bool is not one).
    InputError
        An integer other than 1 or 2.
    """
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise InputTypeError(f"{name} must be 1 or 2, got {value!r}")
    if value not in (1, 2):
        raise InputError(f"{name} must be 1 or 2, got {value!r}")
    return int(value)


def pair(value: Any, name: str, *, positive: bool = False, nonnegative: bool = False) -> tuple:
    """Return a per-joint pair as a tuple of two finite floats (a scalar is broadcast).

    Parameters
    ----------
    value : float or sequence of 2 floats
        The pair (or one value for both joints).
    name : str
        What the pair is, for the error message (entries are named ``name[i]``).
    positive, nonnegative : bool
        Require entries > 0, or >= 0.

    Returns
    -------
    tuple of float, length 2
    """
    depth = nesting_depth(value)
    if depth > 1:
        raise InputError(f"{name} must be a scalar or a pair (2 values), got an array nested "
                         f"{depth}{'+' if depth >= 64 else ''} deep")
    if isinstance(value, str | bytes):
        raise InputTypeError(f"{name} must be a number or a pair of numbers, got the string "
                             f"{_short(value)}")
    arr = np.asarray(value, dtype=object)
    if arr.ndim == 0:
        items = [value, value]
    elif arr.shape == (2,):
        items = list(value)
    else:
        raise InputError(f"{name} must be a scalar or a pair (2 values), got shape {arr.shape}")
    check = positive_float if positive else nonnegative_float if nonnegative else finite_float
    return tuple(check(v, f"{name}[{i}]") for i, v in enumerate(items))


def as_joint_array(x: Any, name: str, *, allow_batch: bool = True) -> np.ndarray:
    """Return a joint-space array of shape (2,) or (N, 2) with finite float entries.

    Parameters
    ----------
    x : array_like
        Joint values, one row per batch member.
    name : str
        What the array is, for the error message.
    allow_batch : bool
        Accept shape (N, 2) as well as (2,).

    Returns
    -------
    ndarray of float
    """
    if type(x) is np.ndarray and x.dtype == np.float64:
        arr = x  # the common case: nothing to convert
    else:
        raw = np.asarray(x) if nesting_depth(x, 3) <= 2 else None
        if raw is None or raw.dtype.kind in "USVb":  # strings, bytes, records, bools: not numbers
            raise InputTypeError(f"{name} must be a numeric array of shape (2,) or (N, 2), got "
                             f"{'a deeper array' if raw is None else _KIND_WORDS[raw.dtype.kind]}")
        try:
            arr = raw.astype(float, copy=False)
        except (TypeError, ValueError, OverflowError):
            raise InputTypeError(f"{name} must be a numeric array of shape (2,) or (N, 2)") \
                from None
    ok = arr.shape == (2,) or (allow_batch and arr.ndim == 2 and arr.shape[1] == 2)
    if not ok:
        want = "(2,) or (N, 2)" if allow_batch else "(2,)"
        raise InputError(f"{name} must have shape {want}, got {arr.shape}")
    if not np.isfinite(arr).all():
        raise InputError(f"{name} must be finite, got {arr.tolist()}")
    return arr


def number_array(value: Any, name: str, what: str = "numbers") -> np.ndarray:
    """Return ``value`` as a float array of its shape, refusing what is not numbers.

    Python and numpy integers and floats, and arrays of them, are numbers; strings, bytes, bools,
    None, ragged lists and other objects are not (``np.asarray(value, dtype=float)`` would read
    ``"5"`` and ``True`` as numbers). NaN and inf pass: the caller checks finiteness, with its
    own words, where it must. A float64 ndarray is returned as it is (not copied).

    Parameters
    ----------
    value : array_like
        A number or an array of numbers.
    name : str
        What the value is, for the error message.
    what : str
        What it must be, for the error message (e.g. ``"a 1-D array of numbers"``).

    Returns
    -------
    ndarray of float
        The shape of ``value``.

    Raises
    ------
    InputTypeError
        Not numbers: "NAME must be WHAT, got VALUE".
    """
    if type(value) is np.ndarray and value.dtype == np.float64:
        return value  # the common case: nothing to convert
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError):  # a ragged list
        raw = None
    if raw is None or raw.dtype.kind not in "iuf":  # strings, bytes, bools, None, objects
        raise InputTypeError(f"{name} must be {what}, got {_short(value)}")
    return raw.astype(float, copy=False)


def finite_array(x: Any, name: str, *, what: str = "a finite number or array",
                 max_ndim: int | None = None) -> np.ndarray:
    """Return ``x`` as a float array with finite entries (times, angles: any shape).

    Parameters
    ----------
    x : array_like
        A number or an array of numbers (strings, bools and None are not numbers).
    name : str
        What the array is, for the error message.
    what : str
        What it must be, for the error message.
    max_ndim : int, optional
        Most dimensions allowed (1: a number or a 1-D array).

    Returns
    -------
    ndarray of float

    Raises
    ------
    InputTypeError
        Not numbers (a string, a bool, None, a ragged list).
    InputError
        More than ``max_ndim`` dimensions, or an entry NaN or infinite.
    """
    arr = number_array(x, name, what)
    if max_ndim is not None and arr.ndim > max_ndim:
        raise InputError(f"{name} must be {what}, got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise InputError(f"{name} must be finite, got {_short(arr.tolist())}")
    return arr


def square_matrix(A: Any, name: str, n: int | None = None) -> np.ndarray:
    """Return ``A`` as a finite real square float matrix (of size ``n`` if given).

    Parameters
    ----------
    A : array_like
        The matrix.
    name : str
        What it is, for the error message.
    n : int, optional
        Required size.

    Returns
    -------
    ndarray, shape (n, n)

    Raises
    ------
    InputTypeError
        Not numbers (strings, bools, None, a ragged list).
    InputError
        Not square, not of size ``n``, or an entry NaN or infinite.
    """
    arr = number_array(A, name, "a real numeric matrix")
    if arr.ndim != 2 or arr.shape[0] != arr.shape[1] or arr.shape[0] == 0:
        raise InputError(f"{name} must be a non-empty square matrix, got shape {arr.shape}")
    if n is not None and arr.shape[0] != n:
        raise InputError(f"{name} must have shape ({n}, {n}), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} must be finite (no NaN or inf)")
    return arr


def symmetric_matrix(P: Any, name: str, n: int | None = None, rtol: float = 1e-9) -> np.ndarray:
    """Return ``P`` as a finite symmetric square matrix, symmetrised exactly.

    Parameters
    ----------
    P : array_like
        The matrix.
    name : str
        What it is, for the error message.
    n : int, optional
        Required size.
    rtol : float
        Allowed asymmetry ``max |P - P^T|`` relative to ``max(1, max |P|)``.

    Returns
    -------
    ndarray, shape (n, n)
        ``(P + P^T) / 2``.
    """
    arr = square_matrix(P, name, n)
    asym = float(np.max(np.abs(arr - arr.T)))
    if asym > rtol * max(1.0, float(np.max(np.abs(arr)))):
        raise InputError(f"{name} must be symmetric, got max |{name} - {name}^T| = {asym:.3g}")
    return 0.5 * (arr + arr.T)


def check_steps(duration: float, dt: float, names: tuple[str, str] = ("duration", "dt")) -> None:
    """Refuse more than :data:`MAX_STEPS` RK4 steps (``duration / dt``).

    Non-finite or non-positive values are left to the caller's own checks.

    Parameters
    ----------
    duration, dt : float
        Simulated time and step [s].
    names : pair of str
        How the caller calls them (e.g. the command-line options).

    Raises
    ------
    InputError
        ``duration / dt > MAX_STEPS``.
    """
    if math.isfinite(duration) and math.isfinite(dt) and duration > 0 and dt > 0:
        steps = duration / dt
        if steps > MAX_STEPS:
            raise InputError(f"{names[0]} / {names[1]} = {duration:g} / {dt:g} = {steps:.3g} RK4 "
                             f"steps; at most {MAX_STEPS:,} allowed (raise {names[1]} or lower "
                             f"{names[0]})")


def integer(value: Any, name: str, minimum: int | None = None,
            maximum: int | None = None) -> int:
    """Return ``value`` as an ``int`` (Python or numpy integer, not bool) within optional bounds.

    Parameters
    ----------
    value : Any
        The value to check.
    name : str
        What the value is, for the error message.
    minimum, maximum : int, optional
        Smallest and largest allowed values.

    Returns
    -------
    int

    Raises
    ------
    InputTypeError
        Not an integer (a bool or a float such as ``1.0`` is not one).
    InputError
        Outside ``minimum .. maximum``.
    """
    wrong_type = isinstance(value, bool) or not isinstance(value, int | np.integer)
    if wrong_type or (minimum is not None and value < minimum) \
            or (maximum is not None and value > maximum):
        if minimum is not None and maximum is not None:
            bound = f" in {minimum}..{maximum}"
        elif minimum is not None:
            bound = f" >= {minimum}"
        elif maximum is not None:
            bound = f" <= {maximum}"
        else:
            bound = ""
        raise (InputTypeError if wrong_type else InputError)(
            f"{name} must be an integer{bound}, got {_short(value)}")
    return int(value)


def nonnegative_int(value: Any, name: str) -> int:
    """Return ``value`` as an integer >= 0 (seeds, noise streams, sample indices).

    Parameters
    ----------
    value : Any
        The value to check.
    name : str
        What the value is, for the error message.

    Returns
    -------
    int
    """
    return integer(value, name, 0)


def default_workers() -> int:
    """Return the default thread count of the batch simulator: the CPUs this process may use.

    ``os.sched_getaffinity`` where the platform has it (a process limited to some cores by
    ``taskset`` or a container sees those), ``os.cpu_count()`` otherwise; also the largest count
    :func:`workers` accepts.

    Returns
    -------
    int
    """
    import os

    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)


def workers(value: Any, name: str = "workers") -> int | None:
    """Return a thread count in 1..(the CPUs this process may use), or None for the default.

    Parameters
    ----------
    value : int or None
        Requested number of threads.
    name : str
        What the value is called (e.g. ``--workers``), for the error message.

    Returns
    -------
    int or None
    """
    if value is None:
        return None
    top = default_workers()
    wrong_type = isinstance(value, bool) or not isinstance(value, int | np.integer)
    if wrong_type or not 1 <= value <= top:
        raise (InputTypeError if wrong_type else InputError)(
            f"{name} must be an integer in 1..{top} (the CPUs this process may use), got "
            f"{_short(value)}")
    return int(value)


def table(value: Any, where: str) -> Mapping[str, Any]:
    """Return ``value`` if it is a TOML table (a mapping).

    Parameters
    ----------
    value : Any
        The parsed TOML value.
    where : str
        File and table, for the error message.

    Returns
    -------
    Mapping

    Raises
    ------
    InputTypeError
        ``value`` is not a mapping (a number, a list, a string).
    """
    if not isinstance(value, Mapping):
        raise InputTypeError(f"{where} must be a table, got {type(value).__name__} {value!r}")
    return value


def check_keys(mapping: Mapping[str, Any], allowed: Iterable[str], where: str) -> None:
    """Refuse keys of ``mapping`` outside ``allowed`` (a typo is an error, not ignored).

    Parameters
    ----------
    mapping : Mapping
        The table to check.
    allowed : iterable of str
        The keys it may have.
    where : str
        File and table, for the error message.
    """
    allowed = set(allowed)
    unknown = sorted(set(mapping) - allowed)
    if unknown:
        raise InputError(
            f"{where}: unknown key(s) {', '.join(unknown)}; allowed: {', '.join(sorted(allowed))}"
        )


def check_complete(mapping: Mapping[str, Any], required: Iterable[str], where: str) -> None:
    """Refuse a table that lacks a key of ``required`` (a value left out is not defaulted).

    Parameters
    ----------
    mapping : Mapping
        The table to check.
    required : iterable of str
        The keys it must have.
    where : str
        File and table, for the error message.
    """
    missing = [k for k in required if k not in mapping]
    if missing:
        raise InputError(f"{where}: missing key(s) {', '.join(missing)}")
