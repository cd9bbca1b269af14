#!/usr/bin/env python3
"""Set up the workbook's virtual environments and run it or its tests.

Usage (from the repository root, with only Python 3.11 and pip installed)::

    python3 dev.py run      # create .venv, install, open JupyterLab on notebooks/00_start_here.ipynb
    python3 dev.py test     # create .venv-test, install, run the unit tests and every notebook
    python3 dev.py test --fast   # only the quick unit tests (no notebooks, exercises, browser, deployment, slow, kernels)
    python3 dev.py figures  # create .venv, install, export every figure to figures/
    python3 dev.py instructor   # create .venv-test, open JupyterLab with nbgrader (the course kit)
    python3 dev.py setup    # only create/update .venv (add --test for .venv-test)

Two environments, so that a student never sees the instructor's tools:

* ``.venv``, the student's: ``environment.txt`` (the science, JupyterLab, the
  widgets); what Binder and the hub's student image install too;
* ``.venv-test``, the tests' and the instructor's: ``environment-test.txt``
  (the student's pins plus pytest, nbval, the browser driver, nbgrader and
  JupyterHub with its proxy from npm).

Each is created on first use and re-synchronised whenever its pins or
``pyproject.toml`` change. Installation prints one line per step; the full log
goes to ``<env>/install.log`` and is shown (its end) if a step fails. ``uv``
is used for the installs when it is on the PATH (same pins, faster), otherwise
pip. Extra arguments after ``test`` are passed to pytest, after ``run`` and
``instructor`` to JupyterLab.
"""
from __future__ import annotations

import hashlib
import os
import secrets
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent
#: JupyterLab settings of this project (the news pop-up off), copied into each environment.
LAB_OVERRIDES = ROOT / "jupyter" / "overrides.json"
#: The JupyterHub test's proxy (configurable-http-proxy) from npm, pinned by its lock file.
HUB = ROOT / "hub"
#: MathJax for the offline book (``python -m workbook book``), pinned by its lock file.
BOOK_ASSETS = ROOT / "workbook" / "teaching" / "assets"


class Env:
    """One of the two virtual environments: where it lives, what it installs, what triggers a re-install."""

    def __init__(self, name: str, pins: str, stamped: tuple, hub_proxy: bool):
        self.dir = ROOT / name
        self.bin = self.dir / ("Scripts" if os.name == "nt" else "bin")
        self.py = self.bin / ("python.exe" if os.name == "nt" else "python")
        self.pins, self.stamped, self.hub_proxy = pins, stamped, hub_proxy
        self.stamp, self.log = self.dir / ".workbook-installed", self.dir / "install.log"


#: The student's environment (``run``, ``figures``).
STUDENT = Env(".venv", "environment.txt", (ROOT / "environment.txt", ROOT / "pyproject.toml", LAB_OVERRIDES,
                                           BOOK_ASSETS / "package-lock.json"), hub_proxy=False)
#: The tests' and the instructor's environment (``test``, ``instructor``).
TEST = Env(".venv-test", "environment-test.txt",
           (ROOT / "environment.txt", ROOT / "environment-test.txt", HUB / "requirements.txt",
            ROOT / "course" / "requirements.txt", ROOT / "pyproject.toml", LAB_OVERRIDES,
            HUB / "package-lock.json", BOOK_ASSETS / "package-lock.json"), hub_proxy=True)


def _run(cmd: list, **kw) -> int:
    print("+", " ".join(str(c) for c in cmd), flush=True)
    return subprocess.call([str(c) for c in cmd], cwd=ROOT, **kw)


def _step(env: Env, title: str, cmd: list) -> None:
    """Run one install step quietly: one line on screen, everything in the environment's log."""
    t0 = time.monotonic()
    print(f"  {title} ...", end="", flush=True)
    with open(env.log, "a", encoding="utf-8") as log:
        log.write(f"\n$ {' '.join(map(str, cmd))}\n")
        log.flush()
        rc = subprocess.call([str(c) for c in cmd], cwd=ROOT, stdout=log, stderr=subprocess.STDOUT)
    if rc != 0:
        print(" failed")
        lines = env.log.read_text(encoding="utf-8", errors="replace").splitlines()
        print("\n".join(lines[-40:]))
        sys.exit(f"installation step failed ({title}); full log: {env.log.relative_to(ROOT)}")
    print(f" done ({time.monotonic() - t0:.0f} s)", flush=True)


def _installer(env: Env) -> list:
    """``uv pip install`` into the environment when uv is available, else its own pip."""
    uv = shutil.which("uv")
    if uv:
        return [uv, "pip", "install", "--python", env.py]
    return [env.py, "-m", "pip", "install", "--disable-pip-version-check"]


