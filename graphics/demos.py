"""Helpers for the notebooks' interactive figures.

A demo calls the learner's own function, which may not be written yet. The
notebook must still run top to bottom, so a demo goes through :func:`attempt`:
it returns the function's result, or ``None`` after showing a short note
("``rotation_2d`` is not implemented yet") in place of the figure.
"""

from __future__ import annotations

import html
from collections.abc import Callable
from typing import Any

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
    """Show every inline figure at exactly its ``figsize``, so it keeps its size as sliders move.

    JupyterLab's inline backend crops each figure to its drawn content
    (``bbox_inches="tight"``): a longer title or tick label then changes the
    picture's size, and the cell's output jumps on every slider move. A demo
    notebook calls this once in its first demo cell. Outside an IPython kernel
    with the inline backend it does nothing.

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
    config.print_figure_kwargs = {**config.print_figure_kwargs, "bbox_inches": None}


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
