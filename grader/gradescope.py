"""``grader gradescope --out autograder.zip``: the course as a Gradescope autograder.

The zip holds an sdist of this project built when the zip is made (so the
autograder grades with exactly this reference and these suites), ``setup.sh``
(installs bubblewrap and a Python >= 3.11 with apt, then the sdist into
``/autograder/venv``) and ``run_autograder`` (grades every notebook in
``/autograder/submission`` and writes ``/autograder/results/results.json``).
Gradescope runs both as root, so the learner's code runs under bubblewrap as
an unprivileged uid, as with ``grader grade``.

``$GRADER_AUTOGRADER_ROOT`` moves ``/autograder`` (for testing) and
``$GRADER_PYTHON`` names the interpreter ``run_autograder`` uses.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

SETUP_SH = """#!/usr/bin/env bash
# Gradescope runs this once, as root, in /autograder/source.
set -euo pipefail
cd "$(dirname "$0")"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq bubblewrap >/dev/null
PYTHON=""
for candidate in python3.13 python3.12 python3.11 python3; do
  if command -v "$candidate" >/dev/null &&
     "$candidate" -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
    PYTHON="$candidate"; break
  fi
done
if [ -z "$PYTHON" ]; then
  apt-get install -y -qq python3.11 python3.11-venv >/dev/null
  PYTHON=python3.11
fi
apt-get install -y -qq "$($PYTHON -c 'import sys; print(f"python3.{sys.version_info[1]}-venv")')" \\
  >/dev/null 2>&1 || true
"$PYTHON" -m venv /autograder/venv
/autograder/venv/bin/pip install --quiet --upgrade pip
/autograder/venv/bin/pip install --quiet ./graphics*course-*.tar.gz
"""

RUN_AUTOGRADER = """#!/usr/bin/env bash
# Gradescope runs this for every submission; it writes results/results.json.
ROOT="${{GRADER_AUTOGRADER_ROOT:-/autograder}}"
PYTHON="${{GRADER_PYTHON:-$ROOT/venv/bin/python}}"
exec "$PYTHON" -c 'import sys; from grader.gradescope import run_autograder; \\
sys.exit(run_autograder(sys.argv[1], timeout=float(sys.argv[2])))' "$ROOT" {timeout}
"""


def project_root() -> Path:
    """The source checkout this grader comes from (where ``pyproject.toml`` is)."""
    root = Path(__file__).resolve().parent.parent
    if not (root / "pyproject.toml").is_file():
        raise RuntimeError(
            f"grader gradescope builds a wheel of the course from its source checkout; "
            f"no pyproject.toml in {root}"
        )
    return root


def build_sdist(directory: Path) -> Path:
    """A source distribution of the course, built offline from a clean copy of the checkout.

    An sdist rather than a wheel: building it needs only setuptools (no ``wheel``
    package), and pip on Gradescope builds and installs it in one step.
    """
    root = project_root()
    copy = directory / "src"
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info", ".*")
    copy.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        if (root / name).is_file():
            shutil.copy2(root / name, copy / name)
    for package in ("graphics", "grader"):
        shutil.copytree(root / package, copy / package, ignore=ignore)
    done = subprocess.run(
        [
            sys.executable,
            "-c",
            "import sys; from setuptools import build_meta; "
            "print(build_meta.build_sdist(sys.argv[1]))",
            str(directory),
        ],
        cwd=copy,
        capture_output=True,
        text=True,
    )
    sdists = sorted(directory.glob("*.tar.gz"))
    if done.returncode != 0 or not sdists:
        raise RuntimeError(f"building the course's sdist failed: {done.stderr[-2000:]}")
    return sdists[0]


def _add(archive: zipfile.ZipFile, name: str, data: bytes, mode: int) -> None:
    # A fixed date keeps the zip's bytes independent of when it was made.
    info = zipfile.ZipInfo(name, date_time=(2020, 1, 1, 0, 0, 0))
    info.external_attr = (0o100000 | mode) << 16
    info.compress_type = zipfile.ZIP_DEFLATED
    archive.writestr(info, data)


def main(out: str | os.PathLike[str], *, timeout: float = 10.0) -> Path:
    """Write the autograder zip to ``out`` and return its path."""
    out = Path(out)
    with tempfile.TemporaryDirectory(prefix="grader-wheel-") as tmp:
        sdist = build_sdist(Path(tmp))
        out.parent.mkdir(parents=True, exist_ok=True)
        with zipfile.ZipFile(out, "w") as archive:
            _add(archive, "setup.sh", SETUP_SH.encode(), 0o755)
            _add(archive, "run_autograder", RUN_AUTOGRADER.format(timeout=timeout).encode(), 0o755)
            _add(archive, sdist.name, sdist.read_bytes(), 0o644)
    return out


def run_autograder(root: str | os.PathLike[str] = "/autograder", *, timeout: float = 10.0) -> int:
    """Grade ``ROOT/submission`` into ``ROOT/results/results.json`` (what run_autograder does)."""
    from grader.grade import find_notebooks, grade_all, plan
    from grader.report import gradescope as report
    from grader.sandbox import Limits, method

    root = Path(root)
    started = time.monotonic()
    submission = root / "submission"
    jobs = plan(find_notebooks([submission]) if submission.is_dir() else [])
    for job in jobs:
        job.submission = "submission"
    options = {
        "limits": Limits(timeout=timeout),
        "suites_dir": None,
        "hide": [str(root / "results"), str(root / "source")],
        "sandbox": method(),
    }
    results = grade_all(jobs, jobs_count=1, progress=False, **options)
    report.write(results, root / "results" / "results.json", seconds=time.monotonic() - started)
    return 0
