"""From a compiled model and a result to the browser: the animation, its page, ``mbs view``.

:mod:`mbs.viz.viewer` knows nothing of models; this module and :mod:`mbs.viz.objects` are the
bridge. :mod:`mbs.viz.objects` turns a :class:`~mbs.core.compiled.CompiledModel` into
:class:`~mbs.viz.viewer.VisualObject` meshes (what is drawn and how objects are named is told
there); this module turns a :class:`~mbs.solve.result.Result` into an
:class:`~mbs.viz.viewer.Animation` of their world poses, computed by the engine's own kinematics
kernel (:func:`mbs.core.kernels.kinematics`), writes it as a page, adds bodies from meshes and
animates mode shapes.

Displacement magnification (``scale``): vibration amplitudes of millimetres on a model of metres
do not show at true scale. A scale factor ``s`` multiplies the **translational coordinates**
about their values in the model's reference configuration ``cm.q0``:
``q_drawn = q0 + s·(q − q0)`` for prismatic joint displacements and the x, y, z of free joints.
Revolute angles and free-joint rotations are never scaled, so a spinning rotor spins at its true
rate. A scalar applies to every free (not prescribed) translational coordinate; prescribed ones
(ground motion) are drawn as given unless named in a ``{coordinate: factor}`` mapping. Everything
attached to the bodies — visuals, points, spring coils, traces — follows the magnified poses.

Diverged results: a run that diverged still gets its page. Only the leading samples whose time
and coordinates are all finite are drawn; positions beyond ``±MAX_EXTENT·L`` [m] from the
origin (:data:`mbs.viz.objects.MAX_EXTENT`) are clipped there, and frames from the first one
whose poses are still not finite are dropped. The page title says what was left out, and the
ground, camera and traces are sized from the finite, clipped positions
(:func:`mbs.viz.animation.animated_bounds`).

World frame: ``z`` up, metres, seconds.
"""


from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from ..base.codes import FREE, PRISMATIC
from ..base.errors import ModelError
from ..solve.result import Result
from . import geometry
from .animation import animated_bounds
from .objects import (
    MAX_EXTENT,
    PALETTE,
    SPRING_COILS,
    Scene,
    build_scene,
    ground_objects,
    model_size,
    nice_floor,
    path_part,
    point_positions,
    rest_poses,
    scene_objects,
    world_poses,
)
from .viewer import Animation, export_html, keyframe_indices

__all__ = [
    "PALETTE",
    "SPRING_COILS",
    "add_mesh_body",
    "auto_scale",
    "export_result_html",
    "finite_samples",
    "result_animation",
    "scene_objects",
]

TRACE_COLOR = (0.86, 0.10, 0.16)
MAX_TRACE_POINTS = 20_000


# ----------------------------------------------------------------------------------------------
# Animation
# ----------------------------------------------------------------------------------------------


def _translational_coordinates(cm) -> dict[str, int]:
    """Names → position indices of prismatic displacements, free-joint x, y, z and the modal
    coordinates of flexible bodies (their elastic displacements)."""
    m = cm.arrays
    out = {}
    for b in range(m.nb):
        qa = int(m.qadr[b])
        if m.jtype[b] == PRISMATIC:
            out[cm.q_names[qa]] = qa
        elif m.jtype[b] == FREE:
            for k in range(3):
                out[cm.q_names[qa + k]] = qa + k
        for k in range(int(m.body_ne[b])):
            out[cm.q_names[m.body_eq[b] + k]] = int(m.body_eq[b]) + k
    return out


def _deformed_nodes(cm, b: int, q: np.ndarray, r: np.ndarray, A: np.ndarray) -> np.ndarray:
    """World positions (F, N, 3) of flexible body b's nodes: r_b + A_b·(s_k + Φ_k·η)."""
    fb = cm.flexible[cm.body_names[b]]
    eq, ne = int(cm.arrays.body_eq[b]), int(cm.arrays.body_ne[b])
    eta = q[:, eq:eq + ne]  # (F, ne)
    u = fb.positions[None, :, :] + np.einsum("kai,fi->fka", fb.phi, eta)
    return r[:, b, None, :] + np.einsum("fab,fkb->fka", A[:, b], u)


