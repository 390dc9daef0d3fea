"""Your own earlier notebooks, in a later one: what notebook 12 builds its renderer from.

A notebook whose suite names ``USES`` (notebook 12: all of 01–11) is built
from the learner's own functions of those notebooks. Both ways of running it
follow one rule:

- each used notebook's code cells run by the grader's rules
  (:func:`grader.notebook.code_cells`: cells tagged ``demo`` or ``check``
  are left out, IPython syntax becomes Python), in notebook order, **each
  notebook in a namespace of its own**, as a module would, so that a helper
  one notebook defines never replaces another notebook's helper of the same
  name;
- then the functions that notebook's suite grades (its question names) are
  copied into the later notebook's namespace, and its own cells run after
  them, so a function the learner writes again there wins.

In the notebook, :func:`run_my_notebooks` does this in the kernel, from the
notebook files beside it, in a cell tagged ``mine`` (which the grader leaves
out). When grading, the grader does the same in the sandboxed child, from the
same learner's files (:func:`grader.grade.plan` finds them): the cells go
first, tagged with their notebook (:class:`grader.notebook.Cell`), and the
names come across with a :class:`grader.notebook.Bring`.
"""

from __future__ import annotations

import builtins
import contextlib
import io
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from grader import notebook as nb
from grader.suites import find_suites

__all__ = ["Mine", "run_my_notebooks"]


@dataclass
class Mine:
    """What :func:`run_my_notebooks` did.

    ``brought`` maps each function copied in to the notebook it came from,
    ``absent`` lists the used notebooks with no file beside this one,
    ``unread`` those whose file could not be read (with why), ``failed``
    the cells that raised (notebook, cell number, message), ``missing`` the
    graded names a notebook ran without defining.
    """

    folder: Path
    brought: dict[str, str] = field(default_factory=dict)
    absent: list[str] = field(default_factory=list)
    unread: dict[str, str] = field(default_factory=dict)
    failed: list[tuple[str, int, str]] = field(default_factory=list)
    missing: dict[str, list[str]] = field(default_factory=dict)
    ran: dict[str, int] = field(default_factory=dict)

    def summary(self) -> str:
        """One line per used notebook: what ran, what came in, what went wrong."""
        lines = []
        for name, count in self.ran.items():
            names = [f for f, source in self.brought.items() if source == name]
            line = f"{name}: {count} cell(s) run, {len(names)} function(s) brought in"
            failed = [(n, m) for b, n, m in self.failed if b == name]
            if failed:
                line += "; " + "; ".join(f"cell {n} raised {m}" for n, m in failed[:3])
                if len(failed) > 3:
                    line += f"; and {len(failed) - 3} more"
            if self.missing.get(name):
                line += "; not defined: " + ", ".join(self.missing[name])
            lines.append(line)
        lines += [f"{name}: no {name}.ipynb in {self.folder}" for name in self.absent]
        lines += [f"{name}: {why}" for name, why in self.unread.items()]
        return "\n".join(lines)

    def __repr__(self) -> str:
        return (
            f"Mine({len(self.brought)} functions from {len(self.ran)} notebooks"
            + (f", {len(self.absent)} absent" if self.absent else "")
            + (f", {len(self.failed)} cells failed" if self.failed else "")
            + ")"
        )


def _ipython() -> Any:
    try:
        from IPython import get_ipython
    except ImportError:  # pragma: no cover - IPython comes with the course
        return lambda: None
    return get_ipython


def run_cells(name: str, cells: list[nb.Cell], mine: Mine) -> dict[str, Any]:
    """Run one notebook's cells in a fresh namespace (their printing kept out); the namespace."""
    space: dict[str, Any] = {
        "__name__": name,
        "__builtins__": builtins,
        "get_ipython": _ipython(),
    }
    for cell in cells:
        filename = f"<{name} cell {cell.number}>"
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            try:
                exec(compile(cell.source, filename, "exec"), space)
            except Exception as exc:  # noqa: BLE001 - a learner's cell; reported, the rest runs
                mine.failed.append((name, cell.number, f"{type(exc).__name__}: {exc}"[:300]))
    mine.ran[name] = len(cells)
    return space


def run_my_notebooks(
    namespace: dict[str, Any],
    of: str = "12_your_renderer",
    *,
    folder: str | os.PathLike[str] | None = None,
    quiet: bool = False,
) -> Mine:
    """Run your notebooks that ``of`` is built from, and bring their graded functions here.

    Parameters
    ----------
    namespace : dict
        Where the functions go: ``globals()`` of the notebook.
    of : str, optional
        The notebook whose suite's ``USES`` lists the notebooks to run.
    folder : path, optional
        Where those notebooks are (``NN_name.ipynb``); default the current
        directory, which is the notebook's own folder in JupyterLab, nbclient
        and nbval.
    quiet : bool, optional
        Do not print the summary.

    Returns
    -------
    Mine
        What ran and what came in.

    Raises
    ------
    ValueError
        If ``namespace`` is not a dict or ``of`` has no suite that uses other notebooks.
    """
    if not isinstance(namespace, dict):
        raise ValueError(
            f"namespace must be a dict such as globals(); got {type(namespace).__name__}"
        )
    suites = find_suites()
    suite = suites.get(of)
    if suite is None or not suite.uses:
        users = ", ".join(n for n, s in suites.items() if s.uses) or "none"
        raise ValueError(
            f"of must name a notebook built from other notebooks ({users}); got {of!r}"
        )
    mine = Mine(Path(folder) if folder is not None else Path.cwd())
    for name in suite.uses:
        path = mine.folder / f"{name}.ipynb"
        if not path.is_file():
            mine.absent.append(name)
            continue
        try:
            cells, _ = nb.code_cells(nb.read(path))
        except nb.NotebookError as exc:
            mine.unread[name] = str(exc)
            continue
        space = run_cells(name, cells, mine)
        wanted = suites[name].questions if name in suites else ()
        for function in wanted:
            if callable(space.get(function)):
                namespace[function] = space[function]
                mine.brought[function] = name
            else:
                mine.missing.setdefault(name, []).append(function)
    if not quiet:
        print(mine.summary())
    return mine
