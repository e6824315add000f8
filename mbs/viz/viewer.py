"""Replay of motions in the browser with meshcat.

The viewer knows nothing of the engine's model classes. It takes

* a list of :class:`VisualObject` — a named mesh in its own local frame, with a colour, and
* an :class:`Animation` — frame times and, per object name, the object's world pose at every
  frame as a homogeneous transform, plus optional polylines ("traces") such as the path of a
  point,

and turns them into a meshcat scene whose animation the meshcat UI plays: the "Animations" panel
has play / pause / reset, a time slider and a time-scale control.

Three ways out:

* :func:`animation_to_meshcat` writes the scene into any ``meshcat.Visualizer``;
* :func:`export_html` writes a self-contained page that works offline (the meshcat JavaScript
  and the scene are inlined; nothing is fetched);
* :func:`serve` starts a meshcat server on loopback and returns a :class:`LiveViewer`
  (``.url``, ``.close()``, a context manager); :func:`serve_forever` is the blocking form for a
  command line.

World frame: ``z`` up, metres, seconds.
"""

from __future__ import annotations

import base64
import html as html_lib
import math
import os
import queue
import re
import subprocess
import sys
import tempfile
import threading
import time
import weakref
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

import meshcat
import meshcat.animation
import meshcat.geometry as mg
import numpy as np
import trimesh
import umsgpack
import zmq
from scipy.spatial.transform import Rotation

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
    "serve",
    "serve_forever",
]

_BODIES = "bodies"
_TRACES = "traces"
_CAMERA_FOV_DEG = 75.0  # vertical field of view of meshcat's default camera
_DEFAULT_TRACE_COLOR = (1.0, 0.8, 0.1)
_ROTATION_TOL = 1e-6


# ----------------------------------------------------------------------------------------------
# Data handed to the viewer
# ----------------------------------------------------------------------------------------------


def _check_name(name: Any, what: str) -> str:
    if not isinstance(name, str) or not name:
        raise ValueError(f"{what} name must be a non-empty string, got {name!r}")
    parts = name.split("/")
    if any(p == "" for p in parts):
        raise ValueError(
            f"{what} name {name!r} must be a path like 'tower/seg03': no leading, trailing or "
            "doubled '/'"
        )
    if any(p in ("<object>", ".", "..") for p in parts):
        raise ValueError(f"{what} name {name!r} uses a reserved path component")
    return name


@dataclass
class VisualObject:
    """A mesh to draw, in the local frame of the object it belongs to.

    Attributes
    ----------
    name : str
        Unique path-like name, e.g. ``"tower/seg03"`` or ``"rotor"``. Poses are world
        transforms, so no name may be a parent path of another (``"tower"`` and
        ``"tower/seg03"`` cannot both exist).
    mesh : trimesh.Trimesh
        Geometry in the object's local frame [m]. If it carries face or vertex colours
        (``mesh.visual.kind`` is ``"face"`` or ``"vertex"``), those are drawn instead of
        ``color``.
    color : (3,) float
        RGB in ``0..1``.
    opacity : float
        ``0 < opacity <= 1``; below 1 the object is drawn transparent.
    """

    name: str
    mesh: trimesh.Trimesh
    color: tuple[float, float, float] = (0.7, 0.7, 0.7)
    opacity: float = 1.0

    def __post_init__(self) -> None:
        _check_name(self.name, "VisualObject")
        if not isinstance(self.mesh, trimesh.Trimesh):
            raise TypeError(
                f"VisualObject {self.name!r}: `mesh` must be a trimesh.Trimesh, "
                f"got {type(self.mesh).__name__}"
            )
        if len(self.mesh.faces) == 0:
            raise ValueError(f"VisualObject {self.name!r}: `mesh` has no faces")
        c = np.asarray(self.color, dtype=float)
        if c.shape != (3,) or not np.all((c >= 0.0) & (c <= 1.0)):
            raise ValueError(
                f"VisualObject {self.name!r}: `color` must be 3 numbers in 0..1 (RGB), "
                f"got {self.color!r}"
            )
        self.color = (float(c[0]), float(c[1]), float(c[2]))
        op = float(self.opacity)
        if not 0.0 < op <= 1.0:
            raise ValueError(
                f"VisualObject {self.name!r}: `opacity` must be in (0, 1], got {self.opacity!r}"
            )
        self.opacity = op


