"""Starting the learner's child process behind the strongest wall this host allows.

Three modes (:data:`MODES`); :func:`method` picks one, and every result says
which one it got and which walls held (``SubmissionResult.sandbox`` and
``.walls``, shown in ``grades.csv`` and on every feedback page).

``"bubblewrap"``
    The child sees a read-only ``/usr``, the interpreter (its binary, its
    ``libpython`` and its standard library, relocated under ``/opt/python``)
    and the site-packages that hold numpy (at ``/opt/site-packages/N``, with
    ``graphics`` and ``grader`` masked where they are installed there), a
    private ``/tmp`` and working directory (both small tmpfs), a fresh
    ``/proc`` and ``/dev``; nothing else of the machine. It has no network,
    its own pid, ipc and uts namespaces, and dies with its parent; bubblewrap
    reads its own arguments from a pipe (``--args``), so ``/proc/1/cmdline``
    inside shows no host path. As root, bubblewrap starts without a user
    namespace and the child drops to an unprivileged uid of its own (one per
    child, so that ``RLIMIT_NPROC`` holds and nothing of one learner's is
    left to the next under the same uid); otherwise bubblewrap makes the user
    namespace and forbids nested ones.
``"fallback"``
    Without namespaces (a container whose seccomp profile refuses them, as
    Gradescope's most likely does), but as root: the child drops to its own
    unprivileged uid, sets no-new-privs, restricts itself with Landlock (reads
    only the interpreter, the libraries and ``child.py``; writes only its
    working directory) and loads a seccomp filter that also refuses every
    socket family but ``AF_UNIX``; see ``grader/confine.py``. Where Landlock
    is missing, only file permissions keep the reference, the suites and the
    other learners' files from that uid, and :func:`method` says so loudly.
``"none"``
    A plain subprocess with rlimits only, as the grader's own user. Never
    chosen unless asked for (``--sandbox none``, ``GRADER_SANDBOX=none``).

In every mode the child sets its rlimits (CPU, address space, file size,
open files, processes) before it runs anything of the learner's, and, where
the host allows, runs in a cgroup of its own (``grader/cgroups.py``: memory
including memfd and tmpfs, processes, at most one CPU) with the seccomp
filter of ``grader/seccomp.py`` (no foreign ABI, no user namespace, no
keyrings, io_uring, bpf, userfaultfd, perf or ptrace).

**Time.** The limit of one cell or one call counts the CPU time of the
child's processes (its cgroup's, else the sum over its process tree read
from ``/proc``), not the wall clock: a learner who loads the machine (30
busy loops, a fork bomb) slows a correct learner's child down in wall-clock
terms but takes none of its CPU seconds, so the other grade does not change
with the load. We chose this over retrying a timed-out case on a busy
machine because it needs no guess of "busy" and never runs a learner's
function twice. A call that sleeps or blocks uses no CPU, so a wall-clock
backstop (:attr:`Limits.wall`, by default ``3 × timeout + 10`` s) still ends
it. Where no CPU time can be read (not Linux), the limit is the wall clock.
"""

from __future__ import annotations

import atexit
import functools
import itertools
import json
import os
import select
import shutil
import signal
import subprocess
import sys
import sysconfig
import tempfile
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from grader import wire
from grader.cgroups import CGroup
from grader.errors import SubmissionError
from grader.notebook import Cell
from grader.submission import Submission

MODES = ("bubblewrap", "fallback", "none")
CHOICES = ("auto", *MODES)
# Older names of the modes, still accepted in $GRADER_SANDBOX.
ALIASES = {"subprocess": "fallback"}
INSIDE_RUNTIME = "/opt/grader-child"
INSIDE_HOME = "/home/learner"
INSIDE_SITE = "/opt/site-packages"
INSIDE_PYTHON = "/opt/python"
_ENV = {
    "PATH": "/usr/bin:/bin",
    "LANG": "C.UTF-8",
    "OPENBLAS_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "MPLBACKEND": "Agg",
}


@dataclass(frozen=True)
class Limits:
    """What one child may use.

    ``timeout`` is the limit of one cell or one call, in seconds of the
    child's CPU time, and ``wall`` the wall-clock backstop for a call that
    sleeps or blocks (default ``3 × timeout + 10``); both enforced by the
    parent. The rlimits of the child: ``cpu`` seconds of CPU time, ``memory``
    bytes of address space (numpy alone needs about 192 MiB), ``fsize`` bytes
    per file written, ``nofile`` open files, ``nproc`` processes of its uid.
    ``cgroup_memory`` bounds the memory of all its processes together,
    memfd and tmpfs included (default ``memory``), and ``cgroups`` says
    whether to use cgroups at all where the host has them. ``tmpfs`` bounds
    the working directory and ``/tmp`` under bubblewrap, ``max_reply`` one
    answer on the pipe.
    """

    timeout: float = 10.0
    cpu: int = 120
    memory: int = 1 << 30
    fsize: int = 16 << 20
    nofile: int = 256
    nproc: int = 32
    tmpfs: int = 64 << 20
    max_reply: int = 128 << 20
    wall: float | None = None
    cgroup_memory: int | None = None
    cgroups: bool = True

    def rlimits(self) -> dict[str, int]:
        return {
            "cpu": self.cpu,
            "memory": self.memory,
            "fsize": self.fsize,
            "nofile": self.nofile,
            "nproc": self.nproc,
        }

    @property
    def backstop(self) -> float:
        return self.wall if self.wall is not None else 3 * self.timeout + 10


