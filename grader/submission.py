"""What the suites' ``submission`` fixture stands on: answers, a recorder, the learner's functions.

A :class:`Submission` answers one :class:`Call` at a time. Three kinds exist:
:class:`grader.proxy.SandboxSubmission` (a child process, for ``grader
grade``), :class:`grader.check.NamespaceSubmission` (the learner's own
namespace, for ``check()`` in the notebook) and :class:`DeadSubmission` (a
notebook that could not be read). The plugin owns a :class:`Recorder`, which
keeps the calls of the current case for the feedback; the fixture hands the
tests its :class:`LearnerFunctions`, whose every attribute is one of the
learner's functions: ``submission.rotation_2d(theta)``. The suite cannot tell
the kinds apart.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from grader.errors import SubmissionError


@dataclass
class Call:
    """One call a test made: which function with what, for which case, and what came of it.

    ``question`` and ``case`` say which case made it; ``returned`` and ``value``
    what came back; ``output`` what the function printed (set by the
    submission where it can tell).
    """

    name: str
    args: tuple[Any, ...]
    kwargs: dict[str, Any] = field(default_factory=dict)
    question: str | None = None
    case: str | None = None
    returned: bool = False
    value: Any = None
    output: str | None = None


class Submission:
    """Base class: answers calls of the learner's functions (see :meth:`answer`)."""

    sandbox = "in-process"
    # What held around the learner's code (``grader.isolation``); none in this process.
    walls: tuple[str, ...] = ()

    def __init__(self) -> None:
        self.warnings: list[str] = []

    def answer(self, call: Call) -> Any:
        """The learner's answer to ``call``, as plain data.

        Raises
        ------
        SubmissionError
            When the function gave no gradable answer.
        """
        raise NotImplementedError

    def close(self) -> None:
        """Release what the submission holds (a child process); idempotent."""

    def __enter__(self) -> Submission:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"<{type(self).__name__} ({self.sandbox})>"


class DeadSubmission(Submission):
    """Stands for a notebook that could not be read: every call fails with why.

    Examples
    --------
    >>> DeadSubmission("not a notebook").answer(Call("f", ()))
    Traceback (most recent call last):
    ...
    grader.errors.SubmissionError: not a notebook
    """

    sandbox = "none"

    def __init__(self, why: str) -> None:
        super().__init__()
        self.why = why

    def answer(self, call: Call) -> Any:
        raise SubmissionError("missing", self.why)


class Recorder:
    """The calls of the current case, made through one submission; the plugin owns it.

    Examples
    --------
    >>> from grader.check import NamespaceSubmission
    >>> recorder = Recorder(NamespaceSubmission({"twice": lambda x: 2 * x}))
    >>> recorder.begin("twice", "test_twice[21]")
    >>> recorder.functions.twice(21)
    42
    >>> [(c.name, c.args, c.value) for c in recorder.calls]
    [('twice', (21,), 42)]
    """

    def __init__(self, submission: Submission) -> None:
        self.submission = submission
        self.calls: list[Call] = []
        self.question: str | None = None
        self.case: str | None = None
        self.functions = LearnerFunctions(self)

    def begin(self, question: str | None, case: str | None = None) -> None:
        """A new case of ``question`` begins: forget the calls of the last one."""
        self.question, self.case = question, case
        self.calls = []

    def call(self, name: str, args: tuple[Any, ...], kwargs: dict[str, Any]) -> Any:
        """Call the learner's ``name`` through the submission and keep the call."""
        entry = Call(name, tuple(args), dict(kwargs), self.question, self.case)
        self.calls.append(entry)
        value = self.submission.answer(entry)
        entry.returned, entry.value = True, value
        return value


class LearnerFunctions:
    """What the ``submission`` fixture hands a test: every attribute is a learner's function.

    Names with a leading underscore stay real attributes, so that introspection
    (pytest, copy, repr) never turns into a call of learner code.
    """

    def __init__(self, recorder: Recorder) -> None:
        self._recorder = recorder

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_"):
            raise AttributeError(name)
        recorder = self._recorder

        def call(*args: Any, **kwargs: Any) -> Any:
            return recorder.call(name, args, kwargs)

        call.__name__ = call.__qualname__ = name
        return call

    def __repr__(self) -> str:
        return f"<the learner's functions ({self._recorder.submission.sandbox})>"
