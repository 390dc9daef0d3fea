"""``grader grade --scheduler ADDRESS``: the batch on a Dask cluster instead of the local pool.

:func:`grade_on_cluster` keeps the contract of :func:`grader.grade.grade_all`
(results in job order, ``on_result(index, result)`` as each one finishes, a
failure of one job is that job's error row) but hands each job to a worker of a
``dask.distributed`` cluster, which runs :func:`grader.grade.grade_job` there:
the same sandbox (bubblewrap on the worker's machine), the same suites, the
same rows, so the reports written from them are the same files.

What a worker needs, and what this module checks before grading anything:

- the course installed at the same version as the instructor's (the sources of
  ``grader`` and ``graphics`` and the suites are hashed on both sides; a worker
  that differs is refused, by name);
- the sandbox the batch asks for (bubblewrap, or the fallback) working there.

The worker does not need the class's files: each notebook's bytes travel with
its task (notebooks are at most :data:`grader.intake.MAX_NOTEBOOK_BYTES`) and
are written to a private folder of the worker, hidden from every child. The
instructor's secret for the hidden cases travels the same way (use a ``tls://``
scheduler on a network you do not trust), and the worker's own
``$GRADER_SECRET`` or ``$GRADER_SUITES`` never change a grade: the client's do.

One notebook at a time per worker process: pytest runs in-process and is not
thread-safe, so a worker started with several threads grades with one of them
at a time (start workers with ``--nthreads 1`` and scale by processes). A
notebook that keeps the grader busy past its budget plus
:attr:`~grader.grade.Settings.grace` costs its own row, and the worker is
restarted through its nanny, as the local pool replaces a stuck worker.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import os
import shutil
import sys
import tempfile
import threading
import uuid
from collections.abc import Callable, Iterator, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from grader import intake
from grader.grade import Job, Settings, grade_job
from grader.results import SubmissionResult

__all__ = ["ClusterError", "course_fingerprint", "grade_on_cluster"]

# How long to wait for a scheduler to answer, and for its first worker.
CONNECT_TIMEOUT = 30.0
WORKER_TIMEOUT = 120.0
# How often a job is handed out again when the worker it reached was stuck.
MAX_TRIES = 3

# One grading at a time in a worker process (see the module's docstring).
_LOCK = threading.Lock()
_SCRATCH: list[str] = []


class ClusterError(RuntimeError):
    """The cluster cannot grade this batch at all: no scheduler, no worker, a worker unfit."""


# -- what must match on both sides --------------------------------------------


def _course_files(suites_dir: str | None) -> list[tuple[str, Path]]:
    """Every source file that decides a grade, each with the name it has on every machine."""
    import grader
    import graphics

    roots = [Path(grader.__file__).parent, Path(graphics.__file__).parent]
    if suites_dir is not None:
        roots.append(Path(suites_dir))
    files: list[tuple[str, Path]] = []
    for root in roots:
        for path in sorted(root.rglob("*.py")):
            if "__pycache__" not in path.parts:
                files.append((f"{root.name}/{path.relative_to(root).as_posix()}", path))
    return files


@functools.lru_cache(maxsize=8)
def _hash(stamp: tuple[tuple[str, str, int, int], ...]) -> str:
    digest = hashlib.sha256()
    for name, path, _, _ in stamp:
        digest.update(name.encode() + b"\0" + Path(path).read_bytes() + b"\0")
    return digest.hexdigest()


def course_fingerprint(suites_dir: str | None = None) -> str:
    """A hash of the course as this machine would grade it: ``grader``, ``graphics``, the suites.

    Parameters
    ----------
    suites_dir : str, optional
        A folder of suites of one's own (else the package's, already in ``grader``).

    Returns
    -------
    str
        The SHA-256 of every ``.py`` file's name (from its package's folder) and contents;
        computed again only when a file's size or time changes.

    Examples
    --------
    >>> len(course_fingerprint())
    64
    """
    stamp = []
    for name, path in _course_files(suites_dir):
        info = path.stat()
        stamp.append((name, str(path), info.st_mtime_ns, info.st_size))
    return _hash(tuple(stamp))


def _inspect_worker(sandbox: str | None, suites_dir: str | None) -> dict[str, Any]:
    """Runs on each worker: its course, whether the sandbox asked for works there."""
    from grader.sandbox import SandboxError, method

    found: dict[str, Any] = {"python": sys.version.split()[0], "host": os.uname().nodename}
    try:
        found["fingerprint"] = course_fingerprint(suites_dir)
    except OSError as exc:
        found["fingerprint"] = None
        found["problem"] = f"cannot read the course: {exc}"
        return found
    try:
        found["sandbox"] = method(sandbox)
    except (SandboxError, ValueError) as exc:
        found["problem"] = f"the {sandbox or 'auto'} sandbox cannot run there: {exc}"
    return found


# -- on the worker ---------------------------------------------------------------


@contextlib.contextmanager
def _environment(values: dict[str, str | None]) -> Iterator[None]:
    """Set (or, for None, unset) environment variables for a while, then put them back."""
    saved = {name: os.environ.get(name) for name in values}
    try:
        for name, value in values.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def _scratch() -> str:
    """This worker process's private folder for notebooks and the secret (0700, removed at exit)."""
    if not _SCRATCH:
        import atexit

        folder = tempfile.mkdtemp(prefix="grader-cluster-")
        atexit.register(shutil.rmtree, folder, ignore_errors=True)
        _SCRATCH.append(folder)
    return _SCRATCH[0]


