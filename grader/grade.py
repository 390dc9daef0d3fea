"""``grader grade``: a batch of notebooks through the sandbox, a pool of workers and a progress bar.

Whose a notebook is, and which files are read at all, is :mod:`grader.intake`'s
business: the learner is the top-level folder under the folder given
(``subs/alice/01_transformations_2d.ipynb`` → ``alice``, ``subs/alice/x.ipynb``
too), a notebook lying directly in it is named after itself (``subs/bob.ipynb``
→ ``bob``). Which notebook a file is comes from its name
(``01_transformations_2d.ipynb``, also ``-Copy1``/`` (1)``), else its metadata
``{"grader": {"notebook": ...}}``, else a file name holding one course name.
One learner may hand in several notebooks: each is its own row of
``grades.csv`` and the learner's ``<name>.json`` and ``<name>.html`` hold them all.

A learner's own duplicates (two files for one notebook) are resolved, not
zeroed: the file named exactly like the course's notebook wins, else the newest;
the row's warnings name the files left out. Two learners who would share a
name are an error row each, and so are two paths to one file in two folders.

Every notebook has a wall-clock budget (:attr:`Settings.budget`) that covers
reading it, running its cells and calls, and judging its answers: calls past
it fail at once, and a worker still busy with it shortly after is killed, its
row an error. Each learner's reports are written as soon as their last notebook
is graded, and ``grades.csv`` at most once a second as results come in and
once more at the end, so an interrupted run keeps what it finished.
"""

from __future__ import annotations

import os
import resource
import sys
import time
from collections import defaultdict
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from grader import intake, isolation
from grader import notebook as nb
from grader.intake import InputError, safe_name
from grader.isolation import DEFAULT_TIMEOUT
from grader.results import SubmissionResult
from grader.sandbox import Limits, SandboxError, SandboxSubmission, method
from grader.submission import DeadSubmission
from grader.suites import Suite, find_suites, suite_for

if TYPE_CHECKING:
    from grader.plugin import SuiteRun

# How the HTML feedback shows hidden cases: in full, or as pass or fail only.
HIDDEN_CASES = ("show", "summary")

__all__ = ["InputError", "Job", "Settings", "grade_all", "grade_one", "main", "plan", "safe_name"]

DEFAULT_BUDGET = 120.0
# After its budget a notebook's calls fail at once; judging those failures takes
# moments, so a worker that is still busy this long after is stuck in the grader.
KILL_GRACE = 15.0
# What one worker (the judge: pytest, the reference, the comparisons) may use.
WORKER_MEMORY = 6 << 30


@dataclass(frozen=True)
class Settings:
    """How every notebook of a batch is graded.

    ``limits`` bound each child (see :class:`grader.sandbox.Limits`), ``budget``
    is the wall-clock seconds one notebook may take in all, ``hide`` the paths no
    child may see, ``sandbox`` the isolation to use (None: the best available),
    ``grace`` how long after its budget a worker busy with a notebook is killed,
    ``public_only`` whether to run only the public cases (``grader check`` without
    the instructor's secret), ``secret_file`` the instructor's secret that draws
    the hidden cases in the workers (see :mod:`grader.hidden`).
    """

    limits: Limits = field(default_factory=Limits)
    budget: float = DEFAULT_BUDGET
    hide: tuple[str, ...] = ()
    sandbox: str | None = None
    suites_dir: str | None = None
    grace: float = KILL_GRACE
    public_only: bool = False
    secret_file: str | None = None


@dataclass(frozen=True)
class Job:
    """One notebook to grade: its file, its learner, which notebook it is, or why it can't be.

    ``warnings`` go first in its row's warnings, ``report`` is the stem of its
    learner's report files and ``shown`` how reports name the file
    (``class.zip:alice/01_x.ipynb``; default ``path``). ``suite`` is the suite
    that grades it (None: looked up by ``notebook`` when graded). ``read`` is
    the notebook as :func:`plan` read it, when plan had to open the file to
    tell which notebook it is (its metadata said); otherwise the file is read
    once, by the worker that grades it, inside the job's budget. ``uses``
    are ``(notebook, path)`` of the same learner's other notebooks that this
    one is built from (its suite's ``USES``, :mod:`grader.mine`), read by the
    worker too.
    """

    path: str
    submission: str
    notebook: str | None
    error: str | None = None
    warnings: tuple[str, ...] = ()
    report: str | None = None
    shown: str | None = None
    suite: Suite | None = None
    read: nb.Notebook | None = None
    uses: tuple[tuple[str, str], ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "warnings", tuple(self.warnings))
        object.__setattr__(self, "uses", tuple(tuple(u) for u in self.uses))


def with_uses(jobs: Sequence[Job]) -> list[Job]:
    """The jobs, each built from other notebooks given the same learner's files of them."""
    readable: dict[tuple[str, str], str] = {
        (job.submission, job.notebook): job.path
        for job in jobs
        if job.error is None and job.notebook is not None
    }
    out = []
    for job in jobs:
        uses = job.suite.uses if job.suite is not None else ()
        if uses:
            found = tuple(
                (name, readable[(job.submission, name)])
                for name in uses
                if (job.submission, name) in readable
            )
            job = replace(job, uses=found)
        out.append(job)
    return out


