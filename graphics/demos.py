"""Helpers for the notebooks' interactive figures.

A demo calls the learner's own function, which may not be written yet. The
notebook must still run top to bottom, so a demo goes through :func:`attempt`:
it returns the function's result, or ``None`` after showing a short note
("``rotation_2d`` is not implemented yet") in place of the figure.

The demos' sliders come from :func:`interact`, which behaves like
``ipywidgets.interact`` but hands each drawing to its output area whole,
so that ``jupyter nbconvert --execute`` never stalls on a demo cell
(``docs/notebook-execution.md``).

A demo's picture is a :class:`DemoFigure`: made once, beside the demo, and
changed in place on every slider move (``set_data``, ``set_text``). Only what
the sliders change is drawn again; the rest (axes, ticks, labels, what stays
put) is drawn once and kept, which is what makes a redraw fast.
"""

from __future__ import annotations

import base64
import contextlib
import html
import io
import traceback
from collections.abc import Callable
from typing import Any

from IPython.core.displaypub import DisplayPublisher
from IPython.display import display
from ipywidgets import interactive
from ipywidgets.widgets.interaction import show_inline_matplotlib_plots

__all__ = [
    "DemoFigure",
    "attempt",
    "fixed_margins",
    "fixed_size_figures",
    "interact",
    "note",
    "picture_pixel",
    "wide_label",
]

_NOTE_STYLE = (
    "padding: 0.5em 0.8em; border-left: 4px solid {color}; background: {background};"
    " font-family: sans-serif;"
)


class _Note:
    """A note that shows as HTML in JupyterLab and as plain text elsewhere."""

    def __init__(self, text: str, *, error: bool) -> None:
        self.text = text
        self.error = error

    def _repr_html_(self) -> str:
        style = _NOTE_STYLE.format(
            color="#c0392b" if self.error else "#e6a700",
            background="#fdecea" if self.error else "#fff8e1",
        )
        return f'<div style="{style}">{html.escape(self.text)}</div>'

    def __repr__(self) -> str:
        return self.text


def picture_pixel(event: dict, width: int, height: int) -> tuple[int, int]:
    """The pixel of a picture under an ipyevents mouse event, in the picture's own pixels.

    ``width`` and ``height`` are the picture's size in pixels (its PNG's). The
    event's position is taken relative to the picture's box on the page
    (``relativeX``, ``relativeY``, ``boundingRectWidth``, ``boundingRectHeight``)
    and scaled to that size. ipyevents' own ``dataX`` and ``dataY`` for an
    ``ipywidgets.Image`` are scaled by the ``<img>``'s ``naturalWidth``, which
    is 0 while a new picture is being decoded: a demo that redraws on every
    move would then read a press, move or release in that moment as pixel
    (0, 0). The result is kept inside the picture.

    Examples
    --------
    >>> event = {"relativeX": 41, "relativeY": 10, "boundingRectWidth": 200,
    ...          "boundingRectHeight": 100}
    >>> picture_pixel(event, 100, 50)
    (20, 5)
    >>> picture_pixel({**event, "relativeX": -3}, 100, 50)
    (0, 5)
    """
    box_width = float(event.get("boundingRectWidth") or width)
    box_height = float(event.get("boundingRectHeight") or height)
    x = int(float(event["relativeX"]) * width / box_width)
    y = int(float(event["relativeY"]) * height / box_height)
    return min(max(x, 0), width - 1), min(max(y, 0), height - 1)


def note(text: str, *, error: bool = False) -> None:
    """Show a short message where a figure would be.

    Examples
    --------
    >>> note("move the slider")
    move the slider
    """
    try:
        from IPython.display import display
    except ImportError:  # plain python without IPython: print instead
        print(text)
        return
    display(_Note(text, error=error))


# zlib level of the demos' PNGs: fastest but one, see fixed_size_figures.
PNG_COMPRESS_LEVEL = 1
LABEL_WIDTH = "11em"
CONTROL_WIDTH = "36em"


