"""Children forked from a template: each one as fresh and as walled in as a started one.

The sandbox's own tests (``test_sandbox.py``, ``test_hostile.py``) run through
the fork server already, since it is how every child is made here. These
tests are about what forking could add: something of one child left for the
next, a way from a child to its template, a template that outlives its
grader, and the fresh-interpreter path that stays for hosts without pidfds.
"""

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from grader import forkserver, isolation, sandbox
from grader.channel import ChildProcess, Deadline
from tests.grader.test_sandbox import MODES, ROOT, WALLED, child

pytestmark = pytest.mark.skipif(not forkserver.available(), reason="no pidfds here")


def _template_of(mode):
    found = [t for t in forkserver.running() if t.key[0] == mode]
    assert len(found) == 1, found
    return found[0]


LEAVE = """
import os, socket, stat
def leave(name):
    left = []
    for folder in ('/tmp', os.getcwd(), '/dev/shm', '/var/tmp'):
        try:
            with open(os.path.join(folder, name), 'w') as file:
                file.write('hello')
            left.append(folder)
        except OSError:
            pass
    try:
        server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        server.bind('\\0' + name)
        server.listen()
        left.append('abstract socket')
        globals()['kept'] = server
    except OSError:
        pass
    return left
def find(name):
    found = []
    for folder in ('/tmp', os.getcwd(), '/dev/shm', '/var/tmp'):
        if os.path.exists(os.path.join(folder, name)):
            found.append(folder)
    try:
        client = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        client.connect('\\0' + name)
        found.append('abstract socket')
    except OSError:
        pass
    return found
"""


@pytest.mark.parametrize("mode", WALLED)
def test_nothing_one_child_leaves_is_there_for_the_next(mode):
    name = f"left-by-the-last-{os.getpid()}-{time.monotonic_ns()}"
    with child(LEAVE, mode=mode) as first:
        left = first.leave(name)
        assert first.find(name) == left  # what it left, it sees itself
        with child(LEAVE, mode=mode) as second:
            assert second.find(name) == []
    # Its working directory and /tmp at least were writable: the test could have failed.
    assert len(left) >= 1


SPY = """
import ctypes, os, socket, stat
def spy(template_pid):
    libc = ctypes.CDLL(None, use_errno=True)
    open_fds = []
    for fd in range(256):
        try:
            mode = os.fstat(fd).st_mode
        except OSError:
            continue
        open_fds.append([fd, 'socket' if stat.S_ISSOCK(mode) else 'pipe' if stat.S_ISFIFO(mode)
                         else 'other'])
    signalled = libc.kill(template_pid, 0)
    libc.kill(-1, 9)
    try:
        processes = sorted(int(p) for p in os.listdir('/proc') if p.isdigit())
    except OSError:
        processes = None
    return [open_fds, signalled, processes]
"""


@pytest.mark.parametrize("mode", WALLED)
def test_a_child_holds_no_way_to_its_template(mode):
    with child("def f():\n    return 1", mode=mode) as first:
        assert first.f() == 1
    template = _template_of(mode)
    with child(SPY, mode=mode) as sub:
        open_fds, signalled, processes = sub.spy(template.proc.pid)
    # Only the pipes of the protocol and /dev/null: no control socket, nothing of the template.
    assert [kind for _, kind in open_fds].count("socket") == 0
    assert {kind for _, kind in open_fds} <= {"pipe", "other"}
    # The template's pid is no process it can signal (another pid namespace, or another uid).
    assert signalled == -1
    if mode == "bubblewrap":
        assert processes is not None and processes[0] == 1 and len(processes) <= 3
    # kill(-1, SIGKILL) reached none of the grader's processes: the template still forks.
    assert template.alive() and _template_of(mode) is template
    with child("def f():\n    return 2", mode=mode) as sub:
        assert sub.f() == 2


@pytest.mark.parametrize("mode", MODES)
def test_children_are_fresh_copies_not_one_process_reused(mode):
    code = "import os, numpy as np\ndef who():\n    return [os.getpid(), float(np.random.random())]"
    seen = []
    with child(code, mode=mode) as sub:
        for _ in range(3):
            seen.append(sub.who())
            sub.submission.stop_child()
    if mode == "bubblewrap":
        # Each child is the init-reaped process 2 of a pid namespace of its own.
        assert {pid for pid, _ in seen} == {2}
    else:
        assert len({pid for pid, _ in seen}) == 3
    # numpy's global generator is seeded afresh in each, as in a new interpreter.
    assert len({number for _, number in seen}) == 3


@pytest.mark.parametrize("mode", MODES)
def test_a_dead_template_is_replaced(mode):
    with child("def f():\n    return 1", mode=mode) as sub:
        assert sub.f() == 1
    template = _template_of(mode)
    os.kill(template.proc.pid, signal.SIGKILL)
    template.proc.wait(timeout=10)
    with child("def f():\n    return 3", mode=mode) as sub:
        assert sub.f() == 3
    assert _template_of(mode) is not template


OWNER = """
import sys, time
from grader.channel import ChildProcess, Deadline
child = ChildProcess(sys.argv[1])
child.ready(Deadline(60, 60))
from grader import forkserver
(template,) = forkserver.running()
groups = sorted({str(d) for d in child.cgroup.dirs.values()}) if child.cgroup else []
print(template.proc.pid, child.proc.pid, " ".join(groups), flush=True)
time.sleep(60)
"""

SWEEP = """
from grader.cgroups import CGroup
CGroup.create(memory=1 << 30, pids=40).remove()
"""


