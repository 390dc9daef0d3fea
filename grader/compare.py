"""Comparisons of a learner's answer with the reference's.

Every function here is pure: it returns nothing when the answer is right and
raises :class:`Mismatch` when it is not, with the expected and the received
value attached and a one-line message a learner can act on::

    expected shape (2, 2), got (2,)
    entry [0, 1]: expected -1, got 1

Types are checked strictly, before any value: where the contract promises a
``numpy.ndarray`` the answer must be exactly that class (no subclass, whose
``__eq__`` could lie, no list), of the right dtype kind, the right shape, and
finite wherever the reference is finite. Only then are values compared, with
the tolerance the question states.

:class:`ImageMismatch` marks answers that are pictures, ``(H, W)`` or
``(H, W, 3)``, so that a report can show the learner's image beside the
reference's.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

__all__ = [
    "Mismatch",
    "ImageMismatch",
    "assert_close",
    "assert_scalar_close",
    "assert_equal_int",
    "assert_bool_equal",
    "assert_str_equal",
    "assert_none",
    "assert_same_pixels",
    "assert_valid_triangulation",
    "assert_same_triangles",
    "assert_same_cycle",
    "assert_image_close",
    "assert_raises",
    "assert_tuple",
    "assert_list",
    "assert_dict",
]


class Mismatch(AssertionError):
    """The answer differs from the reference.

    Attributes
    ----------
    message : str
        One line for the learner.
    expected, got : object
        The reference's value and the learner's.
    is_image : bool
        False here; True for :class:`ImageMismatch`.
    """

    is_image = False

    def __init__(self, message: str, *, expected: Any = None, got: Any = None) -> None:
        super().__init__(message)
        self.message = message
        self.expected = expected
        self.got = got

    def __str__(self) -> str:
        return self.message


class ImageMismatch(Mismatch):
    """A picture-valued answer differs from the reference's picture."""

    is_image = True


# --- Formatting ----------------------------------------------------------------


def _fmt(x: Any) -> str:
    """A short, readable form of one value for a message."""
    if isinstance(x, bool | np.bool_):
        return str(bool(x))
    if isinstance(x, int | np.integer):
        return str(int(x))
    if isinstance(x, float | np.floating):
        return f"{float(x):.10g}"
    if isinstance(x, np.ndarray):
        if x.size > 12:
            return f"array of shape {x.shape}"
        return np.array2string(x, precision=6, separator=", ").replace("\n", "")
    if isinstance(x, tuple | list) and len(x) <= 6:
        inner = ", ".join(_fmt(v) for v in x)
        return f"({inner})" if isinstance(x, tuple) else f"[{inner}]"
    text = repr(x)
    return text if len(text) <= 60 else text[:57] + "..."


def _type_name(x: Any) -> str:
    if isinstance(x, np.ndarray):
        return f"{type(x).__module__}.{type(x).__qualname__}"
    return type(x).__name__


def _index(idx: Sequence[int]) -> str:
    return "[" + ", ".join(str(int(i)) for i in idx) + "]"


def _first_unequal_entry(got: np.ndarray, exp: np.ndarray, show: Callable[[Any], Any]) -> None:
    """Raise a Mismatch naming the first entry where two same-shape arrays differ exactly."""
    where = np.argwhere(got != exp)
    if len(where):
        idx = tuple(where[0])
        more = f" ({len(where)} of {exp.size} entries wrong)" if len(where) > 1 else ""
        raise Mismatch(
            f"entry {_index(idx)}: expected {show(exp[idx])}, got {show(got[idx])}{more}",
            expected=exp,
            got=got,
        )


def _with_prefix(error: Mismatch, prefix: str) -> Mismatch:
    """The same mismatch (same class) with ``prefix`` before its message."""
    return type(error)(f"{prefix}{error.message}", expected=error.expected, got=error.got)


# --- Arrays ----------------------------------------------------------------------

_KIND_NAMES = {"f": "float", "i": "integer", "u": "integer", "b": "bool"}


