"""graphics.demos: the demo figure drawn in place, and interact handing it over whole."""

from __future__ import annotations

import base64
import io

import matplotlib.pyplot as plt
import numpy as np
import pytest
from ipywidgets import IntSlider
from PIL import Image

from graphics.demos import DemoFigure, attempt, interact


def pixels(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)))


def scene() -> tuple[DemoFigure, object, object]:
    """Two panels with ticks and a grid, a marker and a title that the sliders change."""
    demo = DemoFigure(figsize=(4, 2), nrows=1, ncols=2, dpi=50)
    left, right = demo.axes
    left.plot([0, 10], [0, 1], "C0-")
    left.set(xlim=(0, 10), ylim=(0, 1))
    left.grid(True)
    right.imshow(np.zeros((4, 4)), cmap="gray", vmin=0, vmax=1)
    marker = demo.changing(left.plot([], [], "ro", ms=8, zorder=5)[0])
    title = demo.changing(right.set_title("", fontsize=8))
    return demo, marker, title


def redrawn_from_scratch(demo: DemoFigure) -> np.ndarray:
    """The same figure drawn whole, the way savefig draws it (changing artists included)."""
    buffer = io.BytesIO()
    demo.figure.savefig(buffer, format="png", dpi=demo.figure.dpi)
    return pixels(buffer.getvalue())[..., :3]


def test_a_moved_artist_shows_as_a_whole_redraw_would_show_it():
    demo, marker, title = scene()
    demo.png()
    for x, text in [(2.0, "two"), (7.5, "seven and a half")]:
        marker.set_data([x], [0.5])
        title.set_text(text)
        shown = pixels(demo.png())
        assert shown.shape == (100, 200, 3)
        np.testing.assert_array_equal(shown, redrawn_from_scratch(demo))


def test_the_background_is_drawn_once_while_only_changing_artists_move():
    demo, marker, _ = scene()
    full_draws = []
    draw = demo.figure.canvas.draw
    demo.figure.canvas.draw = lambda: (full_draws.append(1), draw())[1]
    for x in (1.0, 2.0, 3.0):
        marker.set_data([x], [0.5])
        demo.png()
    assert len(full_draws) == 1


def test_changing_artists_are_drawn_in_zorder_whatever_order_they_were_marked_in():
    from matplotlib.collections import PolyCollection

    demo = DemoFigure(figsize=(2, 2), dpi=40)
    demo.axes.set(xlim=(0, 4), ylim=(0, 4))
    line = demo.changing(demo.axes.plot([], [], "k-", lw=3)[0])  # zorder 2
    square = demo.changing(demo.axes.add_collection(PolyCollection([], facecolors="C1")))
    demo.png()
    line.set_data([0, 4], [2, 2])
    square.set_verts([[[1, 1], [3, 1], [3, 3], [1, 3]]])  # zorder 1: under the line
    shown = pixels(demo.png())
    np.testing.assert_array_equal(shown, redrawn_from_scratch(demo))
    middle = shown[37:44, 40].max(axis=-1)  # down the middle: the line, over the square
    assert middle.min() < 60  # orange (255, 127, 14) if the square were over it


def test_a_changing_legends_text_changes_without_a_whole_redraw():
    demo, marker, _ = scene()
    legend = demo.changing(demo.axes[0].legend([marker], ["one"], loc="center", fontsize=6))
    demo.png()
    full_draws = []
    draw = demo.figure.canvas.draw
    demo.figure.canvas.draw = lambda: (full_draws.append(1), draw())[1]
    for text in ("two", "three"):
        legend.get_texts()[0].set_text(text)
        shown = pixels(demo.png())
    assert full_draws == []
    np.testing.assert_array_equal(shown, redrawn_from_scratch(demo))


def test_a_change_to_the_background_is_drawn_at_the_next_show():
    demo, marker, _ = scene()
    marker.set_data([5.0], [0.5])
    before = pixels(demo.png())
    demo.axes[0].lines[0].set_color("lime")  # a static artist: the figure goes stale
    after = pixels(demo.png())

    def green(image):
        return ((image[..., 1] > 200) & (image[..., 0] < 100) & (image[..., 2] < 100)).sum()

    assert green(before) == 0 and green(after) > 20
    np.testing.assert_array_equal(after, redrawn_from_scratch(demo))


