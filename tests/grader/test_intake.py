"""The hostile intake battery: what a learner controls around their notebook.

File names, folder names, links, special files, metadata and sizes are all
written by learners. Each attack below was reproduced on an earlier grader;
each test grades a made-up class with it and checks that the attacker gains
nothing, no other learner loses anything, and the batch finishes.
"""

import csv
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
import unicodedata
from pathlib import Path

import pytest

from grader import intake
from grader import notebook as nb
from grader.cli import main as cli
from grader.grade import Job, Settings, grade_all, main, plan
from tests.grader.helpers import SUITES, TOY_CORRECT, write

PROJECT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.slow


def _grade(subs: Path, out: Path, **options):
    options.setdefault("progress", False)
    return main([subs], out, suites_dir=str(SUITES), **options)


def _rows(out: Path) -> dict[str, dict[str, str]]:
    with (out / "grades.csv").open(encoding="utf-8") as file:
        return {row["submission"]: row for row in csv.DictReader(file)}


def _class(root: Path, *names: str) -> Path:
    subs = root / "subs"
    for name in names:
        write(subs / name / "90_toy.ipynb", TOY_CORRECT)
    return subs


# -- links and special files --------------------------------------------------


def test_a_link_to_another_learners_notebook_gets_nothing_and_costs_her_nothing(tmp_path):
    subs = _class(tmp_path, "alice")
    (subs / "aaron").mkdir()
    (subs / "aaron" / "aaron_90_toy.ipynb").symlink_to("../alice/90_toy.ipynb")
    results = {r.submission: r for r in _grade(subs, tmp_path / "out")}
    assert results["alice"].total == 6 and results["alice"].error is None
    assert results["aaron"].total == 0
    assert "symbolic link to a file outside its learner's folder" in results["aaron"].error


@pytest.mark.parametrize(
    "target",
    [
        str(PROJECT / "solutions" / "01_transformations_2d.ipynb"),
        "/etc/shadow",
        "/dev/zero",
    ],
    ids=["solutions", "shadow", "dev-zero"],
)
def test_a_link_out_of_the_class_is_never_read(tmp_path, target, monkeypatch):
    subs = _class(tmp_path, "alice")
    (subs / "mallory").mkdir()
    (subs / "mallory" / "stolen.ipynb").symlink_to(target)
    opened = []
    real_open = os.open
    monkeypatch.setattr(
        os, "open", lambda p, *a, **k: opened.append(os.fspath(p)) or real_open(p, *a, **k)
    )
    jobs = plan([subs], str(SUITES))
    assert [j.error for j in jobs if j.submission == "mallory"] == [
        "stolen.ipynb is a symbolic link to a file outside its learner's folder; not graded"
    ]
    assert not any(os.path.realpath(p) == os.path.realpath(target) for p in opened)


def test_a_link_inside_the_learners_own_folder_is_followed(tmp_path):
    subs = tmp_path / "subs"
    write(
        subs / "bob" / "work" / "mine.ipynb",
        TOY_CORRECT,
        metadata={"grader": {"notebook": "90_toy"}},
    )
    (subs / "bob" / "90_toy.ipynb").symlink_to("work/mine.ipynb")
    [job] = [j for j in plan([subs], str(SUITES)) if j.error is None]
    assert (job.submission, job.notebook) == ("bob", "90_toy")
    assert any("is the same file as" in w for w in job.warnings)


def test_a_named_pipe_is_an_error_row_and_the_batch_does_not_hang(tmp_path):
    subs = _class(tmp_path, "alice")
    (subs / "pipe").mkdir()
    os.mkfifo(subs / "pipe" / "90_toy.ipynb")
    started = time.monotonic()
    results = {r.submission: r for r in _grade(subs, tmp_path / "out")}
    assert time.monotonic() - started < 120
    assert results["alice"].total == 6
    assert results["pipe"].error == "90_toy.ipynb is a named pipe, not a notebook file; not graded"


