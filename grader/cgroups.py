"""One control group per learner's child: memory, processes, a CPU share, CPU accounting.

``RLIMIT_AS`` bounds one process's address space but not what a learner's
memfds and tmpfs files hold, nor the sum over the processes it forks. A
cgroup counts all of them: ``memory`` (memfd and tmpfs pages included),
``pids`` (every process and thread), ``cpu`` (the child's share: at most one
CPU, and the same weight as every other child) and CPU accounting (what the
per-call time limit counts, see ``grader/sandbox.py``).

Both layouts are handled: cgroup v2 (one hierarchy; the controllers must be
enabled in the grader's own group, which fails while that group holds
processes and is not the root, as in most containers) and cgroup v1 (one
hierarchy per controller, as on these course machines, with a cgroup2 mount
that carries no controller). Each controller is taken from v2 where v2 has
it, else from v1, else it is missing and :attr:`CGroup.missing` says so.

The child joins its group before it runs anything: the grader starts it
through ``sh``, which writes ``0`` (itself) into each ``cgroup.procs`` and
then ``exec``\\ s the child (:func:`CGroup.wrap`).
"""

from __future__ import annotations

import functools
import itertools
import os
import secrets
import signal
import time
from dataclasses import dataclass, field
from pathlib import Path

CONTROLLERS = ("memory", "pids", "cpu", "cpuacct")
_counter = itertools.count()


@dataclass(frozen=True)
class _Hierarchy:
    version: int
    mount: str
    root: str
    controllers: frozenset[str]


def _mounts() -> list[_Hierarchy]:
    found = []
    try:
        lines = Path("/proc/self/mountinfo").read_text().splitlines()
    except OSError:
        return []
    for line in lines:
        left, _, right = line.partition(" - ")
        fields, tail = left.split(), right.split()
        if len(fields) < 5 or len(tail) < 3:
            continue
        if tail[0] == "cgroup2":
            found.append(_Hierarchy(2, fields[4], fields[3], frozenset()))
        elif tail[0] == "cgroup":
            options = set(tail[2].split(","))
            found.append(_Hierarchy(1, fields[4], fields[3], frozenset(options & set(CONTROLLERS))))
    return found


def _own_paths() -> dict[str, str]:
    """This process's group in each hierarchy: ``{"memory": "/a/b", ..., "": "/"}`` (v2)."""
    paths = {}
    try:
        lines = Path("/proc/self/cgroup").read_text().splitlines()
    except OSError:
        return {}
    for line in lines:
        _, controllers, path = line.split(":", 2)
        for controller in controllers.split(",") if controllers else [""]:
            paths[controller] = path
    return paths


def _inside(hierarchy: _Hierarchy, path: str) -> Path:
    relative = path
    if hierarchy.root != "/" and (path == hierarchy.root or path.startswith(hierarchy.root + "/")):
        relative = path[len(hierarchy.root) :]
    return Path(hierarchy.mount) / relative.lstrip("/")


def _write(path: Path, value: str) -> None:
    # One write(2) of the whole value, as the kernel wants a cgroup file written.
    fd = os.open(path, os.O_WRONLY)
    try:
        os.write(fd, value.encode())
    finally:
        os.close(fd)


def _read(path: Path) -> str:
    fd = os.open(path, os.O_RDONLY)
    try:
        chunks = []
        while chunk := os.read(fd, 1 << 16):
            chunks.append(chunk)
        return b"".join(chunks).decode()
    finally:
        os.close(fd)


def _v2_parent() -> tuple[Path, set[str]] | None:
    """The grader's v2 group and the controllers its children may use (enabling them)."""
    own = _own_paths().get("")
    for hierarchy in _mounts():
        if hierarchy.version != 2 or own is None:
            continue
        parent = _inside(hierarchy, own)
        try:
            offered = set(_read(parent / "cgroup.controllers").split())
            enabled = set(_read(parent / "cgroup.subtree_control").split())
        except OSError:
            continue
        wanted = offered & {"memory", "pids", "cpu"}
        try:
            for controller in sorted(wanted - enabled):
                _write(parent / "cgroup.subtree_control", f"+{controller}")
                enabled.add(controller)
        except OSError:
            pass  # a group with processes of its own cannot hand controllers down
        wanted &= enabled
        # cpu.stat (the CPU time) exists in every v2 group, with or without the cpu controller.
        return parent, wanted | {"cpuacct"}
    return None


