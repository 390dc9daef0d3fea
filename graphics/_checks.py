"""Input validation shared by every module of :mod:`graphics`.

Every public function converts and checks its arguments here, in one way, and
raises the one kind of error the course promises: a :class:`ValueError` whose
message names the argument, says what was expected and shows what came::

    points must have shape (N, 2); got (3,)

A shape is written as a tuple whose entries are an ``int`` (that size
exactly), a ``str`` (any size, the letter only names it in the message) or a
leading ``...`` (any number of leading dimensions).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from graphics._geometry import twice_area

__all__ = [
    "format_shape",
    "shape_matches",
    "check_array",
    "check_points",
    "check_vector",
    "check_matrix",
    "check_scalar",
    "check_int",
    "check_choice",
    "check_range",
    "check_nonzero",
    "normalize",
    "check_faces",
    "PARALLEL_SINE",
    "ZERO_AREA",
    "SINGULAR_CONDITION",
    "is_parallel",
    "is_zero_area",
    "check_invertible",
    "is_zero_area_triangle",
]

Shape = tuple[int | str | type(Ellipsis), ...]


def format_shape(shape: Shape) -> str:
    """Write a shape pattern the way the messages show it: ``(N, 3)``, ``(..., 3)``."""
    parts = ["..." if s is Ellipsis else str(s) for s in shape]
    if len(parts) == 1:
        return f"({parts[0]},)"
    return "(" + ", ".join(parts) + ")"


def shape_matches(actual: tuple[int, ...], shape: Shape) -> bool:
    """Whether the concrete ``actual`` shape fits the pattern ``shape``."""
    if shape and shape[0] is Ellipsis:
        tail = shape[1:]
        if len(actual) < len(tail):
            return False
        actual = actual[len(actual) - len(tail) :]
        shape = tail
    if len(actual) != len(shape):
        return False
    return all(isinstance(s, str) or s == a for s, a in zip(shape, actual, strict=True))


def check_array(
    x: ArrayLike,
    name: str,
    shape: Shape | Iterable[Shape] | None = None,
    *,
    dtype: Any = np.float64,
    finite: bool = True,
) -> np.ndarray:
    """Convert ``x`` to an array of ``dtype`` and check its shape and values.

    Parameters
    ----------
    x : array_like
        The argument as the caller passed it.
    name : str
        The argument's name, used in the message.
    shape : tuple or list of tuples, optional
        One shape pattern, or several of which one must match.
    dtype : numpy dtype, optional
        What to convert to (``float64`` unless told).
    finite : bool, optional
        Reject NaN and infinities (the default).

    Returns
    -------
    numpy.ndarray
        A new or converted array; the caller's object is never modified.

    Raises
    ------
    ValueError
        If ``x`` cannot be converted, has the wrong shape or is not finite.

    Examples
    --------
    >>> check_array([[0, 1], [2, 3]], "points", ("N", 2))
    array([[0., 1.],
           [2., 3.]])
    >>> check_array([1, 2, 3], "points", ("N", 2))
    Traceback (most recent call last):
        ...
    ValueError: points must have shape (N, 2); got (3,)
    >>> check_array([0.0, float("nan")], "v", (2,))
    Traceback (most recent call last):
        ...
    ValueError: v must be finite; got nan at index 1
    """
    try:
        arr = np.asarray(x, dtype=dtype)
    except (TypeError, ValueError) as err:
        kind = np.dtype(dtype).name
        raise ValueError(
            f"{name} must be an array of {kind} numbers; got {type(x).__name__}: {err}"
        ) from None
    if shape is not None:
        patterns = [shape] if _is_single_pattern(shape) else list(shape)
        if not any(shape_matches(arr.shape, p) for p in patterns):
            expected = " or ".join(format_shape(p) for p in patterns)
            raise ValueError(f"{name} must have shape {expected}; got {arr.shape}")
    if finite and arr.dtype.kind in "fc" and not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        where = int(bad[0]) if len(bad) == 1 else tuple(int(i) for i in bad)
        raise ValueError(f"{name} must be finite; got {arr[tuple(bad)]} at index {where}")
    return arr


def _is_single_pattern(shape: Any) -> bool:
    return isinstance(shape, tuple) and all(
        s is Ellipsis or isinstance(s, int | str) for s in shape
    )


def check_points(points: ArrayLike, name: str, dim: int | tuple[int, ...]) -> np.ndarray:
    """Check a point set of shape ``(N, dim)``; ``dim`` may list several sizes.

    Examples
    --------
    >>> check_points([[0, 0, 1]], "points", (2, 3)).shape
    (1, 3)
    >>> check_points([[0, 0, 1]], "points", 2)
    Traceback (most recent call last):
        ...
    ValueError: points must have shape (N, 2); got (1, 3)
    """
    dims = (dim,) if isinstance(dim, int) else dim
    return check_array(points, name, [("N", d) for d in dims])


def check_vector(v: ArrayLike, name: str, size: int) -> np.ndarray:
    """Check one vector of shape ``(size,)``.

    Examples
    --------
    >>> check_vector((1, 2, 3), "eye", 3)
    array([1., 2., 3.])
    """
    return check_array(v, name, (size,))


def check_matrix(m: ArrayLike, name: str, size: int | tuple[int, ...]) -> np.ndarray:
    """Check a square matrix of shape ``(size, size)``; ``size`` may list several.

    Examples
    --------
    >>> check_matrix(np.eye(4), "matrix", (3, 4)).shape
    (4, 4)
    >>> check_matrix(np.eye(2), "matrix", (3, 4))
    Traceback (most recent call last):
        ...
    ValueError: matrix must have shape (3, 3) or (4, 4); got (2, 2)
    """
    sizes = (size,) if isinstance(size, int) else size
    return check_array(m, name, [(s, s) for s in sizes])


def check_scalar(
    x: ArrayLike,
    name: str,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """Check one finite real number, optionally within ``[low, high]``.

    ``low_open`` / ``high_open`` make that end of the interval exclusive.

    Examples
    --------
    >>> check_scalar(2, "shininess", low=0)
    2.0
    >>> check_scalar(0, "near", low=0, low_open=True)
    Traceback (most recent call last):
        ...
    ValueError: near must be a number in (0, inf); got 0.0
    """
    arr = check_array(x, name, ())
    value = float(arr)
    lo = -np.inf if low is None else low
    hi = np.inf if high is None else high
    below = value <= lo if low_open else value < lo
    above = value >= hi if high_open else value > hi
    if below or above:
        left = "(" if low_open or low is None else "["
        right = ")" if high_open or high is None else "]"
        raise ValueError(
            f"{name} must be a number in {left}{_num(lo)}, {_num(hi)}{right}; got {value}"
        )
    return value


def check_int(x: Any, name: str, *, low: int | None = None, high: int | None = None) -> int:
    """Check one integer (a bool is not an integer here), optionally in ``[low, high]``.

    Examples
    --------
    >>> check_int(4, "n", low=1)
    4
    >>> check_int(2.5, "n")
    Traceback (most recent call last):
        ...
    ValueError: n must be an integer; got 2.5
    >>> check_int(0, "n", low=1)
    Traceback (most recent call last):
        ...
    ValueError: n must be an integer in [1, inf); got 0
    """
    whole_float = isinstance(x, float | np.floating) and float(x).is_integer()
    if isinstance(x, bool | np.bool_) or not (isinstance(x, int | np.integer) or whole_float):
        raise ValueError(f"{name} must be an integer; got {x!r}")
    value = int(x)
    if (low is not None and value < low) or (high is not None and value > high):
        left = "(-inf" if low is None else f"[{low}"
        right = "inf)" if high is None else f"{high}]"
        raise ValueError(f"{name} must be an integer in {left}, {right}; got {value}")
    return value


def check_choice(value: Any, name: str, choices: Iterable[str]) -> str:
    """Check that ``value`` is one of ``choices``.

    Examples
    --------
    >>> check_choice("clamp", "wrap", ("repeat", "clamp"))
    'clamp'
    >>> check_choice("mirror", "wrap", ("repeat", "clamp"))
    Traceback (most recent call last):
        ...
    ValueError: wrap must be one of 'repeat', 'clamp'; got 'mirror'
    """
    options = tuple(choices)
    if value not in options:
        listed = ", ".join(repr(c) for c in options)
        raise ValueError(f"{name} must be one of {listed}; got {value!r}")
    return value


def check_range(arr: np.ndarray, name: str, low: float, high: float) -> np.ndarray:
    """Check that every value of an already converted array lies in ``[low, high]``.

    Examples
    --------
    >>> check_range(np.array([0.0, 0.5, 1.0]), "rgb", 0.0, 1.0)
    array([0. , 0.5, 1. ])
    >>> check_range(np.array([0.0, 1.5]), "rgb", 0.0, 1.0)
    Traceback (most recent call last):
        ...
    ValueError: rgb must lie in [0, 1]; got 1.5 at index 1
    """
    bad = (arr < low) | (arr > high)
    if np.any(bad):
        index = np.argwhere(bad)[0]
        where = int(index[0]) if len(index) == 1 else tuple(int(i) for i in index)
        interval = f"[{_num(low)}, {_num(high)}]"
        raise ValueError(f"{name} must lie in {interval}; got {arr[tuple(index)]} at index {where}")
    return arr


def check_nonzero(v: np.ndarray, name: str, what: str = "vector") -> np.ndarray:
    """Check that a vector (or each row of an array of vectors) has non-zero length.

    Examples
    --------
    >>> check_nonzero(np.zeros(3), "axis")
    Traceback (most recent call last):
        ...
    ValueError: axis must be a non-zero vector; got [0. 0. 0.]
    """
    norms = np.linalg.norm(v, axis=-1)
    if np.any(norms <= np.finfo(np.float64).tiny):
        if v.ndim == 1:
            raise ValueError(f"{name} must be a non-zero {what}; got {v}")
        index = int(np.flatnonzero(np.atleast_1d(norms <= np.finfo(np.float64).tiny))[0])
        raise ValueError(f"{name} must be non-zero {what}s; got a zero one at index {index}")
    return v


def normalize(v: np.ndarray, name: str) -> np.ndarray:
    """Return ``v`` (or each row of ``v``) scaled to unit length; zero length is an error.

    Examples
    --------
    >>> normalize(np.array([3.0, 0.0, 4.0]), "direction")
    array([0.6, 0. , 0.8])
    """
    check_nonzero(v, name)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _num(x: float) -> str:
    if np.isinf(x):
        return "inf" if x > 0 else "-inf"
    if float(x).is_integer():
        return str(int(x))
    return f"{x:g}"


def check_faces(faces: ArrayLike, count: int, what: str = "vertices") -> np.ndarray:
    """Check triangles of whole-number indices into ``count`` items; return them as int64.

    An int64 array is returned as it is, not copied (the callers only read it).

    Examples
    --------
    >>> check_faces([[0, 1, 2]], 3)
    array([[0, 1, 2]])
    >>> check_faces([[0, 1, 3]], 3)
    Traceback (most recent call last):
        ...
    ValueError: faces must index vertices in [0, 2]; got [0, 1, 3] in face 0
    >>> check_faces([[0, 1.5, 2]], 3)
    Traceback (most recent call last):
        ...
    ValueError: faces must hold integer vertex indices; got 1.5 in face 0
    """
    if isinstance(faces, np.ndarray) and faces.shape[1:] == (3,) and _fits_int64(faces):
        # An integer array already (the usual mesh): whole numbers, no round trip through float.
        f = faces.astype(np.int64, copy=False)
    else:
        f = check_array(faces, "faces", ("F", 3))
        if not np.array_equal(f, np.round(f)):
            bad = np.argwhere(f != np.round(f))[0]
            raise ValueError(
                f"faces must hold integer vertex indices; got {f[tuple(bad)]} in face {int(bad[0])}"
            )
        f = f.astype(np.int64)
    out_of_range = (f < 0) | (f >= count)
    if np.any(out_of_range):
        face = int(np.argwhere(out_of_range)[0][0])
        raise ValueError(
            f"faces must index {what} in [0, {count - 1}]; got {f[face].tolist()} in face {face}"
        )
    return f


def _fits_int64(x: np.ndarray) -> bool:
    """Whether ``x`` is 2-D, of an integer type whose values all fit int64 (not uint64)."""
    return x.ndim == 2 and (x.dtype.kind == "i" or (x.dtype.kind == "u" and x.dtype.itemsize < 8))


# --------------------------------------------------------------------------
# Geometric judgements: one rule and one tolerance each
# --------------------------------------------------------------------------
#
# "Parallel", "zero area" and "singular" are decided here and nowhere else,
# each by one tolerance that is relative (scaled by the sizes involved), so
# that the answer does not change when a scene is measured in millimetres
# instead of metres.

PARALLEL_SINE = 1e-9
"""Two directions are parallel when the sine of their angle is at most this.

