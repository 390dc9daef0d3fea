"""The channel to one child: its process, its two pipes, and deadlines in CPU seconds.

A :class:`ChildProcess` is started from :func:`grader.isolation.command`
(inside its cgroup where the host has them) and speaks JSON lines with
``child.py``; every read and write waits against a :class:`Deadline`, and
what goes wrong is one of the exceptions below, which the proxy
(:mod:`grader.proxy`) turns into words for the learner.
"""

from __future__ import annotations

import atexit
import os
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from grader import forkserver, wire
from grader.cgroups import CGroup
from grader.isolation import Command, Forking, Limits, command, forking


class Timeout(Exception):
    def __init__(self, waited: bool = False) -> None:
        super().__init__()
        self.waited = waited  # True: the wall-clock backstop, not the CPU time, ran out


class OutOfBudget(Timeout):
    """The notebook's whole budget (not this one request's limit) ran out."""


class Dead(Exception):
    pass


class TooLarge(Exception):
    pass


class Garbled(Exception):
    pass


def _tree_cpu(root: int) -> float | None:
    """CPU seconds of ``root`` and every descendant (and their reaped children), from /proc."""
    children: dict[int, list[int]] = {}
    times: dict[int, int] = {}
    try:
        entries = os.listdir("/proc")
    except OSError:
        return None
    for entry in entries:
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat", "rb") as file:
                data = file.read()
        except OSError:
            continue
        fields = data[data.rfind(b")") + 2 :].split()
        pid = int(entry)
        children.setdefault(int(fields[1]), []).append(pid)
        times[pid] = sum(int(f) for f in fields[11:15])
    if root not in times:
        return None
    total, todo = 0, [root]
    while todo:
        pid = todo.pop()
        total += times.get(pid, 0)
        todo += children.get(pid, [])
    return total / os.sysconf("SC_CLK_TCK")


def _uid_pids(uid: int) -> list[int]:
    """Every process running as ``uid``."""
    found = []
    for status in Path("/proc").glob("[0-9]*/status"):
        try:
            text = status.read_text()
        except OSError:
            continue
        for line in text.splitlines():
            if line.startswith("Uid:"):
                if line.split()[1:2] == [str(uid)]:
                    found.append(int(status.parent.name))
                break
    return found


class Deadline:
    """When a request has run out of time: ``limit`` CPU seconds of the child, or the backstop.

    ``cpu`` reads the child's CPU seconds (None where it cannot be read: then
    ``limit`` is wall-clock seconds).
    """

    def __init__(
        self, limit: float, backstop: float, cpu: Any = None, end: float = float("inf")
    ) -> None:
        self.limit = limit
        self.end = end  # the notebook's budget: a time.monotonic() time
        self.start = time.monotonic()
        self.backstop = max(backstop, limit)
        self._cpu = cpu
        self._cpu0 = cpu() if cpu is not None else None

    def wait(self) -> float:
        """Seconds to wait before asking again; raises ``Timeout`` once time is up."""
        now = time.monotonic()
        if now >= self.end:
            raise OutOfBudget
        return min(self._wait(now), self.end - now)

    def _wait(self, now: float) -> float:
        elapsed = now - self.start
        if elapsed >= self.backstop:
            raise Timeout(waited=self._cpu0 is not None)
        if elapsed < self.limit:
            # CPU time grows no faster than the wall clock for one CPU (the cgroup's quota).
            return min(self.limit - elapsed, self.backstop - elapsed)
        used = self._cpu() if self._cpu0 is not None else None
        if used is None:
            raise Timeout
        used -= self._cpu0
        if used >= self.limit:
            raise Timeout
        return max(0.02, min(self.limit - used, 0.5, self.backstop - elapsed))


