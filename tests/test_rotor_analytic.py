"""Tests of the analytical rotor-on-column model (Jivkov & Zahariev 2016, Eqs. 1-9).

References used, none produced by the code under test:
- the checked numbers of the paper's reading (omega_1,2,3, modal vector, modal masses, nu_1,
  column data) with tolerances at the rounding of the quoted digits;
- textbook closed forms (cantilever eigenvalues, boundary conditions, SDOF resonance peak);
- a second formulation (generalized eigenproblem of K and M);
- direct time integration of the linear 3-DOF system at fixed speed and of the full nonlinear
  Eq. 3 with the rotor angle free (scipy's solve_ivp);
- conservation of energy (dissipated power) and dimensional analysis.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp
from scipy.linalg import eigh

from mbs.flex.fem import tube_section
from mbs.models.rotor_column import equations as ra

P0 = ra.rotor_params()
MD0 = ra.modal_data(P0)


# ---------------------------------------------------------------------------------------------
# Eqs. 1-2: the column
# ---------------------------------------------------------------------------------------------


def test_tube_section_matches_checked_values():
    # Checked values A = 0.12441 m², I = 0.060972 m⁴, column mass 20 154 kg (5 digits quoted).
    sec = tube_section(2.0, 1.96, E=2.1e11, rho=8100.0)
    A, I = sec.A, sec.I
    assert A == pytest.approx(0.12441, rel=5e-5)
    assert I == pytest.approx(0.060972, rel=1e-5)
    assert 8100 * A * 20 == pytest.approx(20154, rel=5e-5)


def test_cantilever_eigenvalues_textbook():
    # Meirovitch: beta_k L = 1.875104, 4.694091, 7.854757 (6 decimals quoted).
    for k, ref in [(1, 1.875104), (2, 4.694091), (3, 7.854757)]:
        assert ra.cantilever_eigenvalue(k) == pytest.approx(ref, abs=1e-6)
    with pytest.raises(ValueError, match="mode"):
        ra.cantilever_eigenvalue(0)


def test_cantilever_mode_shape_satisfies_boundary_conditions():
    # Clamped at 0 (phi = phi' = 0), free at L (phi'' = phi''' = 0) and EI phi'''' = m w² phi.
    # Derivatives by finite differences of step h = 1e-3: errors O(h²) ~ 1e-5 relative to the
    # shape's curvature scale (beta L)² ~ 3.5 -> tolerance 1e-4 on the normalized derivatives.
    h = 1e-3

    def phi(x):
        return float(ra.cantilever_mode_shape(x, 1))

    bl = ra.cantilever_eigenvalue(1)
    assert phi(0.0) == pytest.approx(0.0, abs=1e-12)
    assert (phi(h) - phi(0.0)) / h == pytest.approx(0.0, abs=3e-3)  # O(h) one-sided: phi'' h/2
    d2_tip = (phi(1.0) - 2 * phi(1.0 - h) + phi(1.0 - 2 * h)) / h**2  # O(h) one-sided
    assert d2_tip / bl**2 == pytest.approx(0.0, abs=5e-3)
    x = 0.5
    d4 = (phi(x + 2 * h) - 4 * phi(x + h) + 6 * phi(x) - 4 * phi(x - h) + phi(x - 2 * h)) / h**4
    assert d4 == pytest.approx(bl**4 * phi(x), rel=1e-4)
    assert phi(1.0) == pytest.approx(1.0, rel=1e-14)


def test_column_frequencies_eq1_with_square():
    # Checked: 31.33 and 196.4 rad/s (E = 2.1e11); the printed 31.44 follows from the printed,
    # rounded m0 = 1.0e3 kg/m: 31.45, agreeing to 0.04 %; tolerance 0.05 % (the paper's own
    # intermediate rounding is not known; a different reading of m0 would be off by > 0.3 %).
    sec = tube_section(2.0, 1.96, E=2.1e11, rho=8100.0)
    A, I = sec.A, sec.I
    w = ra.column_frequencies(2.1e11, I, 8100 * A, 20.0)
    assert w[0] == pytest.approx(31.33, abs=0.005)
    assert w[1] == pytest.approx(196.4, abs=0.05)
    w_printed_m0 = ra.column_frequencies(2.1e11, I, 1.0e3, 20.0)
    assert w_printed_m0[0] == pytest.approx(ra.PRINTED["omega_col1"], rel=5e-4)
    # Without the square (the printed coefficients) the frequency would be 16.7 rad/s.
    assert 1.875 * math.sqrt(2.1e11 * I / (8100 * A * 20.0**4)) < 0.6 * w[0]


def test_reduced_tip_mass_is_quarter_of_column():
    # Independent: integral of phi² over the cantilever by quad, and the identity 1/4.
    integral, _ = quad(lambda x: float(ra.cantilever_mode_shape(x, 1)) ** 2, 0.0, 1.0)
    assert integral == pytest.approx(0.25, rel=1e-10)
    m_col = 20154.0
    # Midpoint rule with 2000 lumps: error O(1/n²) ~ 1e-7 relative.
    assert ra.reduced_tip_mass(m_col) == pytest.approx(0.25 * m_col, rel=1e-6)
    r = ra.analyze()
    assert r["m_r"]["computed"] == pytest.approx(5038, abs=1)
    assert r["m_r"]["ratio_printed_to_computed"] == pytest.approx(1.925, abs=0.005)
    # The paper's c1 = 9.6e6 N/m is m_r,printed * omega_col1,printed² (1 % as quoted).
    assert r["c1_column"]["m_r_printed_omega_col1_printed_sq"] == pytest.approx(9.6e6, rel=1e-2)
    assert r["c1_column"]["three_EI_over_L3"] == pytest.approx(4.80e6, rel=1e-3)


# ---------------------------------------------------------------------------------------------
# Eqs. 4-5, 8: spectrum and modal data
# ---------------------------------------------------------------------------------------------


def test_spectrum_matches_checked_values_and_eigenproblem():
    # Checked (3 decimals quoted): 15.364, 29.108, 15.811 rad/s.
    w = ra.natural_frequencies(12000, 1600, 9.6e6, 4.0e5)
    assert w == pytest.approx([15.364, 29.108, 15.811], abs=5e-4)
    # Second formulation: generalized eigenproblem K u = w² M u of the full 3-DOF system.
    K = np.array([[9.6e6 + 4e5, -4e5, 0], [-4e5, 4e5, 0], [0, 0, 4e5]])
    M = np.diag([12000.0, 1600.0, 1600.0])
    lam = eigh(K, M, eigvals_only=True)
    assert np.sort(w) == pytest.approx(np.sqrt(lam), rel=1e-12)


def test_modal_vectors_masses_and_damping_match_checked_values():
    u, M, nu = MD0.u, MD0.M, MD0.nu
    assert u[0, :2] == pytest.approx([1.0, 17.92], abs=5e-3)
    assert M[0] == pytest.approx(5.257e5, abs=0.0005e5)
    assert M[1] == pytest.approx(1.228e4, abs=0.0005e4)
    assert M[2] == 1600.0
    assert nu[0] == pytest.approx(0.219, abs=5e-4)
    # Each modal vector solves (K - w² M) u = 0 (relative to the norm of K u).
    K = np.array([[9.6e6 + 4e5, -4e5, 0], [-4e5, 4e5, 0], [0, 0, 4e5]])
    Mm = np.diag([12000.0, 1600.0, 1600.0])
    for i in range(3):
        r = (K - MD0.omega[i] ** 2 * Mm) @ u[i]
        assert np.linalg.norm(r) <= 1e-10 * np.linalg.norm(K @ u[i])


def test_nu1_comes_from_the_shaft_damper():
    # nu_1 = 0.22 is reproduced by the shaft damper b2 through u_21² (the printed b1/(2 M1)
    # is 0.0095 1/s). The second curve of Fig. 3, nu_1 = 0.16, needs b2 = 8.0e3 N·s/m.
    md_b2_only = ra.modal_data(P0._replace(b1=1e-9))
    assert md_b2_only.nu[0] == pytest.approx(0.219, abs=1e-3)
    assert P0.b1 / (2 * MD0.M[0]) == pytest.approx(0.0095, abs=1e-4)
    assert ra.modal_data(P0._replace(b2=8.0e3)).nu[0] == pytest.approx(0.16, abs=5e-3)


def test_interlacing_of_constrained_frequency():
    # Rayleigh's constraint theorem: holding q1 (omega_3 = sqrt(c2/m2)) gives a frequency
    # between omega_1 and omega_2, for any positive data.
    rng = np.random.default_rng(1)
    for _ in range(50):
        m1, m2, c1, c2 = 10 ** rng.uniform(2, 5, 4)
        w = ra.natural_frequencies(m1, m2, c1, c2)
        assert w[0] < w[2] < w[1]


def test_corrected_eq7_is_independent_of_mode_normalization():
    # Eq. 7 as corrected depends on f4 g_i f_i = f4² g_i² / M_i, invariant to scaling u_i;
    # the printed form (no g_i) scales as 1/s and so cannot be right for the X modes.
    s = 3.7
    u = MD0.u * s
    M = ra.modal_masses(P0.m1, P0.m2, u)
    f = ra.modal_forcing(P0.c2, P0.e, u, M)
    g = u[:, 1] - u[:, 0] + u[:, 2]
    Om = np.linspace(10, 35, 7)
    for i in range(3):
        ref = ra.averaged_resistance(Om, MD0.omega[i], MD0.f[i], MD0.g[i], MD0.f4, MD0.nu[i])
        new = ra.averaged_resistance(Om, MD0.omega[i], f[i], g[i], MD0.f4, MD0.nu[i])
        assert new == pytest.approx(ref, rel=1e-12)
        printed_ratio = f[i] / MD0.f[i]  # the printed form scales with f_i alone
        assert printed_ratio == pytest.approx(1 / s, rel=1e-12)


def test_eq6_matches_exact_sdof_near_resonance():
    # q3 obeys exactly the SDOF m2 q3'' + b3 q3' + c2 q3 = c2 e sin(Omega t). Its exact peak is
    # f/(2 w² nu sqrt(1 - nu²)) (closed form), so the averaged peak a3 = f/(2 w² nu) is low by
    # the factor sqrt(1 - nu²); at z = 1 the two agree exactly in the limit used by averaging:
    # |Q3(w3)| = f/(2 w² nu) exactly.
    for b3 in (2e3, 11e3, 30e3):
        p = P0._replace(b3=b3)
        md = ra.modal_data(p)
        w3, nu3, f3 = md.omega[2], md.nu[2], md.f[2]
        a3 = float(ra.averaged_amplitude(w3, w3, f3, nu3))
        assert ra.steady_state_amplitudes(w3, p)["q3"] == pytest.approx(a3, rel=1e-12)
        Om = np.linspace(0.5 * w3, 1.5 * w3, 200001)
        peak = ra.steady_state_amplitudes(Om, p)["q3"].max()
        # Grid step 4e-5 w3 around a peak of width nu: peak sampling error < 1e-8.
        assert peak == pytest.approx(a3 / math.sqrt(1 - nu3**2), rel=1e-7)


# ---------------------------------------------------------------------------------------------
# Exact steady state
# ---------------------------------------------------------------------------------------------


def _linear_rhs(p, Omega):
    M = np.array([p.m1, p.m2, p.m2])
    K = np.array([[p.c1 + p.c2, -p.c2, 0.0], [-p.c2, p.c2, 0.0], [0.0, 0.0, p.c2]])
    b = np.array([p.b1, p.b2, p.b3])
    f4 = p.c2 * p.e

    def rhs(t, y):
        q, v = y[:3], y[3:]
        c, s = math.cos(Omega * t), math.sin(Omega * t)
        force = f4 * np.array([-c, c, s]) - K @ q - b * v
        return np.concatenate([v, force / M])

    A = np.block([[np.zeros((3, 3)), np.eye(3)], [-K / M[:, None], -np.diag(b / M)]])
    return rhs, A


@pytest.mark.parametrize("zeta", [0.7, 1.0, 1.05, 29.108 / 15.364])
def test_phasors_and_mean_torque_against_time_integration(zeta):
    # Integrate M q'' + C q' + K q = forcing(q4 = Omega t) from rest until the transient has
    # decayed by e^-20 (time from the slowest eigenvalue of the state matrix), then take the
    # Fourier coefficient of q over 10 revolutions and the mean of L_vib. Integration with
    # rtol 1e-10 and the e^-20 transient make both errors < 1e-7 relative: tolerance 1e-6.
    p = P0
    Omega = zeta * MD0.omega[0]
    rhs, A = _linear_rhs(p, Omega)
    decay = -np.max(np.linalg.eigvals(A).real)
    T_rev = 2 * math.pi / Omega
    t0 = 20.0 / decay
    t1 = t0 + 10 * T_rev
    sol = solve_ivp(rhs, (0.0, t1), np.zeros(6), method="DOP853", rtol=1e-10, atol=1e-13,
                    dense_output=True)
    assert sol.success
    t = t0 + np.arange(2000) * (10 * T_rev / 2000)  # uniform over whole periods
    q = sol.sol(t)[:3]
    Q_num = 2.0 * np.mean(q * np.exp(-1j * Omega * t), axis=1)
    Q = ra.steady_state_phasors(Omega, p)
    assert np.abs(Q_num - Q).max() <= 1e-6 * np.abs(Q).max()
    L = -p.c2 * p.e * (q[1] - q[0]) * np.sin(Omega * t) + p.c2 * p.e * q[2] * np.cos(Omega * t)
    assert L.mean() == pytest.approx(float(ra.vibration_torque_mean(Omega, p)), rel=1e-6)


def test_energy_balance_and_sign_of_vibration_torque():
    # In the steady state the power the rotor gives the structure, -<L_vib> Omega, is the
    # power the dampers dissipate (an identity; only rounding, 1e-12).
    Om = np.linspace(0.1, 80.0, 4001)
    for p in (P0, P0._replace(b1=50e3, b2=3e3, b3=20e3, e=0.03)):
        L = ra.vibration_torque_mean(Om, p)
        assert np.all(L < 0.0)
        assert -L * Om == pytest.approx(ra.dissipated_power_mean(Om, p), rel=1e-11)


def test_exact_slope_matches_finite_difference():
    # Central difference with h = 1e-5 rad/s: truncation h² ΔL''' ~ 1e-7 of the slope scale.
    Om = np.array([5.0, 14.0, 15.4, 16.0, 22.0, 29.1, 29.5, 40.0])
    h = 1e-5
    fd = (ra.vibration_resistance_exact(Om + h, P0) - ra.vibration_resistance_exact(Om - h, P0))
    fd /= 2 * h
    scale = np.abs(fd).max()
    assert ra.vibration_resistance_exact_slope(Om, P0) == pytest.approx(fd, abs=1e-6 * scale)
    fd_a = (ra.vibration_resistance_averaging(Om + h, P0)
            - ra.vibration_resistance_averaging(Om - h, P0)) / (2 * h)
    assert ra.vibration_resistance_averaging_slope(Om, P0) == pytest.approx(
        fd_a, abs=1e-6 * np.abs(fd_a).max())


def test_amplitudes_limits():
    # Omega -> 0: the structure is quasi-static, q2 - q1 = e cos q4, q3 = e sin q4 (the shaft
    # is not deflected but for the damping lag); at high speed the rotor mass centre stays
    # still (|q2|, |q3| -> 0) and the shaft deflection is e. Tolerances: the O(Omega²) and
    # O(1/Omega²) remainders (Omega = 1e-3 and 1e4 rad/s).
    lo = ra.steady_state_amplitudes(1e-3, P0)
    assert lo["rel_x"] == pytest.approx(P0.e, rel=1e-6)
    assert lo["rel_y"] == pytest.approx(P0.e, rel=1e-6)
    # the shaft lags by the damping force only: deflection ~ Omega b e / c2 (b = b2 = b3)
    assert lo["shaft_max"] == pytest.approx(1e-3 * P0.b2 * P0.e / P0.c2, rel=1e-3)
    hi = ra.steady_state_amplitudes(1e4, P0)
    assert hi["q2"] < 1e-4 * P0.e and hi["q3"] < 1e-4 * P0.e
    assert hi["shaft_max"] == pytest.approx(P0.e, rel=1e-4)


# ---------------------------------------------------------------------------------------------
# Stationary regimes, capture and jumps
# ---------------------------------------------------------------------------------------------


def _eq3_rhs(p, tau_of_t):
    """Full nonlinear Eq. 3 (ground at rest), state (q1, q2, q3, q4, q1', q2', q3', q4')."""

    def rhs(t, y):
        q1, q2, q3, q4, v1, v2, v3, W = y
        s, c = math.sin(q4), math.cos(q4)
        a1 = (-(p.c1 + p.c2) * q1 + p.c2 * q2 - p.b1 * v1 - p.c2 * p.e * c) / p.m1
        a2 = (p.c2 * q1 - p.c2 * q2 - p.b2 * v2 + p.c2 * p.e * c) / p.m2
        a3 = (-p.c2 * q3 - p.b3 * v3 + p.c2 * p.e * s) / p.m2
        L = -p.c2 * p.e * (q2 - q1) * s + p.c2 * p.e * q3 * c
        aW = (p.M0_per_tau * tau_of_t(t) - p.k_d * W - p.k_c * W * W + L) / p.J_C
        return [v1, v2, v3, W, a1, a2, a3, aW]

    return rhs


def _run(p, tau_of_t, t_end, W0=0.0, **kw):
    return solve_ivp(_eq3_rhs(p, tau_of_t), (0.0, t_end), [0, 0, 0, 0, 0, 0, 0, W0],
                     method="DOP853", rtol=1e-8, atol=1e-10, **kw)


def test_nominal_eccentricity_passes_resonance_for_every_tau():
    # Checked fact: with e = 0.002 m the rotor passes resonance for every tau in 1.7...17.
    for tau in np.linspace(1.7, 17.0, 10):
        regs = ra.stationary_regimes(P0._replace(tau=float(tau)))
        assert len(regs) == 1 and regs[0]["stable"]
        assert regs[0]["omega"] > MD0.omega[0]
    r = ra.analyze(tau=1.7)
    assert r["captured"] is False
    # tau = 1.7 reaches 22.06 rad/s at t = 20 s and is still accelerating: the stationary
    # regime lies above, within 0.5 %.
    w = r["stationary"][0]["omega"]
    assert 22.06 < w < 22.06 * 1.005


def test_large_eccentricity_is_captured_near_13_2():
    # Checked fact: e = 0.02 m, tau = 1.7: the run-up stays captured at 13.2 rad/s < omega_1.
    r = ra.analyze(e=0.02, tau=1.7)
    assert len(r["stationary"]) == 1
    reg = r["stationary"][0]
    assert reg["stable"]
    assert reg["omega"] == pytest.approx(13.2, rel=5e-3)
    assert reg["omega"] < r["omega"][0]
    assert r["captured"] is True


def test_stationary_regime_against_nonlinear_run_up():
    # The full Eq. 3 with q4 free, run up from rest for 30 s: the mean speed of the last 5 s
    # equals the exact stationary regime. The speed ripple (2 Omega torque terms over J_C,
    # ~1e-2 rad/s) averages out; the residual transient decays as e^-(t/3 s): tolerance 1e-4.
    p = P0._replace(e=0.02, tau=1.7)
    sol = _run(p, lambda t: p.tau, 30.0, dense_output=True)
    W = sol.sol(np.linspace(25.0, 30.0, 20001))[7]
    w_star = ra.stationary_regimes(p)[0]["omega"]
    assert W.mean() == pytest.approx(w_star, rel=1e-4)


def test_coexisting_regimes_and_their_stability():
    # tau = 2.0, e = 0.02: three regimes, stable-unstable-stable. Nonlinear runs from rest and
    # from 26 rad/s end on the lower and the upper one (tolerance 1e-3: 30 s of settling).
    p = P0._replace(e=0.02, tau=2.0)
    regs = ra.stationary_regimes(p)
    assert [r["stable"] for r in regs] == [True, False, True]
    for W0, target in ((0.0, regs[0]["omega"]), (26.0, regs[2]["omega"])):
        sol = _run(p, lambda t: p.tau, 30.0, W0=W0, dense_output=True)
        W = sol.sol(np.linspace(27.0, 30.0, 6001))[7]
        assert W.mean() == pytest.approx(target, rel=1e-3)
    cx = ra.coexistence_ranges(p)[0]
    assert cx["tau_min"] < 2.0 < cx["tau_max"] and cx["max_regimes"] == 3
    # Just outside the range a single regime is left (tau_min, tau_max are its ends).
    for tau in (0.999 * cx["tau_min"], 1.001 * cx["tau_max"]):
        assert len(ra.stationary_regimes(p._replace(tau=tau))) == 1


def test_jump_tau_against_slow_ramps_of_the_nonlinear_system():
    # Ramp tau slowly in the full Eq. 3 and record where the speed crosses a level between the
    # branches. Slow passage through a fold delays the jump by C r^(2/3) (r the ramp rate,
    # saddle-node normal form) and the transit to the level adds D r, so three rates fit
    # tau(r) = tau_fold + C r^(2/3) + D r. The fit from rates (8, 4, 2)e-3 and from (4, 2, 1)e-3
    # differ by < 0.002 in tau (the neglected higher orders): tolerance 0.005 (0.25 % of tau).
    p = P0._replace(e=0.02)
    sweeps = ra.jump_points(p)
    jump = {"up": sweeps["up"][0], "down": sweeps["down"][-1]}
    assert jump["up"]["resonances"] == jump["down"]["resonances"] == [1, 3]
    rates = np.array([0.008, 0.004, 0.002])
    fit = np.c_[np.ones(3), rates ** (2.0 / 3.0), rates]
    for key, tau0, W0, sign, level in (("up", 2.12, 0.0, 1.0, 20.5),
                                       ("down", 1.93, 21.0, -1.0, 17.0)):
        crossings = []
        for rate in rates:
            def tau_of_t(t, tau0=tau0, rate=rate, sign=sign):
                return tau0 + sign * rate * t

            def event(t, y, level=level):
                return y[7] - level

            event.terminal = True
            sol = _run(p, tau_of_t, 0.25 / rate, W0=W0, events=event)
            assert sol.t_events[0].size == 1
            crossings.append(tau_of_t(sol.t_events[0][0]))
        tau_extrap = np.linalg.solve(fit, crossings)[0]
        assert tau_extrap == pytest.approx(jump[key]["tau"], abs=5e-3)
    # The speeds after the jumps are stationary regimes at the jump tau on the other branch.
    for key in ("up", "down"):
        j = jump[key]
        regs = ra.stationary_regimes(p._replace(tau=j["tau"]))
        assert min(abs(r["omega"] - j["omega_after"]) for r in regs) < 1e-6
    assert jump["up"]["omega_after"] > jump["down"]["omega_before"]
    assert jump["down"]["omega_after"] < jump["up"]["omega_before"]


def test_averaging_agrees_with_exact_for_light_damping():
    # With small nu the near-resonance expansion (error O(nu)) and the mode overlap vanish:
    # at b2 = b3 = 1e3 (nu ~ 0.02) the summed Eq. 7 peak and the jump tau match the exact ones
    # to 1 % (measured 0.0 % and 0.003 %); at the paper's nu = 0.22 the single-term Eq. 7 at
    # omega_1 misses the overlapping omega_3 term and gives about half the exact resistance.
    p = P0._replace(b2=1e3, b3=1e3, e=0.02)
    md = ra.modal_data(p)
    Om = np.linspace(0.5 * md.omega[0], 1.5 * md.omega[0], 40001)
    ex = ra.vibration_resistance_exact(Om, p).max()
    av = ra.vibration_resistance_averaging(Om, p).max()
    assert av == pytest.approx(ex, rel=1e-2)
    je, ja = ra.jump_points(p)["up"][0], ra.jump_points(p, ra.AVERAGING)["up"][0]
    assert ja["tau"] == pytest.approx(je["tau"], rel=1e-2)
    r = ra.analyze(e=0.02)
    single = r["resistance_at_resonance"]["averaging_single"][0]
    exact = r["resistance_at_resonance"]["exact"][0]
    assert 0.4 < single / exact < 0.6


def test_critical_eccentricity_marks_birth_of_folds():
    # Below e_crit no fold in the first resonance zone, just above it a fold pair exists.
    zone = (5.0, 25.0)
    ec = ra.critical_eccentricity(P0, omega_range=zone)
    assert 0.002 < ec["e"] < 0.02
    assert not ra.fold_points(P0._replace(e=0.995 * ec["e"]), omega_max=zone[1])
    assert len(ra.fold_points(P0._replace(e=1.005 * ec["e"]), omega_max=zone[1])) == 2


# ---------------------------------------------------------------------------------------------
# Units: every output converts as its dimension says
# ---------------------------------------------------------------------------------------------

# (mass, length, time) exponents of the parameters.
DIM_PARAMS = {
    "m1": (1, 0, 0), "m2": (1, 0, 0), "c1": (1, 0, -2), "c2": (1, 0, -2),
    "b1": (1, 0, -1), "b2": (1, 0, -1), "b3": (1, 0, -1), "J_C": (1, 2, 0), "e": (0, 1, 0),
    "tau": (0, 0, 0), "M0_per_tau": (1, 2, -2), "k_d": (1, 2, -1), "k_c": (1, 2, 0),
    "L": (0, 1, 0), "rho": (1, -3, 0), "D0": (0, 1, 0), "D1": (0, 1, 0), "E": (1, -1, -2),
    "m_star": (1, 0, 0),
}
UNITS = (3.7, 0.23, 1.9)  # new units of mass [kg], length [m], time [s]: awkward on purpose


def _convert(value, dim):
    mu, lam, th = UNITS
    return value / (mu ** dim[0] * lam ** dim[1] * th ** dim[2])


def test_outputs_scale_with_their_units():
    base = {"e": 0.02}
    r1 = ra.analyze(base)
    params = {k: _convert(v, DIM_PARAMS[k]) for k, v in r1["params"].items()}
    r2 = ra.analyze(params)
    inv_t, mass, acc, length, torque = (0, 0, -1), (1, 0, 0), (0, 1, -2), (0, 1, 0), (1, 2, -2)
    checks = [
        (r1["omega"], r2["omega"], inv_t),
        (r1["modal_mass"], r2["modal_mass"], mass),
        (r1["n"], r2["n"], inv_t),
        (r1["nu"], r2["nu"], (0, 0, 0)),
        (r1["f"], r2["f"], acc),
        (r1["omega_col"]["computed"], r2["omega_col"]["computed"], inv_t),
        ([r1["m_r"]["computed"]], [r2["m_r"]["computed"]], mass),
        (r1["resistance_at_resonance"]["exact"], r2["resistance_at_resonance"]["exact"], torque),
        (r1["resistance_at_resonance"]["averaging_sum"],
         r2["resistance_at_resonance"]["averaging_sum"], torque),
    ]
    for s1, s2 in zip(r1["stationary"] + r1["stationary_averaging"],
                      r2["stationary"] + r2["stationary_averaging"], strict=True):
        checks.append(([s1["omega"]], [s2["omega"]], inv_t))
        checks.append(([s1["resistance"]], [s2["resistance"]], torque))
        checks.append((list(s1["amplitudes"].values()), list(s2["amplitudes"].values()), length))
    for key in ("up", "down"):
        assert len(r1["jumps_all"][key]) == len(r2["jumps_all"][key]) == 2
        for j1, j2 in zip(r1["jumps_all"][key], r2["jumps_all"][key], strict=True):
            checks.append(([j1["tau"]], [j2["tau"]], (0, 0, 0)))
            checks.append(([j1["omega_before"], j1["omega_after"]],
                           [j2["omega_before"], j2["omega_after"]], inv_t))
    for c1, c2 in zip(r1["coexistence"], r2["coexistence"], strict=True):
        checks.append(([c1["tau_min"], c1["tau_max"]], [c2["tau_min"], c2["tau_max"]], (0, 0, 0)))
    for v1, v2, dim in checks:
        assert np.asarray(v2) == pytest.approx([_convert(x, dim) for x in v1], rel=1e-8)


def test_unit_check_catches_the_printed_eq6():
    # The printed Eq. 6 (2 omega_i instead of 2 omega_i²) does not convert as a length: the
    # same check applied to it fails by the factor of the time unit.
    md = MD0
    z = 0.97

    def printed(w, f, nu):
        return f / (2 * w * math.sqrt((1 - z) ** 2 + nu**2))

    w2, f2 = _convert(md.omega[0], (0, 0, -1)), _convert(md.f[0], (0, 1, -2))
    a_new_units = printed(w2, f2, md.nu[0])
    a_converted = _convert(printed(md.omega[0], md.f[0], md.nu[0]), (0, 1, 0))
    assert a_new_units / a_converted == pytest.approx(UNITS[2], rel=1e-12)
    good = float(ra.averaged_amplitude(z * w2, w2, f2, md.nu[0]))
    ref = _convert(float(ra.averaged_amplitude(z * md.omega[0], md.omega[0], md.f[0],
                                               md.nu[0])), (0, 1, 0))
    assert good == pytest.approx(ref, rel=1e-12)


# ---------------------------------------------------------------------------------------------
# Interface
# ---------------------------------------------------------------------------------------------


def test_analyze_is_json_ready_and_complete():
    r = ra.analyze(e=0.02)
    text = json.dumps(r)
    assert json.loads(text) == r
    for key in ("omega", "modes", "modal_mass", "nu", "omega_col", "m_r", "stationary",
                "jumps", "captured"):
        assert key in r
    assert set(r["jumps"]) == {"up", "down"}
    assert set(r["jumps"]["up"]) == {"tau", "omega_before", "omega_after"}
    assert r["omega_col"]["printed"] == 31.44 and r["m_r"]["printed"] == 9.7e3
    assert ra.analyze()["jumps"] == {"up": None, "down": None}
    for reg in r["stationary"]:
        assert set(reg) >= {"omega", "stable", "vibration_torque", "amplitudes"}


def test_parameter_validation():
    with pytest.raises(ValueError, match=r"unknown parameter.*'foo'.*valid names.*'m1'"):
        ra.analyze(foo=1.0)
    with pytest.raises(ValueError, match=r"'m1'.*mass.*> 0.*-3"):
        ra.analyze(m1=-3.0)
    with pytest.raises(ValueError, match=r"'c2'.*stiffness"):
        ra.analyze({"c2": 0.0})
    with pytest.raises(ValueError, match=r"'e'.*>= 0"):
        ra.rotor_params(e=-0.1)
    with pytest.raises(TypeError, match=r"'b1'.*real number"):
        ra.rotor_params(b1="10e3")
    with pytest.raises(TypeError, match=r"'tau'.*real number"):
        ra.rotor_params(tau=True)
    with pytest.raises(ValueError, match=r"'D1'.*smaller than 'D0'"):
        ra.column_params(D1=2.5)
    with pytest.raises(ValueError, match=r"'k_d' and 'k_c'"):
        ra.rotor_params(k_d=0.0, k_c=0.0)


def test_format_report_and_plot(tmp_path):
    r = ra.analyze(e=0.02)
    text = ra.format_report(r)
    assert "CAPTURED" in text and f"{r['stationary'][0]['omega']:.4f}" in text
    assert f"{r['jumps']['up']['tau']:.4f}" in text
    pytest.importorskip("matplotlib")
    path = ra.plot_sommerfeld({"e": 0.02}, str(tmp_path / "fig3.png"))
    with open(path, "rb") as fh:
        assert fh.read(8) == b"\x89PNG\r\n\x1a\n"
