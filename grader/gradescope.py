"""``grader gradescope --out autograder.zip``: the course as a Gradescope autograder.

The zip holds:

- a wheel of this course (``graphics_course-VERSION-py3-none-any.whl``) made
  from the installed ``graphics`` and ``grader`` packages themselves and the
  distribution's own metadata, so building it needs neither a source checkout
  nor setuptools, and the autograder grades with exactly this reference and
  these suites;
- ``setup.sh``: installs bubblewrap and a Python >= 3.11 with apt, the wheel
  (and its dependencies) into ``/autograder/venv``, makes the autograder's
  files root's alone, then probes which wall learner code will get there and
  prints it in the build log;
- ``run_autograder``: grades ``/autograder/submission`` into
  ``/autograder/results/results.json`` (see :mod:`grader.report.gradescope`);
- ``secret``, when the instructor gives one: the seed of the hidden cases
  (:mod:`grader.hidden`), which ``run_autograder`` passes to the grader and
  never to the learner's code.

``--notebook NN_name`` pins the assignment to one notebook: the one file of
the submission that is that notebook is graded (a single upload whose name
says nothing is taken to be it), every other notebook is ignored and said
so, and every submission is scored out of the same total.

``$GRADER_AUTOGRADER_ROOT`` moves ``/autograder`` (for testing) and
``$GRADER_PYTHON`` names the interpreter ``run_autograder`` uses.
"""

from __future__ import annotations

import argparse
import base64
import hashlib
import importlib.metadata
import io
import os
import secrets
import sys
import time
import zipfile
from collections.abc import Sequence
from pathlib import Path

from grader.isolation import DEFAULT_TIMEOUT

DISTRIBUTION = "graphics-course"
PACKAGES = ("graphics", "grader")
# A fixed date keeps the zip's (and the wheel's) bytes independent of when it was made.
_DATE = (2020, 1, 1, 0, 0, 0)

SETUP_SH = """#!/usr/bin/env bash
# Gradescope runs this once, as root, in /autograder/source, when it builds the image.
set -euo pipefail
cd "$(dirname "$0")"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq bubblewrap >/dev/null || echo "grader: apt could not install bubblewrap"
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
/autograder/venv/bin/pip install --quiet ./{wheel}
# The autograder's own files (and the secret) are root's alone.
chmod -R go-rwx /autograder/source
# Which wall learner code gets on this image, in the build log for the instructor.
/autograder/venv/bin/python -m grader.gradescope --probe 2>&1
"""

RUN_AUTOGRADER = """#!/usr/bin/env bash
# Gradescope runs this for every submission; it writes results/results.json.
ROOT="${{GRADER_AUTOGRADER_ROOT:-/autograder}}"
PYTHON="${{GRADER_PYTHON:-$ROOT/venv/bin/python}}"
if [ -f "$ROOT/source/secret" ]; then
  export GRADER_SECRET_FILE="$ROOT/source/secret"
fi
exec "$PYTHON" -m grader.gradescope "$ROOT" --timeout {timeout}{notebook}
"""


# -- the wheel -------------------------------------------------------------------


def _package_files() -> list[tuple[str, bytes]]:
    """Every file of the course's packages, as (path in the wheel, bytes), sorted."""
    import grader
    import graphics

    files = []
    for module in (graphics, grader):
        root = Path(module.__file__).resolve().parent
        for path in sorted(root.rglob("*")):
            parts = path.relative_to(root).parts
            if (
                not path.is_file()
                or path.is_symlink()
                or path.suffix in (".pyc", ".pyo")
                or any(p == "__pycache__" or p.startswith(".") for p in parts)
            ):
                continue
            files.append(("/".join((root.name, *parts)), path.read_bytes()))
    return sorted(files)


def _metadata() -> tuple[str, str]:
    """The course's version and its ``METADATA`` text (name, requirements, ...).

    From the installed distribution when there is one (a wheel or an editable
    install); else from ``pyproject.toml`` next to the packages (a bare checkout).
    """
    try:
        distribution = importlib.metadata.distribution(DISTRIBUTION)
    except importlib.metadata.PackageNotFoundError:
        distribution = None
    if distribution is not None:
        text = distribution.read_text("METADATA")
        if text:
            return distribution.version, text
    import tomllib

    pyproject = Path(__file__).resolve().parent.parent / "pyproject.toml"
    if not pyproject.is_file():
        raise RuntimeError(
            f"the {DISTRIBUTION} distribution is not installed and there is no {pyproject}"
        )
    project = tomllib.loads(pyproject.read_text(encoding="utf-8"))["project"]
    lines = [
        "Metadata-Version: 2.1",
        f"Name: {project['name']}",
        f"Version: {project['version']}",
        f"Summary: {project.get('description', '')}",
        f"Requires-Python: {project.get('requires-python', '>=3.11')}",
        *(f"Requires-Dist: {r}" for r in project.get("dependencies", [])),
    ]
    return project["version"], "\n".join(lines) + "\n"


