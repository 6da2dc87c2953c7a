"""ptsmc.problem.dataset: the paper's numbers come from data files only, and every consumer follows them.

A copy of the packaged data is edited (m1 = 12 kg instead of 10, the proposed kp = 7 instead of 5,
the reference amplitude a1 = 0.2 rad instead of 0.1). Every command and every function a
notebook calls is run on the copy, and what it returns is compared with values computed here by
hand from the edited numbers (eq. 66, 67 and 8 written out), not with ptsmc's own output.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import math

import numpy as np
import pytest
from helpers import PAPER, mentions
from ptsmc_course import exercises, explorer

from ptsmc.analysis import theorem1
from ptsmc.analysis.lmi import design as lmi_design
from ptsmc.analysis.lmi import paper as lmi_paper
from ptsmc.analysis.robustness import montecarlo, sweep
from ptsmc.audit.reproduce import paper_batch
from ptsmc.cli.main import main
from ptsmc.errors import DataError, InputError, InputTypeError
from ptsmc.figures import arm
from ptsmc.figures import paper as plots
from ptsmc.problem.dataset import DATA_FILES, Dataset, load_dataset, packaged_data_folder
from ptsmc.problem.scenario import SCENARIO_NAMES
from ptsmc.simulation.rows import make_rows
from ptsmc.simulation.simulate import simulate

M1, KP, A1 = 12.0, 7.0, 0.2       # the edited values
Q0 = (0.25, 0.45)                  # a start off the reference, so that e != 0 at t = 0


def hand_M(q2, m1=M1, m2=1.0, L1=1.0, L2=1.0):
    """M(q) of eq. (66) written out (Table 2 except m1)."""
    c = math.cos(q2)
    m11 = (m1 + m2) * L1**2 + m2 * L2**2 + 2 * m2 * L1 * L2 * c
    m12 = m2 * L2**2 + m2 * L1 * L2 * c
    return np.array([[m11, m12], [m12, m2 * L2**2]])


def hand_reference(t, a1=A1):
    """Eq. (67) with the edited amplitude: qd, qd', qd''."""
    qd = np.array([0.3 + a1 * math.sin(t), 0.3 + 0.1 * math.cos(t)])
    dqd = np.array([a1 * math.cos(t), -0.1 * math.sin(t)])
    ddqd = np.array([-a1 * math.sin(t), -0.1 * math.cos(t)])
    return qd, dqd, ddqd


def hand_proposed_tau0(kp=KP, h=55.0, c=5.0, phi=0.05):
    """Eq. (8) with sat at t = 0 from rest at Q0."""
    qd, dqd, _ = hand_reference(0.0)
    e, de = qd - np.array(Q0), dqd
    s = de + c * e
    return kp * e + h * np.clip(s / phi, -1.0, 1.0)


def _edit(text: str, table: str, key: str, value: str) -> str:
    out, current, done = [], None, False
    for line in text.splitlines():
        s = line.strip()
        if s.startswith("[") and s.endswith("]"):
            current = s[1:-1]
        elif current == table and s.split("=")[0].strip() == key:
            line, done = f"{key} = {value}", True
        out.append(line)
    assert done, (table, key)
    return "\n".join(out) + "\n"


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """A copy of the packaged data with m1 = 12, the proposed kp = 7 and a1 = 0.2."""
    d = tmp_path_factory.mktemp("mydata")
    src = packaged_data_folder()
    (d / "plant.toml").write_text(_edit((src / "plant.toml").read_text(), "plant", "m1", "12.0"))
    (d / "gains.toml").write_text(_edit((src / "gains.toml").read_text(), "proposed", "kp",
                                        "[7.0, 7.0]"))
    (d / "scenarios.toml").write_text(_edit((src / "scenarios.toml").read_text(), "reference",
                                            "a1", "0.2"))
    (d / "thresholds.toml").write_text((src / "thresholds.toml").read_text())
    return d


@pytest.fixture(scope="module")
def ds(folder) -> Dataset:
    return load_dataset(folder)


def run(*argv) -> tuple[int, str]:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        status = main(list(argv))
    return status, buf.getvalue()


