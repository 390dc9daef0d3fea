"""How answers are shown: short text reprs and PNG pictures, for feedback tables and reports.

The plugin makes them while judging (a case's ``expected`` and ``got``, and the
pictures of an image-valued answer), so that a result holds plain text only.
"""

from __future__ import annotations

import base64
import functools
import io
import reprlib
from typing import Any

import numpy as np

MAX_REPR = 400
DISPLAY_ATOL = 1e-9
MAX_PICTURE = 256


def short_repr(value: Any, limit: int = MAX_REPR) -> str:
    """A one-glance repr: arrays summarized past 30 entries, text cut at ``limit``.

    Floats are shown as a learner reads them: an entry within ``DISPLAY_ATOL``
    of zero (relative to the array's largest entry, when that is above 1) shows
    as ``0.``, so the rounding noise of ``cos(pi / 2)`` neither stands where 0 is
    expected nor pushes the whole array into scientific notation.

    Examples
    --------
    >>> short_repr(np.eye(2))
    'array([[1., 0.],\\n       [0., 1.]])'
    >>> short_repr(np.array([[np.cos(np.pi / 2), -1.0], [1.0, -1e-17]]))
    'array([[ 0., -1.],\\n       [ 1.,  0.]])'
    >>> short_repr("x" * 10, limit=6)
    "'xxxx…"
    """
    if isinstance(value, np.ndarray):
        if value.size <= 4096 and value.dtype.kind in "biuf":
            # The same inputs and (mostly) the same answers recur for every learner.
            text = _array_repr(value.dtype.str, value.shape, value.tobytes())
        else:
            with np.printoptions(threshold=30, edgeitems=3, precision=6):
                text = repr(value)
    elif isinstance(value, list | tuple | dict):
        shortener = reprlib.Repr()
        shortener.maxlist = shortener.maxtuple = shortener.maxdict = 12
        shortener.maxlevel = 4
        shortener.maxstring = shortener.maxother = 60
        with np.printoptions(threshold=12, edgeitems=2, precision=6):
            text = shortener.repr(value)
    else:
        text = repr(value)
    if len(text) > limit:
        text = text[: max(limit - 1, 1)] + "…"
    return text


@functools.lru_cache(maxsize=4096)
def _array_repr(dtype: str, shape: tuple[int, ...], data: bytes) -> str:
    array = np.frombuffer(data, dtype=dtype).reshape(shape)
    if array.dtype.kind == "f" and array.size:
        finite = np.abs(array[np.isfinite(array)])
        scale = max(1.0, float(finite.max())) if finite.size else 1.0
        with np.errstate(invalid="ignore"):
            array = np.where(np.abs(array) <= DISPLAY_ATOL * scale, 0.0, array).astype(array.dtype)
    with np.printoptions(threshold=30, edgeitems=3, precision=6):
        return repr(array)


def call_repr(name: str, args: tuple[Any, ...], kwargs: dict[str, Any]) -> str:
    """``name(arg, ..., key=value)`` with each argument shortened."""
    parts = [short_repr(a, 120) for a in args]
    parts += [f"{k}={short_repr(v, 120)}" for k, v in kwargs.items()]
    return f"{name}({', '.join(parts)})"


def is_image(value: Any) -> bool:
    """Whether ``value`` can be shown as a picture: shape (H, W) or (H, W, 3|4), numeric."""
    return (
        isinstance(value, np.ndarray)
        and value.dtype.kind in "biuf"
        and (value.ndim == 2 or (value.ndim == 3 and value.shape[2] in (3, 4)))
        and min(value.shape[:2]) >= 1
    )


def _displayable(image: np.ndarray, lo: float | None = None, hi: float | None = None) -> np.ndarray:
    """Scale to [0, 1] floats; non-finite entries (an empty depth buffer) show as 1."""
    data = np.asarray(image, dtype=np.float64)
    finite = np.isfinite(data)
    if lo is None or hi is None:
        values = data[finite]
        lo = float(values.min()) if values.size else 0.0
        hi = float(values.max()) if values.size else 1.0
        if lo >= 0.0 and hi <= 1.0:
            lo, hi = 0.0, 1.0
    span = hi - lo if hi > lo else 1.0
    out = np.where(finite, (data - lo) / span, 1.0)
    return np.clip(out, 0.0, 1.0)


def downscale(image: np.ndarray, *, limit: int = MAX_PICTURE, pool: bool = False) -> np.ndarray:
    """At most ``limit`` pixels on a side: every k-th pixel (nearest neighbour, crisp).

    With ``pool=True`` each kept pixel is the largest of its k×k block instead, so
    a picture of differences keeps a single wrong pixel visible.

    Examples
    --------
    >>> downscale(np.zeros((1000, 600)), limit=256).shape
    (250, 150)
    >>> wrong = np.zeros((8, 8))
    >>> wrong[3, 5] = 1.0
    >>> downscale(wrong, limit=2, pool=True)
    array([[0., 1.],
           [0., 0.]])
    """
    if limit < 1:
        raise ValueError(f"limit must be at least 1; got {limit}")
    height, width = image.shape[:2]
    step = -(-max(height, width) // limit)
    if step <= 1:
        return image
    if not pool:
        return image[::step, ::step]
    rows, cols = -(-height // step), -(-width // step)
    padded = np.full((rows * step, cols * step, *image.shape[2:]), -np.inf)
    padded[:height, :width] = image
    blocks = padded.reshape(rows, step, cols, step, *image.shape[2:])
    return blocks.max(axis=(1, 3))


def png_uri(image: np.ndarray, *, lo: float | None = None, hi: float | None = None) -> str:
    """A ``data:image/png;base64,...`` URI of an image array (grey for (H, W)).

    The picture is at most ``MAX_PICTURE`` pixels on a side (nearest neighbour)
    and small ones are enlarged to about 96 pixels. It is encoded without
    pyplot and without touching matplotlib's backend, so a notebook's inline
    figures keep working after a ``check()`` that shows pictures.
    """
    from matplotlib import image as mpimage

    data = _displayable(downscale(np.asarray(image)), lo, hi)
    scale = max(1, 96 // max(data.shape[:2]))
    if scale > 1:
        data = np.repeat(np.repeat(data, scale, axis=0), scale, axis=1)
    buffer = io.BytesIO()
    if data.ndim == 2:
        mpimage.imsave(buffer, data, format="png", cmap="gray", vmin=0.0, vmax=1.0)
    else:
        mpimage.imsave(buffer, data[..., :3], format="png")
    return "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode("ascii")


def images(expected: Any, got: Any) -> dict[str, str] | None:
    """PNG URIs of the reference's picture, the learner's and (same shape) their difference."""
    out: dict[str, str] = {}
    if is_image(expected):
        out["expected"] = png_uri(expected)
    if is_image(got):
        out["got"] = png_uri(got)
    if is_image(expected) and is_image(got) and np.shape(expected) == np.shape(got):
        with np.errstate(invalid="ignore", over="ignore"):
            diff = np.abs(
                np.asarray(got, dtype=np.float64) - np.asarray(expected, dtype=np.float64)
            )
        diff = np.where(np.isfinite(diff), diff, 1.0)
        if diff.ndim == 3:
            diff = diff.max(axis=2)
        # Pool before png_uri subsamples, so no wrong pixel drops out of the picture.
        diff = downscale(diff, pool=True)
        out["difference"] = png_uri(diff, lo=0.0, hi=max(float(diff.max()), 1e-12))
    return out or None
