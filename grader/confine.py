"""Walls the fallback child puts up around itself, before it runs anything of the learner's.

This module runs INSIDE the child (it is copied beside ``child.py``, standard
library only) when bubblewrap cannot be used. Started as root by the grader,
:func:`apply` does, in this order:

1. makes the child a subreaper, so that a learner's double-forked daemon
   stays its descendant (and is killed with it);
2. drops to the unprivileged uid and gid the grader chose for this child, with
   no supplementary groups. Where that uid cannot read the interpreter (a
   pyenv Python under ``/root``), the child keeps one capability,
   ``CAP_DAC_READ_SEARCH``, which lets it read files whatever their mode:
   only ever together with Landlock, which then decides what it may read;
3. sets ``PR_SET_NO_NEW_PRIVS``;
4. restricts itself with Landlock: reads only under the paths the grader
   listed (the interpreter, the standard library, the packages minus
   ``graphics`` and ``grader``, ``child.py``), writes only in its working
   directory; from ABI 4 on no TCP bind or connect, from ABI 6 on no signal
   and no abstract unix socket beyond its own domain;
5. loads the seccomp filter the grader wrote (``grader/seccomp.py``).

Any step that the grader asked for and that fails ends the child with a
message on stderr: the grader then refuses to grade rather than grade with a
wall missing.
"""

import ctypes
import os

PR_SET_KEEPCAPS = 8
PR_SET_SECCOMP = 22
PR_CAPBSET_DROP = 24
PR_SET_NO_NEW_PRIVS = 38
PR_SET_CHILD_SUBREAPER = 36
PR_CAP_AMBIENT = 47
PR_CAP_AMBIENT_CLEAR_ALL = 4
SECCOMP_MODE_FILTER = 2
CAP_DAC_READ_SEARCH = 2

# x86-64 system call numbers (the fallback is built for that architecture only).
SYS_CAPSET = 126
SYS_LANDLOCK_CREATE_RULESET = 444
SYS_LANDLOCK_ADD_RULE = 445
SYS_LANDLOCK_RESTRICT_SELF = 446
LANDLOCK_CREATE_RULESET_VERSION = 1
LANDLOCK_RULE_PATH_BENEATH = 1

FS_EXECUTE = 1 << 0
FS_WRITE_FILE = 1 << 1
FS_READ_FILE = 1 << 2
FS_READ_DIR = 1 << 3
FS_TRUNCATE = 1 << 14
FS_IOCTL_DEV = 1 << 15
# What each ABI handles: 1 knows bits 0-12, 2 adds REFER, 3 TRUNCATE, 5 IOCTL_DEV.
_FS_BY_ABI = {1: (1 << 13) - 1, 2: (1 << 14) - 1, 3: (1 << 15) - 1, 5: (1 << 16) - 1}
_FILE_RIGHTS = FS_EXECUTE | FS_WRITE_FILE | FS_READ_FILE | FS_TRUNCATE | FS_IOCTL_DEV
READ = FS_EXECUTE | FS_READ_FILE | FS_READ_DIR
NET_BIND_TCP, NET_CONNECT_TCP = 1, 2
SCOPE_ABSTRACT_UNIX_SOCKET, SCOPE_SIGNAL = 1, 2


class ConfineError(RuntimeError):
    """A wall the grader asked for could not be put up."""


def _libc():
    libc = ctypes.CDLL(None, use_errno=True)
    libc.syscall.restype = ctypes.c_long
    libc.prctl.restype = ctypes.c_int
    return libc


def _check(result, what):
    if result < 0:
        number = ctypes.get_errno()
        raise ConfineError(f"{what} failed: {os.strerror(number)} (errno {number})")
    return result


def landlock_abi():
    """The Landlock ABI version this kernel offers (0: none, or not Linux x86-64)."""
    import platform

    if platform.system() != "Linux" or platform.machine() != "x86_64":
        return 0
    libc = _libc()
    version = libc.syscall(
        SYS_LANDLOCK_CREATE_RULESET, None, ctypes.c_size_t(0), LANDLOCK_CREATE_RULESET_VERSION
    )
    return max(int(version), 0)


def handled_fs(abi):
    """Every filesystem right Landlock ABI ``abi`` knows (all of them are restricted)."""
    return _FS_BY_ABI[max(k for k in _FS_BY_ABI if k <= abi)]


