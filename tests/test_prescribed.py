"""Prescribed (reonomic) coordinates, Eq. 12–13: reactions, base excitation, momentum balance."""

from __future__ import annotations

import numba
import numpy as np
import pytest

import mbs
from mbs.core.entry import evaluate
from mbs.core.prescribed import HarmonicPulse, Polynomial, Table
from mbs.excitation.ground import add_ground_motion
from mbs.models import rotor_column as rc


def test_free_motion_prescribed_back_gives_the_applied_force():
    """Prescribe q4 with the angle history of a free run-up: with the drive still applied the
    imposing force is zero; with the drive removed it is the drive torque M_d − M_c."""
    free = mbs.simulate(rc.build(), 3.0, dt_out=1e-3, rtol=1e-11, atol=1e-13)
    acc = free.coord("q4", 2)
    law = Table(free.t, acc, v0=0.0, d0=0.0)
    m = rc.build()
    m.prescribe("q4", law)
    r = mbs.simulate(m, 3.0, dt_out=1e-3, rtol=1e-11, atol=1e-13)
    drive = 300 * 1.7 - 12 * free.coord("q4", 1) - 0.5 * free.coord("q4", 1) ** 2
    # piecewise-linear interpolation of q̈ at Δt = 1 ms: O(Δt²·q⃛⃛) ≈ 1e-4 of the drive torque
    assert np.abs(r.reaction("q4")).max() < 1e-3 * drive.max()
    assert np.abs(r.coord("q1") - free.coord("q1")).max() < 1e-3 * np.abs(free.coord("q1")).max()
    m2 = rc.build()
    del m2.forces["drive"]
    m2.prescribe("q4", law)
    r2 = mbs.simulate(m2, 3.0, dt_out=1e-3, rtol=1e-11, atol=1e-13)
    assert np.abs(r2.reaction("q4") - drive).max() < 1e-3 * drive.max()


def base_excited_sdof(a0, w, k=400.0, c=8.0, mass=1.0):
    m = mbs.Model("sdof")
    m.add_body("block", mass=mass, joint=mbs.Prismatic(axis=(1, 0, 0), names=("u",)))
    m.add_coordinate_spring("mount", "u", stiffness=k, damping=c)
    add_ground_motion(m, x=HarmonicPulse(a0, w))
    return m


def test_base_excited_sdof_steady_state_amplitude_and_phase():
    a0, w, k, c, mass = 2.0, 15.0, 400.0, 8.0, 1.0
    r = mbs.simulate(base_excited_sdof(a0, w, k, c, mass), 12.0, dt_out=1e-3, rtol=1e-10,
                     atol=1e-12)
    t = r.t
    u = r.coord("u")  # displacement relative to the base
    late = t > 8.0  # transients decay as exp(−c/(2m)·t) = e^−32
    # closed form: m·ü + c·u̇ + k·u = −m·a0·cos(ωt) → u = Re[U e^{iωt}]
    U = -mass * a0 / (k - mass * w**2 + 1j * c * w)
    expected = np.real(U * np.exp(1j * w * t))
    assert np.abs(u[late] - expected[late]).max() < 1e-6 * abs(U)
    # base shear: the reaction equals m × absolute acceleration of the block
    absolute = r.coord("u", 2) + a0 * np.cos(w * t)
    assert np.abs(r.reaction("ground.x") - mass * absolute).max() < 1e-9 * mass * a0


def test_base_excited_2dof_against_frequency_response():
    a0, w = 1.5, 9.0
    m = mbs.Model("2dof")
    m.add_body("lower", mass=2.0, joint=mbs.Prismatic(names=("u1",)))
    m.add_body("upper", mass=1.0, parent="lower", joint=mbs.Prismatic(names=("u2",)))
    m.add_coordinate_spring("k1", "u1", stiffness=300.0, damping=6.0)
    m.add_coordinate_spring("k2", "u2", stiffness=120.0, damping=3.0)
    add_ground_motion(m, x=HarmonicPulse(a0, w))
    r = mbs.simulate(m, 30.0, dt_out=1e-2, rtol=1e-10, atol=1e-12)
    # relative coordinates: u1 (lower to base), u2 (upper to lower)
    M = np.array([[3.0, 1.0], [1.0, 1.0]])
    K = np.diag([300.0, 120.0])
    C = np.diag([6.0, 3.0])
    F = -a0 * np.array([3.0, 1.0])
    U = np.linalg.solve(K - w**2 * M + 1j * w * C, F)
    late = r.t > 25.0  # the slower mode's transient decays as e^(−0.6 t)
    for i, name in enumerate(("u1", "u2")):
        expected = np.real(U[i] * np.exp(1j * w * r.t))
        assert np.abs(r.coord(name)[late] - expected[late]).max() < 1e-5 * abs(U[i])


