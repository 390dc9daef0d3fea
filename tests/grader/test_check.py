"""check() in the notebook: the public cases, in process, through the wire."""

import IPython
import numpy as np
import pytest

import tests.grader.toy_reference as ref
from grader.check import NamespaceSubmission, check
from grader.errors import SubmissionError
from grader.submission import Recorder
from tests.grader.helpers import SUITES

ROOT = SUITES.parents[2]


def test_check_by_name_runs_only_the_public_cases():
    result = check("double", vars(ref), suites_dir=SUITES, display=False)
    assert result.question == "double"
    assert [c.case for c in result.cases] == ["test_double[1.0]", "test_double[-2.5]"]
    assert result.score == result.points == 1


def test_check_with_the_function_itself_uses_its_name():
    def double(x):
        return 3 * x

    result = check(double, suites_dir=SUITES, display=False)
    assert result.passed == 0
    assert result.cases[0].expected == "2.0" and result.cases[0].got == "3.0"


def test_check_finds_the_name_in_the_notebooks_namespace(monkeypatch):
    class Shell:
        user_ns = {"identity": lambda n: np.eye(n)}

    monkeypatch.setattr(IPython, "get_ipython", lambda: Shell())
    assert check("identity", suites_dir=SUITES, display=False).passed == 1


def test_check_by_name_outside_a_notebook_asks_for_a_namespace(monkeypatch):
    monkeypatch.setattr(IPython, "get_ipython", lambda: None)
    with pytest.raises(ValueError, match="namespace=globals"):
        check("double", suites_dir=SUITES, display=False)


def test_check_of_an_unknown_question_says_so():
    with pytest.raises(LookupError, match="no question is called 'quadruple'"):
        check("quadruple", {}, suites_dir=SUITES, display=False)


def test_check_rejects_what_is_neither_name_nor_function():
    with pytest.raises(ValueError, match="name_or_function must be a name or a function"):
        check(3, suites_dir=SUITES, display=False)


def test_the_result_shows_as_an_html_table_and_as_text():
    result = check("double", {"double": lambda x: -2 * x}, suites_dir=SUITES, display=False)
    page = result._repr_html_()
    assert "<table" in page and ">input</th>" in page and "✗ fail" in page
    assert "double(1.0)" in page
    text = str(result)
    assert text.startswith("double: 0 of 1 point, 0 of 2 cases")
    assert "expected: 2.0" in text


def test_an_image_answer_shows_both_pictures_in_the_table():
    result = check(
        "gradient", {"gradient": lambda n: np.zeros((n, n))}, suites_dir=SUITES, display=False
    )
    page = result._repr_html_()
    assert page.count("<img") == 3 and "reference" in page and "yours" in page


def test_display_prints_outside_ipython(monkeypatch, capsys):
    monkeypatch.setattr(IPython, "get_ipython", lambda: None)
    check("double", vars(ref), suites_dir=SUITES)
    assert "double: 1 of 1 point, 2 of 2 cases" in capsys.readouterr().out


def _functions(namespace):
    return Recorder(NamespaceSubmission(namespace)).functions


def test_namespace_submission_passes_values_through_the_wire():
    seen = []
    sub = _functions({"f": lambda x: seen.append(x) or [np.float64(1.0), (2,)]})
    assert sub.f(np.arange(3)) == [1.0, (2,)]
    assert type(seen[0]) is np.ndarray and seen[0] is not None


def test_namespace_submission_rejects_unsupported_answers():
    sub = _functions({"f": lambda: np.eye(2).view(np.matrix)})
    with pytest.raises(SubmissionError, match="returned numpy.matrix") as info:
        sub.f()
    assert info.value.kind == "unsupported"


def test_namespace_submission_reports_raised_errors_by_type():
    sub = _functions({"f": lambda: 1 / 0, "g": 3})
    with pytest.raises(SubmissionError) as info:
        sub.f()
    assert (info.value.kind, info.value.exc_type) == ("raised", "ZeroDivisionError")
    with pytest.raises(SubmissionError, match="g is a int, not a function"):
        sub.g()


