"""Straight 3-D beam finite elements and modal reduction to a lumped-node flexible body.

A beam lies along the body ``x`` axis, node 0 at the body origin. Each node carries six degrees
of freedom, in this order::

    0 ux   1 uy   2 uz   3 θx   4 θy   5 θz        (translations [m], small rotations [rad])

and each two-node element twelve (node 1, then node 2). The element decouples into four
families, which also name the modes:

=========  ==========================  ===============  ===============================
family     motion                      element DOFs     stiffness / inertia per length
=========  ==========================  ===============  ===============================
axial      ux                          ux               EA [N], ρA [kg/m]
bend_y     displacement along y        uy, θz = v'      EIz [N·m²], ρA, ρIz [kg·m]
bend_z     displacement along z        uz, θy = −w'     EIy [N·m²], ρA, ρIy [kg·m]
torsion    rotation about x            θx               GJ [N·m²], ρJ [kg·m]
=========  ==========================  ===============  ===============================

``EIy`` is the bending stiffness about the body ``y`` axis, so it governs displacements along
``z`` (family ``bend_z``), and ``EIz`` governs displacements along ``y`` (``bend_y``).

Bending uses the two-node element with interdependent interpolation of Friedman & Kosmatka
(1993): cubic displacement, quadratic rotation, constant shear strain, with the shear parameter
``Φ = 12 EI / (κGA l²)``. With no shear stiffness given ``Φ = 0`` and the element is the
Euler–Bernoulli (Hermite) element of Przemieniecki, *Theory of Matrix Structural Analysis* (1968),
with its consistent mass and its geometric ("stability") matrix for an axial force.

The flexible body downstream is described by lumped nodes (a point mass ``m_k`` with a 3×3 rotary
inertia ``J_k`` at each node, translational shape ``Φ_k`` and rotational shape ``Ψ_k``).
:func:`modal_reduction` solves ``K v = ω² M v`` with the lumped mass (default; then the nodal
description's modal mass is exactly the identity and its frequencies are the body's) or with the
consistent mass, and returns a :class:`ModalBeam`.

Geometric stiffening: for an element ``e`` carrying the axial force ``N_e`` (tension positive),
the reduced geometric stiffness is ``K_g = Σ_e N_e · ModalBeam.geometric_stiffness[e]``. The
force ``N_e`` follows from the inertial load of the lumped nodes beyond the element,
``N_e = −Σ_{j beyond e} m_j · a_j,x + F_tip`` (see :meth:`ModalBeam.axial_forces`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "BOUNDARY_CONDITIONS",
    "MASS_MODELS",
    "MODE_FAMILIES",
    "BeamFE",
    "ModalBeam",
    "TubeSection",
    "beam_fe",
    "beam_modes",
    "modal_reduction",
    "tube_section",
]

#: Supported boundary conditions. ``clamped-free``: node 0 fixed in all six DOFs.
#: ``free-free``: nothing fixed; the six rigid-body modes are dropped (the body's reference frame
#: carries rigid motion). ``pinned-pinned``: node 0 fixed in ux, uy, uz, θx, the last node in
#: uy, uz (a simply supported beam, axial roller at the far end).
BOUNDARY_CONDITIONS = ("clamped-free", "free-free", "pinned-pinned")

#: Mass models for the eigenproblem.
MASS_MODELS = ("lumped", "consistent")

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
_RIGID_PER_FAMILY = {
    "clamped-free": {"axial": 0, "bend_y": 0, "bend_z": 0, "torsion": 0},
    "free-free": {"axial": 1, "bend_y": 2, "bend_z": 2, "torsion": 1},
    "pinned-pinned": {"axial": 0, "bend_y": 0, "bend_z": 0, "torsion": 0},
}
_N_RIGID = {bc: sum(counts.values()) for bc, counts in _RIGID_PER_FAMILY.items()}
# Family index (in MODE_FAMILIES order) of each of the six node DOFs.
_FAMILY_OF_DOF = np.array([0, 1, 2, 3, 2, 1])

# Element DOF indices (0..11) of the four families.
_AXIAL = np.array([0, 6])
_TORSION = np.array([3, 9])
_BEND_Y = np.array([1, 5, 7, 11])  # (v1, θz1, v2, θz2), θz = +v'
_BEND_Z = np.array([2, 4, 8, 10])  # (w1, θy1, w2, θy2), θy = −w'
_SIGN_Z = np.array([1.0, -1.0, 1.0, -1.0])

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(4)  # exact to degree 7 on [-1, 1]
_GAUSS_XI = 0.5 * (_GAUSS_X + 1.0)
_GAUSS_WXI = 0.5 * _GAUSS_W

PropertyLike = float | ArrayLike | Callable[[float], float]


# --------------------------------------------------------------------------------------------
# Cross-section helper
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class TubeSection:
    """Properties of a circular tube section (SI units).

    Attributes: ``A`` area [m²]; ``I`` second moment of area about a diameter [m⁴];
    ``J`` polar moment = torsion constant [m⁴]; ``EA`` [N]; ``EI`` [N·m²]; ``GJ`` [N·m²];
    ``rhoA`` mass per length [kg/m]; ``rhoJ`` polar rotary inertia per length [kg·m];
    ``rhoI`` rotary inertia per length about a diameter [kg·m]; ``kappa`` Cowper's shear
    coefficient [-]; ``kGA`` shear stiffness [N]; ``E``, ``G`` [Pa]; ``rho`` [kg/m³].
    """

    A: float
    I: float  # noqa: E741 - the textbook symbol
    J: float
    EA: float
    EI: float
    GJ: float
    rhoA: float
    rhoJ: float
    rhoI: float
    kappa: float
    kGA: float
    E: float
    G: float
    rho: float


def tube_section(D_outer: float, D_inner: float, E: float, rho: float,
                 G: float | None = None) -> TubeSection:
    """Section properties of a circular tube.

    ``A = π(D_o² − D_i²)/4``, ``I = π(D_o⁴ − D_i⁴)/64``, ``J = 2I``; ``G`` defaults to
    ``E / (2(1 + 0.3))`` (steel, ν = 0.3). Cowper's (1966) shear coefficient of a hollow circle,
    ``κ = 6(1+ν)(1+m²)² / ((7+6ν)(1+m²)² + (20+12ν)m²)``, ``m = D_i/D_o``, ``ν = E/(2G) − 1``.

    Args:
        D_outer: outer diameter [m], > 0.
        D_inner: inner diameter [m], 0 ≤ D_inner < D_outer (0 for a solid rod).
        E: Young's modulus [Pa], > 0.
        rho: density [kg/m³], > 0.
        G: shear modulus [Pa], > 0; default ``E/2.6``.
    """
    D_outer = _positive_scalar("D_outer", D_outer)
    D_inner = _finite_scalar("D_inner", D_inner)
    if not 0.0 <= D_inner < D_outer:
        raise ValueError(
            f"D_inner must satisfy 0 <= D_inner < D_outer = {D_outer} m, got {D_inner}")
    E = _positive_scalar("E", E)
    rho = _positive_scalar("rho", rho)
    G = E / (2.0 * 1.3) if G is None else _positive_scalar("G", G)
    A = np.pi * (D_outer**2 - D_inner**2) / 4.0
    second = np.pi * (D_outer**4 - D_inner**4) / 64.0
    J = 2.0 * second
    nu = E / (2.0 * G) - 1.0
    m2 = (D_inner / D_outer) ** 2
    kappa = 6.0 * (1 + nu) * (1 + m2) ** 2 / ((7 + 6 * nu) * (1 + m2) ** 2 + (20 + 12 * nu) * m2)
    return TubeSection(A=A, I=second, J=J, EA=E * A, EI=E * second, GJ=G * J, rhoA=rho * A,
                       rhoJ=rho * J, rhoI=rho * second, kappa=kappa, kGA=kappa * G * A,
                       E=E, G=G, rho=rho)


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
            ``node_inertias``.
        KG_elements: (n_elem, 12, 12) element geometric stiffness per unit axial tension [1/m].
        node_masses: (N,) lumped node masses [kg] (half of each adjacent element + point mass).
        node_inertias: (N, 3, 3) lumped node rotary inertias in body axes [kg·m²].
        free_dofs: indices of the DOFs left free by the boundary condition.
        boundary: one of :data:`BOUNDARY_CONDITIONS`.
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
            boundary: str = "clamped-free") -> BeamFE:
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

    Lumped nodal mass: each element gives half its mass ``ρA l/2`` to each end node and, to each
    end node, the rotary inertia of its half about that node: ``ρJ l/2`` about x and
    ``ρA (l/2)³/3 + ρI l/2 = ρA l³/24 + ρI l/2`` about y and z (so an interior node of equal
    elements gets ``ρA l³/12 + ρI l``).
    """
    length = _positive_scalar("length", length)
    n_elements = _positive_int("n_elements", n_elements)
    if not isinstance(boundary, str) or boundary not in BOUNDARY_CONDITIONS:
        raise ValueError(
            f"boundary must be one of {list(BOUNDARY_CONDITIONS)}, got {boundary!r}")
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

    n_dof = 6 * n_nodes
    K = np.zeros((n_dof, n_dof))
    Mc = np.zeros((n_dof, n_dof))
    KG = np.zeros((n_elements, 12, 12))
    masses = pm.copy()
    inertias = pj.copy()
    element_nodes = np.column_stack([np.arange(n_elements), np.arange(1, n_nodes)])
    for e in range(n_elements):
        el = le[e]
        ke, me, ge = _element_matrices(
            el, EA_e[e], EIy_e[e], EIz_e[e], GJ_e[e], rhoA_e[e], rhoJ_e[e], rhoIy_e[e],
            rhoIz_e[e], None if kGAy_e is None else kGAy_e[e],
            None if kGAz_e is None else kGAz_e[e])
        d = np.r_[6 * e:6 * e + 12]
        K[np.ix_(d, d)] += ke
        Mc[np.ix_(d, d)] += me
        KG[e] = ge
        half_mass = 0.5 * rhoA_e[e] * el
        transverse = rhoA_e[e] * el**3 / 24.0
        half_inertia = np.diag([0.5 * rhoJ_e[e] * el,
                                transverse + 0.5 * rhoIy_e[e] * el,
                                transverse + 0.5 * rhoIz_e[e] * el])
        for node in (e, e + 1):
            masses[node] += half_mass
            inertias[node] += half_inertia
    Ml = np.zeros((n_dof, n_dof))
    for j in range(n_nodes):
        Ml[6 * j:6 * j + 3, 6 * j:6 * j + 3] = masses[j] * np.eye(3)
        Ml[6 * j + 3:6 * j + 6, 6 * j + 3:6 * j + 6] = inertias[j]
        Mc[6 * j:6 * j + 3, 6 * j:6 * j + 3] += pm[j] * np.eye(3)
        Mc[6 * j + 3:6 * j + 6, 6 * j + 3:6 * j + 6] += pj[j]
    fixed = {6 * node + dof for node, dof in _FIXED_DOFS[boundary](n_nodes)}
    free = np.array([i for i in range(n_dof) if i not in fixed], dtype=np.int64)
    return BeamFE(x=x, element_nodes=element_nodes, K=K, M_consistent=Mc, M_lumped=Ml,
                  KG_elements=KG, node_masses=masses, node_inertias=inertias, free_dofs=free,
                  boundary=boundary)


