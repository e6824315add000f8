"""The NREL 5-MW's tower and blades as beam finite elements from its ElastoDyn files, reduced
to the modes the model keeps, and the mass budget of the rotor–nacelle assembly."""

from __future__ import annotations

import dataclasses
import functools
from pathlib import Path

import numpy as np

from mbs.flex.fem import ModalBeam, SectionTable, beam_fe_from_sections, modal_reduction
from mbs.flex.flexible import FlexibleBodyData, flexible_body_from_beam
from mbs.flex.invariants import lumped_mass_properties
from mbs.io import ElastoDynMain, read_elastodyn
from mbs.turbine import TurbineGeometry

#: The shipped ElastoDyn files of the land-based NREL 5-MW (``models/data/nrel5mw``).
DATA = Path(__file__).resolve().parent.parent / "data" / "nrel5mw"
MAIN_FILE = DATA / "NREL5MW_ED_Onshore.dat"

#: Tower body axes → world (ElastoDyn's tower-base axes: x downwind, y left, z up): body x
#: (the beam axis) → z, body y → −y, body z → x. Fore–aft (world x) is the tower's body z
#: (modes ``bend_z``, the file's ``TwFAStif``), side-to-side (world y) its body y (``bend_y``,
#: ``TwSSStif``).
R_TOWER = np.array([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]])

#: Steel of the tower for the properties the ElastoDyn table leaves out (axial and torsion:
#: no mode of either is kept): E [Pa], ρ [kg/m³] (ElastoDyn's 8 500 with paint and flanges),
#: Poisson's ratio.
STEEL = (2.1e11, 8500.0, 0.3)
#: Radius of gyration [m] of a blade section about its span axis, for the axial and torsional
#: properties the ElastoDyn blade table leaves out (no mode of either is kept; they set the
#: section's polar inertia ρA·r² only).
BLADE_GYRATION = 0.5


@functools.lru_cache(maxsize=4)
def elastodyn(path: str = str(MAIN_FILE)) -> ElastoDynMain:
    """The parsed ElastoDyn main file (with its tower and blade files), cached."""
    return read_elastodyn(path)


def geometry(main: ElastoDynMain) -> TurbineGeometry:
    return TurbineGeometry.from_elastodyn(main)


def tower_table(main: ElastoDynMain) -> SectionTable:
    """The tower's station table with ElastoDyn's adjustment factors: fore–aft EI as the flap
    column (body z), side-to-side EI as the edge column (body y)."""
    t = main.tower
    E, rho, nu = STEEL
    rhoA = t.mass_density * t.mass_adjust
    EI_fa = t.fa_stiffness * t.fa_stiffness_adjust
    EI_ss = t.ss_stiffness * t.ss_stiffness_adjust
    EA = E * rhoA / rho
    return SectionTable.from_fractions(
        main.tower_length, t.height_fraction, rhoA=rhoA, EI_flap=EI_fa, EI_edge=EI_ss, EA=EA,
        GJ=0.5 * (EI_fa + EI_ss) / (1.0 + nu))


def blade_table(main: ElastoDynMain, k: int = 0) -> SectionTable:
    """Blade ``k``'s station table: span from the root (``TipRad − HubRad``), mass with
    ``AdjBlMs``, flap and edge EI (principal) with ``AdjFlSt``, ``AdjEdSt``, the structural
    twist (positive about the span axis x)."""
    b = main.blades[k]
    rhoA = b.mass_density * b.mass_adjust
    EI_f = b.flap_stiffness * b.flap_stiffness_adjust
    EI_e = b.edge_stiffness * b.edge_stiffness_adjust
    r2 = BLADE_GYRATION ** 2
    return SectionTable.from_fractions(
        main.blade_length, b.span_fraction, rhoA=rhoA, EI_flap=EI_f, EI_edge=EI_e,
        EA=(EI_f + EI_e) / r2, GJ=0.1 * EI_f, twist=np.radians(b.structural_twist_deg))


def blade_beam(main: ElastoDynMain, flap_modes: int, edge_modes: int, elements: int,
               k: int = 0) -> ModalBeam:
    """Blade ``k`` clamped at its root, not rotating: flapwise (``bend_z``) and edgewise
    (``bend_y``) modes by the family holding most of their energy (twist couples them),
    consistent mass, the mesh ``elements`` equal elements (0: the file's stations)."""
    fe = beam_fe_from_sections(blade_table(main, k), elements or None)
    modes = {}
    if flap_modes:
        modes["bend_z"] = flap_modes
    if edge_modes:
        modes["bend_y"] = edge_modes
    return modal_reduction(fe, modes=modes or {"bend_z": 1}, mass="consistent")


def _part(mass: float, com, inertia) -> tuple[float, np.ndarray, np.ndarray]:
    return float(mass), np.asarray(com, dtype=float), np.asarray(inertia, dtype=float)


