"""``grader grade``: a batch of notebooks through the sandbox, a pool and a progress bar.

Naming: a notebook whose file name is the course's own (``01_transformations_2d.ipynb``,
also ``-Copy1``/`` (1)`` variants) is named after its folder, the learner
(``subs/alice/01_transformations_2d.ipynb`` → ``alice``); any other file is
named after itself (``alice.ipynb`` with ``{"grader": {"notebook": ...}}``
metadata → ``alice``). One learner may hand in several notebooks: each is its
own row of ``grades.csv`` (``submission`` plus a ``notebook`` column), and
the learner's ``<submission>.json`` and ``<submission>.html`` hold them all.
Two files that would give the same (submission, notebook) are an error row
each and neither is graded.
"""

from __future__ import annotations

import os
import re
import sys
import time
from collections import defaultdict
from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from grader import notebook as nb
from grader.errors import SubmissionError
from grader.results import SubmissionResult
from grader.sandbox import Limits, SandboxError, SandboxSubmission, method
from grader.submission import Submission
from grader.suites import find_suites

DEFAULT_TIMEOUT = 10.0


@dataclass
class Job:
    """One notebook to grade, already named."""

    path: str
    submission: str
    notebook: str | None
    error: str | None = None


class DeadSubmission(Submission):
    """Stands for a notebook that could not be read: every call fails with why."""

    sandbox = "none"

    def __init__(self, why: str) -> None:
        super().__init__()
        self._why = why

    def _call(self, name: str, args: tuple[Any, ...], kwargs: dict[str, Any]) -> Any:
        raise SubmissionError("missing", self._why)


def safe_name(name: str) -> str:
    """A learner's name fit for a file name: ``alice``, ``bob.smith``; never empty or hidden.

    Examples
    --------
    >>> safe_name("Ann Lee/../x"), safe_name(".."), safe_name("ok-1")
    ('Ann_Lee_.._x', '_..', 'ok-1')
    """
    cleaned = re.sub(r"[^A-Za-z0-9._@+-]", "_", name) or "_"
    return "_" + cleaned if cleaned.startswith(".") else cleaned


def find_notebooks(paths: Iterable[str | os.PathLike[str]]) -> list[Path]:
    """Notebooks named or inside the folders named (recursively), each once, sorted."""
    found: dict[str, Path] = {}
    for given in paths:
        path = Path(given)
        if path.is_dir():
            candidates = [
                p
                for p in path.rglob("*.ipynb")
                if not any(part.startswith(".") for part in p.relative_to(path).parts)
            ]
        else:
            candidates = [path]
        for candidate in candidates:
            found.setdefault(os.path.realpath(candidate), candidate)
    return sorted(found.values(), key=lambda p: str(p))


def plan(paths: Iterable[str | os.PathLike[str]], suites_dir: str | None = None) -> list[Job]:
    """Name every notebook and mark the unreadable, unknown and duplicate ones."""
    known = list(find_suites(suites_dir))
    jobs: list[Job] = []
    for path in find_notebooks(paths):
        error = None
        notebook, from_name = nb.identify(path, {}, known)
        if not path.exists():
            error = f"{path} does not exist"
        elif not from_name:
            # Only a file its name does not identify is read here (for its metadata);
            # the worker reads every notebook anyway and reports a broken one.
            try:
                notebook, from_name = nb.identify(path, nb.read(path), known)
            except nb.NotebookError as exc:
                error = str(exc)
        folder = Path(os.path.realpath(path)).parent.name
        name = safe_name(folder if from_name else path.stem)
        if notebook is None and error is None:
            error = (
                f"{path.name}: cannot tell which notebook this is; name it like "
                f"{known[0] if known else 'NN_name'}.ipynb or set its metadata "
                '{"grader": {"notebook": "NN_name"}}'
            )
        jobs.append(Job(str(path), name, notebook, error))
    by_key: dict[tuple[str, str | None], list[Job]] = defaultdict(list)
    for job in jobs:
        by_key[(job.submission, job.notebook)].append(job)
    for (name, notebook), same in by_key.items():
        if len(same) > 1:
            files = ", ".join(j.path for j in same)
            for job in same:
                job.error = (
                    f"{len(same)} files would be graded as {name}"
                    f"{' / ' + notebook if notebook else ''} ({files}); none was graded"
                )
    return sorted(jobs, key=lambda j: (j.submission, j.notebook or "", j.path))


def grade_one(
    path: str | os.PathLike[str],
    *,
    notebook: str | None = None,
    name: str | None = None,
    timeout: float | None = None,
    limits: Limits | None = None,
    suites_dir: str | None = None,
    hide: Sequence[str] = (),
    sandbox: str | None = None,
) -> SubmissionResult:
    """Grade one notebook file; never raises for a bad file (the result says why)."""
    from grader.plugin import run_suite

    path = Path(path)
    limits = limits or Limits(timeout=timeout or DEFAULT_TIMEOUT)
    known = list(find_suites(suites_dir))
    started = time.monotonic()
    try:
        loaded = nb.load(path, known)
    except nb.NotebookError as exc:
        if notebook is None:
            return SubmissionResult(name or path.stem, None, str(path), error=str(exc))
        result = run_suite(notebook, DeadSubmission(str(exc)), suites_dir=suites_dir, name=name)
        result.error, result.path = str(exc), str(path)
        return result
    notebook = notebook or loaded.notebook
    if notebook is None:
        return SubmissionResult(
            name or path.stem, None, str(path), error=f"{path.name}: no question suite for it"
        )
    submission = SandboxSubmission(
        loaded.cells, limits=limits, hide=[str(path), *hide], sandbox=sandbox
    )
    try:
        result = run_suite(notebook, submission, suites_dir=suites_dir, name=name or path.stem)
    finally:
        submission.close()
    result.path = str(path)
    result.warnings = loaded.warnings + result.warnings
    if not loaded.cells:
        result.warnings.insert(0, "the notebook has no code cells to grade")
    if submission.sandbox_error:
        result.error = submission.sandbox_error
    result.seconds = time.monotonic() - started
    return result


