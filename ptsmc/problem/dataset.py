"""The paper's numbers, read from data files: plant, reference, gains and scenarios.

Every number of the paper (Table 2, eq. (67), Remark 3) and every choice the paper leaves open
(comparison gains, initial state, noise model) lives in three TOML files, never in code:

``plant.toml``
    ``[plant]``: m1, m2, L1, L2, v1, v2, p1, p2 (Table 2).
``gains.toml``
    One table per controller of :data:`ptsmc.problem.controllers.CONTROLLER_NAMES`, every gain
    of its law and a ``reason`` string.
``scenarios.toml``
    ``[reference]`` (eq. 67: o1, o2, a1, a2, w), ``[defaults]`` shared by the scenarios, and one
    table per scenario: the four of section 6 (nominal, uncertainty, noise, disturbance:
    :attr:`Dataset.paper_scenarios`) and any others (the packaged set adds ``digital``).
``thresholds.toml``
    The claims ledger's interpretive numbers (the thresholds that stand in for the paper's words,
    the error box of the design claims), each ``{value, unit, reason}``: read by
    :func:`load_thresholds` for :mod:`ptsmc.audit.ledger`, which names the keys.

:func:`load_dataset` reads a folder holding the three files (default: the set shipped inside the
package as ``ptsmc.data``, the paper's) into a :class:`Dataset`. Data are loaded at the edges of
the program (command line, notebooks, :mod:`ptsmc.audit.reproduce`); computations take the objects.
:func:`read_toml` is the one strict TOML reader: a malformed file, an unknown or missing key fails
the same way everywhere, as :class:`ptsmc.errors.DataError` naming the file, table and key.
"""

from __future__ import annotations

import dataclasses
import functools
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from ptsmc._util.validate import check_complete, check_keys, table
from ptsmc.errors import DataError
from ptsmc.problem.controllers import CONTROLLER_NAMES, Controller, gain_keys, make_controller
from ptsmc.problem.plant import Plant
from ptsmc.problem.plausibility import BOUNDS_FILE, check_plausible, parse_bounds
from ptsmc.problem.reference import REFERENCE_FIELDS, Reference
from ptsmc.problem.scenario import SCENARIO_KEYS, SCENARIO_NAMES, Scenario

__all__ = [
    "DATA_FILES",
    "Dataset",
    "load_dataset",
    "packaged_data_folder",
    "read_toml",
    "load_plant",
    "load_reference",
    "load_controllers",
    "load_scenarios",
    "load_gain_reasons",
    "load_thresholds",
    "THRESHOLDS_FILE",
    "check_dataset",
    "scenario_data_keys",
    "check_plausible_overrides",
    "SCENARIO_OWN_KEYS",
]

#: the file of the claims ledger's interpretive numbers (:func:`load_thresholds`)
THRESHOLDS_FILE = "thresholds.toml"
#: the files a data folder must hold
DATA_FILES = ("plant.toml", "gains.toml", "scenarios.toml", THRESHOLDS_FILE)


def packaged_data_folder() -> Path:
    """Return the folder of the data files shipped with the package (``ptsmc.data``).

    Returns
    -------
    pathlib.Path
        A real folder: in a source checkout the repository's ``data/``, in an installed wheel
        ``site-packages/ptsmc/data``.
    """
    return Path(str(resources.files("ptsmc.data")))


