"""Tests of mbs.excitation.accelerogram against closed forms: the paper's cosine law, AT2/text
parsing of files written here, baseline correction of known drifts, Arias intensity and
durations of constant and harmonic records, and the numba kernel against its numpy reference."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from mbs.core.motion import motion_reference, sample_motion
from mbs.excitation.accelerogram import (
    PAPER_G,
    STANDARD_GRAVITY,
    Accelerogram,
    AccelerogramFormatError,
    GroundMotion,
)

G = PAPER_G
AG = 0.2 * G  # amplitude of the paper's ground velocity [m/s]


def v_exact(t):
    """Velocity of q̈ = 0.2·G·π·cos(π t): 0.2·G·sin(π t) [m/s]."""
    return AG * np.sin(np.pi * t)


def d_exact(t):
    """Displacement 0.2·G·(1 − cos π t)/π [m]."""
    return AG * (1.0 - np.cos(np.pi * t)) / np.pi


# ------------------------------------------------------------------------------------------
# the paper's law
# ------------------------------------------------------------------------------------------


def test_paper_cosine_samples_and_end_state():
    rec = Accelerogram.paper_cosine(dt=0.01)
    assert len(rec) == 501 and rec.dt == 0.01 and rec.t_end == pytest.approx(5.0, abs=1e-12)
    np.testing.assert_allclose(rec.a, AG * np.pi * np.cos(np.pi * rec.t), rtol=0, atol=1e-12)
    assert rec.measures()["pga_m_s2"] == pytest.approx(0.2 * G * np.pi, rel=1e-14)  # 6.16 m/s²
    # The trapezoidal sum of cos(π t) over [0, 5] vanishes exactly (samples k and N−k cancel),
    # so the final velocity is zero to rounding.
    assert abs(rec.v[-1]) < 1e-12
    # Final displacement 0.4·G/π = 1.249 m; the piecewise-linear interpolation's error there
    # is −h²·(0.2 G π)/6 + O(h⁴) (derived in test_paper_cosine_leading_error_terms), 1.03e-4 m.
    assert 0.4 * G / np.pi == pytest.approx(1.249, abs=5e-4)
    assert abs(rec.d[-1] - 0.4 * G / np.pi) <= 1.01 * 0.01**2 * AG * np.pi / 6


def test_paper_cosine_motion_between_samples_within_bound():
    """Off-sample values of the consistent interpolant against the analytic law.

    The velocity error at nodes is −(h²/12)·a'(t) + O(h⁴) with |a'| ≤ 0.2·G·π²; inside an
    interval a further ∫(a_h − a) of at most h·(h²/8)·max|a''| adds. The displacement error is
    (h²/12)·(a(t) − a(0)) + O(h³), at most h²·0.2·G·π/6. A 10 % allowance covers the rest.
    """
    h = 0.01
    rec = Accelerogram.paper_cosine(dt=h)
    t = np.linspace(0.0, 5.0, 7919)  # not aligned with the samples
    d, v, a = rec.motion(t)
    amax = AG * np.pi
    tol_a = h**2 / 8 * amax * np.pi**2 * 1.1
    tol_v = (h**2 / 12 * amax * np.pi + h**3 / 8 * amax * np.pi**2) * 1.1
    tol_d = h**2 / 6 * amax * 1.1
    assert np.max(np.abs(a - amax * np.cos(np.pi * t))) <= tol_a
    assert np.max(np.abs(v - v_exact(t))) <= tol_v
    assert np.max(np.abs(d - d_exact(t))) <= tol_d


def test_paper_cosine_leading_error_terms():
    """Trapezoid error T_h − ∫f = (h²/12)(f'(t) − f'(0)) + O(h⁴) with f = a gives the velocity
    error −(h²/12)·0.2·G·π²·sin(π t); integrating ∫(t−s)(a_h − a) ds gives the displacement
    error (h²/12)·(a(t) − a(0)) = (h²/12)·0.2·G·π·(cos π t − 1). The remainder is O(h⁴):
    below 1e-3 of the leading term at h = 0.01 ((π h)² ≈ 1e-3)."""
    h = 0.01
    rec = Accelerogram.paper_cosine(dt=h)
    t = rec.t
    lead_v = -(h**2) / 12 * AG * np.pi**2 * np.sin(np.pi * t)
    lead_d = h**2 / 12 * AG * np.pi * (np.cos(np.pi * t) - 1.0)
    assert np.max(np.abs(rec.v - v_exact(t) - lead_v)) <= 1e-3 * h**2 / 12 * AG * np.pi**2
    assert np.max(np.abs(rec.d - d_exact(t) - lead_d)) <= 1e-3 * h**2 / 6 * AG * np.pi


def test_paper_cosine_error_scales_as_dt_squared():
    errs = []
    for h in (0.02, 0.01, 0.005):
        rec = Accelerogram.paper_cosine(dt=h)
        t = np.linspace(0.0, 5.0, 4001)
        d, v, _ = rec.motion(t)
        errs.append((np.max(np.abs(v - v_exact(t))), np.max(np.abs(d - d_exact(t)))))
    errs = np.array(errs)
    ratios = errs[:-1] / errs[1:]
    # second order: halving dt divides the error by 4 (±5 % for the O(h³)/O(h⁴) remainders)
    np.testing.assert_allclose(ratios, 4.0, rtol=0.05)


def test_paper_cosine_start_and_tail():
    rec = Accelerogram.paper_cosine(dt=0.005, start=2.0)
    d, v, a = rec.motion(np.array([0.0, 1.999]))
    assert np.all(d == 0.0) and np.all(v == 0.0) and np.all(a == 0.0)
    d, v, a = rec.motion(2.5)
    assert float(v) == pytest.approx(AG, abs=1e-4)  # sin(π/2) = 1, error ≤ h²/12·AG·π²
    # after the law ends (t = 7 s) the ground rests at 0.4 G/π with zero acceleration
    # the record ends at t = 7 s with a = −0.2 G π; just after, a = 0 and the ground rests
    d, v, a = rec.motion(np.array([7.0 + 1e-9, 9.0]))
    np.testing.assert_array_equal(a, 0.0)
    np.testing.assert_allclose(v, rec.v[-1], rtol=0, atol=0)
    np.testing.assert_allclose(d, rec.d[-1] + rec.v[-1] * np.array([1e-9, 2.0]), atol=1e-15)
    assert float(d[0]) == pytest.approx(0.4 * G / np.pi, abs=3e-5)


def test_paper_cosine_rejects_non_integer_steps():
    with pytest.raises(ValueError, match="duration/dt must be an integer"):
        Accelerogram.paper_cosine(dt=0.003)


# ------------------------------------------------------------------------------------------
# consistency and the numba kernel
# ------------------------------------------------------------------------------------------


def _random_record(seed=1, n=200, dt=0.01, t0=0.3):
    rng = np.random.default_rng(seed)
    return Accelerogram(rng.normal(size=n), dt, t0=t0, name="noise")


def test_consistent_interpolation_derivatives():
    """d' = v and v' = a hold between samples (central differences, step δ = 1e-6 s kept 1e-5 s
    from the nodes: truncation error δ²·|a'|/6 ≈ 1e-8, rounding ≈ 1e-16/δ)."""
    rec = _random_record()
    rng = np.random.default_rng(2)
    k = rng.integers(0, len(rec) - 1, size=300)
    t = rec.t[k] + rng.uniform(1e-5, rec.dt - 1e-5, size=k.size)
    delta = 1e-6
    dp, vp, _ = rec.motion(t + delta)
    dm, vm, _ = rec.motion(t - delta)
    _, v, a = rec.motion(t)
    np.testing.assert_allclose((dp - dm) / (2 * delta), v, rtol=0, atol=1e-8)
    np.testing.assert_allclose((vp - vm) / (2 * delta), a, rtol=0, atol=1e-8)


def test_continuity_at_nodes():
    rec = _random_record()
    eps = 1e-12
    for side in (-eps, eps):
        d, v, a = rec.motion(rec.t[1:-1] + side)
        np.testing.assert_allclose(d, rec.d[1:-1], rtol=0, atol=1e-10)
        np.testing.assert_allclose(v, rec.v[1:-1], rtol=0, atol=1e-10)
        np.testing.assert_allclose(a, rec.a[1:-1], rtol=0, atol=1e-9)  # |a'| ≤ ~1e3 m/s³


def test_sample_motion_equals_numpy_reference():
    rec = _random_record()
    tk, ak, vk, dk = rec.table()
    for arr in (tk, ak, vk, dk):
        assert arr.dtype == np.float64 and arr.flags.c_contiguous and arr.flags.writeable
    rng = np.random.default_rng(3)
    t = np.concatenate([
        rng.uniform(rec.t0 - 1.0, rec.t_end + 1.0, size=500),
        rec.t,  # exactly on the nodes, including t_0 and t_N
        [rec.t0 - 1e-300, np.nextafter(rec.t_end, np.inf), -5.0, 50.0],
    ])
    d_ref, v_ref, a_ref = rec.motion(t)
    got = np.array([sample_motion(tk, ak, vk, dk, float(ti)) for ti in t])
    np.testing.assert_allclose(got[:, 0], d_ref, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(got[:, 1], v_ref, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(got[:, 2], a_ref, rtol=1e-14, atol=1e-14)
    # the node values themselves are returned at the nodes
    np.testing.assert_array_equal(got[500:500 + len(rec), 2], rec.a)


def test_sample_motion_nonuniform_table():
    """The kernel takes any increasing node table: on a = t (nodes 0, 0.3, 1, 2.5) it gives the
    closed form v = t²/2, d = t³/6 exactly, since a linear a is interpolated without error."""
    tk = np.array([0.0, 0.3, 1.0, 2.5])
    ak = tk.copy()
    vk = tk**2 / 2
    dk = tk**3 / 6
    for t in (0.0, 0.1, 0.3, 0.77, 2.5):
        d, v, a = sample_motion(tk, ak, vk, dk, t)
        assert (d, v, a) == pytest.approx((t**3 / 6, t**2 / 2, t), abs=1e-15)
        ref = motion_reference(tk, ak, vk, dk, t)
        assert (d, v, a) == pytest.approx(tuple(float(x) for x in ref), abs=1e-15)
    d, v, a = sample_motion(tk, ak, vk, dk, 3.5)  # tail: a = 0, v = 3.125, d linear
    assert (d, v, a) == pytest.approx((2.5**3 / 6 + 3.125, 3.125, 0.0), abs=1e-14)


def test_shifted_record():
    rec = _random_record(t0=0.0)
    sh = rec.shifted(12.5)
    assert sh.t0 == 12.5 and sh.t_end == pytest.approx(12.5 + rec.duration)
    t = np.linspace(-1.0, 3.0, 777)
    for x, y in zip(rec.motion(t), sh.motion(t + 12.5), strict=True):
        np.testing.assert_allclose(y, x, rtol=0, atol=1e-12)  # rounding of the time offset
    d, v, a = sh.motion(12.0)
    assert d == 0.0 and v == 0.0 and a == 0.0


# ------------------------------------------------------------------------------------------
# measures
# ------------------------------------------------------------------------------------------


def test_peaks_between_samples():
    """Peaks of the piecewise polynomials, by hand.

    a = [1, −1], dt = 1: v = s − s², peak 1/4 at s = 1/2 (node values 0); d = s²/2 − s³/3 → 1/6.
    a = [−1, 0, 2], dt = 1: v = −s + s²/2 then −1/2 + s², zero at s = 1/√2 in the second
    interval, where d = −1/3 − s/2 + s³/3 = −(1/3 + 1/(3√2)), beyond the node values
    −1/3 and −1/2.
    """
    m = Accelerogram([1.0, -1.0], 1.0).measures()
    assert m["pgv_m_s"] == pytest.approx(0.25, abs=1e-15)
    assert m["pgd_m"] == pytest.approx(1 / 6, abs=1e-15)
    m = Accelerogram([-1.0, 0.0, 2.0], 1.0).measures()
    assert m["pgv_m_s"] == pytest.approx(0.5, abs=1e-15)
    assert m["pgd_m"] == pytest.approx(1 / 3 + 1 / (3 * math.sqrt(2)), abs=1e-14)
    # the paper's law: |v| ≤ 0.2 G, |d| ≤ 0.4 G/π, both within the O(h²) error bound
    m = Accelerogram.paper_cosine(dt=0.01).measures()
    assert m["pgv_m_s"] == pytest.approx(AG, abs=0.01**2 / 12 * AG * np.pi**2 * 1.1)
    assert m["pgd_m"] == pytest.approx(2 * AG / np.pi, abs=0.01**2 / 6 * AG * np.pi * 1.1)


def test_arias_and_durations_of_constant_record():
    """a = c on [0, T]: I_a = π c² T/(2g), the cumulative intensity is linear, so t5 = 0.05 T,
    t95 = 0.95 T, D5–95 = 0.9 T; |a| ≥ 0.05 g throughout, bracketed duration T. Exact for the
    piecewise-linear record, tested to rounding (1e-12)."""
    c, T, dt = 1.3, 8.0, 0.01
    rec = Accelerogram(np.full(801, c), dt)
    m = rec.measures()
    g = STANDARD_GRAVITY
    assert m["arias_m_s"] == pytest.approx(np.pi * c**2 * T / (2 * g), rel=1e-12)
    assert m["t5_s"] == pytest.approx(0.05 * T, abs=1e-12)
    assert m["t95_s"] == pytest.approx(0.95 * T, abs=1e-12)
    assert m["d5_95_s"] == pytest.approx(0.9 * T, abs=1e-12)
    assert (m["bracketed_start_s"], m["bracketed_end_s"], m["bracketed_s"]) == (0.0, T, T)
    assert m["pgv_m_s"] == pytest.approx(c * T, rel=1e-12)
    assert m["pgd_m"] == pytest.approx(c * T**2 / 2, rel=1e-12)
    # below the threshold: no bracket
    m = Accelerogram(np.full(11, 0.01), dt).measures()
    assert m["bracketed_s"] == 0.0 and np.isnan(m["bracketed_start_s"])


def test_arias_and_durations_of_harmonic_record():
    """a = A sin(ω t), T = 3 periods. Closed forms: I_a = π A² T/(4g); the cumulative intensity
    π A²/(2g)·(t/2 − sin(2ωt)/(4ω)) (its 5 % and 95 % times found by brentq); |a| first reaches
    the threshold q at t1 = arcsin(q/A)/ω and last at T − t1.

    Tolerances: |a_h − a| ≤ h²Aω²/8 gives a relative Arias error ≤ (hω)²/2 = 2e-4; a time error
    of at most that fraction of I_a divided by the local rate a² — we allow 1e-4 s; the linear
    interpolation of a crossing is off by ≤ h²·|a''|/(8|a'|) < 1e-5 s.
    """
    A, f, h = 3.0, 2.0, 0.001
    w = 2 * np.pi * f
    T = 3 / f
    n = int(round(T / h)) + 1
    t = h * np.arange(n)
    rec = Accelerogram(A * np.sin(w * t), h)
    g = STANDARD_GRAVITY
    m = rec.measures()
    ia = np.pi * A**2 * T / (4 * g)
    assert m["arias_m_s"] == pytest.approx(ia, rel=(h * w) ** 2 / 2)

    def cum(x):
        return np.pi * A**2 / (2 * g) * (x / 2 - np.sin(2 * w * x) / (4 * w))

    t5 = brentq(lambda x: cum(x) - 0.05 * ia, 0.0, T)
    t95 = brentq(lambda x: cum(x) - 0.95 * ia, 0.0, T)
    assert m["t5_s"] == pytest.approx(t5, abs=1e-4)
    assert m["t95_s"] == pytest.approx(t95, abs=1e-4)
    assert m["d5_95_s"] == pytest.approx(t95 - t5, abs=2e-4)

    q = 0.05 * g
    t1 = np.arcsin(q / A) / w
    assert m["threshold_m_s2"] == pytest.approx(q)
    assert m["bracketed_start_s"] == pytest.approx(t1, abs=1e-5)
    assert m["bracketed_end_s"] == pytest.approx(T - t1, abs=1e-5)
    assert m["bracketed_s"] == pytest.approx(T - 2 * t1, abs=2e-5)
    m2 = rec.measures(threshold=1.5)
    assert m2["bracketed_start_s"] == pytest.approx(np.arcsin(0.5) / w, abs=1e-5)


# ------------------------------------------------------------------------------------------
# baseline correction
# ------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "order, fit, drift, residual",
    [
        (1, "velocity", lambda t: 0.07 + 0 * t, 0.0),
        (2, "velocity", lambda t: 0.07 - 0.02 * t, 0.0),
        # a quadratic drift is not piecewise linear: its trapezoidal velocity carries the
        # error (h²/12)·(a'(t) − a'(0)) = (h²/6)·c2·t, also fitted, leaving −(h²/6)·c2
        (3, "velocity", lambda t: 0.07 - 0.02 * t + 0.003 * t**2, -(0.01**2) / 6 * 0.003),
        (2, "displacement", lambda t: -0.05 + 0 * t, 0.0),
        (3, "displacement", lambda t: -0.05 + 0.01 * t, 0.0),
    ],
)
def test_baseline_removes_polynomial_drift_exactly(order, fit, drift, residual):
    """A polynomial acceleration of degree order−1 (velocity fit) or order−2 (displacement fit)
    integrates from rest to a velocity/displacement inside the span of the fit, so it is removed
    to rounding; a record plus such drift corrects to the record's own correction (linearity)."""
    h = 0.01
    t = h * np.arange(1001)
    corr = Accelerogram(drift(t), h).baseline_corrected(order, fit)
    np.testing.assert_allclose(corr.a, residual, rtol=0, atol=1e-11)
    if residual == 0.0:
        assert abs(corr.v[-1]) < 1e-9 and np.max(np.abs(corr.d)) < 1e-8
    base = _random_record(n=1001, dt=h, t0=0.0)
    mixed = Accelerogram(base.a + drift(t), h)
    np.testing.assert_allclose(
        mixed.baseline_corrected(order, fit).a,
        base.baseline_corrected(order, fit).a + residual,
        rtol=0, atol=1e-11,
    )


def _harmonic_with_drift(c0, c1, A=1.0, w=2 * np.pi, T=10.0, h=0.005):
    t = h * np.arange(int(round(T / h)) + 1)
    return t, Accelerogram(A * np.cos(w * t) + c0 + c1 * t, h)


def test_baseline_order1_closed_form_on_harmonic_with_offset():
    """a = A cos(ω τ) + c over whole periods T: v = (A/ω) sin ω τ + c τ. The least-squares line
    through the origin of v has slope c + (A/ω)·∫τ sin ωτ dτ / ∫τ² dτ = c − 3A/(ω² T²), so the
    corrected record is A cos ω τ + 3A/(ω² T²) and ends with velocity 3A/(ω² T), whatever c.
    The discrete fit differs from the continuous one by O(h/T) relative: rtol 5e-3 at
    h/T = 5e-4."""
    A, w, T, c = 1.0, 2 * np.pi, 10.0, 0.1
    t, rec = _harmonic_with_drift(c, 0.0, A, w, T)
    assert rec.v[-1] == pytest.approx(c * T, rel=1e-6)  # the drift before correction: 1 m/s
    corr = rec.baseline_corrected(order=1, fit="velocity")
    offset = corr.a - A * np.cos(w * t)
    expected = 3 * A / (w**2 * T**2)
    assert np.ptp(offset) < 1e-12  # a constant was removed
    assert offset[0] == pytest.approx(expected, rel=5e-3)
    assert corr.v[-1] == pytest.approx(expected * T, rel=5e-3)  # 7.6e-3 m/s instead of 1 m/s


def test_baseline_order2_stops_drift_closed_form():
    """a = A cos ωτ + c0 + c1 τ, order-2 velocity fit p = b1 τ + b2 τ². With u = τ/T and
    k = ωT = 2πm, the continuous normal equations for v = (A/ω) sin(k u) + drift are
    [[1/3, 1/4], [1/4, 1/5]]·(β1, β2) = (A/ω)·(−1/k, −1/k) (since ∫u sin ku = ∫u² sin ku = −1/k
    over whole periods) plus the drift itself; the corrected velocity at the end is −(β1 + β2)
    and the displacement stays near the true (A/ω²)(1 − cos ωτ) ≤ 2A/ω², instead of growing as
    c0 τ²/2 + c1 τ³/6. Tolerance as above (O(h/T))."""
    A, w, T, c0, c1 = 1.0, 2 * np.pi, 10.0, 0.05, -0.02
    t, raw = _harmonic_with_drift(c0, c1, A, w, T)
    assert raw.v[-1] == pytest.approx(c0 * T + c1 * T**2 / 2, rel=1e-6)  # −0.5 m/s
    corr = raw.baseline_corrected(order=2)
    k = w * T
    beta = np.linalg.solve([[1 / 3, 1 / 4], [1 / 4, 1 / 5]], [-A / (w * k), -A / (w * k)])
    assert corr.v[-1] == pytest.approx(-(beta[0] + beta[1]), rel=5e-3)
    assert abs(corr.v[-1]) < 0.05 * abs(raw.v[-1])  # 0.020 m/s (= 8A/(ω k)) instead of 0.5
    d_true = A / w**2 * (1 - np.cos(w * t))
    # residual of the fit of the pure harmonic: |p| ≤ |β1| + |β2| on [0, 1], integrated over T
    assert np.max(np.abs(corr.d - d_true)) < T * (abs(beta[0]) + abs(beta[1]))
    # the raw record had drifted by c0 T²/2 + c1 T³/6 = −0.83 m (exact for a linear drift;
    # the harmonic part carries its O(h²) trapezoid error, ≈ h²A/12 ≈ 2e-6 m)
    drift_d = c0 * T**2 / 2 + c1 * T**3 / 6
    assert raw.d[-1] - d_true[-1] == pytest.approx(drift_d, abs=1e-5)
    assert abs(corr.d[-1] - d_true[-1]) < 0.05 * abs(drift_d)


def test_baseline_argument_errors():
    rec = _random_record()
    with pytest.raises(ValueError, match="order must be an integer in 2..3"):
        rec.baseline_corrected(order=1, fit="displacement")
    with pytest.raises(ValueError, match="order must be an integer in 1..3"):
        rec.baseline_corrected(order=4)
    with pytest.raises(ValueError, match="fit must be"):
        rec.baseline_corrected(fit="acceleration")


# ------------------------------------------------------------------------------------------
# AT2 files
# ------------------------------------------------------------------------------------------

VALUES_G = [0.001 * k * (-1) ** k for k in range(13)]  # 13 samples in g


def _write_at2(path, line4, values=VALUES_G, per_line=5, header=None):
    header = header or [
        "PEER NGA STRONG MOTION DATABASE RECORD",
        "SYNTHETIC 1/1/2000, TEST STATION, 090",
        "ACCELERATION TIME SERIES IN UNITS OF G",
    ]
    rows = [
        "".join(f"{x:15.7E}" for x in values[i:i + per_line])
        for i in range(0, len(values), per_line)
    ]
    lines = list(header) + ([line4] if line4 is not None else []) + rows
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize(
    "line4",
    ["NPTS=   13, DT=   .0050 SEC", "   13    .00500    NPTS, DT", "npts= 13 dt=0.005 sec"],
)
def test_at2_parses_both_header_forms(tmp_path, line4):
    rec = Accelerogram.from_at2(_write_at2(tmp_path / "REC.AT2", line4))
    assert rec.dt == 0.005 and len(rec) == 13 and rec.t0 == 0.0
    np.testing.assert_allclose(rec.t, 0.005 * np.arange(13), rtol=0, atol=1e-15)
    np.testing.assert_allclose(rec.a, np.array(VALUES_G) * 9.80665, rtol=1e-7)  # 8 digits
    assert rec.units_in == "g" and rec.name == "SYNTHETIC 1/1/2000, TEST STATION, 090"


def test_at2_fortran_runs_and_padding(tmp_path):
    p = tmp_path / "RUN.AT2"
    p.write_text(
        "PEER\nEVENT\nACCELERATION TIME SERIES IN UNITS OF G\nNPTS=    4, DT=   .0100 SEC\n"
        "  .1000E-02-.2000E-02  .3000D-02\n -.4000E-02  0.0000E+00\n"
    )
    with pytest.raises(AccelerogramFormatError, match=r"RUN\.AT2, line 6: more values"):
        Accelerogram.from_at2(p)
    rec = Accelerogram.from_at2(p, strict=False)
    np.testing.assert_allclose(rec.a, np.array([1, -2, 3, -4]) * 1e-3 * 9.80665, rtol=1e-14)


def test_at2_missing_header_line(tmp_path):
    p = tmp_path / "SHORT.AT2"
    p.write_text("PEER\nEVENT\nACCELERATION TIME SERIES IN UNITS OF G\n")
    with pytest.raises(AccelerogramFormatError, match=r"SHORT\.AT2, line 4: missing header line 4"):
        Accelerogram.from_at2(p)
    # title line missing: the units line sits at line 2, the NPTS line at line 3
    p = _write_at2(
        tmp_path / "NOTITLE.AT2", "NPTS=   13, DT=   .0050 SEC",
        header=["SYNTHETIC, STATION, 090", "ACCELERATION TIME SERIES IN UNITS OF G"],
    )
    with pytest.raises(AccelerogramFormatError, match=r"NOTITLE\.AT2, line 3: header line 3") as e:
        Accelerogram.from_at2(p)
    assert e.value.line == 3 and e.value.path.endswith("NOTITLE.AT2")
    # NPTS/DT line missing: data values on line 4
    p = _write_at2(tmp_path / "NONPTS.AT2", None)
    with pytest.raises(AccelerogramFormatError, match=r"NONPTS\.AT2, line 4: header line 4 must"):
        Accelerogram.from_at2(p)
    with pytest.raises(ValueError):  # a ValueError subclass
        Accelerogram.from_at2(p)


def test_at2_wrong_count(tmp_path):
    p = _write_at2(tmp_path / "FEW.AT2", "NPTS=   20, DT=   .0050 SEC")
    # 13 values on lines 5–7: the shortfall is reported at the last data line
    with pytest.raises(AccelerogramFormatError, match=r"FEW\.AT2, line 7: the data end after 13"):
        Accelerogram.from_at2(p)
    p = _write_at2(tmp_path / "MANY.AT2", "NPTS=   7, DT=   .0050 SEC")
    with pytest.raises(AccelerogramFormatError, match=r"MANY\.AT2, line 6: more values than NPT"):
        Accelerogram.from_at2(p)


def test_at2_non_numeric_value(tmp_path):
    p = _write_at2(tmp_path / "BAD.AT2", "NPTS=   13, DT=   .0050 SEC")
    lines = p.read_text().splitlines()
    lines[5] = "  1.0000000E-03     0.12x4E-02  3.0000000E-03"
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(AccelerogramFormatError, match=r"BAD\.AT2, line 6: .*'0\.12x4E-02'"):
        Accelerogram.from_at2(p)
    lines[5] = lines[5].replace("0.12x4E-02", "       NaN")
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(AccelerogramFormatError, match=r"BAD\.AT2, line 6: .*'NaN'"):
        Accelerogram.from_at2(p)


def _at2_text(line4, body):
    return "PEER\nEVENT\nACCELERATION TIME SERIES IN UNITS OF G\n" + line4 + "\n" + body


def test_at2_fixed_width_fields_that_run_together(tmp_path):
    """Fields printed as fixed-width E columns with no blank between them are split after the
    two exponent digits: 0.0000000E+00 and 2.5052163E-03, not 0.0000000E+002 and .5052163E-03."""
    p = tmp_path / "RUN.AT2"
    p.write_text(_at2_text("NPTS=    3, DT=   .0100 SEC",
                           "0.0000000E+002.5052163E-03-1.2500000E-01\n"))
    rec = Accelerogram.from_at2(p)
    np.testing.assert_array_equal(rec.a, np.array([0.0, 2.5052163e-3, -0.125]) * 9.80665)


@pytest.mark.parametrize(
    "body, message",
    [
        # a two-digit leading mantissa after a split: the exponent had three digits
        ("1.0000000E+1002.0000000E-03 0.0\n", r"line 5: value 1: .*run together"),
        # F fields run together (0.1000000-100 is Fortran's 3-digit exponent form)
        ("0.1000000-100 0.0 0.0\n", r"line 5: value 1: .*'0\.1000000-100'.*run together"),
        ("0.0 1_00 0.0\n", r"line 5: value 2 must be a number; got '1_00'"),
        ("0.0 0.0 1e999\n", r"line 5: value 3 = '1e999' overflows"),
        ("0.0 0.0\n -inf\n", r"line 6: value 3 must be finite; got '-inf'"),
    ],
)
def test_at2_refuses_values_it_cannot_read_exactly(tmp_path, body, message):
    p = tmp_path / "BAD.AT2"
    p.write_text(_at2_text("NPTS=    3, DT=   .0100 SEC", body))
    with pytest.raises(AccelerogramFormatError, match=r"BAD\.AT2, " + message):
        Accelerogram.from_at2(p)


@pytest.mark.parametrize(
    "line4, message",
    [
        ("NPTS= 400.5, DT= .0100 SEC", r"field NPTS must be an integer; got '400\.5'"),
        ("NPTS= 1_00, DT= .0100 SEC", r"field NPTS must be an integer; got '1_00'"),
        ("  3.0   .0100   NPTS, DT", r"field NPTS must be an integer; got '3\.0'"),
        ("NPTS=    3, DT= 1e999 SEC", r"field DT = '1e999' overflows"),
        ("NPTS=    3, DT= nan SEC", r"field DT must be finite; got 'nan'"),
        ("NPTS=    3, DT= 0.0 SEC", r"field DT must be > 0 s"),
        ("NPTS=    3, DT= 1e200 SEC", r"field DT: with dt = 1e\+200 s the integrated ground"
                                       r" motion overflows a float at sample 2 \(line 5"),
    ],
)
def test_at2_header_fields_are_strict(tmp_path, line4, message):
    p = tmp_path / "HDR.AT2"
    p.write_text(_at2_text(line4, "0.0 1.0E-03 2.0E-03\n"))
    with pytest.raises(AccelerogramFormatError, match=r"HDR\.AT2, line 4: " + message) as e:
        Accelerogram.from_at2(p)
    assert e.value.line == 4


def test_at2_size_is_bounded(tmp_path):
    p = tmp_path / "BIG.AT2"
    p.write_text(_at2_text("NPTS=    3, DT=   .0100 SEC", "0.0 1.0E-03 2.0E-03\n"))
    size = p.stat().st_size
    assert len(Accelerogram.from_at2(p, max_bytes=size)) == 3
    with pytest.raises(AccelerogramFormatError, match=r"larger than max_bytes=\d+ bytes"):
        Accelerogram.from_at2(p, max_bytes=size - 1)


def test_direct_record_with_overflowing_motion_is_refused():
    with pytest.raises(ValueError, match="overflows at sample 1 "):
        Accelerogram([0.0, 1.0, 1.0], 1e200)


# ------------------------------------------------------------------------------------------
# text / CSV files and arrays
# ------------------------------------------------------------------------------------------


def test_text_csv_with_header(tmp_path):
    t = 0.02 * np.arange(50) + 1.0
    a = np.sin(t)
    p = tmp_path / "rec.csv"
    rows = [(f"{x:.6f}", f"{y:.12e}") for x, y in zip(t, a, strict=True)]
    p.write_text("time_s,acc_g\n" + "".join(f"{x},{y}\n" for x, y in rows))
    rec = Accelerogram.from_text(p, units="g")
    assert rec.dt == pytest.approx(0.02, rel=1e-12) and rec.t0 == 1.0
    np.testing.assert_allclose(rec.a, a * STANDARD_GRAVITY, rtol=1e-12)
    assert rec.units_in == "g" and rec.name == "rec"
    q = tmp_path / "rec.txt"
    q.write_text("# comment\n" + "".join(f"{x}   {y}\n" for x, y in rows))
    np.testing.assert_allclose(Accelerogram.from_text(q).a, a, rtol=1e-12)
    s = tmp_path / "rec.ssv"
    s.write_text("".join(f"{x};{y}\n" for x, y in rows))
    np.testing.assert_allclose(Accelerogram.from_text(s, delimiter=";").a, a, rtol=1e-12)


def test_text_nonuniform_time_error_and_resampling(tmp_path):
    t = np.array([0.0, 0.1, 0.2, 0.35, 0.4, 0.5])
    a = 2.0 * t  # linear: resampling the piecewise-linear record is exact
    p = tmp_path / "uneven.txt"
    p.write_text("".join(f"{x} {y}\n" for x, y in zip(t, a, strict=True)))
    with pytest.raises(AccelerogramFormatError, match=r"uneven\.txt, line 4: time step not"):
        Accelerogram.from_text(p)
    rec = Accelerogram.from_text(p, resample_dt=0.05)
    assert len(rec) == 11 and rec.dt == 0.05
    np.testing.assert_allclose(rec.a, 2.0 * rec.t, rtol=0, atol=1e-15)
    np.testing.assert_allclose(rec.v, rec.t**2, rtol=0, atol=1e-15)  # v = t², exact


def test_text_malformed(tmp_path):
    p = tmp_path / "bad.txt"
    p.write_text("t a\n0.0 1.0\n0.1 abc\n")
    with pytest.raises(AccelerogramFormatError, match=r"bad\.txt, line 3: column 1 .*'abc'"):
        Accelerogram.from_text(p)
    p.write_text("0.0 1.0\n0.1 2.0\n0.1 3.0\n")
    with pytest.raises(AccelerogramFormatError, match=r"line 3: times must increase"):
        Accelerogram.from_text(p)
    p.write_text("0.0 1.0\n0.1\n")
    with pytest.raises(AccelerogramFormatError, match=r"line 2: expected at least 2 columns"):
        Accelerogram.from_text(p)


def test_text_numeric_first_row_is_data_not_a_header(tmp_path):
    """A first row of numbers is data even with a nan in it: the nan is an error at line 1
    (it used to be skipped as a header, giving 399 of 400 samples and a shifted t0)."""
    p = tmp_path / "nan.csv"
    p.write_text("0.0,nan\n" + "".join(f"{0.01 * k:.2f},{k}\n" for k in range(1, 400)))
    with pytest.raises(AccelerogramFormatError, match=r"nan\.csv, line 1: column 1 must be "
                                                      r"finite; got 'nan'"):
        Accelerogram.from_text(p)
    p.write_text("0.0,1_00\n0.01,2\n")  # Python's float would read 100
    with pytest.raises(AccelerogramFormatError, match=r"line 1: column 1 must be a number; "
                                                      r"got '1_00'"):
        Accelerogram.from_text(p)
    p.write_text("# t, a\n0.0,1\n0.01,2\n0.02,3\n")
    rec = Accelerogram.from_text(p)
    assert len(rec) == 3 and rec.t0 == 0.0
    np.testing.assert_array_equal(rec.a, [1.0, 2.0, 3.0])


@pytest.mark.parametrize(
    "text, kwargs, message",
    [
        ("0.0 1.0\n1e200 2.0\n", {}, r"line 2: column 0 \(the time step\): with dt = 1e\+200"),
        ("-1e308 1.0\n1e308 2.0\n", {}, r"line 2: column 0: the time span"),
        ("0.0 1e308\n1.0 2.0\n", {"units": "g"}, r"line 1: column 1 overflows a float"),
        ("0.0 1.0\n0.1 1e999\n", {}, r"line 2: column 1 = '1e999' overflows"),
        ("0.0 1.0\n1.0 2.0\n", {"resample_dt": 1e-300}, r"line 2: column 0: resampling"),
    ],
)
def test_text_out_of_range_values(tmp_path, text, kwargs, message):
    p = tmp_path / "range.txt"
    p.write_text(text)
    with pytest.raises(AccelerogramFormatError, match=r"range\.txt, " + message):
        Accelerogram.from_text(p, **kwargs)


def test_from_array_units_and_validation():
    rec = Accelerogram.from_array([0.0, 0.5, -0.25], 0.01, units="g", t0=2.0)
    np.testing.assert_allclose(rec.a, [0.0, 0.5 * 9.80665, -0.25 * 9.80665], rtol=1e-15)
    assert rec.t0 == 2.0 and rec.units_in == "g"
    np.testing.assert_allclose(Accelerogram.from_array([1.0, 2.0], 0.1, units="gal").a,
                               [0.01, 0.02])
    with pytest.raises(ValueError, match="units must be one of"):
        Accelerogram.from_array([1.0, 2.0], 0.1, units="ft/s2")
    with pytest.raises(ValueError, match="dt must be a finite time step > 0 s; got -0.1"):
        Accelerogram([1.0, 2.0], -0.1)
    with pytest.raises(ValueError, match="sample 1 is nan"):
        Accelerogram([1.0, np.nan], 0.1)
    with pytest.raises(ValueError, match="1-dimensional"):
        Accelerogram(np.zeros((2, 2)), 0.1)
    with pytest.raises(ValueError, match="at least 2 samples"):
        Accelerogram([1.0], 0.1)
    assert not rec.a.flags.writeable


# ------------------------------------------------------------------------------------------
# three components
# ------------------------------------------------------------------------------------------


def test_ground_motion_bundle():
    x = Accelerogram.paper_cosine(dt=0.01)
    z = _random_record(t0=1.0)
    gm = GroundMotion(x=x, z=z)
    assert set(gm.components) == {"x", "z"} and gm["y"] is None
    t = np.linspace(0.0, 6.0, 101)
    d, v, a = gm.motion(t)
    assert d.shape == (3, 101)
    for row, rec in ((0, x), (2, z)):
        for got, ref in zip((d[row], v[row], a[row]), rec.motion(t), strict=True):
            np.testing.assert_array_equal(got, ref)
    assert np.all(d[1] == 0.0) and np.all(v[1] == 0.0) and np.all(a[1] == 0.0)
    sh = gm.shifted(10.0)
    assert sh["x"].t0 == 10.0 and sh["z"].t0 == 11.0  # relative offset kept
    assert set(gm.tables()) == {"x", "z"} and set(gm.measures()) == {"x", "z"}
    with pytest.raises(ValueError, match="at least one"):
        GroundMotion()
    with pytest.raises(TypeError, match="y must be an Accelerogram"):
        GroundMotion(y=np.zeros(3))
    with pytest.raises(KeyError, match="axis must be one of"):
        gm["w"]
