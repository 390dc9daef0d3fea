"""Meshes: the shapes every demo draws, and a reader for Wavefront ``.obj`` files.

A mesh is a pair ``(vertices, faces)``: ``vertices`` float64 of shape
``(V, 3)``, ``faces`` int64 of shape ``(F, 3)`` holding indices into
``vertices``. Every face is listed counter-clockwise as seen from outside, so
the right-hand rule gives the outward normal (the convention of
:func:`graphics.shading.face_normals` and of back-face culling). Vertices are
shared between the faces that meet there, so smooth shading can average
their normals.

The generated shapes are centred at the origin with ``z`` as their axis, the
polar axis of :func:`graphics.textures.spherical_uv` and
:func:`graphics.textures.cylindrical_uv` (rotate them with a model matrix to
stand them on ``y``):

1. :func:`cube` -- the cube ``[-1, 1]^3``, 8 vertices and 12 triangles.
2. :func:`uv_sphere` -- latitude and longitude rings, poles on the ``z`` axis,
   each pole one vertex (a fan of triangles, none degenerate).
3. :func:`torus` -- a ring around the ``z`` axis.
4. :func:`plane` -- a subdivided square in the ``xy`` plane facing ``+z``.
5. :func:`load_obj` -- triangles from a ``.obj`` file, polygons fanned.

For texture coordinates on the sphere use
:func:`graphics.textures.spherical_uv` on the vertices. Its ``u`` jumps from
almost 1 back to 0 across the sectors at ``+x``, and a pole has no ``u`` of its
own: :func:`seamless_uv` turns such per-vertex coordinates into per-corner
ones without the seam, which :func:`graphics.render.render` accepts.
"""

from __future__ import annotations

import os

import numpy as np
from numpy.typing import ArrayLike

from graphics._checks import check_array, check_faces, check_int, check_scalar

__all__ = [
    "cube",
    "uv_sphere",
    "torus",
    "plane",
    "seamless_uv",
    "load_obj",
]


def cube() -> tuple[np.ndarray, np.ndarray]:
    """The cube ``[-1, 1]^3`` as 8 shared vertices and 12 outward triangles.

    Vertex ``i`` has coordinate ``x`` from bit 0 of ``i``, ``y`` from bit 1
    and ``z`` from bit 2 (0 gives -1, 1 gives +1). Each square side is split
    into two triangles.

    Returns
    -------
    vertices : numpy.ndarray, shape (8, 3)
        The corners.
    faces : numpy.ndarray of int64, shape (12, 3)
        Triangles, counter-clockwise seen from outside.

    Examples
    --------
    >>> vertices, faces = cube()
    >>> vertices[[0, 1, 2, 4]]
    array([[-1., -1., -1.],
           [ 1., -1., -1.],
           [-1.,  1., -1.],
           [-1., -1.,  1.]])
    >>> faces.shape
    (12, 3)
    """
    index = np.arange(8)
    bits = np.stack([index & 1, (index >> 1) & 1, (index >> 2) & 1], axis=1)
    vertices = 2.0 * bits - 1.0
    # Each side as a quad (a, b, c, d), counter-clockwise seen from outside.
    quads = np.array(
        [
            [0, 4, 6, 2],  # x = -1
            [1, 3, 7, 5],  # x = +1
            [0, 1, 5, 4],  # y = -1
            [2, 6, 7, 3],  # y = +1
            [0, 2, 3, 1],  # z = -1
            [4, 5, 7, 6],  # z = +1
        ],
        dtype=np.int64,
    )
    return vertices, _split_quads(quads)


def _split_quads(quads: np.ndarray) -> np.ndarray:
    """Two triangles (a, b, c) and (a, c, d) per quad (a, b, c, d), keeping the winding."""
    first = quads[:, [0, 1, 2]]
    second = quads[:, [0, 2, 3]]
    return np.stack([first, second], axis=1).reshape(-1, 3)


