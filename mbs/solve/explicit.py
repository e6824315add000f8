"""Explicit time integrators as numba loops over one chunk of output samples.

``_rk4_chunk`` (classic fixed-step Runge–Kutta), ``_dopri5_chunk`` (Dormand–Prince 5(4) with
its 4th-order dense output) and ``_dop853_chunk`` (Dormand–Prince 8(5,3) with its 7th-order
dense output; Hairer, Nørsett & Wanner, *Solving ODE I*, II.4–II.6 and II.10) advance the state
y = (q, v) and write, at each output time, the state — for the adaptive pairs from their dense
output, at no cost in evaluations (the accelerations and reactions of the samples come later,
from :data:`mbs.solve.chunk.SAMPLES`). The two adaptive pairs share their stage evaluation and
step control.
The Python driver (:func:`mbs.simulate`) calls them chunk by chunk, each call bounded in steps,
so that progress and Ctrl-C act between calls and what was computed before a failure is kept;
the ``info`` slots and the after-step block are those of :mod:`mbs.solve.chunk`.

The kernels are compiled once for explicit signatures in which the user force and the user
motion law are *function pointers* (``numba.types.FunctionType``), so one cached compilation
serves every model and every user function. So is the model-specialised right-hand side
``sf(t, y, dy, sp)`` (:mod:`mbs.core.specialise`, its numbers ``sp``): with the flag ``use_sf``
the stages call it in place of the generic
:func:`~mbs.core.kernels.state_derivative` (``simulate(..., specialise=True)``).
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
from numba import njit, types

from ..base.codes import MAX_STEPS, NON_FINITE, OK, SINGULAR_MASS, STEP_TOO_SMALL
from ..base.jit import hot
from ..base.signatures import SPECIALISED_RHS_TYPE, USER_FORCE_TYPE, USER_MOTION_TYPE
from ..core.entry import F1, F2, Kernel
from ..core.kernels import state_derivative
from .chunk import (
    I_BAD,
    I_BUDGET,
    I_DONE,
    I_ERR_OLD,
    I_FSAL,
    I_H,
    I_NREJ,
    I_OUT_STOP,
    I_REJECTED,
    after_step,
    end_chunk,
    first_non_finite,
    write_sample,
)


def _rk4_chunk(m, ws, uf, um, sf, sp, use_sf, y, K, W, t0, h, nsteps, out_every, out_y, info):
    """Fixed-step RK4: ``nsteps`` steps of ``h`` [s] from ``t0`` [s]; an output every
    ``out_every`` steps. The call resumes after the ``info[I_DONE]`` steps already taken and
    takes at most ``info[I_BUDGET]`` of them (:mod:`mbs.solve.chunk`). ``K`` (4, ny) holds the
    stages, ``W`` (1, ny) is scratch.

    The four stages run in one loop so that the (inlined) right-hand side appears once.
    """
    ny = y.size
    yt = W[0]
    start = int(info[I_DONE])
    t = t0 + start * h if start > 0 else t0
    nout = start // out_every
    nfev = 0
    status = OK
    done = start
    for step in range(start, min(nsteps, start + int(info[I_BUDGET]))):
        worst = OK
        for s in range(4):
            if s == 0:
                for i in range(ny):
                    yt[i] = y[i]
            else:
                c = 1.0 if s == 3 else 0.5
                for i in range(ny):
                    yt[i] = y[i] + c * h * K[s - 1, i]
            st = _derivative(m, ws, uf, um, sf, sp, use_sf, t + RK4_C[s] * h, yt, K[s])
            worst = max(worst, st)
        nfev += 4
        if worst == SINGULAR_MASS:
            status = SINGULAR_MASS
            break
        for i in range(ny):
            y[i] += h / 6.0 * (K[0, i] + 2.0 * K[1, i] + 2.0 * K[2, i] + K[3, i])
        t = t0 + (step + 1) * h
        done = step + 1
        status = after_step(m, ws, um, t, y, info)
        if status != OK:
            break
        if done % out_every == 0:
            for i in range(ny):
                out_y[nout, i] = y[i]
            nout += 1
    end_chunk(info, status, nout, done - start, nfev, t)
    info[I_DONE] = done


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
def _dop853_coefficients():
    """scipy's table of the DOP853 coefficients, its module read on its own: importing it as
    ``scipy.integrate._ivp.dop853_coefficients`` imports all of ``scipy.integrate`` first,
    ~0.3 s of every process's start (a sweep's workers too), for a table of numbers."""
    scipy_dir = Path(importlib.util.find_spec("scipy").origin).parent
    path = scipy_dir / "integrate" / "_ivp" / "dop853_coefficients.py"
    spec = importlib.util.spec_from_file_location("mbs_dop853_coefficients", path)
    if spec is None or not path.is_file():  # another layout of scipy: the ordinary import
        from scipy.integrate._ivp import dop853_coefficients

        return dop853_coefficients
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


dop853_coefficients = _dop853_coefficients()
D8_C = np.ascontiguousarray(dop853_coefficients.C[:16], dtype=float)
D8_A = np.ascontiguousarray(dop853_coefficients.A, dtype=float)
D8_E5 = np.ascontiguousarray(dop853_coefficients.E5, dtype=float)
D8_E3 = np.ascontiguousarray(dop853_coefficients.E3, dtype=float)
D8_D = np.ascontiguousarray(dop853_coefficients.D, dtype=float)


# Step-size control (_step_control): β of the PI term and α = 1/(p + 1) − κ·β, p + 1 = 5 and
# 8 the orders of the error estimates, κ and β Hairer's (DOPRI5: 0.75 and his default 0.04;
# DOP853: 0.2 and 0.04, the top of his range — its default 0 lets a turbine whose step is held
# by stability reject one trial step in five)
DP_BETA = 0.04
DP_ALPHA = 1.0 / 5.0 - 0.75 * DP_BETA
D8_BETA = 0.04
D8_ALPHA = 1.0 / 8.0 - 0.2 * D8_BETA

# verdicts of the step control on a trial step
STEP_ACCEPTED = 0
STEP_REJECTED = 1  # retry with the smaller step returned
STEP_FAILED = 2  # non-finite at the round-off floor of the step size


#: Rows of the scratch ``W`` of the adaptive chunks: the trial state, the dense output, the
#: error weights, then (DOP853) the 7 dense-output coefficients of the current step.
W_TRIAL, W_DENSE, W_WEIGHT, W_COEFF = 0, 1, 2, 3
#: Rows of ``W`` each method needs.
SCRATCH_ROWS = {"rk4": 1, "dopri5": W_COEFF, "dop853": W_COEFF + 7}
#: Rows of the stages ``K`` each method needs.
STAGE_ROWS = {"rk4": 4, "dopri5": 7, "dop853": 16}


@njit(cache=True, inline="always")
def _free_weights(m, weight):
    """Weights of the error norm into ``weight``: 1 on the free coordinates, 0 on the
    prescribed ones (they follow their laws exactly); returns their number (at least 1)."""
    for i in range(weight.size):
        weight[i] = 1.0
    for i in range(m.presc_v.size):
        weight[m.presc_q[i]] = 0.0
        weight[m.nq + m.presc_v[i]] = 0.0
    nfree = 0.0
    for i in range(weight.size):
        nfree += weight[i]
    return max(nfree, 1.0)


@njit(cache=True, inline="always")
def _bounded_step(h, hmax, t, t_end, steps, max_steps):
    """The next trial step [s]: at most ``hmax``, ending at ``t_end`` at the latest; and the
    status (``MAX_STEPS`` once ``steps`` reach ``max_steps``, ``STEP_TOO_SMALL`` below the
    round-off floor 1e-14·max(1, |t|))."""
    if steps >= max_steps:
        return h, MAX_STEPS
    h = min(h, hmax)
    if t + h > t_end:
        h = t_end - t
    if h < 1e-14 * max(1.0, abs(t)):
        return h, STEP_TOO_SMALL
    return h, OK


@hot(inline="always")
def _derivative(m, ws, uf, um, sf, sp, use_sf, t, y, dy):
    """dy = f(t, y) and its status: the specialised right-hand side ``sf`` with its numbers
    ``sp`` when ``use_sf``, else the generic :func:`~mbs.core.kernels.state_derivative`."""
    if use_sf:
        return sf(t, y, dy, sp)
    return state_derivative(m, ws, t, y, dy, uf, um)


@hot(inline="always")
def _stages(m, ws, uf, um, sf, sp, use_sf, A, C, first, stop, K, y, yt, t, h):
    """Stages ``first`` … ``stop`` − 1 of an explicit Runge–Kutta step of ``h`` [s] from
    (t, y): K[s] = f(t + C_s·h, y + h·Σ_j A_sj·K_j), its argument left in ``yt``. Returns the
    worst status of the evaluations and their number; a non-finite first stage f(t, y) stops
    the loop at once (then fewer than ``stop − first`` evaluations). The stages run in one loop,
    so that the right-hand side appears once; inlined into the (``hot``) chunk, so that the
    compiled equations are linked into one function only."""
    worst = OK
    for s in range(first, stop):
        for i in range(y.size):
            acc = y[i]
            for j in range(s):
                acc += h * A[s, j] * K[j, i]
            yt[i] = acc
        st = _derivative(m, ws, uf, um, sf, sp, use_sf, t + C[s] * h, yt, K[s])
        if s == 0 and st == NON_FINITE:
            return st, 1
        worst = max(worst, st)
    return worst, stop - first


@hot()
def _error_sum(E, K, n_stages, y, yt, weight, rtol, atol):
    """Σ_i w_i·(e_i / sc_i)² with e = Σ_j E_j·K_j (an error estimate divided by h) and
    sc_i = atol + rtol·max(|y_i|, |y_new,i|)."""
    total = 0.0
    for i in range(y.size):
        e = 0.0
        for j in range(n_stages):
            e += E[j] * K[j, i]
        sc = atol + rtol * max(abs(y[i]), abs(yt[i]))
        total += weight[i] * (e / sc) ** 2
    return total


@hot()
def _all_finite(y):
    return first_non_finite(y) < 0


@njit(cache=True, inline="always")
def _step_control(err, finite, h, t, alpha, beta, info):
    """Acceptance of a trial step of ``h`` [s] at ``t`` [s] with the scaled error ``err`` and the
    next step size, by the stabilized (PI) control of Hairer's DOPRI5 and DOP853 (Hairer &
    Wanner, *Solving ODE II*, IV.2; Gustafsson): accepted when err ≤ 1, the step then changing
    by 0.9·err^(−α)·err_old^β within [0.2, 10], err_old the error of the last accepted step
    (``info[I_ERR_OLD]``, 1e-4 at the start), and not growing right after a rejection
    (``info[I_REJECTED]``); rejected otherwise, the step shrinking by 0.9·err^(−α) (at least
    to 0.2 of it). The β term damps the oscillation of accepted and rejected steps where
    stability, not accuracy, holds the step. A non-finite trial (``finite`` false or err not
    finite) is rejected with a tenth of the step, and fails below 1e-10·max(1, |t|). Returns
    (verdict, next step size)."""
    if not finite or not np.isfinite(err):
        info[I_REJECTED] = 1.0
        if h > 1e-10 * max(1.0, abs(t)):
            return STEP_REJECTED, h * 0.1
        return STEP_FAILED, h
    if err <= 1.0:
        err_old = info[I_ERR_OLD] if info[I_ERR_OLD] > 0.0 else 1e-4
        fac = 0.9 * err ** -alpha * err_old ** beta if err > 0 else 10.0
        fac = min(10.0, max(0.2, fac))
        if info[I_REJECTED] > 0.0:
            fac = min(fac, 1.0)
        info[I_ERR_OLD] = max(err, 1e-4)
        info[I_REJECTED] = 0.0
        return STEP_ACCEPTED, h * fac
    info[I_REJECTED] = 1.0
    return STEP_REJECTED, h * max(0.2, 0.9 * err ** -alpha)


@hot()
def _non_finite_entry(yt, f_last):
    """Index of the first non-finite entry of the failed trial state ``yt``, else of its
    derivative ``f_last``."""
    bad = first_non_finite(yt)
    return bad if bad >= 0 else first_non_finite(f_last)


@njit(cache=True, inline="always")
def _output_due(t_out, nout, t_new):
    """Whether output time ``t_out[nout]`` lies within the accepted step ending at ``t_new``."""
    return nout < t_out.size and t_out[nout] <= t_new * (1.0 + 1e-15) + 1e-300


def _dopri5_chunk(m, ws, uf, um, sf, sp, use_sf, y, K, W, t0, t_out, rtol, atol, hmax,
                  max_steps, out_y, info):
    """Adaptive Dormand–Prince 5(4) from ``t0`` [s] through the output times ``t_out`` (> t0)
    with the 4th-order dense output of DOPRI5's contd5.

    Error norm: h·RMS over the free coordinates of e_i / (atol + rtol·max(|y_i|, |y_new,i|)),
    e = Σ_j (b_j − b̂_j)·K_j the 4th-order error estimate; step control by
    :func:`_step_control` (α, β = ``DP_ALPHA``, ``DP_BETA``). ``info[I_H]`` carries the step
    size in and out. With ``info[I_OUT_STOP]`` = n > 0 the call returns after the step that
    writes sample n − 1 (and the later ones within that step), so that a run's steps do not
    depend on how the driver cuts it into calls.
    The last stage, f(t + h, y_new), is reused as the next step's first (first same as last).
    ``K`` (7, ny) holds the stages; its K[0] = f(t0, y) is reused while ``info[I_FSAL]`` is 1
    (a call resuming where the previous one stopped). A call takes at most ``info[I_BUDGET]``
    steps (:mod:`mbs.solve.chunk`); it then returns at the time ``info[I_T]`` it reached.
    """
    ny = y.size
    last = 6  # the FSAL stage
    yt = W[W_TRIAL]
    yo = W[W_DENSE]
    weight = W[W_WEIGHT]
    nfree = _free_weights(m, weight)
    t = t0
    h = info[I_H]
    nout = 0
    nfev = 0
    steps = 0
    nrej = 0
    status = OK
    t_end = t_out[t_out.size - 1]
    have_k0 = info[I_FSAL] > 0
    budget = int(info[I_BUDGET])
    n_stop = int(info[I_OUT_STOP]) if info[I_OUT_STOP] > 0 else t_out.size
    while nout < n_stop and steps < budget:
        h, status = _bounded_step(h, hmax, t, t_end, steps, max_steps)
        if status != OK:
            break
        first = 1 if have_k0 else 0  # K[0] = f(t, y) is known after an accepted step
        worst, evaluations = _stages(m, ws, uf, um, sf, sp, use_sf, DP_A, DP_C, first,
                                     last + 1, K, y, yt, t, h)
        nfev += evaluations
        have_k0 = True
        if evaluations < last + 1 - first:  # f(t, y) is not finite
            info[I_BAD] = first_non_finite(y)
            status = NON_FINITE
            break
        if worst == SINGULAR_MASS:
            status = SINGULAR_MASS
            break
        # yt now holds y_new (the last stage is evaluated at the solution)
        err = h * np.sqrt(_error_sum(DP_E, K, last + 1, y, yt, weight, rtol, atol) / nfree)
        verdict, h_next = _step_control(err, worst == OK and _all_finite(yt), h, t,
                                        DP_ALPHA, DP_BETA, info)
        if verdict == STEP_FAILED:
            info[I_BAD] = _non_finite_entry(yt, K[last])
            status = NON_FINITE
            break
        steps += 1
        if verdict == STEP_REJECTED:
            nrej += 1
            h = h_next
            continue
        t_new = t + h
        while _output_due(t_out, nout, t_new):
            th = (t_out[nout] - t) / h
            th1 = 1.0 - th
            for i in range(ny):
                r2 = yt[i] - y[i]
                r3 = h * K[0, i] - r2
                r4 = r2 - h * K[last, i] - r3
                r5 = 0.0
                for j in range(7):
                    r5 += DP_D[j] * K[j, i]
                yo[i] = y[i] + th * (r2 + th1 * (r3 + th * (r4 + th1 * h * r5)))
            write_sample(m, ws, um, t_out[nout], yo, out_y[nout])
            nout += 1
        for i in range(ny):
            y[i] = yt[i]
            K[0, i] = K[last, i]
        t = t_new
        status = after_step(m, ws, um, t, y, info)
        if status != OK:
            break
        h = h_next
    end_chunk(info, status, nout, steps, nfev, t)
    info[I_NREJ] += nrej
    info[I_H] = h
    info[I_FSAL] = 1.0 if have_k0 else 0.0


def _dop853_chunk(m, ws, uf, um, sf, sp, use_sf, y, K, W, t0, t_out, rtol, atol, hmax,
                  max_steps, out_y, info):
    """Adaptive Dormand–Prince 8(5,3) from ``t0`` [s] through the output times ``t_out``
    (> t0) with the 7th-order dense output of Hairer's DOP853.

    Error norm: DOP853's blend h·‖e5‖² / √((‖e5‖² + 0.01·‖e3‖²)·n) of the 5th- and 3rd-order
    estimates, ‖·‖² the sums over the free coordinates of (e_i / (atol + rtol·max(|y_i|,
    |y_new,i|)))²; step control by :func:`_step_control` (α, β = ``D8_ALPHA``, ``D8_BETA``).
    ``info[I_H]`` carries the step size in and out, and ``info[I_OUT_STOP]`` bounds the call's
    samples as in :func:`_dopri5_chunk`. The last stage, f(t + h, y_new), is reused as the next
    step's first (first same as last); the three extra stages of the dense output are
    evaluated only for steps with output times. ``K`` (16, ny) holds the stages; its
    K[0] = f(t0, y) is reused while ``info[I_FSAL]`` is 1 (a call resuming where the
    previous one stopped). A call takes at most ``info[I_BUDGET]`` steps
    (:mod:`mbs.solve.chunk`); it then returns at the time ``info[I_T]`` it reached.
    """
    ny = y.size
    n_stages = 13
    last = n_stages - 1  # the FSAL stage
    F = W[W_COEFF:]  # dense-output coefficients of the current step
    yt = W[W_TRIAL]
    yo = W[W_DENSE]
    weight = W[W_WEIGHT]
    nfree = _free_weights(m, weight)
    t = t0
    h = info[I_H]
    nout = 0
    nfev = 0
    steps = 0
    nrej = 0
    status = OK
    t_end = t_out[t_out.size - 1]
    have_k0 = info[I_FSAL] > 0
    budget = int(info[I_BUDGET])
    n_stop = int(info[I_OUT_STOP]) if info[I_OUT_STOP] > 0 else t_out.size
    while nout < n_stop and steps < budget:
        h, status = _bounded_step(h, hmax, t, t_end, steps, max_steps)
        if status != OK:
            break
        first = 1 if have_k0 else 0  # K[0] = f(t, y) is known after an accepted step
        worst, evaluations = _stages(m, ws, uf, um, sf, sp, use_sf, D8_A, D8_C, first,
                                     n_stages, K, y, yt, t, h)
        nfev += evaluations
        have_k0 = True
        if evaluations < n_stages - first:  # f(t, y) is not finite
            info[I_BAD] = first_non_finite(y)
            status = NON_FINITE
            break
        if worst == SINGULAR_MASS:
            status = SINGULAR_MASS
            break
        # yt now holds y_new (the last stage is evaluated at the solution)
        err5 = _error_sum(D8_E5, K, n_stages, y, yt, weight, rtol, atol)
        err3 = _error_sum(D8_E3, K, n_stages, y, yt, weight, rtol, atol)
        err = h * err5 / np.sqrt((err5 + 0.01 * err3) * nfree) if err5 + err3 > 0.0 else 0.0
        verdict, h_next = _step_control(err, worst == OK and _all_finite(yt), h, t,
                                        D8_ALPHA, D8_BETA, info)
        if verdict == STEP_FAILED:
            info[I_BAD] = _non_finite_entry(yt, K[last])
            status = NON_FINITE
            break
        steps += 1
        if verdict == STEP_REJECTED:
            nrej += 1
            h = h_next
            continue
        t_new = t + h
        dense_ready = False
        while _output_due(t_out, nout, t_new):
            if not dense_ready:
                # three more stages, then F = [Δy, h·f0 − Δy, 2Δy − h(f0 + f1), h·D·K]
                _, evaluations = _stages(m, ws, uf, um, sf, sp, use_sf, D8_A, D8_C, n_stages,
                                         16, K, y, yo, t, h)
                nfev += evaluations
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
            th = (t_out[nout] - t) / h
            th1 = 1.0 - th
            for i in range(ny):
                acc = 0.0
                for r in range(6, -1, -1):  # Horner in θ and 1 − θ alternately
                    acc = (acc + F[r, i]) * (th if r % 2 == 0 else th1)
                yo[i] = y[i] + acc
            write_sample(m, ws, um, t_out[nout], yo, out_y[nout])
            nout += 1
        for i in range(ny):
            y[i] = yt[i]
            K[0, i] = K[last, i]
        t = t_new
        status = after_step(m, ws, um, t, y, info)
        if status != OK:
            break
        h = h_next
    end_chunk(info, status, nout, steps, nfev, t)
    info[I_NREJ] += nrej
    info[I_H] = h
    info[I_FSAL] = 1.0 if have_k0 else 0.0


def _embedded_signature(M, W):
    """The numba signature of the adaptive chunks for model-array type M and workspace type W."""
    return types.void(M, W, USER_FORCE_TYPE, USER_MOTION_TYPE, SPECIALISED_RHS_TYPE, F1,
                      types.boolean, F1, F2, F2, types.float64, F1, types.float64,
                      types.float64, types.float64, types.int64, F2, F1)


#: Classic fixed-step RK4 over one chunk of output samples.
RK4 = Kernel("rk4", _rk4_chunk, lambda M, W: types.void(
    M, W, USER_FORCE_TYPE, USER_MOTION_TYPE, SPECIALISED_RHS_TYPE, F1, types.boolean, F1, F2,
    F2, types.float64, types.float64, types.int64, types.int64, F2, F1), hot=True)
#: Dormand–Prince 5(4) with error control and dense output over one chunk.
DOPRI5 = Kernel("dopri5", _dopri5_chunk, _embedded_signature, hot=True)
#: Dormand–Prince 8(5,3) with error control and dense output over one chunk.
DOP853 = Kernel("dop853", _dop853_chunk, _embedded_signature, hot=True)
