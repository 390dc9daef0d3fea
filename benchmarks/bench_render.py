"""Rendering a lit sphere: :func:`graphics.render.render` against matplotlib's ``plot_trisurf``.

Both draw the same ~20,000-triangle sphere into a 512 x 512 image: ours with
per-pixel Phong shading into a float array, matplotlib with its own flat
shading (depth-sorted polygons drawn by Agg) into a PNG in memory, which is
what a notebook would otherwise do to show a mesh. Our camera stands at
distance 4.5 so that the sphere is about as large on screen as matplotlib's
default 3D axes draw it (about 280 pixels across): both fill a similar
number of pixels.
"""

from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from benchmarks._harness import median_time  # noqa: E402
from graphics import meshes  # noqa: E402
from graphics.camera import look_at, perspective  # noqa: E402
from graphics.illumination import Light, Material  # noqa: E402
from graphics.render import render  # noqa: E402

SIZE = 512


def _ours(vertices: np.ndarray, faces: np.ndarray):
    kwargs = dict(
        model=np.eye(4),
        view=look_at([0.0, 0.0, 4.5], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        projection=perspective(np.radians(45.0), 1.0, 0.5, 10.0),
        width=SIZE,
        height=SIZE,
        lights=[Light([3.0, 3.0, 5.0])],
        material=Material(kd=[0.8, 0.3, 0.2]),
        shading="phong",
    )
    return lambda: render(vertices, faces, **kwargs)


def _matplotlib(vertices: np.ndarray, faces: np.ndarray):
    def draw() -> bytes:
        dpi = 100
        fig = plt.figure(figsize=(SIZE / dpi, SIZE / dpi), dpi=dpi)
        ax = fig.add_axes((0, 0, 1, 1), projection="3d")
        ax.plot_trisurf(
            vertices[:, 0],
            vertices[:, 1],
            vertices[:, 2],
            triangles=faces,
            color=(0.8, 0.3, 0.2),
            shade=True,
            linewidth=0,
        )
        ax.set_axis_off()
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=dpi)
        plt.close(fig)
        return buffer.getvalue()

    return draw


def run(table) -> None:
    vertices, faces = meshes.uv_sphere(71, 142)  # 19,880 triangles
    ours = _ours(vertices, faces)
    covered = int(np.count_nonzero(ours().any(axis=2)))
    # The note needs our time before the row is printed: timed once more here,
    # the same way the table times it.
    seconds = median_time(ours)
    table.compare(
        f"render phong sphere {len(faces)} tris {SIZE}x{SIZE}",
        ours,
        "matplotlib plot_trisurf+png",
        _matplotlib(vertices, faces),
        goal="<= 0.2x",
        note=(
            f"ours {seconds * 1e3:.1f} ms = {seconds / len(faces) * 1e6:.2f} us/triangle, "
            f"{seconds / SIZE**2 * 1e9:.0f} ns/image pixel, "
            f"{seconds / covered * 1e9:.0f} ns/shaded pixel ({covered} shaded)"
        ),
        repeat=3,
    )
