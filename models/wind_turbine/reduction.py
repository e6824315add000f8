"""The reduction of the turbine to the analytical model of Fig. 1c (``rotor_column``)."""

from __future__ import annotations

import mbs
from mbs.models import rotor_column as rc

from .components import tower_body
from .parameters import R_TOWER, check_params


def equivalent_rotor_column(params: dict) -> dict:
    """The Fig. 1c system equivalent to this turbine with its first side–side tower mode.

    With the mode's top displacement φ (X, per unit modal coordinate η) and top rotation ψ
    (about Y), its modal mass, stiffness and damping ``Me, Ke, De`` (``mbs.flex.flexible``)
    reduce to the top as ``m_r = Me/φ²``, ``c1 = Ke/φ²``, ``b1 = De/φ²`` (Eq. 2 with the FE
    mode). The gondola and the (locked) rotor turn with the top: their moments about Y add
    ``(J_gondola_y + J_C)·(ψ/φ)²``. So ``m1 = m_r + m* + (J_gondola_y + J_C)·ψ²/φ²``; m2, J_C, c2,
    e and the drive carry over. The turbine's shaft damper b2 acts between stator and rotor,
    whereas ``rotor_column``'s b2, b3 act on absolute rates: :func:`reduced_model` replaces them
    by a relative damper. Returns ``{"params": rotor_column parameters, ...}`` with the pieces.
    """
    p = check_params(params)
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
    eq = equivalent_rotor_column(params)
    m = rc.build(**eq["params"])
    m.add_spring_damper("shaft_damper", "shaft_stator", "shaft_rotor",
                        damping=(eq["shaft_damping"], eq["shaft_damping"], 0.0))
    return m
