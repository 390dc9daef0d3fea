"""Tests of graphics.rasterization: lines, circles, clipping, polygons, triangles."""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from skimage.draw import circle_perimeter, line, polygon
from skimage.measure import points_in_poly

from graphics import meshes
from graphics.polygons import ccw
from graphics.rasterization import (
    circle_midpoint,
    clip_line,
    edge_table,
    fill_polygon,
    fill_polygon_loop,
    fill_triangle,
    fill_triangles,
    fill_triangles_rows,
    line_dda,
    line_midpoint,
    line_midpoint_clipped,
    line_midpoint_loop,
)
from tests.graphics.helpers import coverage, inside_strictly, pixel_centres

GRID = range(-4, 5)  # 9 x 9 endpoints: every octant, every slope class
ALL_LINES = list(itertools.product(GRID, GRID, GRID, GRID))


def reference_line(x0, y0, x1, y1, tie_to_smaller):
    """Ideal-line reference: at each major coordinate the nearest minor integer."""
    dx, dy = x1 - x0, y1 - y0
    n = max(abs(dx), abs(dy))
    pixels = []
    for i in range(n + 1):
        t = Fraction(i, n) if n else Fraction(0)
        x, y = x0 + t * dx, y0 + t * dy
        major_is_x = abs(dx) >= abs(dy)
        v = y if major_is_x else x
        lo = math.floor(v)
        if v - lo < Fraction(1, 2):
            m = lo
        elif v - lo > Fraction(1, 2):
            m = lo + 1
        else:
            m = lo if tie_to_smaller else lo + 1
        pixels.append((int(x), m) if major_is_x else (m, int(y)))
    return np.array(pixels, dtype=np.int64)


def has_tie(x0, y0, x1, y1):
    dx, dy = x1 - x0, y1 - y0
    n = max(abs(dx), abs(dy))
    dv = dy if abs(dx) >= abs(dy) else dx
    return n > 0 and any((2 * dv * i - n) % (2 * n) == 0 for i in range(n + 1))


# --------------------------------------------------------------------------
# Lines
# --------------------------------------------------------------------------


def test_line_midpoint_matches_the_nearest_pixel_reference_on_a_grid():
    for x0, y0, x1, y1 in ALL_LINES:
        expected = reference_line(x0, y0, x1, y1, tie_to_smaller=True)
        np.testing.assert_array_equal(line_midpoint(x0, y0, x1, y1), expected)


def test_line_midpoint_closed_form_equals_the_sequential_loop():
    for x0, y0, x1, y1 in ALL_LINES:
        np.testing.assert_array_equal(
            line_midpoint(x0, y0, x1, y1), line_midpoint_loop(x0, y0, x1, y1)
        )


def test_line_midpoint_loop_matches_the_reference():
    for x0, y0, x1, y1 in ALL_LINES:
        expected = reference_line(x0, y0, x1, y1, tie_to_smaller=True)
        np.testing.assert_array_equal(line_midpoint_loop(x0, y0, x1, y1), expected)


def test_line_midpoint_swapped_endpoints_give_the_same_pixels_reversed():
    for x0, y0, x1, y1 in ALL_LINES:
        np.testing.assert_array_equal(
            line_midpoint(x1, y1, x0, y0), line_midpoint(x0, y0, x1, y1)[::-1]
        )


def test_line_midpoint_tie_takes_the_smaller_minor_coordinate():
    # The ideal line passes through the midpoint at the middle step.
    assert line_midpoint(0, 0, 2, 1)[1].tolist() == [1, 0]
    assert line_midpoint(2, 1, 0, 0)[1].tolist() == [1, 0]
    assert line_midpoint(0, 1, 2, 0)[1].tolist() == [1, 0]
    assert line_midpoint(0, 0, 1, 2)[1].tolist() == [0, 1]
    assert line_midpoint(1, 2, 0, 0)[1].tolist() == [0, 1]


def test_line_midpoint_agrees_with_skimage_where_there_is_no_tie():
    rng = np.random.default_rng(0)
    checked = 0
    for x0, y0, x1, y1 in rng.integers(-40, 40, size=(400, 4)).tolist():
        if has_tie(x0, y0, x1, y1):
            continue
        rr, cc = line(y0, x0, y1, x1)
        ours = line_midpoint(x0, y0, x1, y1)
        # Sets of (x, y) pixels: sorting the columns apart would let a line
        # equal its mirror image.
        assert {tuple(p) for p in ours.tolist()} == set(zip(cc.tolist(), rr.tolist(), strict=True))
        assert len(ours) == len(rr)
        checked += 1
    assert checked > 100


