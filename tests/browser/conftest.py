"""A real JupyterLab server and a real headless Chromium, for tests about what a learner sees.

``open_and_run_all(page, lab_url, notebook)`` opens a notebook, waits until its session
has a started kernel whose connection is up and idle, runs all cells once, and waits for
every code cell to finish. It does not trust JupyterLab's execution indicator for the
start: that reads "idle" before any kernel exists, and a Run All sent then is lost. When
the kernel is not ready, or no cell starts, within a deadline, it fails with a plain
message and a screenshot; it never resends, reloads or retries.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
# The same project-local Jupyter configuration as `make lab` (no news pop-up).
PROJECT_JUPYTER_CONFIG = ROOT / ".jupyter"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
# A cold start on a loaded 2-core machine: the server starts a kernel, which imports numpy
# and matplotlib; about 5 s here, idle. A notebook then runs for up to a minute.
KERNEL_READY_SECONDS = 120
FIRST_CELL_SECONDS = 30
ALL_CELLS_SECONDS = 240

# The state of one notebook's session, read through the application object that
# --LabApp.expose_app_in_browser puts on the page as window.jupyterapp.
_SESSION_STATE = """
(path) => {
  const app = window.jupyterapp;
  if (!app || !app.shell) return {app: false};
  for (const widget of app.shell.widgets('main')) {
    if (!widget.context || widget.context.path !== path || !widget.sessionContext) continue;
    const session = widget.sessionContext;
    const kernel = session.session ? session.session.kernel : null;
    return {
      app: true,
      document: widget.context.isReady,
      session: session.isReady,
      kernel: kernel ? kernel.name : null,
      connection: kernel ? kernel.connectionStatus : null,
      status: kernel ? kernel.status : null,
    };
  }
  return {app: true, document: false};
}
"""
_KERNEL_READY = f"""
(path) => {{
  const state = ({_SESSION_STATE})(path);
  return state.document && state.session && state.connection === 'connected'
    && state.status === 'idle';
}}
"""
_RUN_ALL = """
(path) => {
  const app = window.jupyterapp;
  const widget = app.shell.currentWidget;
  if (!widget || !widget.context || widget.context.path !== path) {
    return 'the current tab is not ' + path;
  }
  // The command behind the menu item Run > Run All Cells.
  app.commands.execute('notebook:run-all-cells');
  return '';
}
"""
_PROMPTS = "Array.from(document.querySelectorAll('.jp-CodeCell .jp-InputArea-prompt'))"
_A_CELL_STARTED = f"() => {_PROMPTS}.some(p => /\\[(\\*|\\d+)\\]/.test(p.textContent))"
_ALL_CELLS_DONE = f"""
(path) => {{
  const state = ({_SESSION_STATE})(path);
  const prompts = {_PROMPTS};
  return state.status === 'idle' && prompts.length > 0
    && prompts.every(p => /\\[\\d+\\]/.test(p.textContent));
}}
"""


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def lab_environment(home: Path) -> dict[str, str]:
    """The environment for a JupyterLab whose state stays under ``home``.

    Jupyter, matplotlib and Chromium would otherwise write into the user's home. The
    project's own ``.jupyter`` comes first on the config path, as under ``make lab``.
    """
    env = dict(os.environ)
    env.update(
        {
            "JUPYTER_CONFIG_DIR": str(home / "config"),
            "JUPYTER_CONFIG_PATH": str(PROJECT_JUPYTER_CONFIG),
            "JUPYTER_RUNTIME_DIR": str(home / "runtime"),
            "MPLCONFIGDIR": str(home / "mpl"),
            "XDG_CACHE_HOME": str(home / "cache"),
            "XDG_CONFIG_HOME": str(home / "xdg-config"),
        }
    )
    env.pop("JUPYTER_DATA_DIR", None)
    return env


@pytest.fixture(scope="session")
def lab_root(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("lab-root")


@pytest.fixture(scope="session")
def lab_url(lab_root: Path, tmp_path_factory) -> Iterator[str]:
    """Start ``jupyter lab`` on a free loopback port with no token, serving ``lab_root``."""
    home = tmp_path_factory.mktemp("lab-home")
    # Render every cell, not only those in view, so a test can find any cell's widgets;
    # start the notebook's own kernel without asking (else a "Select Kernel" dialog may
    # sit in front of the notebook).
    settings = home / "config" / "lab" / "user-settings" / "@jupyterlab" / "notebook-extension"
    settings.mkdir(parents=True)
    (settings / "tracker.jupyterlab-settings").write_text(
        json.dumps({"windowingMode": "none", "autoStartDefaultKernel": True})
    )
    port = _free_port()
    log = (home / "jupyter-lab.log").open("w")
    server = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "jupyterlab",
            f"--ServerApp.root_dir={lab_root}",
            f"--ServerApp.port={port}",
            "--ServerApp.ip=127.0.0.1",
            "--ServerApp.token=",
            "--ServerApp.password=",
            "--ServerApp.open_browser=False",
            "--LabApp.expose_app_in_browser=True",
            "--allow-root",
            "--no-browser",
        ],
        env=lab_environment(home),
        stdout=log,
        stderr=subprocess.STDOUT,
    )
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 60
    while True:
        try:
            urllib.request.urlopen(f"{url}/api/status", timeout=2).close()
            break
        except OSError:
            if server.poll() is not None or time.monotonic() > deadline:
                server.kill()
                pytest.fail(
                    f"jupyter lab did not start on {url} (exit code {server.poll()});"
                    f" its log: {log.name}"
                )
            time.sleep(0.3)
    try:
        yield url
    finally:
        server.terminate()
        try:
            server.wait(timeout=15)
        except subprocess.TimeoutExpired:
            server.kill()
        log.close()


@pytest.fixture(scope="session")
def browser():
    if CHROMIUM is None:
        pytest.fail("chromium is not installed: `apt-get install chromium` (.ci/run does it)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(
            executable_path=CHROMIUM,
            args=CHROMIUM_FLAGS,
        )
        try:
            yield browser
        finally:
            browser.close()


@pytest.fixture
def page(browser, request, tmp_path):
    """A fresh browser page; a failed test leaves a screenshot of it."""
    context = browser.new_context(viewport={"width": 1400, "height": 1000})
    page = context.new_page()
    yield page
    report = getattr(request.node, "report_call", None)
    if report is not None and report.failed:
        shot = tmp_path / "failure.png"
        page.screenshot(path=str(shot), full_page=True)
        print(f"screenshot of the failure: {shot}")
    context.close()


def _fail_with_screenshot(page, message: str) -> None:
    shot = Path(os.environ.get("TMPDIR", "/tmp")) / f"jupyterlab-{time.time_ns()}.png"
    page.screenshot(path=str(shot), full_page=True)
    pytest.fail(f"{message} (screenshot: {shot})", pytrace=False)


def _wait(page, script: str, arg, seconds: float) -> bool:
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    try:
        page.wait_for_function(script, arg=arg, polling=250, timeout=seconds * 1000)
    except PlaywrightTimeout:
        return False
    return True


def run_all(
    page,
    url: str,
    notebook: str,
    *,
    kernel_ready_seconds: float = KERNEL_READY_SECONDS,
    first_cell_seconds: float = FIRST_CELL_SECONDS,
    all_cells_seconds: float = ALL_CELLS_SECONDS,
) -> None:
    """Open ``notebook`` (a path under the lab root) and run all its cells once."""
    # A workspace of its own, reset, so no notebook of an earlier test is restored beside it.
    workspace = re.sub(r"\W", "-", notebook)
    page.goto(f"{url}/lab/workspaces/{workspace}/tree/{notebook}?reset")
    if not _wait(page, _KERNEL_READY, notebook, kernel_ready_seconds):
        state = page.evaluate(_SESSION_STATE, notebook)
        _fail_with_screenshot(
            page,
            f"{notebook}: its kernel was not started, connected and idle within"
            f" {kernel_ready_seconds:g} s; the session reads {state}",
        )
    problem = page.evaluate(_RUN_ALL, notebook)
    if problem:
        _fail_with_screenshot(page, f"{notebook}: cannot run all cells: {problem}")
    if not _wait(page, _A_CELL_STARTED, None, first_cell_seconds):
        _fail_with_screenshot(
            page,
            f"{notebook}: Run All was sent to a ready kernel, but no code cell started"
            f" within {first_cell_seconds:g} s",
        )
    if not _wait(page, _ALL_CELLS_DONE, notebook, all_cells_seconds):
        pending = page.eval_on_selector_all(
            ".jp-CodeCell .jp-InputArea-prompt",
            "nodes => nodes.filter(n => !/\\[\\d+\\]/.test(n.textContent)).length",
        )
        _fail_with_screenshot(
            page,
            f"{notebook}: {pending} code cells had not finished after {all_cells_seconds:g} s",
        )


@pytest.fixture
def open_and_run_all() -> Callable[..., None]:
    """``open_and_run_all(page, lab_url, notebook)``: see :func:`run_all`."""
    return run_all


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item, call):
    # Keep the call phase's report on the item so a fixture can screenshot a failure.
    report = yield
    if report.when == "call":
        item.report_call = report
    return report