def _as_poses(name: str, value: Any, n_frames: int) -> np.ndarray:
    T = np.asarray(value, dtype=float)
    if T.shape != (n_frames, 4, 4):
        raise ValueError(
            f"poses[{name!r}] must have shape (F, 4, 4) = ({n_frames}, 4, 4), got {T.shape}"
        )
    bad = ~np.all(np.isfinite(T), axis=(1, 2))
    if bad.any():
        raise ValueError(f"poses[{name!r}] is not finite at frame {int(np.argmax(bad))}")
    bottom = np.abs(T[:, 3, :] - [0.0, 0.0, 0.0, 1.0]).max(axis=1)
    if (bottom > 1e-9).any():
        k = int(np.argmax(bottom > 1e-9))
        raise ValueError(
            f"poses[{name!r}][{k}] is not a homogeneous transform: its last row is "
            f"{T[k, 3].tolist()}, expected [0, 0, 0, 1]"
        )
    R = T[:, :3, :3]
    ortho = np.abs(np.einsum("fji,fjk->fik", R, R) - np.eye(3)).max(axis=(1, 2))
    det = np.linalg.det(R)
    bad = (ortho > _ROTATION_TOL) | (det < 0.0)
    if bad.any():
        k = int(np.argmax(bad))
        raise ValueError(
            f"poses[{name!r}][{k}]: the upper-left 3x3 block is not a rotation "
            f"(|RᵀR - I| = {ortho[k]:.3g}, det = {det[k]:.6g}); poses must be rigid transforms"
        )
    return T


