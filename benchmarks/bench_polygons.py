"""Ear clipping: ``triangulate`` against mapbox's earcut, in C++ and in pure Python.

Anchors: ``mapbox_earcut`` (the C++ earcut.hpp behind a numpy binding) and
``earcut`` 1.1.5 from PyPI (a line-by-line pure-Python port of earcut.js). Both
clip ears and speed up the ear test with a z-order curve; ours keeps the
reflex vertices in a grid. Inputs are prepared outside the timed calls in
each library's own format (an (N, 2) array and a ring-end array for the C++
binding, a flat list of floats for the port).

Polygons: a regular star (half of its vertices reflex) and a random simple
polygon (one random angle in each of N equal sectors, random radius: star-shaped
about the origin, so simple). The pure-Python port takes about ten seconds at
10,000 vertices, so those rows time it with fewer repeats.
"""

from __future__ import annotations

import numpy as np
from earcut.earcut import earcut as earcut_port
from mapbox_earcut import triangulate_float64

from graphics.polygons import triangulate, triangulate_naive


def star_polygon(n: int) -> np.ndarray:
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    r = np.where(np.arange(n) % 2 == 0, 1.0, 0.5)
    return np.column_stack([r * np.cos(t), r * np.sin(t)])


def random_polygon(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = (np.arange(n) + rng.uniform(0.0, 1.0, n)) * (2.0 * np.pi / n)
    r = rng.uniform(0.2, 1.0, n)
    return np.column_stack([r * np.cos(t), r * np.sin(t)])


def _summary(polygon: np.ndarray, triangles: np.ndarray) -> tuple[int, float]:
    a, b, c = (polygon[triangles[:, k]] for k in range(3))
    cross = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    return len(triangles), 0.5 * float(np.abs(cross).sum())


def run(table) -> None:
    for n in (1_000, 10_000):
        for shape, polygon in (("star", star_polygon(n)), ("random", random_polygon(n))):
            rings = np.array([n], dtype=np.uint32)
            flat = polygon.ravel().tolist()
            ours = _summary(polygon, triangulate(polygon))
            theirs = _summary(polygon, triangulate_float64(polygon, rings).reshape(-1, 3))
            same = ours[0] == theirs[0] and np.isclose(ours[1], theirs[1], rtol=1e-12)
            table.compare(
                f"triangulate: {shape} polygon, {n:,} vertices",
                lambda polygon=polygon: triangulate(polygon),
                "mapbox_earcut (C++)",
                lambda polygon=polygon, rings=rings: triangulate_float64(polygon, rings),
                goal="ratio <= 20 at 10,000" if n == 10_000 else "",
                note=f"same count and area: {same}",
            )
            table.compare(
                f"triangulate: {shape} polygon, {n:,} vertices",
                lambda polygon=polygon: triangulate(polygon),
                "earcut 1.1.5 (pure Python)",
                lambda flat=flat: earcut_port(flat),
                goal="ratio < 1",
                repeat=1 if n == 10_000 else 5,
            )
    polygon = random_polygon(300)
    table.compare(
        "triangulate_naive: random polygon, 300 vertices",
        lambda: triangulate_naive(polygon),
        "triangulate (ours, O(n^2))",
        lambda: triangulate(polygon),
        note="the notebook's O(n^3) vs O(n^2) comparison; a note, no goal",
    )
