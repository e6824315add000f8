"""The rotor on the elastic column (Fig. 1c) built from engine primitives, against Eq. 3."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import mbs
from mbs.core.entry import evaluate
from mbs.models import rotor_column as rc


def test_engine_terms_equal_hand_coded_eq3(rng):
    for e in (0.002, 0.02):
        cm = rc.build(e=e).compile()
        ws = cm.new_workspace()
        assert cm.q_names == ["q1", "q2", "q3", "q4"]
        for _ in range(20):
            q = rng.normal(size=4) * [0.01, 0.05, 0.05, 10.0]
            v = rng.normal(size=4) * [0.1, 0.5, 0.5, 20.0]
            evaluate(cm, ws, 0.0, q, v, terms_only=True)
            M, B, S = rc.eq3_terms(q, v, {"e": e})
            assert np.abs(ws.M - M).max() <= 1e-12 * np.abs(M).max()
            assert np.abs(ws.B - B).max() <= 1e-12 * np.abs(M).max() * np.abs(v).max() ** 2
            scale = 9.6e6 * 0.05 + 4e5 * 0.05  # the largest elastic force of these states [N]
            assert np.abs(ws.S - S).max() <= 1e-12 * scale


def test_runup_agrees_with_direct_integration_of_eq3():
    r = mbs.simulate(rc.build(), 10.0, dt_out=0.01, rtol=1e-10, atol=1e-12)
    sol = solve_ivp(rc.eq3_rhs(), (0, 10.0), np.zeros(8), method="DOP853", t_eval=r.t,
                    rtol=1e-11, atol=1e-13)
    assert np.abs(r.coord("q4", 1) - sol.y[7]).max() < 1e-6  # rad/s
    assert np.abs(r.coord("q1") - sol.y[0]).max() < 1e-9  # m (q1 peaks near 1e-5 m)
    assert np.abs(r.coord("q2") - sol.y[1]).max() < 1e-8


def test_runup_tau_1_7_nominal_eccentricity_reaches_22_06():
    r = mbs.simulate(rc.build(tau=1.7, e=0.002), 20.0, dt_out=0.01)
    assert r.coord("q4", 1)[-1] == pytest.approx(22.06, abs=0.01)
    s = rc.summary(r, rc._check({}))
    assert s["time_to_pass_omega1"] is not None and not s["captured"]


def test_runup_large_eccentricity_is_captured_at_resonance():
    params = {"tau": 1.7, "e": 0.02}
    r = mbs.simulate(rc.build(**params), 30.0, dt_out=0.01)
    om = r.coord("q4", 1)
    assert om[-1] == pytest.approx(13.21, abs=0.05)
    # stays below ω1 for the whole run: the Sommerfeld effect
    assert om.max() < rc.omega1(params)
    # settled: the last 5 s vary by little
    assert np.ptp(om[r.t > 25.0]) < 0.2


def test_bad_parameters_name_the_parameter():
    with pytest.raises(mbs.ModelError, match="m2"):
        rc.build(m2=-1.0)
    with pytest.raises(mbs.ModelError, match="unknown parameter 'mass'"):
        rc.build(mass=1.0)


def test_analytic_output_reports_column_printed_closed_form_and_fe():
    res = rc.analytic(rc._check({}))
    assert res["omega_col"]["printed"] == 31.44 and res["m_r"]["printed"] == 9700.0
    w1, w2 = res["omega_col"]["fe"]
    assert w1 == pytest.approx(31.33, rel=5e-3) and w2 == pytest.approx(196.4, rel=5e-3)
    m_col = 8100 * np.pi / 4 * (2.0**2 - 1.96**2) * 20.0
    assert res["m_r"]["fe"] == pytest.approx(0.25 * m_col, rel=5e-3)
    assert "finite elements" in rc.format_analytic(res)
