"""grader grade: naming, the batch, the files it writes."""

import csv
import html
import json

import pytest

from grader import grade
from grader.grade import find_notebooks, grade_one, main, plan, safe_name
from tests.grader.helpers import SUITES, TOY_CORRECT, write


def _plan(*paths):
    return [(j.submission, j.notebook, j.error) for j in plan(paths, str(SUITES))]


def test_a_course_named_notebook_is_named_after_its_folder(tmp_path):
    write(tmp_path / "subs" / "alice" / "90_toy.ipynb")
    write(tmp_path / "subs" / "alice" / "91_extra-Copy1.ipynb")
    write(tmp_path / "subs" / "bob" / "90_toy.ipynb")
    assert _plan(tmp_path / "subs") == [
        ("alice", "90_toy", None),
        ("alice", "91_extra", None),
        ("bob", "90_toy", None),
    ]


def test_any_other_file_is_named_after_itself_with_its_notebook_from_metadata(tmp_path):
    write(tmp_path / "carol.ipynb", metadata={"grader": {"notebook": "90_toy"}})
    write(tmp_path / "dave_91_extra.ipynb")
    assert _plan(tmp_path) == [("carol", "90_toy", None), ("dave_91_extra", "91_extra", None)]


def test_a_notebook_plan_had_to_open_is_graded_from_that_one_reading(tmp_path):
    path = write(tmp_path / "carol.ipynb", TOY_CORRECT, metadata={"grader": {"notebook": "90_toy"}})
    named = write(tmp_path / "subs" / "dave" / "90_toy.ipynb", TOY_CORRECT)
    [job] = plan([path], str(SUITES))
    [by_name] = plan([named.parent.parent], str(SUITES))
    assert job.suite.notebook == by_name.suite.notebook == "90_toy"
    assert [c.number for c in job.read.cells] == [1]
    assert by_name.read is None  # named like the course's notebook: the worker reads it
    path.unlink()  # a second reading would now fail
    result = grade.grade_job(job, grade.Settings(suites_dir=str(SUITES)))
    assert result.error is None
    assert result.total == result.max > 0


def test_a_sandbox_that_cannot_start_still_names_the_mode_that_was_tried(tmp_path):
    from grader.sandbox import Limits, method

    path = write(tmp_path / "90_toy.ipynb", TOY_CORRECT)
    mode = method()
    settings = grade.Settings(  # 8 MiB of address space: no Python starts in it
        limits=Limits(memory=8 << 20), sandbox=mode, suites_dir=str(SUITES)
    )
    result = grade.grade_job(grade.Job(str(path), "alice", "90_toy"), settings)
    assert result.error.startswith("the sandbox could not start")
    assert (result.sandbox, result.total) == (mode, 0.0)
    unreadable = grade.Job(str(path), "alice", "90_toy", error="x.ipynb: gone")
    assert grade.grade_job(unreadable, settings).sandbox == "none"  # no child was tried


def test_a_notebook_of_no_known_suite_is_an_error_row(tmp_path):
    write(tmp_path / "essay.ipynb")
    [(name, notebook, error)] = _plan(tmp_path)
    assert (name, notebook) == ("essay", None)
    assert "cannot tell which notebook this is" in error


def test_two_learners_of_the_same_name_are_an_error_each(tmp_path):
    write(tmp_path / "a" / "alice" / "90_toy.ipynb")
    write(tmp_path / "b" / "alice" / "90_toy.ipynb")
    rows = _plan(tmp_path / "a", tmp_path / "b")
    assert [r[:2] for r in rows] == [("alice", "90_toy"), ("alice", "90_toy")]
    assert all("2 different submissions are all named alice" in r[2] for r in rows)


def test_the_learner_is_the_top_level_folder(tmp_path):
    write(tmp_path / "alice" / "deep" / "er" / "90_toy.ipynb")
    assert _plan(tmp_path) == [("alice", "90_toy", None)]


def test_the_same_file_named_twice_is_graded_once(tmp_path):
    path = write(tmp_path / "alice" / "90_toy.ipynb")
    assert len(_plan(tmp_path, path, tmp_path / "alice")) == 1


