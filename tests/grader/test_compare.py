"""Tests of grader.compare: right answers pass, wrong and lying ones fail with a clear message."""

from __future__ import annotations

import functools

import numpy as np
import pytest

from grader.compare import (
    ImageMismatch,
    Mismatch,
    assert_bool_equal,
    assert_close,
    assert_dict,
    assert_equal_int,
    assert_image_close,
    assert_list,
    assert_none,
    assert_raises,
    assert_same_pixels,
    assert_same_triangles,
    assert_scalar_close,
    assert_str_equal,
    assert_tuple,
    assert_valid_triangulation,
)


class AlwaysEqual(np.ndarray):
    """An ndarray subclass whose comparisons always say "equal"."""

    def __eq__(self, other):
        return np.ones(np.shape(self), dtype=bool)

    def __ne__(self, other):
        return np.zeros(np.shape(self), dtype=bool)

    def __sub__(self, other):
        return np.zeros(np.shape(self))


class ArrayLike:
    """Not an array, but converts to the right one."""

    def __init__(self, value):
        self.value = np.asarray(value)

    def __array__(self, dtype=None, copy=None):
        return self.value

    def __eq__(self, other):
        return True


# --- Mismatch -------------------------------------------------------------------


def test_mismatch_is_an_assertion_error_with_expected_and_got():
    with pytest.raises(AssertionError) as info:
        assert_close(np.zeros(2), [1.0, 0.0], atol=1e-9)
    assert isinstance(info.value, Mismatch)
    assert info.value.got.tolist() == [0.0, 0.0]
    assert info.value.expected.tolist() == [1.0, 0.0]
    assert info.value.is_image is False


def test_image_mismatch_is_a_mismatch_marked_as_image():
    with pytest.raises(Mismatch) as info:
        assert_image_close(np.zeros((2, 2)), np.ones((2, 2)), atol=0.1)
    assert isinstance(info.value, ImageMismatch)
    assert info.value.is_image is True


def test_mismatch_message_is_one_line():
    with pytest.raises(Mismatch) as info:
        assert_close(np.zeros((20, 20)), np.ones((20, 20)), atol=1e-9)
    assert "\n" not in str(info.value)


# --- assert_close ---------------------------------------------------------------


def test_assert_close_accepts_values_within_atol():
    assert_close(np.array([1.0, 2.0 + 5e-10]), [1.0, 2.0], atol=1e-9)


def test_assert_close_rejects_values_beyond_atol_naming_the_entry():
    with pytest.raises(Mismatch, match=r"entry \[0, 1\]: expected -1, got 1"):
        assert_close(np.array([[0.0, 1.0], [1.0, 0.0]]), [[0, -1], [1, 0]], atol=1e-9)


def test_assert_close_counts_the_wrong_entries():
    with pytest.raises(Mismatch, match=r"3 of 4 entries wrong"):
        assert_close(np.zeros((2, 2)), [[0.0, 1.0], [1.0, 1.0]], atol=1e-9)


def test_assert_close_uses_rtol_relative_to_expected():
    assert_close(np.array([1000.001]), [1000.0], atol=0.0, rtol=1e-5)
    with pytest.raises(Mismatch, match="rtol"):
        assert_close(np.array([1000.1]), [1000.0], atol=0.0, rtol=1e-5)


def test_assert_close_rejects_wrong_shape():
    with pytest.raises(Mismatch, match=r"expected shape \(2, 2\), got \(4,\)"):
        assert_close(np.zeros(4), np.zeros((2, 2)), atol=1e-9)


def test_assert_close_rejects_a_transposed_shape():
    with pytest.raises(Mismatch, match=r"expected shape \(3, 2\), got \(2, 3\)"):
        assert_close(np.zeros((2, 3)), np.zeros((3, 2)), atol=1e-9)