def test_a_file_over_the_size_limit_is_not_read(tmp_path, monkeypatch):
    monkeypatch.setattr(intake, "MAX_NOTEBOOK_BYTES", 1000)
    write(tmp_path / "subs" / "big" / "90_toy.ipynb", "x = 1\n" * 400)
    [job] = plan([tmp_path / "subs"], str(SUITES))
    assert "MiB; notebooks over 0 MiB are not graded" in job.error


def test_reading_refuses_a_file_swapped_for_a_pipe_after_it_was_listed(tmp_path):
    os.mkfifo(tmp_path / "later.ipynb")
    with pytest.raises(ValueError, match="not a regular file"):
        intake.read_bytes(tmp_path / "later.ipynb")


def test_reading_refuses_a_link_swapped_in_after_it_was_listed(tmp_path):
    (tmp_path / "secret").write_text("the instructor's")
    (tmp_path / "later.ipynb").symlink_to(tmp_path / "secret")
    with pytest.raises(OSError, match="Too many levels of symbolic links"):
        intake.read_bytes(tmp_path / "later.ipynb")


def test_one_file_handed_in_by_two_learners_is_an_error_row_naming_both(tmp_path):
    subs = _class(tmp_path, "alice")
    (subs / "eve").mkdir()
    os.link(subs / "alice" / "90_toy.ipynb", subs / "eve" / "90_toy.ipynb")
    jobs = {j.submission: j for j in plan([subs], str(SUITES))}
    for name in ("alice", "eve"):
        assert "the same file is handed in by 2 learners" in jobs[name].error
        assert str(subs / "alice" / "90_toy.ipynb") in jobs[name].error
        assert str(subs / "eve" / "90_toy.ipynb") in jobs[name].error


# -- identity -------------------------------------------------------------------


def test_a_notebook_named_after_another_learner_stays_its_owners(tmp_path):
    subs = _class(tmp_path, "alice")
    meta = {"grader": {"notebook": "90_toy"}}
    write(subs / "mallory" / "alice.ipynb", "def double(x):\n    return 0.0", metadata=meta)
    write(subs / "mallory" / "bob.ipynb", TOY_CORRECT, metadata=meta)
    rows = _rows(tmp_path / "out") if _grade(subs, tmp_path / "out") else {}
    assert set(rows) == {"alice", "mallory"}
    assert rows["alice"]["total"] == "6" and rows["alice"]["error"] == ""
    assert rows["mallory"]["notebook"] == "90_toy"


def test_a_flat_file_named_like_a_learners_folder_takes_nothing_from_her(tmp_path):
    subs = _class(tmp_path, "alice")
    write(subs / "alice.ipynb", "def double(x):\n    return 0.0", metadata={"grader": {}})
    jobs = plan([subs], str(SUITES))
    assert [(j.submission, j.error) for j in jobs if j.path.endswith("90_toy.ipynb")] == [
        ("alice", None)
    ]


NAMES = [
    "张伟",
    "李娜",
    unicodedata.normalize("NFC", "Zoë"),
    unicodedata.normalize("NFD", "Zoë"),
    "Zoé",
    "x" * 252,
    "--timeout=0.001",
    "=HYPERLINK(1)",
    "Alice",
    "alice",
]


def test_every_learner_keeps_a_row_and_a_page_of_their_own(tmp_path):
    subs = _class(tmp_path, *NAMES)
    results = _grade(subs, tmp_path / "out")
    assert sorted(r.submission for r in results) == sorted(NAMES)
    assert all(r.total == 6 and r.error is None for r in results)
    pages = sorted(p for p in (tmp_path / "out").glob("*.html") if p.name != "class.html")
    assert len(pages) == len(NAMES) == len({p.name.casefold() for p in pages})
    owners = {json.loads(p.with_suffix(".json").read_text())["submission"] for p in pages}
    assert owners == set(NAMES)
    assert all(len(p.name.encode()) < 100 for p in pages)


def test_names_that_look_like_formulas_are_inert_in_the_gradebook(tmp_path):
    subs = _class(tmp_path, "=HYPERLINK(1)", "+1", "-x", "@SUM(A1)", "ok")
    _grade(subs, tmp_path / "out")
    with (tmp_path / "out" / "grades.csv").open(encoding="utf-8") as file:
        names = [row[0] for row in list(csv.reader(file))[1:]]
    assert sorted(names) == sorted(["'=HYPERLINK(1)", "'+1", "'-x", "'@SUM(A1)", "ok"])


