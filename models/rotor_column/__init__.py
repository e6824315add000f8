"""The paper's analytical system (Fig. 1c, Eq. 3): an eccentric rotor on an elastic column.

Built from the engine's primitives, not by typing Eq. 3:

- ``stator``: point mass m1 (reduced column mass plus gondola) on a prismatic joint along X
  (coordinate ``q1``), held by the column spring c1 and damper b1 (a coordinate spring–damper);
- ``rotor_x`` → ``rotor_y``: massless frames on prismatic joints along X and Y (``q2``, ``q3``:
  the rotor mass-centre displacement), with dampers b2, b3 on the absolute rates;
- ``rotor``: a rigid disc of mass m2 and polar inertia J_C on a revolute joint about Z (``q4``),
  its frame at the mass centre;
- the elastic shaft: a spring of stiffness c2 (per axis, X and Y) from the stator point to the
  rotor point that lies at distance ``e`` from the mass centre (the eccentricity);
- the drive: torque M_d(Ω) − M_c(Ω) = M0 − 12·Ω − 0.5·Ω² on ``q4`` (Eq. 9), M0 = 300·τ.

Its potential is V = ½c1·q1² + ½c2·[(q2 − q1 − e·cos q4)² + (q3 − e·sin q4)²], whose Lagrange
equations are Eq. 3 with ξ = η = 0 (see ``eq3_rhs``). Parameters carry the corrected values of
the paper's data (notably c2 = 4e5 N/m, not the printed 0.4e4). Gravity is left out, as in Eq. 3.

``PARAMETERS`` and the rule each parameter must meet (``RULES``) are defined once, in
``parameters`` (read also by the analytical model, ``equations``), beside ``PAPER_DATA``, the
fixed data of the paper that only the analytical model takes; ``FIGURES`` gives the unit and
meaning of each figure of :func:`summary`, ``SUMMARY_KEYS`` the figures that a sweep reports by
default.
"""

from __future__ import annotations

import numpy as np

import mbs
from mbs.base.files import write_atomic

from . import equations
from .parameters import M0_PER_TAU, PAPER_DATA, PARAMETERS, RULES, SHARED_KEYS
from .parameters import check_model_params as _check

__all__ = ["COORDS", "FIGURES", "PAPER_DATA", "PARAMETERS", "RULES", "SCENARIOS", "SUMMARY_KEYS",
           "analytic", "build", "eq3_rhs", "eq3_terms", "format_analytic", "omega1", "plots",
           "prepare", "summary"]


#: The runs of a parameter sweep (``mbs sweep``): dop853 at rtol 1e-4 keeps the final speed
#: Ω within 1e-3 rad/s of a tight reference (DOP853 at rtol 1e-12) over the drive levels
#: τ = 1.7…17 and eccentricities e = 0.002…0.02 m of 30 s run-ups (at most 3e-4 rad/s,
#: ``benchmarks/bench_sweep.py --check``), at fewer evaluations than ``mbs run``'s default
#: rtol 1e-6 (a quarter of those at the former 1e-8); samples every 10 ms (the scenario's 5 ms
#: halved) keep the peaks of :func:`summary` within 1.2 % (|q1|) and 0.1 % (the rotor relative
#: to the stator) of theirs, the time Ω passes ω1 within 5 ms, and the captured flag; a case
#: integrates in one call (``chunks`` 1: no progress bar to update), its samples' q̈ are not
#: evaluated (``accelerations`` False: :func:`summary` reads q and q̇ only), and it runs the
#: model's specialised right-hand side (``specialise``: one generated function for all the
#: cases of a grid, each with its own numbers; the steps of the generic path to round-off).
SWEEP = {"method": "dop853", "rtol": 1e-4, "atol": 1e-6, "dt_out": 0.01, "chunks": 1,
         "accelerations": False, "specialise": True}

SCENARIOS = {
    "runup": {
        "description": "run-up from rest under M_d(Ω) − M_c(Ω) (Fig. 5)",
        "t_end": 20.0,
        "dt_out": 0.005,
        "sweep": SWEEP,
    },
    "earthquake": {
        "description": "the paper's ground shaking 0.2·G·π·cos(π t) along X for 5 s from "
                       "quake_start, during the run-up (ground as a prescribed coordinate)",
        "t_end": 20.0,
        "dt_out": 0.005,
        "sweep": SWEEP,
    },
    "captured": {
        "description": "run-up with e = 0.02 m: captured at the first resonance (Sommerfeld)",
        "t_end": 30.0,
        "dt_out": 0.005,
        "params": {"e": 0.02},
        "sweep": SWEEP,
    },
}

