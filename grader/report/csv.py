"""``grades.csv``: one row per learner and notebook.

Columns: ``submission``, ``total``, ``max``, then one column per question (named
after its function, in notebook order then suite order; empty where the
row's notebook has no such question), then ``notebook``, ``error`` and
``sandbox``: the wall the learner's code ran behind and what held
(``fallback (uid, no_new_privs, landlock v7, seccomp, ..., rlimits)``).

Names and messages come from learners, so no text cell can become a formula
in a spreadsheet: a cell that starts with ``=``, ``+``, ``-``, ``@``, a tab or a
carriage return (OWASP's CSV-injection list) is written with a leading ``'``.
"""

from __future__ import annotations

import csv
import io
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


_FORMULA_START = ("=", "+", "-", "@", "\t", "\r")


def text_cell(value: str) -> str:
    """A text cell no spreadsheet evaluates.

    Examples
    --------
    >>> text_cell("=HYPERLINK(1)"), text_cell("alice"), text_cell("-1")
    ("'=HYPERLINK(1)", 'alice', "'-1")
    """
    return "'" + value if value.startswith(_FORMULA_START) else value


def rows(results: Sequence[SubmissionResult], ids: dict[str, str] | None = None) -> list[list[str]]:
    """The table as text cells, header first; with ``ids`` (a roster), an ``id`` column."""
    columns = question_columns(results)
    first = ["submission", "id"] if ids is not None else ["submission"]
    table = [[*first, "total", "max", *columns, "notebook", "error", "sandbox"]]
    for result in results:
        scores = {q.question: number(q.score) for q in result.questions}
        name = [text_cell(result.submission)]
        if ids is not None:
            name.append(text_cell(ids.get(result.submission, "")))
        table.append(
            [
                *name,
                number(result.total),
                number(result.max) if result.questions else "",
                *(scores.get(c, "") for c in columns),
                text_cell(result.notebook or ""),
                text_cell(result.error or ""),
                result.isolation,
            ]
        )
    return table


def _csv(table: list[list[str]]) -> str:
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerows(table)
    return buffer.getvalue()


def text(results: Sequence[SubmissionResult], ids: dict[str, str] | None = None) -> str:
    """The whole file's content."""
    return _csv(rows(results, ids))


def lms_text(results: Sequence[SubmissionResult], ids: dict[str, str] | None = None) -> str:
    """One row per learner for an LMS: ``learner``, ``id``, ``total``, ``max`` over notebooks.

    Examples
    --------
    >>> from grader.results import SubmissionResult
    >>> print(lms_text([SubmissionResult("ann"), SubmissionResult("=bo")], {"ann": "17"}))
    learner,id,total,max
    '=bo,,0,0
    ann,17,0,0
    <BLANKLINE>
    """
    totals: dict[str, list[float]] = {}
    for result in results:
        entry = totals.setdefault(result.submission, [0.0, 0.0])
        entry[0] += result.total
        entry[1] += result.max
    table = [["learner", "id", "total", "max"]]
    for learner, (total, maximum) in sorted(totals.items()):
        found = (ids or {}).get(learner, "")
        table.append([text_cell(learner), text_cell(found), number(total), number(maximum)])
    return _csv(table)


def write(results: Sequence[SubmissionResult], path: str | Path) -> None:
    Path(path).write_text(text(results), encoding="utf-8", newline="")
