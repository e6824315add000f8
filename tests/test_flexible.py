"""Tests of mbs.flexible: inertia invariants and body-term kernels of a modal flexible body.

Oracles: the brute-force lumped-node sums of :mod:`mbs.flex.flexible` (every node a point mass with
rotary inertia, written literally node by node), finite differences of node trajectories, the
rigid-body M_b and h_b of docs/formulation.md, conservation of energy and angular momentum of a
free-floating body integrated with scipy, the node-by-node axial force of the stiffening
construction, and Southwell's rotating-cantilever coefficient 1.193.
"""

import numpy as np
import pytest
import scipy.linalg
from conftest import random_rotation
from scipy.integrate import solve_ivp

from mbs.base.errors import ModelError
from mbs.base.spatial import quat_derivative, quat_matrix
from mbs.flex.fem import beam_modes, tube_section
from mbs.flex.flexible import (
    INVARIANT_FIELDS,
    WORK_SIZE,
    add_applied_forces,
    add_elastic_force,
    add_gravity_force,
    add_node_force,
    add_stiffening_force,
    flexible_body,
    flexible_body_from_beam,
    flexible_body_terms,
    flexible_mass_matrix,
    flexible_quadratic_velocity,
    invariant_layout,
    node_point,
    reference_gravity_force,
    reference_mass_matrix,
    reference_node_jacobians,
    reference_quadratic_velocity,
    reference_stiffening_matrix,
    stiffening_coupling,
    stiffening_matrix,
)

RTOL = 1e-10
WORK = np.full(WORK_SIZE, np.nan)  # scratch of the hot kernels: they must not read it unset


def rel_err(a, b):
    return np.abs(np.asarray(a) - np.asarray(b)).max() / max(np.abs(b).max(), 1e-300)


def random_spd(rng, n, lo=0.05, hi=1.0):
    rot = np.linalg.qr(rng.normal(size=(n, n)))[0]
    return rot @ np.diag(rng.uniform(lo, hi, size=n)) @ rot.T


def random_nodes(rng, n_nodes, ne, beam=False):
    """Random nodal description: positions, masses, inertias, Φ, Ψ (beam: along x, sorted)."""
    if beam:
        pos = np.zeros((n_nodes, 3))
        pos[:, 0] = np.cumsum(rng.uniform(0.2, 0.6, size=n_nodes)) - 0.3
        pos[:, 0] -= pos[0, 0]
        pos[:, 1:] = rng.normal(size=(n_nodes, 2)) * 0.05
    else:
        pos = rng.normal(size=(n_nodes, 3))
    return {
        "positions": pos,
        "masses": rng.uniform(0.5, 2.0, size=n_nodes),
        "inertias": np.array([random_spd(rng, 3, 0.01, 0.2) for _ in range(n_nodes)]),
        "phi": rng.normal(size=(n_nodes, 3, ne)) * 0.3,
        "psi": rng.normal(size=(n_nodes, 3, ne)) * 0.3,
    }


def random_body(rng, n_nodes=6, ne=3, name="blade", stiffening=False, **extra):
    nodes = random_nodes(rng, n_nodes, ne, beam=stiffening)
    return flexible_body(name, stiffness=random_spd(rng, ne, 1.0, 20.0), stiffening=stiffening,
                         **nodes, **extra)


def random_state(rng, ne, scale=0.5):
    return (random_rotation(rng), rng.normal(size=3), rng.normal(size=ne) * scale,
            rng.normal(size=ne))