def sibling_uses(path: str | os.PathLike[str], suite: Suite | None) -> tuple[tuple[str, str], ...]:
    """For a file graded alone: the notebooks its suite uses, as files named so beside it."""
    if suite is None:
        return ()
    folder = Path(path).parent
    return tuple(
        (name, str(folder / f"{name}.ipynb"))
        for name in suite.uses
        if (folder / f"{name}.ipynb").is_file() and not (folder / f"{name}.ipynb").is_symlink()
    )


def find_notebooks(paths: Iterable[str | os.PathLike[str]]) -> list[Path]:
    """The notebooks :func:`plan` would look at, sorted (links and special files included)."""
    return sorted({Path(f.path) for f in intake.collect(list(paths), [])}, key=str)


def _which(
    found: intake.Found, known: list[str]
) -> tuple[str | None, str | None, bool, nb.Notebook | None]:
    """Which notebook a file is, why it cannot be graded, whether its name is exact, and
    the notebook itself when it had to be read to tell."""
    name = Path(found.path).name
    by_name = intake.course_name(name, known)
    if found.error is not None:
        return by_name, found.error, False, None
    if by_name is not None:
        return by_name, None, not intake.is_copy(name, by_name), None
    try:
        loaded = nb.load(found.path, known)
    except nb.NotebookError as exc:
        return None, str(exc), False, None
    except Exception as exc:  # a hostile file must cost its own row only
        return None, f"{name} cannot be read: {type(exc).__name__}", False, None
    if loaded.notebook is None:
        return (
            None,
            f"{name}: cannot tell which notebook this is; name it like "
            f"{known[0] if known else 'NN_name'}.ipynb or set its metadata "
            '{"grader": {"notebook": "NN_name"}}',
            False,
            None,
        )
    return loaded.notebook, None, False, loaded


def plan(
    paths: Sequence[str | os.PathLike[str]],
    suites_dir: str | None = None,
    *,
    name_from: str = "folder",
) -> list[Job]:
    """Every notebook to grade, named after its learner, with the unreadable ones marked.

    A folder laid out as Gradescope's or nbgrader's export is read as such (see
    :mod:`grader.exports`); ``name_from`` chooses the field of Gradescope's
    metadata that names a learner.

    Raises
    ------
    InputError
        When a path does not exist, is neither a folder nor a notebook, or a
        folder holds no notebook.
    """
    from grader import exports

    suites = find_suites(suites_dir)
    known = list(suites)
    found: list[intake.Found] = []
    for given in paths:
        if os.path.isdir(given) and not os.path.islink(given):
            layout = exports.layout(Path(given), name_from)
            found += [
                replace(f, learner=layout.names.get(f.learner, f.learner)) if f.by_folder else f
                for f in intake.collect([layout.root], known)
            ]
        else:
            found += intake.collect([given], known)

    # Who is who: one source (a folder, or a file's own name) per learner name.
    sources: dict[str, set[tuple[str, bool]]] = defaultdict(set)
    for f in found:
        where = os.path.realpath(_learner_folder(f)) if f.by_folder else f.path
        sources[f.learner].add((where, f.by_folder))
    by_folder = {name for name, s in sources.items() if any(flag for _, flag in s)}

    # One file reached from two learners' folders.
    owners: dict[tuple[int, int], set[str]] = defaultdict(set)
    paths_of: dict[tuple[int, int], list[str]] = defaultdict(list)
    for f in found:
        if f.identity is not None:
            owners[f.identity].add(f.learner)
            paths_of[f.identity].append(f.path)

    jobs: list[Job] = []
    exact: dict[int, bool] = {}
    seen_identity: dict[tuple[str, tuple[int, int]], tuple[Job, str]] = {}
    # Notes for a job, by id(job), added to its warnings when the jobs are final.
    notes: dict[int, list[str]] = defaultdict(list)
    for f in sorted(found, key=lambda f: f.path):
        given = f.path  # as listed; an accepted link is read (and graded) by its real path
        if f.error is None:
            f = replace(f, path=intake.readable_path(f))
        notebook, error, is_exact, loaded = _which(f, known)
        if error is None and not f.by_folder and f.learner in by_folder:
            error = (
                f"{Path(f.path).name} would be graded as {f.learner}, who has a folder of "
                "their own; not graded (put each learner's notebooks in their own folder)"
            )
        elif (
            error is None
            and len(same := {p for p, k in sources[f.learner] if k == f.by_folder}) > 1
        ):
            places = sorted(same)
            error = (
                f"{len(places)} different submissions are all named {f.learner} "
                f"({', '.join(places)}); none was graded"
            )
        elif error is None and f.identity is not None and len(owners[f.identity]) > 1:
            error = (
                "the same file is handed in by "
                f"{len(owners[f.identity])} learners ({', '.join(sorted(paths_of[f.identity]))}); "
                "none was graded"
            )
        if error is None and f.identity is not None:
            seen = seen_identity.get((f.learner, f.identity))
            if seen is not None:
                first, listed = seen
                if given != listed:
                    notes[id(first)].append(f"{given} is the same file as {listed}; graded once")
                continue
        suite = suites.get(notebook) if notebook is not None else None
        job = Job(f.path, f.learner, notebook, error, suite=suite, read=loaded)
        if error is None and f.identity is not None:
            seen_identity[(f.learner, f.identity)] = (job, given)
        exact[id(job)] = is_exact
        jobs.append(job)

    mtimes = {p: f.mtime for f in found for p in (f.path, os.path.realpath(f.path))}
    jobs = _resolve_duplicates(jobs, exact, mtimes, notes)
    names = intake.output_names(job.submission for job in jobs)
    jobs = [replace(job, warnings=notes[id(job)], report=names[job.submission]) for job in jobs]
    return sorted(with_uses(jobs), key=lambda j: (j.submission, j.notebook or "", j.path))


