"""The turbine model from engine primitives: ``build``, its visuals, the scenarios' moving base
(``prepare``), the rebuild of a result for replay (``replay_model``) and ``compiled``."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import trimesh

import mbs
from mbs.core.prescribed import Constant, HarmonicPulse, MotionLaw
from mbs.excitation.ground import add_ground_motion
from mbs.flex.flexible import flexible_body_from_beam

from .components import blade_axes, rotor_properties, tower_body
from .parameters import G_PAPER, R_TOWER, SCENARIOS, check_params, error, load_record


def build(**params) -> mbs.Model:
    """The wind power generator from engine primitives; see the module docstring. A ``record``
    that does not parse fails here, before any simulation."""
    p = check_params(params)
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
        R = blade_axes(2.0 * math.pi * k / n)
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
    p = check_params(params)
    if scenario == "earthquake":
        law = HarmonicPulse(p["quake_g"] * G_PAPER * math.pi, math.pi, p["quake_start"],
                            p["quake_duration"])
    elif scenario == "accelerogram":
        law = load_record(p)
    elif scenario == "runup":
        law = Constant(0.0)
    else:
        raise error(f"unknown scenario {scenario!r}. Valid scenarios: {list(SCENARIOS)}")
    add_ground_motion(model, x=law, y=Constant(0.0), rx=Constant(0.0), ry=Constant(0.0))


def replay_model(params: dict, scenario: str | None,
                 motion: Mapping[str, MotionLaw]) -> mbs.Model:
    """The model of a result rebuilt for replaying it (the hook of ``mbs view``), without the
    accelerogram file: ``params`` and ``scenario`` are the result's; for the ``accelerogram``
    scenario the parameter ``record`` is not read (the file may have moved or gone) and
    ``ground.x`` follows ``motion["ground.x"]``, the stored-samples law of the result's base
    motion (``mbs.app.view.stored_motion``); the other scenarios are built and prepared as for
    the run. The coordinates are those of the run."""
    if scenario != "accelerogram":
        p = check_params(params)
        model = build(**p)
        if scenario is not None:
            prepare(model, scenario, p)
        return model
    if "ground.x" not in motion:
        raise error("replay of the accelerogram scenario: the result holds no samples of "
                    "ground.x")
    model = build(**check_params({**params, "record": ""}))
    add_ground_motion(model, x=motion["ground.x"], y=Constant(0.0), rx=Constant(0.0),
                      ry=Constant(0.0))
    return model


def compiled(params: dict | None = None, scenario: str = "runup"):
    """Build, prepare and compile: the compiled model of ``scenario`` with ``params``."""
    p = check_params(params or {})
    model = build(**p)
    prepare(model, scenario, p)
    return model.compile()
