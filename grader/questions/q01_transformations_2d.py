"""Notebook 01, 2D transformations: the questions and their cases.

Graded (points): ``rotation_2d`` (2), ``scaling_2d`` (1), ``shear_2d`` (1),
``to_homogeneous`` (2), ``from_homogeneous`` (2), ``translation_2d`` (1),
``rotation_about_2d`` (3), ``apply`` (3), ``compose`` (2). Every answer is a
float ndarray compared entry by entry with :mod:`graphics.transforms` within
``ATOL`` = 1e-9 (``RTOL`` 1e-9 where points are large). ``from_homogeneous``
must also raise ``ValueError`` for a point with w = 0 (one case of six).
"""

from __future__ import annotations

import numpy as np
import pytest

from grader import hidden
from grader.compare import assert_close, assert_raises
from grader.plugin import public, question
from grader.questions import ATOL, RTOL
from graphics import camera
from graphics import transforms as ref

NOTEBOOK = "01_transformations_2d"
REFERENCE_MODULES = ("graphics.transforms",)


def _hidden(key: int) -> np.random.Generator:
    """Inputs of hidden cases, drawn from the instructor's secret at grading time."""
    return hidden.rng(NOTEBOOK, key)


# --- 2×2 linear maps -----------------------------------------------------------------


@question("rotation_2d", points=2)
@pytest.mark.parametrize(
    "theta",
    [
        public(0.0, id="zero"),
        public(np.pi / 2, id="pi/2"),
        pytest.param(np.pi / 6, id="pi/6"),
        pytest.param(-1.0, id="negative"),
        pytest.param(7.5, id="more than a turn"),
        pytest.param(2.9, id="obtuse"),
        pytest.param(_hidden(10).uniform(-7.0, 7.0), id="random"),
    ],
)
def test_rotation_2d(submission, theta):
    assert_close(submission.rotation_2d(theta), ref.rotation_2d(theta), shape=(2, 2), atol=ATOL)


@question("scaling_2d", points=1)
@pytest.mark.parametrize(
    "r, s",
    [
        public(2.0, 3.0, id="2, 3"),
        pytest.param(-1.0, 0.5, id="mirror"),
        pytest.param(0.0, 4.0, id="zero"),
        pytest.param(1.5, 1.5, id="uniform"),
        pytest.param(*_hidden(11).uniform(-3.0, 3.0, 2), id="random"),
    ],
)
def test_scaling_2d(submission, r, s):
    assert_close(submission.scaling_2d(r, s), ref.scaling_2d(r, s), shape=(2, 2), atol=ATOL)


@question("shear_2d", points=1)
@pytest.mark.parametrize(
    "x, y",
    [
        public(0.5, 0.0, id="x only"),
        pytest.param(0.0, -2.0, id="y only"),
        pytest.param(0.3, 1.7, id="both"),
        pytest.param(*_hidden(12).uniform(-2.0, 2.0, 2), id="random"),
    ],
)
def test_shear_2d(submission, x, y):
    assert_close(submission.shear_2d(x, y), ref.shear_2d(x, y), shape=(2, 2), atol=ATOL)


# --- Homogeneous coordinates -----------------------------------------------------------


@question("to_homogeneous", points=2)
@pytest.mark.parametrize(
    "points",
    [
        public(np.array([[1.0, 2.0], [3.0, 4.0]]), id="two points"),
        pytest.param(np.array([1.0, 2.0]), id="one point"),
        pytest.param(np.array([[1.0, -2.0, 3.0]]), id="3D"),
        pytest.param(_hidden(0).normal(size=(7, 2)) * 10, id="random 2D"),
    ],
)
def test_to_homogeneous(submission, points):
    assert_close(submission.to_homogeneous(points), ref.to_homogeneous(points), atol=ATOL)


@question("from_homogeneous", points=2)
@pytest.mark.parametrize(
    "points",
    [
        public(np.array([[2.0, 4.0, 2.0], [3.0, 6.0, 3.0]]), id="two points"),
        pytest.param(np.array([6.0, -3.0, 3.0]), id="one point"),
        pytest.param(np.array([[1.0, 2.0, 3.0, 1.0], [2.0, 4.0, 6.0, -2.0]]), id="3D"),
        pytest.param(
            np.column_stack([_hidden(1).normal(size=(6, 2)), _hidden(1).uniform(0.5, 3, 6)]),
            id="random",
        ),
        pytest.param(np.array([[1.0, 2.0, 1.0], [2.0, 4.0, 1e-3]]), id="small w"),
    ],
)
def test_from_homogeneous(submission, points):
    assert_close(
        submission.from_homogeneous(points),
        ref.from_homogeneous(points),
        atol=ATOL,
        rtol=RTOL,
    )


