"""Orientation, area, point in triangle, ear-clipping triangulation, barycentric coordinates.

Triangulations are checked against the contract, not against a stored answer:
n − 2 counter-clockwise triangles on the polygon's own vertices whose areas add
up to the polygon's and which tile it (random points inside the polygon, as
matplotlib's independent point-in-polygon test decides it, fall in exactly one
triangle; points outside fall in none); mapbox_earcut (C++) is the anchor for
the count and the total area.
"""

from __future__ import annotations

import mapbox_earcut
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from matplotlib.path import Path

from graphics.polygons import (
    barycentric,
    barycentric_cramer,
    ccw,
    point_in_triangle,
    polygon_area,
    triangulate,
    triangulate_naive,
)

TRIANGULATIONS = [triangulate, triangulate_naive]


# ---------------------------------------------------------------------------
# Polygons to triangulate
# ---------------------------------------------------------------------------


def star_polygon(n: int, outer: float = 1.0, inner: float = 0.5) -> np.ndarray:
    """A regular star with n vertices (n/2 tips), counter-clockwise."""
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    r = np.where(np.arange(n) % 2 == 0, outer, inner)
    return np.column_stack([r * np.cos(t), r * np.sin(t)])


def radial_polygon(n: int, rng: np.random.Generator) -> np.ndarray:
    """Random angles around the origin, increasing, with random radii: simple, CCW.

    One angle in each of n equal sectors keeps every gap below π (for n ≥ 4),
    so the origin sees every vertex and the polygon is star-shaped, hence simple.
    """
    t = (np.arange(n) + rng.uniform(0.0, 1.0, n)) * (2.0 * np.pi / n)
    r = rng.uniform(0.2, 1.0, n)
    return np.column_stack([r * np.cos(t), r * np.sin(t)])


def comb_polygon(teeth: int) -> np.ndarray:
    """A comb: a bar along the bottom with ``teeth`` thin teeth pointing up, CCW."""
    points = [(0.0, 0.0), (2.0 * teeth - 1.0, 0.0)]
    for k in reversed(range(teeth)):
        x = 2.0 * k
        points += [(x + 1.0, 1.0), (x + 1.0, 5.0), (x, 5.0), (x, 1.0)]
    # The outer sides of the first and last teeth carry a collinear vertex at y = 1.
    return np.array(points)


def spiral_polygon(turns: float = 3.0, samples: int = 120) -> np.ndarray:
    """A band around an Archimedean spiral, out along one side, back along the other."""
    t = np.linspace(0.0, 2.0 * np.pi * turns, samples)
    outer = 1.0 + t / (2.0 * np.pi)
    inner = outer - 0.5
    out = np.column_stack([outer * np.cos(t), outer * np.sin(t)])
    back = np.column_stack([inner * np.cos(t), inner * np.sin(t)])[::-1]
    return np.vstack([out, back])


def rectangle_with_collinear_runs(per_side: int) -> np.ndarray:
    """A 3 × 2 rectangle with ``per_side`` extra points on every side."""
    s = np.linspace(0.0, 1.0, per_side + 2)[:-1]
    sides = [
        np.column_stack([3.0 * s, 0.0 * s]),
        np.column_stack([3.0 + 0.0 * s, 2.0 * s]),
        np.column_stack([3.0 - 3.0 * s, 2.0 + 0.0 * s]),
        np.column_stack([0.0 * s, 2.0 - 2.0 * s]),
    ]
    return np.vstack(sides)


