"""Plain-text summaries for a terminal (``grader check``, ``print(check(...))``)."""

from __future__ import annotations

from grader.results import QuestionResult, SubmissionResult


def number(x: float) -> str:
    """Points as a short number: ``2``, ``1.5``, ``0.667``.

    Examples
    --------
    >>> number(2.0), number(1.5), number(2 / 3)
    ('2', '1.5', '0.667')
    """
    text = f"{x:.3f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def points_and_cases(result: QuestionResult) -> str:
    """``0 of 3 points, 0 of 2 cases``: points first, cases after, never mixed.

    Examples
    --------
    >>> from grader.results import CaseResult, QuestionResult
    >>> cases = [CaseResult("f", "a", True, 0.0, 0.0), CaseResult("f", "b", False, 0.0, 0.0)]
    >>> points_and_cases(QuestionResult("f", 3.0, cases))
    '1.5 of 3 points, 1 of 2 cases'
    >>> points_and_cases(QuestionResult("f", 1.0, cases[:1]))
    '1 of 1 point, 1 of 1 case'
    """
    cases = len(result.cases)
    return (
        f"{number(result.score)} of {number(result.points)} "
        f"point{'' if result.points == 1 else 's'}, "
        f"{result.passed} of {cases} case{'' if cases == 1 else 's'}"
    )


def question_text(result: QuestionResult, *, indent: str = "") -> str:
    """A question's score and one line per case (✓ / ✗, the call and what was wrong)."""
    lines = [f"{indent}{result.question}: {points_and_cases(result)}"]
    for case in result.cases:
        mark = "✓" if case.passed else "✗"
        call = f" {case.input}" if case.input else ""
        line = f"{indent}  {mark} {case.case}{call}"
        if not case.passed:
            line += f"\n{indent}      {case.message}"
            if case.expected is not None:
                line += f"\n{indent}      expected: {_one_line(case.expected)}"
            if case.got is not None:
                line += f"\n{indent}      got:      {_one_line(case.got)}"
            if case.output:
                line += f"\n{indent}      printed:  {_one_line(case.output)[:200]}"
        lines.append(line)
    return "\n".join(lines)


def _one_line(text: str) -> str:
    return " ".join(text.split())


def submission_text(result: SubmissionResult) -> str:
    """The whole notebook: total, warnings, then each question."""
    head = f"{result.submission}"
    if result.notebook and result.notebook != result.submission:
        head += f" / {result.notebook}"
    lines = [f"{head}: {number(result.total)} / {number(result.max)} points"]
    if result.error:
        lines.append(f"  error: {result.error}")
    for warning in result.warnings:
        lines.append(f"  warning: {warning}")
    for question in result.questions:
        lines.append(question_text(question, indent="  "))
    return "\n".join(lines)
