"""The browser harness itself: Run All reaches a ready kernel once, and a stuck start fails plainly.

Also what ``make lab`` promises to a learner's first look: the page carries the project's
configuration, in which JupyterLab's news announcements are off, so no "Would you like to
get notified about official Jupyter news?" pop-up covers the first notebook.
"""

from __future__ import annotations

import re
from pathlib import Path

import nbformat
import pytest
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

pytestmark = pytest.mark.slow

ANNOUNCEMENTS = "@jupyterlab/apputils-extension:announcements"


def _write(path: Path, cells) -> None:
    nb = new_notebook(cells=cells)
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nbformat.write(nb, path)


def test_run_all_runs_every_cell_exactly_once(page, lab_url, lab_root, open_and_run_all):
    _write(
        lab_root / "harness_three_cells.ipynb",
        [
            new_code_cell("import time\ntime.sleep(0.5)\nprint('first')"),
            new_markdown_cell("Between the cells."),
            new_code_cell("print('second')"),
            new_code_cell("print('third')"),
        ],
    )
    open_and_run_all(page, lab_url, "harness_three_cells.ipynb")
    prompts = page.eval_on_selector_all(
        ".jp-CodeCell .jp-InputArea-prompt", "nodes => nodes.map(node => node.textContent)"
    )
    # One Run All, sent once to a fresh kernel: counts 1, 2, 3 (a resend would go on to 6).
    assert [re.sub(r"\s", "", prompt) for prompt in prompts] == ["[1]:", "[2]:", "[3]:"]
    outputs = page.eval_on_selector_all(
        ".jp-OutputArea-output", "nodes => nodes.map(node => node.textContent.trim())"
    )
    assert outputs == ["first", "second", "third"]


def test_the_news_pop_up_is_off(page, lab_url, lab_root, open_and_run_all):
    _write(lab_root / "harness_news.ipynb", [new_code_cell("1 + 1")])
    open_and_run_all(page, lab_url, "harness_news.ipynb")
    config = page.evaluate(
        "() => JSON.parse(document.getElementById('jupyter-config-data').textContent)"
    )
    assert ANNOUNCEMENTS in config["disabledExtensions"]
    assert not page.evaluate(f"() => window.jupyterapp.isPluginActivated({ANNOUNCEMENTS!r})")
    assert page.get_by_text("official Jupyter news").count() == 0


def test_a_run_all_that_starts_no_cell_fails_with_a_message_and_a_screenshot(
    page, lab_url, lab_root, open_and_run_all
):
    # A notebook with no code cell: the kernel is ready, Run All goes out, nothing starts.
    _write(lab_root / "harness_no_code.ipynb", [new_markdown_cell("Nothing to run.")])
    with pytest.raises(pytest.fail.Exception, match="no code cell started within 3 s") as info:
        open_and_run_all(page, lab_url, "harness_no_code.ipynb", first_cell_seconds=3)
    shot = re.search(r"screenshot: (\S+\.png)\)", str(info.value))
    assert shot is not None, str(info.value)
    assert Path(shot.group(1)).stat().st_size > 1000
