"""Pin every convention of docs/conventions.md: one test per rule."""

from __future__ import annotations

import ast
import importlib
import inspect
from pathlib import Path

import numpy as np
import pytest

from graphics import camera, color, rasterization, transforms, visibility


def test_matrices_act_on_column_vectors():
    np.testing.assert_allclose(
        transforms.rotation_2d(np.pi / 2) @ [1.0, 0.0], [0.0, 1.0], atol=1e-12
    )


def test_compose_applies_the_last_matrix_first():
    move = transforms.translation_2d(1.0, 0.0)
    turn = transforms.rotation_about_2d(np.pi / 2, (0.0, 0.0))
    # Turn (1, 0) to (0, 1) first, then move it right: (1, 1).
    got = transforms.apply(transforms.compose(move, turn), np.array([[1.0, 0.0]]))
    np.testing.assert_allclose(got, [[1.0, 1.0]], atol=1e-12)


def test_rows_are_points():
    points = np.array([[1.0, 0.0], [0.0, 2.0]])
    got = transforms.apply(transforms.rotation_2d(np.pi / 2), points)
    np.testing.assert_allclose(got, [[0.0, 1.0], [-2.0, 0.0]], atol=1e-12)


def test_homogeneous_points_get_w_one():
    np.testing.assert_array_equal(transforms.to_homogeneous([[2.0, 3.0]]), [[2.0, 3.0, 1.0]])


def test_angles_are_radians():
    # A degree-based implementation would rotate by only 0.5 degrees here.
    np.testing.assert_allclose(transforms.rotation_2d(np.pi)[0, 0], -1.0, atol=1e-12)


@pytest.mark.parametrize(
    ("rotation", "source", "target"),
    [
        ("rotation_z", [1, 0, 0], [0, 1, 0]),
        ("rotation_x", [0, 1, 0], [0, 0, 1]),
        ("rotation_y", [0, 0, 1], [1, 0, 0]),
    ],
)
def test_world_is_right_handed(rotation, source, target):
    matrix = getattr(transforms, rotation)(np.pi / 2)
    np.testing.assert_allclose(matrix @ [*source, 1.0], [*target, 1.0], atol=1e-12)


def test_camera_looks_down_negative_z():
    view = camera.look_at((0.0, 0.0, 5.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))
    np.testing.assert_allclose(view @ [0.0, 0.0, 0.0, 1.0], [0.0, 0.0, -5.0, 1.0], atol=1e-12)


def test_near_plane_maps_to_ndc_minus_one_and_far_to_plus_one():
    projection = camera.perspective(np.radians(60.0), 1.5, 1.0, 10.0)
    near = transforms.apply(projection, np.array([[0.0, 0.0, -1.0]]))
    far = transforms.apply(projection, np.array([[0.0, 0.0, -10.0]]))
    np.testing.assert_allclose(near[0, 2], -1.0, atol=1e-12)
    np.testing.assert_allclose(far[0, 2], 1.0, atol=1e-12)


def test_window_depth_is_half_z_ndc_plus_one():
    from graphics.render import viewport

    np.testing.assert_allclose(viewport([[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]], 4, 4)[:, 2], [0, 1])


def test_near_clipping_keeps_z_plus_w_at_least_zero_and_cuts_at_w_near():
    # near = 1, far = 3: the near plane's z + w is exactly 0 in floating point.
    projection = camera.perspective(np.radians(60.0), 1.0, 1.0, 3.0)
    # Camera space: vertex 0 on the near plane, vertex 1 in front, vertex 2 behind the eye.
    points = np.array([[0.0, 0.0, -1.0, 1.0], [1.0, 0.0, -2.0, 1.0], [0.0, 1.0, 2.0, 1.0]])
    clip = points @ projection.T
    assert clip[0, 2] + clip[0, 3] == 0.0
    clipped = visibility.clip_polygon_near(clip)
    assert len(clipped) == 3  # vertex 0 kept once, vertex 1, one cut on edge 1 -> 2
    np.testing.assert_array_equal(clipped[:2], clip[:2])
    np.testing.assert_allclose(clipped[2, 3], 1.0)  # on the near plane, w = near


def test_the_course_samples_a_pixel_half_a_pixel_from_opengl():
    course, _ = camera.pixel_to_ndc(np.arange(4), 0, 4, 4)
    opengl, _ = camera.pixel_to_ndc(np.arange(4) + 0.5, 0.5, 4, 4)
    np.testing.assert_allclose(course, [-1.0, -0.5, 0.0, 0.5])
    np.testing.assert_allclose(opengl, [-0.75, -0.25, 0.25, 0.75])


