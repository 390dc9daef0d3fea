"""The reference of a made-up notebook, ``90_toy``, that the grader's own tests grade."""

from __future__ import annotations

import numpy as np


def double(x: float) -> float:
    return 2.0 * x


def identity(n: int) -> np.ndarray:
    return np.eye(n)


def checked_sqrt(x: float) -> float:
    if x < 0:
        raise ValueError(f"x must be >= 0; got {x}")
    return float(np.sqrt(x))


def gradient(n: int) -> np.ndarray:
    return np.tile(np.linspace(0.0, 1.0, n), (n, 1))


def triple(x: float) -> float:
    return 3.0 * x
