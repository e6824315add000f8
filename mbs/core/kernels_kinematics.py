"""Numba kinematics kernel: poses, Jacobians, velocities and velocity-product accelerations.

Formulation (docs/formulation.md, "Kinematics"): body velocity
w_b = [ṙ_b (world); ω_b (body axes)] = J_b·v, ẇ_b = J_b·v̇ + γ_b, computed recursively from
the root to the leaves. A marker on a flexible parent's node moves with the node's elastic
displacement Φ_k·η_p and rotation Ψ_k·η_p. Results go into the
:class:`~mbs.core.compiled.Workspace`.
"""

from __future__ import annotations

import numpy as np

from ..base.codes import FREE, PRISMATIC, REVOLUTE
from ..base.jit import hot
from ..base.spatial import quat_rotation_into
from .kernels_scratch import (
    S3_D,
    S3_D_RATE,
    S3_NODE_W,
    S3_RHO,
    S3_RHO_RATE,
    S3_W_MARKER,
    S3_W_REL,
    S3_W_X_RHO,
    S33_P,
    S33_R,
    S33_RM,
)


@hot(inline="always")
def _node_component(m, kn, base, ne, a, q, eq):
    """Component ``a`` (parent axes) of a node's position s_k + Φ_k·η_p [m] and elastic
    rotation Ψ_k·η_p [rad], node ``kn`` of ``node_s``, shape rows from ``base``."""
    u = m.node_s[kn, a]
    t = 0.0
    for i in range(ne):
        u += m.node_phi[base + a * ne + i] * q[eq + i]
        t += m.node_psi[base + a * ne + i] * q[eq + i]
    return u, t


@hot(inline="always")
def _node_marker(m, b, p, node, q, Rm):
    """Marker on node ``node`` of flexible parent ``p``: returns the node position
    s_k + Φ_k·η_p (parent axes) [m] and writes Rm = exp(θ̃)·A_pm with θ = Ψ_k·η_p (Rodrigues;
    the elastic rotation is small)."""
    ne = m.body_ne[p]
    eq = m.body_eq[p]
    base = m.shape_ptr[p] + 3 * node * ne
    kn = m.node_ptr[p] + node
    u0, th0 = _node_component(m, kn, base, ne, 0, q, eq)
    u1, th1 = _node_component(m, kn, base, ne, 1, q, eq)
    u2, th2 = _node_component(m, kn, base, ne, 2, q, eq)
    ang = np.sqrt(th0 ** 2 + th1 ** 2 + th2 ** 2)
    Re = m.mrot[b]
    c = np.cos(ang)
    sn = np.sin(ang)
    if ang > 1e-300:
        x, y, z = th0 / ang, th1 / ang, th2 / ang
    else:
        x, y, z = 0.0, 0.0, 0.0
    t = 1.0 - c
    r00 = c + x * x * t
    r01 = x * y * t - z * sn
    r02 = x * z * t + y * sn
    r10 = y * x * t + z * sn
    r11 = c + y * y * t
    r12 = y * z * t - x * sn
    r20 = z * x * t - y * sn
    r21 = z * y * t + x * sn
    r22 = c + z * z * t
    for j in range(3):
        Rm[0, j] = r00 * Re[0, j] + r01 * Re[1, j] + r02 * Re[2, j]
        Rm[1, j] = r10 * Re[0, j] + r11 * Re[1, j] + r12 * Re[2, j]
        Rm[2, j] = r20 * Re[0, j] + r21 * Re[1, j] + r22 * Re[2, j]
    return u0, u1, u2


@hot(inline="always")
def _node_rates(m, p, node, v, s3):
    """Rows S3_RHO_RATE = Φ_k·η̇_p [m/s] and S3_NODE_W = Ψ_k·η̇_p [rad/s] (parent axes) of
    ``s3`` for node ``node`` of body ``p``."""
    ne = m.body_ne[p]
    ev = m.body_ev[p]
    base = m.shape_ptr[p] + 3 * node * ne
    for a in range(3):
        f = 0.0
        t = 0.0
        for i in range(ne):
            f += m.node_phi[base + a * ne + i] * v[ev + i]
            t += m.node_psi[base + a * ne + i] * v[ev + i]
        s3[S3_RHO_RATE, a] = f
        s3[S3_NODE_W, a] = t


