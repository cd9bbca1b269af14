"""3-D animations with meshcat: one owner of the server, scenes, static HTML.

Everything the workbook does with meshcat goes through this module.

Display modes
-------------
``"live"``
    The scene is sent to a meshcat server running next to the kernel and the
    notebook shows the server's page in an iframe. Good on a classroom
    machine where the browser runs on the same computer as the kernel.
``"static"``
    The scene, with its animation, is recorded into one self-contained HTML
    page (the meshcat viewer script is embedded) and shown inline. No server
    is started; the page works offline and where iframes to a server on the
    kernel's machine cannot be reached (Colab, Binder, JupyterHub), and it
    survives in the saved notebook and in the HTML book.

The mode is the ``mode`` argument of :func:`show`, else the environment
variable ``WORKBOOK_ANIMATION_MODE`` (``live`` or ``static``), else
``"static"`` when ``CI`` is set, else ``"live"``. An unknown value raises
:class:`ValueError`; a live server that cannot start raises
:class:`RuntimeError`. There is no silent fallback from one mode to the other.

Server lifecycle
----------------
:func:`get_server` starts at most one :class:`MeshcatServer` per Python
process (kernel) and reuses it. The server is a subprocess bound to
``127.0.0.1`` only (its ZeroMQ socket and its web server, on free ports). It
is stopped by :meth:`MeshcatServer.stop`, by leaving a ``with`` block, by
:func:`shutdown_server`, at interpreter exit (``atexit``), and, if the kernel
dies without running any of these, by the server itself: it polls its parent
process and exits when the parent is gone. Stopping kills the subprocess
(meshcat's own ``Visualizer.close()`` raises ``AttributeError`` in 0.3.2).

Scenes
------
Scene functions take result objects of the simulators and return a
:class:`Clip` (the recorded meshcat commands); they never simulate.
:func:`partI_scene` animates :class:`workbook.impulse.HybridResult` or
:class:`workbook.simulate.SampledResult` runs side by side,
:func:`partII_scene` exact stick-slip simulations of the two-mass system,
:func:`linear_axis_scene` runs of the virtual linear axis (backlash);
:func:`partI_clip` and the other ``*_clip`` functions build the default
clips of the notebooks (they run the documented simulations, then call the
scene). :func:`export_clips` writes every clip as an ``.html`` file
(``python -m workbook animations --out DIR``).
"""
from __future__ import annotations

import atexit
import base64
import contextlib
import html as _html
import io
import math
import os
import socket
import subprocess
import sys
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._checks import check_names, check_positive
from .figures import COLORS

__all__ = [
    "ENV_VAR", "MODES", "display_mode", "MeshcatServer", "get_server", "shutdown_server",
    "server_processes", "Recorder", "Clip", "show", "partI_scene", "partI_clip",
    "partII_scene", "partII_clip", "linear_axis_scene", "linear_axis_clip", "CLIPS", "export_clips",
]

#: Environment variable that selects the display mode.
ENV_VAR = "WORKBOOK_ANIMATION_MODE"
#: The display modes.
MODES = ("live", "static")
#: Marker on the command line of the server subprocess (used to find it).
_SERVER_MARKER = "--workbook-meshcat-server"


def display_mode(mode: str | None = None) -> str:
    """The display mode to use: ``mode``, else ``$WORKBOOK_ANIMATION_MODE``, else a default.

    Parameters
    ----------
    mode : {"live", "static"} or None
        Explicit choice; ``None`` reads the environment variable. Without it
        the default is ``"static"`` when the variable ``CI`` is set (tests, CI)
        and ``"live"`` otherwise.

    Returns
    -------
    str
        ``"live"`` or ``"static"``.

    Raises
    ------
    ValueError
        If ``mode`` or the environment variable holds anything else.
    """
    if mode is None:
        env = os.environ.get(ENV_VAR, "").strip().lower()
        if env:
            if env not in MODES:
                raise ValueError(f"environment variable {ENV_VAR} must be one of {MODES}, got {env!r}")
            return env
        return "static" if os.environ.get("CI", "").strip().lower() not in ("", "0", "false") else "live"
    if not isinstance(mode, str) or mode.strip().lower() not in MODES:
        raise ValueError(f"mode must be one of {MODES} or None, got {mode!r}")
    return mode.strip().lower()