# --------------------------------------------------------------------------------------------
# Modal reduction
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ModalBeam:
    """A modally reduced beam as a lumped-node flexible body (body axes, SI units).

    Node ``j`` is a point mass ``masses[j]`` with rotary inertia ``inertias[j]`` at
    ``positions[j]``; its elastic displacement is ``phi[j] @ η`` [m] and its small elastic
    rotation ``psi[j] @ η`` [rad], for modal coordinates ``η`` (size k).

    Attributes:
        positions: (N, 3) undeformed node positions [m]; node 0 at the body origin (the clamp).
        masses: (N,) node masses [kg].
        inertias: (N, 3, 3) node rotary inertias about the node, body axes [kg·m²].
        phi: (N, 3, k) translational mode shapes [m per unit η], mass-normalized: with
            ``mass_model="lumped"``, ``Σ_j m_j Φ_jᵀΦ_j + Ψ_jᵀJ_jΨ_j = I`` (η in √kg·m).
        psi: (N, 3, k) rotational mode shapes [rad per unit η].
        stiffness: (k, k) modal stiffness ``diag(ω²)`` [1/s²] (unit modal mass).
        frequencies: (k,) natural frequencies ω [rad/s].
        mode_names: k names ``<family><index>``: ``bend_y1`` is the first mode displaced along
            y, then ``bend_z``, ``torsion``, ``axial`` (see :data:`MODE_FAMILIES`).
        geometric_stiffness: (n_elem, k, k) ``Φᵀ K_G,e Φ`` of each element's geometric stiffness
            for a unit axial tension [1/(kg·m)]: times ``N_e`` [N] it is a modal stiffness
            [1/s²].
        element_nodes: (n_elem, 2) node indices of each element (inner, outer).
        mass_model: ``"lumped"`` or ``"consistent"``: the mass matrix of the eigenproblem. With
            ``"lumped"`` the nodal description's modal mass is exactly the identity.
        boundary: the boundary condition of the modes.
    """

    positions: NDArray
    masses: NDArray
    inertias: NDArray
    phi: NDArray
    psi: NDArray
    stiffness: NDArray
    frequencies: NDArray
    mode_names: list[str]
    geometric_stiffness: NDArray
    element_nodes: NDArray
    mass_model: str
    boundary: str

    @property
    def n_modes(self) -> int:
        """Number of modes k."""
        return len(self.mode_names)

    @property
    def n_nodes(self) -> int:
        """Number of nodes N."""
        return int(self.masses.size)

    @property
    def n_elements(self) -> int:
        """Number of elements."""
        return int(self.element_nodes.shape[0])

    def mode_index(self, name: str) -> int:
        """Index of the mode called ``name`` (e.g. ``"bend_y1"``)."""
        if name not in self.mode_names:
            raise ValueError(f"unknown mode {name!r}; valid names: {self.mode_names}")
        return self.mode_names.index(name)

    def modal_mass(self) -> NDArray:
        """Modal mass of the nodal description, ``Σ_k m_k Φ_kᵀΦ_k + Ψ_kᵀ J_k Ψ_k`` (k × k)."""
        return (np.einsum("j,jai,jaq->iq", self.masses, self.phi, self.phi)
                + np.einsum("jai,jab,jbq->iq", self.psi, self.inertias, self.psi))

    def outboard(self) -> NDArray:
        """(n_elem, N) 0/1 matrix: node ``j`` lies beyond element ``e`` (``j ≥`` outer node)."""
        j = np.arange(self.n_nodes)
        return (j[None, :] >= self.element_nodes[:, 1:2]).astype(float)

    def axial_forces(self, acceleration: ArrayLike, tip_force: float = 0.0) -> NDArray:
        """Axial force of each element from the inertial load of the nodes beyond it.

        ``N_e = −Σ_{j beyond e} m_j · a_j,x + F_tip`` (tension positive), the force the element
        transmits towards node 0 so that the outboard nodes follow the acceleration field.
        For a body frame moving with ``R̈`` (world), rotation ``A``, angular velocity ``ω`` and
        acceleration ``ω̇`` (body axes), the field is
        ``a_j = Aᵀ(R̈ − g) + ω̇ × s_j + ω × (ω × s_j)`` (elastic terms neglected); spin ``Ω`` about z
        gives the centrifugal tension ``N_e = Σ_{j beyond} m_j Ω² x_j``.

        Args:
            acceleration: (3,) uniform or (N, 3) per node, ``a_j`` in body axes [m/s²].
            tip_force: external axial force at the last node [N], tension positive.
        """
        a = np.asarray(acceleration, dtype=float)
        if a.shape == (3,):
            a = np.broadcast_to(a, (self.n_nodes, 3))
        if a.shape != (self.n_nodes, 3) or not np.all(np.isfinite(a)):
            raise ValueError(
                f"acceleration must be finite with shape (3,) or ({self.n_nodes}, 3), "
                f"got shape {np.shape(acceleration)}")
        tip_force = _finite_scalar("tip_force", tip_force)
        return -self.outboard() @ (self.masses * a[:, 0]) + tip_force

    def geometric_stiffness_for_axial_force(self, axial_forces: ArrayLike) -> NDArray:
        """Modal geometric stiffness ``K_g = Σ_e N_e · geometric_stiffness[e]`` (k × k).

        Args:
            axial_forces: (n_elem,) axial force of each element [N], tension positive.
        """
        N = _element_vector("axial_forces", axial_forces, self.n_elements)
        return np.einsum("e,eij->ij", N, self.geometric_stiffness)

    def stiffening_tensors(self) -> tuple[NDArray, NDArray, NDArray]:
        """Tensors of the inertial geometric stiffening, linear in the frame's motion.

        Returns ``(K_a, K_alpha, K_omega)`` of shapes (3, k, k), (3, k, k), (3, 3, k, k) with
        ``K_g = Σ_i a0_i K_a[i] + Σ_i ω̇_i K_alpha[i] + Σ_ij ω_i ω_j K_omega[i, j]`` for
        ``a0 = Aᵀ(R̈ − g)``, ``ω̇`` and ``ω`` in body axes: the axial force
        ``N_e = −Σ_{j beyond} m_j e_xᵀ(a0 + ω̇ × s_j + ω × (ω × s_j))`` split into its parts,
        ``e_xᵀ(ω̇ × s) = ω̇_y s_z − ω̇_z s_y`` and
        ``e_xᵀ(ω × (ω × s)) = ω_x (ω·s) − |ω|² s_x``.
        """
        B = self.outboard() * self.masses[None, :]  # (n_elem, N): m_j for j beyond e
        s = self.positions
        Ge = self.geometric_stiffness
        n_a = np.zeros((3, self.n_elements))
        n_a[0] = -B.sum(axis=1)
        n_alpha = np.zeros((3, self.n_elements))
        n_alpha[1] = -B @ s[:, 2]
        n_alpha[2] = B @ s[:, 1]
        n_omega = np.zeros((3, 3, self.n_elements))
        for i in range(3):
            for j in range(3):
                c = (s[:, j] if i == 0 else 0.0) - (s[:, 0] if i == j else 0.0)
                c = np.broadcast_to(c, (self.n_nodes,))
                n_omega[i, j] = -B @ c
        n_omega = 0.5 * (n_omega + n_omega.transpose(1, 0, 2))
        return (np.einsum("ie,epq->ipq", n_a, Ge), np.einsum("ie,epq->ipq", n_alpha, Ge),
                np.einsum("ije,epq->ijpq", n_omega, Ge))


