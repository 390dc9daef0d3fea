"""Camera transformations, the perspective camera, and projections.

The lecture's order: the camera (view) matrix, which is a change of basis
followed by a translation; OpenGL's perspective and orthographic matrices,
which map the viewing volume to normalized device coordinates (NDC); the two
projections onto a plane (parallel and perspective); and last the step from
pixel coordinates to NDC that picking starts with.

Conventions: right-handed world and camera space, the camera looks down −z;
NDC is the cube [−1, 1]³ with the near plane at z = −1; window coordinates
have their origin at the top-left with y down. All matrices act on column
vectors; :func:`graphics.transforms.apply` applies them to rows of points.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from graphics._checks import (
    check_array,
    check_int,
    check_nonzero,
    check_scalar,
    check_vector,
    is_parallel,
)

__all__ = [
    "look_at",
    "perspective",
    "orthographic",
    "parallel_projection",
    "perspective_projection",
    "pixel_to_ndc",
    "ndc_to_pixel",
]


# --- The camera (view) transformation ----------------------------------------


def look_at(eye: ArrayLike, center: ArrayLike, up: ArrayLike) -> np.ndarray:
    """The view matrix of a camera at ``eye`` looking at ``center`` (gluLookAt).

    The camera frame, as gluLookAt builds it (the lecture's formulas,
    corrected in ERRATA.md):

    - z = (eye − center) / ‖eye − center‖, pointing backwards (the camera
      looks down −z);
    - x = up × z, normalized;
    - y = z × x.

    The matrix is the change of basis with rows x, y, z times the
    translation T(−eye), so the eye goes to the origin.

    Parameters
    ----------
    eye : array_like, shape (3,)
        The camera position.
    center : array_like, shape (3,)
        A point the camera looks at.
    up : array_like, shape (3,)
        Roughly where "up" is; only its component perpendicular to the gaze
        matters.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        The view matrix, world to camera coordinates.

    Raises
    ------
    ValueError
        If ``center`` equals ``eye``, ``up`` is zero or parallel to the gaze
        (the sine of the angle below 1e-9), or an argument is not three
        finite numbers.

    Examples
    --------
    >>> look_at([0, 0, 5], [0, 0, 0], [0, 1, 0])
    array([[ 1.,  0.,  0.,  0.],
           [ 0.,  1.,  0.,  0.],
           [ 0.,  0.,  1., -5.],
           [ 0.,  0.,  0.,  1.]])
    >>> look_at([0, 0, 5], [0, 0, 0], [0, 0, 1])
    Traceback (most recent call last):
        ...
    ValueError: up must not be parallel to the gaze direction center - eye;
    got up=[0. 0. 1.], center - eye=[ 0.  0. -5.]
    """
    e = check_vector(eye, "eye", 3)
    c = check_vector(center, "center", 3)
    u = check_nonzero(check_vector(up, "up", 3), "up")
    backwards = e - c
    if not np.any(backwards):
        raise ValueError(f"center must differ from eye; got eye = center = {e}")
    z = backwards / np.linalg.norm(backwards)
    x = np.cross(u, z)
    if is_parallel(np.linalg.norm(x), np.linalg.norm(u), 1.0):
        raise ValueError(
            f"up must not be parallel to the gaze direction center - eye; "
            f"got up={u}, center - eye={c - e}"
        )
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    view = np.eye(4)
    view[:3, :3] = [x, y, z]
    view[:3, 3] = -(view[:3, :3] @ e) + 0.0  # + 0.0 turns -0.0 into 0.0
    return view


# --- Viewing volume to normalized device coordinates --------------------------


def perspective(fovy: float, aspect: float, near: float, far: float) -> np.ndarray:
    """The perspective projection matrix of gluPerspective (fovy in radians).

    With f = cot(fovy / 2)::

        [[f / aspect, 0,  0,                            0                           ],
         [0,          f,  0,                            0                           ],
         [0,          0,  (far + near) / (near − far),  2 · far · near / (near − far)],
         [0,          0,  −1,                           0                           ]]

    It maps the frustum between the planes z = −near and z = −far (camera
    space) to the NDC cube, the near plane to z = −1 and the far plane to +1.

    Parameters
    ----------
    fovy : float
        The vertical field of view in radians, in (0, π).
    aspect : float
        Width over height, > 0.
    near, far : float
        Distances to the near and far planes, > 0 and different.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        The projection matrix.

    Raises
    ------
    ValueError
        If an argument is outside its range or ``near == far``.

    Examples
    --------
    >>> perspective(np.pi / 2, 2.0, 1.0, 3.0).round(12)
    array([[ 0.5,  0. ,  0. ,  0. ],
           [ 0. ,  1. ,  0. ,  0. ],
           [ 0. ,  0. , -2. , -3. ],
           [ 0. ,  0. , -1. ,  0. ]])
    """
    fovy = check_scalar(fovy, "fovy", low=0.0, high=np.pi, low_open=True, high_open=True)
    aspect = check_scalar(aspect, "aspect", low=0.0, low_open=True)
    near = check_scalar(near, "near", low=0.0, low_open=True)
    far = check_scalar(far, "far", low=0.0, low_open=True)
    if near == far:
        raise ValueError(f"far must differ from near; got near = far = {near}")
    f = 1.0 / np.tan(fovy / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def orthographic(
    left: float, right: float, bottom: float, top: float, near: float, far: float
) -> np.ndarray:
    """The orthographic projection matrix of glOrtho.

    It maps the box [left, right] × [bottom, top] × [−near, −far] (camera
    space; near and far are distances along −z, and may be negative) to the
    NDC cube, z = −near to −1 and z = −far to +1.

    Parameters
    ----------
    left, right : float
        The x extent; must differ.
    bottom, top : float
        The y extent; must differ.
    near, far : float
        The z extent as distances in front of the camera; must differ.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        The (affine) projection matrix.

    Raises
    ------
    ValueError
        If a pair of bounds is equal or a bound is not a finite number.

    Examples
    --------
    >>> orthographic(-2, 2, -1, 1, 0, 10)
    array([[ 0.5,  0. ,  0. ,  0. ],
           [ 0. ,  1. ,  0. ,  0. ],
           [ 0. ,  0. , -0.2, -1. ],
           [ 0. ,  0. ,  0. ,  1. ]])
    """
    bounds = {}
    for name, value in [
        ("left", left),
        ("right", right),
        ("bottom", bottom),
        ("top", top),
        ("near", near),
        ("far", far),
    ]:
        bounds[name] = check_scalar(value, name)
    m = np.eye(4)
    for axis, (low, high) in enumerate([("left", "right"), ("bottom", "top"), ("near", "far")]):
        lo, hi = bounds[low], bounds[high]
        if lo == hi:
            raise ValueError(f"{high} must differ from {low}; got {low} = {high} = {lo}")
        m[axis, axis] = 2.0 / (hi - lo)
        m[axis, 3] = -(hi + lo) / (hi - lo) + 0.0  # no -0.0
    # near and far are distances along -z, so z itself is flipped.
    m[2, 2] = -m[2, 2]
    return m


# --- Projections onto a plane -------------------------------------------------


def parallel_projection(v: ArrayLike, q: ArrayLike, n: ArrayLike) -> np.ndarray:
    """Projection along direction ``v`` onto the plane through ``q`` with normal ``n``.

    The lecture's matrix::

        [[(v·n) I − v nᵀ,  (q·n) v],
         [0  0  0,          v·n    ]]

    A point p goes to p + t v with t = (q − p)·n / (v·n): it moves along v
    until it meets the plane. The bottom-right entry is v·n, not 1, so
    :func:`graphics.transforms.apply` divides by it.

    Parameters
    ----------
    v : array_like, shape (3,)
        The direction of projection; not parallel to the plane.
    q : array_like, shape (3,)
        A point of the plane.
    n : array_like, shape (3,)
        The plane's normal; any non-zero length.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        The homogeneous projection matrix.

    Raises
    ------
    ValueError
        If ``n`` or ``v`` is zero, ``v`` is parallel to the plane (v·n = 0:
        ``|v·n|`` at most 1e-9 · ‖v‖ ‖n‖), or an argument is not three finite
        numbers.

    Examples
    --------
    >>> from graphics.transforms import apply
    >>> m = parallel_projection([1, 0, -1], [0, 0, 0], [0, 0, 1])
    >>> apply(m, [0, 0, 2])
    array([2., 0., 0.])
    """
    v_ = check_nonzero(check_vector(v, "v", 3), "v")
    q_ = check_vector(q, "q", 3)
    n_ = check_nonzero(check_vector(n, "n", 3), "n")
    vn = float(v_ @ n_)
    if is_parallel(abs(vn), np.linalg.norm(v_), np.linalg.norm(n_)):
        raise ValueError(
            f"v must not be parallel to the plane (v·n = 0); got v={v_}, n={n_}, v·n = {vn:g}"
        )
    m = np.zeros((4, 4))
    m[:3, :3] = vn * np.eye(3) - np.outer(v_, n_)
    m[:3, 3] = (q_ @ n_) * v_
    m[3, 3] = vn
    return m


def perspective_projection(q: ArrayLike, n: ArrayLike) -> np.ndarray:
    """Projection from the origin (the eye) onto the plane through ``q`` with normal ``n``.

    The lecture's matrix::

        [[(q·n) I,  0],
         [nᵀ,       0]]

    A point p goes to (q·n) p / (n·p): along the line from the origin through
    p, to where it meets the plane. Points with n·p = 0 (on the parallel
    plane through the eye) go to infinity.

    Parameters
    ----------
    q : array_like, shape (3,)
        A point of the plane.
    n : array_like, shape (3,)
        The plane's normal; any non-zero length.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        The homogeneous projection matrix.

    Raises
    ------
    ValueError
        If ``n`` is zero, the plane passes through the origin (q·n = 0:
        ``|q·n|`` at most 1e-9 · ‖q‖ ‖n‖), or an argument is not three finite
        numbers.

    Examples
    --------
    >>> from graphics.transforms import apply
    >>> m = perspective_projection([0, 0, -1], [0, 0, 1])
    >>> apply(m, [2, 4, -2])
    array([ 1.,  2., -1.])
    """
    q_ = check_vector(q, "q", 3)
    n_ = check_nonzero(check_vector(n, "n", 3), "n")
    qn = float(q_ @ n_)
    if is_parallel(abs(qn), np.linalg.norm(q_), np.linalg.norm(n_)):
        raise ValueError(
            f"q must not lie on a plane through the origin (q·n = 0); got q={q_}, n={n_}"
        )
    m = np.zeros((4, 4))
    m[:3, :3] = qn * np.eye(3)
    m[3, :3] = n_
    return m


# --- Window (pixel) coordinates and NDC ---------------------------------------


def _broadcast_pair(
    a: ArrayLike, b: ArrayLike, names: tuple[str, str]
) -> tuple[np.ndarray, np.ndarray]:
    x = check_array(a, names[0])
    y = check_array(b, names[1])
    try:
        return np.broadcast_arrays(x, y)
    except ValueError:
        raise ValueError(
            f"{names[0]} and {names[1]} must broadcast to one shape; got {x.shape} and {y.shape}"
        ) from None


def _scalars_or_arrays(x: np.ndarray, y: np.ndarray) -> tuple[Any, Any]:
    if x.ndim == 0:
        return np.float64(x), np.float64(y)
    return x, y


def pixel_to_ndc(px: ArrayLike, py: ArrayLike, width: int, height: int) -> tuple[Any, Any]:
    """Normalized device coordinates of a window position (the first step of picking).

    x = 2 · px / width − 1 and y = 1 − 2 · py / height: the window's
    left edge goes to x = −1, its top edge (y down in the window) to y = +1.

    Parameters
    ----------
    px, py : float or array_like
        The window position; arrays broadcast against each other.
    width, height : int
        The window size in pixels, ≥ 1.

    Returns
    -------
    x, y : numpy.float64 or numpy.ndarray
        A tuple of two floats (``numpy.float64``) for scalar ``px`` and
        ``py``; of two float64 arrays of the broadcast shape otherwise.

    Raises
    ------
    ValueError
        If ``px`` or ``py`` is not finite or they do not broadcast, or the
        size is not a positive integer.

    Examples
    --------
    >>> x, y = pixel_to_ndc(500, 250, 1000, 1000)
    >>> float(x), float(y)
    (0.0, 0.5)
    >>> pixel_to_ndc([0, 1000], [1000, 0], 1000, 1000)
    (array([-1.,  1.]), array([-1.,  1.]))
    """
    x, y = _broadcast_pair(px, py, ("px", "py"))
    w = check_int(width, "width", low=1)
    h = check_int(height, "height", low=1)
    return _scalars_or_arrays(2.0 * x / w - 1.0, 1.0 - 2.0 * y / h)


def ndc_to_pixel(x: ArrayLike, y: ArrayLike, width: int, height: int) -> tuple[Any, Any]:
    """The window position of NDC (x, y); the inverse of :func:`pixel_to_ndc`.

    px = (x + 1) · width / 2 and py = (1 − y) · height / 2. The result is
    not rounded (so that the two functions invert each other); round it to
    get a pixel index.

    Parameters
    ----------
    x, y : float or array_like
        NDC coordinates; arrays broadcast against each other.
    width, height : int
        The window size in pixels, ≥ 1.

    Returns
    -------
    px, py : numpy.float64 or numpy.ndarray
        A tuple of two floats for scalar ``x`` and ``y``; of two float64
        arrays of the broadcast shape otherwise.

    Raises
    ------
    ValueError
        If ``x`` or ``y`` is not finite or they do not broadcast, or the size
        is not a positive integer.

    Examples
    --------
    >>> px, py = ndc_to_pixel(0.0, 0.5, 1000, 1000)
    >>> float(px), float(py)
    (500.0, 250.0)
    """
    x_, y_ = _broadcast_pair(x, y, ("x", "y"))
    w = check_int(width, "width", low=1)
    h = check_int(height, "height", low=1)
    return _scalars_or_arrays((x_ + 1.0) * w / 2.0, (1.0 - y_) * h / 2.0)