def _check_ndarray(
    got: Any,
    expected: np.ndarray,
    *,
    kinds: str,
    shape: tuple[int, ...] | None,
    error: type[Mismatch] = Mismatch,
) -> None:
    """Type, dtype kind and shape of an array answer; raise ``error`` if wrong."""
    __tracebackhide__ = True  # pytest: keep the comparison's frames out of reports
    if type(got) is not np.ndarray:
        raise error(f"expected a numpy.ndarray, got {_type_name(got)}", expected=expected, got=got)
    if got.dtype.kind not in kinds:
        want = " or ".join(dict.fromkeys(_KIND_NAMES[k] for k in kinds))
        article = "an" if want[0] in "aeiou" else "a"
        raise error(
            f"expected {article} {want} array, got dtype {got.dtype}", expected=expected, got=got
        )
    want_shape = expected.shape if shape is None else tuple(shape)
    if got.shape != want_shape:
        raise error(f"expected shape {want_shape}, got {got.shape}", expected=expected, got=got)


def _first_bad(
    got: np.ndarray, expected: np.ndarray, atol: float, rtol: float
) -> tuple[np.ndarray, np.ndarray]:
    """The mask of wrong entries (tolerance, non-finite, infinities) and the wrong indices."""
    g = got.astype(np.float64)
    e = expected.astype(np.float64)
    finite = np.isfinite(e)
    with np.errstate(invalid="ignore", over="ignore"):
        close = np.abs(g - e) <= atol + rtol * np.abs(e)
    # Where the reference is finite the answer must be finite and close; where
    # it is ±inf (a missed ray) the answer must be the same infinity; where it
    # is NaN the answer must be NaN too.
    good = np.where(finite, np.isfinite(g) & close, (g == e) | (np.isnan(e) & np.isnan(g)))
    bad = ~good
    return bad, np.argwhere(bad)


def assert_close(
    got: Any,
    expected: Any,
    *,
    atol: float,
    rtol: float = 0.0,
    shape: tuple[int, ...] | None = None,
) -> None:
    """An array of floats, equal to ``expected`` within ``atol + rtol·|expected|``.

    Parameters
    ----------
    got : object
        The learner's answer; must be a ``numpy.ndarray`` (not a subclass) of
        a float dtype (an integer or float dtype if ``expected`` is integer).
    expected : array_like
        The reference's answer.
    atol, rtol : float
        Absolute and relative tolerance, per entry.
    shape : tuple of int, optional
        The required shape; that of ``expected`` if not given.

    Raises
    ------
    Mismatch
        Naming the first wrong thing: the type, dtype, shape, or the first
        entry out of tolerance (how many entries are wrong when several are).

    Examples
    --------
    >>> assert_close(np.eye(2), [[1, 0], [0, 1]], atol=1e-9)
    >>> assert_close(np.eye(2), [[1, 0], [0, -1]], atol=1e-9)
    Traceback (most recent call last):
        ...
    grader.compare.Mismatch: entry [1, 1]: expected -1, got 1; tolerance atol 1e-09
    """
    __tracebackhide__ = True  # pytest: keep the comparison's frames out of reports
    exp = np.asarray(expected)
    kinds = "f" if exp.dtype.kind == "f" else "fiu"
    _check_ndarray(got, exp, kinds=kinds, shape=shape)
    _compare_values(got, exp, atol=atol, rtol=rtol, error=Mismatch)


def _compare_values(
    got: np.ndarray, exp: np.ndarray, *, atol: float, rtol: float, error: type[Mismatch]
) -> None:
    __tracebackhide__ = True  # pytest: keep the comparison's frames out of reports
    bad, where = _first_bad(got, exp, atol, rtol)
    if len(where) == 0:
        return
    idx = tuple(where[0])
    count = len(where)
    more = f" ({count} of {exp.size} entries wrong)" if count > 1 else ""
    tol = f"atol {atol:g}" + (f", rtol {rtol:g}" if rtol else "")
    raise error(
        f"entry {_index(idx)}: expected {_fmt(exp[idx])}, got {_fmt(got[idx])}{more}; "
        f"tolerance {tol}",
        expected=exp,
        got=got,
    )


def _is_real_scalar(x: Any) -> bool:
    if isinstance(x, bool | np.bool_):
        return False
    if isinstance(x, int | float | np.integer | np.floating):
        return True
    return type(x) is np.ndarray and x.shape == () and x.dtype.kind in "fiu"


