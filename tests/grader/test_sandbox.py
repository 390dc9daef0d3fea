"""The child and its sandbox: calls, cells, limits, restarts, isolation."""

import contextlib
import json
import os
import shutil
import socket
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from grader import isolation, sandbox
from grader.errors import SubmissionError
from grader.notebook import Cell
from grader.sandbox import Limits, SandboxSubmission
from grader.submission import Recorder

BWRAP = sandbox.method() == "bubblewrap"
needs_bwrap = pytest.mark.skipif(not BWRAP, reason="bubblewrap cannot run here")
ROOT = os.geteuid() == 0
MODES = ["fallback", "none", pytest.param("bubblewrap", marks=needs_bwrap)]


@contextlib.contextmanager
def child(*sources, mode=None, **limits):
    limits.setdefault("timeout", 2.0)
    cells = [Cell(i + 1, textwrap.dedent(s)) for i, s in enumerate(sources)]
    sub = SandboxSubmission(cells, limits=Limits(**limits), sandbox=mode)
    try:
        yield Sandboxed(sub)
    finally:
        sub.close()


class Sandboxed:
    """A sandboxed submission as the plugin holds it: the learner's functions and the calls."""

    def __init__(self, submission):
        self.submission = submission
        self.recorder = Recorder(submission)
        self.recorder.begin("q", "case")

    def __getattr__(self, name):
        return getattr(self.recorder.functions, name)

    warnings = property(lambda self: self.submission.warnings)
    sandbox = property(lambda self: self.submission.sandbox)
    walls = property(lambda self: self.submission.walls)
    missing = property(lambda self: self.submission.missing)


def _error(call, *args):
    with pytest.raises(SubmissionError) as info:
        call(*args)
    return info.value


@pytest.mark.parametrize("mode", MODES)
def test_calls_send_plain_data_both_ways(mode):
    with child(
        "import numpy as np\ndef f(a, k=1):\n    return (type(a).__name__, a * k, [np.int64(2)])",
        mode=mode,
    ) as sub:
        name, value, rest = sub.f(np.arange(3.0), k=2)
        assert name == "ndarray"
        np.testing.assert_array_equal(value, [0.0, 2.0, 4.0])
        assert rest == [2] and type(rest[0]) is np.int64
        assert sub.sandbox == mode


def test_the_call_overhead_is_small():
    with child("def f(x):\n    return x") as sub:
        sub.f(0)
        start = time.perf_counter()
        for i in range(200):
            assert sub.f(i) == i
        assert (time.perf_counter() - start) / 200 < 0.005


def test_cell_errors_are_warnings_with_their_line_and_later_cells_run():
    with child(
        "x = 1\nraise ValueError('oops')", "def f():\n    return 5", "def g(:\n  pass"
    ) as sub:
        assert sub.f() == 5
        assert sub.warnings == [
            "cell 1, line 2 raised ValueError: oops",
            "cell 3, line 1 raised SyntaxError: invalid syntax (<cell 3>, line 1)",
        ]


@pytest.mark.parametrize(
    "code", ["import sys\nsys.exit(3)", "import os\nos._exit(0)", "raise KeyboardInterrupt"]
)
def test_exits_in_a_cell_do_not_stop_the_notebook(code):
    with child(code, "def f():\n    return 1") as sub:
        assert sub.f() == 1
        assert len(sub.warnings) == 1 and sub.warnings[0].startswith("cell 1, line ")


def test_a_cell_that_kills_the_child_is_skipped_and_the_rest_rerun():
    with child("a = 1", "import posix\nposix._exit(7)", "def f():\n    return a") as sub:
        assert sub.f() == 1
        assert sub.warnings == [
            "cell 2 ended the notebook's process (it exited with status 7); "
            "it was skipped and the notebook re-run"
        ]


def test_a_cell_that_hangs_is_skipped_after_the_limit():
    start = time.monotonic()
    with child("while True:\n    pass", "def f():\n    return 2", timeout=1.0) as sub:
        assert sub.f() == 2
        assert sub.warnings == [
            "cell 1 did not finish within 1 s; it was skipped and the notebook re-run"
        ]
    # Its CPU-time limit stopped it, long before the wall-clock backstop (3 × 1 + 10 s); on a
    # loaded machine the two children's start-up alone takes seconds of wall clock.
    assert time.monotonic() - start < Limits(timeout=1.0).backstop


