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
            samples = []
            for _ in range(repeat):
                for value in (other, start_value):
                    start = time.perf_counter()
                    control.value = value
                    samples.append(time.perf_counter() - start)
            found.append([name, control.description or control._kwarg, statistics.median(samples)])
    return json.dumps(found)


print(_course_slider_times(REPEAT))
del _course_slider_times
"""


def slider_times(path: Path, repeat: int = REPEAT) -> list[tuple[str, str, float]]:
    """(demo, control, median seconds per redraw) for every control of ``path``'s demos."""
    from tests.notebooks.kernel import notebook_kernel

    with notebook_kernel(path) as (kernel, _demos):
        out = kernel.run(TIMER.replace("REPEAT", str(int(repeat))))
        if out.errors:
            raise RuntimeError(f"{path.name}: timing the sliders failed: {out.errors}")
        return [tuple(entry) for entry in json.loads(out.text.strip().splitlines()[-1])]


def run(table: Table) -> None:
    slowest: list[tuple[float, str]] = []
    for path in sorted((PROJECT / "solutions").glob("[0-9][0-9]_*.ipynb")):
        times = slider_times(path)
        if not times:
            continue
        ordered = sorted(t for _, _, t in times)
        median = ordered[len(ordered) // 2]
        demo, control, worst = max(times, key=lambda entry: entry[2])
        over = sum(t > GOAL for _, _, t in times)
        row = Row(
            f"sliders of {path.stem[:24]} ({len(times)})",
            median,
            "goal",
            GOAL,
            goal="median of the controls' medians <= 1x",
            note=f"slowest {demo}.{control} {worst * 1e3:.0f} ms; {over} over 100 ms",
        )
        table.rows.append(row)
        print(table.format_row(row), flush=True)
        slowest += [(t, f"{path.stem[:2]} {d}.{c}") for d, c, t in times]
    for seconds, where in sorted(slowest, reverse=True)[:5]:
        print(f"    slow: {where} {seconds * 1e3:.0f} ms", flush=True)