def assert_scalar_close(got: Any, expected: Any, *, atol: float, rtol: float = 0.0) -> None:
    """One real number (Python or numpy, not bool), equal within the tolerance.

    Raises
    ------
    Mismatch
        If ``got`` is not a real number, is not finite where ``expected`` is,
        or differs by more than ``atol + rtol·|expected|``.

    Examples
    --------
    >>> assert_scalar_close(0.5000000001, 0.5, atol=1e-6)
    >>> assert_scalar_close("0.5", 0.5, atol=1e-6)
    Traceback (most recent call last):
        ...
    grader.compare.Mismatch: expected a number, got str
    """
    __tracebackhide__ = True  # pytest: keep the comparison's frames out of reports
    if not _is_real_scalar(got):
        raise Mismatch(f"expected a number, got {_type_name(got)}", expected=expected, got=got)
    g, e = float(got), float(expected)
    if math.isfinite(e):
        ok = math.isfinite(g) and abs(g - e) <= atol + rtol * abs(e)
    else:
        ok = g == e or (math.isnan(e) and math.isnan(g))
    if not ok:
        tol = f"atol {atol:g}" + (f", rtol {rtol:g}" if rtol else "")
        raise Mismatch(
            f"expected {_fmt(e)}, got {_fmt(g)}; tolerance {tol}", expected=expected, got=got
        )


def assert_equal_int(got: Any, expected: Any, *, shape: tuple[int, ...] | None = None) -> None:
    """Integers, exactly: one int (Python or numpy, not bool) or an integer array.

    ``expected`` decides which: a scalar needs a scalar, an array needs a
    ``numpy.ndarray`` of an integer dtype (int64 by the contract).

    Raises
    ------
    Mismatch
        On a wrong type, dtype, shape, or the first differing entry.

    Examples
    --------
    >>> assert_equal_int(np.array([2, 0, 1]), [2, 0, 1])
    >>> assert_equal_int(np.array([2.0, 0.0, 1.0]), [2, 0, 1])
    Traceback (most recent call last):
        ...
    grader.compare.Mismatch: expected an integer array, got dtype float64
    """
    __tracebackhide__ = True  # pytest: keep the comparison's frames out of reports
    if isinstance(expected, int | np.integer) and not isinstance(expected, bool | np.bool_):
        integral = isinstance(got, int | np.integer) and not isinstance(got, bool | np.bool_)
        if not integral:
            raise Mismatch(
                f"expected an integer, got {_type_name(got)}", expected=expected, got=got
            )
        if int(got) != int(expected):
            raise Mismatch(f"expected {int(expected)}, got {int(got)}", expected=expected, got=got)
        return
    exp = np.asarray(expected)
    _check_ndarray(got, exp, kinds="iu", shape=shape)
    _first_unequal_entry(got, exp, _fmt)


def assert_bool_equal(got: Any, expected: Any) -> None:
    """A bool (Python or numpy) or a bool array (a mask), exactly.

    Examples
    --------
    >>> assert_bool_equal(np.array([True, False]), [True, False])
    >>> assert_bool_equal(1, True)
    Traceback (most recent call last):
        ...
    grader.compare.Mismatch: expected True or False, got int
    """
    __tracebackhide__ = True  # pytest: keep the comparison's frames out of reports
    if isinstance(expected, bool | np.bool_):
        if not isinstance(got, bool | np.bool_):
            raise Mismatch(
                f"expected True or False, got {_type_name(got)}", expected=expected, got=got
            )
        if bool(got) != bool(expected):
            raise Mismatch(
                f"expected {bool(expected)}, got {bool(got)}", expected=expected, got=got
            )
        return
    exp = np.asarray(expected)
    _check_ndarray(got, exp, kinds="b", shape=None)
    _first_unequal_entry(got, exp, bool)


def assert_str_equal(got: Any, expected: str) -> None:
    """A string, exactly.

    Examples
    --------
    >>> assert_str_equal("rigid", "rigid")
    >>> assert_str_equal("affine", "rigid")
    Traceback (most recent call last):
        ...
    grader.compare.Mismatch: expected 'rigid', got 'affine'
    """
    __tracebackhide__ = True  # pytest: keep the comparison's frames out of reports
    if type(got) is not str:
        raise Mismatch(f"expected a str, got {_type_name(got)}", expected=expected, got=got)
    if got != expected:
        raise Mismatch(f"expected {expected!r}, got {got!r}", expected=expected, got=got)