def test_skimage_cross_check_tells_a_line_from_its_mirror_image():
    # (0, 0)-(3, 1) and its mirror (0, 1)-(3, 0) have the same sorted x and y
    # columns but not the same pixels: the comparison above must see that.
    ours = {tuple(p) for p in line_midpoint(0, 0, 3, 1).tolist()}
    rr, cc = line(1, 0, 0, 3)
    mirror = set(zip(cc.tolist(), rr.tolist(), strict=True))
    assert ours != mirror
    np.testing.assert_array_equal(
        np.sort(line_midpoint(0, 0, 3, 1), axis=0), np.sort(np.c_[cc, rr], axis=0)
    )


def test_line_midpoint_long_line_beyond_int32_numerators():
    # 2 * dy * (n + 1) exceeds 2**31 here, so the int64 path is taken.
    args = (3, -7, 70_003, 30_001)
    np.testing.assert_array_equal(line_midpoint(*args), line_midpoint_loop(*args))


@settings(deadline=None, max_examples=50)
@given(st.lists(st.integers(-300, 300), min_size=4, max_size=4))
def test_line_midpoint_is_8_connected_and_within_half_a_pixel(ends):
    x0, y0, x1, y1 = ends
    pixels = line_midpoint(x0, y0, x1, y1)
    assert len(pixels) == max(abs(x1 - x0), abs(y1 - y0)) + 1
    steps = np.abs(np.diff(pixels, axis=0))
    assert np.all(steps.max(axis=1) == 1) if len(pixels) > 1 else True
    dx, dy = x1 - x0, y1 - y0
    if abs(dx) >= abs(dy) and dx != 0:
        ideal = y0 + dy * (pixels[:, 0] - x0) / dx
        assert np.all(np.abs(pixels[:, 1] - ideal) <= 0.5 + 1e-12)
    elif dy != 0:
        ideal = x0 + dx * (pixels[:, 1] - y0) / dy
        assert np.all(np.abs(pixels[:, 0] - ideal) <= 0.5 + 1e-12)


def test_line_midpoint_returns_int64_rows():
    pixels = line_midpoint(0, 0, 3, 1)
    assert pixels.dtype == np.int64 and pixels.shape == (4, 2)


def test_line_midpoint_single_point():
    np.testing.assert_array_equal(line_midpoint(2, 3, 2, 3), [[2, 3]])


def test_line_midpoint_accepts_whole_floats():
    np.testing.assert_array_equal(line_midpoint(0.0, 0, 3, 1), line_midpoint(0, 0, 3, 1))


def test_line_midpoint_rejects_a_fractional_endpoint():
    with pytest.raises(ValueError, match="x0 must be an integer; got 0.5"):
        line_midpoint(0.5, 0, 3, 1)


def test_line_midpoint_rejects_a_bool_endpoint():
    with pytest.raises(ValueError, match="y1 must be an integer; got True"):
        line_midpoint(0, 0, 3, True)


def test_line_dda_matches_the_reference_with_ties_rounded_up():
    for x0, y0, x1, y1 in ALL_LINES:
        expected = reference_line(x0, y0, x1, y1, tie_to_smaller=False)
        np.testing.assert_array_equal(line_dda(x0, y0, x1, y1), expected)


def test_line_dda_differs_from_line_midpoint_only_at_ties():
    for x0, y0, x1, y1 in ALL_LINES:
        same = np.array_equal(line_dda(x0, y0, x1, y1), line_midpoint(x0, y0, x1, y1))
        assert same != has_tie(x0, y0, x1, y1)


def test_line_dda_rejects_a_fractional_endpoint():
    with pytest.raises(ValueError, match="y0 must be an integer; got 1.5"):
        line_dda(0, 1.5, 3, 1)


# --------------------------------------------------------------------------
# Circles
# --------------------------------------------------------------------------


def nearest_int_sqrt(m: int) -> int:
    k = math.isqrt(m)
    # sqrt(m) is never k + 1/2 for integer m, so no tie.
    return k + 1 if m > k * k + k else k


def reference_circle(r: int) -> set[tuple[int, int]]:
    """Per octant, the integer nearest the circle along the minor axis."""
    pixels = set()
    for x in range(-r, r + 1):
        y = nearest_int_sqrt(r * r - x * x)
        if abs(x) <= y:
            for sy in (1, -1):
                pixels.add((x, sy * y))
                pixels.add((sy * y, x))
    return pixels


@pytest.mark.parametrize("r", [1, 2, 3, 5, 8, 13, 50, 101])
def test_circle_midpoint_matches_the_minor_axis_reference(r):
    got = {tuple(p) for p in circle_midpoint(0, 0, r).tolist()}
    assert got == reference_circle(r)


def test_circle_midpoint_matches_skimage_bresenham_as_a_set():
    for r in range(0, 40):
        rr, cc = circle_perimeter(5, 7, r, method="bresenham")
        expected = {(int(c), int(q)) for q, c in zip(rr, cc, strict=True)}
        assert {tuple(p) for p in circle_midpoint(7, 5, r).tolist()} == expected


