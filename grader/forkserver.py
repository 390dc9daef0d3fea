"""Fork servers: a learner's child forked from a template instead of a fresh interpreter.

A fresh child costs a new Python and numpy's import, 115-150 ms of CPU, more
than everything else a notebook's grading does together. A grading process
therefore keeps one *template* per kind of child (:func:`template`): a
process started exactly as a child would be (``child.py`` behind the same
mode's walls of the filesystem), which imports numpy and then only forks.
It never runs a line of a learner's, never receives anything of the judge's
(no reference, no expected value, no secret: only each child's walls and
limits) and keeps nothing of one child for the next, so that every child is
a copy of the same clean process.

Each forked child puts its walls up itself before it reads its first cell,
exactly those a freshly started child gets (see :mod:`grader.sandbox`):

- under bubblewrap the template lives in bubblewrap's filesystem, with no
  network, and the capabilities to build namespaces. The child makes fresh
  mount, pid, network, ipc and uts namespaces of its own, mounts a fresh
  ``/proc`` and an empty ``/tmp`` and home, drops to its own uid (or, in a
  user namespace, every capability), sets no-new-privs and loads the seccomp
  filter;
- in the fallback it applies ``confine.py`` (uid, no-new-privs, Landlock,
  seccomp) as a fresh child does;
- in every mode it joins its cgroups first and sets its rlimits.

The parent holds each child by a pidfd (sent by the template), so a signal
never reaches a reused pid, and the template keeps every child it forked
unreaped until the parent asks for its status.
"""

from __future__ import annotations

import array
import atexit
import json
import os
import select
import signal
import socket
import subprocess
import tempfile
import threading
from typing import Any

from grader.isolation import Forking

# Requests are small; a fallback child's config lists its Landlock paths (tens of KiB).
_MESSAGE = 1 << 20


class TemplateError(OSError):
    """The template could not be started, or stopped answering."""


def available() -> bool:
    """Whether children can be forked from templates here (Linux with pidfds)."""
    return (
        hasattr(os, "pidfd_open")
        and hasattr(signal, "pidfd_send_signal")
        and hasattr(socket, "SCM_RIGHTS")
    )


class Template:
    """One template process and its control socket (see the module's docstring)."""

    def __init__(self, forking: Forking) -> None:
        self.key = forking.key
        self.owner = os.getpid()
        self._socket, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        self._socket.settimeout(60)
        # One request and its answer at a time, whichever thread asks.
        self._lock = threading.Lock()
        self.stderr = tempfile.TemporaryFile()
        try:
            cmd = forking.template(theirs.fileno())
            self.proc = cmd.popen(subprocess.DEVNULL, subprocess.DEVNULL, self.stderr)
        finally:
            theirs.close()

    def alive(self) -> bool:
        return self.proc.poll() is None

    def _exchange(self, request: dict[str, Any], fds: list[int] = ()) -> tuple[dict, list[int]]:
        with self._lock:
            return self._exchange_locked(request, fds)

    def _exchange_locked(self, request: dict[str, Any], fds: list[int]) -> tuple[dict, list[int]]:
        data = json.dumps(request).encode()
        try:
            if fds:
                rights = array.array("i", fds)
                self._socket.sendmsg([data], [(socket.SOL_SOCKET, socket.SCM_RIGHTS, rights)])
            else:
                self._socket.send(data)
            reply, ancillary, _, _ = self._socket.recvmsg(
                _MESSAGE, socket.CMSG_SPACE(4 * 4), socket.MSG_CMSG_CLOEXEC
            )
        except OSError as exc:  # socket.timeout is an OSError too
            raise TemplateError(f"the template stopped answering: {exc}; {self.why()}") from None
        if not reply:
            raise TemplateError(f"the template ended: {self.why()}")
        received = array.array("i")
        for level, kind, payload in ancillary:
            if level == socket.SOL_SOCKET and kind == socket.SCM_RIGHTS:
                received.frombytes(payload[: len(payload) - len(payload) % received.itemsize])
        answer = json.loads(reply)
        if "error" in answer:
            for fd in received:
                os.close(fd)
            raise TemplateError(f"the template could not fork: {answer['error']}")
        return answer, list(received)

    def fork(self, config: dict[str, Any], fds: list[int]) -> ForkedProcess:
        """Fork one child told ``config``; ``fds`` are its stdin, stdout, stderr and cgroups."""
        answer, received = self._exchange({"op": "fork", "config": config}, fds)
        if len(received) != 1 or not isinstance(answer.get("pid"), int):
            for fd in received:
                os.close(fd)
            raise TemplateError(f"the template answered {answer!r}")
        return ForkedProcess(self, answer["pid"], received[0])

    def reap(self, pid: int) -> int | None:
        """The wait status of the template's child ``pid`` once it ended (None: still runs)."""
        answer, _ = self._exchange({"op": "reap", "pid": pid})
        status = answer.get("status")
        return status if isinstance(status, int) else None

    def why(self) -> str:
        try:
            # It closed its end of the socket: it is ending, or ended.
            self.proc.wait(timeout=2)
        except subprocess.TimeoutExpired:
            return "it still runs"
        try:
            self.stderr.seek(0)
            text = self.stderr.read(2000).decode("utf-8", "replace").strip()
        except (OSError, ValueError):
            text = ""
        return f"it exited with status {self.proc.returncode}" + (f": {text}" if text else "")

    def close(self) -> None:
        """Stop the template (its children are held by their pidfds and killed by theirs)."""
        if self.owner != os.getpid():
            # A forked copy of the process that started it: not ours to stop.
            self._socket.detach()
            return
        self._socket.close()
        if self.proc.poll() is None:
            self.proc.kill()
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            pass
        self.stderr.close()


