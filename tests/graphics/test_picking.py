"""Tests of graphics.picking: unprojection, pick rays and Möller–Trumbore against brute force."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graphics import picking
from graphics.camera import look_at, ndc_to_pixel, orthographic, perspective
from graphics.transforms import apply

SETTINGS = settings(deadline=None, max_examples=50)

EYE = np.array([1.0, 2.0, 6.0])
VIEW = look_at(EYE, [0.0, 0.0, 0.0], [0.0, 1.0, 0.0])
PROJECTION = perspective(np.pi / 3, 4 / 3, 0.5, 20.0)
WIDTH, HEIGHT = 800, 600


def brute_force_ray_triangle(origin, direction, triangles) -> np.ndarray:
    """Plane intersection, then an inside test by signed sub-areas (independent of M–T)."""
    t_out = np.full(len(triangles), np.inf)
    for i, (a, b, c) in enumerate(np.asarray(triangles, dtype=float)):
        normal = np.cross(b - a, c - a)
        denominator = normal @ direction
        if abs(denominator) < 1e-12:
            continue
        t = normal @ (a - origin) / denominator
        if t <= 1e-9:
            continue
        p = origin + t * direction
        areas = [np.cross(b - a, p - a) @ normal, np.cross(c - b, p - b) @ normal,
                 np.cross(a - c, p - c) @ normal]  # fmt: skip
        if min(areas) >= 0:
            t_out[i] = t
    return t_out


def random_scene(rng, n):
    centres = rng.uniform(-1, 1, size=(n, 1, 3))
    return centres + rng.normal(scale=0.3, size=(n, 3, 3))


# --- unproject -------------------------------------------------------------------


def test_unproject_inverts_the_viewing_transformation():
    rng = np.random.default_rng(0)
    world = rng.uniform(-2, 2, size=(30, 3))
    ndc = apply(PROJECTION @ VIEW, world)
    np.testing.assert_allclose(picking.unproject(ndc, VIEW, PROJECTION), world, atol=1e-10)


def test_unproject_of_the_near_centre_is_near_along_the_gaze():
    point = picking.unproject([0, 0, -1], VIEW, PROJECTION)
    gaze = -EYE / np.linalg.norm(EYE)
    np.testing.assert_allclose(point, EYE + 0.5 * gaze, atol=1e-12)


def test_unproject_keeps_the_shape_of_a_single_point():
    assert picking.unproject([0.1, 0.2, 0.3], VIEW, PROJECTION).shape == (3,)
    assert picking.unproject([[0.1, 0.2, 0.3]], VIEW, PROJECTION).shape == (1, 3)


def test_unproject_rejects_a_singular_projection():
    with pytest.raises(ValueError, match="projection @ view must be invertible"):
        picking.unproject([0, 0, 0], VIEW, np.diag([1.0, 1.0, 0.0, 1.0]))


def test_unproject_rejects_a_point_that_unprojects_to_infinity():
    # The NDC depth of the eye's own plane (camera z = 0) has no finite preimage.
    n, f = 0.5, 20.0
    z_eye_plane = (f + n) / (f - n)
    with pytest.raises(ValueError, match="ndc must not unproject to a point at infinity"):
        picking.unproject([0, 0, z_eye_plane], VIEW, PROJECTION)


def test_unproject_rejects_2d_ndc():
    with pytest.raises(ValueError, match=r"ndc must have shape \(N, 3\) or \(3,\); got \(2,\)"):
        picking.unproject([0, 0], VIEW, PROJECTION)


def test_unproject_names_a_bad_view():
    with pytest.raises(ValueError, match=r"view must have shape \(4, 4\)"):
        picking.unproject([0, 0, 0], np.eye(3), PROJECTION)


# --- pick_ray ----------------------------------------------------------------------


def test_pick_ray_direction_is_the_lectures_p1_minus_eye():
    origin, direction = picking.pick_ray(123, 456, WIDTH, HEIGHT, VIEW, PROJECTION)
    expected = (origin - EYE) / np.linalg.norm(origin - EYE)
    np.testing.assert_allclose(direction, expected, atol=1e-12)


def test_pick_ray_origin_is_on_the_near_plane():
    origin, _ = picking.pick_ray(700, 20, WIDTH, HEIGHT, VIEW, PROJECTION)
    assert apply(VIEW, origin)[2] == pytest.approx(-0.5, abs=1e-12)


def test_pick_ray_direction_is_unit_and_away_from_the_eye():
    _, direction = picking.pick_ray(10, 590, WIDTH, HEIGHT, VIEW, PROJECTION)
    assert np.linalg.norm(direction) == pytest.approx(1.0, abs=1e-14)
    assert direction @ (-EYE) > 0


def test_pick_ray_passes_through_the_point_drawn_at_that_pixel():
    target = np.array([0.3, -0.4, 0.8])
    x, y, _ = apply(PROJECTION @ VIEW, target)
    px, py = ndc_to_pixel(x, y, WIDTH, HEIGHT)
    origin, direction = picking.pick_ray(px, py, WIDTH, HEIGHT, VIEW, PROJECTION)
    offset = target - origin
    np.testing.assert_allclose(np.cross(offset, direction), 0.0, atol=1e-12)
    assert offset @ direction > 0


def test_pick_ray_window_centre_looks_at_the_centre():
    _, direction = picking.pick_ray(WIDTH / 2, HEIGHT / 2, WIDTH, HEIGHT, VIEW, PROJECTION)
    np.testing.assert_allclose(direction, -EYE / np.linalg.norm(EYE), atol=1e-12)


def test_pick_ray_top_of_the_window_is_up():
    view = look_at([0, 0, 5], [0, 0, 0], [0, 1, 0])
    _, top = picking.pick_ray(WIDTH / 2, 0, WIDTH, HEIGHT, view, PROJECTION)
    assert top[1] > 0


def test_pick_ray_of_an_orthographic_camera_follows_the_gaze():
    projection = orthographic(-2, 2, -1.5, 1.5, 0.1, 10)
    origin, direction = picking.pick_ray(
        [0, 400, 799], [0, 300, 599], WIDTH, HEIGHT, VIEW, projection
    )
    np.testing.assert_allclose(direction, np.tile(-EYE / np.linalg.norm(EYE), (3, 1)), atol=1e-12)
    assert len({tuple(np.round(o, 9)) for o in origin}) == 3


def test_pick_ray_points_away_from_the_eye_when_near_and_far_are_swapped():
    projection = perspective(np.pi / 3, 4 / 3, 20.0, 0.5)
    _, direction = picking.pick_ray(400, 300, WIDTH, HEIGHT, VIEW, projection)
    assert direction @ (-EYE) > 0


def test_pick_ray_broadcasts_pixel_arrays():
    origin, direction = picking.pick_ray([[0, 1, 2]], [[0], [1]], WIDTH, HEIGHT, VIEW, PROJECTION)
    assert origin.shape == direction.shape == (2, 3, 3)
    single = picking.pick_ray(2, 1, WIDTH, HEIGHT, VIEW, PROJECTION)
    np.testing.assert_allclose(origin[1, 2], single[0], atol=1e-14)
    np.testing.assert_allclose(direction[1, 2], single[1], atol=1e-14)


def test_pick_ray_rejects_a_zero_width():
    with pytest.raises(ValueError, match="width must be an integer"):
        picking.pick_ray(0, 0, 0, HEIGHT, VIEW, PROJECTION)


# --- ray_triangle ------------------------------------------------------------------------


def test_ray_triangle_matches_brute_force():
    rng = np.random.default_rng(0)
    triangles = random_scene(rng, 300)
    hits = 0
    for _ in range(40):
        origin = rng.uniform(-3, 3, size=3)
        direction = rng.uniform(-1, 1, size=3) - origin  # towards the scene
        expected = brute_force_ray_triangle(origin, direction, triangles)
        got = picking.ray_triangle(origin, direction, triangles)
        np.testing.assert_array_equal(np.isinf(got), np.isinf(expected))
        np.testing.assert_allclose(
            got[np.isfinite(got)], expected[np.isfinite(expected)], rtol=1e-9
        )
        hits += np.isfinite(got).sum()
    assert hits > 50  # the comparison is about hits, not only misses


@SETTINGS
@given(st.floats(0.01, 0.98), st.floats(0.01, 0.98), st.floats(0.1, 10.0))
def test_ray_triangle_t_is_the_distance_to_the_hit_point(a, b, distance):
    # Inside, away from the edges, where rounding could tip a hit either way.
    triangle = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    u, v = (a, b) if a + b <= 0.99 else (0.99 - a, 0.99 - b)
    target = triangle[0] + u * (triangle[1] - triangle[0]) + v * (triangle[2] - triangle[0])
    direction = np.array([0.2, -0.3, -1.0])
    direction /= np.linalg.norm(direction)
    origin = target - distance * direction
    t = picking.ray_triangle(origin, direction, triangle[None])
    assert t[0] == pytest.approx(distance, rel=1e-9)


def test_ray_triangle_t_is_in_units_of_the_direction():
    triangle = [[[0, 0, 0], [1, 0, 0], [0, 1, 0]]]
    assert picking.ray_triangle([0.2, 0.2, 4], [0, 0, -2], triangle)[0] == pytest.approx(2.0)


def test_ray_triangle_returns_float64_of_shape_n():
    t = picking.ray_triangle([0, 0, 1], [0, 0, -1], random_scene(np.random.default_rng(0), 7))
    assert t.shape == (7,) and t.dtype == np.float64


def test_ray_triangle_hits_edges_and_vertices():
    triangle = [[[0, 0, 0], [1, 0, 0], [0, 1, 0]]]
    for point in ([0.5, 0.0], [0.5, 0.5], [0.0, 0.0], [1.0, 0.0]):
        assert picking.ray_triangle([*point, 1.0], [0, 0, -1], triangle)[0] == pytest.approx(1.0)


def test_ray_triangle_shared_edge_hits_both_triangles():
    quad = [[[0, 0, 0], [1, 0, 0], [1, 1, 0]], [[0, 0, 0], [1, 1, 0], [0, 1, 0]]]
    np.testing.assert_allclose(picking.ray_triangle([0.5, 0.5, 2], [0, 0, -1], quad), [2.0, 2.0])


def test_ray_triangle_misses_just_outside():
    triangle = [[[0, 0, 0], [1, 0, 0], [0, 1, 0]]]
    assert np.isinf(picking.ray_triangle([0.5 + 1e-9, 0.5, 1.0], [0, 0, -1], triangle)[0])


def test_ray_triangle_ignores_triangles_behind_the_origin():
    triangle = [[[0, 0, 0], [1, 0, 0], [0, 1, 0]]]
    assert np.isinf(picking.ray_triangle([0.2, 0.2, 1.0], [0, 0, 1], triangle)[0])


def test_ray_triangle_ignores_a_hit_at_the_origin():
    triangle = [[[0, 0, 0], [1, 0, 0], [0, 1, 0]]]
    assert np.isinf(picking.ray_triangle([0.2, 0.2, 0.0], [0, 0, -1], triangle)[0])


def test_ray_triangle_misses_when_parallel_even_in_the_plane():
    triangle = [[[0, 0, 0], [1, 0, 0], [0, 1, 0]]]
    assert np.isinf(picking.ray_triangle([-1, 0.2, 0.0], [1, 0, 0], triangle)[0])
    assert np.isinf(picking.ray_triangle([-1, 0.2, 0.5], [1, 0, 0], triangle)[0])


def test_ray_triangle_hits_from_either_side():
    triangle = [[[0, 0, 0], [1, 0, 0], [0, 1, 0]]]
    below = picking.ray_triangle([0.2, 0.2, -3.0], [0, 0, 1], triangle)[0]
    assert below == pytest.approx(3.0)


def test_ray_triangle_of_no_triangles_is_empty():
    assert picking.ray_triangle([0, 0, 0], [0, 0, -1], np.zeros((0, 3, 3))).shape == (0,)


def test_ray_triangle_rejects_a_degenerate_triangle_by_index():
    triangles = [[[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 0, 0], [1, 1, 1], [2, 2, 2]]]
    with pytest.raises(
        ValueError, match="triangles must have non-zero area; triangle 1 is degenerate"
    ):
        picking.ray_triangle([0, 0, 1], [0, 0, -1], triangles)


def test_ray_triangle_rejects_a_repeated_vertex():
    with pytest.raises(ValueError, match="triangle 0 is degenerate"):
        picking.ray_triangle([0, 0, 1], [0, 0, -1], [[[0, 0, 0], [0, 0, 0], [0, 1, 0]]])


def test_ray_triangle_rejects_a_zero_direction():
    with pytest.raises(ValueError, match="direction must be a non-zero vector"):
        picking.ray_triangle([0, 0, 1], [0, 0, 0], [[[0, 0, 0], [1, 0, 0], [0, 1, 0]]])


def test_ray_triangle_rejects_a_bad_triangles_shape():
    with pytest.raises(ValueError, match=r"triangles must have shape \(N, 3, 3\); got \(3, 3\)"):
        picking.ray_triangle([0, 0, 1], [0, 0, -1], [[0, 0, 0], [1, 0, 0], [0, 1, 0]])


def test_ray_triangle_rejects_non_finite_triangles():
    with pytest.raises(ValueError, match=r"triangles must be finite; got nan at index \(0, 2, 1\)"):
        picking.ray_triangle([0, 0, 1], [0, 0, -1], [[[0, 0, 0], [1, 0, 0], [0, np.nan, 0]]])


def test_ray_triangle_rejects_a_bad_origin():
    with pytest.raises(ValueError, match=r"origin must have shape \(3,\)"):
        picking.ray_triangle([0, 0], [0, 0, -1], [[[0, 0, 0], [1, 0, 0], [0, 1, 0]]])


# --- pick -----------------------------------------------------------------------------------


def test_pick_returns_the_nearest_hit():
    rng = np.random.default_rng(0)
    triangles = random_scene(rng, 500)
    origin, direction = np.array([0.0, 0.0, 4.0]), np.array([0.05, 0.02, -1.0])
    expected = brute_force_ray_triangle(origin, direction, triangles)
    index, t = picking.pick(origin, direction, triangles)
    assert index == int(np.argmin(expected))
    assert t == pytest.approx(expected.min(), rel=1e-9)


def test_pick_returns_plain_int_and_float():
    index, t = picking.pick([0.2, 0.2, 1], [0, 0, -1], [[[0, 0, 0], [1, 0, 0], [0, 1, 0]]])
    assert type(index) is int and type(t) is float
    assert (index, t) == (0, 1.0)


def test_pick_nothing_hit():
    assert picking.pick([5, 5, 1], [0, 0, -1], [[[0, 0, 0], [1, 0, 0], [0, 1, 0]]]) == (
        None,
        np.inf,
    )


def test_pick_of_no_triangles():
    assert picking.pick([0, 0, 1], [0, 0, -1], np.zeros((0, 3, 3))) == (None, np.inf)


def test_pick_tie_goes_to_the_lowest_index():
    quad = [[[0, 0, 0], [1, 0, 0], [1, 1, 0]], [[0, 0, 0], [1, 1, 0], [0, 1, 0]]]
    assert picking.pick([0.5, 0.5, 2], [0, 0, -1], quad) == (0, 2.0)
    assert picking.pick([0.5, 0.5, 2], [0, 0, -1], quad[::-1]) == (0, 2.0)


def test_pick_through_a_pixel_finds_the_triangle_drawn_there():
    front = np.array([[-0.5, -0.5, 1.0], [0.5, -0.5, 1.0], [0.0, 0.5, 1.0]])
    back = front - [0.0, 0.0, 2.0]
    centroid = front.mean(axis=0)
    x, y, _ = apply(PROJECTION @ VIEW, centroid)
    px, py = ndc_to_pixel(x, y, WIDTH, HEIGHT)
    origin, direction = picking.pick_ray(px, py, WIDTH, HEIGHT, VIEW, PROJECTION)
    index, t = picking.pick(origin, direction, [back, front])
    assert index == 1
    np.testing.assert_allclose(origin + t * direction, centroid, atol=1e-12)
