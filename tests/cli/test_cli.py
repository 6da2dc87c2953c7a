"""ptsmc.cli: ``python -m ptsmc simulate|reproduce`` and its one-line errors (exit status 2)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from helpers import PAPER, data_file_with, plant_with

from ptsmc.cli.args import UsageError, parse_pair
from ptsmc.cli.main import main
from ptsmc.problem.dataset import packaged_data_folder
from ptsmc.simulation.rows import Row
from ptsmc.simulation.simulate import simulate, simulate_named

COLUMNS = "t,q1,q2,dq1,dq2,qd1,qd2,e1,e2,tau1,tau2"


def run_module(*args, cwd):
    return subprocess.run([sys.executable, "-m", "ptsmc", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=120)


def assert_one_line_error(err: str, *fragments: str):
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("ptsmc: error: "), err
    assert "Traceback" not in err
    for f in fragments:
        assert f in lines[0], (f, lines[0])


# ---- through a real subprocess ----------------------------------------------------------


def test_simulate_subprocess_writes_the_csv(tmp_path):
    out = tmp_path / "run.csv"
    p = run_module("simulate", "--controller", "proposed", "--scenario", "disturbance",
                   "--duration", "0.5", "--q0", "0.25,0.45", "--csv", str(out), cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == f"wrote {out}"
    with out.open() as fh:
        assert fh.readline().strip() == COLUMNS
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert data.shape == (501, 11)
    np.testing.assert_allclose(data[0, :5], [0.0, 0.25, 0.45, 0.0, 0.0])
    np.testing.assert_allclose(data[-1, 0], 0.5)
    # qd and e columns are eq. (67) and qd - q
    t = data[:, 0]
    np.testing.assert_allclose(data[:, 5], 0.3 + 0.1 * np.sin(t), atol=1e-9)
    np.testing.assert_allclose(data[:, 7], data[:, 5] - data[:, 1], atol=1e-9)
    # the same numbers as the library call (CSV keeps 10 significant digits)
    res = simulate_named(PAPER, "proposed", "disturbance", duration=0.5, q0=(0.25, 0.45))
    np.testing.assert_allclose(data[:, 9:], res.tau[0], rtol=1e-8, atol=1e-9)


@pytest.mark.parametrize("args, fragments", [
    (["simulate", "--controller", "lqr", "--scenario", "nominal", "--csv", "x.csv"],
     ["--controller", "invalid choice", "'lqr'"]),
    (["simulate", "--controller", "ctc", "--scenario", "nominal", "--dt", "0.01abc", "--csv", "x.csv"],
     ["argument --dt: '0.01abc' is not a plain decimal number"]),
    (["simulate", "--controller", "ctc", "--scenario", "nominal", "--duration", "1_0", "--csv",
      "x.csv"], ["argument --duration: '1_0' is not a plain decimal number"]),
    (["simulate", "--controller", "ctc", "--controller", "proposed", "--scenario", "nominal",
      "--csv", "x.csv"], ["argument --controller: given more than once"]),
], ids=["unknown-controller", "malformed-dt", "underscore-duration", "repeated-controller"])
def test_subprocess_errors_are_one_line_exit_2(tmp_path, args, fragments):
    p = run_module(*args, cwd=tmp_path)
    assert p.returncode == 2
    assert p.stdout == ""
    assert_one_line_error(p.stderr, *fragments)
    assert not (tmp_path / "x.csv").exists()


# ---- in-process ------------------------------------------------------------------------


def test_simulate_in_process(tmp_path, capsys):
    out = tmp_path / "z.csv"
    assert main(["simulate", "--controller", "zero", "--scenario", "nominal", "--duration", "0.2",
                 "--dq0", "1,0", "--dt", "5e-4", "--csv", str(out)]) == 0
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert data.shape == (401, 11)
    assert np.all(data[:, 9:] == 0)                 # zero controller: no torque
    assert data[-1, 1] > 0.3                         # the free arm moved on its initial speed
    assert capsys.readouterr().out.startswith("wrote ")


BASE = ["simulate", "--controller", "proposed", "--scenario", "nominal"]


def test_unknown_scenario_one_line_exit_2(tmp_path, capsys):
    assert main(["simulate", "--controller", "proposed", "--scenario", "storm", "--csv",
                 str(tmp_path / "x.csv")]) == 2
    assert_one_line_error(capsys.readouterr().err,
                          "unknown scenario 'storm'; choose one of nominal, uncertainty")


@pytest.mark.parametrize("extra, fragments", [
    (["--q0", "0.1"], ["--q0 must be two plain decimal numbers separated by a comma, got '0.1'"]),
    (["--q0", "a,b"], ["--q0 must be two plain decimal numbers"]),
    (["--dq0", "1,nan"], ["--dq0 must be finite"]),
    (["--duration", "x"], ["argument --duration: 'x' is not a plain decimal number"]),
    (["--duration", "-1"], ["duration must be > 0, got -1.0"]),
    (["--duration", "inf"], ["duration must be finite"]),
    (["--dt", "0"], ["dt must be > 0, got 0.0"]),
    (["--dt", "-0.001"], ["dt must be > 0"]),
    (["--dt", "0.002"], ["dt = 0.002 s is above the RK4 stability limit 0.00178 s"]),
    (["--dt", "0.0003"], ["must be a whole number of steps"]),
    (["--seed", "1.5"], ["argument --seed: '1.5' is not a whole number"]),
    (["--seed", "-3"], ["seed must be an integer >= 0, got -3"]),
    (["--frobnicate"], ["unrecognized arguments: --frobnicate"]),
    (["--duration", "1e9"], ["--duration / --dt = 1e+09 / 0.001 = 1e+12 RK4 steps; at most "
                             "10,000,000 allowed"]),
    (["--dt", "1e-300"], ["--duration / --dt = 5 / 1e-300"]),
    (["--dt", "5e-324"], ["= inf RK4 steps"]),
    (["--dt", "nan"], ["dt must be finite, got nan"]),
    (["--q0", "-0.1,nan"], ["--q0 must be finite, got '-0.1,nan'"]),
], ids=lambda x: str(x[0]) if isinstance(x, list) else None)
def test_bad_input_one_line_exit_2(tmp_path, capsys, extra, fragments):
    args = BASE + ["--csv", str(tmp_path / "x.csv")] + extra
    assert main(args) == 2
    cap = capsys.readouterr()
    assert cap.out == ""
    assert_one_line_error(cap.err, *fragments)
    assert not (tmp_path / "x.csv").exists()


def test_missing_arguments_exit_2(capsys):
    assert main([]) == 2
    assert_one_line_error(capsys.readouterr().err, "required")
    assert main(["simulate", "--controller", "ctc"]) == 2
    assert_one_line_error(capsys.readouterr().err, "required", "--scenario", "--csv")


@pytest.mark.parametrize("name, text, fragments", [
    ("gains.toml", "[proposed\nkp = 5\n", ["gains.toml: invalid TOML"]),
    ("gains.toml", "[proposed]\nkq = 5.0\n", ["gains.toml [proposed]", "unknown key(s) kq"]),
    ("scenarios.toml", data_file_with("scenarios.toml", "nominal", "mass_scale", "-1.0"),
     ["scenarios.toml [nominal]: mass_scale must be > 0"]),
    ("scenarios.toml", data_file_with("scenarios.toml", "reference", "w", None),
     ["scenarios.toml [reference]: missing key(s) w"]),
    ("scenarios.toml", "defaults = 3\n", ["scenarios.toml: missing table [reference]"]),
    ("gains.toml", "proposed = 3\n", ["gains.toml [proposed] must be a table, got int 3"]),
    ("plant.toml", "plant = 3\n", ["plant.toml [plant] must be a table, got int 3"]),
    ("plant.toml", data_file_with("plant.toml", "plant", "m1", "-1.0"),
     ["plant.toml [plant]: m1 must be > 0, got -1.0"]),
    ("plant.toml", data_file_with("plant.toml", "plant", "m2", None),
     ["plant.toml [plant]: missing key(s) m2"]),
    ("gains.toml", data_file_with("gains.toml", "ctc", "kv", None),
     ["gains.toml [ctc]: missing key(s) kv"]),
    ("plant.toml", "\udcff", ["plant.toml: invalid TOML (not UTF-8"]),
], ids=["gains-malformed", "gains-unknown-key", "scenario-value", "scenario-missing",
        "scenario-defaults", "gains-not-table", "plant-not-table", "plant-value", "plant-missing-key",
        "gains-missing-key", "plant-bytes"])
def test_bad_toml_in_data_one_line_exit_2(tmp_path, monkeypatch, capsys, name, text, fragments):
    data = tmp_path / "data"
    data.mkdir()
    for f in ("plant.toml", "gains.toml", "scenarios.toml", "thresholds.toml"):
        (data / f).write_text((packaged_data_folder() / f).read_text())
    (data / name).write_text(text, errors="surrogateescape")
    assert main(BASE + ["--data", str(data), "--csv", str(tmp_path / "x.csv")]) == 2
    assert_one_line_error(capsys.readouterr().err, *fragments)


def test_unwritable_output_exit_2(tmp_path, capsys):
    (tmp_path / "file").write_text("")
    assert main(BASE + ["--duration", "0.01", "--csv", str(tmp_path / "file" / "x.csv")]) == 2
    assert_one_line_error(capsys.readouterr().err)


def test_parse_pair():
    assert parse_pair("1,-2.5e-1", "--x") == (1.0, -0.25)
    with pytest.raises(UsageError, match="--x must be two plain decimal numbers separated by a "
                                         "comma, got '1,2,3'"):
        parse_pair("1,2,3", "--x")
    for text in ("1_0,2", " 1,2", "1,2 ", "0x1,2", "\u0661,2", "1,,2"):
        with pytest.raises(UsageError, match=f"--x must be two plain decimal numbers .*got {text!r}"):
            parse_pair(text, "--x")
    assert parse_pair("+1.,-.5e+1", "--x") == (1.0, -5.0)
    with pytest.raises(UsageError, match="--x must be finite, got 'inf,0'"):
        parse_pair("inf,0", "--x")


def test_simulate_uses_the_data_folder_plant_toml(tmp_path):
    """simulate --data DIR reads DIR/plant.toml."""
    data = tmp_path / "data"
    data.mkdir()
    for f in ("gains.toml", "scenarios.toml", "thresholds.toml"):
        (data / f).write_text((packaged_data_folder() / f).read_text())
    (data / "plant.toml").write_text(data_file_with("plant.toml", "plant", "m1", "20.0"))
    out = tmp_path / "z.csv"
    assert main(["simulate", "--controller", "zero", "--scenario", "nominal", "--duration", "0.2",
                 "--dq0", "1,0", "--csv", str(out), "--data", str(data)]) == 0
    data_q = np.loadtxt(out, delimiter=",", skiprows=1)[:, 1:3]
    sc = PAPER.scenarios["nominal"]
    want = simulate([Row(plant_with(m1=20.0), PAPER.controllers["zero"], sc)], duration=0.2,
                    dq0=(1.0, 0.0)).q[0]
    np.testing.assert_allclose(data_q, want, rtol=1e-8, atol=1e-9)


def test_negative_pair_values_are_values(tmp_path, capsys):
    out = tmp_path / "n.csv"
    assert main(BASE + ["--duration", "0.01", "--q0", "-0.1,-0.2", "--csv", str(out)]) == 0
    np.testing.assert_allclose(np.loadtxt(out, delimiter=",", skiprows=1)[0, 1:3], [-0.1, -0.2])
    assert main(BASE + ["--dt", "-1e-3", "--csv", str(out)]) == 2
    assert_one_line_error(capsys.readouterr().err, "dt must be > 0, got -0.001")


@pytest.mark.parametrize("make, fragment", [
    (lambda d: ["simulate", "--controller", "ctc", "--scenario", "nominal", "--csv", str(d)],
     "--csv {d!r} is a folder; give a file name"),
    (lambda d: ["simulate", "--controller", "ctc", "--scenario", "nominal", "--csv", ""],
     "--csv must name a file, got ''"),
    (lambda d: ["simulate", "--controller", "ctc", "--scenario", "nominal", "--csv",
                str(d / "f" / "x.csv")], "--csv {f!r}: {fp!r} is a file, not a folder"),
    (lambda d: ["reproduce", "--out", str(d / "f")], "--out {fp!r} exists and is not a folder"),
], ids=["csv-folder", "csv-empty", "csv-under-file", "out-file"])
def test_output_paths_are_checked_before_running(tmp_path, capsys, make, fragment):
    (tmp_path / "f").write_text("")
    assert main(make(tmp_path)) == 2
    cap = capsys.readouterr()
    assert cap.out == ""        # nothing simulated first
    d, fp = str(tmp_path), str(tmp_path / "f")
    assert_one_line_error(cap.err, fragment.format(d=d, fp=fp, f=str(tmp_path / "f" / "x.csv")))


def test_closed_stdout_is_quiet(tmp_path):
    """A reader that leaves (``| head``) gives no error message and status 141."""
    proc = subprocess.Popen([sys.executable, "-m", "ptsmc", "simulate", "--controller", "zero",
                             "--scenario", "nominal", "--duration", "0.01", "--csv",
                             str(tmp_path / "x.csv")], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, cwd=tmp_path)
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 141, err
    assert err == ""


def test_a_solver_error_is_one_line_exit_2(monkeypatch, capsys):
    """Every PtsmcError (here SolverError, a RuntimeError) is one line and status 2."""
    from ptsmc.audit import lmi_report
    from ptsmc.errors import SolverError

    def stall(*args, **kwargs):
        raise SolverError("cvxopt stalled after 500 iterations on the paper LMI")

    monkeypatch.setattr(lmi_report, "lmi_summary", stall)
    assert main(["lmi"]) == 2
    assert_one_line_error(capsys.readouterr().err, "cvxopt stalled after 500 iterations")


# ---- every scenario of the data folder, the digital one included ------------------------------


def _data_with_extra_scenario(folder):
    """A copy of the packaged data with one scenario more, ``[gusty]``, at the end."""
    src = packaged_data_folder()
    for name in ("plant.toml", "gains.toml", "thresholds.toml"):
        (folder / name).write_text((src / name).read_text())
    (folder / "scenarios.toml").write_text(
        (src / "scenarios.toml").read_text()
        + '\n[gusty]\ndescription = "extra"\nmass_scale = 1.0\nlength_scale = 1.0\n'
          'noise_amplitude = 0.0\ndisturbance_amplitude = 2.0\ndisturbance_frequency = 7.0\n')
    return folder


def test_simulate_subprocess_runs_the_digital_scenario(tmp_path):
    out = tmp_path / "digital.csv"
    p = run_module("simulate", "--controller", "proposed", "--scenario", "digital",
                   "--duration", "0.02", "--dt", "2.5e-4", "--csv", str(out), cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert data.shape == (81, 11)
    tau = data[:, 9:]
    assert np.all(tau[:4] == 0.0)                               # one-sample delay: 0 N m first
    assert np.all(np.abs(tau) <= [13.0, 11.0])                   # the torque limits of [digital]
    assert np.all(tau[4:8] == tau[4])                            # ZOH: held over 4 RK4 substeps
    res = simulate_named(PAPER, "proposed", "digital", duration=0.02, dt=2.5e-4)
    np.testing.assert_allclose(tau, res.tau[0], rtol=1e-8, atol=1e-9)


def test_montecarlo_subprocess_runs_the_digital_scenario(tmp_path):
    out = tmp_path / "mc.csv"
    p = run_module("montecarlo", "--samples", "2", "--seed", "3", "--controllers", "proposed",
                   "--scenario", "digital", "--quiet", "--csv", str(out), cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    lines = out.read_text().splitlines()
    assert len(lines) == 1 + 2
    assert all(line.split(",")[1:3] == ["proposed", "digital"] for line in lines[1:])
    head = lines[0].split(",")
    peak = [float(lines[1].split(",")[head.index(f"peak_tau_{j}")]) for j in (1, 2)]
    assert peak[0] <= 13.0 and peak[1] <= 11.0                   # the torque limits act


@pytest.mark.parametrize("command", [
    ["simulate", "--controller", "proposed", "--duration", "0.01"],
    ["montecarlo", "--samples", "2", "--seed", "0", "--quiet"],
], ids=["simulate", "montecarlo"])
def test_unknown_scenario_lists_every_valid_name_subprocess(tmp_path, command):
    out = tmp_path / "x.csv"
    p = run_module(*command, "--scenario", "storm", "--csv", str(out), cwd=tmp_path)
    assert p.returncode == 2 and p.stdout == ""
    assert_one_line_error(p.stderr, "unknown scenario 'storm'; choose one of nominal, "
                                    "uncertainty, noise, disturbance, digital")
    assert not out.exists()


@pytest.mark.parametrize("command", [
    ["simulate", "--controller", "ctc", "--duration", "0.01"],
    ["montecarlo", "--samples", "1", "--seed", "0", "--controllers", "ctc", "--quiet"],
], ids=["simulate", "montecarlo"])
def test_scenario_option_takes_the_data_folders_scenarios(tmp_path, capsys, command):
    data = _data_with_extra_scenario(tmp_path)
    out = tmp_path / "x.csv"
    assert main([*command, "--scenario", "gusty", "--data", str(data), "--csv", str(out)]) == 0
    assert out.is_file()
    capsys.readouterr()
    assert main([*command, "--scenario", "storm", "--data", str(data), "--csv", str(out)]) == 2
    assert_one_line_error(capsys.readouterr().err,
                          "choose one of nominal, uncertainty, noise, disturbance, digital, gusty")
    # the packaged data has no [gusty]
    assert main([*command, "--scenario", "gusty", "--csv", str(tmp_path / "y.csv")]) == 2
    assert_one_line_error(capsys.readouterr().err, "unknown scenario 'gusty'")


# ---- numbers are plain decimals, each option is given once -----------------------------------

SIM_SHORT = ["simulate", "--controller", "zero", "--scenario", "nominal", "--duration", "0.01"]
MC_SHORT = ["montecarlo", "--samples", "1", "--seed", "0", "--controllers", "zero", "--quiet"]


@pytest.mark.parametrize("command, option, text", [
    (SIM_SHORT, "--dt", "1_0e-4"),                # float() reads 1_0e-4 as 1e-3
    (SIM_SHORT, "--dt", " 0.001"),                # float() strips blanks
    (SIM_SHORT, "--dt", "0.001\n"),
    (SIM_SHORT, "--dt", "\u0661e-3"),              # float() reads Arabic-Indic digits
    (SIM_SHORT, "--seed", "1_0"),                 # int() reads 1_0 as 10
    (SIM_SHORT, "--seed", "1e3"),
    (SIM_SHORT, "--seed", "\u0663"),
    (MC_SHORT, "--samples", "1_000"),
    (MC_SHORT, "--spread", "0.1_0"),
    (MC_SHORT, "--chunk", " 5"),
    (MC_SHORT, "--workers", "0x1"),
    (["lmi"], "--eps", "1_0e-7"),
    (["lmi"], "--phi", "0.0_5"),
], ids=lambda v: repr(v) if isinstance(v, str) else None)
def test_numbers_are_plain_decimals(tmp_path, capsys, command, option, text):
    args = [*command, option, text] + ([] if command == ["lmi"] else
                                       ["--csv", str(tmp_path / "x.csv")])
    assert main(args) == 2
    cap = capsys.readouterr()
    assert cap.out == ""
    kind = "whole number" if option in ("--seed", "--samples", "--chunk", "--workers") \
        else "plain decimal number"
    assert_one_line_error(cap.err, f"argument {option}: {text!r} is not a {kind}")
    assert not (tmp_path / "x.csv").exists()


def test_plain_decimals_in_every_form_are_read(tmp_path):
    out = tmp_path / "x.csv"
    assert main(["simulate", "--controller", "zero", "--scenario", "nominal", "--duration",
                 "1E-2", "--dt", ".5e-3", "--seed", "+0", "--q0", "+0.25,-.5", "--dq0", "1.,0",
                 "--csv", str(out)]) == 0
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert data.shape == (21, 11)                         # 0.01 s at 0.5 ms, both ends
    np.testing.assert_allclose(data[0, 1:5], [0.25, -0.5, 1.0, 0.0])


@pytest.mark.parametrize("args, option", [
    (["simulate", "--controller", "ctc", "--controller", "proposed", "--scenario", "nominal"],
     "--controller"),
    (["simulate", "--controller", "ctc", "--scenario", "nominal", "--scenario", "noise"],
     "--scenario"),
    (["simulate", "--controller", "ctc", "--scenario", "nominal", "--dt", "1e-3", "--dt",
      "5e-4"], "--dt"),
    (["simulate", "--controller", "ctc", "--scenario", "nominal", "--csv", "a.csv"], "--csv"),
    (["montecarlo", "--samples", "1", "--samples", "2", "--seed", "0"], "--samples"),
    (["montecarlo", "--samples", "1", "--seed", "0", "--quiet", "--quiet"], "--quiet"),
    (["reproduce", "--no-figures", "--no-figures", "--out", "o"], "--no-figures"),
    (["lmi", "--json", "--json"], "--json"),
    (["lmi", "--data", "a", "--data", "b"], "--data"),
], ids=lambda v: v if isinstance(v, str) else None)
def test_an_option_given_twice_is_refused(tmp_path, capsys, monkeypatch, args, option):
    monkeypatch.chdir(tmp_path)
    full = args + (["--csv", "x.csv"] if args[0] in ("simulate", "montecarlo") else [])
    assert main(full) == 2
    cap = capsys.readouterr()
    assert cap.out == ""
    assert_one_line_error(cap.err, f"argument {option}: given more than once")
    assert sorted(p.name for p in tmp_path.iterdir()) == []       # nothing run, nothing written


def test_the_record_of_options_given_is_not_part_of_the_arguments():
    from ptsmc.cli.main import build_parser

    ns = build_parser().parse_args(["simulate", "--controller", "ctc", "--scenario", "nominal",
                                    "--csv", "-"])
    assert not any(k.startswith("_") for k in vars(ns))


_IMPORTS = """
import sys
from ptsmc.cli.main import main
try:
    status = main({argv!r})
