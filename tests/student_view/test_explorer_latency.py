"""How long a student waits: input-to-image latency of every explorer control, in JupyterLab.

Notebooks 01, 12 and 13 (the three explorers) are run in JupyterLab (headless Chromium, as in
``test_browser.py``); then every control of the explorer is moved as a student
moves it, and the time from the input event (``keydown`` of an arrow key on a
focused slider handle, ``mouseup`` at the end of a drag, ``click`` on a toggle,
``change`` of a drop-down) to the ``load`` event of the explorer's new image is
taken from the page's own clock (``performance.now``), so the driver's round
trips do not count. Each control is measured idle and again with one of the
two cores kept busy by a background process (a pure-Python loop started and
stopped here).

The notebooks' 3-D clips are paused before the controls are measured: headless
Chromium here has no GPU and draws a playing clip's WebGL in software, which keeps
a core busy (about +200 ms per update); the first slider is measured once with
the clips still playing, for that row of the table.

The test checks what a student needs: every move of every control updates the
image (a move that changes nothing visible fails), and a re-design (Part II,
an LP search) shows progress before its image. It prints the latency table
(median, p95, worst per control and condition, with the goals of the README)
and writes it to ``$WORKBOOK_LATENCY_TABLE`` when that is set; the README's
table comes from such a run. It asserts no timing goal: timings are the
benchmark's business, and a loaded CI machine is not this one.
"""
from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import test_browser  # noqa: E402
from test_browser import _close_notebook, _run_notebook, _wait_until_run  # noqa: E402

# The fixtures of test_browser.py (JupyterLab in a scratch folder, one Chromium page), used here as there.
lab, page = test_browser.lab, test_browser.page

#: Goals (ms) on this 2-core machine, idle (the free-motion explorer of notebook 01 is a Part I
#: explorer); with one core busy each goal doubles.
GOALS_MS = {"01": 150.0, "12": 150.0, "13 error": 300.0, "13 re-design": 1000.0}
#: Keyboard steps per slider handle (alternately right and left, so the value stays near its default).
KEY_STEPS = 10
#: Drags per slider handle (alternately right and left).
DRAGS = 4
#: How far a drag moves a handle (px): a few steps of every slider of the explorers.
DRAG_PX = 8
#: Time allowed for one update (ms) before the move counts as one that changed nothing.
UPDATE_TIMEOUT_MS = 15_000

_ARM_JS = """(css) => {
  const root = window.workbookPanel.node.querySelector(css);
  const img = root.querySelector('img');
  if (!window.__wbLatency) {
    window.__wbLatency = {want: null, input: null, loads: []};
    for (const t of ['keydown', 'mouseup', 'click', 'change'])
      document.addEventListener(t, (e) => {
        const s = window.__wbLatency;
        if (s.want === e.type && s.input === null) s.input = performance.now();
      }, true);
  }
  if (img.__wbProbe !== true) {
    img.addEventListener('load', () => window.__wbLatency.loads.push(performance.now()));
    img.__wbProbe = true;
  }
}"""


def _arm(page, css, event):
    page.evaluate(_ARM_JS, css)
    page.evaluate("(t) => { window.__wbLatency.want = t; window.__wbLatency.input = null; }", event)
    return page.evaluate("() => window.__wbLatency.loads.length")


def _measure(page, css, event, action, what, settle_ms=150) -> float:
    """Do ``action``; the time (ms) from its ``event`` to the last image load it caused."""
    n = _arm(page, css, event)
    action()
    try:
        page.wait_for_function(f"() => window.__wbLatency.loads.length > {n}", timeout=UPDATE_TIMEOUT_MS,
                               polling="raf")
    except Exception:
        pytest.fail(f"{what}: the image did not change within {UPDATE_TIMEOUT_MS / 1e3:g} s")
    while True:   # wait for the last image of this move (a move may cause more than one)
        count = page.evaluate("() => window.__wbLatency.loads.length")
        page.wait_for_timeout(settle_ms)
        if page.evaluate("() => window.__wbLatency.loads.length") == count:
            break
    t_in, t_img = page.evaluate("() => [window.__wbLatency.input, window.__wbLatency.loads.at(-1)]")
    assert t_in is not None, f"{what}: no {event} event reached the page"
    return t_img - t_in


