"""The pipeline as notebook 12 builds it: its stages, and a whole scene in plain data.

Notebook 12 assembles a renderer from the learner's own functions of
notebooks 01–11. This module is the reference for the two stages it adds
and for the whole picture:

- :func:`to_window`: the perspective divide and the viewport in one step,
  clip space to window ``(x, y, depth)``;
- :func:`graphics.visibility.clip_triangle_near` (in the module of its
  polygon version): the near-plane cut of one triangle with its corners'
  attributes carried along;
- :func:`render_scene`: :func:`graphics.render.render` with the camera given
  as an eye, a target, an up vector and a field of view, and the light and
  the material as dicts, which is how a grader can send a scene to a
  learner's code (only plain data crosses its process boundary).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from graphics._checks import check_points
from graphics.camera import look_at, perspective
from graphics.illumination import Light, Material
from graphics.render import render, viewport

__all__ = ["to_window", "render_scene", "LIGHT_KEYS", "MATERIAL_KEYS"]

LIGHT_KEYS = ("position", "ambient", "diffuse", "specular")
MATERIAL_KEYS = ("ka", "kd", "ks", "shininess")


def to_window(clip: ArrayLike, width: int, height: int) -> np.ndarray:
    """Clip coordinates to window ``(x, y, depth)``: divide by ``w``, then the viewport.

    ``(x, y, z) / w`` is the point in normalized device coordinates, and
    :func:`graphics.render.viewport` maps it to the window: ``x = (x_ndc + 1)
    W / 2``, ``y = (1 - y_ndc) H / 2``, ``depth = (z_ndc + 1) / 2``. Only a
    point with ``w > 0`` is in front of the eye; one with ``w <= 0`` must be
    clipped first (:func:`graphics.visibility.clip_triangle_near`), since
    dividing by it would mirror it into the picture.

    Parameters
    ----------
    clip : array_like, shape (N, 4)
        Points in clip space, each with ``w > 0``.
    width, height : int
        The window size in pixels, at least 1.

    Returns
    -------
    numpy.ndarray, shape (N, 3)
        Window ``x``, ``y`` and depth.

    Raises
    ------
    ValueError
        If ``clip`` is not (N, 4) and finite, a ``w`` is not positive, or a
        size is not a positive integer.

    Examples
    --------
    >>> to_window([[0, 0, 0, 1], [-2, 2, -2, 2]], 200, 100)
    array([[100. ,  50. ,   0.5],
           [  0. ,   0. ,   0. ]])
    """
    c = check_points(clip, "clip", 4)
    behind = np.flatnonzero(c[:, 3] <= 0)
    if len(behind):
        raise ValueError(
            f"clip must have w > 0 (clip points behind the eye first); got w = "
            f"{c[behind[0], 3]:g} at row {behind[0]}"
        )
    return viewport(c[:, :3] / c[:, 3:], width, height)


def _parts(given: Any, keys: tuple[str, ...], name: str) -> dict[str, Any]:
    if not isinstance(given, Mapping) or set(given) != set(keys):
        got = sorted(given) if isinstance(given, Mapping) else type(given).__name__
        raise ValueError(f"{name} must be a dict with the keys {', '.join(keys)}; got {got}")
    return dict(given)


def render_scene(
    vertices: ArrayLike,
    faces: ArrayLike,
    uv: ArrayLike | None,
    texture: ArrayLike | None,
    *,
    eye: ArrayLike,
    target: ArrayLike,
    up: ArrayLike,
    fovy: float,
    near: float,
    far: float,
    width: int,
    height: int,
    light: Mapping[str, Any],
    material: Mapping[str, Any],
    shading: str,
) -> np.ndarray:
    """A scene given in plain data, drawn by :func:`graphics.render.render`.

    The mesh is in world space (the model matrix is the identity); the
    camera is :func:`graphics.camera.look_at` ``(eye, target, up)`` with
    :func:`graphics.camera.perspective` ``(fovy, width / height, near, far)``;
    ``light`` holds a :class:`graphics.illumination.Light`'s ``position``,
    ``ambient``, ``diffuse`` and ``specular``, ``material`` a
    :class:`graphics.illumination.Material`'s ``ka``, ``kd``, ``ks`` and
    ``shininess``. The background is black.

    Parameters
    ----------
    vertices : array_like, shape (V, 3)
        Vertex positions, world space.
    faces : array_like of int, shape (F, 3)
        Triangles, counter-clockwise seen from outside.
    uv : array_like, shape (V, 2), or None
        Texture coordinates per vertex (with ``texture``).
    texture : array_like, shape (h, w, 3), or None
        RGB in [0, 1]; it multiplies the ambient and diffuse light.
    eye, target, up : array_like, shape (3,)
        The camera.
    fovy : float
        The vertical field of view, radians.
    near, far : float
        The clipping planes' distances, ``0 < near < far``.
    width, height : int
        The image size in pixels.
    light, material : dict
        See above; each value a float or an RGB triple (``shininess`` a float).
    shading : {"flat", "gouraud", "phong"}
        As :func:`graphics.render.render`.

    Returns
    -------
    numpy.ndarray, shape (height, width, 3)
        The picture.

    Raises
    ------
    ValueError
        If ``light`` or ``material`` lacks a key or has another, or anything
        :func:`graphics.render.render` refuses.

    Examples
    --------
    >>> from graphics.meshes import cube
    >>> vertices, faces = cube()
    >>> image = render_scene(
    ...     vertices, faces, None, None, eye=[3, 2, 4], target=[0, 0, 0], up=[0, 1, 0],
    ...     fovy=0.8, near=0.5, far=20, width=32, height=24,
    ...     light={"position": [5, 5, 5], "ambient": 0.2, "diffuse": 1.0, "specular": 0.5},
    ...     material={"ka": 0.2, "kd": 0.7, "ks": 0.3, "shininess": 16.0}, shading="flat",
    ... )
    >>> image.shape, bool(image[12, 16].sum() > 0), float(image[0, 0].sum())
    ((24, 32, 3), True, 0.0)
    """
    lit = _parts(light, LIGHT_KEYS, "light")
    made = _parts(material, MATERIAL_KEYS, "material")
    return render(
        vertices,
        faces,
        model=np.eye(4),
        view=look_at(eye, target, up),
        projection=perspective(fovy, width / height, near, far),
        width=width,
        height=height,
        lights=Light(
            lit["position"],
            ambient=lit["ambient"],
            diffuse=lit["diffuse"],
            specular=lit["specular"],
        ),
        material=Material(ka=made["ka"], kd=made["kd"], ks=made["ks"], shininess=made["shininess"]),
        shading=shading,
        texture=texture,
        uv=uv,
    )
