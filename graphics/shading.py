"""Shading: flat, smooth, Gouraud and Phong; face and vertex normals.

Flat shading lights each triangle once with its face normal, so the edges
between faces show. Smooth shading needs a normal per *vertex* that
reconstructs the ideal surface; Gouraud shading then lights the three
vertices and interpolates the colours inside the triangle, Phong shading
interpolates the normals and lights every interior point.

This module follows the lecture in that order:

1. :func:`face_normals` -- one unit normal per triangle, right-hand rule.
2. :func:`vertex_normals` -- the lecture's five ways of combining the normals
   of the faces around a vertex; :func:`split_creases` keeps the edges that are
   meant to be edges (the notes' "segments supposed to be edges") by giving
   each side its own copy of the vertex.
3. :func:`backface_mask` -- the back-face culling test.
4. :func:`interpolate` -- barycentric interpolation of vertex values, the step
   shared by Gouraud (colours) and Phong (normals) shading.

A mesh is ``vertices``, float ``(V, 3)``, and ``faces``, integer ``(F, 3)``
indices into ``vertices``; a face's vertex order defines its front side by the
right-hand rule (counter-clockwise seen from the front).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from graphics._checks import (
    check_array,
    check_choice,
    check_faces,
    check_points,
    check_scalar,
    check_vector,
    is_zero_area,
)
from graphics._geometry import dot_columns, dot_rows

__all__ = [
    "WEIGHTINGS",
    "face_normals",
    "vertex_normals",
    "split_creases",
    "backface_mask",
    "interpolate",
]

WEIGHTINGS = ("uniform", "area", "inverse_area", "angle", "plane_fit")


def _check_mesh(vertices: ArrayLike, faces: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Check a triangle mesh: float vertices (V, 3) and in-range integer faces (F, 3)."""
    v = check_points(vertices, "vertices", 3)
    f = check_faces(faces, len(v))
    return v, f


# The private helpers below hold vectors as component rows, (3, K) arrays of x, y, z
# (graphics._geometry), rather than (K, 3) points: every operation is then a long contiguous one,
# several times faster than np.cross or axis=1 reductions on (K, 3).