def modal_reduction(fe: BeamFE, modes: int | Sequence[str] | Mapping[str, int] = 6,
                    mass: str = "lumped") -> ModalBeam:
    """Reduce a beam model to ``k`` mass-normalized modes: ``K v = ω² M v``.

    The generalized eigenproblem on the free DOFs is solved with :func:`scipy.linalg.eigh`;
    eigenvectors are ``M``-normalized (``vᵀMv = 1``). When ``K`` and ``M`` do not couple the
    families of :data:`MODE_FAMILIES` (a straight beam on principal axes, point inertias
    diagonal) each family is solved on its own, so that every mode lies in one family even when
    frequencies coincide (bending in y and z of a round tube). Otherwise the whole problem is
    solved, each mode is named after the family holding most of its kinetic energy
    ``v_gᵀ M_gg v_g``, and equal frequencies are separated by rotating within their eigenspace.
    Names are ``<family><n>``, ``n`` counting by ascending frequency within the family; equal
    frequencies are ordered axial, bend_y, bend_z, torsion. Signs: the family's leading
    displacement (rotation for torsion) at the tip is positive. With ``boundary="free-free"``
    the six rigid-body modes are dropped.

    Args:
        fe: the assembled model (:func:`beam_fe`).
        modes: the number ``k`` of lowest elastic modes to keep; or a list of mode names
            (``["bend_y1", "bend_z1", "torsion1"]``, kept in that order); or a mapping
            {family: count} (the lowest ``count`` modes of each family, by frequency).
        mass: ``"lumped"`` (default) or ``"consistent"``.
    """
    if not isinstance(fe, BeamFE):
        raise TypeError(f"fe must be a BeamFE (from beam_fe), got {type(fe).__name__}")
    if not isinstance(mass, str) or mass not in MASS_MODELS:
        raise ValueError(f"mass must be one of {list(MASS_MODELS)}, got {mass!r}")
    free = fe.free_dofs
    M_full = fe.M_lumped if mass == "lumped" else fe.M_consistent
    Kf = fe.K[np.ix_(free, free)]
    Mf = M_full[np.ix_(free, free)]
    diag = np.diag(Mf)
    if np.any(diag <= 0.0):
        bad = free[np.argmax(diag <= 0.0)]
        raise ValueError(
            f"the {mass} mass matrix has no inertia at node {bad // 6}, DOF {bad % 6} "
            "(rhoJ, rhoA and the point inertias must give every free DOF a positive mass)")
    n_elastic = free.size - _N_RIGID[fe.boundary]
    wanted = _requested_counts(modes, n_elastic)

    family_of = _FAMILY_OF_DOF[free % 6]
    cross = family_of[:, None] != family_of[None, :]
    coupled = bool(np.any(Kf[cross] != 0.0) or np.any(Mf[cross] != 0.0))
    n_dof = fe.K.shape[0]
    if not coupled:
        # Gershgorin-type bound on λ_max (exact bound for the diagonal lumped mass): the scale
        # of the eigen-solver's absolute round-off, used to recognise equal frequencies.
        scaled = np.abs(Kf) / np.sqrt(np.outer(diag, diag))
        lam_bound = float(scaled.sum(axis=1).max())
        lams, vecs, fams = [], [], []
        for g, family in enumerate(MODE_FAMILIES):
            loc = np.flatnonzero(family_of == g)
            n_rig = _RIGID_PER_FAMILY[fe.boundary][family]
            count = min(wanted[family], loc.size - n_rig)
            if count <= 0:
                continue
            lam, V = _eigh_lowest(Kf[np.ix_(loc, loc)], Mf[np.ix_(loc, loc)], n_rig + count)
            Vg = np.zeros((n_dof, count))
            Vg[free[loc]] = V[:, n_rig:]
            lams.append(lam[n_rig:])
            vecs.append(Vg)
            fams.extend([g] * count)
        lam = np.concatenate(lams)
        fam = np.array(fams)
        order = _order_with_ties(lam, fam, atol=1e2 * np.finfo(float).eps * lam_bound)
        lam, fam = lam[order], fam[order]
        Vfull = np.concatenate(vecs, axis=1)[:, order]
    else:
        lam, V = _eigh_lowest(Kf, Mf, free.size)
        n_rigid = _N_RIGID[fe.boundary]
        atol = 1e3 * np.finfo(float).eps * np.abs(lam).max()
        lam, V = lam[n_rigid:], V[:, n_rigid:]
        Vfull = np.zeros((n_dof, V.shape[1]))
        Vfull[free] = V
        Vfull = _align_degenerate(lam, Vfull, M_full, atol=atol)
        fam = _dominant_family(Vfull, M_full)
    names, Vfull = _name_and_sign(Vfull, fam)
    keep = _select(modes, names)

    Vk = Vfull[:, keep]
    Kk = Vk.T @ fe.K @ Vk
    omega2 = np.clip(np.diag(Kk).copy(), 0.0, None)
    N = fe.n_nodes
    shapes = Vk.reshape(N, 6, len(keep))
    Ge = np.empty((fe.n_elements, len(keep), len(keep)))
    for e in range(fe.n_elements):
        Ve = Vk[fe.element_dofs(e)]
        Ge[e] = Ve.T @ fe.KG_elements[e] @ Ve
    positions = np.zeros((N, 3))
    positions[:, 0] = fe.x
    return ModalBeam(positions=positions, masses=fe.node_masses.copy(),
                     inertias=fe.node_inertias.copy(), phi=shapes[:, :3, :].copy(),
                     psi=shapes[:, 3:, :].copy(), stiffness=np.diag(omega2),
                     frequencies=np.sqrt(omega2), mode_names=[names[i] for i in keep],
                     geometric_stiffness=Ge, element_nodes=fe.element_nodes.copy(),
                     mass_model=mass, boundary=fe.boundary)