def _scale_factors(cm, scale: float | Mapping[str, float] | None) -> np.ndarray:
    """Per-position-coordinate factors (nq,) for ``q0 + s·(q − q0)``."""
    factors = np.ones(cm.arrays.nq)
    if scale is None:
        return factors
    trans = _translational_coordinates(cm)
    if isinstance(scale, Mapping):
        for name, s in scale.items():
            if name not in trans:
                kind = "not a coordinate" if name not in cm.q_names else "not translational"
                raise ValueError(
                    f"scale: {name!r} is {kind}; only prismatic displacements and free-joint "
                    f"x, y, z are scaled. Valid names: {list(trans)}"
                )
            factors[trans[name]] = _factor(s, f"scale[{name!r}]")
        return factors
    s = _factor(scale, "scale")
    prescribed = {int(i) for i in cm.arrays.presc_q}
    for i in trans.values():
        if i not in prescribed:
            factors[i] = s
    return factors


def _factor(value: Any, what: str) -> float:
    try:
        s = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{what} must be a number, got {value!r}") from None
    if not np.isfinite(s) or s <= 0.0:
        raise ValueError(f"{what} must be finite and > 0, got {value!r}")
    return s


def auto_scale(cm, result, fraction: float = 0.2) -> float:
    """A magnification that makes small displacements visible: 1 when the largest excursion of
    a free translational coordinate from its reference value ``cm.q0`` already exceeds 5 % of
    the model size L, otherwise the largest 1-2-5 number that draws it at most ``fraction``·L.
    Only the finite leading samples count (:func:`finite_samples`).
    """
    _check_result(cm, result)
    trans = _translational_coordinates(cm)
    prescribed = {int(i) for i in cm.arrays.presc_q}
    idx = [i for i in trans.values() if i not in prescribed]
    q = np.asarray(result.q, dtype=float)[:finite_samples(result)]
    if not idx or q.shape[0] == 0:
        return 1.0
    excursion = float(np.max(np.abs(q[:, idx] - cm.q0[idx])))
    L = _build_scene_size(cm)
    if excursion <= 0.0 or excursion >= 0.05 * L:
        return 1.0
    return max(1.0, nice_floor(fraction * L / excursion))


def _build_scene_size(cm) -> float:
    r0, A0 = rest_poses(cm)
    return model_size(cm, r0, A0)


def finite_samples(result) -> int:
    """The number of leading samples of ``result`` whose time and coordinates are all finite
    (the part of a diverged run that can be drawn)."""
    t = np.asarray(result.t, dtype=float)
    q = np.asarray(result.q, dtype=float).reshape(t.size, -1)
    bad = ~(np.isfinite(t) & np.all(np.isfinite(q), axis=1))
    return int(np.argmax(bad)) if bad.any() else int(t.size)


