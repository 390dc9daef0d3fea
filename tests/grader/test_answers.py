"""Pictures for check tables and reports: small, crisp, and harmless to a notebook's figures."""

from __future__ import annotations

import base64
import io
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from matplotlib import image as mpimage

from grader.report import answers as render

ROOT = Path(__file__).resolve().parents[2]


def _decode(uri: str) -> np.ndarray:
    prefix = "data:image/png;base64,"
    assert uri.startswith(prefix)
    return mpimage.imread(io.BytesIO(base64.b64decode(uri[len(prefix) :])), format="png")


def test_a_large_answer_becomes_a_picture_of_at_most_256_pixels_a_side():
    answer = np.random.default_rng(0).integers(0, 256, (1000, 700), dtype=np.uint8)
    picture = _decode(render.png_uri(answer))
    assert picture.shape[:2] == (250, 175)


def test_downscaling_keeps_pixels_crisp_by_taking_every_kth_pixel():
    stripes = np.zeros((512, 512))
    stripes[:, ::2] = 1.0
    picture = _decode(render.png_uri(stripes))
    # Every other column of a 512 wide image, kept as is: all black, no grey blur.
    assert picture.shape[:2] == (256, 256)
    assert set(np.unique(picture[..., 0])) == {1.0}


def test_a_single_wrong_pixel_stays_visible_in_the_downscaled_difference():
    expected = np.zeros((1000, 1000))
    got = expected.copy()
    got[501, 333] = 1.0
    pictures = render.images(expected, got)
    difference = _decode(pictures["difference"])
    assert difference.shape[:2] == (250, 250)
    assert difference[..., 0].max() == 1.0
    assert np.count_nonzero(difference[..., 0]) == 1


def test_small_pictures_are_enlarged_to_be_seen():
    assert _decode(render.png_uri(np.eye(4)))[..., 0].shape == (96, 96)


def test_downscale_rejects_a_limit_below_one():
    with pytest.raises(ValueError, match="limit must be at least 1; got 0"):
        render.downscale(np.zeros((4, 4)), limit=0)


def test_floats_within_the_display_tolerance_of_zero_read_as_zero():
    rotation = np.array([[np.cos(np.pi / 2), -1.0], [1.0, np.cos(np.pi / 2)]])
    text = render.short_repr(rotation)
    assert "e-17" not in text and "e+00" not in text
    assert text == "array([[ 0., -1.],\n       [ 1.,  0.]])"
    # A real small number is not hidden.
    assert "1.e-05" in render.short_repr(np.array([1e-5, 1.0]))


def test_making_pictures_neither_imports_pyplot_nor_opens_figures():
    code = (
        "import sys, numpy as np\n"
        "from grader.report import answers as render\n"
        "render.images(np.zeros((300, 300, 3)), np.ones((300, 300, 3)))\n"
        "render.png_uri(np.eye(9, dtype=bool))\n"
        "assert 'matplotlib.pyplot' not in sys.modules, 'pyplot was imported'\n"
        "import matplotlib\n"
        "print(matplotlib.rcParams['backend'])\n"
    )
    env = dict(os.environ, MPLBACKEND="module://matplotlib_inline.backend_inline")
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "module://matplotlib_inline.backend_inline"


def _run(client, code: str, timeout: float = 120) -> list[dict]:
    """Execute ``code`` in the kernel; its outputs (display data, streams, errors) in order."""
    msg_id = client.execute(code)
    outputs = []
    while True:
        message = client.get_iopub_msg(timeout=timeout)
        if message["parent_header"].get("msg_id") != msg_id:
            continue
        kind = message["msg_type"]
        if kind == "status" and message["content"]["execution_state"] == "idle":
            break
        if kind in ("display_data", "execute_result", "stream", "error"):
            outputs.append({"type": kind, **message["content"]})
    reply = client.get_shell_msg(timeout=timeout)
    assert reply["content"]["status"] == "ok", reply["content"]
    return outputs


def _pngs(outputs: list[dict]) -> list[str]:
    return [o["data"]["image/png"] for o in outputs if "image/png" in o.get("data", {})]


def _text(outputs: list[dict]) -> str:
    return "".join(o["text"] for o in outputs if o["type"] == "stream")


@pytest.mark.slow
def test_a_check_with_pictures_leaves_the_kernels_inline_figures_working(tmp_path):
    from jupyter_client.manager import start_new_kernel

    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    env["PYTHONPATH"] = str(ROOT)
    manager, client = start_new_kernel(kernel_name="python3", cwd=str(tmp_path), env=env)
    try:
        figure = "plt.figure(figsize=(2, 2)); plt.plot([0, 1], [1, 0]); plt.show()"
        before = _run(client, f"import matplotlib.pyplot as plt\n{figure}")
        assert len(_pngs(before)) == 1, before
        shown = _run(
            client,
            "import numpy as np\n"
            "from grader.check import check\n"
            "def fill_polygon(vertices, width, height):\n"
            "    return np.zeros((height, width), dtype=bool)\n"
            "result = check('fill_polygon')\n"
            "print(result.passed)",
        )
        tables = [o["data"]["text/html"] for o in shown if "text/html" in o.get("data", {})]
        assert len(tables) == 1 and tables[0].count("<img") >= 3
        assert _text(shown).strip() == "0"
        after = _run(client, f"{figure}\nimport matplotlib\nprint(matplotlib.get_backend())")
        assert len(_pngs(after)) == 1, after
        assert "inline" in _text(after)
        left_open = _run(client, "print(plt.get_fignums())")
        assert _text(left_open).strip() == "[]"
    finally:
        client.stop_channels()
        manager.shutdown_kernel(now=True)
