"""The articulated-body algorithm (mbs.core.kernels_aba) against the dense path, its numpy
reference (mbs.core.reference_aba) and Pinocchio's ``aba``; the solver's selection."""

from __future__ import annotations

import numba
import numpy as np
import pytest
from conftest import random_rotation, random_state, random_tree

import mbs
from mbs.base.codes import NON_FINITE, SINGULAR_MASS
from mbs.base.errors import ModelError
from mbs.core.compiled import ABA_MIN_NV
from mbs.core.entry import evaluate
from mbs.core.prescribed import Polynomial
from mbs.core.reference_aba import reference_aba


def _rel(a, b):
    """Max difference relative to max |b|."""
    return np.abs(a - b).max() / max(np.abs(b).max(), 1e-300)


def _prescribe_some(rng, model):
    """Prescribe about a third of the scalar joint coordinates with random cubic laws."""
    cm = model.compile()
    scalar = [cm.q_names[i] for i in cm.arrays.scal_q]
    for name in scalar:
        if rng.random() < 0.35:
            model.prescribe(name, Polynomial(tuple(rng.normal(size=4))))


@pytest.mark.parametrize("seed", range(12))
def test_aba_equals_dense_path_and_reference_on_random_trees(seed):
    """Trees of 1–12 bodies, every joint type, random axes, offsets, marker orientations, full
    inertias, armature, spring–dampers, coordinate springs and forces, some coordinates
    prescribed: q̈ and the reactions of the ABA equal those of the dense path (M_FF factored)
    and of the numpy ABA to 1e-12."""
    rng = np.random.default_rng(300 + seed)
    model = random_tree(rng, 1 + seed, armature=True)
    _prescribe_some(rng, model)
    dense = model.compile(solver="dense")
    aba = model.compile(solver="aba")
    assert dense.arrays.tree_solver is None and aba.arrays.tree_solver == 1
    wd, wa = dense.new_workspace(), aba.new_workspace()
    for t in (0.0, 0.7):
        q, v = random_state(rng, dense)
        assert evaluate(dense, wd, t, q, v) == 0
        assert evaluate(aba, wa, t, q, v) == 0
        assert _rel(wa.qdd, wd.qdd) < 1e-12
        qdd_ref, reaction_ref = reference_aba(model, wa.q, wa.v, wa.qdd[aba.arrays.presc_v])
        assert _rel(wa.qdd, qdd_ref) < 1e-12
        if aba.arrays.presc_v.size:
            assert _rel(wa.reaction, wd.reaction) < 1e-12
            assert _rel(wa.reaction, reaction_ref) < 1e-12


@numba.njit(mbs.USER_FORCE_SIGNATURE)
def _coupling_torque(t, q, qd, Q):
    """A generalized force on the first two velocity coordinates [N·m or N]."""
    Q[0] += 2.0 * np.sin(q[0]) - 0.3 * qd[1] + t
    Q[1] += 0.5 * np.cos(3.0 * q[0])


def test_aba_adds_user_generalized_forces_as_the_dense_path():
    rng = np.random.default_rng(17)
    model = random_tree(rng, 7, joints=("revolute", "prismatic"), armature=True)
    model.add_user_force(_coupling_torque)
    _prescribe_some(rng, model)
    dense = model.compile(solver="dense")
    aba = model.compile(solver="aba")
    wd, wa = dense.new_workspace(), aba.new_workspace()
    q, v = random_state(rng, dense)
    evaluate(dense, wd, 0.4, q, v)
    evaluate(aba, wa, 0.4, q, v)
    tau = np.zeros(aba.arrays.nv)
    _coupling_torque(0.4, wa.q, wa.v, tau)
    qdd_ref, reaction_ref = reference_aba(model, wa.q, wa.v, wa.qdd[aba.arrays.presc_v], tau)
    assert np.abs(tau).max() > 0.1
    assert _rel(wa.qdd, wd.qdd) < 1e-12 and _rel(wa.qdd, qdd_ref) < 1e-12
    if aba.arrays.presc_v.size:
        assert _rel(wa.reaction, wd.reaction) < 1e-12
        assert _rel(wa.reaction, reaction_ref) < 1e-12


