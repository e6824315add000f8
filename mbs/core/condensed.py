"""Compile-time side of the condensed dense solve: which flexible bodies have their modes
eliminated before the factorization of M_FF, and the arrays the kernel needs
(``ModelArrays.red_v`` … ``cd_xptr``; the kernel and its equations: :mod:`mbs.core.kernels_solve`).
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


def condensed_solve_arrays(condense: bool, parent: np.ndarray, body_ne: np.ndarray,
                           body_ev: np.ndarray, free_v: np.ndarray, presc_v: np.ndarray,
                           sup_ptr: np.ndarray, sup_idx: np.ndarray,
                           flex: list) -> dict[str, np.ndarray]:
    """The arrays of the dense solve that, with ``condense``, eliminates the modes of the
    :func:`condensed_bodies` first (``flex``: each body's
    :class:`~mbs.flex.flexible.FlexibleBodyData` or None): their modal masses factored,
    ``Me = L·Lᵀ``, and ``L⁻¹`` stored. A body whose ``Me`` is not positive definite is left
    in the full factorization, which reports the singular mass matrix. Without ``condense``
    (or such bodies) the arrays describe the plain Cholesky solve of all of M_FF."""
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
    return {
        "red_v": red_v, "cd_body": np.array(kept, dtype=np.int64),
        "cd_lptr": np.concatenate([[0], np.cumsum([x.size for x in linv])]).astype(np.int64),
        "cd_linv": np.concatenate(linv) if linv else np.zeros(0),
        "cd_sup_ptr": cd_sup_ptr,
        "cd_sup": np.array([a for s in sup for a in s], dtype=np.int64), "cd_xptr": cd_xptr,
    }