def test_rotor_column_earthquake_momentum_balance():
    """Base reaction along X = Σ m_b × (absolute acceleration of the mass centre along X)."""
    m = rc.build(tau=1.7)
    g = 9.81
    add_ground_motion(m, x=HarmonicPulse(0.2 * g * np.pi, np.pi, 0.0, 5.0))
    cm = m.compile()
    r = mbs.simulate(cm, 6.0, dt_out=0.01, rtol=1e-10, atol=1e-12)
    assert r.success
    ws = cm.new_workspace()
    a = cm.arrays
    total = np.zeros(r.t.size)
    for k in range(r.t.size):
        evaluate(cm, ws, r.t[k], r.q[k], r.qd[k], terms_only=True)
        for b in range(a.nb):
            if a.mass[b] == 0:
                continue
            acc = ws.J[b] @ r.qdd[k] + ws.gam[b]
            om, al = ws.w[b, 3:6], acc[3:6]
            c = a.com[b]
            acom = acc[:3] + ws.A[b] @ (np.cross(al, c) + np.cross(om, np.cross(om, c)))
            total[k] += a.mass[b] * acom[0]
    reaction = r.reaction("ground.x")
    assert np.abs(reaction - total).max() <= 1e-8 * np.abs(reaction).max()
    # the ground law itself: velocity back to zero, displacement 0.4·G/π after 5 s
    assert r.coord("ground.x")[-1] == pytest.approx(0.4 * g / np.pi + 0.0, rel=1e-12)


def test_prescribed_spinup_returns_inertia_plus_vibration_torque():
    """A constant-acceleration spin-up q4 = ½·α·t²: the torque needed is J·α plus the
    vibration torque −c2·e·[(q2 − q1)·sin q4 − q3·cos q4] evaluated on the solution."""
    alpha = 2.0
    m = rc.build(e=0.02)
    del m.forces["drive"]
    m.prescribe("q4", Polynomial((0.0, 0.0, alpha / 2)))
    r = mbs.simulate(m, 5.0, dt_out=0.01, rtol=1e-10, atol=1e-12)
    q1, q2, q3, q4 = (r.coord(n) for n in ("q1", "q2", "q3", "q4"))
    c2, e = 4.0e5, 0.02
    vib = c2 * e * ((q2 - q1) * np.sin(q4) - q3 * np.cos(q4))
    expected = 100.0 * alpha + vib
    assert np.abs(r.reaction("q4") - expected).max() < 1e-9 * np.abs(expected).max()
    assert np.abs(vib).max() > 1.0  # the vibration part is not negligible here


def test_prescribed_coordinate_must_exist():
    m = rc.build()
    m.prescribe("q9", Polynomial((0.0,)))
    with pytest.raises(mbs.ModelError, match=r"prescribed coordinate 'q9' does not exist"):
        m.compile()


def test_overturning_moment_closed_form_and_locked_base_rotation():
    """A mast with a tip mass on a shaking base: M_y = h·m·a_g (closed form, rigid mast), and
    for an elastic hinge the post-processed base moment equals the reaction of a base rotation
    held at zero (two independent routes)."""
    from mbs.core.prescribed import Constant
    from mbs.excitation.ground import base_loads

    a0, w, h, mass = 3.0, 4.0, 12.0, 500.0
    rigid = mbs.Model("mast", gravity=(0, 0, -9.81))
    rigid.add_body("top", mass=mass, at=(0, 0, h))
    add_ground_motion(rigid, x=HarmonicPulse(a0, w))
    cm = rigid.compile()
    r = mbs.simulate(cm, 2.0, dt_out=0.01)
    loads = base_loads(cm, r)
    ag = a0 * np.cos(w * r.t)
    assert np.abs(loads["moment"][:, 1] - h * mass * ag).max() < 1e-9 * h * mass * a0
    assert np.abs(loads["shear"][:, 0] - r.reaction("ground.x")).max() < 1e-9 * mass * a0
    assert np.abs(loads["shear"][:, 2] - mass * 9.81).max() < 1e-9 * mass * 9.81

    hinged = mbs.Model("hinged mast", gravity=(0, 0, -9.81))
    hinged.add_body("mast", mass=mass, com=(0, 0, h), inertia=(800.0, 800.0, 10.0),
                    joint=mbs.Revolute(axis=(0, 1, 0), names=("tilt",)))
    hinged.add_coordinate_spring("root", "tilt", stiffness=4e6, damping=2e4)
    add_ground_motion(hinged, x=HarmonicPulse(a0, w), ry=Constant(0.0))
    cm2 = hinged.compile()
    r2 = mbs.simulate(cm2, 3.0, dt_out=0.01, rtol=1e-10, atol=1e-12)
    loads2 = base_loads(cm2, r2)
    ref = r2.reaction("ground.ry")
    assert np.abs(loads2["moment"][:, 1] - ref).max() < 1e-8 * np.abs(ref).max()
    assert np.ptp(r2.coord("tilt")) > 1e-4  # the mast really sways


