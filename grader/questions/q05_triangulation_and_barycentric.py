"""Notebook 05, triangulation and barycentric coordinates: the questions and their cases.

Graded (points): ``ccw`` (2), ``polygon_area`` (2), ``point_in_triangle``
(2), ``triangulate`` (5), ``barycentric`` (2), ``barycentric_cramer`` (2).
(``triangulate_naive`` is the notebook's timing comparison, not graded.)

- ``ccw`` and ``polygon_area``: a number for single points (a float array of
  one value a row for ``ccw`` of point rows), within ``ATOL`` = 1e-9 plus
  ``RTOL`` = 1e-9.
- ``point_in_triangle``: exact bools; edges and corners are inside (the test
  points on edges have exact float coordinates).
- ``triangulate``: any valid triangulation scores, not only the reference's:
  n − 2 counter-clockwise triangles of the polygon's own indices that tile it
  (:func:`grader.compare.assert_valid_triangulation`), whatever the input's
  orientation; zero-area triangles along collinear vertices are allowed.
  The last case, a thin horseshoe of ``HORSESHOE_N`` = 2000 vertices whose
  only ears are at its two ends, tells the O(n²) method from the O(n³) one
  by the grader's 10 s limit per call (CPU time). Measured on these
  machines (CPU seconds): the solution's O(n²) ear clipping 0.65–0.75, the
  same in plain Python with inline cross products 1.0,
  ``graphics.polygons.triangulate`` 0.02; ``graphics.polygons.triangulate_naive``
  55, and the notebook's ``triangulate_naive`` (built on the learner's own
  functions) about twice that, since each of its n clips first tests about
  n/4 vertices that are no ears, each against all n vertices. An O(n²)
  version that calls ``point_in_triangle`` once per reflex vertex (about
  30 µs a call, millions of calls) takes 70 and times out too: the stub
  says to test the reflex vertices in one vectorized call.
- ``barycentric``, ``barycentric_cramer``: (α, β, γ) within ``ATOL``, negative
  outside the triangle; both must raise ``ValueError`` for a zero-area
  triangle (one case of seven).
"""

from __future__ import annotations

import numpy as np
import pytest

from grader import hidden
from grader.compare import (
    assert_bool_equal,
    assert_close,
    assert_raises,
    assert_scalar_close,
    assert_valid_triangulation,
)
from grader.plugin import public, question
from grader.questions import ATOL, RTOL
from graphics import polygons as ref

NOTEBOOK = "05_triangulation_and_barycentric"
REFERENCE_MODULES = ("graphics.polygons",)


def _hidden(key: int) -> np.random.Generator:
    """Inputs of hidden cases, drawn from the instructor's secret at grading time."""
    return hidden.rng(NOTEBOOK, key)


def _number_or_rows(got, expected):
    if np.ndim(expected) == 0:
        assert_scalar_close(got, expected, atol=ATOL, rtol=RTOL)
    else:
        assert_close(got, expected, atol=ATOL, rtol=RTOL)


A = np.array([0.0, 0.0])
B = np.array([1.0, 0.0])
C = np.array([0.0, 1.0])


@question("ccw", points=2)
@pytest.mark.parametrize(
    "a, b, c",
    [
        public(A, B, C, id="counter-clockwise"),
        public(A, C, B, id="clockwise"),
        pytest.param(A, np.array([1.0, 1.0]), np.array([3.0, 3.0]), id="collinear"),
        pytest.param(*_hidden(0).normal(size=(3, 2)) * 10, id="random"),
        pytest.param(
            A, np.array([1.0, 1.0]), np.array([[2.0, 2.0], [2.0, 3.0], [3.0, 2.0]]), id="rows of c"
        ),
        pytest.param(*_hidden(1).normal(size=(3, 5, 2)), id="random rows"),
    ],
)
def test_ccw(submission, a, b, c):
    _number_or_rows(submission.ccw(a, b, c), ref.ccw(a, b, c))