# ---- the dataset itself ---------------------------------------------------------------------


def test_the_packaged_set_is_the_paper(dataset):
    p = dataset.plant
    table2 = {"m1": 10, "m2": 1, "L1": 1, "L2": 1, "v1": 0.1, "v2": 0.1, "p1": 0.1, "p2": 0.1}
    assert {k: getattr(p, k) for k in table2} == table2                              # Table 2
    r = dataset.reference
    assert (r.o1, r.o2, r.a1, r.a2, r.w) == (0.3, 0.3, 0.1, 0.1, 1.0)              # eq. (67)
    law = dataset.controllers["proposed"]
    assert (law.kp, law.h, law.c, law.phi) == ((5, 5), (55, 55), (5, 5), 0.05)     # Remark 3
    assert dataset.folder == packaged_data_folder()
    assert all((dataset.folder / f).is_file() for f in DATA_FILES)


def test_edited_copy_is_read_and_shared(ds, folder):
    assert ds.folder == folder and ds.plant.m1 == M1
    assert ds.controllers["ctc"].model is ds.plant and ds.controllers["smc"].model is ds.plant
    assert ds.controllers["proposed"].kp == (KP, KP)
    assert all(sc.reference is ds.reference for sc in ds.scenarios.values())
    assert ds.reference.a1 == A1
    # everything else is the paper's
    assert ds.plant.m2 == PAPER.plant.m2 and ds.controllers["proposed"].h == (55, 55)


@pytest.mark.parametrize("missing", DATA_FILES)
def test_a_data_folder_needs_every_file(tmp_path, missing):
    for f in DATA_FILES:
        if f != missing:
            (tmp_path / f).write_text((packaged_data_folder() / f).read_text())
    with pytest.raises(DataError, match=rf"lacks {missing} \(a data folder holds plant.toml"):
        load_dataset(tmp_path)


def test_a_data_folder_must_exist(tmp_path):
    with pytest.raises(DataError, match="does not exist or is not a folder"):
        load_dataset(tmp_path / "nope")
    (tmp_path / "file").write_text("")
    with pytest.raises(DataError, match="does not exist or is not a folder"):
        load_dataset(tmp_path / "file")


def _data_without(folder, table):
    """A copy of the packaged data whose scenarios.toml lacks ``[table]`` (and its lines)."""
    src = packaged_data_folder()
    for f in ("plant.toml", "gains.toml", "thresholds.toml"):
        (folder / f).write_text((src / f).read_text())
    out, skip = [], False
    for line in (src / "scenarios.toml").read_text().splitlines():
        s = line.strip()
        if s.startswith("[") and s.endswith("]"):
            skip = s == f"[{table}]"
        if not skip:
            out.append(line)
    (folder / "scenarios.toml").write_text("\n".join(out) + "\n")
    return folder


def test_paper_scenarios_are_the_four_of_section_6(dataset):
    """The packaged set holds notebook 08's digital scenario too; the paper's code sees four."""
    assert list(dataset.scenarios) == [*SCENARIO_NAMES, "digital"]
    assert list(dataset.paper_scenarios) == list(SCENARIO_NAMES)
    assert all(dataset.paper_scenarios[n] is dataset.scenarios[n] for n in SCENARIO_NAMES)
    assert dataset.paper_scenarios is not dataset.paper_scenarios  # a copy each call


