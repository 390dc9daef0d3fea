"""Notebook 10, visible surfaces: the questions and their cases.

Graded (points): ``painters_order`` (2), ``depth_overlaps`` (3),
``zbuffer`` (5), ``scanline_render`` (3). Not graded: ``bsp_build`` and
``bsp_back_to_front`` (a tree does not cross to the learner's process: only
plain data does) and ``paint`` (the demo's helper).

- ``painters_order``: exact int indices, farthest first. The scenes' z-extents
  are disjoint, so every reasonable sort key (farthest point, centroid,
  nearest point) gives the same order; the lecture leaves the key open.
- ``depth_overlaps``: the exact (P, 2) array of pairs ``i < j``, sorted.
  Random scenes never have triangles that only touch.
- ``zbuffer``: the pair ``(image, depth)``, both pictures compared with
  ``COLOR_ATOL`` = 1e-6 (``inf`` where nothing is drawn must be ``inf``);
  ``scanline_render``: the image alone. Vertices have non-integer window
  coordinates, so no pixel centre lies on an edge and the coverage rule for
  boundary pixels is not graded; scan-line scenes have no interpenetrating
  triangles, where the method is exact.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from grader import hidden
from grader.compare import assert_equal_int, assert_image_close, assert_tuple
from grader.plugin import public, question
from grader.questions import COLOR_ATOL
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


@question("scanline_render", points=3)
@pytest.mark.parametrize(
    "triangles, colors, width, height",
    [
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
    ],
)
def test_scanline_render(submission, triangles, colors, width, height):
    assert_image_close(
        submission.scanline_render(triangles, colors, width, height),
        ref.scanline_render(triangles, colors, width, height),
        atol=COLOR_ATOL,
    )