def shoelace(polygon: np.ndarray) -> float:
    x, y = polygon[:, 0], polygon[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def triangle_areas(polygon: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    a, b, c = (polygon[triangles[:, k]] for k in range(3))
    return 0.5 * (
        (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    )


def assert_triangulates(polygon: np.ndarray, triangles: np.ndarray, *, samples: int = 2000) -> None:
    """The whole contract of a triangulation of ``polygon``."""
    n = len(polygon)
    assert triangles.dtype == np.int64
    assert triangles.shape == (n - 2, 3)
    assert triangles.min() >= 0 and triangles.max() < n
    assert np.all(np.sort(triangles, axis=1)[:, 1:] != np.sort(triangles, axis=1)[:, :-1])
    areas = triangle_areas(polygon, triangles)
    assert np.all(areas > 0), "every triangle counter-clockwise with positive area"
    total = abs(shoelace(polygon))
    assert np.sum(areas) == pytest.approx(total, rel=1e-9)
    # Tiling: random points inside the polygon lie in exactly one triangle,
    # points outside in none (boundaries have probability zero).
    rng = np.random.default_rng(0)
    low, high = polygon.min(axis=0), polygon.max(axis=0)
    points = rng.uniform(low, high, size=(samples, 2))
    inside = Path(polygon).contains_points(points)
    a, b, c = (polygon[triangles[:, k]][np.newaxis] for k in range(3))
    p = points[:, np.newaxis]

    def side(u, v):
        return (v[..., 0] - u[..., 0]) * (p[..., 1] - u[..., 1]) - (v[..., 1] - u[..., 1]) * (
            p[..., 0] - u[..., 0]
        )

    hits = ((side(a, b) > 0) & (side(b, c) > 0) & (side(c, a) > 0)).sum(axis=1)
    np.testing.assert_array_equal(hits, inside.astype(int))


def earcut_reference(polygon: np.ndarray) -> np.ndarray:
    flat = mapbox_earcut.triangulate_float64(polygon, np.array([len(polygon)], dtype=np.uint32))
    return flat.reshape(-1, 3).astype(np.int64)


# ---------------------------------------------------------------------------
# ccw and polygon_area
# ---------------------------------------------------------------------------


def test_ccw_is_twice_the_signed_area():
    # The right triangle with legs 3 and 4 has area 6.
    assert ccw([0, 0], [3, 0], [0, 4]) == 12.0
    assert ccw([0, 0], [0, 4], [3, 0]) == -12.0


def test_ccw_is_zero_for_collinear_points():
    assert ccw([0, 0], [1, 2], [3, 6]) == 0.0


def test_ccw_broadcasts_over_rows():
    a = np.zeros((3, 2))
    c = np.array([[0, 1], [0, -1], [5, 0]])
    np.testing.assert_array_equal(ccw(a, [1, 0], c), [1.0, -1.0, 0.0])


def test_ccw_rejects_rows_that_do_not_broadcast():
    with pytest.raises(ValueError, match=r"a, b, c must have the same number of rows"):
        ccw(np.zeros((3, 2)), [1, 0], np.zeros((4, 2)))


def test_ccw_rejects_a_wrong_shape():
    with pytest.raises(ValueError, match=r"b must have shape \(2,\) or \(N, 2\); got \(3,\)"):
        ccw([0, 0], [1, 0, 0], [0, 1])


def test_polygon_area_is_positive_for_ccw_and_negative_for_cw():
    rectangle = np.array([[0, 0], [3, 0], [3, 2], [0, 2]])
    assert polygon_area(rectangle) == 6.0
    assert polygon_area(rectangle[::-1]) == -6.0


def test_polygon_area_of_a_regular_polygon_matches_the_formula():
    n = 12
    polygon = star_polygon(n, 2.0, 2.0)
    assert polygon_area(polygon) == pytest.approx(0.5 * n * 4.0 * np.sin(2 * np.pi / n), rel=1e-12)


def test_polygon_area_does_not_lose_precision_far_from_the_origin():
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]]) + 1e8
    assert polygon_area(square) == pytest.approx(1.0, rel=1e-12)


def test_polygon_area_rejects_fewer_than_three_vertices():
    with pytest.raises(ValueError, match=r"polygon must have at least 3 vertices; got 2"):
        polygon_area([[0, 0], [1, 1]])


# ---------------------------------------------------------------------------
# point_in_triangle
# ---------------------------------------------------------------------------

A, B, C = [0.0, 0.0], [4.0, 0.0], [0.0, 4.0]


def test_point_in_triangle_inside_and_outside():
    assert point_in_triangle([1, 1], A, B, C) is True
    assert point_in_triangle([3, 3], A, B, C) is False


def test_point_in_triangle_includes_edges_and_corners():
    on_boundary = np.array([[2, 0], [0, 2], [2, 2], [0, 0], [4, 0], [0, 4]])
    assert np.all(point_in_triangle(on_boundary, A, B, C))


def test_point_in_triangle_does_not_depend_on_orientation():
    points = np.random.default_rng(0).uniform(-1, 5, size=(200, 2))
    np.testing.assert_array_equal(
        point_in_triangle(points, A, B, C), point_in_triangle(points, A, C, B)
    )


def test_point_in_triangle_returns_one_bool_a_row():
    got = point_in_triangle(np.array([[1, 1], [5, 5], [-1, 0]]), A, B, C)
    assert got.dtype == np.bool_
    np.testing.assert_array_equal(got, [True, False, False])


