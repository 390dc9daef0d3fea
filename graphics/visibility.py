"""Visible-surface determination: painter's algorithm, BSP trees, z-buffer, scan line.

The lecture's order. Back-face culling comes first in a pipeline but lives
with the normals, as :func:`graphics.shading.backface_mask`. Then:

1. the painter's algorithm: sort by depth (:func:`painters_order`), find the
   pairs where the sort alone can be wrong (:func:`depth_overlaps`), paint
   (:func:`paint`);
2. BSP trees, which give a correct back-to-front order from any viewpoint by
   splitting what straddles a plane (:func:`bsp_build`,
   :func:`bsp_back_to_front`);
3. the z-buffer, which needs no order at all (:func:`zbuffer`);
4. the scan-line method, one depth comparison per span
   (:func:`scanline_render`);
5. before any of them, in a pipeline: clipping against the near plane in clip
   space, where it is ``z = -w`` (:func:`clip_polygon_near`, Sutherland–Hodgman
   for one convex polygon).

Spaces: :func:`painters_order`, :func:`depth_overlaps` and the BSP functions
work in view space (the camera looks down -z, so more negative z is farther);
:func:`zbuffer`, :func:`scanline_render` and :func:`paint` take window
coordinates ``(x, y, depth)``, where smaller depth is nearer (``GL_LESS``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from graphics._checks import (
    check_array,
    check_int,
    check_points,
    check_range,
    check_vector,
    is_zero_area_triangle,
)
from graphics._geometry import barycentric_weights, mix
from graphics.rasterization import (
    EdgeTable,
    edge_table,
    fill_polygon,
    fill_triangle,
)

__all__ = [
    "painters_order",
    "depth_overlaps",
    "paint",
    "Node",
    "bsp_build",
    "BackToFront",
    "bsp_back_to_front",
    "bsp_order",
    "zbuffer",
    "scanline_render",
    "scanline_spans",
    "clip_polygon_near",
    "clip_triangle_near",
]


def _check_triangles(triangles: object, name: str = "triangles") -> np.ndarray:
    return check_array(triangles, name, ("N", 3, 3))


# --------------------------------------------------------------------------
# The painter's algorithm
# --------------------------------------------------------------------------


def painters_order(triangles: ArrayLike) -> np.ndarray:
    """Indices of the triangles sorted farthest first, the painter's step 1.

    The key is each triangle's farthest point, its smallest view-space z
    (ties keep the input order). Where z-extents overlap this order can be
    wrong; :func:`depth_overlaps` lists those pairs.

    Parameters
    ----------
    triangles : array_like, shape (N, 3, 3)
        Triangles in view space (camera looking down -z).

    Returns
    -------
    numpy.ndarray of int64, shape (N,)
        Paint ``triangles[order[0]]`` first.

    Raises
    ------
    ValueError
        If ``triangles`` has the wrong shape or non-finite values.

    Examples
    --------
    >>> near = [[0, 0, -1], [1, 0, -1], [0, 1, -1]]
    >>> far = [[0, 0, -5], [1, 0, -5], [0, 1, -5]]
    >>> painters_order([near, far])
    array([1, 0])
    """
    triangles = _check_triangles(triangles)
    return np.argsort(triangles[:, :, 2].min(axis=1), kind="stable").astype(np.int64)


def _intervals_overlap(
    lo_a: np.ndarray, hi_a: np.ndarray, lo_b: np.ndarray, hi_b: np.ndarray
) -> np.ndarray:
    """Open intervals overlap: touching at one end does not count."""
    return (lo_a < hi_b) & (lo_b < hi_a)


def _triangles_overlap_2d(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Whether pairs of 2D triangles ``(P, 3, 2)`` share interior points.

    Separating axes: two convex polygons are disjoint exactly when their
    projections onto some edge normal of either one do not overlap. Touching
    along an edge or at a vertex counts as disjoint, so neighbouring mesh
    triangles are not reported.
    """
    overlap = np.ones(len(a), dtype=bool)
    for tri in (a, b):
        for k in range(3):
            edge = tri[:, (k + 1) % 3] - tri[:, k]
            normal = np.stack([-edge[:, 1], edge[:, 0]], axis=1)
            pa = np.einsum("pvi,pi->pv", a, normal)
            pb = np.einsum("pvi,pi->pv", b, normal)
            overlap &= _intervals_overlap(pa.min(1), pa.max(1), pb.min(1), pb.max(1))
    return overlap


