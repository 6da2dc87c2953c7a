"""Tests of ptsmc.plots: each figure draws the data it claims, readably, and is written atomically."""

from __future__ import annotations

import io
import os

import matplotlib
import numpy as np
import pytest
from helpers import PAPER, mentions
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import Image

from ptsmc.audit.reproduce import paper_batch
from ptsmc.errors import InputError, InputTypeError, OutputError
from ptsmc.figures import arm, lmi, style
from ptsmc.figures import paper as plots
from ptsmc.figures.catalogue import PAPER_FIGURES
from ptsmc.problem import controllers
from ptsmc.problem.controllers import COMPARED


@pytest.fixture(scope="module")
def batch(paper_result):
    """The section 6 batch (16 rows x 5 s), simulated once for the session."""
    return paper_result


def _labelled(ax):
    return bool(ax.get_ylabel()) and "[" in ax.get_ylabel()


def _panels(fig):
    """(position, its zoom, error, its zoom, [torque per controller], [torque zoom per controller])."""
    n_ctrl = len(COMPARED)
    axs = fig.axes
    assert len(axs) == 4 + 2 * n_ctrl + 1  # + the legend row
    return axs[0], axs[1], axs[2], axs[3], axs[4:4 + 2 * n_ctrl:2], axs[5:5 + 2 * n_ctrl:2]


def _style(line):
    return (matplotlib.colors.to_hex(line.get_color()), str(line.get_linestyle()),
            line.get_marker())


@pytest.mark.parametrize("number", [2, 3, 4, 5, 7, 8], ids=lambda n: f"fig{n}")
def test_tracking_figures_draw_the_batch(batch, number):
    spec = PAPER_FIGURES[number]
    fig = plots.paper_figure(number, batch, data=PAPER)
    assert isinstance(fig, Figure)
    q, qz, e, ez, taus, tzs = _panels(fig)
    j = spec.link - 1
    for ax in (q, e, *taus):
        assert _labelled(ax), ax.get_ylabel()
    assert taus[-1].get_xlabel() == "time [s]"
    assert f"q_{spec.link}" in q.get_ylabel() and "mrad" in e.get_ylabel()
    # the number is in the caption, not in the title
    assert "Fig." not in fig._suptitle.get_text() and "Reproduces" not in fig._suptitle.get_text()
    assert fig._supxlabel.get_text().startswith(f"Fig. {number} ")
    # (a) and its zoom: desired + one line per controller, with the batch's data
    for ax in (q, qz):
        lines = ax.get_lines()
        assert len(lines) == 1 + len(COMPARED) and lines[0].get_label() == "desired"
    by_label = {ln.get_label(): ln for ln in q.get_lines()}
    for c in COMPARED:
        i = batch.index(c, spec.scenario)
        np.testing.assert_array_equal(by_label[controllers.CONTROLLER_LABELS[c]].get_ydata(),
                                      batch.q[i, :, j])
    assert qz.get_xlim() == pytest.approx((0.0, 0.2))
    # (b): every controller's error on one axis, and after the first second on another
    errs = {ln.get_label(): ln for ln in e.get_lines() if not ln.get_label().startswith("_")}
    assert sorted(errs) == sorted(controllers.CONTROLLER_LABELS[c] for c in COMPARED)
    late = batch.t >= 1.0
    for c in COMPARED:
        i = batch.index(c, spec.scenario)
        np.testing.assert_array_equal(errs[controllers.CONTROLLER_LABELS[c]].get_ydata(),
                                      batch.e[i, :, j])
        (zl,) = [ln for ln in ez.get_lines() if ln.get_label() == controllers.CONTROLLER_LABELS[c]]
        np.testing.assert_array_equal(zl.get_ydata(), batch.e[i, late, j])
    assert ez.get_xlim() == pytest.approx((1.0, 5.0))
    # (c): one torque panel per controller, holding that controller's torque only
    for c, ax, axz in zip(COMPARED, taus, tzs, strict=True):
        i = batch.index(c, spec.scenario)
        data = [ln for ln in ax.get_lines() if ln.get_label() == controllers.CONTROLLER_LABELS[c]]
        assert len(data) == 1
        np.testing.assert_array_equal(data[0].get_ydata(), batch.tau[i, :, j])
        assert controllers.CONTROLLER_LABELS[c] in ax.get_title(loc="left")
        lo, hi = ax.get_ylim()
        late = batch.t >= 0.25
        tau = batch.tau[i, :, j]
        assert lo <= tau[late].min() and tau[late].max() <= hi  # everything after 0.25 s is shown
        off = np.abs(tau).max() > max(abs(lo), abs(hi))
        assert off == ("off scale" in ax.get_title(loc="left"))
        assert axz.get_xlim() == pytest.approx((2.5, 2.6))