def _eigh_lowest(K: NDArray, M: NDArray, n: int) -> tuple[NDArray, NDArray]:
    """The ``n`` lowest eigenpairs of ``K v = λ M v``, ``vᵀMv = 1`` (scipy.linalg.eigh).

    A diagonal ``M`` (the lumped mass of one family) is scaled out, ``S = M^-½ K M^-½``, and
    the standard problem solved for the requested pairs only; otherwise all pairs of the
    generalized problem are computed (divide and conquer) and the lowest kept.
    """
    d = np.diag(M)
    if np.count_nonzero(M - np.diag(d)) == 0:
        s = 1.0 / np.sqrt(d)
        lam, V = scipy.linalg.eigh(s[:, None] * K * s[None, :], subset_by_index=[0, n - 1],
                                   driver="evr")
        return lam, s[:, None] * V
    lam, V = scipy.linalg.eigh(K, M, driver="gvd")
    return lam[:n], V[:, :n]


def _order_with_ties(lam: NDArray, fam: NDArray, atol: float, rtol: float = 1e-9) -> NDArray:
    """Indices sorting by ``lam``; values equal within ``atol + rtol·|λ|`` sort by family."""
    order = list(np.argsort(lam, kind="stable"))
    out: list[int] = []
    start = 0
    while start < len(order):
        stop = start + 1
        while stop < len(order) and (lam[order[stop]] - lam[order[stop - 1]]
                                     <= atol + rtol * abs(lam[order[stop]])):
            stop += 1
        out.extend(sorted(order[start:stop], key=lambda i: (fam[i], lam[i])))
        start = stop
    return np.array(out, dtype=np.int64)


