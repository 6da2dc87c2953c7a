"""The Python API's bad-argument paths: wrong types and shapes name the argument."""

from __future__ import annotations

import io

import pytest
from helpers import PAPER

from ptsmc.errors import InputError, InputTypeError
from ptsmc.simulation.simulate import simulate, simulate_named, write_csv


@pytest.fixture(scope="module")
def short():
    return simulate_named(PAPER, "zero", "nominal", duration=0.01)


def test_input_type_error_is_both_type_and_value_error():
    assert issubclass(InputTypeError, TypeError) and issubclass(InputTypeError, ValueError)
    assert issubclass(InputTypeError, InputError)


@pytest.mark.parametrize("rows, got", [(None, "NoneType"), (5, "int"), ("abc", "str")])
def test_simulate_wrong_rows_type(rows, got):
    with pytest.raises(TypeError, match=f"rows must be a Row or a sequence of Row, got {got}$"):
        simulate(rows)


def test_simulate_wrong_reference_type(short):
    with pytest.raises(TypeError, match="reference must be a Reference, got int$"):
        simulate(short.rows[0], reference=5)


@pytest.mark.parametrize("row, exc, msg", [
    (99, ValueError, r"row must be < 1, got 99$"),
    (-1, ValueError, r"row must be an integer >= 0, got -1$"),
    (1.0, ValueError, r"row must be an integer >= 0, got 1\.0$"),
    (True, ValueError, r"row must be an integer >= 0, got True$"),
], ids=["too-large", "negative-not-wrapped", "float", "bool"])
def test_write_csv_row_index(tmp_path, short, row, exc, msg):
    with pytest.raises(exc, match=msg):
        write_csv(tmp_path / "x.csv", short, row=row)
    assert not (tmp_path / "x.csv").exists()


def test_write_csv_other_arguments(tmp_path, short):
    with pytest.raises(TypeError, match="result must be a SimulationResult, got dict$"):
        write_csv(tmp_path / "x.csv", {"t": []})
    with pytest.raises(TypeError, match="path must be a file name or an open text file, got int"):
        write_csv(3, short)
    buf = io.StringIO()
    write_csv(buf, short)  # an open text file works, e.g. sys.stdout
    assert buf.getvalue().splitlines()[0] == "t,q1,q2,dq1,dq2,qd1,qd2,e1,e2,tau1,tau2"
    assert len(buf.getvalue().splitlines()) == 12
