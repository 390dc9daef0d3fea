"""Real exports in: zips, Gradescope's export, nbgrader's layout, a roster, an LMS file."""

import csv
import json
import stat
import zipfile
from pathlib import Path

import pytest

from grader import exports
from grader.cli import main as cli
from grader.grade import main, plan
from grader.intake import InputError
from tests.grader.helpers import SUITES, TOY_CORRECT, notebook, write

pytestmark = pytest.mark.slow

WRONG = "def double(x):\n    return 0.0"


def _text(source: str = TOY_CORRECT) -> str:
    import nbformat

    return nbformat.writes(notebook(source))


def _zip(path: Path, members: dict[str, str], links: dict[str, str] | None = None) -> Path:
    with zipfile.ZipFile(path, "w") as archive:
        for name, text in members.items():
            archive.writestr(name, text)
        for name, target in (links or {}).items():
            info = zipfile.ZipInfo(name)
            info.external_attr = (stat.S_IFLNK | 0o777) << 16
            archive.writestr(info, target)
    return path


def _rows(out: Path, name: str = "grades.csv") -> dict[str, dict[str, str]]:
    with (out / name).open(encoding="utf-8") as file:
        return {row.get("submission") or row["learner"]: row for row in csv.DictReader(file)}


def test_a_zip_of_one_folder_per_learner_is_graded_and_named_by_member(tmp_path):
    archive = _zip(
        tmp_path / "class.zip",
        {"alice/90_toy.ipynb": _text(), "bob/90_toy.ipynb": _text(TOY_CORRECT + WRONG)},
    )
    results = {
        r.submission: r
        for r in main([archive], tmp_path / "out", suites_dir=str(SUITES), progress=False)
    }
    assert (results["alice"].total, results["bob"].total) == (6, 5)
    assert results["alice"].path == f"{archive}:alice/90_toy.ipynb"
    assert not list(Path(exports.tempfile.gettempdir()).glob("grader-unpacked-*/0/class"))


def test_a_zip_cannot_write_outside_its_folder_or_smuggle_links(tmp_path):
    archive = _zip(
        tmp_path / "class.zip",
        {
            "alice/90_toy.ipynb": _text(),
            "../escaped.ipynb": _text(),
            "/tmp/absolute.ipynb": _text(),
            "notes.txt": "not a notebook",
        },
        links={"mallory/90_toy.ipynb": "/etc/shadow"},
    )
    unpacked = exports.unpack(archive, tmp_path / "scratch")
    kept = sorted(
        p.relative_to(unpacked.root).as_posix() for p in unpacked.root.rglob("*") if p.is_file()
    )
    assert kept == ["alice/90_toy.ipynb"]
    assert not (tmp_path / "escaped.ipynb").exists() and not Path("/tmp/absolute.ipynb").exists()
    assert len(unpacked.skipped) == 3
    assert any("'mallory/90_toy.ipynb': not a plain file" in s for s in unpacked.skipped)


