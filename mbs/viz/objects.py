"""The visual objects of a compiled model: what the viewer draws, in the bodies' local frames.

A :class:`~mbs.core.compiled.CompiledModel` becomes :class:`~mbs.viz.viewer.VisualObject` meshes
and, for each, how it moves (:class:`Binding`); :mod:`mbs.viz.scene` poses them over a result.
Poses come from the engine's own kinematics kernel (:func:`mbs.core.kernels.kinematics`).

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
  [``axes``], x red, y green, z blue. Its extent is bounded (within ``±MAX_EXTENT·L``, at
  most ``MAX_GROUND_CELLS`` cells a side, larger cells for a larger footprint), so that a
  diverged run still gets a ground.

Flexible bodies are drawn deformed: thin tube segments through their nodes (all of them, or
``MAX_FLEX_SEGMENTS + 1`` spread evenly) [``body/<b>/seg<k>``], over the user's visuals if it
has any.

World frame: ``z`` up, metres.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import trimesh

from ..base.errors import ModelError
from ..core.kernels import kinematics
from . import geometry
from .viewer import VisualObject

__all__ = [
    "GENERATED_OPACITY",
    "MAX_EXTENT",
    "MAX_GROUND_CELLS",
    "PALETTE",
    "SPRING_COILS",
    "Binding",
    "Scene",
    "build_scene",
    "ground_objects",
    "model_size",
    "nice_floor",
    "point_positions",
    "rest_poses",
    "scene_objects",
    "world_poses",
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
#: The most segments a flexible body is drawn with: a polyline through at most this many + 1
#: of its nodes, evenly spread (every segment is an animated object of the page: 12 keep the
#: NREL 5-MW's 20 s earthquake page a few MB, where one per element made it 15 MB).
MAX_FLEX_SEGMENTS = 12
#: Positions farther than this × the model size L from the origin (in any coordinate) are
#: absurd — a diverged run: the scene clips them there and leaves them out of its bounds.
MAX_EXTENT = 1e6
#: At most this many checker cells along each side of the ground.
MAX_GROUND_CELLS = 100

GENERATED_OPACITY = 0.6  # generated inertia shapes are translucent
POINT_COLOR = (0.12, 0.12, 0.14)
SPRING_COLOR = (0.30, 0.30, 0.33)
GROUND_COLORS = ((0.86, 0.86, 0.84), (0.78, 0.78, 0.76))

# Sizes relative to the model size L (the extent of the model in its reference configuration).
_POINT_MASS_RADIUS = 0.05  # sphere of a point mass
_MARKER_RADIUS = 0.02  # named points
_COIL_RADIUS = 0.035  # spring rings (major radius); tube radius a fifth of it
_AXES_SIZE = 0.3
_MIN_ASPECT = 0.04  # a generated box or cylinder is no thinner than this × its largest size
_MIN_DISC_THICKNESS = 0.08  # × radius, for the thin disc (exact thickness zero)
_EQUAL_MOMENTS = 1e-3  # principal moments closer than this × the largest are equal


@dataclass
class Binding:
    """How one visual object moves: fixed on body ``body`` at ``local`` (4×4, body frame), or
    as a ring of spring–damper ``spring``, ``fraction`` of the way from its end a to end b."""

    body: int = -1
    local: np.ndarray | None = None
    spring: int = -1
    fraction: float = 0.0
    node: int = -1  # a segment of flexible body ``body`` from node ``node`` …
    node_end: int = -1  # … to node ``node_end``


@dataclass
class Scene:
    """The objects of a model with their bindings, its size L and its spring–dampers' names."""

    objects: list[VisualObject]
    bindings: list[Binding | None]  # None: static (world coordinates)
    size: float  # model size L [m]
    spring_names: list[str]


def flex_segment_nodes(n_nodes: int, limit: int = MAX_FLEX_SEGMENTS) -> np.ndarray:
    """The nodes a flexible body of ``n_nodes`` nodes is drawn through: all of them, or
    ``limit + 1`` spread evenly by index (the first and the last always)."""
    if n_nodes - 1 <= limit:
        return np.arange(n_nodes)
    return np.unique(np.round(np.linspace(0, n_nodes - 1, limit + 1)).astype(int))


