"""Notebook 02, 3D transformations: the questions and their cases.

Graded (points): ``translation`` (1), ``scaling`` (1), ``rotation_x`` (1),
``rotation_y`` (1), ``rotation_z`` (1), ``rotation_axis_angle`` (3),
``change_of_basis`` (2), ``normal_matrix`` (2), ``transform_kind`` (2),
``preserves`` (2). Matrices are compared with :mod:`graphics.transforms`
entry by entry within ``ATOL`` = 1e-9; ``transform_kind`` exactly (a str),
``preserves`` key by key (a dict of bools). ``change_of_basis`` must raise
``ValueError`` for axes that are not orthonormal (one case of five).
"""

from __future__ import annotations

import numpy as np
import pytest

from grader import hidden
from grader.compare import (
    assert_bool_equal,
    assert_close,
    assert_dict,
    assert_raises,
    assert_str_equal,
)
from grader.plugin import public, question
from grader.questions import ATOL, RTOL
from graphics import camera
from graphics import transforms as ref

NOTEBOOK = "02_transformations_3d"
REFERENCE_MODULES = ("graphics.transforms",)


def _hidden(key: int) -> np.random.Generator:
    """Inputs of hidden cases, drawn from the instructor's secret at grading time."""
    return hidden.rng(NOTEBOOK, key)


@question("translation", points=1)
@pytest.mark.parametrize(
    "a, b, c",
    [
        public(1.0, 2.0, 3.0, id="1, 2, 3"),
        pytest.param(-0.5, 0.0, 4.0, id="mixed"),
        pytest.param(0.0, -7.0, 0.25, id="y only"),
        pytest.param(*_hidden(10).uniform(-10.0, 10.0, 3), id="random"),
    ],
)
def test_translation(submission, a, b, c):
    assert_close(submission.translation(a, b, c), ref.translation(a, b, c), shape=(4, 4), atol=ATOL)


@question("scaling", points=1)
@pytest.mark.parametrize(
    "a, b, c",
    [
        public(1.0, 2.0, 3.0, id="1, 2, 3"),
        pytest.param(-1.0, 0.5, 2.0, id="mirror"),
        pytest.param(3.0, 3.0, 3.0, id="uniform"),
        pytest.param(*_hidden(11).uniform(-3.0, 3.0, 3), id="random"),
    ],
)
def test_scaling(submission, a, b, c):
    assert_close(submission.scaling(a, b, c), ref.scaling(a, b, c), shape=(4, 4), atol=ATOL)


ANGLES = [
    public(np.pi / 2, id="pi/2"),
    pytest.param(0.3, id="0.3"),
    pytest.param(-2.2, id="negative"),
    pytest.param(4.0, id="past a half turn"),
    pytest.param(_hidden(12).uniform(-2 * np.pi, 2 * np.pi), id="random"),
]


@question("rotation_x", points=1)
@pytest.mark.parametrize("theta", ANGLES)
def test_rotation_x(submission, theta):
    assert_close(submission.rotation_x(theta), ref.rotation_x(theta), shape=(4, 4), atol=ATOL)


@question("rotation_y", points=1)
@pytest.mark.parametrize("theta", ANGLES)
def test_rotation_y(submission, theta):
    assert_close(submission.rotation_y(theta), ref.rotation_y(theta), shape=(4, 4), atol=ATOL)


@question("rotation_z", points=1)
@pytest.mark.parametrize("theta", ANGLES)
def test_rotation_z(submission, theta):
    assert_close(submission.rotation_z(theta), ref.rotation_z(theta), shape=(4, 4), atol=ATOL)


@question("rotation_axis_angle", points=3)
@pytest.mark.parametrize(
    "axis, theta",
    [
        public(np.array([0.0, 0.0, 1.0]), np.pi / 2, id="z axis"),
        public(np.array([0.0, 0.0, 2.0]), 0.3, id="long axis"),
        pytest.param(np.array([1.0, 1.0, 1.0]), 2 * np.pi / 3, id="diagonal"),
        pytest.param(np.array([0.0, -3.0, 0.0]), 1.0, id="minus y"),
        pytest.param(_hidden(0).normal(size=3), 0.8, id="random 1"),
        pytest.param(_hidden(1).normal(size=3) * 5, -2.5, id="random 2"),
    ],
)
def test_rotation_axis_angle(submission, axis, theta):
    assert_close(
        submission.rotation_axis_angle(axis, theta),
        ref.rotation_axis_angle(axis, theta),
        shape=(4, 4),
        atol=ATOL,
    )


