"""The plain-data encoding both sides of the process boundary share: JSON lines.

Values that cross: ``None``, ``bool``, ``int``, ``float`` (``inf`` and ``nan``
included), ``str``, ``list``, ``tuple``, ``dict`` with ``str`` keys, and numpy
scalars and arrays of bool, int, uint or float dtype (sent as dtype, shape and
base64 data). Types are matched exactly: a subclass of ``int``, of
``numpy.ndarray`` or of anything else, an object with ``__array__``, an object
array or a structured array is an :class:`UnsupportedValue`. Never pickle.

A JSON object on the wire is always one of the tagged forms ``{"$tuple": [...]}``,
``{"$dict": [[key, value], ...]}``, ``{"$array": {...}}`` or ``{"$scalar": {...}}``,
so no learner value can pass for another.

This module runs inside the sandboxed child too (it is copied there), so it
imports nothing but the standard library and numpy.
"""

from __future__ import annotations

import base64
import json
from typing import Any

import numpy as np

MAX_DEPTH = 64
MAX_CONTAINERS = 1_000_000
_KINDS = "biuf"


class UnsupportedValue(TypeError):
    """A value that is not plain data and so cannot be graded."""


class WireError(ValueError):
    """A line that is not a well-formed encoding."""


def describe(value: object) -> str:
    """A short name of the value's type for messages, e.g. ``'numpy.matrix'``."""
    kind = type(value)
    module = kind.__module__
    return kind.__qualname__ if module == "builtins" else f"{module}.{kind.__qualname__}"


def _plain_dtype(dtype: np.dtype) -> bool:
    return dtype.kind in _KINDS and dtype.fields is None and dtype.subdtype is None


def encode(value: Any, _depth: int = 0) -> Any:
    """Turn a plain value into JSON-ready data, or raise :class:`UnsupportedValue`.

    Examples
    --------
    >>> encode((1, 2.5, None))
    {'$tuple': [1, 2.5, None]}
    >>> decode(encode({"a": np.arange(3)}))["a"]
    array([0, 1, 2])
    """
    if _depth > MAX_DEPTH:
        raise UnsupportedValue(f"a value nested more than {MAX_DEPTH} levels deep")
    kind = type(value)
    if value is None or kind in (bool, int, float, str):
        return value
    if kind is list:
        return [encode(v, _depth + 1) for v in value]
    if kind is tuple:
        return {"$tuple": [encode(v, _depth + 1) for v in value]}
    if kind is dict:
        items = []
        for key, item in value.items():
            if type(key) is not str:
                raise UnsupportedValue(f"a dict key of type {describe(key)} (keys must be str)")
            items.append([key, encode(item, _depth + 1)])
        return {"$dict": items}
    if kind is np.ndarray:
        if not _plain_dtype(value.dtype):
            raise UnsupportedValue(f"a numpy array of dtype {value.dtype}")
        data = base64.b64encode(np.ascontiguousarray(value).tobytes()).decode("ascii")
        return {"$array": {"dtype": value.dtype.str, "shape": list(value.shape), "data": data}}
    if isinstance(value, np.generic) and kind is value.dtype.type and _plain_dtype(value.dtype):
        data = base64.b64encode(value.tobytes()).decode("ascii")
        return {"$scalar": {"dtype": value.dtype.str, "data": data}}
    raise UnsupportedValue(describe(value))


def _dtype(text: object) -> np.dtype:
    if not isinstance(text, str) or len(text) > 8:
        raise WireError(f"bad dtype {text!r}")
    try:
        dtype = np.dtype(text)
    except TypeError as exc:
        raise WireError(f"bad dtype {text!r}") from exc
    if not _plain_dtype(dtype):
        raise WireError(f"bad dtype {text!r}")
    return dtype


def _raw(data: object) -> bytes:
    if not isinstance(data, str):
        raise WireError("array data must be base64 text")
    try:
        return base64.b64decode(data.encode("ascii"), validate=True)
    except ValueError as exc:
        raise WireError("array data is not base64") from exc


def decode(data: Any) -> Any:
    """Rebuild a value from :func:`encode`'s form, or raise :class:`WireError`."""
    kind = type(data)
    if data is None or kind in (bool, int, float, str):
        return data
    if kind is list:
        return [decode(v) for v in data]
    if kind is not dict or len(data) != 1:
        raise WireError(f"unexpected {describe(data)} on the wire")
    ((tag, body),) = data.items()
    if tag == "$tuple" and type(body) is list:
        return tuple(decode(v) for v in body)
    if tag == "$dict" and type(body) is list:
        out = {}
        for pair in body:
            if type(pair) is not list or len(pair) != 2 or type(pair[0]) is not str:
                raise WireError("malformed dict item")
            out[pair[0]] = decode(pair[1])
        return out
    if tag == "$array" and type(body) is dict:
        dtype = _dtype(body.get("dtype"))
        shape = body.get("shape")
        if type(shape) is not list or not all(type(n) is int and n >= 0 for n in shape):
            raise WireError(f"bad shape {shape!r}")
        raw = _raw(body.get("data"))
        if len(raw) != int(np.prod(shape, dtype=np.int64)) * dtype.itemsize:
            raise WireError(f"array data does not fit shape {tuple(shape)} of {dtype}")
        array = np.frombuffer(raw, dtype=dtype).reshape(shape)
        return array.astype(dtype.newbyteorder("="), copy=True)
    if tag == "$scalar" and type(body) is dict:
        dtype = _dtype(body.get("dtype"))
        raw = _raw(body.get("data"))
        if len(raw) != dtype.itemsize:
            raise WireError(f"scalar data does not fit {dtype}")
        return np.frombuffer(raw, dtype=dtype).astype(dtype.newbyteorder("="))[0]
    raise WireError(f"unknown tag {tag!r}")


def dumps(message: Any) -> str:
    """One JSON line (without the newline) of an already encoded message."""
    return json.dumps(message, separators=(",", ":"))


def loads(line: str | bytes) -> Any:
    """Parse one JSON line into encoded data; malformed lines raise :class:`WireError`.

    A line of more than :data:`MAX_CONTAINERS` lists and objects is refused before
    it is parsed: a few MiB of ``[[],[],…]`` would otherwise cost gigabytes.
    """
    opening = (b"[", b"{") if isinstance(line, bytes) else ("[", "{")
    containers = line.count(opening[0]) + line.count(opening[1])
    if containers > MAX_CONTAINERS:
        raise WireError(
            f"a value of more than {MAX_CONTAINERS:,} lists, tuples and dicts "
            f"({containers:,}); send arrays as numpy arrays"
        )
    try:
        return json.loads(line)
    except (ValueError, RecursionError) as exc:
        raise WireError(f"not a JSON line: {exc}") from exc


def roundtrip(value: Any) -> Any:
    """``decode(encode(value))`` through real JSON text: what the other side would see."""
    return decode(loads(dumps(encode(value))))