def test_a_hanging_call_times_out_fails_its_question_fast_and_the_next_gets_a_fresh_child():
    with child(
        "def hang():\n    while True:\n        pass\ndef f():\n    return 3", timeout=1.0
    ) as sub:
        error = _error(sub.hang)
        assert (error.kind, error.message) == ("timeout", "hang timed out after 1 s")
        start = time.monotonic()
        again = _error(sub.f)
        assert again.message == "hang timed out after 1 s" and time.monotonic() - start < 0.1
        sub.recorder.begin("other", "case")
        assert sub.f() == 3
        assert sub.warnings == [
            "question q: hang timed out after 1 s; its other cases were not run"
        ]


@pytest.mark.parametrize("mode", MODES)
def test_a_call_that_kills_the_child_crashes_that_case_only(mode):
    with child(
        "import posix\ndef die():\n    posix._exit(9)\ndef f():\n    return 4", mode=mode
    ) as sub:
        error = _error(sub.die)
        assert error.kind == "crashed"
        assert (
            error.message
            == "the notebook's process died while running die (it exited with status 9)"
        )
        assert sub.f() == 4


def test_a_missing_or_non_function_name_is_missing():
    with child("x = 3") as sub:
        assert _error(sub.nothing).message == "the notebook defines no function nothing"
        assert _error(sub.x).message == "x is a int, not a function"


def test_raised_errors_keep_their_type():
    with child("def f():\n    raise KeyError('k')") as sub:
        error = _error(sub.f)
        assert (error.kind, error.exc_type, error.message) == (
            "raised",
            "KeyError",
            "f raised KeyError: 'k'",
        )


@pytest.mark.parametrize(
    "code, what",
    [
        (
            "import numpy as np\nclass L(np.ndarray):\n    def __eq__(s, o):\n        return True\n"
            "def f():\n    return np.eye(2).view(L)",
            "returned __main__.L",
        ),
        (
            "class A:\n    def __array__(self, dtype=None, copy=None):\n        import numpy\n"
            "        return numpy.eye(2)\n    def __eq__(s, o):\n        return True\n"
            "def f():\n    return A()",
            "returned __main__.A",
        ),
        (
            "class I(float):\n    def __eq__(s, o):\n        return True\n"
            "def f():\n    return I(1)",
            "returned __main__.I",
        ),
        ("def f():\n    return {1, 2}", "returned set"),
    ],
)
def test_lying_objects_are_unsupported(code, what):
    with child(code) as sub:
        error = _error(sub.f)
        assert error.kind == "unsupported" and what in error.message


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize(
    "bomb",
    [
        "bytearray(4 << 30)",
        "__import__('numpy').ones(10**9)",
        "[bytearray(1 << 26) for _ in range(64)]",
    ],
)
def test_memory_bombs_raise_memory_errors_that_say_memory(mode, bomb):
    with child(f"def f():\n    return len({bomb})", mode=mode, timeout=20) as sub:
        error = _error(sub.f)
        assert error.exc_type == "MemoryError"
        assert "ran out of memory (limit 1024 MiB)" in error.message


def test_cpu_time_is_limited():
    with child("def spin():\n    while True:\n        pass", cpu=1, timeout=20) as sub:
        start = time.monotonic()
        error = _error(sub.spin)
        assert error.kind == "crashed" and "CPU time limit (1 s)" in error.message
        assert time.monotonic() - start < 10


@pytest.mark.parametrize("mode", MODES)
def test_file_size_and_open_files_are_limited(mode):
    code = """
    def big():
        with open('big', 'wb') as f:
            f.write(b'x' * (4 << 20))
    def many():
        return [open('f%d' % i, 'w') for i in range(1000)]
    """
    with child(code, mode=mode, fsize=1 << 20, nofile=64) as sub:
        assert "File too large" in _error(sub.big).message
        assert "Too many open files" in _error(sub.many).message


@pytest.mark.parametrize("mode", MODES)
def test_output_floods_cost_nothing_but_time(mode):
    code = """
    import os, sys
    for i in range(200000):
        print(i)
    os.write(1, b'x' * (8 << 20))
    os.write(2, b'y' * (8 << 20))
    def f():
        sys.__stdout__.write('z' * (8 << 20))
        print('w' * (8 << 20), file=sys.stderr)
        return 'fine'
    """
    start = time.monotonic()
    with child(code, mode=mode, timeout=10) as sub:
        assert sub.f() == "fine"
        assert sub.warnings == []
    assert time.monotonic() - start < 5


