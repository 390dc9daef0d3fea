"""Tests of graphics.shading: face and vertex normals, back faces, interpolation."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from graphics import meshes
from graphics.shading import (
    WEIGHTINGS,
    backface_mask,
    face_normals,
    interpolate,
    split_creases,
    vertex_normals,
)

# --------------------------------------------------------------------------
# Small meshes built here, independent of graphics.meshes
# --------------------------------------------------------------------------


def unit_cube() -> tuple[np.ndarray, np.ndarray]:
    """The cube [0, 1]^3; each square (a, b, c, d), CCW from outside, split along a-c."""
    vertices = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)

    def index(x: int, y: int, z: int) -> int:
        return 4 * x + 2 * y + z

    squares = [
        [index(1, 0, 0), index(1, 1, 0), index(1, 1, 1), index(1, 0, 1)],  # +x
        [index(0, 0, 0), index(0, 0, 1), index(0, 1, 1), index(0, 1, 0)],  # -x
        [index(0, 1, 0), index(0, 1, 1), index(1, 1, 1), index(1, 1, 0)],  # +y
        [index(0, 0, 0), index(1, 0, 0), index(1, 0, 1), index(0, 0, 1)],  # -y
        [index(0, 0, 1), index(1, 0, 1), index(1, 1, 1), index(0, 1, 1)],  # +z
        [index(0, 0, 0), index(0, 1, 0), index(1, 1, 0), index(1, 0, 0)],  # -z
    ]
    faces = []
    for a, b, c, d in squares:
        faces += [[a, b, c], [a, c, d]]
    return vertices, np.array(faces)


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def angle_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    b = b / np.linalg.norm(b, axis=-1, keepdims=True)
    return np.arccos(np.clip(np.sum(a * b, axis=-1), -1, 1))


# --------------------------------------------------------------------------
# face_normals
# --------------------------------------------------------------------------


def test_face_normal_follows_right_hand_rule():
    vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    np.testing.assert_allclose(face_normals(vertices, [[0, 1, 2]]), [[0, 0, 1]])
    np.testing.assert_allclose(face_normals(vertices, [[1, 0, 2]]), [[0, 0, -1]])


def test_face_normals_are_unit_and_perpendicular_to_edges():
    rng = np.random.default_rng(0)
    vertices = rng.normal(size=(30, 3))
    faces = np.arange(30).reshape(10, 3)
    n = face_normals(vertices, faces)
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-12)
    p = vertices[faces]
    for a, b in [(0, 1), (1, 2), (2, 0)]:
        np.testing.assert_allclose(np.sum(n * (p[:, b] - p[:, a]), axis=1), 0.0, atol=1e-12)


def test_cube_face_normals_point_outwards():
    vertices, faces = unit_cube()
    n = face_normals(vertices, faces)
    outward = vertices[faces].mean(axis=1) - 0.5
    assert np.all(np.sum(n * outward, axis=1) > 0)


def test_face_normals_rejects_out_of_range_index():
    with pytest.raises(ValueError, match=r"faces must index vertices in \[0, 2\]; .* face 1"):
        face_normals([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2], [0, 1, 3]])


def test_face_normals_rejects_negative_index():
    with pytest.raises(ValueError, match="faces must index vertices"):
        face_normals([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, -1]])


def test_face_normals_rejects_fractional_index():
    with pytest.raises(ValueError, match="faces must hold integer vertex indices"):
        face_normals([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 1.5]])


def test_face_normals_rejects_zero_area_face():
    vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]]
    with pytest.raises(ValueError, match="degenerate face 1"):
        face_normals(vertices, [[0, 1, 2], [0, 1, 3]])


def test_face_normals_rejects_bad_shape():
    with pytest.raises(ValueError, match=r"faces must have shape \(F, 3\)"):
        face_normals([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [0, 1, 2])


# --------------------------------------------------------------------------
# vertex_normals: meshes with known answers
# --------------------------------------------------------------------------


def test_angle_weighting_gives_cube_diagonal_at_every_corner():
    # Each square meets a corner in 90 degrees however it is split, so the
    # three axis normals get equal weight.
    vertices, faces = unit_cube()
    expected = (vertices - 0.5) / np.linalg.norm(vertices - 0.5, axis=1, keepdims=True)
    np.testing.assert_allclose(vertex_normals(vertices, faces, "angle"), expected, atol=1e-12)


@pytest.mark.parametrize("weighting", ["uniform", "area", "inverse_area"])
def test_count_based_weightings_follow_the_triangulation_on_a_cube(weighting):
    # All triangles have the same area, so uniform, area and inverse area
    # weight each square by how many of its triangles touch the corner (1 or 2).
    vertices, faces = unit_cube()
    n = face_normals(vertices, faces)
    counts = np.zeros((8, 3))
    for face, normal in zip(faces, n, strict=True):
        axis = int(np.argmax(np.abs(normal)))
        for corner in face:
            counts[corner, axis] += 1
    expected = counts * np.sign(vertices - 0.5)
    expected /= np.linalg.norm(expected, axis=1, keepdims=True)
    got = vertex_normals(vertices, faces, weighting)
    np.testing.assert_allclose(got, expected, atol=1e-12)
    # The split is asymmetric at some corners: there these miss the diagonal.
    diagonal = (vertices - 0.5) / np.linalg.norm(vertices - 0.5, axis=1, keepdims=True)
    assert np.max(angle_between(got, diagonal)) > 0.1


def test_plane_fit_points_into_the_corners_octant_on_a_cube():
    vertices, faces = unit_cube()
    got = vertex_normals(vertices, faces, "plane_fit")
    np.testing.assert_allclose(np.linalg.norm(got, axis=1), 1.0, atol=1e-12)
    assert np.all(np.sum(got * (vertices - 0.5), axis=1) > 0)


@pytest.mark.parametrize("weighting", WEIGHTINGS)
def test_icosphere_normals_approach_radial_as_mesh_refines(weighting):
    errors = []
    for subdivisions in (2, 3, 4, 5):
        sphere = trimesh.creation.icosphere(subdivisions)
        got = vertex_normals(sphere.vertices, sphere.faces, weighting)
        errors.append(np.max(angle_between(got, sphere.vertices)))
    assert all(later < earlier for earlier, later in zip(errors, errors[1:], strict=False))
    assert errors[-1] < 0.01


@pytest.mark.parametrize("weighting", ["uniform", "area", "inverse_area", "angle"])
def test_uv_sphere_normals_approach_radial_as_mesh_refines(weighting):
    # Not plane_fit: next to the poles the one-ring of a UV sphere is nearly
    # a line of points along a meridian, so the fitted plane is ill-posed there.
    errors = []
    for n in (6, 12, 24, 48):
        vertices, faces = meshes.uv_sphere(n, 2 * n)
        got = vertex_normals(vertices, faces, weighting)
        errors.append(np.max(angle_between(got, vertices)))
    assert all(later < earlier for earlier, later in zip(errors, errors[1:], strict=False))
    assert errors[-1] < 0.02


@pytest.mark.parametrize("weighting", WEIGHTINGS)
def test_flat_mesh_gives_the_plane_normal(weighting):
    rng = np.random.default_rng(0)
    # A fan around the origin in the plane z = 0, then tilted and moved.
    angles = np.sort(rng.uniform(0, 2 * np.pi, 9))
    radii = rng.uniform(0.5, 2.0, 9)
    ring = np.stack([radii * np.cos(angles), radii * np.sin(angles), np.zeros(9)], axis=1)
    vertices = np.vstack([[0, 0, 0], ring])
    faces = np.array([[0, 1 + k, 1 + (k + 1) % 9] for k in range(9)])
    rotation = random_rotation(rng)
    moved = vertices @ rotation.T + [3, -1, 2]
    got = vertex_normals(moved, faces, weighting)
    np.testing.assert_allclose(got, np.tile(rotation[:, 2], (10, 1)), atol=1e-10)


def _huge_and_tiny_fan() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Vertex 0 shared by one huge face (normal +z) and five tiny tilted faces."""
    huge = [[100, 0, 0], [0, 100, 0]]
    # The tiny faces fan round the origin in the plane with normal `tilt`,
    # spanned by e1 and e2 with e1 x e2 = tilt, so the fan is CCW about tilt.
    tilt = np.array([1.0, 0.0, 1.0]) / np.sqrt(2)
    e1 = np.array([0.0, 1.0, 0.0])
    e2 = np.cross(tilt, e1)
    angles = np.linspace(0.3, np.pi * 1.3, 6)
    tiny = 1e-3 * (np.cos(angles)[:, None] * e1 + np.sin(angles)[:, None] * e2)
    vertices = np.vstack([[0, 0, 0], huge, tiny])
    faces = np.array([[0, 1, 2]] + [[0, 3 + k, 4 + k] for k in range(5)])
    return vertices, faces, np.array([0.0, 0.0, 1.0]), tilt


