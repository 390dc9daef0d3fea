"""Real exports in: zips, Gradescope's export, nbgrader's layout, and a roster.

``grader grade`` takes a folder or a zip of one, laid out as common tools export
submissions:

- **one folder (or one notebook) per learner**, the default;
- **Gradescope's export**: ``submission_metadata.yml`` beside one
  ``submission_<id>/`` folder per submission; each folder is named after its
  submitter (``--name-from email``, ``name`` or ``sid``; email by default, the
  one field that is unique and stable);
- **nbgrader's** ``submitted/<student>/<assignment>/`` layout: the learner is
  ``<student>``.

A zip is unpacked into a private temporary folder before anything is read, and
nothing in it is trusted: members with absolute paths or ``..``, links,
devices and anything but notebooks and the metadata file are left out (and
counted), and sizes are capped while reading (a member that claims 1 KiB and
inflates to gigabytes stops at the cap).

A **roster** (``--roster FILE``, a CSV with a ``learner`` column, as the rows
are named, and an ``id`` column, the LMS's identifier) gives each learner their
id. Learners on the roster with no submission, and submissions of learners not
on the roster, are listed in the class report and in ``grades.csv``, never
dropped.
"""

from __future__ import annotations

import csv
import os
import shutil
import stat
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath
from typing import Any

from grader.intake import MAX_NOTEBOOK_BYTES, InputError

MAX_MEMBERS = 100_000
MAX_UNPACKED = 4 << 30
METADATA = "submission_metadata.yml"
NAME_FROM = ("folder", "email", "name", "sid")


@dataclass
class Unpacked:
    """A zip unpacked for grading: where its files are, and what was left out."""

    root: Path
    zip: Path
    skipped: list[str] = field(default_factory=list)

    def shown(self, path: str) -> str:
        """How a file of the zip is named in reports: ``class.zip:alice/01_x.ipynb``."""
        try:
            return f"{self.zip}:{Path(path).relative_to(self.root).as_posix()}"
        except ValueError:
            return path


def _member_path(name: str) -> PurePosixPath | None:
    """The member's path if it is a plain relative one, else None."""
    if "\x00" in name or "\\" in name:
        return None
    path = PurePosixPath(name)
    if path.is_absolute() or any(part in ("..", "") for part in path.parts):
        return None
    return path


def unpack(archive: str | os.PathLike[str], into: str | os.PathLike[str]) -> Unpacked:
    """Unpack the notebooks (and Gradescope's metadata) of a zip into ``into/<zip stem>``.

    Raises
    ------
    InputError
        When the file is not a zip, or holds more than :data:`MAX_MEMBERS`
        members or :data:`MAX_UNPACKED` bytes of what is kept.
    """
    archive = Path(archive)
    root = Path(into) / (archive.stem or "submissions")
    root.mkdir(parents=True)
    unpacked = Unpacked(root, archive)
    try:
        handle = zipfile.ZipFile(archive)
    except (zipfile.BadZipFile, OSError) as exc:
        raise InputError(f"{archive}: not a zip file ({exc})") from None
    total = 0
    with handle:
        members = handle.infolist()
        if len(members) > MAX_MEMBERS:
            raise InputError(f"{archive}: more than {MAX_MEMBERS:,} members; not unpacked")
        for member in members:
            if member.is_dir():
                continue
            path = _member_path(member.filename)
            mode = member.external_attr >> 16
            kind = stat.S_IFMT(mode)
            keep = path is not None and (path.name.endswith(".ipynb") or path.name == METADATA)
            if path is None or (kind and kind != stat.S_IFREG) or not keep:
                if path is None or (kind and kind != stat.S_IFREG):
                    unpacked.skipped.append(
                        f"{member.filename!r}: not a plain file inside the zip; left out"
                    )
                continue
            if any(part.startswith(".") for part in path.parts):
                continue
            target = root.joinpath(*path.parts)
            target.parent.mkdir(parents=True, exist_ok=True)
            limit = MAX_NOTEBOOK_BYTES
            written = 0
            with handle.open(member) as source, open(target, "wb") as sink:
                while True:
                    chunk = source.read(1 << 20)
                    if not chunk:
                        break
                    written += len(chunk)
                    total += len(chunk)
                    if written > limit:
                        break
                    if total > MAX_UNPACKED:
                        raise InputError(
                            f"{archive}: unpacks to more than {MAX_UNPACKED >> 30} GiB; not graded"
                        )
                    sink.write(chunk)
            if written > limit:
                target.unlink()
                unpacked.skipped.append(
                    f"{member.filename}: over {limit >> 20} MiB unpacked; left out"
                )
    return unpacked