def _learner_folder(f: intake.Found) -> str:
    relative = Path(f.path).relative_to(f.root).parts
    return str(Path(f.root) / relative[0]) if len(relative) >= 2 else f.root


def _resolve_duplicates(
    jobs: list[Job], exact: dict[int, bool], mtimes: dict[str, float], notes: dict[int, list[str]]
) -> list[Job]:
    """One job per (learner, notebook): the exactly named file, else the newest; others noted."""
    groups: dict[tuple[str, str], list[Job]] = defaultdict(list)
    kept: list[Job] = []
    for job in jobs:
        if job.notebook is None:
            kept.append(job)
        else:
            groups[(job.submission, job.notebook)].append(job)
    for (_, notebook), same in groups.items():
        readable = [j for j in same if j.error is None]
        if len(same) == 1 or not readable:
            kept.extend(same)
            continue
        readable.sort(key=lambda j: (not exact[id(j)], -mtimes.get(j.path, 0.0), j.path))
        chosen = readable[0]
        rule = "named like the course's notebook" if exact[id(chosen)] else "the newest"
        for other in same:
            if other is chosen:
                continue
            why = f" ({other.error})" if other.error else ""
            notes[id(chosen)].append(
                f"also handed in {other.path} for {notebook}{why}; graded {chosen.path}, {rule}"
            )
        kept.append(chosen)
    return kept


# -- one notebook ------------------------------------------------------------


def grade_job(job: Job, settings: Settings) -> SubmissionResult:
    """Grade one job within its budget; never raises for anything a notebook does."""
    started = time.monotonic()
    deadline = started + settings.budget
    notebook, graded = job.notebook, _Graded()
    try:
        notebook, graded = _grade(job, settings, deadline)
    except (KeyboardInterrupt, SystemExit):
        raise
    except SandboxError as exc:
        graded = _Graded(error=str(exc))
    except BaseException as exc:  # noqa: BLE001  the batch goes on; the row says what broke
        text = "ran out of memory" if isinstance(exc, MemoryError) else f"{type(exc).__name__}"
        graded = _Graded(error=f"grader error: {text}: {str(exc)[:300]}")
    run = graded.run
    return SubmissionResult(
        job.submission,
        notebook,
        job.shown or job.path,
        questions=list(run.questions) if run else [],
        warnings=[*job.warnings, *graded.warnings, *(run.warnings if run else ())],
        error=graded.error or (run.error if run else None),
        # No run: the child never answered; the mode that was tried is still worth saying.
        sandbox=run.sandbox if run else (settings.sandbox if job.error is None else None),
        walls=list(run.walls) if run else [],
        seconds=time.monotonic() - started,
    )


@dataclass(frozen=True)
class _Graded:
    """What grading one job came to: the suite's run, the notebook's own warnings, an error."""

    run: SuiteRun | None = None
    warnings: tuple[str, ...] = ()
    error: str | None = None  # wins over the run's


def _grade(job: Job, settings: Settings, deadline: float) -> tuple[str | None, _Graded]:
    """Which notebook ``job`` is and what grading it came to."""
    from grader.plugin import SuiteRun, run_cases

    if job.error is not None:
        return job.notebook, _dead(job, job.error, settings)
    suites = None if job.suite is not None else find_suites(settings.suites_dir)
    loaded = job.read
    if loaded is None:
        try:
            known = list(suites) if suites is not None else [job.suite.notebook]
            loaded = nb.load(job.path, known)
        except nb.NotebookError as exc:
            return job.notebook, _dead(job, str(exc), settings)
    notebook = job.notebook or loaded.notebook
    if notebook is None:
        return None, _Graded(error=f"{Path(job.path).name}: no question suite for it")
    suite, missing = job.suite, None
    if suite is None:
        try:
            suite = suite_for(notebook, suites=suites)
        except KeyError as exc:
            missing = str(exc.args[0])
    used, used_warnings = _used_cells(job, suite, settings)
    submission = SandboxSubmission(
        [*used, *loaded.cells],
        limits=settings.limits,
        hide=[job.path, *(path for _, path in job.uses), *settings.hide],
        sandbox=settings.sandbox,
        deadline=deadline,
        ahead=_IN_WORKER,
    )
    try:
        if suite is None:
            run = SuiteRun(error=missing, sandbox=submission.sandbox)
        else:
            run = run_cases(suite, submission, public_only=settings.public_only, keep=True)
    finally:
        submission.close()
    empty = ("the notebook has no code cells to grade",) if not loaded.cells else ()
    return notebook, _Graded(
        run, (*empty, *used_warnings, *loaded.warnings), submission.sandbox_error
    )


