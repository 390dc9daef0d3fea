"""The question suites grade the reference full marks, empty and stub namespaces zero.

Each suite runs in process (``run_suite`` with a ``NamespaceSubmission``)
against a namespace built from its ``REFERENCE_MODULES``: the same
functions a solution notebook defines, without the sandbox.
"""

from __future__ import annotations

import importlib
import inspect
import re
from collections import Counter
from functools import cache

import pytest

from grader.check import NamespaceSubmission
from grader.plugin import run_suite
from grader.suites import find_suites

NOTEBOOKS = [
    "01_transformations_2d",
    "02_transformations_3d",
    "03_camera_and_projection",
    "04_picking",
    "05_triangulation_and_barycentric",
    "06_color",
    "07_illumination",
    "08_shading",
    "09_textures",
    "10_visible_surfaces",
    "11_rasterization",
    "12_your_renderer",
]


def reference_namespace(notebook: str) -> dict[str, object]:
    """Every public function of the suite's reference modules, by name."""
    namespace: dict[str, object] = {}
    for name in find_suites()[notebook].reference_modules:
        module = importlib.import_module(name)
        for attr, value in vars(module).items():
            if not attr.startswith("_") and inspect.isfunction(value):
                namespace[attr] = value
    return namespace


@cache
def reference_result(notebook: str):
    return run_suite(notebook, NamespaceSubmission(reference_namespace(notebook)))


def _not_implemented(*args, **kwargs):
    raise NotImplementedError("replace this with your code")


def _value_error(*args, **kwargs):
    raise ValueError("every argument is wrong")


def test_there_is_one_suite_per_notebook():
    assert list(find_suites()) == NOTEBOOKS


def test_suite_files_are_named_after_their_notebook():
    for notebook, suite in find_suites().items():
        assert suite.path.name == f"q{notebook}.py"
        assert suite.reference_modules, notebook


@pytest.mark.parametrize("notebook", NOTEBOOKS)
def test_reference_gets_full_marks(notebook):
    result = reference_result(notebook)
    assert result.error is None
    failed = [f"{c.question}[{c.case}]: {c.message}" for c in result.cases if not c.passed]
    assert failed == []
    assert result.max > 0
    assert result.total == pytest.approx(result.max)


@pytest.mark.parametrize("notebook", NOTEBOOKS)
def test_empty_namespace_gets_zero(notebook):
    result = run_suite(notebook, NamespaceSubmission({}))
    assert result.error is None
    assert result.max == pytest.approx(reference_result(notebook).max)
    assert result.total == 0
    assert all("defines no function" in c.message for c in result.cases)


@pytest.mark.parametrize("notebook", NOTEBOOKS)
def test_stubs_get_zero(notebook):
    stubs = {name: _not_implemented for name in reference_namespace(notebook)}
    result = run_suite(notebook, NamespaceSubmission(stubs))
    assert result.error is None
    assert result.max == pytest.approx(reference_result(notebook).max)
    assert result.total == 0
    # A stub that raises must not pass a case that expects a ValueError.
    assert all(not c.passed for c in result.cases)


@pytest.mark.parametrize("notebook", NOTEBOOKS)
def test_every_question_has_public_and_hidden_cases(notebook):
    for question in reference_result(notebook).questions:
        kinds = Counter(case.public for case in question.cases)
        assert kinds[True] >= 1, f"{question.question} has no public case"
        assert kinds[False] >= 1, f"{question.question} has no hidden case"


@pytest.mark.parametrize("notebook", NOTEBOOKS)
def test_public_only_runs_the_public_cases(notebook):
    full = reference_result(notebook)
    public = run_suite(
        notebook, NamespaceSubmission(reference_namespace(notebook)), public_only=True
    )
    assert public.error is None
    assert {c.question for c in public.cases} == {q.question for q in full.questions}
    assert len(public.cases) == sum(c.public for c in full.cases)
    assert all(c.passed for c in public.cases)


@pytest.mark.parametrize("notebook", NOTEBOOKS)
def test_questions_are_functions_of_the_reference(notebook):
    namespace = reference_namespace(notebook)
    for question in reference_result(notebook).questions:
        assert question.question in namespace


@pytest.mark.parametrize("notebook", NOTEBOOKS)
def test_docstring_states_what_is_graded(notebook):
    """Each suite's docstring lists its questions and their points: ``name`` (points)."""
    source = find_suites()[notebook].path.read_text(encoding="utf-8")
    docstring = source.split('"""')[1]
    graded = docstring.split("Graded (points):")[1].split(".")[0]
    claimed = {name: float(points) for name, points in re.findall(r"``(\w+)``\s+\((\d+)\)", graded)}
    actual = {q.question: q.points for q in reference_result(notebook).questions}
    assert claimed == actual


@pytest.mark.parametrize("notebook", NOTEBOOKS)
def test_each_case_calls_only_its_own_function(notebook):
    """What the mutation tests rely on: a question's cases call no other learner function."""
    for case in reference_result(notebook).cases:
        called = set(re.findall(r"(?:^|; )(\w+)\(", case.input or ""))
        assert called == {case.question}, (case.case, case.input)


def test_question_names_are_unique_across_the_course():
    names = [q.question for notebook in NOTEBOOKS for q in reference_result(notebook).questions]
    assert len(names) == len(set(names)), [n for n, k in Counter(names).items() if k > 1]


@pytest.mark.parametrize("notebook", NOTEBOOKS)
def test_case_names_are_unique_within_a_question(notebook):
    for question in reference_result(notebook).questions:
        cases = [c.case for c in question.cases]
        assert len(cases) == len(set(cases))


@pytest.mark.parametrize("notebook", NOTEBOOKS)
def test_error_cases_are_a_small_share_of_a_question(notebook):
    """Cases that expect a ValueError are at most a third of their question's cases."""
    value_errors = dict.fromkeys(reference_namespace(notebook), _value_error)
    result = run_suite(notebook, NamespaceSubmission(value_errors))
    for question in result.questions:
        passed = sum(c.passed for c in question.cases)
        assert passed <= len(question.cases) / 3, question.question
