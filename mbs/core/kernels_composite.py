"""Numba kernel of the composite-rigid-body mass matrix for subtrees that hang from frames.

The entries of M owned by the bodies flagged in ``m.composite`` are filled from composite
inertias I_a (built bottom-up in ``ws.Ic``) instead of the body-by-body sum of
:func:`~mbs.core.kernels_assembly.assemble`: O(N·d) instead of O(N·d²), d the depth.
:func:`composite_flags` chooses those subtrees at compile time.
"""

from __future__ import annotations

import numpy as np

from ..base.jit import hot
from .kernels_scratch import S33_BC, S33_DC, S33_T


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
    sup_idx = m.sup_idx
    for a in range(m.nb - 1, -1, -1):
        flag = m.composite[a]
        if flag == 0:
            continue
        ne = m.body_ne[a]
        ev = m.body_ev[a]
        s0 = m.sup_ptr[a]
        s1 = m.sup_ptr[a + 1]
        o0 = m.own_ptr[a]
        # a's own columns are the last of its support, in the same order (ModelArrays)
        s_own = s1 - (m.own_ptr[a + 1] - o0)
        for sk in range(s_own, s1):
            k = sup_idx[sk]
            if ne > 0 and k >= ev:  # one of a's modes: J_f[:, k] selects a column of I_a
                for r in range(6 + ne):
                    F[r] = Ic[a, r, 6 + k - ev]
            else:  # a joint column: no modal rows in J_f
                j0, j1, j2 = J[a, 0, k], J[a, 1, k], J[a, 2, k]
                j3, j4, j5 = J[a, 3, k], J[a, 4, k], J[a, 5, k]
                for r in range(6 + ne):
                    F[r] = (Ic[a, r, 0] * j0 + Ic[a, r, 1] * j1 + Ic[a, r, 2] * j2
                            + Ic[a, r, 3] * j3 + Ic[a, r, 4] * j4 + Ic[a, r, 5] * j5)
            for sj in range(s0, sk + 1):  # the support above a, and a's own up to k
                j = sup_idx[sj]
                acc = (J[a, 0, j] * F[0] + J[a, 1, j] * F[1] + J[a, 2, j] * F[2]
                       + J[a, 3, j] * F[3] + J[a, 4, j] * F[4] + J[a, 5, j] * F[5])
                if ne > 0 and j >= ev:
                    acc += F[6 + j - ev]
                M[k, j] = acc
                M[j, k] = acc
        if flag == 2:
            # the subtree's share of its ancestors' block (their columns: frame rows only)
            for si in range(s0, s_own):
                i = sup_idx[si]
                for r in range(6):
                    acc = 0.0
                    for c in range(6):
                        acc += Ic[a, r, c] * J[a, c, i]
                    F[r] = acc
                for sj in range(s0, si + 1):
                    j = sup_idx[sj]
                    acc = 0.0
                    for r in range(6):
                        acc += J[a, r, j] * F[r]
                    M[j, i] += acc
                    if j != i:
                        M[i, j] += acc
        else:
            _add_composite_to_parent(m, ws, a)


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


def composite_flags(parent: np.ndarray, parent_node: np.ndarray, sup_ptr: np.ndarray,
                     own_ptr: np.ndarray, body_ne: np.ndarray) -> np.ndarray:
    """``ModelArrays.composite``: which subtrees gather their mass matrix in composite
    inertias (:func:`composite_mass_matrix`): 1, or 2 for the subtree's root, else 0.

    A subtree can when every body in it below its root hangs from its parent's frame (none
    from a node of a flexible body); it does when that costs fewer multiply-adds than the
    body-by-body sum Σ J_bᵀ·M_b·J_b (long chains: yes; a few shallow bodies: no). Otherwise its
    children's subtrees are considered in turn. Parents precede children.
    """
    nb = parent.size
    children: list[list[int]] = [[] for _ in range(nb)]
    on_node_below = np.zeros(nb, dtype=bool)
    for i in range(nb - 1, -1, -1):
        if parent[i] >= 0:
            children[parent[i]].append(i)
            if parent_node[i] >= 0 or on_node_below[i]:
                on_node_below[parent[i]] = True
    n_sup = np.diff(sup_ptr)
    n_own = np.diff(own_ptr)
    n6 = 6 + body_ne

    def subtree(r: int) -> list[int]:
        out, todo = [], [r]
        while todo:
            b = todo.pop()
            out.append(b)
            todo += children[b]
        return out

    def cheaper_gathered(r: int) -> bool:
        bodies = subtree(r)
        by_body = sum(n6[b] * 6 * n_sup[b] + 3 * n_sup[b] * (n_sup[b] + 1) for b in bodies)
        above = n_sup[r] - n_own[r]
        gathered = 36 * above + 3 * above * (above + 1) + sum(
            150 * (b != r) + n_own[b] * (n6[b] ** 2 + n6[b] * n_sup[b]) for b in bodies)
        return gathered < by_body

    flags = np.zeros(nb, dtype=np.int64)
    todo = [i for i in range(nb) if parent[i] < 0]
    while todo:
        r = todo.pop()
        if not on_node_below[r] and cheaper_gathered(r):
            for b in subtree(r):
                flags[b] = 1
            flags[r] = 2
        else:
            todo += children[r]
    return flags
