"""Linearization (``mbs.analysis.linearize``): state and input matrices against closed forms,
the compiled right-hand side, modes, frequency responses, MAC tracking and multi-blade
coordinates."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_tree
from test_flexible_tree import cantilever_on_hub

import mbs
from mbs.analysis.linearize import (
    _accelerations,
    frequency_response,
    linearize,
    mac,
    mbc_average,
    mbc_transform,
    modes,
    track_modes,
)
from mbs.core.entry import evaluate
from mbs.core.prescribed import Constant, HarmonicPulse, Polynomial
from mbs.excitation.ground import add_ground_motion


def two_masses(m1=2.0, m2=3.0, k1=400.0, k2=150.0, d1=1.5, d2=0.8):
    """Two carriages along X: c1 on a coordinate spring to the world, c2 joined to c1 by a
    spring–damper between points (absolute coordinates)."""
    m = mbs.Model("two masses")
    m.add_body("c1", mass=m1, joint=mbs.Prismatic(axis=(1, 0, 0), names=("x1",)))
    m.add_body("c2", mass=m2, joint=mbs.Prismatic(axis=(1, 0, 0), names=("x2",)))
    m.add_coordinate_spring("s1", "x1", stiffness=k1, damping=d1)
    m.add_point("p1", "c1")
    m.add_point("p2", "c2")
    m.add_spring_damper("s2", "p1", "p2", stiffness=(k2, 0, 0), damping=(d2, 0, 0))
    M = np.diag([m1, m2])
    K = np.array([[k1 + k2, -k2], [-k2, k2]])
    C = np.array([[d1 + d2, -d2], [-d2, d2]])
    return m, M, K, C


def test_state_matrix_of_two_masses_is_the_closed_form():
    model, M, K, C = two_masses()
    lin = linearize(model.compile(), q=[0.01, -0.02], v=[0.3, 0.1])
    A = np.block([[np.zeros((2, 2)), np.eye(2)],
                  [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    assert np.abs(lin.A - A).max() < 1e-7 * np.abs(A).max()
    assert np.abs(lin.mass - M).max() < 1e-12
    assert np.abs(lin.stiffness - np.linalg.solve(M, K)).max() < 1e-6
    assert lin.coord_names == ["x1", "x2"]
    # the state is not an equilibrium: qdd holds the accelerations there
    expected = -np.linalg.solve(M, K @ [0.01, -0.02] + C @ [0.3, 0.1])
    assert np.abs(lin.qdd - expected).max() < 1e-10


def test_base_excited_oscillator_input_and_reaction_matrices():
    """x relative to a base moving by a_g: ẍ = −(k/m)x − (c/m)ẋ − a_g, so B = [0; −1]; the base
    force m(ẍ + a_g) = −k·x − c·ẋ: C_reaction = [−k, −c], D_reaction = 0."""
    mass, k, c = 5.0, 2000.0, 12.0
    m = mbs.Model("sdof")
    m.add_body("mass", mass=mass, joint=mbs.Prismatic(axis=(1, 0, 0), names=("x",)))
    m.add_coordinate_spring("spring", "x", stiffness=k, damping=c)
    add_ground_motion(m, x=HarmonicPulse(3.0, 4.0))
    lin = linearize(m.compile(), t=0.3)
    assert lin.input_names == ["ground.x"]
    assert lin.u[0] == pytest.approx(3.0 * np.cos(4.0 * 0.3), rel=1e-12)
    assert np.abs(lin.B[:, 0] - [0.0, -1.0]).max() < 1e-8
    assert np.abs(lin.B_q).max() < 1e-8 and np.abs(lin.B_v).max() < 1e-8
    assert np.abs(lin.C_reaction[0] - [-k, -c]).max() < 1e-6 * k
    assert abs(lin.D_reaction[0, 0]) < 1e-6 * mass
    # frequency response from ground acceleration to x: −1/(ω0² − ω² + 2iζω0ω)
    w0, zeta = np.sqrt(k / mass), c / (2 * np.sqrt(k * mass))
    w = np.array([0.0, 5.0, w0, 40.0])
    H = frequency_response(lin.A, lin.B, lin.output_matrix({"x": 1.0}), None, w)[:, 0, 0]
    ref = -1.0 / (w0**2 - w**2 + 2j * zeta * w0 * w)
    assert np.abs(H - ref).max() < 1e-7 * np.abs(ref).max()
    md = modes(lin)
    assert md.omega[0] == pytest.approx(w0, rel=1e-8)
    assert md.damping_ratio[0] == pytest.approx(zeta, rel=1e-6)
    assert md.damped_omega[0] == pytest.approx(w0 * np.sqrt(1 - zeta**2), rel=1e-8)


def test_prescribed_position_and_rate_inputs():
    """A mass pulled through a spring–damper by a massless driver at a prescribed position
    q_d(t): ẍ = −(k/m)(x − q_d) − (c/m)(ẋ − q̇_d), so B_q = [0; k/m], B_v = [0; c/m], B = 0; the
    driver's reaction −k(x − q_d) − c(ẋ − q̇_d) gives C = [−k, −c], D_q = k, D_v = c."""
    mass, k, c = 4.0, 900.0, 7.0
    m = mbs.Model("pulled")
    m.add_body("driver", mass=0.0, joint=mbs.Prismatic(axis=(1, 0, 0), names=("qd",)))
    m.add_body("mass", mass=mass, joint=mbs.Prismatic(axis=(1, 0, 0), names=("x",)))
    m.add_point("a", "driver")
    m.add_point("b", "mass")
    m.add_spring_damper("link", "a", "b", stiffness=(k, 0, 0), damping=(c, 0, 0))
    m.prescribe("qd", Polynomial((0.0, 0.2)))
    lin = linearize(m.compile(), q=[0.0, 0.05], v=[0.0, -0.1], t=1.0)
    assert lin.q[0] == pytest.approx(0.2) and lin.v[0] == pytest.approx(0.2)
    assert np.abs(lin.B_q[:, 0] - [0, k / mass]).max() < 1e-6 * k / mass
    assert np.abs(lin.B_v[:, 0] - [0, c / mass]).max() < 1e-6 * k / mass
    assert np.abs(lin.B).max() < 1e-8
    assert np.abs(lin.C_reaction[0] - [-k, -c]).max() < 1e-6 * k
    assert lin.D_reaction_q[0, 0] == pytest.approx(k, rel=1e-7)
    assert lin.D_reaction_v[0, 0] == pytest.approx(c, rel=1e-6)
    # an override of the operating point of the input
    lin2 = linearize(m.compile(), prescribed={"qd": (0.5, 0.0, 0.0)})
    assert lin2.q[0] == 0.5 and lin2.qdd[0] == pytest.approx(k * 0.5 / mass, rel=1e-10)