def test_checkpoints_and_hidden_folders_are_skipped(tmp_path):
    write(tmp_path / "alice" / "90_toy.ipynb")
    write(tmp_path / "alice" / ".ipynb_checkpoints" / "90_toy-checkpoint.ipynb")
    write(tmp_path / ".hidden" / "90_toy.ipynb")
    assert find_notebooks([tmp_path]) == [tmp_path / "alice" / "90_toy.ipynb"]


@pytest.mark.parametrize(
    "raw, safe",
    [("alice", "alice"), ("Ann Lee", "Ann_Lee-"), ("..", "_..-"), ("a/b", "a_b-"), ("", "_-")],
)
def test_names_are_made_safe_for_files(raw, safe):
    assert safe_name(raw).startswith(safe)
    assert safe_name(raw) == safe if safe == raw else len(safe_name(raw)) == len(safe) + 8


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    root = tmp_path_factory.mktemp("grade")
    write(root / "subs" / "alice" / "90_toy.ipynb", TOY_CORRECT)
    write(root / "subs" / "alice" / "91_extra.ipynb", "def triple(x):\n    return 3 * x")
    write(
        root / "subs" / "bob" / "90_toy.ipynb",
        TOY_CORRECT.replace("np.linspace(0.0, 1.0, n)", "np.linspace(1.0, 0.0, n)"),
    )
    (root / "subs" / "zed").mkdir()
    (root / "subs" / "zed" / "90_toy.ipynb").write_text("{broken")
    results = main([root / "subs"], root / "out", suites_dir=str(SUITES), progress=False)
    return root / "out", results


def test_grades_csv_has_one_row_per_learner_and_notebook(graded):
    out, _ = graded
    rows = list(csv.reader((out / "grades.csv").open()))
    assert rows[0] == [
        "submission",
        "total",
        "max",
        "double",
        "identity",
        "checked_sqrt",
        "gradient",
        "triple",
        "notebook",
        "error",
        "sandbox",
    ]
    assert rows[1][:-1] == ["alice", "6", "6", "1", "2", "2", "1", "", "90_toy", ""]
    assert rows[2][:-1] == ["alice", "1", "1", "", "", "", "", "1", "91_extra", ""]
    assert rows[3][:-1] == ["bob", "5", "6", "1", "2", "2", "0", "", "90_toy", ""]
    assert all(row[-1] for row in rows[1:4])
    assert rows[4][:3] == ["zed", "0", "6"] and "not a Jupyter notebook" in rows[4][-2]


def test_each_learner_gets_one_json_with_every_case(graded):
    out, _ = graded
    data = json.loads((out / "alice.json").read_text())
    assert (data["submission"], data["total"], data["max"]) == ("alice", 7.0, 7.0)
    assert [n["notebook"] for n in data["notebooks"]] == ["90_toy", "91_extra"]
    case = data["notebooks"][0]["questions"][0]["cases"][0]
    assert {"question", "case", "passed", "points", "message"} <= set(case)


def test_the_html_page_shows_expected_and_got_and_pictures(graded):
    out, _ = graded
    page = (out / "bob.html").read_text()
    assert page.startswith("<!DOCTYPE html>")
    assert "gradient: 0 of 1 point" in page
    assert page.count("data:image/png;base64,") == 3
    assert "yours" in page and "reference" in page and "difference" in page


def test_the_results_are_sorted_and_say_which_sandbox(graded):
    _, results = graded
    assert [(r.submission, r.notebook) for r in results] == [
        ("alice", "90_toy"),
        ("alice", "91_extra"),
        ("bob", "90_toy"),
        ("zed", "90_toy"),
    ]
    assert results[0].sandbox in ("bubblewrap", "fallback")


def test_grade_one_grades_a_single_file(tmp_path):
    path = write(tmp_path / "90_toy.ipynb", TOY_CORRECT)
    result = grade_one(path, suites_dir=str(SUITES))
    assert result.total == result.max == 6 and result.submission == "90_toy"


def test_grade_one_of_an_unknown_notebook_is_an_error(tmp_path):
    path = write(tmp_path / "x.ipynb")
    assert grade_one(path, suites_dir=str(SUITES)).error == "x.ipynb: no question suite for it"


