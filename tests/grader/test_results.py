"""Results: scores from cases, totals, plain dicts."""

import json

import numpy as np

from grader.results import CaseResult, QuestionResult, SubmissionResult


def _question(name, points, passed):
    cases = [
        CaseResult(name, f"c{i}", ok, points / len(passed) if ok else 0.0, points / len(passed))
        for i, ok in enumerate(passed)
    ]
    return QuestionResult(name, points, cases)


def test_question_score_is_points_times_the_share_of_passed_cases():
    assert _question("f", 2.0, [True, True, False, False]).score == 1.0
    assert _question("f", 3.0, [True, False, False]).score == 1.0


def test_a_question_without_cases_scores_zero():
    assert QuestionResult("f", 2.0).score == 0.0


def test_submission_totals_sum_questions():
    result = SubmissionResult(
        "alice", "90_toy", questions=[_question("f", 2, [True]), _question("g", 3, [False, True])]
    )
    assert (result.total, result.max) == (3.5, 5)
    assert [c.case for c in result.cases] == ["c0", "c0", "c1"]
    assert result.question("g").points == 3


def test_to_dict_is_json_and_leaves_the_pictures_to_the_reports():
    picture = np.zeros((8, 8))
    case = CaseResult("f", "c", False, 0.0, 1.0, "bad", images={"got": picture})
    result = SubmissionResult("a", "n", questions=[QuestionResult("f", 1.0, [case])])
    data = result.to_dict()
    assert "images" not in data["questions"][0]["cases"][0]
    assert json.loads(json.dumps(data))["questions"][0]["cases"][0]["message"] == "bad"
    assert case.images["got"] is picture
