"""Notebook 12, your renderer: the questions and their cases.

The notebook is built from the learner's own functions of notebooks 01–11
(``USES``): when grading, their cells run first in the child, each notebook
in its own namespace, and their graded functions are brought in
(:mod:`grader.mine`), so ``render_scene`` draws with the learner's own
``look_at``, ``clip_polygon_near``, ``fill_triangle``, ``phong_intensity`` and
the rest. A function written again in notebook 12 wins.

Graded (points): ``to_window`` (2), ``clip_triangle_near`` (3),
``render_scene`` (10).

- ``to_window`` is :func:`graphics.pipeline.to_window`, within
  ``ATOL``/``RTOL``; it must raise ``ValueError`` for a point with ``w <= 0``
  (one case).
- ``clip_triangle_near`` is :func:`graphics.visibility.clip_triangle_near`:
  the polygon of ``clip_polygon_near`` and each of its vertices' attributes,
  blended as the position is; compared as one polygon whose rows are ``(x,
  y, z, w, values...)``, starting anywhere along the same cycle, within
  ``ATOL``/``RTOL``.
- ``render_scene`` is compared with :func:`graphics.pipeline.render_scene`
  (:func:`graphics.render.render`) as a picture (see
  ``IMAGE_TOLERANCE``), on scenes chosen so that a pipeline without the
  near-plane clip, with affine texture coordinates or with the depth test
  the wrong way round loses them: at most ``IMAGE_TOLERANCE["max_bad_fraction"]``
  (0.5 %) of the pixels may differ by more than 0.02 in a channel. Six scenes
  (two public) and two views of the last from eyes drawn from the secret.
"""

from __future__ import annotations

import numpy as np
import pytest

from grader import hidden
from grader.compare import assert_close, assert_image_close, assert_raises, assert_same_cycle
from grader.plugin import public, question
from grader.questions import ATOL, RTOL
from graphics import camera, meshes
from graphics import pipeline as ref
from graphics.visibility import clip_triangle_near

NOTEBOOK = "12_your_renderer"
REFERENCE_MODULES = ("graphics.pipeline", "graphics.visibility")
USES = (
    "01_transformations_2d",
    "02_transformations_3d",
    "03_camera_and_projection",
    "04_picking",
    "05_triangulation_and_barycentric",
    "06_color",
    "07_illumination",
    "08_shading",
    "09_textures",
    "10_visible_surfaces",
    "11_rasterization",
)


def _hidden(key: int) -> np.random.Generator:
    """Inputs of hidden cases, drawn from the instructor's secret at grading time."""
    return hidden.rng(NOTEBOOK, key)


# --- The perspective divide and the viewport -----------------------------------


def _clip_points(seed: int, n: int) -> np.ndarray:
    """Clip coordinates of random points in front of a random perspective camera."""
    rng = _hidden(seed)
    eye = rng.uniform(-2.0, 2.0, 3)
    points = eye + np.array([0.0, 0.0, -6.0]) + rng.uniform(-3.0, 3.0, (n, 3))
    m = camera.perspective(rng.uniform(0.6, 1.4), rng.uniform(0.75, 1.6), 0.5, 40.0) @ (
        camera.look_at(eye, eye + np.array([0.0, 0.0, -1.0]), [0.0, 1.0, 0.0])
    )
    return np.column_stack([points, np.ones(n)]) @ m.T


@question("to_window", points=2)
@pytest.mark.parametrize(
    "clip, width, height",
    [
        public(
            np.array([[0.0, 0.0, 0.0, 1.0], [-2.0, 2.0, -2.0, 2.0], [1.0, -1.0, 1.0, 1.0]]),
            200,
            100,
            id="centre and corners",
        ),
        public(np.array([[1.0, 2.0, 3.0, 4.0]]), 64, 48, id="w = 4"),
        pytest.param(_clip_points(0, 12), 160, 120, id="random"),
        pytest.param(_clip_points(1, 5), 31, 77, id="random, odd sizes"),
    ],
)
def test_to_window(submission, clip, width, height):
    expected = ref.to_window(clip, width, height)
    assert_close(submission.to_window(clip, width, height), expected, atol=ATOL, rtol=RTOL)


@question("to_window", points=2)
def test_to_window_rejects_a_point_behind_the_eye(submission):
    clip = np.array([[0.0, 0.0, 0.0, 1.0], [0.5, 0.5, -2.0, -1.0]])
    assert_raises(submission.to_window, clip, 64, 48)


