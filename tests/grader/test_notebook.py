"""Reading notebooks: which suite, which cells, what IPython syntax becomes."""

import nbformat
import pytest

from grader import notebook as nb
from tests.grader.helpers import notebook, write

KNOWN = ("01_transformations_2d", "90_toy")


def test_code_cells_in_order_skipping_markdown_empty_and_tagged_cells():
    node = notebook(
        "a = 1",
        "# md a heading",
        "",
        ("from graphics import transforms", ["demo"]),
        ("check('double')", ["check"]),
        ("b = 2", ["other"]),
    )
    cells, warnings = nb.code_cells(node)
    assert [(c.number, c.source) for c in cells] == [(1, "a = 1"), (6, "b = 2")]
    assert warnings == []


def test_line_magics_become_harmless_calls_with_a_warning():
    cells, warnings = nb.code_cells(notebook("%matplotlib inline\nx = !ls\ndef f():\n    return 1"))
    assert cells[0].source.startswith("get_ipython().run_line_magic('matplotlib', 'inline')")
    assert "def f():" in cells[0].source
    assert warnings == [
        "cell 1: IPython syntax `%matplotlib inline` is not run by the grader",
        "cell 1: IPython syntax `x = !ls` is not run by the grader",
    ]


def test_python_cell_magics_keep_their_body_and_others_skip_the_cell():
    cells, warnings = nb.code_cells(notebook("%%time\ny = 3", "%%bash\nrm -rf /"))
    assert [c.source for c in cells] == ["y = 3"]
    assert warnings == [
        "cell 1: cell magic %%time ignored; its code was run",
        "cell 2: cell magic %%bash is not Python; cell skipped",
    ]


def test_a_syntax_error_is_left_for_the_child_to_report():
    cells, _ = nb.code_cells(notebook("def f(:\n    pass"))
    assert cells[0].source.startswith("def f(:")


@pytest.mark.parametrize(
    "name, expected",
    [
        ("90_toy.ipynb", ("90_toy", True)),
        ("90_toy-Copy1.ipynb", ("90_toy", True)),
        ("90_toy (2).ipynb", ("90_toy", True)),
        ("alice_90_toy.ipynb", ("90_toy", False)),
        ("alice.ipynb", (None, False)),
    ],
)
def test_the_file_name_names_the_notebook(tmp_path, name, expected):
    assert nb.identify(tmp_path / name, notebook(), KNOWN) == expected


def test_metadata_names_the_notebook_when_the_file_name_does_not():
    node = notebook(metadata={"grader": {"notebook": "90_toy"}})
    assert nb.identify("alice.ipynb", node, KNOWN) == ("90_toy", False)


def test_the_file_name_wins_over_metadata():
    node = notebook(metadata={"grader": {"notebook": "90_toy"}})
    assert nb.identify("01_transformations_2d.ipynb", node, KNOWN) == (
        "01_transformations_2d",
        True,
    )


@pytest.mark.parametrize(
    "content, match",
    [
        ("not json at all", "is not a Jupyter notebook"),
        ('{"a": 1}', "is not a Jupyter notebook"),
        ("", "is not a Jupyter notebook"),
        (b"\xff\xfe\x00garbage", "cannot be read|is not a Jupyter notebook"),
        ("[1, 2]", "is not a Jupyter notebook"),
    ],
)
def test_a_file_that_is_not_a_notebook_is_a_clear_error(tmp_path, content, match):
    path = tmp_path / "90_toy.ipynb"
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    with pytest.raises(nb.NotebookError, match=match):
        nb.load(path, KNOWN)


def test_a_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(nb.NotebookError, match="cannot be read"):
        nb.read(tmp_path / "nothing.ipynb")


def test_load_reads_identifies_and_extracts(tmp_path):
    path = write(tmp_path / "90_toy.ipynb", "x = 1", "%time y = 2")
    loaded = nb.load(path, KNOWN)
    assert loaded.notebook == "90_toy" and loaded.from_file_name
    assert len(loaded.cells) == 2 and len(loaded.warnings) == 1


def test_an_old_format_notebook_is_read(tmp_path):
    old = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("z = 3")])
    old.nbformat_minor = 0
    for cell in old.cells:
        cell.pop("id", None)
    path = tmp_path / "90_toy.ipynb"
    path.write_text(nbformat.writes(old))
    assert [c.source for c in nb.load(path, KNOWN).cells] == ["z = 3"]


def test_a_version_3_notebook_is_converted(tmp_path):
    from nbformat import v3

    old = v3.new_notebook(worksheets=[v3.new_worksheet(cells=[v3.new_code_cell(input="w = 4")])])
    path = tmp_path / "90_toy.ipynb"
    path.write_text(v3.writes_json(old))
    assert [c.source for c in nb.load(path, KNOWN).cells] == ["w = 4"]


def test_a_notebook_with_odd_cells_keeps_what_it_can(tmp_path):
    path = tmp_path / "90_toy.ipynb"
    path.write_text(
        '{"nbformat": 4, "nbformat_minor": 5, "metadata": [], "cells": '
        '[1, {"cell_type": "code"}, {"cell_type": "code", "metadata": 3, "source": "b"},'
        ' {"cell_type": "code", "source": ["a = ", "1"], "metadata": {"tags": "demo"}}]}'
    )
    loaded = nb.load(path, KNOWN)
    assert [(c.number, c.source) for c in loaded.cells] == [(3, "b"), (4, "a = 1")]
    assert nb.identify(path, nb.read(path), KNOWN) == ("90_toy", True)
