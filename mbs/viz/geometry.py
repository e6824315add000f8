"""Meshes for visualisation and mass properties computed from them.

Every generator returns a :class:`trimesh.Trimesh` in metres, expressed in the local frame of the
object it draws. The solids (box, cylinder, tube, disc, blade, ground slab) are closed, so
:func:`mass_properties` applies to them directly.

Conventions
-----------
* ``axis`` selects the symmetry axis of a solid of revolution: ``"x"``, ``"y"``, ``"z"`` or any
  3-vector (normalised here). Solids of revolution are centred on the origin.
* The blade spans the local ``+z`` axis from its root at ``z = 0`` to its tip at ``z = length``;
  its chord lies along ``x`` and its thickness along ``y`` (before twist).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import trimesh

from ..base.checks import finite_scalar, positive_int

__all__ = [
    "SUPPORTED_MESH_FORMATS",
    "axes_triad",
    "box",
    "cylinder",
    "disc",
    "ground_plane",
    "load_mesh",
    "mass_properties",
    "tapered_blade",
    "tube",
]

#: File suffixes :func:`load_mesh` reads.
SUPPORTED_MESH_FORMATS = (".stl", ".obj")

_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def _positive(name: str, value: float) -> float:
    """``value`` as a float > 0 (:func:`~mbs.base.checks.finite_scalar`; TypeError when it is
    not a real number, ValueError when it is not finite or not > 0)."""
    return finite_scalar(value, f"`{name}`", minimum=0.0, strict=True, error=ValueError,
                         type_error=TypeError)


def _sections(sections: int) -> int:
    """The number of sides of a polygon, an int >= 3 (ValueError otherwise)."""
    return positive_int(sections, "`sections`", minimum=3, error=ValueError)


def _axis_vector(axis: str | Sequence[float]) -> np.ndarray:
    """Unit vector for an axis given as ``"x"``/``"y"``/``"z"`` or a non-zero 3-vector."""
    if isinstance(axis, str):
        key = axis.lower()
        if key not in _AXES:
            raise ValueError(f"`axis` must be one of {sorted(_AXES)} or a 3-vector, got {axis!r}")
        return np.array(_AXES[key])
    a = np.asarray(axis, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)) or np.linalg.norm(a) == 0.0:
        raise ValueError(f"`axis` must be a finite non-zero 3-vector, got {axis!r}")
    return a / np.linalg.norm(a)


def _align_z(mesh: trimesh.Trimesh, axis: str | Sequence[float]) -> trimesh.Trimesh:
    """Rotate a mesh built along ``z`` so that its ``z`` axis points along ``axis``."""
    a = _axis_vector(axis)
    if np.allclose(a, [0.0, 0.0, 1.0]):
        return mesh
    mesh.apply_transform(trimesh.geometry.align_vectors([0.0, 0.0, 1.0], a))
    return mesh


def box(extents: Sequence[float]) -> trimesh.Trimesh:
    """A rectangular box centred on the origin.

    Parameters
    ----------
    extents : (3,) float
        Edge lengths along ``x``, ``y``, ``z`` [m].
    """
    e = np.asarray(extents, dtype=float)
    if e.shape != (3,):
        raise ValueError(f"`extents` must have 3 entries (x, y, z) [m], got shape {e.shape}")
    for name, v in zip(("extents[0]", "extents[1]", "extents[2]"), e, strict=True):
        _positive(name, v)
    return trimesh.creation.box(extents=e)


def cylinder(
    radius: float, length: float, axis: str | Sequence[float] = "z", sections: int = 64
) -> trimesh.Trimesh:
    """A solid circular cylinder centred on the origin.

    The circle is approximated by a regular polygon of ``sections`` sides whose vertices lie on
    the circle (circumradius ``radius``).

    Parameters
    ----------
    radius : float
        Radius [m].
    length : float
        Length along ``axis`` [m].
    axis : {"x", "y", "z"} or (3,) float
        Direction of the cylinder axis.
    sections : int
        Number of sides of the polygon that approximates the circle (>= 3).
    """
    r = _positive("radius", radius)
    h = _positive("length", length)
    mesh = trimesh.creation.cylinder(radius=r, height=h, sections=_sections(sections))
    return _align_z(mesh, axis)


def tube(
    D_outer: float,
    D_inner: float,
    length: float,
    axis: str | Sequence[float] = "z",
    sections: int = 64,
) -> trimesh.Trimesh:
    """A circular tube (hollow cylinder) centred on the origin.

    Parameters
    ----------
    D_outer, D_inner : float
        Outer and inner diameters [m], ``0 <= D_inner < D_outer``. ``D_inner = 0`` gives a solid
        cylinder.
    length : float
        Length along ``axis`` [m].
    axis : {"x", "y", "z"} or (3,) float
        Direction of the tube axis.
    sections : int
        Number of sides of the polygons that approximate the circles (>= 3).
    """
    d_o = _positive("D_outer", D_outer)
    h = _positive("length", length)
    d_i = finite_scalar(D_inner, "`D_inner`", error=ValueError, type_error=TypeError)
    if d_i < 0.0 or d_i >= d_o:
        raise ValueError(
            f"`D_inner` must satisfy 0 <= D_inner < D_outer = {d_o!r} m, got {D_inner!r}"
        )
    n = _sections(sections)
    if d_i == 0.0:
        return cylinder(d_o / 2.0, h, axis=axis, sections=n)
    mesh = trimesh.creation.annulus(r_min=d_i / 2.0, r_max=d_o / 2.0, height=h, sections=n)
    return _align_z(mesh, axis)


def disc(
    radius: float, thickness: float, axis: str | Sequence[float] = "z", sections: int = 64
) -> trimesh.Trimesh:
    """A thin solid disc (a short cylinder) centred on the origin, normal to ``axis``.

    Parameters
    ----------
    radius : float
        Radius [m].
    thickness : float
        Thickness along ``axis`` [m].
    """
    return cylinder(radius, thickness, axis=axis, sections=sections)


def tapered_blade(
    length: float,
    root_chord: float,
    tip_chord: float,
    thickness: float,
    twist: float = 0.0,
    tip_thickness: float | None = None,
    n_sections: int = 24,
) -> trimesh.Trimesh:
    """A tapered, optionally twisted plate: a loft of rectangular sections along the span.

    The root section lies at ``z = 0`` and the tip at ``z = length``. Section ``s`` (``0..1``
    along the span) is a rectangle of chord ``c(s)`` (along ``x``) by thickness ``t(s)`` (along
    ``y``), both varying linearly from root to tip, centred on the span axis and rotated about
    it by ``twist·s``. Untwisted, the solid is a trapezoidal prism of volume
    ``length·t·(root_chord + tip_chord)/2``.

    Parameters
    ----------
    length : float
        Span [m].
    root_chord, tip_chord : float
        Chord at the root and at the tip [m].
    thickness : float
        Thickness at the root [m].
    twist : float
        Twist of the tip section relative to the root about ``+z`` [rad].
    tip_thickness : float, optional
        Thickness at the tip [m]; defaults to ``thickness`` (a plate of uniform thickness).
    n_sections : int
        Number of sections of the loft (>= 2). Only a twisted blade needs more than 2.
    """
    L = _positive("length", length)
    c0 = _positive("root_chord", root_chord)
    c1 = _positive("tip_chord", tip_chord)
    t0 = _positive("thickness", thickness)
    t1 = t0 if tip_thickness is None else _positive("tip_thickness", tip_thickness)
    tw = finite_scalar(twist, "`twist`", error=ValueError, type_error=TypeError)
    n_sec = positive_int(n_sections, "`n_sections`", minimum=2, error=ValueError)
    n = n_sec if tw != 0.0 else 2

    s = np.linspace(0.0, 1.0, n)
    chord = c0 + (c1 - c0) * s
    thick = t0 + (t1 - t0) * s
    # Rectangle corners, counter-clockwise seen from +z.
    unit = np.array([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]])
    vertices = np.empty((n, 4, 3))
    for i in range(n):
        xy = unit * [chord[i], thick[i]]
        ca, sa = np.cos(tw * s[i]), np.sin(tw * s[i])
        vertices[i, :, 0] = ca * xy[:, 0] - sa * xy[:, 1]
        vertices[i, :, 1] = sa * xy[:, 0] + ca * xy[:, 1]
        vertices[i, :, 2] = L * s[i]
    corners = vertices.reshape(-1, 3)
    # Each side quad between two sections is warped when the blade twists; a fan of four
    # triangles about its centre reproduces the volume of the bilinear (ruled) patch, so the
    # lofted volume converges as O(n^-2) instead of O(n^-1) for a single diagonal.
    centres = []
    faces = []
    for i in range(n - 1):
        for k in range(4):
            a, b = 4 * i + k, 4 * i + (k + 1) % 4
            c = len(corners) + len(centres)
            centres.append(corners[[a, b, b + 4, a + 4]].mean(axis=0))
            faces += [[a, b, c], [b, b + 4, c], [b + 4, a + 4, c], [a + 4, a, c]]
    top = 4 * (n - 1)
    faces += [[0, 2, 1], [0, 3, 2], [top, top + 1, top + 2], [top, top + 2, top + 3]]
    all_vertices = np.vstack([corners, np.array(centres)])
    return trimesh.Trimesh(all_vertices, np.array(faces), process=False)


def axes_triad(size: float) -> trimesh.Trimesh:
    """Three arrows along ``x`` (red), ``y`` (green) and ``z`` (blue), each ``size`` long [m].

    The arrows carry face colours, which the viewer draws in place of the object's colour.
    """
    L = _positive("size", size)
    r_shaft, r_head, l_head = 0.025 * L, 0.06 * L, 0.2 * L
    parts = []
    colours = ((230, 40, 40, 255), (40, 190, 40, 255), (40, 80, 230, 255))
    for direction, rgba in zip(("x", "y", "z"), colours, strict=True):
        shaft = trimesh.creation.cylinder(r_shaft, L - l_head, sections=16)
        shaft.apply_translation([0.0, 0.0, (L - l_head) / 2.0])
        head = trimesh.creation.cone(r_head, l_head, sections=16)
        head.apply_translation([0.0, 0.0, L - l_head])
        arrow = trimesh.util.concatenate([shaft, head])
        _align_z(arrow, direction)
        arrow.visual.face_colors = np.tile(rgba, (len(arrow.faces), 1))
        parts.append(arrow)
    return trimesh.util.concatenate(parts)


def ground_plane(size: float | Sequence[float], thickness: float | None = None) -> trimesh.Trimesh:
    """A thin square (or rectangular) slab whose top face is the plane ``z = 0``.

    Parameters
    ----------
    size : float or (2,) float
        Edge length, or edge lengths along ``x`` and ``y`` [m]; centred on the origin.
    thickness : float, optional
        Slab thickness below ``z = 0`` [m]; defaults to 1 % of the larger edge.
    """
    sxy = np.atleast_1d(np.asarray(size, dtype=float))
    if sxy.shape == (1,):
        sxy = np.repeat(sxy, 2)
    if sxy.shape != (2,):
        raise ValueError(f"`size` must be a number or 2 numbers (x, y) [m], got {size!r}")
    sx, sy = _positive("size[0]", sxy[0]), _positive("size[1]", sxy[1])
    t = 0.01 * max(sx, sy) if thickness is None else _positive("thickness", thickness)
    slab = trimesh.creation.box(extents=[sx, sy, t])
    slab.apply_translation([0.0, 0.0, -t / 2.0])
    return slab


def mass_properties(mesh: trimesh.Trimesh, density: float) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, mass centre and central inertia tensor of a homogeneous solid bounded by ``mesh``.

    The integrals are exact for the polyhedron (divergence theorem over the triangles; D. Eberly,
    "Polyhedral Mass Properties (Revisited)", Geometric Tools, 2009), so a polygonal cylinder
    gives the moments of the prism, not of the circular cylinder.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Closed (watertight), consistently wound surface in metres, local frame.
    density : float
        Mass density [kg/m³].

    Returns
    -------
    mass : float
        [kg].
    centre : (3,) ndarray
        Mass centre in the mesh frame [m].
    inertia : (3, 3) ndarray
        Inertia tensor about the mass centre, mesh-frame axes [kg·m²].

    Raises
    ------
    ValueError
        If the mesh is not watertight, has inconsistent face winding, or encloses no volume.
    """
    if not isinstance(mesh, trimesh.Trimesh):
        raise TypeError(f"`mesh` must be a trimesh.Trimesh, got {type(mesh).__name__}")
    rho = _positive("density", density)
    if len(mesh.faces) == 0:
        raise ValueError("`mesh` has no faces, so it bounds no volume")
    if not mesh.is_watertight:
        raise ValueError(
            "`mesh` is not watertight (it has open edges or holes), so it bounds no volume and "
            "its mass properties are undefined; close it first, e.g. with `mesh.fill_holes()`, "
            "`trimesh.repair.fill_holes(mesh)` or `trimesh.repair.stitch(mesh)`"
        )
    if not mesh.is_winding_consistent:
        raise ValueError(
            "`mesh` has inconsistently wound faces; fix them with "
            "`trimesh.repair.fix_winding(mesh)` (or `trimesh.repair.fix_normals(mesh)`)"
        )
    props = trimesh.triangles.mass_properties(mesh.triangles, density=rho)
    volume = float(props.volume)
    if volume < 0.0:
        raise ValueError(
            f"`mesh` is wound inside-out (signed volume {volume:.6g} m³ < 0); flip it with "
            "`mesh.invert()` or `trimesh.repair.fix_inversion(mesh)`"
        )
    if volume == 0.0:
        raise ValueError("`mesh` encloses zero volume")
    inertia = np.array(props.inertia, dtype=float)
    return float(props.mass), np.array(props.center_mass, dtype=float), 0.5 * (inertia + inertia.T)


