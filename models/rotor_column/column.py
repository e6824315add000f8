"""The paper's column (Jivkov & Zahariev 2016, Section 3) as beam finite elements.

The steel tube of the rotor on the elastic column, from the engine's generic beam elements
(:mod:`mbs.flex.fem`), with the figures of the paper's Eqs. 1–2 for comparison.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike

from mbs.flex.fem import ModalBeam, beam_fe, modal_reduction, tube_section
from mbs.flex.inputs import _finite_scalar, _positive_int

from .parameters import PAPER_DATA, PARAMETERS, PRINTED

#: Column data of the paper (SI), from ``parameters``: height [m], outer and inner diameter [m],
#: density [kg/m³], Young's modulus [Pa] (not printed; steel), stator and rotor masses [kg].
PAPER_COLUMN = {
    "length": PAPER_DATA["L"][0],
    "D_outer": PAPER_DATA["D0"][0],
    "D_inner": PAPER_DATA["D1"][0],
    "rho": PAPER_DATA["rho"][0],
    "E": PAPER_DATA["E"][0],
    "stator_mass": PAPER_DATA["m_star"][0],
    "rotor_mass": PARAMETERS["m2"][0],
}
#: Figures printed in the paper: first column frequency [rad/s], reduced tip mass [kg] (Eq. 2),
#: column bending stiffness c1 [N/m] (the model's default).
PAPER_PRINTED = {"omega_col1": PRINTED["omega_col1"], "m_r": PRINTED["m_r"],
                 "c1": PARAMETERS["c1"][0]}


def paper_column(n_elements: int = 40, tip_mass: float = 0.0, *,
                 tip_inertia: ArrayLike | None = None,
                 modes: int | Sequence[str] | Mapping[str, int] = 4, mass: str = "lumped",
                 shear: bool = False, rotary_inertia: bool = False,
                 E: float = PAPER_COLUMN["E"], rho: float = PAPER_COLUMN["rho"],
                 G: float | None = None) -> ModalBeam:
    """The steel tube column of the paper (L = 20 m, D0 = 2 m, D1 = 1.96 m) along body x.

    Clamped at node 0 (the ground); 40 elements by default (with the lumped mass the second
    bending frequency is then within 0.2 % of Eq. 1; 20 elements give −0.7 %). ``tip_mass``
    [kg] (e.g. stator + rotor, 3900 kg) and ``tip_inertia`` [kg·m²] ((3,) diagonal or (3, 3))
    sit at the top node. The defaults give the Euler–Bernoulli beam of Eq. 1 (no shear, no
    section rotary inertia); ``shear=True`` adds Timoshenko shear with Cowper's coefficient,
    ``rotary_inertia=True`` the section's rotary inertia. The four default modes are
    ``bend_y1, bend_z1, bend_y2, bend_z2``. ``E`` [Pa], ``rho`` [kg/m³], ``G`` [Pa] override
    the material.
    """
    sec = tube_section(PAPER_COLUMN["D_outer"], PAPER_COLUMN["D_inner"], E, rho, G)
    tip_mass = _finite_scalar("tip_mass", tip_mass)
    if tip_mass < 0.0:
        raise ValueError(f"tip_mass must be >= 0 kg, got {tip_mass}")
    options = {}
    if shear:
        options = {"kGA_y": sec.kGA, "kGA_z": sec.kGA}
    fe = beam_fe(PAPER_COLUMN["length"], EA=sec.EA, EIy=sec.EI, EIz=sec.EI, GJ=sec.GJ,
                 rhoA=sec.rhoA, rhoJ=sec.rhoJ, n_elements=n_elements, rhoIy=sec.rhoI,
                 rhoIz=sec.rhoI, rotary_inertia=rotary_inertia,
                 point_masses={-1: tip_mass},
                 point_inertias=None if tip_inertia is None else {-1: tip_inertia},
                 boundary="clamped-free", **options)
    return modal_reduction(fe, modes=modes, mass=mass)


def column_figures(n_elements: int = 40) -> dict[str, float]:
    """The column figures of Eq. 1 and Eq. 2: as printed, closed forms, and from the FE model.

    Keys (SI: rad/s, kg, N/m, N·m², kg/m):

    - ``omega_col1_paper``, ``m_r_paper``, ``c1_paper``: as printed (31.44, 9.7e3, 9.6e6).
    - ``omega_col1_eq1_unsquared``: Eq. 1 as printed, ``1.875·√(EI/(m0 H⁴))`` (the square is
      missing in print).
    - ``omega_col1_closed``, ``omega_col2_closed``: ``1.875²`` and ``4.694² × √(EI/(m0 H⁴))``
      (Eq. 1 with the squares), 31.33 and 196.4 rad/s.
    - ``omega_col1_fe``, ``omega_col2_fe``: first two bending frequencies of the Euler–Bernoulli
      FE model (lumped mass).
    - ``m_col``: column mass; ``m_r_closed = 0.25·m_col`` (exact first cantilever mode);
      ``m_r_fe = Σ m_i u_i1² / u_11²`` (Eq. 2, first FE mode normalized at the tip).
    - ``c1_fe = m_r_fe·ω_col1_fe²``: the tip stiffness matching both; ``c1_static = 3EI/L³``.
    - ``EI``, ``m0``: bending stiffness and mass per length.
    """
    n_elements = _positive_int("n_elements", n_elements)
    col = paper_column(n_elements=n_elements, modes={"bend_y": 2})
    sec = tube_section(PAPER_COLUMN["D_outer"], PAPER_COLUMN["D_inner"], PAPER_COLUMN["E"],
                       PAPER_COLUMN["rho"])
    L = PAPER_COLUMN["length"]
    scale = np.sqrt(sec.EI / (sec.rhoA * L**4))  # Eq. 1
    u = col.phi[:, 1, col.mode_index("bend_y1")]
    m_r_fe = float(np.sum(col.masses * u**2) / u[-1] ** 2)  # Eq. 2
    omega1 = float(col.frequencies[col.mode_index("bend_y1")])
    return {
        "omega_col1_paper": PAPER_PRINTED["omega_col1"],
        "m_r_paper": PAPER_PRINTED["m_r"],
        "c1_paper": PAPER_PRINTED["c1"],
        "omega_col1_eq1_unsquared": float(1.875 * scale),
        "omega_col1_closed": float(1.875**2 * scale),
        "omega_col2_closed": float(4.694**2 * scale),
        "omega_col1_fe": omega1,
        "omega_col2_fe": float(col.frequencies[col.mode_index("bend_y2")]),
        "m_col": float(sec.rhoA * L),
        "m_r_closed": float(0.25 * sec.rhoA * L),
        "m_r_fe": m_r_fe,
        "c1_fe": m_r_fe * omega1**2,
        "c1_static": float(3.0 * sec.EI / L**3),
        "EI": float(sec.EI),
        "m0": float(sec.rhoA),
    }
