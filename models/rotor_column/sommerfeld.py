"""The Sommerfeld effect in the time domain: engine runs of ``rotor_column`` against the analysis.

The exact analysis (:mod:`mbs.rotor_analytic`, ``docs/analytic.md``) averages the rotor equation
over a revolution, ``J_C Ω' = M_d(Ω) − M_c(Ω) − ΔL(Ω)``, and predicts from the stationary
curve ``h(Ω) = k_d Ω + k_c Ω² + ΔL(Ω) = M0``: the speed where a run-up from rest ends (the lowest
stationary regime, captured when it lies below ω1) and the jumps of the speed when the drive
level τ (``M0 = 300 τ``) is swept quasi-statically up and down. This module checks both with the
engine, which integrates the full nonlinear four-body model (``models/rotor_column.py``) and knows
nothing of averaging:

- :func:`runup_table`: run-ups from rest for a grid of τ and e, each classified from the
  simulated speed (settled or not; captured below ω1 or passed) and set beside the analysis.
- :func:`drive_sweep`: a quasi-static sweep, τ(t) held, then rising and falling at a constant rate
  (:class:`TriangularRamp`), the constant part of the drive ``300 τ(t)`` a numba user force on
  ``q4`` and the rest, ``−k_d Ω − k_c Ω²``, the model's own coordinate force with ``M0 = 0``.
- :func:`detect_jumps`, :func:`jump_comparison`: the jumps found in the simulated speed,
  extrapolated to zero ramp rate, against :func:`mbs.rotor_analytic.jump_points`.
- :func:`plot_fig5`, :func:`plot_fig3`, :func:`plot_runups`: figures in the manner of the paper's
  Figs. 5 and 3, the simulation over the analytical curves.

Speeds are measured per revolution of the rotor, ``Ω̄_k = 2π / (t_{k+1} − t_k)`` with ``t_k`` the
time at which ``q4 = 2πk``: the mean over a revolution removes the ripple that the 2Ω part of the
vibration torque puts on the speed, so that the simulated speed is comparable with the averaged
one of the analysis.

``python -m mbs.sommerfeld --out DIR`` writes the tables (Markdown and JSON) and the figures.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numba
import numpy as np
from mbs.models.rotor_column import equations as ra

from mbs.app.registry import load_model
from mbs.base.signatures import USER_FORCE_SIGNATURE
from mbs.solve.result import Result, write_atomic, write_json_atomic
from mbs.solve.simulate import simulate

#: The model checked here (found through the model registry).
MODEL = "rotor_column"
#: Constant driving torque per unit drive level [N·m]: M0 = 300·τ (Eq. 9 of the paper).
M0_PER_TAU = 300.0
#: Parameters shared by the engine model and the analysis.
SHARED_KEYS = ("m1", "m2", "c1", "c2", "b1", "b2", "b3", "J_C", "e", "tau", "k_d", "k_c")
#: Settling test of a run-up: the last ``SETTLE_WINDOW`` seconds [s] are split in two halves, and
#: the run-up is settled when the mean speeds of the halves differ by at most
#: ``SETTLE_TOL`` × the mean speed.
SETTLE_WINDOW = 5.0
SETTLE_TOL = 1e-3
#: Default ramp rates of the drive sweeps [1/s] (τ per second).
DEFAULT_RATES = (0.01, 0.005, 0.0025)
#: Default sweep: hold τ = 1.55 for 30 s from rest, up to 2.45, down to 1.55. It spans the first
#: coexistence range of e = 0.02 m, τ ∈ (1.854, 2.199), with room for the delayed jumps, and
#: stays below the ω2 folds (τ ≥ 2.90).
DEFAULT_SWEEP = {"tau_start": 1.55, "tau_peak": 2.45, "tau_end": 1.55, "t_hold": 30.0}
#: τ grids of the run-up tables of ``python -m mbs.sommerfeld``, by e [m]: the paper's range
#: 1.7…17 in ten steps, and for e = 0.02 m also the two coexistence ranges, (1.854, 2.199) at
#: the first resonance and (2.902, 3.238) at ω2, and around them.
RUNUP_TAUS = {
    0.002: tuple(float(x) for x in np.linspace(1.7, 17.0, 10)),
    0.02: tuple(sorted({*(round(float(x), 6) for x in np.linspace(1.7, 17.0, 10)),
                        1.8, 1.9, 2.0, 2.1, 2.15, 2.19, 2.25, 2.5, 2.8, 2.95, 3.05, 3.1, 3.11,
                        3.12, 3.15, 3.2, 3.3})),
}

# Exponents of the rate r in the expansions used to extrapolate a sweep to r -> 0. Near a
# saddle-node fold (normal form x' = μ(t) + x², μ' ∝ r) the jump is delayed in τ by C r^(2/3),
# plus D r from the transit to the steepest point; the rotor passes the fold accelerating at
# Ω' ∝ r^(2/3), so the vibration, which lags the speed by its decay time, misreads the
# resistance there by ∝ r^(2/3); on a regular branch the speed lags by ∝ r.
_EXPONENTS = {"jump": (0.0, 2.0 / 3.0, 1.0), "fold": (0.0, 2.0 / 3.0), "after": (0.0, 1.0)}
#: Half-width [rad/s] of the speed window of the quadratic fit that locates a fold on the
#: simulated stationary curve (:func:`detect_fold`).
FOLD_HALFWIDTH = 0.2


# ---------------------------------------------------------------------------------------------
# Parameters and per-revolution measurements
# ---------------------------------------------------------------------------------------------


def _module():
    return load_model(MODEL)


def model_params(params: Mapping[str, Any] | None = None, **overrides: Any) -> dict[str, float]:
    """The resolved parameters of ``rotor_column`` (defaults, then ``params``, then
    ``overrides``); unknown names raise ``KeyError`` with the valid names."""
    mod = _module()
    merged = {**dict(params or {}), **overrides}
    out = {k: float(v[0]) for k, v in mod.PARAMETERS.items()}
    for k, v in merged.items():
        if k not in out:
            raise KeyError(f"Invalid parameter {k!r}. Valid parameters: {list(out)}")
        try:
            out[k] = float(v)
        except (TypeError, ValueError):
            raise ValueError(f"parameter {k} must be a number, got {v!r}") from None
        if not math.isfinite(out[k]):
            raise ValueError(f"parameter {k} must be finite, got {v!r}")
    return out


def analysis_params(params: Mapping[str, float]) -> dict[str, float]:
    """The subset of model parameters that :mod:`mbs.rotor_analytic` takes."""
    return {k: float(params[k]) for k in SHARED_KEYS if k in params}


def omega_1(params: Mapping[str, float]) -> float:
    """First natural frequency ω1 [rad/s] (Eq. 4), the speed below which a rotor is captured."""
    return float(ra.modal_data(analysis_params(params)).omega[0])


@dataclass(frozen=True)
class Revolutions:
    """Per-revolution measurements of a run, revolution k lasting from ``t_k`` to ``t_{k+1}``.

    ``t`` [s]: mid-time of each revolution; ``omega`` [rad/s]: mean speed 2π/(t_{k+1} − t_k);
    ``amplitude`` [m]: the largest sampled distance of the rotor mass centre from the stator,
    |(q2 − q1, q3)|, during the revolution (the semi-major axis of its orbit in a steady state);
    ``tau`` [-]: the drive level at ``t``.
    """

    t: np.ndarray
    omega: np.ndarray
    amplitude: np.ndarray
    tau: np.ndarray


def revolution_times(t: np.ndarray, q4: np.ndarray) -> np.ndarray:
    """Times [s] at which the rotor angle ``q4`` passes the multiples of 2π (linear interpolation
    between samples). ``q4`` must not decrease: the rotor turns forward."""
    t = np.asarray(t, dtype=float)
    q4 = np.asarray(q4, dtype=float)
    if t.ndim != 1 or q4.shape != t.shape or t.size < 2:
        raise ValueError(f"t and q4 must be 1-D arrays of the same length >= 2, got shapes "
                         f"{t.shape} and {q4.shape}")
    if np.any(np.diff(q4) < 0.0):
        k = int(np.argmax(np.diff(q4) < 0.0))
        raise ValueError(f"q4 must not decrease (the rotor turns forward); it does at "
                         f"t = {t[k]:.6g} s")
    k0 = math.ceil(q4[0] / (2.0 * math.pi))
    k1 = math.floor(q4[-1] / (2.0 * math.pi))
    angles = 2.0 * math.pi * np.arange(k0, k1 + 1)
    # np.interp needs strictly increasing abscissae: drop samples where q4 stands still (at rest)
    keep = np.r_[True, np.diff(q4) > 0.0]
    return np.interp(angles, q4[keep], t[keep])


def revolutions(result: Result, ramp: TriangularRamp | None = None) -> Revolutions:
    """Per-revolution mean speed and vibration amplitude of a ``rotor_column`` result (see
    :class:`Revolutions`); ``tau`` from ``ramp`` (NaN without one: the model's own τ holds)."""
    t = result.t
    tk = revolution_times(t, result.coord("q4"))
    if tk.size < 2:
        raise ValueError("the run holds less than one full revolution of the rotor")
    rel = np.hypot(result.coord("q2") - result.coord("q1"), result.coord("q3"))
    idx = np.searchsorted(t, tk)
    idx = np.minimum(idx, t.size - 1)
    amp = np.full(tk.size - 1, np.nan)
    for k in range(tk.size - 1):  # samples inside revolution k (at least the nearest one)
        lo, hi = idx[k], max(idx[k + 1], idx[k] + 1)
        amp[k] = rel[lo:hi].max()
    tm = 0.5 * (tk[:-1] + tk[1:])
    tau = ramp.tau(tm) if ramp is not None else np.full(tm.size, np.nan)
    return Revolutions(t=tm, omega=2.0 * math.pi / np.diff(tk), amplitude=amp, tau=tau)


def mean_speed(result: Result, t_from: float, t_to: float | None = None) -> float:
    """Time-mean rotor speed [rad/s] over [t_from, t_to] (default t_to: the end),
    (q4(t_to) − q4(t_from))/(t_to − t_from)."""
    t = result.t
    t_to = float(t[-1]) if t_to is None else float(t_to)
    if not t[0] <= t_from < t_to <= t[-1]:
        raise ValueError(f"need {t[0]} <= t_from < t_to <= {t[-1]} s, got t_from = {t_from}, "
                         f"t_to = {t_to}")
    q4 = result.coord("q4")
    return float((np.interp(t_to, t, q4) - np.interp(t_from, t, q4)) / (t_to - t_from))


# ---------------------------------------------------------------------------------------------
# Run-ups from rest
# ---------------------------------------------------------------------------------------------


def runup(t_end: float, params: Mapping[str, Any] | None = None, *, dt_out: float = 0.01,
          rtol: float = 1e-8, **overrides: Any) -> Result:
    """Engine run-up of ``rotor_column`` from rest to ``t_end`` [s] under
    ``M_d − M_c = 300 τ − k_d Ω − k_c Ω²`` (adaptive Dormand–Prince, ``rtol``)."""
    p = model_params(params, **overrides)
    if not t_end > 0:
        raise ValueError(f"t_end must be > 0 s, got {t_end!r}")
    cm = _module().build(**p).compile()
    res = simulate(cm, float(t_end), dt_out=dt_out, rtol=rtol, atol=rtol * 1e-2)
    if not res.success:
        raise RuntimeError(f"run-up tau = {p['tau']}, e = {p['e']} failed: {res.message}")
    return res


def classify_runup(result: Result, omega1: float, window: float = SETTLE_WINDOW,
                   drift_tol: float = SETTLE_TOL) -> dict[str, Any]:
    """Where a run-up ended, from its simulated speed alone.

    Over the last ``window`` seconds: ``omega_sim`` = the time-mean speed, ``drift`` = mean speed
    of the second half minus that of the first half [rad/s]. ``settled`` iff
    |drift| <= ``drift_tol`` · omega_sim. With a relaxation time T of the regime the speed is then
    within about 2T/window · |drift| of its final value. ``state``: "captured" (settled below
    ``omega1``), "passed" (settled above it) or "not settled".
    """
    t_end = float(result.t[-1])
    if not 0.0 < window < t_end - float(result.t[0]):
        raise ValueError(f"window must lie in (0, {t_end - result.t[0]:g}) s, got {window!r}")
    t0 = t_end - window
    w_mean = mean_speed(result, t0)
    drift = mean_speed(result, t0 + 0.5 * window) - mean_speed(result, t0, t0 + 0.5 * window)
    settled = abs(drift) <= drift_tol * abs(w_mean)
    if not settled:
        state = "not settled"
    else:
        state = "captured" if w_mean < omega1 else "passed"
    return {"omega_sim": w_mean, "drift": drift, "settled": bool(settled), "state": state}


def _grid(values: float | Iterable[float], name: str) -> list[float]:
    arr = np.atleast_1d(np.asarray(values, dtype=float))
    if arr.ndim != 1 or arr.size == 0 or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a number or a non-empty list of finite numbers, "
                         f"got {values!r}")
    return [float(x) for x in arr]


