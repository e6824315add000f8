"""Energy and momentum of a compiled model's state, for checks and results.

``mechanical_energy`` returns kinetic, potential (gravity, spring–dampers, coordinate springs)
and their sum [J]; ``momentum`` returns linear [kg·m/s] and angular momentum about the world
origin [kg·m²/s], both in world axes.
"""

from __future__ import annotations

import numpy as np

from ..core.kernels import kinematics


def _state(cm, ws, q, v):
    ws.q[:] = np.asarray(q, dtype=float)
    ws.v[:] = np.asarray(v, dtype=float)
    kinematics(cm.arrays, ws, ws.q, ws.v)


def mechanical_energy(cm, q, v, ws=None) -> dict:
    """{"kinetic", "potential", "total"} [J] at (q, v)."""
    ws = cm.new_workspace() if ws is None else ws
    _state(cm, ws, q, v)
    a = cm.arrays
    kin = 0.0
    pot = 0.0
    for b in range(a.nb):
        m = a.mass[b]
        c = a.com[b]
        om = ws.w[b, 3:6]
        vo = ws.w[b, 0:3]
        A = ws.A[b]
        if a.body_ne[b]:
            fb = cm.flexible[cm.body_names[b]]
            ne, eq, ev = a.body_ne[b], a.body_eq[b], a.body_ev[b]
            eta, etad = ws.q[eq:eq + ne], ws.v[ev:ev + ne]
            wf = np.concatenate([vo, om, etad])
            kin += 0.5 * wf @ fb.mass_matrix(A, eta) @ wf
            pot += 0.5 * eta @ fb.stiffness @ eta
            first = fb.invariants.c0 + fb.invariants.C1 @ eta  # Σ m_k u_k
            pot -= a.gravity @ (m * ws.r[b] + A @ first)
            continue
        kin += 0.5 * m * vo @ vo + m * vo @ (A @ np.cross(om, c)) + 0.5 * om @ a.inertia_o[b] @ om
        pot -= m * a.gravity @ (ws.r[b] + A @ c)
    kin += 0.5 * float(np.sum(a.armature * ws.v * ws.v))  # rotor inertias on the joints
    for e in range(a.sd_a.size):
        pa, pb = a.sd_a[e], a.sd_b[e]
        ra = _point(ws, a.pt_body[pa], a.pt_pos[pa])
        rb = _point(ws, a.pt_body[pb], a.pt_pos[pb])
        d = rb - ra
        if a.sd_frame[e] == 1 and a.pt_body[pa] >= 0:
            d = ws.A[a.pt_body[pa]].T @ d
        x = d - a.sd_rest[e]
        pot += 0.5 * np.sum(a.sd_k[e] * x * x)
    for e in range(a.cs_q.size):
        pot += 0.5 * a.cs_k[e] * (ws.q[a.cs_q[e]] - a.cs_rest[e]) ** 2
    return {"kinetic": float(kin), "potential": float(pot), "total": float(kin + pot)}


def _point(ws, body, u):
    if body < 0:
        return np.asarray(u, dtype=float)
    return ws.r[body] + ws.A[body] @ u


def momentum(cm, q, v, ws=None) -> tuple[np.ndarray, np.ndarray]:
    """(p, H_O): linear momentum and angular momentum about the world origin, world axes."""
    ws = cm.new_workspace() if ws is None else ws
    _state(cm, ws, q, v)
    a = cm.arrays
    p = np.zeros(3)
    h = np.zeros(3)
    for b in range(a.nb):
        m = a.mass[b]
        A = ws.A[b]
        c = a.com[b]
        om = ws.w[b, 3:6]
        if a.body_ne[b]:
            fb = cm.flexible[cm.body_names[b]]
            ne, eq, ev = a.body_ne[b], a.body_eq[b], a.body_ev[b]
            eta, etad = ws.q[eq:eq + ne], ws.v[ev:ev + ne]
            for k in range(fb.n_nodes):
                u = fb.positions[k] + fb.phi[k] @ eta
                rk = ws.r[b] + A @ u
                vk = ws.w[b, 0:3] + A @ (np.cross(om, u) + fb.phi[k] @ etad)
                p += fb.masses[k] * vk
                h += fb.masses[k] * np.cross(rk, vk)
                h += A @ (fb.inertias[k] @ (om + fb.psi[k] @ etad))
            continue
        rc = ws.r[b] + A @ c
        vc = ws.w[b, 0:3] + A @ np.cross(om, c)
        jc = a.inertia_o[b] - m * (c @ c * np.eye(3) - np.outer(c, c))
        p += m * vc
        h += m * np.cross(rc, vc) + A @ (jc @ om)
    return p, h
