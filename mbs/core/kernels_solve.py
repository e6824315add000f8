"""Numba kernel of the dense solve of Eq. 13 for the free accelerations: M_FF·q̈_F = rhs_F.

M_FF is factored by Cholesky, after the modal coordinates of *condensed* flexible bodies have
been eliminated (``ModelArrays.cd_body``; chosen by :func:`mbs.core.compiled.compile_model`).
Such a body is a leaf of the tree (nothing hangs from it) whose modes are all free, so that
its block of M_FF is its constant modal mass ``Me`` and no other body's modes couple to it:

    M_FF = [[D, Cᵀ], [C, A]],  D = blockdiag(Me_e),  C = M[reduced, modes],

with the *reduced* coordinates ``red_v`` (the free ones that are no condensed mode). With
``Me_e = L_e·L_eᵀ`` factored once at compile time and ``L_e⁻¹`` stored (``cd_linv``), the
block elimination (Schur complement; Golub & Van Loan §4.2, the same arithmetic as a Cholesky
factorization that takes the modes first) is, per body e with ``X_e = L_e⁻¹·C_eᵀ`` (one row of
``ne`` per supporting reduced coordinate, ``cd_sup``) and ``z_e = L_e⁻¹·rhs_e``:

    (A − Σ_e X_eᵀX_e)·q̈_R = rhs_R − Σ_e X_eᵀ·z_e,     q̈_e = L_e⁻ᵀ·(z_e − X_e·q̈_R).

Its cost is ``ne²/2`` per supporting coordinate and mode block instead of the ``(nR + ne)³/6``
of a factorization that includes the modes: for a free-floating body of 32 modes, about 5 300
multiply–adds against 10 600, in dot products over contiguous rows that the compiler
vectorizes (reassociation allowed, as in :mod:`mbs.flex.kernels`). Without condensed bodies it
is the Cholesky solve of M_FF over the free coordinates.

The reduced block is factored along the tree of the coordinates when ``red_parent`` is given
(:func:`mbs.core.condensed.reduced_parents`, chosen at compile time by cost): M_FF has no entry
between two coordinates of which neither is an ancestor of the other, and its factorization
M = Lᵀ·L, taken from the leaves up, keeps that pattern (no fill-in; Featherstone (2008) §6.5,
Tables 6.3 and 6.4: the LTL factorization and its two substitutions). Its cost is Σ d²/2 over
the coordinates, d the number of a coordinate's ancestors, instead of n³/6: the same for a
chain, much less for a wide tree (a hub with many flexible branches). The condensed bodies'
Schur updates fall on pairs of a body's supports, a path of the tree, and keep the pattern.
"""

from __future__ import annotations

import numpy as np

from ..base.jit import REASSOCIATE, dot, hot


@hot(inline="always")
def solve_free(m, ws):
    """q̈_F into ``ws.qdd`` from M_FF·q̈_F = rhs_F (rhs in ``ws.rhs`` at the free indices, M in
    ``ws.M``); False if M_FF is not positive definite. Scratch: ``ws.L`` (the factor of the
    reduced block), ``ws.sn``, ``ws.cd_x`` (the rows of X_e), ``ws.cd_z`` (z_e at the modes'
    indices). Inlined into its caller, it hands :func:`condensed_cholesky_solve` the arrays
    it needs, not the model and workspace (whose hundred-odd arrays a call would copy)."""
    return condensed_cholesky_solve(m.red_v, m.red_parent, m.cd_body, m.body_ne, m.body_ev,
                                    m.cd_linv, m.cd_lptr, m.cd_xptr, m.cd_sup_ptr, m.cd_sup,
                                    ws.M, ws.rhs, ws.L, ws.sn, ws.cd_x, ws.cd_z, ws.qdd)


@hot(inline="always")
def tree_factor_solve(lam, L, y, n):
    """y ← H⁻¹·y for the n × n block H in the lower triangle of ``L``, whose entries vanish
    between coordinates of which neither is an ancestor of the other in the tree ``lam``
    (parent positions, −1 at a root; parents before children): H = Lᵀ·L factored in place,
    from the leaves up (Featherstone (2008) Table 6.3), then Lᵀ·z = y from the leaves up and
    L·x = z from the roots down (Table 6.4). False if H is not positive definite."""
    for k in range(n - 1, -1, -1):
        d = L[k, k]
        if not d > 0.0:
            return False
        d = np.sqrt(d)
        L[k, k] = d
        i = lam[k]
        while i >= 0:
            L[k, i] /= d
            i = lam[i]
        i = lam[k]
        while i >= 0:
            lki = L[k, i]
            j = i
            while j >= 0:
                L[i, j] -= lki * L[k, j]
                j = lam[j]
            i = lam[i]
    for k in range(n - 1, -1, -1):
        y[k] /= L[k, k]
        i = lam[k]
        while i >= 0:
            y[i] -= L[k, i] * y[k]
            i = lam[i]
    for k in range(n):
        s = y[k]
        i = lam[k]
        while i >= 0:
            s -= L[k, i] * y[i]
            i = lam[i]
        y[k] = s / L[k, k]
    return True


