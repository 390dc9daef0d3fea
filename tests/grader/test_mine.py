"""A notebook built from the learner's own earlier notebooks (``USES``), in the kernel and graded.

A made-up ``92_built`` uses ``90_toy`` and ``91_extra``: its one question,
``sextuple``, is the learner's ``double(triple(x))``. Both ways of running it
(:func:`grader.mine.run_my_notebooks` in a kernel, the grader's child) run each
used notebook in a namespace of its own and bring its graded functions in.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from grader import grade
from grader.mine import run_my_notebooks
from tests.grader.helpers import SUITES, TOY_CORRECT, write

BUILT = '''
"""A made-up notebook built from 90_toy and 91_extra."""

import pytest

from grader.plugin import public, question

NOTEBOOK = "92_built"
USES = ("90_toy", "91_extra")


@question("sextuple", points=2)
@pytest.mark.parametrize("x", [public(1.0), 2.5])
def test_sextuple(submission, x):
    assert submission.sextuple(x) == 6.0 * x, "values differ"
'''

# Each notebook has its own helper _k: run in one namespace, 91's would replace 90's.
TOY = TOY_CORRECT.replace("return 2.0 * x", "return _k * x") + "\n_k = 2.0\n"
EXTRA = "_k = 3.0\n\ndef triple(x):\n    return _k * x\n"
LOADER = (
    "from grader.mine import run_my_notebooks\nrun_my_notebooks(globals(), '92_built')",
    ["mine"],
)
SEXTUPLE = "def sextuple(x):\n    return double(triple(x))\n"


@pytest.fixture
def suites(tmp_path, monkeypatch):
    directory = tmp_path / "suites"
    directory.mkdir()
    for name in ("q90_toy.py", "q91_extra.py"):
        shutil.copy(SUITES / name, directory / name)
    (directory / "q92_built.py").write_text(BUILT, encoding="utf-8")
    monkeypatch.setenv("GRADER_SUITES", str(directory))
    return directory


def _learner(folder: Path, *, extra: str | None = EXTRA, built: str = SEXTUPLE) -> Path:
    write(folder / "90_toy.ipynb", TOY, ("raise RuntimeError('a demo')", ["demo"]))
    if extra is not None:
        write(folder / "91_extra.ipynb", extra)
    return write(folder / "92_built.ipynb", LOADER, built)


def test_the_kernel_runs_each_notebook_in_its_own_namespace(suites, tmp_path, capsys):
    _learner(tmp_path / "alice")
    namespace: dict = {}
    mine = run_my_notebooks(namespace, "92_built", folder=tmp_path / "alice")
    assert namespace["double"](1.0) == 2.0 and namespace["triple"](1.0) == 3.0
    assert "_k" not in namespace  # helpers stay in their notebook
    assert mine.brought == {
        "double": "90_toy",
        "identity": "90_toy",
        "checked_sqrt": "90_toy",
        "gradient": "90_toy",
        "triple": "91_extra",
    }
    assert mine.failed == [] and mine.absent == []  # the demo cell was left out
    printed = capsys.readouterr().out
    assert "90_toy: 1 cell(s) run, 4 function(s) brought in" in printed
    assert "91_extra: 1 cell(s) run, 1 function(s) brought in" in printed


def test_the_kernel_says_what_is_absent_what_failed_and_what_is_missing(suites, tmp_path):
    folder = tmp_path / "bob"
    write(folder / "90_toy.ipynb", "import numpy as np\n1 / 0\n", "def double(x):\n    return x\n")
    namespace: dict = {}
    mine = run_my_notebooks(namespace, "92_built", folder=folder, quiet=True)
    assert mine.absent == ["91_extra"]
    assert mine.failed == [("90_toy", 1, "ZeroDivisionError: division by zero")]
    assert mine.missing == {"90_toy": ["identity", "checked_sqrt", "gradient"]}
    assert f"91_extra: no 91_extra.ipynb in {folder}" in mine.summary()
    assert "cell 1 raised ZeroDivisionError" in mine.summary()


def test_the_kernel_refuses_a_notebook_that_uses_none(suites):
    with pytest.raises(
        ValueError,
        match=r"of must name a notebook built from other notebooks "
        r"\(92_built\); got '90_toy'",
    ):
        run_my_notebooks({}, "90_toy")
    with pytest.raises(ValueError, match="namespace must be a dict such as globals"):
        run_my_notebooks(None, "92_built")


def _job(jobs, submission, notebook):
    [job] = [j for j in jobs if (j.submission, j.notebook) == (submission, notebook)]
    return job


def test_plan_finds_the_learners_own_notebooks_and_the_child_runs_them(suites, tmp_path):
    _learner(tmp_path / "class" / "alice")
    _learner(tmp_path / "class" / "bob", extra=None)
    jobs = grade.plan([tmp_path / "class"], str(suites))
    alice = _job(jobs, "alice", "92_built")
    assert [name for name, _ in alice.uses] == ["90_toy", "91_extra"]
    assert alice.uses[1][1].endswith("alice/91_extra.ipynb")
    result = grade.grade_job(alice, grade.Settings(suites_dir=str(suites)))
    assert (result.total, result.max, result.error) == (2.0, 2.0, None)
    assert result.warnings == []

    bob = grade.grade_job(_job(jobs, "bob", "92_built"), grade.Settings(suites_dir=str(suites)))
    assert bob.total == 0.0
    assert bob.warnings[0] == (
        "92_built is built from your notebooks 90_toy, 91_extra; not handed in: 91_extra "
        "(their functions are missing here)"
    )
    [question] = bob.questions
    assert "NameError" in question.cases[0].message and "triple" in question.cases[0].message


def test_a_function_written_again_in_the_later_notebook_wins(suites, tmp_path):
    path = _learner(tmp_path / "cy", built=SEXTUPLE + "\ndef triple(x):\n    return 0.0\n")
    result = grade.grade_one(path, suites_dir=str(suites))
    assert [name for name, _ in grade.sibling_uses(path, grade.find_suites()["92_built"])] == [
        "90_toy",
        "91_extra",
    ]
    assert result.total == 0.0 and "values differ" in result.questions[0].cases[0].message


def test_grade_one_finds_the_notebooks_beside_it_and_the_loader_is_harmless(suites, tmp_path):
    folder = tmp_path / "dee"
    _learner(folder)
    # The loader cell lost its tag: in the child, run_my_notebooks is a stand-in.
    write(folder / "92_built.ipynb", LOADER[0], SEXTUPLE)
    result = grade.grade_one(folder / "92_built.ipynb", suites_dir=str(suites))
    assert (result.total, result.warnings) == (2.0, [])


def test_what_goes_wrong_in_a_used_notebook_is_named_by_that_notebook(suites, tmp_path):
    folder = tmp_path / "eve"
    _learner(folder)
    write(
        folder / "91_extra.ipynb", "import os\nos.abort()\n", "def triple(x):\n    return 3.0 * x\n"
    )
    write(folder / "90_toy.ipynb", "undefined_name\n", TOY)
    result = grade.grade_one(folder / "92_built.ipynb", suites_dir=str(suites))
    assert result.total == 2.0
    assert "90_toy, cell 1, line 1 raised NameError: name 'undefined_name' is not defined" in (
        result.warnings
    )
    assert any(
        w.startswith("91_extra, cell 1 ended the notebook's process") for w in result.warnings
    )


def test_gradescope_grades_the_notebook_with_the_others_uploaded_beside_it(suites, tmp_path):
    import json

    from grader.gradescope import run_autograder

    root = tmp_path / "autograder"
    _learner(root / "submission" / "my uploads")
    (root / "results").mkdir()
    assert run_autograder(root, notebook="92_built") == 0
    data = json.loads((root / "results" / "results.json").read_text())
    assert data["score"] == 2.0
    assert "not handed in" not in data["output"]
