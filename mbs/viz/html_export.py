"""A self-contained, offline HTML page that plays a scene: meshcat's JavaScript and the scene's
commands inlined, nothing fetched.

:class:`_SceneRecorder` stands in for meshcat's server and keeps the commands a live server would
hold; :func:`export_html` renders them into the page, checks it with :func:`find_external_urls`
and writes it atomically.
"""

from __future__ import annotations

import base64
import html as html_lib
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

__all__ = ["export_html", "find_external_urls"]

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


_PAGE = """<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ margin: 0; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<script>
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
</script>
</body>
</html>
"""


class _SceneRecorder:
    """An in-memory stand-in for meshcat's server window.

    ``meshcat.Visualizer(window=_SceneRecorder())`` accepts the usual calls; the recorder keeps
    the latest command per (kind, path[, property]) in the order given, as the meshcat server's
    scene tree does, and :meth:`get_scene` renders them into a self-contained page.
    """

    def __init__(self, title: str = "mbs viewer") -> None:
        self.title = title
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
        return _PAGE.format(title=html_lib.escape(self.title), meshcat_js=js, commands=lines)

    def close(self) -> None:
        """Nothing to release."""


def _static_visualizer(title: str) -> meshcat.Visualizer:
    return meshcat.Visualizer(window=_SceneRecorder(title))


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
    :func:`find_external_urls` before writing). The file is written atomically.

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
    vis = _static_visualizer(title)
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