def _gone(pid, seconds=10):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        try:
            with open(f"/proc/{pid}/stat") as file:
                if file.read().rsplit(")", 1)[1].split()[0] == "Z":
                    return True
        except FileNotFoundError:
            return True
        time.sleep(0.05)
    return False


@pytest.mark.parametrize("mode", MODES)
def test_the_template_and_its_children_die_with_their_grading_process(mode):
    env = {**os.environ, "PYTHONPATH": os.getcwd()}
    owner = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(OWNER), mode],
        stdout=subprocess.PIPE,
        text=True,
        env=env,
        start_new_session=True,
    )
    try:
        template_pid, child_pid, *groups = owner.stdout.readline().split()
        assert not _gone(template_pid, 0.2) and not _gone(child_pid, 0.2)
        owner.kill()
        owner.wait(timeout=10)
        assert _gone(template_pid)
        assert _gone(child_pid)
        # Its child's groups outlive it (no one removed them), until the next grading
        # process makes a group beside them.
        assert all(os.path.isdir(g) for g in groups)
        subprocess.run([sys.executable, "-c", SWEEP], env=env, check=True, timeout=60)
        assert not any(os.path.isdir(g) for g in groups)
    finally:
        owner.kill()
        owner.stdout.close()


@pytest.mark.parametrize("mode", MODES)
def test_without_pidfds_a_child_is_a_fresh_interpreter(mode):
    if mode == "fallback" and not ROOT:
        pytest.skip("the fallback needs root")
    keep_read = mode == "fallback" and isolation.HOST.fallback_needs()[1]
    fresh = ChildProcess(mode, forked=False, keep_read=keep_read)
    try:
        fresh.ready(Deadline(60, 60))
        assert not isinstance(fresh.proc, forkserver.ForkedProcess)
        assert fresh.request({"op": "cell", "number": 1, "source": "x = 2"}, fresh.deadline())
        forked = ChildProcess(mode, keep_read=keep_read)
        try:
            forked.ready(Deadline(60, 60))
            assert isinstance(forked.proc, forkserver.ForkedProcess)
            # Held close-on-exec: no process this one starts holds the child too.
            assert not os.get_inheritable(forked.proc.pidfd)
            # The same walls either way.
            assert forked.walls == fresh.walls
        finally:
            forked.kill()
    finally:
        fresh.kill()


def test_a_template_reports_why_it_could_not_start(tmp_path, monkeypatch):
    fake = tmp_path / "bwrap"
    fake.write_text("#!/bin/sh\necho 'bwrap: No permissions to create new namespace' >&2\nexit 1\n")
    fake.chmod(0o755)
    monkeypatch.setenv("PATH", f"{tmp_path}:{os.environ['PATH']}")
    with pytest.raises(forkserver.TemplateError, match="No permissions to create new namespace"):
        ChildProcess("bubblewrap")
    assert sandbox.Isolation().probe("bubblewrap")[0].startswith("bubblewrap could not start")


@pytest.mark.skipif(sandbox.method() != "bubblewrap", reason="bubblewrap cannot run here")
def test_a_forked_childs_proc_is_its_own_and_its_kernel_knobs_read_only():
    code = """
    import os
    def proc():
        flags = {n: bool(os.statvfs(f'/proc/{n}').f_flag & os.ST_RDONLY)
                 for n in ('sys', 'sysrq-trigger') if os.path.exists(f'/proc/{n}')}
        mine = sorted(int(p) for p in os.listdir('/proc') if p.isdigit())
        return [flags, mine, os.readlink('/proc/self')]
    """
    with child(code, mode="bubblewrap") as sub:
        flags, mine, me = sub.proc()
    assert flags["sys"] and all(flags.values())  # sysrq-trigger where the kernel has it
    # Its init and itself: no process of the template's or the host's.
    assert mine == [1, 2] and me == "2"


@pytest.mark.skipif(sandbox.method() != "bubblewrap", reason="bubblewrap cannot run here")
def test_a_forked_child_keeps_no_capability_of_its_templates():
    code = """
    def capabilities():
        with open('/proc/self/status') as file:
            return {k: v.strip() for k, _, v in (line.partition(':') for line in file)
                    if k.startswith('Cap') or k in ('NoNewPrivs', 'Seccomp')}
    """
    with child(code, mode="bubblewrap") as sub:
        found = sub.capabilities()
    zero = "0" * 16
    assert {k: found[k] for k in ("CapInh", "CapPrm", "CapEff", "CapBnd", "CapAmb")} == {
        k: zero for k in ("CapInh", "CapPrm", "CapEff", "CapBnd", "CapAmb")
    }
    assert found["NoNewPrivs"] == "1" and found["Seccomp"] == "2"


@pytest.mark.parametrize("mode", WALLED)
def test_a_child_killed_without_waiting_dies_at_once_and_is_cleaned_up_by_the_next(mode):
    keep_read = mode == "fallback" and isolation.HOST.fallback_needs()[1]
    first = ChildProcess(mode, keep_read=keep_read)
    first.ready(Deadline(60, 60))
    pid, workdir = first.proc.pid, first.workdir
    groups = sorted({str(d) for d in first.cgroup.dirs.values()}) if first.cgroup else []
    first.kill(wait=False)
    assert _gone(pid)  # the signals went out at once
    second = ChildProcess(mode, keep_read=keep_read)  # finishes what the kill left
    try:
        assert not any(os.path.isdir(g) for g in groups)
        assert workdir is None or not os.path.exists(workdir)
    finally:
        second.kill()
