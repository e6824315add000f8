"""Wind power generator: flexible tower, gondola, eccentric rotor on an elastic shaft, blades.

The numerical example of the seed paper (Section 4): the column of Section 3 as a modal flexible
body, the gondola with the stator on its top, the generator rotor with eccentricity ``e`` on an
elastic shaft, three flexible blades on the rotor, and ground shaking as prescribed (reonomic)
coordinates (Eqs. 11–13).

World axes (the paper's axes in brackets): **Z up** (the paper's Y: the column's axis, stiff);
**X horizontal in the rotor plane** (the paper's X: the soft direction of Fig. 1c, the direction
of the earthquake; "side–side" for the tower); **Y horizontal along the rotor axis** (normal to
the paper's XY plane; "fore–aft"). The rotor spins about +Y; a blade at azimuth ψ points along
``e_r = (sin ψ, 0, cos ψ)`` (ψ = 0: up), so the spin turns Z towards X.

Bodies and coordinates:

- ``tower``: the steel tube (L, D0, D1, ρ, E) from the beam finite elements (``mbs.fem``), its
  body x axis turned to world Z by the root joint's orientation, clamped to the (moving) base.
  Modes ``tower.bend_y<k>`` displace the top along world X (side–side), ``tower.bend_z<k>``
  along world Y (fore–aft); ``tower_modes`` of each. The mode shapes are the cantilever modes of
  the tube carrying the top mass (gondola and rotor, with their rotary inertia) rigidly at its top
  node (a Ritz basis); the tower body's nodes carry the tube's own mass only.
- ``gondola``: the gondola with the stator (m* = 2.3 t), a rigid body fixed on the tower's top
  node (it follows the node's elastic displacement and rotation); its axes are the world axes.
- ``shaft_frame_x`` → ``shaft_frame_z``: massless frames on prismatic joints along the gondola's
  X and Z (coordinates ``shaft_x``, ``shaft_z`` [m]: the rotor centre relative to the gondola
  point on the shaft axis, at ``overhang`` ahead of the tower axis along +Y).
- ``hub``: the generator rotor and hub on a revolute joint about Y (``rotor_angle`` [rad]); the
  lateral shaft stiffness c2 and damping b2 are a spring–damper (gondola axes) between the
  gondola point ``shaft_stator`` and the rotor point ``shaft_rotor`` at distance ``e`` from the
  rotor's centre (the eccentricity, as in ``rotor_column``); the drive M_d − M_c of Eq. 9,
  ``M0 − k_d·Ω − k_c·Ω²`` with M0 = 300·τ N·m, acts on ``rotor_angle`` (its reaction on the
  gondola).
- ``blade1`` … ``blade<N>``: flexible blades (beam finite elements, geometric stiffening on),
  clamped to the hub at ``hub_radius`` and azimuths 2π(k−1)/N. A blade's body x axis is radial,
  its y axis in the rotor plane (edgewise: modes ``blade<k>.bend_y<j>``, stiffness EI_edge) and
  its z axis along +Y (flapwise: ``blade<k>.bend_z<j>``, EI_flap). ``rigid_blades=1`` makes them
  rigid bodies of the same mass and inertia; ``blades=0`` makes the rotor a rigid disc.

The rotor (hub plus blades) keeps the paper's mass m2 = 1.6 t and polar inertia J_C =
100 kg·m²: the hub gets ``m2 − N·m_blade`` and ``J_C − N·J_blade`` (J_blade the blade's moment
about the shaft axis), so the full model stays comparable with Eq. 3. The blade data (a small
glass-fibre blade, 2 m, 12 kg) are this model's own choice: the paper gives none.

Ground: the base moves by prescribed coordinates ``ground.x`` (the earthquake or the record),
``ground.y`` (held at 0) and the base rotations ``ground.rx``, ``ground.ry`` (held at 0): their
reactions are the base shear [N] along X, Y and the overturning moment [N·m] about X, Y through
the tower root. Gravity is left out, as in Eq. 3.

Scenarios: ``runup`` (from rest under M_d − M_c), ``earthquake`` (the paper's
``0.2·G·π·cos(π t)`` along X for 5 s from ``quake_start``; default 0 s, with the run-up, as in
``rotor_column``), ``accelerogram`` (the PEER ``.AT2`` or two-column text file ``record`` along
X from ``quake_start``). Linear analysis (``mbs analytic wind_turbine``): standstill modes against
the component finite-element frequencies, the reduction to ``rotor_column``, a Campbell diagram
in multi-blade coordinates, frequency responses from ground acceleration. ``docs/wind_turbine.md``
has the parameters, the checks and the figures; ``python -m models.wind_turbine --out DIR``
writes the figures.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

import mbs
from mbs.core.prescribed import Constant, HarmonicPulse
from mbs.flex.fem import ModalBeam, beam_fe, beam_modes, modal_reduction, tube_section
from mbs.flex.flexible import FlexibleBodyData, flexible_body_from_beam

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


# --------------------------------------------------------------------------------------------
# Parameters
# --------------------------------------------------------------------------------------------
def _error(message: str) -> mbs.ModelError:
    return mbs.ModelError(f"wind_turbine: {message}")


def _check(params: dict) -> dict:
    """Defaults updated by ``params``, each value converted and checked (ModelError naming the
    parameter and the rule)."""
    p = {k: v[0] for k, v in PARAMETERS.items()}
    for k, v in params.items():
        if k not in PARAMETERS:
            raise _error(f"unknown parameter {k!r}. Valid parameters: {list(PARAMETERS)}")
        p[k] = v
    for k in PARAMETERS:
        if k in _STRINGS:
            if not isinstance(p[k], (str, Path)):
                raise _error(f"parameter {k} must be text, got {p[k]!r}")
            p[k] = str(p[k])
            continue
        v = p[k]
        if isinstance(v, bool):
            v = int(v)
        try:
            x = float(v)
        except (TypeError, ValueError):
            raise _error(f"parameter {k} must be a number ({PARAMETERS[k][1]}), "
                         f"got {v!r}") from None
        if not math.isfinite(x):
            raise _error(f"parameter {k} must be finite, got {x}")
        if k in _INTEGERS or k in _FLAGS:
            if not x.is_integer():
                what = "0 or 1" if k in _FLAGS else "an integer"
                raise _error(f"parameter {k} must be {what}, got {v!r}")
            x = int(x)
            if k in _FLAGS and x not in (0, 1):
                raise _error(f"parameter {k} must be 0 or 1, got {x}")
            if k in _INTEGERS and x < _INTEGERS[k]:
                note = " (0: the rotor is a rigid disc)" if k == "blades" else ""
                raise _error(f"parameter {k} must be an integer ≥ {_INTEGERS[k]}{note}, got {x}")
        elif k in _POSITIVE and not x > 0:
            raise _error(f"parameter {k} must be > 0 {PARAMETERS[k][1]}, got {x}")
        elif k in _NON_NEGATIVE and x < 0:
            raise _error(f"parameter {k} must be ≥ 0 {PARAMETERS[k][1]}, got {x}")
        p[k] = x
    if not p["D1"] < p["D0"]:
        raise _error(f"parameter D1 (inner diameter) must be smaller than D0 = {p['D0']} m, "
                     f"got {p['D1']}")
    if p["blade_flap_modes"] + p["blade_edge_modes"] == 0 and p["blades"] and \
            not p["rigid_blades"]:
        raise _error("flexible blades need at least one mode: blade_flap_modes + "
                     "blade_edge_modes ≥ 1 (or rigid_blades=1)")
    if p["lock_rotor"] and p["omega0"] != 0.0:
        raise _error(f"lock_rotor=1 holds the rotor at rest; omega0 must be 0, "
                     f"got {p['omega0']}")
    for k in ("tower_modes", "blade_flap_modes", "blade_edge_modes"):
        limit = (p["tower_elements"] if k == "tower_modes" else p["blade_elements"]) * 2
        if p[k] > limit:
            raise _error(f"parameter {k} = {p[k]} exceeds the {limit} bending modes of "
                         f"{'tower' if k == 'tower_modes' else 'blade'}_elements = "
                         f"{limit // 2} elements")
    return p


def load_record(params: dict):
    """The accelerogram of parameter ``record`` (``mbs.seismic.Accelerogram``), scaled by
    ``record_scale`` and starting at ``quake_start``: a PEER ``.AT2`` file (units from its
    header) or a two-column text file (time [s], acceleration [``record_units``])."""
    from mbs.excitation.accelerogram import UNIT_FACTORS, Accelerogram

    path = Path(str(params["record"]))
    if not str(params["record"]):
        raise _error("parameter record: give the accelerogram file (.AT2 or two-column text) "
                     "for the accelerogram scenario, e.g. --set record=quake.AT2")
    if not path.is_file():
        raise _error(f"parameter record: no such file {str(path)!r}")
    units = str(params.get("record_units", "m/s2"))
    if units.lower() not in UNIT_FACTORS:
        raise _error(f"parameter record_units must be one of {list(UNIT_FACTORS)}, got "
                     f"{units!r}")
    try:
        if path.suffix.lower() == ".at2":
            rec = Accelerogram.from_at2(path)
        else:
            rec = Accelerogram.from_text(path, units=units.lower())
    except (ValueError, OSError, UnicodeError) as exc:
        raise _error(f"parameter record: {path} does not parse as an accelerogram: "
                     f"{exc}") from None
    scale = float(params.get("record_scale", 1.0))
    return rec.scaled(scale).shifted(float(params.get("quake_start", 0.0)))


# --------------------------------------------------------------------------------------------
# Components
# --------------------------------------------------------------------------------------------
def _blade_axes(azimuth: float) -> np.ndarray:
    """Blade body axes → hub axes at ``azimuth`` ψ: columns e_r = (sin ψ, 0, cos ψ),
    e_t = Y × e_r (edgewise), Y (flapwise)."""
    er = np.array([math.sin(azimuth), 0.0, math.cos(azimuth)])
    ey = np.array([0.0, 1.0, 0.0])
    return np.column_stack([er, np.cross(ey, er), ey])


def blade_beam(params: dict) -> ModalBeam:
    """The blade as a clamped beam along its body x: finite elements and the flapwise
    (``bend_z``) and edgewise (``bend_y``) modes (at least one mode, also for rigid blades,
    whose mass data come from the same nodes)."""
    p = _check(params)
    modes = {}
    if p["blade_edge_modes"]:
        modes["bend_y"] = p["blade_edge_modes"]
    if p["blade_flap_modes"]:
        modes["bend_z"] = p["blade_flap_modes"]
    if not modes:
        modes = {"bend_z": 1}
    return beam_modes(p["blade_length"], EA=p["blade_EA"], EIy=p["blade_EI_flap"],
                      EIz=p["blade_EI_edge"], GJ=p["blade_GJ"], rhoA=p["blade_rhoA"],
                      rhoJ=p["blade_rhoJ"], n_elements=p["blade_elements"], modes=modes)


def _nodal_mass_properties(masses: np.ndarray, positions: np.ndarray,
                           inertias: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass [kg], mass centre [m] and inertia about the mass centre [kg·m²] of lumped nodes."""
    m = float(masses.sum())
    c = masses @ positions / m
    d = positions - c
    J = inertias.sum(axis=0) + np.einsum("k,kab->ab", masses,
                                         np.einsum("ki,ki->k", d, d)[:, None, None] * np.eye(3)
                                         - np.einsum("ka,kb->kab", d, d))
    return m, c, J


