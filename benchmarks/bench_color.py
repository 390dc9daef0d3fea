"""Colour conversion and dithering, timed against matplotlib and Pillow."""

from __future__ import annotations

import matplotlib.colors
import numpy as np
from PIL import Image

from benchmarks._harness import Table, median_time
from graphics import color


def run(table: Table) -> None:
    rng = np.random.default_rng(0)
    image = rng.random((1024, 1024, 3))
    table.compare(
        "rgb_to_hsv 1024x1024x3 float64",
        lambda: color.rgb_to_hsv(image),
        "matplotlib rgb_to_hsv",
        lambda: matplotlib.colors.rgb_to_hsv(image),
        goal="ratio <= 0.5",
        note="same work; matplotlib's h is in [0, 1], ours in degrees",
    )

    ramp = np.tile(np.linspace(0.0, 1.0, 512), (512, 1))
    gray = np.clip(ramp + 0.1 * rng.standard_normal((512, 512)), 0.0, 1.0)
    pil_gray = Image.fromarray(np.rint(gray * 255).astype(np.uint8), "L")

    def ours() -> np.ndarray:
        return color.dither_floyd_steinberg(gray)

    absolute = median_time(ours, repeat=3)
    table.compare(
        "dither_floyd_steinberg 512x512",
        ours,
        "Pillow convert('1') (C)",
        lambda: pil_gray.convert("1"),
        goal="under 1 s absolute",
        note=f"ours {absolute:.3f} s absolute; Pillow's default for '1' is Floyd-Steinberg",
        repeat=3,
    )
