"""A self-contained, offline HTML page that plays a scene: meshcat's JavaScript and the scene's
commands inlined, nothing fetched.

:class:`_SceneRecorder` stands in for meshcat's server and keeps the commands a live server would
hold; :func:`export_html` renders them into the page, checks it with :func:`find_external_urls`
and writes it atomically. :func:`playback_controls` is the page's overlay (a play/pause button,
a time slider and a read-out of the model time), shared with the live server's page.
"""

from __future__ import annotations

import base64
import html as html_lib
import math
import os
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import meshcat
import umsgpack

from ..base.files import write_atomic
from .animation import Animation, VisualObject
from .to_meshcat import animation_to_meshcat

__all__ = ["export_html", "find_external_urls", "playback_controls"]

_MESHCAT_JS = Path(meshcat.__file__).resolve().parent / "viewer" / "dist" / "main.min.js"

# Not external: URIs that name XML namespaces (identifiers in three.js, never fetched), and
# meshcat's default websocket address, the page's own host (`ws://${location.host}`), which a
# static page never opens.
_NOT_EXTERNAL_PREFIXES = ("http://www.w3.org/", "ws://${location.host}", "wss://${location.host}")
_URL_PATTERNS = (
    re.compile(r"\b(?:https?|wss?|ftp)://[^\s\"'<>()\\]+", re.IGNORECASE),
    re.compile(r"\b(?:src|href|action|poster)\s*=\s*[\"']?\s*//[^\s\"'<>]+", re.IGNORECASE),
    re.compile(r"url\(\s*[\"']?\s*//[^\s\"'<>)]+", re.IGNORECASE),
    re.compile(r"@import\s+[\"'][^\"']+[\"']", re.IGNORECASE),
)


def find_external_urls(page: str) -> list[str]:
    """URLs in an HTML page that a browser could fetch from elsewhere.

    Finds absolute http(s)/ws(s)/ftp URLs, protocol-relative ``src``/``href``/``url()``
    references and CSS ``@import`` rules. XML namespace URIs (``http://www.w3.org/...``), which
    are names and never fetched, and the page's own host (``ws://${location.host}``) are not
    reported.
    """
    found: list[str] = []
    for pattern in _URL_PATTERNS:
        for m in pattern.finditer(page):
            url = m.group(0)
            if url.lower().startswith(_NOT_EXTERNAL_PREFIXES):
                continue
            found.append(url)
    return sorted(set(found))


_CONTROLS_CSS = """
#mbs-controls { position: fixed; left: 50%; bottom: 16px; transform: translateX(-50%);
  z-index: 10; box-sizing: border-box; width: min(640px, calc(100vw - 32px));
  display: flex; align-items: center; gap: 12px; padding: 7px 14px;
  background: rgba(28, 30, 36, 0.80); color: #f3f3f3; border-radius: 8px;
  box-shadow: 0 2px 10px rgba(0, 0, 0, 0.25); user-select: none;
  font: 14px/1.2 system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif; }
#mbs-controls[hidden] { display: none; }
#mbs-play { display: flex; align-items: center; justify-content: center; gap: 7px;
  min-width: 86px; height: 30px; padding: 0 12px; border: 0; border-radius: 5px;
  background: #3b7dd8; color: #fff; font: inherit; cursor: pointer; }
#mbs-play:hover { background: #4b8ceb; }
#mbs-play:focus-visible { outline: 2px solid #fff; outline-offset: 1px; }
#mbs-play svg { width: 12px; height: 12px; fill: currentColor; flex: none; }
#mbs-play .mbs-icon-pause, #mbs-play.mbs-playing .mbs-icon-play { display: none; }
#mbs-play.mbs-playing .mbs-icon-pause { display: block; }
#mbs-time-slider { flex: 1; min-width: 60px; margin: 0; accent-color: #3b7dd8;
  cursor: pointer; }
#mbs-time { min-width: 96px; text-align: right; white-space: nowrap;
  font-variant-numeric: tabular-nums; }
"""

_CONTROLS_HTML = """<div id="mbs-controls" role="group" aria-label="Playback"
     data-time-origin="{time_origin}" data-speed="{speed}" hidden>
  <button id="mbs-play" type="button">
    <svg class="mbs-icon-play" viewBox="0 0 12 12" aria-hidden="true">
      <path d="M2 0.5 11.5 6 2 11.5Z"/></svg>
    <svg class="mbs-icon-pause" viewBox="0 0 12 12" aria-hidden="true">
      <path d="M1.5 0.5h3v11h-3zM7.5 0.5h3v11h-3z"/></svg>
    <span class="mbs-label">Play</span>
  </button>
  <input id="mbs-time-slider" type="range" min="0" max="0" step="any" value="0"
         aria-label="Time">
  <output id="mbs-time" for="mbs-time-slider">t = 0.00 s</output>
</div>"""

