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
5. **Rasterize** (:func:`graphics.rasterization.fill_triangles_rows`, the
   vectorized :func:`graphics.rasterization.fill_triangle`): every pixel
   centre inside a triangle becomes a fragment.
6. **Z-buffer**: per pixel the fragment of smallest depth wins. Window depth
   is affine on the screen, so a fragment's depth is its triangle's *depth
   plane* (its depth at one corner and its gradient) at the pixel. It is
   found only where it decides something: at pixels covered more than once,
   and in triangles that reach past the far plane, whose fragments beyond it
   (depth > 1) are discarded. (A closed mesh after culling covers most
   pixels once.)
7. **Shade** only the winning fragments (deferred shading), a few thousand
   at a time, with :func:`graphics.illumination.light_rows`
   (:func:`graphics.illumination.shade` on component rows, the arguments
   checked once for all the chunks): ``"flat"`` lights
   each face once at its centroid with its face normal, ``"gouraud"`` lights
   the vertices and interpolates the colours, ``"phong"`` interpolates world
   positions and normals and lights every pixel. An attribute is
   interpolated from its triangle's *plane* on the screen: its value at one
   corner and its gradient, the steps the scan-line algorithm adds per pixel
   along a span and per scan line, so a fragment's value is found from its
   offset to that corner without stepping. A texture multiplies the
   ambient, diffuse and emitted light; the specular highlight is added on
   top.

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
for the attributes (normals, positions, colours, ``uv``): for those
``value / w`` and ``1 / w`` are interpolated on the screen and divided,
which is weighting by ``lambda_i / w_i`` and renormalizing, as OpenGL does.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Sequence

import numpy as np
from numpy.typing import ArrayLike

from graphics._checks import (
    check_array,
    check_choice,
    check_faces,
    check_int,
    check_invertible,
    check_matrix,
    check_points,
    check_range,
    check_vector,
    is_zero_area,
)
from graphics._geometry import cross_columns, dot_columns, twice_area
from graphics.camera import ndc_to_pixel
from graphics.illumination import Light, Material, check_lighting, light_rows, shade_rows
from graphics.rasterization import fill_triangles_rows
from graphics.shading import face_normals, vertex_normals
from graphics.textures import sample_bilinear

__all__ = [
    "SHADINGS",
    "viewport",
    "clip_near",
    "face_buffer",
    "render",
]

SHADINGS = ("flat", "gouraud", "phong")

# --- Viewport ----------------------------------------------------------------


def viewport(ndc: ArrayLike, width: int, height: int) -> np.ndarray:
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


