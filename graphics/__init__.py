"""The course's reference implementation: one module per lecture topic.

Import the module you need; nothing is imported for you, so ``import
graphics`` stays cheap and has no side effects::

    from graphics import transforms, camera, picking, polygons
    from graphics import color, illumination, shading, textures
    from graphics import rasterization, visibility, meshes, render, pipeline

Conventions (column vectors, rows as points, radians, right-handed world with
the camera looking down -z, window origin top-left, smaller depth is nearer,
RGB in [0, 1], HSV with h in degrees) are stated once in
``docs/conventions.md``.
"""

__all__ = [
    "transforms",
    "camera",
    "picking",
    "polygons",
    "color",
    "illumination",
    "shading",
    "textures",
    "rasterization",
    "visibility",
    "meshes",
    "render",
    "pipeline",
]