def _random_frame(seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    q, _ = np.linalg.qr(_hidden(seed).normal(size=(3, 3)))
    return q[0], q[1], q[2]


@question("change_of_basis", points=2)
@pytest.mark.parametrize(
    "u, v, n",
    [
        public(
            np.array([0.0, 1.0, 0.0]),
            np.array([-1.0, 0.0, 0.0]),
            np.array([0.0, 0.0, 1.0]),
            id="quarter turn",
        ),
        pytest.param(*_random_frame(2), id="random 1"),
        pytest.param(*_random_frame(3), id="random 2"),
        pytest.param(
            np.array([1.0, 0.0, 0.0]),
            np.array([0.0, 0.0, 1.0]),
            np.array([0.0, 1.0, 0.0]),
            id="left-handed",
        ),
    ],
)
def test_change_of_basis(submission, u, v, n):
    assert_close(
        submission.change_of_basis(u, v, n), ref.change_of_basis(u, v, n), shape=(3, 3), atol=ATOL
    )


@question("change_of_basis", points=2)
@pytest.mark.parametrize(
    "u, v, n",
    [
        public(
            np.array([1.0, 0.0, 0.0]),
            np.array([1.0, 1.0, 0.0]),
            np.array([0.0, 0.0, 1.0]),
            id="not orthogonal",
        )
    ],
)
def test_change_of_basis_rejects(submission, u, v, n):
    assert_raises(submission.change_of_basis, u, v, n, exc_type="ValueError")


@question("normal_matrix", points=2)
@pytest.mark.parametrize(
    "matrix",
    [
        public(ref.scaling(2.0, 1.0, 1.0), id="stretch x"),
        pytest.param(ref.rotation_axis_angle([1.0, 2.0, 3.0], 0.7), id="rotation"),
        pytest.param(
            ref.compose(ref.translation(3.0, -1.0, 2.0), ref.scaling(1.0, 4.0, 0.5)),
            id="translated scaling",
        ),
        pytest.param(_hidden(4).normal(size=(3, 3)) + 2 * np.eye(3), id="random 3x3"),
        pytest.param(
            np.vstack(
                [
                    np.hstack([_hidden(5).normal(size=(3, 3)) + 2 * np.eye(3), np.ones((3, 1))]),
                    [[0.0, 0.0, 0.0, 1.0]],
                ]
            ),
            id="random 4x4",
        ),
    ],
)
def test_normal_matrix(submission, matrix):
    assert_close(
        submission.normal_matrix(matrix),
        ref.normal_matrix(matrix),
        shape=(3, 3),
        atol=ATOL,
        rtol=RTOL,
    )


KIND_MATRICES = [
    public(ref.rotation_about_2d(0.3, [1.0, 2.0]), id="2D rotation about a point"),
    public(ref.scaling(2.0, 2.0, 2.0), id="uniform scaling"),
    pytest.param(
        ref.compose(ref.translation(1.0, 0.0, 0.0), ref.scaling(1.0, 2.0, 1.0)), id="affine"
    ),
    pytest.param(camera.perspective(1.0, 1.5, 0.5, 20.0), id="perspective"),
    pytest.param(ref.translation(1.0, 2.0, 3.0), id="translation"),
    pytest.param(ref.compose(ref.rotation_x(0.4), np.diag([1.0, -1.0, 1.0, 1.0])), id="reflection"),
    pytest.param(3.0 * ref.rotation_about_2d(1.0, [0.0, 1.0]), id="scaled homogeneous"),
    pytest.param(
        ref.compose(
            ref.translation(1.0, 2.0, 0.0), ref.rotation_y(0.5), ref.scaling(2.0, 2.0, 2.0)
        ),
        id="similarity",
    ),
    pytest.param(np.array([[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]), id="shear"),
    pytest.param(np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.2, 0.0, 1.0]]), id="2D projective"),
    pytest.param(
        ref.compose(
            ref.translation(*_hidden(13).uniform(-5.0, 5.0, 3)),
            ref.rotation_axis_angle(_hidden(14).normal(size=3), _hidden(15).uniform(0.1, 3.0)),
        ),
        id="random rigid",
    ),
]


@question("transform_kind", points=2)
@pytest.mark.parametrize("matrix", KIND_MATRICES)
def test_transform_kind(submission, matrix):
    assert_str_equal(submission.transform_kind(matrix), ref.transform_kind(matrix))


@question("preserves", points=2)
@pytest.mark.parametrize("matrix", KIND_MATRICES)
def test_preserves(submission, matrix):
    assert_dict(submission.preserves(matrix), ref.preserves(matrix), assert_bool_equal)