def uv_sphere(n_lat: int = 16, n_lon: int = 32, radius: float = 1.0) -> tuple[np.ndarray, ...]:
    """A sphere from ``n_lat`` latitude bands and ``n_lon`` longitude sectors.

    The poles are single vertices on the ``z`` axis: vertex 0 is the north
    pole ``(0, 0, radius)``, the last vertex the south pole. In between lie
    ``n_lat - 1`` rings of ``n_lon`` vertices; ring ``i`` (from the north) is at
    polar angle ``theta = pi * i / n_lat`` and vertex ``j`` of a ring at
    longitude ``phi = 2 pi j / n_lon``, measured from ``+x`` towards ``+y``
    (the ``u`` of :func:`graphics.textures.spherical_uv` is ``phi / 2 pi``):
    ``(r sin(theta) cos(phi), r sin(theta) sin(phi), r cos(theta))``. The
    caps are fans of triangles around the poles, the bands quads split in two,
    so there are ``n_lon * (n_lat - 1) + 2`` vertices and
    ``2 * n_lon * (n_lat - 1)`` faces, none degenerate.

    Parameters
    ----------
    n_lat : int, optional
        Number of latitude bands from pole to pole, at least 2.
    n_lon : int, optional
        Number of sectors around the ``z`` axis, at least 3.
    radius : float, optional
        Sphere radius, positive.

    Returns
    -------
    vertices : numpy.ndarray, shape (V, 3)
        Points on the sphere, shared by neighbouring faces.
    faces : numpy.ndarray of int64, shape (F, 3)
        Triangles, counter-clockwise seen from outside.

    Raises
    ------
    ValueError
        If ``n_lat < 2``, ``n_lon < 3`` or ``radius <= 0``.

    Examples
    --------
    The octahedron is the coarsest such sphere:

    >>> vertices, faces = uv_sphere(2, 4)
    >>> vertices
    array([[ 0.,  0.,  1.],
           [ 1.,  0.,  0.],
           [ 0.,  1.,  0.],
           [-1.,  0.,  0.],
           [ 0., -1.,  0.],
           [ 0.,  0., -1.]])
    >>> faces
    array([[0, 1, 2],
           [0, 2, 3],
           [0, 3, 4],
           [0, 4, 1],
           [5, 2, 1],
           [5, 3, 2],
           [5, 4, 3],
           [5, 1, 4]])
    """
    n_lat = check_int(n_lat, "n_lat", low=2)
    n_lon = check_int(n_lon, "n_lon", low=3)
    radius = check_scalar(radius, "radius", low=0, low_open=True)
    theta = np.pi * np.arange(1, n_lat) / n_lat
    phi = 2 * np.pi * np.arange(n_lon) / n_lon
    # Rounded so that the octahedron and the equator come out exact (cos(pi/2) is 6e-17).
    sin_t, cos_t = _clean(np.sin(theta)), _clean(np.cos(theta))
    sin_p, cos_p = _clean(np.sin(phi)), _clean(np.cos(phi))
    rings = np.stack(
        [
            np.outer(sin_t, cos_p),
            np.outer(sin_t, sin_p),
            np.broadcast_to(cos_t[:, None], (n_lat - 1, n_lon)),
        ],
        axis=-1,
    ).reshape(-1, 3)
    vertices = radius * np.concatenate([[[0.0, 0.0, 1.0]], rings, [[0.0, 0.0, -1.0]]])

    south = len(vertices) - 1
    j = np.arange(n_lon)
    ring = 1 + np.arange(n_lat - 1)[:, None] * n_lon  # first vertex of each ring
    here, nxt = ring + j, ring + (j + 1) % n_lon  # (n_lat - 1, n_lon) each
    # Seen from outside, north is up and phi grows to the right.
    north_cap = np.stack([np.zeros(n_lon, np.int64), here[0], nxt[0]], axis=1)
    south_cap = np.stack([np.full(n_lon, south), nxt[-1], here[-1]], axis=1)
    quads = np.stack([here[:-1], here[1:], nxt[1:], nxt[:-1]], axis=-1).reshape(-1, 4)
    faces = np.concatenate([north_cap, _split_quads(quads), south_cap]).astype(np.int64)
    return vertices, faces


def _clean(x: np.ndarray) -> np.ndarray:
    """Round away the last-bit noise of sin/cos at multiples of pi/2."""
    return np.where(np.abs(x) < 1e-15, 0.0, np.round(x, 15))


