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
from graphics.illumination import Light, Material, shade
from graphics.shading import face_normals, interpolate, vertex_normals
from graphics.textures import sample_bilinear

SHADINGS = ("flat", "gouraud", "phong")

# Square tiles of at most this many pixels a side: a big triangle is split into
# tiles so that no batch of candidate pixels is larger than needed.
_TILE = 32
# The candidate-pixel batch size (pixels x triangles) that bounds memory.
_BATCH = 1 << 20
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
    return _rasterize(tri, w, h)


def _rasterize(tri: np.ndarray, width: int, height: int) -> tuple[np.ndarray, ...]:
    x, y = tri[..., 0], tri[..., 1]
    # Twice the signed area; negative for triangles counter-clockwise on screen
    # (the window's y axis points down).
    area = (x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0]) - (x[:, 2] - x[:, 0]) * (y[:, 1] - y[:, 0])
    # Draw clockwise ones as if their last two vertices were swapped, so that
    # one inside test fits all; the weights are swapped back at the end.
    swapped = area > 0
    if swapped.any():
        order = np.where(swapped[:, None], [0, 2, 1], [0, 1, 2])
        tri = np.take_along_axis(tri, order[:, :, None], axis=1)

    x0 = np.maximum(np.ceil(_least(x)), 0)
    x1 = np.minimum(np.floor(_most(x)), width - 1)
    y0 = np.maximum(np.ceil(_least(y)), 0)
    y1 = np.minimum(np.floor(_most(y)), height - 1)
    live = np.flatnonzero((area != 0) & (x0 <= x1) & (y0 <= y1))
    jobs = _tiles(live, x0[live], x1[live], y0[live], y1[live])
    edges = _edges(tri)

    out_pixels, out_tri, out_f = [], [], []
    job_tri, jx0, jx1, jy0, jy1 = jobs
    if len(job_tri) == 0:
        return np.zeros((0, 2), np.int64), np.zeros(0, np.int64), np.zeros((0, 3))
    side_x = _SIDES[np.searchsorted(_SIDES, jx1 - jx0 + 1)]
    side_y = _SIDES[np.searchsorted(_SIDES, jy1 - jy0 + 1)]
    group = side_y * (_SIDES[-1] + 1) + side_x
    by_group = np.argsort(group, kind="stable")
    starts = np.flatnonzero(np.r_[True, np.diff(group[by_group]) != 0])
    for start, stop in zip(starts, np.r_[starts[1:], len(by_group)], strict=True):
        members = by_group[start:stop]
        gw, gh = int(side_x[members[0]]), int(side_y[members[0]])
        step = max(1, _BATCH // (gw * gh))
        for k in range(0, len(members), step):
            chosen = members[k : k + step]
            found = _cover(
                edges, job_tri[chosen], jx0[chosen], jx1[chosen], jy0[chosen], jy1[chosen], gw, gh
            )
            out_pixels.append(found[0])
            out_tri.append(found[1])
            out_f.append(found[2])
    pixels = np.concatenate(out_pixels)
    which = np.concatenate(out_tri)
    f = np.concatenate(out_f)
    bary = f / _row_sum(f)[:, None]
    if swapped.any():
        flip = swapped[which]
        bary[flip] = bary[flip][:, [0, 2, 1]]
    return pixels, which, bary


# numpy reduces a short last axis slowly; three columns are quicker by hand.
def _least(a: np.ndarray) -> np.ndarray:
    return np.minimum(np.minimum(a[:, 0], a[:, 1]), a[:, 2])


def _most(a: np.ndarray) -> np.ndarray:
    return np.maximum(np.maximum(a[:, 0], a[:, 1]), a[:, 2])


def _row_sum(a: np.ndarray) -> np.ndarray:
    return a[:, 0] + a[:, 1] + a[:, 2]


def _tiles(tri: np.ndarray, x0: np.ndarray, x1: np.ndarray, y0: np.ndarray, y1: np.ndarray):
    """Cut each bounding box into tiles of at most ``_TILE`` pixels a side."""
    nx = ((x1 - x0) // _TILE + 1).astype(np.int64)
    ny = ((y1 - y0) // _TILE + 1).astype(np.int64)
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


def _edges(tri: np.ndarray) -> tuple[np.ndarray, ...]:
    """Per triangle and edge: start point, direction and inside threshold.

    Edge ``i`` runs from vertex ``i + 1`` to ``i + 2`` and its function is
    positive on the side of vertex ``i`` (for a counter-clockwise triangle on
    screen). It is measured from the endpoint that comes first in (y, x)
    order, whichever end that is, so that two triangles sharing the edge get
    exactly opposite values (their directions are exact negatives, their
    start point the same). A pixel passes the edge when the function is at least
    the threshold: 0 on a top or left edge, else the smallest positive double,
    so that ``f >= threshold`` is ``f > 0`` there.
    """
    a = tri[:, [1, 2, 0]]
    b = tri[:, [2, 0, 1]]
    a_first = (a[..., 1] < b[..., 1]) | ((a[..., 1] == b[..., 1]) & (a[..., 0] < b[..., 0]))
    start = np.where(a_first[..., None], a, b)
    direction = b - a
    dx, dy = direction[..., 0], direction[..., 1]
    # Counter-clockwise on screen with y down, the left edges run downwards
    # and the top edges run right to left.
    top_left = (dy > 0) | ((dy == 0) & (dx < 0))
    threshold = np.where(top_left, 0.0, np.nextafter(0.0, 1.0))
    return start, direction, threshold


def _cover(edges, which, x0, x1, y0, y1, gw: int, gh: int) -> tuple[np.ndarray, ...]:
    """Fragments of the jobs ``which`` whose boxes fit a ``gh x gw`` grid."""
    start, direction, threshold = (e[which] for e in edges)
    px = (x0[:, None] + np.arange(gw)).astype(np.float64)  # (n, gw)
    py = (y0[:, None] + np.arange(gh)).astype(np.float64)  # (n, gh)
    inside = (px <= x1[:, None])[:, None, :] & (py <= y1[:, None])[:, :, None]
    values = []
    for i in range(3):
        sx, sy = start[:, i, 0:1], start[:, i, 1:2]
        ex, ey = direction[:, i, 0:1], direction[:, i, 1:2]
        f = (ey * (px - sx))[:, None, :] - (ex * (py - sy))[:, :, None]
        inside &= f >= threshold[:, i, None, None]
        values.append(f)
    job, iy, ix = np.nonzero(inside)
    pixels = np.stack([x0[job] + ix, y0[job] + iy], axis=1)
    f = np.stack([v[job, iy, ix] for v in values], axis=1)
    return pixels, which[job], f


# --- The pipeline --------------------------------------------------------------


@dataclasses.dataclass
class _Fragments:
    """The visible fragment of each covered pixel, and what shading needs."""

    pixel: np.ndarray  # (K,) linear index y * W + x
    face: np.ndarray  # (K,) index of the original face
    corners: np.ndarray  # (K, 3) vertex indices (into the clipped vertex list)
    weights: np.ndarray  # (K, 3) perspective-correct barycentric weights
    depth: np.ndarray  # (K,) window depth
    sources: np.ndarray  # see clip_near
    t: np.ndarray


def _corner_values(per_corner: np.ndarray, f: np.ndarray, frags: _Fragments) -> np.ndarray:
    """Per-face-corner values (F, 3, C) at the three vertices of each fragment's triangle.

    A vertex made by clipping blends two vertices of its parent face; their
    values are looked up at the parent's corners that hold them.
    """
    sources = frags.sources[frags.corners]  # (K, 3, 2) vertex indices
    t = frags.t[frags.corners][..., None]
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
    good = np.all(w[tri_faces] > 0, axis=1)
    tri_faces, parent = tri_faces[good], parent[good]
    safe_w = np.where(w > 0, w, 1.0)  # the others belong to no triangle left
    corners = viewport(clip[:, :3] / safe_w[:, None], width, height)[tri_faces]  # (T, 3, 3)
    x, y = corners[..., 0], corners[..., 1]
    area = (x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0]) - (x[:, 2] - x[:, 0]) * (y[:, 1] - y[:, 0])
    front = area < 0  # counter-clockwise on screen, whose y axis points down
    tri_faces, parent, corners = tri_faces[front], parent[front], corners[front]

    pixels, tri, bary = _rasterize(corners[..., :2], width, height)
    depth = np.einsum("kj,kj->k", bary, corners[tri, :, 2])
    pixel = pixels[:, 1] * width + pixels[:, 0]
    keep = depth <= 1.0  # beyond the far plane
    if not keep.all():
        pixel, tri, bary, depth = pixel[keep], tri[keep], bary[keep], depth[keep]
    win_at = _nearest(pixel, depth, parent[tri], width * height)
    if win_at is not None:
        pixel, tri, bary, depth = pixel[win_at], tri[win_at], bary[win_at], depth[win_at]

    inverse_w = 1.0 / safe_w[tri_faces[tri]]
    weights = bary * inverse_w
    weights /= _row_sum(weights)[:, None]
    return _Fragments(pixel, parent[tri], tri_faces[tri], weights, depth, sources, t)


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
    count = np.bincount(pixel, minlength=size)
    if len(count) == 0 or count.max() <= 1:
        return None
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
        ``uv``, a size is not a positive integer, ``model`` is not affine or
        ``view`` not invertible.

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
    image = np.broadcast_to(back, (h * w, 3)).copy()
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
        carried = _carry(per_vertex, frags.sources, frags.t)
        return interpolate(carried[frags.corners], frags.weights)

    def uv_at_fragments() -> np.ndarray:
        if coords.ndim == 2:
            return at_fragments(coords)
        per_corner = coords[:, ::-1] if np.linalg.det(model[:3, :3]) < 0 else coords
        return interpolate(_corner_values(per_corner, f, frags), frags.weights)

    if shading == "flat":
        # Light each visible face once, at its centroid.
        seen, back_index = np.unique(frags.face, return_inverse=True)
        centroids = world[f[seen]].mean(axis=1)
        lit = [shade(centroids, normals[seen], eye, lights, m)[back_index] for m in parts]
    elif shading == "gouraud":
        lit = [at_fragments(shade(world, normals, eye, lights, m)) for m in parts]
    else:
        both = at_fragments(np.concatenate([world, normals], axis=1))
        lit = [shade(both[:, :3], both[:, 3:], eye, lights, m) for m in parts]

    if tex is None:
        color = lit[0]
    else:
        texel = sample_bilinear(tex, uv_at_fragments())
        color = texel * lit[0] + lit[1]
    # Interpolated colours may stray past 1 by a rounding error.
    image[frags.pixel] = np.clip(color, 0.0, 1.0)
    return image.reshape(h, w, 3)
