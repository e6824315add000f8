"""Numba kernels: kinematics, body terms, virtual-work assembly and the partitioned solve.

Every kernel is a pure function of a :class:`~mbs.compiled.ModelArrays` and a
:class:`~mbs.compiled.Workspace` (results are written into the workspace). The plain-numpy
reference implementation of the same equations is :mod:`mbs.reference`.

Formulation (DESIGN.md): body velocity w_b = [ṙ_b (world); ω_b (body axes)] = J_b·v,
ẇ_b = J_b·v̇ + γ_b; body equations M_b·ẇ_b + h_b = f_b; assembly by virtual work
M = Σ J_bᵀ M_b J_b, B = Σ J_bᵀ (M_b γ_b + h_b), S = Σ J_bᵀ f_b (Eq. 10).
"""

from __future__ import annotations

import numpy as np

from ..base.codes import (
    FREE,
    NON_FINITE,
    OK,
    PRISMATIC,
    REVOLUTE,
    SINGULAR_MASS,
)
from ..base.jit import hot
from ..base.spatial import quat_derivative, quat_rotation_into
from ..flex.flexible import (
    add_elastic_force,
    add_gravity_force,
    add_stiffening_force,
    flexible_body_terms,
)
from .motion import prescribed_motion


@hot(inline="always")
def _node_marker(m, b, p, node, q, Rm, s3):
    """Marker on node ``node`` of flexible parent ``p``: s3[7] = s_k + Φ_k·η_p (parent axes),
    Rm = exp(θ̃)·A_pm with θ = Ψ_k·η_p (Rodrigues; the elastic rotation is small)."""
    ne = m.body_ne[p]
    eq = m.body_eq[p]
    base = m.shape_ptr[p] + 3 * node * ne
    kn = m.node_ptr[p] + node
    th = s3[6]
    for a in range(3):
        u = m.node_s[kn, a]
        t = 0.0
        for i in range(ne):
            u += m.node_phi[base + a * ne + i] * q[eq + i]
            t += m.node_psi[base + a * ne + i] * q[eq + i]
        s3[7, a] = u
        th[a] = t
    ang = np.sqrt(th[0] ** 2 + th[1] ** 2 + th[2] ** 2)
    Re = m.mrot[b]
    c = np.cos(ang)
    sn = np.sin(ang)
    if ang > 1e-300:
        x, y, z = th[0] / ang, th[1] / ang, th[2] / ang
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


@hot(inline="always")
def _node_rates(m, p, node, v, s3):
    """s3[5] = Φ_k·η̇_p and s3[7] = Ψ_k·η̇_p (parent axes) for node ``node`` of body ``p``."""
    ne = m.body_ne[p]
    ev = m.body_ev[p]
    base = m.shape_ptr[p] + 3 * node * ne
    for a in range(3):
        f = 0.0
        t = 0.0
        for i in range(ne):
            f += m.node_phi[base + a * ne + i] * v[ev + i]
            t += m.node_psi[base + a * ne + i] * v[ev + i]
        s3[5, a] = f
        s3[7, a] = t


