"""Engine run-ups of ``rotor_column`` from rest, measured per revolution and set beside the exact
analysis (``docs/sommerfeld.md``).

Speeds are measured per revolution of the rotor, ``Ω̄_k = 2π / (t_{k+1} − t_k)`` with ``t_k`` the
time at which ``q4 = 2πk``: the mean over a revolution removes the ripple that the 2Ω part of the
vibration torque puts on the speed, so that the simulated speed is comparable with the averaged
one of the analysis.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from mbs.solve.result import Result
from mbs.solve.simulate import simulate

from . import PARAMETERS, build
from . import equations as ra
from .parameters import SHARED_KEYS

#: Settling test of a run-up: the last ``SETTLE_WINDOW`` seconds [s] are split in two halves, and
#: the run-up is settled when the mean speeds of the halves differ by at most
#: ``SETTLE_TOL`` × the mean speed.
SETTLE_WINDOW = 5.0
SETTLE_TOL = 1e-3


# ---------------------------------------------------------------------------------------------
# Parameters and per-revolution measurements
# ---------------------------------------------------------------------------------------------


def model_params(params: Mapping[str, Any] | None = None, **overrides: Any) -> dict[str, float]:
    """The resolved parameters of ``rotor_column`` (defaults, then ``params``, then
    ``overrides``); unknown names raise ``KeyError`` with the valid names."""
    merged = {**dict(params or {}), **overrides}
    out = {k: float(v[0]) for k, v in PARAMETERS.items()}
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
    """The subset of model parameters that the analysis (:mod:`.equations`) takes."""
    return {k: float(params[k]) for k in SHARED_KEYS if k in params}


def omega_1(params: Mapping[str, float]) -> float:
    """First natural frequency ω1 [rad/s] (Eq. 4), the speed below which a rotor is captured."""
    return float(ra.modal_data(analysis_params(params)).omega[0])


class DriveLevel(Protocol):
    """A drive level τ(t) [-] of the time t [s], e.g. :class:`drive_sweeps.TriangularRamp`."""

    def tau(self, t: np.ndarray | float) -> np.ndarray:
        """τ at the times ``t`` [s]."""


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


def revolutions(result: Result, ramp: DriveLevel | None = None) -> Revolutions:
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
    cm = build(**p).compile()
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
    (``equations.analyze``): ``omega_analysis`` = the lowest stationary regime (where the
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