def test_a_missing_paper_scenario_is_named(tmp_path, capsys):
    ds = load_dataset(_data_without(tmp_path, "uncertainty"))    # a folder may hold any scenarios
    assert list(ds.scenarios) == ["nominal", "noise", "disturbance", "digital"]
    match = (r"scenarios.toml: missing the paper's scenario table\(s\) \[uncertainty\] "
             r"\(section 6 needs nominal, uncertainty, noise, disturbance\)")
    with pytest.raises(DataError, match=match):
        ds.paper_scenarios  # noqa: B018
    with pytest.raises(DataError, match=match):
        paper_batch(ds)
    out = tmp_path / "out"
    assert main(["reproduce", "--out", str(out), "--quiet", "--data", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("ptsmc: error: ") and "[uncertainty]" in err and "\n" not in err
    assert not out.exists()                                      # refused before any work


def test_reproduce_without_the_digital_scenario_is_refused_before_any_work(tmp_path, capsys):
    from ptsmc.audit.reproduce import digital_batch

    data = _data_without(tmp_path, "digital")
    ds = load_dataset(data)
    assert list(ds.paper_scenarios) == list(SCENARIO_NAMES)     # the paper's part is complete
    with pytest.raises(DataError, match=r"scenarios.toml: missing the scenario table \[digital\]"):
        digital_batch(ds)
    out = tmp_path / "out"
    assert main(["reproduce", "--out", str(out), "--quiet", "--data", str(data)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("ptsmc: error: ") and "missing the scenario table [digital]" in err
    assert not out.exists()


def test_unknown_names_are_refused(ds):
    with pytest.raises(InputError, match=mentions("scenario", "'storm'", ", ".join(ds.scenarios))):
        ds.scenario("storm")
    with pytest.raises(InputError, match=mentions("scenario", "7", "nominal")):
        ds.scenario(7)
    with pytest.raises(InputError, match=mentions("controller", "'lqr'", ", ".join(ds.controllers))):
        ds.controller("lqr")


# ---- every command follows --data -----------------------------------------------------------


def test_simulate_follows_the_data(folder, tmp_path):
    out = tmp_path / "s.csv"
    status, _ = run("simulate", "--controller", "proposed", "--scenario", "nominal", "--duration",
                    "0.01", "--q0", "0.25,0.45", "--csv", str(out), "--data", str(folder))
    assert status == 0
    d = np.loadtxt(out, delimiter=",", skiprows=1)
    t = d[:, 0]
    # the reference columns follow scenarios.toml [reference] (a1 = 0.2)
    np.testing.assert_allclose(d[:, 5], [hand_reference(x)[0][0] for x in t], atol=1e-9)
    # the torque at t = 0 follows gains.toml (kp = 7)
    np.testing.assert_allclose(d[0, 9:11], hand_proposed_tau0(), rtol=1e-9)
    # the motion follows plant.toml (m1 = 12): q'' at t = 0 (from rest, so N = F = 0) is
    # M(q0)^-1 tau; the first 1 ms step's velocity change matches it to RK4 accuracy
    acc0 = np.linalg.solve(hand_M(Q0[1]), hand_proposed_tau0())
    np.testing.assert_allclose((d[1, 3:5] - d[0, 3:5]) / (t[1] - t[0]), acc0, rtol=2e-3)
    paper_acc0 = np.linalg.solve(hand_M(Q0[1], m1=10.0), hand_proposed_tau0())
    assert abs(acc0[0] / paper_acc0[0] - 1) > 0.1            # the check tells 12 kg from 10 kg


def test_lmi_follows_the_data(folder):
    status, out = run("lmi", "--json", "--data", str(folder))
    assert status == 0
    obj = json.loads(out)
    assert obj["paper"]["kp"] == [KP, KP] and obj["design"]["kp"] == [KP, KP]
    # the certificate's polytope is the edited arm's inertia box: m11 in [m1 + 0, m1 + 4]
    verts = np.array(obj["design"]["M_vertices"])
    assert sorted({v[0][0] for v in verts}) == [M1, M1 + 4.0]
    assert sorted({v[0][1] for v in verts}) == [0.0, 2.0] and {v[1][1] for v in verts} == {1.0}


def test_montecarlo_follows_the_data(folder, tmp_path):
    out = tmp_path / "mc.csv"
    status, _ = run("montecarlo", "--samples", "2", "--seed", "0", "--spread", "0.0",
                    "--controllers", "proposed", "--quiet", "--csv", str(out), "--data",
                    str(folder))
    assert status == 0
    cols = montecarlo.read_csv(out)
    np.testing.assert_array_equal(cols["m1"], [M1, M1])       # spread 0: the data's arm


def test_reproduce_follows_the_data(folder, tmp_path):
    """The tables follow the data (--no-figures: the figures from a data folder are checked in
    test_reproduce.py, and each figure function's data below)."""
    inputs = sorted(p.name for p in folder.iterdir())
    status, out = run("reproduce", "--out", str(tmp_path), "--quiet", "--data", str(folder),
                      "--no-figures")
    assert status == 0 and out == ""
    lmi = json.loads((tmp_path / "data" / "results" / "lmi.json").read_text())
    assert lmi["design"]["kp"] == [KP, KP]
    assert sorted({v[0][0] for v in lmi["design"]["M_vertices"]}) == [M1, M1 + 4.0]
    rows = (tmp_path / "data" / "results" / "metrics.csv").read_text().splitlines()
    assert len(rows) == 1 + 16 * 2
    assert rows[1].startswith("proposed,nominal,1,")
    assert sorted(p.name for p in (tmp_path / "data" / "results").iterdir()) == [
        "claims.txt", "lmi.json", "metrics.csv", "metrics_digital.csv"]
    assert not (tmp_path / "figures").exists()
    # no output lands in (or overwrites) the input folder
    assert sorted(p.name for p in folder.iterdir()) == inputs
    assert set(DATA_FILES) <= set(inputs)


# ---- every function a notebook calls follows the dataset it is given ------------------------


def test_paper_batch_follows_the_data(ds):
    res = paper_batch(ds, record_every=0)
    nominal = [r.plant.m1 for r in res.rows if r.scenario.name == "nominal"]
    assert nominal == [M1] * 4
    assert {r.plant.m1 for r in res.rows if r.scenario.name == "uncertainty"} == {M1 * 1.1}
    assert {r.controller.kp for r in res.rows if r.controller.name == "proposed"} == {(KP, KP)}


def test_simulation_reference_and_accelerations_follow_the_data(ds):
    sc = dataclasses.replace(ds.scenario("nominal"), duration=0.01, transient=0.0)
    res = simulate(make_rows([ds.controller("proposed")], [sc], ds.plant), q0=Q0)
    np.testing.assert_allclose(res.qd[0], hand_reference(0.0)[0], atol=1e-12)
    np.testing.assert_allclose(res.ddq[0, 0], np.linalg.solve(hand_M(Q0[1]), hand_proposed_tau0()),
                               rtol=1e-9)


def test_notebook_01_functions_follow_the_data(ds):
    M = ds.plant.mass_matrix([0.0, 0.7])
    np.testing.assert_allclose(M, hand_M(0.7), rtol=1e-12)
    b = ds.plant.inertia_bounds()
    assert b.m11 == (M1, M1 + 4.0)
    fig = arm.inertia_figure(ds.plant)
    y = fig.axes[0].get_lines()[0].get_ydata()                 # m11(q2) over [-pi, pi]
    assert math.isclose(y.min(), M1, rel_tol=1e-9) and math.isclose(y.max(), M1 + 4, rel_tol=1e-9)
    parts = ds.plant.coupling_torque(*(np.array([v]) for v in hand_reference(0.0)))
    qd, dqd, ddqd = hand_reference(0.0)
    np.testing.assert_allclose(parts["inertial"][0], np.diag(hand_M(qd[1])) * ddqd, rtol=1e-12)
    assert plots.paper_figure(1, data=ds) is not None


def test_notebook_02_05_functions_follow_the_data(ds):
    law = ds.controller("proposed")
    # eq. (18) at rest at q = 0 with qd'' = (1, 0), e = 0, e' = (0.1, 0): N = F = 0, so
    # h_1 > m11+ (c |e1'| + |qd1''|) = (m1 + 4) (5 * 0.1 + 1) and h_2 > 0
    z = [[0.0, 0.0]]
    rhs = theorem1.condition18_rhs(z, z, z, [[1.0, 0.0]], z, [[0.1, 0.0]], plant=ds.plant,
                                   kp=law.kp, c=law.c)
    np.testing.assert_allclose(rhs[0], [(M1 + 4.0) * 1.5, 0.0], rtol=1e-12)
    res = lmi_paper.paper_lmi(kp=law.kp)
    assert tuple(res.kp) == (KP, KP)


def test_notebook_03_04_functions_follow_the_data(ds):
    law = ds.controller("proposed")
    verts = lmi_design.inertia_vertices(ds.plant.inertia_bounds())
    assert sorted({float(v[0, 0]) for v in verts}) == [M1, M1 + 4.0]
    A = lmi_design.closed_loop_A(hand_M(0.0), law.kp, law.h, law.c, law.phi)
    kt = KP + 55.0 * 5.0 / 0.05
    np.testing.assert_allclose(A[2:, :2], -np.linalg.solve(hand_M(0.0), np.diag([kt, kt])),
                               rtol=1e-12)


def test_notebook_06_functions_follow_the_data(ds):
    p = montecarlo.draw_parameters(0, 0, 1, 0.0, ds.plant)
    assert p[0, 0] == M1
    sw = sweep.gain_sweep([1.0], [55.0], data=ds, duration=0.5)
    assert tuple(sw.c) == ds.controller("proposed").c
    res = sweep.compare_controllers("nominal", data=ds, controllers=["proposed", "ctc"],
                                         record_every=0)
    assert [r.plant.m1 for r in res.rows] == [M1, M1]
    assert res.rows[1].controller.model.m1 == M1
    assert explorer.default_gains(ds)["kp"] == KP


def test_notebook_07_functions_follow_the_data(ds):
    traj = exercises.exercise5_trajectory(ds)
    np.testing.assert_allclose(traj.qd[0], hand_reference(0.0)[0], atol=1e-12)
    # exercise 5 starts from rest 0.05 rad off the reference: q''(0) = M(q0)^-1 tau(0) with the
    # edited m1 and kp
    q0 = np.array(exercises.exercise5_q0(ds))
    qd, dqd, _ = hand_reference(0.0)
    e = qd - q0
    tau0 = KP * e + 55.0 * np.clip((dqd + 5.0 * e) / 0.05, -1.0, 1.0)
    np.testing.assert_allclose(traj.ddq[0], np.linalg.solve(hand_M(q0[1]), tau0), rtol=1e-9)


# ---- bad data: one change to a complete copy, one clear DataError naming file, table, key -----

BAD = [
    ("plant.toml", "plant", "m1", "-1.0", r"plant.toml \[plant\]: m1 must be > 0, got -1.0"),
    ("plant.toml", "plant", "v2", "'slow'", r"plant.toml \[plant\]: v2 must be a number, got the string"),
    ("plant.toml", "plant", "p1", None, r"plant.toml \[plant\]: missing key\(s\) p1"),
    ("plant.toml", "plant", "m2", "nan", r"plant.toml \[plant\]: m2 must be finite, got nan"),
    ("gains.toml", "proposed", "phi", "0.0", r"gains.toml \[proposed\]: phi must be > 0, got 0.0"),
    ("gains.toml", "proposed", "kp", "[5.0]", r"gains.toml \[proposed\]: kp must be a scalar or a pair"),
    ("gains.toml", "ctc", "kv", None, r"gains.toml \[ctc\]: missing key\(s\) kv"),
    ("gains.toml", "smc", "reason", "7", r"gains.toml \[smc\]: reason must be a string, got 7"),
    ("scenarios.toml", "reference", "w", "-1.0", r"scenarios.toml \[reference\]: w must be >= 0"),
    ("scenarios.toml", "reference", "o1", None, r"scenarios.toml \[reference\]: missing key\(s\) o1"),
    ("scenarios.toml", "defaults", "q0", None, r"scenarios.toml \[nominal\]: missing key\(s\) q0"),
    ("scenarios.toml", "defaults", "duration", "0.0",
     r"scenarios.toml \[defaults\]: duration = 0 s is outside the plausible range"),
    ("scenarios.toml", "defaults", "noise_signals", "['q3']",
     r"scenarios.toml \[nominal\]: noise_signals must be distinct names from"),
    ("scenarios.toml", "uncertainty", "mass_scale", "true",
     r"scenarios.toml \[uncertainty\]: mass_scale must be a number, got True"),
]


@pytest.mark.parametrize("name, table, key, value, match", BAD,
                         ids=[f"{n.split('.')[0]}-{t}-{k}-{'del' if v is None else v}"
                              for n, t, k, v, _ in BAD])
def test_bad_data_is_a_data_error_naming_file_table_and_key(tmp_path, name, table, key, value,
                                                            match):
    from helpers import data_file_with

    for f in DATA_FILES:
        (tmp_path / f).write_text((packaged_data_folder() / f).read_text())
    (tmp_path / name).write_text(data_file_with(name, table, key, value))
    with pytest.raises(DataError, match=match):
        load_dataset(tmp_path)


@pytest.mark.parametrize("name, text, match", [
    ("plant.toml", "[plant\n", r"plant.toml: invalid TOML"),
    ("gains.toml", "proposed = 1\n", r"gains.toml \[proposed\] must be a table, got int 1"),
    ("scenarios.toml", "\udcff", r"scenarios.toml: invalid TOML \(not UTF-8"),
    ("gains.toml", "[lqr]\n", r"gains.toml: unknown key\(s\) lqr"),
], ids=["plant-syntax", "gains-not-table", "scenarios-bytes", "gains-unknown-table"])
def test_malformed_files_are_data_errors(tmp_path, name, text, match):
    for f in DATA_FILES:
        (tmp_path / f).write_text((packaged_data_folder() / f).read_text())
    (tmp_path / name).write_text(text, errors="surrogateescape")
    with pytest.raises(DataError, match=match):
        load_dataset(tmp_path)


# ---- the folder argument and the input files of a folder ------------------------------------


@pytest.mark.parametrize("folder, exc, match", [
    (123, InputTypeError, r"folder must be a file or folder name \(str or path-like\), got int"),
    (["data"], InputTypeError, "folder must be a file or folder name"),
    ("", InputError, "folder must name a file or folder, got ''"),
    ("da\0ta", InputError, "folder 'da\\\\x00ta' contains a NUL byte"),
], ids=["int", "list", "empty", "nul"])
def test_load_dataset_names_a_bad_folder_argument(folder, exc, match):
    with pytest.raises(exc, match=match):
        load_dataset(folder)


def test_read_toml_names_a_bad_path_argument():
    from ptsmc.problem.dataset import read_toml

    with pytest.raises(InputTypeError, match="path must be a file or folder name"):
        read_toml(None)


def test_a_data_file_that_is_a_fifo_is_refused_not_read(tmp_path):
    import os

    for f in DATA_FILES:
        (tmp_path / f).write_text((packaged_data_folder() / f).read_text())
    (tmp_path / "gains.toml").unlink()
    os.mkfifo(tmp_path / "gains.toml")   # opening it for reading would block for good
    with pytest.raises(DataError, match=r"gains.toml: not a regular file \(a device, pipe"):
        load_dataset(tmp_path)


def test_the_input_files_of_a_data_folder(tmp_path):
    from ptsmc._util.atomic import data_package_files
    from ptsmc.problem.dataset import OPTIONAL_FILES, data_folder_inputs

    (tmp_path / "notes.txt").write_text("mine")
    names = [p.name for p in data_folder_inputs(tmp_path)]
    # what the loaders read there, present or not; the folder's other files are the user's
    assert names == sorted({*DATA_FILES, *OPTIONAL_FILES}) == [
        "bounds.toml", "gains.toml", "montecarlo.toml", "plant.toml", "scenarios.toml",
        "thresholds.toml"]
    packaged = data_folder_inputs()
    assert set(data_package_files()) <= set(packaged)
    assert packaged_data_folder() / "__init__.py" in packaged   # the package's own file
    assert not any(p.is_dir() for p in packaged)                 # results/ stays writable


def test_data_file_and_load_controllers_name_a_wrong_argument(tmp_path):
    from ptsmc.problem.dataset import data_file, load_controllers
    with pytest.raises(InputError, match=mentions("name", "'plant.toml'")):
        data_file(tmp_path, "plant.toml")
    with pytest.raises(InputTypeError, match=mentions("model", "Plant", "str")):
        load_controllers(packaged_data_folder() / "gains.toml", "arm")