def assert_none(got: Any) -> None:
    """``None``, e.g. a line that misses the clipping window.

    Examples
    --------
    >>> assert_none(None)
    >>> assert_none(np.zeros(4))
    Traceback (most recent call last):
        ...
    grader.compare.Mismatch: expected None, got [0., 0., 0., 0.]
    """
    __tracebackhide__ = True  # pytest: keep the comparison's frames out of reports
    if got is not None:
        raise Mismatch(f"expected None, got {_fmt(got)}", expected=None, got=got)


# --- Pixels --------------------------------------------------------------------


def _pixel(row: np.ndarray) -> str:
    return "(" + ", ".join(str(int(v)) for v in row) + ")"


def _pixel_list(rows: Sequence[tuple[int, ...]], limit: int = 4) -> str:
    shown = ", ".join("(" + ", ".join(str(v) for v in r) + ")" for r in rows[:limit])
    return shown + (f" and {len(rows) - limit} more" if len(rows) > limit else "")


def assert_same_pixels(got: Any, expected: Any, *, ordered: bool) -> None:
    """Integer pixels (K, 2) as (x, y) rows: the same sequence, or the same set.

    With ``ordered=True`` (lines, drawn from the first endpoint) the rows
    must match one by one. With ``ordered=False`` (circles) the answer must
    hold each expected pixel exactly once and no other pixel.

    Raises
    ------
    Mismatch
        On a wrong type or dtype; with ``ordered`` on a wrong count or the
        first differing pixel; without, naming missing, extra or repeated
        pixels.

    Examples
    --------
    >>> assert_same_pixels(np.array([[1, 0], [0, 0]]), [[0, 0], [1, 0]], ordered=False)
    >>> assert_same_pixels(np.array([[1, 0], [0, 0]]), [[0, 0], [1, 0]], ordered=True)
    Traceback (most recent call last):
        ...
    grader.compare.Mismatch: pixel 0: expected (0, 0), got (1, 0)
    """
    __tracebackhide__ = True  # pytest: keep the comparison's frames out of reports
    exp = np.asarray(expected).reshape(-1, 2)
    if type(got) is not np.ndarray:
        raise Mismatch(f"expected a numpy.ndarray, got {_type_name(got)}", expected=exp, got=got)
    if got.dtype.kind not in "iu":
        raise Mismatch(f"expected an integer array, got dtype {got.dtype}", expected=exp, got=got)
    if got.ndim != 2 or got.shape[1] != 2:
        raise Mismatch(f"expected shape (K, 2), got {got.shape}", expected=exp, got=got)
    if ordered:
        if len(got) != len(exp):
            raise Mismatch(f"expected {len(exp)} pixels, got {len(got)}", expected=exp, got=got)
        differ = np.flatnonzero(np.any(got != exp, axis=1))
        if len(differ):
            k = int(differ[0])
            raise Mismatch(
                f"pixel {k}: expected {_pixel(exp[k])}, got {_pixel(got[k])}",
                expected=exp,
                got=got,
            )
        return
    if len(got) > 4 * len(exp) + 1024:
        raise Mismatch(f"expected {len(exp)} pixels, got {len(got)}", expected=exp, got=got)
    # Set arithmetic on sorted unique rows in numpy: never a Python loop over the
    # learner's rows, whose number is bounded just above.
    want = np.unique(exp.astype(np.int64), axis=0)
    rows = got.astype(np.int64, copy=False)
    have, counts = np.unique(rows, axis=0, return_counts=True)

    def absent(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Rows of ``a`` not in ``b`` (both sorted and unique)."""
        if not len(b):
            return a
        both = np.concatenate([a, b])
        _, index, count = np.unique(both, axis=0, return_index=True, return_counts=True)
        return both[np.sort(index[(count == 1) & (index < len(a))])]

    def listed(found: np.ndarray) -> str:
        shown = [tuple(int(v) for v in r) for r in found[:4]]
        more = len(found) - len(shown)
        return _pixel_list(shown) + (f" and {more} more" if more else "")

    missing, extra = absent(want, have), absent(have, want)
    parts = []
    if len(missing):
        parts.append(f"missing {len(missing)} pixel(s) {listed(missing)}")
    if len(extra):
        parts.append(f"{len(extra)} extra pixel(s) {listed(extra)}")
    if not parts and len(have) != len(rows):
        parts.append(f"pixel(s) listed more than once {listed(have[counts > 1])}")
    if parts:
        raise Mismatch("; ".join(parts), expected=exp, got=got)


# --- Triangulations -----------------------------------------------------------------


def _triangle_array(got: Any, n: int, expected: Any) -> np.ndarray:
    if type(got) is not np.ndarray:
        raise Mismatch(
            f"expected a numpy.ndarray, got {_type_name(got)}", expected=expected, got=got
        )
    if got.dtype.kind not in "iu":
        raise Mismatch(
            f"expected an integer array, got dtype {got.dtype}", expected=expected, got=got
        )
    if got.shape != (n - 2, 3):
        raise Mismatch(
            f"expected shape ({n - 2}, 3) (n - 2 triangles of a polygon with {n} vertices), "
            f"got {got.shape}",
            expected=expected,
            got=got,
        )
    if got.size and (got.min() < 0 or got.max() >= n):
        k = int(np.flatnonzero(np.any((got < 0) | (got >= n), axis=1))[0])
        raise Mismatch(
            f"triangle {k} = {_pixel(got[k])} has an index outside 0..{n - 1}",
            expected=expected,
            got=got,
        )
    return got.astype(np.int64)


def assert_valid_triangulation(got: Any, polygon: Any, *, expected: Any = None) -> None:
    """``got`` triangulates ``polygon``: any valid answer, not only the reference's.

    A triangulation of a simple polygon with n vertices, using its vertices
    only, is n − 2 triangles of vertex indices that tile it. This is checked
    without any geometry that rounding could upset:

    - each triangle has three different indices and is counter-clockwise
      (twice its area at least ``-1e-12`` times the polygon's size squared:
      a zero-area ear at a collinear vertex is allowed, a clockwise one not);
    - the triangles' edges cancel in pairs except for the polygon's own edges,
      each used once in the polygon's counter-clockwise direction.

    The second condition says the triangles' boundaries add up to the
    polygon's, so every point of the plane is covered (counting
    orientation) as often as the polygon winds around it: once inside, never
    outside. With all triangles counter-clockwise that means no overlap, no
    gap and nothing outside; their areas therefore add up to the polygon's.

    Parameters
    ----------
    got : object
        The learner's triangles, an integer ``numpy.ndarray`` of shape
        ``(n - 2, 3)``.
    polygon : array_like, shape (n, 2)
        The polygon's vertices, clockwise or counter-clockwise.
    expected : object, optional
        The reference's triangles, only attached to the mismatch.

    Raises
    ------
    Mismatch
        Naming the first triangle or edge that is wrong.

    Examples
    --------
    >>> square = [[0, 0], [1, 0], [1, 1], [0, 1]]
    >>> assert_valid_triangulation(np.array([[0, 1, 2], [0, 2, 3]]), square)
    >>> assert_valid_triangulation(np.array([[1, 2, 3], [3, 0, 1]]), square)
    >>> assert_valid_triangulation(np.array([[0, 1, 2], [0, 1, 3]]), square)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    grader.compare.Mismatch: edge (0, 1) of the polygon is covered 2 times, not once...
    """
    __tracebackhide__ = True  # pytest: keep the comparison's frames out of reports
    poly = np.asarray(polygon, dtype=np.float64)
    n = len(poly)
    tris = _triangle_array(got, n, expected)
    for k, t in enumerate(tris):
        if len(set(t.tolist())) != 3:
            raise Mismatch(
                f"triangle {k} = {_pixel(t)} repeats a vertex", expected=expected, got=got
            )
    a, b, c = poly[tris[:, 0]], poly[tris[:, 1]], poly[tris[:, 2]]
    twice_area = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (
        c[:, 0] - a[:, 0]
    )
    size = float(np.ptp(poly, axis=0).max()) if n else 0.0
    clockwise = np.flatnonzero(twice_area < -1e-12 * size * size)
    if len(clockwise):
        k = int(clockwise[0])
        raise Mismatch(
            f"triangle {k} = {_pixel(tris[k])} is clockwise (triangles must be counter-clockwise)",
            expected=expected,
            got=got,
        )
    x, y = poly[:, 0], poly[:, 1]
    polygon_ccw = float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)) > 0
    # Net count of each directed edge: +1 for (i, j), −1 for (j, i).
    net: dict[tuple[int, int], int] = {}
    for t in tris.tolist():
        for i, j in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            key, sign = ((i, j), 1) if i < j else ((j, i), -1)
            net[key] = net.get(key, 0) + sign
    for i in range(n):
        j = (i + 1) % n
        # The polygon's edge i → j, walked counter-clockwise.
        start, end = (i, j) if polygon_ccw else (j, i)
        key, sign = ((start, end), 1) if start < end else ((end, start), -1)
        times = net.get(key, 0) * sign
        if times != 1:
            why = "triangles overlap" if times > 1 else "a gap, or a triangle outside"
            raise Mismatch(
                f"edge ({i}, {j}) of the polygon is covered {times} times, not once ({why})",
                expected=expected,
                got=got,
            )
        net[key] = 0
    for (i, j), count in net.items():
        if count != 0:
            raise Mismatch(
                f"diagonal ({i}, {j}) does not have a triangle on each side "
                "(triangles overlap or leave a gap)",
                expected=expected,
                got=got,
            )


def _canonical(tri: Sequence[int]) -> tuple[int, int, int]:
    """A triangle's indices rotated so that the smallest comes first (order kept)."""
    k = min(range(3), key=lambda i: tri[i])
    return (int(tri[k]), int(tri[(k + 1) % 3]), int(tri[(k + 2) % 3]))


