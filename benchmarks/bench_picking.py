"""Picking: one ray against many triangles, ours against a textbook Möller–Trumbore.

The anchor is written here, the straightforward numpy transcription of
Möller and Trumbore (1997): two cross products with ``np.cross``, dot products
as ``(a * b).sum(axis=1)``, no input validation. Ours validates its input
(finite values, non-degenerate triangles) and still has to keep up.
"""

from __future__ import annotations

import numpy as np

from graphics.picking import pick


def textbook_pick(
    origin: np.ndarray, direction: np.ndarray, triangles: np.ndarray
) -> tuple[int | None, float]:
    """Möller–Trumbore as the paper writes it, vectorized over triangles."""
    v0, v1, v2 = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    edge1 = v1 - v0
    edge2 = v2 - v0
    pvec = np.cross(direction, edge2)
    det = (edge1 * pvec).sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv_det = 1.0 / det
        tvec = origin - v0
        u = (tvec * pvec).sum(axis=1) * inv_det
        qvec = np.cross(tvec, edge1)
        v = (direction * qvec).sum(axis=1) * inv_det
        t = (edge2 * qvec).sum(axis=1) * inv_det
    hit = (np.abs(det) > 1e-8) & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 1e-9)
    t = np.where(hit, t, np.inf)
    index = int(np.argmin(t))
    if np.isinf(t[index]):
        return None, float("inf")
    return index, float(t[index])


def scene(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``n`` small random triangles in the unit cube and a ray through it."""
    rng = np.random.default_rng(seed)
    centres = rng.uniform(-1.0, 1.0, size=(n, 1, 3))
    # Larger triangles in smaller scenes, so that the ray still hits a few.
    triangles = centres + rng.normal(scale=0.05 * np.sqrt(100_000 / n), size=(n, 3, 3))
    origin = np.array([0.0, 0.0, 3.0])
    direction = np.array([0.05, -0.02, -1.0])
    return origin, direction / np.linalg.norm(direction), triangles


def run(table) -> None:
    for n in (100_000, 1_000):
        origin, direction, triangles = scene(n)
        ours = pick(origin, direction, triangles)
        theirs = textbook_pick(origin, direction, triangles)
        agree = ours[0] == theirs[0] and np.isclose(ours[1], theirs[1])
        table.compare(
            f"pick: 1 ray x {n:,} triangles",
            lambda o=origin, d=direction, t=triangles: pick(o, d, t),
            "textbook numpy Moller-Trumbore",
            lambda o=origin, d=direction, t=triangles: textbook_pick(o, d, t),
            goal="ratio <= 1" if n == 100_000 else "",
            note=f"ours validates input; same hit: {agree} (index {ours[0]})",
        )
