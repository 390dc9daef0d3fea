"""grader gradescope: the zip, and run_autograder run for real with a moved root."""

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from grader.gradescope import main
from grader.report.gradescope import results as gradescope_results
from grader.results import CaseResult, QuestionResult, SubmissionResult
from tests.grader.helpers import SUITES, TOY_CORRECT, write

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def autograder(tmp_path_factory):
    root = tmp_path_factory.mktemp("autograder")
    zip_path = main(root / "autograder.zip", timeout=2)
    source = root / "source"
    with zipfile.ZipFile(zip_path) as archive:
        archive.extractall(source)
        modes = {i.filename: i.external_attr >> 16 for i in archive.infolist()}
    return root, zip_path, modes


def test_the_zip_holds_setup_run_autograder_and_the_course(autograder):
    root, zip_path, modes = autograder
    names = sorted(modes)
    assert len(names) == 3 and {"setup.sh", "run_autograder"} <= set(names)
    assert any(name.endswith(".tar.gz") for name in names)
    assert modes["setup.sh"] & 0o111 and modes["run_autograder"] & 0o111
    setup = (root / "source" / "setup.sh").read_text()
    assert "apt-get install -y -qq bubblewrap" in setup and "pip install" in setup
    for script in ("setup.sh", "run_autograder"):
        assert subprocess.run(["bash", "-n", str(root / "source" / script)]).returncode == 0


def test_the_zip_is_byte_identical_when_made_again(autograder, tmp_path):
    _, zip_path, _ = autograder
    again = main(tmp_path / "again.zip", timeout=2)
    with zipfile.ZipFile(zip_path) as a, zipfile.ZipFile(again) as b:
        assert [i.filename for i in a.infolist()] == [i.filename for i in b.infolist()]
        assert a.read("run_autograder") == b.read("run_autograder")


def _run(root, env_extra):
    env = {
        **os.environ,
        "GRADER_AUTOGRADER_ROOT": str(root),
        "GRADER_PYTHON": sys.executable,
        "PYTHONPATH": str(Path(__file__).resolve().parents[2]),
        **env_extra,
    }
    done = subprocess.run(
        ["bash", str(root / "source" / "run_autograder")],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    return json.loads((root / "results" / "results.json").read_text())


def test_run_autograder_writes_results_json_in_gradescopes_schema(autograder):
    root, _, _ = autograder
    write(
        root / "submission" / "90_toy.ipynb",
        TOY_CORRECT.replace("return 2.0 * x", "return -2.0 * x"),
    )
    data = _run(root, {"GRADER_SUITES": str(SUITES)})
    assert data["score"] == 5.0
    assert {"score", "output", "tests", "execution_time"} <= set(data)
    tests = data["tests"]
    assert len(tests) == 10
    for test in tests:
        assert set(test) == {"name", "score", "max_score", "status", "output", "visibility"}
        assert test["status"] in ("passed", "failed")
        assert test["visibility"] in ("visible", "after_published")
    first = tests[0]
    assert first["name"] == "double: test_double[1.0]"
    assert (first["status"], first["score"], first["max_score"]) == ("failed", 0, 0.25)
    assert first["visibility"] == "visible" and "expected: 2.0" in first["output"]
    assert tests[2]["visibility"] == "after_published"
    assert sum(t["max_score"] for t in tests) == pytest.approx(6)


def test_run_autograder_with_no_notebook_reports_it(autograder, tmp_path):
    root, _, _ = autograder
    empty = tmp_path / "root"
    (empty / "submission").mkdir(parents=True)
    (empty / "source").symlink_to(root / "source")
    data = _run(empty, {"GRADER_SUITES": str(SUITES)})
    assert data["score"] == 0 and data["tests"] == []
    assert "no notebook" in data["output"]


def test_several_notebooks_prefix_their_test_names():
    case = CaseResult("f", "c", True, 1.0, 1.0, public=True)
    results = [
        SubmissionResult("s", "01_a", questions=[QuestionResult("f", 1.0, [case])]),
        SubmissionResult("s", "02_b", error="broken", warnings=["cell 1 raised"]),
    ]
    data = gradescope_results(results)
    assert data["tests"][0]["name"] == "01_a: f: c"
    assert "error: broken" in data["output"] and "warning: cell 1 raised" in data["output"]