def test_assert_close_checks_the_stated_shape():
    with pytest.raises(Mismatch, match=r"expected shape \(1, 2\), got \(2,\)"):
        assert_close(np.zeros(2), np.zeros(2), atol=1e-9, shape=(1, 2))


def test_assert_close_rejects_a_list():
    with pytest.raises(Mismatch, match="expected a numpy.ndarray, got list"):
        assert_close([[1.0, 0.0], [0.0, 1.0]], np.eye(2), atol=1e-9)


def test_assert_close_rejects_a_float():
    with pytest.raises(Mismatch, match="expected a numpy.ndarray, got float"):
        assert_close(1.0, np.array([1.0]), atol=1e-9)


def test_assert_close_rejects_an_object_with_array_and_lying_eq():
    with pytest.raises(Mismatch, match="expected a numpy.ndarray, got ArrayLike"):
        assert_close(ArrayLike(np.eye(2)), np.eye(2), atol=1e-9)


def test_assert_close_rejects_an_ndarray_subclass_whose_eq_lies():
    liar = np.zeros((2, 2)).view(AlwaysEqual)
    assert (liar == np.eye(2)).all()  # the lie works on naive checks
    with pytest.raises(Mismatch, match="AlwaysEqual"):
        assert_close(liar, np.eye(2), atol=1e-9)


@pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")
def test_assert_close_rejects_a_matrix_subclass():
    with pytest.raises(Mismatch, match="matrix"):
        assert_close(np.asmatrix(np.eye(2)), np.eye(2), atol=1e-9)


def test_assert_close_rejects_nan_where_expected_is_finite():
    with pytest.raises(Mismatch, match=r"entry \[1\]: expected 2, got nan"):
        assert_close(np.array([1.0, np.nan]), [1.0, 2.0], atol=1e-9)


def test_assert_close_rejects_an_all_nan_answer():
    with pytest.raises(Mismatch, match="got nan"):
        assert_close(np.full((3, 3), np.nan), np.eye(3), atol=np.inf)


def test_assert_close_rejects_inf_even_with_infinite_tolerance():
    with pytest.raises(Mismatch, match="got inf"):
        assert_close(np.array([np.inf]), [1.0], atol=np.inf)


def test_assert_close_requires_the_same_infinity_where_expected_is_infinite():
    assert_close(np.array([1.0, np.inf]), [1.0, np.inf], atol=1e-9)
    with pytest.raises(Mismatch, match=r"entry \[1\]: expected inf, got 1e\+300"):
        assert_close(np.array([1.0, 1e300]), [1.0, np.inf], atol=1e-9)
    with pytest.raises(Mismatch, match=r"expected inf, got -inf"):
        assert_close(np.array([1.0, -np.inf]), [1.0, np.inf], atol=1e-9)


def test_assert_close_rejects_an_integer_dtype_where_float_is_expected():
    with pytest.raises(Mismatch, match="expected a float array, got dtype int64"):
        assert_close(np.eye(2, dtype=np.int64), np.eye(2), atol=1e-9)


def test_assert_close_rejects_object_and_complex_dtypes():
    with pytest.raises(Mismatch, match="got dtype object"):
        assert_close(np.eye(2).astype(object), np.eye(2), atol=1e-9)
    with pytest.raises(Mismatch, match="got dtype complex128"):
        assert_close(np.eye(2).astype(complex), np.eye(2), atol=1e-9)


def test_assert_close_rejects_a_bool_array():
    with pytest.raises(Mismatch, match="got dtype bool"):
        assert_close(np.eye(2, dtype=bool), np.eye(2), atol=1e-9)


def test_assert_close_accepts_floats_where_expected_is_integer():
    assert_close(np.array([1.0, 2.0]), np.array([1, 2]), atol=0.0)


# --- scalars, ints, bools, strings, None ---------------------------------------------


def test_assert_scalar_close_accepts_python_and_numpy_numbers():
    assert_scalar_close(0.5, 0.5, atol=1e-12)
    assert_scalar_close(np.float64(0.5), 0.5, atol=1e-12)
    assert_scalar_close(np.array(0.5), 0.5, atol=1e-12)
    assert_scalar_close(2, 2.0, atol=0.0)


