"""In a real JupyterLab in a real Chromium: what a learner sees when they run a notebook.

The solution notebooks' sliders redraw their figures when moved; the learner
notebooks, with every stub still unwritten, run to the end and say "not
implemented yet" where a figure needs the learner's code.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest
from playwright.sync_api import TimeoutError as PlaywrightTimeout

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]


def _load(page, url: str) -> None:
    page.goto(url)
    page.wait_for_selector(".jp-Notebook", timeout=60_000)
    page.wait_for_selector(".jp-Notebook-ExecutionIndicator[data-status='idle']", timeout=60_000)
    # Should JupyterLab still ask which kernel to start, take the notebook's own.
    dialog = page.locator(".jp-Dialog", has_text="Select Kernel")
    if dialog.count():
        dialog.locator("button", has_text="Select").click()


def open_and_run_all(page, url: str, notebook: str) -> None:
    # A workspace of its own, reset, so no notebook of an earlier test is restored beside it.
    workspace = re.sub(r"\W", "-", notebook)
    address = f"{url}/lab/workspaces/{workspace}/tree/{notebook}"
    _load(page, f"{address}?reset")
    # On a cold start (the first notebook a fresh machine opens) the page may show an
    # idle kernel that runs nothing: send Run All again, and then reload the page.
    started = "() => Array.from(document.querySelectorAll('.jp-CodeCell .jp-InputArea-prompt'))"
    started += ".some(p => /\\[(\\*|\\d+)\\]/.test(p.textContent))"
    for attempt in range(6):
        if attempt in (2, 4):
            _load(page, address)
        page.locator(".lm-MenuBar-itemLabel", has_text="Run").first.click()
        page.locator(".lm-Menu-itemLabel", has_text="Run All Cells").first.click()
        try:
            page.wait_for_function(started, polling=250, timeout=20_000)
            break
        except PlaywrightTimeout:
            continue
    # Done when every code cell shows an execution count (none "[ ]" or "[*]") and the
    # kernel is idle; every cell is in the page (the harness turns windowing off).
    page.wait_for_function(
        "() => { const prompts = Array.from(document.querySelectorAll("
        "'.jp-CodeCell .jp-InputArea-prompt'));"
        " const el = document.querySelector('.jp-Notebook-ExecutionIndicator');"
        " return prompts.length > 0 && el && el.dataset.status === 'idle'"
        " && prompts.every(p => /\\[\\d+\\]/.test(p.textContent)); }",
        polling=250,
        timeout=240_000,
    )


def error_outputs(page) -> list[str]:
    return page.eval_on_selector_all(
        ".jp-OutputArea-output[data-mime-type='application/vnd.jupyter.error']",
        "nodes => nodes.map(node => node.textContent.slice(0, 300))",
    )


@pytest.fixture
def page(browser, request, tmp_path):
    context = browser.new_context(viewport={"width": 1400, "height": 1000})
    page = context.new_page()
    yield page
    report = getattr(request.node, "report_call", None)
    if report is not None and report.failed:
        shot = tmp_path / "failure.png"
        page.screenshot(path=str(shot), full_page=True)
        print(f"screenshot of the failure: {shot}")
    context.close()


@pytest.mark.parametrize(
    ("notebook", "label"),
    [
        ("01_transformations_2d.ipynb", "θ (°)"),
        ("03_camera_and_projection.ipynb", "fovy (°)"),
        ("06_color.ipynb", "S"),
        ("07_illumination.ipynb", "shininess f"),
    ],
)
def test_moving_a_slider_redraws_its_figure(page, lab_url, lab_root, notebook, label):
    shutil.copy(ROOT / "solutions" / notebook, lab_root / notebook)
    open_and_run_all(page, lab_url, notebook)
    assert error_outputs(page) == []
    labelled = page.locator(".widget-slider").filter(
        has=page.locator(".widget-label", has_text=re.compile(f"^{re.escape(label)}$"))
    )
    labelled.first.wait_for(state="attached", timeout=60_000)
    cell = page.locator(".jp-Cell").filter(has=labelled.first).first
    cell.scroll_into_view_if_needed()
    images = cell.locator(".jp-OutputArea-output img")
    images.first.wait_for(state="attached", timeout=30_000)
    before = images.evaluate_all("nodes => nodes.map(node => node.src)")
    handle = labelled.first.locator(".noUi-handle")
    handle.focus()
    for _ in range(3):
        handle.press("ArrowRight")
    page.wait_for_function(
        "([cell, before]) => Array.from(cell.querySelectorAll('.jp-OutputArea-output img'))"
        ".some((node, i) => node.src !== before[i])",
        arg=[cell.element_handle(), before],
        timeout=30_000,
    )


def test_a_learner_notebook_runs_and_says_not_implemented_yet(page, lab_url, lab_root):
    notebook = "01_transformations_2d.ipynb"
    shutil.copy(ROOT / "notebooks" / notebook, lab_root / f"learner_{notebook}")
    open_and_run_all(page, lab_url, f"learner_{notebook}")
    assert error_outputs(page) == []
    notes = page.locator(".jp-OutputArea-output", has_text="is not implemented yet")
    notes.first.wait_for(timeout=30_000)
    assert "rotation_2d is not implemented yet" in notes.first.text_content()