def test_huge_and_tiny_fan_has_the_intended_face_normals():
    vertices, faces, n_huge, n_tiny = _huge_and_tiny_fan()
    n = face_normals(vertices, faces)
    np.testing.assert_allclose(n, [n_huge] + [n_tiny] * 5, atol=1e-12)


def test_area_weighting_follows_the_huge_face():
    vertices, faces, n_huge, n_tiny = _huge_and_tiny_fan()
    area = vertex_normals(vertices, faces, "area")[0]
    uniform = vertex_normals(vertices, faces, "uniform")[0]
    assert angle_between(area, n_huge) < 1e-5
    assert angle_between(area, n_huge) < angle_between(uniform, n_huge)


def test_inverse_area_weighting_follows_the_tiny_faces():
    vertices, faces, n_huge, n_tiny = _huge_and_tiny_fan()
    inverse = vertex_normals(vertices, faces, "inverse_area")[0]
    uniform = vertex_normals(vertices, faces, "uniform")[0]
    assert angle_between(inverse, n_tiny) < 1e-5
    assert angle_between(inverse, n_tiny) < angle_between(uniform, n_tiny)


def test_uniform_weighting_is_the_mean_of_face_normals():
    vertices, faces, n_huge, n_tiny = _huge_and_tiny_fan()
    expected = n_huge + 5 * n_tiny
    got = vertex_normals(vertices, faces, "uniform")[0]
    np.testing.assert_allclose(got, expected / np.linalg.norm(expected), atol=1e-12)