def _requested_counts(modes: object, n_elastic: int) -> dict[str, int]:
    """How many modes of each family must be computed to serve ``modes``."""
    err = f"modes must be an int, a list of names or a mapping, got {modes!r}"
    if isinstance(modes, bool):
        raise TypeError(err)
    if isinstance(modes, (int, np.integer)):
        if not 1 <= modes <= n_elastic:
            raise ValueError(f"modes must lie in 1..{n_elastic} for this model, got {modes}")
        return dict.fromkeys(MODE_FAMILIES, int(modes))
    if isinstance(modes, Mapping):
        counts = dict.fromkeys(MODE_FAMILIES, 0)
        for family, count in modes.items():
            if family not in MODE_FAMILIES:
                raise ValueError(
                    f"modes: unknown family {family!r}; valid families: {list(MODE_FAMILIES)}")
            if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 0:
                raise ValueError(f"modes[{family!r}] must be a non-negative int, got {count!r}")
            counts[family] = int(count)
        if sum(counts.values()) == 0:
            raise ValueError(f"modes selects no mode: {dict(modes)}")
        return counts
    if isinstance(modes, Sequence) and not isinstance(modes, str):
        if len(modes) == 0:
            raise ValueError("modes: the list of mode names is empty")
        counts = dict.fromkeys(MODE_FAMILIES, 0)
        for name in modes:
            family = name.rstrip("0123456789") if isinstance(name, str) else None
            index = name[len(family):] if family is not None else ""
            if family not in MODE_FAMILIES or not index.isdigit() or int(index) < 1:
                raise ValueError(
                    f"modes: unknown mode name {name!r}; names are <family><n>, n >= 1, "
                    f"families {list(MODE_FAMILIES)}")
            counts[family] = max(counts[family], int(index))
        return counts
    raise TypeError(err)


