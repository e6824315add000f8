"""Writing a scene and its animation into a meshcat visualizer.

:func:`animation_to_meshcat` puts each :class:`~mbs.viz.animation.VisualObject` under
``bodies/<name>`` and each trace under ``traces/<name>``, sizes a ground grid and the world axes to
the scene, aims the camera, and turns the poses at the keyframes into one meshcat animation clip
per moving object, which the meshcat UI's "Animations" panel plays (play / pause / reset, a time
slider and a time-scale control), as does the playback bar of the pages of
:mod:`mbs.viz.html_export` and :mod:`mbs.viz.live`.

World frame: ``z`` up, metres, seconds; three.js, behind meshcat, is ``y`` up.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import meshcat
import meshcat.animation
import meshcat.geometry as mg
import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

from .animation import (
    Animation,
    Keyframes,
    VisualObject,
    animated_bounds,
    check_scene,
    keyframe_indices,
)

__all__ = ["animation_to_meshcat", "ground_grid"]

_BODIES = "bodies"
_TRACES = "traces"
_CAMERA_FOV_DEG = 75.0  # vertical field of view of meshcat's default camera
_DEFAULT_TRACE_COLOR = (1.0, 0.8, 0.1)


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
    """World axis-aligned bounds of all objects over the kept frames and of the traces (their
    finite points, :func:`~mbs.viz.animation.animated_bounds`); ±1 m when there are none."""
    lo, hi = animated_bounds(objects, animation, frames)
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
    objs = check_scene(objects, animation)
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