def test_private_names_are_not_calls():
    with pytest.raises(AttributeError):
        _functions({})._anything  # noqa: B018
    assert "in-process" in repr(NamespaceSubmission({}))
    assert "in-process" in repr(_functions({}))


def test_module_exports_check_from_the_package():
    import grader

    assert grader.check is check


def test_in_a_notebook_the_table_shows_once_even_as_the_last_line(monkeypatch):
    import IPython.display

    shown = []

    class Shell:
        execution_count = 7
        user_ns = {"double": lambda x: 2.0 * x}

    monkeypatch.setattr(IPython, "get_ipython", lambda: Shell())
    monkeypatch.setattr(IPython.display, "display", lambda obj: shown.append(obj))
    result = check("double", suites_dir=SUITES)
    assert len(shown) == 1
    result._ipython_display_()  # IPython showing the cell's value: skipped
    assert len(shown) == 1
    Shell.execution_count = 8
    result._ipython_display_()  # `result` on a later line: shown
    assert len(shown) == 2
    assert repr(result).startswith("double: 1 of 1 point")


@pytest.mark.slow
def test_check_in_a_real_kernel_shows_one_html_table(tmp_path):
    import nbclient
    import nbformat

    cells = [
        "from grader import check\nimport tests.grader.toy_reference as ref\n"
        f"double = lambda x: 2 * x\nSUITES = {str(SUITES)!r}",
        "check('double', suites_dir=SUITES)",
    ]
    node = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(c) for c in cells])
    client = nbclient.NotebookClient(
        node, kernel_name="python3", timeout=60, resources={"metadata": {"path": str(ROOT)}}
    )
    client.execute()
    outputs = node.cells[1].outputs
    assert [o.output_type for o in outputs] == ["display_data"]
    assert "double: 1 of 1 point" in outputs[0].data["text/html"]


def test_a_matching_picture_is_shown_too():
    result = check("gradient", vars(ref), suites_dir=SUITES, display=False)
    assert result.passed == 1 and set(result.cases[0].images) == {"got"}
    assert result._repr_html_().count("<img") == 1


@pytest.mark.slow
def test_grader_check_shows_public_cases_only_without_the_secret(tmp_path, capsys, monkeypatch):
    from grader.check import main
    from tests.grader.helpers import TOY_CORRECT, write

    monkeypatch.delenv("GRADER_SECRET", raising=False)
    monkeypatch.delenv("GRADER_SECRET_FILE", raising=False)
    path = write(tmp_path / "90_toy.ipynb", TOY_CORRECT.replace("2.0 * x", "3.0 * x"))
    assert main(str(path), timeout=5, suites_dir=str(SUITES)) == 0
    out = capsys.readouterr().out
    assert "test_double[1.0] double(1.0)" in out and "test_double[-2.5]" in out
    assert "test_double[3.0]" not in out and "1000000.0" not in out
    assert "double: 0 of 1 point, 0 of 2 cases" in out
    assert "(5 hidden cases not shown: they are graded with the instructor's secret)" in out


@pytest.mark.slow
def test_grader_check_with_the_secret_file_shows_every_case(tmp_path, capsys, monkeypatch):
    import os

    from grader.check import main
    from tests.grader.helpers import TOY_CORRECT, write

    monkeypatch.delenv("GRADER_SECRET", raising=False)
    monkeypatch.delenv("GRADER_SECRET_FILE", raising=False)
    secret = tmp_path / "secret"
    secret.write_text("the instructor's\n")
    path = write(tmp_path / "90_toy.ipynb", TOY_CORRECT)
    try:
        assert main(str(path), timeout=5, suites_dir=str(SUITES), secret_file=secret) == 0
    finally:
        os.environ.pop("GRADER_SECRET_FILE", None)
    out = capsys.readouterr().out
    assert "test_double[1000000.0]" in out and "hidden cases not shown" not in out
    assert "90_toy: 6 / 6 points" in out
    with pytest.raises(ValueError, match="secret file must be a readable text file"):
        main(str(path), suites_dir=str(SUITES), secret_file=tmp_path / "absent")
