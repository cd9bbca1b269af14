#!/usr/bin/env python3
"""Set up the workbook's virtual environment and run it or its tests.

Usage (from the repository root, with only Python 3.11 and pip installed)::

    python3 dev.py run      # create .venv, install, open JupyterLab on notebooks/00_start_here.ipynb
    python3 dev.py test     # create .venv, install, run the unit tests and every notebook
    python3 dev.py test --fast   # only the quick unit tests (no notebooks, exercises, browser, deployment, slow, kernels)
    python3 dev.py figures  # create .venv, install, export every figure to figures/
    python3 dev.py setup    # only create/update .venv

The environment lives in ``.venv`` next to this file; it is created on first use
and re-synchronised whenever ``environment.txt`` or ``pyproject.toml`` change.
Installation prints one line per step; the full log goes to ``.venv/install.log``
and is shown (its end) if a step fails. ``uv`` is used for the installs when it
is on the PATH (same pins, faster), otherwise pip. Extra arguments after
``test`` are passed to pytest, after ``run`` to JupyterLab.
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
VENV = ROOT / ".venv"
BIN = VENV / ("Scripts" if os.name == "nt" else "bin")
PY = BIN / ("python.exe" if os.name == "nt" else "python")
STAMP = VENV / ".workbook-installed"
LOG = VENV / "install.log"
#: JupyterLab settings of this project (the news pop-up off), copied into the environment.
LAB_OVERRIDES = ROOT / "jupyter" / "overrides.json"
#: The JupyterHub test's proxy (configurable-http-proxy) from npm, pinned by its lock file.
HUB = ROOT / "hub"
#: Files whose change triggers a re-install.
#: MathJax for the offline book (``python -m workbook book``), pinned by its lock file.
BOOK_ASSETS = ROOT / "workbook" / "teaching" / "assets"
STAMPED = (ROOT / "environment.txt", HUB / "requirements.txt", ROOT / "course" / "requirements.txt", ROOT / "pyproject.toml", LAB_OVERRIDES,
           HUB / "package-lock.json", BOOK_ASSETS / "package-lock.json")


def _run(cmd: list, **kw) -> int:
    print("+", " ".join(str(c) for c in cmd), flush=True)
    return subprocess.call([str(c) for c in cmd], cwd=ROOT, **kw)


def _step(title: str, cmd: list) -> None:
    """Run one install step quietly: one line on screen, everything in the log."""
    t0 = time.monotonic()
    print(f"  {title} ...", end="", flush=True)
    with open(LOG, "a", encoding="utf-8") as log:
        log.write(f"\n$ {' '.join(map(str, cmd))}\n")
        log.flush()
        rc = subprocess.call([str(c) for c in cmd], cwd=ROOT, stdout=log, stderr=subprocess.STDOUT)
    if rc != 0:
        print(" failed")
        lines = LOG.read_text(encoding="utf-8", errors="replace").splitlines()
        print("\n".join(lines[-40:]))
        sys.exit(f"installation step failed ({title}); full log: {LOG.relative_to(ROOT)}")
    print(f" done ({time.monotonic() - t0:.0f} s)", flush=True)


def _installer() -> list:
    """``uv pip install`` into .venv when uv is available, else pip of .venv."""
    uv = shutil.which("uv")
    if uv:
        return [uv, "pip", "install", "--python", PY]
    return [PY, "-m", "pip", "install", "--disable-pip-version-check"]


def ensure_env() -> None:
    """Create ``.venv`` and install ``environment.txt`` plus the package (editable), once."""
    if sys.version_info < (3, 11):
        sys.exit(f"Python >= 3.11 is required, this is {sys.version.split()[0]}")
    want = hashlib.sha256(b"".join(p.read_bytes() for p in STAMPED)).hexdigest()
    if STAMP.exists() and STAMP.read_text() == want and PY.exists():
        return
    print("setting up the environment in .venv/ (first run only; log in .venv/install.log)", flush=True)
    if not PY.exists():
        t0 = time.monotonic()
        venv.EnvBuilder(with_pip=True).create(VENV)
        print(f"  virtual environment created ({time.monotonic() - t0:.0f} s)", flush=True)
    LOG.write_text("", encoding="utf-8")
    inst = _installer()
    if not shutil.which("uv"):
        _step("upgrading pip", [PY, "-m", "pip", "install", "--disable-pip-version-check", "--upgrade", "pip"])
    _step("installing the pinned packages of environment.txt", inst + ["-r", "environment.txt"])
    _step("installing the workbook package (editable)", inst + ["--no-deps", "-e", "."])
    npm = shutil.which("npm")
    if npm:
        _step("installing the JupyterHub proxy for the hub test (npm ci in hub/)",
              [npm, "ci", "--prefix", HUB, "--no-audit", "--no-fund"])
        _step("installing MathJax for the offline book (npm ci in workbook/teaching/assets/)",
              [npm, "ci", "--prefix", BOOK_ASSETS, "--no-audit", "--no-fund", "--ignore-scripts"])
    else:
        print("  note: npm not found: tests/test_hub.py and the offline book need `npm ci --prefix hub` "
              "and `npm ci --prefix workbook/teaching/assets`")
    settings = VENV / "share" / "jupyter" / "lab" / "settings"
    settings.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(LAB_OVERRIDES, settings / "overrides.json")
    STAMP.write_text(want)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _headless() -> bool:
    if sys.platform in ("darwin", "win32"):
        return False
    return not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def run_lab(rest: list, env: dict) -> int:
    """Start JupyterLab on notebooks/00_start_here.ipynb, rooted at the repository."""
    port, token = _free_port(), secrets.token_hex(16)
    cmd = [PY, "-m", "jupyter", "lab", f"--ServerApp.root_dir={ROOT}", f"--ServerApp.port={port}",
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
    log_path = VENV / "jupyterlab.log"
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
    if not argv or argv[0] not in {"run", "figures", "test", "setup"}:
        print(__doc__)
        return 2
    cmd, rest = argv[0], argv[1:]
    ensure_env()
    env = dict(os.environ, PYTHONHASHSEED="0")
    if cmd == "setup":
        return 0
    if cmd == "run":
        return run_lab(rest, env)
    if cmd == "figures":
        return _run([PY, "-m", "workbook", "figures", "--out", "figures", *rest], env=env)
    env.pop("MPLBACKEND", None)     # the notebooks' kernels use the inline backend, as in JupyterLab
    env.setdefault("WORKBOOK_ANIMATION_MODE", "static")
    # Two worker processes (pytest-xdist), each test file on one of them (a notebook's cells share a
    # kernel; a browser file shares one JupyterLab). `python3 dev.py test -n 0` runs in one process.
    workers = ["-n", "2", "--dist", "loadfile"] if (os.cpu_count() or 1) >= 2 else []
    if "--fast" in rest:
        rest = [a for a in rest if a != "--fast"]
        rc = _run([PY, "-m", "pytest", "tests", "-p", "no:cacheprovider", "-q",
                   "-m", "not (slow or browser or deploy or notebooks or kernels or exercises)", *workers, *rest], env=env)
        return 1 if rc == 5 else rc
    rc = _run([PY, "-m", "pytest", "tests", "notebooks", "--nbval-lax", "--nbval-current-env",
               "-p", "no:cacheprovider", *workers, *rest], env=env)
    if rc == 5:
        print("pytest collected no tests: treating this as a failure")
        return 1
    return rc


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