# Drives meshcat's animator (window.viewer.animator: play(), pause(), seek(time), time,
# duration, playing); meshcat's own "Animations" panel stays in step with it. Model time on the
# read-out is time_origin + speed * playback time.
_CONTROLS_JS = """
(function () {
  var bar = document.getElementById("mbs-controls");
  var button = document.getElementById("mbs-play");
  var label = button.querySelector(".mbs-label");
  var slider = document.getElementById("mbs-time-slider");
  var readout = document.getElementById("mbs-time");
  var origin = parseFloat(bar.dataset.timeOrigin);
  var speed = parseFloat(bar.dataset.speed);
  var animator = viewer.animator;
  var dragging = false;
  var shown = {playing: null, text: null, max: null, hidden: null};

  function seek(tau) {
    animator.seek(tau);
    animator.display_progress(tau);
  }
  function playbackTime() {
    return Math.min(Math.max(animator.time || 0, 0), animator.duration || 0);
  }
  function render() {
    var hidden = animator.actions.length === 0;
    if (hidden !== shown.hidden) { bar.hidden = hidden; shown.hidden = hidden; }
    if (animator.duration !== shown.max) {
      slider.max = String(animator.duration);
      shown.max = animator.duration;
    }
    var tau = playbackTime();
    if (!dragging) { slider.value = String(tau); }
    var text = "t = " + (origin + speed * tau).toFixed(2) + " s";
    if (text !== shown.text) { readout.textContent = text; shown.text = text; }
    if (animator.playing !== shown.playing) {
      shown.playing = animator.playing;
      button.classList.toggle("mbs-playing", animator.playing);
      label.textContent = animator.playing ? "Pause" : "Play";
    }
  }
  button.addEventListener("click", function () {
    if (animator.playing) {
      animator.pause();
    } else {
      // at the end (the slider's value may round the duration): start again
      if (animator.duration > 0 && playbackTime() >= animator.duration - 1e-3) { seek(0); }
      animator.play();
    }
    render();
  });
  slider.addEventListener("input", function () {
    seek(parseFloat(slider.value));
    render();
  });
  slider.addEventListener("pointerdown", function () { dragging = true; });
  window.addEventListener("pointerup", function () { dragging = false; });
  window.addEventListener("pointercancel", function () { dragging = false; });
  function tick() {
    render();
    requestAnimationFrame(tick);
  }
  tick();
})();
"""


def playback_controls(time_origin: float = 0.0, speed: float = 1.0) -> tuple[str, str, str]:
    """The viewer page's playback overlay: ``(css, markup, script)``.

    A play/pause button, a slider over the animation's playback time and a read-out of the
    model time ``t = time_origin + speed * playback time`` [s], driven by meshcat's animator
    (the script expects the page's ``viewer``, a ``MeshCat.Viewer``; put it after the script
    that makes it). The overlay stays hidden while the scene has no animation.

    Parameters
    ----------
    time_origin : float
        Model time at the start of playback [s] (the animation's first frame time).
    speed : float
        Playback speed relative to real time, as given to :func:`animation_to_meshcat`.
    """
    t0, s = float(time_origin), float(speed)
    if not math.isfinite(t0):
        raise ValueError(f"`time_origin` must be finite, got {time_origin!r}")
    if not (math.isfinite(s) and s > 0.0):
        raise ValueError(f"`speed` must be finite and > 0, got {speed!r}")
    markup = _CONTROLS_HTML.format(time_origin=repr(t0), speed=repr(s))
    return _CONTROLS_CSS, markup, _CONTROLS_JS


_PAGE = """<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ margin: 0; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
{controls_css}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
{controls_html}
{viewer_scripts}
<script>
{controls_js}
</script>
</body>
</html>
"""

# The self-contained page's viewer: meshcat's script inlined, then the recorded commands.
_STATIC_VIEWER = """<script>
{meshcat_js}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {{
  // meshcat commands (msgpack, base64), applied in order
  var commands = [
{commands}
  ];
  for (var i = 0; i < commands.length; i++) {{
    var text = atob(commands[i]);
    var bytes = new Uint8Array(text.length);
    for (var j = 0; j < text.length; j++) {{ bytes[j] = text.charCodeAt(j); }}
    viewer.handle_command_bytearray(bytes);
  }}
}})();
</script>"""


