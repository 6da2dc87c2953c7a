r"""Grade the student edition end to end, as an instructor and a student would (CI runs it).

    python course/grading_check.py EDITION_DIR [--work DIR]

``EDITION_DIR`` is what ``python -m ptsmc student-edition --out EDITION_DIR`` wrote. For every
autograder of it (``autograder/<notebook>/<notebook>-autograder.zip``) the check runs otter-grader's
``otter run`` (its own function, ``otter.run.main``, in one process per autograder) on

- the solutions notebook (``autograder/<notebook>/<notebook>.ipynb``): every question full marks;
- the untouched student notebook (``student/<notebook>.ipynb``): every question 0, the grader
  does not crash, each question's message says "fill in the cell above" or "not written yet";
- planted wrong submissions (:data:`PLANTED`: the solutions with realistic mistakes, a sign
  error, a wrong shape, a unit slip, a missing term, a function that only works for the
  notebook's inputs): each planted question loses its marks, or the hidden test's share of them,
  with the checker's hint for that mistake in its message, every other question keeps full
  marks, so the total is partial;

and checks that each grading report (the results' ``output``) lists the manual questions as
pending. Then, as a student, it runs each untouched student notebook, renamed and moved to
another folder, in a fresh kernel (nbclient): the first cell finds the notebook, and every error
a cell shows is a checker's one line ("fill in the cell above", "not written yet"), never a
Python error about ``...``. Exit status 0 when everything holds; one line per check.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

#: the planted submissions: notebook -> submissions, each a list of
#: (question, text in the solutions notebook, its replacement, hint the checker must give,
#: fraction of the question's points kept)
PLANTED = {
    "07_exercises": [
        [("ex1", "    inside = [k * math.pi for k in (-1, 0, 1) if q2_lo <= k * math.pi <= q2_hi]",
          "    inside = []", "that is the value at an end of the range", 0.0),
         ("ex3", "    return np.block([[Z, I2], [-np.diag(kp), Z]])",
          "    return np.block([[Z, I2], [-np.diag(kp), Z]])[:2]",
          "should have shape (4, 4), got shape (2, 4)", 0.0),
         ("ex5", "    rhs = m_up * (c * np.abs(traj.de) + np.abs(traj.ddqd) + coupling / m_lo)",
          "    rhs = c * np.abs(traj.de) + np.abs(traj.ddqd) + coupling / m_lo",
          "the whole bracket of (18) is multiplied by m_ii^+", 0.0),
         ("ex7", "    return Mv + model.coriolis(q, dq) + model.friction(dq)",
          "    return Mv + model.friction(dq)",
          "the Coriolis/centrifugal term N(q, q') of the model is missing", 0.0)],
        [("ex1", "    return {key: (float(M_lo[ij]), float(M_hi[ij])) for key, ij in entries.items()}",
          "    return {\"m11\": (2.0, 3.44), \"m12\": (0.08, 0.8), \"m22\": (0.32, 0.32)}",
          "is not right (got 2) -- M is affine in cos q2", 0.5),
         ("ex2", "    e = np.asarray(qd) - np.asarray(q)      # eq. (5)\n"
                 "    de = np.asarray(dqd) - np.asarray(dq)   # eq. (6)",
          "    e = np.asarray(q) - np.asarray(qd)      # eq. (5)\n"
          "    de = np.asarray(dq) - np.asarray(dqd)   # eq. (6)",
          "the sign is flipped", 0.0),
         ("ex4", "    gamma = np.linalg.eigvalsh(Q).min() / (2 * np.linalg.eigvalsh(P_value).max())",
          "    gamma = np.linalg.eigvalsh(Q).min() / np.linalg.eigvalsh(P_value).max()",
          "eq. (35) has a factor 2 in the denominator", 0.0),
         ("ex6", "rms_choice = rms_all[phis.index(phi_choice)]  # SOLUTION",
          "rms_choice = 1e3 * rms_all[phis.index(phi_choice)]  # SOLUTION",
          "that is the RMS error in mrad", 0.0)],
    ],
    "08_digital_implementation": [
        [("ex8", "    return 1 / lo\n", "    return lo\n", "not the period in s", 0.0)],
        [("ex8", "    kp, h, c = (np.asarray(gains[k], float) for k in (\"kp\", \"h\", \"c\"))",
          "    gains = EX8_GAINS\n"
          "    kp, h, c = (np.asarray(gains[k], float) for k in (\"kp\", \"h\", \"c\"))",
          "that is the rate of EX8_GAINS", 0.5)],
    ],
}

#: what a blank answer's message says
_BLANK = re.compile(r"fill in the cell above|is not written yet")

_GRADE = """
import sys
from otter.run import main
for submission, out in zip(sys.argv[2::2], sys.argv[3::2]):
    main(submission, autograder=sys.argv[1], output_dir=out, no_logo=True)
