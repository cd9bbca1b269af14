"""meshcat ownership: server lifecycle (127.0.0.1, reuse, shutdown), scenes, modes, static clips."""
import base64
import os
import re
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
import umsgpack

import workbook.viz as animate
from workbook.viz.scenes import meshcat_server
from workbook.partI import numerical_example
from workbook.partI import SampledImpulseController, simulate_ideal
from workbook.core import simulate_sampled


def _listening(pid: int) -> list[str]:
    """Local addresses on which ``pid`` listens (TCP, from /proc)."""
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            target = os.readlink(fd)
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    out = []
    for table in ("tcp", "tcp6"):
        for line in Path(f"/proc/net/{table}").read_text().splitlines()[1:]:
            f = line.split()
            if f[3] == "0A" and f[9] in inodes:  # LISTEN
                out.append(f[1])
    return out


def _gone(pid: int, timeout: float = 10.0) -> bool:
    deadline = time.time() + timeout
    while time.time() < deadline:
        if pid not in animate.server_processes():
            return True
        time.sleep(0.1)
    return False


@pytest.fixture(scope="module")
def example_results():
    ex = numerical_example()
    return [simulate_ideal(ex.plant, ex.law(a, "ideal"), ex.x0, ex.t_final) for a in ex.alphas]


def test_display_mode_argument_env_and_errors(monkeypatch):
    monkeypatch.delenv(animate.ENV_VAR, raising=False)
    monkeypatch.delenv("CI", raising=False)
    assert animate.display_mode() == "static"          # the default everywhere (hub, Binder, Colab)
    from workbook.viz.scenes.clips import display_choice
    assert "default" in display_choice()[1]
    monkeypatch.setenv(animate.ENV_VAR, "live")
    assert animate.display_mode() == "live" and animate.ENV_VAR in display_choice()[1]
    monkeypatch.setenv(animate.ENV_VAR, "static")
    assert animate.display_mode() == "static"
    assert animate.display_mode("live") == "live"  # the argument wins
    monkeypatch.setenv(animate.ENV_VAR, "iframe")
    with pytest.raises(ValueError, match=animate.ENV_VAR):
        animate.display_mode()
    with pytest.raises(ValueError, match="mode must be one of"):
        animate.display_mode("video")


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="needs Linux /proc")
def test_server_binds_localhost_only_is_reused_and_stopped():
    try:
        server = animate.get_server()
        assert animate.get_server() is server  # one per kernel
        pid = server.pid
        assert pid in animate.server_processes()
        addrs = _listening(pid)
        assert len(addrs) >= 2, addrs  # ZeroMQ and web server
        assert all(a.startswith("0100007F:") for a in addrs), addrs  # 127.0.0.1 only
        assert server.web_url.startswith("http://127.0.0.1:")
    finally:
        animate.shutdown_server()
    assert _gone(pid)


@pytest.mark.slow
def test_context_manager_kills_server_and_live_matches_static(example_results):
    clip = animate.partI_scene(example_results, ["a", "b"], slowdown=2.0)
    with animate.MeshcatServer() as server:
        pid = server.pid
        vis = server.visualizer()
        clip.recorder.replay(vis.window)
        served = server.static_html()
    assert _gone(pid)
    # the server's own static page holds the same scene as our recorded page
    ours = clip.html()
    for low in clip.recorder.ordered()[:5]:
        assert low["type"] in ("set_object", "set_property", "set_transform", "set_animation")
    assert "MeshCat.Viewer" in served and "MeshCat.Viewer" in ours
    # same scene, up to the server's per-node bookkeeping (it replays one state per node)
    n_served, n_ours = served.count("handle_command_bytearray"), len(clip.recorder.ordered())
    assert abs(n_served - n_ours) <= 0.05 * n_ours, (n_served, n_ours)


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="needs Linux /proc")
def test_scenes_share_one_process_and_each_page_holds_its_own_objects():
    """Two scenes of one server: two pages on 127.0.0.1, each with its own object only, one process."""
    geometry = meshcat_server.import_meshcat().geometry
    with animate.MeshcatServer() as server:
        other = server.scene()
        assert other.pid == server.pid and other.web_url != server.web_url
        assert other.web_url.startswith("http://127.0.0.1:")
        server.visualizer()["box"].set_object(geometry.Box([1, 2, 3]))
        other.visualizer()["ball"].set_object(geometry.Sphere(0.5))
        first, second = server.static_html(), other.static_html()
        addrs = _listening(server.pid)
        assert len(addrs) >= 4 and all(a.startswith("0100007F:") for a in addrs), addrs  # 2 scenes x (ZeroMQ, web)
        # the process holds meshcat's bridge only: numpy (imported by the package and by meshcat's
        # __init__) is not loaded, no numpy extension module is mapped
        assert "numpy" not in Path(f"/proc/{server.pid}/maps").read_text()
        pid = server.pid
    assert not other.running and _gone(pid)
    with pytest.raises(RuntimeError, match="stopped"):
        other.visualizer()
    # the static pages carry each scene's commands as base64 msgpack: decode and compare the geometry
    def objects(page):
        blobs = re.findall(r'data:application/octet-binary;base64,([A-Za-z0-9+/=]+)', page)
        cmds = [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]
        return sorted(c["path"] for c in cmds if c["type"] == "set_object")

    assert objects(first) == ["/meshcat/box"] and objects(second) == ["/meshcat/ball"]


