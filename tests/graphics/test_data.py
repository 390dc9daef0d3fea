"""The meshes that come with the package (graphics/data): what notebook 12's demo reads."""

from __future__ import annotations

import fnmatch
import tomllib
from importlib.resources import files
from pathlib import Path

import numpy as np

from graphics.meshes import load_obj
from graphics.shading import face_normals, vertex_normals

ROOT = Path(__file__).resolve().parents[2]
HILLS = files("graphics") / "data" / "hills.obj"


def test_the_hills_are_a_9_by_9_height_field_of_128_triangles():
    vertices, faces = load_obj(HILLS)
    assert vertices.shape == (81, 3) and faces.shape == (128, 3)
    grid = np.linspace(-2.0, 2.0, 9)
    np.testing.assert_allclose(np.unique(vertices[:, 0]), grid, atol=1e-6)
    np.testing.assert_allclose(np.unique(vertices[:, 1]), grid, atol=1e-6)


def test_every_hills_face_turns_up_and_every_vertex_has_a_normal():
    # Counter-clockwise seen from above (what culling keeps from the demo's eyes), no face of
    # zero area, and every vertex in a face: a learner's vertex_normals raises otherwise.
    vertices, faces = load_obj(HILLS)
    assert np.all(face_normals(vertices, faces)[:, 2] > 0.5)
    assert np.array_equal(np.unique(faces), np.arange(len(vertices)))
    assert np.all(vertex_normals(vertices, faces)[:, 2] > 0.5)


def test_the_meshes_are_package_data():
    # A wheel (Gradescope's, a learner's pip install) carries only what package-data names.
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    patterns = config["tool"]["setuptools"]["package-data"]["graphics"]
    data = sorted(p.name for p in (ROOT / "graphics" / "data").iterdir() if p.is_file())
    assert data == ["hills.obj"]
    assert all(any(fnmatch.fnmatch(f"data/{name}", p) for p in patterns) for name in data)
