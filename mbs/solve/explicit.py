"""Time integrators as numba loops over one chunk of output samples.

``_rk4_chunk`` (classic fixed-step Runge–Kutta) and ``_embedded_rk_chunk`` (Dormand–Prince 5(4)
or 8(5,3) with error control and dense output, Hairer, Nørsett & Wanner, *Solving ODE I*,
II.5–II.6 and II.10) advance the state y = (q, v) and write, at each output time, the state, the
accelerations and the reactions of the prescribed coordinates. The Python driver
(:func:`mbs.simulate`) calls them chunk by chunk, so that progress and Ctrl-C act between chunks
and what was computed before a failure is kept.

The kernels are compiled once for explicit signatures in which the user force and the user
motion law are *function pointers* (``numba.types.FunctionType``), so one cached compilation
serves every model and every user function.
"""

from __future__ import annotations

import numpy as np
from numba import njit, types
from scipy.integrate._ivp import dop853_coefficients

from ..base.codes import MAX_STEPS, NON_FINITE, OK, SINGULAR_MASS, STEP_TOO_SMALL
from ..base.signatures import USER_FORCE_TYPE, USER_MOTION_TYPE
from ..core.entry import F1, F2, Kernel
from ..core.kernels import accelerations, project_state, state_derivative

# info[] layout written by the chunk kernels
I_STATUS, I_NOUT, I_STEPS, I_NFEV, I_NREJ, I_BAD, I_T, I_H = range(8)


@njit(cache=True)
def _first_non_finite(y):
    for i in range(y.size):
        if not np.isfinite(y[i]):
            return i
    return -1


@njit(cache=True)
def _record(m, ws, uf, um, t, y, k, out_y, out_qdd, out_reac):
    status = accelerations(m, ws, t, y, uf, um)
    out_y[k, :] = y
    out_qdd[k, :] = ws.qdd
    out_reac[k, :] = ws.reaction
    return status


def _rk4_chunk(m, ws, uf, um, y, t0, h, nsteps, out_every, out_y, out_qdd, out_reac, info):
    """Fixed-step RK4: ``nsteps`` steps of ``h`` from ``t0``; an output every ``out_every``.

    The four stages run in one loop so that the (inlined) right-hand side appears once.
    """
    ny = y.size
    K = np.empty((4, ny))
    yt = np.empty(ny)
    t = t0
    nout = 0
    nfev = 0
    status = OK
    done = 0
    for step in range(nsteps):
        worst = OK
        for s in range(4):
            if s == 0:
                for i in range(ny):
                    yt[i] = y[i]
            else:
                c = 1.0 if s == 3 else 0.5
                for i in range(ny):
                    yt[i] = y[i] + c * h * K[s - 1, i]
            st = state_derivative(m, ws, t + RK4_C[s] * h, yt, K[s], uf, um)
            worst = max(worst, st)
        nfev += 4
        if worst == SINGULAR_MASS:
            status = SINGULAR_MASS
            break
        for i in range(ny):
            y[i] += h / 6.0 * (K[0, i] + 2.0 * K[1, i] + 2.0 * K[2, i] + K[3, i])
        t = t0 + (step + 1) * h
        done = step + 1
        project_state(m, y, t, ws, um)
        bad = _first_non_finite(y)
        if bad >= 0:
            info[I_BAD] = bad
            status = NON_FINITE
            break
        if (step + 1) % out_every == 0:
            _record(m, ws, uf, um, t, y, nout, out_y, out_qdd, out_reac)
            nfev += 1
            nout += 1
    info[I_STATUS] = status
    info[I_NOUT] = nout
    info[I_STEPS] += done
    info[I_NFEV] += nfev
    info[I_T] = t


RK4_C = np.array([0.0, 0.5, 0.5, 1.0])
# Dormand–Prince 5(4) (Hairer, Nørsett & Wanner, Table II.5.2): nodes, stage matrix (row s
# gives the weights of K[0..s-1] for stage s; row 6 is the 5th-order solution, FSAL), error
# weights b − b̂, and the dense-output weights of DOPRI5's contd5.
DP_C = np.array([0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0])
DP_A = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
])
DP_E = np.array([71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0,
                 22.0 / 525.0, -1.0 / 40.0])
DP_D = np.array([-12715105075.0 / 11282082432.0, 0.0, 87487479700.0 / 32700410799.0,
                 -10690763975.0 / 1880347072.0, 701980252875.0 / 199316789632.0,
                 -1453857185.0 / 822651844.0, 69997945.0 / 29380423.0])
