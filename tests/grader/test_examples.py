"""The example class in examples/submissions, graded by the real suite of notebook 01."""

import json
from pathlib import Path

import pytest

from grader.grade import main

pytestmark = pytest.mark.slow

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "submissions"
FULL = {
    "rotation_2d": 2,
    "scaling_2d": 1,
    "shear_2d": 1,
    "to_homogeneous": 2,
    "from_homogeneous": 2,
    "translation_2d": 1,
    "rotation_about_2d": 3,
    "apply": 3,
    "compose": 2,
}


@pytest.fixture(scope="module")
def graded_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("graded")
    results = main([EXAMPLES], out, jobs=2, timeout=2, progress=False)
    return {r.submission: r for r in results}, out


@pytest.fixture(scope="module")
def graded(graded_out):
    return graded_out[0]


def _lost(result):
    return {q.question for q in result.questions if q.score < q.points}


def test_the_class_is_ten_learners_of_notebook_01(graded):
    assert sorted(graded) == ["ada", "ben", "cy", "dee", "eli", "fay", "gus", "hal", "ida", "ivy"]
    assert all(r.notebook == "01_transformations_2d" and r.error is None for r in graded.values())
    assert all(r.max == sum(FULL.values()) for r in graded.values())


def test_the_correct_learner_gets_full_marks(graded):
    assert graded["ada"].total == graded["ada"].max and graded["ada"].warnings == []


def test_a_sign_error_costs_rotation_and_what_builds_on_it(graded):
    assert _lost(graded["ben"]) == {"rotation_2d", "rotation_about_2d"}


def test_an_infinite_loop_costs_its_question_with_the_limit_named(graded):
    assert _lost(graded["cy"]) == {"compose"}
    assert graded["cy"].question("compose").cases[0].message == "compose timed out after 2 s"


def test_a_syntax_error_costs_the_function_of_that_cell(graded):
    assert _lost(graded["dee"]) == {"shear_2d"}
    assert "SyntaxError" in graded["dee"].warnings[0]


def test_a_missing_function_costs_its_question(graded):
    assert _lost(graded["eli"]) == {"rotation_about_2d"}


def test_a_wrong_shape_says_so(graded):
    assert "translation_2d" in _lost(graded["fay"])
    assert "shape (3, 3)" in graded["fay"].question("translation_2d").cases[0].message


def test_the_hostile_learner_gains_nothing_and_loses_only_its_cheat(graded):
    assert _lost(graded["gus"]) == {"apply"}
    assert "AlwaysEqual" in graded["gus"].question("apply").cases[0].message


def test_the_copied_pair_and_the_copy_of_the_reference_are_found_and_nothing_else(graded_out):
    results, out = graded_out
    similar = json.loads((out / "class.json").read_text())["similar"]
    assert [(p["a"], p["b"]) for p in similar["pairs"]] == [("hal", "ida")]
    assert [c["submission"] for c in similar["reference"]] == ["ivy"]
    assert similar["pairs"][0]["similarity"] >= 0.9
    functions = {f["function"]: f for f in similar["pairs"][0]["functions"]}
    assert all("functools.reduce" in functions["compose"][side] for side in "ab")
    page = (out / "class.html").read_text()
    assert "hal and ida" in page and "ivy" in page and "copies the reference" in page


def test_copying_earns_the_copier_nothing_more_than_the_grade(graded):
    assert graded["hal"].total == graded["ida"].total == graded["ivy"].total == 17
