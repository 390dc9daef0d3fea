"""Taking in a class's submissions: which files to grade, whose they are, and reading them safely.

Everything under a submission folder was written by learners, file names, folder
names, links and sizes included, and the grader reads it with the instructor's
rights (often root). So:

- **Only regular files are read.** A FIFO, a device or a socket is an error row and
  is never opened for reading. A file is opened with ``O_NOFOLLOW | O_NONBLOCK``
  and checked again with ``fstat`` before a byte is read, and at most
  :data:`MAX_NOTEBOOK_BYTES` are read.
- **A symbolic link stays inside its learner's folder.** A link is followed only
  when its real path lies inside the same learner's folder; a link to another
  learner's notebook, to ``solutions/`` or to ``/etc/shadow`` is an error row.
- **Two paths to one file** (a hard link across folders) are an error row each,
  naming both; the same file reached twice inside one folder is graded once.
- **Whose a notebook is** depends on where it lies, never on its name or content:
  the learner is the top-level folder under the folder given on the command line
  (``subs/alice/…/x.ipynb`` is alice's, whatever ``x`` says). A notebook lying
  directly in that folder is named after the folder when the file has the
  course's own name (``subs/alice/01_transformations_2d.ipynb`` given as
  ``subs/alice``), else after itself (a flat export, ``subs/alice.ipynb``). A
  file-named learner never takes the name of a folder-named one.
- **Names are kept as they are**, and each learner gets an output name of their
  own (:func:`output_names`): the name itself where it is a safe file name,
  else a safe form plus a short hash of the original, so that no two learners
  share a report and none is lost.
"""

from __future__ import annotations

import hashlib
import os
import re
import stat
import unicodedata
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

MAX_NOTEBOOK_BYTES = 32 << 20
_COPY_SUFFIX = r"(?:-Copy\d*| ?\(\d+\))?"
_SAFE_CHARS = "._@+-"
_MAX_NAME = 64


class InputError(ValueError):
    """An argument of the instructor's that cannot be graded (exit 2 at the command line)."""


@dataclass(frozen=True)
class Found:
    """One file a learner handed in, before it is read.

    ``learner`` is the learner's name as given (a folder or file name), ``by_folder``
    whether a folder said so (rather than the file's own name), ``root`` the folder
    given on the command line, ``error`` why the file is not read (or None).
    """

    path: str
    learner: str
    by_folder: bool
    root: str
    error: str | None = None
    identity: tuple[int, int] | None = None
    mtime: float = 0.0


def course_name(file_name: str, known: Sequence[str]) -> str | None:
    """The course notebook a file name is the name of (``-Copy1`` and `` (1)`` allowed).

    Examples
    --------
    >>> course_name("01_a-Copy1.ipynb", ["01_a"]), course_name("x_01_a.ipynb", ["01_a"])
    ('01_a', None)
    """
    stem = file_name[: -len(".ipynb")] if file_name.endswith(".ipynb") else file_name
    for name in known:
        if re.fullmatch(re.escape(name) + _COPY_SUFFIX, stem):
            return name
    return None


def is_copy(file_name: str, notebook: str) -> bool:
    """Whether a file name is Jupyter's copy of ``notebook`` (``-Copy1``, `` (2)``)."""
    return Path(file_name).stem != notebook


def _inside(path: str, folder: str) -> bool:
    return path == folder or path.startswith(folder.rstrip(os.sep) + os.sep)


def _walk(root: Path) -> list[Path]:
    """Every ``*.ipynb`` entry under ``root`` (links listed, never descended into), sorted."""
    found: list[Path] = []
    stack = [root]
    while stack:
        folder = stack.pop()
        try:
            with os.scandir(folder) as entries:
                listed = sorted(entries, key=lambda e: e.name)
        except OSError:
            continue
        for entry in listed:
            if entry.name.startswith("."):
                continue
            if entry.is_dir(follow_symlinks=False):
                stack.append(Path(entry.path))
            elif entry.name.endswith(".ipynb"):
                found.append(Path(entry.path))
    return sorted(found, key=str)


def _examine(path: Path, root: Path, learner_folder: Path | None) -> tuple[str | None, tuple]:
    """Why ``path`` must not be read (or None), and its (device, inode)."""
    try:
        info = os.lstat(path)
    except OSError as exc:
        return f"{path.name} cannot be read: {exc.strerror}", ()
    if stat.S_ISLNK(info.st_mode):
        real = os.path.realpath(path)
        fence = os.path.realpath(learner_folder if learner_folder is not None else root)
        if not _inside(real, fence):
            return (
                f"{path.name} is a symbolic link to a file outside its learner's folder; "
                "not graded",
                (),
            )
        try:
            info = os.stat(path)
        except OSError as exc:
            return f"{path.name} is a broken symbolic link ({exc.strerror}); not graded", ()
    if not stat.S_ISREG(info.st_mode):
        kind = (
            "a named pipe"
            if stat.S_ISFIFO(info.st_mode)
            else "a device"
            if stat.S_ISCHR(info.st_mode) or stat.S_ISBLK(info.st_mode)
            else "a socket"
            if stat.S_ISSOCK(info.st_mode)
            else "a folder"
            if stat.S_ISDIR(info.st_mode)
            else "not a regular file"
        )
        return f"{path.name} is {kind}, not a notebook file; not graded", ()
    if info.st_size > MAX_NOTEBOOK_BYTES:
        return (
            f"{path.name} is {info.st_size / 2**20:.1f} MiB; notebooks over "
            f"{MAX_NOTEBOOK_BYTES >> 20} MiB are not graded (clear its outputs)",
            (),
        )
    return None, (info.st_dev, info.st_ino, info.st_mtime)