def _star(seed: int, n: int) -> np.ndarray:
    """A random simple polygon: random radii at sorted angles (star-shaped about 0)."""
    rng = _hidden(seed)
    angles = np.sort(rng.uniform(0, 2 * np.pi, n))
    radii = rng.uniform(0.3, 2.0, n)
    return np.column_stack([radii * np.cos(angles), radii * np.sin(angles)])


SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
L_SHAPE = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], dtype=float)
COMB = np.array(
    [
        [0, 0],
        [5, 0],
        [5, 3],
        [4, 3],
        [4, 1],
        [3, 1],
        [3, 3],
        [2, 3],
        [2, 1],
        [1, 1],
        [1, 3],
        [0, 3],
    ],
    dtype=float,
)
COLLINEAR = np.array([[0, 0], [1, 0], [2, 0], [3, 0], [3, 1], [3, 2], [1.5, 2], [0, 2], [0, 1]])
# A spiral-like polygon whose ears are few.
SPIRAL = np.array(
    [
        [0, 0],
        [6, 0],
        [6, 6],
        [1, 6],
        [1, 2],
        [4, 2],
        [4, 4],
        [3, 4],
        [3, 3],
        [2, 3],
        [2, 5],
        [5, 5],
        [5, 1],
        [0, 1],
    ],
    dtype=float,
)


@question("polygon_area", points=2)
@pytest.mark.parametrize(
    "polygon",
    [
        public(np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]), id="ccw rectangle"),
        public(np.array([[0.0, 0.0], [0.0, 1.0], [2.0, 1.0], [2.0, 0.0]]), id="cw rectangle"),
        pytest.param(L_SHAPE + [3.0, -2.0], id="L, shifted"),
        pytest.param(COMB[::-1].copy(), id="clockwise comb"),
        pytest.param(_star(2, 30) + 1000.0, id="far from the origin"),
        pytest.param(np.array([[1.0, 0.5], [3.0, 1.0], [1.0, 2.0]]), id="triangle"),
    ],
)
def test_polygon_area(submission, polygon):
    assert_scalar_close(
        submission.polygon_area(polygon), ref.polygon_area(polygon), atol=1e-7, rtol=RTOL
    )


TRIANGLE = (np.array([0.0, 0.0]), np.array([2.0, 0.0]), np.array([0.0, 2.0]))


@question("point_in_triangle", points=2)
@pytest.mark.parametrize(
    "p, a, b, c",
    [
        public(np.array([0.5, 0.5]), *TRIANGLE, id="inside"),
        public(np.array([1.5, 1.0]), *TRIANGLE, id="outside"),
        pytest.param(np.array([1.0, 1.0]), *TRIANGLE, id="on the hypotenuse"),
        pytest.param(np.array([2.0, 0.0]), *TRIANGLE, id="at a corner"),
        pytest.param(np.array([0.5, 0.5]), TRIANGLE[0], TRIANGLE[2], TRIANGLE[1], id="clockwise"),
        pytest.param(
            np.array([[1.0, 1.0], [2.0, 0.0], [1.5, 1.0], [-1.0, 0.0], [0.0, 1.0]]),
            *TRIANGLE,
            id="rows",
        ),
        pytest.param(
            _hidden(3).uniform(-0.5, 2.5, (40, 2)), *_hidden(4).normal(size=(3, 2)) * 2, id="random"
        ),
    ],
)
def test_point_in_triangle(submission, p, a, b, c):
    assert_bool_equal(submission.point_in_triangle(p, a, b, c), ref.point_in_triangle(p, a, b, c))


HORSESHOE_N = 2000


