"""The numba kernels of the dense path (M assembled and factored) against the plain-numpy
reference path and against Lagrange's equations; the articulated-body path has its own tests
(tests/test_aba.py), so the trees here compile with ``solver="dense"`` at any size."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import christoffel_velocity_terms, random_state, random_tree

from mbs.core.entry import evaluate
from mbs.core.reference import reference_terms


def _rel(a, b, scale=0.0):
    """Max difference relative to the larger of max|b| and a natural ``scale``."""
    return np.abs(a - b).max() / max(np.abs(b).max(), scale, 1e-300)


@pytest.mark.parametrize("seed", range(12))
def test_kernels_equal_reference_on_random_trees(seed):
    rng = np.random.default_rng(seed)
    n_bodies = 1 + seed  # 1 … 12 bodies
    model = random_tree(rng, n_bodies)
    cm = model.compile(solver="dense")
    ws = cm.new_workspace()
    for _ in range(3):
        q, v = random_state(rng, cm)
        evaluate(cm, ws, 0.0, q, v, terms_only=True)
        M, B, S = reference_terms(model, q, v)
        assert _rel(ws.M, M) < 1e-12
        # B is quadratic in v: measured against |M|·|v|² (B vanishes for a single hinge)
        assert _rel(ws.B, B, np.abs(M).max() * np.abs(v).max() ** 2) < 1e-12
        assert _rel(ws.S, S) < 1e-12


@pytest.mark.parametrize("seed", range(4))
def test_velocity_terms_follow_lagrange(seed):
    """For joints with q̇ = v (no quaternions), B must equal the Christoffel form
    B_i = Σ_jk (∂M_ij/∂q_k − ½ ∂M_jk/∂q_i) q̇_j q̇_k, with ∂M/∂q by central differences of M
    alone — an independent check of the velocity-product accelerations γ."""
    rng = np.random.default_rng(100 + seed)
    model = random_tree(rng, 5, joints=("fixed", "revolute", "prismatic"), forces=False)
    cm = model.compile(solver="dense")
    ws = cm.new_workspace()
    q, v = random_state(rng, cm)
    B_lagrange = christoffel_velocity_terms(cm, q, v)
    evaluate(cm, ws, 0.0, q, v, terms_only=True)
    # central differences: O(h²) ≈ 1e-12 plus round-off/h ≈ 1e-10, against |M|·|v|²
    assert _rel(ws.B, B_lagrange, np.abs(ws.M).max() * np.abs(v).max() ** 2) < 1e-7
    assert np.abs(B_lagrange).max() > 0 or np.abs(ws.B).max() < 1e-14


def test_mass_matrix_symmetric_positive_definite(rng):
    model = random_tree(rng, 8)
    cm = model.compile(solver="dense")
    ws = cm.new_workspace()
    q, v = random_state(rng, cm)
    evaluate(cm, ws, 0.0, q, v, terms_only=True)
    assert np.abs(ws.M - ws.M.T).max() == 0.0
    assert np.linalg.eigvalsh(ws.M)[0] > 0


def _with_composite(cm, flags):
    """The compiled model with other ``composite`` flags (same kernels, same types)."""
    import copy

    other = copy.copy(cm)
    other.arrays = cm.arrays._replace(composite=np.asarray(flags, dtype=np.int64))
    other._kernels = {}
    return other


@pytest.mark.parametrize("n_bodies, seed", [(16, 0), (24, 1), (12, 2)])
def test_composite_inertia_mass_matrix_equals_reference(n_bodies, seed):
    """The composite-rigid-body path (whole trees gathered: flags 2 at the roots, 1 below)
    against the numpy reference and against the body-by-body sum (flags 0)."""
    rng = np.random.default_rng(200 + seed)
    model = random_tree(rng, n_bodies)
    cm = model.compile(solver="dense")
    a = cm.arrays
    gathered = _with_composite(cm, np.where(a.parent < 0, 2, 1))
    by_body = _with_composite(cm, np.zeros(a.nb))
    q, v = random_state(rng, cm)
    M_ref, B_ref, _ = reference_terms(model, q, v)
    for c in (gathered, by_body):
        ws = c.new_workspace()
        evaluate(c, ws, 0.0, q, v, terms_only=True)
        assert _rel(ws.M, M_ref) < 1e-12
        assert np.abs(ws.M - ws.M.T).max() == 0.0


def _gather_all_legal(a) -> np.ndarray:
    """Composite flags that gather every subtree that may be (no body below its root hangs on
    a node of a flexible parent), the largest first, whatever the cost."""
    nb = a.parent.size
    children = [[c for c in range(nb) if a.parent[c] == b] for b in range(nb)]

    def below(b):
        out = []
        for c in children[b]:
            out += [c] + below(c)
        return out

    flags = np.zeros(nb, dtype=np.int64)
    todo = [b for b in range(nb) if a.parent[b] < 0]
    while todo:
        r = todo.pop()
        if all(a.parent_node[c] < 0 for c in below(r)):
            flags[below(r)] = 1
            flags[r] = 2
        else:
            todo += children[r]
    return flags


@pytest.mark.parametrize("seed", range(8))
def test_composite_inertia_of_random_flexible_trees_equals_body_by_body_sum(seed):
    """Random trees of rigid and flexible bodies on every joint type (test_condensed_solve),
    every subtree gathered that may be: most have gathered flexible bodies, with joint columns
    and modes of their own, under rigid or flexible parents. M equals the body-by-body sum."""
    from test_condensed_solve import random_flexible_tree

    rng = np.random.default_rng(300 + seed)
    cm = random_flexible_tree(rng, 3 + seed).compile(solver="dense")
    flags = _gather_all_legal(cm.arrays)
    gathered = _with_composite(cm, flags)
    by_body = _with_composite(cm, np.zeros_like(flags))
    q, v = random_state(rng, cm)
    Ms = []
    for c in (gathered, by_body):
        ws = c.new_workspace()
        evaluate(c, ws, 0.2, q, v, terms_only=True)
        Ms.append(ws.M.copy())
    assert _rel(Ms[0], Ms[1]) < 1e-12
    assert np.abs(Ms[0] - Ms[0].T).max() == 0.0


def test_composite_inertia_with_flexible_bodies_equals_body_by_body_sum():
    """The turbine gathers the gondola's subtree (shaft frames, hub, three flexible blades)
    and sums the tower and ground bodies one by one (a child hangs on the tower's top node):
    M, and the accelerations, equal those of the body-by-body sum over every body."""
    from mbs.models import wind_turbine as wt

    cm = wt.compiled({}, "earthquake")
    flags = cm.arrays.composite
    assert flags[cm.body_index("gondola")] == 2 and flags[cm.body_index("blade1")] == 1
    assert flags[cm.body_index("tower")] == 0
    by_body = _with_composite(cm, np.zeros_like(flags))
    rng = np.random.default_rng(7)
    q = cm.q0 + 0.05 * rng.normal(size=cm.q0.size)
    v = rng.normal(size=cm.v0.size)
    out = []
    for c in (cm, by_body):
        ws = c.new_workspace()
        evaluate(c, ws, 0.3, q, v, terms_only=True)
        M = ws.M.copy()
        evaluate(c, ws, 0.3, q, v)
        out.append((M, ws.qdd.copy()))
    assert _rel(out[0][0], out[1][0]) < 1e-12
    assert _rel(out[0][1], out[1][1]) < 1e-10
