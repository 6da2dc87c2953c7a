"""``python -m ptsmc design`` end to end: the written data folder runs at once, and a reviewer's own
numpy / python-control code confirms every stated condition from the written gains.toml alone.

The slow checks of the design live here (one design with the LMI's line search, the comparison
runs, ``simulate``, ``montecarlo`` and ``reproduce --data`` on the written folder); the cheap ones
are in tests/analysis/test_design.py.
"""

from __future__ import annotations

import contextlib
import io
import itertools
import json
import math
import shutil
import tomllib
from pathlib import Path

import control as ct
import numpy as np
import pytest
from helpers import PAPER

from ptsmc.cli.main import main
from ptsmc.problem.dataset import DATA_FILES, load_dataset, packaged_data_folder

RATE, DELAY = 1000, 1


def _run(*argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(list(argv))
    return status, out.getvalue(), err.getvalue()


def _one_line_error(status, err, *words):
    lines = err.strip().splitlines()
    assert status == 2 and len(lines) == 1 and lines[0].startswith("ptsmc: error: "), err
    assert "Traceback" not in err
    for w in words:
        assert w in lines[0], (w, lines[0])


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """One design as an engineer runs it: packaged data, 1 kHz, one-sample delay, --json."""
    folder = tmp_path_factory.mktemp("designed") / "arm"
    status, out, err = _run("design", "--rate", str(RATE), "--delay", str(DELAY), "--out",
                            str(folder / "gains.toml"), "--json")
    assert status == 0, err
    return folder, json.loads(out)


# ---- what was written ------------------------------------------------------------------------


def test_the_folder_is_a_data_folder_with_the_packaged_files_beside_the_gains(written):
    folder, report = written
    assert sorted(p.name for p in folder.iterdir()) == sorted(DATA_FILES)
    for name in DATA_FILES:
        if name != "gains.toml":
            assert (folder / name).read_bytes() == (packaged_data_folder() / name).read_bytes()
    assert sorted(report["wrote"]) == sorted(str(folder / n) for n in DATA_FILES)


def test_the_gains_file_holds_the_design_and_the_other_laws_unchanged(written):
    folder, report = written
    new = tomllib.loads((folder / "gains.toml").read_text())
    old = tomllib.loads((packaged_data_folder() / "gains.toml").read_text())
    g = report["design"]["gains"]
    assert new["proposed"] == {**{k: g[k] for k in ("kp", "h", "c", "phi")},
                               "reason": new["proposed"]["reason"]}
    assert {k: v for k, v in new.items() if k != "proposed"} == \
        {k: v for k, v in old.items() if k != "proposed"}
    text = (folder / "gains.toml").read_text()
    for key, by in report["design"]["set_by"].items():
        assert f"# {key} [" in text and f"set by {by}:" in text
    assert load_dataset(folder).controller("proposed").h == tuple(g["h"])


def test_the_report_states_each_condition_with_its_margin(written):
    _, report = written
    d = report["design"]
    assert [c["name"] for c in d["conditions"]] == ["reaching", "torque", "sampled", "step"]
    assert all(c["holds"] for c in d["conditions"])
    assert not d["conditions"][1]["asked"]              # no torque limit stated
    assert d["set_by"] == {"c": "criterion", "kp": "lmi", "h": "reaching", "phi": "sampled"}
    assert "kept at the data folder's 5" in d["reasons"]["kp"]
    paper = {c["name"]: c for c in report["paper"]["conditions"]}
    assert not paper["reaching"]["holds"] and not paper["sampled"]["holds"]
    assert list(report["runs"]) == ["nominal", "uncertainty", "noise", "disturbance", "digital",
                                    "hardware"]
    for name, runs in report["runs"].items():
        assert set(runs) == {"dt", "paper", "design"}
        assert runs["dt"] == (2.5e-4 if name in ("digital", "hardware") else 1e-3)
        assert not runs["paper"]["failed"] and not runs["design"]["failed"]


def test_the_boundary_layer_certificate_is_below_the_ceiling_computed_here(written):
    """gamma <= 1 / max_w ||(jw I - A(M))^-1 B|| at the box's vertices (python-control)."""
    _, report = written
    g = report["design"]["gains"]
    kt = np.asarray(g["kp"]) + np.asarray(g["h"]) * np.asarray(g["c"]) / g["phi"]
    kd = np.asarray(g["h"]) / g["phi"]
    w = np.geomspace(1e-2, 1e5, 3000)
    for cert, arm in zip(report["design"]["certificates"], _arms(), strict=True):
        peak = 0.0
        for M in _box_points(arm, 2):
            Mi = np.linalg.inv(M)
            A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Mi @ np.diag(kt), -Mi @ np.diag(kd)]])
            sys_ = ct.ss(A, np.vstack([np.zeros((2, 2)), np.eye(2)]), np.eye(4), 0)
            fr = np.asarray(sys_.frequency_response(w).frdata)   # (4, 2, W)
            peak = max(peak, max(np.linalg.norm(fr[:, :, k], 2) for k in range(w.size)))
        assert 0 < cert["gamma"] <= 1.0 / peak * (1 + 1e-3)


