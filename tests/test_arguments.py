"""simulate() refuses bad arguments and oversized runs up front, with a ModelError (a
ValueError) naming the argument and the rule."""

from __future__ import annotations

import numpy as np
import pytest

import mbs
from mbs.base.errors import ModelError


def one_body() -> mbs.Model:
    m = mbs.Model("t")
    m.add_body("arm", mass=1.0, inertia=(1, 1, 1),
               joint=mbs.Revolute(axis=(0, 0, 1), q0=0.1, qd0=1.0))
    return m


class _NeverCompiled:
    """A stand-in model whose compile() must not be reached: the arguments are refused first."""

    def compile(self):
        raise AssertionError("simulate() compiled the model before checking its arguments")


def test_model_error_is_a_value_error():
    assert issubclass(ModelError, ValueError)


@pytest.mark.parametrize("chunks, rule", [(0, "must be >= 1, got 0"), (-3, "must be >= 1"),
                                          (2.5, "must be an int"), (True, "must be an int")])
def test_chunks_must_be_a_positive_int(chunks, rule):
    with pytest.raises(ModelError, match=rf"simulate: chunks {rule}"):
        mbs.simulate(_NeverCompiled(), 1.0, chunks=chunks)


def test_one_chunk_fills_the_whole_grid():
    r = mbs.simulate(one_body(), 1.0, dt_out=0.01, chunks=1)
    assert r.success and r.t.size == 101 and r.t[-1] == pytest.approx(1.0)
    assert np.allclose(r.coord("arm.angle"), 0.1 + r.t, atol=1e-9)


@pytest.mark.parametrize("kw, message", [
    ({"rtol": 0.0, "atol": 0.0}, r"atol must be > 0, got 0.0"),
    ({"atol": 0.0}, r"atol must be > 0, got 0.0"),
    ({"atol": -1e-9}, r"atol must be > 0"),
    ({"rtol": -1.0}, r"rtol must be >= 0, got -1.0"),
    ({"rtol": np.nan}, r"rtol must be finite"),
    ({"atol": np.inf}, r"atol must be finite"),
    ({"rtol": "1e-6"}, r"rtol must be a real number"),
])
def test_tolerances(kw, message):
    with pytest.raises(ModelError, match=rf"simulate: {message}"):
        mbs.simulate(_NeverCompiled(), 1.0, **kw)


def test_relative_tolerance_zero_is_accepted():
    r = mbs.simulate(one_body(), 1.0, rtol=0.0, atol=1e-10)
    assert r.success and np.allclose(r.coord("arm.angle"), 0.1 + r.t, atol=1e-9)


@pytest.mark.parametrize("max_step, message", [
    (np.nan, r"max_step must be > 0 s \(inf: no bound\), got nan"),
    (-np.inf, r"max_step must be > 0 s \(inf: no bound\), got -inf"),
    (0.0, r"max_step must be > 0 s, got 0.0"),
    (-1, r"max_step must be > 0 s, got -1.0"),
])
def test_max_step(max_step, message):
    with pytest.raises(ModelError, match=rf"simulate: {message}"):
        mbs.simulate(_NeverCompiled(), 1.0, max_step=max_step)


def test_max_step_infinite_or_finite_is_accepted():
    for max_step in (np.inf, float("inf"), 0.05):
        assert mbs.simulate(one_body(), 1.0, max_step=max_step).success


