"""Gradescope's ``results.json``: one test per case, hidden cases shown after publishing."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from grader.report.text import number
from grader.results import CaseResult, SubmissionResult

HIDDEN = "after_published"


def _output(case: CaseResult) -> str:
    if case.passed:
        return f"{case.input}: passed" if case.input else "passed"
    lines = [case.message]
    if case.input:
        lines.insert(0, case.input)
    if case.expected is not None:
        lines.append(f"expected: {case.expected}")
    if case.got is not None:
        lines.append(f"got: {case.got}")
    return "\n".join(lines)


def results(
    submissions: Sequence[SubmissionResult], *, seconds: float | None = None
) -> dict[str, Any]:
    """The results.json content for the notebooks of one Gradescope submission."""
    tests = []
    summary = []
    several = len(submissions) > 1
    for result in submissions:
        prefix = f"{result.notebook}: " if several and result.notebook else ""
        summary.append(
            f"{result.notebook or result.path}: {number(result.total)} / {number(result.max)}"
        )
        if result.error:
            summary.append(f"  error: {result.error}")
        summary += [f"  warning: {w}" for w in result.warnings]
        for case in result.cases:
            tests.append(
                {
                    "name": f"{prefix}{case.question}: {case.case}",
                    "score": round(case.points, 6),
                    "max_score": round(case.max_points, 6),
                    "status": "passed" if case.passed else "failed",
                    "output": _output(case),
                    "visibility": "visible" if case.public else HIDDEN,
                }
            )
    if not submissions:
        summary.append("no notebook (.ipynb) was found in the submission")
    data: dict[str, Any] = {
        "score": round(sum(r.total for r in submissions), 6),
        "output": "\n".join(summary),
        "visibility": "visible",
        "stdout_visibility": "hidden",
        "tests": tests,
    }
    if seconds is not None:
        data["execution_time"] = round(seconds, 3)
    return data


def write(
    submissions: Sequence[SubmissionResult], path: str | Path, *, seconds: float | None = None
) -> None:
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(json.dumps(results(submissions, seconds=seconds), indent=1) + "\n")
