"""In a real JupyterLab in a real Chromium: clicking and dragging on a picture widget.

Notebook 04's click demo shows the scene as an ``ipywidgets.Image`` and listens for
clicks with ipyevents. A click on a pixel must name, and light up, the triangle that
the reference's ``graphics.picking.pick`` returns for that pixel's ray. The scene and the
camera are read from the notebook's own cells, so the test follows the notebook.

Notebook 10's map of walls takes a dragged eye: the order written must be the reference's
``graphics.visibility.bsp_back_to_front`` for the eye under the mouse. Notebook 11's grid
takes mouse presses, moves and releases: dragging an endpoint must redraw exactly the
pixels of the reference's ``graphics.rasterization.line_midpoint``.
"""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from playwright.sync_api import TimeoutError as PlaywrightTimeout

from graphics import visibility
from graphics.picking import pick, pick_ray
from graphics.rasterization import line_midpoint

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


# The colour of each grid pixel's centre in the picture: [[r, g, b] per column] per row.
GRID_COLOURS_JS = """
async ([img, grid, cell]) => {
  const bitmap = await createImageBitmap(await (await fetch(img.src)).blob());
  const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
  const context = canvas.getContext('2d');
  context.drawImage(bitmap, 0, 0);
  const rows = [];
  for (let y = 0; y < grid; y++) {
    const row = [];
    for (let x = 0; x < grid; x++) {
      row.push(Array.from(context.getImageData(x * cell + cell / 2, y * cell + cell / 2, 1, 1)
        .data.slice(0, 3)));
    }
    rows.push(row);
  }
  return rows;
}
"""


def test_dragging_an_endpoint_redraws_the_line_the_reference_draws(
    page, lab_url, lab_root, open_and_run_all
):
    notebook = "11_rasterization.ipynb"
    shutil.copy(ROOT / "solutions" / notebook, lab_root / notebook)
    open_and_run_all(page, lab_url, notebook)
    cell = page.locator(".jp-CodeCell", has_text="(1, 2)\u2013(15, 9): 15 pixels")
    cell.scroll_into_view_if_needed()
    picture = cell.locator("img").element_handle()
    text = cell.locator(".widget-html").element_handle()
    grid, size = 17, 16  # the notebook's GRID and CELL
    picture.scroll_into_view_if_needed()  # the mouse acts on what the viewport shows
    box = picture.bounding_box()
    assert (box["width"], box["height"]) == (grid * size, grid * size)

    def to(x, y):
        # The mouse over grid pixel (x, y)'s centre, placed when it moves (hover waits for
        # the picture to stand still, so a late layout shift above cannot misplace it).
        picture.hover(position={"x": x * size + size / 2, "y": y * size + size / 2})

    # Press on (2, 3): the start (1, 2) is the nearer endpoint; drag it to (5, 12).
    to(2, 3)
    page.mouse.down()
    for y in (6, 9, 12):
        to(5, y)
    page.mouse.up()
    page.wait_for_function(
        "node => node.textContent.startsWith('(5, 12)\u2013(15, 9):')",
        arg=text,
        polling=100,
        timeout=30_000,
    )
    # Moving without the button held moves nothing; then drag the end (15, 9) to (15, 4).
    # The kernel takes the events in order, so the last line shows both.
    to(9, 14)
    to(15, 9)
    page.mouse.down()
    for y in (7, 5, 4):
        to(15, y)
    page.mouse.up()
    page.wait_for_function(
        "node => node.textContent.includes('\u2013(15, 4):')",
        arg=text,
        polling=100,
        timeout=30_000,
    )
    want = {tuple(p) for p in line_midpoint(5, 12, 15, 4).tolist()}
    assert text.text_content() == f"(5, 12)\u2013(15, 4): {len(want)} pixels"
    colours = page.evaluate(GRID_COLOURS_JS, [picture, grid, size])
    painted = {
        (x, y)
        for y, row in enumerate(colours)
        for x, (red, green, blue) in enumerate(row)
        if green > 120 and red < 100 and blue < 100
    }
    assert painted == want


def _walls() -> list[np.ndarray]:
    """WALLS, as notebook 10's BSP cell defines them."""
    cells = json.loads((ROOT / "solutions" / "10_visible_surfaces.ipynb").read_text())["cells"]
    (source,) = ["".join(c["source"]) for c in cells if c.get("id") == "cell-19"]
    namespace = {"np": np}
    exec(source.split("\n\n\ndef ")[0], namespace)  # noqa: S102
    return namespace["WALLS"]


def test_dragging_the_eye_reorders_the_walls_as_the_reference_does(
    page, lab_url, lab_root, open_and_run_all
):
    notebook = "10_visible_surfaces.ipynb"
    shutil.copy(ROOT / "solutions" / notebook, lab_root / notebook)
    open_and_run_all(page, lab_url, notebook)
    cell = page.locator(".jp-CodeCell", has_text="eye (9.00, 1.50): back to front")
    cell.scroll_into_view_if_needed()
    picture = cell.locator("img").element_handle()
    text = cell.locator(".widget-html").element_handle()
    picture.scroll_into_view_if_needed()  # the mouse acts on what the viewport shows
    box = picture.bounding_box()
    assert (box["width"], box["height"]) == (300, 300)  # 30 pixels per unit of the map

    def to(x, y):
        # The mouse over the picture's pixel (30 x, 30 (10 - y)) (y up on the map, down on
        # the page), placed when it moves (hover waits for the picture to stand still).
        picture.hover(position={"x": 30 * x + 1, "y": 30 * (10 - y) + 1})

    def order_at(eye):
        # The eye the line names, and the walls' input numbers, back to front.
        try:
            page.wait_for_function(
                "([node, start]) => node.textContent.startsWith(start)",
                arg=[text, f"eye ({eye[0]:.2f}, {eye[1]:.2f}): back to front "],
                polling=100,
                timeout=30_000,
            )
        except PlaywrightTimeout:
            pytest.fail(
                f"after 30 s the line reads {text.text_content()!r}, not eye {eye}; the"
                f" picture was at {box}, is at {picture.bounding_box()}"
            )
        names = text.text_content().split(" back to front ")[1].split(" (")[0].split(", ")
        return [int(name.rstrip("abcdefgh")) - 1 for name in names]

    walls = _walls()
    tree = visibility.bsp_build(walls)
    # Press at (2, 8) (x, y of the map) and drag across the root's line to (5, 2).
    to(2, 8)
    page.mouse.down()
    for y in (6, 4, 2):
        to(5, y)
    page.mouse.up()
    want = visibility.bsp_back_to_front(tree, np.array([5.0, 2.0]), with_source=True)[1]
    assert order_at((5, 2)) == want.tolist()
    # Moving without the button held leaves the eye; a press and release at (8, 9) moves it.
    to(1, 1)
    to(8, 9)
    page.mouse.down()
    page.mouse.up()
    other = visibility.bsp_back_to_front(tree, np.array([8.0, 9.0]), with_source=True)[1]
    assert other.tolist() != want.tolist()
    assert order_at((8, 9)) == other.tolist()
