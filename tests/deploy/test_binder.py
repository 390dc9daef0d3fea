"""binder/: the course installs as repo2docker would build it, into a fresh environment."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.slow

# What repo2docker copies into the image: the repository, not what building here left.
LEFT_OUT = shutil.ignore_patterns(
    ".git", ".venv*", "node_modules", "__pycache__", "*.egg-info", "build", ".pytest_cache"
)


def test_binder_installs_the_course_into_a_fresh_environment(tmp_path):
    repo = tmp_path / "repo"
    shutil.copytree(ROOT, repo, ignore=LEFT_OUT, symlinks=True)
    venv = tmp_path / "env"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    python = venv / "bin" / "python"
    # The tests move XDG_CACHE_HOME into a scratch folder; pip's own cache saves the downloads.
    env = dict(
        os.environ,
        PIP_CACHE_DIR=os.environ.get("PIP_CACHE_DIR", str(Path.home() / ".cache" / "pip")),
        PATH=f"{venv / 'bin'}{os.pathsep}{os.environ['PATH']}",
        HOME=str(tmp_path / "home"),
        VIRTUAL_ENV=str(venv),
    )
    (tmp_path / "home").mkdir()
    # As repo2docker: `pip install -r binder/requirements.txt` in the root, then postBuild.
    subprocess.run(
        [str(python), "-m", "pip", "install", "--quiet", "-r", "binder/requirements.txt"],
        cwd=repo,
        env=env,
        check=True,
        timeout=900,
    )
    built = subprocess.run(
        [str(repo / "binder" / "postBuild")],
        cwd=repo,
        env=env,
        check=True,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert built.stdout.strip() == "course graphics ready"
    assert (tmp_path / "home" / ".jupyter" / "labconfig" / "page_config.json").is_file()

    # The course is installed (not read from the copy), the learner's check() works with it.
    probe = subprocess.run(
        [
            str(python),
            "-c",
            "import graphics, grader, jupyterlab, ipywidgets, numpy as np\n"
            "from graphics.transforms import rotation_2d\n"
            "print(graphics.__file__)\n"
            "print(rotation_2d(np.pi / 2).round(12).tolist())",
        ],
        cwd=tmp_path,
        env=env,
        check=True,
        capture_output=True,
        text=True,
    )
    where, matrix = probe.stdout.splitlines()
    assert where.startswith(str(venv)), where
    assert matrix == "[[0.0, -1.0], [1.0, 0.0]]"
    # The Python it declares is the one this was tested with.
    version = f"python-{sys.version_info.major}.{sys.version_info.minor}"
    assert (repo / "binder" / "runtime.txt").read_text().strip() == version
