"""The Sommerfeld effect in the time domain: engine run-ups and quasi-static drive sweeps of
``rotor_column`` against the exact analysis of ``rotor_column.equations`` (an independent method:
averaging over a revolution, closed-form steady state), plus the measuring tools on synthetic
signals with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mbs
from mbs.models.rotor_column import equations as ra
from mbs.models.rotor_column import sommerfeld as sf

# Run-up length [s]: the slowest regime checked (e = 0.002 m, τ = 1.7, relaxation time
# J_C/(k_d + 2 k_c Ω*) = 2.9 s) is within 1e-4 of its end after 30 s.
T_RUNUP = 30.0
# Two ramp rates [1/s] suffice for the extrapolation to zero rate (docs/sommerfeld.md has three).
RATES = (0.01, 0.005)


def _synthetic_result(t, q, names=("q1", "q2", "q3", "q4")) -> mbs.Result:
    q = np.asarray(q, dtype=float)
    return mbs.Result(t=t, q=q, qd=np.gradient(q, t, axis=0), qdd=np.zeros_like(q),
                      coord_names=list(names), velocity_names=list(names),
                      reactions=np.zeros((t.size, 0)), reaction_names=[])


# ---------------------------------------------------------------------------------------------
# Tools on signals with known answers
# ---------------------------------------------------------------------------------------------


def test_revolution_mean_removes_the_twice_per_revolution_ripple():
    # q4 = W t + a sin(2 W t): each revolution lasts exactly 2π/W, whatever the ripple, so the
    # revolution means are W (to the interpolation error of t_k, O(dt²) ~ 1e-7 here).
    W, a = 14.0, 0.02
    t = np.linspace(0.0, 10.0, 20001)
    q4 = W * t + a * np.sin(2.0 * W * t)
    rel = 0.03 + 0.01 * np.cos(q4)  # rotor centre from the stator: largest value 0.04 m
    res = _synthetic_result(t, np.c_[np.zeros_like(t), rel, np.zeros_like(t), q4])
    rev = sf.revolutions(res)
    assert rev.omega.size == math.floor(q4[-1] / (2 * math.pi))
    np.testing.assert_allclose(rev.omega, W, rtol=1e-6)
    np.testing.assert_allclose(rev.amplitude, 0.04, rtol=1e-4)
    assert np.all(np.isnan(rev.tau))
    # the time mean over any window is Δq4/Δt, exactly
    t0, t1 = 2.3, 7.9
    expected = (W * (t1 - t0) + a * (np.sin(2 * W * t1) - np.sin(2 * W * t0))) / (t1 - t0)
    assert sf.mean_speed(res, t0, t1) == pytest.approx(expected, rel=1e-6)


def test_settling_classification_on_known_speed_histories():
    t = np.linspace(0.0, 30.0, 30001)
    w1 = 15.0
    for w_end, decay, state in ((13.0, 2.0, "captured"), (22.0, 2.0, "passed"),
                                (22.0, 40.0, "not settled")):
        # Ω = w_end (1 − e^(−t/T)); the means over [25, 27.5] and [27.5, 30] s differ by
        # w_end (T/2.5) (e^(−25/T) − 2 e^(−27.5/T) + e^(−30/T))
        q4 = w_end * (t - decay * (1.0 - np.exp(-t / decay)))
        res = _synthetic_result(t, np.c_[np.zeros((t.size, 3)), q4])
        out = sf.classify_runup(res, w1)
        x = np.exp(-np.array([25.0, 27.5, 30.0]) / decay)
        drift = w_end * decay / 2.5 * (x[0] - 2.0 * x[1] + x[2])
        assert out["state"] == state
        assert out["drift"] == pytest.approx(drift, rel=1e-6)
        assert out["omega_sim"] == pytest.approx(
            w_end * (1.0 - decay / 5.0 * (x[0] - x[2])), rel=1e-9)


def test_extrapolation_to_zero_rate_recovers_the_constant_of_a_known_law():
    r = np.array([0.01, 0.005, 0.0025])
    v = 2.2 + 3.7 * r ** (2 / 3) - 5.0 * r
    assert sf.extrapolate_to_zero_rate(r, v, (0.0, 2 / 3, 1.0)) == pytest.approx(2.2, abs=1e-12)
    # two rates: the first two terms only
    v2 = 13.7 + 0.8 * r[:2]
    assert sf.extrapolate_to_zero_rate(r[:2], v2, (0.0, 1.0, 2.0)) == pytest.approx(13.7)
    # more rates than terms: least squares
    assert sf.extrapolate_to_zero_rate(r, 13.7 + 0.8 * r, (0.0, 1.0)) == pytest.approx(13.7)
    with pytest.raises(ValueError, match="distinct and > 0"):
        sf.extrapolate_to_zero_rate([0.01, 0.01], [1.0, 2.0], (0.0, 1.0))
    with pytest.raises(ValueError, match="at least two rates"):
        sf.extrapolate_to_zero_rate([0.01], [1.0], (0.0, 1.0))


def test_ramp_user_force_follows_the_numpy_law():
    ramp = sf.TriangularRamp(1.55, 2.45, 1.6, 0.01, t_hold=30.0)
    assert ramp.t_peak == pytest.approx(120.0) and ramp.t_stop == pytest.approx(205.0)
    f = ramp.user_force(3, 300.0)
    q = np.zeros(4)
    for t in (0.0, 29.9, 30.0, 75.0, 119.99, 120.0, 150.0, 204.9, 205.0, 400.0):
        Q = np.full(4, 1.0)
        f(t, q, q, Q)
        np.testing.assert_allclose(Q, [1.0, 1.0, 1.0, 1.0 + 300.0 * float(ramp.tau(t))],
                                   rtol=1e-14)
    np.testing.assert_allclose(ramp.tau([0.0, 75.0, 120.0, 150.0, 400.0]),
                               [1.55, 2.0, 2.45, 2.15, 1.6])
    with pytest.raises(ValueError, match="rate must be > 0"):
        sf.TriangularRamp(1.5, 2.5, 1.5, 0.0)
    with pytest.raises(ValueError, match="tau_peak must exceed"):
        sf.TriangularRamp(1.5, 1.4, 1.2, 0.01)
    with pytest.raises(ValueError, match="t_hold must be >= 0"):
        sf.TriangularRamp(1.5, 2.5, 1.5, 0.01, t_hold=-1.0)


def test_validation_messages():
    with pytest.raises(KeyError, match="Valid parameters"):
        sf.model_params(eccentricity=0.02)
    with pytest.raises(ValueError, match="must be a number"):
        sf.model_params(e="large")
    with pytest.raises(ValueError, match="taus must be"):
        sf.runup_table([], 0.02, 10.0)
    with pytest.raises(ValueError, match="t_end must be > 0"):
        sf.runup(0.0)
    t = np.linspace(0.0, 1.0, 11)
    with pytest.raises(ValueError, match="must not decrease"):
        sf.revolution_times(t, -t)
    res = _synthetic_result(t, np.c_[np.zeros((11, 3)), 20.0 * t])
    with pytest.raises(ValueError, match="window must lie in"):
        sf.classify_runup(res, 15.0, window=5.0)


# ---------------------------------------------------------------------------------------------
# Run-ups from rest: engine against the analysis
# ---------------------------------------------------------------------------------------------


def test_large_eccentricity_is_captured_at_the_single_stable_regime():
    # e = 0.02 m, τ = 1.7: the analysis has one stationary regime, stable, below ω1. The engine's
    # run-up from rest settles there: required within 0.5 %; the settling drift bounds the
    # error to ~1e-4 (asserted), the measured difference is ~1e-6.
    an = ra.analyze(e=0.02, tau=1.7)
    assert len(an["stationary"]) == 1 and an["stationary"][0]["stable"] and an["captured"]
    (row,) = sf.runup_table([1.7], 0.02, T_RUNUP)
    assert row["settled"] and row["state"] == "captured" and row["agree"]
    assert row["omega_sim"] < row["omega_1"]
    assert row["omega_sim"] == pytest.approx(an["stationary"][0]["omega"], rel=1e-4)
    assert abs(row["rel_error"]) < 5e-3


def test_nominal_eccentricity_is_never_captured_for_tau_1_7_to_17():
    # e = 0.002 m: the analysis gives, for every τ of the paper's range, one stable regime above
    # ω1 (no capture); five engine run-ups settle above ω1, at that regime within 1e-3.
    taus = np.linspace(1.7, 17.0, 5)
    for tau in np.linspace(1.7, 17.0, 30):
        regs = ra.stationary_regimes(ra.rotor_params(e=0.002, tau=float(tau)))
        assert len(regs) == 1 and regs[0]["stable"] and regs[0]["z"] > 1.0
    rows = sf.runup_table(taus, 0.002, T_RUNUP)
    for row in rows:
        assert row["state_analysis"] == "passed" and row["regimes"] == 1
        assert row["settled"] and row["state"] == "passed" and row["agree"], row
        assert abs(row["rel_error"]) < 1e-3, row


def test_runup_ends_on_the_lowest_of_three_regimes_at_the_first_resonance():
    # e = 0.02 m, τ inside the coexistence range (1.854, 2.199): stable, unstable and stable
    # regimes; a run-up from rest ends on the lowest (captured), as the analysis assumes.
    rows = sf.runup_table([1.9, 2.1], 0.02, T_RUNUP)
    for row in rows:
        assert row["regimes"] == 3
        assert row["settled"] and row["state"] == "captured" and row["regime_sim"] == 1, row
        assert abs(row["rel_error"]) < 1e-3, row


def test_runup_escapes_the_narrow_omega2_capture_near_its_fold():
    # The limit of "a run-up from rest ends on the lowest regime": at ω2 (ν2 = 0.017) the
    # vibration takes ~1/n2 = 2 s to build up, and near the top of the coexistence range
    # (2.902, 3.238) the rotor is through before it does. τ = 3.2: the engine ends on the upper
    # stable regime of the analysis (within 1e-3), not on the lowest one (confirmed by an
    # independent integration of Eq. 3 in docs/sommerfeld.md).
    (row,) = sf.runup_table([3.2], 0.02, 40.0)
    regs = ra.stationary_regimes(ra.rotor_params(e=0.02, tau=3.2))
    assert [r["stable"] for r in regs] == [True, False, True]
    assert row["settled"] and row["regime_sim"] == 3 and not row["agree"]
    assert row["omega_sim"] == pytest.approx(regs[2]["omega"], rel=1e-3)


# ---------------------------------------------------------------------------------------------
# Quasi-static drive sweeps: jumps against the analysis
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def sweeps():
    """Triangular sweeps 1.55 -> 2.45 -> 1.55 of τ at two rates, e = 0.02 m (~600 s of
    simulated time in all)."""
    return [sf.drive_sweep(r, e=0.02) for r in RATES]


def test_sweep_starts_on_the_captured_regime_and_drive_is_the_user_force(sweeps):
    # During the hold (τ = 1.55) the run-up from rest settles on the lowest regime: the user
    # force supplies M0 = 300 τ, the model's coordinate force the rest.
    s = sweeps[0]
    w_hold = sf.mean_speed(s.result, s.ramp.t_hold - 5.0, s.ramp.t_hold)
    w_star = ra.stationary_regimes(ra.rotor_params(e=0.02, tau=1.55))[0]["omega"]
    assert w_hold == pytest.approx(w_star, rel=1e-3)


def test_jump_points_of_quasi_static_sweeps_agree_with_the_analysis(sweeps):
    # The jumps A -> B (τ rising) and D -> C (τ falling) of the analysis against the sweeps
    # extrapolated to zero rate: τ at the largest dΩ/dτ, and the fold, speed before and speed
    # after from the simulated stationary curve (detect_jumps). Required: within 2 % in τ and
    # in both speeds (measured with these two rates: 0.3 %, 7e-5, 0.16 %, 0.04 %). The fold
    # τ is held to 0.1 %.
    comp = sf.jump_comparison(sweeps)
    an = ra.jump_points(ra.rotor_params(e=0.02))
    ref = {"up": an["up"][0], "down": an["down"][-1]}
    for d in ("up", "down"):
        ex = comp[d]["extrapolated"]
        assert ex["tau_jump"] == pytest.approx(ref[d]["tau"], rel=0.02), d
        assert ex["tau_fold"] == pytest.approx(ref[d]["tau"], rel=1e-3), d
        for key in ("omega_before", "omega_after"):
            assert ex[key] == pytest.approx(ref[d][key], rel=0.02), (d, key)
        # each finite rate jumps late, the later the faster the ramp (delayed bifurcation)
        delay = (np.array(comp[d]["tau_jump"]) - ref[d]["tau"]) * (1.0 if d == "up" else -1.0)
        assert np.all(delay > 0.0) and np.all(np.diff(delay) < 0.0), (d, delay)
        err = comp[d]["rel_error"]
        assert err["tau_fold"] == pytest.approx((ex["tau_fold"] - ref[d]["tau"]) / ref[d]["tau"])


def test_tables_and_figures(sweeps, tmp_path):
    comp = sf.jump_comparison(sweeps)
    text = sf.jump_markdown(comp)
    assert text.count("\n") == 2 + 2 * (len(RATES) + 3) - 1
    assert "exact analysis" in text and "r → 0" in text
    rows = sf.runup_table([1.7, 2.0], 0.02, 20.0)
    md = sf.runup_markdown(rows)
    assert md.splitlines()[0].startswith("| τ | Ω_sim")
    assert "1 of 3" in md and "captured" in md
    runups = [("e = 0.002 m", sf.runup(20.0, e=0.002)), ("e = 0.02 m", sf.runup(20.0, e=0.02))]
    paths = [
        sf.plot_fig5(runups, sweeps[-1], tmp_path / "sommerfeld_fig5.png"),
        sf.plot_fig3(sweeps, comp, tmp_path / "sommerfeld_fig3.png"),
        sf.plot_runups({0.02: rows}, tmp_path / "sommerfeld_runups.png", zoom=(1.7, 2.3)),
    ]
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 20_000