def path_part(name: str) -> str:
    """A model name as one component of a viewer path (``/`` escaped, reserved names avoided)."""
    s = name.replace("%", "%25").replace("/", "%2F")
    return "%" + s if s in (".", "..", "<object>") else s


def homogeneous(R: np.ndarray | None = None, p: Sequence[float] | None = None) -> np.ndarray:
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if p is not None:
        T[:3, 3] = p
    return T


def rest_poses(cm) -> tuple[np.ndarray, np.ndarray]:
    """Frame origins (nb, 3) and rotations (nb, 3, 3) in the reference configuration q0."""
    r, A = world_poses(cm, cm.q0[None, :])
    return r[0], A[0]


def world_poses(cm, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World origins (F, nb, 3) and rotations body → world (F, nb, 3, 3) at positions q (F, nq),
    by the engine's kinematics kernel."""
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
    mesh.apply_transform(homogeneous(R, com))
    return mesh


def model_size(cm, r0: np.ndarray, A0: np.ndarray) -> float:
    """A length L for sizing markers: the extent of frame origins, mass centres, named points
    and equivalent inertia shapes in the reference configuration (1 m if all is one point).
    User visuals do not count, so that a tall decorative mesh does not inflate the markers."""
    m = cm.arrays
    pts = [np.zeros((1, 3)), r0, r0 + np.einsum("bij,bj->bi", A0, m.com)]
    pts.append(point_positions(cm, r0[None], A0[None])[0])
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


def point_positions(cm, r: np.ndarray, A: np.ndarray) -> np.ndarray:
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


def ground_objects(lo: np.ndarray, hi: np.ndarray, size: float) -> list[VisualObject]:
    """The ground — a checkerboard of 1-2-5 cells a little larger than the footprint of
    [lo, hi] and of the origin, 0.15·L below the lowest point (or below z = 0 if that is lower)
    — and the world axes standing on its corner nearest (−x, −y).

    The extent stays finite and bounded: non-finite bounds fall back to the model's size,
    bounds beyond ``±MAX_EXTENT·L`` are clipped there, and the cells grow (1-2-5 steps) until
    there are at most ``MAX_GROUND_CELLS`` along each side."""
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        lo, hi = -0.5 * size * np.ones(3), 0.5 * size * np.ones(3)
    reach = MAX_EXTENT * size
    lo, hi = np.clip(lo, -reach, reach), np.clip(hi, -reach, reach)
    margin = 0.2 * size
    z = min(float(lo[2]), 0.0) - 0.15 * size
    g_lo, g_hi = np.minimum(lo, 0.0) - margin, np.maximum(hi, 0.0) + margin
    cell = nice_floor(size / 4.0)
    while _cell_count(g_lo, g_hi, cell) > MAX_GROUND_CELLS:
        cell = _nice_next(cell)
    mesh = _checker_ground(g_lo, g_hi, z, cell)
    corner = np.array([mesh.bounds[0, 0] + 0.5 * cell, mesh.bounds[0, 1] + 0.5 * cell, z])
    axes = geometry.axes_triad(_AXES_SIZE * size)
    axes.apply_translation(corner)
    return [VisualObject("ground", mesh, GROUND_COLORS[0]), VisualObject("axes", axes)]


def _cell_count(lo: np.ndarray, hi: np.ndarray, cell: float) -> int:
    """The larger number of checker cells of ``cell`` metres along x or y over [lo, hi]."""
    return max(math.ceil(hi[k] / cell) - math.floor(lo[k] / cell) for k in (0, 1))


def _nice_next(x: float) -> float:
    """The 1-2-5 number after ``x`` (itself a 1-2-5 number): 1 → 2 → 5 → 10."""
    k = math.floor(math.log10(x) + 1e-9)
    mult = x / 10.0**k
    return (2.0 if mult < 1.5 else 5.0 if mult < 3.5 else 10.0) * 10.0**k


def nice_floor(x: float) -> float:
    """Largest 1, 2, 5 × 10^k not above ``x`` (x > 0)."""
    k = math.floor(math.log10(x))
    for mult in (5.0, 2.0, 1.0):
        if mult * 10.0**k <= x * (1.0 + 1e-12):
            return mult * 10.0**k
    return 10.0**k  # pragma: no cover - 1·10^k is always below x


def build_scene(cm) -> Scene:
    m = cm.arrays
    r0, A0 = rest_poses(cm)
    L = model_size(cm, r0, A0)
    visuals = cm.visuals
    objects: list[VisualObject] = []
    bindings: list[Binding | None] = []
    moves = np.diff(m.sup_ptr) > 0  # bodies that some coordinate moves

    def add(obj: VisualObject, body: int, local: np.ndarray) -> None:
        if body >= 0 and not moves[body]:
            # Never moves: draw it where it is, with no animation track.
            obj.mesh.apply_transform(homogeneous(A0[body], r0[body]) @ local)
            objects.append(obj)
            bindings.append(None)
        elif body < 0:
            obj.mesh.apply_transform(local)
            objects.append(obj)
            bindings.append(None)
        else:
            objects.append(obj)
            bindings.append(Binding(body=body, local=local))

    drawn = 0
    for b, name in enumerate(cm.body_names):
        entries = visuals.get(name, [])
        if m.mass[b] <= 0.0 and not entries:
            continue
        rgb = PALETTE[drawn % len(PALETTE)]
        drawn += 1
        base = f"body/{path_part(name)}"
        if m.body_ne[b] > 0:
            # a flexible body is drawn deformed: tube segments between nodes, at most
            # MAX_FLEX_SEGMENTS (thin, over the user's rigid meshes if it has any)
            nodes = cm.flexible[name].positions
            radius = max(0.01 * L, 0.02 * float(np.linalg.norm(np.ptp(nodes, axis=0))))
            if entries:
                radius *= 0.3
            ends = flex_segment_nodes(nodes.shape[0])
            for k, (i, j) in enumerate(zip(ends[:-1], ends[1:])):
                length = float(np.linalg.norm(nodes[j] - nodes[i]))
                if length <= 0.0:
                    continue
                seg = trimesh.creation.cylinder(radius=radius, height=length, sections=16)
                objects.append(VisualObject(f"{base}/seg{k:03d}", seg, rgb))
                bindings.append(Binding(body=b, node=int(i), node_end=int(j)))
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
        add(VisualObject(f"point/{path_part(pname)}", sphere, POINT_COLOR), int(m.pt_body[k]),
            homogeneous(p=m.pt_pos[k]))

    springs = list(cm.spring_names)
    for s, sname in enumerate(springs):
        for k in range(SPRING_COILS):
            ring = trimesh.creation.torus(major_radius=_COIL_RADIUS * L,
                                          minor_radius=0.2 * _COIL_RADIUS * L,
                                          major_sections=24, minor_sections=8)
            objects.append(VisualObject(f"spring/{path_part(sname)}/coil{k:02d}", ring,
                                        SPRING_COLOR))
            bindings.append(Binding(spring=s, fraction=(k + 0.5) / SPRING_COILS))

    # Ground and axes, sized from the reference configuration.
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for o, bnd in zip(objects, bindings):
        if bnd is not None and bnd.spring >= 0:
            continue  # the coils lie between points, which are drawn
        corners = trimesh.bounds.corners(o.mesh.bounds)
        if bnd is not None and bnd.node >= 0:
            nodes = cm.flexible[cm.body_names[bnd.body]].positions
            corners = nodes[[bnd.node, bnd.node_end]] @ A0[bnd.body].T + r0[bnd.body]
        elif bnd is not None:
            T = homogeneous(A0[bnd.body], r0[bnd.body]) @ bnd.local
            corners = corners @ T[:3, :3].T + T[:3, 3]
        lo, hi = np.minimum(lo, corners.min(axis=0)), np.maximum(hi, corners.max(axis=0))
    objects += ground_objects(lo, hi, L)
    bindings += [None, None]
    return Scene(objects, bindings, L, springs)


def scene_objects(cm) -> list[VisualObject]:
    """The visual objects of compiled model ``cm`` in their local frames (see the module
    docstring for what is drawn and how objects are named).

    Objects on bodies that move carry the body's local coordinates and get their world poses
    from :func:`result_animation`; objects that never move (the ground, the axes, points on the
    world, bodies welded to the world) are in world coordinates already.
    """
    return build_scene(cm).objects
