"""A suite kept across submissions (``run_cases(keep=True)``) grades as a fresh one does."""

import os

import numpy as np
import pytest

import tests.grader.toy_reference as ref
from grader import hidden, plugin
from grader.check import NamespaceSubmission
from grader.plugin import KeptSuite, run_cases
from grader.results import SubmissionResult
from grader.suites import suite_for
from tests.grader.helpers import SUITES
from tests.grader.test_questions import reference_namespace


@pytest.fixture(autouse=True)
def _nothing_kept():
    plugin.forget_kept()
    yield
    plugin.forget_kept()


def _rows(run):
    """What the reports are made of: every case of every question, as plain data."""
    return SubmissionResult(
        "x", "n", questions=list(run.questions), warnings=list(run.warnings), error=run.error
    ).to_dict()


def _both(suite, namespace, **kwargs):
    """The kept run's rows and the fresh run's, for one submission."""
    kept = run_cases(suite, NamespaceSubmission(dict(namespace)), keep=True, **kwargs)
    fresh = run_cases(suite, NamespaceSubmission(dict(namespace)), **kwargs)
    return _rows(kept), _rows(fresh)


def _wrong(**changes):
    namespace = dict(vars(ref))
    namespace.update(changes)
    return namespace


def _raises(x):
    raise RuntimeError("boom")


SUBMISSIONS = {
    "reference": vars(ref),
    "nothing": {},
    "wrong double": _wrong(double=lambda x: -2.0 * x),
    "raising sqrt": _wrong(checked_sqrt=_raises),
    "flipped gradient": _wrong(gradient=lambda n: ref.gradient(n)[:, ::-1]),
}


def test_kept_runs_of_the_toy_suite_equal_fresh_ones_in_any_order():
    suite = suite_for("90_toy", SUITES)
    assert not KeptSuite(suite).direct  # it has a bare assert: pytest.main runs it each time
    # One after another in one kept session: no case's outcome leaks into the next run.
    for name in [*SUBMISSIONS, *reversed(SUBMISSIONS)]:
        kept, fresh = _both(suite, SUBMISSIONS[name])
        assert kept == fresh, name
    reference = _rows(run_cases(suite, NamespaceSubmission(dict(vars(ref))), keep=True))
    assert reference["total"] == reference["max"] == 6


@pytest.mark.parametrize("notebook", ["01_transformations_2d", "12_your_renderer"])
def test_a_course_suite_is_run_directly_and_grades_as_a_fresh_one(notebook):
    suite = suite_for(notebook)
    assert KeptSuite(suite).direct
    for namespace in (reference_namespace(notebook), {}, reference_namespace(notebook)):
        kept, fresh = _both(suite, namespace)
        assert kept == fresh
    assert kept["total"] == kept["max"] > 0


def test_public_only_and_questions_select_the_same_cases_kept_or_not():
    suite = suite_for("90_toy", SUITES)
    for kwargs in ({"public_only": True}, {"questions": ["double"]}, {}):
        kept, fresh = _both(suite, SUBMISSIONS["wrong double"], **kwargs)
        assert kept == fresh, kwargs
    kept, _ = _both(suite, vars(ref), questions=["double"])
    assert [q["question"] for q in kept["questions"]] == ["double"]


def _write(folder, body, name="q92_kept.py"):
    path = folder / name
    path.write_text(
        "import pytest\nfrom grader import hidden\nfrom grader.plugin import question\n"
        "NOTEBOOK = '92_kept'\n" + body
    )
    return suite_for("92_kept", folder)


@pytest.mark.parametrize(
    "parameters, changed, length",
    [
        ("'xs', [[1, 2]]", "xs", 2),
        # Numbers, strings and tuples of them are not copied; a tuple that holds a list is.
        ("'xs, n', [((1, [2]), 3.0)]", "xs[1]", 1),
    ],
    ids=["a list", "a list inside a tuple"],
)
def test_each_run_gets_fresh_parameters_even_when_a_case_changes_its_own(
    tmp_path, parameters, changed, length
):
    arguments = parameters.split("'")[1]
    suite = _write(
        tmp_path,
        f"@question('f', 1)\n@pytest.mark.parametrize({parameters})\n"
        f"def test_f(submission, {arguments}):\n"
        f"    got = submission.f(list({changed}))\n"
        f"    {changed}.append(0)\n"
        f"    if got != {length}:\n"
        f"        raise AssertionError(f'expected {length}, got {{got}}')\n",
    )
    for _ in range(3):
        run = run_cases(suite, NamespaceSubmission({"f": len}), keep=True)
        assert run.error is None
        assert [c.passed for q in run.questions for c in q.cases] == [True]


def _drawn(run):
    return [c.input for q in run.questions for c in q.cases]