# ---- a reviewer's own check, from the written file alone --------------------------------------


def _arms():
    """The arms the packaged scenarios cover: nominal (with the 5 N m disturbance), +10 %."""
    p = PAPER.plant
    return [{"m1": p.m1, "m2": p.m2, "L1": p.L1, "L2": p.L2, "v": (p.v1, p.v2),
             "p": (p.p1, p.p2), "d": 5.0},
            {"m1": 1.1 * p.m1, "m2": 1.1 * p.m2, "L1": 1.1 * p.L1, "L2": 1.1 * p.L2,
             "v": (p.v1, p.v2), "p": (p.p1, p.p2), "d": 0.0}]


def _M(a, q2):
    c = np.cos(q2)
    m11 = (a["m1"] + a["m2"]) * a["L1"] ** 2 + a["m2"] * a["L2"] ** 2 + 2 * a["m2"] * a["L1"] * a["L2"] * c
    m12 = a["m2"] * a["L2"] ** 2 + a["m2"] * a["L1"] * a["L2"] * c
    m22 = a["m2"] * a["L2"] ** 2 + 0 * c
    return np.moveaxis(np.array([[m11, m12], [m12, m22]]), (0, 1), (-2, -1))


def _box_points(a, n):
    lo = np.minimum(_M(a, 0.0), _M(a, math.pi))
    hi = np.maximum(_M(a, 0.0), _M(a, math.pi))
    axes = [np.unique(np.linspace(lo[i, j], hi[i, j], n)) for i, j in ((0, 0), (0, 1), (1, 1))]
    return [np.array([[x, y], [y, z]]) for x, y, z in itertools.product(*axes)]


def _gains(folder):
    g = tomllib.loads((folder / "gains.toml").read_text())["proposed"]
    return (np.array(g["kp"]), np.array(g["h"]), np.array(g["c"]), float(g["phi"]))


def test_reviewer_reaching_check_on_random_states_of_the_error_box(written):
    """s_i s_i' <= -eta_i |s_i| outside the layer, every sign of s_j, every |e| <= e_max, |e'| <=
    de_max, |d| <= d_max: W_ii h_i - |W_ij| h_j >= eta_i + c_i de_max + |qd_i''| + |[W (n + f)]_i|
    + sum_k |W_ik| (kp_k e_max + d_k), at 4000 random states and the box's corners."""
    folder, _ = written
    kp, h, c, _ = _gains(folder)
    e_max, de_max = 0.05, 0.5                  # thresholds.toml [error_box], the default box
    r = PAPER.reference
    eta = (de_max + c * e_max) / 1.0           # design.toml reach_time = 1 s
    rng = np.random.default_rng(3)
    for a in _arms():
        lo2, hi2 = r.o2 - r.a2 - e_max, r.o2 + r.a2 + e_max
        vmax = np.array([r.a1 * r.w, r.a2 * r.w]) + de_max
        q2 = np.r_[rng.uniform(lo2, hi2, 4000), np.repeat([lo2, hi2], 4)]
        w = np.r_[rng.uniform(-vmax, vmax, (4000, 2)),
                  np.tile([[1, 1], [1, -1], [-1, 1], [-1, -1]], (2, 1)) * vmax]
        W = np.linalg.inv(_M(a, q2))
        k = a["m2"] * a["L1"] * a["L2"] * np.sin(q2)
        n = np.stack([-k * (2 * w[:, 0] * w[:, 1] + w[:, 1] ** 2), k * w[:, 0] ** 2], -1)
        f = np.asarray(a["v"]) * w + np.asarray(a["p"]) * np.sign(w)
        rhs = (eta + c * de_max + np.array([r.a1, r.a2]) * r.w**2
               + np.abs(np.einsum("sik,sk->si", W, n + f))
               + np.einsum("sik,k->si", np.abs(W), kp * e_max + a["d"]))
        lhs = np.stack([W[:, 0, 0] * h[0] - np.abs(W[:, 0, 1]) * h[1],
                        W[:, 1, 1] * h[1] - np.abs(W[:, 1, 0]) * h[0]], -1)
        assert np.all(lhs >= rhs)


