"""The NREL 5-MW model's parameters, their rules, its scenarios and key figures."""

from __future__ import annotations

import mbs
from mbs.base.parameters import NON_NEGATIVE, Rule, between, checked_parameters
from mbs.excitation.accelerogram import read_record

#: The paper's gravity constant G [m/s²] of the earthquake law 0.2·G·π·cos(π t).
G_PAPER = 9.81
#: The most beam elements of the tower and of a blade (dense modal reduction: its time grows
#: with the cube of the count); the defaults are converged to 1e-4 in the frequencies.
MAX_ELEMENTS = 200
_ELEMENTS_NOTE = ("the cap MAX_ELEMENTS of mbs.models.nrel_5mw.parameters bounds the time and "
                  "memory of the modal reduction; raise it there for a finer mesh")

PARAMETERS = {
    "tower_modes": (3, "-", "tower bending modes kept per direction (fore–aft, side-to-side)"),
    "tower_elements": (40, "-", "beam finite elements of the tower"),
    "blade_flap_modes": (2, "-", "flapwise modes kept per blade"),
    "blade_edge_modes": (1, "-", "edgewise modes kept per blade"),
    "blade_elements": (48, "-", "beam finite elements per blade (48: one per station pair "
                                "of the file)"),
    "generator_locked": (1, "1/0", "hold the generator (high-speed shaft brake); 0: free, "
                                   "on the drive torque"),
    "gravity": (1, "1/0", "gravity on (the weight preloads tower and blades)"),
    "omega0": (0.0, "rad/s", "initial rotor speed (generator free)"),
    "drive_torque": (4.18e6, "N·m", "run-up: torque on the low-speed shaft at rest, falling "
                                    "linearly to 0 at rated_speed"),
    "rated_speed": (1.2671, "rad/s", "run-up: speed at which the drive torque vanishes "
                                     "(12.1 rpm)"),
    "decay_top": (0.5, "m", "decay: initial fore–aft displacement of the tower top"),
    "quake_start": (0.0, "s", "start of the ground motion (earthquake and accelerogram)"),
    "quake_g": (0.2, "-", "earthquake level: q̈ = quake_g·G·π·cos(π(t − quake_start))"),
    "quake_duration": (5.0, "s", "duration of the earthquake law"),
    "quake_side_side": (1, "1/0", "ground motion along world y (side-to-side); 0: along x "
                                  "(fore–aft)"),
    "record": ("", "path", "accelerogram file (.AT2, or two columns: time [s], acceleration)"),
    "record_units": ("m/s2", "-", "units of a text record: m/s2, g, cm/s2 or gal"),
    "record_scale": (1.0, "-", "factor on the record's acceleration"),
}

RULES: dict[str, Rule] = {
    "tower_modes": Rule("count", between(1, 4), note="the tower has 1 to 4 modes per direction"),
    "tower_elements": Rule("count", between(2, MAX_ELEMENTS), note=_ELEMENTS_NOTE),
    "blade_flap_modes": Rule("count", between(0, 4)),
    "blade_edge_modes": Rule("count", between(0, 4)),
    "blade_elements": Rule("count", between(2, MAX_ELEMENTS), note=_ELEMENTS_NOTE),
    "generator_locked": Rule("flag", None),
    "gravity": Rule("flag", None),
    "omega0": Rule("initial speed", None),
    "drive_torque": Rule("torque", NON_NEGATIVE),
    "rated_speed": Rule("speed", between(0.0, 10.0, above=True)),
    "decay_top": Rule("displacement", between(-5.0, 5.0)),
    "quake_start": Rule("time", NON_NEGATIVE),
    "quake_g": Rule("earthquake level", NON_NEGATIVE),
    "quake_duration": Rule("time", NON_NEGATIVE),
    "quake_side_side": Rule("flag", None),
    "record": Rule("file", None),
    "record_units": Rule("units", None),
    "record_scale": Rule("factor", NON_NEGATIVE),
}

SCENARIOS = {
    "decay": {
        "description": "free decay from a fore–aft tower-top displacement decay_top, parked "
                       "(generator locked), from the static equilibrium under gravity",
        "t_end": 30.0,
        "dt_out": 0.02,
    },
    "runup": {
        "description": "run-up from rest of the free rotor under the drive torque (no "
                       "aerodynamics)",
        "t_end": 60.0,
        "dt_out": 0.05,
        "params": {"generator_locked": 0},
    },
    "earthquake": {
        "description": "the paper's ground shaking 0.2·G·π·cos(π t) side-to-side for 5 s, "
                       "parked, from the static equilibrium",
        "t_end": 20.0,
        "dt_out": 0.02,
    },
    "accelerogram": {
        "description": "ground acceleration of the record file (parameter record) from "
                       "quake_start, parked, from the static equilibrium",
        "t_end": 30.0,
        "dt_out": 0.02,
    },
}

FIGURES: dict[str, tuple[str, ...]] = {
    "max_tower_top_fore_aft": ("m", "peak tower-top displacement fore–aft (world x)"),
    "max_tower_top_side_side": ("m", "peak tower-top displacement side-to-side (world y)"),
    "max_blade_flap": ("m", "peak flapwise blade-tip deflection from the static one"),
    "max_blade_edge": ("m", "peak edgewise blade-tip deflection from the static one"),
    "omega_final": ("rad/s", "rotor speed at the end"),
    "decay_damping_ratio": ("-", "damping ratio of the tower-top decay (logarithmic "
                                 "decrement)", "not a decay run"),
}


def error(message: str) -> mbs.ModelError:
    return mbs.ModelError(f"nrel_5mw: {message}")


def check_params(params: dict) -> dict:
    """Defaults updated by ``params``, each value converted and checked (ModelError naming the
    parameter and the rule)."""
    p = checked_parameters("nrel_5mw", PARAMETERS, RULES, params)
    if p["blade_flap_modes"] + p["blade_edge_modes"] == 0:
        raise error("the blades need at least one mode: blade_flap_modes + blade_edge_modes "
                    "≥ 1")
    if p["generator_locked"] and p["omega0"] != 0.0:
        raise error(f"generator_locked=1 holds the rotor at rest; omega0 must be 0, got "
                    f"{p['omega0']}")
    return p


def load_record(params: dict):
    """The accelerogram of parameter ``record`` scaled by ``record_scale`` and starting at
    ``quake_start`` (:func:`mbs.excitation.accelerogram.read_record`)."""
    return read_record(params["record"], units=params["record_units"],
                       scale=params["record_scale"], start=params["quake_start"],
                       model="nrel_5mw")
