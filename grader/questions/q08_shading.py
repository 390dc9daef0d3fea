"""Notebook 08, shading: the questions and their cases.

Graded (points): ``face_normals`` (2), ``vertex_normals`` (5),
``backface_mask`` (2), ``interpolate`` (2). Normals and interpolated values
are compared with :mod:`graphics.shading` within ``ATOL`` = 1e-9 (unit
vectors, a few arithmetic steps); ``backface_mask`` exactly (a bool mask).

``vertex_normals`` is graded with the weightings ``"uniform"``, ``"area"``,
``"inverse_area"`` and ``"angle"``, on bumpy meshes where they all differ;
``"plane_fit"`` is not graded, since which points the plane is fitted to
(with or without the vertex itself) is a convention the contract leaves open.
``face_normals`` must raise ``ValueError`` for a zero-area face (one case of
six), ``vertex_normals`` for a vertex that belongs to no face (it has no
normal; one case of fourteen).
"""

from __future__ import annotations

import numpy as np
import pytest

from grader import hidden
from grader.compare import assert_bool_equal, assert_close, assert_raises
from grader.plugin import public, question
from grader.questions import ATOL
from graphics import meshes
from graphics import shading as ref

NOTEBOOK = "08_shading"
REFERENCE_MODULES = ("graphics.shading",)


def _hidden(key: int) -> np.random.Generator:
    """Inputs of hidden cases, drawn from the instructor's secret at grading time."""
    return hidden.rng(NOTEBOOK, key)


def _bumpy_plane(seed: int, subdivisions: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """A height field: a subdivided plane with random heights and jittered x, y."""
    vertices, faces = meshes.plane(2.0, subdivisions)
    rng = _hidden(seed)
    vertices = vertices + rng.normal(0, [0.05, 0.05, 0.3], vertices.shape)
    return vertices, faces


def _bumpy_sphere(seed: int) -> tuple[np.ndarray, np.ndarray]:
    vertices, faces = meshes.uv_sphere(6, 8)
    scale = _hidden(seed).uniform(0.8, 1.2, (len(vertices), 1))
    return vertices * scale, faces


ONE_FACE = (np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]), np.array([[0, 1, 2]]))
TWO_FACES = (
    np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 1.0]]),
    np.array([[0, 1, 2], [0, 3, 1]]),
)
FOLD = (
    np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
    np.array([[0, 1, 2], [0, 3, 1]]),
)


@question("face_normals", points=2)
@pytest.mark.parametrize(
    "vertices, faces",
    [
        public(*ONE_FACE, id="one triangle"),
        public(ONE_FACE[0], np.array([[0, 2, 1]]), id="clockwise"),
        pytest.param(*TWO_FACES, id="two long faces"),
        pytest.param(*meshes.cube(), id="cube"),
        pytest.param(*_bumpy_plane(0), id="bumpy plane"),
    ],
)
def test_face_normals(submission, vertices, faces):
    assert_close(
        submission.face_normals(vertices, faces), ref.face_normals(vertices, faces), atol=ATOL
    )


@question("face_normals", points=2)
def test_face_normals_rejects_zero_area(submission):
    vertices = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]])
    assert_raises(submission.face_normals, vertices, np.array([[0, 1, 2]]))


WEIGHTINGS = ["uniform", "area", "inverse_area", "angle"]


@question("vertex_normals", points=5)
@pytest.mark.parametrize("weighting", WEIGHTINGS)
@pytest.mark.parametrize(
    "mesh",
    [
        public(FOLD, id="fold"),
        pytest.param(_bumpy_plane(1), id="bumpy plane"),
        pytest.param(_bumpy_sphere(2), id="bumpy sphere"),
    ],
)
def test_vertex_normals(submission, mesh, weighting):
    vertices, faces = mesh
    assert_close(
        submission.vertex_normals(vertices, faces, weighting),
        ref.vertex_normals(vertices, faces, weighting),
        atol=ATOL,
    )


@question("vertex_normals", points=5)
def test_vertex_normals_default_is_angle(submission):
    vertices, faces = _bumpy_plane(3, 3)
    assert_close(
        submission.vertex_normals(vertices, faces), ref.vertex_normals(vertices, faces), atol=ATOL
    )


@question("vertex_normals", points=5)
def test_vertex_normals_rejects_a_vertex_in_no_face(submission):
    vertices, faces = FOLD
    unused = np.vstack([vertices, [[5.0, 5.0, 5.0]]])
    assert_raises(submission.vertex_normals, unused, faces, "uniform")


@question("backface_mask", points=2)
@pytest.mark.parametrize(
    "vertices, faces, eye",
    [
        public(
            ONE_FACE[0],
            np.array([[0, 1, 2], [0, 2, 1]]),
            np.array([0.0, 0.0, 5.0]),
            id="front and back",
        ),
        pytest.param(*meshes.cube(), np.array([3.0, 2.0, 4.0]), id="cube, corner view"),
        pytest.param(*meshes.cube(), np.array([0.0, 0.0, 0.2]), id="cube, from inside"),
        pytest.param(
            ONE_FACE[0] + [5.0, 5.0, 0.0],
            np.array([[0, 1, 2]]),
            np.array([0.0, 0.0, 1.0]),
            id="off to the side",
        ),
        pytest.param(*_bumpy_sphere(4), np.array([0.5, -3.0, 1.0]), id="bumpy sphere"),
    ],
)
def test_backface_mask(submission, vertices, faces, eye):
    assert_bool_equal(
        submission.backface_mask(vertices, faces, eye), ref.backface_mask(vertices, faces, eye)
    )


@question("interpolate", points=2)
@pytest.mark.parametrize(
    "values, bary",
    [
        public(np.eye(3), np.array([0.2, 0.3, 0.5]), id="rgb corners"),
        pytest.param(
            _hidden(5).uniform(0, 1, (3, 3)), _hidden(6).dirichlet([1, 1, 1], 7), id="many points"
        ),
        pytest.param(
            _hidden(7).normal(size=(5, 3, 3)),
            _hidden(8).dirichlet([1, 1, 1], 5),
            id="one point a triangle",
        ),
        pytest.param(
            _hidden(9).normal(size=(4, 3, 2)), np.array([0.6, 0.3, 0.1]), id="same weights"
        ),
        pytest.param(
            np.array([[1.0], [2.0], [4.0]]), np.array([-0.5, 1.0, 0.5]), id="outside weights"
        ),
    ],
)
def test_interpolate(submission, values, bary):
    assert_close(submission.interpolate(values, bary), ref.interpolate(values, bary), atol=ATOL)
