"""The paper's numbers, read from data files: plant, reference, gains and scenarios.

Every number of the paper (Table 2, eq. (67), Remark 3, section 6) and every choice the paper
leaves open (comparison gains, initial state, noise model, the Monte Carlo spread) lives in TOML
files, never in code. A data folder holds three (:data:`DATA_FILES`):

``plant.toml``
    ``[plant]``: m1, m2, L1, L2, v1, v2, p1, p2 (Table 2).
``gains.toml``
    One table per controller of :data:`ptsmc.problem.names.CONTROLLER_NAMES`, every gain
    of its law and a ``reason`` string.
``scenarios.toml``
    ``[reference]`` (eq. 67: o1, o2, a1, a2, w), ``[defaults]`` shared by the scenarios, and one
    table per scenario: the four of section 6 (nominal, uncertainty, noise, disturbance:
    :attr:`Dataset.paper_scenarios`) and any others (the packaged set adds ``digital``).

and may hold three more (:data:`OPTIONAL_FILES`); where a folder has none, the packaged one
applies:

``bounds.toml``
    The plausibility bound of every numeric key of the three files, each with its reason
    (:mod:`ptsmc.problem.plausibility`). Complete or refused: a bound left out would switch its
    check off, so a folder's file states every bound (copy the packaged one and widen what you
    need, saying why).
``montecarlo.toml``
    ``[montecarlo]``: the default ``spread`` of the Monte Carlo study and its ``reason``.
``thresholds.toml``
    The claims ledger's interpretive numbers (the thresholds that stand in for the paper's words,
    the error box of the design claims), each ``{value, unit, reason}``: read by
    :func:`load_thresholds` for :mod:`ptsmc.audit.ledger`, which names the keys.

:func:`load_dataset` reads a folder (default: the set shipped inside the package as
``ptsmc.data``, the paper's) into a :class:`Dataset`. Data are loaded at the edges of the program
(command line, notebooks, :mod:`ptsmc.audit.reproduce`); computations take the objects.
:func:`read_toml` is the one strict TOML reader: a malformed file, an unknown or missing key fails
the same way everywhere, as :class:`ptsmc.errors.DataError` naming the file, table and key. Every
file is read afresh by each load (the parsed bounds are cached by content, so an edited file is
seen at once).
"""

from __future__ import annotations

import dataclasses
import functools
import os
import stat
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ptsmc._util.atomic import data_package_files, data_package_folder
from ptsmc._util.validate import check_complete, check_keys, finite_float, instance, table
from ptsmc.errors import DataError, InputError, InputTypeError
from ptsmc.problem.controllers import CONTROLLER_NAMES, Controller, gain_keys, make_controller
from ptsmc.problem.plant import PLANT_TOML_FIELDS, Plant
from ptsmc.problem.plausibility import BOUNDS_FILE, check_plausible, parse_bounds
from ptsmc.problem.reference import REFERENCE_FIELDS, Reference
from ptsmc.problem.scenario import SCENARIO_KEYS, SCENARIO_NAMES, SCENARIO_TEXT_KEYS, Scenario

__all__ = [
    "DATA_FILES",
    "OPTIONAL_FILES",
    "data_file",
    "MONTECARLO_FILE",
    "Dataset",
    "MonteCarloSettings",
    "load_dataset",
    "packaged_data_folder",
    "data_folder_inputs",
    "read_toml",
    "load_plant",
    "load_reference",
    "load_controllers",
    "load_scenarios",
    "load_gain_reasons",
    "load_thresholds",
    "THRESHOLDS_FILE",
    "load_bounds",
    "load_montecarlo",
    "bounds_keys",
    "check_dataset",
    "scenario_data_keys",
    "check_plausible_overrides",
    "SCENARIO_OWN_KEYS",
]

