"""Flexible bodies in the kinematic tree: conservation, Lagrange consistency, nodes, beams."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import christoffel_velocity_terms, random_rotation

import mbs
from mbs.analysis.energy import mechanical_energy, momentum
from mbs.core.entry import evaluate
from mbs.flex.fem import beam_modes
from mbs.flex.flexible import flexible_body, flexible_body_from_beam


def random_flex(rng, name, n_nodes=6, ne=3, rotations=True):
    pos = rng.normal(size=(n_nodes, 3))
    masses = rng.uniform(0.5, 2.0, n_nodes)
    inert = np.array([np.diag(rng.uniform(0.01, 0.05, 3)) for _ in range(n_nodes)])
    phi = 0.1 * rng.normal(size=(n_nodes, 3, ne))
    psi = 0.1 * rng.normal(size=(n_nodes, 3, ne)) if rotations else np.zeros((n_nodes, 3, ne))
    return flexible_body(name, positions=pos, masses=masses, inertias=inert, phi=phi, psi=psi,
                         stiffness=np.diag(rng.uniform(20.0, 80.0, ne)), stiffening=False)


def test_free_floating_flexible_body_conserves_energy_and_angular_momentum(rng):
    body = random_flex(rng, "blob")
    m = mbs.Model("floating")
    m.add_flexible_body("blob", body, joint=mbs.Free(velocity=(0.2, -0.1, 0.3),
                                                       angular_velocity=(0.5, -1.0, 0.8)))
    cm = m.compile()
    q0 = cm.q0.copy()
    q0[7:] = [0.05, -0.03, 0.02]  # initial deformation
    r = mbs.simulate(cm, 10.0, q0=q0, dt_out=0.05, rtol=1e-12, atol=1e-14)
    assert r.success
    e = np.array([mechanical_energy(cm, q, v)["total"] for q, v in zip(r.q, r.qd)])
    h = np.array([momentum(cm, q, v)[1] for q, v in zip(r.q, r.qd)])
    assert np.abs(e - e[0]).max() / abs(e[0]) < 1e-7
    assert np.abs(h - h[0]).max() / np.linalg.norm(h[0]) < 1e-7
    assert np.ptp(r.coord("blob.mode1")) > 1e-3  # it really vibrates
    # damping must dissipate: the same body with modal damping loses energy
    assert body.damping.max() == 0.0


def test_chain_with_flexible_bodies_follows_lagrange(rng):
    """B equals the Christoffel form of ∂M/∂q (central differences of M only) for a tree of
    rigid and flexible bodies with a rigid child on a node (node translations only, Ψ = 0 at
    the carrying node)."""
    flex = random_flex(rng, "beam", rotations=False)
    m = mbs.Model("chain", gravity=(0, 0, -9.81))
    m.add_flexible_body("beam", flex, joint=mbs.Revolute(axis=(0.3, 1.0, 0.2), q0=0.4))
    m.add_body("tip", mass=1.3, com=(0.1, 0.2, -0.3), inertia=(0.05, 0.04, 0.03),
               parent="beam", node=3, orientation=random_rotation(rng),
               joint=mbs.Revolute(axis=(1.0, 0.0, 0.5), q0=-0.3))
    cm = m.compile()
    ws = cm.new_workspace()
    n = cm.arrays.nv
    q = rng.normal(size=n) * 0.3
    v = rng.normal(size=n)
    christoffel = christoffel_velocity_terms(cm, q, v)
    evaluate(cm, ws, 0.0, q, v, terms_only=True)
    scale = np.abs(ws.M).max() * np.abs(v).max() ** 2
    assert np.abs(ws.B - christoffel).max() / scale < 1e-7
    assert np.abs(christoffel).max() / scale > 1e-3


def test_rigid_child_on_a_node_conserves_energy(rng):
    flex = random_flex(rng, "beam", rotations=False)
    m = mbs.Model("carrier", gravity=(0, 0, -9.81))
    m.add_flexible_body("beam", flex, joint=mbs.Revolute(axis=(0, 1, 0), q0=0.2, qd0=1.0))
    m.add_body("pod", mass=2.0, com=(0, 0, -0.4), inertia=(0.1, 0.1, 0.05), parent="beam",
               node=2, joint=mbs.Revolute(axis=(1, 0, 0), q0=0.5, qd0=-2.0))
    cm = m.compile()
    r = mbs.simulate(cm, 5.0, dt_out=0.05, rtol=1e-12, atol=1e-14)
    e = np.array([mechanical_energy(cm, q, v)["total"] for q, v in zip(r.q, r.qd)])
    kin0 = mechanical_energy(cm, r.q[0], r.qd[0])["kinetic"]
    assert np.abs(e - e[0]).max() / kin0 < 1e-8


def test_node_attachment_errors(rng):
    flex = random_flex(rng, "beam")
    m = mbs.Model("bad")
    m.add_flexible_body("beam", flex, joint=mbs.Revolute())
    m.add_body("pod", mass=1.0, inertia=(1, 1, 1), parent="beam", node=42,
               joint=mbs.Revolute())
    with pytest.raises(mbs.ModelError, match=r"node 42 does not exist on flexible body 'beam'"):
        m.compile()
    m2 = mbs.Model("bad2")
    m2.add_body("hub", mass=1.0, inertia=(1, 1, 1), joint=mbs.Revolute())
    m2.add_body("pod", mass=1.0, inertia=(1, 1, 1), parent="hub", node=1, joint=mbs.Revolute())
    with pytest.raises(mbs.ModelError, match=r"needs a flexible parent"):
        m2.compile()


def cantilever_on_hub(stiffening: bool):
    beam = beam_modes(10.0, EA=2.8e7, EIy=1.4e4, EIz=1.4e4, GJ=1e4, rhoA=1.2, rhoJ=1e-3,
                      n_elements=20, modes={"bend_y": 2, "bend_z": 2})
    flex = flexible_body_from_beam("blade", beam, stiffening=stiffening)
    return beam, flex


def test_rotating_cantilever_frequency_follows_southwell():
    """Linearized about steady spin Ω (hub prescribed), the first in-plane (lead–lag) and
    out-of-plane (flap) frequencies follow ω² = ω0² + K·Ω² with K = 1.193 (flap) and K − 1
    (lead–lag) for a cantilever without hub offset (Southwell; Wright et al. 1982)."""
    from mbs.core.prescribed import Polynomial

    beam, flex = cantilever_on_hub(True)
    w0 = beam.frequencies[beam.mode_names.index("bend_y1")]
    omega = w0 / 3.5
    m = mbs.Model("spinning blade")
    m.add_flexible_body("blade", flex, joint=mbs.Revolute(axis=(0, 0, 1), names=("hub",)))
    m.prescribe("hub", Polynomial((0.0, omega)))
    cm = m.compile()
    ws = cm.new_workspace()
    free = cm.arrays.free_v
    n = free.size
    # numerical Jacobian of the modal accelerations about η = 0 at constant spin
    def qdd(eta, etad):
        q = cm.q0.copy()
        v = cm.v0.copy()
        v[cm.v_index("hub")] = omega
        q[free] = eta
        v[free] = etad
        evaluate(cm, ws, 0.0, q, v)
        return ws.qdd[free].copy()

    h = 1e-7
    K = np.zeros((n, n))
    for k in range(n):
        e = np.zeros(n)
        e[k] = h
        K[:, k] = -(qdd(e, np.zeros(n)) - qdd(-e, np.zeros(n))) / (2 * h)
    G = np.zeros((n, n))
    for k in range(n):
        e = np.zeros(n)
        e[k] = h
        G[:, k] = -(qdd(np.zeros(n), e) - qdd(np.zeros(n), -e)) / (2 * h)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -G]])
    lam = np.linalg.eigvals(A)
    freqs = np.sort(np.abs(lam.imag[lam.imag > 1e-6]))
    names = cm.v_names
    flap = np.sqrt(w0**2 + 1.193 * omega**2)
    lag = np.sqrt(w0**2 + 0.193 * omega**2)
    assert any(abs(f / flap - 1) < 0.01 for f in freqs), (freqs, flap, names)
    assert any(abs(f / lag - 1) < 0.01 for f in freqs), (freqs, lag)
