"""Notebook 07, illumination: the questions and their cases.

Graded (points): ``reflect`` (2), ``phong_intensity`` (5), ``attenuation``
(2). ``Light``, ``Material`` and ``shade`` are not graded: objects do not
cross to the learner's process (only plain data does), and ``shade`` is the
notebook's demo built from the graded pieces.

Values are compared with :mod:`graphics.illumination` within ``COLOR_ATOL``
= 1e-6 (``reflect``: ``ATOL`` = 1e-9). A single intensity may come back as
a number or a 0-d array; rows and RGB as float arrays of the reference's
shape. The cases include non-unit vectors (the formulas need unit ones, so
normalize), a light behind the surface (no diffuse and no specular term), a
viewer outside the highlight (v·r < 0), RGB lights and per-point
attenuation.
"""

from __future__ import annotations

import numpy as np
import pytest

from grader import hidden
from grader.compare import assert_close, assert_scalar_close
from grader.plugin import public, question
from grader.questions import ATOL, COLOR_ATOL
from graphics import illumination as ref

NOTEBOOK = "07_illumination"
REFERENCE_MODULES = ("graphics.illumination",)


def _hidden(key: int) -> np.random.Generator:
    """Inputs of hidden cases, drawn from the instructor's secret at grading time."""
    return hidden.rng(NOTEBOOK, key)


def _value(got, expected, atol=COLOR_ATOL):
    expected = np.asarray(expected)
    if expected.ndim == 0:
        assert_scalar_close(got, float(expected), atol=atol)
    else:
        assert_close(got, expected, atol=atol)


def _unit_rows(seed: int, n: int, towards_z: bool = False) -> np.ndarray:
    rows = _hidden(seed).normal(size=(n, 3))
    if towards_z:
        rows[:, 2] = np.abs(rows[:, 2]) + 0.5
    return rows


@question("reflect", points=2)
@pytest.mark.parametrize(
    "l, n",
    [
        public(np.array([1.0, 1.0, 0.0]), np.array([0.0, 1.0, 0.0]), id="45 degrees"),
        public(np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, 1.0]), id="straight up"),
        pytest.param(np.array([0.3, -0.2, 0.9]), np.array([0.0, 0.0, 5.0]), id="long normal"),
        pytest.param(_unit_rows(0, 6), _unit_rows(1, 6), id="random rows"),
        pytest.param(_unit_rows(2, 4), np.array([1.0, 2.0, 2.0]), id="rows, one normal"),
    ],
)
def test_reflect(submission, l, n):  # noqa: E741 - the lecture's name
    assert_close(submission.reflect(l, n), ref.reflect(l, n), atol=ATOL)


UP = np.array([0.0, 0.0, 1.0])
# Positional order: n, l, v, ia, id, is_, ka, kd, ks, shininess.
PHONG_CASES = [
    public(
        (UP, UP, UP, 0.0, 1.0, 1.0, 0.0, 0.5, 0.5, 10.0),
        {},
        id="light and eye overhead",
    ),
    public(
        (
            UP,
            np.array([1.0, 0.0, 1.0]),
            np.array([-1.0, 0.0, 1.0]),
            0.2,
            1.0,
            1.0,
            0.3,
            0.6,
            0.4,
            8.0,
        ),
        {},
        id="mirror direction",
    ),
    pytest.param(
        (
            UP,
            np.array([0.0, 2.0, 3.0]),
            np.array([1.0, -1.0, 4.0]),
            0.1,
            0.8,
            0.9,
            0.2,
            0.7,
            0.5,
            32.0,
        ),
        {},
        id="non-unit vectors",
    ),
    pytest.param(
        (
            UP,
            np.array([0.0, 1.0, -0.5]),
            np.array([0.0, -1.0, 0.5]),
            0.3,
            1.0,
            1.0,
            0.4,
            0.7,
            0.9,
            4.0,
        ),
        {},
        id="light behind the surface",
    ),
    pytest.param(
        (
            UP,
            np.array([-1.0, 0.0, -0.1]),
            np.array([1.0, 0.0, 0.1]),
            0.0,
            1.0,
            1.0,
            0.0,
            0.6,
            0.8,
            1.0,
        ),
        {},
        id="light grazing from behind",
    ),
    pytest.param(
        (
            UP,
            np.array([1.0, 0.0, 1.0]),
            np.array([1.0, 0.0, 0.2]),
            0.1,
            1.0,
            1.0,
            0.2,
            0.6,
            0.8,
            2.0,
        ),
        {},
        id="viewer outside the highlight",
    ),
    pytest.param(
        (
            UP,
            np.array([0.2, 0.1, 1.0]),
            np.array([-0.3, 0.0, 1.0]),
            np.array([0.1, 0.1, 0.2]),
            np.array([1.0, 0.5, 0.2]),
            1.0,
            0.5,
            np.array([0.8, 0.2, 0.2]),
            0.5,
            20.0,
        ),
        {},
        id="rgb light and material",
    ),
    pytest.param(
        (
            _unit_rows(3, 8, towards_z=True),
            _unit_rows(4, 8),
            _unit_rows(5, 8, towards_z=True),
            0.2,
            0.9,
            0.7,
            0.3,
            0.6,
            0.5,
            16.0,
        ),
        {"ke": 0.05, "f_att": _hidden(6).uniform(0.1, 1.0, 8)},
        id="rows with emission and attenuation",
    ),
    pytest.param(
        (
            UP,
            np.array([0.5, 0.5, 1.0]),
            np.array([-0.4, -0.6, 1.0]),
            0.0,
            2.0,
            3.0,
            0.0,
            0.4,
            0.3,
            50.0,
        ),
        {"f_att": 0.25},
        id="scalar attenuation",
    ),
]


@question("phong_intensity", points=5)
@pytest.mark.parametrize("args, kwargs", PHONG_CASES)
def test_phong_intensity(submission, args, kwargs):
    _value(submission.phong_intensity(*args, **kwargs), ref.phong_intensity(*args, **kwargs))


@question("attenuation", points=2)
@pytest.mark.parametrize(
    "distance, coefficients",
    [
        public(np.array([0.5, 1.0, 2.0, 4.0]), {}, id="inverse square"),
        pytest.param(2.0, {}, id="a number"),
        pytest.param(
            np.array([0.0, 1.0, 3.0, 10.0]),
            {"constant": 1.0, "linear": 0.5, "quadratic": 0.1},
            id="all three",
        ),
        pytest.param(
            _hidden(7).uniform(0, 20, (3, 4)),
            {"constant": 0.5, "linear": 0.2, "quadratic": 0.0},
            id="linear",
        ),
    ],
)
def test_attenuation(submission, distance, coefficients):
    _value(
        submission.attenuation(distance, **coefficients), ref.attenuation(distance, **coefficients)
    )