def test_assert_scalar_close_rejects_a_bool_and_an_array():
    with pytest.raises(Mismatch, match="expected a number, got bool"):
        assert_scalar_close(True, 1.0, atol=0.1)
    with pytest.raises(Mismatch, match="expected a number, got numpy.ndarray"):
        assert_scalar_close(np.array([0.5]), 0.5, atol=0.1)


def test_assert_scalar_close_rejects_nan_and_a_wrong_value():
    with pytest.raises(Mismatch, match="got nan"):
        assert_scalar_close(float("nan"), 1.0, atol=1.0)
    with pytest.raises(Mismatch, match="expected 1, got 1.5"):
        assert_scalar_close(1.5, 1.0, atol=0.1)


def test_assert_scalar_close_compares_infinities_exactly():
    assert_scalar_close(float("inf"), np.inf, atol=0.0)
    with pytest.raises(Mismatch, match="expected inf"):
        assert_scalar_close(1e308, np.inf, atol=1.0)


def test_assert_equal_int_scalar_needs_an_int():
    assert_equal_int(np.int64(3), 3)
    with pytest.raises(Mismatch, match="expected an integer, got float"):
        assert_equal_int(3.0, 3)
    with pytest.raises(Mismatch, match="expected an integer, got bool"):
        assert_equal_int(True, 1)
    with pytest.raises(Mismatch, match="expected 3, got 4"):
        assert_equal_int(4, 3)


def test_assert_equal_int_array_exact():
    assert_equal_int(np.array([[1, 2]], dtype=np.int32), np.array([[1, 2]]))
    with pytest.raises(Mismatch, match=r"entry \[0, 1\]: expected 2, got 3"):
        assert_equal_int(np.array([[1, 3]]), np.array([[1, 2]]))
    with pytest.raises(Mismatch, match="expected an integer array, got dtype float64"):
        assert_equal_int(np.array([1.0, 2.0]), np.array([1, 2]))


def test_assert_equal_int_rejects_a_lying_subclass():
    liar = np.array([9, 9]).view(AlwaysEqual)
    with pytest.raises(Mismatch, match="AlwaysEqual"):
        assert_equal_int(liar, np.array([1, 2]))


def test_assert_bool_equal_scalar():
    assert_bool_equal(np.True_, True)
    assert_bool_equal(False, np.False_)
    with pytest.raises(Mismatch, match="expected True, got False"):
        assert_bool_equal(False, True)
    with pytest.raises(Mismatch, match="expected True or False, got int"):
        assert_bool_equal(1, True)
    with pytest.raises(Mismatch, match="expected True or False, got numpy.ndarray"):
        assert_bool_equal(np.array([True]), True)


def test_assert_bool_equal_mask():
    assert_bool_equal(np.array([True, False]), np.array([True, False]))
    with pytest.raises(Mismatch, match=r"entry \[1\]: expected False, got True"):
        assert_bool_equal(np.array([True, True]), np.array([True, False]))
    with pytest.raises(Mismatch, match="expected a bool array, got dtype int64"):
        assert_bool_equal(np.array([1, 0]), np.array([True, False]))


def test_assert_str_equal():
    assert_str_equal("rigid", "rigid")
    with pytest.raises(Mismatch, match="expected 'rigid', got 'Rigid'"):
        assert_str_equal("Rigid", "rigid")
    with pytest.raises(Mismatch, match="expected a str, got NoneType"):
        assert_str_equal(None, "rigid")


def test_assert_none():
    assert_none(None)
    with pytest.raises(Mismatch, match="expected None, got 0"):
        assert_none(0)


# --- pixels -----------------------------------------------------------------------


