"""Notebook 09, textures: the questions and their cases.

Graded (points): ``cylindrical_uv`` (2), ``spherical_uv`` (2),
``perspective_weights`` (2), ``sample_nearest`` (3), ``sample_bilinear`` (3), ``mipmaps`` (2),
``mip_level`` (2), ``sample_trilinear`` (2), ``bump_normals`` (2),
``displace`` (1), ``sphere_map_uv`` (2), ``billboard`` (2),
``apply_light_map`` (1).

Everything is compared with :mod:`graphics.textures` within ``ATOL`` = 1e-9
(texture values and coordinates come from a few arithmetic steps);
``mipmaps`` is a list of float arrays, level by level. The conventions are
the module's: (u, v) = (0, 0) at the texture's bottom-left, texel centres at
half-integers of ``u·W`` and ``(1 − v)·H``, wrap ``"repeat"`` or
``"clamp"``. Random texture coordinates never fall exactly on a texel
border, so the nearest-texel tie rule is not graded. ``billboard`` must
raise ``ValueError`` when ``up`` is parallel to the view direction (one case
of five).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from grader import hidden
from grader.compare import assert_close, assert_list, assert_raises, assert_scalar_close
from grader.plugin import public, question
from grader.questions import ATOL
from graphics import textures as ref

NOTEBOOK = "09_textures"
REFERENCE_MODULES = ("graphics.textures",)


def _hidden(key: int) -> np.random.Generator:
    """Inputs of hidden cases, drawn from the instructor's secret at grading time."""
    return hidden.rng(NOTEBOOK, key)


def _close(got, expected):
    if np.ndim(expected) == 0:
        assert_scalar_close(got, float(expected), atol=ATOL)
    else:
        assert_close(got, expected, atol=ATOL)


def _cylinder_points(seed: int, n: int) -> np.ndarray:
    rng = _hidden(seed)
    theta = rng.uniform(0, 2 * np.pi, n)
    r = rng.uniform(0.5, 2.0, n)
    return np.column_stack([r * np.cos(theta), r * np.sin(theta), rng.uniform(-0.5, 3.5, n)])


@question("cylindrical_uv", points=2)
@pytest.mark.parametrize(
    "points, height",
    [
        public(
            np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 1.0], [-1.0, 0.0, 2.0]]),
            2.0,
            id="quarter turns",
        ),
        pytest.param(np.array([[0.0, -2.0, 1.0], [1.0, -1e-3, 0.5]]), 1.0, id="below the x axis"),
        pytest.param(_cylinder_points(0, 20), 3.0, id="random"),
    ],
)
def test_cylindrical_uv(submission, points, height):
    _close(submission.cylindrical_uv(points, height), ref.cylindrical_uv(points, height))


@question("spherical_uv", points=2)
@pytest.mark.parametrize(
    "points",
    [
        public(np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.0]]), id="axes"),
        pytest.param(np.array([[0.0, -1.0, -1.0], [-1.0, -0.5, 0.2]]), id="southern, western"),
        pytest.param(_hidden(1).normal(size=(20, 3)) * 3, id="random"),
    ],
)
def test_spherical_uv(submission, points):
    _close(submission.spherical_uv(points), ref.spherical_uv(points))