def torus(
    major_radius: float = 1.0,
    minor_radius: float = 0.25,
    n_major: int = 32,
    n_minor: int = 16,
) -> tuple[np.ndarray, np.ndarray]:
    """A torus around the ``z`` axis: a tube of radius ``minor_radius`` on a ring.

    The tube's centre line is the circle of radius ``major_radius`` in the
    ``xy`` plane. Vertex ``i * n_minor + j`` sits at angle
    ``u = 2 pi i / n_major`` around the ``z`` axis (from ``+x`` towards ``+y``)
    and angle ``v = 2 pi j / n_minor`` around the tube (from outward towards
    ``+z``): ``((R + r cos v) cos u, (R + r cos v) sin u, r sin v)``. There are
    ``n_major * n_minor`` vertices and twice as many faces.

    Parameters
    ----------
    major_radius : float, optional
        Radius ``R`` of the ring, larger than ``minor_radius``.
    minor_radius : float, optional
        Radius ``r`` of the tube, positive.
    n_major : int, optional
        Segments around the ring, at least 3.
    n_minor : int, optional
        Segments around the tube, at least 3.

    Returns
    -------
    vertices : numpy.ndarray, shape (V, 3)
        Points on the torus.
    faces : numpy.ndarray of int64, shape (F, 3)
        Triangles, counter-clockwise seen from outside.

    Raises
    ------
    ValueError
        If a radius is not positive, ``minor_radius >= major_radius`` (the
        surface would cross itself) or a count is below 3.

    Examples
    --------
    >>> vertices, faces = torus(2.0, 0.5, 4, 4)
    >>> vertices[:4]
    array([[ 2.5,  0. ,  0. ],
           [ 2. ,  0. ,  0.5],
           [ 1.5,  0. ,  0. ],
           [ 2. ,  0. , -0.5]])
    >>> len(vertices) - 3 * len(faces) // 2 + len(faces)  # V - E + F
    0
    """
    major = check_scalar(major_radius, "major_radius", low=0, low_open=True)
    minor = check_scalar(minor_radius, "minor_radius", low=0, low_open=True)
    if minor >= major:
        raise ValueError(
            f"minor_radius must be smaller than major_radius ({major:g}); got {minor:g}"
        )
    n_major = check_int(n_major, "n_major", low=3)
    n_minor = check_int(n_minor, "n_minor", low=3)
    u = 2 * np.pi * np.arange(n_major) / n_major
    v = 2 * np.pi * np.arange(n_minor) / n_minor
    sin_u, cos_u = _clean(np.sin(u))[:, None], _clean(np.cos(u))[:, None]
    sin_v, cos_v = _clean(np.sin(v))[None, :], _clean(np.cos(v))[None, :]
    ring = major + minor * cos_v
    vertices = np.stack(
        [ring * cos_u, ring * sin_u, np.broadcast_to(minor * sin_v, (n_major, n_minor))],
        axis=-1,
    ).reshape(-1, 3)

    i = np.arange(n_major)[:, None]
    j = np.arange(n_minor)[None, :]
    a = i * n_minor + j
    b = ((i + 1) % n_major) * n_minor + j  # one step around the ring
    c = ((i + 1) % n_major) * n_minor + (j + 1) % n_minor
    d = i * n_minor + (j + 1) % n_minor  # one step around the tube
    # u grows to the right, v upwards on the outside: (a, b, c, d) is counter-clockwise.
    quads = np.stack([a, b, c, d], axis=-1).reshape(-1, 4)
    return vertices, _split_quads(quads).astype(np.int64)