def test_aba_status_codes_are_those_of_the_dense_path():
    """A state with a NaN is NON_FINITE; a massless leaf on a hinge (its pivot D = 0: the
    arrays changed after the compile-time check) is SINGULAR_MASS, on both paths."""
    model = mbs.Model("two", gravity=(0, 0, -9.81))
    model.add_body("a", mass=1.0, com=(0.5, 0, 0), inertia=np.eye(3) * 0.1,
                   joint=mbs.Revolute(axis=(0, 1, 0)))
    model.add_body("b", mass=1.0, com=(0.5, 0, 0), inertia=np.eye(3) * 0.1, parent="a",
                   at=(1, 0, 0), joint=mbs.Revolute(axis=(0, 1, 0)))
    for solver in ("dense", "aba"):
        cm = model.compile(solver=solver)
        ws = cm.new_workspace()
        assert evaluate(cm, ws, 0.0, np.array([np.nan, 0.0]), np.zeros(2)) == NON_FINITE
        mass, inertia = np.array([1.0, 0.0]), np.array([np.eye(3) * 0.1, np.zeros((3, 3))])
        for a in (mass, inertia):
            a.flags.writeable = False  # read-only as compiled arrays are: the same kernels
        cm.arrays = cm.arrays._replace(mass=mass, inertia_o=inertia)
        cm._kernels = {}
        assert evaluate(cm, ws, 0.0, np.array([0.3, 0.2]), np.zeros(2)) == SINGULAR_MASS


def test_solver_selection():
    """auto: the ABA for a rigid model of at least ABA_MIN_NV coordinates, dense below it and
    for any model with a flexible body; a flexible model refuses "aba"; a bad value is named."""
    rng = np.random.default_rng(5)
    small = random_tree(rng, 2, joints=("revolute",))
    assert small.compile().arrays.tree_solver is None
    assert small.compile(solver="aba").arrays.tree_solver == 1
    chain = mbs.Model("chain")
    parent = "world"
    for k in range(ABA_MIN_NV):
        chain.add_body(f"l{k}", mass=1.0, com=(0.5, 0, 0), inertia=np.eye(3) * 0.1,
                       parent=parent, at=(1.0, 0, 0), joint=mbs.Revolute(axis=(0, 0, 1)))
        parent = f"l{k}"
    assert chain.compile().arrays.tree_solver == 1
    assert chain.compile(solver="dense").arrays.tree_solver is None
    with pytest.raises(ModelError, match=r"solver must be one of \['auto', 'dense', 'aba', "
                                         r"'condensed', 'tree'\], got 'fast'"):
        chain.compile(solver="fast")
    from mbs.models import wind_turbine as wt

    turbine = wt.build()
    cm = turbine.compile()
    assert cm.arrays.tree_solver is None
    # the blades carry nothing: their modes are condensed; the tower carries the gondola
    assert [cm.body_names[b] for b in cm.arrays.cd_body] == ["blade1", "blade2", "blade3"]
    assert turbine.compile(solver="dense").arrays.cd_body.size == 0
    with pytest.raises(ModelError, match="solver='aba' takes rigid bodies only"):
        turbine.compile(solver="aba")


