"""grader release: solution regions become stubs, deterministically."""

from pathlib import Path

import nbformat
import pytest

from grader.release import ReleaseError, main, release_text, strip_solutions

PROJECT = Path(__file__).resolve().parents[2]

SOLVED = '''def rotation_2d(theta):
    """The 2×2 rotation by theta."""
    ### BEGIN SOLUTION
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])
    ### END SOLUTION


def helper():
    return 1
'''


def test_a_region_becomes_a_stub_at_its_indentation_keeping_def_and_docstring():
    assert (
        strip_solutions(SOLVED)
        == '''def rotation_2d(theta):
    """The 2×2 rotation by theta."""
    raise NotImplementedError("rotation_2d: not implemented yet")


def helper():
    return 1
'''
    )


def test_a_region_outside_any_function_gets_a_plain_message():
    assert strip_solutions("x = 1\n### BEGIN SOLUTION\ny = 2\n### END SOLUTION\n") == (
        'x = 1\nraise NotImplementedError("not implemented yet")\n'
    )


def test_nested_methods_use_the_innermost_function():
    source = (
        "class A:\n    def f(self):\n        ### BEGIN SOLUTION\n"
        "        return 1\n        ### END SOLUTION\n"
    )
    assert 'raise NotImplementedError("f: not implemented yet")' in strip_solutions(source)


def test_a_file_without_a_trailing_newline_keeps_it_that_way():
    assert strip_solutions("def f():\n    ### BEGIN SOLUTION\n    pass\n    ### END SOLUTION") == (
        'def f():\n    raise NotImplementedError("f: not implemented yet")'
    )


@pytest.mark.parametrize(
    "source, match",
    [
        (
            "### BEGIN SOLUTION\n### BEGIN SOLUTION\n### END SOLUTION\n",
            "cell 3, line 2: ### BEGIN SOLUTION inside the region opened on line 1",
        ),
        (
            "x = 1\n### END SOLUTION\n",
            "cell 3, line 2: ### END SOLUTION without ### BEGIN SOLUTION",
        ),
        (
            "def f():\n    ### BEGIN SOLUTION\n    return 1\n",
            "cell 3, line 2: ### BEGIN SOLUTION is never closed by ### END SOLUTION",
        ),
    ],
)
def test_markers_that_do_not_pair_up_are_errors_naming_the_place(source, match):
    with pytest.raises(ReleaseError, match=match):
        strip_solutions(source, "01_x.ipynb: cell 3")


def _solution(path: Path) -> Path:
    node = nbformat.v4.new_notebook()
    node.metadata["widgets"] = {"state": {"junk": 1}}
    node.metadata["grader"] = {"notebook": "01_x"}
    node.cells = [
        nbformat.v4.new_markdown_cell("# Title\n### BEGIN SOLUTION in prose stays"),
        nbformat.v4.new_code_cell(
            SOLVED,
            execution_count=3,
            outputs=[nbformat.v4.new_output("stream", name="stdout", text="hi")],
        ),
    ]
    node.cells[1].metadata.update({"tags": ["graded"], "scrolled": True, "execution": {"x": 1}})
    path.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(node, str(path))
    return path


def test_release_clears_outputs_and_metadata_and_keeps_markdown(tmp_path):
    _solution(tmp_path / "solutions" / "01_x.ipynb")
    main(tmp_path / "solutions", tmp_path / "notebooks")
    node = nbformat.read(str(tmp_path / "notebooks" / "01_x.ipynb"), as_version=4)
    markdown, code = node.cells
    assert markdown.source.endswith("### BEGIN SOLUTION in prose stays")
    assert code.outputs == [] and code.execution_count is None
    assert dict(code.metadata) == {"tags": ["graded"]}
    assert "c, s = " not in code.source and "NotImplementedError" in code.source
    assert set(node.metadata) == {"kernelspec", "language_info", "grader", "grader_release"}
    nbformat.validate(node)


def test_a_pinned_worked_example_keeps_its_output_for_nbval(tmp_path):
    printed = [nbformat.v4.new_output("stream", name="stdout", text="(0.0, 0.5)\n")]
    node = nbformat.v4.new_notebook()
    node.cells = [
        nbformat.v4.new_code_cell(source, execution_count=4, outputs=printed)
        for source in (
            "# NBVAL_CHECK_OUTPUT\nprint(pixel_to_ndc(500, 250, 1000, 1000))",
            "x = 1\n# NBVAL_CHECK_OUTPUT\nprint(x)",  # not the first line: not pinned
        )
    ]
    (tmp_path / "solutions").mkdir()
    nbformat.write(node, str(tmp_path / "solutions" / "03_x.ipynb"))
    main(tmp_path / "solutions", tmp_path / "notebooks")
    pinned, other = nbformat.read(str(tmp_path / "notebooks" / "03_x.ipynb"), as_version=4).cells
    assert pinned.execution_count == 4 and pinned.outputs == printed
    assert other.execution_count is None and other.outputs == []


