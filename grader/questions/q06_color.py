"""Notebook 06, colour: the questions and their cases.

Graded (points): ``intensity_levels`` (1), ``gamma_encode`` (1),
``gamma_decode`` (1), ``rgb_to_hsv`` (3), ``hsv_to_rgb`` (3), ``rgb_to_hsl``
(2), ``rgb_to_cmyk`` (1), ``lerp_hsv`` (2), ``to_gray`` (1), ``quantize`` (1),
``nearest_palette`` (2), ``apply_palette`` (1), ``median_cut`` (2), ``to_uint8``
(1), ``pack_rgba`` (1), ``alpha_over`` (2), ``bayer_matrix`` (2),
``dither_ordered`` (2), ``dither_floyd_steinberg`` (3), ``halftone`` (2). Not graded:
``from_uint8``, ``unpack_rgba`` (one-line inverses).

- Colours, intensities, HSV and HSL within ``COLOR_ATOL`` = 1e-6 (h in
  degrees, so 1e-6 of a degree); greys have h = 0 and s = 0. ``rgb_to_hsl``
  returns (h, s, l), in that order (not colorsys's h, l, s), and must raise
  ``ValueError`` for a colour outside [0, 1] (HSL's saturation would come out
  above 1 or negative, silently). ``rgb_to_cmyk`` returns (c, m, y, k) with
  full black replacement, k = 1 - max(r, g, b); black is (0, 0, 0, 1), never
  a division by zero. ``lerp_hsv`` cases avoid
  the two conventions the contract leaves open (exactly opposite hues, grey
  endpoints).
- Integer answers exactly: ``nearest_palette`` (int indices), ``to_uint8``
  (uint8), ``pack_rgba`` (uint32 0xRRGGBBAA), ``bayer_matrix`` (int).
  ``to_uint8`` and ``pack_rgba`` must raise ``ValueError`` for a value
  outside [0, 1] (a code would wrap around silently), ``apply_palette`` for
  an index outside [0, K) (a negative one would silently count from the end).
- ``apply_palette``: the looked-up colours within ``COLOR_ATOL``.
- ``median_cut`` is graded by what median cut promises, not by the
  reference's box order or tie rules (:func:`assert_median_cut`): a float
  (m, 3) palette of distinct colours, ``m = min(n, distinct colours of the
  image)``, inside the image's colour range, exactly the image's colours
  when it has at most n, and an image quantized to it (nearest colour) no
  worse than ``MEDIAN_CUT_SLACK`` = 1.5 times the reference palette's mean
  squared error.
- Dithered images are pictures (an :class:`~grader.compare.ImageMismatch`
  shows them): ``dither_ordered`` and ``dither_floyd_steinberg`` must equal
  the reference pixel for pixel (random inputs never sit on a threshold).
  ``halftone`` is graded by what it promises, not by the reference's dot
  order: a 0/1 image of ``cell`` × ``cell`` blocks, each holding
  ``floor(g·cell² + 0.5)`` white dots for its pixel's grey g.
"""

from __future__ import annotations

import numpy as np
import pytest

from grader import hidden
from grader.compare import (
    ImageMismatch,
    Mismatch,
    assert_close,
    assert_equal_int,
    assert_image_close,
    assert_raises,
)
from grader.plugin import public, question
from grader.questions import COLOR_ATOL
from graphics import color as ref

NOTEBOOK = "06_color"
REFERENCE_MODULES = ("graphics.color",)


def _hidden(key: int) -> np.random.Generator:
    """Inputs of hidden cases, drawn from the instructor's secret at grading time."""
    return hidden.rng(NOTEBOOK, key)


def _close(got, expected):
    assert_close(got, expected, atol=COLOR_ATOL)


# --- Achromatic light --------------------------------------------------------------------


@question("intensity_levels", points=1)
@pytest.mark.parametrize(
    "n, i0",
    [
        public(3, 0.25, id="3 from 0.25"),
        pytest.param(2, 0.5, id="two"),
        pytest.param(256, 0.01, id="256 from 0.01"),
        pytest.param(5, 1.0, id="all ones"),
        pytest.param(
            int(_hidden(30).integers(2, 64)), _hidden(31).uniform(0.005, 0.5), id="random"
        ),
    ],
)
def test_intensity_levels(submission, n, i0):
    _close(submission.intensity_levels(n, i0), ref.intensity_levels(n, i0))


