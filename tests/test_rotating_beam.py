"""The rotating-beam spin-up benchmark through the engine (flexible body + prescribed hub)."""

from __future__ import annotations

import numpy as np

import mbs
from mbs.models import rotating_beam as rb


def run(omega_s, stiffening, t_end=20.0):
    params = {"omega_s": omega_s, "stiffening": stiffening, "axial_modes": 0.0,
              "bending_modes": 2.0}
    r = mbs.simulate(rb.build(**params), t_end, dt_out=0.02)
    return r, {**{k: v[0] for k, v in rb.PARAMETERS.items()}, **params}


def test_spinup_with_stiffening_stays_bounded_and_settles():
    r, p = run(6.0, 1.0)
    assert r.success
    tip = rb.tip_deflection(r, p)[:, 1]
    # Quasi-static lag under the peak angular acceleration α = 2Ωs/T: a cantilever under the
    # load ρA·α·x has tip deflection 11·q0·L⁴/(120·EI), q0 = ρA·α·L (0.63 m), reduced by the
    # lead–lag stiffening ω² = ω0² + 0.193·Ω² at Ω ≈ Ωs/2 (ω0 = 3.79 rad/s): about 0.57 m.
    alpha = 2 * 6.0 / 15.0
    q0 = 1.2 * alpha * 10.0
    static = 11 * q0 * 10.0**4 / (120 * 1.4e4)
    w0sq = 3.7915**2
    estimate = static * w0sq / (w0sq + 0.193 * 3.0**2)
    assert abs(-tip.min() / estimate - 1) < 0.1
    late = r.t > 18.0
    assert np.abs(tip[late]).max() < 0.02  # settles near zero after the spin-up (T = 15 s)


def test_spinup_without_stiffening_diverges():
    """Without geometric stiffening nothing resists the centrifugal force ρA·Ω²·v on the
    in-plane lag v, so the first bending mode's stiffness in the rotating frame is
    ω0² − s·Ω² (ω0 = 3.7915 rad/s; s = Σ m_k·φ_k,y² = 0.99903, the share of the mode's unit
    modal mass in lateral translation: the nodes' rotary inertia, which takes the rest, feels no
    centrifugal force). At Ωs = 6 rad/s > ω0 that is negative: once the spin-up is over (T = 15 s)
    the lag grows as e^{λt}, λ = √(s·Ωs² − ω0²) = 4.6464 rad/s, with no bound. The adaptive
    integrator follows the growth (the run succeeds and stays finite, |tip| ≈ 10²¹ m at 20 s),
    so the divergence is asserted as that growth rate, over two successive windows."""
    r, p = run(6.0, 0.0)
    assert r.success and r.t[-1] == 20.0
    tip = np.abs(rb.tip_deflection(r, p)[:, 1])
    assert np.all(np.isfinite(tip))
    lam = np.sqrt(0.99903 * 6.0**2 - 3.7915**2)
    for t_a, t_b in ((16.0, 18.0), (18.0, 20.0)):
        a, b = np.searchsorted(r.t, [t_a, t_b])
        rate = np.log(tip[b] / tip[a]) / (r.t[b] - r.t[a])
        assert abs(rate / lam - 1) < 1e-4, (t_a, t_b, rate, lam)
    assert tip[-1] > 1e20  # ≈ 10²¹ m: the lag of 8·10¹⁰ m at T grown by e^{λ·5 s}


def test_hub_torque_is_the_inverse_dynamics_of_the_spinup():
    """With a rigid beam (no modes' motion) the torque would be J·α; the flexible beam's
    torque oscillates about it and equals it on average over the spin-up."""
    r, p = run(4.0, 1.0, t_end=15.0)
    J = 1.2 * 10.0**3 / 3  # ρA·L³/3 [kg·m²]
    alpha = r.coord("hub", 2)
    torque = r.reaction("hub")
    assert abs(np.trapezoid(torque, r.t) - np.trapezoid(J * alpha, r.t)) < 0.02 * np.trapezoid(
        np.abs(J * alpha), r.t)


def test_axial_stretch_at_steady_spin_matches_closed_form():
    """Centrifugal stretch of a uniform bar spun at Ω about its root: u(L) = ρA·Ω²·L³/(3·EA)."""
    params = {"omega_s": 6.0, "stiffening": 1.0, "axial_modes": 1.0, "bending_modes": 1.0}
    r = mbs.simulate(rb.build(**params), 20.0, dt_out=0.05)
    p = {**{k: v[0] for k, v in rb.PARAMETERS.items()}, **params}
    axial = rb.tip_deflection(r, p)[:, 0]
    exact = 1.2 * 6.0**2 * 10.0**3 / (3 * 2.8e7)
    # one axial mode (a quarter sine) carries 8/π²·(…) of the static shape: within 2 %
    assert abs(axial[r.t > 16].mean() / exact - 1) < 0.02
