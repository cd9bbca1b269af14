"""A real JupyterHub with three students, each running two notebooks at once.

The test starts JupyterHub (``hub/jupyterhub_config.py``: the ``jupyterhub``
package of this environment, ``configurable-http-proxy`` from
``hub/node_modules``) on 127.0.0.1 with free ports, a ``DummyAuthenticator``
(shared password) and the ``SimpleLocalProcessSpawner`` (each user's home
folder under pytest's temporary folder; the user's server is
``jupyterhub-singleuser`` of this environment, so it runs the project's
JupyterLab and ipykernel; ``--allow-root`` when run as root;
``WORKBOOK_ANIMATION_MODE=static`` in the users' environment, so no notebook
starts a meshcat server of its own). Then, as three students would:

1. each student logs in through the hub's login form (a wrong password is
   refused); the admin service token of the configuration creates one API
   token per student and starts the students' servers (REST API);
2. each student uploads ``04_numerical_example.ipynb`` and
   ``10_minimum_time_bisection.ipynb`` to their server through the proxy
   (Jupyter server contents API, with the student's own token; another
   student's token is refused there) and opens a notebook session for each;
3. all six notebooks run at the same time: every code cell is sent as an
   ``execute_request`` over the kernel's websocket
   (``/user/<name>/api/kernels/<id>/channels``, through the proxy), in order,
   waiting for its ``execute_reply``; no cell may fail or show an error, and
   every notebook must show its figures as PNG images;
4. the students' servers are stopped (``DELETE /hub/api/users/<name>/server``)
   and their kernels must be gone; the hub is stopped (SIGTERM) and no process
   it started (proxy, servers, kernels) may be left.

Measured and printed (``pytest -s``), written to ``hub_measurements.json`` in
the test's temporary folder and attached to the report: the wall time of the
concurrent runs, per kernel its resident memory (VmRSS after the run, VmHWM its
peak) and CPU seconds, the memory of each user's server, of the hub and of the
proxy. ``docs/deployment.md`` turns these into a sizing estimate.

Needs ``pip install -r hub/requirements.txt`` (into this environment) and
``npm ci --prefix hub``; ``.ci/run`` does both. Without them the test fails
and says what to install.
"""
from __future__ import annotations

import importlib.util
import json
import os
import re
import secrets
import signal
import socket
import subprocess
import sys
import threading
import time
import uuid
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HUB = ROOT / "hub"
CONFIG = HUB / "jupyterhub_config.py"
CHP = HUB / "node_modules" / ".bin" / "configurable-http-proxy"
BIN = Path(sys.executable).parent
NOTEBOOKS = ("04_numerical_example.ipynb", "10_minimum_time_bisection.ipynb")
USERS = ("student1", "student2", "student3")
#: Time limits (seconds).
HUB_START_TIMEOUT = 60
SERVER_START_TIMEOUT = 60
NOTEBOOK_TIMEOUT = 120
STOP_TIMEOUT = 30
HTTP_TIMEOUT = 20
#: Run in every kernel after its notebook: the kernel is this environment's Python, shows
#: recorded (static) clips instead of starting meshcat servers, and uses the inline backend.
PROBE = ("import os, sys\n"
         "from workbook.viz.scenes.clips import display_mode\n"
         "assert display_mode() == 'static', display_mode()\n"
         f"assert os.path.realpath(sys.prefix) == {os.path.realpath(sys.prefix)!r}, sys.prefix\n"
         "import matplotlib\n"
         "assert 'inline' in matplotlib.get_backend(), matplotlib.get_backend()\n")


# --- processes, from /proc ---------------------------------------------------------------------

def _proc_table() -> dict[int, tuple[int, str, str]]:
    """pid -> (ppid, start time, command line) of every live (non-zombie) process."""
    out = {}
    for d in Path("/proc").glob("[0-9]*"):
        try:
            stat = (d / "stat").read_text()
            fields = stat.rsplit(")", 1)[1].split()
            cmd = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace").strip()
        except (OSError, IndexError):
            continue
        if fields[0] != "Z":
            out[int(d.name)] = (int(fields[1]), fields[19], cmd)
    return out


