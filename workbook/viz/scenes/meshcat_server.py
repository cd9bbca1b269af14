"""The only owner of the meshcat server: one subprocess per kernel on 127.0.0.1, any number of scenes, always stopped.

Server lifecycle
----------------
:func:`get_server` starts at most one :class:`MeshcatServer` per Python
process (kernel) and reuses it. The server is a subprocess bound to
``127.0.0.1`` only. It holds any number of scenes (:meth:`MeshcatServer.scene`):
each is one meshcat bridge with a ZeroMQ socket and a web server of its own
(free ports), so each page shows its own scene, but all of them share one
process. It is stopped by :meth:`MeshcatServer.stop`, by leaving a ``with``
block, by :func:`shutdown_server`, at interpreter exit (``atexit``), and, if the
kernel dies without running any of these, by the server itself: it exits when
its standard input closes or its parent process is gone. Stopping kills the
subprocess (meshcat's own ``Visualizer.close()`` raises ``AttributeError`` in 0.3.2).

Memory
------
The subprocess runs :func:`_serve` alone (``python -c`` of its source): it
imports neither the workbook package nor numpy, only tornado, pyzmq and
meshcat's bridge. Measured (``VmRSS``, meshcat 0.3.2, Python 3.11): about
31 MiB for the process with no scene, 34 MiB with the four default clips,
36 MiB with 20 clips (0.2 to 1 MiB per clip). Before, each clip had a server
process of its own that imported the package: about 159 MiB each (20 clips
about 3 GiB).
"""
from __future__ import annotations

import atexit
import contextlib
import inspect
import io
import os
import select
import socket
import subprocess
import sys
import tempfile
import textwrap
import threading
import time
import warnings
from pathlib import Path

from ...core.validate import check_positive

__all__ = ["ENV_VAR", "MeshcatScene", "MeshcatServer", "get_server", "shutdown_server", "server_processes",
           "import_meshcat"]

#: Environment variable that selects the display mode.
ENV_VAR = "WORKBOOK_ANIMATION_MODE"
#: Marker on the command line of the server subprocess (used to find it).
_SERVER_MARKER = "--workbook-meshcat-server"


