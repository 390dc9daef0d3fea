"""The learner's side: runs INSIDE the sandboxed child, knows nothing of tests.

Started as ``python -I -S child.py CONFIG`` (CONFIG is JSON: extra import
paths and rlimits). It keeps the pipes it was given for the protocol, points
file descriptors 0-2 at ``/dev/null`` so that learner code can neither read
the protocol nor write into it, sets its rlimits, imports numpy, says
``{"ready": true}`` and then answers JSON lines from the parent:

- ``{"op": "cell", "number": n, "source": "..."}`` runs one code cell in the
  notebook's namespace and answers ``{"done": n, "error": null | {...}}``;
- ``{"op": "call", "name": "f", "args": [...], "kwargs": {...}}`` answers
  ``{"ok": value}`` or ``{"error": {"kind", "exc_type", "message"}}``, with
  ``"output"``: the first ``printed`` characters the call printed (the config's), if it did;
- end of input ends the child.

Every reply echoes the request's ``"id"``, so that the parent can drop a stale
reply (from a process the learner forked, say) instead of mistaking it for
the answer to the next request.

Everything here can be tampered with by the learner's code once it runs; the
parent trusts nothing it receives beyond the strict decoding in ``wire``.
"""

import builtins
import io
import json
import os
import sys
import types


def _limit(resource, name, value):
    try:
        resource.setrlimit(getattr(resource, name), (value, value))
    except (ValueError, OSError, AttributeError):
        pass  # not every platform has every limit (macOS has no RLIMIT_AS to speak of)


def _set_limits(limits):
    import resource

    if limits.get("cpu"):
        try:
            resource.setrlimit(resource.RLIMIT_CPU, (limits["cpu"], limits["cpu"] + 5))
        except (ValueError, OSError):
            pass
    for key, name in (
        ("memory", "RLIMIT_AS"),
        ("fsize", "RLIMIT_FSIZE"),
        ("nofile", "RLIMIT_NOFILE"),
        ("nproc", "RLIMIT_NPROC"),
    ):
        if limits.get(key):
            _limit(resource, name, limits[key])
    _limit(resource, "RLIMIT_CORE", 0)


def _mro_names(cls, limit=16):
    """The names of ``cls`` and its bases, most derived first, without ``object``.

    The parent validates them again (``grader.errors``): a learner can give a
    class any ``__name__``, but only its own class, never the judge's.
    """
    names = []
    for base in cls.__mro__[:limit]:
        name = base.__name__ if isinstance(getattr(base, "__name__", None), str) else ""
        if base is not object and name.isidentifier() and len(name) <= 100:
            names.append(name)
    return names


class _Capped(io.TextIOBase):
    """Learner output: the first ``limit`` characters of each request are kept, the rest
    only counted, so that a flood costs the learner's time and nothing else."""

    def __init__(self, limit):
        self.limit = limit
        self.parts = []
        self.kept = 0
        self.dropped = 0

    def writable(self):
        return True

    def write(self, text):
        text = str(text)
        room = self.limit - self.kept
        if room > 0:
            self.parts.append(text[:room])
            self.kept += min(room, len(text))
        self.dropped += max(0, len(text) - max(room, 0))
        return len(text)

    def take(self):
        text = "".join(self.parts)
        if self.dropped:
            text += f"\n… ({self.dropped} more characters)"
        self.parts, self.kept, self.dropped = [], 0, 0
        return text


class _Shell:
    """What ``get_ipython()`` returns here: magics and shell escapes do nothing."""

    def __getattr__(self, name):
        return lambda *args, **kwargs: None


def _stand_in_grader():
    module = types.ModuleType("grader", "A stand-in: the grader's check() does nothing here.")
    module.check = lambda *args, **kwargs: None
    # The grader ran the learner's other notebooks already (a "bring" brought their functions).
    mine = types.ModuleType("grader.mine", "A stand-in: run_my_notebooks() does nothing here.")
    mine.run_my_notebooks = lambda *args, **kwargs: None
    module.mine = mine
    return module


