"""Tests of graphics.color against colorsys, Pillow and hand-derived values."""

from __future__ import annotations

import colorsys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from PIL import Image

from graphics import color

unit = st.floats(0.0, 1.0, allow_nan=False)
rgb_arrays = arrays(np.float64, st.tuples(st.integers(1, 20), st.just(3)), elements=unit)


def hue_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance between hues in degrees on the circle (360 - eps is close to 0)."""
    d = np.abs(np.asarray(a) - np.asarray(b)) % 360.0
    return np.minimum(d, 360.0 - d)


def colorsys_hsv(rgb: np.ndarray) -> np.ndarray:
    return np.array([colorsys.rgb_to_hsv(*c) for c in rgb]) * [360.0, 1.0, 1.0]


# --- achromatic light ---------------------------------------------------------


def test_intensity_levels_have_equal_ratios_from_i0_to_one():
    levels = color.intensity_levels(6, 0.02)
    ratios = levels[1:] / levels[:-1]
    np.testing.assert_allclose(ratios, ratios[0], rtol=1e-12)
    np.testing.assert_allclose(ratios[0], (1 / 0.02) ** (1 / 5), rtol=1e-12)
    assert levels[0] == pytest.approx(0.02, rel=1e-12)
    assert levels[-1] == 1.0


def test_intensity_levels_rejects_one_level_and_zero_i0():
    with pytest.raises(ValueError, match=r"n must be an integer in \[2, inf\); got 1"):
        color.intensity_levels(1, 0.1)
    with pytest.raises(ValueError, match=r"i0 must be a number in \(0, 1\]; got 0.0"):
        color.intensity_levels(4, 0.0)


def test_gamma_encode_is_the_root_and_decode_inverts_it():
    x = np.random.default_rng(0).random(50)
    np.testing.assert_allclose(color.gamma_encode(x), x ** (1 / 2.2), rtol=1e-12)
    np.testing.assert_allclose(color.gamma_decode(color.gamma_encode(x, 1.8), 1.8), x, atol=1e-12)
    assert color.gamma_encode(0.5) > 0.5


def test_gamma_rejects_values_outside_unit_interval_and_bad_gamma():
    with pytest.raises(ValueError, match=r"linear must lie in \[0, 1\]; got 1.5"):
        color.gamma_encode([0.2, 1.5])
    with pytest.raises(ValueError, match=r"gamma must be a number in \(0, inf\); got 0.0"):
        color.gamma_decode([0.2], gamma=0)


def test_srgb_encode_is_linear_near_black_and_an_offset_power_above():
    low = np.linspace(0.0, 0.0031308, 7)
    np.testing.assert_allclose(color.srgb_encode(low), 12.92 * low, atol=1e-15)
    high = np.linspace(0.01, 1.0, 50)
    np.testing.assert_allclose(
        color.srgb_encode(high), 1.055 * high ** (1 / 2.4) - 0.055, atol=1e-15
    )
    # The two pieces meet: the curve is continuous at the knee.
    knee = 0.0031308
    assert 12.92 * knee == pytest.approx(1.055 * knee ** (1 / 2.4) - 0.055, abs=1e-7)


def test_srgb_decode_inverts_encode_and_8_bit_codes_round_trip():
    x = np.linspace(0.0, 1.0, 1001)
    np.testing.assert_allclose(color.srgb_decode(color.srgb_encode(x)), x, atol=1e-12)
    codes = np.arange(256) / 255.0
    np.testing.assert_array_equal(
        color.to_uint8(color.srgb_encode(color.srgb_decode(codes))), np.arange(256)
    )


def test_srgb_curve_stays_near_the_pure_power_of_1_over_2_2():
    x = np.linspace(0.0, 1.0, 10001)
    gap = np.abs(color.srgb_encode(x) - color.gamma_encode(x, 2.2))
    assert 0.03 < gap.max() < 0.034
    # Near black they part: the straight segment has slope 12.92, the power an infinite one.
    assert color.srgb_encode(1e-4) == pytest.approx(12.92e-4)
    assert color.gamma_encode(1e-4, 2.2) > 10 * color.srgb_encode(1e-4)


def test_srgb_rejects_values_outside_unit_interval():
    with pytest.raises(ValueError, match=r"linear must lie in \[0, 1\]; got -0.1"):
        color.srgb_encode([0.5, -0.1])
    with pytest.raises(ValueError, match=r"encoded must lie in \[0, 1\]; got 1.5"):
        color.srgb_decode(1.5)


# --- HSV ------------------------------------------------------------------------


def test_rgb_to_hsv_agrees_with_colorsys_on_random_colours():
    rgb = np.random.default_rng(0).random((500, 3))
    ours = color.rgb_to_hsv(rgb)
    theirs = colorsys_hsv(rgb)
    assert np.max(hue_distance(ours[:, 0], theirs[:, 0])) < 1e-9
    np.testing.assert_allclose(ours[:, 1:], theirs[:, 1:], atol=1e-12)


SPECIAL = [
    (0.0, 0.0, 0.0),  # black
    (1.0, 1.0, 1.0),  # white
    (0.4, 0.4, 0.4),  # grey
    (1.0, 0.0, 0.0),
    (1.0, 1.0, 0.0),  # red and green tie for max
    (0.0, 1.0, 1.0),  # green and blue tie
    (1.0, 0.0, 1.0),  # red and blue tie
    (0.0, 0.0, 1.0),
    (1.0, 0.0, 1e-9),  # hue just below 360
    (0.9, 0.2, 0.3),  # the lecture's h < 0 branch, wrapped by + 360
    (0.1, 0.5, 0.5),
    (0.0, 1e-300, 0.0),  # tiny but not black
]


@pytest.mark.parametrize("rgb", SPECIAL)
def test_rgb_to_hsv_agrees_with_colorsys_on_special_colours(rgb):
    ours = color.rgb_to_hsv(rgb)
    theirs = colorsys_hsv(np.array([rgb]))[0]
    assert hue_distance(ours[0], theirs[0]) < 1e-6
    np.testing.assert_allclose(ours[1:], theirs[1:], atol=1e-12)


def test_rgb_to_hsv_gives_grey_and_black_zero_hue_and_saturation():
    hsv = color.rgb_to_hsv([[0.0, 0.0, 0.0], [0.7, 0.7, 0.7], [1.0, 1.0, 1.0]])
    np.testing.assert_array_equal(hsv, [[0, 0, 0], [0, 0, 0.7], [0, 0, 1]])


def test_rgb_to_hsv_hue_stays_below_360_near_the_wrap():
    # (g - b) / delta * 60 = -6e-16, and -6e-16 + 360 rounds to 360.0.
    hsv = color.rgb_to_hsv([[1.0, 0.0, 1e-17], [1.0, 0.0, 1e-3]])
    assert np.all(hsv[:, 0] < 360.0)
    assert hsv[0, 0] == 0.0
    assert hsv[1, 0] == pytest.approx(360.0 - 0.06, abs=1e-9)


def test_rgb_to_hsv_keeps_leading_shape():
    rgb = np.random.default_rng(0).random((4, 5, 3))
    hsv = color.rgb_to_hsv(rgb)
    assert hsv.shape == (4, 5, 3)
    np.testing.assert_array_equal(hsv[2, 3], color.rgb_to_hsv(rgb[2, 3]))
    assert color.rgb_to_hsv(np.zeros((0, 3))).shape == (0, 3)


def test_rgb_to_hsv_works_across_chunk_boundaries():
    rgb = np.random.default_rng(0).random((70_000, 3))
    hsv = color.rgb_to_hsv(rgb)
    idx = [0, 32_767, 32_768, 65_535, 65_536, 69_999]
    theirs = colorsys_hsv(rgb[idx])
    assert np.max(hue_distance(hsv[idx, 0], theirs[:, 0])) < 1e-9
    np.testing.assert_allclose(hsv[idx, 1:], theirs[:, 1:], atol=1e-12)


def test_hsv_to_rgb_agrees_with_colorsys_on_random_colours():
    rng = np.random.default_rng(0)
    hsv = np.column_stack([rng.uniform(0, 360, 500), rng.random(500), rng.random(500)])
    theirs = np.array([colorsys.hsv_to_rgb(h / 360.0, s, v) for h, s, v in hsv])
    np.testing.assert_allclose(color.hsv_to_rgb(hsv), theirs, atol=1e-12)


@pytest.mark.parametrize(
    ("hsv", "rgb"),
    [
        ((0.0, 1.0, 1.0), (1.0, 0.0, 0.0)),
        ((60.0, 1.0, 1.0), (1.0, 1.0, 0.0)),
        ((120.0, 1.0, 1.0), (0.0, 1.0, 0.0)),
        ((240.0, 1.0, 0.5), (0.0, 0.0, 0.5)),
        ((300.0, 1.0, 1.0), (1.0, 0.0, 1.0)),
        ((359.999999, 1.0, 1.0), (1.0, 0.0, 1e-8 / 60 * 100)),
        ((77.0, 0.0, 0.3), (0.3, 0.3, 0.3)),
        ((200.0, 0.8, 0.0), (0.0, 0.0, 0.0)),
    ],
)
def test_hsv_to_rgb_hand_values(hsv, rgb):
    np.testing.assert_allclose(color.hsv_to_rgb(hsv), rgb, atol=1e-9)


def test_hsv_to_rgb_accepts_360_as_zero():
    np.testing.assert_array_equal(
        color.hsv_to_rgb([360.0, 0.6, 0.9]), color.hsv_to_rgb([0.0, 0.6, 0.9])
    )


@settings(deadline=None, max_examples=50)
@given(rgb_arrays)
def test_hsv_round_trip_returns_the_colour(rgb):
    np.testing.assert_allclose(color.hsv_to_rgb(color.rgb_to_hsv(rgb)), rgb, atol=1e-12)


@settings(deadline=None, max_examples=50)
@given(rgb_arrays)
def test_rgb_to_hsv_lies_in_its_ranges(rgb):
    hsv = color.rgb_to_hsv(rgb)
    assert np.all((hsv[:, 0] >= 0) & (hsv[:, 0] < 360))
    assert np.all((hsv[:, 1:] >= 0) & (hsv[:, 1:] <= 1))


def test_rgb_to_hsv_rejects_out_of_range_and_wrong_shape():
    with pytest.raises(ValueError, match=r"rgb must lie in \[0, 1\]; got -0.1"):
        color.rgb_to_hsv([0.5, -0.1, 0.2])
    with pytest.raises(ValueError, match=r"rgb must have shape \(\.\.\., 3\); got \(2, 4\)"):
        color.rgb_to_hsv(np.zeros((2, 4)))
    with pytest.raises(ValueError, match="rgb must be finite"):
        color.rgb_to_hsv([np.nan, 0.0, 0.0])


def test_hsv_to_rgb_rejects_bad_hue_saturation_and_shape():
    with pytest.raises(ValueError, match=r"hue\) must lie in \[0, 360\]; got 361"):
        color.hsv_to_rgb([361.0, 0.5, 0.5])
    with pytest.raises(ValueError, match=r"hue\) must lie in \[0, 360\]; got -1"):
        color.hsv_to_rgb([-1.0, 0.5, 0.5])
    with pytest.raises(ValueError, match=r"value\) must lie in \[0, 1\]; got 1.2"):
        color.hsv_to_rgb([10.0, 1.2, 0.5])
    with pytest.raises(ValueError, match=r"hsv must have shape \(\.\.\., 3\); got \(2,\)"):
        color.hsv_to_rgb([10.0, 0.5])


# --- HSL ------------------------------------------------------------------------


def colorsys_hsl(rgb: np.ndarray) -> np.ndarray:
    """colorsys.rgb_to_hls reordered to (h, s, l), h in degrees."""
    hls = np.array([colorsys.rgb_to_hls(*c) for c in rgb])
    return hls[:, [0, 2, 1]] * [360.0, 1.0, 1.0]


def test_rgb_to_hsl_agrees_with_colorsys_on_random_colours():
    rgb = np.random.default_rng(0).random((500, 3))
    got = color.rgb_to_hsl(rgb)
    expected = colorsys_hsl(rgb)
    assert np.all(hue_distance(got[:, 0], expected[:, 0]) < 1e-9)
    np.testing.assert_allclose(got[:, 1:], expected[:, 1:], atol=1e-12)


@pytest.mark.parametrize(
    "rgb",
    [
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 1.0],
        [1.0, 0.0, 1.0],
        [0.5, 0.5, 0.5],
        [0.0, 0.0, 0.0],
        [1.0, 1.0, 1.0],
        [1.0, 0.5, 0.5],
        [0.1, 0.0, 0.05],
        [0.95, 1.0, 0.9],
    ],
)
def test_rgb_to_hsl_agrees_with_colorsys_on_special_colours(rgb):
    got = color.rgb_to_hsl(rgb)
    np.testing.assert_allclose(got, colorsys_hsl(np.array([rgb]))[0], atol=1e-12)


def test_hsl_shares_the_hue_of_hsv_but_not_its_value():
    rgb = np.random.default_rng(2).random((200, 3))
    hsl, hsv = color.rgb_to_hsl(rgb), color.rgb_to_hsv(rgb)
    np.testing.assert_array_equal(hsl[:, 0], hsv[:, 0])
    np.testing.assert_allclose(hsl[:, 2], (rgb.max(axis=1) + rgb.min(axis=1)) / 2, atol=1e-15)
    # Pure red: V = 1 in HSV, L = 0.5 in HSL; white has both at 1.
    assert color.rgb_to_hsv([1.0, 0.0, 0.0])[2] == 1.0
    assert color.rgb_to_hsl([1.0, 0.0, 0.0]).tolist() == [0.0, 1.0, 0.5]
    assert color.rgb_to_hsl([1.0, 1.0, 1.0]).tolist() == [0.0, 0.0, 1.0]


@settings(max_examples=200, deadline=None)
@given(rgb_arrays)
def test_rgb_to_hsl_lies_in_its_ranges(rgb):
    hsl = color.rgb_to_hsl(rgb)
    assert np.all((hsl[:, 0] >= 0) & (hsl[:, 0] < 360))
    assert np.all((hsl[:, 1:] >= 0) & (hsl[:, 1:] <= 1))


def test_rgb_to_hsl_keeps_leading_shape_and_rejects_bad_input():
    assert color.rgb_to_hsl(np.zeros((2, 4, 3))).shape == (2, 4, 3)
    with pytest.raises(ValueError, match=r"rgb must have shape \(\.\.\., 3\); got \(2, 2\)"):
        color.rgb_to_hsl(np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r"rgb must lie in \[0, 1\]; got 2"):
        color.rgb_to_hsl([0.0, 2.0, 0.0])


# --- CMYK -----------------------------------------------------------------------


def test_rgb_to_cmyk_prints_the_same_colour():
    rgb = np.random.default_rng(3).random((300, 3))
    cmyk = color.rgb_to_cmyk(rgb)
    printed = (1.0 - cmyk[:, :3]) * (1.0 - cmyk[:, 3:])
    np.testing.assert_allclose(printed, rgb, atol=1e-12)
    assert np.all((cmyk >= 0.0) & (cmyk <= 1.0))
    # Full black replacement: one coloured ink is always 0.
    np.testing.assert_allclose(cmyk[:, :3].min(axis=1), 0.0, atol=1e-15)


def test_rgb_to_cmyk_black_white_and_greys():
    np.testing.assert_array_equal(color.rgb_to_cmyk([0.0, 0.0, 0.0]), [0.0, 0.0, 0.0, 1.0])
    np.testing.assert_array_equal(color.rgb_to_cmyk([1.0, 1.0, 1.0]), [0.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(color.rgb_to_cmyk([0.3, 0.3, 0.3]), [0.0, 0.0, 0.0, 0.7])
    assert color.rgb_to_cmyk(np.zeros((2, 5, 3))).shape == (2, 5, 4)


def test_rgb_to_cmyk_rejects_bad_input():
    with pytest.raises(ValueError, match=r"rgb must have shape \(\.\.\., 3\); got \(4,\)"):
        color.rgb_to_cmyk([0.1, 0.2, 0.3, 0.4])
    with pytest.raises(ValueError, match=r"rgb must lie in \[0, 1\]; got -0.5"):
        color.rgb_to_cmyk([0.1, -0.5, 0.3])


# --- lerp_hsv ---------------------------------------------------------------------


def test_lerp_hsv_takes_the_short_way_through_zero():
    c0 = color.hsv_to_rgb([350.0, 1.0, 1.0])
    c1 = color.hsv_to_rgb([10.0, 1.0, 1.0])
    t = np.linspace(0.0, 1.0, 11)
    hues = color.rgb_to_hsv(color.lerp_hsv(c0, c1, t))[:, 0]
    expected = (350.0 + 20.0 * t) % 360.0
    assert np.max(hue_distance(hues, expected)) < 1e-9
    assert hue_distance(hues[5], 0.0) < 1e-9
    assert np.all(hue_distance(hues, 0.0) <= 10.0 + 1e-9)  # never near 180


def test_lerp_hsv_returns_endpoints_and_interpolates_value_linearly():
    c0, c1 = [0.2, 0.1, 0.1], [0.1, 0.1, 0.8]
    out = color.lerp_hsv(c0, c1, [0.0, 0.5, 1.0])
    np.testing.assert_allclose(out[0], c0, atol=1e-12)
    np.testing.assert_allclose(out[2], c1, atol=1e-12)
    assert color.rgb_to_hsv(out[1])[2] == pytest.approx((0.2 + 0.8) / 2, abs=1e-12)


def test_lerp_hsv_broadcasts_colours_against_t():
    c0 = np.random.default_rng(0).random((4, 3))
    out = color.lerp_hsv(c0, [1.0, 1.0, 0.0], np.linspace(0, 1, 4))
    assert out.shape == (4, 3)
    assert color.lerp_hsv(c0, c0, 0.3).shape == (4, 3)
    assert color.lerp_hsv([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], np.zeros((2, 5))).shape == (2, 5, 3)


def test_lerp_hsv_from_grey_keeps_the_other_hue():
    out = color.lerp_hsv([0.5, 0.5, 0.5], [0.0, 0.0, 1.0], np.linspace(0.1, 1.0, 5))
    hsv = color.rgb_to_hsv(out)
    np.testing.assert_allclose(hsv[:, 0], 240.0, atol=1e-9)


def test_lerp_hsv_rejects_t_outside_unit_interval_and_non_broadcasting():
    with pytest.raises(ValueError, match=r"t must lie in \[0, 1\]; got 1.5"):
        color.lerp_hsv([1, 0, 0], [0, 0, 1], 1.5)
    with pytest.raises(ValueError, match="c0, c1 and t must broadcast"):
        color.lerp_hsv(np.zeros((2, 3)), np.zeros((3, 3)), 0.5)


# --- few colours -------------------------------------------------------------------


def test_to_gray_is_luma_with_rec709_weights_on_the_encoded_values():
    rgb = np.random.default_rng(0).random((10, 3))
    expected = 0.2126 * rgb[:, 0] + 0.7152 * rgb[:, 1] + 0.0722 * rgb[:, 2]
    np.testing.assert_allclose(color.to_gray(rgb), expected, atol=1e-15)
    assert color.to_gray([1.0, 1.0, 1.0]) == 1.0


def test_luminance_uses_the_same_weights_on_linear_values():
    rgb = np.random.default_rng(1).random((4, 5, 3))
    np.testing.assert_allclose(color.luminance(rgb), color.to_gray(rgb), atol=1e-15)
    assert color.luminance(np.ones((2, 3))).tolist() == [1.0, 1.0]


def test_luma_and_encoded_luminance_agree_on_greys_and_part_on_blue():
    greys = np.repeat(np.linspace(0, 1, 11)[:, None], 3, axis=1)
    encoded_luminance = color.srgb_encode(color.luminance(color.srgb_decode(greys)))
    np.testing.assert_allclose(encoded_luminance, color.to_gray(greys), atol=1e-12)
    blue = np.array([0.0, 0.0, 1.0])
    assert color.to_gray(blue) == pytest.approx(0.0722)
    assert color.srgb_encode(color.luminance(blue)) == pytest.approx(0.2979, abs=1e-4)


def test_luminance_rejects_wrong_last_dimension_and_encoded_range():
    with pytest.raises(ValueError, match=r"rgb must have shape \(\.\.\., 3\); got \(3, 4\)"):
        color.luminance(np.zeros((3, 4)))
    with pytest.raises(ValueError, match=r"rgb must lie in \[0, 1\]"):
        color.luminance([0.0, 1.2, 0.0])


def test_to_gray_rejects_wrong_last_dimension():
    with pytest.raises(ValueError, match=r"rgb must have shape \(\.\.\., 3\); got \(4, 2\)"):
        color.to_gray(np.zeros((4, 2)))


def test_quantize_gives_only_the_allowed_levels_and_the_nearest_one():
    x = np.random.default_rng(0).random((30, 30))
    q = color.quantize(x, 5)
    assert set(np.unique(q)) <= {0.0, 0.25, 0.5, 0.75, 1.0}
    assert np.max(np.abs(q - x)) <= 0.125 + 1e-12


def test_quantize_rejects_fewer_than_two_levels():
    with pytest.raises(ValueError, match=r"levels must be an integer in \[2, inf\); got 1"):
        color.quantize([0.5], 1)


def test_nearest_palette_matches_brute_force():
    rng = np.random.default_rng(0)
    image, palette = rng.random((20, 30, 3)), rng.random((17, 3))
    distances = np.linalg.norm(image[:, :, None, :] - palette, axis=-1)
    indices = color.nearest_palette(image, palette)
    assert indices.dtype == np.int64 and indices.shape == (20, 30)
    np.testing.assert_array_equal(indices, np.argmin(distances, axis=-1))


def test_nearest_palette_breaks_ties_to_the_lower_index():
    palette = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
    assert color.nearest_palette([0.5, 0.0, 0.0], palette) == 0


def test_nearest_palette_then_apply_palette_reproduces_palette_images():
    rng = np.random.default_rng(0)
    palette = rng.random((8, 3))
    indices = rng.integers(0, 8, (16, 16))
    image = color.apply_palette(indices, palette)
    np.testing.assert_array_equal(image, palette[indices])
    np.testing.assert_array_equal(color.nearest_palette(image, palette), indices)


def test_apply_palette_rejects_float_and_out_of_range_indices():
    with pytest.raises(ValueError, match="indices must be an array of integers; got dtype float64"):
        color.apply_palette([0.5], [[0, 0, 0]])
    with pytest.raises(ValueError, match=r"indices must lie in \[0, 1\]; got 2"):
        color.apply_palette([0, 2], [[0, 0, 0], [1, 1, 1]])


def test_nearest_palette_rejects_channel_mismatch():
    with pytest.raises(ValueError, match=r"image must have shape \(\.\.\., 3\); got \(2, 4\)"):
        color.nearest_palette(np.zeros((2, 4)), np.zeros((2, 3)))


def test_median_cut_with_one_colour_is_the_mean():
    image = np.random.default_rng(0).random((10, 10, 3))
    np.testing.assert_allclose(color.median_cut(image, 1), [image.reshape(-1, 3).mean(0)])


def test_median_cut_finds_separated_clusters():
    rng = np.random.default_rng(0)
    centres = np.array([[0.1, 0.1, 0.1], [0.9, 0.1, 0.1], [0.1, 0.9, 0.1], [0.9, 0.9, 0.1]])
    pixels = np.concatenate([c + rng.uniform(-0.02, 0.02, (64, 3)) for c in centres])
    palette = color.median_cut(pixels, 4)
    assert palette.shape == (4, 3)
    matched = np.sort(color.nearest_palette(centres, palette))
    np.testing.assert_array_equal(matched, [0, 1, 2, 3])
    for c in centres:
        assert np.min(np.linalg.norm(palette - c, axis=1)) < 0.01


def test_median_cut_splits_the_widest_box_at_its_median():
    # Red spans 0..1 (widest); the first split is at the median of red.
    pixels = np.array([[0.0, 0.0, 0.0], [0.2, 0.1, 0.0], [0.6, 0.1, 0.0], [1.0, 0.0, 0.0]])
    np.testing.assert_allclose(color.median_cut(pixels, 2), [[0.1, 0.05, 0.0], [0.8, 0.05, 0.0]])


def test_median_cut_returns_fewer_colours_when_the_image_has_fewer():
    image = np.array([[0.0, 0.0, 0.0]] * 5 + [[1.0, 0.5, 0.0]] * 3)
    palette = color.median_cut(image, 4)
    assert palette.shape == (2, 3)
    assert {tuple(c) for c in palette} == {(0.0, 0.0, 0.0), (1.0, 0.5, 0.0)}


# --- true colour and alpha --------------------------------------------------------------


def test_uint8_round_trip_of_every_code():
    codes = np.arange(256, dtype=np.uint8)
    np.testing.assert_array_equal(color.to_uint8(color.from_uint8(codes)), codes)


def test_to_uint8_rounds_to_nearest():
    x = np.array([0.49, 0.51, 254.4, 254.6]) / 255.0
    np.testing.assert_array_equal(color.to_uint8(x), [0, 1, 254, 255])
    assert color.to_uint8(np.zeros(2)).dtype == np.uint8


def test_from_uint8_rejects_floats_and_out_of_range():
    with pytest.raises(ValueError, match="rgb8 must be an array of integers; got dtype float64"):
        color.from_uint8([0.5])
    with pytest.raises(ValueError, match=r"rgb8 must lie in \[0, 255\]; got 256"):
        color.from_uint8([256])


def test_pack_rgba_puts_red_in_the_high_byte():
    rgba = color.from_uint8(np.array([0x12, 0x34, 0x56, 0x78]))
    packed = color.pack_rgba(rgba)
    assert packed.dtype == np.uint32
    assert int(packed) == int.from_bytes(bytes([0x12, 0x34, 0x56, 0x78]), "big")


def test_unpack_rgba_inverts_pack_rgba():
    rng = np.random.default_rng(0)
    rgba = color.from_uint8(rng.integers(0, 256, (5, 7, 4)))
    packed = color.pack_rgba(rgba)
    assert packed.shape == (5, 7)
    np.testing.assert_array_equal(color.unpack_rgba(packed), rgba)


def test_unpack_rgba_rejects_negative_words():
    with pytest.raises(ValueError, match=r"packed must lie in \[0, 4294967295\]; got -1"):
        color.unpack_rgba([-1])


def test_alpha_over_limits():
    src, dst = [0.2, 0.4, 0.6, 1.0], [0.9, 0.1, 0.3, 0.7]
    np.testing.assert_allclose(color.alpha_over(src, dst), src)
    clear = [0.2, 0.4, 0.6, 0.0]
    np.testing.assert_allclose(color.alpha_over(clear, dst), dst)
    np.testing.assert_array_equal(color.alpha_over(clear, clear), [0.0, 0.0, 0.0, 0.0])


def test_alpha_over_agrees_with_pillow_alpha_composite():
    rng = np.random.default_rng(0)
    src8 = rng.integers(0, 256, (8, 8, 4), dtype=np.uint8)
    dst8 = rng.integers(0, 256, (8, 8, 4), dtype=np.uint8)
    theirs = np.asarray(
        Image.alpha_composite(Image.fromarray(dst8, "RGBA"), Image.fromarray(src8, "RGBA"))
    )
    ours = color.alpha_over(color.from_uint8(src8), color.from_uint8(dst8))
    # Pillow works in 8-bit integers; allow two codes of rounding.
    visible = theirs[..., 3] > 0
    np.testing.assert_allclose(ours[visible] * 255, theirs[visible], atol=2.0)


# --- dithering and halftones ---------------------------------------------------------------


def test_bayer_matrix_2_and_recursion():
    np.testing.assert_array_equal(color.bayer_matrix(2), [[0, 2], [3, 1]])
    b4, b8 = color.bayer_matrix(4), color.bayer_matrix(8)
    np.testing.assert_array_equal(b8[:4, :4], 4 * b4)
    np.testing.assert_array_equal(b8[4:, 4:], 4 * b4 + 1)
    np.testing.assert_array_equal(np.sort(b8.ravel()), np.arange(64))


def test_bayer_matrix_rejects_non_power_of_two():
    with pytest.raises(ValueError, match="n must be a power of two; got 6"):
        color.bayer_matrix(6)


@pytest.mark.parametrize("k", [0, 1, 5, 8, 15, 16])
def test_dither_ordered_constant_grey_gives_its_fraction_of_white(k):
    out = color.dither_ordered(np.full((8, 12), k / 16.0), n=4)
    tiles = out.reshape(2, 4, 3, 4).transpose(0, 2, 1, 3)
    np.testing.assert_array_equal(tiles.sum(axis=(2, 3)), k)


def test_dither_ordered_with_more_levels_stays_between_neighbouring_levels():
    x = np.random.default_rng(0).random((16, 16))
    out = color.dither_ordered(x, levels=4)
    assert set(np.unique(out * 3)) <= {0.0, 1.0, 2.0, 3.0}
    assert np.all(np.abs(out - x) < 1 / 3 + 1e-12)


def floyd_steinberg_reference(gray: np.ndarray, levels: int) -> np.ndarray:
    """The textbook double loop, straight from the definition."""
    work = gray.astype(float).copy()
    h, w = work.shape
    s = levels - 1
    for y in range(h):
        for x in range(w):
            old = work[y, x]
            new = min(max(np.floor(old * s + 0.5), 0), s) / s
            work[y, x] = new
            err = old - new
            for dy, dx, weight in [(0, 1, 7), (1, -1, 3), (1, 0, 5), (1, 1, 1)]:
                if 0 <= y + dy < h and 0 <= x + dx < w:
                    work[y + dy, x + dx] += err * weight / 16
    return work


@pytest.mark.parametrize("levels", [2, 3, 8])
def test_floyd_steinberg_matches_the_textbook_loop(levels):
    gray = np.random.default_rng(0).random((17, 23))
    np.testing.assert_allclose(
        color.dither_floyd_steinberg(gray, levels), floyd_steinberg_reference(gray, levels)
    )


@pytest.mark.parametrize(
    ("gray", "target", "expected"),
    [
        # 7/16 of 0.4 is 0.175 to the right: 0.33 + 0.175 >= 0.5, 0.32 + 0.175 < 0.5.
        ([[0.4, 0.33]], (0, 1), 1.0),
        ([[0.4, 0.32]], (0, 1), 0.0),
        # 5/16 of 0.4 is 0.125 below.
        ([[0.4], [0.38]], (1, 0), 1.0),
        ([[0.4], [0.37]], (1, 0), 0.0),
        # 3/16 of 0.4 is 0.075 to the lower left.
        ([[0.0, 0.4], [0.43, 0.0]], (1, 0), 1.0),
        ([[0.0, 0.4], [0.42, 0.0]], (1, 0), 0.0),
        # 1/16 of 0.4 is 0.025 to the lower right; the other neighbours end
        # (up to rounding) exactly on white, so they pass on no error.
        ([[0.4, 0.825], [0.875, 0.48]], (1, 1), 1.0),
        ([[0.4, 0.825], [0.875, 0.47]], (1, 1), 0.0),
    ],
)
def test_floyd_steinberg_weights_by_hand(gray, target, expected):
    out = color.dither_floyd_steinberg(gray)
    assert out[np.unravel_index(np.argmax(np.array(gray) == 0.4), out.shape)] == 0.0
    assert out[target] == expected


def test_floyd_steinberg_preserves_mean_and_uses_only_allowed_levels():
    rng = np.random.default_rng(0)
    ramp = np.tile(np.linspace(0, 1, 128), (128, 1))
    for gray in (ramp, rng.random((128, 128)) * 0.3):
        out = color.dither_floyd_steinberg(gray)
        assert set(np.unique(out)) <= {0.0, 1.0}
        assert out.mean() == pytest.approx(gray.mean(), abs=0.01)
    out = color.dither_floyd_steinberg(ramp, levels=3)
    assert set(np.unique(out)) <= {0.0, 0.5, 1.0}


def test_dithering_rejects_colour_images():
    with pytest.raises(ValueError, match=r"gray must have shape \(H, W\); got \(4, 4, 3\)"):
        color.dither_floyd_steinberg(np.zeros((4, 4, 3)))
    with pytest.raises(ValueError, match=r"gray must lie in \[0, 1\]; got 2"):
        color.dither_ordered([[2.0]])


@pytest.mark.parametrize("cell", [1, 2, 3, 4])
def test_halftone_level_k_has_k_white_dots_and_patterns_nest(cell):
    dots = cell * cell
    gray = np.arange(dots + 1)[None, :] / dots
    out = color.halftone(gray, cell)
    assert out.shape == (cell, (dots + 1) * cell)
    patterns = out.reshape(cell, dots + 1, cell).transpose(1, 0, 2)
    np.testing.assert_array_equal(patterns.sum(axis=(1, 2)), np.arange(dots + 1))
    for k in range(dots):
        assert np.all(patterns[k + 1] >= patterns[k])  # pattern k+1 contains pattern k


def test_halftone_reproduces_grey_on_average():
    gray = np.random.default_rng(0).random((5, 6))
    out = color.halftone(gray, 3)
    assert out.shape == (15, 18)
    assert set(np.unique(out)) <= {0.0, 1.0}
    means = out.reshape(5, 3, 6, 3).mean(axis=(1, 3))
    assert np.max(np.abs(means - gray)) <= 1 / 18 + 1e-12


def test_halftone_rejects_zero_cell():
    with pytest.raises(ValueError, match=r"cell must be an integer in \[1, inf\); got 0"):
        color.halftone([[0.5]], 0)


@settings(deadline=None, max_examples=50)
@given(
    arrays(np.float64, (12, 3), elements=st.sampled_from([0.0, 0.25, 0.5, 1.0])),
    st.integers(1, 16),
)
def test_median_cut_size_is_n_or_the_number_of_distinct_colours(pixels, n):
    palette = color.median_cut(pixels, n)
    distinct = len({tuple(p) for p in pixels})
    assert palette.shape == (min(n, distinct), 3)
    assert np.all(palette >= pixels.min(axis=0) - 1e-12)
    assert np.all(palette <= pixels.max(axis=0) + 1e-12)


def test_scalar_inputs_give_zero_dimensional_arrays():
    for out in (
        color.gamma_encode(0.5),
        color.to_gray([0.1, 0.2, 0.3]),
        color.quantize(0.3, 4),
        color.to_uint8(0.5),
        color.from_uint8(3),
        color.pack_rgba([0.0, 0.0, 0.0, 1.0]),
        color.nearest_palette([0.1, 0.2, 0.3], [[0, 0, 0]]),
    ):
        assert isinstance(out, np.ndarray) and out.shape == ()


def test_pack_rgba_names_its_argument_in_errors():
    with pytest.raises(ValueError, match=r"rgba must lie in \[0, 1\]; got 1.5"):
        color.pack_rgba([0.0, 1.5, 0.0, 1.0])
    with pytest.raises(ValueError, match=r"palette must have at least one colour"):
        color.apply_palette([0], np.zeros((0, 3)))
