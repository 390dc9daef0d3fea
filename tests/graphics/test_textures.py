"""Tests of graphics.textures: uv mappings, sampling, mipmaps and the other mappings."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from skimage.transform import warp

from graphics import camera, textures
from graphics.textures import (
    apply_light_map,
    billboard,
    bump_normals,
    cylindrical_uv,
    displace,
    mip_level,
    mipmaps,
    sample_bilinear,
    sample_nearest,
    sample_trilinear,
    sphere_map_uv,
    spherical_uv,
)


def texel_centres(h: int, w: int) -> np.ndarray:
    """uv of every texel centre, shape (H, W, 2), by the module's convention."""
    rows, cols = np.meshgrid(np.arange(h), np.arange(w), indexing="ij")
    return np.stack([(cols + 0.5) / w, 1.0 - (rows + 0.5) / h], axis=-1)


# --------------------------------------------------------------------------
# Cylindrical and spherical mappings
# --------------------------------------------------------------------------


def test_cylindrical_uv_of_points_round_the_axis():
    points = [[2, 0, 0], [0, 2, 1], [-2, 0, 2], [0, -2, 3], [1, 1, 4]]
    expected = [[0, 0], [0.25, 0.25], [0.5, 0.5], [0.75, 0.75], [0.125, 1.0]]
    np.testing.assert_allclose(cylindrical_uv(points, height=4), expected, atol=1e-15)


def test_cylindrical_u_is_in_zero_one_and_ignores_radius():
    rng = np.random.default_rng(0)
    points = rng.normal(size=(200, 3))
    uv = cylindrical_uv(points, 1.0)
    assert np.all((uv[:, 0] >= 0) & (uv[:, 0] < 1))
    scaled = points * [3.0, 3.0, 1.0]
    np.testing.assert_allclose(cylindrical_uv(scaled, 1.0), uv, atol=1e-15)


def test_cylindrical_u_just_below_the_seam_is_below_one():
    uv = cylindrical_uv([[1, -1e-300, 0]], 1.0)
    assert 0 <= uv[0, 0] < 1


def test_cylindrical_uv_rejects_non_positive_height():
    with pytest.raises(ValueError, match=r"height must be a number in \(0, inf\)"):
        cylindrical_uv([[1, 0, 0]], 0)


def test_spherical_uv_poles_and_equator():
    points = [[0, 0, 2], [0, 0, -2], [1, 0, 0], [0, -1, 0], [1, 0, 1]]
    expected = [[0, 1], [0, 0], [0, 0.5], [0.75, 0.5], [0, 0.75]]
    np.testing.assert_allclose(spherical_uv(points), expected, atol=1e-15)


def test_spherical_v_is_the_latitude_scaled_to_zero_one():
    rng = np.random.default_rng(0)
    d = rng.normal(size=(100, 3))
    latitude = np.arcsin(d[:, 2] / np.linalg.norm(d, axis=1))
    np.testing.assert_allclose(spherical_uv(d)[:, 1], latitude / np.pi + 0.5, atol=1e-12)


def test_spherical_and_cylindrical_u_agree():
    rng = np.random.default_rng(0)
    points = rng.normal(size=(50, 3))
    np.testing.assert_allclose(spherical_uv(points)[:, 0], cylindrical_uv(points, 1)[:, 0])


def test_spherical_uv_rejects_the_origin():
    with pytest.raises(
        ValueError, match="points must be non-zero vectors; got a zero one at index 1"
    ):
        spherical_uv([[1, 0, 0], [0, 0, 0]])


# --------------------------------------------------------------------------
# Nearest and bilinear sampling
# --------------------------------------------------------------------------


@pytest.mark.parametrize("sampler", [sample_nearest, sample_bilinear])
@pytest.mark.parametrize("wrap", ["repeat", "clamp"])
def test_sampling_at_texel_centres_returns_the_texels(sampler, wrap):
    rng = np.random.default_rng(0)
    texture = rng.random((4, 8, 3))
    got = sampler(texture, texel_centres(4, 8), wrap=wrap)
    np.testing.assert_allclose(got, texture, atol=1e-14)


