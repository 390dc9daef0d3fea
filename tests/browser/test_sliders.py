"""In a real JupyterLab in a real Chromium: the notebooks' sliders redraw their figures."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

NOTEBOOKS = Path(__file__).resolve().parents[2] / "notebooks"


def open_and_run_all(page, url: str, notebook: str) -> None:
    page.goto(f"{url}/lab/tree/{notebook}")
    page.wait_for_selector(".jp-Notebook", timeout=60_000)
    page.wait_for_selector(".jp-Notebook-ExecutionIndicator[data-status='idle']", timeout=60_000)
    page.locator(".lm-MenuBar-itemLabel", has_text="Run").first.click()
    page.locator(".lm-Menu-itemLabel", has_text="Run All Cells").first.click()
    page.wait_for_selector(".widget-slider", timeout=60_000)
    page.wait_for_selector(".jp-Notebook-ExecutionIndicator[data-status='idle']", timeout=120_000)


def figure_sources(page) -> list[str]:
    return page.eval_on_selector_all(
        ".jp-OutputArea-output img", "images => images.map(image => image.src)"
    )


@pytest.fixture
def page(browser):
    context = browser.new_context(viewport={"width": 1400, "height": 1000})
    page = context.new_page()
    yield page
    context.close()


@pytest.mark.parametrize("notebook", ["01_transformations_2d.ipynb"])
def test_moving_a_slider_redraws_its_figure(page, lab_url, lab_root, notebook):
    shutil.copy(NOTEBOOKS / notebook, lab_root / notebook)
    open_and_run_all(page, lab_url, notebook)
    before = figure_sources(page)
    assert before, "no figure was drawn under the sliders"
    handle = page.locator(".widget-slider .noUi-handle").first
    handle.focus()
    for _ in range(3):
        handle.press("ArrowRight")
    page.wait_for_function(
        "before => Array.from(document.querySelectorAll('.jp-OutputArea-output img'))"
        ".some((image, i) => image.src !== before[i])",
        arg=before,
        timeout=30_000,
    )
    assert figure_sources(page) != before
