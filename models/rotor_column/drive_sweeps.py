"""Quasi-static sweeps of the drive level of ``rotor_column`` in the engine, and the jumps of the
speed found in them, extrapolated to zero ramp rate, against the exact analysis' jumps
(``docs/sommerfeld.md``).

The drive is τ(t), held, then rising and falling at a constant rate (:class:`TriangularRamp`):
the constant part ``300 τ(t)`` is a numba user force on ``q4`` and the rest, ``−k_d Ω − k_c Ω²``,
the model's own coordinate force with ``M0 = 0``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np

from mbs.base.signatures import USER_FORCE_SIGNATURE
from mbs.solve.result import Result
from mbs.solve.simulate import simulate

from . import build
from . import equations as ra
from .parameters import M0_PER_TAU
from .runups import Revolutions, analysis_params, model_params, revolutions

#: Default sweep: hold τ = 1.55 for 30 s from rest, up to 2.45, down to 1.55. It spans the first
#: coexistence range of e = 0.02 m, τ ∈ (1.854, 2.199), with room for the delayed jumps, and
#: stays below the ω2 folds (τ ≥ 2.90).
DEFAULT_SWEEP = {"tau_start": 1.55, "tau_peak": 2.45, "tau_end": 1.55, "t_hold": 30.0}
# Exponents of the rate r in the expansions used to extrapolate a sweep to r -> 0. Near a
# saddle-node fold (normal form x' = μ(t) + x², μ' ∝ r) the jump is delayed in τ by C r^(2/3),
# plus D r from the transit to the steepest point; the rotor passes the fold accelerating at
# Ω' ∝ r^(2/3), so the vibration, which lags the speed by its decay time, misreads the
# resistance there by ∝ r^(2/3); on a regular branch the speed lags by ∝ r.
_EXPONENTS = {"jump": (0.0, 2.0 / 3.0, 1.0), "fold": (0.0, 2.0 / 3.0), "after": (0.0, 1.0)}
#: Half-width [rad/s] of the speed window of the quadratic fit that locates a fold on the
#: simulated stationary curve (:func:`detect_fold`).
FOLD_HALFWIDTH = 0.2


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
    base = {**p, "tau": 0.0}
    index = build(**base).compile().v_names.index("q4")
    model = build(**base)
    model.add_user_force(ramp.user_force(index, M0_PER_TAU))
    res = simulate(model.compile(), ramp.t_stop, dt_out=dt_out, rtol=rtol, atol=rtol * 1e-2)
    if not res.success:
        raise RuntimeError(f"drive sweep at rate {rate} failed: {res.message}")
    return DriveSweep(ramp=ramp, params=p, result=res, rev=revolutions(res, ramp))


def leg_indices(sweep: DriveSweep, direction: str) -> np.ndarray:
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
    idx = leg_indices(sweep, direction)
    w, tau = sweep.rev.omega[idx], sweep.rev.tau[idx]
    slope = np.diff(w) / np.diff(tau)
    k = int(np.argmax(np.abs(slope)))
    return {"tau": float(0.5 * (tau[k] + tau[k + 1])), "slope": float(slope[k]),
            "index": int(idx[k]), "omega": float(0.5 * (w[k] + w[k + 1]))}


def leg_speed(sweep: DriveSweep, direction: str, tau: float) -> float:
    """Speed [rad/s] of the ``direction`` leg at drive level ``tau``, before that leg's jump:
    on the branch that the leg follows there (linear interpolation in τ)."""
    idx = leg_indices(sweep, direction)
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
    idx = leg_indices(sweep, direction)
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
