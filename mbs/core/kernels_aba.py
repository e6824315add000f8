"""Numba kernels of the articulated-body algorithm: O(N) forward dynamics of rigid trees.

Featherstone, *Rigid Body Dynamics Algorithms* (2008), Table 7.1 (the three passes), with the
hybrid-dynamics extension of Section 9.2 for the prescribed coordinates of Eq. 13: their q̈ is
known from their laws, their generalized force (the reaction) comes out. The plain-numpy twin is
:mod:`mbs.core.reference_aba`; the dense path it replaces is :func:`mbs.core.kernels.accelerations`
(docs/formulation.md, "Articulated-body algorithm").

Conventions: spatial vectors in the body's own axes at its frame origin, motion m = [ω; v],
force f = [n; f] (Featherstone's order). A child c of parent p sits at ρ (parent axes) with the
rotation E = (A_pm·R)ᵀ (parent → child axes, ``ws.Cp``), so that ᶜX_p = [[E, 0], [−E·ρ̃, E]].
Joint motion subspaces in child axes: revolute S = [a; 0], prismatic S = [0; a] (a the axis,
the same in marker and child axes), free S = [[0, 1], [Rᵀ, 0]] for the engine's free-joint
velocity (ḋ in marker axes, ω_rel in child axes), orthogonal, with the velocity product
c_J = Ṡ·q̇ = [0; −ω_rel × Rᵀ·ḋ]. Rigid bodies only: a model with flexible bodies stays on the
dense path (:func:`mbs.core.compiled.compile_model`).
"""

from __future__ import annotations

import numpy as np

from ..base.codes import FREE, OK, PRISMATIC, REVOLUTE, SINGULAR_MASS
from ..base.jit import hot
from .kernels_forces import applied_forces
from .kernels_kinematics import joint_rotation
from .kernels_scratch import AB_AP, AB_F, AB_PA, S33_R


@hot(inline="always")
def _transform_inertia_to_parent(ws, b, p, Ia):
    """I_p += ᶜX_pᵀ·Ia·ᶜX_p for the 6 × 6 symmetric Ia of body b: with the blocks
    [[A, B], [Bᵀ, C]] rotated to the parent's axes (A' = Eᵀ·A·E, …) and shifted by ρ,
    A_p += A' + ρ̃·B'ᵀ − B'·ρ̃ − ρ̃·C'·ρ̃, B_p += B' + ρ̃·C', C_p += C' (the transform of a
    spatial inertia, Featherstone 2008, ch. 2)."""
    E = ws.Cp[b]
    T = ws.ab_t66  # rows 0–2: A·E, B·E; rows 3–5: C·E (column blocks 0–2, 3–5)
    R = ws.ab_r66  # the rotated blocks A', B' (rows 0–2) and C' (rows 3–5, columns 3–5)
    for i in range(3):
        for j in range(3):
            a = 0.0
            bb = 0.0
            c = 0.0
            for k in range(3):
                a += Ia[i, k] * E[k, j]
                bb += Ia[i, 3 + k] * E[k, j]
                c += Ia[3 + i, 3 + k] * E[k, j]
            T[i, j] = a
            T[i, 3 + j] = bb
            T[3 + i, 3 + j] = c
    for i in range(3):
        for j in range(3):
            a = 0.0
            bb = 0.0
            c = 0.0
            for k in range(3):
                a += E[k, i] * T[k, j]
                bb += E[k, i] * T[k, 3 + j]
                c += E[k, i] * T[3 + k, 3 + j]
            R[i, j] = a
            R[i, 3 + j] = bb
            R[3 + i, 3 + j] = c
    r0, r1, r2 = ws.ab_rho[b, 0], ws.ab_rho[b, 1], ws.ab_rho[b, 2]
    Ip = ws.ab_I[p]
    # ρ̃·C' (rows of ρ̃: [0, −r2, r1], [r2, 0, −r0], [−r1, r0, 0]) into T[3:, :3]
    for j in range(3):
        c0, c1, c2 = R[3, 3 + j], R[4, 3 + j], R[5, 3 + j]
        T[3, j] = r1 * c2 - r2 * c1
        T[4, j] = r2 * c0 - r0 * c2
        T[5, j] = r0 * c1 - r1 * c0
    # W = B' + ρ̃·C', the parent's coupling block, into T[:3, :3]
    for i in range(3):
        for j in range(3):
            T[i, j] = R[i, 3 + j] + T[3 + i, j]
    # A' + ρ̃·B'ᵀ − B'·ρ̃ − ρ̃·C'·ρ̃ = A' − W·ρ̃ − (W·ρ̃)ᵀ + ρ̃·C'·ρ̃ (C' symmetric); row i of
    # W·ρ̃ is w_i × ρ, kept transposed in R[3 + j, i] (R's columns 0–2 below row 3 are free)
    for i in range(3):
        w0, w1, w2 = T[i, 0], T[i, 1], T[i, 2]
        R[3, i] = w1 * r2 - w2 * r1
        R[4, i] = w2 * r0 - w0 * r2
        R[5, i] = w0 * r1 - w1 * r0
    for i in range(3):
        # row i of ρ̃·C'·ρ̃ = (row i of ρ̃·C') × ρ
        x0, x1, x2 = T[3 + i, 0], T[3 + i, 1], T[3 + i, 2]
        Ip[i, 0] += R[i, 0] - R[3, i] - R[3 + i, 0] + x1 * r2 - x2 * r1
        Ip[i, 1] += R[i, 1] - R[4, i] - R[3 + i, 1] + x2 * r0 - x0 * r2
        Ip[i, 2] += R[i, 2] - R[5, i] - R[3 + i, 2] + x0 * r1 - x1 * r0
    for i in range(3):
        for j in range(3):
            Ip[i, 3 + j] += T[i, j]
            Ip[3 + j, i] += T[i, j]
            Ip[3 + i, 3 + j] += R[3 + i, 3 + j]


