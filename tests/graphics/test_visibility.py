"""Tests of graphics.visibility: painter's algorithm, BSP trees, z-buffer, scan line."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from skimage.measure import points_in_poly

from graphics.camera import look_at, perspective
from graphics.rasterization import fill_triangle
from graphics.render import clip_near
from graphics.visibility import (
    BackToFront,
    Node,
    bsp_back_to_front,
    bsp_build,
    clip_polygon_near,
    depth_overlaps,
    paint,
    painters_order,
    scanline_render,
    zbuffer,
)

W, H = 48, 40


def to_window(polygon):
    """Orthographic view along -z: window (x, y, depth) = (x, y, -z)."""
    polygon = np.array(polygon, dtype=float)
    polygon[..., 2] *= -1
    return polygon


def layered_scene(rng, n):
    """Random tilted triangles in disjoint depth slabs: no interpenetration.

    Triangle k lies within view-space z in [-(s + 0.8), -s] for a distinct
    slab s, tilted inside it, so their planes still cut through each other's
    extents and BSP has to split.
    """
    slabs = rng.permutation(n).astype(float) + 1
    centers = rng.uniform(-2, [W + 2, H + 2], size=(n, 1, 2))
    xy = centers + rng.uniform(-10, 10, size=(n, 3, 2))
    z = -(slabs[:, None] + rng.uniform(0, 0.8, size=(n, 3)))
    return np.concatenate([xy, z[..., None]], axis=2)


def cyclic_sticks():
    """The lecture's cyclic overlap: three sticks, each over the next one.

    Stick k runs from corner k (near, z = -1) to past corner k + 1 (far,
    z = -3) of a triangle; at corner k + 1 stick k + 1 starts near, so it
    is in front of stick k's far end, and the three form a cycle.
    """
    angles = np.pi / 2 + 2 * np.pi * np.arange(3) / 3
    corners = 32 + 20 * np.c_[np.cos(angles), np.sin(angles)]
    sticks = []
    for k in range(3):
        p, q = corners[k], corners[(k + 1) % 3]
        d = (q - p) / np.linalg.norm(q - p)
        n = np.array([-d[1], d[0]])
        start, end = p - 8 * d, q + 10 * d
        sticks.append([[*(start + 6 * n), -1.0], [*(start - 6 * n), -1.0], [*end, -3.0]])
    return np.array(sticks)


def depth_at_pixels(triangle, size):
    pixels, weights = fill_triangle(triangle[0, :2], triangle[1, :2], triangle[2, :2], *size)
    depth = np.full(size[::-1], np.nan)
    depth[pixels[:, 1], pixels[:, 0]] = weights @ triangle[:, 2]
    return depth


# --------------------------------------------------------------------------
# Painter's algorithm
# --------------------------------------------------------------------------


def test_painters_order_puts_the_farthest_first():
    z = [-2.0, -9.0, -0.5, -4.0]
    triangles = [[[0, 0, zk], [1, 0, zk], [0, 1, zk]] for zk in z]
    np.testing.assert_array_equal(painters_order(triangles), [1, 3, 0, 2])


def test_painters_order_sorts_by_the_farthest_vertex():
    # Mean z would put the first one farther; its farthest vertex is nearer.
    first = [[0, 0, -5], [1, 0, -5], [0, 1, -5]]
    second = [[0, 0, -6], [1, 0, -1], [0, 1, -1]]
    np.testing.assert_array_equal(painters_order([first, second]), [1, 0])


def test_painters_order_keeps_input_order_on_ties():
    t = [[0, 0, -1], [1, 0, -1], [0, 1, -1]]
    np.testing.assert_array_equal(painters_order([t, t, t]), [0, 1, 2])


def test_painters_order_rejects_a_wrong_shape():
    with pytest.raises(ValueError, match=r"triangles must have shape \(N, 3, 3\); got \(2, 3\)"):
        painters_order(np.zeros((2, 3)))


def test_painters_order_works_when_depth_overlaps_is_empty():
    rng = np.random.default_rng(0)
    # Flat triangles at distinct depths never have overlapping z-extents.
    scene = layered_scene(rng, 8)
    scene[..., 2] = scene[..., 2].min(axis=1, keepdims=True)
    assert len(depth_overlaps(scene)) == 0
    colors = rng.uniform(0, 1, (8, 3))
    window = to_window(scene)
    order = painters_order(scene)
    painted = paint([window[i] for i in order], colors[order], W, H)
    np.testing.assert_array_equal(painted, zbuffer(window, colors, W, H)[0])


def test_painters_order_fails_on_the_cyclic_overlap():
    sticks = cyclic_sticks()
    window = to_window(sticks)
    colors = np.eye(3)
    reference = zbuffer(window, colors, 64, 64)[0]
    order = painters_order(sticks)
    painted = paint([window[i] for i in order], colors[order], 64, 64)
    assert not np.array_equal(painted, reference)


def test_no_painting_order_solves_the_cyclic_overlap():
    window = to_window(cyclic_sticks())
    reference = zbuffer(window, np.eye(3), 64, 64)[0]
    for order in itertools.permutations(range(3)):
        painted = paint([window[i] for i in order], np.eye(3)[list(order)], 64, 64)
        assert not np.array_equal(painted, reference)


def test_cyclic_sticks_do_not_interpenetrate():
    # The cycle is a real overlap cycle, not an intersection: on every pixel
    # two sticks share, the same one is nearer.
    window = to_window(cyclic_sticks())
    depths = [depth_at_pixels(t, (64, 64)) for t in window]
    for a, b in itertools.combinations(range(3), 2):
        both = ~np.isnan(depths[a]) & ~np.isnan(depths[b])
        assert both.any()
        sign = np.sign(depths[a][both] - depths[b][both])
        assert np.all(sign == sign[0]) and sign[0] != 0


def test_depth_overlaps_reports_every_pair_of_the_cycle():
    np.testing.assert_array_equal(depth_overlaps(cyclic_sticks()), [[0, 1], [0, 2], [1, 2]])


def test_depth_overlaps_ignores_pairs_apart_in_depth():
    near = [[0, 0, -1], [4, 0, -1], [0, 4, -1]]
    far = [[0, 0, -5], [4, 0, -5], [0, 4, -4]]
    assert depth_overlaps([near, far]).shape == (0, 2)


def test_depth_overlaps_ignores_boxes_overlapping_but_triangles_apart():
    # The second triangle lies beyond the first one's hypotenuse x + y = 4.
    first = [[0, 0, -1], [4, 0, -3], [0, 4, -1]]
    second = [[4, 4, -2], [4, 1, -2], [1, 4, -2]]
    assert depth_overlaps([first, second]).shape == (0, 2)


def test_depth_overlaps_ignores_triangles_sharing_an_edge():
    first = [[0, 0, -1], [4, 0, -3], [0, 4, -1]]
    second = [[4, 0, -3], [4, 4, -2], [0, 4, -1]]
    assert depth_overlaps([first, second]).shape == (0, 2)


def test_depth_overlaps_reports_a_triangle_inside_another():
    big = [[0, 0, -1], [10, 0, -1], [0, 10, -3]]
    small = [[2, 2, -2], [3, 2, -2], [2, 3, -2]]
    np.testing.assert_array_equal(depth_overlaps([big, small]), [[0, 1]])


def test_depth_overlaps_finds_every_pair_with_a_common_interior_point():
    rng = np.random.default_rng(0)
    scene = np.concatenate(
        [rng.uniform(0, 20, (12, 3, 2)), rng.uniform(-5, -1, (12, 3, 1))], axis=2
    )
    reported = {tuple(p) for p in depth_overlaps(scene).tolist()}
    samples = rng.uniform(0, 20, (4000, 2))
    inside = np.array([points_in_poly(samples, t[:, :2]) for t in scene])
    lo, hi = scene[..., 2].min(1), scene[..., 2].max(1)
    for i, j in itertools.combinations(range(12), 2):
        if (inside[i] & inside[j]).any() and lo[i] < hi[j] and lo[j] < hi[i]:
            assert (i, j) in reported
        if (i, j) in reported:
            assert lo[i] < hi[j] and lo[j] < hi[i]


def test_paint_paints_later_polygons_over_earlier_ones():
    square = [[0, 0], [4, 0], [4, 4], [0, 4]]
    image = paint([square, square], [[1, 0, 0], [0, 0, 1]], 4, 4)
    np.testing.assert_array_equal(image[..., 2], 1)


def test_paint_rejects_too_few_colors():
    with pytest.raises(ValueError, match=r"colors must have shape \(2, 3\); got \(1, 3\)"):
        paint([[[0, 0], [1, 0], [0, 1]]] * 2, [[1, 0, 0]], 4, 4)


# --------------------------------------------------------------------------
# BSP trees
# --------------------------------------------------------------------------


def all_nodes(tree):
    stack, nodes = [tree], []
    while stack:
        node = stack.pop()
        if node is not None:
            nodes.append(node)
            stack += [node.front, node.back]
    return nodes


def polygon_area_3d(polygon):
    return np.linalg.norm(np.cross(polygon, np.roll(polygon, -1, axis=0)).sum(axis=0)) / 2


def test_bsp_splits_a_straddling_triangle_into_two_pieces_covering_it():
    splitter = [[0, -5, -5], [0, 5, -5], [0, 0, 5]]  # the plane x = 0
    straddler = np.array([[-3, 0, 0], [2, -1, 1], [1, 2, -1]], dtype=float)
    tree = bsp_build([splitter, straddler])
    pieces = [n.polygon for n in all_nodes(tree) if n.source == 1]
    assert len(pieces) == 2
    assert {len(p) for p in pieces} == {3, 4}
    np.testing.assert_allclose(sum(polygon_area_3d(p) for p in pieces), polygon_area_3d(straddler))
    # Each piece is on one side and in the original plane.
    normal = np.cross(straddler[1] - straddler[0], straddler[2] - straddler[0])
    for piece in pieces:
        np.testing.assert_allclose((piece - straddler[0]) @ normal, 0, atol=1e-12)
        assert np.all(piece[:, 0] >= -1e-12) or np.all(piece[:, 0] <= 1e-12)
    # Random points of the triangle fall in exactly one piece (y-z projection
    # is one-to-one on this plane).
    rng = np.random.default_rng(0)
    w = rng.dirichlet(np.ones(3), 500)
    points = w @ straddler
    hits = sum(points_in_poly(points[:, 1:], p[:, 1:]).astype(int) for p in pieces)
    off_cut = np.abs(points[:, 0]) > 1e-9
    np.testing.assert_array_equal(hits[off_cut], 1)


def test_bsp_splits_a_straddling_segment_into_two_halves():
    tree = bsp_build([[[0, -1], [0, 1]], [[-2, 1], [4, -2]]])
    np.testing.assert_allclose(tree.front.polygon, [[-2, 1], [0, 0]])
    np.testing.assert_allclose(tree.back.polygon, [[0, 0], [4, -2]])


def test_bsp_front_is_the_left_of_a_segment():
    tree = bsp_build([[[0, 0], [1, 0]], [[0, 2], [1, 2]], [[0, -2], [1, -2]]])
    assert tree.front.polygon[0, 1] == 2 and tree.back.polygon[0, 1] == -2


def test_bsp_coplanar_polygons_go_to_the_side_they_face():
    base = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    same = [[2, 2, 0], [3, 2, 0], [2, 3, 0]]
    flipped = [[2, 2, 0], [2, 3, 0], [3, 2, 0]]
    tree = bsp_build([base, same, flipped])
    assert tree.front.source == 1 and tree.back.source == 2


def test_bsp_uses_the_first_polygon_as_splitter():
    rng = np.random.default_rng(0)
    scene = layered_scene(rng, 5)
    tree = bsp_build(scene)
    assert tree.source == 0
    np.testing.assert_array_equal(tree.polygon, scene[0])


def test_bsp_keeps_every_polygon():
    rng = np.random.default_rng(0)
    tree = bsp_build(layered_scene(rng, 10))
    assert {n.source for n in all_nodes(tree)} == set(range(10))


def test_bsp_traversal_follows_the_lecture():
    # Three parallel segments facing up (+y); seen from above the back one
    # (lowest) comes first, seen from below the order reverses.
    segments = [[[0, 0], [-1, 0]], [[0, 1], [-1, 1]], [[0, -1], [-1, -1]]]
    tree = bsp_build(segments)
    _, above = bsp_back_to_front(tree, [0, 5])
    _, below = bsp_back_to_front(tree, [0, -5])
    np.testing.assert_array_equal(above, [2, 0, 1])
    np.testing.assert_array_equal(below, [1, 0, 2])


def test_bsp_2d_order_is_back_to_front_along_every_ray():
    rng = np.random.default_rng(0)
    segments = rng.uniform(-10, 10, size=(12, 2, 2))
    eye = np.array([0.3, -0.7])
    ordered, _ = bsp_back_to_front(bsp_build(segments), eye)
    for angle in np.linspace(0, 2 * np.pi, 720, endpoint=False):
        d = np.array([np.cos(angle), np.sin(angle)])
        hits = []
        for rank, (p, q) in enumerate(ordered):
            # eye + t d = p + s (q - p)
            m = np.column_stack([d, p - q])
            if abs(np.linalg.det(m)) < 1e-12:
                continue
            t, s = np.linalg.solve(m, p - eye)
            if t > 0 and 0 <= s <= 1:
                hits.append((t, rank))
        distances = [t for t, _ in sorted(hits, key=lambda h: h[1])]
        assert distances == sorted(distances, reverse=True)


def test_bsp_order_paints_the_zbuffer_image():
    rng = np.random.default_rng(0)
    for _ in range(5):
        scene = layered_scene(rng, 10)
        colors = rng.uniform(0, 1, (10, 3))
        tree = bsp_build(scene)
        eye = np.array([W / 2, H / 2, 1e6])  # orthographic: far up +z
        pieces, sources = bsp_back_to_front(tree, eye)
        assert len(pieces) > 10  # the planes did cut something
        painted = paint([to_window(p) for p in pieces], colors[sources], W, H)
        np.testing.assert_array_equal(painted, zbuffer(to_window(scene), colors, W, H)[0])


def test_bsp_of_nothing_is_none():
    assert bsp_build([]) is None
    polygons, sources = bsp_back_to_front(None, [0, 0, 0])
    assert polygons == [] and sources.shape == (0,) and sources.dtype == np.int64


def test_bsp_back_to_front_returns_one_type_with_or_without_with_source():
    tree = bsp_build([[[0, -1], [0, 1]], [[-2, 0], [2, 0]]])
    plain = bsp_back_to_front(tree, [5, 0.5])
    old_style = bsp_back_to_front(tree, [5, 0.5], with_source=True)
    for result in (plain, old_style, bsp_back_to_front(tree, [5, 0.5], with_source=False)):
        assert type(result) is BackToFront
        np.testing.assert_array_equal(result.sources, [1, 0, 1])
        assert len(result.polygons) == 3


def test_bsp_builds_deep_trees_without_recursion():
    # 1100 parallel segments in order: a chain deeper than the recursion limit.
    segments = [[[0, k], [-1, k]] for k in range(1100)]
    tree = bsp_build(segments)
    _, sources = bsp_back_to_front(tree, [0, 1e5])
    np.testing.assert_array_equal(sources, np.arange(1100))


def test_node_is_frozen():
    node = Node(np.zeros((2, 2)), 0)
    with pytest.raises(AttributeError):
        node.front = node


def test_bsp_rejects_mixed_dimensions():
    with pytest.raises(ValueError, match="polygons must be all 2D segments or all 3D polygons"):
        bsp_build([[[0, 0], [1, 0]], [[0, 0, 0], [1, 0, 0], [0, 1, 0]]])


def test_bsp_rejects_a_degenerate_polygon():
    with pytest.raises(ValueError, match=r"polygons\[1\] must have non-zero length or area"):
        bsp_build([[[0, 0], [1, 0]], [[2, 2], [2, 2]]])


def test_bsp_rejects_a_polygon_of_the_wrong_shape():
    with pytest.raises(ValueError, match=r"polygons\[0\] must have shape \(2, 2\) or \(k, 3\)"):
        bsp_build([[[0, 0, 0, 0]]])


def test_bsp_back_to_front_rejects_an_eye_of_the_wrong_dimension():
    tree = bsp_build([[[0, 0], [1, 0]]])
    with pytest.raises(ValueError, match=r"eye must have shape \(2,\); got \(3,\)"):
        bsp_back_to_front(tree, [0, 0, 1])


# --------------------------------------------------------------------------
# Z-buffer
# --------------------------------------------------------------------------


def test_zbuffer_nearest_wins_in_any_order():
    rng = np.random.default_rng(0)
    window = to_window(layered_scene(rng, 12))
    colors = rng.uniform(0, 1, (12, 3))
    image, depth = zbuffer(window, colors, W, H)
    flipped, flipped_depth = zbuffer(window[::-1], colors[::-1], W, H)
    np.testing.assert_array_equal(image, flipped)
    np.testing.assert_array_equal(depth, flipped_depth)


def test_zbuffer_depth_is_the_minimum_of_the_interpolated_depths():
    rng = np.random.default_rng(0)
    window = to_window(layered_scene(rng, 6))
    _, depth = zbuffer(window, np.ones((6, 3)), W, H)
    stacked = np.stack([depth_at_pixels(t, (W, H)) for t in window])
    expected = np.where(np.isnan(stacked), np.inf, stacked).min(axis=0)
    np.testing.assert_allclose(depth, expected, rtol=1e-14)


def test_zbuffer_background_is_black_and_depth_is_inf():
    image, depth = zbuffer([[[1, 1, 0.5], [3, 1, 0.5], [1, 3, 0.5]]], [[1, 1, 1]], 8, 8)
    assert np.all(image[5:] == 0) and np.all(np.isinf(depth[5:]))
    assert image.shape == (8, 8, 3) and depth.shape == (8, 8)


def test_zbuffer_interpolates_vertex_colors_barycentrically():
    tri = np.array([[[2.0, 1.0, 0.3], [20.0, 4.0, 0.3], [6.0, 18.0, 0.3]]])
    vertex_colors = np.array([[[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]]])
    image, _ = zbuffer(tri, vertex_colors, 24, 20)
    ys, xs = np.nonzero(image.sum(axis=2))
    # Solve p = a + s (b - a) + t (c - a) independently of the rasterizer.
    a, b, c = tri[0, :, :2]
    st = np.linalg.solve(np.column_stack([b - a, c - a]), np.c_[xs, ys].T - a[:, None]).T
    expected = np.c_[1 - st.sum(axis=1), st]
    np.testing.assert_allclose(image[ys, xs], expected, atol=1e-12)


def test_zbuffer_keeps_the_first_triangle_on_equal_depth():
    tri = [[0, 0, 0.5], [6, 0, 0.5], [0, 6, 0.5]]
    image, _ = zbuffer([tri, tri], [[1, 0, 0], [0, 0, 1]], 6, 6)
    assert image[1, 1, 0] == 1 and image[..., 2].max() == 0


def test_zbuffer_skips_an_edge_on_triangle():
    image, depth = zbuffer([[[0, 0, 0.1], [2, 2, 0.2], [4, 4, 0.3]]], [[1, 1, 1]], 5, 5)
    assert not image.any() and np.all(np.isinf(depth))


def test_zbuffer_rejects_colors_out_of_range():
    with pytest.raises(ValueError, match=r"colors must lie in \[0, 1\]; got 2.0"):
        zbuffer([[[0, 0, 0], [1, 0, 0], [0, 1, 0]]], [[2, 0, 0]], 4, 4)


def test_zbuffer_rejects_colors_of_the_wrong_shape():
    with pytest.raises(ValueError, match=r"colors must have shape \(1, 3\) or \(1, 3, 3\)"):
        zbuffer([[[0, 0, 0], [1, 0, 0], [0, 1, 0]]], [[1, 0, 0, 1]], 4, 4)


# --------------------------------------------------------------------------
# Scan line
# --------------------------------------------------------------------------


def test_scanline_render_equals_zbuffer_with_triangle_colors():
    rng = np.random.default_rng(0)
    for _ in range(5):
        window = to_window(layered_scene(rng, 10))
        colors = rng.uniform(0, 1, (10, 3))
        np.testing.assert_array_equal(
            scanline_render(window, colors, W, H), zbuffer(window, colors, W, H)[0]
        )


def test_scanline_render_equals_zbuffer_with_vertex_colors():
    rng = np.random.default_rng(0)
    window = to_window(layered_scene(rng, 10))
    colors = rng.uniform(0, 1, (10, 3, 3))
    np.testing.assert_allclose(
        scanline_render(window, colors, W, H), zbuffer(window, colors, W, H)[0], atol=1e-12
    )


def test_scanline_render_equals_zbuffer_on_a_mesh_with_shared_edges():
    # A height field: neighbouring triangles share edges and vertices, with
    # many pixel centres exactly on them.
    xs, ys = np.meshgrid(np.arange(0, 41, 8.0), np.arange(0, 33, 8.0))
    zs = 0.3 + 0.01 * xs + 0.02 * ys
    grid = np.stack([xs, ys, zs], axis=-1)
    triangles = []
    for i, j in itertools.product(range(4), range(5)):
        p, q, r, s = grid[i, j], grid[i, j + 1], grid[i + 1, j + 1], grid[i + 1, j]
        triangles += [[p, q, r], [p, r, s]]
    triangles = np.array(triangles)
    colors = np.random.default_rng(0).uniform(0, 1, (len(triangles), 3))
    np.testing.assert_array_equal(
        scanline_render(triangles, colors, W, H), zbuffer(triangles, colors, W, H)[0]
    )


def test_scanline_render_equals_zbuffer_on_the_cyclic_sticks():
    window = to_window(cyclic_sticks())
    np.testing.assert_array_equal(
        scanline_render(window, np.eye(3), 64, 64), zbuffer(window, np.eye(3), 64, 64)[0]
    )


def test_scanline_render_of_nothing_visible_is_black():
    image = scanline_render([[[0, 0, 0.1], [2, 2, 0.2], [4, 4, 0.3]]], [[1, 1, 1]], 5, 5)
    assert image.shape == (5, 5, 3) and not image.any()


def test_scanline_render_rejects_a_wrong_shape():
    with pytest.raises(ValueError, match=r"triangles must have shape \(N, 3, 3\)"):
        scanline_render(np.zeros((1, 3, 2)), [[1, 1, 1]], 5, 5)


# --------------------------------------------------------------------------
# The graded plain-data forms: bsp_order and scanline_spans
# --------------------------------------------------------------------------


def test_bsp_order_is_build_then_traversal():
    from graphics.visibility import bsp_order

    rng = np.random.default_rng(3)
    segments = [rng.uniform(0, 10, (2, 2)) for _ in range(8)]
    eye = np.array([5.0, -3.0])
    pieces, sources = bsp_order(segments, eye)
    expected = bsp_back_to_front(bsp_build(segments), eye)
    assert type(pieces) is list and len(pieces) == len(expected.polygons) > len(segments) - 1
    for got, want in zip(pieces, expected.polygons, strict=True):
        np.testing.assert_array_equal(got, want)
    assert sources.dtype == np.int64
    np.testing.assert_array_equal(sources, expected.sources)


def test_bsp_order_rejects_an_eye_of_the_wrong_dimension():
    from graphics.visibility import bsp_order

    with pytest.raises(ValueError, match=r"eye must have shape \(2,\)"):
        bsp_order([[[0, 0], [1, 0]]], [0.0, 1.0, 2.0])


def _paint_spans(triangles, colors, width, height):
    from graphics.visibility import scanline_spans

    image = np.zeros((height, width, 3))
    for y in range(height):
        for start, end, t in scanline_spans(triangles, y, width):
            image[y, start:end] = colors[t]
    return image


def test_scanline_spans_paint_what_scanline_render_draws():
    rng = np.random.default_rng(1)
    for _ in range(3):
        window = to_window(layered_scene(rng, 8))
        colors = rng.uniform(0, 1, (8, 3))
        np.testing.assert_array_equal(
            _paint_spans(window, colors, W, H), scanline_render(window, colors, W, H)
        )


def test_scanline_spans_decide_once_per_piece_where_triangles_interpenetrate():
    from graphics.visibility import scanline_spans

    # Two triangles pass through each other: on scan line 1 the z-buffer
    # switches from triangle 0 to 1 at x = 12, inside the piece [5, 20) that
    # the scan-line method gives wholly to triangle 1 (nearer at its middle).
    tris = np.array(
        [
            [[0.5, 0.5, 0.0], [20.5, 0.5, 1.0], [0.5, 9.5, 0.0]],
            [[3.5, 0.5, 0.9], [19.5, 0.5, 0.1], [19.5, 9.5, 0.1]],
        ]
    )
    np.testing.assert_array_equal(scanline_spans(tris, 1, 24), [[1, 5, 0], [5, 20, 1]])
    green = [[1, 0, 0], [0, 1, 0]]
    image = scanline_render(tris, green, 24, 10)
    z_image = zbuffer(tris, green, 24, 10)[0]
    np.testing.assert_array_equal(np.flatnonzero(image[1, :, 1]), np.arange(5, 20))
    np.testing.assert_array_equal(np.flatnonzero(z_image[1, :, 1]), np.arange(12, 20))
    np.testing.assert_array_equal(image, _paint_spans(tris, np.array(green, float), 24, 10))


def test_scanline_spans_cut_at_hidden_span_ends_and_skip_empty_lines():
    from graphics.visibility import scanline_spans

    big = [[0.5, 0.5, 0.1], [30.5, 0.5, 0.1], [0.5, 30.5, 0.1]]
    small = [[4.5, 2.5, 0.9], [8.5, 2.5, 0.9], [4.5, 6.5, 0.9]]  # behind big
    spans = scanline_spans([big, small], 3, 32)
    np.testing.assert_array_equal(spans[:, 2], [0, 0, 0])
    np.testing.assert_array_equal(spans[:, :2], [[1, 5], [5, 8], [8, 28]])
    assert scanline_spans([big, small], 40, 32).shape == (0, 3)
    assert scanline_spans([big, small], -1, 32).dtype == np.int64


def test_scanline_spans_rejects_a_bad_scan_line():
    from graphics.visibility import scanline_spans

    with pytest.raises(ValueError, match=r"y must be an integer; got 1.5"):
        scanline_spans([[[0, 0, 0], [4, 0, 0], [0, 4, 0]]], 1.5, 8)
    with pytest.raises(ValueError, match=r"width must be an integer in \[1, inf\); got 0"):
        scanline_spans([[[0, 0, 0], [4, 0, 0], [0, 4, 0]]], 1, 0)


# --- clip_polygon_near ---------------------------------------------------------


def _clip_space(points, near=1.0, far=20.0):
    """World points (N, 3) through a camera at (0, 0, 3) looking at the origin."""
    m = perspective(np.radians(60), 1.0, near, far) @ look_at([0, 0, 3], [0, 0, 0], [0, 1, 0])
    return np.column_stack([points, np.ones(len(points))]) @ m.T


def test_clip_polygon_near_keeps_a_polygon_wholly_in_front_unchanged():
    quad = _clip_space(np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], dtype=float))
    np.testing.assert_array_equal(clip_polygon_near(quad), quad)


def test_clip_polygon_near_drops_a_polygon_wholly_behind():
    behind = _clip_space(np.array([[0, 0, 5], [1, 0, 5], [0, 1, 5]], dtype=float))
    out = clip_polygon_near(behind)
    assert out.shape == (0, 4) and out.dtype == np.float64


def test_clip_polygon_near_cuts_on_the_near_plane_in_the_stated_order():
    # Camera space: the eye at the origin looking down -z, near = 1; vertex 2 is behind the eye.
    camera = np.array([[0.0, 0.0, -3.0], [2.0, 0.0, -3.0], [0.0, 0.0, 1.0]])
    p = perspective(np.radians(90), 1.0, 1.0, 10.0)
    clip = np.column_stack([camera, np.ones(3)]) @ p.T
    out = clip_polygon_near(clip)
    assert out.shape == (4, 4)
    np.testing.assert_allclose(
        out[:, 2] + out[:, 3], [0, clip[0, 2] + clip[0, 3], clip[1, 2] + clip[1, 3], 0], atol=1e-12
    )
    np.testing.assert_array_equal(out[1:3], clip[:2])
    # On the near plane w = near: the cuts are at camera z = -1.
    np.testing.assert_allclose(out[[0, 3], 3], [1.0, 1.0])


def test_clip_polygon_near_keeps_a_vertex_on_the_plane_once():
    # Vertex 0 on the plane (z + w = 0), vertex 1 behind, vertex 2 in front.
    polygon = np.array([[0, 0, -1, 1], [1, 0, -3, 1], [0, 1, 1, 1]], dtype=float)
    out = clip_polygon_near(polygon)
    np.testing.assert_allclose(out, [[0, 0, -1, 1], [0.5, 0.5, -1, 1], [0, 1, 1, 1]])


def test_clip_polygon_near_is_empty_when_the_polygon_only_touches_the_plane():
    edge_on = np.array([[0, 0, -1, 1], [1, 0, -1, 1], [0, 1, -3, 1]], dtype=float)
    assert clip_polygon_near(edge_on).shape == (0, 4)


def test_clip_polygon_near_keeps_the_winding_and_a_convex_polygon_convex():
    rng = np.random.default_rng(0)
    angles = np.sort(rng.uniform(0, 2 * np.pi, 7))
    world = np.column_stack([2 * np.cos(angles), np.zeros(7), 2 + 4 * np.sin(angles)])
    out = clip_polygon_near(_clip_space(world))
    assert 3 <= len(out) <= 8
    assert np.all(out[:, 2] + out[:, 3] >= -1e-12)
    xz = out[:, [0, 3]]  # (x, w) stays a convex polygon: clipping is linear in clip space
    edges = np.roll(xz, -1, axis=0) - xz
    turns = (
        edges[:, 0] * np.roll(edges, -1, axis=0)[:, 1]
        - edges[:, 1] * np.roll(edges, -1, axis=0)[:, 0]
    )
    assert np.all(turns <= 1e-12) or np.all(turns >= -1e-12)


def test_clip_polygon_near_agrees_with_the_meshes_clip_near():
    rng = np.random.default_rng(0)
    for _ in range(50):
        triangle = _clip_space(rng.uniform([-2, -2, -1], [2, 2, 5], (3, 3)))
        out = clip_polygon_near(triangle)
        faces, _, sources, t = clip_near(triangle, [[0, 1, 2]])
        vertices = triangle[sources[:, 0]] + t[:, None] * (
            triangle[sources[:, 1]] - triangle[sources[:, 0]]
        )
        pieces = vertices[faces]  # (T, 3, 4): a fan of the same polygon, or nothing
        if len(out) == 0:
            assert len(faces) == 0
            continue
        assert len(faces) == len(out) - 2
        polygon_points = {tuple(np.round(v, 9)) for v in out}
        piece_points = {tuple(np.round(v, 9)) for v in pieces.reshape(-1, 4)}
        assert polygon_points == piece_points


@pytest.mark.parametrize(
    "polygon, message",
    [
        (np.zeros((3, 3)), r"polygon must have shape \(N, 4\); got \(3, 3\)"),
        (np.zeros((2, 4)), "polygon must have at least 3 vertices; got 2"),
        ([[0, 0, 0, 1], [1, 0, 0, 1], [0, np.nan, 0, 1]], "polygon must be finite"),
    ],
)
def test_clip_polygon_near_bad_input_raises_naming_the_argument(polygon, message):
    with pytest.raises(ValueError, match=message):
        clip_polygon_near(polygon)
