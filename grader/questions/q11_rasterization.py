"""Notebook 11, rasterization: the questions and their cases.

Graded (points): ``line_dda`` (3), ``line_midpoint`` (4), ``circle_midpoint``
(3), ``clip_line`` (3), ``line_midpoint_clipped`` (2), ``fill_polygon`` (4),
``fill_triangle`` (3). Pixels are compared exactly with
:mod:`graphics.rasterization`:

- ``line_dda`` and ``line_midpoint``: the same (x, y) pixels **in order**
  from the first endpoint, every octant. ``line_dda`` lines have an odd
  major-axis extent, so the ideal line never passes exactly halfway between
  two pixels and the rounding convention (and the lecture's accumulated
  ``y += m``) does not matter. ``line_midpoint`` includes such ties: the
  contract says swapping the endpoints gives the same pixels, which the
  tie rule "the smaller minor coordinate" guarantees.
- ``circle_midpoint``: the same **set** of pixels, each once (any order).
- ``clip_line``: the clipped endpoints within ``ATOL`` = 1e-9, or ``None``.
- ``line_midpoint_clipped``: the pixels of the *original* line inside the
  window, in order from the first endpoint (an int (K, 2) array, K may be
  0). Redrawing a line between the rounded clipped endpoints changes the
  slope, and the cases are lines where that changes pixels.
- ``fill_polygon``: the same bool mask (a picture); ``fill_triangle``: the
  same covered pixels, in any order, each with its barycentric weights
  within ``ATOL``. Vertices have non-integer x, so no pixel centre lies on
  an edge and the boundary rule (the reference's top-left rule) is not
  graded; vertices on scan lines (integer y) are, since counting a shared
  vertex once or twice correctly is the lecture's point.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from grader import hidden
from grader.compare import (
    Mismatch,
    assert_close,
    assert_image_close,
    assert_none,
    assert_same_pixels,
    assert_tuple,
)
from grader.plugin import public, question
from grader.questions import ATOL
from graphics import rasterization as ref

NOTEBOOK = "11_rasterization"
REFERENCE_MODULES = ("graphics.rasterization",)


def _hidden(key: int) -> np.random.Generator:
    """Inputs of hidden cases, drawn from the instructor's secret at grading time."""
    return hidden.rng(NOTEBOOK, key)


def _odd_lines(seed: int, n: int) -> list:
    """Random integer lines whose major extent is odd (no exact ties)."""
    rng = _hidden(seed)
    lines = []
    while len(lines) < n:
        x0, y0, x1, y1 = (int(v) for v in rng.integers(0, 40, 4))
        if max(abs(x1 - x0), abs(y1 - y0)) % 2 == 1:
            lines.append((x0, y0, x1, y1))
    return lines


DDA_CASES = [
    public(0, 0, 5, 2, id="first octant"),
    public(2, 1, 9, 4, id="gentle slope"),
    pytest.param(5, 2, 0, 0, id="backwards"),
    pytest.param(1, 1, 4, 8, id="steep"),
    pytest.param(3, 9, 6, 2, id="steep down"),
    pytest.param(0, 7, 7, 0, id="diagonal down"),
    pytest.param(4, 4, 4, -3, id="vertical"),
    pytest.param(-2, 3, 5, 3, id="horizontal"),
    pytest.param(3, 3, 3, 3, id="one point"),
    *(pytest.param(*line, id=f"random {i}") for i, line in enumerate(_odd_lines(0, 4))),
]


@question("line_dda", points=3)
@pytest.mark.parametrize("x0, y0, x1, y1", DDA_CASES)
def test_line_dda(submission, x0, y0, x1, y1):
    assert_same_pixels(
        submission.line_dda(x0, y0, x1, y1), ref.line_dda(x0, y0, x1, y1), ordered=True
    )


MIDPOINT_CASES = [
    public(0, 0, 5, 2, id="first octant"),
    public(0, 0, 4, 2, id="ties"),
    pytest.param(4, 2, 0, 0, id="ties backwards"),
    pytest.param(0, 0, 2, 4, id="steep ties"),
    pytest.param(2, 4, 0, 0, id="steep ties backwards"),
    pytest.param(0, 4, 6, 1, id="down ties"),
    pytest.param(6, 1, 0, 4, id="down ties backwards"),
    pytest.param(1, 1, 4, 8, id="steep"),
    pytest.param(9, 3, 1, 6, id="second half-plane"),
    pytest.param(4, 4, 4, -3, id="vertical"),
    pytest.param(7, 3, -2, 3, id="horizontal backwards"),
    pytest.param(3, 3, 3, 3, id="one point"),
    *(
        pytest.param(*(int(v) for v in _hidden(seed).integers(0, 30, 4)), id=f"random {seed}")
        for seed in (1, 2, 3)
    ),
]


