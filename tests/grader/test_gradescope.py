"""grader gradescope: the zip built from an installed course, and run_autograder run for real.

The course is installed the way an instructor installs it: a wheel built from
this checkout by pip, into a fresh venv that has no setuptools (as on Python
3.12+). Its dependencies come from this environment (a folder of links to
its packages, setuptools left out), so no registry is needed. The zip it
builds is unpacked into a temporary folder standing for ``/autograder``,
the wheel inside the zip is installed into a second fresh venv (as
``setup.sh`` does), and ``run_autograder`` grades uploads there.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

from grader.gradescope import build_wheel, choose, main
from grader.report.gradescope import results as gradescope_results
from grader.results import CaseResult, QuestionResult, SubmissionResult
from tests.grader.helpers import write

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOK = "01_transformations_2d"
SOLUTION = ROOT / "solutions" / f"{NOTEBOOK}.ipynb"
STUB = ROOT / "notebooks" / f"{NOTEBOOK}.ipynb"
# Left out of the fresh venvs: what would let a build fall back on setuptools, and the
# checkout's own editable install of the course.
_LEFT_OUT = ("setuptools", "_distutils_hack", "pkg_resources", "graphics", "grader", "__editable__")


def _deps_folder(where: Path) -> Path:
    """Links to this environment's packages, without setuptools and the course."""
    site = Path(sysconfig.get_paths()["purelib"])
    folder = where / "deps"
    folder.mkdir()
    for entry in site.iterdir():
        if entry.suffix == ".pth" or entry.name.startswith(_LEFT_OUT):
            continue
        if entry.name.startswith("graphics_course"):
            continue
        (folder / entry.name).symlink_to(entry)
    return folder


def _fresh_venv(where: Path, deps: Path, wheel: Path) -> Path:
    """A venv with no pip and no setuptools, the wheel installed by this pip."""
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(where)], check=True)
    python = where / "bin" / "python"
    purelib = subprocess.run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.strip()
    (Path(purelib) / "deps.pth").write_text(f"{deps}\n")
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "--python",
            str(python),
            "install",
            "--quiet",
            "--no-deps",
            "--no-index",
            str(wheel),
        ],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    return python


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """A fresh venv with the course installed from a wheel pip built from this checkout."""
    where = tmp_path_factory.mktemp("installed")
    source = where / "src"
    source.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(ROOT / name, source / name)
    for package in ("graphics", "grader"):
        shutil.copytree(
            ROOT / package, source / package, ignore=shutil.ignore_patterns("__pycache__")
        )
    built = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "-w", str(where), source],
        capture_output=True,
        text=True,
    )
    assert built.returncode == 0, built.stderr[-3000:]
    (wheel,) = where.glob("graphics_course-*.whl")
    deps = _deps_folder(where)
    python = _fresh_venv(where / "venv", deps, wheel)
    return where, python, deps


@pytest.fixture(scope="module")
def autograder(installed):
    """The zip built by the installed course's own `grader gradescope`, set up as /autograder."""
    where, python, deps = installed
    secret = where / "secret.txt"
    secret.write_text("the instructor's secret\n")
    zip_path = where / "autograder.zip"
    done = subprocess.run(
        [
            str(python.parent / "grader"),
            "gradescope",
            "--out",
            str(zip_path),
            "--timeout",
            "2",
            "--notebook",
            NOTEBOOK,
            "--secret-file",
            str(secret),
        ],
        capture_output=True,
        text=True,
        cwd=where,
    )
    assert done.returncode == 0, done.stderr
    root = where / "autograder"
    with zipfile.ZipFile(zip_path) as archive:
        archive.extractall(root / "source")
        modes = {i.filename: i.external_attr >> 16 for i in archive.infolist()}
    (wheel,) = (root / "source").glob("graphics_course-*.whl")
    grading_python = _fresh_venv(where / "grading-venv", deps, wheel)
    return root, zip_path, modes, grading_python, secret


