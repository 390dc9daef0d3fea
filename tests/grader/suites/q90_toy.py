"""A question suite for the made-up notebook ``90_toy`` (the grader's tests use it).

It compares with a small local ``Mismatch`` so that it depends on nothing but
the plugin.
"""

import numpy as np
import pytest

import tests.grader.toy_reference as ref
from grader.errors import SubmissionError
from grader.plugin import public, question

NOTEBOOK = "90_toy"
REFERENCE_MODULES = ("tests.grader.toy_reference",)


class Mismatch(AssertionError):
    def __init__(self, message, expected, got):
        super().__init__(message)
        self.expected, self.got = expected, got


class ImageMismatch(Mismatch):
    is_image = True


def close(got, expected, cls=Mismatch):
    if type(got) is not type(expected) and not (
        isinstance(got, float | np.floating) and isinstance(expected, float | np.floating)
    ):
        raise cls(f"expected {type(expected).__name__}, got {type(got).__name__}", expected, got)
    if isinstance(expected, np.ndarray) and got.shape != expected.shape:
        raise cls(f"expected shape {expected.shape}, got {got.shape}", expected, got)
    if not np.allclose(got, expected, atol=1e-9):
        raise cls("values differ", expected, got)


@question("double", points=1)
@pytest.mark.parametrize("x", [public(1.0), public(-2.5), 3.0, 1e6])
def test_double(submission, x):
    close(submission.double(x), ref.double(x))


@question("identity", points=2)
@pytest.mark.parametrize("n", [public(2), 3])
def test_identity(submission, n):
    close(submission.identity(n), ref.identity(n))


@question("checked_sqrt", points=2)
@pytest.mark.parametrize("x", [public(4.0), 2.0])
def test_checked_sqrt(submission, x):
    close(submission.checked_sqrt(x), ref.checked_sqrt(x))


@question("checked_sqrt", points=2)
def test_checked_sqrt_negative(submission):
    with pytest.raises(SubmissionError) as info:
        submission.checked_sqrt(-1.0)
    assert info.value.exc_type == "ValueError", f"expected ValueError, got {info.value.message}"


@question("gradient", points=1)
@pytest.mark.parametrize("n", [public(8)])
def test_gradient(submission, n):
    close(submission.gradient(n), ref.gradient(n), ImageMismatch)