@question("line_midpoint", points=4)
@pytest.mark.parametrize("x0, y0, x1, y1", MIDPOINT_CASES)
def test_line_midpoint(submission, x0, y0, x1, y1):
    assert_same_pixels(
        submission.line_midpoint(x0, y0, x1, y1), ref.line_midpoint(x0, y0, x1, y1), ordered=True
    )


@question("circle_midpoint", points=3)
@pytest.mark.parametrize(
    "cx, cy, r",
    [
        public(0, 0, 1, id="radius 1"),
        public(10, 10, 5, id="radius 5"),
        pytest.param(3, -2, 0, id="radius 0"),
        pytest.param(0, 0, 2, id="radius 2"),
        pytest.param(20, 15, 13, id="radius 13"),
        pytest.param(-7, 4, 40, id="radius 40"),
        pytest.param(
            *(int(v) for v in _hidden(20).integers(-20, 20, 2)),
            int(_hidden(21).integers(3, 30)),
            id="random",
        ),
    ],
)
def test_circle_midpoint(submission, cx, cy, r):
    assert_same_pixels(
        submission.circle_midpoint(cx, cy, r), ref.circle_midpoint(cx, cy, r), ordered=False
    )


def _clipped(got, expected):
    if expected is None:
        assert_none(got)
    else:
        assert_close(got, expected, shape=(4,), atol=ATOL)


WINDOW = (-1.0, -1.0, 1.0, 1.0)


@question("clip_line", points=3)
@pytest.mark.parametrize(
    "segment, window",
    [
        public((-5.0, 0.0, 5.0, 0.0), WINDOW, id="through"),
        public((0.0, 2.0, 3.0, 2.0), WINDOW, id="miss"),
        pytest.param((-0.5, -0.5, 0.5, 0.25), WINDOW, id="inside"),
        pytest.param((0.0, 0.0, 10.0, 3.0), (2.0, 0.0, 10.0, 10.0), id="lecture example"),
        pytest.param((3.0, 4.0, -2.0, -1.0), (0.0, 0.0, 2.0, 3.0), id="backwards, two sides"),
        pytest.param((0.5, -3.0, 0.5, 3.0), WINDOW, id="vertical through"),
        pytest.param((1.5, -3.0, 1.5, 3.0), WINDOW, id="vertical outside"),
        pytest.param((-3.0, 2.0, 2.0, -3.0), WINDOW, id="diagonal"),
        pytest.param((-3.0, 0.5, 0.5, -3.0), WINDOW, id="diagonal miss"),
        pytest.param((0.0, 0.0, 3.0, 0.5), WINDOW, id="starts inside"),
        pytest.param(tuple(_hidden(4).uniform(-5, 5, 4)), (-2.0, -1.0, 3.0, 2.5), id="random 1"),
        pytest.param(tuple(_hidden(5).uniform(-5, 5, 4)), (-2.0, -1.0, 3.0, 2.5), id="random 2"),
    ],
)
def test_clip_line(submission, segment, window):
    _clipped(submission.clip_line(*segment, *window), ref.clip_line(*segment, *window))


def _clipped_lines(seed: int, n: int) -> list:
    """Random integer lines through a random window, most leaving it on both sides."""
    rng = _hidden(seed)
    cases = []
    while len(cases) < n:
        x = np.sort(rng.integers(0, 20, 2)) + [0, 3]
        y = np.sort(rng.integers(0, 20, 2)) + [0, 3]
        through = np.array([rng.integers(x[0], x[1] + 1), rng.integers(y[0], y[1] + 1)])
        step = rng.integers(-9, 10, 2)
        if not step.any():
            continue
        start, end = through - rng.integers(1, 5) * step, through + rng.integers(1, 5) * step
        line = tuple(int(v) for v in (*start, *end))
        cases.append((line, (int(x[0]), int(y[0]), int(x[1]), int(y[1]))))
    return cases


@question("line_midpoint_clipped", points=2)
@pytest.mark.parametrize(
    "line, window",
    [
        public((0, 0, 10, 3), (2, 0, 10, 10), id="lecture example"),
        public((0, 1, 24, 12), (5, 0, 18, 16), id="the notebook's line"),
        pytest.param((-10, 0, 10, 4), (0, 0, 3, 3), id="both ends outside"),
        pytest.param((24, 12, 0, 1), (5, 0, 18, 16), id="backwards"),
        pytest.param((3, -7, 9, 30), (0, 2, 12, 11), id="steep"),
        pytest.param((0, 0, 8, 4), (3, 0, 8, 8), id="ties"),
        pytest.param((0, 12, 10, 12), (2, 0, 6, 8), id="misses"),
        pytest.param((2, 2, 5, 3), (0, 0, 9, 9), id="inside"),
        *(
            pytest.param(line, window, id=f"random {i}")
            for i, (line, window) in enumerate(_clipped_lines(30, 3))
        ),
    ],
)
def test_line_midpoint_clipped(submission, line, window):
    expected = ref.line_midpoint_clipped(*line, *window)
    assert_same_pixels(submission.line_midpoint_clipped(*line, *window), expected, ordered=True)


