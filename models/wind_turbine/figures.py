"""Figures: the run's Fig. 6 and time histories (the ``plots`` hook), the Campbell diagram and
the frequency responses. matplotlib is an optional dependency, imported where a figure is
drawn."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import mbs
from mbs.models import rotor_column as rc
from mbs.solve.result import write_atomic

from .outputs import ensure_sensors
from .parameters import check_params
from .reduction import equivalent_rotor_column


def plots(result: mbs.Result, params: dict, scenario: str | None, outdir) -> list:
    """``wind_turbine_fig6.png`` (the paper's Fig. 6: rotor displacement relative to the base
    against the rotor speed, (a) the whole run, (b) the first 1.7 s of the ground motion) and
    ``wind_turbine_histories.png`` (Ω, tower top, blade tips, base shear and moment against
    time). Axes: X in the rotor plane (the earthquake), Y along the rotor axis, Z up."""
    import matplotlib  # optional dependency (the plot extra)

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    p = check_params(params)
    s = ensure_sensors(result, p, scenario)
    outdir = Path(outdir)
    t, om, rel = result.t, s["omega"], s["rotor_displacement"]
    w1 = rc.omega1(equivalent_rotor_column(p)["params"])
    title = (f"wind_turbine — {scenario or 'run'}: τ = {p['tau']:g}, e = {p['e']:g} m, "
             f"{p['blades']} {'rigid ' if p['rigid_blades'] else ''}blades")
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.6), constrained_layout=True)
    t0 = p["quake_start"] if scenario in ("earthquake", "accelerogram") else float(t[0])
    window = (t >= t0) & (t <= t0 + 1.7)
    if np.count_nonzero(window) < 2:  # the run ends before the ground moves
        t0 = float(t[0])
        window = t <= t0 + 1.7
    for ax, mask, label in ((axs[0], slice(None), "(a) whole run"),
                            (axs[1], window, f"(b) {t0:g} s to {t0 + 1.7:g} s "
                                             "(first 1.7 s of the ground motion)")):
        ax.plot(om[mask], 1e3 * rel[mask, 0], lw=0.5, color="C1", label="X (rotor plane)")
        ax.plot(om[mask], 1e3 * rel[mask, 2], lw=0.5, color="C0", alpha=0.7,
                label="Z (vertical)")
        lo, hi = float(np.min(om[mask])), float(np.max(om[mask]))
        if lo <= w1 <= hi or mask is not window:
            ax.axvline(w1, color="k", ls="--", lw=0.8, label=f"ω1 = {w1:.2f} rad/s (Fig. 1c)")
        ax.set(xlabel="rotor angular velocity Ω [rad/s]",
               ylabel="rotor displacement relative to the base [mm]", title=label)
        ax.legend(loc="best", fontsize=8)
    fig.suptitle(title)
    path6 = outdir / "wind_turbine_fig6.png"
    write_atomic(path6, lambda f: fig.savefig(f, format="png", dpi=110))
    plt.close(fig)

    fig, axs = plt.subplots(5, 1, figsize=(10, 12), sharex=True, constrained_layout=True)
    axs[0].plot(t, om)
    axs[0].axhline(w1, color="k", ls="--", lw=0.8)
    axs[0].set(ylabel="Ω [rad/s]", title=title)
    axs[1].plot(t, 1e3 * s["tower_top"][:, 0], lw=0.6, label="X (side–side)")
    axs[1].plot(t, 1e3 * s["tower_top"][:, 1], lw=0.6, label="Y (fore–aft)")
    axs[1].set(ylabel="tower top [mm]")
    axs[1].legend(loc="upper right", fontsize=8)
    tips = s["blade_tip"]
    for j in range(tips.shape[1]):
        axs[2].plot(t, 1e3 * tips[:, j, 0], lw=0.5, label=f"blade {j + 1} flap")
        axs[2].plot(t, 1e3 * tips[:, j, 1], lw=0.5, ls="--", label=f"blade {j + 1} edge")
    axs[2].set(ylabel="blade tip [mm]")
    if tips.shape[1]:
        axs[2].legend(loc="upper right", fontsize=7, ncol=3)
    if "base_shear" in s:
        axs[3].plot(t, 1e-3 * s["base_shear"][:, 0], lw=0.6, label="X")
        axs[3].plot(t, 1e-3 * s["base_shear"][:, 1], lw=0.6, label="Y")
        axs[3].legend(loc="upper right", fontsize=8)
        axs[4].plot(t, 1e-3 * s["base_moment"][:, 1], lw=0.6, label="about Y (from X loads)")
        axs[4].plot(t, 1e-3 * s["base_moment"][:, 0], lw=0.6, label="about X")
        axs[4].legend(loc="upper right", fontsize=8)
    axs[3].set(ylabel="base shear [kN]")
    axs[4].set(ylabel="overturning moment [kN·m]", xlabel="t [s]")
    path_h = outdir / "wind_turbine_histories.png"
    write_atomic(path_h, lambda f: fig.savefig(f, format="png", dpi=110))
    plt.close(fig)
    return [path6, path_h]


def steady_speed(params: dict | None = None) -> float:
    """The rotor speed where the drive balances the resistance, M0 − k_d·Ω − k_c·Ω² = 0
    [rad/s] (the run-up's end, unbalance aside)."""
    p = check_params(params or {})
    M0, kd, kc = 300.0 * p["tau"], p["k_d"], p["k_c"]
    if kc == 0.0:
        return M0 / kd if kd > 0 else math.inf
    return (-kd + math.sqrt(kd * kd + 4.0 * kc * M0)) / (2.0 * kc)


def plot_campbell(data: dict, path, params: dict | None = None, top: float = 100.0) -> Path:
    """The Campbell diagram of :func:`campbell` (modes below ``top`` rad/s) with the 1P, 3P,
    6P lines and the steady rotor speed."""
    import matplotlib  # optional dependency (the plot extra)

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sp = np.array(data["speeds"])
    om = np.array(data["omega"])
    fig, ax = plt.subplots(figsize=(10, 6.5), constrained_layout=True)
    colors = {"rotor": "0.45", "tower SS": "C0", "tower FA": "C9", "flap": "C2", "edge": "C1"}
    for k in np.argsort(om[0]):
        lab = data["labels"][k]
        if om[:, k].min() > top:
            continue
        color = next((v for key, v in colors.items() if lab.startswith(key)), "C7")
        ls = "--" if "BW" in lab else "-." if "FW" in lab else "-"
        ax.plot(sp, om[:, k], color=color, ls=ls, lw=1.5, marker=".", ms=3, label=lab)
    for h in (1, 3, 6):
        ax.plot(sp, h * sp, color="0.6", lw=0.8, ls=":")
        x = min(sp[-1], 0.97 * top / h)
        ax.annotate(f"{h}P", (x, h * x), fontsize=8, color="0.35", xytext=(2, -10),
                    textcoords="offset points")
    w_op = steady_speed(params)
    ax.axvline(w_op, color="k", lw=0.8, ls="--")
    ax.annotate(f"steady speed {w_op:.1f} rad/s", (w_op, 0.97 * top), fontsize=8,
                xytext=(3, 0), textcoords="offset points", va="top")
    ax.set(xlabel="rotor speed Ω [rad/s]", ylabel="frequency ω [rad/s] (fixed frame)",
           title="wind_turbine — Campbell diagram (multi-blade coordinates)",
           ylim=(0, top), xlim=(sp[0], sp[-1]))
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8,
              title="— collective / SS, FA\n-· forward  -- backward", title_fontsize=8)
    path = write_atomic(Path(path), lambda f: fig.savefig(f, format="png", dpi=110))
    plt.close(fig)
    return path