def test_a_left_over_copy_is_a_warning_not_a_zero(tmp_path):
    subs = tmp_path / "subs"
    write(subs / "carol" / "90_toy.ipynb", TOY_CORRECT)
    write(subs / "carol" / "90_toy-Copy1.ipynb", "def double(x):\n    return 0.0")
    os.utime(subs / "carol" / "90_toy-Copy1.ipynb", (time.time() + 60, time.time() + 60))
    [result] = _grade(subs, tmp_path / "out")
    assert result.total == 6 and result.error is None
    assert any(
        "also handed in" in w and "90_toy-Copy1.ipynb" in w and "named like the course's" in w
        for w in result.warnings
    )


def test_of_two_copies_the_newest_is_graded(tmp_path):
    subs = tmp_path / "subs"
    write(subs / "dan" / "90_toy (1).ipynb", "def double(x):\n    return 0.0")
    write(subs / "dan" / "90_toy-Copy2.ipynb", TOY_CORRECT)
    os.utime(subs / "dan" / "90_toy (1).ipynb", (1, 1))
    [job] = plan([subs], str(SUITES))
    assert job.path.endswith("90_toy-Copy2.ipynb") and "the newest" in job.warnings[0]


def test_a_folder_named_like_an_option_is_graded_after_a_double_dash(tmp_path, monkeypatch):
    monkeypatch.setenv("GRADER_SUITES", str(SUITES))
    write(tmp_path / "--timeout=0.001" / "90_toy.ipynb", TOY_CORRECT)
    monkeypatch.chdir(tmp_path)
    assert cli(["grade", "--out", "out", "--", "--timeout=0.001"]) == 0
    assert _rows(tmp_path / "out")["'--timeout=0.001"]["total"] == "6"


# -- the parent is bounded ----------------------------------------------------------


def test_a_cell_of_thousands_of_magics_costs_the_grader_moments(tmp_path):
    path = write(tmp_path / "90_toy.ipynb", "%a\n" * 18000, TOY_CORRECT)
    started = time.process_time()
    cells, warnings = nb.code_cells(nb.read(path))
    assert time.process_time() - started < 5
    assert [c.number for c in cells] == [2]
    assert "18000 line(s) of IPython syntax" in warnings[0] and "cell skipped" in warnings[0]


def test_metadata_nested_too_deeply_is_an_error_row_not_a_crash(tmp_path):
    subs = _class(tmp_path, "alice")
    (subs / "deep").mkdir()
    (subs / "deep" / "deep.ipynb").write_text('{"metadata": ' + "[" * 100_000 + "]" * 100_000 + "}")
    results = {r.submission: r for r in _grade(subs, tmp_path / "out")}
    assert results["alice"].total == 6
    assert "nested too deeply" in results["deep"].error


def test_a_reply_of_millions_of_empty_lists_is_refused_before_it_is_parsed(tmp_path):
    source = TOY_CORRECT + "\ndef identity(n):\n    return [[]] * 20_000_000\n"
    subs = tmp_path / "subs"
    write(subs / "hog" / "90_toy.ipynb", source)
    [result] = _grade(subs, tmp_path / "out", timeout=20)
    assert result.question("identity").score == 0
    assert result.question("double").score == 1


def test_a_huge_pixel_answer_is_judged_without_a_python_loop():
    import numpy as np

    from grader.compare import Mismatch, assert_same_pixels

    got = np.zeros((3_000_000, 2), dtype=np.int8)
    started = time.process_time()
    with pytest.raises(Mismatch, match="expected 2 pixels, got 3000000"):
        assert_same_pixels(got, [[0, 0], [1, 1]], ordered=False)
    assert time.process_time() - started < 1