def rotor_properties(params: dict) -> dict:
    """Mass budget of the rotor (hub axes, at the hub centre, rotor angle 0).

    A blade has mass ``m_b = Σ m_k`` and moment about the shaft axis
    ``J_b = Σ_k m_k·(r_h + x_k)² + J_k,zz`` (its nodes at ``x_k`` from the root, ``r_h`` the hub
    radius). The hub keeps ``m_hub = m2 − N·m_b`` and ``J_hub = J_C − N·J_b`` (a thin disc:
    diametral moments ``J_hub/2``), both > 0. Returns the blade data, the hub data and the
    whole rotor's inertia tensor about its centre (hub axes)."""
    p = _check(params)
    n = p["blades"]
    beam = blade_beam(p)
    m_b, c_b, J_bc = _nodal_mass_properties(beam.masses, beam.positions, beam.inertias)
    J_tensor = np.zeros((3, 3))
    com_sum = np.zeros(3)
    for k in range(n):
        R = _blade_axes(2.0 * math.pi * k / n)
        r = p["hub_radius"] * R[:, 0] + R @ c_b
        J_tensor += R @ J_bc @ R.T + m_b * (r @ r * np.eye(3) - np.outer(r, r))
        com_sum += m_b * r
    J_b = float(J_tensor[1, 1] / n) if n else 0.0
    m_hub = p["m2"] - n * m_b
    J_hub = p["J_C"] - n * J_b
    if n and m_hub <= 0.0:
        raise _error(f"the {n} blades weigh {n * m_b:.4g} kg, not less than the rotor mass "
                     f"m2 = {p['m2']} kg (parameters blades, blade_rhoA, blade_length)")
    if n and J_hub <= 0.0:
        raise _error(f"the {n} blades' polar inertia {n * J_b:.4g} kg·m² is not less than "
                     f"J_C = {p['J_C']} kg·m² (parameters blades, blade_rhoA, blade_length, "
                     "hub_radius)")
    J_hub_tensor = np.diag([J_hub / 2.0, J_hub, J_hub / 2.0])
    return {
        "blade_mass": m_b, "blade_com": c_b, "blade_inertia": J_bc, "blade_polar": J_b,
        "hub_mass": m_hub, "hub_polar": J_hub, "hub_inertia": J_hub_tensor,
        "rotor_mass": m_hub + n * m_b, "rotor_com": com_sum / p["m2"],
        "rotor_inertia": J_hub_tensor + J_tensor, "beam": beam,
    }