def _receding(seed: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Screen weights of n points inside a triangle and its corners' w, far apart in depth."""
    rng = _hidden(seed)
    return rng.dirichlet([1.0, 1.0, 1.0], n), rng.uniform([0.5, 2.0, 8.0], [1.5, 6.0, 30.0])


@question("perspective_weights", points=2)
@pytest.mark.parametrize(
    "bary, w",
    [
        public(np.array([0.5, 0.5, 0.0]), np.array([1.0, 3.0, 2.0]), id="halfway, near and far"),
        public(np.array([0.2, 0.3, 0.5]), np.array([2.0, 2.0, 2.0]), id="equal w"),
        pytest.param(np.full((4, 3), 1 / 3), np.array([1.0, 2.0, 4.0]), id="centroids"),
        pytest.param(np.array([1.0, 0.0, 0.0]), np.array([0.1, 9.0, 3.0]), id="a corner"),
        pytest.param(*_receding(26, 30), id="random, receding"),
        pytest.param(
            _hidden(27).dirichlet([1.0, 1.0, 1.0], 12),
            _hidden(28).uniform(0.5, 10.0, (12, 3)),
            id="random, w per point",
        ),
    ],
)
def test_perspective_weights(submission, bary, w):
    _close(submission.perspective_weights(bary, w), ref.perspective_weights(bary, w))


@question("perspective_weights", points=2)
def test_perspective_weights_rejects_a_corner_behind_the_eye(submission):
    assert_raises(
        submission.perspective_weights, np.array([0.5, 0.5, 0.0]), np.array([1.0, 0.0, 2.0])
    )


TEX_2x2 = np.array([[1.0, 2.0], [3.0, 4.0]])
TEX_RGB = _hidden(2).uniform(0, 1, (4, 8, 3))
TEX_GREY = _hidden(3).uniform(0, 1, (5, 3))
UV_INSIDE = _hidden(4).uniform(0, 1, (25, 2))
UV_OUTSIDE = _hidden(5).uniform(-1.5, 2.5, (25, 2))

SAMPLE_CASES = [
    public(
        TEX_2x2,
        np.array([[0.25, 0.25], [0.75, 0.75], [0.25, 0.75]]),
        "repeat",
        id="2x2 texel centres",
    ),
    public(TEX_2x2, np.array([[0.1, 0.6], [0.4, 0.45]]), "clamp", id="2x2 clamp"),
    pytest.param(TEX_RGB, UV_INSIDE, "repeat", id="rgb inside"),
    pytest.param(TEX_RGB, UV_OUTSIDE, "repeat", id="rgb repeat outside"),
    pytest.param(TEX_RGB, UV_OUTSIDE, "clamp", id="rgb clamp outside"),
    pytest.param(TEX_GREY, UV_OUTSIDE.reshape(5, 5, 2), "repeat", id="grey, grid of uv"),
    pytest.param(TEX_GREY, UV_OUTSIDE[:7], "clamp", id="grey clamp"),
]


@question("sample_nearest", points=3)
@pytest.mark.parametrize("texture, uv, wrap", SAMPLE_CASES)
def test_sample_nearest(submission, texture, uv, wrap):
    _close(submission.sample_nearest(texture, uv, wrap), ref.sample_nearest(texture, uv, wrap))


@question("sample_bilinear", points=3)
@pytest.mark.parametrize("texture, uv, wrap", SAMPLE_CASES)
def test_sample_bilinear(submission, texture, uv, wrap):
    _close(submission.sample_bilinear(texture, uv, wrap), ref.sample_bilinear(texture, uv, wrap))


@question("mipmaps", points=2)
@pytest.mark.parametrize(
    "texture",
    [
        public(np.arange(16.0).reshape(4, 4), id="4x4"),
        pytest.param(_hidden(6).uniform(0, 1, (8, 8, 3)), id="rgb 8x8"),
        pytest.param(_hidden(7).uniform(0, 1, (4, 16)), id="4x16"),
        pytest.param(np.array([[0.5]]), id="1x1"),
    ],
)
def test_mipmaps(submission, texture):
    assert_list(
        submission.mipmaps(texture),
        ref.mipmaps(texture),
        functools.partial(assert_close, atol=ATOL),
        what="level",
    )


@question("mip_level", points=2)
@pytest.mark.parametrize(
    "duv_dx, duv_dy, size",
    [
        public(
            np.array([1 / 64, 0.0]),
            np.array([0.0, 1 / 64]),
            256,
            id="4 texels a pixel",
        ),
        pytest.param(np.array([1 / 1024, 0.0]), np.array([0.0, 1 / 1024]), 256, id="magnified"),
        pytest.param(
            np.array([0.01, 0.02]),
            np.array([0.03, -0.005]),
            np.array([512, 128]),
            id="oblique, not square",
        ),
        pytest.param(
            _hidden(8).normal(0, 0.02, (10, 2)),
            _hidden(9).normal(0, 0.02, (10, 2)),
            256,
            id="random rows",
        ),
        pytest.param(
            _hidden(24).normal(0, 0.005, (8, 2)),
            _hidden(25).normal(0, 0.005, (8, 2)),
            256,
            id="random rows, some magnified",
        ),
    ],
)
def test_mip_level(submission, duv_dx, duv_dy, size):
    _close(submission.mip_level(duv_dx, duv_dy, size), ref.mip_level(duv_dx, duv_dy, size))


LEVELS_RGB = ref.mipmaps(_hidden(10).uniform(0, 1, (8, 8, 3)))


@question("sample_trilinear", points=2)
@pytest.mark.parametrize(
    "levels, uv, lam",
    [
        public(
            ref.mipmaps(np.arange(16.0).reshape(4, 4)),
            np.array([[0.3, 0.6]]),
            0.5,
            id="between 0 and 1",
        ),
        pytest.param(LEVELS_RGB, UV_INSIDE[:10], 1.0, id="integer level"),
        pytest.param(
            LEVELS_RGB, UV_OUTSIDE[:10], _hidden(11).uniform(0, 3, 10), id="level per point"
        ),
        pytest.param(LEVELS_RGB, UV_INSIDE[:6], 1.3, id="between 1 and 2"),
        pytest.param(LEVELS_RGB, UV_INSIDE[:5], 9.0, id="beyond the last level"),
    ],
)
def test_sample_trilinear(submission, levels, uv, lam):
    _close(submission.sample_trilinear(levels, uv, lam), ref.sample_trilinear(levels, uv, lam))


@question("bump_normals", points=2)
@pytest.mark.parametrize(
    "height, strength",
    [
        public(np.tile(np.arange(4.0), (3, 1)), 1.0, id="ramp to the right"),
        pytest.param(np.tile(np.arange(3.0)[:, None], (1, 4)), 0.5, id="ramp down the rows"),
        pytest.param(_hidden(12).uniform(0, 1, (6, 7)), 2.0, id="random"),
    ],
)
def test_bump_normals(submission, height, strength):
    _close(submission.bump_normals(height, strength), ref.bump_normals(height, strength))


@question("displace", points=1)
@pytest.mark.parametrize(
    "vertices, normals, heights",
    [
        public(
            np.zeros((2, 3)),
            np.array([[0.0, 0.0, 2.0], [0.0, 3.0, 0.0]]),
            np.array([0.5, -1.0]),
            id="long normals",
        ),
        pytest.param(
            _hidden(13).normal(size=(6, 3)), _hidden(14).normal(size=(6, 3)), 0.25, id="one height"
        ),
        pytest.param(
            _hidden(15).normal(size=(6, 3)),
            _hidden(16).normal(size=(6, 3)),
            _hidden(17).uniform(-1, 1, 6),
            id="random",
        ),
    ],
)
def test_displace(submission, vertices, normals, heights):
    _close(
        submission.displace(vertices, normals, heights), ref.displace(vertices, normals, heights)
    )


@question("sphere_map_uv", points=2)
@pytest.mark.parametrize(
    "directions",
    [
        public(np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]]), id="back and side"),
        pytest.param(np.array([0.0, 3.0, 4.0]), id="one, not unit"),
        pytest.param(_hidden(18).normal(size=(15, 3)) + [0.0, 0.0, 0.5], id="random"),
    ],
)
def test_sphere_map_uv(submission, directions):
    _close(submission.sphere_map_uv(directions), ref.sphere_map_uv(directions))