#: the file of the claims ledger's interpretive numbers (:func:`load_thresholds`)
THRESHOLDS_FILE = "thresholds.toml"
#: the files a data folder must hold
DATA_FILES = ("plant.toml", "gains.toml", "scenarios.toml")
#: the Monte Carlo study's choices (``[montecarlo]``: spread, reason)
MONTECARLO_FILE = "montecarlo.toml"
#: the files a data folder may hold; where it has none, the packaged one applies
OPTIONAL_FILES = (BOUNDS_FILE, MONTECARLO_FILE, THRESHOLDS_FILE)


def packaged_data_folder() -> Path:
    """Return the folder of the data files shipped with the package (``ptsmc.data``).

    Returns
    -------
    pathlib.Path
        A real folder: in a source checkout the repository's ``data/``, in an installed wheel
        ``site-packages/ptsmc/data``.
    """
    return data_package_folder()


def data_folder_inputs(folder: str | os.PathLike | None = None) -> list[Path]:
    """Return the input files of a data folder: no output may be one of them.

    The files the loaders read there, present or not (:data:`DATA_FILES` and
    :data:`OPTIONAL_FILES`: writing a missing ``bounds.toml`` would change what the next command
    reads). The packaged data folder is a package (``ptsmc.data``): every file directly in it is
    an input (:func:`ptsmc._util.atomic.data_package_files`, its ``__init__.py`` too), not its
    ``results/`` folder, where ``reproduce`` writes in a source checkout.

    Parameters
    ----------
    folder : str or path-like, optional
        A data folder (``--data DIR``); default the packaged one.

    Returns
    -------
    list of pathlib.Path
        Sorted by name.
    """
    folder = packaged_data_folder() if folder is None else Path(folder)
    paths = {folder / n for n in (*DATA_FILES, *OPTIONAL_FILES)}
    if os.path.realpath(folder) == os.path.realpath(packaged_data_folder()):
        paths |= set(data_package_files())
    return sorted(paths)


def _path(path: Any, name: str = "path") -> Path:
    """``path`` as a Path; InputTypeError / InputError for a non-path, an empty name or NUL."""
    if not isinstance(path, str | os.PathLike):
        raise InputTypeError(f"{name} must be a file or folder name (str or path-like), got "
                             f"{type(path).__name__} {path!r}"[:200])
    text = os.fsdecode(os.fspath(path))
    if not text.strip():
        raise InputError(f"{name} must name a file or folder, got {text!r}")
    if "\0" in text:
        raise InputError(f"{name} {text!r} contains a NUL byte")
    return Path(text)