@hot(inline="always")
def _force_to_parent(ws, b, p, f):
    """f_p += ᶜX_pᵀ·f: n_p = Eᵀ·n + ρ × (Eᵀ·f), f_p = Eᵀ·f (Featherstone 2008, ch. 2)."""
    E = ws.Cp[b]
    n0 = E[0, 0] * f[0] + E[1, 0] * f[1] + E[2, 0] * f[2]
    n1 = E[0, 1] * f[0] + E[1, 1] * f[1] + E[2, 1] * f[2]
    n2 = E[0, 2] * f[0] + E[1, 2] * f[1] + E[2, 2] * f[2]
    g0 = E[0, 0] * f[3] + E[1, 0] * f[4] + E[2, 0] * f[5]
    g1 = E[0, 1] * f[3] + E[1, 1] * f[4] + E[2, 1] * f[5]
    g2 = E[0, 2] * f[3] + E[1, 2] * f[4] + E[2, 2] * f[5]
    r0, r1, r2 = ws.ab_rho[b, 0], ws.ab_rho[b, 1], ws.ab_rho[b, 2]
    pp = ws.ab_p[p]
    pp[0] += n0 + r1 * g2 - r2 * g1
    pp[1] += n1 + r2 * g0 - r0 * g2
    pp[2] += n2 + r0 * g1 - r1 * g0
    pp[3] += g0
    pp[4] += g1
    pp[5] += g2


@hot(inline="always")
def _rt_times(m, ws, b, x0, x1, x2):
    """Rᵀ·x for the joint rotation R of body b, from E = Rᵀ·A_pmᵀ: Rᵀ·x = E·(A_pm·x)."""
    Am = m.mrot[b]
    E = ws.Cp[b]
    y0 = Am[0, 0] * x0 + Am[0, 1] * x1 + Am[0, 2] * x2
    y1 = Am[1, 0] * x0 + Am[1, 1] * x1 + Am[1, 2] * x2
    y2 = Am[2, 0] * x0 + Am[2, 1] * x1 + Am[2, 2] * x2
    return (E[0, 0] * y0 + E[0, 1] * y1 + E[0, 2] * y2,
            E[1, 0] * y0 + E[1, 1] * y1 + E[1, 2] * y2,
            E[2, 0] * y0 + E[2, 1] * y1 + E[2, 2] * y2)