def wide_label() -> dict[str, dict[str, str]]:
    """Keyword arguments giving a control's label the room it needs.

    ipywidgets cuts a description at about 10 characters ("eye azim…"); a demo
    writes ``FloatSlider(..., description="eye azimuth (°)", **wide_label())``,
    so every label of the course gets ``LABEL_WIDTH`` and the slider beside it
    keeps its length. Fresh dictionaries each call: nothing is shared.

    Examples
    --------
    >>> wide_label()
    {'style': {'description_width': '11em'}, 'layout': {'width': '36em'}}
    """
    return {"style": {"description_width": LABEL_WIDTH}, "layout": {"width": CONTROL_WIDTH}}


def fixed_size_figures() -> None:
    """Show every inline figure at exactly its ``figsize``, quickly, so sliders redraw fast.

    JupyterLab's inline backend crops each figure to its drawn content
    (``bbox_inches="tight"``): a longer title or tick label then changes the
    picture's size, and the cell's output jumps on every slider move; finding
    that crop also costs a second layout pass over the figure. The PNG is
    compressed at zlib level 1 (Pillow's default is 6): on a demo's figure
    that encodes 3-4 times faster for a file about 10 % larger, which the
    browser, on the same machine, reads at no cost. A demo notebook calls this
    once in its first demo cell. Outside an IPython kernel with the inline
    backend it does nothing.

    Examples
    --------
    >>> fixed_size_figures()  # plain python: nothing to configure
    """
    try:
        from IPython import get_ipython
        from matplotlib_inline.config import InlineBackend
    except ImportError:  # no IPython: no inline figures to configure
        return
    shell = get_ipython()
    if shell is None:
        return
    config = InlineBackend.instance(parent=shell)
    # Setting the trait makes matplotlib_inline register the figure formatter again.
    config.print_figure_kwargs = {
        **config.print_figure_kwargs,
        "bbox_inches": None,
        "pil_kwargs": {"compress_level": PNG_COMPRESS_LEVEL},
    }


def fixed_margins(
    fig: Any,
    *,
    left: float = 0.1,
    right: float = 0.1,
    bottom: float = 0.1,
    top: float = 0.3,
    wspace: float = 0.2,
    hspace: float = 0.4,
) -> None:
    """Place a figure's grid of axes with margins and gaps given in inches.

    ``fig.tight_layout()`` and ``layout="constrained"`` measure every tick
    label and title before each drawing: on this course's machines that doubles
    a slider's redraw. A demo's figure keeps one size and one arrangement
    whatever its sliders say, so its margins can be written once instead. In
    inches, so one call suits a helper that draws one panel or four.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        A figure whose axes come from ``subplots`` (a grid).
    left, right, bottom, top : float
        The room between the grid and each edge of the figure, in inches: the
        tick labels, axis labels and titles live there.
    wspace, hspace : float
        The gap between neighbouring axes, across and down, in inches.

    Raises
    ------
    ValueError
        When the margins leave the grid no room.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> fig = Figure(figsize=(8, 4))
    >>> axes = fig.subplots(1, 2)
    >>> fixed_margins(fig, left=0.4, right=0.2, bottom=0.4, top=0.4, wspace=0.6)
    >>> [round(float(v), 3) for v in axes[1].get_position().bounds]
    [0.55, 0.1, 0.425, 0.8]
    """
    width, height = fig.get_size_inches()
    if left + right >= width or bottom + top >= height:
        raise ValueError(
            f"margins must leave room in a {width:g} x {height:g} in figure;"
            f" got left + right = {left + right:g} in, bottom + top = {bottom + top:g} in"
        )
    grid = next((ax.get_subplotspec() for ax in fig.axes if ax.get_subplotspec()), None)
    rows, columns = (1, 1) if grid is None else grid.get_gridspec().get_geometry()
    # matplotlib's wspace and hspace are fractions of the average axes' width and height.
    inner_width, inner_height = width - left - right, height - bottom - top
    axes_width = (inner_width - (columns - 1) * wspace) / columns
    axes_height = (inner_height - (rows - 1) * hspace) / rows
    if axes_width <= 0 or axes_height <= 0:
        raise ValueError(
            f"wspace and hspace must leave room for {rows} x {columns} axes;"
            f" got wspace = {wspace:g} in, hspace = {hspace:g} in"
        )
    fig.subplots_adjust(
        left=left / width,
        right=1 - right / width,
        bottom=bottom / height,
        top=1 - top / height,
        wspace=wspace / axes_width,
        hspace=hspace / axes_height,
    )


