"""The data the viewer draws: named meshes, their world poses over time, and the keyframes
that playback shows.

* :class:`VisualObject` — a named mesh in its own local frame, with a colour;
* :class:`Animation` — frame times and, per object name, the object's world pose at every frame
  as a homogeneous transform, plus optional polylines ("traces") such as the path of a point;
* :func:`animated_bounds` — the world bounds of posed objects and traces over the frames, for
  sizing the ground and aiming the camera;
* :func:`keyframe_indices` — the frames kept so that playback shows at most ``max_fps`` frames
  per second;
* :func:`mode_shape_animation` — a looping animation of a periodic motion such as an eigenmode.

Nothing here depends on meshcat. World frame: ``z`` up, metres, seconds.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np
import trimesh

__all__ = [
    "Animation",
    "Keyframes",
    "VisualObject",
    "animated_bounds",
    "check_scene",
    "keyframe_indices",
    "mode_shape_animation",
]

_ROTATION_TOL = 1e-6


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


def check_scene(objects: Sequence[VisualObject], animation: Animation) -> list[VisualObject]:
    """``objects`` as a list, after checking that they and ``animation`` fit together: unique
    names, none a parent path of another, and poses only for objects in the list."""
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


def animated_bounds(
    objects: Sequence[VisualObject],
    animation: Animation,
    frames: np.ndarray | None = None,
    *,
    exclude: Sequence[str] = (),
    limit: float = math.inf,
) -> tuple[np.ndarray, np.ndarray]:
    """World axis-aligned bounds ``(lo, hi)`` [m] of the objects posed at the frames, and of the
    traces.

    The bounds take the corners of each object's mesh box at every frame in ``frames`` (all
    frames when None; objects without poses stay where they are) and every trace point. Points
    that are not finite or have a coordinate beyond ``±limit`` [m] are left out, so the bounds
    are finite and within ``±limit``; objects named in ``exclude`` are left out too. When no
    point remains, ``lo`` is ``+inf`` and ``hi`` is ``-inf``.
    """
    skip = set(exclude)
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    chunks: list[np.ndarray] = []
    for o in objects:
        if o.name in skip:
            continue
        corners = trimesh.bounds.corners(o.mesh.bounds)
        T = animation.poses.get(o.name)
        if T is None:
            chunks.append(corners)
            continue
        if frames is not None:
            T = T[frames]
        with np.errstate(over="ignore", invalid="ignore"):
            pts = np.einsum("fij,cj->fci", T[:, :3, :3], corners) + T[:, None, :3, 3]
        chunks.append(pts.reshape(-1, 3))
    chunks += list(animation.traces.values())
    for pts in chunks:
        ok = np.all(np.isfinite(pts) & (np.abs(pts) <= limit), axis=1)
        if ok.any():
            lo = np.minimum(lo, pts[ok].min(axis=0))
            hi = np.maximum(hi, pts[ok].max(axis=0))
    return lo, hi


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