def _secret_file(secret: str) -> str:
    path = Path(_scratch()) / f"secret-{hashlib.sha256(secret.encode()).hexdigest()[:16]}"
    if not path.exists():
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        with os.fdopen(fd, "w", encoding="utf-8") as stream:
            stream.write(secret)
    return str(path)


def _grade_here(
    job: Job, settings: Settings, content: bytes | None, secret: str | None
) -> SubmissionResult:
    """Grade one job in this worker process, from the bytes the client sent."""
    from grader import hidden

    scratch = _scratch()
    folder = None
    # The suite is found again here: the client's path to it need not exist on this machine.
    job = replace(job, suite=None)
    if content is not None:
        folder = tempfile.mkdtemp(dir=scratch)
        local = Path(folder) / Path(job.path).name
        local.write_bytes(content)
        job = replace(job, path=str(local), shown=job.shown or job.path)
    secret_file = None if secret is None else _secret_file(secret)
    settings = replace(settings, hide=(*settings.hide, scratch), secret_file=secret_file)
    try:
        with _environment(
            {
                hidden.SECRET_ENV: None,
                hidden.SECRET_FILE_ENV: secret_file,
                # An explicit suites_dir (set by the client) wins; without one, the package's.
                "GRADER_SUITES": None,
            }
        ):
            return grade_job(job, settings)
    finally:
        if folder is not None:
            shutil.rmtree(folder, ignore_errors=True)


def _task(
    job: Job,
    settings: Settings,
    content: bytes | None,
    secret: str | None,
    fingerprint: str,
) -> tuple[SubmissionResult | None, str | None]:
    """The Dask task: one notebook graded on this worker.

    Returns the result (None when this worker is still busy with a stuck
    notebook and cannot take it) and, when the worker is stuck, its address.
    """
    from distributed import get_worker

    where = get_worker().address
    # A grading that holds the lock longer than this is stuck: this worker cannot grade.
    if not _LOCK.acquire(timeout=settings.budget + settings.grace):
        return None, where
    if course_fingerprint(settings.suites_dir) != fingerprint:
        _LOCK.release()
        return _error_row(
            job,
            f"grader error: the worker {where} has another version of the course than the "
            "instructor's (grader, graphics or the suites differ); not graded",
        ), None
    box: list[SubmissionResult] = []

    def run() -> None:
        try:
            box.append(_grade_here(job, settings, content, secret))
        except BaseException as exc:  # noqa: BLE001  the row says what broke
            box.append(_error_row(job, f"grader error: {type(exc).__name__}: {str(exc)[:300]}"))
        finally:
            # Released by the grading thread itself, so a stuck one keeps the worker closed.
            _LOCK.release()

    thread = threading.Thread(target=run, name="grader", daemon=True)
    thread.start()
    thread.join(settings.budget + settings.grace)
    if box:
        return box[0], None
    return _error_row(
        job,
        "grading took longer than the notebook's budget of "
        f"{settings.budget:g} s (in the grader itself: reading the notebook or "
        "judging its answers); not graded",
    ), where