def viewer_page(title: str, viewer_scripts: str, time_origin: float = 0.0,
                speed: float = 1.0) -> str:
    """A viewer page: the meshcat pane, ``viewer_scripts`` (the HTML that creates ``viewer``,
    a ``MeshCat.Viewer`` on the pane, and fills it) and the playback bar
    (:func:`playback_controls`) for a run starting at ``time_origin`` [s] played at
    ``speed``."""
    css, markup, script = playback_controls(time_origin, speed)
    return _PAGE.format(title=html_lib.escape(title), controls_css=css, controls_html=markup,
                        viewer_scripts=viewer_scripts, controls_js=script)


class _SceneRecorder:
    """An in-memory stand-in for meshcat's server window.

    ``meshcat.Visualizer(window=_SceneRecorder())`` accepts the usual calls; the recorder keeps
    the latest command per (kind, path[, property]) in the order given, as the meshcat server's
    scene tree does, and :meth:`get_scene` renders them into a self-contained page.
    """

    def __init__(
        self, title: str = "mbs viewer", time_origin: float = 0.0, speed: float = 1.0
    ) -> None:
        self.title = title
        playback_controls(time_origin, speed)  # checks them now, not when the page is written
        self.playback = (time_origin, speed)
        self._commands: dict[tuple[str, ...], bytes] = {}

    def _put(self, key: tuple[str, ...], packed: bytes) -> None:
        self._commands.pop(key, None)
        self._commands[key] = packed

    def send(self, command: Any) -> None:
        data = command.lower()
        kind = data["type"]
        path = data.get("path", "")
        packed = umsgpack.packb(data)
        if kind == "set_object":
            for key in [k for k in self._commands if k[0] == "set_property" and k[1] == path]:
                del self._commands[key]
            self._put((kind, path), packed)
        elif kind == "set_transform":
            self._put((kind, path), packed)
        elif kind == "set_property":
            self._put((kind, path, data["property"]), packed)
        elif kind == "set_animation":
            self._put((kind,), packed)
        elif kind == "delete":
            prefix = path.rstrip("/") + "/"
            for key in [
                k
                for k in self._commands
                if len(k) > 1 and (k[1] == path or k[1].startswith(prefix))
            ]:
                del self._commands[key]
            if path.strip("/"):
                self._put((kind, path), packed)
        else:
            raise ValueError(f"a static page cannot record meshcat command {kind!r}")

    def get_scene(self) -> str:
        js = _MESHCAT_JS.read_text(encoding="utf-8")
        if "</script" in js.lower():
            raise RuntimeError(f"{_MESHCAT_JS.name} contains '</script' and cannot be inlined")
        lines = ",\n".join(
            '"' + base64.b64encode(p).decode("ascii") + '"' for p in self._commands.values()
        )
        scripts = _STATIC_VIEWER.format(meshcat_js=js, commands=lines)
        return viewer_page(self.title, scripts, *self.playback)

    def close(self) -> None:
        """Nothing to release."""


def _static_visualizer(
    title: str, time_origin: float = 0.0, speed: float = 1.0
) -> meshcat.Visualizer:
    return meshcat.Visualizer(window=_SceneRecorder(title, time_origin, speed))


def export_html(
    objects: Sequence[VisualObject],
    animation: Animation,
    path: str | os.PathLike[str],
    *,
    title: str = "mbs viewer",
    **kw: Any,
) -> Path:
    """Write a self-contained, offline HTML page that plays the animation.

    The page inlines meshcat's JavaScript and the scene; it loads nothing else (checked with
    :func:`find_external_urls` before writing). It opens with a playback bar at the bottom
    (:func:`playback_controls`): play/pause, a time slider and the model time ``t = … s``. The
    file is written atomically.

    Parameters
    ----------
    objects, animation
        As for :func:`animation_to_meshcat`.
    path : path-like
        Output file; its directory must exist.
    title : str
        Page title.
    **kw
        Passed to :func:`animation_to_meshcat` (``speed``, ``max_fps``, ``loop``, ...).

    Returns
    -------
    Path
        The written file.
    """
    out = Path(path)
    vis = _static_visualizer(title, float(animation.times[0]), kw.get("speed", 1.0))
    animation_to_meshcat(vis, objects, animation, **kw)
    page = vis.static_html()
    external = find_external_urls(page)
    if external:
        raise RuntimeError(
            f"the page would load external resources and not work offline: {external[:5]}"
        )
    mode = (out.stat().st_mode & 0o777) if out.exists() else 0o644  # keep an old page's mode
    write_atomic(out, lambda f: f.write(page.encode("utf-8")), mode=mode, make_dirs=False)
    return out