class _PNG:
    """A drawn PNG for ``display``: shown as the image, printed as its size."""

    def __init__(self, data: bytes, width: int, height: int) -> None:
        self.data, self.width, self.height = data, width, height

    def _repr_png_(self) -> str:
        # Base64 text, as matplotlib's inline figures give it: the output stays JSON as it is.
        return base64.b64encode(self.data).decode("ascii")

    def __repr__(self) -> str:
        return f"<PNG {self.width} x {self.height}>"


class DemoFigure:
    """A demo's figure, made once and changed in place each time a slider moves.

    A demo that builds a new figure on every move pays for matplotlib making
    its axes, ticks and labels anew and laying out their text: 100-200 ms
    for two panels on the course's machines. A ``DemoFigure`` is made once,
    in the demo's cell; the demo function then changes its artists in place
    (``line.set_data``, ``image.set_data``, ``text.set_text``, ``set_visible``)
    and calls :meth:`show`.

    The artists that the sliders change are marked with :meth:`changing`. The
    rest of the figure, the background, is drawn once and kept as pixels:
    :meth:`show` puts it back and draws only the changing artists over it,
    with their axes' frame, in the order of their ``zorder`` as a whole draw
    would (an image under the frame, lines over a grid marked changing too).
    A redraw costs what those artists cost plus the PNG's encoding. When
    anything else changes (a static artist's data, an axis limit, a new
    artist), matplotlib marks the figure stale and the next :meth:`show` draws
    the background again.

    The figure has its own Agg canvas and never joins pyplot's list of
    figures, so pyplot never shows it a second time and nothing is left open.

    Parameters
    ----------
    figsize : tuple of float
        (width, height) in inches; the PNG is ``figsize`` times the figure's
        dpi in pixels (``rcParams["figure.dpi"]`` unless ``dpi`` is given).
    nrows, ncols : int
        The grid of axes, as ``matplotlib.pyplot.subplots`` makes it; 0 rows
        makes no axes (add them to :attr:`figure` yourself, e.g. a 3D one).
    dpi : float, optional
        Pixels per inch.
    **subplots
        Passed to ``Figure.subplots`` (``gridspec_kw``, ``subplot_kw``, ...).

    Attributes
    ----------
    figure : matplotlib.figure.Figure
        The figure.
    axes : matplotlib.axes.Axes or numpy.ndarray of Axes or None
        What ``Figure.subplots`` returned (one Axes for a 1 x 1 grid).

    Raises
    ------
    ValueError
        When ``figsize`` is not two positive numbers.

    Examples
    --------
    >>> demo = DemoFigure(figsize=(2, 1), dpi=50)
    >>> demo.axes.set(xlim=(0, 10), ylim=(0, 1))
    [(0.0, 10.0), (0.0, 1.0)]
    >>> marker = demo.changing(demo.axes.plot([], [], "ko")[0])
    >>> for x in (2, 8):  # what a demo function does on each slider move
    ...     marker.set_data([x], [0.5])
    ...     demo.show()
    <PNG 100 x 50>
    <PNG 100 x 50>
    >>> demo.png()[:4]
    b'\x89PNG'
    """

    def __init__(
        self,
        figsize: tuple[float, float],
        nrows: int = 1,
        ncols: int = 1,
        *,
        dpi: float | None = None,
        **subplots: Any,
    ) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        size = tuple(figsize)
        if len(size) != 2 or not all(float(v) > 0 for v in size):
            raise ValueError(
                f"figsize must be (width, height) in inches, both > 0; got {figsize!r}"
            )
        self.figure = Figure(figsize=size, dpi=dpi)
        FigureCanvasAgg(self.figure)
        self.axes = self.figure.subplots(nrows, ncols, **subplots) if nrows and ncols else None
        self._changing: list[Any] = []
        self._frame: set[Any] = set()
        self._background: Any = None

    def changing(self, artist: Any) -> Any:
        """Mark ``artist`` as one the sliders change; it is drawn anew by every :meth:`show`.

        Returns the artist, so that it can be marked where it is made:
        ``marker = demo.changing(ax.plot([], [], "k+")[0])``.
        """
        # matplotlib's own flag: left out of the full draw, and its changes do not make the
        # figure stale. Its parts too (a legend's texts, an annotation's arrow), which it
        # draws itself: a change to one of them is a change to it.
        parts = [artist]
        while parts:
            part = parts.pop()
            part.set_animated(True)
            parts += part.get_children()
        self._changing.append(artist)
        axes = artist.axes
        if axes is not None and not any(spine in self._frame for spine in axes.spines.values()):
            # Its axes' frame is drawn with it, as a whole draw would (above an image).
            for spine in axes.spines.values():
                spine.set_animated(True)
                self._frame.add(spine)
                self._changing.append(spine)
        return artist

    def _draw(self) -> None:
        canvas = self.figure.canvas
        if self._background is None or self.figure.stale:
            canvas.draw()  # everything but the changing artists
            self._background = canvas.copy_from_bbox(self.figure.bbox)
        else:
            canvas.restore_region(self._background)
        for artist in sorted(self._changing, key=lambda a: a.get_zorder()):  # stable
            if artist in self._frame and not (artist.axes.axison and artist.axes.get_frame_on()):
                continue  # a whole draw leaves out the frame of axes turned off
            self.figure.draw_artist(artist)

    def png(self) -> bytes:
        """The figure as it is now, drawn into PNG bytes (zlib level ``PNG_COMPRESS_LEVEL``)."""
        import numpy as np
        from PIL import Image

        self._draw()
        pixels = np.asarray(self.figure.canvas.buffer_rgba())
        if self.figure.get_facecolor()[3] == 1.0:  # opaque: RGB, a quarter less to compress
            pixels = pixels[..., :3]
        buffer = io.BytesIO()
        Image.fromarray(np.ascontiguousarray(pixels)).save(
            buffer, format="png", compress_level=PNG_COMPRESS_LEVEL
        )
        return buffer.getvalue()

    def show(self) -> None:
        """Draw the figure as it is now and show it in the demo's output, as one PNG."""
        width, height = self.figure.canvas.get_width_height()
        display(_PNG(self.png(), width, height))


