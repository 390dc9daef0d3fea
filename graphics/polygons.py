"""Polygons: orientation, area, triangulation by ear clipping, barycentric coordinates.

The lecture's order:

1. the orientation test :func:`ccw` (a cross product), from which everything
   else is built: :func:`polygon_area` (the shoelace formula) and
   :func:`point_in_triangle`;
2. triangulation by ear clipping. An *ear* of a simple polygon is a convex
   vertex ``b`` whose triangle ``(a, b, c)`` with its two neighbours holds no
   other vertex; cutting it off leaves a simple polygon with one vertex fewer,
   and every simple polygon with more than three vertices has at least two
   ears (Meisters' two-ears theorem), so clipping ``n - 3`` ears and keeping
   the last triangle gives the ``n - 2`` triangles of a triangulation.
   :func:`triangulate_naive` is the simple implementation, O(n³): each ear
   test looks at every other vertex. :func:`triangulate` is the refinement,
   O(n²): it keeps the convex and reflex vertices apart, tests an ear only
   against the reflex ones (a vertex inside an ear triangle implies a reflex
   vertex inside it) and, after a clip, recomputes only the two neighbours.
   The notes call an O(n) method "optimal": Chazelle's linear-time algorithm
   (1991) does exist, but it is too intricate to be practical and is not
   used; ear clipping, O(n²), is what practical libraries (such as mapbox's
   earcut) implement, and O(n log n) methods (monotone pieces, trapezoidal
   decomposition) are the usual next step.
3. barycentric coordinates, by sub-areas (:func:`barycentric`) and by
   Cramer's rule (:func:`barycentric_cramer`), with γ = 1 − α − β (the notes
   have a sign error there).

Conventions of this module
--------------------------
* A polygon is an array of shape ``(N, 2)``, its vertices in order, the ring
  closed implicitly (do not repeat the first vertex at the end).
* Orientation is counter-clockwise positive: ``ccw(a, b, c) > 0`` when ``c``
  lies to the left of the line from ``a`` to ``b``.
* Triangulations return ``int64`` arrays of shape ``(N - 2, 3)`` whose rows
  index the polygon's vertices *as given*, each triangle counter-clockwise,
  whatever the polygon's orientation.
* Barycentric coordinates are returned as ``(α, β, γ)``, the weights of
  ``a``, ``b`` and ``c``: ``p = α a + β b + γ c`` and ``α + β + γ = 1``.
"""

from __future__ import annotations

import heapq
import math

import numpy as np
from numpy.typing import ArrayLike

from graphics._checks import (
    ZERO_AREA,
    check_array,
    check_points,
    check_vector,
    is_zero_area,
    is_zero_area_triangle,
)
from graphics._geometry import twice_area

__all__ = [
    "ccw",
    "polygon_area",
    "point_in_triangle",
    "triangulate_naive",
    "triangulate",
    "barycentric",
    "barycentric_cramer",
]

_POINT_SHAPES = [(2,), ("N", 2)]

# ---------------------------------------------------------------------------
# Orientation and area
# ---------------------------------------------------------------------------


def ccw(a: ArrayLike, b: ArrayLike, c: ArrayLike) -> float | np.ndarray:
    """Twice the signed area of the triangle ``abc``: the orientation test.

    ``(b - a) × (c - a)``, the z component of the cross product: positive
    when ``a, b, c`` turn counter-clockwise, negative when clockwise, zero
    when the three points are collinear.

    Parameters
    ----------
    a, b, c : array_like, shape (2,) or (N, 2)
        The three points; several rows broadcast against each other.

    Returns
    -------
    float or numpy.ndarray, shape (N,)
        A float when every argument is a single point, else one value a row.

    Raises
    ------
    ValueError
        If an argument is not of shape (2,) or (N, 2), is not finite, or the
        row counts do not broadcast.

    Examples
    --------
    >>> ccw([0, 0], [1, 0], [0, 1])
    1.0
    >>> ccw([0, 0], [0, 1], [1, 0])
    -1.0
    >>> ccw([0, 0], [1, 1], [[2, 2], [2, 3], [3, 2]])
    array([ 0.,  1., -1.])
    """
    a_ = check_array(a, "a", _POINT_SHAPES)
    b_ = check_array(b, "b", _POINT_SHAPES)
    c_ = check_array(c, "c", _POINT_SHAPES)
    _check_broadcast(a=a_, b=b_, c=c_)
    result = _cross(a_, b_, c_)
    return float(result) if result.ndim == 0 else result


