"""HTML feedback: a table per question (input, expected, got, pass) and pictures."""

from __future__ import annotations

import html
from collections.abc import Sequence

from grader.report import answers
from grader.report.text import number, points_and_cases
from grader.results import CaseResult, QuestionResult, SubmissionResult

STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em; color: #222; }
table.grader { border-collapse: collapse; margin: 0.5em 0 1.5em; }
table.grader th, table.grader td { border: 1px solid #ccc; padding: 4px 8px; vertical-align: top;
  text-align: left; }
table.grader th { background: #f3f3f3; }
table.grader pre { margin: 0; font-size: 90%; white-space: pre; overflow-x: auto; max-width: 36em; }
table.grader td.verdict { white-space: nowrap; }
.grader-message { color: #cf222e; margin-top: 4px; }
tr.pass td.verdict { color: #1a7f37; font-weight: bold; }
tr.fail td.verdict { color: #cf222e; font-weight: bold; }
figure.grader { display: inline-block; margin: 0 1em 0 0; text-align: center; }
figure.grader img { image-rendering: pixelated; border: 1px solid #ccc; max-width: 256px; }
tr.pass { background: #e6f4ea; }
tr.fail { background: #fdecea; }
.grader-warning { color: #9a6700; }
.grader-withheld { color: #666; font-style: italic; }
.grader-error { color: #cf222e; font-weight: bold; }
"""


# Inline styles, because a check() table is shown by JupyterLab without the page's <style>:
# its own rules right-align cells, stripe every other row, fix the table's layout and let a
# <pre> break anywhere ("-1." / "000000e+00"). Inline styles override all of those.
_TABLE = "border-collapse: collapse; table-layout: auto; margin: 0.5em 0 1em;"
_CELL = (
    "border: 1px solid #ccc; padding: 4px 8px; vertical-align: top; text-align: left;"
    " white-space: normal;"
)
_HEAD = _CELL + " background: #f3f3f3; font-weight: bold;"
_PRE = (
    "margin: 0; white-space: pre; word-break: normal; overflow-wrap: normal;"
    " background: transparent; font-size: 90%;"
)
_FIGURE = "display: inline-block; margin: 0 1em 0 0; text-align: center;"
_IMAGE = "image-rendering: pixelated; border: 1px solid #ccc; max-width: 256px;"
_ROW = {True: "background: #e6f4ea;", False: "background: #fdecea;"}
_VERDICT = {
    True: "color: #1a7f37; font-weight: bold; white-space: nowrap;",
    False: "color: #cf222e; font-weight: bold; white-space: nowrap;",
}


def _pre(text: str | None) -> str:
    return "" if text is None else f'<pre style="{_PRE}">{html.escape(text)}</pre>'


def _td(content: str, style: str = "", **attributes: str) -> str:
    extra = "".join(f' {key}="{value}"' for key, value in attributes.items())
    return f'<td style="{_CELL} {style}"{extra}>{content}</td>'


def _tr(passed: bool, cells: str) -> str:
    return f'<tr class="{"pass" if passed else "fail"}" style="{_ROW[passed]}">{cells}</tr>'


def _pictures(case: CaseResult) -> str:
    """The case's pictures (yours, the reference's, their difference), drawn as PNGs."""
    uris = (
        answers.images(case.images.get("expected"), case.images.get("got")) if case.images else None
    )
    if not uris:
        return ""
    labels = {"got": "yours", "expected": "reference", "difference": "difference"}
    figures = [
        f'<figure class="grader" style="{_FIGURE}"><img src="{uris[key]}" alt="{label}"'
        f' style="{_IMAGE}"><figcaption>{label}</figcaption></figure>'
        for key, label in labels.items()
        if key in uris
    ]
    return "<div>" + "".join(figures) + "</div>"


_WITHHELD = '<span class="grader-withheld">withheld (hidden case)</span>'


def question_table(result: QuestionResult, *, heading: bool = True, hidden: str = "show") -> str:
    """One question as an HTML table: case, input, expected, got, pass.

    With ``hidden="summary"`` the hidden cases show only whether they passed:
    their inputs, the reference's answers and the messages (which quote them)
    stay with the instructor, in the JSON.
    """
    rows = []
    for case in result.cases:
        passed = case.passed
        verdict = _td("✓ pass" if passed else "✗ fail", _VERDICT[passed], **{"class": "verdict"})
        if hidden == "summary" and not case.public:
            rows.append(
                _tr(
                    passed,
                    _td(f"{html.escape(case.case)} <small>(hidden)</small>")
                    + _td(_WITHHELD, colspan="3")
                    + verdict,
                )
            )
            continue
        got = _pre(case.got)
        if not passed:
            got += '<div class="grader-message" style="color: #cf222e; margin-top: 4px;">'
            got += f"{html.escape(case.message)}</div>"
            got += _pictures(case)
            if case.output:
                got += f"<details><summary>printed</summary>{_pre(case.output)}</details>"
        elif case.images:
            got += _pictures(case)
        expected = (
            _pre(case.expected)
            if case.expected is not None
            else ("" if not passed else "(matches)")
        )
        name = html.escape(case.case) + ("" if case.public else " <small>(hidden)</small>")
        rows.append(
            _tr(passed, _td(name) + _td(_pre(case.input)) + _td(expected) + _td(got) + verdict)
        )
    title = (
        f"<h3>{html.escape(result.question)}: {points_and_cases(result)}</h3>" if heading else ""
    )
    labels = ("case", "input", "expected", "got", "pass")
    head = "".join(f'<th style="{_HEAD}">{label}</th>' for label in labels)
    return (
        f'{title}<table class="grader" style="{_TABLE}"><thead><tr>{head}</tr></thead>'
        f"<tbody>{''.join(rows)}</tbody></table>"
    )


def submission_section(result: SubmissionResult, *, hidden: str = "show") -> str:
    """One notebook's part of a learner's page."""
    parts = [
        f"<h2>{html.escape(result.notebook or '?')}: {number(result.total)} / "
        f"{number(result.max)}</h2>"
    ]
    if result.sandbox and result.sandbox != "in-process":
        # Every page says which wall the learner's code ran behind; a weak one stands out.
        weak = result.sandbox != "bubblewrap"
        parts.append(
            f'<p class="grader-sandbox{" grader-warning" if weak else ""}">sandbox: '
            f"{html.escape(result.isolation)}</p>"
        )
    if result.error:
        parts.append(f'<p class="grader-error">{html.escape(result.error)}</p>')
    if result.warnings:
        items = "".join(f"<li>{html.escape(w)}</li>" for w in result.warnings)
        parts.append(f'<ul class="grader-warning">{items}</ul>')
    if result.questions:
        rows = "".join(
            f"<tr><td>{html.escape(q.question)}</td><td>{number(q.score)} / {number(q.points)}</td>"
            f"<td>{q.passed} of {len(q.cases)}</td></tr>"
            for q in result.questions
        )
        parts.append(
            '<table class="grader"><tr><th>question</th><th>points</th><th>cases passed</th></tr>'
            f"{rows}</table>"
        )
    parts += [question_table(q, hidden=hidden) for q in result.questions]
    return "\n".join(parts)


def page(name: str, results: Sequence[SubmissionResult], *, hidden: str = "show") -> str:
    """A learner's whole feedback page: every notebook of theirs that was graded.

    ``hidden`` is ``"show"`` (every case in full) or ``"summary"`` (hidden cases
    as pass or fail only), as :func:`question_table` describes.
    """
    from grader.grade import HIDDEN_CASES

    if hidden not in HIDDEN_CASES:
        raise ValueError(f"hidden must be one of {', '.join(HIDDEN_CASES)}; got {hidden!r}")
    total = sum(r.total for r in results)
    most = sum(r.max for r in results)
    body = "\n".join(submission_section(r, hidden=hidden) for r in results)
    return (
        '<!DOCTYPE html>\n<html><head><meta charset="utf-8">'
        f"<title>{html.escape(name)}: feedback</title><style>{STYLE}</style></head><body>"
        f"<h1>{html.escape(name)}: {number(total)} / {number(most)} points</h1>\n{body}\n"
        "</body></html>\n"
    )
