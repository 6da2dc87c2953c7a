"""ptsmc.reproduce: the section 6 batch and every artefact the one command writes."""

import json

import numpy as np
import pytest

from ptsmc import reproduce as rp
from ptsmc.analysis.verify import check_certificate


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    root = tmp_path_factory.mktemp("repro")
    return root, rp.reproduce(out=root, quiet=True)


def test_paper_batch_is_four_by_four():
    res = rp.paper_batch(record_every=0)
    labels = [r.label for r in res.rows]
    assert len(labels) == 16 == len(set(labels))
    assert {r.controller.name for r in res.rows} == set(rp.COMPARED)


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
    assert "kp_from_lmi: REFUTED" in text and "h_satisfies_18: PARTLY SUPPORTED" in text
    assert "not checked" not in text.split("summary:")[0]
    assert text.rstrip().splitlines()[-1].startswith("summary:")