def test_uv_origin_is_the_bottom_left_texel():
    texture = np.arange(12.0).reshape(3, 4)
    assert sample_nearest(texture, [0.01, 0.01]) == texture[2, 0]
    assert sample_nearest(texture, [0.99, 0.99]) == texture[0, 3]


def test_nearest_takes_the_texel_right_of_and_below_a_border():
    texture = np.arange(4.0).reshape(2, 2)
    # u = 0.5 is the border between columns, v = 0.5 between rows.
    assert sample_nearest(texture, [0.5, 0.5]) == texture[1, 1]


def test_sampling_grey_texture_gives_grey_samples_of_uv_leading_shape():
    texture = np.ones((4, 4))
    assert sample_bilinear(texture, np.zeros((2, 5, 2))).shape == (2, 5)
    assert sample_nearest(np.ones((4, 4, 3)), np.zeros((2, 5, 2))).shape == (2, 5, 3)


def test_bilinear_halfway_between_two_texels_is_their_mean():
    rng = np.random.default_rng(0)
    texture = rng.random((4, 4, 3))
    centres = texel_centres(4, 4)
    across = (centres[1, 1] + centres[1, 2]) / 2
    down = (centres[1, 1] + centres[2, 1]) / 2
    np.testing.assert_allclose(sample_bilinear(texture, across), texture[1, 1:3].mean(axis=0))
    np.testing.assert_allclose(sample_bilinear(texture, down), texture[1:3, 1].mean(axis=0))


def test_bilinear_at_four_texel_corner_is_their_mean():
    rng = np.random.default_rng(0)
    texture = rng.random((4, 4))
    corner = texel_centres(4, 4)[1:3, 1:3].reshape(-1, 2).mean(axis=0)
    np.testing.assert_allclose(sample_bilinear(texture, corner), texture[1:3, 1:3].mean())


@pytest.mark.parametrize("sampler", [sample_nearest, sample_bilinear])
def test_repeat_wraps_by_whole_periods(sampler):
    rng = np.random.default_rng(0)
    texture = rng.random((4, 8))
    uv = rng.random((50, 2))
    shifted = uv + rng.integers(-3, 4, size=(50, 2))
    np.testing.assert_allclose(sampler(texture, shifted), sampler(texture, uv), atol=1e-12)


@pytest.mark.parametrize("sampler", [sample_nearest, sample_bilinear])
def test_clamp_holds_the_edge_texels(sampler):
    rng = np.random.default_rng(0)
    texture = rng.random((4, 8))
    v = (np.arange(4)[::-1] + 0.5) / 4  # the row centres, top row first
    right = sampler(texture, np.stack([np.full(4, 7.3), v], axis=1), wrap="clamp")
    below = sampler(texture, np.stack([(np.arange(8) + 0.5) / 8, np.full(8, -2.0)], 1), "clamp")
    np.testing.assert_allclose(right, texture[:, -1])
    np.testing.assert_allclose(below, texture[-1, :])


def test_bilinear_repeat_blends_across_the_seam():
    texture = np.array([[0.0, 1.0, 2.0, 3.0]])
    # u = 0 is halfway between the last and the first texel centres.
    assert sample_bilinear(texture, [0.0, 0.5]) == pytest.approx(1.5)
    assert sample_bilinear(texture, [0.0, 0.5], wrap="clamp") == pytest.approx(0.0)


@pytest.mark.parametrize(("wrap", "mode"), [("repeat", "wrap"), ("clamp", "edge")])
def test_bilinear_matches_skimage_warp(wrap, mode):
    rng = np.random.default_rng(0)
    texture = rng.random((8, 16))
    uv = rng.uniform(-1.5, 2.5, size=(300, 2))
    # skimage indexes [row, col] with texel centres on integers.
    rows = (1 - uv[:, 1]) * 8 - 0.5
    cols = uv[:, 0] * 16 - 0.5
    coords = np.stack([rows, cols])[:, None, :]
    expected = warp(texture, coords, order=1, mode=mode, preserve_range=True, clip=False)[0]
    np.testing.assert_allclose(sample_bilinear(texture, uv, wrap=wrap), expected, atol=1e-12)


