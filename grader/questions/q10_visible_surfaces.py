"""Notebook 10, visible surfaces: the questions and their cases.

Graded (points): ``painters_order`` (2), ``depth_overlaps`` (3),
``bsp_order`` (3), ``zbuffer`` (5), ``scanline_render`` (3),
``scanline_spans`` (3), ``clip_polygon_near`` (3). Not graded on their own: ``bsp_build`` and
``bsp_back_to_front`` (a tree is graded through what it gives,
``bsp_order``) and ``paint`` (the demo's helper).

- ``painters_order``: exact int indices, farthest first. The scenes' z-extents
  are disjoint, so every reasonable sort key (farthest point, centroid,
  nearest point) gives the same order; the lecture leaves the key open.
- ``depth_overlaps``: the exact (P, 2) array of pairs ``i < j``, sorted.
  Random scenes never have triangles that only touch.
- ``bsp_order``: the pair ``(pieces, sources)`` for 2D segments and an eye:
  the (split) segments back to front, each within ``ATOL``, and the exact
  int sources. The tree is the lecture's, the first remaining segment always
  the splitter, so the pieces and their order are determined.
- ``zbuffer``: the pair ``(image, depth)``, both pictures compared with
  ``COLOR_ATOL`` = 1e-6 (``inf`` where nothing is drawn must be ``inf``);
  ``scanline_render``: the image alone. Vertices have non-integer window
  coordinates, so no pixel centre lies on an edge and the coverage rule for
  boundary pixels is not graded. Some scan-line scenes have
  interpenetrating triangles: there the method decides once per piece, at
  its middle, and its image differs from the z-buffer's near the
  intersection line, so a z-buffer does not pass for a scan-line renderer.
- ``scanline_spans``: the exact (K, 3) int rows ``(start, end, triangle)``
  of one scan line's covered pieces, cut at every span end (hidden ones
  included) and not merged: what only the active edges give.
- ``clip_polygon_near``: the (M, 4) clipped polygon, each vertex within
  ``ATOL`` + ``RTOL``; the vertex order is the stated one up to a cyclic
  rotation (where the walk starts does not change the polygon; its direction
  does, so the reverse order fails). Cases touch the near plane at a vertex and
  along an edge (the tie rule: on the plane is kept, once) and cross it with
  one or two vertices behind; random convex polygons are seen by a
  ``perspective`` camera from inside or beside them. It must raise
  ``ValueError`` for a polygon that is not (N, 4) (one case).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from grader import hidden
from grader.compare import (
    assert_close,
    assert_equal_int,
    assert_image_close,
    assert_list,
    assert_raises,
    assert_same_cycle,
    assert_tuple,
)
from grader.plugin import public, question
from grader.questions import ATOL, COLOR_ATOL, RTOL
from graphics import camera
from graphics import visibility as ref

NOTEBOOK = "10_visible_surfaces"
REFERENCE_MODULES = ("graphics.visibility",)


def _hidden(key: int) -> np.random.Generator:
    """Inputs of hidden cases, drawn from the instructor's secret at grading time."""
    return hidden.rng(NOTEBOOK, key)


def _layered(seed: int, n: int) -> np.ndarray:
    """View-space triangles whose z-extents are disjoint, in shuffled order."""
    rng = _hidden(seed)
    slabs = rng.permutation(n)
    xy = rng.uniform(-3, 3, (n, 3, 2))
    z = -1.0 - 2.0 * slabs[:, None] - rng.uniform(0.0, 1.5, (n, 3))
    return np.concatenate([xy, z[..., None]], axis=2)


NEAR = np.array([[0.0, 0.0, -1.0], [1.0, 0.0, -1.0], [0.0, 1.0, -1.0]])
FAR = np.array([[0.0, 0.0, -5.0], [1.0, 0.0, -5.0], [0.0, 1.0, -5.0]])


@question("painters_order", points=2)
@pytest.mark.parametrize(
    "triangles",
    [
        public(np.array([NEAR, FAR]), id="near, far"),
        pytest.param(np.array([FAR, NEAR + [0, 0, -1.5], NEAR]), id="three"),
        pytest.param(_layered(0, 8), id="random 8"),
        pytest.param(_layered(1, 25), id="random 25"),
    ],
)
def test_painters_order(submission, triangles):
    expected = ref.painters_order(triangles)
    assert_equal_int(submission.painters_order(triangles), expected, shape=expected.shape)


def _scene(seed: int, n: int, spread: float = 4.0) -> np.ndarray:
    """View-space triangles scattered in x, y and z: some pairs overlap, most do not."""
    rng = _hidden(seed)
    centres = np.column_stack(
        [rng.uniform(-spread, spread, n), rng.uniform(-spread, spread, n), rng.uniform(-10, -2, n)]
    )
    return centres[:, None, :] + rng.normal(0, [1.5, 1.5, 1.0], (n, 3, 3))