# Dormand–Prince 8(5,3) (Hairer, Nørsett & Wanner, II.10; the coefficients of Hairer's DOP853
# as scipy publishes them): 12 stages, row 12 of A is the 8th-order solution (FSAL stage),
# rows 13–15 the three extra stages of the 7th-degree dense output, E5/E3 the 5th- and
# 3rd-order error weights, D the dense-output weights of those stages.
D8_C = np.ascontiguousarray(dop853_coefficients.C[:16], dtype=float)
D8_A = np.ascontiguousarray(dop853_coefficients.A, dtype=float)
D8_E5 = np.ascontiguousarray(dop853_coefficients.E5, dtype=float)
D8_E3 = np.ascontiguousarray(dop853_coefficients.E3, dtype=float)
D8_D = np.ascontiguousarray(dop853_coefficients.D, dtype=float)


def _embedded_rk_chunk(m, ws, uf, um, y, t0, t_out, rtol, atol, hmax, max_steps, out_y,
                       out_qdd, out_reac, info, order8):
    """Adaptive Dormand–Prince from ``t0`` through the output times ``t_out`` (> t0): the 5(4)
    pair with its 4th-order dense output (DOPRI5), or with ``order8`` the 8(5,3) triple with
    its 7th-order dense output (DOP853).

    Error norm: RMS over the free coordinates (prescribed ones follow their laws exactly) of
    e_i / (atol + rtol·max(|y_i|, |y_new,i|)), with e the 4th-order error estimate (DOPRI5) or
    DOP853's blend ‖e5‖² / √(‖e5‖² + 0.01·‖e3‖²); the step changes by 0.9·err^(−1/(p+1)), p = 4
    or 7, within [0.2, 10]. ``info[I_H]`` carries the step size in and out. Stages run in one
    loop (one inlined right-hand side); the last stage, f(t + h, y_new), is reused as the next
    step's first (first same as last).
    """
    ny = y.size
    nq = m.nq
    if order8:
        A, C, E, E3 = D8_A, D8_C, D8_E5, D8_E3
        n_stages = 13
        exponent = -1.0 / 8.0
    else:
        A, C, E, E3 = DP_A, DP_C, DP_E, DP_E  # E3 unused: one error estimate
        n_stages = 7
        exponent = -1.0 / 5.0
    K = np.empty((16, ny))
    F = np.empty((7, ny))  # DOP853 dense-output coefficients of the current step
    yt = np.empty(ny)
    yo = np.empty(ny)
    weight = np.ones(ny)
    for i in range(m.presc_v.size):
        weight[m.presc_q[i]] = 0.0
        weight[nq + m.presc_v[i]] = 0.0
    nfree = 0.0
    for i in range(ny):
        nfree += weight[i]
    nfree = max(nfree, 1.0)
    t = t0
    h = info[I_H]
    nout = 0
    nfev = 0
    steps = 0
    nrej = 0
    status = OK
    t_end = t_out[t_out.size - 1]
    have_k0 = False
    while nout < t_out.size:
        if steps >= max_steps:
            status = MAX_STEPS
            break
        h = min(h, hmax)
        if t + h > t_end:
            h = t_end - t
        if h < 1e-14 * max(1.0, abs(t)):
            status = STEP_TOO_SMALL
            break
        s_worst = OK
        for s in range(n_stages):
            if s == 0 and have_k0:
                continue
            for i in range(ny):
                acc = y[i]
                for j in range(s):
                    acc += h * A[s, j] * K[j, i]
                yt[i] = acc
            st = state_derivative(m, ws, t + C[s] * h, yt, K[s], uf, um)
            nfev += 1
            if s == 0:
                have_k0 = True
                if st == NON_FINITE:
                    info[I_BAD] = _first_non_finite(y)
                    status = NON_FINITE
                    break
            s_worst = max(s_worst, st)
        if status != OK:
            break
        if s_worst == SINGULAR_MASS:
            status = SINGULAR_MASS
            break
        # yt now holds y_new (the last stage is evaluated at the solution)
        err = 0.0
        err3 = 0.0
        finite = s_worst == OK
        for i in range(ny):
            e = 0.0
            e3 = 0.0
            for j in range(n_stages):
                e += E[j] * K[j, i]
            if order8:
                for j in range(n_stages):
                    e3 += E3[j] * K[j, i]
            sc = atol + rtol * max(abs(y[i]), abs(yt[i]))
            err += weight[i] * (e / sc) ** 2
            err3 += weight[i] * (e3 / sc) ** 2
            if not np.isfinite(yt[i]):
                finite = False
        if order8:
            err = h * err / np.sqrt((err + 0.01 * err3) * nfree) if err + err3 > 0.0 else 0.0
        else:
            err = h * np.sqrt(err / nfree)
        if not finite or not np.isfinite(err):
            if h > 1e-10 * max(1.0, abs(t)):
                h *= 0.1
                nrej += 1
                steps += 1
                continue
            bad = _first_non_finite(yt)
            info[I_BAD] = bad if bad >= 0 else _first_non_finite(K[n_stages - 1])
            status = NON_FINITE
            break
        steps += 1
        if err <= 1.0:
            t_new = t + h
            last = n_stages - 1
            dense_ready = False
            # dense output for the output times in (t, t_new]
            while nout < t_out.size and t_out[nout] <= t_new * (1.0 + 1e-15) + 1e-300:
                th = (t_out[nout] - t) / h
                th1 = 1.0 - th
                if order8:
                    if not dense_ready:
                        # three more stages, then F = [Δy, h·f0 − Δy, 2Δy − h(f0 + f1), h·D·K]
                        for s in range(13, 16):
                            for i in range(ny):
                                acc = y[i]
                                for j in range(s):
                                    acc += h * A[s, j] * K[j, i]
                                yo[i] = acc
                            state_derivative(m, ws, t + C[s] * h, yo, K[s], uf, um)
                            nfev += 1
                        for i in range(ny):
                            dyi = yt[i] - y[i]
                            F[0, i] = dyi
                            F[1, i] = h * K[0, i] - dyi
                            F[2, i] = 2.0 * dyi - h * (K[last, i] + K[0, i])
                            for r in range(4):
                                acc = 0.0
                                for j in range(16):
                                    acc += D8_D[r, j] * K[j, i]
                                F[3 + r, i] = h * acc
                        dense_ready = True
                    for i in range(ny):
                        acc = 0.0
                        for r in range(6, -1, -1):  # Horner in θ and 1 − θ alternately
                            acc = (acc + F[r, i]) * (th if r % 2 == 0 else th1)
                        yo[i] = y[i] + acc
                else:
                    for i in range(ny):
                        r2 = yt[i] - y[i]
                        r3 = h * K[0, i] - r2
                        r4 = r2 - h * K[last, i] - r3
                        r5 = 0.0
                        for j in range(7):
                            r5 += DP_D[j] * K[j, i]
                        yo[i] = y[i] + th * (r2 + th1 * (r3 + th * (r4 + th1 * h * r5)))
                project_state(m, yo, t_out[nout], ws, um)
                _record(m, ws, uf, um, t_out[nout], yo, nout, out_y, out_qdd, out_reac)
                nfev += 1
                nout += 1
            for i in range(ny):
                y[i] = yt[i]
                K[0, i] = K[last, i]
            t = t_new
            project_state(m, y, t, ws, um)
            bad = _first_non_finite(y)
            if bad >= 0:
                info[I_BAD] = bad
                status = NON_FINITE
                break
            fac = 0.9 * err ** exponent if err > 0 else 10.0
            h *= min(10.0, max(0.2, fac))
        else:
            nrej += 1
            h *= max(0.2, 0.9 * err ** exponent)
    info[I_STATUS] = status
    info[I_NOUT] = nout
    info[I_STEPS] += steps
    info[I_NFEV] += nfev
    info[I_NREJ] += nrej
    info[I_T] = t
    info[I_H] = h


