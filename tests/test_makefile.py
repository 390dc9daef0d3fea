"""What ``make lab`` and ``make test`` install and run, read from make's own dry run."""

from __future__ import annotations

import json
import os
import re
import shlex
import signal
import socket
import subprocess
import sys
import time
import tomllib
import urllib.error
import urllib.parse
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ANNOUNCEMENTS = "@jupyterlab/apputils-extension:announcements"


def _dry_run(target: str, tmp_path: Path) -> list[str]:
    # A venv that does not exist yet: make prints every step a fresh clone would take.
    result = subprocess.run(
        ["make", "--dry-run", "--no-print-directory", target, f"VENV={tmp_path / 'venv'}"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    )
    return [line for line in result.stdout.splitlines() if line.strip()]


def _installs(lines: list[str]) -> list[str]:
    return [line for line in lines if " -m pip install " in line]


def test_make_lab_installs_the_course_alone_under_the_lock(tmp_path):
    installs = _installs(_dry_run("lab", tmp_path))
    assert installs, "make lab installs nothing"
    for line in installs:
        assert "--constraint constraints.txt" in line, line
        assert "[test" not in line and "bench" not in line and "dev]" not in line, line
    assert any(line.endswith(" -e .") for line in installs), installs


def test_make_test_adds_the_test_bench_and_dev_extras_under_the_lock(tmp_path):
    installs = _installs(_dry_run("test", tmp_path))
    assert any(line.endswith(" -e '.[test,bench,dev]'") for line in installs), installs
    assert all("--constraint constraints.txt" in line for line in installs), installs


def test_make_lab_opens_the_repository_root_on_the_notebooks_folder(tmp_path):
    lines = _dry_run("lab", tmp_path)
    command = shlex.split(" ".join(line.rstrip("\\") for line in lines[-2:]))
    # The recipe's last (continued) line: env assignment, jupyter lab, its options.
    assert command[0] == f"JUPYTER_CONFIG_PATH={ROOT / '.jupyter'}"
    assert command[1].endswith("/bin/jupyter") and command[2] == "lab"
    assert f"--ServerApp.root_dir={ROOT}" in command
    assert "--LabApp.default_url=/lab/tree/notebooks" in command
    assert ("--allow-root" in command) == (os.geteuid() == 0)


def test_the_project_config_turns_the_news_announcements_off():
    page_config = json.loads((ROOT / ".jupyter" / "labconfig" / "page_config.json").read_text())
    assert page_config == {"disabledExtensions": {ANNOUNCEMENTS: True}}
    # And JupyterLab reads it so: its own extension listing, under make lab's config path.
    env = dict(os.environ, JUPYTER_CONFIG_PATH=str(ROOT / ".jupyter"))
    listing = subprocess.run(
        [Path(sys.executable).parent / "jupyter-labextension", "list"],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    disabled = (listing.stdout + listing.stderr).split("Disabled extensions:")[-1]
    assert re.search(rf"^\s+{re.escape(ANNOUNCEMENTS)}\s*$", disabled, re.M), listing


def test_the_lock_pins_every_package_to_one_version():
    lines = (ROOT / "constraints.txt").read_text().splitlines()
    pins = [line for line in lines if line and not line.startswith("#")]
    assert all(re.fullmatch(r"[A-Za-z0-9_.\-]+==[\w.+!\-]+", pin) for pin in pins), pins
    names = {pin.split("==")[0].lower().replace("_", "-") for pin in pins}
    assert {"jupyterlab", "ipykernel", "ipywidgets", "nbclient", "numpy", "pyzmq"} <= names
    assert len(names) == len(pins), "a package is pinned twice"


def test_every_dependency_of_the_course_is_in_the_lock():
    # A dependency added to pyproject.toml without `make lock` would float unpinned.
    from packaging.requirements import Requirement

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    wanted = list(project["dependencies"])
    for extra in project["optional-dependencies"].values():
        wanted += extra
    names = {
        Requirement(spec).name.lower().replace("_", "-")
        for spec in wanted
        if Requirement(spec).marker is None or Requirement(spec).marker.evaluate()
    } - {project["name"]}  # an extra that pulls in others names the course itself
    pins = (ROOT / "constraints.txt").read_text().splitlines()
    locked = {pin.split("==")[0].lower().replace("_", "-") for pin in pins if "==" in pin}
    assert names - locked == set(), "not in constraints.txt: run `make lock`"


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


class _NoRedirect(urllib.request.HTTPRedirectHandler):
    def redirect_request(self, *args, **kwargs):
        return None


def test_make_lab_serves_the_repository_opens_on_the_notebooks_and_has_no_news(tmp_path):
    port = _free_port()
    venv = Path(sys.prefix)
    options = f"--port={port} --ServerApp.ip=127.0.0.1 --no-browser --ServerApp.token="
    log = (tmp_path / "lab.log").open("w")
    # The real `make lab`, in this venv, told not to reinstall (-o: take the stamp as is).
    lab = subprocess.Popen(
        ["make", "--no-print-directory", "lab", f"VENV={venv}", f"LAB_ARGS={options}"]
        + ["-o", str(venv / ".installed-lab")],
        cwd=ROOT,
        stdout=log,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    url = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                urllib.request.urlopen(f"{url}/api/status", timeout=2).close()
                break
            except OSError:
                assert lab.poll() is None, (tmp_path / "lab.log").read_text()
                assert time.monotonic() < deadline, (tmp_path / "lab.log").read_text()
                time.sleep(0.3)
        opener = urllib.request.build_opener(_NoRedirect)
        with pytest.raises(urllib.error.HTTPError) as redirect:
            opener.open(f"{url}/", timeout=10)
        location = urllib.parse.urlsplit(redirect.value.headers["Location"])
        assert location.path == "/lab/tree/notebooks", location

        def listing(folder: str) -> set[str]:
            with urllib.request.urlopen(f"{url}/api/contents/{folder}", timeout=10) as reply:
                return {item["name"] for item in json.load(reply)["content"]}

        assert {"notebooks", "docs", "solutions"} <= listing("")
        assert "conventions.md" in listing("docs")
        assert "01_transformations_2d.ipynb" in listing("notebooks")
        with urllib.request.urlopen(f"{url}/lab/tree/notebooks", timeout=30) as reply:
            page = reply.read().decode()
        config = json.loads(
            re.search(r'id="jupyter-config-data"[^>]*>\s*(\{.*?\})\s*</script>', page, re.S)[1]
        )
        assert ANNOUNCEMENTS in config["disabledExtensions"]
    finally:
        os.killpg(lab.pid, signal.SIGTERM)
        lab.wait(timeout=30)
        log.close()
