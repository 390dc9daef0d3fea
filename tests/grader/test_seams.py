"""The grader's modules meet at public names only, and use no private pytest API.

Read from the source with ``ast``: a name with a leading underscore that one
module (or test) takes from another, by ``from m import _x`` or as ``m._x``,
is a seam someone will trip over. Protocol names that pytest, IPython or
Python call (``_repr_html_``, ``__file__``) are not private.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PROJECT = Path(__file__).resolve().parents[2]
SOURCES = sorted(
    p
    for root in ("grader", "tests/grader", "benchmarks")
    for p in (PROJECT / root).rglob("*.py")
    if "golden" not in p.parts
)


def _private(name: str) -> bool:
    return name.startswith("_") and not name.endswith("_")


def _module_names(tree: ast.Module) -> set[str]:
    """The local names bound to modules of the project (``grader``, ``tests``, ``benchmarks``)."""
    ours = ("grader", "tests", "benchmarks")
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] in ours:
                    names.add(alias.asname or alias.name.split(".")[0])
        elif isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] in ours:
            names.update(alias.asname or alias.name for alias in node.names)
    return names


def crossings(path: Path) -> list[str]:
    """Every private name ``path`` takes from another module, as ``line: what``."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    modules = _module_names(tree)
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if (node.module or "").split(".")[0] == "_pytest":
                found.append(f"{node.lineno}: from {node.module} import ...")
            for alias in node.names:
                if node.module and _private(alias.name):
                    found.append(f"{node.lineno}: from {node.module} import {alias.name}")
        elif isinstance(node, ast.Import):
            found += [f"{node.lineno}: import {a.name}" for a in node.names if a.name == "_pytest"]
        elif isinstance(node, ast.Attribute) and _private(node.attr):
            base = node.value
            while isinstance(base, ast.Attribute):
                base = base.value
            if isinstance(base, ast.Name) and base.id in modules:
                found.append(f"{node.lineno}: {ast.unparse(node)}")
    return sorted(found, key=lambda line: int(line.split(":")[0]))


def test_the_check_sees_a_crossing(tmp_path):
    sample = tmp_path / "sample.py"
    sample.write_text(
        "from grader import plugin, sandbox\nfrom grader.grade import _grade\n"
        "from _pytest.mark import Mark\nplugin._ini()\nsandbox.HOST._probed\nself._own = 1\n"
        "plugin.ini_file()._repr_html_()\n"
    )
    assert crossings(sample) == [
        "2: from grader.grade import _grade",
        "3: from _pytest.mark import ...",
        "4: plugin._ini",
        "5: sandbox.HOST._probed",
    ]


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(PROJECT)))
def test_no_module_takes_another_modules_private_names(path):
    assert crossings(path) == []


def test_results_know_nothing_of_their_presentation():
    tree = ast.parse((PROJECT / "grader" / "results.py").read_text(encoding="utf-8"))
    imported = {
        node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom) and node.module
    }
    assert not {m for m in imported if m.startswith("grader.")}


def test_the_default_timeout_has_one_home():
    import inspect

    from grader import cli, grade, gradescope
    from grader.isolation import DEFAULT_TIMEOUT, Limits

    assert Limits().timeout == DEFAULT_TIMEOUT == 10.0
    assert inspect.signature(grade.main).parameters["timeout"].default == DEFAULT_TIMEOUT
    assert inspect.signature(gradescope.main).parameters["timeout"].default == DEFAULT_TIMEOUT
    parser = cli.build_parser()
    for verb in (["grade", "x", "--out", "y"], ["check", "x.ipynb"], ["gradescope"]):
        assert parser.parse_args(verb).timeout == DEFAULT_TIMEOUT, verb
    for source in ("grader/cli.py", "grader/gradescope.py", "grader/grade.py", "grader/check.py"):
        assert "10.0" not in (PROJECT / source).read_text(encoding="utf-8"), source
