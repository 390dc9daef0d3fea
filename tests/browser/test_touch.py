"""In a real JupyterLab in a real Chromium: clicking a rendered scene picks a triangle.

Notebook 04's click demo shows the scene as an ``ipywidgets.Image`` and listens for
clicks with ipyevents. A click on a pixel must name, and light up, the triangle that
the reference's ``graphics.picking.pick`` returns for that pixel's ray. The scene and the
camera are read from the notebook's own cells, so the test follows the notebook.
"""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest

from graphics.picking import pick, pick_ray

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOK = "04_picking.ipynb"
PROMPT = "click the picture to pick a triangle"
# Scene pixels (x, y) that fall on the red, blue and green cubes, the floor and the empty sky
# of the demo's default view (checked below against the reference, which decides).
PIXELS = [(80, 70), (130, 85), (60, 55), (40, 140), (10, 10)]


def _scene() -> dict:
    """The names the notebook's setup cell and click demo define, run here without a kernel."""
    cells = json.loads((ROOT / "solutions" / NOTEBOOK).read_text())["cells"]
    namespace: dict = {}
    for cell in cells:
        if cell.get("id") in ("cell-01", "cell-02", "cell-touch-04"):
            exec(compile("".join(cell["source"]), cell["id"], "exec"), namespace)  # noqa: S102
    return namespace


def _expected(scene: dict, px: int, py: int) -> str:
    size = scene["SIZE"]
    origin, direction = pick_ray(px, py, size, size, scene["CLICK_VIEW"], scene["PROJECTION"])
    index, _ = pick(origin, direction, scene["TRIANGLES"])
    if index is None:
        return f"pixel ({px}, {py}): nothing hit"
    return f"pixel ({px}, {py}): triangle {index} ({scene['NAMES'][scene['OWNER'][index]]}),"


def _click(page, picture, text, scale: int, px: int, py: int) -> str:
    """Click the middle of scene pixel (px, py); the text line once it names that pixel."""
    before = picture.get_attribute("src")
    picture.click(position={"x": scale * px + scale / 2, "y": scale * py + scale / 2})
    page.wait_for_function(
        "([node, img, start, before]) => node.textContent.startsWith(start) && img.src !== before",
        arg=[text, picture, f"pixel ({px}, {py}):", before],
        polling=100,
        timeout=30_000,
    )
    return text.text_content()


def _demo(page):
    """The demo's picture and text line (element handles: the text will change)."""
    cell = page.locator(".jp-CodeCell", has_text=PROMPT)
    cell.scroll_into_view_if_needed()
    assert cell.locator("img").count() == 1
    assert cell.locator(".widget-html", has_text=PROMPT).count() == 1
    picture = cell.locator("img").element_handle()
    text = cell.locator(".widget-html", has_text=PROMPT).element_handle()
    return picture, text


def test_a_click_lights_up_the_triangle_the_reference_picks(
    page, lab_url, lab_root, open_and_run_all
):
    scene = _scene()
    expected = {pixel: _expected(scene, *pixel) for pixel in PIXELS}
    hit = [want.split(": ")[1].split(" (")[-1] for want in expected.values()]
    assert hit == ["red cube),", "blue cube),", "green cube),", "floor),", "nothing hit"]
    shutil.copy(ROOT / "solutions" / NOTEBOOK, lab_root / NOTEBOOK)
    open_and_run_all(page, lab_url, NOTEBOOK)
    picture, text = _demo(page)
    scale = scene["CLICK_SCALE"]
    # The picture is shown at its natural size, so a page pixel is a PNG pixel.
    box = picture.bounding_box()
    assert (box["width"], box["height"]) == (scale * scene["SIZE"],) * 2
    for (px, py), want in expected.items():
        line = _click(page, picture, text, scale, px, py)
        assert line.startswith(want), (line, want)
        # What the kernel drew: the picked triangle's visible pixels in magenta.
        src = picture.get_attribute("src")
        assert src.startswith("blob:") or src.startswith("data:image/png"), src
        index = re.search(r"triangle (\d+)", line)
        if index is not None:  # the pixel looked at below shows the same triangle
            assert scene["CLICK_FACES"][py, px + 1] == int(index[1])
        rgb = page.evaluate(
            """async ([img, x, y]) => {
              const bitmap = await createImageBitmap(await (await fetch(img.src)).blob());
              const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
              const context = canvas.getContext('2d');
              context.drawImage(bitmap, 0, 0);
              const [r, g, b] = context.getImageData(x, y, 1, 1).data;
              return [r, g, b];
            }""",
            # A neighbour of the clicked pixel (which is drawn black).
            [picture, scale * (px + 1) + 1, scale * py + 1],
        )
        red, green, blue = rgb
        magenta = min(red, blue) > 150 and green < 100
        assert magenta == (index is not None), (line, rgb)


def test_a_click_in_the_learner_copy_says_pick_ray_is_not_implemented_yet(
    page, lab_url, lab_root, open_and_run_all
):
    shutil.copy(ROOT / "notebooks" / NOTEBOOK, lab_root / f"learner_{NOTEBOOK}")
    open_and_run_all(page, lab_url, f"learner_{NOTEBOOK}")
    picture, text = _demo(page)
    line = _click(page, picture, text, 2, 80, 70)
    assert line == "pixel (80, 70): see the note below"
    notes = text.evaluate(
        "node => node.closest('.jp-Cell').querySelector('.widget-output').textContent"
    )
    assert "pick_ray is not implemented yet" in notes