@pytest.mark.parametrize("number", [2, 7], ids=lambda n: f"fig{n}")
def test_error_axes_are_linear_and_hold_every_peak(batch, number):
    """Linear axes: a sinusoid stays a sinusoid and SMC's transient peak reads against CTC's."""
    spec = PAPER_FIGURES[number]
    q, qz, e, ez, taus, tzs = _panels(plots.paper_figure(number, batch, data=PAPER))
    assert e.get_yscale() == ez.get_yscale() == "linear"
    j, late = spec.link - 1, batch.t >= 1.0
    peaks = {c: np.abs(batch.e[batch.index(c, spec.scenario), :, j]).max() for c in COMPARED}
    late_peaks = {c: np.abs(batch.e[batch.index(c, spec.scenario), late, j]).max()
                  for c in COMPARED}
    lo, hi = e.get_ylim()
    assert hi == pytest.approx(1.3 * max(peaks.values())) and lo == pytest.approx(-hi)
    lo, hi = ez.get_ylim()
    assert hi == pytest.approx(1.3 * max(late_peaks.values())) and lo == pytest.approx(-hi)
    if number == 2:  # model uncertainty, link 1: SMC's peak is several times CTC's (SPEC)
        assert peaks["smc"] > 2 * peaks["ctc"]
        assert peaks["ctc"] > 0.2 * e.get_ylim()[1]    # CTC's peak is a visible fraction too


def test_one_distinct_style_per_controller_across_figures(batch):
    seen = {}
    for number in (2, 5, 8):
        fig = plots.paper_figure(number, batch, data=PAPER)
        q, qz, e, ez, taus, tzs = _panels(fig)
        for ax in (q, qz, e, ez, *taus):
            for line in ax.get_lines():
                lab = line.get_label()
                if lab == "desired" or lab.startswith("_"):
                    continue
                seen.setdefault(lab, set()).add(_style(line))
    assert set(seen) == {controllers.CONTROLLER_LABELS[c] for c in COMPARED}
    assert all(len(s) == 1 for s in seen.values()), seen
    for c in COMPARED:  # the figures draw the style of the table
        st = style.CONTROLLER_STYLES[c]
        assert seen[controllers.CONTROLLER_LABELS[c]] == {
            (matplotlib.colors.to_hex(st["color"]), "-" if st["linestyle"] == "-" else "--",
             st["marker"])}
    # colour, dash pattern and marker each tell the controllers apart (greyscale print)
    for key in ("color", "linestyle", "marker"):
        values = [str(s[key]) for s in style.CONTROLLER_STYLES.values()]
        assert len(set(values)) == len(values), key
    grey = [np.dot(matplotlib.colors.to_rgb(s["color"]), [0.299, 0.587, 0.114])
            for c, s in style.CONTROLLER_STYLES.items() if c in COMPARED]
    assert np.min(np.diff(np.sort(grey))) > 0.04  # distinct grey levels too


def test_tracking_figure_zoom_window(batch):
    fig = plots.tracking_figure(batch, "noise", 1, zoom=(1.0, 1.05))
    assert _panels(fig)[5][0].get_xlim() == pytest.approx((1.0, 1.05))
    with pytest.raises(InputError, match=r"zoom must be a window \(t0, t1\) inside \[0, 5\] s"):
        plots.tracking_figure(batch, "noise", 1, zoom=(4.9, 6.0))