# --------------------------------------------------------------------------------------------
# Body terms against the lumped-node sums
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("n_nodes, ne", [(1, 1), (5, 3), (7, 4), (40, 6)])
def test_mass_matrix_and_h_match_lumped_nodes(rng, n_nodes, ne):
    """M_b and h_b from the invariants equal Σ m L_kᵀL_k + G_kᵀJ_kG_k and
    Σ m L_kᵀ(L̇_k w) + [0; Σ ω × (J_k ω_k); 0] at random states, to 1e-10 relative."""
    for _ in range(3):
        body = random_body(rng, n_nodes, ne)
        for _ in range(3):
            A, om, eta, etad = random_state(rng, ne)
            Mb = np.full((6 + ne, 6 + ne), np.nan)
            hb = np.full(6 + ne, np.nan)
            flexible_body_terms(body.packed, ne, A, om, eta, etad, Mb, hb, WORK)
            assert rel_err(Mb, reference_mass_matrix(body, A, eta)) < RTOL
            assert rel_err(hb, reference_quadratic_velocity(body, A, om, eta, etad)) < RTOL
            M2 = np.empty_like(Mb)
            h2 = np.empty_like(hb)
            flexible_mass_matrix(body.packed, ne, A, eta, M2)
            flexible_quadratic_velocity(body.packed, ne, A, om, eta, etad, h2)
            np.testing.assert_array_equal(M2, Mb)
            np.testing.assert_array_equal(h2, hb)
            np.testing.assert_array_equal(Mb, Mb.T)
            if 6 * n_nodes >= 6 + ne:  # rank of Σ m LᵀL + GᵀJG is at most 6N
                assert np.linalg.eigvalsh(Mb)[0] > 0.0


def test_gravity_force_matches_lumped_nodes(rng):
    for _ in range(5):
        body = random_body(rng, 6, 3)
        A, _, eta, _ = random_state(rng, 3)
        g = rng.normal(size=3) * 9.81
        f = np.zeros(9)
        add_gravity_force(body.packed, 3, A, eta, g, f, WORK)
        assert rel_err(f, reference_gravity_force(body, A, eta, g)) < RTOL
        np.testing.assert_allclose(body.gravity_force(A, eta, g), f, rtol=0, atol=0)


def test_rigid_limit_is_the_rigid_body_of_the_design(rng):
    """At η = 0, η̇ = 0 the frame block is docs/formulation.md's rigid body:
    [[mI, −mAc̃], [mc̃Aᵀ, J_O]],
    h = [mA(ω×(ω×c)), ω×(J_O ω)] with c the mass centre and J_O = Σ m s̃ᵀs̃ + Σ J."""
    body = random_body(rng, 7, 2)
    A, om, _, _ = random_state(rng, 2)
    m = body.masses.sum()
    c = body.masses @ body.positions / m
    Jo = sum(mk * (s @ s * np.eye(3) - np.outer(s, s)) + Jk
             for mk, s, Jk in zip(body.masses, body.positions, body.inertias, strict=True))
    cx = np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
    M_rigid = np.block([[m * np.eye(3), -m * A @ cx], [m * cx @ A.T, Jo]])
    h_rigid = np.r_[m * A @ np.cross(om, np.cross(om, c)), np.cross(om, Jo @ om)]
    Mb = body.mass_matrix(A, np.zeros(2))
    hb = body.quadratic_velocity(A, om, np.zeros(2), np.zeros(2))
    assert rel_err(Mb[:6, :6], M_rigid) < RTOL
    assert rel_err(hb[:6], h_rigid) < RTOL


def test_diagonal_inertias_accepted(rng):
    kw = _good(rng)
    diag = rng.uniform(0.1, 1.0, size=(5, 3))
    a = flexible_body("blade", **{**kw, "inertias": diag})
    b = flexible_body("blade", **{**kw, "inertias": np.einsum("ka,ab->kab", diag, np.eye(3))})
    np.testing.assert_array_equal(a.packed, b.packed)


def test_packed_layout(rng):
    body = random_body(rng, 5, 3, damping_ratios=None)
    layout = invariant_layout(3)
    total = sum(int(np.prod(shape)) for name, (_, shape) in layout.items() if name != "size")
    assert total == layout["size"][0] == body.packed.size
    inv = body.invariants
    assert inv._fields == INVARIANT_FIELDS
    assert np.shares_memory(inv.P2s, body.packed)
    assert inv.mass[0] == pytest.approx(body.masses.sum(), rel=1e-15)
    # X[:, i, j] = Σ m Φ_i × Φ_j and P2[:, :, i, j] = Σ m Φ_i Φ_jᵀ (its symmetric half stored as
    # P2s), written node by node
    X = np.zeros((3, 3, 3))
    P2 = np.zeros((3, 3, 3, 3))
    for k in range(body.n_nodes):
        for i in range(3):
            for j in range(3):
                X[:, i, j] += body.masses[k] * np.cross(body.phi[k, :, i], body.phi[k, :, j])
                P2[:, :, i, j] += body.masses[k] * np.outer(body.phi[k, :, i], body.phi[k, :, j])
    assert rel_err(inv.X, X) < RTOL
    pairs = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))
    assert rel_err(inv.P2s, np.array([0.5 * (P2[a, b] + P2[b, a]) for a, b in pairs])) < RTOL
    np.testing.assert_array_equal(inv.P2s, inv.P2s.transpose(0, 2, 1))  # symmetric in i, j
    # the other half of P2 is X: ½(P2[a, b] − P2[b, a]) = ½ ε_abc X[c]
    assert rel_err(P2[1, 2] - P2[2, 1], inv.X[0]) < RTOL
    assert rel_err(P2[2, 0] - P2[0, 2], inv.X[1]) < RTOL
    np.testing.assert_array_equal(inv.X, -inv.X.transpose(0, 2, 1))  # exactly antisymmetric
    assert not body.packed.flags.writeable


