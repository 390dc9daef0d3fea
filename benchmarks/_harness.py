"""Timing and the ratio table shared by every benchmark module."""

from __future__ import annotations

import gc
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, field


def median_time(fn: Callable[[], object], *, repeat: int = 5, min_time: float = 0.2) -> float:
    """Median wall time of one call of ``fn``, in seconds.

    Calls ``fn`` once to warm up, then in batches long enough to time
    (``min_time`` seconds or ``repeat`` calls, whichever is more), and
    returns the median of ``repeat`` batch means.
    """
    fn()
    start = time.perf_counter()
    fn()
    once = max(time.perf_counter() - start, 1e-9)
    per_batch = max(1, int(min_time / repeat / once))
    samples = []
    gc_was_enabled = gc.isenabled()
    gc.disable()
    try:
        for _ in range(repeat):
            start = time.perf_counter()
            for _ in range(per_batch):
                fn()
            samples.append((time.perf_counter() - start) / per_batch)
    finally:
        if gc_was_enabled:
            gc.enable()
    return statistics.median(samples)


def interleaved_times(
    ours: Callable[[], object],
    theirs: Callable[[], object],
    *,
    repeat: int = 5,
    min_time: float = 0.2,
) -> tuple[float, float]:
    """Median wall times of one call of ``ours`` and of ``theirs``, timed turn about.

    Like :func:`median_time` for each, but the batches alternate (ours,
    theirs, ours, ...), so that a change in the machine's load during the run
    slows both alike instead of one of them: on a machine shared with other
    work the ratio is then what stays comparable.
    """
    batches = []
    for fn in (ours, theirs):
        fn()
        start = time.perf_counter()
        fn()
        once = max(time.perf_counter() - start, 1e-9)
        batches.append(max(1, int(min_time / repeat / once)))
    samples: tuple[list[float], list[float]] = ([], [])
    gc_was_enabled = gc.isenabled()
    gc.disable()
    try:
        for _ in range(repeat):
            for fn, per_batch, times in zip((ours, theirs), batches, samples, strict=True):
                start = time.perf_counter()
                for _ in range(per_batch):
                    fn()
                times.append((time.perf_counter() - start) / per_batch)
    finally:
        if gc_was_enabled:
            gc.enable()
    return statistics.median(samples[0]), statistics.median(samples[1])


@dataclass
class Row:
    case: str
    ours: float
    anchor: str
    theirs: float
    goal: str = ""
    note: str = ""

    @property
    def ratio(self) -> float:
        return self.ours / self.theirs


@dataclass
class Table:
    rows: list[Row] = field(default_factory=list)

    def compare(
        self,
        case: str,
        ours: Callable[[], object],
        anchor: str,
        theirs: Callable[[], object],
        *,
        goal: str = "",
        note: str = "",
        repeat: int = 5,
    ) -> Row:
        """Time ``ours`` and ``theirs`` turn about in this run and add a row."""
        mine, other = interleaved_times(ours, theirs, repeat=repeat)
        row = Row(case, mine, anchor, other, goal, note)
        self.rows.append(row)
        print(self.format_row(row), flush=True)
        return row

    def header(self) -> str:
        return f"{'case':<48} {'ours':>10} {'anchor':<26} {'theirs':>10} {'ratio':>8}  goal / note"

    @staticmethod
    def format_row(row: Row) -> str:
        extra = "; ".join(x for x in (row.goal, row.note) if x)
        return (
            f"{row.case:<48} {_seconds(row.ours):>10} {row.anchor:<26} "
            f"{_seconds(row.theirs):>10} {row.ratio:>7.2f}x  {extra}"
        )


def _seconds(t: float) -> str:
    if t >= 1:
        return f"{t:.2f} s"
    if t >= 1e-3:
        return f"{t * 1e3:.2f} ms"
    return f"{t * 1e6:.1f} us"