def test_hidden_inputs_follow_the_secret_that_is_set_at_each_run(tmp_path, monkeypatch):
    suite = _write(
        tmp_path,
        "@question('f', 1)\n"
        "@pytest.mark.parametrize('x', [float(hidden.rng(NOTEBOOK, 1).uniform())])\n"
        "def test_f(submission, x):\n    submission.f(x)\n",
    )
    monkeypatch.delenv(hidden.SECRET_FILE_ENV, raising=False)
    drawn = {}
    for secret in ("first secret", "second secret", "first secret"):
        monkeypatch.setenv(hidden.SECRET_ENV, secret)
        kept = run_cases(suite, NamespaceSubmission({"f": abs}), keep=True)
        fresh = run_cases(suite, NamespaceSubmission({"f": abs}))
        assert _drawn(kept) == _drawn(fresh)
        drawn.setdefault(secret, _drawn(kept))
        assert drawn[secret] == _drawn(kept)
    assert drawn["first secret"] != drawn["second secret"]


def test_a_changed_suite_file_is_collected_afresh(tmp_path):
    body = "@question('f', 1)\ndef test_f(submission):\n    submission.f({})\n"
    suite = _write(tmp_path, body.format(1))
    first = run_cases(suite, NamespaceSubmission({"f": abs}), keep=True)
    assert _drawn(first) == ["f(1)"]
    suite = _write(tmp_path, body.format(22) + "\n# changed\n")
    os.utime(suite.path, ns=(1, 1))  # a different version even within one clock tick
    second = run_cases(suite, NamespaceSubmission({"f": abs}), keep=True)
    assert _drawn(second) == ["f(22)"]


@pytest.mark.parametrize(
    "body",
    [
        # a fixture of pytest's own
        "@question('f', 1)\ndef test_f(submission, tmp_path):\n"
        "    if submission.f(-1) != 1:\n        raise AssertionError('no')\n",
        # a bare assert, which pytest words while the case runs
        "@question('f', 1)\n@pytest.mark.parametrize('x', [-1, 2])\n"
        "def test_f(submission, x):\n    assert submission.f(x) == -x\n",
        # a mark the run-test protocol acts on
        "@question('f', 1)\n@pytest.mark.xfail(reason='x')\n@pytest.mark.parametrize('x', [1])\n"
        "def test_f(submission, x):\n    submission.f(x)\n",
        # a suite's own submission fixture
        "@pytest.fixture\ndef submission():\n    return None\n"
        "@question('f', 1)\ndef test_f(submission):\n    pass\n",
    ],
    ids=["fixture", "assert", "xfail", "own submission"],
)
def test_suites_that_need_pytests_protocol_are_not_kept_and_grade_the_same(tmp_path, body):
    suite = _write(tmp_path, body)
    assert not KeptSuite(suite).direct
    for _ in range(2):
        kept, fresh = _both(suite, {"f": abs})
        assert kept == fresh
    assert plugin.kept_suites() == []


def test_a_suite_that_fails_to_load_is_not_kept_and_says_why(tmp_path):
    suite = _write(tmp_path, "import no_such_module\n")
    kept, fresh = _both(suite, {"f": abs})
    assert kept == fresh
    assert kept["error"].startswith("the question suite failed to load")
    assert plugin.kept_suites() == []


def test_skips_and_errors_of_the_suite_itself_grade_the_same_run_directly(tmp_path):
    suite = _write(
        tmp_path,
        "@question('f', 1)\n@pytest.mark.parametrize('x', [1, 2, 3, 4])\n"
        "def test_f(submission, x):\n"
        "    if x == 2:\n        pytest.skip('n/a')\n"
        "    if x == 3:\n        pytest.fail('DID NOT RAISE')\n"
        "    if x == 4:\n        {}['missing']\n"
        "    submission.f(x)\n",
    )
    assert KeptSuite(suite).direct
    kept, fresh = _both(suite, {"f": abs})
    assert kept == fresh
    messages = [c["message"] for q in kept["questions"] for c in q["cases"]]
    assert messages == [
        "",
        "expected an error, but the function returned an answer",
        "error while checking the answer: KeyError: 'missing'",
    ]


def test_an_interrupt_inside_a_kept_run_drops_the_kept_suite(tmp_path):
    suite = _write(
        tmp_path,
        "@question('f', 1)\ndef test_f(submission):\n    submission.f(1)\n",
    )

    def interrupt(x):
        raise KeyboardInterrupt

    run_cases(suite, NamespaceSubmission({"f": abs}), keep=True)
    assert plugin.kept_suites() == [str(suite.path.resolve())]

    class Interrupting(NamespaceSubmission):
        def answer(self, call):
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_cases(suite, Interrupting({"f": interrupt}), keep=True)
    assert plugin.kept_suites() == []
    again = run_cases(suite, NamespaceSubmission({"f": np.negative}), keep=True)
    assert [c.passed for q in again.questions for c in q.cases] == [True]


def test_a_conftest_beside_the_suite_keeps_it_off_the_direct_path(tmp_path):
    (tmp_path / "conftest.py").write_text(
        "import pytest\n@pytest.fixture\ndef submission():\n    return None\n"
    )
    suite = _write(tmp_path, "@question('f', 1)\ndef test_f(submission):\n    submission.f(1)\n")
    assert not KeptSuite(suite).direct
    kept, fresh = _both(suite, {"f": abs})
    assert kept == fresh
    assert plugin.kept_suites() == []