def _read_bytes(path: Path) -> bytes:
    """Return the bytes of a regular file; DataError naming the file for anything else."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        if os.path.islink(path):
            raise DataError(f"{path}: dangling symbolic link (to {os.readlink(path)!r})") from None
        raise DataError(f"{path}: file not found") from None
    except OSError as exc:  # a link loop, a file where a folder is expected, ...
        raise DataError(f"{path}: {(exc.strerror or str(exc)).lower()}") from None
    if stat.S_ISDIR(st.st_mode):
        raise DataError(f"{path}: is a folder, not a TOML file")
    if not stat.S_ISREG(st.st_mode):  # a FIFO would block the read; a device is no data file
        raise DataError(f"{path}: not a regular file (a device, pipe or socket)")
    try:
        return path.read_bytes()
    except PermissionError:
        raise DataError(f"{path}: not readable (permission denied)") from None
    except OSError as exc:
        raise DataError(f"{path}: {(exc.strerror or str(exc)).lower()}") from None


def _parse_toml(raw: bytes, path: Path) -> dict[str, Any]:
    """Parse the bytes of a TOML file; DataError naming the file."""
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise DataError(f"{path}: invalid TOML (not UTF-8: {exc.reason} at byte {exc.start})") \
            from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DataError(f"{path}: invalid TOML ({exc})") from None
    except RecursionError:  # tomllib recurses once per nesting level of an array
        raise DataError(f"{path}: {_deepest(text)}: arrays nested too deeply (a data value is a "
                        f"number, a string or a flat list)") from None


def read_toml(path: str | os.PathLike) -> dict[str, Any]:
    """Read a TOML file strictly.

    Parameters
    ----------
    path : str or path-like
        The file.

    Returns
    -------
    dict
        The parsed document.

    Raises
    ------
    InputTypeError
        ``path`` is not a str or path-like.
    DataError
        The file is missing, a dangling link, a folder, not a regular file (a FIFO is not read),
        not readable, not UTF-8 or not valid TOML (the message names the file).
    """
    path = _path(path)
    return _parse_toml(_read_bytes(path), path)


def _deepest(text: str) -> str:
    """``line N, key K`` of the most deeply nested array in a TOML text (for a message)."""
    best, where = -1, "somewhere"
    lines = text.splitlines()
    for n, line in enumerate(lines, 1):
        depth = run = 0
        for ch in line:
            run = run + 1 if ch == "[" else 0
            depth = max(depth, run)
        if depth > best:
            key = line.split("=", 1)[0].strip() if "=" in line else ""
            best, where = depth, f"line {n}" + (f", key {key}" if key else "")
    return where


def _data_error(where: str, exc: Exception) -> DataError:
    msg = str(exc)
    return DataError(msg if msg.startswith(where) else f"{where}: {msg}")


def data_file(folder: str | os.PathLike | None, name: str) -> Path:
    """Return the file ``name`` of :data:`OPTIONAL_FILES` that applies to a data folder.

    ``folder/name`` if the folder has an entry of that name, else the packaged file. An entry
    that is not a readable regular file (a folder, a FIFO, a dangling link) is not skipped:
    reading it names the problem.

    Parameters
    ----------
    folder : str or path-like or None
        The data folder; None: the packaged one.
    name : str
        One of :data:`OPTIONAL_FILES`.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    InputError
        ``name`` is not an optional file's name.
    """
    if name not in OPTIONAL_FILES:
        raise InputError(f"name must be one of {', '.join(OPTIONAL_FILES)}, got {name!r}")
    if folder is None:
        return packaged_data_folder() / name
    own = _path(folder, "folder") / name
    return own if os.path.lexists(own) else packaged_data_folder() / name


def bounds_keys() -> dict[str, tuple[str, ...]]:
    """Return every key ``bounds.toml`` must bound, by section: each numeric key of the data files.

    Returns
    -------
    dict of str to tuple of str
        ``"plant"`` (Table 2 and gravity), ``"gains.<controller>"`` for each controller with
        gains, ``"scenarios"`` (every numeric key of a scenario table) and ``"reference"``
        (eq. 67).
    """
    out = {"plant": tuple(PLANT_TOML_FIELDS)}
    out.update({f"gains.{n}": tuple(gain_keys(n)) for n in CONTROLLER_NAMES if gain_keys(n)})
    out["scenarios"] = tuple(k for k in SCENARIO_KEYS if k not in SCENARIO_TEXT_KEYS)
    out["reference"] = tuple(REFERENCE_FIELDS)
    return out


def _check_bounds_complete(bounds: Mapping[str, Mapping], path: str) -> None:
    """Every key of :func:`bounds_keys` bounded, no other (a missing bound would be no check)."""
    want = bounds_keys()
    extra = sorted(s for s in bounds if s not in want and bounds[s])
    if extra:
        raise DataError(f"{path}: unknown table(s) {', '.join(f'[{s}]' for s in extra)}; the data "
                        f"files have no such keys (tables: {', '.join(want)})")
    for section, keys in want.items():
        if section not in bounds:
            raise DataError(f"{path}: missing table [{section}] (every bound is stated: one left "
                            f"out would switch its check off)")
        have = bounds[section]
        missing = [k for k in keys if k not in have]
        if missing:
            raise DataError(f"{path} [{section}]: missing bound(s) {', '.join(missing)} (every "
                            f"bound is stated: one left out would switch its check off; to go "
                            f"beyond a bound, widen it and say why)")
        unknown = sorted(set(have) - set(keys))
        if unknown:
            raise DataError(f"{path} [{section}]: unknown key(s) {', '.join(unknown)}: no data file "
                            f"has them (bounded keys: {', '.join(keys)})")


@functools.lru_cache(maxsize=32)
def _parsed_bounds(raw: bytes, path: str) -> dict:
    """Parse and check the bounds of a file's content (the cache key is the content itself)."""
    bounds = parse_bounds(_parse_toml(raw, Path(path)), path)
    _check_bounds_complete(bounds, path)
    return bounds


