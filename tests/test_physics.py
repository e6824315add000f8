"""Independent physics: closed forms and conservation laws, simulated with the engine."""

from __future__ import annotations

import numpy as np
import pytest

import mbs
from mbs.analysis.energy import mechanical_energy, momentum

G = 9.81


def oscillator(k=40.0, m=2.5, x0=0.1):
    model = mbs.Model("oscillator")
    model.add_body("mass", mass=m, joint=mbs.Prismatic(axis=(1, 0, 0), q0=x0, names=("x",)))
    model.add_coordinate_spring("spring", "x", stiffness=k)
    return model, np.sqrt(k / m)


@pytest.mark.parametrize("method, rtol", [("dopri5", 1e-11), ("dop853", 1e-10)])
def test_dense_output_matches_closed_form(method, rtol):
    """Outputs every 13 ms; dop853 takes steps of several outputs, so that its dense output,
    not its step ends, is what is compared."""
    model, w = oscillator()
    r = mbs.simulate(model, 10.0, method=method, dt_out=0.013, rtol=rtol, atol=rtol * 1e-2)
    assert r.success
    if method == "dop853":
        assert r.nsteps < r.t.size / 2
    exact = 0.1 * np.cos(w * r.t)
    assert np.abs(r.coord("x") - exact).max() < 1e-9  # 1e-8 of the amplitude
    assert np.abs(r.coord("x", 1) + 0.1 * w * np.sin(w * r.t)).max() < 1e-8
    assert np.abs(r.coord("x", 2) + 0.1 * w**2 * np.cos(w * r.t)).max() < 1e-7


def test_dop853_steps_like_scipys_dop853_on_the_same_right_hand_side():
    """The numba DOP853 against scipy's (a separate implementation of Hairer's method, with the
    plain step control where the engine has Hairer's stabilized one) on the rotor_column
    run-up: the same accuracy for at most 3 % more evaluations (8 % fewer today), and the
    engine's higher-order method needs fewer evaluations than its 5th-order one."""
    from mbs.models import rotor_column as rc

    cm = rc.build().compile()
    kw = {"dt_out": 5.0, "rtol": 1e-7, "atol": 1e-9, "progress": False}
    ref = mbs.simulate(cm, 5.0, rtol=1e-12, atol=1e-14, dt_out=5.0, progress=False)
    ours = mbs.simulate(cm, 5.0, method="dop853", **kw)
    theirs = mbs.simulate(cm, 5.0, method="DOP853", **kw)
    fifth = mbs.simulate(cm, 5.0, method="dopri5", **kw)
    assert ours.nfev < 1.03 * theirs.nfev
    err = np.abs(ours.qd[-1] - ref.qd[-1]).max()
    assert err < 2.0 * np.abs(theirs.qd[-1] - ref.qd[-1]).max() + 1e-12
    assert err < 1e-5
    assert ours.nfev < 0.7 * fifth.nfev


def test_rk4_is_fourth_order():
    model, w = oscillator()
    errs = []
    for h in (0.02, 0.01):
        r = mbs.simulate(model, 5.0, method="rk4", h=h, dt_out=0.1)
        errs.append(np.abs(r.coord("x") - 0.1 * np.cos(w * r.t)).max())
    assert 14.0 < errs[0] / errs[1] < 18.0  # 2⁴ = 16


def test_scipy_bridge_agrees():
    model, w = oscillator()
    r = mbs.simulate(model, 5.0, method="DOP853", dt_out=0.05, rtol=1e-11, atol=1e-13)
    assert r.success and r.nfev > 0
    assert np.abs(r.coord("x") - 0.1 * np.cos(w * r.t)).max() < 1e-9


def test_compound_pendulum_small_amplitude_period():
    m, l, Ic = 3.0, 0.8, 0.05  # kg, m (hinge to mass centre), kg·m² about the mass centre
    model = mbs.Model("pendulum", gravity=(0, 0, -G))
    model.add_body("link", mass=m, com=(0, 0, -l), inertia=(Ic, Ic, 0.01),
                   joint=mbs.Revolute(axis=(0, 1, 0), q0=0.01, names=("theta",)))
    r = mbs.simulate(model, 10.0, dt_out=1e-3, rtol=1e-11, atol=1e-13)
    th = r.coord("theta")
    # upward zero crossings, linearly interpolated
    idx = np.nonzero((th[:-1] < 0) & (th[1:] >= 0))[0]
    tc = r.t[idx] - th[idx] * (r.t[idx + 1] - r.t[idx]) / (th[idx + 1] - th[idx])
    period = np.diff(tc).mean()
    expected = 2 * np.pi * np.sqrt((Ic + m * l**2) / (m * G * l))
    # finite-amplitude correction θ0²/16 = 6e-6; interpolation error ~1e-7
    assert period == pytest.approx(expected, rel=2e-5)