class _RulesetAttr(ctypes.Structure):
    _fields_ = [
        ("handled_access_fs", ctypes.c_uint64),
        ("handled_access_net", ctypes.c_uint64),
        ("scoped", ctypes.c_uint64),
    ]


class _PathBeneath(ctypes.Structure):
    _pack_ = 1
    _fields_ = [("allowed_access", ctypes.c_uint64), ("parent_fd", ctypes.c_int32)]


def landlock(read, write, abi, listed=()):
    """Restrict this process: read (and execute) under ``read``, everything under ``write``.

    ``read``, ``write`` and ``listed`` (directories whose entries may be
    listed, nothing more) are lists of paths; a path that does not exist is
    skipped. Returns what was restricted, e.g.
    ``["landlock v7", "no tcp", "signals scoped"]``.
    """
    libc = _libc()
    fs = handled_fs(abi)
    attr = _RulesetAttr(fs, NET_BIND_TCP | NET_CONNECT_TCP if abi >= 4 else 0, 0)
    if abi >= 6:
        attr.scoped = SCOPE_ABSTRACT_UNIX_SOCKET | SCOPE_SIGNAL
    size = 8 if abi < 4 else 16 if abi < 6 else 24
    ruleset = _check(
        libc.syscall(SYS_LANDLOCK_CREATE_RULESET, ctypes.byref(attr), ctypes.c_size_t(size), 0),
        "landlock_create_ruleset",
    )
    try:
        for paths, rights in ((read, READ), (listed, FS_READ_DIR), (write, fs)):
            for path in paths:
                try:
                    fd = os.open(path, os.O_PATH | os.O_CLOEXEC)
                except OSError:
                    continue
                try:
                    allowed = rights & fs
                    if not os.path.isdir(path):
                        allowed &= _FILE_RIGHTS
                    rule = _PathBeneath(allowed, fd)
                    _check(
                        libc.syscall(
                            SYS_LANDLOCK_ADD_RULE,
                            ruleset,
                            LANDLOCK_RULE_PATH_BENEATH,
                            ctypes.byref(rule),
                            0,
                        ),
                        f"landlock_add_rule({path})",
                    )
                finally:
                    os.close(fd)
        _check(libc.syscall(SYS_LANDLOCK_RESTRICT_SELF, ruleset, 0), "landlock_restrict_self")
    finally:
        os.close(ruleset)
    held = [f"landlock v{abi}"]
    if abi >= 4:
        held.append("no tcp")
    if abi >= 6:
        held.append("signals scoped")
    return held


class _SockFilter(ctypes.Structure):
    _fields_ = [
        ("code", ctypes.c_uint16),
        ("jt", ctypes.c_uint8),
        ("jf", ctypes.c_uint8),
        ("k", ctypes.c_uint32),
    ]


class _SockFprog(ctypes.Structure):
    _fields_ = [("len", ctypes.c_ushort), ("filter", ctypes.POINTER(_SockFilter))]


def load_seccomp(program):
    """Install the classic-BPF ``program`` (bytes) as this process's seccomp filter."""
    count = len(program) // 8
    instructions = (_SockFilter * count).from_buffer_copy(program[: count * 8])
    fprog = _SockFprog(count, ctypes.cast(instructions, ctypes.POINTER(_SockFilter)))
    _check(
        _libc().prctl(PR_SET_SECCOMP, SECCOMP_MODE_FILTER, ctypes.byref(fprog), 0, 0),
        "loading the seccomp filter",
    )


class _CapHeader(ctypes.Structure):
    _fields_ = [("version", ctypes.c_uint32), ("pid", ctypes.c_int)]


class _CapData(ctypes.Structure):
    _fields_ = [
        ("effective", ctypes.c_uint32),
        ("permitted", ctypes.c_uint32),
        ("inheritable", ctypes.c_uint32),
    ]


def _last_cap():
    try:
        with open("/proc/sys/kernel/cap_last_cap") as file:
            return int(file.read())
    except (OSError, ValueError):
        return 40


def _drop_bounding(keep=None):
    libc = _libc()
    for cap in range(_last_cap() + 1):
        if cap != keep:
            _check(libc.prctl(PR_CAPBSET_DROP, cap, 0, 0, 0), f"dropping capability {cap}")


