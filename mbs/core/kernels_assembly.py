"""Numba assembly kernel: the equations of motion M·q̈ + B = S by virtual work (Eq. 10).

M = Σ J_bᵀ M_b J_b, B = Σ J_bᵀ (M_b γ_b + h_b), S = Σ J_bᵀ f_b over the bodies, rigid and
flexible (floating frame of reference, ``mbs.flex``); the M entries of subtrees flagged as
composite come from :mod:`mbs.core.kernels_composite`. Must follow the kinematics and the
applied forces; results go into the workspace.
"""

from __future__ import annotations

from numba import types
from numba.extending import overload

from ..base.jit import hot
from ..flex.flexible import (
    add_applied_forces,
    add_modal_mass,
    flexible_body_terms,
)
from .kernels_composite import composite_mass_matrix
from .kernels_scratch import FA_A0, FA_ALPHA, FA_LIN, S6_H, S6_MG_H, S6_MJ


@hot(inline="always")
def _add_carried_load_stiffening(m, ws, b, eta, ff):
    """Add ``−Σ_j F_j·G_j·η`` to the modal rows of flexible body b (docs/formulation.md,
    "Geometric stiffening from carried loads"): the bodies hanging from node j load it with
    ``F = Σ_c m_c (g − a_c)`` (world), their weight and inertia forces from the mass-centre
    accelerations known before the solve (``γ_c`` and the prescribed ``J_c,P·q̈_P``, as for the
    body's own stiffening); ``F_j = e_xᵀ·A_bᵀ·F`` is the axial load along the beam axis x."""
    ne = m.body_ne[b]
    A, J, gam, w, qdd = ws.A, ws.J, ws.gam, ws.w, ws.qdd
    g = m.gravity
    for e in range(m.ld_ptr[b], m.ld_ptr[b + 1]):
        F0 = 0.0
        F1 = 0.0
        F2 = 0.0
        for a in range(m.ld_bptr[e], m.ld_bptr[e + 1]):
            c = m.ld_body[a]
            mc = m.mass[c]
            if mc == 0.0:
                continue
            l0, l1, l2 = gam[c, 0], gam[c, 1], gam[c, 2]
            al0, al1, al2 = gam[c, 3], gam[c, 4], gam[c, 5]
            for k in range(m.presc_v.size):
                j = m.presc_v[k]
                l0 += J[c, 0, j] * qdd[j]
                l1 += J[c, 1, j] * qdd[j]
                l2 += J[c, 2, j] * qdd[j]
                al0 += J[c, 3, j] * qdd[j]
                al1 += J[c, 4, j] * qdd[j]
                al2 += J[c, 5, j] * qdd[j]
            # mass centre: a = a_O + A_c·(α × c + ω × (ω × c)) (α, ω, c in body axes)
            c0, c1, c2 = m.ld_com[c, 0], m.ld_com[c, 1], m.ld_com[c, 2]
            o0, o1, o2 = w[c, 3], w[c, 4], w[c, 5]
            x0 = o1 * c2 - o2 * c1
            x1 = o2 * c0 - o0 * c2
            x2 = o0 * c1 - o1 * c0
            t0 = al1 * c2 - al2 * c1 + o1 * x2 - o2 * x1
            t1 = al2 * c0 - al0 * c2 + o2 * x0 - o0 * x2
            t2 = al0 * c1 - al1 * c0 + o0 * x1 - o1 * x0
            F0 += mc * (g[0] - l0 - (A[c, 0, 0] * t0 + A[c, 0, 1] * t1 + A[c, 0, 2] * t2))
            F1 += mc * (g[1] - l1 - (A[c, 1, 0] * t0 + A[c, 1, 1] * t1 + A[c, 1, 2] * t2))
            F2 += mc * (g[2] - l2 - (A[c, 2, 0] * t0 + A[c, 2, 1] * t1 + A[c, 2, 2] * t2))
        axial = A[b, 0, 0] * F0 + A[b, 1, 0] * F1 + A[b, 2, 0] * F2
        g0 = m.ld_gptr[e]
        for p in range(ne):
            acc = 0.0
            for q in range(ne):
                acc += m.ld_g[g0 + p * ne + q] * eta[q]
            ff[6 + p] -= axial * acc