@hot(inline="always")
def kinematics(m, ws, q, v):
    """Poses r_b, A_b, Jacobians J_b, velocity-product accelerations γ_b and velocities w_b.

    For a child c of parent p through a marker (offset u, rotation A_pm) and a joint with
    relative translation d (marker axes) and rotation R (DESIGN.md, "Kinematics"):
    ρ = u + A_pm·d, r_c = r_p + A_p·ρ, A_c = A_p·A_pm·R, C = Rᵀ·A_pmᵀ,
    ṙ_c = ṙ_p − A_p·ρ̃·ω_p + A_p·A_pm·ḋ,  ω_c = C·ω_p + ω_rel,
    γ_c,lin = γ_p,lin − A_p·ρ̃·γ_p,ang + A_p·(ω_p×(ω_p×ρ) + 2·ω_p×(A_pm·ḋ)),
    γ_c,ang = C·γ_p,ang + (C·ω_p)×ω_rel.

    The world is the extra last slot of the pose arrays (index −1: identity, at rest), so a
    root body needs no branch. X and C of each body are kept (``ws.Xp``, ``ws.Cp``) for the
    composite inertias of :func:`assemble`.
    """
    s3 = ws.s3  # rows: 0 d, 1 ḋ, 2 ω_rel, 3 ρ, 4–6 temporaries
    R = ws.s33[0]
    Rm = ws.s33[4]  # marker → parent rotation
    P = ws.s33[1]  # A_p·A_pm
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
            s3[0, k] = 0.0
            s3[1, k] = 0.0
            s3[2, k] = 0.0
        if jt == REVOLUTE:
            ang = q[qa]
            c = np.cos(ang)
            s = np.sin(ang)
            t = 1.0 - c
            x, y, z = axis[b, 0], axis[b, 1], axis[b, 2]
            R[0, 0] = c + x * x * t
            R[0, 1] = x * y * t - z * s
            R[0, 2] = x * z * t + y * s
            R[1, 0] = y * x * t + z * s
            R[1, 1] = c + y * y * t
            R[1, 2] = y * z * t - x * s
            R[2, 0] = z * x * t - y * s
            R[2, 1] = z * y * t + x * s
            R[2, 2] = c + z * z * t
            for k in range(3):
                s3[2, k] = axis[b, k] * v[va]
        elif jt == FREE:
            quat_rotation_into(q, qa + 3, R)
            for k in range(3):
                s3[0, k] = q[qa + k]
                s3[1, k] = v[va + k]
                s3[2, k] = v[va + 3 + k]
        else:
            for i in range(3):
                for j in range(3):
                    R[i, j] = 1.0 if i == j else 0.0
            if jt == PRISMATIC:
                for k in range(3):
                    s3[0, k] = axis[b, k] * q[qa]
                    s3[1, k] = axis[b, k] * v[va]
        # marker rotation Rm (marker → parent): A_pm, or on a flexible parent's node
        # exp(θ̃)·A_pm with θ = Ψ_k·η_p, the node at s_k + Φ_k·η_p (DESIGN.md, "Kinematics")
        node = parent_node[b]
        if node >= 0:
            _node_marker(m, b, p, node, q, Rm, s3)
        else:
            for i in range(3):
                for j in range(3):
                    Rm[i, j] = mrot[b, i, j]
        # ρ = u + A_pm·d; P = A_p·A_pm; A_b = P·R; r_b = r_p + A_p·ρ; C = (A_pm·R)ᵀ
        for i in range(3):
            acc = offset[b, i] + (s3[7, i] if node >= 0 else 0.0)
            for k in range(3):
                acc += Rm[i, k] * s3[0, k]
            s3[3, i] = acc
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
            r[b, i] = r[p, i] + (A[p, i, 0] * s3[3, 0] + A[p, i, 1] * s3[3, 1]
                                       + A[p, i, 2] * s3[3, 2])
        r0, r1, r2 = s3[3, 0], s3[3, 1], s3[3, 2]
        for i in range(3):
            X[i, 0] = A[p, i, 1] * r2 - A[p, i, 2] * r1
            X[i, 1] = A[p, i, 2] * r0 - A[p, i, 0] * r2
            X[i, 2] = A[p, i, 0] * r1 - A[p, i, 1] * r0
        # Jacobian J_b = X_bp·J_p + joint columns; only the support columns are ever
        # nonzero (the workspace starts at zero), so only they are cleared
        for s_ in range(sup_ptr[b], sup_ptr[b + 1]):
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
        # t4 = ω_p × ρ
        s3[4, 0] = wp1 * r2 - wp2 * r1
        s3[4, 1] = wp2 * r0 - wp0 * r2
        s3[4, 2] = wp0 * r1 - wp1 * r0
        # t5 = ρ̇ in parent axes: A_pm·ḋ for a rigid marker, Φ_k·η̇_p on a node (where ḋ = 0)
        if node >= 0:
            _node_rates(m, p, node, v, s3)  # s3[5] = Φ_k·η̇_p, s3[7] = Ψ_k·η̇_p
        else:
            for i in range(3):
                s3[5, i] = (mrot[b, i, 0] * s3[1, 0] + mrot[b, i, 1] * s3[1, 1]
                            + mrot[b, i, 2] * s3[1, 2])
        # ṙ_b = ṙ_p + A_p·(ω_p × ρ) + A_p·(A_pm·ḋ);  ω_b = C·ω_p + ω_rel
        for i in range(3):
            acc = w[p, i]
            for k in range(3):
                acc += A[p, i, k] * (s3[4, k] + s3[5, k])
            w[b, i] = acc
        if node >= 0:
            # marker angular velocity Ω_m = ω_p + Ψ_k·η̇_p (parent axes, first order)
            m0, m1, m2 = wp0 + s3[7, 0], wp1 + s3[7, 1], wp2 + s3[7, 2]
        else:
            m0, m1, m2 = wp0, wp1, wp2
        for i in range(3):
            s3[6, i] = C[i, 0] * m0 + C[i, 1] * m1 + C[i, 2] * m2  # Ω_m in child axes
            w[b, 3 + i] = s3[6, i] + s3[2, i]
        # γ_b,lin = γ_p,lin − X·γ_p,ang + A_p·(ω_p×(ω_p×ρ) + 2·ω_p×(A_pm·ḋ))
        t0 = wp1 * s3[4, 2] - wp2 * s3[4, 1] + 2.0 * (wp1 * s3[5, 2] - wp2 * s3[5, 1])
        t1 = wp2 * s3[4, 0] - wp0 * s3[4, 2] + 2.0 * (wp2 * s3[5, 0] - wp0 * s3[5, 2])
        t2 = wp0 * s3[4, 1] - wp1 * s3[4, 0] + 2.0 * (wp0 * s3[5, 1] - wp1 * s3[5, 0])
        g3, g4, g5 = gam[p, 3], gam[p, 4], gam[p, 5]
        for i in range(3):
            gam[b, i] = (gam[p, i] - (X[i, 0] * g3 + X[i, 1] * g4 + X[i, 2] * g5)
                            + A[p, i, 0] * t0 + A[p, i, 1] * t1 + A[p, i, 2] * t2)
        # γ_b,ang = C·γ_p,ang + (C·ω_p) × ω_rel
        o0, o1, o2 = s3[6, 0], s3[6, 1], s3[6, 2]
        e0, e1, e2 = s3[2, 0], s3[2, 1], s3[2, 2]
        gam[b, 3] = C[0, 0] * g3 + C[0, 1] * g4 + C[0, 2] * g5 + o1 * e2 - o2 * e1
        gam[b, 4] = C[1, 0] * g3 + C[1, 1] * g4 + C[1, 2] * g5 + o2 * e0 - o0 * e2
        gam[b, 5] = C[2, 0] * g3 + C[2, 1] * g4 + C[2, 2] * g5 + o0 * e1 - o1 * e0
        if node >= 0:
            # − C·(Ψ_k·η̇_p × ω_p): the marker's rotation rate seen from the turning parent
            x0 = s3[7, 1] * wp2 - s3[7, 2] * wp1
            x1 = s3[7, 2] * wp0 - s3[7, 0] * wp2
            x2 = s3[7, 0] * wp1 - s3[7, 1] * wp0
            for i in range(3):
                gam[b, 3 + i] -= C[i, 0] * x0 + C[i, 1] * x1 + C[i, 2] * x2


