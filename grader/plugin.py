"""The pytest plugin behind the suites: markers, the ``submission`` fixture, outcomes.

A suite marks each graded function with :func:`question` and the cases the
learner may see with :func:`public` (both registered markers:
``grader_question`` and ``grader_public``); :func:`run_cases` runs one suite
in-process against one submission and gives its :class:`SuiteRun`, and
:func:`run_suite` the same as a :class:`grader.results.SubmissionResult`.
"""

from __future__ import annotations

import ast
import contextlib
import copy
import hashlib
import inspect
import io
import os
import re
import sys
import threading
import warnings
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from grader import hidden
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
        # Every item the suite has, in its order, and why it failed to load (collection).
        self.collected: list[pytest.Item] = []
        self.load_errors: list[str] = []
        # Each item's question mark and whether it is public (marks do not change).
        self._marks: dict[str, tuple[pytest.Mark | None, bool]] = {}
        self.begin(submission, public_only=public_only, questions=questions)

    def begin(
        self,
        submission: Submission | None,
        *,
        public_only: bool = False,
        questions: Iterable[str] | None = None,
    ) -> None:
        """Forget the last run: the next cases are ``submission``'s (see :class:`KeptSuite`)."""
        # Not ``self.submission``: that name is the fixture's.
        self.recorder = Recorder(submission)
        self.public_only = public_only
        self.questions = set(questions) if questions is not None else None
        self.items: list[pytest.Item] = []
        self.outcomes: dict[str, Outcome] = {}
        self.skipped: set[str] = set()
        self.points: dict[str, float] = {}
        self.errors: list[str] = list(self.load_errors)
        self.warnings: list[str] = []
        self.interrupted = False
        # How many of the submission's warnings came before the first hidden case.
        self.hidden_from: int | None = None

    def _marked(self, item: pytest.Item) -> tuple[pytest.Mark | None, bool]:
        marks = self._marks.get(item.nodeid)
        if marks is None:
            marks = (
                item.get_closest_marker(QUESTION_MARK),
                item.get_closest_marker(PUBLIC_MARK) is not None,
            )
            self._marks[item.nodeid] = marks
        return marks

    def question_mark(self, item: pytest.Item) -> pytest.Mark | None:
        """The item's ``grader_question`` mark (None: it has none)."""
        return self._marked(item)[0]

    def is_public(self, item: pytest.Item) -> bool:
        """Whether the item is a :func:`public` case."""
        return self._marked(item)[1]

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
            self.load_errors.append(f"the question suite failed to load: {why}")
            self.errors.append(self.load_errors[-1])

    def pytest_collection_modifyitems(
        self, config: pytest.Config, items: list[pytest.Item]
    ) -> None:
        self.collected = list(items)
        order, drop = self.select(items)
        if drop:
            config.hook.pytest_deselected(items=drop)
        items[:] = order

    def select(self, items: list[pytest.Item]) -> tuple[list[pytest.Item], list[pytest.Item]]:
        """The items this run grades, in the order they run, and those it leaves out.

        Sets :attr:`items` (the graded ones in the suite's order) and :attr:`points`.
        """
        keep, drop = [], []
        for item in items:
            mark = self.question_mark(item)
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
            if not wanted or (self.public_only and not self.is_public(item)):
                drop.append(item)
            else:
                keep.append(item)
        # Every public case runs before any hidden one: what a learner's code prints or
        # raises in a public case (shown in full everywhere) was then produced before it
        # saw any hidden input. The results keep the suite's order (self.items).
        self.items = list(keep)
        order = sorted(keep, key=lambda item: not self.is_public(item))
        return order, drop

    def pytest_runtest_setup(self, item: pytest.Item) -> None:
        if self.hidden_from is None and not self.is_public(item):
            self.hidden_from = len(self.recorder.submission.warnings)

    @pytest.fixture
    def submission(self, request: pytest.FixtureRequest) -> Any:
        mark = request.node.get_closest_marker(QUESTION_MARK)
        self.recorder.begin(mark.kwargs["name"] if mark else None, request.node.name)
        return self.recorder.functions

    @pytest.hookimpl(wrapper=True)
    def pytest_runtest_makereport(self, item: pytest.Item, call: pytest.CallInfo[None]) -> Any:
        report = yield
        if call.when != "teardown":
            exc = call.excinfo.value if call.excinfo is not None else None
            outcome = "skipped" if report.skipped else "failed" if report.failed else "passed"
            self.record(item, call.when, outcome, exc, lambda: report.longreprtext)
        return report

    def record(
        self,
        item: pytest.Item,
        when: str,
        outcome: str,
        exc: BaseException | None,
        longrepr: Any = lambda: "",
    ) -> None:
        """Note what one phase (``"setup"`` or ``"call"``) of a case came to.

        ``outcome`` is ``"passed"``, ``"failed"`` or ``"skipped"``; ``exc`` what the
        phase raised (None: nothing), ``longrepr`` gives pytest's text of a failure
        that raised nothing. The first phase that fails or skips decides the case.
        """
        if item.nodeid in self.outcomes or item.nodeid in self.skipped:
            return
        calls = self.recorder.calls
        if outcome == "skipped":
            self.skipped.add(item.nodeid)
        elif outcome == "failed":
            if exc is None:
                message, expected, got, pictures = _first_line(longrepr()), None, None, None
            else:
                message, expected, got, pictures = describe_failure(exc)
            printed = "\n".join(c.output for c in calls if c.output)
            self.outcomes[item.nodeid] = Outcome(
                False, message, _inputs(calls), expected, got, pictures, printed or None
            )
        elif when == "call":
            value = calls[-1].value if calls and calls[-1].returned else None
            pictures = None
            if self.public_only and answers.is_image(value) and min(value.shape[:2]) >= 8:
                pictures = {"got": value}
            got = None if value is None else answers.short_repr(value)
            self.outcomes[item.nodeid] = Outcome(
                True, input=_inputs(calls), got=got, images=pictures
            )

    def questions_result(self) -> list[QuestionResult]:
        """Each question's cases, scored: ``points / cases`` for each case that passed."""
        cases: dict[str, list[tuple[pytest.Item, Outcome]]] = {}
        for item in self.items:
            outcome = self.outcomes.get(item.nodeid)
            if outcome is not None:
                name = self.question_mark(item).kwargs["name"]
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
                            public=self.is_public(item),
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