# --- Clipping one triangle and its attributes against the near plane -------------


def _rows(answer) -> np.ndarray:
    """The learner's ``(polygon, values)`` as one array of rows, or the answer itself."""
    if isinstance(answer, tuple) and len(answer) == 2:
        polygon, values = (np.asarray(a, dtype=float) for a in answer)
        if polygon.ndim == 2 and values.ndim == 2 and len(polygon) == len(values):
            return np.hstack([polygon, values])
    return answer


ONE_BEHIND = np.array([[0.0, 0.0, 1.0, 1.0], [2.0, 0.0, 1.0, 1.0], [0.0, 2.0, -3.0, 1.0]])
TWO_BEHIND = np.array([[0.0, 0.0, 1.0, 2.0], [2.0, 0.0, -4.0, 1.0], [0.0, 2.0, -3.0, 1.0]])
IN_FRONT = np.array([[-1.0, -1.0, 0.5, 2.0], [1.0, -1.0, 0.5, 2.0], [1.0, 1.0, 0.7, 2.5]])
BEHIND = np.array([[0.0, 0.0, -3.0, 1.0], [1.0, 0.0, -3.0, 1.0], [0.0, 1.0, -2.5, 1.0]])
UV = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])


def _random_triangle(seed: int, k: int) -> tuple[np.ndarray, np.ndarray]:
    """A random triangle crossing the near plane of a camera, and k attributes per corner."""
    rng = _hidden(seed)
    world = np.array([0.0, 0.0, -1.0]) + rng.uniform(-1.5, 1.5, (3, 3))
    world[0, 2], world[1, 2] = -3.0, 1.0  # one corner far in front, one behind the eye
    m = camera.perspective(1.0, 1.3, 0.5, 30.0)
    return np.column_stack([world, np.ones(3)]) @ m.T, rng.uniform(-1.0, 1.0, (3, k))


@question("clip_triangle_near", points=3)
@pytest.mark.parametrize(
    "clip, values",
    [
        public(ONE_BEHIND, UV, id="one corner behind, uv"),
        public(IN_FRONT, UV, id="wholly in front"),
        pytest.param(TWO_BEHIND, UV, id="two corners behind"),
        pytest.param(BEHIND, UV, id="wholly behind"),
        pytest.param(ONE_BEHIND[::-1].copy(), np.eye(3), id="reversed, three attributes"),
        pytest.param(*_random_triangle(2, 1), id="random, one attribute"),
        pytest.param(*_random_triangle(3, 8), id="random, eight attributes"),
    ],
)
def test_clip_triangle_near(submission, clip, values):
    expected = np.hstack(clip_triangle_near(clip, values))
    got = _rows(submission.clip_triangle_near(clip, values))
    assert_same_cycle(got, expected, atol=ATOL, rtol=RTOL)


@question("clip_triangle_near", points=3)
def test_clip_triangle_near_rejects_values_that_are_not_one_row_per_corner(submission):
    assert_raises(submission.clip_triangle_near, ONE_BEHIND, np.zeros((2, 2)))


# --- The whole picture: render_scene against graphics.render -----------------------

# A case passes when at most this share of the pixels differ by more than ATOL in some
# channel. A pipeline built as the notebook teaches draws the reference's very fragments
# (the largest difference measured is below 1e-12); the smallest share a wrong stage
# costs on these scenes is 3.7 % (the depth test reversed, on the torus), most 10-29 %
# (docs/notebook-12.md).
IMAGE_TOLERANCE = {"atol": 0.02, "max_bad_fraction": 0.005}
SIZE = {"width": 96, "height": 72}


def _checker(n: int = 8, size: int = 64) -> np.ndarray:
    """A checkerboard texture of n × n squares in two colours, (size, size, 3)."""
    i = np.arange(size) * n // size
    odd = (i[:, None] + i[None, :]) % 2 == 1
    return np.where(odd[..., None], [0.95, 0.85, 0.3], [0.2, 0.35, 0.8])


LIGHT = {"position": [3.0, -4.0, 5.0], "ambient": 0.2, "diffuse": 1.0, "specular": 1.0}
COLOURED = {
    "position": [-2.0, -3.0, 4.0],
    "ambient": [0.1, 0.1, 0.15],
    "diffuse": [1.0, 0.9, 0.7],
    "specular": [1.0, 1.0, 0.9],
}
MATTE = {"ka": 0.3, "kd": 0.7, "ks": 0.4, "shininess": 16.0}
SHINY = {"ka": [0.2, 0.3, 0.3], "kd": [0.3, 0.6, 0.9], "ks": 0.8, "shininess": 60.0}
CAMERA = {
    "target": [0.0, 0.0, 0.0],
    "up": [0.0, 0.0, 1.0],
    "fovy": float(np.radians(45.0)),
    "near": 0.5,
    "far": 20.0,
    **SIZE,
}