def test_a_changing_image_leaves_its_axes_frame_on_top():
    demo = DemoFigure(figsize=(2, 2), dpi=40)
    image = demo.changing(demo.axes.imshow(np.ones((8, 8, 3)), interpolation="nearest"))
    demo.axes.set(xticks=[], yticks=[])
    demo.png()
    image.set_data(np.full((8, 8, 3), 0.5))
    shown = pixels(demo.png())
    np.testing.assert_array_equal(shown, redrawn_from_scratch(demo))
    row = 80 - int(round(demo.axes.get_window_extent().y1))
    assert shown[row - 1 : row + 2, 40].min() < 110  # the dark spine, not the image's 128 grey


def test_a_hidden_changing_artist_is_not_drawn():
    demo, marker, _ = scene()
    marker.set_data([5.0], [0.5])
    red = np.all(pixels(demo.png()) == [255, 0, 0], axis=-1).sum()
    marker.set_visible(False)
    assert red > 5
    assert np.all(pixels(demo.png()) == [255, 0, 0], axis=-1).sum() == 0


def test_a_transparent_figure_keeps_its_alpha_channel():
    demo = DemoFigure(figsize=(1, 1), dpi=20)
    demo.figure.set_facecolor((1, 1, 1, 0))
    demo.axes.set_axis_off()
    shown = pixels(demo.png())
    assert shown.shape == (20, 20, 4) and shown[0, 0, 3] == 0


def test_a_demo_figure_is_not_one_of_pyplots_figures():
    before = plt.get_fignums()
    demo, marker, _ = scene()
    marker.set_data([1.0], [0.5])
    demo.show()
    assert plt.get_fignums() == before


def test_a_figure_of_no_axes_takes_its_own():
    demo = DemoFigure(figsize=(2, 2), nrows=0, dpi=20)
    assert demo.axes is None and demo.figure.axes == []
    demo.figure.add_subplot(projection="3d")
    assert pixels(demo.png()).shape == (40, 40, 3)


@pytest.mark.parametrize("figsize", [(4, 0), (4,), (-1, 2)])
def test_a_figsize_that_is_not_two_positive_numbers_is_refused(figsize):
    with pytest.raises(ValueError, match=r"figsize must be \(width, height\) in inches"):
        DemoFigure(figsize=figsize)


@pytest.fixture
def shell():
    """An IPython shell, as in a kernel: display() goes through its display publisher."""
    from IPython.core.interactiveshell import InteractiveShell

    yield InteractiveShell.instance()
    InteractiveShell.clear_instance()


def test_interact_hands_the_demo_figure_to_its_output_as_one_png(shell):
    demo, marker, _ = scene()

    @interact(x=IntSlider(min=0, max=10, value=3))
    def move(x):
        marker.set_data([x], [0.5])
        demo.show()

    first = move.widget.out.outputs
    move.widget.kwargs_widgets[0].value = 8
    second = move.widget.out.outputs
    for outputs in (first, second):
        assert [o["output_type"] for o in outputs] == ["display_data"]
        assert outputs[0]["data"]["text/plain"] == "<PNG 200 x 100>"
    images = [base64.b64decode(o[0]["data"]["image/png"]) for o in (first, second)]
    assert images[0] != images[1]
    np.testing.assert_array_equal(pixels(images[1]), redrawn_from_scratch(demo))


def test_a_stub_not_written_leaves_a_note_and_no_figure(shell):
    demo, marker, _ = scene()

    def rotation_2d(theta):
        raise NotImplementedError

    @interact(x=IntSlider(min=0, max=10, value=3))
    def move(x):
        if attempt(rotation_2d, x) is None:
            return
        demo.show()

    (output,) = move.widget.out.outputs
    assert "image/png" not in output["data"]
    assert output["data"]["text/plain"].startswith("rotation_2d is not implemented yet")
