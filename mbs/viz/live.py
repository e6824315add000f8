"""A live meshcat server for one scene: started in a child process bound to the address asked
for, driven over ZeroMQ, stopped with its :class:`LiveViewer` (or when this process exits).

:func:`serve` returns the :class:`LiveViewer` (``.url``, ``.close()``, a context manager);
:func:`serve_forever` is the blocking form for a command line, stopped by Ctrl-C (SIGINT) or
SIGTERM whatever signal handling the process inherited. The server's page is meshcat's viewer
with the playback bar of the exported page (:func:`~mbs.viz.html_export.playback_controls`).
"""

from __future__ import annotations

import os
import queue
import signal
import subprocess
import sys
import tempfile
import threading
import time
import weakref
import webbrowser
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import Any

import meshcat
import numpy as np
import umsgpack
import zmq

from .animation import Animation, VisualObject, check_scene
from .html_export import viewer_page
from .to_meshcat import animation_to_meshcat

__all__ = ["LiveViewer", "serve", "serve_forever"]

# Runs in a child process: meshcat's server, with its web server bound to one address and both
# ports chosen by the operating system (no race between choosing a free port and binding it).
# The viewer page (meshcat's, with the playback bar) comes on standard input. SIGTERM and SIGINT
# stop it cleanly, whatever handling it inherited.
_SERVER_SCRIPT = r"""
import os, signal, sys, threading, time
import tornado.httpserver, tornado.netutil, tornado.web, zmq
from meshcat.servers.zmqserver import ZMQWebSocketBridge

host, port, url_host, parent = sys.argv[1], int(sys.argv[2]), sys.argv[3], int(sys.argv[4])
page = sys.stdin.buffer.read()

def stop(signum, frame):
    raise SystemExit(0)

signal.signal(signal.SIGTERM, stop)
signal.signal(signal.SIGINT, stop)

def watch_parent():
    # Exit when the process that started the server is gone, so no server is left behind.
    while os.getppid() == parent:
        time.sleep(0.5)
    os._exit(0)

threading.Thread(target=watch_parent, daemon=True).start()

class Page(tornado.web.RequestHandler):
    def get(self):
        self.set_header("Content-Type", "text/html; charset=utf-8")
        self.set_header("Cache-Control", "no-store, no-cache, must-revalidate, max-age=0")
        self.write(page)

class Bridge(ZMQWebSocketBridge):
    def make_app(self):
        app = super().make_app()
        app.add_handlers(r".*", [(r"/static/(?:index\.html)?", Page)])
        def listen(p, **kwargs):
            sockets = tornado.netutil.bind_sockets(p, address=host)
            server = tornado.httpserver.HTTPServer(app, **kwargs)
            server.add_sockets(sockets)
            self.bound_port = sockets[0].getsockname()[1]
            return server
        app.listen = listen
        return app

bridge = Bridge(zmq_url="tcp://127.0.0.1:*", host=host, port=port)
bridge.zmq_url = bridge.zmq_socket.getsockopt(zmq.LAST_ENDPOINT).decode()
bridge.fileserver_port = bridge.bound_port
bridge.web_url = "http://%s:%d/static/" % (url_host, bridge.bound_port)
print("zmq_url=" + bridge.zmq_url)
print("web_url=" + bridge.web_url)
sys.stdout.flush()
os.dup2(2, 1)
bridge.run()
"""

# The live viewer's scripts: meshcat's own, from the server, then a websocket to the server's
# host; the page around them is the exported page's (:func:`~mbs.viz.html_export.viewer_page`).
_LIVE_VIEWER = """<script src="main.min.js"></script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
try {
  viewer.connect();
} catch (e) {
  console.info("Not connected to MeshCat websocket server: ", e);
}
</script>"""


def _live_page(title: str, time_origin: float, speed: float) -> bytes:
    return viewer_page(title, _LIVE_VIEWER, time_origin, speed).encode("utf-8")


