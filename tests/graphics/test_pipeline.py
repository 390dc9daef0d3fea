"""Notebook 12's stages: the divide and viewport, the near cut with attributes, a scene as data."""

from __future__ import annotations

import numpy as np
import pytest

from graphics import camera, meshes, textures
from graphics.illumination import Light, Material
from graphics.pipeline import render_scene, to_window
from graphics.render import render, viewport
from graphics.visibility import clip_polygon_near, clip_triangle_near

LIGHT = {"position": [4.0, 5.0, 6.0], "ambient": 0.1, "diffuse": [1.0, 0.9, 0.8], "specular": 0.6}
MATERIAL = {"ka": 0.3, "kd": [0.7, 0.5, 0.3], "ks": 0.4, "shininess": 24.0}


def test_to_window_is_the_divide_then_the_viewport():
    rng = np.random.default_rng(0)
    clip = np.column_stack([rng.uniform(-3, 3, (20, 3)), rng.uniform(0.5, 4.0, 20)])
    expected = viewport(clip[:, :3] / clip[:, 3:], 64, 48)
    np.testing.assert_allclose(to_window(clip, 64, 48), expected, rtol=1e-15)


def test_to_window_refuses_a_point_behind_the_eye():
    with pytest.raises(ValueError, match=r"clip must have w > 0 .*got w = -1 at row 1"):
        to_window([[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, -1.0]], 8, 8)
    with pytest.raises(ValueError, match="clip must have shape"):
        to_window([[0.0, 0.0, 1.0]], 8, 8)


@pytest.mark.parametrize(
    "clip",
    [
        [[0.0, 0.0, 1.0, 1.0], [2.0, 0.0, 1.0, 1.0], [0.0, 2.0, -3.0, 1.0]],
        [[0.0, 0.0, 1.0, 2.0], [2.0, 0.0, -4.0, 1.0], [0.0, 2.0, -3.0, 1.0]],
        [[-1.0, -1.0, 0.5, 2.0], [1.0, -1.0, 0.5, 2.0], [1.0, 1.0, 0.7, 2.5]],
        [[0.0, 0.0, -3.0, 1.0], [1.0, 0.0, -3.0, 1.0], [0.0, 1.0, -2.5, 1.0]],
    ],
)
def test_clip_triangle_near_cuts_as_the_polygon_version_and_blends_the_values_alike(clip):
    clip = np.array(clip)
    values = np.random.default_rng(1).uniform(-1, 1, (3, 5))
    polygon, carried = clip_triangle_near(clip, values)
    np.testing.assert_array_equal(polygon, clip_polygon_near(clip))
    assert carried.shape == (len(polygon), 5)
    # Each output vertex is one blend of the corners, the same for position and values.
    blend = np.linalg.lstsq(clip.T, polygon.T, rcond=None)[0].T
    np.testing.assert_allclose(carried, blend @ values, atol=1e-12)
    np.testing.assert_allclose(blend.sum(axis=1), 1.0, atol=1e-12)


def test_clip_triangle_near_names_a_wrong_argument():
    with pytest.raises(ValueError, match=r"values must have shape \(3, k\); got \(2, 2\)"):
        clip_triangle_near(np.ones((3, 4)), np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r"clip must have shape \(3, 4\)"):
        clip_triangle_near(np.ones((4, 4)), np.zeros((3, 2)))
    with pytest.raises(ValueError, match="values must have at least one column"):
        clip_triangle_near(np.ones((3, 4)), np.zeros((3, 0)))


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_render_scene_is_render_with_the_camera_and_light_spelled_out(shading):
    vertices, faces = meshes.uv_sphere(8, 16)
    uv = textures.spherical_uv(vertices)
    texture = np.random.default_rng(2).uniform(0, 1, (8, 8, 3))
    eye, target, up = [0.5, 1.0, 3.5], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]
    got = render_scene(
        vertices, faces, uv, texture, eye=eye, target=target, up=up, fovy=0.9, near=0.5,
        far=20.0, width=40, height=30, light=LIGHT, material=MATERIAL, shading=shading,
    )  # fmt: skip
    expected = render(
        vertices,
        faces,
        model=np.eye(4),
        view=camera.look_at(eye, target, up),
        projection=camera.perspective(0.9, 40 / 30, 0.5, 20.0),
        width=40,
        height=30,
        lights=Light(LIGHT["position"], ambient=0.1, diffuse=[1.0, 0.9, 0.8], specular=0.6),
        material=Material(ka=0.3, kd=[0.7, 0.5, 0.3], ks=0.4, shininess=24.0),
        shading=shading,
        texture=texture,
        uv=uv,
    )
    np.testing.assert_array_equal(got, expected)
    assert got.max() > 0.2


def test_render_scene_names_a_light_or_material_with_the_wrong_keys():
    vertices, faces = meshes.cube()
    scene = dict(eye=[3, 3, 3], target=[0, 0, 0], up=[0, 1, 0], fovy=1.0, near=0.5, far=10.0)
    with pytest.raises(ValueError, match=r"light must be a dict with the keys position, ambient"):
        render_scene(
            vertices, faces, None, None, **scene, width=8, height=8,
            light={"position": [1, 1, 1]}, material=MATERIAL, shading="flat",
        )  # fmt: skip
    with pytest.raises(ValueError, match=r"material must be a dict .*; got list"):
        render_scene(
            vertices, faces, None, None, **scene, width=8, height=8, light=LIGHT,
            material=[0.1], shading="flat",
        )  # fmt: skip