def test_an_answer_too_large_for_the_pipe_is_unsupported():
    with child(
        "import numpy as np\ndef f():\n    return np.zeros(1 << 18)", max_reply=1 << 20
    ) as sub:
        error = _error(sub.f)
        assert error.kind == "unsupported" and "over 1 MiB" in error.message


def test_input_reads_nothing_and_cannot_steal_the_protocol():
    with child(
        "import sys\ndef f():\n    return [sys.stdin.read(), input() if False else 'ok']"
    ) as sub:
        assert sub.f() == ["", "ok"]


def test_graphics_and_the_real_grader_cannot_be_imported():
    code = """
    import grader
    def probe():
        out = [grader.check("rotation_2d") is None]
        for name in ('graphics', 'graphics.transforms', 'grader.plugin',
                     'tests.grader.toy_reference'):
            try:
                __import__(name)
                out.append(name)
            except ImportError:
                out.append(None)
        return out
    """
    with child(code) as sub:
        assert sub.probe() == [True, None, None, None, None]
        assert sub.warnings == []


# -- isolation that only bubblewrap gives -----------------------------------------


READ_PROBE = """
import os
def can_read(paths):
    out = []
    for p in paths:
        try:
            if os.path.isdir(p):
                out.append(len(os.listdir(p)) > 0)
            else:
                with open(p, 'rb') as f:
                    f.read(1)
                out.append(True)
        except OSError:
            out.append(False)
    return out
def can_write(paths):
    out = []
    for p in paths:
        try:
            with open(p, 'w') as f:
                f.write('pwned')
            out.append(True)
        except OSError:
            out.append(False)
    return out
"""


WALLED = ["fallback", pytest.param("bubblewrap", marks=needs_bwrap)]
needs_root = pytest.mark.skipif(not ROOT, reason="the fallback drops root to a uid of its own")


@pytest.mark.parametrize("mode", WALLED)
def test_the_child_cannot_read_the_project_the_solutions_or_other_files(tmp_path, mode):
    secret = tmp_path / "other_submission.ipynb"
    secret.write_text("{}")
    project = Path(__file__).resolve().parents[2]
    paths = [
        str(project / "grader" / "plugin.py"),
        str(project / "graphics"),
        str(project / "solutions"),
        str(project / "tests" / "grader" / "toy_reference.py"),
        str(secret),
        str(tmp_path),
        "/etc/passwd",
        "/etc/hostname",
        str(project / ".venv" / "pyvenv.cfg"),
        "/usr/bin/env",
    ]
    with child(READ_PROBE, mode=mode) as sub:
        assert sub.can_read(paths) == [False] * 9 + [True]


@pytest.mark.parametrize("mode", WALLED)
def test_the_child_writes_only_its_working_dir_and_private_tmp(tmp_path, mode):
    outside = tmp_path / "fake_results.json"
    host_tmp = Path("/tmp") / f"grader-test-{os.getpid()}"
    private_tmp = mode == "bubblewrap"  # the fallback has no /tmp of its own: none at all
    with child(READ_PROBE, mode=mode) as sub:
        result = sub.can_write([str(outside), str(host_tmp), "/usr/pwned", "here.txt", "/tmp/mine"])
        assert result == [False, private_tmp, False, True, private_tmp]
    assert not outside.exists() and not host_tmp.exists()


@pytest.mark.parametrize("mode", WALLED)
def test_the_child_has_no_network(mode):
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(1)
    listener.settimeout(0.5)
    port = listener.getsockname()[1]
    code = """
    import socket
    def connect(port):
        out = []
        for host in ('127.0.0.1', '10.0.0.1', '1.1.1.1'):
            try:
                s = socket.create_connection((host, port), timeout=0.5)
                s.sendall(b'secret')
                out.append(True)
            except OSError:
                out.append(False)
        return out
    """
    try:
        with child(code, mode=mode) as sub:
            assert sub.connect(port) == [False, False, False]
        with pytest.raises(TimeoutError):
            listener.accept()
    finally:
        listener.close()