def _host_pid(pidfd: int) -> int:
    """The pid, in this process's namespace, of the process ``pidfd`` refers to."""
    with open(f"/proc/self/fdinfo/{pidfd}") as file:
        for line in file:
            if line.startswith("Pid:"):
                return int(line.split()[1])
    raise TemplateError("the kernel gives no pid for a pidfd here")


class ForkedProcess:
    """A forked child as ``subprocess.Popen`` shows one: ``pid``, ``poll``, ``wait``, ``kill``.

    ``pid`` is the child's pid in this process's namespace; every signal goes
    through its pidfd, and its exit status comes from the template.
    """

    def __init__(self, template: Template, inner: int, pidfd: int) -> None:
        self._template = template
        self._inner = inner
        self._pidfd: int | None = pidfd
        self.returncode: int | None = None
        try:
            self.pid = _host_pid(pidfd)
        except BaseException:
            os.close(pidfd)
            raise

    @property
    def pidfd(self) -> int | None:
        """The pidfd this process holds the child by (None once it was reaped)."""
        return self._pidfd

    def poll(self) -> int | None:
        if self.returncode is None and self._pidfd is not None:
            readable, _, _ = select.select([self._pidfd], [], [], 0)
            if readable:
                self._reap()
        return self.returncode

    def wait(self, timeout: float | None = None) -> int:
        if self.returncode is None and self._pidfd is not None:
            readable, _, _ = select.select([self._pidfd], [], [], timeout)
            if not readable:
                raise subprocess.TimeoutExpired(f"pid {self.pid}", timeout or 0)
            self._reap()
        assert self.returncode is not None
        return self.returncode

    def kill(self) -> None:
        if self.returncode is None and self._pidfd is not None:
            try:
                signal.pidfd_send_signal(self._pidfd, signal.SIGKILL)
            except ProcessLookupError:
                pass

    def _reap(self) -> None:
        try:
            status = self._template.reap(self._inner)
        except TemplateError:
            status = None
        # The pidfd said it ended; a template that cannot say how has lost it to a kill.
        self.returncode = (
            os.waitstatus_to_exitcode(status) if status is not None else -signal.SIGKILL
        )
        if self._pidfd is not None:
            os.close(self._pidfd)
            self._pidfd = None


_templates: dict[tuple[Any, ...], Template] = {}


def template(forking: Forking) -> Template:
    """This process's template for ``forking.key``, started (or restarted) as needed."""
    found = _templates.get(forking.key)
    if found is not None and (found.owner != os.getpid() or not found.alive()):
        found.close()
        found = None
    if found is None:
        found = _templates[forking.key] = Template(forking)
    return found


def fork(forking: Forking, fds: list[int]) -> ForkedProcess:
    """Fork one child of ``forking`` from its template, restarting a template that died once."""
    server = template(forking)
    try:
        return server.fork(forking.config, fds)
    except TemplateError:
        if server.alive():
            raise
        return template(forking).fork(forking.config, fds)


def running() -> list[Template]:
    """This process's templates that still run."""
    return [t for t in _templates.values() if t.owner == os.getpid() and t.alive()]


def close_all() -> None:
    """Stop every template of this process (a grading worker's end)."""
    while _templates:
        _templates.popitem()[1].close()


atexit.register(close_all)
