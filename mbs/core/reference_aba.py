"""Plain-numpy reference of the articulated-body algorithm with known-acceleration joints:
the test oracle of :mod:`mbs.core.kernels_aba`, in readable 6 × 6 spatial algebra.

Featherstone, *Rigid Body Dynamics Algorithms* (2008): Table 7.1 (the three passes) and
Section 9.2 (hybrid dynamics: a prescribed coordinate's q̈ is given, its generalized force comes
out). Written from the builder's objects like :mod:`mbs.core.reference`, whose applied forces
(gravity, spring–dampers, coordinate springs and forces) it shares. Spatial vectors are in body
axes at the body's origin, motion [ω; v], force [n; f]. Each joint's motion subspace S is
split into its free columns S_F and its prescribed ones S_P and the reduction is done with the
full D = S_Fᵀ·Iᴬ·S_F (no use of the structure of S, unlike the kernels). Rigid bodies only.
"""

from __future__ import annotations

import numpy as np

from ..base.codes import FREE, PRISMATIC, REVOLUTE
from .reference import _quat_rot, _rot, _skew, applied_forces


def crm(v: np.ndarray) -> np.ndarray:
    """The motion cross-product matrix v× (Featherstone 2008, ch. 2)."""
    w, u = _skew(v[:3]), _skew(v[3:])
    return np.block([[w, np.zeros((3, 3))], [u, w]])


def crf(v: np.ndarray) -> np.ndarray:
    """The force cross-product matrix v×* = −(v×)ᵀ (Featherstone 2008, ch. 2)."""
    return -crm(v).T


def plucker(E: np.ndarray, r: np.ndarray) -> np.ndarray:
    """ᴮX_A for B's axes E (A → B) and B's origin r in A (A's axes): [[E, 0], [−E·r̃, E]]."""
    return np.block([[E, np.zeros((3, 3))], [-E @ _skew(r), E]])


def spatial_inertia(mass: float, com: np.ndarray, inertia_c: np.ndarray) -> np.ndarray:
    """A rigid body's spatial inertia at its frame origin from its mass [kg], mass centre [m]
    and inertia about the mass centre [kg·m²] (Featherstone 2008, ch. 2)."""
    c = _skew(com)
    return np.block([[inertia_c + mass * c @ c.T, mass * c], [mass * c.T, mass * np.eye(3)]])