def test_angle_weighting_matches_trimesh_on_a_bumpy_sphere():
    rng = np.random.default_rng(0)
    vertices, faces = meshes.uv_sphere(10, 16)
    vertices = vertices * rng.uniform(0.8, 1.2, (len(vertices), 1))
    expected = trimesh.Trimesh(vertices, faces, process=False).vertex_normals
    np.testing.assert_allclose(vertex_normals(vertices, faces), expected, atol=1e-10)


def test_plane_fit_matches_direct_least_squares_per_vertex():
    rng = np.random.default_rng(0)
    vertices, faces = meshes.uv_sphere(6, 9)
    vertices = vertices * rng.uniform(0.8, 1.2, (len(vertices), 1))
    got = vertex_normals(vertices, faces, "plane_fit")
    area = vertex_normals(vertices, faces, "area")
    for i in range(len(vertices)):
        ring = np.unique(faces[np.any(faces == i, axis=1)])
        points = vertices[ring] - vertices[ring].mean(axis=0)
        normal = np.linalg.svd(points)[2][-1]
        normal *= np.sign(normal @ area[i])
        np.testing.assert_allclose(got[i], normal, atol=1e-9)


def test_plane_fit_flips_with_the_faces():
    vertices, faces = meshes.uv_sphere(8, 12)
    outward = vertex_normals(vertices, faces, "plane_fit")
    inward = vertex_normals(vertices, faces[:, ::-1], "plane_fit")
    np.testing.assert_allclose(inward, -outward, atol=1e-12)
    assert np.all(np.sum(outward * vertices, axis=1) > 0)