# --------------------------------------------------------------------------------------------
# Applied forces as body wrenches, then assembly
# --------------------------------------------------------------------------------------------
@hot(inline="always")
def _add_point_force(A, f, body, u0, u1, u2, F0, F1, F2):
    """Add a world force F at body point u to the body wrench f_b = [F; u × (Aᵀ·F)]
    (body −1, the world, collects it in its unused slot)."""
    fl0 = A[body, 0, 0] * F0 + A[body, 1, 0] * F1 + A[body, 2, 0] * F2
    fl1 = A[body, 0, 1] * F0 + A[body, 1, 1] * F1 + A[body, 2, 1] * F2
    fl2 = A[body, 0, 2] * F0 + A[body, 1, 2] * F1 + A[body, 2, 2] * F2
    f[body, 0] += F0
    f[body, 1] += F1
    f[body, 2] += F2
    f[body, 3] += u1 * fl2 - u2 * fl1
    f[body, 4] += u2 * fl0 - u0 * fl2
    f[body, 5] += u0 * fl1 - u1 * fl0


@hot(inline="always")
def applied_forces(m, ws, q, v):
    """Gravity and force elements: body wrenches into ``ws.f``, coordinate forces into ``ws.S``.
    Must follow :func:`kinematics` and precede :func:`assemble`. Points on the world use the
    world slot (−1) of the pose arrays."""
    A, r, w, f, S = ws.A, ws.r, ws.w, ws.f, ws.S
    pt_body, pt_pos, g = m.pt_body, m.pt_pos, m.gravity
    x = ws.f3  # rows: 0 r_a, 1 ṙ_a, 2 r_b, 3 ṙ_b, 4 Δ (frame axes), 5 Δ̇, 6 f_local, 7 F_world
    for b in range(m.nb + 1):
        for k in range(6):
            f[b, k] = 0.0
    for i in range(m.nv):
        S[i] = 0.0
    for b in range(m.nb):
        mb = m.mass[b]
        if mb > 0.0 and m.body_ne[b] == 0:  # flexible bodies: gravity in _assemble_flexible
            _add_point_force(A, f, b, m.com[b, 0], m.com[b, 1], m.com[b, 2],
                             mb * g[0], mb * g[1], mb * g[2])
    for e in range(m.sd_a.size):
        ia = m.sd_a[e]
        ib = m.sd_b[e]
        for side in range(2):
            pt = ia if side == 0 else ib
            bd = pt_body[pt]
            u0, u1, u2 = pt_pos[pt, 0], pt_pos[pt, 1], pt_pos[pt, 2]
            o0, o1, o2 = w[bd, 3], w[bd, 4], w[bd, 5]
            c0 = o1 * u2 - o2 * u1
            c1 = o2 * u0 - o0 * u2
            c2 = o0 * u1 - o1 * u0
            for i in range(3):
                x[2 * side, i] = r[bd, i] + A[bd, i, 0] * u0 + A[bd, i, 1] * u1 + A[bd, i, 2] * u2
                x[2 * side + 1, i] = (w[bd, i] + A[bd, i, 0] * c0 + A[bd, i, 1] * c1
                                      + A[bd, i, 2] * c2)
        ba = pt_body[ia]
        bb = pt_body[ib]
        # Δ and its rate in the element's axes: world (frame 0) or point a's body (frame 1)
        fa = ba if m.sd_frame[e] == 1 else -1
        for i in range(3):
            dx = x[2, i] - x[0, i]
            dv = x[3, i] - x[1, i]
            x[7, i] = dx
            x[6, i] = dv
        for i in range(3):
            x[4, i] = A[fa, 0, i] * x[7, 0] + A[fa, 1, i] * x[7, 1] + A[fa, 2, i] * x[7, 2]
            x[5, i] = A[fa, 0, i] * x[6, 0] + A[fa, 1, i] * x[6, 1] + A[fa, 2, i] * x[6, 2]
        # co-rotational rate: subtract ω_a × Δ (zero for the world frame)
        o0, o1, o2 = w[fa, 3], w[fa, 4], w[fa, 5]
        d0, d1, d2 = x[4, 0], x[4, 1], x[4, 2]
        x[5, 0] -= o1 * d2 - o2 * d1
        x[5, 1] -= o2 * d0 - o0 * d2
        x[5, 2] -= o0 * d1 - o1 * d0
        for i in range(3):
            x[6, i] = m.sd_k[e, i] * (x[4, i] - m.sd_rest[e, i]) + m.sd_d[e, i] * x[5, i]
        F0 = A[fa, 0, 0] * x[6, 0] + A[fa, 0, 1] * x[6, 1] + A[fa, 0, 2] * x[6, 2]
        F1 = A[fa, 1, 0] * x[6, 0] + A[fa, 1, 1] * x[6, 1] + A[fa, 1, 2] * x[6, 2]
        F2 = A[fa, 2, 0] * x[6, 0] + A[fa, 2, 1] * x[6, 1] + A[fa, 2, 2] * x[6, 2]
        _add_point_force(A, f, ba, pt_pos[ia, 0], pt_pos[ia, 1], pt_pos[ia, 2], F0, F1, F2)
        _add_point_force(A, f, bb, pt_pos[ib, 0], pt_pos[ib, 1], pt_pos[ib, 2], -F0, -F1, -F2)
        if fa >= 0:
            # reaction torque Δ × f on the frame body keeps the element conservative
            l0, l1, l2 = x[6, 0], x[6, 1], x[6, 2]
            f[fa, 3] += d1 * l2 - d2 * l1
            f[fa, 4] += d2 * l0 - d0 * l2
            f[fa, 5] += d0 * l1 - d1 * l0
    for e in range(m.cs_q.size):
        S[m.cs_v[e]] -= m.cs_k[e] * (q[m.cs_q[e]] - m.cs_rest[e]) + m.cs_d[e] * v[m.cs_v[e]]
    for e in range(m.cf_v.size):
        rate = v[m.cf_v[e]]
        acc = 0.0
        for k in range(m.cf_coeff.shape[1] - 1, -1, -1):
            acc = acc * rate + m.cf_coeff[e, k]
        S[m.cf_v[e]] += acc


