"""The Python API's bad-argument paths: every error ptsmc raises on purpose is a ptsmc.errors type
(``InputError`` also a ValueError, ``InputTypeError`` also a TypeError) and names the argument."""

from __future__ import annotations

import ast
import io
import re
from pathlib import Path

import pytest
from helpers import PAPER, ROOT_DIR, mentions

from ptsmc.errors import DataError, InputError, InputTypeError, PtsmcError
from ptsmc.simulation.simulate import simulate, simulate_named, write_csv


@pytest.fixture(scope="module")
def short():
    return simulate_named(PAPER, "zero", "nominal", duration=0.01)


def test_input_type_error_is_both_type_and_value_error():
    assert issubclass(InputTypeError, TypeError) and issubclass(InputTypeError, ValueError)
    assert issubclass(InputTypeError, InputError)
    with pytest.raises(TypeError, match=mentions("rows")):  # ``except TypeError`` catches a wrong type ...
        simulate(None)
    with pytest.raises(ValueError, match=mentions("rows")):  # ... and so does ``except ValueError``
        simulate(None)


def test_mentions_needs_every_fact_as_a_whole_word_or_number():
    msg = "row 0: m1 must be > 0, got -2.0 (kg)"
    assert re.match(mentions("m1", "> 0", "-2.0"), msg) and re.match(mentions("got -2.0", "row 0"), msg)
    for missing in ("m2", ">= 0", "-2.5", "1", "2", "0.", "must be > 1", "["):
        assert not re.match(mentions("m1", missing), msg), missing
    assert re.match(mentions("(kg)", "m1"), msg)               # any order, literal text
    assert not re.match(mentions("t"), "x must be finite")     # not the t of "must"
    assert not re.match(mentions("0.5"), "got 0.55") and not re.match(mentions("1"), "got 1.5")
    with pytest.raises(ValueError, match="at least one fact"):
        mentions()


@pytest.mark.parametrize("rows, got", [(None, "NoneType"), (5, "int"), ("abc", "str")])
def test_simulate_wrong_rows_type(rows, got):
    with pytest.raises(InputTypeError, match=mentions("rows", "Row or a sequence of Row", got)):
        simulate(rows)


def test_simulate_wrong_reference_type(short):
    with pytest.raises(InputTypeError, match=mentions("reference", "Reference", "int")):
        simulate(short.rows[0], reference=5)


@pytest.mark.parametrize("row, exc, facts", [
    (99, InputError, ("< 1", "99")),
    (-1, InputError, ("integer >= 0", "-1")),
    (1.0, InputTypeError, ("integer >= 0", "1.0")),
    (True, InputTypeError, ("integer >= 0", "True")),
], ids=["too-large", "negative-not-wrapped", "float", "bool"])
def test_write_csv_row_index(tmp_path, short, row, exc, facts):
    with pytest.raises(exc, match=mentions("row", *facts)):
        write_csv(tmp_path / "x.csv", short, row=row)
    assert not (tmp_path / "x.csv").exists()


def test_write_csv_other_arguments(tmp_path, short):
    with pytest.raises(InputTypeError, match=mentions("result", "SimulationResult", "dict")):
        write_csv(tmp_path / "x.csv", {"t": []})
    with pytest.raises(InputTypeError, match=mentions("path", "a file name or an open text file",
                                                      "int")):
        write_csv(3, short)
    buf = io.StringIO()
    write_csv(buf, short)  # an open text file works, e.g. sys.stdout
    assert buf.getvalue().splitlines()[0] == "t,q1,q2,dq1,dq2,qd1,qd2,e1,e2,tau1,tau2"
    assert len(buf.getvalue().splitlines()) == 12


# ---- the source: no bare built-in exception raised on purpose -----------------------------

#: built-in exceptions a module must not raise itself (a ptsmc.errors subclass says what it is)
BARE = {"ValueError", "TypeError", "RuntimeError", "KeyError", "IndexError", "AssertionError",
        "ArithmeticError", "ZeroDivisionError", "OSError", "LookupError", "Exception"}
#: ``raise AttributeError`` in a module ``__getattr__`` is Python's protocol, not an error of ours;
#: ``check_verdicts`` is an assertion (the notebooks' Checks cells call it), so it raises one
PROTOCOL = {("ptsmc/__init__.py", "AttributeError"), ("ptsmc/audit/ledger.py", "AssertionError")}


def _bare_raises(path: Path) -> list[str]:
    rel = path.relative_to(ROOT_DIR).as_posix()
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Raise) and node.exc is not None:
            exc = node.exc.func if isinstance(node.exc, ast.Call) else node.exc
            name = exc.id if isinstance(exc, ast.Name) else None
            if name in BARE | {"AttributeError"} and (rel, name) not in PROTOCOL:
                out.append(f"{rel}:{node.lineno}: raise {name}")
    return out