@question("gamma_encode", points=1)
@pytest.mark.parametrize(
    "values, gamma",
    [
        public(np.array([0.0, 0.25, 1.0]), 2.0, id="gamma 2"),
        pytest.param(_hidden(0).uniform(0, 1, (4, 5)), 2.2, id="image, 2.2"),
        pytest.param(_hidden(1).uniform(0, 1, (3, 3, 3)), 1.8, id="rgb, 1.8"),
    ],
)
def test_gamma_encode(submission, values, gamma):
    _close(submission.gamma_encode(values, gamma), ref.gamma_encode(values, gamma))


@question("gamma_encode", points=1)
def test_gamma_encode_default(submission):
    values = _hidden(2).uniform(0, 1, 7)
    _close(submission.gamma_encode(values), ref.gamma_encode(values))


@question("gamma_decode", points=1)
@pytest.mark.parametrize(
    "values, gamma",
    [
        public(np.array([0.0, 0.5, 1.0]), 2.0, id="gamma 2"),
        pytest.param(_hidden(3).uniform(0, 1, (4, 5)), 2.2, id="image, 2.2"),
        pytest.param(_hidden(4).uniform(0, 1, 6), 2.6, id="2.6"),
    ],
)
def test_gamma_decode(submission, values, gamma):
    _close(submission.gamma_decode(values, gamma), ref.gamma_decode(values, gamma))


# --- HSV ---------------------------------------------------------------------------------

PRIMARIES = np.array(
    [
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 1.0],
        [1.0, 0.0, 1.0],
    ]
)
GREYS = np.array([[0.0, 0.0, 0.0], [0.3, 0.3, 0.3], [1.0, 1.0, 1.0]])


def _colours(seed: int, n: int) -> np.ndarray:
    """Random saturated-enough colours (no greys, whose hue is a convention)."""
    rgb = _hidden(seed).uniform(0, 1, (n, 3))
    return rgb[np.ptp(rgb, axis=1) > 0.05]


@question("rgb_to_hsv", points=3)
@pytest.mark.parametrize(
    "rgb",
    [
        public(np.array([[1.0, 0.0, 0.0], [0.0, 0.5, 0.5], [0.3, 0.3, 0.3]]), id="red, teal, grey"),
        pytest.param(PRIMARIES, id="primaries and secondaries"),
        pytest.param(GREYS, id="greys"),
        pytest.param(np.array([0.2, 0.4, 0.9]), id="one colour"),
        pytest.param(np.array([[1.0, 0.0, 0.01], [0.9, 0.1, 0.5]]), id="hue near 360"),
        pytest.param(_colours(5, 30), id="random"),
        pytest.param(_colours(6, 40)[:20].reshape(4, 5, 3), id="image"),
    ],
)
def test_rgb_to_hsv(submission, rgb):
    _close(submission.rgb_to_hsv(rgb), ref.rgb_to_hsv(rgb))


@question("hsv_to_rgb", points=3)
@pytest.mark.parametrize(
    "hsv",
    [
        public(np.array([[0.0, 1.0, 1.0], [180.0, 1.0, 0.5], [300.0, 0.5, 1.0]]), id="three hues"),
        pytest.param(
            np.array([[h, 1.0, 1.0] for h in range(0, 360, 60)], dtype=float), id="sector starts"
        ),
        pytest.param(np.array([[30.0, 0.0, 0.7], [200.0, 0.0, 0.0]]), id="no saturation"),
        pytest.param(np.array([359.5, 0.8, 0.6]), id="one colour"),
        pytest.param(
            np.column_stack([_hidden(7).uniform(0, 360, 30), _hidden(8).uniform(0, 1, (30, 2))]),
            id="random",
        ),
    ],
)
def test_hsv_to_rgb(submission, hsv):
    _close(submission.hsv_to_rgb(hsv), ref.hsv_to_rgb(hsv))


