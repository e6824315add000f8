"""``simulate_many``: many cases of one model in one numba call give what each case gives when
it runs on its own through ``simulate`` (the same steps, samples, accelerations and
reactions), a failing case fails alone, and its arguments are checked."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_tree

import mbs
from mbs import simulate_many
from mbs.models import rotor_column as rc


def _same(batched, single, q_tol=0.0):
    """The batched case equals the single run: counters, samples, q̈ and reactions."""
    assert (batched.status, batched.nsteps, batched.nfev, batched.nrejected) == (
        single.status, single.nsteps, single.nfev, single.nrejected)
    assert batched.t.shape == single.t.shape
    np.testing.assert_allclose(batched.q, single.q, rtol=0, atol=q_tol)
    np.testing.assert_allclose(batched.qd, single.qd, rtol=0, atol=q_tol)
    np.testing.assert_allclose(batched.qdd, single.qdd, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(batched.reactions, single.reactions, rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("method", ["dop853", "dopri5"])
def test_a_parameter_grid_equals_its_single_runs(method):
    """Four rotors of other drive levels and eccentricities (other numbers in the compiled
    arrays, one structure): one call, each case as its own run."""
    cms = [rc.build(tau=tau, e=e, visuals=False).compile()
           for tau in (1.7, 9.0) for e in (0.002, 0.02)]
    kw = {"method": method, "rtol": 1e-5, "atol": 1e-7, "dt_out": 0.05}
    batched = simulate_many(cms, 6.0, **kw, progress=False)
    for cm, b in zip(cms, batched, strict=True):
        _same(b, mbs.simulate(cm, 6.0, **kw, progress=False))
        assert b.meta["params"] == cm.params
    # the cases differ: another drive level gives another speed
    assert len({round(float(b.coord("q4", 1)[-1]), 6) for b in batched}) == 4


def test_specialised_cases_equal_their_specialised_single_runs():
    """With ``specialise``, the cases of one structure share their generated right-hand side,
    each with its own numbers: each equals its own specialised run."""
    cms = [rc.build(tau=tau, visuals=False).compile() for tau in (2.0, 7.0, 12.0)]
    kw = {"rtol": 1e-5, "atol": 1e-7, "dt_out": 0.05, "specialise": True}
    batched = simulate_many(cms, 6.0, **kw, progress=False)
    for cm, b in zip(cms, batched, strict=True):
        single = mbs.simulate(cm, 6.0, method="dop853", **kw, progress=False)
        assert b.meta["specialised"] and single.meta["specialised"]
        _same(b, single)
    with pytest.raises(mbs.ModelError, match="specialise must be True or False"):
        simulate_many(cms, 1.0, specialise="yes")


def test_initial_states_of_a_random_tree_with_free_joints(rng):
    """An ensemble of initial states of one random tree (free joints: quaternions kept of
    unit norm) equals its single runs."""
    cm = random_tree(rng, 5).compile(solver="dense")
    n = 3
    q0 = np.tile(cm.q0, (n, 1))
    v0 = np.tile(cm.v0, (n, 1)) + rng.normal(scale=0.3, size=(n, cm.arrays.nv))
    batched = simulate_many(cm, 0.5, q0=q0, v0=v0, rtol=1e-8, atol=1e-10, dt_out=0.01,
                            progress=False)
    for k, b in enumerate(batched):
        single = mbs.simulate(cm, 0.5, q0=q0[k], v0=v0[k], method="dop853", rtol=1e-8,
                              atol=1e-10, dt_out=0.01, progress=False)
        _same(b, single)
    assert not np.allclose(batched[0].q[-1], batched[1].q[-1])


def test_an_earthquake_ensemble_keeps_reactions_and_groups_other_shapes():
    """Ground motions of other levels (law parameters) share a call; a tabulated record
    makes another group (other arrays); the base shear of each equals its single run's."""
    def shaken(level, record=False):
        m = rc.build(visuals=False)
        if record:
            t = np.linspace(0.0, 2.0, 201)
            law = mbs.prescribed.Table(t, level * np.sin(3.0 * t))
        else:
            law = mbs.prescribed.HarmonicPulse(level, np.pi, start=0.0, duration=2.0)
        mbs.ground.add_ground_motion(m, x=law)
        return m.compile()

    cms = [shaken(2.0), shaken(6.0), shaken(4.0, record=True)]
    kw = {"rtol": 1e-6, "atol": 1e-8, "dt_out": 0.02}
    batched = simulate_many(cms, 3.0, **kw, progress=False)
    for cm, b in zip(cms, batched, strict=True):
        single = mbs.simulate(cm, 3.0, method="dop853", **kw, progress=False)
        _same(b, single)
        assert np.abs(b.reaction("ground.x")).max() > 0.0


def test_a_failing_case_fails_alone():
    """A stiffer column set vibrating needs more steps than the limit: that case stops with
    status −1 and its samples up to there (those of its single run); the cases beside it
    end."""
    soft = rc.build(visuals=False).compile()
    stiff = rc.build(visuals=False, c1=9.6e10).compile()
    kick = stiff.v0.copy()
    kick[0] = 1.0  # the column's velocity [m/s]
    kw = {"method": "dop853", "dt_out": 0.1}
    limit = 2 * mbs.simulate(soft, 5.0, **kw, progress=False).nsteps
    batched = simulate_many([soft, stiff, soft], 5.0, v0=[None, kick, None], max_steps=limit,
                            dt_out=0.1, progress=False)
    assert [b.status for b in batched] == [0, -1, 0]
    assert "maximum number of steps" in batched[1].message
    _same(batched[1], mbs.simulate(stiff, 5.0, **kw, v0=kick, max_steps=limit,
                                   progress=False))
    assert batched[1].t[-1] < 5.0


def test_a_non_finite_case_does_not_stop_the_others():
    """A case whose initial state is not finite fails at once; the next case runs."""
    cm = rc.build(visuals=False).compile()
    q0 = np.tile(cm.q0, (2, 1))
    v0 = np.tile(cm.v0, (2, 1))
    v0[0, 0] = 1e300
    batched = simulate_many(cm, 1.0, q0=q0, v0=v0, dt_out=0.1, progress=False)
    assert batched[0].status == -1 and "non-finite" in batched[0].message
    assert batched[1].status == 0 and batched[1].t[-1] == pytest.approx(1.0)


@pytest.mark.parametrize("kw, message", [
    ({"method": "rk4"}, "method must be one of"),
    ({"q0": np.zeros((2, 4)), "v0": np.zeros((3, 4))}, "one row per case"),
    ({"rtol": -1.0}, "rtol"),
    ({"dt_out": 0.0}, "dt_out"),
])
def test_arguments_are_checked(kw, message):
    cm = rc.build(visuals=False).compile()
    with pytest.raises(mbs.ModelError, match=message):
        simulate_many(cm, 1.0, **kw)


def test_models_must_be_given():
    with pytest.raises(mbs.ModelError, match="non-empty sequence"):
        simulate_many([], 1.0)