def test_same_pixels_ordered_requires_the_order():
    line = np.array([[0, 0], [1, 0], [2, 1]])
    assert_same_pixels(line.copy(), line, ordered=True)
    with pytest.raises(Mismatch, match=r"pixel 0: expected \(0, 0\), got \(2, 1\)"):
        assert_same_pixels(line[::-1].copy(), line, ordered=True)


def test_same_pixels_ordered_reports_a_wrong_count():
    line = np.array([[0, 0], [1, 0], [2, 1]])
    with pytest.raises(Mismatch, match="expected 3 pixels, got 2"):
        assert_same_pixels(line[:2].copy(), line, ordered=True)


def test_same_pixels_unordered_accepts_any_order():
    circle = np.array([[0, 1], [1, 0], [0, -1], [-1, 0]])
    assert_same_pixels(circle[[2, 0, 3, 1]], circle, ordered=False)


def test_same_pixels_unordered_names_missing_and_extra():
    with pytest.raises(
        Mismatch, match=r"missing 1 pixel\(s\) \(1, 0\); 1 extra pixel\(s\) \(5, 5\)"
    ):
        assert_same_pixels(np.array([[0, 0], [5, 5]]), np.array([[0, 0], [1, 0]]), ordered=False)


def test_same_pixels_unordered_rejects_duplicates():
    with pytest.raises(Mismatch, match=r"more than once \(0, 0\)"):
        assert_same_pixels(
            np.array([[0, 0], [0, 0], [1, 0]]), np.array([[0, 0], [1, 0]]), ordered=False
        )


def test_same_pixels_rejects_floats_lists_and_wrong_shapes():
    expected = np.array([[0, 0], [1, 0]])
    with pytest.raises(Mismatch, match="got dtype float64"):
        assert_same_pixels(expected.astype(float), expected, ordered=True)
    with pytest.raises(Mismatch, match="got list"):
        assert_same_pixels(expected.tolist(), expected, ordered=True)
    with pytest.raises(Mismatch, match=r"expected shape \(K, 2\), got \(2, 2, 1\)"):
        assert_same_pixels(expected[:, :, None], expected, ordered=True)


def test_same_pixels_empty_answers():
    empty = np.zeros((0, 2), dtype=np.int64)
    assert_same_pixels(empty, empty, ordered=False)
    with pytest.raises(Mismatch, match="missing 1 pixel"):
        assert_same_pixels(empty, np.array([[3, 3]]), ordered=False)


# --- triangulations ------------------------------------------------------------------

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
# An L shape (CCW): vertex 3 is reflex.
L_SHAPE = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], dtype=float)


def test_valid_triangulation_accepts_either_diagonal_of_a_square():
    assert_valid_triangulation(np.array([[0, 1, 2], [0, 2, 3]]), SQUARE)
    assert_valid_triangulation(np.array([[1, 2, 3], [1, 3, 0]]), SQUARE)


def test_valid_triangulation_accepts_rotated_and_reordered_triangles():
    assert_valid_triangulation(np.array([[3, 0, 2], [2, 0, 1]]), SQUARE)


def test_valid_triangulation_accepts_a_clockwise_polygon_with_ccw_triangles():
    cw = SQUARE[::-1].copy()  # vertices 0..3 = (0,1), (1,1), (1,0), (0,0)
    assert_valid_triangulation(np.array([[3, 2, 1], [3, 1, 0]]), cw)


def test_valid_triangulation_rejects_clockwise_triangles():
    with pytest.raises(Mismatch, match=r"triangle 0 = \(0, 2, 1\) is clockwise"):
        assert_valid_triangulation(np.array([[0, 2, 1], [0, 3, 2]]), SQUARE)


def test_valid_triangulation_rejects_overlapping_triangles():
    # Both triangles contain the square's centre; edge (0, 1) is used twice.
    with pytest.raises(Mismatch, match="covered 2 times"):
        assert_valid_triangulation(np.array([[0, 1, 2], [0, 1, 3]]), SQUARE)