def plane(size: float = 2.0, subdivisions: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """A square of side ``size`` in the ``xy`` plane, centred at the origin, facing ``+z``.

    The square is cut into ``subdivisions x subdivisions`` cells of two
    triangles each. Vertex ``i * (subdivisions + 1) + j`` lies at
    ``x = -size/2 + j * size / subdivisions`` and
    ``y = -size/2 + i * size / subdivisions``, so ``(x / size + 0.5,
    y / size + 0.5)`` is a natural ``uv``. The plane is open: seen from
    behind (``-z``) its faces are back faces.

    Parameters
    ----------
    size : float, optional
        Side length, positive.
    subdivisions : int, optional
        Cells along each side, at least 1.

    Returns
    -------
    vertices : numpy.ndarray, shape ((subdivisions + 1) ** 2, 3)
        Grid points, ``z = 0``.
    faces : numpy.ndarray of int64, shape (2 * subdivisions ** 2, 3)
        Triangles, counter-clockwise seen from ``+z``.

    Raises
    ------
    ValueError
        If ``size <= 0`` or ``subdivisions < 1``.

    Examples
    --------
    >>> vertices, faces = plane(2.0, 1)
    >>> vertices
    array([[-1., -1.,  0.],
           [ 1., -1.,  0.],
           [-1.,  1.,  0.],
           [ 1.,  1.,  0.]])
    >>> faces
    array([[0, 1, 3],
           [0, 3, 2]])
    """
    size = check_scalar(size, "size", low=0, low_open=True)
    n = check_int(subdivisions, "subdivisions", low=1)
    coords = np.linspace(-size / 2, size / 2, n + 1)
    y, x = np.meshgrid(coords, coords, indexing="ij")
    vertices = np.stack([x, y, np.zeros_like(x)], axis=-1).reshape(-1, 3)
    i = np.arange(n)[:, None]
    j = np.arange(n)[None, :]
    a = i * (n + 1) + j
    # Seen from +z, x grows to the right and y upwards: right, then up, is counter-clockwise.
    quads = np.stack([a, a + 1, a + n + 2, a + n + 1], axis=-1).reshape(-1, 4)
    return vertices, _split_quads(quads).astype(np.int64)


def seamless_uv(uv: ArrayLike, faces: ArrayLike) -> np.ndarray:
    """Per-corner texture coordinates without the wrap-around seam of ``u``.

    Shared vertices can hold only one ``u``, so on a closed surface the faces
    that cross the line where ``u`` wraps from 1 back to 0 interpolate
    backwards through the whole texture. Giving each face corner its own
    ``uv`` fixes it: in every face, a corner whose ``u`` is more than 0.5
    below the face's largest gets 1 added (with repeat wrapping that is the
    same texel). A corner at a pole (``v`` equal to 0 or 1, where every ``u``
    is the same point) takes the mean ``u`` of the face's other corners, so
    the texture does not swirl into the pole.

    Parameters
    ----------
    uv : array_like, shape (V, 2)
        Per-vertex texture coordinates, ``u`` in [0, 1).
    faces : array_like, shape (F, 3)
        Triangles as vertex indices.

    Returns
    -------
    numpy.ndarray, shape (F, 3, 2)
        ``uv`` of each corner of each face.

    Raises
    ------
    ValueError
        If a shape is wrong or an index is out of range.

    Examples
    --------
    A face across the seam (u = 0.9 and 0.0) and one at the north pole:

    >>> uv = [[0.9, 0.5], [0.0, 0.5], [0.0, 0.6], [0.5, 1.0], [0.1, 0.6]]
    >>> seamless_uv(uv, [[0, 1, 2], [3, 2, 4]])
    array([[[0.9 , 0.5 ],
            [1.  , 0.5 ],
            [1.  , 0.6 ]],
    <BLANKLINE>
           [[0.05, 1.  ],
            [0.  , 0.6 ],
            [0.1 , 0.6 ]]])
    """
    coords = check_array(uv, "uv", ("V", 2))
    f = check_faces(faces, len(coords), "uv")
    corners = coords[f].copy()  # (F, 3, 2)
    u, v = corners[..., 0], corners[..., 1]
    pole = (v == 0.0) | (v == 1.0)
    # Unwrap first, ignoring pole corners, whose u means nothing.
    top = np.where(pole, -np.inf, u).max(axis=1, keepdims=True)
    u += np.where(~pole & (u < top - 0.5), 1.0, 0.0)
    others = np.where(pole, 0.0, u)
    count = np.maximum((~pole).sum(axis=1, keepdims=True), 1)
    u[:] = np.where(pole, others.sum(axis=1, keepdims=True) / count, u)
    return corners


def load_obj(path: str | os.PathLike[str]) -> tuple[np.ndarray, np.ndarray]:
    """Read the vertices and faces of a Wavefront ``.obj`` file as triangles.

    Only ``v`` (position) and ``f`` (face) statements are used; texture
    coordinates, normals, groups, materials and everything else are skipped,
    and ``#`` starts a comment. A face corner may be written ``v``, ``v/vt``,
    ``v/vt/vn`` or ``v//vn``; only ``v`` is kept. Indices count from 1, and a
    negative index counts back from the last vertex defined so far (``-1`` is
    the latest). A polygon with ``k > 3`` corners is split into the fan
    ``(0, i, i + 1)``, which keeps its winding and is right for convex
    polygons. A ``v`` with a fourth (weight) or more numbers keeps the first
    three.

    Parameters
    ----------
    path : str or os.PathLike
        The file to read (UTF-8 text).

    Returns
    -------
    vertices : numpy.ndarray, shape (V, 3)
        Vertex positions in file order.
    faces : numpy.ndarray of int64, shape (F, 3)
        Triangles as 0-based vertex indices.

    Raises
    ------
    ValueError
        For a malformed ``v`` or ``f`` line (too few numbers, something that
        is not a number, fewer than three corners, index 0 or out of range);
        the message gives the file, the line number and the line.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> text = "# a square\\nv 0 0 0\\nv 1 0 0\\nv 1 1 0\\nv 0 1 0\\nf 1/1 2/2 3/3 -1/4\\n"
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     file = pathlib.Path(tmp, "square.obj")
    ...     _ = file.write_text(text)
    ...     vertices, faces = load_obj(file)
    >>> faces
    array([[0, 1, 2],
           [0, 2, 3]])
    >>> vertices.shape
    (4, 3)
    """
    vertices: list[list[float]] = []
    faces: list[tuple[int, int, int]] = []
    with open(path, encoding="utf-8") as file:
        # Sequential by nature: a negative index depends on the vertices read so far.
        for number, raw in enumerate(file, start=1):
            line = raw.split("#", 1)[0].strip()
            if not line:
                continue
            keyword, *fields = line.split()
            if keyword == "v":
                vertices.append(_obj_vertex(fields, path, number, raw))
            elif keyword == "f":
                corners = [_obj_index(f, len(vertices), path, number, raw) for f in fields]
                if len(corners) < 3:
                    raise ValueError(
                        _obj_error(path, number, raw, "a face needs 3 or more corners")
                    )
                faces.extend(
                    (corners[0], corners[k], corners[k + 1]) for k in range(1, len(corners) - 1)
                )
    return (
        np.array(vertices, dtype=np.float64).reshape(-1, 3),
        np.array(faces, dtype=np.int64).reshape(-1, 3),
    )


def _obj_error(path: ArrayLike, number: int, raw: str, what: str) -> str:
    return f"path {os.fspath(path)!r} line {number}: {what}; got {raw.strip()!r}"


def _obj_vertex(fields: list[str], path: ArrayLike, number: int, raw: str) -> list[float]:
    if len(fields) < 3:
        raise ValueError(_obj_error(path, number, raw, "a vertex needs 3 coordinates"))
    try:
        xyz = [float(f) for f in fields[:3]]
    except ValueError:
        raise ValueError(
            _obj_error(path, number, raw, "vertex coordinates must be numbers")
        ) from None
    if not all(np.isfinite(xyz)):
        raise ValueError(_obj_error(path, number, raw, "vertex coordinates must be finite"))
    return xyz


def _obj_index(field: str, count: int, path: ArrayLike, number: int, raw: str) -> int:
    """The 0-based vertex index of one face corner ``v``, ``v/vt``, ``v/vt/vn`` or ``v//vn``."""
    parts = field.split("/")
    if len(parts) > 3 or any(
        not p.lstrip("-").isdigit() for p in parts[:1] + [p for p in parts[1:] if p]
    ):
        raise ValueError(_obj_error(path, number, raw, f"bad face corner {field!r}"))
    index = int(parts[0])
    if index == 0:
        raise ValueError(_obj_error(path, number, raw, "face indices start at 1, not 0"))
    resolved = index - 1 if index > 0 else count + index
    if not 0 <= resolved < count:
        raise ValueError(
            _obj_error(
                path, number, raw, f"face index {index} out of range for {count} vertices so far"
            )
        )
    return resolved
