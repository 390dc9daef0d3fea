"""Light and colour: achromatic light, colour models, colour tables and dithering.

The lecture's order:

1. Achromatic light: we perceive intensity nonlinearly, so equal steps in
   brightness are equal *ratios* of intensity (:func:`intensity_levels`), and
   displays are nonlinear too (:func:`gamma_encode`, :func:`gamma_decode`;
   the sRGB standard's exact curve is :func:`srgb_encode`, :func:`srgb_decode`).
2. Colour models: RGB, and HSV for people (:func:`rgb_to_hsv`,
   :func:`hsv_to_rgb`), which is good for interpolation because hue moves on
   its own (:func:`lerp_hsv`). HSV is not HSL (the notes' "aka HSL" is
   wrong): V is ``max(r, g, b)``, HSL's L is ``(max + min) / 2``
   (:func:`rgb_to_hsl`). For print, ink: :func:`rgb_to_cmyk`.
3. Working with few colours: grey as luma (:func:`to_gray`, the course's one
   grey; :func:`luminance` is its linear-light counterpart), uniform quantization
   (:func:`quantize`), lookup tables (:func:`nearest_palette`,
   :func:`apply_palette`) and a palette chosen from the image
   (:func:`median_cut`).
4. True colour and alpha: 8 bits a channel (:func:`to_uint8`,
   :func:`from_uint8`), 32 bits with alpha (:func:`pack_rgba`,
   :func:`unpack_rgba`), alpha as transparency (:func:`alpha_over`).
5. Many grey levels from few: ordered dithering (:func:`bayer_matrix`,
   :func:`dither_ordered`), error diffusion (:func:`dither_floyd_steinberg`)
   and halftone patterns (:func:`halftone`).

RGB values are floats in [0, 1]; HSV has h in degrees [0, 360), s and v in
[0, 1], as the lecture's pseudocode.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from graphics._checks import check_array, check_int, check_range, check_scalar

__all__ = [
    "intensity_levels",
    "gamma_encode",
    "gamma_decode",
    "srgb_encode",
    "srgb_decode",
    "rgb_to_hsv",
    "hsv_to_rgb",
    "rgb_to_hsl",
    "rgb_to_cmyk",
    "lerp_hsv",
    "luminance",
    "to_gray",
    "quantize",
    "nearest_palette",
    "apply_palette",
    "median_cut",
    "to_uint8",
    "from_uint8",
    "pack_rgba",
    "unpack_rgba",
    "alpha_over",
    "bayer_matrix",
    "dither_ordered",
    "dither_floyd_steinberg",
    "halftone",
]

#: Rec. 709's weights of r, g and b (green looks brightest, blue darkest). sRGB
#: has Rec. 709's primaries, so these are its weights both for luminance (on
#: linear values) and for luma (on encoded values). The older 0.299, 0.587,
#: 0.114 (Rec. 601, still in JPEG) belong to the primaries of 1950s television.
REC709_WEIGHTS = (0.2126, 0.7152, 0.0722)

# The sRGB transfer curve (IEC 61966-2-1): a straight segment near black, then
# an offset power of 1/2.4; the two meet at these points.
_SRGB_LINEAR_KNEE = 0.0031308
_SRGB_ENCODED_KNEE = 0.04045

# Pixels per chunk in rgb_to_hsv: its temporaries then fit in the CPU cache.
_CHUNK = 2**15


def _unit_array(x: ArrayLike, name: str, shape: ArrayLike = None) -> np.ndarray:
    """An array of floats in [0, 1] (colours, intensities, grey images)."""
    return check_range(check_array(x, name, shape), name, 0.0, 1.0)


def _integer_array(x: ArrayLike, name: str, low: int, high: int) -> np.ndarray:
    """An array of integers in [low, high]; floats are refused rather than truncated."""
    arr = np.asarray(x)
    if arr.dtype.kind not in "iu":
        raise ValueError(f"{name} must be an array of integers; got dtype {arr.dtype}")
    check_range(arr, name, low, high)
    return arr.astype(np.int64)


# --------------------------------------------------------------------------
# Achromatic light
# --------------------------------------------------------------------------


def intensity_levels(n: int, i0: float) -> np.ndarray:
    """Return ``n`` intensities from ``i0`` to 1 in equal ratios.

    The eye judges brightness by ratios, so equal perceived steps are
    ``I_j = i0 * r**j`` with ``r = (1 / i0)**(1 / (n - 1))``; the last level is
    exactly 1.

    Parameters
    ----------
    n : int
        Number of levels, at least 2.
    i0 : float
        The lowest intensity the display shows, in (0, 1].

    Returns
    -------
    numpy.ndarray, shape (n,)
        Increasing intensities ``i0, i0 * r, ..., 1``.

    Raises
    ------
    ValueError
        If ``n < 2`` or ``i0`` is not in (0, 1].

    Examples
    --------
    >>> intensity_levels(3, 0.25)
    array([0.25, 0.5 , 1.  ])
    """
    n = check_int(n, "n", low=2)
    i0 = check_scalar(i0, "i0", low=0.0, high=1.0, low_open=True)
    # i0 * r**j written as i0**(1 - j/(n-1)) so that the last level is exactly 1.
    return i0 ** (1.0 - np.arange(n) / (n - 1))


def gamma_encode(linear: ArrayLike, gamma: float = 2.2) -> np.ndarray:
    """Gamma-correct linear intensities for a display: ``linear ** (1 / gamma)``.

    A display shows ``value ** gamma``; encoding first makes what it shows
    proportional to the intended intensity.

    Parameters
    ----------
    linear : array_like
        Linear intensities in [0, 1], any shape.
    gamma : float, optional
        The display's exponent, positive (2.2 by default).

    Returns
    -------
    numpy.ndarray
        Encoded values, same shape, in [0, 1].

    Raises
    ------
    ValueError
        If a value lies outside [0, 1] or ``gamma`` is not positive.

    Examples
    --------
    >>> gamma_encode([0.0, 0.25, 1.0], gamma=2.0)
    array([0. , 0.5, 1. ])
    """
    gamma = check_scalar(gamma, "gamma", low=0.0, low_open=True)
    return np.asarray(_unit_array(linear, "linear") ** (1.0 / gamma))


def gamma_decode(encoded: ArrayLike, gamma: float = 2.2) -> np.ndarray:
    """Undo :func:`gamma_encode`: ``encoded ** gamma``.

    Parameters
    ----------
    encoded : array_like
        Gamma-encoded values in [0, 1], any shape.
    gamma : float, optional
        The exponent, positive (2.2 by default).

    Returns
    -------
    numpy.ndarray
        Linear intensities, same shape.

    Raises
    ------
    ValueError
        If a value lies outside [0, 1] or ``gamma`` is not positive.

    Examples
    --------
    >>> gamma_decode([0.0, 0.5, 1.0], gamma=2.0)
    array([0.  , 0.25, 1.  ])
    """
    gamma = check_scalar(gamma, "gamma", low=0.0, low_open=True)
    return np.asarray(_unit_array(encoded, "encoded") ** gamma)


def srgb_encode(linear: ArrayLike) -> np.ndarray:
    """Encode linear intensities with the sRGB standard's piecewise curve.

    ``12.92 x`` up to ``x = 0.0031308``, then ``1.055 x**(1/2.4) - 0.055``. The
    straight segment keeps the slope finite at black (a pure power's slope is
    infinite there); overall the curve stays within 0.034 of ``x**(1/2.2)``,
    which is why 2.2 is the usual shorthand for it.

    Parameters
    ----------
    linear : array_like
        Linear intensities in [0, 1], any shape.

    Returns
    -------
    numpy.ndarray
        sRGB-encoded values, same shape, in [0, 1].

    Raises
    ------
    ValueError
        If a value lies outside [0, 1].

    Examples
    --------
    >>> srgb_encode([0.0, 0.002, 0.18, 1.0]).round(4)
    array([0.    , 0.0258, 0.4614, 1.    ])
    """
    x = _unit_array(linear, "linear")
    curve = 1.055 * np.maximum(x, _SRGB_LINEAR_KNEE) ** (1.0 / 2.4) - 0.055
    return np.asarray(np.where(x <= _SRGB_LINEAR_KNEE, 12.92 * x, curve))


def srgb_decode(encoded: ArrayLike) -> np.ndarray:
    """Undo :func:`srgb_encode`: ``v / 12.92`` up to 0.04045, then ``((v + 0.055) / 1.055)**2.4``.

    Parameters
    ----------
    encoded : array_like
        sRGB-encoded values in [0, 1], any shape (an 8-bit code divided by 255).

    Returns
    -------
    numpy.ndarray
        Linear intensities, same shape, in [0, 1].

    Raises
    ------
    ValueError
        If a value lies outside [0, 1].

    Examples
    --------
    >>> srgb_decode([0.0, 0.04045, 0.5, 1.0]).round(4)
    array([0.    , 0.0031, 0.214 , 1.    ])
    """
    v = _unit_array(encoded, "encoded")
    curve = ((np.maximum(v, _SRGB_ENCODED_KNEE) + 0.055) / 1.055) ** 2.4
    return np.asarray(np.where(v <= _SRGB_ENCODED_KNEE, v / 12.92, curve))


# --------------------------------------------------------------------------
# HSV
# --------------------------------------------------------------------------


def rgb_to_hsv(rgb: ArrayLike) -> np.ndarray:
    """Convert RGB colours to HSV, by the lecture's pseudocode, vectorized.

    ``v = max(r, g, b)``, ``s = (max - min) / max`` and the hue is the 60°
    sector of the dominant channel plus the position inside it. Greys
    (``max == min``, black included) get ``h = 0`` and ``s = 0``. Agrees with
    :func:`colorsys.rgb_to_hsv` with its h multiplied by 360.

    Parameters
    ----------
    rgb : array_like, shape (..., 3)
        Colours with r, g, b in [0, 1].

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        (h, s, v) with h in degrees [0, 360), s and v in [0, 1].

    Raises
    ------
    ValueError
        If the last dimension is not 3 or a value lies outside [0, 1].

    Examples
    --------
    >>> rgb_to_hsv([[1.0, 0.0, 0.0], [0.0, 0.5, 0.5], [0.3, 0.3, 0.3]])
    array([[  0. , 1. , 1. ],
           [180. , 1. , 0.5],
           [  0. , 0. , 0.3]])
    """
    rgb = _unit_array(rgb, "rgb", (..., 3))
    pixels = rgb.reshape(-1, 3)
    out = np.empty_like(pixels)
    # Chunks small enough for the temporaries to stay in cache: the work is
    # a dozen cheap passes, so memory traffic, not arithmetic, sets the time.
    for start in range(0, pixels.shape[0], _CHUNK):
        _rgb_to_hsv_rows(pixels[start : start + _CHUNK], out[start : start + _CHUNK])
    return out.reshape(rgb.shape)


def _rgb_to_hsv_rows(rgb: np.ndarray, out: np.ndarray) -> None:
    """The pseudocode on rows of ``rgb`` (K, 3), written into ``out`` (K, 3)."""
    r, g, b = rgb[:, 0], rgb[:, 1], rgb[:, 2]
    maxc = np.maximum(np.maximum(r, g), b)
    delta = maxc - np.minimum(np.minimum(r, g), b)
    # Greys (delta == 0) and black (max == 0) divide by 1 instead: their
    # numerators are 0, which gives the lecture's h = 0 and s = 0.
    safe_delta = np.where(delta > 0.0, delta, 1.0)
    safe_max = np.where(maxc > 0.0, maxc, 1.0)
    # Sector offsets 0, 2, 4 (times delta) for red, green, blue dominant; red
    # wins ties first, then green, like the pseudocode's if / else if.
    numerator = np.where(
        r == maxc, g - b, np.where(g == maxc, (b - r) + 2.0 * delta, (r - g) + 4.0 * delta)
    )
    h = numerator / safe_delta * 60.0
    h[h < 0.0] += 360.0
    # A hue a hair below 0 becomes 360.0 after rounding; that is 0.
    h[h >= 360.0] -= 360.0
    out[:, 0] = h
    out[:, 1] = delta / safe_max
    out[:, 2] = maxc


# The channel each of v, t, p, q (indices 0..3) goes to, per 60° sector.
_SECTOR_CHANNELS = np.array(
    [[0, 1, 2], [3, 0, 2], [2, 0, 1], [2, 3, 0], [1, 2, 0], [0, 2, 3]], dtype=np.intp
)


def hsv_to_rgb(hsv: ArrayLike) -> np.ndarray:
    """Convert HSV colours to RGB, the inverse of :func:`rgb_to_hsv`.

    The hue's sector ``i = floor(h / 60)`` and fraction ``f`` give the three
    values ``p = v(1 - s)``, ``q = v(1 - sf)``, ``t = v(1 - s(1 - f))``, which
    the sector assigns to r, g, b. Agrees with :func:`colorsys.hsv_to_rgb`
    (h divided by 360).

    Parameters
    ----------
    hsv : array_like, shape (..., 3)
        (h, s, v) with h in degrees [0, 360] and s, v in [0, 1]. ``h = 360`` is
        accepted and means the same as 0 (a slider's right end); nothing
        larger is.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        RGB colours in [0, 1].

    Raises
    ------
    ValueError
        If the last dimension is not 3, h lies outside [0, 360] or s, v
        outside [0, 1].

    Examples
    --------
    >>> hsv_to_rgb([[0.0, 1.0, 1.0], [180.0, 1.0, 0.5], [300.0, 0.5, 1.0]])
    array([[1. , 0. , 0. ],
           [0. , 0.5, 0.5],
           [1. , 0.5, 1. ]])
    """
    hsv = check_array(hsv, "hsv", (..., 3))
    check_range(hsv[..., 0], "hsv[..., 0] (hue)", 0.0, 360.0)
    check_range(hsv[..., 1:], "hsv[..., 1:] (saturation and value)", 0.0, 1.0)
    h, s, v = hsv[..., 0], hsv[..., 1], hsv[..., 2]
    sector = h / 60.0
    i = np.floor(sector)
    f = sector - i
    values = np.stack([v, v * (1.0 - s * (1.0 - f)), v * (1.0 - s), v * (1.0 - s * f)], axis=-1)
    channels = _SECTOR_CHANNELS[i.astype(np.intp) % 6]
    return np.take_along_axis(values, channels, axis=-1)


def rgb_to_hsl(rgb: ArrayLike) -> np.ndarray:
    """Convert RGB colours to HSL: the same hue as HSV, lightness ``L = (max + min) / 2``.

    HSL is not HSV (the notes' "HSV (aka HSL)" is wrong). Both share the hue
    (:func:`rgb_to_hsv`'s, ties resolved the same way). HSV's value is the
    largest channel, so pure red and white both have ``V = 1``; HSL's
    lightness is the middle of the largest and smallest, so pure red has
    ``L = 0.5`` and only white has ``L = 1``. HSL's saturation is the spread
    relative to the largest spread that lightness allows,
    ``S = (max - min) / (1 - |2L - 1|)``; greys (``max == min``) get
    ``h = 0`` and ``S = 0``. Agrees with :func:`colorsys.rgb_to_hls`, which
    returns the same numbers in the order h, l, s (and h divided by 360).

    Parameters
    ----------
    rgb : array_like, shape (..., 3)
        Colours with r, g, b in [0, 1].

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        (h, s, l) with h in degrees [0, 360), s and l in [0, 1].

    Raises
    ------
    ValueError
        If the last dimension is not 3 or a value lies outside [0, 1].

    Examples
    --------
    Red and white share V = 1 but not L:

    >>> rgb_to_hsl([[1.0, 0.0, 0.0], [1.0, 1.0, 1.0], [0.0, 0.5, 0.5], [0.4, 0.6, 0.8]])
    array([[  0.  ,   1.  ,   0.5 ],
           [  0.  ,   0.  ,   1.  ],
           [180.  ,   1.  ,   0.25],
           [210.  ,   0.5 ,   0.6 ]])
    """
    rgb = _unit_array(rgb, "rgb", (..., 3))
    hsv = rgb_to_hsv(rgb)
    maxc = hsv[..., 2]
    delta = maxc - rgb.min(axis=-1)
    lightness = maxc - delta / 2.0
    # 1 - |2L - 1| is 2 min(L, 1 - L): zero only for black and white, whose delta is 0.
    room = 2.0 * np.minimum(lightness, 1.0 - lightness)
    saturation = np.where(delta > 0.0, delta / np.where(room > 0.0, room, 1.0), 0.0)
    return np.stack([hsv[..., 0], np.minimum(saturation, 1.0), lightness], axis=-1)


def rgb_to_cmyk(rgb: ArrayLike) -> np.ndarray:
    """Convert RGB colours to the four inks of print, CMYK, with full black replacement.

    Ink subtracts from white paper: cyan, magenta and yellow are ``1 - r``,
    ``1 - g``, ``1 - b``. The grey part the three share,
    ``k = 1 - max(r, g, b)``, is printed in black, and each coloured ink
    keeps the rest, rescaled: ``c = (1 - r - k) / (1 - k)`` (likewise m, y);
    for black (``k = 1``) the coloured inks are 0. The print shows
    ``r = (1 - c)(1 - k)``, so the conversion loses nothing.

    Parameters
    ----------
    rgb : array_like, shape (..., 3)
        Colours with r, g, b in [0, 1].

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        (c, m, y, k), each in [0, 1].

    Raises
    ------
    ValueError
        If the last dimension is not 3 or a value lies outside [0, 1].

    Examples
    --------
    >>> rgb_to_cmyk([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [0.5, 0.25, 0.5]])
    array([[0. , 1. , 1. , 0. ],
           [0. , 0. , 0. , 1. ],
           [0. , 0. , 0. , 0. ],
           [0. , 0.5, 0. , 0.5]])
    """
    rgb = _unit_array(rgb, "rgb", (..., 3))
    largest = rgb.max(axis=-1, keepdims=True)
    k = 1.0 - largest
    # (1 - rgb - k) / (1 - k) is (max - rgb) / max; black (max = 0) gets no coloured ink.
    inks = np.where(largest > 0.0, (largest - rgb) / np.where(largest > 0.0, largest, 1.0), 0.0)
    return np.concatenate([inks, k], axis=-1)


def lerp_hsv(c0: ArrayLike, c1: ArrayLike, t: ArrayLike) -> np.ndarray:
    """Interpolate between two RGB colours in HSV, the hue along the shorter arc.

    Both colours are converted to HSV; s and v move linearly, the hue moves by
    the signed difference in [-180, 180) (so 350° to 10° passes through 0°,
    not 180°; exactly opposite hues go the negative way). A grey endpoint
    (s = 0) has no hue of its own, so it borrows the other endpoint's hue and
    only saturation and value change. The result is converted back to RGB.

    Parameters
    ----------
    c0, c1 : array_like, shape (..., 3)
        RGB colours in [0, 1] at ``t = 0`` and ``t = 1``.
    t : float or array_like
        Interpolation parameters in [0, 1]; broadcasts against the colours'
        leading dimensions (``c0[..., 0]``).

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        RGB colours, shape ``broadcast(c0[..., 0], c1[..., 0], t) + (3,)``.

    Raises
    ------
    ValueError
        If a colour is not RGB in [0, 1], ``t`` lies outside [0, 1] or the
        shapes do not broadcast.

    Examples
    --------
    Red to blue the short way goes through magenta, not green:

    >>> lerp_hsv([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.5, 1.0])
    array([[1., 0., 0.],
           [1., 0., 1.],
           [0., 0., 1.]])
    """
    hsv0 = rgb_to_hsv(_unit_array(c0, "c0", (..., 3)))
    hsv1 = rgb_to_hsv(_unit_array(c1, "c1", (..., 3)))
    t = _unit_array(t, "t")
    try:
        shape = np.broadcast_shapes(hsv0.shape[:-1], hsv1.shape[:-1], t.shape)
    except ValueError:
        raise ValueError(
            f"c0, c1 and t must broadcast; got c0 {hsv0.shape}, c1 {hsv1.shape}, t {t.shape}"
        ) from None
    h0 = np.where(hsv0[..., 1] > 0.0, hsv0[..., 0], hsv1[..., 0])
    h1 = np.where(hsv1[..., 1] > 0.0, hsv1[..., 0], h0)
    turn = (h1 - h0 + 180.0) % 360.0 - 180.0
    out = np.empty(shape + (3,))
    out[..., 0] = (h0 + t * turn) % 360.0
    out[..., 1:] = hsv0[..., 1:] + t[..., None] * (hsv1[..., 1:] - hsv0[..., 1:])
    # % 360 can round a tiny negative hue up to exactly 360, which hsv_to_rgb accepts.
    return hsv_to_rgb(np.clip(out, 0.0, [360.0, 1.0, 1.0]))


# --------------------------------------------------------------------------
# Working with few colours
# --------------------------------------------------------------------------


def luminance(rgb: ArrayLike) -> np.ndarray:
    """Return the luminance of linear RGB colours: ``0.2126 r + 0.7152 g + 0.0722 b``.

    Luminance is a weighted sum of *light*, so it takes linear values (decode
    stored, sRGB-encoded values first with :func:`srgb_decode`); the weights
    are Rec. 709's, the primaries sRGB uses. The same weights on the encoded
    values give luma (:func:`to_gray`), which differs most for saturated
    colours: pure blue has luminance 0.0722, whose sRGB encoding is 0.30,
    while its luma is 0.0722 itself.

    Parameters
    ----------
    rgb : array_like, shape (..., 3)
        Linear colours in [0, 1].

    Returns
    -------
    numpy.ndarray, shape (...)
        Linear luminance in [0, 1].

    Raises
    ------
    ValueError
        If the last dimension is not 3 or a value lies outside [0, 1].

    Examples
    --------
    >>> luminance([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.5, 0.5, 0.5]])
    array([0.2126, 0.0722, 0.5   ])
    """
    rgb = _unit_array(rgb, "rgb", (..., 3))
    return np.asarray(np.minimum(rgb @ np.array(REC709_WEIGHTS), 1.0))


def to_gray(rgb: ArrayLike) -> np.ndarray:
    """Return the luma of RGB colours: ``0.2126 r + 0.7152 g + 0.0722 b`` (Rec. 709).

    Luma is the course's grey: the weights of :func:`luminance` applied
    directly to the stored (gamma-encoded) values, which is cheap and what
    video and image formats do. It is not the encoded luminance; the two
    agree on greys and differ most on saturated colours.

    Parameters
    ----------
    rgb : array_like, shape (..., 3)
        Colours in [0, 1] (gamma-encoded, as stored).

    Returns
    -------
    numpy.ndarray, shape (...)
        Grey values in [0, 1].

    Raises
    ------
    ValueError
        If the last dimension is not 3 or a value lies outside [0, 1].

    Examples
    --------
    >>> to_gray([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 1.0]])
    array([0.2126, 0.7152, 1.    ])
    """
    rgb = _unit_array(rgb, "rgb", (..., 3))
    # The weights sum to 1 but rounding can overshoot white by an ulp.
    return np.asarray(np.minimum(rgb @ np.array(REC709_WEIGHTS), 1.0))


def quantize(image: ArrayLike, levels: int) -> np.ndarray:
    """Round every value to the nearest of ``levels`` equally spaced values in [0, 1].

    The allowed values are ``k / (levels - 1)``, ``k = 0 .. levels - 1``;
    halfway values round to even (:func:`numpy.rint`).

    Parameters
    ----------
    image : array_like
        Values in [0, 1], any shape (grey or RGB; each channel alone).
    levels : int
        Number of values per channel, at least 2.

    Returns
    -------
    numpy.ndarray
        The quantized image, same shape.

    Raises
    ------
    ValueError
        If a value lies outside [0, 1] or ``levels < 2``.

    Examples
    --------
    >>> quantize([0.0, 0.2, 0.4, 0.9], 3)
    array([0. , 0. , 0.5, 1. ])
    """
    image = _unit_array(image, "image")
    steps = check_int(levels, "levels", low=2) - 1
    return np.asarray(np.rint(image * steps) / steps)


def _palette(palette: ArrayLike) -> np.ndarray:
    palette = check_array(palette, "palette", ("K", "C"))
    if palette.shape[0] == 0:
        raise ValueError(f"palette must have at least one colour; got shape {palette.shape}")
    return palette


def nearest_palette(image: ArrayLike, palette: ArrayLike) -> np.ndarray:
    """Return, for every pixel, the index of the nearest palette colour (a lookup table).

    Nearest is in Euclidean distance in RGB (or whatever the channels are);
    ties go to the lower index.

    Parameters
    ----------
    image : array_like, shape (..., C)
        Colours; C channels, 3 for RGB.
    palette : array_like, shape (K, C)
        The colour table.

    Returns
    -------
    numpy.ndarray of int64, shape (...)
        Indices into ``palette``.

    Raises
    ------
    ValueError
        If the shapes do not match or ``palette`` is empty.

    Examples
    --------
    >>> palette = [[0, 0, 0], [1, 1, 1], [1, 0, 0]]
    >>> nearest_palette([[0.9, 0.1, 0.2], [0.7, 0.8, 0.6], [0.1, 0.2, 0.1]], palette)
    array([2, 1, 0])
    """
    palette = _palette(palette)
    image = check_array(image, "image", (..., palette.shape[1]))
    pixels = image.reshape(-1, palette.shape[1])
    out = np.empty(pixels.shape[0], dtype=np.int64)
    # Bounded chunks keep the (pixels, K, C) difference array small.
    chunk = max(1, 2**22 // (palette.shape[0] * palette.shape[1]))
    for start in range(0, pixels.shape[0], chunk):
        part = pixels[start : start + chunk]
        distances = ((part[:, None, :] - palette[None, :, :]) ** 2).sum(axis=-1)
        out[start : start + chunk] = np.argmin(distances, axis=1)
    return out.reshape(image.shape[:-1])


def apply_palette(indices: ArrayLike, palette: ArrayLike) -> np.ndarray:
    """Look the colours up: ``palette[indices]``.

    Parameters
    ----------
    indices : array_like of int
        Indices in [0, K), any shape.
    palette : array_like, shape (K, C)
        The colour table.

    Returns
    -------
    numpy.ndarray, shape indices.shape + (C,)
        The colours.

    Raises
    ------
    ValueError
        If ``indices`` are not integers in [0, K) or ``palette`` is not a
        non-empty (K, C) array.

    Examples
    --------
    >>> apply_palette([[0, 1], [1, 0]], [[0.0, 0.0, 0.0], [1.0, 0.5, 0.0]])
    array([[[0. , 0. , 0. ],
            [1. , 0.5, 0. ]],
    <BLANKLINE>
           [[1. , 0.5, 0. ],
            [0. , 0. , 0. ]]])
    """
    palette = _palette(palette)
    indices = _integer_array(indices, "indices", 0, palette.shape[0] - 1)
    return palette[indices]


def median_cut(image: ArrayLike, n: int) -> np.ndarray:
    """Choose a palette of ``n`` colours for an image by median cut.

    Start with one box holding every pixel; repeatedly take the box whose
    largest channel range is the largest (the first such box on ties) and
    cut it along that channel at the median value ``m`` (the sorted values'
    element ``len // 2``): values below ``m`` go to the lower box, the rest to
    the upper one; if none is below, the values equal to ``m`` go to the
    lower box. Equal colours so always share a box. The palette is the mean
    colour of each box.

    Parameters
    ----------
    image : array_like, shape (..., 3)
        RGB colours in [0, 1].
    n : int
        Number of colours wanted, at least 1.

    Returns
    -------
    numpy.ndarray, shape (m, 3)
        The palette, lower boxes before upper ones. ``m == n`` unless the
        image has fewer than ``n`` distinct colours; then every box holds one
        colour and ``m`` is the number of distinct colours.

    Raises
    ------
    ValueError
        If the image is not RGB in [0, 1], has no pixel, or ``n < 1``.

    Examples
    --------
    >>> image = [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.9, 1.0, 1.0], [1.0, 1.0, 1.0]]
    >>> median_cut(image, 2)
    array([[0.05, 0.  , 0.  ],
           [0.95, 1.  , 1.  ]])
    """
    image = _unit_array(image, "image", (..., 3))
    n = check_int(n, "n", low=1)
    pixels = image.reshape(-1, 3)
    if pixels.shape[0] == 0:
        raise ValueError("image must have at least one pixel; got shape (0, 3)")
    boxes = [pixels]
    ranges = [np.ptp(pixels, axis=0)]
    while len(boxes) < n:
        widest = [float(r.max()) for r in ranges]
        k = int(np.argmax(widest))
        if widest[k] == 0.0:
            break
        box = boxes[k]
        values = box[:, int(np.argmax(ranges[k]))]
        half = box.shape[0] // 2
        median = np.partition(values, half)[half]
        # Cutting at a value, not a position, keeps equal colours in one box,
        # so no palette entry is spent on a duplicate.
        below = values < median
        if not np.any(below):
            below = values <= median
        low, high = box[below], box[~below]
        boxes[k : k + 1] = [low, high]
        ranges[k : k + 1] = [np.ptp(low, axis=0), np.ptp(high, axis=0)]
    return np.array([box.mean(axis=0) for box in boxes])


# --------------------------------------------------------------------------
# True colour and alpha
# --------------------------------------------------------------------------


def to_uint8(rgb: ArrayLike) -> np.ndarray:
    """Store colours in 8 bits a channel: ``rint(255 * x)`` as ``uint8``.

    Rounds to the nearest of the 256 codes (halfway rounds to even, which
    only ``x = (k + 0.5) / 255`` exactly can hit).

    Parameters
    ----------
    rgb : array_like
        Values in [0, 1], any shape (RGB, RGBA or grey).

    Returns
    -------
    numpy.ndarray of uint8
        Codes 0..255, same shape.

    Raises
    ------
    ValueError
        If a value lies outside [0, 1].

    Examples
    --------
    >>> to_uint8([0.0, 0.5, 1.0])
    array([  0, 128, 255], dtype=uint8)
    """
    return np.asarray(np.rint(_unit_array(rgb, "rgb") * 255.0).astype(np.uint8))


def from_uint8(rgb8: ArrayLike) -> np.ndarray:
    """Turn 8-bit codes back into floats: ``code / 255``.

    Parameters
    ----------
    rgb8 : array_like of int
        Codes in [0, 255], any shape.

    Returns
    -------
    numpy.ndarray
        Values in [0, 1], same shape.

    Raises
    ------
    ValueError
        If the codes are not integers in [0, 255].

    Examples
    --------
    >>> from_uint8(np.array([0, 51, 255], dtype=np.uint8))
    array([0. , 0.2, 1. ])
    """
    return np.asarray(_integer_array(rgb8, "rgb8", 0, 255) / 255.0)


def pack_rgba(rgba: ArrayLike) -> np.ndarray:
    """Pack RGBA colours into one 32-bit word each, ``0xRRGGBBAA``.

    Each channel is stored as by :func:`to_uint8`.

    Parameters
    ----------
    rgba : array_like, shape (..., 4)
        Colours with alpha, in [0, 1].

    Returns
    -------
    numpy.ndarray of uint32, shape (...)
        The packed words.

    Raises
    ------
    ValueError
        If the last dimension is not 4 or a value lies outside [0, 1].

    Examples
    --------
    >>> hex(int(pack_rgba([1.0, 0.5, 0.0, 1.0])))
    '0xff8000ff'
    """
    codes = np.rint(_unit_array(rgba, "rgba", (..., 4)) * 255.0).astype(np.uint32)
    packed = (codes[..., 0] << 24) | (codes[..., 1] << 16) | (codes[..., 2] << 8) | codes[..., 3]
    return np.asarray(packed, dtype=np.uint32)


def unpack_rgba(packed: ArrayLike) -> np.ndarray:
    """Unpack ``0xRRGGBBAA`` words into float RGBA colours (inverse of :func:`pack_rgba`).

    Parameters
    ----------
    packed : array_like of int
        Words in [0, 2**32 - 1], any shape.

    Returns
    -------
    numpy.ndarray, shape packed.shape + (4,)
        RGBA in [0, 1].

    Raises
    ------
    ValueError
        If the words are not integers in [0, 2**32 - 1].

    Examples
    --------
    >>> unpack_rgba(0xFF3300FF)
    array([1. , 0.2, 0. , 1. ])
    """
    words = _integer_array(packed, "packed", 0, 2**32 - 1)
    shifts = np.array([24, 16, 8, 0], dtype=np.int64)
    return ((words[..., None] >> shifts) & 0xFF) / 255.0


def alpha_over(src_rgba: ArrayLike, dst_rgba: ArrayLike) -> np.ndarray:
    """Composite ``src`` over ``dst`` (Porter-Duff "over") on straight alpha.

    Alpha is the opacity (0 transparent, 1 opaque). The colours are
    straight, not premultiplied: inside, each colour is premultiplied by its
    alpha, ``C = c·a``, composited as ``C_out = C_src + C_dst (1 - a_src)``,
    ``a_out = a_src + a_dst (1 - a_src)``, and divided back,
    ``c_out = C_out / a_out``; where ``a_out = 0`` the colour is 0.

    Parameters
    ----------
    src_rgba, dst_rgba : array_like, shape (..., 4)
        Straight-alpha RGBA in [0, 1]; the shapes broadcast.

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        Straight-alpha RGBA.

    Raises
    ------
    ValueError
        If a last dimension is not 4, a value lies outside [0, 1] or the
        shapes do not broadcast.

    Examples
    --------
    Half-transparent red over opaque blue:

    >>> alpha_over([1.0, 0.0, 0.0, 0.5], [0.0, 0.0, 1.0, 1.0])
    array([0.5, 0. , 0.5, 1. ])
    """
    src = _unit_array(src_rgba, "src_rgba", (..., 4))
    dst = _unit_array(dst_rgba, "dst_rgba", (..., 4))
    try:
        np.broadcast_shapes(src.shape, dst.shape)
    except ValueError:
        raise ValueError(
            f"src_rgba and dst_rgba must broadcast; got {src.shape} and {dst.shape}"
        ) from None
    a_src, a_dst = src[..., 3:], dst[..., 3:]
    dst_weight = a_dst * (1.0 - a_src)
    alpha = a_src + dst_weight
    premultiplied = src[..., :3] * a_src + dst[..., :3] * dst_weight
    color = premultiplied / np.where(alpha > 0.0, alpha, 1.0)
    return np.concatenate([np.minimum(color, 1.0), alpha], axis=-1)


# --------------------------------------------------------------------------
# Many grey levels from few: dithering and halftones
# --------------------------------------------------------------------------


def bayer_matrix(n: int) -> np.ndarray:
    """Return the n×n Bayer index matrix (values 0 .. n² - 1) for ordered dithering.

    Built recursively: ``B_1 = [[0]]`` and
    ``B_2m = [[4 B_m, 4 B_m + 2], [4 B_m + 3, 4 B_m + 1]]``, so consecutive
    thresholds are spread as far apart as possible.

    Parameters
    ----------
    n : int
        The size, a power of two (1, 2, 4, 8, ...).

    Returns
    -------
    numpy.ndarray of int64, shape (n, n)
        Every value 0 .. n² - 1 once.

    Raises
    ------
    ValueError
        If ``n`` is not a positive power of two.

    Examples
    --------
    >>> bayer_matrix(4)
    array([[ 0,  8,  2, 10],
           [12,  4, 14,  6],
           [ 3, 11,  1,  9],
           [15,  7, 13,  5]])
    """
    n = check_int(n, "n", low=1)
    if n & (n - 1):
        raise ValueError(f"n must be a power of two; got {n}")
    matrix = np.zeros((1, 1), dtype=np.int64)
    while matrix.shape[0] < n:
        m = 4 * matrix
        matrix = np.block([[m, m + 2], [m + 3, m + 1]])
    return matrix


def _gray_image(gray: ArrayLike) -> np.ndarray:
    return _unit_array(gray, "gray", ("H", "W"))


def dither_ordered(gray: ArrayLike, levels: int = 2, n: int = 4) -> np.ndarray:
    """Ordered dithering with an n×n Bayer matrix tiled over the image.

    Each value is scaled to ``levels - 1`` steps; its fractional part is
    compared with the pixel's threshold ``(B[y % n, x % n] + 0.5) / n²`` and
    rounds up where it is larger. A constant grey ``k / n²`` (two levels) so
    turns exactly ``k`` pixels of every n×n tile white.

    Parameters
    ----------
    gray : array_like, shape (H, W)
        Grey values in [0, 1].
    levels : int, optional
        Number of output values, at least 2 (black and white by default).
    n : int, optional
        Bayer matrix size, a power of two.

    Returns
    -------
    numpy.ndarray, shape (H, W)
        Values ``k / (levels - 1)``.

    Raises
    ------
    ValueError
        If ``gray`` is not a 2-D image in [0, 1], ``levels < 2`` or ``n`` is
        not a power of two.

    Examples
    --------
    >>> dither_ordered(np.full((2, 4), 0.5), n=2)
    array([[0., 1., 0., 1.],
           [1., 0., 1., 0.]])
    """
    gray = _gray_image(gray)
    steps = check_int(levels, "levels", low=2) - 1
    bayer = bayer_matrix(n)
    height, width = gray.shape
    thresholds = (np.tile(bayer, (height // n + 1, width // n + 1))[:height, :width] + 0.5) / n**2
    scaled = gray * steps
    base = np.floor(scaled)
    return np.minimum(base + (scaled - base > thresholds), steps) / steps


def dither_floyd_steinberg(gray: ArrayLike, levels: int = 2) -> np.ndarray:
    """Floyd-Steinberg error diffusion, scanning each row left to right.

    Each pixel (its value plus the error it received) is rounded to the
    nearest level (halfway rounds up); the rounding error goes 7/16 to the
    right neighbour and 3/16, 5/16, 1/16 to the lower-left, lower and
    lower-right ones. Shares that would fall outside the image are dropped.
    Every row is scanned left to right (not serpentine).

    Parameters
    ----------
    gray : array_like, shape (H, W)
        Grey values in [0, 1].
    levels : int, optional
        Number of output values, at least 2 (black and white by default).

    Returns
    -------
    numpy.ndarray, shape (H, W)
        Values ``k / (levels - 1)``.

    Raises
    ------
    ValueError
        If ``gray`` is not a 2-D image in [0, 1] or ``levels < 2``.

    Examples
    --------
    >>> dither_floyd_steinberg(np.full((2, 4), 0.5))
    array([[1., 0., 1., 0.],
           [0., 1., 0., 1.]])
    """
    work = _gray_image(gray).copy()
    steps = check_int(levels, "levels", low=2) - 1
    height, width = work.shape
    out = np.empty_like(work)
    floor = math.floor
    for y in range(height):
        # The scan is sequential along a row (each pixel waits for its left
        # neighbour's error), so that part runs on Python floats, which is far
        # faster than indexing numpy scalars; the shares for the next row
        # only depend on this row's errors and are added with numpy.
        row = work[y].tolist()
        quantized = [0.0] * width
        errors = [0.0] * width
        carry = 0.0
        for x in range(width):
            value = row[x] + carry
            level = min(max(floor(value * steps + 0.5), 0), steps) / steps
            quantized[x] = level
            errors[x] = error = value - level
            carry = error * 0.4375
        out[y] = quantized
        if y + 1 < height:
            e = np.array(errors)
            below = work[y + 1]
            below += 0.3125 * e
            below[:-1] += 0.1875 * e[1:]
            below[1:] += 0.0625 * e[:-1]
    return out


def _halftone_ranks(cell: int) -> np.ndarray:
    """The order in which a cell's dots turn white: a cluster growing from the centre.

    Dots are ranked by distance from the cell's centre, ties by angle, so
    each pattern contains the one before (they nest) and the dots clump as on
    a printed halftone screen.
    """
    yy, xx = np.mgrid[0:cell, 0:cell] - (cell - 1) / 2.0
    distance = np.round(np.hypot(xx, yy), 9)
    angle = np.round(np.arctan2(-yy, xx) % (2.0 * np.pi), 9)
    order = np.lexsort((angle.ravel(), distance.ravel()))
    ranks = np.empty(cell * cell, dtype=np.int64)
    ranks[order] = np.arange(cell * cell)
    return ranks.reshape(cell, cell)


def halftone(gray: ArrayLike, cell: int = 3) -> np.ndarray:
    """Halftone approximation: each pixel becomes a cell×cell pattern of black and white.

    Pattern ``k`` (``k = 0 .. cell²``) has ``k`` white dots, so one bit per
    dot gives ``cell² + 1`` grey levels at ``cell`` times the resolution.
    Pixel value g uses pattern ``k = floor(g·cell² + 0.5)`` (halfway rounds
    up). The patterns nest (pattern k + 1 is pattern k plus one dot), which
    avoids contouring in smooth gradients; the dots grow from the cell's
    centre outwards.

    Parameters
    ----------
    gray : array_like, shape (H, W)
        Grey values in [0, 1].
    cell : int, optional
        The pattern size, at least 1.

    Returns
    -------
    numpy.ndarray of float64, shape (H * cell, W * cell)
        A binary image: 0.0 black, 1.0 white.

    Raises
    ------
    ValueError
        If ``gray`` is not a 2-D image in [0, 1] or ``cell < 1``.

    Examples
    --------
    >>> halftone([[0.0, 1.0 / 9.0, 5.0 / 9.0]])
    array([[0., 0., 0., 0., 0., 0., 0., 1., 0.],
           [0., 0., 0., 0., 1., 0., 1., 1., 1.],
           [0., 0., 0., 0., 0., 0., 0., 1., 0.]])
    """
    gray = _gray_image(gray)
    cell = check_int(cell, "cell", low=1)
    dots = cell * cell
    k = np.minimum(np.floor(gray * dots + 0.5), dots).astype(np.int64)
    patterns = _halftone_ranks(cell)[None, :, :] < np.arange(dots + 1)[:, None, None]
    height, width = gray.shape
    tiles = patterns[k].transpose(0, 2, 1, 3)
    return tiles.reshape(height * cell, width * cell).astype(np.float64)