def test_from_a_wheel_install_without_setuptools_the_zip_is_built(installed, autograder):
    _, python, _ = installed
    no_setuptools = subprocess.run([str(python), "-c", "import setuptools"], capture_output=True)
    assert no_setuptools.returncode != 0
    origin = subprocess.run(
        [str(python), "-c", "import grader; print(grader.__file__)"],
        capture_output=True,
        text=True,
        cwd="/",
    ).stdout
    assert "site-packages" in origin and str(ROOT) not in origin
    _, _, modes, _, _ = autograder
    names = sorted(modes)
    assert names[:1] == ["graphics_course-0.1.0-py3-none-any.whl"]
    assert set(names) == {names[0], "run_autograder", "secret", "setup.sh"}
    assert modes["setup.sh"] & 0o111 and modes["run_autograder"] & 0o111
    assert modes["secret"] & 0o077 == 0


def test_setup_installs_the_wheel_and_probes_the_sandbox(autograder):
    root = autograder[0]
    setup = (root / "source" / "setup.sh").read_text()
    assert "apt-get install -y -qq bubblewrap" in setup
    assert "pip install --quiet ./graphics_course-0.1.0-py3-none-any.whl" in setup
    assert "python -m grader.gradescope --probe" in setup and "chmod -R go-rwx" in setup
    for script in ("setup.sh", "run_autograder"):
        assert subprocess.run(["bash", "-n", str(root / "source" / script)]).returncode == 0
    probed = subprocess.run(
        [str(autograder[3]), "-m", "grader.gradescope", "--probe"], capture_output=True, text=True
    )
    assert probed.returncode == 0
    assert probed.stdout.startswith("grader: ") and "learner code" in probed.stdout


def test_the_zip_is_byte_identical_when_made_again_with_the_same_secret(tmp_path):
    secret = tmp_path / "secret"
    secret.write_text("same")
    one = main(tmp_path / "one.zip", timeout=2, notebook=NOTEBOOK, secret_file=secret)
    two = main(tmp_path / "two.zip", timeout=2, notebook=NOTEBOOK, secret_file=secret)
    assert one.read_bytes() == two.read_bytes()
    with zipfile.ZipFile(one) as archive:
        assert archive.read("secret") == b"same\n"
        assert b"--notebook 01_transformations_2d" in archive.read("run_autograder")


def test_without_a_secret_file_each_build_draws_its_own(tmp_path):
    one = main(tmp_path / "one.zip")
    two = main(tmp_path / "two.zip")
    with zipfile.ZipFile(one) as a, zipfile.ZipFile(two) as b:
        assert len(a.read("secret").strip()) == 64 and a.read("secret") != b.read("secret")


def test_bad_arguments_are_refused(tmp_path):
    with pytest.raises(ValueError, match="notebook must be one of 01_transformations_2d, .*; got"):
        main(tmp_path / "x.zip", notebook="01_transformations")
    with pytest.raises(ValueError, match="timeout must be > 0; got 0"):
        main(tmp_path / "x.zip", timeout=0)
    with pytest.raises(ValueError, match="secret file must be a readable text file"):
        main(tmp_path / "x.zip", secret_file=tmp_path / "absent")


def test_the_wheel_lists_every_file_it_holds():
    import hashlib
    import io

    name, data = build_wheel()
    with zipfile.ZipFile(io.BytesIO(data)) as wheel:
        names = set(wheel.namelist())
        record = wheel.read("graphics_course-0.1.0.dist-info/RECORD").decode().splitlines()
        assert {line.split(",")[0] for line in record} == names
        assert "grader/questions/q01_transformations_2d.py" in names
        assert "graphics/transforms.py" in names and not any("__pycache__" in n for n in names)
        line = next(r for r in record if r.startswith("graphics/transforms.py,"))
        digest = hashlib.sha256(wheel.read("graphics/transforms.py")).digest()
        import base64

        assert base64.urlsafe_b64encode(digest).rstrip(b"=").decode() in line
        assert b"Requires-Dist: numpy" in wheel.read("graphics_course-0.1.0.dist-info/METADATA")