def attempt(function: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
    """Call a learner's ``function``; on failure show why and return ``None``.

    ``NotImplementedError`` (a stub not filled in yet) shows "not implemented
    yet"; any other exception shows its type and message, so a half-written
    function never stops the rest of the notebook.

    Parameters
    ----------
    function : callable
        The learner's function.
    *args, **kwargs
        What to call it with.

    Returns
    -------
    object or None
        The function's result, or ``None`` when it raised.

    Examples
    --------
    >>> def rotation_2d(theta):
    ...     raise NotImplementedError("write rotation_2d")
    >>> attempt(rotation_2d, 0.5) is None
    rotation_2d is not implemented yet: write it in its cell above and run that cell, then
    move a slider here or run this cell again.
    True
    >>> attempt(abs, -2)
    2
    """
    name = getattr(function, "__name__", "this function")
    try:
        return function(*args, **kwargs)
    except NotImplementedError:
        note(
            f"{name} is not implemented yet: write it in its cell above and run that cell,"
            " then move a slider here or run this cell again."
        )
    except Exception as error:  # noqa: BLE001 - any learner bug must leave the demo standing
        note(f"{name} raised {type(error).__name__}: {error}", error=True)
    return None


# Why the demos do not use ipywidgets.interact: nbclient (nbconvert --execute, papermill,
# jupyter-book) mimics JupyterLab's Output widget. While a cell runs, each output routed
# into an Output widget makes nbclient send a comm message on the kernel's shell socket,
# through a synchronous shadow of the asyncio socket on which it is awaiting the cell's
# reply. When the reply arrives at that moment, the send swallows its wake-up: nbclient sits
# until the cell timeout, or forever with none (nbclient issue 312). interact routes the
# first drawing into its Output widget while the cell runs; _Interactive instead draws into
# a list and hands it to the widget as its `outputs`, which nbclient only records.
# It can go when nbclient no longer sends on the shell socket behind pyzmq's back:
# docs/notebook-execution.md says how to check.
class _Stream(io.TextIOBase):
    """``sys.stdout`` or ``sys.stderr`` for a demo: text lands in ``outputs`` as a stream."""

    def __init__(self, outputs: list[dict[str, Any]], name: str) -> None:
        super().__init__()
        self._outputs = outputs
        self._name = name

    def writable(self) -> bool:
        return True

    def write(self, text: str) -> int:
        last = self._outputs[-1] if self._outputs else None
        if last is not None and last["output_type"] == "stream" and last["name"] == self._name:
            last["text"] += text
        else:
            self._outputs.append({"output_type": "stream", "name": self._name, "text": text})
        return len(text)


class _Publisher(DisplayPublisher):
    """IPython's display publisher for a demo: each ``display`` lands in ``outputs``."""

    def __init__(self, outputs: list[dict[str, Any]], **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._outputs = outputs

    def publish(self, data, metadata=None, source=None, *, transient=None, update=False, **kw):
        if not update:  # an update of an earlier display belongs to the cell that made it
            self._outputs.append(
                {"output_type": "display_data", "data": data, "metadata": metadata or {}}
            )

    def clear_output(self, wait: bool = False) -> None:
        self._outputs.clear()


@contextlib.contextmanager
def _recording(outputs: list[dict[str, Any]]):
    """Send what the body prints and displays, in order, to ``outputs``."""
    from IPython import get_ipython

    shell = get_ipython()
    publisher = None if shell is None else shell.display_pub
    if shell is not None:
        shell.display_pub = _Publisher(outputs, parent=shell, shell=shell)
    try:
        with (
            contextlib.redirect_stdout(_Stream(outputs, "stdout")),
            contextlib.redirect_stderr(_Stream(outputs, "stderr")),
        ):
            yield
    finally:
        if shell is not None:
            shell.display_pub = publisher


class _Interactive(interactive):
    """``ipywidgets.interactive`` whose drawing reaches its Output widget in one piece."""

    def update(self, *args: Any) -> None:
        outputs: list[dict[str, Any]] = []
        with _recording(outputs):
            try:
                self.kwargs = {w._kwarg: w.get_interact_value() for w in self.kwargs_widgets}
                self.result = self.f(**self.kwargs)
                show_inline_matplotlib_plots()
                if self.result is not None:  # as interact: a returned value is shown
                    display(self.result)
            except Exception as error:  # noqa: BLE001 - shown in the demo, as interact does
                outputs.append(
                    {
                        "output_type": "error",
                        "ename": type(error).__name__,
                        "evalue": str(error),
                        "traceback": traceback.format_exception(error),
                    }
                )
        self.out.outputs = tuple(outputs)


def interact(**controls: Any) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Show sliders for a demo function and redraw it when they move.

    Used as ``ipywidgets.interact`` is, as a decorator with one control per
    argument: a widget (``FloatSlider(...)``) or an abbreviation (``(0, 10)``).
    The function runs right away and again on every change; what it prints
    and shows (figures, notes) replaces the output below the controls in one
    piece, so notebook runners such as ``jupyter nbconvert --execute`` never
    wait on a demo cell (``docs/notebook-execution.md``).

    Parameters
    ----------
    **controls
        One control per argument of the function, as ``ipywidgets.interact``
        takes them.

    Returns
    -------
    callable
        A decorator. It shows the controls and returns the function itself,
        with the controls and output as its ``widget`` attribute.

    Examples
    --------
    >>> @interact(x=(0, 10))  # doctest: +ELLIPSIS
    ... def double(x=4):
    ...     print(2 * x)
    _Interactive(...)
    >>> double.widget.out.outputs
    ({'output_type': 'stream', 'name': 'stdout', 'text': '8\\n'},)
    """

    def decorate(function: Callable[..., Any]) -> Callable[..., Any]:
        widget = _Interactive(function, **controls)
        function.widget = widget
        display(widget)
        return function

    return decorate