@pytest.mark.parametrize("r", [1, 2, 4, 7, 30, 77])
def test_circle_midpoint_pixels_are_unique(r):
    pixels = circle_midpoint(3, -2, r)
    assert len(np.unique(pixels, axis=0)) == len(pixels)


@pytest.mark.parametrize("r", [1, 2, 4, 7, 30, 77])
def test_circle_midpoint_is_a_closed_8_connected_ring(r):
    pixels = circle_midpoint(0, 0, r)
    steps = np.abs(pixels - np.roll(pixels, 1, axis=0))
    assert np.all(steps.max(axis=1) == 1)


@pytest.mark.parametrize("r", [1, 2, 4, 7, 30, 77])
def test_circle_midpoint_is_within_half_a_pixel_radially(r):
    pixels = circle_midpoint(0, 0, r)
    assert np.all(np.abs(np.hypot(pixels[:, 0], pixels[:, 1]) - r) <= 0.5)


def test_circle_midpoint_has_eight_way_symmetry():
    pixels = {tuple(p) for p in circle_midpoint(0, 0, 23).tolist()}
    for sx, sy, swap in itertools.product((1, -1), (1, -1), (False, True)):
        image = {((sy * y, sx * x) if swap else (sx * x, sy * y)) for x, y in pixels}
        assert image == pixels


def test_circle_midpoint_starts_at_the_bottom_of_the_window():
    np.testing.assert_array_equal(circle_midpoint(4, 5, 3)[0], [4, 8])


def test_circle_midpoint_radius_zero_is_the_centre():
    np.testing.assert_array_equal(circle_midpoint(4, 5, 0), [[4, 5]])


def test_circle_midpoint_rejects_a_negative_radius():
    with pytest.raises(ValueError, match=r"r must be an integer in \[0, inf\); got -1"):
        circle_midpoint(0, 0, -1)


# --------------------------------------------------------------------------
# Clipping
# --------------------------------------------------------------------------


def test_clip_line_keeps_a_segment_inside():
    np.testing.assert_allclose(clip_line(1, 2, 3, 4, 0, 0, 5, 5), [1, 2, 3, 4])


def test_clip_line_clips_both_ends_in_the_original_direction():
    # y = x / 2 from (-4, -2) to (8, 4) meets x = 0 and x = 4 at y = 0 and 2.
    np.testing.assert_allclose(clip_line(8, 4, -4, -2, 0, 0, 4, 4), [4, 2, 0, 0])


def test_clip_line_returns_none_when_the_line_misses():
    assert clip_line(-3, 0, 0, 3, 0, 0, 1, 1) is None


def test_clip_line_returns_none_for_a_parallel_line_outside():
    assert clip_line(0, 5, 3, 5, 0, 0, 4, 4) is None


def test_clip_line_keeps_a_touching_corner():
    np.testing.assert_allclose(clip_line(-1, 1, 1, -1, 0, 0, 4, 4), [0, 0, 0, 0])


@settings(deadline=None, max_examples=50)
@given(st.lists(st.floats(-10, 10), min_size=4, max_size=4))
def test_clip_line_keeps_exactly_the_part_inside(ends):
    x0, y0, x1, y1 = ends
    window = (-3.0, -2.0, 4.0, 5.0)
    result = clip_line(x0, y0, x1, y1, *window)
    t = np.linspace(0, 1, 2001)
    px, py = x0 + t * (x1 - x0), y0 + t * (y1 - y0)
    inside = (px >= window[0]) & (px <= window[2]) & (py >= window[1]) & (py <= window[3])
    if result is None:
        assert not inside[1:-1].any() or np.count_nonzero(inside) <= 2
        return
    lengths = np.hypot(x1 - x0, y1 - y0)
    seg = result.reshape(2, 2)
    assert np.all(seg[:, 0] >= window[0] - 1e-9) and np.all(seg[:, 0] <= window[2] + 1e-9)
    assert np.all(seg[:, 1] >= window[1] - 1e-9) and np.all(seg[:, 1] <= window[3] + 1e-9)
    # Every sampled point inside lies between the clipped ends.
    if lengths > 1e-6:
        d = np.array([x1 - x0, y1 - y0]) / lengths**2
        t_ends = (seg - [x0, y0]) @ d
        assert np.all(t[inside] >= t_ends[0] - 1e-9) and np.all(t[inside] <= t_ends[1] + 1e-9)


def test_clip_line_rejects_an_empty_window():
    with pytest.raises(ValueError, match=r"xmax must be a number in \[2, inf\); got 1.0"):
        clip_line(0, 0, 1, 1, 2, 0, 1, 1)


def test_clip_line_rejects_nan():
    with pytest.raises(ValueError, match="x1 must be finite"):
        clip_line(0, 0, float("nan"), 1, 0, 0, 1, 1)


def inside_window(pixels, xmin, ymin, xmax, ymax):
    x, y = pixels[:, 0], pixels[:, 1]
    return pixels[(x >= xmin) & (x <= xmax) & (y >= ymin) & (y <= ymax)]