except SystemExit as exc:
    status = exc.code
heavy = sorted(m for m in ("numpy", "numba", "scipy", "matplotlib", "ptsmc_course")
               if m in sys.modules)
print(status, ",".join(heavy) or "-")
"""


@pytest.mark.parametrize("argv, status, loaded", [
    (["--help"], 0, "ptsmc_course"),  # the plugins' commands are listed: their entry points read
    (["simulate", "--controller", "bogus", "--scenario", "nominal", "--csv", "x.csv"], 2, "-"),
    (["montecarlo", "--samples", "10"], 2, "-"),
    (["lmi", "--eps", "1_0"], 2, "-"),
    (["reproduce", "--bogus"], 2, "-"),
    (["book"], 2, "ptsmc_course"),  # a plugin's command: its parser comes from the course
])
def test_parsing_imports_no_numerical_library(argv, status, loaded):
    """Building the parser and refusing arguments import neither numpy nor numba (nor the course
    unless its command or the full help is asked for)."""
    out = subprocess.run([sys.executable, "-c", _IMPORTS.format(argv=argv)], capture_output=True,
                         text=True, check=True).stdout.splitlines()[-1]
    assert out.split() == [str(status), loaded]


@pytest.mark.parametrize("command, option, name", [
    ("simulate", "--dt", "DEFAULT_DT"), ("montecarlo", "--chunk", "DEFAULT_CHUNK"),
    ("montecarlo", "--connect-timeout", "CONNECT_TIMEOUT"),
])
def test_help_shows_the_librarys_defaults(capsys, command, option, name):
    from ptsmc.analysis.robustness import distributed, montecarlo
    from ptsmc.simulation import steps

    value = {"DEFAULT_DT": steps.DEFAULT_DT, "DEFAULT_CHUNK": montecarlo.DEFAULT_CHUNK,
             "CONNECT_TIMEOUT": distributed.CONNECT_TIMEOUT}[name]
    with pytest.raises(SystemExit):
        main([command, "--help"])
    text = " ".join(capsys.readouterr().out.split())
    part = text[text.rindex(option + " "):]  # the option's help, after the usage line
    assert f"default {value:g}" in part[:200] and "{" + name not in text