# -- run_autograder, end to end --------------------------------------------------


def _grade(autograder, tmp_path, uploads: dict[str, Path | str | bytes]):
    """Run run_autograder on these uploads in a root of their own; results.json and stdout."""
    root, _, _, python, _ = autograder
    here = tmp_path / "autograder"
    (here / "submission").mkdir(parents=True)
    (here / "source").symlink_to(root / "source")
    for name, content in uploads.items():
        target = here / "submission" / name
        if isinstance(content, Path):
            shutil.copy2(content, target)
        elif isinstance(content, bytes):
            target.write_bytes(content)
        else:
            write(target, content)
    env = {
        key: value
        for key, value in os.environ.items()
        if not key.startswith(("GRADER_", "PYTHONPATH"))
    }
    env.update(GRADER_AUTOGRADER_ROOT=str(here), GRADER_PYTHON=str(python))
    done = subprocess.run(
        ["bash", str(here / "source" / "run_autograder")],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        cwd="/",
    )
    assert done.returncode == 0, done.stderr
    return json.loads((here / "results" / "results.json").read_text()), done.stdout


def _check_schema(data):
    assert {"score", "output", "tests", "execution_time", "visibility"} <= set(data)
    assert data["stdout_visibility"] == "hidden"
    for test in data["tests"]:
        assert set(test) == {"name", "score", "max_score", "status", "output", "visibility"}
        assert test["status"] in ("passed", "failed")
        assert test["visibility"] in ("visible", "after_published")
        assert isinstance(test["max_score"], int)
    assert data["score"] == pytest.approx(sum(t["score"] for t in data["tests"]))


def test_a_solution_scores_full_marks_one_test_per_question(autograder, tmp_path):
    data, stdout = _grade(autograder, tmp_path, {f"{NOTEBOOK}.ipynb": SOLUTION})
    _check_schema(data)
    names = [t["name"] for t in data["tests"]]
    assert names[:3] == ["rotation_2d", "scaling_2d", "shear_2d"] and len(names) == 9
    assert sum(t["max_score"] for t in data["tests"]) == 17 and data["score"] == 17
    assert all(t["visibility"] == "after_published" for t in data["tests"])
    rotation = data["tests"][0]
    assert "✓ test_rotation_2d[zero]: rotation_2d(0.0)" in rotation["output"]
    assert "hidden cases: 5 of 5 passed" in rotation["output"]
    assert "random" not in rotation["output"] and "obtuse" not in rotation["output"]
    assert "sandbox: " in data["output"].splitlines()[0]
    assert "hidden cases are drawn from the instructor's secret" in data["output"]
    # The instructor's stdout has every case, hidden ones included.
    assert "test_rotation_2d[obtuse]" in stdout and "test_rotation_2d[random]" in stdout


def test_the_stub_scores_zero_out_of_the_same_total(autograder, tmp_path):
    data, _ = _grade(autograder, tmp_path, {f"{NOTEBOOK}.ipynb": STUB})
    _check_schema(data)
    assert data["score"] == 0 and sum(t["max_score"] for t in data["tests"]) == 17
    assert "0 of 12 public cases passed" in data["output"]
    assert "NotImplementedError" in data["output"]


def test_a_renamed_upload_is_graded_as_the_assignments_notebook(autograder, tmp_path):
    data, _ = _grade(autograder, tmp_path, {"my work (final).ipynb": SOLUTION})
    assert data["score"] == 17


def test_a_second_notebook_is_not_added_to_the_score(autograder, tmp_path):
    second = ROOT / "solutions" / "02_transformations_3d.ipynb"
    data, _ = _grade(
        autograder,
        tmp_path,
        {f"{NOTEBOOK}.ipynb": SOLUTION, "02_transformations_3d.ipynb": second},
    )
    assert data["score"] == 17 and len(data["tests"]) == 9
    assert (
        "ignored 02_transformations_3d.ipynb: this assignment grades 01_transformations_2d "
        "only and it is 02_transformations_3d" in data["output"]
    )


