"""The class report: its numbers agree with grades.csv on a made-up class."""

import csv
import json
import re

import pytest

from grader.grade import main
from grader.report import klass
from tests.grader.helpers import SUITES, TOY_CORRECT, write

pytestmark = pytest.mark.slow

QUESTIONS = {"double": 1, "identity": 2, "checked_sqrt": 2, "gradient": 1}


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    root = tmp_path_factory.mktemp("class")
    subs = root / "subs"
    write(subs / "ann" / "90_toy.ipynb", TOY_CORRECT)
    write(subs / "bea" / "90_toy.ipynb", TOY_CORRECT)
    # Half of double's cases wrong: 2x only for small x.
    write(
        subs / "cal" / "90_toy.ipynb",
        TOY_CORRECT,
        "def double(x):\n    return 2.0 * x if abs(x) < 2 else x",
    )
    write(subs / "dov" / "90_toy.ipynb", TOY_CORRECT, "def double(x):\n    return x")
    write(
        subs / "eve" / "90_toy.ipynb",
        TOY_CORRECT,
        "def identity(n):\n    while True:\n        pass",
    )
    (subs / "fin").mkdir()
    (subs / "fin" / "90_toy.ipynb").write_text("{not json")
    out = root / "out"
    main([subs], out, suites_dir=str(SUITES), timeout=1, progress=False)
    with (out / "grades.csv").open() as file:
        rows = list(csv.DictReader(file))
    return out, rows, json.loads((out / "class.json").read_text())


def test_the_totals_distribution_matches_the_gradebook(graded):
    _, rows, data = graded
    [notebook] = data["notebooks"]
    totals = sorted(float(r["total"]) for r in rows)
    assert notebook["rows"] == len(rows) == 6
    assert notebook["max"] == 6
    assert notebook["mean"] == pytest.approx(sum(totals) / len(totals))
    assert notebook["median"] == pytest.approx((totals[2] + totals[3]) / 2)
    histogram = notebook["histogram"]
    assert sum(histogram["counts"]) == 6 and histogram["edges"][-1] == 6
    for total in totals:
        i = min(9, int(total / 6 * 10))
        assert histogram["edges"][i] <= total <= histogram["edges"][i + 1]
    assert histogram["counts"][9] == sum(t == 6 for t in totals) + sum(5.4 <= t < 6 for t in totals)


def test_each_questions_full_partial_and_zero_shares_match_the_gradebook(graded):
    _, rows, data = graded
    questions = {q["question"]: q for q in data["notebooks"][0]["questions"]}
    assert set(questions) == set(QUESTIONS)
    for name, points in QUESTIONS.items():
        scores = [float(r[name]) for r in rows]
        expected = {
            "full": sum(s == points for s in scores),
            "zero": sum(s == 0 for s in scores),
            "partial": sum(0 < s < points for s in scores),
        }
        assert {k: questions[name][k] for k in expected} == expected, name
        assert questions[name]["full_share"] == pytest.approx(expected["full"] / len(rows))
    assert questions["double"]["partial"] == 1  # cal


def test_the_most_common_failing_case_comes_with_an_example(graded):
    _, _, data = graded
    questions = {q["question"]: q for q in data["notebooks"][0]["questions"]}
    first = questions["double"]["failing_cases"][0]
    # dov and fin fail every case of double, cal all but x = 1.0: three rows fail the others.
    assert first["count"] == 3 and first["case"] != "test_double[1.0]"
    assert first["expected"] is not None and first["got"] is not None


def test_rows_that_need_a_look_are_listed(graded):
    _, _, data = graded
    kinds = {(t["submission"], t["kind"]) for t in data["trouble"]}
    assert ("eve", "timeout") in kinds and ("fin", "unreadable") in kinds
    assert not any(name in ("ann", "bea") for name, _ in kinds)


def test_every_row_has_its_grading_time(graded):
    _, rows, data = graded
    assert sorted(s["submission"] for s in data["seconds"]) == sorted(r["submission"] for r in rows)
    assert all(s["seconds"] > 0 for s in data["seconds"])


def test_the_page_is_one_file_that_needs_no_network(graded):
    out, _, data = graded
    page = (out / "class.html").read_text()
    assert page.startswith("<!DOCTYPE html>") and "<svg" in page
    assert not re.search(r"""(src|href)=["']?(https?:)?//""", page)
    assert page == klass.page(data)
