"""Output samples from the integrators' dense output, the default tolerances, and what a run
compiles: the samples cost no evaluation of the right-hand side, their q̈ and reactions are
fresh evaluations, and the defaults are accurate enough for engineering runs."""

from __future__ import annotations

import numpy as np
import pytest

import mbs
from mbs.app import cli
from mbs.core import entry
from mbs.core.entry import evaluate
from mbs.models import rotor_column as rc
from mbs.solve.simulate import ATOL, RTOL


@pytest.fixture(scope="module")
def rotor():
    return rc.build().compile()


@pytest.fixture(scope="module")
def rotor_on_shaking_base():
    m = rc.build()
    quake = mbs.prescribed.HarmonicPulse(0.2 * 9.81 * np.pi, np.pi, start=0.0, duration=5.0)
    mbs.ground.add_ground_motion(m, x=quake)
    return m.compile()


@pytest.mark.parametrize("method", ["dopri5", "dop853"])
def test_default_tolerances_reach_engineering_accuracy(rotor, method):
    """The run-up's rotor speed at 20 s with the default tolerances, against a tight run."""
    ref = mbs.simulate(rotor, 20.0, dt_out=20.0, rtol=1e-11, atol=1e-13, method="dop853",
                       progress=False)
    run = mbs.simulate(rotor, 20.0, dt_out=0.01, method=method, progress=False)
    assert (run.meta["rtol"], run.meta["atol"]) == (RTOL, ATOL)
    assert abs(run.coord("q4", 1)[-1] - ref.coord("q4", 1)[-1]) < 1e-3


@pytest.mark.parametrize("method, coarse, fine, max_step", [("dopri5", 0.5, 0.005, np.inf),
                                                            ("dop853", 2.0**-10, 2.0**-12,
                                                             2.0**-10)])
def test_evaluations_do_not_grow_with_the_samples(rotor, method, coarse, fine, max_step):
    """The same steps and evaluations for 4x to 100x more samples (one chunk, so that the
    chunk ends fall on the same times, and the same first step); dop853's three extra stages
    of its dense output come once per step with an output, so its counts are compared where
    every step has one (steps of at most 2⁻¹⁰ s, binary fractions as the sample times, so
    that no round-off splits a step), to one step. The shared samples are the same
    interpolant of the same steps."""
    kw = {"method": method, "chunks": 1, "progress": False, "max_step": max_step}
    few = mbs.simulate(rotor, 5.0, dt_out=coarse, **kw)
    many = mbs.simulate(rotor, 5.0, dt_out=fine, **kw)
    assert many.t.size >= 4 * few.t.size - 3
    if method == "dopri5":
        assert (many.nfev, many.nsteps) == (few.nfev, few.nsteps)
    else:  # to one step (12 stages and the 3 of its dense output) in 5120
        assert abs(many.nsteps - few.nsteps) <= 1 and abs(many.nfev - few.nfev) <= 15
    every = round(coarse / fine)
    assert np.abs(many.q[::every] - few.q).max() < 1e-10
    assert np.abs(many.qd[::every] - few.qd).max() < 1e-10
    assert many.meta["sample_evaluations"] == many.t.size


@pytest.mark.parametrize("method", ["dopri5", "dop853"])
def test_steps_do_not_depend_on_the_chunks(rotor_on_shaking_base, method):
    """One chunk, 7 or 1000 (more chunks than the run has steps): the same steps, evaluations
    and samples, bit for bit; a chunk's call ends after the step that passes its last sample,
    and the next goes on from there with the step size, the last stage and the step control's
    memory carried over."""
    runs = [mbs.simulate(rotor_on_shaking_base, 2.0, dt_out=0.002, method=method, chunks=c,
                         progress=False) for c in (1, 7, 1000)]
    for r in runs[1:]:
        assert (r.nsteps, r.nfev, r.nrejected) == (runs[0].nsteps, runs[0].nfev,
                                                   runs[0].nrejected)
        assert np.array_equal(r.q, runs[0].q) and np.array_equal(r.qd, runs[0].qd)
        assert np.array_equal(r.qdd, runs[0].qdd)
    assert runs[0].nsteps < 500  # so that many chunks have no step of their own