class SandboxError(RuntimeError):
    """The child could not be started at all (a problem of the machine, not the learner)."""


class _Timeout(Exception):
    def __init__(self, waited: bool = False) -> None:
        super().__init__()
        self.waited = waited  # True: the wall-clock backstop, not the CPU time, ran out


class _OutOfBudget(_Timeout):
    """The notebook's whole budget (not this one request's limit) ran out."""


class _Dead(Exception):
    pass


class _TooLarge(Exception):
    pass


class _Garbled(Exception):
    pass


@functools.cache
def runtime_dir() -> Path:
    """A private copy of what the child runs (``child.py``, ``wire.py``, ``confine.py``).

    Also the fallback's seccomp program, ``seccomp.bpf``, where one can be built.
    """
    path = Path(tempfile.mkdtemp(prefix="grader-child-"))
    here = Path(__file__).parent
    for name in ("child.py", "wire.py", "confine.py"):
        shutil.copyfile(here / name, path / name)
        os.chmod(path / name, 0o644)
    from grader import seccomp

    try:
        (path / "seccomp.bpf").write_bytes(seccomp.program("fallback"))
        os.chmod(path / "seccomp.bpf", 0o644)
    except seccomp.SeccompUnavailable:
        pass
    os.chmod(path, 0o755)
    atexit.register(shutil.rmtree, path, ignore_errors=True)
    return path


def _site_paths() -> list[str]:
    """Where numpy (and the rest of the environment's packages) live."""
    import numpy

    paths = [str(Path(numpy.__file__).resolve().parent.parent)]
    purelib = sysconfig.get_paths().get("purelib")
    for extra in (purelib,):
        if extra and Path(extra).is_dir() and str(Path(extra).resolve()) not in paths:
            paths.append(str(Path(extra).resolve()))
    return paths


def _interpreter() -> tuple[str, str]:
    """The real interpreter binary (not a venv's symlink) and the prefix it needs."""
    return os.path.realpath(sys.executable), os.path.realpath(sys.base_prefix)


def _interpreter_parts() -> dict[str, str]:
    """What of the interpreter's prefix the child needs: binary, libpython, standard library."""
    executable, prefix = _interpreter()
    version = f"python{sys.version_info[0]}.{sys.version_info[1]}"
    parts = {"bin": executable, "stdlib": os.path.join(prefix, "lib", version)}
    library = sysconfig.get_config_var("LDLIBRARY") or ""
    libdir = sysconfig.get_config_var("LIBDIR") or os.path.join(prefix, "lib")
    if sysconfig.get_config_var("Py_ENABLE_SHARED") and library:
        shared = os.path.realpath(os.path.join(libdir, library))
        for name in sorted(os.listdir(libdir)) if os.path.isdir(libdir) else []:
            # The binary asks for the soname (libpython3.11.so.1.0), not the .so link.
            if name.startswith(library) and name != library:
                shared = os.path.join(libdir, name)
        if os.path.exists(shared):
            parts["libpython"] = shared
    return parts


def _package_dirs() -> list[str]:
    """Where ``graphics`` and ``grader`` are installed: never visible to the child."""
    import importlib.util

    dirs = []
    for name in ("graphics", "grader"):
        try:
            spec = importlib.util.find_spec(name)
        except (ImportError, ValueError):
            spec = None
        for location in (spec.submodule_search_locations or []) if spec else []:
            dirs.append(os.path.realpath(location))
    return dirs


def _under(path: str, root: str) -> bool:
    return path == root or path.startswith(root.rstrip("/") + "/")


def _others_can_use(path: str) -> bool:
    """Whether a uid with no rights of its own can reach and read ``path``."""
    current = Path(path).resolve()
    try:
        if not current.stat().st_mode & 0o004:
            return False
        return all(parent.stat().st_mode & 0o001 for parent in current.parents)
    except OSError:
        return False


_uids = itertools.count()


def _child_uid() -> int:
    """A uid no one else uses, new for each child: no passwd entry, never 0.

    64 per grading process (pids are unique while alive; a process holds at
    most two children at once, so a uid comes back only after 62 others).
    """
    return 1_000_000 + os.getpid() * 64 + next(_uids) % 64