def rna_properties(main: ElastoDynMain, blade: ModalBeam) -> tuple[float, np.ndarray,
                                                                   np.ndarray]:
    """The rotor–nacelle assembly as one rigid body in the tower-top frame (rotor at azimuth
    0): nacelle (a point mass: ElastoDyn gives it a yaw inertia only, which acts through a yaw
    degree of freedom, held here as in the report's Table 9-1), hub (a
    thin disc of polar inertia ``HubIner``), generator (``GenIner·GBRatio²`` about the shaft,
    a disc) and the blades."""
    g = geometry(main)
    shaft = g.shaft_frame()
    parts = []
    parts.append(_part(main.nacelle_mass, g.nacelle_com().position, np.zeros((3, 3))))
    disc = np.diag([1.0, 0.5, 0.5])
    R = shaft.rotation
    hub = g.hub_com()
    parts.append(_part(main.hub_mass, hub.position, R @ (main.hub_inertia * disc) @ R.T))
    j_gen = main.generator_inertia * main.gearbox_ratio ** 2
    parts.append(_part(0.0, shaft.position, R @ (j_gen * disc) @ R.T))
    mb, cb, Jb = lumped_mass_properties(blade.masses, blade.positions, blade.inertias)
    for root in g.blade_root_frames(0.0):
        Rb = root.rotation
        parts.append(_part(mb, root.position + Rb @ cb, Rb @ Jb @ Rb.T))
    masses, centres, inertias = (np.array(column) for column in zip(*parts))
    return lumped_mass_properties(masses, centres, inertias)


def tower_beam(main: ElastoDynMain, modes: int, elements: int, top_mass: float,
               top_inertia: np.ndarray) -> ModalBeam:
    """The tower's modal beam: cantilever modes (``modes`` per direction) computed with the
    rotor–nacelle assembly as a point mass and inertia on the top node (a Ritz basis, as
    ElastoDyn's mode shapes carry the top mass), the nodes then stripped of it (the nacelle
    and rotor are bodies of their own). ``top_inertia`` about the top node, tower body axes."""
    sym = 0.5 * (top_inertia + top_inertia.T)
    fe = beam_fe_from_sections(tower_table(main), elements or None,
                               point_masses={-1: top_mass}, point_inertias={-1: sym})
    loaded = modal_reduction(fe, modes={"bend_y": modes, "bend_z": modes}, mass="consistent")
    masses = loaded.masses.copy()
    inertias = loaded.inertias.copy()
    masses[-1] -= top_mass
    inertias[-1] -= sym
    return dataclasses.replace(loaded, masses=masses, inertias=inertias)


def top_load(main: ElastoDynMain, blade: ModalBeam) -> tuple[float, np.ndarray]:
    """Mass [kg] and inertia about the tower top [kg·m²] (tower body axes) of the rotor–
    nacelle assembly, for the tower's Ritz basis."""
    m, c, J = rna_properties(main, blade)
    J_top = J + m * (c @ c * np.eye(3) - np.outer(c, c))
    return m, R_TOWER.T @ J_top @ R_TOWER


def beams(main: ElastoDynMain, p: dict) -> tuple[ModalBeam, ModalBeam]:
    """The blade's and the tower's modal beams of the checked parameters ``p`` (the tower's
    Ritz basis carrying the rotor–nacelle assembly of that blade)."""
    blade = blade_beam(main, p["blade_flap_modes"], p["blade_edge_modes"], p["blade_elements"])
    top_mass, top_inertia = top_load(main, blade)
    tower = tower_beam(main, p["tower_modes"], p["tower_elements"], top_mass, top_inertia)
    return blade, tower


def gravity(main: ElastoDynMain, on: bool) -> tuple[float, float, float]:
    """The world's gravity [m/s²]: the file's ``Gravity`` (standard gravity when it has none)
    along −z, or none."""
    g = main.gravity if main.gravity is not None else 9.80665
    return (0.0, 0.0, -g if on else 0.0)


def damped_body(name: str, beam: ModalBeam, ratios: np.ndarray,
                stiffening: bool = True) -> FlexibleBodyData:
    """A flexible body from a modal beam with modal damping ratios ``ratios`` [-] (one per
    mode; the basis is mass-normalized, ``D = diag(2 ζ ω)``)."""
    D = np.diag(2.0 * np.asarray(ratios, dtype=float) * beam.frequencies)
    return flexible_body_from_beam(name, beam, damping=D, stiffening=stiffening)


def blade_damping(main: ElastoDynMain, beam: ModalBeam, k: int = 0) -> np.ndarray:
    """ElastoDyn's blade damping ratios: ``BldFlDmp(1..2)`` for the flap modes in order,
    ``BldEdDmp(1)`` for the edge modes [%] → [-]."""
    b = main.blades[k]
    out = []
    for name in beam.mode_names:
        n = int(name[len(name.rstrip("0123456789")):])
        if name.startswith("bend_z"):
            table = b.flap_damping_percent
        else:
            table = b.edge_damping_percent
        out.append(table[min(n, len(table)) - 1] / 100.0)
    return np.array(out)


def tower_damping(main: ElastoDynMain, beam: ModalBeam) -> np.ndarray:
    """ElastoDyn's tower damping ratios: ``TwrFADmp(1..2)`` fore–aft (``bend_z``),
    ``TwrSSDmp(1..2)`` side-to-side (``bend_y``) [%] → [-]."""
    t = main.tower
    out = []
    for name in beam.mode_names:
        n = int(name[len(name.rstrip("0123456789")):])
        table = t.fa_damping_percent if name.startswith("bend_z") else t.ss_damping_percent
        out.append(table[min(n, len(table)) - 1] / 100.0)
    return np.array(out)
