"""The pytest plugin behind the suites: markers, the ``submission`` fixture, outcomes.

A suite marks each graded function with :func:`question` and the cases the
learner may see with :func:`public` (both registered markers:
``grader_question`` and ``grader_public``); :func:`run_cases` runs one suite
in-process against one submission and gives its :class:`SuiteRun`, and
:func:`run_suite` the same as a :class:`grader.results.SubmissionResult`.
"""

from __future__ import annotations

import atexit
import contextlib
import functools
import io
import os
import re
import shutil
import sys
import tempfile
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from grader.errors import SubmissionError
from grader.report import answers
from grader.results import CaseResult, QuestionResult, SubmissionResult
from grader.submission import Call, Recorder, Submission
from grader.suites import Suite, suite_for

QUESTION_MARK = "grader_question"
PUBLIC_MARK = "grader_public"
MARKERS = {
    QUESTION_MARK: f"{QUESTION_MARK}(name, points): a graded question",
    PUBLIC_MARK: f"{PUBLIC_MARK}: a case check() shows the learner",
}


def question(name: str, points: float) -> pytest.MarkDecorator:
    """Mark a test function as (part of) the question ``name`` worth ``points``.

    Several test functions may carry the same question (with the same points);
    the question's score is ``points × passed cases / all its cases``.

    Examples
    --------
    >>> mark = question("rotation_2d", points=2)
    >>> mark.name, mark.kwargs["name"], mark.kwargs["points"]
    ('grader_question', 'rotation_2d', 2.0)
    """
    if not isinstance(name, str) or not name.isidentifier():
        raise ValueError(f"name must be a function name; got {name!r}")
    if isinstance(points, bool) or not isinstance(points, int | float) or not points > 0:
        raise ValueError(f"points must be a positive number; got {points!r}")
    return getattr(pytest.mark, QUESTION_MARK)(name=name, points=float(points))


def public(*values: Any, id: str | None = None) -> Any:  # noqa: A002  pytest's own word
    """A case the learner sees: ``public(1.0, 2.0, id="unit")`` in a ``parametrize`` list.

    The same as ``pytest.param(1.0, 2.0, marks=pytest.mark.grader_public, id="unit")``.

    Examples
    --------
    >>> case = public(0.5, id="half")
    >>> case.values, case.id, [m.name for m in case.marks]
    ((0.5,), 'half', ['grader_public'])
    """
    return pytest.param(*values, marks=getattr(pytest.mark, PUBLIC_MARK), id=id)


def _first_line(text: str, limit: int = 300) -> str:
    line = text.strip().splitlines()[0] if text.strip() else ""
    return line if len(line) <= limit else line[: limit - 1] + "…"


def describe_failure(exc: BaseException) -> tuple[str, str | None, str | None, Any]:
    """Message, expected repr, got repr and the pictures (or None) for a failed case.

    The pictures are the two answers themselves (``{"expected": ..., "got": ...}``)
    when the comparison judged them as images; the reports draw them.
    """
    if isinstance(exc, SubmissionError):
        return exc.message, None, None, None
    if isinstance(exc, AssertionError) and hasattr(exc, "expected") and hasattr(exc, "got"):
        expected, got = exc.expected, exc.got
        pictures = {"expected": expected, "got": got} if getattr(exc, "is_image", False) else None
        message = _first_line(str(exc)) or "the answer does not match the reference"
        return message, answers.short_repr(expected), answers.short_repr(got), pictures
    if isinstance(exc, AssertionError):
        return _first_line(str(exc)) or "assertion failed", None, None, None
    if isinstance(exc, pytest.fail.Exception):
        text = _first_line(str(exc.msg))
        if text.startswith("DID NOT RAISE"):
            text = "expected an error, but the function returned an answer"
        return text or "failed", None, None, None
    return (
        f"error while checking the answer: {type(exc).__name__}: {_first_line(str(exc), 200)}",
        None,
        None,
        None,
    )


@dataclass(frozen=True)
class Outcome:
    """What one case came to, before it is scored (see :class:`grader.results.CaseResult`)."""

    passed: bool
    message: str = ""
    input: str | None = None
    expected: str | None = None
    got: str | None = None
    images: dict[str, Any] | None = None
    output: str | None = None