def _cross(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """``(b - a) × (c - a)`` on arrays of shape (..., 2), no checks."""
    return twice_area(a[..., 0], a[..., 1], b[..., 0], b[..., 1], c[..., 0], c[..., 1])


def _check_broadcast(**arrays: np.ndarray) -> tuple[int, ...]:
    """The broadcast row shape of several (2,) / (N, 2) arrays, or a ValueError."""
    try:
        return np.broadcast_shapes(*(arr.shape[:-1] for arr in arrays.values()))
    except ValueError:
        shapes = ", ".join(f"{name} {arr.shape}" for name, arr in arrays.items())
        raise ValueError(
            f"{', '.join(arrays)} must have the same number of rows (or be single points); "
            f"got {shapes}"
        ) from None


def polygon_area(polygon: ArrayLike) -> float:
    """Signed area of a polygon by the shoelace formula, positive when counter-clockwise.

    ``A = ½ Σ (x_i y_{i+1} − x_{i+1} y_i)``, the sum of the signed areas of
    the triangles ``(v_0, v_i, v_{i+1})``; the coordinates are taken relative
    to the first vertex first, which leaves the area unchanged and keeps the
    rounding small for polygons far from the origin.

    Parameters
    ----------
    polygon : array_like, shape (N, 2)
        The vertices in order, N ≥ 3; the ring closes by itself.

    Returns
    -------
    float
        The signed area; for a self-intersecting polygon, the area weighted
        by winding number.

    Raises
    ------
    ValueError
        If ``polygon`` is not of shape (N, 2), has fewer than 3 vertices or is
        not finite.

    Examples
    --------
    >>> polygon_area([[0, 0], [2, 0], [2, 1], [0, 1]])
    2.0
    >>> polygon_area([[0, 0], [0, 1], [2, 1], [2, 0]])
    -2.0
    """
    vertices = _check_polygon(polygon)
    return _shoelace(vertices)


def _check_polygon(polygon: ArrayLike) -> np.ndarray:
    vertices = check_points(polygon, "polygon", 2)
    if len(vertices) < 3:
        raise ValueError(f"polygon must have at least 3 vertices; got {len(vertices)}")
    return vertices


def _shoelace(vertices: np.ndarray) -> float:
    rel = vertices - vertices[0]
    x, y = rel[:, 0], rel[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


# ---------------------------------------------------------------------------
# Point in triangle
# ---------------------------------------------------------------------------


def point_in_triangle(p: ArrayLike, a: ArrayLike, b: ArrayLike, c: ArrayLike) -> bool | np.ndarray:
    """Whether ``p`` lies in the closed triangle ``abc`` (edges and corners included).

    ``p`` is inside when the three sub-triangles ``(p, b, c)``,
    ``(a, p, c)`` and ``(a, b, p)`` do not have opposite orientations: all
    their signed areas are ≥ 0, or all ≤ 0, so either orientation of ``abc``
    works. The decision is exact on the float64 values, with no tolerance: a
    point counts as on an edge when its sub-area computes to exactly zero,
    which is the same sign test :func:`barycentric` makes, so a point is
    inside exactly when its barycentric coordinates are all ≥ 0. A
    degenerate (zero-area) triangle contains the points of the segment
    spanned by its corners.

    Parameters
    ----------
    p : array_like, shape (2,) or (N, 2)
        The point or points to test.
    a, b, c : array_like, shape (2,)
        The triangle's corners, in either orientation.

    Returns
    -------
    bool or numpy.ndarray of bool, shape (N,)
        A bool for one point, else one value a row of ``p``.

    Raises
    ------
    ValueError
        If ``p`` is not of shape (2,) or (N, 2), a corner not of shape (2,),
        or any is not finite.

    Examples
    --------
    >>> a, b, c = [0, 0], [2, 0], [0, 2]
    >>> point_in_triangle([0.5, 0.5], a, b, c)
    True
    >>> point_in_triangle([[1, 1], [2, 0], [1.5, 1], [-1, 0]], a, b, c)
    array([ True,  True, False, False])
    """
    p_ = check_array(p, "p", _POINT_SHAPES)
    a_, b_, c_ = (check_vector(v, name, 2) for v, name in ((a, "a"), (b, "b"), (c, "c")))
    areas = _sub_areas(p_, a_, b_, c_)
    inside = np.all(areas >= 0, axis=-1) | np.all(areas <= 0, axis=-1)
    # The sign test alone accepts the whole line through a degenerate triangle;
    # the bounding box cuts it back to the segment (and changes nothing otherwise).
    corners = np.stack([a_, b_, c_])
    inside &= np.all((p_ >= corners.min(axis=0)) & (p_ <= corners.max(axis=0)), axis=-1)
    return bool(inside) if inside.ndim == 0 else inside


def _sub_areas(p: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Twice the signed areas of ``(p, b, c)``, ``(a, p, c)``, ``(a, b, p)``, shape (..., 3).

    Each is the triangle ``abc`` with one corner moved to ``p``, so each is
    proportional to the weight of the corner it replaces.
    """
    return np.stack([_cross(p, b, c), _cross(a, p, c), _cross(a, b, p)], axis=-1)


# ---------------------------------------------------------------------------
# Triangulation: the simple O(n³) ear clipping
# ---------------------------------------------------------------------------


def triangulate_naive(polygon: ArrayLike) -> np.ndarray:
    """Triangulate a simple polygon by ear clipping, the simple O(n³) way.

    Walk around the polygon; a vertex is an ear when it is strictly convex
    and its triangle with its two neighbours holds no other remaining vertex
    (on the boundary counts as holding); clip it and go on. Each ear test
    looks at all the remaining vertices, and up to n tests may fail before an
    ear turns up, so the worst case is O(n³). :func:`triangulate` returns a
    result under the same contract in O(n²).

    Parameters
    ----------
    polygon : array_like, shape (N, 2)
        A simple polygon, clockwise or counter-clockwise, N ≥ 3; collinear
        vertices are allowed, repeated consecutive vertices are not.

    Returns
    -------
    numpy.ndarray of int64, shape (N - 2, 3)
        Vertex indices into ``polygon``, each triangle counter-clockwise and
        of positive area; the areas add up to ``abs(polygon_area(polygon))``.

    Raises
    ------
    ValueError
        If ``polygon`` is not of shape (N, 2), has fewer than 3 vertices, is
        not finite, repeats a vertex consecutively, has zero area, or is not
        simple (no ear can be found).

    See Also
    --------
    triangulate : the same result contract in O(n²).

    Examples
    --------
    An L shape; vertex 3 is the reflex corner, and vertex 0 is no ear at
    first because vertex 3 lies on the edge of its triangle (5, 0, 1):

    >>> L = [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]]
    >>> triangulate_naive(L)
    array([[0, 1, 2],
           [0, 2, 3],
           [0, 3, 4],
           [0, 4, 5]])
    """
    vertices, order = _prepare_polygon(polygon)
    remaining = list(range(len(vertices)))
    triangles = []
    i = 0
    failures = 0
    while len(remaining) > 3:
        m = len(remaining)
        i %= m
        a, b, c = remaining[i - 1], remaining[i], remaining[(i + 1) % m]
        if _is_ear_naive(vertices, remaining, a, b, c):
            triangles.append((a, b, c))
            # The next candidate is c, which now sits at index i.
            del remaining[i]
            failures = 0
        else:
            i += 1
            failures += 1
            if failures > m:
                raise _not_simple(len(remaining))
    a, b, c = remaining
    if _cross(vertices[a], vertices[b], vertices[c]) <= 0:
        raise _not_simple(3)
    triangles.append((a, b, c))
    return _finish(vertices, order, np.array(triangles, dtype=np.int64))


def _is_ear_naive(vertices: np.ndarray, remaining: list[int], a: int, b: int, c: int) -> bool:
    pa, pb, pc = vertices[a], vertices[b], vertices[c]
    if _cross(pa, pb, pc) <= 0:
        return False
    others = vertices[[v for v in remaining if v != a and v != b and v != c]]
    areas = _sub_areas(others, pa, pb, pc)
    return not np.any(np.all(areas >= 0, axis=1))


# ---------------------------------------------------------------------------
# Triangulation: O(n²) ear clipping with convex / reflex bookkeeping
# ---------------------------------------------------------------------------


def triangulate(polygon: ArrayLike) -> np.ndarray:
    """Triangulate a simple polygon by ear clipping in O(n²).

    The refinement of :func:`triangulate_naive` the lecture calls "track
    convex and concave list":

    1. keep the remaining vertices in a ring (``prev`` and ``next_``), so a
       clip is O(1);
    2. sort every vertex once into the convex list (``ccw(prev, v, next) >
       0``, the candidate ears) or the reflex list (the rest: collinear
       vertices count as reflex, so they are never clipped and always tested
       against);
    3. take a candidate and test it against the **reflex** vertices only: if
       any vertex lies in a candidate's triangle, a reflex one does;
    4. clip an ear and reclassify its two neighbours only, the one angle each
       that changed (a reflex one may turn convex and become a candidate);
       the other vertices' ears are unchanged.

    So each vertex is tested when it first is convex and again each time a
    neighbour is clipped: O(n) tests, each against at most n reflex vertices,
    O(n²) in all (the naive method retests every vertex after each clip).
    Candidates are taken shortest diagonal first, which keeps the triangles
    small and well shaped and works the same on any shape, where walking
    round the polygon can fail the same tests over and over on a spiral or a
    comb. The reflex list is kept in a uniform grid of buckets
    (``_ReflexGrid``), so a test visits only the reflex vertices near the
    triangle; on ordinary polygons that makes the whole close to linear.

    Parameters
    ----------
    polygon : array_like, shape (N, 2)
        A simple polygon, clockwise or counter-clockwise, N ≥ 3; collinear
        vertices are allowed, repeated consecutive vertices are not. It is
        not modified.

    Returns
    -------
    numpy.ndarray of int64, shape (N - 2, 3)
        Vertex indices into ``polygon`` as given, each triangle
        counter-clockwise; the areas add up to ``abs(polygon_area(polygon))``.

    Raises
    ------
    ValueError
        If ``polygon`` is not of shape (N, 2), has fewer than 3 vertices, is
        not finite, repeats a vertex consecutively, has zero area, or is not
        simple.

    Notes
    -----
    Only strictly convex vertices are clipped, so no triangle has zero area:
    a collinear vertex is removed later by a triangle that uses it as a
    corner with positive area, and this is always possible (a simple polygon
    with positive area has a triangulation without degenerate triangles,
    whose leaves are such ears). Clockwise input is triangulated in reversed
    order and the indices mapped back. Simplicity is not checked in full (that
    costs more than the triangulation); a polygon that is not simple is
    reported when no ear can be found or when the triangles' areas do not add
    up to the polygon's, and may otherwise give a meaningless result.

    Examples
    --------
    >>> square = [[0, 0], [1, 0], [1, 1], [0, 1]]
    >>> triangulate(square)
    array([[3, 0, 1],
           [3, 1, 2]])

    Clockwise input still gives counter-clockwise triangles:

    >>> tri = triangulate(square[::-1])
    >>> [ccw(*np.array(square[::-1])[t]) for t in tri]
    [1.0, 1.0]
    """
    vertices, order = _prepare_polygon(polygon)
    n = len(vertices)
    # The clipping loop is sequential (each clip changes the next test), so it
    # runs on Python floats and lists, much faster than numpy scalars one at a
    # time; the set-up and the final check are vectorized.
    xs, ys = vertices[:, 0].tolist(), vertices[:, 1].tolist()

    def turn(a: int, b: int, c: int) -> float:
        """``ccw`` of three vertices: positive where ``b`` is a convex corner."""
        return twice_area(xs[a], ys[a], xs[b], ys[b], xs[c], ys[c])

    def candidate(v: int) -> tuple[float, int, int, int]:
        """A candidate ear: its diagonal's squared length, the vertex and its neighbours."""
        a, c = prev[v], next_[v]
        dx, dy = xs[c] - xs[a], ys[c] - ys[a]
        return dx * dx + dy * dy, v, a, c

    # Step 1: the ring. Step 2: the convex and reflex lists.
    prev, next_ = [n - 1, *range(n - 1)], [*range(1, n), 0]
    corner = _cross(vertices[prev], vertices, vertices[next_])
    reflex = _ReflexGrid(vertices, np.flatnonzero(corner <= 0).tolist())
    convex = [candidate(v) for v in np.flatnonzero(corner > 0).tolist()]
    heapq.heapify(convex)

    triangles: list[tuple[int, int, int]] = []
    removed = [False] * n
    # A candidate that fails is not retested (clipping elsewhere does not
    # change its triangle); it waits here only as a guard against rounding,
    # for one more round if the candidates run out before the end.
    failed: list[tuple[float, int, int, int]] = []
    clipped_since_retry = True
    while len(triangles) < n - 3:
        if not convex:
            if not clipped_since_retry:
                raise _not_simple(n - len(triangles))
            convex, failed, clipped_since_retry = failed, [], False
            heapq.heapify(convex)
            continue
        entry = heapq.heappop(convex)
        _, ear, a, c = entry
        # An entry is out of date once its vertex is gone or has new neighbours.
        if removed[ear] or (prev[ear], next_[ear]) != (a, c):
            continue
        # Step 3: the ear test, against the reflex vertices only.
        if reflex.any_inside(a, ear, c):
            failed.append(entry)
            continue
        # Step 4: clip, then reclassify the two neighbours.
        triangles.append((a, ear, c))
        removed[ear] = True
        next_[a], prev[c] = c, a
        clipped_since_retry = True
        for v in (a, c):
            if turn(prev[v], v, next_[v]) > 0:
                reflex.discard(v)
                heapq.heappush(convex, candidate(v))
            elif v not in reflex:
                # Convex cannot turn reflex in exact arithmetic; if rounding
                # says it did, it must be tested against from now on.
                reflex.add(v)
    ear = removed.index(False)
    a, c = prev[ear], next_[ear]
    if turn(a, ear, c) <= 0:
        raise _not_simple(3)
    triangles.append((a, ear, c))
    return _finish(vertices, order, np.array(triangles, dtype=np.int64).reshape(-1, 3))


class _ReflexGrid:
    """The reflex list of :func:`triangulate`: a set of vertices, bucketed in a grid.

    It answers the ear test, "does any reflex vertex lie in this triangle?",
    by looking only at the grid cells under the triangle's bounding box
    instead of at every reflex vertex. Cells are sized to hold about two of
    the initial reflex vertices each. The grid keeps its own records; the
    caller's lists are not touched.
    """

    def __init__(self, vertices: np.ndarray, reflex: list[int]) -> None:
        self.xs = vertices[:, 0].tolist()
        self.ys = vertices[:, 1].tolist()
        low = vertices.min(axis=0)
        high = vertices.max(axis=0)
        extent = np.maximum(high - low, np.finfo(np.float64).tiny)
        per_cell = 2.0
        # Square roots one by one, so that tiny or huge extents cannot underflow
        # or overflow their product.
        cell = math.sqrt(extent[0]) * math.sqrt(extent[1])
        cell *= math.sqrt(per_cell / max(len(reflex), 1))
        self.nx = max(1, min(int(extent[0] / cell) + 1, 1024))
        self.ny = max(1, min(int(extent[1] / cell) + 1, 1024))
        self.x0, self.y0 = float(low[0]), float(low[1])
        self.sx = self.nx / float(extent[0])
        self.sy = self.ny / float(extent[1])
        # A cell holds (index, x, y) entries: the ear test then reads the
        # coordinates with the index instead of looking them up.
        self.cells: list[list[tuple[int, float, float]]] = [[] for _ in range(self.nx * self.ny)]
        self.entry_of: dict[int, tuple[int, tuple[int, float, float]]] = {}
        for v in reflex:
            self.add(v)

    def __contains__(self, v: int) -> bool:
        return v in self.entry_of

    def add(self, v: int) -> None:
        """Put vertex ``v`` in the reflex list."""
        ix = min(int((self.xs[v] - self.x0) * self.sx), self.nx - 1)
        iy = min(int((self.ys[v] - self.y0) * self.sy), self.ny - 1)
        k = iy * self.nx + ix
        entry = (v, self.xs[v], self.ys[v])
        self.cells[k].append(entry)
        self.entry_of[v] = (k, entry)

    def discard(self, v: int) -> None:
        """Take vertex ``v`` out of the reflex list, if it is in it."""
        if v in self.entry_of:
            k, entry = self.entry_of.pop(v)
            self.cells[k].remove(entry)

    def any_inside(self, a: int, b: int, c: int) -> bool:
        """Whether a reflex vertex other than ``a`` and ``c`` lies in the triangle ``abc``.

        ``abc`` is counter-clockwise; on an edge counts as inside.
        """
        xs, ys = self.xs, self.ys
        ax, ay, bx, by, cx, cy = xs[a], ys[a], xs[b], ys[b], xs[c], ys[c]
        x0, y0, sx, sy, nx, ny = self.x0, self.y0, self.sx, self.sy, self.nx, self.ny
        i0 = int((min(ax, bx, cx) - x0) * sx)
        i1 = min(int((max(ax, bx, cx) - x0) * sx), nx - 1)
        j0 = int((min(ay, by, cy) - y0) * sy)
        j1 = min(int((max(ay, by, cy) - y0) * sy), ny - 1)
        cells = self.cells
        abx, aby, bcx, bcy, cax, cay = bx - ax, by - ay, cx - bx, cy - by, ax - cx, ay - cy
        for j in range(j0 * nx, j1 * nx + 1, nx):
            for cell in cells[j + i0 : j + i1 + 1]:
                for p, px, py in cell:
                    # The diagonal c -> a first: the vertices near an ear mostly lie
                    # beyond it, on the side where the rest of the polygon goes on.
                    if (
                        cax * (py - cy) - cay * (px - cx) >= 0
                        and abx * (py - ay) - aby * (px - ax) >= 0
                        and bcx * (py - by) - bcy * (px - bx) >= 0
                        and p != a
                        and p != c
                    ):
                        return True
        return False


# ---------------------------------------------------------------------------
# Shared by both triangulations
# ---------------------------------------------------------------------------


def _prepare_polygon(polygon: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Check a polygon and return it counter-clockwise with the original indices."""
    vertices = _check_polygon(polygon)
    repeated = np.all(vertices == np.roll(vertices, -1, axis=0), axis=1)
    if np.any(repeated):
        i = int(np.flatnonzero(repeated)[0])
        j = (i + 1) % len(vertices)
        raise ValueError(
            "polygon must not repeat a vertex consecutively (the ring closes by itself); "
            f"got vertex {j} equal to vertex {i}: {vertices[i]}"
        )
    area = _shoelace(vertices)
    if is_zero_area(2.0 * area, _extent(vertices) ** 2, terms=len(vertices)):
        raise ValueError(f"polygon must have non-zero area; got {area}")
    order = np.arange(len(vertices))
    if area < 0:
        order = order[::-1].copy()
    return vertices[order], order


def _extent(vertices: np.ndarray) -> float:
    """The larger side of the bounding box: the scale of a polygon's rounding errors."""
    return float(np.max(vertices.max(axis=0) - vertices.min(axis=0)))


def _area_tolerance(vertices: np.ndarray) -> float:
    """How far from its true value a shoelace sum over ``vertices`` may round.

    The area the rule of ``graphics._checks.ZERO_AREA`` calls zero for this polygon.
    """
    return ZERO_AREA / 2.0 * len(vertices) * _extent(vertices) ** 2


def _finish(vertices: np.ndarray, order: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Check the triangles' areas add up to the polygon's and map indices back."""
    corners = vertices[triangles]
    total = 0.5 * float(np.sum(_cross(corners[:, 0], corners[:, 1], corners[:, 2])))
    area = _shoelace(vertices)
    if abs(total - area) > 1e-9 * area + _area_tolerance(vertices):
        raise ValueError(
            f"polygon is not simple: its triangles cover an area of {total}, "
            f"the polygon's area is {area}"
        )
    return order[triangles]


def _not_simple(remaining: int) -> ValueError:
    return ValueError(
        f"polygon is not simple (its edges cross or touch): no ear found among the "
        f"{remaining} vertices left to triangulate"
    )


# ---------------------------------------------------------------------------
# Barycentric coordinates
# ---------------------------------------------------------------------------


def barycentric(p: ArrayLike, a: ArrayLike, b: ArrayLike, c: ArrayLike) -> np.ndarray:
    """Barycentric coordinates of ``p`` in the triangle ``abc``, by sub-areas.

    The weight of each corner is the area of the sub-triangle opposite it,
    with ``p`` in its place, over the whole triangle's area:
    ``α = A(p, b, c) / A(a, b, c)``, ``β = A(a, p, c) / A(a, b, c)``,
    ``γ = A(a, b, p) / A(a, b, c)``, signed, so a point outside the triangle
    gets a negative weight for the corner across the edge it lies beyond.

    Parameters
    ----------
    p : array_like, shape (2,) or (N, 2)
        The point or points.
    a, b, c : array_like, shape (2,)
        The triangle's corners, in either orientation.

    Returns
    -------
    numpy.ndarray, shape (3,) or (N, 3)
        ``(α, β, γ)``, the weights of ``a``, ``b``, ``c``, in the last axis:
        ``p = α a + β b + γ c`` and ``α + β + γ = 1``.

    Raises
    ------
    ValueError
        If an argument has the wrong shape or is not finite, or the triangle
        has zero area (up to rounding: ``|ccw(a, b, c)|`` at most
        8 float64 epsilons times ``|b - a|² + |c - a|²``, the course's one rule).

    Examples
    --------
    >>> a, b, c = [0, 0], [4, 0], [0, 4]
    >>> barycentric([1, 1], a, b, c)
    array([0.5 , 0.25, 0.25])
    >>> barycentric([[0, 0], [2, 2], [4, 4]], a, b, c)
    array([[ 1. ,  0. ,  0. ],
           [ 0. ,  0.5,  0.5],
           [-1. ,  1. ,  1. ]])
    """
    p_, a_, b_, c_ = _check_barycentric_args(p, a, b, c)
    total = _check_triangle_area(a_, b_, c_)
    return _sub_areas(p_, a_, b_, c_) / total


def barycentric_cramer(p: ArrayLike, a: ArrayLike, b: ArrayLike, c: ArrayLike) -> np.ndarray:
    """Barycentric coordinates of ``p`` in the triangle ``abc``, by Cramer's rule.

    ``(α, β, γ)`` solves the 3 × 3 system whose columns are the corners
    lifted to ``(x, y, 1)``::

        | a_x b_x c_x | | α |   | p_x |
        | a_y b_y c_y | | β | = | p_y |
        |  1   1   1  | | γ |   |  1  |

    Cramer's rule gives α and β as determinants with ``p`` in place of the
    first or second column over the system's determinant, and the last row
    then gives γ = 1 − α − β. (The notes print γ = α − β − 1; that is a typo.)

    Parameters
    ----------
    p : array_like, shape (2,) or (N, 2)
        The point or points.
    a, b, c : array_like, shape (2,)
        The triangle's corners, in either orientation.

    Returns
    -------
    numpy.ndarray, shape (3,) or (N, 3)
        ``(α, β, γ)``, the weights of ``a``, ``b``, ``c``, in the last axis,
        as :func:`barycentric` returns them.

    Raises
    ------
    ValueError
        If an argument has the wrong shape or is not finite, or the triangle
        has zero area (the same test as :func:`barycentric`).

    Examples
    --------
    >>> barycentric_cramer([1, 1], [0, 0], [4, 0], [0, 4])
    array([0.5 , 0.25, 0.25])
    """
    p_, a_, b_, c_ = _check_barycentric_args(p, a, b, c)
    _check_triangle_area(a_, b_, c_)
    system = np.ones((3, 3))
    system[:2] = np.column_stack([a_, b_, c_])
    det = np.linalg.det(system)
    points = np.atleast_2d(p_)
    replaced = np.repeat(system[np.newaxis], len(points), axis=0)
    replaced[:, :2, 0] = points
    alpha = np.linalg.det(replaced) / det
    replaced[:, :2, 0] = a_
    replaced[:, :2, 1] = points
    beta = np.linalg.det(replaced) / det
    weights = np.column_stack([alpha, beta, 1.0 - alpha - beta])
    return weights[0] if p_.ndim == 1 else weights


def _check_barycentric_args(
    p: ArrayLike, a: ArrayLike, b: ArrayLike, c: ArrayLike
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    p_ = check_array(p, "p", _POINT_SHAPES)
    return (p_, *(check_vector(v, name, 2) for v, name in ((a, "a"), (b, "b"), (c, "c"))))


def _check_triangle_area(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
    """Twice the signed area of ``abc``; a ValueError when it is zero up to rounding."""
    total = float(_cross(a, b, c))
    if is_zero_area_triangle(a, b, c):
        raise ValueError(
            f"triangle a, b, c must have non-zero area; got a={a}, b={b}, c={c} "
            f"(ccw(a, b, c) = {total})"
        )
    return total