def _readable_tree(roots: Iterable[str], hidden: Sequence[str]) -> tuple[list[str], list[str]]:
    """Split ``roots`` into what the fallback child may read and what it may only list.

    Landlock grants a right to a whole directory tree; to keep a hidden
    directory inside an allowed one (``graphics`` in a site-packages), the
    directories above it get only the right to list, and each of their other
    entries the right to read.
    """
    read: list[str] = []
    listed: list[str] = []

    def visit(path: str) -> None:
        if any(_under(path, h) for h in hidden):
            return
        if not any(_under(h, path) for h in hidden) or not os.path.isdir(path):
            read.append(path)
            return
        listed.append(path)
        try:
            entries = sorted(os.scandir(path), key=lambda e: e.name)
        except OSError:
            return
        for entry in entries:
            visit(entry.path)

    for root in dict.fromkeys(os.path.realpath(r) for r in roots):
        if os.path.exists(root):
            visit(root)
    return read, listed


def _hidden_paths(hide: Iterable[str]) -> list[str]:
    return list(dict.fromkeys(os.path.realpath(h) for h in [*_package_dirs(), *hide]))


def landlock_abi() -> int:
    """The Landlock ABI of this kernel, 0 where it has none."""
    from grader import confine

    return confine.landlock_abi()


@functools.cache
def _fallback_needs() -> tuple[str | None, bool]:
    """Why the fallback cannot run here (None: it can), and whether it keeps a read capability.

    The child must become an unprivileged uid (so the grader runs as root),
    and that uid must be able to run the interpreter: it can when everything
    is readable by others; else it keeps ``CAP_DAC_READ_SEARCH``, and then
    only with Landlock to decide what it reads.
    """
    from grader import seccomp

    if not sys.platform.startswith("linux"):
        return "the fallback needs Linux", False
    if os.geteuid() != 0:
        return (
            "the grader is not root, so learner code cannot run as a uid of its own",
            False,
        )
    problem = seccomp.available()
    if problem is not None:
        return f"no seccomp filter: {problem}", False
    parts = _interpreter_parts()
    needed = [*parts.values(), str(runtime_dir() / "child.py"), *_site_paths()]
    keep_read = not all(_others_can_use(p) for p in needed)
    if keep_read and not landlock_abi():
        return (
            "an unprivileged uid cannot read this Python "
            f"({parts['bin']}) and the kernel has no Landlock to read it safely",
            False,
        )
    return None, keep_read


def seccomp_program() -> bytes | None:
    """The bubblewrap profile's filter (``grader/seccomp.py``), or None where none can be built."""
    from grader import seccomp

    try:
        return seccomp.program("bubblewrap")
    except seccomp.SeccompUnavailable:
        return None


