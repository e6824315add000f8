"""Spin-up of a flexible cantilever on a hub (Kane, Ryan & Banerjee 1987; Simo & Vu-Quoc 1987).

A uniform beam of length L = 10 m (EA = 2.8e7 N, EI = 1.4e4 N·m², ρA = 1.2 kg/m) is clamped to
a hub whose angle is prescribed (a reonomic coordinate, Eq. 12–13) by the smooth spin-up

    Ω(t) = (Ωs/T)·(t − (T/2π)·sin(2πt/T)) for t ≤ T,  Ωs after,  T = 15 s.

The beam is a modal flexible body from the beam finite elements (in-plane bending and axial
modes). Without geometric stiffening a modal beam softens under centrifugal load and, for Ωs
above its first bending frequency ω0 = 3.79 rad/s, its tip deflection grows without bound (at
constant Ωs as e^{λt}, λ = √(s·Ωs² − ω0²) = 4.65 rad/s at 6 rad/s, s = 0.999 the lateral share of
the first mode's modal mass); with the stiffening of the flexible-body formulation it stays small
and settles after the spin-up. The summary holds the tip deflection in the rotating frame (axial
and transverse) and the hub torque that the prescribed motion needs.
"""

from __future__ import annotations

import math

import numpy as np

import mbs
from mbs.base.parameters import POSITIVE, Rule, at_least, between, is_flag, is_integer
from mbs.core.prescribed import Spinup
from mbs.flex.fem import beam_modes
from mbs.flex.flexible import flexible_body_from_beam
from mbs.solve.result import write_atomic

PARAMETERS = {
    "omega_s": (6.0, "rad/s", "final hub speed Ωs"),
    "period": (15.0, "s", "spin-up time T"),
    "stiffening": (1.0, "1/0", "geometric (centrifugal) stiffening on or off"),
    "length": (10.0, "m", "beam length L"),
    "EA": (2.8e7, "N", "axial stiffness"),
    "EI": (1.4e4, "N·m²", "bending stiffness (both planes)"),
    "rhoA": (1.2, "kg/m", "mass per length"),
    "n_elements": (20, "-", "beam finite elements"),
    "bending_modes": (3, "-", "in-plane bending modes kept (at most 2·n_elements)"),
    "axial_modes": (1, "-", "axial modes kept (at most n_elements)"),
}

#: The rule of each parameter: what it is and the bound of its value (``mbs.app.usage.Rule``);
#: parameters whose default is an int take whole numbers, "1/0" marks a flag.
RULES = {
    "omega_s": Rule("speed", None),
    "period": Rule("time", POSITIVE),
    "stiffening": Rule("flag", None),
    "length": Rule("length", POSITIVE),
    "EA": Rule("axial stiffness", POSITIVE),
    "EI": Rule("bending stiffness", POSITIVE),
    "rhoA": Rule("mass per length", POSITIVE),
    # The modal reduction works on dense matrices: its time grows with the cube of the count.
    "n_elements": Rule("count", between(1, 200),
                       note="a cap on the time and memory of the modal reduction; raise it in "
                            "RULES of mbs.models.rotating_beam for a finer mesh"),
    "bending_modes": Rule("count", at_least(1)),
    "axial_modes": Rule("count", at_least(0)),
}

#: Units and meaning of the figures of :func:`summary` (``mbs run`` prints them so).
FIGURES = {
    "omega_s": ("rad/s", "final hub speed Ωs"),
    "stiffening": ("-", "geometric stiffening on"),
    "tip_transverse_min": ("m", "smallest transverse tip deflection (rotating frame)"),
    "tip_transverse_max": ("m", "largest transverse tip deflection (rotating frame)"),
    "tip_transverse_final": ("m", "transverse tip deflection at the end"),
    "tip_transverse_late_amplitude": ("m", "peak |transverse tip deflection| from T + 5 s on"),
    "tip_axial_final": ("m", "axial tip displacement at the end"),
    "hub_torque_max": ("N·m", "peak hub torque of the prescribed spin-up"),
    "t_reached": ("s", "time reached"),
}

SCENARIOS = {
    "spinup6": {"description": "spin-up to 6 rad/s, stiffening on", "t_end": 30.0,
                "dt_out": 0.01, "params": {"omega_s": 6.0, "stiffening": 1.0}},
    "spinup4": {"description": "spin-up to 4 rad/s, stiffening on", "t_end": 30.0,
                "dt_out": 0.01, "params": {"omega_s": 4.0, "stiffening": 1.0}},
    "spinup6_linear": {"description": "spin-up to 6 rad/s without stiffening (diverges)",
                       "t_end": 30.0, "dt_out": 0.01,
                       "params": {"omega_s": 6.0, "stiffening": 0.0}},
}