def test_point_in_degenerate_triangle_is_on_the_segment():
    a, b, c = [0, 0], [1, 1], [2, 2]
    np.testing.assert_array_equal(
        point_in_triangle([[1.5, 1.5], [3, 3], [1, 0]], a, b, c), [True, False, False]
    )


def test_point_in_triangle_rejects_a_corner_of_wrong_shape():
    with pytest.raises(ValueError, match=r"c must have shape \(2,\); got \(2, 2\)"):
        point_in_triangle([0, 0], A, B, [C, C])


# ---------------------------------------------------------------------------
# Barycentric coordinates
# ---------------------------------------------------------------------------

coordinate = st.floats(-100, 100, allow_nan=False, allow_infinity=False)
point = st.tuples(coordinate, coordinate)
# Multiples of 1/8 keep every sub-area exact, so on-edge points are really on the edge.
grid_coordinate = st.integers(-80, 80).map(lambda k: k / 8)
grid_point = st.tuples(grid_coordinate, grid_coordinate)


def well_shaped(a, b, c) -> bool:
    a, b, c = map(np.asarray, (a, b, c))
    longest = max(np.sum((b - a) ** 2), np.sum((c - a) ** 2), np.sum((c - b) ** 2))
    return abs(ccw(a, b, c)) > 1e-3 * longest and longest > 1e-2


def test_barycentric_of_the_corners_is_the_identity():
    for method in (barycentric, barycentric_cramer):
        np.testing.assert_allclose(method(np.array([A, B, C]), A, B, C), np.eye(3), atol=1e-15)


def test_barycentric_of_the_centroid_is_one_third_each():
    centroid = np.mean([A, B, C], axis=0)
    for method in (barycentric, barycentric_cramer):
        np.testing.assert_allclose(method(centroid, A, B, C), [1 / 3] * 3, rtol=1e-14)


def test_barycentric_cramer_gamma_is_one_minus_alpha_minus_beta():
    # The notes' gamma = alpha - beta - 1 would give -1.5 here.
    alpha, beta, gamma = barycentric_cramer([1, 2], A, B, C)
    assert (alpha, beta, gamma) == pytest.approx((0.25, 0.25, 0.5), abs=1e-15)


def test_barycentric_shapes_follow_the_point_shape():
    assert barycentric([1, 1], A, B, C).shape == (3,)
    assert barycentric_cramer([1, 1], A, B, C).shape == (3,)
    assert barycentric(np.zeros((5, 2)), A, B, C).shape == (5, 3)
    assert barycentric_cramer(np.zeros((5, 2)), A, B, C).shape == (5, 3)


@pytest.mark.parametrize("method", [barycentric, barycentric_cramer])
def test_barycentric_rejects_a_zero_area_triangle(method):
    with pytest.raises(ValueError, match=r"triangle a, b, c must have non-zero area"):
        method([0, 0], [0, 0], [1, 1], [2, 2])


@pytest.mark.parametrize("method", [barycentric, barycentric_cramer])
def test_barycentric_rejects_a_point_of_wrong_shape(method):
    with pytest.raises(ValueError, match=r"p must have shape \(2,\) or \(N, 2\); got \(3,\)"):
        method([0, 0, 0], A, B, C)


@settings(deadline=None, max_examples=60)
@given(point, point, point, st.lists(point, min_size=1, max_size=8))
def test_barycentric_reconstructs_the_point_and_sums_to_one(a, b, c, points):
    assume(well_shaped(a, b, c))
    p = np.array(points)
    corners = np.array([a, b, c])
    scale = np.max(np.abs(np.vstack([corners, p]))) + 1.0
    for method in (barycentric, barycentric_cramer):
        w = method(p, a, b, c)
        np.testing.assert_allclose(w.sum(axis=1), 1.0, atol=1e-9 * scale)
        np.testing.assert_allclose(w @ corners, p, atol=1e-9 * scale * scale)


@settings(deadline=None, max_examples=60)
@given(point, point, point, st.lists(point, min_size=1, max_size=8))
def test_barycentric_methods_agree(a, b, c, points):
    assume(well_shaped(a, b, c))
    p = np.array(points)
    scale = np.max(np.abs(np.vstack([a, b, c, p]))) + 1.0
    np.testing.assert_allclose(
        barycentric(p, a, b, c), barycentric_cramer(p, a, b, c), atol=1e-9 * scale
    )


