"""Generalized-α (Chung–Hulbert): accuracy order, numerical damping, energy, stiff models."""

from __future__ import annotations

import numpy as np
import pytest

import mbs
from mbs.analysis.energy import mechanical_energy


def oscillator(k=40.0, mass=2.5, x0=0.1):
    m = mbs.Model("oscillator")
    m.add_body("mass", mass=mass, joint=mbs.Prismatic(q0=x0, names=("x",)))
    m.add_coordinate_spring("spring", "x", stiffness=k)
    return m, np.sqrt(k / mass)


def test_second_order_accuracy_on_a_linear_oscillator():
    m, w = oscillator()
    errs = []
    for h in (0.02, 0.01):
        r = mbs.simulate(m, 5.0, method="genalpha", h=h, dt_out=0.1, rho_inf=0.8)
        assert r.success, r.message
        errs.append(np.abs(r.coord("x") - 0.1 * np.cos(w * r.t)).max())
    assert 3.6 < errs[0] / errs[1] < 4.4  # 2² = 4


def amplification_matrix(rho, wh):
    """The generalized-α step for x'' = −ω²·x written as a linear map of (x, h·v, h²·a),
    from the scheme's defining equations (Arnold & Brüls 2007) — an independent derivation."""
    am = (2 * rho - 1) / (rho + 1)
    af = rho / (rho + 1)
    g = 0.5 + af - am
    b = 0.25 * (g + 0.5) ** 2
    w2 = wh**2
    # unknowns (x1, v1, a1, q̈1) with h = 1; knowns (x, v, a), q̈ = −ω²·x
    A = np.array([[1, 0, -b, 0], [0, 1, -g, 0], [0, 0, 1 - am, -(1 - af)], [w2, 0, 0, 1]])
    B = np.array([[1, 1, 0.5 - b], [0, 1, 1 - g], [-af * w2, 0, -am], [0, 0, 0]])
    return np.linalg.solve(A, B)[:3]


@pytest.mark.parametrize("rho", [0.0, 0.5, 0.9])
def test_high_frequency_damping_follows_rho_inf(rho):
    """A stiff undamped oscillator stepped with ω·h = 1e4: the simulated sequence equals the
    scheme's amplification matrix applied step by step, whose spectral radius is ρ∞ (Chung &
    Hulbert's design property)."""
    k, mass = 1e8, 1.0
    m, w = oscillator(k=k, mass=mass, x0=1.0)
    wh = 1e4
    h = wh / w
    r = mbs.simulate(m, 30 * h, method="genalpha", h=h, dt_out=h, rho_inf=rho,
                     newton_tol=1e-12)
    assert r.success, r.message
    T = amplification_matrix(rho, wh)
    assert np.abs(np.linalg.eigvals(T)).max() == pytest.approx(rho, abs=5e-3)
    state = np.array([1.0, 0.0, -wh**2])  # x0, h·v0, h²·a0 (a0 = q̈0)
    expected = [1.0]
    for _ in range(30):
        state = T @ state
        expected.append(state[0])
    assert np.abs(r.coord("x") - np.array(expected)).max() < 1e-6


def test_no_numerical_damping_keeps_energy_of_an_undamped_pendulum_chain():
    m = mbs.Model("chain", gravity=(0, 0, -9.81))
    m.add_body("upper", mass=1.0, com=(0, 0, -0.5), inertia=(0.08, 0.08, 0.01),
               joint=mbs.Revolute(axis=(1, 0, 0), q0=1.0))
    m.add_body("lower", mass=1.0, com=(0, 0, -0.5), inertia=(0.08, 0.08, 0.01), parent="upper",
               at=(0, 0, -1.0), joint=mbs.Revolute(axis=(1, 0, 0), q0=-0.5))
    cm = m.compile()
    r = mbs.simulate(cm, 10.0, method="genalpha", h=1e-3, dt_out=0.05, rho_inf=1.0)
    e = np.array([mechanical_energy(cm, q, v)["total"] for q, v in zip(r.q, r.qd)])
    scale = 2 * 9.81 * 1.5
    assert np.abs(e - e[0]).max() / scale < 1e-4  # bounded, O(h²) fluctuation, no drift
    r2 = mbs.simulate(cm, 10.0, method="genalpha", h=1e-3, dt_out=0.05, rho_inf=0.5)
    e2 = np.array([mechanical_energy(cm, q, v)["total"] for q, v in zip(r2.q, r2.qd)])
    assert np.abs(e2 - e2[0]).max() / scale < 1e-2  # slow motion barely damped


def test_stiff_flexible_model_runs_at_the_step_of_the_slow_motion():
    """The rotating beam with its axial mode (≈ 760 rad/s): RK4 is unstable beyond
    h ≈ 2.8/760 s, generalized-α runs at h = 10 ms and matches the adaptive reference."""
    from mbs.models import rotating_beam as rb

    params = {"omega_s": 4.0, "axial_modes": 1.0, "bending_modes": 2.0}
    ref = mbs.simulate(rb.build(**params), 12.0, dt_out=0.1)
    ga = mbs.simulate(rb.build(**params), 12.0, method="genalpha", h=0.01, dt_out=0.1,
                      rho_inf=0.6)
    assert ga.success, ga.message
    p = {**{k: v[0] for k, v in rb.PARAMETERS.items()}, **params}
    tip_ref = rb.tip_deflection(ref, p)[:, 1]
    tip_ga = rb.tip_deflection(ga, p)[:, 1]
    assert np.abs(tip_ga - tip_ref).max() < 0.01 * np.abs(tip_ref).max()
    assert ga.nsteps * 5 < ref.nsteps  # far fewer steps than the explicit method
    rk = mbs.simulate(rb.build(**params), 2.0, method="rk4", h=0.01, dt_out=0.1)
    assert not rk.success or np.abs(rb.tip_deflection(rk, p)).max() > 1.0  # RK4 blows up


def test_newton_failure_is_reported_with_the_time():
    m, _ = oscillator()
    r = mbs.simulate(m, 1.0, method="genalpha", h=0.01, dt_out=0.1, max_newton=1,
                     newton_tol=1e-300)
    assert not r.success and "Newton did not converge at t =" in r.message