@hot()
def _assemble_flexible(m, ws, b):
    """Add flexible body b (floating frame of reference, ``mbs.flexible``) to M, B and S.

    Its velocity is w_f = [ṙ; ω; η̇] = J_f·v with J_f = [J_b; rows selecting its modes], and its
    equations M_f(η)·ẇ_f + h_f = f_f with f_f = gravity + [applied wrench; −K_e·η − D_e·η̇ −
    K_g·η]. K_g uses the frame acceleration known before the solve: velocity products γ_b,
    gravity and the accelerations of prescribed coordinates (FLEXIBLE_BODY.md, stiffening).
    """
    ne = m.body_ne[b]
    ev = m.body_ev[b]
    eq = m.body_eq[b]
    n6 = 6 + ne
    inv = m.inv[m.inv_ptr[b]:m.inv_ptr[b + 1]]
    A = ws.A[b]
    om = ws.w[b, 3:6]
    eta = ws.q[eq:eq + ne]
    etad = ws.v[ev:ev + ne]
    Mf = ws.Mf[:n6, :n6]
    hf = ws.hf[:n6]
    ff = ws.ff[:n6]
    gf = ws.gf[:n6]
    flexible_body_terms(inv, ne, A, om, eta, etad, Mf, hf, ws.fw, True, True)
    for r in range(n6):
        ff[r] = 0.0
    for r in range(6):
        ff[r] = ws.f[b, r]
    add_gravity_force(inv, ne, A, eta, m.gravity, ff, ws.fw)
    add_elastic_force(inv, ne, eta, etad, ff)
    # frame acceleration for the stiffening: γ_b + J_b,P·q̈_P; a0 = Aᵀ(R̈ − g), α = ω̇
    fa = ws.fa
    for r in range(3):
        lin = ws.gam[b, r] - m.gravity[r]
        ang = ws.gam[b, 3 + r]
        for a in range(m.presc_v.size):
            j = m.presc_v[a]
            lin += ws.J[b, r, j] * ws.qdd[j]
            ang += ws.J[b, 3 + r, j] * ws.qdd[j]
        fa[2, r] = lin
        fa[1, r] = ang
    for r in range(3):
        fa[0, r] = A[0, r] * fa[2, 0] + A[1, r] * fa[2, 1] + A[2, r] * fa[2, 2]
    add_stiffening_force(inv, ne, fa[0], fa[1], om, eta, ff, ws.fw)
    for r in range(n6):
        acc = hf[r]
        for k in range(6):
            acc += Mf[r, k] * ws.gam[b, k]
        gf[r] = acc
    s0 = m.sup_ptr[b]
    s1 = m.sup_ptr[b + 1]
    sup_idx, J, M = m.sup_idx, ws.J, ws.M
    gather = m.composite[b] > 0  # M from the composite inertia (_composite_mass_matrix)
    if gather:
        for r in range(n6):
            for c in range(n6):
                ws.Ic[b, r, c] = Mf[r, c]
    mj = ws.hf  # reuse as the column M_f·J_f[:, i] (h_f already folded into gf)
    for a in range(s0, s1):
        i = sup_idx[a]
        if gather:
            pass
        elif ev <= i < ev + ne:  # an own mode: J_b[:, i] = 0, J_f[:, i] selects it
            for r in range(n6):
                mj[r] = Mf[r, 6 + i - ev]
        else:
            j0, j1, j2 = J[b, 0, i], J[b, 1, i], J[b, 2, i]
            j3, j4, j5 = J[b, 3, i], J[b, 4, i], J[b, 5, i]
            for r in range(n6):
                mj[r] = (Mf[r, 0] * j0 + Mf[r, 1] * j1 + Mf[r, 2] * j2 + Mf[r, 3] * j3
                         + Mf[r, 4] * j4 + Mf[r, 5] * j5)
        for bb in range(s0, a + 1 if not gather else s0):
            j = sup_idx[bb]
            if ev <= j < ev + ne:
                acc = mj[6 + j - ev]
            else:
                acc = (J[b, 0, j] * mj[0] + J[b, 1, j] * mj[1] + J[b, 2, j] * mj[2]
                       + J[b, 3, j] * mj[3] + J[b, 4, j] * mj[4] + J[b, 5, j] * mj[5])
            M[j, i] += acc
            if j != i:
                M[i, j] += acc
        accb = 0.0
        accs = 0.0
        if ev <= i < ev + ne:
            accb = gf[6 + i - ev]
            accs = ff[6 + i - ev]
        else:
            for r in range(6):
                accb += J[b, r, i] * gf[r]
                accs += J[b, r, i] * ff[r]
        ws.B[i] += accb
        ws.S[i] += accs