@dataclass
class Animation:
    """World poses of visual objects over time.

    Attributes
    ----------
    times : (F,) float
        Frame times [s], strictly increasing.
    poses : dict[str, (F, 4, 4) float]
        Per object name, the homogeneous transform local → world at each frame. Objects that
        are not listed stay at the identity pose.
    traces : dict[str, (N, 3) float]
        Optional polylines drawn as line segments in world coordinates [m], e.g. the path of a
        point over the run. A trace named like an object takes that object's colour.
    """

    times: np.ndarray
    poses: dict[str, np.ndarray]
    traces: dict[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        t = np.asarray(self.times, dtype=float)
        if t.ndim != 1 or t.size < 1:
            raise ValueError(f"`times` must be a 1-D array with >= 1 entry, got shape {t.shape}")
        if not np.all(np.isfinite(t)):
            raise ValueError("`times` must be finite")
        if t.size > 1 and not np.all(np.diff(t) > 0.0):
            k = int(np.argmax(~(np.diff(t) > 0.0)))
            raise ValueError(
                f"`times` must be strictly increasing; times[{k}] = {t[k]!r} >= "
                f"times[{k + 1}] = {t[k + 1]!r}"
            )
        self.times = t
        if not isinstance(self.poses, Mapping):
            raise TypeError(f"`poses` must be a dict name -> (F, 4, 4), got {type(self.poses)}")
        self.poses = {
            _check_name(k, "pose"): _as_poses(k, v, t.size) for k, v in self.poses.items()
        }
        traces = {} if self.traces is None else self.traces
        if not isinstance(traces, Mapping):
            raise TypeError(f"`traces` must be a dict name -> (N, 3), got {type(traces)}")
        checked = {}
        for k, v in traces.items():
            _check_name(k, "trace")
            p = np.asarray(v, dtype=float)
            if p.ndim != 2 or p.shape[1] != 3 or p.shape[0] < 2:
                raise ValueError(f"traces[{k!r}] must have shape (N, 3) with N >= 2, got {p.shape}")
            if not np.all(np.isfinite(p)):
                raise ValueError(f"traces[{k!r}] must be finite")
            checked[k] = p
        self.traces = checked

    @property
    def n_frames(self) -> int:
        """Number of frames F."""
        return int(self.times.size)

    @property
    def duration(self) -> float:
        """``times[-1] - times[0]`` [s]."""
        return float(self.times[-1] - self.times[0])


def _check_scene(objects: Sequence[VisualObject], animation: Animation) -> list[VisualObject]:
    objs = list(objects)
    if not all(isinstance(o, VisualObject) for o in objs):
        bad = next(o for o in objs if not isinstance(o, VisualObject))
        raise TypeError(f"`objects` must hold VisualObject items, got {type(bad).__name__}")
    if not isinstance(animation, Animation):
        raise TypeError(f"`animation` must be an Animation, got {type(animation).__name__}")
    names = [o.name for o in objs]
    seen: set[str] = set()
    for n in names:
        if n in seen:
            raise ValueError(f"object name {n!r} is used twice; names must be unique")
        seen.add(n)
    for n in sorted(seen):
        parts = n.split("/")
        for i in range(1, len(parts)):
            parent = "/".join(parts[:i])
            if parent in seen:
                raise ValueError(
                    f"object name {parent!r} is a parent path of {n!r}; poses are world "
                    f"transforms, so rename one of them (e.g. {parent + '/base'!r})"
                )
    unknown = sorted(set(animation.poses) - seen)
    if unknown:
        raise ValueError(
            f"animation has poses for unknown object(s) {unknown}; valid names: {sorted(seen)}"
        )
    return objs


# ----------------------------------------------------------------------------------------------
# Keyframes
# ----------------------------------------------------------------------------------------------


class Keyframes(NamedTuple):
    """The frames kept for playback.

    Attributes
    ----------
    indices : (K,) int
        Indices into ``Animation.times`` of the kept frames.
    times : (K,) float
        Playback times of the kept frames, ``(times[indices] - times[0]) / speed`` [s].
    """

    indices: np.ndarray
    times: np.ndarray


def keyframe_indices(
    times: Sequence[float], speed: float = 1.0, max_fps: float = 30.0
) -> Keyframes:
    """Choose frames so that playback shows at most ``max_fps`` frames per second.

    Playback time is ``(t - t[0]) / speed``: ``speed = 1`` is real time, ``2`` twice as fast.
    Frames are kept greedily from the first, each at least ``1/max_fps`` of playback time after
    the previous one; the last frame is always kept (replacing the previously kept one if the two
    would be closer than ``1/max_fps``).
    """
    t = np.asarray(times, dtype=float)
    if t.ndim != 1 or t.size < 1:
        raise ValueError(f"`times` must be a 1-D array with >= 1 entry, got shape {t.shape}")
    s = float(speed)
    if not np.isfinite(s) or s <= 0.0:
        raise ValueError(f"`speed` must be finite and > 0, got {speed!r}")
    fps = float(max_fps)
    if not np.isfinite(fps) or fps <= 0.0:
        raise ValueError(f"`max_fps` must be finite and > 0, got {max_fps!r}")
    tau = (t - t[0]) / s
    gap = (1.0 / fps) * (1.0 - 1e-9)
    kept = [0]
    for i in range(1, t.size):
        if tau[i] - tau[kept[-1]] >= gap:
            kept.append(i)
    last = t.size - 1
    if kept[-1] != last:
        # The last frame is closer than 1/max_fps to the last kept one: take its place (its
        # gap to the one before is then larger still), unless the first frame would go.
        if len(kept) > 1:
            kept[-1] = last
        else:
            kept.append(last)
    idx = np.array(kept, dtype=int)
    return Keyframes(idx, tau[idx])


# ----------------------------------------------------------------------------------------------
# Scene construction
# ----------------------------------------------------------------------------------------------


def _hex_color(rgb: Sequence[float]) -> int:
    r, g, b = (int(round(255 * float(np.clip(c, 0.0, 1.0)))) for c in rgb)
    return (r << 16) | (g << 8) | b


def _mesh_geometry(mesh: trimesh.Trimesh) -> tuple[mg.TriangularMeshGeometry, bool]:
    """meshcat geometry for a mesh, and whether it carries per-vertex colours."""
    kind = getattr(mesh.visual, "kind", None)
    if kind == "face":
        tri = mesh.vertices[mesh.faces].reshape(-1, 3)
        faces = np.arange(tri.shape[0]).reshape(-1, 3)
        rgb = np.repeat(np.asarray(mesh.visual.face_colors)[:, :3], 3, axis=0) / 255.0
        return mg.TriangularMeshGeometry(tri, faces, color=rgb), True
    if kind == "vertex":
        rgb = np.asarray(mesh.visual.vertex_colors)[:, :3] / 255.0
        return mg.TriangularMeshGeometry(mesh.vertices, mesh.faces, color=rgb), True
    # Split the surface at sharp edges so that the browser's vertex normals are smooth on
    # curved faces and crisp on edges.
    smooth = trimesh.graph.smooth_shade(mesh, angle=np.radians(30.0))
    return mg.TriangularMeshGeometry(smooth.vertices, smooth.faces), False


def _quaternions_xyzw(R: np.ndarray) -> np.ndarray:
    """Unit quaternions (x, y, z, w) of rotation matrices (F, 3, 3), sign-continuous in F."""
    q = Rotation.from_matrix(R).as_quat()  # scalar last, as three.js wants
    for k in range(1, q.shape[0]):
        if np.dot(q[k], q[k - 1]) < 0.0:
            q[k] = -q[k]
    return q


def _scene_bounds(
    objects: Sequence[VisualObject], animation: Animation, frames: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """World axis-aligned bounds of all objects over the kept frames and of the traces."""
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for o in objects:
        b = o.mesh.bounds
        corners = np.array(
            [[b[i, 0], b[j, 1], b[k, 2]] for i in (0, 1) for j in (0, 1) for k in (0, 1)]
        )
        T = animation.poses.get(o.name)
        T = np.eye(4)[None] if T is None else T[frames]
        pts = np.einsum("fij,cj->fci", T[:, :3, :3], corners) + T[:, None, :3, 3]
        lo = np.minimum(lo, pts.reshape(-1, 3).min(axis=0))
        hi = np.maximum(hi, pts.reshape(-1, 3).max(axis=0))
    for p in animation.traces.values():
        lo = np.minimum(lo, p.min(axis=0))
        hi = np.maximum(hi, p.max(axis=0))
    if not np.all(np.isfinite(lo)):
        lo, hi = -np.ones(3), np.ones(3)
    return lo, hi


def _nice_step(raw: float) -> float:
    """Smallest of 1, 2, 5 × 10^k that is >= ``raw``."""
    k = math.floor(math.log10(raw))
    for m in (1.0, 2.0, 5.0, 10.0):
        if m * 10.0**k >= raw * (1.0 - 1e-12):
            return m * 10.0**k
    return 10.0 ** (k + 1)  # pragma: no cover - the loop always returns


def ground_grid(half_size: float, spacing: float) -> mg.LineSegments:
    """A square grid of lines in the plane ``z = 0`` centred on the origin.

    Lines lie every ``spacing`` [m] out to ``±half_size`` [m] (rounded up to a whole number of
    cells); the two lines through the origin are darker.
    """
    n = max(1, math.ceil(half_size / spacing - 1e-9))
    h = n * spacing
    ticks = spacing * np.arange(-n, n + 1)
    segments = []
    colours = []
    for c in ticks:
        shade = [0.27, 0.27, 0.27] if abs(c) < 0.5 * spacing else [0.6, 0.6, 0.6]
        segments += [[c, -h, 0.0], [c, h, 0.0], [-h, c, 0.0], [h, c, 0.0]]
        colours += [shade] * 4
    return mg.LineSegments(
        mg.PointsGeometry(
            np.array(segments, dtype=np.float32).T, color=np.array(colours, dtype=np.float32).T
        ),
        mg.LineBasicMaterial(vertexColors=True),
    )


def _set_view(
    vis: meshcat.Visualizer, lo: np.ndarray, hi: np.ndarray, grid: bool, axes: bool, camera: bool
) -> None:
    centre = 0.5 * (lo + hi)
    radius = max(0.5 * float(np.linalg.norm(hi - lo)), 1e-3)
    reach = max(
        float(np.max(np.abs(np.concatenate([lo[:2], hi[:2]])))), 0.5 * (hi[2] - lo[2]), 1e-3
    )
    # A grid just larger than the scene's footprint (about 12 cells each side of the origin),
    # drawn in place of meshcat's fixed 20 m grid with 0.5 m cells.
    half = 1.2 * reach
    spacing = _nice_step(half / 12.0)
    vis["/Grid"].set_object(ground_grid(half, spacing))
    vis["/Grid"].set_property("visible", bool(grid))
    # meshcat's axes helper is 0.5 m long; make it about a sixth of the grid.
    axes_scale = max(spacing, half / 6.0) / 0.5
    vis["/Axes"].set_property("visible", bool(axes))
    vis["/Axes"].set_property("scale", [axes_scale] * 3)
    if not camera:
        return
    distance = 1.1 * radius / math.sin(math.radians(_CAMERA_FOV_DEG) / 2.0)
    direction = np.array([1.0, 0.6, 0.45])
    offset = distance * direction / np.linalg.norm(direction)
    # The orbit controls circle the origin of /Cameras/default; the camera sits in a child
    # frame rotated to three.js' y-up axes, where world (x, y, z) reads (x, z, -y).
    vis["/Cameras/default"].set_transform(_translation(centre))
    cam = vis["/Cameras/default/rotated/<object>"]
    cam.set_property("position", [float(offset[0]), float(offset[2]), float(-offset[1])])
    cam.set_property("near", max(1e-4, 0.005 * distance))
    cam.set_property("far", float(20.0 * (distance + radius + half)))


def _translation(p: Sequence[float]) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = p
    return T


def animation_to_meshcat(
    vis: meshcat.Visualizer,
    objects: Sequence[VisualObject],
    animation: Animation,
    speed: float = 1.0,
    max_fps: float = 30.0,
    *,
    play: bool = True,
    loop: bool = False,
    grid: bool = True,
    axes: bool = True,
    camera: bool = True,
    trace_color: tuple[float, float, float] = _DEFAULT_TRACE_COLOR,
) -> Keyframes:
    """Write objects and their animation into a meshcat visualizer.

    Objects go to ``vis["bodies/<name>"]``, traces to ``vis["traces/<name>"]``. The animation
    becomes one meshcat animation clip per moving object, with keyframes at the frames chosen by
    :func:`keyframe_indices`, so the meshcat UI's time slider shows playback time.

    Parameters
    ----------
    vis : meshcat.Visualizer
        Target (a live server's visualizer, or the in-memory one behind :func:`export_html`).
    objects : sequence of VisualObject
    animation : Animation
    speed : float
        Playback speed relative to real time (``2`` plays twice as fast).
    max_fps : float
        Upper bound on keyframes per second of playback time.
    play : bool
        Start playing when the page opens.
    loop : bool
        Repeat forever instead of once (for mode shapes).
    grid, axes : bool
        Show the ground grid (plane ``z = 0``, centred on the origin, with a 1-2-5 spacing) and
        the world axes at the origin, both sized to the scene.
    camera : bool
        Aim the camera at the scene's bounding box.
    trace_color : (3,) float
        RGB of traces that are not named after an object.

    Returns
    -------
    Keyframes
        The frames used and their playback times.
    """
    objs = _check_scene(objects, animation)
    keys = keyframe_indices(animation.times, speed=speed, max_fps=max_fps)
    colors = {o.name: o.color for o in objs}
    body_root = vis[_BODIES]
    for o in objs:
        geometry, vertex_colors = _mesh_geometry(o.mesh)
        material = mg.MeshLambertMaterial(
            color=0xFFFFFF if vertex_colors else _hex_color(o.color),
            opacity=o.opacity,
            vertexColors=vertex_colors,
        )
        node = body_root[o.name]
        node.set_object(geometry, material)
        T = animation.poses.get(o.name)
        node.set_transform(np.eye(4) if T is None else T[0])
    for name, pts in animation.traces.items():
        rgb = colors.get(name, trace_color)
        line = mg.Line(
            mg.PointsGeometry(np.ascontiguousarray(pts.T, dtype=np.float32)),
            mg.LineBasicMaterial(color=_hex_color(rgb)),
        )
        vis[_TRACES][name].set_object(line)
    _set_view(
        vis, *_scene_bounds(objs, animation, keys.indices), grid=grid, axes=axes, camera=camera
    )

    fps = float(max_fps)
    frame_numbers = [float(f) for f in keys.times * fps]
    anim = meshcat.animation.Animation(default_framerate=fps)
    for name, T in animation.poses.items():
        Tk = T[keys.indices]
        quats = _quaternions_xyzw(Tk[:, :3, :3])
        clip = meshcat.animation.AnimationClip(fps=fps)
        clip.tracks["position"] = meshcat.animation.AnimationTrack(
            "position", "vector3", list(frame_numbers), [p.tolist() for p in Tk[:, :3, 3]]
        )
        clip.tracks["quaternion"] = meshcat.animation.AnimationTrack(
            "quaternion", "quaternion", list(frame_numbers), [q.tolist() for q in quats]
        )
        anim.clips[body_root[name].path] = clip
    if anim.clips:
        vis.set_animation(anim, play=play, repetitions=math.inf if loop else 1)
    return keys


def mode_shape_animation(
    frame: Callable[[float], Mapping[str, Any]],
    *,
    frequency: float = 1.0,
    cycles: int = 2,
    frames_per_cycle: int = 32,
    traces: Mapping[str, Any] | None = None,
) -> Animation:
    """An animation of a periodic motion, e.g. an eigenmode, at an apparent frequency.

    ``frame(phase)`` returns the poses (name → (4, 4)) at ``phase`` [rad]; for mode ``i`` of
    shape ``phi`` a caller typically poses the model at ``q0 + a·sin(phase)·phi`` with an
    amplitude ``a`` chosen to make the deflection visible. The result plays ``cycles`` periods at
    ``frequency`` [Hz] of playback time whatever the mode's true frequency; its last frame
    (``phase = 2π·cycles``) equals the first, so it loops seamlessly (pass ``loop=True`` to
    :func:`animation_to_meshcat` / :func:`export_html`).

    Parameters
    ----------
    frame : callable
        ``frame(phase: float) -> dict[str, (4, 4)]``, the same names at every phase.
    frequency : float
        Apparent frequency [Hz].
    cycles : int
        Number of periods (>= 1).
    frames_per_cycle : int
        Frames per period (>= 4).
    traces : dict, optional
        Passed to :class:`Animation`.
    """
    f = float(frequency)
    if not np.isfinite(f) or f <= 0.0:
        raise ValueError(f"`frequency` must be finite and > 0 [Hz], got {frequency!r}")
    if isinstance(cycles, bool) or not isinstance(cycles, (int, np.integer)) or cycles < 1:
        raise ValueError(f"`cycles` must be an integer >= 1, got {cycles!r}")
    if (
        isinstance(frames_per_cycle, bool)
        or not isinstance(frames_per_cycle, (int, np.integer))
        or frames_per_cycle < 4
    ):
        raise ValueError(f"`frames_per_cycle` must be an integer >= 4, got {frames_per_cycle!r}")
    if not callable(frame):
        raise TypeError("`frame` must be a callable frame(phase) -> dict of (4, 4) poses")
    n = int(cycles) * int(frames_per_cycle) + 1
    phases = 2.0 * np.pi * np.arange(n) / int(frames_per_cycle)
    per_frame = []
    names: list[str] | None = None
    for k, ph in enumerate(phases):
        poses = frame(float(ph))
        if not isinstance(poses, Mapping):
            raise TypeError(
                f"frame({ph:.6g}) must return a dict name -> (4, 4), got {type(poses).__name__}"
            )
        if names is None:
            names = list(poses)
        elif set(poses) != set(names):
            raise ValueError(
                f"frame(phase) must return the same names at every phase; at frame {k} got "
                f"{sorted(poses)}, expected {sorted(names)}"
            )
        per_frame.append(poses)
    stacked = {
        name: np.stack([np.asarray(p[name], dtype=float) for p in per_frame])
        for name in (names or [])
    }
    return Animation(times=phases / (2.0 * np.pi * f), poses=stacked, traces=dict(traces or {}))


# ----------------------------------------------------------------------------------------------
# Self-contained HTML
# ----------------------------------------------------------------------------------------------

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


def _write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file in the same directory."""
    directory = path.parent
    if not directory.is_dir():
        raise FileNotFoundError(f"directory does not exist: {str(directory)!r}")
    mode = (path.stat().st_mode & 0o777) if path.exists() else 0o644
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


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
    _write_atomic(out, page)
    return out


# ----------------------------------------------------------------------------------------------
# Live server
# ----------------------------------------------------------------------------------------------

# Runs in a child process: meshcat's server, with its web server bound to one address and both
# ports chosen by the operating system (no race between choosing a free port and binding it).
_SERVER_SCRIPT = r"""
import os, signal, sys, threading, time
import tornado.httpserver, tornado.netutil, zmq
from meshcat.servers.zmqserver import ZMQWebSocketBridge

host, port, url_host, parent = sys.argv[1], int(sys.argv[2]), sys.argv[3], int(sys.argv[4])

def watch_parent():
    # Exit when the process that started the server is gone, so no server is left behind.
    while os.getppid() == parent:
        time.sleep(0.5)
    os._exit(0)

threading.Thread(target=watch_parent, daemon=True).start()

class Bridge(ZMQWebSocketBridge):
    def make_app(self):
        app = super().make_app()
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

def stop(signum, frame):
    raise SystemExit(0)

signal.signal(signal.SIGTERM, stop)
try:
    bridge.run()
except KeyboardInterrupt:
    pass
"""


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
    **kw: Any,
) -> LiveViewer:
    """Start a meshcat server, load the scene into it and return a :class:`LiveViewer`.

    The web server listens on ``host`` only (loopback by default; ``"0.0.0.0"`` opts in to all
    interfaces) at ``port``, or at a free port the operating system picks when ``port`` is
    ``None``. The control channel always listens on loopback.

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
    **kw
        Passed to :func:`animation_to_meshcat`.
    """
    objs = _check_scene(objects, animation)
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
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=log,
        start_new_session=True,
    )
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


def serve_forever(
    objects: Sequence[VisualObject],
    animation: Animation,
    host: str = "127.0.0.1",
    port: int | None = None,
    *,
    open_browser: bool = False,
    **kw: Any,
) -> None:
    """Serve the scene, print its URL and block until Ctrl-C (then stop the server).

    For a command line: ``serve_forever(objects, animation)``. ``open_browser`` opens the page
    in the default browser. Other arguments as for :func:`serve`.
    """
    with serve(objects, animation, host=host, port=port, **kw) as live:
        print(f"Viewer at {live.url}  (Ctrl-C to stop)", flush=True)
        if open_browser:
            import webbrowser

            webbrowser.open(live.url, new=2)
        try:
            while live.running:
                time.sleep(0.5)
        except KeyboardInterrupt:
            return
        raise RuntimeError(
            f"the meshcat server stopped unexpectedly (exit code {live.process.returncode})"
        )