def tower_beam(params: dict) -> ModalBeam:
    """The tower's modal beam: the tube's cantilever modes computed with the top mass
    (gondola + rotor, ``m_gondola + m2``) and its rotary inertia (gondola and rotor about their
    centres) on the top node, the nodes then stripped of that top mass (the gondola and rotor
    are bodies of their own). Mode shapes in tower body axes (x along the tube)."""
    p = _check(params)
    sec = tube_section(p["D0"], p["D1"], p["E"], p["rho"])
    rotor = rotor_properties(p)
    top_world = np.diag([p["J_gondola_x"], p["J_gondola_y"], p["J_gondola_z"]]) \
        + rotor["rotor_inertia"]
    top_tower = R_TOWER.T @ top_world @ R_TOWER
    top_mass = p["m_gondola"] + p["m2"]
    fe = beam_fe(p["L"], EA=sec.EA, EIy=sec.EI, EIz=sec.EI, GJ=sec.GJ, rhoA=sec.rhoA,
                 rhoJ=sec.rhoJ, n_elements=p["tower_elements"], rhoIy=sec.rhoI, rhoIz=sec.rhoI,
                 rotary_inertia=False, point_masses={-1: top_mass},
                 point_inertias={-1: 0.5 * (top_tower + top_tower.T)})
    modes = {"bend_y": p["tower_modes"]}
    if p["tower_fore_aft"]:
        modes["bend_z"] = p["tower_modes"]
    loaded = modal_reduction(fe, modes=modes)
    masses = loaded.masses.copy()
    inertias = loaded.inertias.copy()
    masses[-1] -= top_mass
    inertias[-1] -= 0.5 * (top_tower + top_tower.T)
    return dataclasses.replace(loaded, masses=masses, inertias=inertias)


def tower_body(params: dict) -> FlexibleBodyData:
    """The tower as a flexible body: :func:`tower_beam` with modal damping
    ``D = diag(2·ζ_tower·ω_i)`` (ω_i the frequencies with the top mass, for which the basis is
    mass-normalized: ζ_tower is the damping ratio of the tower modes carrying the top mass)."""
    p = _check(params)
    beam = tower_beam(p)
    D = np.diag(2.0 * p["zeta_tower"] * beam.frequencies)
    return flexible_body_from_beam("tower", beam, damping=D, stiffening=True)


# --------------------------------------------------------------------------------------------
# The model
# --------------------------------------------------------------------------------------------
def build(**params) -> mbs.Model:
    """The wind power generator from engine primitives; see the module docstring. A ``record``
    that does not parse fails here, before any simulation."""
    p = _check(params)
    if p["record"]:
        load_record(p)
    rotor = rotor_properties(p)
    m = mbs.Model("wind_turbine", gravity=(0.0, 0.0, 0.0))
    m.params = dict(p)
    tower = tower_body(p)
    m.add_flexible_body("tower", tower, orientation=R_TOWER)
    m.add_body("gondola", mass=p["m_gondola"],
               inertia=(p["J_gondola_x"], p["J_gondola_y"], p["J_gondola_z"]),
               parent="tower", node=tower.n_nodes - 1, orientation=R_TOWER.T)
    shaft = (0.0, p["overhang"], 0.0)
    m.add_point("shaft_stator", "gondola", shaft)
    m.add_body("shaft_frame_x", mass=0.0, parent="gondola", at=shaft,
               joint=mbs.Prismatic(axis=(1, 0, 0), names=("shaft_x",)))
    m.add_body("shaft_frame_z", mass=0.0, parent="shaft_frame_x",
               joint=mbs.Prismatic(axis=(0, 0, 1), names=("shaft_z",)))
    n = p["blades"]
    hub_mass = rotor["hub_mass"] if n else p["m2"]
    hub_inertia = rotor["hub_inertia"] if n else np.diag([p["J_C"] / 2, p["J_C"], p["J_C"] / 2])
    m.add_body("hub", mass=hub_mass, inertia=hub_inertia, parent="shaft_frame_z",
               joint=mbs.Revolute(axis=(0, 1, 0), names=("rotor_angle",), qd0=p["omega0"]))
    m.add_point("shaft_rotor", "hub", (-p["e"], 0.0, 0.0))
    m.add_spring_damper("shaft", "shaft_stator", "shaft_rotor", stiffness=(p["c2"], 0.0, p["c2"]),
                        damping=(p["b2"], 0.0, p["b2"]), frame="a")
    m.add_coordinate_force("drive", "rotor_angle", (300.0 * p["tau"], -p["k_d"], -p["k_c"]))
    beam = rotor["beam"]
    if n and not p["rigid_blades"]:
        flex = flexible_body_from_beam("blade", beam,
                                       damping_ratios=np.full(beam.n_modes, p["zeta_blade"]),
                                       stiffening=True)
    for k in range(n):
        R = _blade_axes(2.0 * math.pi * k / n)
        at = p["hub_radius"] * R[:, 0]
        name = f"blade{k + 1}"
        if p["rigid_blades"]:
            m.add_body(name, mass=rotor["blade_mass"], com=rotor["blade_com"],
                       inertia=rotor["blade_inertia"], parent="hub", at=at, orientation=R)
        else:
            m.add_flexible_body(name, flex, parent="hub", at=at, orientation=R)
    if p["lock_rotor"]:
        m.prescribe("rotor_angle", Constant(0.0))
    _add_visuals(m, p)
    return m


