"""Compile-time side of the dense solve: which flexible bodies have their modes eliminated
before the factorization of M_FF, whether the rest is factored along the tree, and the arrays
the kernel needs (``ModelArrays.red_v`` … ``red_parent``; the kernel and its equations:
:mod:`mbs.core.kernels_solve`).
"""

from __future__ import annotations

import numpy as np


def condensed_bodies(parent: np.ndarray, body_ne: np.ndarray, body_ev: np.ndarray,
                     presc_v: np.ndarray) -> list[int]:
    """The flexible bodies whose block of M_FF is their constant modal mass: leaves of the
    tree (no body's parent) whose modes are all free."""
    prescribed = {int(i) for i in presc_v}
    children = {int(p) for p in parent}
    return [b for b in range(body_ne.size) if body_ne[b] > 0 and b not in children
            and not prescribed & set(range(int(body_ev[b]), int(body_ev[b] + body_ne[b])))]


#: ``solver="auto"`` factors along the tree when that costs less than this share of the
#: Cholesky's multiply–adds (the tree's loops go through a parent array, the Cholesky's run
#: over contiguous rows).
TREE_SHARE = 0.5


def reduced_parents(red_v: np.ndarray, sup_ptr: np.ndarray, sup_idx: np.ndarray) -> np.ndarray:
    """For each coordinate of ``red_v``, the position in ``red_v`` of its nearest ancestor
    among them, or −1: the tree of the coordinates, in which a coordinate's parent is the one
    before it in the support of its body (a body's support is its parent's followed by its own,
    so that every body's support is a path from the root of this tree), with the coordinates
    not in ``red_v`` passed over. M_FF has no entry between two coordinates of which neither
    is an ancestor of the other (branch-induced sparsity, Featherstone (2008) §6.5)."""
    up: dict[int, int] = {}
    for b in range(sup_ptr.size - 1):
        path = sup_idx[sup_ptr[b]:sup_ptr[b + 1]]
        for k in range(path.size):
            up[int(path[k])] = int(path[k - 1]) if k > 0 else -1
    position = {int(i): a for a, i in enumerate(red_v)}
    out = np.empty(red_v.size, dtype=np.int64)
    for a, i in enumerate(red_v):
        j = up[int(i)]
        while j >= 0 and j not in position:
            j = up[j]
        out[a] = position[j] if j >= 0 else -1
    return out


def tree_factor_cost(red_parent: np.ndarray) -> int:
    """Multiply–adds of the factorization along the tree: Σ d·(d + 1)/2 over the coordinates,
    d the number of its ancestors (the dense Cholesky: about n³/6)."""
    depth = np.zeros(red_parent.size, dtype=np.int64)
    for a in range(red_parent.size):  # parents come first
        if red_parent[a] >= 0:
            depth[a] = depth[red_parent[a]] + 1
    return int((depth * (depth + 1) // 2).sum())


def condensed_solve_arrays(condense: bool, tree: bool | None, parent: np.ndarray,
                           body_ne: np.ndarray, body_ev: np.ndarray, free_v: np.ndarray,
                           presc_v: np.ndarray, sup_ptr: np.ndarray, sup_idx: np.ndarray,
                           flex: list) -> dict[str, np.ndarray]:
    """The arrays of the dense solve that, with ``condense``, eliminates the modes of the
    :func:`condensed_bodies` first (``flex``: each body's
    :class:`~mbs.flex.flexible.FlexibleBodyData` or None): their modal masses factored,
    ``Me = L·Lᵀ``, and ``L⁻¹`` stored. A body whose ``Me`` is not positive definite is left
    in the full factorization, which reports the singular mass matrix. Without ``condense``
    (or such bodies) the arrays describe the plain Cholesky solve of all of M_FF. The rest
    is factored along the tree (``red_parent``, :func:`reduced_parents`) when ``tree`` is
    True, or when it is None and that costs less than :data:`TREE_SHARE` of the Cholesky
    (:func:`tree_factor_cost`); ``red_parent`` is empty otherwise."""
    kept, linv = [], []
    for b in condensed_bodies(parent, body_ne, body_ev, presc_v) if condense else []:
        try:
            low = np.linalg.cholesky(flex[b].invariants.Me)
        except np.linalg.LinAlgError:
            continue
        kept.append(b)
        linv.append(np.linalg.solve(low, np.eye(body_ne[b])).ravel())
    modes = {int(body_ev[b]) + p for b in kept for p in range(body_ne[b])}
    red_v = np.array([i for i in free_v if int(i) not in modes], dtype=np.int64)
    position = {int(i): a for a, i in enumerate(red_v)}
    sup = [[position[int(i)] for i in sup_idx[sup_ptr[b]:sup_ptr[b + 1]] if int(i) in position]
           for b in kept]
    cd_sup_ptr = np.zeros(len(kept) + 1, dtype=np.int64)
    cd_xptr = np.zeros(len(kept) + 1, dtype=np.int64)
    for k, b in enumerate(kept):
        cd_sup_ptr[k + 1] = cd_sup_ptr[k] + len(sup[k])
        cd_xptr[k + 1] = cd_xptr[k] + len(sup[k]) * body_ne[b]
    red_parent = reduced_parents(red_v, sup_ptr, sup_idx)
    n = red_v.size
    if not (tree or (tree is None and tree_factor_cost(red_parent) < TREE_SHARE * n ** 3 / 6)):
        red_parent = np.zeros(0, dtype=np.int64)
    return {
        "red_v": red_v, "red_parent": red_parent, "cd_body": np.array(kept, dtype=np.int64),
        "cd_lptr": np.concatenate([[0], np.cumsum([x.size for x in linv])]).astype(np.int64),
        "cd_linv": np.concatenate(linv) if linv else np.zeros(0),
        "cd_sup_ptr": cd_sup_ptr,
        "cd_sup": np.array([a for s in sup for a in s], dtype=np.int64), "cd_xptr": cd_xptr,
    }