def test_release_is_byte_identical_when_run_again(tmp_path):
    _solution(tmp_path / "solutions" / "01_x.ipynb")
    assert main(tmp_path / "solutions", tmp_path / "notebooks") == [
        tmp_path / "notebooks" / "01_x.ipynb"
    ]
    first = (tmp_path / "notebooks" / "01_x.ipynb").read_bytes()
    assert main(tmp_path / "solutions", tmp_path / "notebooks") == []
    (tmp_path / "notebooks" / "01_x.ipynb").unlink()
    main(tmp_path / "solutions", tmp_path / "notebooks")
    assert (tmp_path / "notebooks" / "01_x.ipynb").read_bytes() == first


def test_a_broken_notebook_stops_the_release_before_anything_is_written(tmp_path):
    _solution(tmp_path / "solutions" / "01_a.ipynb")
    bad = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("### END SOLUTION")])
    nbformat.write(bad, str(tmp_path / "solutions" / "02_b.ipynb"))
    with pytest.raises(ReleaseError, match=r"02_b.ipynb: cell 1, line 1: ### END SOLUTION without"):
        main(tmp_path / "solutions", tmp_path / "notebooks")
    assert not (tmp_path / "notebooks").exists()


def test_solutions_dir_must_exist(tmp_path):
    with pytest.raises(ReleaseError, match="solutions_dir must be a directory"):
        main(tmp_path / "nothing", tmp_path / "notebooks")


def test_the_committed_notebooks_are_what_release_makes(tmp_path):
    solutions, notebooks = PROJECT / "solutions", PROJECT / "notebooks"
    main(solutions, tmp_path)
    released = {p.relative_to(tmp_path): p for p in tmp_path.rglob("*.ipynb")}
    committed = {
        p.relative_to(notebooks): p
        for p in notebooks.rglob("*.ipynb")
        if ".ipynb_checkpoints" not in p.parts
    }
    assert sorted(committed) == sorted(released), "run `grader release solutions notebooks`"
    for name, path in released.items():
        assert committed[name].read_bytes() == path.read_bytes(), (
            f"notebooks/{name} differs from its release; run `grader release solutions notebooks`"
        )


@pytest.mark.parametrize(
    "path", sorted((PROJECT / "solutions").glob("*.ipynb")), ids=lambda p: p.stem
)
def test_no_solution_marker_survives_in_a_released_code_cell(path):
    node = nbformat.reads(release_text(path), as_version=4)
    code = "".join(c.source for c in node.cells if c.cell_type == "code")
    assert "### BEGIN SOLUTION" not in code and "### END SOLUTION" not in code


def _release_twice(tmp_path: Path) -> tuple[Path, Path]:
    """Release once, then change the solution so that a second release has work to do."""
    solution = _solution(tmp_path / "solutions" / "01_x.ipynb")
    main(tmp_path / "solutions", tmp_path / "notebooks")
    node = nbformat.read(str(solution), as_version=4)
    node.cells[0].source = "# A new title"
    nbformat.write(node, str(solution))
    return solution, tmp_path / "notebooks" / "01_x.ipynb"


def test_a_release_left_as_it_was_is_replaced_by_the_next(tmp_path):
    _, target = _release_twice(tmp_path)
    assert main(tmp_path / "solutions", tmp_path / "notebooks") == [target]
    assert "# A new title" in target.read_text()


def test_a_learner_notebook_edited_after_its_release_is_not_overwritten(tmp_path):
    _, target = _release_twice(tmp_path)
    node = nbformat.read(str(target), as_version=4)
    node.cells[0].source = "# The instructor's hand-made fix"
    nbformat.write(node, str(target))
    with pytest.raises(ReleaseError, match=r"01_x.ipynb: it was changed after it was released"):
        main(tmp_path / "solutions", tmp_path / "notebooks")
    assert "hand-made fix" in target.read_text()
    assert main(tmp_path / "solutions", tmp_path / "notebooks", force=True) == [target]
    assert "# A new title" in target.read_text()


@pytest.mark.parametrize("swap", [True, False], ids=["swapped", "same"])
def test_releasing_into_the_solutions_is_refused_and_nothing_changes(tmp_path, swap):
    solution = _solution(tmp_path / "solutions" / "01_x.ipynb")
    main(tmp_path / "solutions", tmp_path / "notebooks")
    before = solution.read_bytes()
    source = tmp_path / ("notebooks" if swap else "solutions")
    target = tmp_path / "solutions"
    if swap:
        with pytest.raises(ReleaseError, match=r"01_x.ipynb: it holds solution markers"):
            main(source, target)
    else:
        with pytest.raises(ReleaseError, match="are the same folder or one is inside the other"):
            main(source, target, force=True)
    assert solution.read_bytes() == before


def test_a_target_folder_inside_the_solutions_is_refused(tmp_path):
    _solution(tmp_path / "solutions" / "01_x.ipynb")
    with pytest.raises(ReleaseError, match="one is inside the other"):
        main(tmp_path / "solutions", tmp_path / "solutions" / "released")


def test_a_notebook_never_released_is_not_overwritten_without_force(tmp_path):
    _solution(tmp_path / "solutions" / "01_x.ipynb")
    (tmp_path / "notebooks").mkdir()
    (tmp_path / "notebooks" / "01_x.ipynb").write_text("my own notes")
    with pytest.raises(ReleaseError, match="01_x.ipynb: it is not a notebook that grader release"):
        main(tmp_path / "solutions", tmp_path / "notebooks")
    assert (tmp_path / "notebooks" / "01_x.ipynb").read_text() == "my own notes"
