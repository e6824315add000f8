"""Prescribed (reonomic) coordinates: motion laws q(t), q̇(t), q̈(t) (Eqs. 11–13).

A prescribed coordinate leaves the unknowns of the forward problem; its acceleration is known
and the generalized force that imposes it is computed (the mixed direct/inverse problem of
Eq. 13). Every law gives q, q̇ and q̈ that agree exactly (q̇ is the derivative of q, q̈ of q̇).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..base.codes import (
    LAW_CONSTANT,
    LAW_HARMONIC_PULSE,
    LAW_POLYNOMIAL,
    LAW_SPINUP,
    LAW_TABLE,
    LAW_USER,
)
from ..base.errors import ModelError
from ..base.signatures import check_user_motion
from .motion import piecewise_linear_integrals

N_PAR = 8


class MotionLaw:
    """Base of the prescribed-motion laws."""

    kind = LAW_CONSTANT

    def parameters(self) -> np.ndarray:
        return np.zeros(N_PAR)

    def table(self):
        return None


@dataclass
class Constant(MotionLaw):
    """q = value (a locked coordinate); q̇ = q̈ = 0."""

    value: float = 0.0
    kind = LAW_CONSTANT

    def parameters(self):
        p = np.zeros(N_PAR)
        p[0] = self.value
        return p


@dataclass
class Polynomial(MotionLaw):
    """q(t) = Σ coeffs[i]·t^i (at most 8 coefficients); e.g. constant acceleration α from rest:
    ``Polynomial((0, 0, α/2))``."""

    coeffs: tuple = (0.0,)
    kind = LAW_POLYNOMIAL

    def parameters(self):
        c = np.asarray(self.coeffs, dtype=float).ravel()
        if c.size > N_PAR or not np.all(np.isfinite(c)):
            raise ModelError(f"Polynomial law: at most {N_PAR} finite coefficients, got {c}")
        p = np.zeros(N_PAR)
        p[: c.size] = c
        return p


@dataclass
class HarmonicPulse(MotionLaw):
    """q̈ = amplitude·cos(omega·(t − start) + phase) for start ≤ t ≤ start + duration, else 0;
    q̇ and q are its exact integrals from rest at q = 0. The paper's earthquake is
    ``HarmonicPulse(0.2·9.81·π, π, start, 5.0)``: amplitude [m/s² or rad/s²], omega [rad/s],
    start and duration [s], phase [rad]."""

    amplitude: float
    omega: float
    start: float = 0.0
    duration: float = np.inf
    phase: float = 0.0
    kind = LAW_HARMONIC_PULSE

    def parameters(self):
        if not self.omega > 0:
            raise ModelError(f"HarmonicPulse: omega must be > 0 rad/s, got {self.omega}")
        if not self.duration >= 0:
            raise ModelError(f"HarmonicPulse: duration must be ≥ 0 s, got {self.duration}")
        p = np.zeros(N_PAR)
        p[:5] = (self.amplitude, self.omega, self.start, min(self.duration, 1e300), self.phase)
        return p


@dataclass
class Spinup(MotionLaw):
    """The smooth spin-up of the rotating-beam benchmark (Kane, Ryan & Banerjee 1987):
    q̇ = (Ωs/T)·(t − (T/2π)·sin(2πt/T)) for t ≤ T, then Ωs [rad/s]; q is its integral from 0."""

    omega_s: float
    period: float
    kind = LAW_SPINUP

    def parameters(self):
        if not self.period > 0:
            raise ModelError(f"Spinup: period T must be > 0 s, got {self.period}")
        p = np.zeros(N_PAR)
        p[0], p[1] = self.omega_s, self.period
        return p


@dataclass
class Table(MotionLaw):
    """Sampled acceleration, piecewise linear between samples ``t`` [s], ``a``; q̇ and q are its
    exact integrals (piecewise quadratic and cubic) from ``v0``, ``d0``. Before ``t[0]`` the
    coordinate rests at ``d0``; after the last sample q̈ = 0 and q̇ keeps its final value."""

    t: np.ndarray
    a: np.ndarray
    v0: float = 0.0
    d0: float = 0.0
    kind = LAW_TABLE

    def table(self):
        t = np.ascontiguousarray(self.t, dtype=float)
        a = np.ascontiguousarray(self.a, dtype=float)
        if t.ndim != 1 or t.shape != a.shape or t.size < 2:
            raise ModelError(f"Table law: t and a must be 1-D of equal length ≥ 2, "
                             f"got {t.shape} and {a.shape}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(a))):
            raise ModelError("Table law: t and a must be finite")
        if np.any(np.diff(t) <= 0):
            raise ModelError("Table law: t must increase strictly")
        v, d = piecewise_linear_integrals(a, np.diff(t), float(self.v0), float(self.d0))
        return t, a, v, d


@dataclass
class UserMotion(MotionLaw):
    """A numba function ``f(t, i, out)`` writing q, q̇, q̈ of prescribed coordinate ``i`` (its
    position in ``CompiledModel.prescribed_names``) into ``out[0:3]``; declare it with
    ``@numba.njit(mbs.USER_MOTION_SIGNATURE)``."""

    function: object
    kind = LAW_USER


def compile_prescribed(model, q_names, v_names, scal_q, scal_v, q0, v0) -> dict:
    """Index arrays of the free/prescribed partition (fixed at compile time) and law data."""
    names = list(model.prescribed)
    presc_q, presc_v, kinds, pars, tables = [], [], [], [], []
    user = None
    for name in names:
        if name not in q_names:
            raise ModelError(f"prescribed coordinate '{name}' does not exist. "
                             f"Valid coordinates: {q_names}")
        qi = q_names.index(name)
        if qi not in scal_q:
            raise ModelError(f"prescribed coordinate '{name}' is a quaternion component; "
                             "prescribe scalar coordinates only")
        law = model.prescribed[name]
        presc_q.append(qi)
        presc_v.append(scal_v[scal_q.index(qi)])
        kinds.append(law.kind)
        pars.append(law.parameters())
        tables.append(law.table())
        if law.kind == LAW_USER:
            if user is not None and user is not law.function:
                raise ModelError("all prescribed coordinates with a UserMotion law must share "
                                 "one function f(t, i, out) (dispatch on i inside it)")
            check_user_motion(law.function)
            user = law.function
    tab_ptr = [0]
    tt, ta, tv, td = [], [], [], []
    for tab in tables:
        if tab is not None:
            tt.append(tab[0])
            ta.append(tab[1])
            tv.append(tab[2])
            td.append(tab[3])
            tab_ptr.append(tab_ptr[-1] + tab[0].size)
        else:
            tab_ptr.append(tab_ptr[-1])
    def cat(xs):
        return (np.ascontiguousarray(np.concatenate(xs)) if xs else np.zeros(0))
    presc_set = set(presc_v)
    free_v = np.array([i for i in range(len(v_names)) if i not in presc_set], dtype=np.int64)
    return {
        "names": names,
        "presc_q": np.array(presc_q, dtype=np.int64),
        "presc_v": np.array(presc_v, dtype=np.int64),
        "free_v": free_v,
        "kind": np.array(kinds, dtype=np.int64),
        "par": np.array(pars, dtype=float).reshape(-1, N_PAR),
        "tab_ptr": np.array(tab_ptr, dtype=np.int64),
        "tab_t": cat(tt), "tab_a": cat(ta), "tab_v": cat(tv), "tab_d": cat(td),
        "user_motion": user,
    }