def assert_same_triangles(got: Any, expected: Any) -> None:
    """The same set of triangles as the reference, up to rotation of each one.

    Use it only where the triangulation is unique (a triangle; a polygon
    whose triangulation is forced); elsewhere use
    :func:`assert_valid_triangulation`. ``(0, 1, 2)`` equals ``(1, 2, 0)``
    but not ``(0, 2, 1)``, whose orientation differs.

    Examples
    --------
    >>> assert_same_triangles(np.array([[1, 2, 0]]), [[0, 1, 2]])
    >>> assert_same_triangles(np.array([[0, 2, 1]]), [[0, 1, 2]])
    Traceback (most recent call last):
        ...
    grader.compare.Mismatch: missing triangle(s) (0, 1, 2); unexpected triangle(s) (0, 2, 1)
    """
    __tracebackhide__ = True  # pytest: keep the comparison's frames out of reports
    exp = np.asarray(expected).reshape(-1, 3)
    if type(got) is not np.ndarray:
        raise Mismatch(f"expected a numpy.ndarray, got {_type_name(got)}", expected=exp, got=got)
    if got.dtype.kind not in "iu":
        raise Mismatch(f"expected an integer array, got dtype {got.dtype}", expected=exp, got=got)
    if got.shape != exp.shape:
        raise Mismatch(f"expected shape {exp.shape}, got {got.shape}", expected=exp, got=got)
    want = sorted(_canonical(t) for t in exp.tolist())
    have = sorted(_canonical(t) for t in got.tolist())
    if want != have:
        missing = sorted(set(want) - set(have))
        extra = sorted(set(have) - set(want))
        parts = []
        if missing:
            parts.append(f"missing triangle(s) {_pixel_list(missing)}")
        if extra:
            parts.append(f"unexpected triangle(s) {_pixel_list(extra)}")
        if not parts:
            parts.append("a triangle is listed more than once")
        raise Mismatch("; ".join(parts), expected=exp, got=got)


