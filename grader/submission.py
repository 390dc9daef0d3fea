"""The object behind the suites' ``submission`` fixture.

``submission.rotation_2d(theta)`` calls the learner's function of that name
and returns its answer as plain data (see :mod:`grader.wire`). Two kinds
exist: :class:`grader.sandbox.SandboxSubmission` (a child process, for
``grader grade``) and :class:`grader.check.NamespaceSubmission` (the
learner's own namespace, for ``check()`` in the notebook). The suite cannot
tell them apart; both record the calls of each case for the feedback.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass
class Call:
    """One call a test made: its name and arguments, what came back, what it printed."""

    name: str
    args: tuple[Any, ...]
    kwargs: dict[str, Any] = field(default_factory=dict)
    returned: bool = False
    value: Any = None
    output: str | None = None


class Submission:
    """Base class: turns attribute access into calls of :meth:`_call`."""

    sandbox = "in-process"
    # What held around the learner's code (``grader.sandbox``); none in this process.
    walls: tuple[str, ...] = ()

    def __init__(self) -> None:
        self._calls: list[Call] = []
        self._question: str | None = None
        self.warnings: list[str] = []

    def __getattr__(self, name: str) -> Any:
        # Private names stay real attributes so that introspection (pytest,
        # copy, repr) never turns into a call of learner code.
        if name.startswith("_"):
            raise AttributeError(name)

        def call(*args: Any, **kwargs: Any) -> Any:
            return self._record(name, args, kwargs)

        call.__name__ = call.__qualname__ = name
        return call

    def _record(self, name: str, args: tuple[Any, ...], kwargs: dict[str, Any]) -> Any:
        entry = Call(name, args, dict(kwargs))
        self._calls.append(entry)
        value = self._call(name, args, kwargs)
        entry.returned, entry.value = True, value
        return value

    def _begin(self, question: str | None, case: str) -> None:
        """Called by the plugin before each case of ``question``."""
        self._question = question
        self._calls = []

    def _call(self, name: str, args: tuple[Any, ...], kwargs: dict[str, Any]) -> Any:
        raise NotImplementedError

    def close(self) -> None:
        """Release what the submission holds (a child process); idempotent."""

    def __enter__(self) -> Submission:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"<{type(self).__name__} ({self.sandbox})>"