def test_line_midpoint_clipped_equals_the_unclipped_pixels_in_the_window():
    rng = np.random.default_rng(0)
    for _ in range(500):
        x0, y0, x1, y1 = rng.integers(-60, 60, 4).tolist()
        xmin, ymin = rng.uniform(-30, 10, 2)
        xmax, ymax = xmin + rng.uniform(0, 40), ymin + rng.uniform(0, 40)
        expected = inside_window(line_midpoint(x0, y0, x1, y1), xmin, ymin, xmax, ymax)
        got = line_midpoint_clipped(x0, y0, x1, y1, xmin, ymin, xmax, ymax)
        np.testing.assert_array_equal(got, expected)


def test_redrawing_from_rounded_clip_points_can_change_the_pixels():
    # The lecture's warning: a line between rounded clip points has another
    # slope. y = 3x/10 at x = 5 is the tie 1.5 (-> 1), while the redrawn
    # line from (2, 1) to (10, 3) has y = 1.5 at x = 4 and 1.75 at x = 5 (-> 2).
    window = (2, 0, 10, 10)
    x0, y0, x1, y1 = np.rint(clip_line(0, 0, 10, 3, *window)).astype(int).tolist()
    naive = line_midpoint(x0, y0, x1, y1)
    right = line_midpoint_clipped(0, 0, 10, 3, *window)
    np.testing.assert_array_equal(right, inside_window(line_midpoint(0, 0, 10, 3), *window))
    assert not np.array_equal(naive, right)
    assert [5, 1] in right.tolist() and [5, 2] in naive.tolist()


def test_naive_redrawing_differs_on_many_random_lines():
    rng = np.random.default_rng(0)
    differ = 0
    for _ in range(200):
        x0, y0, x1, y1 = rng.integers(-60, 60, 4).tolist()
        seg = clip_line(x0, y0, x1, y1, 0, 0, 20, 20)
        if seg is None:
            continue
        naive = inside_window(line_midpoint(*np.rint(seg).astype(int).tolist()), 0, 0, 20, 20)
        differ += not np.array_equal(naive, line_midpoint_clipped(x0, y0, x1, y1, 0, 0, 20, 20))
    assert differ > 0


def test_line_midpoint_clipped_is_empty_when_the_line_misses():
    assert line_midpoint_clipped(0, 0, 10, 0, 0, 5, 10, 10).shape == (0, 2)


# --------------------------------------------------------------------------
# Polygons
# --------------------------------------------------------------------------


def shifted_point_reference(vertices, width, height):
    """Even-odd test at (x + eps, y + delta), 0 < delta << eps << 1.

    Equivalent to the top-left rule for polygons with small integer or
    half-integer vertices: a centre on a left or top edge moves inside, one on
    a right or bottom edge moves outside.
    """
    ys, xs = np.mgrid[0:height, 0:width]
    points = np.c_[xs.ravel() + 1e-5, ys.ravel() + 1e-9]
    return points_in_poly(points, np.asarray(vertices, dtype=float)).reshape(height, width)


def on_edge_mask(vertices, width, height, tol=1e-9):
    """Pixel centres within tol of an edge of the polygon."""
    v = np.asarray(vertices, dtype=float)
    a, b = v, np.roll(v, -1, axis=0)
    ys, xs = np.mgrid[0:height, 0:width]
    p = np.stack([xs, ys], axis=-1)[..., None, :].astype(float)
    ab = b - a
    t = np.clip(((p - a) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-300), 0, 1)
    d = np.linalg.norm(p - (a + t[..., None] * ab), axis=-1)
    return (d <= tol).any(axis=-1)


def skimage_mask(vertices, width, height):
    v = np.asarray(vertices, dtype=float)
    mask = np.zeros((height, width), dtype=bool)
    rr, cc = polygon(v[:, 1], v[:, 0], (height, width))
    mask[rr, cc] = True
    return mask


def test_fill_polygon_square_keeps_top_and_left_edges():
    # Centres on x = 1 (left) and y = 1 (top) are in; x = 4, y = 3 are out.
    mask = fill_polygon([[1, 1], [4, 1], [4, 3], [1, 3]], 6, 5)
    expected = np.zeros((5, 6), dtype=bool)
    expected[1:3, 1:4] = True
    np.testing.assert_array_equal(mask, expected)


def test_fill_polygon_agrees_with_skimage_off_the_edges_on_random_polygons():
    rng = np.random.default_rng(0)
    for _ in range(40):
        n = rng.integers(3, 12)
        vertices = rng.uniform(-5, 45, size=(n, 2))
        ours, theirs = fill_polygon(vertices, 40, 30), skimage_mask(vertices, 40, 30)
        off_edge = ~on_edge_mask(vertices, 40, 30)
        np.testing.assert_array_equal(ours[off_edge], theirs[off_edge])