@hot(inline="always")
def assemble(m, ws):
    """M = Σ J_bᵀ M_b J_b, B = Σ J_bᵀ (M_b γ_b + h_b), S += Σ J_bᵀ f_b (virtual work).

    Rigid body (frame origin O, mass centre c, inertia J_O about O, body axes):
    M_b = [[m·I, −m·A·c̃], [m·c̃·Aᵀ, J_O]], h_b = [m·A·(ω×(ω×c)), ω×(J_O·ω)].
    Subtrees flagged in ``m.composite`` get their M entries from composite inertias instead
    (:func:`_composite_mass_matrix`); B and S are summed body by body for all.
    """
    nv = m.nv
    sup_ptr, sup_idx, masses, inertia_o, com = m.sup_ptr, m.sup_idx, m.mass, m.inertia_o, m.com
    J, A, w, gam, f, M, B, S = ws.J, ws.A, ws.w, ws.gam, ws.f, ws.M, ws.B, ws.S
    Mb = ws.Mb
    s6 = ws.s6  # rows: 0 h_b, 1 M_b·γ_b + h_b, 2 column of M_b·J_b
    for i in range(nv):
        B[i] = 0.0
        for j in range(nv):
            M[i, j] = 0.0
    for b in range(m.nb):
        s0 = sup_ptr[b]
        s1 = sup_ptr[b + 1]
        mass = masses[b]
        if m.body_ne[b] > 0:
            _assemble_flexible(m, ws, b)
            continue
        gather = m.composite[b] > 0  # M from the composite inertia (_composite_mass_matrix)
        if gather:
            for r in range(6):
                for k in range(6):
                    ws.Ic[b, r, k] = 0.0
        if mass > 0.0 or inertia_o[b, 0, 0] + inertia_o[b, 1, 1] + inertia_o[b, 2, 2] > 0.0:
            c0, c1, c2 = com[b, 0], com[b, 1], com[b, 2]
            for i in range(3):
                # (A·c̃)_{i,:}: column j of c̃ is c × e_j
                ac0 = A[b, i, 1] * c2 - A[b, i, 2] * c1
                ac1 = A[b, i, 2] * c0 - A[b, i, 0] * c2
                ac2 = A[b, i, 0] * c1 - A[b, i, 1] * c0
                Mb[i, 3] = -mass * ac0
                Mb[i, 4] = -mass * ac1
                Mb[i, 5] = -mass * ac2
                Mb[3, i] = -mass * ac0
                Mb[4, i] = -mass * ac1
                Mb[5, i] = -mass * ac2
                for j in range(3):
                    Mb[i, j] = mass if i == j else 0.0
                    Mb[3 + i, 3 + j] = inertia_o[b, i, j]
            o0, o1, o2 = w[b, 3], w[b, 4], w[b, 5]
            # ω × (ω × c)
            x0 = o1 * c2 - o2 * c1
            x1 = o2 * c0 - o0 * c2
            x2 = o0 * c1 - o1 * c0
            y0 = o1 * x2 - o2 * x1
            y1 = o2 * x0 - o0 * x2
            y2 = o0 * x1 - o1 * x0
            for i in range(3):
                s6[0, i] = mass * (A[b, i, 0] * y0 + A[b, i, 1] * y1 + A[b, i, 2] * y2)
            # ω × (J_O·ω)
            h0 = inertia_o[b, 0, 0] * o0 + inertia_o[b, 0, 1] * o1 + inertia_o[b, 0, 2] * o2
            h1 = inertia_o[b, 1, 0] * o0 + inertia_o[b, 1, 1] * o1 + inertia_o[b, 1, 2] * o2
            h2 = inertia_o[b, 2, 0] * o0 + inertia_o[b, 2, 1] * o1 + inertia_o[b, 2, 2] * o2
            s6[0, 3] = o1 * h2 - o2 * h1
            s6[0, 4] = o2 * h0 - o0 * h2
            s6[0, 5] = o0 * h1 - o1 * h0
            for r in range(6):
                acc = s6[0, r]
                for k in range(6):
                    acc += Mb[r, k] * gam[b, k]
                s6[1, r] = acc
            if gather:
                for r in range(6):
                    for k in range(6):
                        ws.Ic[b, r, k] = Mb[r, k]
            for a in range(s0, s1):
                i = sup_idx[a]
                if not gather:
                    for r in range(6):
                        acc = 0.0
                        for k in range(6):
                            acc += Mb[r, k] * J[b, k, i]
                        s6[2, r] = acc
                for bb in range(s0, a + 1 if not gather else s0):
                    j = sup_idx[bb]
                    acc = 0.0
                    for r in range(6):
                        acc += J[b, r, j] * s6[2, r]
                    M[j, i] += acc
                    if j != i:
                        M[i, j] += acc
                acc = 0.0
                for r in range(6):
                    acc += J[b, r, i] * s6[1, r]
                B[i] += acc
        for a in range(s0, s1):
            i = sup_idx[a]
            acc = 0.0
            for r in range(6):
                acc += J[b, r, i] * f[b, r]
            S[i] += acc
    _composite_mass_matrix(m, ws)


