"""A second made-up notebook, ``91_extra``, so that one learner can hand in two."""

import pytest

import tests.grader.toy_reference as ref
from grader.plugin import public, question

NOTEBOOK = "91_extra"
REFERENCE_MODULES = ("tests.grader.toy_reference",)


@question("triple", points=1)
@pytest.mark.parametrize("x", [public(1.0), 2.0])
def test_triple(submission, x):
    assert submission.triple(x) == ref.triple(x), "values differ"