@settings(deadline=None, max_examples=100)
@given(grid_point, grid_point, grid_point, st.lists(grid_point, min_size=1, max_size=8))
def test_point_in_triangle_agrees_with_nonnegative_barycentric(a, b, c, points):
    assume(ccw(a, b, c) != 0)
    p = np.array(points)
    np.testing.assert_array_equal(
        point_in_triangle(p, a, b, c), np.all(barycentric(p, a, b, c) >= 0, axis=1)
    )


# ---------------------------------------------------------------------------
# Triangulation: both methods, one contract
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("method", TRIANGULATIONS)
def test_triangle_is_its_own_triangulation(method):
    np.testing.assert_array_equal(np.sort(method([[0, 0], [1, 0], [0, 1]]), axis=1), [[0, 1, 2]])


@pytest.mark.parametrize("method", TRIANGULATIONS)
def test_triangulates_an_l_shape_without_cutting_the_reflex_corner(method):
    L = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], dtype=float)
    assert_triangulates(L, method(L))


@pytest.mark.parametrize("method", TRIANGULATIONS)
def test_triangulates_a_star(method):
    polygon = star_polygon(40)
    assert_triangulates(polygon, method(polygon))


@pytest.mark.parametrize("method", TRIANGULATIONS)
def test_triangulates_random_simple_polygons(method):
    rng = np.random.default_rng(0)
    for n in (5, 17, 80):
        polygon = radial_polygon(n, rng)
        assert_triangulates(polygon, method(polygon))


@pytest.mark.parametrize("method", TRIANGULATIONS)
def test_triangulates_a_comb(method):
    polygon = comb_polygon(8)
    assert polygon_area(polygon) > 0
    assert_triangulates(polygon, method(polygon))


@pytest.mark.parametrize("method", TRIANGULATIONS)
def test_triangulates_a_spiral(method):
    polygon = spiral_polygon()
    assert_triangulates(polygon, method(polygon))


@pytest.mark.parametrize("method", TRIANGULATIONS)
def test_clockwise_input_indexes_the_original_vertices_and_gives_ccw_triangles(method):
    polygon = radial_polygon(30, np.random.default_rng(0))[::-1]
    assert polygon_area(polygon) < 0
    triangles = method(polygon)
    assert_triangulates(polygon, triangles)


@pytest.mark.parametrize("method", TRIANGULATIONS)
def test_collinear_runs_give_no_zero_area_triangle(method):
    polygon = rectangle_with_collinear_runs(5)
    triangles = method(polygon)
    assert_triangulates(polygon, triangles)
    # Every vertex, the collinear ones too, is a corner of some triangle.
    assert set(triangles.ravel().tolist()) == set(range(len(polygon)))


@pytest.mark.parametrize("method", TRIANGULATIONS)
def test_collinear_vertex_next_to_a_reflex_corner(method):
    # Vertex 4 lies on the segment from the reflex corner 3 to vertex 5.
    polygon = np.array([[0, 0], [4, 0], [4, 2], [2, 2], [2, 3], [2, 4], [0, 4]], dtype=float)
    assert_triangulates(polygon, method(polygon))


@pytest.mark.parametrize("method", TRIANGULATIONS)
def test_a_vertex_on_the_diagonal_blocks_the_ear(method):
    # Vertex 3 lies on the segment from vertex 2 to vertex 0, so the ear at 1
    # would leave the three collinear vertices 2, 3, 0 behind.
    polygon = np.array([[0, 0], [2, 0], [0, 2], [0, 1]], dtype=float)
    triangles = method(polygon)
    assert_triangulates(polygon, triangles)
    assert 3 in triangles


@pytest.mark.parametrize("method", TRIANGULATIONS)
def test_clockwise_triangle_comes_back_counter_clockwise(method):
    polygon = np.array([[0, 0], [0, 1], [1, 0]], dtype=float)
    assert_triangulates(polygon, method(polygon))


def subdivided(polygon: np.ndarray, k: int) -> np.ndarray:
    """Every edge cut into k equal pieces: k − 1 collinear vertices on each."""
    following = np.roll(polygon, -1, axis=0)
    s = np.arange(k) / k
    return (polygon[:, None] + s[None, :, None] * (following - polygon)[:, None]).reshape(-1, 2)


@pytest.mark.parametrize("method", TRIANGULATIONS)
@pytest.mark.parametrize("k", [2, 3])
@pytest.mark.parametrize("shape", ["comb", "spiral", "star"])
def test_concave_polygons_with_collinear_runs(method, k, shape):
    base = {
        "comb": comb_polygon(4),
        "spiral": spiral_polygon(2.0, 40),
        "star": star_polygon(16),
    }[shape]
    polygon = np.roll(subdivided(base, k), 5, axis=0)
    assert_triangulates(polygon, method(polygon), samples=1000)


