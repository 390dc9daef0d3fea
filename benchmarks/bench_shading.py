"""Vertex normals of a ~100,000-face sphere: graphics.shading against trimesh."""

from __future__ import annotations

import numpy as np
import trimesh

from graphics import meshes
from graphics.shading import face_normals, vertex_normals


def run(table) -> None:
    vertices, faces = meshes.uv_sphere(225, 224)  # 100,352 faces
    mesh = trimesh.Trimesh(vertices, faces, process=False)

    def theirs() -> np.ndarray:
        # Clear the cache so face normals, corner angles and the sparse
        # incidence matrix are recomputed from the arrays, as ours does.
        mesh._cache.clear()
        return mesh.vertex_normals

    assert np.allclose(vertex_normals(vertices, faces), theirs(), atol=1e-10)
    table.compare(
        f"vertex_normals angle, UV sphere {len(faces):,} faces",
        lambda: vertex_normals(vertices, faces, "angle"),
        "trimesh vertex_normals",
        theirs,
        goal="no slower",
        note="trimesh cache cleared each call; ours includes input checks",
    )
    table.compare(
        f"vertex_normals area, UV sphere {len(faces):,} faces",
        lambda: vertex_normals(vertices, faces, "area"),
        "trimesh vertex_normals",
        theirs,
        note="area weighting needs no corner angles",
    )
    table.compare(
        f"face_normals, UV sphere {len(faces):,} faces",
        lambda: face_normals(vertices, faces),
        "trimesh.triangles.normals",
        lambda: trimesh.triangles.normals(vertices[faces]),
        goal="no slower",
        note="theirs from gathered triangles, no index checks",
    )
