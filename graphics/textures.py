"""Texture mapping and the other mappings: bump, displacement, environment, light maps.

The lecture's order: texture coordinates from an intermediate surface
(cylinder, sphere), interpolating them under perspective (the 1/w
correction), sampling a texture (nearest, bilinear), the aliasing
problem and its fix (mipmaps, trilinear sampling), then the mappings that
alter something other than the colour: bump maps (normals), displacement maps
(geometry), environment maps (reflections), billboards and light maps.

Texture coordinates, once for the whole module
----------------------------------------------
``(u, v)`` is in [0, 1]², with ``(0, 0)`` at the texture's **bottom-left**
and ``(1, 1)`` at its top-right, as in OpenGL. A texture is an image like any
other in the course: an array indexed ``[y, x]`` of shape ``(H, W)`` or
``(H, W, C)`` with row 0 at the **top**. So ``u`` runs along the columns and
``v`` up the rows:

    x = u * W,    y = (1 - v) * H      (continuous texel coordinates)

and texel ``[row, col]`` covers the square ``col <= x < col + 1``,
``row <= y < row + 1``; its centre is at
``u = (col + 0.5) / W``, ``v = 1 - (row + 0.5) / H``.

Outside [0, 1] the ``wrap`` mode decides: ``"repeat"`` tiles the texture
(``GL_REPEAT``), ``"clamp"`` holds the edge texels (``GL_CLAMP_TO_EDGE``).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from graphics._checks import (
    check_array,
    check_choice,
    check_nonzero,
    check_points,
    check_range,
    check_scalar,
    check_vector,
    is_parallel,
    normalize,
)

__all__ = [
    "WRAPS",
    "cylindrical_uv",
    "spherical_uv",
    "perspective_weights",
    "sample_nearest",
    "sample_bilinear",
    "mipmaps",
    "mip_level",
    "sample_trilinear",
    "bump_normals",
    "displace",
    "sphere_map_uv",
    "billboard",
    "apply_light_map",
]

WRAPS = ("repeat", "clamp")

# --------------------------------------------------------------------------
# Texture coordinates from an intermediate surface
# --------------------------------------------------------------------------


def cylindrical_uv(points: ArrayLike, height: float) -> np.ndarray:
    """Texture coordinates by mapping onto a cylinder about the z axis.

    The cylinder's axis is the z axis and it stands on the plane z = 0. A
    point with cylindrical coordinates ``(r, theta, h)`` (``theta`` measured
    counter-clockwise from +x seen from +z, ``h = z``) gets the lecture's
    ``(u, v) = (theta / 2 pi, h / height)``, with ``theta`` in [0, 2 pi). Points
    on the axis get ``theta = 0``. Heights outside [0, ``height``] give ``v``
    outside [0, 1], left for the sampler's wrap mode.

    Parameters
    ----------
    points : array_like, shape (N, 3)
        Points on (or around) the object.
    height : float
        The cylinder's height ``h_max``, > 0.

    Returns
    -------
    numpy.ndarray, shape (N, 2)
        ``(u, v)`` per point.

    Raises
    ------
    ValueError
        If ``points`` is not (N, 3) or ``height`` is not positive.

    Examples
    --------
    >>> cylindrical_uv([[1, 0, 0], [0, 1, 1], [0, -2, 2]], height=2)
    array([[0.  , 0.  ],
           [0.25, 0.5 ],
           [0.75, 1.  ]])
    """
    p = check_points(points, "points", 3)
    h_max = check_scalar(height, "height", low=0, low_open=True)
    theta = np.arctan2(p[:, 1], p[:, 0]) % (2 * np.pi)
    # The modulo can round a tiny negative angle up to exactly 2 pi.
    u = np.where(theta >= 2 * np.pi, 0.0, theta) / (2 * np.pi)
    return np.stack([u, p[:, 2] / h_max], axis=1)


def spherical_uv(points: ArrayLike) -> np.ndarray:
    """Texture coordinates by mapping onto a sphere about the origin (longitude, latitude).

    With z as the polar axis, like :func:`cylindrical_uv`: ``u`` is the
    longitude ``atan2(y, x) / 2 pi`` in [0, 1) and ``v`` the latitude scaled
    from 0 at the south pole (-z) to 1 at the north pole (+z), so
    ``v = 1 - arccos(z / r) / pi``; the equator is ``v = 0.5``. Only the
    direction from the origin matters. The poles get ``u = 0``.

    Parameters
    ----------
    points : array_like, shape (N, 3)
        Points, none at the origin.

    Returns
    -------
    numpy.ndarray, shape (N, 2)
        ``(u, v)`` per point.

    Raises
    ------
    ValueError
        If a point is at the origin, which has no direction.

    Examples
    --------
    >>> spherical_uv([[1, 0, 0], [0, 2, 0], [0, 0, 3], [0, 0, -1]])
    array([[0.  , 0.5 ],
           [0.25, 0.5 ],
           [0.  , 1.  ],
           [0.  , 0.  ]])
    """
    p = check_points(points, "points", 3)
    d = normalize(p, "points")
    theta = np.arctan2(d[:, 1], d[:, 0]) % (2 * np.pi)
    u = np.where(theta >= 2 * np.pi, 0.0, theta) / (2 * np.pi)
    v = 1.0 - np.arccos(np.clip(d[:, 2], -1.0, 1.0)) / np.pi
    return np.stack([u, v], axis=1)


# --------------------------------------------------------------------------
# Interpolating texture coordinates under perspective
# --------------------------------------------------------------------------


def perspective_weights(bary: ArrayLike, w: ArrayLike) -> np.ndarray:
    """The barycentric weights on the triangle of a pixel's weights on the screen (1/w correction).

    A rasterizer finds each pixel's weights ``bary`` on the **screen**.
    Under a perspective projection they are not the weights of the point the
    pixel shows on the 3D triangle: the divide by ``w`` squeezes the far part
    of the triangle, so equal steps on the screen are unequal steps on the
    triangle. What stays affine on the screen is ``attribute / w`` and
    ``1 / w``; interpolating both and dividing gives the triangle's weights

        weights_i = (bary_i / w_i) / sum_j (bary_j / w_j),

    with ``w_i`` the clip-space ``w`` of corner ``i`` (its distance in front
    of the eye, ``-z`` in eye space, for :func:`graphics.camera.perspective`).
    Feed these, not ``bary``, to :func:`graphics.shading.interpolate` for
    texture coordinates, colours and normals. With all ``w`` equal (an
    orthographic camera) they are ``bary`` itself. Window depth is the one
    value that is affine on the screen and takes ``bary`` as it is.

    Parameters
    ----------
    bary : array_like, shape (3,) or (N, 3)
        Screen-space barycentric weights of one point or of N points.
    w : array_like, shape (3,) or (N, 3)
        Clip-space ``w`` of the triangle's three corners (one triangle for
        all points, or one per point); each must be positive (in front of
        the eye, after clipping at the near plane).

    Returns
    -------
    numpy.ndarray, shape of ``bary``
        The perspective-correct weights; they sum to 1 wherever ``bary``
        does.

    Raises
    ------
    ValueError
        If a shape is wrong, a ``w`` is not positive, or a point's
        interpolated ``1 / w`` is not positive (its weights put it at or
        behind the eye).

    Examples
    --------
    Halfway along the screen between a near corner (w = 1) and a far one
    (w = 3) lies the point a quarter of the way along the edge in 3D:

    >>> perspective_weights([0.5, 0.5, 0.0], [1.0, 3.0, 2.0])
    array([0.75, 0.25, 0.  ])
    >>> perspective_weights([0.2, 0.3, 0.5], [2.0, 2.0, 2.0])
    array([0.2, 0.3, 0.5])
    """
    b = check_array(bary, "bary", [(3,), ("N", 3)])
    corners = check_array(w, "w", [(3,), b.shape] if b.ndim == 2 else (3,))
    if np.any(corners <= 0):
        raise ValueError(
            "w must be positive (the corners' clip-space w, in front of the eye); "
            f"got {corners.tolist() if corners.size <= 6 else 'a value <= 0'}"
        )
    scaled = b / corners
    inverse_w = scaled.sum(axis=-1, keepdims=True)
    if np.any(inverse_w <= 0):
        raise ValueError(
            "bary must put each point in front of the eye (its interpolated 1/w > 0); "
            "got weights whose 1/w is <= 0"
        )
    return scaled / inverse_w


# --------------------------------------------------------------------------
# Sampling
# --------------------------------------------------------------------------


def _check_texture(texture: ArrayLike, name: str = "texture") -> np.ndarray:
    t = check_array(texture, name, [("H", "W"), ("H", "W", "C")])
    if t.shape[0] == 0 or t.shape[1] == 0:
        raise ValueError(f"{name} must have at least one texel; got shape {t.shape}")
    return t


def _reduce_uv(uv: np.ndarray, wrap: str) -> np.ndarray:
    """Bring coordinates into [0, 1] first, so huge ones cannot overflow the texel index."""
    if wrap == "repeat":
        return np.mod(uv, 1.0)
    return np.clip(uv, 0.0, 1.0)


def _wrap_index(index: np.ndarray, size: int, wrap: str) -> np.ndarray:
    if wrap == "repeat":
        return np.mod(index, size)
    return np.clip(index, 0, size - 1)


def sample_nearest(texture: ArrayLike, uv: ArrayLike, wrap: str = "repeat") -> np.ndarray:
    """The texel under each texture coordinate (nearest-neighbour sampling, ``GL_NEAREST``).

    ``(u, v)`` falls in texel ``[floor((1 - v) H), floor(u W)]``, wrapped.
    A coordinate exactly on the border between two texels takes the one
    with the larger ``u`` and the smaller ``v`` (to the right, below).

    Parameters
    ----------
    texture : array_like, shape (H, W) or (H, W, C)
        The texture image, row 0 at the top.
    uv : array_like, shape (..., 2)
        Texture coordinates, ``(0, 0)`` the bottom-left corner.
    wrap : {"repeat", "clamp"}, optional
        What happens outside [0, 1].

    Returns
    -------
    numpy.ndarray, shape (...,) or (..., C)
        One texel per coordinate.

    Raises
    ------
    ValueError
        For a bad texture, ``uv`` or ``wrap``.

    Examples
    --------
    A 2 x 2 texture: row 0 (the top) holds 1 and 2, row 1 holds 3 and 4.

    >>> texture = [[1, 2], [3, 4]]
    >>> sample_nearest(texture, [[0.25, 0.25], [0.75, 0.75], [1.25, 0.75]])
    array([3., 2., 1.])
    >>> sample_nearest(texture, [[1.25, 0.75]], wrap="clamp")
    array([2.])
    """
    t = _check_texture(texture)
    c = check_array(uv, "uv", (..., 2))
    check_choice(wrap, "wrap", WRAPS)
    h, w = t.shape[:2]
    c = _reduce_uv(c, wrap)
    col = _wrap_index(np.floor(c[..., 0] * w).astype(np.int64), w, wrap)
    row = _wrap_index(np.floor((1.0 - c[..., 1]) * h).astype(np.int64), h, wrap)
    return t[row, col]


def _bilinear(t: np.ndarray, c: np.ndarray, wrap: str) -> np.ndarray:
    """Bilinear sampling of an already checked texture at checked coordinates."""
    h, w = t.shape[:2]
    c = _reduce_uv(c, wrap)
    # Texel centres sit at half-integers of x = u W, so shift them onto integers.
    x = c[..., 0] * w - 0.5
    y = (1.0 - c[..., 1]) * h - 0.5
    x0 = np.floor(x)
    y0 = np.floor(y)
    fx = x - x0
    fy = y - y0
    x0 = x0.astype(np.int64)
    y0 = y0.astype(np.int64)
    c0 = _wrap_index(x0, w, wrap)
    c1 = _wrap_index(x0 + 1, w, wrap)
    r0 = _wrap_index(y0, h, wrap)
    r1 = _wrap_index(y0 + 1, h, wrap)
    if t.ndim == 3:
        fx = fx[..., None]
        fy = fy[..., None]
    top = t[r0, c0] * (1 - fx) + t[r0, c1] * fx
    bottom = t[r1, c0] * (1 - fx) + t[r1, c1] * fx
    return top * (1 - fy) + bottom * fy


def sample_bilinear(texture: ArrayLike, uv: ArrayLike, wrap: str = "repeat") -> np.ndarray:
    """Blend of the four texels around each texture coordinate (``GL_LINEAR``).

    At a texel centre the result is that texel; between centres it is the
    bilinear blend of the four nearest, weighted by the distances to their
    centres. Near the border ``"clamp"`` blends the edge texel with itself,
    ``"repeat"`` with the texel on the opposite side.

    Parameters
    ----------
    texture : array_like, shape (H, W) or (H, W, C)
        The texture image, row 0 at the top.
    uv : array_like, shape (..., 2)
        Texture coordinates, ``(0, 0)`` the bottom-left corner.
    wrap : {"repeat", "clamp"}, optional
        What happens outside [0, 1] and in the outer half-texel.

    Returns
    -------
    numpy.ndarray, shape (...,) or (..., C)
        One sample per coordinate.

    Raises
    ------
    ValueError
        For a bad texture, ``uv`` or ``wrap``.

    Examples
    --------
    >>> texture = [[0, 1], [2, 3]]
    >>> sample_bilinear(texture, [[0.25, 0.75], [0.5, 0.75], [0.5, 0.5]])
    array([0. , 0.5, 1.5])
    >>> sample_bilinear(texture, [[0.0, 0.75]]), sample_bilinear(texture, [[0.0, 0.75]], "clamp")
    (array([0.5]), array([0.]))
    """
    t = _check_texture(texture)
    c = check_array(uv, "uv", (..., 2))
    check_choice(wrap, "wrap", WRAPS)
    return _bilinear(t, c, wrap)


# --------------------------------------------------------------------------
# Mipmapping
# --------------------------------------------------------------------------


def _is_power_of_two(n: int) -> bool:
    return n > 0 and n & (n - 1) == 0


def mipmaps(texture: ArrayLike) -> list[np.ndarray]:
    """The mipmap pyramid: the texture, then each level half the size, down to 1 x 1.

    Each level averages 2 x 2 blocks of the one before (a box filter), so
    1024 x 1024 -> 512 x 512 -> 256 x 256 -> ... -> 1 x 1, and the last level
    is the mean of the texture. Both sides must be powers of two but need
    not be equal: once one side reaches 1 the other keeps halving, averaging
    pairs (as OpenGL does), e.g. 4 x 2 -> 2 x 1 -> 1 x 1.

    Parameters
    ----------
    texture : array_like, shape (H, W) or (H, W, C)
        The full-resolution texture; H and W powers of two.

    Returns
    -------
    list of numpy.ndarray
        ``1 + log2(max(H, W))`` levels, level 0 the texture itself (a copy).

    Raises
    ------
    ValueError
        If a side is not a power of two.

    Examples
    --------
    >>> levels = mipmaps([[0, 2, 4, 6], [2, 4, 6, 8], [1, 1, 1, 1], [3, 3, 3, 3]])
    >>> [level.shape for level in levels]
    [(4, 4), (2, 2), (1, 1)]
    >>> levels[1]
    array([[2., 6.],
           [2., 2.]])
    >>> levels[2]
    array([[3.]])
    """
    t = _check_texture(texture)
    h, w = t.shape[:2]
    if not (_is_power_of_two(h) and _is_power_of_two(w)):
        raise ValueError(f"texture must have power-of-two sides for mipmapping; got {h} x {w}")
    levels = [t.copy()]
    while levels[-1].shape[0] > 1 or levels[-1].shape[1] > 1:
        level = levels[-1]
        if level.shape[0] > 1:
            level = 0.5 * (level[0::2] + level[1::2])
        if level.shape[1] > 1:
            level = 0.5 * (level[:, 0::2] + level[:, 1::2])
        levels.append(level)
    return levels


def mip_level(duv_dx: ArrayLike, duv_dy: ArrayLike, size: ArrayLike) -> np.ndarray | np.float64:
    """The mipmap level ``lambda`` for a pixel's footprint in the texture.

    One pixel step along x moves the texture coordinates by ``duv_dx``, a
    step along y by ``duv_dy``. In texels of level 0 these are
    ``duv_dx * (W, H)`` and ``duv_dy * (W, H)``; with ``rho`` the longer of
    the two, ``lambda = log2(rho)``, and at least 0 (magnification uses
    level 0), as the OpenGL specification's scale factor.

    Parameters
    ----------
    duv_dx, duv_dy : array_like, shape (2,) or (N, 2)
        Derivatives of ``(u, v)`` with respect to window x and y.
    size : int or array_like, shape (2,)
        Level 0's size: one number for a square texture, else ``(W, H)``.

    Returns
    -------
    numpy.float64 or numpy.ndarray, shape (N,)
        ``lambda`` >= 0, one per derivative pair.

    Raises
    ------
    ValueError
        For bad shapes or a size that is not positive.

    Examples
    --------
    A 256-texel texture squeezed onto 64 pixels: 4 texels a pixel, level 2.

    >>> print(mip_level([1/64, 0], [0, 1/64], 256))
    2.0
    >>> mip_level([[1/1024, 0], [0, 1/32]], [[0, 1/1024], [1/32, 1/32]], 256)
    array([0.        , 3.5])
    """
    dx = check_array(duv_dx, "duv_dx", [(2,), ("N", 2)])
    dy = check_array(duv_dy, "duv_dy", [(2,), ("N", 2)])
    if dx.shape != dy.shape:
        raise ValueError(f"duv_dy must have the shape of duv_dx, {dx.shape}; got {dy.shape}")
    scale = check_array(size, "size", [(), (2,)])
    if np.any(scale <= 0):
        raise ValueError(f"size must be positive; got {scale}")
    rho = np.maximum(np.linalg.norm(dx * scale, axis=-1), np.linalg.norm(dy * scale, axis=-1))
    # rho <= 1 is magnification: level 0, and no log2(0) warning for rho = 0.
    lam = np.log2(np.maximum(rho, 1.0))
    return np.float64(lam) if lam.ndim == 0 else lam


def _check_levels(levels: ArrayLike) -> list[np.ndarray]:
    if isinstance(levels, np.ndarray) or not hasattr(levels, "__len__") or len(levels) == 0:
        raise ValueError(
            "levels must be a non-empty list of textures (from mipmaps); "
            f"got {type(levels).__name__}"
        )
    checked = [_check_texture(level, f"levels[{k}]") for k, level in enumerate(levels)]
    for k in range(1, len(checked)):
        before, now = checked[k - 1].shape, checked[k].shape
        expected = (max(1, before[0] // 2), max(1, before[1] // 2), *before[2:])
        if now != expected:
            raise ValueError(
                f"levels[{k}] must have shape {expected}, half of levels[{k - 1}]; got {now}"
            )
    return checked


def sample_trilinear(
    levels: ArrayLike, uv: ArrayLike, lam: ArrayLike, *, wrap: str = "repeat"
) -> np.ndarray:
    """Mipmapped sampling: bilinear in the two nearest levels, blended linearly.

    This is OpenGL's ``GL_LINEAR_MIPMAP_LINEAR``.
    With ``lam`` clamped to [0, L - 1] for L levels, the sample is
    ``(1 - f) * bilinear(level k) + f * bilinear(level k + 1)`` with
    ``k = floor(lam)``, ``f = lam - k``. An integer ``lam`` is plain bilinear
    sampling of that level.

    Parameters
    ----------
    levels : list of array_like
        A mipmap pyramid as :func:`mipmaps` makes it (each level half the
        one before; it may stop before 1 x 1).
    uv : array_like, shape (..., 2)
        Texture coordinates, ``(0, 0)`` the bottom-left corner.
    lam : float or array_like, shape (...,)
        The level of detail, e.g. from :func:`mip_level`; one for all
        coordinates or one per coordinate.
    wrap : {"repeat", "clamp"}, optional
        As :func:`sample_bilinear`, in every level.

    Returns
    -------
    numpy.ndarray, shape (...,) or (..., C)
        One sample per coordinate.

    Raises
    ------
    ValueError
        For bad levels, ``uv``, ``lam`` (a shape ``uv``'s leading shape does
        not broadcast to) or ``wrap``.

    Examples
    --------
    >>> levels = mipmaps([[0, 2], [4, 6]])
    >>> uv = [[0.25, 0.75]]
    >>> sample_trilinear(levels, uv, 0), sample_trilinear(levels, uv, 1)
    (array([0.]), array([3.]))
    >>> sample_trilinear(levels, uv, 0.25), sample_trilinear(levels, uv, 7)
    (array([0.75]), array([3.]))
    >>> sample_trilinear(levels, np.zeros((0, 2)), 0.5)
    array([], dtype=float64)
    """
    checked = _check_levels(levels)
    c = check_array(uv, "uv", (..., 2))
    check_choice(wrap, "wrap", WRAPS)
    lam_arr = check_array(lam, "lam")
    try:
        lam_arr = np.broadcast_to(lam_arr, c.shape[:-1])
    except ValueError:
        raise ValueError(
            f"lam must be one number or have uv's leading shape {c.shape[:-1]}; got {lam_arr.shape}"
        ) from None
    lam_arr = np.clip(lam_arr, 0.0, len(checked) - 1)
    result = np.zeros(c.shape[:-1] + checked[0].shape[2:])
    for k, level in enumerate(checked):
        # A hat function of lam: 1 at level k, falling to 0 at k - 1 and k + 1,
        # which is the linear blend of the two levels around lam.
        weight = np.maximum(0.0, 1.0 - np.abs(lam_arr - k))
        used = weight > 0
        if not np.any(used):
            continue
        sample = np.zeros(c.shape[:-1] + level.shape[2:])
        sample[used] = _bilinear(level, c[used], wrap)
        if level.ndim == 3:
            weight = weight[..., None]
        result += weight * sample
    return result


# --------------------------------------------------------------------------
# Bump and displacement maps
# --------------------------------------------------------------------------


def bump_normals(height: ArrayLike, strength: float = 1.0) -> np.ndarray:
    """Per-texel normals of a height map: what bump mapping lights with.

    The surface is ``z = strength * height`` over the texture, one texel a
    unit step; its slopes are central differences (one-sided at the border,
    zero along a side of one texel). In the texel's tangent frame -- x along
    +u (columns, to the right), y along +v (up the image, so *against* the
    rows), z out of the surface -- the normal is
    ``(-dz/du, -dz/dv, 1)`` normalized. The geometry does not change: only
    the lighting does, so silhouettes stay smooth.

    Parameters
    ----------
    height : array_like, shape (H, W)
        Heights in texel units.
    strength : float, optional
        Scale of the bumps; 0 gives flat normals, negative inverts them.

    Returns
    -------
    numpy.ndarray, shape (H, W, 3)
        Unit tangent-space normals; a flat map gives (0, 0, 1) everywhere.

    Raises
    ------
    ValueError
        For a bad height map or ``strength``.

    Examples
    --------
    A ramp rising by 1 a texel to the right tilts every normal towards -u.

    >>> bump_normals([[0, 1, 2], [0, 1, 2]])[0]
    array([[-0.70710678,  0.        ,  0.70710678],
           [-0.70710678,  0.        ,  0.70710678],
           [-0.70710678,  0.        ,  0.70710678]])
    """
    h = check_array(height, "height", ("H", "W"))
    s = check_scalar(strength, "strength")
    if h.size == 0:
        raise ValueError(f"height must have at least one texel; got shape {h.shape}")
    dz_du = np.gradient(h, axis=1) if h.shape[1] > 1 else np.zeros_like(h)
    dz_drow = np.gradient(h, axis=0) if h.shape[0] > 1 else np.zeros_like(h)
    # v grows up the image while rows grow down it.
    dz_dv = -dz_drow
    n = np.stack([-s * dz_du, -s * dz_dv, np.ones_like(h)], axis=-1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def displace(vertices: ArrayLike, normals: ArrayLike, heights: ArrayLike) -> np.ndarray:
    """Displacement mapping: move each vertex along its normal by its height.

    ``vertices + heights * normals``, with the normals normalized first so a
    height is a distance. Unlike bump mapping this changes the geometry, so
    it must happen before visibility is decided.

    Parameters
    ----------
    vertices : array_like, shape (N, 3)
        Vertex positions.
    normals : array_like, shape (N, 3)
        Vertex normals (normalized here; none may be zero).
    heights : float or array_like, shape (N,)
        Displacement of each vertex, e.g. sampled from a height texture.

    Returns
    -------
    numpy.ndarray, shape (N, 3)
        The moved vertices.

    Raises
    ------
    ValueError
        If shapes disagree or a normal is zero.

    Examples
    --------
    >>> displace([[0, 0, 0], [1, 0, 0]], [[0, 0, 2], [0, 1, 0]], [0.5, -1])
    array([[ 0. ,  0. ,  0.5],
           [ 1. , -1. ,  0. ]])
    """
    v = check_points(vertices, "vertices", 3)
    n = check_array(normals, "normals", (len(v), 3))
    d = check_array(heights, "heights", [(), (len(v),)])
    unit = normalize(n, "normals")
    return v + np.reshape(d, (-1, 1)) * unit


# --------------------------------------------------------------------------
# Environment maps, billboards, light maps
# --------------------------------------------------------------------------


def sphere_map_uv(directions: ArrayLike) -> np.ndarray:
    """Sphere-map texture coordinates of reflected directions (``GL_SPHERE_MAP``).

    A sphere map is the picture of a mirror ball seen from far along +z, so
    it shows the whole environment "at infinity". The reflected direction
    ``r`` (eye space, normalized here) looks up

        m = 2 sqrt(rx^2 + ry^2 + (rz + 1)^2),  u = rx / m + 0.5,  v = ry / m + 0.5.

    ``r = (0, 0, 1)`` (straight back at the viewer) is the centre
    ``(0.5, 0.5)``; directions near ``(0, 0, -1)`` (straight away) approach
    the rim of the disc, and ``(0, 0, -1)`` itself has no single point.

    Parameters
    ----------
    directions : array_like, shape (3,) or (N, 3)
        Reflected directions, any non-zero length.

    Returns
    -------
    numpy.ndarray, shape (2,) or (N, 2)
        ``(u, v)``, inside the disc of radius 0.5 about (0.5, 0.5).

    Raises
    ------
    ValueError
        For a zero direction or one pointing along (0, 0, -1).

    Examples
    --------
    >>> sphere_map_uv([[0, 0, 1], [1, 0, 0], [0, 1, 0]])
    array([[0.5       , 0.5       ],
           [0.85355339, 0.5       ],
           [0.5       , 0.85355339]])
    """
    d = check_array(directions, "directions", [(3,), ("N", 3)])
    r = normalize(d, "directions")
    m = 2.0 * np.sqrt(r[..., 0] ** 2 + r[..., 1] ** 2 + (r[..., 2] + 1.0) ** 2)
    singular = np.atleast_1d(m <= np.finfo(np.float64).tiny)
    if np.any(singular):
        where = "" if d.ndim == 1 else f" at index {int(np.flatnonzero(singular)[0])}"
        raise ValueError(
            "directions must not point along (0, 0, -1), where the sphere map is singular; "
            f"got one{where}"
        )
    return np.stack([r[..., 0] / m + 0.5, r[..., 1] / m + 0.5], axis=-1)


def billboard(position: ArrayLike, eye: ArrayLike, up: ArrayLike) -> np.ndarray:
    """Model matrix that turns a quad in the xy-plane to face the viewer.

    The billboard's +z axis (the normal of a quad drawn in its xy-plane)
    points from ``position`` to ``eye``; its +y is ``up`` made perpendicular
    to that; +x completes a right-handed frame. The columns of the 4 x 4
    matrix are ``right, up', forward, position``, so it is a rigid motion
    (rotation then translation) and the quad keeps its size.

    Parameters
    ----------
    position : array_like, shape (3,)
        Where the billboard's centre is, in world space.
    eye : array_like, shape (3,)
        The viewer's position.
    up : array_like, shape (3,)
        Which way is up for the image; not parallel to ``eye - position``.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        The model matrix (acting on column vectors).

    Raises
    ------
    ValueError
        If ``eye`` equals ``position`` or ``up`` is zero or parallel to the
        line of sight.

    Examples
    --------
    Viewer on the +x axis: the quad's normal turns to +x, its up stays +z.

    >>> billboard([0, 0, 0], eye=[5, 0, 0], up=[0, 0, 1])
    array([[0., 0., 1., 0.],
           [1., 0., 0., 0.],
           [0., 1., 0., 0.],
           [0., 0., 0., 1.]])
    """
    p = check_vector(position, "position", 3)
    e = check_vector(eye, "eye", 3)
    u = check_vector(up, "up", 3)
    check_nonzero(u, "up")
    if np.linalg.norm(e - p) <= np.finfo(np.float64).eps * max(1.0, np.linalg.norm(p)):
        raise ValueError(f"eye must differ from position; got both {e}")
    forward = (e - p) / np.linalg.norm(e - p)
    side = np.cross(u, forward)
    if is_parallel(np.linalg.norm(side), np.linalg.norm(u), 1.0):
        raise ValueError(f"up must not be parallel to eye - position {e - p}; got {u}")
    right = side / np.linalg.norm(side)
    matrix = np.eye(4)
    matrix[:3, 0] = right
    matrix[:3, 1] = np.cross(forward, right)
    matrix[:3, 2] = forward
    matrix[:3, 3] = p
    return matrix


def apply_light_map(albedo: ArrayLike, light_map: ArrayLike) -> np.ndarray:
    """Modulate a surface's colour by a precomputed light map, clipped to [0, 1].

    The light map holds what a global renderer computed once (light,
    shadows, inter-reflection); at run time the colour is just
    ``albedo * light_map``. A grey light map of shape ``albedo.shape[:-1]``
    lights every channel alike; a light map of the albedo's own shape
    (coloured light) multiplies channel by channel. Light map values above 1
    (over-bright) are allowed; the product is clipped.

    Parameters
    ----------
    albedo : array_like, shape (H, W, C) or (H, W)
        Surface colour in [0, 1].
    light_map : array_like, shape (H, W) or albedo's shape
        Light factor per texel, >= 0.

    Returns
    -------
    numpy.ndarray
        The lit colour, albedo's shape, in [0, 1].

    Raises
    ------
    ValueError
        If shapes do not fit, the albedo leaves [0, 1] or the light map is
        negative.

    Examples
    --------
    >>> albedo = [[[1.0, 0.5, 0.0], [0.2, 0.2, 0.2]]]
    >>> apply_light_map(albedo, [[0.5, 2.0]])
    array([[[0.5 , 0.25, 0.  ],
            [0.4 , 0.4 , 0.4 ]]])
    """
    a = check_array(albedo, "albedo", [("H", "W"), ("H", "W", "C")])
    check_range(a, "albedo", 0.0, 1.0)
    allowed = [a.shape] if a.ndim == 2 else [a.shape, a.shape[:2]]
    light = check_array(light_map, "light_map", allowed)
    check_range(light, "light_map", 0.0, np.inf)
    if light.ndim < a.ndim:
        light = light[..., None]
    return np.clip(a * light, 0.0, 1.0)