def _scene(vertices, faces, eye, light, material, shading, uv=None, texture=None, **camera):
    return {
        "vertices": np.asarray(vertices, dtype=float),
        "faces": np.asarray(faces, dtype=np.int64),
        "uv": uv,
        "texture": texture,
        **(CAMERA | camera | {"eye": eye}),
        "light": light,
        "material": material,
        "shading": shading,
    }


def _pair() -> tuple[np.ndarray, np.ndarray]:
    """A cube partly behind a ball: a depth test the wrong way round shows the cube."""
    cube_v, cube_f = meshes.cube()
    ball_v, ball_f = meshes.uv_sphere(10, 20, 0.8)
    vertices = np.concatenate([cube_v * 0.9 + [0.0, 1.2, 0.0], ball_v + [0.3, -0.6, 0.4]])
    return vertices, np.concatenate([cube_f, ball_f + len(cube_v)])


def _scenes() -> dict[str, dict]:
    sphere = meshes.uv_sphere(12, 24)
    torus = meshes.torus(1.0, 0.4, 24, 12)
    floor_v, floor_f = meshes.plane(8.0, 4)
    quad_v, quad_f = meshes.plane(2.0, 1)
    return {
        "gouraud sphere": _scene(*sphere, [2.0, -2.4, 1.4], LIGHT, MATTE, "gouraud"),
        "phong sphere": _scene(*sphere, [-1.5, -2.8, 1.2], COLOURED, SHINY, "phong"),
        "flat torus": _scene(*torus, [0.8, -3.2, 0.9], LIGHT, MATTE, "flat"),
        # A square seen at a grazing angle: affine texture coordinates bend the checks.
        "textured plane": _scene(
            quad_v * [1.0, 4.0, 1.0],
            quad_f,
            [0.0, -4.6, 0.7],
            LIGHT,
            MATTE,
            "phong",
            uv=quad_v[:, :2] / 2.0 + 0.5,
            texture=_checker(8),
        ),
        # A floor running under and behind the eye: its triangles cross the near plane.
        "floor through the near plane": _scene(
            floor_v + [0.0, 0.0, -1.0],
            floor_f,
            [0.3, -1.0, -0.75],
            LIGHT,
            MATTE,
            "gouraud",
            uv=floor_v[:, :2] / 8.0 + 0.5,
            texture=_checker(8),
            target=[0.3, -0.094, -1.173],
            fovy=float(np.radians(60.0)),
        ),
        "cube behind a sphere": _scene(*_pair(), [1.5, -4.0, 2.0], COLOURED, MATTE, "phong"),
    }


def _random_view(seed: int, shading: str) -> dict:
    """The pair, from an eye drawn at random around it, with a random material."""
    rng = _hidden(seed)
    azimuth, elevation = rng.uniform(-2.4, -0.8), rng.uniform(0.2, 0.7)
    distance = rng.uniform(3.8, 5.0)
    eye = distance * np.array(
        [
            np.cos(elevation) * np.cos(azimuth),
            np.cos(elevation) * np.sin(azimuth),
            np.sin(elevation),
        ]
    )
    material = {
        "ka": rng.uniform(0.1, 0.3),
        "kd": rng.uniform(0.3, 0.9, 3),
        "ks": rng.uniform(0.2, 0.8),
        "shininess": rng.uniform(8.0, 80.0),
    }
    return _scene(*_pair(), eye, COLOURED, material, shading)


SCENES = _scenes()
PUBLIC_SCENES = ("gouraud sphere", "textured plane")


@question("render_scene", points=10)
@pytest.mark.parametrize(
    "scene",
    [
        *(
            (public if name in PUBLIC_SCENES else pytest.param)(scene, id=name)
            for name, scene in SCENES.items()
        ),
        pytest.param(_random_view(4, "phong"), id="random view, phong"),
        pytest.param(_random_view(5, "flat"), id="random view, flat"),
    ],
)
def test_render_scene(submission, scene):
    expected = ref.render_scene(**scene)
    assert_image_close(submission.render_scene(**scene), expected, **IMAGE_TOLERANCE)
