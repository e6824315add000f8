"""Numba kernels of the forward dynamics: the equations of motion and their partitioned solve.

Every kernel is a pure function of a :class:`~mbs.core.compiled.ModelArrays` and a
:class:`~mbs.core.compiled.Workspace` (results are written into the workspace). The plain-numpy
reference implementation of the same equations is :mod:`mbs.core.reference`.

Formulation (docs/formulation.md): body velocity w_b = [ṙ_b (world); ω_b (body axes)] = J_b·v,
ẇ_b = J_b·v̇ + γ_b; body equations M_b·ẇ_b + h_b = f_b; assembly by virtual work
M = Σ J_bᵀ M_b J_b, B = Σ J_bᵀ (M_b γ_b + h_b), S = Σ J_bᵀ f_b (Eq. 10), in three kernels:
:func:`~mbs.core.kernels_kinematics.kinematics`,
:func:`~mbs.core.kernels_forces.applied_forces` and
:func:`~mbs.core.kernels_assembly.assemble`. This module chains them (:func:`equation_terms`)
and solves for the accelerations of the free coordinates and the reactions of the prescribed
ones (Eq. 13). A rigid model compiled for the articulated-body algorithm
(``ModelArrays.tree_solver`` = 1) solves for them in O(N) instead, without M
(:mod:`mbs.core.kernels_aba`); :func:`tree_accelerations` picks the path by type, at compile
time.
"""

from __future__ import annotations

import numpy as np
from numba import types
from numba.extending import overload

from ..base.codes import NON_FINITE, OK, SINGULAR_MASS
from ..base.jit import hot
from ..base.spatial import quat_derivative
from .kernels_aba import articulated_body_accelerations
from .kernels_assembly import assemble
from .kernels_forces import applied_forces
from .kernels_kinematics import kinematics
from .kernels_solve import solve_free
from .motion import prescribed_motion

__all__ = ["accelerations", "applied_forces", "assemble", "equation_terms", "kinematics",
           "project_state", "state_derivative", "tree_accelerations"]


@hot()
def equation_terms(m, ws, q, v):
    """M, B and S (without user forces) at (q, v) into the workspace: kinematics, forces and
    assembly inlined into one compiled function, which :func:`accelerations` and the terms of
    :data:`mbs.core.entry.SAMPLES` share (inlined into both, it was compiled twice)."""
    kinematics(m, ws, q, v)
    applied_forces(m, ws, q, v)
    assemble(m, ws)


#: What :func:`tree_accelerations` returns for a model on the dense path.
DENSE = -1


def tree_accelerations(m, ws, t, user_force):
    """The articulated-body algorithm's status when ``m.tree_solver`` is 1
    (:func:`~mbs.core.kernels_aba.articulated_body_accelerations`), else :data:`DENSE` and
    nothing done. In the kernels the choice is made by the type of ``m.tree_solver`` when numba
    compiles :func:`accelerations`: a model on the dense path compiles no ABA kernel."""
    if m.tree_solver is None:
        return DENSE
    return articulated_body_accelerations(m, ws, t, user_force)


@overload(tree_accelerations, inline="always", jit_options={"_nrt": False})
def _tree_accelerations_kernel(m, ws, t, user_force):
    if isinstance(m.types[m.fields.index("tree_solver")], types.NoneType):
        return lambda m, ws, t, user_force: DENSE
    return lambda m, ws, t, user_force: articulated_body_accelerations(m, ws, t, user_force)


@hot()
def accelerations(m, ws, t, y, user_force, user_motion):
    """q̈ (free from Eq. 13, prescribed from their laws) and the reactions S_P at state y.

    The prescribed entries of y are replaced by their laws before the evaluation. Returns
    ``OK``, ``SINGULAR_MASS`` or ``NON_FINITE`` (a non-finite state or acceleration).
    Results: ``ws.qdd``, ``ws.reaction``, and ``ws.q``/``ws.v``; on the dense path also M, B
    and S (the articulated-body algorithm, ``m.tree_solver`` = 1, forms no M,
    :func:`tree_accelerations`). The one compiled function of the forward dynamics: numba
    compiles it once per process and model type, and only two kernels link it
    (:mod:`mbs.core.entry`, docs/architecture.md).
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
    status = tree_accelerations(m, ws, t, user_force)
    if status == DENSE:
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
        if not solve_free(m, ws):
            return SINGULAR_MASS
        # S_P = M_PF·q̈_F + M_PP·q̈_P + B_P − S_P,applied   (Eq. 13)
        for a in range(m.presc_v.size):
            i = m.presc_v[a]
            s = ws.B[i] - ws.S[i]
            for j in range(m.nv):
                s += ws.M[i, j] * ws.qdd[j]
            ws.reaction[a] = s
    elif status != OK:
        return status
    for i in range(m.nv):
        if not np.isfinite(ws.qdd[i]):
            return NON_FINITE
    return OK


@hot(inline="always")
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
