"""The grader command line: help for every verb, each verb a thin call."""

import csv
import subprocess
import sys

import pytest

from grader.cli import main
from tests.grader.helpers import SUITES, TOY_CORRECT, write


@pytest.mark.parametrize("verb", ["grade", "check", "release", "gradescope"])
def test_every_verb_documents_itself(verb, capsys):
    with pytest.raises(SystemExit) as info:
        main([verb, "--help"])
    assert info.value.code == 0
    assert f"usage: grader {verb}" in capsys.readouterr().out


def test_no_verb_prints_help(capsys):
    assert main([]) == 0
    out = capsys.readouterr().out
    assert all(verb in out for verb in ("grade", "check", "release", "gradescope"))


def test_the_console_script_runs():
    done = subprocess.run([sys.executable, "-m", "grader.cli"], capture_output=True, text=True)
    assert done.returncode == 0


@pytest.mark.parametrize(
    "args, message",
    [
        (["grade", "x", "--out", "o", "--jobs", "0"], "--jobs must be >= 1; got 0"),
        (["grade", "x", "--out", "o", "--timeout", "0"], "--timeout must be a number > 0; got 0.0"),
    ],
)
def test_bad_options_are_usage_errors(args, message, capsys):
    with pytest.raises(SystemExit) as info:
        main(args)
    assert info.value.code == 2 and message in capsys.readouterr().err


def test_grade_writes_the_gradebook(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("GRADER_SUITES", str(SUITES))
    write(tmp_path / "subs" / "alice" / "90_toy.ipynb", TOY_CORRECT)
    assert main(["grade", str(tmp_path / "subs"), "--out", str(tmp_path / "out")]) == 0
    rows = list(csv.DictReader((tmp_path / "out" / "grades.csv").open()))
    assert [(r["submission"], r["total"]) for r in rows] == [("alice", "6")]
    assert "graded 1 notebook(s)" in capsys.readouterr().err


def test_check_prints_a_summary_for_the_learner(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("GRADER_SUITES", str(SUITES))
    path = write(tmp_path / "90_toy.ipynb", TOY_CORRECT.replace("2.0 * x", "x"), "1 / 0")
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("90_toy: 5 / 6 points")
    assert "warning: cell 2, line 1 raised ZeroDivisionError: division by zero" in out
    assert "✗ test_double[1.0] double(1.0)" in out and "expected: 2.0" in out


def test_check_of_a_broken_file_fails(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("GRADER_SUITES", str(SUITES))
    (tmp_path / "90_toy.ipynb").write_text("nope")
    assert main(["check", str(tmp_path / "90_toy.ipynb")]) == 1
    assert "error: 90_toy.ipynb is not a Jupyter notebook" in capsys.readouterr().out


def test_release_reports_what_it_wrote_and_errors(tmp_path, capsys):
    import nbformat

    (tmp_path / "sol").mkdir()
    nbformat.write(
        nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("x = 1")]),
        str(tmp_path / "sol" / "01_a.ipynb"),
    )
    assert main(["release", str(tmp_path / "sol"), str(tmp_path / "nb")]) == 0
    assert main(["release", str(tmp_path / "sol"), str(tmp_path / "nb")]) == 0
    out = capsys.readouterr().out
    assert "wrote" in out and "is up to date" in out
    nbformat.write(
        nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("### END SOLUTION")]),
        str(tmp_path / "sol" / "02_b.ipynb"),
    )
    assert main(["release", str(tmp_path / "sol"), str(tmp_path / "nb")]) == 1
    assert "END SOLUTION without" in capsys.readouterr().err