def depth_overlaps(triangles: ArrayLike) -> np.ndarray:
    """Pairs of triangles that the depth sort alone may paint in the wrong order.

    The painter's step 2: a pair needs attention when its z-extents overlap
    and its projections onto the screen (x, y) overlap. Candidates are all
    pairs (O(N²)), filtered by z-extent and bounding box, then tested
    exactly with separating axes. Intervals and triangles that only touch do
    not count.

    Parameters
    ----------
    triangles : array_like, shape (N, 3, 3)
        Triangles in view space, projected along z (orthographically) for
        the screen test.

    Returns
    -------
    numpy.ndarray of int64, shape (P, 2)
        Pairs ``(i, j)`` with ``i < j``, sorted.

    Raises
    ------
    ValueError
        If ``triangles`` has the wrong shape or non-finite values.

    Examples
    --------
    A tilted triangle spanning z from -10 to -1 above a flat one at z = -5:

    >>> tilted = [[0, 0, -10], [4, 0, -1], [0, 4, -1]]
    >>> flat = [[1, 1, -5], [2, 1, -5], [1, 2, -5]]
    >>> aside = [[9, 9, -5], [10, 9, -5], [9, 10, -5]]
    >>> depth_overlaps([tilted, flat, aside])
    array([[0, 1]])
    """
    triangles = _check_triangles(triangles)
    i, j = np.triu_indices(len(triangles), k=1)
    lo, hi = triangles.min(axis=1), triangles.max(axis=1)
    candidate = np.ones(len(i), dtype=bool)
    for axis in range(3):
        candidate &= _intervals_overlap(lo[i, axis], hi[i, axis], lo[j, axis], hi[j, axis])
    i, j = i[candidate], j[candidate]
    exact = _triangles_overlap_2d(triangles[i, :, :2], triangles[j, :, :2])
    return np.stack([i[exact], j[exact]], axis=1).astype(np.int64)


def _check_colors(colors: object, n: int, per_vertex_ok: bool = True) -> np.ndarray:
    shapes = [(n, 3), (n, 3, 3)] if per_vertex_ok else [(n, 3)]
    return check_range(check_array(colors, "colors", shapes), "colors", 0.0, 1.0)


def _check_size(width: object, height: object) -> tuple[int, int]:
    return check_int(width, "width", low=1), check_int(height, "height", low=1)


def paint(polygons: Sequence[ArrayLike], colors: ArrayLike, width: int, height: int) -> np.ndarray:
    """Paint polygons in the given order, each over the ones before: no depth test.

    The painter's step 3, for an order from :func:`painters_order` or
    :func:`bsp_back_to_front`. Each polygon is filled with
    :func:`graphics.rasterization.fill_polygon` (so a triangle covers the
    same pixels as in :func:`zbuffer`); only its x and y are used.

    Parameters
    ----------
    polygons : sequence of array_like, each shape (k, 2) or (k, 3)
        Polygons in window coordinates, first painted first.
    colors : array_like, shape (N, 3)
        One RGB colour per polygon, in [0, 1].
    width, height : int
        Image size.

    Returns
    -------
    numpy.ndarray of float64, shape (height, width, 3)
        The image, black where nothing was painted.

    Raises
    ------
    ValueError
        If a polygon or the colours have the wrong shape or values.

    Examples
    --------
    >>> red = [[0, 0], [3, 0], [0, 3]]
    >>> blue = [[1, 0], [3, 0], [3, 2]]
    >>> paint([red, blue], [[1, 0, 0], [0, 0, 1]], 4, 3)[..., 2]
    array([[0., 1., 1., 0.],
           [0., 0., 1., 0.],
           [0., 0., 0., 0.]])
    """
    width, height = _check_size(width, height)
    colors = _check_colors(colors, len(polygons), per_vertex_ok=False)
    image = np.zeros((height, width, 3))
    for k, polygon in enumerate(polygons):
        polygon = check_array(polygon, f"polygons[{k}]", [("k", 2), ("k", 3)])
        image[fill_polygon(polygon[:, :2], width, height)] = colors[k]
    return image


# --------------------------------------------------------------------------
# BSP trees
# --------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Node:
    """One node of a BSP tree.

    Attributes
    ----------
    polygon : numpy.ndarray, shape (2, 2) or (k, 3)
        The splitting polygon: a 2D segment or a 3D convex polygon (possibly
        a piece of an input polygon).
    source : int
        Index of the input polygon it is (a piece of), e.g. to look up its
        colour.
    front, back : Node or None
        The subtrees on the front and back side of its line or plane.
    """

    polygon: np.ndarray
    source: int
    front: Node | None = None
    back: Node | None = None


def _plane(polygon: np.ndarray) -> tuple[np.ndarray, float]:
    """The front normal ``n`` and offset ``n·p`` of a segment's line or a polygon's plane.

    A 2D segment p→q faces its left, ``n = (-(qy - py), qx - px)``; a 3D
    polygon faces the side its vertices turn counter-clockwise around
    (right-hand rule), ``n`` by Newell's method, robust for any convex
    polygon.
    """
    if polygon.shape[1] == 2:
        d = polygon[1] - polygon[0]
        n = np.array([-d[1], d[0]])
    else:
        nxt = np.roll(polygon, -1, axis=0)
        n = np.cross(polygon, nxt).sum(axis=0)
    return n, float(n @ polygon[0])


