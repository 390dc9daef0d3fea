"""The seccomp filter of the learner's child, written with libseccomp (through pyseccomp).

One filter, two profiles. Both allow every system call of the native ABI by
default and refuse:

- every foreign ABI: on x86-64 the i386 ABI (``int 0x80``) and x32, whose
  calls would otherwise reach the kernel under numbers the rules below do not
  name (libseccomp checks the architecture and the x32 bit for us);
- a new user namespace: ``unshare`` and ``clone`` with ``CLONE_NEWUSER``
  (EPERM), and ``clone3`` (ENOSYS, so that the C library falls back to
  ``clone``, whose flags a filter can read);
- what a graded function never needs and an attacker would: the kernel
  keyrings (``keyctl``, ``add_key``, ``request_key``: a key left by one
  learner would be read by the next under the same uid), ``io_uring_*``
  (which performs I/O the filter does not see), ``bpf``, ``userfaultfd``,
  ``perf_event_open``, ``ptrace``, ``process_vm_readv``/``writev``,
  ``open_by_handle_at``/``name_to_handle_at`` and ``setns``.

The ``"fallback"`` profile, for the child that runs without bubblewrap's
network namespace, also refuses every socket family but ``AF_UNIX``
(EAFNOSUPPORT): no network.

:func:`program` returns the classic-BPF bytes, which bubblewrap reads from a
file descriptor (``--seccomp FD``) and the fallback child loads itself after
``PR_SET_NO_NEW_PRIVS`` (``grader/confine.py``).
"""

from __future__ import annotations

import errno
import functools
import platform
import tempfile

PROFILES = ("bubblewrap", "fallback")

CLONE_NEWUSER = 0x10000000
AF_UNIX = 1

# Refused outright (EPERM), whatever their arguments.
REFUSED = (
    "keyctl",
    "add_key",
    "request_key",
    "io_uring_setup",
    "io_uring_enter",
    "io_uring_register",
    "bpf",
    "userfaultfd",
    "perf_event_open",
    "ptrace",
    "process_vm_readv",
    "process_vm_writev",
    "open_by_handle_at",
    "name_to_handle_at",
    "setns",
)


class SeccompUnavailable(RuntimeError):
    """No filter can be built here (not Linux x86-64, or no libseccomp)."""


def _library():
    if platform.system() != "Linux" or platform.machine() != "x86_64":
        raise SeccompUnavailable(
            f"the seccomp filter is built for Linux x86-64 only; this is "
            f"{platform.system()} {platform.machine()}"
        )
    try:
        import pyseccomp
    except (ImportError, RuntimeError) as exc:  # RuntimeError: libseccomp.so is missing
        raise SeccompUnavailable(f"libseccomp cannot be loaded: {exc}") from None
    return pyseccomp


@functools.cache
def program(profile: str = "bubblewrap") -> bytes:
    """The filter of ``profile`` as classic-BPF bytes (8 bytes per instruction).

    Parameters
    ----------
    profile : {"bubblewrap", "fallback"}
        ``"fallback"`` also refuses every socket family but ``AF_UNIX``.

    Raises
    ------
    ValueError
        If ``profile`` is not one of :data:`PROFILES`.
    SeccompUnavailable
        Where no filter can be built (not Linux x86-64, or libseccomp missing).
    """
    if profile not in PROFILES:
        raise ValueError(f"profile must be one of {', '.join(PROFILES)}; got {profile!r}")
    sc = _library()
    filt = sc.SyscallFilter(sc.ALLOW)
    # A call of a foreign ABI fails as if the kernel lacked that ABI. The filter holds the
    # native architecture only, so libseccomp sends i386 and x32 calls to this action.
    filt.set_attr(sc.Attr.ACT_BADARCH, sc.ERRNO(errno.ENOSYS))
    # no_new_privs is set by whoever loads the filter (bubblewrap, or confine.py).
    filt.set_attr(sc.Attr.CTL_NNP, 0)
    eperm = sc.ERRNO(errno.EPERM)
    for name in ("unshare", "clone"):
        filt.add_rule(eperm, name, sc.Arg(0, sc.MASKED_EQ, CLONE_NEWUSER, CLONE_NEWUSER))
    filt.add_rule(sc.ERRNO(errno.ENOSYS), "clone3")
    for name in REFUSED:
        filt.add_rule(eperm, name)
    if profile == "fallback":
        filt.add_rule(sc.ERRNO(errno.EAFNOSUPPORT), "socket", sc.Arg(0, sc.NE, AF_UNIX))
    with tempfile.TemporaryFile() as file:
        filt.export_bpf(file)
        file.seek(0)
        data = file.read()
    if not data or len(data) % 8:
        raise SeccompUnavailable(f"libseccomp exported {len(data)} bytes, not whole instructions")
    return data


def available() -> str | None:
    """None when a filter can be built here, else why not."""
    try:
        program("bubblewrap")
    except (SeccompUnavailable, OSError) as exc:
        return str(exc)
    return None
