"""The wind turbine's parameters and scenarios, their checks, and the accelerogram record."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import mbs
from mbs.excitation.accelerogram import UNIT_FACTORS, Accelerogram

#: The paper's gravity constant G [m/s²] of the earthquake law 0.2·G·π·cos(π t).
G_PAPER = 9.81

PARAMETERS = {
    # tower (the paper's column)
    "L": (20.0, "m", "tower height"),
    "D0": (2.0, "m", "tube outer diameter"),
    "D1": (1.96, "m", "tube inner diameter"),
    "rho": (8100.0, "kg/m³", "tube density"),
    "E": (2.1e11, "Pa", "Young's modulus (steel; not printed in the paper)"),
    "tower_elements": (40, "-", "beam finite elements of the tower"),
    "tower_modes": (2, "-", "tower bending modes kept per horizontal direction"),
    "tower_fore_aft": (1, "1/0", "keep the fore–aft (world Y) tower modes"),
    "zeta_tower": (0.015, "-", "damping ratio of the tower modes (paper: b1 = 1e4 N·s/m on "
                               "m1, c1 gives 0.0147)"),
    # gondola (stator)
    "m_gondola": (2300.0, "kg", "gondola with the stator, m*"),
    "J_gondola_x": (2216.0, "kg·m²", "gondola inertia about X (3 × 1.6 × 1.6 m box)"),
    "J_gondola_y": (981.0, "kg·m²", "gondola inertia about Y"),
    "J_gondola_z": (2216.0, "kg·m²", "gondola inertia about Z"),
    # rotor on the elastic shaft
    "m2": (1600.0, "kg", "rotor mass: hub plus blades"),
    "J_C": (100.0, "kg·m²", "rotor polar moment of inertia: hub plus blades"),
    "e": (0.002, "m", "rotor eccentricity"),
    "c2": (4.0e5, "N/m", "lateral shaft stiffness (X and Z)"),
    "b2": (11e3, "N·s/m", "lateral shaft damping (X and Z), between stator and rotor"),
    "overhang": (1.5, "m", "rotor centre ahead of the tower axis, along +Y"),
    "tau": (1.7, "-", "drive level: M0 = 300·tau N·m"),
    "k_d": (12.0, "N·m·s", "slope of the driving torque M_d = M0 − k_d·Ω"),
    "k_c": (0.5, "N·m·s²", "resistance M_c = k_c·Ω²"),
    "omega0": (0.0, "rad/s", "initial rotor speed"),
    "lock_rotor": (0, "1/0", "hold the rotor angle at 0 (prescribed; the drive is reacted)"),
    # blades
    "blades": (3, "-", "number of blades; 0: the rotor is a rigid disc"),
    "rigid_blades": (0, "1/0", "rigid blades of the same mass and inertia"),
    "hub_radius": (0.25, "m", "radius of the blade roots"),
    "blade_length": (2.0, "m", "blade length"),
    "blade_rhoA": (6.0, "kg/m", "blade mass per length"),
    "blade_EI_flap": (1.2e4, "N·m²", "flapwise bending stiffness (out of the rotor plane)"),
    "blade_EI_edge": (4.0e4, "N·m²", "edgewise bending stiffness (in the rotor plane)"),
    "blade_EA": (8.0e7, "N", "blade axial stiffness"),
    "blade_GJ": (4.0e3, "N·m²", "blade torsional stiffness"),
    "blade_rhoJ": (4.0e-3, "kg·m", "blade polar rotary inertia per length"),
    "blade_elements": (10, "-", "beam finite elements per blade"),
    "blade_flap_modes": (2, "-", "flapwise modes kept per blade"),
    "blade_edge_modes": (1, "-", "edgewise modes kept per blade"),
    "zeta_blade": (0.005, "-", "damping ratio of the blade modes"),
    # ground motion
    "quake_start": (0.0, "s", "start of the ground motion (earthquake and accelerogram)"),
    "quake_g": (0.2, "-", "earthquake level: q̈ = quake_g·G·π·cos(π(t − quake_start))"),
    "quake_duration": (5.0, "s", "duration of the earthquake law"),
    "record": ("", "path", "accelerogram file (.AT2, or two columns: time [s], acceleration)"),
    "record_units": ("m/s2", "-", "units of a text record: m/s2, g, cm/s2 or gal"),
    "record_scale": (1.0, "-", "factor on the record's acceleration"),
}

SCENARIOS = {
    "runup": {
        "description": "run-up from rest under M_d(Ω) − M_c(Ω) on a base at rest",
        "t_end": 20.0,
        "dt_out": 0.005,
    },
    "earthquake": {
        "description": "the paper's ground shaking 0.2·G·π·cos(π t) along X for 5 s from "
                       "quake_start, during the run-up",
        "t_end": 20.0,
        "dt_out": 0.005,
    },
    "accelerogram": {
        "description": "ground acceleration of the record file (parameter record) along X from "
                       "quake_start, during the run-up",
        "t_end": 20.0,
        "dt_out": 0.005,
    },
}

#: Tower body axes → world: body x (the beam axis) → Z, body y → X, body z → Y.
R_TOWER = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])

_INTEGERS = {"tower_elements": 1, "tower_modes": 1, "blades": 0, "blade_elements": 1,
             "blade_flap_modes": 0, "blade_edge_modes": 0}
_FLAGS = ("tower_fore_aft", "lock_rotor", "rigid_blades")
_POSITIVE = ("L", "D0", "rho", "E", "m_gondola", "m2", "J_C", "hub_radius", "blade_length",
             "blade_rhoA", "blade_EI_flap", "blade_EI_edge", "blade_EA", "blade_GJ",
             "blade_rhoJ")
_NON_NEGATIVE = ("D1", "J_gondola_x", "J_gondola_y", "J_gondola_z", "e", "c2", "b2", "tau",
                 "k_d", "k_c", "zeta_tower", "zeta_blade", "quake_start", "quake_g",
                 "quake_duration", "record_scale")
_STRINGS = ("record", "record_units")


def error(message: str) -> mbs.ModelError:
    return mbs.ModelError(f"wind_turbine: {message}")


def check_params(params: dict) -> dict:
    """Defaults updated by ``params``, each value converted and checked (ModelError naming the
    parameter and the rule)."""
    p = {k: v[0] for k, v in PARAMETERS.items()}
    for k, v in params.items():
        if k not in PARAMETERS:
            raise error(f"unknown parameter {k!r}. Valid parameters: {list(PARAMETERS)}")
        p[k] = v
    for k in PARAMETERS:
        if k in _STRINGS:
            if not isinstance(p[k], (str, Path)):
                raise error(f"parameter {k} must be text, got {p[k]!r}")
            p[k] = str(p[k])
            continue
        v = p[k]
        if isinstance(v, bool):
            v = int(v)
        try:
            x = float(v)
        except (TypeError, ValueError):
            raise error(f"parameter {k} must be a number ({PARAMETERS[k][1]}), "
                        f"got {v!r}") from None
        if not math.isfinite(x):
            raise error(f"parameter {k} must be finite, got {x}")
        if k in _INTEGERS or k in _FLAGS:
            if not x.is_integer():
                what = "0 or 1" if k in _FLAGS else "an integer"
                raise error(f"parameter {k} must be {what}, got {v!r}")
            x = int(x)
            if k in _FLAGS and x not in (0, 1):
                raise error(f"parameter {k} must be 0 or 1, got {x}")
            if k in _INTEGERS and x < _INTEGERS[k]:
                note = " (0: the rotor is a rigid disc)" if k == "blades" else ""
                raise error(f"parameter {k} must be an integer ≥ {_INTEGERS[k]}{note}, got {x}")
        elif k in _POSITIVE and not x > 0:
            raise error(f"parameter {k} must be > 0 {PARAMETERS[k][1]}, got {x}")
        elif k in _NON_NEGATIVE and x < 0:
            raise error(f"parameter {k} must be ≥ 0 {PARAMETERS[k][1]}, got {x}")
        p[k] = x
    if not p["D1"] < p["D0"]:
        raise error(f"parameter D1 (inner diameter) must be smaller than D0 = {p['D0']} m, "
                    f"got {p['D1']}")
    if p["blade_flap_modes"] + p["blade_edge_modes"] == 0 and p["blades"] and \
            not p["rigid_blades"]:
        raise error("flexible blades need at least one mode: blade_flap_modes + "
                    "blade_edge_modes ≥ 1 (or rigid_blades=1)")
    if p["lock_rotor"] and p["omega0"] != 0.0:
        raise error(f"lock_rotor=1 holds the rotor at rest; omega0 must be 0, "
                    f"got {p['omega0']}")
    for k in ("tower_modes", "blade_flap_modes", "blade_edge_modes"):
        limit = (p["tower_elements"] if k == "tower_modes" else p["blade_elements"]) * 2
        if p[k] > limit:
            raise error(f"parameter {k} = {p[k]} exceeds the {limit} bending modes of "
                        f"{'tower' if k == 'tower_modes' else 'blade'}_elements = "
                        f"{limit // 2} elements")
    return p


def load_record(params: dict):
    """The accelerogram of parameter ``record`` (``mbs.excitation.accelerogram.Accelerogram``),
    scaled by ``record_scale`` and starting at ``quake_start``: a PEER ``.AT2`` file (units from
    its header) or a two-column text file (time [s], acceleration [``record_units``])."""
    path = Path(str(params["record"]))
    if not str(params["record"]):
        raise error("parameter record: give the accelerogram file (.AT2 or two-column text) "
                    "for the accelerogram scenario, e.g. --set record=quake.AT2")
    if not path.is_file():
        raise error(f"parameter record: no such file {str(path)!r}")
    units = str(params.get("record_units", "m/s2"))
    if units.lower() not in UNIT_FACTORS:
        raise error(f"parameter record_units must be one of {list(UNIT_FACTORS)}, got "
                    f"{units!r}")
    try:
        if path.suffix.lower() == ".at2":
            rec = Accelerogram.from_at2(path)
        else:
            rec = Accelerogram.from_text(path, units=units.lower())
    except (ValueError, OSError, UnicodeError) as exc:
        raise error(f"parameter record: {path} does not parse as an accelerogram: "
                    f"{exc}") from None
    scale = float(params.get("record_scale", 1.0))
    return rec.scaled(scale).shifted(float(params.get("quake_start", 0.0)))