def _record_line(name: str, data: bytes) -> str:
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return f"{name},sha256={digest},{len(data)}"


def _add(archive: zipfile.ZipFile, name: str, data: bytes, mode: int = 0o644) -> None:
    info = zipfile.ZipInfo(name, date_time=_DATE)
    info.external_attr = (0o100000 | mode) << 16
    info.compress_type = zipfile.ZIP_DEFLATED
    archive.writestr(info, data)


def build_wheel() -> tuple[str, bytes]:
    """A pure-Python wheel of the installed course: its file name and its bytes.

    Examples
    --------
    >>> name, data = build_wheel()
    >>> name.startswith("graphics_course-") and name.endswith("-py3-none-any.whl")
    True
    """
    version, metadata = _metadata()
    dist_info = f"graphics_course-{version}.dist-info"
    files = _package_files()
    files += [
        (f"{dist_info}/METADATA", metadata.encode()),
        (
            f"{dist_info}/WHEEL",
            b"Wheel-Version: 1.0\nGenerator: grader.gradescope\n"
            b"Root-Is-Purelib: true\nTag: py3-none-any\n",
        ),
        (f"{dist_info}/entry_points.txt", b"[console_scripts]\ngrader = grader.cli:main\n"),
        (f"{dist_info}/top_level.txt", "\n".join(PACKAGES).encode() + b"\n"),
    ]
    record = "\n".join([*(_record_line(n, d) for n, d in files), f"{dist_info}/RECORD,,"]) + "\n"
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as wheel:
        for name, data in files:
            _add(wheel, name, data)
        _add(wheel, f"{dist_info}/RECORD", record.encode())
    return f"graphics_course-{version}-py3-none-any.whl", buffer.getvalue()


# -- the zip ---------------------------------------------------------------------


def _known_notebooks() -> list[str]:
    from grader.suites import find_suites

    return list(find_suites())


def main(
    out: str | os.PathLike[str],
    *,
    timeout: float = DEFAULT_TIMEOUT,
    notebook: str | None = None,
    secret_file: str | os.PathLike[str] | None = None,
) -> Path:
    """Write the autograder zip to ``out`` and return its path.

    Parameters
    ----------
    out : path
        Where the zip goes.
    timeout : float
        Seconds one cell or one call of the learner's code may take.
    notebook : str, optional
        The one notebook this assignment grades (``"01_transformations_2d"``).
    secret_file : path, optional
        A file holding the seed of the hidden cases; without it a new random
        secret is drawn (so each build draws other hidden cases).
    """
    from grader.hidden import read_secret_file

    if not timeout > 0:
        raise ValueError(f"timeout must be > 0; got {timeout}")
    if notebook is not None:
        known = _known_notebooks()
        if notebook not in known:
            raise ValueError(f"notebook must be one of {', '.join(known)}; got {notebook!r}")
    secret = read_secret_file(secret_file) if secret_file is not None else secrets.token_hex(32)
    out = Path(out)
    wheel_name, wheel = build_wheel()
    run = RUN_AUTOGRADER.format(
        timeout=f"{timeout:g}", notebook=f" --notebook {notebook}" if notebook else ""
    )
    out.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(out, "w") as archive:
        _add(archive, "setup.sh", SETUP_SH.replace("{wheel}", wheel_name).encode(), 0o755)
        _add(archive, "run_autograder", run.encode(), 0o755)
        _add(archive, "secret", secret.encode() + b"\n", 0o600)
        _add(archive, wheel_name, wheel)
    return out


# -- inside Gradescope -----------------------------------------------------------


def probe() -> str:
    """One line for the build log: which wall learner code gets on this machine."""
    from grader import sandbox

    try:
        mode = sandbox.method()
    except Exception as exc:  # noqa: BLE001  the build log says what failed, whatever it was
        return f"grader: no sandbox can start here: {type(exc).__name__}: {exc}"
    if mode == "bubblewrap":
        return "grader: bubblewrap works here: learner code runs in its sandbox"
    return (
        f"grader: bubblewrap cannot run here; learner code will run in the {mode!r} "
        "fallback (see the warning above)"
    )


def _submitted(submission: Path) -> list[Path]:
    """The regular ``.ipynb`` files of the submission, outside hidden folders, sorted."""
    if not submission.is_dir():
        return []
    found = []
    for path in submission.rglob("*.ipynb"):
        parts = path.relative_to(submission).parts
        if any(p.startswith(".") for p in parts) or path.is_symlink() or not path.is_file():
            continue
        found.append(path)
    return sorted(found)


