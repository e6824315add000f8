"""The NREL 5-MW as an engine model: ``build``, ``prepare``, ``replay_model``,
``initial_state`` and ``compiled``."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import trimesh

import mbs
from mbs.analysis.equilibrium import static_equilibrium
from mbs.core.joints import reflected_inertia
from mbs.core.prescribed import Constant, HarmonicPulse, MotionLaw
from mbs.excitation.ground import add_ground_motion

from .parameters import G_PAPER, SCENARIOS, check_params, error, load_record
from .structure import (
    R_TOWER,
    beams,
    blade_damping,
    damped_body,
    elastodyn,
    geometry,
    gravity,
    tower_damping,
)

#: The hub as ElastoDyn has it: a point mass with a polar inertia about the shaft; here a thin
#: disc of that polar inertia (diametral moments half of it, 0.3 % of the rotor's).
_DISC = np.diag([1.0, 0.5, 0.5])


def build(**params) -> mbs.Model:
    """The land-based NREL 5-MW from its ElastoDyn files (see the package docstring)."""
    p = check_params(params)
    if p["record"]:
        load_record(p)
    main = elastodyn()
    geo = geometry(main)
    m = mbs.Model("nrel_5mw", gravity=gravity(main, p["gravity"]))
    m.params = dict(p)
    blade, tower = beams(main, p)
    m.add_flexible_body("tower", damped_body("tower", tower, tower_damping(main, tower)),
                        orientation=R_TOWER)
    m.add_body("nacelle", mass=main.nacelle_mass, com=geo.nacelle_com().position,
               parent="tower", node=tower.n_nodes - 1, orientation=R_TOWER.T)
    shaft = geo.shaft_frame()
    m.add_body("generator", mass=0.0, parent="nacelle", at=shaft.position,
               orientation=shaft.rotation,
               joint=mbs.Revolute(axis=(1, 0, 0), names=("generator",), qd0=p["omega0"],
                                  armature=reflected_inertia(main.generator_inertia,
                                                             main.gearbox_ratio)))
    m.add_body("hub", mass=main.hub_mass, com=geo.hub_com("shaft").position,
               inertia=main.hub_inertia * _DISC, parent="generator",
               joint=mbs.Revolute(axis=(1, 0, 0), names=("drivetrain",)))
    m.add_coordinate_spring("drivetrain", "drivetrain", stiffness=main.drivetrain_stiffness,
                            damping=main.drivetrain_damping)
    body = damped_body("blade", blade, blade_damping(main, blade))
    for k, root in enumerate(geo.blade_root_frames(0.0, frame="shaft")):
        m.add_flexible_body(f"blade{k + 1}", body, parent="hub", at=root.position,
                            orientation=root.rotation)
    if p["generator_locked"]:
        m.prescribe("generator", Constant(0.0))
    elif p["drive_torque"] > 0.0:
        m0 = p["drive_torque"]
        m.add_coordinate_force("drive", "generator", (m0, -m0 / p["rated_speed"]))
    _add_visuals(m, main, geo)
    return m


def _add_visuals(m: mbs.Model, main, geo) -> None:
    """The nacelle as a box about its mass centre and the hub as a sphere; the tower and
    blades are drawn deformed by the viewer (tube segments through their nodes)."""
    box = trimesh.creation.box(extents=(14.0, 4.0, 4.0))
    T = np.eye(4)
    T[:3, 3] = geo.nacelle_com().position
    m.add_visual("nacelle", box, color=(0.85, 0.85, 0.88), opacity=0.8, origin=T)
    sphere = trimesh.creation.icosphere(subdivisions=2, radius=main.hub_radius * 1.2)
    m.add_visual("hub", sphere, color=(0.27, 0.47, 0.71))


def _quake_law(p: dict, scenario: str):
    if scenario == "earthquake":
        return HarmonicPulse(p["quake_g"] * G_PAPER * math.pi, math.pi, p["quake_start"],
                             p["quake_duration"])
    if scenario == "accelerogram":
        return load_record(p)
    return Constant(0.0)


def _on_base(model: mbs.Model, p: dict, law) -> None:
    """The base moves by ``law`` side-to-side (world y) or fore–aft (x); the other horizontal
    translation and the two tilts are held at 0, so their reactions are the base shear and the
    overturning moments."""
    x, y = (Constant(0.0), law) if p["quake_side_side"] else (law, Constant(0.0))
    add_ground_motion(model, x=x, y=y, rx=Constant(0.0), ry=Constant(0.0))


def prepare(model: mbs.Model, scenario: str, params: dict) -> None:
    """Put the model on its base: at rest for ``decay`` and ``runup``, the paper's cosine for
    ``earthquake``, the record for ``accelerogram``."""
    if scenario not in SCENARIOS:
        raise error(f"unknown scenario {scenario!r}. Valid scenarios: {list(SCENARIOS)}")
    p = check_params(params)
    _on_base(model, p, _quake_law(p, scenario))


def replay_model(params: dict, scenario: str | None,
                 motion: Mapping[str, MotionLaw]) -> mbs.Model:
    """The model of a result rebuilt for ``mbs view`` without the accelerogram file: the base
    follows the stored samples of the result (``motion``) for the ``accelerogram`` scenario."""
    p = check_params(params)
    if scenario != "accelerogram":
        model = build(**p)
        if scenario is not None:
            prepare(model, scenario, p)
        return model
    axis = "ground.y" if p["quake_side_side"] else "ground.x"
    if axis not in motion:
        raise error(f"replay of the accelerogram scenario: the result holds no samples of "
                    f"{axis}")
    model = build(**{**p, "record": ""})
    _on_base(model, p, motion[axis])
    return model


def initial_state(cm, params: dict, scenario: str | None) -> tuple[np.ndarray, np.ndarray]:
    """Where a scenario starts: parked scenarios at the static equilibrium under gravity
    (blades and tower sagged), ``decay`` with the tower top displaced ``decay_top`` fore–aft
    on top of it; ``runup`` from the undeformed state at rest (``omega0``)."""
    p = check_params(params)
    q0, v0 = cm.q0.copy(), cm.v0.copy()
    if scenario == "runup" or not p["generator_locked"]:
        return q0, v0
    eq = static_equilibrium(cm)
    q0 = eq.q.copy()
    if scenario == "decay" and p["decay_top"]:
        tower = cm.flexible["tower"]
        mode = "bend_z1"
        k = tower.mode_names.index(mode)
        top = (R_TOWER @ tower.phi[-1])[0, k]  # world x of the top per unit modal coordinate
        q0[cm.q_index(f"tower.{mode}")] += p["decay_top"] / top
    return q0, v0


def compiled(params: dict | None = None, scenario: str = "decay"):
    """Build, prepare and compile: the compiled model of ``scenario`` with ``params``."""
    p = check_params(params or {})
    model = build(**p)
    prepare(model, scenario, p)
    return model.compile()