def runup_table(
    taus: float | Iterable[float],
    e: float | Iterable[float],
    t_end: float,
    params: Mapping[str, Any] | None = None,
    *,
    window: float = SETTLE_WINDOW,
    drift_tol: float = SETTLE_TOL,
    dt_out: float = 0.01,
    rtol: float = 1e-8,
) -> list[dict[str, Any]]:
    """Run-ups from rest for every (e, τ) of the grid, simulated against analysed.

    Each row: ``e`` [m], ``tau``; from the engine (:func:`classify_runup`): ``omega_sim``
    [rad/s], ``drift`` [rad/s], ``settled``, ``state``; from the exact analysis
    (``rotor_analytic.analyze``): ``omega_analysis`` = the lowest stationary regime (where the
    analysis says a run-up from rest ends) [rad/s], ``state_analysis`` ("captured" below ω1,
    else "passed"), ``regimes`` (the number of stationary regimes, stable or not, in
    increasing speed); ``regime_sim``: the 1-based number of the regime nearest omega_sim;
    ``omega_1`` [rad/s]; ``rel_error`` = (omega_sim − omega_analysis)/omega_analysis;
    ``agree``: the same state, and the run-up ended nearest the lowest regime.
    """
    taus_l, es_l = _grid(taus, "taus"), _grid(e, "e")
    rows = []
    for ei in es_l:
        for tau in taus_l:
            p = model_params(params, e=ei, tau=tau)
            w1 = omega_1(p)
            sim = classify_runup(runup(t_end, p, dt_out=dt_out, rtol=rtol), w1, window,
                                 drift_tol)
            an = ra.analyze(analysis_params(p))
            w_an = an["omega_final"]
            regs = [r["omega"] for r in an["stationary"]]
            state_an = "captured" if an["captured"] else "passed"
            nearest = int(np.argmin(np.abs(np.array(regs) - sim["omega_sim"]))) + 1
            rows.append({
                "e": ei,
                "tau": tau,
                **sim,
                "regime_sim": nearest,
                "omega_analysis": w_an,
                "state_analysis": state_an,
                "regimes": len(regs),
                "omega_1": w1,
                "rel_error": (sim["omega_sim"] - w_an) / w_an,
                "agree": sim["state"] == state_an and nearest == 1,
                "t_end": float(t_end),
            })
    return rows


