"""Arithmetic several modules of :mod:`graphics` share: one formula, one place.

Private, like :mod:`graphics._checks`: nothing here checks its input, and
the names are for the reference's own modules. Each formula is written once,
so that two modules computing the same quantity get the same bits (a pixel
on an edge shared by two triangles, a depth compared between two
renderers).

*Component rows*: an array of shape (3, N) whose row ``i`` holds component
``i`` of N vectors (or corner ``i`` of N triangles). Each row is one
contiguous array, which numpy runs through far faster than the stride-3
columns of an (N, 3) array; the renderer keeps its per-triangle and
per-fragment data this way.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "twice_area",
    "barycentric_weights",
    "dot_rows",
    "dot_columns",
    "cross_columns",
    "mix",
    "mix_rows",
]


def twice_area(
    ax: np.ndarray | float,
    ay: np.ndarray | float,
    bx: np.ndarray | float,
    by: np.ndarray | float,
    cx: np.ndarray | float,
    cy: np.ndarray | float,
) -> np.ndarray | float:
    """Twice the signed area of the triangles ``abc``: ``(b - a) × (c - a)``.

    Positive when ``a, b, c`` turn counter-clockwise in a y-up frame (the
    orientation test, :func:`graphics.polygons.ccw`), so positive means
    *clockwise on screen*, whose y axis points down. Any broadcastable
    components: numbers, columns of points, or component rows.

    Examples
    --------
    >>> twice_area(0.0, 0.0, 4.0, 0.0, 0.0, 4.0)
    16.0
    """
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


def barycentric_weights(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, x: np.ndarray, y: np.ndarray
) -> np.ndarray:
    """Barycentric weights (K, 3) of the points ``(x, y)`` in the 2D triangle ``abc``, by sub-areas.

    Each weight is the signed area of the triangle with that corner moved to
    the point, over the whole triangle's (:func:`twice_area` each time). The
    triangle must not have zero area.

    Examples
    --------
    >>> corners = np.array([0.0, 0.0]), np.array([4.0, 0.0]), np.array([0.0, 4.0])
    >>> barycentric_weights(*corners, np.array([1.0]), np.array([0.0]))
    array([[0.75, 0.25, 0.  ]])
    """
    area = twice_area(a[0], a[1], b[0], b[1], c[0], c[1])
    wa = twice_area(x, y, b[0], b[1], c[0], c[1]) / area
    wb = twice_area(x, y, c[0], c[1], a[0], a[1]) / area
    wc = twice_area(x, y, a[0], a[1], b[0], b[1]) / area
    # Adding 0.0 turns the -0.0 of a centre on an edge into 0.0.
    return np.stack([wa, wb, wc], axis=1) + 0.0


def dot_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Dot products of the vectors along the last axis, shape (..., d) -> (...).

    einsum, which avoids the slow strided sum over a last axis of 3.

    Examples
    --------
    >>> dot_rows(np.array([[1.0, 2.0, 3.0]]), np.array([[1.0, 1.0, 1.0]]))
    array([6.])
    """
    return np.einsum("...i,...i->...", a, b)


def dot_columns(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Dot products of the columns of two component-row arrays (3, N) -> (N,).

    Examples
    --------
    >>> dot_columns(np.array([[1.0], [2.0], [3.0]]), np.ones((3, 1)))
    array([6.])
    """
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross_columns(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross products of the columns of two component-row arrays (3, N) -> (3, N).

    Examples
    --------
    >>> cross_columns(np.array([[1.0], [0.0], [0.0]]), np.array([[0.0], [1.0], [0.0]]))
    array([[0.],
           [0.],
           [1.]])
    """
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]
    return out


def mix(weights: np.ndarray, values: np.ndarray) -> np.ndarray:
    """The barycentric mix ``w0 v0 + w1 v1 + w2 v2``: weights (K, 3), values (3, C) -> (K, C).

    Summed in that order, corner by corner.

    Examples
    --------
    >>> mix(np.array([[0.5, 0.25, 0.25]]), np.array([[1.0], [2.0], [4.0]]))
    array([[2.]])
    """
    return weights[:, 0:1] * values[0] + weights[:, 1:2] * values[1] + weights[:, 2:3] * values[2]


def mix_rows(table: np.ndarray, corners: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Per-vertex rows (C, V) mixed at K points with corner indices and weights (3, K).

    ``sum_j weights[j] * table[:, corners[j]]``, summed corner by corner as
    :func:`mix`; gathering and accumulating one corner at a time in place
    keeps the (C, K) temporaries few.

    Examples
    --------
    >>> table = np.array([[1.0, 2.0, 4.0]])  # one value at each of 3 vertices
    >>> mix_rows(table, np.array([[0], [1], [2]]), np.array([[0.5], [0.25], [0.25]]))
    array([[2.]])
    """
    out = np.take(table, corners[0], axis=1)
    out *= weights[0]
    term = np.empty_like(out)
    for j in (1, 2):
        np.take(table, corners[j], axis=1, out=term)
        term *= weights[j]
        out += term
    return out
