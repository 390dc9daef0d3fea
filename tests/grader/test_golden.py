"""Every file the grader writes, byte for byte, against the copies kept in ``golden/``.

A small class is graded end to end: toy learners of the test suites (right,
wrong, printing, raising, timing out, unreadable, unknown, two copies, a
picture that differs) and the example class of ``examples/submissions`` with
the real suite of notebook 01 and a fixed secret. Gradescope's
``results.json``, what ``grader check`` prints and ``check()``'s table are
kept too. Only what differs from machine to machine or run to run is
replaced: the temporary folder, the sandbox's mode and walls, and the class
report's grading times.

``python -m tests.grader.test_golden --diff`` shows what changed; after a
change that is meant to change an output, rewrite the copies with
``python -m tests.grader.test_golden`` and review the diff.
"""

from __future__ import annotations

import contextlib
import io
import json
import re
import shutil
import sys
from pathlib import Path

import pytest

from tests.grader.helpers import SUITES, TOY_CORRECT, write

pytestmark = pytest.mark.slow

PROJECT = Path(__file__).resolve().parents[2]
EXAMPLES = PROJECT / "examples" / "submissions"
GOLDEN = Path(__file__).parent / "golden"
SECRET = "golden-test secret\n"
WRONG = """
def double(x):
    print("doubling", x)
    return 3.0 * x

def identity(n):
    return np.ones((n, n))

def gradient(n):
    return np.tile(np.linspace(1.0, 0.0, n), (n, 1))
"""


def _toy_class(subs: Path) -> None:
    write(subs / "alice" / "90_toy.ipynb", TOY_CORRECT)
    write(subs / "alice" / "91_extra.ipynb", "def triple(x):\n    return 3 * x")
    write(subs / "bob" / "90_toy.ipynb", TOY_CORRECT, WRONG, "raise RuntimeError('late')")
    write(
        subs / "carl" / "90_toy.ipynb",
        TOY_CORRECT + "\ndef checked_sqrt(x):\n    while True:\n        pass",
    )
    (subs / "dana").mkdir()
    (subs / "dana" / "90_toy.ipynb").write_bytes(b"{ not json")
    write(subs / "emil" / "essay.ipynb", "print('no suite')")
    write(subs / "fern" / "90_toy.ipynb", TOY_CORRECT)
    write(subs / "fern" / "90_toy-Copy1.ipynb", "def double(x):\n    return x")
    write(subs / "gwen.ipynb", "x = 1", metadata={"grader": {"notebook": "91_extra"}})


def _normal(data: bytes, name: str, root: Path, isolations: set[str]) -> bytes:
    text = data.decode("utf-8")
    if name.endswith("class.json"):
        report = json.loads(text)
        report.pop("seconds", None)
        text = json.dumps(report)
    if name.endswith("class.html"):
        text = re.sub(r"<h2>Grading time</h2>.*?</table>", "", text, flags=re.S)
    if name.endswith("results.json"):
        report = json.loads(text)
        report.pop("execution_time", None)
        text = json.dumps(report, indent=1)
    text = text.replace(str(root), "<tmp>")
    for isolation in sorted(isolations, key=len, reverse=True):
        text = text.replace(isolation, "<isolation>")
    text = re.sub(r'"walls": \[[^\]]*\]', '"walls": "<walls>"', text)
    text = re.sub(r"\b(bubblewrap|fallback)\b", "<sandbox>", text)
    return text.encode("utf-8")