def _star(seed: int, n: int, cx: float, cy: float, radius: float) -> np.ndarray:
    rng = _hidden(seed)
    angles = np.sort(rng.uniform(0, 2 * np.pi, n))
    radii = rng.uniform(0.3, 1.0, n) * radius
    return np.column_stack([cx + radii * np.cos(angles), cy + radii * np.sin(angles)])


PENTAGRAM = np.array(
    [[10.3 + 8 * np.sin(k * 4 * np.pi / 5), 10.1 - 8 * np.cos(k * 4 * np.pi / 5)] for k in range(5)]
)
HEPTAGRAM = np.array(
    [[12.2 + 9 * np.sin(k * 4 * np.pi / 7), 11.1 - 9 * np.cos(k * 4 * np.pi / 7)] for k in range(7)]
)
# A comb whose vertices sit on scan lines (integer y) at non-integer x:
# local extrema (teeth tips) and a pass-through vertex (9.7, 5); no edge
# passes through a pixel centre.
COMB = np.array(
    [
        [0.5, 9.0],
        [0.5, 1.0],
        [2.3, 5.0],
        [4.3, 1.0],
        [5.9, 5.0],
        [7.7, 1.0],
        [9.5, 1.5],
        [9.7, 5.0],
        [9.5, 9.0],
        [5.2, 6.0],
    ]
)


@question("fill_polygon", points=4)
@pytest.mark.parametrize(
    "vertices, width, height",
    [
        public(
            np.array([[1.2, 1.3], [4.4, 1.5], [4.3, 3.6], [1.1, 3.4]]),
            6,
            5,
            id="quad",
        ),
        public(COMB, 11, 10, id="comb, vertices on scan lines"),
        pytest.param(COMB[::-1].copy(), 11, 10, id="comb reversed"),
        pytest.param(PENTAGRAM, 21, 20, id="pentagram (odd parity)"),
        pytest.param(HEPTAGRAM, 24, 22, id="heptagram (odd parity)"),
        pytest.param(
            np.array([[0.5, 2.5], [8.7, 2.5], [8.7, 6.5], [0.5, 6.5]]), 10, 9, id="horizontal edges"
        ),
        pytest.param(_star(6, 14, 12.0, 9.0, 9.0), 24, 18, id="random star"),
        pytest.param(_star(7, 9, 3.0, 3.0, 10.0), 12, 10, id="partly outside"),
        pytest.param(np.array([[1.1, 0.6], [15.3, 1.2], [1.3, 1.4]]), 16, 4, id="sliver"),
    ],
)
def test_fill_polygon(submission, vertices, width, height):
    assert_image_close(
        submission.fill_polygon(vertices, width, height), ref.fill_polygon(vertices, width, height)
    )


def assert_covered(got, expected):
    """(pixels, weights): the same pixels in any order, each with the reference's weights."""
    pixels_match = functools.partial(assert_same_pixels, ordered=False)
    # Type, dtype, shape and finiteness of the weights; their values are compared below,
    # pixel by pixel, whatever order the pixels come in.
    weights_form = functools.partial(assert_close, atol=np.inf)
    assert_tuple(got, expected, [pixels_match, weights_form], ["pixels", "weights"])
    order = np.lexsort((got[0][:, 0], got[0][:, 1]))
    ref_order = np.lexsort((expected[0][:, 0], expected[0][:, 1]))
    try:
        assert_close(got[1][order], expected[1][ref_order], atol=ATOL)
    except Mismatch as e:
        raise Mismatch(
            f"weights (pixels sorted by y, x): {e.message}", expected=expected, got=got
        ) from None


@question("fill_triangle", points=3)
@pytest.mark.parametrize(
    "a, b, c, width, height",
    [
        public(
            np.array([0.1, 0.2]),
            np.array([4.3, 0.1]),
            np.array([0.2, 4.4]),
            5,
            5,
            id="corner",
        ),
        pytest.param(
            np.array([0.2, 4.4]), np.array([4.3, 0.1]), np.array([0.1, 0.2]), 5, 5, id="clockwise"
        ),
        pytest.param(
            np.array([2.5, 1.0]),
            np.array([8.7, 6.0]),
            np.array([0.3, 9.0]),
            10,
            10,
            id="vertices on scan lines",
        ),
        pytest.param(*_hidden(8).uniform(-3, 20, (3, 2)), 16, 14, id="random, clipped"),
        pytest.param(*_hidden(9).uniform(0, 30, (3, 2)), 30, 30, id="random"),
    ],
)
def test_fill_triangle(submission, a, b, c, width, height):
    assert_covered(
        submission.fill_triangle(a, b, c, width, height), ref.fill_triangle(a, b, c, width, height)
    )
