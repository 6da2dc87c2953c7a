"""ptsmc.audit.reproduce: the section 6 batch and every artefact the one command writes."""

import copy
import json

import numpy as np
import pytest
from helpers import ROOT_DIR

from ptsmc.audit.reproduce import output_paths
from ptsmc.figures import paper as plots
from ptsmc.figures.catalogue import FIGURE_FORMATS, PAPER_FIGURES
from ptsmc.problem.controllers import COMPARED


@pytest.fixture(scope="module")
def written(reproduced):
    root, paths, _ = reproduced
    return root, paths


def test_paper_batch_is_four_by_four(paper_result):
    labels = [r.label for r in paper_result.rows]
    assert len(labels) == 16 == len(set(labels))
    assert {r.controller.name for r in paper_result.rows} == set(COMPARED)


def test_every_artefact_is_written(written):
    root, paths = written
    names = {p.name for p in paths}
    assert {"metrics.csv", "lmi.json", "claims.txt"} <= names
    assert sum(n.startswith("fig0") and n.endswith(".png") for n in names) == 8
    assert all(p.is_file() and p.stat().st_size > 0 for p in paths)
    assert all(root in p.parents for p in paths)


def test_the_stored_lmi_record_rechecks_from_the_file_alone(written):
    """lmi.json: the Farkas certificate re-checked with numpy from the file's own numbers, the
    free-X K said for what it is, and the solver's matrices not stored (not reproducible)."""
    root, _ = written
    out = json.loads((root / "data" / "results" / "lmi.json").read_text())
    assert set(out) == {"precision", "paper", "paper_free_X", "design"}
    p = out["paper"]
    assert p["status"] == "infeasible" and p["beta"] is None
    c = p["infeasibility_proof"]["certificate"]
    A, Z, W, u = np.array(c["A"]), np.array(c["Z"]), np.array(c["W"]), c["u"]
    n = A.shape[0]
    assert "F_P(E) = [[E A + A^T E, E], [E, 0_n]]" in c["form"]
    assert np.linalg.eigvalsh(Z).min() >= 0 and np.linalg.eigvalsh(W).min() >= 0 and u >= 0
    for i in range(n):
        for j in range(i, n):
            E = np.zeros((n, n))
            E[i, j] = E[j, i] = 1.0
            FP = np.block([[E @ A + A.T @ E, E], [E, np.zeros((n, n))]])
            assert abs(np.sum(Z * FP) - np.sum(W * E)) < 1e-12
    assert abs(np.trace(Z[n:, n:]) + u) < 1e-12 and np.trace(Z[:n, :n]) > 0.5
    f = out["paper_free_X"]
    assert f["proportional"] is False and "K" not in f and len(f["K_diagonal"]) == 4
    assert f["K_offdiagonal_over_diagonal_below"] <= 1e-4 and min(f["K_diagonal"]) > 1e4
    d = out["design"]
    assert d["channel"] == "acceleration" and "P" not in d and "G" not in d
    assert d["gamma"] < d["gamma_opt"] < d["ceiling"] and d["lmi_max_eig"] < 0
    assert d["hurwitz"] is True and "not stored" in out["precision"]


def test_the_stored_precision_absorbs_the_solver_noise(dataset):
    """Perturb every solver number by 1e-8 relative (the size of the difference between two
    machines' cvxopt runs): the stored record does not change."""
    from ptsmc.audit.lmi_report import lmi_record
    from ptsmc.audit.reproduce import _lmi_summary

    full = copy.deepcopy(_lmi_summary(dataset))      # the cached object stays as it is
    rng = np.random.default_rng(7)

    solver = {"beta", "gamma", "gamma_opt", "K", "P", "G", "lmi_max_eig", "lmi_margin",
              "finsler_max_eig", "Z_min_eig", "W_min_eig", "residual", "objective"}

    def noisy(x, key="", inside=False):
        inside = inside or key in solver
        if isinstance(x, dict):
            return {k: noisy(v, k, inside and key != "certificate") for k, v in x.items()}
        if isinstance(x, list):
            return [noisy(v, key, inside) for v in x]
        if inside and isinstance(x, float):
            return x * (1 + 1e-8 * rng.uniform(-1, 1))
        return x

    full["paper"]["infeasibility_proof"]["solver_dual"] = noisy(
        full["paper"]["infeasibility_proof"]["solver_dual"], "residual")
    assert json.dumps(lmi_record(noisy(full))) == json.dumps(lmi_record(full))


