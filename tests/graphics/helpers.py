"""Helpers shared by the tests of graphics/: independent references, no code under test."""

from __future__ import annotations

import numpy as np


def inside_strictly(points, a, b, c, margin):
    """Independent point-in-triangle at pixel centres: sub-area signs, with a margin.

    Returns (inside, undecided): undecided points lie within ``margin`` of an
    edge line, where the top-left rule (not this test) decides.
    """

    def side(p, q, r):
        d = q - p
        length = np.hypot(d[0], d[1])
        return (d[0] * (r[:, 1] - p[1]) - d[1] * (r[:, 0] - p[0])) / length

    s = np.stack([side(a, b, points), side(b, c, points), side(c, a, points)], axis=1)
    orientation = np.sign(side(a, b, c[None, :])[0])
    s *= orientation
    inside = np.all(s > margin, axis=1)
    undecided = np.any(np.abs(s) <= margin, axis=1) & np.all(s > -margin, axis=1)
    return inside, undecided


def pixel_centres(width, height):
    y, x = np.mgrid[0:height, 0:width]
    return np.stack([x.ravel(), y.ravel()], axis=1).astype(float)


def coverage(pixels, width, height):
    count = np.zeros((height, width), dtype=int)
    np.add.at(count, (pixels[:, 1], pixels[:, 0]), 1)
    return count
