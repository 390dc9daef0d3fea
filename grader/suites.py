"""Finding the question suites: ``grader/questions/q*.py``, one per notebook.

Each suite names its notebook (``NOTEBOOK = "01_transformations_2d"``) and
where its reference lives (``REFERENCE_MODULES``); a notebook built from the
learner's own earlier notebooks also names them (``USES``: their cells run
first, each in its own namespace, and their graded functions are brought in,
see :mod:`grader.mine`). All three are read from the source without
importing it. The directory can be changed with the
``GRADER_SUITES`` environment variable (or the ``suites_dir`` arguments),
which the tests use for suites of their own.
"""

from __future__ import annotations

import ast
import functools
import os
from dataclasses import dataclass
from pathlib import Path

DEFAULT_DIR = Path(__file__).parent / "questions"


@dataclass(frozen=True)
class Suite:
    notebook: str
    path: Path
    reference_modules: tuple[str, ...] = ()
    questions: tuple[str, ...] = ()
    uses: tuple[str, ...] = ()


def suites_dir(directory: str | os.PathLike[str] | None = None) -> Path:
    """The directory of the suites: ``directory``, else ``$GRADER_SUITES``, else the package's."""
    if directory is not None:
        return Path(directory)
    env = os.environ.get("GRADER_SUITES")
    return Path(env) if env else DEFAULT_DIR


def _question_names(tree: ast.Module) -> tuple[str, ...]:
    """The names given to ``question(...)`` anywhere in the module, in order."""
    found = sorted(
        (node.lineno, node.col_offset, node.args[0].value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Call)
        and getattr(node.func, "id", getattr(node.func, "attr", None)) == "question"
        and node.args
        and isinstance(node.args[0], ast.Constant)
        and isinstance(node.args[0].value, str)
    )
    return tuple(dict.fromkeys(name for _, _, name in found))


def _constants(path: Path) -> dict[str, object]:
    stat = path.stat()
    return _parse(str(path), stat.st_mtime_ns, stat.st_size)


@functools.lru_cache(maxsize=256)
def _parse(path: str, mtime_ns: int, size: int) -> dict[str, object]:
    """The constants of one suite file; cached while the file is unchanged."""
    tree = ast.parse(Path(path).read_text(encoding="utf-8"), filename=path)
    found: dict[str, object] = {"questions": _question_names(tree)}
    for node in tree.body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1:
            target = node.targets[0]
            if isinstance(target, ast.Name) and target.id in (
                "NOTEBOOK",
                "REFERENCE_MODULES",
                "USES",
            ):
                try:
                    found[target.id] = ast.literal_eval(node.value)
                except ValueError:
                    pass
    return found


def find_suites(directory: str | os.PathLike[str] | None = None) -> dict[str, Suite]:
    """Every suite in the directory, keyed by notebook name, in notebook order."""
    root = suites_dir(directory)
    suites: dict[str, Suite] = {}
    for path in sorted(root.glob("q*.py")):
        constants = _constants(path)
        notebook = constants.get("NOTEBOOK")
        if not isinstance(notebook, str):
            notebook = path.stem[1:]
        modules = constants.get("REFERENCE_MODULES", ())
        if isinstance(modules, str):
            modules = (modules,)
        uses = constants.get("USES", ())
        if isinstance(uses, str):
            uses = (uses,)
        suites[notebook] = Suite(
            notebook, path, tuple(modules), constants["questions"], tuple(uses)
        )
    return dict(sorted(suites.items()))


def suite_for(
    notebook: str,
    directory: str | os.PathLike[str] | None = None,
    *,
    suites: dict[str, Suite] | None = None,
) -> Suite:
    """The suite of one notebook; ``KeyError`` naming the known ones when there is none.

    ``suites`` is what :func:`find_suites` found already (else it is called).
    """
    if suites is None:
        suites = find_suites(directory)
    try:
        return suites[notebook]
    except KeyError:
        known = ", ".join(suites) or "none"
        raise KeyError(f"no question suite for notebook {notebook!r} (known: {known})") from None
