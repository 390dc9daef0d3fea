"""Rasterization: lines, circles, clipping, polygons and triangles as pixels.

The lecture's order: the incremental (DDA) line, the midpoint line with the
endpoint-order problem solved, the midpoint circle by eight-way symmetry,
Liang–Barsky clipping and how to draw a clipped line without changing its
slope, then polygons by scan line (edge table, active edges, odd parity) and
triangles with their barycentric weights, which the z-buffer in
:mod:`graphics.visibility` uses.

Where the lecture's algorithm is a loop, the loop is here under its own
name and the fast version beside it, tested to give the same pixels; the
fast one's docstring says how it maps onto the loop's steps:

==========================  =================================================
the lecture's loop          without the loop
==========================  =================================================
:func:`line_midpoint_loop`  :func:`line_midpoint` (the decisions in closed form)
:func:`fill_polygon_loop`   :func:`fill_polygon` (all scan lines at once)
:func:`fill_triangle`       :func:`fill_triangles` (all triangles at once,
                            as :mod:`graphics.render` draws a mesh)
==========================  =================================================

Conventions: the centre of pixel ``(x, y)`` is the point ``(x, y)``; window
origin top-left, y down; pixels come back as ``int64`` arrays of ``(x, y)``
rows, masks as ``bool`` arrays indexed ``[y, x]``.

Rules a learner should know
---------------------------
*Midpoint line tie rule.* Where the ideal line passes exactly through the
midpoint between two candidate pixels, the pixel with the **smaller minor
coordinate** is taken, whichever endpoint the walk starts from. That is the
lecture's "change the choice used when d = 0", and it is why
``line_midpoint(p, q)`` and ``line_midpoint(q, p)`` give the same pixels.

*Polygon edge rule (top-left).* A pixel centre is inside when it lies in the
half-open spans of the odd-parity rule: an edge covers the scan lines
``ymin <= y < ymax`` and a span covers ``x_left <= x < x_right``. So a centre
exactly on a left or top edge is in, one on a right or bottom edge is out, and
two polygons (or triangles) sharing an edge never both cover a pixel and never
leave a gap between them.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from graphics._checks import (
    check_array,
    check_int,
    check_points,
    check_scalar,
    check_vector,
    is_zero_area_triangle,
)
from graphics._geometry import barycentric_weights, twice_area

__all__ = [
    "line_dda",
    "line_midpoint_loop",
    "line_midpoint",
    "circle_midpoint",
    "clip_line",
    "line_midpoint_clipped",
    "EdgeTable",
    "edge_table",
    "fill_polygon_loop",
    "fill_polygon",
    "fill_triangle",
    "fill_triangles",
    "fill_triangles_rows",
]


# --------------------------------------------------------------------------
# Lines
# --------------------------------------------------------------------------


def _endpoints(x0: object, y0: object, x1: object, y1: object) -> tuple[int, int, int, int]:
    return check_int(x0, "x0"), check_int(y0, "y0"), check_int(x1, "x1"), check_int(y1, "y1")


def line_dda(x0: int, y0: int, x1: int, y1: int) -> np.ndarray:
    """Pixels of a line by the incremental (DDA) algorithm.

    One pixel per unit step along the major axis (the one with the larger
    extent); the minor coordinate is the ideal line's value there rounded
    half up, ``floor(v + 0.5)``, as the lecture's ``int(y + 0.5)``. The
    lecture adds the slope at every step; here ``v = v0 + m * i`` is computed
    for all steps at once, which gives the same pixels without the
    accumulated rounding error the lecture warns about.

    Ties round up (to the larger minor coordinate) whichever endpoint comes
    first, so swapping the endpoints gives the same pixels; the result
    differs from :func:`line_midpoint` only at exact ties.

    Parameters
    ----------
    x0, y0, x1, y1 : int
        Integer endpoints.

    Returns
    -------
    numpy.ndarray of int64, shape (K, 2)
        ``(x, y)`` pixels in order from ``(x0, y0)`` to ``(x1, y1)``,
        ``K = max(|x1 - x0|, |y1 - y0|) + 1``.

    Raises
    ------
    ValueError
        If an endpoint is not an integer.

    Examples
    --------
    >>> line_dda(0, 0, 4, 2)
    array([[0, 0],
           [1, 1],
           [2, 1],
           [3, 2],
           [4, 2]])
    >>> line_dda(0, 0, 0, -2)
    array([[ 0,  0],
           [ 0, -1],
           [ 0, -2]])
    """
    x0, y0, x1, y1 = _endpoints(x0, y0, x1, y1)
    dx, dy = x1 - x0, y1 - y0
    n = max(abs(dx), abs(dy))
    out = np.empty((n + 1, 2), dtype=np.int64)
    if n == 0:
        out[0] = x0, y0
        return out
    i = np.arange(n + 1, dtype=np.int64)
    # (d * i) / n is exact up to one rounding, which never crosses a half.
    out[:, 0] = np.floor(x0 + (dx * i) / n + 0.5)
    out[:, 1] = np.floor(y0 + (dy * i) / n + 0.5)
    return out


def line_midpoint_loop(x0: int, y0: int, x1: int, y1: int) -> np.ndarray:
    """Pixels of a line by the lecture's midpoint algorithm, step by step.

    The lecture's loop for the first octant (``0 <= dy <= dx``), with its
    integer decision variable:

    1. ``dx = x1 - x0``, ``dy = y1 - y0``, ``d = 2dy - dx``,
       ``incE = 2dy``, ``incNE = 2(dy - dx)``; paint the first pixel;
    2. while ``x < x1``: if the midpoint between the next two candidate
       pixels is above the line (``d < 0``) step east, ``d += incE``;
       if it is below (``d > 0``) step north-east, ``d += incNE``, ``y += 1``;
       then ``x += 1`` and paint.

    The other octants by symmetry: walk along the major axis (the one with
    the larger extent) in the positive direction, swapping the endpoints if
    needed and reversing the pixels after, and step the minor coordinate by
    ``s = ±1``. At ``d = 0`` the line passes through the midpoint: the step
    is taken only if it makes the minor coordinate smaller (``s < 0``), the
    lecture's "change the choice used when d = 0", so that both endpoint
    orders give the same pixels. :func:`line_midpoint` gives the same pixels
    without the loop.

    Parameters
    ----------
    x0, y0, x1, y1 : int
        Integer endpoints.

    Returns
    -------
    numpy.ndarray of int64, shape (K, 2)
        ``(x, y)`` pixels in order from ``(x0, y0)``,
        ``K = max(|x1 - x0|, |y1 - y0|) + 1``.

    Raises
    ------
    ValueError
        If an endpoint is not an integer.

    Examples
    --------
    >>> line_midpoint_loop(0, 0, 4, 2)
    array([[0, 0],
           [1, 0],
           [2, 1],
           [3, 1],
           [4, 2]])
    >>> line_midpoint_loop(0, 0, -1, 3)
    array([[ 0,  0],
           [ 0,  1],
           [-1,  2],
           [-1,  3]])
    """
    x0, y0, x1, y1 = _endpoints(x0, y0, x1, y1)
    x_major = abs(x1 - x0) >= abs(y1 - y0)
    # (u, v) = (major, minor) coordinates: the lecture's (x, y) in any octant.
    u0, v0, u1, v1 = (x0, y0, x1, y1) if x_major else (y0, x0, y1, x1)
    swapped = u1 < u0
    if swapped:
        u0, v0, u1, v1 = u1, v1, u0, v0
    s = 1 if v1 >= v0 else -1
    du, dv = u1 - u0, abs(v1 - v0)  # the first octant's dx, dy: 0 <= dv <= du
    d = 2 * dv - du
    inc_e = 2 * dv
    inc_ne = 2 * (dv - du)
    u, v = u0, v0
    pixels = [(u, v)]
    while u < u1:
        if d > 0 or (d == 0 and s < 0):  # north-east (ties: the tie rule)
            d += inc_ne
            v += s
        else:  # east
            d += inc_e
        u += 1
        pixels.append((u, v))
    out = np.array(pixels, dtype=np.int64)
    if not x_major:
        out = out[:, ::-1]
    if swapped:
        out = out[::-1]
    return np.ascontiguousarray(out)


def _midpoint_steps(x0: int, y0: int, x1: int, y1: int, lo: int, hi: int) -> np.ndarray:
    """Pixels number ``lo .. hi`` (counted from the first endpoint) of the midpoint line.

    The closed form of :func:`line_midpoint` (see its steps 2 and 3).
    """
    dx, dy = x1 - x0, y1 - y0
    if abs(dx) >= abs(dy):
        major, minor, u0, v0, du, dv = 0, 1, x0, y0, dx, dy
    else:
        major, minor, u0, v0, du, dv = 1, 0, y0, x0, dy, dx
    n = abs(du)
    s = 1 if du >= 0 else -1
    out = np.empty((hi - lo + 1, 2), dtype=np.int64)
    out[:, major] = np.arange(u0 + s * lo, u0 + s * (hi + 1), s, dtype=np.int64)
    if dv == 0:
        out[:, minor] = v0
        return out
    c = 2 * n * v0 + n - 1
    first, stop = c + 2 * dv * lo, c + 2 * dv * (hi + 1)
    small = max(abs(first), abs(stop), 2 * n) < 2**31
    numerators = np.arange(first, stop, 2 * dv, dtype=np.int32 if small else np.int64)
    numerators //= 2 * n
    out[:, minor] = numerators
    return out


def line_midpoint(x0: int, y0: int, x1: int, y1: int) -> np.ndarray:
    """Pixels of a line by the midpoint algorithm, all octants, without the loop.

    The same pixels as :func:`line_midpoint_loop`, the lecture's loop,
    computed for every step at once. How the loop's steps map onto this:

    1. *Set-up* (``d = 2dy - dx``, ``incE``, ``incNE``; the octant's major
       axis and minor direction): the same, ``n = |dx|`` or ``|dy|`` steps
       along the major axis.
    2. *The decision at step i* (``d < 0``: east, ``d > 0``: north-east,
       ``d = 0``: the tie rule). ``d`` before step ``i`` is ``2n`` times the
       signed distance, along the minor axis, from the ideal line to the
       midpoint above the current pixel, so the loop always takes the
       integer nearest the ideal minor value ``v0 + dv * i / n``, ties to
       the smaller: ``floor((2 dv i + 2 n v0 + n - 1) / (2 n))``.
    3. *The increments* ``incE``, ``incNE``: the numerators ``2 dv i + ...``
       of that formula grow by ``2 dv`` a step, so one ``arange`` makes them
       all and one integer division turns them into pixels (in int32 when
       they fit, which divides several times faster).

    The tests check that both give the same pixels on every line of a 9×9
    grid of endpoints.

    Parameters
    ----------
    x0, y0, x1, y1 : int
        Integer endpoints.

    Returns
    -------
    numpy.ndarray of int64, shape (K, 2)
        ``(x, y)`` pixels in order from ``(x0, y0)``,
        ``K = max(|x1 - x0|, |y1 - y0|) + 1``. Swapping the endpoints gives
        the same pixels in reverse order.

    Raises
    ------
    ValueError
        If an endpoint is not an integer.

    Examples
    --------
    The line from (0, 0) to (4, 2) passes exactly through the midpoints at
    x = 1 and x = 3; the tie rule takes the lower y both times:

    >>> line_midpoint(0, 0, 4, 2)
    array([[0, 0],
           [1, 0],
           [2, 1],
           [3, 1],
           [4, 2]])
    >>> line_midpoint(4, 2, 0, 0)[::-1]
    array([[0, 0],
           [1, 0],
           [2, 1],
           [3, 1],
           [4, 2]])
    """
    # Plain ints skip the general check: it costs as much as a short line.
    if not (type(x0) is int and type(y0) is int and type(x1) is int and type(y1) is int):
        x0, y0, x1, y1 = _endpoints(x0, y0, x1, y1)
    n = max(abs(x1 - x0), abs(y1 - y0))
    if n == 0:
        return np.array([[x0, y0]], dtype=np.int64)
    return _midpoint_steps(x0, y0, x1, y1, 0, n)


# --------------------------------------------------------------------------
# Circles
# --------------------------------------------------------------------------


def circle_midpoint(cx: int, cy: int, r: int) -> np.ndarray:
    """Pixels of a circle by the midpoint algorithm and eight-way symmetry.

    The second octant (from the top, x = 0 .. y) is walked with the integer
    decision variable ``d = 1 - r`` (the lecture's ``5/4 - r`` minus 1/4,
    which never changes a decision because the true value is always an
    integer plus 1/4); the other seven octants are its reflections
    ``(±x, ±y), (±y, ±x)``. In each octant the chosen pixel is the integer
    nearest the circle along the minor axis (there are never ties), so every
    pixel is within half a pixel of the circle, radially too.

    Parameters
    ----------
    cx, cy : int
        Integer centre.
    r : int
        Integer radius, at least 0; ``r = 0`` gives the centre.

    Returns
    -------
    numpy.ndarray of int64, shape (K, 2)
        Unique ``(x, y)`` pixels in ring order (consecutive pixels, and the
        last and the first, are 8-neighbours), starting at ``(cx, cy + r)``.

    Raises
    ------
    ValueError
        If an argument is not an integer or ``r`` is negative.

    Examples
    --------
    >>> circle_midpoint(0, 0, 1)
    array([[ 0,  1],
           [ 1,  0],
           [ 0, -1],
           [-1,  0]])
    >>> len(circle_midpoint(10, 10, 5))
    28
    """
    cx, cy = check_int(cx, "cx"), check_int(cy, "cy")
    r = check_int(r, "r", low=0)
    if r == 0:
        return np.array([[cx, cy]], dtype=np.int64)
    # The decision variable depends on the previous step: a plain loop.
    xs, ys = [], []
    x, y, d = 0, r, 1 - r
    while x <= y:
        xs.append(x)
        ys.append(y)
        if d < 0:
            d += 2 * x + 3
        else:
            d += 2 * (x - y) + 5
            y -= 1
        x += 1
    x = np.array(xs, dtype=np.int64)
    y = np.array(ys, dtype=np.int64)
    # Eight octants in ring order; every other one is walked backwards.
    octants = [
        (x, y),
        (y[::-1], x[::-1]),
        (y, -x),
        (x[::-1], -y[::-1]),
        (-x, -y),
        (-y[::-1], -x[::-1]),
        (-y, x),
        (-x[::-1], y[::-1]),
    ]
    ring = np.concatenate([np.stack(o, axis=1) for o in octants])
    # Neighbouring octants share their end pixels (on the axes and diagonals).
    keep = np.any(ring != np.roll(ring, -1, axis=0), axis=1)
    ring = ring[keep]
    ring[:, 0] += cx
    ring[:, 1] += cy
    return ring


# --------------------------------------------------------------------------
# Clipping
# --------------------------------------------------------------------------


def clip_line(
    x0: float,
    y0: float,
    x1: float,
    y1: float,
    xmin: float,
    ymin: float,
    xmax: float,
    ymax: float,
) -> np.ndarray | None:
    """Clip a segment to a rectangle by Liang–Barsky.

    The segment is ``p(t) = p0 + t (p1 - p0)``, ``0 <= t <= 1``; each of the
    four window sides bounds ``t`` from below (entering) or above (leaving),
    and the segment is inside for the largest entering and smallest leaving
    ``t``. The window is closed: a segment touching it keeps the touching
    point.

    Drawing a clipped line: do **not** round the clipped endpoints and draw a
    new line between them; its slope differs from the original line's and so
    may its pixels. Keep stepping the original line instead, as
    :func:`line_midpoint_clipped` does.

    Parameters
    ----------
    x0, y0, x1, y1 : float
        The segment's endpoints.
    xmin, ymin, xmax, ymax : float
        The window, ``xmin <= xmax`` and ``ymin <= ymax``.

    Returns
    -------
    numpy.ndarray of float64, shape (4,), or None
        The clipped ``(x0, y0, x1, y1)``, in the original direction; ``None``
        when the segment misses the window.

    Raises
    ------
    ValueError
        If a number is not finite or the window is empty.

    Examples
    --------
    >>> clip_line(-5, 0, 5, 0, -1, -1, 1, 1)
    array([-1.,  0.,  1.,  0.])
    >>> clip_line(0, 2, 3, 2, -1, -1, 1, 1) is None
    True

    The naive way to draw a clipped line can change its pixels; stepping the
    original line does not:

    >>> clip_line(0, 0, 10, 3, 2, 0, 10, 10)
    array([ 2. ,  0.6, 10. ,  3. ])
    >>> line_midpoint(2, 1, 10, 3)[:4]
    array([[2, 1],
           [3, 1],
           [4, 1],
           [5, 2]])
    >>> line_midpoint_clipped(0, 0, 10, 3, 2, 0, 10, 10)[:4]
    array([[2, 1],
           [3, 1],
           [4, 1],
           [5, 1]])
    """
    x0, y0 = check_scalar(x0, "x0"), check_scalar(y0, "y0")
    x1, y1 = check_scalar(x1, "x1"), check_scalar(y1, "y1")
    xmin, ymin = check_scalar(xmin, "xmin"), check_scalar(ymin, "ymin")
    xmax = check_scalar(xmax, "xmax", low=xmin)
    ymax = check_scalar(ymax, "ymax", low=ymin)
    dx, dy = x1 - x0, y1 - y0
    t_enter, t_leave = 0.0, 1.0
    for p, q in ((-dx, x0 - xmin), (dx, xmax - x0), (-dy, y0 - ymin), (dy, ymax - y0)):
        if p == 0:
            if q < 0:  # parallel to this side and outside it
                return None
        elif p < 0:
            t_enter = max(t_enter, q / p)
        else:
            t_leave = min(t_leave, q / p)
    if t_enter > t_leave:
        return None
    return np.array([x0 + t_enter * dx, y0 + t_enter * dy, x0 + t_leave * dx, y0 + t_leave * dy])


def line_midpoint_clipped(
    x0: int, y0: int, x1: int, y1: int, xmin: float, ymin: float, xmax: float, ymax: float
) -> np.ndarray:
    """The pixels of ``line_midpoint(x0, y0, x1, y1)`` that lie in a window.

    The lecture's "additional care": the clipped line keeps the original
    line's slope and decisions. Liang–Barsky finds the steps of the original
    line that can reach the window (clipping against the window widened by
    half a pixel, since a pixel may be up to half a pixel off the ideal
    line), only those steps are computed, and the pixels outside the window
    are dropped. The result equals filtering the whole line's pixels.

    Parameters
    ----------
    x0, y0, x1, y1 : int
        Integer endpoints of the original, unclipped line.
    xmin, ymin, xmax, ymax : float
        The window; a pixel ``(x, y)`` is kept when
        ``xmin <= x <= xmax`` and ``ymin <= y <= ymax``.

    Returns
    -------
    numpy.ndarray of int64, shape (K, 2)
        ``(x, y)`` pixels in order from ``(x0, y0)``; ``K`` may be 0.

    Raises
    ------
    ValueError
        If an endpoint is not an integer, a bound is not finite or the window
        is empty.

    Examples
    --------
    >>> line_midpoint_clipped(-10, 0, 10, 4, 0, 0, 3, 3)
    array([[0, 2],
           [1, 2],
           [2, 2],
           [3, 3]])
    """
    x0, y0, x1, y1 = _endpoints(x0, y0, x1, y1)
    seg = clip_line(x0, y0, x1, y1, xmin - 0.5, ymin - 0.5, xmax + 0.5, ymax + 0.5)
    if seg is None:
        return np.empty((0, 2), dtype=np.int64)
    dx, dy = x1 - x0, y1 - y0
    n = max(abs(dx), abs(dy))
    if n == 0:
        pixels = np.array([[x0, y0]], dtype=np.int64)
    else:
        # Step numbers of the clipped ends, widened by one against rounding.
        major, start = (0, x0) if abs(dx) >= abs(dy) else (1, y0)
        steps = sorted(abs(seg[major + k] - start) for k in (0, 2))
        lo = max(0, math.floor(steps[0]) - 1)
        hi = min(n, math.ceil(steps[1]) + 1)
        pixels = _midpoint_steps(x0, y0, x1, y1, lo, hi)
    x, y = pixels[:, 0], pixels[:, 1]
    inside = (x >= xmin) & (x <= xmax) & (y >= ymin) & (y <= ymax)
    return pixels[inside]


# --------------------------------------------------------------------------
# Polygons by scan line
# --------------------------------------------------------------------------


class EdgeTable(NamedTuple):
    """The lecture's edge table: a polygon's non-horizontal edges, from their lower end.

    One entry per edge, as four arrays of equal length: the lower end
    ``(x_low, y_low)``, the upper end's ``y_high`` and the inverse slope
    ``dx_dy``. An edge covers the scan lines ``y_low <= y < y_high`` (the
    half-open rule, so a vertex shared by two edges is counted once, or
    twice at a local extremum, which keeps the parity right). Storing every
    edge from the same end makes two polygons that share an edge compute
    bit-identical crossings, which keeps shared edges free of gaps and
    overlaps. Made by :func:`edge_table`.
    """

    y_low: np.ndarray
    x_low: np.ndarray
    y_high: np.ndarray
    dx_dy: np.ndarray

    def crossings(
        self, y: np.ndarray | float, which: np.ndarray | slice = slice(None)
    ) -> np.ndarray:
        """Where the edges ``which`` cross scan line ``y`` (one ``y``, or one per edge).

        Computed from each edge's lower end, not by the edge-coherent
        ``x += 1/m`` per scan line, so no error accumulates.
        """
        return self.x_low[which] + (y - self.y_low[which]) * self.dx_dy[which]


def edge_table(vertices: ArrayLike) -> EdgeTable:
    """The edge table of a polygon: its non-horizontal edges, each from its lower end.

    Horizontal edges never cross a scan line under the half-open rule, so
    they are dropped (the lecture's first "problem"). The edges keep the
    polygon's order; :func:`fill_polygon_loop` sorts them into buckets.

    Parameters
    ----------
    vertices : array_like, shape (N, 2)
        ``(x, y)`` vertices in window coordinates, ``N >= 3``; the last one
        connects back to the first.

    Returns
    -------
    EdgeTable
        ``(y_low, x_low, y_high, dx_dy)``, one entry per non-horizontal edge.

    Raises
    ------
    ValueError
        If ``vertices`` has the wrong shape, fewer than 3 rows or non-finite
        values.

    Examples
    --------
    A triangle with a horizontal top edge has two edges in the table:

    >>> table = edge_table([[0, 0], [4, 0], [0, 4]])
    >>> table.y_low, table.y_high, table.dx_dy
    (array([0., 0.]), array([4., 4.]), array([-1., -0.]))
    >>> table.crossings(2.0)
    array([2., 0.])
    """
    return _edge_table(_check_polygon(vertices))


def _edge_table(vertices: np.ndarray) -> EdgeTable:
    a = vertices
    b = np.roll(vertices, -1, axis=0)
    low = np.where((a[:, 1] <= b[:, 1])[:, None], a, b)
    high = np.where((a[:, 1] <= b[:, 1])[:, None], b, a)
    keep = low[:, 1] != high[:, 1]
    low, high = low[keep], high[keep]
    dx_dy = (high[:, 0] - low[:, 0]) / (high[:, 1] - low[:, 1])
    return EdgeTable(low[:, 1], low[:, 0], high[:, 1], dx_dy)


def _check_size(width: object, height: object) -> tuple[int, int]:
    return check_int(width, "width", low=1), check_int(height, "height", low=1)


def _check_polygon(vertices: object) -> np.ndarray:
    vertices = check_points(vertices, "vertices", 2)
    if len(vertices) < 3:
        raise ValueError(f"vertices must have at least 3 rows; got {len(vertices)}")
    return vertices


def fill_polygon_loop(vertices: ArrayLike, width: int, height: int) -> np.ndarray:
    """Fill a polygon by the lecture's scan-line loop: edge table, active edges, odd parity.

    1. The global edge table (:func:`edge_table`), bucket-sorted: one bucket
       per scan line, holding the edges whose lowest scan line it is, in
       increasing ``x`` of their lower end.
    2. For each scan line ``y`` from the top: the active-edge table gains
       that bucket and loses the edges that have ended (``y_high <= y``).
    3. The crossings of the active edges with the scan line, sorted by
       increasing ``x``.
    4. Odd parity: the crossings pair up, and each pair ``(x_left,
       x_right)`` is a span; the pixels ``x_left <= x < x_right`` are filled.

    :func:`fill_polygon` gives the same mask without the loop over scan
    lines; the module's description has the edge rule.

    Parameters
    ----------
    vertices : array_like, shape (N, 2)
        ``(x, y)`` vertices in window coordinates, ``N >= 3``; the last one
        connects back to the first.
    width, height : int
        Image size; the polygon is clipped to it.

    Returns
    -------
    numpy.ndarray of bool, shape (height, width)
        True at the pixels whose centre is inside.

    Raises
    ------
    ValueError
        If ``vertices`` has the wrong shape, fewer than 3 rows or non-finite
        values, or the size is not a positive integer.

    Examples
    --------
    >>> fill_polygon_loop([[1, 1], [4, 1], [4, 3], [1, 3]], 6, 5).astype(int)
    array([[0, 0, 0, 0, 0, 0],
           [0, 1, 1, 1, 0, 0],
           [0, 1, 1, 1, 0, 0],
           [0, 0, 0, 0, 0, 0],
           [0, 0, 0, 0, 0, 0]])
    """
    vertices = _check_polygon(vertices)
    width, height = _check_size(width, height)
    table = _edge_table(vertices)
    first = np.ceil(table.y_low).astype(np.int64)  # each edge's first scan line
    stop = np.ceil(table.y_high).astype(np.int64)  # and the one after its last
    buckets: dict[int, list[int]] = {}
    for e in np.lexsort((table.x_low, first)).tolist():
        buckets.setdefault(max(int(first[e]), 0), []).append(e)
    mask = np.zeros((height, width), dtype=bool)
    active: list[int] = []
    for y in range(height):
        active = [e for e in active + buckets.get(y, []) if stop[e] > y]
        if not active:
            continue
        x = np.sort(table.crossings(np.float64(y), np.array(active)))
        for left, right in zip(x[0::2], x[1::2], strict=True):
            start = int(np.clip(np.ceil(left), 0, width))
            end = int(np.clip(np.ceil(right), 0, width))
            mask[y, start:end] = True
    return mask


def _spans(vertices: np.ndarray, width: int, height: int) -> tuple[np.ndarray, ...]:
    """Half-open pixel spans ``(y, x_start, x_end)`` of a polygon, clipped to the image.

    :func:`fill_polygon_loop` without the loop (see :func:`fill_polygon`).
    """
    table = _edge_table(vertices)
    first = np.clip(np.ceil(table.y_low), 0, height).astype(np.int64)
    stop = np.clip(np.ceil(table.y_high), 0, height).astype(np.int64)
    counts = stop - first
    total = int(counts.sum())
    edge = np.repeat(np.arange(len(counts)), counts)
    offsets = np.cumsum(counts) - counts
    y = first[edge] + (np.arange(total) - offsets[edge])
    x = table.crossings(y, edge)
    order = np.lexsort((x, y))
    y, x = y[order], x[order]
    # A closed polygon crosses each scan line an even number of times under
    # the half-open rule, so the sorted crossings pair up globally.
    span_y = y[0::2]
    start = np.clip(np.ceil(x[0::2]), 0, width).astype(np.int64)
    end = np.clip(np.ceil(x[1::2]), 0, width).astype(np.int64)
    keep = start < end
    return span_y[keep], start[keep], end[keep]


def fill_polygon(vertices: ArrayLike, width: int, height: int) -> np.ndarray:
    """Fill a polygon by scan line: edge table, active edges, odd parity, without the loop.

    The same mask as :func:`fill_polygon_loop`, the lecture's loop; its
    steps map onto array operations:

    1. *Edge table*: the same :func:`edge_table`.
    2. *Active edges per scan line*: each edge is expanded into the integer
       scan lines it covers, ``ceil(y_low) <= y < ceil(y_high)``, so the
       active edges of every scan line come out of one ``repeat`` instead
       of a table that gains and loses edges line by line.
    3. *Sorted crossings*: all crossings of all scan lines at once, sorted
       by ``(y, x)`` in one ``lexsort``.
    4. *Odd parity*: consecutive crossings pair up into spans (a closed
       polygon crosses each scan line an even number of times); each span
       start adds 1 and each end subtracts 1 in a mark image, whose running
       sum along the rows is then 1 inside the spans.

    Any simple or self-intersecting, convex or concave polygon, vertices in
    either order; the odd-parity (even-odd) rule decides the inside. The
    lecture's problems and how they are handled:

    * horizontal edges are dropped: they cross no scan line;
    * a vertex shared by two edges is counted once (or twice at a local
      extremum, which keeps the parity right) because each edge covers the
      scan lines ``ymin <= y < ymax``;
    * a pixel centre exactly on an edge is in on a left or top edge, out on
      a right or bottom edge (spans are ``x_left <= x < x_right``);
    * slivers (parts thinner than a pixel) get only the pixel centres they
      contain, possibly none: the fill never paints outside the polygon;
    * intersections are computed from each edge's lower endpoint
      (:meth:`EdgeTable.crossings`) instead of the edge-coherent ``x += 1/m``
      per scan line, so no error accumulates and shared edges agree exactly.

    Parameters
    ----------
    vertices : array_like, shape (N, 2)
        ``(x, y)`` vertices in window coordinates, ``N >= 3``; the last one
        connects back to the first.
    width, height : int
        Image size; the polygon is clipped to it.

    Returns
    -------
    numpy.ndarray of bool, shape (height, width)
        True at the pixels whose centre is inside.

    Raises
    ------
    ValueError
        If ``vertices`` has the wrong shape, fewer than 3 rows or non-finite
        values, or the size is not a positive integer.

    Examples
    --------
    A square with corners on pixel centres keeps its top and left edges:

    >>> fill_polygon([[1, 1], [4, 1], [4, 3], [1, 3]], 6, 5).astype(int)
    array([[0, 0, 0, 0, 0, 0],
           [0, 1, 1, 1, 0, 0],
           [0, 1, 1, 1, 0, 0],
           [0, 0, 0, 0, 0, 0],
           [0, 0, 0, 0, 0, 0]])
    """
    vertices = _check_polygon(vertices)
    width, height = _check_size(width, height)
    y, start, end = _spans(vertices, width, height)
    marks = np.zeros((height, width + 1), dtype=np.int32)
    np.add.at(marks, (y, start), 1)
    np.add.at(marks, (y, end), -1)
    return np.cumsum(marks[:, :width], axis=1, dtype=np.int32) > 0


# --------------------------------------------------------------------------
# Triangles
# --------------------------------------------------------------------------


def _expand_spans(y: np.ndarray, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """All pixels ``(x, y)`` of half-open spans, row by row."""
    counts = end - start
    row = np.repeat(np.arange(len(counts)), counts)
    offsets = np.cumsum(counts) - counts
    pixels = np.empty((int(counts.sum()), 2), dtype=np.int64)
    pixels[:, 0] = start[row] + (np.arange(len(row)) - offsets[row])
    pixels[:, 1] = y[row]
    return pixels


def fill_triangle(
    a: ArrayLike, b: ArrayLike, c: ArrayLike, width: int, height: int
) -> tuple[np.ndarray, np.ndarray]:
    """Pixels covered by a triangle and their barycentric weights.

    The same spans and edge rule as :func:`fill_polygon` (top-left: centres
    on a left or top edge are in, on a right or bottom edge out), so
    triangles sharing an edge cover every pixel along it exactly once.

    Parameters
    ----------
    a, b, c : array_like, shape (2,)
        The vertices ``(x, y)`` in window coordinates, in either order.
    width, height : int
        Image size; the triangle is clipped to it.

    Returns
    -------
    pixels : numpy.ndarray of int64, shape (K, 2)
        ``(x, y)`` pixels, row by row (y, then x, increasing).
    weights : numpy.ndarray of float64, shape (K, 3)
        Barycentric weights of each pixel centre for ``(a, b, c)``, each in
        [0, 1] up to rounding, summing to 1.

    Raises
    ------
    ValueError
        If a vertex is not a finite (2,) vector, the size is not a positive
        integer, or the triangle has zero area.

    Examples
    --------
    >>> pixels, weights = fill_triangle([0, 0], [4, 0], [0, 4], 5, 5)
    >>> pixels[:5]
    array([[0, 0],
           [1, 0],
           [2, 0],
           [3, 0],
           [0, 1]])
    >>> weights[1]
    array([0.75, 0.25, 0.  ])
    """
    a, b, c = check_vector(a, "a", 2), check_vector(b, "b", 2), check_vector(c, "c", 2)
    width, height = _check_size(width, height)
    if is_zero_area_triangle(a, b, c):
        raise ValueError(
            f"a, b, c must be the corners of a triangle of non-zero area; "
            f"got a={a.tolist()}, b={b.tolist()}, c={c.tolist()}"
        )
    pixels = _expand_spans(*_spans(np.stack([a, b, c]), width, height))
    weights = barycentric_weights(a, b, c, pixels[:, 0].astype(np.float64), pixels[:, 1])
    return pixels, weights


# --------------------------------------------------------------------------
# Many triangles at once: the spans of every triangle together
# --------------------------------------------------------------------------


def fill_triangles(triangles: ArrayLike, width: int, height: int) -> tuple[np.ndarray, ...]:
    """Every pixel centre covered by each of many triangles, with barycentric weights.

    :func:`fill_triangle` for a whole mesh at once: the same spans, so the
    same pixels (the tests check it), computed for all triangles together.
    How its steps map onto numpy:

    1. *The edge table* of each triangle: its corners sorted by ``y`` (top,
       middle, bottom) give three edges, each stored from its upper end as
       :func:`edge_table` stores them: the long edge top-bottom and the two
       short ones top-middle and middle-bottom (a horizontal one covers no
       scan line). Two triangles sharing an edge store it alike, so their
       crossings are the same bits and the edge is neither doubled nor
       missed.
    2. *The active edges of each scan line*: the scan lines of the upper
       part (top to middle) cross the long and the upper edge, those of the
       lower part the long and the lower one. Every triangle's scan lines
       are listed at once with one ``repeat``, as :func:`fill_polygon` lists
       its edges' scan lines.
    3. *Spans*: the two crossings of each scan line are the span
       ``x_left <= x < x_right`` (the half-open rule: a centre on a left or
       top edge is in, on a right or bottom edge out); the spans' pixels
       come out of another ``repeat``.
    4. *Barycentric weights*: each weight is affine on the screen, a plane
       whose gradient comes from the sub-area formula (as
       :func:`graphics.polygons.barycentric`); it is evaluated at each
       span's first pixel (its value at corner 0 plus the gradient times the
       offset from there), then stepped along the span.

    Triangles of either winding are drawn; zero-area ones cover nothing
    (:func:`fill_triangle` raises for them: one triangle of zero area is a
    mistake, one among a mesh's thousands is an edge-on face).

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

    See Also
    --------
    fill_triangles_rows : the same on component rows, as the pipeline keeps them.

    Examples
    --------
    Two triangles tiling a 4 x 4 image along its diagonal: every pixel is
    drawn once. The pixels on the diagonal belong to triangle 0, for which it
    is a left edge; for triangle 1 it is a right edge.

    >>> square = [[[-0.5, -0.5], [3.5, 3.5], [3.5, -0.5]],
    ...           [[-0.5, -0.5], [-0.5, 3.5], [3.5, 3.5]]]
    >>> pixels, triangle, bary = fill_triangles(square, 4, 4)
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
    w, h = _check_size(width, height)
    pixel, which, bary = fill_triangles_rows(tri[..., 0].T.copy(), tri[..., 1].T.copy(), w, h)
    py, px = np.divmod(pixel, w)
    return np.stack([px, py], axis=1), which.astype(np.int64), np.ascontiguousarray(bary.T)


def fill_triangles_rows(
    x: np.ndarray,
    y: np.ndarray,
    width: int,
    height: int,
    values: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`fill_triangles` on corners given as component rows, the pipeline's layout.

    *Component rows* (see :mod:`graphics._geometry`): ``x`` of shape (3, T)
    holds the x of corner 0 of every triangle in row 0, and so on. Each row
    is one contiguous array, which numpy runs through far faster than the
    stride-3 columns of a (T, 3) array; :mod:`graphics.render` keeps its
    per-triangle and per-fragment data this way. Nothing is checked: the
    caller has.

    With ``values``, per-corner values are interpolated along the spans
    instead of the weights being returned: the lecture's incremental
    interpolation, where a value is found at a span's first pixel and then
    grows by the same step at every pixel of the span. (The weights are the
    values of the corners ``(1, 0, 0)``, ``(0, 1, 0)`` and ``(0, 0, 1)``.)
    The interpolation is linear on the screen: for perspective-correct
    attributes interpolate ``value / w`` and ``1 / w`` and divide.

    Parameters
    ----------
    x, y : numpy.ndarray, shape (3, T)
        Window coordinates of the corners, finite.
    width, height : int
        The window size in pixels, at least 1.
    values : numpy.ndarray, shape (C, 3, T), optional
        C values at each corner of each triangle, finite. With C = 0 only
        the pixels and their triangles are found (``bary`` is then (0, K)).

    Returns
    -------
    pixel : numpy.ndarray of int64, shape (K,)
        Each fragment's pixel as the linear index ``y * width + x``.
    triangle : numpy.ndarray of int32, shape (K,)
        Which triangle it belongs to (int64 beyond ``2**31 - 1`` triangles:
        int32 halves the memory of one of the pipeline's largest arrays, and
        gathers by it are as fast; a scatter to int32 indices is not, so the
        pixels stay int64).
    bary : numpy.ndarray, shape (3, K) or (C, K)
        Its barycentric weights, as rows; or, with ``values``, the values
        interpolated there.

    Examples
    --------
    >>> x = np.array([[0.0], [4.0], [0.0]])
    >>> y = np.array([[0.0], [0.0], [4.0]])
    >>> pixel, triangle, bary = fill_triangles_rows(x, y, 5, 5)
    >>> pixel[:5], triangle[:5]
    (array([0, 1, 2, 3, 5]), array([0, 0, 0, 0, 0], dtype=int32))
    >>> bary[:, 1]
    array([0.75, 0.25, 0.  ])

    A depth of 0, 1 and 2 at the corners, interpolated along the spans:

    >>> fill_triangles_rows(x, y, 5, 5, values=np.array([[[0.0], [1.0], [2.0]]]))[2][:, :5]
    array([[0.  , 0.25, 0.5 , 0.75, 0.5 ]])
    """
    triangle_count = x.shape[1]
    area = twice_area(x[0], y[0], x[1], y[1], x[2], y[2])
    live = np.flatnonzero(area != 0)
    every = len(live) == len(area)
    if not every:
        x, y, area = x[:, live], y[:, live], area[live]
        values = None if values is None else values[:, :, live]
    # The spans of a few thousand triangles at a time, so that the arrays over
    # their scan lines stay a few MB; then all the spans' pixels, written
    # batch by batch into the outputs.
    spans = []
    for first in range(0, len(area), _TRIANGLES):
        batch = slice(first, first + _TRIANGLES)
        part = None if values is None else values[:, :, batch]
        found = _triangle_spans(x[:, batch], y[:, batch], area[batch], width, height, part)
        tri = found[2] + first  # the triangles' indices among all
        found[2] = tri if every else live[tri]
        spans.append(found)
    counts = [int(found[1].sum()) for found in spans]
    pixel = np.empty(sum(counts), dtype=np.int64)
    which = np.empty(sum(counts), dtype=_index_type(triangle_count))
    interpolated = np.empty((2 if values is None else len(values), sum(counts)))
    at = 0
    for found, count in zip(spans, counts, strict=True):
        out = pixel[at : at + count], which[at : at + count], interpolated[:, at : at + count]
        _span_pixels(*found, *out)
        at += count
    if values is None:  # the third weight is what the other two leave
        interpolated = np.concatenate([interpolated, [1.0 - interpolated[0] - interpolated[1]]])
    return pixel, which, interpolated


def _index_type(count: int) -> type:
    """The integer type for indices below ``count``: int32 where it suffices."""
    return np.int32 if count <= np.iinfo(np.int32).max else np.int64


def _triangle_spans(
    x: np.ndarray,
    y: np.ndarray,
    area: np.ndarray,
    width: int,
    height: int,
    values: np.ndarray | None,
) -> list[np.ndarray]:
    """The spans of triangles of non-zero ``area``, for :func:`_span_pixels`.

    Each span's first pixel (linear index), length, triangle, and the values
    (or the first two weights) at its first pixel and their step per pixel.
    """
    # 1. The edge table: corners by y (top, middle, bottom), edges from their
    # upper end. A horizontal edge's slope is never used: it has no scan line.
    order = np.argsort(y, axis=0, kind="stable")
    sx = np.take_along_axis(x, order, axis=0)
    sy = np.take_along_axis(y, order, axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        slope_long = (sx[2] - sx[0]) / (sy[2] - sy[0])
        slope_upper = np.where(sy[1] != sy[0], (sx[1] - sx[0]) / (sy[1] - sy[0]), 0.0)
        slope_lower = np.where(sy[2] != sy[1], (sx[2] - sx[1]) / (sy[2] - sy[1]), 0.0)
    # 2. The scan lines of each part, ceil(y_top) <= y < ceil(y_middle) and
    # ceil(y_middle) <= y < ceil(y_bottom), cut to the window. Part 2 t is the
    # upper part of triangle t, 2 t + 1 its lower part; the short edge of
    # each part starts at the part's top corner.
    first = np.clip(np.ceil(sy), 0, height)  # whole numbers
    counts = _interleave(first[1] - first[0], first[2] - first[1]).astype(np.int64)
    lines = counts[0::2] + counts[1::2]  # per triangle
    # 3. The planes of the values (or of the first two weights): their value
    # at corner 0 and their change per pixel along x (the step along a span)
    # and along y. A value is mixed from the corners' values like the
    # weights, v2 + (v0 - v2) w0 + (v1 - v2) w1.
    inverse = 1.0 / area
    weight_dx = np.stack([(y[1] - y[2]) * inverse, (y[2] - y[0]) * inverse])
    weight_dy = np.stack([(x[2] - x[1]) * inverse, (x[0] - x[2]) * inverse])
    if values is None:
        at_corner = np.stack([np.ones_like(area), np.zeros_like(area)])
        dx, dy = weight_dx, weight_dy
    else:
        at_corner = values[:, 0]
        from_first, from_second = values[:, 0] - values[:, 2], values[:, 1] - values[:, 2]
        dx = from_first * weight_dx[0] + from_second * weight_dx[1]
        dy = from_first * weight_dy[0] + from_second * weight_dy[1]
    # 4. Every scan line gets what it needs of its triangle and of its part,
    # repeated once per line (one repeat of all the rows at once is much
    # faster than a gather of each).
    # (With no values, the planes and the corner they start at are not needed.)
    count = len(at_corner)
    per_triangle = [sx[0], sy[0], slope_long, *([x[0], y[0], at_corner, dx, dy] if count else [])]
    per_line = np.repeat(np.vstack(per_triangle), lines, axis=1)
    long_x, long_y, long_slope = per_line[:3]
    part_rows = [
        _interleave(first[0], first[1])
        - (np.cumsum(counts) - counts),  # its first line's y - index
        _interleave(sx[0], sx[1]),
        _interleave(sy[0], sy[1]),
        _interleave(slope_upper, slope_lower),
    ]
    first_y, short_x, short_y, short_slope = np.repeat(np.stack(part_rows), counts, axis=1)
    yy = first_y + np.arange(len(first_y))  # each scan line's y
    # 5. The crossings of the long and the short edge, and the spans between.
    x_long = long_x + (yy - long_y) * long_slope
    x_short = short_x + (yy - short_y) * short_slope
    start = np.clip(np.ceil(np.minimum(x_long, x_short)), 0, width)
    end = np.clip(np.ceil(np.maximum(x_long, x_short)), 0, width)
    # 6. The values at each span's first pixel, and their step to the next.
    if count:
        corner_x, corner_y = per_line[3:5]
        at_corner, dx, dy = per_line[5:].reshape(3, count, per_line.shape[1])
        begin = at_corner + dx * (start - corner_x) + dy * (yy - corner_y)
    else:
        begin = dx = np.empty((0, len(yy)))
    tri = np.repeat(np.arange(len(area)), lines)
    spans = [(yy * width + start).astype(np.int64), (end - start).astype(np.int64), tri]
    keep = np.flatnonzero(start < end)
    if len(keep) < len(start):
        spans = [np.take(a, keep) for a in spans]
        begin, dx = np.take(begin, keep, axis=1), np.take(dx, keep, axis=1)
    return [*spans, begin, dx]


def _interleave(upper: np.ndarray, lower: np.ndarray) -> np.ndarray:
    """``upper[0], lower[0], upper[1], lower[1], ...``: per triangle, per part."""
    return np.stack([upper, lower], axis=1).ravel()


def _span_pixels(
    first_pixel: np.ndarray,
    length: np.ndarray,
    label: np.ndarray,
    begin: np.ndarray,
    step: np.ndarray,
    pixel: np.ndarray,
    labels: np.ndarray,
    values: np.ndarray,
) -> None:
    """The pixels of spans, the label of the span each is in, and values stepped along the spans.

    Span ``s`` covers the linear pixel indices ``first_pixel[s] + k`` for
    ``0 <= k < length[s]``, where value ``c`` is ``begin[c, s] + k *
    step[c, s]``; written into ``pixel``, ``labels`` and ``values`` (C,
    ``length.sum()``). Expanded a few thousand pixels at a time, so that the
    temporaries stay in cache: each step is a cheap pass over them, and
    memory traffic sets the time.
    """
    ends = np.cumsum(length)
    firsts = ends - length
    total = int(ends[-1]) if len(ends) else 0
    base = first_pixel - firsts  # pixel = base + running index
    cuts = [0, *np.searchsorted(ends, np.arange(_PIXELS, total, _PIXELS), side="right"), len(ends)]
    for s0, s1 in zip(cuts[:-1], cuts[1:], strict=True):
        if s0 == s1:
            continue
        p0, p1 = int(firsts[s0]), int(ends[s1 - 1])
        run = length[s0:s1]  # what each span's data is repeated by, one per pixel
        labels[p0:p1] = np.repeat(label[s0:s1], run)
        along = np.arange(p0, p1)
        np.add(np.repeat(base[s0:s1], run), along, out=pixel[p0:p1])
        if not len(values):
            continue
        k = (along - np.repeat(firsts[s0:s1], run)).astype(np.float64)  # from the span's first
        for out, start, change in zip(values[:, p0:p1], begin, step, strict=True):
            np.multiply(k, np.repeat(change[s0:s1], run), out=out)
            out += np.repeat(start[s0:s1], run)


# Triangles rasterized per batch in fill_triangles_rows, and pixels expanded
# per batch in _span_pixels. A batch of 4,096 triangles takes fewer numpy
# calls than two of 2,048 (0.35 ms less for the 8,000 triangles of
# benchmarks/bench_render.py) for a few MB of scan-line arrays, let go batch
# by batch; the pixels' temporaries (64 KiB each) stay in cache.
_TRIANGLES = 1 << 12
_PIXELS = 1 << 13