def load_bounds(path: str | os.PathLike) -> dict[str, dict]:
    """Read a ``bounds.toml`` strictly: every bound of :func:`bounds_keys`, each with its reason.

    Parameters
    ----------
    path : str or path-like
        A file like the packaged ``bounds.toml``.

    Returns
    -------
    dict
        ``{section: {key: Bound}}`` (:func:`ptsmc.problem.plausibility.parse_bounds`).

    Raises
    ------
    DataError
        The file is missing, not a regular file or malformed; a table or a bound is missing, a
        key is unknown (no data file has it), a bound lacks min, max, unit or reason, has
        min > max or an empty reason.
    """
    path = _path(path)
    return _parsed_bounds(_read_bytes(path), str(path))


def _bounds(source_file: str | Path, section: str) -> tuple[dict, str]:
    """Return the plausibility bounds of ``section`` for a data file, and the bounds file's path.

    From ``bounds.toml`` beside the data file when the folder has one (it must then be complete),
    else the packaged ``bounds.toml`` (bounds only ever refuse a value; they never change one).
    """
    path = data_file(Path(source_file).parent, BOUNDS_FILE)
    return load_bounds(path).get(section, {}), str(path)


def _plausible(values: Mapping, source_file, section: str, where: str) -> None:
    bounds, source = _bounds(source_file, section)
    check_plausible(values, bounds, where, source)


def check_plausible_overrides(values: Mapping[str, Any], data: Dataset | None = None,
                              section: str = "scenarios", where: str = "command line") -> None:
    """Check values that override the data (``simulate --q0 ...``) against the same bounds.

    Parameters
    ----------
    values : mapping
        Key (as in the data file) to value; None values are skipped.
    data : Dataset, optional
        Its folder's ``bounds.toml`` (or the packaged one) applies; default the packaged bounds.
    section : str
        ``"scenarios"``, ``"plant"``, ``"reference"`` or ``"gains.<controller>"``.
    where : str
        Named in the message.

    Raises
    ------
    DataError
        A value outside its plausibility bound (the message gives the bound and its reason).
    """
    folder = packaged_data_folder() if data is None else Path(check_dataset(data).folder)
    given = {k: list(v) if isinstance(v, tuple) else v for k, v in values.items() if v is not None}
    _plausible(given, folder / "scenarios.toml", section, where)


def _complete_table(doc: Mapping, name: str, keys, path) -> dict:
    """Table ``name`` of ``doc``, with exactly the keys ``keys`` (DataError otherwise)."""
    if name not in doc:
        raise DataError(f"{path}: missing table [{name}]")
    where = f"{path} [{name}]"
    try:
        tab = dict(table(doc[name], where))
        check_keys(tab, keys, where)
        check_complete(tab, keys, where)
    except ValueError as exc:
        raise _data_error(where, exc) from None
    return tab


def load_plant(path: str | Path) -> Plant:
    """Read the ``[plant]`` table of a TOML file (Table 2: all eight parameters required).

    Parameters
    ----------
    path : str or pathlib.Path
        A file like the packaged ``plant.toml``.

    Returns
    -------
    Plant

    Raises
    ------
    DataError
        Missing file, table or key, an unknown key, or a value out of range.
    """
    doc = read_toml(path)
    try:
        check_keys(doc, ["plant"], str(path))
    except ValueError as exc:
        raise _data_error(str(path), exc) from None
    if "plant" not in doc:
        raise DataError(f"{path}: missing table [plant]")
    where = f"{path} [plant]"
    try:
        plant = Plant.from_dict(doc["plant"], where=where)
    except ValueError as exc:
        raise _data_error(where, exc) from None
    _plausible(dict(doc["plant"]), path, "plant", where)  # valid numbers, now plausible ones
    return plant