def _sliders(page, css):
    """``[(label, handle index, handle locator)]`` of every slider handle of the explorer."""
    explorer = page.locator(css)
    out = []
    sliders = explorer.locator(".widget-slider")
    for i in range(sliders.count()):
        s = sliders.nth(i)
        label = s.locator(".widget-label").first.inner_text().strip()
        handles = s.locator(".noUi-handle")
        for h in range(handles.count()):
            out.append((label + (f" (handle {h + 1})" if handles.count() > 1 else ""), handles.nth(h)))
    return out


def _slider_latencies(page, css, label, handle, drags=DRAGS) -> dict:
    """Keyboard steps and drags of one slider handle.

    A drag moves the handle right by :data:`DRAG_PX` and back (the lower handle of the damping
    range stays well below the upper one); every slider starts at least that far from its maximum.
    """
    handle.scroll_into_view_if_needed()
    keys = []
    for k in range(KEY_STEPS):
        key = "ArrowRight" if k % 2 == 0 else "ArrowLeft"
        handle.focus()
        keys.append(_measure(page, css, "keydown", lambda: page.keyboard.press(key), f"{label}: {key}"))
    dragged = []
    for k in range(drags):
        box = handle.bounding_box()
        x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        dx = DRAG_PX * (1 if k % 2 == 0 else -1)

        def drag():
            page.mouse.move(x, y)
            page.mouse.down()
            page.mouse.move(x + dx / 2, y, steps=3)
            page.mouse.move(x + dx, y, steps=3)
            page.mouse.up()
        dragged.append(_measure(page, css, "mouseup", drag, f"{label}: drag {dx:+d} px", settle_ms=300))
    return {"key step": keys, "drag": dragged}


def _toggle_latencies(page, css, options, rounds=3) -> list:
    explorer = page.locator(css)
    times = []
    for _ in range(rounds):
        for text in options:
            button = explorer.locator(".widget-toggle-button", has_text=text)
            times.append(_measure(page, css, "click", button.click, f"toggle {text!r}"))
    return times


class _BusyCore:
    """One core kept busy (a pure-Python loop in a child process) while the block runs."""

    def __enter__(self):
        self.proc = subprocess.Popen([sys.executable, "-c", "while True: pass"], start_new_session=True)
        time.sleep(0.5)
        return self

    def __exit__(self, *exc):
        self.proc.kill()
        self.proc.wait(10)


def _row(notebook, control, move, load, times, goal):
    t = np.asarray(times, dtype=float)
    goal = goal * (2 if load == "one core busy" else 1)
    return {"notebook": notebook, "control": control, "move": move, "load": load, "n": t.size,
            "median": float(np.median(t)), "p95": float(np.percentile(t, 95)), "max": float(t.max()),
            "goal": goal}


def _table(rows) -> str:
    lines = ["| Notebook | Control | Move | Load | n | median (ms) | p95 (ms) | worst (ms) | goal p95 (ms) | met |",
             "| --- | --- | --- | --- | ---: | ---: | ---: | ---: | ---: | --- |"]
    for r in rows:
        lines.append(f"| {r['notebook']} | {r['control']} | {r['move']} | {r['load']} | {r['n']} | "
                     f"{r['median']:.0f} | {r['p95']:.0f} | {r['max']:.0f} | {r['goal']:.0f} | "
                     f"{'yes' if r['p95'] <= r['goal'] else 'no'} |")
    return "\n".join(lines)


_ROWS: list[dict] = []


def _free_motion(page, load):
    css = ".workbook-explorer-free-motion"
    for label, handle in _sliders(page, css):
        for move, times in _slider_latencies(page, css, label, handle).items():
            _ROWS.append(_row("01", label, move, load, times, GOALS_MS["01"]))


def _partI(page, load):
    css = ".workbook-explorer-partI"
    for label, handle in _sliders(page, css):
        for move, times in _slider_latencies(page, css, label, handle).items():
            _ROWS.append(_row("12", label, move, load, times, GOALS_MS["12"]))
    _ROWS.append(_row("12", "simulation (exact / sampled)", "click", load,
                      _toggle_latencies(page, css, ["sampled", "exact"]), GOALS_MS["12"]))


#: The re-designs measured, in order from the default (5 ms, nominal): each is a (T, design) not yet solved.
_REDESIGNS = (("design", "robust"), ("T", "2 ms"), ("design", "nominal"), ("T", "1 ms"), ("design", "robust"))