_swept: set[Path] = set()


def _where() -> tuple[dict[str, str], tuple[Path, set[str]] | None, list[_Hierarchy]]:
    """This process's own groups, its v2 parent and the hierarchies, read once per process.

    A grading worker makes a group set per notebook; reading ``/proc/self/mountinfo``
    and ``/proc/self/cgroup`` again for each was a third of its cost.
    """
    return _where_of(os.getpid())


@functools.lru_cache(maxsize=1)
def _where_of(pid: int) -> tuple[dict[str, str], tuple[Path, set[str]] | None, list[_Hierarchy]]:
    return _own_paths(), _v2_parent(), _mounts()


def _sweep(parent: Path) -> None:
    """Remove the empty groups that grading processes no longer alive left in ``parent``.

    A grading process that is killed (a worker past its budget, a learner's
    notebook that brought it down) cannot remove its children's groups; they
    would pile up for as long as the machine runs. Done once per directory and
    process; a group that still holds a process is left alone.
    """
    if parent in _swept:
        return
    _swept.add(parent)
    try:
        entries = list(os.scandir(parent))
    except OSError:
        return
    for entry in entries:
        name = entry.name.split("-")
        if len(name) < 3 or name[0] != "grader" or not name[1].isdigit():
            continue
        try:
            os.kill(int(name[1]), 0)
            continue  # its grading process is alive (or another now has its pid)
        except ProcessLookupError:
            pass
        except PermissionError:
            continue
        try:
            os.rmdir(entry.path)
        except OSError:
            pass


