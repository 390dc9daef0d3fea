"""Run a notebook's cells in a real kernel, then drive its ``interact`` widgets from the kernel.

This is what a learner's sliders do, minus the browser: setting a control's ``value``
runs the demo function again inside the kernel, and the inline backend sends its
figure out as ``image/png`` display data, which is collected here per change.
"""

from __future__ import annotations

import json
import os
import struct
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[2]

# Runs in the kernel: every interact demo of the notebook and its controls, as JSON.
PROBE = r"""
def _course_probe():
    import inspect
    import json

    import ipywidgets

    found = []
    for name, obj in list(get_ipython().user_ns.items()):
        box = getattr(obj, "widget", None)
        if not (callable(obj) and isinstance(box, ipywidgets.interactive)):
            continue
        try:
            source = inspect.getsource(obj)
        except (OSError, TypeError):
            source = ""
        controls = []
        for index, control in enumerate(box.kwargs_widgets):
            entry = {
                "index": index,
                "kwarg": control._kwarg,
                "kind": type(control).__name__,
                "description": control.description,
                "value": control.value,
                "description_width": getattr(control.style, "description_width", ""),
                "width": control.layout.width,
            }
            for key in ("min", "max", "step", "base"):
                if hasattr(control, key):
                    entry[key] = getattr(control, key)
            if hasattr(control, "options"):
                entry["options"] = [str(label) for label in control._options_labels]
            controls.append(entry)
        found.append({"function": name, "source": source, "controls": controls})
    return json.dumps(found)


print(_course_probe())
del _course_probe
"""


@dataclass
class Outputs:
    """What one execution sent: PNG figures, HTML and text, errors."""

    pngs: list[bytes] = field(default_factory=list)
    html: list[str] = field(default_factory=list)
    text: str = ""
    errors: list[str] = field(default_factory=list)


def png_size(png: bytes) -> tuple[int, int]:
    """(width, height) of a PNG, from its IHDR chunk."""
    if png[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"png must start with the PNG signature; got {png[:8]!r}")
    return struct.unpack(">II", png[16:24])


class Kernel:
    """A started kernel and a client, with ``run(code)`` collecting what it shows."""

    def __init__(self, cwd: Path) -> None:
        from jupyter_client.manager import start_new_kernel

        env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
        self.manager, self.client = start_new_kernel(
            kernel_name="python3", cwd=str(cwd), env=env, startup_timeout=120
        )

    def run(self, code: str, timeout: float = 300) -> Outputs:
        import base64

        msg_id = self.client.execute(code, store_history=False)
        out = Outputs()
        while True:
            message = self.client.get_iopub_msg(timeout=timeout)
            if message["parent_header"].get("msg_id") != msg_id:
                continue
            kind, content = message["msg_type"], message["content"]
            if kind == "status" and content["execution_state"] == "idle":
                break
            if kind in ("display_data", "execute_result"):
                data = content["data"]
                if "image/png" in data:
                    out.pngs.append(base64.b64decode(data["image/png"]))
                if "text/html" in data:
                    out.html.append(data["text/html"])
            elif kind == "stream":
                out.text += content["text"]
            elif kind == "error":
                out.errors.append(f"{content['ename']}: {content['evalue']}")
        self.client.get_shell_msg(timeout=timeout)
        return out

    def close(self) -> None:
        self.client.stop_channels()
        self.manager.shutdown_kernel(now=True)


@contextmanager
def notebook_kernel(path: Path) -> Iterator[tuple[Kernel, list[dict]]]:
    """A kernel that has run every code cell of ``path``, and the notebook's demos.

    Raises ``AssertionError`` naming the cell when a cell shows an error.
    """
    notebook = nbformat.read(path, as_version=4)
    kernel = Kernel(path.parent)
    try:
        for number, cell in enumerate(notebook.cells):
            if cell.cell_type != "code":
                continue
            out = kernel.run(cell.source)
            assert not out.errors, f"{path.name} cell {number} raised {out.errors}"
        probe = kernel.run(PROBE)
        assert not probe.errors, probe.errors
        yield kernel, json.loads(probe.text)
    finally:
        kernel.close()


MARK = "course-demo-outputs: "


def set_value(kernel: Kernel, function: str, index: int, value) -> Outputs:
    """Set control ``index`` of demo ``function`` to ``value``; what the demo redrew.

    Setting a control to the value it has sends no change, so then the demo is
    redrawn as it is: either way the outputs are those of the demo at ``value``.
    A demo either hands its drawing to its Output widget whole (``graphics.demos.
    interact``: the kernel holds it as the widget's ``outputs``) or displays it
    while the Output widget captures (``ipywidgets.interact``: display data on
    the kernel's iopub channel); both are collected.
    """
    out = kernel.run(
        f"_course_control = {function}.widget.kwargs_widgets[{index}]\n"
        f"if _course_control.value == {value!r}:\n"
        f"    {function}.widget.update()\n"
        f"else:\n"
        f"    _course_control.value = {value!r}\n"
        "del _course_control\n"
        "import json as _course_json\n"
        f"print({MARK!r} + _course_json.dumps([dict(data=o.get('data', {{}}),"
        f" error=o.get('ename') and o['ename'] + ': ' + o['evalue'])"
        f" for o in {function}.widget.out.outputs]))\n"
        "del _course_json"
    )
    import base64
    import json

    lines = out.text.splitlines()
    held = [json.loads(line[len(MARK) :]) for line in lines if line.startswith(MARK)]
    out.text = "\n".join(line for line in lines if not line.startswith(MARK))
    for output in held[-1] if held else []:
        data = output["data"]
        if output["error"]:
            out.errors.append(output["error"])
        if "image/png" in data:
            out.pngs.append(base64.b64decode(data["image/png"]))
        if "text/html" in data:
            out.html.append(data["text/html"])
    return out