def _face_cross(
    v: np.ndarray, f: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(b - a) x (c - a) per face -- twice the area along the normal -- and its length.

    Returns the cross products (3, F), their lengths (F,) and the edges
    ``b - a``, ``c - a`` (3, F). Raises for zero-area faces, which have no
    normal. "Zero" is to rounding: a cross product below a few ulps of the
    edges' squared length is noise.
    """
    coords = np.ascontiguousarray(v.T)
    corners = np.ascontiguousarray(f.T)
    a = np.take(coords, corners[0], axis=1)
    e1 = np.take(coords, corners[1], axis=1) - a
    e2 = np.take(coords, corners[2], axis=1) - a
    cross = np.empty_like(e1)
    cross[0] = e1[1] * e2[2] - e1[2] * e2[1]
    cross[1] = e1[2] * e2[0] - e1[0] * e2[2]
    cross[2] = e1[0] * e2[1] - e1[1] * e2[0]
    size = np.sqrt(dot_columns(cross, cross))
    degenerate = is_zero_area(size, dot_columns(e1, e1) + dot_columns(e2, e2))
    if np.any(degenerate):
        face = int(np.flatnonzero(degenerate)[0])
        raise ValueError(
            f"faces must have non-zero area; got a degenerate face {face}: {f[face].tolist()}"
        )
    return cross, size, e1, e2


def face_normals(vertices: ArrayLike, faces: ArrayLike) -> np.ndarray:
    """Unit normal of every triangle, by the right-hand rule on its vertex order.

    The normal of face ``(a, b, c)`` is ``(b - a) x (c - a)`` normalized, so it
    points towards a viewer who sees the vertices counter-clockwise.

    Parameters
    ----------
    vertices : array_like, shape (V, 3)
        Vertex positions.
    faces : array_like, shape (F, 3)
        Vertex indices of each triangle (integers).

    Returns
    -------
    numpy.ndarray, shape (F, 3)
        Unit normals.

    Raises
    ------
    ValueError
        If an index is out of range or not an integer, or a face has zero area
        (the message names the face).

    Examples
    --------
    >>> vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    >>> face_normals(vertices, [[0, 1, 2], [0, 2, 1]])
    array([[ 0.,  0.,  1.],
           [ 0.,  0., -1.]])
    >>> face_normals(vertices, [[0, 1, 3]])
    Traceback (most recent call last):
        ...
    ValueError: faces must index vertices in [0, 2]; got [0, 1, 3] in face 0
    """
    v, f = _check_mesh(vertices, faces)
    cross, size, _, _ = _face_cross(v, f)
    return np.ascontiguousarray((cross / size).T)


def _sum_at(index: np.ndarray, values: np.ndarray, count: int) -> np.ndarray:
    """Sum the columns of ``values`` (3, K) into ``count`` bins by ``index`` (K,): (3, count)."""
    # One bincount per row is several times faster than np.add.at.
    return np.stack([np.bincount(index, weights=row, minlength=count) for row in values])


def _corner_angles(e1: np.ndarray, e2: np.ndarray, twice_area: np.ndarray) -> np.ndarray:
    """Interior angle of every face at each of its three corners, shape (3, F).

    ``e1 = b - a`` and ``e2 = c - a`` as (3, F) rows. The angle at a corner is
    atan2(|u x w|, u . w) for its two edges u, w -- accurate near 0 and pi,
    where arccos is not -- and |u x w| is twice the face's area at every corner.
    The angles of a triangle sum to pi, so the third is what the first two
    leave (one arctangent less per face).
    """
    at_a = dot_columns(e1, e2)  # corner b's edges are a - b = -e1 and c - b = e2 - e1
    dots = np.stack([at_a, dot_columns(e1, e1) - at_a])
    angles = np.empty((3, len(twice_area)))
    np.arctan2(twice_area, dots, out=angles[:2])
    np.subtract(np.pi, angles[0], out=angles[2])
    angles[2] -= angles[1]
    return angles


def _plane_fit_normals(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Normal of the least-squares plane through each vertex and its one-ring neighbours.

    The vertex itself is one of the fitted points, so a vertex of a single
    triangle (two neighbours) still gets that triangle's plane. Points are
    taken relative to the vertex before the covariance is summed, so meshes
    far from the origin lose no precision; the covariance of every vertex is
    summed at once with bincount and all are solved in one batched ``eigh``.
    """
    n = len(v)
    # Each undirected edge once in each direction: (vertex, neighbour) pairs.
    # Edges are made unique as one int64 key each (lo * n + hi), since
    # np.unique on 1-D keys is far faster than on rows.
    ends = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    lo, hi = ends.min(axis=1), ends.max(axis=1)
    keys = np.unique(lo * n + hi)
    edges = np.stack([keys // n, keys % n], axis=1)
    centre = np.concatenate([edges[:, 0], edges[:, 1]])
    other = np.concatenate([edges[:, 1], edges[:, 0]])
    coords = np.ascontiguousarray(v.T)
    d = np.take(coords, other, axis=1) - np.take(coords, centre, axis=1)
    count = np.bincount(centre, minlength=n) + 1.0
    mean = _sum_at(centre, d, n) / count
    covariance = np.empty((n, 3, 3))
    # The covariance is symmetric: six of its nine entries are summed.
    for i in range(3):
        for j in range(i, 3):
            moment = np.bincount(centre, weights=d[i] * d[j], minlength=n) / count
            covariance[:, i, j] = covariance[:, j, i] = moment - mean[i] * mean[j]
    _, vectors = np.linalg.eigh(covariance)
    # eigh sorts eigenvalues ascending: column 0 is the direction of least spread.
    return vectors[:, :, 0]


def vertex_normals(vertices: ArrayLike, faces: ArrayLike, weighting: str = "angle") -> np.ndarray:
    """Unit normal at every vertex from the normals of the faces around it.

    The lecture's five ways of combining the faces that share a vertex:

    ``"uniform"``
        the plain average of the unit face normals;
    ``"area"``
        each face normal weighted by the face's area (large faces dominate);
    ``"inverse_area"``
        weighted by one over the area (small faces dominate);
    ``"angle"``
        weighted by the face's interior angle at the vertex (Thürrner and
        Wüthrich). It does not depend on how a flat region is cut into
        triangles, which the first three do: the default;
    ``"plane_fit"``
        the normal of the least-squares plane through the vertex and its
        neighbours (the direction of least spread of the centred points),
        turned to agree with the area-weighted normal. It needs a one-ring
        that spreads in two directions: next to the poles of a UV sphere,
        where the neighbours lie almost on one meridian, it is the least
        accurate of the five.

    Parameters
    ----------
    vertices : array_like, shape (V, 3)
        Vertex positions.
    faces : array_like, shape (F, 3)
        Vertex indices of each triangle (integers); front side by the
        right-hand rule.
    weighting : {"angle", "uniform", "area", "inverse_area", "plane_fit"}, optional
        How the face normals are combined.

    Returns
    -------
    numpy.ndarray, shape (V, 3)
        Unit normals.

    Raises
    ------
    ValueError
        For a bad mesh (as :func:`face_normals`), an unknown ``weighting``, a
        vertex that belongs to no face (it has no normal: remove unused
        vertices first) or a vertex whose weighted face normals cancel (a
        fold where faces meet back to back); the message names the vertex.

    Examples
    --------
    Two triangles folded along the x axis by 90 degrees: the shared vertices
    get the direction halfway between the two face normals, the others keep
    their own face's normal.

    >>> vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
    >>> faces = [[0, 1, 2], [0, 3, 1]]
    >>> vertex_normals(vertices, faces)
    array([[0.        , 0.70710678, 0.70710678],
           [0.        , 0.70710678, 0.70710678],
           [0.        , 0.        , 1.        ],
           [0.        , 1.        , 0.        ]])
    >>> vertex_normals(vertices, [[0, 1, 2]])
    Traceback (most recent call last):
        ...
    ValueError: vertices must all belong to a face; vertex 3 is in none
    """
    check_choice(weighting, "weighting", WEIGHTINGS)
    v, f = _check_mesh(vertices, faces)
    used = np.bincount(f.ravel(), minlength=len(v)) > 0
    if not np.all(used):
        vertex = int(np.flatnonzero(~used)[0])
        raise ValueError(f"vertices must all belong to a face; vertex {vertex} is in none")
    cross, twice_area, e1, e2 = _face_cross(v, f)
    unit = cross / twice_area

    # Weights per corner, (3, F): row k for corner k of every face.
    if weighting == "uniform":
        weights = np.ones((3, len(f)))
    elif weighting in ("area", "plane_fit"):
        weights = np.broadcast_to(twice_area, (3, len(f)))
    elif weighting == "inverse_area":
        weights = np.broadcast_to(1.0 / twice_area, (3, len(f)))
    else:
        weights = _corner_angles(e1, e2, twice_area)
    index = np.ascontiguousarray(f.T).ravel()
    corner_normals = (weights[None, :, :] * unit[:, None, :]).reshape(3, -1)
    summed = _sum_at(index, corner_normals, len(v))

    length = np.sqrt(dot_columns(summed, summed))
    # Compare with the summed weights: cancellation leaves rounding noise only.
    total = np.bincount(index, weights=weights.ravel(), minlength=len(v))
    cancelled = length <= 1e-12 * total
    if np.any(cancelled):
        vertex = int(np.flatnonzero(cancelled)[0])
        raise ValueError(
            f"vertices must have a defined normal; the face normals at vertex {vertex} cancel"
        )
    normals = np.ascontiguousarray((summed / length).T)
    if weighting == "plane_fit":
        fitted = _plane_fit_normals(v, f)
        sign = np.where(dot_rows(fitted, normals) < 0, -1.0, 1.0)
        normals = fitted * sign[:, None]
    return normals


def split_creases(
    vertices: ArrayLike, faces: ArrayLike, crease_angle: float
) -> tuple[np.ndarray, np.ndarray]:
    """Split the vertices along edges sharper than ``crease_angle``, so smooth normals keep them.

    Smooth vertex normals average every face around a vertex, so a cube's
    corners come out round. Two faces that share an edge are *smooth* across
    it when the angle between their normals is at most ``crease_angle``;
    otherwise the edge is a crease. Around each vertex, the faces joined
    through smooth edges form groups, and each group gets a copy of the
    vertex of its own. :func:`vertex_normals` of the result then averages
    within a group only: flat sides stay flat, the creases stay sharp, and a
    curved surface (its faces a few degrees apart) stays smooth.

    Parameters
    ----------
    vertices : array_like, shape (V, 3)
        Vertex positions.
    faces : array_like of int, shape (F, 3)
        Triangles, indices into ``vertices``.
    crease_angle : float
        Radians in [0, pi]: 0 splits along every edge between faces that are
        not coplanar, pi splits nothing.

    Returns
    -------
    vertices : numpy.ndarray, shape (V', 3)
        The positions, one row for each group (copies of the original
        vertices; a vertex in no face is dropped).
    faces : numpy.ndarray of int64, shape (F, 3)
        The same triangles, in the same order and orientation, indexing the
        new vertices.

    Raises
    ------
    ValueError
        If the mesh is malformed, has a zero-area face, or ``crease_angle``
        lies outside [0, pi].

    Examples
    --------
    A cube's 8 corners become 24 (3 faces meet at each, all at 90 degrees),
    unless the crease angle lets 90 degrees through:

    >>> from graphics.meshes import cube
    >>> [len(split_creases(*cube(), np.radians(a))[0]) for a in (30, 89, 91)]
    [24, 24, 8]
    """
    v, f = _check_mesh(vertices, faces)
    crease_angle = check_scalar(crease_angle, "crease_angle", low=0.0, high=np.pi)
    normals = face_normals(v, f)
    count = len(f)
    # Corner 3 i + k is vertex k of face i; edge k of face i runs from corner k to corner k + 1.
    start = np.arange(3 * count)
    end = (start // 3) * 3 + (start + 1) % 3
    a, b = f.ravel()[start], f.ravel()[end]
    key = np.minimum(a, b) * len(v) + np.maximum(a, b)
    order = np.argsort(key, kind="stable")
    # Neighbouring half-edges in that order with the same key are faces sharing an edge (a
    # non-manifold edge joins each of its faces to the next).
    first, second = order[:-1], order[1:]
    shared = key[first] == key[second]
    first, second = first[shared], second[shared]
    # Compared as cosines, with room for rounding: coplanar faces' normals differ by ulps.
    cosine = dot_rows(normals[first // 3], normals[second // 3])
    smooth = cosine >= np.cos(crease_angle) - 1e-12
    first, second = first[smooth], second[smooth]
    same_way = a[first] == a[second]
    # Join the two faces' corners at each end of the smooth edge.
    join_from = np.concatenate([start[first], end[first]])
    join_to = np.concatenate(
        [
            np.where(same_way, start[second], end[second]),
            np.where(same_way, end[second], start[second]),
        ]
    )
    group = start.copy()
    # Each pass lowers every joined corner to the smaller label; a vertex's fan of k faces
    # settles within k passes.
    while True:
        lowest = np.minimum(group[join_from], group[join_to])
        before = group.copy()
        np.minimum.at(group, join_from, lowest)
        np.minimum.at(group, join_to, lowest)
        group = group[group]
        if np.array_equal(group, before):
            break
    _, first_corner, new_index = np.unique(group, return_index=True, return_inverse=True)
    return v[f.ravel()[first_corner]], new_index.reshape(count, 3).astype(np.int64)


def backface_mask(vertices: ArrayLike, faces: ArrayLike, eye: ArrayLike) -> np.ndarray:
    """Which faces turn their front side towards the eye (the ones to keep).

    Face ``(a, b, c)`` with normal ``n`` faces the eye when
    ``(eye - a) . n > 0``. Back-face culling draws only those faces; a face
    seen exactly edge-on (``= 0``) is culled.

    Parameters
    ----------
    vertices : array_like, shape (V, 3)
        Vertex positions, in the same space as ``eye``.
    faces : array_like, shape (F, 3)
        Vertex indices of each triangle (integers).
    eye : array_like, shape (3,)
        The viewer's position.

    Returns
    -------
    numpy.ndarray of bool, shape (F,)
        True where the face is front-facing.

    Raises
    ------
    ValueError
        For a bad mesh (as :func:`face_normals`) or a bad ``eye``.

    Examples
    --------
    >>> vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    >>> backface_mask(vertices, [[0, 1, 2], [0, 2, 1]], eye=[0, 0, 5])
    array([ True, False])
    """
    v, f = _check_mesh(vertices, faces)
    e = check_vector(eye, "eye", 3)
    cross, _, _, _ = _face_cross(v, f)
    return dot_columns((e - v[f[:, 0]]).T, cross) > 0


def interpolate(values: ArrayLike, bary: ArrayLike) -> np.ndarray:
    """Values inside a triangle from its three vertex values and barycentric weights.

    The point with weights ``(alpha, beta, gamma)`` gets
    ``alpha * values[0] + beta * values[1] + gamma * values[2]``. Gouraud
    shading interpolates colours this way; Phong shading interpolates normals
    and must normalize the result, since a blend of unit vectors is shorter.

    Shapes broadcast as follows:

    ============  ==========  ==========
    ``values``    ``bary``    result
    ============  ==========  ==========
    (3,)          (3,)        ()         one scalar a vertex
    (3,)          (N, 3)      (N,)       (intensities, depths)
    (3, C)        (3,)        (C,)
    (3, C)        (N, 3)      (N, C)     one triangle, N points
    (N, 3, C)     (N, 3)      (N, C)     point i in triangle i
    (N, 3, C)     (3,)        (N, C)     the same weights in every triangle
    ============  ==========  ==========

    Parameters
    ----------
    values : array_like, shape (3,), (3, C) or (N, 3, C)
        The value at each of the three vertices: one number (an intensity
        or a depth, the classic Gouraud case) or C components (a colour, a
        normal, texture coordinates, ...), of one triangle or of N
        triangles. An array (3, 3) is always read as (3, C): scalar values
        of N triangles are written (N, 3, 1).
    bary : array_like, shape (3,) or (N, 3)
        Barycentric weights; each triple must sum to 1 (within 1e-6).
        Weights outside [0, 1] extrapolate and are allowed.

    Returns
    -------
    numpy.ndarray, shape (), (N,), (C,) or (N, C)
        The interpolated values (a 0-d array for scalar values at one point).

    Raises
    ------
    ValueError
        If a shape is wrong, the two N differ, or weights do not sum to 1.

    Examples
    --------
    Gouraud: the centroid of a red, green, blue triangle is grey.

    >>> rgb = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    >>> interpolate(rgb, [1/3, 1/3, 1/3])
    array([0.33333333, 0.33333333, 0.33333333])
    >>> interpolate(rgb, [[1, 0, 0], [0.5, 0.5, 0]])
    array([[1. , 0. , 0. ],
           [0.5, 0.5, 0. ]])

    Gouraud with one intensity a vertex:

    >>> interpolate([1.0, 2.0, 4.0], [0.5, 0.25, 0.25])
    array(2.)
    >>> interpolate([1.0, 2.0, 4.0], [[1, 0, 0], [0, 0.5, 0.5]])
    array([1., 3.])

    Phong: halfway between two perpendicular unit normals the blend has
    length 0.707..., so renormalize before lighting.

    >>> n = interpolate([[1, 0, 0], [0, 1, 0], [0, 0, 1]], [0.5, 0.5, 0])
    >>> n, n / np.linalg.norm(n)
    (array([0.5, 0.5, 0. ]), array([0.70710678, 0.70710678, 0.        ]))
    """
    vals = check_array(values, "values", [(3,), (3, "C"), ("N", 3, "C")])
    w = check_array(bary, "bary", [(3,), ("N", 3)])
    off = np.abs(w.sum(axis=-1) - 1.0) > 1e-6
    if np.any(off):
        where = "" if w.ndim == 1 else f" at index {int(np.flatnonzero(off)[0])}"
        bad = w if w.ndim == 1 else w[np.flatnonzero(off)[0]]
        raise ValueError(f"bary must sum to 1; got {bad} (sum {bad.sum():g}){where}")
    if vals.ndim == 3 and w.ndim == 2 and len(vals) != len(w):
        raise ValueError(
            f"bary must have one row per triangle of values, shape ({len(vals)}, 3); got {w.shape}"
        )
    if vals.ndim == 1:
        return np.asarray(w @ vals, dtype=np.float64)
    # Weights index the vertex axis, which is the second-to-last of values.
    return np.einsum("...k,...kc->...c", w, vals)
