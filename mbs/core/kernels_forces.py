"""Numba kernel of the applied forces: gravity and the force elements as body wrenches and
coordinate forces (the S of M·q̈ + B = S, Eq. 10), written into the workspace."""

from __future__ import annotations

from ..base.jit import hot
from .kernels_scratch import (
    F3_DELTA,
    F3_DELTA_RATE,
    F3_FORCE,
    F3_R_A,
    F3_R_B,
    F3_V_A,
    F3_V_B,
)


@hot(inline="always")
def _add_point_force(A, f, body, u0, u1, u2, F0, F1, F2):
    """Add a world force F at body point u to the body wrench f_b = [F; u × (Aᵀ·F)]
    (body −1, the world, collects it in its unused slot)."""
    fl0 = A[body, 0, 0] * F0 + A[body, 1, 0] * F1 + A[body, 2, 0] * F2
    fl1 = A[body, 0, 1] * F0 + A[body, 1, 1] * F1 + A[body, 2, 1] * F2
    fl2 = A[body, 0, 2] * F0 + A[body, 1, 2] * F1 + A[body, 2, 2] * F2
    f[body, 0] += F0
    f[body, 1] += F1
    f[body, 2] += F2
    f[body, 3] += u1 * fl2 - u2 * fl1
    f[body, 4] += u2 * fl0 - u0 * fl2
    f[body, 5] += u0 * fl1 - u1 * fl0


@hot(inline="always")
def applied_forces(m, ws, q, v):
    """Gravity and force elements: body wrenches into ``ws.f``, coordinate forces into ``ws.S``.
    Must follow :func:`kinematics` and precede :func:`assemble`. Points on the world use the
    world slot (−1) of the pose arrays."""
    A, r, w, f, S = ws.A, ws.r, ws.w, ws.f, ws.S
    pt_body, pt_pos, g = m.pt_body, m.pt_pos, m.gravity
    x = ws.f3  # the element's vectors, rows F3_* (kernels_scratch)
    for b in range(m.nb + 1):
        for k in range(6):
            f[b, k] = 0.0
    for i in range(m.nv):
        S[i] = 0.0
    for b in range(m.nb):
        mb = m.mass[b]
        if mb > 0.0 and m.body_ne[b] == 0:  # flexible bodies: gravity in _assemble_flexible
            _add_point_force(A, f, b, m.com[b, 0], m.com[b, 1], m.com[b, 2],
                             mb * g[0], mb * g[1], mb * g[2])
    for e in range(m.sd_a.size):
        ia = m.sd_a[e]
        ib = m.sd_b[e]
        for side in range(2):
            pt = ia if side == 0 else ib
            bd = pt_body[pt]
            u0, u1, u2 = pt_pos[pt, 0], pt_pos[pt, 1], pt_pos[pt, 2]
            o0, o1, o2 = w[bd, 3], w[bd, 4], w[bd, 5]
            c0 = o1 * u2 - o2 * u1
            c1 = o2 * u0 - o0 * u2
            c2 = o0 * u1 - o1 * u0
            row_r = F3_R_A if side == 0 else F3_R_B
            row_v = F3_V_A if side == 0 else F3_V_B
            for i in range(3):
                x[row_r, i] = r[bd, i] + A[bd, i, 0] * u0 + A[bd, i, 1] * u1 + A[bd, i, 2] * u2
                x[row_v, i] = (w[bd, i] + A[bd, i, 0] * c0 + A[bd, i, 1] * c1
                               + A[bd, i, 2] * c2)
        ba = pt_body[ia]
        bb = pt_body[ib]
        # Δ and its rate in the element's axes: world (frame 0) or point a's body (frame 1)
        fa = ba if m.sd_frame[e] == 1 else -1
        dx0 = x[F3_R_B, 0] - x[F3_R_A, 0]  # Δ and Δ̇ in world axes
        dx1 = x[F3_R_B, 1] - x[F3_R_A, 1]
        dx2 = x[F3_R_B, 2] - x[F3_R_A, 2]
        dv0 = x[F3_V_B, 0] - x[F3_V_A, 0]
        dv1 = x[F3_V_B, 1] - x[F3_V_A, 1]
        dv2 = x[F3_V_B, 2] - x[F3_V_A, 2]
        for i in range(3):
            x[F3_DELTA, i] = A[fa, 0, i] * dx0 + A[fa, 1, i] * dx1 + A[fa, 2, i] * dx2
            x[F3_DELTA_RATE, i] = A[fa, 0, i] * dv0 + A[fa, 1, i] * dv1 + A[fa, 2, i] * dv2
        # co-rotational rate: subtract ω_a × Δ (zero for the world frame)
        o0, o1, o2 = w[fa, 3], w[fa, 4], w[fa, 5]
        d0, d1, d2 = x[F3_DELTA, 0], x[F3_DELTA, 1], x[F3_DELTA, 2]
        x[F3_DELTA_RATE, 0] -= o1 * d2 - o2 * d1
        x[F3_DELTA_RATE, 1] -= o2 * d0 - o0 * d2
        x[F3_DELTA_RATE, 2] -= o0 * d1 - o1 * d0
        for i in range(3):
            x[F3_FORCE, i] = (m.sd_k[e, i] * (x[F3_DELTA, i] - m.sd_rest[e, i])
                              + m.sd_d[e, i] * x[F3_DELTA_RATE, i])
        l0, l1, l2 = x[F3_FORCE, 0], x[F3_FORCE, 1], x[F3_FORCE, 2]
        F0 = A[fa, 0, 0] * l0 + A[fa, 0, 1] * l1 + A[fa, 0, 2] * l2
        F1 = A[fa, 1, 0] * l0 + A[fa, 1, 1] * l1 + A[fa, 1, 2] * l2
        F2 = A[fa, 2, 0] * l0 + A[fa, 2, 1] * l1 + A[fa, 2, 2] * l2
        _add_point_force(A, f, ba, pt_pos[ia, 0], pt_pos[ia, 1], pt_pos[ia, 2], F0, F1, F2)
        _add_point_force(A, f, bb, pt_pos[ib, 0], pt_pos[ib, 1], pt_pos[ib, 2], -F0, -F1, -F2)
        if fa >= 0:
            # reaction torque Δ × f on the frame body keeps the element conservative
            f[fa, 3] += d1 * l2 - d2 * l1
            f[fa, 4] += d2 * l0 - d0 * l2
            f[fa, 5] += d0 * l1 - d1 * l0
    for e in range(m.cs_q.size):
        S[m.cs_v[e]] -= m.cs_k[e] * (q[m.cs_q[e]] - m.cs_rest[e]) + m.cs_d[e] * v[m.cs_v[e]]
    for e in range(m.cf_v.size):
        rate = v[m.cf_v[e]]
        acc = 0.0
        for k in range(m.cf_coeff.shape[1] - 1, -1, -1):
            acc = acc * rate + m.cf_coeff[e, k]
        S[m.cf_v[e]] += acc