# ---------------------------------------------------------------------------------------------
# Quasi-static drive sweeps
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TriangularRamp:
    """Drive level τ(t): ``tau_start`` until ``t_hold`` [s], rising at ``rate`` [1/s] to
    ``tau_peak`` (at ``t_peak``), falling at the same rate to ``tau_end`` (at ``t_stop``), then
    held:

        τ(t) = τ_s                          t < t_h
             = τ_s + r (t − t_h)            t_h <= t < t_p,   t_p = t_h + (τ_p − τ_s)/r
             = τ_p − r (t − t_p)            t_p <= t < t_e,   t_e = t_p + (τ_p − τ_e)/r
             = τ_e                          t >= t_e
    """

    tau_start: float
    tau_peak: float
    tau_end: float
    rate: float
    t_hold: float = 0.0

    def __post_init__(self) -> None:
        for name in ("tau_start", "tau_peak", "tau_end", "rate", "t_hold"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"TriangularRamp: {name} must be a finite number, got {v!r}")
        if not self.rate > 0:
            raise ValueError(f"TriangularRamp: rate must be > 0 [1/s], got {self.rate}")
        if self.t_hold < 0:
            raise ValueError(f"TriangularRamp: t_hold must be >= 0 s, got {self.t_hold}")
        if not self.tau_peak > max(self.tau_start, self.tau_end):
            raise ValueError(f"TriangularRamp: tau_peak must exceed tau_start and tau_end, got "
                             f"{self.tau_start}, {self.tau_peak}, {self.tau_end}")

    @property
    def t_peak(self) -> float:
        """End of the rising leg [s]."""
        return self.t_hold + (self.tau_peak - self.tau_start) / self.rate

    @property
    def t_stop(self) -> float:
        """End of the falling leg [s]."""
        return self.t_peak + (self.tau_peak - self.tau_end) / self.rate

    def tau(self, t: np.ndarray | float) -> np.ndarray:
        """τ(t) (numpy; the reference for :meth:`user_force`)."""
        t = np.asarray(t, dtype=float)
        up = self.tau_start + self.rate * (t - self.t_hold)
        down = self.tau_peak - self.rate * (t - self.t_peak)
        out = np.where(t < self.t_hold, self.tau_start, np.where(t < self.t_peak, up, down))
        return np.where(t >= self.t_stop, self.tau_end, out)

    def user_force(self, index: int, m0_per_tau: float = M0_PER_TAU):
        """A numba user force adding ``m0_per_tau · τ(t)`` [N·m] to ``Q[index]`` (the velocity
        coordinate of the rotor angle). The ramp's numbers are compiled into it as constants."""
        ts, tp, te = float(self.tau_start), float(self.tau_peak), float(self.tau_end)
        r, th, t_pk, t_st = float(self.rate), float(self.t_hold), self.t_peak, self.t_stop
        k, m0 = int(index), float(m0_per_tau)

        @numba.njit(USER_FORCE_SIGNATURE)
        def ramp_drive(t, q, qd, Q):
            if t < th:
                tau = ts
            elif t < t_pk:
                tau = ts + r * (t - th)
            elif t < t_st:
                tau = tp - r * (t - t_pk)
            else:
                tau = te
            Q[k] += m0 * tau

        return ramp_drive


@dataclass(frozen=True)
class DriveSweep:
    """One simulated sweep: the ``ramp``, the model ``params`` (``tau`` unused), the engine
    ``result`` and its per-revolution measurements ``rev``."""

    ramp: TriangularRamp
    params: dict
    result: Result
    rev: Revolutions