def test_valid_triangulation_rejects_a_triangle_outside_a_reflex_polygon():
    # (1, 2, 4) covers the notch of the L: it is CCW, and the areas may not add up.
    with pytest.raises(Mismatch):
        assert_valid_triangulation(np.array([[0, 1, 2], [1, 2, 4], [0, 4, 5], [0, 2, 4]]), L_SHAPE)


def test_valid_triangulation_accepts_a_valid_l_triangulation():
    assert_valid_triangulation(np.array([[0, 1, 2], [0, 2, 3], [0, 3, 5], [3, 4, 5]]), L_SHAPE)
    assert_valid_triangulation(np.array([[3, 4, 5], [2, 3, 0], [0, 3, 5], [1, 2, 0]]), L_SHAPE)


def test_valid_triangulation_rejects_a_diagonal_through_the_notch():
    # 2–4 passes outside the L; the triangle on its notch side is clockwise.
    deep_l = np.array([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]], dtype=float)
    tris = np.array([[0, 1, 2], [0, 2, 4], [0, 4, 5], [4, 2, 3]])
    with pytest.raises(Mismatch, match=r"triangle 3 = \(4, 2, 3\) is clockwise"):
        assert_valid_triangulation(tris, deep_l)


def test_valid_triangulation_accepts_a_zero_area_triangle_along_a_straight_diagonal():
    # Vertex 3 of this L lies on the segment 1–5: the tiling is valid.
    tris = np.array([[0, 1, 5], [1, 2, 3], [1, 3, 5], [3, 4, 5]])
    assert_valid_triangulation(tris, L_SHAPE)


def test_valid_triangulation_rejects_a_wrong_count_and_out_of_range_indices():
    with pytest.raises(Mismatch, match=r"expected shape \(2, 3\)"):
        assert_valid_triangulation(np.array([[0, 1, 2]]), SQUARE)
    with pytest.raises(Mismatch, match="outside 0..3"):
        assert_valid_triangulation(np.array([[0, 1, 2], [0, 2, 4]]), SQUARE)
    with pytest.raises(Mismatch, match="repeats a vertex"):
        assert_valid_triangulation(np.array([[0, 1, 2], [0, 0, 2]]), SQUARE)


def test_valid_triangulation_rejects_lists_and_floats():
    with pytest.raises(Mismatch, match="got list"):
        assert_valid_triangulation([[0, 1, 2], [0, 2, 3]], SQUARE)
    with pytest.raises(Mismatch, match="got dtype float64"):
        assert_valid_triangulation(np.array([[0.0, 1, 2], [0, 2, 3]]), SQUARE)


def test_valid_triangulation_allows_a_zero_area_ear_at_a_collinear_vertex():
    # Vertex 1 lies on the edge 0–2 of the triangle 0, 2, 3.
    poly = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [1.0, 1.0]])
    assert_valid_triangulation(np.array([[0, 1, 3], [1, 2, 3]]), poly)
    assert_valid_triangulation(np.array([[0, 1, 2], [0, 2, 3]]), poly)


def test_valid_triangulation_agrees_with_area_on_random_fans_of_convex_polygons():
    rng = np.random.default_rng(0)
    angles = np.sort(rng.uniform(0, 2 * np.pi, 9))
    poly = np.column_stack([np.cos(angles), np.sin(angles)])
    for apex in range(9):
        fan = np.array([[apex, (apex + k) % 9, (apex + k + 1) % 9] for k in range(1, 8)])
        assert_valid_triangulation(fan, poly)


def test_same_triangles_up_to_rotation_not_reflection():
    assert_same_triangles(np.array([[2, 0, 1], [3, 4, 5]]), np.array([[3, 4, 5], [0, 1, 2]]))
    with pytest.raises(Mismatch, match=r"unexpected triangle\(s\) \(0, 2, 1\)"):
        assert_same_triangles(np.array([[0, 2, 1]]), np.array([[0, 1, 2]]))