def test_noise_figure_statistics_match_the_model(scenarios):
    sc = scenarios["noise"]
    fig = plots.paper_figure(6, data=PAPER)
    ax_t, ax_h, ax_r, ax_s = fig.axes
    assert all(_labelled(ax) for ax in fig.axes)
    assert fig._supxlabel.get_text().startswith("Fig. 6 ")
    a, T = sc.noise_amplitude, sc.noise_hold
    # (a): the held noise itself; the 5 s batch saw exactly its first samples (seed 0, stream 0)
    y = np.asarray(ax_t.get_lines()[0].get_ydata())
    held = sc.noise(0, 0, sc.duration)[:, 0]
    np.testing.assert_array_equal(y[::10][:5], held[:5])
    np.testing.assert_array_equal(y[:10], np.full(10, held[0]))  # held for 10 ms
    assert np.max(np.abs(y)) <= a
    # (b): a density over [-A, A]: integrates to 1, each bin near 1/(2A) (20,000 draws, 30 bins)
    heights = np.array([p.get_height() for p in ax_h.patches])
    widths = np.array([p.get_width() for p in ax_h.patches])
    assert np.sum(heights * widths) == pytest.approx(1.0)
    assert np.all(np.abs(heights * 2 * a - 1) < 0.15)
    # (c): R(0) = A^2/3 and R = 0 beyond one hold (normalised: 1 and 0)
    lag, r = (np.asarray(v) for v in ax_r.get_lines()[0].get_data())
    assert r[0] == pytest.approx(1.0, abs=0.03)
    assert np.all(np.abs(r[lag >= T * 1e3]) < 0.03)
    assert r[lag == 5.0][0] == pytest.approx(0.5, abs=0.03)
    # (d): Welch PSD against 2 (A^2/3) T sinc^2(fT) in the first lobe
    f, p = (np.asarray(v) for v in ax_s.get_lines()[0].get_data())
    low = f < 0.5 / T
    model = 2 * a * a / 3 * T * np.sinc(f[low] * T) ** 2
    assert np.median(np.abs(p[low] / model - 1)) < 0.15


def test_schematic_has_angle_arcs_and_clear_labels(plant, reference):
    fig = plots.paper_figure(1, data=PAPER)
    ax = fig.axes[0]
    arcs = [p for p in ax.patches if isinstance(p, matplotlib.patches.Arc)]
    assert len(arcs) == 2
    q = reference(0.0)[0]
    assert arcs[0].theta1 == pytest.approx(0.0) and arcs[0].theta2 == pytest.approx(np.degrees(q[0]))
    assert arcs[1].theta1 == pytest.approx(np.degrees(q[0]))
    assert arcs[1].theta2 == pytest.approx(np.degrees(q[0] + q[1]))
    # no label overlaps another or a link (sampled along both links, in display coordinates)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    r = canvas.get_renderer()
    boxes = [t.get_window_extent(r) for t in ax.texts if t.get_text()]
    assert len(boxes) >= 7  # L1, L2, m1, m2, q1, q2 and the values of q
    for i, b in enumerate(boxes):
        for c in boxes[i + 1:]:
            assert not b.overlaps(c)
    elbow = plant.L1 * np.array([np.cos(q[0]), np.sin(q[0])])
    tip = elbow + plant.L2 * np.array([np.cos(q.sum()), np.sin(q.sum())])
    s = np.linspace(0, 1, 200)[:, None]
    pts = np.vstack([s * elbow, elbow + s * (tip - elbow)])
    disp = ax.transData.transform(pts)
    for b in boxes:
        inside = ((disp[:, 0] > b.x0) & (disp[:, 0] < b.x1) & (disp[:, 1] > b.y0)
                  & (disp[:, 1] < b.y1))
        assert not inside.any()


