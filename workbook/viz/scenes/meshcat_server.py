"""The only owner of the meshcat server: a subprocess on 127.0.0.1, reused, always stopped.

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

Run as ``python -m workbook.viz.scenes.meshcat_server --workbook-meshcat-server ZMQ_PORT WEB_PORT PARENT_PID`` (what
:meth:`MeshcatServer.start` does), the module is the server process itself.
"""
from __future__ import annotations

import atexit
import contextlib
import io
import os
import socket
import subprocess
import sys
import time
import warnings
from pathlib import Path

from ...core.validate import check_positive

__all__ = ["ENV_VAR", "MeshcatServer", "get_server", "shutdown_server", "server_processes", "import_meshcat"]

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
        del address  # always 127.0.0.1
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
        """Start the subprocess (no-op if running).

        Returns
        -------
        MeshcatServer
            ``self``, with :attr:`zmq_url` and :attr:`web_url` set.

        Raises
        ------
        RuntimeError
            If the server exits or does not report both addresses within
            :attr:`timeout` seconds (the message ends with its stderr if it exited).
        """
        if self.running:
            return self
        zmq_port, web_port = _free_port(), _free_port()
        env = dict(os.environ, PYTHONWARNINGS="ignore::DeprecationWarning")
        self.proc = subprocess.Popen(
            [sys.executable, "-u", "-m", __name__, _SERVER_MARKER, str(zmq_port), str(web_port),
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
        """Kill the server subprocess and wait for it; safe to call repeatedly.

        Parameters
        ----------
        timeout : float
            Seconds to wait for the killed process to exit.
        """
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
        """A ``meshcat.Visualizer`` connected to this server (started if needed).

        Returns
        -------
        meshcat.Visualizer
            The same one on every call until :meth:`stop`.
        """
        self.start()
        if self._vis is None:
            mc = import_meshcat()
            with contextlib.redirect_stdout(io.StringIO()):  # it prints its URL
                window = mc.visualizer.ViewerWindow(zmq_url=self.zmq_url, start_server=False,
                                                    server_args=[])
            self._vis = mc.visualizer.Visualizer(window=window)
        return self._vis

    def static_html(self) -> str:
        """The server's own static page of its current scene (meshcat's ``static_html``).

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



if __name__ == "__main__":  # the server subprocess: [marker, zmq_port, web_port, parent_pid]
    _serve(int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]))