def _add_visuals(m: mbs.Model, p: dict) -> None:
    """Outlines for the viewer (rigid poses: the elastic deformation is not drawn): the tube,
    the gondola box, the rotor drum and the blades as thin plates."""
    import trimesh

    def placed(mesh, R=None, at=(0.0, 0.0, 0.0)):
        T = np.eye(4)
        if R is not None:
            T[:3, :3] = R
        T[:3, 3] = at
        return mesh, T

    z_to_x = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
    z_to_y = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
    tube, T = placed(trimesh.creation.cylinder(radius=0.5 * p["D0"], height=p["L"], sections=32),
                     z_to_x, (0.5 * p["L"], 0.0, 0.0))
    m.add_visual("tower", tube, color=(0.75, 0.75, 0.78), opacity=0.8, origin=T)
    box, T = placed(trimesh.creation.box(extents=(1.6, 3.0, 1.6)))
    m.add_visual("gondola", box, color=(0.93, 0.56, 0.17), opacity=0.7, origin=T)
    drum, T = placed(trimesh.creation.cylinder(radius=p["hub_radius"], height=0.6, sections=32),
                     z_to_y)
    m.add_visual("hub", drum, color=(0.27, 0.47, 0.71), origin=T)
    for k in range(p["blades"]):
        plate, T = placed(trimesh.creation.box(extents=(p["blade_length"], 0.2, 0.04)), None,
                          (0.5 * p["blade_length"], 0.0, 0.0))
        m.add_visual(f"blade{k + 1}", plate, color=(0.33, 0.62, 0.33), origin=T)


def prepare(model: mbs.Model, scenario: str, params: dict) -> None:
    """Put the model on its base: ``ground.x`` moves by the scenario's law (at rest for
    ``runup``, the paper's cosine for ``earthquake``, the record for ``accelerogram``);
    ``ground.y``, ``ground.rx``, ``ground.ry`` are held at 0 so that their reactions are the
    base shear along Y and the overturning moments."""
    from mbs.excitation.ground import add_ground_motion

    p = _check(params)
    if scenario == "earthquake":
        law = HarmonicPulse(p["quake_g"] * G_PAPER * math.pi, math.pi, p["quake_start"],
                            p["quake_duration"])
    elif scenario == "accelerogram":
        law = load_record(p)
    elif scenario == "runup":
        law = Constant(0.0)
    else:
        raise _error(f"unknown scenario {scenario!r}. Valid scenarios: {list(SCENARIOS)}")
    add_ground_motion(model, x=law, y=Constant(0.0), rx=Constant(0.0), ry=Constant(0.0))


def compiled(params: dict | None = None, scenario: str = "runup"):
    """Build, prepare and compile: the compiled model of ``scenario`` with ``params``."""
    p = _check(params or {})
    model = build(**p)
    prepare(model, scenario, p)
    return model.compile()


# --------------------------------------------------------------------------------------------
# Outputs
# --------------------------------------------------------------------------------------------
def _blade_names(cm) -> list[str]:
    return [b for b in cm.body_names if b.startswith("blade")]


def sensors(result: mbs.Result, params: dict, scenario: str | None, cm) -> dict:
    """Time histories (world axes, relative to the base): ``omega`` [rad/s]; ``tower_top``
    (nt, 2) top-node displacement along X, Y [m]; ``rotor_displacement`` (nt, 3) rotor centre
    [m]; ``blade_tip`` (nt, N, 2) flapwise and edgewise tip deflection of each blade [m] (zero
    for rigid blades); ``base_shear`` (nt, 2) along X, Y [N] and ``base_moment`` (nt, 2) about
    X, Y [N·m], the reactions of the prescribed base coordinates."""
    from mbs.core.kernels import kinematics

    builder = cm.builder
    tower = builder.bodies["tower"].flex
    top = R_TOWER @ tower.phi[-1]  # (3, ne): world displacement per modal coordinate
    eta = np.column_stack([result.coord(f"tower.{mn}") for mn in tower.mode_names])
    tower_top = eta @ top[:2].T
    ws = cm.new_workspace()
    a = cm.arrays
    ih = cm.body_index("hub")
    base = [b for b in cm.body_names if b.startswith("ground_")]
    ib = cm.body_index(base[-1]) if base else -1
    rel = np.empty((result.t.size, 3))
    for k in range(result.t.size):
        kinematics(a, ws, np.ascontiguousarray(result.q[k]), np.ascontiguousarray(result.qd[k]))
        rel[k] = ws.r[ih] - ws.r[ib]
    kinematics(a, ws, cm.q0, cm.v0)
    rel -= ws.r[ih] - ws.r[ib]
    blades = _blade_names(cm)
    tips = np.zeros((result.t.size, len(blades), 2))
    for j, b in enumerate(blades):
        flex = builder.bodies[b].flex
        if flex is None:
            continue
        e = np.column_stack([result.coord(f"{b}.{mn}") for mn in flex.mode_names])
        tips[:, j, 0] = e @ flex.phi[-1][2]  # flapwise: blade z
        tips[:, j, 1] = e @ flex.phi[-1][1]  # edgewise: blade y
    out = {"omega": result.coord("rotor_angle", 1) if "rotor_angle" in result.velocity_names
           else np.zeros(result.t.size),
           "tower_top": tower_top, "rotor_displacement": rel, "blade_tip": tips}
    reac = {n: result.reaction(n) for n in result.reaction_names}
    if "ground.x" in reac:
        out["base_shear"] = np.column_stack([reac["ground.x"], reac["ground.y"]])
        out["base_moment"] = np.column_stack([reac["ground.rx"], reac["ground.ry"]])
    return out


