"""The data of the rotor on the elastic column (Jivkov & Zahariev 2016, Section 3), in one place.

- ``PARAMETERS``: the settable parameters of the model, name → (default, unit, description);
  the engine model (``rotor_column.build``) and the analytical model (``equations``) both read
  their defaults here.
- ``PAPER_DATA``: further data of the paper that only the analytical model takes (the torque
  scale of Eq. 9 and the steel column that feeds the Eq. 1–2 report), same form. The engine
  model fixes M0 = ``M0_PER_TAU``·τ and takes ``m1`` and ``c1`` directly instead.
- ``RULES``: one rule (``mbs.app.usage.Rule``) per name of both tables: what the quantity is
  (named in error messages) and the bound its value must meet in the engine model and in the
  analytical model (which needs more: e.g. dampers > 0, since an undamped resonance has no
  steady state); ``mbs run`` and ``mbs analytic`` check ``--set`` values against it.
- ``PRINTED``: numbers printed in the paper, for comparison with the computed ones.

Derived figures (the column's reduced mass, the spectrum, ...) are computed, never set: see
``modal`` and ``column``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, NamedTuple

import numpy as np

from mbs.base.errors import ModelError
from mbs.base.parameters import NON_NEGATIVE, POSITIVE, Rule, at_most, between

#: Constant driving torque per unit drive level [N·m]: M0 = 300·τ (Eq. 9).
M0_PER_TAU = 300.0

#: The largest drive level [-] of both models: M0 = 30 kN·m, whose speed without vibrations
#: (M0 = k_d·Ω + k_c·Ω² with the defaults) is 233 rad/s, 8 times the highest natural frequency
#: ω2 = 29 rad/s. The models describe run-ups through the column resonances; far larger values
#: only give absurd speeds (and, in the engine model, a step count that grows with the speed).
MAX_TAU = 100.0
_TAU_NOTE = ("the cap MAX_TAU of mbs.models.rotor_column.parameters, an ideal speed of "
             "233 rad/s; raise it there for a stronger drive")

PARAMETERS = {
    "m1": (12000.0, "kg", "stator mass: reduced column mass m_r plus gondola m*"),
    "m2": (1600.0, "kg", "rotor mass"),
    "c1": (9.6e6, "N/m", "column bending stiffness at the top"),
    # CORRECTION: printed 0.4e4 N/m; only 4.0e5 N/m reproduces the printed omega_1 = 15.3 1/s
    # and nu_1 = 0.22.
    "c2": (4.0e5, "N/m", "lateral shaft stiffness (printed 0.4e4 is a misprint)"),
    "b1": (10e3, "N·s/m", "column damping"),
    "b2": (11e3, "N·s/m", "rotor damping along X (absolute)"),
    # b3 is not given in the paper: taken equal to b2.
    "b3": (11e3, "N·s/m", "rotor damping along Y (absolute)"),
    # The printed unit "m^4" is a misprint for kg·m².
    "J_C": (100.0, "kg·m²", "rotor polar moment of inertia"),
    "e": (0.002, "m", "rotor eccentricity"),
    "tau": (1.7, "-", "drive level: M0 = 300·tau N·m"),
    "k_d": (12.0, "N·m·s", "slope of the driving torque M_d = M0 − k_d·Ω"),
    "k_c": (0.5, "N·m·s²", "resistance M_c = k_c·Ω²"),
    "omega0": (0.0, "rad/s", "initial rotor speed"),
    "quake_start": (0.0, "s", "start of the earthquake scenario's ground motion"),
}

PAPER_DATA = {
    "M0_per_tau": (M0_PER_TAU, "N·m", "starting torque per unit tau, M0 = M0_per_tau·tau"),
    "L": (20.0, "m", "column height"),
    "rho": (8100.0, "kg/m³", "column density"),
    "D0": (2.0, "m", "column outer diameter"),
    "D1": (1.96, "m", "column inner diameter"),
    "E": (2.1e11, "Pa", "column Young's modulus (not given in the paper: steel)"),
    "m_star": (2300.0, "kg", "gondola (stator) mass"),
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


RULES: dict[str, Rule] = {
    "m1": Rule("mass", POSITIVE, POSITIVE),
    "m2": Rule("mass", POSITIVE, POSITIVE),
    "c1": Rule("stiffness", NON_NEGATIVE, POSITIVE),
    "c2": Rule("stiffness", NON_NEGATIVE, POSITIVE),
    "b1": Rule("damping coefficient", NON_NEGATIVE, POSITIVE),
    "b2": Rule("damping coefficient", NON_NEGATIVE, POSITIVE),
    "b3": Rule("damping coefficient", NON_NEGATIVE, POSITIVE),
    "J_C": Rule("inertia", POSITIVE, POSITIVE),
    "e": Rule("eccentricity", NON_NEGATIVE, NON_NEGATIVE),
    "tau": Rule("motor-size factor", at_most(MAX_TAU), between(0.0, MAX_TAU, above=True),
                note=_TAU_NOTE),
    "k_d": Rule("torque coefficient", None, NON_NEGATIVE),
    "k_c": Rule("torque coefficient", None, NON_NEGATIVE),
    "omega0": Rule("initial speed", None, None),
    "quake_start": Rule("time", None, None),
    "M0_per_tau": Rule("torque", None, POSITIVE),
    "L": Rule("length", None, POSITIVE),
    "rho": Rule("density", None, POSITIVE),
    "D0": Rule("diameter", None, POSITIVE),
    "D1": Rule("diameter", None, NON_NEGATIVE),
    "E": Rule("Young's modulus", None, POSITIVE),
    "m_star": Rule("mass", None, NON_NEGATIVE),
}


def check_model_params(params: Mapping[str, Any]) -> dict[str, float]:
    """The engine model's parameters: ``PARAMETERS`` defaults updated by ``params`` (as floats).

    Raises ModelError naming an unknown parameter, one that is not finite or one that breaks
    its ``RULES[name].model`` bound.
    """
    p = {k: v[0] for k, v in PARAMETERS.items()}
    for k, v in params.items():
        if k not in PARAMETERS:
            raise ModelError(f"rotor_column: unknown parameter {k!r}. "
                             f"Valid parameters: {list(PARAMETERS)}")
        p[k] = float(v)
    for k, value in p.items():
        if not math.isfinite(value):
            raise ModelError(f"rotor_column: parameter {k} must be finite, got {value}")
        bound = RULES[k].model
        if bound is not None and not bound.holds(value):
            note = f" ({RULES[k].note})" if RULES[k].note else ""
            raise ModelError(f"rotor_column: parameter {k} must be {bound.text}{note}, "
                             f"got {value}")
    return p


# ---------------------------------------------------------------------------------------------
# The analytical model's parameters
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


def _entry(name: str) -> tuple[float, str, str]:
    return PARAMETERS[name] if name in PARAMETERS else PAPER_DATA[name]


#: Defaults and units of the analytical model's names, read from the tables above.
ROTOR_DEFAULTS: dict[str, float] = {k: _entry(k)[0] for k in RotorParams._fields}
ROTOR_UNITS: dict[str, str] = {k: _entry(k)[1] for k in RotorParams._fields}
COLUMN_DEFAULTS: dict[str, float] = {k: _entry(k)[0] for k in ColumnParams._fields}
COLUMN_UNITS: dict[str, str] = {k: _entry(k)[1] for k in ColumnParams._fields}
_ANALYSIS_NAMES = [*RotorParams._fields, *ColumnParams._fields]
#: The parameters that the engine model and the analytical model share, in table order.
SHARED_KEYS: tuple[str, ...] = tuple(k for k in RotorParams._fields if k in PARAMETERS)


def _check_number(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(
            f"parameter '{name}' must be a real number; got {type(value).__name__} {value!r}"
        )
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"parameter '{name}' must be finite; got {value}")
    rule = RULES[name]
    bound = rule.analysis or rule.model
    if bound is not None and not bound.holds(value):
        note = f" ({rule.note})" if rule.note else ""
        raise ValueError(f"parameter '{name}' ({rule.what}) must be {bound.ascii}{note}; "
                         f"got {value}")
    return value


def _merge(
    fields: tuple[str, ...], params: Mapping[str, Any] | None, overrides: Mapping[str, Any]
) -> dict[str, float]:
    """Defaults of ``fields`` updated by ``params`` then ``overrides``; every name of the
    analytical model is accepted, those outside ``fields`` are checked and ignored."""
    given: dict[str, Any] = {}
    if params is not None:
        if not isinstance(params, Mapping):
            raise TypeError(
                f"params must be a mapping of parameter names to numbers or None; "
                f"got {type(params).__name__}"
            )
        given.update(params)
    given.update(overrides)
    unknown = sorted(k for k in given if k not in _ANALYSIS_NAMES)
    if unknown:
        raise ValueError(
            f"unknown parameter(s) {unknown}; valid names: {sorted(_ANALYSIS_NAMES)}"
        )
    out = {k: _entry(k)[0] for k in fields}
    for k, v in given.items():
        if k in out:
            out[k] = _check_number(k, v)
    return out


def rotor_params(params: Mapping[str, Any] | None = None, **overrides: Any) -> RotorParams:
    """Validated rotor parameters: the defaults of Section 3 updated by ``params`` and overrides.

    Unknown names raise ValueError listing the valid names; masses, stiffnesses, dampers, tau and
    M0_per_tau must be > 0, ``e``, ``k_d``, ``k_c`` >= 0 with ``k_d + k_c > 0`` (a bounded speed).
    Column names (``L``, ``rho``, ...) are accepted and ignored here.
    """
    merged = _merge(RotorParams._fields, params, overrides)
    if merged["k_d"] == 0.0 and merged["k_c"] == 0.0:
        raise ValueError(
            "parameters 'k_d' and 'k_c' must not both be 0 (the speed would grow without bound)"
        )
    return RotorParams(**merged)


def column_params(params: Mapping[str, Any] | None = None, **overrides: Any) -> ColumnParams:
    """Validated column parameters (defaults of Section 3); rotor names are accepted and ignored.

    Requires ``0 <= D1 < D0``.
    """
    merged = _merge(ColumnParams._fields, params, overrides)
    if not merged["D1"] < merged["D0"]:
        raise ValueError(
            f"parameter 'D1' (inner diameter) must be smaller than 'D0' (outer diameter); "
            f"got D1={merged['D1']}, D0={merged['D0']}"
        )
    return ColumnParams(**merged)


def as_rotor(p: RotorParams | Mapping[str, Any] | None) -> RotorParams:
    """``p`` itself if it is a RotorParams, else :func:`rotor_params` of it."""
    if isinstance(p, RotorParams):
        return p
    return rotor_params(p)
