"""What grading produces: one small dataclass per level, each with ``to_dict``.

A :class:`CaseResult` is one test case (one pytest item), a
:class:`QuestionResult` gathers the cases of one graded function, and a
:class:`SubmissionResult` is one notebook of one learner. Exporters in
``grader/report/`` read these and nothing else.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any


@dataclass
class CaseResult:
    """One test case.

    ``points`` is what the case earned (``max_points`` when it passed, else 0);
    ``max_points`` is the question's points divided by its number of cases.
    ``input`` is the call the test made (``"rotation_2d(1.5)"``), ``expected``
    and ``got`` are short reprs (``expected`` only where a comparison failed),
    ``images`` holds the pictures themselves, as arrays, for image-valued
    answers that did not match (``"expected"`` and ``"got"``; ``"got"`` alone
    for a matching picture shown by ``check()``): the reports draw them
    (:func:`grader.report.answers.images`), and :meth:`to_dict` leaves them
    out. ``output`` is what the learner's function printed in a failed case
    (sandboxed runs only).
    """

    question: str
    case: str
    passed: bool
    points: float
    max_points: float
    message: str = ""
    public: bool = False
    input: str | None = None
    expected: str | None = None
    got: str | None = None
    images: dict[str, Any] | None = None
    output: str | None = None

    def to_dict(self) -> dict[str, Any]:
        """The case as plain data (its pictures left out: they are the reports' to draw)."""
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name != "images"}


@dataclass
class QuestionResult:
    """One graded function: its points and its cases (score = points × passed / cases)."""

    question: str
    points: float
    cases: list[CaseResult] = field(default_factory=list)

    @property
    def passed(self) -> int:
        return sum(case.passed for case in self.cases)

    @property
    def score(self) -> float:
        if not self.cases:
            return 0.0
        return self.points * self.passed / len(self.cases)

    def to_dict(self) -> dict[str, Any]:
        return {
            "question": self.question,
            "score": self.score,
            "points": self.points,
            "passed": self.passed,
            "cases": [case.to_dict() for case in self.cases],
        }


@dataclass
class SubmissionResult:
    """One notebook of one learner.

    ``error`` is set when the notebook could not be graded at all (not a
    notebook, no suite for it, a duplicate name); ``warnings`` lists what went
    wrong without costing the whole notebook (a cell that raised, a magic that
    was skipped, a restart of the learner's process). ``sandbox`` names the
    isolation used: ``"bubblewrap"``, ``"fallback"``, ``"none"`` or ``"in-process"``,
    and ``walls`` what held around the learner's code (``"seccomp"``,
    ``"landlock v7"``, ``"cgroup memory 1024 MiB"``, ...; see ``grader/sandbox.py``);
    :attr:`isolation` says both in one line.
    """

    submission: str
    notebook: str | None = None
    path: str | None = None
    questions: list[QuestionResult] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    error: str | None = None
    sandbox: str | None = None
    walls: list[str] = field(default_factory=list)
    seconds: float | None = None

    @property
    def total(self) -> float:
        return sum(q.score for q in self.questions)

    @property
    def max(self) -> float:
        return sum(q.points for q in self.questions)

    @property
    def isolation(self) -> str:
        """The mode and its walls in one line: ``"bubblewrap (namespaces, uid, seccomp, ...)"``."""
        if not self.sandbox:
            return ""
        return self.sandbox + (f" ({', '.join(self.walls)})" if self.walls else "")

    @property
    def cases(self) -> list[CaseResult]:
        return [case for q in self.questions for case in q.cases]

    def question(self, name: str) -> QuestionResult:
        """The result of the question ``name``; ``KeyError`` when the suite has none."""
        for q in self.questions:
            if q.question == name:
                return q
        raise KeyError(name)

    def to_dict(self) -> dict[str, Any]:
        return {
            "submission": self.submission,
            "notebook": self.notebook,
            "path": self.path,
            "total": self.total,
            "max": self.max,
            "error": self.error,
            "warnings": list(self.warnings),
            "sandbox": self.sandbox,
            "walls": list(self.walls),
            "questions": [q.to_dict() for q in self.questions],
        }
