"""Gradescope's ``results.json``: one test per question, hidden cases kept hidden.

What a learner sees on Gradescope:

- right away, the submission's ``output``: which wall their code ran behind,
  and every *public* case in full (the same cases ``check()`` shows them);
- one test per question, worth the question's points (a whole number), its
  score ``points × passed cases / cases``. A question with hidden cases is an
  ``after_published`` test: Gradescope shows it, and the submission's total,
  only once the instructor publishes the grades. Even then its output gives
  the hidden cases as a count passed, never their inputs, answers or what the
  learner's code printed; a question with public cases only is ``visible``.

The instructor sees all of it in the run's stdout (``stdout_visibility``
hidden), which :func:`grader.gradescope.run_autograder` fills with every case.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from grader.results import CaseResult, QuestionResult, SubmissionResult

HIDDEN = "after_published"
_HIDDEN_MODES = {
    "secret": "hidden cases are drawn from the instructor's secret",
    "development": (
        "hidden cases use the grader's development seed, not a secret (tell your instructor)"
    ),
}


def _case_lines(case: CaseResult, indent: str = "  ") -> list[str]:
    mark = "✓" if case.passed else "✗"
    lines = [f"{indent}{mark} {case.case}" + (f": {case.input}" if case.input else "")]
    if not case.passed:
        lines.append(f"{indent}    {case.message}")
        if case.expected is not None:
            lines.append(f"{indent}    expected: {case.expected}")
        if case.got is not None:
            lines.append(f"{indent}    got: {case.got}")
        if case.output:
            lines.append(f"{indent}    printed: {case.output[:500]}")
    return lines


def _points(x: float) -> int | float:
    """Whole numbers as ints (Gradescope shows ``3``, not ``3.0``); others to 4 places."""
    rounded = round(x, 4)
    return int(rounded) if float(rounded).is_integer() else rounded


def _question_test(question: QuestionResult, prefix: str) -> dict[str, Any]:
    public = [c for c in question.cases if c.public]
    hidden = [c for c in question.cases if not c.public]
    lines = [line for case in public for line in _case_lines(case, "")]
    if hidden:
        passed = sum(c.passed for c in hidden)
        lines.append(f"hidden cases: {passed} of {len(hidden)} passed")
    full = question.passed == len(question.cases) and bool(question.cases)
    return {
        "name": f"{prefix}{question.question}",
        "score": _points(question.score),
        "max_score": _points(question.points),
        "status": "passed" if full else "failed",
        "output": "\n".join(lines),
        "visibility": HIDDEN if hidden else "visible",
    }


def results(
    submissions: Sequence[SubmissionResult],
    *,
    seconds: float | None = None,
    notes: Sequence[str] = (),
    hidden_mode: str | None = None,
) -> dict[str, Any]:
    """The results.json content for the notebooks of one Gradescope submission.

    Parameters
    ----------
    submissions : sequence of SubmissionResult
        The notebooks graded for this upload (one when the assignment is pinned).
    seconds : float, optional
        The run's wall time, as ``execution_time``.
    notes : sequence of str
        Lines for the learner's summary (files that were not graded, and why).
    hidden_mode : {"secret", "development"}, optional
        Where the hidden cases' inputs came from, said in the summary.
    """
    if hidden_mode is not None and hidden_mode not in _HIDDEN_MODES:
        raise ValueError(
            f"hidden_mode must be one of {', '.join(_HIDDEN_MODES)}; got {hidden_mode!r}"
        )
    tests = []
    summary = []
    walls = sorted({r.sandbox for r in submissions if r.sandbox})
    summary.append(f"sandbox: {', '.join(walls) if walls else 'none (nothing was run)'}")
    if hidden_mode is not None:
        summary.append(_HIDDEN_MODES[hidden_mode])
    several = len(submissions) > 1
    for result in submissions:
        prefix = f"{result.notebook}: " if several and result.notebook else ""
        label = result.notebook or Path(result.path or "?").name
        cases = [c for c in result.cases if c.public]
        summary.append(
            f"{label}: {sum(c.passed for c in cases)} of {len(cases)} public cases passed; "
            "the score, hidden cases included, shows once grades are published"
        )
        if result.error:
            summary.append(f"  error: {result.error}")
        summary += [f"  warning: {w}" for w in result.warnings]
        for case in cases:
            if not case.passed:
                summary += _case_lines(case, "  ")
        tests += [_question_test(q, prefix) for q in result.questions]
    summary += list(notes)
    if not submissions:
        summary.append("no notebook (.ipynb) was found in the submission")
    data: dict[str, Any] = {
        "score": _points(sum(t["score"] for t in tests)),
        "output": "\n".join(summary),
        "visibility": "visible",
        "stdout_visibility": "hidden",
        "tests": tests,
    }
    if seconds is not None:
        data["execution_time"] = round(seconds, 3)
    return data


def write(
    submissions: Sequence[SubmissionResult],
    path: str | Path,
    *,
    seconds: float | None = None,
    notes: Sequence[str] = (),
    hidden_mode: str | None = None,
) -> None:
    """Write :func:`results` as JSON to ``path`` (its folder made if need be)."""
    data = results(submissions, seconds=seconds, notes=notes, hidden_mode=hidden_mode)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(json.dumps(data, indent=1, ensure_ascii=False) + "\n")