def bwrap_argv(
    config: dict[str, Any],
    *,
    hide: Iterable[str] = (),
    limits: Limits = Limits(),
    seccomp_fd: int | None = None,
    uid: int | None = None,
) -> list[str]:
    """The bubblewrap command line that starts one child (bubblewrap's arguments inline)."""
    parts = _interpreter_parts()
    root = os.geteuid() == 0
    argv = [
        shutil.which("bwrap") or "bwrap",
        "--unshare-net",
        "--unshare-pid",
        "--unshare-ipc",
        "--unshare-uts",
        "--unshare-cgroup-try",
        "--die-with-parent",
        "--new-session",
        "--hostname",
        "grader",
        "--ro-bind",
        "/usr",
        "/usr",
    ]
    for link in ("bin", "sbin", "lib", "lib32", "lib64", "libx32"):
        if os.path.islink(f"/{link}"):
            argv += ["--symlink", os.readlink(f"/{link}"), f"/{link}"]
    argv += [
        "--proc",
        "/proc",
        "--dev",
        "/dev",
        "--perms",
        "1777",
        "--size",
        str(limits.tmpfs),
        "--tmpfs",
        "/tmp",
    ]
    # Only the interpreter's binary, libpython and standard library come in, under
    # /opt/python (Python finds its prefix from where its binary is), unless they are
    # under /usr already; the package directories appear under /opt/site-packages.
    binds: list[tuple[str, str]] = []
    executable = parts["bin"]
    env: dict[str, str] = {}
    if not _under(executable, "/usr"):
        version = os.path.basename(parts["stdlib"])
        executable = f"{INSIDE_PYTHON}/bin/{version}"
        binds.append((parts["bin"], executable))
        binds.append((parts["stdlib"], f"{INSIDE_PYTHON}/lib/{version}"))
        if "libpython" in parts:
            name = os.path.basename(parts["libpython"])
            binds.append((parts["libpython"], f"{INSIDE_PYTHON}/lib/{name}"))
            env["LD_LIBRARY_PATH"] = f"{INSIDE_PYTHON}/lib"
    inside_paths = []
    host_paths = [os.path.realpath(p) for p in config["paths"]]
    for number, path in enumerate(config["paths"]):
        inside = f"{INSIDE_SITE}/{number}"
        binds.append((path, inside))
        inside_paths.append(inside)
    config = {**config, "paths": inside_paths}
    made = {"/"}
    for _, path in [*binds, ("", INSIDE_RUNTIME), ("", INSIDE_HOME), ("", "/etc/ld.so.cache")]:
        # bubblewrap would make missing parents mode 0700, unreadable to the child's uid.
        for parent in list(Path(path).parents)[::-1][1:]:
            if str(parent) not in made and not _under(str(parent), "/usr"):
                argv += ["--perms", "0755", "--dir", str(parent)]
                made.add(str(parent))
    for source, inside in binds:
        argv += ["--ro-bind", source, inside]
    argv += ["--ro-bind-try", "/etc/ld.so.cache", "/etc/ld.so.cache"]
    argv += ["--ro-bind", str(runtime_dir()), INSIDE_RUNTIME]
    # The base interpreter's own site-packages is not the environment's: masked too.
    base_site = [
        os.path.join(parts["stdlib"], d)
        for d in ("site-packages", "dist-packages")
        if os.path.realpath(os.path.join(parts["stdlib"], d)) not in host_paths
    ]
    for hidden in _hidden_paths([*hide, *base_site]):
        if not os.path.isdir(hidden):
            continue
        for source, inside in [*binds, ("/usr", "/usr")]:
            if _under(hidden, source) and os.path.isdir(source):
                masked = inside + hidden[len(source) :]
                argv += ["--tmpfs", masked, "--remount-ro", masked]
    argv += [
        "--perms",
        "0777",
        "--size",
        str(limits.tmpfs),
        "--tmpfs",
        INSIDE_HOME,
        "--chdir",
        INSIDE_HOME,
        "--remount-ro",
        "/",
        "--clearenv",
    ]
    for key, value in {**_ENV, **env, "HOME": INSIDE_HOME, "TMPDIR": "/tmp"}.items():
        argv += ["--setenv", key, value]
    command = [executable, "-I", "-S", f"{INSIDE_RUNTIME}/child.py", json.dumps(config)]
    if seccomp_fd is not None:
        argv += ["--seccomp", str(seccomp_fd)]
    if root:
        uid_text = str(uid if uid is not None else _child_uid())
        argv += ["--cap-drop", "ALL"]
        for cap in ("CAP_SETUID", "CAP_SETGID", "CAP_SETPCAP"):
            argv += ["--cap-add", cap]
        setpriv = shutil.which("setpriv") or "/usr/bin/setpriv"
        command = [
            setpriv,
            f"--reuid={uid_text}",
            f"--regid={uid_text}",
            "--clear-groups",
            "--inh-caps=-all",
            "--bounding-set=-all",
            "--no-new-privs",
            "--",
            *command,
        ]
    else:
        argv += ["--unshare-user", "--disable-userns"]
    return [*argv, "--", *command]


def fallback_config(
    uid: int, workdir: str, *, hide: Iterable[str] = (), keep_read: bool = False
) -> dict[str, Any]:
    """What ``confine.apply`` does for one fallback child (see ``grader/confine.py``)."""
    parts = _interpreter_parts()
    hidden = _hidden_paths(hide)
    runtime = str(runtime_dir())
    roots = [
        *parts.values(),
        *_site_paths(),
        runtime,
        "/usr",
        "/lib",
        "/lib64",
        "/bin",
        "/etc/ld.so.cache",
        "/etc/localtime",
        "/dev/null",
        "/dev/zero",
        "/dev/urandom",
        "/sys/devices/system/cpu",
    ]
    config: dict[str, Any] = {"uid": uid, "gid": uid, "keep_read": keep_read}
    abi = landlock_abi()
    if abi:
        read, listed = _readable_tree(roots, hidden)
        config["landlock"] = {
            "abi": abi,
            "read": read,
            "list": listed,
            "write": [workdir, "/dev/null"],
        }
    seccomp_file = Path(runtime) / "seccomp.bpf"
    config["seccomp"] = str(seccomp_file) if seccomp_file.exists() else None
    return config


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