@pytest.mark.parametrize("ne", [1, 2, 4, 8, 16, 32])
def test_kernels_match_the_references_up_to_32_modes(rng, ne):
    """M_b, h_b, gravity, −K_e η − D_e η̇ and −K_g η of a beam with 1…32 modes against the
    node-by-node sums (reference_*) and K_e, D_e, at random states, to 1e-12 relative."""
    tol = 1e-12
    n_nodes = 12
    nodes = random_nodes(rng, n_nodes, ne, beam=True)
    body = flexible_body("blade", stiffness=random_spd(rng, ne, 1.0, 20.0), rayleigh=(0.1, 1e-3),
                         stiffening=True, **nodes)
    s, phi = nodes["positions"], nodes["phi"]
    slope = np.diff(phi[:, 1:3, :], axis=0) / np.diff(s[:, 0])[:, None, None]
    Ge = np.einsum("eci,ecj->eij", slope, slope) * np.diff(s[:, 0])[:, None, None]
    for _ in range(3):
        A, om, eta, etad = random_state(rng, ne)
        Mb = np.full((6 + ne, 6 + ne), np.nan)
        hb = np.full(6 + ne, np.nan)
        flexible_body_terms(body.packed, ne, A, om, eta, etad, Mb, hb, WORK)
        assert rel_err(Mb, reference_mass_matrix(body, A, eta)) < tol
        assert rel_err(hb, reference_quadratic_velocity(body, A, om, eta, etad)) < tol
        np.testing.assert_array_equal(Mb, Mb.T)
        g = rng.normal(size=3) * 9.81
        f = np.zeros(6 + ne)
        add_gravity_force(body.packed, ne, A, eta, g, f, WORK)
        assert rel_err(f, reference_gravity_force(body, A, eta, g)) < tol
        f = np.zeros(6 + ne)
        add_elastic_force(body.packed, ne, eta, etad, f)
        assert rel_err(f[6:], -body.stiffness @ eta - body.damping @ etad) < tol
        a0, alpha = rng.normal(size=3) * 9.81, rng.normal(size=3) * 2.0
        Kg = reference_stiffening_matrix(s, nodes["masses"], np.arange(1, n_nodes), Ge, a0, alpha,
                                         om)
        f = np.zeros(6 + ne)
        add_stiffening_force(body.packed, ne, a0, alpha, om, eta, f, WORK)
        assert not f[:6].any()
        assert rel_err(f[6:], -Kg @ eta) < tol
        # the engine's one call for the three
        f = np.zeros(6 + ne)
        add_applied_forces(body.packed, ne, A, g, a0, alpha, om, eta, etad, f, WORK)
        expected = reference_gravity_force(body, A, eta, g)
        expected[6:] += -body.stiffness @ eta - body.damping @ etad - Kg @ eta
        assert rel_err(f, expected) < tol


