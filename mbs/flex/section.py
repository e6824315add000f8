"""Section properties of a circular tube for the beam finite elements (:mod:`mbs.fem`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .inputs import _finite_scalar, _positive_scalar

__all__ = ["TubeSection", "tube_section"]


@dataclass(frozen=True)
class TubeSection:
    """Properties of a circular tube section (SI units).

    Attributes: ``A`` area [m²]; ``I`` second moment of area about a diameter [m⁴];
    ``J`` polar moment = torsion constant [m⁴]; ``EA`` [N]; ``EI`` [N·m²]; ``GJ`` [N·m²];
    ``rhoA`` mass per length [kg/m]; ``rhoJ`` polar rotary inertia per length [kg·m];
    ``rhoI`` rotary inertia per length about a diameter [kg·m]; ``kappa`` Cowper's shear
    coefficient [-]; ``kGA`` shear stiffness [N]; ``E``, ``G`` [Pa]; ``rho`` [kg/m³].
    """

    A: float
    I: float  # noqa: E741 - the textbook symbol
    J: float
    EA: float
    EI: float
    GJ: float
    rhoA: float
    rhoJ: float
    rhoI: float
    kappa: float
    kGA: float
    E: float
    G: float
    rho: float


def tube_section(D_outer: float, D_inner: float, E: float, rho: float,
                 G: float | None = None) -> TubeSection:
    """Section properties of a circular tube.

    ``A = π(D_o² − D_i²)/4``, ``I = π(D_o⁴ − D_i⁴)/64``, ``J = 2I``; ``G`` defaults to
    ``E / (2(1 + 0.3))`` (steel, ν = 0.3). Cowper's (1966) shear coefficient of a hollow circle,
    ``κ = 6(1+ν)(1+m²)² / ((7+6ν)(1+m²)² + (20+12ν)m²)``, ``m = D_i/D_o``, ``ν = E/(2G) − 1``.

    Args:
        D_outer: outer diameter [m], > 0.
        D_inner: inner diameter [m], 0 ≤ D_inner < D_outer (0 for a solid rod).
        E: Young's modulus [Pa], > 0.
        rho: density [kg/m³], > 0.
        G: shear modulus [Pa], > 0; default ``E/2.6``.
    """
    D_outer = _positive_scalar("D_outer", D_outer)
    D_inner = _finite_scalar("D_inner", D_inner)
    if not 0.0 <= D_inner < D_outer:
        raise ValueError(
            f"D_inner must satisfy 0 <= D_inner < D_outer = {D_outer} m, got {D_inner}")
    E = _positive_scalar("E", E)
    rho = _positive_scalar("rho", rho)
    G = E / (2.0 * 1.3) if G is None else _positive_scalar("G", G)
    A = np.pi * (D_outer**2 - D_inner**2) / 4.0
    second = np.pi * (D_outer**4 - D_inner**4) / 64.0
    J = 2.0 * second
    nu = E / (2.0 * G) - 1.0
    m2 = (D_inner / D_outer) ** 2
    kappa = 6.0 * (1 + nu) * (1 + m2) ** 2 / ((7 + 6 * nu) * (1 + m2) ** 2 + (20 + 12 * nu) * m2)
    return TubeSection(A=A, I=second, J=J, EA=E * A, EI=E * second, GJ=G * J, rhoA=rho * A,
                       rhoJ=rho * J, rhoI=rho * second, kappa=kappa, kGA=kappa * G * A,
                       E=E, G=G, rho=rho)
