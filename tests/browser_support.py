"""What the real-browser tests share: Debian's Chromium, how to launch it, skip or fail without it.

Without Chromium (or Playwright) the browser tests are skipped with a hint,
except on CI (``CI=true``), where that is a failure. The ``browser`` fixture
itself is in ``tests/conftest.py``.
"""
from __future__ import annotations

import importlib.util
import os
import shutil
from pathlib import Path

import pytest

CHROMIUM = shutil.which("chromium") or ("/usr/bin/chromium" if Path("/usr/bin/chromium").exists() else None)
ON_CI = os.environ.get("CI", "").strip().lower() not in ("", "0", "false")
HINT = ("Chromium not found: install it with `sudo apt-get install -y chromium` (Debian/Ubuntu) "
        "and Playwright with `pip install playwright` (in environment.txt)")
LAUNCH_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking"]


def need_browser() -> None:
    """Skip the calling test without Chromium and Playwright; fail instead on CI."""
    if importlib.util.find_spec("playwright") is None or CHROMIUM is None:
        if ON_CI:
            pytest.fail("the browser tests must run on CI: " + HINT)
        pytest.skip(HINT)