def test_same_triangles_rejects_duplicates_and_wrong_shape():
    with pytest.raises(Mismatch, match="missing"):
        assert_same_triangles(np.array([[0, 1, 2], [0, 1, 2]]), np.array([[0, 1, 2], [0, 2, 3]]))
    with pytest.raises(Mismatch, match=r"expected shape \(1, 3\)"):
        assert_same_triangles(np.array([0, 1, 2]), np.array([[0, 1, 2]]))


# --- images ----------------------------------------------------------------------------


def test_image_close_passes_and_fails_with_position():
    expected = np.zeros((4, 5, 3))
    got = expected.copy()
    assert_image_close(got, expected, atol=1e-6)
    got[2, 3] = [1.0, 0.0, 0.0]
    with pytest.raises(ImageMismatch, match=r"1 of 20 pixels differ .*\[y, x\] = \[2, 3\]"):
        assert_image_close(got, expected, atol=1e-6)


def test_image_close_allows_a_stated_fraction_of_bad_pixels():
    expected = np.zeros((10, 10))
    got = expected.copy()
    got[0, 0] = 1.0
    assert_image_close(got, expected, atol=1e-6, max_bad_fraction=0.01)
    got[0, 1] = 1.0
    with pytest.raises(ImageMismatch):
        assert_image_close(got, expected, atol=1e-6, max_bad_fraction=0.01)


def test_image_close_shape_and_type_errors_are_image_mismatches():
    with pytest.raises(ImageMismatch, match=r"expected shape \(4, 5\), got \(5, 4\)"):
        assert_image_close(np.zeros((5, 4)), np.zeros((4, 5)), atol=1e-6)
    with pytest.raises(ImageMismatch, match="got list"):
        assert_image_close([[0.0]], np.zeros((1, 1)), atol=1e-6)


def test_image_close_masks_exact_and_bool():
    mask = np.eye(3, dtype=bool)
    assert_image_close(mask.copy(), mask)
    with pytest.raises(ImageMismatch, match="got dtype int64"):
        assert_image_close(mask.astype(np.int64), mask)
    got = mask.copy()
    got[0, 1] = True
    with pytest.raises(ImageMismatch, match=r"1 of 9 pixels differ; first at \[y, x\] = \[0, 1\]"):
        assert_image_close(got, mask)


def test_image_close_rejects_nan_images():
    with pytest.raises(ImageMismatch, match="got nan"):
        assert_image_close(np.full((2, 2), np.nan), np.zeros((2, 2)), atol=10.0)


# --- raises ----------------------------------------------------------------------------


def _raise(exc):
    def f(*args, **kwargs):
        raise exc

    return f


def test_assert_raises_passes_on_the_named_exception_and_subclasses():
    assert_raises(_raise(ValueError("w = 0")), [1, 2, 0])

    class NotInvertible(ValueError):
        pass

    assert_raises(_raise(NotInvertible("singular")), exc_type="ValueError")


def test_assert_raises_fails_when_the_call_returns():
    with pytest.raises(Mismatch, match="expected ValueError, but it returned"):
        assert_raises(lambda p: np.array([np.inf, np.inf]), [1, 2, 0])


def test_assert_raises_fails_on_another_exception():
    with pytest.raises(Mismatch, match="expected ValueError, got ZeroDivisionError"):
        assert_raises(_raise(ZeroDivisionError("division by zero")), [1, 2, 0])


def test_assert_raises_reads_submission_errors():
    from grader.errors import SubmissionError

    raised = SubmissionError("raised", "f raised ValueError: bad", exc_type="ValueError")
    other = SubmissionError("raised", "f raised TypeError: bad", exc_type="TypeError")
    missing = SubmissionError("missing", "no function f in the notebook")
    assert_raises(_raise(raised), 1)
    with pytest.raises(Mismatch, match="expected ValueError, got TypeError"):
        assert_raises(_raise(other), 1)
    with pytest.raises(SubmissionError):
        assert_raises(_raise(missing), 1)