class _Blocked:
    """A tripwire, not the wall: under bubblewrap these packages are not there at all."""

    names = ("graphics", "grader", "solutions")

    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in self.names and name != "grader":
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return None


def _refuse_exit(*args, **kwargs):
    raise SystemExit("os._exit is not available while grading")


def _guard_kill(real_kill, real_killpg):
    """Another tripwire, for the fallback without bubblewrap: no signals beyond the
    child's own process group (``kill(-1, ...)`` would reach every process the
    child's uid may signal)."""

    def kill(pid, sig):
        if pid < 0 and -pid != os.getpgrp() or pid == -1:
            raise PermissionError(1, "Operation not permitted while grading")
        return real_kill(pid, sig)

    def killpg(pgid, sig):
        if pgid != os.getpgrp():
            raise PermissionError(1, "Operation not permitted while grading")
        return real_killpg(pgid, sig)

    return kill, killpg


class Child:
    def __init__(self, protocol_in, protocol_out, wire, output):
        self.output = output
        self.protocol_in = protocol_in
        self.protocol_out = protocol_out
        self.wire = wire
        self.namespace = self.fresh("__main__")
        # The learner's other notebooks a notebook is built from, each in its own namespace.
        self.spaces = {}

    @staticmethod
    def fresh(name):
        return {"__name__": name, "__builtins__": builtins, "get_ipython": _Shell}

    def send(self, message):
        data = (json.dumps(message, separators=(",", ":")) + "\n").encode("utf-8")
        view = memoryview(data)
        while view:
            written = os.write(self.protocol_out, view)
            view = view[written:]

    @staticmethod
    def error(kind, message, exc_type=None, exc_mro=None):
        error = {"kind": kind, "exc_type": exc_type, "message": message[:2000]}
        if exc_mro:
            error["exc_mro"] = exc_mro
        return {"error": error}

    memory_limit = 0

    @classmethod
    def describe(cls, exc, name=None):
        kind = type(exc).__name__
        try:
            text = str(exc)
        except BaseException:
            text = "(its message could not be shown)"
        if isinstance(exc, MemoryError):
            limit = f" (limit {cls.memory_limit >> 20} MiB)" if cls.memory_limit else ""
            text = f"ran out of memory{limit}" + (f": {text}" if text else "")
        return f"{name} raised {kind}: {text}" if name else f"{kind}: {text}"

    def space(self, notebook):
        if notebook is None:
            return self.namespace
        if notebook not in self.spaces:
            self.spaces[notebook] = self.fresh(str(notebook))
        return self.spaces[notebook]

    def run_cell(self, number, source, notebook=None):
        filename = f"<cell {number}>" if notebook is None else f"<{notebook} cell {number}>"
        namespace = self.space(notebook)
        try:
            code = compile(source, filename, "exec")
            exec(code, namespace)
        except BaseException as exc:  # SystemExit and KeyboardInterrupt too: a cell may not stop us
            line = getattr(exc, "lineno", None) if isinstance(exc, SyntaxError) else None
            tb = exc.__traceback__
            while tb is not None:
                if tb.tb_frame.f_code.co_filename == filename:
                    line = tb.tb_lineno
                tb = tb.tb_next
            return {
                "done": number,
                "error": {
                    "exc_type": type(exc).__name__,
                    "message": self.describe(exc)[:500],
                    "line": line,
                },
            }
        return {"done": number, "error": None}

    def bring(self, notebook, names):
        """Copy another notebook's functions into the graded one's namespace; say which lacked."""
        space = self.spaces.get(notebook, {})
        missing = []
        for name in names:
            if isinstance(name, str) and callable(space.get(name)):
                self.namespace[name] = space[name]
            else:
                missing.append(str(name))
        return {"done": True, "missing": missing}

    def call(self, name, args, kwargs):
        function = self.namespace.get(name)
        if function is None:
            return self.error("missing", f"the notebook defines no function {name}")
        if not callable(function):
            return self.error(
                "missing", f"{name} is a {self.wire.describe(function)}, not a function"
            )
        try:
            args, kwargs = self.wire.decode(args), self.wire.decode(kwargs)
        except Exception as exc:
            return self.error("crashed", f"the arguments could not be decoded: {exc}")
        try:
            value = function(*args, **kwargs)
        except BaseException as exc:
            return self.error(
                "raised", self.describe(exc, name), type(exc).__name__, _mro_names(type(exc))
            )
        try:
            return {"ok": self.wire.encode(value)}
        except self.wire.UnsupportedValue as exc:
            return self.error(
                "unsupported",
                f"{name} returned {exc}: only numbers, strings, lists, tuples, dicts "
                "and numeric numpy arrays can be graded",
            )
        except BaseException as exc:
            return self.error(
                "unsupported", f"{name}'s answer could not be sent: {self.describe(exc)}"
            )

    def serve(self, walls=()):
        self.send({"ready": True, "walls": list(walls)})
        while True:
            line = self.protocol_in.readline()
            if not line:
                return
            try:
                message = json.loads(line)
                op = message["op"]
            except (ValueError, KeyError, TypeError):
                self.send(self.error("crashed", "the child received a malformed message"))
                continue
            self.output.take()
            if op == "cell":
                reply = self.run_cell(message["number"], message["source"], message.get("notebook"))
            elif op == "bring":
                reply = self.bring(message.get("notebook"), message.get("names", []))
            elif op == "call":
                reply = self.call(
                    message["name"], message.get("args", []), message.get("kwargs", {})
                )
            else:
                return
            reply["id"] = message.get("id")
            printed = self.output.take()
            if printed and op == "call":
                reply["output"] = printed
            try:
                self.send(reply)
            except (TypeError, ValueError):
                self.send(self.error("unsupported", "the answer could not be sent"))