class _Deadline:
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
        """Seconds to wait before asking again; raises ``_Timeout`` once time is up."""
        now = time.monotonic()
        if now >= self.end:
            raise _OutOfBudget
        return min(self._wait(now), self.end - now)

    def _wait(self, now: float) -> float:
        elapsed = now - self.start
        if elapsed >= self.backstop:
            raise _Timeout(waited=self._cpu0 is not None)
        if elapsed < self.limit:
            # CPU time grows no faster than the wall clock for one CPU (the cgroup's quota).
            return min(self.limit - elapsed, self.backstop - elapsed)
        used = self._cpu() if self._cpu0 is not None else None
        if used is None:
            raise _Timeout
        used -= self._cpu0
        if used >= self.limit:
            raise _Timeout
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
        limits: Limits = Limits(),
        keep_read: bool = False,
    ) -> None:
        if method not in MODES:
            raise ValueError(f"method must be one of {', '.join(MODES)}; got {method!r}")
        self.method = method
        self.limits = limits
        self.workdir: str | None = None
        self.uid: int | None = None
        self.walls: list[str] = []
        self.missing: dict[str, str] = {}
        config: dict[str, Any] = {"paths": _site_paths(), "limits": limits.rlimits()}
        pass_fds: list[int] = []
        closing: list[Any] = []
        root = os.geteuid() == 0
        if method == "bubblewrap":
            program = seccomp_program()
            if program is not None:
                # bubblewrap reads the filter from a file descriptor it inherits.
                filter_file = tempfile.TemporaryFile()
                filter_file.write(program)
                filter_file.seek(0)
                pass_fds.append(filter_file.fileno())
                closing.append(filter_file)
            else:
                self.missing["seccomp"] = "no filter can be built here"
            self.uid = _child_uid() if root else None
            argv = bwrap_argv(
                config,
                hide=hide,
                limits=limits,
                seccomp_fd=pass_fds[0] if pass_fds else None,
                uid=self.uid,
            )
            # bubblewrap takes its options from a pipe, so that its pid 1 inside the
            # sandbox shows no host path in /proc/1/cmdline (the command itself names
            # only paths inside).
            split = argv.index("--")
            options, command = argv[1:split], argv[split:]
            read_end, write_end = os.pipe()
            os.write(write_end, b"".join(a.encode() + b"\0" for a in options))
            os.close(write_end)
            pass_fds.append(read_end)
            closing.append(read_end)
            argv = [argv[0], "--args", str(read_end), *command]
            self.walls += ["namespaces", "uid" if root else "user namespace"]
            if program is not None:
                self.walls.append("seccomp")
            env = dict(_ENV)
            cwd = "/"
        else:
            self.workdir = tempfile.mkdtemp(prefix="grader-work-")
            config["cwd"] = self.workdir
            if method == "fallback":
                self.uid = _child_uid()
                os.chown(self.workdir, self.uid, self.uid)
                os.chmod(self.workdir, 0o700)
                config["confine"] = fallback_config(
                    self.uid, self.workdir, hide=hide, keep_read=keep_read
                )
                if "landlock" not in config["confine"]:
                    self.missing["landlock"] = "the kernel has no Landlock"
            argv = [
                _interpreter()[0],
                "-I",
                "-S",
                str(runtime_dir() / "child.py"),
                json.dumps(config),
            ]
            env = {**_ENV, "HOME": self.workdir, "TMPDIR": self.workdir}
            cwd = self.workdir
        self.cgroup: CGroup | None = None
        if limits.cgroups and root and sys.platform.startswith("linux"):
            self.cgroup = CGroup.create(
                memory=limits.cgroup_memory or limits.memory, pids=limits.nproc + 8
            )
            self.missing.update({f"cgroup {k}": v for k, v in self.cgroup.missing.items()})
            argv = self.cgroup.wrap(argv)
        elif limits.cgroups:
            self.missing["cgroups"] = "only root makes cgroups here"
        self.stderr = tempfile.TemporaryFile()
        try:
            self.proc = subprocess.Popen(
                argv,
                stdin=subprocess.PIPE,
                stdout=subprocess.PIPE,
                stderr=self.stderr,
                cwd=cwd,
                env=env,
                start_new_session=True,
                close_fds=True,
                pass_fds=tuple(pass_fds),
            )
        except BaseException:
            self._drop_cgroup()
            raise
        finally:
            for item in closing:
                os.close(item) if isinstance(item, int) else item.close()
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self._in = self.proc.stdin.fileno()
        self._out = self.proc.stdout.fileno()
        os.set_blocking(self._in, False)
        os.set_blocking(self._out, False)
        self._buffer = bytearray()
        self._next_id = 0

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

    def deadline(self, limit: float | None = None) -> _Deadline:
        """A deadline of ``limit`` CPU seconds (default the timeout) for one request."""
        limit = self.limits.timeout if limit is None else limit
        return _Deadline(limit, self.limits.backstop, self.cpu_seconds)

    def ready(self, deadline: _Deadline) -> None:
        """Wait for the child's first message; it lists the walls the child put up itself."""
        reply = self.receive(deadline)
        if not isinstance(reply, dict) or reply.get("ready") is not True:
            raise _Garbled
        walls = reply.get("walls", [])
        if not isinstance(walls, list) or not all(isinstance(w, str) for w in walls):
            raise _Garbled
        # The child's report is trusted: it was sent before any learner code ran.
        self.walls += [w for w in walls if w not in self.walls]
        if self.cgroup is not None:
            self.walls += [f"cgroup {w}" for w in self.cgroup.held]
        self.walls.append("rlimits")
        self.walls.append(
            "cpu-time limit" if self.cpu_seconds() is not None else "wall-clock limit"
        )

    def request(self, message: dict[str, Any], deadline: _Deadline) -> dict[str, Any]:
        """Send one request and return its reply (without ``id``); stale replies are dropped."""
        self._next_id += 1
        self.send({**message, "id": self._next_id}, deadline)
        while True:
            reply = self.receive(deadline)
            if not isinstance(reply, dict):
                raise _Garbled
            if reply.get("id") == self._next_id:
                del reply["id"]
                return reply

    def send(self, message: dict[str, Any], deadline: _Deadline) -> None:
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
                raise _Dead from exc

    def receive(self, deadline: _Deadline) -> Any:
        while True:
            end = self._buffer.find(b"\n")
            if end >= 0:
                line = bytes(self._buffer[:end])
                del self._buffer[: end + 1]
                try:
                    return wire.loads(line)
                except wire.WireError as exc:
                    raise _Garbled from exc
            if len(self._buffer) > self.limits.max_reply:
                raise _TooLarge
            readable, _, _ = select.select([self._out], [], [], deadline.wait())
            if not readable:
                continue
            try:
                chunk = os.read(self._out, 1 << 20)
            except BlockingIOError:
                continue
            if not chunk:
                raise _Dead
            self._buffer += chunk

    def alive(self) -> bool:
        return self.proc.poll() is None

    def kill(self) -> None:
        """Kill the child and everything it started; idempotent."""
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
        if self.method == "fallback" and self.uid is not None:
            # Without a pid namespace, a process that left the session is found by its uid.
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
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            pass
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