@pytest.mark.parametrize("weighting", WEIGHTINGS)
def test_vertex_normals_keep_precision_far_from_the_origin(weighting):
    vertices, faces = meshes.uv_sphere(8, 12)
    near = vertex_normals(vertices, faces, weighting)
    far = vertex_normals(vertices + 1e6, faces, weighting)
    np.testing.assert_allclose(far, near, atol=1e-8)


@settings(deadline=None, max_examples=30)
@given(seed=st.integers(0, 2**32 - 1), weighting=st.sampled_from(WEIGHTINGS))
def test_vertex_normals_rotate_with_the_mesh(seed, weighting):
    rng = np.random.default_rng(seed)
    vertices, faces = meshes.uv_sphere(5, 7)
    vertices = vertices * rng.uniform(0.7, 1.3, (len(vertices), 1))
    rotation = random_rotation(rng)
    before = vertex_normals(vertices, faces, weighting)
    after = vertex_normals(vertices @ rotation.T, faces, weighting)
    np.testing.assert_allclose(after, before @ rotation.T, atol=1e-9)


def test_vertex_normals_rejects_unused_vertex():
    vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 5]]
    with pytest.raises(ValueError, match="vertex 3 is in none"):
        vertex_normals(vertices, [[0, 1, 2]])


def test_vertex_normals_rejects_cancelling_faces():
    vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    with pytest.raises(ValueError, match="at vertex 0 cancel"):
        vertex_normals(vertices, [[0, 1, 2], [0, 2, 1]], "area")


def test_vertex_normals_rejects_unknown_weighting():
    vertices, faces = unit_cube()
    with pytest.raises(ValueError, match="weighting must be one of 'uniform'"):
        vertex_normals(vertices, faces, "median")


# --------------------------------------------------------------------------
# backface_mask
# --------------------------------------------------------------------------


def test_backface_mask_keeps_faces_turned_to_the_eye():
    vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    assert backface_mask(vertices, [[0, 1, 2]], [0.2, 0.2, 3]).tolist() == [True]
    assert backface_mask(vertices, [[0, 1, 2]], [0.2, 0.2, -3]).tolist() == [False]


def test_backface_mask_culls_edge_on_faces():
    vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    assert backface_mask(vertices, [[0, 1, 2]], [5, 5, 0]).tolist() == [False]


def test_backface_mask_depends_on_the_eye_position_not_a_view_direction():
    # Face 1 lies in the plane x = 10 with normal +x: seen from x < 10 it is a
    # back face even though it is in front of an eye that looks along +x.
    vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [10, 0, 0], [10, 0, 1], [10, 1, 0]]
    faces = [[0, 1, 2], [3, 5, 4]]
    assert backface_mask(vertices, faces, [0.5, 0.5, 2]).tolist() == [True, False]
    assert backface_mask(vertices, faces, [11, 0.5, 2]).tolist() == [True, True]


@pytest.mark.parametrize(
    ("eye", "visible_axes"),
    [((5, 0.5, 0.5), {(0, 1)}), ((5, 5, 5), {(0, 1), (1, 1), (2, 1)}), ((0.5, -4, 0.5), {(1, -1)})],
)
def test_backface_mask_on_a_cube_keeps_the_sides_facing_the_eye(eye, visible_axes):
    vertices, faces = unit_cube()
    n = face_normals(vertices, faces)
    kept = backface_mask(vertices, faces, eye)
    sides = {(int(np.argmax(np.abs(m))), int(np.sign(m[np.argmax(np.abs(m))]))) for m in n[kept]}
    assert sides == visible_axes
    assert kept.sum() == 2 * len(visible_axes)