COORDS = ("q1", "q2", "q3", "q4")

#: Summary figures (keys of :func:`summary`) that a parameter sweep reports by default: the
#: first is the figure plotted over the grid, the second the flag that marks a grid point.
SUMMARY_KEYS = ("omega_final", "captured")

#: Units and meaning of the figures of :func:`summary` (``mbs run`` prints them so); the third
#: item, when given, says what an absent figure (None) means.
FIGURES: dict[str, tuple[str, ...]] = {
    "omega_final": ("rad/s", "rotor speed Ω at the end"),
    "omega_1": ("rad/s", "first natural frequency ω1 (Eq. 4)"),
    "max_abs_q1": ("m", "peak |q1|: stator (column top) displacement along X"),
    "max_abs_q2": ("m", "peak |q2|: rotor mass-centre displacement along X"),
    "max_abs_q3": ("m", "peak |q3|: rotor mass-centre displacement along Y"),
    "max_rotor_relative_displacement": ("m", "peak rotor displacement relative to the stator"),
    "time_to_pass_omega1": ("s", "when Ω first exceeds ω1", "not reached (Ω stays below ω1)"),
    "captured": ("-", "whether Ω stayed below ω1 to the end (captured at the resonance)"),
}


def build(*, visuals: bool = True, **params) -> mbs.Model:
    """The Fig. 1c system from engine primitives; see the module docstring and PARAMETERS.
    ``visuals=False`` leaves out the visual geometry (a run that is not looked at: a sweep's
    case); the dynamics are the same."""
    p = _check(params)
    m = mbs.Model("rotor_column", gravity=(0.0, 0.0, 0.0))
    m.params = dict(p)
    m.add_body("stator", mass=p["m1"], joint=mbs.Prismatic(axis=(1, 0, 0), names=("q1",)))
    m.add_body("rotor_x", mass=0.0, joint=mbs.Prismatic(axis=(1, 0, 0), names=("q2",)))
    m.add_body("rotor_y", mass=0.0, parent="rotor_x",
               joint=mbs.Prismatic(axis=(0, 1, 0), names=("q3",)))
    # Thin disc about Z: polar J_C, diametral J_C/2 (the diametral value does not enter the
    # planar motion).
    m.add_body("rotor", mass=p["m2"], inertia=np.diag([p["J_C"] / 2, p["J_C"] / 2, p["J_C"]]),
               parent="rotor_y",
               joint=mbs.Revolute(axis=(0, 0, 1), names=("q4",), qd0=p["omega0"]))
    m.add_point("shaft_stator", "stator")
    # The shaft attaches at distance e from the rotor's mass centre (V of PAPER.md).
    m.add_point("shaft_rotor", "rotor", (-p["e"], 0.0, 0.0))
    m.add_spring_damper("shaft", "shaft_stator", "shaft_rotor",
                        stiffness=(p["c2"], p["c2"], 0.0))
    m.add_coordinate_spring("column", "q1", stiffness=p["c1"], damping=p["b1"])
    m.add_coordinate_spring("damper_x", "q2", damping=p["b2"])
    m.add_coordinate_spring("damper_y", "q3", damping=p["b3"])
    m.add_coordinate_force("drive", "q4", (M0_PER_TAU * p["tau"], -p["k_d"], -p["k_c"]))
    if visuals:
        _add_visuals(m)
    return m


def _add_visuals(m: mbs.Model) -> None:
    """Stator block on a stub of the column, the rotor disc (generated) with its hub."""
    from mbs.viz import geometry  # trimesh: only for a model that is looked at

    def below(z):
        t = np.eye(4)
        t[2, 3] = z
        return t

    m.add_visual("stator", geometry.box([0.5, 0.5, 0.3]), color=(0.55, 0.57, 0.62),
                 origin=below(-0.2))
    m.add_visual("stator", geometry.tube(0.3, 0.22, 1.4), color=(0.82, 0.82, 0.84),
                 origin=below(-1.05))
    m.add_visual("rotor", None)
    m.add_visual("rotor", geometry.cylinder(0.04, 0.12), color=(0.25, 0.25, 0.27),
                 origin=below(-0.06))