# --- Images ----------------------------------------------------------------------


def assert_same_cycle(got: Any, expected: Any, *, atol: float, rtol: float = 0.0) -> None:
    """The rows of a polygon (one vertex per row) in the same cyclic order, starting anywhere.

    A clipped polygon may start its walk at any vertex; its winding must be
    the reference's. The answer's walk is started at its row nearest the
    reference's first row, then compared within ``atol + rtol·|expected|``.

    Examples
    --------
    >>> square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    >>> assert_same_cycle(np.roll(square, 1, axis=0), square, atol=1e-9)
    >>> assert_same_cycle(square[::-1], square, atol=1e-9)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    grader.compare.Mismatch: the vertices are right but in the reverse order: keep the ...
    """
    __tracebackhide__ = True
    exp = np.asarray(expected)
    assert_close(got, exp, shape=exp.shape, atol=np.inf)
    if len(exp) == 0:
        return
    start = int(np.argmin(np.abs(got - exp[0]).max(axis=1)))
    rolled = np.roll(got, -start, axis=0)
    backwards = np.roll(got[::-1], start + 1 - len(got), axis=0)
    if not np.allclose(rolled, exp, atol=atol, rtol=rtol) and np.allclose(
        backwards, exp, atol=atol, rtol=rtol
    ):
        raise Mismatch(
            "the vertices are right but in the reverse order: keep the polygon's winding",
            expected=exp,
            got=got,
        )
    assert_close(rolled, exp, atol=atol, rtol=rtol)