@hot(inline="always")
def _r_times(m, ws, b, x0, x1, x2):
    """R·x for the joint rotation R of body b: R·x = A_pmᵀ·(Eᵀ·x)."""
    Am = m.mrot[b]
    E = ws.Cp[b]
    y0 = E[0, 0] * x0 + E[1, 0] * x1 + E[2, 0] * x2
    y1 = E[0, 1] * x0 + E[1, 1] * x1 + E[2, 1] * x2
    y2 = E[0, 2] * x0 + E[1, 2] * x1 + E[2, 2] * x2
    return (Am[0, 0] * y0 + Am[1, 0] * y1 + Am[2, 0] * y2,
            Am[0, 1] * y0 + Am[1, 1] * y1 + Am[2, 1] * y2,
            Am[0, 2] * y0 + Am[1, 2] * y1 + Am[2, 2] * y2)


@hot(inline="always")
def tree_kinematics(m, ws, q, v):
    """Pass 1 of Featherstone (2008) Table 7.1, root to leaves, O(N) and without Jacobians.

    Per body b (parent p): E = (A_pm·R)ᵀ (``ws.Cp``), ρ = u + A_pm·d (``ws.ab_rho``); the
    engine's pose A_b = A_p·Eᵀ, r_b = r_p + A_p·ρ and velocity w_b = [A_b·v_b; ω_b] (``ws.A``,
    ``ws.r``, ``ws.w``, what :func:`~mbs.core.kernels_forces.applied_forces` reads); the
    spatial velocity v_b = ᵇX_p·v_p + S·q̇ (``ws.ab_v``), the velocity product
    c_b = c_J + v_b × S·q̇ (``ws.ab_c``), the body's spatial inertia Iᴬ_b = [[J_O, m·c̃],
    [m·c̃ᵀ, m·1]] and its bias force pᴬ_b = v_b ×* Iᴬ_b·v_b (``ws.ab_I``, ``ws.ab_p``; the
    applied forces are subtracted in pass 2).
    """
    R = ws.s33[S33_R]
    A, r, w = ws.A, ws.r, ws.w
    for b in range(m.nb):
        p = m.parent[b]
        jt = m.jtype[b]
        qa = m.qadr[b]
        va = m.vadr[b]
        E = ws.Cp[b]
        Am = m.mrot[b]
        joint_rotation(m, b, q, R)
        d0 = 0.0
        d1 = 0.0
        d2 = 0.0
        if jt == PRISMATIC:
            d0, d1, d2 = m.axis[b, 0] * q[qa], m.axis[b, 1] * q[qa], m.axis[b, 2] * q[qa]
        elif jt == FREE:
            d0, d1, d2 = q[qa], q[qa + 1], q[qa + 2]
        for i in range(3):
            ws.ab_rho[b, i] = (m.offset[b, i] + Am[i, 0] * d0 + Am[i, 1] * d1
                               + Am[i, 2] * d2)
            for j in range(3):  # E = (A_pm·R)ᵀ
                E[j, i] = Am[i, 0] * R[0, j] + Am[i, 1] * R[1, j] + Am[i, 2] * R[2, j]
        for i in range(3):
            for j in range(3):  # A_b = A_p·Eᵀ
                A[b, i, j] = A[p, i, 0] * E[j, 0] + A[p, i, 1] * E[j, 1] + A[p, i, 2] * E[j, 2]
        rho0, rho1, rho2 = ws.ab_rho[b, 0], ws.ab_rho[b, 1], ws.ab_rho[b, 2]
        for i in range(3):
            r[b, i] = r[p, i] + A[p, i, 0] * rho0 + A[p, i, 1] * rho1 + A[p, i, 2] * rho2
        # v_b = ᵇX_p·v_p + v_J: ω = E·ω_p + ω_J, v = E·(v_p + ω_p × ρ) + v_J
        vp = ws.ab_v[p]
        wp0, wp1, wp2 = vp[0], vp[1], vp[2]
        l0 = vp[3] + wp1 * rho2 - wp2 * rho1
        l1 = vp[4] + wp2 * rho0 - wp0 * rho2
        l2 = vp[5] + wp0 * rho1 - wp1 * rho0
        # the joint's relative velocity v_J = S·q̇ (child axes)
        j0 = 0.0
        j1 = 0.0
        j2 = 0.0
        j3 = 0.0
        j4 = 0.0
        j5 = 0.0
        if jt == REVOLUTE:
            j0, j1, j2 = m.axis[b, 0] * v[va], m.axis[b, 1] * v[va], m.axis[b, 2] * v[va]
        elif jt == PRISMATIC:
            j3, j4, j5 = m.axis[b, 0] * v[va], m.axis[b, 1] * v[va], m.axis[b, 2] * v[va]
        elif jt == FREE:
            j0, j1, j2 = v[va + 3], v[va + 4], v[va + 5]
            j3, j4, j5 = _rt_times(m, ws, b, v[va], v[va + 1], v[va + 2])
        vb = ws.ab_v[b]
        for i in range(3):
            vb[i] = E[i, 0] * wp0 + E[i, 1] * wp1 + E[i, 2] * wp2
            vb[3 + i] = E[i, 0] * l0 + E[i, 1] * l1 + E[i, 2] * l2
        vb[0] += j0
        vb[1] += j1
        vb[2] += j2
        vb[3] += j3
        vb[4] += j4
        vb[5] += j5
        o0, o1, o2 = vb[0], vb[1], vb[2]
        u0, u1, u2 = vb[3], vb[4], vb[5]
        for i in range(3):
            w[b, i] = A[b, i, 0] * u0 + A[b, i, 1] * u1 + A[b, i, 2] * u2
            w[b, 3 + i] = vb[i]
        # c = c_J + v_b × v_J (Featherstone 2008, Table 7.1)
        cb = ws.ab_c[b]
        cb[0] = o1 * j2 - o2 * j1
        cb[1] = o2 * j0 - o0 * j2
        cb[2] = o0 * j1 - o1 * j0
        cb[3] = o1 * j5 - o2 * j4 + u1 * j2 - u2 * j1
        cb[4] = o2 * j3 - o0 * j5 + u2 * j0 - u0 * j2
        cb[5] = o0 * j4 - o1 * j3 + u0 * j1 - u1 * j0
        if jt == FREE:  # c_J = −ω_rel × Rᵀ·ḋ
            cb[3] -= j1 * j5 - j2 * j4
            cb[4] -= j2 * j3 - j0 * j5
            cb[5] -= j0 * j4 - j1 * j3
        # Iᴬ_b = the body's spatial inertia at its origin: [[J_O, m·c̃], [m·c̃ᵀ, m·1]]
        I = ws.ab_I[b]
        mass = m.mass[b]
        h0, h1, h2 = mass * m.com[b, 0], mass * m.com[b, 1], mass * m.com[b, 2]
        for i in range(3):
            for j in range(3):
                I[i, j] = m.inertia_o[b, i, j]
                I[3 + i, 3 + j] = mass if i == j else 0.0
        I[0, 3] = 0.0
        I[0, 4] = -h2
        I[0, 5] = h1
        I[1, 3] = h2
        I[1, 4] = 0.0
        I[1, 5] = -h0
        I[2, 3] = -h1
        I[2, 4] = h0
        I[2, 5] = 0.0
        for i in range(3):
            for j in range(3):
                I[3 + j, i] = I[i, 3 + j]
        # pᴬ_b = v ×* (I·v): with I·v = [k; g], [ω × k + v × g; ω × g]
        k0 = I[0, 0] * o0 + I[0, 1] * o1 + I[0, 2] * o2 + h1 * u2 - h2 * u1
        k1 = I[1, 0] * o0 + I[1, 1] * o1 + I[1, 2] * o2 + h2 * u0 - h0 * u2
        k2 = I[2, 0] * o0 + I[2, 1] * o1 + I[2, 2] * o2 + h0 * u1 - h1 * u0
        g0 = mass * u0 + h2 * o1 - h1 * o2  # m·v + ω × h
        g1 = mass * u1 + h0 * o2 - h2 * o0
        g2 = mass * u2 + h1 * o0 - h0 * o1
        pb = ws.ab_p[b]
        pb[0] = o1 * k2 - o2 * k1 + u1 * g2 - u2 * g1
        pb[1] = o2 * k0 - o0 * k2 + u2 * g0 - u0 * g2
        pb[2] = o0 * k1 - o1 * k0 + u0 * g1 - u1 * g0
        pb[3] = o1 * g2 - o2 * g1
        pb[4] = o2 * g0 - o0 * g2
        pb[5] = o0 * g1 - o1 * g0


