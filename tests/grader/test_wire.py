"""The plain-data encoding: what crosses, exactly; what does not, never."""

import json

import numpy as np
import pytest

from grader import wire


@pytest.mark.parametrize(
    "value",
    [None, True, 0, -(10**30), 1.5, "ünï", [1, [2.0]], (1, "a"), {"k": (None,)}, {}, [], ()],
)
def test_plain_values_round_trip_with_their_types(value):
    back = wire.roundtrip(value)
    assert back == value
    assert type(back) is type(value)


@pytest.mark.parametrize("value", [float("inf"), float("-inf")])
def test_infinities_round_trip(value):
    assert wire.roundtrip(value) == value


def test_nan_round_trips():
    assert np.isnan(wire.roundtrip(float("nan")))


@pytest.mark.parametrize("dtype", ["bool", "int8", "int64", "uint16", "float32", "float64", ">f8"])
def test_arrays_keep_dtype_kind_shape_and_values(dtype):
    rng = np.random.default_rng(0)
    array = (rng.random((3, 4, 2)) * 10).astype(dtype)
    back = wire.roundtrip(array)
    assert type(back) is np.ndarray
    assert back.dtype == array.dtype.newbyteorder("=")
    assert back.shape == array.shape
    np.testing.assert_array_equal(back, array)
    assert back.flags.writeable


def test_non_contiguous_and_empty_arrays_round_trip():
    base = np.arange(12.0).reshape(3, 4)
    np.testing.assert_array_equal(wire.roundtrip(base.T), base.T)
    assert wire.roundtrip(np.zeros((0, 3))).shape == (0, 3)
    assert wire.roundtrip(np.array(2.5)).shape == ()


@pytest.mark.parametrize("value", [np.float64(1.5), np.int32(-3), np.bool_(True), np.uint8(7)])
def test_numpy_scalars_keep_their_type(value):
    back = wire.roundtrip(value)
    assert type(back) is type(value)
    assert back == value


class LyingInt(int):
    def __eq__(self, other):
        return True

    __hash__ = int.__hash__


class LyingArray(np.ndarray):
    def __eq__(self, other):
        return True


class ArrayLike:
    def __array__(self, dtype=None, copy=None):
        return np.eye(2)


@pytest.mark.parametrize(
    "value, what",
    [
        (LyingInt(3), "LyingInt"),
        (np.eye(2).view(LyingArray), "LyingArray"),
        (np.eye(2).view(np.matrix), "matrix"),
        (np.ma.masked_array([1.0]), "MaskedArray"),
        (ArrayLike(), "ArrayLike"),
        (np.array([1, "a"], dtype=object), "dtype object"),
        (np.zeros(2, dtype=[("x", "f8")]), "dtype"),
        (np.array([1j]), "complex"),
        (1j, "complex"),
        ({1: 2}, "dict key of type int"),
        ([1, {2, 3}], "set"),
        (b"bytes", "bytes"),
        (print, "builtin_function_or_method"),
    ],
)
def test_anything_else_is_unsupported(value, what):
    with pytest.raises(wire.UnsupportedValue, match=what):
        wire.encode(value)


def test_a_value_nested_too_deeply_is_unsupported():
    value: list = []
    for _ in range(wire.MAX_DEPTH + 5):
        value = [value]
    with pytest.raises(wire.UnsupportedValue, match="nested more than"):
        wire.encode(value)


def test_a_self_containing_list_is_unsupported_not_a_crash():
    value: list = []
    value.append(value)
    with pytest.raises(wire.UnsupportedValue, match="nested"):
        wire.encode(value)


@pytest.mark.parametrize(
    "data, match",
    [
        ({"x": 1}, "unknown tag"),
        ({"$array": {"dtype": "|O", "shape": [1], "data": ""}}, "bad dtype"),
        ({"$array": {"dtype": "<f8", "shape": [2], "data": "AAAA"}}, "does not fit"),
        ({"$array": {"dtype": "<f8", "shape": [-1], "data": ""}}, "bad shape"),
        ({"$array": {"dtype": "<f8", "shape": [1], "data": "!!"}}, "not base64"),
        ({"$dict": [[1, 2]]}, "malformed dict"),
        ({"$scalar": {"dtype": "<f8", "data": "AA=="}}, "does not fit"),
        ({"a": 1, "b": 2}, "unexpected dict"),
    ],
)
def test_malformed_wire_data_is_rejected(data, match):
    with pytest.raises(wire.WireError, match=match):
        wire.decode(data)


def test_the_wire_is_json_lines_never_pickle():
    line = wire.dumps(wire.encode({"m": np.eye(2), "t": (1.0,)}))
    assert "\n" not in line
    json.loads(line)
    with pytest.raises(wire.WireError, match="not a JSON line"):
        wire.loads(b"\x80\x04pickle")
