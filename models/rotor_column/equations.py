"""Analytical model of an unbalanced rotor on a flexible column (Jivkov & Zahariev 2016, Eqs. 1-9).

The system (the paper's Fig. 1c, Eq. 3 with the ground at rest) has the generalized coordinates
``q1`` (stator / column-tip displacement along X [m]), ``q2``, ``q3`` (rotor mass-centre
displacement along X, Y [m]) and ``q4`` (rotor angle [rad]), with

    T = 1/2 m1 q1'^2 + 1/2 m2 (q2'^2 + q3'^2) + 1/2 J_C q4'^2,
    V = 1/2 c1 q1^2 + 1/2 c2 [(q2 - q1 - e cos q4)^2 + (q3 - e sin q4)^2],

dampers ``b1`` on q1', ``b2`` on q2', ``b3`` on q3' and the torque ``M_d(Omega) - M_c(Omega)`` on
q4, where ``M_d = M0 - k_d Omega``, ``M_c = k_c Omega^2`` and ``M0 = M0_per_tau * tau`` (Eq. 9).
The vibration torque on the rotor is ``L_vib = -dV/dq4 = -c2 e (q2 - q1) sin q4 + c2 e q3 cos q4``.

The pieces live in their own modules and are gathered here, the model's public face:

* ``parameters``: the defaults and validation (``rotor_params``, ``column_params``) and the
  numbers printed in the paper,
* ``modal``: the column data of Eqs. 1-2 (cantilever frequencies, tip-reduced mass; the tube
  section is :func:`mbs.flex.fem.tube_section`), the spectrum and modes of Eqs. 4-5, modal
  masses, damping and forcing (Eq. 8's definitions), the averaging formulas of Eqs. 6-8
  (near-resonance amplitudes and resistance torques) and the torques of Eq. 9,
* ``steady_state``: the exact steady state at constant speed (complex frequency response of the
  3-DOF structure to the unbalance) and the exact mean vibration torque, valid at every speed,
* ``regimes``: stationary regimes, their stability (static criterion), fold points, the tau
  ranges where several regimes coexist and the jumps for quasi-static increase and decrease of
  tau,
* ``report``: ``analyze`` (JSON-ready summary), ``format_report`` and ``plot_sommerfeld``
  (Fig. 3 style).

Every place where the printed formulas were corrected is marked ``CORRECTION`` in these modules;
the derivations are in ``docs/analytic.md``.
"""

from __future__ import annotations

from .modal import (
    ModalData,
    averaged_amplitude,
    averaged_resistance,
    cantilever_eigenvalue,
    cantilever_mode_shape,
    column_frequencies,
    driving_torque,
    modal_damping,
    modal_data,
    modal_forcing,
    modal_forcing_as_printed,
    modal_masses,
    modal_vectors,
    natural_frequencies,
    reduced_tip_mass,
    resistant_torque,
    vibration_resistance_averaging,
    vibration_resistance_averaging_slope,
)
from .parameters import (
    COLUMN_DEFAULTS,
    COLUMN_UNITS,
    PRINTED,
    ROTOR_DEFAULTS,
    ROTOR_UNITS,
    ColumnParams,
    RotorParams,
    column_params,
    rotor_params,
)
from .regimes import (
    AVERAGING,
    EXACT,
    Resistance,
    coexistence_ranges,
    common_resistance,
    critical_eccentricity,
    fold_points,
    jump_points,
    net_torque,
    stationary_regimes,
)
from .report import (
    analyze,
    format_report,
    plot_sommerfeld,
)
from .steady_state import (
    dissipated_power_mean,
    steady_state_amplitudes,
    steady_state_phasors,
    vibration_resistance_exact,
    vibration_resistance_exact_slope,
    vibration_torque_mean,
)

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
    "vibration_resistance_averaging",
    "vibration_resistance_averaging_slope",
    "vibration_resistance_exact",
    "vibration_resistance_exact_slope",
    "vibration_torque_mean",
]