def _split(polygon: np.ndarray, dist: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cut a segment or convex polygon where its signed distance changes sign.

    Returns the front piece and the back piece; vertices on the plane go to
    both, and each edge that changes side gets its crossing point in both.
    """
    if polygon.shape[1] == 2:
        t = dist[0] / (dist[0] - dist[1])
        cut = polygon[0] + t * (polygon[1] - polygon[0])
        first, second = np.stack([polygon[0], cut]), np.stack([cut, polygon[1]])
        return (first, second) if dist[0] > 0 else (second, first)
    front, back = [], []
    k = len(polygon)
    for m in range(k):
        p, q = polygon[m], polygon[(m + 1) % k]
        dp, dq = dist[m], dist[(m + 1) % k]
        if dp >= 0:
            front.append(p)
        if dp <= 0:
            back.append(p)
        if (dp > 0 > dq) or (dp < 0 < dq):
            cut = p + dp / (dp - dq) * (q - p)
            front.append(cut)
            back.append(cut)
    return np.array(front), np.array(back)


Piece = tuple[np.ndarray, int]  # a polygon and the index of the input it came from


def _classify(splitter: np.ndarray, pieces: list[Piece]) -> tuple[list[Piece], list[Piece]]:
    """Sort pieces to the splitter's front and back, splitting the straddlers.

    Signed distances within ``1e-9`` times the splitter's size of its plane
    count as on it. A polygon entirely on the plane goes to the front when it
    faces the same way as the splitter, else to the back. The distances of
    all vertices come from one product; only straddlers need a loop.
    """
    if not pieces:
        return [], []
    n, offset = _plane(splitter)
    eps = 1e-9 * max(float(np.abs(splitter).max()), 1.0)
    sizes = np.array([len(p) for p, _ in pieces])
    starts = np.cumsum(sizes) - sizes
    dist = (np.concatenate([p for p, _ in pieces]) @ n - offset) / np.linalg.norm(n)
    dist[np.abs(dist) <= eps] = 0.0
    lowest = np.minimum.reduceat(dist, starts)
    highest = np.maximum.reduceat(dist, starts)
    fronts, backs = [], []
    for k, (polygon, source) in enumerate(pieces):
        if lowest[k] == highest[k] == 0:
            side = fronts if _plane(polygon)[0] @ n > 0 else backs
            side.append((polygon, source))
        elif lowest[k] >= 0:
            fronts.append((polygon, source))
        elif highest[k] <= 0:
            backs.append((polygon, source))
        else:
            front, back = _split(polygon, dist[starts[k] : starts[k] + sizes[k]])
            fronts.append((front, source))
            backs.append((back, source))
    return fronts, backs


def _check_bsp_polygons(polygons: object) -> list[np.ndarray]:
    if isinstance(polygons, np.ndarray):
        polygons = list(polygons)
    checked = []
    for k, polygon in enumerate(polygons):
        polygon = check_array(polygon, f"polygons[{k}]", [(2, 2), ("k", 3)])
        if polygon.shape[1] == 3 and len(polygon) < 3:
            raise ValueError(f"polygons[{k}] must have at least 3 vertices; got {len(polygon)}")
        checked.append(polygon)
    if len({p.shape[1] for p in checked}) > 1:
        raise ValueError("polygons must be all 2D segments or all 3D polygons; got both")
    for k, polygon in enumerate(checked):
        if np.linalg.norm(_plane(polygon)[0]) == 0:
            raise ValueError(
                f"polygons[{k}] must have non-zero length or area; got {polygon.tolist()}"
            )
    return checked


def bsp_build(polygons: Sequence[ArrayLike]) -> Node | None:
    """Build a BSP tree, the splitter always being the first remaining polygon.

    The lecture's construction: the first polygon's line (2D) or plane (3D)
    splits the others into its front and back half-spaces, a polygon that
    straddles it being cut in two; then the same for each side, until each
    node holds one polygon. The front is the side the normal points to: the
    left of a segment p→q (x right, y up), and for a 3D polygon the side from
    which its vertices run counter-clockwise. A polygon lying in the
    splitting plane goes to the front if it faces the same way, else to the
    back. Built with an explicit stack, so deep trees do not hit Python's
    recursion limit.

    Parameters
    ----------
    polygons : sequence of array_like, each shape (2, 2) or (k, 3)
        2D segments, or 3D convex polygons (``k >= 3``, planar), not both.

    Returns
    -------
    Node or None
        The root (``None`` for no polygons). Each :class:`Node` holds one
        polygon or piece, the index of the input it came from and its
        ``front`` and ``back`` subtrees.

    Raises
    ------
    ValueError
        If a polygon has the wrong shape, is degenerate (zero length or
        area), or 2D and 3D are mixed.

    Examples
    --------
    The vertical segment's line cuts the horizontal one in two:

    >>> tree = bsp_build([[[0, -1], [0, 1]], [[-2, 0], [2, 0]]])
    >>> tree.front.polygon
    array([[-2.,  0.],
           [ 0.,  0.]])
    >>> tree.back.polygon, tree.back.source
    (array([[0., 0.],
           [2., 0.]]), 1)
    """
    checked = _check_bsp_polygons(polygons)
    todo = [([(p, k) for k, p in enumerate(checked)], -1, 0)]
    # Nodes are frozen, so the tree is first built top-down as index links
    # (children always come after their parent) and frozen bottom-up.
    records: list[list] = []
    while todo:
        group, parent, slot = todo.pop()
        if not group:
            continue
        (splitter, source), rest = group[0], group[1:]
        fronts, backs = _classify(splitter, rest)
        records.append([splitter, source, None, None])
        index = len(records) - 1
        if parent >= 0:
            records[parent][slot] = index
        todo.append((backs, index, 3))
        todo.append((fronts, index, 2))
    if not records:
        return None
    nodes: list[Node] = [None] * len(records)  # type: ignore[list-item]
    for index in range(len(records) - 1, -1, -1):
        polygon, source, front, back = records[index]
        nodes[index] = Node(
            polygon,
            source,
            None if front is None else nodes[front],
            None if back is None else nodes[back],
        )
    return nodes[0]


class BackToFront(NamedTuple):
    """What :func:`bsp_back_to_front` returns: the polygons and where each came from."""

    polygons: list[np.ndarray]
    sources: np.ndarray


def bsp_back_to_front(
    tree: Node | None, eye: ArrayLike, *, with_source: bool = True
) -> BackToFront:
    """The tree's polygons in back-to-front order as seen from ``eye``, and their sources.

    The lecture's traversal: if the eye is in the node's front half-space,
    the back subtree, the node, then the front subtree; otherwise (behind or
    on the plane) the other way round. For an orthographic view along -z,
    put the eye far up the +z axis.

    Parameters
    ----------
    tree : Node or None
        From :func:`bsp_build`.
    eye : array_like, shape (2,) or (3,)
        The viewpoint, in the polygons' dimension.
    with_source : bool, optional
        Ignored: the sources always come, so the result has one type. Kept
        so that older calls with ``with_source=True`` still work.

    Returns
    -------
    BackToFront
        A named pair ``(polygons, sources)``: ``polygons``, the (split)
        polygons farthest first, a list of arrays (split 3D polygons have
        different numbers of vertices); ``sources``, int64 of shape (M,),
        ``Node.source`` of each, the index of the input polygon it came from.

    Raises
    ------
    ValueError
        If ``eye`` is not a finite vector of the polygons' dimension.

    Examples
    --------
    >>> tree = bsp_build([[[0, -1], [0, 1]], [[-2, 0], [2, 0]]])
    >>> polygons, sources = bsp_back_to_front(tree, [5, 0.5])
    >>> [float(p[:, 0].mean()) for p in polygons], sources
    ([-1.0, 0.0, 1.0], array([1, 0, 1]))
    >>> bsp_back_to_front(None, [0, 0])
    BackToFront(polygons=[], sources=array([], dtype=int64))
    """
    ordered: list[Node] = []
    if tree is not None:
        eye = check_vector(eye, "eye", tree.polygon.shape[1])
        # An explicit stack of nodes to expand (True) and to emit (False), in
        # place of the lecture's recursion.
        stack: list[tuple[Node, bool]] = [(tree, True)]
        while stack:
            node, expand = stack.pop()
            if not expand:
                ordered.append(node)
                continue
            n, offset = _plane(node.polygon)
            near, far = (node.front, node.back) if eye @ n > offset else (node.back, node.front)
            # Pushed in reverse: the far side comes out first, then the node.
            for child, expand_child in ((near, True), (node, False), (far, True)):
                if child is not None:
                    stack.append((child, expand_child))
    sources = np.array([node.source for node in ordered], dtype=np.int64)
    return BackToFront([node.polygon for node in ordered], sources)


def bsp_order(polygons: Sequence[ArrayLike], eye: ArrayLike) -> tuple[list[np.ndarray], np.ndarray]:
    """The polygons' pieces back to front from ``eye``: :func:`bsp_build`, then the traversal.

    The BSP tree as plain data: what :func:`bsp_back_to_front` gives for the
    tree :func:`bsp_build` makes of ``polygons``, as a plain pair, so that it
    can be graded and compared without the tree.

    Parameters
    ----------
    polygons : sequence of array_like, each shape (2, 2) or (k, 3)
        As for :func:`bsp_build`.
    eye : array_like, shape (2,) or (3,)
        The viewpoint, in the polygons' dimension.

    Returns
    -------
    pieces : list of numpy.ndarray of float64
        The (split) polygons, farthest first; a piece of a segment has shape
        (2, 2), one of a 3D polygon (k', 3).
    sources : numpy.ndarray of int64, shape (M,)
        The index of the input polygon each piece came from.

    Raises
    ------
    ValueError
        As :func:`bsp_build` and :func:`bsp_back_to_front`.

    Examples
    --------
    The vertical segment cuts the horizontal one; from the right, the left
    half is farthest:

    >>> pieces, sources = bsp_order([[[0, -1], [0, 1]], [[-2, 0], [2, 0]]], [5, 0.5])
    >>> sources
    array([1, 0, 1])
    >>> pieces[0]
    array([[-2.,  0.],
           [ 0.,  0.]])
    """
    ordered = bsp_back_to_front(bsp_build(polygons), eye)
    return list(ordered.polygons), ordered.sources


# --------------------------------------------------------------------------
# Z-buffer
# --------------------------------------------------------------------------


def _pixel_colors(colors: np.ndarray, t: int, weights: np.ndarray) -> np.ndarray:
    """Colours of triangle ``t`` at pixels with these barycentric weights.

    A per-triangle colour is used as it is (interpolating three equal values
    would round it).
    """
    if colors.ndim == 2:
        return colors[t]
    return mix(weights, colors[t])


def zbuffer(
    triangles: ArrayLike, colors: ArrayLike, width: int, height: int
) -> tuple[np.ndarray, np.ndarray]:
    """Render triangles with a z-buffer: any order, the nearest depth wins.

    Each triangle is rasterized by
    :func:`graphics.rasterization.fill_triangle`; at each pixel its depth and
    colour are interpolated barycentrically (linearly in window space, which
    is exact for window depth) and written where the depth is smaller than
    the stored one (``GL_LESS``: on equal depth the earlier triangle stays).
    Triangles of zero area on screen (edge-on; the course's one rule for zero
    area, ``docs/conventions.md``) cover no pixel and are skipped, as
    :func:`graphics.render.render` skips faces of zero area.

    Parameters
    ----------
    triangles : array_like, shape (N, 3, 3)
        Triangles in window coordinates ``(x, y, depth)``.
    colors : array_like, shape (N, 3) or (N, 3, 3)
        RGB per triangle, or per vertex (interpolated), in [0, 1].
    width, height : int
        Image size.

    Returns
    -------
    image : numpy.ndarray of float64, shape (height, width, 3)
        Black where nothing is drawn.
    depth : numpy.ndarray of float64, shape (height, width)
        The depth buffer, ``inf`` where nothing is drawn.

    Raises
    ------
    ValueError
        If an argument has the wrong shape or values.

    Examples
    --------
    The green triangle is nearer where the two overlap:

    >>> tris = [[[0, 0, 0.2], [3, 0, 0.2], [0, 3, 0.2]],
    ...         [[0, 0, 0.5], [3, 0, 0.5], [3, 3, 0.5]]]
    >>> image, depth = zbuffer(tris, [[0, 1, 0], [1, 0, 0]], 3, 3)
    >>> image[..., 0]
    array([[0., 0., 0.],
           [0., 0., 1.],
           [0., 0., 1.]])
    >>> depth
    array([[0.2, 0.2, 0.2],
           [0.2, 0.2, 0.5],
           [0.2, inf, 0.5]])
    """
    triangles = _check_triangles(triangles)
    colors = _check_colors(colors, len(triangles))
    width, height = _check_size(width, height)
    image = np.zeros((height, width, 3))
    depth = np.full((height, width), np.inf)
    flat = is_zero_area_triangle(triangles[:, 0, :2], triangles[:, 1, :2], triangles[:, 2, :2])
    # Triangles overwrite each other: one at a time, each one vectorized.
    for t, tri in enumerate(triangles):
        if flat[t]:
            continue
        pixels, weights = fill_triangle(tri[0, :2], tri[1, :2], tri[2, :2], width, height)
        x, y = pixels[:, 0], pixels[:, 1]
        z = mix(weights, tri[:, 2:3])[:, 0]
        nearer = z < depth[y, x]
        x, y = x[nearer], y[nearer]
        depth[y, x] = z[nearer]
        image[y, x] = _pixel_colors(colors, t, weights[nearer])
    return image, depth


# --------------------------------------------------------------------------
# Scan line
# --------------------------------------------------------------------------


def scanline_render(triangles: ArrayLike, colors: ArrayLike, width: int, height: int) -> np.ndarray:
    """Render triangles by the scan-line method: one depth comparison per span.

    An edge table of all triangles' edges, bucketed by their first scan
    line, and an active-edge table updated scan line by scan line. On each
    scan line the active edges give each active triangle's span; all span
    ends, sorted, cut the line into pieces over which the same triangles are
    present, and the nearest of them at the piece's middle fills the whole
    piece. That is exact when no two triangles interpenetrate (their depth
    order cannot change inside a piece); with interpenetrating triangles the
    pixels near the intersection line may differ from :func:`zbuffer`. Ties
    go to the lower index, as in the z-buffer. Colours are interpolated per
    pixel as in :func:`zbuffer`, and the pixel coverage is the same;
    triangles of zero area are skipped, as there.

    Parameters
    ----------
    triangles : array_like, shape (N, 3, 3)
        Triangles in window coordinates ``(x, y, depth)``.
    colors : array_like, shape (N, 3) or (N, 3, 3)
        RGB per triangle, or per vertex, in [0, 1].
    width, height : int
        Image size.

    Returns
    -------
    numpy.ndarray of float64, shape (height, width, 3)
        The image, black where nothing is drawn.

    Raises
    ------
    ValueError
        If an argument has the wrong shape or values.

    Examples
    --------
    >>> tris = [[[0, 0, 0.2], [3, 0, 0.2], [0, 3, 0.2]],
    ...         [[0, 0, 0.5], [3, 0, 0.5], [3, 3, 0.5]]]
    >>> scanline_render(tris, [[0, 1, 0], [1, 0, 0]], 3, 3)[..., 0]
    array([[0., 0., 0.],
           [0., 0., 1.],
           [0., 0., 1.]])
    """
    triangles = _check_triangles(triangles)
    colors = _check_colors(colors, len(triangles))
    width, height = _check_size(width, height)
    image = np.zeros((height, width, 3))
    flat = is_zero_area_triangle(triangles[:, 0, :2], triangles[:, 1, :2], triangles[:, 2, :2])
    ids = np.flatnonzero(~flat)
    # The global edge table: every edge with its triangle, stored from its
    # lower end exactly as fill_triangle stores it (same crossings).
    owner, y_low, x_low, y_high, dx_dy = [], [], [], [], []
    for t in ids:
        table = edge_table(triangles[t, :, :2])
        owner.append(np.full(len(table[0]), t))
        for column, values in zip((y_low, x_low, y_high, dx_dy), table, strict=True):
            column.append(values)
    if not owner:
        return image
    owner = np.concatenate(owner)
    table = EdgeTable(*(np.concatenate(c) for c in (y_low, x_low, y_high, dx_dy)))
    y_low, x_low, y_high, dx_dy = table
    first = np.clip(np.ceil(y_low), 0, height).astype(np.int64)
    stop = np.clip(np.ceil(y_high), 0, height).astype(np.int64)
    order = np.argsort(first, kind="stable")
    bucket_start = np.searchsorted(first[order], np.arange(height + 1))
    active = np.empty(0, dtype=np.int64)
    for y in range(height):
        entering = order[bucket_start[y] : bucket_start[y + 1]]
        active = np.concatenate([active[stop[active] > y], entering[stop[entering] > y]])
        if len(active) == 0:
            continue
        x = table.crossings(np.float64(y), active)
        # Each active triangle has exactly two active edges (half-open rule).
        by_owner = np.lexsort((x, owner[active]))
        tri = owner[active][by_owner][0::2]
        left, right = x[by_owner][0::2], x[by_owner][1::2]
        for begin, stop_x, t in _line_pieces(triangles, tri, left, right, y, width):
            xs = np.arange(begin, stop_x)
            verts = triangles[t]
            w = barycentric_weights(
                verts[0], verts[1], verts[2], xs.astype(np.float64), np.full(len(xs), y)
            )
            image[y, xs] = _pixel_colors(colors, t, w)
    return image


def scanline_spans(triangles: ArrayLike, y: int, width: int) -> np.ndarray:
    """The visible pieces of one scan line, as the scan-line method finds them.

    What :func:`scanline_render` decides on scan line ``y``: the active
    edges (those with ``y_low <= y < y_high``) give each triangle present
    its span ``[x_left, x_right]``; all span ends, hidden ones included,
    sorted, cut the line into pieces; a piece covers the pixels
    ``ceil(lo) .. ceil(hi) - 1`` (clamped to ``[0, width]``), and the
    nearest of the triangles that span it, by their depth at the piece's
    middle ``((lo + hi) / 2, y)``, wins the whole piece (on equal depths the
    lower index). Pieces are not merged, even where one triangle wins two in
    a row: each is one depth comparison. Triangles of zero area are skipped.

    Parameters
    ----------
    triangles : array_like, shape (N, 3, 3)
        Triangles in window coordinates ``(x, y, depth)``.
    y : int
        The scan line (pixel row).
    width : int
        Image width, at least 1.

    Returns
    -------
    numpy.ndarray of int64, shape (K, 3)
        One row ``(start, end, triangle)`` per piece that holds pixels and
        is covered, from left to right: pixels ``start <= x < end`` show
        triangle ``triangle``. ``K`` may be 0.

    Raises
    ------
    ValueError
        If ``triangles`` has the wrong shape or values, or ``y`` or
        ``width`` is not a valid integer.

    Examples
    --------
    Triangle 1, nearer, covers the right part of triangle 0 on scan line 1;
    triangle 0's hidden right end still cuts triangle 1's span:

    >>> tris = [[[0.5, 0.5, 0.5], [6.5, 0.5, 0.5], [0.5, 6.5, 0.5]],
    ...         [[2.5, 0.5, 0.2], [7.5, 0.5, 0.2], [7.5, 6.5, 0.2]]]
    >>> scanline_spans(tris, 1, 8)
    array([[1, 3, 0],
           [3, 6, 1],
           [6, 8, 1]])
    """
    triangles = _check_triangles(triangles)
    y = check_int(y, "y")
    width = check_int(width, "width", low=1)
    flat = is_zero_area_triangle(triangles[:, 0, :2], triangles[:, 1, :2], triangles[:, 2, :2])
    tri, left, right = [], [], []
    for t in np.flatnonzero(~flat):
        table = edge_table(triangles[t, :, :2])
        active = (table.y_low <= y) & (y < table.y_high)
        if np.count_nonzero(active) == 2:  # the half-open rule: two edges or none
            x = np.sort(table.crossings(np.float64(y), active))
            tri.append(t)
            left.append(x[0])
            right.append(x[1])
    if not tri:
        return np.empty((0, 3), dtype=np.int64)
    return _line_pieces(triangles, np.array(tri), np.array(left), np.array(right), y, width)


def _line_pieces(
    triangles: np.ndarray,
    tri: np.ndarray,
    left: np.ndarray,
    right: np.ndarray,
    y: int,
    width: int,
) -> np.ndarray:
    """The covered pieces of scan line ``y`` as ``(start, end, winner)`` rows (K, 3) int64.

    ``tri`` are the triangles present on the line in increasing index order,
    ``left``/``right`` their spans. Every span end cuts the line; a piece with
    pixels goes to the nearest triangle spanning it at its middle (argmin
    takes the first of equal depths: ties go to the lower index, as GL_LESS
    keeps the first drawn).
    """
    events = np.unique(np.concatenate([left, right]))
    lo, hi = events[:-1], events[1:]
    start = np.clip(np.ceil(lo), 0, width).astype(np.int64)
    end = np.clip(np.ceil(hi), 0, width).astype(np.int64)
    keep = start < end
    lo, hi, start, end = lo[keep], hi[keep], start[keep], end[keep]
    present = (left[None, :] <= lo[:, None]) & (right[None, :] >= hi[:, None])
    middle = (lo + hi) / 2
    # One depth per piece and triangle, from the triangle's plane.
    depth = np.full(present.shape, np.inf)
    for k, t in enumerate(tri):
        verts = triangles[t]
        w = barycentric_weights(verts[0], verts[1], verts[2], middle, np.full_like(middle, y))
        depth[:, k] = np.where(present[:, k], mix(w, verts[:, 2:3])[:, 0], np.inf)
    covered = present.any(axis=1)
    winner = tri[np.argmin(depth, axis=1)]
    return np.column_stack([start, end, winner])[covered].astype(np.int64)


# --- Clipping against the near plane ---------------------------------------------


def clip_polygon_near(polygon: ArrayLike) -> np.ndarray:
    """Clip a convex polygon in clip space against the near plane ``z = -w`` (Sutherland–Hodgman).

    In the clip space of :func:`graphics.camera.perspective` (and of
    :func:`graphics.camera.orthographic`) a point is on the visible side of the
    near plane where its signed distance ``d = z + w`` is ``>= 0``; the plane
    itself is ``z = -w`` (for a perspective camera, points on it have ``w =
    near``). Clipping happens here, before the division by ``w``: a vertex
    behind the eye has ``w < 0``, and dividing by it would mirror it into the
    picture.

    One pass of Sutherland–Hodgman, edge by edge in the order ``(p[N-1], p[0]),
    (p[0], p[1]), ..., (p[N-2], p[N-1])``. For each edge ``(s, e)``:

    1. if ``d_s`` and ``d_e`` have strictly opposite signs (``d_s * d_e < 0``),
       emit the crossing ``s + t (e - s)`` with ``t = d_s / (d_s - d_e)``;
    2. then emit ``e`` if ``d_e >= 0``.

    Ties: a vertex on the plane (``d = 0``) is kept, and no crossing is made
    next to it, so no vertex appears twice. (That is ``d`` as computed: a
    vertex meant to lie on the plane that rounding left a hair behind it gets
    a crossing a hair away instead.) The result keeps the polygon's
    winding. Fewer than three vertices left is no polygon (the input only
    touches the plane, or lies behind it): the result is then empty.

    Parameters
    ----------
    polygon : array_like, shape (N, 4)
        The vertices ``(x, y, z, w)`` of a convex polygon, in order, N >= 3.

    Returns
    -------
    numpy.ndarray, shape (M, 4)
        The clipped polygon's vertices, M = 0 or M >= 3; M <= N + 1.

    Raises
    ------
    ValueError
        If ``polygon`` is not of shape (N, 4) with N >= 3, or not finite.

    See Also
    --------
    graphics.render.clip_near : the same cut for a whole triangle mesh at once, with
        shared edges cut at one point.

    Examples
    --------
    A triangle with one vertex behind the near plane (``z + w = -2 < 0``)
    becomes a quad: the cut on edge 2 → 0 (the first edge walked), vertices 0
    and 1, then the cut on edge 1 → 2, both halfway (``d = 2`` and ``-2``):

    >>> clip_polygon_near([[0, 0, 1, 1], [2, 0, 1, 1], [0, 2, -3, 1]])
    array([[ 0.,  1., -1.,  1.],
           [ 0.,  0.,  1.,  1.],
           [ 2.,  0.,  1.,  1.],
           [ 1.,  1., -1.,  1.]])
    >>> clip_polygon_near([[0, 0, -3, 1], [1, 0, -3, 1], [0, 1, -3, 1]]).shape
    (0, 4)
    """
    p = check_points(polygon, "polygon", 4)
    if len(p) < 3:
        raise ValueError(f"polygon must have at least 3 vertices; got {len(p)}")
    return _clip_rows(p, p[:, 2] + p[:, 3])


def _clip_rows(rows: np.ndarray, d: np.ndarray) -> np.ndarray:
    """One Sutherland–Hodgman pass over a polygon's rows, kept where the distance ``d >= 0``.

    Each row is blended as a whole, so attributes stored beside the position
    (any columns after the first four) are carried with the same ``t``.
    """
    s, ds = np.roll(rows, 1, axis=0), np.roll(d, 1)  # edge k runs from vertex k - 1 to k
    crosses = ds * d < 0
    t = np.where(crosses, ds / np.where(crosses, ds - d, 1.0), 0.0)
    crossing = s + t[:, None] * (rows - s)
    # Each edge emits (crossing if it crosses, end vertex if kept), in edge order.
    emitted = np.stack([crossing, rows], axis=1).reshape(-1, rows.shape[1])
    keep = np.stack([crosses, d >= 0], axis=1).reshape(-1)
    out = emitted[keep]
    return out if len(out) >= 3 else np.empty((0, rows.shape[1]))


def clip_triangle_near(clip: ArrayLike, values: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Clip one triangle against the near plane, carrying its corners' attributes along.

    The polygon is :func:`clip_polygon_near`'s, vertex for vertex. Every
    attribute of a vertex (a world position, a normal, texture coordinates, a
    colour) is blended exactly as its position is: a crossing ``s + t (e - s)``
    on edge ``(s, e)`` gets the values ``v_s + t (v_e - v_s)`` with the same
    ``t``. That is right in clip space, where the cut is made: clip
    coordinates are an affine function of the scene point, so a blend of
    clip coordinates is the same blend of the scene points (after the divide
    by ``w`` it would not be). The pieces to draw are the fan ``(0, i, i + 1)``
    of the polygon.

    Parameters
    ----------
    clip : array_like, shape (3, 4)
        The triangle's corners in clip space.
    values : array_like, shape (3, k)
        One row of attributes per corner, k >= 1.

    Returns
    -------
    polygon : numpy.ndarray, shape (M, 4)
        The clipped polygon, M = 0, 3 or 4.
    polygon_values : numpy.ndarray, shape (M, k)
        The attributes of its vertices.

    Raises
    ------
    ValueError
        If ``clip`` is not (3, 4) or ``values`` not (3, k), or either is not finite.

    Examples
    --------
    The triangle of :func:`clip_polygon_near`'s example, with texture
    coordinates: the cut halfway along edge 2 → 0 gets the ``uv`` halfway
    between those corners'.

    >>> polygon, uv = clip_triangle_near(
    ...     [[0, 0, 1, 1], [2, 0, 1, 1], [0, 2, -3, 1]], [[0, 0], [1, 0], [0, 1]]
    ... )
    >>> uv
    array([[0. , 0.5],
           [0. , 0. ],
           [1. , 0. ],
           [0.5, 0.5]])
    """
    c = check_array(clip, "clip", (3, 4))
    v = check_array(values, "values", (3, "k"))
    if v.shape[1] < 1:
        raise ValueError(f"values must have at least one column; got shape {v.shape}")
    rows = _clip_rows(np.hstack([c, v]), c[:, 2] + c[:, 3])
    return rows[:, :4], rows[:, 4:]