def drive_sweep(
    rate: float,
    params: Mapping[str, Any] | None = None,
    *,
    tau_start: float = DEFAULT_SWEEP["tau_start"],
    tau_peak: float = DEFAULT_SWEEP["tau_peak"],
    tau_end: float = DEFAULT_SWEEP["tau_end"],
    t_hold: float = DEFAULT_SWEEP["t_hold"],
    dt_out: float = 0.01,
    rtol: float = 1e-6,
    **overrides: Any,
) -> DriveSweep:
    """A quasi-static sweep of the drive level in the engine, from rest.

    The model is ``rotor_column`` with ``tau = 0`` (its coordinate force is then
    ``−k_d Ω − k_c Ω²``) plus the user force ``300 τ(t)`` on ``q4``, τ(t) a
    :class:`TriangularRamp` (hold at ``tau_start`` for ``t_hold`` seconds so that the run-up from
    rest settles, rise at ``rate`` [1/s] to ``tau_peak``, fall to ``tau_end``). Runs to the end of
    the falling leg, with ``rtol`` = 1e-6 (the jump points of :func:`detect_jumps` change by
    less than 3e-6 relative at 1e-8).
    """
    p = model_params(params, **overrides)
    ramp = TriangularRamp(float(tau_start), float(tau_peak), float(tau_end), float(rate),
                          float(t_hold))
    mod = _module()
    base = {**p, "tau": 0.0}
    index = mod.build(**base).compile().v_names.index("q4")
    model = mod.build(**base)
    model.add_user_force(ramp.user_force(index, M0_PER_TAU))
    res = simulate(model.compile(), ramp.t_stop, dt_out=dt_out, rtol=rtol, atol=rtol * 1e-2)
    if not res.success:
        raise RuntimeError(f"drive sweep at rate {rate} failed: {res.message}")
    return DriveSweep(ramp=ramp, params=p, result=res, rev=revolutions(res, ramp))


def _leg(sweep: DriveSweep, direction: str) -> np.ndarray:
    """Indices of the revolutions of the rising ("up") or falling ("down") leg."""
    t, rp = sweep.rev.t, sweep.ramp
    if direction == "up":
        mask = (t > rp.t_hold) & (t < rp.t_peak)
    elif direction == "down":
        mask = (t > rp.t_peak) & (t < rp.t_stop)
    else:
        raise ValueError(f"direction must be 'up' or 'down', got {direction!r}")
    idx = np.nonzero(mask)[0]
    if idx.size < 3:
        raise ValueError(f"the {direction} leg holds fewer than 3 revolutions")
    return idx


def detect_jump(sweep: DriveSweep, direction: str) -> dict[str, Any]:
    """The jump of one leg: the revolution pair with the largest |dΩ/dτ| (finite differences of
    the per-revolution speed against τ).

    Returns ``tau`` (τ at the steepest point), ``slope`` [rad/s per unit τ], ``index`` (into
    ``sweep.rev``: the steepest pair is index, index + 1) and ``omega`` there [rad/s].
    """
    idx = _leg(sweep, direction)
    w, tau = sweep.rev.omega[idx], sweep.rev.tau[idx]
    slope = np.diff(w) / np.diff(tau)
    k = int(np.argmax(np.abs(slope)))
    return {"tau": float(0.5 * (tau[k] + tau[k + 1])), "slope": float(slope[k]),
            "index": int(idx[k]), "omega": float(0.5 * (w[k] + w[k + 1]))}


def leg_speed(sweep: DriveSweep, direction: str, tau: float) -> float:
    """Speed [rad/s] of the ``direction`` leg at drive level ``tau``, before that leg's jump:
    on the branch that the leg follows there (linear interpolation in τ)."""
    idx = _leg(sweep, direction)
    stop = detect_jump(sweep, direction)["index"]
    idx = idx[idx <= stop]
    tt, ww = sweep.rev.tau[idx], sweep.rev.omega[idx]
    if direction == "down":
        tt, ww = tt[::-1], ww[::-1]
    if not tt[0] <= tau <= tt[-1]:
        raise ValueError(f"tau = {tau:.6g} lies outside the {direction} leg before its jump "
                         f"({tt[0]:.6g} ... {tt[-1]:.6g})")
    return float(np.interp(tau, tt, ww))


def demand(sweep: DriveSweep) -> np.ndarray:
    """The simulated stationary curve [N·m], per revolution: the rotor's own equation averaged
    over a revolution, J_C Ω̄' = M_d − M_c − ΔL, gives

        h_sim = 300 τ − J_C dΩ̄/dt  ( = k_d Ω̄ + M_c + ΔL, the analysis' h(Ω), where the
                                     vibration is in its steady state),

    with dΩ̄/dt from central differences of the per-revolution speeds. Along a slow sweep the
    operating points (Ω̄, h_sim) trace the stationary curve of the full model, inertia removed.
    """
    rev = sweep.rev
    return M0_PER_TAU * rev.tau - sweep.params["J_C"] * np.gradient(rev.omega, rev.t)


def detect_fold(sweep: DriveSweep, direction: str, halfwidth: float = FOLD_HALFWIDTH
                ) -> dict[str, float]:
    """The fold that ends a leg's branch, on the simulated stationary curve (:func:`demand`).

    Along the leg up to its jump (:func:`detect_jump`), the branch ends at the extremum of
    h_sim (the largest on the rising leg, the smallest on the falling one), as the analysis'
    folds are the extrema of h(Ω). It is located by a least-squares parabola of h_sim against
    Ω̄ over the revolutions within ``halfwidth`` [rad/s] of the extreme sample (widened until it
    holds five). Returns ``tau`` = h_sim/300 at the vertex and ``omega`` [rad/s] there.
    """
    if not halfwidth > 0:
        raise ValueError(f"halfwidth must be > 0 rad/s, got {halfwidth!r}")
    idx = _leg(sweep, direction)
    idx = idx[idx <= detect_jump(sweep, direction)["index"]]
    w, h = sweep.rev.omega[idx], demand(sweep)[idx]
    k = int(np.argmax(h) if direction == "up" else np.argmin(h))
    width = halfwidth
    sel = np.abs(w - w[k]) <= width
    while sel.sum() < 5 and sel.sum() < w.size:
        width *= 1.5
        sel = np.abs(w - w[k]) <= width
    c2, c1, c0 = np.polyfit(w[sel] - w[k], h[sel], 2)
    if (direction == "up" and not c2 < 0) or (direction == "down" and not c2 > 0):
        return {"tau": float(h[k] / M0_PER_TAU), "omega": float(w[k])}
    return {"tau": float((c0 - c1 * c1 / (4.0 * c2)) / M0_PER_TAU),
            "omega": float(w[k] - c1 / (2.0 * c2))}


