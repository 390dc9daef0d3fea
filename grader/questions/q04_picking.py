"""Notebook 04, picking: the questions and their cases.

Graded (points): ``unproject`` (2), ``pick_ray`` (3), ``ray_triangle`` (4),
``pick`` (2). Points and directions are compared with
:mod:`graphics.picking` within ``ATOL`` = 1e-9 plus ``RTOL`` = 1e-9
(unprojection inverts a matrix, so a correct answer may differ by a few
ulps of the scene's size). ``pick_ray`` returns the pair ``(origin,
direction)``, origin on the near plane and direction of unit length;
``ray_triangle`` gives ``inf`` exactly where the ray misses (edges and
vertices count as hits, hits at t ≤ 0 are misses); ``pick`` returns ``(index,
t)``, ``(None, inf)`` when nothing is hit, the lowest index among equally near
triangles.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from grader import hidden
from grader.compare import (
    assert_close,
    assert_equal_int,
    assert_none,
    assert_scalar_close,
    assert_tuple,
)
from grader.plugin import public, question
from graphics import camera
from graphics import picking as ref

NOTEBOOK = "04_picking"
REFERENCE_MODULES = ("graphics.picking",)

# Looser than the matrices' 1e-9: these answers go through a 4×4 inverse.
TOL = dict(atol=1e-8, rtol=1e-8)


def _hidden(key: int) -> np.random.Generator:
    """Inputs of hidden cases, drawn from the instructor's secret at grading time."""
    return hidden.rng(NOTEBOOK, key)


VIEW = camera.look_at([0.0, 0.0, 5.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0])
PROJECTION = camera.perspective(np.pi / 2, 1.0, 1.0, 10.0)
VIEW_2 = camera.look_at([3.0, 2.0, 4.0], [0.0, 0.5, 0.0], [0.0, 1.0, 0.0])
PROJECTION_2 = camera.perspective(0.9, 4 / 3, 0.5, 40.0)
ORTHO = camera.orthographic(-2.0, 2.0, -1.5, 1.5, 0.5, 20.0)


@question("unproject", points=2)
@pytest.mark.parametrize(
    "ndc, view, projection",
    [
        public(np.array([0.0, 0.0, -1.0]), VIEW, PROJECTION, id="centre near"),
        public(np.array([[1.0, 1.0, -1.0]]), VIEW, PROJECTION, id="corner"),
        pytest.param(np.array([0.3, -0.4, 1.0]), VIEW, PROJECTION, id="far plane"),
        pytest.param(_hidden(0).uniform(-1, 1, (6, 3)), VIEW_2, PROJECTION_2, id="random"),
        pytest.param(_hidden(1).uniform(-1, 1, (4, 3)), VIEW_2, ORTHO, id="orthographic"),
    ],
)
def test_unproject(submission, ndc, view, projection):
    assert_close(
        submission.unproject(ndc, view, projection), ref.unproject(ndc, view, projection), **TOL
    )


def _ray(got, expected):
    vec = functools.partial(assert_close, shape=(3,), **TOL)
    assert_tuple(got, expected, [vec, vec], ["origin", "direction"])


@question("pick_ray", points=3)
@pytest.mark.parametrize(
    "px, py, width, height, view, projection",
    [
        public(500, 500, 1000, 1000, VIEW, PROJECTION, id="centre"),
        public(250, 100, 1000, 1000, VIEW, PROJECTION, id="upper left"),
        pytest.param(600.5, 20.0, 800, 600, VIEW_2, PROJECTION_2, id="oblique camera"),
        pytest.param(0, 600, 800, 600, VIEW_2, PROJECTION_2, id="bottom-left corner"),
        pytest.param(100, 300, 400, 400, VIEW_2, ORTHO, id="orthographic"),
        pytest.param(
            *_hidden(10).uniform(0, [800, 600]), 800, 600, VIEW_2, PROJECTION_2, id="random"
        ),
    ],
)
def test_pick_ray(submission, px, py, width, height, view, projection):
    _ray(
        submission.pick_ray(px, py, width, height, view, projection),
        ref.pick_ray(px, py, width, height, view, projection),
    )


UNIT = np.array([[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]])


