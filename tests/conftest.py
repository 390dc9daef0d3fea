"""Keep Jupyter, matplotlib and browsers out of the user's home during tests."""

from __future__ import annotations

import os
import tempfile

import matplotlib

matplotlib.use("Agg")

_HOME = tempfile.mkdtemp(prefix="graphics-course-tests-")
for _var, _sub in [
    ("JUPYTER_CONFIG_DIR", "jupyter-config"),
    ("JUPYTER_DATA_DIR", "jupyter-data"),
    ("JUPYTER_RUNTIME_DIR", "jupyter-runtime"),
    ("MPLCONFIGDIR", "matplotlib"),
    ("XDG_CACHE_HOME", "cache"),
    ("XDG_CONFIG_HOME", "config"),
]:
    os.environ.setdefault(_var, os.path.join(_HOME, _sub))
