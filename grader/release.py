"""``grader release SOLUTIONS_DIR NOTEBOOKS_DIR``: instructor notebooks → learner notebooks.

In every code cell, each region between a line ``### BEGIN SOLUTION`` and a
line ``### END SOLUTION`` (nbgrader's markers) is replaced by one line
``raise NotImplementedError("<function>: not implemented yet")`` at the
BEGIN marker's indentation; what comes before and after (the ``def`` line, the
docstring) stays. Markdown cells are copied as they are. Outputs and execution
counts are cleared, except in a cell whose first line is ``# NBVAL_CHECK_OUTPUT``:
a worked example whose stored output nbval compares, in the learner's copy
too (it computes with the reference, so it runs before any stub is filled).
Cell and notebook metadata are reduced to what the course uses, and the file
written in one fixed format, so that releasing twice gives the same bytes.

The learner notebooks are the instructor's files too, so a release never
overwrites one it did not write: each released notebook carries in its
metadata (``grader_release``) a digest of its own content, and a target whose
content no longer matches its digest (edited by hand, run and saved, or never
released) or that holds solution markers is left alone unless ``force``.
Releasing into the solutions folder itself, or into a folder inside it or
around it, is refused outright.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
from pathlib import Path
from typing import Any

BEGIN = "### BEGIN SOLUTION"
END = "### END SOLUTION"
KEEP_CELL_METADATA = ("tags", "deletable", "editable")
KERNELSPEC = {"display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"}
STAMP = "grader_release"
PINNED = "# NBVAL_CHECK_OUTPUT"
_DEF = re.compile(r"^(\s*)(?:async\s+)?def\s+([A-Za-z_]\w*)")


class ReleaseError(ValueError):
    """Markers that do not pair up; the message names the file, the cell and the line."""


def _enclosing_function(lines: list[str], indent: int) -> str | None:
    for line in reversed(lines):
        match = _DEF.match(line)
        if match and len(match.group(1).expandtabs()) < indent:
            return match.group(2)
    return None


def strip_solutions(source: str, where: str = "cell") -> str:
    """The source with each solution region replaced by ``raise NotImplementedError``.

    Examples
    --------
    >>> print(strip_solutions('''def f(x):
    ...     "Twice x."
    ...     ### BEGIN SOLUTION
    ...     return 2 * x
    ...     ### END SOLUTION'''))
    def f(x):
        "Twice x."
        raise NotImplementedError("f: not implemented yet")
    """
    out: list[str] = []
    begin_line: int | None = None
    for number, line in enumerate(source.splitlines(keepends=True), start=1):
        marker = line.strip()
        if marker == BEGIN:
            if begin_line is not None:
                raise ReleaseError(
                    f"{where}, line {number}: {BEGIN} inside the region opened on line {begin_line}"
                )
            begin_line = number
            indent = line[: len(line) - len(line.lstrip())]
            name = _enclosing_function(out, len(indent.expandtabs()))
            message = f"{name}: not implemented yet" if name else "not implemented yet"
            ending = "\n" if line.endswith("\n") else ""
            out.append(f'{indent}raise NotImplementedError("{message}"){ending}')
        elif marker == END:
            if begin_line is None:
                raise ReleaseError(f"{where}, line {number}: {END} without {BEGIN}")
            begin_line = None
            if out and not line.endswith("\n"):
                out[-1] = out[-1].rstrip("\n")
        elif begin_line is None:
            out.append(line)
    if begin_line is not None:
        raise ReleaseError(f"{where}, line {begin_line}: {BEGIN} is never closed by {END}")
    return "".join(out)


def _clean_metadata(metadata: dict[str, Any]) -> dict[str, Any]:
    kept: dict[str, Any] = {"kernelspec": dict(KERNELSPEC), "language_info": {"name": "python"}}
    if "grader" in metadata:
        kept["grader"] = metadata["grader"]
    return kept


def release_notebook(node: Any, where: str) -> Any:
    """The learner's copy of one solution notebook (an nbformat node, changed in place)."""
    node.metadata = _clean_metadata(dict(node.get("metadata", {})))
    node.nbformat, node.nbformat_minor = 4, 5
    for number, cell in enumerate(node.cells, start=1):
        cell.metadata = {k: cell.metadata[k] for k in KEEP_CELL_METADATA if k in cell.metadata}
        if "id" not in cell or not cell["id"]:
            cell["id"] = f"cell-{number}"
        if cell.cell_type == "code":
            cell.source = strip_solutions(cell.source, f"{where}: cell {number}")
            # nbval compares a pinned cell only if it has an execution count.
            if cell.source.split("\n", 1)[0].strip() != PINNED:
                cell.outputs = []
                cell.execution_count = None
        else:
            cell.pop("outputs", None)
            cell.pop("execution_count", None)
            if cell.cell_type == "markdown" and not cell.get("attachments"):
                cell.pop("attachments", None)
    return node