def test_fill_polygon_differs_from_skimage_only_on_edges_for_integer_vertices():
    rng = np.random.default_rng(0)
    for _ in range(40):
        vertices = rng.integers(0, 20, size=(rng.integers(3, 9), 2))
        ours, theirs = fill_polygon(vertices, 20, 20), skimage_mask(vertices, 20, 20)
        off_edge = ~on_edge_mask(vertices, 20, 20)
        np.testing.assert_array_equal(ours[off_edge], theirs[off_edge])


def test_fill_polygon_edge_rule_matches_the_shifted_point_reference():
    rng = np.random.default_rng(0)
    for _ in range(60):
        vertices = rng.integers(0, 16, size=(rng.integers(3, 10), 2)) / 2
        np.testing.assert_array_equal(
            fill_polygon(vertices, 9, 9), shifted_point_reference(vertices, 9, 9)
        )


def test_fill_polygon_loop_version_equals_the_vectorized_one():
    rng = np.random.default_rng(0)
    for k in range(40):
        n = rng.integers(3, 12)
        vertices = rng.integers(-3, 25, size=(n, 2)) if k % 2 else rng.uniform(-5, 30, (n, 2))
        np.testing.assert_array_equal(
            fill_polygon_loop(vertices, 24, 20), fill_polygon(vertices, 24, 20)
        )


def test_fill_polygon_loop_matches_the_pixel_centre_reference_on_concave_polygons():
    # The loop checked on its own, not only against the vectorized fill.
    vertices = [[1, 1], [3, 1], [3, 3], [5, 3], [5, 1], [8, 1], [8, 6], [4, 4], [1, 6]]
    np.testing.assert_array_equal(
        fill_polygon_loop(vertices, 10, 8), shifted_point_reference(vertices, 10, 8)
    )


def test_edge_table_drops_horizontal_edges_and_stores_edges_from_their_lower_end():
    table = edge_table([[0, 4], [4, 4], [2, 0]])  # the edge (0, 4)-(4, 4) is horizontal
    np.testing.assert_array_equal(table.y_low, [0.0, 0.0])
    np.testing.assert_array_equal(table.x_low, [2.0, 2.0])
    np.testing.assert_array_equal(table.y_high, [4.0, 4.0])
    np.testing.assert_array_equal(np.sort(table.crossings(2.0)), [1.0, 3.0])


def test_edge_table_crossings_of_one_edge_per_scan_line():
    table = edge_table([[0, 0], [4, 0], [0, 4]])
    np.testing.assert_array_equal(table.crossings(np.array([1.0, 3.0]), np.array([0, 1])), [3, 0])


def test_edge_table_rejects_too_few_vertices():
    with pytest.raises(ValueError, match="vertices must have at least 3 rows; got 2"):
        edge_table([[0, 0], [1, 1]])


def test_fill_polygon_handles_horizontal_edges_and_shared_vertices():
    # A concave staircase: horizontal edges, vertices on scan lines, local
    # maxima and minima at integer y.
    vertices = [[1, 1], [3, 1], [3, 3], [5, 3], [5, 1], [8, 1], [8, 6], [4, 4], [1, 6]]
    np.testing.assert_array_equal(
        fill_polygon(vertices, 10, 8), shifted_point_reference(vertices, 10, 8)
    )


def test_fill_polygon_self_touching_polygon():
    # Two squares touching at the vertex (4, 4), drawn as one polygon.
    vertices = [[1, 1], [4, 1], [4, 4], [7, 4], [7, 7], [4, 7], [4, 4], [1, 4]]
    mask = fill_polygon(vertices, 8, 8)
    expected = np.zeros((8, 8), dtype=bool)
    expected[1:4, 1:4] = True
    expected[4:7, 4:7] = True
    np.testing.assert_array_equal(mask, expected)


def test_fill_polygon_self_intersecting_uses_odd_parity():
    # A pentagram: the centre pentagon is crossed twice, so it is outside.
    t = np.pi / 2 + np.arange(5) * 4 * np.pi / 5
    star = np.c_[20 + 18 * np.cos(t), 20 - 18 * np.sin(t)]
    mask = fill_polygon(star, 40, 40)
    assert not mask[20, 20] and mask[4, 20]


def test_fill_polygon_sliver_paints_only_the_centres_it_contains():
    sliver = [[0.2, 0.5], [9.6, 0.6], [9.6, 0.7]]
    assert not fill_polygon(sliver, 10, 3).any()


def test_fill_polygon_clips_to_the_image():
    rng = np.random.default_rng(0)
    vertices = rng.integers(-10, 50, size=(9, 2)) / 2
    big = fill_polygon(vertices + 20, 60, 60)
    np.testing.assert_array_equal(fill_polygon(vertices, 20, 15), big[20:35, 20:40])


def convex_polygon(rng, n, center, radius):
    """Vertices on a circle at jittered angles: convex, centre inside."""
    angles = 2 * np.pi * (np.arange(n) + rng.uniform(0, 0.6, n)) / n
    return center + radius * np.c_[np.cos(angles), np.sin(angles)]


