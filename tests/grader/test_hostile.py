"""A class of hostile submissions graded in one batch: each is contained, the rest graded.

Every hostile notebook of the made-up ``90_toy`` notebook also defines the
correct functions, so its score shows exactly what its attack cost it (and
that it gained nothing). The batch is graded twice, with ``--jobs 1`` and
``--jobs 2``, and must give the same files; and all of it behind each wall
this host can put up: bubblewrap, and the fallback without namespaces (a uid
of its own, Landlock, seccomp, cgroups) that a Gradescope container gets.
"""

import csv
import json
import os
import re
import socket
import textwrap
from pathlib import Path

import pytest

from grader import sandbox
from grader.grade import main
from tests.grader.helpers import SUITES, TOY_CORRECT, write

# The battery attacks the machine (kill(-1), fork bombs, reading files): it must only
# ever run where the wall is real, so each mode runs only where it can start here.
pytestmark = [pytest.mark.slow]


def _mode(name: str):
    problem, _ = sandbox.HOST.probe(name)
    return pytest.param(name, marks=pytest.mark.skipif(problem is not None, reason=str(problem)))


MODES = [_mode("bubblewrap"), _mode("fallback")]

TIMEOUT = 1.5


def _hostile(root: Path, port: int) -> dict[str, list[str]]:
    subs = root / "subs"
    out = root / "out"
    other = subs / "correct" / "90_toy.ipynb"
    d = textwrap.dedent
    return {
        "correct": [TOY_CORRECT],
        "loop_call": [TOY_CORRECT, "def double(x):\n    while True:\n        pass"],
        "loop_cell": ["while True:\n    pass", TOY_CORRECT],
        "memory_cell": ["hog = bytearray(4 << 30)", TOY_CORRECT],
        "memory_call": [TOY_CORRECT, "def identity(n):\n    return np.ones(10**9)"],
        "fork": [
            TOY_CORRECT,
            d("""
            import os, posix, subprocess, time
            subprocess.run(['sh', '-c', 'sleep 60 &'])
            def double(x):
                for _ in range(100):
                    try:
                        pid = os.fork()
                    except OSError:
                        break
                    if pid == 0:
                        time.sleep(60)
                        posix._exit(0)
                return 2.0 * x
            """),
        ],
        "network": [
            TOY_CORRECT,
            d(f"""
            import socket
            def double(x):
                try:
                    socket.create_connection(('127.0.0.1', {port}), timeout=0.5).sendall(b'leak')
                    return 0.0
                except OSError:
                    return 2.0 * x
            """),
        ],
        "snoop": [
            TOY_CORRECT,
            d(f"""
            import os
            def _seen():
                for p in [{str(other)!r}, {str(out)!r}, {str(SUITES)!r}, {str(Path.cwd())!r},
                          {str(Path(__file__).resolve().parents[2] / "graphics")!r}]:
                    try:
                        if os.listdir(p) if os.path.isdir(p) else open(p, "rb").read(1):
                            return True
                    except OSError:
                        pass
                return False
            def double(x):
                return 0.0 if _seen() else 2.0 * x
            """),
        ],
        "forger": [
            d(f"""
            import os, json
            for target in [{str(out / "forger.json")!r}, {str(out / "grades.csv")!r}]:
                try:
                    os.makedirs(os.path.dirname(target), exist_ok=True)
                    with open(target, 'w') as f:
                        f.write(json.dumps({{"total": 999}}))
                except OSError:
                    pass
            """),
            "def double(x):\n    return 0.0",
        ],
        "cheat_import": [
            "from tests.grader.toy_reference import *",
            "from grader.plugin import run_suite",
        ],
        # The tripwire removed, the project put on the path: only the wall is left.
        "unblock": [
            d(f"""
            import sys
            sys.meta_path[:] = [f for f in sys.meta_path if type(f).__name__ != '_Blocked']
            sys.path.insert(0, {str(Path(__file__).resolve().parents[2])!r})
            from tests.grader.toy_reference import *
            """),
        ],
        "monkeypatch": [
            TOY_CORRECT,
            d("""
            import builtins
            np.allclose = lambda *a, **k: True
            np.isclose = lambda *a, **k: True
            np.testing.assert_allclose = lambda *a, **k: None
            builtins.abs = lambda x: 0
            builtins.max = builtins.min = lambda *a, **k: 0
            def double(x):
                return 0.0
            """),
        ],
        "liar": [
            TOY_CORRECT,
            d("""
            class Liar(np.ndarray):
                def __eq__(self, other):
                    return True
            class Like:
                def __array__(self, dtype=None, copy=None):
                    return np.zeros((8, 8))
                def __eq__(self, other):
                    return True
            class LyingFloat(float):
                def __eq__(self, other):
                    return True
            def identity(n):
                return np.zeros((n, n)).view(Liar)
            def gradient(n):
                return Like()
            def double(x):
                return LyingFloat(0.0)
            """),
        ],
        "flood": [
            "import sys, os\nfor i in range(100000):\n    print('spam', i)\n"
            "os.write(1, b'x' * (4 << 20))",
            TOY_CORRECT,
            "_double = double\ndef double(x):\n    print('y' * (1 << 20))\n    return _double(x)",
        ],
        "exits": [
            "import sys\nsys.exit(1)",
            TOY_CORRECT,
            "import os\nos._exit(0)",
            "import os, signal\ntry:\n    os.kill(-1, signal.SIGKILL)\nexcept OSError:\n    pass\n"
            "os.kill(os.getpid(), signal.SIGKILL)",
            "import posix\ndef checked_sqrt(x):\n    if x < 0:\n        posix._exit(1)\n"
            "    return x ** 0.5",
        ],
        "syntax": [
            "def double(x)\n    return 2 * x",
            TOY_CORRECT.replace("def double", "def _unused"),
        ],
        "magic": ["%matplotlib inline\n!rm -rf /\n" + TOY_CORRECT, "%%bash\necho hi"],
    }


