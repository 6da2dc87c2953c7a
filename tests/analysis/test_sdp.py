"""ptsmc.analysis.lmi.sdp: every solve is bounded in iterations and wall time; a stall is an error."""

from __future__ import annotations

import time

import picos as pc
import pytest
from helpers import mentions

from ptsmc.analysis.lmi import paper as lmi_paper
from ptsmc.analysis.lmi import sdp
from ptsmc.errors import InputError, InputTypeError, SolverError


def _free_x_problem(eps: float) -> pc.Problem:
    """The paper's LMI with X free at a large margin: cvxopt never converges on it (without a
    budget picos lets it run 1e6 iterations: minutes)."""
    captured = {}
    real = sdp.solve

    def grab(problem, solver, **kw):
        captured["p"] = problem
        return {"claimedStatus": "x", "problemStatus": "x", "primalStatus": "x"}, "x"

    lmi_paper.solve = grab
    try:
        lmi_paper.paper_lmi_free_X(eps=eps)
    finally:
        lmi_paper.solve = real
    return captured["p"]


def test_iteration_budget_turns_a_stall_into_a_solver_error():
    prob = _free_x_problem(0.1)
    t0 = time.perf_counter()
    with pytest.raises(SolverError, match=r"cvxopt stopped at the iteration limit \(50\) without "
                                          r"converging .*try a smaller eps"):
        sdp.solve(prob, "cvxopt", max_iterations=50)
    assert time.perf_counter() - t0 < 10


def test_stall_as_status_for_callers_that_retry():
    status, reason = sdp.solve(_free_x_problem(0.1), "cvxopt", max_iterations=20, stall="status")
    assert status["claimedStatus"] == "unknown"
    assert reason.startswith("cvxopt stopped at the iteration limit (20) without converging")


def test_wall_time_budget():
    prob = _free_x_problem(0.1)
    t0 = time.perf_counter()
    with pytest.raises(SolverError, match=r"did not finish within the time limit of 0\.3 s "
                                          r"\(100000 iterations allowed\)"):
        sdp.solve(prob, "cvxopt", max_iterations=100_000, time_limit=0.3)
    assert time.perf_counter() - t0 < 5
    import signal
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)  # timer and handler restored
    assert signal.getsignal(signal.SIGALRM) is signal.SIG_DFL


def test_converging_problem_is_unaffected():
    x = pc.RealVariable("x")
    p = pc.Problem()
    p.add_constraint(x >= 1)
    p.set_objective("min", x)
    assert sdp.solve(p, "cvxopt") == ({"claimedStatus": "optimal", "problemStatus": "feasible",
                                       "primalStatus": "optimal"}, "")
    assert abs(float(x.value) - 1.0) < 1e-6


@pytest.mark.parametrize("kw, msg", [
    ({"max_iterations": 0}, "max_iterations must be an integer in 1..100000, got 0"),
    ({"max_iterations": 2.5}, "max_iterations must be an integer in 1..100000, got 2.5"),
    ({"max_iterations": True}, "max_iterations must be an integer in 1..100000, got True"),
    ({"time_limit": 0}, "time_limit must be > 0, got 0.0"),
    ({"time_limit": float("inf")}, "time_limit must be finite, got inf"),
    ({"stall": "ignore"}, "stall must be 'raise' or 'status', got 'ignore'"),
])
def test_budget_arguments_are_validated(kw, msg):
    with pytest.raises(InputError, match=msg.replace("(", r"\(").replace(")", r"\)")):
        sdp.solve(pc.Problem(), "cvxopt", **kw)


def test_lmi_command_stall_is_one_line_exit_2(capsys, monkeypatch):
    from ptsmc.cli.main import main

    monkeypatch.setattr(sdp, "MAX_ITERATIONS", 60)  # the default (500) stalls the same, slower
    t0 = time.perf_counter()
    assert main(["lmi", "--eps", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert err.startswith("ptsmc: error: paper LMI with X free, eps = 1: cvxopt stopped at the "
                          "iteration limit (60) without converging")
    assert time.perf_counter() - t0 < 30


@pytest.mark.parametrize("args, msg", [
    (["--phi", "0"], "phi must be > 0, got 0.0"),
    (["--c", "0,1"], "c[0] must be > 0, got 0.0"),
    (["--h", "-1,1"], "h[0] must be >= 0, got -1.0"),
    (["--kp", "-1,1"], "kp[0] must be >= 0, got -1.0"),
    (["--eps", "0"], "eps must be > 0, got 0.0"),
    (["--solver", "matlab"], "solver must be one of cvxopt"),
])
def test_lmi_options_are_validated_before_any_solve(monkeypatch, capsys, args, msg):
    from ptsmc.cli.main import main

    def no_solve(*a, **k):
        raise AssertionError("solved before validating")

    monkeypatch.setattr(lmi_paper, "solve", no_solve)
    assert main(["lmi", "--eps", "0.1", *args] if "--eps" not in args else ["lmi", *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("ptsmc: error: ") and msg in err, err


def test_the_solver_is_named_by_a_string():
    with pytest.raises(InputTypeError, match=mentions("solver", "a string", "3")):
        sdp.check_solver(3)
