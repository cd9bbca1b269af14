"""Recorded meshcat clips and how a notebook shows them (live or static).

Display modes
-------------
``"live"``
    The scene is sent to a meshcat server running next to the kernel and the
    notebook shows the server's page in an iframe. Good on a classroom
    machine where the browser runs on the same computer as the kernel. A
    meshcat page shows every object of its scene, so each distinct clip gets
    a scene of its own (:meth:`MeshcatServer.scene`: its own ports and page,
    on ``127.0.0.1``), and all of them live in the kernel's one server
    process (:func:`~workbook.viz.scenes.meshcat_server.get_server`): two
    clips in one notebook show their own scenes, and showing the same clip
    again (re-running a cell) reuses its scene. Cost, measured: about 31 MiB
    (RSS) for the server process, plus 0.2 to 1 MiB per clip shown. The server
    runs until the kernel exits (or :func:`stop_live_clips`): a clip on the
    page keeps working after "Run All".
``"static"``
    The scene, with its animation, is recorded into one self-contained HTML
    page (the meshcat viewer script is embedded) and shown inline. No server
    is started; the page works offline and where iframes to a server on the
    kernel's machine cannot be reached (Colab, Binder, JupyterHub), and it
    survives in the saved notebook and in the HTML book.

The mode is the ``mode`` argument of :func:`show`, else the environment
variable ``WORKBOOK_ANIMATION_MODE`` (``live`` or ``static``), else
``"static"``. An unknown value raises
:class:`ValueError`; a live server that cannot start raises
:class:`RuntimeError`. There is no silent fallback from one mode to the other.
"""
from __future__ import annotations

import base64
import html as _html
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from ...core.files import atomic_write
from .meshcat_server import ENV_VAR, MeshcatScene, get_server, import_meshcat, shutdown_server
from ...core.errors import ParameterError

__all__ = ["REPEATS", "MODES", "display_choice", "display_mode", "Recorder", "Clip", "show", "live_servers", "stop_live_clips"]

#: How often a clip plays its animation before it stops on its last frame (meshcat's ``repetitions``).
#: A clip looping for ever keeps the browser drawing frames; where WebGL has no GPU (headless
#: Chromium, some remote desktops and virtual machines) that costs a core and made every explorer
#: update of notebooks 12 and 13 about 200 ms slower (tests/student_view/test_explorer_latency.py).
#: The viewer's "Animations" controls replay it.
REPEATS = 3

#: The display modes.
MODES = ("live", "static")
_UUID = re.compile(r"[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}", re.IGNORECASE)


def display_choice(mode: str | None = None) -> tuple[str, str]:
    """The display mode to use and why: ``mode``, else ``$WORKBOOK_ANIMATION_MODE``, else static.

    *Static* is the default because it works wherever the notebook runs: on a
    JupyterHub, Binder or Colab the kernel runs on another machine than the
    browser, so an iframe pointing at a server on ``127.0.0.1`` of the kernel
    cannot load; a static clip also survives in the saved notebook and in the
    offline book. *Live* (a meshcat server next to the kernel) is opt-in, for a
    classroom machine where browser and kernel share a computer.

    Parameters
    ----------
    mode : {"live", "static"} or None
        Explicit choice; ``None`` reads the environment variable, else static.

    Returns
    -------
    mode : str
        ``"live"`` or ``"static"``.
    reason : str
        One line saying where the choice came from (shown under each clip).

    Raises
    ------
    ParameterError
        If ``mode`` or the environment variable holds anything else.
    """
    if mode is None:
        env = os.environ.get(ENV_VAR, "").strip().lower()
        if env:
            if env not in MODES:
                raise ParameterError(f"environment variable {ENV_VAR} must be one of {MODES}, got {env!r}")
            return env, f"set by {ENV_VAR}={env}"
        return "static", (f"the default: works on JupyterHub, Binder, Colab and offline; "
                          f"{ENV_VAR}=live shows a live server when browser and kernel share a machine")
    if not isinstance(mode, str) or mode.strip().lower() not in MODES:
        raise ParameterError(f"mode must be one of {MODES} or None, got {mode!r}")
    return mode.strip().lower(), "chosen in the call to show()"