def _select(modes: object, names: list[str]) -> list[int]:
    """Column indices of the requested modes among the computed, named ones."""
    if isinstance(modes, (int, np.integer)):
        return list(range(int(modes)))
    if isinstance(modes, Mapping):
        keep = []
        for family, count in modes.items():
            found = [i for i, n in enumerate(names) if n.rstrip("0123456789") == family]
            if count > len(found):
                raise ValueError(
                    f"modes[{family!r}] = {count} exceeds the {len(found)} {family} modes "
                    "available")
            keep.extend(found[:count])
        return sorted(keep)
    keep = []
    for name in modes:
        if name not in names:
            raise ValueError(f"modes: mode {name!r} does not exist in this model; "
                             f"computed modes (lowest first): {names}")
        if names.index(name) in keep:
            raise ValueError(f"modes: mode {name!r} requested twice")
        keep.append(names.index(name))
    return keep


def beam_modes(length: float, *, EA: PropertyLike, EIy: PropertyLike, EIz: PropertyLike,
               GJ: PropertyLike, rhoA: PropertyLike, rhoJ: PropertyLike,
               modes: int | Sequence[str] | Mapping[str, int] = 6, mass: str = "lumped",
               **options: object) -> ModalBeam:
    """:func:`beam_fe` then :func:`modal_reduction`, in one call.

    ``options`` are the remaining keyword arguments of :func:`beam_fe` (``n_elements``,
    ``rhoIy``, ``rhoIz``, ``kGA_y``, ``kGA_z``, ``rotary_inertia``, ``point_masses``,
    ``point_inertias``, ``boundary``).
    """
    fe = beam_fe(length, EA=EA, EIy=EIy, EIz=EIz, GJ=GJ, rhoA=rhoA, rhoJ=rhoJ, **options)
    return modal_reduction(fe, modes=modes, mass=mass)


