"""Picking: which triangle lies under the mouse?

The lecture's three steps:

1. normalize the pixel position to NDC (:func:`graphics.camera.pixel_to_ndc`);
2. compute the ray: p1 = M⁻¹ · (x, y, −1, 1), divided by w, with M = P · M_cam,
   is the point under the mouse on the near plane; the ray leaves it in the
   direction p1 − eye, normalized (:func:`unproject`, :func:`pick_ray`);
3. intersect the ray with every triangle and keep the nearest hit
   (:func:`ray_triangle`, Möller–Trumbore; :func:`pick`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from graphics._checks import (
    check_array,
    check_invertible,
    check_matrix,
    check_nonzero,
    check_vector,
    is_parallel,
    is_zero_area,
    normalize,
)
from graphics._geometry import dot_columns
from graphics.camera import pixel_to_ndc

__all__ = ["unproject", "pick_ray", "ray_triangle", "pick"]

# Hits at a ray parameter t at most this are rejected: they are behind the
# origin, or at the origin itself (a ray leaving a surface must not hit it).
RAY_EPSILON = 1e-9


# --- From the window into the world -------------------------------------------


def _inverse_view_projection(view: ArrayLike, projection: ArrayLike) -> np.ndarray:
    v = check_matrix(view, "view", 4)
    p = check_matrix(projection, "projection", 4)
    return np.linalg.inv(check_invertible(p @ v, "projection @ view"))


def _unproject_rows(ndc: np.ndarray, inverse: np.ndarray) -> np.ndarray:
    h = ndc @ inverse[:, :3].T + inverse[:, 3]
    w = h[:, 3]
    at_infinity = np.abs(w) <= 1e-12 * np.abs(h).max(axis=1)
    if np.any(at_infinity):
        index = int(np.flatnonzero(at_infinity)[0])
        raise ValueError(
            f"ndc must not unproject to a point at infinity; point {index} "
            f"({ndc[index]}) has w = {w[index]:g}"
        )
    return h[:, :3] / w[:, None]


def unproject(ndc: ArrayLike, view: ArrayLike, projection: ArrayLike) -> np.ndarray:
    """The world point whose normalized device coordinates are ``ndc``.

    M⁻¹ · (x, y, z, 1), divided by w, with M = projection · view: the
    inverse of the whole viewing transformation.

    Parameters
    ----------
    ndc : array_like, shape (N, 3) or (3,)
        NDC points (x, y, z); z = −1 is the near plane, +1 the far plane.
    view : array_like, shape (4, 4)
        The view matrix, e.g. :func:`graphics.camera.look_at`.
    projection : array_like, shape (4, 4)
        The projection matrix, e.g. :func:`graphics.camera.perspective`.

    Returns
    -------
    numpy.ndarray, shape (N, 3) or (3,)
        The world points, the shape of ``ndc``.

    Raises
    ------
    ValueError
        If ``projection @ view`` is singular (condition number above 1e12),
        a point unprojects to infinity, or an argument has the wrong shape or
        is not finite.

    Examples
    --------
    >>> from graphics.camera import look_at, perspective
    >>> view = look_at([0, 0, 5], [0, 0, 0], [0, 1, 0])
    >>> projection = perspective(np.pi / 2, 1.0, 1.0, 10.0)
    >>> unproject([0, 0, -1], view, projection).round(12)
    array([0., 0., 4.])
    >>> unproject([[1, 1, -1]], view, projection).round(12)
    array([[1., 1., 4.]])
    """
    points = check_array(ndc, "ndc", [("N", 3), (3,)])
    inverse = _inverse_view_projection(view, projection)
    world = _unproject_rows(np.atleast_2d(points), inverse)
    return world[0] if points.ndim == 1 else world


def pick_ray(
    px: ArrayLike, py: ArrayLike, width: int, height: int, view: ArrayLike, projection: ArrayLike
) -> tuple[np.ndarray, np.ndarray]:
    """The ray through window position (px, py) into the scene.

    The origin is p1, the point under (px, py) on the near plane (NDC
    z = −1). The direction is that of the lecture, p1 − eye, normalized. It
    is computed as the far-plane point minus the near-plane point, which for
    a perspective camera is the same direction (eye, p1 and the far point are
    on one line) and also works for an orthographic camera, whose eye is at
    infinity. It is oriented to point away from the eye, along the camera's
    gaze.

    Parameters
    ----------
    px, py : float or array_like
        The window position (origin at the top-left, y down); arrays
        broadcast against each other.
    width, height : int
        The window size in pixels.
    view : array_like, shape (4, 4)
        The view matrix, e.g. :func:`graphics.camera.look_at`.
    projection : array_like, shape (4, 4)
        The projection matrix, e.g. :func:`graphics.camera.perspective`.

    Returns
    -------
    origin : numpy.ndarray, shape (3,) or (..., 3)
        The ray's start on the near plane.
    direction : numpy.ndarray, shape (3,) or (..., 3)
        Its unit direction. The leading shape is that of ``px`` and ``py``
        broadcast.

    Raises
    ------
    ValueError
        As :func:`graphics.camera.pixel_to_ndc` and :func:`unproject`.

    Examples
    --------
    >>> from graphics.camera import look_at, perspective
    >>> view = look_at([0, 0, 5], [0, 0, 0], [0, 1, 0])
    >>> projection = perspective(np.pi / 2, 1.0, 1.0, 10.0)
    >>> origin, direction = pick_ray(500, 500, 1000, 1000, view, projection)
    >>> origin.round(12), direction.round(12)
    (array([0., 0., 4.]), array([ 0.,  0., -1.]))
    """
    x, y = pixel_to_ndc(px, py, width, height)
    inverse = _inverse_view_projection(view, projection)
    shape = np.shape(x)
    x, y = np.ravel(x), np.ravel(y)
    near = _unproject_rows(np.stack([x, y, np.full_like(x, -1.0)], axis=1), inverse)
    far = _unproject_rows(np.stack([x, y, np.full_like(x, 1.0)], axis=1), inverse)
    direction = normalize(far - near, "direction")
    # The camera looks down its -z axis; in world coordinates that is minus
    # the third row of the view matrix's rotation. A projection with near and
    # far swapped would otherwise point the ray back at the eye.
    gaze = -np.asarray(view, dtype=np.float64)[2, :3]
    direction[direction @ gaze < 0] *= -1.0
    return near.reshape(shape + (3,)), direction.reshape(shape + (3,))


# --- Ray and triangles ------------------------------------------------------------


def ray_triangle(origin: ArrayLike, direction: ArrayLike, triangles: ArrayLike) -> np.ndarray:
    """Where the ray origin + t · direction meets each triangle (Möller–Trumbore).

    For the triangle (v0, v1, v2) with edges e1 = v1 − v0, e2 = v2 − v0,
    the hit point origin + t · d = v0 + u · e1 + v · e2 is solved by Cramer's
    rule; the ray hits when u ≥ 0, v ≥ 0, u + v ≤ 1 and t > 1e-9.

    With n = e1 × e2, s = origin − v0 and m = s × d, the determinants are
    det = −d · n, u = e2 · m / det, v = −e1 · m / det, t = s · n / det: the
    textbook's triple products, rearranged so that n, needed anyway to
    reject degenerate triangles, is computed only once.

    Edge rule: points on an edge or at a vertex count as inside, so a ray
    through an edge shared by two triangles hits both, at the same t. A ray
    parallel to a triangle's plane (the sine of their angle at most 1e-9,
    the course's one rule for "parallel", ``graphics._checks.PARALLEL_SINE``)
    misses it, even if it lies in the plane. Hits at t ≤ 1e-9 (behind or at
    the origin) are misses.

    Parameters
    ----------
    origin : array_like, shape (3,)
        The ray's start.
    direction : array_like, shape (3,)
        The ray's direction, non-zero. t is measured in its length: with a
        unit direction, t is the distance from the origin.
    triangles : array_like, shape (N, 3, 3)
        N triangles, each three vertices (rows).

    Returns
    -------
    numpy.ndarray, shape (N,)
        t for each triangle, ``inf`` where the ray misses it.

    Raises
    ------
    ValueError
        If a triangle is degenerate (zero area up to rounding, the course's
        one rule ``graphics._checks.ZERO_AREA``; repeated vertices included), ``direction`` is
        zero, or an argument has the wrong shape or is not finite.

    Examples
    --------
    >>> triangles = [[[0, 0, 0], [1, 0, 0], [0, 1, 0]],
    ...              [[0, 0, -2], [1, 0, -2], [0, 1, -2]],
    ...              [[5, 5, 0], [6, 5, 0], [5, 6, 0]]]
    >>> ray_triangle([0.25, 0.25, 1], [0, 0, -1], triangles)
    array([ 1.,  3., inf])
    """
    o = check_vector(origin, "origin", 3)
    d = check_nonzero(check_vector(direction, "direction", 3), "direction")
    tri = check_array(triangles, "triangles", ("N", 3, 3))
    # Vectors are kept as (x, y, z) tuples of length-N columns: cross and dot
    # products on whole columns avoid np.cross's per-call overhead and the
    # copies of (N, 3) temporaries, which makes this faster than the textbook
    # transcription with np.cross.
    v0 = (tri[:, 0, 0], tri[:, 0, 1], tri[:, 0, 2])
    e1 = tuple(tri[:, 1, k] - v0[k] for k in range(3))
    e2 = tuple(tri[:, 2, k] - v0[k] for k in range(3))
    n = _cross(e1, e2)
    n_length = np.sqrt(dot_columns(n, n))
    degenerate = is_zero_area(n_length, dot_columns(e1, e1) + dot_columns(e2, e2))
    if np.any(degenerate):
        index = int(np.flatnonzero(degenerate)[0])
        raise ValueError(
            f"triangles must have non-zero area; triangle {index} is degenerate: "
            f"{tri[index].tolist()}"
        )
    d = tuple(float(c) for c in d)
    det = -dot_columns(n, d)
    parallel = is_parallel(np.abs(det), np.sqrt(dot_columns(d, d)), n_length)
    inverse = 1.0 / np.where(parallel, 1.0, det)
    s = tuple(o[k] - v0[k] for k in range(3))
    m = _cross(s, d)
    u = dot_columns(e2, m) * inverse
    v = -dot_columns(e1, m) * inverse
    t = dot_columns(s, n) * inverse
    hit = ~parallel & (u >= 0.0) & (v >= 0.0) & (u + v <= 1.0) & (t > RAY_EPSILON)
    return np.where(hit, t, np.inf)


def _cross(a: tuple, b: tuple) -> tuple:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def pick(origin: ArrayLike, direction: ArrayLike, triangles: ArrayLike) -> tuple[int | None, float]:
    """The nearest triangle that the ray hits, and where.

    Parameters
    ----------
    origin : array_like, shape (3,)
        The ray's start, e.g. from :func:`pick_ray`.
    direction : array_like, shape (3,)
        The ray's direction, non-zero.
    triangles : array_like, shape (N, 3, 3)
        The scene's triangles.

    Returns
    -------
    index : int or None
        The index of the nearest hit triangle (the lowest index among equally
        near ones, e.g. two triangles sharing the edge that is hit), or
        ``None`` when the ray hits nothing.
    t : float
        Its ray parameter (the distance for a unit direction); ``inf`` when
        nothing is hit.

    Raises
    ------
    ValueError
        As :func:`ray_triangle`.

    Examples
    --------
    >>> triangles = [[[0, 0, -2], [1, 0, -2], [0, 1, -2]],
    ...              [[0, 0, 0], [1, 0, 0], [0, 1, 0]]]
    >>> pick([0.25, 0.25, 1], [0, 0, -1], triangles)
    (1, 1.0)
    >>> pick([5, 5, 1], [0, 0, -1], triangles)
    (None, inf)
    """
    t = ray_triangle(origin, direction, triangles)
    if t.size == 0:
        return None, float("inf")
    index = int(np.argmin(t))
    if np.isinf(t[index]):
        return None, float("inf")
    return index, float(t[index])