def display_mode(mode: str | None = None) -> str:
    """The display mode to use (see :func:`display_choice` for the rule and the reason).

    Parameters
    ----------
    mode : {"live", "static"} or None
        Explicit choice; ``None``: ``$WORKBOOK_ANIMATION_MODE``, else ``"static"``.

    Returns
    -------
    str
        ``"live"`` or ``"static"``.
    """
    return display_choice(mode)[0]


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
        """Record one meshcat command (the ``ViewerWindow.send`` interface).

        A ``delete`` removes every recorded command on its path and below
        (and is not recorded itself); a ``set_object`` replaces the earlier
        ``set_object`` and ``set_property`` commands on the same path.

        Parameters
        ----------
        command : meshcat command
            Any object with a ``lower()`` method returning the command as a
            dict with ``"type"`` and ``"path"`` (``meshcat.commands``).
        """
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
        """Lowered commands in play order: objects, properties, transforms, then animations.

        Returns
        -------
        list of dict
            The lowered commands, sorted by type (stable: recording order
            within a type).
        """
        rank = {"set_object": 0, "set_property": 1, "set_transform": 2, "set_animation": 3}
        return [c[2] for c in sorted(self.commands, key=lambda c: rank[c[2]["type"]])]

    def replay(self, window) -> None:
        """Send the recorded commands to a real ``ViewerWindow`` (live server).

        Parameters
        ----------
        window : meshcat.visualizer.ViewerWindow
            Receives the original (not lowered) commands through its
            ``send``, in the order of :meth:`ordered`.
        """
        rank = {"set_object": 0, "set_property": 1, "set_transform": 2, "set_animation": 3}
        for _, cmd, low in sorted(self.commands, key=lambda c: rank[c[2]["type"]]):
            window.send(cmd)

    def fingerprint(self) -> str:
        """A hash of the recorded scene: equal scenes (built twice, say) give equal hashes.

        meshcat gives every geometry and material a random UUID; they are
        replaced by their order of first appearance before hashing.

        Returns
        -------
        str
            SHA-256 hex digest of the msgpack-packed commands of :meth:`ordered`.
        """
        import hashlib

        import umsgpack
        import_meshcat()
        ids: dict[str, str] = {}

        def canonical(obj):
            if isinstance(obj, dict):
                return {k: canonical(v) for k, v in obj.items()}
            if isinstance(obj, (list, tuple)):
                return [canonical(v) for v in obj]
            if isinstance(obj, str) and _UUID.fullmatch(obj):
                return ids.setdefault(obj, f"uuid-{len(ids)}")
            return obj

        h = hashlib.sha256()
        for low in self.ordered():
            h.update(umsgpack.packb(canonical(low)))
        return h.hexdigest()

    def static_html(self, title: str = "workbook animation") -> str:
        """A self-contained HTML page with the meshcat viewer and the recorded scene.

        Parameters
        ----------
        title : str
            Page title (HTML-escaped).

        Returns
        -------
        str
            The page: meshcat's viewer script embedded, the commands of
            :meth:`ordered` as base64 msgpack, decoded in order on load.
        """
        mc = import_meshcat()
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
        """The self-contained static HTML page of the clip.

        Returns
        -------
        str
            :meth:`Recorder.static_html` of the recorder, titled :attr:`title`.
        """
        return self.recorder.static_html(self.title)

    def save(self, path) -> Path:
        """Write :meth:`html` to ``path``; return the path.

        Parameters
        ----------
        path : str or os.PathLike
            File to write (UTF-8, replaced atomically if it exists).

        Returns
        -------
        pathlib.Path
            ``path`` as a :class:`~pathlib.Path`.
        """
        path = Path(path)
        return atomic_write(path, self.html())     # temporary file renamed into place

    def _repr_html_(self) -> str:
        return _iframe_srcdoc(self.html(), 420, self.title)


def _iframe_srcdoc(page: str, height: int, title: str) -> str:
    doc = page.replace("&", "&amp;").replace('"', "&quot;")
    return (f'<div class="workbook-meshcat" style="width:100%;height:{height}px;resize:both;overflow:hidden">'
            f'<iframe title="{_html.escape(title)}" srcdoc="{doc}" '
            f'style="width:100%;height:100%;border:none"></iframe></div>'
            f'<p style="font-size:smaller">{_html.escape(title)} (drag to rotate, scroll to zoom; '
            'Open Controls &gt; Animations to replay)</p>')


#: Live scenes of the clips shown in this kernel: scene fingerprint -> scene (all on :func:`get_server`).
_LIVE: dict[str, MeshcatScene] = {}


def live_servers() -> dict[str, MeshcatScene]:
    """The running live scenes of this kernel's clips, by scene fingerprint (a copy).

    Every scene is held by the kernel's one meshcat server process
    (:func:`~workbook.viz.scenes.meshcat_server.get_server`): their ``pid`` is the same.

    Returns
    -------
    dict of str to MeshcatScene
        ``{Recorder.fingerprint(): scene}`` of the scenes still running.
    """
    return {k: s for k, s in _LIVE.items() if s.running}


def stop_live_clips() -> None:
    """Stop the kernel's meshcat server, and with it every live clip shown in this kernel (also done at exit).

    Their iframes then show "refused to connect": call it only when the
    clips are no longer needed.
    """
    _LIVE.clear()
    shutdown_server()


def _live_scene(clip: Clip) -> MeshcatScene:
    """The clip's own scene on the kernel's server, opened and loaded on first use."""
    key = clip.recorder.fingerprint()
    scene = _LIVE.get(key)
    if scene is None or not scene.running:
        scene = get_server().scene()   # the server is stopped at exit (atexit) or when the kernel dies
        vis = scene.visualizer()
        vis.delete()
        clip.recorder.replay(vis.window)
        _LIVE[key] = scene
    return scene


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
        Static: an iframe holding the self-contained page. Live: an iframe of
        the page of the clip's own scene on the kernel's meshcat server (the
        server is started for the first live clip, about 31 MiB; each new
        scene adds 0.2 to 1 MiB; the same scene shown again is reused).
    """
    from IPython.display import HTML
    if not isinstance(clip, Clip):
        raise ParameterError(f"clip must be a Clip, got {type(clip).__name__}")
    if isinstance(height, bool) or not isinstance(height, int) or not 100 <= height <= 2000:
        raise ParameterError(f"height must be an integer in [100, 2000] pixels, got {height!r}")
    chosen, reason = display_choice(mode)
    note = f'<p class="workbook-mode" style="font-size:smaller;color:#555">3-D view: {chosen} ({_html.escape(reason)})</p>'
    if chosen == "static":
        return HTML(_iframe_srcdoc(clip.html(), height, clip.title) + note)
    scene = _live_scene(clip)
    url = scene.web_url
    return HTML(f'<div class="workbook-meshcat" style="width:100%;height:{height}px;resize:both;overflow:hidden">'
                f'<iframe title="{_html.escape(clip.title)}" src="{_html.escape(url)}" '
                f'style="width:100%;height:100%;border:none"></iframe></div>'
                f'<p style="font-size:smaller">{_html.escape(clip.title)} (live: {_html.escape(url)}; '
                f'{len(live_servers())} scene(s) on the kernel\'s meshcat server, pid {scene.pid})</p>' + note)