@hot(inline="always")
def _jf(J, b, r, k, ev, ne):
    """Entry (r, k) of the extended Jacobian J_f = [J_b; rows selecting the modes of b]."""
    if r < 6:
        return J[b, r, k]
    return 1.0 if k == ev + r - 6 else 0.0


@hot(inline="always")
def _composite_mass_matrix(m, ws):
    """The entries of M owned by bodies whose subtree hangs from frames (``m.composite``),
    from composite inertias: the composite-rigid-body algorithm in this formulation.

    For such a body a, every body b below it moves as J_f,b[:, k] = Φ_ba·J_f,a[:, k] for the
    columns k of a's support, so Σ_b J_f,bᵀ·M_b·J_f,b over those columns is J_f,aᵀ·I_a·J_f,a
    with the composite inertia I_a = M_a + Σ_children Y_cᵀ·I_c[:6, :6]·Y_c, Y_c = [[1, −X_c],
    [0, C_c]] the frame-velocity map of the child's joint (DESIGN.md, "Kinematics"); I_a is
    n6 × n6 for a flexible a, and only its frame block passes up. Each body a then fills
    M[k, j] = J_f,a[:, k]ᵀ·I_a·J_f,a[:, j] for its own columns k and its support j, and a
    subtree's root (``composite == 2``) also fills its parent's block with I_a. Cost O(N·d)
    against the O(N·d²) of the body-by-body sum, d the depth.
    """
    Ic, J, M, F = ws.Ic, ws.J, ws.M, ws.Fc
    for a in range(m.nb - 1, -1, -1):
        flag = m.composite[a]
        if flag == 0:
            continue
        ne = m.body_ne[a]
        ev = m.body_ev[a]
        n6 = 6 + ne
        s0 = m.sup_ptr[a]
        s1 = m.sup_ptr[a + 1]
        o0 = m.own_ptr[a]
        o1 = m.own_ptr[a + 1]
        for ok in range(o0, o1):
            k = m.own_idx[ok]
            for r in range(n6):
                acc = 0.0
                for c in range(n6):
                    acc += Ic[a, r, c] * _jf(J, a, c, k, ev, ne)
                F[r] = acc
            for sj in range(s0, s1):
                j = m.sup_idx[sj]
                if j > k and _own_position(m, a, j) >= 0:
                    continue  # a pair of own columns: filled once, from the smaller
                acc = 0.0
                for r in range(n6):
                    acc += _jf(J, a, r, j, ev, ne) * F[r]
                M[k, j] = acc
                M[j, k] = acc
        if flag == 2:
            # the subtree's share of its ancestors' block (their columns: frame rows only)
            for si in range(s0, s1):
                i = m.sup_idx[si]
                if _own_position(m, a, i) >= 0:
                    continue
                for r in range(6):
                    acc = 0.0
                    for c in range(6):
                        acc += Ic[a, r, c] * J[a, c, i]
                    F[r] = acc
                for sj in range(s0, si + 1):
                    j = m.sup_idx[sj]
                    if _own_position(m, a, j) >= 0:
                        continue
                    acc = 0.0
                    for r in range(6):
                        acc += J[a, r, j] * F[r]
                    M[j, i] += acc
                    if j != i:
                        M[i, j] += acc
        else:
            _add_composite_to_parent(m, ws, a)


