"""Rendering a lit sphere: :func:`graphics.render.render` against matplotlib's ``plot_trisurf``.

Both draw the same ~20,000-triangle sphere into a 512 x 512 image: ours with
per-pixel Phong shading (the default :class:`~graphics.illumination.Material`)
into a float array, matplotlib with its own flat shading (depth-sorted
polygons drawn by Agg) into a PNG in memory, which is what a notebook would
otherwise do to show a mesh. Two screen coverages, since our cost grows with
the pixels shaded and matplotlib's mostly with the triangles:

* *small*: our camera at distance 4.5, where the sphere is about as large on
  screen as matplotlib's default 3D axes draw it (about 280 pixels across,
  a quarter of the image);
* *large*: our camera at distance 2.6, where the sphere fills about 80 % of
  the image; matplotlib's axes are zoomed (``set_box_aspect(..., zoom=)``)
  to draw it as large.

Eleven turns each (ours, theirs, ours, ...): a call of ours takes a tenth of
one of matplotlib's, so on a shared machine a change of load falls on one
turn of theirs and several of ours; more turns make the median steadier.

The second line of each row gives the page faults of our calls (median and
range): memory the system hands out afresh costs about 3 us a 4 KiB page
here, and how much of it a call gets depends on what matplotlib left on the
heap before it (see docs/benchmarks.md, the fourth and fifth sessions on
issue 14).
"""

from __future__ import annotations

import io
import os
import resource

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from graphics import meshes  # noqa: E402
from graphics.camera import look_at, perspective  # noqa: E402
from graphics.illumination import Light, Material  # noqa: E402
from graphics.render import render  # noqa: E402

SIZE = 512
# (name, our camera distance, matplotlib's zoom): both draw the sphere about
# as large.
SCENES = [("small", 4.5, 1.0), ("large", 2.6, 1.85)]


def _ours(vertices: np.ndarray, faces: np.ndarray, distance: float):
    kwargs = dict(
        model=np.eye(4),
        view=look_at([0.0, 0.0, distance], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        projection=perspective(np.radians(45.0), 1.0, 0.5, 10.0),
        width=SIZE,
        height=SIZE,
        lights=[Light([3.0, 3.0, 5.0])],
        material=Material(),
        shading="phong",
    )
    return lambda: render(vertices, faces, **kwargs)


def _matplotlib(vertices: np.ndarray, faces: np.ndarray, zoom: float):
    def draw() -> bytes:
        dpi = 100
        fig = plt.figure(figsize=(SIZE / dpi, SIZE / dpi), dpi=dpi)
        ax = fig.add_axes((0, 0, 1, 1), projection="3d")
        ax.plot_trisurf(
            vertices[:, 0],
            vertices[:, 1],
            vertices[:, 2],
            triangles=faces,
            color=(0.7, 0.7, 0.7),
            shade=True,
            linewidth=0,
        )
        ax.set_box_aspect((1, 1, 1), zoom=zoom)
        ax.set_axis_off()
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=dpi)
        plt.close(fig)
        return buffer.getvalue()

    return draw


def _counting_faults(call, faults: list[int]):
    """``call``, recording the page faults (minor: no disk) of each call in ``faults``."""

    def counted():
        before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
        result = call()
        faults.append(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
        return result

    return counted


def _matplotlib_coverage(vertices: np.ndarray, faces: np.ndarray, zoom: float) -> int:
    """How many pixels of matplotlib's PNG the sphere covers (not white)."""
    image = plt.imread(io.BytesIO(_matplotlib(vertices, faces, zoom)()))
    return int(np.count_nonzero(np.any(image[..., :3] < 0.99, axis=2)))


def run(table) -> None:
    vertices, faces = meshes.uv_sphere(71, 142)  # 19,880 triangles
    for name, distance, zoom in SCENES:
        faults: list[int] = []
        ours = _counting_faults(_ours(vertices, faces, distance), faults)
        covered = int(np.count_nonzero(ours().any(axis=2)))
        faults.clear()
        theirs = _matplotlib_coverage(vertices, faces, zoom)
        row = table.compare(
            f"render phong sphere, {name} ({covered / SIZE**2:.0%} of {SIZE}x{SIZE})",
            ours,
            "matplotlib plot_trisurf+png",
            _matplotlib(vertices, faces, zoom),
            goal="<= 0.2x",
            note=f"{covered} pixels shaded; matplotlib's sphere covers {theirs}; "
            f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores",
            repeat=11,
        )
        seconds = row.ours
        print(
            f"    ours {seconds * 1e3:.1f} ms = {seconds / len(faces) * 1e6:.2f} us/triangle, "
            f"{seconds / covered * 1e9:.0f} ns/shaded pixel; page faults a call "
            f"{np.median(faults):.0f} ({min(faults)}-{max(faults)}); load average "
            f"{os.getloadavg()[0]:.1f} after the row (the note's is before it)",
            flush=True,
        )