def _pinocchio_chain(rng, n):
    """The same random chain of revolute and prismatic joints (random axes, offsets, marker
    orientations, inertias) in mbs and in Pinocchio."""
    import pinocchio as pin

    model = mbs.Model(f"chain{n}", gravity=tuple(rng.normal(size=3) * 5.0))
    pm = pin.Model()
    pm.gravity = pin.Motion(np.array(model.gravity), np.zeros(3))
    parent, pid = "world", 0
    for k in range(n):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        at = rng.normal(size=3)
        rot = random_rotation(rng)
        mass = rng.uniform(0.5, 3.0)
        com = rng.normal(size=3) * 0.5
        q_, r_ = np.linalg.qr(rng.normal(size=(3, 3)))
        inertia = q_ @ np.diag(rng.uniform(0.1, 0.2, 3)) @ q_.T
        revolute = rng.random() < 0.7
        joint = mbs.Revolute(axis=tuple(axis)) if revolute else mbs.Prismatic(axis=tuple(axis))
        model.add_body(f"l{k}", mass=mass, com=tuple(com), inertia=inertia, parent=parent,
                       joint=joint, at=tuple(at), orientation=rot)
        pj = (pin.JointModelRevoluteUnaligned(*axis) if revolute
              else pin.JointModelPrismaticUnaligned(*axis))
        pid = pm.addJoint(pid, pj, pin.SE3(rot, at), f"j{k}")
        pm.appendBodyToJoint(pid, pin.Inertia(mass, com, inertia), pin.SE3.Identity())
        parent = f"l{k}"
    return model, pm


@pytest.mark.parametrize("n", [1, 3, 8, 20])
def test_aba_equals_pinocchio_on_random_chains(n):
    pin = pytest.importorskip("pinocchio")
    rng = np.random.default_rng(40 + n)
    model, pm = _pinocchio_chain(rng, n)
    cm = model.compile(solver="aba")
    ws = cm.new_workspace()
    for _ in range(3):
        q, v = rng.normal(size=n), rng.normal(size=n)
        tau = rng.normal(size=n)
        expected = pin.aba(pm, pm.createData(), q, v, tau)
        evaluate(cm, ws, 0.0, q, v)
        passive = ws.qdd.copy()
        assert _rel(passive, pin.aba(pm, pm.createData(), q, v, np.zeros(n))) < 1e-12
        qdd_tau, _ = reference_aba(model, q, v, (), tau)
        assert _rel(qdd_tau, expected) < 1e-12


def _floating_chain(n=6):
    """A free-floating chain of n links (free root, hinges with alternating axes) under
    gravity, no damping: its energy is constant."""
    model = mbs.Model("floating", gravity=(0.0, 0.0, -9.81))
    model.add_body("root", mass=2.0, com=(0.1, 0.0, 0.0), inertia=np.diag([0.2, 0.3, 0.4]),
                   joint=mbs.Free(velocity=(0.3, 0.0, 1.0), angular_velocity=(0.5, -1.0, 2.0)))
    parent = "root"
    for k in range(n - 1):
        axis = (0.0, 0.0, 1.0) if k % 2 else (0.0, 1.0, 0.0)
        model.add_body(f"l{k}", mass=1.0, com=(0.25, 0.02, 0.0),
                       inertia=np.diag([0.01, 0.02, 0.02]), parent=parent, at=(0.5, 0.0, 0.0),
                       joint=mbs.Revolute(axis=axis, q0=0.3 * (k + 1), qd0=1.0 - 0.2 * k))
        parent = f"l{k}"
    return model


def test_aba_simulation_follows_the_dense_one_and_conserves_energy():
    from mbs.analysis.energy import mechanical_energy

    model = _floating_chain()
    runs = {}
    for solver in ("dense", "aba"):
        cm = model.compile(solver=solver)
        runs[solver] = (cm, mbs.simulate(cm, 1.0, dt_out=0.05, rtol=1e-11, atol=1e-12,
                                         progress=False))
    dense, aba = runs["dense"][1], runs["aba"][1]
    assert _rel(aba.q, dense.q) < 1e-10
    cm = runs["aba"][0]
    energy = [mechanical_energy(cm, aba.q[k], aba.qd[k])["total"] for k in range(len(aba.t))]
    kinetic = mechanical_energy(cm, aba.q[0], aba.qd[0])["kinetic"]
    assert np.ptp(energy) < 1e-8 * kinetic
