"""The course as shipped: the solutions get full marks and the released notebooks zero.

Both go through the real path an instructor uses (``grader.grade.main``: the
sandboxed child, the suites, the reports), not an in-process shortcut.
"""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from grader import grade

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOKS = sorted(p.stem for p in (ROOT / "grader" / "questions").glob("q[0-9][0-9]_*.py"))


def failures(result) -> list[str]:
    return [
        f"{case.question}[{case.case}]: {case.message}" for case in result.cases if not case.passed
    ]


@pytest.fixture(scope="module")
def solutions(tmp_path_factory):
    out = tmp_path_factory.mktemp("graded-solutions")
    return out, grade.main([ROOT / "solutions"], out, jobs=2, progress=False)


@pytest.fixture(scope="module")
def released(tmp_path_factory):
    out = tmp_path_factory.mktemp("graded-notebooks")
    return out, grade.main([ROOT / "notebooks"], out, jobs=2, progress=False)


def test_every_suite_has_a_solution_and_a_learner_notebook():
    names = [stem.removeprefix("q") for stem in NOTEBOOKS]
    assert len(names) == 12
    for name in names:
        assert (ROOT / "solutions" / f"{name}.ipynb").is_file()
        assert (ROOT / "notebooks" / f"{name}.ipynb").is_file()


def test_the_solutions_get_full_marks(solutions):
    _, results = solutions
    assert len(results) == 12
    for result in results:
        assert result.error is None, result.error
        assert result.max > 0
        assert failures(result) == []
        assert result.total == pytest.approx(result.max)
        assert not [w for w in result.warnings if "raised" in w], result.warnings


def test_the_released_notebooks_get_zero(released):
    _, results = released
    assert len(results) == 12
    for result in results:
        assert result.error is None, result.error
        assert result.max > 0
        assert result.total == 0, [c.question for c in result.cases if c.passed]


def test_the_gradebook_has_a_row_and_a_page_per_notebook(solutions):
    out, results = solutions
    with open(out / "grades.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == len(results)
    assert all(float(row["total"]) == pytest.approx(float(row["max"])) for row in rows)
    for result in results:
        assert (out / f"{result.submission}.html").is_file()
        assert (out / f"{result.submission}.json").is_file()