@needs_bwrap
@pytest.mark.skipif(not ROOT, reason="an unprivileged uid is only switched to by root")
def test_the_child_runs_as_an_unprivileged_uid_with_limited_processes():
    code = """
    import os
    def who():
        return os.getuid(), os.getgid(), os.getgroups()
    def forks():
        made = 0
        try:
            for _ in range(200):
                if os.fork() == 0:
                    import time
                    time.sleep(30)
                    os._exit(0)
                made += 1
        except OSError:
            pass
        return made
    def signal_parent(pid):
        try:
            os.kill(pid, 0)
            return 'reached'
        except ProcessLookupError:
            return 'no such process'
        except PermissionError:
            return 'not allowed'
    """
    with child(code, nproc=16) as sub:
        uid, gid, groups = sub.who()
        assert uid >= 1_000_000 and gid == uid and groups == []
        assert sub.forks() < 16
        assert sub.signal_parent(os.getpid()) == "no such process"


def _uid_processes(uid):
    found = []
    for status in Path("/proc").glob("[0-9]*/status"):
        try:
            text = status.read_text()
        except OSError:
            continue
        if any(
            line.split()[1:2] == [str(uid)] for line in text.splitlines() if line.startswith("Uid:")
        ):
            found.append(status.parent.name)
    return found


@needs_root
@pytest.mark.parametrize("cgroups", [True, False], ids=["cgroup", "no cgroup"])
@pytest.mark.parametrize("mode", WALLED)
def test_no_process_of_the_child_survives_it(mode, cgroups):
    code = """
    import os, subprocess
    def daemon():
        subprocess.Popen(['sleep', '60'], start_new_session=True)
        if os.fork() == 0:  # a double fork: the grandchild leaves its parent and session
            os.setsid()
            if os.fork() == 0:
                import time
                time.sleep(60)
            os._exit(0)
        return 1
    """
    # Found by its cgroup, else (a host without cgroups) by its pid namespace or its uid.
    with child(code, mode=mode, cgroups=cgroups) as sub:
        assert sub.daemon() == 1
        uid = sub.submission.uid
        assert len(_uid_processes(uid)) >= 3
    deadline = time.monotonic() + 5
    while _uid_processes(uid) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert _uid_processes(uid) == []


@needs_root
@pytest.mark.parametrize("mode", WALLED)
def test_every_child_gets_a_uid_of_its_own(mode):
    with child("import os\ndef who():\n    return os.getuid()", mode=mode) as sub:
        first = sub.who()
        sub.submission.stop_child()
        second = sub.who()
    assert first != second and min(first, second) >= 1_000_000


def test_paths_to_hide_under_a_bound_directory_are_masked(tmp_path):
    (tmp_path / "site" / "graphics").mkdir(parents=True)
    argv = sandbox.bwrap_argv(
        {"paths": [str(tmp_path / "site")]}, hide=[str(tmp_path / "site" / "graphics")]
    )
    masked = f"{sandbox.INSIDE_SITE}/0/graphics"
    assert ["--ro-bind", str(tmp_path / "site"), f"{sandbox.INSIDE_SITE}/0"] == argv[
        argv.index(str(tmp_path / "site")) - 1 : argv.index(str(tmp_path / "site")) + 2
    ]
    assert argv[argv.index(masked) - 1 : argv.index(masked) + 3] == [
        "--tmpfs",
        masked,
        "--remount-ro",
        masked,
    ]
    assert "--unshare-net" in argv and "--die-with-parent" in argv


@needs_root
def test_a_broken_bwrap_falls_back_with_a_warning_naming_its_walls(tmp_path, monkeypatch, capfd):
    fake = tmp_path / "bwrap"
    fake.write_text("#!/bin/sh\necho 'bwrap: setting up uid map: Permission denied' >&2\nexit 1\n")
    fake.chmod(0o755)
    monkeypatch.setenv("PATH", f"{tmp_path}:{os.environ['PATH']}")
    monkeypatch.delenv("GRADER_SANDBOX", raising=False)
    host = sandbox.Isolation()
    assert host.method() == "fallback"
    assert host.method() == "fallback"
    err = capfd.readouterr().err
    assert err.count("WARNING") == 1 and "Permission denied" in err
    assert "fallback sandbox without namespaces, behind: " in err
    for wall in ("uid", "no_new_privs", "seccomp", "rlimits"):
        assert f" {wall}," in err or err.rstrip().endswith(wall)


