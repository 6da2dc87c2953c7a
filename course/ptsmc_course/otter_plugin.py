"""The grading report of the course's autograders: an otter-grader plugin.

``python -m ptsmc student-edition`` lists :class:`GradingReport` in every autograder's
``otter_config.json`` (with the notebook's manual questions and their points), and turns otter's
own summary off (``print_summary: false``): that summary shows a "Public Tests" row without a score
(Gradescope's summary of the public tests) and "No log found with which to verify student scores"
(a notebook submission never has otter's log), and it counts only the autograded points. What
``otter run`` prints instead, one table per submission::

    07_exercises: 11 of 15 autograded points; 3 points graded by hand, pending
    question  points        first failing check
    ex1       2 / 2
    ex2       0 / 2         Exercise 2: tau from proposed_torque ... -- the sign is flipped ...
    ex3_why   pending / 1   graded by hand (the course guide's rubric)

The same lines go into ``results.json`` as its top-level ``output`` (what Gradescope shows above
the questions). The plugin runs where otter grades (``otter run``, Gradescope); it imports otter,
which the course installs.
"""

from __future__ import annotations

import re

from otter.plugins import AbstractOtterPlugin

__all__ = ["GradingReport", "report_lines"]

#: the one-line messages of the exercise checkers (``ptsmc_course.exercises.feedback``)
_MESSAGE = re.compile(r"(Exercise \d+: .*)")


def _first_failure(test_file) -> str:
    """Return the first checker message of a question's failing test cases (one line), or ''."""
    for tcr in test_file.test_case_results:
        if tcr.passed:
            continue
        lines = [ln.strip() for ln in (tcr.message or "").splitlines() if ln.strip()]
        for line in reversed(lines):
            m = _MESSAGE.search(line)
            if m:
                return m.group(1)
        return lines[-1] if lines else "failed"
    return ""


def _points(x: float) -> str:
    return f"{x:g}"


def report_lines(assignment: str, results, manual: dict[str, float]) -> list[str]:
    """Return the report of one graded submission: a head line, then one line per question.

    Parameters
    ----------
    assignment : str
        The assignment's name (the notebook's stem).
    results : otter.test_files.GradingResults
        otter's results of the autograded questions.
    manual : dict
        Manual question name -> points.

    Returns
    -------
    list of str
    """
    got, possible = float(results.total), float(results.possible)
    pending = sum(manual.values())
    head = f"{assignment}: {_points(got)} of {_points(possible)} autograded points"
    if manual:
        head += f"; {_points(pending)} point{'s' if pending != 1 else ''} graded by hand, pending"
    rows = []
    for name in results.test_files:
        tf = results.get_result(name)
        rows.append((name, f"{_points(tf.score)} / {_points(tf.possible)}", _first_failure(tf)))
    for name, pts in manual.items():
        rows.append((name, f"pending / {_points(pts)}", "graded by hand (the course guide's rubric)"))
    wn = max(len("question"), *(len(r[0]) for r in rows)) + 2
    wp = max(len("points"), *(len(r[1]) for r in rows)) + 2
    lines = [head, f"{'question':<{wn}}{'points':<{wp}}first failing check"]
    lines += [f"{n:<{wn}}{p:<{wp}}{m}".rstrip() for n, p, m in rows]
    return lines


class GradingReport(AbstractOtterPlugin):
    """otter plugin: the per-question report, manual questions as pending (see the module).

    Configuration (``otter_config.json``): ``{"ptsmc_course.otter_plugin.GradingReport":
    {"assignment": "07_exercises", "manual": {"ex3_why": 1, ...}}}``.
    """

    def after_grading(self, results):
        """Keep the results and put the report into their top-level output.

        Parameters
        ----------
        results : otter.test_files.GradingResults
        """
        config = self.plugin_config or {}
        self._lines = report_lines(str(config.get("assignment", "assignment")), results,
                                   {str(k): float(v) for k, v in config.get("manual", {}).items()})
        results.set_output("\n".join(self._lines))

    def generate_report(self) -> str:
        """Return the report printed by ``otter run`` after grading.

        Returns
        -------
        str
        """
        return "\n".join(getattr(self, "_lines", []))