def test_reproduce_outside_a_checkout_needs_out(monkeypatch):
    """An installed ptsmc has no repository to write into: reproduce asks for --out."""
    from ptsmc.audit import reproduce as rp
    from ptsmc.errors import OutputError

    monkeypatch.setattr(rp, "source_checkout", lambda: None)
    with pytest.raises(OutputError, match=r"give the folder .* \(reproduce --out DIR\)"):
        rp.reproduce(quiet=True)


def test_source_checkout_is_this_repository():

    from ptsmc.audit import reproduce as rp

    root = rp.source_checkout()
    assert root == ROOT_DIR


def test_reproduce_writes_the_metrics_table(reproduced):
    root, _, out = reproduced
    assert "simulated 16 closed loops x 5 s" in out
    path = root / "data" / "results" / "metrics.csv"
    assert path.is_file() and f"wrote {path}" in out
    lines = path.read_text().splitlines()
    assert lines[0].startswith("controller,scenario,joint,iae,ise,itae,rms")
    assert len(lines) == 1 + 16 * 2


def test_reproduce_writes_png_and_pdf_per_paper_figure(reproduced):
    root, written, _ = reproduced        # the session's one reproduce run
    paths = [p for p in written if p.parent == root / "figures"]
    names = sorted(p.name for p in paths)
    assert names == sorted(f"{s.stem}.{ext}" for s in PAPER_FIGURES.values()
                           for ext in FIGURE_FORMATS)
    # every file written was checked before the run (output_paths lists both formats)
    assert sorted(paths) == sorted(p for p in output_paths(root) if p.parent == root / "figures")
    assert len(names) == 16 and "fig02_uncertainty_link1.pdf" in names
    for p in paths:
        head = p.read_bytes()[:8]
        assert head == b"\x89PNG\r\n\x1a\n" if p.suffix == ".png" else head.startswith(b"%PDF")


def test_figures_drawn_in_other_processes_are_the_bytes_drawn_here(reproduced, paper_result,
                                                                    dataset, tmp_path):
    """The command line draws the figures in two forked processes; a figure is the same file,
    byte for byte, drawn in this process (a schematic and a noise figure: the two kinds that
    cost least)."""
    root, written, _ = reproduced
    assert any(p.parent == root / "figures" for p in written)
    here = plots.save_paper_figures(paper_result, tmp_path, data=dataset, numbers=[1, 6])
    assert len(here) == 4
    for p in here:
        assert p.read_bytes() == (root / "figures" / p.name).read_bytes(), p.name


def test_reproduce_in_one_process_draws_the_figures_here(monkeypatch, tmp_path):
    """``processes=1``: no figure process is started (the figure step runs here)."""
    from ptsmc.audit import reproduce as rp

    calls = []
    monkeypatch.setattr(rp, "_start_figures", lambda *a: calls.append(a) or {})
    monkeypatch.setattr(rp, "STEPS", [rp.figures_step])
    monkeypatch.setattr("ptsmc.figures.paper.save_paper_figures", lambda *a, **k: [])
    rp.reproduce(out=tmp_path, quiet=True, processes=1)
    assert calls == []
    rp.reproduce(out=tmp_path, quiet=True, processes=2)
    assert len(calls) == 1 and calls[0][-1] == 2


@pytest.mark.parametrize("kwargs, error, match", [
    ({"figures": 0}, "InputTypeError", "figures must be True or False, got 0"),
    ({"figures": "no"}, "InputTypeError", "figures must be True or False, got 'no'"),
    ({"processes": 0}, "InputError", "processes"),
])
def test_reproduce_refuses_bad_options_before_writing(kwargs, error, match, tmp_path):
    from ptsmc import errors
    from ptsmc.audit.reproduce import reproduce

    with pytest.raises(getattr(errors, error), match=match):
        reproduce(out=tmp_path, quiet=True, **kwargs)
    assert not any(p.is_file() for p in tmp_path.rglob("*"))


# ---- the digital scenario's table, and scenarios beyond the paper's -------------------------