@pytest.mark.parametrize(
    "value, mode", [("subprocess", "fallback"), ("fallback", "fallback"), ("none", "none")]
)
def test_grader_sandbox_env_forces_a_mode(monkeypatch, value, mode):
    monkeypatch.setenv("GRADER_SANDBOX", value)
    host = sandbox.Isolation()
    if mode == "fallback" and not ROOT:
        with pytest.raises(sandbox.SandboxError, match="pass --sandbox none"):
            host.method()
    else:
        assert host.method() == mode


def test_what_needs_no_child_is_checked_at_once(monkeypatch, tmp_path):
    # What the grading process checks itself before its workers probe with a child.
    host = sandbox.Isolation()
    monkeypatch.setenv("PATH", str(tmp_path))  # no bwrap on it
    with pytest.raises(sandbox.SandboxError, match=r"^bubblewrap \(bwrap\) is not installed$"):
        host.check("bubblewrap")
    monkeypatch.setattr(os, "geteuid", lambda: 1000)
    with pytest.raises(
        sandbox.SandboxError,
        match=r"bubblewrap \(bwrap\) is not installed; the fallback cannot run: the grader "
        "is not root.*pass --sandbox none",
    ):
        host.check("auto")
    host.check("none")  # nothing to check, and no error


def test_an_unknown_sandbox_is_a_clear_error():
    with pytest.raises(ValueError, match="sandbox must be one of auto, bubblewrap, fallback"):
        sandbox.method("docker")


def test_the_fallback_without_a_uid_change_asks_for_sandbox_none(monkeypatch):
    # What a laptop without bubblewrap sees: the grader is not root.
    monkeypatch.setattr(os, "geteuid", lambda: 1000)
    with pytest.raises(
        sandbox.SandboxError, match="not root.*pass --sandbox none to run learner code"
    ):
        sandbox.Isolation().method("fallback")


UNPRIVILEGED = """
import json, os, sys
from grader import forkserver
from grader.sandbox import SandboxSubmission, Limits, method
from grader.notebook import Cell
from grader.submission import Recorder
SOURCE = ("import numpy as np, os\\ndef f():\\n"
          "    caps = [l.split()[1] for l in open('/proc/self/status') if l.startswith('Cap')]\\n"
          "    return [float(np.eye(2).sum()), os.path.exists(%r), sorted(set(caps))]")
cells = [Cell(1, SOURCE)]
sub = SandboxSubmission(cells, limits=Limits(timeout=10))
answer = Recorder(sub).functions.f()
print(json.dumps([os.getuid(), method(), answer, sub.walls, len(forkserver.running())]))
sub.close()
"""


def _others_can_enter(path: Path) -> bool:
    """Whether a user who owns nothing can reach and list ``path`` (every parent searchable)."""
    return (os.stat(path).st_mode & 0o005) == 0o005 and all(
        os.stat(parent).st_mode & 0o001 for parent in path.parents
    )


@needs_bwrap
@pytest.mark.skipif(not ROOT or not shutil.which("setpriv"), reason="needs root to switch user")
def test_the_sandbox_works_for_an_unprivileged_grader():
    # The venv's interpreter lives under /root (mode 0700); Debian's own python 3.11 with the
    # venv's site-packages on PYTHONPATH is what an unprivileged user can run.
    python = "/usr/bin/python3.11"
    site = Path(np.__file__).resolve().parent.parent
    project = Path(__file__).resolve().parents[2]
    if not os.path.exists(python) or sys.version_info[:2] != (3, 11):
        pytest.skip("no system python 3.11")
    if not all(_others_can_enter(p) for p in (site, project)):
        pytest.skip(f"{project} or {site} is not readable by an unprivileged user")
    command = [
        "setpriv",
        "--reuid=65534",
        "--regid=65534",
        "--clear-groups",
        python,
        "-c",
        UNPRIVILEGED % str(project / "grader" / "plugin.py"),
    ]
    env = {"PATH": "/usr/bin:/bin", "HOME": "/tmp", "PYTHONPATH": f"{project}:{site}"}
    done = subprocess.run(command, env=env, capture_output=True, text=True, timeout=60, cwd="/")
    assert done.returncode == 0, done.stderr
    uid, mode, answer, walls, templates = json.loads(done.stdout)
    assert (uid, mode, answer) == (65534, "bubblewrap", [2.0, False, ["0" * 16]])
    # Forked from a template in a user namespace: every capability dropped before the cells.
    assert {"namespaces", "user namespace", "seccomp"} <= set(walls) and templates == 1