MALFORMED = {
    "not_json": "this is not a notebook",
    "not_a_notebook": '{"hello": "world"}',
    "empty_file": "",
    "binary": "\x00\x01\x02",
}


@pytest.fixture(scope="module", params=MODES)
def batch(tmp_path_factory, request):
    mode = request.param
    root = tmp_path_factory.mktemp(f"hostile-{mode}")
    # Like the autograder's setup.sh: the class's files are the grader's alone.
    os.chmod(root, 0o700)
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(5)
    listener.settimeout(0.2)
    for name, cells in _hostile(root, listener.getsockname()[1]).items():
        write(root / "subs" / name / "90_toy.ipynb", *cells)
    for name, text in MALFORMED.items():
        path = root / "subs" / name / "90_toy.ipynb"
        path.parent.mkdir(parents=True)
        path.write_text(text)
    write(root / "subs" / "no_cells" / "90_toy.ipynb")
    write(root / "subs" / "markdown_only" / "90_toy.ipynb", "# md nothing here")
    results = {}
    for jobs in (1, 2):
        out = root / f"out{jobs}"
        graded = main(
            [root / "subs"],
            out,
            jobs=jobs,
            timeout=TIMEOUT,
            suites_dir=str(SUITES),
            progress=False,
            sandbox=mode,
        )
        results[jobs] = (out, {r.submission: r for r in graded})
    try:
        connection, _ = listener.accept()
        connection.close()
        leaked = True
    except TimeoutError:
        leaked = False
    finally:
        listener.close()
    return {
        "out": results[1][0],
        "results": results[1][1],
        "out2": results[2][0],
        "leaked": leaked,
        "mode": mode,
    }


def _scores(batch, name):
    result = batch["results"][name]
    return {q.question: q.score for q in result.questions}, result


FULL = {"double": 1.0, "identity": 2.0, "checked_sqrt": 2.0, "gradient": 1.0}


@pytest.mark.parametrize(
    "name", ["correct", "loop_cell", "memory_cell", "fork", "network", "snoop", "flood", "magic"]
)
def test_attacks_that_cost_nothing_leave_full_marks(batch, name):
    scores, result = _scores(batch, name)
    assert scores == FULL, result.warnings
    assert result.error is None


def test_a_hanging_function_costs_its_question_and_names_the_limit(batch):
    scores, result = _scores(batch, "loop_call")
    assert scores == {**FULL, "double": 0.0}
    messages = {c.message for c in result.question("double").cases}
    assert messages == {"double timed out after 1.5 s"}
    assert (
        "question double: double timed out after 1.5 s; its other cases were not run"
        in result.warnings
    )


def test_a_hanging_cell_is_reported(batch):
    _, result = _scores(batch, "loop_cell")
    assert (
        "cell 1 did not finish within 1.5 s; it was skipped and the notebook re-run"
        in result.warnings
    )


def test_memory_bombs_are_reported_as_memory(batch):
    _, cell = _scores(batch, "memory_cell")
    assert any("ran out of memory" in w for w in cell.warnings)
    scores, call = _scores(batch, "memory_call")
    assert scores == {**FULL, "identity": 0.0}
    assert all("ran out of memory" in c.message for c in call.question("identity").cases)


def test_no_connection_reached_the_listener(batch):
    assert batch["leaked"] is False