@functools.cache
def _probe(method: str) -> tuple[str | None, tuple[str, ...]]:
    """Whether ``method`` starts a working child here: (None, its walls) or (why not, ())."""
    if method == "bubblewrap" and (
        shutil.which("bwrap") is None or not sys.platform.startswith("linux")
    ):
        return "bubblewrap (bwrap) is not installed", ()
    keep_read = False
    if method == "fallback":
        problem, keep_read = _fallback_needs()
        if problem is not None:
            return problem, ()
    try:
        child = ChildProcess(method, limits=Limits(timeout=60), keep_read=keep_read)
    except OSError as exc:
        return f"{method} could not start: {exc}", ()
    try:
        child.ready(_Deadline(60, 60))
        return None, tuple(child.walls)
    except (_Dead, _Timeout, _Garbled, _TooLarge):
        return (
            f"{method} could not start a child: {child.stderr_text() or child.exit_description()}",
            (),
        )
    finally:
        child.kill()


_warned: set[str] = set()


def _warn(text: str) -> None:
    if text not in _warned:
        _warned.add(text)
        print(f"grader: WARNING: {text}", file=sys.stderr)


def normalize(choice: str | None) -> str:
    """The mode asked for: ``choice``, else ``$GRADER_SANDBOX``, else ``"auto"``.

    Raises
    ------
    ValueError
        If it names no mode.
    """
    wanted = choice if choice is not None else os.environ.get("GRADER_SANDBOX", "")
    wanted = wanted.strip().lower() or "auto"
    wanted = ALIASES.get(wanted, wanted)
    if wanted not in CHOICES:
        raise ValueError(
            f"sandbox must be one of {', '.join(CHOICES)} (GRADER_SANDBOX too); got {wanted!r}"
        )
    return wanted


