"""The row layout of the workspace's scratch arrays, one meaning per row.

The kernels keep their intermediate vectors in small preallocated arrays of the
:class:`~mbs.core.compiled.Workspace` (a hot kernel never allocates, :mod:`mbs.base.jit`);
these constants name their rows, so that no row holds two different quantities.
"""

from __future__ import annotations

# ``ws.s3`` (8, 3): the vectors of one joint in :func:`~mbs.core.kernels_kinematics.kinematics`
S3_D = 0  # d: the joint's translation (marker axes) [m]
S3_D_RATE = 1  # ḋ (marker axes) [m/s]
S3_W_REL = 2  # ω_rel: the joint's angular velocity (child axes) [rad/s]
S3_RHO = 3  # ρ = u + A_pm·d: the child's origin from the parent's (parent axes) [m]
S3_W_X_RHO = 4  # ω_p × ρ (parent axes) [m/s]
S3_RHO_RATE = 5  # ρ̇ in the parent: A_pm·ḋ, or Φ_k·η̇_p on a node (parent axes) [m/s]
S3_W_MARKER = 6  # Ω_m: the marker's angular velocity (child axes) [rad/s]
S3_NODE_W = 7  # Ψ_k·η̇_p: a node marker's elastic rotation rate (parent axes) [rad/s]

# ``ws.s33`` (6, 3, 3): rotation-like matrices; 0, 1, 4 of the kinematics (0 also of the
# articulated-body kinematics, ``kernels_aba``), 2, 3, 5 of the composite inertias
# (``kernels_composite``)
S33_R = 0  # R: the joint's rotation (child → marker)
S33_P = 1  # P = A_p·A_pm (marker → world)
S33_BC = 2  # B·C: the composite inertia's coupling block times C
S33_T = 3  # T = −T_l·X + B·C: the off-diagonal block passed to the parent
S33_RM = 4  # A_pm, or exp(θ̃)·A_pm on a flexible parent's node (marker → parent)
S33_DC = 5  # D·C: the composite inertia's rotational block times C

# ``ws.f3`` (8, 3): the vectors of one spring–damper in
# :func:`~mbs.core.kernels_forces.applied_forces`
F3_R_A = 0  # r_a: point a (world) [m]
F3_V_A = 1  # ṙ_a (world) [m/s]
F3_R_B = 2  # r_b: point b (world) [m]
F3_V_B = 3  # ṙ_b (world) [m/s]
F3_DELTA = 4  # Δ = r_b − r_a (element axes) [m]
F3_DELTA_RATE = 5  # Δ̇, co-rotational in the element axes [m/s]
F3_FORCE = 6  # f = K·(Δ − Δ_0) + D·Δ̇: the force on b (element axes) [N]

# ``ws.s6`` (4, 6): the wrenches of one rigid body in :func:`~mbs.core.kernels_assembly.assemble`
S6_H = 0  # h_b: the quadratic-velocity wrench
S6_MG_H = 1  # M_b·γ_b + h_b
S6_MJ = 2  # M_b·J_b[:, i]: one column of the body's mass times its Jacobian

# ``ws.fa`` (3, 3): a flexible body's frame acceleration, for its geometric stiffening
FA_A0 = 0  # a0 = Aᵀ·(R̈ − g) (body axes) [m/s²]
FA_ALPHA = 1  # α = ω̇ (body axes) [rad/s²]
FA_LIN = 2  # R̈ − g (world) [m/s²]

# ``ws.ab_s6`` (3, 6): the spatial vectors of one body in the articulated-body passes
# (:mod:`~mbs.core.kernels_aba`, body axes)
AB_PA = 0  # pᵃ: the bias force passed to the parent
AB_AP = 1  # a' = ᵇX_p·a_p + c: the acceleration before the joint's own
AB_F = 2  # a free joint's S·τ − pᴬ, then its acceleration a