def _align_degenerate(lam: NDArray, V: NDArray, M: NDArray, atol: float,
                      rtol: float = 1e-9) -> NDArray:
    """Rotate each cluster of equal eigenvalues so that its vectors separate by family.

    Within a cluster (``|λ_i − λ_i+1| ≤ atol + rtol·|λ_i+1|``) any M-orthonormal rotation
    ``V Q`` is an eigenbasis; ``Q`` diagonalizes ``Σ_g w_g V_gᵀ M_gg V_g`` with distinct
    weights ``w_g``.
    """
    V = V.copy()
    weights = _FAMILY_OF_DOF[np.arange(V.shape[0]) % 6] + 1.0
    start = 0
    n = lam.size
    while start < n:
        stop = start + 1
        while stop < n and abs(lam[stop] - lam[stop - 1]) <= atol + rtol * abs(lam[stop]):
            stop += 1
        if stop - start > 1:
            Vc = V[:, start:stop]
            C = np.zeros((stop - start, stop - start))
            for w in np.unique(weights):
                idx = weights == w
                C += w * Vc[idx].T @ M[np.ix_(idx, idx)] @ Vc[idx]
            _, Q = np.linalg.eigh(0.5 * (C + C.T))
            V[:, start:stop] = Vc @ Q
        start = stop
    return V


def _dominant_family(V: NDArray, M: NDArray) -> NDArray:
    """Index of the family holding most of each mode's kinetic energy ``v_gᵀ M_gg v_g``."""
    family_of = _FAMILY_OF_DOF[np.arange(V.shape[0]) % 6]
    energy = np.empty((len(MODE_FAMILIES), V.shape[1]))
    for g in range(len(MODE_FAMILIES)):
        idx = family_of == g
        Vg = V[idx]
        energy[g] = np.einsum("ik,ij,jk->k", Vg, M[np.ix_(idx, idx)], Vg)
    return np.argmax(energy, axis=0)


def _name_and_sign(V: NDArray, families: NDArray) -> tuple[list[str], NDArray]:
    """Name each mode ``<family><n>`` and fix its sign (leading tip component positive)."""
    V = V.copy()
    family_names = list(MODE_FAMILIES)
    counts = dict.fromkeys(MODE_FAMILIES, 0)
    names = []
    for i, g in enumerate(families):
        family = family_names[int(g)]
        counts[family] += 1
        names.append(f"{family}{counts[family]}")
        lead = V[MODE_FAMILIES[family][0]::6, i]
        biggest = np.max(np.abs(lead))
        ref = lead[-1] if abs(lead[-1]) > 1e-3 * biggest else lead[np.argmax(np.abs(lead))]
        if ref < 0.0:
            V[:, i] = -V[:, i]
    return names, V


