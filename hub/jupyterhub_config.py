"""JupyterHub configuration for a local, throw-away hub (tests/deploy/test_hub.py, or a try-out).

Everything runs on 127.0.0.1 under the current OS user:

* ``DummyAuthenticator`` with one shared password (any user name in
  ``WORKBOOK_HUB_USERS`` logs in with it) - for testing only;
* ``SimpleLocalProcessSpawner``: each user's server is a plain process of this
  machine (no isolation between users!) with its home folder under
  ``WORKBOOK_HUB_DIR/users/<name>``, started with ``jupyterhub-singleuser`` of
  *this* Python environment, so it runs the project's JupyterLab and ipykernel;
* the proxy is ``configurable-http-proxy`` from ``hub/node_modules`` (``npm ci --prefix hub``).

The settings come from environment variables, so nothing machine-specific is
stored here (the test sets them; defaults are for a manual try-out)::

    WORKBOOK_HUB_DIR        state folder: database, cookie secret, users' homes (required)
    WORKBOOK_HUB_PORT       public port of the proxy (default 8000)
    WORKBOOK_HUB_API_PORT   port of the hub's own API behind the proxy (default 8081)
    WORKBOOK_PROXY_API_PORT port of the proxy's REST API (default 8001)
    WORKBOOK_HUB_PASSWORD   the dummy password (required)
    WORKBOOK_HUB_USERS      comma-separated allowed users (default student1,student2,student3)
    WORKBOOK_HUB_API_TOKEN  token of the admin service "workbook-admin" (optional)

Users' servers get ``WORKBOOK_ANIMATION_MODE=static``: notebooks show the
recorded 3-D clips instead of starting a meshcat server per kernel (those
would have to be reachable through the hub's proxy, which they are not).
"""
import os
import sys
from pathlib import Path

c = get_config()  # noqa: F821  (provided by JupyterHub when it loads this file)

HERE = Path(__file__).resolve().parent
STATE = Path(os.environ["WORKBOOK_HUB_DIR"]).resolve()
BIN = Path(sys.executable).parent  # the environment JupyterHub runs in (the project's .venv)
USERS = [u.strip() for u in os.environ.get("WORKBOOK_HUB_USERS", "student1,student2,student3").split(",") if u.strip()]

# --- network: everything on loopback ---------------------------------------------------------
c.JupyterHub.ip = "127.0.0.1"
c.JupyterHub.port = int(os.environ.get("WORKBOOK_HUB_PORT", "8000"))
c.JupyterHub.hub_ip = "127.0.0.1"
c.JupyterHub.hub_port = int(os.environ.get("WORKBOOK_HUB_API_PORT", "8081"))
c.ConfigurableHTTPProxy.api_url = f"http://127.0.0.1:{int(os.environ.get('WORKBOOK_PROXY_API_PORT', '8001'))}"
c.ConfigurableHTTPProxy.command = [str(HERE / "node_modules" / ".bin" / "configurable-http-proxy")]
c.ConfigurableHTTPProxy.pid_file = str(STATE / "proxy.pid")
c.ConfigurableHTTPProxy.should_start = True

# --- state ---------------------------------------------------------------------------------------
c.JupyterHub.db_url = f"sqlite:///{STATE / 'jupyterhub.sqlite'}"
c.JupyterHub.cookie_secret_file = str(STATE / "jupyterhub_cookie_secret")
c.JupyterHub.pid_file = str(STATE / "jupyterhub.pid")
c.JupyterHub.cleanup_servers = True  # stopping the hub stops the users' servers
c.JupyterHub.cleanup_proxy = True

# --- who may log in --------------------------------------------------------------------------------
c.JupyterHub.authenticator_class = "dummy"
c.DummyAuthenticator.password = os.environ["WORKBOOK_HUB_PASSWORD"]
c.Authenticator.allowed_users = set(USERS)

token = os.environ.get("WORKBOOK_HUB_API_TOKEN")
if token:
    # An admin *service* whose token the test uses to create users' tokens and start/stop servers.
    c.JupyterHub.services = [{"name": "workbook-admin", "api_token": token}]
    c.JupyterHub.load_roles = [{"name": "admin", "services": ["workbook-admin"]}]

# --- users' servers --------------------------------------------------------------------------------
c.JupyterHub.spawner_class = "simple"  # jupyterhub.spawner.SimpleLocalProcessSpawner
c.SimpleLocalProcessSpawner.home_dir_template = str(STATE / "users" / "{username}")
c.Spawner.cmd = [str(BIN / "jupyterhub-singleuser")]
c.Spawner.notebook_dir = "~"  # the user's home folder above
c.Spawner.default_url = "/lab"
c.Spawner.args = ["--ServerApp.open_browser=False"]
if hasattr(os, "geteuid") and os.geteuid() == 0:
    # As root (containers, CI), jupyter_server refuses to start without it; every user's server
    # then runs as root, one more reason why this spawner is for testing only.
    c.Spawner.args.append("--allow-root")
c.Spawner.environment = {
    "PATH": f"{BIN}{os.pathsep}{os.environ.get('PATH', os.defpath)}",
    "WORKBOOK_ANIMATION_MODE": "static",
    "PYDEVD_DISABLE_FILE_VALIDATION": "1",
}
c.Spawner.start_timeout = 60
c.Spawner.http_timeout = 60
# Stopping a server: SIGINT, then SIGTERM, then SIGKILL, each after a few seconds.
c.LocalProcessSpawner.interrupt_timeout = 5
c.LocalProcessSpawner.term_timeout = 5
c.LocalProcessSpawner.kill_timeout = 5
