"""Rendering: every stage of the pipeline, from a mesh to an RGB image.

:func:`render` draws a triangle mesh the way OpenGL's fixed pipeline does, in
the order of the lecture:

1. **Transform.** The model matrix takes the vertices to world space, where
   the lighting happens (normals are computed there, from the transformed
   vertices, so non-uniform scaling is handled). ``projection @ view @ model``
   takes them to clip space ``(x, y, z, w)``.
2. **Clip against the near plane** (:func:`clip_near`), in clip space where it
   is the plane ``z = -w``. A triangle crossing it is cut into one or two
   triangles; one wholly on the eye's side of it (or behind the eye) is
   dropped. After
   this every vertex has ``w > 0``, so the perspective divide is safe. The
   other planes need no clipping: the rasterizer only visits pixels inside the
   window, and fragments beyond the far plane (depth > 1) are discarded.
3. **Perspective divide and viewport** (:func:`viewport`): NDC ``(x, y, z)``
   to window ``(x, y, depth)`` with ``x = (x_ndc + 1) W / 2``,
   ``y = (1 - y_ndc) H / 2`` (:func:`graphics.camera.ndc_to_pixel`) and
   ``depth = (z_ndc + 1) / 2`` in [0, 1], smaller nearer.
4. **Back-face culling** by the sign of the window-space area: a face whose
   vertices appear clockwise on screen shows its back and is dropped. (This is
   the test on what is actually drawn, so it stays right after clipping and
   for any projection; for a perspective camera it agrees with
   :func:`graphics.shading.backface_mask`.)
5. **Rasterize** (:func:`rasterize`): every pixel centre inside a triangle
   becomes a fragment with its barycentric weights.
6. **Z-buffer**: per pixel the fragment of smallest depth wins.
7. **Shade** only the winning fragments (deferred shading), with
   :func:`graphics.illumination.shade`: ``"flat"`` lights each face once at its
   centroid with its face normal, ``"gouraud"`` lights the vertices and
   interpolates the colours, ``"phong"`` interpolates world positions and
   normals and lights every pixel. A texture multiplies the ambient, diffuse
   and emitted light; the specular highlight is added on top.

**Pixel centres.** The centre of pixel ``(x, y)`` is the window point
``(x, y)``, and window and NDC are related exactly as in
:func:`graphics.camera.pixel_to_ndc`: pixel ``(x, y)`` shows what lies at
NDC ``(2x / W - 1, 1 - 2y / H)``, the point :func:`graphics.picking.pick_ray`
shoots its ray through. So the image samples the NDC square at its left and
top edges but not at its right and bottom ones (a half-pixel shift against
the symmetric sampling OpenGL uses), and picking a pixel hits what is drawn
there.

**Interpolation is perspective-correct.** Barycentric weights found on the
screen are right for window depth, which is affine in screen space, but not
for the attributes (normals, positions, colours, ``uv``): those are weighted
by ``lambda_i / w_i`` and renormalized, as OpenGL does.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import numpy as np

from graphics._checks import (
    check_array,
    check_choice,
    check_faces,
    check_int,
    check_matrix,
    check_points,
    check_range,
    check_vector,
)
from graphics.camera import ndc_to_pixel
from graphics.illumination import Light, Material, _check_lighting, _dot3, _shade, _unit
from graphics.shading import face_normals, vertex_normals
from graphics.textures import sample_bilinear

SHADINGS = ("flat", "gouraud", "phong")

# Square tiles of at most this many pixels a side: a big triangle is split into
# tiles so that no batch of candidate pixels is larger than needed.
_TILE = 32
# The candidate-pixel batch size (pixels x triangles). Small, so that a
# batch's arrays (64 KiB each) stay in cache and are recycled by the memory
# allocator; big batches cost more in fresh pages from the system than they
# save in numpy calls.
_BATCH = 1 << 13
# Bounding-box sides are rounded up to one of these, so that triangles of similar
# size share one broadcast grid at a small waste.
_SIDES = np.array([1, 2, 3, 4, 6, 8, 12, 16, 24, 32])


# --- Viewport ----------------------------------------------------------------


def viewport(ndc: Any, width: int, height: int) -> np.ndarray:
    """Window coordinates ``(x, y, depth)`` of points in normalized device coordinates.

    ``x`` and ``y`` are :func:`graphics.camera.ndc_to_pixel`: ``x = (x_ndc + 1)
    W / 2``, ``y = (1 - y_ndc) H / 2`` (origin top-left, y down; pixel
    ``(x, y)`` has its centre at the point ``(x, y)``). ``depth = (z_ndc + 1) /
    2`` maps the near plane to 0 and the far plane to 1.

    Parameters
    ----------
    ndc : array_like, shape (N, 3)
        Points in NDC.
    width, height : int
        The window size in pixels, at least 1.

    Returns
    -------
    numpy.ndarray, shape (N, 3)
        Window ``x``, ``y`` and depth.

    Raises
    ------
    ValueError
        If ``ndc`` is not (N, 3) and finite, or a size is not a positive integer.

    Examples
    --------
    >>> viewport([[-1, 1, -1], [0, 0, 0], [1, -1, 1]], 100, 50)
    array([[  0. ,   0. ,   0. ],
           [ 50. ,  25. ,   0.5],
           [100. ,  50. ,   1. ]])
    """
    p = check_points(ndc, "ndc", 3)
    x, y = ndc_to_pixel(p[:, 0], p[:, 1], width, height)
    return np.stack([x, y, (p[:, 2] + 1.0) / 2.0], axis=1)


# --- Near-plane clipping -------------------------------------------------------


def clip_near(clip: Any, faces: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Cut triangles against the near plane ``z = -w`` of clip space.

    A vertex is kept when ``z + w >= 0``. A triangle with all three vertices
    kept stays as it is, one with none is dropped; one with a single kept
    vertex becomes the triangle (kept, cut, cut) and one with two becomes the
    quad (cut, kept, kept, cut) split into two triangles. The winding of each
    piece is the original's, so culling and normals are unaffected.

    The new vertices lie on the triangle's edges: new vertex ``m`` is
    ``(1 - t[m]) * p[a] + t[m] * p[b]`` with ``(a, b) = sources[m]``, which
    carries any per-vertex attribute along (interpolation in clip space is
    linear, so it is exact). Vertices ``0 .. V-1`` are the original ones
    (``a = b = m``, ``t = 0``). An edge shared by two triangles is cut at the
    same point in both, so no crack opens between them.

    Parameters
    ----------
    clip : array_like, shape (V, 4)
        Vertices in clip space.
    faces : array_like, shape (F, 3)
        Triangles as vertex indices.

    Returns
    -------
    faces : numpy.ndarray of int64, shape (T, 3)
        The triangles after clipping, indices into the ``V + M`` vertices.
    parent : numpy.ndarray of int64, shape (T,)
        For each, the index of the face it came from.
    sources : numpy.ndarray of int64, shape (V + M, 2)
        The two original vertices each vertex is blended from.
    t : numpy.ndarray, shape (V + M,)
        The blend weight of the second source.

    Raises
    ------
    ValueError
        If a shape is wrong or an index is out of range.

    Examples
    --------
    A triangle with one vertex behind the near plane (``z + w < 0``) becomes
    a quad, cut a third of the way along its two edges to that vertex:

    >>> clip = [[0, 0, 0, 1], [1, 0, 0, 1], [0, 0, -3, 1]]
    >>> faces, parent, sources, t = clip_near(clip, [[0, 1, 2]])
    >>> faces
    array([[3, 0, 1],
           [3, 1, 4]])
    >>> sources[3:], t[3:]
    (array([[0, 2],
           [1, 2]]), array([0.33333333, 0.33333333]))
    """
    c = check_points(clip, "clip", 4)
    f = check_faces(faces, len(c))
    return _clip_near(c, f)


