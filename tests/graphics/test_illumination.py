"""Tests of graphics.illumination: hand-computed Phong cases and properties."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graphics.illumination import (
    Light,
    Material,
    attenuation,
    check_lighting,
    lambert_and_highlight,
    light_rows,
    phong_intensity,
    reflect,
    shade,
    shade_rows,
)

UP = np.array([0.0, 0.0, 1.0])


def unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def phong(n, l, v, **kw):  # noqa: E741
    """phong_intensity with every term off unless given."""
    args = dict(ia=0.0, id=0.0, is_=0.0, ka=0.0, kd=0.0, ks=0.0, shininess=1.0)
    args.update(kw)
    return phong_intensity(n, l, v, **args)


# --- reflect --------------------------------------------------------------------------


def test_reflect_mirrors_about_the_normal():
    np.testing.assert_allclose(reflect([1.0, 0.0, 1.0], UP), [-1.0, 0.0, 1.0])
    np.testing.assert_allclose(reflect(UP, UP), UP)


def test_reflect_keeps_angle_and_length_for_rows():
    rng = np.random.default_rng(0)
    l, n = rng.normal(size=(20, 3)), rng.normal(size=(20, 3))  # noqa: E741
    r = reflect(l, n)
    n_hat = n / np.linalg.norm(n, axis=1, keepdims=True)
    np.testing.assert_allclose(np.sum(r * n_hat, 1), np.sum(l * n_hat, 1), atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(r, axis=1), np.linalg.norm(l, axis=1), atol=1e-12)
    # l, n and r lie in one plane.
    np.testing.assert_allclose(np.sum(np.cross(l, n_hat) * r, 1), 0.0, atol=1e-12)


def test_reflect_broadcasts_one_normal_over_rows():
    l = np.array([[1.0, 0.0, 1.0], [0.0, 1.0, 1.0]])  # noqa: E741
    np.testing.assert_allclose(reflect(l, [0.0, 0.0, 5.0]), [[-1, 0, 1], [0, -1, 1]])


def test_reflect_rejects_zero_normal_and_mismatched_rows():
    with pytest.raises(ValueError, match="n must be a non-zero vector"):
        reflect(UP, [0.0, 0.0, 0.0])
    with pytest.raises(
        ValueError, match="l, n must have the same number of rows; l has 2, n has 3"
    ):
        reflect(np.ones((2, 3)), np.ones((3, 3)))


# --- phong_intensity --------------------------------------------------------------------


def test_light_straight_above_gives_diffuse_kd_times_id():
    assert phong(UP, UP, [1.0, 0.0, 0.0], id=0.8, kd=0.6) == pytest.approx(0.48, abs=1e-15)


def test_diffuse_follows_the_cosine_law():
    l = unit([1.0, 0.0, 1.0])  # noqa: E741
    assert phong(UP, l, UP, id=1.0, kd=1.0) == pytest.approx(np.cos(np.pi / 4), abs=1e-15)


def test_specular_at_the_mirror_direction_is_ks_times_is():
    l = [1.0, 0.0, 1.0]  # noqa: E741
    v = [-1.0, 0.0, 1.0]
    assert phong(UP, l, v, is_=0.9, ks=0.5, shininess=50.0) == pytest.approx(0.45, abs=1e-14)


def test_specular_off_the_mirror_is_the_cosine_to_the_power_f():
    l = [1.0, 0.0, 1.0]  # noqa: E741
    angle = 0.3
    v = [-np.sin(np.pi / 4 + angle), 0.0, np.cos(np.pi / 4 + angle)]
    expected = np.cos(angle) ** 8
    assert phong(UP, l, v, is_=1.0, ks=1.0, shininess=8.0) == pytest.approx(expected, abs=1e-14)


def test_ambient_and_emission_add_without_geometry():
    value = phong(UP, UP, UP, ia=0.5, ka=0.4, ke=0.1)
    assert value == pytest.approx(0.1 + 0.5 * 0.4, abs=1e-15)


def test_light_behind_gives_no_diffuse_and_no_specular():
    below = [0.0, 0.0, -1.0]
    # v is the mirror direction of l, which would give a full highlight without the rule.
    value = phong(UP, below, below, ia=1.0, ka=0.1, id=1.0, kd=1.0, is_=1.0, ks=1.0)
    assert value == pytest.approx(0.1, abs=1e-15)


def test_grazing_light_gives_no_specular():
    value = phong(UP, [1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], is_=1.0, ks=1.0, shininess=1.0)
    assert value == 0.0


def test_negative_view_dot_is_clamped_not_raised_to_an_odd_power():
    # v is opposite r: v·r = -1, and (-1)**3 would subtract light.
    value = phong(UP, UP, [0.0, 0.0, -1.0], id=1.0, kd=0.5, is_=1.0, ks=1.0, shininess=3.0)
    assert value == pytest.approx(0.5, abs=1e-15)


def test_attenuation_scales_diffuse_and_specular_but_not_ambient_or_emission():
    kw = dict(ia=0.3, ka=0.5, id=0.7, kd=0.6, is_=0.9, ks=0.4, shininess=5.0, ke=0.05)
    l = unit([1.0, 0.0, 2.0])  # noqa: E741
    v = unit([-0.8, 0.2, 2.0])
    full = phong(UP, l, v, **kw)
    unlit = phong(UP, l, v, **kw, f_att=0.0)
    half = phong(UP, l, v, **kw, f_att=0.5)
    assert unlit == pytest.approx(0.05 + 0.3 * 0.5, abs=1e-15)
    assert half - unlit == pytest.approx(0.5 * (full - unlit), abs=1e-15)


def test_vectors_are_normalized_inside():
    kw = dict(id=1.0, kd=0.5, is_=1.0, ks=0.5, shininess=4.0)
    a = phong([0, 0, 3], [1, 0, 2], [-1, 1, 4], **kw)
    b = phong(UP, unit([1, 0, 2]), unit([-1, 1, 4]), **kw)
    assert a == pytest.approx(b, abs=1e-15)


def test_scalar_inputs_give_a_zero_dimensional_float64_array():
    value = phong(UP, UP, UP, id=1.0, kd=0.5)
    assert isinstance(value, np.ndarray) and value.shape == () and value.dtype == np.float64


def test_rgb_light_and_material_give_rgb_per_channel():
    l, v = unit([1.0, 1.0, 2.0]), unit([0.0, -1.0, 1.0])  # noqa: E741
    ia, id_, is_ = np.array([0.1, 0.2, 0.3]), np.array([1.0, 0.5, 0.2]), np.array([0.9, 0.9, 0.1])
    kd = np.array([0.8, 0.1, 0.4])
    rgb = phong_intensity(UP, l, v, ia, id_, is_, 0.3, kd, 0.6, 12.0, ke=[0.0, 0.1, 0.0])
    assert rgb.shape == (3,)
    for c in range(3):
        ke = [0.0, 0.1, 0.0][c]
        one = phong_intensity(UP, l, v, ia[c], id_[c], is_[c], 0.3, kd[c], 0.6, 12.0, ke=ke)
        assert rgb[c] == pytest.approx(float(one), abs=1e-15)


def test_rows_of_vectors_give_one_result_per_row():
    rng = np.random.default_rng(0)
    n, l, v = rng.normal(size=(3, 10, 3))  # noqa: E741
    f_att = rng.random(10)
    kw = dict(ia=0.2, id=0.9, is_=0.8, ka=0.3, kd=0.6, ks=0.5, shininess=10.0)
    grey = phong_intensity(n, l, v, **kw, f_att=f_att)
    assert grey.shape == (10,)
    for i in range(10):
        one = phong_intensity(n[i], l[i], v[i], **kw, f_att=f_att[i])
        assert grey[i] == pytest.approx(float(one), abs=1e-15)
    rgb = phong_intensity(n, l, v, **{**kw, "kd": [0.6, 0.6, 0.6]}, f_att=f_att)
    assert rgb.shape == (10, 3)
    np.testing.assert_allclose(rgb, np.repeat(grey[:, None], 3, axis=1), atol=1e-15)


def test_one_normal_broadcasts_over_rows_of_light_directions():
    l = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 1.0]])  # noqa: E741
    out = phong(UP, l, UP, id=1.0, kd=1.0)
    np.testing.assert_allclose(out, [1.0, np.cos(np.pi / 4)], atol=1e-15)


@settings(deadline=None, max_examples=50)
@given(
    st.floats(0.0, 1.0),
    st.floats(0.0, 1.0),
    st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(0.05, 1)),
)
def test_intensity_is_non_decreasing_in_kd(kd0, kd1, l):  # noqa: E741
    low, high = sorted((kd0, kd1))
    kw = dict(ia=0.2, id=0.8, is_=0.5, ka=0.3, ks=0.4, shininess=7.0)
    v = [0.3, -0.2, 1.0]
    assert phong(UP, l, v, **kw, kd=low) <= phong(UP, l, v, **kw, kd=high) + 1e-15


@settings(deadline=None, max_examples=50)
@given(st.floats(0.01, 1.2), st.floats(1.0, 100.0), st.floats(1.01, 4.0))
def test_specular_lobe_narrows_as_shininess_grows(angle, f, factor):
    l = [1.0, 0.0, 1.0]  # noqa: E741
    v = [-np.sin(np.pi / 4 + angle), 0.0, np.cos(np.pi / 4 + angle)]
    kw = dict(is_=1.0, ks=1.0)
    # Off the mirror direction the highlight falls as f grows...
    assert phong(UP, l, v, **kw, shininess=f * factor) <= phong(UP, l, v, **kw, shininess=f)
    # ...and the angle where it halves, acos(0.5**(1/f)), shrinks.
    assert np.arccos(0.5 ** (1 / (f * factor))) < np.arccos(0.5 ** (1 / f))
    half = np.arccos(0.5 ** (1 / f))
    v_half = [-np.sin(np.pi / 4 + half), 0.0, np.cos(np.pi / 4 + half)]
    assert phong(UP, l, v_half, **kw, shininess=f) == pytest.approx(0.5, abs=1e-9)


def test_phong_intensity_rejects_bad_coefficients_and_shapes():
    with pytest.raises(ValueError, match=r"kd must lie in \[0, 1\]; got 1.5"):
        phong(UP, UP, UP, kd=1.5)
    with pytest.raises(ValueError, match=r"id must lie in \[0, inf\]; got -1"):
        phong(UP, UP, UP, id=-1.0)
    with pytest.raises(ValueError, match=r"ka must have shape \(\) or \(3,\); got \(2,\)"):
        phong(UP, UP, UP, ka=[0.1, 0.2])
    with pytest.raises(ValueError, match=r"shininess must be a number in \[0, inf\); got -2"):
        phong(UP, UP, UP, shininess=-2.0)
    with pytest.raises(ValueError, match=r"f_att must lie in \[0, 1\]; got 2"):
        phong(UP, UP, UP, f_att=2.0)
    with pytest.raises(ValueError, match="v must be a non-zero vector"):
        phong(UP, UP, [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"n must have shape \(3,\) or \(N, 3\); got \(2,\)"):
        phong([0.0, 1.0], UP, UP)


# --- attenuation --------------------------------------------------------------------------


def test_attenuation_default_is_inverse_square_capped_at_one():
    d = np.array([0.0, 0.5, 1.0, 2.0, 10.0])
    np.testing.assert_allclose(attenuation(d), [1.0, 1.0, 1.0, 0.25, 0.01], atol=1e-15)


def test_attenuation_general_quadratic():
    value = attenuation(2.0, constant=1.0, linear=0.5, quadratic=0.25)
    assert value == pytest.approx(1 / (1 + 1 + 1), abs=1e-15)
    assert attenuation(np.ones((2, 3))).shape == (2, 3)


def test_attenuation_rejects_negative_values_and_all_zero_coefficients():
    with pytest.raises(ValueError, match=r"distance must lie in \[0, inf\]; got -1"):
        attenuation([1.0, -1.0])
    with pytest.raises(ValueError, match="must not all be 0"):
        attenuation(1.0, 0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match=r"linear must be a number in \[0, inf\); got -0.5"):
        attenuation(1.0, linear=-0.5)


# --- Light and Material ---------------------------------------------------------------------


def test_light_stores_rgb_arrays_and_defaults_to_no_attenuation():
    light = Light([1, 2, 3], ambient=0.2, diffuse=[1.0, 0.5, 0.0])
    for name in ("position", "ambient", "diffuse", "specular", "attenuation"):
        value = getattr(light, name)
        assert value.shape == (3,) and value.dtype == np.float64
    np.testing.assert_array_equal(light.ambient, [0.2, 0.2, 0.2])
    np.testing.assert_array_equal(light.attenuation, [1.0, 0.0, 0.0])
    assert attenuation(100.0, *light.attenuation) == 1.0


def test_light_and_material_are_frozen():
    light, material = Light([0, 0, 1]), Material()
    with pytest.raises(dataclasses.FrozenInstanceError):
        light.position = np.zeros(3)
    with pytest.raises(ValueError, match="read-only"):
        material.kd[0] = 1.0


def test_light_rejects_bad_values():
    with pytest.raises(ValueError, match=r"position must have shape \(3,\); got \(2,\)"):
        Light([0, 1])
    with pytest.raises(ValueError, match=r"specular must lie in \[0, inf\]; got -1"):
        Light([0, 0, 1], specular=-1.0)
    with pytest.raises(ValueError, match="attenuation must not be all zero"):
        Light([0, 0, 1], attenuation=(0, 0, 0))


def test_material_rejects_bad_values():
    with pytest.raises(ValueError, match=r"ks must lie in \[0, 1\]; got 2"):
        Material(ks=2.0)
    with pytest.raises(ValueError, match=r"shininess must be a number in \[0, inf\); got -1"):
        Material(shininess=-1)


# --- shade -------------------------------------------------------------------------------------


def summed_phong(points, normals, eye, lights, material):
    """shade() from its definition: ke plus phong_intensity per light, clipped."""
    expected = np.broadcast_to(material.ke, points.shape).copy()
    for light in lights:
        to_light = light.position - points
        expected += phong_intensity(
            normals,
            to_light,
            eye - points,
            light.ambient,
            light.diffuse,
            light.specular,
            material.ka,
            material.kd,
            material.ks,
            material.shininess,
            f_att=attenuation(np.linalg.norm(to_light, axis=1), *light.attenuation),
        )
    return np.clip(expected, 0.0, 1.0)


def test_shade_agrees_with_phong_intensity_summed_over_lights():
    rng = np.random.default_rng(0)
    points = rng.normal(size=(30, 3))
    normals = rng.normal(size=(30, 3))
    eye = np.array([0.0, 0.0, 8.0])
    lights = [
        Light([3.0, 4.0, 5.0], ambient=0.05, diffuse=[0.4, 0.2, 0.1], attenuation=(0.5, 0.1, 0.02)),
        Light([-4.0, 1.0, 2.0], ambient=[0.0, 0.05, 0.0], specular=0.3),
    ]
    material = Material(ka=0.3, kd=[0.5, 0.4, 0.3], ks=0.4, shininess=20.0, ke=[0.02, 0.0, 0.0])
    expected = summed_phong(points, normals, eye, lights, material)
    ours = shade(points, normals, eye, lights, material)
    np.testing.assert_allclose(ours, expected, atol=1e-14)


def test_shade_lights_grey_scenes_once_and_every_channel_alike():
    # White lights on a grey surface light one channel and copy it (the fast
    # path); one coloured term anywhere (here the emission) lights each channel.
    rng = np.random.default_rng(0)
    points = rng.normal(size=(40, 3))
    normals = rng.normal(size=(40, 3))
    eye = np.array([0.0, 0.0, 8.0])
    lights = [Light([3.0, 4.0, 5.0], attenuation=(2.0, 0.0, 0.0)), Light([-4.0, 1.0, 2.0])]
    for ke in (0.05, [0.05, 0.0, 0.0]):
        material = Material(ka=0.3, kd=0.5, ks=0.4, shininess=7.0, ke=ke)
        ours = shade(points, normals, eye, lights, material)
        np.testing.assert_allclose(
            ours, summed_phong(points, normals, eye, lights, material), atol=1e-14
        )
        np.testing.assert_array_equal(ours[:, 1], ours[:, 2])
        assert np.all(ours[:, 0] >= ours[:, 1]) and 0.0 < ours.min() and ours.max() <= 1.0


def test_shade_light_above_by_hand_with_inverse_square_attenuation():
    light = Light([0.0, 0.0, 2.0], ambient=0.2, attenuation=(0.0, 0.0, 1.0))
    material = Material(ka=0.5, kd=0.8, ks=0.4, ke=0.0)
    out = shade([[0.0, 0.0, 0.0]], [UP], [0.0, 0.0, 3.0], light, material)
    # ambient 0.2·0.5 (not attenuated) + (1/4)·(0.8 + 0.4)
    np.testing.assert_allclose(out, [[0.4, 0.4, 0.4]], atol=1e-15)


def test_shade_two_coloured_lights_sum():
    points, normals, eye = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], [UP, UP], [0.0, 2.0, 4.0]
    red = Light([1.0, 1.0, 3.0], ambient=0.0, diffuse=[0.6, 0.0, 0.0], specular=[0.3, 0, 0])
    green = Light([-1.0, 0.0, 2.0], ambient=[0.0, 0.1, 0.0], diffuse=[0.0, 0.5, 0.0])
    material = Material(ka=0.5, kd=0.6, ks=0.3, shininess=5.0)
    both = shade(points, normals, eye, [red, green], material)
    each = shade(points, normals, eye, red, material) + shade(points, normals, eye, green, material)
    np.testing.assert_allclose(both, each, atol=1e-15)
    assert np.all(both[:, 0] > 0) and np.all(both[:, 1] > 0)
    np.testing.assert_allclose(both[:, 2], shade(points, normals, eye, green, material)[:, 2])


def test_shade_clips_to_one_and_has_only_emission_without_lights():
    material = Material(ka=1.0, kd=1.0, ks=1.0, ke=[0.2, 0.3, 0.4])
    bright = [Light([0.0, 0.0, 1.0], ambient=1.0, diffuse=2.0) for _ in range(3)]
    out = shade([[0.0, 0.0, 0.0]], [UP], [0.0, 0.0, 1.0], bright, material)
    np.testing.assert_array_equal(out, [[1.0, 1.0, 1.0]])
    dark = shade([[0.0, 0.0, 0.0]], [UP], [0.0, 0.0, 1.0], [], material)
    np.testing.assert_allclose(dark, [[0.2, 0.3, 0.4]])


def test_shade_light_behind_the_surface_leaves_ambient_only():
    light = Light([0.0, 0.0, -3.0], ambient=0.4)
    out = shade([[0.0, 0.0, 0.0]], [UP], [0.0, 0.0, -5.0], light, Material(ka=0.5))
    np.testing.assert_allclose(out, [[0.2, 0.2, 0.2]], atol=1e-15)


def test_shade_rejects_bad_arguments():
    with pytest.raises(ValueError, match=r"normals must have shape \(2, 3\); got \(1, 3\)"):
        shade(np.zeros((2, 3)), [UP], UP, [], Material())
    with pytest.raises(ValueError, match="lights must be Light objects; got tuple at 0"):
        shade([[0, 0, 0]], [UP], UP, [(0, 0, 1)], Material())
    with pytest.raises(ValueError, match="material must be a Material; got dict"):
        shade([[0, 0, 0]], [UP], UP, [], {})
    with pytest.raises(
        ValueError, match="lights must be a Light or a sequence of Lights; got str$"
    ):
        shade([[0, 0, 0]], [UP], UP, "nonsense", Material())
    with pytest.raises(ValueError, match="light.position - points must be non-zero vectors"):
        shade([[0, 0, 0]], [UP], UP, Light([0, 0, 0]), Material())


def test_light_does_not_freeze_the_callers_array():
    position = np.array([1.0, 2.0, 3.0])
    light = Light(position)
    position[0] = 9.0
    assert light.position[0] == 1.0


# --- shade on many points ------------------------------------------------------------------


def test_shade_agrees_with_phong_intensity_over_many_points_in_any_memory_layout():
    # 20,000 points: shade works through them in chunks of a few thousand.
    rng = np.random.default_rng(0)
    points, normals = rng.normal(size=(20_000, 3)), rng.normal(size=(20_000, 3))
    eye = np.array([0.5, -1.0, 9.0])
    lights = [
        Light([3.0, 4.0, 5.0], diffuse=[0.9, 0.5, 0.2], attenuation=(0.3, 0.1, 0.05)),
        Light([-4.0, 1.0, 2.0], specular=0.6),
    ]
    material = Material(ka=0.2, kd=0.5, ks=[0.3, 0.5, 0.7], shininess=9.0, ke=0.01)
    expected = summed_phong(points, normals, eye, lights, material)
    ours = shade(points, normals, eye, lights, material)
    np.testing.assert_allclose(ours, expected, atol=1e-14)
    assert ours.flags.c_contiguous
    transposed = shade(np.asfortranarray(points), normals.T.copy().T, eye, lights, material)
    np.testing.assert_allclose(transposed, expected, atol=1e-14)


def test_shade_constant_attenuation_divides_diffuse_and_specular_only():
    points, normals = [[0.0, 0.0, 0.0]], [UP]
    material = Material(ka=0.5, kd=0.3, ks=0.1)
    light = Light([0.0, 0.0, 3.0], ambient=0.4, attenuation=(4.0, 0.0, 0.0))
    # ambient 0.4·0.5 + (1/4)·(0.3 + 0.1): eye and light straight above
    out = shade(points, normals, [0.0, 0.0, 5.0], light, material)
    np.testing.assert_allclose(out, [[0.3, 0.3, 0.3]], atol=1e-15)
    # c < 1 attenuates by min(1, 1/c) = 1, not 1/c
    weak = Light([0.0, 0.0, 3.0], ambient=0.4, attenuation=(0.5, 0.0, 0.0))
    out = shade(points, normals, [0.0, 0.0, 5.0], weak, material)
    np.testing.assert_allclose(out, [[0.6, 0.6, 0.6]], atol=1e-15)


def test_shade_with_shininess_zero_has_the_full_highlight_wherever_lit():
    # v·r < 0 here, max(0, v·r) = 0, yet 0^0 = 1 on the lit side: the
    # highlight is ks·is; on the unlit side (normal -z) there is none.
    light = Light([1.0, 0.0, 1.0], ambient=0.0, diffuse=0.0, specular=0.5)
    material = Material(ka=0.0, kd=0.0, ks=0.8, shininess=0.0)
    out = shade([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]], [UP, -UP], [1.0, 0.0, 0.2], light, material)
    np.testing.assert_allclose(out, [[0.4, 0.4, 0.4], [0.0, 0.0, 0.0]], atol=1e-15)


def test_shade_names_a_point_on_the_eye_or_a_light_by_its_index_among_all():
    rng = np.random.default_rng(0)
    points, normals = rng.normal(size=(20_000, 3)), rng.normal(size=(20_000, 3))
    eye, light = np.array([0.0, 0.0, 9.0]), Light([3.0, 4.0, 5.0])
    points[17_000] = light.position
    with pytest.raises(ValueError, match="light.position - points .* at index 17000"):
        shade(points, normals, eye, light, Material())
    # The eye is checked first, over every point, as if unchunked.
    points[19_999] = eye
    with pytest.raises(ValueError, match="eye - points .* at index 19999"):
        shade(points, normals, eye, light, Material())
    normals[12_345] = 0.0
    with pytest.raises(ValueError, match="normals must be non-zero .* at index 12345"):
        shade(points, normals, eye, light, Material())


def test_shade_rejects_lights_that_are_not_a_sequence():
    with pytest.raises(
        ValueError, match=r"lights must be a Light or a sequence of Lights; got int"
    ):
        shade([[0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0]], [0.0, 0.0, 5.0], 5, Material())


# --- the one lighting kernel ---------------------------------------------------------------


def test_shade_rows_is_shade_on_component_rows():
    rng = np.random.default_rng(0)
    points, normals = rng.normal(size=(50, 3)), rng.normal(size=(50, 3))
    lights = [Light([3.0, 4.0, 5.0], attenuation=(0.5, 0.1, 0.02)), Light([-4.0, 1.0, 2.0])]
    material = Material(kd=[0.5, 0.4, 0.3], shininess=7.5)
    rows = shade_rows(points.T, normals.T, [0.0, 0.0, 8.0], lights, material)
    assert rows.shape == (3, 50)
    np.testing.assert_allclose(rows.T, shade(points, normals, [0.0, 0.0, 8.0], lights, material))


def test_shade_rows_rejects_points_as_rows_of_three():
    with pytest.raises(ValueError, match=r"points must have shape \(3, N\); got \(2, 4\)"):
        shade_rows(np.zeros((2, 4)), np.zeros((2, 4)), UP, [], Material())


def test_light_rows_is_shade_rows_on_checked_arguments():
    rng = np.random.default_rng(2)
    points, normals = rng.normal(size=(3, 40)), rng.normal(size=(3, 40))
    lights = [Light([3.0, 4.0, 5.0], attenuation=(0.5, 0.1, 0.02)), Light([-4.0, 1.0, 2.0])]
    material = Material(ks=[0.2, 0.5, 0.9], shininess=12.0)
    eye = np.array([0.0, 0.0, 8.0])
    expected = shade_rows(points, normals, eye, lights, material)
    np.testing.assert_allclose(light_rows(points, normals, eye, lights, material), expected)


def test_light_rows_still_rejects_a_point_on_a_light_and_a_zero_normal():
    points = np.array([[0.0, 1.0], [0.0, 1.0], [0.0, 1.0]])
    up = np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 1.0]])
    eye = np.array([0.0, 0.0, 8.0])
    with pytest.raises(ValueError, match="light.position - points must be non-zero.* 1"):
        light_rows(points, up, eye, [Light([1.0, 1.0, 1.0])], Material())
    with pytest.raises(ValueError, match="normals must be non-zero.* 0"):
        light_rows(points, np.zeros((3, 2)), eye, [Light([5.0, 5.0, 5.0])], Material())


# Whole exponents are powers by squaring: one bit (1, 2, 32), odd (3) and even (6, 24, 100)
# ones of several bits; 7.5 is pow.
@pytest.mark.parametrize("shininess", [0.0, 1.0, 2.0, 3.0, 6.0, 7.5, 24.0, 32.0, 100.0])
def test_lambert_and_highlight_is_the_phong_factors(shininess):
    rng = np.random.default_rng(1)
    n, l, v = (rng.normal(size=(3, 200)) for _ in range(3))  # noqa: E741
    n, l, v = (x / np.linalg.norm(x, axis=0) for x in (n, l, v))  # noqa: E741
    diffuse, specular = lambert_and_highlight(n, l, v, shininess)
    ln = np.sum(l * n, axis=0)
    r = 2 * ln * n - l
    expected = np.where(ln > 0, np.maximum(np.sum(v * r, axis=0), 0.0) ** shininess, 0.0)
    np.testing.assert_allclose(diffuse, np.maximum(ln, 0.0), atol=1e-15)
    np.testing.assert_allclose(specular, expected, rtol=1e-13, atol=1e-15)


def test_check_lighting_makes_a_list_and_names_what_is_wrong():
    light = Light([0.0, 0.0, 1.0])
    assert check_lighting(light, Material()) == [light]
    assert check_lighting((light, light), Material()) == [light, light]
    with pytest.raises(
        ValueError, match="lights must be a Light or a sequence of Lights; got bytes"
    ):
        check_lighting(b"lamp", Material())
    with pytest.raises(ValueError, match="material must be a Material; got NoneType"):
        check_lighting([light], None)