def extrapolate_to_zero_rate(rates: Sequence[float], values: Sequence[float],
                             exponents: Sequence[float]) -> float:
    """The constant term c0 of values ≈ Σ_j c_j r^(p_j), p_0 = 0, fitted by least squares; only
    the first len(rates) exponents are used (exact interpolation when they are as many)."""
    r = np.asarray(rates, dtype=float)
    v = np.asarray(values, dtype=float)
    if r.ndim != 1 or r.size < 2 or v.shape != r.shape:
        raise ValueError(f"need at least two rates and one value per rate, got {r.size} rates "
                         f"and {v.size} values")
    if np.any(r <= 0) or np.unique(r).size != r.size:
        raise ValueError(f"rates must be distinct and > 0, got {list(r)}")
    if exponents[0] != 0.0:
        raise ValueError("the first exponent must be 0 (the constant term)")
    p = np.asarray(exponents[: r.size], dtype=float)
    A = r[:, None] ** p[None, :]
    return float(np.linalg.lstsq(A, v, rcond=None)[0][0])


def detect_jumps(sweeps: Sequence[DriveSweep]) -> dict[str, Any]:
    """The jumps of several sweeps (different rates, same model and ramp levels), per rate and
    extrapolated to zero rate, for comparison with the quasi-static analysis.

    For each direction ("up": leaving the lower branch as τ rises, "down": returning to it as τ
    falls):

    1. ``tau_jump(r)``: τ at the steepest point of the leg, the largest |dΩ/dτ|
       (:func:`detect_jump`); extrapolated with τ0 + C r^(2/3) + D r (the delay of a slow
       passage through a saddle-node fold, and the transit to the steepest point).
    2. ``tau_fold(r)``, ``omega_before(r)``: the end of the branch on the simulated stationary
       curve, inertia removed (:func:`detect_fold`); extrapolated with c0 + c1 r^(2/3) (the
       vibration lags the rotor, which passes the fold accelerating at ∝ r^(2/3)).
    3. ``omega_after(r)``: the speed at τ_fold(r -> 0) of the other leg, which follows the
       other stable branch there (the falling leg the upper branch, the rising leg the lower
       one); extrapolated with c0 + c1 r (the lag on a regular branch).

    Returns {"rates": [...], "up": {...}, "down": {...}}, each direction holding those lists
    (per rate) and ``extrapolated`` (a dict of the four at r -> 0). With two rates the first
    two terms of each expansion are kept.
    """
    if len(sweeps) < 2:
        raise ValueError(f"need sweeps at two or more rates, got {len(sweeps)}")
    rates = [s.ramp.rate for s in sweeps]
    out: dict[str, Any] = {"rates": rates}
    for direction, other in (("up", "down"), ("down", "up")):
        jumps = [detect_jump(s, direction)["tau"] for s in sweeps]
        folds = [detect_fold(s, direction) for s in sweeps]
        tau_fold = [f["tau"] for f in folds]
        before = [f["omega"] for f in folds]
        tau_f0 = extrapolate_to_zero_rate(rates, tau_fold, _EXPONENTS["fold"])
        after = [leg_speed(s, other, tau_f0) for s in sweeps]
        out[direction] = {
            "tau_jump": jumps,
            "tau_fold": tau_fold,
            "omega_before": before,
            "omega_after": after,
            "extrapolated": {
                "tau_jump": extrapolate_to_zero_rate(rates, jumps, _EXPONENTS["jump"]),
                "tau_fold": tau_f0,
                "omega_before": extrapolate_to_zero_rate(rates, before, _EXPONENTS["fold"]),
                "omega_after": extrapolate_to_zero_rate(rates, after, _EXPONENTS["after"]),
            },
        }
    return out


def analysis_jumps(params: Mapping[str, Any]) -> dict[str, dict[str, float] | None]:
    """The exact analysis' jumps (``analyze()["jumps"]``): ``up`` leaves the lowest branch as τ
    rises (A -> B), ``down`` returns to it as τ falls (D -> C); keys ``tau``,
    ``omega_before``, ``omega_after``."""
    return ra.analyze(analysis_params(model_params(params)))["jumps"]


def jump_comparison(sweeps: Sequence[DriveSweep]) -> dict[str, Any]:
    """:func:`detect_jumps` beside the analysis' jumps, with relative errors
    (simulated r -> 0 − analysis)/analysis of both τ estimates (against the analysis' τ) and of
    both speeds."""
    sim = detect_jumps(sweeps)
    an = analysis_jumps(sweeps[0].params)
    for direction in ("up", "down"):
        ref = an[direction]
        if ref is None:
            raise ValueError(f"the analysis has no {direction} jump for these parameters")
        ex = sim[direction]["extrapolated"]
        sim[direction]["analysis"] = dict(ref)
        sim[direction]["rel_error"] = {
            "tau_jump": (ex["tau_jump"] - ref["tau"]) / ref["tau"],
            "tau_fold": (ex["tau_fold"] - ref["tau"]) / ref["tau"],
            "omega_before": (ex["omega_before"] - ref["omega_before"]) / ref["omega_before"],
            "omega_after": (ex["omega_after"] - ref["omega_after"]) / ref["omega_after"],
        }
    return sim


# ---------------------------------------------------------------------------------------------
# Tables
# ---------------------------------------------------------------------------------------------


def _cell(v: Any, fmt: str | None) -> str:
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if fmt is not None and isinstance(v, (int, float)):
        return format(v, fmt)
    return str(v)


def markdown_table(rows: Sequence[Mapping[str, Any]], columns: Sequence[tuple[str, str, str]]
                   ) -> str:
    """A Markdown table of ``rows``; ``columns`` are (key, header, format spec or "")."""
    head = "| " + " | ".join(h for _, h, _ in columns) + " |"
    rule = "|" + "|".join("---" for _ in columns) + "|"
    body = ["| " + " | ".join(_cell(r.get(k), f or None) for k, _, f in columns) + " |"
            for r in rows]
    return "\n".join([head, rule, *body])


