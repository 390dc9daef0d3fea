"""The solution notebooks do what the reference does, on every call the suites make.

Each suite runs in process against :class:`Agreement`, a submission that answers every
call twice, by the solution notebook's function and by the reference's, and keeps each
difference: in type, dtype, shape or value (beyond ``RTOL`` and ``ATOL``, rounding), or in
the exception raised for a bad input (its class; a solution that returns where the
reference raises, or the other way round, differs too). Where the contract leaves an
answer open (``OPEN``: any valid triangulation, any order of a set of pixels, any dot order
of a halftone cell, a projection up to a factor), the suite's own comparison judges the
solution against the reference instead.

Hidden cases are drawn from the instructor's secret; each suite is run with the
development seed and with another secret (``SECRETS``), so the cases the grader draws
afresh are covered for two draws, hidden ones included. The solutions are the course's
own code: they run in this process, without the sandbox (``test_course.py`` grades them
through the real ``grader grade``).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from grader import hidden
from grader import notebook as notebook_reader
from grader.check import NamespaceSubmission
from grader.compare import (
    assert_same_pixels,
    assert_valid_triangulation,
)
from grader.errors import SubmissionError
from grader.mine import run_my_notebooks
from grader.plugin import run_suite
from grader.submission import Call, Submission
from grader.suites import find_suites
from tests.grader.test_questions import NOTEBOOKS, reference_namespace

ROOT = Path(__file__).resolve().parents[2]
SECRETS = (None, "test_solutions_agree: a second draw of the hidden cases")
RTOL = 1e-9
ATOL = 1e-12


@cache
def solution_namespace(notebook: str) -> dict[str, Any]:
    """The solution notebook's code cells (not ``demo`` or ``check``), run in one namespace,
    after the solutions it is built from (``USES``: :func:`grader.mine.run_my_notebooks`)."""
    loaded = notebook_reader.load(ROOT / "solutions" / f"{notebook}.ipynb", NOTEBOOKS)
    assert loaded.notebook == notebook and loaded.cells
    namespace: dict[str, Any] = {"__name__": f"solution_{notebook}"}
    if find_suites()[notebook].uses:
        mine = run_my_notebooks(namespace, notebook, folder=ROOT / "solutions", quiet=True)
        assert (mine.absent, mine.failed, mine.missing) == ([], [], {}), mine.summary()
    for cell in loaded.cells:
        exec(compile(cell.source, f"<{notebook} cell {cell.number}>", "exec"), namespace)  # noqa: S102
    return namespace


def _differ(got: Any, want: Any, where: str = "") -> str | None:
    """Where ``got`` differs from ``want`` (``None`` when they agree)."""
    at = f" at {where}" if where else ""
    if type(got) is not type(want):
        return f"type {type(got).__name__}, reference {type(want).__name__}{at}"
    if isinstance(want, np.ndarray):
        if got.dtype != want.dtype or got.shape != want.shape:
            return f"{got.dtype} {got.shape}, reference {want.dtype} {want.shape}{at}"
        if want.dtype.kind in "fc":
            same = np.isclose(got, want, rtol=RTOL, atol=ATOL, equal_nan=True)
        else:
            same = got == want
        if not np.all(same):
            index = tuple(int(i) for i in np.argwhere(~same)[0])
            return f"entry {list(index)}{at}: {got[index]!r}, reference {want[index]!r}"
        return None
    if isinstance(want, float):
        if math.isnan(want) and math.isnan(got):
            return None
        if got == want or math.isclose(got, want, rel_tol=RTOL, abs_tol=ATOL):
            return None
        return f"{got!r}, reference {want!r}{at}"
    if isinstance(want, list | tuple):
        if len(got) != len(want):
            return f"{len(got)} items, reference {len(want)}{at}"
        for k, (g, w) in enumerate(zip(got, want, strict=True)):
            problem = _differ(g, w, f"{where}[{k}]")
            if problem:
                return problem
        return None
    if isinstance(want, dict):
        if got.keys() != want.keys():
            return f"keys {sorted(got)}, reference {sorted(want)}{at}"
        for key in want:
            problem = _differ(got[key], want[key], f"{where}[{key!r}]")
            if problem:
                return problem
        return None
    if isinstance(want, np.generic):
        return _differ(np.asarray(got), np.asarray(want), where)
    return None if got == want else f"{got!r}, reference {want!r}{at}"


def _judged_by(compare: Callable[..., None]) -> Callable[[Call, Any, Any], str | None]:
    def judge(call: Call, got: Any, want: Any) -> str | None:
        try:
            compare(call, got, want)
        except AssertionError as exc:
            return str(exc).splitlines()[0]
        return None

    return judge


def _halftone(call: Call, got: Any, want: Any) -> None:
    from grader.questions.q06_color import assert_halftone

    gray = np.asarray(call.args[0])
    cell = call.args[1] if len(call.args) > 1 else call.kwargs.get("cell", 3)
    assert_halftone(got, want, gray, cell)


def _up_to_a_factor(call: Call, got: Any, want: Any) -> None:
    assert type(got) is np.ndarray and got.shape == want.shape, _differ(got, want)
    problem = _differ(
        got / got.flat[np.argmax(np.abs(got))], want / want.flat[np.argmax(np.abs(want))]
    )
    assert problem is None, problem


# Answers the contract leaves open, judged as the suites judge them.
OPEN: dict[str, Callable[[Call, Any, Any], str | None]] = {
    "triangulate": _judged_by(
        lambda call, got, want: assert_valid_triangulation(got, call.args[0], expected=want)
    ),
    "circle_midpoint": _judged_by(
        lambda call, got, want: assert_same_pixels(got, want, ordered=False)
    ),
    "halftone": _judged_by(_halftone),
    "parallel_projection": _judged_by(_up_to_a_factor),
    "perspective_projection": _judged_by(_up_to_a_factor),
}


def _short(outcome: Any) -> str:
    """One line of at most 120 characters: an error's message, or a value's repr."""
    text = str(outcome) if isinstance(outcome, SubmissionError) else repr(outcome)
    text = " ".join(text.split())
    return text if len(text) <= 120 else text[:119] + "…"


def _outcome(submission: Submission, call: Call) -> tuple[str, Any]:
    try:
        return "returned", submission.answer(call)
    except SubmissionError as exc:
        if exc.kind != "raised":
            raise
        return "raised", exc


class Agreement(Submission):
    """Answers each call by the solution's function, noting where the reference's differs."""

    sandbox = "in-process"

    def __init__(self, solution: dict[str, Any], reference: dict[str, Any]) -> None:
        super().__init__()
        self.solution = NamespaceSubmission(solution)
        self.reference = NamespaceSubmission(reference)
        self.calls = 0
        self.raised = 0
        self.raising: set[str] = set()  # functions the suite makes raise, in the reference
        self.disagreements: list[str] = []

    def answer(self, call: Call) -> Any:
        self.calls += 1
        got_kind, got = _outcome(self.solution, call)
        want_kind, want = _outcome(self.reference, call)
        if want_kind == "raised":
            self.raising.add(call.name)
        if got_kind == want_kind == "raised":
            self.raised += 1
            problem = (
                None
                if got.exc_type == want.exc_type
                else f"raised {got.exc_type}, reference {want.exc_type}"
            )
        elif got_kind != want_kind:
            problem = f"{got_kind} {_short(got)}, reference {want_kind} {_short(want)}"
        elif call.name in OPEN:
            problem = OPEN[call.name](call, got, want)
        else:
            problem = _differ(got, want)
        if problem:
            self.disagreements.append(f"{call.question}[{call.case}] {call.name}: {problem}")
        if got_kind == "raised":
            raise got
        return got


@functools.cache
def _agreement(notebook: str, secret: str | None) -> tuple[Agreement, Any]:
    agreement = Agreement(solution_namespace(notebook), reference_namespace(notebook))
    with pytest.MonkeyPatch.context() as patch:
        patch.delenv(hidden.SECRET_FILE_ENV, raising=False)
        if secret is None:
            patch.delenv(hidden.SECRET_ENV, raising=False)
        else:
            patch.setenv(hidden.SECRET_ENV, secret)
        result = run_suite(notebook, agreement)
    return agreement, result


@pytest.mark.parametrize("secret", SECRETS, ids=["development seed", "another secret"])
@pytest.mark.parametrize("notebook", NOTEBOOKS)
def test_the_solution_agrees_with_the_reference_on_every_call(notebook, secret):
    agreement, result = _agreement(notebook, secret)
    assert result.error is None
    assert agreement.calls >= len(result.cases) > 0
    assert agreement.disagreements == []
    failed = [f"{c.question}[{c.case}]: {c.message}" for c in result.cases if not c.passed]
    assert failed == []


@pytest.mark.parametrize("notebook", NOTEBOOKS)
def test_every_graded_function_is_in_the_solution(notebook):
    agreement, result = _agreement(notebook, None)
    namespace = solution_namespace(notebook)
    for question in result.questions:
        assert callable(namespace.get(question.question)), question.question


def test_the_secrets_draw_different_hidden_cases():
    first = hidden.seed("05_triangulation_and_barycentric", 13)
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv(hidden.SECRET_ENV, SECRETS[1])
        assert hidden.seed("05_triangulation_and_barycentric", 13) != first


def test_a_solution_that_differs_is_caught():
    """The check itself: a solution off in one entry, or raising another error, is named."""
    notebook = "01_transformations_2d"
    wrong = dict(solution_namespace(notebook))
    wrong["rotation_2d"] = lambda theta: solution_namespace(notebook)["rotation_2d"](theta) + 1e-6

    def from_homogeneous(points):
        raise TypeError("not the reference's error")

    wrong["from_homogeneous"] = from_homogeneous
    agreement = Agreement(wrong, reference_namespace(notebook))
    run_suite(notebook, agreement, questions=["rotation_2d", "from_homogeneous"])
    problems = "\n".join(agreement.disagreements)
    assert "rotation_2d[" in problems and "entry [0, 0]" in problems
    assert "raised TypeError, reference ValueError" in problems
    assert "returned" in problems  # a case where the reference returns and this one raises


def _stub_docstrings(notebook: str) -> dict[str, str]:
    """The docstring of every function the learner's released notebook defines."""
    import ast
    import json

    node = json.loads((ROOT / "notebooks" / f"{notebook}.ipynb").read_text(encoding="utf-8"))
    docs = {}
    for cell in node["cells"]:
        if cell["cell_type"] != "code":
            continue
        try:
            tree = ast.parse("".join(cell["source"]))
        except SyntaxError:
            continue
        for item in tree.body:
            if isinstance(item, ast.FunctionDef):
                docs[item.name] = ast.get_docstring(item) or ""
    return docs


@pytest.mark.parametrize("notebook", NOTEBOOKS)
def test_every_stub_says_which_error_the_grader_demands(notebook):
    """A stub whose function the suite makes raise names the error in its docstring."""
    agreement, _ = _agreement(notebook, None)
    docs = _stub_docstrings(notebook)
    silent = [name for name in sorted(agreement.raising) if "ValueError" not in docs.get(name, "")]
    assert silent == []