@numba.njit(mbs.USER_MOTION_SIGNATURE)
def _paper_quake(t, i, out):
    """The paper's ground law as a user motion: q̈ = 0.2·G·π·cos(π t) on [0, 5] s."""
    amp = 0.2 * 9.81 * np.pi
    te = min(max(t, 0.0), 5.0)
    vel = amp / np.pi * np.sin(np.pi * te)
    pos = amp / np.pi**2 * (1.0 - np.cos(np.pi * te)) + vel * max(t - 5.0, 0.0)
    out[0] = pos
    out[1] = vel
    out[2] = amp * np.cos(np.pi * te) if 0.0 <= t <= 5.0 else 0.0


def test_user_motion_and_accelerogram_routes_agree_with_the_analytic_law():
    from mbs.core.prescribed import UserMotion
    from mbs.excitation.accelerogram import Accelerogram

    runs = {}
    quake = {
        "analytic": HarmonicPulse(0.2 * 9.81 * np.pi, np.pi, 0.0, 5.0),
        "user": UserMotion(_paper_quake),
        "accelerogram": Accelerogram.paper_cosine(dt=0.001),
    }
    for name, law in quake.items():
        m = rc.build()
        add_ground_motion(m, x=law)
        runs[name] = mbs.simulate(m, 6.0, dt_out=0.01, rtol=1e-10, atol=1e-12)
    ref = runs["analytic"]
    shear = np.abs(ref.reaction("ground.x")).max()
    assert np.abs(runs["user"].reaction("ground.x") - ref.reaction("ground.x")).max() < 1e-9 * shear
    # sampled at 1 ms, piecewise linear: O(dt²) error ≈ 1e-6 of the peak
    acc = runs["accelerogram"]
    assert np.abs(acc.coord("q1") - ref.coord("q1")).max() < 1e-4 * np.abs(ref.coord("q1")).max()
    assert abs(acc.coord("ground.x")[-1] - ref.coord("ground.x")[-1]) < 1e-5


def test_ground_motion_leaves_the_builder_unchanged():
    """add_ground_motion records the base on the builder; compiling inserts it. The builder's
    bodies and points keep their parents (the world), no ground body appears among them, the
    compiled model hangs them from the last base frame, and compiling twice gives the same."""
    m = mbs.Model("two roots")
    m.add_body("a", mass=2.0, inertia=(1.0, 1.0, 1.0), joint=mbs.Prismatic(names=("u",)))
    m.add_body("b", mass=1.0, inertia=(1.0, 1.0, 1.0), parent="a", at=(1.0, 0.0, 0.0),
               joint=mbs.Revolute(axis=(0, 1, 0), names=("th",)))
    m.add_body("c", mass=3.0, inertia=(1.0, 1.0, 1.0), at=(0.0, 2.0, 0.0),
               joint=mbs.Prismatic(axis=(0, 0, 1), names=("w",)))
    m.add_point("anchor", "world", (0.0, 0.0, 1.0))
    m.add_point("tip", "b", (0.5, 0.0, 0.0))
    m.add_spring_damper("tie", "anchor", "tip", stiffness=50.0)
    before = {n: (b.parent, b.at.copy()) for n, b in m.bodies.items()}
    names = add_ground_motion(m, x=HarmonicPulse(1.0, 3.0), ry=Polynomial([0.0, 0.0, 0.1]))
    assert names == ["ground.x", "ground.ry"]
    cm = m.compile()
    assert {n: b.parent for n, b in m.bodies.items()} == {"a": "world", "b": "a", "c": "world"}
    assert all(np.array_equal(m.bodies[n].at, at) for n, (_, at) in before.items())
    assert {n: p.body for n, p in m.points.items()} == {"anchor": "world", "tip": "b"}
    assert list(m.bodies) == ["a", "b", "c"]
    assert cm.body_names == ["ground_x", "ground_ry", "a", "b", "c"]
    assert cm.q_names == ["ground.x", "ground.ry", "u", "th", "w"]
    assert cm.prescribed_names == ["ground.x", "ground.ry"]
    parent = {n: cm.body_names[i] if i >= 0 else "world"
              for n, i in zip(cm.body_names, cm.arrays.parent)}
    assert parent == {"ground_x": "world", "ground_ry": "ground_x", "a": "ground_ry",
                      "b": "a", "c": "ground_ry"}
    assert cm.arrays.pt_body[cm.point_names.index("anchor")] == cm.body_index("ground_ry")
    again = m.compile()
    assert again.body_names == cm.body_names and again.q_names == cm.q_names
    for x, y in zip(cm.arrays, again.arrays):
        np.testing.assert_array_equal(x, y)
    # the base frames' names stay reserved, and the base can be set once
    with pytest.raises(mbs.ModelError, match="duplicate name: body 'ground_x'"):
        m.add_body("ground_x", mass=1.0)
    with pytest.raises(mbs.ModelError, match="add_ground_motion can be applied once"):
        add_ground_motion(m, y=HarmonicPulse(1.0, 3.0))
