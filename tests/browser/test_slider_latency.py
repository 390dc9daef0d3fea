"""From a key press on a slider to its new figure, in JupyterLab and Chromium: what a learner waits.

A measurement, not a check of speed: for a few sliders of the solution notebooks,
the page notes the moment the focused slider handle receives the key press (a
capturing ``keydown`` listener) and the moment the figure below it has a new
``src``, decoded and painted (the next animation frame). The times are printed
(run with ``-s``) and never asserted, since they depend on the machine's load;
what is asserted is that every key press brought a new picture.

``SLIDER_LATENCY_FROM=<folder>`` measures the notebooks of another folder (an
older ``solutions/``, to compare); ``docs/benchmarks.md`` has the numbers.
"""

from __future__ import annotations

import os
import shutil
import statistics
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
PRESSES = 7
# (notebook, slider label, which of the sliders with that label): the slowest sliders of
# issue 13, one of each kind of figure, and demos drawn on a graphics.demos.DemoFigure
# (03, 04, 07, 11).
SLIDERS = [
    ("02_transformations_3d.ipynb", "about x (°)", 0),
    ("03_camera_and_projection.ipynb", "eye x", 0),
    ("04_picking.ipynb", "pixel x", 0),
    ("07_illumination.ipynb", "ambient ka", 0),
    ("10_visible_surfaces.ipynb", "eye elevation (°)", 0),
    ("11_rasterization.ipynb", "start x", 0),  # show_lines' (show_endpoint_order's is 1)
    ("12_your_renderer.ipynb", "eye azimuth (°)", 0),
]

# Arm the page for one key press on `handle`: the time it is pressed, the time the new figure
# of its interact output is painted.
ARM_JS = """
(handle) => {
  const output = handle.closest('.widget-interact').querySelector('.widget-output');
  const before = Array.from(output.querySelectorAll('img')).map(img => img.src);
  const seen = window.__latency = {pressed: null, painted: null};
  handle.addEventListener('keydown', () => { seen.pressed = performance.now(); },
                          {capture: true, once: true});
  const observer = new MutationObserver(() => {
    const images = Array.from(output.querySelectorAll('img'));
    const fresh = images.find((img, i) => img.src !== before[i]);
    if (!fresh || seen.pressed === null) return;
    observer.disconnect();
    fresh.decode().then(() => requestAnimationFrame(() => { seen.painted = performance.now(); }));
  });
  observer.observe(output, {subtree: true, childList: true, attributes: true,
                            attributeFilter: ['src']});
}
"""


def _press_times(page, label: str, which: int, presses: int) -> list[float]:
    """Milliseconds from key press to painted figure, for ``presses`` presses on one slider."""
    sliders = page.locator(".widget-slider", has=page.locator(".widget-label", has_text=label))
    assert sliders.count() > which, f"{label!r}: {sliders.count()} sliders have this label"
    handle = sliders.nth(which).locator(".noUi-handle")
    handle.scroll_into_view_if_needed()
    handle.focus()
    at_max = handle.get_attribute("aria-valuenow") == handle.get_attribute("aria-valuemax")
    times = []
    for k in range(presses):
        # There and back, so the slider stays within its range.
        key = ("ArrowLeft", "ArrowRight")[(k + at_max) % 2]
        page.evaluate(ARM_JS, handle.element_handle())
        handle.press(key)
        page.wait_for_function(
            "() => window.__latency.painted !== null", polling="raf", timeout=30_000
        )
        seen = page.evaluate("() => window.__latency")
        times.append(seen["painted"] - seen["pressed"])
        # Let the kernel go idle before the next press, as a learner's next press would find it.
        page.wait_for_function(
            "() => { const el = document.querySelector('.jp-Notebook-ExecutionIndicator');"
            " return el && el.dataset.status === 'idle'; }",
            polling=100,
            timeout=60_000,
        )
        page.wait_for_timeout(200)
    return times


@pytest.mark.parametrize(("notebook", "label", "which"), SLIDERS, ids=[s[1] for s in SLIDERS])
def test_key_press_to_new_figure(page, lab_url, lab_root, open_and_run_all, notebook, label, which):
    source = Path(os.environ.get("SLIDER_LATENCY_FROM", ROOT / "solutions"))
    shutil.copy(source / notebook, lab_root / notebook)
    if notebook.startswith("12_"):  # it runs notebooks 01-11, found beside it (grader.mine)
        for path in source.glob("[01][0-9]_*.ipynb"):
            if path.name[:2] < "12":
                shutil.copy(path, lab_root / path.name)
    open_and_run_all(page, lab_url, notebook)
    times = _press_times(page, label, which, PRESSES)
    assert len(times) == PRESSES and all(t > 0 for t in times), times
    load = os.getloadavg()[0]
    print(
        f"\nslider latency {notebook} {label!r}: median {statistics.median(times):.0f} ms,"
        f" min {min(times):.0f}, max {max(times):.0f} ({PRESSES} presses, load {load:.1f},"
        f" from {source})"
    )