def test_stiffening_weights_skip_only_what_adds_nothing(rng):
    """Kw: a straight beam along x keeps Ka[0], Komega[1, 1], Komega[2, 2]; an offset beam the
    ω̇ tensors too, with 2/0 for the equal pairs of Komega; given tensors with Komega[i, j] ≠
    Komega[j, i] keep both. The force is −K_g η from all 15 tensors in every case."""
    ne = 4
    straight = random_nodes(rng, 8, ne, beam=True)
    straight["positions"][:, 1:] = 0.0
    offset = random_nodes(rng, 8, ne, beam=True)
    K = random_spd(rng, ne, 1.0, 20.0)
    Ka, Kal, Kom = (rng.normal(size=(3, ne, ne)), rng.normal(size=(3, ne, ne)),
                    rng.normal(size=(3, 3, ne, ne)))
    Kal[1] = 0.0
    Kom[0, 1] = Kom[1, 0]
    bodies = {"straight": flexible_body("blade", stiffness=K, **straight),
              "offset": flexible_body("blade", stiffness=K, **offset),
              "given": flexible_body("blade", stiffness=K, stiffening_tensors=(Ka, Kal, Kom),
                                     **offset)}
    expected = {"straight": [1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1],
                "given": [1, 1, 1, 1, 0, 1, 1, 2, 1, 0, 1, 1, 1, 1, 1]}
    for name, body in bodies.items():
        w = body.invariants.Kw
        if name in expected:
            np.testing.assert_array_equal(w, expected[name])
        else:  # offset beam: Ka[0], Kalpha[1], Kalpha[2], Komega pairs 2/0 where non-zero
            assert w[0] == 1 and not w[1:3].any() and w[3] == 0 and w[4] == w[5] == 1
            for i in range(3):
                for j in range(i + 1, 3):
                    pair = (w[6 + 3 * i + j], w[6 + 3 * j + i])
                    assert pair in ((2.0, 0.0), (0.0, 0.0))
            assert (w[6:] == 2).sum() >= 1
        for _ in range(3):
            a0, alpha, om = rng.normal(size=(3, 3)) * [[9.81], [2.0], [3.0]]
            eta = rng.normal(size=ne)
            f = np.zeros(6 + ne)
            add_stiffening_force(body.packed, ne, a0, alpha, om, eta, f, WORK)
            assert rel_err(f[6:], -body.stiffening_matrix(a0, alpha, om) @ eta) < 1e-12


# --------------------------------------------------------------------------------------------
# Node kinematics
# --------------------------------------------------------------------------------------------
def test_node_point_against_reference_and_finite_differences(rng):
    """L_k, G_k against the reference; L̇_k w against the second difference of r_k(t) along the
    motion with constant w (ẇ = 0 ⇒ r̈_k = L̇_k w)."""
    ne = 3
    body = random_body(rng, 6, ne)
    A0, om, eta0, etad = random_state(rng, ne)
    R0, Rdot = rng.normal(size=3), rng.normal(size=3)
    w = np.r_[Rdot, om, etad]
    Ls, Gs = reference_node_jacobians(body.positions, body.phi, body.psi, A0, eta0)

    def r_node(k, t):
        A = A0 @ scipy.linalg.expm(t * np.array([[0, -om[2], om[1]], [om[2], 0, -om[0]],
                                                   [-om[1], om[0], 0]]))
        return R0 + Rdot * t + A @ (body.positions[k] + body.phi[k] @ (eta0 + etad * t))

    h = 1e-4
    for k in range(body.n_nodes):
        p = body.node_point(k, R0, A0, Rdot, om, eta0, etad)
        np.testing.assert_allclose(p.L, Ls[k], rtol=0, atol=1e-14)
        np.testing.assert_array_equal(p.G, Gs[k])
        assert rel_err(p.position, r_node(k, 0.0)) < RTOL
        assert rel_err(p.velocity, Ls[k] @ w) < RTOL
        assert rel_err(p.rotation, body.psi[k] @ eta0) < RTOL
        assert rel_err(p.angular_velocity, Gs[k] @ w) < RTOL
        acc_fd = (r_node(k, h) - 2 * r_node(k, 0.0) + r_node(k, -h)) / h**2
        assert rel_err(p.acceleration_vp, acc_fd) < 1e-6
        vel_fd = (r_node(k, h) - r_node(k, -h)) / (2 * h)
        assert rel_err(p.velocity, vel_fd) < 1e-7
    # negative index counts from the last node
    last = body.node_point(-1, R0, A0, Rdot, om, eta0, etad)
    np.testing.assert_array_equal(last.L, body.node_point(5, R0, A0, Rdot, om, eta0, etad).L)


