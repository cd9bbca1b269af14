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


# -- Part II LP tests (test_partII_lp.py, test_partII_lpspec.py) ------------------------------

@pytest.fixture(scope="module")
def params():
    """The two-mass parameter set (Table I, our reading); a test file may define its own."""
    from workbook.partII import load_two_mass
    return load_two_mass()


@pytest.fixture(scope="module")
def small(params):
    """A short maneuver so that N stays small: 0.05 rad with T = 5 ms."""
    return params.replace(x_f=0.05, T=5e-3)
