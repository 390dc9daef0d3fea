"""Tests of graphics.meshes: closed, outward, non-degenerate shapes, and the .obj reader."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from graphics import meshes

DATA = Path(__file__).resolve().parent.parent / "data"


def directed_edges(faces: np.ndarray) -> np.ndarray:
    return np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])


def euler_characteristic(vertices: np.ndarray, faces: np.ndarray) -> int:
    edges = np.unique(np.sort(directed_edges(faces), axis=1), axis=0)
    return len(vertices) - len(edges) + len(faces)


def signed_volume(vertices: np.ndarray, faces: np.ndarray) -> float:
    """Divergence theorem: the sum of the tetrahedra (origin, a, b, c)."""
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    return float(np.einsum("ij,ij->", a, np.cross(b, c)) / 6.0)


def double_areas(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    return np.linalg.norm(np.cross(b - a, c - a), axis=1)


def assert_closed_and_oriented(faces: np.ndarray) -> None:
    """Every directed edge once, and its reverse once: a closed, consistently wound surface."""
    edges = directed_edges(faces)
    unique, counts = np.unique(edges, axis=0, return_counts=True)
    assert np.all(counts == 1)
    reverse = {tuple(e) for e in unique[:, ::-1]}
    assert reverse == {tuple(e) for e in unique}


CLOSED = {
    "cube": (meshes.cube, 2),
    "sphere": (lambda: meshes.uv_sphere(7, 11), 2),
    "octahedron": (lambda: meshes.uv_sphere(2, 4), 2),
    "torus": (lambda: meshes.torus(1.0, 0.3, 9, 5), 0),
}


@pytest.mark.parametrize("name", CLOSED)
def test_closed_meshes_have_the_euler_characteristic_of_their_surface(name):
    make, chi = CLOSED[name]
    vertices, faces = make()
    assert euler_characteristic(vertices, faces) == chi


@pytest.mark.parametrize("name", CLOSED)
def test_closed_meshes_are_consistently_wound_without_boundary(name):
    _, faces = CLOSED[name][0]()
    assert_closed_and_oriented(faces)


@pytest.mark.parametrize("name", CLOSED)
def test_closed_meshes_face_outward(name):
    vertices, faces = CLOSED[name][0]()
    assert signed_volume(vertices, faces) > 0


@pytest.mark.parametrize("name", [*CLOSED, "plane"])
def test_meshes_have_no_degenerate_faces_and_the_promised_dtypes(name):
    vertices, faces = CLOSED[name][0]() if name != "plane" else meshes.plane(3.0, 4)
    assert vertices.dtype == np.float64 and vertices.shape[1] == 3
    assert faces.dtype == np.int64 and faces.shape[1] == 3
    assert np.all(np.sort(faces, axis=1)[:, 1:] != np.sort(faces, axis=1)[:, :-1])
    edge = np.linalg.norm(vertices[faces[:, 1]] - vertices[faces[:, 0]], axis=1)
    assert np.all(double_areas(vertices, faces) > 1e-6 * edge**2)


def test_cube_volume_is_eight_and_its_faces_point_away_from_the_centre():
    vertices, faces = meshes.cube()
    assert signed_volume(vertices, faces) == pytest.approx(8.0, abs=1e-12)
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    normals = np.cross(b - a, c - a)
    assert np.all(np.einsum("ij,ij->i", normals, (a + b + c) / 3) > 0)


@settings(deadline=None, max_examples=30)
@given(st.integers(2, 20), st.integers(3, 30), st.floats(0.1, 10.0))
def test_uv_sphere_is_a_closed_outward_sphere_for_any_resolution(n_lat, n_lon, radius):
    vertices, faces = meshes.uv_sphere(n_lat, n_lon, radius)
    assert len(vertices) == n_lon * (n_lat - 1) + 2
    assert len(faces) == 2 * n_lon * (n_lat - 1)
    assert euler_characteristic(vertices, faces) == 2
    assert_closed_and_oriented(faces)
    np.testing.assert_allclose(np.linalg.norm(vertices, axis=1), radius, rtol=1e-12)
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    outward = np.einsum("ij,ij->i", np.cross(b - a, c - a), a + b + c)
    assert np.all(outward > 0)


def test_uv_sphere_poles_are_single_vertices_on_the_z_axis():
    vertices, _ = meshes.uv_sphere(8, 12, 2.0)
    at_pole = np.isclose(np.abs(vertices[:, 2]), 2.0)
    assert at_pole.sum() == 2
    np.testing.assert_array_equal(vertices[[0, -1]], [[0, 0, 2], [0, 0, -2]])


def test_uv_sphere_volume_approaches_the_ball_volume():
    coarse = signed_volume(*meshes.uv_sphere(8, 16))
    fine = signed_volume(*meshes.uv_sphere(64, 128))
    ball = 4 / 3 * np.pi
    assert coarse < fine < ball  # inscribed polyhedra grow towards the ball
    assert fine == pytest.approx(ball, rel=2e-3)


def test_torus_volume_approaches_two_pi_squared_r_r_squared_and_faces_outward():
    major, minor = 2.0, 0.5
    vertices, faces = meshes.torus(major, minor, 128, 64)
    assert signed_volume(vertices, faces) == pytest.approx(
        2 * np.pi**2 * major * minor**2, rel=5e-3
    )
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    centroid = (a + b + c) / 3
    ring = centroid.copy()
    ring[:, 2] = 0
    ring *= major / np.linalg.norm(ring, axis=1, keepdims=True)
    assert np.all(np.einsum("ij,ij->i", np.cross(b - a, c - a), centroid - ring) > 0)


def test_torus_agrees_with_trimesh_on_volume_and_watertightness():
    vertices, faces = meshes.torus(1.5, 0.4, 40, 20)
    anchor = trimesh.Trimesh(vertices, faces, process=False)
    assert anchor.is_watertight and anchor.is_winding_consistent
    assert anchor.volume == pytest.approx(signed_volume(vertices, faces), rel=1e-12)
    assert anchor.volume > 0


def test_plane_is_a_flat_square_facing_plus_z():
    vertices, faces = meshes.plane(3.0, 4)
    assert vertices.shape == (25, 3) and faces.shape == (32, 3)
    np.testing.assert_array_equal(vertices[:, 2], 0.0)
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    cross = np.cross(b - a, c - a)
    assert np.all(cross[:, 2] > 0)
    assert cross[:, 2].sum() / 2 == pytest.approx(9.0, abs=1e-12)
    assert vertices[:, :2].min() == -1.5 and vertices[:, :2].max() == 1.5
    assert euler_characteristic(vertices, faces) == 1  # a disc


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: meshes.uv_sphere(1, 8), "n_lat must be an integer in \\[2, inf\\); got 1"),
        (lambda: meshes.uv_sphere(4, 2), "n_lon must be an integer in \\[3, inf\\); got 2"),
        (lambda: meshes.uv_sphere(4, 8, 0.0), "radius must be a number in \\(0, inf\\)"),
        (lambda: meshes.torus(1.0, 1.0), "minor_radius must be smaller than major_radius"),
        (lambda: meshes.torus(1.0, -0.1), "minor_radius must be a number in \\(0, inf\\)"),
        (lambda: meshes.torus(n_minor=2), "n_minor must be an integer in \\[3, inf\\)"),
        (lambda: meshes.plane(0.0), "size must be a number in \\(0, inf\\)"),
        (lambda: meshes.plane(1.0, 0), "subdivisions must be an integer in \\[1, inf\\)"),
        (lambda: meshes.plane(1.0, 2.5), "subdivisions must be an integer; got 2.5"),
    ],
)
def test_bad_shape_parameters_raise_naming_the_argument(call, match):
    with pytest.raises(ValueError, match=match):
        call()


# --- load_obj ------------------------------------------------------------------


def write_obj(path: Path, vertices: np.ndarray, faces: np.ndarray) -> None:
    lines = [f"v {float(x)!r} {float(y)!r} {float(z)!r}" for x, y, z in vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


@pytest.mark.parametrize("name", CLOSED)
def test_load_obj_round_trips_a_written_mesh_exactly(tmp_path, name):
    vertices, faces = CLOSED[name][0]()
    file = tmp_path / f"{name}.obj"
    write_obj(file, vertices, faces)
    got_vertices, got_faces = meshes.load_obj(file)
    np.testing.assert_array_equal(got_vertices, vertices)
    np.testing.assert_array_equal(got_faces, faces)
    assert got_vertices.dtype == np.float64 and got_faces.dtype == np.int64


def test_load_obj_reads_every_corner_form_negative_indices_and_fans_polygons():
    vertices, faces = meshes.load_obj(DATA / "forms.obj")
    assert vertices.shape == (9, 3)
    np.testing.assert_array_equal(vertices[8], [2.5, -1.0, 0.0])
    square = [[0, 1, 2], [0, 2, 3]]
    # five faces on the first square (v, v/vt, v/vt/vn, v//vn, negative), then
    # a quad and a pentagon fanned from their first corner
    expected = square + square[:1] + square[1:] + [[0, 1, 2]]
    expected += [[4, 5, 6], [4, 6, 7]] + [[4, 8, 5], [4, 5, 6], [4, 6, 7]]
    np.testing.assert_array_equal(faces, expected)


def test_load_obj_fan_keeps_the_polygon_winding_and_area():
    vertices, faces = meshes.load_obj(DATA / "forms.obj")
    pentagon = faces[-3:]
    a, b, c = (vertices[pentagon[:, i]] for i in range(3))
    cross = np.cross(b - a, c - a)
    assert np.all(cross[:, 2] > 0)
    # shoelace area of (2,0) (2.5,-1) (3,0) (3,1) (2,1)
    assert cross[:, 2].sum() / 2 == pytest.approx(1.5)


def test_load_obj_of_a_file_without_faces_gives_empty_int_faces(tmp_path):
    file = tmp_path / "points.obj"
    file.write_text("# only points\nv 1 2 3\nv 4 5 6 1.0\n", encoding="utf-8")
    vertices, faces = meshes.load_obj(file)
    np.testing.assert_array_equal(vertices, [[1, 2, 3], [4, 5, 6]])
    assert faces.shape == (0, 3) and faces.dtype == np.int64


def test_load_obj_agrees_with_trimesh_on_a_written_sphere(tmp_path):
    vertices, faces = meshes.uv_sphere(6, 9)
    file = tmp_path / "sphere.obj"
    write_obj(file, vertices, faces)
    anchor = trimesh.load(file, process=False, force="mesh")
    got_vertices, got_faces = meshes.load_obj(file)
    np.testing.assert_allclose(got_vertices, anchor.vertices, atol=0)
    np.testing.assert_array_equal(got_faces, anchor.faces)


@pytest.mark.parametrize(
    ("file", "match"),
    [
        (DATA / "bad_index.obj", "line 7: face index 4 out of range for 3 vertices"),
        (DATA / "bad_vertex.obj", "line 2: a vertex needs 3 coordinates; got 'v 1 0'"),
    ],
)
def test_load_obj_malformed_files_raise_with_the_line_number(file, match):
    with pytest.raises(ValueError, match=match):
        meshes.load_obj(file)


@pytest.mark.parametrize(
    ("line", "match"),
    [
        ("v 0 0 x", "line 4: vertex coordinates must be numbers"),
        ("v 0 0 nan", "line 4: vertex coordinates must be finite"),
        ("f 1 2", "line 4: a face needs 3 or more corners"),
        ("f 0 1 2", "line 4: face indices start at 1, not 0"),
        ("f 1 2 -4", "line 4: face index -4 out of range for 3 vertices"),
        ("f 1/a 2 3", "line 4: bad face corner '1/a'"),
        ("f 1/2/3/4 2 3", "line 4: bad face corner '1/2/3/4'"),
    ],
)
def test_load_obj_bad_lines_raise_with_the_line_number(tmp_path, line, match):
    file = tmp_path / "bad.obj"
    file.write_text(f"v 0 0 0\nv 1 0 0\nv 0 1 0\n{line}\n", encoding="utf-8")
    with pytest.raises(ValueError, match=match):
        meshes.load_obj(file)


# --- seamless_uv -----------------------------------------------------------------


def test_seamless_uv_leaves_faces_away_from_the_seam_alone():
    from graphics.textures import spherical_uv

    vertices, faces = meshes.uv_sphere(8, 16)
    uv = spherical_uv(vertices)
    corners = meshes.seamless_uv(uv, faces)
    assert corners.shape == (len(faces), 3, 2)
    v = uv[faces][..., 1]
    plain = np.all((v > 0) & (v < 1), axis=1) & (np.ptp(uv[faces][..., 0], axis=1) < 0.5)
    np.testing.assert_array_equal(corners[plain], uv[faces][plain])


def test_seamless_uv_gives_every_sphere_face_a_narrow_u_range():
    from graphics.textures import spherical_uv

    n_lon = 16
    vertices, faces = meshes.uv_sphere(8, n_lon)
    corners = meshes.seamless_uv(spherical_uv(vertices), faces)
    # every face spans one sector: at most 1 / n_lon in u, seam and caps included
    assert np.ptp(corners[..., 0], axis=1).max() <= 1 / n_lon + 1e-12
    assert np.ptp(spherical_uv(vertices)[faces][..., 0], axis=1).max() > 0.9  # the seam was there
    # the same texel modulo 1: only whole turns were added to u
    change = corners[..., 0] - spherical_uv(vertices)[faces][..., 0]
    at_pole = np.isin(faces, [0, len(vertices) - 1])
    np.testing.assert_allclose(change[~at_pole], np.round(change[~at_pole]), atol=1e-12)


def test_seamless_uv_bad_faces_raise_naming_the_argument():
    with pytest.raises(ValueError, match="faces must index uv in \\[0, 2\\]"):
        meshes.seamless_uv(np.zeros((3, 2)), [[0, 1, 3]])
    with pytest.raises(ValueError, match="faces must hold integer vertex indices"):
        meshes.seamless_uv(np.zeros((3, 2)), [[0, 1, 1.5]])
    with pytest.raises(ValueError, match="uv must have shape \\(V, 2\\)"):
        meshes.seamless_uv(np.zeros((3, 3)), [[0, 1, 2]])