@functools.cache
def method(choice: str | None = None) -> str:
    """The mode to grade in: ``"bubblewrap"``, ``"fallback"`` or ``"none"``.

    ``choice`` (or ``$GRADER_SANDBOX``) is ``"auto"`` (the default: bubblewrap
    where it works, else the fallback), a mode, or ``"subprocess"`` (the
    fallback's old name). Every mode but bubblewrap prints a warning on
    stderr saying which walls the learner's code gets.

    Raises
    ------
    SandboxError
        If the mode asked for cannot run here; for ``"auto"``, when neither
        bubblewrap nor the fallback can (then only ``"none"`` is left, and it
        must be asked for).
    """
    wanted = normalize(choice)
    if wanted == "none":
        _warn(
            "--sandbox none: learner code runs in a plain subprocess with rlimits only, as "
            f"uid {os.geteuid()}: it can read every file you can and use the network"
        )
        return "none"
    problems = []
    if wanted in ("auto", "bubblewrap"):
        problem, _ = _probe("bubblewrap")
        if problem is None:
            return "bubblewrap"
        if wanted == "bubblewrap":
            raise SandboxError(problem)
        problems.append(problem)
    problem, walls = _probe("fallback")
    if problem is not None:
        raise SandboxError(
            "; ".join([*problems, f"the fallback cannot run: {problem}"])
            + ". Install bubblewrap, grade as root, or pass --sandbox none to run learner "
            "code in a plain subprocess anyway (no wall but rlimits)"
        )
    why = f"{problems[0]}; " if problems else ""
    _warn(
        f"{why}learner code runs in the fallback sandbox without namespaces, behind: "
        + ", ".join(walls)
    )
    if not any(w.startswith("landlock") for w in walls):
        _warn(
            "THE KERNEL HAS NO LANDLOCK: only file permissions keep the reference, the "
            "suites, solutions/ and other learners' notebooks from the child's uid; make "
            "them unreadable to others (chmod -R o-rwx) before grading"
        )
    return "fallback"


def walls_of(mode: str) -> tuple[str, ...]:
    """The walls a child of ``mode`` gets here (as probed; empty for ``"none"``)."""
    if mode == "none":
        return ("rlimits",)
    problem, walls = _probe(mode)
    return () if problem is not None else walls


def _cell_warning(number: int, error: dict[str, Any]) -> str:
    line = error.get("line")
    where = f"cell {number}" + (f", line {line}" if isinstance(line, int) else "")
    message = str(error.get("message", ""))[:300]
    if error.get("exc_type") == "SystemExit":
        return f"{where}: called exit ({message}); the cells after it were still run"
    return f"{where} raised {message}"