@hot(inline="always")
def joint_rotation(m, b, q, R):
    """R (child → marker axes) of body b's joint at q: Rodrigues for a revolute joint, the
    quaternion of a free one, else the identity."""
    jt = m.jtype[b]
    if jt == REVOLUTE:
        ang = q[m.qadr[b]]
        c = np.cos(ang)
        s = np.sin(ang)
        t = 1.0 - c
        x, y, z = m.axis[b, 0], m.axis[b, 1], m.axis[b, 2]
        R[0, 0] = c + x * x * t
        R[0, 1] = x * y * t - z * s
        R[0, 2] = x * z * t + y * s
        R[1, 0] = y * x * t + z * s
        R[1, 1] = c + y * y * t
        R[1, 2] = y * z * t - x * s
        R[2, 0] = z * x * t - y * s
        R[2, 1] = z * y * t + x * s
        R[2, 2] = c + z * z * t
    elif jt == FREE:
        quat_rotation_into(q, m.qadr[b] + 3, R)
    else:
        for i in range(3):
            for j in range(3):
                R[i, j] = 1.0 if i == j else 0.0


@hot(inline="always")
def kinematics(m, ws, q, v):
    """Poses r_b, A_b, Jacobians J_b, velocity-product accelerations γ_b and velocities w_b.

    For a child c of parent p through a marker (offset u, rotation A_pm) and a joint with
    relative translation d (marker axes) and rotation R (docs/formulation.md, "Kinematics"):
    ρ = u + A_pm·d, r_c = r_p + A_p·ρ, A_c = A_p·A_pm·R, C = Rᵀ·A_pmᵀ,
    ṙ_c = ṙ_p − A_p·ρ̃·ω_p + A_p·A_pm·ḋ,  ω_c = C·ω_p + ω_rel,
    γ_c,lin = γ_p,lin − A_p·ρ̃·γ_p,ang + A_p·(ω_p×(ω_p×ρ) + 2·ω_p×(A_pm·ḋ)),
    γ_c,ang = C·γ_p,ang + (C·ω_p)×ω_rel.

    The world is the extra last slot of the pose arrays (index −1: identity, at rest), so a
    root body needs no branch. X and C of each body are kept (``ws.Xp``, ``ws.Cp``) for the
    composite inertias of :func:`assemble`.
    """
    s3 = ws.s3  # the joint's vectors, rows S3_* (kernels_scratch)
    R = ws.s33[S33_R]
    Rm = ws.s33[S33_RM]  # marker → parent rotation
    P = ws.s33[S33_P]  # A_p·A_pm
    Cp, Xp = ws.Cp, ws.Xp  # per body: C = Rᵀ·A_pmᵀ and X = A_p·ρ̃ (kept for the assembly)
    A = ws.A
    parent, jtype, qadr, vadr, parent_node = m.parent, m.jtype, m.qadr, m.vadr, m.parent_node
    axis, offset, mrot, sup_ptr, sup_idx = m.axis, m.offset, m.mrot, m.sup_ptr, m.sup_idx
    J, r, w, gam = ws.J, ws.r, ws.w, ws.gam
    for b in range(m.nb):
        p = parent[b]
        jt = jtype[b]
        qa = qadr[b]
        va = vadr[b]
        C = Cp[b]
        X = Xp[b]
        for k in range(3):
            s3[S3_D, k] = 0.0
            s3[S3_D_RATE, k] = 0.0
            s3[S3_W_REL, k] = 0.0
        joint_rotation(m, b, q, R)
        if jt == REVOLUTE:
            for k in range(3):
                s3[S3_W_REL, k] = axis[b, k] * v[va]
        elif jt == FREE:
            for k in range(3):
                s3[S3_D, k] = q[qa + k]
                s3[S3_D_RATE, k] = v[va + k]
                s3[S3_W_REL, k] = v[va + 3 + k]
        elif jt == PRISMATIC:
            for k in range(3):
                s3[S3_D, k] = axis[b, k] * q[qa]
                s3[S3_D_RATE, k] = axis[b, k] * v[va]
        # marker rotation Rm (marker → parent): A_pm, or on a flexible parent's node
        # exp(θ̃)·A_pm with θ = Ψ_k·η_p, the node at s_k + Φ_k·η_p (docs/formulation.md,
        # "Kinematics")
        node = parent_node[b]
        u_node = (0.0, 0.0, 0.0)  # the node's displacement from the marker offset u
        if node >= 0:
            u_node = _node_marker(m, b, p, node, q, Rm)
        else:
            for i in range(3):
                for j in range(3):
                    Rm[i, j] = mrot[b, i, j]
        # ρ = u + A_pm·d; P = A_p·A_pm; A_b = P·R; r_b = r_p + A_p·ρ; C = (A_pm·R)ᵀ
        for i in range(3):
            acc = offset[b, i] + u_node[i]
            for k in range(3):
                acc += Rm[i, k] * s3[S3_D, k]
            s3[S3_RHO, i] = acc
        for i in range(3):
            for j in range(3):
                acc = 0.0
                for k in range(3):
                    acc += A[p, i, k] * Rm[k, j]
                P[i, j] = acc
        for i in range(3):
            for j in range(3):
                acc = 0.0
                cc = 0.0
                for k in range(3):
                    acc += P[i, k] * R[k, j]
                    cc += Rm[j, k] * R[k, i]
                A[b, i, j] = acc
                C[i, j] = cc
        for i in range(3):
            r[b, i] = r[p, i] + (A[p, i, 0] * s3[S3_RHO, 0] + A[p, i, 1] * s3[S3_RHO, 1]
                                       + A[p, i, 2] * s3[S3_RHO, 2])
        r0, r1, r2 = s3[S3_RHO, 0], s3[S3_RHO, 1], s3[S3_RHO, 2]
        for i in range(3):
            X[i, 0] = A[p, i, 1] * r2 - A[p, i, 2] * r1
            X[i, 1] = A[p, i, 2] * r0 - A[p, i, 0] * r2
            X[i, 2] = A[p, i, 0] * r1 - A[p, i, 1] * r0
        # Jacobian J_b = X_bp·J_p + joint columns; only the support columns are ever
        # nonzero (the workspace starts at zero): the parent's are assigned below, the own
        # ones (the last of the support, ModelArrays) cleared for the joint's and the nodes'
        for s_ in range(sup_ptr[b + 1] - (m.own_ptr[b + 1] - m.own_ptr[b]), sup_ptr[b + 1]):
            k = sup_idx[s_]
            for row in range(6):
                J[b, row, k] = 0.0
        if p >= 0:
            for s_ in range(sup_ptr[p], sup_ptr[p + 1]):
                k = sup_idx[s_]
                j3 = J[p, 3, k]
                j4 = J[p, 4, k]
                j5 = J[p, 5, k]
                for i in range(3):
                    J[b, i, k] = J[p, i, k] - (X[i, 0] * j3 + X[i, 1] * j4 + X[i, 2] * j5)
                    J[b, 3 + i, k] = C[i, 0] * j3 + C[i, 1] * j4 + C[i, 2] * j5
        if jt == REVOLUTE:
            for i in range(3):
                J[b, 3 + i, va] = axis[b, i]
        elif jt == PRISMATIC:
            for i in range(3):
                J[b, i, va] = (P[i, 0] * axis[b, 0] + P[i, 1] * axis[b, 1]
                                  + P[i, 2] * axis[b, 2])
        elif jt == FREE:
            for i in range(3):
                for j in range(3):
                    J[b, i, va + j] = P[i, j]
                J[b, 3 + i, va + 3 + i] = 1.0
        if node >= 0:
            # the node's elastic motion: columns A_p·Φ_k and C·Ψ_k on the parent's modes
            ne = m.body_ne[p]
            ev = m.body_ev[p]
            base = m.shape_ptr[p] + 3 * node * ne
            for i in range(ne):
                f0 = m.node_phi[base + i]
                f1 = m.node_phi[base + ne + i]
                f2 = m.node_phi[base + 2 * ne + i]
                p0 = m.node_psi[base + i]
                p1 = m.node_psi[base + ne + i]
                p2 = m.node_psi[base + 2 * ne + i]
                for a in range(3):
                    J[b, a, ev + i] += A[p, a, 0] * f0 + A[p, a, 1] * f1 + A[p, a, 2] * f2
                    J[b, 3 + a, ev + i] += C[a, 0] * p0 + C[a, 1] * p1 + C[a, 2] * p2
        # parent angular velocity ω_p (body p axes) and its products
        wp0, wp1, wp2 = w[p, 3], w[p, 4], w[p, 5]
        # ω_p × ρ
        s3[S3_W_X_RHO, 0] = wp1 * r2 - wp2 * r1
        s3[S3_W_X_RHO, 1] = wp2 * r0 - wp0 * r2
        s3[S3_W_X_RHO, 2] = wp0 * r1 - wp1 * r0
        # ρ̇ in parent axes: A_pm·ḋ for a rigid marker, Φ_k·η̇_p on a node (where ḋ = 0)
        if node >= 0:
            _node_rates(m, p, node, v, s3)  # Φ_k·η̇_p and Ψ_k·η̇_p
        else:
            for i in range(3):
                s3[S3_RHO_RATE, i] = (mrot[b, i, 0] * s3[S3_D_RATE, 0]
                                      + mrot[b, i, 1] * s3[S3_D_RATE, 1]
                                      + mrot[b, i, 2] * s3[S3_D_RATE, 2])
        # ṙ_b = ṙ_p + A_p·(ω_p × ρ) + A_p·(A_pm·ḋ);  ω_b = C·ω_p + ω_rel
        for i in range(3):
            acc = w[p, i]
            for k in range(3):
                acc += A[p, i, k] * (s3[S3_W_X_RHO, k] + s3[S3_RHO_RATE, k])
            w[b, i] = acc
        if node >= 0:
            # marker angular velocity Ω_m = ω_p + Ψ_k·η̇_p (parent axes, first order)
            m0, m1, m2 = wp0 + s3[S3_NODE_W, 0], wp1 + s3[S3_NODE_W, 1], wp2 + s3[S3_NODE_W, 2]
        else:
            m0, m1, m2 = wp0, wp1, wp2
        for i in range(3):
            s3[S3_W_MARKER, i] = C[i, 0] * m0 + C[i, 1] * m1 + C[i, 2] * m2  # Ω_m in child axes
            w[b, 3 + i] = s3[S3_W_MARKER, i] + s3[S3_W_REL, i]
        # γ_b,lin = γ_p,lin − X·γ_p,ang + A_p·(ω_p×(ω_p×ρ) + 2·ω_p×(A_pm·ḋ))
        c0, c1, c2 = s3[S3_W_X_RHO, 0], s3[S3_W_X_RHO, 1], s3[S3_W_X_RHO, 2]
        d0, d1, d2 = s3[S3_RHO_RATE, 0], s3[S3_RHO_RATE, 1], s3[S3_RHO_RATE, 2]
        t0 = wp1 * c2 - wp2 * c1 + 2.0 * (wp1 * d2 - wp2 * d1)
        t1 = wp2 * c0 - wp0 * c2 + 2.0 * (wp2 * d0 - wp0 * d2)
        t2 = wp0 * c1 - wp1 * c0 + 2.0 * (wp0 * d1 - wp1 * d0)
        g3, g4, g5 = gam[p, 3], gam[p, 4], gam[p, 5]
        for i in range(3):
            gam[b, i] = (gam[p, i] - (X[i, 0] * g3 + X[i, 1] * g4 + X[i, 2] * g5)
                            + A[p, i, 0] * t0 + A[p, i, 1] * t1 + A[p, i, 2] * t2)
        # γ_b,ang = C·γ_p,ang + (C·ω_p) × ω_rel
        o0, o1, o2 = s3[S3_W_MARKER, 0], s3[S3_W_MARKER, 1], s3[S3_W_MARKER, 2]
        e0, e1, e2 = s3[S3_W_REL, 0], s3[S3_W_REL, 1], s3[S3_W_REL, 2]
        gam[b, 3] = C[0, 0] * g3 + C[0, 1] * g4 + C[0, 2] * g5 + o1 * e2 - o2 * e1
        gam[b, 4] = C[1, 0] * g3 + C[1, 1] * g4 + C[1, 2] * g5 + o2 * e0 - o0 * e2
        gam[b, 5] = C[2, 0] * g3 + C[2, 1] * g4 + C[2, 2] * g5 + o0 * e1 - o1 * e0
        if node >= 0:
            # − C·(Ψ_k·η̇_p × ω_p): the marker's rotation rate seen from the turning parent
            x0 = s3[S3_NODE_W, 1] * wp2 - s3[S3_NODE_W, 2] * wp1
            x1 = s3[S3_NODE_W, 2] * wp0 - s3[S3_NODE_W, 0] * wp2
            x2 = s3[S3_NODE_W, 0] * wp1 - s3[S3_NODE_W, 1] * wp0
            for i in range(3):
                gam[b, 3 + i] -= C[i, 0] * x0 + C[i, 1] * x1 + C[i, 2] * x2
