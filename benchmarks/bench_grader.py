"""The grader: one notebook against nbclient in a fresh process; a class of 400 with --jobs 2.

nbgrader and otter-grader execute each notebook in a fresh kernel (nbclient);
the grader starts a sandboxed child per notebook in a long-lived worker and
runs the tests in the worker. The class figure is extrapolated to the whole
course (every notebook × 100 learners) from the per-notebook cost of grading
the solution notebooks.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks._harness import Row, Table

PROJECT = Path(__file__).resolve().parent.parent
EXAMPLES = PROJECT / "examples" / "submissions"
NOTEBOOK = EXAMPLES / "ada" / "01_transformations_2d.ipynb"
# cy's infinite loop would measure the time limit, not the grader.
CLASS_MIX = ["ada", "ben", "dee", "eli", "fay", "gus"]
NBCLIENT = (
    "import sys, nbformat, nbclient; "
    "nb = nbformat.read(sys.argv[1], as_version=4); "
    "nbclient.NotebookClient(nb, kernel_name='python3', timeout=60).execute()"
)


def _nbclient_fresh_process() -> None:
    subprocess.run(
        [sys.executable, "-c", NBCLIENT, str(NOTEBOOK)],
        check=True,
        capture_output=True,
        cwd=NOTEBOOK.parent,
    )


def _grader_check_fresh_process() -> None:
    subprocess.run(
        [sys.executable, "-m", "grader.cli", "check", str(NOTEBOOK)],
        check=True,
        capture_output=True,
    )


def _print(table: Table, row: Row) -> None:
    table.rows.append(row)
    print(table.format_row(row), flush=True)


def run(table: Table) -> None:
    from grader.grade import grade_one, main
    from grader.sandbox import method

    sandbox = method()
    single = table.compare(
        "grade one notebook 01 (warm worker)",
        lambda: grade_one(NOTEBOOK, sandbox=sandbox),
        "nbclient, fresh process",
        _nbclient_fresh_process,
        goal="<= 0.25x",
        note=f"sandbox: {sandbox}",
        repeat=3,
    )

    table.compare(
        "grader check notebook 01, fresh process",
        _grader_check_fresh_process,
        "nbclient, fresh process",
        _nbclient_fresh_process,
        note="both pay their start-up: python, pytest / a kernel",
        repeat=3,
    )

    size = 400
    with tempfile.TemporaryDirectory(prefix="bench-grader-") as tmp:
        subs = Path(tmp) / "subs"
        for i in range(size):
            learner = CLASS_MIX[i % len(CLASS_MIX)]
            target = subs / f"learner{i:03d}" / NOTEBOOK.name
            target.parent.mkdir(parents=True)
            shutil.copyfile(EXAMPLES / learner / NOTEBOOK.name, target)
        start = time.perf_counter()
        results = main([subs], Path(tmp) / "out", jobs=2, progress=False)
        wall = time.perf_counter() - start
        assert len(results) == size

        solutions = sorted((PROJECT / "solutions").glob("*.ipynb"))
        costs = {}
        for path in solutions:
            grade_one(path, sandbox=sandbox)  # warm the suite's imports
            begin = time.perf_counter()
            grade_one(path, sandbox=sandbox)
            costs[path.stem] = time.perf_counter() - begin
    _print(
        table,
        Row(
            f"class of {size}, notebook 01, --jobs 2 (wall)",
            wall,
            f"nbclient x{size} / 2 (est.)",
            single.theirs * size / 2,
            note=f"{wall / size * 1e3:.0f} ms per submission",
        ),
    )
    # The batch's wall time per notebook times the cores it had: what a notebook costs a
    # core, start-up included (2 workers, their suites, the class report).
    _print(
        table,
        Row(
            f"grading, per notebook per core (class of {size})",
            wall / size * 2,
            "goal: 60 ms",
            0.060,
            goal="<= 1x",
            note=f"sandbox: {sandbox}; 1,000 x 12 notebooks at this rate: "
            f"{wall / size * 12_000 / 60:.1f} min",
        ),
    )
    first = costs.get("01_transformations_2d")
    if first:
        course = wall / size * 100 * sum(costs.values()) / first
        per = ", ".join(f"{k[:2]} {v * 1e3:.0f}" for k, v in costs.items())
        _print(
            table,
            Row(
                f"course: {len(costs)} notebooks x 100 learners (extrap.)",
                course,
                "goal: 5 min",
                300.0,
                goal="< 1x",
                note=f"ms per solution notebook, 1 worker: {per}",
            ),
        )
    run_class_report(table)


def _synthetic_class(folder: Path, size: int) -> list:
    """``size`` graded rows of notebook 01 (cases and all), each with a notebook on disk.

    The notebooks are the example class's, copied round-robin with a comment of
    their own in every cell (so no two texts are equal and nothing is cached),
    so the similarity check meets many near-identical copies (boilerplate).
    """
    import json

    from grader.grade import grade_one

    learners = sorted(p.name for p in EXAMPLES.iterdir() if p.name != "cy")
    graded = {
        name: grade_one(EXAMPLES / name / NOTEBOOK.name, name=name, timeout=2) for name in learners
    }
    rows = []
    for i in range(size):
        name = learners[i % len(learners)]
        target = folder / f"learner{i:04d}" / NOTEBOOK.name
        target.parent.mkdir(parents=True)
        node = json.loads((EXAMPLES / name / NOTEBOOK.name).read_text())
        for cell in node["cells"]:
            if cell["cell_type"] == "code":
                source = "".join(cell["source"])
                cell["source"] = source.replace("\n", f"  # learner {i}\n", 1)
        target.write_text(json.dumps(node))
        row = graded[name]
        rows.append(
            type(row)(
                f"learner{i:04d}",
                row.notebook,
                str(target),
                row.questions,
                row.warnings,
                row.error,
                row.sandbox,
                row.walls,
                row.seconds,
            )
        )
    return rows


def run_class_report(table: Table) -> None:
    from grader import similarity
    from grader.report import klass

    with tempfile.TemporaryDirectory(prefix="bench-class-") as tmp:
        rows = _synthetic_class(Path(tmp), 1000)
        start = time.perf_counter()
        data = klass.summary(rows, similarity.find(rows))
        klass.page(data)
        wall = time.perf_counter() - start
    _print(
        table,
        Row(
            "class report, 1,000 submissions of 01",
            wall,
            "goal: 10 s",
            10.0,
            goal="< 1x",
            note=f"{len(data['similar']['pairs'])} pairs flagged (copies of copies)",
        ),
    )
