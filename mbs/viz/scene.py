"""From a compiled model and a result to the browser: the scene, its animation, ``mbs view``.

:mod:`mbs.viewer` knows nothing of models; this module is the bridge. It turns a
:class:`~mbs.compiled.CompiledModel` into :class:`~mbs.viewer.VisualObject` meshes and a
:class:`~mbs.result.Result` into an :class:`~mbs.viewer.Animation` of their world poses, computed
by the engine's own kinematics kernel (:func:`mbs.kernels.kinematics`).

What is drawn (object names in brackets; ``<b>``, ``<p>``, ``<s>`` are body, point and
spring–damper names, with ``/`` written ``%2F``):

* every body with mass [``body/<b>/shape``]: the user's visuals (``Model.add_visual``), else a
  shape generated from its mass data — the **uniform solid of the same mass and the same
  principal moments about the mass centre**, placed at the mass centre and turned to the
  principal axes: a cylinder when two moments are equal (a disc for the thin disc, whose third
  moment is the sum of the other two), a box otherwise, a small sphere for a point mass. The
  generated shapes are translucent (they stand for inertia, not for the real outline) and a
  cylinder carries a dark sector so that its spin shows. Massless frames get nothing unless the
  user gave them visuals [``body/<b>/visual<k>``];
* named points as small dark spheres [``point/<p>``];
* spring–dampers as coils [``spring/<s>/coil<k>``]: ``SPRING_COILS`` rings evenly spaced between
  the two end points, normal to the line joining them. The viewer animates rigid poses only, so
  an element is not one stretched cylinder: its rings spread apart as the element stretches and
  crowd together as it shortens, as the turns of a coil spring do;
* a checkered ground plane just below the lowest point the scene reaches [``ground``], its cells
  aligned with the world origin, and the world axes standing on its corner nearest (−x, −y)
  [``axes``], x red, y green, z blue.

Displacement magnification (``scale``): vibration amplitudes of millimetres on a model of metres
do not show at true scale. A scale factor ``s`` multiplies the **translational coordinates**
about their values in the model's reference configuration ``cm.q0``:
``q_drawn = q0 + s·(q − q0)`` for prismatic joint displacements and the x, y, z of free joints.
Revolute angles and free-joint rotations are never scaled, so a spinning rotor spins at its true
rate. A scalar applies to every free (not prescribed) translational coordinate; prescribed ones
(ground motion) are drawn as given unless named in a ``{coordinate: factor}`` mapping. Everything
attached to the bodies — visuals, points, spring coils, traces — follows the magnified poses.

World frame: ``z`` up, metres, seconds.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from ..base.codes import FREE, PRISMATIC
from ..base.errors import ModelError
from . import geometry
from .viewer import Animation, VisualObject, export_html, keyframe_indices

__all__ = [
    "PALETTE",
    "SPRING_COILS",
    "add_mesh_body",
    "auto_scale",
    "export_result_html",
    "result_animation",
    "scene_objects",
]

#: Body colours (RGB 0..1), assigned in the model's body order to bodies that are drawn.
PALETTE: tuple[tuple[float, float, float], ...] = (
    (0.27, 0.47, 0.71),  # blue
    (0.93, 0.56, 0.17),  # orange
    (0.33, 0.62, 0.33),  # green
    (0.58, 0.42, 0.71),  # purple
    (0.55, 0.40, 0.33),  # brown
    (0.30, 0.71, 0.75),  # teal
    (0.85, 0.74, 0.25),  # ochre
    (0.50, 0.50, 0.52),  # grey
)
#: Number of rings drawn per spring–damper.
SPRING_COILS = 12

GENERATED_OPACITY = 0.6  # generated inertia shapes are translucent
POINT_COLOR = (0.12, 0.12, 0.14)
SPRING_COLOR = (0.30, 0.30, 0.33)
TRACE_COLOR = (0.86, 0.10, 0.16)
GROUND_COLORS = ((0.86, 0.86, 0.84), (0.78, 0.78, 0.76))
MAX_TRACE_POINTS = 20_000

# Sizes relative to the model size L (the extent of the model in its reference configuration).
_POINT_MASS_RADIUS = 0.05  # sphere of a point mass
_MARKER_RADIUS = 0.02  # named points
_COIL_RADIUS = 0.035  # spring rings (major radius); tube radius a fifth of it
_AXES_SIZE = 0.3
_MIN_ASPECT = 0.04  # a generated box or cylinder is no thinner than this × its largest size
_MIN_DISC_THICKNESS = 0.08  # × radius, for the thin disc (exact thickness zero)
_EQUAL_MOMENTS = 1e-3  # principal moments closer than this × the largest are equal


# ----------------------------------------------------------------------------------------------
# Scene description
# ----------------------------------------------------------------------------------------------


@dataclass
class _Binding:
    """How one visual object moves: fixed on body ``body`` at ``local`` (4×4, body frame), or
    as a ring of spring–damper ``spring``, ``fraction`` of the way from its end a to end b."""

    body: int = -1
    local: np.ndarray | None = None
    spring: int = -1
    fraction: float = 0.0
    node: int = -1  # a segment of flexible body ``body`` from node ``node`` to ``node + 1``


@dataclass
class _Scene:
    objects: list[VisualObject]
    bindings: list[_Binding | None]  # None: static (world coordinates)
    size: float  # model size L [m]
    spring_names: list[str]


def _part(name: str) -> str:
    """A model name as one component of a viewer path (``/`` escaped, reserved names avoided)."""
    s = name.replace("%", "%25").replace("/", "%2F")
    return "%" + s if s in (".", "..", "<object>") else s


def _homogeneous(R: np.ndarray | None = None, p: Sequence[float] | None = None) -> np.ndarray:
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if p is not None:
        T[:3, 3] = p
    return T


def _rest_kinematics(cm) -> tuple[np.ndarray, np.ndarray]:
    """Frame origins (nb, 3) and rotations (nb, 3, 3) in the reference configuration q0."""
    r, A = _kinematics(cm, cm.q0[None, :])
    return r[0], A[0]


def _kinematics(cm, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World origins (F, nb, 3) and rotations body → world (F, nb, 3, 3) at positions q (F, nq),
    by the engine's kinematics kernel."""
    from ..core.kernels import kinematics

    m = cm.arrays
    ws = cm.new_workspace()
    n = q.shape[0]
    r = np.empty((n, m.nb, 3))
    A = np.empty((n, m.nb, 3, 3))
    for k in range(n):
        ws.q[:] = q[k]
        kinematics(m, ws, ws.q, ws.v)
        r[k] = ws.r[: m.nb]  # the workspace may hold a slot for the world after the bodies
        A[k] = ws.A[: m.nb]
    return r, A