@dataclass(frozen=True)
class SuiteRun:
    """One suite run against one submission: what :func:`run_cases` gives.

    ``warnings`` are the submission's (those raised after hidden cases began
    without the learner's text) and then the suite's; ``error`` is set when the
    suite itself could not run.
    """

    questions: tuple[QuestionResult, ...] = ()
    warnings: tuple[str, ...] = ()
    error: str | None = None
    sandbox: str | None = None
    walls: tuple[str, ...] = ()


def _inputs(calls: list[Call]) -> str | None:
    if not calls:
        return None
    text = "; ".join(answers.call_repr(c.name, c.args, c.kwargs) for c in calls[:3])
    return text + ("; …" if len(calls) > 3 else "")


class GraderPlugin:
    """Feeds one submission to one suite's tests and records the outcomes."""

    def __init__(
        self,
        submission: Submission,
        *,
        public_only: bool = False,
        questions: Iterable[str] | None = None,
    ) -> None:
        # Not ``self.submission``: that name is the fixture's.
        self.recorder = Recorder(submission)
        self.public_only = public_only
        self.questions = set(questions) if questions is not None else None
        self.items: list[pytest.Item] = []
        self.outcomes: dict[str, Outcome] = {}
        self.skipped: set[str] = set()
        self.points: dict[str, float] = {}
        self.errors: list[str] = []
        self.warnings: list[str] = []
        self.interrupted = False
        # How many of the submission's warnings came before the first hidden case.
        self.hidden_from: int | None = None

    def pytest_keyboard_interrupt(self, excinfo: pytest.ExceptionInfo[BaseException]) -> None:
        # pytest reports collection errors as Session.Interrupted, a KeyboardInterrupt.
        if isinstance(excinfo.value, KeyboardInterrupt) and not isinstance(
            excinfo.value, pytest.Session.Interrupted
        ):
            self.interrupted = True

    def pytest_configure(self, config: pytest.Config) -> None:
        for line in MARKERS.values():
            config.addinivalue_line("markers", line)

    def pytest_collectreport(self, report: pytest.CollectReport) -> None:
        if report.failed:
            lines = [line for line in report.longreprtext.splitlines() if line.strip()]
            why = lines[-1].lstrip("E ").strip() if lines else "unknown error"
            self.errors.append(f"the question suite failed to load: {why}")

    def pytest_collection_modifyitems(
        self, config: pytest.Config, items: list[pytest.Item]
    ) -> None:
        keep, drop = [], []
        for item in items:
            mark = item.get_closest_marker(QUESTION_MARK)
            if mark is None:
                self.warnings.append(f"suite test {item.name} has no @question; not graded")
                drop.append(item)
                continue
            name, points = mark.kwargs["name"], mark.kwargs["points"]
            if self.points.setdefault(name, points) != points:
                self.errors.append(
                    f"question {name} is given {self.points[name]} and {points} points"
                )
            wanted = self.questions is None or name in self.questions
            if not wanted or (self.public_only and item.get_closest_marker(PUBLIC_MARK) is None):
                drop.append(item)
            else:
                keep.append(item)
        if drop:
            config.hook.pytest_deselected(items=drop)
        # Every public case runs before any hidden one: what a learner's code prints or
        # raises in a public case (shown in full everywhere) was then produced before it
        # saw any hidden input. The results keep the suite's order (self.items).
        self.items = list(keep)
        items[:] = sorted(keep, key=lambda item: item.get_closest_marker(PUBLIC_MARK) is None)

    def pytest_runtest_setup(self, item: pytest.Item) -> None:
        if self.hidden_from is None and item.get_closest_marker(PUBLIC_MARK) is None:
            self.hidden_from = len(self.recorder.submission.warnings)

    @pytest.fixture
    def submission(self, request: pytest.FixtureRequest) -> Any:
        mark = request.node.get_closest_marker(QUESTION_MARK)
        self.recorder.begin(mark.kwargs["name"] if mark else None, request.node.name)
        return self.recorder.functions

    @pytest.hookimpl(wrapper=True)
    def pytest_runtest_makereport(self, item: pytest.Item, call: pytest.CallInfo[None]) -> Any:
        report = yield
        if call.when == "teardown" or item.nodeid in self.outcomes or item.nodeid in self.skipped:
            return report
        calls = self.recorder.calls
        if report.skipped:
            self.skipped.add(item.nodeid)
        elif report.failed:
            exc = call.excinfo.value if call.excinfo is not None else None
            if exc is None:
                message, expected, got, pictures = (
                    _first_line(report.longreprtext),
                    None,
                    None,
                    None,
                )
            else:
                message, expected, got, pictures = describe_failure(exc)
            printed = "\n".join(c.output for c in calls if c.output)
            self.outcomes[item.nodeid] = Outcome(
                False, message, _inputs(calls), expected, got, pictures, printed or None
            )
        elif call.when == "call":
            value = calls[-1].value if calls and calls[-1].returned else None
            pictures = None
            if self.public_only and answers.is_image(value) and min(value.shape[:2]) >= 8:
                pictures = {"got": value}
            got = None if value is None else answers.short_repr(value)
            self.outcomes[item.nodeid] = Outcome(
                True, input=_inputs(calls), got=got, images=pictures
            )
        return report

    def questions_result(self) -> list[QuestionResult]:
        """Each question's cases, scored: ``points / cases`` for each case that passed."""
        cases: dict[str, list[tuple[pytest.Item, Outcome]]] = {}
        for item in self.items:
            outcome = self.outcomes.get(item.nodeid)
            if outcome is not None:
                name = item.get_closest_marker(QUESTION_MARK).kwargs["name"]
                cases.setdefault(name, []).append((item, outcome))
        results = []
        for name, scored in cases.items():
            share = self.points[name] / len(scored)
            results.append(
                QuestionResult(
                    name,
                    self.points[name],
                    [
                        CaseResult(
                            question=name,
                            case=item.name,
                            passed=outcome.passed,
                            points=share if outcome.passed else 0.0,
                            max_points=share,
                            message=outcome.message,
                            public=item.get_closest_marker(PUBLIC_MARK) is not None,
                            input=outcome.input,
                            expected=outcome.expected,
                            got=outcome.got,
                            images=outcome.images,
                            output=outcome.output,
                        )
                        for item, outcome in scored
                    ],
                )
            )
        return results