@pytest.mark.slow
@pytest.mark.parametrize("how", ["atexit", "sigkill"])
def test_server_dies_with_its_kernel(tmp_path, how):
    """No orphan: at normal exit (atexit) and when the kernel is killed (parent watch)."""
    code = textwrap.dedent(f"""
        import os, signal, sys, time
        from workbook.viz import get_server
        s = get_server()
        print(s.pid, flush=True)
        if {how!r} == "sigkill":
            os.kill(os.getpid(), signal.SIGKILL)
    """)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    pid = int(proc.stdout.split()[0])
    assert _gone(pid, timeout=10.0), f"meshcat server {pid} outlived its kernel ({how})"


def test_static_show_starts_no_server(monkeypatch, example_results):
    monkeypatch.setenv(animate.ENV_VAR, "static")
    before = set(animate.server_processes())
    out = animate.show(animate.partI_scene(example_results[:1], ["x"], slowdown=1.0))
    assert "srcdoc=" in out.data and "MeshCat.Viewer" in out.data
    assert set(animate.server_processes()) == before
    with pytest.raises(ValueError, match="height"):
        animate.show(animate.partI_scene(example_results[:1]), height=5)
    with pytest.raises(ValueError, match="clip"):
        animate.show("not a clip")


def test_scene_from_sampled_result_and_bad_input(example_results):
    ex = numerical_example()
    r = simulate_sampled(ex.plant, SampledImpulseController(ex.law(0.9), ex.dt), ex.x0, 0.2, ex.dt)
    clip = animate.partI_scene([r], ["sampled"], slowdown=20.0)
    assert clip.duration > 1.0 and clip.recorder.ordered()[-1]["type"] == "set_animation"
    with pytest.raises(ValueError, match="results"):
        animate.partI_scene([])
    with pytest.raises(ValueError, match="labels"):
        animate.partI_scene(example_results, ["only one"])
    with pytest.raises(ValueError, match="t_end"):
        animate.partI_scene(example_results, t_end=5.0)
    with pytest.raises(ValueError, match="fps"):
        animate.partI_scene(example_results, fps=1000)
    with pytest.raises(TypeError, match="results must be simulation results"):
        animate.partI_scene([object()])


@pytest.mark.slow
def test_export_every_clip(tmp_path):
    paths = animate.export_clips(tmp_path, verbose=False)
    assert [p.stem for p in paths] == list(animate.CLIPS)
    for p in paths:
        text = p.read_text(encoding="utf-8")
        assert text.startswith("<!DOCTYPE html>") and "workbookCommands" in text
        assert "http://" not in text.split("<script>")[0]  # self-contained: no external resources
    with pytest.raises(ValueError, match="names"):
        animate.export_clips(tmp_path, names=["nope"])


def test_no_meshcat_server_left():
    """Run last in this module: no meshcat server is left on this machine."""
    animate.shutdown_server()
    deadline = time.time() + 10
    while animate.server_processes() and time.time() < deadline:
        time.sleep(0.2)
    assert animate.server_processes() == [], "meshcat servers still running"
