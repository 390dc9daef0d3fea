"""Tests of graphics.transforms: the lecture's matrices, pinned by hand and against pyglm."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pyglm import glm

from graphics import transforms as tf

ANGLES = st.floats(-10.0, 10.0, allow_nan=False)
COORDS = st.floats(-100.0, 100.0, allow_nan=False)
AXES = st.tuples(COORDS, COORDS, COORDS).filter(lambda a: np.linalg.norm(a) > 1e-3)
SETTINGS = settings(deadline=None, max_examples=50)


def glm_matrix(m) -> np.ndarray:
    """pyglm stores columns; ``np.array`` of a glm matrix gives it in math (row) order."""
    return np.array(m, dtype=np.float64)


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def embed(linear: np.ndarray, offset=(0.0, 0.0, 0.0)) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = linear
    m[:3, 3] = offset
    return m


# --- 2D linear maps ----------------------------------------------------------


def test_glm_conversion_puts_translation_in_last_column():
    m = glm_matrix(glm.translate(glm.dmat4(1.0), glm.dvec3(1.0, 2.0, 3.0)))
    np.testing.assert_array_equal(m[:3, 3], [1.0, 2.0, 3.0])


def test_rotation_2d_quarter_turn_is_counter_clockwise():
    np.testing.assert_allclose(tf.rotation_2d(np.pi / 2) @ [1.0, 0.0], [0.0, 1.0], atol=1e-15)


def test_rotation_2d_is_the_lecture_matrix():
    c, s = np.cos(0.3), np.sin(0.3)
    np.testing.assert_allclose(tf.rotation_2d(0.3), [[c, -s], [s, c]], rtol=0, atol=1e-15)


def test_scaling_2d_is_diagonal():
    np.testing.assert_array_equal(tf.scaling_2d(2, -3), [[2.0, 0.0], [0.0, -3.0]])


def test_shear_2d_is_the_lecture_matrix():
    np.testing.assert_array_equal(tf.shear_2d(0.5, 2.0), [[1.0, 0.5], [2.0, 1.0]])


def test_2d_constructors_return_float64():
    for m in (tf.rotation_2d(1), tf.scaling_2d(1, 2), tf.shear_2d(1, 2)):
        assert m.dtype == np.float64 and m.shape == (2, 2)


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: tf.rotation_2d(float("nan")), "theta"),
        (lambda: tf.scaling_2d(1, float("inf")), "s"),
        (lambda: tf.shear_2d([1, 2], 0), "x"),
    ],
)
def test_2d_constructors_name_the_bad_argument(call, name):
    with pytest.raises(ValueError, match=f"^{name} must"):
        call()


@SETTINGS
@given(ANGLES)
def test_rotation_2d_is_orthonormal_with_det_1(theta):
    r = tf.rotation_2d(theta)
    np.testing.assert_allclose(r @ r.T, np.eye(2), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0, abs=1e-12)


# --- Homogeneous coordinates ---------------------------------------------------


def test_to_homogeneous_appends_one():
    np.testing.assert_array_equal(tf.to_homogeneous([[1, 2], [3, 4]]), [[1, 2, 1], [3, 4, 1]])


def test_to_homogeneous_of_a_single_point():
    np.testing.assert_array_equal(tf.to_homogeneous([1, 2]), [1.0, 2.0, 1.0])


def test_from_homogeneous_divides_by_w():
    np.testing.assert_array_equal(tf.from_homogeneous([[2, 4, 2], [-3, 6, -3]]), [[1, 2], [1, -2]])


def test_from_homogeneous_inverts_to_homogeneous():
    points = np.random.default_rng(0).normal(size=(10, 3))
    np.testing.assert_array_equal(tf.from_homogeneous(tf.to_homogeneous(points)), points)


def test_from_homogeneous_rejects_w_zero():
    with pytest.raises(ValueError, match=r"points must have w != 0; point 1 has w = 0"):
        tf.from_homogeneous([[1, 1, 1], [1, 1, 0]])


def test_from_homogeneous_rejects_one_coordinate():
    with pytest.raises(ValueError, match=r"points must have at least 2 homogeneous coordinates"):
        tf.from_homogeneous([[1.0], [2.0]])


def test_to_homogeneous_rejects_non_finite():
    with pytest.raises(ValueError, match="points must be finite"):
        tf.to_homogeneous([[1, np.nan]])


def test_translation_2d_moves_a_point():
    np.testing.assert_array_equal(tf.translation_2d(2, 3) @ [1, 1, 1], [3, 4, 1])


def test_rotation_about_2d_is_translate_rotate_translate_back():
    rotation = np.eye(3)
    rotation[:2, :2] = tf.rotation_2d(0.7)
    expected = tf.translation_2d(1, 2) @ rotation @ tf.translation_2d(-1, -2)
    np.testing.assert_allclose(tf.rotation_about_2d(0.7, [1, 2]), expected, atol=1e-15)


def test_rotation_about_2d_quarter_turn_by_hand():
    # (2, 1) is one unit right of the centre (1, 1); a quarter turn puts it one unit above.
    m = tf.rotation_about_2d(np.pi / 2, [1, 1])
    np.testing.assert_allclose(tf.apply(m, [2, 1]), [1, 2], atol=1e-15)


@SETTINGS
@given(ANGLES, COORDS, COORDS)
def test_rotation_about_2d_leaves_the_centre_fixed(theta, cx, cy):
    np.testing.assert_allclose(
        tf.apply(tf.rotation_about_2d(theta, [cx, cy]), [cx, cy]), [cx, cy], atol=1e-11
    )


def test_rotation_about_2d_rejects_a_3d_centre():
    with pytest.raises(ValueError, match=r"center must have shape \(2,\); got \(3,\)"):
        tf.rotation_about_2d(0.1, [0, 0, 0])


# --- 3D matrices against pyglm -------------------------------------------------


def test_translation_matches_glm():
    expected = glm_matrix(glm.translate(glm.dmat4(1.0), glm.dvec3(1.5, -2.0, 3.0)))
    np.testing.assert_array_equal(tf.translation(1.5, -2.0, 3.0), expected)


def test_scaling_matches_glm():
    expected = glm_matrix(glm.scale(glm.dmat4(1.0), glm.dvec3(2.0, -1.0, 0.5)))
    np.testing.assert_array_equal(tf.scaling(2.0, -1.0, 0.5), expected)


@pytest.mark.parametrize(
    ("function", "axis"),
    [(tf.rotation_x, (1, 0, 0)), (tf.rotation_y, (0, 1, 0)), (tf.rotation_z, (0, 0, 1))],
)
@pytest.mark.parametrize("theta", [-2.0, 0.3, np.pi / 2, 4.0])
def test_axis_rotations_match_glm(function, axis, theta):
    expected = glm_matrix(glm.rotate(glm.dmat4(1.0), theta, glm.dvec3(*axis)))
    np.testing.assert_allclose(function(theta), expected, rtol=0, atol=1e-14)


def test_rotation_x_is_the_matrix_the_notes_mislabel():
    # ERRATA: the notes' first matrix, labelled R_z, rotates about x: y turns to z.
    np.testing.assert_allclose(tf.rotation_x(np.pi / 2) @ [0, 1, 0, 1], [0, 0, 1, 1], atol=1e-15)
    np.testing.assert_allclose(tf.rotation_x(0.4) @ [1, 0, 0, 1], [1, 0, 0, 1], atol=0)


def test_rotation_axis_angle_matches_glm():
    rng = np.random.default_rng(0)
    for _ in range(20):
        axis = rng.normal(size=3)
        theta = rng.uniform(-7, 7)
        expected = glm_matrix(glm.rotate(glm.dmat4(1.0), theta, glm.dvec3(*axis)))
        np.testing.assert_allclose(tf.rotation_axis_angle(axis, theta), expected, atol=1e-13)


def test_rotation_axis_angle_keeps_the_axis_fixed():
    axis = np.array([1.0, 2.0, 3.0])
    np.testing.assert_allclose(tf.apply(tf.rotation_axis_angle(axis, 1.1), axis), axis, atol=1e-14)


def test_rotation_axis_angle_rejects_a_zero_axis():
    with pytest.raises(ValueError, match="axis must be a non-zero vector"):
        tf.rotation_axis_angle([0, 0, 0], 1.0)


def test_rotation_axis_angle_rejects_a_2d_axis():
    with pytest.raises(ValueError, match=r"axis must have shape \(3,\); got \(2,\)"):
        tf.rotation_axis_angle([0, 1], 1.0)


@SETTINGS
@given(ANGLES)
def test_axis_rotations_are_orthonormal_with_det_1(theta):
    for r in (tf.rotation_x(theta), tf.rotation_y(theta), tf.rotation_z(theta)):
        np.testing.assert_allclose(r @ r.T, np.eye(4), atol=1e-12)
        assert np.linalg.det(r) == pytest.approx(1.0, abs=1e-12)


@SETTINGS
@given(AXES, ANGLES)
def test_rotation_axis_angle_is_orthonormal_with_det_1(axis, theta):
    r = tf.rotation_axis_angle(axis, theta)
    np.testing.assert_allclose(r @ r.T, np.eye(4), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_array_equal(r[3], [0, 0, 0, 1])


# --- compose and apply -----------------------------------------------------------


def test_compose_is_the_product_as_written():
    rng = np.random.default_rng(0)
    a, b, c = rng.normal(size=(3, 4, 4))
    np.testing.assert_allclose(tf.compose(a, b, c), a @ b @ c, rtol=1e-14)


@SETTINGS
@given(ANGLES, COORDS, COORDS)
def test_compose_applies_the_rightmost_first(theta, a, b):
    m = tf.compose(tf.translation_2d(a, b), tf.rotation_about_2d(theta, [0, 0]))
    p = np.array([1.0, 2.0])
    rotated_then_moved = tf.apply(tf.rotation_2d(theta), p) + [a, b]
    np.testing.assert_allclose(tf.apply(m, p), rotated_then_moved, atol=1e-10)


def test_compose_of_one_matrix_is_that_matrix():
    m = tf.rotation_z(0.2)
    np.testing.assert_array_equal(tf.compose(m), m)


def test_compose_needs_a_matrix():
    with pytest.raises(ValueError, match="matrices must hold at least one matrix; got none"):
        tf.compose()


def test_compose_rejects_mixed_sizes():
    with pytest.raises(ValueError, match=r"matrices\[1\] is 3x3"):
        tf.compose(np.eye(4), np.eye(3))


def test_compose_names_a_non_square_matrix():
    with pytest.raises(ValueError, match=r"matrices\[1\] must have shape"):
        tf.compose(np.eye(3), np.ones((3, 2)))


def test_apply_linear_2d_to_rows():
    points = np.array([[1.0, 0.0], [0.0, 2.0], [3.0, 4.0]])
    m = tf.shear_2d(0.5, 0.0)
    np.testing.assert_array_equal(tf.apply(m, points), [[1, 0], [1, 2], [5, 4]])


def test_apply_3x3_to_3d_points_is_linear():
    m = np.diag([1.0, 2.0, 3.0])
    np.testing.assert_array_equal(tf.apply(m, [[1, 1, 1]]), [[1, 2, 3]])


def test_apply_3x3_to_2d_points_is_homogeneous():
    np.testing.assert_array_equal(
        tf.apply(tf.translation_2d(1, 2), [[0, 0], [1, 1]]), [[1, 2], [2, 3]]
    )


def test_apply_4x4_divides_by_w():
    m = np.eye(4)
    m[3] = [0, 0, 1, 0]  # w = z
    np.testing.assert_allclose(tf.apply(m, [[2, 4, 2], [3, 3, -3]]), [[1, 2, 1], [-1, -1, 1]])


def test_apply_to_a_single_point_keeps_its_shape():
    out = tf.apply(tf.translation(1, 2, 3), [1, 1, 1])
    assert out.shape == (3,)
    np.testing.assert_array_equal(out, [2, 3, 4])


def test_apply_matches_matrix_times_columns():
    rng = np.random.default_rng(0)
    m = embed(rng.normal(size=(3, 3)), rng.normal(size=3))
    points = rng.normal(size=(20, 3))
    expected = (m @ np.c_[points, np.ones(20)].T).T[:, :3]
    np.testing.assert_allclose(tf.apply(m, points), expected, rtol=1e-13, atol=1e-13)


def test_apply_rejects_a_point_at_infinity():
    m = np.eye(4)
    m[3] = [1, 0, 0, 0]
    with pytest.raises(ValueError, match=r"points must have w != 0; point 1 has w = 0"):
        tf.apply(m, [[1, 0, 0], [0, 1, 1]])


def test_apply_rejects_points_of_the_wrong_dimension():
    with pytest.raises(
        ValueError, match=r"points must have shape \(N, 3\) or \(3,\); got \(1, 2\)"
    ):
        tf.apply(np.eye(4), [[1, 2]])


def test_apply_rejects_a_non_square_matrix():
    with pytest.raises(ValueError, match=r"matrix must have shape"):
        tf.apply(np.ones((3, 4)), [[1, 2, 3]])


def test_apply_rejects_non_finite_points():
    with pytest.raises(ValueError, match="points must be finite"):
        tf.apply(np.eye(3), [[1, np.inf, 0]])


@SETTINGS
@given(AXES, ANGLES, st.floats(0.1, 10), COORDS, COORDS, COORDS)
def test_apply_inverse_round_trips(axis, theta, scale, a, b, c):
    m = tf.compose(
        tf.translation(a, b, c), tf.rotation_axis_angle(axis, theta), tf.scaling(scale, 1, 2)
    )
    points = np.random.default_rng(0).uniform(-10, 10, size=(8, 3))
    back = tf.apply(np.linalg.inv(m), tf.apply(m, points))
    np.testing.assert_allclose(back, points, atol=1e-8)


# --- Change of basis and normals -----------------------------------------------------


def test_change_of_basis_has_the_axes_as_rows():
    m = tf.change_of_basis([0, 1, 0], [0, 0, 1], [1, 0, 0])
    np.testing.assert_array_equal(m, [[0, 1, 0], [0, 0, 1], [1, 0, 0]])


def test_change_of_basis_gives_coordinates_in_the_new_frame():
    r = random_rotation(np.random.default_rng(0))
    u, v, n = r
    p = 2.0 * u - 3.0 * v + 0.5 * n
    np.testing.assert_allclose(tf.change_of_basis(u, v, n) @ p, [2.0, -3.0, 0.5], atol=1e-14)


@SETTINGS
@given(AXES, ANGLES)
def test_change_of_basis_inverse_is_its_transpose(axis, theta):
    u, v, n = tf.rotation_axis_angle(axis, theta)[:3, :3]
    m = tf.change_of_basis(u, v, n)
    np.testing.assert_allclose(np.linalg.inv(m), m.T, atol=1e-12)


def test_change_of_basis_allows_a_left_handed_frame():
    m = tf.change_of_basis([1, 0, 0], [0, 1, 0], [0, 0, -1])
    assert np.linalg.det(m) == pytest.approx(-1.0)


def test_change_of_basis_rejects_a_non_unit_axis():
    with pytest.raises(ValueError, match=r"u, v, n must be orthonormal \(\|v\|² = 4\)"):
        tf.change_of_basis([1, 0, 0], [0, 2, 0], [0, 0, 1])


def test_change_of_basis_rejects_non_orthogonal_axes():
    s = np.sqrt(0.5)
    with pytest.raises(ValueError, match=r"u, v, n must be orthonormal \(u·n = 0.707"):
        tf.change_of_basis([1, 0, 0], [0, 1, 0], [s, 0, s])


def test_change_of_basis_tolerates_rounding():
    r = random_rotation(np.random.default_rng(0)) * (1 + 1e-12)
    tf.change_of_basis(*r)


def test_normal_matrix_of_a_rotation_is_the_rotation():
    r = tf.rotation_axis_angle([1, 2, 3], 0.8)
    np.testing.assert_allclose(tf.normal_matrix(r), r[:3, :3], atol=1e-14)


def test_normal_matrix_ignores_translation():
    m = tf.compose(tf.translation(5, 6, 7), tf.scaling(2, 4, 8))
    np.testing.assert_allclose(tf.normal_matrix(m), np.diag([0.5, 0.25, 0.125]))


def test_normal_matrix_accepts_a_3x3():
    np.testing.assert_allclose(tf.normal_matrix(np.diag([2.0, 1.0, 1.0])), np.diag([0.5, 1, 1]))


@SETTINGS
@given(AXES, ANGLES, st.floats(0.1, 10), st.floats(0.1, 10), st.floats(0.1, 10))
def test_normal_matrix_keeps_normals_perpendicular_to_tangents(axis, theta, a, b, c):
    m = tf.compose(tf.rotation_axis_angle(axis, theta), tf.scaling(a, b, c))
    rng = np.random.default_rng(0)
    normal = rng.normal(size=3)
    tangents = np.cross(normal, rng.normal(size=(5, 3)))  # all perpendicular to normal
    new_normal = tf.normal_matrix(m) @ normal
    new_tangents = tangents @ m[:3, :3].T
    cosines = new_tangents @ new_normal
    cosines /= np.linalg.norm(new_tangents, axis=1) * np.linalg.norm(new_normal)
    np.testing.assert_allclose(cosines, 0.0, atol=1e-9)


def test_normal_matrix_differs_from_the_matrix_under_non_uniform_scaling():
    # The reason the normal matrix exists: M itself tilts normals off the surface.
    m = tf.scaling(1, 3, 1)
    normal, tangent = np.array([1.0, 1.0, 0.0]), np.array([1.0, -1.0, 0.0])
    assert abs((m[:3, :3] @ normal) @ (m[:3, :3] @ tangent)) > 1
    assert (tf.normal_matrix(m) @ normal) @ (m[:3, :3] @ tangent) == pytest.approx(0.0, abs=1e-15)


def test_normal_matrix_rejects_a_singular_matrix():
    with pytest.raises(
        ValueError, match=r"matrix's upper-left 3x3 must be invertible; got a singular matrix"
    ):
        tf.normal_matrix(tf.scaling(1, 0, 1))


def test_normal_matrix_rejects_2x2():
    with pytest.raises(ValueError, match=r"matrix must have shape \(3, 3\) or \(4, 4\)"):
        tf.normal_matrix(np.eye(2))


# --- Kinds and the table of preserved properties ------------------------------------

PERSPECTIVE = np.array([[1.0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, -1, 0]])
REFLECTION = np.diag([1.0, -1.0, 1.0, 1.0])

KINDS = [
    ("identity", np.eye(4), "rigid"),
    ("rotation", tf.rotation_axis_angle([1, 1, 0], 0.5), "rigid"),
    ("translation", tf.translation(1, 2, 3), "rigid"),
    ("reflection", REFLECTION, "rigid"),
    ("2d rotation about a point", tf.rotation_about_2d(1.0, [3, 4]), "rigid"),
    ("homogeneous multiple of a rotation", 2.0 * tf.rotation_z(0.3), "rigid"),
    ("uniform scaling", tf.scaling(2, 2, 2), "linear"),
    ("non-uniform scaling", tf.scaling(1, 2, 3), "linear"),
    ("2d shear", np.pad(tf.shear_2d(1, 0), (0, 1)) + np.diag([0, 0, 1.0]), "linear"),
    (
        "scaling then translation",
        tf.compose(tf.translation(1, 0, 0), tf.scaling(2, 2, 2)),
        "affine",
    ),
    ("perspective", PERSPECTIVE, "projective"),
    ("2d projective", np.array([[1.0, 0, 0], [0, 1, 0], [0.5, 0, 1]]), "projective"),
]


@pytest.mark.parametrize(("label", "matrix", "kind"), KINDS, ids=[k[0] for k in KINDS])
def test_transform_kind(label, matrix, kind):
    assert tf.transform_kind(matrix) == kind


def test_transform_kind_tolerates_rounding():
    m = tf.rotation_z(0.3)
    m[:3, :3] *= 1 + 1e-12
    assert tf.transform_kind(m) == "rigid"


def test_transform_kind_rejects_2x2():
    with pytest.raises(
        ValueError, match=r"matrix must have shape \(3, 3\) or \(4, 4\); got \(2, 2\)"
    ):
        tf.transform_kind(np.eye(2))


def test_transform_kind_rejects_a_zero_last_row():
    with pytest.raises(ValueError, match="matrix must have a non-zero last row"):
        tf.transform_kind(np.diag([1.0, 1.0, 1.0, 0.0]))


def test_preserves_has_the_lecture_table_rows_in_order():
    assert list(tf.preserves(np.eye(4))) == [
        "lengths",
        "angles",
        "ratios of distances",
        "parallel lines",
        "straight lines",
    ]


def _measured_properties(m: np.ndarray) -> dict[str, bool]:
    """What ``m`` preserves, measured on random points (independent of preserves)."""
    rng = np.random.default_rng(0)
    d = m.shape[0] - 1
    # Keep the points where w > 0 so that a perspective map sends them somewhere finite.
    p, q, r = rng.uniform(-1, 1, size=(3, 20, d)) + np.r_[np.zeros(d - 1), -3.0]
    offset = rng.normal(size=d)

    def image(x):
        return tf.apply(m, x)

    def angle(a, b, c):
        u, v = a - b, c - b
        return np.einsum("ij,ij->i", u, v) / (np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1))

    length = np.linalg.norm(p - q, axis=1)
    third = p + 0.25 * (q - p)  # splits pq 1 : 3
    new_p, new_q, new_third = image(p), image(q), image(third)
    direction = image(q) - image(p)
    shifted = image(q + offset) - image(p + offset)
    cross = direction[:, 0] * shifted[:, 1] - direction[:, 1] * shifted[:, 0]
    return {
        "lengths": np.allclose(np.linalg.norm(new_p - new_q, axis=1), length, atol=1e-9),
        "angles": np.allclose(angle(new_p, new_q, image(r)), angle(p, q, r), atol=1e-9),
        "ratios of distances": np.allclose(
            np.linalg.norm(new_third - new_p, axis=1),
            0.25 * np.linalg.norm(new_q - new_p, axis=1),
            atol=1e-9,
        ),
        "parallel lines": np.allclose(cross, 0.0, atol=1e-9),
    }


@pytest.mark.parametrize(("label", "matrix", "kind"), KINDS, ids=[k[0] for k in KINDS])
def test_preserves_agrees_with_measurement(label, matrix, kind):
    claimed = tf.preserves(matrix)
    measured = _measured_properties(matrix)
    assert {k: claimed[k] for k in measured} == measured
    assert claimed["straight lines"]


def test_preserves_uniform_scaling_keeps_angles_not_lengths():
    claimed = tf.preserves(tf.scaling(3, 3, 3))
    assert claimed["angles"] and not claimed["lengths"]


def test_preserves_similarity_with_translation_keeps_angles():
    m = tf.compose(tf.translation(1, 2, 3), tf.rotation_x(0.4), tf.scaling(0.5, 0.5, 0.5))
    assert tf.transform_kind(m) == "affine"
    assert tf.preserves(m)["angles"]


def test_preserves_of_a_perspective_keeps_only_straight_lines():
    assert tf.preserves(PERSPECTIVE) == {
        "lengths": False,
        "angles": False,
        "ratios of distances": False,
        "parallel lines": False,
        "straight lines": True,
    }