def _ensure_sensors(result: mbs.Result, params: dict, scenario: str | None) -> dict:
    if "tower_top" in result.sensors:
        return result.sensors
    cm = compiled(params, scenario or "runup")
    return sensors(result, params, scenario, cm)


def summary(result: mbs.Result, params: dict, scenario: str | None = None) -> dict:
    """Key figures: rotor speed (final, largest, largest drop below its running maximum, when it
    first passes ω1 of the equivalent Fig. 1c system), peak tower-top, rotor and blade-tip
    displacements relative to the base, peak base shear and overturning moment."""
    p = _check(params)
    s = _ensure_sensors(result, p, scenario)
    om = s["omega"]
    eq = equivalent_rotor_column(p)
    from mbs.models import rotor_column as rc

    w1 = rc.omega1(eq["params"])
    passed = np.nonzero(om > w1)[0]
    drop = np.maximum.accumulate(om) - om
    rel = s["rotor_displacement"]
    out = {
        "omega_final": float(om[-1]),
        "omega_max": float(om.max()),
        "omega_largest_drop": float(drop.max()),
        "omega_1_equivalent": float(w1),
        "time_to_pass_omega_1": float(result.t[passed[0]]) if passed.size else None,
        "max_tower_top_x": float(np.abs(s["tower_top"][:, 0]).max()),
        "max_tower_top_y": float(np.abs(s["tower_top"][:, 1]).max()),
        "max_rotor_displacement_x": float(np.abs(rel[:, 0]).max()),
        "max_rotor_displacement": float(np.linalg.norm(rel, axis=1).max()),
        "max_blade_flap": float(np.abs(s["blade_tip"][..., 0]).max(initial=0.0)),
        "max_blade_edge": float(np.abs(s["blade_tip"][..., 1]).max(initial=0.0)),
    }
    if "base_shear" in s:
        out["max_base_shear_x"] = float(np.abs(s["base_shear"][:, 0]).max())
        out["max_base_shear_y"] = float(np.abs(s["base_shear"][:, 1]).max())
        out["max_overturning_moment_x"] = float(np.abs(s["base_moment"][:, 0]).max())
        out["max_overturning_moment_y"] = float(np.abs(s["base_moment"][:, 1]).max())
    if "ground.x" in result.coord_names:
        out["ground_displacement_final"] = float(result.coord("ground.x")[-1])
    return out