_INI = "[pytest]\n"
# Builtin plugins a suite run has no use for; unraisableexception alone costs
# two full garbage collections per run.
_UNUSED_PLUGINS = (
    "cacheprovider",
    "unraisableexception",
    "threadexception",
    "faulthandler",
    "pastebin",
    "junitxml",
    "doctest",
    "legacypath",
    "stepwise",
    "debugging",
    "lsof",
    "setuponly",
    "setupplan",
)


@functools.cache
def ini_file() -> str:
    """An empty pytest config of our own, so the project's addopts never apply to suites.

    It lives in a private directory made by :func:`tempfile.mkdtemp` (mode 0700,
    a fresh name) for this process alone: a predictable path in a shared
    ``/tmp`` could be planted by another user with options that import their code.
    """
    folder = tempfile.mkdtemp(prefix="grader-pytest-")
    atexit.register(shutil.rmtree, folder, ignore_errors=True)
    path = Path(folder) / "pytest.ini"
    path.write_text(_INI)
    return str(path)


# Warnings that only the grader words (a cell number, a question, a time): kept as they are.
_GRADER_WORDED = re.compile(
    r"^(cell \d+ did not finish within [\d.]+ s"
    r"|cell \d+ ended the notebook's process \(it [\w ,-]+\)"
    r"|question \w+: \w+ timed out after [\d.]+ s)"
)
_CELL = re.compile(r"^cell \d+(?:, line \d+)?")


def _after_hidden(warning: str) -> str:
    """A warning raised after hidden cases began, without text the learner's code chose.

    Examples
    --------
    >>> _after_hidden("cell 3, line 2 raised ValueError: [0.123, 4.56]")
    'cell 3, line 2: an error after hidden cases began (its text is withheld)'
    >>> _after_hidden("question f: f timed out after 2 s; its other cases were not run")
    'question f: f timed out after 2 s; its other cases were not run'
    """
    if _GRADER_WORDED.match(warning):
        return warning
    cell = _CELL.match(warning)
    where = cell.group(0) if cell else "the notebook"
    return f"{where}: an error after hidden cases began (its text is withheld)"


