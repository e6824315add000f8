"""Prescribed motion in the kernels: the laws' q, q̇, q̈ at a time, and sampled accelerations.

A sampled law (an accelerogram, ``mbs.prescribed.Table``) is a piecewise-linear acceleration
with its exact integrals: velocity (piecewise quadratic) and displacement (piecewise cubic),
stored as node tables ``(t_k, a_k, v_k, d_k)``. :func:`sample_motion` evaluates them at a time;
:func:`motion_reference` is its numpy twin (the test oracle).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from ..base.codes import (
    LAW_CONSTANT,
    LAW_HARMONIC_PULSE,
    LAW_POLYNOMIAL,
    LAW_SPINUP,
    LAW_TABLE,
    LAW_USER,
)
from ..base.jit import hot

# --------------------------------------------------------------------------------------------
# Sampled laws: the consistent piecewise polynomial
# --------------------------------------------------------------------------------------------


@njit(cache=True)
def sample_motion(
    t_k: np.ndarray, a_k: np.ndarray, v_k: np.ndarray, d_k: np.ndarray, t: float
) -> tuple[float, float, float]:
    """Ground displacement [m], velocity [m/s], acceleration [m/s²] at time ``t`` [s].

    ``t_k`` (strictly increasing, at least 2 entries), ``a_k``, ``v_k``, ``d_k`` are the node
    table of :meth:`Accelerogram.table`. Inside ``[t_0, t_N]`` the acceleration is linear between
    nodes and ``v``, ``d`` are its exact integrals (found by binary search for the interval);
    before ``t_0`` and after ``t_N`` the acceleration is zero and the velocity stays at its end
    value (``d`` linear). Same arithmetic as :func:`motion_reference`.
    """
    n = t_k.shape[0]
    if t < t_k[0]:
        return d_k[0] + v_k[0] * (t - t_k[0]), v_k[0], 0.0
    if t > t_k[n - 1]:
        return d_k[n - 1] + v_k[n - 1] * (t - t_k[n - 1]), v_k[n - 1], 0.0
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if t_k[mid] <= t:
            lo = mid
        else:
            hi = mid
    k = lo
    h = t_k[k + 1] - t_k[k]
    s = t - t_k[k]
    m = (a_k[k + 1] - a_k[k]) / h
    a = a_k[k] + m * s
    v = v_k[k] + s * (a_k[k] + 0.5 * m * s)
    d = d_k[k] + s * (v_k[k] + s * (0.5 * a_k[k] + m * s / 6.0))
    return d, v, a


def motion_reference(
    t_k: np.ndarray, a_k: np.ndarray, v_k: np.ndarray, d_k: np.ndarray, t: ArrayLike
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Numpy reference of :func:`sample_motion` for an array (or scalar) of times ``t`` [s].

    Returns ``(d [m], v [m/s], a [m/s²])`` with the shape of ``t``.
    """
    t = np.asarray(t, dtype=np.float64)
    n = t_k.shape[0]
    k = np.clip(np.searchsorted(t_k, t, side="right") - 1, 0, n - 2)
    h = t_k[k + 1] - t_k[k]
    s = t - t_k[k]
    m = (a_k[k + 1] - a_k[k]) / h
    a = a_k[k] + m * s
    v = v_k[k] + s * (a_k[k] + 0.5 * m * s)
    d = d_k[k] + s * (v_k[k] + s * (0.5 * a_k[k] + m * s / 6.0))
    before = t < t_k[0]
    after = t > t_k[n - 1]
    a = np.where(before | after, 0.0, a)
    v = np.where(before, v_k[0], np.where(after, v_k[n - 1], v))
    d = np.where(
        before,
        d_k[0] + v_k[0] * (t - t_k[0]),
        np.where(after, d_k[n - 1] + v_k[n - 1] * (t - t_k[n - 1]), d),
    )
    return d, v, a