def free_body(omega0):
    model = mbs.Model("free body")
    model.add_body("box", mass=2.0, inertia=(1.0, 2.0, 3.0),
                   joint=mbs.Free(velocity=(0.3, -0.1, 0.2), angular_velocity=omega0))
    return model


def test_free_asymmetric_body_conserves_energy_and_momentum_and_flips():
    model = free_body((0.01, 2.0, 0.01))  # spin near the intermediate axis
    cm = model.compile()
    r = mbs.simulate(cm, 20.0, dt_out=0.01, rtol=1e-12, atol=1e-14)
    assert r.success
    e = np.array([mechanical_energy(cm, q, v)["total"] for q, v in zip(r.q, r.qd)])
    hs = np.array([momentum(cm, q, v)[1] for q, v in zip(r.q, r.qd)])
    ps = np.array([momentum(cm, q, v)[0] for q, v in zip(r.q, r.qd)])
    assert np.abs(e - e[0]).max() / e[0] < 1e-8
    h0 = np.linalg.norm(hs[0])
    assert np.abs(hs - hs[0]).max() / h0 < 1e-8
    assert np.abs(ps - ps[0]).max() < 1e-10
    wy = r.coord("box.wy", 1)
    assert wy.max() > 1.9 and wy.min() < -1.9  # the intermediate-axis (Dzhanibekov) flip


def test_heavy_symmetric_top_steady_precession():
    """Steady precession at nutation θ: m·g·l = φ̇·(I3·ω3 − I1·φ̇·cos θ), with I1 about the
    pivot and ω3 = ψ̇ + φ̇·cos θ (Goldstein, §5.7)."""
    m, l, I1c, I3 = 1.5, 0.3, 0.02, 0.03
    I1 = I1c + m * l**2
    theta, phid = 0.6, 1.2
    w3 = (m * G * l / phid + I1 * phid * np.cos(theta)) / I3
    psid = w3 - phid * np.cos(theta)
    model = mbs.Model("top", gravity=(0, 0, -G))
    model.add_body("precession", mass=0.0,
                   joint=mbs.Revolute(axis=(0, 0, 1), qd0=phid, names=("phi",)))
    model.add_body("nutation", mass=0.0, parent="precession",
                   joint=mbs.Revolute(axis=(1, 0, 0), q0=theta, names=("theta",)))
    model.add_body("top", mass=m, com=(0, 0, l), inertia=(I1c, I1c, I3), parent="nutation",
                   joint=mbs.Revolute(axis=(0, 0, 1), qd0=psid, names=("psi",)))
    r = mbs.simulate(model, 5.0, dt_out=0.01, rtol=1e-12, atol=1e-14)
    assert r.success
    assert np.abs(r.coord("theta") - theta).max() < 1e-8
    assert np.abs(r.coord("phi", 1) - phid).max() < 1e-7
    # and a wrong spin does nutate: the check can fail
    model.bodies["top"].joint.qd0 = 0.8 * psid
    r2 = mbs.simulate(model, 5.0, dt_out=0.01, rtol=1e-10, atol=1e-12)
    assert np.abs(r2.coord("theta") - theta).max() > 1e-3


def test_undamped_3d_double_pendulum_conserves_energy():
    model = mbs.Model("double pendulum", gravity=(0, 0, -G))
    model.add_body("upper", mass=1.2, com=(0, 0, -0.5), inertia=(0.1, 0.12, 0.02),
                   joint=mbs.Revolute(axis=(1, 0, 0), q0=1.0, qd0=0.5))
    model.add_body("lower", mass=0.8, com=(0.1, 0, -0.4), inertia=(0.05, 0.06, 0.01),
                   parent="upper", at=(0, 0, -1.0),
                   joint=mbs.Revolute(axis=(0, 1, 1), q0=-0.5, qd0=2.0))
    cm = model.compile()
    r = mbs.simulate(cm, 20.0, dt_out=0.02, rtol=1e-12, atol=1e-14)
    e = np.array([mechanical_energy(cm, q, v)["total"] for q, v in zip(r.q, r.qd)])
    scale = mechanical_energy(cm, r.q[0], r.qd[0])["kinetic"] + 1.2 * G * 1.0 + 0.8 * G * 2.0
    assert np.abs(e - e[0]).max() / scale < 1e-8
    # the motion is genuinely 3-D and large
    assert np.ptp(r.coord("upper.angle")) > 1.0
