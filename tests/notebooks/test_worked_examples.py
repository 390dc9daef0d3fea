"""The lecture's worked examples, pinned by nbval in the solutions and in the learner copies.

A code cell whose first line is ``# NBVAL_CHECK_OUTPUT`` prints one of the notes' worked
examples, computed with the reference (``graphics``), so it runs before any stub is filled.
nbval, in lax mode (pyproject's ``addopts``), compares what such a cell prints with the
output stored in the notebook, but it silently compares nothing for a cell stored without an
execution count, and ``grader release`` clears outputs elsewhere. So these tests check that
every pinned cell has a stored output and an execution count in both folders, that the
learner copy's is the solution's, that the examples the notes work through are all there,
and that nbval really fails when a pinned result changes.
"""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[2]
MARK = "# NBVAL_CHECK_OUTPUT"
NAMES = sorted(path.stem for path in (ROOT / "solutions").glob("*.ipynb"))

# For each notebook, lines its pinned cells print: the results the notes work through.
EXPECTED = {
    "01_transformations_2d": [
        "T(c) R(90°) T(-c) =",
        "c      -> [2. 1.]",
        "the wrong order moves c: T(-c) R(90°) T(c) c = [-4.  3.]",
    ],
    "03_camera_and_projection": ["pixel_to_ndc(500, 250, 1000, 1000) = (0.0, 0.5)"],
    "05_triangulation_and_barycentric": [
        "  gamma = 1 - alpha - beta = 1.0000",
        "  the notes' alpha - beta - 1 = -1.0000",
    ],
    "06_color": [
        "          red (1.0, 0.0, 0.0) -> h =   0.0, s = 1.000, v = 1.000",
        "        green (0.0, 1.0, 0.0) -> h = 120.0, s = 1.000, v = 1.000",
        "         blue (0.0, 0.0, 1.0) -> h = 240.0, s = 1.000, v = 1.000",
        "         grey (0.5, 0.5, 0.5) -> h =   0.0, s = 0.000, v = 0.500",
        " r max, g < b (1.0, 0.0, 0.5) -> h = 330.0, s = 1.000, v = 1.000",
    ],
    "08_shading": [
        "moved like a point:       (S n) . (S t) = 8.000000",
        "by the inverse transpose: (S^-T n) . (S t) = 0.000000",
    ],
    "09_textures": [
        "1024x1024 -> 512x512 -> 256x256 -> 128x128 -> 64x64 -> 32x32 -> 16x16 -> 8x8 -> 4x4"
        " -> 2x2 -> 1x1"
    ],
    "10_visible_surfaces": ["back to front from the eye (9.5, 5.5): 5, 1, 4a, 2, 4b, 3"],
    "11_rasterization": [
        "d = 2dy - dx = 0, incE = 2dy = 4, incNE = 2(dy - dx) = -4",
        "pixels (0, 0)-(4, 2): (0, 0), (1, 0), (2, 1), (3, 1), (4, 2)",
        "pixels (4, 2)-(0, 0): (4, 2), (3, 1), (2, 1), (1, 0), (0, 0)",
        "CirclePaint(3, 4): (3, 4), (4, 3), (4, -3), (3, -4), (-3, -4), (-4, -3), (-4, 3), (-3, 4)",
        "the union: 28 pixels, the circle's: 28; the same set: True",
    ],
}


def _read(path: Path) -> nbformat.NotebookNode:
    with open(path, encoding="utf-8") as file:
        return nbformat.read(file, as_version=4)


def _pinned(path: Path) -> list[nbformat.NotebookNode]:
    return [
        cell
        for cell in _read(path).cells
        if cell.cell_type == "code" and cell.source.split("\n", 1)[0].strip() == MARK
    ]


def _printed(cell: nbformat.NotebookNode) -> list[str]:
    return "".join(o.get("text", "") for o in cell.outputs if o.output_type == "stream").split("\n")