def assert_image_close(
    got: Any,
    expected: Any,
    *,
    atol: float = 0.0,
    rtol: float = 0.0,
    max_bad_fraction: float = 0.0,
) -> None:
    """A picture ``(H, W)`` or ``(H, W, 3)``, pixel by pixel; raises :class:`ImageMismatch`.

    A float image is compared within ``atol + rtol·|expected|`` per entry, a
    bool image (a mask) exactly; at most ``max_bad_fraction`` of the pixels
    may differ (0 unless told).

    Examples
    --------
    >>> assert_image_close(np.zeros((2, 2)), np.zeros((2, 2)), atol=1e-6)
    >>> assert_image_close(np.zeros((2, 2)), np.eye(2), atol=1e-6)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    grader.compare.ImageMismatch: 2 of 4 pixels differ (atol 1e-06); first at [y, x] = [0, 0]...
    """
    __tracebackhide__ = True  # pytest: keep the comparison's frames out of reports
    exp = np.asarray(expected)
    kinds = {"b": "b", "f": "f"}.get(exp.dtype.kind, "fiu")
    _check_ndarray(got, exp, kinds=kinds, shape=None, error=ImageMismatch)
    if exp.dtype.kind == "b":
        bad = got != exp
    else:
        bad, _ = _first_bad(got, exp, atol, rtol)
    if bad.ndim == 3:
        bad = bad.any(axis=2)
    count = int(bad.sum())
    if count == 0 or count <= max_bad_fraction * bad.size:
        return
    y, x = (int(v) for v in np.argwhere(bad)[0])
    tol = "" if exp.dtype.kind == "b" else f" (atol {atol:g})"
    raise ImageMismatch(
        f"{count} of {bad.size} pixels differ{tol}; first at [y, x] = [{y}, {x}]: "
        f"expected {_fmt(exp[y, x])}, got {_fmt(got[y, x])}",
        expected=exp,
        got=got,
    )


# --- Errors ----------------------------------------------------------------------


def assert_raises(
    call: Callable[..., Any], *args: Any, exc_type: str = "ValueError", **kwargs: Any
) -> None:
    """Calling ``call(*args, **kwargs)`` must raise ``exc_type`` (a class name).

    ``call`` is usually ``submission.<name>``, which reports the learner's
    exception as a :class:`grader.errors.SubmissionError` of kind
    ``"raised"``; a plain function raising directly works too. A missing
    function, a timeout or a crash is not an answer: that
    :class:`~grader.errors.SubmissionError` propagates unchanged.

    Raises
    ------
    Mismatch
        If the call returned, or raised another exception.

    Examples
    --------
    >>> assert_raises(int, "x")
    >>> assert_raises(int, "3")
    Traceback (most recent call last):
        ...
    grader.compare.Mismatch: expected ValueError, but it returned 3
    """
    __tracebackhide__ = True  # pytest: keep the comparison's frames out of reports
    from grader.errors import SubmissionError

    try:
        result = call(*args, **kwargs)
    except SubmissionError as e:
        if e.kind != "raised":
            raise
        # A subclass is the class: LinAlgError is a ValueError.
        if exc_type in (e.exc_type, *e.exc_mro):
            return
        raise Mismatch(
            f"expected {exc_type}, got {e.exc_type or 'an exception'}",
            expected=exc_type,
            got=e.exc_type,
        ) from None
    except Exception as e:  # a plain callable, called in process
        if exc_type in [c.__name__ for c in type(e).__mro__]:
            return
        raise Mismatch(
            f"expected {exc_type}, got {type(e).__name__}: {e}",
            expected=exc_type,
            got=type(e).__name__,
        ) from None
    raise Mismatch(
        f"expected {exc_type}, but it returned {_fmt(result)}", expected=exc_type, got=result
    )


