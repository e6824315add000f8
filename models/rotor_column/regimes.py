"""Stationary regimes of the rotor on the column, their stability (static criterion of
non-ideal sources), fold points, the tau ranges where several regimes coexist and the jumps for a
quasi-static increase and decrease of tau (Eq. 8 and Fig. 3), for either model of the vibration
resistance: the exact steady state (``EXACT``) or the averaging formulas (``AVERAGING``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any, NamedTuple

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from .modal import (
    averaging_amplitudes,
    driving_torque,
    modal_data,
    resistant_torque,
    vibration_resistance_averaging,
    vibration_resistance_averaging_slope,
)
from .parameters import RotorParams, as_rotor
from .steady_state import (
    steady_state_amplitudes,
    vibration_resistance_exact,
    vibration_resistance_exact_slope,
)

# ---------------------------------------------------------------------------------------------
# Stationary regimes, stability, folds and jumps
# ---------------------------------------------------------------------------------------------


class Resistance(NamedTuple):
    """A model of the vibration resistance Delta L(Omega): its torque, slope and amplitudes."""

    name: str
    torque: Callable[[Any, RotorParams], np.ndarray]  # Delta L [N·m]
    slope: Callable[[Any, RotorParams], np.ndarray]  # d Delta L / d Omega [N·m·s]
    amplitudes: Callable[[Any, RotorParams], dict[str, np.ndarray]]  # [m]


#: The exact steady-state resistance (whole speed range).
EXACT = Resistance(
    "exact", vibration_resistance_exact, vibration_resistance_exact_slope, steady_state_amplitudes
)
#: The averaging formulas, Eq. 7 summed over the three resonances.
AVERAGING = Resistance(
    "averaging",
    vibration_resistance_averaging,
    vibration_resistance_averaging_slope,
    averaging_amplitudes,
)


def common_resistance(
    Omega: np.ndarray | float,
    p: RotorParams | Mapping[str, Any] | None = None,
    resistance: Resistance = EXACT,
) -> np.ndarray:
    """Common resistant torque L(Omega) = M_c(Omega) + Delta L(Omega) [N·m] (Eq. 8, corrected).

    CORRECTION: Eq. 8 prints [(1 - z²) + nu_i²] where Eq. 7 has [(1 - z)² + nu_i²]; the two
    equations are the same resistance, so the form of Eq. 7 is used.
    """
    p = as_rotor(p)
    return resistant_torque(Omega, p) + resistance.torque(Omega, p)


def net_torque(
    Omega: np.ndarray | float,
    p: RotorParams | Mapping[str, Any] | None = None,
    resistance: Resistance = EXACT,
) -> np.ndarray:
    """Mean torque accelerating the rotor, M_d - M_c - Delta L [N·m]; zero at stationary regimes."""
    p = as_rotor(p)
    return driving_torque(Omega, p) - common_resistance(Omega, p, resistance)


def _demand(Om, p: RotorParams, resistance: Resistance):
    """h(Omega) = k_d Omega + k_c Omega² + Delta L [N·m]: stationary where h = M0 (tau-free)."""
    return p.k_d * Om + p.k_c * Om**2 + resistance.torque(Om, p)


def _demand_slope(Om, p: RotorParams, resistance: Resistance):
    return p.k_d + 2.0 * p.k_c * Om + resistance.slope(Om, p)


def ideal_speed(p: RotorParams, tau: float | None = None) -> float:
    """Speed where M_d = M_c without vibrations [rad/s]; every stationary regime lies below it."""
    m0 = p.M0_per_tau * (p.tau if tau is None else tau)
    if p.k_c == 0.0:
        return m0 / p.k_d
    return 2.0 * m0 / (p.k_d + math.sqrt(p.k_d**2 + 4.0 * p.k_c * m0))


def speed_grid(p: RotorParams, omega_max: float, n_uniform: int = 3000) -> np.ndarray:
    """Uniform grid on (0, omega_max] refined to n_i/20 within 12 n_i of each resonance."""
    md = modal_data(p)
    parts = [np.linspace(omega_max / n_uniform, omega_max, n_uniform)]
    for w, n in zip(md.omega, md.n, strict=True):
        lo, hi = max(w - 12.0 * n, omega_max * 1e-6), min(w + 12.0 * n, omega_max)
        if lo < hi:
            parts.append(np.linspace(lo, hi, 481))
    return np.unique(np.concatenate(parts))


def fold_points(
    p: RotorParams | Mapping[str, Any] | None = None,
    resistance: Resistance = EXACT,
    omega_max: float | None = None,
) -> list[dict[str, float | str]]:
    """Folds of the stationary curve: local extrema of h(Omega) = k_d Omega + M_c + Delta L.

    At a fold d/dOmega[M_d - M_c - Delta L] = 0 and two regimes merge. Each item has ``omega``
    [rad/s], ``tau`` (= h/M0_per_tau, the tau at which the fold is met) and ``kind``: ``"max"``
    (end of a stable branch for increasing tau) or ``"min"`` (for decreasing tau). Searched on
    (0, omega_max], default max(2 omega_2, 1.05 x the speed without vibrations).
    """
    p = as_rotor(p)
    if omega_max is None:
        omega_max = max(2.0 * modal_data(p).omega[1], 1.05 * ideal_speed(p))
    grid = speed_grid(p, omega_max)
    dh = _demand_slope(grid, p, resistance)
    out: list[dict[str, float | str]] = []
    for k in np.nonzero(np.sign(dh[:-1]) * np.sign(dh[1:]) < 0)[0]:
        w = brentq(
            lambda x: float(_demand_slope(x, p, resistance)), grid[k], grid[k + 1], xtol=1e-12
        )
        out.append(
            {
                "omega": float(w),
                "tau": float(_demand(w, p, resistance) / p.M0_per_tau),
                "kind": "max" if dh[k] > 0 else "min",
            }
        )
    return out


def _monotone_roots(
    target: float, p: RotorParams, resistance: Resistance, edges: list[float]
) -> list[float]:
    """Roots of h(Omega) = target, one at most in each interval between consecutive edges."""
    roots = []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        ha = float(_demand(a, p, resistance)) - target
        hb = float(_demand(b, p, resistance)) - target
        if ha == 0.0:
            roots.append(a)
        elif ha * hb < 0.0:
            roots.append(
                brentq(
                    lambda x: float(_demand(x, p, resistance)) - target, a, b, xtol=1e-12
                )
            )
    if float(_demand(edges[-1], p, resistance)) == target:
        roots.append(edges[-1])
    return sorted(set(roots))


def stationary_regimes(
    p: RotorParams | Mapping[str, Any] | None = None, resistance: Resistance = EXACT
) -> list[dict[str, Any]]:
    """Stationary speeds Omega* where M_d = M_c + Delta L, with their stability.

    The curve h(Omega) = k_d Omega + M_c + Delta L is split at its folds into monotone pieces,
    each holding at most one root of h = M0 (polished by brentq). Stable iff
    d/dOmega[M_d - M_c - Delta L] < 0 at Omega* (static criterion of non-ideal sources).
    Each item: ``omega`` [rad/s], ``z`` = Omega*/omega_1, ``stable``, ``slope`` [N·m·s],
    ``resistance`` Delta L [N·m], ``vibration_torque`` <L_vib> = -Delta L [N·m], ``amplitudes``
    [m] from the same resistance model. Sorted by speed; all lie below the speed without
    vibrations because Delta L >= 0.
    """
    p = as_rotor(p)
    w_top = 1.05 * ideal_speed(p)
    folds = [f["omega"] for f in fold_points(p, resistance, omega_max=w_top)]
    edges = [0.0, *folds, w_top]
    w1 = modal_data(p).omega[0]
    out = []
    for w in _monotone_roots(p.M0_per_tau * p.tau, p, resistance, edges):
        if w <= 0.0:
            continue
        slope = -float(_demand_slope(w, p, resistance))
        dl = float(resistance.torque(w, p))
        amps = {k: float(v) for k, v in resistance.amplitudes(w, p).items()}
        out.append(
            {
                "omega": float(w),
                "z": float(w / w1),
                "stable": bool(slope < 0.0),
                "slope": slope,
                "resistance": dl,
                "vibration_torque": -dl,
                "amplitudes": amps,
            }
        )
    return out


def _default_omega_max(p: RotorParams) -> float:
    return max(2.0 * modal_data(p).omega[1], 1.05 * ideal_speed(p))


def coexistence_ranges(
    p: RotorParams | Mapping[str, Any] | None = None,
    resistance: Resistance = EXACT,
    omega_max: float | None = None,
) -> list[dict[str, float | int]]:
    """tau intervals in which several stationary regimes coexist.

    The number of roots of h(Omega) = M0 changes only at the fold values of tau; it is counted
    between consecutive fold values, and adjacent intervals with more than one regime are
    merged. Each item: ``tau_min``, ``tau_max`` and ``max_regimes`` (the largest count inside).
    """
    p = as_rotor(p)
    if omega_max is None:
        omega_max = _default_omega_max(p)
    folds = fold_points(p, resistance, omega_max)
    edges = [0.0] + [float(f["omega"]) for f in folds] + [omega_max]
    taus = sorted({float(f["tau"]) for f in folds})
    out: list[dict[str, float | int]] = []
    for lo, hi in zip(taus[:-1], taus[1:], strict=True):
        count = len(_monotone_roots(0.5 * (lo + hi) * p.M0_per_tau, p, resistance, edges))
        if count < 2:
            continue
        if out and out[-1]["tau_max"] == lo:
            out[-1]["tau_max"] = hi
            out[-1]["max_regimes"] = max(int(out[-1]["max_regimes"]), count)
        else:
            out.append({"tau_min": lo, "tau_max": hi, "max_regimes": count})
    return out


def jump_points(
    p: RotorParams | Mapping[str, Any] | None = None,
    resistance: Resistance = EXACT,
    omega_max: float | None = None,
) -> dict[str, list[dict[str, Any]]]:
    """Jumps of the stationary speed for a quasi-static increase and decrease of tau.

    ``up``: start on the lowest branch and increase tau. The branch ends at the next fold
    maximum Omega_a of h (tau = h(Omega_a)/M0_per_tau) and the speed jumps (A -> B of Fig. 3)
    to the smallest Omega > Omega_a with h(Omega) = h(Omega_a); from there the sweep goes on to
    the next maximum. ``down``: start above all folds and decrease tau; the branch ends at the
    next fold minimum Omega_d below and the speed drops (D -> C) to the largest Omega < Omega_d
    with h(Omega) = h(Omega_d). Each jump: ``tau``, ``omega_before``, ``omega_after`` [rad/s]
    and ``resonances``: the 1-based i with |omega_before - omega_i| <= 3 n_i (else the nearest
    omega_i): the resonances whose fold ends the branch.
    Lists are in the order of the sweep (``up`` by increasing, ``down`` by decreasing speed).
    """
    p = as_rotor(p)
    md = modal_data(p)
    if omega_max is None:
        omega_max = _default_omega_max(p)
    folds = fold_points(p, resistance, omega_max)
    fold_w = [float(f["omega"]) for f in folds]
    maxima = [float(f["omega"]) for f in folds if f["kind"] == "max"]
    minima = [float(f["omega"]) for f in folds if f["kind"] == "min"]

    def record(tau: float, before: float, after: float) -> dict[str, Any]:
        dist = np.abs(before - md.omega)
        near = [i + 1 for i in range(3) if dist[i] <= 3.0 * md.n[i]] or [int(np.argmin(dist)) + 1]
        return {"tau": tau, "omega_before": before, "omega_after": after, "resonances": near}

    up: list[dict[str, Any]] = []
    w = 0.0
    top = omega_max
    while any(x > w for x in maxima):
        w_a = min(x for x in maxima if x > w)
        h_a = float(_demand(w_a, p, resistance))
        while float(_demand(top, p, resistance)) <= h_a:  # h grows without bound
            top *= 2.0
        edges = [w_a] + [x for x in fold_w if x > w_a] + [top]
        w_b = min(r for r in _monotone_roots(h_a, p, resistance, edges)
                  if r > w_a * (1.0 + 1e-9))
        up.append(record(h_a / p.M0_per_tau, w_a, float(w_b)))
        w = w_b

    down: list[dict[str, Any]] = []
    w = math.inf
    while any(x < w for x in minima):
        w_d = max(x for x in minima if x < w)
        h_d = float(_demand(w_d, p, resistance))
        edges = [0.0] + [x for x in fold_w if x < w_d] + [w_d]
        w_c = max(r for r in _monotone_roots(h_d, p, resistance, edges)
                  if r < w_d * (1.0 - 1e-9))
        down.append(record(h_d / p.M0_per_tau, w_d, float(w_c)))
        w = w_c
    return {"up": up, "down": down}


def critical_eccentricity(
    p: RotorParams | Mapping[str, Any] | None = None,
    resistance: Resistance = EXACT,
    omega_range: tuple[float, float] | None = None,
) -> dict[str, float]:
    """Smallest eccentricity [m] at which several stationary regimes coexist (a fold appears).

    Delta L is proportional to e², Delta L = e² D(Omega), so h' = k_d + 2 k_c Omega + e² D'
    first vanishes at e_crit² = min over D' < 0 of (k_d + 2 k_c Omega)/(-D'(Omega)).
    ``omega_range`` [rad/s] restricts the search to one resonance zone (default: (0, 2 omega_2]).
    Returns ``e`` [m] (inf if D' >= 0 everywhere) and ``omega`` [rad/s], where the fold is born.
    """
    p = as_rotor(p)
    unit = p._replace(e=1.0)  # D(Omega) = Delta L at e = 1 m
    md = modal_data(unit)
    lo, hi = omega_range if omega_range is not None else (0.0, 2.0 * md.omega[1])
    if not 0.0 <= lo < hi:
        raise ValueError(f"omega_range must satisfy 0 <= lo < hi; got {omega_range!r}")
    grid = speed_grid(unit, hi)
    grid = grid[grid >= lo]

    def ratio(w):
        d = resistance.slope(w, unit)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(d < 0.0, (p.k_d + 2.0 * p.k_c * w) / -d, np.inf)

    r = ratio(grid)
    k = int(np.argmin(r))
    if not np.isfinite(r[k]):
        return {"e": math.inf, "omega": math.nan}
    a, b = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
    best = minimize_scalar(lambda w: float(ratio(w)), bounds=(a, b), method="bounded",
                           options={"xatol": 1e-10})
    w, val = (best.x, best.fun) if best.fun < r[k] else (grid[k], r[k])
    return {"e": float(math.sqrt(val)), "omega": float(w)}