def test_other_figures_label_their_axes(plant, reference):
    for fig in (arm.inertia_figure(plant, q2_band=(0.2, 0.4)),
                arm.coupling_figure(plant, reference), lmi.pole_figure({"A": [1j, -1j, -2.0]}),
                lmi.lyapunov_figure(np.arange(3.0), np.ones((3, 2)), np.zeros((3, 2)), band=0.1),
                lmi.ratio_figure(np.arange(3.0), np.ones(3), 2.0)):
        assert isinstance(fig, Figure)
        assert all(ax.get_ylabel() for ax in fig.axes) and fig.axes[-1].get_xlabel()
    assert len(arm.inertia_figure(plant).axes[0].get_lines()) == 3 + 6 + 1


def test_coupling_figure_draws_the_plant_decomposition(plant, reference):
    fig = arm.coupling_figure(plant, reference, duration=10.0)
    t = np.linspace(0.0, 10.0, 2001)
    parts = plant.coupling_torque(*reference(t))
    for i, ax in enumerate(fig.axes):
        d_line = [ln for ln in ax.get_lines() if "coupling, eq. 4" in ln.get_label()]
        assert len(d_line) == 1
        np.testing.assert_array_equal(d_line[0].get_ydata(), parts["d"][:, i])


def test_errors_name_the_argument(batch, plant, reference, scenarios):
    with pytest.raises(InputError, match="link must be 1 or 2, got 3"):
        plots.tracking_figure(batch, "noise", 3)
    with pytest.raises(InputError, match="number must be one of"):
        plots.paper_figure(9, batch, data=PAPER)
    with pytest.raises(InputError, match="needs result"):
        plots.paper_figure(2, data=PAPER)
    with pytest.raises(InputError, match="no row of scenario 'windy'"):
        plots.tracking_figure(batch, "windy", 1)
    with pytest.raises(InputError, match="has no noise"):
        plots.noise_figure(scenarios["nominal"])
    with pytest.raises(InputError, match="signal must be one of"):
        plots.noise_figure(scenarios["noise"], signal="q3")
    with pytest.raises(InputError, match=r"zoom must be in \(0, duration = 200\]"):
        plots.noise_figure(scenarios["noise"], zoom=0.0)
    with pytest.raises(InputError, match="q must have shape"):
        plots.schematic_figure(plant, reference, q=[1.0, 2.0, 3.0])


def test_no_recorded_trajectories_is_an_error():
    r = paper_batch(PAPER, record_every=0)
    with pytest.raises(InputError, match="no recorded trajectories"):
        plots.tracking_figure(r, "noise", 1)


def test_save_figure_png_300_dpi_pdf_vector_and_reproducible(plant, reference, tmp_path):
    fig = plots.paper_figure(1, data=PAPER)
    png = style.save_figure(fig, tmp_path / "a.png")
    with Image.open(io.BytesIO(png.read_bytes())) as im:
        w, h = im.size
        dpi = im.info["dpi"]
    assert dpi == pytest.approx((300, 300), abs=0.01)
    assert (w, h) == (round(fig.get_figwidth() * 300), round(fig.get_figheight() * 300))
    pdf = style.save_figure(fig, tmp_path / "a.pdf")
    data = pdf.read_bytes()
    assert data.startswith(b"%PDF") and b"CreationDate" not in data
    # reruns write the same bytes (no timestamps), and nothing but the targets is left behind
    assert style.save_figure(fig, tmp_path / "b.pdf").read_bytes() == data
    assert style.save_figure(fig, tmp_path / "b.png").read_bytes() == png.read_bytes()
    assert sorted(os.listdir(tmp_path)) == ["a.pdf", "a.png", "b.pdf", "b.png"]
    with pytest.raises(InputError, match=r"figure format must be \.png, \.pdf or \.svg, got '\.jpg'"):
        style.save_figure(fig, tmp_path / "a.jpg")
    with pytest.raises(OutputError, match="missing"):
        style.save_figure(fig, tmp_path / "missing" / "a.png")


def test_save_paper_figures_order_and_formats(batch, tmp_path):
    paths = plots.save_paper_figures(batch, tmp_path / "figures", data=PAPER, numbers=[6, 1],
                                     formats=("svg",))
    assert [p.name for p in paths] == ["fig06_noise_signal.svg", "fig01_schematic.svg"]
    assert all(p.read_bytes().lstrip().startswith(b"<?xml") for p in paths)


