"""Every notebook, learner and solution, runs to the end under nbclient with no cell stalling.

nbclient is what ``jupyter nbconvert --execute``, papermill and jupyter-book run notebooks
with. It used to sit in an ``interact`` cell for the whole cell timeout, then go on as if
nothing had happened (``docs/notebook-execution.md`` explains why, and what the course does
about it). So this test does not trust a silent finish: it times every cell and fails on
one that took as long as the timeout, and on one whose execute reply reached nbclient long
after the kernel sent it.

It runs every notebook ``RUNS`` times. With the stall rate measured before the fix (see
``_runs_needed``), a course that stalls again fails this test with near certainty.
"""

from __future__ import annotations

import datetime as dt
import math
import time
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb")) + sorted(
    (ROOT / "solutions").glob("*.ipynb")
)

# Short enough that a stall costs little, long enough for the slowest real cell on a
# loaded 2-core CI machine (the slowest seen here, with other work running: 5.6 s).
CELL_TIMEOUT = 30
# A reply that reaches nbclient this much later than the kernel sent it was not waited
# for: it was found when a timeout fired.
LATE_REPLY = 2.0


def _runs_needed(stalls: int, interact_cells_run: int, per_pass: int, miss: float) -> int:
    """How many passes over every notebook catch a stall rate like the measured one.

    A pass runs ``per_pass`` interact cells; each stalls with probability ``q``. Take for
    ``q`` a lower bound of the measured rate (``stalls`` in ``interact_cells_run``), one
    standard error below it, and return the fewest passes whose chance of seeing no stall
    at all is below ``miss``.
    """
    rate = stalls / interact_cells_run
    low = rate - math.sqrt(rate * (1 - rate) / interact_cells_run)
    return math.ceil(math.log(miss) / (per_pass * math.log1p(-low)))


def _interact_cells(path: Path) -> int:
    nb = nbformat.read(path, as_version=4)
    return sum(cell.cell_type == "code" and "interact(" in cell.source for cell in nb.cells)


# Measured on main before the fix (ipykernel 7.4, nbclient 0.11, 4 passes over the 22
# notebooks, 112 interact cells a pass): 18 of 448 interact-cell runs stalled, in 14 of the
# 88 notebook runs. With today's 112 interact cells that makes 3 passes for a miss below 1e-4.
MEASURED_STALLS, MEASURED_RUNS = 18, 448
MISS = 1e-4
INTERACT_CELLS_PER_PASS = sum(_interact_cells(path) for path in NOTEBOOKS)
RUNS = _runs_needed(MEASURED_STALLS, MEASURED_RUNS, INTERACT_CELLS_PER_PASS, MISS)


def _parse(stamp: str) -> float:
    return dt.datetime.fromisoformat(stamp.replace("Z", "+00:00")).timestamp()


class _TimedClient(NotebookClient):
    """A NotebookClient that records, per code cell, its wall time and its reply's lag."""

    def __init__(self, nb, **kwargs) -> None:
        super().__init__(nb, record_timing=True, **kwargs)
        self.timings: list[tuple[int, float, float]] = []

    async def async_execute_cell(self, cell, cell_index, **kwargs):
        start = time.monotonic()
        cell = await super().async_execute_cell(cell, cell_index, **kwargs)
        received = time.time()
        sent = cell.get("metadata", {}).get("execution", {}).get("shell.execute_reply")
        if cell.cell_type == "code" and sent:
            lag = received - _parse(sent)
            self.timings.append((cell_index, time.monotonic() - start, lag))
        return cell


def _stalls(path: Path) -> list[str]:
    nb = nbformat.read(path, as_version=4)
    client = _TimedClient(
        nb,
        timeout=CELL_TIMEOUT,
        kernel_name="python3",
        resources={"metadata": {"path": str(path.parent)}},
    )
    client.execute()
    return [
        f"cell {index} took {seconds:.1f} s (timeout {CELL_TIMEOUT} s); its reply came "
        f"{lag:.1f} s after the kernel sent it"
        for index, seconds, lag in client.timings
        if seconds >= CELL_TIMEOUT or lag > LATE_REPLY
    ]


def test_runs_cover_the_measured_stall_rate():
    # At the measured rate's lower bound (3.1 % of interact-cell runs), one pass of 112
    # interact cells misses every stall with probability 0.030, two with 9e-4, three 3e-5.
    assert _runs_needed(18, 448, 112, 1e-4) == 3
    assert _runs_needed(18, 448, 112, 1e-3) == 2
    rate = MEASURED_STALLS / MEASURED_RUNS
    low = rate - math.sqrt(rate * (1 - rate) / MEASURED_RUNS)
    assert INTERACT_CELLS_PER_PASS > 0
    assert (1 - low) ** (INTERACT_CELLS_PER_PASS * RUNS) < MISS
    assert (1 - low) ** (INTERACT_CELLS_PER_PASS * (RUNS - 1)) >= MISS


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda path: f"{path.parent.name}/{path.name}")
def test_notebook_runs_to_the_end_under_nbclient_without_a_stall(path: Path):
    for run in range(RUNS):
        stalls = _stalls(path)
        assert stalls == [], f"run {run + 1} of {RUNS}: " + "; ".join(stalls)