class ChildProcess:
    """One running child and its two pipes, read and written against deadlines.

    ``walls`` lists what holds around it: the mode's own walls as the child
    reported them before running anything of the learner's, its cgroup's
    limits and ``"rlimits"``; ``missing`` says which wall this host could not
    give and why.
    """

    def __init__(
        self,
        method: str,
        *,
        hide: Sequence[str] = (),
        limits: Limits | None = None,
        keep_read: bool = False,
        forked: bool | None = None,
    ) -> None:
        finish_killed()
        limits = limits if limits is not None else Limits()
        self.method = method
        self.limits = limits
        self.forked = forked if forked is not None else forkserver.available()
        spec: Command | Forking
        if self.forked:
            spec = forking(method, hide=hide, limits=limits, keep_read=keep_read)
        else:
            spec = command(method, hide=hide, limits=limits, keep_read=keep_read)
        self.workdir, self.uid = spec.workdir, spec.uid
        self.walls, self.missing = list(spec.walls), dict(spec.missing)
        root = os.geteuid() == 0
        self.cgroup: CGroup | None = None
        if limits.cgroups and root and sys.platform.startswith("linux"):
            self.cgroup = CGroup.create(
                memory=limits.cgroup_memory or limits.memory, pids=limits.nproc + 8
            )
            self.missing.update({f"cgroup {k}": v for k, v in self.cgroup.missing.items()})
        elif limits.cgroups:
            self.missing["cgroups"] = "only root makes cgroups here"
        self.stderr = tempfile.TemporaryFile()
        try:
            if isinstance(spec, Forking):
                self.proc = self._fork(spec)
            else:
                self.proc = self._popen(spec)
        except BaseException:
            self._drop_cgroup()
            self.stderr.close()
            if self.workdir:
                shutil.rmtree(self.workdir, ignore_errors=True)
            raise
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self._in = self.proc.stdin.fileno()
        self._out = self.proc.stdout.fileno()
        os.set_blocking(self._in, False)
        os.set_blocking(self._out, False)
        self._buffer = bytearray()
        self._next_id = 0

    def _popen(self, cmd: Command) -> subprocess.Popen[bytes]:
        """A fresh interpreter behind the mode's walls (where no template can be used)."""
        argv = self.cgroup.wrap(cmd.argv) if self.cgroup is not None else cmd.argv
        return cmd.popen(subprocess.PIPE, subprocess.PIPE, self.stderr, argv)

    def _fork(self, spec: Forking) -> forkserver.ForkedProcess:
        """A child forked from this process's template of its kind (``grader.forkserver``)."""
        to_child, from_parent = os.pipe2(os.O_CLOEXEC)
        to_parent, from_child = os.pipe2(os.O_CLOEXEC)
        groups = [
            os.open(path, os.O_WRONLY | os.O_CLOEXEC)
            for path in (self.cgroup.procs_files() if self.cgroup is not None else [])
        ]
        theirs = [to_child, from_child, self.stderr.fileno(), *groups]
        try:
            proc = forkserver.fork(spec, theirs)
        except BaseException:
            for fd in (from_parent, to_parent):
                os.close(fd)
            raise
        finally:
            for fd in (to_child, from_child, *groups):
                os.close(fd)
        proc.stdin = os.fdopen(from_parent, "wb", buffering=0)
        proc.stdout = os.fdopen(to_parent, "rb", buffering=0)
        return proc

    def cpu_seconds(self) -> float | None:
        """CPU seconds the child's processes have used so far (None: cannot be read here)."""
        if self.cgroup is not None:
            try:
                used = self.cgroup.cpu_seconds()
            except (OSError, ValueError):
                used = None
            if used is not None:
                return used
        return _tree_cpu(self.proc.pid)

    def deadline(self, limit: float | None = None) -> Deadline:
        """A deadline of ``limit`` CPU seconds (default the timeout) for one request."""
        limit = self.limits.timeout if limit is None else limit
        return Deadline(limit, self.limits.backstop, self.cpu_seconds)

    def ready(self, deadline: Deadline) -> None:
        """Wait for the child's first message; it lists the walls the child put up itself."""
        reply = self.receive(deadline)
        if not isinstance(reply, dict) or reply.get("ready") is not True:
            raise Garbled
        walls = reply.get("walls", [])
        if not isinstance(walls, list) or not all(isinstance(w, str) for w in walls):
            raise Garbled
        # The child's report is trusted: it was sent before any learner code ran.
        self.walls += [w for w in walls if w not in self.walls]
        if self.cgroup is not None:
            self.walls += [f"cgroup {w}" for w in self.cgroup.held]
        self.walls.append("rlimits")
        self.walls.append(
            "cpu-time limit" if self.cpu_seconds() is not None else "wall-clock limit"
        )

    def request(self, message: dict[str, Any], deadline: Deadline) -> dict[str, Any]:
        """Send one request and return its reply (without ``id``); stale replies are dropped."""
        self._next_id += 1
        self.send({**message, "id": self._next_id}, deadline)
        while True:
            reply = self.receive(deadline)
            if not isinstance(reply, dict):
                raise Garbled
            if reply.get("id") == self._next_id:
                del reply["id"]
                return reply

    def send(self, message: dict[str, Any], deadline: Deadline) -> None:
        view = memoryview((wire.dumps(message) + "\n").encode("utf-8"))
        while view:
            _, writable, _ = select.select([], [self._in], [], deadline.wait())
            if not writable:
                continue
            try:
                view = view[os.write(self._in, view) :]
            except BlockingIOError:
                continue
            except (BrokenPipeError, OSError) as exc:
                raise Dead from exc

    def receive(self, deadline: Deadline) -> Any:
        while True:
            end = self._buffer.find(b"\n")
            if end >= 0:
                line = bytes(self._buffer[:end])
                del self._buffer[: end + 1]
                try:
                    return wire.loads(line)
                except wire.WireError as exc:
                    raise Garbled from exc
            if len(self._buffer) > self.limits.max_reply:
                raise TooLarge
            readable, _, _ = select.select([self._out], [], [], deadline.wait())
            if not readable:
                continue
            try:
                chunk = os.read(self._out, 1 << 20)
            except BlockingIOError:
                continue
            if not chunk:
                raise Dead
            self._buffer += chunk

    def alive(self) -> bool:
        return self.proc.poll() is None

    def kill(self, *, wait: bool = True) -> None:
        """Kill the child and everything it started; idempotent.

        With ``wait=False`` the signals go out now and the rest (waiting for
        the processes to end, removing the cgroup and the working directory)
        is done by the next :func:`finish_killed` of this process, so that a
        grading worker does not wait for the kernel to take a child down. Not
        for a fallback child without a cgroup, whose escaped processes are
        found by their uid only once it ended.
        """
        self._signal()
        held = self.cgroup is not None and bool(self.cgroup.dirs)
        if not wait and (held or self.method != "fallback"):
            _KILLED.append(self)
            return
        self._finish_kill()

    def _signal(self) -> None:
        if self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
            try:
                self.proc.kill()
            except ProcessLookupError:
                pass
        if self.cgroup is not None:
            self.cgroup.kill()

    def _finish_kill(self) -> None:
        try:
            # Reaped first, so that the search by uid below does not find it dying.
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            pass
        held = self.cgroup is not None and bool(self.cgroup.dirs)
        if self.method == "fallback" and self.uid is not None and not held:
            # Without a pid namespace, a process that left the session is found by its uid
            # (in a cgroup it cannot leave that, and the group's kill finds it).
            for _ in range(3):
                pids = _uid_pids(self.uid)
                if not pids:
                    break
                for pid in pids:
                    try:
                        os.kill(pid, signal.SIGKILL)
                    except (ProcessLookupError, PermissionError):
                        pass
                time.sleep(0.01)
        self._drop_cgroup(keep_events=True)
        for pipe in (self.proc.stdin, self.proc.stdout):
            try:
                pipe.close()
            except (OSError, AttributeError):
                pass
        self.stderr.close()
        if self.workdir:
            shutil.rmtree(self.workdir, ignore_errors=True)
            self.workdir = None

    def _drop_cgroup(self, keep_events: bool = False) -> None:
        if self.cgroup is not None:
            if keep_events:
                self._oom = self.cgroup.out_of_memory()
            self.cgroup.remove()
            self.cgroup = None

    def out_of_memory(self) -> bool:
        """Whether the cgroup's memory limit killed a process of the child."""
        if self.cgroup is not None:
            return self.cgroup.out_of_memory()
        return getattr(self, "_oom", False)

    def exit_description(self) -> str:
        """Why the child ended, in words: a signal, a limit, an exit status."""
        try:
            code = self.proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            return "stopped answering"
        if self.out_of_memory():
            limit = (self.limits.cgroup_memory or self.limits.memory) >> 20
            return f"ran out of memory: its processes together used over {limit} MiB"
        number = (
            -code if code < 0 else code - 128 if self.method == "bubblewrap" and code > 128 else 0
        )
        if number > 0:
            if number == signal.SIGXCPU:
                return f"used up its CPU time limit ({self.limits.cpu} s)"
            if number == signal.SIGXFSZ:
                return f"wrote a file over the size limit ({self.limits.fsize >> 20} MiB)"
            try:
                name = signal.Signals(number).name
            except ValueError:
                name = f"signal {number}"
            return f"was killed by {name}"
        return f"exited with status {code}"

    def stderr_text(self, limit: int = 2000) -> str:
        try:
            self.stderr.seek(0)
            return self.stderr.read(limit).decode("utf-8", "replace").strip()
        except (OSError, ValueError):
            return ""


# Children killed without waiting (ChildProcess.kill(wait=False)), to be finished.
_KILLED: list[ChildProcess] = []


def finish_killed(*, block: bool = False) -> None:
    """Finish the kills of children that have ended (with ``block``, of all of them)."""
    for child in list(_KILLED):
        if block or child.proc.poll() is not None or len(_KILLED) > 4:
            _KILLED.remove(child)
            child._finish_kill()


atexit.register(finish_killed, block=True)