def test_backface_mask_rejects_bad_eye():
    vertices, faces = unit_cube()
    with pytest.raises(ValueError, match=r"eye must have shape \(3,\)"):
        backface_mask(vertices, faces, [0, 0])


# --------------------------------------------------------------------------
# interpolate
# --------------------------------------------------------------------------


def test_interpolate_at_a_vertex_returns_its_value():
    values = np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])
    np.testing.assert_array_equal(interpolate(values, np.eye(3)), values)


def test_interpolate_one_triangle_many_points_shape():
    rng = np.random.default_rng(0)
    values = rng.random((3, 4))
    bary = rng.dirichlet([1, 1, 1], size=5)
    got = interpolate(values, bary)
    assert got.shape == (5, 4)
    np.testing.assert_allclose(got, bary @ values, atol=1e-12)


def test_interpolate_point_per_triangle():
    rng = np.random.default_rng(0)
    values = rng.random((6, 3, 2))
    bary = rng.dirichlet([1, 1, 1], size=6)
    got = interpolate(values, bary)
    expected = [bary[i] @ values[i] for i in range(6)]
    np.testing.assert_allclose(got, expected, atol=1e-12)


def test_interpolate_same_weights_in_every_triangle():
    rng = np.random.default_rng(0)
    values = rng.random((4, 3, 3))
    got = interpolate(values, [0.2, 0.3, 0.5])
    np.testing.assert_allclose(got, 0.2 * values[:, 0] + 0.3 * values[:, 1] + 0.5 * values[:, 2])


@settings(deadline=None, max_examples=50)
@given(seed=st.integers(0, 2**32 - 1))
def test_interpolate_reproduces_an_affine_function(seed):
    # Barycentric interpolation is exact for affine functions of position.
    rng = np.random.default_rng(seed)
    corners = rng.normal(size=(3, 2))
    a, b = rng.normal(size=(3, 2)), rng.normal(size=3)
    bary = rng.dirichlet([1, 1, 1], size=4)
    points = bary @ corners
    got = interpolate(corners @ a.T + b, bary)
    np.testing.assert_allclose(got, points @ a.T + b, atol=1e-10)


def test_interpolate_phong_normals_need_renormalizing():
    normals = np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]])
    n = interpolate(normals, [1 / 3, 1 / 3, 1 / 3])
    assert np.linalg.norm(n) == pytest.approx(1 / np.sqrt(3))


def test_interpolate_rejects_weights_not_summing_to_one():
    with pytest.raises(ValueError, match=r"bary must sum to 1; .* at index 1"):
        interpolate(np.eye(3), [[1, 0, 0], [0.5, 0.4, 0]])


def test_interpolate_rejects_mismatched_counts():
    with pytest.raises(ValueError, match=r"bary must have one row per triangle"):
        interpolate(np.zeros((4, 3, 3)), np.full((2, 3), 1 / 3))


def test_interpolate_rejects_bad_values_shape():
    with pytest.raises(
        ValueError, match=r"values must have shape \(3,\) or \(3, C\) or \(N, 3, C\); got \(4, 2\)"
    ):
        interpolate(np.zeros((4, 2)), [1, 0, 0])


def test_interpolate_takes_one_scalar_a_vertex():
    # Gouraud intensities or depths: values (3,) give a 0-d array at one point.
    got = interpolate([1.0, 2.0, 4.0], [0.5, 0.25, 0.25])
    assert got.shape == () and got.dtype == np.float64
    assert float(got) == 2.0


def test_interpolate_scalar_values_at_many_points_match_one_column_values():
    rng = np.random.default_rng(0)
    values = rng.normal(size=3)
    bary = rng.dirichlet([1, 1, 1], size=6)
    got = interpolate(values, bary)
    assert got.shape == (6,)
    np.testing.assert_allclose(got, interpolate(values[:, None], bary)[:, 0], atol=1e-15)