def test_assert_raises_accepts_a_subclass_named_in_the_hierarchy_sent():
    from grader.errors import SubmissionError, exception_names

    solve = SubmissionError(
        "raised",
        "f raised LinAlgError: Singular matrix",
        exc_type="LinAlgError",
        exc_mro=exception_names(np.linalg.LinAlgError),
    )
    assert solve.exc_mro[:2] == ("LinAlgError", "ValueError")
    assert_raises(_raise(solve), 1)
    with pytest.raises(Mismatch, match="expected TypeError, got LinAlgError"):
        assert_raises(_raise(solve), 1, exc_type="TypeError")


def test_a_hierarchy_that_crossed_the_pipe_is_validated():
    from grader.errors import SubmissionError

    def sent(mro):
        return SubmissionError.from_dict(
            {"kind": "raised", "exc_type": "E", "message": "f raised E", "exc_mro": mro}
        ).exc_mro

    assert sent(["E", "ValueError"]) == ("E", "ValueError")
    assert sent(["E", "Value Error"]) == ()
    assert sent(["E"] * 17) == ()
    assert sent("ValueError") == ()
    assert sent([1]) == ()


# --- containers ------------------------------------------------------------------------

close = functools.partial(assert_scalar_close, atol=1e-9)


def test_assert_tuple_checks_length_type_and_each_element():
    assert_tuple((1, 0.5), (1, 0.5), [assert_equal_int, close])
    assert_tuple([1, 0.5], (1, 0.5), [assert_equal_int, close])
    with pytest.raises(Mismatch, match="expected a tuple of 2, got 3 values"):
        assert_tuple((1, 0.5, 0), (1, 0.5), [assert_equal_int, close])
    with pytest.raises(Mismatch, match="expected a tuple of 2, got numpy.ndarray"):
        assert_tuple(np.array([1, 0.5]), (1, 0.5), [assert_equal_int, close])
    with pytest.raises(Mismatch, match="t: expected 0.5, got 0.25"):
        assert_tuple((1, 0.25), (1, 0.5), [assert_equal_int, close], ["index", "t"])


def test_assert_tuple_keeps_image_mismatches_as_images():
    image = functools.partial(assert_image_close, atol=1e-6)
    with pytest.raises(ImageMismatch, match="^image: "):
        assert_tuple(
            (np.ones((2, 2)), 0), (np.zeros((2, 2)), 0), [image, assert_equal_int], ["image"]
        )


def test_assert_list_item_by_item():
    same = functools.partial(assert_close, atol=1e-9)
    assert_list([np.zeros(2), np.ones(1)], [np.zeros(2), np.ones(1)], same)
    with pytest.raises(Mismatch, match=r"level 1: expected shape \(1,\), got \(2,\)"):
        assert_list([np.zeros(2), np.ones(2)], [np.zeros(2), np.ones(1)], same, what="level")
    with pytest.raises(Mismatch, match="expected a list, got numpy.ndarray"):
        assert_list(np.zeros((2, 2)), [np.zeros(2), np.zeros(2)], same)


def test_assert_dict_keys_and_values():
    expected = {"lengths": True, "angles": False}
    assert_dict({"angles": False, "lengths": True}, expected, assert_bool_equal)
    with pytest.raises(Mismatch, match="missing key"):
        assert_dict({"lengths": True}, expected, assert_bool_equal)
    with pytest.raises(Mismatch, match="unexpected key"):
        assert_dict({**expected, "area": True}, expected, assert_bool_equal)
    with pytest.raises(Mismatch, match="key 'angles': expected False, got True"):
        assert_dict({"lengths": True, "angles": True}, expected, assert_bool_equal)
    with pytest.raises(Mismatch, match="expected True or False, got int"):
        assert_dict({"lengths": 1, "angles": False}, expected, assert_bool_equal)
