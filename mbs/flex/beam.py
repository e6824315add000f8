"""Straight 3-D beam finite elements and their assembly into a :class:`BeamFE` model.

The DOFs of a node (ux, uy, uz, θx, θy, θz), the four families of the element (axial, bend_y,
bend_z, torsion) and the element formulation (Friedman & Kosmatka 1993 with shear, Hermite
element of Przemieniecki 1968 without) are described in :mod:`mbs.fem`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..base.errors import ModelError
from .inputs import (
    PropertyLike,
    _element_property,
    _element_vector,
    _point_inertias,
    _point_masses,
    _positive_int,
    _positive_scalar,
)

__all__ = ["BOUNDARY_CONDITIONS", "MODE_FAMILIES", "BeamFE", "beam_fe"]

#: The most elements :func:`beam_fe` assembles unless told otherwise (keyword ``max_elements``):
#: the stiffness and mass matrices are dense, 6·(n + 1) square, two 0.29 GB arrays at 1000
#: elements (the memory grows with the square of the count, the modal solve with its cube).
MAX_ELEMENTS = 1000

#: Supported boundary conditions. ``clamped-free``: node 0 fixed in all six DOFs.
#: ``free-free``: nothing fixed; the six rigid-body modes are dropped (the body's reference frame
#: carries rigid motion). ``pinned-pinned``: node 0 fixed in ux, uy, uz, θx, the last node in
#: uy, uz (a simply supported beam, axial roller at the far end).
BOUNDARY_CONDITIONS = ("clamped-free", "free-free", "pinned-pinned")

#: Mode families, in the order used to separate degenerate modes, and their DOFs within a node.
MODE_FAMILIES: dict[str, tuple[int, ...]] = {
    "axial": (0,),
    "bend_y": (1, 5),
    "bend_z": (2, 4),
    "torsion": (3,),
}

_FIXED_DOFS = {
    "clamped-free": lambda n_nodes: [(0, d) for d in range(6)],
    "free-free": lambda n_nodes: [],
    "pinned-pinned": lambda n_nodes: [(0, 0), (0, 1), (0, 2), (0, 3),
                                      (n_nodes - 1, 1), (n_nodes - 1, 2)],
}

# Element DOF indices (0..11) of the four families.
_AXIAL = np.array([0, 6])
_TORSION = np.array([3, 9])
_BEND_Y = np.array([1, 5, 7, 11])  # (v1, θz1, v2, θz2), θz = +v'
_BEND_Z = np.array([2, 4, 8, 10])  # (w1, θy1, w2, θy2), θy = −w'
_SIGN_Z = np.array([1.0, -1.0, 1.0, -1.0])

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(4)  # exact to degree 7 on [-1, 1]
_GAUSS_XI = 0.5 * (_GAUSS_X + 1.0)
_GAUSS_WXI = 0.5 * _GAUSS_W


# --------------------------------------------------------------------------------------------
# Element matrices
# --------------------------------------------------------------------------------------------
def _planar_bending(length: float, EI: float, rhoA: float, rhoI: float,
                    kGA: float | None) -> tuple[NDArray, NDArray, NDArray]:
    """Stiffness, consistent mass and unit-tension geometric stiffness of a planar element.

    DOFs ``(v1, θ1, v2, θ2)`` with ``θ = v'`` for Euler–Bernoulli. Interdependent interpolation
    (Friedman & Kosmatka 1993), ``Φ = 12 EI/(κGA l²)``; ``Φ = 0`` gives the Hermite element:

    - ``K = ∫ EI θ'ᵀθ' + κGA γᵀγ dx`` with shear strain ``γ = v' − θ``
    - ``M = ∫ ρA N_vᵀN_v + ρI N_θᵀN_θ dx``
    - ``K_G = ∫ N_v'ᵀ N_v' dx`` (per unit tension; Przemieniecki's stability matrix
      ``(1/30l)[[36, 3l, −36, 3l], [3l, 4l², −3l, −l²], …]`` for ``Φ = 0``)

    integrated by 4-point Gauss quadrature, exact for these polynomials.
    """
    el = length
    phi = 0.0 if kGA is None else 12.0 * EI / (kGA * el**2)
    c = 1.0 / (1.0 + phi)
    K = np.zeros((4, 4))
    M = np.zeros((4, 4))
    G = np.zeros((4, 4))
    for xi, w in zip(_GAUSS_XI, _GAUSS_WXI, strict=True):
        Nv = c * np.array([
            1 - 3 * xi**2 + 2 * xi**3 + phi * (1 - xi),
            el * (xi - 2 * xi**2 + xi**3 + 0.5 * phi * (xi - xi**2)),
            3 * xi**2 - 2 * xi**3 + phi * xi,
            el * (-xi**2 + xi**3 + 0.5 * phi * (-xi + xi**2)),
        ])
        dNv = c * np.array([
            (-6 * xi + 6 * xi**2 - phi) / el,
            1 - 4 * xi + 3 * xi**2 + 0.5 * phi * (1 - 2 * xi),
            (6 * xi - 6 * xi**2 + phi) / el,
            -2 * xi + 3 * xi**2 + 0.5 * phi * (-1 + 2 * xi),
        ])
        Nt = c * np.array([
            6 * (-xi + xi**2) / el,
            1 - 4 * xi + 3 * xi**2 + phi * (1 - xi),
            6 * (xi - xi**2) / el,
            -2 * xi + 3 * xi**2 + phi * xi,
        ])
        dNt = c * np.array([
            6 * (-1 + 2 * xi) / el**2,
            (-4 + 6 * xi - phi) / el,
            6 * (1 - 2 * xi) / el**2,
            (-2 + 6 * xi + phi) / el,
        ])
        wl = w * el
        K += wl * EI * np.outer(dNt, dNt)
        if kGA is not None:
            gam = dNv - Nt
            K += wl * kGA * np.outer(gam, gam)
        M += wl * (rhoA * np.outer(Nv, Nv) + rhoI * np.outer(Nt, Nt))
        G += wl * np.outer(dNv, dNv)
    return K, M, G


def _element_matrices(length: float, EA: float, EIy: float, EIz: float, GJ: float,
                      rhoA: float, rhoJ: float, rhoIy: float, rhoIz: float,
                      kGA_y: float | None, kGA_z: float | None
                      ) -> tuple[NDArray, NDArray, NDArray]:
    """12×12 stiffness, consistent mass and unit-tension geometric stiffness of one element.

    Axial and torsion: ``(EA/l)[[1, −1], [−1, 1]]``, ``(ρA l/6)[[2, 1], [1, 2]]`` (and the
    same with ``GJ``, ``ρJ``) — Przemieniecki (1968), bar and torsion elements. Bending in the
    x–y plane (``EIz``, shear ``kGA_y``) and in the x–z plane (``EIy``, shear ``kGA_z``,
    ``θy = −w'``) from :func:`_planar_bending`.
    """
    el = length
    K = np.zeros((12, 12))
    M = np.zeros((12, 12))
    G = np.zeros((12, 12))
    bar = np.array([[1.0, -1.0], [-1.0, 1.0]])
    bar_mass = np.array([[2.0, 1.0], [1.0, 2.0]]) * (el / 6.0)
    K[np.ix_(_AXIAL, _AXIAL)] = EA / el * bar
    M[np.ix_(_AXIAL, _AXIAL)] = rhoA * bar_mass
    K[np.ix_(_TORSION, _TORSION)] = GJ / el * bar
    M[np.ix_(_TORSION, _TORSION)] = rhoJ * bar_mass
    ky, my, gy = _planar_bending(el, EIz, rhoA, rhoIz, kGA_y)
    K[np.ix_(_BEND_Y, _BEND_Y)] = ky
    M[np.ix_(_BEND_Y, _BEND_Y)] = my
    G[np.ix_(_BEND_Y, _BEND_Y)] = gy
    kz, mz, gz = _planar_bending(el, EIy, rhoA, rhoIy, kGA_z)
    S = np.outer(_SIGN_Z, _SIGN_Z)
    K[np.ix_(_BEND_Z, _BEND_Z)] = S * kz
    M[np.ix_(_BEND_Z, _BEND_Z)] = S * mz
    G[np.ix_(_BEND_Z, _BEND_Z)] = S * gz
    return K, M, G


# --------------------------------------------------------------------------------------------
# Assembled finite-element model
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class BeamFE:
    """Assembled finite-element model of a straight beam along body ``x``.

    Global DOF ``6·j + d`` is DOF ``d`` (ux, uy, uz, θx, θy, θz) of node ``j``.

    Attributes:
        x: (N,) node stations along x [m], ``x[0] = 0``.
        element_nodes: (n_elem, 2) node indices of each element (inner, outer).
        K: (6N, 6N) stiffness [N/m, N, N·m], unconstrained.
        M_consistent: (6N, 6N) consistent mass, point masses and inertias included.
        M_lumped: (6N, 6N) block-diagonal lumped mass built from ``node_masses`` and
            ``node_inertias`` (plus, for a mass centre off the reference axis, the static
            moment coupling a node's translation and rotation, :mod:`mbs.flex.sections`).
        KG_elements: (n_elem, 12, 12) element geometric stiffness per unit axial tension [1/m].
        node_masses: (N,) lumped node masses [kg] (half of each adjacent element + point mass).
        node_inertias: (N, 3, 3) lumped node rotary inertias in body axes [kg·m²].
        free_dofs: indices of the DOFs left free by the boundary condition.
        boundary: one of :data:`BOUNDARY_CONDITIONS`.
        node_offsets: (N, 3) centre of each lumped node mass relative to its node [m] (a mass
            centre off the reference axis, :mod:`mbs.flex.sections`), or ``None``: at the node.
            ``M_lumped`` then couples the node's translation and rotation by the static moment
            ``m·node_offsets``; ``node_inertias`` stay about the node.
    """

    x: NDArray
    element_nodes: NDArray
    K: NDArray
    M_consistent: NDArray
    M_lumped: NDArray
    KG_elements: NDArray
    node_masses: NDArray
    node_inertias: NDArray
    free_dofs: NDArray
    boundary: str
    node_offsets: NDArray | None = None

    @property
    def n_nodes(self) -> int:
        """Number of nodes N."""
        return int(self.x.size)

    @property
    def n_elements(self) -> int:
        """Number of elements N − 1."""
        return int(self.element_nodes.shape[0])

    def element_dofs(self, e: int) -> NDArray:
        """The 12 global DOF indices of element ``e``."""
        i, j = self.element_nodes[e]
        return np.r_[6 * i:6 * i + 6, 6 * j:6 * j + 6]

    def geometric_stiffness(self, axial_forces: ArrayLike) -> NDArray:
        """Assembled geometric stiffness ``Σ_e N_e·K_G,e`` (6N × 6N) for element forces ``N_e``.

        Args:
            axial_forces: (n_elem,) axial force of each element [N], tension positive.
        """
        N = _element_vector("axial_forces", axial_forces, self.n_elements)
        KG = np.zeros_like(self.K)
        for e in range(self.n_elements):
            d = self.element_dofs(e)
            KG[np.ix_(d, d)] += N[e] * self.KG_elements[e]
        return KG


def beam_fe(length: float, *, EA: PropertyLike, EIy: PropertyLike, EIz: PropertyLike,
            GJ: PropertyLike, rhoA: PropertyLike, rhoJ: PropertyLike,
            n_elements: int = 20, rhoIy: PropertyLike | None = None,
            rhoIz: PropertyLike | None = None, kGA_y: PropertyLike | None = None,
            kGA_z: PropertyLike | None = None, rotary_inertia: bool = True,
            point_masses: Mapping[int, float] | None = None,
            point_inertias: Mapping[int, ArrayLike] | None = None,
            boundary: str = "clamped-free", max_elements: int | None = None) -> BeamFE:
    """Assemble the finite-element model of a straight beam along body ``x``.

    Every property may be a scalar, an array of one value per element, or a function of ``x``
    [m] evaluated at each element's midpoint (properties are constant within an element).

    Args:
        length: beam length L [m], > 0. The N = n_elements + 1 nodes are equally spaced.
        EA: axial stiffness [N], > 0.
        EIy: bending stiffness about body y [N·m²], > 0 (displacements along z).
        EIz: bending stiffness about body z [N·m²], > 0 (displacements along y).
        GJ: torsional stiffness [N·m²], > 0.
        rhoA: mass per length [kg/m], > 0.
        rhoJ: polar rotary inertia per length [kg·m], > 0.
        n_elements: number of elements, ≥ 1.
        rhoIy, rhoIz: rotary inertia per length of the section about body y and z [kg·m], ≥ 0;
            default ``rhoJ/2`` each (an axisymmetric section).
        kGA_y, kGA_z: shear stiffness κGA [N] for shear along y and z, > 0; ``None`` (default)
            for Euler–Bernoulli (no shear deformation).
        rotary_inertia: include the section rotary inertia ``rhoIy``, ``rhoIz`` in bending
            (Rayleigh / Timoshenko beam); ``False`` for the classical Euler–Bernoulli beam.
        point_masses: {node index: mass [kg] ≥ 0}; negative indices count from the tip.
        point_inertias: {node index: rotary inertia [kg·m²] about the node, body axes: a (3,)
            diagonal or a symmetric positive semi-definite (3, 3)}.
        boundary: one of :data:`BOUNDARY_CONDITIONS`.
        max_elements: the most elements accepted (default :data:`MAX_ELEMENTS`); more raise
            :class:`~mbs.base.errors.ModelError` before anything is allocated.

    Lumped nodal mass: each element gives half its mass ``ρA l/2`` to each end node and, to each
    end node, the rotary inertia of its half about that node: ``ρJ l/2`` about x and
    ``ρA (l/2)³/3 + ρI l/2 = ρA l³/24 + ρI l/2`` about y and z (so an interior node of equal
    elements gets ``ρA l³/12 + ρI l``).
    """
    length = _positive_scalar("length", length)
    n_elements = _positive_int("n_elements", n_elements)
    _check_element_count("beam_fe", n_elements, max_elements)
    _check_boundary(boundary)
    if not isinstance(rotary_inertia, bool):
        raise TypeError(f"rotary_inertia must be a bool, got {type(rotary_inertia).__name__}")
    n_nodes = n_elements + 1
    x = np.linspace(0.0, length, n_nodes)
    xm = 0.5 * (x[:-1] + x[1:])
    le = np.diff(x)

    def prop(name: str, value: PropertyLike, minimum: str) -> NDArray:
        return _element_property(name, value, xm, minimum)

    EA_e = prop("EA", EA, "positive")
    EIy_e = prop("EIy", EIy, "positive")
    EIz_e = prop("EIz", EIz, "positive")
    GJ_e = prop("GJ", GJ, "positive")
    rhoA_e = prop("rhoA", rhoA, "positive")
    rhoJ_e = prop("rhoJ", rhoJ, "positive")
    rhoIy_e = 0.5 * rhoJ_e if rhoIy is None else prop("rhoIy", rhoIy, "non-negative")
    rhoIz_e = 0.5 * rhoJ_e if rhoIz is None else prop("rhoIz", rhoIz, "non-negative")
    if not rotary_inertia:
        rhoIy_e = np.zeros(n_elements)
        rhoIz_e = np.zeros(n_elements)
    kGAy_e = None if kGA_y is None else prop("kGA_y", kGA_y, "positive")
    kGAz_e = None if kGA_z is None else prop("kGA_z", kGA_z, "positive")

    pm = _point_masses(point_masses, n_nodes)
    pj = _point_inertias(point_inertias, n_nodes)

    elements = []
    masses = pm.copy()
    inertias = pj.copy()
    for e in range(n_elements):
        el = le[e]
        elements.append(_element_matrices(
            el, EA_e[e], EIy_e[e], EIz_e[e], GJ_e[e], rhoA_e[e], rhoJ_e[e], rhoIy_e[e],
            rhoIz_e[e], None if kGAy_e is None else kGAy_e[e],
            None if kGAz_e is None else kGAz_e[e]))
        half_mass = 0.5 * rhoA_e[e] * el
        transverse = rhoA_e[e] * el**3 / 24.0
        half_inertia = np.diag([0.5 * rhoJ_e[e] * el,
                                transverse + 0.5 * rhoIy_e[e] * el,
                                transverse + 0.5 * rhoIz_e[e] * el])
        for node in (e, e + 1):
            masses[node] += half_mass
            inertias[node] += half_inertia
    return _assemble(x, elements, masses, inertias, pm, pj, boundary)


def _check_element_count(caller: str, n_elements: int, max_elements: int | None) -> None:
    """ModelError if ``n_elements`` exceeds ``max_elements`` (default :data:`MAX_ELEMENTS`)."""
    limit = MAX_ELEMENTS if max_elements is None else _positive_int("max_elements", max_elements)
    if n_elements > limit:
        gb = 2 * 8 * (6 * (n_elements + 1)) ** 2 / 1e9
        raise ModelError(
            f"{caller}: n_elements = {n_elements} exceeds the limit of {limit} elements (its "
            f"dense stiffness and mass matrices would take {gb:.3g} GB); raise it with "
            f"{caller}(..., max_elements=...) or mbs.flex.beam.MAX_ELEMENTS")


def _check_boundary(boundary: object) -> None:
    """ValueError unless ``boundary`` is one of :data:`BOUNDARY_CONDITIONS`."""
    if not isinstance(boundary, str) or boundary not in BOUNDARY_CONDITIONS:
        raise ValueError(
            f"boundary must be one of {list(BOUNDARY_CONDITIONS)}, got {boundary!r}")


def _assemble(x: NDArray, elements: list[tuple[NDArray, NDArray, NDArray]],
              masses: NDArray, inertias: NDArray, pm: NDArray, pj: NDArray, boundary: str,
              node_offsets: NDArray | None = None) -> BeamFE:
    """Assemble element matrices and lumped node masses into a :class:`BeamFE`.

    Args:
        x: (N,) node stations [m]; element ``e`` joins nodes ``e`` and ``e + 1``.
        elements: per element, its 12×12 stiffness, consistent mass and unit-tension
            geometric stiffness.
        masses, inertias: (N,) lumped node masses [kg] and (N, 3, 3) rotary inertias about the
            node [kg·m²], point masses ``pm`` and point inertias ``pj`` included.
        pm, pj: (N,) point masses [kg] and (N, 3, 3) point inertias [kg·m²], added to the
            consistent mass.
        boundary: one of :data:`BOUNDARY_CONDITIONS`.
        node_offsets: (N, 3) centre of each lumped node mass relative to the node [m];
            ``None``: at the node. The static moment ``S = m·offset`` couples the node's
            translation and rotation in the lumped mass, ``[[m I, −[S]×], [[S]×, J]]``.
    """
    n_nodes = x.size
    n_elements = len(elements)
    n_dof = 6 * n_nodes
    K = np.zeros((n_dof, n_dof))
    Mc = np.zeros((n_dof, n_dof))
    KG = np.zeros((n_elements, 12, 12))
    for e, (ke, me, ge) in enumerate(elements):
        d = np.r_[6 * e:6 * e + 12]
        K[np.ix_(d, d)] += ke
        Mc[np.ix_(d, d)] += me
        KG[e] = ge
    Ml = np.zeros((n_dof, n_dof))
    for j in range(n_nodes):
        Ml[6 * j:6 * j + 3, 6 * j:6 * j + 3] = masses[j] * np.eye(3)
        Ml[6 * j + 3:6 * j + 6, 6 * j + 3:6 * j + 6] = inertias[j]
        if node_offsets is not None:
            sx, sy, sz = masses[j] * node_offsets[j]
            cross = np.array([[0.0, -sz, sy], [sz, 0.0, -sx], [-sy, sx, 0.0]])
            Ml[6 * j:6 * j + 3, 6 * j + 3:6 * j + 6] = -cross
            Ml[6 * j + 3:6 * j + 6, 6 * j:6 * j + 3] = cross
        Mc[6 * j:6 * j + 3, 6 * j:6 * j + 3] += pm[j] * np.eye(3)
        Mc[6 * j + 3:6 * j + 6, 6 * j + 3:6 * j + 6] += pj[j]
    element_nodes = np.column_stack([np.arange(n_elements), np.arange(1, n_nodes)])
    fixed = {6 * node + dof for node, dof in _FIXED_DOFS[boundary](n_nodes)}
    free = np.array([i for i in range(n_dof) if i not in fixed], dtype=np.int64)
    return BeamFE(x=x, element_nodes=element_nodes, K=K, M_consistent=Mc, M_lumped=Ml,
                  KG_elements=KG, node_masses=masses, node_inertias=inertias, free_dofs=free,
                  boundary=boundary, node_offsets=node_offsets)

