"""``check()`` for the notebook, ``grader check NOTEBOOK`` for the terminal.

In the notebook the learner's own functions are tested in process (it is the
learner's own machine): :class:`NamespaceSubmission` passes arguments and
answers through the same wire encoding as the sandbox, so both paths see the
same values, and only the question's public cases run. In a terminal,
:func:`main` grades a whole notebook through the sandbox, as ``grader grade``
would, and prints a summary.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

from grader import wire
from grader.errors import SubmissionError, exception_names
from grader.results import QuestionResult, SubmissionResult
from grader.submission import Call, Submission


class NamespaceSubmission(Submission):
    """Answers from a dict of functions, in this process.

    Examples
    --------
    >>> sub = NamespaceSubmission({"twice": lambda x: 2 * x})
    >>> sub.answer(Call("twice", (21,)))
    42
    >>> sub.answer(Call("thrice", (1,)))
    Traceback (most recent call last):
    ...
    grader.errors.SubmissionError: the notebook defines no function thrice
    """

    sandbox = "in-process"

    def __init__(self, namespace: Mapping[str, Any]) -> None:
        super().__init__()
        self._namespace = namespace

    def answer(self, call: Call) -> Any:
        name = call.name
        function = self._namespace.get(name)
        if function is None:
            raise SubmissionError("missing", f"the notebook defines no function {name}")
        if not callable(function):
            raise SubmissionError(
                "missing", f"{name} is a {wire.describe(function)}, not a function"
            )
        args, kwargs = wire.roundtrip(tuple(call.args)), wire.roundtrip(dict(call.kwargs))
        try:
            value = function(*args, **kwargs)
        except Exception as exc:  # the learner's error is the answer being graded
            raise SubmissionError(
                "raised",
                f"{name} raised {type(exc).__name__}: {str(exc)[:300]}",
                exc_type=type(exc).__name__,
                exc_mro=exception_names(type(exc)),
            ) from None
        try:
            return wire.roundtrip(value)
        except wire.UnsupportedValue as exc:
            raise SubmissionError("unsupported", _unsupported(name, str(exc))) from None


def _unsupported(name: str, what: str) -> str:
    return (
        f"{name} returned {what}: only numbers, strings, lists, tuples, dicts "
        "and numeric numpy arrays can be graded"
    )


class CheckResult(QuestionResult):
    """What ``check()`` returns: a table in the notebook, a summary in a terminal.

    ``check()`` shows the table itself (so that it appears wherever the call is
    in the cell); when the call is also the cell's last line, IPython would show
    the returned value a second time, so that one display is skipped.
    """

    _shown_in: int | None = None

    def _repr_html_(self) -> str:
        from grader.report.html import question_table

        return question_table(self)

    def __str__(self) -> str:
        from grader.report.text import question_text

        return question_text(self)

    def _ipython_display_(self) -> None:
        from IPython import get_ipython
        from IPython.display import HTML, display

        shell = get_ipython()
        if shell is not None and self._shown_in == shell.execution_count:
            self._shown_in = None
            return
        display(HTML(self._repr_html_()))

    def __repr__(self) -> str:
        return str(self)


def _notebook_of(name: str, suites_dir: str | os.PathLike[str] | None) -> str:
    """The notebook whose suite grades the question ``name``."""
    from grader.suites import find_suites

    for notebook, suite in find_suites(suites_dir).items():
        if name in suite.questions:
            return notebook
    raise LookupError(f"no question is called {name!r}")


def check(
    name_or_function: str | Callable[..., Any],
    namespace: Mapping[str, Any] | None = None,
    *,
    suites_dir: str | os.PathLike[str] | None = None,
    display: bool = True,
) -> QuestionResult:
    """Run the public cases of one question against the learner's function.

    Parameters
    ----------
    name_or_function : str or function
        The question, by name (``"rotation_2d"``) or as the function itself.
    namespace : mapping, optional
        Where to find the function by name; by default the notebook's
        (``get_ipython().user_ns``). A function passed itself is used as is.
    display : bool
        Show the table in the notebook (an HTML table where IPython can show
        one); the result is returned either way.

    Returns
    -------
    CheckResult
        A :class:`~grader.results.QuestionResult`: its cases, with input,
        expected, got and pass; ``score`` and ``points``.
    """
    from grader.plugin import run_suite

    if callable(name_or_function) and not isinstance(name_or_function, str):
        name = getattr(name_or_function, "__name__", None)
        if not isinstance(name, str):
            raise ValueError(
                f"name_or_function must be a name or a function; got {name_or_function!r}"
            )
        namespace = {name: name_or_function}
    elif isinstance(name_or_function, str):
        name = name_or_function
        if namespace is None:
            namespace = _user_namespace()
    else:
        raise ValueError(f"name_or_function must be a name or a function; got {name_or_function!r}")
    notebook = _notebook_of(name, suites_dir)
    result = run_suite(
        notebook,
        NamespaceSubmission(namespace),
        public_only=True,
        questions=[name],
        suites_dir=suites_dir,
    )
    if result.error:
        raise RuntimeError(f"check({name!r}) could not run: {result.error}")
    try:
        found = result.question(name)
    except KeyError:
        found = QuestionResult(name, 0.0)
    outcome = CheckResult(found.question, found.points, found.cases)
    if display:
        _show(outcome)
    return outcome


def _user_namespace() -> Mapping[str, Any]:
    try:
        from IPython import get_ipython
    except ImportError:
        get_ipython = None
    shell = get_ipython() if get_ipython is not None else None
    if shell is None:
        raise ValueError(
            "check(name) looks the function up in the notebook; outside one pass "
            "namespace=globals() or the function itself"
        )
    return shell.user_ns


def _show(outcome: CheckResult) -> None:
    try:
        from IPython import get_ipython
        from IPython.display import HTML, display
    except ImportError:
        print(outcome)
        return
    shell = get_ipython()
    if shell is None:
        print(outcome)
    else:
        display(HTML(outcome._repr_html_()))
        outcome._shown_in = shell.execution_count


def public_only(result: SubmissionResult) -> tuple[SubmissionResult, int]:
    """The result with its public cases only (scored on those), and how many were left out.

    Examples
    --------
    >>> from grader.results import CaseResult, QuestionResult, SubmissionResult
    >>> cases = [CaseResult("f", "a", True, 1.0, 1.0, public=True),
    ...          CaseResult("f", "b", False, 0.0, 1.0)]
    >>> result = SubmissionResult("s", questions=[QuestionResult("f", 2.0, cases)])
    >>> shown, left_out = public_only(result)
    >>> [c.case for c in shown.cases], left_out, shown.total
    (['a'], 1, 2.0)
    """
    questions = []
    left_out = 0
    for question in result.questions:
        cases = [c for c in question.cases if c.public]
        left_out += len(question.cases) - len(cases)
        share = question.points / len(cases) if cases else 0.0
        cases = [replace(c, max_points=share, points=share if c.passed else 0.0) for c in cases]
        questions.append(QuestionResult(question.question, question.points, cases))
    return replace(result, questions=questions), left_out


def main(
    notebook: str,
    *,
    timeout: float | None = None,
    suites_dir: str | None = None,
    secret_file: str | os.PathLike[str] | None = None,
) -> int:
    """``grader check NOTEBOOK``: grade one notebook in the sandbox and print a summary.

    Only the public cases are shown (and scored), as ``check()`` shows them in
    the notebook, unless the instructor's secret is given (``secret_file``, or
    ``$GRADER_SECRET`` / ``$GRADER_SECRET_FILE``): then every case, the hidden
    ones drawn from it.
    """
    from grader import hidden
    from grader.grade import grade_one
    from grader.report.text import submission_text

    if secret_file is not None:
        # Checked here, so that a wrong path is an error, not a development seed.
        hidden.read_secret_file(secret_file)
        os.environ[hidden.SECRET_FILE_ENV] = str(Path(secret_file).resolve())
    with_secret = hidden.secret() is not None
    hide = [str(Path(secret_file).resolve())] if secret_file is not None else []
    result = grade_one(notebook, timeout=timeout, suites_dir=suites_dir, hide=hide)
    left_out = 0
    if not with_secret:
        result, left_out = public_only(result)
    print(submission_text(result))
    if left_out:
        print(
            f"({left_out} hidden case{'s' if left_out != 1 else ''} not shown: they are graded "
            "with the instructor's secret)"
        )
    sys.stdout.flush()
    return 1 if result.error else 0
