"""Drivetrains: rotor inertias on joint axes (armature), geared (reflected) inertias, and the
inertias at the edge of the triangle inequality."""

from __future__ import annotations

import numpy as np
import pytest

import mbs
from mbs.analysis.energy import mechanical_energy
from mbs.analysis.linearize import linearize, modes
from mbs.core.joints import reflected_inertia
from mbs.core.reference import reference_terms

G = 9.81


def pendulum(armature: float) -> mbs.Model:
    m = mbs.Model("pendulum", gravity=(0.0, 0.0, -G))
    m.add_body("link", mass=3.0, com=(0.0, 0.0, -0.8), inertia=(0.2, 0.2, 0.05),
               joint=mbs.Revolute(axis=(0, 1, 0), q0=0.3, armature=armature))
    return m


def test_pendulum_with_an_armature_has_the_closed_form_frequency():
    """ω² = m g l / (m l² + J_y + J_a) about the hanging equilibrium."""
    for a in (0.0, 1.5):
        md = modes(linearize(pendulum(a).compile(), q=np.zeros(1)))
        expected = 3.0 * G * 0.8 / (3.0 * 0.8 ** 2 + 0.2 + a)
        assert md.omega[0] ** 2 == pytest.approx(expected, rel=1e-7)


def test_armature_conserves_energy_and_matches_the_reference_terms(rng):
    m = mbs.Model("double", gravity=(0.0, 0.0, -G))
    m.add_body("a", mass=2.0, com=(0.0, 0.0, -0.5), inertia=(0.1, 0.1, 0.02),
               joint=mbs.Revolute(axis=(0, 1, 0), q0=1.0, armature=0.7))
    m.add_body("b", mass=1.0, com=(0.0, 0.0, -0.4), inertia=(0.05, 0.05, 0.01), parent="a",
               at=(0.0, 0.0, -1.0),
               joint=mbs.Revolute(axis=(0, 1, 0), q0=-0.5, qd0=2.0, armature=0.3))
    m.add_body("c", mass=0.5, parent="b", at=(0.0, 0.0, -0.8),
               joint=mbs.Prismatic(axis=(0, 0, 1), armature=0.2))
    m.add_coordinate_spring("slide", "c.s", stiffness=50.0)
    cm = m.compile()
    ws = cm.new_workspace()
    q = rng.normal(size=cm.arrays.nq)
    v = rng.normal(size=cm.arrays.nv)
    M_ref, B_ref, _ = reference_terms(m, q, v)
    mbs.core.entry.evaluate(cm, ws, 0.0, q, v)
    assert np.allclose(ws.M, M_ref, rtol=1e-12, atol=1e-12)
    assert np.diag(ws.M)[cm.v_index("c.s")] == pytest.approx(0.5 + 0.2)
    r = mbs.simulate(cm, 5.0, dt_out=0.05, rtol=1e-11, atol=1e-12)
    e = np.array([mechanical_energy(cm, qq, vv)["total"] for qq, vv in zip(r.q, r.qd)])
    assert np.abs(e - e[0]).max() < 1e-7 * np.abs(e).max()
    # the armature really is in the energy: without it the total would drift
    kin_without = 0.5 * np.sum(cm.arrays.armature * r.qd ** 2, axis=1)
    assert np.ptp(e - kin_without) > 1e3 * np.abs(e - e[0]).max()


def test_geared_generator_against_the_two_inertia_torsion_closed_form():
    """A rotor of polar inertia J_r on a shaft spring k to a generator of inertia J_g geared
    at n: one rigid rotation and ω² = k (1/J_r + 1/(J_g n²)) (the NREL 5-MW drivetrain)."""
    J_rotor, J_gen, ratio, k = 38.759e6, 534.116, 97.0, 867.637e6
    m = mbs.Model("drivetrain")
    m.add_body("gearbox", mass=0.0, joint=mbs.Revolute(
        axis=(1, 0, 0), names=("generator",), armature=reflected_inertia(J_gen, ratio)))
    m.add_body("rotor", mass=1.0e5, inertia=(J_rotor, J_rotor / 2, J_rotor / 2),
               parent="gearbox", joint=mbs.Revolute(axis=(1, 0, 0), names=("shaft",)))
    m.add_coordinate_spring("shaft", "shaft", stiffness=k)
    md = modes(linearize(m.compile()))
    expected = k * (1 / J_rotor + 1 / (J_gen * ratio ** 2))
    assert md.omega[-1] ** 2 == pytest.approx(expected, rel=1e-7)
    assert md.frequency[-1] == pytest.approx(np.sqrt(expected) / (2 * np.pi), rel=1e-7)


def test_inertias_at_the_triangle_edge_are_accepted_and_the_impossible_rejected():
    m = mbs.Model("edges")
    m.add_body("rod", mass=1.0, inertia=(0.0, 0.5, 0.5), joint=mbs.Revolute())
    m.add_body("disc", mass=1.0, inertia=(0.25, 0.25, 0.5), parent="rod",
               joint=mbs.Revolute())
    m.compile()
    with pytest.raises(mbs.ModelError, match=r"'hub'.*triangle.*armature"):
        mbs.Model("bad").add_body("hub", mass=1.0, inertia=(0.0, 0.0, 1.0),
                                  joint=mbs.Revolute())


@pytest.mark.parametrize("value, message", [(-1.0, "≥ 0"), (float("nan"), "finite"),
                                            ("big", "real number")])
def test_bad_armature_is_named(value, message):
    m = mbs.Model("bad")
    m.add_body("link", mass=1.0, joint=mbs.Revolute(armature=value))
    named = rf"revolute joint of body 'link'.*armature.*{message}"
    with pytest.raises(mbs.ModelError, match=named):
        m.compile()
    with pytest.raises(mbs.ModelError, match="ratio"):
        reflected_inertia(1.0, 0.0)
