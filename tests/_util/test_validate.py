"""ptsmc._util.validate and ptsmc.problem.dataset.read_toml: strict TOML reading and number validation
shared by
every loader."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import mentions

from ptsmc._util import validate
from ptsmc.errors import DataError, InputError, InputTypeError
from ptsmc.problem import dataset as _dataset


def test_packaged_data_folder_holds_the_three_files():
    folder = _dataset.packaged_data_folder()
    for name in _dataset.DATA_FILES:
        assert (folder / name).is_file()


def test_read_toml_reads_a_table(tmp_path):
    p = tmp_path / "a.toml"
    p.write_text("[plant]\nm1 = 2.0\n")
    assert _dataset.read_toml(p) == {"plant": {"m1": 2.0}}


def test_read_toml_missing_file(tmp_path):
    with pytest.raises(DataError, match=mentions("nope.toml", "not found")):
        _dataset.read_toml(tmp_path / "nope.toml")


@pytest.mark.parametrize("text", ["[plant\nm1 = 1", "m1 = = 2", "x = [1, 2"],
                         ids=["unclosed-header", "double-equals", "unclosed-array"])
def test_read_toml_malformed(tmp_path, text):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(DataError, match=mentions("bad.toml", "invalid TOML")):
        _dataset.read_toml(p)


def test_check_keys_names_the_unknown_and_the_allowed():
    validate.check_keys({"a": 1}, ["a", "b"], "here")
    with pytest.raises(InputError, match=mentions("here", "unknown", "c, zz", "a, b")):
        validate.check_keys({"a": 1, "zz": 2, "c": 3}, ["a", "b"], "here")


@pytest.mark.parametrize("value, exc, facts", [
    (True, InputTypeError, ("a number", "True")),
    ("abc", InputTypeError, ("a number", "string", "'abc'")),
    ("10", InputTypeError, ("a number", "'10'", "without quotes")),
    (10**400, InputError, ("1.8e308", "401 digits")),
    (None, InputTypeError, ("a number", "None")),
    ([1.0], InputTypeError, ("a number", "[1.0]")),
    (math.nan, InputError, ("finite", "nan")),
    (math.inf, InputError, ("finite", "inf")),
    (-math.inf, InputError, ("finite", "-inf")),
], ids=["bool", "str", "numeric-str", "huge-int", "None", "list", "nan", "inf", "-inf"])
def test_finite_float_rejects(value, exc, facts):
    with pytest.raises(exc, match=mentions("x", *facts)) as err:
        validate.finite_float(value, "x")
    assert str(err.value).startswith("x ")  # the message starts with what is wrong


def test_finite_float_accepts_numbers_not_strings():
    assert validate.finite_float(3, "x") == 3.0
    assert validate.finite_float(np.float32(0.5), "x") == 0.5
    assert validate.finite_float(np.array(2.5), "x") == 2.5
    with pytest.raises(InputTypeError, match=mentions("x", "a number", "'2.5'")):
        validate.finite_float("2.5", "x")


@pytest.mark.parametrize("value, exc, facts", [
    ([[[0.3]]], InputError, ("q", "a pair (2 values)", "nested 3 deep")),
    (eval("[" * 200 + "1" + "]" * 200), InputError, ("q", "nested 64+ deep")),
    ("0.3", InputTypeError, ("q", "a pair of numbers", "'0.3'")),
    ([0.3, 10**400], InputError, ("q[1]", "1.8e308", "401 digits")),
    ([0.3, "1"], InputTypeError, ("q[1]", "a number", "'1'")),
], ids=["nested", "deep", "str", "huge", "str-item"])
def test_pair_rejects_nesting_strings_huge_ints(value, exc, facts):
    with pytest.raises(exc, match=mentions(*facts)):
        validate.pair(value, "q")


@pytest.mark.parametrize("value, exc, fact", [
    (["1", "2"], InputTypeError, "strings"), ([True, False], InputTypeError, "booleans"),
    ([[1, 2, 3]], InputError, "(1, 3)"), ([[[1, 2]]], InputTypeError, "a deeper array"),
    ([1, 10**400], InputTypeError, "numeric array"),
])
def test_joint_array_rejects_non_numbers(value, exc, fact):
    with pytest.raises(exc, match=mentions("q", "(2,) or (N, 2)", fact)):
        validate.as_joint_array(value, "q")


def test_positive_and_nonnegative():
    assert validate.positive_float(1e-9, "x") == 1e-9
    assert validate.nonnegative_float(0.0, "x") == 0.0
    with pytest.raises(InputError, match=mentions("x", "> 0", "0.0")):
        validate.positive_float(0, "x")
    with pytest.raises(InputError, match=mentions("x", ">= 0", "-1.0")):
        validate.nonnegative_float(-1, "x")


def test_pair_broadcasts_scalar_and_validates_each_entry():
    assert validate.pair(2, "k") == (2.0, 2.0)
    assert validate.pair([1, 2], "k") == (1.0, 2.0)
    with pytest.raises(InputError, match=mentions("k", "a pair (2 values)", "(3,)")):
        validate.pair([1, 2, 3], "k")
    with pytest.raises(InputError, match=mentions("k[1]", "> 0", "-2.0")):
        validate.pair([1, -2], "k", positive=True)
    with pytest.raises(InputError, match=mentions("k[0]", ">= 0", "-1.0")):
        validate.pair([-1, 2], "k", nonnegative=True)
    with pytest.raises(InputError, match=mentions("k[1]", "finite", "nan")):
        validate.pair([1, math.nan], "k")


def test_as_joint_array_shapes():
    assert validate.as_joint_array([1, 2], "q").shape == (2,)
    assert validate.as_joint_array(np.zeros((5, 2)), "q").shape == (5, 2)
    with pytest.raises(InputError, match=mentions("q", "(2,) or (N, 2)", "(3,)")):
        validate.as_joint_array([1, 2, 3], "q")
    with pytest.raises(InputError, match=mentions("q", "(2,) or (N, 2)", "(2, 3)")):
        validate.as_joint_array(np.zeros((2, 3)), "q")
    with pytest.raises(InputError, match=mentions("q", "(2,)", "(1, 2)")) as err:
        validate.as_joint_array(np.zeros((1, 2)), "q", allow_batch=False)
    assert "(N, 2)" not in str(err.value)  # a single sample is asked for
    with pytest.raises(InputTypeError, match=mentions("q", "numeric array", "strings")):
        validate.as_joint_array(["a", "b"], "q")
    with pytest.raises(InputError, match=mentions("q", "finite", "[1.0, inf]")):
        validate.as_joint_array([1.0, np.inf], "q")


def test_as_joint_array_float_arrays_take_the_same_checks():
    """A float64 array of the right shape skips the conversions, not the checks."""
    x = np.array([[0.1, 0.2], [0.3, 0.4]])
    assert validate.as_joint_array(x, "q") is x
    with pytest.raises(InputError, match=mentions("q", "finite", "[[0.1, nan]]")):
        validate.as_joint_array(np.array([[0.1, np.nan]]), "q")
    with pytest.raises(InputError, match=mentions("q", "finite", "[inf, 0.0]")):
        validate.as_joint_array(np.array([np.inf, 0.0]), "q")
    with pytest.raises(InputError, match=mentions("q", "(2,)", "(1, 2)")):
        validate.as_joint_array(np.zeros((1, 2)), "q", allow_batch=False)
    y = validate.as_joint_array(np.float32([1, 2]), "q")
    assert y.dtype == np.float64 and y.tolist() == [1.0, 2.0]


def test_read_toml_not_utf8_or_a_folder(tmp_path):
    p = tmp_path / "bin.toml"
    p.write_bytes(b"\xff\xfe\n")
    with pytest.raises(DataError, match=mentions("bin.toml", "invalid TOML", "not UTF-8")):
        _dataset.read_toml(p)
    with pytest.raises(DataError, match=mentions(str(tmp_path), "a folder")):
        _dataset.read_toml(tmp_path)


def test_table_rejects_non_tables():
    assert validate.table({"a": 1}, "x") == {"a": 1}
    with pytest.raises(InputError, match=mentions("f.toml [plant]", "a table", "int 3")):
        validate.table(3, "f.toml [plant]")


def test_check_steps_bounds_the_step_count():
    validate.check_steps(5.0, 1e-3)  # 5000 steps: fine
    validate.check_steps(float("nan"), 1e-3)  # left to the caller's own checks
    with pytest.raises(InputError, match=mentions("duration / dt", "5e+300", "10,000,000")):
        validate.check_steps(5.0, 1e-300)
    with pytest.raises(InputError, match=mentions("--duration / --dt", "1e+12", "10,000,000")):
        validate.check_steps(1e9, 1e-3, ("--duration", "--dt"))


def test_integer_validators():
    assert validate.integer(np.int64(3), "n", 1) == 3 and validate.nonnegative_int(0, "s") == 0
    for bad in (True, 1.5, "2", None):
        with pytest.raises(InputTypeError, match=mentions("n", "integer >= 1", repr(bad))):
            validate.integer(bad, "n", 1)
    with pytest.raises(InputError, match=mentions("seed", "integer >= 0", "-1")):
        validate.nonnegative_int(-1, "seed")
    assert validate.integer(-5, "k") == -5
    assert validate.workers(None) is None and validate.workers(1) == 1
    with pytest.raises(InputError, match=mentions("--workers", f"1..{validate.default_workers()}",
                                                  "got 0")):
        validate.workers(0, "--workers")


def test_the_default_worker_count_is_the_largest_accepted():
    top = validate.default_workers()
    assert isinstance(top, int) and top >= 1 and validate.workers(top) == top
    with pytest.raises(InputError, match=mentions("workers", f"1..{top}", f"got {top + 1}")):
        validate.workers(top + 1)


def test_matrix_validators():
    assert validate.square_matrix([[1, 2], [3, 4]], "A").shape == (2, 2)
    with pytest.raises(InputError, match=mentions("A", "square", "(2, 3)")):
        validate.square_matrix(np.zeros((2, 3)), "A")
    with pytest.raises(InputError, match=mentions("A", "(4, 4)", "(2, 2)")):
        validate.square_matrix(np.eye(2), "A", 4)
    P = validate.symmetric_matrix([[1.0, 2.0], [2.0 + 1e-12, 3.0]], "P")
    assert np.array_equal(P, P.T)
    with pytest.raises(InputError, match=mentions("P", "symmetric", "= 1")):
        validate.symmetric_matrix([[1.0, 2.0], [3.0, 4.0]], "P")


def test_finite_array_takes_numbers_of_any_shape_and_refuses_the_rest():
    assert validate.finite_array(2, "t").tolist() == 2.0
    assert validate.finite_array(np.arange(6).reshape(2, 3), "t").dtype == np.float64
    x = np.array([0.5, 1.5])
    assert validate.finite_array(x, "t") is x
    for bad in ("1.5", None, True, [1.0, "2"], [[1.0], [2.0, 3.0]], 1j):
        with pytest.raises(InputTypeError, match=mentions("t", "a finite number or array", repr(bad))):
            validate.finite_array(bad, "t")
    with pytest.raises(InputError, match=mentions("t", "a number or a 1-D array", "(1, 2)")):
        validate.finite_array([[0.0, 1.0]], "t", what="a number or a 1-D array", max_ndim=1)
    with pytest.raises(InputError, match=mentions("t", "finite", "[0.0, inf]")):
        validate.finite_array([0.0, math.inf], "t")


@pytest.mark.parametrize("bad", ["0.1", ["0.1", "0.2"], [True, False], [[0.1], [0.2, 0.3]], None],
                         ids=["str", "str-items", "bools", "ragged", "None"])
def test_finite_vector_refuses_what_is_not_numbers(bad):
    with pytest.raises(InputTypeError, match=mentions("g", "a sequence of angles", repr(bad))):
        validate.finite_vector(bad, "g", "angles")
    assert validate.finite_vector([[0.1, 0.2]], "g").tolist() == [0.1, 0.2]
    with pytest.raises(InputError, match=mentions("g", "non-empty", "[]")):
        validate.finite_vector([], "g")


def test_square_matrix_refuses_a_non_numeric_matrix():
    with pytest.raises(InputTypeError, match=mentions("A", "real numeric matrix")):
        validate.square_matrix([["a", "b"], ["c", "d"]], "A")
    for bad in ([["1", "0"], ["0", "1"]], [[True, False], [False, True]]):
        with pytest.raises(InputTypeError, match=mentions("A", "real numeric matrix", repr(bad))):
            validate.square_matrix(bad, "A")


def test_number_array_keeps_the_shape_and_lets_nan_and_inf_through():
    x = np.array([[0.5, np.nan], [np.inf, -1.0]])
    assert validate.number_array(x, "t") is x                        # not copied
    assert validate.number_array(3, "t").shape == ()
    out = validate.number_array(np.arange(6, dtype=np.int32).reshape(2, 3), "t")
    assert out.dtype == np.float64 and out.tolist() == [[0, 1, 2], [3, 4, 5]]
    assert validate.number_array(np.float32(0.25), "t").tolist() == 0.25
    assert validate.number_array([1, 2.5], "t").tolist() == [1.0, 2.5]


@pytest.mark.parametrize("bad", ["5", b"5", ["1", "2"], True, [True, False], np.bool_(True), None,
                                 [[1.0], [2.0, 3.0]], [1.0, None], 1j],
                         ids=["str", "bytes", "str-items", "bool", "bools", "numpy-bool", "None",
                              "ragged", "None-item", "complex"])
def test_number_array_refuses_what_is_not_numbers(bad):
    with pytest.raises(InputTypeError, match=mentions("t", "a 1-D array of numbers", repr(bad))):
        validate.number_array(bad, "t", "a 1-D array of numbers")


def test_instance_returns_the_value_or_names_the_argument_and_both_types():
    from helpers import PAPER

    from ptsmc.problem.plant import Plant

    assert validate.instance(PAPER.plant, Plant, "plant") is PAPER.plant
    with pytest.raises(InputTypeError, match=mentions("nominal", "must be a Plant", "got dict")):
        validate.instance({"m1": 1.0}, Plant, "nominal")
    # a subclass is an instance; the class itself is not
    assert validate.instance(True, int, "flag") is True
    with pytest.raises(InputTypeError, match=mentions("arm", "must be a Plant", "got type")):
        validate.instance(Plant, Plant, "arm")