RUNUP_COLUMNS = (
    ("tau", "τ", "g"), ("omega_sim", "Ω_sim [rad/s]", ".4f"), ("drift", "drift [rad/s]", ".1e"),
    ("state", "simulation", ""), ("regime_of", "ends on regime", ""),
    ("omega_analysis", "lowest Ω* analysis [rad/s]", ".4f"), ("state_analysis", "analysis", ""),
    ("rel_error", "rel. error", "+.2e"), ("agree", "agree", ""),
)


def runup_markdown(rows: Sequence[Mapping[str, Any]]) -> str:
    """The run-up table (:func:`runup_table`) as Markdown, τ per row; "ends on regime" is
    "k of n", the regime nearest the simulated speed counted from the slowest."""
    rows = [{**r, "regime_of": f"{r['regime_sim']} of {r['regimes']}"} for r in rows]
    return markdown_table(rows, RUNUP_COLUMNS)


def jump_rows(comparison: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Rows of the jump table: per direction, one per rate, then r -> 0, analysis, error."""
    rows = []
    labels = {"up": "τ up (A → B)", "down": "τ down (D → C)"}
    keys = ("tau_jump", "tau_fold", "omega_before", "omega_after")
    for d in ("up", "down"):
        c = comparison[d]
        for k, r in enumerate(comparison["rates"]):
            rows.append({"sweep": labels[d], "source": f"engine, r = {r:g} /s",
                         **{key: c[key][k] for key in keys}})
        rows.append({"sweep": labels[d], "source": "engine, r → 0", **c["extrapolated"]})
        if "analysis" in c:
            an, er = c["analysis"], c["rel_error"]
            rows.append({"sweep": labels[d], "source": "exact analysis", "tau_jump": an["tau"],
                         "tau_fold": an["tau"], "omega_before": an["omega_before"],
                         "omega_after": an["omega_after"]})
            rows.append({"sweep": labels[d], "source": "rel. error (r → 0)",
                         **{key: f"{er[key]:+.2%}" for key in keys}})
    return rows


JUMP_COLUMNS = (("sweep", "sweep", ""), ("source", "source", ""),
                ("tau_jump", "τ at max dΩ/dτ", ".4f"), ("tau_fold", "τ at the fold", ".4f"),
                ("omega_before", "Ω before [rad/s]", ".3f"),
                ("omega_after", "Ω after [rad/s]", ".3f"))


def jump_markdown(comparison: Mapping[str, Any]) -> str:
    """The jump comparison (:func:`jump_comparison`) as Markdown."""
    return markdown_table(jump_rows(comparison), JUMP_COLUMNS)


# ---------------------------------------------------------------------------------------------
# Figures
# ---------------------------------------------------------------------------------------------


def _save(fig, path: str | Path) -> Path:
    return write_atomic(path, lambda f: fig.savefig(f, format="png", dpi=110))


def _speed_range(lo: float, hi: float) -> np.ndarray:
    """Speeds [rad/s] for the analytical curves: steps far below the narrowest half-width
    (n2 = 0.49 rad/s at ω2 with the paper's data)."""
    return np.linspace(lo, hi, max(2000, int(200 * (hi - lo))))


def plot_fig5(runups: Sequence[tuple[str, Result]], sweep: DriveSweep, path: str | Path) -> Path:
    """Fig. 5 style: Ω(t) of run-ups from rest and of a drive sweep (τ(t) on a second axis),
    and the vibration amplitude against the per-revolution speed over the exact steady-state
    amplitude of the analysis.

    The amplitude is the distance of the rotor mass centre from the stator, |(q2 − q1, q3)|:
    from the engine its largest sampled value in each revolution, from the analysis the
    semi-major axis of its steady orbit at constant speed
    (``steady_state_amplitudes()["rel_max"]``, which tends to e as Ω -> 0). For the run-ups it
    is divided by e: at constant speed the response is linear in e, so one analytical curve
    serves every e.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12.0, 8.5), constrained_layout=True)
    (a_t, s_t), (a_w, s_w) = fig.subplots(2, 2)
    w_top = 0.0
    for k, (label, res) in enumerate(runups):
        p = model_params(res.meta.get("params"))
        rev = revolutions(res)
        col = f"C{k}"
        a_t.plot(res.t, res.coord("q4", 1), color=col, lw=0.8, label=label)
        a_w.plot(rev.omega, rev.amplitude / p["e"], ".", color=col, ms=2.5,
                 label=f"engine: {label}")
        a_t.axhline(omega_1(p), color="k", ls="--", lw=0.7)
        w_top = max(w_top, 1.05 * float(rev.omega.max()))
    if runups:
        p = model_params(runups[0][1].meta.get("params"))
        Om = _speed_range(0.3, w_top)
        amp = ra.steady_state_amplitudes(Om, analysis_params(p))["rel_max"] / p["e"]
        a_w.plot(Om, amp, "k-", lw=1.0, label="analysis (steady state at constant Ω)")
    a_t.text(0.99, 0.02, "dashed: ω1", transform=a_t.transAxes, ha="right", fontsize=8)
    a_t.set(xlabel="t [s]", ylabel="Ω [rad/s]", title="run-ups from rest")
    a_t.legend(fontsize=8)
    a_w.set(xlabel="Ω [rad/s]", ylabel="rotor centre from stator / e [-]",
            title="vibration amplitude during the run-ups (one point per revolution)")
    a_w.legend(fontsize=8, markerscale=4)
    a_w.grid(alpha=0.3)

    res, rev, rp = sweep.result, sweep.rev, sweep.ramp
    p = sweep.params
    s_t.plot(res.t, res.coord("q4", 1), color="C3", lw=0.8, label="Ω (engine)")
    s_t.axhline(omega_1(p), color="k", ls="--", lw=0.7)
    ax_tau = s_t.twinx()
    ax_tau.plot(res.t, rp.tau(res.t), color="0.5", lw=0.8)
    ax_tau.set_ylabel("τ (grey)")
    s_t.set(xlabel="t [s]", ylabel="Ω [rad/s]",
            title=f"drive sweep τ = {rp.tau_start:g} → {rp.tau_peak:g} → {rp.tau_end:g} at "
                  f"{rp.rate:g} /s, e = {p['e']:g} m")
    for d, col in (("up", "C0"), ("down", "C1")):
        idx = _leg(sweep, d)
        s_w.plot(rev.omega[idx], rev.amplitude[idx] * 1e3, ".", color=col, ms=1.5,
                 label=f"engine, τ {'rising' if d == 'up' else 'falling'}")
    Om = _speed_range(0.3, 1.05 * rev.omega.max())
    amp = ra.steady_state_amplitudes(Om, analysis_params(p))["rel_max"]
    s_w.plot(Om, amp * 1e3, "k-", lw=1.0, label="analysis (steady state at constant Ω)")
    s_w.set(xlabel="Ω [rad/s]", ylabel="rotor centre from stator [mm]",
            title="vibration amplitude during the sweep")
    s_w.legend(fontsize=8, markerscale=6)
    s_w.grid(alpha=0.3)
    fig.suptitle("rotor_column in the engine against the exact analysis (Fig. 5 style)")
    return _save(fig, path)


def plot_fig3(sweeps: Sequence[DriveSweep], comparison: Mapping[str, Any] | None,
              path: str | Path) -> Path:
    """Fig. 3 style: the simulated sweeps over the analysis.

    Top: vibration amplitude against Ω (engine per revolution; analysis ``rel_max``). Bottom:
    the operating points of the engine, (Ω̄, M_d = 300 τ(t) − k_d Ω̄), over the analytical
    common resistance L(Ω) = M_c + ΔL and the motor lines M_d(Ω) at the analysis' jump levels;
    a quasi-static sweep follows L on the stable branches and jumps along a motor line. For
    the slowest sweep also M_d − J_C dΩ̄/dt (:func:`demand` − k_d Ω̄), the resistance the rotor
    meets, inertia removed. The jump points of the analysis (A → B, D → C) and of the engine
    extrapolated to r -> 0 are marked.
    """
    from matplotlib.figure import Figure

    p = sweeps[0].params
    ap = analysis_params(p)
    fig = Figure(figsize=(9.0, 9.5), constrained_layout=True)
    ax1, ax2 = fig.subplots(2, 1, sharex=True, height_ratios=[1.0, 1.5])
    w_max = max(float(s.rev.omega.max()) for s in sweeps) * 1.05
    Om = _speed_range(0.5, w_max)
    ax1.plot(Om, ra.steady_state_amplitudes(Om, ap)["rel_max"] * 1e3, "k-", lw=1.5,
             label="analysis")
    L = ra.common_resistance(Om, ap)
    ax2.plot(Om, L, "k-", lw=2.0, label="L = M_c + ΔL (analysis)")
    ax2.plot(Om, ra.resistant_torque(Om, ap), color="0.6", lw=1.0, label="M_c")
    plotted: list[float] = []
    for k, s in enumerate(sorted(sweeps, key=lambda s: -s.ramp.rate)):
        rev = s.rev
        for d, marker in (("up", "."), ("down", "x")):
            idx = _leg(s, d)
            col = f"C{k}"
            lab = f"engine r = {s.ramp.rate:g} /s, τ {'rising' if d == 'up' else 'falling'}"
            ax1.plot(rev.omega[idx], rev.amplitude[idx] * 1e3, marker, color=col, ms=2)
            md = M0_PER_TAU * rev.tau[idx] - p["k_d"] * rev.omega[idx]
            plotted += [float(md.min()), float(md.max())]
            ax2.plot(rev.omega[idx], md, marker, color=col, ms=2, label=lab)
    slow = min(sweeps, key=lambda s: s.ramp.rate)
    legs = np.concatenate([_leg(slow, "up"), _leg(slow, "down")])
    ax2.plot(slow.rev.omega[legs], (demand(slow) - p["k_d"] * slow.rev.omega)[legs], ".",
             color="0.25", ms=2.0, zorder=4,
             label=f"engine r = {slow.ramp.rate:g} /s: 300 τ − k_d Ω̄ − J_C dΩ̄/dt (≈ L)")
    an = analysis_jumps(p)
    for d, names in (("up", ("A", "B")), ("down", ("D", "C"))):
        j = an[d]
        if j is None:
            continue
        ax2.plot(Om, M0_PER_TAU * j["tau"] - p["k_d"] * Om, "--", color="m", lw=0.8)
        for w, lab in zip((j["omega_before"], j["omega_after"]), names, strict=True):
            y = M0_PER_TAU * j["tau"] - p["k_d"] * w
            ax2.plot(w, y, "o", mfc="white", mec="m", ms=8, zorder=6)
            ax2.annotate(lab, (w, y), textcoords="offset points", xytext=(6, 6), color="m",
                         fontweight="bold")
        if comparison is not None:
            ex = comparison[d]["extrapolated"]
            for w in (ex["omega_before"], ex["omega_after"]):
                ax2.plot(w, M0_PER_TAU * ex["tau_fold"] - p["k_d"] * w, "+", color="k", ms=12,
                         mew=1.5, zorder=7)
    ax2.plot([], [], "o", mfc="white", mec="m", label="jumps, analysis (dashed: M_d at τ_jump)")
    if comparison is not None:
        ax2.plot([], [], "+", color="k", ms=10, label="jumps, engine r → 0")
    lo, hi = min(plotted), max(plotted)
    ax2.set_ylim(lo - 0.1 * (hi - lo), hi + 0.45 * (hi - lo))
    ax2.set_xlim(0.5 * min(float(s.rev.omega[_leg(s, 'up')].min()) for s in sweeps), w_max)
    ax1.plot([], [], ".", color="C0", label="engine, one point per revolution "
             "(colours and markers as below)")
    ax1.set(ylabel="rotor centre from stator [mm]",
            title=f"quasi-static drive sweeps, e = {p['e']:g} m: engine over the analysis")
    ax1.legend(fontsize=8)
    ax1.grid(alpha=0.3)
    ax2.set(xlabel="Ω [rad/s]", ylabel="torque [N·m]")
    ax2.legend(fontsize=7, loc="upper left")
    ax2.grid(alpha=0.3)
    return _save(fig, path)


def plot_runups(tables: Mapping[float, Sequence[Mapping[str, Any]]], path: str | Path,
                zoom: tuple[float, float] = (1.7, 3.5)) -> Path:
    """Where run-ups from rest end, against τ, for each e of ``tables`` (rows of
    :func:`runup_table`): the engine (markers) over the analysis' lowest stationary regime
    (lines, on a fine τ grid), with ω1. Right: the τ range ``zoom`` with every stationary regime
    of the largest e (dark grey: stable, light grey: unstable)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12.0, 5.0), constrained_layout=True)
    ax, az = fig.subplots(1, 2)
    w1 = None
    for k, (e, rows) in enumerate(sorted(tables.items())):
        col = f"C{k}"
        taus = np.array([r["tau"] for r in rows])
        p = model_params(e=e)
        for a, (lo, hi) in ((ax, (taus.min(), taus.max())), (az, zoom)):
            fine = np.linspace(lo, hi, 300)
            w_an = [ra.stationary_regimes(analysis_params({**p, "tau": float(t)}))[0]["omega"]
                    for t in fine]
            a.plot(fine, w_an, "-", color=col, lw=1.2,
                   label=f"analysis, lowest regime, e = {e:g} m")
            sel = (taus >= lo) & (taus <= hi)
            a.plot(taus[sel], np.array([r["omega_sim"] for r in rows])[sel], "o", color=col,
                   mfc="none", label=f"engine run-ups, e = {e:g} m")
        w1 = rows[0]["omega_1"]
    e_max = max(tables)
    p = model_params(e=e_max)
    fine = np.linspace(*zoom, 400)
    pts = {True: ([], []), False: ([], [])}
    for t in fine:
        for r in ra.stationary_regimes(analysis_params({**p, "tau": float(t)})):
            pts[r["stable"]][0].append(t)
            pts[r["stable"]][1].append(r["omega"])
    az.plot(*pts[True], ".", color="0.45", ms=1.5)
    az.plot(*pts[False], ".", color="0.75", ms=1.0)
    az.plot([], [], "-", color="0.45", lw=2, label=f"stable regimes, e = {e_max:g} m")
    az.plot([], [], "-", color="0.75", lw=2, label=f"unstable regimes, e = {e_max:g} m")
    for a in (ax, az):
        if w1 is not None:
            a.axhline(w1, color="k", ls="--", lw=0.8, label=f"ω1 = {w1:.3f} rad/s")
        a.set(xlabel="τ (M0 = 300 τ N·m)", ylabel="speed where the run-up ends [rad/s]")
        a.grid(alpha=0.3)
    ax.set_title("run-ups from rest: captured below ω1, or passed")
    az.set_title(f"τ = {zoom[0]:g} … {zoom[1]:g}: the regimes of e = {e_max:g} m")
    az.set_xlim(*zoom)
    ax.legend(fontsize=8)
    az.legend(fontsize=7, loc="upper left")
    return _save(fig, path)


