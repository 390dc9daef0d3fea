"""``python -m benchmarks [topic ...]``: run the benchmark modules and print one table."""

from __future__ import annotations

import importlib
import pkgutil
import sys
from pathlib import Path

from benchmarks._harness import Table


def main(argv: list[str]) -> int:
    here = Path(__file__).parent
    topics = sorted(
        m.name.removeprefix("bench_")
        for m in pkgutil.iter_modules([str(here)])
        if m.name.startswith("bench_")
    )
    chosen = argv or topics
    unknown = sorted(set(chosen) - set(topics))
    if unknown:
        print(f"unknown benchmark(s): {', '.join(unknown)}; choose from {', '.join(topics)}")
        return 2
    table = Table()
    print("ratio = ours / theirs, both timed in this run (median); lower is better for us")
    print(table.header())
    for topic in chosen:
        module = importlib.import_module(f"benchmarks.bench_{topic}")
        module.run(table)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