def test_a_failure_of_the_grader_itself_is_an_error_row(monkeypatch, tmp_path):
    def broken(*args, **kwargs):
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(grade.nb, "load", broken)
    job = grade.Job(str(tmp_path / "90_toy.ipynb"), "alice", "90_toy")
    result = grade.grade_job(job, grade.Settings(suites_dir=str(SUITES)))
    assert result.error == "grader error: RuntimeError: disk on fire"


def test_main_checks_its_arguments(tmp_path):
    with pytest.raises(ValueError, match="jobs must be >= 1; got 0"):
        main([tmp_path], tmp_path / "out", jobs=0)
    with pytest.raises(ValueError, match="timeout must be > 0; got -1"):
        main([tmp_path], tmp_path / "out", timeout=-1)


def test_a_folder_with_no_notebooks_is_refused_before_anything_is_written(tmp_path):
    (tmp_path / "subs").mkdir()
    with pytest.raises(grade.InputError, match="subs: no notebooks"):
        main([tmp_path / "subs"], tmp_path / "out", suites_dir=str(SUITES), progress=False)
    assert not (tmp_path / "out").exists()


def test_what_a_failing_function_printed_is_in_the_feedback(tmp_path):
    source = TOY_CORRECT + "\ndef double(x):\n    print('debug', x)\n    return x\n"
    path = write(tmp_path / "90_toy.ipynb", source)
    case = grade_one(path, suites_dir=str(SUITES)).question("double").cases[0]
    assert case.output == "debug 1.0\n"


def test_hidden_cases_can_be_withheld_from_the_feedback_but_not_the_json(tmp_path):
    subs = tmp_path / "subs" / "alice"
    subs.mkdir(parents=True)
    write(subs / "90_toy.ipynb", TOY_CORRECT.replace("2.0 * x", "-2.0 * x"))
    shown = main([tmp_path / "subs"], tmp_path / "shown", suites_dir=str(SUITES), progress=False)
    main(
        [tmp_path / "subs"],
        tmp_path / "summary",
        suites_dir=str(SUITES),
        progress=False,
        hidden="summary",
    )
    hidden_failure = next(c for c in shown[0].cases if not c.public and not c.passed)
    full = (tmp_path / "shown" / "alice.html").read_text()
    summary = (tmp_path / "summary" / "alice.html").read_text()
    assert hidden_failure.input in html.unescape(full)
    assert hidden_failure.input not in html.unescape(summary)
    assert "withheld (hidden case)" in summary
    assert (tmp_path / "summary" / "alice.json").read_text() == (
        tmp_path / "shown" / "alice.json"
    ).read_text()


def test_an_unknown_way_to_show_hidden_cases_is_refused(tmp_path):
    with pytest.raises(ValueError, match=r"hidden must be one of show, summary; got 'none'"):
        main([tmp_path], tmp_path / "out", hidden="none", progress=False)


FATAL_SUITE = '''
"""A suite whose case brings down the grading process that runs it, for one answer."""
import os
import signal

from grader.plugin import question

NOTEBOOK = "92_fatal"


@question("verdict", points=1)
def test_verdict(submission):
    if submission.verdict() == "bring the worker down":
        os.kill(os.getpid(), signal.SIGKILL)  # what a bug in the judge, or the OOM killer, does
    assert submission.verdict() == "fine"
'''


def test_a_worker_that_dies_costs_its_notebook_and_a_fresh_worker_grades_the_rest(tmp_path):
    import time

    suites = tmp_path / "suites"
    suites.mkdir()
    (suites / "q92_fatal.py").write_text(FATAL_SUITE)
    for name, verdict in (("ann", "fine"), ("bo", "bring the worker down"), ("cy", "fine")):
        source = f"def verdict():\n    return {verdict!r}"
        write(tmp_path / "subs" / name / "92_fatal.ipynb", source)
    start = time.monotonic()
    results = main(
        [tmp_path / "subs"], tmp_path / "out", suites_dir=str(suites), jobs=1, progress=False
    )
    took = time.monotonic() - start
    by_name = {r.submission: r for r in results}
    assert by_name["bo"].error.startswith("grader error: the grader's worker died")
    assert (by_name["ann"].total, by_name["cy"].total) == (1.0, 1.0)
    # The replacement worker grades at once (it used to wait 120 s for a second "ready").
    assert took < 60


