"""deploy/: a real JupyterHub, two learners, the course pulled into each by an nbgitpuller link.

The hub runs deploy/jupyterhub_config.py, loaded by a small test config that
swaps in what a test machine has: JupyterHub's dummy authenticator, and its
simple local process spawner (every server as this user, each in a home of
its own under tmp; the real config starts each as its own system user). The
proxy is configurable-http-proxy from npm, installed into deploy/node_modules.
"""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
import uuid
from pathlib import Path
from urllib.parse import urlsplit

import nbformat
import pytest
import requests
import websocket

ROOT = Path(__file__).resolve().parents[2]
DEPLOY = ROOT / "deploy"
sys.path.insert(0, str(DEPLOY))
from links import pull_path  # noqa: E402

pytestmark = pytest.mark.slow

NOTEBOOK = "notebooks/01_transformations_2d.ipynb"
FOLDER = "graphics-course"
GIT = ["git", "-c", "user.name=Instructor", "-c", "user.email=instructor@example.org"]

TEST_CONFIG = """
c = get_config()
load_subconfig({deploy!r})
c.JupyterHub.authenticator_class = "dummy"
c.JupyterHub.spawner_class = "simple"
c.SimpleLocalProcessSpawner.home_dir_template = {homes!r} + "/{{username}}"
c.Spawner.args = ["--allow-root"] if {root!r} else []
c.JupyterHub.hub_bind_url = "http://127.0.0.1:{hub_port}"
c.ConfigurableHTTPProxy.api_url = "http://127.0.0.1:{api_port}"
"""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _proxy() -> Path:
    """configurable-http-proxy, installed by npm from deploy/package-lock.json."""
    binary = DEPLOY / "node_modules" / ".bin" / "configurable-http-proxy"
    if not binary.exists():
        subprocess.run(
            ["npm", "ci", "--no-audit", "--no-fund", "--prefix", str(DEPLOY)],
            check=True,
            capture_output=True,
            timeout=600,
        )
    return binary


