"""The grader's docstring examples run (``make test`` collects doctests of graphics/ only).

The modules are discovered, not listed by hand: a new module with examples is
tested without anyone remembering to add it here.
"""

import doctest
import importlib
import pkgutil

import pytest

import grader

MODULES = sorted(m.name for m in pkgutil.walk_packages(grader.__path__, "grader."))


def test_discovery_finds_every_module_with_examples():
    # Modules with examples at the top level, and one in a subpackage.
    assert {"grader.compare", "grader.hidden", "grader.report.text"} <= set(MODULES)


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_run(name):
    module = importlib.import_module(name)
    flags = doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS
    failed, _ = doctest.testmod(module, optionflags=flags, verbose=False)
    assert failed == 0


def test_the_examples_that_were_missed_are_run():
    flags = doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS
    module = importlib.import_module("grader.compare")
    assert doctest.testmod(module, optionflags=flags, verbose=False).attempted > 0
