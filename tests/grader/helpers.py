"""Building small notebooks for the grader's tests."""

from __future__ import annotations

from pathlib import Path

import nbformat

SUITES = Path(__file__).parent / "suites"

TOY_CORRECT = """
import numpy as np

def double(x):
    return 2.0 * x

def identity(n):
    return np.eye(n)

def checked_sqrt(x):
    if x < 0:
        raise ValueError("negative")
    return float(np.sqrt(x))

def gradient(n):
    return np.tile(np.linspace(0.0, 1.0, n), (n, 1))
"""


def notebook(*cells: str | tuple[str, list[str]], metadata: dict | None = None):
    """A v4 notebook of code cells; a cell given as (source, tags) carries tags.

    A cell whose source starts with ``"# md"`` becomes a markdown cell.
    """
    node = nbformat.v4.new_notebook()
    for cell in cells:
        source, tags = cell if isinstance(cell, tuple) else (cell, [])
        if source.startswith("# md"):
            new = nbformat.v4.new_markdown_cell(source)
        else:
            new = nbformat.v4.new_code_cell(source)
        if tags:
            new.metadata["tags"] = tags
        node.cells.append(new)
    node.metadata.update(metadata or {})
    return node


def write(path: Path, *cells: str | tuple[str, list[str]], metadata: dict | None = None) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(notebook(*cells, metadata=metadata), str(path))
    return path
