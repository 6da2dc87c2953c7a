"""ptsmc.validate and ptsmc.dataset.read_toml: strict TOML reading and number validation shared by
every loader."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ptsmc import dataset as _dataset
from ptsmc import validate as _config


def test_packaged_data_folder_holds_the_three_files():
    folder = _dataset.packaged_data_folder()
    for name in _dataset.DATA_FILES:
        assert (folder / name).is_file()


def test_read_toml_reads_a_table(tmp_path):
    p = tmp_path / "a.toml"
    p.write_text("[plant]\nm1 = 2.0\n")
    assert _dataset.read_toml(p) == {"plant": {"m1": 2.0}}


def test_read_toml_missing_file(tmp_path):
    with pytest.raises(ValueError, match=r"nope\.toml: file not found"):
        _dataset.read_toml(tmp_path / "nope.toml")


@pytest.mark.parametrize("text", ["[plant\nm1 = 1", "m1 = = 2", "x = [1, 2"],
                         ids=["unclosed-header", "double-equals", "unclosed-array"])
def test_read_toml_malformed(tmp_path, text):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(ValueError, match=r"bad\.toml: invalid TOML"):
        _dataset.read_toml(p)


def test_check_keys_names_the_unknown_and_the_allowed():
    _config.check_keys({"a": 1}, ["a", "b"], "here")
    with pytest.raises(ValueError, match=r"here: unknown key\(s\) c, zz; allowed: a, b"):
        _config.check_keys({"a": 1, "zz": 2, "c": 3}, ["a", "b"], "here")


@pytest.mark.parametrize("value, msg", [
    (True, "must be a number, got True"),
    ("abc", "must be a number, got 'abc'"),
    (None, "must be a number, got None"),
    ([1.0], "must be a number"),
    (math.nan, "must be finite, got nan"),
    (math.inf, "must be finite, got inf"),
    (-math.inf, "must be finite, got -inf"),
], ids=["bool", "str", "None", "list", "nan", "inf", "-inf"])
def test_finite_float_rejects(value, msg):
    with pytest.raises(ValueError, match=f"^x {msg}"):
        _config.finite_float(value, "x")


def test_finite_float_accepts_numbers_and_numeric_strings():
    assert _config.finite_float(3, "x") == 3.0
    assert _config.finite_float(np.float32(0.5), "x") == 0.5
    assert _config.finite_float("2.5", "x") == 2.5


def test_positive_and_nonnegative():
    assert _config.positive_float(1e-9, "x") == 1e-9
    assert _config.nonnegative_float(0.0, "x") == 0.0
    with pytest.raises(ValueError, match=r"x must be > 0, got 0.0"):
        _config.positive_float(0, "x")
    with pytest.raises(ValueError, match=r"x must be >= 0, got -1.0"):
        _config.nonnegative_float(-1, "x")


def test_pair_broadcasts_scalar_and_validates_each_entry():
    assert _config.pair(2, "k") == (2.0, 2.0)
    assert _config.pair([1, 2], "k") == (1.0, 2.0)
    with pytest.raises(ValueError, match=r"k must be a scalar or a pair \(2 values\), got shape \(3,\)"):
        _config.pair([1, 2, 3], "k")
    with pytest.raises(ValueError, match=r"k\[1\] must be > 0, got -2.0"):
        _config.pair([1, -2], "k", positive=True)
    with pytest.raises(ValueError, match=r"k\[0\] must be >= 0, got -1.0"):
        _config.pair([-1, 2], "k", nonnegative=True)
    with pytest.raises(ValueError, match=r"k\[1\] must be finite, got nan"):
        _config.pair([1, math.nan], "k")


def test_as_joint_array_shapes():
    assert _config.as_joint_array([1, 2], "q").shape == (2,)
    assert _config.as_joint_array(np.zeros((5, 2)), "q").shape == (5, 2)
    with pytest.raises(ValueError, match=r"q must have shape \(2,\) or \(N, 2\), got \(3,\)"):
        _config.as_joint_array([1, 2, 3], "q")
    with pytest.raises(ValueError, match=r"q must have shape \(2,\) or \(N, 2\), got \(2, 3\)"):
        _config.as_joint_array(np.zeros((2, 3)), "q")
    with pytest.raises(ValueError, match=r"q must have shape \(2,\), got \(1, 2\)"):
        _config.as_joint_array(np.zeros((1, 2)), "q", allow_batch=False)
    with pytest.raises(ValueError, match=r"q must be a numeric array"):
        _config.as_joint_array(["a", "b"], "q")
    with pytest.raises(ValueError, match=r"q must be finite"):
        _config.as_joint_array([1.0, np.inf], "q")


def test_read_toml_not_utf8_or_a_folder(tmp_path):
    p = tmp_path / "bin.toml"
    p.write_bytes(b"\xff\xfe\n")
    with pytest.raises(ValueError, match=r"bin\.toml: invalid TOML \(not UTF-8"):
        _dataset.read_toml(p)
    with pytest.raises(ValueError, match="is a folder, not a TOML file"):
        _dataset.read_toml(tmp_path)


def test_table_rejects_non_tables():
    assert _config.table({"a": 1}, "x") == {"a": 1}
    with pytest.raises(ValueError, match=r"f\.toml \[plant\] must be a table, got int 3"):
        _config.table(3, "f.toml [plant]")


def test_check_steps_bounds_the_step_count():
    _config.check_steps(5.0, 1e-3)  # 5000 steps: fine
    _config.check_steps(float("nan"), 1e-3)  # left to the caller's own checks
    with pytest.raises(ValueError, match=r"duration / dt = 5 / 1e-300 = 5e\+300 RK4 steps; at "
                                         r"most 10,000,000 allowed"):
        _config.check_steps(5.0, 1e-300)
    with pytest.raises(ValueError, match=r"--duration / --dt = 1e\+09 / 0.001"):
        _config.check_steps(1e9, 1e-3, ("--duration", "--dt"))
