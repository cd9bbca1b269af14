"""The checks of what a student sees (``notebook_checks``), tested on outputs made here.

The notebooks themselves are executed by nbval (every cell checked by the
hook in ``conftest.py``) and in JupyterLab by ``test_browser.py``; this
file makes sure the checks catch what they must: a figure shown as text, a
drawing cell without an image, a broken PNG, an error, a traceback on
stderr, and that every notebook has its expected counts.

Also here: the live display of clips (one meshcat server per scene, so two
clips of a notebook show their own scenes and stay up after "Run All").
"""
from __future__ import annotations

import base64
import io
import re
import time

import pytest

from notebook_checks import EXPECTED_CLIPS, EXPECTED_IMAGES, NOTEBOOKS, check_cell, draws, expected_images


def _png() -> str:
    import matplotlib.figure
    fig = matplotlib.figure.Figure(figsize=(1, 1))
    fig.add_subplot().plot([0, 1])
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return base64.b64encode(buf.getvalue()).decode()


def _display(data):
    return {"output_type": "display_data", "data": data, "metadata": {}}


def test_every_notebook_is_checked():
    names = {p.stem for p in NOTEBOOKS}
    assert names == set(EXPECTED_IMAGES), (f"notebooks without an expected image count (add each to "
                                           f"EXPECTED_IMAGES with the count its run reports): "
                                           f"{sorted(names - set(EXPECTED_IMAGES))}; stale entries: "
                                           f"{sorted(set(EXPECTED_IMAGES) - names)}")
    assert set(EXPECTED_CLIPS) <= names
    for path in NOTEBOOKS:                    # a notebook that draws expects at least one image
        assert (expected_images(path) > 0) == (path.stem != "00_start_here"), path.stem


@pytest.mark.parametrize("source", ["fig1_free_motion(D=20)", "plt.plot(t, x)", "ax.plot(t, x)",
                                    "explorer.figure", "interact(show, D=(1, 80))", "explorer",
                                    "plot_phase(r)"])
def test_drawing_cells_are_recognised(source):
    assert draws(source)
    assert not draws("# plt.plot(t, x)\nprint(1)")
    assert not draws("%matplotlib inline")


def test_a_drawing_cell_with_a_png_passes():
    rep = check_cell("plt.plot([0, 1])", [_display({"image/png": _png(), "text/plain": "<Figure>"})])
    assert rep == {"images": 1, "clips": 0, "widgets": 0, "problems": []}


@pytest.mark.parametrize("outputs, needle", [
    ([], "draws but shows no image"),
    ([{"output_type": "execute_result", "data": {"text/plain": "<Figure size 640x480 with 1 Axes>"},
       "metadata": {}, "execution_count": 1}], "a figure shown as text"),
    ([_display({"text/plain": "[<matplotlib.lines.Line2D at 0x7f>]"})], "a figure shown as text"),
    ([_display({"image/png": base64.b64encode(b"not a png").decode()})], "not a PNG"),
    ([{"output_type": "error", "ename": "ValueError", "evalue": "bad", "traceback": []}], "ValueError: bad"),
    ([{"output_type": "stream", "name": "stderr", "text": "Traceback (most recent call last):\n ..."}],
     "traceback on stderr"),
])
def test_what_a_student_must_not_see_fails(outputs, needle):
    rep = check_cell("plt.plot([0, 1])", outputs)
    assert any(needle in p for p in rep["problems"]), rep


def test_widget_cells_need_their_images_in_the_browser_only():
    widget = [_display({"application/vnd.jupyter.widget-view+json": {"model_id": "abc", "version_major": 2,
                                                                    "version_minor": 0}})]
    assert check_cell("explorer", widget)["problems"] == []                  # nbval: images not recorded
    assert check_cell("explorer", widget, dom_images=1)["problems"] == []     # browser: one rendered
    assert "draws but shows no image" in check_cell("explorer", widget, dom_images=0)["problems"][0]


def test_a_trailing_semicolon_hides_the_last_result():
    legend = [{"output_type": "execute_result", "data": {"text/plain": "<matplotlib.legend.Legend at 0x7f>"},
               "metadata": {}, "execution_count": 3}, _display({"image/png": _png()})]
    assert check_cell("ax.plot([0, 1])\nax.legend();", legend)["problems"] == []
    assert "a figure shown as text" in check_cell("ax.plot([0, 1])\nax.legend()", legend)["problems"][0]


def test_expected_errors_and_clips_are_counted():
    err = [{"output_type": "error", "ename": "ParameterError", "evalue": "x", "traceback": []}]
    assert check_cell("# NBVAL_RAISES_EXCEPTION\nf(-1)", err)["problems"] == []
    clip = [_display({"text/html": '<div class="workbook-meshcat"><iframe></iframe></div>'})]
    assert check_cell("show(clip)", clip)["clips"] == 1


@pytest.mark.slow
def test_live_clips_each_show_their_own_scene(monkeypatch):
    """Live mode: one scene per distinct clip, reused for the same clip, all in one server process.

    Each scene's own page (meshcat's ``static_html`` of what it holds)
    carries the animation of its clip and not that of the other one.
    """
    import base64
    import umsgpack
    from workbook.viz import partI_clip, server_processes, show
    from workbook.viz.scenes.clips import live_servers, stop_live_clips
    monkeypatch.setenv("WORKBOOK_ANIMATION_MODE", "live")
    ideal, sampled = partI_clip("ideal"), partI_clip("sampled")
    try:
        urls = [re.search(r'src="([^"]+)"', show(c).data).group(1) for c in (ideal, sampled)]
        assert urls[0] != urls[1] and all(u.startswith("http://127.0.0.1:") for u in urls)
        again = re.search(r'src="([^"]+)"', show(partI_clip("ideal")).data).group(1)
        assert again == urls[0]                       # the same scene, built again: same server
        servers = live_servers()
        assert len(servers) == 2
        for clip, other in ((ideal, sampled), (sampled, ideal)):
            page = servers[clip.recorder.fingerprint()].static_html()
            anim = [low for low in clip.recorder.ordered() if low["type"] == "set_animation"]
            theirs = [low for low in other.recorder.ordered() if low["type"] == "set_animation"]
            assert base64.b64encode(umsgpack.packb(anim[0])).decode() in page
            assert base64.b64encode(umsgpack.packb(theirs[0])).decode() not in page
        pids = [s.pid for s in servers.values()]
        assert len(set(pids)) == 1 and set(pids) <= set(server_processes())   # one process for both
    finally:
        stop_live_clips()
    deadline = time.time() + 10
    while set(pids) & set(server_processes()) and time.time() < deadline:
        time.sleep(0.2)
    assert not set(pids) & set(server_processes()), "live clip servers left running"