def test_fill_polygon_pieces_sharing_an_edge_partition_the_whole():
    rng = np.random.default_rng(0)
    cases = [
        convex_polygon(rng, rng.integers(4, 10), rng.uniform(12, 18, 2), 11) for _ in range(30)
    ]
    cases.append(np.array([[2.0, 3], [25, 3], [25, 20], [2, 20]]))  # integer corners
    for whole in cases:
        k = len(whole) // 2
        first, second = whole[: k + 1], np.r_[whole[k:], whole[:1]]
        a, b = fill_polygon(first, 32, 32), fill_polygon(second, 32, 32)
        assert not (a & b).any()
        np.testing.assert_array_equal(a | b, fill_polygon(whole, 32, 32))


def test_fill_polygon_is_independent_of_vertex_order():
    rng = np.random.default_rng(0)
    vertices = rng.uniform(0, 20, size=(7, 2))
    np.testing.assert_array_equal(
        fill_polygon(vertices, 20, 20), fill_polygon(np.roll(vertices[::-1], 3, 0), 20, 20)
    )


def test_fill_polygon_rejects_too_few_vertices():
    with pytest.raises(ValueError, match="vertices must have at least 3 rows; got 2"):
        fill_polygon([[0, 0], [1, 1]], 4, 4)


def test_fill_polygon_rejects_a_wrong_shape():
    with pytest.raises(ValueError, match=r"vertices must have shape \(N, 2\); got \(3, 3\)"):
        fill_polygon(np.zeros((3, 3)), 4, 4)


def test_fill_polygon_rejects_a_zero_width():
    with pytest.raises(ValueError, match=r"width must be an integer in \[1, inf\); got 0"):
        fill_polygon([[0, 0], [1, 0], [0, 1]], 0, 4)


# --------------------------------------------------------------------------
# Triangles
# --------------------------------------------------------------------------


def test_fill_triangle_covers_the_same_pixels_as_fill_polygon():
    rng = np.random.default_rng(0)
    for _ in range(30):
        a, b, c = rng.uniform(-5, 35, size=(3, 2))
        pixels, _ = fill_triangle(a, b, c, 30, 30)
        mask = np.zeros((30, 30), dtype=bool)
        mask[pixels[:, 1], pixels[:, 0]] = True
        np.testing.assert_array_equal(mask, fill_polygon([a, b, c], 30, 30))
        assert len(pixels) == mask.sum()


def test_fill_triangle_weights_reproduce_the_pixel_centres():
    rng = np.random.default_rng(0)
    a, b, c = rng.uniform(0, 30, size=(3, 2))
    pixels, weights = fill_triangle(a, b, c, 30, 30)
    np.testing.assert_allclose(weights @ np.stack([a, b, c]), pixels, atol=1e-9)
    np.testing.assert_allclose(weights.sum(axis=1), 1.0, atol=1e-12)
    assert np.all(weights >= -1e-12) and np.all(weights <= 1 + 1e-12)


def test_fill_triangle_weights_follow_the_vertex_order():
    rng = np.random.default_rng(0)
    a, b, c = rng.uniform(0, 30, size=(3, 2))
    pixels, weights = fill_triangle(a, b, c, 30, 30)
    pixels2, weights2 = fill_triangle(c, a, b, 30, 30)
    np.testing.assert_array_equal(pixels, pixels2)
    np.testing.assert_allclose(weights2, weights[:, [2, 0, 1]], atol=1e-12)


def test_fill_triangle_mesh_covers_each_pixel_exactly_once():
    # A 4 x 3 grid of cells over [0, 16] x [0, 12], each cut into two
    # triangles, with many pixel centres on the shared edges and vertices.
    count = np.zeros((12, 16), dtype=int)
    for i, j in itertools.product(range(4), range(3)):
        p = np.array([[0, 0], [4, 0], [4, 4], [0, 4]]) + [4 * i, 4 * j]
        for tri in (
            ((p[0], p[1], p[2]), (p[0], p[2], p[3]))
            if (i + j) % 2
            else (
                (p[0], p[1], p[3]),
                (p[1], p[2], p[3]),
            )
        ):
            pixels, _ = fill_triangle(*tri, 16, 12)
            np.add.at(count, (pixels[:, 1], pixels[:, 0]), 1)
    np.testing.assert_array_equal(count, 1)


def test_fill_triangle_random_fan_covers_each_pixel_at_most_once():
    rng = np.random.default_rng(0)
    center = rng.uniform(10, 20, 2)
    rim = convex_polygon(rng, 9, center, 9)
    count = np.zeros((30, 30), dtype=int)
    for k in range(len(rim)):
        pixels, _ = fill_triangle(center, rim[k], rim[(k + 1) % len(rim)], 30, 30)
        np.add.at(count, (pixels[:, 1], pixels[:, 0]), 1)
    np.testing.assert_array_equal(count > 0, fill_polygon(rim, 30, 30))
    assert count.max() == 1