def test_no_module_raises_a_bare_builtin_error():
    files = sorted((ROOT_DIR / "ptsmc").rglob("*.py"))
    assert len(files) > 40
    found = [line for p in files for line in _bare_raises(p)]
    assert found == [], "raise a ptsmc.errors type instead:\n" + "\n".join(found)


# ---- each public edge the hostile probes hit ----------------------------------------------


def _row():
    from ptsmc.simulation.rows import Row

    return Row(PAPER.plant, PAPER.controller("proposed"), PAPER.scenario("nominal"))


def _cases():
    from ptsmc.analysis.robustness.montecarlo import MonteCarloResult, monte_carlo
    from ptsmc.analysis.theorem1 import reaching_time
    from ptsmc.problem.dataset import load_dataset, read_toml
    from ptsmc.problem.plant import Plant
    from ptsmc.simulation.interop import plant_system
    from ptsmc.simulation.rows import Row, make_rows

    ctrl, sc = PAPER.controller("proposed"), PAPER.scenario("nominal")
    return [
        ("Row-plant-None", lambda: Row(None, ctrl, sc), InputTypeError, "plant must be a Plant"),
        ("Row-stream", lambda: Row(PAPER.plant, ctrl, sc, noise_stream="1"), InputTypeError,
         "noise_stream must be an integer"),
        ("make_rows-names", lambda: make_rows(["proposed"], [sc], PAPER.plant), InputTypeError,
         r"controllers\[0\] must be a Controller, got str 'proposed'"),
        ("make_rows-scenario-names", lambda: make_rows([ctrl], ["nominal"], PAPER.plant),
         InputTypeError, r"scenarios\[0\] must be a Scenario, got str 'nominal'"),
        ("make_rows-None", lambda: make_rows([ctrl], [sc], None), InputTypeError,
         "nominal must be a Plant, got NoneType"),
        ("make_rows-str", lambda: make_rows("proposed", [sc], PAPER.plant), InputTypeError,
         "controllers must be a sequence"),
        ("make_rows-empty", lambda: make_rows([], [sc], PAPER.plant), InputError,
         "controllers must hold at least one Controller"),
        ("simulate-on_failure", lambda: simulate(_row(), on_failure="bogus"), InputError,
         "on_failure"),
        ("simulate-dt-str", lambda: simulate(_row(), dt="0.001"), InputTypeError, "dt must be a "
                                                                                 "number"),
        ("simulate-duration-bool", lambda: simulate(_row(), duration=True), InputTypeError,
         "duration must be a number, got True"),
        ("write_csv-NUL", lambda: write_csv("a\0b.csv", simulate_named(PAPER, "zero", "nominal",
                                                                       duration=0.01)),
         InputError, "path 'a\\\\x00b.csv' contains a NUL byte"),
        ("load_dataset-int", lambda: load_dataset(123), InputTypeError, "folder must be a file or "
                                                                        "folder name"),
        ("read_toml-None", lambda: read_toml(None), InputTypeError, "path must be a file"),
        ("Plant-str", lambda: Plant("10", 1, 1, 1, 0.1, 0.1, 0.1, 0.1, gravity=0.0),
         InputTypeError, "m1 must be a number, got the string '10'"),
        ("monte_carlo-bogus", lambda: monte_carlo(2, controllers=["bogus"], data=PAPER),
         InputError, "unknown controller"),
        ("monte_carlo-data-None", lambda: monte_carlo(2, data=None), InputTypeError,
         "data must be a Dataset"),
        ("monte_carlo-spread", lambda: monte_carlo(2, spread=1.5, data=PAPER), InputError,
         r"spread must be in \[0, 1\), got 1.5"),
        ("monte_carlo-progress", lambda: monte_carlo(2, data=PAPER, progress="yes"),
         InputTypeError, "progress must be True, False or None"),
        ("concat-str", lambda: MonteCarloResult.concat("ab"), InputTypeError,
         "parts must be a sequence of MonteCarloResult"),
        ("concat-empty", lambda: MonteCarloResult.concat([]), InputError,
         "parts must contain at least one"),
        ("interop-plant", lambda: plant_system("arm"), InputTypeError, "plant must be a Plant"),
        ("reaching_time-phi", lambda: reaching_time([0.0], [[0.0, 0.0]], "x"), InputTypeError,
         "phi must be a number"),
        ("simulate_named-q0", lambda: simulate_named(PAPER, "zero", "nominal", q0=(40, 0)),
         DataError, r"q0\[0\] = 40 rad is outside the plausible range"),
    ]


@pytest.mark.parametrize("case", _cases(), ids=lambda c: c[0])
def test_each_public_edge_raises_a_ptsmc_error_naming_the_argument(case):
    _, call, exc, match = case
    with pytest.raises(exc, match=match) as info:
        call()
    assert isinstance(info.value, PtsmcError)
    # the built-in family stays catchable: InputError is a ValueError, InputTypeError a TypeError
    assert isinstance(info.value, ValueError)
    if exc is InputTypeError:
        assert isinstance(info.value, TypeError)
