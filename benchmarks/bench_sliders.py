"""How fast every slider of every notebook redraws, measured in a real kernel.

Each solution notebook runs top to bottom in its own IPython kernel (the one
``make lab`` starts); then, for every control of every demo, the kernel sets
the control one step away from its value and back, as a key press on a
focused slider does, and times what that runs: the demo's update function,
its figure drawn into a PNG, and the output replaced, all kernel side. What
the browser adds (the comm message, the image decoded and painted) is not in
these numbers. The goal of the issue is a median of at most 100 ms per
control at the demo's default size. Dropdowns and check boxes move to their
next option and back.

Two clocks: the wall time (what a learner waits for) and the kernel's CPU
time (``time.process_time``). On the course's shared 2-core machine the wall
time grows with the load other work puts on it; the CPU time hardly does, so
it is the one to compare between runs made at different loads.
"""

from __future__ import annotations

import json
from pathlib import Path

from benchmarks._harness import Row, Table

PROJECT = Path(__file__).resolve().parent.parent
GOAL = 0.100
REPEAT = 5

# Runs in the kernel after the notebook: the median time of each control's redraw.
TIMER = r"""
def _course_slider_times(repeat):
    import json
    import statistics
    import time

    import ipywidgets

    def moved(control):
        value = control.value
        if isinstance(control, ipywidgets.Checkbox | ipywidgets.ToggleButton):
            return not value
        if hasattr(control, "options"):
            options = list(control._options_values)
            return options[(options.index(value) + 1) % len(options)] if len(options) > 1 else None
        if hasattr(control, "step") and hasattr(control, "max"):
            step = control.step or 1
            up = value + step
            return up if up <= control.max else value - step
        return None

    found = []
    for name, obj in list(get_ipython().user_ns.items()):
        box = getattr(obj, "widget", None)
        if not (callable(obj) and isinstance(box, ipywidgets.interactive)):
            continue
        for control in box.kwargs_widgets:
            start_value, other = control.value, moved(control)
            if other is None:
                continue
            walls, cpus = [], []
            for _ in range(repeat):
                for value in (other, start_value):
                    start, start_cpu = time.perf_counter(), time.process_time()
                    control.value = value
                    walls.append(time.perf_counter() - start)
                    cpus.append(time.process_time() - start_cpu)
            label = control.description or control._kwarg
            found.append([name, label, statistics.median(walls), statistics.median(cpus)])
    return json.dumps(found)


print(_course_slider_times(REPEAT))
del _course_slider_times
"""


def slider_times(
    path: Path, repeat: int = REPEAT, *, clock: str = "wall"
) -> list[tuple[str, str, float]]:
    """(demo, control, median seconds per redraw) for every control of ``path``'s demos.

    ``clock`` is ``"wall"`` (elapsed time) or ``"cpu"`` (the kernel's CPU time).
    """
    columns = {"wall": 2, "cpu": 3}
    if clock not in columns:
        raise ValueError(f"clock must be 'wall' or 'cpu'; got {clock!r}")
    return [(entry[0], entry[1], entry[columns[clock]]) for entry in _both_times(path, repeat)]


def _both_times(path: Path, repeat: int) -> list[tuple[str, str, float, float]]:
    """(demo, control, median wall seconds, median CPU seconds) per control of ``path``."""
    from tests.notebooks.kernel import notebook_kernel

    with notebook_kernel(path) as (kernel, _demos):
        out = kernel.run(TIMER.replace("REPEAT", str(int(repeat))))
        if out.errors:
            raise RuntimeError(f"{path.name}: timing the sliders failed: {out.errors}")
        return [tuple(entry) for entry in json.loads(out.text.strip().splitlines()[-1])]


def run(table: Table) -> None:
    slowest: list[tuple[float, str]] = []
    for path in sorted((PROJECT / "solutions").glob("[0-9][0-9]_*.ipynb")):
        both = _both_times(path, REPEAT)
        if not both:
            continue
        times = [(demo, control, wall) for demo, control, wall, _ in both]
        ordered = sorted(t for _, _, t in times)
        median = ordered[len(ordered) // 2]
        cpu = sorted(c for *_, c in both)[len(both) // 2]
        demo, control, worst = max(times, key=lambda entry: entry[2])
        over = sum(t > GOAL for _, _, t in times)
        row = Row(
            f"sliders of {path.stem[:24]} ({len(times)})",
            median,
            "goal",
            GOAL,
            goal="median of the controls' medians <= 1x",
            note=f"CPU {cpu * 1e3:.0f} ms; slowest {demo}.{control} {worst * 1e3:.0f} ms;"
            f" {over} over 100 ms",
        )
        table.rows.append(row)
        print(table.format_row(row), flush=True)
        slowest += [(t, f"{path.stem[:2]} {d}.{c}") for d, c, t in times]
    for seconds, where in sorted(slowest, reverse=True)[:5]:
        print(f"    slow: {where} {seconds * 1e3:.0f} ms", flush=True)
