"""What a run of the turbine yields: sensor time histories and the key figures (``summary``)."""

from __future__ import annotations

import numpy as np

import mbs
from mbs.core.kernels import kinematics
from mbs.models import rotor_column as rc

from .assembly import compiled
from .parameters import R_TOWER, check_params
from .reduction import equivalent_rotor_column


def _blade_names(cm) -> list[str]:
    return [b for b in cm.body_names if b.startswith("blade")]


def sensors(result: mbs.Result, params: dict, scenario: str | None, cm) -> dict:
    """Time histories (world axes, relative to the base): ``omega`` [rad/s]; ``tower_top``
    (nt, 2) top-node displacement along X, Y [m]; ``rotor_displacement`` (nt, 3) rotor centre
    [m]; ``blade_tip`` (nt, N, 2) flapwise and edgewise tip deflection of each blade [m] (zero
    for rigid blades); ``base_shear`` (nt, 2) along X, Y [N] and ``base_moment`` (nt, 2) about
    X, Y [N·m], the reactions of the prescribed base coordinates."""
    tower = cm.flexible["tower"]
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
        flex = cm.flexible.get(b)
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


def ensure_sensors(result: mbs.Result, params: dict, scenario: str | None) -> dict:
    if "tower_top" in result.sensors:
        return result.sensors
    cm = compiled(params, scenario or "runup")
    return sensors(result, params, scenario, cm)


def summary(result: mbs.Result, params: dict, scenario: str | None = None) -> dict:
    """Key figures: rotor speed (final, largest, largest drop below its running maximum, when it
    first passes ω1 of the equivalent Fig. 1c system), peak tower-top, rotor and blade-tip
    displacements relative to the base, peak base shear and overturning moment."""
    p = check_params(params)
    s = ensure_sensors(result, p, scenario)
    om = s["omega"]
    eq = equivalent_rotor_column(p)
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