def load_reference(path: str | Path) -> Reference:
    """Read the ``[reference]`` table of a scenarios file (eq. 67: o1, o2, a1, a2, w).

    Parameters
    ----------
    path : str or pathlib.Path
        A file like the packaged ``scenarios.toml``.

    Returns
    -------
    Reference

    Raises
    ------
    DataError
        Missing table or key, an unknown key, or a value out of range.
    """
    tab = _complete_table(read_toml(path), "reference", REFERENCE_FIELDS, path)
    try:
        ref = Reference(**tab)
    except ValueError as exc:
        raise _data_error(f"{path} [reference]", exc) from None
    _plausible(tab, path, "reference", f"{path} [reference]")
    return ref


def load_controllers(path: str | Path, model: Plant) -> dict[str, Controller]:
    """Read every controller's gains from a gains file.

    Each table holds every gain of its law and a ``reason`` string saying why they were chosen;
    a missing table or key is an error (no silent default).

    Parameters
    ----------
    path : str or pathlib.Path
        A file like the packaged ``gains.toml``.
    model : Plant
        The nominal model of the model-based laws (CTC, SMC).

    Returns
    -------
    dict of str to Controller
        In the order of :data:`~ptsmc.problem.names.CONTROLLER_NAMES`.

    Raises
    ------
    InputTypeError
        ``model`` is not a Plant.
    DataError
        Missing or unknown table or key, a reason that is not a non-empty string, a gain out of
        range.
    """
    instance(model, Plant, "model")
    doc = read_toml(path)
    try:
        check_keys(doc, CONTROLLER_NAMES, str(path))
    except ValueError as exc:
        raise _data_error(str(path), exc) from None
    out = {}
    for name in CONTROLLER_NAMES:
        where = f"{path} [{name}]"
        tab = _complete_table(doc, name, gain_keys(name) + ("reason",), path)
        reason = tab.pop("reason")
        _reason(reason, where)
        try:
            out[name] = make_controller(name, model=model, **tab)
        except (TypeError, ValueError) as exc:
            raise _data_error(where, exc) from None
        _plausible(tab, path, f"gains.{name}", where)
    return out


def load_gain_reasons(path: str | Path) -> dict[str, str]:
    """Read the one-line ``reason`` of each controller's gains.

    Parameters
    ----------
    path : str or pathlib.Path
        A gains file (validated by :func:`load_controllers`).

    Returns
    -------
    dict of str to str
    """
    doc = read_toml(path)
    out = {}
    for name in CONTROLLER_NAMES:
        tab = _complete_table(doc, name, gain_keys(name) + ("reason",), path)
        out[name] = _reason(tab["reason"], f"{path} [{name}]")
    return out


def _reason(value: Any, where: str) -> str:
    """Return a ``reason`` key: a string that says something (``reason = ""`` is refused)."""
    if not isinstance(value, str):
        raise DataError(f"{where}: reason must be a string, got {value!r}")
    if not value.strip():
        raise DataError(f"{where}: reason must say why (got an empty string)")
    return value.strip()


@dataclass(frozen=True)
class MonteCarloSettings:
    """The Monte Carlo study's choices (``montecarlo.toml [montecarlo]``).

    Attributes
    ----------
    spread : float
        Default relative half-width of the parameter box, 0 <= spread < 1
        (:func:`ptsmc.analysis.robustness.montecarlo.monte_carlo`).
    reason : str
        Why.
    """

    spread: float
    reason: str