@question("from_homogeneous", points=2)
@pytest.mark.parametrize(
    "points", [public(np.array([[1.0, 2.0, 1.0], [1.0, 0.0, 0.0]]), id="w = 0")]
)
def test_from_homogeneous_rejects_w_zero(submission, points):
    assert_raises(submission.from_homogeneous, points, exc_type="ValueError")


@question("translation_2d", points=1)
@pytest.mark.parametrize(
    "a, b",
    [
        public(2.0, 3.0, id="2, 3"),
        pytest.param(-1.5, 0.0, id="x only"),
        pytest.param(0.25, -7.0, id="both"),
        pytest.param(*_hidden(13).uniform(-10.0, 10.0, 2), id="random"),
    ],
)
def test_translation_2d(submission, a, b):
    assert_close(submission.translation_2d(a, b), ref.translation_2d(a, b), shape=(3, 3), atol=ATOL)


@question("rotation_about_2d", points=3)
@pytest.mark.parametrize(
    "theta, center",
    [
        public(np.pi / 2, np.array([1.0, 1.0]), id="quarter about (1, 1)"),
        pytest.param(0.7, np.array([0.0, 0.0]), id="about the origin"),
        pytest.param(-2.0, np.array([3.0, -1.0]), id="negative angle"),
        pytest.param(1.1, np.array([-4.0, 2.5]), id="off centre"),
        pytest.param(0.0, np.array([5.0, 5.0]), id="zero angle"),
        pytest.param(
            _hidden(14).uniform(-np.pi, np.pi), _hidden(15).uniform(-5.0, 5.0, 2), id="random"
        ),
    ],
)
def test_rotation_about_2d(submission, theta, center):
    assert_close(
        submission.rotation_about_2d(theta, center),
        ref.rotation_about_2d(theta, center),
        shape=(3, 3),
        atol=ATOL,
    )


# --- Applying and composing ------------------------------------------------------------


def _projective_3x3() -> np.ndarray:
    m = np.eye(3)
    m[2, :2] = [0.1, -0.2]
    return m


@question("apply", points=3)
@pytest.mark.parametrize(
    "matrix, points",
    [
        public(ref.rotation_2d(np.pi / 2), np.array([[1.0, 0.0], [0.0, 2.0]]), id="2x2"),
        public(ref.translation_2d(2.0, 3.0), np.array([[1.0, 1.0]]), id="3x3 2D points"),
        pytest.param(
            ref.rotation_about_2d(0.4, [1.0, 2.0]), _hidden(2).normal(size=(6, 2)), id="affine"
        ),
        pytest.param(ref.shear_2d(0.5, 0.25), np.array([3.0, -1.0]), id="one point"),
        pytest.param(_projective_3x3(), np.array([[1.0, 2.0], [3.0, -1.0]]), id="projective"),
        pytest.param(
            ref.compose(ref.translation(1.0, 2.0, 3.0), ref.rotation_z(0.3)),
            _hidden(3).normal(size=(5, 3)),
            id="4x4 3D points",
        ),
        pytest.param(
            camera.perspective(1.2, 1.5, 0.5, 20.0),
            _hidden(6).normal(size=(5, 3)) - [0.0, 0.0, 4.0],
            id="4x4 perspective",
        ),
        pytest.param(
            np.array([[2.0, 1.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 3.0]]),
            _hidden(4).normal(size=(4, 3)),
            id="3x3 3D points",
        ),
    ],
)
def test_apply(submission, matrix, points):
    assert_close(submission.apply(matrix, points), ref.apply(matrix, points), atol=ATOL, rtol=RTOL)


@question("compose", points=2)
@pytest.mark.parametrize(
    "matrices",
    [
        public(
            (ref.translation_2d(1.0, 0.0), np.diag([2.0, 2.0, 1.0])), id="translate after scaling"
        ),
        pytest.param(
            (
                ref.translation_2d(1.0, 2.0),
                ref.rotation_about_2d(0.3, [0.0, 0.0]),
                np.diag([1.0, 3.0, 1.0]),
            ),
            id="three 3x3",
        ),
        pytest.param((ref.rotation_2d(0.5),), id="one"),
        pytest.param(
            (ref.rotation_x(0.2), ref.translation(1.0, -1.0, 2.0), ref.scaling(1.0, 2.0, 3.0)),
            id="three 4x4",
        ),
        pytest.param(
            tuple(_hidden(5).normal(size=(4, 2, 2))),
            id="four random 2x2",
        ),
    ],
)
def test_compose(submission, matrices):
    assert_close(submission.compose(*matrices), ref.compose(*matrices), atol=ATOL, rtol=RTOL)