def read_toml(path: str | Path) -> dict[str, Any]:
    """Read a TOML file strictly.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.

    Returns
    -------
    dict
        The parsed document.

    Raises
    ------
    DataError
        The file is missing, a folder, not UTF-8 or not valid TOML (the message names the file).
    """
    path = Path(path)
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise DataError(f"{path}: file not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise DataError(f"{path}: invalid TOML ({exc})") from None
    except UnicodeDecodeError as exc:
        raise DataError(f"{path}: invalid TOML (not UTF-8: {exc.reason} at byte {exc.start})") \
            from None
    except IsADirectoryError:
        raise DataError(f"{path}: is a folder, not a TOML file") from None
    except PermissionError:
        raise DataError(f"{path}: not readable (permission denied)") from None
    except RecursionError:  # tomllib recurses once per nesting level of an array
        raise DataError(f"{path}: {_deepest(path)}: arrays nested too deeply (a data value is a "
                        f"number, a string or a flat list)") from None


def _deepest(path: Path) -> str:
    """``line N, key K`` of the most deeply nested array in a TOML file (for a message)."""
    best, where = -1, "somewhere"
    try:
        lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError:
        return where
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


@functools.cache
def _bounds_file(path: Path) -> dict:
    return parse_bounds(read_toml(path), str(path))


def _bounds(data_file: str | Path, section: str) -> tuple[dict, str]:
    """Return the plausibility bounds of ``section`` for a data file, and the bounds file's path.

    From ``bounds.toml`` beside the data file when the folder has one, else the packaged
    ``bounds.toml`` (bounds only ever refuse a value; they never change one).
    """
    own = Path(data_file).parent / BOUNDS_FILE
    path = own if own.is_file() else packaged_data_folder() / BOUNDS_FILE
    return _bounds_file(path.resolve()).get(section, {}), str(path)


def _plausible(values: Mapping, data_file, section: str, where: str) -> None:
    bounds, source = _bounds(data_file, section)
    check_plausible(values, bounds, where, source)


def check_plausible_overrides(values: Mapping[str, Any], data: Dataset, section: str = "scenarios",
                              where: str = "command line") -> None:
    """Check values that override the data (``simulate --q0 ...``) against the same bounds.

    Parameters
    ----------
    values : mapping
        Key (as in the data file) to value; None values are skipped.
    data : Dataset
        Its folder's ``bounds.toml`` (or the packaged one) applies.
    section : str
        ``"scenarios"``, ``"plant"``, ``"reference"`` or ``"gains.<controller>"``.
    where : str
        Named in the message.

    Raises
    ------
    DataError
        A value outside its plausibility bound (the message gives the bound and its reason).
    """
    given = {k: list(v) if isinstance(v, tuple) else v for k, v in values.items() if v is not None}
    _plausible(given, Path(data.folder) / "scenarios.toml", section, where)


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
    try:
        return ref
    except ValueError as exc:
        raise _data_error(f"{path} [reference]", exc) from None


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
        In the order of :data:`~ptsmc.problem.controllers.CONTROLLER_NAMES`.

    Raises
    ------
    DataError
        Missing or unknown table or key, a reason that is not a string, a gain out of range.
    """
    if not isinstance(model, Plant):
        raise DataError(f"model must be a Plant, got {type(model).__name__}")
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
        if not isinstance(reason, str):
            raise DataError(f"{where}: reason must be a string, got {reason!r}")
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
        out[name] = str(tab["reason"])
    return out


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
        Every law of :data:`~ptsmc.problem.controllers.CONTROLLER_NAMES` with its gains; the
        model-based ones (CTC, SMC) carry ``plant`` as their nominal model.
    scenarios : Mapping of str to Scenario
        Every scenario of ``scenarios.toml`` in the file's order, each with ``reference``: the
        four of section 6 and any the folder adds (the packaged set: ``digital``). The paper's
        computations use :attr:`paper_scenarios`, never all of these.
    gain_reasons : Mapping of str to str
        Why each controller's gains were chosen.
    folder : pathlib.Path
        The folder the files were read from.
    """

    plant: Plant
    reference: Reference
    controllers: Mapping[str, Controller]
    scenarios: Mapping[str, Scenario]
    gain_reasons: Mapping[str, str]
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
        from ptsmc.errors import InputError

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
        from ptsmc.errors import InputError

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
    InputError
        Not a Dataset (the message says where to get one).
    """
    from ptsmc.errors import InputError

    if not isinstance(data, Dataset):
        raise InputError(f"{name} must be a Dataset (ptsmc.problem.dataset.load_dataset()), got "
                         f"{type(data).__name__}")
    return data


def load_dataset(folder: str | Path | None = None) -> Dataset:
    """Read ``plant.toml``, ``gains.toml`` and ``scenarios.toml`` from a folder.

    The folder must also hold ``thresholds.toml`` (:data:`DATA_FILES`); the claims ledger reads
    it (:func:`load_thresholds`).

    Parameters
    ----------
    folder : str or pathlib.Path, optional
        A folder holding the files of :data:`DATA_FILES`; default the set shipped with the
        package (:func:`packaged_data_folder`: the paper's Table 2, eq. (67), Remark 3).

    Returns
    -------
    Dataset

    Raises
    ------
    DataError
        The folder does not exist or lacks a file, or a file is invalid (see the loaders).
    """
    folder = packaged_data_folder() if folder is None else Path(folder)
    if not folder.is_dir():
        raise DataError(f"data folder {str(folder)!r} does not exist or is not a folder")
    missing = [f for f in DATA_FILES if not (folder / f).is_file()]
    if missing:
        raise DataError(f"data folder {str(folder)!r} lacks {', '.join(missing)} "
                        f"(a data folder holds {', '.join(DATA_FILES)})")
    plant = load_plant(folder / "plant.toml")
    reference = load_reference(folder / "scenarios.toml")
    return Dataset(
        plant=plant,
        reference=reference,
        controllers=load_controllers(folder / "gains.toml", model=plant),
        scenarios=load_scenarios(folder / "scenarios.toml", reference),
        gain_reasons=load_gain_reasons(folder / "gains.toml"),
        folder=folder,
    )