def prepare(model: mbs.Model, scenario: str, params: dict) -> None:
    """Scenario set-up: the earthquake puts the model on a base moving along X by the paper's
    law (Section 4), a prescribed coordinate ``ground.x`` whose reaction is the base shear.

    Unlike the printed seismic terms of Eq. 3 (C0·ξ + B0·ξ' on q1, c2·ξ + b2·ξ' on q2), which do
    not follow from Fig. 1c, the engine moves the base and lets the elements act on relative
    coordinates: q1, q2, q3 are measured from the moving base, the column spring and damper act
    on q1, the rotor dampers on q2', q3' relative to the base, and the ground acceleration enters
    through the inertia of every body (M_FP·q̈_P of Eq. 13), i.e. as −m·ξ'' on each mass.
    """
    if scenario == "earthquake":
        from mbs.core.prescribed import HarmonicPulse
        from mbs.excitation.ground import add_ground_motion

        g = 9.81
        add_ground_motion(model, x=HarmonicPulse(0.2 * g * np.pi, np.pi,
                                                 float(params["quake_start"]), 5.0))


def eq3_terms(q: np.ndarray, qd: np.ndarray, params: dict | None = None):
    """Eq. 3 (ξ = η = 0) hand-coded as M·q̈ + B = S: returns (M, B, S) for q = (q1..q4).

    M = diag(m1, m2, m2, J_C); B = 0 (the coordinates are absolute); S holds the elastic,
    damping, eccentric and drive terms. Used as an independent reference in tests and
    benchmarks.
    """
    p = _check(params or {})
    q1, q2, q3, q4 = q
    d1, d2, d3, om = qd
    c1, c2, e = p["c1"], p["c2"], p["e"]
    M = np.diag([p["m1"], p["m2"], p["m2"], p["J_C"]])
    S = np.array([
        -(c1 + c2) * q1 - p["b1"] * d1 + c2 * q2 - c2 * e * np.cos(q4),
        c2 * q1 - c2 * q2 - p["b2"] * d2 + c2 * e * np.cos(q4),
        -c2 * q3 - p["b3"] * d3 + c2 * e * np.sin(q4),
        M0_PER_TAU * p["tau"] - p["k_d"] * om - p["k_c"] * om**2
        - c2 * e * (q2 - q1) * np.sin(q4) + c2 * e * q3 * np.cos(q4),
    ])
    return M, np.zeros(4), S


def eq3_rhs(params: dict | None = None):
    """A numpy right-hand side f(t, y) of Eq. 3 for ``scipy.integrate.solve_ivp``,
    y = (q1, q2, q3, q4, q1', q2', q3', q4')."""
    p = _check(params or {})
    m1, m2, J = p["m1"], p["m2"], p["J_C"]
    c1, c2, e = p["c1"], p["c2"], p["e"]
    b1, b2, b3 = p["b1"], p["b2"], p["b3"]
    M0, kd, kc = M0_PER_TAU * p["tau"], p["k_d"], p["k_c"]

    def f(t, y):
        q1, q2, q3, q4, d1, d2, d3, om = y
        c4, s4 = np.cos(q4), np.sin(q4)
        return np.array([
            d1, d2, d3, om,
            (-(c1 + c2) * q1 - b1 * d1 + c2 * q2 - c2 * e * c4) / m1,
            (c2 * q1 - c2 * q2 - b2 * d2 + c2 * e * c4) / m2,
            (-c2 * q3 - b3 * d3 + c2 * e * s4) / m2,
            (M0 - kd * om - kc * om * om - c2 * e * (q2 - q1) * s4 + c2 * e * q3 * c4) / J,
        ])

    return f


def omega1(params: dict | None = None) -> float:
    """ω1 of Eq. 4 [rad/s] (the lower root of the 2×2 frequency determinant)."""
    p = _check(params or {})
    K = np.array([[p["c1"] + p["c2"], -p["c2"]], [-p["c2"], p["c2"]]])
    M = np.diag([p["m1"], p["m2"]])
    return float(np.sqrt(np.min(np.linalg.eigvals(np.linalg.solve(M, K)).real)))


