"""Inertia shape integrals and geometric-stiffening tensors of a lumped-node flexible body.

The integrals are the coefficients of the body's equations (closed forms and packed layout in
:mod:`mbs.flex.kernels`); the stiffening tensors those of a beam along body ``x`` clamped at
node 0 (:mod:`mbs.flex.flexible`, "Geometric stiffening").
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..base.errors import ModelError

__all__ = ["beam_stiffening_tensors", "compute_invariants", "lumped_mass_properties",
           "node_load_stiffening", "segment_geometric_stiffness", "stiffening_weights"]


def _skew_stack(v: NDArray) -> NDArray:
    """(N, 3, 3) skew matrices of the rows of ``v`` (N, 3)."""
    s = np.zeros((v.shape[0], 3, 3))
    s[:, 0, 1], s[:, 0, 2] = -v[:, 2], v[:, 1]
    s[:, 1, 0], s[:, 1, 2] = v[:, 2], -v[:, 0]
    s[:, 2, 0], s[:, 2, 1] = -v[:, 1], v[:, 0]
    return s


_EPS = np.zeros((3, 3, 3))
_EPS[0, 1, 2] = _EPS[1, 2, 0] = _EPS[2, 0, 1] = 1.0
_EPS[0, 2, 1] = _EPS[2, 1, 0] = _EPS[1, 0, 2] = -1.0


def _antisymmetric(X: NDArray) -> NDArray:
    """``X`` (3, ne, ne) made exactly antisymmetric in its last two axes (round-off only)."""
    return 0.5 * (X - X.transpose(0, 2, 1))


#: The index pairs (a, b) of the six rows of ``P2s``, in storage order (mbs.flex.kernels).
SYMMETRIC_PAIRS = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))


def _symmetric_pairs(P2: NDArray) -> NDArray:
    """``P2s`` (6, ne, ne): ``½(P2[a, b] + P2[b, a])`` for the pairs :data:`SYMMETRIC_PAIRS`
    of ``P2`` (3, 3, ne, ne), made exactly symmetric in ``i, j`` (which it is in exact
    arithmetic)."""
    half = np.array([0.5 * (P2[a, b] + P2[b, a]) for a, b in SYMMETRIC_PAIRS])
    return 0.5 * (half + half.transpose(0, 2, 1))


def compute_invariants(masses: NDArray, positions: NDArray, inertias: NDArray, phi: NDArray,
                        psi: NDArray) -> dict[str, NDArray]:
    """The inertia shape integrals (:mod:`mbs.flex.kernels`), vectorized over the nodes."""
    m, s = masses, positions
    Me = (np.einsum("k,kai,kaj->ij", m, phi, phi)
          + np.einsum("kai,kab,kbj->ij", psi, inertias, psi))
    return {
        "mass": np.array([m.sum()]),
        "c0": m @ s,
        "C1": np.einsum("k,kai->ai", m, phi),
        "Ct": np.einsum("k,kab,kbj->aj", m, _skew_stack(s), phi),
        "X": _antisymmetric(np.einsum("k,abc,kbi,kcj->aij", m, _EPS, phi, phi)),
        "P0": np.einsum("k,ka,kb->ab", m, s, s),
        "P1": np.einsum("k,ka,kbi->iab", m, s, phi),
        "P2s": _symmetric_pairs(np.einsum("k,kai,kbj->abij", m, phi, phi)),
        "Jr": inertias.sum(axis=0),
        "JPsi": np.einsum("kab,kbj->aj", inertias, psi),
        "Me": 0.5 * (Me + Me.T),
    }


def segment_geometric_stiffness(positions: ArrayLike, phi: ArrayLike) -> NDArray:
    """Geometric stiffness per unit tension of the segments between consecutive nodes.

    For segment ``e`` from node ``e`` to ``e+1`` of a beam along body ``x``, with the transverse
    slopes ``Φ'_e = (Φ_{e+1} − Φ_e)_{y,z} / Δx``: ``G_e = Φ'_eᵀ·Φ'_e·Δx`` (ne × ne), so that
    ``K_g = Σ_e N_e·G_e`` is the slope formula of :mod:`mbs.flex.flexible`. Returns (N−1, ne, ne).
    """
    s = np.asarray(positions, dtype=float)
    f = np.asarray(phi, dtype=float)
    dx = np.diff(s[:, 0])
    slope = np.diff(f[:, 1:3, :], axis=0) / dx[:, None, None]  # (N−1, 2, ne)
    return np.einsum("eci,ecj,e->eij", slope, slope, dx)


def lumped_mass_properties(masses: ArrayLike, positions: ArrayLike, inertias: ArrayLike
                           ) -> tuple[float, NDArray, NDArray]:
    """Mass [kg], mass centre [m] and inertia about the mass centre [kg·m²] of lumped nodes
    (masses (N,), positions (N, 3), rotary inertias (N, 3, 3) about the nodes; one frame)."""
    mk = np.asarray(masses, dtype=float)
    s = np.asarray(positions, dtype=float)
    m = float(mk.sum())
    c = mk @ s / m
    d = s - c
    J = np.asarray(inertias, dtype=float).sum(axis=0) + np.einsum(
        "k,kab->ab", mk,
        np.einsum("ki,ki->k", d, d)[:, None, None] * np.eye(3) - np.einsum("ka,kb->kab", d, d))
    return m, c, J


def node_load_stiffening(segment_stiffness: ArrayLike) -> NDArray:
    """Geometric stiffness per unit axial load at each node of a beam clamped at node 0.

    A force along body ``x`` at node ``j`` (tension positive) is carried by the segments
    ``0 … j−1`` between node 0 and node ``j``: ``G_j = Σ_{e<j} G_e`` for the segment matrices
    ``G_e`` (N−1, ne, ne) of :func:`segment_geometric_stiffness`; ``G_0 = 0``. Returns
    (N, ne, ne).
    """
    Ge = np.asarray(segment_stiffness, dtype=float)
    out = np.zeros((Ge.shape[0] + 1,) + Ge.shape[1:])
    out[1:] = np.cumsum(Ge, axis=0)
    return out


def beam_stiffening_tensors(name: str, positions: ArrayLike, masses: ArrayLike,
                            phi: ArrayLike, segment_stiffness: ArrayLike | None = None
                            ) -> tuple[NDArray, NDArray, NDArray]:
    """Stiffening tensors ``(Ka, Kalpha, Komega)`` of a beam along body ``x`` clamped at node 0.

    The axial force of segment ``e`` (nodes ``e``, ``e+1``) carries the inertial load of the
    nodes beyond it, ``N_e = −Σ_{j>e} m_j e_xᵀ(a0 + ω̇ × s_j + ω × (ω × s_j))``
    (:mod:`mbs.flex.flexible`),
    split into its parts: ``e_xᵀ(ω̇ × s) = ω̇_y s_z − ω̇_z s_y`` and
    ``e_xᵀ(ω × (ω × s)) = ω_x (ω·s) − |ω|² s_x``; then ``K_g = Σ_e N_e G_e`` with ``G_e`` from
    :func:`segment_geometric_stiffness` unless given as ``segment_stiffness`` (N−1, ne, ne).
    Shapes: (3, ne, ne), (3, ne, ne), (3, 3, ne, ne).

    Raises:
        ModelError: the node stations ``x`` are not strictly increasing from node 0.
    """
    s = np.asarray(positions, dtype=float)
    m = np.asarray(masses, dtype=float)
    x = s[:, 0]
    if s.shape[0] < 2 or np.any(np.diff(x) <= 0.0):
        raise ModelError(
            f"flexible body '{name}': geometric stiffening from the nodes needs a beam along "
            f"body x with node 0 at the root and strictly increasing x, got x = {x.tolist()}; "
            "give stiffening_tensors or set stiffening=False")
    Ge = (segment_geometric_stiffness(s, phi) if segment_stiffness is None
          else np.asarray(segment_stiffness, dtype=float))
    # Σ_{j>e} of node quantities: reversed cumulative sums, shifted by one node.
    def beyond(values: NDArray) -> NDArray:
        return np.cumsum(values[::-1])[::-1][1:]

    n_a = np.zeros((3, x.size - 1))
    n_a[0] = -beyond(m)
    n_alpha = np.zeros((3, x.size - 1))
    n_alpha[1] = -beyond(m * s[:, 2])
    n_alpha[2] = beyond(m * s[:, 1])
    n_omega = np.zeros((3, 3, x.size - 1))
    for i in range(3):
        for j in range(3):
            c = (s[:, j] if i == 0 else 0.0) - (s[:, 0] if i == j else 0.0)
            n_omega[i, j] = -beyond(m * c)
    n_omega = 0.5 * (n_omega + n_omega.transpose(1, 0, 2))
    return (np.einsum("ie,epq->ipq", n_a, Ge), np.einsum("ie,epq->ipq", n_alpha, Ge),
            np.einsum("ije,epq->ijpq", n_omega, Ge))



def stiffening_weights(Ka: NDArray, Kalpha: NDArray, Komega: NDArray) -> NDArray:
    """Weights ``Kw`` (15,) of the stiffening tensors in the sum of the force kernel.

    The tensors ``K_t`` are taken in storage order, ``Ka[0..2]``, ``Kalpha[0..2]``,
    ``Komega[i, j]`` at ``t = 6 + 3i + j``, and the kernel forms
    ``K_g·η = Σ_t Kw[t]·c_t·(K_t·η)`` with ``c_t`` = ``a0_i``, ``ω̇_i``, ``ω_i ω_j``
    (:func:`mbs.flex.kernels.add_stiffening_force`). ``Kw[t]`` is 0 for an identically zero
    tensor; for ``i < j`` with ``Komega[i, j]`` equal to ``Komega[j, i]`` (bit for bit) the
    pair's weights are 2 and 0, since ``ω_i ω_j = ω_j ω_i``; every other weight is 1. The sum is
    then that of all 15 tensors, and a beam along body ``x`` with ``s_y = s_z = 0`` costs three
    tensor–vector products (``Ka[0]``, ``Komega[1, 1]``, ``Komega[2, 2]``) instead of 15.
    """
    tensors = [Ka[i] for i in range(3)] + [Kalpha[i] for i in range(3)]
    tensors += [Komega[i, j] for i in range(3) for j in range(3)]
    w = np.array([1.0 if np.any(t) else 0.0 for t in tensors])
    for i in range(3):
        for j in range(i + 1, 3):
            a, b = 6 + 3 * i + j, 6 + 3 * j + i
            if w[a] and np.array_equal(Komega[i, j], Komega[j, i]):
                w[a], w[b] = 2.0, 0.0
    return w
