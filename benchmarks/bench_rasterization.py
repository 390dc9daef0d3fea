"""Rasterization against scikit-image's ``skimage.draw``.

``fill_polygon`` on a 1,000-vertex star in a 1024×1024 image against
``skimage.draw.polygon`` (which tests every pixel of the bounding box against
every edge), and ``line_midpoint`` against ``skimage.draw.line`` (Cython
Bresenham) on long and short lines.
"""

from __future__ import annotations

import numpy as np
from skimage.draw import line, polygon

from graphics.rasterization import fill_polygon, line_midpoint


def star(n: int, size: int) -> np.ndarray:
    """A star with n vertices alternating between two radii, centred in the image."""
    angles = np.linspace(0, 2 * np.pi, n, endpoint=False)
    radius = np.where(np.arange(n) % 2 == 0, 0.48 * size, 0.2 * size)
    return np.c_[size / 2 + radius * np.cos(angles), size / 2 + radius * np.sin(angles)]


def run(table) -> None:
    size = 1024
    vertices = star(1000, size)
    table.compare(
        "fill_polygon, 1,000-vertex star, 1024x1024",
        lambda: fill_polygon(vertices, size, size),
        "skimage.draw.polygon",
        lambda: polygon(vertices[:, 1], vertices[:, 0], (size, size)),
        goal="<= 0.1x",
        repeat=3,
    )
    table.compare(
        "line_midpoint, 1,000 pixels",
        lambda: line_midpoint(3, 7, 1002, 444),
        "skimage.draw.line",
        lambda: line(7, 3, 444, 1002),
        goal="<= 2x",
    )
    table.compare(
        "line_midpoint, 100 pixels (steep)",
        lambda: line_midpoint(3, 7, 46, 106),
        "skimage.draw.line",
        lambda: line(7, 3, 106, 46),
        goal="<= 10x",
    )
