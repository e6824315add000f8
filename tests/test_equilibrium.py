"""Static equilibrium (``mbs.analysis.equilibrium``) against closed forms and an independent
minimization of the potential energy, the linearization there, held cyclic coordinates and the
failure message."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.optimize

import mbs
from mbs.analysis import linearize_at_equilibrium, modes, static_equilibrium
from mbs.flex.fem import beam_modes, tube_section
from mbs.flex.flexible import flexible_body_from_beam

G = 9.81


def inverted_pendulum(k: float, mass: float = 2.0, length: float = 1.0, J: float = 0.1,
                      theta0: float = 1.0) -> mbs.Model:
    """A link standing up on a revolute joint about Y, its mass centre at ``length`` above the
    joint, a torsional spring ``k`` at θ = 0 (upright): V = ½kθ² + m·g·l·cos θ."""
    m = mbs.Model("inverted pendulum", gravity=(0.0, 0.0, -G))
    m.add_body("link", mass=mass, com=(0.0, 0.0, length), inertia=(J, J, J),
               joint=mbs.Revolute(axis=(0, 1, 0), names=("theta",), q0=theta0))
    m.add_coordinate_spring("spring", "theta", stiffness=k)
    return m


def test_pendulum_on_a_torsional_spring_buckles_to_the_closed_form_angle():
    """k·θ = m·g·l·sin θ (k < m·g·l: the upright position is unstable) and, linearized there,
    ω² = (k − m·g·l·cos θ)/(m·l² + J)."""
    mass, length, J, k = 2.0, 1.0, 0.1, 15.0
    cm = inverted_pendulum(k, mass, length, J).compile()
    eq = static_equilibrium(cm)
    theta = scipy.optimize.brentq(lambda t: k * t - mass * G * length * np.sin(t), 0.1, 3.0)
    assert eq.success and eq.status == 0 and eq.held == []
    assert eq.q[0] == pytest.approx(theta, abs=1e-10)
    assert eq.residual <= 1e-8 and 1 <= eq.iterations <= 10
    assert eq.coord_names == ["theta"] and eq.worst == "theta"
    lin = linearize_at_equilibrium(cm)
    assert np.abs(lin.qdd).max() <= 1e-8
    w2 = (k - mass * G * length * np.cos(theta)) / (mass * length**2 + J)
    md = modes(lin)
    assert md.rigid == 0 and len(md) == 1
    assert md.omega[0] ** 2 == pytest.approx(w2, rel=1e-7)
    # from near the upright, Newton finds the upright (unstable) equilibrium instead
    assert static_equilibrium(cm, [0.05]).q[0] == pytest.approx(0.0, abs=1e-10)


def two_link_chain(k1: float, k2: float):
    """Two links hanging from a revolute joint about Y, the second on the first, each with a
    torsional spring at 0 with the chain horizontal along +X (a rotation θ about Y turns X to
    −Z); link i of mass m_i, its mass centre at c_i, length l_i."""
    m1, m2, l1, c1, c2 = 3.0, 1.5, 1.2, 0.6, 0.5
    m = mbs.Model("chain", gravity=(0.0, 0.0, -G))
    m.add_body("l1", mass=m1, com=(c1, 0, 0), inertia=(0.05, 0.4, 0.4),
               joint=mbs.Revolute(axis=(0, 1, 0), names=("t1",)))
    m.add_body("l2", mass=m2, com=(c2, 0, 0), inertia=(0.02, 0.1, 0.1), parent="l1",
               at=(l1, 0, 0), joint=mbs.Revolute(axis=(0, 1, 0), names=("t2",)))
    m.add_coordinate_spring("k1", "t1", stiffness=k1)
    m.add_coordinate_spring("k2", "t2", stiffness=k2)

    def gradient(t: np.ndarray) -> np.ndarray:
        """∂V/∂θ of V = ½k1·θ1² + ½k2·θ2² + g·(m1·z1 + m2·z2), z1 = −c1·sin θ1,
        z2 = −l1·sin θ1 − c2·sin(θ1 + θ2)."""
        c12 = np.cos(t[0] + t[1])
        return np.array([k1 * t[0] - G * (m1 * c1 * np.cos(t[0])
                                          + m2 * (l1 * np.cos(t[0]) + c2 * c12)),
                         k2 * t[1] - G * m2 * c2 * c12])

    return m, gradient


def test_two_link_chain_sags_to_the_stationary_point_of_its_potential_energy():
    model, gradient = two_link_chain(60.0, 12.0)
    eq = static_equilibrium(model.compile())
    ref = scipy.optimize.root(gradient, [0.1, 0.1], method="hybr", tol=1e-14)
    assert ref.success
    assert np.abs(eq.q - ref.x).max() < 1e-7
    assert eq.q[0] > 0.2 and eq.q[1] > 0.1  # a real sag, not the start


def test_flexible_cantilever_under_gravity_has_the_euler_bernoulli_tip_deflection():
    """A horizontal clamped tube under its weight q = ρA·g: w = q·L⁴/(8·EI) less the modal
    truncation error. With the modes of the continuous beam (β_n L from cos β·cosh β = −1,
    σ_n = (sinh β − sin β)/(cosh β + cos β)) the first N modes give
    w_N/w = Σ_{n≤N} 32·σ_n·(−1)^(n+1)/(β_n L)⁵: 1.3 % too much with one mode, 0.015 % with
    three. The finite-element modes with the lumped gravity load add an O(h²) error, 2e-4 at 40
    elements."""
    L = 2.0
    sec = tube_section(0.05, 0.04, 7e10, 2700.0)
    w_ref = sec.rhoA * G * L**4 / (8.0 * sec.EI)
    beta = [scipy.optimize.brentq(lambda b: np.cos(b) * np.cosh(b) + 1.0, a, a + 1.5)
            for a in (1.0, 4.0, 7.0)]
    sigma = [(np.sinh(b) - np.sin(b)) / (np.cosh(b) + np.cos(b)) for b in beta]
    terms = [32.0 * s * (-1) ** n / b**5 for n, (s, b) in enumerate(zip(sigma, beta))]
    for n_modes, expected in ((1, terms[0]), (3, sum(terms))):
        beam = beam_modes(L, EA=sec.EA, EIy=sec.EI, EIz=sec.EI, GJ=sec.GJ, rhoA=sec.rhoA,
                          rhoJ=sec.rhoJ, modes={"bend_z": n_modes}, n_elements=40,
                          rotary_inertia=False)
        flex = flexible_body_from_beam("beam", beam)
        m = mbs.Model("cantilever", gravity=(0.0, 0.0, -G))
        m.add_flexible_body("beam", flex)
        cm = m.compile()
        eq = static_equilibrium(cm)
        eta = eq.q[[cm.q_index(f"beam.bend_z{j}") for j in range(1, n_modes + 1)]]
        tip = flex.phi[-1] @ eta
        assert abs(tip[0]) < 1e-12 and abs(tip[1]) < 1e-12
        assert -tip[2] / w_ref == pytest.approx(expected, abs=4e-4), n_modes
    assert terms[0] - 1.0 > 0.01  # one mode is measurably off: the check can tell


def turntable(omega: float | None):
    """A slider of mass m on a radial prismatic joint (x, along the hub's X at radius a + x)
    on a hub turning about Z: prescribed at the constant speed ``omega``, or free (None).
    Radial balance k·x = m·Ω²·(a + x)."""
    m = mbs.Model("turntable")
    m.add_body("hub", mass=5.0, inertia=(1.0, 1.0, 2.0),
               joint=mbs.Revolute(axis=(0, 0, 1), names=("psi",)))
    m.add_body("slider", mass=0.8, parent="hub", at=(0.3, 0, 0),
               joint=mbs.Prismatic(axis=(1, 0, 0), names=("x",)))
    m.add_coordinate_spring("spring", "x", stiffness=400.0)
    if omega is not None:
        from mbs.core.prescribed import Polynomial

        m.prescribe("psi", Polynomial((0.0, omega)))
    return m.compile()


def test_equilibrium_at_a_constant_speed_prescribed_or_free():
    mass, a, k, omega = 0.8, 0.3, 400.0, 12.0
    x_ref = mass * omega**2 * a / (k - mass * omega**2)
    eq = static_equilibrium(turntable(None), prescribed=None, speeds={"psi": omega})
    assert eq.held == ["psi"] and eq.v[0] == omega
    assert eq.q[1] == pytest.approx(x_ref, rel=1e-9)
    cm = turntable(0.0)
    eq2 = static_equilibrium(cm, prescribed={"psi": (0.4, omega, 0.0)})
    assert eq2.q[0] == 0.4 and eq2.q[1] == pytest.approx(x_ref, rel=1e-9)
    assert static_equilibrium(cm).q[1] == pytest.approx(0.0, abs=1e-12)


def test_a_free_rotor_azimuth_is_held_and_reported_as_a_rigid_mode():
    """The free hub without speed has no restoring stiffness: held at its initial value, and
    the linear model there has one rigid-body mode (the hub) besides the slider's."""
    cm = turntable(None)
    q0 = cm.q0.copy()
    q0[0], q0[1] = 0.7, 0.05
    eq = static_equilibrium(cm, q0)
    assert eq.held == ["psi"] and eq.q[0] == 0.7 and eq.q[1] == pytest.approx(0.0, abs=1e-12)
    md = modes(linearize_at_equilibrium(cm, q0))
    assert md.rigid == 1 and len(md) == 1
    assert np.allclose(md.rigid_shapes[:, 0], [1.0, 0.0], atol=1e-9)
    assert md.omega[0] == pytest.approx(np.sqrt(400.0 / 0.8), rel=1e-7)


def test_no_equilibrium_raises_with_the_coordinate_and_what_to_try():
    """A free hub under a constant torque cannot be in balance."""
    m = mbs.Model("driven")
    m.add_body("hub", mass=1.0, inertia=(1.0, 1.0, 2.0),
               joint=mbs.Revolute(axis=(0, 0, 1), names=("psi",)))
    m.add_body("slider", mass=0.8, parent="hub", joint=mbs.Prismatic(axis=(1, 0, 0),
                                                                      names=("x",)))
    m.add_coordinate_spring("spring", "x", stiffness=400.0)
    m.add_coordinate_force("drive", "psi", (3.0,))
    cm = m.compile()
    with pytest.raises(mbs.ModelError, match=r"did not converge.*largest on 'psi'.*prescribed"):
        static_equilibrium(cm)
    eq = static_equilibrium(cm, raise_on_failure=False)
    assert not eq.success and eq.status == 2 and eq.worst == "psi" and eq.held == ["psi"]
    assert eq.residual == pytest.approx(3.0 / 2.0, rel=1e-9)  # psi'' = torque / J_z
    # an iteration budget too small for the pendulum
    res = static_equilibrium(inverted_pendulum(15.0).compile(), max_iter=1,
                             raise_on_failure=False)
    assert res.status == 1 and not res.success and "max_iter = 1" in res.message


def test_arguments_are_checked():
    cm = inverted_pendulum(15.0).compile()
    with pytest.raises(mbs.ModelError, match="tol must be"):
        static_equilibrium(cm, tol=0.0)
    with pytest.raises(mbs.ModelError, match="max_iter must be"):
        static_equilibrium(cm, max_iter=0)
    with pytest.raises(mbs.ModelError, match="not a free coordinate"):
        static_equilibrium(cm, speeds={"phi": 1.0})
    with pytest.raises(mbs.ModelError, match=r"static_equilibrium: q must have shape"):
        static_equilibrium(cm, [0.0, 1.0])
    with pytest.raises(mbs.ModelError, match="compiled model"):
        static_equilibrium(inverted_pendulum(15.0))
