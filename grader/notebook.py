"""Reading a learner's notebook: which suite grades it, and its code cells as source.

Cells tagged ``demo`` or ``check`` are left out (the child has no
``graphics`` and no ``grader``), and so is a cell tagged ``mine``, which
runs the learner's earlier notebooks in the kernel: when grading, the grader
runs them itself (:mod:`grader.mine`). IPython syntax is turned into plain Python
by IPython's own transformer: a line magic becomes a call of
``get_ipython()``, which in the child is a stand-in that does nothing, so
the rest of the cell still runs; each such line is reported as a warning.
Cell magics whose body is Python (``%%time``, ``%%timeit``, ``%%capture``)
keep their body; any other cell magic (``%%bash``, ``%%writefile``, ...)
skips its cell, with a warning.

Sizes are bounded before anything is parsed, so that one notebook costs the
grader a bounded time: the file (:data:`grader.intake.MAX_NOTEBOOK_BYTES`),
the nesting of its JSON, the number of code cells (:data:`MAX_CODE_CELLS`),
each cell's source (:data:`MAX_CELL_CHARS`), all code (:data:`MAX_CODE_CHARS`)
and the lines of IPython syntax turned into Python per cell (:data:`MAX_IPYTHON_LINES` in at most
:data:`MAX_IPYTHON_CELL_CHARS`: IPython's transformer re-reads the whole cell
once per such line, up to 500 times). A cell with no line that looks like
IPython syntax is sent as it is, without the transformer.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

SKIP_TAGS = ("demo", "check", "mine")
PYTHON_CELL_MAGICS = ("time", "timeit", "capture", "prun")
_COPY_SUFFIX = r"(?:-Copy\d*| ?\(\d+\))?"
MAX_CODE_CELLS = 1000
MAX_CELL_CHARS = 100_000
MAX_IPYTHON_LINES = 20
MAX_IPYTHON_CELL_CHARS = 10_000
MAX_CODE_CHARS = 2_000_000
# A line IPython might rewrite: a magic, a shell escape, help, or an assignment of either.
_IPYTHON_LINE = re.compile(r"^\s*(?:[%!?]|[\w.,\s\[\]()*]+=\s*[%!]|[\w.]+\?\??\s*$)")


class NotebookError(ValueError):
    """A file that cannot be graded as a notebook."""


@dataclass
class Cell:
    """One code cell to run: ``number`` is its 1-based position among all cells.

    ``notebook`` is None for a cell of the graded notebook, else the name of
    the learner's other notebook it comes from, which runs in a namespace of
    its own (:mod:`grader.mine`).
    """

    number: int
    source: str
    notebook: str | None = None

    @property
    def where(self) -> str:
        """How warnings name the cell: ``cell 3``, or ``05_x, cell 3``."""
        return (
            f"cell {self.number}"
            if self.notebook is None
            else (f"{self.notebook}, cell {self.number}")
        )


@dataclass(frozen=True)
class Bring:
    """After another notebook's cells: copy its functions ``names`` into the graded notebook's
    namespace (those it defines; the child says which it did not)."""

    notebook: str
    names: tuple[str, ...]


@dataclass
class Notebook:
    path: Path
    notebook: str | None
    cells: list[Cell] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    from_file_name: bool = False


def _too_deep(path: Path) -> str:
    return f"{path.name} is not a notebook the grader reads (its JSON is nested too deeply)"


def read(path: str | Path) -> dict[str, Any]:
    """The notebook at ``path`` as a v4 notebook dict; :class:`NotebookError` otherwise.

    Version 4 files are parsed as plain JSON: importing ``nbformat`` (and its JSON
    schema machinery) costs about a second per process, more than grading a
    notebook. Older versions are converted with ``nbformat``.
    """
    from grader.intake import read_bytes

    path = Path(path)
    try:
        text = read_bytes(path).decode("utf-8")
    except OSError as exc:
        raise NotebookError(f"{path.name} cannot be read: {exc.strerror or exc}") from None
    except (ValueError, UnicodeDecodeError) as exc:
        raise NotebookError(f"{path.name} cannot be read: {exc}") from None
    try:
        node = json.loads(text)
    except RecursionError:
        raise NotebookError(_too_deep(path)) from None
    except ValueError as exc:
        raise NotebookError(f"{path.name} is not a Jupyter notebook (not JSON: {exc})") from None
    if not isinstance(node, dict):
        raise NotebookError(f"{path.name} is not a Jupyter notebook (not a JSON object)")
    major = node.get("nbformat")
    if major == 4 and isinstance(node.get("cells"), list):
        return node
    if isinstance(major, int) and 1 <= major < 4:
        import nbformat

        try:
            return dict(nbformat.reads(text, as_version=4))
        except RecursionError:
            raise NotebookError(_too_deep(path)) from None
        except Exception as exc:  # nbformat raises several unrelated types for broken files
            raise NotebookError(f"{path.name} is not a Jupyter notebook ({exc})") from None
    raise NotebookError(f"{path.name} is not a Jupyter notebook (no nbformat 4 cells)")


def identify(
    path: str | Path, node: Any, known: list[str] | tuple[str, ...]
) -> tuple[str | None, bool]:
    """Which known notebook this file is, and whether its file name said so.

    The file name ``NN_name.ipynb`` (also with Jupyter's ``-Copy1`` or `` (1)``
    suffixes) wins; else the metadata ``{"grader": {"notebook": "NN_name"}}``;
    else a file name containing exactly one known name (``alice_01_x.ipynb``).
    """
    stem = Path(path).stem
    for name in known:
        if re.fullmatch(re.escape(name) + _COPY_SUFFIX, stem):
            return name, True
    metadata = node.get("metadata") if isinstance(node, dict) else None
    meta = metadata.get("grader", {}) if isinstance(metadata, dict) else {}
    if isinstance(meta, dict) and meta.get("notebook") in known:
        return meta["notebook"], False
    inside = [name for name in known if name in stem]
    if len(inside) == 1:
        return inside[0], False
    return None, False


def _tags(cell: Any) -> list[str]:
    metadata = cell.get("metadata")
    tags = metadata.get("tags", []) if isinstance(metadata, dict) else []
    return [t for t in tags if isinstance(t, str)] if isinstance(tags, list) else []


def _transform(number: int, source: str, warnings: list[str]) -> str | None:
    """Plain Python for one cell's source, or None to skip the cell."""
    from IPython.core.inputtransformer2 import TransformerManager

    first = source.lstrip().split("\n", 1)
    if first[0].startswith("%%"):
        magic = first[0][2:].split(None, 1)[0] if first[0][2:].strip() else ""
        if magic in PYTHON_CELL_MAGICS:
            warnings.append(f"cell {number}: cell magic %%{magic} ignored; its code was run")
            source = first[1] if len(first) > 1 else ""
        else:
            warnings.append(f"cell {number}: cell magic %%{magic} is not Python; cell skipped")
            return None
    candidates = [line for line in source.splitlines() if _IPYTHON_LINE.search(line)]
    if not candidates:
        return source
    if len(candidates) > MAX_IPYTHON_LINES or len(source) > MAX_IPYTHON_CELL_CHARS:
        warnings.append(
            f"cell {number}: {len(candidates)} line(s) of IPython syntax (magics, ! or ?) in "
            f"{len(source):,} characters; the grader turns at most {MAX_IPYTHON_LINES} such "
            f"lines of a cell of at most {MAX_IPYTHON_CELL_CHARS:,} characters into Python; "
            "cell skipped"
        )
        return None
    manager = TransformerManager()
    try:
        code = manager.transform_cell(source)
    except Exception:  # let the child report the syntax error with its line
        return source
    if code.rstrip("\n") == source.rstrip("\n"):
        return source
    if "get_ipython()" in code:
        for line in candidates:
            stripped = line.strip()
            try:
                changed = manager.transform_cell(stripped + "\n") != stripped + "\n"
            except Exception:
                changed = False
            if stripped and changed and not stripped.startswith("#"):
                warnings.append(
                    f"cell {number}: IPython syntax `{stripped[:80]}` is not run by the grader"
                )
    return code