def _grade_job(job: Job, options: dict[str, Any]) -> SubmissionResult:
    """What a worker does with one job; a failure of the grader itself becomes an error row."""
    from grader.plugin import run_suite

    try:
        if job.error is not None:
            if job.notebook is None:
                return SubmissionResult(job.submission, None, job.path, error=job.error)
            result = run_suite(
                job.notebook,
                DeadSubmission(job.error),
                suites_dir=options.get("suites_dir"),
                name=job.submission,
            )
            result.error, result.path = job.error, job.path
            return result
        return grade_one(job.path, notebook=job.notebook, name=job.submission, **options)
    except (KeyboardInterrupt, SystemExit):
        raise
    except SandboxError as exc:
        return SubmissionResult(job.submission, job.notebook, job.path, error=str(exc))
    except Exception as exc:  # the batch goes on; the row says what broke
        return SubmissionResult(
            job.submission,
            job.notebook,
            job.path,
            error=f"grader error: {type(exc).__name__}: {exc}",
        )


def _worker_init(suites_env: str | None) -> None:
    if suites_env is not None:
        os.environ["GRADER_SUITES"] = suites_env


def grade_all(
    jobs: Sequence[Job], *, jobs_count: int = 1, progress: bool = True, **options: Any
) -> list[SubmissionResult]:
    """Grade the jobs with ``jobs_count`` long-lived workers; results in job order."""
    from tqdm import tqdm

    bar = tqdm(total=len(jobs), unit="nb", desc="grading", disable=not progress, file=sys.stderr)
    results: list[SubmissionResult | None] = [None] * len(jobs)
    try:
        if jobs_count <= 1 or len(jobs) <= 1:
            for i, job in enumerate(jobs):
                results[i] = _grade_job(job, options)
                bar.update()
        else:
            import multiprocessing

            context = multiprocessing.get_context("spawn")
            with ProcessPoolExecutor(
                max_workers=min(jobs_count, len(jobs)),
                mp_context=context,
                initializer=_worker_init,
                initargs=(os.environ.get("GRADER_SUITES"),),
            ) as pool:
                futures = {pool.submit(_grade_job, job, options): i for i, job in enumerate(jobs)}
                for future in as_completed(futures):
                    i = futures[future]
                    try:
                        results[i] = future.result()
                    except Exception as exc:  # a worker died: that row, not the batch
                        job = jobs[i]
                        results[i] = SubmissionResult(
                            job.submission,
                            job.notebook,
                            job.path,
                            error=f"grader error: {type(exc).__name__}: {exc}",
                        )
                    bar.update()
    finally:
        bar.close()
    return [r for r in results if r is not None]


def write_reports(
    results: Sequence[SubmissionResult], out: str | os.PathLike[str], *, hidden: str = "show"
) -> None:
    """``grades.csv`` plus a JSON (everything) and an HTML page (``hidden`` cases) per learner."""
    from grader.report import csv as csv_report
    from grader.report import html as html_report
    from grader.report import json as json_report

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    csv_report.write(results, out / "grades.csv")
    by_learner: dict[str, list[SubmissionResult]] = defaultdict(list)
    for result in results:
        by_learner[result.submission].append(result)
    for name, theirs in by_learner.items():
        json_report.write(name, theirs, out / f"{name}.json")
        (out / f"{name}.html").write_text(
            html_report.page(name, theirs, hidden=hidden), encoding="utf-8"
        )


def main(
    submissions: Sequence[str | os.PathLike[str]],
    out: str | os.PathLike[str],
    jobs: int = 1,
    timeout: float = DEFAULT_TIMEOUT,
    *,
    suites_dir: str | None = None,
    progress: bool = True,
    limits: Limits | None = None,
    hidden: str = "show",
) -> list[SubmissionResult]:
    """Grade notebooks and folders of notebooks into ``out``; returns the results.

    Parameters
    ----------
    submissions : sequence of path
        Notebooks and folders (searched recursively for ``*.ipynb``).
    out : path
        Where ``grades.csv``, ``<submission>.json`` and ``<submission>.html`` go.
    jobs : int
        Worker processes; the results do not depend on it.
    timeout : float
        Seconds one cell or one call of a learner's function may take.
    hidden : {"show", "summary"}
        How the HTML feedback shows hidden cases: in full, or as pass/fail only
        (the JSON always has every case in full, for the instructor).
    """
    if jobs < 1:
        raise ValueError(f"jobs must be >= 1; got {jobs}")
    if not timeout > 0:
        raise ValueError(f"timeout must be > 0; got {timeout}")
    from grader.report.html import HIDDEN_CASES

    if hidden not in HIDDEN_CASES:
        raise ValueError(f"hidden must be one of {', '.join(HIDDEN_CASES)}; got {hidden!r}")
    out = Path(out)
    hide = [os.path.realpath(out), *(os.path.realpath(s) for s in submissions)]
    solutions = Path(__file__).resolve().parent.parent / "solutions"
    if solutions.is_dir():
        hide.append(str(solutions))
    limits = limits or Limits(timeout=timeout)
    options = {
        "limits": limits,
        "suites_dir": suites_dir,
        "hide": hide,
        "sandbox": method(),
    }
    batch = plan(submissions, suites_dir)
    results = grade_all(batch, jobs_count=jobs, progress=progress, **options)
    write_reports(results, out, hidden=hidden)
    return results