def plot_frf(data: dict, path) -> Path:
    """Magnitudes of :func:`ground_frf`."""
    import matplotlib  # optional dependency (the plot extra)

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    w = data["omega"]
    fig, axs = plt.subplots(3, 1, figsize=(8, 9), sharex=True, constrained_layout=True)
    axs[0].semilogy(w, np.abs(data["tower_top"]) * 1e3)
    axs[0].set(ylabel="tower top X [mm per m/s²]",
               title="wind_turbine — from ground acceleration along X, standstill")
    axs[1].semilogy(w, np.abs(data["base_shear"]) * 1e-3)
    axs[1].axhline(data["total_mass"] * 1e-3, color="k", ls="--", lw=0.8,
                   label=f"total mass {data['total_mass']:.0f} kg")
    axs[1].set(ylabel="base shear X [kN per m/s²]")
    axs[1].legend()
    axs[2].semilogy(w, np.abs(data["overturning_moment"]) * 1e-3)
    for ax in axs:
        ax.axvline(math.pi, color="0.5", lw=0.8, ls=":")
    axs[0].annotate("earthquake π rad/s", (math.pi, np.abs(data["tower_top"]).max() * 1e3),
                    fontsize=8, xytext=(3, 0), textcoords="offset points", va="top")
    axs[2].set(ylabel="moment about Y [kN·m per m/s²]", xlabel="ω [rad/s]")
    path = write_atomic(Path(path), lambda f: fig.savefig(f, format="png", dpi=110))
    plt.close(fig)
    return path