"""


def _plant(solutions: Path, target: Path, mistakes) -> None:
    """Write the solutions notebook with each (find -> replace) of ``mistakes`` applied once."""
    import nbformat

    nb = nbformat.read(solutions, as_version=4)
    for q, find, replace, _hint, _kept in mistakes:
        hits = [c for c in nb.cells if c.cell_type == "code" and find in c.source]
        if len(hits) != 1:
            raise SystemExit(f"{solutions.name}: the planted mistake of {q} expects one cell with "
                             f"{find.strip()!r}, found {len(hits)}")
        hits[0].source = hits[0].source.replace(find, replace, 1)
    target.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, target)


def _otter_run(zip_path: Path, submissions: dict[str, Path], work: Path) -> dict:
    """Grade the submissions with otter run in one process; their results.json, by key."""
    args, outs = [], {}
    for key, sub in submissions.items():
        outs[key] = work / f"{key}-results"
        outs[key].mkdir(parents=True)
        args += [str(sub), str(outs[key])]
    proc = subprocess.run([sys.executable, "-c", _GRADE, str(zip_path), *args],
                          capture_output=True, text=True, cwd=work, timeout=1800)
    if proc.returncode != 0:
        raise SystemExit(f"otter run on {zip_path.name} failed: {proc.stderr.strip()[-2000:]}")
    return {key: json.loads((out / "results.json").read_text()) for key, out in outs.items()}


def _questions(results: dict) -> dict:
    return {t["name"]: t for t in results["tests"] if "max_score" in t}


def _manual(autograder: Path) -> dict[str, float]:
    config = json.loads((autograder / "otter_config.json").read_text())
    for plugin in config.get("plugins", []):
        if isinstance(plugin, dict) and "ptsmc_course.otter_plugin.GradingReport" in plugin:
            return plugin["ptsmc_course.otter_plugin.GradingReport"].get("manual", {})
    raise SystemExit(f"{autograder}: otter_config.json lists no GradingReport plugin")


def check_grading(edition: Path, work: Path) -> list[str]:
    """Run every autograder on its three kinds of submissions; return the problems found."""
    problems, done = [], []
    autograders = sorted(p for p in (edition / "autograder").iterdir() if p.is_dir())
    if not autograders:
        return [f"no autograder in {edition / 'autograder'}"]
    for auto in autograders:
        stem = auto.name
        zip_path = auto / f"{stem}-autograder.zip"
        solutions = auto / f"{stem}.ipynb"
        here = work / stem
        subs = {"solutions": solutions, "student": edition / "student" / f"{stem}.ipynb"}
        planted = PLANTED.get(stem, [])
        if not planted:
            problems.append(f"{stem}: no planted submission in PLANTED")
        for k, mistakes in enumerate(planted):
            subs[f"planted{k + 1}"] = here / f"planted{k + 1}" / f"{stem}.ipynb"
            _plant(solutions, subs[f"planted{k + 1}"], mistakes)
        results = _otter_run(zip_path, subs, here)
        manual = _manual(auto)
        for key, res in results.items():
            report = res.get("output", "")
            for name, pts in manual.items():
                if not re.search(rf"^{re.escape(name)}\s+pending / {pts:g}\b", report, re.M):
                    problems.append(f"{stem} {key}: the report does not list {name} as pending")
        qs = _questions(results["solutions"])
        for name, t in qs.items():
            if t["score"] != t["max_score"] or t["max_score"] <= 0:
                problems.append(f"{stem} solutions: {name} {t['score']} / {t['max_score']}")
        for name, t in _questions(results["student"]).items():
            if t["score"] != 0:
                problems.append(f"{stem} student: {name} {t['score']} / {t['max_score']}, not 0")
            if not _BLANK.search(t.get("output", "")):
                problems.append(f"{stem} student: {name} does not say 'fill in' / 'not written'")
        for k, mistakes in enumerate(planted):
            got = _questions(results[f"planted{k + 1}"])
            hit = {q: (hint, kept) for q, _f, _r, hint, kept in mistakes}
            total = sum(t["score"] for t in got.values())
            possible = sum(t["max_score"] for t in got.values())
            want = possible - sum((1 - kept) * got[q]["max_score"] for q, (_h, kept) in hit.items()
                                  if q in got)
            if total != want or total >= possible:
                problems.append(f"{stem} planted{k + 1}: total {total} / {possible}, expected "
                                f"{want:g}")
            for name, t in got.items():
                if name in hit:
                    hint, kept = hit[name]
                    if t["score"] != kept * t["max_score"]:
                        problems.append(f"{stem} planted{k + 1}: {name} {t['score']} / "
                                        f"{t['max_score']}, expected {kept * t['max_score']:g}")
                    if hint not in t.get("output", ""):
                        problems.append(f"{stem} planted{k + 1}: {name} lacks the hint {hint!r}")
                    if "should be" in t.get("output", ""):
                        problems.append(f"{stem} planted{k + 1}: {name} shows an expected value")
                elif t["score"] != t["max_score"]:
                    problems.append(f"{stem} planted{k + 1}: {name} {t['score']} / "
                                    f"{t['max_score']} (not planted)")
        done.append(f"{stem}: solutions, student and {len(planted)} planted submission(s) graded")
    for line in done:
        print(line)
    return problems


def check_student_side(edition: Path, work: Path) -> list[str]:
    """Run each untouched student notebook renamed in another folder; return the problems."""
    import nbformat
    from nbclient import NotebookClient

    problems = []
    for auto in sorted(p for p in (edition / "autograder").iterdir() if p.is_dir()):
        stem = auto.name
        folder = work / "student-side" / stem / "moved"
        folder.mkdir(parents=True)
        path = folder / f"my copy of {stem}.ipynb"
        path.write_bytes((edition / "student" / f"{stem}.ipynb").read_bytes())
        nb = nbformat.read(path, as_version=4)
        NotebookClient(nb, timeout=600, allow_errors=True, kernel_name="python3",
                       resources={"metadata": {"path": str(folder)}}).execute()
        errors = [(i, o) for i, c in enumerate(nb.cells) if c.cell_type == "code"
                  for o in c.get("outputs", []) if o.get("output_type") == "error"]
        for i, o in errors:
            if o.get("ename") != "ExerciseError" or not _BLANK.search(o.get("evalue", "")):
                problems.append(f"{stem} (renamed, moved): cell {i} raised {o.get('ename')}: "
                                f"{o.get('evalue', '')[:120]}")
        checks = [c for c in nb.cells if c.cell_type == "code" and "grader.check(" in c.source]
        for c in checks:
            text = "".join(str(o.get("data", {}).get("text/plain", "")) + o.get("text", "")
                           for o in c.get("outputs", []))
            if not _BLANK.search(text):
                problems.append(f"{stem} (renamed, moved): {c.source.strip()} shows no "
                                f"'fill in' / 'not written' message: {text[:120]!r}")
        print(f"{stem}: the student notebook, renamed and moved, ran: {len(checks)} check(s), "
              f"{len(errors)} one-line message(s) from unanswered cells")
    return problems


def main(argv=None) -> int:
    """Run both checks on an edition folder; print one line per check; return the exit status."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("edition", type=Path, help="the folder student-edition wrote")
    p.add_argument("--work", type=Path, default=None, help="scratch folder (default: a temporary one)")
    args = p.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="ptsmc-grading-") as tmp:
        work = args.work or Path(tmp)
        problems = check_grading(args.edition.resolve(), work.resolve())
        problems += check_student_side(args.edition.resolve(), work.resolve())
    for line in problems:
        print(f"FAIL {line}")
    print("grading check passed" if not problems else f"{len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