@pytest.mark.parametrize("kw, message", [
    ({"t_end": np.inf}, r"t_end must be finite \(no NaN or inf\), got inf"),
    ({"t_end": np.nan}, r"t_end must be finite"),
    ({"t_end": 1.0, "t0": np.nan}, r"t0 must be finite"),
    ({"t_end": 1e308, "t0": -1e308}, r"t_end − t0 must be finite"),
    ({"t_end": 1.0, "dt_out": 0.0}, r"dt_out must be > 0 s, got 0.0"),
    ({"t_end": 1.0, "dt_out": -0.1}, r"dt_out must be > 0 s"),
    ({"t_end": 1.0, "dt_out": np.nan}, r"dt_out must be finite"),
    ({"t_end": 1.0, "dt_out": np.inf}, r"dt_out must be finite"),
    ({"t_end": 1.0, "method": "rk4", "h": 0.0}, r"h must be > 0 s, got 0.0"),
    ({"t_end": 1.0, "method": "rk4", "h": np.nan}, r"h must be finite"),
    ({"t_end": 1.0, "rho_inf": 1.5}, r"rho_inf must be in \[0, 1\], got 1.5"),
    ({"t_end": 1.0, "newton_tol": 0.0}, r"newton_tol must be > 0"),
    ({"t_end": 1.0, "max_newton": 0}, r"max_newton must be >= 1"),
    ({"t_end": 1.0, "max_steps": 1e6}, r"max_steps must be an int, got float"),
    ({"t_end": 1.0, "max_samples": 0}, r"max_samples must be >= 1"),
    ({"t_end": 1.0, "method": "euler"}, r"method must be one of"),
])
def test_times_steps_and_solver_settings(kw, message):
    with pytest.raises(ModelError, match=rf"simulate: {message}"):
        mbs.simulate(_NeverCompiled(), **kw)


@pytest.mark.parametrize("kw", [{"t_end": 1.0, "dt_out": 1e-12},
                                {"t_end": 1e12, "dt_out": 0.01},
                                {"t_end": 1.0, "dt_out": 5e-324}])
def test_too_many_output_samples_are_refused_before_compiling(kw):
    with pytest.raises(ModelError, match=r"simulate: \(t_end − t0\)/dt_out = .* output samples, "
                                         r"more than max_samples = 10000000; raise dt_out, or "
                                         r"max_samples"):
        mbs.simulate(_NeverCompiled(), **kw)


def test_max_samples_is_the_limit_on_output_samples():
    m = one_body()
    with pytest.raises(ModelError, match=r"101 output samples, more than max_samples = 100"):
        mbs.simulate(m, 1.0, dt_out=0.01, max_samples=100)
    r = mbs.simulate(m, 1.0, dt_out=0.01, max_samples=101)
    assert r.success and r.t.size == 101


@pytest.mark.parametrize("method", ["rk4", "genalpha"])
def test_too_many_fixed_steps_are_refused_before_compiling(method):
    with pytest.raises(ModelError, match=rf"simulate: {method} with h = 1e-12 s needs 1e\+12 "
                                         r"steps over 1 s, more than max_steps = 50000000; "
                                         r"raise h, or max_steps"):
        mbs.simulate(_NeverCompiled(), 1.0, method=method, h=1e-12)


@pytest.mark.parametrize("method", ["rk4", "genalpha"])
def test_max_steps_is_the_limit_on_fixed_steps(method):
    m = one_body()
    with pytest.raises(ModelError, match=rf"{method} with h = 0.01 s needs 100 steps over 1 s, "
                                         r"more than max_steps = 99"):
        mbs.simulate(m, 1.0, method=method, dt_out=0.1, h=0.01, max_steps=99)
    r = mbs.simulate(m, 1.0, method=method, dt_out=0.1, h=0.01, max_steps=100)
    assert r.success and r.nsteps == 100 and r.t.size == 11


@pytest.mark.parametrize("method", ["dopri5", "dop853", "RK45"])
def test_a_tiny_max_step_that_needs_too_many_steps_is_refused(method):
    with pytest.raises(ModelError, match=rf"simulate: {method} with max_step = 1e-12 s needs at "
                                         r"least 1e\+12 steps over 1 s, more than max_steps = "
                                         r"50000000; raise max_step, or max_steps"):
        mbs.simulate(_NeverCompiled(), 1.0, method=method, max_step=1e-12)


@pytest.mark.parametrize("kw, message", [
    ({"q0": "a"}, r"q0 must be numeric, got 'a'"),
    ({"q0": [np.nan]}, r"q0 must be finite \(no NaN or inf\); 'arm.angle' is nan"),
    ({"v0": [0.0, 1.0]}, r"v0 must have shape \(1,\) — velocities \['arm.angle'\]; got \(2,\)"),
])
def test_initial_state(kw, message):
    with pytest.raises(ModelError, match=rf"simulate: {message}"):
        mbs.simulate(one_body(), 1.0, **kw)