def test_a_notebook_that_keeps_the_grader_waiting_stops_at_its_budget(tmp_path):
    source = (
        "import ctypes, time\ntime.sleep(0.9)\n"
        "def double(x):\n    ctypes.string_at(0)\n"
        "def identity(n):\n    ctypes.string_at(0)\n"
        "def checked_sqrt(x):\n    ctypes.string_at(0)\n"
        "def gradient(n):\n    ctypes.string_at(0)\n"
    )
    subs = _class(tmp_path, "alice")
    write(subs / "slow" / "90_toy.ipynb", *([source] * 3))
    started = time.monotonic()
    results = {r.submission: r for r in _grade(subs, tmp_path / "out", timeout=1, budget=6)}
    # The budget is wall-clock: what follows it (failing the remaining cases) is quick.
    assert results["slow"].seconds < 6 + 10
    assert time.monotonic() - started < 120
    assert "the notebook used up its time budget" in " ".join(results["slow"].warnings)
    assert results["slow"].total == 0 and results["alice"].total == 6


def test_a_worker_stuck_in_the_grader_is_killed_and_the_batch_goes_on(tmp_path):
    suites = tmp_path / "suites"
    suites.mkdir()
    (suites / "q92_stuck.py").write_text(
        "import time\nfrom grader.plugin import question\nNOTEBOOK = '92_stuck'\n"
        "@question('stuck', points=1)\ndef test_stuck(submission):\n"
        "    time.sleep(600)\n    submission.stuck()\n"
    )
    write(tmp_path / "subs" / "a" / "92_stuck.ipynb", "def stuck():\n    return 1")
    write(tmp_path / "subs" / "b" / "92_stuck.ipynb", "def stuck():\n    return 1")
    jobs = plan([tmp_path / "subs"], str(suites))
    settings = Settings(budget=2, grace=1, suites_dir=str(suites))
    started = time.monotonic()
    results = grade_all(jobs, settings, jobs_count=1, progress=False)
    # Each job costs its budget, its grace and a fresh worker (seconds on a loaded machine),
    # never the suite's 600 s sleep.
    assert time.monotonic() - started < 150
    assert [r.submission for r in results] == ["a", "b"]
    assert all("took longer than the notebook's budget of 2 s" in r.error for r in results)


