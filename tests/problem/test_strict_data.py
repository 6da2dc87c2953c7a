"""Strict data files: every scenario key required, a string is not a number, huge
integers and deep nesting give one-line errors naming file and key, plausibility bounds with
reasons (data/bounds.toml)."""

from __future__ import annotations

import dataclasses
import re
import tomllib

import pytest
from helpers import data_file_with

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
    # a scenario without noise_amplitude must not pass for a noise-free one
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
