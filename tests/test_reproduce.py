"""ptsmc.reproduce: the section 6 batch and every artefact the one command writes."""

import json

import numpy as np
import pytest

from ptsmc.analysis.verify import check_certificate
from ptsmc.control.controllers import COMPARED
from ptsmc.teaching import plots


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


def test_lmi_summary_is_a_rechecked_certificate(written):
    root, _ = written
    out = json.loads((root / "data" / "results" / "lmi.json").read_text())
    assert out["paper"]["status"] == "infeasible" and out["paper"]["beta"] is None
    d = out["design"]
    assert d["channel"] == "acceleration"
    # re-check the stored certificate (channel B = [0; I]) independently of the solver
    chk = check_certificate(np.array(d["A"]), np.array(d["P"]), d["gamma"], B=np.array(d["B"]))
    assert chk.ok and d["lmi_max_eig"] < 0 and d["hurwitz"] is True


def test_claims_ledger_checks_the_lmi_and_condition_18(written):
    root, _ = written
    text = (root / "data" / "results" / "claims.txt").read_text()
    assert "kp_from_lmi: REFUTED" in text and "h_satisfies_18: REFUTED" in text
    assert "h_reaches: REFUTED" in text and "(holds in " in text
    assert "not checked" not in text.split("summary:")[0]
    assert text.rstrip().splitlines()[-1].startswith("summary:")


def test_reproduce_outside_a_checkout_needs_out(monkeypatch):
    """An installed ptsmc has no repository to write into: reproduce asks for --out."""
    from ptsmc import reproduce as rp
    from ptsmc.errors import OutputError

    monkeypatch.setattr(rp, "source_checkout", lambda: None)
    with pytest.raises(OutputError, match=r"give the folder .* \(reproduce --out DIR\)"):
        rp.reproduce(quiet=True)


def test_source_checkout_is_this_repository():
    from pathlib import Path

    from ptsmc import reproduce as rp

    root = rp.source_checkout()
    assert root == Path(__file__).resolve().parent.parent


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
    assert names == sorted(f"{s.stem}.{ext}" for s in plots.PAPER_FIGURES.values()
                           for ext in plots.FIGURE_FORMATS)
    assert len(names) == 16 and "fig02_uncertainty_link1.pdf" in names
    for p in paths:
        head = p.read_bytes()[:8]
        assert head == b"\x89PNG\r\n\x1a\n" if p.suffix == ".png" else head.startswith(b"%PDF")