WHERE_SUITE = '''
"""A suite that shows, in its failure's message, which CPUs the learner's process may use."""
from grader.plugin import question

NOTEBOOK = "93_where"


@question("where", points=1)
def test_where(submission):
    raise AssertionError(f"cpus {submission.where()}")
'''


def test_each_worker_and_its_learners_processes_keep_to_a_cpu_of_their_own(tmp_path):
    import os

    allowed = sorted(os.sched_getaffinity(0))
    suites = tmp_path / "suites"
    suites.mkdir()
    (suites / "q93_where.py").write_text(WHERE_SUITE)
    for i in range(6):
        write(
            tmp_path / "subs" / f"l{i}" / "93_where.ipynb",
            "import os\ndef where():\n    return sorted(os.sched_getaffinity(0))",
        )
    jobs = min(len(allowed), 2)
    results = main(
        [tmp_path / "subs"], tmp_path / "out", suites_dir=str(suites), jobs=jobs, progress=False
    )
    seen = {r.question("where").cases[0].message.split("cpus ")[1] for r in results}
    # Every learner's process ran on one CPU, and with two workers, not all on the same one.
    assert all(len(json.loads(got)) == 1 for got in seen)
    assert {json.loads(got)[0] for got in seen} <= set(allowed)
    if jobs == 2:
        assert len(seen) == 2


PROBED_HERE = """
import json, sys
from grader import forkserver, isolation
from grader.grade import main
if __name__ == "__main__":
    [row] = main([sys.argv[1]], sys.argv[2], jobs=2, suites_dir=sys.argv[3], progress=False)
    print(json.dumps([len(forkserver.running()), isolation.HOST.probed(row.sandbox), row.walls]))
"""


def test_the_workers_probe_the_sandbox_and_the_grading_process_starts_no_template(tmp_path):
    import subprocess
    import sys
    from pathlib import Path

    script = tmp_path / "probed_here.py"
    script.write_text(PROBED_HERE)
    notebook = write(tmp_path / "subs" / "ann" / "90_toy.ipynb", TOY_CORRECT)
    project = Path(__file__).resolve().parents[2]
    done = subprocess.run(
        [sys.executable, str(script), str(notebook.parent.parent), str(tmp_path / "out"), SUITES],
        capture_output=True,
        text=True,
        cwd=project,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    templates, probed, walls = json.loads(done.stdout.splitlines()[-1])
    # The mode was probed by a worker, whose template then forked the learner's child: this
    # process took the walls it found and started no template (nor child) of its own.
    assert templates == 0
    assert probed and set(probed) <= set(walls)


def test_a_worker_that_cannot_start_stops_the_batch_at_the_probe():
    workers = grade.Workers(1)
    try:
        workers.slots[0].process.kill()
        workers.probe("auto")
        with pytest.raises(grade.WorkerError, match="a grading worker could not start"):
            workers.mode("auto")
    finally:
        workers.stop()


def test_a_sandbox_that_cannot_run_stops_the_batch_before_anything_is_graded(tmp_path, monkeypatch):
    from grader.isolation import SandboxError

    write(tmp_path / "subs" / "ann" / "90_toy.ipynb", TOY_CORRECT)
    monkeypatch.setenv("PATH", str(tmp_path / "no-bwrap-here"))  # the workers inherit it
    with pytest.raises(SandboxError, match=r"bubblewrap \(bwrap\) is not installed"):
        main(
            [tmp_path / "subs"],
            tmp_path / "out",
            suites_dir=str(SUITES),
            sandbox="bubblewrap",
            jobs=2,
            progress=False,
        )
    assert not (tmp_path / "out" / "grades.csv").exists()


def test_a_worker_that_dies_before_its_probe_leaves_the_probe_to_the_grading_process():
    from grader import isolation

    workers = grade.Workers(1)
    try:
        worker = workers.slots[0].wait_ready()
        worker.process.kill()
        worker.process.join(10)
        workers.probe("auto")
        assert workers.mode("auto") == isolation.method("auto")
    finally:
        workers.stop()