def load_montecarlo(path: str | os.PathLike) -> MonteCarloSettings:
    """Read the ``[montecarlo]`` table of a ``montecarlo.toml``: ``spread`` and its ``reason``.

    Parameters
    ----------
    path : str or path-like
        A file like the packaged ``montecarlo.toml``.

    Returns
    -------
    MonteCarloSettings

    Raises
    ------
    DataError
        Missing file, table or key, an unknown key, a spread outside [0, 1) or an empty reason.
    """
    doc = read_toml(path)
    try:
        check_keys(doc, ["montecarlo"], str(path))
    except ValueError as exc:
        raise _data_error(str(path), exc) from None
    where = f"{path} [montecarlo]"
    tab = _complete_table(doc, "montecarlo", ("spread", "reason"), path)
    try:
        spread = finite_float(tab["spread"], "spread")
    except ValueError as exc:
        raise _data_error(where, exc) from None
    if not 0.0 <= spread < 1.0:
        raise DataError(f"{where}: spread must be in [0, 1) (a relative half-width), got {spread}")
    return MonteCarloSettings(spread=spread, reason=_reason(tab["reason"], where))


def load_scenarios(path: str | Path, reference: Reference | None = None) -> dict[str, Scenario]:
    """Read the scenarios: each table over the ``[defaults]`` table, with the ``[reference]``.

    Parameters
    ----------
    path : str or pathlib.Path
        A file like the packaged ``scenarios.toml``: at least one scenario table. The
        computations of section 6 (``reproduce``) need the four of
        :data:`~ptsmc.problem.scenario.SCENARIO_NAMES`, and name a missing one.
    reference : Reference, optional
        The desired trajectory of every scenario; by default the file's ``[reference]`` table.

    Returns
    -------
    dict of str to Scenario
        In the file's order.

    Raises
    ------
    DataError
        No scenario, a table lacks a required key, has an unknown key or a bad value.
    """
    doc = dict(read_toml(path))
    if reference is None:
        reference = load_reference(path)
    doc.pop("reference", None)
    where = f"{path} [defaults]"
    try:
        defaults = dict(table(doc.pop("defaults", {}), where))
        check_keys(defaults, SCENARIO_KEYS, where)
        own = sorted(set(defaults) & set(SCENARIO_OWN_KEYS))
        if own:
            raise DataError(f"{where}: {', '.join(own)} must be given in each scenario's own "
                            f"table, not in [defaults] (they are what tells the scenarios apart: "
                            f"leaving one out of a scenario must be an error, not a default)")
        _plausible(defaults, path, "scenarios", where)
    except ValueError as exc:
        raise _data_error(where, exc) from None
    required = scenario_data_keys()
    out = {}
    for name, tab in doc.items():
        where = f"{path} [{name}]"
        try:
            check_keys(table(tab, where), SCENARIO_KEYS, where)
            missing = [k for k in SCENARIO_OWN_KEYS if k not in tab]
            if missing:
                raise DataError(f"{where}: missing key(s) {', '.join(missing)} (every scenario "
                                f"states them; nothing is defaulted)")
            merged = {**defaults, **tab}
            missing = [k for k in required if k not in merged]
            if missing:
                raise DataError(f"{where}: missing key(s) {', '.join(missing)} (give them in "
                                f"this table or in [defaults]; nothing is defaulted)")
            out[name] = Scenario(name=name, reference=reference, **merged)
            _plausible(tab, path, "scenarios", where)  # [defaults] was checked above
        except ValueError as exc:
            raise _data_error(where, exc) from None
    if not out:
        raise DataError(f"{path}: no scenario (a table besides [reference] and [defaults])")
    return out


