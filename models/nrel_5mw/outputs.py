"""What a run of the NREL 5-MW yields: sensor time histories, the key figures (``summary``)
and the plots (``plots``, matplotlib imported where a figure is drawn)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import mbs
from mbs.solve.result import write_atomic

from .assembly import compiled
from .parameters import check_params
from .structure import R_TOWER


def sensors(result: mbs.Result, params: dict, scenario: str | None, cm) -> dict:
    """Time histories: ``omega`` rotor speed [rad/s] (generator + drivetrain rates);
    ``tower_top`` (nt, 2) top displacement fore–aft (world x) and side-to-side (y) relative to
    the base [m]; ``blade_tip`` (nt, N, 2) flapwise (blade z) and edgewise (blade y) tip
    deflections [m]; ``base_shear`` (nt, 2) along x, y [N] and ``base_moment`` (nt, 2) about
    x, y [N·m] through the tower base, the reactions of the held base coordinates."""
    tower = cm.flexible["tower"]
    top = R_TOWER @ tower.phi[-1]
    eta = np.column_stack([result.coord(f"tower.{mn}") for mn in tower.mode_names])
    blades = [b for b in cm.body_names if b.startswith("blade")]
    tips = np.zeros((result.t.size, len(blades), 2))
    for j, b in enumerate(blades):
        flex = cm.flexible[b]
        e = np.column_stack([result.coord(f"{b}.{mn}") for mn in flex.mode_names])
        tips[:, j, 0] = e @ flex.phi[-1][2]
        tips[:, j, 1] = e @ flex.phi[-1][1]
    out = {"omega": result.coord("generator", 1) + result.coord("drivetrain", 1),
           "tower_top": eta @ top[:2].T, "blade_tip": tips}
    if "ground.x" in result.reaction_names:
        out["base_shear"] = np.column_stack([result.reaction("ground.x"),
                                             result.reaction("ground.y")])
        out["base_moment"] = np.column_stack([result.reaction("ground.rx"),
                                              result.reaction("ground.ry")])
    return out


def _sensors(result: mbs.Result, params: dict, scenario: str | None) -> dict:
    if "tower_top" in result.sensors:
        return result.sensors
    return sensors(result, params, scenario, compiled(params, scenario or "decay"))


def _log_decrement_damping(t: np.ndarray, x: np.ndarray) -> float | None:
    """Damping ratio from the positive peaks of a decaying oscillation about its end value:
    δ = ln(x_1/x_n)/(n − 1), ζ = δ/√(4π² + δ²); None with fewer than three peaks."""
    y = x - np.mean(x[-max(x.size // 10, 1):])
    k = np.nonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:]) & (y[1:-1] > 0))[0] + 1
    if k.size < 3 or y[k[-1]] <= 0:
        return None
    delta = np.log(y[k[0]] / y[k[-1]]) / (k.size - 1)
    return float(delta / np.sqrt(4 * np.pi ** 2 + delta ** 2))


def summary(result: mbs.Result, params: dict, scenario: str | None = None) -> dict:
    """Key figures (``FIGURES``): peaks of the tower top, the blade tips (from their start,
    the static deflection), the rotor speed at the end and for ``decay`` the damping ratio of
    the tower top's decay. (``mbs run`` adds the peak base shear and overturning moment of
    every ground-motion run, :func:`mbs.excitation.ground.base_loads`.)"""
    p = check_params(params)
    s = _sensors(result, p, scenario)
    tips = s["blade_tip"] - s["blade_tip"][:1]
    out = {
        "max_tower_top_fore_aft": float(np.abs(s["tower_top"][:, 0]).max()),
        "max_tower_top_side_side": float(np.abs(s["tower_top"][:, 1]).max()),
        "max_blade_flap": float(np.abs(tips[..., 0]).max()),
        "max_blade_edge": float(np.abs(tips[..., 1]).max()),
        "omega_final": float(s["omega"][-1]),
    }
    out["decay_damping_ratio"] = (_log_decrement_damping(result.t, s["tower_top"][:, 0])
                                  if scenario == "decay" else None)
    return out


def plots(result: mbs.Result, params: dict, scenario: str | None, outdir) -> list:
    """``nrel_5mw_histories.png``: rotor speed, tower top, blade tips, base shear and
    overturning moment against time."""
    import matplotlib  # optional dependency (the plot extra)

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    p = check_params(params)
    s = _sensors(result, p, scenario)
    t = result.t
    fig, axs = plt.subplots(5, 1, figsize=(10, 12), sharex=True, constrained_layout=True)
    axs[0].plot(t, s["omega"] * 60.0 / (2.0 * np.pi))
    axs[0].set(ylabel="rotor speed [rpm]", title=f"NREL 5-MW — {scenario or 'run'}")
    axs[1].plot(t, s["tower_top"][:, 0], lw=0.7, label="fore–aft (x)")
    axs[1].plot(t, s["tower_top"][:, 1], lw=0.7, label="side-to-side (y)")
    axs[1].set(ylabel="tower top [m]")
    axs[1].legend(loc="upper right", fontsize=8)
    tips = s["blade_tip"]
    for j in range(tips.shape[1]):
        axs[2].plot(t, tips[:, j, 0], lw=0.6, label=f"blade {j + 1} flap")
        axs[2].plot(t, tips[:, j, 1], lw=0.6, ls="--", label=f"blade {j + 1} edge")
    axs[2].set(ylabel="blade tip [m]")
    axs[2].legend(loc="upper right", fontsize=7, ncol=3)
    if "base_shear" in s:
        axs[3].plot(t, 1e-3 * s["base_shear"][:, 0], lw=0.7, label="x")
        axs[3].plot(t, 1e-3 * s["base_shear"][:, 1], lw=0.7, label="y")
        axs[3].legend(loc="upper right", fontsize=8)
        axs[4].plot(t, 1e-6 * s["base_moment"][:, 0], lw=0.7, label="about x")
        axs[4].plot(t, 1e-6 * s["base_moment"][:, 1], lw=0.7, label="about y")
        axs[4].legend(loc="upper right", fontsize=8)
    axs[3].set(ylabel="base shear [kN]")
    axs[4].set(ylabel="overturning moment [MN·m]", xlabel="t [s]")
    path = Path(outdir) / "nrel_5mw_histories.png"
    write_atomic(path, lambda f: fig.savefig(f, format="png", dpi=110))
    plt.close(fig)
    return [path]


def plot_campbell(data: dict, path) -> Path:
    """The Campbell diagram of :func:`mbs.models.nrel_5mw.linear.campbell`, with the 1P and
    3P lines."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rpm = np.asarray(data["rpm"])
    fig, ax = plt.subplots(figsize=(9, 6), constrained_layout=True)
    for label, values in data["modes"].items():
        f = np.array([np.nan if v is None else v for v in values], dtype=float)
        if np.nanmin(f) < 4.0:
            ax.plot(rpm, f, lw=1.2, marker=".", ms=3, label=label)
    for n in (1, 3, 6):
        ax.plot(rpm, n * rpm / 60.0, "k--", lw=0.6)
        ax.text(rpm[-1], n * rpm[-1] / 60.0, f" {n}P", va="center", fontsize=8)
    ax.set(xlabel="rotor speed [rpm]", ylabel="frequency [Hz]", ylim=(0, 4),
           title="NREL 5-MW Campbell diagram (multi-blade coordinates, no aerodynamics)")
    ax.legend(fontsize=7, loc="upper left", ncol=2)
    path = Path(path)
    write_atomic(path, lambda fh: fig.savefig(fh, format="png", dpi=110))
    plt.close(fig)
    return path