@question("rgb_to_hsl", points=2)
@pytest.mark.parametrize(
    "rgb",
    [
        public(
            np.array([[1.0, 0.0, 0.0], [1.0, 1.0, 1.0], [0.0, 0.5, 0.5], [0.4, 0.6, 0.8]]),
            id="red, white, teal, sky",
        ),
        pytest.param(PRIMARIES, id="primaries and secondaries"),
        pytest.param(GREYS, id="greys"),
        pytest.param(np.array([[0.9, 0.8, 0.85], [0.1, 0.0, 0.05]]), id="light and dark pinks"),
        pytest.param(np.array([0.2, 0.4, 0.9]), id="one colour"),
        pytest.param(_colours(46, 30), id="random"),
        pytest.param(_colours(47, 40)[:20].reshape(4, 5, 3), id="image"),
    ],
)
def test_rgb_to_hsl(submission, rgb):
    _close(submission.rgb_to_hsl(rgb), ref.rgb_to_hsl(rgb))


@question("rgb_to_hsl", points=2)
@pytest.mark.parametrize("rgb", [pytest.param(np.array([0.5, 1.5, 0.0]), id="above 1")])
def test_rgb_to_hsl_rejects(submission, rgb):
    assert_raises(submission.rgb_to_hsl, rgb)


@question("rgb_to_cmyk", points=1)
@pytest.mark.parametrize(
    "rgb",
    [
        public(
            np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [0.5, 0.25, 0.5]]),
            id="red, black, white, purple",
        ),
        pytest.param(PRIMARIES, id="primaries and secondaries"),
        pytest.param(GREYS, id="greys"),
        pytest.param(_hidden(48).uniform(0, 1, (30, 3)), id="random"),
        pytest.param(_hidden(49).uniform(0, 1, (3, 4, 3)), id="image"),
    ],
)
def test_rgb_to_cmyk(submission, rgb):
    _close(submission.rgb_to_cmyk(rgb), ref.rgb_to_cmyk(rgb))


@question("lerp_hsv", points=2)
@pytest.mark.parametrize(
    "c0, c1, t",
    [
        public(
            np.array([1.0, 0.0, 0.0]),
            np.array([0.0, 0.0, 1.0]),
            np.array([0.0, 0.5, 1.0]),
            id="red to blue",
        ),
        pytest.param(np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0]), 0.25, id="scalar t"),
        pytest.param(
            np.array([1.0, 0.0, 0.1]),
            np.array([1.0, 0.2, 0.0]),
            np.array([0.3, 0.6]),
            id="across 0 degrees",
        ),
        pytest.param(
            np.array([0.2, 0.8, 0.3]),
            np.array([0.1, 0.3, 0.9]),
            np.linspace(0, 1, 5),
            id="green to blue",
        ),
        pytest.param(
            _colours(9, 12)[:8],
            _colours(10, 12)[:8],
            _hidden(11).uniform(0, 1, 8),
            id="random rows",
        ),
    ],
)
def test_lerp_hsv(submission, c0, c1, t):
    _close(submission.lerp_hsv(c0, c1, t), ref.lerp_hsv(c0, c1, t))


# --- Few colours ------------------------------------------------------------------------


@question("to_gray", points=1)
@pytest.mark.parametrize(
    "rgb",
    [
        public(
            np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 1.0]]), id="red, green, white"
        ),
        pytest.param(np.array([0.0, 0.0, 1.0]), id="blue"),
        pytest.param(_hidden(12).uniform(0, 1, (4, 6, 3)), id="image"),
    ],
)
def test_to_gray(submission, rgb):
    _close(submission.to_gray(rgb), ref.to_gray(rgb))


@question("quantize", points=1)
@pytest.mark.parametrize(
    "image, levels",
    [
        public(np.array([0.1, 0.2, 0.6, 0.9]), 3, id="3 levels"),
        pytest.param(_hidden(13).uniform(0, 1, (5, 5)), 2, id="two levels"),
        pytest.param(_hidden(14).uniform(0, 1, (4, 4, 3)), 5, id="rgb, 5 levels"),
        pytest.param(_hidden(15).uniform(0, 1, 20), 256, id="256 levels"),
    ],
)
def test_quantize(submission, image, levels):
    _close(submission.quantize(image, levels), ref.quantize(image, levels))


PALETTE = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [1.0, 0.0, 0.0], [0.0, 0.4, 0.9]])