def _forget_module(path: Path) -> None:
    """Drop a suite module (and any of the same name) so each run imports it afresh."""
    for name in list(sys.modules):
        if name.rpartition(".")[2] == path.stem:
            del sys.modules[name]


def run_cases(
    suite: Suite,
    submission: Submission,
    *,
    public_only: bool = False,
    questions: Iterable[str] | None = None,
) -> SuiteRun:
    """Run ``suite`` in this process against ``submission``.

    Parameters
    ----------
    suite : Suite
        The suite (see :func:`grader.suites.suite_for`).
    submission : Submission
        What answers the calls of the tests.
    public_only : bool
        Run only the cases marked :func:`public` (what ``check()`` shows).
    questions : iterable of str, optional
        Run only these questions.

    Returns
    -------
    SuiteRun
        ``error`` is set when the suite itself could not run.
    """
    plugin = GraderPlugin(submission, public_only=public_only, questions=questions)
    _forget_module(suite.path)
    args = [
        str(suite.path),
        "-c",
        ini_file(),
        "--rootdir",
        str(suite.path.parent),
        "--disable-plugin-autoload",
        *(arg for name in _UNUSED_PLUGINS for arg in ("-p", f"no:{name}")),
        "-q",
        "--tb=no",
        "--capture=sys",
        "--import-mode=importlib",
        "-o",
        "python_files=q*.py",
        "-W",
        "ignore::pytest.PytestAssertRewriteWarning",
    ]
    log = io.StringIO()
    with contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
        code = pytest.main(args, plugins=[plugin])
    if plugin.interrupted:
        raise KeyboardInterrupt
    learner = list(submission.warnings)
    if plugin.hidden_from is not None:
        learner[plugin.hidden_from :] = map(_after_hidden, learner[plugin.hidden_from :])
    error = None
    if plugin.errors:
        error = _first_line("; ".join(plugin.errors), 2000)
    elif code not in (
        pytest.ExitCode.OK,
        pytest.ExitCode.TESTS_FAILED,
        pytest.ExitCode.NO_TESTS_COLLECTED,
    ):
        error = (
            f"the question suite could not run (pytest exit {int(code)}): {log.getvalue()[-1500:]}"
        )
    return SuiteRun(
        questions=tuple(plugin.questions_result()),
        warnings=(*learner, *plugin.warnings),
        error=error,
        sandbox=submission.sandbox,
        walls=tuple(submission.walls),
    )


def run_suite(
    notebook: str,
    submission: Submission,
    *,
    public_only: bool = False,
    questions: Iterable[str] | None = None,
    suites_dir: str | os.PathLike[str] | None = None,
    name: str | None = None,
) -> SubmissionResult:
    """Run the suite of ``notebook`` in this process against ``submission``.

    Parameters
    ----------
    notebook : str
        The notebook's name, e.g. ``"01_transformations_2d"``.
    submission : Submission
        What answers the calls of the tests.
    public_only : bool
        Run only the cases marked :func:`public` (what ``check()`` shows).
    questions : iterable of str, optional
        Run only these questions.
    suites_dir : path, optional
        Where the suites are (default: ``$GRADER_SUITES`` or ``grader/questions``).
    name : str, optional
        The submission's name in the result (default: the notebook's).

    Returns
    -------
    SubmissionResult
        ``error`` is set when the suite itself could not run.
    """
    try:
        suite = suite_for(notebook, suites_dir)
    except KeyError as exc:
        return SubmissionResult(
            name or notebook, notebook, error=str(exc.args[0]), sandbox=submission.sandbox
        )
    run = run_cases(suite, submission, public_only=public_only, questions=questions)
    return SubmissionResult(
        name or notebook,
        notebook,
        questions=list(run.questions),
        warnings=list(run.warnings),
        error=run.error,
        sandbox=run.sandbox,
        walls=list(run.walls),
    )