def test_window_origin_is_top_left_with_y_down():
    np.testing.assert_allclose(camera.pixel_to_ndc(0, 0, 1000, 1000), (-1.0, 1.0))
    np.testing.assert_allclose(camera.pixel_to_ndc(500, 250, 1000, 1000), (0.0, 0.5))


def test_pixel_centre_is_the_integer_point():
    pixels = rasterization.line_midpoint(0, 0, 3, 0)
    np.testing.assert_array_equal(pixels, [[0, 0], [1, 0], [2, 0], [3, 0]])


def test_images_are_indexed_y_then_x():
    # A wide, short rectangle: 6 pixels wide, 2 high.
    mask = rasterization.fill_polygon(
        np.array([[0.5, 0.5], [6.5, 0.5], [6.5, 2.5], [0.5, 2.5]]), 8, 4
    )
    assert mask.shape == (4, 8)
    assert mask.dtype == np.bool_
    assert mask.sum() == 12
    assert mask[1:3, 1:7].all()


def test_smaller_depth_is_nearer():
    # Two triangles covering the same pixels; the one with depth 0.2 must win.
    shape = np.array([[1.0, 1.0], [9.0, 1.0], [1.0, 9.0]])
    near = np.column_stack([shape, np.full(3, 0.2)])
    far = np.column_stack([shape, np.full(3, 0.8)])
    colors = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    for order in ([0, 1], [1, 0]):
        triangles = np.stack([near, far])[order]
        image, depth = visibility.zbuffer(triangles, colors[order], 12, 12)
        np.testing.assert_allclose(image[3, 3], [1.0, 0.0, 0.0])
        np.testing.assert_allclose(depth[3, 3], 0.2)
        assert np.isinf(depth[11, 11])


@pytest.mark.parametrize(
    ("rgb", "hsv"),
    [
        ((1.0, 0.0, 0.0), (0.0, 1.0, 1.0)),
        ((0.0, 1.0, 0.0), (120.0, 1.0, 1.0)),
        ((0.0, 0.0, 1.0), (240.0, 1.0, 1.0)),
        ((0.5, 0.5, 0.5), (0.0, 0.0, 0.5)),
    ],
)
def test_hsv_has_hue_in_degrees(rgb, hsv):
    np.testing.assert_allclose(color.rgb_to_hsv(np.array(rgb)), hsv, atol=1e-12)


def test_hsv_value_is_max_not_hsl_lightness():
    np.testing.assert_allclose(color.rgb_to_hsv(np.array([1.0, 0.0, 0.0]))[2], 1.0)


def test_hsl_is_returned_as_h_s_l_with_hsv_hue():
    # Pink: HSV (0, 0.5, 1); HSL (0, 1, 0.75), where colorsys would say (0, 0.75, 1).
    np.testing.assert_allclose(color.rgb_to_hsl([1.0, 0.5, 0.5]), [0.0, 1.0, 0.75])


def test_grey_is_luma_with_rec709_weights_on_encoded_values():
    np.testing.assert_allclose(color.to_gray(np.eye(3)), [0.2126, 0.7152, 0.0722])
    # Luminance: the same weights, meant for linear values.
    np.testing.assert_allclose(color.luminance(np.eye(3)), color.to_gray(np.eye(3)))


@pytest.mark.parametrize(
    ("call", "dtype"),
    [
        (lambda: transforms.rotation_2d(0.3), np.float64),
        (lambda: transforms.to_homogeneous([[1, 2]]), np.float64),
        (lambda: rasterization.line_dda(0, 0, 5, 2), np.int64),
        (lambda: rasterization.fill_polygon([[0, 0], [4, 0], [0, 4]], 5, 5), np.bool_),
    ],
)
def test_everything_returned_is_an_ndarray_of_the_stated_dtype(call, dtype):
    result = call()
    assert type(result) is np.ndarray
    assert result.dtype == dtype


def test_one_value_by_its_nature_is_a_python_value():
    from graphics import picking, polygons

    triangles = np.array([[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]])
    down = np.array([0.0, 0.0, -1.0])
    hit = picking.pick(np.array([0.25, 0.25, 1.0]), down, triangles)
    assert type(hit) is tuple and type(hit[0]) is int and type(hit[1]) is float
    assert hit == (0, 1.0)
    assert picking.pick(np.array([5.0, 5.0, 1.0]), down, triangles) == (None, np.inf)
    assert type(polygons.ccw([0, 0], [1, 0], [0, 1])) is float
    assert type(polygons.polygon_area([[0, 0], [1, 0], [0, 1]])) is float
    assert type(transforms.transform_kind(np.eye(3))) is str
    assert rasterization.clip_line(0, 2, 3, 2, -1, -1, 1, 1) is None