def _clip_near(c: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, ...]:
    n = len(c)
    distance = c[:, 2] + c[:, 3]  # signed: >= 0 on the visible side of z = -w
    if np.all(distance >= 0):  # the usual case: nothing to cut
        identity = np.repeat(np.arange(n, dtype=np.int64)[:, None], 2, axis=1)
        return np.array(f, dtype=np.int64), np.arange(len(f), dtype=np.int64), identity, np.zeros(n)
    inside = distance[f] >= 0
    count = inside.sum(axis=1)
    whole = f[count == 3]
    parents = [np.flatnonzero(count == 3)]
    pieces = [whole]
    new_sources: list[np.ndarray] = []
    next_index = n

    def cut(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        # The cut of edge (a, b) is computed from its lower-numbered end, so the
        # two triangles sharing the edge get the very same point.
        nonlocal next_index
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        new_sources.append(np.stack([lo, hi], axis=1))
        index = next_index + np.arange(len(a))
        next_index += len(a)
        return index

    for kept, odd_inside in ((1, True), (2, False)):
        which = np.flatnonzero(count == kept)
        if len(which) == 0:
            continue
        # Rotate each triangle so that its odd vertex (the one kept, or the one
        # dropped) comes first; rotation keeps the winding.
        odd = np.argmax(inside[which] == odd_inside, axis=1)
        rolled = f[which[:, None], (odd[:, None] + np.arange(3)) % 3]
        v0, v1, v2 = rolled.T
        p = cut(v0, v1)  # on edge v0 -> v1
        q = cut(v0, v2)  # on edge v2 -> v0
        if kept == 1:
            pieces.append(np.stack([v0, p, q], axis=1))
            parents.append(which)
        else:
            pieces.append(np.stack([p, v1, v2], axis=1))
            pieces.append(np.stack([p, v2, q], axis=1))
            parents.extend([which, which])

    sources = np.concatenate([np.repeat(np.arange(n)[:, None], 2, axis=1), *new_sources]).astype(
        np.int64
    )
    lo, hi = sources[n:, 0], sources[n:, 1]
    t = np.zeros(len(sources))
    t[n:] = distance[lo] / (distance[lo] - distance[hi])
    return (
        np.concatenate(pieces).astype(np.int64).reshape(-1, 3),
        np.concatenate(parents).astype(np.int64),
        sources,
        t,
    )


def _carry(values: np.ndarray, sources: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Per-vertex values at the clipped vertices (see :func:`clip_near`)."""
    a, b = values[sources[:, 0]], values[sources[:, 1]]
    tt = t.reshape(-1, *([1] * (values.ndim - 1)))
    return a + tt * (b - a)


# --- Rasterization -----------------------------------------------------------


def rasterize(triangles: Any, width: int, height: int) -> tuple[np.ndarray, ...]:
    """Every pixel centre covered by each of a set of window-space triangles.

    Pixel ``(x, y)`` is covered when its centre, the point ``(x, y)``, is
    inside the triangle: all three edge functions are positive, or zero on a
    *top* or *left* edge (the top-left rule, Direct3D's and OpenGL's), so a
    pixel on an edge shared by two triangles is drawn by exactly one of them.
    Each edge function is evaluated from the edge's endpoints in one fixed
    order whichever triangle it belongs to, so the shared edge gives exactly
    opposite values in the two triangles and the rule is never undone by
    rounding. Triangles of either winding are drawn; zero-area ones cover
    nothing.

    All triangles are rasterized together with numpy: each triangle's bounding
    box (cut to the window, and into tiles of at most 32 x 32 for big ones) is
    a grid of candidate pixels; triangles with boxes of similar size share one
    broadcast grid, and the edge functions keep the candidates inside.

    Parameters
    ----------
    triangles : array_like, shape (T, 3, 2)
        Vertex ``(x, y)`` window coordinates of each triangle (y down).
    width, height : int
        The window size in pixels, at least 1.

    Returns
    -------
    pixels : numpy.ndarray of int64, shape (K, 2)
        ``(x, y)`` of each fragment, grouped by the size of the triangles'
        boxes rather than in any order useful to a caller.
    triangle : numpy.ndarray of int64, shape (K,)
        Which triangle it belongs to.
    bary : numpy.ndarray, shape (K, 3)
        Its barycentric weights (screen space) for the triangle's vertices.

    Raises
    ------
    ValueError
        If ``triangles`` is not (T, 3, 2) and finite, or a size is not a
        positive integer.

    Examples
    --------
    Two triangles tiling a 4 x 4 image along its diagonal: every pixel is
    drawn once. The pixels on the diagonal belong to triangle 0, for which it
    is a left edge; for triangle 1 it is a right edge.

    >>> square = [[[-0.5, -0.5], [3.5, 3.5], [3.5, -0.5]],
    ...           [[-0.5, -0.5], [-0.5, 3.5], [3.5, 3.5]]]
    >>> pixels, triangle, bary = rasterize(square, 4, 4)
    >>> owner = np.full((4, 4), -1)
    >>> owner[pixels[:, 1], pixels[:, 0]] = triangle
    >>> owner
    array([[0, 0, 0, 0],
           [1, 0, 0, 0],
           [1, 1, 0, 0],
           [1, 1, 1, 0]])
    >>> bary[0]  # pixel (0, 0): on edge 0-1, an eighth of the way along
    array([0.875, 0.125, 0.   ])
    """
    tri = check_array(triangles, "triangles", ("T", 3, 2))
    w = check_int(width, "width", low=1)
    h = check_int(height, "height", low=1)
    pixel, which, bary = _rasterize(tri[..., 0].T.copy(), tri[..., 1].T.copy(), w, h)
    py, px = np.divmod(pixel, w)
    return np.stack([px, py], axis=1), which, np.ascontiguousarray(bary.T)


# Inside the pipeline, per-triangle and per-fragment data are *component
# rows*: x of shape (3, T) holds the x of corner 0 of every triangle in row 0,
# and so on. Each row is one contiguous array, which numpy runs through far
# faster than the stride-3 columns of a (T, 3) array. Results are the same,
# bit for bit: every number is computed by the same operations in the same
# order as before.


def _twice_area(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Twice the signed window-space area of triangles (3, T); negative if counter-clockwise.

    (Counter-clockwise on screen, whose y axis points down.)
    """
    return (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0])


def _rasterize(
    x: np.ndarray, y: np.ndarray, width: int, height: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`rasterize` of corners given as component rows ``x``, ``y`` (3, T).

    Returns the fragments' pixels as linear indices ``y * width + x``, their
    triangles, and their barycentric weights as component rows (3, K).
    """
    area = _twice_area(x, y)
    # Draw clockwise ones as if their last two vertices were swapped, so that
    # one inside test fits all; the weights are swapped back at the end.
    swapped = area > 0
    any_swapped = bool(swapped.any())
    if any_swapped:
        x = np.where(swapped, x[[0, 2, 1]], x)
        y = np.where(swapped, y[[0, 2, 1]], y)

    x0 = np.maximum(np.ceil(_least(x)), 0)
    x1 = np.minimum(np.floor(_most(x)), width - 1)
    y0 = np.maximum(np.ceil(_least(y)), 0)
    y1 = np.minimum(np.floor(_most(y)), height - 1)
    live = np.flatnonzero((area != 0) & (x0 <= x1) & (y0 <= y1))
    job_tri, jx0, jx1, jy0, jy1 = _tiles(live, x0[live], x1[live], y0[live], y1[live])
    if len(job_tri) == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((3, 0))
    edges = _edges(x, y)

    side_x = _SIDES[np.searchsorted(_SIDES, jx1 - jx0 + 1)]
    side_y = _SIDES[np.searchsorted(_SIDES, jy1 - jy0 + 1)]
    group = side_y * (_SIDES[-1] + 1) + side_x
    by_group = np.argsort(group, kind="stable")
    # Jobs sorted by group once, so that each batch below is a slice, not a gather.
    jobs = np.take(np.stack([job_tri, jx0, jx1, jy0, jy1]), by_group, axis=1)
    side_x, side_y = side_x[by_group], side_y[by_group]
    starts = np.flatnonzero(np.r_[True, np.diff(group[by_group]) != 0])
    found = []
    for start, stop in zip(starts, np.r_[starts[1:], len(by_group)], strict=True):
        gw, gh = int(side_x[start]), int(side_y[start])
        step = max(1, _BATCH // (gw * gh))
        for k in range(start, stop, step):
            found.append(_cover(edges, *jobs[:, k : min(k + step, stop)], gw, gh, width))
    pixel, which, f = (np.concatenate(part, axis=-1) for part in zip(*found, strict=True))
    bary = f
    bary /= f[0] + f[1] + f[2]
    if any_swapped:
        flip = swapped[which]
        bary[1], bary[2] = np.where(flip, bary[2], bary[1]), np.where(flip, bary[1], bary[2])
    return pixel, which, bary


def _least(a: np.ndarray) -> np.ndarray:
    return np.minimum(np.minimum(a[0], a[1]), a[2])


def _most(a: np.ndarray) -> np.ndarray:
    return np.maximum(np.maximum(a[0], a[1]), a[2])


def _tiles(tri: np.ndarray, x0: np.ndarray, x1: np.ndarray, y0: np.ndarray, y1: np.ndarray):
    """Cut each bounding box into tiles of at most ``_TILE`` pixels a side."""
    nx = ((x1 - x0) // _TILE + 1).astype(np.int64)
    ny = ((y1 - y0) // _TILE + 1).astype(np.int64)
    if np.all(nx == 1) and np.all(ny == 1):  # no big triangle: each box is one tile
        return (tri, *(a.astype(np.int64) for a in (x0, x1, y0, y1)))
    per = nx * ny
    owner = np.repeat(np.arange(len(tri)), per)
    # Position of each tile within its own box, counted row by row.
    rank = np.arange(per.sum()) - np.repeat(np.cumsum(per) - per, per)
    tx, ty = rank % nx[owner], rank // nx[owner]
    jx0 = x0[owner] + tx * _TILE
    jy0 = y0[owner] + ty * _TILE
    jx1 = np.minimum(jx0 + _TILE - 1, x1[owner])
    jy1 = np.minimum(jy0 + _TILE - 1, y1[owner])
    as_int = [a.astype(np.int64) for a in (jx0, jx1, jy0, jy1)]
    return (tri[owner], *as_int)


def _edges(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Per edge and triangle, rows (3, T): start point, direction and inside threshold.

    Edge ``i`` runs from vertex ``i + 1`` to ``i + 2`` and its function is
    positive on the side of vertex ``i`` (for a counter-clockwise triangle on
    screen). It is measured from the endpoint that comes first in (y, x)
    order, whichever end that is, so that two triangles sharing the edge get
    exactly opposite values (their directions are exact negatives, their
    start point the same). A pixel passes the edge when the function is at least
    the threshold: 0 on a top or left edge, else the smallest positive double,
    so that ``f >= threshold`` is ``f > 0`` there.
    """
    ax, ay = x[[1, 2, 0]], y[[1, 2, 0]]
    bx, by = x[[2, 0, 1]], y[[2, 0, 1]]
    a_first = (ay < by) | ((ay == by) & (ax < bx))
    start_x, start_y = np.where(a_first, ax, bx), np.where(a_first, ay, by)
    dx, dy = bx - ax, by - ay
    # Counter-clockwise on screen with y down, the left edges run downwards
    # and the top edges run right to left.
    top_left = (dy > 0) | ((dy == 0) & (dx < 0))
    threshold = np.where(top_left, 0.0, np.nextafter(0.0, 1.0))
    # One (5, 3, T) array, so that a batch of jobs gathers all five at once.
    return np.stack([start_x, start_y, dx, dy, threshold])


def _cover(
    edges: np.ndarray, which, x0, x1, y0, y1, gw: int, gh: int, width: int
) -> tuple[np.ndarray, ...]:
    """Fragments of the jobs ``which`` whose boxes fit a ``gh x gw`` grid.

    Returns the linear pixel index ``y * width + x`` and triangle of each, and
    the three edge functions as rows (3, k); job by job, and row by row
    within each.
    """
    n = len(which)
    start_x, start_y, dx, dy, threshold = np.take(edges, which, axis=2)  # each (3, n)
    # The grid is laid out (gh, gw, n), jobs last: every numpy loop then runs
    # over the many jobs rather than over the few pixels of a box side.
    px = (x0 + np.arange(gw)[:, None]).astype(np.float64)  # (gw, n)
    py = (y0 + np.arange(gh)[:, None]).astype(np.float64)  # (gh, n)
    # The grid is rounded up from the box: its extra columns and rows are
    # made NaN, which fails every comparison below, so no box mask is needed.
    px[px > x1] = np.nan
    py[py > y1] = np.nan
    # The edge function is separable: a column term minus a row term (the
    # three edges' at once), broadcast to the grid by one subtraction each.
    columns = dy[:, None, :] * (px - start_x[:, None, :])  # (3, gw, n)
    rows = dx[:, None, :] * (py - start_y[:, None, :])  # (3, gh, n)
    inside = None
    values = []
    for i in range(3):
        f = columns[i][None, :, :] - rows[i][:, None, :]
        passed = f >= threshold[i]
        if inside is None:
            inside = passed
        else:
            inside &= passed
        values.append(f.reshape(-1))
    # Listed job by job, row by row, as rasterize() has always listed them.
    hits = np.flatnonzero(inside.transpose(2, 0, 1))
    job, cell = np.divmod(hits, gh * gw)
    at = cell * n + job  # the same cells in the (gh, gw, n) layout
    # Pixel index: the job's corner plus the cell's offset, y * width + x.
    iy, ix = np.divmod(np.arange(gh * gw), gw)
    pixel = (y0 * width + x0)[job] + (iy * width + ix)[cell]
    return pixel, which[job], np.stack([v[at] for v in values])


# --- The pipeline --------------------------------------------------------------


@dataclasses.dataclass
class _Fragments:
    """The visible fragment of each covered pixel, and what shading needs."""

    pixel: np.ndarray  # (K,) linear index y * W + x
    face: np.ndarray  # (K,) index of the original face
    corners: np.ndarray  # (3, K) vertex indices (into the clipped vertex list)
    weights: np.ndarray  # (3, K) perspective-correct barycentric weights
    depth: np.ndarray  # (K,) window depth
    sources: np.ndarray  # see clip_near
    t: np.ndarray


def _corner_values(per_corner: np.ndarray, f: np.ndarray, frags: _Fragments) -> np.ndarray:
    """Per-face-corner values (F, 3, C) at the three vertices of each fragment's triangle.

    A vertex made by clipping blends two vertices of its parent face; their
    values are looked up at the parent's corners that hold them.
    """
    corners = frags.corners.T
    sources = frags.sources[corners]  # (K, 3, 2) vertex indices
    t = frags.t[corners][..., None]
    face = frags.face
    slot = np.argmax(f[face][:, None, None, :] == sources[..., None], axis=-1)  # (K, 3, 2)
    values = per_corner[face[:, None, None], slot]  # (K, 3, 2, C)
    return values[:, :, 0] + t * (values[:, :, 1] - values[:, :, 0])


def _vertex_normals(world: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Angle-weighted vertex normals; a vertex in no face (never drawn) gets ``+z``."""
    if np.bincount(f.ravel(), minlength=len(world)).all():
        return vertex_normals(world, f)
    used, inverse = np.unique(f, return_inverse=True)
    normals = np.zeros_like(world)
    normals[:, 2] = 1.0
    if len(used):
        normals[used] = vertex_normals(world[used], inverse.reshape(f.shape))
    return normals


def _check_transform(model: Any, view: Any, projection: Any) -> tuple[np.ndarray, ...]:
    return (
        check_matrix(model, "model", 4),
        check_matrix(view, "view", 4),
        check_matrix(projection, "projection", 4),
    )


def _visible(
    world: np.ndarray,
    faces: np.ndarray,
    view: np.ndarray,
    projection: np.ndarray,
    width: int,
    height: int,
) -> _Fragments:
    """Stages 1 to 6: from world-space vertices to the nearest fragment per pixel."""
    clip = np.concatenate([world, np.ones((len(world), 1))], axis=1) @ (projection @ view).T
    tri_faces, parent, sources, t = _clip_near(clip, faces)
    if len(sources) > len(clip):
        clip = _carry(clip, sources, t)
    # Near clipping leaves w >= near > 0 for a perspective camera; a projection
    # that still yields w <= 0 (not a camera) has nothing drawable there.
    w = clip[:, 3]
    if not np.all(w > 0):
        good = np.all(w[tri_faces] > 0, axis=1)
        tri_faces, parent = tri_faces[good], parent[good]
    safe_w = np.where(w > 0, w, 1.0)  # the others belong to no triangle left
    window = viewport(clip[:, :3] / safe_w[:, None], width, height)
    # Per-triangle data from here on are component rows (see _twice_area).
    corners = np.ascontiguousarray(tri_faces.T)  # (3, T) vertex indices
    x, y = window[:, 0][corners], window[:, 1][corners]
    front = _twice_area(x, y) < 0  # counter-clockwise on screen
    corners, parent = corners[:, front], parent[front]

    pixel, tri, bary = _rasterize(x[:, front], y[:, front], width, height)
    # (np.take along an axis gathers far faster than fancy indexing does.)
    corners = np.take(corners, tri, axis=1)  # (3, K): the fragments' triangles from here on
    depth = _dot3(bary, window[:, 2][corners])
    face = parent[tri]
    keep = depth <= 1.0  # beyond the far plane
    if not keep.all():
        pixel, face, corners, bary, depth = _select(
            np.flatnonzero(keep), pixel, face, corners, bary, depth
        )
    win_at = _nearest(pixel, depth, face, width * height)
    if win_at is not None:
        pixel, face, corners, bary, depth = _select(win_at, pixel, face, corners, bary, depth)

    weights = bary  # no longer needed: reused in place
    inverse_w = 1.0 / safe_w
    for j in range(3):
        weights[j] *= inverse_w[corners[j]]
    weights /= weights[0] + weights[1] + weights[2]
    return _Fragments(pixel, face, corners, weights, depth, sources, t)


def _select(which: np.ndarray, *arrays: np.ndarray) -> list[np.ndarray]:
    """The fragments ``which`` (indices) of per-fragment arrays, (K,) or rows (3, K)."""
    return [np.take(a, which, axis=-1) for a in arrays]


def _nearest(
    pixel: np.ndarray, depth: np.ndarray, face: np.ndarray, size: int
) -> np.ndarray | None:
    """Indices of the fragments that pass the depth test, one per covered pixel.

    ``None`` when no pixel is covered twice, so that all of them pass.

    The z-buffer as a sort: per pixel the smallest depth wins and, on a tie,
    the lower face index, which is what drawing the faces in order with
    ``GL_LESS`` keeps. Only pixels covered more than once need sorting; on a
    closed mesh after culling that is a small fraction.
    """
    # A closed mesh after culling covers each pixel once or not at all: a
    # mask of the pixels hit finds that with less memory than a count would.
    hit = np.zeros(size, dtype=bool)
    hit[pixel] = True
    if np.count_nonzero(hit) == len(pixel):
        return None
    count = np.bincount(pixel, minlength=size)
    contested = count[pixel] > 1
    alone = np.flatnonzero(~contested)
    rivals = np.flatnonzero(contested)
    order = rivals[np.lexsort((face[rivals], depth[rivals], pixel[rivals]))]
    first = np.ones(len(order), dtype=bool)
    first[1:] = pixel[order][1:] != pixel[order][:-1]
    return np.concatenate([alone, order[first]])


def face_buffer(
    vertices: Any,
    faces: Any,
    *,
    model: Any,
    view: Any,
    projection: Any,
    width: int,
    height: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Which face is seen at each pixel, and its depth: :func:`render` without shading.

    The same transform, clipping, culling, rasterization and depth test as
    :func:`render`, so the faces it reports are the ones :func:`render` colours
    (an "item buffer", handy for picking and for testing the shading).

    Parameters
    ----------
    vertices : array_like, shape (V, 3)
        Vertex positions, model space.
    faces : array_like, shape (F, 3)
        Triangles as vertex indices, counter-clockwise seen from the front.
    model, view, projection : array_like, shape (4, 4)
        Model, view and projection matrices.
    width, height : int
        The image size in pixels, at least 1.

    Returns
    -------
    face : numpy.ndarray of int64, shape (height, width)
        Index of the visible face, ``-1`` where none is.
    depth : numpy.ndarray, shape (height, width)
        Window depth in [0, 1] of the visible point, ``inf`` where none is.

    Raises
    ------
    ValueError
        If a shape is wrong, an index is out of range or a size is not a
        positive integer.

    Examples
    --------
    A square seen straight on, spanning window x and y from 1 to 3 in a
    4 x 4 image: the pixels on its right and bottom edges are not its own
    (the top-left rule), and the diagonal pixel (2, 2) goes to face 0.

    >>> from graphics.camera import look_at, perspective
    >>> square = [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]
    >>> view = look_at([0, 0, 4], [0, 0, 0], [0, 1, 0])
    >>> projection = perspective(2 * np.arctan(0.5), 1.0, 1.0, 10.0)
    >>> face, depth = face_buffer(square, [[0, 1, 2], [0, 2, 3]], model=np.eye(4),
    ...                           view=view, projection=projection, width=4, height=4)
    >>> face
    array([[-1, -1, -1, -1],
           [-1,  1,  1, -1],
           [-1,  1,  0, -1],
           [-1, -1, -1, -1]])
    """
    v = check_points(vertices, "vertices", 3)
    f = check_faces(faces, len(v))
    model, view, projection = _check_transform(model, view, projection)
    w = check_int(width, "width", low=1)
    h = check_int(height, "height", low=1)
    world, f = _to_world(v, f, model)
    frags = _visible(world, f, view, projection, w, h)
    face = np.full(h * w, -1, dtype=np.int64)
    depth = np.full(h * w, np.inf)
    face[frags.pixel] = frags.face
    depth[frags.pixel] = frags.depth
    return face.reshape(h, w), depth.reshape(h, w)


def _to_world(v: np.ndarray, f: np.ndarray, model: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World-space vertices; faces reversed if the model matrix mirrors.

    A mirror turns counter-clockwise into clockwise, so an outward-facing mesh
    would be drawn inside out; reversing the faces keeps "front" the outside.
    """
    if model[3, :3].any() or model[3, 3] != 1.0:
        raise ValueError(f"model must be affine (last row 0, 0, 0, 1); got {model[3].tolist()}")
    world = v @ model[:3, :3].T + model[:3, 3]
    if np.linalg.det(model[:3, :3]) < 0:
        f = f[:, ::-1]
    return world, f


def render(
    vertices: Any,
    faces: Any,
    *,
    model: Any,
    view: Any,
    projection: Any,
    width: int,
    height: int,
    lights: Light | Sequence[Light],
    material: Material,
    shading: str = "phong",
    texture: Any = None,
    uv: Any = None,
    background: Any = (0.0, 0.0, 0.0),
) -> np.ndarray:
    """Draw a lit triangle mesh: transform, clip, cull, z-buffer, shade.

    The stages are those of the module's description: model to world (for
    lighting) and to clip space, clipping against the near plane, perspective
    divide and viewport (pixel ``(x, y)`` shows NDC ``(2x / W - 1, 1 - 2y /
    H)``, as :func:`graphics.camera.pixel_to_ndc`), back faces culled by their
    clockwise winding on screen, rasterization with the top-left rule, the
    z-buffer (smaller depth wins; on equal depth the lower face index), then
    deferred shading of the visible pixels only, with
    :func:`graphics.illumination.shade` and perspective-correct interpolation.
    Normals come from :func:`graphics.shading.face_normals` (flat) and
    :func:`graphics.shading.vertex_normals` with angle weighting (Gouraud,
    Phong), computed on the world-space mesh. The eye, for the specular term,
    is the origin of the camera: ``inverse(view) @ (0, 0, 0, 1)``.

    Parameters
    ----------
    vertices : array_like, shape (V, 3)
        Vertex positions, model space.
    faces : array_like, shape (F, 3)
        Triangles as vertex indices, counter-clockwise seen from the front
        (outside). A mirroring model matrix (negative determinant) is allowed:
        the faces are reversed so the outside stays the front.
    model : array_like, shape (4, 4)
        Model to world, affine.
    view : array_like, shape (4, 4)
        World to eye, e.g. :func:`graphics.camera.look_at`; invertible.
    projection : array_like, shape (4, 4)
        Eye to clip space, e.g. :func:`graphics.camera.perspective`.
    width, height : int
        The image size in pixels, at least 1.
    lights : Light or sequence of Light
        Point lights, world space.
    material : Material
        The surface's material, the same for the whole mesh.
    shading : {"flat", "gouraud", "phong"}, optional
        One colour per face (lit at its centroid), colours interpolated from
        the vertices, or normals and positions interpolated and lit per pixel.
    texture : array_like, shape (h, w, 3), optional
        RGB in [0, 1], sampled bilinearly (repeat) at the interpolated ``uv``;
        it multiplies the ambient, diffuse and emitted light, and the
        specular light is added on top.
    uv : array_like, shape (V, 2) or (F, 3, 2), optional
        Texture coordinates per vertex, or per face corner (for a seam, where
        one vertex has a different ``u`` in the faces on either side; see
        :func:`graphics.meshes.seamless_uv`); required with ``texture``.
    background : array_like, shape (3,), optional
        RGB of pixels no face covers; black by default.

    Returns
    -------
    numpy.ndarray, shape (height, width, 3)
        The RGB image in [0, 1], indexed ``[y, x]`` with row 0 at the top.

    Raises
    ------
    ValueError
        If a shape is wrong, an index is out of range, a face has zero area
        (it has no normal), ``shading`` is unknown, ``texture`` comes without
        ``uv``, a size is not a positive integer, ``model`` is not affine,
        ``view`` not invertible, or ``lights`` / ``material`` are of the wrong
        kind (checked before anything is drawn, so also when nothing is
        visible).

    Examples
    --------
    The square of :func:`face_buffer` under an ambient-only light of intensity
    1: its pixels get the material's ``ka`` (0.2 by default).

    >>> from graphics.camera import look_at, perspective
    >>> from graphics.illumination import Light, Material
    >>> square = [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]
    >>> view = look_at([0, 0, 4], [0, 0, 0], [0, 1, 0])
    >>> projection = perspective(2 * np.arctan(0.5), 1.0, 1.0, 10.0)
    >>> image = render(square, [[0, 1, 2], [0, 2, 3]], model=np.eye(4), view=view,
    ...                projection=projection, width=4, height=4,
    ...                lights=Light([0, 0, 4], ambient=1.0, diffuse=0.0, specular=0.0),
    ...                material=Material(), shading="flat")
    >>> image[..., 0]
    array([[0. , 0. , 0. , 0. ],
           [0. , 0.2, 0.2, 0. ],
           [0. , 0.2, 0.2, 0. ],
           [0. , 0. , 0. , 0. ]])
    """
    v = check_points(vertices, "vertices", 3)
    f = check_faces(faces, len(v))
    model, view, projection = _check_transform(model, view, projection)
    w = check_int(width, "width", low=1)
    h = check_int(height, "height", low=1)
    check_choice(shading, "shading", SHADINGS)
    checked_lights = _check_lighting(lights, material)
    if texture is not None and uv is None:
        raise ValueError("uv must be given with texture, shape (V, 2); got None")
    tex = None
    if texture is not None:
        tex = check_range(check_array(texture, "texture", ("h", "w", 3)), "texture", 0.0, 1.0)
        if tex.shape[0] == 0 or tex.shape[1] == 0:
            raise ValueError(f"texture must have at least one texel; got shape {tex.shape}")
    coords = None if uv is None else check_array(uv, "uv", [(len(v), 2), (len(f), 3, 2)])
    back = check_range(check_vector(background, "background", 3), "background", 0.0, 1.0)
    if abs(np.linalg.det(view)) < 1e-12:
        raise ValueError("view must be invertible; got a singular matrix")

    world, f = _to_world(v, f, model)
    # Normals first: a zero-area face has none and raises, even if unseen.
    normals = face_normals(world, f) if shading == "flat" else _vertex_normals(world, f)
    eye = np.linalg.solve(view, [0.0, 0.0, 0.0, 1.0])
    eye = eye[:3] / eye[3]
    frags = _visible(world, f, view, projection, w, h)
    # np.zeros gets memory the system has zeroed already, so the usual black
    # background costs no pass over the image.
    image = np.zeros((h * w, 3))
    if back.any():
        image[:] = back
    if len(frags.pixel) == 0:
        return image.reshape(h, w, 3)

    # Without a texture one shade() call lights everything; with one, the
    # specular part is lit separately so that the texture does not tint it.
    if tex is None:
        parts = [material]
    else:
        parts = [
            dataclasses.replace(material, ks=0.0),
            dataclasses.replace(material, ka=0.0, kd=0.0, ke=0.0),
        ]

    def at_fragments(per_vertex: np.ndarray) -> np.ndarray:
        """Per-vertex values (V, C) interpolated at the fragments, as rows (C, K)."""
        return _blend_rows(_vertex_rows(per_vertex, frags), frags.corners, frags.weights)

    def uv_at_fragments() -> np.ndarray:
        if coords.ndim == 2:
            return at_fragments(coords).T
        per_corner = coords[:, ::-1] if np.linalg.det(model[:3, :3]) < 0 else coords
        values = _corner_values(per_corner, f, frags)  # (K, 3, 2)
        return _blend(frags.weights[:, :, None], values[:, 0], values[:, 1], values[:, 2])

    # Light as graphics.illumination.shade does, on component rows (3, N), and
    # with its checks made once here rather than on every call.
    def lighting(points: np.ndarray, normals: np.ndarray) -> list[np.ndarray]:
        unit = _unit(normals, "normals")
        return [_shade(points, unit, eye, checked_lights, m) for m in parts]

    if shading == "flat":
        # Light each visible face once, at its centroid.
        seen, back_index = np.unique(frags.face, return_inverse=True)
        centroids = world[f[seen]].mean(axis=1)
        at_faces = lighting(centroids.T.copy(), normals[seen].T.copy())
        lit = [colours[:, back_index] for colours in at_faces]
    elif shading == "gouraud":
        at_vertices = lighting(world.T.copy(), normals.T.copy())
        lit = [at_fragments(colours.T) for colours in at_vertices]
    else:
        table = _vertex_rows(np.concatenate([world, normals], axis=1), frags)
        lit = _phong(table, frags, eye, checked_lights, parts)

    if tex is None:
        color = lit[0]
    else:
        texel = sample_bilinear(tex, uv_at_fragments())
        color = texel.T * lit[0] + lit[1]
    # Interpolated colours may stray past 1 by a rounding error.
    image[frags.pixel] = np.clip(color, 0.0, 1.0, out=color).T
    return image.reshape(h, w, 3)


def _vertex_rows(per_vertex: np.ndarray, frags: _Fragments) -> np.ndarray:
    """Per-vertex values (V, C) as rows (C, V + M), with the vertices clipping made."""
    n = len(per_vertex)
    if len(frags.sources) > n:
        made = _carry(per_vertex, frags.sources[n:], frags.t[n:])
        per_vertex = np.concatenate([per_vertex, made])
    return np.ascontiguousarray(per_vertex.T)


# Fragments interpolated and lit per chunk in Phong shading: the chunk's
# positions and normals, (6, _CHUNK), and the lighting's temporaries stay in
# cache, and no fresh memory is needed for arrays over every fragment.
_CHUNK = 2**13


def _phong(
    table: np.ndarray,
    frags: _Fragments,
    eye: np.ndarray,
    lights: list[Light],
    parts: list[Material],
) -> list[np.ndarray]:
    """Per-pixel lighting, (3, K) for each of ``parts``, from positions and normals (6, V)."""
    count = len(frags.pixel)
    try:
        lit = [np.empty((3, count)) for _ in parts]
        for start in range(0, count, _CHUNK):
            rows = slice(start, start + _CHUNK)
            both = _blend_rows(table, frags.corners[:, rows], frags.weights[:, rows])
            unit = _unit(both[3:], "normals")
            for out, part in zip(lit, parts, strict=True):
                out[:, rows] = _shade(both[:3], unit, eye, lights, part)
        return lit
    except ValueError:
        pass
    # Raise what shade() over all the fragments at once raises: its checks in
    # its order, and the index of the bad one among all.
    both = _blend_rows(table, frags.corners, frags.weights)
    unit = _unit(both[3:], "normals")
    return [_shade(both[:3], unit, eye, lights, part) for part in parts]


def _blend(weights: np.ndarray, v0: Any, v1: Any, v2: Any) -> np.ndarray:
    """``weights[0] v0 + weights[1] v1 + weights[2] v2``, summed in that order.

    The order of :func:`graphics.shading.interpolate`, so the values are its own.
    """
    return weights[0] * v0 + weights[1] * v1 + weights[2] * v2


def _blend_rows(table: np.ndarray, corners: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Rows (C, V) of per-vertex values blended at fragments with corners and weights (3, K).

    :func:`_blend`, gathering and accumulating one corner at a time in place
    to keep the (C, K) temporaries few.
    """
    out = np.take(table, corners[0], axis=1)
    out *= weights[0]
    term = np.empty_like(out)
    for j in (1, 2):
        np.take(table, corners[j], axis=1, out=term)
        term *= weights[j]
        out += term
    return out
