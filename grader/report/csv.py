"""``grades.csv``: one row per learner and notebook.

Columns: ``submission``, ``total``, ``max``, then one column per question (named
after its function, in notebook order then suite order; empty where the
row's notebook has no such question), then ``notebook`` and ``error``.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path

from grader.report.text import number
from grader.results import SubmissionResult


def question_columns(results: Sequence[SubmissionResult]) -> list[str]:
    """Every question of the results, by notebook, in each suite's order."""
    columns: dict[str, None] = {}
    for result in sorted(results, key=lambda r: r.notebook or "~"):
        for question in result.questions:
            columns.setdefault(question.question, None)
    return list(columns)


def rows(results: Sequence[SubmissionResult]) -> list[list[str]]:
    """The table as text cells, header first."""
    columns = question_columns(results)
    table = [["submission", "total", "max", *columns, "notebook", "error"]]
    for result in results:
        scores = {q.question: number(q.score) for q in result.questions}
        table.append(
            [
                result.submission,
                number(result.total),
                number(result.max) if result.questions else "",
                *(scores.get(c, "") for c in columns),
                result.notebook or "",
                result.error or "",
            ]
        )
    return table


def write(results: Sequence[SubmissionResult], path: str | Path) -> None:
    with open(path, "w", newline="", encoding="utf-8") as file:
        csv.writer(file, lineterminator="\n").writerows(rows(results))