def _import_meshcat():
    """Import meshcat with pyzmq's DeprecationWarnings silenced (they are errors under -W error)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        import meshcat  # noqa: F401
        import meshcat.animation
        import meshcat.geometry
        import meshcat.transformations
        import meshcat.visualizer
    return meshcat


# --------------------------------------------------------------------------
# Server lifecycle
# --------------------------------------------------------------------------

def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _serve(zmq_port: int, web_port: int, parent_pid: int) -> None:
    """Body of the server subprocess: meshcat's bridge, bound to 127.0.0.1 only.

    meshcat 0.3.2 binds its ZeroMQ socket to the given host but lets the web
    server listen on every interface; here ``listen`` is forced to 127.0.0.1.
    The process exits when its parent (the kernel) is gone.
    """
    warnings.simplefilter("ignore", DeprecationWarning)
    import tornado.ioloop
    import tornado.web

    original = tornado.web.Application.listen

    def listen_local(self, port, address=None, **kw):
        return original(self, port, address="127.0.0.1", **kw)

    tornado.web.Application.listen = listen_local
    from meshcat.servers.zmqserver import ZMQWebSocketBridge
    bridge = ZMQWebSocketBridge(zmq_url=f"tcp://127.0.0.1:{zmq_port}", host="127.0.0.1",
                                port=web_port)
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)

    def watch_parent():
        if os.getppid() != parent_pid:
            tornado.ioloop.IOLoop.current().stop()

    tornado.ioloop.PeriodicCallback(watch_parent, 500).start()
    bridge.run()


class MeshcatServer:
    """A meshcat server subprocess bound to 127.0.0.1, with guaranteed shutdown.

    Use :func:`get_server` for the one shared server of a kernel; create a
    ``MeshcatServer`` directly (as a context manager) for a private one.

    Parameters
    ----------
    timeout : float
        Seconds to wait for the server to report its addresses, > 0.

    Examples
    --------
    >>> with MeshcatServer() as server:          # doctest: +SKIP
    ...     vis = server.visualizer()
    """

    def __init__(self, timeout: float = 20.0):
        self.timeout = check_positive(timeout, "timeout")
        self.proc: subprocess.Popen | None = None
        self.zmq_url = self.web_url = None
        self._vis = None

    # -- lifecycle
    def start(self) -> "MeshcatServer":
        """Start the subprocess (no-op if running); raise RuntimeError if it fails."""
        if self.running:
            return self
        code = ("import sys; from workbook.animate import _serve; "
                "_serve(int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]))")
        zmq_port, web_port = _free_port(), _free_port()
        env = dict(os.environ, PYTHONWARNINGS="ignore::DeprecationWarning")
        self.proc = subprocess.Popen(
            [sys.executable, "-u", "-c", code, _SERVER_MARKER, str(zmq_port), str(web_port),
             str(os.getpid())],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, start_new_session=True)
        atexit.register(self.stop)
        urls = {}
        deadline = time.monotonic() + self.timeout
        while len(urls) < 2:
            line = self.proc.stdout.readline().decode("utf-8", "replace").strip()
            if "=" in line and line.split("=", 1)[0] in ("zmq_url", "web_url"):
                key, val = line.split("=", 1)
                urls[key] = val
            elif self.proc.poll() is not None or time.monotonic() > deadline:
                err = self.proc.stderr.read().decode("utf-8", "replace") if self.proc.poll() is not None else ""
                self.stop()
                raise RuntimeError("the meshcat server did not start (set "
                                   f"{ENV_VAR}=static to use recorded animations): {err[-2000:]}")
        self.zmq_url, self.web_url = urls["zmq_url"], urls["web_url"]
        return self

    @property
    def running(self) -> bool:
        """True while the subprocess is alive."""
        return self.proc is not None and self.proc.poll() is None

    @property
    def pid(self) -> int | None:
        """Process id of the server subprocess (None if never started)."""
        return None if self.proc is None else self.proc.pid

    def stop(self, timeout: float = 5.0) -> None:
        """Kill the server subprocess and wait for it; safe to call repeatedly."""
        proc, self.proc = self.proc, None
        self._vis = None
        if proc is None:
            return
        with contextlib.suppress(Exception):
            atexit.unregister(self.stop)
        if proc.poll() is None:
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(proc.pid, 9)
            with contextlib.suppress(ProcessLookupError):
                proc.kill()
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(timeout)
        for stream in (proc.stdout, proc.stderr):
            with contextlib.suppress(Exception):
                stream.close()

    def __enter__(self) -> "MeshcatServer":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    # -- use
    def visualizer(self):
        """A ``meshcat.Visualizer`` connected to this server (started if needed)."""
        self.start()
        if self._vis is None:
            mc = _import_meshcat()
            with contextlib.redirect_stdout(io.StringIO()):  # it prints its URL
                window = mc.visualizer.ViewerWindow(zmq_url=self.zmq_url, start_server=False,
                                                    server_args=[])
            self._vis = mc.visualizer.Visualizer(window=window)
        return self._vis

    def static_html(self) -> str:
        """The server's own static page of its current scene (meshcat's ``static_html``)."""
        return self.visualizer().static_html()

    def __repr__(self):
        state = f"running, pid {self.pid}, {self.web_url}" if self.running else "stopped"
        return f"<MeshcatServer {state}>"


_SERVER: MeshcatServer | None = None


def get_server() -> MeshcatServer:
    """The kernel's shared meshcat server, started on first use and reused after."""
    global _SERVER
    if _SERVER is None or not _SERVER.running:
        _SERVER = MeshcatServer().start()
    return _SERVER


def shutdown_server() -> None:
    """Stop the kernel's shared server if one is running (also done at exit)."""
    global _SERVER
    if _SERVER is not None:
        _SERVER.stop()
    _SERVER = None


atexit.register(shutdown_server)


