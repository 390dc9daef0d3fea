"""Who copied, worked out as the rows come in: by a background process, or by the caller."""

import json
import os
import random
import signal
from pathlib import Path

import pytest

from grader import grade, similarity
from grader.results import SubmissionResult

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "submissions"
NOTEBOOK = "01_transformations_2d"


def _class():
    """The example class as rows the similarity reads: each learner's notebook 01, graded."""
    paths = sorted(EXAMPLES.glob(f"*/{NOTEBOOK}.ipynb"))
    assert len(paths) == 10
    return [SubmissionResult(p.parent.name, NOTEBOOK, str(p)) for p in paths]


def _flagged(found):
    return [(p["a"], p["b"]) for p in found["pairs"]], [c["submission"] for c in found["reference"]]


def test_the_background_process_finds_what_find_finds_whatever_the_order_of_the_rows():
    rows = _class()
    expected = similarity.find(rows)
    assert _flagged(expected) == ([("hal", "ida")], ["ivy"])
    background = similarity.InBackground()
    order = list(enumerate(rows))
    random.Random(7).shuffle(order)
    for index, row in order:
        background.add(index, row.submission, row.notebook, row.path)
    assert background.flagged() == expected


def test_a_later_row_of_the_same_learner_and_notebook_wins_as_in_the_gradebook():
    rows = _class()
    ada = next(r for r in rows if r.submission == "ada")
    # hal hands in ada's notebook again after their copy of ida's: the pair is gone.
    again = [*rows, SubmissionResult("hal", NOTEBOOK, ada.path)]
    collector = similarity.Collector()
    for index in reversed(range(len(again))):
        collector.add(index, again[index].submission, again[index].notebook, again[index].path)
    assert collector.flagged() == similarity.find(again)
    assert _flagged(collector.flagged())[0] == []


def test_a_background_process_that_dies_leaves_the_work_to_the_caller(tmp_path):
    rows = _class()
    background = similarity.InBackground()
    background.add(0, rows[0].submission, rows[0].notebook, rows[0].path)
    os.kill(background.pid, signal.SIGKILL)
    assert background.flagged() is None

    jobs = [grade.Job(r.path, r.submission, r.notebook) for r in rows]
    reports = grade.Reports(tmp_path, jobs, background=True)
    try:
        os.kill(reports.similar.pid, signal.SIGKILL)
        for index, row in enumerate(rows):
            reports.add(index, row)
        reports.write_class(jobs)
    finally:
        reports.close()
    found = json.loads((tmp_path / "class.json").read_text())["similar"]
    assert _flagged(found) == ([("hal", "ida")], ["ivy"])


def test_a_row_with_an_error_or_no_suite_is_not_read():
    rows = _class()
    collector = similarity.Collector()
    collector.add(0, "zed", "99_no_such_notebook", rows[0].path)
    collector.add(1, "yan", None, rows[0].path)
    collector.add(2, "xi", NOTEBOOK, None)
    assert collector.flagged()["pairs"] == [] and collector.flagged()["reference"] == []


@pytest.mark.parametrize("closed_by", ["close", "flagged"])
def test_the_background_process_is_gone_once_done(closed_by):
    background = similarity.InBackground()
    pid = background.pid
    getattr(background, closed_by)()
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)


def test_the_background_process_runs_at_idle_priority_until_it_is_waited_for():
    import time

    background = similarity.InBackground()
    try:
        deadline = time.monotonic() + 30
        while os.sched_getscheduler(background.pid) != os.SCHED_IDLE:
            assert time.monotonic() < deadline, "the process never went to idle priority"
            time.sleep(0.01)
        background.hurry()
        assert os.sched_getscheduler(background.pid) == os.SCHED_OTHER
    finally:
        background.close()
