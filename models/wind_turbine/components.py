"""The turbine's components from beam finite elements: the blade and its mass budget in the
rotor, and the tower as a modal flexible body carrying the top mass."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from mbs.flex.fem import ModalBeam, beam_fe, beam_modes, modal_reduction, tube_section
from mbs.flex.flexible import FlexibleBodyData, flexible_body_from_beam
from mbs.flex.invariants import lumped_mass_properties

from .parameters import R_TOWER, check_params, error


def blade_axes(azimuth: float) -> np.ndarray:
    """Blade body axes → hub axes at ``azimuth`` ψ: columns e_r = (sin ψ, 0, cos ψ),
    e_t = Y × e_r (edgewise), Y (flapwise)."""
    er = np.array([math.sin(azimuth), 0.0, math.cos(azimuth)])
    ey = np.array([0.0, 1.0, 0.0])
    return np.column_stack([er, np.cross(ey, er), ey])


def blade_beam(params: dict) -> ModalBeam:
    """The blade as a clamped beam along its body x: finite elements and the flapwise
    (``bend_z``) and edgewise (``bend_y``) modes (at least one mode, also for rigid blades,
    whose mass data come from the same nodes)."""
    p = check_params(params)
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


def rotor_properties(params: dict) -> dict:
    """Mass budget of the rotor (hub axes, at the hub centre, rotor angle 0).

    A blade has mass ``m_b = Σ m_k`` and moment about the shaft axis
    ``J_b = Σ_k m_k·(r_h + x_k)² + J_k,zz`` (its nodes at ``x_k`` from the root, ``r_h`` the hub
    radius). The hub keeps ``m_hub = m2 − N·m_b`` and ``J_hub = J_C − N·J_b`` (a thin disc:
    diametral moments ``J_hub/2``), both > 0. Returns the blade data, the hub data and the
    whole rotor's inertia tensor about its centre (hub axes)."""
    p = check_params(params)
    n = p["blades"]
    beam = blade_beam(p)
    m_b, c_b, J_bc = lumped_mass_properties(beam.masses, beam.positions, beam.inertias)
    J_tensor = np.zeros((3, 3))
    com_sum = np.zeros(3)
    for k in range(n):
        R = blade_axes(2.0 * math.pi * k / n)
        r = p["hub_radius"] * R[:, 0] + R @ c_b
        J_tensor += R @ J_bc @ R.T + m_b * (r @ r * np.eye(3) - np.outer(r, r))
        com_sum += m_b * r
    J_b = float(J_tensor[1, 1] / n) if n else 0.0
    m_hub = p["m2"] - n * m_b
    J_hub = p["J_C"] - n * J_b
    if n and m_hub <= 0.0:
        raise error(f"the {n} blades weigh {n * m_b:.4g} kg, not less than the rotor mass "
                    f"m2 = {p['m2']} kg (parameters blades, blade_rhoA, blade_length)")
    if n and J_hub <= 0.0:
        raise error(f"the {n} blades' polar inertia {n * J_b:.4g} kg·m² is not less than "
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
    p = check_params(params)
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
    p = check_params(params)
    beam = tower_beam(p)
    D = np.diag(2.0 * p["zeta_tower"] * beam.frequencies)
    return flexible_body_from_beam("tower", beam, damping=D, stiffening=True)