@hot(inline="always")
def _own_position(m, a, j):
    """Index of column j in body a's own columns (``own_idx``), or −1."""
    for o in range(m.own_ptr[a], m.own_ptr[a + 1]):
        if m.own_idx[o] == j:
            return o
    return -1


@hot(inline="always")
def _add_composite_to_parent(m, ws, a):
    """I_p[:6, :6] += Y_aᵀ·I_a[:6, :6]·Y_a, Y_a = [[1, −X], [0, C]]: with the blocks
    [[T_l, B], [Bᵀ, D]] of I_a, T = −T_l·X + B·C goes to the off-diagonal block and
    Xᵀ·T_l·X − Xᵀ·B·C − Cᵀ·Bᵀ·X + Cᵀ·D·C = −Xᵀ·T − (B·C)ᵀ·X + Cᵀ·D·C to the rotational one."""
    p = m.parent[a]
    Ic = ws.Ic
    X = ws.Xp[a]
    C = ws.Cp[a]
    W = ws.s33[0]  # B·C
    T = ws.s33[1]
    DC = ws.s33[2]
    for i in range(3):
        for j in range(3):
            bc = 0.0
            tx = 0.0
            dc = 0.0
            for k in range(3):
                bc += Ic[a, i, 3 + k] * C[k, j]
                tx += Ic[a, i, k] * X[k, j]
                dc += Ic[a, 3 + i, 3 + k] * C[k, j]
            W[i, j] = bc
            T[i, j] = bc - tx
            DC[i, j] = dc
    for i in range(3):
        for j in range(3):
            Ic[p, i, j] += Ic[a, i, j]
            Ic[p, i, 3 + j] += T[i, j]
            Ic[p, 3 + j, i] += T[i, j]
            acc = 0.0
            for k in range(3):
                acc += -X[k, i] * T[k, j] - W[k, i] * X[k, j] + C[k, i] * DC[k, j]
            Ic[p, 3 + i, 3 + j] += acc


@hot(inline="always")
def equation_terms(m, ws, q, v):
    """M, B and S (without user forces) at (q, v) into the workspace."""
    kinematics(m, ws, q, v)
    applied_forces(m, ws, q, v)
    assemble(m, ws)