def _confine(config):
    """The fallback's walls (``confine.py`` beside this file), up before anything else."""
    if not config.get("confine"):
        return []
    here = os.path.dirname(os.path.abspath(__file__))
    sys.path.insert(0, here)
    import confine

    sys.path.remove(here)
    try:
        return confine.apply(config["confine"])
    except (confine.ConfineError, OSError) as exc:
        # stderr still goes to the grader here: it reports this and grades nothing.
        sys.stderr.write(f"the sandbox's walls could not be put up: {exc}\n")
        sys.stderr.flush()
        os._exit(3)


def main(argv):
    config = json.loads(argv[1]) if len(argv) > 1 else {}
    if config.get("template"):
        _template(config)
        return
    _serve(config, _confine(config))


def _serve(config, walls):
    """Become the learner's side: the pipes kept, 0-2 on /dev/null, the limits set; serve."""
    # The protocol keeps private copies of the pipes; 0, 1 and 2 become /dev/null.
    protocol_in = os.fdopen(os.dup(0), "rb")
    protocol_out = os.dup(1)
    null = os.open(os.devnull, os.O_RDWR)
    for fd in (0, 1, 2):
        os.dup2(null, fd)
    os.close(null)
    sys.stdin = io.StringIO("")
    output = _Capped(config["printed"])
    sys.stdout = sys.stderr = output
    _set_limits(config.get("limits", {}))
    here = os.path.dirname(os.path.abspath(__file__))
    sys.path[:0] = [here] + [p for p in config.get("paths", []) if p not in sys.path]
    import wire  # numpy comes with it, inside the limits

    sys.path.remove(here)
    sys.modules["grader"] = _stand_in_grader()
    sys.modules["grader.mine"] = sys.modules["grader"].mine
    sys.meta_path.insert(0, _Blocked())
    os._exit = _refuse_exit
    os.kill, os.killpg = _guard_kill(os.kill, os.killpg)
    if config.get("cwd"):
        os.chdir(config["cwd"])
    Child.memory_limit = config.get("limits", {}).get("memory") or 0
    if "numpy.random" in sys.modules:
        # A forked child would otherwise draw the same numbers as every other one.
        sys.modules["numpy.random"].seed()
    Child(protocol_in, protocol_out, wire, output).serve(walls)