def test_partitioned_solve_equals_the_compiled_kernel_and_jacobian_predicts_it(rng):
    """On a random tree (revolute, prismatic and fixed joints, force elements, a prescribed
    coordinate) the linearization's right-hand side equals the integrators' kernel to
    round-off, and A predicts the kernel's change for a small step to second order."""
    model = random_tree(rng, 6, joints=("fixed", "revolute", "prismatic"))
    cm0 = model.compile()
    scalar = [cm0.q_names[i] for i in cm0.arrays.scal_q]
    model.prescribe(scalar[0], Polynomial((0.1, 0.4, -0.3)))
    cm = model.compile()
    q = rng.normal(size=cm.arrays.nq) * 0.4
    v = rng.normal(size=cm.arrays.nv) * 0.4
    t = 0.7
    ws = cm.new_workspace()
    assert evaluate(cm, ws, t, q, v) == 0
    ref = ws.qdd.copy()
    qp, vp, u = ws.q.copy(), ws.v.copy(), ws.qdd[cm.arrays.presc_v].copy()
    qdd, reac = _accelerations(cm, cm.new_workspace(), t, qp, vp, u)
    fv = cm.arrays.free_v
    assert np.abs(qdd - ref[fv]).max() < 1e-11 * max(1.0, np.abs(ref).max())
    assert np.abs(reac - ws.reaction).max() < 1e-10 * max(1.0, np.abs(ws.reaction).max())
    lin = linearize(cm, q, v, t)
    n = fv.size
    dx = rng.normal(size=2 * n) * 1e-5
    q2, v2 = lin.q.copy(), lin.v.copy()
    q_of_v = dict(zip(cm.arrays.scal_v, cm.arrays.scal_q))
    for j, i in enumerate(fv):
        q2[q_of_v[i]] += dx[j]
        v2[i] += dx[n + j]
    evaluate(cm, ws, t, q2, v2)
    change = lin.A[n:] @ dx
    # the remainder is of second order: |dx| = 1e-5 leaves ~1e-5 of the first-order change
    assert np.abs(ws.qdd[fv] - (lin.qdd + change)).max() < 1e-3 * np.abs(change).max()


