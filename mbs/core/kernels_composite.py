"""Numba kernel of the composite-rigid-body mass matrix for subtrees that hang from frames.

The entries of M owned by the bodies flagged in ``m.composite`` are filled from composite
inertias I_a (built bottom-up in ``ws.Ic``) instead of the body-by-body sum of
:func:`~mbs.core.kernels_assembly.assemble`: O(N·d) instead of O(N·d²), d the depth.
"""

from __future__ import annotations

from ..base.jit import hot
from .kernels_scratch import S33_BC, S33_DC, S33_T


@hot(inline="always")
def _jf(J, b, r, k, ev):
    """Entry (r, k) of the extended Jacobian J_f = [J_b; rows selecting the modes of b]."""
    if r < 6:
        return J[b, r, k]
    return 1.0 if k == ev + r - 6 else 0.0


@hot(inline="always")
def composite_mass_matrix(m, ws):
    """The entries of M owned by bodies whose subtree hangs from frames (``m.composite``),
    from composite inertias: the composite-rigid-body algorithm in this formulation.

    For such a body a, every body b below it moves as J_f,b[:, k] = Φ_ba·J_f,a[:, k] for the
    columns k of a's support, so Σ_b J_f,bᵀ·M_b·J_f,b over those columns is J_f,aᵀ·I_a·J_f,a
    with the composite inertia I_a = M_a + Σ_children Y_cᵀ·I_c[:6, :6]·Y_c, Y_c = [[1, −X_c],
    [0, C_c]] the frame-velocity map of the child's joint (docs/formulation.md, "Kinematics");
    I_a is n6 × n6 for a flexible a, and only its frame block passes up. Each body a then fills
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
                    acc += Ic[a, r, c] * _jf(J, a, c, k, ev)
                F[r] = acc
            for sj in range(s0, s1):
                j = m.sup_idx[sj]
                if j > k and _own_position(m, a, j) >= 0:
                    continue  # a pair of own columns: filled once, from the smaller
                acc = 0.0
                for r in range(n6):
                    acc += _jf(J, a, r, j, ev) * F[r]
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
    W = ws.s33[S33_BC]
    T = ws.s33[S33_T]
    DC = ws.s33[S33_DC]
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
