"""Replay of motions in the browser with meshcat: the viewer's public API in one place.

The viewer knows nothing of the engine's model classes. It takes

* a list of :class:`VisualObject` — a named mesh in its own local frame, with a colour, and
* an :class:`Animation` — frame times and, per object name, the object's world pose at every
  frame as a homogeneous transform, plus optional polylines ("traces") such as the path of a
  point,

(both in :mod:`mbs.viz.animation`, with :func:`keyframe_indices` and
:func:`mode_shape_animation`) and turns them into a meshcat scene whose animation the meshcat UI
plays. The pages of :func:`export_html` and :func:`serve` open with a playback bar (a play/pause
button, a time slider and the model time, :func:`playback_controls`); meshcat's own "Animations"
panel (play / pause / reset, a time slider, a time-scale control) stays in step with it.

Three ways out:

* :func:`animation_to_meshcat` (:mod:`mbs.viz.to_meshcat`) writes the scene into any
  ``meshcat.Visualizer``;
* :func:`export_html` (:mod:`mbs.viz.html_export`) writes a self-contained page that works
  offline (the meshcat JavaScript and the scene are inlined; nothing is fetched);
* :func:`serve` (:mod:`mbs.viz.live`) starts a meshcat server on loopback and returns a
  :class:`LiveViewer` (``.url``, ``.close()``, a context manager); :func:`serve_forever` is the
  blocking form for a command line.

World frame: ``z`` up, metres, seconds.
"""

from __future__ import annotations

from .animation import Animation, Keyframes, VisualObject, keyframe_indices, mode_shape_animation
from .html_export import export_html, find_external_urls, playback_controls
from .live import LiveViewer, serve, serve_forever
from .to_meshcat import animation_to_meshcat, ground_grid

__all__ = [
    "Animation",
    "Keyframes",
    "LiveViewer",
    "VisualObject",
    "animation_to_meshcat",
    "export_html",
    "find_external_urls",
    "ground_grid",
    "keyframe_indices",
    "mode_shape_animation",
    "playback_controls",
    "serve",
    "serve_forever",
]