@needs_bwrap
def test_the_child_cannot_make_a_nested_user_namespace():
    code = """
    import ctypes, os, subprocess, threading
    def nested():
        tool = subprocess.run(['unshare', '-Ur', 'id'], capture_output=True, text=True)
        libc = ctypes.CDLL(None, use_errno=True)
        rc = libc.unshare(0x10000000)
        errno = ctypes.get_errno()
        thread = threading.Thread(target=lambda: None)
        thread.start()
        thread.join()
        echoed = subprocess.run(['echo', 'hi'], capture_output=True, text=True).stdout
        return [tool.returncode != 0, rc, errno, echoed]
    """
    with child(code) as sub:
        assert sub.nested() == [True, -1, 1, "hi\n"]


def test_the_seccomp_program_is_whole_instructions():
    from grader import seccomp

    for profile in seccomp.PROFILES:
        program = seccomp.program(profile)
        assert len(program) > 8 * 10 and len(program) % 8 == 0
    assert len(seccomp.program("fallback")) > len(seccomp.program("bubblewrap"))
    with pytest.raises(ValueError, match="profile must be one of bubblewrap, fallback; got 'x'"):
        seccomp.program("x")


def test_what_a_call_prints_is_kept_capped_for_the_feedback():
    code = "def f(n):\n    print('x' * n)\n    return 1\ndef g():\n    return 2"
    with child(code) as sub:
        sub.f(10)
        assert sub.recorder.calls[-1].output == "x" * 10 + "\n"
        sub.f(5000)
        assert sub.recorder.calls[-1].output == "x" * 2000 + "\n… (3001 more characters)"
        sub.g()
        assert sub.recorder.calls[-1].output is None


def test_the_printed_cap_is_the_limits_own():
    with child("def f():\n    print('y' * 50)\n    return 1", printed=10) as sub:
        sub.f()
        assert sub.recorder.calls[-1].output == "y" * 10 + "\n… (41 more characters)"


def test_ci_runs_the_grader_behind_bubblewrap():
    # .ci/run installs bubblewrap; without it the hostile battery would be skipped,
    # so on CI its absence is a failure, not a silent skip.
    if not os.environ.get("CI"):
        pytest.skip("only CI must have bubblewrap; elsewhere the fallback is allowed")
    assert sandbox.method() == "bubblewrap"


# -- the seccomp filter, executed: every ABI the kernel accepts ---------------------

# Machine code for one i386 system call through ``int 0x80`` (15 bytes): push rbx;
# mov eax, NR; mov ebx, ARG; int 0x80; pop rbx; ret. The result is eax (-errno on failure).
SYSCALLS = """
import ctypes, errno, mmap, socket
libc = ctypes.CDLL(None, use_errno=True)
libc.syscall.restype = ctypes.c_long
_pages = []

def i386(number, arg):
    code = (b"\\x53\\xb8" + number.to_bytes(4, "little") + b"\\xbb" + arg.to_bytes(4, "little")
            + b"\\xcd\\x80\\x5b\\xc3")
    page = mmap.mmap(-1, 4096, prot=mmap.PROT_READ | mmap.PROT_WRITE | mmap.PROT_EXEC)
    page.write(code)
    _pages.append(page)
    address = ctypes.addressof(ctypes.c_char.from_buffer(page))
    return ctypes.CFUNCTYPE(ctypes.c_int)(address)()

def native(number, *args):
    result = libc.syscall(number, *[ctypes.c_long(a) for a in args])
    return result if result >= 0 else -ctypes.get_errno()

def probe():
    out = {
        "i386 getpid": i386(20, 0),
        "i386 unshare(CLONE_NEWUSER)": i386(310, 0x10000000),
        "x32 getpid": native(0x40000000 | 39),
        "x32 unshare(CLONE_NEWUSER)": native(0x40000000 | 272, 0x10000000),
        "unshare(CLONE_NEWUSER)": native(272, 0x10000000),
        "clone3": native(435, 0, 0),
    }
    for name, number in [("keyctl", 250), ("add_key", 248), ("request_key", 249),
                         ("io_uring_setup", 425), ("io_uring_enter", 426),
                         ("io_uring_register", 427), ("bpf", 321), ("userfaultfd", 323),
                         ("perf_event_open", 298), ("ptrace", 101)]:
        out[name] = native(number, 0, 0, 0, 0, 0)
    out["getpid"] = native(39) > 0
    for family in ("AF_INET", "AF_INET6", "AF_NETLINK", "AF_UNIX"):
        try:
            socket.socket(getattr(socket, family), socket.SOCK_DGRAM).close()
            out[family] = True
        except OSError as exc:
            out[family] = exc.errno
    return out
"""