def produce(root: Path) -> dict[str, bytes]:
    """Grade the golden class under ``root``; every output file, normalized, by name."""
    import importlib
    import os

    from grader import gradescope
    from grader.grade import main

    check_module = importlib.import_module("grader.check")  # ``grader.check`` is also the function
    secret = root / "secret.txt"
    secret.write_text(SECRET)
    outputs: dict[str, bytes] = {}
    isolations: set[str] = set()
    saved = {k: os.environ.pop(k, None) for k in ("GRADER_SECRET", "GRADER_SECRET_FILE")}
    suites = os.environ.get("GRADER_SUITES")
    try:
        toy = root / "toy"
        _toy_class(toy)
        for name, subs, suites_dir, timeout in (
            ("toy", toy, str(SUITES), 1.0),
            ("examples", EXAMPLES, None, 2.0),
        ):
            copy = root / f"{name}-subs"
            if subs != copy:
                shutil.copytree(subs, copy, symlinks=True)
            out = root / f"{name}-out"
            if suites_dir is not None:
                os.environ["GRADER_SUITES"] = suites_dir
            else:
                os.environ.pop("GRADER_SUITES", None)
            results = main(
                [copy],
                out,
                jobs=1,
                timeout=timeout,
                suites_dir=suites_dir,
                progress=False,
                secret_file=secret,
            )
            isolations |= {r.isolation for r in results if r.walls}
            for path in sorted(out.iterdir()):
                outputs[f"{name}/{path.name}"] = path.read_bytes()

        os.environ.pop("GRADER_SUITES", None)
        os.environ["GRADER_SECRET_FILE"] = str(secret)
        for case, files, notebook in (
            (
                "ada",
                {"01_transformations_2d.ipynb": EXAMPLES / "ada" / "01_transformations_2d.ipynb"},
                None,
            ),
            ("nothing", {}, "01_transformations_2d"),
        ):
            autograder = root / f"gradescope-{case}"
            (autograder / "submission").mkdir(parents=True)
            (autograder / "results").mkdir()
            for target, source in files.items():
                shutil.copyfile(source, autograder / "submission" / target)
            printed = io.StringIO()
            with contextlib.redirect_stdout(printed):
                gradescope.run_autograder(autograder, timeout=2.0, notebook=notebook)
            data = (autograder / "results" / "results.json").read_bytes()
            outputs[f"gradescope/{case}-results.json"] = data
            outputs[f"gradescope/{case}-stdout.txt"] = printed.getvalue().encode()

        printed = io.StringIO()
        with contextlib.redirect_stdout(printed):
            check_module.main(
                str(root / "examples-subs" / "ben" / "01_transformations_2d.ipynb"), timeout=2.0
            )
        outputs["check/ben-main.txt"] = printed.getvalue().encode()
        del os.environ["GRADER_SECRET_FILE"]
        printed = io.StringIO()
        with contextlib.redirect_stdout(printed):
            check_module.main(
                str(root / "examples-subs" / "ben" / "01_transformations_2d.ipynb"), timeout=2.0
            )
        outputs["check/ben-main-public.txt"] = printed.getvalue().encode()

        namespace: dict = {}
        exec(compile(TOY_CORRECT + WRONG, "toy", "exec"), namespace)  # noqa: S102  the test's own code
        for question in ("double", "gradient"):
            result = check_module.check(question, namespace, suites_dir=SUITES, display=False)
            outputs[f"check/{question}.txt"] = str(result).encode()
            outputs[f"check/{question}.html"] = result._repr_html_().encode()
    finally:
        for key, value in saved.items():
            if value is not None:
                os.environ[key] = value
        if suites is not None:
            os.environ["GRADER_SUITES"] = suites
        else:
            os.environ.pop("GRADER_SUITES", None)
    return {name: _normal(data, name, root, isolations) for name, data in outputs.items()}


def produce_apart(root: Path) -> dict[str, bytes]:
    """:func:`produce` in a fresh interpreter with a fixed ``PYTHONHASHSEED``.

    The class report's similarity hashes code with Python's ``hash()``, which is
    salted per process, so its percentages vary from process to process.
    """
    import os
    import subprocess

    env = {**os.environ, "PYTHONHASHSEED": "0"}
    subprocess.run(
        [sys.executable, "-m", "tests.grader.test_golden", "--produce", str(root)],
        check=True,
        cwd=PROJECT,
        env=env,
    )
    out = root / "produced"
    return {str(p.relative_to(out)): p.read_bytes() for p in out.rglob("*") if p.is_file()}


def _save(produced: dict[str, bytes], where: Path) -> None:
    for name, data in produced.items():
        (where / name).parent.mkdir(parents=True, exist_ok=True)
        (where / name).write_bytes(data)


@pytest.fixture(scope="module")
def produced(tmp_path_factory):
    return produce_apart(tmp_path_factory.mktemp("golden"))


def test_the_same_files_are_written(produced):
    kept = sorted(str(p.relative_to(GOLDEN)) for p in GOLDEN.rglob("*") if p.is_file())
    assert sorted(produced) == kept


def test_every_file_is_byte_for_byte_the_kept_one(produced):
    for name, data in produced.items():
        kept = (GOLDEN / name).read_bytes()
        assert data == kept, f"{name} differs from tests/grader/golden/{name}"


def _rewrite(*, check_only: bool = False) -> None:
    import difflib
    import tempfile

    with tempfile.TemporaryDirectory(prefix="golden-") as folder:
        produced = produce_apart(Path(folder))
    if check_only:
        for name, data in produced.items():
            kept = (GOLDEN / name).read_bytes() if (GOLDEN / name).exists() else b""
            lines = difflib.unified_diff(
                kept.decode().splitlines(), data.decode().splitlines(), name, name, lineterm=""
            )
            print("\n".join(line[:300] for line in lines))
        return
    shutil.rmtree(GOLDEN, ignore_errors=True)
    _save(produced, GOLDEN)
    print(f"wrote {len(produced)} files to {GOLDEN}", file=sys.stderr)


if __name__ == "__main__":
    if sys.argv[1:2] == ["--produce"]:
        _save(produce(Path(sys.argv[2])), Path(sys.argv[2]) / "produced")
    else:
        _rewrite(check_only="--diff" in sys.argv)