@hot(inline="always")
def _cholesky6(I, L):
    """L·Lᵀ = I for a 6 × 6 symmetric I (lower triangle of L); False if I is not positive
    definite."""
    for i in range(6):
        for j in range(i + 1):
            s = I[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            if i == j:
                if not s > 0.0:
                    return False
                L[i, i] = np.sqrt(s)
            else:
                L[i, j] = s / L[j, j]
    return True


@hot(inline="always")
def _cholesky6_solve(L, x):
    """x ← (L·Lᵀ)⁻¹·x in place."""
    for i in range(6):
        s = x[i]
        for k in range(i):
            s -= L[i, k] * x[k]
        x[i] = s / L[i, i]
    for i in range(5, -1, -1):
        s = x[i]
        for k in range(i + 1, 6):
            s -= L[k, i] * x[k]
        x[i] = s / L[i, i]


@hot(inline="always")
def _articulated_inertias(m, ws):
    """Pass 2 of Featherstone (2008) Table 7.1 with Section 9.2's known-acceleration joints,
    leaves to root: pᴬ_b −= f_ext,b; a free scalar joint (axis column S) gives U = Iᴬ·S,
    D = Sᵀ·U + armature, u = τ − Sᵀ·pᴬ and passes Iᵃ = Iᴬ − U·Uᵀ/D,
    pᵃ = pᴬ + Iᵃ·c + U·u/D; a prescribed or fixed joint passes Iᵃ = Iᴬ, pᵃ = pᴬ + Iᴬ·(c + S·q̈);
    a free (6-coordinate) joint, S orthogonal, passes Iᵃ = 0, pᵃ = S·τ and keeps the Cholesky
    factor of Iᴬ. The parent gets ᵇX_pᵀ·Iᵃ·ᵇX_p and ᵇX_pᵀ·pᵃ. Returns False when a pivot D
    (or Iᴬ of a free joint) is not positive."""
    A, f = ws.A, ws.f
    pa = ws.ab_s6[AB_PA]
    for b in range(m.nb - 1, -1, -1):
        p = m.parent[b]
        jt = m.jtype[b]
        va = m.vadr[b]
        I = ws.ab_I[b]
        pb = ws.ab_p[b]
        cb = ws.ab_c[b]
        # the applied wrench [T (body); F (world)] → [n; f] in body axes
        F0, F1, F2 = f[b, 0], f[b, 1], f[b, 2]
        pb[0] -= f[b, 3]
        pb[1] -= f[b, 4]
        pb[2] -= f[b, 5]
        pb[3] -= A[b, 0, 0] * F0 + A[b, 1, 0] * F1 + A[b, 2, 0] * F2
        pb[4] -= A[b, 0, 1] * F0 + A[b, 1, 1] * F1 + A[b, 2, 1] * F2
        pb[5] -= A[b, 0, 2] * F0 + A[b, 1, 2] * F1 + A[b, 2, 2] * F2
        if jt == FREE:
            if not _cholesky6(I, ws.ab_L[b]):
                return False
            if p >= 0:
                # pᵃ = S·τ = [τ_ω; Rᵀ·τ_d]
                pa[0], pa[1], pa[2] = ws.S[va + 3], ws.S[va + 4], ws.S[va + 5]
                pa[3], pa[4], pa[5] = _rt_times(m, ws, b, ws.S[va], ws.S[va + 1],
                                                ws.S[va + 2])
                _force_to_parent(ws, b, p, pa)
            continue
        scalar_free = (jt == REVOLUTE or jt == PRISMATIC) and m.presc_slot[va] < 0
        if scalar_free:
            a0, a1, a2 = m.axis[b, 0], m.axis[b, 1], m.axis[b, 2]
            col = 0 if jt == REVOLUTE else 3  # S = [a; 0] or [0; a]
            U = ws.ab_U[b]
            for i in range(6):
                U[i] = I[i, col] * a0 + I[i, col + 1] * a1 + I[i, col + 2] * a2
            D = U[col] * a0 + U[col + 1] * a1 + U[col + 2] * a2 + m.armature[va]
            if not D > 0.0:
                return False
            Dinv = 1.0 / D
            u = ws.S[va] - (pb[col] * a0 + pb[col + 1] * a1 + pb[col + 2] * a2)
            ws.ab_D[b] = Dinv
            ws.ab_u[b] = u
            if p < 0:
                continue
            # Iᵃ = Iᴬ − U·Uᵀ/D in place (Iᴬ_b is not needed again), pᵃ = pᴬ + Iᵃ·c + U·u/D
            for i in range(6):
                ui = U[i] * Dinv
                for j in range(6):
                    I[i, j] -= ui * U[j]
            for i in range(6):
                acc = pb[i] + U[i] * u * Dinv
                for j in range(6):
                    acc += I[i, j] * cb[j]
                pa[i] = acc
        else:
            if p < 0:
                continue
            # a prescribed (known q̈) or fixed joint: pᵃ = pᴬ + Iᴬ·(c + S·q̈)
            c0, c1, c2, c3, c4, c5 = cb[0], cb[1], cb[2], cb[3], cb[4], cb[5]
            if jt == REVOLUTE:
                qdd = ws.qdd[va]
                c0 += m.axis[b, 0] * qdd
                c1 += m.axis[b, 1] * qdd
                c2 += m.axis[b, 2] * qdd
            elif jt == PRISMATIC:
                qdd = ws.qdd[va]
                c3 += m.axis[b, 0] * qdd
                c4 += m.axis[b, 1] * qdd
                c5 += m.axis[b, 2] * qdd
            for i in range(6):
                pa[i] = (pb[i] + I[i, 0] * c0 + I[i, 1] * c1 + I[i, 2] * c2 + I[i, 3] * c3
                         + I[i, 4] * c4 + I[i, 5] * c5)
        _transform_inertia_to_parent(ws, b, p, I)
        _force_to_parent(ws, b, p, pa)
    return True


@hot(inline="always")
def _accelerations_pass(m, ws):
    """Pass 3 of Featherstone (2008) Table 7.1, root to leaves: a' = ᵇX_p·a_p + c; a free
    scalar joint's q̈ = (u − Uᵀ·a')/D; a = a' + S·q̈. A free (6-coordinate) joint's
    a = Iᴬ⁻¹·(S·τ − pᴬ) and q̈ = Sᵀ·(a − a'). A prescribed joint's reaction (Section 9.2):
    Sᵀ·(Iᴬ·a + pᴬ) + armature·q̈ − τ, the generalized force beyond the applied one."""
    ap = ws.ab_s6[AB_AP]
    x = ws.ab_s6[AB_F]
    for b in range(m.nb):
        p = m.parent[b]
        jt = m.jtype[b]
        va = m.vadr[b]
        E = ws.Cp[b]
        aP = ws.ab_a[p]
        r0, r1, r2 = ws.ab_rho[b, 0], ws.ab_rho[b, 1], ws.ab_rho[b, 2]
        al0, al1, al2 = aP[0], aP[1], aP[2]
        l0 = aP[3] + al1 * r2 - al2 * r1
        l1 = aP[4] + al2 * r0 - al0 * r2
        l2 = aP[5] + al0 * r1 - al1 * r0
        cb = ws.ab_c[b]
        for i in range(3):
            ap[i] = E[i, 0] * al0 + E[i, 1] * al1 + E[i, 2] * al2 + cb[i]
            ap[3 + i] = E[i, 0] * l0 + E[i, 1] * l1 + E[i, 2] * l2 + cb[3 + i]
        ab = ws.ab_a[b]
        for i in range(6):
            ab[i] = ap[i]
        if jt == FREE:
            S = ws.S
            x[0], x[1], x[2] = S[va + 3], S[va + 4], S[va + 5]
            x[3], x[4], x[5] = _rt_times(m, ws, b, S[va], S[va + 1], S[va + 2])
            pb = ws.ab_p[b]
            for i in range(6):
                x[i] -= pb[i]
            _cholesky6_solve(ws.ab_L[b], x)
            for i in range(6):
                ab[i] = x[i]
            # q̈ = Sᵀ·(a − a') = [R·(a − a')_lin; (a − a')_ang]
            t0, t1, t2 = _r_times(m, ws, b, x[3] - ap[3], x[4] - ap[4], x[5] - ap[5])
            ws.qdd[va] = t0
            ws.qdd[va + 1] = t1
            ws.qdd[va + 2] = t2
            ws.qdd[va + 3] = x[0] - ap[0]
            ws.qdd[va + 4] = x[1] - ap[1]
            ws.qdd[va + 5] = x[2] - ap[2]
            continue
        if jt != REVOLUTE and jt != PRISMATIC:
            continue
        col = 0 if jt == REVOLUTE else 3
        a0, a1, a2 = m.axis[b, 0], m.axis[b, 1], m.axis[b, 2]
        slot = m.presc_slot[va]
        if slot < 0:
            U = ws.ab_U[b]
            ua = 0.0
            for i in range(6):
                ua += U[i] * ap[i]
            qdd = (ws.ab_u[b] - ua) * ws.ab_D[b]
            ws.qdd[va] = qdd
        else:
            qdd = ws.qdd[va]
        ab[col] += a0 * qdd
        ab[col + 1] += a1 * qdd
        ab[col + 2] += a2 * qdd
        if slot >= 0:
            # the force across the joint Iᴬ·a + pᴬ, projected on S
            I = ws.ab_I[b]
            pb = ws.ab_p[b]
            tau = m.armature[va] * qdd - ws.S[va]
            for k in range(3):
                acc = pb[col + k]
                for j in range(6):
                    acc += I[col + k, j] * ab[j]
                tau += m.axis[b, k] * acc
            ws.reaction[slot] = tau


@hot()
def articulated_body_accelerations(m, ws, t, user_force):
    """q̈ of the free coordinates and the reactions of the prescribed ones (Eq. 13) by the
    articulated-body algorithm, O(N): the state in ``ws.q``, ``ws.v`` and the prescribed q̈ in
    ``ws.qdd`` already on their laws (:func:`mbs.core.kernels.accelerations`). Results into
    ``ws.qdd`` and ``ws.reaction``; returns ``OK`` or ``SINGULAR_MASS`` (a pivot D ≤ 0).
    The applied forces are those of the dense path (:func:`applied_forces`, then the user's
    generalized forces into ``ws.S``)."""
    tree_kinematics(m, ws, ws.q, ws.v)
    applied_forces(m, ws, ws.q, ws.v)
    if m.n_user_force > 0:
        user_force(t, ws.q, ws.v, ws.S)
    if not _articulated_inertias(m, ws):
        return SINGULAR_MASS
    _accelerations_pass(m, ws)
    return OK