def reference_aba(model, q: np.ndarray, v: np.ndarray, qdd_prescribed=(), tau=None):
    """(q̈ (nv,), reactions (nP,)) of ``model`` at (q, v) by the articulated-body algorithm.

    ``qdd_prescribed``: q̈ of the prescribed coordinates in ``CompiledModel.prescribed_names``
    order (q and v hold their values already); ``tau`` (nv,): generalized forces added to the
    applied ones (the user forces). The reactions are the generalized forces that impose the
    prescribed motion beyond the applied ones (Eq. 13's S_P).
    """
    cm = model.compile()
    names = cm.body_names
    nv = cm.arrays.nv
    q = np.asarray(q, dtype=float)
    v = np.asarray(v, dtype=float)
    presc_v = list(cm.arrays.presc_v)
    qdd = np.zeros(nv)
    qdd[presc_v] = np.asarray(qdd_prescribed, dtype=float)
    armature = np.zeros(nv)
    joint = {}  # name → (velocity indices, S (6 × nj), c_J)
    Xup, vel6, cor, pose, vel = {}, {}, {}, {}, {}
    qpos = vpos = 0
    for name in names:  # pass 1: kinematics, root to leaves
        b = model.bodies[name]
        j = b.joint
        qa, va = qpos, vpos
        qpos += j.nq
        vpos += j.nv
        idx = list(range(va, va + j.nv))
        R, d = np.eye(3), np.zeros(3)
        S = np.zeros((6, j.nv))
        cJ = np.zeros(6)
        if j.type_code == REVOLUTE:
            a = j.axis_vector(name)
            R = _rot(a, q[qa])
            S[:3, 0] = a
            armature[va] = j.armature_value(name)
        elif j.type_code == PRISMATIC:
            a = j.axis_vector(name)
            d = a * q[qa]
            S[3:, 0] = a
            armature[va] = j.armature_value(name)
        elif j.type_code == FREE:
            d = q[qa:qa + 3]
            R = _quat_rot(q[qa + 3:qa + 7])
            S[3:, :3] = R.T  # ḋ in marker axes, seen in the child's
            S[:3, 3:] = np.eye(3)  # ω_rel in child axes
            w_rel = v[va + 3:va + 6]
            dS = np.zeros((6, 6))
            dS[3:, :3] = -_skew(w_rel) @ R.T  # d(Rᵀ)/dt = −ω̃_rel·Rᵀ
            cJ = dS @ v[idx]
        E = (b.orientation @ R).T
        rho = b.at + b.orientation @ d
        X = plucker(E, rho)
        vp = np.zeros(6) if b.parent == "world" else vel6[b.parent]
        rp, Ap = (np.zeros(3), np.eye(3)) if b.parent == "world" else pose[b.parent]
        vJ = S @ v[idx]
        vel6[name] = X @ vp + vJ
        cor[name] = cJ + crm(vel6[name]) @ vJ
        Xup[name] = X
        joint[name] = (idx, S)
        A = Ap @ E.T
        pose[name] = (rp + Ap @ rho, A)
        vel[name] = (A @ vel6[name][3:], vel6[name][:3])
    wrench, tau_applied = applied_forces(model, cm, pose, vel, q, v)
    if tau is not None:
        tau_applied = tau_applied + np.asarray(tau, dtype=float)
    IA, pA = {}, {}
    for name in names:
        b = model.bodies[name]
        I = spatial_inertia(b.mass, b.com, b.inertia)
        A = pose[name][1]
        f_ext = np.concatenate([wrench[name][3:], A.T @ wrench[name][:3]])
        IA[name] = I
        pA[name] = crf(vel6[name]) @ I @ vel6[name] - f_ext
    red = {}
    for name in reversed(names):  # pass 2: articulated inertias, leaves to root
        idx, S = joint[name]
        free = [k for k, i in enumerate(idx) if i not in presc_v]
        known = [k for k, i in enumerate(idx) if i in presc_v]
        SF, SP = S[:, free], S[:, known]
        iF = [idx[k] for k in free]
        iP = [idx[k] for k in known]
        c = cor[name] + SP @ qdd[iP]
        U = IA[name] @ SF
        D = SF.T @ U + np.diag(armature[iF])
        u = tau_applied[iF] - SF.T @ pA[name]
        Dinv = np.linalg.inv(D) if free else np.zeros((0, 0))
        red[name] = (U, Dinv, u, SF, SP, iF, iP)
        parent = model.bodies[name].parent
        if parent != "world":
            Ia = IA[name] - U @ Dinv @ U.T
            pa = pA[name] + Ia @ c + U @ Dinv @ u
            X = Xup[name]
            IA[parent] = IA[parent] + X.T @ Ia @ X
            pA[parent] = pA[parent] + X.T @ pa
    acc = {}
    reaction = np.zeros(len(presc_v))
    for name in names:  # pass 3: accelerations, root to leaves
        U, Dinv, u, SF, SP, iF, iP = red[name]
        parent = model.bodies[name].parent
        ap = np.zeros(6) if parent == "world" else acc[parent]
        a = Xup[name] @ ap + cor[name] + SP @ qdd[iP]
        if iF:
            qdd[iF] = Dinv @ (u - U.T @ a)
            a = a + SF @ qdd[iF]
        acc[name] = a
        if iP:
            f = IA[name] @ a + pA[name]
            for k, i in enumerate(iP):
                reaction[presc_v.index(i)] = (SP[:, k] @ f + armature[i] * qdd[i]
                                              - tau_applied[i])
    return qdd, reaction
