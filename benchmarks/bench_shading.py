"""Vertex normals of a ~100,000-face sphere: graphics.shading against trimesh."""

from __future__ import annotations

import numpy as np
import trimesh

from graphics.shading import face_normals, vertex_normals


def uv_sphere(n_lat: int, n_lon: int) -> tuple[np.ndarray, np.ndarray]:
    """Unit UV sphere, one vertex per pole; 2 * n_lon * (n_lat - 1) faces."""
    theta = np.linspace(0, np.pi, n_lat + 1)[1:-1]
    phi = np.linspace(0, 2 * np.pi, n_lon, endpoint=False)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    ring = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], axis=-1)
    vertices = np.vstack([[0, 0, 1], ring.reshape(-1, 3), [0, 0, -1]])
    south = len(vertices) - 1
    i, j = np.meshgrid(np.arange(n_lat - 2), np.arange(n_lon), indexing="ij")
    a = 1 + i * n_lon + j
    b = 1 + (i + 1) * n_lon + j
    c = 1 + (i + 1) * n_lon + (j + 1) % n_lon
    d = 1 + i * n_lon + (j + 1) % n_lon
    band = np.concatenate([np.stack([a, b, c], -1), np.stack([a, c, d], -1)]).reshape(-1, 3)
    j = np.arange(n_lon)
    top = np.stack([np.zeros(n_lon, int), 1 + j, 1 + (j + 1) % n_lon], -1)
    last = 1 + (n_lat - 2) * n_lon
    bottom = np.stack([np.full(n_lon, south), last + (j + 1) % n_lon, last + j], -1)
    return vertices, np.concatenate([top, band, bottom])


def run(table) -> None:
    vertices, faces = uv_sphere(225, 224)  # 100,352 faces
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