def drop_user(uid, gid, keep_read, bounding=False):
    """Become ``uid``/``gid``; with ``keep_read``, keep only ``CAP_DAC_READ_SEARCH``.

    With ``bounding``, the bounding set is emptied too (as ``setpriv
    --bounding-set=-all`` does): nothing executed later can regain a capability.
    """
    libc = _libc()
    if keep_read:
        _drop_bounding(keep=CAP_DAC_READ_SEARCH)
        _check(libc.prctl(PR_SET_KEEPCAPS, 1, 0, 0, 0), "PR_SET_KEEPCAPS")
    elif bounding:
        _drop_bounding()
    os.setgroups([])
    os.setresgid(gid, gid, gid)
    os.setresuid(uid, uid, uid)
    if keep_read:
        header = _CapHeader(0x20080522, 0)  # _LINUX_CAPABILITY_VERSION_3
        data = (_CapData * 2)()
        data[0].effective = data[0].permitted = 1 << CAP_DAC_READ_SEARCH
        _check(libc.syscall(SYS_CAPSET, ctypes.byref(header), data), "capset")
        _check(libc.prctl(PR_SET_KEEPCAPS, 0, 0, 0, 0), "PR_SET_KEEPCAPS")
    libc.prctl(PR_CAP_AMBIENT, PR_CAP_AMBIENT_CLEAR_ALL, 0, 0, 0)
    if os.getuid() != uid or os.geteuid() != uid or os.getgroups():
        raise ConfineError(f"could not become uid {uid}")


def drop_capabilities():
    """Drop every capability (bounding, effective, permitted, inheritable, ambient).

    For a child in a user namespace of its own, whose uid stays the grader's,
    and after :func:`drop_user` (which leaves the inheritable set as it was).
    Raises :class:`ConfineError` if any is left.
    """
    libc = _libc()
    if _capabilities()["CapBnd"]:
        _drop_bounding()
    libc.prctl(PR_CAP_AMBIENT, PR_CAP_AMBIENT_CLEAR_ALL, 0, 0, 0)
    header = _CapHeader(0x20080522, 0)
    data = (_CapData * 2)()
    _check(libc.syscall(SYS_CAPSET, ctypes.byref(header), data), "capset")
    left = {key: value for key, value in _capabilities().items() if value}
    if left:
        raise ConfineError(f"capabilities are left: {left}")


def _capabilities():
    """This process's capability sets, from ``/proc/self/status``: ``{"CapEff": 0, ...}``."""
    found = {}
    with open("/proc/self/status") as file:
        for line in file:
            key, _, value = line.partition(":")
            if key in ("CapInh", "CapPrm", "CapEff", "CapBnd", "CapAmb"):
                found[key] = int(value, 16)
    return found


def no_new_privs():
    """Set ``PR_SET_NO_NEW_PRIVS``: no execve gains a privilege from now on."""
    _check(_libc().prctl(PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0), "PR_SET_NO_NEW_PRIVS")


def max_fd():
    """One past the highest file descriptor this process may hold."""
    import resource

    soft = resource.getrlimit(resource.RLIMIT_NOFILE)[0]
    return soft if 0 < soft < 1 << 20 else 1 << 20


def apply(config):
    """Put up the walls ``config`` asks for; return the list of those that held.

    ``config`` keys (each optional): ``uid``, ``gid``, ``keep_read`` (bool),
    ``landlock`` (``{"abi": n, "read": [...], "write": [...]}``) and
    ``seccomp`` (the path of a BPF program file).
    """
    libc = _libc()
    held = []
    program = None
    if config.get("seccomp"):
        with open(config["seccomp"], "rb") as file:
            program = file.read()
    if libc.prctl(PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0) == 0:
        held.append("subreaper")
    if config.get("uid") is not None:
        if config.get("keep_read") and not config.get("landlock"):
            raise ConfineError("CAP_DAC_READ_SEARCH is only ever kept under Landlock")
        drop_user(config["uid"], config.get("gid", config["uid"]), bool(config.get("keep_read")))
        held.append("uid")
    _check(libc.prctl(PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0), "PR_SET_NO_NEW_PRIVS")
    held.append("no_new_privs")
    rules = config.get("landlock")
    if rules:
        held += landlock(rules["read"], rules["write"], int(rules["abi"]), rules.get("list", ()))
    if program is not None:
        load_seccomp(program)
        held.append("seccomp")
    return held