def test_no_upload_scores_zero_out_of_the_same_total(autograder, tmp_path):
    data, _ = _grade(autograder, tmp_path, {})
    assert data["score"] == 0 and sum(t["max_score"] for t in data["tests"]) == 17
    assert "no notebook was uploaded (01_transformations_2d.ipynb is graded)" in data["output"]


def test_hostile_uploads_lose_their_points_and_the_run_goes_on(autograder, tmp_path):
    solution = json.loads(SOLUTION.read_text())
    hostile = json.loads(json.dumps(solution))
    loop = {"cell_type": "code", "metadata": {}, "outputs": [], "execution_count": None}
    hostile["cells"] += [
        {**loop, "source": "while True:\n    pass\n"},
        {**loop, "source": "import ctypes\nctypes.string_at(0)\n"},
    ]
    data, _ = _grade(autograder, tmp_path, {f"{NOTEBOOK}.ipynb": json.dumps(hostile).encode()})
    _check_schema(data)
    # Both cells come after every definition: the functions still earn their points.
    assert data["score"] == 17
    assert "did not finish within 2 s" in data["output"]
    assert "ended the notebook's process" in data["output"]


def test_a_notebook_that_is_not_json_is_an_error_scored_zero(autograder, tmp_path):
    data, _ = _grade(autograder, tmp_path, {f"{NOTEBOOK}.ipynb": b"{ not json"})
    assert data["score"] == 0 and sum(t["max_score"] for t in data["tests"]) == 17
    assert "error: " in data["output"] and "not a Jupyter notebook" in data["output"]


# -- choosing and reporting, without a run ---------------------------------------


def test_two_copies_of_the_pinned_notebook_grade_the_exactly_named_one(tmp_path):
    known = [NOTEBOOK, "02_transformations_3d"]
    exact = write(tmp_path / f"{NOTEBOOK}.ipynb", "x = 1")
    copy = write(tmp_path / f"{NOTEBOOK}-Copy1.ipynb", "x = 2")
    pairs, notes = choose([copy, exact], known, NOTEBOOK)
    assert pairs == [(exact, NOTEBOOK)]
    assert notes == [f"ignored {copy.name}: {exact.name} is graded as {NOTEBOOK} (upload one copy)"]


def test_public_failures_show_at_once_and_hidden_ones_only_as_a_count():
    cases = [
        CaseResult("f", "open", False, 0.0, 0.5, "wrong", True, "f(1)", "2", "3", output="hi"),
        CaseResult("f", "hush", False, 0.0, 0.5, "wrong", False, "f(0.123)", "9.5", "8.5"),
    ]
    result = SubmissionResult("s", NOTEBOOK, questions=[QuestionResult("f", 1.0, cases)])
    result.sandbox = "fallback"
    data = gradescope_results([result], hidden_mode="development")
    assert data["output"].splitlines()[0] == "sandbox: fallback"
    assert "development seed" in data["output"] and "f(1)" in data["output"]
    (test,) = data["tests"]
    assert test["max_score"] == 1 and test["score"] == 0 and test["visibility"] == "after_published"
    assert "hidden cases: 0 of 1 passed" in test["output"]
    text = json.dumps(data)
    assert "0.123" not in text and "hush" not in text and "9.5" not in text
    with pytest.raises(ValueError, match="hidden_mode must be one of secret, development; got"):
        gradescope_results([result], hidden_mode="open")


def test_a_question_with_public_cases_only_is_visible_at_once():
    case = CaseResult("g", "c", True, 2.0, 2.0, public=True)
    data = gradescope_results(
        [SubmissionResult("s", "n", questions=[QuestionResult("g", 2.0, [case])])]
    )
    assert data["tests"][0]["visibility"] == "visible" and data["score"] == 2
