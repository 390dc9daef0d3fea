"""Starting the learner's child process: bubblewrap when it works, else a plain subprocess.

Under bubblewrap the child sees a read-only ``/usr``, the interpreter and the
site-packages that hold numpy (with ``graphics`` and ``grader`` masked where
they are installed there), a private ``/tmp`` and a private working directory
(both small tmpfs), a fresh ``/proc`` and ``/dev``; nothing else of the
machine: not the project, the solutions, the other submissions or the output
directory. It has no network and its own pid, ipc and uts namespaces, and dies
with its parent. When the grader runs as root it starts bubblewrap without a
user namespace and drops to an unprivileged uid of its own (so that
``RLIMIT_NPROC`` holds), with a seccomp filter that refuses the child a user
namespace of its own; otherwise bubblewrap makes the user namespace and
forbids nested ones. In its own pid namespace it sees none of the host's
processes and can signal none of them.

Where bubblewrap is missing or cannot run (a laptop, macOS, a container
without namespaces), the child is a plain subprocess in a temporary
directory with the same rlimits; :func:`method` says which, and the first
fallback in a process prints one warning.

The child sets its own rlimits (CPU, address space, file size, open files,
processes) before it runs anything of the learner's; the parent enforces the
wall-clock limit of every cell and call, and kills the child when it is
exceeded.
"""

from __future__ import annotations

import atexit
import functools
import json
import os
import select
import shutil
import signal
import struct
import subprocess
import sys
import sysconfig
import tempfile
import time
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from grader import wire
from grader.errors import SubmissionError
from grader.notebook import Cell
from grader.submission import Submission