def test_fill_triangle_rejects_zero_area():
    with pytest.raises(
        ValueError,
        match=r"a, b, c must be the corners of a triangle of non-zero area; "
        r"got a=\[0.0, 0.0\], b=\[1.0, 1.0\], c=\[2.0, 2.0\]",
    ):
        fill_triangle([0, 0], [1, 1], [2, 2], 4, 4)


def test_fill_triangle_rejects_a_3d_vertex():
    with pytest.raises(ValueError, match=r"b must have shape \(2,\); got \(3,\)"):
        fill_triangle([0, 0], [1, 1, 0], [2, 0], 4, 4)


# --- fill_triangles -----------------------------------------------------------


@settings(deadline=None, max_examples=50)
@given(st.integers(0, 2**32 - 1))
def test_fill_triangles_covers_exactly_the_pixel_centres_inside(seed):
    rng = np.random.default_rng(seed)
    width, height = 40, 30
    corners = rng.uniform([-10, -10], [50, 40], size=(3, 2))
    pixels, triangle, bary = fill_triangles(corners[None], width, height)
    got = coverage(pixels, width, height).ravel()
    inside, undecided = inside_strictly(pixel_centres(width, height), *corners, 1e-9)
    assert np.all(got <= 1)
    np.testing.assert_array_equal(got[~undecided] == 1, inside[~undecided])
    np.testing.assert_array_equal(triangle, 0)
    # the weights reproduce the pixel centre
    np.testing.assert_allclose(bary @ corners, pixels, atol=1e-9)
    assert np.all(bary >= -1e-12)


def test_fill_triangles_draws_both_windings_alike():
    rng = np.random.default_rng(0)
    corners = rng.uniform(0, 32, size=(20, 3, 2))
    a, _, _ = fill_triangles(corners, 32, 32)
    b, _, _ = fill_triangles(corners[:, ::-1], 32, 32)
    np.testing.assert_array_equal(coverage(a, 32, 32), coverage(b, 32, 32))


@pytest.mark.parametrize("jitter", ["float", "integer"])
def test_fill_triangles_shares_edges_so_a_jittered_grid_covers_every_pixel_once(jitter):
    # integer vertices put many edges exactly through pixel centres, where only
    # the top-left rule decides; float ones test edges that pass very close
    rng = np.random.default_rng(0)
    vertices, faces = meshes.plane(1.0, 10)
    window = vertices[:, :2] * 100 + 50.0  # a square from 0 to 100, grid step 10
    interior = np.all((window > 1) & (window < 99), axis=1)
    offsets = rng.uniform(-4, 4, size=(interior.sum(), 2))
    window[interior] += np.round(offsets) if jitter == "integer" else offsets
    pixels, _, _ = fill_triangles(window[faces], 101, 101)
    count = coverage(pixels, 101, 101)
    assert np.all(count[0:100, 0:100] == 1)
    assert count[100].sum() == 0 and count[:, 100].sum() == 0  # bottom and right edges


def test_fill_triangles_tiles_big_triangles_without_seams():
    big = np.array([[[-500.0, -300.0], [900.0, 10.0], [20.0, 700.0]]])
    pixels, _, _ = fill_triangles(big, 200, 150)
    inside, undecided = inside_strictly(pixel_centres(200, 150), *big[0], 1e-9)
    got = coverage(pixels, 200, 150).ravel()
    assert np.all(got <= 1)
    np.testing.assert_array_equal(got[~undecided] == 1, inside[~undecided])


def test_fill_triangles_zero_area_and_offscreen_triangles_cover_nothing():
    triangles = [[[0, 0], [5, 5], [10, 10]], [[-20, -20], [-10, -20], [-10, -10]]]
    pixels, triangle, bary = fill_triangles(triangles, 16, 16)
    assert pixels.shape == (0, 2) and triangle.shape == (0,) and bary.shape == (0, 3)
    assert pixels.dtype == np.int64


def test_fill_triangles_gives_fill_triangles_pixels_and_weights():
    # The vectorized refinement and the scan-line fill agree pixel for pixel,
    # on integer, half-integer and float corners (edges through pixel centres).
    rng = np.random.default_rng(0)
    for k in range(300):
        if k % 3 == 0:
            corners = rng.integers(0, 20, (3, 2)).astype(float)
        elif k % 3 == 1:
            corners = rng.integers(0, 40, (3, 2)) / 2
        else:
            corners = rng.uniform(-2, 22, (3, 2))
        if ccw(*corners) == 0:
            continue
        pixels, weights = fill_triangle(*corners, 20, 20)
        many, triangle, bary = fill_triangles(corners[None], 20, 20)
        order = np.lexsort((many[:, 0], many[:, 1]))  # fill_triangle's row-by-row order
        np.testing.assert_array_equal(many[order], pixels)
        np.testing.assert_allclose(bary[order], weights, atol=1e-12)
        assert np.all(triangle == 0)