def import_meshcat():
    """Import meshcat with pyzmq's DeprecationWarnings silenced (they are errors under -W error).

    Returns
    -------
    module
        ``meshcat``, with its ``animation``, ``geometry``, ``transformations``
        and ``visualizer`` submodules imported.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        import meshcat  # noqa: F401
        import meshcat.animation
        import meshcat.geometry
        import meshcat.transformations
        import meshcat.visualizer
    return meshcat


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _serve(marker: str, parent_pid: int) -> None:
    """Body of the server subprocess: meshcat bridges on 127.0.0.1, one per requested scene.

    Self-contained (it is run as ``python -c`` of its own source, without
    the workbook package). meshcat's ``__init__`` (which imports numpy) is
    skipped: only ``meshcat.servers`` is loaded. meshcat 0.3.2 binds its
    ZeroMQ socket to the given host but lets the web server listen on every
    interface; here ``listen`` is forced to 127.0.0.1.

    Standard input takes one request a line, ``scene ZMQ_PORT WEB_PORT``;
    standard output answers each with ``scene zmq_url=... web_url=...`` or
    ``error ...``. The process exits when standard input closes or its parent
    (the kernel) is gone.
    """
    import importlib.util
    import threading
    import types
    import warnings
    del marker   # on the command line only, to find the process
    warnings.simplefilter("ignore", DeprecationWarning)
    spec = importlib.util.find_spec("meshcat")
    package = types.ModuleType("meshcat")
    package.__path__ = list(spec.submodule_search_locations)
    sys.modules["meshcat"] = package
    import tornado.ioloop
    import tornado.web

    original = tornado.web.Application.listen

    def listen_local(self, port, address=None, **kw):
        del address  # always 127.0.0.1
        return original(self, port, address="127.0.0.1", **kw)

    tornado.web.Application.listen = listen_local
    from meshcat.servers.zmqserver import ZMQWebSocketBridge
    loop = tornado.ioloop.IOLoop.current()
    bridges = []

    def add_scene(zmq_port, web_port):
        try:
            bridge = ZMQWebSocketBridge(zmq_url=f"tcp://127.0.0.1:{zmq_port}", host="127.0.0.1", port=web_port)
        except Exception as exc:  # a port taken meanwhile: the kernel asks again with others
            print(f"error {type(exc).__name__}: {exc}".replace("\n", " "), flush=True)
            return
        bridges.append(bridge)
        print(f"scene zmq_url={bridge.zmq_url} web_url={bridge.web_url}", flush=True)

    def read_requests():
        for line in sys.stdin:
            words = line.split()
            if len(words) == 3 and words[0] == "scene" and words[1].isdigit() and words[2].isdigit():
                loop.add_callback(add_scene, int(words[1]), int(words[2]))
            else:
                loop.add_callback(print, f"error unknown request {line.strip()!r}", flush=True)
        loop.add_callback(loop.stop)   # the kernel closed the pipe (or died)

    def watch_parent():
        if os.getppid() != parent_pid:
            loop.stop()

    threading.Thread(target=read_requests, daemon=True).start()
    tornado.ioloop.PeriodicCallback(watch_parent, 500).start()
    print("ready", flush=True)
    loop.start()


class MeshcatScene:
    """One scene of a :class:`MeshcatServer`: its own ZeroMQ socket and web page, in the shared process.

    Made by :meth:`MeshcatServer.scene`; a meshcat server shows one scene on
    every page of it, so each clip needs a scene of its own.

    Parameters
    ----------
    server : MeshcatServer
        The running server holding the scene.
    zmq_url, web_url : str
        The scene's ZeroMQ address (for a ``meshcat.Visualizer``) and its page.
    """

    def __init__(self, server: "MeshcatServer", zmq_url: str, web_url: str):
        self._server, self._proc = server, server.proc
        self.zmq_url, self.web_url = zmq_url, web_url
        self._vis = None

    @property
    def running(self) -> bool:
        """True while the server process that holds this scene is alive."""
        return self._server.proc is self._proc and self._server.running

    @property
    def pid(self) -> int | None:
        """Process id of the server holding the scene (shared by every scene of the server)."""
        return self._proc.pid

    def visualizer(self):
        """A ``meshcat.Visualizer`` connected to this scene.

        Returns
        -------
        meshcat.Visualizer
            The same one on every call.

        Raises
        ------
        RuntimeError
            If the server holding the scene has stopped.
        """
        if not self.running:
            raise RuntimeError(f"the meshcat server of scene {self.web_url} has stopped")
        if self._vis is None:
            mc = import_meshcat()
            with contextlib.redirect_stdout(io.StringIO()):  # it prints its URL
                window = mc.visualizer.ViewerWindow(zmq_url=self.zmq_url, start_server=False, server_args=[])
            self._vis = mc.visualizer.Visualizer(window=window)
        return self._vis

    def static_html(self) -> str:
        """The server's own static page of this scene (meshcat's ``static_html``).

        Returns
        -------
        str
            HTML.
        """
        return self.visualizer().static_html()

    def __repr__(self):
        return f"<MeshcatScene {self.web_url} ({'running' if self.running else 'stopped'})>"


class MeshcatServer:
    """A meshcat server subprocess bound to 127.0.0.1, holding any number of scenes, with guaranteed shutdown.

    Use :func:`get_server` for the one shared server of a kernel; create a
    ``MeshcatServer`` directly (as a context manager) for a private one.
    :meth:`start` makes its first scene (:attr:`zmq_url`, :attr:`web_url`,
    :meth:`visualizer`); :meth:`scene` adds more.

    Parameters
    ----------
    timeout : float
        Seconds to wait for the server to start or to answer a request, > 0.

    Examples
    --------
    >>> with MeshcatServer() as server:          # doctest: +SKIP
    ...     vis = server.visualizer()
    ...     other = server.scene().visualizer()  # a second scene, its own page
    """

    def __init__(self, timeout: float = 20.0):
        self.timeout = check_positive(timeout, "timeout")
        self.proc: subprocess.Popen | None = None
        self.zmq_url = self.web_url = None
        self._first: MeshcatScene | None = None
        self._out = b""
        self._err = None
        self._lock = threading.Lock()

    # -- lifecycle
    def start(self) -> "MeshcatServer":
        """Start the subprocess and its first scene (no-op if running).

        Returns
        -------
        MeshcatServer
            ``self``, with :attr:`zmq_url` and :attr:`web_url` of the first scene set.

        Raises
        ------
        RuntimeError
            If the server exits or does not answer within :attr:`timeout`
            seconds (the message ends with its stderr if it exited).
        """
        if self.running:
            return self
        code = textwrap.dedent(inspect.getsource(_serve)) + "\nimport os, sys\n_serve(sys.argv[1], int(sys.argv[2]))\n"
        env = dict(os.environ, PYTHONWARNINGS="ignore::DeprecationWarning")
        self._err, self._out = tempfile.TemporaryFile(), b""
        self.proc = subprocess.Popen([sys.executable, "-u", "-c", code, _SERVER_MARKER, str(os.getpid())],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._err, env=env,
                                     start_new_session=True)
        atexit.register(self.stop)
        with self._lock:
            self._answer("ready", time.monotonic() + self.timeout)
        self._first = self.scene()
        self.zmq_url, self.web_url = self._first.zmq_url, self._first.web_url
        return self

    def _fail(self, why: str):
        """Stop the server and raise ``RuntimeError`` with ``why`` and the end of its stderr."""
        err = b""
        with contextlib.suppress(Exception):
            self._err.seek(0)
            err = self._err.read()
        self.stop()
        raise RuntimeError(f"the meshcat server {why} (set {ENV_VAR}=static to use recorded animations): "
                           f"{err.decode('utf-8', 'replace')[-2000:]}")

    def _answer(self, prefix: str, deadline: float) -> str:
        """The next line of the server's output that starts with ``prefix`` or ``error``."""
        fd = self.proc.stdout.fileno()
        while True:
            while b"\n" in self._out:
                line, self._out = self._out.split(b"\n", 1)
                text = line.decode("utf-8", "replace").strip()
                if text.startswith((prefix, "error")):
                    return text
            wait = deadline - time.monotonic()
            if wait <= 0:
                self._fail(f"did not answer within {self.timeout:g} s")
            if select.select([fd], [], [], min(wait, 0.5))[0]:
                chunk = os.read(fd, 65536)
                if not chunk:
                    self.proc.wait(5)
                    self._fail(f"exited (code {self.proc.returncode})")
                self._out += chunk

    def scene(self, attempts: int = 3) -> MeshcatScene:
        """A new, empty scene on this server (started if needed), with its own ports and page.

        Parameters
        ----------
        attempts : int
            How often to ask with fresh ports when a port was taken meanwhile, >= 1.

        Returns
        -------
        MeshcatScene

        Raises
        ------
        RuntimeError
            If the server fails, or every attempt hit a taken port.
        """
        self.start()
        answer = ""
        with self._lock:
            for _ in range(max(1, int(attempts))):
                self.proc.stdin.write(f"scene {_free_port()} {_free_port()}\n".encode())
                self.proc.stdin.flush()
                answer = self._answer("scene", time.monotonic() + self.timeout)
                if answer.startswith("scene "):
                    urls = dict(w.split("=", 1) for w in answer.split()[1:])
                    return MeshcatScene(self, urls["zmq_url"], urls["web_url"])
        raise RuntimeError(f"the meshcat server could not open a scene: {answer}")

    @property
    def running(self) -> bool:
        """True while the subprocess is alive."""
        return self.proc is not None and self.proc.poll() is None

    @property
    def pid(self) -> int | None:
        """Process id of the server subprocess (None if never started)."""
        return None if self.proc is None else self.proc.pid

    def stop(self, timeout: float = 5.0) -> None:
        """Kill the server subprocess and wait for it; safe to call repeatedly.

        Parameters
        ----------
        timeout : float
            Seconds to wait for the killed process to exit.
        """
        proc, self.proc = self.proc, None
        self._first = None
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
        for stream in (proc.stdin, proc.stdout, self._err):
            with contextlib.suppress(Exception):
                stream.close()

    def __enter__(self) -> "MeshcatServer":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    # -- use
    def visualizer(self):
        """A ``meshcat.Visualizer`` connected to the first scene (server started if needed).

        Returns
        -------
        meshcat.Visualizer
            The same one on every call until :meth:`stop`.
        """
        self.start()
        return self._first.visualizer()

    def static_html(self) -> str:
        """The server's own static page of its first scene (meshcat's ``static_html``).

        Returns
        -------
        str
            HTML.
        """
        return self.visualizer().static_html()

    def __repr__(self):
        state = f"running, pid {self.pid}, {self.web_url}" if self.running else "stopped"
        return f"<MeshcatServer {state}>"


_SERVER: MeshcatServer | None = None


def get_server() -> MeshcatServer:
    """The kernel's shared meshcat server, started on first use and reused after.

    A server that is no longer running is replaced by a new one.

    Returns
    -------
    MeshcatServer
    """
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

    Reads ``/proc`` (Linux); zombies are skipped.

    Returns
    -------
    list of int
        Process ids; empty where ``/proc`` is unavailable.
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