def ensure_env(env: Env) -> None:
    """Create ``env`` and install its pins plus the package (editable), once per change of its pins."""
    if sys.version_info < (3, 11):
        sys.exit(f"Python >= 3.11 is required, this is {sys.version.split()[0]}")
    want = hashlib.sha256(b"".join(p.read_bytes() for p in env.stamped)).hexdigest()
    if env.stamp.exists() and env.stamp.read_text() == want and env.py.exists():
        return
    print(f"setting up the environment in {env.dir.name}/ (first run only; log in {env.dir.name}/install.log)",
          flush=True)
    if not env.py.exists():
        t0 = time.monotonic()
        venv.EnvBuilder(with_pip=True).create(env.dir)
        print(f"  virtual environment created ({time.monotonic() - t0:.0f} s)", flush=True)
    env.log.write_text("", encoding="utf-8")
    inst = _installer(env)
    if not shutil.which("uv"):
        _step(env, "upgrading pip", [env.py, "-m", "pip", "install", "--disable-pip-version-check", "--upgrade", "pip"])
    _step(env, f"installing the pinned packages of {env.pins}", inst + ["-r", env.pins])
    _step(env, "installing the workbook package (editable)", inst + ["--no-deps", "-e", "."])
    npm = shutil.which("npm")
    if npm:
        if env.hub_proxy:
            _step(env, "installing the JupyterHub proxy for the hub test (npm ci in hub/)",
                  [npm, "ci", "--prefix", HUB, "--no-audit", "--no-fund"])
        _step(env, "installing MathJax for the offline book (npm ci in workbook/teaching/assets/)",
              [npm, "ci", "--prefix", BOOK_ASSETS, "--no-audit", "--no-fund", "--ignore-scripts"])
    else:
        print("  note: npm not found: the offline book needs `npm ci --prefix workbook/teaching/assets`"
              + (" and tests/deploy/test_hub.py `npm ci --prefix hub`" if env.hub_proxy else ""))
    settings = env.dir / "share" / "jupyter" / "lab" / "settings"
    settings.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(LAB_OVERRIDES, settings / "overrides.json")
    env.stamp.write_text(want)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _headless() -> bool:
    if sys.platform in ("darwin", "win32"):
        return False
    return not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def run_lab(venv_: Env, rest: list, env: dict) -> int:
    """Start JupyterLab of ``venv_`` on notebooks/00_start_here.ipynb, rooted at the repository."""
    port, token = _free_port(), secrets.token_hex(16)
    cmd = [venv_.py, "-m", "jupyter", "lab", f"--ServerApp.root_dir={ROOT}", f"--ServerApp.port={port}",
           "--ServerApp.ip=127.0.0.1", f"--IdentityProvider.token={token}",
           "--LabApp.default_url=/lab/tree/notebooks/00_start_here.ipynb"]
    notes = []
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        cmd.append("--allow-root")
        notes.append("running as root (e.g. in a container): started with --allow-root")
    if _headless():
        cmd.append("--no-browser")
        notes.append("no display found: no browser is opened; open the address below yourself")
    cmd += rest
    log_path = venv_.dir / "jupyterlab.log"
    log = open(log_path, "w", encoding="utf-8")
    proc = subprocess.Popen([str(c) for c in cmd], cwd=ROOT, env=env, stdout=log, stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}/lab/tree/notebooks/00_start_here.ipynb?token={token}"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        try:
            urllib.request.urlopen(f"http://127.0.0.1:{port}/api/status?token={token}", timeout=2)
            break
        except OSError:
            time.sleep(0.3)
    if proc.poll() is not None:
        log.close()
        print(log_path.read_text(encoding="utf-8", errors="replace")[-3000:])
        sys.exit(f"JupyterLab did not start (log: {log_path.relative_to(ROOT)})")
    for n in notes:
        print(f"note: {n}")
    print(f"JupyterLab log: {log_path.relative_to(ROOT)}; stop with Ctrl-C\n")
    print("=" * 72)
    print(f"  Open the workbook:  {url}")
    print("=" * 72, flush=True)
    try:
        return proc.wait()
    except KeyboardInterrupt:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
        return 0
    finally:
        log.close()


def main(argv: list[str]) -> int:
    if not argv or argv[0] not in {"run", "figures", "test", "setup", "instructor"}:
        print(__doc__)
        return 2
    cmd, rest = argv[0], argv[1:]
    if cmd == "setup":
        ensure_env(TEST if "--test" in rest else STUDENT)
        return 0
    which = TEST if cmd in ("test", "instructor") else STUDENT
    ensure_env(which)
    env = dict(os.environ, PYTHONHASHSEED="0")
    py = which.py
    if cmd in ("run", "instructor"):
        return run_lab(which, rest, env)
    if cmd == "figures":
        return _run([py, "-m", "workbook", "figures", "--out", "figures", *rest], env=env)
    env.pop("MPLBACKEND", None)     # the notebooks' kernels use the inline backend, as in JupyterLab
    env.setdefault("WORKBOOK_ANIMATION_MODE", "static")
    # Two worker processes (pytest-xdist), each test file on one of them (a notebook's cells share a
    # kernel; a browser file shares one JupyterLab). `python3 dev.py test -n 0` runs in one process.
    workers = ["-n", "2", "--dist", "loadfile"] if (os.cpu_count() or 1) >= 2 else []
    if "--fast" in rest:
        rest = [a for a in rest if a != "--fast"]
        rc = _run([py, "-m", "pytest", "tests", "-p", "no:cacheprovider", "-q",
                   "-m", "not (slow or browser or deploy or notebooks or kernels or exercises)", *workers, *rest], env=env)
        return 1 if rc == 5 else rc
    rc = _run([py, "-m", "pytest", "tests", "notebooks", "--nbval-lax", "--nbval-current-env",
               "-p", "no:cacheprovider", *workers, *rest], env=env)
    if rc == 5:
        print("pytest collected no tests: treating this as a failure")
        return 1
    return rc


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