# --------------------------------------------------------------------------------------------
# Partitioned solve (Eq. 13)
# --------------------------------------------------------------------------------------------
@hot(inline="always")
def _cholesky_solve_free(m, ws):
    """Solve M_FF·q̈_F = rhs_F in place (rhs in ws.rhs at the free indices); False if M_FF is
    not positive definite."""
    fv = m.free_v
    n = fv.size
    L = ws.L
    for i in range(n):
        for j in range(i + 1):
            s = ws.M[fv[i], fv[j]]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            if i == j:
                if not s > 0.0:
                    return False
                L[i, i] = np.sqrt(s)
            else:
                L[i, j] = s / L[j, j]
    y = ws.sn
    for i in range(n):
        s = ws.rhs[fv[i]]
        for k in range(i):
            s -= L[i, k] * y[k]
        y[i] = s / L[i, i]
    for i in range(n - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, n):
            s -= L[k, i] * y[k]
        y[i] = s / L[i, i]
    for i in range(n):
        ws.qdd[fv[i]] = y[i]
    return True


@hot()
def accelerations(m, ws, t, y, user_force, user_motion):
    """q̈ (free from Eq. 13, prescribed from their laws) and the reactions S_P at state y.

    The prescribed entries of y are replaced by their laws before the evaluation. Returns
    ``OK``, ``SINGULAR_MASS`` or ``NON_FINITE`` (a non-finite state or acceleration).
    Results: ``ws.qdd``, ``ws.reaction``, and ``ws.q``/``ws.v``.
    """
    nq = m.nq
    for i in range(nq):
        ws.q[i] = y[i]
    for i in range(m.nv):
        ws.v[i] = y[nq + i]
    for i in range(y.size):
        if not np.isfinite(y[i]):
            return NON_FINITE
    for i in range(m.presc_v.size):
        prescribed_motion(m, i, t, ws.mot, user_motion)
        ws.q[m.presc_q[i]] = ws.mot[0]
        ws.v[m.presc_v[i]] = ws.mot[1]
        ws.qdd[m.presc_v[i]] = ws.mot[2]
    equation_terms(m, ws, ws.q, ws.v)
    if m.n_user_force > 0:
        user_force(t, ws.q, ws.v, ws.S)
    # rhs_F = S_F − B_F − M_FP·q̈_P   (Eq. 13)
    for a in range(m.free_v.size):
        i = m.free_v[a]
        s = ws.S[i] - ws.B[i]
        for b in range(m.presc_v.size):
            j = m.presc_v[b]
            s -= ws.M[i, j] * ws.qdd[j]
        ws.rhs[i] = s
    if not _cholesky_solve_free(m, ws):
        return SINGULAR_MASS
    for i in range(m.nv):
        if not np.isfinite(ws.qdd[i]):
            return NON_FINITE
    # S_P = M_PF·q̈_F + M_PP·q̈_P + B_P − S_P,applied   (Eq. 13)
    for a in range(m.presc_v.size):
        i = m.presc_v[a]
        s = ws.B[i] - ws.S[i]
        for j in range(m.nv):
            s += ws.M[i, j] * ws.qdd[j]
        ws.reaction[a] = s
    return OK


@hot()
def state_derivative(m, ws, t, y, dy, user_force, user_motion):
    """dy = (q̇(q, v), q̈) for the state y = (q, v); quaternions follow q̇ = ½ q ⊗ (0, ω)."""
    status = accelerations(m, ws, t, y, user_force, user_motion)
    nq = m.nq
    for k in range(m.scal_q.size):
        dy[m.scal_q[k]] = ws.v[m.scal_v[k]]
    for k in range(m.quat_q.size):
        qa = m.quat_q[k]
        va = m.quat_v[k]
        for i in range(3):
            dy[qa + i] = ws.v[va + i]
        quat_derivative(ws.q[qa + 3:qa + 7], ws.v[va + 3:va + 6], dy[qa + 3:qa + 7])
    for i in range(m.nv):
        dy[nq + i] = ws.qdd[i]
    return status


@hot()
def project_state(m, y, t, ws, user_motion):
    """After a step: prescribed coordinates exactly on their laws, quaternions of unit norm."""
    for i in range(m.presc_v.size):
        prescribed_motion(m, i, t, ws.mot, user_motion)
        y[m.presc_q[i]] = ws.mot[0]
        y[m.nq + m.presc_v[i]] = ws.mot[1]
    for k in range(m.quat_q.size):
        qa = m.quat_q[k] + 3
        n = np.sqrt(y[qa] ** 2 + y[qa + 1] ** 2 + y[qa + 2] ** 2 + y[qa + 3] ** 2)
        for i in range(4):
            y[qa + i] /= n