def test_rotating_cantilever_through_linearize_follows_southwell():
    """Flap and lead–lag of a cantilever spun at Ω (hub prescribed): ω² = ω0² + K·Ω² with
    K = 1.193 and K − 1 (Southwell; Wright et al. 1982), as the hand-made Jacobian of
    tests/test_flexible_tree.py finds."""
    beam, flex = cantilever_on_hub(True)
    w0 = beam.frequencies[beam.mode_names.index("bend_y1")]
    omega = w0 / 3.5
    m = mbs.Model("spinning blade")
    m.add_flexible_body("blade", flex, joint=mbs.Revolute(axis=(0, 0, 1), names=("hub",)))
    m.prescribe("hub", Polynomial((0.0, omega)))
    lin = linearize(m.compile())
    assert np.abs(lin.qdd).max() < 1e-9  # η = 0 is an equilibrium of the spinning blade
    w = modes(lin).omega
    for expected in (np.sqrt(w0**2 + 1.193 * omega**2), np.sqrt(w0**2 + 0.193 * omega**2)):
        assert np.min(np.abs(w / expected - 1.0)) < 0.01, (w, expected)


def test_modes_shapes_match_the_generalized_eigenproblem():
    model, M, K, _ = two_masses(d1=0.0, d2=0.0)
    md = modes(linearize(model.compile()))
    import scipy.linalg

    lam, V = scipy.linalg.eigh(K, M)
    assert np.allclose(md.omega, np.sqrt(lam), rtol=1e-8)
    assert np.allclose(md.frequency, np.sqrt(lam) / (2 * np.pi), rtol=1e-8)
    assert np.allclose(md.damping_ratio, 0.0, atol=1e-8)
    assert np.allclose(np.diag(mac(md.shapes, V)), 1.0, atol=1e-10)
    assert mac(md.shapes[:, 0], V[:, 1], weight=M)[0, 0] < 1e-12  # M-orthogonal
    assert np.max(np.abs(md.shapes), axis=0) == pytest.approx([1.0, 1.0])


def test_track_modes_follows_shapes_through_a_crossing():
    e1, e2 = np.array([1.0, 0.1, 0.0]), np.array([0.0, 1.0, 0.2])
    steps = [np.column_stack([e1, e2]), np.column_stack([e2, e1]), np.column_stack([e1, e2])]
    perms = track_modes(steps)
    assert [list(p) for p in perms] == [[0, 1], [1, 0], [0, 1]]


