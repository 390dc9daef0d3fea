"""``grades.csv`` built up one result at a time is the file written from all of them at once."""

import csv
import random
import time

import pytest

from grader.report import csv as csv_report
from grader.results import CaseResult, QuestionResult, SubmissionResult


def _result(learner, notebook, questions, passed=True, error=None):
    return SubmissionResult(
        learner,
        notebook,
        questions=[
            QuestionResult(
                name,
                2.0,
                [CaseResult(name, "c", passed, 2.0 if passed else 0.0, 2.0, "")],
            )
            for name in questions
        ],
        error=error,
        sandbox="bubblewrap",
    )


def _class():
    results = []
    for i in range(12):
        results.append(_result(f"=l{i}", "02_b", ["s", "t"], passed=i % 3 > 0))
        results.append(_result(f"l{i}", "01_a", ["p", "q"], passed=i % 2 == 0))
    # An error row, a row of a notebook without a suite, and a row with its questions
    # in another order and one question more: each can move or add a column.
    results.insert(5, _result("bad", "01_a", [], error="not a notebook"))
    results.insert(9, _result("odd", None, [], error="no question suite for it"))
    results.insert(17, _result("late", "01_a", ["r", "q", "p"]))
    return results


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("roster", [None, {"l1": "17", "late": "=9"}])
def test_the_gradebook_gives_the_whole_files_text_after_every_result(seed, roster):
    results = _class()
    order = list(range(len(results)))
    random.Random(seed).shuffle(order)  # results come back in any order from the workers
    missing = [SubmissionResult("absent", error="on the roster, but no submission was found")]
    book = csv_report.Gradebook(roster)
    done = {}
    for index in order:
        book.add(index, results[index])
        done[index] = results[index]
        finished = [done[i] for i in sorted(done)]
        assert book.text(missing) == csv_report.text(finished + missing, ids=roster)
        assert book.columns() == csv_report.question_columns(finished)
    assert book.columns() == ["p", "q", "r", "s", "t"]


def test_the_gradebook_takes_only_rows_without_questions_as_extra_rows():
    book = csv_report.Gradebook()
    with pytest.raises(ValueError, match="extra must be rows without questions"):
        book.text([_result("x", "01_a", ["p"])])


def test_a_batch_rewrites_grades_csv_at_most_every_second_and_in_full_at_the_end(tmp_path):
    from grader import grade

    results = [_result(f"l{i:04d}", "01_transformations_2d", ["q1", "q2"]) for i in range(400)]
    jobs = [grade.Job("", r.submission, r.notebook) for r in results]
    reports = grade.Reports(tmp_path, jobs)
    gradebook = tmp_path / "grades.csv"
    versions = []  # each rewrite is a new file renamed into place: a new inode
    start = time.monotonic()
    for index, result in enumerate(results):
        reports.add(index, result)
        inode = gradebook.stat().st_ino
        if not versions or versions[-1][0] != inode:
            versions.append((inode, gradebook.read_text().count("\n")))
    elapsed = time.monotonic() - start
    # Once for the first result, then at most once a second (it was 400 times before).
    assert 1 <= len(versions) <= 1 + elapsed
    assert versions[0][1] == 2  # the header and the first row
    reports.flush()
    with open(gradebook, newline="") as file:
        rows = list(csv.DictReader(file))
    assert [row["submission"] for row in rows] == [r.submission for r in results]
    # Each learner's page is written, from their own results.
    pages = sorted(p.name for p in tmp_path.glob("*.html"))
    assert pages == sorted(f"{r.submission}.html" for r in results)
