"""The condensed dense solve (modes of flexible leaves eliminated first, mbs.core.kernels_solve)
against the plain Cholesky of M_FF (solver="dense") and numpy's solve of Eq. 13 with the
same M, B and S, on random trees of rigid and flexible bodies with prescribed coordinates."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_rotation, random_state

import mbs
from mbs.core.entry import evaluate
from mbs.core.prescribed import Polynomial
from mbs.flex.flexible import flexible_body


def _flex(rng, name: str, ne: int):
    n_nodes = 5
    positions = 0.2 * rng.normal(size=(n_nodes, 3))
    positions[:, 0] = np.cumsum(rng.uniform(0.3, 1.0, n_nodes)) - 0.3  # a beam: stiffening on
    return flexible_body(
        name, positions=positions, masses=rng.uniform(0.5, 2.0, n_nodes),
        inertias=np.array([np.diag(rng.uniform(0.01, 0.05, 3)) for _ in range(n_nodes)]),
        phi=0.1 * rng.normal(size=(n_nodes, 3, ne)), psi=0.1 * rng.normal(size=(n_nodes, 3, ne)),
        stiffness=np.diag(rng.uniform(20.0, 80.0, ne)), rayleigh=(0.1, 1e-3))


def random_flexible_tree(rng, n_bodies: int) -> mbs.Model:
    """Bodies 0 … n−1, each on a random earlier one (or the world): rigid or flexible (1–6
    modes), on revolute, prismatic, free or fixed joints; children of a flexible body hang on
    one of its nodes (revolute or fixed there), so some flexible bodies are leaves and some
    carry others. One scalar joint coordinate and one mode are prescribed when there are."""
    m = mbs.Model("random flexible", gravity=tuple(rng.normal(size=3) * 5.0))
    flexible: dict[str, int] = {}
    scalar, modes = [], []
    for i in range(n_bodies):
        name = f"b{i}"
        parent = "world" if i == 0 or rng.random() < 0.25 else f"b{rng.integers(i)}"
        on_node = parent in flexible
        kinds = ["revolute", "fixed"] if on_node else ["revolute", "prismatic", "free", "fixed"]
        kind = str(rng.choice(kinds))
        axis = rng.normal(size=3)
        if kind == "revolute":
            joint = mbs.Revolute(axis=axis, q0=rng.normal(), qd0=rng.normal())
        elif kind == "prismatic":
            joint = mbs.Prismatic(axis=axis, q0=rng.normal())
        elif kind == "free":
            joint = mbs.Free(angular_velocity=tuple(rng.normal(size=3)))
        else:
            joint = mbs.Fixed()
        place = {"parent": parent, "at": tuple(rng.normal(size=3)),
                 "orientation": random_rotation(rng), "joint": joint}
        if on_node:
            place["node"] = int(rng.integers(5))
        if rng.random() < 0.6:
            ne = int(rng.integers(1, 7))
            m.add_flexible_body(name, _flex(rng, name, ne), **place)
            flexible[name] = ne
            modes.append(f"{name}.mode{int(rng.integers(ne)) + 1}")
        else:
            m.add_body(name, mass=rng.uniform(0.5, 3.0), com=tuple(0.3 * rng.normal(size=3)),
                       inertia=tuple(rng.uniform(0.1, 0.2, 3)), **place)
        if kind in ("revolute", "prismatic"):
            scalar.append(f"{name}.{'angle' if kind == 'revolute' else 's'}")
    if len(scalar) > 1:
        m.prescribe(str(rng.choice(scalar)), Polynomial((0.1, 0.4, -0.3)))
    if len(modes) > 1 and rng.random() < 0.5:
        m.prescribe(modes[0], Polynomial((0.0, 0.01, 0.02)))
    return m


def _rel(a, b):
    return np.abs(a - b).max() / max(np.abs(b).max(), 1e-300)


def _assert_equal_to_dense_and_numpy(dense, other, rng) -> np.ndarray:
    """At a random state (modes scaled to 0.1): ``other``'s q̈ and reactions equal those of
    ``dense`` (the Cholesky of all of M_FF) and numpy's solve of Eq. 13 with dense's M, B and
    S, to 1e-12 relative. Returns that M."""
    a = dense.arrays
    fv, pv = a.free_v, a.presc_v
    q, v = random_state(rng, dense)
    q[[dense.q_index(n) for n in dense.q_names if ".mode" in n]] *= 0.1
    out = []
    for cm in (dense, other):
        ws = cm.new_workspace()
        assert evaluate(cm, ws, 0.3, q, v) == 0
        out.append((ws.qdd.copy(), ws.reaction.copy(), ws.M.copy(), ws.B.copy(), ws.S.copy()))
    (qd, rd, M, B, S), (qo, ro, *_) = out
    rhs = S[fv] - B[fv] - M[np.ix_(fv, pv)] @ qd[pv]  # Eq. 13
    assert _rel(qo, qd) < 1e-12
    assert _rel(qo[fv], np.linalg.solve(M[np.ix_(fv, fv)], rhs)) < 1e-12
    if pv.size:
        assert _rel(ro, rd) < 1e-12
    return M


@pytest.mark.parametrize("seed", range(12))
def test_condensed_solve_equals_the_full_factorization_and_numpy(seed):
    rng = np.random.default_rng(100 + seed)
    model = random_flexible_tree(rng, 1 + seed)
    dense = model.compile(solver="dense")
    condensed = model.compile(solver="auto")
    a = condensed.arrays
    assert dense.arrays.cd_body.size == 0
    leaves = [b for b in range(a.nb) if a.body_ne[b] > 0 and b not in a.parent
              and not set(range(a.body_ev[b], a.body_ev[b] + a.body_ne[b])) & set(a.presc_v)]
    assert list(a.cd_body) == leaves  # every flexible leaf with free modes, and only those
    for _ in range(3):
        _assert_equal_to_dense_and_numpy(dense, condensed, rng)


def test_condensed_flexible_body_conserves_energy():
    """A free-floating body of 12 modes, condensed, keeps its energy through a run."""
    from mbs.analysis.energy import mechanical_energy

    rng = np.random.default_rng(5)
    m = mbs.Model("floating")
    body = flexible_body(
        "blob", positions=rng.normal(size=(8, 3)), masses=rng.uniform(0.5, 2.0, 8),
        inertias=np.tile(np.eye(3) * 0.02, (8, 1, 1)), phi=0.1 * rng.normal(size=(8, 3, 12)),
        psi=0.1 * rng.normal(size=(8, 3, 12)), stiffness=np.diag(rng.uniform(50, 100, 12)),
        stiffening=False)
    m.add_flexible_body("blob", body, joint=mbs.Free(angular_velocity=(0.5, -1.0, 0.8)))
    cm = m.compile()
    assert list(cm.arrays.cd_body) == [0] and cm.arrays.red_v.size == 6
    q0 = cm.q0.copy()
    q0[7:] = 0.02 * rng.normal(size=12)
    r = mbs.simulate(cm, 2.0, q0=q0, dt_out=0.05, rtol=1e-11, atol=1e-13, progress=False)
    assert r.success
    e = np.array([mechanical_energy(cm, q, v)["total"] for q, v in zip(r.q, r.qd)])
    assert np.abs(e - e[0]).max() / abs(e[0]) < 1e-7
    assert np.ptp(r.coord("blob.mode1")) > 1e-4


@pytest.mark.parametrize("seed", range(12))
def test_tree_factorization_equals_the_full_factorization_and_numpy(seed):
    """solver="tree": the condensed solve with the rest of M_FF factored along the tree of
    the coordinates (M = Lᵀ·L from the leaves up, no fill-in): q̈ and the reactions of the
    random trees equal the plain Cholesky of all of M_FF and numpy's solve of Eq. 13, and M_FF
    has no entry between two free coordinates of which neither is an ancestor of the other in
    the tree the solve uses."""
    rng = np.random.default_rng(100 + seed)
    model = random_flexible_tree(rng, 1 + seed)
    dense = model.compile(solver="dense")
    tree = model.compile(solver="tree")
    a = tree.arrays
    assert a.red_parent.size == a.red_v.size and (a.red_parent < np.arange(a.red_v.size)).all()
    ancestors = [set() for _ in range(a.red_v.size)]
    for k, p in enumerate(a.red_parent):
        if p >= 0:
            ancestors[k] = ancestors[p] | {p}
    for _ in range(3):
        M = _assert_equal_to_dense_and_numpy(dense, tree, rng)
        for k in range(a.red_v.size):
            for c in range(k):
                if c not in ancestors[k]:
                    assert M[a.red_v[k], a.red_v[c]] == 0.0


def test_auto_factors_along_the_tree_where_that_is_cheaper():
    """solver="auto" factors a hub with 8 flexible spokes of 4 modes along the tree (160
    multiply–adds against the Cholesky's ~6000), and not a chain: the turbine after its blades
    are condensed (the tower's modes, the shaft and the rotor, one path); "condensed" never."""
    from benchmarks.bench_flexible import spokes_model
    from mbs.core.condensed import tree_factor_cost
    from mbs.models import wind_turbine as wt

    spokes = spokes_model(8, 4).compile()
    a = spokes.arrays
    assert a.cd_body.size == 0 and a.red_v.size == 33 and a.red_parent.size == 33
    assert tree_factor_cost(a.red_parent) == 8 * (1 + 3 + 6 + 10)
    turbine = wt.compiled({}, "earthquake")
    assert turbine.arrays.cd_body.size == 3 and turbine.arrays.red_parent.size == 0
    assert spokes_model(8, 4).compile(solver="condensed").arrays.red_parent.size == 0