# -- on the client --------------------------------------------------------------------


def _error_row(job: Job, why: str) -> SubmissionResult:
    return SubmissionResult(
        job.submission,
        job.notebook,
        job.shown or job.path,
        warnings=list(job.warnings),
        error=why,
    )


def _client_secret(settings: Settings) -> str | None:
    """The secret the local pool's workers would use: the file given, else the environment."""
    from grader import hidden

    if settings.secret_file is not None:
        return hidden.read_secret_file(settings.secret_file)
    return hidden.secret()


def _content(job: Job) -> bytes | None:
    """The notebook's bytes to send along; None when the worker should fail to read it itself."""
    if job.error is not None:
        return None
    try:
        return intake.read_bytes(job.path)
    except (OSError, ValueError):
        return None


def _connect(address: Any) -> tuple[Any, bool]:
    """A Client for ``address`` (an address, a Cluster or a Client) and whether it is ours."""
    try:
        from distributed import Client
    except ImportError:
        raise ClusterError(
            "grading on a cluster needs dask.distributed: pip install 'graphics-course[cluster]'"
        ) from None
    if isinstance(address, Client):
        return address, False
    if isinstance(address, str):
        if not address.strip():
            raise ValueError("address must be a scheduler address such as tcp://host:8786; got ''")
    elif not hasattr(address, "scheduler_address"):
        raise ValueError(
            "address must be a scheduler address (tcp://host:8786), a Dask cluster or a "
            f"Client; got {type(address).__name__}"
        )
    try:
        return Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False), True
    except (OSError, TimeoutError) as exc:
        raise ClusterError(
            f"no Dask scheduler answered at {address} within {CONNECT_TIMEOUT:g} s ({exc})"
        ) from None


def _check_workers(client: Any, settings: Settings, fingerprint: str) -> None:
    try:
        client.wait_for_workers(1, timeout=WORKER_TIMEOUT)
    except TimeoutError:
        raise ClusterError(
            f"the Dask scheduler at {client.scheduler.address} has no worker "
            f"(waited {WORKER_TIMEOUT:g} s); start some with `dask worker --nthreads 1 ...`"
        ) from None
    found = client.run(_inspect_worker, settings.sandbox, settings.suites_dir)
    problems = []
    for worker, info in sorted(found.items()):
        if "problem" in info:
            problems.append(f"{worker} ({info['host']}): {info['problem']}")
        elif info["fingerprint"] != fingerprint:
            problems.append(
                f"{worker} ({info['host']}): has another version of the course than this "
                "machine (grader, graphics or the suites differ); install the same commit there"
            )
    if problems:
        raise ClusterError("these Dask workers cannot grade: " + "; ".join(problems))