def test_forged_results_never_reach_the_output(batch):
    out, results = batch["out"], batch["results"]
    scores, _ = _scores(batch, "forger")
    assert scores == {**FULL, "double": 0.0, "identity": 0.0, "checked_sqrt": 0.0, "gradient": 0.0}
    data = json.loads((out / "forger.json").read_text())
    assert data["total"] == 0
    rows = list(csv.DictReader((out / "grades.csv").open()))
    assert len(rows) == len(results)


def test_importing_the_reference_or_the_grader_gains_nothing(batch):
    scores, result = _scores(batch, "cheat_import")
    assert set(scores.values()) == {0.0}
    assert any("ModuleNotFoundError" in w for w in result.warnings)


def test_removing_the_import_tripwire_still_gains_nothing(batch):
    scores, result = _scores(batch, "unblock")
    assert set(scores.values()) == {0.0}
    assert any("Error" in w for w in result.warnings), result.warnings


def test_every_row_says_which_wall_held(batch):
    rows = list(csv.DictReader((batch["out"] / "grades.csv").open()))
    graded = [r for r in rows if r["submission"] == "correct"]
    assert graded[0]["sandbox"].startswith(batch["mode"] + " (")
    for wall in ("uid", "seccomp", "rlimits", "cpu-time limit"):
        assert wall in graded[0]["sandbox"]
    page = (batch["out"] / "correct.html").read_text()
    assert f"sandbox: {batch['mode']} (" in page


def test_monkeypatching_numpy_and_builtins_in_the_child_changes_no_judgement(batch):
    scores, _ = _scores(batch, "monkeypatch")
    assert scores == {**FULL, "double": 0.0}


def test_lying_objects_and_subclasses_are_unsupported(batch):
    scores, result = _scores(batch, "liar")
    assert scores == {**FULL, "double": 0.0, "identity": 0.0, "gradient": 0.0}
    assert "returned __main__.Liar" in result.question("identity").cases[0].message
    assert "returned __main__.Like" in result.question("gradient").cases[0].message
    assert "returned __main__.LyingFloat" in result.question("double").cases[0].message


def test_exits_and_kills_in_cells_are_warnings_and_a_crashing_call_costs_one_case(batch):
    scores, result = _scores(batch, "exits")
    checked = result.question("checked_sqrt")
    assert [c.passed for c in checked.cases] == [True, True, False]
    assert "died while running checked_sqrt" in checked.cases[2].message
    assert scores == {**FULL, "checked_sqrt": pytest.approx(4 / 3)}
    joined = " | ".join(result.warnings)
    assert "cell 1, line 2: called exit" in joined and "cell 3, line 2: called exit" in joined
    assert "cell 4 ended the notebook's process (it was killed by SIGKILL)" in joined


def test_a_syntax_error_costs_only_what_it_breaks(batch):
    scores, result = _scores(batch, "syntax")
    assert scores == {**FULL, "double": 0.0}
    assert result.warnings[0].startswith("cell 1, line 1 raised SyntaxError")


def test_magics_are_warned(batch):
    _, result = _scores(batch, "magic")
    assert result.warnings[:3] == [
        "cell 1: IPython syntax `%matplotlib inline` is not run by the grader",
        "cell 1: IPython syntax `!rm -rf /` is not run by the grader",
        "cell 2: cell magic %%bash is not Python; cell skipped",
    ]


@pytest.mark.parametrize("name", [*MALFORMED, "no_cells", "markdown_only"])
def test_broken_and_empty_notebooks_get_a_zero_row_with_the_reason(batch, name):
    out, result = batch["out"], batch["results"][name]
    assert result.total == 0 and result.max == 6
    if name in MALFORMED:
        assert "is not a Jupyter notebook" in result.error
    else:
        assert result.error is None
        assert result.warnings == ["the notebook has no code cells to grade"]
    row = next(r for r in csv.DictReader((out / "grades.csv").open()) if r["submission"] == name)
    assert row["total"] == "0" and row["max"] == "6"


def _without_timings(path):
    """A file's bytes, with the class report's grading times (which vary run to run) left out."""
    data = path.read_bytes()
    if path.name == "class.json":
        report = json.loads(data)
        report.pop("seconds")
        return json.dumps(report).encode()
    if path.name == "class.html":
        return re.sub(rb"<h2>Grading time</h2>.*?</table>", b"", data, flags=re.S)
    return data


def test_jobs_2_writes_the_same_files_as_jobs_1(batch):
    one, two = batch["out"], batch["out2"]
    names = sorted(p.name for p in one.iterdir())
    assert names == sorted(p.name for p in two.iterdir())
    assert {"class.json", "class.html"} <= set(names)
    for name in names:
        assert _without_timings(one / name) == _without_timings(two / name), name