# --------------------------------------------------------------------------------------------
# Validation helpers
# --------------------------------------------------------------------------------------------
def _finite_scalar(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__} {value!r}")
    value = float(value)
    if not np.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value}")
    return value


def _positive_scalar(name: str, value: object) -> float:
    value = _finite_scalar(name, value)
    if value <= 0.0:
        raise ValueError(f"{name} must be > 0, got {value}")
    return value


def _positive_int(name: str, value: object) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an int, got {type(value).__name__} {value!r}")
    if value < 1:
        raise ValueError(f"{name} must be >= 1, got {value}")
    return int(value)


def _element_property(name: str, value: PropertyLike, xm: NDArray, minimum: str) -> NDArray:
    """Per-element values of a property given as a scalar, an array or a function of x."""
    n = xm.size
    if callable(value):
        try:
            values = np.array([float(value(float(x))) for x in xm])
        except (TypeError, ValueError) as exc:
            raise ValueError(
                f"{name}: the function of x must return a real number, failed with: {exc}"
            ) from exc
    else:
        values = np.asarray(value, dtype=float)
        if values.ndim == 0:
            values = np.full(n, float(values))
        elif values.shape != (n,):
            raise ValueError(
                f"{name} must be a scalar, a function of x or an array of {n} values "
                f"(one per element), got shape {values.shape}")
    if not np.all(np.isfinite(values)):
        raise ValueError(f"{name} must be finite, got {values}")
    if minimum == "positive" and np.any(values <= 0.0):
        e = int(np.argmax(values <= 0.0))
        raise ValueError(f"{name} must be > 0, got {values[e]} in element {e}")
    if minimum == "non-negative" and np.any(values < 0.0):
        e = int(np.argmax(values < 0.0))
        raise ValueError(f"{name} must be >= 0, got {values[e]} in element {e}")
    return values


def _element_vector(name: str, value: ArrayLike, n: int) -> NDArray:
    values = np.asarray(value, dtype=float)
    if values.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},) (one per element), got {values.shape}")
    if not np.all(np.isfinite(values)):
        raise ValueError(f"{name} must be finite")
    return values


def _node_index(name: str, node: object, n_nodes: int) -> int:
    if isinstance(node, bool) or not isinstance(node, (int, np.integer)):
        raise TypeError(f"{name}: node index must be an int, got {node!r}")
    if not -n_nodes <= node < n_nodes:
        raise ValueError(f"{name}: node index must lie in -{n_nodes}..{n_nodes - 1}, got {node}")
    return int(node) % n_nodes


def _point_masses(point_masses: Mapping[int, float] | None, n_nodes: int) -> NDArray:
    out = np.zeros(n_nodes)
    if point_masses is None:
        return out
    if not isinstance(point_masses, Mapping):
        raise TypeError(
            f"point_masses must be a mapping {{node: mass}}, got {type(point_masses).__name__}")
    for node, m in point_masses.items():
        j = _node_index("point_masses", node, n_nodes)
        m = _finite_scalar(f"point_masses[{node}]", m)
        if m < 0.0:
            raise ValueError(f"point_masses[{node}] must be >= 0 kg, got {m}")
        out[j] += m
    return out


def _point_inertias(point_inertias: Mapping[int, ArrayLike] | None, n_nodes: int) -> NDArray:
    out = np.zeros((n_nodes, 3, 3))
    if point_inertias is None:
        return out
    if not isinstance(point_inertias, Mapping):
        raise TypeError("point_inertias must be a mapping {node: (3,) or (3, 3)}, got "
                        f"{type(point_inertias).__name__}")
    for node, value in point_inertias.items():
        j = _node_index("point_inertias", node, n_nodes)
        J = np.asarray(value, dtype=float)
        if J.shape == (3,):
            J = np.diag(J)
        if J.shape != (3, 3) or not np.all(np.isfinite(J)):
            raise ValueError(
                f"point_inertias[{node}] must be a finite (3,) diagonal or (3, 3) matrix, "
                f"got shape {J.shape}")
        if not np.allclose(J, J.T, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(J).max())):
            raise ValueError(f"point_inertias[{node}] must be symmetric, got {J.tolist()}")
        if np.linalg.eigvalsh(J).min() < -1e-12 * max(1.0, np.abs(J).max()):
            raise ValueError(
                f"point_inertias[{node}] must be positive semi-definite, got {J.tolist()}")
        out[j] += J
    return out
