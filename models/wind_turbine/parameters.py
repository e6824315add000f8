"""The wind turbine's parameters, their rules and checks, its scenarios and key figures, and the
accelerogram record."""

from __future__ import annotations

import numpy as np

import mbs
from mbs.base.parameters import (
    NON_NEGATIVE,
    POSITIVE,
    Rule,
    at_least,
    between,
    checked_parameters,
)
from mbs.excitation.accelerogram import read_record

#: The paper's gravity constant G [m/s²] of the earthquake law 0.2·G·π·cos(π t).
G_PAPER = 9.81

#: The most beam elements of the tower and of a blade: the modal reduction works on dense
#: matrices, its time grows with the cube of the count (about 1 s and 0.3 GB at 200 elements,
#: 16 s and 0.6 GB at 400); the default 40 (tower) and 10 (blade) are converged.
MAX_ELEMENTS = 200
#: The most blades: a wind turbine has 1 to 3, a multi-blade windmill about 12; each flexible
#: blade is a body with modes of its own (and with the default blade data 5 blades already
#: outweigh the rotor's polar inertia J_C).
MAX_BLADES = 12
#: The largest drive level [-]: M0 = 30 kN·m, a speed without vibrations of 233 rad/s
#: (M0 = k_d·Ω + k_c·Ω² with the defaults), far above the rotor and tower resonances.
MAX_TAU = 100.0
_ELEMENTS_NOTE = ("the cap MAX_ELEMENTS of mbs.models.wind_turbine.parameters bounds the time "
                  "and memory of the modal reduction; raise it there for a finer mesh")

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
    "blades": (3, "-", "number of blades ≤ 12; 0: the rotor is a rigid disc"),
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

#: The rule of each parameter (``mbs.app.usage.Rule``): what it is and the bound of its value.
#: Parameters whose default is an int take whole numbers, those of unit "1/0" are flags (0 or
#: 1); ``mbs run`` checks ``--set`` values against this table, :func:`check_params` every value.
RULES: dict[str, Rule] = {
    "L": Rule("length", POSITIVE),
    "D0": Rule("diameter", POSITIVE),
    "D1": Rule("diameter", NON_NEGATIVE),
    "rho": Rule("density", POSITIVE),
    "E": Rule("Young's modulus", POSITIVE),
    "tower_elements": Rule("count", between(1, MAX_ELEMENTS), note=_ELEMENTS_NOTE),
    "tower_modes": Rule("count", at_least(1)),
    "tower_fore_aft": Rule("flag", None),
    "zeta_tower": Rule("damping ratio", NON_NEGATIVE),
    "m_gondola": Rule("mass", POSITIVE),
    "J_gondola_x": Rule("inertia", NON_NEGATIVE),
    "J_gondola_y": Rule("inertia", NON_NEGATIVE),
    "J_gondola_z": Rule("inertia", NON_NEGATIVE),
    "m2": Rule("mass", POSITIVE),
    "J_C": Rule("inertia", POSITIVE),
    "e": Rule("eccentricity", NON_NEGATIVE),
    "c2": Rule("stiffness", NON_NEGATIVE),
    "b2": Rule("damping coefficient", NON_NEGATIVE),
    "overhang": Rule("length", None),
    "tau": Rule("drive level", between(0.0, MAX_TAU),
                note="the cap MAX_TAU of mbs.models.wind_turbine.parameters, an ideal speed of "
                     "233 rad/s; raise it there for a stronger drive"),
    "k_d": Rule("torque coefficient", NON_NEGATIVE),
    "k_c": Rule("torque coefficient", NON_NEGATIVE),
    "omega0": Rule("initial speed", None),
    "lock_rotor": Rule("flag", None),
    "blades": Rule("count", at_least(0), note="0: the rotor is a rigid disc"),
    "rigid_blades": Rule("flag", None),
    "hub_radius": Rule("length", POSITIVE),
    "blade_length": Rule("length", POSITIVE),
    "blade_rhoA": Rule("mass per length", POSITIVE),
    "blade_EI_flap": Rule("bending stiffness", POSITIVE),
    "blade_EI_edge": Rule("bending stiffness", POSITIVE),
    "blade_EA": Rule("axial stiffness", POSITIVE),
    "blade_GJ": Rule("torsional stiffness", POSITIVE),
    "blade_rhoJ": Rule("rotary inertia per length", POSITIVE),
    "blade_elements": Rule("count", between(1, MAX_ELEMENTS), note=_ELEMENTS_NOTE),
    "blade_flap_modes": Rule("count", at_least(0)),
    "blade_edge_modes": Rule("count", at_least(0)),
    "zeta_blade": Rule("damping ratio", NON_NEGATIVE),
    "quake_start": Rule("time", NON_NEGATIVE),
    "quake_g": Rule("earthquake level", NON_NEGATIVE),
    "quake_duration": Rule("time", NON_NEGATIVE),
    "record": Rule("file", None),
    "record_units": Rule("units", None),
    "record_scale": Rule("factor", NON_NEGATIVE),
}

#: Units and meaning of the key figures of ``summary`` (``mbs run`` prints them so); the third
#: item, when given, says what an absent figure (None) means.
FIGURES: dict[str, tuple[str, ...]] = {
    "omega_final": ("rad/s", "rotor speed at the end"),
    "omega_max": ("rad/s", "largest rotor speed"),
    "omega_largest_drop": ("rad/s", "largest drop of the speed below its running maximum"),
    "omega_1_equivalent": ("rad/s", "ω1 of the equivalent Fig. 1c system"),
    "time_to_pass_omega_1": ("s", "when the speed first passes ω1",
                             "not reached (the speed stays below ω1)"),
    "max_tower_top_x": ("m", "peak tower-top displacement along X (side–side)"),
    "max_tower_top_y": ("m", "peak tower-top displacement along Y (fore–aft)"),
    "max_rotor_displacement_x": ("m", "peak rotor-centre displacement along X"),
    "max_rotor_displacement": ("m", "peak rotor-centre displacement"),
    "max_blade_flap": ("m", "peak flapwise blade-tip deflection"),
    "max_blade_edge": ("m", "peak edgewise blade-tip deflection"),
    "max_base_shear_x": ("N", "peak base shear along X (reaction of ground.x)"),
    "max_base_shear_y": ("N", "peak base shear along Y (reaction of ground.y)"),
    "max_overturning_moment_x": ("N·m", "peak overturning moment about X"),
    "max_overturning_moment_y": ("N·m", "peak overturning moment about Y"),
    "ground_displacement_final": ("m", "ground displacement along X at the end"),
}


def error(message: str) -> mbs.ModelError:
    return mbs.ModelError(f"wind_turbine: {message}")


def check_params(params: dict) -> dict:
    """Defaults updated by ``params``, each value converted and checked (ModelError naming the
    parameter and the rule)."""
    p = checked_parameters("wind_turbine", PARAMETERS, RULES, params)
    if p["blades"] > MAX_BLADES:
        raise error(f"parameter blades must be at most MAX_BLADES = {MAX_BLADES} (a wind turbine "
                    f"has 1 to 3 blades, a multi-blade windmill about 12), got {p['blades']}; "
                    "raise MAX_BLADES of mbs.models.wind_turbine.parameters for more")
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
    its header) or a two-column text file (time [s], acceleration [``record_units``]); read once
    per version of the file (:func:`mbs.excitation.accelerogram.read_record`)."""
    return read_record(str(params["record"]), units=str(params.get("record_units", "m/s2")),
                       scale=float(params.get("record_scale", 1.0)),
                       start=float(params.get("quake_start", 0.0)), model="wind_turbine")