# ---------------------------------------------------------------------------------------------
# Entry point
# ---------------------------------------------------------------------------------------------


def _jsonable_rows(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    return [{k: (v.item() if isinstance(v, np.generic) else v) for k, v in r.items()}
            for r in rows]


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m mbs.sommerfeld``: the run-up tables for e = 0.002 and 0.02 m, the jump
    comparison for e = 0.02 m and the figures, into ``--out`` (``sommerfeld.md``,
    ``sommerfeld.json``) and ``--img`` (``sommerfeld_*.png``)."""
    ap = argparse.ArgumentParser(prog="python -m mbs.sommerfeld",
                                 description="Engine run-ups and drive sweeps of rotor_column "
                                             "against the exact analysis.")
    ap.add_argument("--out", default="out/sommerfeld", help="directory of the tables")
    ap.add_argument("--img", default=None, help="directory of the figures (default: --out)")
    ap.add_argument("--taus", default=None,
                    help="τ grid of the run-ups, START:STOP:N or v1,v2,... (default: "
                         "RUNUP_TAUS, 1.7:17:10 and for e = 0.02 m also the coexistence ranges)")
    ap.add_argument("--t-end", type=float, default=40.0, help="run-up length [s] (default 40)")
    ap.add_argument("--rates", default=",".join(f"{r:g}" for r in DEFAULT_RATES),
                    help="ramp rates of the sweeps [1/s], comma-separated")
    args = ap.parse_args(argv)
    grids = dict(RUNUP_TAUS)
    try:
        if args.taus is not None and ":" in args.taus:
            a, b, n = args.taus.split(":")
            grids = dict.fromkeys(grids, tuple(np.linspace(float(a), float(b), int(n))))
        elif args.taus is not None:
            grids = dict.fromkeys(grids, tuple(float(x) for x in args.taus.split(",")))
        rates = [float(x) for x in args.rates.split(",")]
    except ValueError:
        ap.error(f"--taus must be START:STOP:N or v1,v2,..., --rates r1,r2,...; got "
                 f"{args.taus!r}, {args.rates!r}")
    if len(rates) < 2:
        ap.error(f"--rates needs two or more rates, got {args.rates!r}")
    out = Path(args.out)
    img = Path(args.img) if args.img else out
    tables = {e: runup_table(taus, e, args.t_end) for e, taus in grids.items()}
    sweeps = [drive_sweep(r, e=0.02) for r in rates]
    comp = jump_comparison(sweeps)
    runups = [(f"e = {e:g} m, τ = 1.7", runup(args.t_end, e=e, tau=1.7)) for e in (0.002, 0.02)]
    figs = [plot_runups(tables, img / "sommerfeld_runups.png"),
            plot_fig5(runups, min(sweeps, key=lambda s: s.ramp.rate), img / "sommerfeld_fig5.png"),
            plot_fig3(sweeps, comp, img / "sommerfeld_fig3.png")]
    text = []
    for e, rows in tables.items():
        text += [f"## Run-ups from rest, e = {e:g} m ({args.t_end:g} s)", "",
                 runup_markdown(rows), ""]
    text += ["## Jumps, e = 0.02 m: quasi-static sweeps against the analysis", "",
             jump_markdown(comp), ""]
    write_atomic(out / "sommerfeld.md", lambda f: f.write("\n".join(text).encode()))
    write_json_atomic(out / "sommerfeld.json",
                      {"runups": {str(e): _jsonable_rows(r) for e, r in tables.items()},
                       "jumps": comp})
    print("\n".join(text))
    for f in figs:
        print(f"wrote {f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