def _start(m, ws, uf, um, t, y, out_y, out_qdd, out_reac):
    """The initial state: prescribed laws and unit quaternions imposed on y, then its sample
    (state, accelerations, reactions) into row 0; returns the evaluation's status."""
    project_state(m, y, t, ws, um)
    return _record(m, ws, uf, um, t, y, 0, out_y, out_qdd, out_reac)


#: Classic fixed-step RK4 over one chunk of output samples.
RK4 = Kernel("rk4", _rk4_chunk, lambda M, W: types.void(
    M, W, USER_FORCE_TYPE, USER_MOTION_TYPE, F1, types.float64, types.float64, types.int64,
    types.int64, F2, F2, F2, F1))
#: Dormand–Prince 5(4) or 8(5,3) with error control and dense output over one chunk.
EMBEDDED = Kernel("embedded", _embedded_rk_chunk, lambda M, W: types.void(
    M, W, USER_FORCE_TYPE, USER_MOTION_TYPE, F1, types.float64, F1, types.float64,
    types.float64, types.float64, types.int64, F2, F2, F2, F1, types.boolean))
#: The initial projection and sample (:func:`_start`).
START = Kernel("start", _start, lambda M, W: types.int64(
    M, W, USER_FORCE_TYPE, USER_MOTION_TYPE, types.float64, F1, F2, F2, F2))