def test_reviewer_sampled_check_with_python_control(written):
    """ZOH at 1 kHz (control.c2d), one-sample delay, gains doubled: |z| < 1 at the box's
    vertices and at random inertias inside it, for both arms."""
    folder, _ = written
    kp, h, c, phi = _gains(folder)
    K = 2.0 * np.hstack([np.diag(kp + h * c / phi), np.diag(h / phi)])
    rng = np.random.default_rng(11)
    for a in _arms():
        lo = np.minimum(_M(a, 0.0), _M(a, math.pi))
        hi = np.maximum(_M(a, 0.0), _M(a, math.pi))
        rand = [np.array([[x, y], [y, z]]) for x, y, z in
                rng.uniform([lo[0, 0], lo[0, 1], lo[1, 1]], [hi[0, 0], hi[0, 1], hi[1, 1]], (15, 3))]
        for M in _box_points(a, 2) + rand:
            Mi = np.linalg.inv(M)
            A = np.block([[np.zeros((2, 2)), np.eye(2)], [np.zeros((2, 2)), -Mi @ np.diag(a["v"])]])
            d = ct.c2d(ct.ss(A, np.vstack([np.zeros((2, 2)), Mi]), np.eye(4), 0), 1.0 / RATE)
            L = np.block([[d.A, d.B], [-K, np.zeros((2, 2))]])
            assert np.max(np.abs(np.linalg.eigvals(L))) < 1.0


def test_reviewer_rk4_check(written):
    folder, _ = written
    kp, h, c, phi = _gains(folder)
    for a in _arms():
        for q2 in np.linspace(0, math.pi, 91):
            Mi = np.linalg.inv(_M(a, q2))
            A = np.block([[np.zeros((2, 2)), np.eye(2)],
                          [-Mi @ np.diag(kp + h * c / phi), -Mi @ np.diag(h / phi + np.asarray(a["v"]))]])
            z = np.linalg.eigvals(A) * 1e-3                    # the simulator's step
            assert np.all(np.abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24) <= 1.0)


# ---- the written folder runs at once ---------------------------------------------------------


def test_simulate_runs_the_designed_law_from_the_folder(written, tmp_path):
    folder, _ = written
    for scenario in ("nominal", "digital"):
        status, out, err = _run("simulate", "--data", str(folder), "--controller", "proposed",
                                "--scenario", scenario, "--csv", str(tmp_path / f"{scenario}.csv"))
        assert status == 0, err
    rows = np.loadtxt(tmp_path / "nominal.csv", delimiter=",", skiprows=1)
    kp, h, c, phi = _gains(folder)
    # at t = 0 the arm is at rest on qd(0): e = 0, e' = qd'(0) = (0.1, 0) rad/s; the law by hand
    e, de = rows[0, 7:9], np.array([0.1, 0.0]) - rows[0, 3:5]
    tau = kp * e + h * np.clip((de + c * e) / phi, -1, 1)
    np.testing.assert_allclose(rows[0, 9:11], tau, rtol=1e-9, atol=1e-12)
    assert rows[0, 9] == h[0]           # 0.1 rad/s is outside the layer: the full h


def test_montecarlo_and_reproduce_run_from_the_folder(written, tmp_path):
    folder, _ = written
    status, _, err = _run("montecarlo", "--data", str(folder), "--samples", "2", "--seed", "0",
                          "--controllers", "proposed", "--quiet", "--csv", str(tmp_path / "mc.csv"))
    assert status == 0, err
    status, out, err = _run("reproduce", "--data", str(folder), "--out", str(tmp_path / "r"),
                            "--quiet", "--no-figures")
    assert status == 0, err
    lmi = json.loads((tmp_path / "r" / "data" / "results" / "lmi.json").read_text())
    assert lmi["design"]["h"] == list(_gains(folder)[1])


def test_the_printed_report_with_a_torque_limit_and_a_design_file_of_the_folder(data_copy, tmp_path):
    """A data folder with its own design.toml (kp kept without the LMI's line search: cheap)."""
    text = (packaged_data_folder() / "design.toml").read_text()
    (data_copy / "design.toml").write_text(text.replace('kp = {value = "lmi",', 'kp = {value = "keep",'))
    out = tmp_path / "lim" / "gains.toml"
    status, text, err = _run("design", "--data", str(data_copy), "--rate", "1000", "--delay", "1",
                             "--torque-limit", "100,30", "--out", str(out))
    assert status == 0, err
    for words in ("reaching    FAILS", "sampled     FAILS", "torque      FAILS: spare 44.8, -25.2",
                  "holds: spare 6.35, 7.83 N m", "phi [rad/s]", "certificate (design",
                  "data/design.toml", "hardware", f"wrote {out}"):
        assert words in text, words
    # the folder's own design.toml goes beside the gains with the other files
    assert (out.parent / "design.toml").read_bytes() == (data_copy / "design.toml").read_bytes()
    assert "set by criterion: the data folder's kp, kept" in out.read_text()