def load_mesh(path: str | Path, scale: float = 1.0) -> trimesh.Trimesh:
    """Read a triangle mesh from an STL or OBJ file.

    Parameters
    ----------
    path : str or Path
        File to read; the format follows the suffix (see :data:`SUPPORTED_MESH_FORMATS`).
    scale : float
        Factor applied to the coordinates, to convert the file's unit to metres (``1e-3`` for a
        CAD file in millimetres).

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist or is not a file.
    ValueError
        If the suffix is not supported, or the file cannot be parsed into a non-empty mesh.
    """
    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(f"mesh file not found: {str(p)!r}")
    if not p.is_file():
        raise FileNotFoundError(f"mesh path is not a file: {str(p)!r}")
    suffix = p.suffix.lower()
    if suffix not in SUPPORTED_MESH_FORMATS:
        raise ValueError(
            f"unsupported mesh format {suffix or '(no suffix)'!r} for {str(p)!r}; "
            f"supported: {', '.join(SUPPORTED_MESH_FORMATS)}"
        )
    k = _positive("scale", scale)
    try:
        mesh = trimesh.load(p, file_type=suffix[1:], force="mesh")
    except Exception as exc:  # trimesh raises many exception types for bad files
        raise ValueError(f"could not read a mesh from {str(p)!r}: {exc}") from exc
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise ValueError(f"could not read a mesh from {str(p)!r}: the file holds no triangles")
    if not np.all(np.isfinite(mesh.vertices)):
        raise ValueError(f"mesh read from {str(p)!r} has non-finite vertex coordinates")
    if k != 1.0:
        mesh.apply_scale(k)
    return mesh
