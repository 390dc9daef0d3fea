"""Notebook 03, camera and projection: the questions and their cases.

Graded (points): ``look_at`` (3), ``perspective`` (3), ``orthographic`` (2),
``parallel_projection`` (2), ``perspective_projection`` (2),
``pixel_to_ndc`` (2), ``ndc_to_pixel`` (1). Matrices are compared with
:mod:`graphics.camera` entry by entry within ``ATOL`` = 1e-9 plus
``RTOL`` = 1e-9; ``parallel_projection`` and ``perspective_projection`` only up to a
non-zero common factor (k·M is the same projection as M);
``pixel_to_ndc`` and ``ndc_to_pixel`` return a pair
``(x, y)``: two numbers for scalar input, two float arrays for array input.
``look_at`` must raise ``ValueError`` when ``up`` is parallel to the gaze (one
case), ``perspective`` when ``near == far``, when ``near <= 0`` (with
``near = 0`` every depth maps to z_ndc = 1, so the depth test sees nothing;
with ``near < 0`` the frustum reaches behind the eye, where ``w = -z`` is
negative and the division mirrors the points) and when ``fovy`` is outside
(0, π) (one case each, three of nine).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from grader import hidden
from grader.compare import (
    Mismatch,
    assert_close,
    assert_raises,
    assert_scalar_close,
    assert_tuple,
)
from grader.plugin import public, question
from grader.questions import ATOL, RTOL
from graphics import camera as ref

NOTEBOOK = "03_camera_and_projection"
REFERENCE_MODULES = ("graphics.camera",)


def _hidden(key: int) -> np.random.Generator:
    """Inputs of hidden cases, drawn from the instructor's secret at grading time."""
    return hidden.rng(NOTEBOOK, key)


def _matrix(got, expected):
    assert_close(got, expected, shape=(4, 4), atol=ATOL, rtol=RTOL)


def _same_projection(got, expected):
    """Equal up to a non-zero common factor: k·M and M are the same projective map."""
    # Type, dtype, shape and finiteness first; the values are compared after scaling.
    assert_close(got, expected, shape=(4, 4), atol=np.inf)
    index = np.unravel_index(np.argmax(np.abs(expected)), expected.shape)
    if got[index] == 0:
        raise Mismatch(
            f"entry {list(map(int, index))}: expected {expected[index]:g} (up to a common "
            "factor), got 0",
            expected=expected,
            got=got,
        )
    try:
        _matrix(got * (expected[index] / got[index]), expected)
    except Mismatch as e:
        raise Mismatch(
            f"after scaling to the reference's entry {list(map(int, index))}: {e.message}",
            expected=expected,
            got=got,
        ) from None