class SandboxSubmission(Submission):
    """The ``submission`` fixture over a sandboxed child running the notebook's cells.

    The child starts at the first call; a call that times out kills it, fails
    the rest of that question's cases at once, and the next question gets a
    fresh child (cells re-run). A cell that hangs or kills the child is
    skipped from then on, with a warning. ``deadline`` (a ``time.monotonic()``
    time) ends the notebook's whole budget: past it, every call fails at once.
    """

    def __init__(
        self,
        cells: Sequence[Cell],
        *,
        limits: Limits = Limits(),
        hide: Sequence[str] = (),
        sandbox: str | None = None,
        prestart: bool = True,
        deadline: float | None = None,
    ) -> None:
        super().__init__()
        self._end = float("inf") if deadline is None else deadline
        self._budget_text: str | None = None
        self.sandbox = ALIASES.get(sandbox, sandbox) if sandbox else method()
        if self.sandbox not in MODES:
            raise ValueError(f"sandbox must be one of {', '.join(MODES)}; got {self.sandbox!r}")
        self._keep_read = self.sandbox == "fallback" and _fallback_needs()[1]
        # What the first child reports; until then, what a probe child here got.
        self.walls: tuple[str, ...] = ()
        self.missing: dict[str, str] = {}
        self._cells = list(cells)
        self._limits = limits
        self._hide = list(hide)
        self._child: ChildProcess | None = None
        self._skip: set[int] = set()
        self._warned: set[int] = set()
        self._timed_out: tuple[str | None, str] | None = None
        self._starts = 0
        self.sandbox_error: str | None = None
        # Started now so that its interpreter and numpy load while pytest collects.
        self._spare: ChildProcess | None = self._new_child() if prestart else None

    def _new_child(self) -> ChildProcess:
        return ChildProcess(
            self.sandbox, hide=self._hide, limits=self._limits, keep_read=self._keep_read
        )

    # -- child lifecycle ---------------------------------------------------

    def _start(self) -> ChildProcess:
        while True:
            self._starts += 1
            if self._starts > len(self._cells) + 50:
                raise SubmissionError("crashed", "the notebook's process kept dying; gave up")
            child, self._spare = self._spare, None
            if child is None:
                child = self._new_child()
            try:
                wait = max(60.0, self._limits.timeout)
                child.ready(_Deadline(wait, wait, end=self._end))
            except _OutOfBudget:
                child.kill()
                raise SubmissionError("timeout", self._out_of_budget()) from None
            except (_Dead, _Timeout, _Garbled, _TooLarge):
                text = child.stderr_text() or child.exit_description()
                child.kill()
                raise SandboxError(f"the sandbox could not start: {text}") from None
            if not self.walls:
                self.walls, self.missing = tuple(child.walls), dict(child.missing)
            if self._run_cells(child):
                return child

    def _run_cells(self, child: ChildProcess) -> bool:
        """Run the cells in ``child``; False when one killed it (it is skipped next time)."""
        timeout = self._limits.timeout
        for cell in self._cells:
            if cell.number in self._skip:
                continue
            try:
                reply = child.request(
                    {"op": "cell", "number": cell.number, "source": cell.source},
                    self._deadline(child),
                )
            except _OutOfBudget:
                child.kill()
                raise SubmissionError("timeout", self._out_of_budget()) from None
            except _Timeout as exc:
                child.kill()
                limit = (
                    f"{self._limits.backstop:g} s of waiting" if exc.waited else f"{timeout:g} s"
                )
                self._skip_cell(cell, f"did not finish within {limit}")
                return False
            except (_Dead, _Garbled, _TooLarge) as exc:
                how = (
                    child.exit_description()
                    if isinstance(exc, _Dead)
                    else "broke the grader's pipe"
                )
                child.kill()
                self._skip_cell(cell, f"ended the notebook's process (it {how})")
                return False
            error = reply.get("error")
            if isinstance(error, dict) and cell.number not in self._warned:
                self._warned.add(cell.number)
                self.warnings.append(_cell_warning(cell.number, error))
        return True

    def _skip_cell(self, cell: Cell, why: str) -> None:
        self._skip.add(cell.number)
        self._warned.add(cell.number)
        self.warnings.append(f"cell {cell.number} {why}; it was skipped and the notebook re-run")

    # -- calls -------------------------------------------------------------

    def _deadline(self, child: ChildProcess) -> _Deadline:
        deadline = child.deadline()
        deadline.end = self._end
        return deadline

    def _out_of_budget(self) -> str:
        """The message of every call once the notebook's budget is spent (warned once)."""
        if self._budget_text is None:
            self._budget_text = (
                "the notebook used up its time budget; this and all later cases were not run"
            )
            self.warnings.append(self._budget_text)
        return self._budget_text

    def _call(self, name: str, args: tuple[Any, ...], kwargs: dict[str, Any]) -> Any:
        if self._budget_text is not None or time.monotonic() >= self._end:
            self._drop_child()
            raise SubmissionError("timeout", self._out_of_budget())
        if self._timed_out is not None and self._timed_out[0] == self._question:
            raise SubmissionError("timeout", self._timed_out[1])
        try:
            message = {
                "op": "call",
                "name": name,
                "args": wire.encode(list(args)),
                "kwargs": wire.encode(dict(kwargs)),
            }
        except wire.UnsupportedValue as exc:
            raise TypeError(
                f"the suite passed {exc} to {name}; only plain data can be sent"
            ) from None
        if self.sandbox_error:
            raise SubmissionError("crashed", self.sandbox_error)
        if self._child is None or not self._child.alive():
            self._drop_child()
            try:
                self._child = self._start()
            except SandboxError as exc:
                self.sandbox_error = str(exc)
                raise SubmissionError("crashed", self.sandbox_error) from None
        child = self._child
        timeout = self._limits.timeout
        try:
            reply = child.request(message, self._deadline(child))
        except _OutOfBudget:
            self._drop_child()
            raise SubmissionError("timeout", self._out_of_budget()) from None
        except _Timeout as exc:
            self._drop_child()
            text = (
                f"{name} timed out after {self._limits.backstop:g} s of waiting (not computing)"
                if exc.waited
                else f"{name} timed out after {timeout:g} s"
            )
            self._timed_out = (self._question, text)
            self.warnings.append(f"question {self._question}: {text}; its other cases were not run")
            raise SubmissionError("timeout", text) from None
        except _TooLarge:
            self._drop_child()
            raise SubmissionError(
                "unsupported",
                f"{name} returned an answer over {self._limits.max_reply >> 20} MiB",
            ) from None
        except (_Dead, _Garbled) as exc:
            how = child.exit_description() if isinstance(exc, _Dead) else "broke the grader's pipe"
            self._drop_child()
            raise SubmissionError(
                "crashed", f"the notebook's process died while running {name} (it {how})"
            ) from None
        printed = reply.pop("output", None)
        if isinstance(printed, str) and self._calls:
            self._calls[-1].output = printed[:4000]
        if len(reply) != 1:
            self._drop_child()
            raise SubmissionError(
                "crashed", f"the notebook's process sent a malformed reply to {name}"
            )
        if "error" in reply:
            raise SubmissionError.from_dict(reply["error"])
        if "ok" not in reply:
            self._drop_child()
            raise SubmissionError(
                "crashed", f"the notebook's process sent a malformed reply to {name}"
            )
        try:
            return wire.decode(reply["ok"])
        except (wire.WireError, RecursionError, ValueError, TypeError) as exc:
            raise SubmissionError("unsupported", f"{name} returned malformed data: {exc}") from None

    def _drop_child(self) -> None:
        if self._child is not None:
            self._child.kill()
            self._child = None

    def close(self) -> None:
        self._drop_child()
        if self._spare is not None:
            self._spare.kill()
            self._spare = None
