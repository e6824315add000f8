"""Plain-numpy reference path: the same equations as :mod:`mbs.core.kernels`, written in matrix form
from the builder's objects (not from the compiled arrays), as the test oracle.

``reference_terms(model, q, v)`` returns M, B, S (without user forces) for an :class:`mbs.Model`
at the compiled coordinate order; ``applied_forces`` the body wrenches and coordinate forces it
sums, shared with the articulated-body reference (:mod:`mbs.core.reference_aba`). It is slow and
simple on purpose.
"""

from __future__ import annotations

import numpy as np

from ..base.codes import FREE, PRISMATIC, REVOLUTE
from .elements import CoordinateForce, CoordinateSpring, SpringDamper


def _skew(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _rot(axis, angle):
    """Rotation matrix by the matrix exponential of the skew matrix (an independent route)."""
    k = _skew(np.asarray(axis) * angle)
    th = abs(angle)
    if th < 1e-300:
        return np.eye(3)
    k1 = k / th
    return np.eye(3) + np.sin(th) * k1 + (1.0 - np.cos(th)) * (k1 @ k1)


def _quat_rot(qu):
    w, x, y, z = qu / np.linalg.norm(qu)
    # R = (w² − |u|²) I + 2 u uᵀ + 2 w ũ
    u = np.array([x, y, z])
    return (w * w - u @ u) * np.eye(3) + 2.0 * np.outer(u, u) + 2.0 * w * _skew(u)


def applied_forces(model, cm, pose: dict, vel: dict, q: np.ndarray, v: np.ndarray):
    """Gravity and the force elements at a state: (body name → wrench [F (world); T about the
    frame origin (body axes)], the coordinate forces S (nv,)). ``pose[name] = (r, A)`` and
    ``vel[name] = (ṙ (world), ω (body axes))`` of every body; ``cm`` its compiled model (for
    the coordinate indices)."""
    names = cm.body_names
    S = np.zeros(cm.arrays.nv)
    grav = np.asarray(model.gravity, dtype=float)
    wrench = {name: np.zeros(6) for name in names}

    def point_state(body, u):
        if body == "world":
            return u.copy(), np.zeros(3)
        r, A = pose[body]
        vl, va_ = vel[body]
        return r + A @ u, vl + A @ np.cross(va_, u)

    def add_force(body, u, F):
        if body == "world":
            return
        A = pose[body][1]
        wrench[body] += np.concatenate([F, np.cross(u, A.T @ F)])

    for name in names:
        b = model.bodies[name]
        add_force(name, b.com, b.mass * grav)
    for el in model.forces.values():
        if isinstance(el, SpringDamper):
            pa, pb = model.points[el.point_a], model.points[el.point_b]
            ra, va_ = point_state(pa.body, pa.position)
            rb, vb_ = point_state(pb.body, pb.position)
            if el.frame == "a" and pa.body != "world":
                Aa = pose[pa.body][1]
                om = vel[pa.body][1]
                dl = Aa.T @ (rb - ra)
                ddl = Aa.T @ (vb_ - va_) - np.cross(om, dl)
            else:
                Aa = np.eye(3)
                dl, ddl = rb - ra, vb_ - va_
            fl = el.stiffness * (dl - el.rest) + el.damping * ddl
            add_force(pb.body, pb.position, -Aa @ fl)
            add_force(pa.body, pa.position, Aa @ fl)
            if el.frame == "a" and pa.body != "world":
                wrench[pa.body][3:6] += np.cross(dl, fl)
        elif isinstance(el, CoordinateSpring):
            qi, vi = cm.q_index(el.coord), cm.v_index(el.coord)
            S[vi] += -el.stiffness * (q[qi] - el.rest) - el.damping * v[vi]
        elif isinstance(el, CoordinateForce):
            vi = cm.v_index(el.coord)
            S[vi] += sum(c * v[vi] ** k for k, c in enumerate(el.coeffs))
    return wrench, S


def reference_terms(model, q: np.ndarray, v: np.ndarray):
    """(M, B, S) of ``model`` at positions q and velocities v (compiled coordinate order)."""
    cm = model.compile()
    names = cm.body_names
    nv = cm.arrays.nv
    q = np.asarray(q, dtype=float)
    v = np.asarray(v, dtype=float)
    pose, jac, gam, vel = {}, {}, {}, {}
    qpos = 0
    vpos = 0
    for name in names:
        b = model.bodies[name]
        j = b.joint
        qa, va = qpos, vpos
        qpos += j.nq
        vpos += j.nv
        S = np.zeros((6, nv))  # joint motion subspace columns (child quantities)
        d = np.zeros(3)
        ddot = np.zeros(3)
        wrel = np.zeros(3)
        R = np.eye(3)
        if j.type_code == REVOLUTE:
            a = j.axis_vector(name)
            R = _rot(a, q[qa])
            wrel = a * v[va]
            S[3:6, va] = a
        elif j.type_code == PRISMATIC:
            a = j.axis_vector(name)
            d = a * q[qa]
            ddot = a * v[va]
        elif j.type_code == FREE:
            d = q[qa:qa + 3]
            R = _quat_rot(q[qa + 3:qa + 7])
            ddot = v[va:va + 3]
            wrel = v[va + 3:va + 6]
            S[3:6, va + 3:va + 6] = np.eye(3)
        if b.parent == "world":
            rp, Ap = np.zeros(3), np.eye(3)
            Jp, gp, wp_lin, wp_ang = np.zeros((6, nv)), np.zeros(6), np.zeros(3), np.zeros(3)
        else:
            rp, Ap = pose[b.parent]
            Jp, gp = jac[b.parent], gam[b.parent]
            wp_lin, wp_ang = vel[b.parent]
        Apm = b.orientation
        rho = b.at + Apm @ d
        if j.type_code == PRISMATIC:
            S[0:3, va] = Ap @ Apm @ j.axis_vector(name)
        elif j.type_code == FREE:
            S[0:3, va:va + 3] = Ap @ Apm
        C = (Apm @ R).T
        X = np.block([[np.eye(3), -Ap @ _skew(rho)], [np.zeros((3, 3)), C]])
        pose[name] = (rp + Ap @ rho, Ap @ Apm @ R)
        jac[name] = X @ Jp + S
        w_ang = C @ wp_ang + wrel
        vel[name] = (wp_lin + Ap @ np.cross(wp_ang, rho) + Ap @ Apm @ ddot, w_ang)
        g = X @ gp
        g[0:3] += Ap @ (np.cross(wp_ang, np.cross(wp_ang, rho))
                        + 2.0 * np.cross(wp_ang, Apm @ ddot))
        g[3:6] += np.cross(C @ wp_ang, wrel)
        gam[name] = g

    M = np.zeros((nv, nv))
    vpos = 0
    for name in names:  # rotor inertias on the joint coordinates: M_ii += armature
        j = model.bodies[name].joint
        if j.nv == 1:
            M[vpos, vpos] += j.armature_value(name)
        vpos += j.nv + model.bodies[name].n_modes
    B = np.zeros(nv)
    wrench, S = applied_forces(model, cm, pose, vel, q, v)
    for name in names:
        b = model.bodies[name]
        A = pose[name][1]
        c = b.com
        m = b.mass
        Jo = b.inertia + m * (c @ c * np.eye(3) - np.outer(c, c))
        Mb = np.block([[m * np.eye(3), -m * A @ _skew(c)], [m * _skew(c) @ A.T, Jo]])
        om = vel[name][1]
        hb = np.concatenate([m * A @ np.cross(om, np.cross(om, c)), np.cross(om, Jo @ om)])
        Jb = jac[name]
        M += Jb.T @ Mb @ Jb
        B += Jb.T @ (Mb @ gam[name] + hb)
        S += Jb.T @ wrench[name]
    return M, B, S


def kinetic_energy(model, q: np.ndarray, v: np.ndarray) -> float:
    """T = ½ vᵀ M(q) v from the reference mass matrix [J]."""
    M, _, _ = reference_terms(model, q, v)
    return 0.5 * float(v @ M @ v)