def _used_cells(
    job: Job, suite: Suite | None, settings: Settings
) -> tuple[list[nb.Cell | nb.Bring], list[str]]:
    """The cells of the learner's notebooks this one is built from, each followed by a Bring."""
    if suite is None or not suite.uses:
        return [], []
    given = dict(job.uses)
    absent = [name for name in suite.uses if name not in given]
    warnings = []
    if absent:
        warnings.append(
            f"{suite.notebook} is built from your notebooks {', '.join(suite.uses)}; "
            f"not handed in: {', '.join(absent)} (their functions are missing here)"
        )
    suites = find_suites(settings.suites_dir)
    cells: list[nb.Cell | nb.Bring] = []
    for name in suite.uses:
        if name not in given:
            continue
        try:
            other = nb.load(given[name], [name])
        except nb.NotebookError as exc:
            warnings.append(f"{name}: {exc}")
            continue
        cells += [nb.Cell(c.number, c.source, name) for c in other.cells]
        names = suites[name].questions if name in suites else ()
        cells.append(nb.Bring(name, tuple(names)))
        warnings += [f"{name}: {w}" for w in other.warnings]
    return cells, warnings


def _dead(job: Job, why: str, settings: Settings) -> _Graded:
    """A notebook that cannot be graded: its suite's cases, each failing with ``why``."""
    from grader.plugin import SuiteRun, run_cases

    if job.notebook is None:
        return _Graded(error=why)
    suite = job.suite
    if suite is None:
        try:
            suite = suite_for(job.notebook, settings.suites_dir)
        except KeyError:
            return _Graded(SuiteRun(sandbox=DeadSubmission.sandbox), error=why)
    run = run_cases(suite, DeadSubmission(why), public_only=settings.public_only, keep=True)
    return _Graded(run, error=why)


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
    budget: float = DEFAULT_BUDGET,
    public_only: bool = False,
) -> SubmissionResult:
    """Grade one notebook file in this process; never raises for a bad file (the result says)."""
    path = Path(path)
    settings = Settings(
        limits=limits or Limits(timeout=timeout or DEFAULT_TIMEOUT),
        budget=budget,
        hide=tuple(hide),
        sandbox=sandbox,
        suites_dir=suites_dir,
        public_only=public_only,
    )
    suites = find_suites(suites_dir)
    which = notebook or intake.course_name(path.name, list(suites))
    uses = sibling_uses(path, suites.get(which) if which else None)
    job = Job(str(path), name or path.stem, notebook, uses=uses)
    return grade_job(job, settings)


# -- the pool ----------------------------------------------------------------


# In a worker of grade_all's pool, each notebook's child is forked while the notebook before
# is reported (SandboxSubmission's ``ahead``): the worker does not wait for its walls.
_IN_WORKER = False