def server_processes() -> list[int]:
    """Process ids of every workbook meshcat server and every plain meshcat server on this machine.

    Reads ``/proc`` (Linux); returns an empty list where it is unavailable.
    """
    pids = []
    proc = Path("/proc")
    if not proc.is_dir():
        return pids
    for d in proc.iterdir():
        if not d.name.isdigit():
            continue
        try:
            cmd = (d / "cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if _SERVER_MARKER.encode() in cmd or b"meshcat.servers.zmqserver" in cmd:
            with contextlib.suppress(OSError):
                if (d / "stat").read_text().split(")")[-1].split()[0] == "Z":
                    continue  # a zombie is already dead
            pids.append(int(d.name))
    return pids


# --------------------------------------------------------------------------
# Recording and static HTML
# --------------------------------------------------------------------------

class Recorder:
    """Stand-in for meshcat's ``ViewerWindow`` that records commands instead of sending them.

    A ``meshcat.Visualizer(window=Recorder())`` builds a scene without a
    server. The recorded, lowered commands can be replayed to a live server
    (:meth:`replay`) or packed into a self-contained page (:meth:`static_html`).
    Like meshcat's server, a later ``set_object`` on a path replaces the
    earlier one and ``delete`` removes a sub-tree.
    """

    def __init__(self):
        self.commands: list[tuple[tuple, object, dict]] = []  # (path, command, lowered)

    def send(self, command) -> None:
        """Record one meshcat command (the ``ViewerWindow.send`` interface)."""
        low = command.lower()
        path = tuple(p for p in low["path"].split("/") if p)
        if low["type"] == "delete":
            n = len(path)
            self.commands = [c for c in self.commands if c[0][:n] != path]
            return
        if low["type"] == "set_object":
            self.commands = [c for c in self.commands
                             if not (c[0] == path and c[2]["type"] in ("set_object", "set_property"))]
        self.commands.append((path, command, low))

    def ordered(self) -> list:
        """Lowered commands in play order: objects, properties, transforms, then animations."""
        rank = {"set_object": 0, "set_property": 1, "set_transform": 2, "set_animation": 3}
        return [c[2] for c in sorted(self.commands, key=lambda c: rank[c[2]["type"]])]

    def replay(self, window) -> None:
        """Send the recorded commands to a real ``ViewerWindow`` (live server)."""
        rank = {"set_object": 0, "set_property": 1, "set_transform": 2, "set_animation": 3}
        for _, cmd, low in sorted(self.commands, key=lambda c: rank[c[2]["type"]]):
            window.send(cmd)

    def static_html(self, title: str = "workbook animation") -> str:
        """A self-contained HTML page with the meshcat viewer and the recorded scene."""
        mc = _import_meshcat()
        import umsgpack
        js = (Path(mc.__file__).parent / "viewer" / "dist" / "main.min.js").read_text(encoding="utf-8")
        blobs = ",\n".join('"' + base64.b64encode(umsgpack.packb(low)).decode("ascii") + '"'
                           for low in self.ordered())
        return _PAGE.format(title=_html.escape(title), js=js, blobs=blobs)


# The commands are decoded synchronously, in order (no fetch of data URLs,
# whose promises may resolve in any order).
_PAGE = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{title}</title>
<style>body {{ margin: 0; }} #meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}</style>
</head>
<body>
<div id="meshcat-pane"></div>
<script>
{js}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
var workbookCommands = [
{blobs}
];
workbookCommands.forEach(function (b64) {{
  var raw = atob(b64), bytes = new Uint8Array(raw.length);
  for (var i = 0; i < raw.length; i++) {{ bytes[i] = raw.charCodeAt(i); }}
  viewer.handle_command_bytearray(bytes);
}});
</script>
</body>
</html>
"""


@dataclass
class Clip:
    """A recorded meshcat scene with its animation.

    Attributes
    ----------
    name : str
        File stem used by :func:`export_clips`.
    title : str
        One-line description (page title, caption).
    recorder : Recorder
        The recorded commands.
    duration : float
        Playing time of the animation (s).
    """

    name: str
    title: str
    recorder: Recorder = field(repr=False)
    duration: float = 0.0

    def html(self) -> str:
        """The self-contained static HTML page of the clip."""
        return self.recorder.static_html(self.title)

    def save(self, path) -> Path:
        """Write :meth:`html` to ``path``; return the path."""
        path = Path(path)
        path.write_text(self.html(), encoding="utf-8")
        return path

    def _repr_html_(self) -> str:
        return _iframe_srcdoc(self.html(), 420, self.title)


def _iframe_srcdoc(page: str, height: int, title: str) -> str:
    doc = page.replace("&", "&amp;").replace('"', "&quot;")
    return (f'<div class="workbook-meshcat" style="width:100%;height:{height}px;resize:both;overflow:hidden">'
            f'<iframe title="{_html.escape(title)}" srcdoc="{doc}" '
            f'style="width:100%;height:100%;border:none"></iframe></div>'
            f'<p style="font-size:smaller">{_html.escape(title)} (drag to rotate, scroll to zoom; '
            'Open Controls &gt; Animations to replay)</p>')


def show(clip: Clip, mode: str | None = None, height: int = 420):
    """Display a clip in a notebook, live or static (see :func:`display_mode`).

    Parameters
    ----------
    clip : Clip
    mode : {"live", "static"} or None
        ``None``: from ``$WORKBOOK_ANIMATION_MODE`` (see :func:`display_mode`).
    height : int
        Height of the view in pixels, 100 to 2000.

    Returns
    -------
    IPython.display.HTML
        Static: an iframe holding the self-contained page. Live: the shared
        server's page in an iframe (the scene is replayed to the server).
    """
    from IPython.display import HTML
    if not isinstance(clip, Clip):
        raise ValueError(f"clip must be a Clip, got {type(clip).__name__}")
    if isinstance(height, bool) or not isinstance(height, int) or not 100 <= height <= 2000:
        raise ValueError(f"height must be an integer in [100, 2000] pixels, got {height!r}")
    if display_mode(mode) == "static":
        return HTML(_iframe_srcdoc(clip.html(), height, clip.title))
    vis = get_server().visualizer()
    vis.delete()
    clip.recorder.replay(vis.window)
    return HTML(f'<div style="width:100%;height:{height}px;resize:both;overflow:hidden">'
                f'<iframe src="{vis.url()}" style="width:100%;height:100%;border:none"></iframe></div>'
                f'<p style="font-size:smaller">{_html.escape(clip.title)} (live: {vis.url()})</p>')


# --------------------------------------------------------------------------
# Scene helpers
# --------------------------------------------------------------------------

def _hex(color: str) -> int:
    return int(color.lstrip("#"), 16)


#: Colours of the lanes of a scene, in order.
_LANE_COLORS = (COLORS["main"], COLORS["second"], COLORS["third"], COLORS["muted"])
#: Rotation by 90 deg about z: meshcat's cylinders (axis y) lie along x.
_TURN_Y_TO_X = np.array([[0.0, -1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])


def _translation(x=0.0, y=0.0, z=0.0) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def _label_texture(mc, text: str, color: str = "#000000"):
    """A PNG texture with ``text`` (rendered by matplotlib, no fonts needed in the browser)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(figsize=(4, 1), dpi=96)
    FigureCanvasAgg(fig)
    fig.text(0.5, 0.5, text, ha="center", va="center", fontsize=30, color=color)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", facecolor="white")
    return mc.geometry.ImageTexture(image=mc.geometry.PngImage(buf.getvalue()))


def _label(mc, vis, text: str, x: float, y: float, z: float, width: float = 2.0, color="#000000"):
    mat = mc.geometry.MeshBasicMaterial(map=_label_texture(mc, text, color))
    vis.set_object(mc.geometry.Box([width, 0.02, width / 4]), mat)
    vis.set_transform(_translation(x, y, z))


def _setup_view(vis, camera_position):
    vis["/Grid"].set_property("visible", False)
    vis["/Axes"].set_property("visible", False)
    vis["/Background"].set_property("top_color", [1.0, 1.0, 1.0])
    vis["/Background"].set_property("bottom_color", [0.92, 0.94, 0.97])
    # the camera's frame is y-up (rotated +90 deg about x): world (x, y, z) -> (x, z, -y)
    x, y, z = camera_position
    vis["/Cameras/default/rotated/<object>"].set_property("position", [float(x), float(z), float(-y)])


def _segment_material(mc, color: str, width: float = 2.0):
    return mc.geometry.LineBasicMaterial(color=_hex(color), linewidth=width)


def _polyline(mc, vis, pts: np.ndarray, color: str, width: float = 2.0):
    """A line through ``pts`` (shape (3, n))."""
    vis.set_object(mc.geometry.Line(mc.geometry.PointsGeometry(np.asarray(pts, dtype=np.float32)),
                                    _segment_material(mc, color, width)))


def _show_at(anim, vis_path, frame_on: int, frame_off: int | None, last: int):
    """Animate ``visible``: hidden before ``frame_on``, shown until ``frame_off``.

    Every track gets a key at ``last``: meshcat loops each object's clip over
    its own duration, so all clips must end at the same frame.
    """
    frame_off = last + 1 if frame_off is None else frame_off
    keys = {0: frame_on <= 0 < frame_off, last: frame_on <= last < frame_off}
    if 0 < frame_on <= last:
        keys[frame_on] = frame_on < frame_off
    if 0 < frame_off <= last:
        keys[frame_off] = False
    for f in sorted(keys):
        with anim.at_frame(vis_path, f) as fr:
            fr.set_property("visible", "boolean", bool(keys[f]))


# --------------------------------------------------------------------------
# Part I: mass on a rail, impulses, phase plane
# --------------------------------------------------------------------------

def _partI_path(result, t_end: float, n: int = 2000):
    """Dense (t, x, v) of a result up to ``t_end``, with both sides of every impulse jump."""
    from .impulse import HybridResult
    from .simulate import SampledResult
    if isinstance(result, HybridResult):
        t = np.union1d(np.linspace(0.0, t_end, n), result.seg_t[result.seg_t <= t_end])
        xv = result.evaluate(t)
        events = result.impulses
        pre = [(p.t, p.x, p.v_before) for p in events if p.t <= t_end]
        if pre:
            a = np.array(pre).T
            order = np.argsort(np.concatenate([t, a[0]]), kind="stable")
            t = np.concatenate([t, a[0]])[order]
            xv = np.concatenate([xv, a[1:]], axis=1)[:, order]
        return t, xv, events
    if isinstance(result, SampledResult):
        if result.x.shape[0] != 2:
            raise ValueError("result must come from a two-state plant (x, v) such as DampedMass")
        keep = result.t <= t_end + 1e-12
        return result.t[keep], result.x[:, keep], result.events
    raise ValueError(f"result must be a HybridResult or a SampledResult, got {type(result).__name__}")


def partI_scene(results, labels=None, t_end: float | None = None, slowdown: float = 8.0,
                fps: int = 30, name: str = "partI_rail", title: str | None = None) -> Clip:
    """Part I scene: masses on rails, impulses as arrows, phase points tracing their paths.

    One lane per result, side by side (front to back). In each lane a block
    slides on a rail (position ``x``, scaled); at the moment an impulse acts
    an arrow along the rail flashes (red: control (i) at ``x = 0``, purple:
    control (ii) at a stop; length grows with the weight) and a halo lights
    up around the block. Above the rail, in the same vertical plane, the
    phase point ``(x, v)`` moves and its path is drawn as it goes; its
    horizontal coordinate is the block's position.

    Parameters
    ----------
    results : sequence of HybridResult or SampledResult
        One to four results of :func:`workbook.impulse.simulate_ideal` or
        :func:`workbook.simulate.simulate_sampled` (a two-state plant).
    labels : sequence of str, optional
        Lane labels (default ``"run 1"``, ...).
    t_end : float, optional
        Simulated time shown (s), > 0; default: up to 0.1 s after the last
        impulse of any result, at most the simulated time.
    slowdown : float
        Playing time per simulated time, > 0 (8: 1 s simulated plays in 8 s).
    fps : int
        Frames per second of the animation, 5 to 60.
    name, title : str
        File stem and caption of the clip.

    Returns
    -------
    Clip
    """
    results = list(results) if isinstance(results, (list, tuple)) else [results]
    if not 1 <= len(results) <= 4:
        raise ValueError(f"results must hold 1 to 4 results, got {len(results)}")
    labels, slowdown = _scene_args(len(results), labels, slowdown, fps)
    from .impulse import HybridResult
    from .simulate import SampledResult
    for r in results:
        if not isinstance(r, (HybridResult, SampledResult)):
            raise ValueError(f"result must be a HybridResult or a SampledResult, got {type(r).__name__}")
    t_sim = min(float(r.t_final) if isinstance(r, HybridResult) else float(r.t[-1]) for r in results)
    if t_end is None:
        last = [e.t for r in results for e in (getattr(r, "impulses", None) or getattr(r, "events", []))]
        t_end = min(t_sim, (max(last) if last else t_sim) + 0.1)
    t_end = check_positive(t_end, "t_end")
    if t_end > t_sim + 1e-12:
        raise ValueError(f"t_end must be <= the simulated time {t_sim} s, got {t_end}")
    mc, rec, vis, anim, n_frames, t_frames = _new_recording(t_end, slowdown, fps)
    g = mc.geometry

    paths = [_partI_path(r, t_end) for r in results]
    x_max = max(float(np.max(np.abs(p[1][0]))) for p in paths) or 1.0
    v_max = max(float(np.max(np.abs(p[1][1]))) for p in paths) or 1.0
    sx = 3.5 / x_max       # scene units per metre
    sv = 2.0 / v_max       # scene units per m/s (phase plane height)
    z0 = 2.6               # height of the phase plane's v = 0 axis
    lane_gap = 2 * 3.5 + 2.5
    cxs = [(i - (len(results) - 1) / 2) * lane_gap for i in range(len(results))]
    _setup_view(vis, (0.0, -2.5 - 4.0 * len(results), 1.5))

    for k, ((t, xv, events), label, cx) in enumerate(zip(paths, labels, cxs)):
        lane = vis[f"lane{k}"]
        lane.set_transform(_translation(cx, 0.0, -1.4))
        y = 0.0
        col = _LANE_COLORS[k]
        # rail, target mark, block
        lane["rail"].set_object(g.Box([2 * sx * x_max + 1.0, 0.25, 0.08]),
                                g.MeshLambertMaterial(color=0x9a9a9a))
        lane["rail"].set_transform(_translation(0, y, -0.04))
        lane["target"].set_object(g.Box([0.04, 0.4, 0.1]), g.MeshLambertMaterial(color=0x000000))
        lane["target"].set_transform(_translation(0, y, 0.0))
        lane["block"].set_object(g.Box([0.5, 0.4, 0.35]), g.MeshLambertMaterial(color=_hex(col)))
        lane["halo"].set_object(g.Sphere(0.45), g.MeshBasicMaterial(color=0xffd700, transparent=True,
                                                                   opacity=0.45))
        # phase plane axes and label
        lane["phase/x_axis"].set_object(g.Line(g.PointsGeometry(np.array(
            [[-sx * x_max - 0.3, sx * x_max + 0.3], [y, y], [z0, z0]], dtype=np.float32)),
            _segment_material(mc, "#000000", 1)))
        lane["phase/v_axis"].set_object(g.Line(g.PointsGeometry(np.array(
            [[0, 0], [y, y], [z0 - 2.1, z0 + 2.1]], dtype=np.float32)),
            _segment_material(mc, "#000000", 1)))
        _label(mc, lane["label"], label, -sx * x_max + 0.6, y, z0 + 1.9, width=3.0, color=col)
        _label(mc, lane["label_x"], "x", sx * x_max + 0.7, y, z0, width=1.2)
        _label(mc, lane["label_v"], "v", 0.5, y, z0 + 2.2, width=1.2)
        lane["phase/point"].set_object(g.Sphere(0.09), g.MeshLambertMaterial(color=_hex(col)))
        # phase path revealed piece by piece (every `step` frames)
        step = max(1, n_frames // 80)
        for j, f0 in enumerate(range(0, n_frames, step)):
            f1 = min(f0 + step, n_frames)
            sel = (t >= t_frames[f0]) & (t <= t_frames[f1])
            if np.count_nonzero(sel) < 2:
                continue
            pts = np.vstack([sx * xv[0, sel], np.full(np.count_nonzero(sel), y), z0 + sv * xv[1, sel]])
            seg = lane[f"phase/path/{j:03d}"]
            _polyline(mc, seg, pts, col, 2.0)
            _show_at(anim, seg, f0 + 1, None, n_frames)
        # impulses: arrows along the rail and a halo, shown for a few frames
        flash = max(3, int(round(0.25 * fps)))
        halo_frames = []
        for j, e in enumerate(ev for ev in events if ev.t <= t_end):
            f_on = int(np.searchsorted(t_frames, e.t))
            c = COLORS["impulse_i"] if e.control == "i" else COLORS["impulse_ii"]
            length = min(3.0, 0.4 + 0.6 * math.sqrt(abs(e.weight) / v_max * 20))
            arrow = lane[f"impulses/{j:03d}"]
            sgn = 1.0 if e.weight > 0 else -1.0
            # a cylinder is built along y: rotate it onto the x axis
            rot = mc.transformations.rotation_matrix(-sgn * math.pi / 2, [0, 0, 1])
            arrow["shaft"].set_object(g.Cylinder(length, 0.06), g.MeshLambertMaterial(color=_hex(c)))
            arrow["shaft"].set_transform(_translation(sgn * length / 2, 0, 0) @ rot)
            arrow["head"].set_object(g.Cylinder(0.3, radiusTop=0.0, radiusBottom=0.16),
                                     g.MeshLambertMaterial(color=_hex(c)))
            arrow["head"].set_transform(_translation(sgn * (length + 0.15), 0, 0) @ rot)
            arrow.set_transform(_translation(sx * e.x, y, 0.45))
            _show_at(anim, arrow, f_on, f_on + flash, n_frames)
            halo_frames.append((f_on, f_on + flash))
        # block, halo and phase point follow the trajectory
        xf = np.interp(t_frames, t, xv[0])
        vf = np.interp(t_frames, t, xv[1])
        for f in range(n_frames + 1):
            with anim.at_frame(lane["block"], f) as fr:
                fr.set_transform(_translation(sx * xf[f], y, 0.2))
            with anim.at_frame(lane["halo"], f) as fr:
                fr.set_transform(_translation(sx * xf[f], y, 0.2))
            with anim.at_frame(lane["phase/point"], f) as fr:
                fr.set_transform(_translation(sx * xf[f], y, z0 + sv * vf[f]))
        on = np.zeros(n_frames + 2, dtype=bool)
        for a, b in halo_frames:
            on[a:b] = True
        _visibility_keyframes(anim, lane["halo"], on, n_frames)
    vis.set_animation(anim, play=True, repetitions=1000)
    title = title or ("Part I: mass on a rail under impulse-based feedback, phase plane above ("
                      + ", ".join(labels) + f"; {t_end:g} s simulated, played {slowdown:g}x slower)")
    return Clip(name, title, rec, n_frames / fps)


def _scene_args(n_results: int, labels, slowdown: float, fps: int):
    """Validated ``(labels, slowdown)`` of a scene with ``n_results`` lanes (1 to 4)."""
    labels = list(labels) if labels is not None else [f"run {i + 1}" for i in range(n_results)]
    if len(labels) != n_results:
        raise ValueError(f"labels must have one entry per result ({n_results}), got {len(labels)}")
    if isinstance(fps, bool) or not isinstance(fps, int) or not 5 <= fps <= 60:
        raise ValueError(f"fps must be an integer in [5, 60], got {fps!r}")
    return labels, check_positive(slowdown, "slowdown")


def _new_recording(t_end: float, slowdown: float, fps: int):
    """Meshcat module, a :class:`Recorder`, a visualizer writing into it, an
    empty animation, the number of frames for ``t_end`` s played ``slowdown``
    times slower at ``fps``, and the simulated time of every frame."""
    mc = _import_meshcat()
    rec = Recorder()
    vis = mc.visualizer.Visualizer(window=rec)
    anim = mc.animation.Animation(default_framerate=fps)
    n_frames = max(2, int(math.ceil(t_end * slowdown * fps)))
    return mc, rec, vis, anim, n_frames, np.linspace(0.0, t_end, n_frames + 1)


def _visibility_keyframes(anim, node, on, n_frames: int) -> None:
    """Keyframe the ``visible`` property of ``node``: at frame 0, wherever ``on``
    changes, and at the last frame."""
    with anim.at_frame(node, 0) as fr:
        fr.set_property("visible", "boolean", bool(on[0]))
    for f in range(1, n_frames + 1):
        if on[f] != on[f - 1] or f == n_frames:
            with anim.at_frame(node, f) as fr:
                fr.set_property("visible", "boolean", bool(on[f]))


def partI_clip(kind: str = "ideal") -> Clip:
    """The Part I clip of the notebooks: numerical example, alpha = 0.9 and 0.6 side by side.

    Parameters
    ----------
    kind : {"ideal", "sampled"}
        ``"ideal"``: exact hybrid simulation (:func:`workbook.impulse.simulate_ideal`);
        ``"sampled"``: the 10 kHz sampled law (:func:`workbook.simulate.simulate_sampled`).
    """
    from .examples import numerical_example
    from .impulse import SampledImpulseController, simulate_ideal
    from .simulate import simulate_sampled
    if kind not in ("ideal", "sampled"):
        raise ValueError(f"kind must be 'ideal' or 'sampled', got {kind!r}")
    ex = numerical_example()
    results = []
    for a in ex.alphas:
        if kind == "ideal":
            results.append(simulate_ideal(ex.plant, ex.law(a, "ideal"), ex.x0, ex.t_final))
        else:
            ctrl = SampledImpulseController(ex.law(a, "sampled"), ex.dt)
            results.append(simulate_sampled(ex.plant, ctrl, ex.x0, ex.t_final, ex.dt))
    # the sampled law settles within about 0.03 s (orbits around x = 0), so slow it down more
    return partI_scene(results, [f"α = {a:g}" for a in ex.alphas],
                       slowdown=8.0 if kind == "ideal" else 40.0, name=f"partI_rail_{kind}")


# --------------------------------------------------------------------------
# Part II: two disks, torsional spring, brake (filled in when Part II lands)
# --------------------------------------------------------------------------

def _rot_x(angle: float) -> np.ndarray:
    c, s_ = math.cos(angle), math.sin(angle)
    m = np.eye(4)
    m[1:3, 1:3] = [[c, -s_], [s_, c]]
    return m


def partII_scene(results, labels=None, slowdown: float = 4.0, fps: int = 30,
                 name: str = "partII_disks", title: str | None = None) -> Clip:
    """Part II scene: two disks on a torsional spring, the brake on disk 1, stuck phases lit.

    One lane per result, side by side. Disk 1 (motor side, friction and
    brake act here) and disk 2 (load) turn about a common shaft by
    ``theta1`` and ``theta2``; a spoke on each disk shows its angle, the
    shaft between them is the spring and a needle above it shows the spring
    twist ``theta2 - theta1`` magnified 20 times. The brake pad on disk 1
    turns red while mass 1 is stuck (stick phases of the exact simulation).

    Parameters
    ----------
    results : sequence of StickSlipResult or lp.Verification
        Exact simulations (:func:`workbook.stickslip.simulate_stickslip`),
        or verifications of :func:`workbook.lp.verify_profile` (their ``sim``).
    labels : sequence of str, optional
    slowdown : float
        Playing time per simulated time, > 0.
    fps : int
        Frames per second, 5 to 60.
    name, title : str

    Returns
    -------
    Clip
    """
    from .stickslip import StickSlipResult
    results = list(results) if isinstance(results, (list, tuple)) else [results]
    sims = [getattr(r, "sim", r) for r in results]
    if not 1 <= len(sims) <= 4 or not all(isinstance(r, StickSlipResult) for r in sims):
        raise ValueError("results must hold 1 to 4 StickSlipResult (or Verification) objects")
    labels, slowdown = _scene_args(len(sims), labels, slowdown, fps)
    t_end = min(float(r.t_final) for r in sims)
    mc, rec, vis, anim, n_frames, tf = _new_recording(t_end, slowdown, fps)
    g = mc.geometry
    gap = 4.0
    _setup_view(vis, (1.0, -2.0 - 2.5 * len(sims), 1.2))
    for k, (sim, label) in enumerate(zip(sims, labels)):
        lane = vis[f"lane{k}"]
        lane.set_transform(_translation((k - (len(sims) - 1) / 2) * gap, 0.0, 0.0))
        col = _LANE_COLORS[k]
        lane["shaft"].set_object(g.Cylinder(2.0, 0.05), g.MeshLambertMaterial(color=0x808080))
        lane["shaft"].set_transform(_TURN_Y_TO_X)
        for d, xpos, rad in ((1, -1.0, 0.9), (2, 1.0, 1.1)):
            disk = lane[f"disk{d}"]
            disk["body"].set_object(g.Cylinder(0.18, rad), g.MeshLambertMaterial(
                color=_hex(col) if d == 1 else 0xb0b0b0))
            disk["body"].set_transform(_TURN_Y_TO_X)
            disk["spoke"].set_object(g.Box([0.2, 0.08, rad]), g.MeshLambertMaterial(color=0x202020))
            disk["spoke"].set_transform(_translation(0.0, 0.0, rad / 2))
            disk.set_transform(_translation(xpos, 0, 0))
        lane["brake/pad"].set_object(g.Box([0.3, 0.4, 0.25]), g.MeshLambertMaterial(color=0x404040))
        lane["brake/pad"].set_transform(_translation(-1.0, 0.0, -1.05))
        lane["brake/lit"].set_object(g.Box([0.34, 0.44, 0.29]), g.MeshBasicMaterial(color=_hex(COLORS["impulse_i"])))
        lane["brake/lit"].set_transform(_translation(-1.0, 0.0, -1.05))
        lane["needle"].set_object(g.Box([0.04, 0.04, 0.8]), g.MeshLambertMaterial(color=_hex(COLORS["impulse_ii"])))
        _label(mc, lane["label"], label, 0.0, 0.0, 1.8, width=2.6, color=col)
        xs = sim.evaluate(tf)
        modes = sim.mode_at(tf)
        for f in range(n_frames + 1):
            with anim.at_frame(lane["disk1"], f) as fr:
                fr.set_transform(_translation(-1.0, 0, 0) @ _rot_x(xs[0, f]))
            with anim.at_frame(lane["disk2"], f) as fr:
                fr.set_transform(_translation(1.0, 0, 0) @ _rot_x(xs[1, f]))
            with anim.at_frame(lane["needle"], f) as fr:
                fr.set_transform(_translation(0.0, 0, 0.55) @ _rot_x(20.0 * (xs[1, f] - xs[0, f]))
                                 @ _translation(0, 0, 0.4))
        stuck = np.asarray(modes) == 0
        _visibility_keyframes(anim, lane["brake/lit"], stuck, n_frames)
    vis.set_animation(anim, play=True, repetitions=1000)
    title = title or ("Part II: two disks on a torsional spring, brake on disk 1 lit while stuck ("
                      + ", ".join(labels) + f"; {t_end:g} s simulated, played {slowdown:g}x slower)")
    return Clip(name, title, rec, n_frames / fps)


def partII_clip(T: float = 0.005, t_after: float = 0.5) -> Clip:
    """The Part II clip: minimum-time nominal and robust profiles, exact stick-slip simulation.

    Parameters
    ----------
    T : float
        Sampling time of the LP (s), > 0 (default 5 ms, the real-time loop).
    t_after : float
        Simulated time after the profile ends (s), >= 0.
    """
    from .lp import min_time, verify_profile
    from .stickslip import load_two_mass
    T = check_positive(T, "T")
    p = load_two_mass()
    runs, labels = [], []
    for design in ("nominal", "robust"):
        r = min_time(p, design=design, T=T, time_limit=20.0)
        runs.append(verify_profile(p, r.u, r.T, t_after=t_after))
        labels.append(f"{design}, {r.t_min:.3f} s")
    return partII_scene(runs, labels, name="partII_disks")


# --------------------------------------------------------------------------
# Linear axis (Part I case study): ball screw, motor side and carriage, backlash
# --------------------------------------------------------------------------

def linear_axis_scene(results, labels=None, slowdown: float = 10.0, fps: int = 30,
                      gap_magnification: float = 25.0, name: str = "linear_axis",
                      title: str | None = None) -> Clip:
    """Linear-axis scene: motor, ball screw, nut (motor side) and carriage (load), pulses lit.

    One lane per result. Positions are magnified 1000x (1 mm of travel is one
    scene unit). The nut on the screw marks the motor side ``x_m`` (what the
    encoder sees); the carriage is drawn at ``x_m - g (x_m - x_l)``, i.e. the
    backlash gap between motor and load side magnified ``g`` times more. A
    post marks ``x = 0``; the block on the motor turns red (green) while a
    negative (positive) pulse is applied.

    Parameters
    ----------
    results : sequence of SampledResult
        Sampled runs of :class:`workbook.linear_axis.LinearAxis`
        (:func:`workbook.linear_axis.controlled_run`).
    labels : sequence of str, optional
    slowdown : float
        Playing time per simulated time, > 0.
    fps : int
        Frames per second, 5 to 60.
    gap_magnification : float
        Extra magnification of ``x_m - x_l``, >= 1.
    name, title : str

    Returns
    -------
    Clip
    """
    from .linear_axis import LinearAxis
    from .simulate import SampledResult
    results = list(results) if isinstance(results, (list, tuple)) else [results]
    if not 1 <= len(results) <= 4 or not all(isinstance(r, SampledResult) and isinstance(r.plant, LinearAxis)
                                             for r in results):
        raise ValueError("results must hold 1 to 4 SampledResult objects of a LinearAxis")
    labels, slowdown = _scene_args(len(results), labels, slowdown, fps)
    gap_magnification = float(gap_magnification)
    if not gap_magnification >= 1:
        raise ValueError(f"gap_magnification must be >= 1, got {gap_magnification}")
    t_end = min(float(r.t[-1]) for r in results)
    mc, rec, vis, anim, n_frames, tf = _new_recording(t_end, slowdown, fps)
    g = mc.geometry
    lane_gap = 1.6
    _setup_view(vis, (0.0, -1.6 - 0.6 * len(results), 0.8))
    for k, (res, label) in enumerate(zip(results, labels)):
        lane = vis[f"lane{k}"]
        lane.set_transform(_translation(0.0, 0.0, -(k - (len(results) - 1) / 2) * lane_gap))
        col = _LANE_COLORS[k]
        lane["screw"].set_object(g.Cylinder(3.0, 0.03), g.MeshLambertMaterial(color=0x909090))
        lane["screw"].set_transform(_translation(0.2, 0, 0) @ _TURN_Y_TO_X)
        lane["motor"].set_object(g.Box([0.35, 0.35, 0.35]), g.MeshLambertMaterial(color=0x404040))
        lane["motor"].set_transform(_translation(-1.5, 0, 0))
        for sign, color in (("neg", COLORS["impulse_i"]), ("pos", COLORS["third"])):
            lane[f"pulse_{sign}"].set_object(g.Box([0.39, 0.39, 0.39]), g.MeshBasicMaterial(color=_hex(color)))
            lane[f"pulse_{sign}"].set_transform(_translation(-1.5, 0, 0))
        lane["zero"].set_object(g.Box([0.01, 0.01, 0.6]), g.MeshLambertMaterial(color=0x000000))
        lane["zero"].set_transform(_translation(0, -0.3, 0.1))
        lane["nut"].set_object(g.Box([0.06, 0.12, 0.12]), g.MeshLambertMaterial(color=0x202020))
        lane["carriage"].set_object(g.Box([0.3, 0.3, 0.12]), g.MeshLambertMaterial(color=_hex(col)))
        _label(mc, lane["label"], label, 0.2, 0.0, 0.45, width=1.6, color=col)
        x_m = np.interp(tf, res.t, res.x[0])
        x_l = np.interp(tf, res.t, res.x[2])
        for f in range(n_frames + 1):
            with anim.at_frame(lane["nut"], f) as fr:
                fr.set_transform(_translation(x_m[f], 0, 0))
            with anim.at_frame(lane["carriage"], f) as fr:
                fr.set_transform(_translation(x_m[f] - gap_magnification * (x_m[f] - x_l[f]), 0, 0.13))
        # a pulse is lit in every frame whose interval contains a non-zero input sample
        idx = np.searchsorted(res.t[:-1], tf, side="right") - 1
        for sign, test in (("neg", res.u < 0), ("pos", res.u > 0)):
            c = np.concatenate([[0], np.cumsum(test)])
            lo, hi = idx, np.r_[idx[1:], len(res.u) - 1] + 1
            on = (c[np.minimum(hi, len(res.u))] - c[np.maximum(lo, 0)]) > 0
            _visibility_keyframes(anim, lane[f"pulse_{sign}"], on, n_frames)
    vis.set_animation(anim, play=True, repetitions=1000)
    title = title or ("Linear axis (virtual): nut = motor side, carriage = load side drawn with the backlash gap "
                      f"magnified {gap_magnification:g}x; motor block lit during pulses ("
                      + ", ".join(labels) + f"; {t_end:g} s simulated, played {slowdown:g}x slower)")
    return Clip(name, title, rec, n_frames / fps)


def linear_axis_clip(x0: float = -0.6, n_runs: int = 10, seed: int = 0) -> Clip:
    """The case-study clip: best and worst of ``n_runs`` seeded runs of the virtual axis from ``x0`` (mm)."""
    from .linear_axis import case_runs, load_linear_axis, rank_runs
    p = load_linear_axis()
    ranked = rank_runs(case_runs(p, x0, n=n_runs, seed=seed))
    results, labels = [], []
    for which in ("best", "worst"):
        _, res, _ = ranked[which]
        results.append(res)
        labels.append(f"{which}: {res.n_impulses} impulses")
    return linear_axis_scene(results, labels, name="linear_axis",
                             title=f"Linear axis (virtual testbed) from x = {x0:g} mm: best and worst of "
                                   f"{n_runs} seeded runs; nut = motor side, carriage = load side with the "
                                   "backlash gap magnified 25x, motor block lit during pulses")


#: Default clips exported by ``python -m workbook animations``: name -> factory.
CLIPS = {"partI_rail_ideal": lambda: partI_clip("ideal"),
         "partI_rail_sampled": lambda: partI_clip("sampled"),
         "partII_disks": partII_clip,
         "linear_axis": linear_axis_clip}


def export_clips(out, names=None, verbose: bool = True) -> list[Path]:
    """Write every default clip (or those in ``names``) to ``out/<name>.html``.

    Parameters
    ----------
    out : str or Path
        Output folder (created if needed).
    names : sequence of str, optional
        Clip names, keys of :data:`CLIPS` (default: all).

    Returns
    -------
    list of Path
    """
    names = list(CLIPS) if names is None else check_names(names, CLIPS, "names")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for n in names:
        clip = CLIPS[n]()
        paths.append(clip.save(out / f"{n}.html"))
        if verbose:
            print(f"{n}: {clip.title}")
    return paths
