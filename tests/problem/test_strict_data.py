"""Strict data files: every scenario key required, a string is not a number, huge integers and
deep nesting give one-line errors naming file and key, plausibility bounds with reasons
(data/bounds.toml), complete or refused wherever the bounds file lies, read afresh on each load."""

from __future__ import annotations

import dataclasses
import re
import tomllib

import pytest
from helpers import data_file_with, mentions

from ptsmc.cli.main import main
from ptsmc.errors import DataError
from ptsmc.problem.dataset import (
    DATA_FILES,
    SCENARIO_OWN_KEYS,
    load_dataset,
    packaged_data_folder,
    scenario_data_keys,
)
from ptsmc.problem.plausibility import BOUNDS_FILE, parse_bounds
from ptsmc.problem.scenario import SCENARIO_KEYS, Scenario

SIM = ["simulate", "--controller", "zero", "--scenario", "nominal", "--duration", "0.01"]


@pytest.fixture
def folder(tmp_path):
    """A copy of the packaged data folder (without bounds.toml: the packaged bounds apply)."""
    data = tmp_path / "data"
    data.mkdir()
    for f in DATA_FILES:
        (data / f).write_text((packaged_data_folder() / f).read_text())
    return data


def _fails(folder, capsys, name, text, fragment):
    (folder / name).write_text(text)
    with pytest.raises(DataError) as info:
        load_dataset(folder)
    assert fragment in str(info.value), str(info.value)
    assert main(SIM + ["--data", str(folder), "--csv", "-"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("ptsmc: error: ") and err.count("\n") == 1 and fragment in err, err
    return str(info.value)


def test_scenario_keys_are_the_scenario_fields():
    fields = {f.name for f in dataclasses.fields(Scenario)} - {"name", "reference"}
    assert set(scenario_data_keys()) == fields == set(SCENARIO_KEYS)
    assert set(SCENARIO_OWN_KEYS) <= fields


@pytest.mark.parametrize("scenario, key", [("noise", "noise_amplitude"),
                                           ("uncertainty", "mass_scale"),
                                           ("disturbance", "disturbance_frequency"),
                                           ("nominal", "description")])
def test_a_scenario_key_left_out_is_an_error(folder, capsys, scenario, key):
    # a left-out noise_amplitude must not make the noise scenario silently noise-free
    _fails(folder, capsys, "scenarios.toml", data_file_with("scenarios.toml", scenario, key, None),
           f"scenarios.toml [{scenario}]: missing key(s) {key} (every scenario states them; "
           f"nothing is defaulted)")


def test_a_shared_key_left_out_everywhere_is_an_error(folder, capsys):
    _fails(folder, capsys, "scenarios.toml",
           data_file_with("scenarios.toml", "defaults", "noise_signals", None),
           "scenarios.toml [nominal]: missing key(s) noise_signals (give them in this table or "
           "in [defaults]; nothing is defaulted)")


def test_own_keys_may_not_hide_in_defaults(folder, capsys):
    text = (packaged_data_folder() / "scenarios.toml").read_text().replace(
        "[defaults]\n", "[defaults]\nnoise_amplitude = 0.0\n")
    _fails(folder, capsys, "scenarios.toml", text,
           "scenarios.toml [defaults]: noise_amplitude must be given in each scenario's own table")


@pytest.mark.parametrize("name, table, key, value, fragment", [
    ("plant.toml", "plant", "m1", '"10"',
     "plant.toml [plant]: m1 must be a number, got the string '10' (write the number without "
     "quotes)"),
    ("gains.toml", "proposed", "kp", '["5", 5.0]',
     "gains.toml [proposed]: kp[0] must be a number, got the string '5'"),
    ("scenarios.toml", "defaults", "duration", '"5"', "duration must be a number, got the string"),
    ("plant.toml", "plant", "m1", "1" + "0" * 400,
     "plant.toml [plant]: m1 must be a number a float can hold (|x| < 1.8e308), got an integer "
     "of about 401 digits"),
    ("scenarios.toml", "defaults", "q0", "[0.3, 1" + "0" * 400 + "]",
     "q0[1] must be a number a float can hold"),
    ("scenarios.toml", "defaults", "q0", "[" * 40 + "0.3" + "]" * 40,
     "q0 must be a scalar or a pair (2 values), got an array nested 40 deep"),
], ids=["string-m1", "string-kp", "string-duration", "huge-int", "huge-int-in-pair", "nested"])
def test_not_a_number_is_one_line_naming_file_and_key(folder, capsys, name, table, key, value,
                                                      fragment):
    msg = _fails(folder, capsys, name, data_file_with(name, table, key, value), fragment)
    assert len(msg) < 300  # a 400-digit number is not echoed back


def test_nesting_too_deep_for_the_toml_parser(folder, capsys):
    text = data_file_with("plant.toml", "plant", "m1", "[" * 5000 + "1" + "]" * 5000)
    _fails(folder, capsys, "plant.toml", text, "plant.toml: line ")
    msg = _fails(folder, capsys, "plant.toml", text, ", key m1: arrays nested too deeply")
    assert len(msg) < 300


@pytest.mark.parametrize("name, table, key, value, fragment", [
    ("plant.toml", "plant", "m1", "1e300",
     "plant.toml [plant]: m1 = 1e+300 kg is outside the plausible range [0.001, 1000] kg (a "
     "manipulator link weighs between a gram"),
    ("plant.toml", "plant", "L2", "1e-9", "L2 = 1e-09 m is outside the plausible range"),
    ("gains.toml", "ctc", "kp", "[400.0, 1e12]",
     "gains.toml [ctc]: kp[1] = 1e+12 1/s^2 is outside the plausible range [0, 1e+08] 1/s^2"),
    ("scenarios.toml", "defaults", "q0", "[0.3, 40.0]",
     "scenarios.toml [defaults]: q0[1] = 40 rad is outside the plausible range [-10, 10] rad"),
    ("scenarios.toml", "noise", "noise_amplitude", "3.0",
     "scenarios.toml [noise]: noise_amplitude = 3 rad or rad/s is outside the plausible range"),
    ("scenarios.toml", "reference", "w", "1e9", "scenarios.toml [reference]: w = 1e+09"),
], ids=["m1-1e300", "L2-tiny", "ctc-kp", "q0-degrees", "noise", "reference-w"])
def test_absurd_values_are_refused_with_the_reason(folder, capsys, name, table, key, value,
                                                   fragment):
    msg = _fails(folder, capsys, name, data_file_with(name, table, key, value), fragment)
    assert msg.endswith(f"bounds in {packaged_data_folder() / BOUNDS_FILE})")


def test_a_folder_may_carry_its_own_bounds(folder):
    text = (packaged_data_folder() / BOUNDS_FILE).read_text().replace(
        'm1 = {min = 1e-3, max = 1e3, unit = "kg", reason = "a manipulator',
        'm1 = {min = 1e-3, max = 1e6, unit = "kg", reason = "widened for a crane study; a manipulator')
    (folder / BOUNDS_FILE).write_text(text)
    (folder / "plant.toml").write_text(data_file_with("plant.toml", "plant", "m1", "2e4"))
    assert load_dataset(folder).plant.m1 == 2e4
    (folder / "plant.toml").write_text(data_file_with("plant.toml", "plant", "m1", "2e7"))
    with pytest.raises(DataError, match=re.escape(f"bounds in {folder / BOUNDS_FILE})")):
        load_dataset(folder)


def test_every_numeric_data_key_has_a_bound():
    folder = packaged_data_folder()
    bounds = parse_bounds(tomllib.loads((folder / BOUNDS_FILE).read_text()), BOUNDS_FILE)

    def numeric(tab):
        return {k for k, v in tab.items() if isinstance(v, int | float | list)
                and not isinstance(v, bool) and k != "noise_signals"}

    plant = tomllib.loads((folder / "plant.toml").read_text())
    assert numeric(plant["plant"]) <= set(bounds["plant"])
    gains = tomllib.loads((folder / "gains.toml").read_text())
    for name, tab in gains.items():
        assert numeric(tab) <= set(bounds.get(f"gains.{name}", {})), name
    scen = tomllib.loads((folder / "scenarios.toml").read_text())
    assert numeric(scen.pop("reference")) <= set(bounds["reference"])
    for name, tab in scen.items():
        assert numeric(tab) <= set(bounds["scenarios"]), name
    for section in bounds.values():  # every bound brackets the packaged value and says why
        for b in section.values():
            assert b.min <= b.max and len(b.reason) > 20


@pytest.mark.parametrize("text, fragment", [
    ("[plant]\nm1 = {min = 1, max = 0, unit = 'kg', reason = 'x'}\n", "min 1 > max 0"),
    ("[plant]\nm1 = {min = 1, unit = 'kg', reason = 'x'}\n", "missing max"),
    ("[plant]\nm1 = {min = 0, max = 1, unit = 'kg', reason = ' '}\n", "reason must say why"),
    ("[plant]\nm1 = {min = 0, max = 1, unit = 'kg', reason = 'x', typo = 1}\n", "unknown typo"),
    ("[weather]\n", "unknown table [weather]"),
])
def test_bounds_file_is_strict_too(text, fragment):
    with pytest.raises(DataError, match=re.escape(fragment)):
        parse_bounds(tomllib.loads(text), "b.toml")


def test_command_line_overrides_meet_the_same_bounds(capsys):
    assert main(SIM[:-2] + ["--q0", "40,0", "--csv", "-"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("ptsmc: error: --q0: q0[0] = 40 rad is outside the plausible range "
                          "[-10, 10] rad (more than a turn and a half") and err.count("\n") == 1
    assert main(SIM[:-2] + ["--dq0", "0,500", "--csv", "-"]) == 2
    assert "ptsmc: error: --dq0: dq0[1] = 500 rad/s is outside" in capsys.readouterr().err


# ---- bounds.toml: complete or refused, wherever it lies -------------------------------------

def _packaged_bounds() -> str:
    return (packaged_data_folder() / BOUNDS_FILE).read_text()


def _without_line(text: str, start: str) -> str:
    lines = text.splitlines(keepends=True)
    kept = [line for line in lines if not line.startswith(start)]
    assert len(kept) == len(lines) - 1, start
    return "".join(kept)


def _without_table(text: str, table: str) -> str:
    out, skip = [], False
    for line in text.splitlines(keepends=True):
        if line.startswith("["):
            skip = line.strip() == f"[{table}]"
        if not skip:
            out.append(line)
    return "".join(out)


@pytest.mark.parametrize("make, fragment", [
    (lambda t: "", "bounds.toml: missing table [plant] (every bound is stated"),
    (lambda t: "# nothing but a comment\n", "bounds.toml: missing table [plant]"),
    (lambda t: _without_line(t, "m1 = "), "bounds.toml [plant]: missing bound(s) m1 (every bound "
                                          "is stated: one left out would switch its check off"),
    (lambda t: _without_line(t, "q0 = "), "bounds.toml [scenarios]: missing bound(s) q0"),
    (lambda t: _without_line(t, "kv = "), "bounds.toml [gains.ctc]: missing bound(s) kv"),
    (lambda t: _without_table(t, "reference"), "bounds.toml: missing table [reference]"),
    (lambda t: _without_table(t, "gains.pdsmc"), "bounds.toml: missing table [gains.pdsmc]"),
    (lambda t: t.replace('m1 = {min = 1e-3, max = 1e3, unit = "kg", reason = "a manipulator '
                         'link weighs between a gram (micro-manipulators) and a tonne (the '
                         'heaviest industrial arms)"}', "m1 = {}"),
     "bounds.toml [plant] m1: missing min, max, unit, reason"),
    (lambda t: t.replace('reason = "a manipulator link weighs between a gram (micro-manipulators)'
                         ' and a tonne (the heaviest industrial arms)"', 'reason = ""', 1),
     "bounds.toml [plant] m1: reason must say why"),
    (lambda t: t + '\n[gains.lqr]\nq = {min = 0, max = 1, unit = "", reason = "no such law"}\n',
     "bounds.toml: unknown table(s) [gains.lqr]"),
    (lambda t: t.replace("[reference]\n", '[reference]\nbandwidth = {min = 0, max = 1, unit = "Hz",'
                                          ' reason = "no data file has it"}\n'),
     "bounds.toml [reference]: unknown key(s) bandwidth: no data file has them"),
], ids=["empty", "comment-only", "missing-m1", "missing-q0", "missing-ctc-kv", "missing-reference",
        "missing-pdsmc", "empty-entry", "empty-reason", "unknown-law", "unknown-key"])
def test_a_folders_bounds_toml_is_complete_or_refused(folder, capsys, make, fragment):
    """A bound left out of a folder's bounds.toml would switch its check off: refused."""
    msg = _fails(folder, capsys, BOUNDS_FILE, make(_packaged_bounds()), fragment)
    assert msg.startswith(str(folder / BOUNDS_FILE)), msg


def test_an_empty_bounds_toml_no_longer_lets_m1_1e300_through(folder, capsys):
    (folder / "plant.toml").write_text(data_file_with("plant.toml", "plant", "m1", "1e300"))
    _fails(folder, capsys, BOUNDS_FILE, "", "bounds.toml: missing table [plant]")
    (folder / BOUNDS_FILE).unlink()  # without one, the packaged bounds apply
    with pytest.raises(DataError, match=r"m1 = 1e\+300 kg is outside the plausible range"):
        load_dataset(folder)


def test_a_missing_q0_bound_does_not_let_q0_1000_through(folder, capsys):
    (folder / BOUNDS_FILE).write_text(_without_line(_packaged_bounds(), "q0 = "))
    assert main(SIM + ["--q0", "1000,0", "--data", str(folder), "--csv", "-"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "[scenarios]: missing bound(s) q0" in err, err


def _fifo(path):
    import os

    os.mkfifo(path)


@pytest.mark.parametrize("make, fragment", [
    (lambda p: p.mkdir(), "bounds.toml: is a folder, not a TOML file"),
    (lambda p: p.symlink_to(p.parent / "nowhere.toml"), "bounds.toml: dangling symbolic link"),
    (lambda p: p.symlink_to(p), "bounds.toml: "),                        # a link loop
    (_fifo, "bounds.toml: not a regular file (a device, pipe or socket)"),  # never read: no hang
], ids=["folder", "dangling-link", "link-loop", "fifo"])
def test_a_bounds_toml_that_is_not_a_file_is_refused_not_ignored(folder, capsys, make, fragment):
    (folder / "plant.toml").write_text(data_file_with("plant.toml", "plant", "m1", "1e300"))
    make(folder / BOUNDS_FILE)
    with pytest.raises(DataError) as info:
        load_dataset(folder)
    assert str(info.value).startswith(str(folder / BOUNDS_FILE)) and fragment in str(info.value)
    assert main(SIM + ["--data", str(folder), "--csv", "-"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and fragment in err, err


def test_an_edited_bounds_toml_is_read_again_in_the_same_process(folder):
    """The parsed bounds are cached by content, not by path: an edit is seen at once."""
    wide = _packaged_bounds().replace('m1 = {min = 1e-3, max = 1e3, unit = "kg"',
                                      'm1 = {min = 1e-3, max = 1e6, unit = "kg"')
    (folder / "plant.toml").write_text(data_file_with("plant.toml", "plant", "m1", "2e4"))
    (folder / BOUNDS_FILE).write_text(wide)
    assert load_dataset(folder).plant.m1 == 2e4
    (folder / BOUNDS_FILE).write_text(_packaged_bounds())     # narrowed again
    with pytest.raises(DataError, match=r"m1 = 20000 kg is outside the plausible range"):
        load_dataset(folder)
    (folder / BOUNDS_FILE).write_text(wide)
    assert load_dataset(folder).plant.m1 == 2e4


def test_the_packaged_bounds_bound_exactly_the_numeric_data_keys():
    from ptsmc.problem.dataset import bounds_keys, load_bounds

    bounds = load_bounds(packaged_data_folder() / BOUNDS_FILE)
    want = bounds_keys()
    assert {s: set(b) for s, b in bounds.items() if b} == {s: set(k) for s, k in want.items()}
    assert "actuator_bandwidth" not in bounds["scenarios"]    # no data file has that key


@pytest.mark.parametrize("name, table, value, fragment", [
    ("gains.toml", "proposed", '""', "gains.toml [proposed]: reason must say why (got an empty "
                                     "string)"),
    ("gains.toml", "zero", '"   "', "gains.toml [zero]: reason must say why"),
    ("gains.toml", "ctc", "3", "gains.toml [ctc]: reason must be a string, got 3"),
], ids=["empty", "blank", "number"])
def test_a_gains_reason_must_say_why(folder, capsys, name, table, value, fragment):
    _fails(folder, capsys, name, data_file_with(name, table, "reason", value), fragment)


# ---- montecarlo.toml: the study's spread, with its reason -----------------------------------

@pytest.mark.parametrize("text, fragment", [
    ("", "montecarlo.toml: missing table [montecarlo]"),
    ("[montecarlo]\nspread = 0.2\n", "montecarlo.toml [montecarlo]: missing key(s) reason"),
    ("[montecarlo]\nreason = 'x'\n", "montecarlo.toml [montecarlo]: missing key(s) spread"),
    ("[montecarlo]\nspread = 1.0\nreason = 'x'\n",
     "montecarlo.toml [montecarlo]: spread must be in [0, 1) (a relative half-width), got 1.0"),
    ("[montecarlo]\nspread = '0.1'\nreason = 'x'\n",
     "montecarlo.toml [montecarlo]: spread must be a number, got the string '0.1'"),
    ("[montecarlo]\nspread = 0.1\nreason = ''\n", "montecarlo.toml [montecarlo]: reason must say "
                                                  "why"),
    ("[montecarlo]\nspread = 0.1\nreason = 'x'\nseed = 3\n",
     "montecarlo.toml [montecarlo]: unknown key(s) seed"),
    ("[mc]\n", "montecarlo.toml: unknown key(s) mc"),
], ids=["empty", "no-reason", "no-spread", "spread-1", "string", "empty-reason", "unknown-key",
        "unknown-table"])
def test_a_folders_montecarlo_toml_is_strict(folder, capsys, text, fragment):
    _fails(folder, capsys, "montecarlo.toml", text, fragment)


def test_the_spread_default_comes_from_the_data(folder):
    from ptsmc.problem.dataset import MONTECARLO_FILE, load_montecarlo

    packaged = load_montecarlo(packaged_data_folder() / MONTECARLO_FILE)
    assert load_dataset().montecarlo == packaged
    assert load_dataset(folder).montecarlo == packaged      # a folder without one: the packaged
    (folder / MONTECARLO_FILE).write_text("[montecarlo]\nspread = 0.25\nreason = 'a wider box'\n")
    assert load_dataset(folder).montecarlo.spread == 0.25
    # the packaged choice is the paper's scenario 1 perturbation (+10 % of masses and lengths)
    unc = load_dataset().scenario("uncertainty")
    assert packaged.spread == pytest.approx(unc.mass_scale - 1) == pytest.approx(
        unc.length_scale - 1)


_GOOD = {"min": 0.0, "max": 1.0, "unit": "kg", "reason": "a real arm"}


@pytest.mark.parametrize("doc, facts", [
    ({"plant": 3}, ("b.toml [plant]", "a table", "int")),
    ({"plant": {"m1": 3}}, ("b.toml [plant] m1", "{min, max, unit, reason}", "int")),
    ({"plant": {"m1": {**_GOOD, "min": "0"}}}, ("b.toml [plant] m1 min", "a number", "str")),
    ({"plant": {"m1": {**_GOOD, "max": 10**400}}}, ("b.toml [plant] m1 max", "too large")),
    ({"plant": {"m1": {**_GOOD, "max": float("nan")}}}, ("b.toml [plant] m1 max", "nan")),
    ({"plant": {"m1": {**_GOOD, "unit": 3}}}, ("b.toml [plant] m1 unit", "a string")),
    ({"gains": 3}, ("b.toml [gains]", "one table per controller")),
], ids=["table", "bound", "str", "huge", "nan", "unit", "gains"])
def test_a_bad_bounds_document_names_the_file_table_and_key(doc, facts):
    with pytest.raises(DataError, match=mentions(*facts)):
        parse_bounds(doc, "b.toml")