def collect(paths: Sequence[str | os.PathLike[str]], known: Sequence[str]) -> list[Found]:
    """Every notebook of the folders and files given, each named after its learner.

    Raises
    ------
    InputError
        When a path does not exist, is not a folder or a ``.ipynb`` file, or when
        nothing to grade is found at all.
    """
    if not paths:
        raise InputError("no submissions given: name a folder of notebooks or .ipynb files")
    found: list[Found] = []
    for given in paths:
        path = Path(given)
        if not os.path.lexists(path):
            raise InputError(f"{given}: no such file or folder")
        if path.is_dir():
            root = path
            candidates = _walk(root)
            if not candidates:
                raise InputError(f"{given}: no notebooks (*.ipynb) in this folder")
        elif path.name.endswith(".ipynb"):
            root, candidates = path.parent, [path]
        else:
            raise InputError(f"{given}: not a notebook (.ipynb) or a folder of notebooks")
        for candidate in candidates:
            relative = candidate.relative_to(root).parts
            if len(relative) >= 2:
                learner, by_folder, folder = relative[0], True, root / relative[0]
            elif course_name(candidate.name, known) is not None:
                name = os.path.basename(os.path.realpath(root))
                learner, by_folder, folder = name, True, root
            else:
                learner, by_folder, folder = candidate.stem, False, None
            error, identity = _examine(candidate, root, folder)
            found.append(
                Found(
                    str(candidate),
                    learner,
                    by_folder,
                    str(root),
                    error,
                    identity[:2] if identity else None,
                    identity[2] if identity else 0.0,
                )
            )
    return found


def readable_path(found: Found) -> str:
    """The path to read a found file by: its real path where it is an accepted link."""
    return os.path.realpath(found.path) if os.path.islink(found.path) else found.path


def read_bytes(path: str | os.PathLike[str], limit: int = MAX_NOTEBOOK_BYTES) -> bytes:
    """The bytes of a regular file, at most ``limit``; ``OSError`` or ``ValueError`` otherwise.

    Opened without following a final symbolic link and without blocking, so a
    link, FIFO or device swapped in after :func:`collect` looked is refused, not
    read. A link :func:`collect` accepted is read through its real path
    (:func:`readable_path`).
    """
    fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC)
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise ValueError("not a regular file")
        if info.st_size > limit:
            raise ValueError(f"over the size limit of {limit >> 20} MiB")
        chunks, size = [], 0
        while True:
            chunk = os.read(fd, min(1 << 20, limit + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
            if size > limit:
                raise ValueError(f"over the size limit of {limit >> 20} MiB")
        return b"".join(chunks)
    finally:
        os.close(fd)


def _is_plain(name: str) -> bool:
    return (
        0 < len(name) <= _MAX_NAME
        and unicodedata.normalize("NFC", name) == name
        and all(c.isalnum() or c in _SAFE_CHARS for c in name)
        and name[0] not in ".-"
    )


def safe_name(name: str) -> str:
    """A learner's name fit for a file name: kept where it is one, else cleaned and hashed.

    The result is unique to ``name``: a name that had to change gets eight hex
    digits of its SHA-256, so ``张伟`` and ``李娜``, or ``Zoë`` written two ways,
    stay apart. Letters of any script are kept.

    Examples
    --------
    >>> safe_name("alice"), safe_name("Zoë"), safe_name("ok-1")
    ('alice', 'Zoë', 'ok-1')
    >>> safe_name("Ann Lee/../x")
    'Ann_Lee_.._x-de1be29b'
    >>> safe_name("..")
    '_..-5ec1f7e7'
    """
    if _is_plain(name):
        return name
    cleaned = "".join(
        c if c.isalnum() or c in _SAFE_CHARS else "_"
        for c in unicodedata.normalize("NFC", name)[:48]
    )
    if not cleaned or cleaned[0] in ".-":
        cleaned = "_" + cleaned
    digest = hashlib.sha256(name.encode("utf-8", "surrogatepass")).hexdigest()[:8]
    return f"{cleaned}-{digest}"


def output_names(learners: Iterable[str]) -> dict[str, str]:
    """Each learner's report name: :func:`safe_name`, hashed also where two differ only in case.

    Case-insensitive file systems (macOS, Windows, many zip tools) would put
    ``Alice.html`` and ``alice.html`` in one file.

    Examples
    --------
    >>> output_names(["bob", "Alice", "alice"])["bob"], output_names(["Alice", "alice"])["alice"]
    ('bob', 'alice-2bd806c9')
    """
    names = sorted(set(learners))
    safe = {name: safe_name(name) for name in names}
    folded: dict[str, int] = {}
    for value in safe.values():
        folded[value.casefold()] = folded.get(value.casefold(), 0) + 1
    out = {}
    for name, value in safe.items():
        if folded[value.casefold()] > 1 and value == name:
            digest = hashlib.sha256(name.encode("utf-8", "surrogatepass")).hexdigest()[:8]
            value = f"{value}-{digest}"
        out[name] = value
    return out
