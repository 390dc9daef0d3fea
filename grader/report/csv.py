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

import bisect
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


def header(columns: Sequence[str], ids: dict[str, str] | None = None) -> list[str]:
    """The first row: with ``ids`` (a roster), an ``id`` column after ``submission``."""
    first = ["submission", "id"] if ids is not None else ["submission"]
    return [*first, "total", "max", *columns, "notebook", "error", "sandbox"]


def row(
    result: SubmissionResult, columns: Sequence[str], ids: dict[str, str] | None = None
) -> list[str]:
    """One result's row as text cells, its scores under ``columns``."""
    scores = {q.question: number(q.score) for q in result.questions}
    name = [text_cell(result.submission)]
    if ids is not None:
        name.append(text_cell(ids.get(result.submission, "")))
    return [
        *name,
        number(result.total),
        number(result.max) if result.questions else "",
        *(scores.get(c, "") for c in columns),
        text_cell(result.notebook or ""),
        text_cell(result.error or ""),
        result.isolation,
    ]


def rows(results: Sequence[SubmissionResult], ids: dict[str, str] | None = None) -> list[list[str]]:
    """The table as text cells, header first; with ``ids`` (a roster), an ``id`` column."""
    columns = question_columns(results)
    return [header(columns, ids), *(row(result, columns, ids) for result in results)]


class Gradebook:
    """The file's content built up one result at a time, for a batch that rewrites it after each.

    :meth:`text` is what :func:`text` gives for the results added so far (in the
    order of their indices) followed by ``extra``, without working out the rows
    of earlier results again: each result's line is kept until the columns change,
    and the columns are worked out from each notebook's distinct question lists.

    Examples
    --------
    >>> from grader.results import SubmissionResult
    >>> book = Gradebook()
    >>> book.add(1, SubmissionResult("bo", error="unreadable"))
    >>> book.add(0, SubmissionResult("ann"))
    >>> book.text() == text([SubmissionResult("ann"), SubmissionResult("bo", error="unreadable")])
    True
    """

    def __init__(self, ids: dict[str, str] | None = None) -> None:
        self.ids = ids
        self._results: dict[int, SubmissionResult] = {}
        self._order: list[int] = []
        # Per notebook (as question_columns sorts them), each distinct question list and
        # the first index that has it: the columns follow from these alone.
        self._firsts: dict[str, dict[tuple[str, ...], int]] = {}
        self._columns: list[str] | None = None
        self._lines: dict[int, str] = {}

    def add(self, index: int, result: SubmissionResult) -> None:
        """Add (or replace) the result at ``index``."""
        if index not in self._results:
            bisect.insort(self._order, index)
        self._results[index] = result
        self._lines.pop(index, None)
        names = tuple(q.question for q in result.questions)
        if names:
            firsts = self._firsts.setdefault(result.notebook or "~", {})
            if index < firsts.get(names, index + 1):
                firsts[names] = index

    def columns(self) -> list[str]:
        """What :func:`question_columns` gives for the results added so far."""
        columns: dict[str, None] = {}
        for key in sorted(self._firsts):
            for names in sorted(self._firsts[key], key=self._firsts[key].__getitem__):
                for name in names:
                    columns.setdefault(name, None)
        return list(columns)

    def text(self, extra: Sequence[SubmissionResult] = ()) -> str:
        """The file: the results added so far, then ``extra`` (rows without questions)."""
        if any(result.questions for result in extra):
            raise ValueError("extra must be rows without questions (roster rows)")
        columns = self.columns()
        if columns != self._columns:
            self._columns, self._lines = columns, {}
        lines = [_csv([header(columns, self.ids)])]
        for index in self._order:
            line = self._lines.get(index)
            if line is None:
                line = self._lines[index] = _csv([row(self._results[index], columns, self.ids)])
            lines.append(line)
        lines.append(_csv([row(result, columns, self.ids) for result in extra]))
        return "".join(lines)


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