@settings(deadline=None, max_examples=50)
@given(u=st.floats(-3, 3), v=st.floats(-3, 3))
def test_bilinear_stays_within_the_texture_range(u, v):
    texture = np.random.default_rng(0).random((4, 4))
    for wrap in ("repeat", "clamp"):
        value = sample_bilinear(texture, [u, v], wrap=wrap)
        assert texture.min() - 1e-12 <= value <= texture.max() + 1e-12


@pytest.mark.parametrize("sampler", [sample_nearest, sample_bilinear])
def test_samplers_reject_unknown_wrap(sampler):
    with pytest.raises(ValueError, match="wrap must be one of 'repeat', 'clamp'; got 'mirror'"):
        sampler(np.ones((2, 2)), [0.5, 0.5], wrap="mirror")


def test_samplers_reject_bad_uv_and_texture():
    with pytest.raises(ValueError, match=r"uv must have shape \(\.\.\., 2\)"):
        sample_bilinear(np.ones((2, 2)), [0.5, 0.5, 0.5])
    with pytest.raises(ValueError, match=r"texture must have shape \(H, W\) or \(H, W, C\)"):
        sample_nearest(np.ones(4), [0.5, 0.5])
    with pytest.raises(ValueError, match="texture must have at least one texel"):
        sample_nearest(np.ones((0, 4)), [0.5, 0.5])
    with pytest.raises(ValueError, match="uv must be finite"):
        sample_nearest(np.ones((2, 2)), [np.nan, 0.5])


@pytest.mark.parametrize("sampler", [sample_nearest, sample_bilinear])
@pytest.mark.parametrize("wrap", ["repeat", "clamp"])
def test_samplers_take_huge_coordinates(sampler, wrap):
    texture = np.arange(4.0).reshape(2, 2)
    with np.errstate(all="raise"):
        value = sampler(texture, [1e300, -1e300], wrap=wrap)
    assert texture.min() <= value <= texture.max()


# --------------------------------------------------------------------------
# Mipmaps
# --------------------------------------------------------------------------


def test_mipmaps_halve_down_to_one_texel_as_in_the_errata():
    # ERRATA: 1024 x 1024 -> 512 x 512 -> 256 x 256 -> ...
    levels = mipmaps(np.zeros((1024, 1024)))
    assert [level.shape for level in levels] == [(2**k, 2**k) for k in range(10, -1, -1)]


