"""Closed-form data of the rotor on the column: the column (Eqs. 1-2), the spectrum and modes
(Eqs. 4-5 and the definitions under Eq. 8), the averaging formulas (Eqs. 6-8) and the motor and
resistance characteristics (Eq. 9).

Every place where the printed formulas were corrected is marked ``CORRECTION``; the derivations
are in ``docs/analytic.md``. The tube section of the column is :func:`mbs.flex.fem.tube_section`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, NamedTuple

import numpy as np
from scipy.optimize import brentq

from .parameters import RotorParams, as_rotor

# ---------------------------------------------------------------------------------------------
# Column: Eqs. 1-2
# ---------------------------------------------------------------------------------------------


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
    p = as_rotor(p)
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


def averaging_amplitudes(
    Omega: np.ndarray | float, p: RotorParams | Mapping[str, Any] | None = None
) -> dict[str, np.ndarray]:
    """Averaged amplitudes ``a1``, ``a2``, ``a3`` [m] of the three resonances (Eq. 6)."""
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
    p = as_rotor(p)
    return p.M0_per_tau * p.tau - p.k_d * np.asarray(Omega, dtype=float)


def resistant_torque(
    Omega: np.ndarray | float, p: RotorParams | Mapping[str, Any] | None = None
) -> np.ndarray:
    """M_c(Omega) = k_c Omega² [N·m] (Eq. 9)."""
    p = as_rotor(p)
    return p.k_c * np.asarray(Omega, dtype=float) ** 2