def test_add_node_force_is_the_virtual_work_of_the_node(rng):
    ne = 3
    body = random_body(rng, 5, ne)
    A, _, eta, _ = random_state(rng, ne)
    F, T = rng.normal(size=3), rng.normal(size=3)
    Ls, Gs = reference_node_jacobians(body.positions, body.phi, body.psi, A, eta)
    for k in range(body.n_nodes):
        f = np.zeros(6 + ne)
        assert add_node_force(body.positions, body.phi, body.psi, k, A, eta, F, T, f)
        assert rel_err(f, Ls[k].T @ F + Gs[k].T @ T) < RTOL


def test_node_that_does_not_exist(rng):
    body = random_body(rng, 5, 2)
    A, om, eta, etad = random_state(rng, 2)
    for bad in (5, -6, 100):
        with pytest.raises(ModelError, match=r"'blade'.*node .* does not exist.*5 nodes"):
            body.node_point(bad, np.zeros(3), A, np.zeros(3), om, eta, etad)
    with pytest.raises(ModelError, match="'blade'.*must be an int"):
        body.node_index(1.5)
    # the kernels report it instead of reading out of bounds
    out = [np.zeros(3), np.zeros(3), np.zeros((3, 8)), np.zeros((3, 8)), np.zeros(3),
           np.zeros(3), np.zeros(3)]
    assert not node_point(body.positions, body.phi, body.psi, 5, np.zeros(3), A, np.zeros(3),
                          om, eta, etad, *out)
    assert not node_point(body.positions, body.phi, body.psi, -1, np.zeros(3), A, np.zeros(3),
                          om, eta, etad, *out)
    f = np.zeros(8)
    assert not add_node_force(body.positions, body.phi, body.psi, 7, A, eta, np.ones(3),
                              np.ones(3), f)
    assert not f.any()