class _ZmqWindow:
    """Sends meshcat commands to a running server over ZeroMQ, with a reply timeout."""

    def __init__(self, zmq_url: str, web_url: str, timeout: float) -> None:
        self.zmq_url = zmq_url
        self.web_url = web_url
        self._context = zmq.Context.instance()
        self.zmq_socket = self._context.socket(zmq.REQ)
        self.zmq_socket.setsockopt(zmq.LINGER, 0)
        self.zmq_socket.setsockopt(zmq.RCVTIMEO, int(timeout * 1000))
        self.zmq_socket.connect(zmq_url)

    def _request(self, frames: list[bytes]) -> bytes:
        self.zmq_socket.send_multipart(frames)
        try:
            return self.zmq_socket.recv()
        except zmq.Again:
            raise RuntimeError(
                f"the meshcat server at {self.zmq_url} did not answer in time"
            ) from None

    def send(self, command: Any) -> None:
        data = command.lower()
        reply = self._request([data["type"].encode(), data["path"].encode(), umsgpack.packb(data)])
        if reply != b"ok":
            raise RuntimeError(f"meshcat server refused {data['type']!r}: {reply!r}")

    def get_scene(self) -> str:
        return self._request([b"get_scene"]).decode("utf-8")

    def close(self) -> None:
        self.zmq_socket.close(linger=0)


def _stop_process(proc: subprocess.Popen, timeout: float) -> None:
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    for stream in (proc.stdout, proc.stderr):
        if stream is not None:
            stream.close()


class LiveViewer:
    """A running meshcat server showing one scene.

    Attributes
    ----------
    url : str
        Address of the viewer page (``http://HOST:PORT/static/``).
    zmq_url : str
        Control address of the server (loopback).
    vis : meshcat.Visualizer
        Visualizer connected to the server, for further commands.
    process : subprocess.Popen
        The server process.
    """

    def __init__(self, process: subprocess.Popen, window: _ZmqWindow) -> None:
        self.process = process
        self._window = window
        self.url = window.web_url
        self.zmq_url = window.zmq_url
        self.vis = meshcat.Visualizer(window=window)
        self._finalizer = weakref.finalize(self, _stop_process, process, 5.0)

    @property
    def port(self) -> int:
        """TCP port of the web server."""
        return int(self.url.rsplit(":", 1)[1].split("/", 1)[0])

    @property
    def running(self) -> bool:
        """Whether the server process is alive."""
        return self.process.poll() is None

    def close(self, timeout: float = 5.0) -> None:
        """Stop the server and wait for its process to exit (idempotent)."""
        self._window.close()
        if self._finalizer.alive:
            self._finalizer.detach()
            _stop_process(self.process, timeout)

    def __enter__(self) -> LiveViewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "running" if self.running else "stopped"
        return f"<LiveViewer {self.url} ({state}, pid {self.process.pid})>"


def _read_lines(stream: Any, out: queue.Queue) -> None:
    for raw in iter(stream.readline, b""):
        out.put(raw.decode("utf-8", "replace").strip())
    out.put(None)


