"""Analytical model of an unbalanced rotor on a flexible column (Jivkov & Zahariev 2016, Eqs. 1-9).

The system (the paper's Fig. 1c, Eq. 3 with the ground at rest) has the generalized coordinates
``q1`` (stator / column-tip displacement along X [m]), ``q2``, ``q3`` (rotor mass-centre
displacement along X, Y [m]) and ``q4`` (rotor angle [rad]), with

    T = 1/2 m1 q1'^2 + 1/2 m2 (q2'^2 + q3'^2) + 1/2 J_C q4'^2,
    V = 1/2 c1 q1^2 + 1/2 c2 [(q2 - q1 - e cos q4)^2 + (q3 - e sin q4)^2],

dampers ``b1`` on q1', ``b2`` on q2', ``b3`` on q3' and the torque ``M_d(Omega) - M_c(Omega)`` on
q4, where ``M_d = M0 - k_d Omega``, ``M_c = k_c Omega^2`` and ``M0 = M0_per_tau * tau`` (Eq. 9).
The vibration torque on the rotor is ``L_vib = -dV/dq4 = -c2 e (q2 - q1) sin q4 + c2 e q3 cos q4``.

This module gives:

* the column data of Eqs. 1-2 (cantilever frequencies, tip-reduced mass),
* the spectrum and modes of Eqs. 4-5, modal masses, damping and forcing (Eq. 8's definitions),
* the averaging formulas of Eqs. 6-8 (near-resonance amplitudes and resistance torques),
* the exact steady state at constant speed (complex frequency response of the 3-DOF structure
  to the unbalance) and the exact mean vibration torque, valid at every speed,
* stationary regimes, their stability (static criterion), fold points, the tau ranges where
  several regimes coexist and the jumps for quasi-static increase and decrease of tau,
* ``analyze`` (JSON-ready summary), ``format_report`` and ``plot_sommerfeld`` (Fig. 3 style).

Every place where the printed formulas were corrected is marked ``CORRECTION`` below; the
derivations are in ``docs/analytic.md``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any, NamedTuple

import numpy as np
from scipy.optimize import brentq, minimize_scalar

__all__ = [
    "COLUMN_DEFAULTS",
    "COLUMN_UNITS",
    "PRINTED",
    "ROTOR_DEFAULTS",
    "ROTOR_UNITS",
    "AVERAGING",
    "EXACT",
    "ColumnParams",
    "ModalData",
    "Resistance",
    "RotorParams",
    "analyze",
    "averaged_amplitude",
    "averaged_resistance",
    "cantilever_eigenvalue",
    "cantilever_mode_shape",
    "coexistence_ranges",
    "column_frequencies",
    "column_params",
    "critical_eccentricity",
    "common_resistance",
    "dissipated_power_mean",
    "driving_torque",
    "fold_points",
    "format_report",
    "jump_points",
    "modal_damping",
    "modal_data",
    "modal_forcing",
    "modal_forcing_as_printed",
    "modal_masses",
    "modal_vectors",
    "natural_frequencies",
    "net_torque",
    "plot_sommerfeld",
    "reduced_tip_mass",
    "resistant_torque",
    "rotor_params",
    "stationary_regimes",
    "steady_state_amplitudes",
    "steady_state_phasors",
    "tube_section",
    "vibration_resistance_averaging",
    "vibration_resistance_averaging_slope",
    "vibration_resistance_exact",
    "vibration_resistance_exact_slope",
    "vibration_torque_mean",
]

# ---------------------------------------------------------------------------------------------
# Parameters
# ---------------------------------------------------------------------------------------------


class RotorParams(NamedTuple):
    """Parameters of the rotor-on-column model (Eq. 3, Eq. 9), SI units."""

    m1: float  # stator + reduced column mass at the tip [kg]
    m2: float  # rotor mass [kg]
    c1: float  # column bending stiffness at the tip [N/m]
    c2: float  # shaft stiffness [N/m]
    b1: float  # column damping, on q1' [N·s/m]
    b2: float  # shaft damping along X, on q2' [N·s/m]
    b3: float  # shaft damping along Y, on q3' [N·s/m]
    J_C: float  # rotor polar moment of inertia about its mass centre [kg·m²]
    e: float  # eccentricity [m]
    tau: float  # motor-size factor, M0 = M0_per_tau * tau [-]
    M0_per_tau: float  # starting torque per unit tau [N·m]
    k_d: float  # slope of the motor characteristic, M_d = M0 - k_d Omega [N·m·s]
    k_c: float  # quadratic resistance coefficient, M_c = k_c Omega^2 [N·m·s²]


class ColumnParams(NamedTuple):
    """Data of the steel tube column of Section 3 (feeds Eqs. 1-2 only), SI units."""

    L: float  # column height [m]
    rho: float  # density [kg/m³]
    D0: float  # outer diameter [m]
    D1: float  # inner diameter [m]
    E: float  # Young's modulus [Pa]
    m_star: float  # gondola (stator) mass [kg]


ROTOR_DEFAULTS: dict[str, float] = {
    "m1": 12000.0,
    "m2": 1600.0,
    "c1": 9.6e6,
    # CORRECTION: printed 0.4e4 N/m; only 4.0e5 N/m reproduces the printed omega_1 = 15.3 1/s
    # and nu_1 = 0.22.
    "c2": 4.0e5,
    "b1": 10e3,
    "b2": 11e3,
    "b3": 11e3,  # not given in the paper: taken equal to b2
    "J_C": 100.0,  # printed unit "m^4" is a misprint for kg·m²
    "e": 0.002,
    "tau": 1.7,
    "M0_per_tau": 300.0,
    "k_d": 12.0,
    "k_c": 0.5,
}

ROTOR_UNITS: dict[str, str] = {
    "m1": "kg",
    "m2": "kg",
    "c1": "N/m",
    "c2": "N/m",
    "b1": "N·s/m",
    "b2": "N·s/m",
    "b3": "N·s/m",
    "J_C": "kg·m²",
    "e": "m",
    "tau": "-",
    "M0_per_tau": "N·m",
    "k_d": "N·m·s",
    "k_c": "N·m·s²",
}

COLUMN_DEFAULTS: dict[str, float] = {
    "L": 20.0,
    "rho": 8100.0,
    "D0": 2.0,
    "D1": 1.96,
    "E": 2.1e11,  # not given in the paper: steel
    "m_star": 2300.0,
}

COLUMN_UNITS: dict[str, str] = {
    "L": "m",
    "rho": "kg/m³",
    "D0": "m",
    "D1": "m",
    "E": "Pa",
    "m_star": "kg",
}

#: Numbers as printed in Section 3 of the paper, for comparison with the computed ones.
PRINTED: dict[str, float] = {
    "omega_col1": 31.44,  # [rad/s]
    "m0": 1.0e3,  # distributed column mass [kg/m] (rounded; the tube gives 1007.7)
    "m_r": 9.7e3,  # tip-reduced column mass [kg]
    "omega_1": 15.3,  # [rad/s]
    "nu_1": 0.22,  # [-]
    "nu_1_second": 0.16,  # [-], the second curve of Fig. 3
}

# Parameters that must be strictly positive (masses, stiffnesses, and the dampers: an undamped
# resonance has no steady state), and those that may be zero.
_POSITIVE = {
    "m1": "mass",
    "m2": "mass",
    "J_C": "inertia",
    "c1": "stiffness",
    "c2": "stiffness",
    "b1": "damping coefficient",
    "b2": "damping coefficient",
    "b3": "damping coefficient",
    "tau": "motor-size factor",
    "M0_per_tau": "torque",
    "L": "length",
    "rho": "density",
    "D0": "diameter",
    "E": "Young's modulus",
}
_NON_NEGATIVE = {
    "e": "eccentricity",
    "k_d": "torque coefficient",
    "k_c": "torque coefficient",
    "D1": "diameter",
    "m_star": "mass",
}


def _check_number(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(
            f"parameter '{name}' must be a real number; got {type(value).__name__} {value!r}"
        )
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"parameter '{name}' must be finite; got {value}")
    if name in _POSITIVE and value <= 0.0:
        raise ValueError(
            f"parameter '{name}' ({_POSITIVE[name]}) must be > 0; got {value}"
        )
    if name in _NON_NEGATIVE and value < 0.0:
        raise ValueError(
            f"parameter '{name}' ({_NON_NEGATIVE[name]}) must be >= 0; got {value}"
        )
    return value


def _merge(
    defaults: Mapping[str, float],
    valid: list[str],
    params: Mapping[str, Any] | None,
    overrides: Mapping[str, Any],
) -> dict[str, float]:
    given: dict[str, Any] = {}
    if params is not None:
        if not isinstance(params, Mapping):
            raise TypeError(
                f"params must be a mapping of parameter names to numbers or None; "
                f"got {type(params).__name__}"
            )
        given.update(params)
    given.update(overrides)
    unknown = sorted(k for k in given if k not in valid)
    if unknown:
        raise ValueError(f"unknown parameter(s) {unknown}; valid names: {sorted(valid)}")
    out = dict(defaults)
    for k, v in given.items():
        if k in defaults:
            out[k] = _check_number(k, v)
    return out


def rotor_params(params: Mapping[str, Any] | None = None, **overrides: Any) -> RotorParams:
    """Validated rotor parameters: the defaults of Section 3 updated by ``params`` and overrides.

    Unknown names raise ValueError listing the valid names; masses, stiffnesses, dampers, tau and
    M0_per_tau must be > 0, ``e``, ``k_d``, ``k_c`` >= 0 with ``k_d + k_c > 0`` (a bounded speed).
    Column names (``L``, ``rho``, ...) are accepted and ignored here.
    """
    valid = list(ROTOR_DEFAULTS) + list(COLUMN_DEFAULTS)
    merged = _merge(ROTOR_DEFAULTS, valid, params, overrides)
    if merged["k_d"] == 0.0 and merged["k_c"] == 0.0:
        raise ValueError(
            "parameters 'k_d' and 'k_c' must not both be 0 (the speed would grow without bound)"
        )
    return RotorParams(**{k: merged[k] for k in RotorParams._fields})


def column_params(params: Mapping[str, Any] | None = None, **overrides: Any) -> ColumnParams:
    """Validated column parameters (defaults of Section 3); rotor names are accepted and ignored.

    Requires ``0 <= D1 < D0``.
    """
    valid = list(ROTOR_DEFAULTS) + list(COLUMN_DEFAULTS)
    merged = _merge(COLUMN_DEFAULTS, valid, params, overrides)
    if not merged["D1"] < merged["D0"]:
        raise ValueError(
            f"parameter 'D1' (inner diameter) must be smaller than 'D0' (outer diameter); "
            f"got D1={merged['D1']}, D0={merged['D0']}"
        )
    return ColumnParams(**{k: merged[k] for k in ColumnParams._fields})


def _as_rotor(p: RotorParams | Mapping[str, Any] | None) -> RotorParams:
    if isinstance(p, RotorParams):
        return p
    return rotor_params(p)


# ---------------------------------------------------------------------------------------------
# Column: Eqs. 1-2
# ---------------------------------------------------------------------------------------------


def tube_section(D0: float, D1: float) -> tuple[float, float]:
    """Area A [m²] and second moment I [m⁴] of a tube of outer/inner diameters D0, D1 [m].

    A = pi/4 (D0² - D1²), I = pi/64 (D0⁴ - D1⁴).
    """
    return math.pi / 4.0 * (D0**2 - D1**2), math.pi / 64.0 * (D0**4 - D1**4)


def cantilever_eigenvalue(mode: int) -> float:
    """beta_k L [-] of the k-th bending mode of a clamped-free beam: root of 1 + cos x cosh x = 0.

    Meirovitch, Elements of Vibration Analysis, cantilever frequency equation; the k-th root lies
    in ((k-1) pi, k pi): 1.8751, 4.6941, 7.8548, ...
    """
    if isinstance(mode, bool) or not isinstance(mode, (int, np.integer)) or mode < 1:
        raise ValueError(f"mode must be an integer >= 1; got {mode!r}")

    def f(x: float) -> float:  # cos x + 1/cosh x = 0, the same roots, bounded for large x
        return math.cos(x) + 1.0 / math.cosh(x)

    return brentq(f, (mode - 1) * math.pi + 1e-9, mode * math.pi, xtol=1e-14)


def cantilever_mode_shape(x_over_L: np.ndarray | float, mode: int = 1) -> np.ndarray:
    """Bending mode shape of a clamped-free beam at x/L [-], normalized to 1 at the free tip.

    phi = cosh bx - cos bx - s (sinh bx - sin bx), s = (cosh bL + cos bL)/(sinh bL + sin bL).
    """
    bl = cantilever_eigenvalue(mode)
    x = np.asarray(x_over_L, dtype=float) * bl
    s = (math.cosh(bl) + math.cos(bl)) / (math.sinh(bl) + math.sin(bl))

    def phi(y: np.ndarray | float) -> np.ndarray:
        return np.cosh(y) - np.cos(y) - s * (np.sinh(y) - np.sin(y))

    return phi(x) / phi(bl)


def column_frequencies(E: float, I: float, m0: float, L: float, n_modes: int = 2) -> np.ndarray:
    """First bending frequencies [rad/s] of a uniform cantilever column (Eq. 1, corrected).

    omega_col_k = (beta_k L)² sqrt(E I / (m0 L⁴)), with E [Pa], I [m⁴], m0 [kg/m], L [m].
    CORRECTION: Eq. 1 prints the coefficients 1.875 and 4.694 without the square; with the
    square it is Meirovitch's cantilever result (and reproduces the printed 31.44 rad/s).
    """
    base = math.sqrt(E * I / (m0 * L**4))
    return np.array([cantilever_eigenvalue(k) ** 2 * base for k in range(1, n_modes + 1)])


def reduced_tip_mass(m_col: float, n_points: int = 2000, mode: int = 1) -> float:
    """Column mass reduced to the tip [kg] by equal kinetic energy in the first mode (Eq. 2).

    m_r = sum_i m_i u_i1² / u_11² with the column cut into ``n_points`` equal lumps
    m_i = m_col / n_points at the segment midpoints (the algorithm of Fig. 2) and u_i1 the exact
    cantilever mode shape (u_11 its tip value). The limit n -> inf is m_col/4 exactly.
    """
    if isinstance(n_points, bool) or not isinstance(n_points, (int, np.integer)) or n_points < 1:
        raise ValueError(f"n_points must be an integer >= 1; got {n_points!r}")
    xi = (np.arange(n_points) + 0.5) / n_points
    u = cantilever_mode_shape(xi, mode)
    return float(m_col / n_points * np.sum(u**2))


# ---------------------------------------------------------------------------------------------
# Spectrum and modal data: Eqs. 4-5 and the definitions under Eq. 8
# ---------------------------------------------------------------------------------------------


def natural_frequencies(m1: float, m2: float, c1: float, c2: float) -> np.ndarray:
    """Natural frequencies [omega_1, omega_2, omega_3] [rad/s] of the conservative system (Eq. 4).

    omega_1,2 are the roots of det[[C0 - m1 w², -c2], [-c2, c2 - m2 w²]] = 0, C0 = c1 + c2:
    m1 m2 w⁴ - (m1 c2 + m2 C0) w² + c1 c2 = 0; omega_3 = sqrt(c2/m2) (q3 alone, Eq. 4).
    """
    s = m1 * c2 + m2 * (c1 + c2)
    disc = math.sqrt(s * s - 4.0 * m1 * m2 * c1 * c2)
    w2_high = (s + disc) / (2.0 * m1 * m2)
    w2_low = 2.0 * c1 * c2 / (s + disc)  # the small root without cancellation
    return np.array([math.sqrt(w2_low), math.sqrt(w2_high), math.sqrt(c2 / m2)])


def modal_vectors(m1: float, m2: float, c1: float, c2: float) -> np.ndarray:
    """Modal vectors in (q1, q2, q3), one per row, normalized to u_1i = 1 (Eq. 5, corrected).

    Rows 0, 1: {1, c2 / (c2 - m2 omega_i²), 0}; row 2: {0, 0, 1} (the Y mode of omega_3).
    CORRECTION: Eq. 5 prints -c2/(c2 - m2 omega_i²); the second row of Eq. 4 gives
    +c2/(c2 - m2 omega_i²), which yields the paper's own first mode {1, 17.92}.
    """
    w = natural_frequencies(m1, m2, c1, c2)
    u = np.zeros((3, 3))
    for i in range(2):
        u[i, 0] = 1.0
        u[i, 1] = c2 / (c2 - m2 * w[i] ** 2)
    u[2, 2] = 1.0
    return u


def modal_masses(m1: float, m2: float, u: np.ndarray) -> np.ndarray:
    """Modal masses M_i = m1 u_1i² + m2 (u_2i² + u_3i²) [kg] (Eq. 8's M_i; M_3 = m2 for {0,0,1}).

    ``u`` is (3, 3), one modal vector in (q1, q2, q3) per row, any normalization.
    """
    u = np.asarray(u, dtype=float)
    return m1 * u[:, 0] ** 2 + m2 * (u[:, 1] ** 2 + u[:, 2] ** 2)


def modal_damping(
    b1: float, b2: float, b3: float, u: np.ndarray, M: np.ndarray, omega: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Modal decay rates n_i [1/s] and damping ratios nu_i = n_i / omega_i [-] (Eq. 6).

    n_i = u_iᵀ C u_i / (2 M_i), C = diag(b1, b2, b3): the diagonal (proportional-damping)
    projection of the dampers on mode i. With the paper's data nu_1 = 0.219: the shaft damper
    b2 u_21² carries 99.7 % of it.
    CORRECTION: the paper writes nu_1 = n/omega_1 = b1/(2 M_1); b1/(2 M_1) has the unit 1/s (it
    is n, not nu) and omits b2, giving 0.0095 s⁻¹ instead of the printed 0.22.
    """
    u = np.asarray(u, dtype=float)
    ucu = b1 * u[:, 0] ** 2 + b2 * u[:, 1] ** 2 + b3 * u[:, 2] ** 2
    n = ucu / (2.0 * np.asarray(M, dtype=float))
    return n, n / np.asarray(omega, dtype=float)


def _excitation_participation(u: np.ndarray) -> np.ndarray:
    """g_i [-]: projection of mode i on the unbalance load directions (Eq. 3).

    The unbalance loads the structure with f4 (-cos q4, +cos q4, sin q4) (f4 = c2 e), so
    g_i = u_2i - u_1i for the X modes and g_i = u_3i for the Y mode; the same g_i multiplies the
    modal coordinate in the vibration torque L_vib.
    """
    u = np.asarray(u, dtype=float)
    return u[:, 1] - u[:, 0] + u[:, 2]


def modal_forcing(c2: float, e: float, u: np.ndarray, M: np.ndarray) -> np.ndarray:
    """Modal forcing amplitudes f_i [m/s²] of the unbalance (Eq. 8's definition, corrected).

    f_i = c2 e g_i / M_i with g_i = u_2i - u_1i (X modes), g_3 = 1 (Y mode).
    CORRECTION: Eq. 8 prints f_i = c2 e (u_1i + u_2i)/M_i; Eq. 3 loads q1 with -c2 e cos q4 and
    q2 with +c2 e cos q4, so the projection is u_2i - u_1i.
    """
    return c2 * e * _excitation_participation(u) / np.asarray(M, dtype=float)


def modal_forcing_as_printed(c2: float, e: float, u: np.ndarray, M: np.ndarray) -> np.ndarray:
    """f_i [m/s²] as printed under Eq. 8, c2 e (u_1i + u_2i + u_3i) / M_i, for comparison."""
    u = np.asarray(u, dtype=float)
    return c2 * e * u.sum(axis=1) / np.asarray(M, dtype=float)


class ModalData(NamedTuple):
    """Spectrum and modal quantities of the three resonances (index 0, 1, 2 = omega_1, _2, _3)."""

    omega: np.ndarray  # natural frequencies [rad/s], (3,)
    u: np.ndarray  # modal vectors in (q1, q2, q3), one per row, u_1i = 1 (or u_33 = 1), (3, 3)
    M: np.ndarray  # modal masses [kg], (3,)
    n: np.ndarray  # modal decay rates [1/s], (3,)
    nu: np.ndarray  # modal damping ratios [-], (3,)
    g: np.ndarray  # participation in the unbalance load and torque [-], (3,)
    f: np.ndarray  # modal forcing amplitudes [m/s²], (3,)
    f4: float  # c2 e [N] (Eq. 9)


def modal_data(p: RotorParams | Mapping[str, Any] | None = None) -> ModalData:
    """All modal quantities of Eqs. 4-8 for the parameters ``p``."""
    p = _as_rotor(p)
    w = natural_frequencies(p.m1, p.m2, p.c1, p.c2)
    u = modal_vectors(p.m1, p.m2, p.c1, p.c2)
    M = modal_masses(p.m1, p.m2, u)
    n, nu = modal_damping(p.b1, p.b2, p.b3, u, M, w)
    return ModalData(
        omega=w,
        u=u,
        M=M,
        n=n,
        nu=nu,
        g=_excitation_participation(u),
        f=modal_forcing(p.c2, p.e, u, M),
        f4=p.c2 * p.e,
    )


# ---------------------------------------------------------------------------------------------
# Averaging formulas: Eqs. 6-8
# ---------------------------------------------------------------------------------------------


def averaged_amplitude(
    Omega: np.ndarray | float, omega_i: float, f_i: float, nu_i: float
) -> np.ndarray:
    """Stationary amplitude [m] of modal coordinate i near its resonance (Eq. 6, corrected).

    a_i(z) = |f_i| / (2 omega_i² sqrt((1 - z)² + nu_i²)), z = Omega/omega_i.
    The modal coordinate multiplies a modal vector with u_1i = 1, so a_1 and a_2 are the stator
    (q1) amplitudes of modes 1, 2 and a_3 the q3 amplitude of mode 3.
    CORRECTION: Eq. 6 prints 2 omega_i instead of 2 omega_i² (that has the unit m/s); the
    averaging method gives a = f / (2 omega sqrt((omega - Omega)² + n²)), which is the form here.
    """
    z = np.asarray(Omega, dtype=float) / omega_i
    return abs(f_i) / (2.0 * omega_i**2 * np.sqrt((1.0 - z) ** 2 + nu_i**2))


def averaged_resistance(
    Omega: np.ndarray | float, omega_i: float, f_i: float, g_i: float, f4: float, nu_i: float
) -> np.ndarray:
    """Additional resistance torque [N·m] of resonance i by averaging (Eq. 7, corrected).

    Delta L_i = f4 g_i f_i nu_i / (4 omega_i² [(1 - z)² + nu_i²]), z = Omega/omega_i,
    f4 = c2 e [N], f_i [m/s²], g_i the mode's participation in the torque [-].
    CORRECTION: Eq. 7 prints f_i f4 nu_i / (4 omega_i² [...]) without g_i. Since f_i scales as
    1/|u_i| the printed form depends on how the mode is normalized; f4 g_i f_i = f4² g_i²/M_i
    does not. For the Y mode g_3 = 1 and the printed form is exact.
    """
    z = np.asarray(Omega, dtype=float) / omega_i
    return f4 * g_i * f_i * nu_i / (4.0 * omega_i**2 * ((1.0 - z) ** 2 + nu_i**2))


def _averaged_resistance_slope(
    Omega: np.ndarray | float, omega_i: float, f_i: float, g_i: float, f4: float, nu_i: float
) -> np.ndarray:
    """d(Delta L_i)/dOmega [N·m·s] of Eq. 7 (corrected)."""
    z = np.asarray(Omega, dtype=float) / omega_i
    d = (1.0 - z) ** 2 + nu_i**2
    return f4 * g_i * f_i * nu_i / (4.0 * omega_i**2) * 2.0 * (1.0 - z) / (omega_i * d * d)


def vibration_resistance_averaging(
    Omega: np.ndarray | float, p: RotorParams | Mapping[str, Any] | None = None
) -> np.ndarray:
    """Sum over the three resonances of Eq. 7 (corrected) [N·m]; term i holds near omega_i."""
    md = modal_data(p)
    return sum(
        averaged_resistance(Omega, md.omega[i], md.f[i], md.g[i], md.f4, md.nu[i])
        for i in range(3)
    )


def vibration_resistance_averaging_slope(
    Omega: np.ndarray | float, p: RotorParams | Mapping[str, Any] | None = None
) -> np.ndarray:
    """d/dOmega of ``vibration_resistance_averaging`` [N·m·s]."""
    md = modal_data(p)
    return sum(
        _averaged_resistance_slope(Omega, md.omega[i], md.f[i], md.g[i], md.f4, md.nu[i])
        for i in range(3)
    )


def _averaging_amplitudes(
    Omega: np.ndarray | float, p: RotorParams | Mapping[str, Any] | None = None
) -> dict[str, np.ndarray]:
    md = modal_data(p)
    return {
        f"a{i + 1}": averaged_amplitude(Omega, md.omega[i], md.f[i], md.nu[i]) for i in range(3)
    }


# ---------------------------------------------------------------------------------------------
# Motor and resistance characteristics: Eq. 9
# ---------------------------------------------------------------------------------------------


def driving_torque(
    Omega: np.ndarray | float, p: RotorParams | Mapping[str, Any] | None = None
) -> np.ndarray:
    """M_d(Omega) = M0_per_tau tau - k_d Omega [N·m] (Eq. 9)."""
    p = _as_rotor(p)
    return p.M0_per_tau * p.tau - p.k_d * np.asarray(Omega, dtype=float)


def resistant_torque(
    Omega: np.ndarray | float, p: RotorParams | Mapping[str, Any] | None = None
) -> np.ndarray:
    """M_c(Omega) = k_c Omega² [N·m] (Eq. 9)."""
    p = _as_rotor(p)
    return p.k_c * np.asarray(Omega, dtype=float) ** 2


# ---------------------------------------------------------------------------------------------
# Exact steady state at constant speed
# ---------------------------------------------------------------------------------------------


def _impedances(Omega: np.ndarray, p: RotorParams):
    """Entries of Z(Omega) = K - Omega² M + i Omega C [N/m] (Z12 = Z21 = -c2, Z13 = Z23 = 0)."""
    z11 = p.c1 + p.c2 - p.m1 * Omega**2 + 1j * Omega * p.b1
    z22 = p.c2 - p.m2 * Omega**2 + 1j * Omega * p.b2
    z33 = p.c2 - p.m2 * Omega**2 + 1j * Omega * p.b3
    return z11, z22, z33


def steady_state_phasors(
    Omega: np.ndarray | float, p: RotorParams | Mapping[str, Any] | None = None
) -> np.ndarray:
    """Complex amplitudes Q [m], shape (..., 3), of the steady state q_j = Re(Q_j e^{i Omega t}).

    At q4 = Omega t, Eq. 3 is linear in (q1, q2, q3):
    M q'' + C q' + K q = f4 Re[(-1, 1, -i) e^{i Omega t}], f4 = c2 e (from -dV/dq), so
    Q = Z(Omega)^{-1} f4 (-1, 1, -i) with Z = K - Omega² M + i Omega C, solved in closed form:
    Q1 = f4 (c2 - Z22)/det, Q2 = f4 (Z11 - c2)/det, det = Z11 Z22 - c2², Q3 = -i f4 / Z33.
    """
    p = _as_rotor(p)
    Om = np.asarray(Omega, dtype=float)
    z11, z22, z33 = _impedances(Om, p)
    f4 = p.c2 * p.e
    det = z11 * z22 - p.c2**2
    return np.stack([f4 * (p.c2 - z22) / det, f4 * (z11 - p.c2) / det, -1j * f4 / z33], axis=-1)


def vibration_torque_mean(
    Omega: np.ndarray | float, p: RotorParams | Mapping[str, Any] | None = None
) -> np.ndarray:
    """Exact mean of L_vib over one revolution [N·m] at constant speed Omega.

    L_vib = -c2 e (q2 - q1) sin(Omega t) + c2 e q3 cos(Omega t) (Eq. 3); with q = Re(Q e^{iOt}),
    <Re(X e^{iOt}) sin Ot> = -Im X / 2 and <Re(X e^{iOt}) cos Ot> = Re X / 2, so
    <L_vib> = (c2 e / 2) [Im(Q2 - Q1) + Re Q3]  (<= 0: the vibrations brake the rotor).
    """
    p = _as_rotor(p)
    Q = steady_state_phasors(Omega, p)
    return 0.5 * p.c2 * p.e * (np.imag(Q[..., 1] - Q[..., 0]) + np.real(Q[..., 2]))


def vibration_resistance_exact(
    Omega: np.ndarray | float, p: RotorParams | Mapping[str, Any] | None = None
) -> np.ndarray:
    """Exact additional resistance torque Delta L(Omega) = -<L_vib> [N·m] (exact Eq. 7)."""
    return -vibration_torque_mean(Omega, p)


def vibration_resistance_exact_slope(
    Omega: np.ndarray | float, p: RotorParams | Mapping[str, Any] | None = None
) -> np.ndarray:
    """d(Delta L)/dOmega [N·m·s] of the exact resistance, differentiating the closed-form phasors.

    d(Q2 - Q1) = f4 [S' det - S det'] / det², S = Z11 + Z22 - 2 c2, det' = Z11' Z22 + Z11 Z22',
    dQ3 = i f4 Z33' / Z33², with Z_jj' = -2 m_j Omega + i b_j.
    """
    p = _as_rotor(p)
    Om = np.asarray(Omega, dtype=float)
    z11, z22, z33 = _impedances(Om, p)
    d11 = -2.0 * p.m1 * Om + 1j * p.b1
    d22 = -2.0 * p.m2 * Om + 1j * p.b2
    d33 = -2.0 * p.m2 * Om + 1j * p.b3
    f4 = p.c2 * p.e
    det = z11 * z22 - p.c2**2
    ddet = d11 * z22 + z11 * d22
    s = z11 + z22 - 2.0 * p.c2
    d_rel = f4 * ((d11 + d22) * det - s * ddet) / det**2
    dq3 = 1j * f4 * d33 / z33**2
    return -0.5 * f4 * (np.imag(d_rel) + np.real(dq3))


def dissipated_power_mean(
    Omega: np.ndarray | float, p: RotorParams | Mapping[str, Any] | None = None
) -> np.ndarray:
    """Mean power dissipated in the dampers [W]: 1/2 Omega² (b1|Q1|² + b2|Q2|² + b3|Q3|²).

    In the steady state it equals the power the rotor gives the structure, -<L_vib> Omega.
    """
    p = _as_rotor(p)
    Q = steady_state_phasors(Omega, p)
    Om = np.asarray(Omega, dtype=float)
    b = np.array([p.b1, p.b2, p.b3])
    return 0.5 * Om**2 * np.sum(b * np.abs(Q) ** 2, axis=-1)


def _ellipse_semi_major(X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """max_t |(Re X e^{it}, Re Y e^{it})| = sqrt((|X|² + |Y|²)/2 + |X² + Y²|/2)."""
    return np.sqrt(0.5 * (np.abs(X) ** 2 + np.abs(Y) ** 2) + 0.5 * np.abs(X**2 + Y**2))


def steady_state_amplitudes(
    Omega: np.ndarray | float, p: RotorParams | Mapping[str, Any] | None = None
) -> dict[str, np.ndarray]:
    """Exact steady-state amplitudes [m] at constant speed Omega.

    Keys: ``q1``, ``q2``, ``q3`` (|Q_j|); ``rel_x`` = |Q2 - Q1|, ``rel_y`` = |Q3| and ``rel_max``
    (semi-major axis of the elliptic orbit) of the rotor mass centre relative to the stator;
    ``shaft_max``: semi-major axis of the shaft deflection (q2 - q1 - e cos q4, q3 - e sin q4),
    whose phasors are (Q2 - Q1 - e, Q3 + i e).
    """
    p = _as_rotor(p)
    Q = steady_state_phasors(Omega, p)
    rel_x = Q[..., 1] - Q[..., 0]
    rel_y = Q[..., 2]
    return {
        "q1": np.abs(Q[..., 0]),
        "q2": np.abs(Q[..., 1]),
        "q3": np.abs(Q[..., 2]),
        "rel_x": np.abs(rel_x),
        "rel_y": np.abs(rel_y),
        "rel_max": _ellipse_semi_major(rel_x, rel_y),
        "shaft_max": _ellipse_semi_major(rel_x - p.e, rel_y + 1j * p.e),
    }


# ---------------------------------------------------------------------------------------------
# Stationary regimes, stability, folds and jumps
# ---------------------------------------------------------------------------------------------


class Resistance(NamedTuple):
    """A model of the vibration resistance Delta L(Omega): its torque, slope and amplitudes."""

    name: str
    torque: Callable[[Any, RotorParams], np.ndarray]  # Delta L [N·m]
    slope: Callable[[Any, RotorParams], np.ndarray]  # d Delta L / d Omega [N·m·s]
    amplitudes: Callable[[Any, RotorParams], dict[str, np.ndarray]]  # [m]


#: The exact steady-state resistance (whole speed range).
EXACT = Resistance(
    "exact", vibration_resistance_exact, vibration_resistance_exact_slope, steady_state_amplitudes
)
#: The averaging formulas, Eq. 7 summed over the three resonances.
AVERAGING = Resistance(
    "averaging",
    vibration_resistance_averaging,
    vibration_resistance_averaging_slope,
    _averaging_amplitudes,
)


def common_resistance(
    Omega: np.ndarray | float,
    p: RotorParams | Mapping[str, Any] | None = None,
    resistance: Resistance = EXACT,
) -> np.ndarray:
    """Common resistant torque L(Omega) = M_c(Omega) + Delta L(Omega) [N·m] (Eq. 8, corrected).

    CORRECTION: Eq. 8 prints [(1 - z²) + nu_i²] where Eq. 7 has [(1 - z)² + nu_i²]; the two
    equations are the same resistance, so the form of Eq. 7 is used.
    """
    p = _as_rotor(p)
    return resistant_torque(Omega, p) + resistance.torque(Omega, p)


def net_torque(
    Omega: np.ndarray | float,
    p: RotorParams | Mapping[str, Any] | None = None,
    resistance: Resistance = EXACT,
) -> np.ndarray:
    """Mean torque accelerating the rotor, M_d - M_c - Delta L [N·m]; zero at stationary regimes."""
    p = _as_rotor(p)
    return driving_torque(Omega, p) - common_resistance(Omega, p, resistance)


def _demand(Om, p: RotorParams, resistance: Resistance):
    """h(Omega) = k_d Omega + k_c Omega² + Delta L [N·m]: stationary where h = M0 (tau-free)."""
    return p.k_d * Om + p.k_c * Om**2 + resistance.torque(Om, p)


def _demand_slope(Om, p: RotorParams, resistance: Resistance):
    return p.k_d + 2.0 * p.k_c * Om + resistance.slope(Om, p)


def _ideal_speed(p: RotorParams, tau: float | None = None) -> float:
    """Speed where M_d = M_c without vibrations [rad/s]; every stationary regime lies below it."""
    m0 = p.M0_per_tau * (p.tau if tau is None else tau)
    if p.k_c == 0.0:
        return m0 / p.k_d
    return 2.0 * m0 / (p.k_d + math.sqrt(p.k_d**2 + 4.0 * p.k_c * m0))


def _speed_grid(p: RotorParams, omega_max: float, n_uniform: int = 3000) -> np.ndarray:
    """Uniform grid on (0, omega_max] refined to n_i/20 within 12 n_i of each resonance."""
    md = modal_data(p)
    parts = [np.linspace(omega_max / n_uniform, omega_max, n_uniform)]
    for w, n in zip(md.omega, md.n, strict=True):
        lo, hi = max(w - 12.0 * n, omega_max * 1e-6), min(w + 12.0 * n, omega_max)
        if lo < hi:
            parts.append(np.linspace(lo, hi, 481))
    return np.unique(np.concatenate(parts))


def fold_points(
    p: RotorParams | Mapping[str, Any] | None = None,
    resistance: Resistance = EXACT,
    omega_max: float | None = None,
) -> list[dict[str, float | str]]:
    """Folds of the stationary curve: local extrema of h(Omega) = k_d Omega + M_c + Delta L.

    At a fold d/dOmega[M_d - M_c - Delta L] = 0 and two regimes merge. Each item has ``omega``
    [rad/s], ``tau`` (= h/M0_per_tau, the tau at which the fold is met) and ``kind``: ``"max"``
    (end of a stable branch for increasing tau) or ``"min"`` (for decreasing tau). Searched on
    (0, omega_max], default max(2 omega_2, 1.05 x the speed without vibrations).
    """
    p = _as_rotor(p)
    if omega_max is None:
        omega_max = max(2.0 * modal_data(p).omega[1], 1.05 * _ideal_speed(p))
    grid = _speed_grid(p, omega_max)
    dh = _demand_slope(grid, p, resistance)
    out: list[dict[str, float | str]] = []
    for k in np.nonzero(np.sign(dh[:-1]) * np.sign(dh[1:]) < 0)[0]:
        w = brentq(
            lambda x: float(_demand_slope(x, p, resistance)), grid[k], grid[k + 1], xtol=1e-12
        )
        out.append(
            {
                "omega": float(w),
                "tau": float(_demand(w, p, resistance) / p.M0_per_tau),
                "kind": "max" if dh[k] > 0 else "min",
            }
        )
    return out


def _monotone_roots(
    target: float, p: RotorParams, resistance: Resistance, edges: list[float]
) -> list[float]:
    """Roots of h(Omega) = target, one at most in each interval between consecutive edges."""
    roots = []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        ha = float(_demand(a, p, resistance)) - target
        hb = float(_demand(b, p, resistance)) - target
        if ha == 0.0:
            roots.append(a)
        elif ha * hb < 0.0:
            roots.append(
                brentq(
                    lambda x: float(_demand(x, p, resistance)) - target, a, b, xtol=1e-12
                )
            )
    if float(_demand(edges[-1], p, resistance)) == target:
        roots.append(edges[-1])
    return sorted(set(roots))


def stationary_regimes(
    p: RotorParams | Mapping[str, Any] | None = None, resistance: Resistance = EXACT
) -> list[dict[str, Any]]:
    """Stationary speeds Omega* where M_d = M_c + Delta L, with their stability.

    The curve h(Omega) = k_d Omega + M_c + Delta L is split at its folds into monotone pieces,
    each holding at most one root of h = M0 (polished by brentq). Stable iff
    d/dOmega[M_d - M_c - Delta L] < 0 at Omega* (static criterion of non-ideal sources).
    Each item: ``omega`` [rad/s], ``z`` = Omega*/omega_1, ``stable``, ``slope`` [N·m·s],
    ``resistance`` Delta L [N·m], ``vibration_torque`` <L_vib> = -Delta L [N·m], ``amplitudes``
    [m] from the same resistance model. Sorted by speed; all lie below the speed without
    vibrations because Delta L >= 0.
    """
    p = _as_rotor(p)
    w_top = 1.05 * _ideal_speed(p)
    folds = [f["omega"] for f in fold_points(p, resistance, omega_max=w_top)]
    edges = [0.0, *folds, w_top]
    w1 = modal_data(p).omega[0]
    out = []
    for w in _monotone_roots(p.M0_per_tau * p.tau, p, resistance, edges):
        if w <= 0.0:
            continue
        slope = -float(_demand_slope(w, p, resistance))
        dl = float(resistance.torque(w, p))
        amps = {k: float(v) for k, v in resistance.amplitudes(w, p).items()}
        out.append(
            {
                "omega": float(w),
                "z": float(w / w1),
                "stable": bool(slope < 0.0),
                "slope": slope,
                "resistance": dl,
                "vibration_torque": -dl,
                "amplitudes": amps,
            }
        )
    return out


def _default_omega_max(p: RotorParams) -> float:
    return max(2.0 * modal_data(p).omega[1], 1.05 * _ideal_speed(p))


def coexistence_ranges(
    p: RotorParams | Mapping[str, Any] | None = None,
    resistance: Resistance = EXACT,
    omega_max: float | None = None,
) -> list[dict[str, float | int]]:
    """tau intervals in which several stationary regimes coexist.

    The number of roots of h(Omega) = M0 changes only at the fold values of tau; it is counted
    between consecutive fold values, and adjacent intervals with more than one regime are
    merged. Each item: ``tau_min``, ``tau_max`` and ``max_regimes`` (the largest count inside).
    """
    p = _as_rotor(p)
    if omega_max is None:
        omega_max = _default_omega_max(p)
    folds = fold_points(p, resistance, omega_max)
    edges = [0.0] + [float(f["omega"]) for f in folds] + [omega_max]
    taus = sorted({float(f["tau"]) for f in folds})
    out: list[dict[str, float | int]] = []
    for lo, hi in zip(taus[:-1], taus[1:], strict=True):
        count = len(_monotone_roots(0.5 * (lo + hi) * p.M0_per_tau, p, resistance, edges))
        if count < 2:
            continue
        if out and out[-1]["tau_max"] == lo:
            out[-1]["tau_max"] = hi
            out[-1]["max_regimes"] = max(int(out[-1]["max_regimes"]), count)
        else:
            out.append({"tau_min": lo, "tau_max": hi, "max_regimes": count})
    return out


def jump_points(
    p: RotorParams | Mapping[str, Any] | None = None,
    resistance: Resistance = EXACT,
    omega_max: float | None = None,
) -> dict[str, list[dict[str, Any]]]:
    """Jumps of the stationary speed for a quasi-static increase and decrease of tau.

    ``up``: start on the lowest branch and increase tau. The branch ends at the next fold
    maximum Omega_a of h (tau = h(Omega_a)/M0_per_tau) and the speed jumps (A -> B of Fig. 3)
    to the smallest Omega > Omega_a with h(Omega) = h(Omega_a); from there the sweep goes on to
    the next maximum. ``down``: start above all folds and decrease tau; the branch ends at the
    next fold minimum Omega_d below and the speed drops (D -> C) to the largest Omega < Omega_d
    with h(Omega) = h(Omega_d). Each jump: ``tau``, ``omega_before``, ``omega_after`` [rad/s]
    and ``resonances``: the 1-based i with |omega_before - omega_i| <= 3 n_i (else the nearest
    omega_i): the resonances whose fold ends the branch.
    Lists are in the order of the sweep (``up`` by increasing, ``down`` by decreasing speed).
    """
    p = _as_rotor(p)
    md = modal_data(p)
    if omega_max is None:
        omega_max = _default_omega_max(p)
    folds = fold_points(p, resistance, omega_max)
    fold_w = [float(f["omega"]) for f in folds]
    maxima = [float(f["omega"]) for f in folds if f["kind"] == "max"]
    minima = [float(f["omega"]) for f in folds if f["kind"] == "min"]

    def record(tau: float, before: float, after: float) -> dict[str, Any]:
        dist = np.abs(before - md.omega)
        near = [i + 1 for i in range(3) if dist[i] <= 3.0 * md.n[i]] or [int(np.argmin(dist)) + 1]
        return {"tau": tau, "omega_before": before, "omega_after": after, "resonances": near}

    up: list[dict[str, Any]] = []
    w = 0.0
    top = omega_max
    while any(x > w for x in maxima):
        w_a = min(x for x in maxima if x > w)
        h_a = float(_demand(w_a, p, resistance))
        while float(_demand(top, p, resistance)) <= h_a:  # h grows without bound
            top *= 2.0
        edges = [w_a] + [x for x in fold_w if x > w_a] + [top]
        w_b = min(r for r in _monotone_roots(h_a, p, resistance, edges)
                  if r > w_a * (1.0 + 1e-9))
        up.append(record(h_a / p.M0_per_tau, w_a, float(w_b)))
        w = w_b

    down: list[dict[str, Any]] = []
    w = math.inf
    while any(x < w for x in minima):
        w_d = max(x for x in minima if x < w)
        h_d = float(_demand(w_d, p, resistance))
        edges = [0.0] + [x for x in fold_w if x < w_d] + [w_d]
        w_c = max(r for r in _monotone_roots(h_d, p, resistance, edges)
                  if r < w_d * (1.0 - 1e-9))
        down.append(record(h_d / p.M0_per_tau, w_d, float(w_c)))
        w = w_c
    return {"up": up, "down": down}


def critical_eccentricity(
    p: RotorParams | Mapping[str, Any] | None = None,
    resistance: Resistance = EXACT,
    omega_range: tuple[float, float] | None = None,
) -> dict[str, float]:
    """Smallest eccentricity [m] at which several stationary regimes coexist (a fold appears).

    Delta L is proportional to e², Delta L = e² D(Omega), so h' = k_d + 2 k_c Omega + e² D'
    first vanishes at e_crit² = min over D' < 0 of (k_d + 2 k_c Omega)/(-D'(Omega)).
    ``omega_range`` [rad/s] restricts the search to one resonance zone (default: (0, 2 omega_2]).
    Returns ``e`` [m] (inf if D' >= 0 everywhere) and ``omega`` [rad/s], where the fold is born.
    """
    p = _as_rotor(p)
    unit = p._replace(e=1.0)  # D(Omega) = Delta L at e = 1 m
    md = modal_data(unit)
    lo, hi = omega_range if omega_range is not None else (0.0, 2.0 * md.omega[1])
    if not 0.0 <= lo < hi:
        raise ValueError(f"omega_range must satisfy 0 <= lo < hi; got {omega_range!r}")
    grid = _speed_grid(unit, hi)
    grid = grid[grid >= lo]

    def ratio(w):
        d = resistance.slope(w, unit)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(d < 0.0, (p.k_d + 2.0 * p.k_c * w) / -d, np.inf)

    r = ratio(grid)
    k = int(np.argmin(r))
    if not np.isfinite(r[k]):
        return {"e": math.inf, "omega": math.nan}
    a, b = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
    best = minimize_scalar(lambda w: float(ratio(w)), bounds=(a, b), method="bounded",
                           options={"xatol": 1e-10})
    w, val = (best.x, best.fun) if best.fun < r[k] else (grid[k], r[k])
    return {"e": float(math.sqrt(val)), "omega": float(w)}


# ---------------------------------------------------------------------------------------------
# Summary
# ---------------------------------------------------------------------------------------------


def _column_report(c: ColumnParams) -> dict[str, Any]:
    A, I = tube_section(c.D0, c.D1)
    m0 = c.rho * A
    m_col = m0 * c.L
    w_col = column_frequencies(c.E, I, m0, c.L)
    w_col_paper_m0 = column_frequencies(c.E, I, PRINTED["m0"], c.L)
    coeff_printed = 1.875 * math.sqrt(c.E * I / (m0 * c.L**4))
    m_r = reduced_tip_mass(m_col)
    return {
        "section": {"A": A, "I": I, "m0": m0, "m_col": m_col},
        "omega_col": {
            "printed": PRINTED["omega_col1"],
            "computed": [float(x) for x in w_col],
            "with_printed_m0": float(w_col_paper_m0[0]),
            "printed_formula_without_square": coeff_printed,
        },
        "m_r": {
            "printed": PRINTED["m_r"],
            "computed": m_r,
            "ratio_printed_to_computed": PRINTED["m_r"] / m_r,
        },
        "c1_column": {
            "m_r_computed_omega_col1_sq": m_r * float(w_col[0]) ** 2,
            "m_r_printed_omega_col1_printed_sq": PRINTED["m_r"] * PRINTED["omega_col1"] ** 2,
            "three_EI_over_L3": 3.0 * c.E * I / c.L**3,
        },
        "m1_from_column": m_r + c.m_star,
    }


def analyze(params: Mapping[str, Any] | None = None, **overrides: Any) -> dict[str, Any]:
    """The whole analytical model for the given parameters, as a JSON-ready dict.

    Keys: ``params``; ``omega`` [omega_1, omega_2, omega_3] [rad/s]; ``modes`` (rows in
    (q1, q2, q3)); ``modal_mass`` [kg]; ``n`` [1/s]; ``nu`` [-]; ``f`` and ``f_printed`` [m/s²];
    ``omega_col``, ``m_r``, ``c1_column`` and ``section`` (Eqs. 1-2, printed and computed);
    ``omega_ideal`` (speed without vibrations) [rad/s]; ``stationary`` and
    ``stationary_averaging`` (see ``stationary_regimes``); ``jumps`` = {``up``: the jump that
    leaves the lowest stable branch as tau increases (A -> B), ``down``: the jump that returns
    to it as tau decreases (D -> C)}, each None if there is none; ``jumps_all`` = the whole
    sweeps (see ``jump_points``); the same by averaging in ``jumps_averaging`` and
    ``jumps_averaging_all``; ``coexistence`` (tau ranges with several regimes);
    ``resistance_at_resonance`` (Delta L at each omega_i, exact and by Eq. 7); ``captured``: the
    run-up from rest ends on the lowest stationary regime (the first reached as Omega grows),
    and ``captured`` is True when that regime lies below omega_1.
    """
    p = rotor_params(params, **overrides)
    c = column_params(params, **overrides)
    md = modal_data(p)
    col = _column_report(c)
    w_ideal = _ideal_speed(p)

    stationary = stationary_regimes(p, EXACT)
    stationary_avg = stationary_regimes(p, AVERAGING)
    jumps = jump_points(p, EXACT)
    jumps_avg = jump_points(p, AVERAGING)

    def main_jumps(j: dict[str, list[dict[str, Any]]]) -> dict[str, Any]:
        # the jump leaving the lowest branch (increasing tau) and the one returning to it
        keys = ("tau", "omega_before", "omega_after")
        up = {k: j["up"][0][k] for k in keys} if j["up"] else None
        down = {k: j["down"][-1][k] for k in keys} if j["down"] else None
        return {"up": up, "down": down}

    lowest = stationary[0]["omega"] if stationary else None
    return {
        "params": {**p._asdict(), **c._asdict()},
        "omega": [float(x) for x in md.omega],
        "modes": md.u.tolist(),
        "modal_mass": [float(x) for x in md.M],
        "n": [float(x) for x in md.n],
        "nu": [float(x) for x in md.nu],
        "f": [float(x) for x in md.f],
        "f_printed": [float(x) for x in modal_forcing_as_printed(p.c2, p.e, md.u, md.M)],
        "f4": md.f4,
        **col,
        "omega_ideal": w_ideal,
        "resistance_at_resonance": {
            "exact": [float(vibration_resistance_exact(w, p)) for w in md.omega],
            "averaging_single": [
                float(averaged_resistance(md.omega[i], md.omega[i], md.f[i], md.g[i], md.f4,
                                          md.nu[i]))
                for i in range(3)
            ],
            "averaging_sum": [float(vibration_resistance_averaging(w, p)) for w in md.omega],
        },
        "stationary": stationary,
        "stationary_averaging": stationary_avg,
        "coexistence": coexistence_ranges(p, EXACT),
        "jumps": main_jumps(jumps),
        "jumps_all": jumps,
        "jumps_averaging": main_jumps(jumps_avg),
        "jumps_averaging_all": jumps_avg,
        "omega_final": lowest,
        "captured": bool(lowest is not None and lowest < md.omega[0]),
    }


def _fmt_regimes(regs: list[dict[str, Any]]) -> list[str]:
    lines = []
    for r in regs:
        a = r["amplitudes"]
        amp = ", ".join(f"{k}={v * 1e3:.3g} mm" for k, v in a.items())
        lines.append(
            f"    Omega* = {r['omega']:9.4f} rad/s (z = {r['z']:.4f})  "
            f"{'stable  ' if r['stable'] else 'UNSTABLE'}  Delta L = {r['resistance']:9.3f} N·m"
        )
        lines.append(f"        {amp}")
    return lines or ["    (none)"]


def _fmt_jump(name: str, j: dict[str, Any] | None) -> str:
    if j is None:
        return f"    {name}: none"
    return (
        f"    {name}: tau = {j['tau']:.4f}: Omega {j['omega_before']:.4f} -> "
        f"{j['omega_after']:.4f} rad/s"
    )


def format_report(result: dict[str, Any]) -> str:
    """Human-readable text of an ``analyze`` result."""
    r = result
    p = r["params"]
    w = r["omega"]
    lines = [
        "Rotor on a flexible column: analytical model (Jivkov & Zahariev 2016, Eqs. 1-9)",
        "  parameters: " + ", ".join(f"{k}={v:g}" for k, v in p.items()),
        "Column (Eqs. 1-2)",
        f"  omega_col = {r['omega_col']['computed'][0]:.3f}, "
        f"{r['omega_col']['computed'][1]:.1f} rad/s (printed {r['omega_col']['printed']}; "
        f"{r['omega_col']['with_printed_m0']:.3f} with the printed m0 = 1.0e3 kg/m)",
        f"  m_r = {r['m_r']['computed']:.1f} kg = m_col/4 (printed {r['m_r']['printed']:.0f} kg, "
        f"{r['m_r']['ratio_printed_to_computed']:.2f}x)",
        "Spectrum and modes (Eqs. 4-5, 8)",
        f"  omega_1 = {w[0]:.4f}, omega_2 = {w[1]:.4f}, omega_3 = {w[2]:.4f} rad/s",
    ]
    for i in range(3):
        lines.append(
            f"  mode {i + 1}: u = {{{', '.join(f'{x:.4g}' for x in r['modes'][i])}}}, "
            f"M = {r['modal_mass'][i]:.5g} kg, nu = {r['nu'][i]:.4f}, f = {r['f'][i]:.4g} m/s²"
        )
    res = r["resistance_at_resonance"]
    lines.append("  Delta L at omega_i [N·m]: exact "
                 + ", ".join(f"{x:.4g}" for x in res["exact"])
                 + "; Eq. 7 single " + ", ".join(f"{x:.4g}" for x in res["averaging_single"])
                 + "; Eq. 7 sum " + ", ".join(f"{x:.4g}" for x in res["averaging_sum"]))
    lines.append(f"Stationary regimes at tau = {p['tau']:g} "
                 f"(speed without vibrations {r['omega_ideal']:.4f} rad/s), exact:")
    lines += _fmt_regimes(r["stationary"])
    lines.append("  by averaging (Eq. 7):")
    lines += _fmt_regimes(r["stationary_averaging"])
    lines.append("Coexistence of several regimes (exact):")
    lines += [f"    tau in ({c['tau_min']:.4f}, {c['tau_max']:.4f}): up to {c['max_regimes']}"
              " regimes" for c in r["coexistence"]]
    if not r["coexistence"]:
        lines.append("    none")
    for title, key in (("exact", "jumps_all"), ("averaging", "jumps_averaging_all")):
        lines.append(f"Jumps for a quasi-static sweep of tau, {title}:")
        for name, label in (("up", "increasing tau (A->B)"), ("down", "decreasing tau (D->C)")):
            for j in r[key][name]:
                near = ", ".join(f"omega_{i}" for i in j["resonances"])
                lines.append(_fmt_jump(f"{label}, near {near}", j))
            if not r[key][name]:
                lines.append(f"    {label}: none")
    fin = r["omega_final"]
    lines.append(
        f"Run-up from rest ends at {fin:.4f} rad/s: "
        + ("CAPTURED below omega_1" if r["captured"] else "passes omega_1")
        if fin is not None
        else "Run-up from rest: no stationary regime"
    )
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------
# Plot
# ---------------------------------------------------------------------------------------------


def plot_sommerfeld(
    params: RotorParams | Mapping[str, Any] | None,
    path: str,
    taus: list[float] | None = None,
    z_max: float | None = None,
) -> str:
    """Fig. 3-style plot saved as PNG at ``path``; returns ``path``.

    Top: amplitudes against z = Omega/omega_1: the stator |q1| (exact) with a_1, a_2 (Eq. 6),
    and the rotor relative to the stator |q2 - q1| (exact) with |g_1| a_1 (Eq. 6, mode 1).
    Bottom: L(z) = M_c + Delta L (exact and Eq. 8), the motor lines M_d(z) for several tau
    (default: the parameters' tau, the jump values and the middle of the first coexistence
    range), stationary regimes (filled: stable, open: unstable) and the jumps A -> B
    (increasing tau) and D -> C (decreasing tau), primed for the later jumps of a sweep.
    """
    from matplotlib.figure import Figure  # lazy: plotting is optional

    p = _as_rotor(params)
    md = modal_data(p)
    w1 = md.omega[0]
    if z_max is None:
        z_max = 1.25 * md.omega[1] / w1
    sweeps = jump_points(p, EXACT)
    ups = [j for j in sweeps["up"] if j["omega_before"] < z_max * w1]
    downs = sorted((j for j in sweeps["down"] if j["omega_before"] < z_max * w1),
                   key=lambda j: j["omega_before"])
    Om = np.unique(np.concatenate([np.linspace(1e-3, z_max * w1, 4000),
                                   _speed_grid(p, z_max * w1, 10)]))
    z = Om / w1
    if taus is None:
        taus = [p.tau] + [j["tau"] for j in ups + downs]
        coexist = coexistence_ranges(p, EXACT)
        if coexist:
            taus.append(0.5 * (coexist[0]["tau_min"] + coexist[0]["tau_max"]))
        taus = sorted({round(float(t), 4) for t in taus})

    fig = Figure(figsize=(8.5, 9.0), constrained_layout=True)
    ax1, ax2 = fig.subplots(2, 1, sharex=True, height_ratios=[1.0, 1.4])
    amp = steady_state_amplitudes(Om, p)
    ax1.plot(z, amp["q1"] * 1e3, "k-", lw=1.8, label="|q1| stator (exact)")
    ax1.plot(z, amp["rel_x"] * 1e3, "-", color="0.55", lw=1.5,
             label="|q2 - q1| rotor centre rel. stator (exact)")
    for i, style in ((0, "C0--"), (1, "C1--")):
        zi = np.abs(Om / md.omega[i] - 1.0) < 0.35
        a = averaged_amplitude(Om[zi], md.omega[i], md.f[i], md.nu[i])
        ax1.plot(z[zi], a * 1e3, style, label=f"Eq. 6: a{i + 1} (ν{i + 1} = {md.nu[i]:.3f})")
    zi = np.abs(Om / w1 - 1.0) < 0.35
    ax1.plot(z[zi], abs(md.g[0]) * averaged_amplitude(Om[zi], w1, md.f[0], md.nu[0]) * 1e3,
             "C0:", lw=1.8, label="Eq. 6: |g1| a1 (rotor, mode 1)")
    ax1.set_ylabel("amplitude [mm]")
    ax1.set_title(f"Passage through resonance: e = {p.e:g} m, b1 = {p.b1:g}, b2 = {p.b2:g}, "
                  f"b3 = {p.b3:g} N·s/m")
    ax1.legend(fontsize=8, loc="upper left")
    ax1.grid(alpha=0.3)

    L_ex = common_resistance(Om, p, EXACT)
    ax2.plot(z, L_ex, "k-", lw=2.0, label="L = M_c + ΔL (exact)")
    ax2.plot(z, common_resistance(Om, p, AVERAGING), "C3--", lw=1.2, label="L (Eq. 8, averaging)")
    ax2.plot(z, resistant_torque(Om, p), color="0.6", lw=1.0, label="M_c")
    for k, t in enumerate(taus):
        col = f"C{k % 10}"
        pt = p._replace(tau=float(t))
        ax2.plot(z, driving_torque(Om, pt), color=col, lw=0.9, alpha=0.8,
                 label=f"M_d, τ = {t:g}")
        for r in stationary_regimes(pt, EXACT):
            ax2.plot(r["z"], p.M0_per_tau * t - p.k_d * r["omega"], "o", color=col,
                     mfc=col if r["stable"] else "white", ms=6, zorder=5)
    for jlist, labels in ((ups, ("A", "B")), (downs, ("D", "C"))):
        for n, jj in enumerate(jlist):
            prime = "'" * n
            w = np.array([jj["omega_before"], jj["omega_after"]])
            y = p.M0_per_tau * jj["tau"] - p.k_d * w
            ax2.annotate("", xy=(w[1] / w1, y[1]), xytext=(w[0] / w1, y[0]),
                         arrowprops={"arrowstyle": "->", "color": "m", "lw": 1.5})
            for wi, yi, lab, off in zip(w, y, labels, ((5, 6), (-4, -16)), strict=True):
                ax2.annotate(lab + prime, (wi / w1, yi), textcoords="offset points",
                             xytext=off, color="m", fontsize=10, fontweight="bold")
    ax3 = ax2.twinx()  # Delta L alone: visible even when it is small against M_c
    dl_ex = EXACT.torque(Om, p)
    ax3.plot(z, dl_ex, ":", color="k", lw=1.0)
    ax3.plot(z, AVERAGING.torque(Om, p), ":", color="C3", lw=1.0)
    ax3.set_ylim(0.0, 3.0 * float(np.max(dl_ex)) + 1e-12)
    ax3.set_ylabel("ΔL [N·m] (dotted: exact black, Eq. 7 red)")
    ax2.set_xlabel("z = Ω / ω1")
    ax2.set_ylabel("torque [N·m]")
    ax2.set_ylim(0.0, 1.1 * max(float(np.max(L_ex)), p.M0_per_tau * max(taus)))
    ax2.set_xlim(0.0, z_max)
    ax2.legend(fontsize=7, ncol=2, loc="upper left")
    ax2.grid(alpha=0.3)
    fig.savefig(path, dpi=120)
    return path