def ini_file() -> str:
    """An empty pytest config of the grader's own, so the project's addopts never apply to suites.

    It ships beside this module (``grader/suites.ini``), where only whoever
    installed the course can write: a predictable path in a shared ``/tmp``
    could be planted by another user with options that import their code,
    and a private temporary folder per process was left behind by every
    process that ended without running its exit handlers (a killed worker).
    """
    return str(Path(__file__).with_name("suites.ini"))


# Warnings that only the grader words (a cell number, a question, a time): kept as they are.
# A cell of the graded notebook, or of another one it is built from ("05_x, cell 3").
_WHERE = r"(?:\d\d_\w+, )?cell \d+"
_GRADER_WORDED = re.compile(
    rf"^({_WHERE} did not finish within [\d.]+ s"
    rf"|{_WHERE} ended the notebook's process \(it [\w ,-]+\)"
    r"|question \w+: \w+ timed out after [\d.]+ s)"
)
_CELL = re.compile(rf"^{_WHERE}(?:, line \d+)?")


def _after_hidden(warning: str) -> str:
    """A warning raised after hidden cases began, without text the learner's code chose.

    Examples
    --------
    >>> _after_hidden("cell 3, line 2 raised ValueError: [0.123, 4.56]")
    'cell 3, line 2: an error after hidden cases began (its text is withheld)'
    >>> _after_hidden("05_x, cell 4 raised NameError: name 'secret' is not defined")
    '05_x, cell 4: an error after hidden cases began (its text is withheld)'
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


def _args(suite: Suite) -> list[str]:
    """pytest's command line for one suite (our own empty config, no plugins of the host)."""
    return [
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


class KeptSuite:
    """One suite collected once in this process, its cases called directly per submission.

    What does not depend on the submission (the imported suite, with the hidden
    inputs it drew from the secret, and its collected cases) is made once, by
    a collect-only pytest run. Each :meth:`run` gives the cases a fresh
    ``submission`` (and so a fresh child) and fresh copies of their parameters,
    and calls each test function as pytest's runner would, inside the warning
    filters pytest's configuration sets. Only a suite whose every case is
    plain (see :func:`_plain_suite`) is run this way (``direct``); any other
    suite, and one that fails to load, is never kept: :func:`run_cases` runs
    it through ``pytest.main`` for each submission.
    """

    def __init__(self, suite: Suite) -> None:
        self.plugin = GraderPlugin(None)
        _forget_module(suite.path)
        log = io.StringIO()
        with contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
            code = pytest.main([*_args(suite), "--collect-only"], plugins=[self.plugin])
        self.loaded = code == pytest.ExitCode.OK and not self.plugin.load_errors
        self.items = list(self.plugin.collected)
        self.direct = self.loaded and _plain_suite(suite, self.items)
        # Each case's arguments by name, and each run's own copy of every case's parameters
        # (as a fresh import gave them).
        self._arguments = {
            item.nodeid: tuple(inspect.signature(item.function).parameters)
            for item in (self.items if self.direct else ())
        }
        # A case whose parameters are all immutable (numbers, strings, tuples of them)
        # needs no fresh copy: nothing a run does can change them.
        self._params = [
            copy.deepcopy(item.callspec.params)
            if hasattr(item, "callspec") and not _immutable(item.callspec.params)
            else None
            for item in self.items
        ]

    def run(
        self,
        submission: Submission,
        *,
        public_only: bool = False,
        questions: Iterable[str] | None = None,
    ) -> GraderPlugin:
        """Run the suite's cases against ``submission``; the plugin holds the outcomes."""
        if not self.direct:
            raise ValueError("only a suite of plain cases (direct) is run by KeptSuite.run")
        plugin = self.plugin
        plugin.begin(submission, public_only=public_only, questions=questions)
        order, _ = plugin.select(self.items)
        for item, params in zip(self.items, self._params, strict=True):
            if params is not None:
                item.callspec.params.update(copy.deepcopy(params))
        # The filters pytest sets around each case (its Config._catch_configured_warnings,
        # with our command line's -W and an empty ini); what they record is dropped, as
        # pytest's terminal would only show it.
        with warnings.catch_warnings(record=True):
            if not sys.warnoptions:
                warnings.filterwarnings("always", category=DeprecationWarning)
                warnings.filterwarnings("always", category=PendingDeprecationWarning)
            warnings.filterwarnings("ignore", category=pytest.PytestAssertRewriteWarning)
            for item in order:
                self._run_direct(item)
        return plugin

    def _run_direct(self, item: pytest.Function) -> None:
        """One case as pytest's runner calls it, for a case :func:`_plain_suite` admits."""
        plugin = self.plugin
        plugin.pytest_runtest_setup(item)
        mark = plugin.question_mark(item)
        plugin.recorder.begin(mark.kwargs["name"] if mark else None, item.name)
        params = item.callspec.params if hasattr(item, "callspec") else {}
        arguments = {
            name: plugin.recorder.functions if name == "submission" else params[name]
            for name in self._arguments[item.nodeid]
        }
        exc: BaseException | None = None
        try:
            item.function(**arguments)
        except (KeyboardInterrupt, pytest.exit.Exception):
            raise
        except BaseException as raised:  # noqa: BLE001  pytest's runner takes them all too
            exc = raised
        if exc is None:
            outcome = "passed"
        elif isinstance(exc, pytest.skip.Exception | pytest.xfail.Exception):
            outcome = "skipped"  # pytest reports an imperative xfail as skipped too
        else:
            outcome = "failed"
        plugin.record(item, "call", outcome, exc)


_ATOMS = frozenset({int, float, complex, str, bytes, bool, type(None)})


def _immutable(params: dict[str, Any]) -> bool:
    """Whether every value of ``params`` is an immutable atom, or a tuple of such (nested).

    Atoms are the built-in numbers, strings and None, and numpy's scalars; exactly
    those types, not a subclass (which could carry attributes of its own).
    """

    def atom(value: Any, depth: int = 0) -> bool:
        kind = type(value)
        if kind is tuple:
            return depth < 8 and all(atom(v, depth + 1) for v in value)
        if kind in _ATOMS:
            return True
        import numpy as np

        return isinstance(value, np.generic) and kind.__module__ == "numpy"

    return all(atom(v) for v in params.values())


_PLAIN_MARKS = frozenset({QUESTION_MARK, PUBLIC_MARK, "parametrize"})


def _plain_suite(suite: Suite, items: list[pytest.Item]) -> bool:
    """Whether every case is a plain function of ``submission`` and its parameters.

    Such a case needs nothing of pytest's run-test protocol but the call itself:
    no fixture but the plugin's ``submission`` (no autouse or xunit setup, no
    ``submission`` of the suite's own or of a ``conftest.py``), no mark but
    :func:`question`, :func:`public` and ``parametrize``, no class, no async
    function, no parameter with a default, and no bare ``assert`` in the
    suite (pytest words those while a case runs).
    """
    try:
        tree = ast.parse(suite.path.read_bytes())
    except (OSError, SyntaxError, ValueError):
        return False
    if any(isinstance(node, ast.Assert) for node in ast.walk(tree)):
        return False
    folder = suite.path.resolve().parent
    if any((d / "conftest.py").exists() for d in (folder, *folder.parents)):
        return False
    plain = (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)
    for item in items:
        if type(item) is not pytest.Function or item.cls is not None:
            return False
        if "submission" in vars(item.module) or inspect.iscoroutinefunction(item.function):
            return False
        params = set(item.callspec.params) if hasattr(item, "callspec") else set()
        if not set(item.fixturenames) <= {"submission", "request", *params}:
            return False
        arguments = inspect.signature(item.function).parameters.values()
        if any(a.kind not in plain or a.default is not a.empty for a in arguments):
            return False
        if not {a.name for a in arguments} <= {"submission", *params}:
            return False
        if any(mark.name not in _PLAIN_MARKS for mark in item.iter_markers()):
            return False
    return True


# Suites kept in this process, by file, its version and the secret that drew its hidden cases.
_KEPT: dict[tuple[str, int, int, str], KeptSuite] = {}
_KEPT_MAX = 16
_KEPT_LOCK = threading.Lock()


def _kept_key(suite: Suite) -> tuple[str, int, int, str] | None:
    """What a kept suite depends on; None when it cannot be told (then nothing is kept)."""
    try:
        stat = suite.path.stat()
        secret = hidden.secret()
    except (OSError, ValueError):
        return None
    digest = hashlib.sha256((secret or "").encode()).hexdigest()
    return (str(suite.path.resolve()), stat.st_mtime_ns, stat.st_size, digest)


def _kept(suite: Suite) -> tuple[tuple[str, int, int, str], KeptSuite] | None:
    """The kept suite for ``suite`` (collected now if need be), or None: use the plain path."""
    key = _kept_key(suite)
    if key is None:
        return None
    kept = _KEPT.pop(key, None)
    if kept is None:
        for old in [k for k in _KEPT if k[0] == key[0]]:
            del _KEPT[old]  # the file or the secret changed
        try:
            kept = KeptSuite(suite)
        except Exception:  # noqa: BLE001  the plain path runs it and words what went wrong
            return None
        if not kept.direct:
            return None
    while len(_KEPT) >= _KEPT_MAX:
        del _KEPT[next(iter(_KEPT))]
    _KEPT[key] = kept  # the most recently used last
    return key, kept


def kept_suites() -> list[str]:
    """The files of the suites kept in this process, least recently used first."""
    with _KEPT_LOCK:
        return [key[0] for key in _KEPT]


def forget_kept() -> None:
    """Forget every suite kept in this process (the next run collects afresh)."""
    with _KEPT_LOCK:
        _KEPT.clear()


def run_cases(
    suite: Suite,
    submission: Submission,
    *,
    public_only: bool = False,
    questions: Iterable[str] | None = None,
    keep: bool = False,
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
    keep : bool
        Keep the collected suite in this process for the next submission and
        call its cases directly (:class:`KeptSuite`; what a grading worker
        does), where every case is plain; the results are the same either way.

    Returns
    -------
    SuiteRun
        ``error`` is set when the suite itself could not run.
    """
    log = io.StringIO()
    plugin: GraderPlugin | None = None
    code: int | pytest.ExitCode = pytest.ExitCode.OK
    if keep and _KEPT_LOCK.acquire(blocking=False):
        try:
            found = _kept(suite)
            if found is not None:
                key, kept = found
                try:
                    with contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
                        plugin = kept.run(submission, public_only=public_only, questions=questions)
                except BaseException as exc:
                    _KEPT.pop(key, None)
                    if not isinstance(exc, Exception):
                        raise
                    plugin = kept.plugin
                    code = pytest.ExitCode.INTERNAL_ERROR
                    log.write(f"{type(exc).__name__}: {exc}")
        finally:
            _KEPT_LOCK.release()
    if plugin is None:
        plugin = GraderPlugin(submission, public_only=public_only, questions=questions)
        _forget_module(suite.path)
        with contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
            code = pytest.main(_args(suite), plugins=[plugin])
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