TILTED = np.array([[0.0, 0.0, -10.0], [4.0, 0.0, -1.0], [0.0, 4.0, -1.0]])
FLAT = np.array([[1.0, 1.0, -5.0], [2.0, 1.0, -5.0], [1.0, 2.0, -5.0]])
ASIDE = np.array([[9.0, 9.0, -5.0], [10.0, 9.0, -5.0], [9.0, 10.0, -5.0]])
# Overlapping bounding boxes and z-extents, but disjoint on screen.
BOX_ONLY = np.array(
    [
        [[0.0, 0.0, -4.0], [3.0, 0.0, -6.0], [0.0, 3.0, -5.0]],
        [[3.0, 3.0, -5.5], [1.6, 3.0, -4.5], [3.0, 1.6, -5.0]],
    ]
)


@question("depth_overlaps", points=3)
@pytest.mark.parametrize(
    "triangles",
    [
        public(np.array([TILTED, FLAT, ASIDE]), id="tilted over flat"),
        pytest.param(BOX_ONLY, id="boxes overlap, triangles do not"),
        pytest.param(
            np.array([FLAT, FLAT + [0.2, 0.2, -0.1], FLAT + [0.0, 0.0, -3.0]]), id="z apart"
        ),
        pytest.param(_scene(2, 12, spread=3.0), id="random 12"),
        pytest.param(_scene(3, 30, spread=6.0), id="random 30"),
    ],
)
def test_depth_overlaps(submission, triangles):
    expected = ref.depth_overlaps(triangles)
    assert_equal_int(submission.depth_overlaps(triangles), expected, shape=expected.shape)


# The notebook's five walls seen from above; the first is the root and cuts walls 2 and 4.
WALLS = [
    [[3.0, 5.0], [7.0, 5.5]],
    [[1.0, 8.5], [4.0, 2.0]],
    [[8.0, 8.5], [9.0, 7.0]],
    [[6.0, 2.0], [6.5, 9.0]],
    [[1.0, 1.0], [2.5, 0.5]],
]


def _walls(seed: int, n: int) -> list[np.ndarray]:
    """Random segments in a 10 x 10 room, at least one unit long."""
    rng = _hidden(seed)
    starts = rng.uniform(0, 10, (n, 2))
    angles = rng.uniform(0, 2 * np.pi, n)
    lengths = rng.uniform(1.0, 5.0, n)
    ends = starts + lengths[:, None] * np.column_stack([np.cos(angles), np.sin(angles)])
    return [np.array([a, b]) for a, b in zip(starts, ends, strict=True)]


def _pieces(got, expected):
    assert_list(
        got, expected, functools.partial(assert_close, atol=ATOL, shape=(2, 2)), what="piece"
    )


def _sources(got, expected):
    assert_equal_int(got, expected, shape=expected.shape)


@question("bsp_order", points=3)
@pytest.mark.parametrize(
    "segments, eye",
    [
        public(WALLS, np.array([9.0, 1.5]), id="five walls, eye bottom right"),
        public(WALLS, np.array([1.0, 9.5]), id="five walls, eye top left"),
        pytest.param(WALLS, np.array([5.0, 5.0]), id="five walls, eye in the middle"),
        pytest.param([WALLS[0]], np.array([0.0, 0.0]), id="one wall"),
        pytest.param(
            [np.array(w) + 20.0 for w in WALLS[::-1]], np.array([25.0, 21.0]), id="reversed, moved"
        ),
        pytest.param(_walls(30, 12), _hidden(31).uniform(0, 10, 2), id="random 12"),
        pytest.param(_walls(32, 30), _hidden(33).uniform(-5, 15, 2), id="random 30"),
    ],
)
def test_bsp_order(submission, segments, eye):
    expected = ref.bsp_order(segments, eye)
    assert_tuple(
        submission.bsp_order(segments, eye), expected, [_pieces, _sources], ["pieces", "sources"]
    )


def _window_scene(seed: int, n: int, width: int, height: int, flat: bool) -> np.ndarray:
    """Window-space triangles (x, y, depth); flat ones have one depth each (no interpenetration)."""
    rng = _hidden(seed)
    centres = np.column_stack([rng.uniform(0, width, n), rng.uniform(0, height, n)])
    xy = centres[:, None, :] + rng.normal(0, min(width, height) / 3, (n, 3, 2))
    if flat:
        depth = np.repeat(rng.permutation(n)[:, None] / n + 0.05, 3, axis=1)
    else:
        depth = rng.uniform(0.0, 1.0, (n, 3))
    return np.concatenate([xy, depth[..., None]], axis=2)


TWO = np.array(
    [
        [[0.1, 0.2, 0.2], [3.3, 0.1, 0.2], [0.2, 3.4, 0.2]],
        [[0.1, 0.1, 0.5], [3.4, 0.2, 0.5], [3.3, 3.2, 0.5]],
    ]
)
TWO_COLORS = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])