@dataclass
class CGroup:
    """The groups of one child: ``dirs`` maps each controller to its directory."""

    dirs: dict[str, Path] = field(default_factory=dict)
    versions: dict[str, int] = field(default_factory=dict)
    missing: dict[str, str] = field(default_factory=dict)
    held: list[str] = field(default_factory=list)
    # The open CPU-time file: read again from its start at every request (no open per read).
    _cpu_fd: int | None = field(default=None, repr=False)

    @classmethod
    def create(cls, *, memory: int, pids: int, cpus: float = 1.0) -> CGroup:
        """Make and limit a fresh group per controller; what could not be made is ``missing``."""
        group = cls()
        # A grading process that was killed leaves its groups behind, and pids come back:
        # the random part keeps a new group from colliding with an old one's name.
        name = f"grader-{os.getpid()}-{next(_counter)}-{secrets.token_hex(4)}"
        own, v2, mounts = _where()
        made: dict[Path, Path] = {}
        for controller in CONTROLLERS:
            candidates: list[tuple[Path, int]] = []
            if v2 is not None and controller in v2[1]:
                candidates.append((v2[0], 2))
            for hierarchy in mounts:
                if hierarchy.version == 1 and controller in hierarchy.controllers:
                    candidates.append((_inside(hierarchy, own.get(controller, "/")), 1))
            if not candidates:
                group.missing[controller] = "no cgroup hierarchy has it here"
            for parent, version in candidates:
                try:
                    if parent not in made:
                        _sweep(parent)
                        (parent / name).mkdir()
                        made[parent] = parent / name
                except OSError as exc:
                    group.missing[controller] = f"cannot make a group in {parent}: {exc.strerror}"
                    continue
                group.dirs[controller] = made[parent]
                group.versions[controller] = version
                group.missing.pop(controller, None)
                break
        for controller, directory in list(group.dirs.items()):
            try:
                group._limit(controller, directory, memory=memory, pids=pids, cpus=cpus)
            except OSError as exc:
                group.missing[controller] = f"cannot set its limit: {exc.strerror}"
                del group.dirs[controller]
        return group

    def _limit(self, controller: str, d: Path, *, memory: int, pids: int, cpus: float) -> None:
        v2 = self.versions[controller] == 2
        if controller == "memory":
            if v2:
                _write(d / "memory.max", str(memory))
                if (d / "memory.swap.max").exists():
                    _write(d / "memory.swap.max", "0")
            else:
                _write(d / "memory.limit_in_bytes", str(memory))
                if (d / "memory.memsw.limit_in_bytes").exists():
                    _write(d / "memory.memsw.limit_in_bytes", str(memory))
            self.held.append(f"memory {memory >> 20} MiB")
        elif controller == "pids":
            _write(d / "pids.max", str(pids))
            self.held.append(f"pids {pids}")
        elif controller == "cpu":
            period = 100_000
            if v2:
                _write(d / "cpu.max", f"{int(cpus * period)} {period}")
            else:
                _write(d / "cpu.cfs_period_us", str(period))
                _write(d / "cpu.cfs_quota_us", str(int(cpus * period)))
            self.held.append(f"cpu {cpus:g}")
        elif controller == "cpuacct":
            self.cpu_seconds()
            self.held.append("cpu time")

    def procs_files(self) -> list[str]:
        """Where the child writes itself to join (one per distinct directory)."""
        return sorted({str(d / "cgroup.procs") for d in self.dirs.values()})

    def wrap(self, argv: list[str]) -> list[str]:
        """``argv`` run by ``sh`` after it joined every group (exit 121 if it could not)."""
        files = self.procs_files()
        if not files:
            return argv
        script = 'while [ "$1" != -- ]; do echo 0 > "$1" || exit 121; shift; done; shift; exec "$@"'
        return ["/bin/sh", "-c", script, "sh", *files, "--", *argv]

    def cpu_seconds(self) -> float | None:
        """CPU time used by every process that was ever in the group, or None."""
        d = self.dirs.get("cpuacct")
        if d is None:
            return None
        v2 = self.versions["cpuacct"] == 2
        if self._cpu_fd is None:
            self._cpu_fd = os.open(d / ("cpu.stat" if v2 else "cpuacct.usage"), os.O_RDONLY)
        # A cgroup file read from offset 0 is generated afresh.
        text = os.pread(self._cpu_fd, 4096, 0).decode()
        if v2:
            for line in text.splitlines():
                key, _, value = line.partition(" ")
                if key == "usage_usec":
                    return int(value) / 1e6
            return None
        return int(text) / 1e9

    def out_of_memory(self) -> bool:
        """Whether the kernel killed a process of the group for its memory limit."""
        d = self.dirs.get("memory")
        if d is None:
            return False
        name = "memory.events" if self.versions["memory"] == 2 else "memory.oom_control"
        try:
            for line in _read(d / name).splitlines():
                key, _, value = line.partition(" ")
                if key == "oom_kill":
                    return int(value) > 0
        except (OSError, ValueError):
            pass
        return False

    def pids(self) -> set[int]:
        found: set[int] = set()
        for d in set(self.dirs.values()):
            try:
                found |= {int(p) for p in _read(d / "cgroup.procs").split()}
            except (OSError, ValueError):
                pass
        return found

    def kill(self) -> None:
        """SIGKILL every process of the group."""
        for d in set(self.dirs.values()):
            if (d / "cgroup.kill").exists():
                try:
                    _write(d / "cgroup.kill", "1")
                except OSError:
                    pass
        for pid in self.pids():
            try:
                os.kill(pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass

    def remove(self, wait: float = 2.0) -> None:
        """Kill what is left and remove the groups (an emptied group goes at once)."""
        if self._cpu_fd is not None:
            os.close(self._cpu_fd)
            self._cpu_fd = None
        deadline = time.monotonic() + wait
        for d in sorted(set(self.dirs.values())):
            while True:
                try:
                    d.rmdir()
                    break
                except FileNotFoundError:
                    break
                except OSError:
                    if time.monotonic() > deadline:
                        break
                    self.kill()
                    time.sleep(0.02)
        self.dirs.clear()