# --------------------------------------------------------------------------------------------
# Multi-blade coordinates
# --------------------------------------------------------------------------------------------
def lag_rotor(omega: float, k_support: tuple[float, float] | None, n_blades: int = 3,
              k_blades: tuple[float, ...] | None = None):
    """A hub spinning at a prescribed Ω about Z, ``n_blades`` rigid blades on lag hinges
    (revolute about Z at the hinge offset e_h, lag springs k, or ``k_blades`` one per blade);
    optionally the hub on springs along X and Y (``k_support``). Blade: point-like mass m at r_c
    from the hinge, inertia J_c about its mass centre."""
    e_h, r_c, mb, Jc, k = 0.3, 1.2, 8.0, 0.5, 3000.0
    k_blades = (k,) * n_blades if k_blades is None else k_blades
    m = mbs.Model("lag rotor")
    parent = "world"
    if k_support is not None:
        m.add_body("fx", mass=0.0, joint=mbs.Prismatic(axis=(1, 0, 0), names=("hx",)))
        m.add_body("fy", mass=0.0, parent="fx",
                   joint=mbs.Prismatic(axis=(0, 1, 0), names=("hy",)))
        m.add_coordinate_spring("kx", "hx", stiffness=k_support[0], damping=5.0)
        m.add_coordinate_spring("ky", "hy", stiffness=k_support[1], damping=5.0)
        parent = "fy"
    m.add_body("hub", mass=60.0, inertia=(2.0, 2.0, 4.0), parent=parent,
               joint=mbs.Revolute(axis=(0, 0, 1), names=("psi",)))
    m.prescribe("psi", Polynomial((0.0, omega)))
    for j in range(n_blades):
        az = 2 * np.pi * j / n_blades
        R = np.array([[np.cos(az), -np.sin(az), 0], [np.sin(az), np.cos(az), 0], [0, 0, 1]])
        m.add_body(f"b{j + 1}", mass=mb, com=(r_c, 0, 0), inertia=(0.01, Jc, Jc), parent="hub",
                   at=tuple(e_h * R[:, 0]), orientation=R,
                   joint=mbs.Revolute(axis=(0, 0, 1), names=(f"lag{j + 1}",)))
        m.add_coordinate_spring(f"k{j + 1}", f"lag{j + 1}", stiffness=k_blades[j], damping=0.0)
    w_lag = np.sqrt((k + mb * e_h * r_c * omega**2) / (mb * r_c**2 + Jc))
    return m.compile(), w_lag


def _blade_indices(lin, n_blades=3):
    return [[lin.coordinate_index(f"lag{j + 1}")] for j in range(n_blades)]


def test_mbc_of_decoupled_blades_shifts_cyclic_modes_by_the_rotor_speed():
    """Blades on a hub that cannot move are decoupled: each has the closed-form lag frequency
    ω_lag² = (k + m·e_h·r_c·Ω²)/I_h in the rotating frame; in multi-blade coordinates the
    collective mode keeps it and the cyclic pair appears at ω_lag ± Ω (forward and backward)."""
    omega = 7.0
    cm, w_lag = lag_rotor(omega, None)
    lin = linearize(cm)
    assert np.allclose(modes(lin).omega, w_lag, rtol=1e-7)
    mbc = mbc_transform(lin, _blade_indices(lin), 0.0, omega)
    assert mbc.names == ["lag1@0", "lag1@1c", "lag1@1s"]
    w = np.sort(modes(mbc).omega)
    assert np.allclose(w, [w_lag - omega, w_lag, w_lag + omega], rtol=1e-7)
    with pytest.raises(mbs.ModelError, match="at least 3 blades"):
        mbc_transform(lin, _blade_indices(lin)[:2], 0.0, omega)


