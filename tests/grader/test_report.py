"""Exporters: they read results and nothing else."""

import re

import numpy as np

from grader.report import answers as render
from grader.report import csv as csv_report
from grader.report import html as html_report
from grader.report.text import number, submission_text
from grader.results import CaseResult, QuestionResult, SubmissionResult


def _result(name="alice", notebook="01_a", message="bad"):
    cases = [
        CaseResult("f", "c1", True, 1.0, 1.0, public=True, input="f(1)", got="2"),
        CaseResult("f", "c2", False, 0.0, 1.0, message, input="f(2)", expected="4", got="5"),
    ]
    return SubmissionResult(
        name, notebook, questions=[QuestionResult("f", 2.0, cases)], warnings=["cell 1 raised X"]
    )


def test_numbers_are_short_and_exact_enough():
    assert [number(x) for x in (0.0, 2.0, 1.5, 2 / 3, -0.0)] == ["0", "2", "1.5", "0.667", "0"]


def test_csv_rows_put_questions_between_max_and_notebook():
    other = SubmissionResult("bob", None, error="not a notebook")
    rows = csv_report.rows([_result(), other])
    assert rows == [
        ["submission", "total", "max", "f", "notebook", "error", "sandbox"],
        ["alice", "1", "2", "1", "01_a", "", ""],
        ["bob", "0", "", "", "", "not a notebook", ""],
    ]


def test_the_csv_and_every_page_say_which_wall_held():
    walled = _result()
    walled.sandbox, walled.walls = "fallback", ["uid", "landlock v7", "seccomp", "rlimits"]
    assert csv_report.rows([walled])[1][-1] == "fallback (uid, landlock v7, seccomp, rlimits)"
    page = html_report.page("alice", [walled])
    assert (
        '<p class="grader-sandbox grader-warning">sandbox: '
        "fallback (uid, landlock v7, seccomp, rlimits)</p>"
    ) in page
    walled.sandbox = "bubblewrap"
    assert '<p class="grader-sandbox">sandbox: bubblewrap (' in html_report.page("a", [walled])


def test_html_escapes_everything_the_learner_controls():
    page = html_report.page("<b>alice</b>", [_result(message="<script>alert(1)</script>")])
    assert "<script>" not in page and "&lt;script&gt;" in page
    assert "&lt;b&gt;alice&lt;/b&gt;" in page


def test_html_marks_hidden_cases_and_shows_warnings():
    page = html_report.page("alice", [_result()])
    assert (
        "(hidden)" in page
        and "cell 1 raised X" in page
        and "f: 1 of 2 points, 1 of 2 cases" in page
    )


def test_text_summary_lists_failures_with_expected_and_got():
    text = submission_text(_result())
    assert text.splitlines()[0] == "alice / 01_a: 1 / 2 points"
    assert "expected: 4" in text and "got:      5" in text and "warning: cell 1 raised X" in text


def test_images_render_png_for_grey_rgb_masks_and_depth_with_inf():
    depth = np.full((4, 4), np.inf)
    depth[1, 1] = 0.5
    for image in (np.zeros((3, 5)), np.ones((2, 2, 3)), np.eye(3, dtype=bool), depth):
        assert render.png_uri(image).startswith("data:image/png;base64,")
    pictures = render.images(np.zeros((4, 4)), np.ones((4, 4)))
    assert set(pictures) == {"expected", "got", "difference"}
    assert set(render.images(np.zeros((4, 4)), np.ones(3))) == {"expected"}
    assert render.images([1, 2], "x") is None


def test_short_repr_summarizes_large_arrays_and_nested_data():
    assert "..." in render.short_repr(np.arange(1000))
    assert len(render.short_repr(list(range(1000)))) < 100
    assert render.call_repr("f", (1.0, np.eye(2)), {"k": "v"}).startswith("f(1.0, array(")


def test_a_question_table_colours_pass_and_fail_rows_apart_without_the_pages_style():
    table = html_report.question_table(_result().questions[0])
    rows = re.findall(r'<tr class="(pass|fail)" style="([^"]*)"', table)
    assert [kind for kind, _ in rows] == ["pass", "fail"]
    assert rows[0][1] != rows[1][1] and all("background" in style for _, style in rows)


def test_a_question_table_never_breaks_a_number_in_the_middle():
    table = html_report.question_table(_result().questions[0])
    styles = re.findall(r'<pre style="([^"]*)"', table)
    assert styles and all("white-space: pre;" in s and "word-break: normal;" in s for s in styles)
    assert 'style="border-collapse: collapse; table-layout: auto;' in table


def test_the_headers_say_points_then_cases():
    result = _result()
    table = html_report.question_table(result.questions[0])
    assert "<h3>f: 1 of 2 points, 1 of 2 cases</h3>" in table
    assert submission_text(result).splitlines()[2] == "  f: 1 of 2 points, 1 of 2 cases"