@pytest.fixture(scope="module")
def course(tmp_path_factory):
    """The course as the instructor publishes it: a bare repository, and a clone to push from."""
    root = tmp_path_factory.mktemp("course")
    bare, work = root / "course.git", root / "work"
    subprocess.run(["git", "clone", "--quiet", "--bare", str(ROOT), str(bare)], check=True)
    branch = subprocess.run(
        ["git", "-C", str(bare), "symbolic-ref", "--short", "HEAD"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.strip()
    subprocess.run(["git", "clone", "--quiet", str(bare), str(work)], check=True)
    return bare, work, branch


@pytest.fixture(scope="module")
def hub(tmp_path_factory, course):
    bare, _, branch = course
    proxy = _proxy()
    root = tmp_path_factory.mktemp("hub")
    port, hub_port, api_port = _free_port(), _free_port(), _free_port()
    config = root / "test_config.py"
    config.write_text(
        TEST_CONFIG.format(
            deploy=str(DEPLOY / "jupyterhub_config.py"),
            homes=str(root / "home"),
            root=os.geteuid() == 0,
            hub_port=hub_port,
            api_port=api_port,
        )
    )
    env = dict(
        os.environ,
        HUB_URL=f"http://127.0.0.1:{port}",
        HUB_DATA=str(root / "data"),
        COURSE_REPO=str(bare),
        COURSE_BRANCH=branch,
        CONFIGPROXY_AUTH_TOKEN=uuid.uuid4().hex,
    )
    log = (root / "hub.log").open("w")
    process = subprocess.Popen(
        [str(Path(sys.executable).with_name("jupyterhub")), "-f", str(config)],
        cwd=root,
        env=env,
        stdout=log,
        stderr=subprocess.STDOUT,
    )
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 90
        while True:
            assert process.poll() is None, (root / "hub.log").read_text()[-3000:]
            try:
                if requests.get(f"{base}/hub/api", timeout=5).status_code == 200:
                    break
            except requests.ConnectionError:
                pass
            assert time.monotonic() < deadline, (root / "hub.log").read_text()[-3000:]
            time.sleep(0.5)
        # The proxy running is the one npm installed into deploy/.
        pid = (root / "data" / "jupyterhub-proxy.pid").read_text().strip()
        command = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
        assert str(proxy).encode() in command, command
        yield base, root
    finally:
        process.terminate()
        try:
            process.wait(timeout=30)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
        log.close()


class Learner:
    """One learner's browser (cookies) and a token of theirs for the REST APIs."""

    def __init__(self, base: str, name: str) -> None:
        self.base, self.name = base, name
        self.browser = requests.Session()
        self.browser.get(f"{base}/hub/login").raise_for_status()
        xsrf = self.browser.cookies.get("_xsrf")
        answer = self.browser.post(
            f"{base}/hub/login",
            data={"username": name, "password": "any", "_xsrf": xsrf},
            allow_redirects=False,
        )
        assert answer.status_code == 302, answer.text[:500]
        # Logging in starts a new session with an XSRF token of its own.
        self.browser.get(f"{base}/hub/home").raise_for_status()
        xsrf = self.browser.cookies.get("_xsrf", path="/hub/")
        made = self.browser.post(
            f"{base}/hub/api/users/{name}/tokens",
            json={"note": "test"},
            headers={"X-XSRFToken": xsrf},
        )
        assert made.status_code == 201, made.text[:500]
        self.headers = {"Authorization": f"token {made.json()['token']}"}
        self.server = f"{base}/user/{name}"

    def start(self) -> None:
        """Start the learner's server (as logging in does) and wait until it is ready."""
        api = f"{self.base}/hub/api/users/{self.name}"
        answer = requests.post(f"{api}/server", headers=self.headers)
        assert answer.status_code in (201, 202, 400), answer.text[:500]
        deadline = time.monotonic() + 120
        while True:
            user = requests.get(api, headers=self.headers)
            server = user.json()["servers"].get("")
            if server and server["ready"]:
                return
            assert time.monotonic() < deadline, user.text[:500]
            time.sleep(0.5)

    def click(self, path: str) -> str:
        """Follow a course page's link as a browser does; the page it lands on."""
        page = self.browser.get(f"{self.base}/hub/user-redirect/{path}", timeout=60)
        page.raise_for_status()
        assert urlsplit(page.url).path == f"/user/{self.name}/git-pull", page.url
        # The page's script asks the server to pull, then reads its progress as events.
        stream = self.browser.get(
            f"{self.server}/git-pull/api?{urlsplit(page.url).query}", stream=True, timeout=120
        )
        events = [
            json.loads(line[len("data: ") :])
            for line in stream.iter_lines(decode_unicode=True)
            if line.startswith("data: ")
        ]
        assert events and events[-1]["phase"] == "finished", events[-3:]
        return page.text

    def notebook(self, path: str) -> dict:
        answer = requests.get(f"{self.server}/api/contents/{path}", headers=self.headers)
        assert answer.status_code == 200, answer.text[:300]
        return answer.json()["content"]

    def save(self, path: str, content: dict) -> None:
        answer = requests.put(
            f"{self.server}/api/contents/{path}",
            headers=self.headers,
            json={"type": "notebook", "format": "json", "content": content},
        )
        assert answer.status_code in (200, 201), answer.text[:300]

    def run(self, path: str) -> list[str]:
        """Run every code cell of ``path`` in a kernel of the learner's server; its stdout."""
        session = requests.post(
            f"{self.server}/api/sessions",
            headers=self.headers,
            json={"path": path, "type": "notebook", "name": "", "kernel": {"name": "python3"}},
        )
        assert session.status_code == 201, session.text[:300]
        kernel = session.json()["kernel"]["id"]
        url = f"ws{self.server[len('http') :]}/api/kernels/{kernel}/channels"
        channel = websocket.create_connection(url, header=self.headers, timeout=300)
        printed: list[str] = []
        try:
            cells = [c for c in self.notebook(path)["cells"] if c["cell_type"] == "code"]
            for cell in [*cells, {"source": "import os; print(os.getcwd())"}]:
                printed += _execute(channel, "".join(cell["source"]))
        finally:
            channel.close()
            ended = f"{self.server}/api/sessions/{session.json()['id']}"
            requests.delete(ended, headers=self.headers)
        return printed


def _execute(channel: websocket.WebSocket, code: str) -> list[str]:
    """Send one execute_request; wait for its reply and idle; raise on an error."""
    msg_id = uuid.uuid4().hex
    channel.send(
        json.dumps(
            {
                "header": {
                    "msg_id": msg_id,
                    "msg_type": "execute_request",
                    "username": "test",
                    "session": "test",
                    "version": "5.3",
                },
                "parent_header": {},
                "metadata": {},
                "content": {
                    "code": code,
                    "silent": False,
                    "store_history": True,
                    "user_expressions": {},
                    "allow_stdin": False,
                    "stop_on_error": True,
                },
                "channel": "shell",
                "buffers": [],
            }
        )
    )
    printed, replied, idle = [], None, False
    while replied is None or not idle:
        message = json.loads(channel.recv())
        if message["parent_header"].get("msg_id") != msg_id:
            continue
        kind, content = message["msg_type"], message["content"]
        if kind == "execute_reply":
            replied = content
        elif kind == "status" and content["execution_state"] == "idle":
            idle = True
        elif kind == "stream" and content["name"] == "stdout":
            printed.append(content["text"])
        elif kind == "error":
            raise AssertionError(f"{content['ename']}: {content['evalue']}\nin cell:\n{code}")
    assert replied["status"] == "ok", replied
    return printed


def test_two_learners_pull_the_course_run_it_and_keep_their_own_work(hub, course):
    base, root = hub
    bare, work, branch = course
    link = pull_path(str(bare), branch, FOLDER, NOTEBOOK)
    ann, ben = Learner(base, "ann"), Learner(base, "ben")
    for learner in (ann, ben):
        learner.start()
        assert "nbgitpuller" in learner.click(link).lower()
        assert (root / "home" / learner.name / FOLDER / NOTEBOOK).is_file()

    # Each runs notebook 01 in their own server, in their own home.
    path = f"{FOLDER}/{NOTEBOOK}"
    for learner in (ann, ben):
        printed = learner.run(path)
        assert printed[-1].strip() == str(root / "home" / learner.name / FOLDER / "notebooks")

    # Ann writes in her copy; Ben's does not change.
    mine = ann.notebook(path)
    mine["cells"].append(nbformat.v4.new_markdown_cell("Ann's own note on rotations."))
    ann.save(path, mine)
    assert "Ann's own note" in (root / "home" / "ann" / FOLDER / NOTEBOOK).read_text()
    assert "Ann's own note" not in json.dumps(ben.notebook(path))

    # The instructor publishes an update, to that notebook too; a click brings it to both.
    node = nbformat.read(work / NOTEBOOK, as_version=4)
    node.cells.insert(0, nbformat.v4.new_markdown_cell("Update from the instructor: week 2."))
    nbformat.write(node, work / NOTEBOOK)
    (work / "week-2.md").write_text("# Week 2\n")
    subprocess.run([*GIT, "-C", str(work), "add", NOTEBOOK, "week-2.md"], check=True)
    subprocess.run([*GIT, "-C", str(work), "commit", "--quiet", "-m", "Week 2"], check=True)
    subprocess.run(["git", "-C", str(work), "push", "--quiet", "origin", branch], check=True)
    for learner in (ann, ben):
        learner.click(link)
        assert (root / "home" / learner.name / FOLDER / "week-2.md").is_file()
    assert "Ann's own note" in json.dumps(ann.notebook(path))
    theirs = json.dumps(ben.notebook(path))
    assert "Update from the instructor" in theirs and "Ann's own note" not in theirs
    # Ann's notebook, her note kept, still runs.
    assert ann.run(path)


def test_a_course_link_opens_the_notebook_after_the_pull():
    path = pull_path("https://example.org/course.git", "main", FOLDER, NOTEBOOK)
    assert path.startswith("git-pull?repo=https%3A%2F%2Fexample.org%2Fcourse.git&branch=main&")
    assert path.endswith(f"&urlpath=lab%2Ftree%2F{FOLDER}%2F{NOTEBOOK.replace('/', '%2F')}")
    with pytest.raises(ValueError, match="folder must be a plain folder name; got '../x'"):
        pull_path("https://example.org/course.git", folder="../x")
    with pytest.raises(ValueError, match="repo must not be empty; got ''"):
        pull_path("")
