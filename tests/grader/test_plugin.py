"""The plugin: markers, points, feedback from outcomes, suites run in process."""

import numpy as np
import pytest

import tests.grader.toy_reference as ref
from grader.check import NamespaceSubmission
from grader.errors import SubmissionError
from grader.plugin import public, question, run_suite
from grader.report.html import question_table
from grader.suites import find_suites, suite_for
from tests.grader.helpers import SUITES


def _run(namespace, **kwargs):
    return run_suite("90_toy", NamespaceSubmission(namespace), suites_dir=SUITES, **kwargs)


def test_the_reference_gets_full_marks():
    result = _run(vars(ref))
    assert result.error is None
    assert result.max == 6
    assert result.total == result.max
    assert [q.question for q in result.questions] == [
        "double",
        "identity",
        "checked_sqrt",
        "gradient",
    ]


def test_a_question_spread_over_two_test_functions_counts_all_its_cases():
    result = _run(vars(ref))
    assert len(result.question("checked_sqrt").cases) == 3


def test_points_are_shared_by_the_cases_of_a_question():
    namespace = dict(vars(ref))
    namespace["double"] = lambda x: 2.0 * x if x > 0 else 0.0
    result = _run(namespace)
    double = result.question("double")
    assert double.passed == 3 and double.score == pytest.approx(0.75)
    assert [c.points for c in double.cases] == [0.25, 0.0, 0.25, 0.25]
    assert all(c.max_points == 0.25 for c in double.cases)


def test_a_mismatch_gives_its_message_expected_and_got():
    namespace = dict(vars(ref))
    namespace["double"] = lambda x: -2.0 * x
    case = _run(namespace).question("double").cases[0]
    assert not case.passed
    assert case.message == "values differ"
    assert (case.expected, case.got) == ("2.0", "-2.0")
    assert case.input == "double(1.0)"


def test_an_image_mismatch_carries_both_pictures_and_the_report_draws_three():
    namespace = dict(vars(ref))
    namespace["gradient"] = lambda n: ref.gradient(n)[:, ::-1]
    question = _run(namespace).question("gradient")
    case = question.cases[0]
    assert set(case.images) == {"expected", "got"}
    np.testing.assert_array_equal(case.images["got"], case.images["expected"][:, ::-1])
    table = question_table(question)
    assert table.count('<img src="data:image/png;base64,') == 3
    for label in ("yours", "reference", "difference"):
        assert f"<figcaption>{label}</figcaption>" in table


def test_a_missing_function_fails_its_cases_with_the_reason():
    namespace = {k: v for k, v in vars(ref).items() if k != "identity"}
    result = _run(namespace)
    assert result.question("identity").score == 0
    assert (
        result.question("identity").cases[0].message == "the notebook defines no function identity"
    )
    assert result.question("double").score == 1


def test_an_expected_error_is_checked_by_its_type():
    namespace = dict(vars(ref))
    namespace["checked_sqrt"] = lambda x: float(np.sqrt(abs(x)))
    case = _run(namespace).question("checked_sqrt").cases[-1]
    assert not case.passed
    assert case.message == "expected an error, but the function returned an answer"


def test_an_error_inside_the_test_code_fails_the_case_and_says_so():
    namespace = dict(vars(ref))
    namespace["identity"] = lambda n: "eye"
    case = _run(namespace).question("identity").cases[0]
    assert not case.passed
    assert case.message.startswith("expected ndarray, got str")


def test_public_only_runs_the_public_cases():
    result = _run(vars(ref), public_only=True)
    assert [len(q.cases) for q in result.questions] == [2, 1, 1, 1]
    assert all(c.public for c in result.cases)


def test_questions_selects_questions():
    result = _run(vars(ref), questions=["identity"])
    assert [q.question for q in result.questions] == ["identity"]


def test_repeated_runs_in_one_process_give_the_same_result():
    first = _run(vars(ref)).to_dict()
    assert all(_run(vars(ref)).to_dict() == first for _ in range(3))


def test_unknown_notebook_is_an_error_naming_the_known_ones():
    result = run_suite("99_nothing", NamespaceSubmission({}), suites_dir=SUITES)
    assert "no question suite for notebook '99_nothing'" in result.error
    assert "90_toy" in result.error


def test_question_validates_its_arguments():
    with pytest.raises(ValueError, match="name must be a function name"):
        question("not a name", 1)
    with pytest.raises(ValueError, match="points must be a positive number"):
        question("f", 0)


def test_public_makes_a_param_with_the_registered_marker():
    param = public(1.0, 2.0, id="pair")
    assert param.values == (1.0, 2.0) and param.id == "pair"
    assert [m.name for m in param.marks] == ["grader_public"]
    assert public(len).values == (len,)  # a function is a case's value like any other


def test_question_is_the_registered_marker():
    mark = question("double", points=1)
    assert (mark.name, mark.args, mark.kwargs) == (
        "grader_question",
        (),
        {"name": "double", "points": 1.0},
    )


def test_the_fixture_hands_tests_the_learners_functions_only(tmp_path):
    result = _suite(
        tmp_path,
        "@question('f', 1)\ndef test_f(submission):\n"
        "    assert submission.f() == 1\n"
        '    assert repr(submission) == "<the learner\'s functions (in-process)>"\n'
        "    with pytest.raises(AttributeError):\n        submission._anything\n"
        "    submission.warnings()\n",
    )
    [case] = result.cases
    assert case.message == "the notebook defines no function warnings"


def test_suites_are_found_with_their_notebook_modules_and_questions():
    suite = suite_for("90_toy", SUITES)
    assert suite.reference_modules == ("tests.grader.toy_reference",)
    assert suite.questions == ("double", "identity", "checked_sqrt", "gradient")
    assert list(find_suites(SUITES)) == ["90_toy", "91_extra"]


def _suite(tmp_path, body):
    (tmp_path / "q91_bad.py").write_text(
        "import pytest\nfrom grader.plugin import question\nNOTEBOOK = '91_bad'\n" + body
    )
    return run_suite("91_bad", NamespaceSubmission({"f": lambda: 1}), suites_dir=tmp_path)


def test_a_suite_that_fails_to_import_is_an_error(tmp_path):
    result = _suite(tmp_path, "import no_such_module\n")
    assert result.error.startswith("the question suite failed to load")
    assert "no_such_module" in result.error


def test_a_test_without_question_is_not_graded_and_warned(tmp_path):
    result = _suite(
        tmp_path,
        "@question('f', 1)\ndef test_f(submission):\n    assert submission.f() == 1\n"
        "def test_loose(submission):\n    pass\n",
    )
    assert result.total == result.max == 1
    assert result.warnings == ["suite test test_loose has no @question; not graded"]


def test_one_question_with_two_point_values_is_an_error(tmp_path):
    result = _suite(
        tmp_path,
        "@question('f', 1)\ndef test_a(submission):\n    pass\n"
        "@question('f', 2)\ndef test_b(submission):\n    pass\n",
    )
    assert "question f is given 1.0 and 2.0 points" in result.error


def test_skipped_cases_leave_the_count(tmp_path):
    result = _suite(
        tmp_path,
        "@question('f', 1)\n@pytest.mark.parametrize('x', [1, 2])\n"
        "def test_a(submission, x):\n    if x == 2:\n        pytest.skip('n/a')\n",
    )
    assert len(result.question("f").cases) == 1 and result.total == 1


def test_submission_error_kinds_are_checked():
    with pytest.raises(ValueError, match="kind must be one of"):
        SubmissionError("odd", "x")
    assert SubmissionError.from_dict({"kind": "raised"}).kind == "crashed"