def summary(result: mbs.Result, params: dict, scenario: str | None = None) -> dict:
    """Key figures: final speed, peak |q1|, |q2|, |q3| and when Ω first passes ω1."""
    om = result.coord("q4", 1)
    w1 = omega1(params)
    passed = np.nonzero(om > w1)[0]
    # Rotor displacement relative to the stator (the shaft deflection at the mass centre).
    rel = np.hypot(result.coord("q2") - result.coord("q1"), result.coord("q3"))
    out = {
        "omega_final": float(om[-1]),
        "omega_1": w1,
        "max_abs_q1": float(np.max(np.abs(result.coord("q1")))),
        "max_abs_q2": float(np.max(np.abs(result.coord("q2")))),
        "max_abs_q3": float(np.max(np.abs(result.coord("q3")))),
        "max_rotor_relative_displacement": float(rel.max()),
        "time_to_pass_omega1": float(result.t[passed[0]]) if passed.size else None,
        "captured": bool(passed.size == 0),
    }
    return out


def plots(result: mbs.Result, params: dict, scenario: str | None, outdir) -> list:
    """Ω(t), and q1, q2, q3 against Ω (Fig. 5 style); PNG files in ``outdir``."""
    import matplotlib  # optional dependency (the plot extra)

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt


    om = result.coord("q4", 1)
    w1 = omega1(params)
    fig, axs = plt.subplots(2, 2, figsize=(11, 7), constrained_layout=True)
    axs[0, 0].plot(result.t, om, color="C0")
    axs[0, 0].axhline(w1, color="k", ls="--", lw=0.8, label=f"ω1 = {w1:.2f} rad/s")
    axs[0, 0].set(xlabel="t [s]", ylabel="Ω [rad/s]", title="rotor speed")
    axs[0, 0].legend()
    for ax, name, label in ((axs[0, 1], "q1", "q1 stator [m]"), (axs[1, 0], "q2", "q2 rotor X [m]"),
                            (axs[1, 1], "q3", "q3 rotor Y [m]")):
        ax.plot(om, result.coord(name), lw=0.4, color="C1")
        ax.axvline(w1, color="k", ls="--", lw=0.8)
        ax.set(xlabel="Ω [rad/s]", ylabel=label, title=f"{name} against rotor speed")
    fig.suptitle(f"rotor_column — {scenario or 'run'}: τ = {params['tau']}, e = {params['e']} m")
    path = outdir / "rotor_column.png"
    write_atomic(path, lambda f: fig.savefig(f, format="png", dpi=110))
    plt.close(fig)
    return [path]


def analytic(params: dict) -> dict:
    """The paper's analytical results for these parameters (:func:`equations.analyze`):
    spectrum, modal vectors, amplitudes, stationary regimes, stability and jump points."""
    from .column import column_figures  # the beam finite elements: only for the analysis

    res = equations.analyze({k: float(params[k]) for k in SHARED_KEYS if k in params})
    # the column as a beam finite-element model (mbs.flex.fem, 40 elements, lumped mass)
    fe = column_figures()
    res["omega_col"]["fe"] = [fe["omega_col1_fe"], fe["omega_col2_fe"]]
    res["m_r"]["fe"] = fe["m_r_fe"]
    return res


def _sections(params: dict) -> str:
    """The analysis' inputs in two lines: the settable parameters, then the paper's fixed data
    (``PAPER_DATA``: not parameters; ``--set`` does not take them)."""
    settable = ", ".join(f"{k}={v:g}" for k, v in params.items() if k in PARAMETERS)
    fixed = ", ".join(f"{k}={v:g} {PAPER_DATA[k][1]}" for k, v in params.items()
                      if k in PAPER_DATA)
    return (f"  parameters (--set NAME=VALUE): {settable}\n"
            f"  paper data (fixed, not parameters): {fixed}")


def format_analytic(result: dict) -> str:
    """Human-readable text of :func:`analytic`: the inputs in two sections (parameters, fixed
    paper data), then the report of :func:`equations.format_report`."""
    text = "\n".join(_sections(result["params"]) if line.startswith("  parameters: ") else line
                     for line in equations.format_report(result).splitlines())
    if "fe" in result.get("omega_col", {}):
        w = result["omega_col"]["fe"]
        text += (f"\nColumn as beam finite elements (mbs.fem, 40 elements): omega_col = "
                 f"{w[0]:.3f}, {w[1]:.1f} rad/s; m_r = {result['m_r']['fe']:.1f} kg")
    return text
