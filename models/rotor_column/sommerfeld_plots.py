"""Figures of the Sommerfeld checks in the manner of the paper's Figs. 5 and 3: the engine's
run-ups and drive sweeps over the analytical curves (``docs/sommerfeld.md``)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mbs.solve.result import Result, write_atomic

from . import equations as ra
from .drive_sweeps import DriveSweep, analysis_jumps, demand, leg_indices
from .parameters import M0_PER_TAU
from .runups import analysis_params, model_params, omega_1, revolutions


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
    from matplotlib.figure import Figure  # lazy: plotting is optional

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
        idx = leg_indices(sweep, d)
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
    from matplotlib.figure import Figure  # lazy: plotting is optional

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
            idx = leg_indices(s, d)
            col = f"C{k}"
            lab = f"engine r = {s.ramp.rate:g} /s, τ {'rising' if d == 'up' else 'falling'}"
            ax1.plot(rev.omega[idx], rev.amplitude[idx] * 1e3, marker, color=col, ms=2)
            md = M0_PER_TAU * rev.tau[idx] - p["k_d"] * rev.omega[idx]
            plotted += [float(md.min()), float(md.max())]
            ax2.plot(rev.omega[idx], md, marker, color=col, ms=2, label=lab)
    slow = min(sweeps, key=lambda s: s.ramp.rate)
    legs = np.concatenate([leg_indices(slow, "up"), leg_indices(slow, "down")])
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
    ax2.set_xlim(0.5 * min(float(s.rev.omega[leg_indices(s, 'up')].min()) for s in sweeps), w_max)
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
    from matplotlib.figure import Figure  # lazy: plotting is optional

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