def _cpus_for(count: int) -> list[int | None]:
    """The CPU each of ``count`` workers keeps to, or None each where they are more than CPUs.

    A worker and its child hand each call back and forth; on one CPU that is a
    switch between them, across two a wake-up of an idle CPU each time (costly
    in a virtual machine). On the course's 2-core machine, two pinned workers
    graded a notebook in 46.5 ms per core against 54.2 ms unpinned.
    """
    try:
        allowed = sorted(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return [None] * count
    if count > len(allowed):
        return [None] * count
    return list(allowed[:count])


def _worker_main(connection: Any, suites_env: str | None, cpu: int | None = None) -> None:
    """A worker: grade the jobs it is sent, one at a time, until told to stop.

    With ``cpu``, the worker keeps to that CPU, and so do its template and every
    child forked from it (they inherit it; a learner's code may move itself).
    """
    import signal

    global _IN_WORKER
    _IN_WORKER = True
    if cpu is not None:
        try:
            os.sched_setaffinity(0, {cpu})
        except OSError:
            pass

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C
    if suites_env is not None:
        os.environ["GRADER_SUITES"] = suites_env
    try:
        resource.setrlimit(resource.RLIMIT_AS, (WORKER_MEMORY, WORKER_MEMORY))
    except (ValueError, OSError):
        pass
    # What every job needs, while the batch is still being planned: pytest and the plugin,
    # and IPython's transformer (for a cell's magics).
    import IPython.core.inputtransformer2  # noqa: F401

    import grader.plugin  # noqa: F401

    connection.send("ready")
    while True:
        try:
            message = connection.recv()
        except EOFError:
            return
        if message is None:
            return
        if message[0] == "probe":
            connection.send(_probe_here(message[1]))
            continue
        job, settings, walls = message
        if walls is not None and settings.sandbox is not None:
            # The grading process probed this host already: no probe child here.
            isolation.HOST.trust(settings.sandbox, walls)
        if settings.secret_file is not None:
            from grader import hidden

            os.environ[hidden.SECRET_FILE_ENV] = settings.secret_file
        connection.send(grade_job(job, settings))


def _probe_here(choice: str | None) -> tuple[str, Any, Any]:
    """The mode :func:`~grader.isolation.method` chose, as ``("mode", mode, walls)``.

    Or ``("error", why, None)`` if the mode asked for cannot run here.
    """
    try:
        mode = isolation.method(choice)
    except SandboxError as exc:
        return ("error", str(exc), None)
    return ("mode", mode, isolation.HOST.probed(mode))


class _Worker:
    def __init__(self, context: Any, cpu: int | None = None) -> None:
        parent, child = context.Pipe()
        self.process = context.Process(
            target=_worker_main, args=(child, os.environ.get("GRADER_SUITES"), cpu), daemon=True
        )
        self.process.start()
        child.close()
        self.connection = parent
        self.index: int | None = None
        self.deadline = 0.0
        self.ready = False

    def wait_ready(self) -> _Worker:
        """Wait for the worker's first word; a worker that cannot start stops the batch."""
        if self.ready:
            return self
        if not (self.connection.poll(120) and self._receive_ready()):
            self.stop(kill=True)
            raise WorkerError(
                "a grading worker could not start (exit code "
                f"{self.process.exitcode}); when calling grader.grade.main from a script, "
                "guard the call with `if __name__ == '__main__':` (multiprocessing's spawn "
                "imports the script again)"
            )
        return self

    def _receive_ready(self) -> bool:
        try:
            self.ready = self.connection.recv() == "ready"
        except (EOFError, OSError):
            self.ready = False
        return self.ready

    def give(self, index: int, job: Job, settings: Settings) -> None:
        self.index, self.deadline = index, time.monotonic() + settings.budget + settings.grace
        walls = isolation.HOST.probed(settings.sandbox) if settings.sandbox else None
        self.connection.send((job, settings, walls))

    def stop(self, *, kill: bool = False) -> None:
        if not kill:
            try:
                self.connection.send(None)
            except OSError:
                kill = True
        if kill:
            self.process.kill()
        self.process.join(timeout=10)
        if self.process.is_alive():
            self.process.kill()
            self.process.join(timeout=10)
        self.connection.close()


class Workers:
    """A batch's local grading workers, each kept to a CPU of its own where there are enough.

    :func:`main` starts them before it plans the batch, so that their own start
    (a fresh Python importing the grader and pytest, about 0.3 s) overlaps the
    planning; :func:`grade_all` starts them itself otherwise.
    """

    def __init__(self, count: int) -> None:
        import multiprocessing

        self.context = multiprocessing.get_context("spawn")
        self.cpus = _cpus_for(count)
        self.slots = [_Worker(self.context, cpu) for cpu in self.cpus]
        self._probing: list[_Worker] = []

    def replace(self, slot: int) -> _Worker:
        """A fresh worker, ready, in place of the one in ``slot`` (stopped already)."""
        self.slots[slot] = _Worker(self.context, self.cpus[slot]).wait_ready()
        return self.slots[slot]

    def probe(self, choice: str | None) -> None:
        """Ask each worker to probe the sandbox (:meth:`mode` has the first answer).

        A worker's probe starts the template its own children are then forked
        from, while this process plans the batch; probed here, it would start a
        template of its own that grades nothing.
        """
        self._probing = []
        for worker in self.slots:
            try:
                # Read once it is ready, without waiting here.
                worker.connection.send(("probe", choice))
                self._probing.append(worker)
            except OSError:
                break

    def mode(self, choice: str | None) -> str:
        """The mode the workers' probe of ``choice`` chose (see :func:`~grader.isolation.method`).

        The first answer's walls are this process's probe from then on. If no
        worker could answer, this process probes itself.

        Raises
        ------
        SandboxError
            If the mode asked for cannot run here.
        """
        answers = []
        for worker in self._probing:
            try:
                answers.append(worker.wait_ready().connection.recv())
            except (EOFError, OSError):  # a worker that cannot start stops the batch
                answers.append(None)
        self._probing = []
        answer = next((a for a in answers if a is not None), None)
        if answer is None:
            return method(choice)
        kind, value, walls = answer
        if kind == "error":
            raise SandboxError(value)
        if walls is not None:
            isolation.HOST.trust(value, walls)
        return value

    def keep(self, count: int) -> None:
        """Stop the workers beyond the first ``count`` (a batch smaller than the pool)."""
        for worker in self.slots[count:]:
            worker.stop(kill=not worker.ready)
        del self.slots[count:], self.cpus[count:]

    def stop(self) -> None:
        """Stop every worker: at once if it is grading, or has not started (nothing to keep)."""
        for worker in self.slots:
            worker.stop(kill=worker.index is not None or not worker.ready)
        self.slots.clear()


class WorkerError(RuntimeError):
    """The grader could not start a worker process: the batch cannot run at all."""


def _error_row(job: Job, why: str) -> SubmissionResult:
    return SubmissionResult(
        job.submission, job.notebook, job.path, warnings=list(job.warnings), error=why
    )


def grade_all(
    jobs: Sequence[Job],
    settings: Settings | None = None,
    *,
    jobs_count: int = 1,
    progress: bool = True,
    on_result: Callable[[int, SubmissionResult], None] | None = None,
    workers: Workers | None = None,
    **options: Any,
) -> list[SubmissionResult]:
    """Grade the jobs with ``jobs_count`` worker processes; results in job order.

    Every job runs in a worker, never in this process, so that a notebook that
    outlives its budget (plus :data:`KILL_GRACE`) can be stopped by killing its
    worker; its row says so and a fresh worker takes the next job.
    ``on_result(index, result)`` is called as each job finishes. ``workers``,
    started already, are used (and stopped) instead of ``jobs_count`` new ones.
    Without ``settings``, ``**options`` are the :class:`Settings` fields.
    """
    from multiprocessing.connection import wait

    from tqdm import tqdm

    if settings is None:
        settings = Settings(**{k: tuple(v) if k == "hide" else v for k, v in options.items()})
    results: list[SubmissionResult | None] = [None] * len(jobs)
    bar = tqdm(total=len(jobs), unit="nb", desc="grading", disable=not progress, file=sys.stderr)

    def finish(index: int, result: SubmissionResult) -> None:
        results[index] = result
        bar.update()
        if on_result is not None:
            on_result(index, result)

    pending = list(range(len(jobs)))[::-1]
    pool = workers
    try:
        if pool is None:
            pool = Workers(min(jobs_count, len(jobs)))
        pool.keep(len(jobs))
        slots = pool.slots
        for worker in slots:
            worker.wait_ready()

        def hand_out() -> None:
            for worker in slots:
                if worker.index is None and pending:
                    index = pending.pop()
                    worker.give(index, jobs[index], settings)

        while pending or any(w.index is not None for w in slots):
            hand_out()
            busy = [w for w in slots if w.index is not None]
            nearest = min(w.deadline for w in busy)
            ready = wait(
                [w.connection for w in busy] + [w.process.sentinel for w in busy],
                timeout=max(0.0, nearest - time.monotonic()),
            )
            arrived: list[tuple[int, SubmissionResult]] = []
            for slot, worker in enumerate(slots):
                if worker.index is None:
                    continue
                index, job = worker.index, jobs[worker.index]
                result = None
                if worker.connection in ready or worker.process.sentinel in ready:
                    try:
                        result = worker.connection.recv() if worker.connection.poll() else None
                        broken = result is None and not worker.process.is_alive()
                    except (EOFError, OSError):
                        broken = True
                    if broken:
                        worker.stop(kill=True)
                        result = _error_row(
                            job,
                            "grader error: the grader's worker died while grading this notebook "
                            f"(exit code {worker.process.exitcode})",
                        )
                        worker = pool.replace(slot)
                elif time.monotonic() >= worker.deadline:
                    result = _error_row(
                        job,
                        "grading took longer than the notebook's budget of "
                        f"{settings.budget:g} s (in the grader itself: reading the notebook or "
                        "judging its answers); not graded",
                    )
                    worker.stop(kill=True)
                    worker = pool.replace(slot)
                if result is not None:
                    worker.index = None
                    arrived.append((index, result))
            # The next notebooks go out before the reports of these are written, so that
            # no worker waits while this process writes a learner's pages.
            hand_out()
            for index, result in arrived:
                finish(index, result)
    finally:
        if pool is not None:
            pool.stop()
        bar.close()
    return [r for r in results if r is not None]


# -- reports -----------------------------------------------------------------


def _replace_file(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file: readers see old or new, never half."""
    temporary = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    temporary.write_text(text, encoding="utf-8")
    os.replace(temporary, path)


class Reports:
    """Writes ``grades.csv`` as results come in and each learner's pages once they are done."""

    def __init__(
        self,
        out: Path,
        jobs: Sequence[Job],
        *,
        hidden: str = "show",
        suites_dir: str | None = None,
        ids: dict[str, str] | None = None,
        background: bool = False,
    ) -> None:
        self.out, self.hidden, self.suites_dir = out, hidden, suites_dir
        self.ids = ids
        self.skipped: list[str] = []
        self.jobs = list(jobs)
        self.left: dict[str, int] = defaultdict(int)
        for job in self.jobs:
            self.left[job.submission] += 1
        self.done: dict[int, SubmissionResult] = {}
        # Each learner's finished indices, so that a learner's pages read only theirs.
        self.indices: dict[str, list[int]] = defaultdict(list)
        self._unwritten = False
        self._next_write = 0.0
        self.names = {job.submission: job.report or safe_name(job.submission) for job in jobs}
        from grader.report import csv as csv_report

        # grades.csv is rewritten as results come in; earlier rows are not worked out again.
        self.gradebook = csv_report.Gradebook(ids)
        # With ``background``, the class report's similarity is worked out as rows come in,
        # by a process of its own (grader.similarity.InBackground).
        self.similar: Any = None
        if background:
            from grader import similarity

            self.similar = similarity.InBackground(suites_dir)

    def add(self, index: int, result: SubmissionResult) -> None:
        self.done[index] = result
        self.gradebook.add(index, result)
        if self.similar is not None and result.error is None:
            self.similar.add(index, result.submission, result.notebook, str(self.jobs[index].path))
        self._unwritten = True
        if time.monotonic() >= self._next_write:
            self.write_csv()
        learner = self.jobs[index].submission
        self.indices[learner].append(index)
        self.left[learner] -= 1
        if self.left[learner] == 0:
            self.write_learner(learner)

    def flush(self) -> None:
        """Write ``grades.csv`` if a result came since it was last written."""
        if self._unwritten:
            self.write_csv()

    def finished(self) -> list[SubmissionResult]:
        return [self.done[i] for i in sorted(self.done)]

    def missing(self) -> list[SubmissionResult]:
        """A row for each learner on the roster who handed in nothing."""
        if self.ids is None:
            return []
        found = {job.submission for job in self.jobs}
        return [
            SubmissionResult(name, error="on the roster, but no submission was found")
            for name in sorted(self.ids)
            if name not in found
        ]

    def write_csv(self) -> None:
        """Rewrite ``grades.csv`` now.

        :meth:`add` rewrites it at most every second, and no more than a
        twentieth of the time (a class of 12,000 rows would otherwise write
        gigabytes): so a reader sees the batch's progress, and a batch that
        is killed leaves what it had a second before.
        """
        start = time.monotonic()
        _replace_file(self.out / "grades.csv", self.gradebook.text(self.missing()))
        took = time.monotonic() - start
        self._unwritten = False
        self._next_write = time.monotonic() + max(1.0, 20 * took)

    def write_lms(self) -> None:
        """``lms.csv``: one row per learner (their id where a roster gives it) and their total."""
        from grader.report import csv as csv_report

        _replace_file(
            self.out / "lms.csv", csv_report.lms_text(self.finished() + self.missing(), self.ids)
        )

    def write_class(self, jobs: Sequence[Job]) -> None:
        """``class.json`` and ``class.html``: the class at a glance, similar code included."""
        from grader import similarity
        from grader.report import klass

        results = self.finished()
        similar = None
        if self.similar is not None:
            similar, self.similar = self.similar.flagged(), None
        if similar is None:
            files = {id(self.done[i]): self.jobs[i].path for i in self.done}
            similar = similarity.find(results, suites_dir=self.suites_dir, paths=files)
        data = klass.summary(results, similar)
        if self.ids is not None:
            found = {job.submission for job in self.jobs}
            data["roster"] = {
                "missing": sorted(set(self.ids) - found),
                "not_on_roster": sorted(found - set(self.ids)),
            }
        data["skipped"] = list(self.skipped)
        klass.write(data, self.out)

    def close(self) -> None:
        """Stop the background similarity process, if one is left."""
        if self.similar is not None:
            self.similar.close()
            self.similar = None

    def write_learner(self, learner: str) -> None:
        from grader.report import html as html_report
        from grader.report import json as json_report

        theirs = [self.done[i] for i in sorted(self.indices[learner])]
        stem = self.names[learner]
        json_report.write(learner, theirs, self.out / f"{stem}.json")
        _replace_file(
            self.out / f"{stem}.html", html_report.page(learner, theirs, hidden=self.hidden)
        )


def write_reports(
    results: Sequence[SubmissionResult], out: str | os.PathLike[str], *, hidden: str = "show"
) -> None:
    """``grades.csv`` plus a JSON (everything) and an HTML page (``hidden`` cases) per learner."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    names = intake.output_names(r.submission for r in results)
    jobs = [
        Job(r.path or "", r.submission, r.notebook, report=names[r.submission]) for r in results
    ]
    reports = Reports(out, jobs, hidden=hidden)
    for index, result in enumerate(results):
        reports.add(index, result)
    reports.flush()


def _archive_of(job: Job, unpacked: Sequence[Any]) -> Any:
    """The unpacked zip ``job``'s file came from (the last that holds it), or None."""
    found = None
    for archive in unpacked:
        if job.path.startswith(str(archive.root) + os.sep):
            found = archive
    return found


def check_out(out: Path, submissions: Sequence[str | os.PathLike[str]], *, force: bool) -> None:
    """Refuse an output folder that is a file, inside a submission, or holds a gradebook."""
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out}: is a file, not a folder")
    real = os.path.realpath(out)
    for given in submissions:
        folder = os.path.realpath(given)
        if os.path.isdir(folder) and (real == folder or real.startswith(folder + os.sep)):
            raise InputError(f"--out {out}: lies inside the submissions {given}; choose another")
    if (out / "grades.csv").exists() and not force:
        raise InputError(
            f"--out {out}: already holds a gradebook (grades.csv); pass --force to replace it"
        )
    parent = Path(real).parent
    while not parent.exists():
        parent = parent.parent
    if not os.access(parent if not out.exists() else out, os.W_OK):
        raise InputError(f"--out {out}: cannot be written")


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
    budget: float = DEFAULT_BUDGET,
    force: bool = False,
    sandbox: str | None = None,
    secret_file: str | os.PathLike[str] | None = None,
    name_from: str = "folder",
    roster: str | os.PathLike[str] | None = None,
    lms: bool = False,
    scheduler: str | None = None,
) -> list[SubmissionResult]:
    """Grade notebooks and folders of notebooks into ``out``; returns the results.

    Parameters
    ----------
    submissions : sequence of path
        The class's folder (one folder, or one notebook, per learner), a zip of
        one, Gradescope's or nbgrader's export, or notebooks.
    out : path
        Where ``grades.csv``, ``<learner>.json`` and ``<learner>.html`` go.
    jobs : int
        Worker processes; the results do not depend on it.
    timeout : float
        Seconds one cell or one call of a learner's function may take.
    hidden : {"show", "summary"}
        How the HTML feedback shows hidden cases: in full, or as pass/fail only
        (the JSON always has every case in full, for the instructor).
    budget : float
        Seconds one notebook may take in all: reading, cells, calls and judging.
    force : bool
        Replace a gradebook already in ``out``.
    secret_file : path, optional
        The instructor's secret that draws the hidden cases (else
        ``$GRADER_SECRET`` / ``$GRADER_SECRET_FILE``, else the public development
        seed); hidden from every child.
    name_from : {"folder", "email", "name", "sid"}
        What names a learner of a Gradescope export (default its email).
    roster : path, optional
        A CSV of ``learner`` and ``id``: ``grades.csv`` gets an ``id`` column, and
        learners on it with no submission get a row of their own.
    lms : bool
        Also write ``lms.csv``: one row per learner (id, total, max) for an LMS.
    scheduler : str, optional
        The address of a Dask scheduler: the jobs run on its workers
        (:mod:`grader.cluster`) instead of local worker processes; the files
        written are the same.

    Raises
    ------
    ValueError
        For a bad option; :class:`InputError` (a ``ValueError``) for a path that
        cannot be graded, before anything is graded.
    """
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"jobs must be >= 1; got {jobs}")
    if not timeout > 0:
        raise ValueError(f"timeout must be > 0; got {timeout}")
    if not budget > 0:
        raise ValueError(f"budget must be > 0; got {budget}")
    if hidden not in HIDDEN_CASES:
        raise ValueError(f"hidden must be one of {', '.join(HIDDEN_CASES)}; got {hidden!r}")
    sandbox = isolation.normalize(sandbox)
    out = Path(out)
    check_out(out, submissions, force=force)
    hide = [os.path.realpath(out), *(os.path.realpath(s) for s in submissions)]
    from grader import hidden as hidden_cases

    if secret_file is not None:
        try:
            hidden_cases.read_secret_file(secret_file)
        except (OSError, ValueError) as exc:
            raise InputError(f"--secret-file {secret_file}: {exc}") from None
        secret_file = os.path.realpath(secret_file)
    elif os.environ.get(hidden_cases.SECRET_FILE_ENV):
        secret_file = os.path.realpath(os.environ[hidden_cases.SECRET_FILE_ENV])
    if secret_file is not None:
        hide.append(secret_file)
    from grader import exports

    ids = exports.read_roster(roster) if roster is not None else None
    solutions = Path(__file__).resolve().parent.parent / "solutions"
    if solutions.is_dir():
        hide.append(str(solutions))
    # Which sandbox: what is known without a child (a grader that is not root) stops the
    # batch here at once; the rest the workers probe, started now, while the batch is planned.
    isolation.HOST.check(sandbox)
    workers = Workers(jobs) if scheduler is None else None
    if workers is not None:
        workers.probe(sandbox)
    scratch = exports.scratch()
    try:
        given: list[str] = []
        unpacked: list[exports.Unpacked] = []
        for path in submissions:
            if str(path).endswith(".zip") and os.path.isfile(path):
                unpacked.append(exports.unpack(path, scratch / str(len(unpacked))))
                given.append(str(unpacked[-1].root))
            else:
                given.append(str(path))
        hide.append(str(scratch))
        batch = [
            replace(job, shown=archive.shown(job.path))
            if (archive := _archive_of(job, unpacked)) is not None
            else job
            for job in plan(given, suites_dir, name_from=name_from)
        ]
        settings = Settings(
            limits=limits or Limits(timeout=timeout),
            budget=budget,
            hide=tuple(hide),
            sandbox=method(sandbox) if workers is None else workers.mode(sandbox),
            suites_dir=suites_dir,
            secret_file=None if secret_file is None else str(secret_file),
        )
        out.mkdir(parents=True, exist_ok=True)
        reports = Reports(
            out, batch, hidden=hidden, suites_dir=suites_dir, ids=ids, background=True
        )
        reports.skipped = [s for archive in unpacked for s in archive.skipped]
        reports.write_csv()
        try:
            try:
                if scheduler is not None:
                    from grader.cluster import grade_on_cluster

                    grade_on_cluster(
                        batch, settings, scheduler, on_result=reports.add, progress=progress
                    )
                else:
                    grade_all(
                        batch, settings, progress=progress, on_result=reports.add, workers=workers
                    )
            finally:
                # Whatever was graded is in grades.csv, even if the batch was interrupted.
                reports.flush()
            results = reports.finished()
            reports.write_class(batch)
        finally:
            reports.close()
        if lms:
            reports.write_lms()
        return results
    finally:
        if workers is not None:
            workers.stop()
        exports.remove(scratch)