def test_an_interrupted_run_leaves_a_valid_gradebook_of_what_it_finished(tmp_path):
    subs = _class(tmp_path, "ann", "ben")
    write(subs / "zed" / "90_toy.ipynb", "import time\ntime.sleep(300)")
    env = {**os.environ, "GRADER_SUITES": str(SUITES)}
    command = [sys.executable, "-m", "grader.cli", "grade", str(subs), "--out", str(tmp_path / "o")]
    command += ["--timeout", "600", "--budget", "600"]
    child = subprocess.Popen(command, env=env, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            if (tmp_path / "o" / "ben.json").exists():
                break
            time.sleep(0.2)
        assert (tmp_path / "o" / "ben.json").exists()
        time.sleep(1)
        child.send_signal(signal.SIGINT)
        assert child.wait(timeout=60) == 130
    finally:
        child.kill()
    rows = _rows(tmp_path / "o")
    assert set(rows) == {"ann", "ben"}
    assert rows["ann"]["total"] == rows["ben"]["total"] == "6"
    assert (tmp_path / "o" / "ann.html").exists() and not (tmp_path / "o" / "zed.html").exists()


# -- no predictable files ---------------------------------------------------------------


def test_the_suites_pytest_config_ships_with_the_grader_and_no_run_leaves_a_folder():
    import grader
    from grader import plugin

    path = Path(plugin.ini_file())
    assert path.parent == Path(grader.__file__).parent
    assert path.read_text() == "[pytest]\n"
    before = set(Path(tempfile.gettempdir()).glob("grader-pytest-*"))
    done = subprocess.run(
        [sys.executable, "-c", "from grader import plugin; print(plugin.ini_file())"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert done.stdout.strip() == str(path)
    assert set(Path(tempfile.gettempdir()).glob("grader-pytest-*")) == before


# -- the instructor's files and arguments ------------------------------------------


@pytest.mark.parametrize(
    "make, args, message",
    [
        (None, ["nowhere"], "nowhere: no such file or folder"),
        ("py", ["work.py"], "work.py: not a notebook (.ipynb) or a folder of notebooks"),
        ("empty", ["empty"], "empty: no notebooks (*.ipynb) in this folder"),
        ("outfile", ["subs", "--out", "taken"], "--out taken: is a file, not a folder"),
        ("inside", ["subs", "--out", "subs/out"], "--out subs/out: lies inside the submissions"),
    ],
)
def test_bad_inputs_stop_before_grading_with_exit_2(
    tmp_path, monkeypatch, capsys, make, args, message
):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("GRADER_SUITES", str(SUITES))
    write(tmp_path / "subs" / "alice" / "90_toy.ipynb", TOY_CORRECT)
    if make == "py":
        (tmp_path / "work.py").write_text("x = 1")
    elif make == "empty":
        (tmp_path / "empty").mkdir()
    elif make == "outfile":
        (tmp_path / "taken").write_text("mine")
    argv = ["grade", *args] if "--out" in args else ["grade", *args, "--out", "o"]
    assert cli(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"grader grade: error: {message}"] or message in err[-1]
    assert not (tmp_path / "o").exists()
    if make == "outfile":
        assert (tmp_path / "taken").read_text() == "mine"


def test_an_earlier_gradebook_is_replaced_only_with_force(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("GRADER_SUITES", str(SUITES))
    subs = _class(tmp_path, "alice")
    out = tmp_path / "out"
    assert cli(["grade", str(subs), "--out", str(out)]) == 0
    (out / "grades.csv").write_text("the instructor's edits")
    assert cli(["grade", str(subs), "--out", str(out)]) == 2
    assert "already holds a gradebook (grades.csv); pass --force" in capsys.readouterr().err
    assert (out / "grades.csv").read_text() == "the instructor's edits"
    assert cli(["grade", str(subs), "--out", str(out), "--force"]) == 0
    assert _rows(out)["alice"]["total"] == "6"


def test_strict_fails_the_run_when_any_row_has_an_error(tmp_path, monkeypatch):
    monkeypatch.setenv("GRADER_SUITES", str(SUITES))
    subs = _class(tmp_path, "alice")
    (subs / "bob").mkdir()
    (subs / "bob" / "90_toy.ipynb").write_text("{broken")
    assert cli(["grade", str(subs), "--out", str(tmp_path / "a")]) == 0
    assert cli(["grade", str(subs), "--out", str(tmp_path / "b"), "--strict"]) == 1
    write(subs / "bob" / "90_toy.ipynb", TOY_CORRECT)
    assert cli(["grade", str(subs), "--out", str(tmp_path / "c"), "--strict"]) == 0


def test_version_is_printed(capsys):
    with pytest.raises(SystemExit) as info:
        cli(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.startswith("grader 0.1.0")


def test_release_with_its_arguments_swapped_overwrites_nothing(tmp_path, capsys):
    import shutil

    solutions = tmp_path / "solutions"
    shutil.copytree(PROJECT / "solutions", solutions)
    shutil.copytree(PROJECT / "notebooks", tmp_path / "notebooks")
    before = {p.name: p.read_bytes() for p in solutions.glob("*.ipynb")}
    assert cli(["release", str(tmp_path / "notebooks"), str(solutions)]) == 1
    assert "it holds solution markers" in capsys.readouterr().err
    assert cli(["release", str(solutions), str(solutions)]) == 1
    assert "are the same folder" in capsys.readouterr().err
    assert {p.name: p.read_bytes() for p in solutions.glob("*.ipynb")} == before


def test_jobs_still_carry_warnings_into_their_rows(tmp_path):
    job = Job(str(tmp_path / "x.ipynb"), "x", None, "x.ipynb: gone", ["note"])
    [result] = grade_all([job], Settings(suites_dir=str(SUITES)), progress=False)
    assert (result.error, result.warnings) == ("x.ipynb: gone", ["note"])


def test_a_huge_image_answer_keeps_the_feedback_page_small(tmp_path):
    source = TOY_CORRECT + "\ndef gradient(n):\n    return np.full((1000, 1000), 0.5)\n"
    write(tmp_path / "subs" / "big" / "90_toy.ipynb", source)
    [result] = _grade(tmp_path / "subs", tmp_path / "out")
    assert result.question("gradient").score == 0
    assert (tmp_path / "out" / "big.html").stat().st_size < 400_000
