"""The exact steady state of the rotor on the column at constant speed: the complex frequency
response of the 3-DOF structure to the unbalance, the exact mean vibration torque (the exact
form of Eq. 7) and the amplitudes, valid at every speed (``docs/analytic.md``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from .parameters import RotorParams, as_rotor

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
    p = as_rotor(p)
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
    p = as_rotor(p)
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
    p = as_rotor(p)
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
    p = as_rotor(p)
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
    p = as_rotor(p)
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