# -- the template: one per grading worker, forked once per submission -------------------
#
# Started like a child, but with ``"template": true`` in its CONFIG, it imports what a
# child needs (numpy, through ``wire``) and nothing of any learner's, then waits on the
# control socket (the CONFIG's ``"control"`` descriptor) for requests of its grading
# worker, one datagram each: ``{"op": "fork", "config": {...}}`` with the child's three
# pipes and its cgroups' ``cgroup.procs`` files as descriptors, answered ``{"pid": n}``
# with a pidfd of the child; ``{"op": "reap", "pid": n}``, answered ``{"status": s}``
# (None while it runs). A forked child puts its walls up itself (``_walled``) before it
# reads its first cell. The template runs no learner code and keeps no learner's data: a
# child is a copy of it as it was before any learner.

CLONE_NEWNS = 0x00020000
CLONE_NEWUTS = 0x04000000
CLONE_NEWIPC = 0x08000000
CLONE_NEWPID = 0x20000000
CLONE_NEWNET = 0x40000000
MS_RDONLY, MS_NOSUID, MS_NODEV, MS_NOEXEC, MS_REMOUNT, MS_BIND = 1, 2, 4, 8, 32, 4096
MS_REC, MS_PRIVATE = 1 << 14, 1 << 18
PR_SET_PDEATHSIG = 1


def _libc():
    import ctypes

    libc = ctypes.CDLL(None, use_errno=True)
    return libc, ctypes


def _call(result, what):
    if result < 0:
        import ctypes

        number = ctypes.get_errno()
        raise OSError(number, f"{what}: {os.strerror(number)}")


def _mount(source, target, kind, flags, data=None):
    libc, ctypes = _libc()
    encode = lambda text: None if text is None else text.encode()  # noqa: E731
    _call(
        libc.mount(
            encode(source), encode(target), encode(kind), ctypes.c_ulong(flags), encode(data)
        ),
        f"mount {target}",
    )


def _template(config):
    import array
    import signal
    import socket

    here = os.path.dirname(os.path.abspath(__file__))
    sys.path[:0] = [here] + [p for p in config.get("paths", []) if p not in sys.path]
    import gc
    import resource  # noqa: F401  (every child sets its rlimits)

    import confine  # noqa: F401  (the fallback's walls, ready for every child)
    import wire  # noqa: F401  (numpy with it: what every child would import first)

    sys.path.remove(here)
    # What is here now stays unchanged in every child: the collector leaves it alone, so a
    # child does not copy the template's pages by touching its objects.
    gc.collect()
    gc.freeze()
    libc, _ = _libc()
    libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if config.get("namespaces"):
        # A child made by a first fork that then ends (_fork_twice) stays the template's.
        libc.prctl(confine.PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0)
    # Each child's pid namespace is made by unsharing it here, forking, and coming back to
    # this one (so that the next unshare makes a fresh one again), where the template may
    # come back: not in a user namespace nested below its pid namespace's (bubblewrap's
    # --disable-userns), where a first fork unshares and forks the child instead.
    own_pids = None
    if config.get("namespaces"):
        own_pids = os.open("/proc/self/ns/pid", os.O_RDONLY)
        if not _can_return(own_pids):
            os.close(own_pids)
            own_pids = None
    program = None
    if config.get("seccomp"):
        with open(config["seccomp"], "rb") as file:
            program = file.read()
    control = socket.socket(fileno=config["control"])
    tracked = set()
    while True:
        if not tracked:
            _reap_untracked()
        try:
            data, ancillary, _, _ = control.recvmsg(1 << 20, socket.CMSG_SPACE(64 * 4))
        except InterruptedError:
            continue
        if not data:
            return
        fds = array.array("i")
        for level, kind, payload in ancillary:
            if level == socket.SOL_SOCKET and kind == socket.SCM_RIGHTS:
                fds.frombytes(payload[: len(payload) - len(payload) % fds.itemsize])
        fds = list(fds)
        try:
            request = json.loads(data)
            if request["op"] == "fork":
                pid = _fork(control, request["config"], fds, program, own_pids)
                tracked.add(pid)
                pidfd = os.pidfd_open(pid)
                try:
                    control.sendmsg(
                        [json.dumps({"pid": pid}).encode()],
                        [(socket.SOL_SOCKET, socket.SCM_RIGHTS, array.array("i", [pidfd]))],
                    )
                finally:
                    os.close(pidfd)
            elif request["op"] == "reap":
                pid = int(request["pid"])
                status = None
                if pid in tracked:
                    done, status = os.waitpid(pid, os.WNOHANG)
                    if done:
                        tracked.discard(pid)
                    else:
                        status = None
                control.send(json.dumps({"status": status}).encode())
            else:
                control.send(json.dumps({"error": f"unknown op {request['op']!r}"}).encode())
        except Exception as exc:  # a bad request answers an error; the template goes on
            control.send(json.dumps({"error": f"{type(exc).__name__}: {exc}"}).encode())
        finally:
            for fd in fds:
                os.close(fd)


