"""The pytest plugin behind the suites: markers, the ``submission`` fixture, results.

A suite marks each graded function with :func:`question` and the cases the
learner may see with :data:`public`; :func:`run_suite` runs one suite
in-process against one submission and turns the outcomes into a
:class:`grader.results.SubmissionResult`.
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
from pathlib import Path
from typing import Any

import pytest
from _pytest.mark.structures import Mark, MarkDecorator

from grader import render
from grader.errors import SubmissionError
from grader.results import CaseResult, QuestionResult, SubmissionResult
from grader.submission import Submission
from grader.suites import suite_for

QUESTION_MARK = "grader_question"
PUBLIC_MARK = "grader_public"


def question(name: str, points: float) -> MarkDecorator:
    """Mark a test function as (part of) the question ``name`` worth ``points``.

    Several test functions may carry the same question (with the same points);
    the question's score is ``points × passed cases / all its cases``.

    Examples
    --------
    >>> mark = question("rotation_2d", points=2)
    >>> mark.kwargs["name"], mark.kwargs["points"]
    ('rotation_2d', 2.0)
    """
    if not isinstance(name, str) or not name.isidentifier():
        raise ValueError(f"name must be a function name; got {name!r}")
    if isinstance(points, bool) or not isinstance(points, int | float) or not points > 0:
        raise ValueError(f"points must be a positive number; got {points!r}")
    # Built directly rather than through ``pytest.mark`` so that importing a suite
    # in any pytest session raises no unknown-mark warning.
    mark = Mark(QUESTION_MARK, (), {"name": name, "points": float(points)}, _ispytest=True)
    return MarkDecorator(mark, _ispytest=True)


class _Public(MarkDecorator):
    """The ``public`` mark, also callable on a case's values.

    ``public(0.0)`` is ``pytest.param(0.0, marks=public)``; ``public(1.0, 2.0,
    id="unit")`` a case of two arguments; ``@public`` on a test function makes
    all its cases public; ``marks=public`` works inside ``pytest.param``.
    """

    def __call__(self, *values: Any, id: str | None = None) -> Any:  # noqa: A002
        if (
            len(values) == 1
            and id is None
            and (callable(values[0]) and hasattr(values[0], "__code__"))
        ):
            return super().__call__(values[0])
        return pytest.param(*values, marks=self, id=id)


public = _Public(Mark(PUBLIC_MARK, (), {}, _ispytest=True), _ispytest=True)


def _first_line(text: str, limit: int = 300) -> str:
    line = text.strip().splitlines()[0] if text.strip() else ""
    return line if len(line) <= limit else line[: limit - 1] + "…"


def describe_failure(exc: BaseException) -> tuple[str, str | None, str | None, Any]:
    """Message, expected repr, got repr and images (or None) for a failed case."""
    if isinstance(exc, SubmissionError):
        return exc.message, None, None, None
    if isinstance(exc, AssertionError) and hasattr(exc, "expected") and hasattr(exc, "got"):
        expected, got = exc.expected, exc.got
        pictures = render.images(expected, got) if getattr(exc, "is_image", False) else None
        message = _first_line(str(exc)) or "the answer does not match the reference"
        return message, render.short_repr(expected), render.short_repr(got), pictures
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


class GraderPlugin:
    """Feeds one submission to one suite's tests and collects the outcomes."""

    def __init__(
        self,
        submission: Submission,
        *,
        public_only: bool = False,
        questions: Iterable[str] | None = None,
    ) -> None:
        self.submission_object = submission
        self.public_only = public_only
        self.questions = set(questions) if questions is not None else None
        self.items: list[pytest.Item] = []
        self.outcomes: dict[str, dict[str, Any]] = {}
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
        config.addinivalue_line("markers", f"{QUESTION_MARK}(name, points): a graded question")
        config.addinivalue_line("markers", f"{PUBLIC_MARK}: a case check() shows the learner")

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
            self.hidden_from = len(self.submission_object.warnings)

    @pytest.fixture
    def submission(self, request: pytest.FixtureRequest) -> Submission:
        mark = request.node.get_closest_marker(QUESTION_MARK)
        self.submission_object._begin(mark.kwargs["name"] if mark else None, request.node.name)
        return self.submission_object

    @pytest.hookimpl(wrapper=True)
    def pytest_runtest_makereport(self, item: pytest.Item, call: pytest.CallInfo[None]) -> Any:
        report = yield
        if call.when == "teardown" or item.nodeid in self.outcomes:
            return report
        if report.skipped:
            self.outcomes[item.nodeid] = {"skipped": True}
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
            calls = getattr(self.submission_object, "_calls", [])
            printed = "\n".join(c.output for c in calls if c.output)
            self.outcomes[item.nodeid] = {
                "passed": False,
                "message": message,
                "expected": expected,
                "got": got,
                "images": pictures,
                "input": self._input(),
                "output": printed or None,
            }
        elif call.when == "call":
            calls = getattr(self.submission_object, "_calls", [])
            value = calls[-1].value if calls and calls[-1].returned else None
            pictures = None
            if self.public_only and render.is_image(value) and min(value.shape[:2]) >= 8:
                pictures = {"got": render.png_uri(value)}
            self.outcomes[item.nodeid] = {
                "passed": True,
                "got": None if value is None else render.short_repr(value),
                "input": self._input(),
                "images": pictures,
            }
        return report

    def _input(self) -> str | None:
        calls = getattr(self.submission_object, "_calls", [])
        if not calls:
            return None
        text = "; ".join(render.call_repr(c.name, c.args, c.kwargs) for c in calls[:3])
        return text + ("; …" if len(calls) > 3 else "")

    def questions_result(self) -> list[QuestionResult]:
        by_name: dict[str, QuestionResult] = {}
        for item in self.items:
            outcome = self.outcomes.get(item.nodeid)
            if outcome is None or outcome.get("skipped"):
                continue
            name = item.get_closest_marker(QUESTION_MARK).kwargs["name"]
            result = by_name.setdefault(name, QuestionResult(name, self.points[name]))
            result.cases.append(
                CaseResult(
                    question=name,
                    case=item.name,
                    passed=outcome["passed"],
                    points=0.0,
                    max_points=0.0,
                    message=outcome.get("message", ""),
                    public=item.get_closest_marker(PUBLIC_MARK) is not None,
                    input=outcome.get("input"),
                    expected=outcome.get("expected"),
                    got=outcome.get("got"),
                    images=outcome.get("images"),
                    output=outcome.get("output"),
                )
            )
        for result in by_name.values():
            share = result.points / len(result.cases)
            for case in result.cases:
                case.max_points = share
                case.points = share if case.passed else 0.0
        return list(by_name.values())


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
def _ini_file() -> str:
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
        What the ``submission`` fixture hands the tests.
    public_only : bool
        Run only the cases marked :data:`public` (what ``check()`` shows).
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
    result = SubmissionResult(submission=name or notebook, notebook=notebook)
    result.sandbox = submission.sandbox
    try:
        suite = suite_for(notebook, suites_dir)
    except KeyError as exc:
        result.error = str(exc.args[0])
        return result
    plugin = GraderPlugin(submission, public_only=public_only, questions=questions)
    _forget_module(suite.path)
    args = [
        str(suite.path),
        "-c",
        _ini_file(),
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
    result.warnings = learner + plugin.warnings
    if plugin.errors:
        result.error = _first_line("; ".join(plugin.errors), 2000)
    elif code not in (
        pytest.ExitCode.OK,
        pytest.ExitCode.TESTS_FAILED,
        pytest.ExitCode.NO_TESTS_COLLECTED,
    ):
        result.error = (
            f"the question suite could not run (pytest exit {int(code)}): {log.getvalue()[-1500:]}"
        )
    result.questions = plugin.questions_result()
    result.walls = list(submission.walls)
    return result