def _digest(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def release_text(path: str | os.PathLike[str]) -> str:
    """The released notebook's file content for the solution notebook at ``path``."""
    import nbformat

    path = Path(path)
    with open(path, encoding="utf-8") as file:
        node = nbformat.read(file, as_version=4)
    node = release_notebook(node, path.name)
    node.metadata.pop(STAMP, None)
    node.metadata[STAMP] = _digest(nbformat.writes(node, version=4) + "\n")
    return nbformat.writes(node, version=4) + "\n"


def _has_markers(node: dict) -> bool:
    for cell in node.get("cells", []):
        source = cell.get("source", "") if isinstance(cell, dict) else ""
        source = "".join(source) if isinstance(source, list) else str(source)
        if any(line.strip() in (BEGIN, END) for line in source.splitlines()):
            return True
    return False


def why_not_overwrite(target: Path) -> str | None:
    """Why the existing file ``target`` is not a release left as it was (None: it is)."""
    import nbformat

    try:
        text = target.read_text(encoding="utf-8")
        node = json.loads(text)
    except (OSError, UnicodeDecodeError, ValueError):
        return "it is not a notebook that grader release wrote"
    if not isinstance(node, dict):
        return "it is not a notebook that grader release wrote"
    if _has_markers(node):
        return "it holds solution markers (### BEGIN SOLUTION): it looks like a solution notebook"
    metadata = node.get("metadata")
    stamp = metadata.pop(STAMP, None) if isinstance(metadata, dict) else None
    if not isinstance(stamp, str):
        return "it was not written by grader release (no release stamp)"
    try:
        again = nbformat.writes(nbformat.from_dict(node), version=4) + "\n"
    except Exception:  # nbformat raises several types for odd files
        return "it is not a notebook that grader release wrote"
    if _digest(again) != stamp:
        return "it was changed after it was released (edited, or run and saved)"
    return None


def _overlap(a: Path, b: Path) -> bool:
    a, b = a.resolve(), b.resolve()
    return a == b or a in b.parents or b in a.parents


def main(
    solutions_dir: str | os.PathLike[str],
    notebooks_dir: str | os.PathLike[str],
    *,
    force: bool = False,
) -> list[Path]:
    """Release every ``*.ipynb`` of ``solutions_dir`` into ``notebooks_dir``.

    Returns the paths written (those whose content changed). Raises
    :class:`ReleaseError` before writing anything when a notebook's markers
    do not pair up, when the two folders are the same or one holds the other,
    or (unless ``force``) when a target would lose something: it holds
    solution markers, or it was changed since it was released.
    """
    solutions, notebooks = Path(solutions_dir), Path(notebooks_dir)
    if not solutions.is_dir():
        raise ReleaseError(f"solutions_dir must be a directory; got {solutions}")
    if notebooks.exists() and not notebooks.is_dir():
        raise ReleaseError(f"notebooks_dir must be a directory; got the file {notebooks}")
    if _overlap(solutions, notebooks):
        raise ReleaseError(
            f"solutions_dir {solutions} and notebooks_dir {notebooks} are the same folder or "
            "one is inside the other; releasing would overwrite solutions (did you swap them?)"
        )
    texts = {
        path.relative_to(solutions): release_text(path)
        for path in sorted(solutions.rglob("*.ipynb"))
        if ".ipynb_checkpoints" not in path.parts
    }
    changed = {
        relative: text
        for relative, text in texts.items()
        if not (
            (notebooks / relative).is_file()
            and (notebooks / relative).read_text(encoding="utf-8") == text
        )
    }
    refused = [
        f"{notebooks / relative}: {why}"
        for relative in changed
        if (notebooks / relative).exists()
        and (why := why_not_overwrite(notebooks / relative)) is not None
    ]
    if refused and not force:
        raise ReleaseError(
            "not overwriting what would be lost (pass --force to overwrite):\n  "
            + "\n  ".join(refused)
        )
    written = []
    for relative, text in changed.items():
        target = notebooks / relative
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(text, encoding="utf-8")
        written.append(target)
    return written