def _beam(p: dict):
    return beam_modes(p["length"], EA=p["EA"], EIy=p["EI"], EIz=p["EI"], GJ=p["EI"],
                      rhoA=p["rhoA"], rhoJ=1e-6, n_elements=int(p["n_elements"]),
                      modes={"bend_y": int(p["bending_modes"]), "axial": int(p["axial_modes"])})


def _check(params: dict) -> dict:
    """Defaults updated by ``params`` (as floats), each checked against ``RULES``: finite,
    whole numbers for the counts, 0 or 1 for the flag, the bound, and no more modes than the
    elements give. Raises ModelError naming the parameter."""
    p = {k: v[0] for k, v in PARAMETERS.items()}
    for k, v in params.items():
        if k not in PARAMETERS:
            raise mbs.ModelError(f"rotating_beam: unknown parameter {k!r}. "
                                 f"Valid parameters: {list(PARAMETERS)}")
        p[k] = float(v)
    for k, (default, unit, _) in PARAMETERS.items():
        x, bound = float(p[k]), RULES[k].model
        if not math.isfinite(x):
            raise mbs.ModelError(f"rotating_beam: parameter {k} must be finite, got {x}")
        if is_flag(default, unit) and x not in (0.0, 1.0):
            raise mbs.ModelError(f"rotating_beam: parameter {k} must be 0 or 1, got {x}")
        if is_integer(default, unit) and not x.is_integer():
            raise mbs.ModelError(f"rotating_beam: parameter {k} must be an integer, got {x}")
        if bound is not None and not bound.holds(x):
            raise mbs.ModelError(f"rotating_beam: parameter {k} must be {bound.text}, got {x}")
        p[k] = x
    for k, most in (("bending_modes", 2 * p["n_elements"]), ("axial_modes", p["n_elements"])):
        if p[k] > most:
            raise mbs.ModelError(f"rotating_beam: parameter {k} = {p[k]:g} exceeds the "
                                 f"{most:g} modes of n_elements = {p['n_elements']:g}")
    return p


def build(**params) -> mbs.Model:
    """The hub (prescribed angle ``hub``) and the modal beam ``beam`` along the hub's x axis."""
    p = _check(params)
    beam = _beam(p)
    flex = flexible_body_from_beam("beam", beam, stiffening=bool(p["stiffening"]))
    m = mbs.Model("rotating_beam")
    m.params = dict(p)
    m.add_flexible_body("beam", flex, joint=mbs.Revolute(axis=(0, 0, 1), names=("hub",)))
    m.prescribe("hub", Spinup(p["omega_s"], p["period"]))
    return m


def tip_deflection(result: mbs.Result, params: dict) -> np.ndarray:
    """Tip displacement in the rotating (hub) frame, (nt, 3) [m]: Φ_tip·η."""
    beam = _beam({**{k: v[0] for k, v in PARAMETERS.items()}, **params})
    names = [f"beam.{n}" for n in beam.mode_names]
    eta = np.column_stack([result.coord(n) for n in names])
    return eta @ beam.phi[-1].T


def sensors(result: mbs.Result, params: dict, scenario: str | None, cm) -> dict:
    return {"tip_deflection": tip_deflection(result, params)}


def summary(result: mbs.Result, params: dict, scenario: str | None = None) -> dict:
    tip = tip_deflection(result, params)
    t = result.t
    late = t >= min(params["period"] + 5.0, t[-1])
    return {
        "omega_s": params["omega_s"],
        "stiffening": bool(params["stiffening"]),
        "tip_transverse_min": float(tip[:, 1].min()),
        "tip_transverse_max": float(tip[:, 1].max()),
        "tip_transverse_final": float(tip[-1, 1]),
        "tip_transverse_late_amplitude": float(np.abs(tip[late, 1]).max()),
        "tip_axial_final": float(tip[-1, 0]),
        "hub_torque_max": float(np.abs(result.reaction("hub")).max()),
        "t_reached": float(t[-1]),
    }


def plots(result: mbs.Result, params: dict, scenario: str | None, outdir) -> list:
    """Tip deflection (transverse and axial, rotating frame) and hub speed against time."""
    import matplotlib  # optional dependency (the plot extra)

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tip = tip_deflection(result, params)
    fig, axs = plt.subplots(3, 1, figsize=(8, 8), sharex=True, constrained_layout=True)
    axs[0].plot(result.t, result.coord("hub", 1))
    axs[0].set(ylabel="Ω [rad/s]", title=f"rotating beam — {scenario}")
    axs[1].plot(result.t, tip[:, 1])
    axs[1].set(ylabel="tip transverse [m]")
    axs[2].plot(result.t, tip[:, 0])
    axs[2].set(ylabel="tip axial [m]", xlabel="t [s]")
    path = outdir / "rotating_beam.png"
    write_atomic(path, lambda f: fig.savefig(f, format="png", dpi=110))
    plt.close(fig)
    return [path]