def _descendants(pid: int) -> dict[int, tuple[str, str]]:
    """Descendants of ``pid``: pid -> (start time, command line)."""
    table = _proc_table()
    out, todo = {}, [pid]
    while todo:
        p = todo.pop()
        for c, (pp, start, cmd) in table.items():
            if pp == p and c not in out:
                out[c] = (start, cmd)
                todo.append(c)
    return out


def _alive(pid: int, start: str) -> bool:
    """Whether the process ``pid`` that started at ``start`` still runs (not a reused pid)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return False
    return fields[0] != "Z" and fields[19] == start


def _status_kib(pid: int, key: str) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith(key + ":"):
            return int(line.split()[1])
    raise KeyError(key)


def _cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _pss_kib(pid: int) -> int | None:
    """Proportional set size (shared pages split among their users), or None if unreadable."""
    try:
        for line in Path(f"/proc/{pid}/smaps_rollup").read_text().splitlines():
            if line.startswith("Pss:"):
                return int(line.split()[1])
    except OSError:
        pass
    return None


def _memory(pid: int) -> dict:
    """Memory of one process in MiB: resident now (RSS), its peak (VmHWM), its private
    anonymous part (RssAnon), its proportional share (PSS); and CPU seconds used so far."""
    pss = _pss_kib(pid)
    return {"pid": pid, "rss_mib": round(_status_kib(pid, "VmRSS") / 1024, 1),
            "peak_rss_mib": round(_status_kib(pid, "VmHWM") / 1024, 1),
            "anon_mib": round(_status_kib(pid, "RssAnon") / 1024, 1),
            "pss_mib": None if pss is None else round(pss / 1024, 1), "cpu_s": round(_cpu_seconds(pid), 2)}


def _free_ports(n: int) -> list[int]:
    socks = []
    try:
        for _ in range(n):
            s = socket.socket()
            s.bind(("127.0.0.1", 0))
            socks.append(s)
        return [s.getsockname()[1] for s in socks]
    finally:
        for s in socks:
            s.close()


def _require_installed() -> None:
    """Fail (not skip) with the install lines when the hub's parts are missing."""
    missing = [f"{mod}: `pip install -r hub/requirements.txt` into this environment"
               # websocket is websocket-client, a dependency of jupyter_server
               for mod in ("jupyterhub", "requests", "websocket") if importlib.util.find_spec(mod) is None]
    for exe in ("jupyterhub", "jupyterhub-singleuser"):
        if not (BIN / exe).exists():
            missing.append(f"{exe} in {BIN.name}/: `pip install -r hub/requirements.txt` into this environment")
    if not CHP.exists():
        missing.append("configurable-http-proxy: `npm ci --prefix hub` (Node.js >= 20 and npm)")
    if missing:
        pytest.fail("JupyterHub test needs: " + "; ".join(missing) + " (.ci/run installs them)", pytrace=False)


# --- the Jupyter kernel protocol over the server's websocket -----------------------------------