INSIDE_RUNTIME = "/opt/grader-child"
INSIDE_HOME = "/home/learner"
INSIDE_SITE = "/opt/site-packages"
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

    ``timeout`` is the wall-clock limit of one cell or one call, in seconds,
    enforced by the parent; the others are rlimits of the child: ``cpu``
    seconds of CPU time, ``memory`` bytes of address space (numpy alone needs
    about 192 MiB), ``fsize`` bytes per file written, ``nofile`` open files,
    ``nproc`` processes of its uid. ``tmpfs`` bounds the working directory
    and ``/tmp`` under bubblewrap, ``max_reply`` one answer on the pipe.
    """

    timeout: float = 10.0
    cpu: int = 120
    memory: int = 1 << 30
    fsize: int = 16 << 20
    nofile: int = 256
    nproc: int = 32
    tmpfs: int = 64 << 20
    max_reply: int = 128 << 20

    def rlimits(self) -> dict[str, int]:
        data = asdict(self)
        return {k: data[k] for k in ("cpu", "memory", "fsize", "nofile", "nproc")}


class SandboxError(RuntimeError):
    """The child could not be started at all (a problem of the machine, not the learner)."""


class _Timeout(Exception):
    pass


class _Dead(Exception):
    pass


class _TooLarge(Exception):
    pass


class _Garbled(Exception):
    pass


@functools.cache
def runtime_dir() -> Path:
    """A private copy of ``child.py`` and ``wire.py``: all the child gets of the grader."""
    path = Path(tempfile.mkdtemp(prefix="grader-child-"))
    here = Path(__file__).parent
    for name in ("child.py", "wire.py"):
        shutil.copyfile(here / name, path / name)
        os.chmod(path / name, 0o644)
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


@functools.cache
def _can_drop_root(paths: tuple[str, ...] | list[str] = ()) -> bool:
    """Root can run the fallback child as an unprivileged uid when that uid can read Python."""
    if os.geteuid() != 0:
        return False
    needed = [_interpreter()[0], str(runtime_dir() / "child.py"), *paths]
    return all(_others_can_use(p) for p in needed)


def _child_uid() -> int:
    """A uid no one else uses: one per grading process (pids are unique while alive)."""
    return 1_000_000 + os.getpid()


def seccomp_program() -> bytes | None:
    """A classic-BPF seccomp filter refusing new user namespaces (x86-64 only, else None).

    Run by root without a user namespace of its own, the child could otherwise
    make one (``unshare -Ur``) and be root inside it. ``unshare`` and ``clone``
    with ``CLONE_NEWUSER`` fail with EPERM; ``clone3``, whose flags a filter
    cannot read, fails with ENOSYS, so that the C library falls back to
    ``clone``; x32 system calls fail. Everything else is allowed.
    """
    import platform

    if platform.machine() != "x86_64":
        return None
    ld, jeq, jge, jset, ret = 0x20, 0x15, 0x35, 0x45, 0x06
    allow, eperm, enosys = 0x7FFF0000, 0x00050000 | 1, 0x00050000 | 38
    program = [
        (ld, 0, 0, 4),  # 0: architecture
        (jeq, 0, 5, 0xC000003E),  # 1: not x86-64 -> 7 allow (never installed there)
        (ld, 0, 0, 0),  # 2: system call number
        (jge, 7, 0, 0x40000000),  # 3: x32 -> 11 EPERM
        (jeq, 3, 0, 272),  # 4: unshare -> 8
        (jeq, 2, 0, 56),  # 5: clone -> 8
        (jeq, 5, 0, 435),  # 6: clone3 -> 12 ENOSYS
        (ret, 0, 0, allow),  # 7
        (ld, 0, 0, 16),  # 8: low half of the first argument, the flags
        (jset, 1, 0, 0x10000000),  # 9: CLONE_NEWUSER -> 11
        (ret, 0, 0, allow),  # 10
        (ret, 0, 0, eperm),  # 11
        (ret, 0, 0, enosys),  # 12
    ]
    return b"".join(struct.pack("<HBBI", *instruction) for instruction in program)


def bwrap_argv(
    config: dict[str, Any],
    *,
    hide: Iterable[str] = (),
    limits: Limits = Limits(),
    seccomp_fd: int | None = None,
) -> list[str]:
    """The bubblewrap command line that starts one child."""
    executable, prefix = _interpreter()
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
    # The interpreter stays where it was built (its libpython is found by absolute
    # path); the package directories appear under /opt, so the child learns nothing
    # of the host's layout beyond the interpreter's prefix.
    binds: list[tuple[str, str]] = [] if _under(prefix, "/usr") else [(prefix, prefix)]
    inside_paths = []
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
    for hidden in dict.fromkeys(os.path.realpath(h) for h in [*_package_dirs(), *hide]):
        if not os.path.isdir(hidden):
            continue
        for source, inside in [*binds, ("/usr", "/usr")]:
            if _under(hidden, source):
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
    for key, value in {**_ENV, "HOME": INSIDE_HOME, "TMPDIR": "/tmp"}.items():
        argv += ["--setenv", key, value]
    command = [executable, "-I", "-S", f"{INSIDE_RUNTIME}/child.py", json.dumps(config)]
    if seccomp_fd is not None:
        argv += ["--seccomp", str(seccomp_fd)]
    if root:
        uid = str(_child_uid())
        argv += ["--cap-drop", "ALL"]
        for cap in ("CAP_SETUID", "CAP_SETGID", "CAP_SETPCAP"):
            argv += ["--cap-add", cap]
        setpriv = shutil.which("setpriv") or "/usr/bin/setpriv"
        command = [
            setpriv,
            f"--reuid={uid}",
            f"--regid={uid}",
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


class ChildProcess:
    """One running child and its two pipes, read and written against deadlines."""

    def __init__(self, method: str, *, hide: Sequence[str] = (), limits: Limits = Limits()) -> None:
        self.method = method
        self.limits = limits
        self.workdir: str | None = None
        config: dict[str, Any] = {"paths": _site_paths(), "limits": limits.rlimits()}
        pass_fds: tuple[int, ...] = ()
        self._seccomp = None
        if method == "bubblewrap":
            program = seccomp_program() if os.geteuid() == 0 else None
            if program is not None:
                # bubblewrap reads the filter from a file descriptor it inherits.
                self._seccomp = tempfile.TemporaryFile()
                self._seccomp.write(program)
                self._seccomp.seek(0)
                pass_fds = (self._seccomp.fileno(),)
            argv = bwrap_argv(
                config, hide=hide, limits=limits, seccomp_fd=pass_fds[0] if pass_fds else None
            )
            env = dict(_ENV)
            cwd = "/"
        else:
            self.workdir = tempfile.mkdtemp(prefix="grader-work-")
            config["cwd"] = self.workdir
            argv = [
                _interpreter()[0],
                "-I",
                "-S",
                str(runtime_dir() / "child.py"),
                json.dumps(config),
            ]
            env = {**_ENV, "HOME": self.workdir, "TMPDIR": self.workdir}
            cwd = self.workdir
        user: dict[str, Any] = {}
        if method == "subprocess" and _can_drop_root(tuple(config["paths"])):
            # Without bubblewrap, root still need not run learner code as root.
            uid = _child_uid()
            os.chown(self.workdir, uid, uid)
            user = {"user": uid, "group": uid, "extra_groups": []}
        self.stderr = tempfile.TemporaryFile()
        self.proc = subprocess.Popen(
            argv,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=self.stderr,
            cwd=cwd,
            env=env,
            start_new_session=True,
            close_fds=True,
            pass_fds=pass_fds,
            **user,
        )
        if self._seccomp is not None:
            self._seccomp.close()
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self._in = self.proc.stdin.fileno()
        self._out = self.proc.stdout.fileno()
        os.set_blocking(self._in, False)
        os.set_blocking(self._out, False)
        self._buffer = bytearray()
        self._next_id = 0

    def request(self, message: dict[str, Any], deadline: float) -> dict[str, Any]:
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

    def send(self, message: dict[str, Any], deadline: float) -> None:
        view = memoryview((wire.dumps(message) + "\n").encode("utf-8"))
        while view:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise _Timeout
            _, writable, _ = select.select([], [self._in], [], remaining)
            if not writable:
                continue
            try:
                view = view[os.write(self._in, view) :]
            except BlockingIOError:
                continue
            except (BrokenPipeError, OSError) as exc:
                raise _Dead from exc

    def receive(self, deadline: float) -> Any:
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
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise _Timeout
            readable, _, _ = select.select([self._out], [], [], remaining)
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
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            pass
        for pipe in (self.proc.stdin, self.proc.stdout):
            try:
                pipe.close()
            except (OSError, AttributeError):
                pass
        self.stderr.close()
        if self.workdir:
            shutil.rmtree(self.workdir, ignore_errors=True)
            self.workdir = None

    def exit_description(self) -> str:
        """Why the child ended, in words: a signal, a limit, an exit status."""
        try:
            code = self.proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            return "stopped answering"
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
def _probe(method: str) -> str | None:
    """None when ``method`` can start a working child here, else why not."""
    if method == "bubblewrap" and (
        shutil.which("bwrap") is None or not sys.platform.startswith("linux")
    ):
        return "bubblewrap (bwrap) is not installed"
    try:
        child = ChildProcess(method, limits=Limits(timeout=60))
    except OSError as exc:
        return f"{method} could not start: {exc}"
    try:
        reply = child.receive(time.monotonic() + 60)
        return None if reply == {"ready": True} else f"unexpected first reply {reply!r}"
    except (_Dead, _Timeout, _Garbled, _TooLarge):
        return (
            f"{method} could not start a child: {child.stderr_text() or child.exit_description()}"
        )
    finally:
        child.kill()


@functools.cache
def method() -> str:
    """``"bubblewrap"`` where it works here, else ``"subprocess"`` (with one warning).

    ``$GRADER_SANDBOX`` set to ``subprocess`` or ``bubblewrap`` forces one.
    """
    wanted = os.environ.get("GRADER_SANDBOX", "").strip().lower()
    if wanted == "subprocess":
        return "subprocess"
    problem = _probe("bubblewrap")
    if problem is None:
        return "bubblewrap"
    if wanted == "bubblewrap":
        raise SandboxError(problem)
    as_root = os.geteuid() == 0 and not _can_drop_root(tuple(_site_paths()))
    print(
        f"grader: warning: {problem}; learner code runs in a plain subprocess with rlimits "
        "only (no hidden files, no network isolation)"
        + (
            "; and AS ROOT, because no unprivileged uid can read this Python: "
            "do not grade untrusted notebooks like this"
            if as_root
            else ""
        ),
        file=sys.stderr,
    )
    return "subprocess"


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
    skipped from then on, with a warning.
    """

    def __init__(
        self,
        cells: Sequence[Cell],
        *,
        limits: Limits = Limits(),
        hide: Sequence[str] = (),
        sandbox: str | None = None,
        prestart: bool = True,
    ) -> None:
        super().__init__()
        self.sandbox = sandbox or method()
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
        self._spare: ChildProcess | None = (
            ChildProcess(self.sandbox, hide=self._hide, limits=self._limits) if prestart else None
        )

    # -- child lifecycle ---------------------------------------------------

    def _start(self) -> ChildProcess:
        while True:
            self._starts += 1
            if self._starts > len(self._cells) + 50:
                raise SubmissionError("crashed", "the notebook's process kept dying; gave up")
            child, self._spare = self._spare, None
            if child is None:
                child = ChildProcess(self.sandbox, hide=self._hide, limits=self._limits)
            try:
                if child.receive(time.monotonic() + max(60.0, self._limits.timeout)) != {
                    "ready": True
                }:
                    raise _Garbled
            except (_Dead, _Timeout, _Garbled, _TooLarge):
                text = child.stderr_text() or child.exit_description()
                child.kill()
                raise SandboxError(f"the sandbox could not start: {text}") from None
            if self._run_cells(child):
                return child

    def _run_cells(self, child: ChildProcess) -> bool:
        """Run the cells in ``child``; False when one killed it (it is skipped next time)."""
        timeout = self._limits.timeout
        for cell in self._cells:
            if cell.number in self._skip:
                continue
            deadline = time.monotonic() + timeout
            try:
                reply = child.request(
                    {"op": "cell", "number": cell.number, "source": cell.source}, deadline
                )
            except _Timeout:
                child.kill()
                self._skip_cell(cell, f"did not finish within {timeout:g} s")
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

    def _call(self, name: str, args: tuple[Any, ...], kwargs: dict[str, Any]) -> Any:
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
        deadline = time.monotonic() + timeout
        try:
            reply = child.request(message, deadline)
        except _Timeout:
            self._drop_child()
            text = f"{name} timed out after {timeout:g} s"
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