@hot(inline="always")
def cholesky_solve(L, y, n):
    """y ← H⁻¹·y for the n × n block H in the lower triangle of ``L``: H = L·Lᵀ factored in
    place (rows as contiguous dot products), then the two triangular solves. False if H is
    not positive definite."""
    for i in range(n):
        for j in range(i + 1):
            s = L[i, j] - dot(L[i], L[j], j)
            if i == j:
                if not s > 0.0:
                    return False
                L[i, i] = np.sqrt(s)
            else:
                L[i, j] = s / L[j, j]
    for i in range(n):
        y[i] = (y[i] - dot(L[i], y, i)) / L[i, i]
    for i in range(n - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, n):
            s -= L[k, i] * y[k]
        y[i] = s / L[i, i]
    return True


@hot(fastmath=REASSOCIATE)
def condensed_cholesky_solve(red, red_parent, cd_body, body_ne, body_ev, cd_linv, cd_lptr,
                             cd_xptr, cd_sup_ptr, cd_sup, M, rhs, L, y, X, z, qdd):
    """The solve of :func:`solve_free` on its arrays (``ModelArrays`` fields ``red_v``,
    ``red_parent``, ``cd_body`` … ``cd_sup``, the workspace's M, rhs, scratch and q̈): the
    reduced block factored along the tree when ``red_parent`` is not empty."""
    n = red.size
    for a in range(n):
        ia = red[a]
        y[a] = rhs[ia]
        for c in range(a + 1):
            L[a, c] = M[ia, red[c]]
    for k in range(cd_body.size):  # eliminate the modes of the condensed bodies
        b = cd_body[k]
        ne = body_ne[b]
        ev = body_ev[b]
        Li = cd_linv[cd_lptr[k]:cd_lptr[k + 1]]
        for p in range(ne):  # z_e = L_e⁻¹·rhs_e
            z[ev + p] = dot(Li[p * ne:], rhs[ev:], p + 1)
        ze = z[ev:ev + ne]
        x0 = cd_xptr[k]
        s0 = cd_sup_ptr[k]
        for s in range(s0, cd_sup_ptr[k + 1]):
            a = cd_sup[s]
            Mi = M[red[a], ev:ev + ne]  # C_e row = M[i, modes] (M symmetric)
            row = X[x0 + (s - s0) * ne:x0 + (s - s0 + 1) * ne]
            for p in range(ne):  # X_e row = L_e⁻¹·C_e row
                row[p] = dot(Li[p * ne:], Mi, p + 1)
            y[a] -= dot(row, ze, ne)
            for s2 in range(s0, s + 1):  # the Schur complement: A − X_eᵀX_e (cd_sup ascending)
                L[a, cd_sup[s2]] -= dot(row, X[x0 + (s2 - s0) * ne:], ne)
    if red_parent.size > 0:  # the reduced block along the tree, else by Cholesky
        if not tree_factor_solve(red_parent, L, y, n):
            return False
    elif not cholesky_solve(L, y, n):
        return False
    for a in range(n):
        qdd[red[a]] = y[a]
    for k in range(cd_body.size):  # back to the modes: q̈_e = L_e⁻ᵀ·(z_e − X_e·q̈_R)
        b = cd_body[k]
        ne = body_ne[b]
        ev = body_ev[b]
        Li = cd_linv[cd_lptr[k]:cd_lptr[k + 1]]
        x0 = cd_xptr[k]
        s0 = cd_sup_ptr[k]
        for s in range(s0, cd_sup_ptr[k + 1]):
            qa = y[cd_sup[s]]
            row = X[x0 + (s - s0) * ne:]
            for p in range(ne):
                z[ev + p] -= row[p] * qa
        for c in range(ne):
            qdd[ev + c] = 0.0
        for p in range(ne):
            zp = z[ev + p]
            for c in range(p + 1):
                qdd[ev + c] += Li[p * ne + c] * zp
    return True
