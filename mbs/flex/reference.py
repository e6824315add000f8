"""Brute-force lumped-node reference of a flexible body's terms: the test oracle.

The sums of :mod:`mbs.flex.flexible` written literally in numpy, node by node (slow on purpose), to
check the closed forms of :mod:`mbs.flex.kernels`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .body import FlexibleBodyData

__all__ = [
    "reference_gravity_force",
    "reference_mass_matrix",
    "reference_node_jacobians",
    "reference_quadratic_velocity",
    "reference_stiffening_matrix",
]


def _skew(v: NDArray) -> NDArray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def reference_node_jacobians(positions: NDArray, phi: NDArray, psi: NDArray, A: NDArray,
                             eta: NDArray) -> tuple[list[NDArray], list[NDArray]]:
    """Per node ``L_k = [I, −A ũ_k, A Φ_k]`` and ``G_k = [0, I, Ψ_k]`` (lists of 3 × (6+ne))."""
    Ls, Gs = [], []
    for k in range(positions.shape[0]):
        u = positions[k] + phi[k] @ eta
        Ls.append(np.hstack([np.eye(3), -A @ _skew(u), A @ phi[k]]))
        Gs.append(np.hstack([np.zeros((3, 3)), np.eye(3), psi[k]]))
    return Ls, Gs


def reference_mass_matrix(body: FlexibleBodyData, A: NDArray, eta: NDArray) -> NDArray:
    """``M_b = Σ_k m_k L_kᵀ L_k + G_kᵀ J_k G_k``, node by node."""
    Ls, Gs = reference_node_jacobians(body.positions, body.phi, body.psi, A, eta)
    M = np.zeros((6 + body.n_modes, 6 + body.n_modes))
    for k in range(body.n_nodes):
        M += body.masses[k] * Ls[k].T @ Ls[k] + Gs[k].T @ body.inertias[k] @ Gs[k]
    return M


def reference_quadratic_velocity(body: FlexibleBodyData, A: NDArray, omega: NDArray,
                                 eta: NDArray, etad: NDArray) -> NDArray:
    """``h_b = Σ_k m_k L_kᵀ (L̇_k w) + [0; Σ_k ω × (J_k ω_k); 0]``, node by node."""
    Ls, _ = reference_node_jacobians(body.positions, body.phi, body.psi, A, eta)
    h = np.zeros(6 + body.n_modes)
    for k in range(body.n_nodes):
        u = body.positions[k] + body.phi[k] @ eta
        Ldw = A @ (np.cross(omega, np.cross(omega, u)) + 2.0 * np.cross(omega, body.phi[k] @ etad))
        h += body.masses[k] * Ls[k].T @ Ldw
        omega_k = omega + body.psi[k] @ etad
        h[3:6] += np.cross(omega, body.inertias[k] @ omega_k)
    return h


def reference_gravity_force(body: FlexibleBodyData, A: NDArray, eta: NDArray,
                            g: NDArray) -> NDArray:
    """``Σ_k L_kᵀ m_k g``, node by node."""
    Ls, _ = reference_node_jacobians(body.positions, body.phi, body.psi, A, eta)
    return sum(Ls[k].T @ (body.masses[k] * g) for k in range(body.n_nodes))


def reference_stiffening_matrix(positions: NDArray, masses: NDArray, element_outer: NDArray,
                                element_stiffness: NDArray, a0: NDArray, alpha: NDArray,
                                omega: NDArray) -> NDArray:
    """``K_g = Σ_e N_e G_e`` with ``N_e = −Σ_{j ≥ outer node of e} m_j e_xᵀ a_j`` and
    ``a_j = a0 + ω̇ × s_j + ω × (ω × s_j)``, computed node by node (:mod:`mbs.flex.flexible`).

    Args:
        element_outer: (n_elem,) outer node of each element (nodes ``j ≥`` it lie beyond).
        element_stiffness: (n_elem, ne, ne) geometric stiffness per unit tension ``G_e``.
    """
    Kg = np.zeros(element_stiffness.shape[1:])
    for e in range(element_stiffness.shape[0]):
        N = 0.0
        for j in range(positions.shape[0]):
            if j >= element_outer[e]:
                s = positions[j]
                a = a0 + np.cross(alpha, s) + np.cross(omega, np.cross(omega, s))
                N -= masses[j] * a[0]
        Kg += N * element_stiffness[e]
    return Kg
