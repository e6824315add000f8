"""Modal reduction of a beam model to a lumped-node flexible body (:class:`ModalBeam`).

:func:`modal_reduction` solves ``K v = ω² M v`` on the free DOFs of a
:class:`~mbs.flex.beam.BeamFE`, family by family when the families do not couple, names the
modes ``<family><n>`` and keeps the requested ones; :meth:`ModalBeam.stiffening_tensors`
gives the inertial geometric stiffening (:mod:`mbs.fem`, last paragraph).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from ..base.checks import positive_int
from .beam import MODE_FAMILIES, BeamFE, beam_fe
from .inputs import PropertyLike, _element_vector, _finite_scalar

__all__ = ["MASS_MODELS", "ModalBeam", "beam_modes", "modal_reduction"]

#: Mass models for the eigenproblem.
MASS_MODELS = ("lumped", "consistent")

_RIGID_PER_FAMILY = {
    "clamped-free": {"axial": 0, "bend_y": 0, "bend_z": 0, "torsion": 0},
    "free-free": {"axial": 1, "bend_y": 2, "bend_z": 2, "torsion": 1},
    "pinned-pinned": {"axial": 0, "bend_y": 0, "bend_z": 0, "torsion": 0},
}
_N_RIGID = {bc: sum(counts.values()) for bc, counts in _RIGID_PER_FAMILY.items()}
# Family index (in MODE_FAMILIES order) of each of the six node DOFs.
_FAMILY_OF_DOF = np.array([0, 1, 2, 3, 2, 1])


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

    def load_stiffening(self) -> NDArray:
        """Geometric stiffness per unit axial load at each node, (N, k, k).

        A force ``F`` along body ``x`` applied at node ``j`` (tension positive: pulling away
        from node 0) is carried by every element between node 0 and node ``j``, so
        ``K_g = F·G_j`` with ``G_j = Σ_{e: j beyond e} geometric_stiffness[e]``; node 0 carries
        nothing (``G_0 = 0``). The engine scales ``G_j`` by the loads of the bodies attached
        at node ``j`` (docs/formulation.md, "Geometric stiffening from carried loads").
        """
        return np.einsum("ej,epq->jpq", self.outboard(), self.geometric_stiffness)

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
            counts[family] = positive_int(count, f"modes[{family!r}]", minimum=0,
                                          error=ValueError)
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