def test_bad_input_names_the_argument():
    with pytest.raises(ValueError, match=r"eye must have shape \(3,\); got \(2,\)"):
        camera.look_at((0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))


def test_parallel_is_one_sine_for_the_camera_and_for_picking():
    from graphics import picking

    # up at an angle of sine 1e-10 to the gaze: parallel; at 1e-8: not.
    with pytest.raises(ValueError, match="up must not be parallel to the gaze direction"):
        camera.look_at((0.0, 0.0, 5.0), (0.0, 0.0, 0.0), (1e-10, 0.0, 1.0))
    camera.look_at((0.0, 0.0, 5.0), (0.0, 0.0, 0.0), (1e-8, 0.0, 1.0))
    # A ray at the same angles to a triangle's plane: a miss, then a hit.
    triangle = np.array([[[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]]])
    grazing = picking.ray_triangle([-1.0, 0.0, 1e-10], [1.0, 0.0, -1e-10], triangle)
    assert np.isinf(grazing[0])
    assert np.isfinite(picking.ray_triangle([-1.0, 0.0, 1e-8], [1.0, 0.0, -1e-8], triangle)[0])


def test_zero_area_raises_for_one_triangle_and_draws_nothing_in_a_set():
    from graphics import polygons, render, shading
    from graphics.illumination import Light, Material

    a, b, c = [0.0, 0.0], [1.0, 1.0], [2.0, 2.0]
    for call in (
        lambda: rasterization.fill_triangle(a, b, c, 4, 4),
        lambda: polygons.barycentric([0.5, 0.5], a, b, c),
        lambda: shading.face_normals([[*a, 0.0], [*b, 0.0], [*c, 0.0]], [[0, 1, 2]]),
    ):
        with pytest.raises(ValueError, match="non-zero area"):
            call()
    flat = [[[*a, 0.5], [*b, 0.5], [*c, 0.5]]]
    image, depth = visibility.zbuffer(flat, [[1.0, 0.0, 0.0]], 4, 4)
    assert not image.any() and np.isinf(depth).all()
    assert not visibility.scanline_render(flat, [[1.0, 0.0, 0.0]], 4, 4).any()
    drawn = render.render(
        [[*a, 0.0], [*b, 0.0], [*c, 0.0]],
        [[0, 1, 2]],
        model=np.eye(4),
        view=camera.look_at((0.0, 0.0, 5.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
        projection=camera.perspective(1.0, 1.0, 1.0, 10.0),
        width=4,
        height=4,
        lights=Light([0.0, 0.0, 5.0]),
        material=Material(),
    )
    assert not drawn.any()


def test_singular_is_one_condition_number():
    from graphics import picking

    nearly = np.diag([1.0, 1.0, 1e-13, 1.0])  # condition number 1e13
    with pytest.raises(ValueError, match="must be invertible; got a singular matrix"):
        transforms.normal_matrix(nearly)
    with pytest.raises(ValueError, match="projection @ view must be invertible"):
        picking.unproject([0.0, 0.0, 0.0], nearly, np.eye(4))
    transforms.normal_matrix(np.diag([1.0, 1.0, 1e-11, 1.0]))  # 1e11: invertible


_MODULES = sorted(
    path.stem
    for path in (Path(__file__).parents[1] / "graphics").glob("*.py")
    if path.stem not in ("__init__", "__main__")
)


@pytest.mark.parametrize("name", _MODULES)
def test_every_module_lists_its_public_names_in_all(name):
    module = importlib.import_module(f"graphics.{name}")
    assert all(hasattr(module, n) for n in module.__all__)
    defined = {
        n
        for n, value in vars(module).items()
        if not n.startswith("_")
        and (inspect.isfunction(value) or inspect.isclass(value))
        and value.__module__ == module.__name__
    }
    assert defined <= set(module.__all__), defined - set(module.__all__)


@pytest.mark.parametrize("name", _MODULES)
def test_no_module_imports_another_modules_private_names(name):
    # What modules share is public, or lives in the private helper modules.
    shared = {"graphics._checks", "graphics._geometry"}
    tree = ast.parse((Path(__file__).parents[1] / "graphics" / f"{name}.py").read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module not in shared:
            private = [a.name for a in node.names if a.name.startswith("_")]
            assert not private, f"{name} imports {private} from {node.module}"
