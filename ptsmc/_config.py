"""Shared helpers: locating ``data/``, reading TOML strictly, validating numbers.

Every TOML file the package reads goes through :func:`read_toml`, so a malformed file or an
unknown key fails the same way everywhere: a :class:`ValueError` that names the file and key.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

#: The repository's ``data/`` folder (ptsmc is installed in editable mode from the repo).
DATA_DIR = Path(__file__).resolve().parent.parent / "data"


def data_path(name: str) -> Path:
    """Path of a file in the project's ``data/`` folder."""
    return DATA_DIR / name


def read_toml(path: str | Path) -> dict[str, Any]:
    """Read a TOML file; raise ``ValueError`` naming the file on any problem."""
    path = Path(path)
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise ValueError(f"{path}: file not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: invalid TOML ({exc})") from None
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path}: invalid TOML (not UTF-8: {exc.reason} at byte {exc.start})") \
            from None
    except IsADirectoryError:
        raise ValueError(f"{path}: is a folder, not a TOML file") from None


def table(value: Any, where: str) -> Mapping[str, Any]:
    """``value`` if it is a TOML table (a mapping), else ``ValueError`` naming ``where``."""
    if not isinstance(value, Mapping):
        raise ValueError(f"{where} must be a table, got {type(value).__name__} {value!r}")
    return value


def check_keys(table: Mapping[str, Any], allowed: Iterable[str], where: str) -> None:
    """Raise ``ValueError`` if ``table`` has keys outside ``allowed``."""
    allowed = set(allowed)
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise ValueError(
            f"{where}: unknown key(s) {', '.join(unknown)}; allowed: {', '.join(sorted(allowed))}"
        )


def check_complete(table: Mapping[str, Any], required: Iterable[str], where: str) -> None:
    """Raise ``ValueError`` if ``table`` lacks any key of ``required`` (data files are complete:
    a value left out is an error, not a silent default)."""
    missing = [k for k in required if k not in table]
    if missing:
        raise ValueError(f"{where}: missing key(s) {', '.join(missing)}")


def finite_float(value: Any, name: str) -> float:
    """``value`` as a finite float, else ``ValueError`` naming ``name``."""
    if isinstance(value, bool):
        raise ValueError(f"{name} must be a number, got {value!r}")
    if isinstance(value, str | bytes | bytearray):  # m1 = "10" in a TOML file is a mistake
        raise ValueError(f"{name} must be a number, got the string {_short(value)} (write the number "
                         f"without quotes)")
    try:
        out = float(value)
    except OverflowError:
        digits = int(abs(int(value)).bit_length() * 0.30103) + 1 if isinstance(value, int) else 0
        got = f"an integer of about {digits} digits" if digits else _short(value)
        raise ValueError(f"{name} must be a number a float can hold (|x| < 1.8e308), got {got}") \
            from None
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {_short(value)}") from None
    if not math.isfinite(out):
        raise ValueError(f"{name} must be finite, got {out}")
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
    """How deeply lists/tuples nest in ``value`` (0 for a scalar), counted up to ``limit``.

    Iterative, so a deeply nested TOML array gives a number, not a RecursionError.
    """
    depth, level = 0, [value]
    while depth < limit:
        level = [v for x in level if isinstance(x, list | tuple) for v in x] \
            if any(isinstance(x, list | tuple) for x in level) else None
        if level is None:
            return depth
        depth += 1
    return depth


#: most RK4 steps one simulation may take (duration / dt): 10,000 s at the default 1 ms step
MAX_STEPS = 10_000_000


def check_steps(duration: float, dt: float, names: tuple[str, str] = ("duration", "dt")) -> None:
    """Raise ``ValueError`` if ``duration / dt`` exceeds :data:`MAX_STEPS` (finite, > 0 inputs).

    Non-finite or non-positive values are left to the caller's own checks.
    """
    if math.isfinite(duration) and math.isfinite(dt) and duration > 0 and dt > 0:
        steps = duration / dt
        if steps > MAX_STEPS:
            raise ValueError(f"{names[0]} / {names[1]} = {duration:g} / {dt:g} = {steps:.3g} RK4 "
                             f"steps; at most {MAX_STEPS:,} allowed (raise {names[1]} or lower "
                             f"{names[0]})")


def positive_float(value: Any, name: str) -> float:
    out = finite_float(value, name)
    if out <= 0:
        raise ValueError(f"{name} must be > 0, got {out}")
    return out


def nonnegative_float(value: Any, name: str) -> float:
    out = finite_float(value, name)
    if out < 0:
        raise ValueError(f"{name} must be >= 0, got {out}")
    return out


def pair(value: Any, name: str, *, positive: bool = False, nonnegative: bool = False) -> tuple:
    """A length-2 tuple of finite floats (a scalar is broadcast to both joints)."""
    depth = nesting_depth(value)
    if depth > 1:
        raise ValueError(f"{name} must be a scalar or a pair (2 values), got an array nested "
                         f"{depth}{'+' if depth >= 64 else ''} deep")
    if isinstance(value, str | bytes):
        raise ValueError(f"{name} must be a number or a pair of numbers, got the string "
                         f"{_short(value)}")
    arr = np.asarray(value, dtype=object)
    if arr.ndim == 0:
        items = [value, value]
    elif arr.shape == (2,):
        items = list(value)
    else:
        raise ValueError(f"{name} must be a scalar or a pair (2 values), got shape {arr.shape}")
    check = positive_float if positive else nonnegative_float if nonnegative else finite_float
    return tuple(check(v, f"{name}[{i}]") for i, v in enumerate(items))


def as_joint_array(x: Any, name: str, *, allow_batch: bool = True) -> np.ndarray:
    """Validate a joint-space array: shape (2,) or (N, 2), finite floats."""
    raw = np.asarray(x) if nesting_depth(x, 3) <= 2 else None
    if raw is None or raw.dtype.kind in "USVb":  # strings, bytes, records, bools: not numbers
        raise ValueError(f"{name} must be a numeric array of shape (2,) or (N, 2), got "
                         f"{'a deeper array' if raw is None else _KIND_WORDS[raw.dtype.kind]}")
    try:
        arr = raw.astype(float)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{name} must be a numeric array of shape (2,) or (N, 2)") from None
    ok = arr.shape == (2,) or (allow_batch and arr.ndim == 2 and arr.shape[1] == 2)
    if not ok:
        want = "(2,) or (N, 2)" if allow_batch else "(2,)"
        raise ValueError(f"{name} must have shape {want}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr.tolist()}")
    return arr