#: two scenarios more for a copy of the data: one before the paper's tables, one after, each
#: unlike any of them (sampled, another duration and transient, noise and a disturbance)
EXTRA_FIRST = """[aaa_first]
description = "an extra scenario placed before the paper's"
mass_scale = 1.3
length_scale = 0.9
noise_amplitude = 0.05
disturbance_amplitude = 9.0
disturbance_frequency = 11.0
duration = 2.0
transient = 0.5
control_period = 2e-3

"""
EXTRA_LAST = """
[zzz_last]
description = "an extra scenario placed after the paper's"
mass_scale = 0.7
length_scale = 1.2
noise_amplitude = 0.0
disturbance_amplitude = -3.0
disturbance_frequency = 1.0
q0 = [0.0, 0.0]
"""


@pytest.fixture(scope="module")
def extra_data(tmp_path_factory):
    """A copy of the packaged data with the scenarios EXTRA_FIRST and EXTRA_LAST added."""
    from ptsmc.problem.dataset import packaged_data_folder

    d = tmp_path_factory.mktemp("extra_scenarios")
    src = packaged_data_folder()
    for name in ("plant.toml", "gains.toml", "thresholds.toml"):
        (d / name).write_text((src / name).read_text())
    text = (src / "scenarios.toml").read_text()
    assert text.count("\n[nominal]\n") == 1
    text = text.replace("\n[nominal]\n", "\n" + EXTRA_FIRST + "[nominal]\n")
    (d / "scenarios.toml").write_text(text + EXTRA_LAST)
    return d


def test_a_scenario_added_to_the_data_changes_no_paper_output(reproduced, extra_data, tmp_path,
                                                              dataset, paper_result):
    """With two more scenarios in scenarios.toml, ``reproduce --no-figures`` writes every table
    (metrics, LMI, ledger, the digital table) byte for byte as the full run on the packaged data
    did, and a figure already in the folder is neither rewritten nor removed. Every paper figure
    draws the same: each artist's data, text, style and limits (:func:`_drawing`), which is all
    that ``savefig`` renders (the same drawing renders to the same bytes: ``tests/figures/
    test_paper.py::test_save_figure_png_300_dpi_pdf_vector_and_reproducible``). Comparing the
    drawings is much cheaper than a second 300-dpi rendering."""
    from ptsmc.audit.reproduce import paper_batch
    from ptsmc.cli.main import main
    from ptsmc.problem.dataset import load_dataset
    from ptsmc.problem.scenario import SCENARIO_NAMES

    ds = load_dataset(extra_data)
    assert list(ds.scenarios) == ["aaa_first", *SCENARIO_NAMES, "digital", "zzz_last"]
    assert list(ds.paper_scenarios) == list(SCENARIO_NAMES)
    root, paths, _ = reproduced
    old = tmp_path / "figures" / "fig01_schematic.png"
    old.parent.mkdir()
    old.write_bytes(b"an earlier figure")
    assert main(["reproduce", "--out", str(tmp_path), "--quiet", "--data", str(extra_data),
                 "--no-figures"]) == 0
    mine = sorted(p.relative_to(tmp_path) for p in (tmp_path / "data").rglob("*") if p.is_file())
    assert mine == sorted(p.relative_to(root) for p in paths if p.parent.name != "figures")
    assert len(mine) == 4
    for rel in mine:
        assert (tmp_path / rel).read_bytes() == (root / rel).read_bytes(), rel
    assert [p.name for p in old.parent.iterdir()] == [old.name]
    assert old.read_bytes() == b"an earlier figure"
    batch = paper_batch(ds, seed=0)  # what reproduce's figure step draws (rp.figures_step)
    for n in PAPER_FIGURES:
        assert _drawing(plots.paper_figure(n, batch, data=ds)) == _drawing(
            plots.paper_figure(n, paper_result, data=dataset)), f"Fig. {n}"


def test_the_drawing_comparison_sees_a_change(paper_result, dataset):
    """_drawing is not blind: another link, another noise seed, a moved label, a longer link
    all change it."""
    import dataclasses

    from matplotlib.text import Text

    fig2 = _drawing(plots.paper_figure(2, paper_result, data=dataset))
    assert fig2 == _drawing(plots.paper_figure(2, paper_result, data=dataset))
    assert fig2 != _drawing(plots.paper_figure(3, paper_result, data=dataset))
    fig6 = _drawing(plots.paper_figure(6, data=dataset))
    assert fig6 != _drawing(plots.paper_figure(6, data=dataset, seed=1))
    fig1 = plots.paper_figure(1, data=dataset)
    before = _drawing(fig1)
    text = next(t for t in fig1.findobj(Text) if t.get_text())
    text.set_position(np.add(text.get_position(), 1e-3))
    assert _drawing(fig1) != before
    bigger = dataclasses.replace(dataset.plant, L1=1.2 * dataset.plant.L1)
    assert before != _drawing(plots.schematic_figure(bigger, dataset.reference))


