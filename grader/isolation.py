"""Isolation: which walls this host allows, and the command line that puts a child behind them.

The modes (:data:`MODES`) are described in :mod:`grader.sandbox`. This module
finds what the child needs of the host (the interpreter, its standard library,
the site-packages that hold numpy) and what it must never see (``graphics``,
``grader``, the paths to hide), builds bubblewrap's command line with the
seccomp filter of :mod:`grader.seccomp`, or the fallback's configuration for
:mod:`grader.confine`, and chooses the mode: :class:`Isolation` probes each
mode once by starting a real child.
"""

from __future__ import annotations

import atexit
import functools
import itertools
import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

MODES = ("bubblewrap", "fallback", "none")
CHOICES = ("auto", *MODES)
# Other names $GRADER_SANDBOX accepts for a mode.
ALIASES = {"subprocess": "fallback"}
INSIDE_RUNTIME = "/opt/grader-child"
INSIDE_HOME = "/home/learner"
INSIDE_SITE = "/opt/site-packages"
INSIDE_PYTHON = "/opt/python"
CHILD_ENV = {
    "PATH": "/usr/bin:/bin",
    "LANG": "C.UTF-8",
    "OPENBLAS_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "MPLBACKEND": "Agg",
}


# What a fork server's template keeps under bubblewrap, for its forked children only: new
# namespaces and mounts (SYS_ADMIN), the change of uid (SETUID, SETGID), emptying the
# bounding set (SETPCAP). Every child drops them all before it reads a cell.
TEMPLATE_CAPS = ("CAP_SYS_ADMIN", "CAP_SETUID", "CAP_SETGID", "CAP_SETPCAP")