def _fork_twice(control, config, fds, program):
    """A first fork unshares the pid namespace, forks the child (its pid 1) and ends."""
    read_end, write_end = os.pipe()
    first = os.fork()
    if first == 0:
        code = 70
        try:
            os.close(read_end)
            libc, _ = _libc()
            _call(libc.unshare(CLONE_NEWPID), "unshare (pid)")
            pid = os.fork()
            if pid == 0:
                os.close(write_end)
                _become(control, config, fds, program)
            os.write(write_end, str(pid).encode())
            code = 0
        finally:
            os._exit(code)
    os.close(write_end)
    try:
        os.waitpid(first, 0)
        text = os.read(read_end, 64)
    finally:
        os.close(read_end)
    if not text:
        raise RuntimeError("the child could not be made (unshare failed)")
    return int(text)


def _reap_untracked():
    """Reap what is left of earlier children (a fallback learner's orphans): none is tracked."""
    while True:
        try:
            pid, _ = os.waitpid(-1, os.WNOHANG)
        except ChildProcessError:
            return
        if pid == 0:
            return


def _can_return(own_pids):
    """Whether this process can unshare a pid namespace and come back (tried in a fork)."""
    probe = os.fork()
    if probe == 0:
        libc, _ = _libc()
        ok = libc.unshare(CLONE_NEWPID) == 0 and libc.setns(own_pids, CLONE_NEWPID) == 0
        os._exit(0 if ok else 1)
    _, status = os.waitpid(probe, 0)
    return os.waitstatus_to_exitcode(status) == 0


def _fork(control, config, fds, program, own_pids):
    """Fork one child; return its pid (pid 1 of a pid namespace of its own under bubblewrap)."""
    if not config.get("namespaces"):
        pid = os.fork()
        if pid == 0:
            _become(control, config, fds, program)
        return pid
    libc, _ = _libc()
    if own_pids is None:
        return _fork_twice(control, config, fds, program)
    _call(libc.unshare(CLONE_NEWPID), "unshare (pid)")
    try:
        pid = os.fork()
        if pid == 0:
            _become(control, config, fds, program)
    finally:
        if libc.setns(own_pids, CLONE_NEWPID) < 0:
            # Its next child would share a pid namespace: this template ends, and the
            # grader starts another.
            os.write(2, b"the template could not return to its pid namespace\n")
            os._exit(75)
    return pid


def _init(child):
    """Reap every process of the namespace; end as ``child`` ended (128 + a signal)."""
    import signal

    null = os.open(os.devnull, os.O_RDWR)
    for fd in (0, 1, 2):
        os.dup2(null, fd)
    os.close(null)
    for number in range(1, signal.NSIG):
        try:
            signal.signal(number, signal.SIG_DFL)
        except (OSError, ValueError):
            pass
    while True:
        try:
            pid, status = os.waitpid(-1, 0)
        except ChildProcessError:
            os._exit(70)
        if pid == child:
            code = os.waitstatus_to_exitcode(status)
            os._exit(128 - code if code < 0 else code)