@question("billboard", points=2)
@pytest.mark.parametrize(
    "position, eye, up",
    [
        public(
            np.zeros(3),
            np.array([5.0, 0.0, 0.0]),
            np.array([0.0, 0.0, 1.0]),
            id="viewer on x",
        ),
        pytest.param(
            np.array([1.0, 2.0, 3.0]),
            np.array([4.0, -2.0, 3.5]),
            np.array([0.0, 0.0, 1.0]),
            id="tilted up",
        ),
        pytest.param(
            np.array([1.0, 0.0, 0.0]),
            np.array([1.0, 0.0, 10.0]),
            np.array([0.0, 2.0, 0.3]),
            id="long up",
        ),
        pytest.param(*_hidden(19).normal(size=(3, 3)) * [[3.0], [3.0], [1.0]], id="random"),
    ],
)
def test_billboard(submission, position, eye, up):
    assert_close(
        submission.billboard(position, eye, up),
        ref.billboard(position, eye, up),
        shape=(4, 4),
        atol=ATOL,
    )


@question("billboard", points=2)
def test_billboard_rejects_parallel_up(submission):
    assert_raises(
        submission.billboard, np.zeros(3), np.array([0.0, 0.0, 5.0]), np.array([0.0, 0.0, 1.0])
    )


@question("apply_light_map", points=1)
@pytest.mark.parametrize(
    "albedo, light_map",
    [
        public(
            np.full((2, 2, 3), 0.5),
            np.array([[0.0, 1.0], [2.0, 0.5]]),
            id="grey light",
        ),
        pytest.param(
            _hidden(20).uniform(0, 1, (3, 4, 3)),
            _hidden(21).uniform(0, 2, (3, 4, 3)),
            id="coloured light",
        ),
        pytest.param(
            _hidden(22).uniform(0, 1, (3, 4, 3)),
            _hidden(23).uniform(0, 1.5, (3, 4)),
            id="random grey",
        ),
    ],
)
def test_apply_light_map(submission, albedo, light_map):
    _close(submission.apply_light_map(albedo, light_map), ref.apply_light_map(albedo, light_map))
