"""Beams from station tables: twisted, tapered beams with offset mass and elastic axes.

A :class:`SectionTable` holds the section properties of a beam at stations ``s`` [m] along
its reference axis (body ``x``), as the distributed-property tables of wind-turbine blades and
towers give them; :func:`beam_fe_from_sections` assembles a :class:`~mbs.flex.beam.BeamFE`
from it, with the DOF conventions of :mod:`mbs.flex.fem`.

Principal axes. The structural twist ``θ(s)`` [rad] turns the section's principal axes about
``+x``: the *edge* direction is ``(0, cos θ, sin θ)``, the *flap* direction
``(0, −sin θ, cos θ)`` (at ``θ = 0`` edge is body ``y``, family ``bend_y``, and flap is body
``z``, family ``bend_z``). ``EI_flap`` is the bending stiffness for displacements along the
flap direction (bending about the edge, or chord, axis), ``EI_edge`` for displacements along
the edge direction. In body axes, on the curvatures ``(κy, κz) = (θy′, θz′) = (−w″, v″)``,

    ``EI(θ) = EI_flap e₁e₁ᵀ + EI_edge e₂e₂ᵀ``,  ``e₁ = (cos θ, sin θ)``, ``e₂ = (−sin θ, cos θ)``

(that is ``Rᵀ diag(EI_flap, EI_edge) R``), which couples ``bend_y`` and ``bend_z``. The element
stiffness is ``∫ Bᵀ D(s) B ds``, ``D = diag(EA, GJ, EI(θ(s)))``, with the twist and all
properties interpolated linearly between stations and integrated by 4-point Gauss quadrature
on each piece of the element between the stations it contains: a twist varying along the
element is integrated, not averaged. Euler–Bernoulli (Hermite) bending; no shear deformation.

Offsets (components along body ``y`` and ``z`` [m], per station, interpolated to the nodes):
the *elastic axis* (tension and shear centre) at ``a`` from the reference axis carries the
stiffness and the geometric stiffness, ``K = Tₐᵀ K_ea Tₐ``; the *mass centre* at ``c`` carries
the translational mass, ``M = T_cᵀ M_ρA T_c + M_rot``, with the nodal rigid links
``T_r = blockdiag(L(r₁), L(r₂))``, ``L(r) = [[I, −[r]×], [0, I]]`` (the displacement of a point
at ``r`` from the node is ``u + θ × r``). A mass offset couples bending and torsion.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..base.errors import ModelError
from .beam import (
    _AXIAL,
    _BEND_Y,
    _BEND_Z,
    _GAUSS_WXI,
    _GAUSS_XI,
    _SIGN_Z,
    _TORSION,
    BeamFE,
    _assemble,
    _check_boundary,
    _check_element_count,
)
from .inputs import _point_inertias, _point_masses, _positive_int

__all__ = ["SectionTable", "beam_fe_from_sections"]

#: Columns that must be > 0 at every station, and their units.
_POSITIVE = {"rhoA": "kg/m", "EI_flap": "N·m²", "EI_edge": "N·m²", "EA": "N", "GJ": "N·m²"}
#: Columns that must be ≥ 0.
_NON_NEGATIVE = {"rhoI_flap": "kg·m", "rhoI_edge": "kg·m"}


def _column(name: str, value: object, n: int, width: int = 0) -> NDArray:
    """``value`` as a read-only float array of ``n`` station values (``(n, width)`` if width)."""
    shape = (n, width) if width else (n,)
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ModelError(f"SectionTable: column {name} must be numeric, got {value!r:.60}"
                         ) from None
    if arr.ndim == 0 and not width:
        arr = np.full(n, float(arr))
    elif width and arr.shape == (width,):
        arr = np.tile(arr, (n, 1))
    if arr.shape != shape:
        what = f"({width},) or ({n}, {width})" if width else f"a scalar or ({n},)"
        raise ModelError(f"SectionTable: column {name} must be {what} (one per station), "
                         f"got shape {arr.shape}")
    bad = ~np.isfinite(arr) if arr.ndim == 1 else ~np.all(np.isfinite(arr), axis=1)
    if np.any(bad):
        i = int(np.argmax(bad))
        raise ModelError(f"SectionTable: column {name} is not finite at station {i}: "
                         f"{arr[i].tolist()}")
    arr.flags.writeable = False
    return arr


@dataclass(frozen=True, eq=False)
class SectionTable:
    """Section properties of a beam at stations along its reference axis (SI units).

    Every column is one value per station (a scalar is repeated at all stations); properties
    vary linearly between stations. After construction every attribute is a read-only array.

    Attributes:
        s: (n,) stations along the reference axis [m], ``s[0] = 0``, strictly increasing,
            ``n ≥ 2``; the beam's length is ``s[-1]``.
        rhoA: mass per length [kg/m], > 0.
        EI_flap: bending stiffness for displacements along the principal flap direction
            [N·m²], > 0 (about the principal edge, or chord, axis).
        EI_edge: bending stiffness for displacements along the principal edge direction
            [N·m²], > 0.
        EA: axial stiffness [N], > 0.
        GJ: torsional stiffness [N·m²], > 0.
        rhoI_flap, rhoI_edge: rotary inertia per length of the section about its mass centre
            [kg·m], ≥ 0, for the section rotation of flap (about the edge axis) and edge
            bending; default 0 (the beam of the ElastoDyn tables has no section rotary
            inertia).
        rhoJ: polar rotary inertia per length about the mass centre [kg·m], > 0; default
            derived as for a homogeneous section, ``rhoA·(EI_flap + EI_edge)/EA``
            (``ρ(I_flap + I_edge) = ρA·(I_flap + I_edge)/A``).
        twist: (n,) structural twist θ [rad]: the angle of the principal axes about ``+x``
            (edge direction ``(0, cos θ, sin θ)``); default 0.
        mass_offset: (n, 2) mass centre from the reference axis, body ``(y, z)`` [m];
            default 0.
        elastic_offset: (n, 2) elastic axis (tension and shear centre) from the reference
            axis, body ``(y, z)`` [m]; default 0.

    Raises:
        ModelError: naming the column and the station index of the first bad value.
    """

    s: NDArray
    rhoA: NDArray
    EI_flap: NDArray
    EI_edge: NDArray
    EA: NDArray
    GJ: NDArray
    rhoI_flap: NDArray | float = 0.0
    rhoI_edge: NDArray | float = 0.0
    rhoJ: NDArray | None = None
    twist: NDArray | float = 0.0
    mass_offset: NDArray | tuple[float, float] = (0.0, 0.0)
    elastic_offset: NDArray | tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        try:
            s = np.array(self.s, dtype=float)
        except (TypeError, ValueError):
            raise ModelError(f"SectionTable: column s must be numeric, got {self.s!r:.60}"
                             ) from None
        if s.ndim != 1 or s.size < 2:
            raise ModelError(f"SectionTable: column s must be 1-D with at least 2 stations, "
                             f"got shape {s.shape}")
        n = s.size
        s = _column("s", s, n)
        if s[0] != 0.0:
            raise ModelError(f"SectionTable: column s must start at 0 (the root), got "
                             f"{s[0]} at station 0")
        step = np.diff(s)
        if np.any(step <= 0.0):
            i = int(np.argmax(step <= 0.0)) + 1
            raise ModelError(f"SectionTable: column s must be strictly increasing, got "
                             f"{s[i]} at station {i} after {s[i - 1]}")
        set_ = object.__setattr__
        set_(self, "s", s)
        for name in ("rhoA", "EI_flap", "EI_edge", "EA", "GJ", "rhoI_flap", "rhoI_edge",
                     "twist"):
            set_(self, name, _column(name, getattr(self, name), n))
        for name in ("mass_offset", "elastic_offset"):
            set_(self, name, _column(name, getattr(self, name), n, width=2))
        if self.rhoJ is None:
            rhoJ = self.rhoA * (self.EI_flap + self.EI_edge) / self.EA
            rhoJ.flags.writeable = False
            set_(self, "rhoJ", rhoJ)
        else:
            set_(self, "rhoJ", _column("rhoJ", self.rhoJ, n))
        for name, unit in {**_POSITIVE, "rhoJ": "kg·m"}.items():
            _check_sign(name, getattr(self, name), unit, strict=True, s=s)
        for name, unit in _NON_NEGATIVE.items():
            _check_sign(name, getattr(self, name), unit, strict=False, s=s)

    @classmethod
    def from_fractions(cls, length: float, fractions: ArrayLike, **columns: object
                       ) -> SectionTable:
        """A table from stations given as fractions of the length (``BlFract``, ``HtFract``).

        Args:
            length: the beam's length L [m], > 0 (a blade: tip radius − hub radius).
            fractions: (n,) station fractions [-], from 0 to 1, strictly increasing.
            columns: the other columns of :class:`SectionTable` (``rhoA``, ``EI_flap``, …).
        """
        try:
            L = float(length)
        except (TypeError, ValueError):
            raise ModelError(f"SectionTable.from_fractions: length must be a number, got "
                             f"{length!r:.60}") from None
        if not np.isfinite(L) or L <= 0.0:
            raise ModelError(f"SectionTable.from_fractions: length must be > 0 m, got {L}")
        f = _column("fractions", fractions, np.size(fractions))
        if f.ndim != 1 or f.size < 2 or f[0] != 0.0 or f[-1] != 1.0:
            raise ModelError(f"SectionTable.from_fractions: fractions must run from 0 to 1, "
                             f"got {f[0]} .. {f[-1]} ({f.size} stations)")
        s = L * f
        s[-1] = L
        return cls(s=s, **columns)

    @property
    def length(self) -> float:
        """Length of the beam L = ``s[-1]`` [m]."""
        return float(self.s[-1])

    @property
    def n_stations(self) -> int:
        """Number of stations n."""
        return int(self.s.size)

    def adjusted(self, *, mass: float = 1.0, flap: float = 1.0, edge: float = 1.0
                 ) -> SectionTable:
        """The table with ElastoDyn's adjustment factors applied.

        ``mass`` multiplies the mass density: ``rhoA`` and, with it, the rotary inertias
        ``rhoI_flap``, ``rhoI_edge``, ``rhoJ`` (ElastoDyn's ``AdjBlMs``, ``AdjTwMa``); ``flap``
        multiplies ``EI_flap`` (``AdjFlSt``; a tower's ``AdjFASt`` or ``AdjSSSt``, whichever
        direction is the flap column) and ``edge`` multiplies ``EI_edge`` (``AdjEdSt``).

        Args:
            mass, flap, edge: factors [-], finite and > 0.
        """
        factors = {"mass": mass, "flap": flap, "edge": edge}
        for name, value in factors.items():
            ok = isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(
                value, bool) and np.isfinite(value) and value > 0.0
            if not ok:
                raise ModelError(f"SectionTable.adjusted: factor {name} must be a finite "
                                 f"number > 0, got {value!r}")
        return dataclasses.replace(
            self, rhoA=self.rhoA * mass, rhoI_flap=self.rhoI_flap * mass,
            rhoI_edge=self.rhoI_edge * mass, rhoJ=self.rhoJ * mass,
            EI_flap=self.EI_flap * flap, EI_edge=self.EI_edge * edge)

    def mass_properties(self) -> tuple[float, float, float]:
        """Mass [kg], first [kg·m] and second [kg·m²] moments of ``rhoA`` about ``s = 0``.

        Exact integrals ``∫ρA sᵏ ds`` (k = 0, 1, 2) of the linearly interpolated ``rhoA``.
        """
        x, w = _quadrature(self.s, 0.0, self.length)
        rho = np.interp(x, self.s, self.rhoA)
        return float(w @ rho), float(w @ (rho * x)), float(w @ (rho * x**2))

    def _at(self, x: NDArray) -> dict[str, NDArray]:
        """All columns linearly interpolated at stations ``x`` [m]."""
        out = {name: np.interp(x, self.s, getattr(self, name))
               for name in ("rhoA", "EI_flap", "EI_edge", "EA", "GJ", "rhoI_flap",
                            "rhoI_edge", "rhoJ", "twist")}
        for name in ("mass_offset", "elastic_offset"):
            arr = getattr(self, name)
            out[name] = np.column_stack([np.interp(x, self.s, arr[:, k]) for k in range(2)])
        return out


def _check_sign(name: str, values: NDArray, unit: str, *, strict: bool, s: NDArray) -> None:
    """ModelError naming the column and the first station where ``values`` is not > 0 (≥ 0)."""
    bad = values <= 0.0 if strict else values < 0.0
    if np.any(bad):
        i = int(np.argmax(bad))
        rule = "> 0" if strict else ">= 0"
        raise ModelError(f"SectionTable: column {name} must be {rule} {unit}, got {values[i]} "
                         f"at station {i} (s = {s[i]:.6g} m)")


# --------------------------------------------------------------------------------------------
# Element matrices
# --------------------------------------------------------------------------------------------
def _quadrature(stations: NDArray, a: float, b: float) -> tuple[NDArray, NDArray]:
    """Points [m] and weights [m] of 4-point Gauss rules on each piece of ``[a, b]`` between
    the stations inside it: exact for polynomials of degree 7 times the piecewise-linear
    interpolant of the table."""
    inner = stations[(stations > a) & (stations < b)]
    edges = np.concatenate([[a], inner, [b]])
    h = np.diff(edges)
    x = (edges[:-1, None] + h[:, None] * _GAUSS_XI[None, :]).ravel()
    w = (h[:, None] * _GAUSS_WXI[None, :]).ravel()
    return x, w


def _shapes(xi: NDArray, el: float) -> tuple[NDArray, NDArray, NDArray]:
    """Interpolation at ``ξ = (x − x₁)/l`` of the 12-DOF Euler–Bernoulli element.

    Returns ``N`` (P, 6, 12) of the fields ``(ux, uy, uz, θx, θy, θz)`` with ``θz = v′``,
    ``θy = −w′``; ``B`` (P, 4, 12) of the strains ``(ux′, θx′, θy′, θz′)``; ``Ng`` (P, 2, 12)
    of the slopes ``(v′, w′)``.
    """
    P = xi.size
    H = np.stack([1 - 3 * xi**2 + 2 * xi**3, el * (xi - 2 * xi**2 + xi**3),
                  3 * xi**2 - 2 * xi**3, el * (-xi**2 + xi**3)], axis=1)
    dH = np.stack([(-6 * xi + 6 * xi**2) / el, 1 - 4 * xi + 3 * xi**2,
                   (6 * xi - 6 * xi**2) / el, -2 * xi + 3 * xi**2], axis=1)
    d2H = np.stack([(-6 + 12 * xi) / el**2, (-4 + 6 * xi) / el,
                    (6 - 12 * xi) / el**2, (-2 + 6 * xi) / el], axis=1)
    lin = np.stack([1 - xi, xi], axis=1)
    dlin = np.tile([-1.0 / el, 1.0 / el], (P, 1))
    N = np.zeros((P, 6, 12))
    B = np.zeros((P, 4, 12))
    Ng = np.zeros((P, 2, 12))
    N[:, 0, _AXIAL] = lin
    N[:, 3, _TORSION] = lin
    N[:, 1, _BEND_Y] = H
    N[:, 5, _BEND_Y] = dH
    N[:, 2, _BEND_Z] = _SIGN_Z * H
    N[:, 4, _BEND_Z] = -_SIGN_Z * dH
    B[:, 0, _AXIAL] = dlin
    B[:, 1, _TORSION] = dlin
    B[:, 2, _BEND_Z] = -_SIGN_Z * d2H
    B[:, 3, _BEND_Y] = d2H
    Ng[:, 0, _BEND_Y] = dH
    Ng[:, 1, _BEND_Z] = _SIGN_Z * dH
    return N, B, Ng


def _principal(theta: NDArray, flap: NDArray, edge: NDArray) -> NDArray:
    """(P, 2, 2) ``flap·e₁e₁ᵀ + edge·e₂e₂ᵀ``, ``e₁ = (cos θ, sin θ)``, ``e₂ = (−sin θ, cos θ)``:
    a principal-axes property on the body ``(y, z)`` rotation components."""
    e1 = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    e2 = np.stack([-np.sin(theta), np.cos(theta)], axis=1)
    return (flap[:, None, None] * e1[:, :, None] * e1[:, None, :]
            + edge[:, None, None] * e2[:, :, None] * e2[:, None, :])


def _link(offsets: NDArray) -> NDArray:
    """12×12 rigid links of an element's two nodes to points at body ``(y, z)`` offsets
    (2, 2) [m]: DOFs of the offset points ``= T ·`` DOFs of the nodes."""
    T = np.eye(12)
    for k, (ry, rz) in enumerate(offsets):
        r = np.array([0.0, ry, rz])
        cross = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
        T[6 * k:6 * k + 3, 6 * k + 3:6 * k + 6] = -cross
    return T


def _section_element(table: SectionTable, xa: float, xb: float, elastic: NDArray,
                     mass: NDArray, rotary_inertia: bool) -> tuple[NDArray, NDArray, NDArray]:
    """Stiffness, consistent mass and unit-tension geometric stiffness of the element
    ``[xa, xb]`` [m], for nodal elastic-axis and mass-centre offsets (2, 2) [m]."""
    el = xb - xa
    x, w = _quadrature(table.s, xa, xb)
    p = table._at(x)
    N, B, Ng = _shapes((x - xa) / el, el)
    D = np.zeros((x.size, 4, 4))
    D[:, 0, 0] = p["EA"]
    D[:, 1, 1] = p["GJ"]
    D[:, 2:, 2:] = _principal(p["twist"], p["EI_flap"], p["EI_edge"])
    J = np.zeros((x.size, 3, 3))
    J[:, 0, 0] = p["rhoJ"]
    if rotary_inertia:
        J[:, 1:, 1:] = _principal(p["twist"], p["rhoI_flap"], p["rhoI_edge"])
    K = np.einsum("p,pai,pab,pbj->ij", w, B, D, B)
    Mt = np.einsum("p,pai,paj->ij", w * p["rhoA"], N[:, :3], N[:, :3])
    Mr = np.einsum("p,pai,pab,pbj->ij", w, N[:, 3:], J, N[:, 3:])
    G = np.einsum("p,pai,paj->ij", w, Ng, Ng)
    Ta = _link(elastic)
    Tc = _link(mass)
    return Ta.T @ K @ Ta, Tc.T @ Mt @ Tc + Mr, Ta.T @ G @ Ta


def _half_lumped(table: SectionTable, a: float, b: float, node_x: float,
                 rotary_inertia: bool) -> tuple[float, NDArray]:
    """Mass [kg] and rotary inertia about its node [kg·m²] (3, 3) of the piece ``[a, b]``
    lumped at its node (offset terms excluded): ``∫ρA``, ``∫ρA d²·diag(0, 1, 1) + J_c``."""
    x, w = _quadrature(table.s, a, b)
    p = table._at(x)
    J = np.zeros((x.size, 3, 3))
    J[:, 0, 0] = p["rhoJ"]
    if rotary_inertia:
        J[:, 1:, 1:] = _principal(p["twist"], p["rhoI_flap"], p["rhoI_edge"])
    spread = w @ (p["rhoA"] * (x - node_x) ** 2)
    inertia = np.einsum("p,pab->ab", w, J) + spread * np.diag([0.0, 1.0, 1.0])
    return float(w @ p["rhoA"]), inertia


# --------------------------------------------------------------------------------------------
# Assembly
# --------------------------------------------------------------------------------------------
def _mesh(table: SectionTable, n_elements: int | None, nodes: ArrayLike | None) -> NDArray:
    """Node stations [m]: the table's stations, a uniform mesh, or the given nodes."""
    L = table.length
    if n_elements is not None and nodes is not None:
        raise ModelError("beam_fe_from_sections: give n_elements or nodes, not both")
    if nodes is None and n_elements is None:
        return table.s.copy()
    if nodes is None:
        n = _positive_int("n_elements", n_elements)
        return np.linspace(0.0, L, n + 1)
    try:
        x = np.array(nodes, dtype=float)
    except (TypeError, ValueError):
        raise ModelError(f"beam_fe_from_sections: nodes must be numeric, got {nodes!r:.60}"
                         ) from None
    if x.ndim != 1 or x.size < 2 or not np.all(np.isfinite(x)):
        raise ModelError(f"beam_fe_from_sections: nodes must be a finite 1-D array of at least "
                         f"2 stations [m], got shape {x.shape}")
    if x[0] != 0.0 or abs(x[-1] - L) > 1e-12 * L:
        raise ModelError(f"beam_fe_from_sections: nodes must run from 0 to the table's length "
                         f"{L} m, got {x[0]} .. {x[-1]}")
    step = np.diff(x)
    if np.any(step <= 0.0):
        i = int(np.argmax(step <= 0.0)) + 1
        raise ModelError(f"beam_fe_from_sections: nodes must be strictly increasing, got "
                         f"{x[i]} at node {i} after {x[i - 1]}")
    x[-1] = L
    return x


def beam_fe_from_sections(table: SectionTable, n_elements: int | None = None, *,
                          nodes: ArrayLike | None = None, rotary_inertia: bool = True,
                          point_masses: Mapping[int, float] | None = None,
                          point_inertias: Mapping[int, ArrayLike] | None = None,
                          boundary: str = "clamped-free",
                          max_elements: int | None = None) -> BeamFE:
    """Assemble the finite-element model of a beam described by a station table.

    The mesh: the table's stations (neither ``n_elements`` nor ``nodes`` given), a uniform
    mesh of ``n_elements`` elements, or the given ``nodes``. Within each element the table is
    interpolated linearly and integrated exactly piece by piece between the stations it
    contains (4-point Gauss per piece; the twist enters through ``cos θ``, ``sin θ`` and is
    integrated to the rule's accuracy). Euler–Bernoulli elements; the DOFs and the families
    of :mod:`mbs.flex.fem`; principal axes, twist and offsets as in :mod:`mbs.flex.sections`.

    Lumped mass: node ``j`` receives the mass ``∫ρA`` of the half of each adjacent element
    next to it, placed at the mass-centre offset ``c_j`` interpolated at the node (its static
    moment ``m c_j`` couples translation and rotation in ``M_lumped``; ``BeamFE.node_offsets``
    holds the centre of each node's mass, point masses included), and the rotary
    inertia about the node ``∫ρA d² (about y and z) + ∫J_c + m(|c_j|² I − c_j c_jᵀ)``, ``d`` the
    distance along x from the node, ``J_c`` the section's (twisted) rotary inertia. For a
    uniform table this is the rule of :func:`~mbs.flex.beam.beam_fe`.

    Args:
        table: the section properties.
        n_elements: number of equal elements, ≥ 1.
        nodes: (N,) node stations [m], strictly increasing from 0 to ``table.length``.
        rotary_inertia: include ``rhoI_flap``, ``rhoI_edge`` in bending (``rhoJ`` always).
        point_masses: {node index: mass [kg] ≥ 0}; negative indices count from the tip.
        point_inertias: {node index: rotary inertia [kg·m²] about the node, body axes: a (3,)
            diagonal or a symmetric positive semi-definite (3, 3)}.
        boundary: one of :data:`~mbs.flex.beam.BOUNDARY_CONDITIONS`.
        max_elements: the most elements accepted (default
            :data:`~mbs.flex.beam.MAX_ELEMENTS`).

    Raises:
        ModelError: a bad mesh, or too many elements; TypeError for a table of the wrong type.
    """
    if not isinstance(table, SectionTable):
        raise TypeError(f"beam_fe_from_sections: table must be a SectionTable, got "
                        f"{type(table).__name__}")
    x = _mesh(table, n_elements, nodes)
    n_el = x.size - 1
    _check_element_count("beam_fe_from_sections", n_el, max_elements)
    _check_boundary(boundary)
    if not isinstance(rotary_inertia, bool):
        raise TypeError(f"rotary_inertia must be a bool, got {type(rotary_inertia).__name__}")
    n_nodes = x.size
    pm = _point_masses(point_masses, n_nodes)
    pj = _point_inertias(point_inertias, n_nodes)
    at_nodes = table._at(x)
    elastic = at_nodes["elastic_offset"]
    centre = at_nodes["mass_offset"]
    elements = []
    masses = np.zeros(n_nodes)
    inertias = np.zeros((n_nodes, 3, 3))
    for e in range(n_el):
        xa, xb = x[e], x[e + 1]
        elements.append(_section_element(table, xa, xb, elastic[e:e + 2], centre[e:e + 2],
                                         rotary_inertia))
        xm = 0.5 * (xa + xb)
        for node, (a, b) in ((e, (xa, xm)), (e + 1, (xm, xb))):
            m, J = _half_lumped(table, a, b, x[node], rotary_inertia)
            masses[node] += m
            inertias[node] += J
    c3 = np.column_stack([np.zeros(n_nodes), centre])
    offset_inertia = (np.einsum("j,jk->j", masses, c3**2)[:, None, None] * np.eye(3)
                      - np.einsum("j,ja,jb->jab", masses, c3, c3))
    static = masses[:, None] * c3
    masses += pm
    inertias += offset_inertia + pj
    offsets = static / masses[:, None] if np.any(static != 0.0) else None
    return _assemble(x, elements, masses, inertias, pm, pj, boundary, offsets)
