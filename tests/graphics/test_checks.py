"""The one validation module: every message names the argument, the expectation and what came."""

from __future__ import annotations

import numpy as np
import pytest

from graphics import _checks


def test_check_array_converts_to_float64_without_touching_the_input():
    given = [[1, 2], [3, 4]]
    got = _checks.check_array(given, "points", ("N", 2))
    assert got.dtype == np.float64
    assert given == [[1, 2], [3, 4]]


@pytest.mark.parametrize(
    ("value", "shape", "message"),
    [
        ([1.0, 2.0, 3.0], ("N", 2), r"points must have shape \(N, 2\); got \(3,\)"),
        (np.zeros((2, 4)), [("N", 2), ("N", 3)], r"\(N, 2\) or \(N, 3\); got \(2, 4\)"),
        (np.zeros((5, 4)), (..., 3), r"points must have shape \(\.\.\., 3\); got \(5, 4\)"),
        (np.zeros(2), (), r"points must have shape \(\); got \(2,\)"),
    ],
)
def test_check_array_rejects_wrong_shapes(value, shape, message):
    with pytest.raises(ValueError, match=message):
        _checks.check_array(value, "points", shape)


def test_leading_ellipsis_accepts_any_number_of_leading_dimensions():
    for shape in [(3,), (4, 3), (2, 5, 3)]:
        assert _checks.check_array(np.zeros(shape), "rgb", (..., 3)).shape == shape


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_check_array_rejects_non_finite_values_with_their_index(bad):
    value = np.zeros((3, 2))
    value[2, 1] = bad
    with pytest.raises(ValueError, match=r"points must be finite; got .* at index \(2, 1\)"):
        _checks.check_array(value, "points", ("N", 2))


def test_check_array_allows_non_finite_when_asked():
    got = _checks.check_array([np.inf], "t", ("N",), finite=False)
    assert np.isinf(got[0])


def test_check_array_rejects_what_is_not_numeric():
    with pytest.raises(ValueError, match=r"points must be an array of float64 numbers; got str"):
        _checks.check_array("abc", "points")


def test_check_scalar_reports_the_interval():
    with pytest.raises(ValueError, match=r"fovy must be a number in \(0, 3.14159\); got 4.0"):
        _checks.check_scalar(4.0, "fovy", low=0, high=np.pi, low_open=True, high_open=True)
    with pytest.raises(ValueError, match=r"theta must have shape \(\); got \(2,\)"):
        _checks.check_scalar([1.0, 2.0], "theta")


@pytest.mark.parametrize("bad", [True, 2.5, "3", None])
def test_check_int_rejects_what_is_not_an_integer(bad):
    with pytest.raises(ValueError, match=r"n must be an integer; got"):
        _checks.check_int(bad, "n")


def test_check_int_accepts_whole_floats_and_numpy_integers():
    assert _checks.check_int(3.0, "n") == 3
    assert _checks.check_int(np.int64(7), "n", low=0, high=7) == 7


def test_check_range_names_the_first_value_outside():
    with pytest.raises(ValueError, match=r"rgb must lie in \[0, 1\]; got -0.5 at index \(1, 0\)"):
        _checks.check_range(np.array([[0.0, 0.2], [-0.5, 2.0]]), "rgb", 0.0, 1.0)


def test_check_nonzero_names_the_row():
    with pytest.raises(
        ValueError, match=r"normals must be non-zero vectors; got a zero one at index 1"
    ):
        _checks.check_nonzero(np.array([[1.0, 0, 0], [0, 0, 0]]), "normals")


def test_normalize_gives_unit_rows():
    got = _checks.normalize(np.array([[3.0, 4.0], [0.0, 2.0]]), "v")
    np.testing.assert_allclose(np.linalg.norm(got, axis=1), 1.0)