_PROGRESS_JS = """(css) => {
  const root = window.workbookPanel.node.querySelector(css);
  const s = window.__wbLatency;
  s.progress = null;
  const seen = () => { if (s.input !== null && s.progress === null) s.progress = performance.now(); };
  if (s.observer) s.observer.disconnect();
  s.observer = new MutationObserver(seen);
  for (const el of root.querySelectorAll('.widget-html-content, .progress-bar'))
    s.observer.observe(el, {attributes: true, childList: true, subtree: true, characterData: true});
}"""


def _partII(page, load):
    css = ".workbook-explorer-partII"
    for label, handle in _sliders(page, css):
        for move, times in _slider_latencies(page, css, label, handle).items():
            _ROWS.append(_row("13", label, move, load, times, GOALS_MS["13 error"]))
    explorer = page.locator(css)
    select = explorer.locator("select")
    for what, value in _REDESIGNS:
        _arm(page, css, "click")
        page.evaluate(_PROGRESS_JS, css)
        if what == "T":
            t = _measure(page, css, "change", lambda: select.select_option(label=value), f"T = {value}")
        else:
            button = explorer.locator(".widget-toggle-button", has_text=value)
            t = _measure(page, css, "click", button.click, f"design {value}")
        first = page.evaluate("() => window.__wbLatency.progress - window.__wbLatency.input")
        shown = select.evaluate("(s) => s.options[s.selectedIndex].text")
        design = explorer.locator(".widget-toggle-button.mod-active").inner_text().strip()
        status = explorer.inner_text()
        assert "t_min = " in status, f"no result shown after the re-design to {shown}, {design}: {status[:300]}"
        assert first < t, f"re-design to {shown}, {design}: no progress shown before the image ({first:.0f} ms)"
        _ROWS.append(_row("13", f"re-design T = {shown}, {design}", "first time", load, [t],
                          GOALS_MS["13 re-design"]))
        _ROWS.append(_row("13", f"re-design T = {shown}, {design}: first progress", "first time", load,
                          [first], GOALS_MS["13 error"]))


#: Per notebook: its name in the table, the explorer's CSS class and the goal of its sliders (ms).
_PLAYING = {"01_free_motion_phase_plane.ipynb": ("01", ".workbook-explorer-free-motion", GOALS_MS["01"]),
            "12_explorer_partI.ipynb": ("12", ".workbook-explorer-partI", GOALS_MS["12"]),
            "13_explorer_partII.ipynb": ("13", ".workbook-explorer-partII", GOALS_MS["13 error"])}


def _pause_clips(page) -> int:
    """Pause the animation of every 3-D clip of the notebook; the number paused.

    Headless Chromium here renders WebGL in software (no GPU): a playing clip keeps a core busy
    drawing frames, which a student's browser does on its GPU. Paused, the clip shows its frame.
    """
    paused = 0
    for frame in page.locator(".jp-OutputArea-output .workbook-meshcat iframe").all():
        content = frame.element_handle().content_frame()
        content.wait_for_function("() => window.viewer && viewer.animator", timeout=60_000)
        content.evaluate("() => viewer.animator.pause()")
        paused += 1
    return paused


def _run(page, notebook, body, load):
    try:
        _run_notebook(page, notebook)
        state = _wait_until_run(page)
        assert not state["errors"], f"{notebook}: error outputs {state['errors']}"
        page.wait_for_timeout(1000)
        name, css, goal = _PLAYING[notebook]
        label, handle = _sliders(page, css)[0]
        playing = _slider_latencies(page, css, label, handle, drags=0)["key step"]
        if _pause_clips(page):
            _ROWS.append(_row(name, f"{label}, 3-D clips playing", "key step", load, playing, goal))
        body(page, load)
    finally:
        _close_notebook(page)


@pytest.mark.parametrize("load", ["idle", "one core busy"])
@pytest.mark.parametrize("notebook, body", [("01_free_motion_phase_plane.ipynb", _free_motion),
                                            ("12_explorer_partI.ipynb", _partI),
                                            ("13_explorer_partII.ipynb", _partII)], ids=["01", "12", "13"])
def test_every_control_updates_the_image_and_its_latency_is_recorded(page, notebook, body, load):
    """Every move of every control changes the image; the latency of each is recorded."""
    if load == "idle":
        _run(page, notebook, body, load)
    else:
        with _BusyCore():
            _run(page, notebook, body, load)
    table = _table(_ROWS)
    print("\n" + table)
    out = os.environ.get("WORKBOOK_LATENCY_TABLE")
    if out:
        Path(out).write_text(table + "\n", encoding="utf-8")
