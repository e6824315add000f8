"""Generalized-α time integration (Chung & Hulbert 1993) for stiff models.

For M(q)·q̈ + B(q, q̇) = S(q, q̇, t) with the free/prescribed partition of Eq. 13, in the form
of Arnold & Brüls (2007), with an acceleration-like variable a:

    q_{n+1} = q_n + h·v_n + h²·(½ − β)·a_n + h²·β·a_{n+1}
    v_{n+1} = v_n + h·(1 − γ)·a_n + h·γ·a_{n+1}
    (1 − α_m)·a_{n+1} + α_m·a_n = (1 − α_f)·q̈_{n+1} + α_f·q̈_n
    q̈_{n+1} = f(t_{n+1}, q_{n+1}, v_{n+1})      (the engine's forward dynamics)

with α_m = (2ρ∞ − 1)/(ρ∞ + 1), α_f = ρ∞/(ρ∞ + 1), γ = ½ + α_f − α_m, β = ¼·(γ + ½)²:
second-order accurate, unconditionally stable for linear problems, and damping the high
frequencies to the spectral radius ρ∞ ∈ [0, 1] (ρ∞ = 1: no numerical damping).

The unknown q̈_{n+1} (free coordinates) solves G(x) = x − f(q(x), v(x)) = 0 by Newton's method
with the iteration matrix I − h²·β'·∂f/∂q − h·γ'·∂f/∂v (β' = β·c, γ' = γ·c,
c = (1 − α_f)/(1 − α_m)), its Jacobians by finite differences of the compiled right-hand side,
inverted once and reused across steps while Newton converges in a few iterations.
"""

from __future__ import annotations

import numpy as np
from numba import njit, types

from ..base.codes import NEWTON_FAILED, NON_FINITE, OK, SINGULAR_MASS
from ..base.jit import hot
from ..base.signatures import USER_FORCE_TYPE, USER_MOTION_TYPE
from ..core.entry import F1, F2, Kernel
from ..core.kernels import project_state, state_derivative
from .chunk import I_BAD, I_BUDGET, I_DONE, I_JAC, end_chunk, first_non_finite


@hot()
def _rhs_once(m, ws, t, y, dy, uf, um):
    """One right-hand-side evaluation (the inlined kernel appears once in this function;
    ``hot``, so that a call costs no reference counting of the model's arrays)."""
    return state_derivative(m, ws, t, y, dy, uf, um)


@njit(cache=True, inline="always")
def _advance(y, out, x, qdd, acc, fv, qmap, nq, h, am, af, gam, beta, accept):
    """The generalized-α update from y with the trial accelerations x (free coordinates):
    a_{n+1} from the α-relation, then q_{n+1}, v_{n+1} into ``out`` (first a copy of y); with
    ``accept`` the update is in place (``out`` is y) and also a_n ← a_{n+1}, q̈_n ← x."""
    if not accept:
        for i in range(y.size):
            out[i] = y[i]
    for a in range(fv.size):
        j = fv[a]
        an = ((1.0 - af) * x[a] + af * qdd[j] - am * acc[j]) / (1.0 - am)
        out[qmap[j]] = y[qmap[j]] + h * y[nq + j] + h * h * ((0.5 - beta) * acc[j] + beta * an)
        out[nq + j] = y[nq + j] + h * ((1.0 - gam) * acc[j] + gam * an)
        if accept:
            acc[j] = an
            qdd[j] = x[a]