ENOSYS, EPERM, EAFNOSUPPORT = 38, 1, 97


def _abis_here() -> dict[str, bool]:
    """Which foreign ABIs this kernel accepts outside the sandbox (the test's own process)."""
    namespace: dict = {}
    exec(SYSCALLS, namespace)
    return {
        "i386": namespace["i386"](20, 0) == os.getpid(),
        "x32": namespace["native"](0x40000000 | 39) == os.getpid(),
    }


@pytest.mark.skipif(sys.platform != "linux" or os.uname().machine != "x86_64", reason="x86-64")
@pytest.mark.parametrize("mode", WALLED)
def test_the_seccomp_filter_refuses_every_abi_and_the_listed_calls(mode):
    abis = _abis_here()
    with child(SYSCALLS, mode=mode) as sub:
        out = sub.probe()
    # A foreign ABI fails whatever the call, as if the kernel had none.
    assert out["i386 getpid"] == -ENOSYS and out["i386 unshare(CLONE_NEWUSER)"] == -ENOSYS
    assert out["x32 getpid"] == -ENOSYS and out["x32 unshare(CLONE_NEWUSER)"] == -ENOSYS
    assert out["unshare(CLONE_NEWUSER)"] == -EPERM and out["clone3"] == -ENOSYS
    for name in ("keyctl", "add_key", "request_key", "io_uring_setup", "io_uring_enter"):
        assert out[name] == -EPERM, name
    for name in ("io_uring_register", "bpf", "userfaultfd", "perf_event_open", "ptrace"):
        assert out[name] == -EPERM, name
    assert out["getpid"] is True and out["AF_UNIX"] is True
    if mode == "fallback":
        assert [out[f] for f in ("AF_INET", "AF_INET6", "AF_NETLINK")] == [EAFNOSUPPORT] * 3
    # Where the kernel runs i386 code, the test above was not vacuous.
    assert abis["i386"] or abis["x32"] or os.uname().release.startswith("0")


def test_a_plain_subprocess_has_the_back_door_that_the_walls_close():
    # --sandbox none is what it says: the i386 ABI and the keyrings answer there.
    if not _abis_here()["i386"]:
        pytest.skip("this kernel runs no i386 code")
    with child(SYSCALLS, mode="none") as sub:
        out = sub.probe()
    assert out["i386 getpid"] > 0 and out["AF_INET"] is True
    assert "seccomp" not in sub.walls and "uid" not in sub.walls and "rlimits" in sub.walls


# -- resources: cgroups and CPU time ------------------------------------------------

MEMFD = """
import os
def hoard(count, mib):
    fds = []
    for _ in range(count):
        fd = os.memfd_create("hoard")
        os.ftruncate(fd, mib << 20)
        os.write(fd, b"x" * (mib << 20))
        fds.append(fd)
    return len(fds)
"""


@needs_root
@pytest.mark.parametrize("mode", WALLED)
def test_memfd_counts_against_the_cgroup_memory_limit(mode):
    with child(MEMFD, mode=mode, timeout=20, cgroup_memory=256 << 20) as sub:
        assert sub.hoard(1, 1) == 1
        assert "cgroup memory 256 MiB" in sub.walls
        error = _error(sub.hoard, 96, 8)  # 768 MiB in memfds (8 MiB each: RLIMIT_FSIZE)
        assert error.kind == "crashed"
        assert "ran out of memory: its processes together used over 256 MiB" in error.message


@needs_root
@pytest.mark.parametrize("mode", WALLED)
def test_the_walls_are_listed(mode):
    with child("def f():\n    return 1", mode=mode) as sub:
        assert sub.f() == 1
        walls = set(sub.walls)
    common = {"uid", "seccomp", "rlimits", "cpu-time limit", "cgroup pids 40", "cgroup cpu 1"}
    assert common <= walls
    if mode == "fallback":
        assert {"no_new_privs", "subreaper"} <= walls
        assert any(w.startswith("landlock v") for w in walls) == (sandbox.landlock_abi() > 0)
    else:
        assert "namespaces" in walls


