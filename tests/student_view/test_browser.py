"""Real-browser tests: every notebook run in JupyterLab as a student runs it, and the exported clips.

Each notebook is opened in JupyterLab (headless Chromium driven by
Playwright), "Run All" is executed and, once every cell has run and the
kernel is idle, the page is checked for what a student sees:

* every cell passes :func:`notebook_checks.check_cell` on JupyterLab's own
  outputs, with the images rendered in the cell's DOM: no error, no
  traceback on stderr, no figure shown as text, an image in every cell that
  draws (widget images included), no broken widget;
* at least as many rendered images as the notebook draws
  (:func:`notebook_checks.expected_images`: PNG outputs and the images
  of the explorers);
* every image inside a widget (the explorers' figures) loaded as soon as
  "Run All" has ended, at the size of its explorer's figure and drawn: not
  white, not axes without their curves (:func:`_undrawn`);
* every 3-D clip (:data:`notebook_checks.EXPECTED_CLIPS`) loaded, its
  WebGL canvas drawn and not blank;
* every slider readout fits its box (no "20.00 – 35." cut off).

Notebook 12 is also run in live mode (clips from meshcat servers on
127.0.0.1): both clips must still be up after "Run All" and each must show
its own scene. In notebooks 12 and 13 the explorer is operated by keyboard
only (a focused slider moved with the arrow keys, Tab to the next slider,
Space on a toggle button) and its image must change after each step.

They need Debian's ``chromium`` and Playwright (PyPI). Without Chromium they
are skipped with a hint, except on CI (``CI=true``), where that is a failure.
Everything started here (JupyterLab, its kernels, meshcat servers, Chromium)
is stopped in the fixtures' teardown, also when a test fails; each
notebook's kernel is shut down after its test. Set
``WORKBOOK_SCREENSHOTS=DIR`` to keep the screenshots (the README's images
come from ``docs/img``). The whole file takes about five minutes here
(282 s alone on an idle machine, 2026-12-15).
"""
import functools
import io
import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from browser_support import need_browser  # noqa: E402
from notebook_checks import EXPECTED_CLIPS, NOTEBOOKS, check_cell, expected_images  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
#: Notebook 12 again, with the live clip mode switched on in its first cell.
LIVE_NOTEBOOK = "12_explorer_partI_live.ipynb"
RUN_TIMEOUT_MS = 240_000


def _screenshot_dir():
    d = os.environ.get("WORKBOOK_SCREENSHOTS")
    if d:
        Path(d).mkdir(parents=True, exist_ok=True)
        return Path(d)
    return None


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _procs_mentioning(marker: str) -> list[int]:
    """Processes whose command line mentions ``marker`` (e.g. a temporary folder)."""
    out = []
    for d in Path("/proc").glob("[0-9]*"):
        try:
            if marker.encode() in (d / "cmdline").read_bytes():
                state = (d / "stat").read_text().rsplit(")", 1)[1].split()[0]
                if state != "Z":
                    out.append(int(d.name))
        except OSError:
            continue
    return out