def load_thresholds(path: str | Path, schema: Mapping[str, Any]) -> dict[str, dict[str, tuple]]:
    """Read a thresholds file strictly: every table and key of ``schema``, with their reasons.

    Each entry is ``{value = <number>, unit = "<text>", reason = "<why>"}``.

    Parameters
    ----------
    path : str or pathlib.Path
        A file like the packaged ``thresholds.toml``.
    schema : mapping of str to iterable of str
        Table name -> the keys it must hold (the caller's names: :mod:`ptsmc.audit.ledger`).

    Returns
    -------
    dict
        Table -> key -> ``(value, unit, reason)`` with ``value`` a finite float.

    Raises
    ------
    DataError
        Missing file, an unknown or missing table or key, an entry that is not exactly
        ``value``, ``unit``, ``reason``, a value that is not a finite number, a unit that is not
        a string, or an empty reason (the message names the file, table and key).
    """
    from ptsmc._util.validate import finite_float

    doc = read_toml(path)
    try:
        check_keys(doc, schema, str(path))
    except ValueError as exc:
        raise _data_error(str(path), exc) from None
    out: dict[str, dict[str, tuple]] = {}
    for name, keys in schema.items():
        tab = _complete_table(doc, name, tuple(keys), path)
        out[name] = {}
        for key, entry in tab.items():
            where = f"{path} [{name}] {key}"
            try:
                entry = dict(table(entry, where))
                check_keys(entry, ("value", "unit", "reason"), where)
                check_complete(entry, ("value", "unit", "reason"), where)
                value = finite_float(entry["value"], f"{where}: value")
            except ValueError as exc:
                raise _data_error(where, exc) from None
            unit, reason = entry["unit"], entry["reason"]
            if not isinstance(unit, str):
                raise DataError(f"{where}: unit must be a string, got {unit!r}")
            if not isinstance(reason, str) or not reason.strip():
                raise DataError(f"{where}: reason must be a non-empty string (say why this "
                                f"number), got {reason!r}")
            out[name][key] = (value, unit, reason)
    return out


#: the keys every scenario table of ``scenarios.toml`` states itself (not in ``[defaults]``):
#: they are what tells the scenarios apart, so leaving one out must be an error, not a default
SCENARIO_OWN_KEYS = ("description", "mass_scale", "length_scale", "noise_amplitude",
                     "disturbance_amplitude", "disturbance_frequency")


def scenario_data_keys() -> tuple[str, ...]:
    """Return every key a scenario needs from ``scenarios.toml``.

    These are the fields of :class:`~ptsmc.problem.scenario.Scenario` except ``name`` (the
    table's) and ``reference`` (the ``[reference]`` table). A field added to Scenario is required
    at once.

    Returns
    -------
    tuple of str
    """
    return tuple(f.name for f in dataclasses.fields(Scenario)
                 if f.name not in ("name", "reference"))


@dataclass(frozen=True, eq=False)
class Dataset:
    """One complete set of the paper's numbers, read by :func:`load_dataset`.

    Attributes
    ----------
    plant : Plant
        The nominal arm (Table 2).
    reference : Reference
        The desired trajectory, eq. (67).
    controllers : Mapping of str to Controller
        Every law of :data:`~ptsmc.problem.names.CONTROLLER_NAMES` with its gains; the
        model-based ones (CTC, SMC) carry ``plant`` as their nominal model.
    scenarios : Mapping of str to Scenario
        Every scenario of ``scenarios.toml`` in the file's order, each with ``reference``: the
        four of section 6 and any the folder adds (the packaged set: ``digital``). The paper's
        computations use :attr:`paper_scenarios`, never all of these.
    gain_reasons : Mapping of str to str
        Why each controller's gains were chosen.
    montecarlo : MonteCarloSettings
        The Monte Carlo study's default spread and its reason (the folder's
        ``montecarlo.toml``, or the packaged one).
    folder : pathlib.Path
        The folder the files were read from.
    """

    plant: Plant
    reference: Reference
    controllers: Mapping[str, Controller]
    scenarios: Mapping[str, Scenario]
    gain_reasons: Mapping[str, str]
    montecarlo: MonteCarloSettings
    folder: Path

    @property
    def paper_scenarios(self) -> dict[str, Scenario]:
        """The four scenarios of section 6, in the paper's order (:data:`SCENARIO_NAMES`).

        What the paper's reproduction (metrics table, figures, claims ledger, notebook 02) runs:
        a scenario added to ``scenarios.toml`` is in ``scenarios`` but never here, so it
        cannot change a paper number.

        Returns
        -------
        dict of str to Scenario
            ``nominal``, ``uncertainty``, ``noise``, ``disturbance`` (a new dict each call).

        Raises
        ------
        DataError
            The folder's ``scenarios.toml`` lacks one of them (the message names it).
        """
        missing = [n for n in SCENARIO_NAMES if n not in self.scenarios]
        if missing:
            raise DataError(f"{Path(self.folder) / 'scenarios.toml'}: missing the paper's "
                            f"scenario table(s) {', '.join(f'[{n}]' for n in missing)} (section 6 "
                            f"needs {', '.join(SCENARIO_NAMES)})")
        return {n: self.scenarios[n] for n in SCENARIO_NAMES}

    def scenario(self, name: str) -> Scenario:
        """Return the scenario called ``name``.

        Parameters
        ----------
        name : str
            A key of ``scenarios``.

        Returns
        -------
        Scenario

        Raises
        ------
        InputError
            Unknown name (the message lists the known ones).
        """
        if not isinstance(name, str) or name not in self.scenarios:
            raise InputError(f"unknown scenario {name!r}; choose one of {', '.join(self.scenarios)}")
        return self.scenarios[name]

    def controller(self, name: str) -> Controller:
        """Return the controller called ``name`` (with this dataset's gains).

        Parameters
        ----------
        name : str
            A key of ``controllers``.

        Returns
        -------
        Controller

        Raises
        ------
        InputError
            Unknown name (the message lists the known ones).
        """
        if not isinstance(name, str) or name not in self.controllers:
            raise InputError(f"unknown controller {name!r}; choose one of "
                             f"{', '.join(self.controllers)}")
        return self.controllers[name]