@question("nearest_palette", points=2)
@pytest.mark.parametrize(
    "image, palette",
    [
        public(
            np.array([[0.9, 0.1, 0.2], [0.7, 0.8, 0.6], [0.1, 0.2, 0.1]]),
            PALETTE[:3],
            id="three colours",
        ),
        pytest.param(_hidden(16).uniform(0, 1, (5, 4, 3)), PALETTE, id="image"),
        pytest.param(
            _hidden(17).uniform(0, 1, (50, 3)),
            _hidden(18).uniform(0, 1, (16, 3)),
            id="random palette",
        ),
    ],
)
def test_nearest_palette(submission, image, palette):
    assert_equal_int(
        submission.nearest_palette(image, palette), ref.nearest_palette(image, palette)
    )


@question("apply_palette", points=1)
@pytest.mark.parametrize(
    "indices, palette",
    [
        public(np.array([[0, 1], [1, 0]]), PALETTE[:2], id="2 x 2"),
        pytest.param(np.array([3, 0, 2, 2, 1]), PALETTE, id="a row"),
        pytest.param(
            _hidden(40).integers(0, 16, (5, 7)), _hidden(41).uniform(0, 1, (16, 3)), id="random"
        ),
        pytest.param(np.array(2), PALETTE, id="one index"),
    ],
)
def test_apply_palette(submission, indices, palette):
    _close(submission.apply_palette(indices, palette), ref.apply_palette(indices, palette))


@question("apply_palette", points=1)
@pytest.mark.parametrize(
    "indices, palette", [pytest.param(np.array([0, -1, 2]), PALETTE, id="negative index")]
)
def test_apply_palette_rejects(submission, indices, palette):
    assert_raises(submission.apply_palette, indices, palette)


MEDIAN_CUT_SLACK = 1.5


def _quantization_error(image: np.ndarray, palette: np.ndarray) -> float:
    pixels = image.reshape(-1, 3)
    return float(np.mean(((pixels - palette[ref.nearest_palette(pixels, palette)]) ** 2).sum(1)))


def assert_median_cut(got, expected, image, n):
    """What a median-cut palette promises, whatever its box order and tie rules."""
    __tracebackhide__ = True
    pixels = np.asarray(image, dtype=float).reshape(-1, 3)
    distinct = np.unique(pixels, axis=0)
    m = min(n, len(distinct))
    # Type, float dtype, shape (m, 3) and finiteness; the values are checked below.
    assert_close(got, expected, atol=np.inf, shape=(m, 3))
    if len(np.unique(got, axis=0)) < m:
        raise Mismatch(
            f"expected {m} distinct colours, got a repeated one", expected=expected, got=got
        )
    low, high = pixels.min(axis=0), pixels.max(axis=0)
    outside = np.flatnonzero(np.any((got < low - 1e-12) | (got > high + 1e-12), axis=1))
    if len(outside):
        k = int(outside[0])
        raise Mismatch(
            f"colour {k}, {np.round(got[k], 4).tolist()}, lies outside the image's colour range "
            f"{np.round(low, 4).tolist()} .. {np.round(high, 4).tolist()}",
            expected=expected,
            got=got,
        )
    if len(distinct) <= n:
        missing = [c for c in distinct if not np.any(np.all(np.abs(got - c) <= 1e-9, axis=1))]
        if missing:
            raise Mismatch(
                f"the image has only {len(distinct)} colours, which must be the palette; "
                f"{np.round(missing[0], 4).tolist()} is missing",
                expected=expected,
                got=got,
            )
        return
    error, best = _quantization_error(pixels, got), _quantization_error(pixels, expected)
    if error > MEDIAN_CUT_SLACK * best + 1e-12:
        raise Mismatch(
            f"the image quantized to this palette has a mean squared error of {error:.4g}, "
            f"more than {MEDIAN_CUT_SLACK} times median cut's {best:.4g}",
            expected=expected,
            got=got,
        )


def _clusters(seed: int, k: int, count: int) -> np.ndarray:
    """Pixels around k random colours, shuffled: an image with k colour clusters."""
    rng = _hidden(seed)
    centres = rng.uniform(0.1, 0.9, (k, 3))
    pixels = centres[rng.integers(0, k, count)] + rng.normal(0, 0.04, (count, 3))
    return np.clip(pixels, 0.0, 1.0)