# ---- one line and exit status 2 -------------------------------------------------------------


@pytest.mark.parametrize("args, words", [
    (["--rate", "0", "--delay", "1"], ["--rate must be a sample rate > 0"]),
    (["--rate", "-10", "--delay", "1"], ["--rate"]),
    (["--rate", "nan", "--delay", "1"], ["--rate", "nan"]),
    (["--rate", "inf", "--delay", "1"], ["--rate"]),
    (["--rate", "fast", "--delay", "1"], ["--rate", "not a plain decimal number"]),
    (["--rate", "1000"], ["--rate needs --delay"]),
    (["--delay", "1"], ["--delay needs --rate"]),
    (["--rate", "1000", "--delay", "2"], ["--delay must be 0 or 1"]),
    (["--rate", "1000", "--delay", "0.5"], ["--delay", "not a whole number"]),
    (["--rate", "1_000", "--delay", "1"], ["--rate", "not a plain decimal number"]),
    (["--rate", "1000", "--delay", "1", "--delay", "0"], ["--delay", "given more than once"]),
    (["--rate", "0.5", "--delay", "1"], ["control_period", "plausible range"]),
    (["--error-box", "0,0.5"], ["--error-box must be two numbers > 0"]),
    (["--error-box", "0.05"], ["--error-box must be two plain decimal numbers"]),
    (["--error-box", "nan,0.5"], ["--error-box must be finite"]),
    (["--torque-limit", "-1,5"], ["--torque-limit must be two numbers > 0"]),
    (["--torque-limit", "13,11", "--rate", "1000", "--delay", "1"], ["torque:", "over by"]),
    (["--rate", "2", "--delay", "1"], ["sampled:", "gain margin 2", "short by"]),
], ids=lambda v: " ".join(v) if isinstance(v, list) and v and v[0].startswith("-") else None)
def test_bad_or_infeasible_requests_are_one_line(tmp_path, args, words):
    out = tmp_path / "o" / "gains.toml"
    status, stdout, err = _run("design", *args, "--out", str(out))
    _one_line_error(status, err, *words)
    assert not out.parent.exists() and stdout == ""


@pytest.fixture
def data_copy(tmp_path):
    d = tmp_path / "data"
    d.mkdir()
    for name in DATA_FILES:
        shutil.copy(packaged_data_folder() / name, d / name)
    return d


def test_out_onto_an_input_is_refused(data_copy):
    before = {n: (data_copy / n).read_bytes() for n in DATA_FILES}
    status, _, err = _run("design", "--data", str(data_copy), "--out", str(data_copy / "gains.toml"))
    _one_line_error(status, err, "--out", "is the input file")
    assert {n: (data_copy / n).read_bytes() for n in DATA_FILES} == before


@pytest.mark.parametrize("name", ["designed.toml", "gains.json"])
def test_out_must_be_called_gains_toml(tmp_path, name):
    status, _, err = _run("design", "--out", str(tmp_path / name))
    _one_line_error(status, err, "--out must name a file called gains.toml")


def test_out_into_a_folder_with_another_arm_is_refused(tmp_path):
    (tmp_path / "x").mkdir()
    (tmp_path / "x" / "plant.toml").write_text("[plant]\nm1 = 2.0\n")
    status, _, err = _run("design", "--out", str(tmp_path / "x" / "gains.toml"))
    _one_line_error(status, err, "plant.toml that differs")
    assert sorted(p.name for p in (tmp_path / "x").iterdir()) == ["plant.toml"]


def test_out_into_the_package_is_refused():
    import ptsmc

    status, _, err = _run("design", "--out", str(Path(ptsmc.__file__).parent / "gains.toml"))
    _one_line_error(status, err, "inside the installed ptsmc package")


def test_a_run_too_long_for_the_report_is_left_out_with_a_note(monkeypatch):
    import dataclasses

    from ptsmc.analysis.design import load_design_defaults
    from ptsmc.audit import design_report

    quick = dataclasses.replace(load_design_defaults(), kp="keep", q2_points=5, dq_points=3)
    d = design_report.design_for(PAPER, rate=1000.0, delay=1, defaults=quick, certificate=False)
    monkeypatch.setattr(design_report, "_MAX_REPORT_STEPS", 4000)     # 5 s at 1 ms is 5000 steps
    report = design_report.design_comparison(PAPER, d)
    assert report["runs"] == {}
    skipped = [n for n in report["notes"] if "not simulated" in n]
    assert len(skipped) == 6 and skipped[0].startswith("nominal: not simulated (5e+03 RK4 steps")
    assert "note: nominal: not simulated" in design_report.format_report(report)