def _central_inertia(cm, b: int) -> np.ndarray:
    """Inertia about the mass centre, body axes [kg·m²], from the compiled ``inertia_o``."""
    m = cm.arrays
    c = m.com[b]
    J = m.inertia_o[b] - m.mass[b] * (c @ c * np.eye(3) - np.outer(c, c))
    return 0.5 * (J + J.T)


def _principal(J: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Principal moments (ascending) and axes (columns, a proper rotation)."""
    p, V = np.linalg.eigh(J)
    if np.linalg.det(V) < 0.0:
        V[:, 0] = -V[:, 0]
    return np.maximum(p, 0.0), V


def _equivalent_dimensions(mass: float, J: np.ndarray) -> tuple[str, np.ndarray, np.ndarray]:
    """The uniform solid with ``mass`` and central inertia ``J``.

    Returns ``(kind, dims, R)``: kind "point" (dims empty), "cylinder" (dims = radius, length;
    axis = third column of R) or "box" (dims = edge lengths along the columns of R).

    Box of edges a_i: J_i = m·(a_j² + a_k²)/12, so a_i² = 6·(J_j + J_k − J_i)/m. Cylinder of
    radius r and length h: J_axial = m·r²/2, J_diametral = m·(3r² + h²)/12.
    """
    p, V = _principal(J)
    if mass <= 0.0 or p[2] <= 0.0 or math.sqrt(6.0 * p[2] / mass) < 1e-9:
        return "point", np.zeros(0), np.eye(3)
    tol = _EQUAL_MOMENTS * p[2]
    eq01, eq12 = abs(p[1] - p[0]) <= tol, abs(p[2] - p[1]) <= tol
    if eq01 != eq12:  # exactly two equal: axisymmetric about the third axis
        k = 2 if eq01 else 0
        others = [i for i in range(3) if i != k]
        j_axial, j_diam = p[k], 0.5 * (p[others[0]] + p[others[1]])
        radius = math.sqrt(2.0 * j_axial / mass)
        length = math.sqrt(max(12.0 * j_diam - 6.0 * j_axial, 0.0) / mass)
        # Columns: the two transverse axes, then the symmetry axis (kept right-handed).
        R = V[:, [*others, k]]
        if np.linalg.det(R) < 0.0:
            R[:, 0] = -R[:, 0]
        return "cylinder", np.array([radius, length]), R
    edges = np.sqrt(np.maximum(6.0 * (p.sum() - 2.0 * p), 0.0) / mass)
    return "box", edges, V


def _sector_colors(mesh: trimesh.Trimesh, rgb: Sequence[float]) -> None:
    """Face colours: ``rgb``, darker on the sector |angle about z| < 22.5° (an index mark)."""
    c = mesh.triangles_center
    angle = np.arctan2(c[:, 1], c[:, 0])
    mark = np.abs(angle) < math.pi / 8.0
    base = np.array([*(255.0 * np.asarray(rgb)), 255.0])
    dark = np.array([*(0.45 * 255.0 * np.asarray(rgb)), 255.0])
    colors = np.where(mark[:, None], dark, base)
    mesh.visual.face_colors = np.round(colors).astype(np.uint8)


def _generated_mesh(mass: float, com: np.ndarray, J: np.ndarray, size: float,
                    rgb: Sequence[float]) -> trimesh.Trimesh:
    """The generated shape of a body, in body coordinates (see the module docstring)."""
    kind, dims, R = _equivalent_dimensions(mass, J)
    if kind == "point":
        mesh = trimesh.creation.icosphere(subdivisions=2, radius=_POINT_MASS_RADIUS * size)
    elif kind == "cylinder":
        radius, length = dims
        top = max(2.0 * radius, length)
        radius = max(radius, 0.5 * _MIN_ASPECT * top)
        length = max(length, _MIN_ASPECT * top, _MIN_DISC_THICKNESS * radius)
        mesh = trimesh.creation.cylinder(radius=radius, height=length, sections=64)
        _sector_colors(mesh, rgb)
    else:
        edges = np.maximum(dims, _MIN_ASPECT * dims.max())
        mesh = trimesh.creation.box(extents=edges)
    mesh.apply_transform(_homogeneous(R, com))
    return mesh


def _model_size(cm, r0: np.ndarray, A0: np.ndarray) -> float:
    """A length L for sizing markers: the extent of frame origins, mass centres, named points
    and equivalent inertia shapes in the reference configuration (1 m if all is one point).
    User visuals do not count, so that a tall decorative mesh does not inflate the markers."""
    m = cm.arrays
    pts = [np.zeros((1, 3)), r0, r0 + np.einsum("bij,bj->bi", A0, m.com)]
    pts.append(_point_positions(cm, r0[None], A0[None])[0])
    largest = 0.0
    for b in range(m.nb):
        kind, dims, _ = _equivalent_dimensions(m.mass[b], _central_inertia(cm, b))
        if kind == "cylinder":
            largest = max(largest, 2.0 * dims[0], dims[1])
        elif kind == "box":
            largest = max(largest, float(np.linalg.norm(dims)))
    allp = np.vstack(pts)
    diag = float(np.linalg.norm(allp.max(axis=0) - allp.min(axis=0)))
    L = max(diag, largest)
    return L if L > 1e-9 else 1.0


def _visual_mesh(body: str, entry: Mapping[str, Any]) -> trimesh.Trimesh:
    """The mesh of a user visual in body coordinates (its ``origin`` applied to a copy)."""
    src = entry.get("mesh")
    if isinstance(src, (str, os.PathLike)):
        mesh = geometry.load_mesh(src)
    elif isinstance(src, trimesh.Trimesh):
        mesh = src.copy()
    else:
        raise ModelError(f"visual of body '{body}': mesh must be a trimesh.Trimesh or a path to "
                         f"an STL/OBJ file, got {type(src).__name__}")
    origin = entry.get("origin")
    if origin is not None:
        T = np.asarray(origin, dtype=float)
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise ModelError(f"visual of body '{body}': origin must be a finite 4×4 transform, "
                             f"got shape {T.shape}")
        mesh.apply_transform(T)
    return mesh


def _color(body: str, value: Any, default: tuple[float, float, float]) -> tuple:
    if value is None:
        return default
    c = np.asarray(value, dtype=float)
    if c.shape != (3,) or not np.all((c >= 0.0) & (c <= 1.0)):
        raise ModelError(f"visual of body '{body}': color must be 3 numbers in 0..1 (RGB), "
                         f"got {value!r}")
    return tuple(float(x) for x in c)


def _point_positions(cm, r: np.ndarray, A: np.ndarray) -> np.ndarray:
    """World positions (F, npt, 3) of the named points for frames of origins r, rotations A."""
    m = cm.arrays
    out = np.empty((r.shape[0], len(m.pt_body), 3))
    for k, b in enumerate(m.pt_body):
        if b < 0:
            out[:, k] = m.pt_pos[k]
        else:
            out[:, k] = r[:, b] + A[:, b] @ m.pt_pos[k]
    return out


def _checker_ground(lo: np.ndarray, hi: np.ndarray, z: float, cell: float) -> trimesh.Trimesh:
    """A flat checkerboard covering [lo, hi] in x, y at height z, cells of ``cell`` metres
    aligned with the origin; its faces face up."""
    i0, i1 = math.floor(lo[0] / cell), math.ceil(hi[0] / cell)
    j0, j1 = math.floor(lo[1] / cell), math.ceil(hi[1] / cell)
    xs, ys = cell * np.arange(i0, i1 + 1), cell * np.arange(j0, j1 + 1)
    nx, ny = xs.size, ys.size
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    vertices = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, z)])
    faces, colors = [], []
    for i in range(nx - 1):
        for j in range(ny - 1):
            a, b, c, d = i * ny + j, (i + 1) * ny + j, (i + 1) * ny + j + 1, i * ny + j + 1
            faces += [[a, b, c], [a, c, d]]
            shade = GROUND_COLORS[(i + i0 + j + j0) % 2]
            colors += [shade, shade]
    mesh = trimesh.Trimesh(vertices, np.array(faces), process=False)
    rgba = np.column_stack([np.array(colors) * 255.0, np.full(len(colors), 255.0)])
    mesh.visual.face_colors = np.round(rgba).astype(np.uint8)
    return mesh


def _ground(lo: np.ndarray, hi: np.ndarray, size: float) -> list[VisualObject]:
    """The ground — a checkerboard of 1-2-5 cells a little larger than the footprint of
    [lo, hi] and of the origin, 0.15·L below the lowest point (or below z = 0 if that is lower)
    — and the world axes standing on its corner nearest (−x, −y)."""
    if not np.all(np.isfinite(lo)):
        lo, hi = -0.5 * size * np.ones(3), 0.5 * size * np.ones(3)
    cell = _nice_floor(size / 4.0)
    margin = 0.2 * size
    z = min(float(lo[2]), 0.0) - 0.15 * size
    g_lo, g_hi = np.minimum(lo, 0.0) - margin, np.maximum(hi, 0.0) + margin
    mesh = _checker_ground(g_lo, g_hi, z, cell)
    corner = np.array([mesh.bounds[0, 0] + 0.5 * cell, mesh.bounds[0, 1] + 0.5 * cell, z])
    axes = geometry.axes_triad(_AXES_SIZE * size)
    axes.apply_translation(corner)
    return [VisualObject("ground", mesh, GROUND_COLORS[0]), VisualObject("axes", axes)]


def _animated_bounds(objects: Sequence[VisualObject], anim: Animation
                     ) -> tuple[np.ndarray, np.ndarray]:
    """World bounds of the objects (but the ground and axes) over all frames, and traces."""
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for o in objects:
        if o.name in ("ground", "axes"):
            continue
        corners = trimesh.bounds.corners(o.mesh.bounds)
        T = anim.poses.get(o.name)
        if T is None:
            pts = corners
        else:
            pts = (np.einsum("fij,cj->fci", T[:, :3, :3], corners)
                   + T[:, None, :3, 3]).reshape(-1, 3)
        lo, hi = np.minimum(lo, pts.min(axis=0)), np.maximum(hi, pts.max(axis=0))
    for p in anim.traces.values():
        lo, hi = np.minimum(lo, p.min(axis=0)), np.maximum(hi, p.max(axis=0))
    return lo, hi


def _nice_floor(x: float) -> float:
    """Largest 1, 2, 5 × 10^k not above ``x`` (x > 0)."""
    k = math.floor(math.log10(x))
    for mult in (5.0, 2.0, 1.0):
        if mult * 10.0**k <= x * (1.0 + 1e-12):
            return mult * 10.0**k
    return 10.0**k  # pragma: no cover - 1·10^k is always below x


def _build_scene(cm) -> _Scene:
    m = cm.arrays
    r0, A0 = _rest_kinematics(cm)
    L = _model_size(cm, r0, A0)
    visuals = cm.builder.visuals
    objects: list[VisualObject] = []
    bindings: list[_Binding | None] = []
    moves = np.diff(m.sup_ptr) > 0  # bodies that some coordinate moves

    def add(obj: VisualObject, body: int, local: np.ndarray) -> None:
        if body >= 0 and not moves[body]:
            # Never moves: draw it where it is, with no animation track.
            obj.mesh.apply_transform(_homogeneous(A0[body], r0[body]) @ local)
            objects.append(obj)
            bindings.append(None)
        elif body < 0:
            obj.mesh.apply_transform(local)
            objects.append(obj)
            bindings.append(None)
        else:
            objects.append(obj)
            bindings.append(_Binding(body=body, local=local))

    drawn = 0
    for b, name in enumerate(cm.body_names):
        entries = visuals.get(name, [])
        if m.mass[b] <= 0.0 and not entries:
            continue
        rgb = PALETTE[drawn % len(PALETTE)]
        drawn += 1
        base = f"body/{_part(name)}"
        if m.body_ne[b] > 0:
            # a flexible body is drawn deformed: one tube segment between consecutive nodes
            # (thin, over the user's rigid meshes if it has any)
            nodes = cm.builder.bodies[name].flex.positions
            radius = max(0.01 * L, 0.02 * float(np.linalg.norm(np.ptp(nodes, axis=0))))
            if entries:
                radius *= 0.3
            for k in range(nodes.shape[0] - 1):
                length = float(np.linalg.norm(nodes[k + 1] - nodes[k]))
                if length <= 0.0:
                    continue
                seg = trimesh.creation.cylinder(radius=radius, height=length, sections=16)
                objects.append(VisualObject(f"{base}/seg{k:03d}", seg, rgb))
                bindings.append(_Binding(body=b, node=k))
            if not entries:
                continue
        if not entries:
            entries = [{"mesh": None, "color": None, "opacity": 1.0}]
        for k, e in enumerate(entries):
            color = _color(name, e.get("color"), rgb)
            if e.get("mesh") is None:
                if m.mass[b] <= 0.0:
                    raise ModelError(f"visual of body '{name}': a massless body has no shape to "
                                     "generate; give a mesh")
                mesh = _generated_mesh(m.mass[b], m.com[b], _central_inertia(cm, b), L, color)
                opacity = GENERATED_OPACITY * float(e.get("opacity", 1.0))
                label = "shape" if len(entries) == 1 else f"shape{k}"
            else:
                mesh = _visual_mesh(name, e)
                opacity = float(e.get("opacity", 1.0))
                label = "visual" if len(entries) == 1 else f"visual{k}"
            add(VisualObject(f"{base}/{label}", mesh, color, opacity), b, np.eye(4))

    for k, pname in enumerate(cm.point_names):
        sphere = trimesh.creation.icosphere(subdivisions=1, radius=_MARKER_RADIUS * L)
        add(VisualObject(f"point/{_part(pname)}", sphere, POINT_COLOR), int(m.pt_body[k]),
            _homogeneous(p=m.pt_pos[k]))

    from ..core.model import SpringDamper

    springs = [f.name for f in cm.builder.forces.values() if isinstance(f, SpringDamper)]
    if len(springs) != len(m.sd_a):
        raise ModelError(f"model '{cm.name}': the builder has {len(springs)} spring-dampers but "
                         f"the compiled model {len(m.sd_a)}; compile it again")
    for s, sname in enumerate(springs):
        for k in range(SPRING_COILS):
            ring = trimesh.creation.torus(major_radius=_COIL_RADIUS * L,
                                          minor_radius=0.2 * _COIL_RADIUS * L,
                                          major_sections=24, minor_sections=8)
            objects.append(VisualObject(f"spring/{_part(sname)}/coil{k:02d}", ring, SPRING_COLOR))
            bindings.append(_Binding(spring=s, fraction=(k + 0.5) / SPRING_COILS))

    # Ground and axes, sized from the reference configuration.
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for o, bnd in zip(objects, bindings):
        if bnd is not None and bnd.spring >= 0:
            continue  # the coils lie between points, which are drawn
        corners = trimesh.bounds.corners(o.mesh.bounds)
        if bnd is not None and bnd.node >= 0:
            nodes = cm.builder.bodies[cm.body_names[bnd.body]].flex.positions
            corners = nodes[bnd.node:bnd.node + 2] @ A0[bnd.body].T + r0[bnd.body]
        elif bnd is not None:
            T = _homogeneous(A0[bnd.body], r0[bnd.body]) @ bnd.local
            corners = corners @ T[:3, :3].T + T[:3, 3]
        lo, hi = np.minimum(lo, corners.min(axis=0)), np.maximum(hi, corners.max(axis=0))
    objects += _ground(lo, hi, L)
    bindings += [None, None]
    return _Scene(objects, bindings, L, springs)


def scene_objects(cm) -> list[VisualObject]:
    """The visual objects of compiled model ``cm`` in their local frames (see the module
    docstring for what is drawn and how objects are named).

    Objects on bodies that move carry the body's local coordinates and get their world poses
    from :func:`result_animation`; objects that never move (the ground, the axes, points on the
    world, bodies welded to the world) are in world coordinates already.
    """
    return _build_scene(cm).objects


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
    fb = cm.builder.bodies[cm.body_names[b]].flex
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
    """
    _check_result(cm, result)
    trans = _translational_coordinates(cm)
    prescribed = {int(i) for i in cm.arrays.presc_q}
    idx = [i for i in trans.values() if i not in prescribed]
    if not idx or result.q.shape[0] == 0:
        return 1.0
    excursion = float(np.max(np.abs(result.q[:, idx] - cm.q0[idx])))
    L = _build_scene_size(cm)
    if excursion <= 0.0 or excursion >= 0.05 * L:
        return 1.0
    return max(1.0, _nice_floor(fraction * L / excursion))


def _build_scene_size(cm) -> float:
    r0, A0 = _rest_kinematics(cm)
    return _model_size(cm, r0, A0)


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
        out[f"{_part(body)}/{ref if ref in _TRACE_KINDS else _part(ref)}"] = path
    return out


def _auto_traces(cm) -> dict[str, str]:
    """World paths of the origins of the moving bodies with mass."""
    m = cm.arrays
    moves = np.diff(m.sup_ptr) > 0
    return {cm.body_names[b]: "world" for b in range(m.nb) if m.mass[b] > 0.0 and moves[b]}


def _animation(cm, scene: _Scene, result, frames: np.ndarray, scale, traces) -> Animation:
    factors = _scale_factors(cm, scale)
    q0 = cm.q0

    def drawn(q: np.ndarray) -> np.ndarray:
        return q0 + factors * (q - q0)

    r, A = _kinematics(cm, drawn(np.asarray(result.q, dtype=float)[frames]))
    nf = frames.size
    body_T = np.zeros((nf, cm.arrays.nb, 4, 4))
    body_T[:, :, :3, :3] = A
    body_T[:, :, :3, 3] = r
    body_T[:, :, 3, 3] = 1.0
    poses: dict[str, np.ndarray] = {}
    spring_ends = None
    if scene.spring_names:
        pts = _point_positions(cm, r, A)
        a, b = cm.arrays.sd_a, cm.arrays.sd_b
        spring_ends = (pts[:, a], pts[:, b])
        directions = [_align_z(_directions(pts[:, b[s]] - pts[:, a[s]]))
                      for s in range(len(a))]
    node_world: dict[int, np.ndarray] = {}
    qf = drawn(np.asarray(result.q, dtype=float)[frames])
    for obj, bnd in zip(scene.objects, scene.bindings):
        if bnd is None:
            continue
        if bnd.node >= 0:
            if bnd.body not in node_world:
                node_world[bnd.body] = _deformed_nodes(cm, bnd.body, qf, r, A)
            world = node_world[bnd.body]
            pa, pb = world[:, bnd.node], world[:, bnd.node + 1]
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
        nt = result.t.size
        if nt >= 2:
            every = _frame_indices(nt, MAX_TRACE_POINTS)
            rt, At = _kinematics(cm, drawn(np.asarray(result.q, dtype=float)[every]))
            paths = _trace_paths(cm, traces, rt, At)
    return Animation(np.asarray(result.t, dtype=float)[frames], poses, paths)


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
        element's end points.
    """
    _check_result(cm, result)
    frames = _frame_indices(result.t.size, max_frames)
    return _animation(cm, _build_scene(cm), result, frames, scale, traces)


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
    if scale is None:
        scale = auto_scale(cm, result)
    if traces == "auto":
        traces = _auto_traces(cm)
    scene = _build_scene(cm)
    keys = keyframe_indices(result.t, speed=speed, max_fps=max_fps)
    anim = _animation(cm, scene, result, keys.indices, scale, traces)
    # The ground goes below the lowest point reached in the animation.
    ground = _ground(*_animated_bounds(scene.objects, anim), scene.size)
    objects = [o for o in scene.objects if o.name not in ("ground", "axes")] + ground
    if isinstance(scale, Mapping):
        text = " — displacements magnified (" + ", ".join(
            f"{k} ×{float(v):g}" for k, v in scale.items()) + ")"
    else:
        text = f" — displacements ×{float(scale):g}" if float(scale) != 1.0 else ""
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

    The mesh (a ``trimesh.Trimesh``, or an STL/OBJ file read by :func:`mbs.geometry.load_mesh`)
    is in the body frame [m] and must be closed (watertight); ``density`` is in kg/m³. The mass
    properties are exact for the polyhedron (:func:`mbs.geometry.mass_properties`). The mesh
    becomes the body's visual. ``add_body_kwargs`` go to :meth:`mbs.Model.add_body` (``parent``,
    ``joint``, ``at``, ``orientation``); ``mass``, ``com`` and ``inertia`` come from the mesh.

    Returns the new :class:`mbs.model.Body`.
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
    from ..solve.result import Result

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