def test_mbc_is_time_invariant_for_an_isotropic_rotor_and_averages_otherwise():
    """Identical blades coupled to the fixed system through first harmonics of their azimuth
    give a time-invariant system in multi-blade coordinates, on an isotropic or an anisotropic
    support alike (the matrix does not depend on the azimuth); a rotor with one stiffer blade
    does not, and the azimuth average is the time-invariant approximation."""
    omega = 5.0
    cases = {"iso": ((2.0e4, 2.0e4), None), "aniso": ((2.0e4, 3.5e4), None),
             "unequal blades": ((2.0e4, 3.5e4), (3000.0, 3000.0, 4500.0))}
    results = {}
    for name, (support, k_blades) in cases.items():
        cm, _ = lag_rotor(omega, support, k_blades=k_blades)
        mats = []
        for psi in np.linspace(0.0, 2 * np.pi, 6, endpoint=False):
            lin = linearize(cm, prescribed={"psi": (psi, omega, 0.0)})
            mats.append(mbc_transform(lin, _blade_indices(lin), psi, omega))
        results[name] = mats
    stacks = {name: np.array([m.A for m in mats]) for name, mats in results.items()}
    scale = np.abs(stacks["iso"]).max()
    for name in ("iso", "aniso"):
        assert np.abs(stacks[name] - stacks[name][0]).max() < 1e-6 * scale, name
    unequal = stacks["unequal blades"]
    assert np.abs(unequal - unequal[0]).max() > 1e-3 * scale
    avg = mbc_average(results["unequal blades"])
    assert avg.names == results["unequal blades"][0].names
    assert np.allclose(avg.A, unequal.mean(axis=0))
    # 4 blades: collective, one cyclic pair and the differential coordinate
    cm4, w_lag = lag_rotor(omega, None, n_blades=4)
    lin4 = linearize(cm4)
    mbc4 = mbc_transform(lin4, _blade_indices(lin4, 4), 0.3, omega)
    assert [n.split("@")[1] for n in mbc4.names] == ["0", "1c", "1s", "d"]
    assert np.allclose(np.sort(modes(mbc4).omega),
                       np.sort([w_lag - omega, w_lag, w_lag, w_lag + omega]), rtol=1e-7)


def test_linearize_errors_name_the_argument():
    model, *_ = two_masses()
    cm = model.compile()
    with pytest.raises(mbs.ModelError, match=r"q must have shape \(2,\)"):
        linearize(cm, q=[0.0])
    with pytest.raises(mbs.ModelError, match="eps must be"):
        linearize(cm, eps=0.0)
    with pytest.raises(mbs.ModelError, match="compiled model"):
        linearize(model)
    with pytest.raises(mbs.ModelError, match="not a prescribed coordinate"):
        linearize(cm, prescribed={"x1": (0.0, 0.0, 0.0)})
    free = mbs.Model("free body")
    free.add_body("b", mass=1.0, inertia=(1, 1, 1), joint=mbs.Free())
    with pytest.raises(mbs.ModelError, match="free joint"):
        linearize(free.compile())
    locked = mbs.Model("locked")
    locked.add_body("c", mass=1.0, joint=mbs.Prismatic(axis=(1, 0, 0), names=("x",)))
    locked.add_body("d", mass=1.0, joint=mbs.Prismatic(axis=(0, 1, 0), names=("y",)))
    locked.prescribe("y", Constant(0.0))
    lin = linearize(locked.compile())
    assert lin.coord_names == ["x"] and lin.input_names == ["y"]


# --------------------------------------------------------------------------------------------
# Rigid-body modes
# --------------------------------------------------------------------------------------------
def two_discs(J1: float, J2: float, k: float, c_drive: float = 0.0):
    """Disc 1 free on a revolute joint about Z (ψ), disc 2 on disc 1 (relative angle φ) with a
    torsional spring k; optionally a speed-proportional torque −c_drive·ψ̇ on disc 1."""
    m = mbs.Model("two discs")
    m.add_body("d1", mass=1.0, inertia=(J1 / 2, J1 / 2, J1),
               joint=mbs.Revolute(axis=(0, 0, 1), names=("psi",)))
    m.add_body("d2", mass=1.0, inertia=(J2 / 2, J2 / 2, J2), parent="d1",
               joint=mbs.Revolute(axis=(0, 0, 1), names=("phi",)))
    m.add_coordinate_spring("shaft", "phi", stiffness=k)
    if c_drive:
        m.add_coordinate_force("drive", "psi", (0.0, -c_drive))
    return m.compile()