def code_cells(node: Any) -> tuple[list[Cell], list[str]]:
    """The code cells to send to the child, in order, and warnings about them."""
    cells: list[Cell] = []
    warnings: list[str] = []
    listed = node.get("cells", [])
    if sum(1 for c in listed if isinstance(c, dict) and c.get("cell_type") == "code") > (
        MAX_CODE_CELLS
    ):
        raise NotebookError(
            f"the notebook has more than {MAX_CODE_CELLS} code cells; the grader reads at most "
            f"{MAX_CODE_CELLS}"
        )
    total = 0
    for number, cell in enumerate(listed, start=1):
        if not isinstance(cell, dict) or cell.get("cell_type") != "code":
            continue
        if any(tag in SKIP_TAGS for tag in _tags(cell)):
            continue
        source = cell.get("source", "")
        if isinstance(source, list):
            source = "".join(s for s in source if isinstance(s, str))
        if not isinstance(source, str) or not source.strip():
            continue
        total += len(source)
        if total > MAX_CODE_CHARS:
            raise NotebookError(
                f"the notebook has more than {MAX_CODE_CHARS:,} characters of code; "
                "the grader reads at most that"
            )
        if len(source) > MAX_CELL_CHARS:
            warnings.append(
                f"cell {number}: {len(source):,} characters; cells over {MAX_CELL_CHARS:,} "
                "are not run by the grader; cell skipped"
            )
            continue
        code = _transform(number, source, warnings)
        if code is not None and code.strip():
            cells.append(Cell(number, code))
    return cells, warnings


def load(path: str | Path, known: list[str] | tuple[str, ...]) -> Notebook:
    """Read, identify and extract one notebook; :class:`NotebookError` when it cannot be."""
    path = Path(path)
    node = read(path)
    name, from_file_name = identify(path, node, known)
    cells, warnings = code_cells(node)
    return Notebook(path, name, cells, warnings, from_file_name)
