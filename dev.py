#!/usr/bin/env python3
"""Set up the workbook's virtual environment and run it or its tests.

Usage (from the repository root, with only Python 3.11 and pip installed)::

    python3 dev.py run      # create .venv, install, open JupyterLab on 00_start_here
    python3 dev.py figures  # create .venv, install, export every figure to figures/
    python3 dev.py test     # create .venv, install, run unit tests + every notebook (nbval)

The environment lives in ``.venv`` next to this file; it is created on first
use and re-synchronised with ``environment.txt`` whenever that file changes.
Extra arguments after ``test`` are passed to pytest.
"""
from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = ROOT / ".venv"
BIN = VENV / ("Scripts" if os.name == "nt" else "bin")
PY = BIN / ("python.exe" if os.name == "nt" else "python")
STAMP = VENV / ".workbook-installed"


def _run(cmd: list, **kw) -> int:
    print("+", " ".join(str(c) for c in cmd), flush=True)
    return subprocess.call([str(c) for c in cmd], cwd=ROOT, **kw)


def ensure_env() -> None:
    """Create ``.venv`` and install ``environment.txt`` plus the package (editable)."""
    if sys.version_info < (3, 11):
        sys.exit(f"Python >= 3.11 is required, this is {sys.version.split()[0]}")
    want = hashlib.sha256((ROOT / "environment.txt").read_bytes()
                          + (ROOT / "pyproject.toml").read_bytes()).hexdigest()
    if STAMP.exists() and STAMP.read_text() == want and PY.exists():
        return
    if not PY.exists():
        print(f"creating virtual environment in {VENV.name}/", flush=True)
        venv.EnvBuilder(with_pip=True).create(VENV)
    steps = [
        [PY, "-m", "pip", "install", "--upgrade", "pip"],
        [PY, "-m", "pip", "install", "-r", "environment.txt"],
        [PY, "-m", "pip", "install", "--no-deps", "-e", "."],
    ]
    for cmd in steps:
        if _run(cmd) != 0:
            sys.exit(f"installation step failed: {' '.join(map(str, cmd))}")
    STAMP.write_text(want)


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
        return _run([PY, "-m", "jupyter", "lab", "notebooks/00_start_here.ipynb", *rest], env=env)
    if cmd == "figures":
        return _run([PY, "-m", "workbook", "figures", "--out", "figures", *rest], env=env)
    env["MPLBACKEND"] = "Agg"
    env.setdefault("WORKBOOK_ANIMATION_MODE", "static")
    rc = _run([PY, "-m", "pytest", "tests", "notebooks", "--nbval-lax", "--nbval-current-env",
               "-p", "no:cacheprovider", *rest], env=env)
    if rc == 5:
        print("pytest collected no tests: treating this as a failure")
        return 1
    return rc


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