@question("median_cut", points=2)
@pytest.mark.parametrize(
    "image, n",
    [
        public(
            np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.9, 1.0, 1.0], [1.0, 1.0, 1.0]]),
            2,
            id="two pairs",
        ),
        pytest.param(PALETTE[[0, 1, 1, 2, 3, 3, 3]], 8, id="fewer colours than n"),
        pytest.param(np.full((3, 3, 3), 0.25), 4, id="one colour"),
        pytest.param(_hidden(42).uniform(0, 1, (6, 6, 3)), 1, id="n = 1"),
        pytest.param(_clusters(43, 5, 400), 5, id="5 clusters"),
        pytest.param(_hidden(44).uniform(0, 1, (16, 12, 3)), 16, id="random image"),
        pytest.param(_clusters(45, 12, 600).reshape(20, 30, 3), 7, id="12 clusters, 7 colours"),
    ],
)
def test_median_cut(submission, image, n):
    assert_median_cut(submission.median_cut(image, n), ref.median_cut(image, n), image, n)


@question("to_uint8", points=1)
@pytest.mark.parametrize(
    "rgb",
    [
        public(np.array([0.0, 0.5, 1.0]), id="0, 0.5, 1"),
        pytest.param(_hidden(19).uniform(0, 1, (4, 4, 3)), id="image"),
        pytest.param(np.array([0.1 / 255, 254.6 / 255, 1.4 / 255]), id="rounding"),
    ],
)
def test_to_uint8(submission, rgb):
    got, expected = submission.to_uint8(rgb), ref.to_uint8(rgb)
    assert_equal_int(got, expected)
    if got.dtype != np.uint8:
        raise Mismatch(f"expected dtype uint8, got {got.dtype}", expected=expected, got=got)


@question("to_uint8", points=1)
@pytest.mark.parametrize("rgb", [pytest.param(np.array([0.5, 1.2, 0.0]), id="above 1")])
def test_to_uint8_rejects(submission, rgb):
    assert_raises(submission.to_uint8, rgb)


@question("pack_rgba", points=1)
@pytest.mark.parametrize(
    "rgba",
    [
        public(np.array([1.0, 0.5, 0.0, 1.0]), id="orange"),
        pytest.param(np.array([[0.0, 0.0, 0.0, 0.0], [0.2, 0.4, 0.6, 0.8]]), id="two"),
        pytest.param(_hidden(20).uniform(0, 1, (3, 5, 4)), id="image"),
    ],
)
def test_pack_rgba(submission, rgba):
    assert_equal_int(submission.pack_rgba(rgba), ref.pack_rgba(rgba))


@question("pack_rgba", points=1)
@pytest.mark.parametrize("rgba", [pytest.param(np.array([0.2, -0.1, 0.4, 1.0]), id="below 0")])
def test_pack_rgba_rejects(submission, rgba):
    assert_raises(submission.pack_rgba, rgba)


@question("alpha_over", points=2)
@pytest.mark.parametrize(
    "src, dst",
    [
        public(
            np.array([1.0, 0.0, 0.0, 0.5]),
            np.array([0.0, 0.0, 1.0, 1.0]),
            id="half over opaque",
        ),
        pytest.param(
            np.array([0.2, 0.9, 0.1, 1.0]), np.array([0.0, 0.0, 1.0, 0.3]), id="opaque source"
        ),
        pytest.param(
            np.array([0.2, 0.9, 0.1, 0.4]), np.array([0.7, 0.1, 0.5, 0.6]), id="both translucent"
        ),
        pytest.param(
            np.array([0.2, 0.9, 0.1, 0.0]), np.array([0.7, 0.1, 0.5, 0.0]), id="both transparent"
        ),
        pytest.param(
            _hidden(21).uniform(0, 1, (4, 4, 4)),
            _hidden(22).uniform(0, 1, (4, 4, 4)),
            id="random images",
        ),
    ],
)
def test_alpha_over(submission, src, dst):
    _close(submission.alpha_over(src, dst), ref.alpha_over(src, dst))