@hot(inline="always")
def _assemble_flexible(m, ws, b):
    """Add flexible body b (floating frame of reference, ``mbs.flexible``) to M, B and S.

    Its velocity is w_f = [ṙ; ω; η̇] = J_f·v with J_f = [J_b; rows selecting its modes], and its
    equations M_f(η)·ẇ_f + h_f = f_f with f_f = gravity + [applied wrench; −K_e·η − D_e·η̇ −
    K_g·η]. K_g uses the frame acceleration known before the solve: velocity products γ_b,
    gravity and the accelerations of prescribed coordinates (:mod:`mbs.flex.flexible`, stiffening).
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
    gather = m.composite[b] > 0  # M from the composite inertia (composite_mass_matrix)
    # M_f without its constant block Me, which goes straight into M (unless gathered)
    flexible_body_terms(inv, ne, A, om, eta, etad, Mf, hf, ws.fw, True, True, gather)
    for r in range(n6):
        ff[r] = 0.0
    for r in range(6):
        ff[r] = ws.f[b, r]
    # frame acceleration for the stiffening: γ_b + J_b,P·q̈_P; a0 = Aᵀ(R̈ − g), α = ω̇
    fa = ws.fa  # rows FA_* (kernels_scratch)
    for r in range(3):
        lin = ws.gam[b, r] - m.gravity[r]
        ang = ws.gam[b, 3 + r]
        for a in range(m.presc_v.size):
            j = m.presc_v[a]
            lin += ws.J[b, r, j] * ws.qdd[j]
            ang += ws.J[b, 3 + r, j] * ws.qdd[j]
        fa[FA_LIN, r] = lin
        fa[FA_ALPHA, r] = ang
    for r in range(3):
        fa[FA_A0, r] = (A[0, r] * fa[FA_LIN, 0] + A[1, r] * fa[FA_LIN, 1]
                        + A[2, r] * fa[FA_LIN, 2])
    # gravity, −K_e·η − D_e·η̇ and −K_g·η
    add_applied_forces(inv, ne, A, m.gravity, fa[FA_A0], fa[FA_ALPHA], om, eta, etad, ff, ws.fw)
    if m.ld_ptr[b + 1] > m.ld_ptr[b]:
        _add_carried_load_stiffening(m, ws, b, eta, ff)
    for r in range(n6):
        acc = hf[r]
        for k in range(6):
            acc += Mf[r, k] * ws.gam[b, k]
        gf[r] = acc
    s0 = m.sup_ptr[b]
    s1 = m.sup_ptr[b + 1]
    sup_idx, J, M = m.sup_idx, ws.J, ws.M
    if gather:
        for r in range(n6):
            for c in range(n6):
                ws.Ic[b, r, c] = Mf[r, c]
    # The body's own modes are the last ne of its supporting coordinates (ev … ev+ne−1, made
    # after every other coordinate it depends on); J_f selects them, so their blocks of M are
    # copies of M_f's and only the other supports go through J_b.
    s1j = s1 - ne
    if not gather:
        add_modal_mass(inv, ne, M, ev)  # M_ηη
    mj = ws.Fc  # the column M_f·J_f[:, i]
    for a in range(s0, s1j):
        i = sup_idx[a]
        if not gather:
            j0, j1, j2 = J[b, 0, i], J[b, 1, i], J[b, 2, i]
            j3, j4, j5 = J[b, 3, i], J[b, 4, i], J[b, 5, i]
            for r in range(n6):
                mj[r] = (Mf[r, 0] * j0 + Mf[r, 1] * j1 + Mf[r, 2] * j2 + Mf[r, 3] * j3
                         + Mf[r, 4] * j4 + Mf[r, 5] * j5)
            for bb in range(s0, a + 1):
                j = sup_idx[bb]
                acc = (J[b, 0, j] * mj[0] + J[b, 1, j] * mj[1] + J[b, 2, j] * mj[2]
                       + J[b, 3, j] * mj[3] + J[b, 4, j] * mj[4] + J[b, 5, j] * mj[5])
                M[j, i] += acc
                if j != i:
                    M[i, j] += acc
            for p in range(ne):  # M_ηi and M_iη
                M[ev + p, i] += mj[6 + p]
                M[i, ev + p] += mj[6 + p]
        accb = 0.0
        accs = 0.0
        for r in range(6):
            accb += J[b, r, i] * gf[r]
            accs += J[b, r, i] * ff[r]
        ws.B[i] += accb
        ws.S[i] += accs
    for p in range(ne):
        ws.B[ev + p] += gf[6 + p]
        ws.S[ev + p] += ff[6 + p]


def _flexible_body(m, ws, b):
    """Flexible body b into M, B and S (:func:`_assemble_flexible`); in the kernels, compiled
    to nothing for a rigid model (its ``m.flexible`` is None), so that numba compiles the
    flexible-body kernels only for models that have flexible bodies."""
    _assemble_flexible(m, ws, b)


@overload(_flexible_body, inline="always", jit_options={"_nrt": False})
def _flexible_body_kernel(m, ws, b):
    if isinstance(m.types[m.fields.index("flexible")], types.NoneType):
        return lambda m, ws, b: None
    return lambda m, ws, b: _assemble_flexible(m, ws, b)


@hot(inline="always")
def assemble(m, ws):
    """M = Σ J_bᵀ M_b J_b, B = Σ J_bᵀ (M_b γ_b + h_b), S += Σ J_bᵀ f_b (virtual work).

    Rigid body (frame origin O, mass centre c, inertia J_O about O, body axes):
    M_b = [[m·I, −m·A·c̃], [m·c̃·Aᵀ, J_O]], h_b = [m·A·(ω×(ω×c)), ω×(J_O·ω)].
    Subtrees flagged in ``m.composite`` get their M entries from composite inertias instead
    (:func:`~mbs.core.kernels_composite.composite_mass_matrix`); B and S are summed body by
    body for all. A joint's ``armature`` adds to the diagonal.
    """
    nv = m.nv
    sup_ptr, sup_idx, masses, inertia_o, com = m.sup_ptr, m.sup_idx, m.mass, m.inertia_o, m.com
    J, A, w, gam, f, M, B, S = ws.J, ws.A, ws.w, ws.gam, ws.f, ws.M, ws.B, ws.S
    Mb = ws.Mb
    s6 = ws.s6  # the body's wrenches, rows S6_* (kernels_scratch)
    for i in range(nv):
        B[i] = 0.0
        for j in range(nv):
            M[i, j] = 0.0
    for b in range(m.nb):
        s0 = sup_ptr[b]
        s1 = sup_ptr[b + 1]
        mass = masses[b]
        if m.body_ne[b] > 0:
            _flexible_body(m, ws, b)
            continue
        gather = m.composite[b] > 0  # M from the composite inertia (composite_mass_matrix)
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
                s6[S6_H, i] = mass * (A[b, i, 0] * y0 + A[b, i, 1] * y1 + A[b, i, 2] * y2)
            # ω × (J_O·ω)
            h0 = inertia_o[b, 0, 0] * o0 + inertia_o[b, 0, 1] * o1 + inertia_o[b, 0, 2] * o2
            h1 = inertia_o[b, 1, 0] * o0 + inertia_o[b, 1, 1] * o1 + inertia_o[b, 1, 2] * o2
            h2 = inertia_o[b, 2, 0] * o0 + inertia_o[b, 2, 1] * o1 + inertia_o[b, 2, 2] * o2
            s6[S6_H, 3] = o1 * h2 - o2 * h1
            s6[S6_H, 4] = o2 * h0 - o0 * h2
            s6[S6_H, 5] = o0 * h1 - o1 * h0
            for r in range(6):
                acc = s6[S6_H, r]
                for k in range(6):
                    acc += Mb[r, k] * gam[b, k]
                s6[S6_MG_H, r] = acc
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
                        s6[S6_MJ, r] = acc
                    for bb in range(s0, a + 1):
                        j = sup_idx[bb]
                        acc = 0.0
                        for r in range(6):
                            acc += J[b, r, j] * s6[S6_MJ, r]
                        M[j, i] += acc
                        if j != i:
                            M[i, j] += acc
                acc = 0.0
                for r in range(6):
                    acc += J[b, r, i] * s6[S6_MG_H, r]
                B[i] += acc
        for a in range(s0, s1):
            i = sup_idx[a]
            acc = 0.0
            for r in range(6):
                acc += J[b, r, i] * f[b, r]
            S[i] += acc
    composite_mass_matrix(m, ws)
    for i in range(nv):  # rotor inertias on the joints' coordinates (armature)
        M[i, i] += m.armature[i]