def _drawing(fig) -> list:
    """What ``fig`` draws, artist by artist in drawing-tree order, without rendering: each
    visible artist's type, data (line vertices, patch and collection paths, offsets, images),
    text, colours, line and marker style, z-order, and each axes' position, limits and scales."""
    from matplotlib.axes import Axes
    from matplotlib.collections import Collection
    from matplotlib.image import AxesImage
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from matplotlib.text import Text

    def v(x):  # a comparable value: arrays as (shape, dtype, bytes), sequences as tuples
        if isinstance(x, np.ndarray):
            return x.shape, x.dtype.str, x.tobytes()
        if isinstance(x, (list, tuple)):
            return tuple(v(y) for y in x)
        return x

    out = []
    for a in fig.findobj(lambda a: a.get_visible()):
        item = [type(a).__name__, a.get_zorder(), a.get_alpha()]
        if isinstance(a, Line2D):
            item += [a.get_xydata(), a.get_color(), a.get_linestyle(), a.get_linewidth(),
                     a.get_marker(), a.get_markersize(), a.get_markevery(),
                     a.get_markerfacecolor(), a.get_drawstyle()]
        elif isinstance(a, Text):
            item += [a.get_text(), a.get_position(), a.get_fontsize(), a.get_color(),
                     a.get_rotation(), a.get_ha(), a.get_va(), a.get_fontweight()]
        elif isinstance(a, Patch):
            item += [a.get_path().vertices, a.get_patch_transform().get_matrix(),
                     a.get_facecolor(), a.get_edgecolor(), a.get_linewidth(), a.get_hatch(),
                     a.get_linestyle()]
        elif isinstance(a, Collection):
            item += [[p.vertices for p in a.get_paths()], np.asarray(a.get_offsets()),
                     a.get_facecolor(), a.get_edgecolor(), a.get_linewidth(), a.get_hatch()]
        elif isinstance(a, AxesImage):
            item += [np.asarray(a.get_array()), a.get_extent(), a.get_cmap().name]
        elif isinstance(a, Axes):
            item += [a.get_position(original=True).bounds, a.get_xlim(), a.get_ylim(),
                     a.get_xscale(), a.get_yscale(), a.get_title(), a.get_xlabel(),
                     a.get_ylabel()]
        out.append([v(x) for x in item])
    return out


def test_the_digital_table_is_written_apart_from_the_papers(reproduced, dataset):
    from ptsmc.audit.reproduce import DIGITAL_SUBSTEPS, digital_batch
    from ptsmc.simulation.metrics import metrics_rows

    root, paths, out = reproduced
    results = root / "data" / "results"
    assert results / "metrics_digital.csv" in paths
    paper = (results / "metrics.csv").read_text().splitlines()
    assert len(paper) == 1 + 16 * 2 and not any(",digital," in line for line in paper)
    lines = (results / "metrics_digital.csv").read_text().splitlines()
    assert lines[0] == paper[0] and len(lines) == 1 + 4 * 2
    assert [line.split(",")[:3] for line in lines[1:]] == [
        [c, "digital", str(j)] for c in COMPARED for j in (1, 2)]
    # the table is digital_batch's: the four laws on [digital], RK4 at T_s / DIGITAL_SUBSTEPS
    res = digital_batch(dataset)
    assert res.dt == dataset.scenarios["digital"].control_period / DIGITAL_SUBSTEPS
    head = lines[0].split(",")
    for line, d in zip(lines[1:], metrics_rows(res), strict=True):
        vals = dict(zip(head, line.split(","), strict=True))
        assert float(vals["rms"]) == pytest.approx(d["rms"], rel=1e-5)
        assert float(vals["peak_tau"]) <= dataset.scenarios["digital"].torque_limit[d["joint"] - 1]
    # printed after the paper's outputs, under a heading that says it is not the paper's
    assert out.index("Not the paper's: scenario 'digital'") > out.index("summary of the paper's")