def _horseshoe(seed: int, n: int) -> np.ndarray:
    """A thin arc of n vertices, listed from the middle of its outer side, moved at random.

    Every outer vertex is convex but no ear (the inner vertex beside it pokes
    into its triangle): the only ears are at the two ends.
    """
    t = np.linspace(0, np.radians(300), n // 2)
    thickness = (1 - np.cos(t[1] - t[0])) / 2
    outer = np.column_stack([np.cos(t), np.sin(t)])
    ring = np.roll(np.vstack([outer, (1 - thickness) * outer[::-1]]), -(n // 4), axis=0)
    rng = _hidden(seed)
    angle = rng.uniform(0, 2 * np.pi)
    turn = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    return rng.uniform(1, 10) * ring @ turn.T + rng.uniform(-10, 10, 2)


@question("triangulate", points=5)
@pytest.mark.parametrize(
    "polygon",
    [
        public(SQUARE, id="square"),
        public(L_SHAPE, id="L"),
        pytest.param(np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]]), id="clockwise triangle"),
        pytest.param(L_SHAPE[::-1].copy(), id="clockwise L"),
        pytest.param(COMB, id="comb"),
        pytest.param(COLLINEAR, id="collinear vertices"),
        pytest.param(SPIRAL, id="spiral"),
        pytest.param(_star(5, 12), id="random star 12"),
        pytest.param(_star(6, 40)[::-1].copy(), id="random clockwise star 40"),
        # Last: a timeout fails the question's remaining cases at once.
        pytest.param(_horseshoe(13, HORSESHOE_N), id="horseshoe 2000 (time)"),
    ],
)
def test_triangulate(submission, polygon):
    assert_valid_triangulation(
        submission.triangulate(polygon), polygon, expected=ref.triangulate(polygon)
    )


P_CASES = [
    public(
        np.array([1.0, 1.0]),
        np.array([0.0, 0.0]),
        np.array([4.0, 0.0]),
        np.array([0.0, 4.0]),
        id="inside",
    ),
    public(
        np.array([[0.0, 0.0], [2.0, 2.0], [4.0, 4.0]]),
        np.array([0.0, 0.0]),
        np.array([4.0, 0.0]),
        np.array([0.0, 4.0]),
        id="corner, edge, outside",
    ),
    pytest.param(
        np.array([0.3, 0.2]),
        np.array([0.0, 0.0]),
        np.array([0.0, 1.0]),
        np.array([1.0, 0.0]),
        id="clockwise",
    ),
    pytest.param(_hidden(7).normal(size=(10, 2)), *_hidden(8).normal(size=(3, 2)), id="random 1"),
    pytest.param(
        _hidden(9).normal(size=(10, 2)) * 50, *_hidden(10).normal(size=(3, 2)) * 50, id="random 2"
    ),
    pytest.param(_hidden(11).normal(size=2), *_hidden(12).normal(size=(3, 2)), id="random point"),
]

DEGENERATE = [
    pytest.param(
        np.array([0.5, 0.5]),
        np.array([0.0, 0.0]),
        np.array([1.0, 1.0]),
        np.array([2.0, 2.0]),
        id="zero area",
    )
]


@question("barycentric", points=2)
@pytest.mark.parametrize("p, a, b, c", P_CASES)
def test_barycentric(submission, p, a, b, c):
    assert_close(
        submission.barycentric(p, a, b, c), ref.barycentric(p, a, b, c), atol=ATOL, rtol=RTOL
    )


@question("barycentric", points=2)
@pytest.mark.parametrize("p, a, b, c", DEGENERATE)
def test_barycentric_rejects(submission, p, a, b, c):
    assert_raises(submission.barycentric, p, a, b, c)


@question("barycentric_cramer", points=2)
@pytest.mark.parametrize("p, a, b, c", P_CASES)
def test_barycentric_cramer(submission, p, a, b, c):
    assert_close(
        submission.barycentric_cramer(p, a, b, c),
        ref.barycentric_cramer(p, a, b, c),
        atol=ATOL,
        rtol=RTOL,
    )


@question("barycentric_cramer", points=2)
@pytest.mark.parametrize("p, a, b, c", DEGENERATE)
def test_barycentric_cramer_rejects(submission, p, a, b, c):
    assert_raises(submission.barycentric_cramer, p, a, b, c)
