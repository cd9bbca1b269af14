"""Fixtures shared by the test files (the suite-wide hooks are in the repository's ``conftest.py``)."""
import pytest

from browser_support import CHROMIUM, LAUNCH_ARGS, need_browser


@pytest.fixture(scope="module")
def browser():
    """Headless Chromium (Debian's) driven by Playwright, one per test module, closed afterwards."""
    need_browser()
    from playwright.sync_api import sync_playwright
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, args=LAUNCH_ARGS, timeout=60_000)
        try:
            yield b
        finally:
            b.close()