# --- Dithering and halftones --------------------------------------------------------------


@question("bayer_matrix", points=2)
@pytest.mark.parametrize(
    "n",
    [
        public(2, id="2"),
        public(4, id="4"),
        pytest.param(1, id="1"),
        pytest.param(8, id="8"),
    ],
)
def test_bayer_matrix(submission, n):
    assert_equal_int(submission.bayer_matrix(n), ref.bayer_matrix(n), shape=(n, n))


def _ramp(height: int, width: int) -> np.ndarray:
    return np.tile(np.linspace(0.0, 1.0, width), (height, 1))


def _picture(got, expected):
    assert_image_close(got, expected, atol=1e-9)


@question("dither_ordered", points=2)
@pytest.mark.parametrize(
    "gray, levels, n",
    [
        public(np.full((2, 4), 0.5), 2, 4, id="half grey"),
        pytest.param(np.full((4, 4), 5 / 16), 2, 4, id="5 of 16"),
        pytest.param(_ramp(8, 32), 2, 4, id="ramp"),
        pytest.param(_hidden(23).uniform(0, 1, (12, 10)), 2, 8, id="random, 8x8"),
        pytest.param(_hidden(24).uniform(0, 1, (9, 7)), 4, 2, id="random, 4 levels"),
    ],
)
def test_dither_ordered(submission, gray, levels, n):
    _picture(submission.dither_ordered(gray, levels, n), ref.dither_ordered(gray, levels, n))


@question("dither_floyd_steinberg", points=3)
@pytest.mark.parametrize(
    "gray, levels",
    [
        public(np.full((2, 4), 0.5), 2, id="half grey"),
        pytest.param(_ramp(6, 24) * 0.98 + 0.01, 2, id="ramp"),
        pytest.param(_hidden(25).uniform(0, 1, (10, 12)), 2, id="random"),
        pytest.param(_hidden(26).uniform(0, 1, (8, 9)), 3, id="random, 3 levels"),
        pytest.param(np.full((1, 7), 0.3), 2, id="one row"),
    ],
)
def test_dither_floyd_steinberg(submission, gray, levels):
    _picture(
        submission.dither_floyd_steinberg(gray, levels), ref.dither_floyd_steinberg(gray, levels)
    )


def _halftone_counts(image: np.ndarray, cell: int) -> np.ndarray:
    h, w = image.shape[0] // cell, image.shape[1] // cell
    return image.reshape(h, cell, w, cell).sum(axis=(1, 3))


def assert_halftone(got, expected, gray, cell):
    """A 0/1 image with the right number of white dots in each cell (any dot order)."""
    # Type, float dtype, shape and finiteness only; the values are checked below.
    assert_image_close(got, expected, atol=np.inf)
    values = np.unique(got)
    if not np.all(np.isin(values, [0.0, 1.0])):
        raise ImageMismatch(
            f"expected only 0.0 and 1.0, got also {values[~np.isin(values, [0.0, 1.0])][0]:g}",
            expected=expected,
            got=got,
        )
    want = _halftone_counts(expected, cell)
    have = _halftone_counts(got, cell)
    wrong = np.argwhere(want != have)
    if len(wrong):
        y, x = (int(v) for v in wrong[0])
        raise ImageMismatch(
            f"cell [y, x] = [{y}, {x}] (grey {gray[y, x]:.4g}): expected {int(want[y, x])} "
            f"white dots, got {int(have[y, x])} ({len(wrong)} of {want.size} cells wrong)",
            expected=expected,
            got=got,
        )


@question("halftone", points=2)
@pytest.mark.parametrize(
    "gray, cell",
    [
        public(np.array([[0.0, 1.0 / 9.0, 5.0 / 9.0]]), 3, id="three greys"),
        pytest.param(np.array([[1.0, 0.5], [0.25, 0.75]]), 2, id="2x2 cells"),
        pytest.param(_hidden(27).uniform(0, 1, (5, 6)), 3, id="random"),
        pytest.param(_hidden(28).uniform(0, 1, (4, 3)), 4, id="random, 4x4 cells"),
    ],
)
def test_halftone(submission, gray, cell):
    assert_halftone(submission.halftone(gray, cell), ref.halftone(gray, cell), gray, cell)