def test_figures_step_is_registered():
    from ptsmc.audit import reproduce

    assert reproduce.figures_step in reproduce.STEPS
    assert reproduce.STEP_OUTPUTS[reproduce.figures_step] == [
        f"figures/{spec.stem}.{ext}" for spec in PAPER_FIGURES.values()
        for ext in ("png", "pdf")]


def test_arm_animation_frames_follow_the_simulation(batch, plant):
    row = batch.index("proposed", "nominal")
    anim = arm.arm_animation(plant, batch, row=row, frames=5, t_end=2.0)
    fig = anim._fig
    ax = fig.axes[0]
    link = [ln for ln in ax.get_lines() if ln.get_label() == "simulated $q(t)$"][0]
    anim._func(4)  # the last frame: t = 2 s
    k = int(np.searchsorted(batch.t, 2.0))
    q1, q2 = batch.q[row, k]
    x, y = link.get_data()
    np.testing.assert_allclose(x, [0.0, plant.L1 * np.cos(q1), plant.L1 * np.cos(q1)
                                   + plant.L2 * np.cos(q1 + q2)])
    np.testing.assert_allclose(y, [0.0, plant.L1 * np.sin(q1), plant.L1 * np.sin(q1)
                                   + plant.L2 * np.sin(q1 + q2)])
    assert "t = 2.00 s" in [t.get_text() for t in ax.texts]
    html = anim.to_jshtml()
    assert html.count('"data:image/png;base64,') == 5
    # readable in the book: at least 100 dpi and 480 px wide
    assert fig.dpi >= 100 and fig.get_figwidth() * fig.dpi >= 480
    import base64

    frame = html.split('"data:image/png;base64,', 2)[1].split('"', 1)[0].replace("\\n", "")
    with Image.open(io.BytesIO(base64.b64decode(frame))) as im:
        assert im.size[0] >= 480
    # the legend is outside the axes, where the arm cannot be
    FigureCanvasAgg(fig).draw()
    legend_box = fig.legends[0].get_window_extent()
    assert not legend_box.overlaps(ax.get_window_extent())


@pytest.mark.parametrize("kw, match", [({"row": 16}, r"row must be an index in \[0, 16\)"),
                                       ({"frames": 1}, r"frames must be an integer in \[2, 200\]"),
                                       ({"dpi": 72}, r"dpi must be an integer in \[100, 200\]"),
                                       ({"t_end": 6.0}, r"t_end must be in \(0, 5\] s")])
def test_arm_animation_bad_input(batch, plant, kw, match):
    with pytest.raises(InputError, match=match):
        arm.arm_animation(plant, batch, **kw)


def test_arm_animation_needs_recorded_trajectories(plant, proposed_row):
    from ptsmc.simulation.simulate import simulate
    metrics_only = simulate(proposed_row, duration=0.01, record_every=0)
    with pytest.raises(InputError, match=mentions("no recorded trajectories", "record_every >= 1")):
        arm.arm_animation(plant, metrics_only)


def test_the_rate_tradeoff_figure_names_what_its_study_lacks():
    from ptsmc.figures.design import rate_tradeoff_figure
    with pytest.raises(InputError, match=mentions("study", "rate_tradeoff", "rates, phi")):
        rate_tradeoff_figure({"design": None, "base": None, "set_by_phi": None})


@pytest.mark.parametrize("joint, exc", [(0, InputError), (3, InputError), (True, InputTypeError),
                                        (2.0, InputTypeError)], ids=["0", "3", "bool", "float"])
def test_the_limit_cycle_figure_names_a_bad_prediction_joint(joint, exc):
    from ptsmc.figures.digital import limit_cycle_figure
    with pytest.raises(exc, match=mentions("prediction_joint", "1 or 2", repr(joint))):
        limit_cycle_figure(None, (1.0, 2.0), (5.0, 5.0), prediction_joint=joint)
