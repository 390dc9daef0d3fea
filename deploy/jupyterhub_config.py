"""JupyterHub for a class of the graphics course: each learner gets a server of their own.

Start it on the course machine, as root (the hub starts each learner's server as
that learner's own system user, in their own home), from the course's checkout,
after ``pip install -e '.[hub]'`` and ``npm ci --prefix deploy``::

    jupyterhub -f deploy/jupyterhub_config.py

A learner who logs in lands on an nbgitpuller link (see ``deploy/links.py``):
the course is cloned into ``~/graphics-course`` on the first visit and brought
up to date on later ones, their own edits kept. Settings come from the
environment, so this file stays the same for every term:

``COURSE_REPO``     the course's git URL (default: this checkout)
``COURSE_BRANCH``   the branch learners follow (default: ``main``)
``HUB_URL``         where the hub listens (default ``http://:8000``; put TLS in front)
``HUB_DATA``        the hub's database and cookie secret (default ``/srv/jupyterhub``)
``HUB_ROSTER``      a CSV with a ``learner`` column (the grader's roster): who may log in
``HUB_ADMINS``      instructors' user names, comma-separated
``HUB_CREATE_USERS`` ``1`` to create a system user for each learner at first login

The login is the machine's own (PAM) unless another authenticator is set in a
second config file that loads this one (``load_subconfig``), as the tests do
with JupyterHub's dummy authenticator. Each learner's limits (``mem_limit``,
``cpu_limit``) are honoured by container spawners (DockerSpawner, KubeSpawner);
the local process spawner only passes them on as environment variables.
"""

import os
import shutil
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from links import pull_path  # noqa: E402

c = get_config()  # noqa: F821  (given by JupyterHub when it loads this file)

data = Path(os.environ.get("HUB_DATA", "/srv/jupyterhub"))
data.mkdir(parents=True, exist_ok=True, mode=0o700)
c.JupyterHub.bind_url = os.environ.get("HUB_URL", "http://:8000")
c.JupyterHub.db_url = f"sqlite:///{data / 'jupyterhub.sqlite'}"
c.JupyterHub.cookie_secret_file = str(data / "jupyterhub_cookie_secret")
c.ConfigurableHTTPProxy.pid_file = str(data / "jupyterhub-proxy.pid")

# The proxy from deploy/node_modules (`npm ci --prefix deploy`), else one on PATH.
proxy = HERE / "node_modules" / ".bin" / "configurable-http-proxy"
c.ConfigurableHTTPProxy.command = [
    str(proxy) if proxy.exists() else shutil.which("configurable-http-proxy") or str(proxy)
]

# Learners' servers run this environment's Python, where the course is installed.
c.Spawner.cmd = [str(Path(sys.executable).with_name("jupyterhub-singleuser"))]
c.Spawner.default_url = "/" + pull_path(
    os.environ.get("COURSE_REPO", str(HERE.parent)),
    os.environ.get("COURSE_BRANCH", "main"),
)
c.Spawner.mem_limit = "2G"
c.Spawner.cpu_limit = 1.0
# A cold machine takes a while to import numpy and matplotlib in a new server.
c.Spawner.http_timeout = 60
c.Spawner.start_timeout = 120

c.JupyterHub.spawner_class = "localprocess"
c.LocalAuthenticator.create_system_users = os.environ.get("HUB_CREATE_USERS") == "1"
if os.environ.get("HUB_ROSTER"):
    import csv

    with open(os.environ["HUB_ROSTER"], newline="", encoding="utf-8") as stream:
        c.Authenticator.allowed_users = {
            row["learner"].strip() for row in csv.DictReader(stream) if row.get("learner")
        }
admins = {name.strip() for name in os.environ.get("HUB_ADMINS", "").split(",") if name.strip()}
if admins:
    c.Authenticator.admin_users = admins