# The limit of one cell or one call, in CPU seconds: the default of every command.
DEFAULT_TIMEOUT = 10.0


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
    answer on the pipe, ``printed`` the characters a call's printed text keeps.
    """

    timeout: float = DEFAULT_TIMEOUT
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
    printed: int = 2000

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


@functools.cache
def runtime_dir() -> Path:
    """A private copy of what the child runs (``child.py``, ``wire.py``, ``confine.py``).

    Also the seccomp programs, where they can be built: the fallback's
    (``seccomp.bpf``) and the one a forked child under bubblewrap loads itself
    (``seccomp-bubblewrap.bpf``).
    """
    path = Path(tempfile.mkdtemp(prefix="grader-child-"))
    here = Path(__file__).parent
    for name in ("child.py", "wire.py", "confine.py"):
        shutil.copyfile(here / name, path / name)
        os.chmod(path / name, 0o644)
    from grader import seccomp

    for name, profile in (("seccomp.bpf", "fallback"), ("seccomp-bubblewrap.bpf", "bubblewrap")):
        try:
            (path / name).write_bytes(seccomp.program(profile))
            os.chmod(path / name, 0o644)
        except seccomp.SeccompUnavailable:
            pass
    os.chmod(path, 0o755)
    atexit.register(shutil.rmtree, path, ignore_errors=True)
    return path


def site_paths() -> list[str]:
    """Where numpy (and the rest of the environment's packages) live."""
    return list(_site_paths())


# What follows is worked out once per process: the interpreter and the packages do not move.
@functools.cache
def _site_paths() -> tuple[str, ...]:
    import numpy

    paths = [str(Path(numpy.__file__).resolve().parent.parent)]
    purelib = sysconfig.get_paths().get("purelib")
    for extra in (purelib,):
        if extra and Path(extra).is_dir() and str(Path(extra).resolve()) not in paths:
            paths.append(str(Path(extra).resolve()))
    return tuple(paths)


def interpreter() -> tuple[str, str]:
    """The real interpreter binary (not a venv's symlink) and the prefix it needs."""
    return os.path.realpath(sys.executable), os.path.realpath(sys.base_prefix)


def interpreter_parts() -> dict[str, str]:
    """What of the interpreter's prefix the child needs: binary, libpython, standard library."""
    return dict(_interpreter_parts())


@functools.cache
def _interpreter_parts() -> dict[str, str]:
    executable, prefix = interpreter()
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
    return list(_package_dirs_once())


@functools.cache
def _package_dirs_once() -> tuple[str, ...]:
    import importlib.util

    dirs = []
    for name in ("graphics", "grader"):
        try:
            spec = importlib.util.find_spec(name)
        except (ImportError, ValueError):
            spec = None
        for location in (spec.submodule_search_locations or []) if spec else []:
            dirs.append(os.path.realpath(location))
    return tuple(dirs)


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


def child_uid() -> int:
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
    entries the right to read. Worked out once per set of roots and of the
    hidden paths that lie under them or hold them (a submission's own path rarely does).
    """
    roots = tuple(dict.fromkeys(os.path.realpath(r) for r in roots))
    # A hidden path matters when it lies under a root, or holds one.
    inside = tuple(sorted({h for h in hidden if any(_under(h, r) or _under(r, h) for r in roots)}))
    read, listed = _walk_tree(roots, inside)
    return list(read), list(listed)


@functools.lru_cache(maxsize=32)
def _walk_tree(roots: tuple[str, ...], hidden: tuple[str, ...]) -> tuple[tuple[str, ...], ...]:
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

    for root in roots:
        if os.path.exists(root):
            visit(root)
    return tuple(read), tuple(listed)


def _hidden_paths(hide: Iterable[str]) -> list[str]:
    return list(dict.fromkeys(os.path.realpath(h) for h in [*_package_dirs(), *hide]))


def landlock_abi() -> int:
    """The Landlock ABI of this kernel, 0 where it has none."""
    from grader import confine

    return confine.landlock_abi()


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
    template: bool = False,
) -> list[str]:
    """The bubblewrap command line that starts one child (bubblewrap's arguments inline).

    With ``template``, the command line of a fork server's template instead
    (:mod:`grader.forkserver`): the same filesystem, no seccomp filter and no
    change of uid, and the capabilities a forked child needs to build its own
    namespaces and drop to its uid, which it does before it reads a cell.
    """
    parts = interpreter_parts()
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
    for key, value in {**CHILD_ENV, **env, "HOME": INSIDE_HOME, "TMPDIR": "/tmp"}.items():
        argv += ["--setenv", key, value]
    command = [executable, "-I", "-S", f"{INSIDE_RUNTIME}/child.py", json.dumps(config)]
    if seccomp_fd is not None:
        argv += ["--seccomp", str(seccomp_fd)]
    if template:
        if root:
            argv += ["--cap-drop", "ALL"]
        else:
            argv += ["--unshare-user", "--disable-userns"]
        for cap in TEMPLATE_CAPS:
            argv += ["--cap-add", cap]
    elif root:
        uid_text = str(uid if uid is not None else child_uid())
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


def _fallback_roots() -> list[str]:
    """What a fallback child may read: the interpreter, the packages, the system's libraries."""
    return [
        *interpreter_parts().values(),
        *site_paths(),
        str(runtime_dir()),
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


def walls_signature(
    method: str, *, hide: Sequence[str] = (), keep_read: bool = False
) -> tuple[Any, ...]:
    """What decides the walls of a child of ``method`` hiding ``hide``, as a tuple.

    Two children with the same signature (and the same :class:`Limits`) get
    the same walls: under bubblewrap the same filesystem (its masks), in the
    fallback the same Landlock rules. So a child made for one notebook can
    serve the next when their signatures are equal (:mod:`grader.proxy`).
    """
    if method == "bubblewrap":
        return _template_key(method, tuple(hide))
    if method == "fallback":
        read, listed = _readable_tree(_fallback_roots(), _hidden_paths(hide))
        return (method, keep_read, tuple(read), tuple(listed))
    return (method,)


def fallback_config(
    uid: int, workdir: str, *, hide: Iterable[str] = (), keep_read: bool = False
) -> dict[str, Any]:
    """What ``confine.apply`` does for one fallback child (see ``grader/confine.py``)."""
    hidden = _hidden_paths(hide)
    runtime = str(runtime_dir())
    config: dict[str, Any] = {"uid": uid, "gid": uid, "keep_read": keep_read}
    abi = landlock_abi()
    if abi:
        read, listed = _readable_tree(_fallback_roots(), hidden)
        config["landlock"] = {
            "abi": abi,
            "read": read,
            "list": listed,
            "write": [workdir, "/dev/null"],
        }
    seccomp_file = Path(runtime) / "seccomp.bpf"
    config["seccomp"] = str(seccomp_file) if seccomp_file.exists() else None
    return config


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
    parts = interpreter_parts()
    needed = [*parts.values(), str(runtime_dir() / "child.py"), *site_paths()]
    keep_read = not all(_others_can_use(p) for p in needed)
    if keep_read and not landlock_abi():
        return (
            "an unprivileged uid cannot read this Python "
            f"({parts['bin']}) and the kernel has no Landlock to read it safely",
            False,
        )
    return None, keep_read


@dataclass
class Command:
    """How to start one child: its command line, environment and folder, and its walls.

    ``pass_fds`` are inherited by the child (the seccomp filter and bubblewrap's
    arguments); :meth:`close` closes this process's ends once the child started.
    ``walls`` are those the mode puts up before the child reports its own, and
    ``missing`` says which wall this host could not give and why.
    """

    argv: list[str]
    env: dict[str, str]
    cwd: str
    pass_fds: tuple[int, ...] = ()
    uid: int | None = None
    workdir: str | None = None
    walls: list[str] = field(default_factory=list)
    missing: dict[str, str] = field(default_factory=dict)
    closing: list[Any] = field(default_factory=list)

    def popen(self, stdin: Any, stdout: Any, stderr: Any, argv: list[str] | None = None) -> Any:
        """Start it (``argv`` instead of its own, say wrapped), in a session of its own.

        Closes this process's ends of what it passes, whether or not it started.
        """
        try:
            return subprocess.Popen(
                argv if argv is not None else self.argv,
                stdin=stdin,
                stdout=stdout,
                stderr=stderr,
                cwd=self.cwd,
                env=self.env,
                start_new_session=True,
                close_fds=True,
                pass_fds=self.pass_fds,
            )
        finally:
            self.close()

    def close(self) -> None:
        for item in self.closing:
            if isinstance(item, int):
                os.close(item)
            else:
                item.close()
        self.closing = []


def _working_dir(
    method: str,
    config: dict[str, Any],
    missing: dict[str, str],
    *,
    hide: Sequence[str],
    keep_read: bool,
) -> tuple[str, int | None]:
    """A child's fresh working directory without bubblewrap, and in the fallback its uid.

    Sets ``config``'s ``cwd`` (and ``confine``, in the fallback), and notes in
    ``missing`` a wall this host lacks.
    """
    workdir = tempfile.mkdtemp(prefix="grader-work-")
    config["cwd"] = workdir
    uid = None
    if method == "fallback":
        uid = child_uid()
        os.chown(workdir, uid, uid)
        os.chmod(workdir, 0o700)
        config["confine"] = fallback_config(uid, workdir, hide=hide, keep_read=keep_read)
        if "landlock" not in config["confine"]:
            missing["landlock"] = "the kernel has no Landlock"
    return workdir, uid


def command(
    method: str, *, hide: Sequence[str] = (), limits: Limits = Limits(), keep_read: bool = False
) -> Command:
    """The :class:`Command` that starts one child of ``method`` (one of :data:`MODES`)."""
    if method not in MODES:
        raise ValueError(f"method must be one of {', '.join(MODES)}; got {method!r}")
    workdir: str | None = None
    uid: int | None = None
    walls: list[str] = []
    missing: dict[str, str] = {}
    config: dict[str, Any] = {
        "paths": site_paths(),
        "limits": limits.rlimits(),
        "printed": limits.printed,
    }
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
            missing["seccomp"] = "no filter can be built here"
        uid = child_uid() if root else None
        argv = bwrap_argv(
            config,
            hide=hide,
            limits=limits,
            seccomp_fd=pass_fds[0] if pass_fds else None,
            uid=uid,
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
        walls += ["namespaces", "uid" if root else "user namespace"]
        if program is not None:
            walls.append("seccomp")
        env = dict(CHILD_ENV)
        cwd = "/"
    else:
        workdir, uid = _working_dir(method, config, missing, hide=hide, keep_read=keep_read)
        argv = [
            interpreter()[0],
            "-I",
            "-S",
            str(runtime_dir() / "child.py"),
            json.dumps(config),
        ]
        env = {**CHILD_ENV, "HOME": workdir, "TMPDIR": workdir}
        cwd = workdir
    return Command(argv, env, cwd, tuple(pass_fds), uid, workdir, walls, missing, closing)


@dataclass
class Forking:
    """How to fork one child of ``method`` from a template (:mod:`grader.forkserver`).

    ``key`` names the template it needs (children of one key share one),
    :meth:`template` is the command that starts that template, and ``config``
    is what the forked child is told: the walls to put up and its limits.
    ``walls`` and ``missing`` are as in :class:`Command`.
    """

    method: str
    key: tuple[Any, ...]
    config: dict[str, Any]
    hide: tuple[str, ...]
    uid: int | None = None
    workdir: str | None = None
    walls: list[str] = field(default_factory=list)
    missing: dict[str, str] = field(default_factory=dict)

    def template(self, control: int) -> Command:
        """The command that starts this key's template, its control socket at ``control``."""
        config: dict[str, Any] = {"template": True, "paths": site_paths(), "control": control}
        if self.method == "bubblewrap":
            config["namespaces"] = True
            if seccomp_program() is not None:
                config["seccomp"] = f"{INSIDE_RUNTIME}/seccomp-bubblewrap.bpf"
            argv = bwrap_argv(config, hide=self.hide, template=True)
            return Command(argv, dict(CHILD_ENV), "/", (control,))
        argv = [interpreter()[0], "-I", "-S", str(runtime_dir() / "child.py"), json.dumps(config)]
        return Command(argv, {**CHILD_ENV, "HOME": "/", "TMPDIR": "/tmp"}, "/", (control,))


def _template_key(method: str, hide: tuple[str, ...]) -> tuple[Any, ...]:
    if method != "bubblewrap":
        return _key_of(method, (), None)
    # Only a hidden path inside what bubblewrap binds in makes a mask; the rest (a
    # submission's own path, as a rule) change nothing, and the key is worked out once.
    sources = [*interpreter_parts().values(), *site_paths(), "/usr"]
    masked = tuple(h for h in _hidden_paths(hide) if any(_under(h, s) for s in sources))
    return _key_of(method, masked, shutil.which("bwrap"))


@functools.lru_cache(maxsize=64)
def _key_of(method: str, hide: tuple[str, ...], bwrap: str | None) -> tuple[Any, ...]:
    if method != "bubblewrap":
        return (method, interpreter()[0])
    # Children whose masks differ cannot share a filesystem: the key is the command line.
    return (method, *bwrap_argv({"paths": site_paths()}, hide=hide, template=True))


def forking(
    method: str, *, hide: Sequence[str] = (), limits: Limits = Limits(), keep_read: bool = False
) -> Forking:
    """The :class:`Forking` of one child of ``method``: the walls of :func:`command`."""
    if method not in MODES:
        raise ValueError(f"method must be one of {', '.join(MODES)}; got {method!r}")
    hide = tuple(hide)
    config: dict[str, Any] = {"limits": limits.rlimits(), "printed": limits.printed}
    missing: dict[str, str] = {}
    uid: int | None = None
    workdir: str | None = None
    if method == "bubblewrap":
        if seccomp_program() is None:
            missing["seccomp"] = "no filter can be built here"
        uid = child_uid() if os.geteuid() == 0 else None
        config.update(
            namespaces=True,
            paths=[f"{INSIDE_SITE}/{n}" for n in range(len(site_paths()))],
            tmpfs=limits.tmpfs,
            home=INSIDE_HOME,
            uid=uid,
        )
    else:
        config["paths"] = site_paths()
        workdir, uid = _working_dir(method, config, missing, hide=hide, keep_read=keep_read)
    key = _template_key(method, hide)
    return Forking(method, key, config, hide, uid, workdir, [], missing)


def _bwrap_missing() -> str | None:
    """Why bubblewrap cannot be tried here at all, or None."""
    if shutil.which("bwrap") is None or not sys.platform.startswith("linux"):
        return "bubblewrap (bwrap) is not installed"
    return None


def _cannot_run(problems: list[str], fallback: str) -> str:
    """The error when no mode can run: what stopped each, and what to do."""
    return (
        "; ".join([*problems, f"the fallback cannot run: {fallback}"])
        + ". Install bubblewrap, grade as root, or pass --sandbox none to run learner "
        "code in a plain subprocess anyway (no wall but rlimits)"
    )


def _probe(method: str, keep_read: bool) -> tuple[str | None, tuple[str, ...]]:
    """Whether ``method`` starts a working child here: (None, its walls) or (why not, ())."""
    if method == "bubblewrap" and (missing := _bwrap_missing()) is not None:
        return missing, ()
    from grader.channel import ChildProcess, Dead, Deadline, Garbled, Timeout, TooLarge

    try:
        child = ChildProcess(method, limits=Limits(timeout=60), keep_read=keep_read)
    except OSError as exc:
        return f"{method} could not start: {exc}", ()
    try:
        child.ready(Deadline(60, 60))
        return None, tuple(child.walls)
    except (Dead, Timeout, Garbled, TooLarge):
        return (
            f"{method} could not start a child: {child.stderr_text() or child.exit_description()}",
            (),
        )
    finally:
        child.kill()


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


class Isolation:
    """What isolation this host gives: each mode probed once, the mode chosen once per choice.

    A probe starts a real child of the mode and keeps the walls it reported;
    warnings (a mode weaker than bubblewrap) are printed once per object.
    :data:`HOST` is the one this process grades with; a test makes its own to
    see a changed host afresh.
    """

    def __init__(self) -> None:
        self._needs: tuple[str | None, bool] | None = None
        self._probed: dict[str, tuple[str | None, tuple[str, ...]]] = {}
        self._chosen: dict[str, str] = {}
        self._warned: set[str] = set()

    def fallback_needs(self) -> tuple[str | None, bool]:
        """Why the fallback cannot run here (None: it can), and whether it keeps read rights."""
        if self._needs is None:
            self._needs = _fallback_needs()
        return self._needs

    def probe(self, mode: str) -> tuple[str | None, tuple[str, ...]]:
        """Whether ``mode`` starts a working child here: (None, its walls) or (why not, ())."""
        if mode not in self._probed:
            keep_read = False
            problem = None
            if mode == "fallback":
                problem, keep_read = self.fallback_needs()
            self._probed[mode] = (problem, ()) if problem is not None else _probe(mode, keep_read)
        return self._probed[mode]

    def probed(self, mode: str) -> tuple[str, ...] | None:
        """The walls this object's probe of ``mode`` found; None if not probed, or not working."""
        problem, walls = self._probed.get(mode, ("not probed", ()))
        return walls if problem is None else None

    def trust(self, mode: str, walls: Sequence[str]) -> None:
        """Take ``walls`` as this host's probe of ``mode``, without starting a child.

        For a grading worker on the host of the process that probed it (and
        handed it out): the same host, user and files, so the same answer.
        """
        self._probed.setdefault(mode, (None, tuple(walls)))

    def warn(self, text: str) -> None:
        """Print ``text`` as a warning on stderr, once."""
        if text not in self._warned:
            self._warned.add(text)
            print(f"grader: WARNING: {text}", file=sys.stderr)

    def method(self, choice: str | None = None) -> str:
        """The mode to grade in: ``"bubblewrap"``, ``"fallback"`` or ``"none"``.

        ``choice`` (or ``$GRADER_SANDBOX``) is ``"auto"`` (the default: bubblewrap
        where it works, else the fallback), a mode, or ``"subprocess"`` (another
        name of the fallback). Every mode but bubblewrap prints a warning on
        stderr saying which walls the learner's code gets.

        Raises
        ------
        SandboxError
            If the mode asked for cannot run here; for ``"auto"``, when neither
            bubblewrap nor the fallback can (then only ``"none"`` is left, and it
            must be asked for).
        """
        wanted = normalize(choice)
        if wanted not in self._chosen:
            self._chosen[wanted] = self._choose(wanted)
        return self._chosen[wanted]

    def check(self, choice: str | None = None) -> None:
        """Raise what :meth:`method` would where that is known without starting a child.

        Bubblewrap that is not installed and a fallback that cannot run here (a
        grader that is not root, no seccomp) are known at once; whether a child
        of a mode that can run does start is left to the probe (a grading
        worker's, see :mod:`grader.grade`).

        Raises
        ------
        SandboxError
            As :meth:`method` does, for those cases.
        """
        wanted = normalize(choice)
        if wanted == "none" or wanted in self._chosen:
            return
        problems = []
        if wanted in ("auto", "bubblewrap"):
            problem = _bwrap_missing()
            if problem is None:
                return
            if wanted == "bubblewrap":
                raise SandboxError(problem)
            problems.append(problem)
        problem, _ = self.fallback_needs()
        if problem is not None:
            raise SandboxError(_cannot_run(problems, problem))

    def _choose(self, wanted: str) -> str:
        if wanted == "none":
            self.warn(
                "--sandbox none: learner code runs in a plain subprocess with rlimits only, as "
                f"uid {os.geteuid()}: it can read every file you can and use the network"
            )
            return "none"
        problems = []
        if wanted in ("auto", "bubblewrap"):
            problem, _ = self.probe("bubblewrap")
            if problem is None:
                return "bubblewrap"
            if wanted == "bubblewrap":
                raise SandboxError(problem)
            problems.append(problem)
        problem, walls = self.probe("fallback")
        if problem is not None:
            raise SandboxError(_cannot_run(problems, problem))
        why = f"{problems[0]}; " if problems else ""
        self.warn(
            f"{why}learner code runs in the fallback sandbox without namespaces, behind: "
            + ", ".join(walls)
        )
        if not any(w.startswith("landlock") for w in walls):
            self.warn(
                "THE KERNEL HAS NO LANDLOCK: only file permissions keep the reference, the "
                "suites, solutions/ and other learners' notebooks from the child's uid; make "
                "them unreadable to others (chmod -R o-rwx) before grading"
            )
        return "fallback"

    def walls_of(self, mode: str) -> tuple[str, ...]:
        """The walls a child of ``mode`` gets here (as probed; empty for ``"none"``)."""
        if mode == "none":
            return ("rlimits",)
        problem, walls = self.probe(mode)
        return () if problem is not None else walls


HOST = Isolation()


def method(choice: str | None = None) -> str:
    """:meth:`Isolation.method` of this process's :data:`HOST`."""
    return HOST.method(choice)


def walls_of(mode: str) -> tuple[str, ...]:
    """:meth:`Isolation.walls_of` of this process's :data:`HOST`."""
    return HOST.walls_of(mode)
