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

**Start.** A child is a fork of a template that has imported numpy and
nothing of any learner's (:mod:`grader.forkserver`), one per grading process
and kind of child; the fork puts up the walls above itself before it reads a
cell. Where the host has no pidfds, a child is a fresh interpreter instead.

**Where it lives.** One module per concern, their public names gathered here:
:mod:`grader.isolation` (what the child needs of the host and must never see,
the command line of each mode, and :class:`~grader.isolation.Isolation`, which
probes each mode once and chooses one), :mod:`grader.channel` (the child's
process and its pipes, read and written against deadlines) and
:mod:`grader.proxy` (:class:`~grader.proxy.SandboxSubmission`, which answers a
suite's calls through a child and decides what a failure costs).
"""

from grader.channel import ChildProcess, Deadline
from grader.isolation import (
    ALIASES,
    CHOICES,
    HOST,
    INSIDE_HOME,
    INSIDE_PYTHON,
    INSIDE_RUNTIME,
    INSIDE_SITE,
    MODES,
    Isolation,
    Limits,
    SandboxError,
    bwrap_argv,
    fallback_config,
    landlock_abi,
    method,
    normalize,
    runtime_dir,
    seccomp_program,
    walls_of,
)
from grader.proxy import SandboxSubmission

__all__ = [
    "ALIASES",
    "CHOICES",
    "HOST",
    "INSIDE_HOME",
    "INSIDE_PYTHON",
    "INSIDE_RUNTIME",
    "INSIDE_SITE",
    "MODES",
    "ChildProcess",
    "Deadline",
    "Isolation",
    "Limits",
    "SandboxError",
    "SandboxSubmission",
    "bwrap_argv",
    "fallback_config",
    "landlock_abi",
    "method",
    "normalize",
    "runtime_dir",
    "seccomp_program",
    "walls_of",
]