def clip_near(
    clip: ArrayLike, faces: ArrayLike
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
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

    See Also
    --------
    graphics.visibility.clip_polygon_near : the same cut for one convex polygon, by
        Sutherland–Hodgman (what notebook 10 grades); a triangle's pieces here are a fan
        of its polygon there.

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


# --- The pipeline --------------------------------------------------------------


@dataclasses.dataclass
class _Triangles:
    """The triangles drawn, after clipping and culling, as component rows."""

    corners: np.ndarray  # (3, T) vertex indices, into the clipped vertex list
    face: np.ndarray  # (T,) index of the original face
    inverse_w: np.ndarray  # (3, T) 1 / w of the corners
    depth: np.ndarray  # (3, T) window depth of the corners
    gradients: np.ndarray  # (6, T) what makes a plane over each (see _gradients)
    sources: np.ndarray  # see clip_near
    t: np.ndarray


@dataclasses.dataclass
class _Fragments:
    """The visible fragment of each covered pixel."""

    pixel: np.ndarray  # (K,) linear index y * W + x (int32 where it fits: less memory held)
    triangle: np.ndarray  # (K,) index into the _Triangles


def _vertex_normals(world: np.ndarray, f: np.ndarray, triangles: _Triangles) -> np.ndarray:
    """Angle-weighted vertex normals of the vertices the drawn triangles use.

    A vertex's normal comes from the faces around it, so only those faces
    are summed (on a closed mesh about half of them are in front): the
    normals of the vertices drawn are the same as over the whole mesh, to
    the bit, since :func:`graphics.shading.vertex_normals` sums each
    vertex's faces in their order. The other vertices get ``+z`` (never
    used). Should the faces kept make some other vertex's normals cancel, the
    whole mesh decides instead.
    """
    n = len(world)
    drawn = np.zeros(n, dtype=bool)
    corners = triangles.corners
    # A vertex made by clipping blends two of the mesh's vertices (clip_near).
    drawn[corners if len(triangles.sources) == n else triangles.sources[corners]] = True
    rows = np.ascontiguousarray(f.T)
    around = f[np.flatnonzero(drawn[rows[0]] | drawn[rows[1]] | drawn[rows[2]])]
    used = np.zeros(n, dtype=bool)
    used[around] = True
    normals = np.zeros_like(world)
    normals[:, 2] = 1.0
    if not len(around):
        return normals
    try:
        if used.all():
            return vertex_normals(world, around)
        renumbered = np.cumsum(used) - 1
        normals[used] = vertex_normals(world[used], renumbered[around])
    except ValueError:
        return _all_vertex_normals(world, f)
    return normals


def _all_vertex_normals(world: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Angle-weighted vertex normals; a vertex in no face (never drawn) gets ``+z``."""
    if np.bincount(f.ravel(), minlength=len(world)).all():
        return vertex_normals(world, f)
    used, inverse = np.unique(f, return_inverse=True)
    normals = np.zeros_like(world)
    normals[:, 2] = 1.0
    if len(used):
        normals[used] = vertex_normals(world[used], inverse.reshape(f.shape))
    return normals


def _check_transform(
    model: ArrayLike, view: ArrayLike, projection: ArrayLike
) -> tuple[np.ndarray, ...]:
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
) -> tuple[_Triangles, _Fragments]:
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
    # Per-triangle data from here on are component rows (see graphics._geometry).
    corners = np.ascontiguousarray(tri_faces.T)  # (3, T) vertex indices
    x, y = window[:, 0][corners], window[:, 1][corners]
    front = np.flatnonzero(twice_area(x[0], y[0], x[1], y[1], x[2], y[2]) < 0)  # counter-clockwise
    corners, parent, x, y = corners[:, front], parent[front], x[:, front], y[:, front]
    z = window[:, 2][corners]
    reach_far = z.max(axis=0, initial=0.0) > 1.0  # triangles reaching past the far plane
    triangles = _Triangles(corners, parent, 1.0 / safe_w[corners], z, _gradients(x, y), sources, t)

    # The pixels each triangle covers (no values interpolated: depth is found
    # only where it decides something).
    pixel, tri, _ = fill_triangles_rows(x, y, width, height, values=np.empty((0, *x.shape)))
    if reach_far.any():  # the fragments beyond the far plane are discarded
        suspect = np.flatnonzero(reach_far[tri])
        beyond = _depth_at(triangles, pixel[suspect], tri[suspect], width) > 1.0
        if beyond.any():
            keep = np.ones(len(pixel), dtype=bool)
            keep[suspect[beyond]] = False
            pixel, tri = _select(np.flatnonzero(keep), pixel, tri)
    win_at = _nearest(pixel, tri, triangles, width, width * height)
    if win_at is not None:
        pixel, tri = _select(win_at, pixel, tri)
    if width * height <= np.iinfo(np.int32).max:
        pixel = pixel.astype(np.int32)
    return triangles, _Fragments(pixel, tri)


def _depth_at(triangles: _Triangles, pixel: np.ndarray, tri: np.ndarray, width: int) -> np.ndarray:
    """The window depth (K,) of fragments: pixels and their triangles.

    Window depth is affine on the screen, so a triangle's *depth plane* (its
    depth at corner 0 and its gradient, :func:`_planes`) gives it at any
    pixel. Made when asked: depth decides only where pixels are covered
    twice or a triangle reaches past the far plane.
    """
    planes = _planes(triangles.depth[None].copy(), triangles.gradients)
    return _at_fragments(planes, pixel, tri, width, _runs(tri))[0]


def _select(which: np.ndarray, *arrays: np.ndarray) -> list[np.ndarray]:
    """The fragments ``which`` (indices) of per-fragment arrays (K,)."""
    return [np.take(a, which) for a in arrays]


def _nearest(
    pixel: np.ndarray,
    tri: np.ndarray,
    triangles: _Triangles,
    width: int,
    size: int,
) -> np.ndarray | None:
    """Indices of the fragments that pass the depth test, one per covered pixel.

    ``None`` when no pixel is covered twice, so that all of them pass.

    The z-buffer as a sort: per pixel the smallest depth wins and, on a tie,
    the lower face index (``triangles.face[tri]``), which is what drawing the
    faces in order with ``GL_LESS`` keeps. Only pixels covered more than once
    need sorting, and their fragments' depths (:func:`_depth_at`); on a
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
    at = _depth_at(triangles, pixel[rivals], tri[rivals], width)
    order = rivals[np.lexsort((triangles.face[tri[rivals]], at, pixel[rivals]))]
    first = np.ones(len(order), dtype=bool)
    first[1:] = pixel[order][1:] != pixel[order][:-1]
    # The winners in the fragments' order, which is their triangles' order.
    win = np.zeros(len(pixel), dtype=bool)
    win[alone] = True
    win[order[first]] = True
    return np.flatnonzero(win)


def face_buffer(
    vertices: ArrayLike,
    faces: ArrayLike,
    *,
    model: ArrayLike,
    view: ArrayLike,
    projection: ArrayLike,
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
    world, f, drawn = _to_world(v, f, model)
    triangles, frags = _visible(world, f, view, projection, w, h)
    face = np.full(h * w, -1, dtype=np.int64)
    depth = np.full(h * w, np.inf)
    face[frags.pixel] = drawn[triangles.face[frags.triangle]]
    depth[frags.pixel] = _depth_at(triangles, frags.pixel, frags.triangle, w)
    return face.reshape(h, w), depth.reshape(h, w)


def _to_world(
    v: np.ndarray, f: np.ndarray, model: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World-space vertices, the faces to draw, and their indices among all faces.

    A mirror turns counter-clockwise into clockwise, so an outward-facing mesh
    would be drawn inside out: the faces are reversed to keep "front" the
    outside. A face of zero area (``graphics._checks.ZERO_AREA``) covers no
    pixel and has no normal: it is left out, as :func:`graphics.visibility.zbuffer`
    leaves out a triangle of zero area (``docs/conventions.md``).
    """
    if model[3, :3].any() or model[3, 3] != 1.0:
        raise ValueError(f"model must be affine (last row 0, 0, 0, 1); got {model[3].tolist()}")
    world = v @ model[:3, :3].T + model[:3, 3]
    if np.linalg.det(model[:3, :3]) < 0:
        f = f[:, ::-1]
    # The cross product of two edges, on component rows (see graphics._geometry).
    rows = np.ascontiguousarray(world.T)
    corners = np.ascontiguousarray(f.T)
    a = np.take(rows, corners[0], axis=1)
    e1, e2 = np.take(rows, corners[1], axis=1), np.take(rows, corners[2], axis=1)
    e1 -= a
    e2 -= a
    cross = cross_columns(e1, e2)
    flat = is_zero_area(
        np.sqrt(dot_columns(cross, cross)), dot_columns(e1, e1) + dot_columns(e2, e2)
    )
    drawn = np.flatnonzero(~flat)
    return world, (f if len(drawn) == len(f) else f[drawn]), drawn


def render(
    vertices: ArrayLike,
    faces: ArrayLike,
    *,
    model: ArrayLike,
    view: ArrayLike,
    projection: ArrayLike,
    width: int,
    height: int,
    lights: Light | Sequence[Light],
    material: Material,
    shading: str = "phong",
    texture: ArrayLike = None,
    uv: ArrayLike = None,
    background: ArrayLike = (0.0, 0.0, 0.0),
) -> np.ndarray:
    """Draw a lit triangle mesh: transform, clip, cull, z-buffer, shade.

    A face of zero area covers no pixel and has no normal: it is left out,
    as :func:`graphics.visibility.zbuffer` leaves out a zero-area triangle
    (the course's one rule for zero area, ``docs/conventions.md``).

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
        If a shape is wrong, an index is out of range, ``shading`` is
        unknown, ``texture`` comes without
        ``uv``, a size is not a positive integer, ``model`` is not affine,
        ``view`` not invertible, or ``lights`` / ``material`` are of the wrong
        kind (checked before anything is drawn, so also when nothing is
        visible); for Gouraud and Phong shading, if the face normals cancel
        at a vertex drawn or next to one (the normals are found around the
        faces drawn, as :func:`graphics.shading.vertex_normals` finds them).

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
    # The arguments, all checked before anything is drawn.
    v = check_points(vertices, "vertices", 3)
    f = check_faces(faces, len(v))
    model, view, projection = _check_transform(model, view, projection)
    w = check_int(width, "width", low=1)
    h = check_int(height, "height", low=1)
    check_choice(shading, "shading", SHADINGS)
    lights = check_lighting(lights, material)
    tex, coords = _check_texture(texture, uv, len(v), len(f))
    back = check_range(check_vector(background, "background", 3), "background", 0.0, 1.0)
    check_invertible(view, "view")

    # 1. Model to world, where the lighting happens, without the faces of zero area.
    world, f, drawn = _to_world(v, f, model)
    if coords is not None and coords.ndim == 3:
        coords = coords[drawn]
    eye = np.linalg.solve(view, [0.0, 0.0, 0.0, 1.0])
    eye = eye[:3] / eye[3]

    # 2.-6. Clip, divide, cull, rasterize and depth-test: the visible fragments.
    triangles, frags = _visible(world, f, view, projection, w, h)
    pixel, triangle = frags.pixel, frags.triangle

    # 7. Shade the visible fragments only, over the background, with the
    # normals of the world-space mesh (for the vertices drawn).
    if shading == "flat":
        normals = face_normals(world, f)
    else:
        normals = _vertex_normals(world, f, triangles)
    mirrored = bool(np.linalg.det(model[:3, :3]) < 0)
    scene = _Scene(world, f, normals, eye, lights, tex, coords, mirrored)
    image = _shade(shading, material, scene, triangles, pixel, triangle, w, h, back)
    return image.reshape(h, w, 3)


def _check_texture(
    texture: ArrayLike | None, uv: ArrayLike | None, n_vertices: int, n_faces: int
) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The ``texture`` and ``uv`` arguments of :func:`render`, checked."""
    if texture is not None and uv is None:
        raise ValueError("uv must be given with texture, shape (V, 2); got None")
    tex = None
    if texture is not None:
        tex = check_range(check_array(texture, "texture", ("h", "w", 3)), "texture", 0.0, 1.0)
        if tex.shape[0] == 0 or tex.shape[1] == 0:
            raise ValueError(f"texture must have at least one texel; got shape {tex.shape}")
    coords = None if uv is None else check_array(uv, "uv", [(n_vertices, 2), (n_faces, 3, 2)])
    return tex, coords


@dataclasses.dataclass
class _Scene:
    """What shading needs besides the fragments: the world-space mesh and its lighting."""

    world: np.ndarray  # (V, 3) vertices
    faces: np.ndarray  # (F, 3) the faces drawn
    normals: np.ndarray  # (F, 3) face normals (flat) or (V, 3) vertex normals
    eye: np.ndarray  # (3,)
    lights: list[Light]
    texture: np.ndarray | None
    uv: np.ndarray | None  # (V, 2) or (F, 3, 2)
    mirrored: bool  # the model matrix mirrors, so the faces were reversed


# Fragments interpolated, lit and written per chunk: the chunk's attributes
# and the lighting's temporaries stay in cache, and no fresh memory is needed
# for arrays over every fragment.
_CHUNK = 2**13


def _shade(
    shading: str,
    material: Material,
    scene: _Scene,
    triangles: _Triangles,
    pixel: np.ndarray,
    triangle: np.ndarray,
    width: int,
    height: int,
    background: np.ndarray,
) -> np.ndarray:
    """Stage 7: the image (H W, 3), the fragment ``triangle`` seen at each ``pixel`` coloured.

    ``"flat"`` lights each visible face once, at its centroid, with its face
    normal; ``"gouraud"`` lights the vertices and interpolates the colours;
    ``"phong"`` interpolates positions and normals and lights every fragment,
    a chunk at a time. A texture tints the ambient, diffuse and emitted
    light; the specular highlight, lit apart, is added on top.
    """
    if not len(pixel):
        return _background(width, height, background)
    if scene.texture is None:
        materials = [material]
    else:
        materials = [
            dataclasses.replace(material, ks=0.0),
            dataclasses.replace(material, ka=0.0, kd=0.0, ke=0.0),
        ]
    # What is interpolated over each triangle: per vertex (C, V + M), as rows,
    # and texture coordinates given per face corner (2, 3, T).
    per_vertex, at_triangles = [], None
    if shading == "phong":
        per_vertex.append(_carried_rows(np.concatenate([scene.world, scene.normals], 1), triangles))
    elif shading == "gouraud":
        for m in materials:
            at_vertices = shade_rows(scene.world.T, scene.normals.T, scene.eye, scene.lights, m)
            per_vertex.append(_carried_rows(at_vertices.T, triangles))
    else:
        at_triangles = _flat_colours(scene, triangles, triangle, materials)
    at_corners = None
    if scene.uv is not None and scene.uv.ndim == 2:
        per_vertex.append(_carried_rows(scene.uv, triangles))
    elif scene.uv is not None:
        at_corners = _uv_per_corner(scene, triangles)
    values = _Values(np.concatenate(per_vertex) if per_vertex else None, at_corners)

    image = _background(width, height, background)
    for part, drawn, runs in _chunks(triangle, len(triangles.face)):
        chunk, tri = pixel[part], triangle[part]
        try:
            colour = _chunk_colours(
                shading,
                materials,
                scene,
                values,
                at_triangles,
                triangles,
                chunk,
                tri,
                drawn,
                runs,
                width,
            )
        except ValueError:
            if shading == "phong":
                _raise_for_all(values, triangles, pixel, triangle, width, scene, materials)
            raise
        # One channel at a time, through the view of that channel: a scatter
        # by one index array is several times faster than one by two (and by
        # indices of numpy's own index type, not int32).
        at = chunk.astype(np.intp, copy=False)
        for channel in range(3):
            image[:, channel][at] = colour[channel]
        del colour, at  # (before the next chunk's arrays are made)
    return image


def _chunk_colours(
    shading: str,
    materials: list[Material],
    scene: _Scene,
    values: _Values,
    at_triangles: list[np.ndarray] | None,
    triangles: _Triangles,
    chunk: np.ndarray,
    tri: np.ndarray,
    drawn: slice,
    runs: tuple[int, np.ndarray] | None,
    width: int,
) -> np.ndarray:
    """The colours (3, K) of a chunk of fragments: pixels ``chunk`` of triangles ``tri``.

    ``drawn`` and ``runs`` are the chunk's triangles and runs (:func:`_chunks`).
    The chunk's arrays go when it is done, before the next chunk's are made.
    """
    if values.interpolated:
        # The planes of the chunk's triangles only: made per chunk, so that they
        # are never all held at once with the image.
        planes = _screen_planes(values.at_corners(triangles, drawn), triangles, drawn)
        over_w = _at_fragments(planes, chunk, tri, width, runs)
        w = 1.0 / over_w[-1]
    if shading == "phong":
        # A normal is a direction: lighting normalizes it, so its 1 / w
        # factor needs no dividing out.
        points, normals = over_w[:3], over_w[3:6]
        points *= w
        lit = [light_rows(points, normals, scene.eye, scene.lights, m) for m in materials]
    elif shading == "gouraud":
        lit = [over_w[3 * i : 3 * i + 3] * w for i in range(len(materials))]
        # Interpolated colours may stray past 1 by a rounding error.
        for colours in lit:
            np.clip(colours, 0.0, 1.0, out=colours)
    else:
        lit = [np.take(colours, tri, axis=1) for colours in at_triangles]
    if scene.texture is None:
        return lit[0]
    texel = sample_bilinear(scene.texture, (over_w[-3:-1] * w).T)
    colour = texel.T * lit[0] + lit[1]
    np.clip(colour, 0.0, 1.0, out=colour)
    return colour


def _background(width: int, height: int, background: np.ndarray) -> np.ndarray:
    """An image (H W, 3) of the background colour."""
    # np.zeros gets memory the system has zeroed already, so the usual black
    # background costs no pass over the image.
    image = np.zeros((height * width, 3))
    if background.any():
        image[:] = background
    return image


def _raise_for_all(
    values: _Values,
    triangles: _Triangles,
    pixel: np.ndarray,
    triangle: np.ndarray,
    width: int,
    scene: _Scene,
    materials: list[Material],
) -> None:
    """Raise what shading all the fragments at once raises: the index among all, not in a chunk."""
    every = slice(0, len(triangles.face))
    planes = _screen_planes(values.at_corners(triangles, every), triangles, every)
    over_w = _at_fragments(planes, pixel, triangle, width, _runs(triangle))
    for m in materials:
        shade_rows(over_w[:3] / over_w[-1], over_w[3:6], scene.eye, scene.lights, m)


def _flat_colours(
    scene: _Scene, triangles: _Triangles, triangle: np.ndarray, materials: list[Material]
) -> list[np.ndarray]:
    """The colour (3, T) of each triangle under each material, lit at its face's centroid.

    Only the faces seen (``triangle``, the one at each visible fragment) are
    lit; the others are left black.
    """
    seen = np.zeros(len(triangles.face), dtype=bool)
    seen[triangle] = True
    faces, back_index = np.unique(triangles.face[seen], return_inverse=True)
    centroids = scene.world[scene.faces[faces]].mean(axis=1)
    colours = []
    for m in materials:
        at_faces = shade_rows(centroids.T, scene.normals[faces].T, scene.eye, scene.lights, m)
        at_triangles = np.zeros((3, len(seen)))
        at_triangles[:, seen] = at_faces[:, back_index]
        colours.append(at_triangles)
    return colours


def _carried_rows(per_vertex: np.ndarray, triangles: _Triangles) -> np.ndarray:
    """Per-vertex values (V, C) at every vertex of the triangles drawn, as rows (C, V + M).

    A vertex that clipping made blends two vertices (see :func:`clip_near`).
    """
    n = len(per_vertex)
    if len(triangles.sources) > n:
        made = _carry(per_vertex, triangles.sources[n:], triangles.t[n:])
        per_vertex = np.concatenate([per_vertex, made])
    return np.ascontiguousarray(per_vertex.T)


@dataclasses.dataclass
class _Values:
    """What is interpolated over the triangles drawn (see :func:`_shade`)."""

    per_vertex: np.ndarray | None  # (C, V + M) rows, at the clipped vertices
    per_corner: np.ndarray | None  # (2, 3, T) texture coordinates given per face corner

    @property
    def interpolated(self) -> bool:
        return self.per_vertex is not None or self.per_corner is not None

    def at_corners(self, triangles: _Triangles, drawn: slice) -> np.ndarray:
        """The values at the corners of the triangles ``drawn``, (C, 3, n)."""
        values = []
        if self.per_vertex is not None:
            values.append(self.per_vertex[:, triangles.corners[:, drawn]])
        if self.per_corner is not None:
            values.append(self.per_corner[:, :, drawn])
        return np.concatenate(values) if len(values) > 1 else values[0]


def _uv_per_corner(scene: _Scene, triangles: _Triangles) -> np.ndarray:
    """Texture coordinates given per face corner (F, 3, 2) at the corners drawn, (2, 3, T).

    A vertex made by clipping blends two vertices of its parent face; their
    ``uv`` are looked up at the parent's corners that hold them.
    """
    # A mirroring model matrix reversed the faces (see _to_world): their corners too.
    per_face_corner = scene.uv[:, ::-1] if scene.mirrored else scene.uv
    sources = triangles.sources[triangles.corners]  # (3, T, 2) vertex indices
    face = triangles.face
    slot = np.argmax(scene.faces[face][None, :, None, :] == sources[..., None], axis=-1)
    values = per_face_corner[face[None, :, None], slot]  # (3, T, 2, 2): corner, triangle, source
    t = triangles.t[triangles.corners][..., None]
    blended = values[:, :, 0] + t * (values[:, :, 1] - values[:, :, 0])  # (3, T, 2)
    return np.ascontiguousarray(blended.transpose(2, 0, 1))


def _screen_planes(values: np.ndarray, triangles: _Triangles, drawn: slice) -> np.ndarray:
    """The planes over the screen of ``value / w`` and ``1 / w`` for per-corner values (C, 3, n).

    ``values`` are at the corners of the triangles ``drawn`` (n of them).

    Each plane is its value at corner 0 and its gradient ``(d/dx, d/dy)`` in
    window coordinates: what stepping along a span adds per pixel, and from
    one scan line to the next. Returned as rows (3 (C + 1) + 2, T): the C + 1
    values at corner 0 (the last one ``1 / w``), then their d/dx, then their
    d/dy, then the window x and y of corner 0.
    """
    count, triangle_count = len(values) + 1, values.shape[2]
    q = np.empty((count, 3, triangle_count))  # value / w at the corners, then 1 / w
    inverse_w = triangles.inverse_w[:, drawn]
    np.multiply(values, inverse_w, out=q[:-1])
    q[-1] = inverse_w
    return _planes(q, triangles.gradients[:, drawn])


def _gradients(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """What turns a value's changes along two edges of each triangle into its gradient.

    ``x`` and ``y`` (3, T) are the corners' window coordinates and ``A`` twice
    the triangle's signed area. A value that changes by ``d1`` from corner 0
    to corner 1 and by ``d2`` to corner 2 has the gradient
    ``d/dx = d1 (y2 - y0) / A - d2 (y1 - y0) / A`` and
    ``d/dy = d2 (x1 - x0) / A - d1 (x2 - x0) / A``. Returned as rows (6, T):
    the four factors in that order, then the window x and y of corner 0. The
    same for every value interpolated over a triangle, so found once.
    """
    inverse = 1.0 / twice_area(x[0], y[0], x[1], y[1], x[2], y[2])
    return np.stack(
        [
            (y[2] - y[0]) * inverse,
            (y[1] - y[0]) * inverse,
            (x[1] - x[0]) * inverse,
            (x[2] - x[0]) * inverse,
            x[0],
            y[0],
        ]
    )


def _planes(q: np.ndarray, gradients: np.ndarray) -> np.ndarray:
    """The planes over the screen of values affine on it, given at the corners (C, 3, T).

    ``gradients`` (6, T) are the triangles' (:func:`_gradients`). Returned as
    rows (3 C + 2, T): the C values at corner 0, their d/dx, their d/dy, and
    the window x and y of corner 0 (what :func:`_at_fragments` takes).
    ``q`` is used up (overwritten).
    """
    count, triangle_count = q.shape[0], q.shape[2]
    planes = np.empty((3 * count + 2, triangle_count))
    origin, ddx, ddy = planes[: 3 * count].reshape(3, count, triangle_count)
    origin[:] = q[:, 0]
    # The changes from corner 0 to corners 1 and 2 (in place: q is not needed
    # after), and the gradient that makes them.
    d1, d2 = q[:, 1], q[:, 2]
    d1 -= origin
    d2 -= origin
    along_y2, along_y1, along_x1, along_x2 = gradients[:4]
    np.multiply(d1, along_y2, out=ddx)
    ddx -= d2 * along_y1
    np.multiply(d2, along_x1, out=ddy)
    ddy -= d1 * along_x2
    planes[-2:] = gradients[4:]
    return planes


def _at_fragments(
    planes: np.ndarray,
    pixel: np.ndarray,
    tri: np.ndarray,
    width: int,
    runs: tuple[int, np.ndarray] | None,
) -> np.ndarray:
    """The values (C, K) of planes (:func:`_planes`) at fragments: pixels and their triangles.

    Each is affine on the screen, so it is its value at the triangle's corner
    0 plus its gradient times the offset from that corner. For the planes of
    :func:`_screen_planes`, ``value / w`` and ``1 / w``: dividing by the last
    row gives the perspective-correct values (OpenGL's interpolation).
    ``runs`` are those of ``tri`` (:func:`_runs`).
    """
    count = (len(planes) - 2) // 3
    origin, ddx, ddy = planes[:-2].reshape(3, count, -1)
    py = pixel // width  # (a floor division and a product: faster than divmod)
    px = pixel - py * width
    x0, y0 = _columns(planes[-2:], tri, runs)  # corner 0 of each fragment's triangle
    values = _columns(ddx, tri, runs)
    values *= px - x0  # the steps along x times the offset from corner 0
    step = _columns(ddy, tri, runs)
    step *= py - y0
    values += step
    del step  # (less memory held: the chunk's arrays stay in cache)
    values += _columns(origin, tri, runs)
    return values


def _chunks(
    triangle: np.ndarray, count: int
) -> Iterator[tuple[slice, slice, tuple[int, np.ndarray] | None]]:
    """The fragments in chunks of about ``_CHUNK``: each chunk's fragments, triangles and runs.

    The fragments of :func:`_visible` come triangle after triangle
    (:func:`_runs`): then a chunk ends where a triangle's fragments do, and
    holds the fragments of a range of triangles (``drawn``), whose runs it
    gets, counted from the range's first. Otherwise (fragments in any order,
    ``count`` triangles) each chunk's triangles are all of them.
    """
    runs = _runs(triangle)
    if runs is None:
        for start in range(0, len(triangle), _CHUNK):
            part = slice(start, start + _CHUNK)
            yield part, slice(0, count), _runs(triangle[part])
        return
    first, counts = runs
    ends = np.cumsum(counts)
    t0 = f0 = 0
    while t0 < len(counts):
        # The triangles whose fragments end within _CHUNK of the chunk's start (at least one).
        t1 = max(int(np.searchsorted(ends, f0 + _CHUNK, side="right")), t0 + 1)
        f1 = int(ends[t1 - 1])
        yield slice(f0, f1), slice(first + t0, first + t1), (0, counts[t0:t1])
        t0, f0 = t1, f1


def _runs(tri: np.ndarray) -> tuple[int, np.ndarray] | None:
    """``tri`` as runs: its first index and how often each index from there comes.

    The rasterizer emits a triangle's fragments one after the other, so
    ``tri`` usually runs through the triangles' indices in turn. ``None`` if it
    does not (fragments reordered by the depth test).
    """
    if len(tri) > 1 and bool(np.all(tri[1:] >= tri[:-1])):
        first = int(tri[0])
        # Where each index's run starts, found by bisection (faster than a bincount).
        starts = np.searchsorted(tri, np.arange(first, int(tri[-1]) + 2, dtype=tri.dtype))
        return first, np.diff(starts)
    return None


def _columns(rows: np.ndarray, tri: np.ndarray, runs: tuple[int, np.ndarray] | None) -> np.ndarray:
    """The columns ``tri`` of per-triangle ``rows`` (R, T): (R, K).

    With the runs of ``tri`` (:func:`_runs`) each column is repeated as often
    as it comes, which is faster than a gather of every fragment's.
    """
    if runs is None:
        return np.take(rows, tri, axis=1)
    first, counts = runs
    return np.repeat(rows[:, first : first + len(counts)], counts, axis=1)