def _scene(seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A ray from z = 5 towards the origin and 12 triangles around the z axis, some hit."""
    rng = _hidden(seed)
    centres = np.column_stack(
        [rng.normal(0, 0.4, 12), rng.normal(0, 0.4, 12), rng.uniform(-4, 3, 12)]
    )
    triangles = centres[:, None, :] + rng.normal(0, 1.2, (12, 3, 3))
    origin = np.array([rng.normal(0, 0.2), rng.normal(0, 0.2), 5.0])
    direction = np.array([rng.normal(0, 0.05), rng.normal(0, 0.05), -1.0])
    return origin, direction / np.linalg.norm(direction), triangles


RAY_CASES = [
    public(
        np.array([0.25, 0.25, 1.0]),
        np.array([0.0, 0.0, -1.0]),
        np.array(
            [
                [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
                [[0.0, 0.0, -2.0], [1.0, 0.0, -2.0], [0.0, 1.0, -2.0]],
                [[5.0, 5.0, 0.0], [6.0, 5.0, 0.0], [5.0, 6.0, 0.0]],
            ]
        ),
        id="hit, hit, miss",
    ),
    public(np.array([0.25, 0.25, 1.0]), np.array([0.0, 0.0, 1.0]), UNIT, id="behind"),
    pytest.param(np.array([0.5, 0.0, 1.0]), np.array([0.0, 0.0, -1.0]), UNIT, id="on an edge"),
    pytest.param(np.array([0.0, 1.0, 3.0]), np.array([0.0, 0.0, -2.0]), UNIT, id="at a vertex"),
    pytest.param(np.array([0.6, 0.6, 1.0]), np.array([0.0, 0.0, -1.0]), UNIT, id="just outside"),
    pytest.param(np.array([0.2, 0.2, 1.0]), np.array([1.0, 0.0, 0.0]), UNIT, id="parallel"),
    pytest.param(
        np.array([0.2, 0.1, -3.0]),
        np.array([0.0, 0.0, 0.5]),
        UNIT[:, ::-1].copy(),
        id="back side, short direction",
    ),
    pytest.param(*_scene(0), id="random scene 1"),
    pytest.param(*_scene(1), id="random scene 2"),
    pytest.param(*_scene(2), id="random scene 3"),
    pytest.param(np.array([0.0, 0.0, -0.5]), *_scene(5)[1:], id="random scene, origin inside"),
]


@question("ray_triangle", points=4)
@pytest.mark.parametrize("origin, direction, triangles", RAY_CASES)
def test_ray_triangle(submission, origin, direction, triangles):
    assert_close(
        submission.ray_triangle(origin, direction, triangles),
        ref.ray_triangle(origin, direction, triangles),
        shape=(len(triangles),),
        **TOL,
    )


def _index(got, expected):
    if expected is None:
        assert_none(got)
    else:
        assert_equal_int(got, expected)


def _hit(got, expected):
    t = functools.partial(assert_scalar_close, **TOL)
    assert_tuple(got, expected, [_index, t], ["index", "t"])


SHARED_EDGE = np.array(
    [
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
        [[0.0, 0.0, -1.0], [1.0, 0.0, -1.0], [0.0, 1.0, -1.0]],
    ]
)


@question("pick", points=2)
@pytest.mark.parametrize(
    "origin, direction, triangles",
    [
        public(
            np.array([0.25, 0.25, 1.0]),
            np.array([0.0, 0.0, -1.0]),
            np.array(
                [
                    [[0.0, 0.0, -2.0], [1.0, 0.0, -2.0], [0.0, 1.0, -2.0]],
                    [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
                ]
            ),
            id="nearest is second",
        ),
        public(np.array([5.0, 5.0, 1.0]), np.array([0.0, 0.0, -1.0]), UNIT, id="miss"),
        pytest.param(
            np.array([0.5, 0.5, 2.0]), np.array([0.0, 0.0, -1.0]), SHARED_EDGE, id="shared edge"
        ),
        pytest.param(*_scene(3), id="random scene 1"),
        pytest.param(*_scene(4), id="random scene 2"),
    ],
)
def test_pick(submission, origin, direction, triangles):
    _hit(submission.pick(origin, direction, triangles), ref.pick(origin, direction, triangles))
