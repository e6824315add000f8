"""Modal flexible bodies: inertia invariants, numba body-term kernels, geometric stiffening.

A flexible body is described by lumped nodes: node ``k`` is a point mass
``m_k`` with rotary inertia ``J_k`` (body axes) at the undeformed position ``s_k``; its elastic
displacement is ``Φ_k·η`` and its small elastic rotation ``Ψ_k·η`` for the modal coordinates
``η`` (size ``ne``). With the body velocity ``w = [Ṙ (world); ω (body axes); η̇]`` and the node
kinematics

- ``u_k = s_k + Φ_k·η``, ``ṙ_k = L_k·w``, ``L_k = [I, −A·ũ_k, A·Φ_k]``,
- ``L̇_k·w = A·(ω × (ω × u_k) + 2·ω × (Φ_k·η̇))``, ``ω_k = G_k·w = ω + Ψ_k·η̇``, ``G_k = [0, I, Ψ_k]``,

the body's equations are ``M_b(η)·ẇ + h_b(w, η) = f_b`` with

- ``M_b = Σ_k m_k·L_kᵀ·L_k + G_kᵀ·J_k·G_k``,
- ``h_b = Σ_k m_k·L_kᵀ·(L̇_k·w) + [0; Σ_k ω × (J_k·ω_k); 0]`` (rotary term in the rotation rows
  only: the Boltzmann–Hamel form that conserves angular momentum),
- ``f_b = Σ_k L_kᵀ·F_k + G_kᵀ·T_k + [0; 0; −K_e·η − D_e·η̇ − K_g·η]``, gravity ``F_k = m_k·g``.

Every sum is a polynomial of degree ≤ 2 in ``η`` and linear in ``η̇`` whose coefficients are
sums over the nodes — the inertia shape integrals of the floating frame of reference formulation
(Shabana, *Dynamics of Multibody Systems*, ch. 5; the SID data of SIMPACK and welib's YAMS).
They are computed once by :func:`flexible_body`; the kernels then cost ``O(ne²)`` per call,
independent of the number of nodes.

Geometric stiffening and accelerations
--------------------------------------
``K_g = Σ_i a0_i Ka[i] + Σ_i ω̇_i Kalpha[i] + Σ_ij ω_i ω_j Komega[i, j]`` with ``a0 = Aᵀ(R̈ − g)``
depends on the frame's accelerations, which in an engine are ``[R̈; ω̇] = J_b·q̈ + γ_b``.
Recommended engine choice: evaluate ``K_g`` with the part that is known before the solve exactly —
gravity ``−Aᵀg``, the centrifugal ``ω ωᵀ`` part, and the velocity-product accelerations ``γ_b`` (a
hub offset's centripetal ``R̈``) — and the part proportional to ``q̈`` explicitly, from the
previous accepted step's ``q̈`` (or neglect it). Only the axial component ``a0_x`` enters (``Ka[1]
= Ka[2] = 0``), and for a straight beam along body ``x`` with ``s_y = s_z = 0`` the ``ω̇`` tensors
vanish identically; for a radial blade on a spinning hub ``a0_x`` is the root's centripetal
acceleration (in ``γ_b``) and gravity. So the rotating-beam benchmarks (spin-up included) do not
feel the lag. Where the acceleration part must be exact, :func:`stiffening_coupling` gives ``C_g``
(ne × 6) with ``K_g(Aᵀ(R̈ − g), ω̇, ω)·η = K_g(−Aᵀg, 0, ω)·η + C_g·[R̈; ω̇]``; adding ``C_g·J_b``
to the modal rows of the mass matrix makes it exact (and non-symmetric: solve by LU, not Cholesky).
The tensors hold for a beam clamped at node 0 (the axial force at a section is carried towards node
0); with ``stiffening=False`` they are zero and the same kernels give ``K_g = 0``.

Modules
-------
The pieces live in :mod:`mbs.flex.body` (:class:`FlexibleBodyData`, :func:`flexible_body`,
:func:`flexible_body_from_beam`), :mod:`mbs.flex.invariants` (inertia shape integrals,
stiffening tensors), :mod:`mbs.flex.kernels` (closed forms, packed layout, numba kernels) and
:mod:`mbs.flex.reference` (``reference_*``: the brute-force lumped-node sums written literally
in numpy, the test oracle); this module re-exports their public names.
"""

from __future__ import annotations

from .body import FlexibleBodyData, NodePoint, flexible_body, flexible_body_from_beam
from .invariants import beam_stiffening_tensors, segment_geometric_stiffness
from .kernels import (
    INVARIANT_FIELDS,
    WORK_SIZE,
    Invariants,
    add_applied_forces,
    add_elastic_force,
    add_gravity_force,
    add_modal_mass,
    add_node_force,
    add_stiffening_force,
    flexible_body_terms,
    flexible_mass_matrix,
    flexible_quadratic_velocity,
    invariant_layout,
    node_point,
    stiffening_coupling,
    stiffening_matrix,
    unpack_invariants,
)
from .reference import (
    reference_gravity_force,
    reference_mass_matrix,
    reference_node_jacobians,
    reference_quadratic_velocity,
    reference_stiffening_matrix,
)

__all__ = [
    "INVARIANT_FIELDS",
    "WORK_SIZE",
    "FlexibleBodyData",
    "Invariants",
    "NodePoint",
    "add_applied_forces",
    "add_elastic_force",
    "add_gravity_force",
    "add_modal_mass",
    "add_node_force",
    "add_stiffening_force",
    "beam_stiffening_tensors",
    "flexible_body",
    "flexible_body_from_beam",
    "flexible_body_terms",
    "flexible_mass_matrix",
    "flexible_quadratic_velocity",
    "invariant_layout",
    "node_point",
    "reference_gravity_force",
    "reference_mass_matrix",
    "reference_node_jacobians",
    "reference_quadratic_velocity",
    "reference_stiffening_matrix",
    "segment_geometric_stiffness",
    "stiffening_coupling",
    "stiffening_matrix",
    "unpack_invariants",
]