def _rendered(got, expected):
    image = functools.partial(assert_image_close, atol=COLOR_ATOL)
    assert_tuple(got, expected, [image, image], ["image", "depth"])


ZBUFFER_CASES = [
    public(TWO, TWO_COLORS, 4, 4, id="two triangles"),
    public(TWO[::-1].copy(), TWO_COLORS[::-1].copy(), 4, 4, id="other order"),
    pytest.param(
        _window_scene(4, 6, 24, 16, flat=False),
        _hidden(5).uniform(0, 1, (6, 3)),
        24,
        16,
        id="random, interpenetrating",
    ),
    pytest.param(
        _window_scene(6, 5, 20, 20, flat=False),
        _hidden(7).uniform(0, 1, (5, 3, 3)),
        20,
        20,
        id="per-vertex colours",
    ),
    pytest.param(
        _window_scene(8, 4, 16, 12, flat=True) + [[[-6.0, 0.0, 0.0]]],
        _hidden(9).uniform(0, 1, (4, 3)),
        16,
        12,
        id="partly outside",
    ),
]


@question("zbuffer", points=5)
@pytest.mark.parametrize("triangles, colors, width, height", ZBUFFER_CASES)
def test_zbuffer(submission, triangles, colors, width, height):
    _rendered(
        submission.zbuffer(triangles, colors, width, height),
        ref.zbuffer(triangles, colors, width, height),
    )


# Two triangles that pass through each other (the notebook's demo scene), and
# three where a tilted one cuts through two flat ones.
CROSSING = np.array(
    [[[4, 10, 0.1], [60, 16, 0.9], [16, 60, 0.5]], [[6, 40, 0.9], [58, 6, 0.2], [52, 58, 0.5]]]
) * 0.5 + [0.3, 0.2, 0.0]
CROSSING_3 = np.array(
    [
        [[1.2, 1.3, 0.2], [22.6, 2.1, 0.2], [3.4, 15.2, 0.2]],
        [[2.1, 14.7, 0.6], [23.3, 12.2, 0.6], [12.8, 1.4, 0.6]],
        [[0.7, 7.6, 0.0], [23.6, 6.3, 1.0], [11.9, 15.8, 0.5]],
    ]
)


def _crossing_scene(seed: int, n: int, width: int, height: int) -> np.ndarray:
    """Random window-space triangles with random depths per vertex: many interpenetrate."""
    return _window_scene(seed, n, width, height, flat=False)


SCANLINE_CASES = [
    public(TWO, TWO_COLORS, 4, 4, id="two triangles"),
    pytest.param(
        _window_scene(10, 6, 24, 16, flat=True),
        _hidden(11).uniform(0, 1, (6, 3)),
        24,
        16,
        id="random flat",
    ),
    pytest.param(
        _window_scene(12, 5, 20, 20, flat=True),
        _hidden(13).uniform(0, 1, (5, 3, 3)),
        20,
        20,
        id="per-vertex colours",
    ),
    pytest.param(CROSSING, TWO_COLORS, 32, 32, id="interpenetrating pair"),
    pytest.param(CROSSING_3, np.eye(3), 24, 16, id="one cuts through two"),
    pytest.param(
        _crossing_scene(14, 10, 24, 16),
        _hidden(15).uniform(0, 1, (10, 3)),
        24,
        16,
        id="random, interpenetrating",
    ),
]


@question("scanline_render", points=3)
@pytest.mark.parametrize("triangles, colors, width, height", SCANLINE_CASES)
def test_scanline_render(submission, triangles, colors, width, height):
    assert_image_close(
        submission.scanline_render(triangles, colors, width, height),
        ref.scanline_render(triangles, colors, width, height),
        atol=COLOR_ATOL,
    )


# Triangle 1, nearer, covers the right part of triangle 0; triangle 0's hidden
# right end still cuts triangle 1's span in two pieces.
OVERLAP = np.array(
    [
        [[0.5, 0.5, 0.5], [6.5, 0.5, 0.5], [0.5, 6.5, 0.5]],
        [[2.5, 0.5, 0.2], [7.5, 0.5, 0.2], [7.5, 6.5, 0.2]],
    ]
)
FLAT_EDGE = np.array([[[1.0, 1.0, 0.3], [5.0, 5.0, 0.3], [9.0, 9.0, 0.3]]])  # zero area


