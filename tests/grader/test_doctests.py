"""The grader's docstring examples run (``make test`` collects doctests of graphics/ only)."""

import doctest
import importlib

import pytest

MODULES = [
    "grader.errors",
    "grader.wire",
    "grader.plugin",
    "grader.check",
    "grader.render",
    "grader.grade",
    "grader.release",
    "grader.report.text",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_run(name):
    module = importlib.import_module(name)
    flags = doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS
    failed, attempted = doctest.testmod(module, optionflags=flags, verbose=False)
    assert attempted > 0 and failed == 0
