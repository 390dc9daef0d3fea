"""Tests of graphics.camera: gluLookAt / gluPerspective / glOrtho against pyglm, projections."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pyglm import glm

from graphics import camera
from graphics.transforms import apply, transform_kind

SETTINGS = settings(deadline=None, max_examples=50)
COORDS = st.floats(-10.0, 10.0, allow_nan=False)
VECTORS = st.tuples(COORDS, COORDS, COORDS)
DIRECTIONS = VECTORS.filter(lambda v: np.linalg.norm(v) > 0.1)


def glm_matrix(m) -> np.ndarray:
    """pyglm stores columns; ``np.array`` of a glm matrix gives it in math (row) order."""
    return np.array(m, dtype=np.float64)


def test_glm_conversion_puts_translation_in_last_column():
    m = glm_matrix(glm.translate(glm.dmat4(1.0), glm.dvec3(1.0, 2.0, 3.0)))
    np.testing.assert_array_equal(m[:3, 3], [1.0, 2.0, 3.0])


# --- look_at ------------------------------------------------------------------


def test_look_at_matches_glm():
    rng = np.random.default_rng(0)
    for _ in range(50):
        eye, center, up = rng.normal(scale=5, size=(3, 3))
        expected = glm_matrix(glm.lookAt(glm.dvec3(*eye), glm.dvec3(*center), glm.dvec3(*up)))
        np.testing.assert_allclose(camera.look_at(eye, center, up), expected, atol=1e-12)


def test_look_at_sends_eye_to_origin_and_center_down_minus_z():
    eye, center = np.array([1.0, 2.0, 3.0]), np.array([-2.0, 0.5, 1.0])
    view = camera.look_at(eye, center, [0, 1, 0])
    np.testing.assert_allclose(apply(view, eye), 0.0, atol=1e-14)
    distance = np.linalg.norm(center - eye)
    np.testing.assert_allclose(apply(view, center), [0, 0, -distance], atol=1e-14)


def test_look_at_puts_up_in_the_upper_half():
    view = camera.look_at([0, 0, 0], [1, 0, 0], [0.3, 1, 0])
    assert apply(view, [0, 1, 0])[1] > 0


@SETTINGS
@given(VECTORS, DIRECTIONS, DIRECTIONS)
def test_look_at_is_rigid(eye, gaze, up):
    center = np.add(eye, gaze)
    sine = np.linalg.norm(np.cross(gaze, up)) / (np.linalg.norm(gaze) * np.linalg.norm(up))
    if sine < 1e-3:
        return
    view = camera.look_at(eye, center, up)
    np.testing.assert_allclose(view[:3, :3] @ view[:3, :3].T, np.eye(3), atol=1e-12)
    assert np.linalg.det(view[:3, :3]) == pytest.approx(1.0)
    assert transform_kind(view) == "rigid"


def test_look_at_rejects_eye_equal_to_center():
    with pytest.raises(ValueError, match="center must differ from eye"):
        camera.look_at([1, 2, 3], [1, 2, 3], [0, 1, 0])


@pytest.mark.parametrize("up", [[0, 0, 1], [0, 0, -3]])
def test_look_at_rejects_up_parallel_to_gaze(up):
    with pytest.raises(ValueError, match="up must not be parallel to the gaze direction"):
        camera.look_at([0, 0, 5], [0, 0, 0], up)


def test_look_at_rejects_zero_up():
    with pytest.raises(ValueError, match="up must be a non-zero vector"):
        camera.look_at([0, 0, 5], [0, 0, 0], [0, 0, 0])


def test_look_at_rejects_a_2d_eye():
    with pytest.raises(ValueError, match=r"eye must have shape \(3,\); got \(2,\)"):
        camera.look_at([0, 5], [0, 0, 0], [0, 1, 0])


def test_look_at_rejects_non_finite_center():
    with pytest.raises(ValueError, match="center must be finite"):
        camera.look_at([0, 0, 5], [0, np.nan, 0], [0, 1, 0])


# --- perspective and orthographic ------------------------------------------------


@pytest.mark.parametrize(
    ("fovy", "aspect", "near", "far"),
    [(np.pi / 2, 1.0, 1.0, 10.0), (0.3, 1.6, 0.1, 1000.0), (2.5, 0.5, 2.0, 3.0)],
)
def test_perspective_matches_glm(fovy, aspect, near, far):
    # glm.perspective computes in float32.
    expected = glm_matrix(glm.perspective(fovy, aspect, near, far))
    np.testing.assert_allclose(camera.perspective(fovy, aspect, near, far), expected, rtol=1e-6)


def test_perspective_maps_near_to_minus_one_and_far_to_plus_one():
    m = camera.perspective(0.9, 1.5, 2.0, 50.0)
    ndc = apply(m, [[0.3, -0.2, -2.0], [4.0, 1.0, -50.0]])
    np.testing.assert_allclose(ndc[:, 2], [-1.0, 1.0], atol=1e-14)


def test_perspective_maps_the_frustum_corner_to_the_cube_corner():
    fovy, aspect, near = 1.2, 2.0, 3.0
    top = near * np.tan(fovy / 2)
    corner = [aspect * top, top, -near]
    np.testing.assert_allclose(
        apply(camera.perspective(fovy, aspect, near, 9.0), corner), [1, 1, -1], atol=1e-14
    )


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ((0.0, 1.0, 1.0, 2.0), r"fovy must be a number in \(0, 3.14159\); got 0.0"),
        ((np.pi, 1.0, 1.0, 2.0), r"fovy must be a number in \(0, 3.14159\)"),
        ((1.0, 0.0, 1.0, 2.0), r"aspect must be a number in \(0, inf\); got 0.0"),
        ((1.0, 1.0, 0.0, 2.0), r"near must be a number in \(0, inf\); got 0.0"),
        ((1.0, 1.0, -1.0, 2.0), r"near must be a number in \(0, inf\); got -1.0"),
        ((1.0, 1.0, 1.0, -2.0), r"far must be a number in \(0, inf\); got -2.0"),
        ((1.0, 1.0, 2.0, 2.0), "far must differ from near; got near = far = 2.0"),
        ((np.nan, 1.0, 1.0, 2.0), "fovy must be finite"),
    ],
)
def test_perspective_rejects_bad_arguments(args, message):
    with pytest.raises(ValueError, match=message):
        camera.perspective(*args)


@pytest.mark.parametrize(
    "bounds",
    [(-1.0, 1.0, -1.0, 1.0, 0.1, 10.0), (0.0, 4.0, -3.0, 1.0, -2.0, 5.0), (2, 1, 3, 1, 1, 0)],
)
def test_orthographic_matches_glm(bounds):
    expected = glm_matrix(glm.ortho(*(float(b) for b in bounds)))
    np.testing.assert_allclose(camera.orthographic(*bounds), expected, rtol=1e-6, atol=1e-7)


def test_orthographic_maps_the_box_to_the_cube():
    m = camera.orthographic(-2, 4, 1, 3, 1, 11)
    ndc = apply(m, [[-2, 1, -1], [4, 3, -11]])
    np.testing.assert_allclose(ndc, [[-1, -1, -1], [1, 1, 1]], atol=1e-15)


@pytest.mark.parametrize(
    ("bounds", "message"),
    [
        ((1, 1, 0, 1, 0, 1), "right must differ from left; got left = right = 1.0"),
        ((0, 1, 2, 2, 0, 1), "top must differ from bottom"),
        ((0, 1, 0, 1, 3, 3), "far must differ from near"),
        ((0, 1, 0, np.inf, 0, 1), "top must be finite"),
    ],
)
def test_orthographic_rejects_bad_bounds(bounds, message):
    with pytest.raises(ValueError, match=message):
        camera.orthographic(*bounds)


# --- Projections onto a plane -------------------------------------------------------


@SETTINGS
@given(DIRECTIONS, VECTORS, DIRECTIONS)
def test_parallel_projection_lands_on_the_plane_along_v(v, q, n):
    v, q, n = (np.array(a) for a in (v, q, n))
    if abs(v @ n) < 0.1 * np.linalg.norm(v) * np.linalg.norm(n):
        return
    points = np.random.default_rng(0).uniform(-10, 10, size=(10, 3))
    projected = apply(camera.parallel_projection(v, q, n), points)
    np.testing.assert_allclose((projected - q) @ n, 0.0, atol=1e-8 * np.linalg.norm(n) * 100)
    moved = projected - points
    np.testing.assert_allclose(np.cross(moved, v), 0.0, atol=1e-8 * 100 * np.linalg.norm(v))


def test_parallel_projection_by_hand():
    # Along (1, 0, -1) onto z = 0: (0, 0, 2) slides two units along x.
    m = camera.parallel_projection([1, 0, -1], [0, 0, 0], [0, 0, 1])
    np.testing.assert_allclose(apply(m, [[0, 0, 2], [1, 1, 0]]), [[2, 0, 0], [1, 1, 0]])


def test_parallel_projection_is_the_lecture_matrix():
    v, q, n = np.array([1.0, 2.0, 3.0]), np.array([0.0, 1.0, -1.0]), np.array([0.0, 1.0, 1.0])
    expected = np.zeros((4, 4))
    expected[:3, :3] = (v @ n) * np.eye(3) - np.outer(v, n)
    expected[:3, 3] = (q @ n) * v
    expected[3, 3] = v @ n
    np.testing.assert_array_equal(camera.parallel_projection(v, q, n), expected)


def test_parallel_projection_is_affine():
    assert transform_kind(camera.parallel_projection([1, 1, 1], [0, 0, 1], [0, 0, 1])) == "affine"


def test_parallel_projection_rejects_v_parallel_to_the_plane():
    with pytest.raises(ValueError, match=r"v must not be parallel to the plane \(v·n = 0\)"):
        camera.parallel_projection([1, 0, 0], [0, 0, 0], [0, 0, 1])


def test_parallel_projection_rejects_a_zero_normal():
    with pytest.raises(ValueError, match="n must be a non-zero vector"):
        camera.parallel_projection([1, 0, 0], [0, 0, 0], [0, 0, 0])


def test_parallel_projection_rejects_a_zero_direction():
    with pytest.raises(ValueError, match="v must be a non-zero vector"):
        camera.parallel_projection([0, 0, 0], [0, 0, 0], [0, 0, 1])


@SETTINGS
@given(VECTORS, DIRECTIONS)
def test_perspective_projection_lands_on_the_plane_through_the_origin_ray(q, n):
    q, n = np.array(q), np.array(n)
    if abs(q @ n) < 0.1 * np.linalg.norm(n):
        return
    points = np.random.default_rng(0).uniform(-10, 10, size=(10, 3))
    points = points[np.abs(points @ n) > 0.1 * np.linalg.norm(n)]  # not sent to infinity
    projected = apply(camera.perspective_projection(q, n), points)
    scale = np.linalg.norm(n) * max(1.0, np.abs(projected).max())
    np.testing.assert_allclose((projected - q) @ n, 0.0, atol=1e-9 * scale)
    # On the line from the eye (the origin) through the point.
    np.testing.assert_allclose(np.cross(projected, points), 0.0, atol=1e-9 * scale * 10)


def test_perspective_projection_by_hand():
    # Onto z = -1 from the origin: (2, 4, -2) is twice as far, so it halves.
    m = camera.perspective_projection([0, 0, -1], [0, 0, 1])
    np.testing.assert_allclose(apply(m, [2, 4, -2]), [1, 2, -1])


def test_perspective_projection_is_the_lecture_matrix():
    q, n = np.array([1.0, 2.0, 3.0]), np.array([0.0, 0.0, 2.0])
    expected = np.zeros((4, 4))
    expected[:3, :3] = (q @ n) * np.eye(3)
    expected[3, :3] = n
    np.testing.assert_array_equal(camera.perspective_projection(q, n), expected)
    assert transform_kind(expected) == "projective"


def test_perspective_projection_rejects_a_plane_through_the_origin():
    with pytest.raises(ValueError, match=r"q must not lie on a plane through the origin"):
        camera.perspective_projection([1, 0, 0], [0, 0, 1])


def test_perspective_projection_rejects_a_zero_normal():
    with pytest.raises(ValueError, match="n must be a non-zero vector"):
        camera.perspective_projection([0, 0, 1], [0, 0, 0])


# --- Pixels and NDC ------------------------------------------------------------------


def test_pixel_to_ndc_lecture_example():
    # ERRATA: x = 2·(500/1000) − 1 = 0.0, y = 1 − 2·(250/1000) = 0.5.
    assert camera.pixel_to_ndc(500, 250, 1000, 1000) == (0.0, 0.5)


def test_pixel_to_ndc_scalars_give_a_tuple_of_floats():
    x, y = camera.pixel_to_ndc(1, 2, 10, 10)
    assert isinstance(x, float) and isinstance(y, float)
    assert isinstance(x, np.float64)


def test_pixel_to_ndc_window_corners():
    x, y = camera.pixel_to_ndc([0, 640, 0, 640], [0, 0, 480, 480], 640, 480)
    np.testing.assert_array_equal(x, [-1, 1, -1, 1])
    np.testing.assert_array_equal(y, [1, 1, -1, -1])


def test_pixel_to_ndc_broadcasts():
    x, y = camera.pixel_to_ndc([[0], [50], [100]], [0, 100], 100, 100)
    assert x.shape == y.shape == (3, 2)
    assert x.dtype == np.float64
    np.testing.assert_array_equal(x[:, 0], [-1, 0, 1])
    np.testing.assert_array_equal(y[0], [1, -1])


def test_ndc_to_pixel_inverts_pixel_to_ndc():
    rng = np.random.default_rng(0)
    px, py = rng.uniform(0, 800, size=50), rng.uniform(0, 600, size=50)
    back = camera.ndc_to_pixel(*camera.pixel_to_ndc(px, py, 800, 600), 800, 600)
    np.testing.assert_allclose(back, (px, py), atol=1e-12)


def test_ndc_to_pixel_lecture_example():
    assert camera.ndc_to_pixel(0.0, 0.5, 1000, 1000) == (500.0, 250.0)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ((1, 1, 0, 10), r"width must be an integer in \[1, inf\); got 0"),
        ((1, 1, 10, 2.5), "height must be an integer; got 2.5"),
        ((np.nan, 1, 10, 10), "px must be finite"),
        (
            ([1, 2], [1, 2, 3], 10, 10),
            r"px and py must broadcast to one shape; got \(2,\) and \(3,\)",
        ),
    ],
)
def test_pixel_to_ndc_rejects_bad_arguments(args, message):
    with pytest.raises(ValueError, match=message):
        camera.pixel_to_ndc(*args)


def test_ndc_to_pixel_rejects_bad_arguments():
    with pytest.raises(ValueError, match="y must be finite"):
        camera.ndc_to_pixel(0.0, np.inf, 10, 10)