# --------------------------------------------------------------------------------------------
# Elastic, damping and geometric stiffening forces
# --------------------------------------------------------------------------------------------
def test_elastic_and_damping_force(rng):
    sec = tube_section(0.05, 0.04, 7e10, 2700.0)
    beam = beam_modes(2.0, EA=sec.EA, EIy=sec.EI, EIz=sec.EI, GJ=sec.GJ, rhoA=sec.rhoA,
                      rhoJ=sec.rhoJ, modes=4, n_elements=8)
    zeta = np.array([0.01, 0.02, 0.03, 0.04])
    body = flexible_body_from_beam("blade", beam, damping_ratios=zeta)
    np.testing.assert_allclose(body.modal_mass, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(body.damping, np.diag(2 * zeta * beam.frequencies), rtol=1e-12)
    assert body.mode_names == tuple(beam.mode_names)
    eta, etad = rng.normal(size=4), rng.normal(size=4)
    f = np.ones(10)
    add_elastic_force(body.packed, 4, eta, etad, f)
    expected = np.ones(10)
    expected[6:] -= beam.stiffness @ eta + np.diag(2 * zeta * beam.frequencies) @ etad
    assert rel_err(f, expected) < RTOL
    ray = flexible_body_from_beam("blade", beam, rayleigh=(0.1, 1e-3))
    np.testing.assert_allclose(ray.damping, 0.1 * body.modal_mass + 1e-3 * beam.stiffness,
                               rtol=1e-14, atol=1e-14)


def test_stiffening_from_nodes_matches_node_by_node_axial_force(rng):
    """Kernel K_g (tensors split from N_e) against N_e summed node by node and the slope
    formula K_g = Σ_e N_e (Φ'_i·Φ'_j) Δx written literally; −K_g η; the coupling split."""
    ne = 4
    for n_nodes in (2, 7, 12):
        nodes = random_nodes(rng, n_nodes, ne, beam=True)
        body = flexible_body("blade", stiffness=random_spd(rng, ne, 1.0, 20.0),
                             stiffening=True, **nodes)
        s, phi = nodes["positions"], nodes["phi"]
        Ge = np.zeros((n_nodes - 1, ne, ne))
        for e in range(n_nodes - 1):
            dx = s[e + 1, 0] - s[e, 0]
            for i in range(ne):
                for j in range(ne):
                    for c in (1, 2):  # transverse slopes
                        Ge[e, i, j] += ((phi[e + 1, c, i] - phi[e, c, i]) / dx
                                        * (phi[e + 1, c, j] - phi[e, c, j]) / dx * dx)
        for _ in range(3):
            a0, alpha, om = rng.normal(size=(3, 3)) * [[9.81], [2.0], [3.0]]
            ref = reference_stiffening_matrix(s, nodes["masses"], np.arange(1, n_nodes), Ge,
                                              a0, alpha, om)
            Kg = np.full((ne, ne), np.nan)
            stiffening_matrix(body.packed, ne, a0, alpha, om, Kg)
            assert rel_err(Kg, ref) < RTOL
            np.testing.assert_array_equal(body.stiffening_matrix(a0, alpha, om), Kg)
            eta = rng.normal(size=ne)
            f = np.zeros(6 + ne)
            add_stiffening_force(body.packed, ne, a0, alpha, om, eta, f, WORK)
            assert not f[:6].any()
            assert rel_err(f[6:], -ref @ eta) < RTOL


def test_stiffening_of_a_modal_beam_and_the_acceleration_split(rng):
    """With the FE tensors of ModalBeam: K_g against N_e node by node times the per-element
    Φᵀ K_G,e Φ; and K_g(Aᵀ(R̈−g), ω̇, ω)η = K_g(−Aᵀg, 0, ω)η + C_g [R̈; ω̇]."""
    sec = tube_section(0.05, 0.04, 7e10, 2700.0)
    beam = beam_modes(3.0, EA=sec.EA, EIy=sec.EI, EIz=2 * sec.EI, GJ=sec.GJ, rhoA=sec.rhoA,
                      rhoJ=sec.rhoJ, modes=5, n_elements=10, point_masses={-1: 2.0})
    body = flexible_body_from_beam("blade", beam)
    ne = beam.n_modes
    for _ in range(3):
        a0, alpha, om = rng.normal(size=(3, 3)) * [[9.81], [2.0], [3.0]]
        ref = reference_stiffening_matrix(beam.positions, beam.masses, beam.element_nodes[:, 1],
                                          beam.geometric_stiffness, a0, alpha, om)
        assert rel_err(body.stiffening_matrix(a0, alpha, om), ref) < RTOL
        A, _, eta, _ = random_state(rng, ne)
        Rdd, g = rng.normal(size=3) * 5.0, np.array([0.0, 0.0, -9.81])
        Cg = np.empty((ne, 6))
        stiffening_coupling(body.packed, ne, A, eta, Cg)
        full = body.stiffening_matrix(A.T @ (Rdd - g), alpha, om) @ eta
        state = body.stiffening_matrix(-A.T @ g, np.zeros(3), om) @ eta
        assert rel_err(full, state + Cg @ np.r_[Rdd, alpha]) < RTOL
    off = flexible_body_from_beam("blade", beam, stiffening=False)
    assert not off.stiffening_matrix(a0, alpha, om).any()
    assert not off.invariants.Komega.any()


def test_southwell_coefficient_of_a_rotating_cantilever():
    """Uniform cantilever spun about z (no hub offset): ω² = ω0² + κΩ² with Southwell's
    κ = 1.193 out of the plane of rotation (bend_z: K_g only) and κ − 1 in the plane (bend_y:
    K_g plus the centrifugal softening in h_η) — the kernels' first-order coefficients."""
    sec = tube_section(0.05, 0.0, 7e10, 2700.0)
    beam = beam_modes(2.0, EA=sec.EA, EIy=sec.EI, EIz=sec.EI, GJ=sec.GJ, rhoA=sec.rhoA,
                      rhoJ=sec.rhoJ, modes={"bend_y": 1, "bend_z": 1}, n_elements=40,
                      rotary_inertia=False)
    body = flexible_body_from_beam("blade", beam)
    Omega = 1.0
    om = np.array([0.0, 0.0, Omega])
    Kg = body.stiffening_matrix(np.zeros(3), np.zeros(3), om)
    soft = np.empty((2, 2))  # ∂h_η/∂η at η̇ = 0: linear in η
    for i in range(2):
        soft[:, i] = body.quadratic_velocity(np.eye(3), om, np.eye(2)[i], np.zeros(2))[6:]
    z, y = body.mode_index("bend_z1"), body.mode_index("bend_y1")
    assert Kg[z, z] / Omega**2 == pytest.approx(1.193, abs=2e-3)
    assert (Kg[y, y] + soft[y, y]) / Omega**2 == pytest.approx(0.193, abs=3e-3)
    assert soft[z, z] == pytest.approx(0.0, abs=1e-12)


# --------------------------------------------------------------------------------------------
# Conservation: a free-floating flexible body
# --------------------------------------------------------------------------------------------
def test_free_floating_body_conserves_energy_and_angular_momentum():
    """No gravity, no damping: T + V and H = Σ m r_k × ṙ_k + A J_k ω_k stay constant over 10 s
    (relative drift < 1e-7), integrated with scipy's DOP853 from M_b ẇ = −h_b − K_e η."""
    rng = np.random.default_rng(7)
    ne = 3
    body = random_body(rng, 6, ne)
    inv = body.packed
    Mb = np.empty((6 + ne, 6 + ne))
    hb = np.empty(6 + ne)
    f = np.empty(6 + ne)
    qd = np.empty(4)

    def rhs(t, y):
        qu, eta, w = y[3:7], y[7:7 + ne], y[7 + ne:]
        A = quat_matrix(qu[0], qu[1], qu[2], qu[3])
        flexible_body_terms(inv, ne, A, w[3:6], eta, w[6:], Mb, hb, WORK)
        f[:] = 0.0
        add_elastic_force(inv, ne, eta, w[6:], f)
        quat_derivative(qu, w[3:6], qd)
        return np.concatenate([w[:3], qd, w[6:], np.linalg.solve(Mb, f - hb)])

    qu0 = rng.normal(size=4)
    y0 = np.concatenate([rng.normal(size=3), qu0 / np.linalg.norm(qu0),
                         rng.normal(size=ne) * 0.3, rng.normal(size=3), rng.normal(size=3),
                         rng.normal(size=ne)])
    sol = solve_ivp(rhs, (0.0, 10.0), y0, method="DOP853", rtol=1e-12, atol=1e-12,
                    t_eval=np.linspace(0.0, 10.0, 101))
    assert sol.success

    def invariants(y):
        R, qu, eta, w = y[:3], y[3:7], y[7:7 + ne], y[7 + ne:]
        A = quat_matrix(qu[0], qu[1], qu[2], qu[3])
        energy = (0.5 * w @ reference_mass_matrix(body, A, eta) @ w
                  + 0.5 * eta @ body.stiffness @ eta)
        Ls, Gs = reference_node_jacobians(body.positions, body.phi, body.psi, A, eta)
        H = np.zeros(3)
        for k in range(body.n_nodes):
            r = R + A @ (body.positions[k] + body.phi[k] @ eta)
            H += body.masses[k] * np.cross(r, Ls[k] @ w) + A @ body.inertias[k] @ (Gs[k] @ w)
        return energy, H

    e0, H0 = invariants(sol.y[:, 0])
    drift_e = max(abs(invariants(y)[0] - e0) for y in sol.y.T) / abs(e0)
    drift_h = max(np.linalg.norm(invariants(y)[1] - H0) for y in sol.y.T) / np.linalg.norm(H0)
    # the body deforms and tumbles (the test is not trivially rigid)
    assert np.ptp(sol.y[7:7 + ne], axis=1).min() > 0.1
    assert drift_e < 1e-7
    assert drift_h < 1e-7


# --------------------------------------------------------------------------------------------
# Node count: kernels cost the same for 10 and 1000 nodes (timing reported, not asserted)
# --------------------------------------------------------------------------------------------
def test_large_body_matches_reference(rng):
    body = random_body(rng, 1000, 3)
    A, om, eta, etad = random_state(rng, 3)
    Mb = np.empty((9, 9))
    hb = np.empty(9)
    flexible_body_terms(body.packed, 3, A, om, eta, etad, Mb, hb, WORK)
    assert body.packed.size == invariant_layout(3)["size"][0]  # no node-sized storage
    assert rel_err(Mb, reference_mass_matrix(body, A, eta)) < RTOL
    assert rel_err(hb, reference_quadratic_velocity(body, A, om, eta, etad)) < RTOL


# --------------------------------------------------------------------------------------------
# Bad input: each a ModelError naming the body and the rule
# --------------------------------------------------------------------------------------------
def _good(rng, n=5, ne=3):
    nodes = random_nodes(rng, n, ne)
    nodes["stiffness"] = np.diag([1.0, 4.0, 9.0])
    nodes["stiffening"] = False
    return nodes


@pytest.mark.parametrize("key, value, message", [
    ("phi", np.zeros((5, 2, 3)),
     r"phi must have shape \(N, 3, ne\) = \(5, 3, 3\), got \(5, 2, 3\)"),
    ("psi", np.zeros((5, 3, 2)), r"psi must have shape \(N, 3, ne\) = \(5, 3, 3\)"),
    ("positions", np.zeros((4, 3)), r"positions must have shape \(N, 3\) = \(5, 3\)"),
    ("inertias", np.zeros((5, 2, 2)), r"inertias must have shape \(N, 3, 3\)"),
    ("masses", np.ones((5, 1)), r"masses must have shape \(N,\)"),
    ("stiffness", np.ones((3, 2)), r"stiffness must be a square \(ne, ne\)"),
])
def test_wrong_shapes(rng, key, value, message):
    kw = _good(rng)
    kw[key] = value
    with pytest.raises(ModelError, match=r"flexible body 'blade': " + message):
        flexible_body("blade", **kw)


def test_bad_values(rng):
    kw = _good(rng)
    kw["masses"][2] = -1.0
    with pytest.raises(ModelError, match="'blade': node 2 has negative mass"):
        flexible_body("blade", **kw)

    kw = _good(rng)
    kw["phi"][:, :, 1] = 0.0
    kw["psi"][:, :, 1] = 0.0
    with pytest.raises(ModelError, match=r"'blade': mode 1 \('mode2'\) has modal mass .* = 0"):
        flexible_body("blade", **kw)

    kw = _good(rng)
    kw["masses"][:] = 0.0
    with pytest.raises(ModelError, match="'blade': total mass must be > 0"):
        flexible_body("blade", **kw)

    kw = _good(rng)
    kw["phi"][:, :, 2] = 2.0 * kw["phi"][:, :, 0]
    kw["psi"][:, :, 2] = 2.0 * kw["psi"][:, :, 0]
    with pytest.raises(ModelError, match="'blade': modal mass Me is singular"):
        flexible_body("blade", **kw)

    kw = _good(rng)
    kw["stiffness"] = np.array([[1.0, 0.5, 0.0], [0.4, 2.0, 0.0], [0.0, 0.0, 3.0]])
    with pytest.raises(ModelError, match=r"'blade': stiffness must be symmetric; \[0, 1\]"):
        flexible_body("blade", **kw)

    kw = _good(rng)
    kw["stiffness"] = np.diag([1.0, -2.0, 3.0])
    with pytest.raises(ModelError, match="'blade': stiffness must be positive semi-definite"):
        flexible_body("blade", **kw)

    kw = _good(rng)
    kw["phi"][3, 1, 0] = np.nan
    with pytest.raises(ModelError, match=r"'blade': phi must be finite .* index \(3, 1, 0\)"):
        flexible_body("blade", **kw)

    kw = _good(rng)
    kw["inertias"][1] = np.diag([1.0, -1.0, 1.0])
    with pytest.raises(ModelError, match="'blade': inertia of node 1 must be positive semi"):
        flexible_body("blade", **kw)

    kw = _good(rng)
    with pytest.raises(ModelError, match="'blade': duplicate mode names"):
        flexible_body("blade", mode_names=["a", "b", "a"], **kw)
    with pytest.raises(ModelError, match="'blade': give at most one"):
        flexible_body("blade", damping_ratios=[0.1] * 3, rayleigh=(0.1, 0.0), **kw)
    with pytest.raises(ModelError, match="'blade': damping_ratios need orthogonal modes"):
        flexible_body("blade", damping_ratios=[0.1] * 3, **kw)  # random Φ: Me not diagonal

    kw = _good(rng)
    kw["stiffening"] = True  # random node positions: not a beam along x
    with pytest.raises(ModelError, match="'blade': geometric stiffening from the nodes needs"):
        flexible_body("blade", **kw)

    kw = _good(rng)
    kw["masses"] = ["heavy"] * 5
    with pytest.raises(ModelError, match="'blade': masses must be numeric"):
        flexible_body("blade", **kw)

    body = random_body(rng, 5, 3)
    with pytest.raises(ModelError, match=r"'blade': eta must have shape \(3,\)"):
        body.mass_matrix(np.eye(3), np.zeros(2))
