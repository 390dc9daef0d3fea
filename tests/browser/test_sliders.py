"""In a real JupyterLab in a real Chromium: what a learner sees when they run a notebook.

The solution notebooks' sliders redraw their figures when moved; the learner
notebooks, with every stub still unwritten, run to the end and say "not
implemented yet" where a figure needs the learner's code.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from playwright.sync_api import TimeoutError as PlaywrightTimeout

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]


def error_outputs(page) -> list[str]:
    return page.eval_on_selector_all(
        ".jp-OutputArea-output[data-mime-type='application/vnd.jupyter.error']",
        "nodes => nodes.map(node => node.textContent.slice(0, 300))",
    )


SOLUTIONS = sorted(p.name for p in (ROOT / "solutions").glob("*.ipynb"))
# Notebooks whose check() cells show image answers as pictures during Run All.
CHECKS_WITH_PICTURES = {"11_rasterization.ipynb", "12_your_renderer.ipynb"}
# Notebook 12 runs the notebooks it is built from, found beside it (grader.mine).
BUILT_FROM = {"12_your_renderer.ipynb": [f"{n:02d}_" for n in range(1, 12)]}


def copy_with_its_sources(folder: Path, notebook: str, lab_root: Path) -> None:
    """Copy ``notebook`` into ``lab_root``, with the notebooks it is built from."""
    shutil.copy(folder / notebook, lab_root / notebook)
    for prefix in BUILT_FROM.get(notebook, []):
        for path in folder.glob(f"{prefix}*.ipynb"):
            shutil.copy(path, lab_root / path.name)


# In the page: each slider's label (and whether it is cut off), its handle's value and
# range, and the figures of its cell's output.
SLIDERS_JS = """
() => Array.from(document.querySelectorAll('.widget-slider')).map((slider, index) => {
  const label = slider.querySelector('.widget-label');
  const handle = slider.querySelector('.noUi-handle');
  const cell = slider.closest('.jp-Cell');
  return {
    index,
    label: label.textContent,
    cut: label.scrollWidth > label.clientWidth + 1,
    now: Number(handle.getAttribute('aria-valuenow')),
    max: Number(handle.getAttribute('aria-valuemax')),
    images: Array.from(cell.querySelectorAll('.widget-output img')).map(img => img.src),
  };
})
"""

# Watch the slider's output while it redraws: every height it takes, frame by frame.
WATCH_JS = """
(slider) => {
  const output = slider.closest('.widget-interact').querySelector('.widget-output');
  window.__heights = [output.getBoundingClientRect().height];
  window.__observer && window.__observer.disconnect();
  window.__observer = new ResizeObserver(() => {
    window.__heights.push(output.getBoundingClientRect().height);
  });
  window.__observer.observe(output);
  const seen = () => window.__heights.push(output.getBoundingClientRect().height);
  window.__frames = true;
  const tick = () => { if (window.__frames) { seen(); requestAnimationFrame(tick); } };
  requestAnimationFrame(tick);
}
"""


def _wait_idle(page) -> None:
    page.wait_for_function(
        "() => { const el = document.querySelector('.jp-Notebook-ExecutionIndicator');"
        " return el && el.dataset.status === 'idle'; }",
        polling=100,
        timeout=60_000,
    )


def _move(page, slider: dict) -> str | None:
    """Move one slider three steps; what is wrong with how its figure redraws, or None."""
    element = page.locator(".widget-slider").nth(slider["index"])
    element.scroll_into_view_if_needed()
    before = slider["images"]
    if not before:
        return f"{slider['label']!r}: no figure after Run All"
    page.evaluate(WATCH_JS, element.element_handle())
    handle = page.locator(".widget-slider .noUi-handle").nth(slider["index"])
    handle.focus()
    key = "ArrowLeft" if slider["now"] >= slider["max"] else "ArrowRight"
    for _ in range(3):
        handle.press(key)
    try:
        page.wait_for_function(
            "([slider, before]) => { const imgs = Array.from(slider.closest('.jp-Cell')"
            ".querySelectorAll('.widget-output img')).map(i => i.src);"
            " return imgs.length === before.length && imgs.some((s, i) => s !== before[i]); }",
            arg=[element.element_handle(), before],
            polling=100,
            timeout=30_000,
        )
    except PlaywrightTimeout:
        return f"{slider['label']!r}: the figure did not change"
    _wait_idle(page)
    page.wait_for_timeout(300)
    heights = page.evaluate("() => { window.__frames = false; return window.__heights; }")
    if max(heights) - min(heights) > 2:
        return (
            f"{slider['label']!r}: the output jumps between {min(heights):.0f} and "
            f"{max(heights):.0f} px while it redraws"
        )
    return None


@pytest.mark.parametrize("notebook", SOLUTIONS)
def test_every_slider_redraws_its_figure_in_place(
    page, lab_url, lab_root, open_and_run_all, notebook
):
    copy_with_its_sources(ROOT / "solutions", notebook, lab_root)
    open_and_run_all(page, lab_url, notebook)
    assert error_outputs(page) == []
    if notebook in CHECKS_WITH_PICTURES:
        # check() drew pictures before these sliders: they must still redraw (issue 16).
        assert page.locator("table.grader img").count() > 0, "no check picture was shown"
    sliders = page.evaluate(SLIDERS_JS)
    assert sliders, f"{notebook} shows no slider"
    problems = [f"label {s['label']!r} is cut off" for s in sliders if s["cut"]]
    problems += [problem for slider in sliders if (problem := _move(page, slider))]
    assert problems == [], "\n".join(problems)


def test_sliders_still_redraw_after_a_failed_check_shows_pictures(
    page, lab_url, lab_root, open_and_run_all
):
    # A learner's wrong dither_ordered: its check() shows the pictures of the failed
    # cases, which once switched the kernel off the inline backend for good.
    path = ROOT / "solutions" / "06_color.ipynb"
    notebook = json.loads(path.read_text())
    wrong = "    return np.zeros_like(np.asarray(gray, dtype=float))\n"
    changed = 0
    for cell in notebook["cells"]:
        source = "".join(cell["source"])
        if "\ndef dither_ordered(" in source:
            before, after = source.split("\ndef dither_ordered(", 1)
            head, body = after.split("### BEGIN SOLUTION\n", 1)
            cell["source"] = f"{before}\ndef dither_ordered({head}### BEGIN SOLUTION\n{wrong}{body}"
            changed += 1
    assert changed == 1
    (lab_root / "wrong_06.ipynb").write_text(json.dumps(notebook))
    open_and_run_all(page, lab_url, "wrong_06.ipynb")
    assert page.locator("table.grader tr.fail img").count() > 0, "no failed case's picture"
    sliders = [s for s in page.evaluate(SLIDERS_JS) if s["label"] == "grey levels L"]
    assert len(sliders) == 1
    assert _move(page, sliders[0]) is None


def test_a_learner_notebook_runs_and_says_not_implemented_yet(
    page, lab_url, lab_root, open_and_run_all
):
    notebook = "01_transformations_2d.ipynb"
    shutil.copy(ROOT / "notebooks" / notebook, lab_root / f"learner_{notebook}")
    open_and_run_all(page, lab_url, f"learner_{notebook}")
    assert error_outputs(page) == []
    notes = page.locator(".jp-OutputArea-output", has_text="is not implemented yet")
    notes.first.wait_for(timeout=30_000)
    assert "rotation_2d is not implemented yet" in notes.first.text_content()