@pytest.mark.parametrize("method", TRIANGULATIONS)
def test_triangulation_matches_mapbox_earcut_in_count_and_area(method):
    polygon = radial_polygon(150, np.random.default_rng(0))
    ours = method(polygon)
    theirs = earcut_reference(polygon)
    assert len(ours) == len(theirs)
    assert triangle_areas(polygon, ours).sum() == pytest.approx(
        abs(triangle_areas(polygon, theirs)).sum(), rel=1e-12
    )


def test_large_star_and_random_polygons_match_mapbox_earcut():
    rng = np.random.default_rng(0)
    for polygon in (star_polygon(4000), radial_polygon(4000, rng)):
        ours = triangulate(polygon)
        theirs = earcut_reference(polygon)
        assert ours.shape == (len(theirs), 3)
        areas = triangle_areas(polygon, ours)
        assert np.all(areas > 0)
        assert areas.sum() == pytest.approx(abs(triangle_areas(polygon, theirs)).sum(), rel=1e-12)


@settings(deadline=None, max_examples=40)
@given(st.integers(3, 60), st.integers(0, 2**32 - 1), st.booleans())
def test_triangulate_property_on_random_polygons(n, seed, clockwise):
    polygon = radial_polygon(n, np.random.default_rng(seed))
    if clockwise:
        polygon = polygon[::-1]
    for method in TRIANGULATIONS:
        assert_triangulates(polygon, method(polygon), samples=300)


@pytest.mark.parametrize("method", TRIANGULATIONS)
def test_input_is_not_modified(method):
    polygon = star_polygon(10)
    before = polygon.copy()
    method(polygon)
    np.testing.assert_array_equal(polygon, before)


# ---------------------------------------------------------------------------
# Triangulation errors
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("method", TRIANGULATIONS)
@pytest.mark.parametrize(
    ("polygon", "message"),
    [
        ([[0, 0], [1, 0]], r"polygon must have at least 3 vertices; got 2"),
        ([0, 0, 1, 0, 0, 1], r"polygon must have shape \(N, 2\); got \(6,\)"),
        ([[0, 0], [1, np.nan], [0, 1]], r"polygon must be finite; got nan at index \(1, 1\)"),
        ([[0, 0], [1, 1], [2, 2], [3, 3]], r"polygon must have non-zero area; got 0"),
        (
            [[0, 0], [1, 0], [1, 0], [0, 1]],
            r"polygon must not repeat a vertex consecutively .*got vertex 2 equal to vertex 1",
        ),
        (
            [[0, 0], [1, 0], [0, 1], [0, 0]],
            r"polygon must not repeat a vertex .*got vertex 0 equal to vertex 3",
        ),
    ],
)
def test_triangulation_rejects_bad_polygons(method, polygon, message):
    with pytest.raises(ValueError, match=message):
        method(polygon)


@pytest.mark.parametrize("method", TRIANGULATIONS)
def test_triangulation_rejects_a_self_intersecting_polygon(method):
    # A pentagram: the regular pentagon's vertices visited two apart.
    pentagon = star_polygon(5, 1.0, 1.0)
    pentagram = pentagon[[0, 2, 4, 1, 3]]
    with pytest.raises(ValueError, match=r"polygon is not simple"):
        method(pentagram)


@pytest.mark.parametrize("method", TRIANGULATIONS)
def test_triangulation_rejects_a_figure_eight(method):
    # Two loops of different size crossing at (2/3, 1/3): the signed area is their difference.
    figure_eight = [[0, 0], [2, 1], [2, -1], [0, 1]]
    with pytest.raises(ValueError, match=r"polygon is not simple"):
        method(figure_eight)


@pytest.mark.parametrize("method", [triangulate, triangulate_naive])
def test_triangulate_leaves_the_callers_polygon_unchanged(method):
    polygon = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]]
    before = [list(p) for p in polygon]
    array = np.array(polygon)
    method(polygon)
    method(array)
    assert polygon == before
    np.testing.assert_array_equal(array, before)


def test_triangulate_ear_test_sees_a_reflex_vertex_on_the_diagonal():
    # Vertex 3 lies on the diagonal (5, 1) of the candidate ear at 0: that ear
    # must not be cut, so no triangle has the corners 5, 0, 1.
    L = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], dtype=float)
    triangles = triangulate(L)
    assert_triangulates(L, triangles)
    assert not any(sorted(t) == [0, 1, 5] for t in triangles.tolist())