def _message(msg_type: str, content: dict, session: str) -> dict:
    return {"header": {"msg_id": uuid.uuid4().hex, "msg_type": msg_type, "username": "test",
                       "session": session, "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                       "version": "5.3"},
            "parent_header": {}, "metadata": {}, "content": content, "channel": "shell", "buffers": []}


def run_notebook(ws_url: str, token: str, nb: dict, deadline: float) -> dict:
    """Execute the code cells of ``nb`` in order on a remote kernel; errors and images counted."""
    import websocket

    session = uuid.uuid4().hex
    result = {"cells": 0, "errors": [], "images": 0, "as_text": 0}
    ws = websocket.create_connection(f"{ws_url}?session_id={session}",
                                     header=[f"Authorization: token {token}"],
                                     timeout=max(1.0, deadline - time.monotonic()))
    try:
        for index, cell in enumerate(nb["cells"]):
            if cell["cell_type"] != "code":
                continue
            source = "".join(cell["source"]) if isinstance(cell["source"], list) else cell["source"]
            msg = _message("execute_request", {"code": source, "silent": False, "store_history": True,
                                               "user_expressions": {}, "allow_stdin": False,
                                               "stop_on_error": True}, session)
            ws.send(json.dumps(msg))
            msg_id, replied, idle = msg["header"]["msg_id"], False, False
            while not (replied and idle):
                left = deadline - time.monotonic()
                if left <= 0:
                    raise TimeoutError(f"cell {index} did not finish within the notebook's time limit")
                ws.settimeout(left)
                frame = ws.recv()
                if isinstance(frame, bytes):  # binary frames carry buffers (widgets); not ours
                    continue
                reply = json.loads(frame)
                if reply.get("parent_header", {}).get("msg_id") != msg_id:
                    continue
                kind, content = reply["header"]["msg_type"], reply["content"]
                if reply["channel"] == "shell" and kind == "execute_reply":
                    replied = True
                    if content["status"] != "ok" and not any(e.startswith(f"cell {index}:") for e in result["errors"]):
                        result["errors"].append(f"cell {index}: execute_reply {content['status']}"
                                                f" {content.get('ename', '')}: {content.get('evalue', '')}")
                elif kind == "status" and content["execution_state"] == "idle":
                    idle = True
                elif kind == "error":
                    result["errors"].append(f"cell {index}: {content['ename']}: {content['evalue']}")
                elif kind in ("display_data", "execute_result"):
                    data = content.get("data", {})
                    result["images"] += "image/png" in data
                    text = data.get("text/plain", "")
                    result["as_text"] += "image/png" not in data and text.startswith(("<Figure size", "<matplotlib."))
            result["cells"] += 1
            if result["errors"]:
                break
    finally:
        ws.close()
    return result


# --- the hub ---------------------------------------------------------------------------------------

class Hub:
    """A JupyterHub process of ``hub/jupyterhub_config.py`` and the REST calls the test makes."""

    def __init__(self, state: Path):
        import requests

        self.requests = requests
        self.state = state
        self.port, self.api_port, self.proxy_port = _free_ports(3)
        self.url = f"http://127.0.0.1:{self.port}"
        self.admin = {"Authorization": f"token {secrets.token_hex(32)}"}
        self.password = secrets.token_urlsafe(12)
        self.log_path = state / "jupyterhub.log"
        self.proc: subprocess.Popen | None = None
        self.seen: dict[int, tuple[str, str]] = {}  # every process the hub started, by pid

    def start(self) -> None:
        env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
        env.update(WORKBOOK_HUB_DIR=str(self.state), WORKBOOK_HUB_PORT=str(self.port),
                   WORKBOOK_HUB_API_PORT=str(self.api_port), WORKBOOK_PROXY_API_PORT=str(self.proxy_port),
                   WORKBOOK_HUB_PASSWORD=self.password, WORKBOOK_HUB_USERS=",".join(USERS),
                   WORKBOOK_HUB_API_TOKEN=self.admin["Authorization"].split()[1])
        self.log = open(self.log_path, "w", encoding="utf-8")
        self.proc = subprocess.Popen([str(BIN / "jupyterhub"), "-f", str(CONFIG)], cwd=self.state, env=env,
                                     stdout=self.log, stderr=subprocess.STDOUT, start_new_session=True)
        deadline = time.monotonic() + HUB_START_TIMEOUT
        while time.monotonic() < deadline:
            assert self.proc.poll() is None, f"JupyterHub exited with {self.proc.returncode}:\n{self.log_tail()}"
            try:
                if self.requests.get(f"{self.url}/hub/api/", timeout=2).status_code == 200:
                    self.snapshot()
                    return
            except self.requests.RequestException:
                pass
            time.sleep(0.3)
        raise AssertionError(f"JupyterHub did not answer within {HUB_START_TIMEOUT} s:\n{self.log_tail()}")

    def log_tail(self, n: int = 60) -> str:
        if not self.log.closed:
            self.log.flush()
        return "\n".join(self.log_path.read_text(encoding="utf-8", errors="replace").splitlines()[-n:])

    def snapshot(self) -> dict[int, tuple[str, str]]:
        """Record the hub's descendants now (orphans re-parented later would escape a late look)."""
        now = _descendants(self.proc.pid)
        self.seen.update(now)
        return now

    def api(self, method: str, path: str, **kw):
        r = self.requests.request(method, f"{self.url}/hub/api{path}", headers=self.admin,
                                  timeout=HTTP_TIMEOUT, **kw)
        assert r.status_code < 400, f"{method} /hub/api{path}: {r.status_code} {r.text[:300]}"
        return r

    def login(self, name: str, password: str) -> int:
        """Log in through the login form (with its XSRF field); the response status."""
        s = self.requests.Session()
        page = s.get(f"{self.url}/hub/login", timeout=HTTP_TIMEOUT)
        xsrf = re.search(r'name="_xsrf" value="([^"]+)"', page.text)
        assert xsrf, f"no _xsrf field on the login page: {page.text[:300]}"
        r = s.post(f"{self.url}/hub/login", data={"username": name, "password": password, "_xsrf": xsrf.group(1)},
                   allow_redirects=False, timeout=HTTP_TIMEOUT)
        if r.status_code == 302:
            assert any(c.name.startswith("jupyterhub-session") or c.name == "jupyterhub-hub-login" for c in s.cookies), \
                f"login of {name} set no hub cookie: {list(s.cookies.keys())}"
        return r.status_code

    def wait_servers(self, ready: bool, timeout: float) -> None:
        deadline = time.monotonic() + timeout
        while True:
            states = {u: self.api("GET", f"/users/{u}").json().get("servers", {}).get("", {}) for u in USERS}
            if all(bool(st.get("ready")) == ready and (ready or not st) for st in states.values()):
                return
            assert time.monotonic() < deadline, \
                f"users' servers not {'ready' if ready else 'stopped'} within {timeout} s: {states}\n{self.log_tail()}"
            time.sleep(0.5)

    def stop(self) -> None:
        """SIGTERM (the hub stops the proxy and the users' servers), then SIGKILL what is left."""
        if self.proc is None:
            return
        if self.proc.poll() is None:
            self.snapshot()
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(STOP_TIMEOUT)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(10)
        self.log.close()

    def leftovers(self, wait: float = 10) -> dict[int, str]:
        """Processes the hub started that still run, after up to ``wait`` seconds."""
        deadline = time.monotonic() + wait
        while True:
            left = {p: cmd for p, (start, cmd) in self.seen.items() if _alive(p, start)}
            if not left or time.monotonic() > deadline:
                return left
            time.sleep(0.25)

    def kill_leftovers(self) -> None:
        for pid, (start, _) in self.seen.items():
            if _alive(pid, start):
                try:
                    os.kill(pid, signal.SIGKILL)
                except OSError:
                    pass


def _kernel_pid(procs: dict[int, tuple[str, str]], kernel_id: str) -> int:
    pids = [p for p, (_, cmd) in procs.items() if f"kernel-{kernel_id}.json" in cmd]
    assert len(pids) == 1, f"kernel {kernel_id}: {len(pids)} processes found"
    return pids[0]


@pytest.mark.skipif(not Path("/proc/self").exists(), reason="process checks read /proc (Linux)")
def test_three_students_two_notebooks_each(tmp_path, record_property):
    _require_installed()
    import requests

    t_test = time.monotonic()
    state = tmp_path / "hub"
    state.mkdir()
    hub = Hub(state)
    nbs = {name: json.loads((ROOT / "notebooks" / name).read_text(encoding="utf-8")) for name in NOTEBOOKS}
    report: dict = {"users": {}, "timeouts_s": {"hub_start": HUB_START_TIMEOUT, "notebook": NOTEBOOK_TIMEOUT}}
    try:
        t0 = time.monotonic()
        hub.start()
        report["hub_start_s"] = round(time.monotonic() - t0, 2)

        # 1. log in (the form), tokens per student, servers started by the admin service
        assert hub.login(USERS[0], "not-the-password") != 302, "a wrong password was accepted"
        for u in USERS:
            assert hub.login(u, hub.password) == 302, f"login of {u} failed"
        tokens = {u: hub.api("POST", f"/users/{u}/tokens", json={"note": "test_hub", "expires_in": 900}).json()["token"]
                  for u in USERS}
        t0 = time.monotonic()
        for u in USERS:
            hub.api("POST", f"/users/{u}/server")
        hub.wait_servers(ready=True, timeout=SERVER_START_TIMEOUT)
        report["servers_start_s"] = round(time.monotonic() - t0, 2)
        hub.snapshot()

        # 2. upload the notebooks, open a session (kernel) for each
        def user_api(u, method, path, token=None, **kw):
            return requests.request(method, f"{hub.url}/user/{u}/api{path}", timeout=HTTP_TIMEOUT,
                                    headers={"Authorization": f"token {token or tokens[u]}"}, **kw)

        other = user_api(USERS[0], "GET", "/contents", token=tokens[USERS[1]])
        assert other.status_code == 403, f"{USERS[1]}'s token reached {USERS[0]}'s server: {other.status_code}"
        runs = []
        for u in USERS:
            for name in NOTEBOOKS:
                r = user_api(u, "PUT", f"/contents/{name}", json={"type": "notebook", "format": "json",
                                                                   "content": nbs[name]})
                assert r.status_code in (200, 201), f"upload of {name} for {u}: {r.status_code} {r.text[:300]}"
                r = user_api(u, "POST", "/sessions", json={"path": name, "name": name, "type": "notebook",
                                                           "kernel": {"name": "python3"}})
                assert r.status_code == 201, f"session for {u}/{name}: {r.status_code} {r.text[:300]}"
                runs.append({"user": u, "notebook": name, "kernel": r.json()["kernel"]["id"]})
        for u in USERS:
            assert (state / "users" / u / NOTEBOOKS[0]).exists(), f"{u}'s notebook is not in {u}'s home folder"

        # 3. all six runs at once, each notebook read back from the user's server
        def work(run):
            t = time.monotonic()
            try:
                nb = user_api(run["user"], "GET", f"/contents/{run['notebook']}").json()["content"]
                nb["cells"].append({"cell_type": "code", "source": PROBE})
                ws = (f"ws://127.0.0.1:{hub.port}/user/{run['user']}/api/kernels/{run['kernel']}/channels")
                run.update(run_notebook(ws, tokens[run["user"]], nb, t + NOTEBOOK_TIMEOUT))
            except Exception as exc:  # noqa: BLE001  (reported as the run's error)
                run.setdefault("errors", []).append(f"{type(exc).__name__}: {exc}")
            run["wall_s"] = round(time.monotonic() - t, 2)

        threads = [threading.Thread(target=work, args=(run,), daemon=True) for run in runs]
        report["load_average_before_runs"] = os.getloadavg()[0]
        t0 = time.monotonic()
        for th in threads:
            th.start()
        for th in threads:
            th.join(NOTEBOOK_TIMEOUT + 30)
        report["concurrent_wall_s"] = round(time.monotonic() - t0, 2)
        report["load_average_after_runs"] = os.getloadavg()[0]
        assert not any(th.is_alive() for th in threads), "a notebook run did not end"

        # measurements: kernels, users' servers, hub, proxy
        procs = hub.snapshot()
        for run in runs:
            if not any(f"kernel-{run['kernel']}.json" in cmd for _, cmd in procs.values()):
                pytest.fail(f"the kernel of {run['user']}/{run['notebook']} is gone after its run "
                            f"({run.get('wall_s')} s; load average {os.getloadavg()[0]:.1f}); "
                            f"its errors: {run.get('errors') or 'none'}")
            pid = _kernel_pid(procs, run["kernel"])
            run["kernel_pid"] = pid
            mem = _memory(pid)
            run.update(rss_mib=mem["rss_mib"], peak_rss_mib=mem["peak_rss_mib"], anon_mib=mem["anon_mib"],
                       pss_mib=mem["pss_mib"], kernel_cpu_s=mem["cpu_s"])
        for u in USERS:
            home = (state / "users" / u).resolve()
            servers = [p for p, (_, cmd) in procs.items()
                       if "jupyterhub-singleuser" in cmd and Path(os.readlink(f"/proc/{p}/cwd")) == home]
            assert len(servers) == 1, f"{u}: {len(servers)} single-user servers found"
            report["users"][u] = {"server": _memory(servers[0]),
                                  "kernels": [r["kernel_pid"] for r in runs if r["user"] == u]}
        report["hub"] = _memory(hub.proc.pid)
        report["meshcat_servers"] = [p for p, (_, cmd) in procs.items() if "meshcat" in cmd]
        proxies = [p for p, (_, cmd) in procs.items() if "configurable-http-proxy" in cmd]
        report["proxy"] = _memory(proxies[0]) if proxies else None
        report["runs"] = runs
        kernel_rss = [r["rss_mib"] for r in runs]
        report["kernel_rss_mib_mean"] = round(sum(kernel_rss) / len(kernel_rss), 1)
        report["kernel_cpu_s_total"] = round(sum(r["kernel_cpu_s"] for r in runs), 1)

        # 4. stop the servers: kernels must go with them
        t0 = time.monotonic()
        stoppers = [threading.Thread(target=hub.api, args=("DELETE", f"/users/{u}/server"), daemon=True)
                    for u in USERS]
        for th in stoppers:
            th.start()
        for th in stoppers:
            th.join(STOP_TIMEOUT)
        hub.wait_servers(ready=False, timeout=STOP_TIMEOUT)
        deadline = time.monotonic() + 10
        while any(_alive(r["kernel_pid"], procs[r["kernel_pid"]][0]) for r in runs) and time.monotonic() < deadline:
            time.sleep(0.25)
        report["kernels_left_after_server_stop"] = [r["kernel_pid"] for r in runs
                                                    if _alive(r["kernel_pid"], procs[r["kernel_pid"]][0])]
        report["servers_stop_s"] = round(time.monotonic() - t0, 2)
        # jupyter_server does not shut its kernels down on the spawner's SIGINT; they end when
        # their parent is gone (ipykernel's parent poller). Counted from the log, for the report.
        report["kernels_ended_by_parent_poller"] = hub.log_tail(10**6).count("Parent appears to have exited")
    finally:
        t0 = time.monotonic()
        hub.stop()
        report["hub_stop_s"] = round(time.monotonic() - t0, 2)
        left = hub.leftovers()
        hub.kill_leftovers()
        report["test_s"] = round(time.monotonic() - t_test, 1)
        (tmp_path / "hub_measurements.json").write_text(json.dumps(report, indent=1), encoding="utf-8")

    summary = _summary(report)
    print("\n" + summary)
    record_property("hub_measurements", json.dumps({k: v for k, v in report.items() if k != "runs"}))
    failed = {f"{r['user']}/{r['notebook']}": r.get("errors") for r in runs if r.get("errors")}
    assert not failed, f"notebook runs failed: {failed}\n{summary}\n{hub.log_tail()}"
    for r in runs:
        code_cells = sum(c["cell_type"] == "code" for c in nbs[r["notebook"]]["cells"])
        assert r["cells"] == code_cells + 1, \
            f"{r['user']}/{r['notebook']}: {r['cells']} of {code_cells} cells (and the probe) ran"
        assert r["images"] >= 1 and not r["as_text"], f"{r['user']}/{r['notebook']}: figures not shown as PNG: {r}"
    assert not report["meshcat_servers"], f"animation servers started in static mode: {report['meshcat_servers']}"
    assert not report["kernels_left_after_server_stop"], \
        f"kernels still running after their servers were stopped: {report['kernels_left_after_server_stop']}"
    assert not left, f"processes left after the hub was stopped: {left}\n{summary}"
    assert hub.proc.returncode is not None


def _summary(report: dict) -> str:
    lines = [f"JupyterHub: start {report.get('hub_start_s')} s, 3 servers ready in {report.get('servers_start_s')} s,"
             f" 6 notebooks concurrently in {report.get('concurrent_wall_s')} s (wall), test {report.get('test_s')} s"]
    for r in report.get("runs", []):
        lines.append(f"  {r['user']} {r['notebook']:<34} wall {r.get('wall_s')} s, kernel RSS {r.get('rss_mib')} MiB"
                     f" (peak {r.get('peak_rss_mib')}, anon {r.get('anon_mib')}, PSS {r.get('pss_mib')}),"
                     f" CPU {r.get('kernel_cpu_s')} s, images {r.get('images')},"
                     f" errors {len(r.get('errors', []))}")
    for u, d in report.get("users", {}).items():
        lines.append(f"  {u} server RSS {d['server']['rss_mib']} MiB (peak {d['server']['peak_rss_mib']},"
                     f" anon {d['server']['anon_mib']}, PSS {d['server']['pss_mib']}),"
                     f" CPU {d['server']['cpu_s']} s")
    if "hub" in report:
        lines.append(f"  hub RSS {report['hub']['rss_mib']} MiB, proxy RSS "
                     f"{report['proxy']['rss_mib'] if report.get('proxy') else '?'} MiB; load average"
                     f" {report.get('load_average_before_runs')} before the runs,"
                     f" {report.get('load_average_after_runs')} after; servers stopped in"
                     f" {report.get('servers_stop_s')} s, hub in {report.get('hub_stop_s')} s")
    return "\n".join(lines)
