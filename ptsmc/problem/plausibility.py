"""Plausibility bounds for the numbers in the data files, kept with the data (``data/bounds.toml``).

A value can be a valid number and still describe no arm anyone could build: with m1 = 1e300 kg
the link freezes and the metrics come out tidy and meaningless. ``data/bounds.toml`` gives, for
each numeric key of ``plant.toml``, ``gains.toml`` and ``scenarios.toml``, an interval and the
reason for it; the data loaders refuse a value outside it with that reason. The bounds are wide
on purpose (orders of magnitude around Table 2): they catch typos and absurd values, not
unusual designs. To study something outside them, widen the bound in your own copy of the data
folder and say why in its ``reason``.

This module sits at the bottom of the package: it imports only :mod:`ptsmc.errors`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ptsmc.errors import DataError

__all__ = ["Bound", "parse_bounds", "check_plausible", "BOUNDS_FILE"]

#: the bounds file's name, in the data folder beside the files it bounds
BOUNDS_FILE = "bounds.toml"

_BOUND_KEYS = ("min", "max", "unit", "reason")


@dataclass(frozen=True)
class Bound:
    """A closed interval [min, max] for one data key, with its unit and reason.

    Attributes
    ----------
    min, max : float
        Smallest and largest plausible value (``-inf`` / ``inf`` allowed for one side).
    unit : str
        Unit of the key, as in the data file's comments ("" for a dimensionless factor).
    reason : str
        Why values outside are refused (one sentence).
    """

    min: float
    max: float
    unit: str
    reason: str

    def describe(self) -> str:
        """Describe the bound as text.

        Returns
        -------
        str
            ``[min, max] unit``.
        """
        unit = f" {self.unit}" if self.unit else ""
        return f"[{self.min:g}, {self.max:g}]{unit}"


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise DataError(f"{where} must be a number, got {type(value).__name__}")
    try:
        out = float(value)
    except OverflowError:
        raise DataError(f"{where} is too large for a float") from None
    if math.isnan(out):
        raise DataError(f"{where} must not be nan")
    return out


def parse_bounds(doc: Mapping[str, Any], path: str) -> dict[str, dict[str, Bound]]:
    """Read the parsed ``bounds.toml``: ``{section: {key: Bound}}``.

    Parameters
    ----------
    doc : mapping
        The parsed TOML document: tables ``[plant]``, ``[gains.<controller>]``,
        ``[scenarios]`` (every scenario table) and ``[reference]``, each key an inline table
        ``{min, max, unit, reason}`` (all four required, min <= max).
    path : str
        The file, for messages.

    Returns
    -------
    dict
        Section names ``"plant"``, ``"gains.<controller>"``, ``"scenarios"`` to
        ``{key: Bound}``.

    Raises
    ------
    DataError
        A missing or unknown field, a non-number, min > max or an empty reason.
    """
    out: dict[str, dict[str, Bound]] = {}

    def section(name: str, tab: Any) -> None:
        if not isinstance(tab, Mapping):
            raise DataError(f"{path} [{name}] must be a table, got {type(tab).__name__}")
        out[name] = {}
        for key, spec in tab.items():
            where = f"{path} [{name}] {key}"
            if not isinstance(spec, Mapping):
                raise DataError(f"{where} must be a table {{min, max, unit, reason}}, got "
                                f"{type(spec).__name__}")
            missing = [k for k in _BOUND_KEYS if k not in spec]
            unknown = sorted(set(spec) - set(_BOUND_KEYS))
            if missing or unknown:
                raise DataError(f"{where}: " + "; ".join(
                    ([f"missing {', '.join(missing)}"] if missing else [])
                    + ([f"unknown {', '.join(unknown)}"] if unknown else [])))
            lo, hi = _number(spec["min"], f"{where} min"), _number(spec["max"], f"{where} max")
            if lo > hi:
                raise DataError(f"{where}: min {lo:g} > max {hi:g}")
            for k in ("unit", "reason"):
                if not isinstance(spec[k], str):
                    raise DataError(f"{where} {k} must be a string")
            if not spec["reason"].strip():
                raise DataError(f"{where}: reason must say why")
            out[name][key] = Bound(lo, hi, spec["unit"], spec["reason"].strip())

    for name, tab in doc.items():
        if name == "gains":
            if not isinstance(tab, Mapping):
                raise DataError(f"{path} [gains] must hold one table per controller")
            for ctrl, sub in tab.items():
                section(f"gains.{ctrl}", sub)
        elif name in ("plant", "scenarios", "reference"):
            section(name, tab)
        else:
            raise DataError(f"{path}: unknown table [{name}]; allowed: plant, gains.<controller>, "
                            f"scenarios, reference")
    return out


def _elements(value: Any) -> list[float] | None:
    """Return the numbers of a scalar or a flat list of numbers, None for anything else.

    Anything else is left to the key's own validator.
    """
    items = value if isinstance(value, list | tuple) else [value]
    out = []
    for v in items:
        if isinstance(v, bool) or not isinstance(v, int | float):
            return None
        try:
            out.append(float(v))
        except OverflowError:
            return None
    return out


def check_plausible(values: Mapping[str, Any], bounds: Mapping[str, Bound], where: str,
                    source: str = BOUNDS_FILE) -> None:
    """Refuse a value outside its plausibility bound.

    Parameters
    ----------
    values : mapping
        A data table (key to number or list of numbers). Keys without a bound, and values that
        are not numbers (the key's own validator names those), are not checked here.
    bounds : mapping of str to Bound
        One section of :func:`parse_bounds`.
    where : str
        File and table, for the message (``"data/plant.toml [plant]"``).
    source : str
        The bounds file, for the message.

    Raises
    ------
    DataError
        ``{where}: m1 = 1e+300 kg is outside the plausible range [0.001, 1000] kg (reason;
        bounds in bounds.toml)``.
    """
    for key, value in values.items():
        b = bounds.get(key)
        nums = None if b is None else _elements(value)
        if not nums:
            continue
        for i, x in enumerate(nums):
            if not b.min <= x <= b.max:
                name = key if len(nums) == 1 and not isinstance(value, list | tuple) \
                    else f"{key}[{i}]"
                unit = f" {b.unit}" if b.unit else ""
                raise DataError(f"{where}: {name} = {x:g}{unit} is outside the plausible range "
                                f"{b.describe()} ({b.reason}; bounds in {source})")