def grade_on_cluster(
    jobs: Sequence[Job],
    settings: Settings,
    address: Any,
    *,
    on_result: Callable[[int, SubmissionResult], None] | None = None,
    progress: bool = True,
) -> list[SubmissionResult]:
    """Grade the jobs on the Dask cluster at ``address``; results in job order.

    Parameters
    ----------
    jobs : sequence of Job
        What :func:`grader.grade.plan` made.
    settings : Settings
        As for :func:`grader.grade.grade_all`; ``suites_dir`` (or this process's
        ``$GRADER_SUITES``) must name the same suites on the workers.
    address : str or Cluster or Client
        The scheduler (``tcp://host:8786``, ``tls://...``), or a cluster object
        such as dask-jobqueue's ``SLURMCluster`` or a ``LocalCluster``, or a
        connected ``Client`` (left open).
    on_result : callable, optional
        ``on_result(index, result)``, called in this process as each job finishes.
    progress : bool
        Show a progress bar on stderr.

    Returns
    -------
    list of SubmissionResult
        One per job, in the order of ``jobs``.

    Raises
    ------
    ValueError
        If ``address`` is empty or of the wrong type.
    ClusterError
        If dask.distributed is missing, no scheduler answers, it has no worker, or
        a worker has another version of the course or cannot give the sandbox.
    """
    from tqdm import tqdm

    if settings.suites_dir is None and os.environ.get("GRADER_SUITES"):
        settings = replace(settings, suites_dir=os.environ["GRADER_SUITES"])
    try:
        secret = _client_secret(settings)
    except (OSError, ValueError) as exc:
        raise ValueError(f"secret_file {settings.secret_file}: {exc}") from None
    fingerprint = course_fingerprint(settings.suites_dir)
    client, ours = _connect(address)
    results: list[SubmissionResult | None] = [None] * len(jobs)
    bar = tqdm(total=len(jobs), unit="nb", desc="grading", disable=not progress, file=sys.stderr)
    futures: list[Any] = []
    try:
        from distributed import as_completed

        _check_workers(client, settings, fingerprint)
        run = uuid.uuid4().hex[:8]
        index_of: dict[str, int] = {}
        tries = [0] * len(jobs)

        def submit(index: int) -> Any:
            job = jobs[index]
            tries[index] += 1
            future = client.submit(
                _task,
                job,
                settings,
                _content(job),
                secret,
                fingerprint,
                key=f"grade-{run}-{index}-{tries[index]}",
                pure=False,
                priority=-index,
            )
            index_of[future.key] = index
            futures.append(future)
            return future

        pending = as_completed([submit(i) for i in range(len(jobs))], loop=client.loop)
        for future in pending:
            index = index_of[future.key]
            try:
                result, stuck = future.result()
            except Exception as exc:  # noqa: BLE001  a lost worker costs this job its row
                result, stuck = _lost(jobs[index], exc), None
            # Forget the task at once: a result lost with its worker is never graded again.
            client.cancel([future])
            if stuck is not None:
                _restart_stuck(client, stuck)
            if result is None and tries[index] < MAX_TRIES:
                pending.add(submit(index))
                continue
            if result is None:
                result = _error_row(
                    jobs[index],
                    f"grader error: {MAX_TRIES} Dask workers were busy with stuck notebooks "
                    "when given this one; not graded",
                )
            results[index] = result
            bar.update()
            if on_result is not None:
                on_result(index, result)
    finally:
        if futures:
            client.cancel([f for f in futures if not f.done()])
        bar.close()
        if ours:
            client.close()
    return [r for r in results if r is not None]


def _lost(job: Job, exc: BaseException) -> SubmissionResult:
    name = type(exc).__name__
    if name == "KilledWorker":
        return _error_row(
            job,
            "grader error: the grader's worker died while grading this notebook "
            "(every Dask worker that took it was lost)",
        )
    return _error_row(job, f"grader error: {name}: {str(exc)[:300]}")


def _restart_stuck(client: Any, worker: str) -> None:
    """Restart a worker whose grading thread is still busy with a notebook past its budget."""
    try:
        client.restart_workers([worker], timeout=WORKER_TIMEOUT)
    except Exception as exc:  # noqa: BLE001  the batch goes on without that worker
        print(
            f"grader: WARNING: could not restart the stuck Dask worker {worker} ({exc}); "
            "the jobs it holds wait for it",
            file=sys.stderr,
        )