# --- Containers --------------------------------------------------------------------

Compare = Callable[[Any, Any], None]


def assert_tuple(
    got: Any, expected: Sequence[Any], compares: Sequence[Compare], names: Sequence[str] = ()
) -> None:
    """A tuple (or list) of fixed length, each element checked by its own compare.

    ``compares[i](got[i], expected[i])`` checks element i; a mismatch there is
    reported as ``element i (name): ...``.

    Examples
    --------
    >>> import functools
    >>> close = functools.partial(assert_scalar_close, atol=1e-9)
    >>> assert_tuple((0.0, 0.5), (0.0, 0.5), [close, close], ["x", "y"])
    >>> assert_tuple((0.0, -0.5), (0.0, 0.5), [close, close], ["x", "y"])
    Traceback (most recent call last):
        ...
    grader.compare.Mismatch: y: expected 0.5, got -0.5; tolerance atol 1e-09
    """
    __tracebackhide__ = True  # pytest: keep the comparison's frames out of reports
    if not isinstance(got, tuple | list):
        raise Mismatch(
            f"expected a tuple of {len(expected)}, got {_type_name(got)}",
            expected=expected,
            got=got,
        )
    if len(got) != len(expected):
        raise Mismatch(
            f"expected a tuple of {len(expected)}, got {len(got)} values",
            expected=expected,
            got=got,
        )
    for i, (g, e, compare) in enumerate(zip(got, expected, compares, strict=True)):
        try:
            compare(g, e)
        except Mismatch as m:
            label = names[i] if i < len(names) else f"element {i}"
            raise _with_prefix(m, f"{label}: ") from None


def assert_list(got: Any, expected: Sequence[Any], compare: Compare, *, what: str = "item") -> None:
    """A list (or tuple) as long as ``expected``, item by item with ``compare``.

    Examples
    --------
    >>> import functools
    >>> assert_list([np.zeros(2)], [np.zeros(2)], functools.partial(assert_close, atol=0))
    >>> assert_list([], [np.zeros(2)], functools.partial(assert_close, atol=0), what="level")
    Traceback (most recent call last):
        ...
    grader.compare.Mismatch: expected a list of 1 level(s), got 0
    """
    __tracebackhide__ = True  # pytest: keep the comparison's frames out of reports
    if not isinstance(got, list | tuple):
        raise Mismatch(f"expected a list, got {_type_name(got)}", expected=expected, got=got)
    if len(got) != len(expected):
        raise Mismatch(
            f"expected a list of {len(expected)} {what}(s), got {len(got)}",
            expected=expected,
            got=got,
        )
    for i, (g, e) in enumerate(zip(got, expected, strict=True)):
        try:
            compare(g, e)
        except Mismatch as m:
            raise _with_prefix(m, f"{what} {i}: ") from None


def assert_dict(got: Any, expected: dict[str, Any], compare: Compare) -> None:
    """A dict with exactly the expected keys, each value checked with ``compare``.

    Examples
    --------
    >>> assert_dict({"a": True}, {"a": True}, assert_bool_equal)
    >>> assert_dict({"a": False}, {"a": True}, assert_bool_equal)
    Traceback (most recent call last):
        ...
    grader.compare.Mismatch: key 'a': expected True, got False
    """
    __tracebackhide__ = True  # pytest: keep the comparison's frames out of reports
    if not isinstance(got, dict):
        raise Mismatch(f"expected a dict, got {_type_name(got)}", expected=expected, got=got)
    missing = [k for k in expected if k not in got]
    extra = [k for k in got if k not in expected]
    if missing or extra:
        parts = []
        if missing:
            parts.append("missing key(s) " + ", ".join(repr(k) for k in missing))
        if extra:
            parts.append("unexpected key(s) " + ", ".join(repr(k) for k in extra[:4]))
        raise Mismatch("; ".join(parts), expected=expected, got=got)
    for key, e in expected.items():
        try:
            compare(got[key], e)
        except Mismatch as m:
            raise _with_prefix(m, f"key {key!r}: ") from None