@question("scanline_spans", points=3)
@pytest.mark.parametrize(
    "triangles, y, width",
    [
        public(OVERLAP, 1, 8, id="overlap, scan line 1"),
        public(OVERLAP, 4, 8, id="overlap, scan line 4"),
        pytest.param(OVERLAP, 9, 8, id="below everything"),
        pytest.param(np.concatenate([FLAT_EDGE, OVERLAP]), 2, 8, id="a zero-area triangle"),
        pytest.param(OVERLAP + [[[-3.0, 0.0, 0.0]]], 2, 4, id="partly outside"),
        pytest.param(CROSSING, 14, 32, id="interpenetrating pair"),
        pytest.param(CROSSING_3, 7, 24, id="one cuts through two"),
        pytest.param(_window_scene(16, 8, 32, 24, flat=True), 11, 32, id="random flat"),
        pytest.param(_crossing_scene(17, 8, 32, 24), 9, 32, id="random, interpenetrating"),
    ],
)
def test_scanline_spans(submission, triangles, y, width):
    expected = ref.scanline_spans(triangles, y, width)
    assert_equal_int(submission.scanline_spans(triangles, y, width), expected, shape=expected.shape)


# --- Clipping against the near plane: clip space, where it is z = -w ---

TRIANGLE_OUT_1 = np.array([[0.0, 0.0, 1.0, 1.0], [2.0, 0.0, 1.0, 1.0], [0.0, 2.0, -3.0, 1.0]])
TRIANGLE_OUT_2 = np.array([[0.0, 0.0, 1.0, 2.0], [2.0, 0.0, -4.0, 1.0], [0.0, 2.0, -3.0, 1.0]])
IN_FRONT = np.array(
    [[-1.0, -1.0, 0.5, 2.0], [1.0, -1.0, 0.5, 2.0], [1.0, 1.0, 0.7, 2.5], [-1.0, 1.0, 0.7, 2.5]]
)
BEHIND = np.array([[0.0, 0.0, -3.0, 1.0], [1.0, 0.0, -3.0, 1.0], [0.0, 1.0, -2.5, 1.0]])
ON_PLANE_VERTEX = np.array([[0.0, 0.0, -1.0, 1.0], [1.0, 0.0, -3.0, 1.0], [0.0, 1.0, 1.0, 1.0]])
ON_PLANE_EDGE = np.array(
    [[0.0, 0.0, -1.0, 1.0], [1.0, 0.0, -1.0, 1.0], [1.0, 1.0, -3.0, 1.0], [0.0, 1.0, -3.0, 1.0]]
)


def _convex_in_view(seed: int, n: int) -> np.ndarray:
    """A random convex n-gon near a perspective camera, in its clip space (N, 4)."""
    rng = _hidden(seed)
    eye = rng.uniform(-1, 1, 3)
    gaze = rng.normal(size=3)
    gaze /= np.linalg.norm(gaze)
    u, v = np.linalg.qr(rng.normal(size=(3, 2)))[0].T
    angles = np.sort(rng.uniform(0, 2 * np.pi, n))
    if rng.uniform() < 0.5:
        angles = angles[::-1]  # the other winding
    centre = eye + gaze * rng.uniform(0.0, 2.0)  # the polygon passes near the eye
    radius = rng.uniform(1.0, 3.0)
    world = centre + radius * (np.cos(angles)[:, None] * u + np.sin(angles)[:, None] * v)
    m = camera.perspective(rng.uniform(0.5, 1.5), rng.uniform(0.75, 1.5), 0.5, 50.0) @ (
        camera.look_at(eye, eye + gaze, [0.0, 1.0, 0.0] if abs(gaze[1]) < 0.9 else [1.0, 0.0, 0.0])
    )
    return np.column_stack([world, np.ones(n)]) @ m.T


CLIP_CASES = [
    public(TRIANGLE_OUT_1, id="one vertex behind"),
    public(IN_FRONT, id="wholly in front"),
    pytest.param(TRIANGLE_OUT_2, id="two vertices behind"),
    pytest.param(BEHIND, id="wholly behind"),
    pytest.param(ON_PLANE_VERTEX, id="a vertex on the plane"),
    pytest.param(ON_PLANE_EDGE, id="touches the plane along an edge"),
    pytest.param(TRIANGLE_OUT_1[::-1].copy(), id="one vertex behind, reversed"),
    pytest.param(_convex_in_view(40, 5), id="random pentagon"),
    pytest.param(_convex_in_view(41, 8), id="random octagon"),
    pytest.param(_convex_in_view(42, 12), id="random 12-gon"),
]


@question("clip_polygon_near", points=3)
@pytest.mark.parametrize("polygon", CLIP_CASES)
def test_clip_polygon_near(submission, polygon):
    assert_same_cycle(
        submission.clip_polygon_near(polygon), ref.clip_polygon_near(polygon), atol=ATOL, rtol=RTOL
    )


@question("clip_polygon_near", points=3)
def test_clip_polygon_near_rejects_a_polygon_that_is_not_n_by_4(submission):
    assert_raises(submission.clip_polygon_near, np.array([[0.0, 0.0, 1.0]] * 3))
