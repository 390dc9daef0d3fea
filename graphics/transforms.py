"""Transformations: 2D rotation, scaling, shearing, affine maps, 3D matrices.

The lecture's order: the 2×2 linear maps first, then homogeneous coordinates
(which turn a translation into a matrix product), composition, the 4×4
matrices of 3D, the change of orthonormal basis, and last the table of what
each kind of transformation preserves.

Conventions: matrices act on column vectors (``p' = M @ p``); a point set is
an array of shape ``(N, d)``, one point per row, so :func:`apply` computes
``points @ M.T``. Angles are radians; rotations are counter-clockwise (about
an axis: counter-clockwise looking from the axis' tip towards the origin).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from graphics._checks import (
    check_array,
    check_invertible,
    check_matrix,
    check_scalar,
    check_vector,
    normalize,
)

__all__ = [
    "rotation_2d",
    "scaling_2d",
    "shear_2d",
    "to_homogeneous",
    "from_homogeneous",
    "translation_2d",
    "rotation_about_2d",
    "translation",
    "scaling",
    "rotation_x",
    "rotation_y",
    "rotation_z",
    "rotation_axis_angle",
    "compose",
    "apply",
    "change_of_basis",
    "normal_matrix",
    "transform_kind",
    "preserves",
]

# A homogeneous w this small relative to the point's largest coordinate is a
# point at infinity: dividing by it would give inf or meaningless huge values.
W_TOLERANCE = 1e-12

# Entries closer than this are equal when classifying a matrix (after it is
# scaled so that its bottom-right entry is 1) and when checking orthonormality.
MATRIX_TOLERANCE = 1e-9


# --- 2D linear maps --------------------------------------------------------


def rotation_2d(theta: float) -> np.ndarray:
    """Rotation of the plane by ``theta`` radians, counter-clockwise.

    Parameters
    ----------
    theta : float
        The angle in radians.

    Returns
    -------
    numpy.ndarray, shape (2, 2)
        ``[[cos θ, −sin θ], [sin θ, cos θ]]``.

    Raises
    ------
    ValueError
        If ``theta`` is not a finite number.

    Examples
    --------
    >>> rotation_2d(np.pi / 2).round(12)
    array([[ 0., -1.],
           [ 1.,  0.]])
    """
    theta = check_scalar(theta, "theta")
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


def scaling_2d(r: float, s: float) -> np.ndarray:
    """Scaling by ``r`` along x and ``s`` along y.

    Parameters
    ----------
    r, s : float
        The factors; zero and negative factors are allowed (a negative one
        mirrors).

    Returns
    -------
    numpy.ndarray, shape (2, 2)
        ``diag(r, s)``.

    Raises
    ------
    ValueError
        If ``r`` or ``s`` is not a finite number.

    Examples
    --------
    >>> scaling_2d(2, 3)
    array([[2., 0.],
           [0., 3.]])
    """
    r = check_scalar(r, "r")
    s = check_scalar(s, "s")
    return np.array([[r, 0.0], [0.0, s]])


def shear_2d(x: float, y: float) -> np.ndarray:
    """Shear: x grows by ``x`` times y, y grows by ``y`` times x.

    Parameters
    ----------
    x, y : float
        The shear factors.

    Returns
    -------
    numpy.ndarray, shape (2, 2)
        ``[[1, x], [y, 1]]``, as in the lecture.

    Raises
    ------
    ValueError
        If ``x`` or ``y`` is not a finite number.

    Examples
    --------
    >>> shear_2d(0.5, 0)
    array([[1. , 0.5],
           [0. , 1. ]])
    """
    x = check_scalar(x, "x")
    y = check_scalar(y, "y")
    return np.array([[1.0, x], [y, 1.0]])


# --- Homogeneous coordinates -----------------------------------------------


def to_homogeneous(points: ArrayLike) -> np.ndarray:
    """Append ``w = 1`` to each point: (x, y) ⇒ (x, y, 1).

    Parameters
    ----------
    points : array_like, shape (N, d) or (d,)
        Cartesian points, one per row (or a single point).

    Returns
    -------
    numpy.ndarray, shape (N, d + 1) or (d + 1,)
        The same points with a last coordinate 1.

    Raises
    ------
    ValueError
        If ``points`` has another shape or is not finite.

    Examples
    --------
    >>> to_homogeneous([[1, 2], [3, 4]])
    array([[1., 2., 1.],
           [3., 4., 1.]])
    >>> to_homogeneous([1, 2, 3])
    array([1., 2., 3., 1.])
    """
    pts = check_array(points, "points", [("N", "d"), ("d",)])
    ones = np.ones(pts.shape[:-1] + (1,))
    return np.concatenate([pts, ones], axis=-1)


def from_homogeneous(points: ArrayLike) -> np.ndarray:
    """Divide by the last coordinate and drop it: (x, y, w) ⇒ (x/w, y/w).

    Parameters
    ----------
    points : array_like, shape (N, d + 1) or (d + 1,)
        Homogeneous points, one per row (or a single point); ``d ≥ 1``.

    Returns
    -------
    numpy.ndarray, shape (N, d) or (d,)
        The Cartesian points.

    Raises
    ------
    ValueError
        If a point has ``w = 0`` (a point at infinity: ``|w|`` at most
        ``1e-12`` times the point's largest coordinate), or ``points`` has
        another shape or is not finite.

    Examples
    --------
    >>> from_homogeneous([[2, 4, 2], [3, 6, 3]])
    array([[1., 2.],
           [1., 2.]])
    >>> from_homogeneous([1, 0, 0])
    Traceback (most recent call last):
        ...
    ValueError: points must have w != 0; point 0 has w = 0.0 (a point at infinity)
    """
    pts = check_array(points, "points", [("N", "d"), ("d",)])
    if pts.shape[-1] < 2:
        raise ValueError(f"points must have at least 2 homogeneous coordinates; got {pts.shape}")
    single = pts.ndim == 1
    rows = np.atleast_2d(pts)
    cartesian = _divide_by_w(rows[:, :-1], rows[:, -1], "points")
    return cartesian[0] if single else cartesian


def _divide_by_w(xyz: np.ndarray, w: np.ndarray, name: str) -> np.ndarray:
    """Divide rows of ``xyz`` by ``w``; a w of (relatively) zero is an error."""
    size = np.maximum(np.abs(xyz).max(axis=1, initial=0.0), np.abs(w))
    at_infinity = np.abs(w) <= W_TOLERANCE * size
    # A row of all zeros is no point at all; it is reported the same way.
    at_infinity |= size == 0.0
    if np.any(at_infinity):
        index = int(np.flatnonzero(at_infinity)[0])
        raise ValueError(
            f"{name} must have w != 0; point {index} has w = {w[index]} (a point at infinity)"
        )
    return xyz / w[:, None] + 0.0  # + 0.0 turns -0.0 into 0.0


def translation_2d(a: float, b: float) -> np.ndarray:
    """Translation by (a, b), as a 3×3 homogeneous matrix.

    Parameters
    ----------
    a, b : float
        The offsets along x and y.

    Returns
    -------
    numpy.ndarray, shape (3, 3)
        ``[[1, 0, a], [0, 1, b], [0, 0, 1]]``.

    Raises
    ------
    ValueError
        If ``a`` or ``b`` is not a finite number.

    Examples
    --------
    >>> translation_2d(2, 3) @ [1, 1, 1]
    array([3., 4., 1.])
    """
    a = check_scalar(a, "a")
    b = check_scalar(b, "b")
    return np.array([[1.0, 0.0, a], [0.0, 1.0, b], [0.0, 0.0, 1.0]])


def rotation_about_2d(theta: float, center: ArrayLike) -> np.ndarray:
    """Rotation by ``theta`` about ``center``: T(c) · R(θ) · T(−c).

    Read right to left, as the lecture does: translate the centre to the
    origin, rotate about the origin, translate back.

    Parameters
    ----------
    theta : float
        The angle in radians, counter-clockwise.
    center : array_like, shape (2,)
        The fixed point.

    Returns
    -------
    numpy.ndarray, shape (3, 3)
        The homogeneous matrix.

    Raises
    ------
    ValueError
        If ``theta`` is not a finite number or ``center`` is not two finite
        numbers.

    Examples
    --------
    >>> m = rotation_about_2d(np.pi / 2, [1, 1])
    >>> (m @ [2, 1, 1]).round(12)
    array([1., 2., 1.])
    """
    theta = check_scalar(theta, "theta")
    c = check_vector(center, "center", 2)
    rotation = np.eye(3)
    rotation[:2, :2] = rotation_2d(theta)
    return translation_2d(c[0], c[1]) @ rotation @ translation_2d(-c[0], -c[1])


# --- 3D matrices -------------------------------------------------------------


def translation(a: float, b: float, c: float) -> np.ndarray:
    """Translation T(a, b, c) by (a, b, c), a 4×4 homogeneous matrix.

    Parameters
    ----------
    a, b, c : float
        The offsets along x, y and z.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        The identity with (a, b, c) in the last column.

    Raises
    ------
    ValueError
        If an offset is not a finite number.

    Examples
    --------
    >>> translation(1, 2, 3) @ [0, 0, 0, 1]
    array([1., 2., 3., 1.])
    """
    m = np.eye(4)
    m[:3, 3] = [check_scalar(a, "a"), check_scalar(b, "b"), check_scalar(c, "c")]
    return m


def scaling(a: float, b: float, c: float) -> np.ndarray:
    """Scaling S(a, b, c) = diag(a, b, c, 1).

    Parameters
    ----------
    a, b, c : float
        The factors along x, y and z.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        The homogeneous scaling matrix.

    Raises
    ------
    ValueError
        If a factor is not a finite number.

    Examples
    --------
    >>> scaling(1, 2, 3) @ [1, 1, 1, 1]
    array([1., 2., 3., 1.])
    """
    return np.diag([check_scalar(a, "a"), check_scalar(b, "b"), check_scalar(c, "c"), 1.0])


def _axis_rotation(theta: float, first: int, second: int) -> np.ndarray:
    """4×4 rotation turning axis ``first`` towards axis ``second`` by ``theta``."""
    theta = check_scalar(theta, "theta")
    c, s = np.cos(theta), np.sin(theta)
    m = np.eye(4)
    m[first, first] = c
    m[first, second] = -s
    m[second, first] = s
    m[second, second] = c
    return m


def rotation_x(theta: float) -> np.ndarray:
    """Rotation by ``theta`` about the x axis (y turns towards z).

    The lecture notes label this matrix R_z; it rotates about x (see
    ERRATA.md).

    Parameters
    ----------
    theta : float
        The angle in radians.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        ``[[1, 0, 0, 0], [0, cos, −sin, 0], [0, sin, cos, 0], [0, 0, 0, 1]]``.

    Raises
    ------
    ValueError
        If ``theta`` is not a finite number.

    Examples
    --------
    >>> (rotation_x(np.pi / 2) @ [0, 1, 0, 1]).round(12)
    array([0., 0., 1., 1.])
    """
    return _axis_rotation(theta, 1, 2)


def rotation_y(theta: float) -> np.ndarray:
    """Rotation by ``theta`` about the y axis (z turns towards x).

    Parameters
    ----------
    theta : float
        The angle in radians.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        ``[[cos, 0, sin, 0], [0, 1, 0, 0], [−sin, 0, cos, 0], [0, 0, 0, 1]]``.

    Raises
    ------
    ValueError
        If ``theta`` is not a finite number.

    Examples
    --------
    >>> (rotation_y(np.pi / 2) @ [0, 0, 1, 1]).round(12)
    array([1., 0., 0., 1.])
    """
    return _axis_rotation(theta, 2, 0)


def rotation_z(theta: float) -> np.ndarray:
    """Rotation by ``theta`` about the z axis (x turns towards y).

    Parameters
    ----------
    theta : float
        The angle in radians.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        ``[[cos, −sin, 0, 0], [sin, cos, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]``.

    Raises
    ------
    ValueError
        If ``theta`` is not a finite number.

    Examples
    --------
    >>> (rotation_z(np.pi / 2) @ [1, 0, 0, 1]).round(12)
    array([0., 1., 0., 1.])
    """
    return _axis_rotation(theta, 0, 1)


def rotation_axis_angle(axis: ArrayLike, theta: float) -> np.ndarray:
    """Rotation by ``theta`` about ``axis`` through the origin (Rodrigues).

    R = cos θ · I + sin θ · [a]× + (1 − cos θ) · a aᵀ for the unit axis a,
    where [a]× is the matrix of the cross product with a.

    Parameters
    ----------
    axis : array_like, shape (3,)
        The axis direction; any non-zero length (it is normalized).
    theta : float
        The angle in radians, counter-clockwise seen from the axis' tip.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        The homogeneous rotation matrix.

    Raises
    ------
    ValueError
        If ``axis`` is zero, not three finite numbers, or ``theta`` is not a
        finite number.

    Examples
    --------
    >>> np.allclose(rotation_axis_angle([0, 0, 2], 0.3), rotation_z(0.3))
    True
    >>> rotation_axis_angle([0, 0, 0], 1.0)
    Traceback (most recent call last):
        ...
    ValueError: axis must be a non-zero vector; got [0. 0. 0.]
    """
    a = normalize(check_vector(axis, "axis", 3), "axis")
    theta = check_scalar(theta, "theta")
    c, s = np.cos(theta), np.sin(theta)
    cross = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    m = np.eye(4)
    m[:3, :3] = c * np.eye(3) + s * cross + (1.0 - c) * np.outer(a, a)
    return m


# --- Composition and application ---------------------------------------------


def compose(*matrices: ArrayLike) -> np.ndarray:
    """The product as written: ``compose(A, B, C) == A @ B @ C``.

    The rightmost matrix acts first, as in the lecture's T(c) · R(θ) · T(−c).

    Parameters
    ----------
    *matrices : array_like, shape (d, d)
        One or more square matrices of one size (2, 3 or 4).

    Returns
    -------
    numpy.ndarray, shape (d, d)
        Their product.

    Raises
    ------
    ValueError
        If no matrix is given, one is not a finite square matrix of size 2, 3
        or 4, or their sizes differ.

    Examples
    --------
    >>> double = np.diag([2.0, 2.0, 1.0])
    >>> compose(translation_2d(1, 0), double) @ [1, 1, 1]
    array([3., 2., 1.])
    >>> compose(double, translation_2d(1, 0)) @ [1, 1, 1]
    array([4., 2., 1.])
    >>> compose()
    Traceback (most recent call last):
        ...
    ValueError: matrices must hold at least one matrix; got none
    """
    if not matrices:
        raise ValueError("matrices must hold at least one matrix; got none")
    checked = [check_matrix(m, f"matrices[{i}]", (2, 3, 4)) for i, m in enumerate(matrices)]
    size = checked[0].shape[0]
    for i, m in enumerate(checked):
        if m.shape[0] != size:
            raise ValueError(
                f"matrices must all have the same size; matrices[0] is {size}x{size} "
                f"but matrices[{i}] is {m.shape[0]}x{m.shape[0]}"
            )
    product = checked[0]
    for m in checked[1:]:
        product = product @ m
    return product


def apply(matrix: ArrayLike, points: ArrayLike) -> np.ndarray:
    """Transform points by a matrix acting on column vectors.

    A d×d matrix is a linear map of d-dimensional points. A (d+1)×(d+1)
    matrix works in homogeneous coordinates: each point becomes (p, 1), is
    multiplied, and is divided by its new w. A 3×3 matrix therefore takes
    either 3D points (linear) or 2D points (homogeneous); the points' shape
    decides.

    Parameters
    ----------
    matrix : array_like, shape (2, 2), (3, 3) or (4, 4)
        The transformation.
    points : array_like, shape (N, d) or (d,)
        Points, one per row (or a single point), with d equal to the matrix
        size (linear) or one less (homogeneous).

    Returns
    -------
    numpy.ndarray, shape (N, d) or (d,)
        The transformed points, the shape of ``points``.

    Raises
    ------
    ValueError
        If the shapes do not fit, a value is not finite, or a point is mapped
        to w = 0 (a point at infinity).

    Examples
    --------
    >>> apply(rotation_2d(np.pi / 2), [[1, 0], [0, 2]]).round(12)
    array([[ 0.,  1.],
           [-2.,  0.]])
    >>> apply(translation(1, 2, 3), [0, 0, 0])
    array([1., 2., 3.])
    >>> apply([[1, 0, 0], [0, 1, 0], [1, 0, 0]], [0, 5])
    Traceback (most recent call last):
        ...
    ValueError: points must have w != 0; point 0 has w = 0.0 (a point at infinity)
    """
    m = check_matrix(matrix, "matrix", (2, 3, 4))
    size = m.shape[0]
    dims = {2: (2,), 3: (3, 2), 4: (3,)}[size]
    pts = check_array(points, "points", [s for d in dims for s in [("N", d), (d,)]])
    single = pts.ndim == 1
    rows = np.atleast_2d(pts)
    d = rows.shape[1]
    if d == size:
        out = rows @ m.T
    else:
        out = rows @ m[:d, :d].T + m[:d, d]
        # An affine matrix keeps w = 1 exactly; skip the division so that
        # translations and rotations stay exact.
        if np.any(m[d, :d] != 0.0) or m[d, d] != 1.0:
            w = rows @ m[d, :d] + m[d, d]
            out = _divide_by_w(out, w, "points")
    return out[0] if single else out


# --- Change of basis ---------------------------------------------------------


def change_of_basis(u: ArrayLike, v: ArrayLike, n: ArrayLike) -> np.ndarray:
    """The matrix whose rows are the new frame's axes u, v, n.

    It maps a vector's coordinates in the old frame to its coordinates in the
    new one: ``M @ p == (u·p, v·p, n·p)``. The rows must be orthonormal, so
    the inverse (back to the old frame) is the transpose. Left-handed frames
    (det −1) are allowed.

    Parameters
    ----------
    u, v, n : array_like, shape (3,)
        The new axes written in the old frame.

    Returns
    -------
    numpy.ndarray, shape (3, 3)
        ``[u, v, n]`` as rows.

    Raises
    ------
    ValueError
        If the axes are not orthonormal: ``M @ M.T`` differs from the identity
        by more than ``1e-9`` in some entry; or an axis is not three finite
        numbers.

    Examples
    --------
    >>> m = change_of_basis([0, 1, 0], [-1, 0, 0], [0, 0, 1])
    >>> m @ [1, 0, 0]
    array([ 0., -1.,  0.])
    >>> change_of_basis([1, 0, 0], [1, 1, 0], [0, 0, 1])
    Traceback (most recent call last):
        ...
    ValueError: u, v, n must be orthonormal (u·v = 1); got u=[1. 0. 0.], v=[1. 1. 0.], n=[0. 0. 1.]
    """
    rows = np.array([check_vector(u, "u", 3), check_vector(v, "v", 3), check_vector(n, "n", 3)])
    gram = rows @ rows.T
    bad = np.abs(gram - np.eye(3)) > MATRIX_TOLERANCE
    if np.any(bad):
        i, j = (int(k) for k in np.argwhere(bad)[0])
        names = "uvn"
        if i == j:
            what = f"|{names[i]}|² = {gram[i, i]:g}"
        else:
            what = f"{names[i]}·{names[j]} = {gram[i, j]:g}"
        raise ValueError(
            f"u, v, n must be orthonormal ({what}); got u={rows[0]}, v={rows[1]}, n={rows[2]}"
        )
    return rows


def normal_matrix(matrix: ArrayLike) -> np.ndarray:
    """The matrix that transforms surface normals: (A⁻¹)ᵀ of the linear part A.

    Tangents transform by A; normals must stay perpendicular to them, which
    (A⁻¹)ᵀ guarantees: (A⁻¹)ᵀn · At = nᵀA⁻¹At = n · t. For a rotation it is A
    itself; under non-uniform scaling it is not. Normalize the results if you
    need unit normals.

    Parameters
    ----------
    matrix : array_like, shape (3, 3) or (4, 4)
        A 3D linear map, or a 4×4 homogeneous matrix whose upper-left 3×3 is
        used (translation does not move normals).

    Returns
    -------
    numpy.ndarray, shape (3, 3)
        The inverse transpose of the upper-left 3×3.

    Raises
    ------
    ValueError
        If the upper-left 3×3 is singular (condition number above 1e12), or
        ``matrix`` has another shape or is not finite.

    Examples
    --------
    >>> normal_matrix(scaling(2, 1, 1))
    array([[0.5, 0. , 0. ],
           [0. , 1. , 0. ],
           [0. , 0. , 1. ]])
    """
    a = check_matrix(matrix, "matrix", (3, 4))[:3, :3]
    return np.linalg.inv(check_invertible(a, "matrix's upper-left 3x3")).T


# --- What a transformation preserves ------------------------------------------


def _affine_parts(matrix: ArrayLike) -> tuple[np.ndarray, np.ndarray, bool]:
    """Split a homogeneous matrix into (linear part, translation, is_affine).

    The matrix is scaled so that its bottom-right entry is 1 when its last
    row is (0, …, 0, k), k ≠ 0: a homogeneous matrix means the same map at
    any non-zero scale, so k·M is affine whenever M is.
    """
    m = check_matrix(matrix, "matrix", (3, 4))
    d = m.shape[0] - 1
    last = m[d]
    if not np.any(last):
        raise ValueError(
            f"matrix must have a non-zero last row (it sends every point to w = 0); got {last}"
        )
    affine = last[d] != 0.0 and np.all(np.abs(last[:d]) <= MATRIX_TOLERANCE * abs(last[d]))
    if affine:
        m = m / last[d]
    return m[:d, :d], m[:d, d], bool(affine)


def transform_kind(matrix: ArrayLike) -> str:
    """The narrowest class of the lecture's table that the matrix belongs to.

    A 3×3 matrix is read as a 2D homogeneous matrix, a 4×4 one as 3D (a
    plain 3×3 linear map of 3D is ambiguous here: embed it in a 4×4). With A
    the linear part and t the translation, after scaling the matrix so its
    bottom-right entry is 1:

    - ``"rigid"``: last row (0, …, 0, 1) and A orthogonal (AᵀA = I, so
      det A = ±1: rotations, reflections, with any translation);
    - ``"linear"``: last row (0, …, 0, 1), t = 0, A not orthogonal;
    - ``"affine"``: last row (0, …, 0, 1), t ≠ 0, A not orthogonal;
    - ``"projective"``: any other last row.

    The order is the table's, rigid first. A translation is rigid but not
    linear; a rigid map is reported as rigid whether or not it translates.
    Entries are compared with an absolute tolerance of 1e-9.

    Parameters
    ----------
    matrix : array_like, shape (3, 3) or (4, 4)
        A homogeneous matrix.

    Returns
    -------
    str
        One of ``"rigid"``, ``"linear"``, ``"affine"``, ``"projective"``.

    Raises
    ------
    ValueError
        If ``matrix`` has another shape, is not finite, or its last row is
        zero.

    Examples
    --------
    >>> transform_kind(rotation_about_2d(0.3, [1, 2]))
    'rigid'
    >>> transform_kind(scaling(2, 2, 2))
    'linear'
    >>> transform_kind(compose(translation(1, 0, 0), scaling(1, 2, 1)))
    'affine'
    """
    a, t, affine = _affine_parts(matrix)
    if not affine:
        return "projective"
    if np.allclose(a.T @ a, np.eye(len(a)), rtol=0.0, atol=MATRIX_TOLERANCE):
        return "rigid"
    if np.all(np.abs(t) <= MATRIX_TOLERANCE):
        return "linear"
    return "affine"


def preserves(matrix: ArrayLike) -> dict[str, bool]:
    """Which of the lecture's table rows the matrix preserves.

    - ``"lengths"``: rigid maps only (A orthogonal).
    - ``"angles"``: similarities, A = s·Q with Q orthogonal and s ≠ 0 (rigid
      maps and uniform scalings, with any translation). The lecture's table
      ticks angles for rigid maps only; a uniform scaling keeps them too.
    - ``"ratios of distances"`` (of points on one line) and ``"parallel
      lines"``: affine maps, rigid and linear ones included.
    - ``"straight lines"``: every homogeneous matrix (a projective map sends
      lines to lines).

    A singular matrix (a projection onto a plane) sends some lines to
    points; the answers are about the lines that it does not collapse.

    Parameters
    ----------
    matrix : array_like, shape (3, 3) or (4, 4)
        A homogeneous matrix, read as in :func:`transform_kind`.

    Returns
    -------
    dict of str to bool
        Keys ``"lengths"``, ``"angles"``, ``"ratios of distances"``,
        ``"parallel lines"``, ``"straight lines"``, in that order.

    Raises
    ------
    ValueError
        As :func:`transform_kind`.

    Examples
    --------
    >>> preserves(scaling(2, 2, 2))
    {'lengths': False, 'angles': True, 'ratios of distances': True,
     'parallel lines': True, 'straight lines': True}
    """
    kind = transform_kind(matrix)
    a, _, affine = _affine_parts(matrix)
    gram = a.T @ a
    scale = np.trace(gram) / len(a)
    similar = bool(
        affine
        and scale > MATRIX_TOLERANCE
        and np.allclose(gram, scale * np.eye(len(a)), rtol=0.0, atol=MATRIX_TOLERANCE * scale)
    )
    return {
        "lengths": kind == "rigid",
        "angles": similar,
        "ratios of distances": affine,
        "parallel lines": affine,
        "straight lines": True,
    }