Whatever is built from two directions (a camera frame from ``up`` and the
gaze, a projection along ``v`` onto a plane, a ray's hit on a triangle's
plane) divides by that sine; at 1e-9 the result has lost about 9 of its 16
digits to rounding, which is where it stops meaning anything. A ray parallel
to a triangle misses it.
"""

ZERO_AREA = 8 * np.finfo(np.float64).eps
"""A triangle has zero area when twice its area is at most this times the sum
of the squared lengths of the two edges it was computed from.

The cross product ``(b - a) × (c - a)`` of two edges carries a rounding error
of a few ulps of ``|b - a| |c - a| <= (|b - a|² + |c - a|²) / 2``; anything
smaller is that noise, not an area. A polygon's area, a sum of ``n`` such
terms over its extent, is zero at ``n`` times the tolerance. (A triangle of
zero area has no normal and no barycentric coordinates: functions that need
them raise; functions that draw a set of triangles draw nothing for it. See
``docs/conventions.md``.)
"""

SINGULAR_CONDITION = 1e12
"""A matrix is singular when its condition number is above this (or infinite).

Its inverse would then lose more than 12 of 16 digits: an unprojected point
or a transformed normal would be mostly rounding error.
"""


def is_parallel(cross_length: ArrayLike, length_a: ArrayLike, length_b: ArrayLike) -> np.ndarray:
    """Whether two directions are parallel: ``|a × b| <= PARALLEL_SINE |a| |b|``.

    Also the test for a direction parallel to a plane, with ``|a · n|`` in
    place of ``|a × b|`` (the sine of the angle to the plane).

    Examples
    --------
    >>> bool(is_parallel(1e-12, 1.0, 1.0)), bool(is_parallel(1e-6, 1.0, 1.0))
    (True, False)
    """
    return np.asarray(cross_length) <= PARALLEL_SINE * np.asarray(length_a) * length_b


def is_zero_area(twice_area: ArrayLike, edges_squared: ArrayLike, terms: int = 1) -> np.ndarray:
    """Whether a triangle (or polygon) has zero area up to rounding (see :data:`ZERO_AREA`).

    Parameters
    ----------
    twice_area : float or array_like
        Twice the (signed) area, or the length of the cross product of two edges.
    edges_squared : float or array_like
        The squared lengths of the two edges added, ``|b - a|² + |c - a|²``
        (for a polygon: its extent squared).
    terms : int, optional
        How many cross products were summed (a polygon's vertex count).

    Examples
    --------
    >>> bool(is_zero_area(1e-17, 2.0)), bool(is_zero_area(1e-3, 2.0))
    (True, False)
    """
    return np.abs(twice_area) <= ZERO_AREA * terms * np.asarray(edges_squared)


def check_invertible(m: np.ndarray, name: str) -> np.ndarray:
    """Check that a checked square matrix is not singular (see :data:`SINGULAR_CONDITION`).

    Examples
    --------
    >>> check_invertible(np.eye(3), "matrix")[0]
    array([1., 0., 0.])
    >>> check_invertible(np.zeros((3, 3)), "view")
    Traceback (most recent call last):
        ...
    ValueError: view must be invertible; got a singular matrix (condition number inf)
    """
    condition = np.linalg.cond(m) if np.all(np.isfinite(m)) else np.inf
    if not np.isfinite(condition) or condition > SINGULAR_CONDITION:
        raise ValueError(
            f"{name} must be invertible; got a singular matrix (condition number {condition:.3g})"
        )
    return m


def is_zero_area_triangle(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """:func:`is_zero_area` of 2D triangles with corners ``a, b, c`` of shape (..., 2).

    Examples
    --------
    >>> bool(is_zero_area_triangle(np.zeros(2), np.ones(2), np.full(2, 2.0)))
    True
    """
    e1, e2 = b - a, c - a
    area = twice_area(a[..., 0], a[..., 1], b[..., 0], b[..., 1], c[..., 0], c[..., 1])
    return is_zero_area(area, np.sum(e1 * e1, axis=-1) + np.sum(e2 * e2, axis=-1))