def test_free_two_disc_system_has_one_rigid_mode_and_the_closed_form_frequency():
    """ω² = k·(1/J1 + 1/J2); the rigid-body motion ψ (both discs turning together) is
    reported once, with the eigenvalue 0 of its velocity; with a drive torque −c·ψ̇ that
    eigenvalue is −c/(J1 + J2) when the shaft is stiff against it."""
    J1, J2, k = 3.0, 1.5, 900.0
    lin = linearize(two_discs(J1, J2, k))
    md = modes(lin)
    assert md.rigid == 1 and len(md) == 1
    assert md.omega[0] ** 2 == pytest.approx(k * (1 / J1 + 1 / J2), rel=1e-9)
    assert np.allclose(md.rigid_shapes[:, 0], [1.0, 0.0], atol=1e-9)
    assert abs(md.rigid_eigenvalues[0]) < 1e-9
    # the elastic shape: the discs turn against each other, ψ2 = ψ + φ opposite to ψ
    x = md.shapes[:, 0]
    assert (x[0] * J1 + (x[0] + x[1]) * J2) == pytest.approx(0.0, abs=1e-9)  # no momentum
    # the same state matrix given bare (identity weight): the same frequency
    assert modes(lin.A).omega[0] == pytest.approx(md.omega[0], rel=1e-12)
    # a speed-damped rotor: both roots of the rigid motion (0 and ≈ −c/J) leave the modes
    c = 0.6
    damped = modes(linearize(two_discs(J1, J2, k, c_drive=c)))
    assert damped.rigid == 1 and len(damped) == 1
    assert damped.rigid_eigenvalues[0].real == pytest.approx(-c / (J1 + J2), rel=1e-3)


def test_free_rotor_of_the_wind_turbine_gives_one_rigid_mode_and_no_spurious_low_root():
    """The turbine with the rotor free (lock_rotor = 0, omega0 = 0, e = 0): the finite
    differences leave a column of K for the rotor angle at the noise level (1e-13 of ‖K‖) and
    the drive's −k_d·Ω a real root −k_d/J; both are the rigid-body motion, reported once."""
    from mbs.models.wind_turbine.assembly import compiled
    from mbs.models.wind_turbine.parameters import check_params

    p = check_params({"lock_rotor": 0, "omega0": 0.0, "e": 0.0})
    lin = linearize(compiled(p, "runup"))
    col = np.abs(lin.stiffness[:, lin.coordinate_index("rotor_angle")]).max()
    assert 0.0 < col < 1e-9 * np.abs(lin.stiffness).max()  # noise, not zero
    md = modes(lin)
    assert md.rigid == 1
    shape = dict(zip(md.names, md.rigid_shapes[:, 0]))
    assert shape["rotor_angle"] == 1.0
    assert max(abs(v) for n, v in shape.items() if n != "rotor_angle") < 1e-9
    assert md.frequency.min() > 0.05
    assert md.rigid_eigenvalues[0].real == pytest.approx(-p["k_d"] / p["J_C"], rel=0.05)
    # the same turbine with the rotor locked has the same elastic modes but the rotor's
    locked = modes(linearize(compiled({**p, "lock_rotor": 1}, "runup")))
    assert locked.rigid == 0
    assert np.allclose(md.frequency[:2], locked.frequency[:2], rtol=1e-3)


def test_rigid_body_shapes_tolerance_is_relative_to_the_largest_stiffness():
    from mbs.analysis.linearize import rigid_body_shapes

    K = np.diag([1e6, 1.0, 1e-2])
    assert rigid_body_shapes(K).shape == (3, 0)
    assert np.allclose(np.abs(rigid_body_shapes(K, rtol=1e-7)[:, 0]), [0.0, 0.0, 1.0])
    assert rigid_body_shapes(np.zeros((2, 2))).shape == (2, 2)
    with pytest.raises(ValueError, match="rtol must lie"):
        rigid_body_shapes(K, rtol=-1.0)