def serve(
    objects: Sequence[VisualObject],
    animation: Animation,
    host: str = "127.0.0.1",
    port: int | None = None,
    *,
    startup_timeout: float = 30.0,
    reply_timeout: float = 60.0,
    title: str = "mbs viewer",
    **kw: Any,
) -> LiveViewer:
    """Start a meshcat server, load the scene into it and return a :class:`LiveViewer`.

    The web server listens on ``host`` only (loopback by default; ``"0.0.0.0"`` opts in to all
    interfaces) at ``port``, or at a free port the operating system picks when ``port`` is
    ``None``. The control channel always listens on loopback. The page at ``url`` is meshcat's
    viewer with a playback bar (play/pause, time slider, model time).

    Parameters
    ----------
    objects, animation
        As for :func:`animation_to_meshcat`.
    host : str
        Address to bind the web server to.
    port : int, optional
        TCP port; ``None`` for any free port.
    startup_timeout : float
        Seconds to wait for the server to start.
    reply_timeout : float
        Seconds to wait for the server to acknowledge a command.
    title : str
        Page title.
    **kw
        Passed to :func:`animation_to_meshcat`.
    """
    objs = check_scene(objects, animation)
    page = _live_page(title, float(animation.times[0]), kw.get("speed", 1.0))
    if not isinstance(host, str) or not host:
        raise ValueError(f"`host` must be a non-empty address string, got {host!r}")
    if port is None:
        port_arg = 0
    elif isinstance(port, (int, np.integer)) and not isinstance(port, bool) and 0 < port < 65536:
        port_arg = int(port)
    else:
        raise ValueError(f"`port` must be None or an integer in 1..65535, got {port!r}")
    url_host = {"0.0.0.0": "127.0.0.1", "::": "::1", "": "127.0.0.1"}.get(host, host)
    if ":" in url_host:
        url_host = f"[{url_host}]"
    log = tempfile.TemporaryFile()
    proc = subprocess.Popen(
        [
            sys.executable,
            "-u",
            "-c",
            _SERVER_SCRIPT,
            host,
            str(port_arg),
            url_host,
            str(os.getpid()),
        ],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=log,
        start_new_session=True,
    )
    try:
        proc.stdin.write(page)  # a few kB: fits the pipe, read first by the child
        proc.stdin.close()
    except OSError:
        pass  # the child is gone: reported below with its log
    lines: queue.Queue = queue.Queue()
    threading.Thread(target=_read_lines, args=(proc.stdout, lines), daemon=True).start()
    urls: dict[str, str] = {}
    deadline = time.monotonic() + startup_timeout
    try:
        while len(urls) < 2:
            remaining = deadline - time.monotonic()
            try:
                line = lines.get(timeout=max(remaining, 0.0)) if remaining > 0 else None
            except queue.Empty:
                line = None
            if line is None:
                _stop_process(proc, 5.0)
                log.seek(0)
                detail = log.read().decode("utf-8", "replace").strip()
                raise RuntimeError(
                    f"the meshcat server did not start on {host}:{port_arg or '(any port)'}"
                    + (f":\n{detail[-2000:]}" if detail else f" within {startup_timeout} s")
                )
            for key in ("zmq_url", "web_url"):
                if line.startswith(key + "="):
                    urls[key] = line[len(key) + 1 :]
        window = _ZmqWindow(urls["zmq_url"], urls["web_url"], reply_timeout)
        live = LiveViewer(proc, window)
    except BaseException:
        _stop_process(proc, 5.0)
        log.close()
        raise
    log.close()  # the child keeps its own handle
    try:
        animation_to_meshcat(live.vis, objs, animation, **kw)
    except BaseException:
        live.close()
        raise
    return live


def _raise_interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


@contextmanager
def _stop_signals() -> Iterator[None]:
    """Within: SIGINT raises KeyboardInterrupt (Python's own handler) and SIGTERM does the same,
    whatever the process inherited (a launcher such as ``nohup`` or a CI runner may start it
    with SIGINT ignored, and Python then installs no handler). The previous handlers come back
    on exit. Off the main thread, where handlers cannot be set, nothing changes."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {
        signal.SIGINT: signal.signal(signal.SIGINT, signal.default_int_handler),
        signal.SIGTERM: signal.signal(signal.SIGTERM, _raise_interrupt),
    }
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


def serve_forever(
    objects: Sequence[VisualObject],
    animation: Animation,
    host: str = "127.0.0.1",
    port: int | None = None,
    *,
    open_browser: bool = False,
    **kw: Any,
) -> None:
    """Serve the scene, print its URL and block until Ctrl-C or SIGTERM (then stop the server).

    For a command line: ``serve_forever(objects, animation)``. ``open_browser`` opens the page
    in the default browser. Other arguments as for :func:`serve`. SIGINT and SIGTERM stop it
    even when the process was started with them ignored (``nohup``, some CI runners); its own
    handlers are in place only while it runs.
    """
    with _stop_signals():
        try:
            live = serve(objects, animation, host=host, port=port, **kw)
        except KeyboardInterrupt:
            return  # stopped while starting: serve() has stopped its server
        with live:
            try:  # from the URL on, Ctrl-C is the way to stop (also right after it prints)
                print(f"Viewer at {live.url}  (Ctrl-C to stop)", flush=True)
                if open_browser:
                    webbrowser.open(live.url, new=2)
                while live.running:
                    time.sleep(0.5)
            except KeyboardInterrupt:
                return
            raise RuntimeError(
                f"the meshcat server stopped unexpectedly (exit code {live.process.returncode})"
            )