@question("look_at", points=3)
@pytest.mark.parametrize(
    "eye, center, up",
    [
        public([0.0, 0.0, 5.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0], id="on z"),
        public([3.0, 2.0, 1.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0], id="oblique"),
        pytest.param([1.0, 5.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0], id="from above"),
        pytest.param([0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [0.0, 3.0, 0.0], id="long up"),
        pytest.param([0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [0.3, 1.0, 0.2], id="tilted up"),
        pytest.param(*(_hidden(0).normal(size=(3, 3)) * [4, 1, 1]).tolist(), id="random"),
    ],
)
def test_look_at(submission, eye, center, up):
    eye, center, up = (np.array(v) for v in (eye, center, up))
    _matrix(submission.look_at(eye, center, up), ref.look_at(eye, center, up))


@question("look_at", points=3)
@pytest.mark.parametrize(
    "eye, center, up",
    [pytest.param([0.0, 0.0, 5.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], id="up along the gaze")],
)
def test_look_at_rejects_parallel_up(submission, eye, center, up):
    assert_raises(submission.look_at, np.array(eye), np.array(center), np.array(up))


@question("perspective", points=3)
@pytest.mark.parametrize(
    "fovy, aspect, near, far",
    [
        public(np.pi / 2, 2.0, 1.0, 3.0, id="90 degrees"),
        pytest.param(np.pi / 3, 1.0, 0.1, 100.0, id="60 degrees"),
        pytest.param(0.5, 16 / 9, 2.0, 5.0, id="narrow"),
        pytest.param(2.5, 0.75, 0.5, 50.0, id="wide"),
        pytest.param(
            _hidden(10).uniform(0.3, 2.5),
            _hidden(11).uniform(0.5, 2.0),
            _hidden(12).uniform(0.1, 2.0),
            _hidden(13).uniform(3.0, 60.0),
            id="random",
        ),
        pytest.param(
            _hidden(19).uniform(0.3, 2.5),
            _hidden(20).uniform(0.5, 2.0),
            _hidden(21).uniform(0.01, 0.1),
            _hidden(22).uniform(100.0, 1000.0),
            id="random, deep",
        ),
    ],
)
def test_perspective(submission, fovy, aspect, near, far):
    _matrix(
        submission.perspective(fovy, aspect, near, far), ref.perspective(fovy, aspect, near, far)
    )


@question("perspective", points=3)
@pytest.mark.parametrize(
    "fovy, aspect, near, far",
    [
        pytest.param(1.0, 1.0, 2.0, 2.0, id="near == far"),
        pytest.param(1.0, 1.0, -1.0, 10.0, id="near behind the eye"),
        pytest.param(np.pi, 1.0, 1.0, 10.0, id="fovy = pi"),
    ],
)
def test_perspective_rejects(submission, fovy, aspect, near, far):
    assert_raises(submission.perspective, fovy, aspect, near, far)


@question("orthographic", points=2)
@pytest.mark.parametrize(
    "bounds",
    [
        public((-2.0, 2.0, -1.0, 1.0, 0.0, 10.0), id="box"),
        pytest.param((-1.0, 1.0, -1.0, 1.0, -1.0, 1.0), id="unit cube"),
        pytest.param((0.0, 640.0, 480.0, 0.0, -1.0, 1.0), id="window"),
        pytest.param((-3.0, 5.0, 2.0, 4.0, 1.0, 7.0), id="off centre"),
        pytest.param(
            tuple((_hidden(14).uniform(-5.0, 0.0, 3)[:, None] + [0.0, 6.0]).ravel()), id="random"
        ),
    ],
)
def test_orthographic(submission, bounds):
    _matrix(submission.orthographic(*bounds), ref.orthographic(*bounds))


@question("parallel_projection", points=2)
@pytest.mark.parametrize(
    "v, q, n",
    [
        public([0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], id="onto z=0"),
        pytest.param([1.0, 0.0, -1.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], id="oblique"),
        pytest.param([0.0, 1.0, 0.0], [0.0, 2.0, 0.0], [0.0, 3.0, 0.0], id="long normal"),
        pytest.param(*_hidden(1).normal(size=(3, 3)).tolist(), id="random"),
    ],
)
def test_parallel_projection(submission, v, q, n):
    v, q, n = (np.array(x) for x in (v, q, n))
    _same_projection(submission.parallel_projection(v, q, n), ref.parallel_projection(v, q, n))


@question("perspective_projection", points=2)
@pytest.mark.parametrize(
    "q, n",
    [
        public([0.0, 0.0, -1.0], [0.0, 0.0, 1.0], id="z = -1"),
        pytest.param([0.0, 0.0, -2.0], [0.0, 0.0, -1.0], id="flipped normal"),
        pytest.param([1.0, 2.0, 3.0], [0.5, 0.0, 2.0], id="oblique"),
        pytest.param(*_hidden(2).normal(size=(2, 3)).tolist(), id="random"),
    ],
)
def test_perspective_projection(submission, q, n):
    q, n = np.array(q), np.array(n)
    _same_projection(submission.perspective_projection(q, n), ref.perspective_projection(q, n))


def _pair(got, expected):
    """(x, y): numbers for scalar input, arrays for array input."""
    if np.ndim(expected[0]) == 0:
        one = functools.partial(assert_scalar_close, atol=ATOL, rtol=RTOL)
    else:
        one = functools.partial(assert_close, atol=ATOL, rtol=RTOL)
    assert_tuple(got, expected, [one, one], ["x", "y"])


@question("pixel_to_ndc", points=2)
@pytest.mark.parametrize(
    "px, py, width, height",
    [
        public(500, 250, 1000, 1000, id="lecture example"),
        public(0, 0, 640, 480, id="top-left corner"),
        pytest.param(640.0, 480.0, 640, 480, id="bottom-right corner"),
        pytest.param(12.5, 300.25, 800, 600, id="fractional"),
        pytest.param(
            np.array([0.0, 100.0, 37.0]), np.array([50.0, 0.0, 99.0]), 100, 100, id="arrays"
        ),
        pytest.param(
            _hidden(15).uniform(0, 320, 4), _hidden(16).uniform(0, 200, 4), 320, 200, id="random"
        ),
    ],
)
def test_pixel_to_ndc(submission, px, py, width, height):
    _pair(submission.pixel_to_ndc(px, py, width, height), ref.pixel_to_ndc(px, py, width, height))


@question("ndc_to_pixel", points=1)
@pytest.mark.parametrize(
    "x, y, width, height",
    [
        public(0.0, 0.5, 1000, 1000, id="lecture example"),
        pytest.param(-1.0, 1.0, 640, 480, id="top-left corner"),
        pytest.param(0.25, -0.75, 800, 600, id="inside"),
        pytest.param(np.array([-1.0, 0.0, 0.5]), np.array([1.0, -1.0, 0.2]), 64, 32, id="arrays"),
        pytest.param(
            _hidden(17).uniform(-1, 1, 5), _hidden(18).uniform(-1, 1, 5), 400, 300, id="random"
        ),
    ],
)
def test_ndc_to_pixel(submission, x, y, width, height):
    _pair(submission.ndc_to_pixel(x, y, width, height), ref.ndc_to_pixel(x, y, width, height))