def _uses(submitted: list[Path], known: list[str], name: str) -> tuple[tuple[str, str], ...]:
    """The uploaded notebooks that notebook ``name`` is built from (its suite's ``USES``),
    found by their exact course names."""
    from grader.intake import course_name
    from grader.suites import find_suites

    suite = find_suites().get(name)
    if suite is None or not suite.uses:
        return ()
    by_name: dict[str, str] = {}
    for path in submitted:
        which = course_name(path.name, known)
        if which is not None:
            by_name.setdefault(which, str(path))
    return tuple((used, by_name[used]) for used in suite.uses if used in by_name)


def _identify(path: Path, known: list[str]) -> tuple[str | None, bool]:
    from grader import notebook as nb

    name, by_name = nb.identify(path, {}, known)
    if name is None:
        try:
            name, by_name = nb.identify(path, nb.read(path), known)
        except nb.NotebookError:
            return None, False
    return name, by_name


def choose(
    paths: Sequence[Path], known: list[str], notebook: str | None
) -> tuple[list[tuple[Path | None, str | None]], list[str]]:
    """What to grade, as (file, notebook) pairs, and a note for each file left out.

    Without ``notebook`` every file is graded. With it, exactly one pair comes
    back: the file that is that notebook (by name or metadata), else the only
    file that is no known notebook (a renamed upload), else ``(None, notebook)``.
    """
    identified = [(path, *_identify(path, known)) for path in paths]
    if notebook is None:
        return [(path, name) for path, name, _ in identified], []
    mine = [(p, by_name) for p, name, by_name in identified if name == notebook]
    unknown = [p for p, name, _ in identified if name is None]
    chosen: Path | None = None
    if len(mine) == 1:
        chosen = mine[0][0]
    elif len(mine) > 1:
        exact = [p for p, _ in mine if p.stem == notebook]
        chosen = exact[0] if len(exact) == 1 else sorted(p for p, _ in mine)[0]
    elif len(unknown) == 1:
        chosen = unknown[0]
    notes = []
    for path, name, _ in identified:
        if path == chosen:
            continue
        what = f"it is {name}" if name else "it is not a notebook of this course"
        notes.append(
            f"ignored {path.name}: this assignment grades {notebook} only and {what}"
            if name != notebook
            else f"ignored {path.name}: {chosen.name if chosen else 'another file'} is graded "
            f"as {notebook} (upload one copy)"
        )
    return [(chosen, notebook)], notes


def run_autograder(
    root: str | os.PathLike[str] = "/autograder",
    *,
    timeout: float = DEFAULT_TIMEOUT,
    notebook: str | None = None,
) -> int:
    """Grade ``ROOT/submission`` into ``ROOT/results/results.json`` (what run_autograder does).

    The learner sees ``results.json``; the instructor also sees what this
    prints (Gradescope keeps ``stdout`` for instructors): every case in full.
    """
    from grader import hidden
    from grader.grade import Job, Settings, grade_job
    from grader.report import gradescope as report
    from grader.report.text import submission_text
    from grader.sandbox import Limits, method

    root = Path(root)
    started = time.monotonic()
    known = _known_notebooks()
    submitted = _submitted(root / "submission")
    pairs, notes = choose(submitted, known, notebook)
    hide = [str(root / "results"), str(root / "source")]
    if os.environ.get(hidden.SECRET_FILE_ENV):
        hide.append(os.environ[hidden.SECRET_FILE_ENV])
    sandbox = method()
    settings = Settings(limits=Limits(timeout=timeout), hide=tuple(hide), sandbox=sandbox)
    results = []
    for path, name in pairs:
        if path is None:
            job = Job("", "submission", name, f"no notebook was uploaded ({name}.ipynb is graded)")
        elif name is None:
            why = f"{path.name}: cannot tell which notebook this is; name it like {known[0]}.ipynb"
            job = Job(str(path), "submission", None, why)
        else:
            job = Job(str(path), "submission", name, uses=_uses(submitted, known, name))
        result = grade_job(job, settings)
        results.append(result)
        print(submission_text(result))
    report.write(
        results,
        root / "results" / "results.json",
        seconds=time.monotonic() - started,
        notes=notes,
        hidden_mode=hidden.mode(),
    )
    return 0


def _main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m grader.gradescope")
    parser.add_argument("root", nargs="?", default="/autograder")
    parser.add_argument("--timeout", type=float, default=DEFAULT_TIMEOUT)
    parser.add_argument("--notebook", default=None)
    parser.add_argument("--probe", action="store_true", help="print which wall works here")
    args = parser.parse_args(argv)
    if args.probe:
        print(probe())
        return 0
    return run_autograder(args.root, timeout=args.timeout, notebook=args.notebook)


if __name__ == "__main__":
    sys.exit(_main())