def _load_metadata(text: str) -> Any:
    """Gradescope's YAML; Ruby-tagged values (``!ruby/object:BigDecimal``) read as plain data."""
    import yaml

    class Loader(yaml.SafeLoader):
        pass

    def plain(loader: Any, suffix: str, node: Any) -> Any:
        if isinstance(node, yaml.MappingNode):
            return loader.construct_mapping(node, deep=True)
        if isinstance(node, yaml.SequenceNode):
            return loader.construct_sequence(node, deep=True)
        return loader.construct_scalar(node)

    Loader.add_multi_constructor("!", plain)
    return yaml.load(text, Loader=Loader)  # noqa: S506  SafeLoader with plain tags only


def _field(entry: Any, name: str) -> Any:
    """``entry[":name"]`` or ``entry["name"]``: Gradescope writes Ruby symbols as ``:name``."""
    if not isinstance(entry, dict):
        return None
    return entry.get(f":{name}", entry.get(name))


def gradescope_names(root: Path, name_from: str) -> dict[str, str]:
    """``submission_<id>`` folder → learner name, from Gradescope's ``submission_metadata.yml``.

    A submission of a group is named after all its submitters, joined by ``+``.

    Raises
    ------
    InputError
        When the metadata cannot be read, or a submitter lacks the field asked for.
    """
    if name_from not in ("email", "name", "sid"):
        name_from = "email"
    try:
        text = (root / METADATA).read_text(encoding="utf-8")
        data = _load_metadata(text)
    except Exception as exc:  # yaml raises many kinds; the file is the export's, not ours
        raise InputError(f"{root / METADATA}: cannot be read ({type(exc).__name__})") from None
    if not isinstance(data, dict):
        raise InputError(f"{root / METADATA}: not Gradescope's submission metadata")
    names = {}
    for folder, entry in data.items():
        submitters = _field(entry, "submitters")
        if not isinstance(submitters, list) or not submitters:
            continue
        values = [_field(s, name_from) for s in submitters]
        if any(v in (None, "") for v in values):
            raise InputError(
                f"{root / METADATA}: a submitter of {folder} has no {name_from}; "
                "choose another --name-from"
            )
        names[str(folder)] = "+".join(str(v) for v in values)
    return names


@dataclass
class Layout:
    """Where the learners' folders are, and how each folder is named."""

    root: Path
    names: dict[str, str] = field(default_factory=dict)
    kind: str = "folders"


def layout(root: Path, name_from: str = "folder") -> Layout:
    """Recognise an export's layout under ``root``.

    Examples
    --------
    >>> import tempfile
    >>> top = Path(tempfile.mkdtemp())
    >>> (top / "submitted" / "alice" / "ps1").mkdir(parents=True)
    >>> found = layout(top)
    >>> found.kind, found.root.name
    ('nbgrader', 'submitted')
    """
    if name_from not in NAME_FROM:
        raise ValueError(f"name_from must be one of {', '.join(NAME_FROM)}; got {name_from!r}")
    inner = [p for p in root.iterdir() if not p.name.startswith(".")] if root.is_dir() else []
    if len(inner) == 1 and inner[0].is_dir() and not (root / METADATA).exists():
        only = inner[0]
        if (only / METADATA).exists() or (only / "submitted").is_dir():
            root = only
    if (root / METADATA).is_file():
        return Layout(root, gradescope_names(root, name_from), "gradescope")
    if (root / "submitted").is_dir():
        return Layout(root / "submitted", {}, "nbgrader")
    return Layout(root)


def read_roster(path: str | os.PathLike[str]) -> dict[str, str]:
    """learner → id from a roster CSV with ``learner`` and ``id`` columns.

    Raises
    ------
    InputError
        When the file cannot be read or lacks those columns, or lists a learner twice.
    """
    try:
        with open(path, newline="", encoding="utf-8-sig") as file:
            reader = csv.DictReader(file)
            fields = set(reader.fieldnames or ())
            if not {"learner", "id"} <= fields:
                raise InputError(
                    f"--roster {path}: needs the columns learner and id; got "
                    f"{', '.join(sorted(fields)) or 'none'}"
                )
            roster: dict[str, str] = {}
            for number, row in enumerate(reader, start=2):
                learner = (row.get("learner") or "").strip()
                if not learner:
                    continue
                if learner in roster:
                    raise InputError(f"--roster {path}, line {number}: {learner} is listed twice")
                roster[learner] = (row.get("id") or "").strip()
    except OSError as exc:
        raise InputError(f"--roster {path}: cannot be read ({exc.strerror})") from None
    except (UnicodeDecodeError, csv.Error) as exc:
        raise InputError(f"--roster {path}: not a CSV file ({exc})") from None
    return roster


def scratch() -> Path:
    """A private folder for unpacked zips (mode 0700), removed with :func:`remove`."""
    return Path(tempfile.mkdtemp(prefix="grader-unpacked-"))


def remove(folder: Path) -> None:
    shutil.rmtree(folder, ignore_errors=True)