def _genalpha_chunk(m, ws, uf, um, y, qdd, acc, t0, h, nsteps, out_every, rho_inf,
                    newton_tol, max_newton, out_y, info, jac):
    """``nsteps`` generalized-α steps of ``h`` [s] from ``t0`` [s]; outputs every ``out_every``
    steps.

    ``qdd`` (nv,) and ``acc`` (nv,) carry q̈_n and a_n between chunks; ``jac`` (nF, nF) carries
    the inverted iteration matrix, valid while ``info[I_JAC]`` is 1 (0 forces a new one). Only
    scalar coordinates (no quaternions) are supported; the caller checks. The call resumes
    after the ``info[I_DONE]`` steps already taken and takes at most ``info[I_BUDGET]`` of them
    (:mod:`mbs.solve.chunk`).
    """
    nq = m.nq
    nv = m.nv
    fv = m.free_v
    nF = fv.size
    am = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0)
    af = rho_inf / (rho_inf + 1.0)
    gam = 0.5 + af - am
    beta = 0.25 * (gam + 0.5) ** 2
    c = (1.0 - af) / (1.0 - am)
    ny = y.size
    yt = np.empty(ny)
    dy = np.empty(ny)
    dyp = np.empty(ny)
    x = np.empty(nF)
    G = np.empty(nF)
    qmap = np.empty(nv, dtype=np.int64)  # velocity index → position index (scalar coords)
    for k in range(m.scal_v.size):
        qmap[m.scal_v[k]] = m.scal_q[k]
    start = int(info[I_DONE])
    t = t0 + start * h if start > 0 else t0
    nout = start // out_every
    nfev = 0
    status = OK
    done = start
    have_jac = info[I_JAC] > 0
    for step in range(start, min(nsteps, start + int(info[I_BUDGET]))):
        tn = t + h
        for i in range(nF):
            x[i] = qdd[fv[i]]  # predictor: q̈_{n+1} ≈ q̈_n
        converged = False
        for _attempt in range(2):
            if not have_jac:
                # iteration matrix by finite differences of f about the predicted state
                _advance(y, yt, x, qdd, acc, fv, qmap, nq, h, am, af, gam, beta, False)
                st = _rhs_once(m, ws, tn, yt, dy, uf, um)
                nfev += 1
                if st != OK:
                    status = st
                    break
                for a in range(nF):
                    for b in range(nF):
                        jac[a, b] = 1.0 if a == b else 0.0
                for b in range(nF):
                    jb = fv[b]
                    for kind in range(2):  # 0: ∂f/∂q, 1: ∂f/∂v
                        idx = qmap[jb] if kind == 0 else nq + jb
                        eps = 1e-7 * max(1.0, abs(yt[idx]))
                        old = yt[idx]
                        yt[idx] = old + eps
                        _rhs_once(m, ws, tn, yt, dyp, uf, um)
                        nfev += 1
                        yt[idx] = old
                        w = h * h * beta * c if kind == 0 else h * gam * c
                        for a in range(nF):
                            jac[a, b] -= w * (dyp[nq + fv[a]] - dy[nq + fv[a]]) / eps
                inv = np.linalg.inv(jac)
                for a in range(nF):
                    for b in range(nF):
                        jac[a, b] = inv[a, b]
                have_jac = True
            iters = 0
            for it in range(max_newton):
                iters = it + 1
                _advance(y, yt, x, qdd, acc, fv, qmap, nq, h, am, af, gam, beta, False)
                project_state(m, yt, tn, ws, um)
                st = _rhs_once(m, ws, tn, yt, dy, uf, um)
                nfev += 1
                if st == SINGULAR_MASS:
                    status = st
                    break
                err = 0.0
                scale = 0.0
                for a in range(nF):
                    G[a] = x[a] - dy[nq + fv[a]]
                for a in range(nF):
                    dx = 0.0
                    for b in range(nF):
                        dx -= jac[a, b] * G[b]
                    x[a] += dx
                    err = max(err, abs(dx))
                    scale = max(scale, abs(x[a]), abs(qdd[fv[a]]))
                if not np.isfinite(err):
                    break
                if err <= newton_tol * (1.0 + scale):
                    converged = True
                    break
            if status != OK:
                break
            if converged:
                if iters > 4:
                    have_jac = False  # slow convergence: refresh the matrix next step
                break
            have_jac = False  # retry once with a fresh iteration matrix
        if status != OK:
            break
        if not converged:
            status = NEWTON_FAILED
            break
        # accept: the state of the last Newton evaluation, recomputed with the final x
        _advance(y, y, x, qdd, acc, fv, qmap, nq, h, am, af, gam, beta, True)
        t = t0 + (step + 1) * h
        done = step + 1
        # the after-step block of mbs.solve.chunk.after_step, written out: called here, that
        # function costs ~1 µs a step (its model and workspace arguments; LLVM does not inline
        # it into this larger loop), ~15 % of a generalized-α step
        project_state(m, y, t, ws, um)
        bad = first_non_finite(y)
        if bad >= 0:
            info[I_BAD] = bad
            status = NON_FINITE
            break
        if done % out_every == 0:
            for i in range(ny):  # the state only: q̈ and reactions from chunk.SAMPLES
                out_y[nout, i] = y[i]
            nout += 1
    end_chunk(info, status, nout, done - start, nfev, t)
    info[I_DONE] = done
    info[I_JAC] = 1.0 if have_jac else 0.0


#: Generalized-α over one chunk of output samples.
GENALPHA = Kernel("genalpha", _genalpha_chunk, lambda M, W: types.void(
    M, W, USER_FORCE_TYPE, USER_MOTION_TYPE, F1, F1, F1, types.float64, types.float64,
    types.int64, types.int64, types.float64, types.float64, types.int64, F2, F1, F2))