def test_every_notebook_with_worked_examples_is_listed():
    assert set(EXPECTED) <= set(NAMES)
    assert {name for name in NAMES if _pinned(ROOT / "solutions" / f"{name}.ipynb")} == set(
        EXPECTED
    )


@pytest.mark.parametrize("folder", ["solutions", "notebooks"])
@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_the_worked_examples_are_stored_where_nbval_compares_them(folder, name):
    cells = _pinned(ROOT / folder / f"{name}.ipynb")
    for cell in cells:
        # Without an execution count nbval skips the comparison without a word.
        assert cell.execution_count is not None, f"{folder}/{name}: a pinned cell was not run"
        assert cell.outputs, f"{folder}/{name}: a pinned cell has no stored output"
        # The grader's child has no `graphics`: a cell computing with the reference is a demo.
        if "graphics" in cell.source:
            assert "demo" in cell.metadata.get("tags", []), cell.source
    printed = [line for cell in cells for line in _printed(cell)]
    missing = [line for line in EXPECTED[name] if line not in printed]
    assert missing == [], f"{folder}/{name} does not print {missing}"


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_the_learner_copy_keeps_the_solutions_pinned_cells(name):
    solution = _pinned(ROOT / "solutions" / f"{name}.ipynb")
    learner = _pinned(ROOT / "notebooks" / f"{name}.ipynb")
    assert [(c.source, _printed(c)) for c in learner] == [(c.source, _printed(c)) for c in solution]


@pytest.mark.parametrize("folder", ["solutions", "notebooks"])
def test_the_marker_is_always_a_cells_first_line(folder):
    # Elsewhere nbval would still compare, but grader release would clear the output.
    late = [
        f"{path.name}: cell {number}"
        for path in sorted((ROOT / folder).glob("*.ipynb"))
        for number, cell in enumerate(_read(path).cells, start=1)
        if cell.cell_type == "code"
        and "NBVAL_CHECK_OUTPUT" in cell.source
        and cell.source.split("\n", 1)[0].strip() != MARK
    ]
    assert late == []


def test_the_test_run_compares_pinned_outputs_in_both_folders():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    options = config["tool"]["pytest"]["ini_options"]
    assert {"notebooks", "solutions"} <= set(options["testpaths"])
    # Lax mode compares exactly the marked cells; full mode would compare every figure.
    assert "--nbval-lax" in options["addopts"].split()


def _write(path: Path, cells: list[nbformat.NotebookNode]) -> Path:
    node = nbformat.v4.new_notebook(cells=cells)
    node.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3"}
    nbformat.write(node, str(path))
    return path


@pytest.mark.slow
def test_nbval_fails_when_a_pinned_result_changes(tmp_path):
    cells = _pinned(ROOT / "notebooks" / "11_rasterization.ipynb")
    start = nbformat.v4.new_code_cell("import numpy as np", execution_count=1)
    _write(tmp_path / "as_stored.ipynb", [start, *cells])
    changed = nbformat.from_dict(cells[0])
    text = "".join(changed.outputs[0]["text"])
    assert "(2, 1)" in text
    changed.outputs[0]["text"] = text.replace("(2, 1)", "(2, 0)")
    _write(tmp_path / "changed.ipynb", [start, changed])
    (tmp_path / "pytest.ini").write_text("[pytest]\n", encoding="utf-8")
    run = subprocess.run(
        [sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "--nbval-lax"]
        + ["--nbval-current-env", "-q", "as_stored.ipynb", "changed.ipynb"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 1, run.stdout + run.stderr
    assert "Cell outputs differ" in run.stdout
    failed = [line.split(" - ")[0] for line in run.stdout.splitlines() if line.startswith("FAILED")]
    assert failed == ["FAILED changed.ipynb::Cell 1"]
    # Both cells of the notebook as stored pass, and the unchanged cell of the other.
    assert f"1 failed, {1 + len(cells) + 1} passed" in run.stdout
