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

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]


def error_outputs(page) -> list[str]:
    return page.eval_on_selector_all(
        ".jp-OutputArea-output[data-mime-type='application/vnd.jupyter.error']",
        "nodes => nodes.map(node => node.textContent.slice(0, 300))",
    )


@pytest.mark.parametrize(
    ("notebook", "label"),
    [
        ("01_transformations_2d.ipynb", "θ (°)"),
        ("03_camera_and_projection.ipynb", "fovy (°)"),
        ("06_color.ipynb", "S"),
        ("07_illumination.ipynb", "shininess f"),
    ],
)
def test_moving_a_slider_redraws_its_figure(
    page, lab_url, lab_root, notebook, label, open_and_run_all
):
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