def test_mipmap_level_k_averages_blocks_of_two_to_the_k():
    rng = np.random.default_rng(0)
    texture = rng.random((16, 16, 3))
    for k, level in enumerate(mipmaps(texture)):
        b = 2**k
        blocks = texture.reshape(16 // b, b, 16 // b, b, 3).mean(axis=(1, 3))
        np.testing.assert_allclose(level, blocks, atol=1e-14)


def test_last_mipmap_level_is_the_texture_mean():
    rng = np.random.default_rng(0)
    texture = rng.random((32, 32, 3))
    np.testing.assert_allclose(mipmaps(texture)[-1][0, 0], texture.mean(axis=(0, 1)))


def test_mipmaps_of_a_non_square_texture_halve_each_side_to_one():
    levels = mipmaps(np.arange(8.0).reshape(2, 4))
    assert [level.shape for level in levels] == [(2, 4), (1, 2), (1, 1)]
    assert levels[-1][0, 0] == pytest.approx(3.5)


@settings(deadline=None, max_examples=30)
@given(log_h=st.integers(0, 5), log_w=st.integers(0, 5), seed=st.integers(0, 2**32 - 1))
def test_every_mipmap_level_keeps_the_texture_mean(log_h, log_w, seed):
    texture = np.random.default_rng(seed).random((2**log_h, 2**log_w, 2))
    levels = mipmaps(texture)
    assert levels[-1].shape == (1, 1, 2)
    assert len(levels) == 1 + max(log_h, log_w)
    for level in levels:
        np.testing.assert_allclose(level.mean(axis=(0, 1)), texture.mean(axis=(0, 1)), atol=1e-12)


def test_mipmaps_level_zero_is_a_copy():
    texture = np.ones((2, 2))
    levels = mipmaps(texture)
    levels[0][0, 0] = 5
    assert texture[0, 0] == 1


def test_mipmaps_reject_non_power_of_two():
    with pytest.raises(ValueError, match="texture must have power-of-two sides .* got 6 x 8"):
        mipmaps(np.ones((6, 8)))


def test_mip_level_is_zero_when_magnifying():
    assert mip_level([1e-4, 0], [0, 1e-4], 256) == 0.0
    assert mip_level([0, 0], [0, 0], 256) == 0.0


def test_mip_level_is_log2_of_texels_per_pixel():
    # 1024 texels across 128 pixels: 8 texels a pixel, level 3.
    assert mip_level([1 / 128, 0], [0, 1 / 128], 1024) == pytest.approx(3.0)


def test_mip_level_uses_the_longer_footprint_side():
    assert mip_level([1 / 64, 0], [0, 1 / 16], 256) == pytest.approx(4.0)
    assert mip_level([3 / 256, 4 / 256], [0, 0], 256) == pytest.approx(np.log2(5))


def test_mip_level_scales_u_and_v_by_width_and_height():
    # Width 512, height 64: du = 1/64 is 8 texels, dv = 1/64 only 1.
    assert mip_level([1 / 64, 0], [0, 0], (512, 64)) == pytest.approx(3.0)
    assert mip_level([0, 1 / 64], [0, 0], (512, 64)) == pytest.approx(0.0)


def test_mip_level_broadcasts_over_pixels():
    got = mip_level([[1 / 256, 0], [1 / 16, 0]], [[0, 1 / 256], [0, 0]], 256)
    np.testing.assert_allclose(got, [0.0, 4.0])


def test_mip_level_rejects_bad_input():
    with pytest.raises(ValueError, match="duv_dy must have the shape of duv_dx"):
        mip_level([[0, 0]], [0, 0], 8)
    with pytest.raises(ValueError, match="size must be positive"):
        mip_level([0, 0], [0, 0], 0)


def test_trilinear_at_lambda_zero_is_bilinear_on_level_zero():
    rng = np.random.default_rng(0)
    texture = rng.random((16, 16, 3))
    uv = rng.random((40, 2))
    np.testing.assert_allclose(
        sample_trilinear(mipmaps(texture), uv, 0.0), sample_bilinear(texture, uv), atol=1e-14
    )


@pytest.mark.parametrize("k", [1, 2, 3])
def test_trilinear_at_integer_lambda_is_bilinear_on_that_level(k):
    rng = np.random.default_rng(0)
    levels = mipmaps(rng.random((16, 16)))
    uv = rng.random((40, 2))
    np.testing.assert_allclose(
        sample_trilinear(levels, uv, k), sample_bilinear(levels[k], uv), atol=1e-14
    )


def test_trilinear_blends_two_levels_by_the_fraction():
    rng = np.random.default_rng(0)
    levels = mipmaps(rng.random((16, 16)))
    uv = rng.random((40, 2))
    expected = 0.75 * sample_bilinear(levels[1], uv) + 0.25 * sample_bilinear(levels[2], uv)
    np.testing.assert_allclose(sample_trilinear(levels, uv, 1.25), expected, atol=1e-14)


def test_trilinear_clamps_lambda_to_the_levels():
    rng = np.random.default_rng(0)
    texture = rng.random((8, 8, 3))
    levels = mipmaps(texture)
    uv = rng.random((10, 2))
    np.testing.assert_allclose(
        sample_trilinear(levels, uv, 99), np.tile(texture.mean((0, 1)), (10, 1))
    )
    np.testing.assert_allclose(
        sample_trilinear(levels, uv, -2), sample_bilinear(texture, uv), atol=1e-14
    )


def test_trilinear_takes_one_lambda_per_point():
    rng = np.random.default_rng(0)
    levels = mipmaps(rng.random((8, 8)))
    uv = rng.random((3, 2))
    lam = np.array([0.0, 1.5, 3.0])
    got = sample_trilinear(levels, uv, lam)
    expected = [sample_trilinear(levels, uv[i : i + 1], lam[i])[0] for i in range(3)]
    np.testing.assert_allclose(got, expected, atol=1e-14)


@pytest.mark.parametrize("texture_shape", [(4, 4), (4, 4, 3)])
def test_trilinear_of_no_coordinates_is_an_empty_array(texture_shape):
    levels = mipmaps(np.ones(texture_shape))
    got = sample_trilinear(levels, np.zeros((0, 2)), 0.5)
    assert isinstance(got, np.ndarray) and got.dtype == np.float64
    assert got.shape == (0, *texture_shape[2:])


def test_trilinear_rejects_bad_levels_and_lambda():
    levels = mipmaps(np.ones((4, 4)))
    with pytest.raises(ValueError, match=r"levels\[1\] must have shape \(2, 2\)"):
        sample_trilinear([levels[0], levels[2]], [0.5, 0.5], 0)
    with pytest.raises(ValueError, match="levels must be a non-empty list"):
        sample_trilinear([], [0.5, 0.5], 0)
    with pytest.raises(ValueError, match="lam must be one number or have uv's leading shape"):
        sample_trilinear(levels, [[0.5, 0.5]] * 3, [0, 1])


# --------------------------------------------------------------------------
# Bump and displacement maps
# --------------------------------------------------------------------------


def test_flat_height_map_gives_straight_up_normals():
    normals = bump_normals(np.full((5, 7), 3.0))
    np.testing.assert_array_equal(normals, np.broadcast_to([0.0, 0.0, 1.0], (5, 7, 3)))


def test_bump_normals_of_a_ramp_along_u():
    # z = 0.5 u (per texel): the normal is (-0.5, 0, 1) normalized, also at the borders.
    height = np.tile(0.5 * np.arange(6.0), (4, 1))
    expected = np.array([-0.5, 0.0, 1.0]) / np.sqrt(1.25)
    np.testing.assert_allclose(bump_normals(height), np.broadcast_to(expected, (4, 6, 3)))


def test_bump_normals_of_a_ramp_down_the_rows_tilt_towards_plus_v():
    # Heights grow down the image, i.e. fall as v grows: the normal leans to +v.
    height = np.tile(np.arange(5.0)[:, None], (1, 3))
    expected = np.array([0.0, 1.0, 1.0]) / np.sqrt(2)
    np.testing.assert_allclose(bump_normals(height), np.broadcast_to(expected, (5, 3, 3)))


def test_bump_strength_scales_the_slope():
    height = np.tile(np.arange(4.0), (3, 1))
    n = bump_normals(height, strength=3.0)
    np.testing.assert_allclose(n[..., 0] / n[..., 2], -3.0)
    np.testing.assert_allclose(bump_normals(height, strength=0.0)[..., 2], 1.0)


def test_bump_normals_are_unit_central_differences():
    rng = np.random.default_rng(0)
    height = rng.random((6, 6))
    n = bump_normals(height)
    np.testing.assert_allclose(np.linalg.norm(n, axis=-1), 1.0, atol=1e-12)
    slope_u = (height[2, 4] - height[2, 2]) / 2
    assert -n[2, 3, 0] / n[2, 3, 2] == pytest.approx(slope_u)


def test_bump_normals_of_a_single_texel_row():
    n = bump_normals([[0.0, 1.0, 2.0]])
    np.testing.assert_allclose(n[0, :, 1], 0.0)


def test_bump_normals_reject_bad_height():
    with pytest.raises(ValueError, match=r"height must have shape \(H, W\)"):
        bump_normals(np.zeros((2, 2, 3)))


def test_displace_moves_vertices_along_unit_normals():
    rng = np.random.default_rng(0)
    vertices = rng.normal(size=(10, 3))
    normals = rng.normal(size=(10, 3))
    heights = rng.normal(size=10)
    moved = displace(vertices, normals, heights)
    np.testing.assert_allclose(np.linalg.norm(moved - vertices, axis=1), np.abs(heights))
    unit = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    np.testing.assert_allclose(moved, vertices + heights[:, None] * unit)


def test_displace_with_one_height_inflates_a_sphere():
    rng = np.random.default_rng(0)
    d = rng.normal(size=(20, 3))
    sphere = d / np.linalg.norm(d, axis=1, keepdims=True)
    np.testing.assert_allclose(np.linalg.norm(displace(sphere, sphere, 0.5), axis=1), 1.5)


def test_displace_rejects_zero_normal_and_bad_heights():
    with pytest.raises(
        ValueError, match="normals must be non-zero vectors; got a zero one at index 1"
    ):
        displace(np.zeros((2, 3)), [[0, 0, 1], [0, 0, 0]], 1.0)
    with pytest.raises(ValueError, match=r"heights must have shape \(\) or \(2,\)"):
        displace(np.zeros((2, 3)), np.ones((2, 3)), [1.0, 2.0, 3.0])


# --------------------------------------------------------------------------
# Environment map, billboards, light maps
# --------------------------------------------------------------------------


def test_sphere_map_of_the_reflection_back_to_the_viewer_is_the_centre():
    np.testing.assert_allclose(sphere_map_uv([0, 0, 5]), [0.5, 0.5])


def test_sphere_map_uv_is_where_the_mirror_ball_has_that_reflection():
    # A mirror ball seen along -z: at the ball point with unit normal n the
    # view ray d = (0, 0, -1) reflects to r = d - 2 (d . n) n, and the ball's
    # image puts that point at uv = 0.5 + (nx, ny) / 2.
    rng = np.random.default_rng(0)
    n = rng.normal(size=(100, 3))
    n[:, 2] = np.abs(n[:, 2]) + 0.05
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    d = np.array([0.0, 0.0, -1.0])
    r = d - 2 * (n @ d)[:, None] * n
    np.testing.assert_allclose(sphere_map_uv(r), 0.5 + n[:, :2] / 2, atol=1e-12)


def test_sphere_map_uv_stays_in_the_disc():
    rng = np.random.default_rng(0)
    uv = sphere_map_uv(rng.normal(size=(500, 3)))
    assert np.all(np.linalg.norm(uv - 0.5, axis=1) <= 0.5 + 1e-12)


def test_sphere_map_rejects_the_singular_direction():
    with pytest.raises(ValueError, match=r"directions must not point along \(0, 0, -1\).* index 1"):
        sphere_map_uv([[1, 0, 0], [0, 0, -2]])
    with pytest.raises(ValueError, match="directions must be a non-zero vector"):
        sphere_map_uv([0, 0, 0])


def _check_billboard(position, eye, up):
    m = billboard(position, eye, up)
    rotation = m[:3, :3]
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
    assert np.linalg.det(rotation) == pytest.approx(1.0)
    np.testing.assert_array_equal(m[3], [0, 0, 0, 1])
    np.testing.assert_allclose(m @ [0, 0, 0, 1], [*position, 1])
    # The quad's normal, transformed as a direction, points at the eye.
    normal = (m @ [0, 0, 1, 0])[:3]
    to_eye = np.subtract(eye, position)
    np.testing.assert_allclose(normal, to_eye / np.linalg.norm(to_eye), atol=1e-12)
    # Up stays as upright as it can: in the plane of up and the line of sight.
    image_up = (m @ [0, 1, 0, 0])[:3]
    assert image_up @ up > 0
    assert abs(np.linalg.det([image_up, up, to_eye])) < 1e-9


def test_billboard_faces_the_eye_and_is_rigid():
    rng = np.random.default_rng(0)
    for _ in range(20):
        _check_billboard(rng.normal(size=3), rng.normal(size=3) * 5, rng.normal(size=3))


def test_billboard_quad_corners_face_the_eye_on_screen():
    m = billboard([1, 2, 3], eye=[1, 2, 10], up=[0, 1, 0])
    # Eye straight along +z: the billboard is just a translation.
    np.testing.assert_allclose(m, [[1, 0, 0, 1], [0, 1, 0, 2], [0, 0, 1, 3], [0, 0, 0, 1]])


def test_billboard_rejects_degenerate_input():
    with pytest.raises(ValueError, match="eye must differ from position"):
        billboard([1, 1, 1], [1, 1, 1], [0, 1, 0])
    with pytest.raises(ValueError, match="up must not be parallel to eye - position"):
        billboard([0, 0, 0], [0, 5, 0], [0, 2, 0])
    with pytest.raises(ValueError, match="up must be a non-zero vector"):
        billboard([0, 0, 0], [0, 0, 5], [0, 0, 0])


def test_grey_light_map_scales_every_channel():
    rng = np.random.default_rng(0)
    albedo = rng.random((3, 4, 3))
    light = rng.random((3, 4))
    np.testing.assert_allclose(apply_light_map(albedo, light), albedo * light[..., None])


def test_coloured_light_map_multiplies_channel_by_channel():
    albedo = np.full((1, 1, 3), 0.5)
    np.testing.assert_allclose(apply_light_map(albedo, [[[1.0, 0.5, 0.0]]]), [[[0.5, 0.25, 0]]])


def test_over_bright_light_map_is_clipped():
    assert apply_light_map([[0.8]], [[3.0]]) == np.array([[1.0]])


def test_apply_light_map_rejects_bad_input():
    with pytest.raises(ValueError, match=r"light_map must have shape \(2, 2, 3\) or \(2, 2\)"):
        apply_light_map(np.ones((2, 2, 3)), np.ones((3, 3)))
    with pytest.raises(ValueError, match=r"light_map must lie in \[0, inf\]"):
        apply_light_map(np.ones((2, 2)), -np.ones((2, 2)))
    with pytest.raises(ValueError, match=r"albedo must lie in \[0, 1\]"):
        apply_light_map(np.full((2, 2), 2.0), np.ones((2, 2)))


# --- perspective_weights ----------------------------------------------------------


def _screen_weights(p, a, b, c):
    """Barycentric weights of 2D points p (N, 2) in the triangle a, b, c, solved directly."""
    m = np.array([[a[0] - c[0], b[0] - c[0]], [a[1] - c[1], b[1] - c[1]]])
    ab = np.linalg.solve(m, (p - c).T).T
    return np.column_stack([ab, 1 - ab.sum(axis=1)])


def test_perspective_weights_recover_the_weights_on_the_3d_triangle():
    rng = np.random.default_rng(4)
    projection = camera.perspective(np.radians(60), 1.0, 0.5, 50.0)
    corners = np.array([[-1.0, -1.0, -1.0], [2.0, -0.5, -12.0], [0.0, 1.5, -4.0]])
    clip = np.column_stack([corners, np.ones(3)]) @ projection.T
    w = clip[:, 3]
    screen = clip[:, :2] / w[:, None]
    truth = rng.dirichlet([1.0, 1.0, 1.0], 200)  # points on the 3D triangle
    points = np.column_stack([truth @ corners, np.ones(200)]) @ projection.T
    on_screen = points[:, :2] / points[:, 3:]
    bary = _screen_weights(on_screen, *screen)
    assert not np.allclose(bary, truth, atol=1e-2)  # screen weights are the wrong ones
    np.testing.assert_allclose(textures.perspective_weights(bary, w), truth, atol=1e-9)
    one = textures.perspective_weights(bary[0], w)
    assert one.shape == (3,)
    np.testing.assert_allclose(one, truth[0], atol=1e-9)


def test_perspective_weights_are_the_screen_weights_when_every_w_is_equal():
    bary = np.random.default_rng(5).dirichlet([1.0, 1.0, 1.0], 10)
    np.testing.assert_allclose(textures.perspective_weights(bary, [3.0, 3.0, 3.0]), bary)
    per_point = textures.perspective_weights(bary, np.full((10, 3), 0.5))
    np.testing.assert_allclose(per_point, bary)
    assert per_point.dtype == np.float64


def test_perspective_weights_check_their_arguments():
    with pytest.raises(ValueError, match=r"w must be positive .*got \[1.0, 0.0, 2.0\]"):
        textures.perspective_weights([0.5, 0.5, 0.0], [1.0, 0.0, 2.0])
    with pytest.raises(ValueError, match=r"bary must have shape \(3,\) or \(N, 3\); got \(2,\)"):
        textures.perspective_weights([0.5, 0.5], [1.0, 1.0, 1.0])
    with pytest.raises(ValueError, match=r"w must have shape \(3,\) or \(2, 3\); got \(2, 2\)"):
        textures.perspective_weights([[1, 0, 0], [0, 1, 0]], [[1, 1], [1, 1]])
    with pytest.raises(ValueError, match=r"bary must put each point in front of the eye"):
        textures.perspective_weights([3.0, -3.0, 1.0], [1.0, 0.1, 5.0])
