"""The example classes: examples/submissions (notebook 01) and examples/renderer (notebook 12)."""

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


# --- The second class: notebook 12, built from each learner's own 01-11 ---

RENDERER = EXAMPLES.parent / "renderer"


@pytest.fixture(scope="module")
def renderers(tmp_path_factory):
    out = tmp_path_factory.mktemp("graded-renderer")
    results = main([RENDERER], out, jobs=2, progress=False)
    return {(r.submission, r.notebook): r for r in results}


def _lost_cases(result):
    return {
        (q.question, c.case.split("[", 1)[1].rstrip("]"))
        for q in result.questions
        for c in q.cases
        if not c.passed
    }


def test_the_renderer_class_hands_in_twelve_notebooks_but_one(renderers):
    handed = {learner: sum(1 for s, _ in renderers if s == learner) for learner, _ in renderers}
    assert handed == {"ada": 12, "ben": 12, "cy": 12, "dee": 12, "eli": 1}
    assert all(r.error is None for r in renderers.values())


def test_the_learner_whose_pipeline_is_right_gets_full_marks_on_every_notebook(renderers):
    ada = [r for (s, _), r in renderers.items() if s == "ada"]
    assert all(r.total == r.max and r.warnings == [] for r in ada)
    assert renderers[("ada", "12_your_renderer")].max == 15


def test_affine_weights_in_09_cost_09_and_the_textured_pictures_of_12(renderers):
    assert _lost(renderers[("ben", "09_textures")]) == {"perspective_weights"}
    lost = _lost_cases(renderers[("ben", "12_your_renderer")])
    assert {
        ("render_scene", "textured plane"),
        ("render_scene", "floor through the near plane"),
    } <= (lost)
    assert {question for question, _ in lost} == {"render_scene"}


def test_no_near_plane_clip_costs_the_scene_that_crosses_it(renderers):
    result = renderers[("cy", "12_your_renderer")]
    assert _lost_cases(result) == {("render_scene", "floor through the near plane")}
    [case] = [c for c in result.question("render_scene").cases if not c.passed]
    assert "clip must have w > 0" in case.message


def test_a_reversed_depth_test_costs_the_scenes_where_something_is_hidden(renderers):
    lost = _lost_cases(renderers[("dee", "12_your_renderer")])
    assert {("render_scene", "cube behind a sphere"), ("render_scene", "flat torus")} <= lost
    assert ("render_scene", "gouraud sphere") not in lost  # a convex shape hides nothing


def test_notebook_12_alone_says_what_is_missing_and_loses_what_needs_it(renderers):
    result = renderers[("eli", "12_your_renderer")]
    assert result.warnings[0].startswith("12_your_renderer is built from your notebooks")
    assert "not handed in: 01_transformations_2d" in result.warnings[0]
    assert result.question("to_window").score == result.question("to_window").points
    assert result.question("render_scene").score == 0
    messages = {c.message for c in result.question("render_scene").cases}
    assert messages == {"render_scene raised NameError: name 'look_at' is not defined"}