def test_samples_hold_the_interpolant_and_fresh_evaluations(rotor_on_shaking_base):
    """q, q̇ of a uniformly accelerated slider are quadratic and linear in t, which the
    4th-order interpolant of dopri5 reproduces exactly; q̈ and the reactions of every sample
    of a moving-base model equal a fresh evaluation at the sample's state."""
    m = mbs.Model("slider")
    m.add_body("slider", mass=2.0, inertia=(0.1, 0.1, 0.1),
               joint=mbs.Prismatic(axis=(1, 0, 0), names=("x",), q0=0.1, qd0=-0.3))
    m.add_coordinate_force("push", "x", (3.0,))
    r = mbs.simulate(m.compile(), 2.0, dt_out=0.0137, progress=False)
    assert np.abs(r.coord("x") - (0.1 - 0.3 * r.t + 0.75 * r.t ** 2)).max() < 1e-10
    assert np.abs(r.coord("x", 1) - (-0.3 + 1.5 * r.t)).max() < 1e-10

    cm = rotor_on_shaking_base
    res = mbs.simulate(cm, 3.0, dt_out=0.05, progress=False)
    ws = cm.new_workspace()
    for k in range(res.t.size):
        assert evaluate(cm, ws, res.t[k], res.q[k], res.qd[k]) == 0
        assert np.abs(ws.qdd - res.qdd[k]).max() < 1e-10 * (1.0 + np.abs(ws.qdd).max())
        assert np.abs(ws.reaction - res.reactions[k]).max() < (
            1e-10 * (1.0 + np.abs(ws.reaction).max()))


def test_accelerations_can_be_left_out(rotor_on_shaking_base):
    """accelerations=False: the same states, q̈ and reactions NaN after the initial sample,
    and no sample evaluated but the initial one."""
    cm = rotor_on_shaking_base
    full = mbs.simulate(cm, 1.0, dt_out=0.01, progress=False)
    bare = mbs.simulate(cm, 1.0, dt_out=0.01, progress=False, accelerations=False)
    assert np.array_equal(full.q, bare.q) and np.array_equal(full.qd, bare.qd)
    assert (full.nfev, bare.meta["sample_evaluations"]) == (bare.nfev, 1)
    assert np.isfinite(bare.qdd[0]).all() and np.isnan(bare.qdd[1:]).all()
    assert np.isnan(bare.reactions[1:]).all() and np.isfinite(full.reactions).all()


def test_rigid_models_carry_no_flexible_marker(rotor):
    """The kernels of a rigid model are compiled without the flexible-body kernels: its
    arrays say so by type (None), a model with a flexible body by an integer."""
    from mbs.fem import beam_modes
    from mbs.flexible import flexible_body_from_beam

    assert rotor.arrays.flexible is None
    beam = beam_modes(2.0, EA=1e7, EIy=1e4, EIz=1e4, GJ=1e3, rhoA=1.0, rhoJ=1e-3,
                      n_elements=4, modes={"bend_y": 1})
    m = mbs.Model("beam")
    m.add_flexible_body("beam", flexible_body_from_beam("beam", beam, damping_ratios=[0.01]))
    assert m.compile().arrays.flexible == 1


def test_compile_notice_is_shown_once(monkeypatch, capsys):
    monkeypatch.setitem(entry._NOTICE, "shown", False)
    entry._compile_notice()
    entry._compile_notice()
    err = capsys.readouterr().err
    assert err == entry.COMPILE_NOTICE + "\n"
    assert "compiling" in err


def test_run_takes_tolerances_method_and_viewer_rate(tmp_path, capsys):
    """mbs run --rtol/--atol/--method reach the simulation (its result's metadata); --help
    states the default tolerances; bad values are usage errors."""
    out = tmp_path / "run"
    code = cli.main(["run", "rotor_column", "--t-end", "0.2", "--rtol", "1e-5", "--atol",
                     "1e-7", "--method", "dop853", "--out", str(out), "--no-plots",
                     "--no-viewer", "--no-progress"])
    assert code == 0
    r = mbs.Result.load(out / "result.npz")
    assert (r.meta["rtol"], r.meta["atol"], r.meta["method"]) == (1e-5, 1e-7, "dop853")
    with pytest.raises(SystemExit):
        cli.main(["run", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert f"else {RTOL:g}" in text and f"else {ATOL:g}" in text and "--fps" in text
    assert cli.main(["run", "rotor_column", "--fps", "0", "--out", str(tmp_path / "x")]) == 2
    assert cli.main(["run", "rotor_column", "--atol", "0", "--out", str(tmp_path / "y")]) == 2


def test_runs_one_after_another_share_a_workspace_and_not_their_numbers(rotor_on_shaking_base):
    """A run takes the workspace the last one gave back; what it computes does not depend on
    the run before it (another initial state, another method), nor on a fresh workspace."""
    cm = rotor_on_shaking_base

    def run(method="dop853", q0=None):
        return mbs.simulate(cm, 2.0, method=method, dt_out=0.05, q0=q0, progress=False)

    first = run()
    ws = cm.borrow_workspace()
    cm.return_workspace(ws)
    other_q0 = cm.q0.copy()
    other_q0[0] = 0.01
    run("rk4", q0=other_q0)
    run("genalpha", q0=other_q0)
    again = run()
    assert cm.borrow_workspace() is ws  # the same arrays served every run
    cm._spare_workspaces.clear()
    fresh = run()  # on a new workspace
    for r in (again, fresh):
        assert np.array_equal(r.q, first.q) and np.array_equal(r.qdd, first.qdd)
        assert np.array_equal(r.reactions, first.reactions)