class _Unfit(Exception):
    """The child's limits leave it no room to run."""


def _become(control, config, fds, program):
    """In the forked child: walls up, then serve, and never return into the template."""
    try:
        walls = _walled(control, config, fds, program)
        _serve(config, walls)
    except BaseException as exc:
        text = (
            str(exc)
            if isinstance(exc, _Unfit)
            else f"the sandbox's walls could not be put up: {exc}"
        )
        try:
            os.write(2, f"{text}\n".encode())
        except OSError:
            pass
        os._exit(3)
    os._exit(0)


def _walled(control, config, fds, program):
    """Join the cgroups, take the pipes, build the filesystem, drop every privilege."""
    import confine

    control.close()
    stdin, stdout, stderr, *groups = fds
    for fd in groups:
        os.write(fd, b"0")
    os.setsid()
    for fd, target in ((stdin, 0), (stdout, 1), (stderr, 2)):
        os.dup2(fd, target)
    os.closerange(3, confine.max_fd())
    limit = config.get("limits", {}).get("memory")
    with open("/proc/self/statm") as file:
        held = int(file.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    if limit and held > limit:
        # A fresh interpreter would not start under it; a copy of the template would fail
        # at its first allocation.
        raise _Unfit(
            f"the memory limit ({limit >> 20} MiB) is below what Python and numpy "
            f"already hold ({held >> 20} MiB)"
        )
    walls = []
    if config.get("namespaces"):
        # This process is pid 1 of a fresh pid namespace; now fresh mount, network, ipc and
        # uts ones too. The template's own filesystem view (bubblewrap's) is copied and made
        # private, then every place it could write is new: /proc of its own pids, an empty
        # /tmp and home.
        libc, _ = _libc()
        _call(libc.unshare(CLONE_NEWNS | CLONE_NEWUTS | CLONE_NEWIPC | CLONE_NEWNET), "unshare")
        _mount(None, "/", None, MS_REC | MS_PRIVATE)
        _mount("proc", "/proc", "proc", MS_NOSUID | MS_NODEV | MS_NOEXEC)
        for name in ("sys", "sysrq-trigger", "irq", "bus"):
            # Read-only, as bubblewrap leaves them (the uid could not write them anyway).
            path = f"/proc/{name}"
            if os.path.exists(path):
                _mount(path, path, None, MS_BIND | MS_REC)
                _mount(None, path, None, MS_BIND | MS_REMOUNT | MS_RDONLY | MS_REC)
        size = int(config["tmpfs"])
        for path, mode in (("/tmp", "1777"), (config["home"], "0777")):
            _mount("tmpfs", path, "tmpfs", MS_NOSUID | MS_NODEV, f"size={size},mode={mode}")
        os.chdir(config["home"])
        walls.append("namespaces")
        uid = config.get("uid")
        if uid is not None:
            confine.drop_user(uid, uid, False, bounding=True)
            walls.append("uid")
        else:
            walls.append("user namespace")
        confine.drop_capabilities()
        confine.no_new_privs()
        if program is not None:
            confine.load_seccomp(program)
            walls.append("seccomp")
        # The learner's code is not pid 1, which would ignore the kernel's SIGXCPU and
        # SIGXFSZ: this process stays as the namespace's init, as bubblewrap's does.
        pid = os.fork()
        if pid:
            _init(pid)
        return walls
    walls = _confine(config)
    # Dies with its template. (Not inherited across a fork, and cleared by a change of uid:
    # set here, after it.)
    libc, _ = _libc()
    libc.prctl(PR_SET_PDEATHSIG, 9, 0, 0, 0)
    return walls


if __name__ == "__main__":
    main(sys.argv)