def plots(result: mbs.Result, params: dict, scenario: str | None, outdir) -> list:
    """``wind_turbine_fig6.png`` (the paper's Fig. 6: rotor displacement relative to the base
    against the rotor speed, (a) the whole run, (b) the first 1.7 s of the ground motion) and
    ``wind_turbine_histories.png`` (Ω, tower top, blade tips, base shear and moment against
    time). Axes: X in the rotor plane (the earthquake), Y along the rotor axis, Z up."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mbs.solve.result import write_atomic

    p = _check(params)
    s = _ensure_sensors(result, p, scenario)
    outdir = Path(outdir)
    t, om, rel = result.t, s["omega"], s["rotor_displacement"]
    from mbs.models import rotor_column as rc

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


# --------------------------------------------------------------------------------------------
# Reduction to the analytical model (Fig. 1c)
# --------------------------------------------------------------------------------------------
def equivalent_rotor_column(params: dict) -> dict:
    """The Fig. 1c system equivalent to this turbine with its first side–side tower mode.

    With the mode's top displacement φ (X, per unit modal coordinate η) and top rotation ψ
    (about Y), its modal mass, stiffness and damping ``Me, Ke, De`` (``mbs.flexible``) reduce to
    the top as ``m_r = Me/φ²``, ``c1 = Ke/φ²``, ``b1 = De/φ²`` (Eq. 2 with the FE mode). The
    gondola and the (locked) rotor turn with the top: their moments about Y add
    ``(J_gondola_y + J_C)·(ψ/φ)²``. So ``m1 = m_r + m* + (J_gondola_y + J_C)·ψ²/φ²``; m2, J_C, c2,
    e and the drive carry over. The turbine's shaft damper b2 acts between stator and rotor,
    whereas ``rotor_column``'s b2, b3 act on absolute rates: :func:`reduced_model` replaces them
    by a relative damper. Returns ``{"params": rotor_column parameters, ...}`` with the pieces.
    """
    p = _check(params)
    tower = tower_body(p)
    i = tower.mode_index("bend_y1")
    phi = float((R_TOWER @ tower.phi[-1])[0, i])
    psi = float((R_TOWER @ tower.psi[-1])[1, i])
    inv = tower.invariants
    m_r = float(inv.Me[i, i]) / phi**2
    J_top = p["J_gondola_y"] + p["J_C"]
    m1 = m_r + p["m_gondola"] + J_top * (psi / phi) ** 2
    rc_params = {
        "m1": m1, "m2": p["m2"], "c1": float(inv.Ke[i, i]) / phi**2, "c2": p["c2"],
        "b1": float(inv.De[i, i]) / phi**2, "b2": 0.0, "b3": 0.0, "J_C": p["J_C"],
        "e": p["e"], "tau": p["tau"], "k_d": p["k_d"], "k_c": p["k_c"],
        "omega0": p["omega0"],
    }
    return {"params": rc_params, "m_r": m_r, "phi_top": phi, "psi_top": psi,
            "rotary_mass": J_top * (psi / phi) ** 2, "shaft_damping": p["b2"]}


def reduced_model(params: dict) -> mbs.Model:
    """``rotor_column`` built with :func:`equivalent_rotor_column`'s data and the shaft damper
    b2 between the stator point and the rotor point (as in the turbine)."""
    from mbs.models import rotor_column as rc

    eq = equivalent_rotor_column(params)
    m = rc.build(**eq["params"])
    m.add_spring_damper("shaft_damper", "shaft_stator", "shaft_rotor",
                        damping=(eq["shaft_damping"], eq["shaft_damping"], 0.0))
    return m


# --------------------------------------------------------------------------------------------
# Linear analysis
# --------------------------------------------------------------------------------------------
_GROUPS = (("tower.bend_y", "tower SS"), ("tower.bend_z", "tower FA"))


def _coordinate_group(name: str) -> tuple[str, str]:
    """(group, kind) of a coordinate name (or a multi-blade coordinate ``<blade coord>@<kind>``)
    for labelling modes: tower SS/FA k, rotor X/Z, flap/edge k [collective | cyclic | …]."""
    for prefix, label in _GROUPS:
        if name.startswith(prefix):
            return f"{label} {name[len(prefix):]}", ""
    if name == "shaft_x":
        return "rotor X", ""
    if name == "shaft_z":
        return "rotor Z", ""
    if name.startswith("blade"):
        coord, _, kind = name.partition("@")
        mode = coord.split(".", 1)[1]
        family = "flap" if mode.startswith("bend_z") else "edge"
        number = mode[len(mode.rstrip("0123456789")):]
        if kind == "":
            return f"{family} {number}", ""
        if kind == "0":
            return f"{family} {number} collective", ""
        if kind == "d":
            return f"{family} {number} differential", ""
        harmonic = kind[:-1]
        return f"{family} {number} cyclic{'' if harmonic == '1' else harmonic}", kind
    return name, ""


def _whirl_sense(cos_part: complex, sin_part: complex) -> str:
    """FW when the pattern (cos, sin) = Re{(a, b)·e^{iωt}} turns with the rotor, BW against it;
    "" when it is not close to circular (|b/a| outside 0.2…5)."""
    if abs(cos_part) == 0 or not 0.2 <= abs(sin_part / cos_part) <= 5.0:
        return ""
    return " FW" if (sin_part / cos_part).imag < 0 else " BW"


def label_modes(md, mass: np.ndarray) -> list[str]:
    """A label per mode: the coordinate group with the largest share of kinetic energy
    ``|x_i|²·M_ii`` (tower SS/FA k, rotor X/Z, flap/edge k collective/cyclic). The rotor's X and Z
    together make a whirl and a blade DOF's cosine and sine parts a cyclic mode; when both
    parts are comparable the label gets FW (forward: the pattern turns with the rotor, from Z
    towards X) or BW (backward) from their phase."""
    weights = np.clip(np.diag(mass), 0.0, None)
    groups = [_coordinate_group(n) for n in md.names]
    labels = []
    for k in range(len(md)):
        x = md.shapes[:, k]
        share: dict[str, float] = {}
        for (g, _), xi, w in zip(groups, x, weights):
            share[g] = share.get(g, 0.0) + abs(xi) ** 2 * w
        best = max(share, key=share.get)
        label = best
        if best in ("rotor X", "rotor Z") and "shaft_x" in md.names and "shaft_z" in md.names:
            sense = _whirl_sense(x[md.names.index("shaft_z")], x[md.names.index("shaft_x")])
            label = f"whirl{sense}" if sense else best
        elif " cyclic" in best:
            idx = [i for i, (g, _) in enumerate(groups) if g == best]
            a = sum(x[i] for i in idx if groups[i][1].endswith("c"))
            b = sum(x[i] for i in idx if groups[i][1].endswith("s"))
            label += _whirl_sense(a, b)
        labels.append(label)
    return labels


def standstill(params: dict | None = None, *, damping: bool = True):
    """Linear model and modes at standstill (rotor locked, e = 0, base at rest): returns
    ``(compiled model, LinearModel, Modes, labels)``. With three or more flexible blades the
    modes are those of the same matrix in multi-blade coordinates (at Ω = 0 a change of
    coordinates only), so that blade modes are labelled collective or cyclic."""
    from mbs.analysis.linearize import linearize, mbc_transform, modes

    over = {"lock_rotor": 1, "omega0": 0.0, "e": 0.0}
    if not damping:
        over.update(zeta_tower=0.0, zeta_blade=0.0, b2=0.0)
    p = _check({**(params or {}), **over})
    cm = compiled(p, "runup")
    lin = linearize(cm)
    if p["blades"] >= 3 and not p["rigid_blades"]:
        mbc = mbc_transform(lin, _blade_coordinate_indices(lin, p["blades"]), 0.0, 0.0)
        md = modes(mbc)
        return cm, lin, md, label_modes(md, mbc.mass)
    md = modes(lin)
    return cm, lin, md, label_modes(md, lin.mass)


def component_frequencies(params: dict | None = None) -> dict:
    """Frequencies [rad/s] of the components as beam finite elements, independent of the
    multibody model:

    - ``tower_fore_aft``: the tube (``tower_elements``) clamped, with the top mass m* + m2 and
      the gondola's and rotor's rotary inertia at the top (the rotor rigid on the gondola);
    - ``tower_side_side``: the same tube with the gondola on top and the rotor mass m2 on a
      spring c2 along X at the top (the turbine's shaft), rotor and gondola rotary inertia at
      the top; the lowest three of that system;
    - ``rotor_vertical``: ``√(c2/m2)`` (the rotor on the shaft along Z, the tube axially rigid);
    - ``blade_flap``, ``blade_edge``: the blade clamped at its root, not spinning.
    """
    import scipy.linalg

    p = _check(params or {})
    sec = tube_section(p["D0"], p["D1"], p["E"], p["rho"])
    rotor = rotor_properties(p)
    J_world = np.diag([p["J_gondola_x"], p["J_gondola_y"], p["J_gondola_z"]]) \
        + rotor["rotor_inertia"]
    J_tower = R_TOWER.T @ J_world @ R_TOWER
    J_tower = 0.5 * (J_tower + J_tower.T)

    def fe(top_mass: float):
        return beam_fe(p["L"], EA=sec.EA, EIy=sec.EI, EIz=sec.EI, GJ=sec.GJ, rhoA=sec.rhoA,
                       rhoJ=sec.rhoJ, n_elements=p["tower_elements"], rhoIy=sec.rhoI,
                       rhoIz=sec.rhoI, rotary_inertia=False, point_masses={-1: top_mass},
                       point_inertias={-1: J_tower})

    fa = modal_reduction(fe(p["m_gondola"] + p["m2"]), modes={"bend_z": 3})
    ss_fe = fe(p["m_gondola"])
    free = ss_fe.free_dofs
    top_y = 6 * (ss_fe.n_nodes - 1) + 1  # tower body y = world X
    fam = np.isin(free % 6, (1, 5))  # bend_y family: uy, θz
    dofs = free[fam]
    K = ss_fe.K[np.ix_(dofs, dofs)]
    M = ss_fe.M_lumped[np.ix_(dofs, dofs)]
    n = dofs.size
    Ka = np.zeros((n + 1, n + 1))
    Ma = np.zeros((n + 1, n + 1))
    Ka[:n, :n] = K
    Ma[:n, :n] = M
    j = int(np.flatnonzero(dofs == top_y)[0])
    Ka[j, j] += p["c2"]
    Ka[n, n] = p["c2"]
    Ka[j, n] = Ka[n, j] = -p["c2"]
    Ma[n, n] = p["m2"]
    lam = scipy.linalg.eigh(Ka, Ma, eigvals_only=True)
    out = {
        "tower_fore_aft": fa.frequencies.tolist(),
        "tower_side_side": np.sqrt(np.clip(lam[:3], 0.0, None)).tolist(),
        "rotor_vertical": math.sqrt(p["c2"] / p["m2"]),
    }
    if p["blades"]:
        blade = beam_modes(p["blade_length"], EA=p["blade_EA"], EIy=p["blade_EI_flap"],
                           EIz=p["blade_EI_edge"], GJ=p["blade_GJ"], rhoA=p["blade_rhoA"],
                           rhoJ=p["blade_rhoJ"], n_elements=p["blade_elements"],
                           modes={"bend_z": 2, "bend_y": 2})
        out["blade_flap"] = [float(blade.frequencies[blade.mode_index(f"bend_z{k}")])
                             for k in (1, 2)]
        out["blade_edge"] = [float(blade.frequencies[blade.mode_index(f"bend_y{k}")])
                             for k in (1, 2)]
    return out


def _blade_coordinate_indices(lin, n_blades: int) -> list[list[int]]:
    groups = []
    for k in range(1, n_blades + 1):
        groups.append([i for i, c in enumerate(lin.coord_names) if c.startswith(f"blade{k}.")])
    return groups


def campbell(params: dict | None = None, speeds=None, n_azimuth: int = 6) -> dict:
    """Campbell diagram: modes in multi-blade coordinates against the rotor speed.

    At each speed Ω [rad/s] (default 0…30 rad/s) the rotor angle is prescribed at constant
    speed (e = 0), the model is linearized (``mbs.linearize``) at ``n_azimuth`` azimuths over a
    blade passage 2π/N, transformed to multi-blade coordinates and averaged (Bir 2008); the
    modes of the averaged matrix are tracked from speed to speed by MAC and labelled.
    Returns ``speeds``, ``omega`` (n_speeds × n_modes) [rad/s], ``damping_ratio`` and
    ``labels`` (per tracked mode: its most frequent label where Ω > 0) and
    ``labels_per_speed``.
    """
    from mbs.analysis.linearize import linearize, mbc_average, mbc_transform, modes, track_modes

    p = _check({**(params or {}), "lock_rotor": 1, "omega0": 0.0, "e": 0.0})
    nb = p["blades"]
    if nb < 3 or p["rigid_blades"]:
        raise _error("the Campbell diagram in multi-blade coordinates needs at least 3 "
                     f"flexible blades; got blades={nb}, rigid_blades={p['rigid_blades']}")
    speeds = np.linspace(0.0, 30.0, 16) if speeds is None else np.asarray(speeds, dtype=float)
    cm = compiled(p, "runup")
    steps = []
    weight = None
    for om in speeds:
        mbcs = []
        for j in range(n_azimuth):
            psi = 2.0 * math.pi * j / (n_azimuth * nb)
            lin = linearize(cm, prescribed={"rotor_angle": (psi, om, 0.0)})
            mbcs.append(mbc_transform(lin, _blade_coordinate_indices(lin, nb), psi, om))
        avg = mbc_average(mbcs)
        if weight is None:  # kinetic-energy weights of the coordinates, for the MAC
            weight = np.clip(np.diag(avg.mass), 0.0, None)
        md = modes(avg)
        steps.append((md, label_modes(md, avg.mass)))
    counts = {len(md) for md, _ in steps}
    if len(counts) != 1:
        raise _error(f"campbell: the number of modes changes along the sweep ({counts})")
    perms = track_modes([md.shapes for md, _ in steps], weight=weight)
    omega = np.array([md.omega[pm] for (md, _), pm in zip(steps, perms)])
    zeta = np.array([md.damping_ratio[pm] for (md, _), pm in zip(steps, perms)])
    labels_each = [[lab[i] for i in pm] for (_, lab), pm in zip(steps, perms)]
    labels = []
    for k in range(omega.shape[1]):
        # the most frequent label where the rotor turns (at rest FW and BW are one pair)
        seq = [row[k] for row, om in zip(labels_each, speeds) if om > 0.0] \
            or [row[k] for row in labels_each]
        labels.append(max(sorted(set(seq)), key=seq.count))
    return {"speeds": speeds.tolist(), "omega": omega.tolist(), "damping_ratio": zeta.tolist(),
            "labels": labels, "labels_per_speed": labels_each}


def ground_frf(params: dict | None = None, omegas=None) -> dict:
    """Frequency responses at standstill (rotor locked) from the ground acceleration along X
    (input ``ground.x``, [m/s²]) to the tower-top displacement along X relative to the base
    [m per m/s²], the base shear along X [N per m/s²] and the overturning moment about Y
    [N·m per m/s²]: ``H(iω) = C·(iωI − A)⁻¹·B + D`` of the linearized model. At ω → 0 the base
    shear tends to the total mass (the structure follows the base)."""
    from mbs.analysis.linearize import frequency_response

    cm, lin, md, labels = standstill(params)
    omegas = np.linspace(0.5, 60.0, 600) if omegas is None else np.asarray(omegas, dtype=float)
    tower = cm.builder.bodies["tower"].flex
    top = R_TOWER @ tower.phi[-1]
    C_top = lin.output_matrix({f"tower.{mn}": top[0, i]
                               for i, mn in enumerate(tower.mode_names)})
    u = lin.input_index("ground.x")
    iry = lin.input_index("ground.ry")
    C = np.vstack([C_top, lin.C_reaction[u], lin.C_reaction[iry]])
    D = np.array([[0.0], [lin.D_reaction[u, u]], [lin.D_reaction[iry, u]]])
    H = frequency_response(lin.A, lin.B[:, [u]], C, D, omegas)[:, :, 0]
    total = float(sum(b.mass for b in cm.builder.bodies.values()))
    return {"omega": omegas, "tower_top": H[:, 0], "base_shear": H[:, 1],
            "overturning_moment": H[:, 2], "total_mass": total,
            "static_shear": complex(frequency_response(lin.A, lin.B[:, [u]], C, D, [0.0])
                                    [0, 1, 0]).real}


def analytic(params: dict) -> dict:
    """Linear analysis for ``mbs analytic wind_turbine``: standstill modes (labelled) beside the
    component finite-element frequencies, the equivalent Fig. 1c data and its ω1…ω3, and a
    Campbell diagram (three or more flexible blades)."""
    from mbs.models import rotor_column as rc

    p = _check(params)
    cm, lin, md, labels = standstill(p)
    eq = equivalent_rotor_column(p)
    e = eq["params"]
    K = np.array([[e["c1"] + e["c2"], -e["c2"]], [-e["c2"], e["c2"]]])
    w12 = np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(np.diag([e["m1"], e["m2"]]), K)).real))
    out = {
        "n_dof": cm.n_dof,
        "free_coordinates": lin.coord_names,
        "standstill": [{"label": lab, "omega": float(w), "frequency_hz": float(w / 2 / np.pi),
                        "damping_ratio": float(z)}
                       for lab, w, z in zip(labels, md.omega, md.damping_ratio)],
        "components": component_frequencies(p),
        "equivalent_rotor_column": {**{k: v for k, v in eq.items() if k != "params"},
                                    "params": e,
                                    "omega": [float(w12[0]), float(w12[1]),
                                              math.sqrt(e["c2"] / e["m2"])],
                                    "omega_1": rc.omega1(e)},
    }
    if p["blades"] >= 3 and not p["rigid_blades"]:
        out["campbell"] = campbell(p)
    return out


def format_analytic(result: dict) -> str:
    """Human-readable text of :func:`analytic`."""
    lines = [f"wind_turbine linear analysis ({result['n_dof']} coordinates)",
             "", "Standstill modes (rotor locked, e = 0):",
             f"  {'mode':<28} {'ω [rad/s]':>10} {'f [Hz]':>8} {'ζ':>8}"]
    for m in result["standstill"]:
        lines.append(f"  {m['label']:<28} {m['omega']:10.3f} {m['frequency_hz']:8.3f} "
                     f"{m['damping_ratio']:8.4f}")
    c = result["components"]
    lines += ["", "Component finite-element frequencies [rad/s]:",
              "  tower fore-aft with top mass: "
              f"{', '.join(f'{w:.3f}' for w in c['tower_fore_aft'])}",
              "  tower side-side with gondola and rotor on the shaft spring: "
              f"{', '.join(f'{w:.3f}' for w in c['tower_side_side'])}",
              f"  rotor on the shaft, vertical: {c['rotor_vertical']:.3f}"]
    if "blade_flap" in c:
        lines.append(f"  blade clamped: flap {c['blade_flap'][0]:.3f}, {c['blade_flap'][1]:.3f}; "
                     f"edge {c['blade_edge'][0]:.3f}, {c['blade_edge'][1]:.3f}")
    e = result["equivalent_rotor_column"]
    ep = e["params"]
    lines += ["", "Equivalent Fig. 1c system (first side-side tower mode):",
              f"  m1 = {ep['m1']:.1f} kg (m_r = {e['m_r']:.1f} kg), c1 = {ep['c1']:.5g} N/m, "
              f"b1 = {ep['b1']:.5g} N·s/m; omega = "
              f"{', '.join(f'{w:.3f}' for w in e['omega'])} rad/s"]
    if "campbell" in result:
        cb = result["campbell"]
        sp = cb["speeds"]
        lines += ["", f"Campbell diagram, ω [rad/s] at Ω = {sp[0]:g} … {sp[-1]:g} rad/s:"]
        om = np.array(cb["omega"])
        for k, lab in enumerate(cb["labels"]):
            lines.append(f"  {lab:<28} {om[0, k]:9.3f} → {om[-1, k]:9.3f}")
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------
# Figures of the linear analysis
# --------------------------------------------------------------------------------------------
def steady_speed(params: dict | None = None) -> float:
    """The rotor speed where the drive balances the resistance, M0 − k_d·Ω − k_c·Ω² = 0
    [rad/s] (the run-up's end, unbalance aside)."""
    p = _check(params or {})
    M0, kd, kc = 300.0 * p["tau"], p["k_d"], p["k_c"]
    if kc == 0.0:
        return M0 / kd if kd > 0 else math.inf
    return (-kd + math.sqrt(kd * kd + 4.0 * kc * M0)) / (2.0 * kc)


def plot_campbell(data: dict, path, params: dict | None = None, top: float = 100.0) -> Path:
    """The Campbell diagram of :func:`campbell` (modes below ``top`` rad/s) with the 1P, 3P,
    6P lines and the steady rotor speed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mbs.solve.result import write_atomic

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
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mbs.solve.result import write_atomic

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


def main(argv: list[str] | None = None) -> int:
    """Write the figures of ``docs/wind_turbine.md`` into ``--out``: the Fig. 6 plot and the
    time histories of the earthquake scenario, the Campbell diagram and the frequency
    responses."""
    import argparse

    from mbs.app.sweep import run_scenario

    ap = argparse.ArgumentParser(prog="python -m models.wind_turbine", description=main.__doc__)
    ap.add_argument("--out", default="docs/img")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    import mbs.models.wind_turbine as module

    _, result, _ = run_scenario(module, "earthquake", {}, progress=False)
    files = plots(result, result.meta["params"], "earthquake", out)
    files.append(plot_campbell(campbell(), out / "wind_turbine_campbell.png"))
    files.append(plot_frf(ground_frf(), out / "wind_turbine_frf.png"))
    for f in files:
        print(f)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