def check_dataset(data, name: str = "data") -> Dataset:
    """Return ``data`` if it is a :class:`Dataset`.

    Parameters
    ----------
    data : Any
        What a caller passed as its dataset.
    name : str
        The argument's name, for the error message.

    Returns
    -------
    Dataset

    Raises
    ------
    InputTypeError
        Not a Dataset (the message says where to get one).
    """
    if not isinstance(data, Dataset):
        raise InputTypeError(f"{name} must be a Dataset (ptsmc.problem.dataset.load_dataset()), got "
                         f"{type(data).__name__}")
    return data


def load_dataset(folder: str | os.PathLike | None = None) -> Dataset:
    """Read ``plant.toml``, ``gains.toml``, ``scenarios.toml`` (and the optional files) from a folder.

    Parameters
    ----------
    folder : str or path-like, optional
        A folder holding the three files (:data:`DATA_FILES`) and optionally ``bounds.toml``,
        ``montecarlo.toml`` and ``thresholds.toml`` (:data:`OPTIONAL_FILES`; the packaged ones
        apply where it has none); default the set shipped with the package
        (:func:`packaged_data_folder`: the paper's Table 2, eq. (67), Remark 3).

    Returns
    -------
    Dataset

    Raises
    ------
    InputTypeError
        ``folder`` is not a str or path-like.
    DataError
        The folder does not exist or lacks a file, or a file is invalid (see the loaders; an
        optional file that is present must be complete and valid).
    """
    folder = packaged_data_folder() if folder is None else _path(folder, "folder")
    if not folder.is_dir():
        raise DataError(f"data folder {str(folder)!r} does not exist or is not a folder")
    missing = [f for f in DATA_FILES if not os.path.lexists(folder / f)]
    if missing:
        raise DataError(f"data folder {str(folder)!r} lacks {', '.join(missing)} "
                        f"(a data folder holds {', '.join(DATA_FILES)})")
    load_bounds(data_file(folder, BOUNDS_FILE))  # a broken bounds.toml is named first
    plant = load_plant(folder / "plant.toml")
    reference = load_reference(folder / "scenarios.toml")
    return Dataset(
        plant=plant,
        reference=reference,
        controllers=load_controllers(folder / "gains.toml", model=plant),
        scenarios=load_scenarios(folder / "scenarios.toml", reference),
        gain_reasons=load_gain_reasons(folder / "gains.toml"),
        montecarlo=load_montecarlo(data_file(folder, MONTECARLO_FILE)),
        folder=folder,
    )