# --- split_creases ------------------------------------------------------------------


def _cylinder(sides: int) -> tuple[np.ndarray, np.ndarray]:
    """A closed cylinder: one shared ring of vertices at each end and a centre on each cap."""
    angle = 2 * np.pi * np.arange(sides) / sides
    ring = np.column_stack([np.cos(angle), np.sin(angle)])
    vertices = np.vstack(
        [np.column_stack([ring, -np.ones(sides)]), np.column_stack([ring, np.ones(sides)])]
    )
    vertices = np.vstack([vertices, [[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]]])
    k = np.arange(sides)
    n = (k + 1) % sides
    bottom, top = 2 * sides, 2 * sides + 1
    faces = np.concatenate(
        [
            np.column_stack([k, n, n + sides]),
            np.column_stack([k, n + sides, k + sides]),
            np.column_stack([np.full(sides, bottom), n, k]),
            np.column_stack([np.full(sides, top), k + sides, n + sides]),
        ]
    )
    return vertices, faces


@pytest.mark.parametrize("degrees", [0.0, 10.0, 45.0, 89.0, 91.0, 180.0])
def test_split_creases_keeps_every_triangle_where_it_was(degrees):
    for mesh in (meshes.cube(), _cylinder(12), meshes.uv_sphere(5, 10)):
        vertices, faces = split_creases(*mesh, np.radians(degrees))
        np.testing.assert_array_equal(vertices[faces], mesh[0][mesh[1]])
        np.testing.assert_allclose(face_normals(vertices, faces), face_normals(*mesh), atol=1e-15)


def test_split_cube_has_flat_sides_and_unsplit_cube_round_corners():
    vertices, faces = split_creases(*meshes.cube(), np.radians(45))
    assert len(vertices) == 24
    corner_normals = vertex_normals(vertices, faces)[faces]
    expected = np.repeat(face_normals(vertices, faces)[:, None, :], 3, axis=1)
    np.testing.assert_allclose(corner_normals, expected, atol=1e-12)
    vertices, faces = split_creases(*meshes.cube(), np.radians(120))
    assert len(vertices) == 8
    np.testing.assert_allclose(
        np.abs(vertex_normals(vertices, faces)), np.full((8, 3), 1 / np.sqrt(3)), atol=1e-12
    )


def test_split_cylinder_keeps_the_side_smooth_and_the_rims_sharp():
    sides = 12  # neighbouring side faces are 30 degrees apart, the rims 90
    vertices, faces = split_creases(*_cylinder(sides), np.radians(45))
    # Each rim vertex: one copy for the side, one for its cap; plus the two cap centres.
    assert len(vertices) == 4 * sides + 2
    normals = vertex_normals(vertices, faces)
    side = faces[: 2 * sides]
    radial = vertices[side][..., :2] / np.linalg.norm(vertices[side][..., :2], axis=-1)[..., None]
    np.testing.assert_allclose(normals[side][..., :2], radial, atol=1e-12)
    np.testing.assert_allclose(normals[side][..., 2], 0.0, atol=1e-12)
    caps = faces[2 * sides :]
    np.testing.assert_allclose(np.abs(normals[caps][..., 2]), 1.0, atol=1e-12)


def test_split_creases_at_zero_keeps_coplanar_faces_together():
    vertices, faces = split_creases(*meshes.plane(2.0, 4), 0.0)
    assert len(vertices) == len(meshes.plane(2.0, 4)[0])


def test_split_creases_rejects_an_angle_outside_zero_to_pi():
    with pytest.raises(ValueError, match=r"crease_angle must be a number in \[0, 3.14159"):
        split_creases(*meshes.cube(), 4.0)
    with pytest.raises(ValueError, match=r"crease_angle must be a number in \[0, .*; got -0.1"):
        split_creases(*meshes.cube(), -0.1)