def test_fill_triangles_of_many_triangles_is_each_triangle_in_turn():
    # More triangles than the rasterizer takes in one batch (a few thousand):
    # each triangle's fragments are its own, and they come triangle after
    # triangle, the order graphics.render's shading relies on.
    rng = np.random.default_rng(0)
    centres = rng.uniform(-2, 66, size=(9000, 1, 2))
    triangles = centres + rng.uniform(-3, 3, size=(9000, 3, 2))
    pixels, triangle, bary = fill_triangles(triangles, 64, 64)
    assert np.all(np.diff(triangle) >= 0) and len(np.unique(triangle)) > 6000
    for i in (0, 2047, 2048, 4095, 4096, 6000, 8191, 8192, 8999):
        alone, _, weights = fill_triangles(triangles[[i]], 64, 64)
        np.testing.assert_array_equal(pixels[triangle == i], alone)
        np.testing.assert_allclose(bary[triangle == i], weights, atol=1e-12)


def test_fill_triangles_rows_is_fill_triangles_on_component_rows():
    rng = np.random.default_rng(1)
    corners = rng.uniform(-5, 45, size=(30, 3, 2))
    pixels, triangle, bary = fill_triangles(corners, 40, 30)
    pixel, triangle_rows, bary_rows = fill_triangles_rows(
        corners[..., 0].T.copy(), corners[..., 1].T.copy(), 40, 30
    )
    np.testing.assert_array_equal(pixel, pixels[:, 1] * 40 + pixels[:, 0])
    np.testing.assert_array_equal(triangle_rows, triangle)
    np.testing.assert_array_equal(bary_rows.T, bary)


def test_fill_triangles_rows_steps_values_along_the_spans_as_the_weights_mix_them():
    # The values stepped along each span are the corners' values mixed by the
    # pixel's weights, for the same pixels in the same order.
    rng = np.random.default_rng(2)
    corners = rng.uniform(-5, 45, size=(30, 3, 2))
    corners[3, 2] = corners[3, 0]  # a zero-area triangle among them covers nothing
    x, y = corners[..., 0].T.copy(), corners[..., 1].T.copy()
    values = rng.normal(size=(4, 3, 30))
    pixel, triangle, bary = fill_triangles_rows(x, y, 40, 30)
    at_pixels, triangle_too, stepped = fill_triangles_rows(x, y, 40, 30, values=values)
    np.testing.assert_array_equal(at_pixels, pixel)
    np.testing.assert_array_equal(triangle_too, triangle)
    assert stepped.shape == (4, len(pixel)) and not np.any(triangle == 3)
    mixed = np.einsum("jk,cjk->ck", bary, values[:, :, triangle])
    np.testing.assert_allclose(stepped, mixed, atol=1e-12)


def test_fill_triangles_rows_triangles_are_int32_and_fill_triangles_stays_int64():
    # The fragments' triangle index is one of the pipeline's largest arrays:
    # int32 halves it. The public fill_triangles keeps int64 throughout.
    corners = np.random.default_rng(3).uniform(-5, 45, size=(20, 3, 2))
    pixel, triangle, _ = fill_triangles_rows(
        corners[..., 0].T.copy(), corners[..., 1].T.copy(), 40, 30
    )
    assert pixel.dtype == np.int64 and triangle.dtype == np.int32 and len(pixel) > 100
    pixels, triangle_too, _ = fill_triangles(corners, 40, 30)
    assert pixels.dtype == np.int64 and triangle_too.dtype == np.int64
    np.testing.assert_array_equal(triangle_too, triangle)


def test_fill_triangles_rows_values_of_an_affine_function_are_the_function_at_the_pixels():
    # Window depth is affine on the screen: stepped along a span it is exact
    # up to rounding at every pixel centre.
    x = np.array([[0.5], [30.0], [3.0]])
    y = np.array([[1.0], [4.0], [25.5]])
    depth = 0.25 + 0.01 * x - 0.02 * y
    pixel, _, stepped = fill_triangles_rows(x, y, 32, 32, values=depth[None])
    py, px = np.divmod(pixel, 32)
    np.testing.assert_allclose(stepped[0], 0.25 + 0.01 * px - 0.02 * py, atol=1e-14)
    assert len(pixel) > 300


def test_fill_triangles_bad_arguments_raise_naming_the_argument():
    with pytest.raises(
        ValueError, match="triangles must have shape \\(T, 3, 2\\); got \\(2, 3, 3\\)"
    ):
        fill_triangles(np.zeros((2, 3, 3)), 4, 4)
    with pytest.raises(ValueError, match="height must be an integer in \\[1, inf\\); got 0"):
        fill_triangles(np.zeros((1, 3, 2)), 4, 0)