def test_a_member_that_inflates_past_the_limit_is_left_out(tmp_path, monkeypatch):
    monkeypatch.setattr(exports, "MAX_NOTEBOOK_BYTES", 4096)
    with zipfile.ZipFile(tmp_path / "bomb.zip", "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("eve/90_toy.ipynb", " " * (50 << 20))
        archive.writestr("ann/90_toy.ipynb", _text())
    unpacked = exports.unpack(tmp_path / "bomb.zip", tmp_path / "scratch")
    assert not (unpacked.root / "eve" / "90_toy.ipynb").exists()
    assert unpacked.skipped == ["eve/90_toy.ipynb: over 0 MiB unpacked; left out"]


def test_a_file_that_is_not_a_zip_stops_the_run_with_exit_2(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("GRADER_SUITES", str(SUITES))
    (tmp_path / "class.zip").write_text("nope")
    assert cli(["grade", str(tmp_path / "class.zip"), "--out", str(tmp_path / "out")]) == 2
    assert "class.zip: not a zip file" in capsys.readouterr().err


GRADESCOPE = """\
submission_1001:
  :submitters:
  - :name: Alice Example
    :sid: '12345'
    :email: alice@example.edu
  :created_at: 2026-12-01 10:00:00.000000000 +00:00
  :score: !ruby/object:BigDecimal 18:0.6e1
submission_1002:
  :submitters:
  - :name: Bob Example
    :sid: '67890'
    :email: bob@example.edu
  - :name: Cy Example
    :sid: '24680'
    :email: cy@example.edu
"""


@pytest.mark.parametrize(
    "name_from, alice, group",
    [
        ("folder", "alice@example.edu", "bob@example.edu+cy@example.edu"),
        ("name", "Alice Example", "Bob Example+Cy Example"),
        ("sid", "12345", "67890+24680"),
    ],
)
def test_gradescopes_export_names_each_submission_after_its_submitters(
    tmp_path, name_from, alice, group
):
    archive = _zip(
        tmp_path / "assignment_export.zip",
        {
            "assignment_export/submission_metadata.yml": GRADESCOPE,
            "assignment_export/submission_1001/my_work.ipynb": _text(),
            "assignment_export/submission_1002/90_toy.ipynb": _text(),
        },
    )
    unpacked = exports.unpack(archive, tmp_path / "scratch")
    jobs = plan([unpacked.root], str(SUITES), name_from=name_from)
    assert sorted(j.submission for j in jobs) == sorted([alice, group])


def test_nbgraders_layout_names_each_learner_after_their_folder(tmp_path):
    write(tmp_path / "course" / "submitted" / "alice" / "ps1" / "90_toy.ipynb", TOY_CORRECT)
    write(tmp_path / "course" / "submitted" / "bob" / "ps1" / "90_toy.ipynb", TOY_CORRECT)
    jobs = plan([tmp_path / "course"], str(SUITES))
    assert [(j.submission, j.notebook, j.error) for j in jobs] == [
        ("alice", "90_toy", None),
        ("bob", "90_toy", None),
    ]


def test_a_roster_gives_ids_and_accounts_for_every_learner(tmp_path):
    subs = tmp_path / "subs"
    write(subs / "alice" / "90_toy.ipynb", TOY_CORRECT)
    write(subs / "zed" / "90_toy.ipynb", TOY_CORRECT + WRONG)
    roster = tmp_path / "roster.csv"
    roster.write_text("learner,id\nalice,s-001\nbob,s-002\n")
    main([subs], tmp_path / "out", suites_dir=str(SUITES), progress=False, roster=roster, lms=True)
    rows = _rows(tmp_path / "out")
    assert rows["alice"]["id"] == "s-001" and rows["alice"]["total"] == "6"
    assert rows["bob"]["id"] == "s-002" and rows["bob"]["error"] == (
        "on the roster, but no submission was found"
    )
    assert rows["zed"]["id"] == "" and rows["zed"]["total"] == "5"
    report = json.loads((tmp_path / "out" / "class.json").read_text())
    assert report["roster"] == {"missing": ["bob"], "not_on_roster": ["zed"]}
    lms = _rows(tmp_path / "out", "lms.csv")
    assert {k: (v["id"], v["total"], v["max"]) for k, v in lms.items()} == {
        "alice": ("s-001", "6", "6"),
        "bob": ("s-002", "0", "0"),
        "zed": ("", "5", "6"),
    }


@pytest.mark.parametrize(
    "text, message",
    [
        ("name,number\nalice,1\n", "needs the columns learner and id; got name, number"),
        ("learner,id\nalice,1\nalice,2\n", "line 3: alice is listed twice"),
    ],
)
def test_a_bad_roster_is_refused(tmp_path, text, message):
    (tmp_path / "roster.csv").write_text(text)
    with pytest.raises(InputError, match=message):
        exports.read_roster(tmp_path / "roster.csv")
