"""Every slider of every solution notebook, moved in a real kernel after the notebook ran.

Each control is set to a few values spread over its range, the way a learner drags
it; the inline backend's ``image/png`` output is collected each time. A slider must
change its figure between neighbouring values, a demo draws one figure of one size
whatever its sliders say, and every label is a readable one with room to show.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from graphics.demos import CONTROL_WIDTH, LABEL_WIDTH
from tests.notebooks.kernel import ROOT, notebook_kernel, png_size, set_value

pytestmark = pytest.mark.slow

SOLUTIONS = sorted((ROOT / "solutions").glob("*.ipynb"))
SLIDERS = ("FloatSlider", "IntSlider", "FloatLogSlider")
# Controls whose label sits in a column on their left (a checkbox's is beside its box).
LABELLED = (*SLIDERS, "Dropdown")
# The longest label that fits LABEL_WIDTH in JupyterLab's font (the browser test measures it).
LONGEST_LABEL = 20
SUBSCRIPTS = re.compile("[\u2080-\u209c]")


def label_problems(control: dict, source: str) -> list[str]:
    """What is wrong with one control's label, as readable sentences (empty: nothing)."""
    text, kwarg = control["description"], control["kwarg"]
    problems = []
    if not re.search(r"[A-Za-z]{3,}", text):
        problems.append(f"{text!r} has no word a learner can read (only symbols or a letter)")
    if "_" in text or SUBSCRIPTS.search(text):
        problems.append(f"{text!r} mixes notations: write 'kd', 'scale x', not k_d or sₓ")
    if "°" in text and not text.endswith(" (°)"):
        problems.append(f"{text!r} gives degrees other than as a final ' (°)'")
    angle = re.search(rf"(radians|deg2rad)\(\s*{re.escape(kwarg)}\b", source)
    if angle and not text.endswith(" (°)"):
        problems.append(f"{text!r} is an angle in degrees but does not say ' (°)'")
    if len(text) > LONGEST_LABEL:
        problems.append(f"{text!r} is longer than {LONGEST_LABEL} characters")
    wide = control["description_width"] == LABEL_WIDTH and control["width"] == CONTROL_WIDTH
    if control["kind"] in LABELLED and not wide:
        problems.append(
            f"{text!r} has label width {control['description_width']!r} and width "
            f"{control['width']!r}; give it **wide_label()"
        )
    return problems


def _samples(control: dict, count: int = 5) -> list:
    low, high = control["min"], control["max"]
    step = control.get("step") or 1
    steps = [round((high - low) * k / (count - 1) / step) for k in range(count)]
    if control["kind"] == "FloatLogSlider":
        return [control["base"] ** (low + s * step) for s in steps]
    values = [low + s * step for s in steps]
    return [int(v) for v in values] if control["kind"] == "IntSlider" else values


@pytest.mark.parametrize("path", SOLUTIONS, ids=[p.stem for p in SOLUTIONS])
def test_every_slider_changes_its_one_figure_of_one_size(path: Path):
    problems: list[str] = []
    with notebook_kernel(path) as (kernel, demos):
        assert demos, f"{path.name} has no interact demo"
        for demo in demos:
            name = demo["function"]
            sizes: dict[tuple[int, int], str] = {}
            for control in demo["controls"]:
                where = f"{name}: {control['description']!r}"
                problems += [f"{name}: {p}" for p in label_problems(control, demo["source"])]
                if control["kind"] not in SLIDERS:
                    continue
                shown = []
                for value in _samples(control):
                    out = set_value(kernel, name, control["index"], value)
                    if out.errors:
                        problems.append(f"{where} at {value}: {out.errors}")
                    if len(out.pngs) > 1:
                        problems.append(f"{where} at {value} drew {len(out.pngs)} figures, not 1")
                    for png in out.pngs:
                        sizes.setdefault(png_size(png), f"{control['description']!r} = {value}")
                    shown.append((value, tuple(out.pngs), tuple(out.html)))
                set_value(kernel, name, control["index"], control["value"])
                for (a, *seen_a), (b, *seen_b) in zip(shown, shown[1:], strict=False):
                    if seen_a == seen_b:
                        problems.append(f"{where}: the same output at {a} and at {b}")
            if len(sizes) > 1:
                problems.append(f"{name}: the figure changes size: {sizes}")
        left = kernel.run("import matplotlib.pyplot as plt\nprint(len(plt.get_fignums()))")
        if left.text.strip() != "0":
            problems.append(f"{left.text.strip()} figures left open")
    assert problems == [], "\n".join(problems)


def test_label_problems_name_each_kind_of_bad_label():
    base = {"kind": "FloatSlider", "kwarg": "theta"}
    base |= {"description_width": LABEL_WIDTH, "width": CONTROL_WIDTH}
    source = "def f(theta):\n    R = rotation_2d(np.radians(theta))\n"
    assert label_problems({**base, "description": "angle θ (°)"}, source) == []
    assert "no word" in label_problems({**base, "description": "θ (°)"}, source)[0]
    assert "notations" in label_problems({**base, "description": "k_d angle"}, "")[0]
    assert "notations" in label_problems({**base, "description": "kₐ angle"}, "")[0]
    assert "final ' (°)'" in label_problems({**base, "description": "azimuth°"}, "")[0]
    assert "does not say" in label_problems({**base, "description": "angle"}, source)[0]
    assert "longer than" in label_problems({**base, "description": "a" * 21}, "")[0]
    narrow = {**base, "description": "angle (°)", "description_width": ""}
    assert "wide_label()" in label_problems(narrow, source)[0]
