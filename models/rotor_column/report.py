"""The whole analytical model of the rotor on the column as a JSON-ready summary (``analyze``),
its text (``format_report``) and the Fig. 3-style plot (``plot_sommerfeld``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from mbs.flex.fem import tube_section

from .modal import (
    averaged_amplitude,
    averaged_resistance,
    column_frequencies,
    driving_torque,
    modal_data,
    modal_forcing_as_printed,
    reduced_tip_mass,
    resistant_torque,
    vibration_resistance_averaging,
)
from .parameters import (
    PRINTED,
    ColumnParams,
    RotorParams,
    as_rotor,
    column_params,
    rotor_params,
)
from .regimes import (
    AVERAGING,
    EXACT,
    coexistence_ranges,
    common_resistance,
    ideal_speed,
    jump_points,
    speed_grid,
    stationary_regimes,
)
from .steady_state import steady_state_amplitudes, vibration_resistance_exact

# ---------------------------------------------------------------------------------------------
# Summary
# ---------------------------------------------------------------------------------------------


def _column_report(c: ColumnParams) -> dict[str, Any]:
    sec = tube_section(c.D0, c.D1, c.E, c.rho)
    A, I = sec.A, sec.I
    m0 = c.rho * A
    m_col = m0 * c.L
    w_col = column_frequencies(c.E, I, m0, c.L)
    w_col_paper_m0 = column_frequencies(c.E, I, PRINTED["m0"], c.L)
    coeff_printed = 1.875 * math.sqrt(c.E * I / (m0 * c.L**4))
    m_r = reduced_tip_mass(m_col)
    return {
        "section": {"A": A, "I": I, "m0": m0, "m_col": m_col},
        "omega_col": {
            "printed": PRINTED["omega_col1"],
            "computed": [float(x) for x in w_col],
            "with_printed_m0": float(w_col_paper_m0[0]),
            "printed_formula_without_square": coeff_printed,
        },
        "m_r": {
            "printed": PRINTED["m_r"],
            "computed": m_r,
            "ratio_printed_to_computed": PRINTED["m_r"] / m_r,
        },
        "c1_column": {
            "m_r_computed_omega_col1_sq": m_r * float(w_col[0]) ** 2,
            "m_r_printed_omega_col1_printed_sq": PRINTED["m_r"] * PRINTED["omega_col1"] ** 2,
            "three_EI_over_L3": 3.0 * c.E * I / c.L**3,
        },
        "m1_from_column": m_r + c.m_star,
    }


def analyze(params: Mapping[str, Any] | None = None, **overrides: Any) -> dict[str, Any]:
    """The whole analytical model for the given parameters, as a JSON-ready dict.

    Keys: ``params``; ``omega`` [omega_1, omega_2, omega_3] [rad/s]; ``modes`` (rows in
    (q1, q2, q3)); ``modal_mass`` [kg]; ``n`` [1/s]; ``nu`` [-]; ``f`` and ``f_printed`` [m/s²];
    ``omega_col``, ``m_r``, ``c1_column`` and ``section`` (Eqs. 1-2, printed and computed);
    ``omega_ideal`` (speed without vibrations) [rad/s]; ``stationary`` and
    ``stationary_averaging`` (see ``stationary_regimes``); ``jumps`` = {``up``: the jump that
    leaves the lowest stable branch as tau increases (A -> B), ``down``: the jump that returns
    to it as tau decreases (D -> C)}, each None if there is none; ``jumps_all`` = the whole
    sweeps (see ``jump_points``); the same by averaging in ``jumps_averaging`` and
    ``jumps_averaging_all``; ``coexistence`` (tau ranges with several regimes);
    ``resistance_at_resonance`` (Delta L at each omega_i, exact and by Eq. 7); ``captured``: the
    run-up from rest ends on the lowest stationary regime (the first reached as Omega grows),
    and ``captured`` is True when that regime lies below omega_1.
    """
    p = rotor_params(params, **overrides)
    c = column_params(params, **overrides)
    md = modal_data(p)
    col = _column_report(c)
    w_ideal = ideal_speed(p)

    stationary = stationary_regimes(p, EXACT)
    stationary_avg = stationary_regimes(p, AVERAGING)
    jumps = jump_points(p, EXACT)
    jumps_avg = jump_points(p, AVERAGING)

    def main_jumps(j: dict[str, list[dict[str, Any]]]) -> dict[str, Any]:
        # the jump leaving the lowest branch (increasing tau) and the one returning to it
        keys = ("tau", "omega_before", "omega_after")
        up = {k: j["up"][0][k] for k in keys} if j["up"] else None
        down = {k: j["down"][-1][k] for k in keys} if j["down"] else None
        return {"up": up, "down": down}

    lowest = stationary[0]["omega"] if stationary else None
    return {
        "params": {**p._asdict(), **c._asdict()},
        "omega": [float(x) for x in md.omega],
        "modes": md.u.tolist(),
        "modal_mass": [float(x) for x in md.M],
        "n": [float(x) for x in md.n],
        "nu": [float(x) for x in md.nu],
        "f": [float(x) for x in md.f],
        "f_printed": [float(x) for x in modal_forcing_as_printed(p.c2, p.e, md.u, md.M)],
        "f4": md.f4,
        **col,
        "omega_ideal": w_ideal,
        "resistance_at_resonance": {
            "exact": [float(vibration_resistance_exact(w, p)) for w in md.omega],
            "averaging_single": [
                float(averaged_resistance(md.omega[i], md.omega[i], md.f[i], md.g[i], md.f4,
                                          md.nu[i]))
                for i in range(3)
            ],
            "averaging_sum": [float(vibration_resistance_averaging(w, p)) for w in md.omega],
        },
        "stationary": stationary,
        "stationary_averaging": stationary_avg,
        "coexistence": coexistence_ranges(p, EXACT),
        "jumps": main_jumps(jumps),
        "jumps_all": jumps,
        "jumps_averaging": main_jumps(jumps_avg),
        "jumps_averaging_all": jumps_avg,
        "omega_final": lowest,
        "captured": bool(lowest is not None and lowest < md.omega[0]),
    }


def _fmt_regimes(regs: list[dict[str, Any]]) -> list[str]:
    lines = []
    for r in regs:
        a = r["amplitudes"]
        amp = ", ".join(f"{k}={v * 1e3:.3g} mm" for k, v in a.items())
        lines.append(
            f"    Omega* = {r['omega']:9.4f} rad/s (z = {r['z']:.4f})  "
            f"{'stable  ' if r['stable'] else 'UNSTABLE'}  Delta L = {r['resistance']:9.3f} N·m"
        )
        lines.append(f"        {amp}")
    return lines or ["    (none)"]


def _fmt_jump(name: str, j: dict[str, Any] | None) -> str:
    if j is None:
        return f"    {name}: none"
    return (
        f"    {name}: tau = {j['tau']:.4f}: Omega {j['omega_before']:.4f} -> "
        f"{j['omega_after']:.4f} rad/s"
    )


def format_report(result: dict[str, Any]) -> str:
    """Human-readable text of an ``analyze`` result."""
    r = result
    p = r["params"]
    w = r["omega"]
    lines = [
        "Rotor on a flexible column: analytical model (Jivkov & Zahariev 2016, Eqs. 1-9)",
        "  parameters: " + ", ".join(f"{k}={v:g}" for k, v in p.items()),
        "Column (Eqs. 1-2)",
        f"  omega_col = {r['omega_col']['computed'][0]:.3f}, "
        f"{r['omega_col']['computed'][1]:.1f} rad/s (printed {r['omega_col']['printed']}; "
        f"{r['omega_col']['with_printed_m0']:.3f} with the printed m0 = 1.0e3 kg/m)",
        f"  m_r = {r['m_r']['computed']:.1f} kg = m_col/4 (printed {r['m_r']['printed']:.0f} kg, "
        f"{r['m_r']['ratio_printed_to_computed']:.2f}x)",
        "Spectrum and modes (Eqs. 4-5, 8)",
        f"  omega_1 = {w[0]:.4f}, omega_2 = {w[1]:.4f}, omega_3 = {w[2]:.4f} rad/s",
    ]
    for i in range(3):
        lines.append(
            f"  mode {i + 1}: u = {{{', '.join(f'{x:.4g}' for x in r['modes'][i])}}}, "
            f"M = {r['modal_mass'][i]:.5g} kg, nu = {r['nu'][i]:.4f}, f = {r['f'][i]:.4g} m/s²"
        )
    res = r["resistance_at_resonance"]
    lines.append("  Delta L at omega_i [N·m]: exact "
                 + ", ".join(f"{x:.4g}" for x in res["exact"])
                 + "; Eq. 7 single " + ", ".join(f"{x:.4g}" for x in res["averaging_single"])
                 + "; Eq. 7 sum " + ", ".join(f"{x:.4g}" for x in res["averaging_sum"]))
    lines.append(f"Stationary regimes at tau = {p['tau']:g} "
                 f"(speed without vibrations {r['omega_ideal']:.4f} rad/s), exact:")
    lines += _fmt_regimes(r["stationary"])
    lines.append("  by averaging (Eq. 7):")
    lines += _fmt_regimes(r["stationary_averaging"])
    lines.append("Coexistence of several regimes (exact):")
    lines += [f"    tau in ({c['tau_min']:.4f}, {c['tau_max']:.4f}): up to {c['max_regimes']}"
              " regimes" for c in r["coexistence"]]
    if not r["coexistence"]:
        lines.append("    none")
    for title, key in (("exact", "jumps_all"), ("averaging", "jumps_averaging_all")):
        lines.append(f"Jumps for a quasi-static sweep of tau, {title}:")
        for name, label in (("up", "increasing tau (A->B)"), ("down", "decreasing tau (D->C)")):
            for j in r[key][name]:
                near = ", ".join(f"omega_{i}" for i in j["resonances"])
                lines.append(_fmt_jump(f"{label}, near {near}", j))
            if not r[key][name]:
                lines.append(f"    {label}: none")
    fin = r["omega_final"]
    lines.append(
        f"Run-up from rest ends at {fin:.4f} rad/s: "
        + ("CAPTURED below omega_1" if r["captured"] else "passes omega_1")
        if fin is not None
        else "Run-up from rest: no stationary regime"
    )
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------
# Plot
# ---------------------------------------------------------------------------------------------


def plot_sommerfeld(
    params: RotorParams | Mapping[str, Any] | None,
    path: str,
    taus: list[float] | None = None,
    z_max: float | None = None,
) -> str:
    """Fig. 3-style plot saved as PNG at ``path``; returns ``path``.

    Top: amplitudes against z = Omega/omega_1: the stator |q1| (exact) with a_1, a_2 (Eq. 6),
    and the rotor relative to the stator |q2 - q1| (exact) with |g_1| a_1 (Eq. 6, mode 1).
    Bottom: L(z) = M_c + Delta L (exact and Eq. 8), the motor lines M_d(z) for several tau
    (default: the parameters' tau, the jump values and the middle of the first coexistence
    range), stationary regimes (filled: stable, open: unstable) and the jumps A -> B
    (increasing tau) and D -> C (decreasing tau), primed for the later jumps of a sweep.
    """
    from matplotlib.figure import Figure  # lazy: plotting is optional

    p = as_rotor(params)
    md = modal_data(p)
    w1 = md.omega[0]
    if z_max is None:
        z_max = 1.25 * md.omega[1] / w1
    sweeps = jump_points(p, EXACT)
    ups = [j for j in sweeps["up"] if j["omega_before"] < z_max * w1]
    downs = sorted((j for j in sweeps["down"] if j["omega_before"] < z_max * w1),
                   key=lambda j: j["omega_before"])
    Om = np.unique(np.concatenate([np.linspace(1e-3, z_max * w1, 4000),
                                   speed_grid(p, z_max * w1, 10)]))
    z = Om / w1
    if taus is None:
        taus = [p.tau] + [j["tau"] for j in ups + downs]
        coexist = coexistence_ranges(p, EXACT)
        if coexist:
            taus.append(0.5 * (coexist[0]["tau_min"] + coexist[0]["tau_max"]))
        taus = sorted({round(float(t), 4) for t in taus})

    fig = Figure(figsize=(8.5, 9.0), constrained_layout=True)
    ax1, ax2 = fig.subplots(2, 1, sharex=True, height_ratios=[1.0, 1.4])
    amp = steady_state_amplitudes(Om, p)
    ax1.plot(z, amp["q1"] * 1e3, "k-", lw=1.8, label="|q1| stator (exact)")
    ax1.plot(z, amp["rel_x"] * 1e3, "-", color="0.55", lw=1.5,
             label="|q2 - q1| rotor centre rel. stator (exact)")
    for i, style in ((0, "C0--"), (1, "C1--")):
        zi = np.abs(Om / md.omega[i] - 1.0) < 0.35
        a = averaged_amplitude(Om[zi], md.omega[i], md.f[i], md.nu[i])
        ax1.plot(z[zi], a * 1e3, style, label=f"Eq. 6: a{i + 1} (ν{i + 1} = {md.nu[i]:.3f})")
    zi = np.abs(Om / w1 - 1.0) < 0.35
    ax1.plot(z[zi], abs(md.g[0]) * averaged_amplitude(Om[zi], w1, md.f[0], md.nu[0]) * 1e3,
             "C0:", lw=1.8, label="Eq. 6: |g1| a1 (rotor, mode 1)")
    ax1.set_ylabel("amplitude [mm]")
    ax1.set_title(f"Passage through resonance: e = {p.e:g} m, b1 = {p.b1:g}, b2 = {p.b2:g}, "
                  f"b3 = {p.b3:g} N·s/m")
    ax1.legend(fontsize=8, loc="upper left")
    ax1.grid(alpha=0.3)

    L_ex = common_resistance(Om, p, EXACT)
    ax2.plot(z, L_ex, "k-", lw=2.0, label="L = M_c + ΔL (exact)")
    ax2.plot(z, common_resistance(Om, p, AVERAGING), "C3--", lw=1.2, label="L (Eq. 8, averaging)")
    ax2.plot(z, resistant_torque(Om, p), color="0.6", lw=1.0, label="M_c")
    for k, t in enumerate(taus):
        col = f"C{k % 10}"
        pt = p._replace(tau=float(t))
        ax2.plot(z, driving_torque(Om, pt), color=col, lw=0.9, alpha=0.8,
                 label=f"M_d, τ = {t:g}")
        for r in stationary_regimes(pt, EXACT):
            ax2.plot(r["z"], p.M0_per_tau * t - p.k_d * r["omega"], "o", color=col,
                     mfc=col if r["stable"] else "white", ms=6, zorder=5)
    for jlist, labels in ((ups, ("A", "B")), (downs, ("D", "C"))):
        for n, jj in enumerate(jlist):
            prime = "'" * n
            w = np.array([jj["omega_before"], jj["omega_after"]])
            y = p.M0_per_tau * jj["tau"] - p.k_d * w
            ax2.annotate("", xy=(w[1] / w1, y[1]), xytext=(w[0] / w1, y[0]),
                         arrowprops={"arrowstyle": "->", "color": "m", "lw": 1.5})
            for wi, yi, lab, off in zip(w, y, labels, ((5, 6), (-4, -16)), strict=True):
                ax2.annotate(lab + prime, (wi / w1, yi), textcoords="offset points",
                             xytext=off, color="m", fontsize=10, fontweight="bold")
    ax3 = ax2.twinx()  # Delta L alone: visible even when it is small against M_c
    dl_ex = EXACT.torque(Om, p)
    ax3.plot(z, dl_ex, ":", color="k", lw=1.0)
    ax3.plot(z, AVERAGING.torque(Om, p), ":", color="C3", lw=1.0)
    ax3.set_ylim(0.0, 3.0 * float(np.max(dl_ex)) + 1e-12)
    ax3.set_ylabel("ΔL [N·m] (dotted: exact black, Eq. 7 red)")
    ax2.set_xlabel("z = Ω / ω1")
    ax2.set_ylabel("torque [N·m]")
    ax2.set_ylim(0.0, 1.1 * max(float(np.max(L_ex)), p.M0_per_tau * max(taus)))
    ax2.set_xlim(0.0, z_max)
    ax2.legend(fontsize=7, ncol=2, loc="upper left")
    ax2.grid(alpha=0.3)
    fig.savefig(path, dpi=120)
    return path