def _finite_part(result) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Times (n,) [s] and coordinates (n, nq) of the finite leading samples, and a note for
    the title when samples were left out; ``ValueError`` when not even the first is finite."""
    n = finite_samples(result)
    t, q = np.asarray(result.t, dtype=float), np.asarray(result.q, dtype=float)
    if n == 0:
        raise ValueError("the result has no finite sample to animate: its first sample "
                         f"(t = {t[0]:g} s) is not finite")
    notes = []
    if n < t.size:
        at = f"t = {t[n]:.4g} s" if np.isfinite(t[n]) else f"sample {n}"
        notes.append(f"not finite from {at} on: shown to t = {t[n - 1]:.4g} s")
    return t[:n], q[:n], notes


def _check_result(cm, result) -> None:
    names = list(result.coord_names)
    if names != list(cm.q_names):
        raise ValueError(f"the result's coordinates {names} are not those of model "
                         f"'{cm.name}' {list(cm.q_names)}")
    if result.q.ndim != 2 or result.q.shape[1] != cm.arrays.nq:
        raise ValueError(f"result.q must have shape (nt, {cm.arrays.nq}), got {result.q.shape}")
    if result.t.size == 0:
        raise ValueError("the result has no samples to animate")


def _frame_indices(n: int, max_frames: int | None) -> np.ndarray:
    if max_frames is None:
        return np.arange(n)
    if isinstance(max_frames, bool) or not isinstance(max_frames, (int, np.integer)) \
            or max_frames < 2:
        raise ValueError(f"max_frames must be an integer >= 2, got {max_frames!r}")
    if n <= max_frames:
        return np.arange(n)
    return np.unique(np.round(np.linspace(0, n - 1, int(max_frames))).astype(int))


def _align_z(u: np.ndarray) -> np.ndarray:
    """Rotations (F, 3, 3) whose third column is the unit vector u (F, 3) (Duff et al.,
    "Building an orthonormal basis, revisited", JCGT 6(1), 2017)."""
    x, y, z = u[:, 0], u[:, 1], u[:, 2]
    sign = np.where(z >= 0.0, 1.0, -1.0)
    a = -1.0 / (sign + z)
    b = x * y * a
    R = np.empty((u.shape[0], 3, 3))
    R[:, :, 0] = np.column_stack([1.0 + sign * x * x * a, sign * b, -sign * x])
    R[:, :, 1] = np.column_stack([b, sign + y * y * a, -y])
    R[:, :, 2] = u
    return R


def _directions(d: np.ndarray) -> np.ndarray:
    """Unit vectors along d (F, 3); where d vanishes, the last defined direction (else z)."""
    n = np.linalg.norm(d, axis=1)
    ok = n > 1e-12 * max(float(n.max(initial=0.0)), 1e-300)
    u = np.tile([0.0, 0.0, 1.0], (d.shape[0], 1))
    u[ok] = d[ok] / n[ok, None]
    if ok.any() and not ok.all():
        last = np.maximum.accumulate(np.where(ok, np.arange(d.shape[0]), -1))
        first = int(np.argmax(ok))
        last[last < 0] = first
        u = u[last]
    return u


_TRACE_KINDS = ("world", "orbit", "parent")


def _trace_paths(cm, traces: Mapping[str, str], r: np.ndarray, A: np.ndarray
                 ) -> dict[str, np.ndarray]:
    out = {}
    for body, ref in traces.items():
        b = cm.body_index(body)
        if ref in ("world", "orbit"):
            path = r[:, b]
        else:
            if ref == "parent":
                rb = int(cm.arrays.parent[b])
            elif ref in cm.body_names:
                rb = cm.body_index(ref)
            else:
                raise ValueError(f"traces[{body!r}] must be one of {list(_TRACE_KINDS)} or a "
                                 f"body name, got {ref!r}. Valid bodies: {cm.body_names}")
            if rb < 0:
                path = r[:, b]
            else:
                rel = np.einsum("fji,fj->fi", A[:, rb], r[:, b] - r[:, rb])
                path = r[0, rb] + rel @ A[0, rb].T
        out[f"{path_part(body)}/{ref if ref in _TRACE_KINDS else path_part(ref)}"] = path
    return out


def _auto_traces(cm) -> dict[str, str]:
    """World paths of the origins of the moving bodies with mass."""
    m = cm.arrays
    moves = np.diff(m.sup_ptr) > 0
    return {cm.body_names[b]: "world" for b in range(m.nb) if m.mass[b] > 0.0 and moves[b]}


def _animation(cm, scene: Scene, t: np.ndarray, q: np.ndarray, frames: np.ndarray, scale,
               traces) -> tuple[Animation, list[str]]:
    """The animation of samples ``frames`` of times t (nt,) [s] and coordinates q (nt, nq), all
    finite, and the notes on what was clipped or dropped (module docstring)."""
    factors = _scale_factors(cm, scale)
    q0 = cm.q0

    def drawn(q: np.ndarray) -> np.ndarray:
        return q0 + factors * (q - q0)

    with np.errstate(over="ignore", invalid="ignore"):
        return _posed(cm, scene, t, q, frames, drawn, traces)


def _posed(cm, scene: Scene, t: np.ndarray, q: np.ndarray, frames: np.ndarray, drawn,
           traces) -> tuple[Animation, list[str]]:
    """The poses of the scene's moving objects at samples ``frames`` of the magnified
    coordinates ``drawn(q)`` and the traces over all samples, bounded by :func:`_bounded`."""
    r, A = world_poses(cm, drawn(q[frames]))
    nf = frames.size
    body_T = np.zeros((nf, cm.arrays.nb, 4, 4))
    body_T[:, :, :3, :3] = A
    body_T[:, :, :3, 3] = r
    body_T[:, :, 3, 3] = 1.0
    poses: dict[str, np.ndarray] = {}
    spring_ends = None
    if scene.spring_names:
        pts = point_positions(cm, r, A)
        a, b = cm.arrays.sd_a, cm.arrays.sd_b
        spring_ends = (pts[:, a], pts[:, b])
        directions = [_align_z(_directions(pts[:, b[s]] - pts[:, a[s]]))
                      for s in range(len(a))]
    node_world: dict[int, np.ndarray] = {}
    qf = drawn(q[frames])
    for obj, bnd in zip(scene.objects, scene.bindings):
        if bnd is None:
            continue
        if bnd.node >= 0:
            if bnd.body not in node_world:
                node_world[bnd.body] = _deformed_nodes(cm, bnd.body, qf, r, A)
            world = node_world[bnd.body]
            pa, pb = world[:, bnd.node], world[:, bnd.node_end]
            T = np.zeros((nf, 4, 4))
            T[:, :3, :3] = _align_z(_directions(pb - pa))
            T[:, :3, 3] = 0.5 * (pa + pb)
            T[:, 3, 3] = 1.0
            poses[obj.name] = T
            continue
        if bnd.spring >= 0:
            pa, pb = spring_ends[0][:, bnd.spring], spring_ends[1][:, bnd.spring]
            T = np.zeros((nf, 4, 4))
            T[:, :3, :3] = directions[bnd.spring]
            T[:, :3, 3] = pa + bnd.fraction * (pb - pa)
            T[:, 3, 3] = 1.0
        else:
            T = body_T[:, bnd.body] @ bnd.local
        poses[obj.name] = T
    paths: dict[str, np.ndarray] = {}
    if traces:
        if not isinstance(traces, Mapping):
            raise TypeError(f"traces must be a dict body -> 'world' | 'parent' | body name, "
                            f"got {type(traces).__name__}")
        if t.size >= 2:
            every = _frame_indices(t.size, MAX_TRACE_POINTS)
            rt, At = world_poses(cm, drawn(q[every]))
            paths = _trace_paths(cm, traces, rt, At)
    return _bounded(t[frames], poses, paths, MAX_EXTENT * scene.size)


def _bounded(times: np.ndarray, poses: dict[str, np.ndarray], paths: dict[str, np.ndarray],
             reach: float) -> tuple[Animation, list[str]]:
    """The animation with positions clipped to ``±reach`` [m], the frames from the first
    non-finite pose on dropped and each trace cut before its first non-finite point (a trace
    of fewer than 2 points is left out); and notes saying what was clipped or dropped."""
    clipped = False
    for T in poses.values():
        p = T[:, :3, 3]
        far = np.abs(p) > reach  # False for NaN, True for ±inf
        if far.any():
            clipped = True
            T[:, :3, 3] = np.where(far, np.sign(p) * reach, p)
    ok = np.ones(times.size, dtype=bool)
    for T in poses.values():
        ok &= np.all(np.isfinite(T), axis=(1, 2))
    nf = int(np.argmax(~ok)) if not ok.all() else times.size
    if nf == 0:
        raise ValueError(f"the poses at the first frame (t = {times[0]:g} s) are not finite")
    notes = []
    if nf < times.size:
        notes.append(f"poses not finite from t = {times[nf]:.4g} s on: shown to "
                     f"t = {times[nf - 1]:.4g} s")
    kept_paths = {}
    for name, p in paths.items():
        far = np.abs(p) > reach
        if far.any():
            clipped = True
            p = np.where(far, np.sign(p) * reach, p)
        bad = ~np.all(np.isfinite(p), axis=1)
        n = int(np.argmax(bad)) if bad.any() else p.shape[0]
        if n >= 2:
            kept_paths[name] = p[:n]
    if clipped:
        notes.insert(0, f"positions beyond {MAX_EXTENT:.0e} × the model size (±{reach:.3g} m) "
                        "clipped")
    kept = {name: T[:nf] for name, T in poses.items()}
    return Animation(times[:nf], kept, kept_paths), notes


def result_animation(
    cm,
    result,
    *,
    max_frames: int | None = None,
    scale: float | Mapping[str, float] | None = None,
    traces: Mapping[str, str] | None = None,
) -> Animation:
    """World poses over a result of every object of :func:`scene_objects` that moves.

    Parameters
    ----------
    cm : CompiledModel
        The model the result was computed with (its coordinates must match).
    result : Result
        ``result.q[k]`` poses frame k; ``result.t`` are the frame times [s].
    max_frames : int, optional
        Keep at most this many frames, evenly spaced in index, the first and last included.
    scale : float or dict, optional
        Displacement magnification (module docstring): a factor for every free translational
        coordinate, or ``{coordinate name: factor}``. Default: true scale.
    traces : dict, optional
        Body name → ``"world"`` (or ``"orbit"``): the path of the body's origin in the world;
        ``"parent"`` or another body's name: its path relative to that body's frame, drawn
        from where that body is at the first frame. Paths use every sample of the result (up
        to ``MAX_TRACE_POINTS``) and the magnified poses. Trace names are ``<body>/<ref>``.

    Returns
    -------
    Animation
        Times ``result.t`` of the kept frames and a (F, 4, 4) pose per moving object: the body
        pose times the object's local placement; spring coils placed on the line of the
        element's end points. Of a diverged result, only the finite part, positions clipped
        (module docstring).
    """
    _check_result(cm, result)
    t, q, _ = _finite_part(result)
    frames = _frame_indices(t.size, max_frames)
    return _animation(cm, build_scene(cm), t, q, frames, scale, traces)[0]


# ----------------------------------------------------------------------------------------------
# Export and the command line
# ----------------------------------------------------------------------------------------------


def _title(cm, result, scale_text: str) -> str:
    scenario = result.meta.get("scenario") if isinstance(result.meta, Mapping) else None
    title = cm.name + (f" — {scenario}" if scenario else "")
    return title + scale_text


def _prepare_view(cm, result, scale, speed, max_fps, traces):
    """Objects, animation (at the playback keyframes), title and viewer options."""
    _check_result(cm, result)
    t, q, notes = _finite_part(result)
    if scale is None:
        scale = auto_scale(cm, result)
    if traces == "auto":
        traces = _auto_traces(cm)
    scene = build_scene(cm)
    keys = keyframe_indices(t, speed=speed, max_fps=max_fps)
    anim, clip_notes = _animation(cm, scene, t, q, keys.indices, scale, traces)
    # The ground goes below the lowest point reached in the animation.
    bounds = animated_bounds(scene.objects, anim, exclude=("ground", "axes"),
                             limit=MAX_EXTENT * scene.size)
    ground = ground_objects(*bounds, scene.size)
    objects = [o for o in scene.objects if o.name not in ("ground", "axes")] + ground
    if isinstance(scale, Mapping):
        text = " — displacements magnified (" + ", ".join(
            f"{k} ×{float(v):g}" for k, v in scale.items()) + ")"
    else:
        text = f" — displacements ×{float(scale):g}" if float(scale) != 1.0 else ""
    if keys.indices.size < t.size:
        notes = [*notes, f"{keys.indices.size} of {t.size} samples shown, at most "
                         f"{float(max_fps):g} frames/s"]
    text += "".join(f" — {note}" for note in notes + clip_notes)
    options = {"speed": speed, "max_fps": max_fps, "grid": False, "axes": False,
               "trace_color": TRACE_COLOR}
    return objects, anim, _title(cm, result, text), options


def export_result_html(
    cm,
    result,
    path: str | os.PathLike,
    *,
    scale: float | Mapping[str, float] | None = None,
    speed: float = 1.0,
    max_fps: float = 30.0,
    traces: Mapping[str, str] | str | None = "auto",
) -> Path:
    """Write a self-contained, offline HTML page that plays ``result`` of model ``cm``.

    Parameters
    ----------
    cm, result
        The compiled model and a result computed with it.
    path : path-like
        Output file (written atomically; its directory must exist).
    scale : float or dict, optional
        Displacement magnification (module docstring); ``None`` chooses one with
        :func:`auto_scale` (1 when the motion is already visible). The factor is in the title.
    speed : float
        Playback speed relative to real time.
    max_fps : float
        Keyframes per second of playback, at most; only those frames are posed.
    traces : dict, "auto" or None
        As for :func:`result_animation`; ``"auto"`` draws the world path of every moving body
        with mass, ``None`` none.

    Returns
    -------
    Path
        The written file.
    """
    objects, anim, title, options = _prepare_view(cm, result, scale, speed, max_fps, traces)
    return export_html(objects, anim, path, title=title, **options)


# ----------------------------------------------------------------------------------------------
# Bodies from meshes
# ----------------------------------------------------------------------------------------------


def add_mesh_body(
    model,
    name: str,
    mesh_or_path: trimesh.Trimesh | str | os.PathLike,
    density: float,
    *,
    color: Sequence[float] | None = None,
    opacity: float = 1.0,
    **add_body_kwargs: Any,
):
    """Add a rigid body whose mass, mass centre and inertia are those of a homogeneous solid.

    The mesh (a ``trimesh.Trimesh``, or an STL/OBJ file read by :func:`mbs.viz.geometry.load_mesh`)
    is in the body frame [m] and must be closed (watertight); ``density`` is in kg/m³. The mass
    properties are exact for the polyhedron (:func:`mbs.viz.geometry.mass_properties`). The mesh
    becomes the body's visual. ``add_body_kwargs`` go to :meth:`mbs.Model.add_body` (``parent``,
    ``joint``, ``at``, ``orientation``); ``mass``, ``com`` and ``inertia`` come from the mesh.

    Returns the new :class:`mbs.core.elements.Body`.
    """
    taken = sorted({"mass", "com", "inertia"} & set(add_body_kwargs))
    if taken:
        raise TypeError(f"add_mesh_body('{name}'): {', '.join(taken)} come from the mesh; do not "
                        "pass them")
    if isinstance(mesh_or_path, (str, os.PathLike)):
        mesh = geometry.load_mesh(mesh_or_path)
    elif isinstance(mesh_or_path, trimesh.Trimesh):
        mesh = mesh_or_path
    else:
        raise TypeError(f"add_mesh_body('{name}'): mesh_or_path must be a trimesh.Trimesh or a "
                        f"path to an STL/OBJ file, got {type(mesh_or_path).__name__}")
    try:
        mass, com, inertia = geometry.mass_properties(mesh, density)
    except ValueError as exc:
        raise ModelError(f"body '{name}': {exc}") from None
    body = model.add_body(name, mass=mass, com=com, inertia=inertia, **add_body_kwargs)
    model.add_visual(name, mesh, color=color, opacity=opacity)
    return body


# ----------------------------------------------------------------------------------------------
# Mode shapes
# ----------------------------------------------------------------------------------------------


def mode_result(cm, shape, *, amplitude: float = 1.0, frequency: float = 1.0, cycles: int = 2,
                frames_per_cycle: int = 32, q0=None):
    """A periodic pseudo-result that moves ``cm`` along an eigenmode, for the viewer.

    ``shape`` is the (complex) mode over the velocity coordinates (nv,) — e.g. the position part
    of an eigenvector of a linearization; the poses are ``q0 + amplitude·Re(shape·e^{iθ})``
    with θ running over ``cycles`` periods played at the apparent ``frequency`` [Hz], whatever
    the mode's true frequency. Rotational (travelling, whirling) modes show their phase.
    Quaternion coordinates are not supported in ``shape``.
    """
    a = cm.arrays
    shape = np.asarray(shape, dtype=complex).ravel()
    if shape.shape != (a.nv,):
        raise ValueError(f"shape must have one entry per velocity coordinate ({a.nv}: "
                         f"{cm.v_names}), got shape {shape.shape}")
    if not np.all(np.isfinite(shape)):
        raise ValueError("shape must be finite")
    if a.quat_q.size and np.any(shape[[v for q in a.quat_v for v in range(q, q + 6)]] != 0):
        raise ValueError("shape: modes of free-joint coordinates are not supported")
    if not frequency > 0 or int(cycles) < 1 or int(frames_per_cycle) < 4:
        raise ValueError("frequency must be > 0 Hz, cycles ≥ 1 and frames_per_cycle ≥ 4")
    base = cm.q0.copy() if q0 is None else np.asarray(q0, dtype=float).copy()
    n = int(cycles) * int(frames_per_cycle) + 1
    theta = np.linspace(0.0, 2 * np.pi * int(cycles), n)
    t = theta / (2 * np.pi * float(frequency))
    q = np.tile(base, (n, 1))
    qd = np.zeros((n, a.nv))
    for k in range(a.scal_q.size):
        iq, iv = int(a.scal_q[k]), int(a.scal_v[k])
        q[:, iq] += amplitude * np.real(shape[iv] * np.exp(1j * theta))
    return Result(t=t, q=q, qd=qd, qdd=np.zeros((n, a.nv)), coord_names=list(cm.q_names),
                  velocity_names=list(cm.v_names), reactions=np.zeros((n, a.presc_v.size)),
                  reaction_names=list(cm.prescribed_names), meta={"model": cm.name})


def export_mode_html(cm, shape, path: str | os.PathLike, *, amplitude: float = 1.0,
                     frequency: float = 1.0, cycles: int = 2, q0=None, title: str | None = None
                     ) -> Path:
    """A self-contained page animating an eigenmode (see :func:`mode_result`), looping."""
    r = mode_result(cm, shape, amplitude=amplitude, frequency=frequency, cycles=cycles, q0=q0)
    objects = scene_objects(cm)
    anim = result_animation(cm, r, scale=None)
    return export_html(objects, anim, Path(path), title=title or f"{cm.name} — mode",
                       loop=True)