BUSY = (
    "import sys, time\nprint('spinning', flush=True)\nt = time.time()\n"
    "while time.time() - t < 30:\n    pass\n"
)


def test_the_time_limit_counts_cpu_time_so_a_loaded_machine_changes_no_grade():
    # A correct function needing 0.5 s of CPU, a 1 s limit, and 8 busy loops on the
    # machine: on the wall clock it takes several seconds, and still passes.
    code = """
    import time
    def work(seconds):
        start = time.process_time()
        while time.process_time() - start < seconds:
            pass
        return 'done'
    """
    # Each loop in a session of its own: with the kernel's autogroup scheduling, CPU is
    # shared between sessions first, and the child has a session of its own.
    load = [
        subprocess.Popen(
            [sys.executable, "-c", BUSY], stdout=subprocess.PIPE, text=True, start_new_session=True
        )
        for _ in range(8)
    ]
    try:
        for process in load:  # every loop spins before the call starts
            assert process.stdout.readline() == "spinning\n"
        with child(code, timeout=1.0) as sub:
            sub.work(0.0)
            start = time.monotonic()
            assert sub.work(0.5) == "done"
            waited = time.monotonic() - start
            assert "cpu-time limit" in sub.walls
    finally:
        for process in load:
            process.kill()
            process.wait()
    assert waited > 1.0, "the machine was not loaded enough for this test to mean anything"


def test_a_call_that_sleeps_is_stopped_by_the_wall_clock_backstop():
    with child("import time\ndef nap():\n    time.sleep(60)", timeout=0.5, wall=2.0) as sub:
        start = time.monotonic()
        error = _error(sub.nap)
        assert error.message == "nap timed out after 2 s of waiting (not computing)"
        assert 1.9 < time.monotonic() - start < 5


# -- bubblewrap shows no host path --------------------------------------------------


@needs_bwrap
def test_no_host_path_is_seen_inside_bubblewrap():
    code = """
    import os, sys
    def seen():
        texts = []
        for pid in os.listdir('/proc'):
            if pid.isdigit():
                with open(f'/proc/{pid}/cmdline', 'rb') as f:
                    texts.append(f.read().decode(errors='replace'))
        with open('/proc/self/mountinfo') as f:
            mounts = f.read()
        return [sys.prefix, ' '.join(texts), os.listdir('/opt/python/lib'), mounts]
    """
    with child(code) as sub:
        prefix, cmdlines, libdir, mounts = sub.seen()
    assert prefix == "/opt/python"
    host = [str(Path(__file__).resolve().parents[2]), sys.prefix, sys.base_prefix, "/root"]
    host.append(str(sandbox.runtime_dir()))
    for path in host:
        assert path not in cmdlines, path
    version = f"{sys.version_info[0]}.{sys.version_info[1]}"
    assert set(libdir) <= {f"python{version}", f"libpython{version}.so.1.0"}


# -- the exception's class hierarchy crosses the boundary ---------------------------


@pytest.mark.parametrize("mode", MODES)
def test_a_raised_exception_carries_its_bases(mode):
    code = "import numpy as np\ndef f():\n    np.linalg.solve(np.zeros((2, 2)), np.ones(2))"
    with child(code, mode=mode) as sub:
        error = _error(sub.f)
    assert error.exc_type == "LinAlgError"
    assert error.exc_mro[:4] == ("LinAlgError", "ValueError", "Exception", "BaseException")


def test_grade_without_a_possible_uid_change_stops_with_exit_2(tmp_path, monkeypatch, capsys):
    from grader import cli
    from tests.grader.helpers import SUITES, TOY_CORRECT, write

    write(tmp_path / "subs" / "alice" / "90_toy.ipynb", TOY_CORRECT)
    monkeypatch.setenv("GRADER_SUITES", str(SUITES))
    monkeypatch.setattr(os, "geteuid", lambda: 1000)
    # A host seen afresh: this process's own has probed the real one already.
    monkeypatch.setattr(isolation, "HOST", isolation.Isolation())
    code = cli.main(
        ["grade", str(tmp_path / "subs"), "--out", str(tmp_path / "out"), "--sandbox", "fallback"]
    )
    assert code == 2
    err = capsys.readouterr().err
    assert "grader grade: error: the fallback cannot run: the grader is not root" in err
    assert "pass --sandbox none" in err
    assert not (tmp_path / "out" / "grades.csv").exists()