def _live_copy(src: Path, dst: Path) -> None:
    """``src`` with a first code cell that switches the clips to live mode."""
    nb = json.loads(src.read_text(encoding="utf-8"))
    nb["cells"].insert(0, {"cell_type": "code", "execution_count": None, "id": "workbook-live-mode",
                           "metadata": {}, "outputs": [],
                           "source": ["import os\n", "os.environ['WORKBOOK_ANIMATION_MODE'] = 'live'"]})
    dst.write_text(json.dumps(nb, indent=1, ensure_ascii=False), encoding="utf-8")


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """JupyterLab on 127.0.0.1, random free port, random token, in a scratch folder with every notebook."""
    need_browser()
    work = tmp_path_factory.mktemp("lab")
    for nb in NOTEBOOKS:
        shutil.copy(nb, work)
    _live_copy(ROOT / "notebooks" / "12_explorer_partI.ipynb", work / LIVE_NOTEBOOK)
    runtime = work / ".runtime"
    runtime.mkdir()
    settings = work / ".settings" / "@jupyterlab"
    (settings / "apputils-extension").mkdir(parents=True)   # no "Jupyter news?" toast over the screenshots
    (settings / "apputils-extension" / "notification.jupyterlab-settings").write_text('{"fetchNews": "false"}')
    (settings / "notebook-extension").mkdir(parents=True)   # every cell in the DOM, also off screen
    (settings / "notebook-extension" / "tracker.jupyterlab-settings").write_text('{"windowingMode": "none"}')
    port, token = _free_port(), secrets.token_hex(16)
    env = dict(os.environ, JUPYTER_RUNTIME_DIR=str(runtime), WORKBOOK_ANIMATION_MODE="static",
               JUPYTERLAB_SETTINGS_DIR=str(work / ".settings"),
               PYDEVD_DISABLE_FILE_VALIDATION="1")
    env.pop("MPLBACKEND", None)  # the kernel uses the inline backend
    log = open(work / "lab.log", "wb")
    proc = subprocess.Popen(
        [sys.executable, "-m", "jupyter", "lab", "--no-browser", "--allow-root", "--ServerApp.ip=127.0.0.1",
         f"--ServerApp.port={port}", "--ServerApp.port_retries=0",
         f"--IdentityProvider.token={token}", f"--ServerApp.root_dir={work}",
         "--LabApp.expose_app_in_browser=True", "--ServerApp.disable_check_xsrf=True",
         "--LabApp.news_url=", "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate"],
        cwd=work, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    url = f"http://127.0.0.1:{port}"
    try:
        deadline = time.time() + 60
        while True:
            try:
                urllib.request.urlopen(f"{url}/api/status?token={token}", timeout=2).read()
                break
            except OSError:
                if proc.poll() is not None or time.time() > deadline:
                    raise RuntimeError("JupyterLab did not start: "
                                       + (work / "lab.log").read_text(errors="replace")[-3000:])
                time.sleep(0.3)
        yield url, token, runtime
    finally:
        # graceful: the server shuts its kernels down, then exits
        try:
            req = urllib.request.Request(f"{url}/api/shutdown?token={token}", method="POST", data=b"")
            urllib.request.urlopen(req, timeout=10).read()
        except OSError:
            pass
        try:
            proc.wait(20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(10)
        log.close()
        deadline = time.time() + 10
        while _procs_mentioning(str(runtime)) and time.time() < deadline:
            time.sleep(0.2)
        left = _procs_mentioning(str(runtime))
        for pid in left:  # never leave a kernel behind, even if the check below fails
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        assert not left, f"kernels left running after JupyterLab shut down: {left}"


def _meshcat_servers_of(kernels) -> list[int]:
    """The workbook's meshcat servers (see :func:`workbook.viz.server_processes`) started by ``kernels``."""
    from workbook.viz import server_processes
    out = []
    for pid in server_processes():
        try:
            ppid = int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            continue
        if ppid in kernels:
            out.append(pid)
    return out


def _alive(pids) -> list[int]:
    out = []
    for pid in pids:
        try:
            if Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z":
                out.append(pid)
        except OSError:
            continue
    return out


def _console_errors(page) -> list:
    errors = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    return errors


# The notebook panel under test (opened by :func:`_run_notebook`, closed by :func:`_close_notebook`).
_PANEL = "window.workbookPanel"

_STATE_JS = f"""() => {{
  const w = {_PANEL};
  const cells = Array.from(w.content.model.cells);
  const code = cells.filter(c => c.type === 'code');
  const outputs = code.flatMap(c => c.outputs.toJSON());
  const kernel = w.sessionContext.session && w.sessionContext.session.kernel;
  return {{
    code: code.length,
    executed: code.filter(c => c.executionCount !== null).length,
    idle: !!kernel && kernel.status === 'idle',
    errors: outputs.filter(o => o.output_type === 'error').map(o => o.ename + ': ' + o.evalue),
  }};
}}"""


@pytest.fixture(scope="module")
def page(lab, browser):
    """One browser page; each notebook is loaded into it with its own JupyterLab workspace."""
    pg = browser.new_page(viewport={"width": 1400, "height": 1000})
    pg.lab = lab
    try:
        yield pg
    finally:
        pg.close()


def _run_notebook(page, notebook):
    """Open ``notebook`` in the page's JupyterLab, wait for its kernel, run all its cells.

    JupyterLab is loaded once per page (a fresh workspace, ``?reset``); each
    notebook is opened with ``docmanager:open``, which returns its panel, and
    "Run All" is given that panel (``widgetId``), so it does not depend on
    which widget has the focus in a headless browser. Each notebook is closed
    (kernel shut down, panel disposed) by :func:`_close_notebook` before the next.
    """
    url, token, _ = page.lab
    if not getattr(page, "lab_loaded", False):
        page.goto(f"{url}/lab/workspaces/browser-tests?reset&token={token}", timeout=60_000)
        page.wait_for_function("() => window.jupyterapp && window.jupyterapp.shell", timeout=90_000)
        page.evaluate("async () => { await window.jupyterapp.restored; }")
        page.lab_loaded = True
    page.evaluate("""async (path) => {
        const w = await window.jupyterapp.commands.execute('docmanager:open', {path, factory: 'Notebook'});
        window.workbookPanel = w;
        await w.context.ready;
        await w.sessionContext.ready;
    }""", notebook)
    page.wait_for_function(
        f"() => {{ const w = {_PANEL}; const k = w.sessionContext.session"
        " && w.sessionContext.session.kernel; return k && k.status === 'idle'; }",
        timeout=90_000)
    page.wait_for_timeout(1000)   # the kernel's info reply (language_info) arrives after idle
    opened = page.evaluate(f"() => ({{dirty: {_PANEL}.context.model.dirty, "
                           f"metadata: {_PANEL}.context.model.toJSON().metadata}})")
    _assert_opens_unmodified(page.lab[2].parent / notebook, opened)   # the lab's copy of the notebook
    page.evaluate(f"window.jupyterapp.commands.execute('notebook:run-all-cells', {{widgetId: {_PANEL}.id}})")


def _assert_opens_unmodified(path: Path, opened: dict) -> None:
    """A notebook opens unmodified: the kernel's name and language info are the ones the file holds.

    Only the Python patch version may differ from the file's (another machine's 3.11.x): JupyterLab
    then writes the new version into the metadata, and that alone marks the notebook modified.
    """
    import sys
    notebook = path.name
    stored = json.loads(path.read_text(encoding="utf-8"))["metadata"]
    meta = opened["metadata"]
    assert meta.get("kernelspec") == stored["kernelspec"], (notebook, meta.get("kernelspec"))
    same_python = stored["language_info"]["version"] == ".".join(map(str, sys.version_info[:3]))
    info = dict(meta.get("language_info", {}))
    if not same_python:
        info["version"] = stored["language_info"]["version"]
    assert info == stored["language_info"], (notebook, meta.get("language_info"))
    assert not opened["dirty"] or not same_python, f"{notebook} is marked modified as soon as it opens"


def _close_notebook(page):
    """Shut the notebook's kernel down and close it without saving (it is a scratch copy)."""
    page.evaluate(f"""async () => {{
        const w = {_PANEL};
        if (!w || w.isDisposed) return;
        await w.sessionContext.shutdown();
        w.context.model.dirty = false;
        w.dispose();
        window.workbookPanel = null;
    }}""")


# The first code cell still running or not yet run: its index among the code cells, its first line
# and the last output line it has shown (where a timeout left the notebook).
_STUCK_JS = f"""() => {{
  const code = {_PANEL}.content.widgets.filter(c => c.model.type === 'code');
  const i = code.findIndex(c => c.model.executionCount === null || (c.node.querySelector('.jp-InputPrompt')
                                  ?.textContent || '').includes('*'));
  if (i < 0) return 'none';
  const c = code[i];
  const lines = c.model.sharedModel.getSource().split('\\n').filter(l => l.trim() && !l.startsWith('#'));
  const out = c.node.querySelector('.jp-OutputArea') ? c.node.querySelector('.jp-OutputArea').innerText.trim() : '';
  return `code cell ${{i}} (${{lines[0] || ''}}), last output: ${{out.split('\\n').slice(-1)[0] || 'none'}}`;
}}"""


def _wait_until_run(page) -> dict:
    """Wait until every code cell has run (or one has failed) and the kernel is idle; return the notebook's state."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeout
    try:
        # done, or stopped by an error (Run All runs no cell after one: no need to wait for the timeout)
        page.wait_for_function(f"() => {{ const s = ({_STATE_JS})(); "
                               "return s.idle && (s.executed === s.code || s.errors.length > 0); }",
                               timeout=RUN_TIMEOUT_MS, polling=500)
    except PlaywrightTimeout:
        state = page.evaluate(_STATE_JS)
        stuck = page.evaluate(_STUCK_JS)
        raise AssertionError(f"not run within {RUN_TIMEOUT_MS / 1000:.0f} s: {state['executed']} of {state['code']} "
                             f"code cells have run, kernel {'idle' if state['idle'] else 'busy'}; first cell not "
                             f"done: {stuck}; errors: {state['errors'] or 'none'}") from None
    page.wait_for_timeout(500)  # outputs of the last cell, widget views
    return page.evaluate(_STATE_JS)


# Rendered images in the notebook's outputs (PNG outputs, widget images), loaded and non-empty.
_IMAGES_JS = (f"() => Array.from({_PANEL}.node.querySelectorAll('.jp-OutputArea-output img'))"
              ".filter(i => i.complete && i.naturalWidth > 0).length")


def _images(page) -> int:
    return page.evaluate(_IMAGES_JS)


# Each code cell as JupyterLab holds it: source, outputs (nbformat JSON), images rendered in its DOM.
_CELLS_JS = f"""() => {_PANEL}.content.widgets.filter(c => c.model.type === 'code').map(c => ({{
  source: c.model.sharedModel.getSource(),
  outputs: c.model.outputs.toJSON(),
  images: Array.from(c.node.querySelectorAll('.jp-OutputArea-output img'))
    .filter(i => i.complete && i.naturalWidth > 0).length,
}}))"""


def _check_cells(page, name) -> dict:
    """:func:`check_cell` on every code cell as JupyterLab shows it; the totals."""
    problems, images, clips = [], 0, 0
    for i, cell in enumerate(page.evaluate(_CELLS_JS)):
        rep = check_cell(cell["source"], cell["outputs"], dom_images=cell["images"])
        problems += [f"code cell {i}: {p}" for p in rep["problems"]]
        images, clips = images + rep["images"], clips + rep["clips"]
    assert not problems, f"{name}:\n  " + "\n  ".join(problems)
    return {"images": images, "clips": clips}


def _slider_range(page, description) -> tuple:
    """``(min, max)`` of the slider labelled ``description`` in the notebook under test."""
    return tuple(page.evaluate(f"""(d) => {{
      const s = Array.from({_PANEL}.node.querySelectorAll('.widget-slider'))
        .find(e => e.querySelector('.widget-label').textContent.trim() === d);
      const r = s.querySelector('.noUi-target').noUiSlider.options.range;
      return [r.min, r.max]; }}""", description))


_CLIPS_CSS = ".jp-OutputArea-output .workbook-meshcat iframe"


def _clip_iframes(page):
    return page.locator(f"{_CLIPS_CSS}")


def _assert_page_fine(page):
    text = page.evaluate(f"() => {_PANEL}.node.innerText")
    assert "Error displaying widget" not in text
    assert "model not found" not in text.lower()
    assert "<Figure size" not in text and "<matplotlib." not in text, "a figure is shown as text"


def _assert_readouts_fit(page):
    """Every slider readout shows its whole value (the text fits the box)."""
    cut = page.evaluate(f"""() => Array.from({_PANEL}.node.querySelectorAll('.widget-readout'))
        .filter(r => r.offsetParent !== null && r.scrollWidth > r.clientWidth + 1)
        .map(r => r.innerText)""")
    assert not cut, f"slider readouts cut off: {cut}"


def _blank(png: bytes) -> str | None:
    """Why the screenshot of a clip is blank, or None if it shows a drawn scene."""
    from PIL import Image
    im = Image.open(io.BytesIO(png)).convert("RGB")
    colors = im.getcolors(maxcolors=1 << 20) or []
    if len(colors) <= 50:
        return f"only {len(colors)} colours"
    # the scenes draw dark lines and coloured blocks on a light background
    dark = sum(n for n, (r, g, b) in colors if r + g + b < 300)
    return None if dark > 200 else f"only {dark} dark pixels"


#: A widget image is a drawn figure if at least this share of its pixels is coloured (largest minus
#: smallest channel > 60 of 255). Calibrated on the explorers' PNGs: a drawn figure has 1.07 %
#: (Part II explorer) to 4.1 % (Part I) as first shown, 0.40 % at the least (free-motion explorer
#: moved to D in [99.5, 100] 1/s from (-0.01 m, 0.5 m/s): its lines squeezed together); its axes,
#: ticks, labels and grid without the curves 0 to 0.05 %, as the half-drawn ``interact`` plot that
#: notebook 01 used to show (0.00 %); a white image 0.
MIN_COLOURED = 0.002

# The images inside widget views in the notebook's outputs: loaded?, natural size, the explorer
# around them (its CSS class) and their bytes (base64), fetched from their blob: or data: URL.
_WIDGET_IMAGES_JS = f"""async () => {{
  const imgs = new Set({_PANEL}.node.querySelectorAll(
    '.jp-OutputArea-output .jupyter-widgets img, .jp-OutputArea-output img.widget-image'));
  const out = [];
  for (const i of imgs) {{
    const box = i.closest('[class*="workbook-explorer-"]');
    const kind = box ? Array.from(box.classList).find(c => c.startsWith('workbook-explorer-')) : null;
    let data = null;
    if (i.complete && i.naturalWidth > 0) {{
      const bytes = new Uint8Array(await (await fetch(i.src)).arrayBuffer());
      let text = '';
      for (let k = 0; k < bytes.length; k += 0x8000) text += String.fromCharCode(...bytes.subarray(k, k + 0x8000));
      data = btoa(text);
    }}
    out.push({{loaded: i.complete && i.naturalWidth > 0, width: i.naturalWidth, height: i.naturalHeight,
              kind, data}});
  }}
  return out;
}}"""


@functools.lru_cache(maxsize=None)
def _explorer_figure_size(kind: str) -> tuple[int, int]:
    """Width and height (px) of the figure of the explorer with CSS class ``kind``, built here."""
    import workbook.viz as viz
    explorer = {"workbook-explorer-free-motion": viz.FreeMotionExplorer,
                "workbook-explorer-partI": viz.PartIExplorer,
                "workbook-explorer-partII": viz.PartIIExplorer}[kind]()
    return tuple(explorer.figure.canvas.get_width_height())


def _colour_stats(png: bytes) -> tuple[int, float]:
    """Number of distinct colours of an image and the share of its pixels that are coloured."""
    import numpy as np
    from PIL import Image
    rgb = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    colours = len(np.unique(rgb.reshape(-1, 3), axis=0))
    return colours, float(((rgb.max(axis=2) - rgb.min(axis=2)) > 60).mean())


def _undrawn(png: bytes) -> str | None:
    """Why a widget image is not a drawn figure (blank, or axes without curves), or None."""
    colours, coloured = _colour_stats(png)
    if colours <= 50:
        return f"only {colours} colours"
    return None if coloured >= MIN_COLOURED else \
        f"{coloured:.3%} of its pixels coloured (< {MIN_COLOURED:.1%}: no curves drawn)"


def _check_widget_images(page, name) -> list[dict]:
    """Every image inside a widget is loaded, has its explorer's figure size and is drawn; the images."""
    import base64
    shown = page.evaluate(_WIDGET_IMAGES_JS)
    for k, im in enumerate(shown):
        where = f"{name}: widget image {k} ({im['kind'] or 'not in an explorer'})"
        assert im["loaded"], f"{where} is not loaded"
        if im["kind"]:
            want = _explorer_figure_size(im["kind"])
            assert (im["width"], im["height"]) == want, f"{where}: {im['width']} x {im['height']} px, figure {want}"
        png = base64.b64decode(im["data"])
        colours, coloured = _colour_stats(png)
        print(f"\n{where}: {im['width']} x {im['height']} px, {colours} colours, {coloured:.2%} coloured")
        why = _undrawn(png)
        assert why is None, f"{where} is not a drawn figure: {why}"
    return shown


def _check_clips(page, name, n_expected) -> list[dict]:
    """Every clip's iframe loaded its viewer and draws a non-blank scene; return what each shows."""
    if n_expected:   # large srcdoc pages are attached a little after the cell has run
        try:
            page.wait_for_function(f"() => {_PANEL}.node.querySelectorAll('{_CLIPS_CSS}').length >= {n_expected}",
                                   timeout=60_000, polling=500)
        except Exception:
            pass   # reported just below, with the count
    frames = _clip_iframes(page)
    assert frames.count() == n_expected, f"{name}: {frames.count()} clips, expected {n_expected}"
    shown = []
    for k in range(n_expected):
        el = frames.nth(k)
        el.scroll_into_view_if_needed(timeout=30_000)
        frame = el.element_handle().content_frame()
        assert frame is not None, f"{name}: clip {k} has no frame"
        frame.wait_for_function("() => window.viewer && document.querySelector('canvas')"
                                " && viewer.animator && viewer.animator.duration > 0", timeout=90_000)
        page.wait_for_timeout(1500)  # let the animation run a little
        png = el.screenshot(timeout=30_000)
        why = _blank(png)
        assert why is None, f"{name}: clip {k} is blank ({why})"
        shown.append({"src": el.get_attribute("src") or "srcdoc",
                      "duration": frame.evaluate("() => viewer.animator.duration"),
                      "png": png})
    return shown


def _wait_image_changes(page, css, before):
    page.wait_for_function(f"(b) => {{ const i = {_PANEL}.node.querySelector('{css} img');"
                           " return i && i.src !== b; }", arg=before, timeout=60_000)


def _move_slider_and_wait(page, explorer, css, index, key, presses, before):
    """Move the ``index``-th slider with the keyboard; wait until the image changes."""
    handle = explorer.locator(".widget-slider .noUi-handle").nth(index)
    handle.scroll_into_view_if_needed()
    handle.focus()
    for _ in range(presses):
        page.keyboard.press(key)
    _wait_image_changes(page, css, before)


def _tab_until_focused(page, target, max_presses=4) -> int:
    """Press Tab until ``target`` has the keyboard focus; the number of presses it took."""
    for n in range(1, max_presses + 1):
        page.keyboard.press("Tab")
        if page.evaluate("(t) => t === document.activeElement || t.contains(document.activeElement)",
                         target.element_handle()):
            return n
    raise AssertionError(f"{max_presses} Tab presses did not reach {target}")


def _keyboard_only(page, explorer, css, button_text):
    """Operate the explorer without the mouse: Tab to the next slider, arrows, Space on a toggle.

    From the first slider's handle (focused by the move before), Tab reaches the
    second slider's handle (past the first's readout), ArrowRight moves it and
    the image follows; a toggle button focused and pressed with Space becomes
    the active option and the image follows again.
    """
    readouts = explorer.locator(".widget-readout")
    second = readouts.nth(1).inner_text()
    before = explorer.locator("img").get_attribute("src")
    presses = _tab_until_focused(page, explorer.locator(".widget-slider .noUi-handle").nth(1))
    for _ in range(3):
        page.keyboard.press("ArrowRight")
    _wait_image_changes(page, css, before)
    assert readouts.nth(1).inner_text() != second, "ArrowRight did not move the focused slider"
    button = explorer.locator(".widget-toggle-button", has_text=button_text)
    before = explorer.locator("img").get_attribute("src")
    button.focus()
    page.keyboard.press("Space")
    _wait_image_changes(page, css, before)
    assert "mod-active" in (button.get_attribute("class") or ""), f"Space did not select {button_text!r}"
    print(f"\n{css}: keyboard only: Tab x{presses} to the next slider, arrows, Space on {button_text!r}")


def _explorer_reacts_12(page, shots):
    explorer = page.locator(".workbook-explorer-partI")
    img = explorer.locator("img")
    before = img.get_attribute("src")
    assert before and before.startswith(("data:image/png", "blob:"))
    assert explorer.locator(".widget-slider").count() >= 7
    if shots:
        explorer.screenshot(path=str(shots / "explorer_partI.png"))
    _move_slider_and_wait(page, explorer, ".workbook-explorer-partI", 0, "ArrowLeft", 5, before)
    assert "0.85" in explorer.locator(".widget-readout").first.inner_text()  # alpha 0.90 -> 0.85
    _keyboard_only(page, explorer, ".workbook-explorer-partI", "sampled")


def _explorer_reacts_13(page, shots):
    explorer = page.locator(".workbook-explorer-partII")
    img = explorer.locator("img")
    before = img.get_attribute("src")
    assert explorer.locator(".widget-slider").count() == 2          # stiffness, friction error
    assert "t_min = " in explorer.inner_text()
    progress = explorer.locator(".widget-hprogress .progress-bar")
    assert progress.count() == 1                                    # the search has ended: a full bar
    width = page.evaluate("(e) => e.style.width", progress.element_handle())
    assert width == "100%", f"progress bar at {width} after the search"
    _move_slider_and_wait(page, explorer, ".workbook-explorer-partII", 0, "ArrowRight", 10, before)
    assert "10" in explorer.locator(".widget-readout").first.inner_text()   # stiffness error +10 %
    page.wait_for_function(f"() => {_PANEL}.node.querySelector('.workbook-explorer-partII')"
                           ".innerText.includes('residual vibration')", timeout=30_000)
    if shots:
        explorer.screenshot(path=str(shots / "explorer_partII.png"))
    _keyboard_only(page, explorer, ".workbook-explorer-partII", "robust")


def _screenshot_notebook(page, path: Path) -> None:
    """The whole notebook as a person scrolls through it: ``<stem>-1.png``, ``<stem>-2.png``, ..."""
    scroller = f"{_PANEL}.node.querySelector('.jp-WindowedPanel-outer')"
    total, view = page.evaluate(f"() => [{scroller}.scrollHeight, {scroller}.clientHeight]")
    for i, top in enumerate(range(0, int(total), max(1, int(view) - 80))):
        page.evaluate(f"() => {{ {scroller}.scrollTop = {top}; }}")
        page.wait_for_timeout(300)
        page.screenshot(path=str(path.with_name(f"{path.stem}-{i + 1}.png")), timeout=60_000)


_REACTS = {"12_explorer_partI": _explorer_reacts_12, "13_explorer_partII": _explorer_reacts_13}
_DURATIONS: dict[str, list] = {}   # clip durations seen per notebook (static run of 12, then live)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs_in_jupyterlab(page, path):
    """Run All in JupyterLab: no error, every figure an image, every clip drawn, readouts readable."""
    name = path.stem
    try:
        t0 = time.perf_counter()
        _run_notebook(page, path.name)
        state = _wait_until_run(page)
        assert not state["errors"], f"{name}: error outputs {state['errors']}"
        want = expected_images(path)
        try:   # widget images arrive after the cells have run
            page.wait_for_function(f"() => ({_IMAGES_JS})() >= {want}", timeout=60_000, polling=500)
        except Exception:
            pass   # reported just below, with the count
        n = _images(page)
        widget_images = _check_widget_images(page, name)     # the first images, right after Run All
        cells = _check_cells(page, name)
        print(f"\n{name}: {n} images rendered in JupyterLab ({len(widget_images)} in widgets, each drawn), "
              f"{time.perf_counter() - t0:.1f} s")
        assert n >= want, f"{name}: {n} images rendered, expected at least {want}"
        assert cells["clips"] == EXPECTED_CLIPS.get(name, 0), f"{name}: {cells['clips']} clips shown"
        if name.startswith("01_"):
            # exercise 1.1 (free motion from (-0.3 m, 20 m/s) stops at 0): its answer lies on the slider
            lo, hi = _slider_range(page, "D (1/s)")
            assert lo <= 20.0 / 0.3 <= hi, f"the answer of exercise 1.1 is off the D slider [{lo}, {hi}]"
        _assert_page_fine(page)
        _assert_readouts_fit(page)
        shown = _check_clips(page, name, EXPECTED_CLIPS.get(name, 0))
        _DURATIONS[name] = [s["duration"] for s in shown]
        if _screenshot_dir() is not None:             # the whole notebook as shown, for a person to look at
            _screenshot_notebook(page, _screenshot_dir() / f"{name}.png")
        if name in _REACTS:
            _REACTS[name](page, _screenshot_dir())
    finally:
        _close_notebook(page)


def test_live_clips_survive_run_all_and_show_their_own_scenes(lab, page):
    """Notebook 12 with live clips: after Run All both clips are up, each on its own scene of the kernel's one server."""
    _, _, runtime = lab
    try:
        _run_notebook(page, LIVE_NOTEBOOK)
        state = _wait_until_run(page)
        assert not state["errors"], f"error outputs {state['errors']}"
        page.wait_for_timeout(2000)  # a clip that dies after the last cell (a shutdown) would show now
        shown = _check_clips(page, LIVE_NOTEBOOK, 2)
        srcs = [s["src"] for s in shown]
        assert all(s.startswith("http://127.0.0.1:") for s in srcs), srcs
        assert srcs[0] != srcs[1], "both clips show the same server page"
        durations = [s["duration"] for s in shown]
        assert durations[0] != durations[1], "both clips show the same scene"
        if "12_explorer_partI" in _DURATIONS:   # the same scenes as the static clips, in order
            assert durations == pytest.approx(_DURATIONS["12_explorer_partI"], rel=1e-6)
        started = _meshcat_servers_of(_procs_mentioning(str(runtime)))
        assert len(started) == 1, f"expected one meshcat server for the kernel's clips, found {started}"
    finally:
        _close_notebook(page)
    deadline = time.time() + 15
    while _alive(started) and time.time() < deadline:
        time.sleep(0.3)
    assert not _alive(started), "meshcat servers outlived their kernel"


@pytest.mark.parametrize("name, still", [("partI_rail_ideal", "scene_partI_rail.png"),
                                         ("partII_disks", "scene_partII_disks.png"),
                                         ("linear_axis", "scene_linear_axis.png")])
def test_exported_clip_renders(tmp_path, browser, name, still):
    from PIL import Image
    from workbook.viz import export_clips
    clip = export_clips(tmp_path, names=[name], verbose=False)[0]
    page = browser.new_page(viewport={"width": 1000, "height": 560})
    errors = _console_errors(page)
    try:
        page.goto(clip.as_uri(), timeout=30_000)
        page.wait_for_selector("canvas", timeout=30_000)
        page.wait_for_timeout(2500)  # let the animation run a while
        png = page.screenshot()
    finally:
        page.close()
    assert not errors, f"console errors: {errors}"
    why = _blank(png)
    assert why is None, f"the screenshot is blank ({why})"
    shots = _screenshot_dir()
    if shots:
        Image.open(io.BytesIO(png)).save(shots / still)