def piecewise_linear_integrals(
    a: np.ndarray, dt: float | np.ndarray, v0: float = 0.0, d0: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """Node velocities [m/s] and displacements [m] of the acceleration ``a`` [m/s²] (float
    array), linear between nodes ``dt`` [s] apart (one step, or the ``a.size − 1`` intervals),
    from ``v0`` [m/s] and ``d0`` [m] at the first node: the exact integrals

        v_{k+1} = v_k + h_k·(a_k + a_{k+1})/2,
        d_{k+1} = d_k + h_k·v_k + h_k²·(2·a_k + a_{k+1})/6.
    """
    h = np.asarray(dt, dtype=np.float64)
    v = np.cumsum(np.concatenate(([v0], 0.5 * h * (a[:-1] + a[1:]))))
    d = np.cumsum(np.concatenate(([d0], h * v[:-1] + h * h * (2.0 * a[:-1] + a[1:]) / 6.0)))
    return v, d


@hot(inline="always")
def prescribed_motion(m, i, t, out, user_motion):
    """q, q̇, q̈ of prescribed coordinate ``i`` at time ``t`` into ``out[0:3]``: the law of
    :func:`motion_law`, handed the model's law arrays alone (a call copies every array it is
    handed, and the model has eighty)."""
    motion_law(m.presc_kind[i], m.presc_par[i], m.tab_t, m.tab_a, m.tab_v, m.tab_d,
               m.tab_ptr[i], m.tab_ptr[i + 1], i, t, out, user_motion)


@hot()
def motion_law(kind, p, tab_t, tab_a, tab_v, tab_d, k0, k1, i, t, out, user_motion):
    """q, q̇, q̈ at time ``t`` [s] into ``out[0:3]`` of the law ``kind`` (``LAW_*`` of
    :mod:`mbs.base.codes`) with parameters ``p`` (``ModelArrays.presc_par`` row), for a sampled
    law its table rows ``k0`` … ``k1`` − 1, for a user law ``user_motion(t, i, out)``."""
    if kind == LAW_CONSTANT:
        out[0] = p[0]
        out[1] = 0.0
        out[2] = 0.0
    elif kind == LAW_POLYNOMIAL:
        qv = 0.0
        dv = 0.0
        av = 0.0
        for k in range(p.size - 1, -1, -1):
            qv = qv * t + p[k]
        for k in range(p.size - 1, 0, -1):
            dv = dv * t + k * p[k]
        for k in range(p.size - 1, 1, -1):
            av = av * t + k * (k - 1) * p[k]
        out[0] = qv
        out[1] = dv
        out[2] = av
    elif kind == LAW_HARMONIC_PULSE:
        amp, om, t0, dur, ph = p[0], p[1], p[2], p[3], p[4]
        if t < t0:
            out[0] = 0.0
            out[1] = 0.0
            out[2] = 0.0
        else:
            te = min(t - t0, dur)
            # q̈ = a·cos(ω τ + φ); q̇ = a/ω (sin(ωτ+φ) − sin φ); q = a/ω² (cos φ − cos(ωτ+φ))
            #     − a/ω sin φ · τ
            vel = amp / om * (np.sin(om * te + ph) - np.sin(ph))
            pos = amp / om**2 * (np.cos(ph) - np.cos(om * te + ph)) - amp / om * np.sin(ph) * te
            if t - t0 <= dur:
                out[0] = pos
                out[1] = vel
                out[2] = amp * np.cos(om * te + ph)
            else:
                out[0] = pos + vel * (t - t0 - dur)
                out[1] = vel
                out[2] = 0.0
    elif kind == LAW_SPINUP:
        ws_, T = p[0], p[1]
        if t <= 0.0:
            out[0] = 0.0
            out[1] = 0.0
            out[2] = 0.0
        elif t <= T:
            c = 2.0 * np.pi / T
            out[0] = ws_ / T * (0.5 * t * t + (np.cos(c * t) - 1.0) / c**2)
            out[1] = ws_ / T * (t - np.sin(c * t) / c)
            out[2] = ws_ / T * (1.0 - np.cos(c * t))
        else:
            out[0] = ws_ / T * (0.5 * T * T) + ws_ * (t - T)
            out[1] = ws_
            out[2] = 0.0
    elif kind == LAW_TABLE:
        d, vel, acc = sample_motion(tab_t[k0:k1], tab_a[k0:k1], tab_v[k0:k1], tab_d[k0:k1], t)
        out[0] = d
        out[1] = vel
        out[2] = acc
    elif kind == LAW_USER:
        user_motion(t, i, out)

