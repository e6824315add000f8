"""The paper's earthquake on the rotor-on-column model: the engine's moving base (Eq. 12–13)
against Eq. 3 integrated with its printed seismic terms.

Run:  python examples/eq3_seismic_terms.py

Eq. 3 as printed adds C0·ξ + B0·ξ' to the stator equation and c2·ξ + b2·ξ' to the rotor's, as if
the shaft spring and the rotor dampers were anchored to the ground. Fig. 1c has only the column
(c1, b1) touching the ground; the engine moves the base and every other element acts between
bodies, so the ground acceleration enters through the inertia of each mass.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

import mbs
from mbs.models import rotor_column as rc
from mbs.models.rotor_column.parameters import M0_PER_TAU, check_model_params

G = 9.81
AMPLITUDE, OMEGA, DURATION = 0.2 * G * np.pi, np.pi, 5.0  # q̈_ground = 0.2·G·π·cos(π t), 5 s


def ground(t: float) -> tuple[float, float]:
    """Ground displacement [m] and velocity [m/s] of the paper's law (exact integrals)."""
    if t <= 0:
        return 0.0, 0.0
    te = min(t, DURATION)
    v = AMPLITUDE / OMEGA * np.sin(OMEGA * te)
    d = AMPLITUDE / OMEGA**2 * (1 - np.cos(OMEGA * te)) + (v * (t - DURATION) if t > DURATION
                                                           else 0.0)
    return d, v


def printed_eq3(t_end: float, t_eval: np.ndarray):
    """Eq. 3 with its printed seismic terms (absolute coordinates)."""
    p = check_model_params({})  # the model's default parameters
    m1, m2, c1, c2 = p["m1"], p["m2"], p["c1"], p["c2"]
    b1, b2, b3, J, e = p["b1"], p["b2"], p["b3"], p["J_C"], p["e"]
    M0, k_d, k_c = M0_PER_TAU * p["tau"], p["k_d"], p["k_c"]  # drive M0 − k_d·Ω − k_c·Ω² [N·m]

    def f(t, y):
        q1, q2, q3, q4, d1, d2, d3, om = y
        xi, xid = ground(t)
        return [d1, d2, d3, om,
                (-(c1 + c2) * q1 - b1 * d1 + c2 * q2 - c2 * e * np.cos(q4)
                 + (c1 + c2) * xi + (b1 + b2) * xid) / m1,
                (c2 * q1 - c2 * q2 - b2 * d2 + c2 * e * np.cos(q4) + c2 * xi + b2 * xid) / m2,
                (-c2 * q3 - b3 * d3 + c2 * e * np.sin(q4)) / m2,
                (M0 - k_d * om - k_c * om**2 - c2 * e * (q2 - q1) * np.sin(q4)
                 + c2 * e * q3 * np.cos(q4)) / J]

    return solve_ivp(f, (0, t_end), np.zeros(8), t_eval=t_eval, rtol=1e-10, atol=1e-12,
                     method="DOP853")


def main(t_end: float = 12.0) -> dict:
    m = rc.build()
    quake = mbs.prescribed.HarmonicPulse(AMPLITUDE, OMEGA, start=0.0, duration=DURATION)
    mbs.ground.add_ground_motion(m, x=quake)  # the law gives the ground's acceleration [m/s²]
    r = mbs.simulate(m, t_end, dt_out=0.005, rtol=1e-10, atol=1e-12)
    sol = printed_eq3(t_end, r.t)
    xi = np.array([ground(t)[0] for t in r.t])
    out = {
        "engine": {
            "peak_stator_rel_base_m": float(np.abs(r.coord("q1")).max()),
            "peak_rotor_rel_stator_m": float(np.abs(r.coord("q2") - r.coord("q1")).max()),
            "omega_end_rad_s": float(r.coord("q4", 1)[-1]),
            "peak_base_shear_N": float(np.abs(r.reaction("ground.x")).max()),
        },
        "printed_eq3": {
            "peak_stator_rel_base_m": float(np.abs(sol.y[0] - xi).max()),
            "peak_rotor_rel_stator_m": float(np.abs(sol.y[1] - sol.y[0]).max()),
            "omega_end_rad_s": float(sol.y[7, -1]),
        },
    }
    for k, v in out.items():
        print(k, {a: round(b, 5) for a, b in v.items()})
    return out


if __name__ == "__main__":
    main()
