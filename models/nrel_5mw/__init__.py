"""The NREL 5-MW reference turbine (land-based), built from its ElastoDyn input files.

The public data of Jonkman et al., *Definition of a 5-MW Reference Wind Turbine for Offshore
System Development* (NREL/TP-500-38060, 2009), in OpenFAST's ElastoDyn format, ship in
``models/data/nrel5mw`` and are read by :mod:`mbs.io`; the geometry (tower height, tower-top
to shaft, overhang, shaft tilt, precone, hub radius) is placed by :mod:`mbs.turbine`.

World axes are ElastoDyn's tower-base axes: **x downwind, y to the left looking downwind, z
up**; the tower base at the origin (on the moving base of the ground-motion scenarios).

Bodies and coordinates:

- ``tower``: the 87.6 m tower from its 11-station table (mass, fore–aft and side-to-side EI,
  ElastoDyn's adjustment factors; :class:`mbs.flex.fem.SectionTable`), beam finite elements
  reduced to ``tower_modes`` cantilever modes per direction computed with the rotor–nacelle
  assembly (RNA) on the top node (a Ritz basis; the nodes then carry the tower alone):
  ``tower.bend_z<k>`` fore–aft (world x), ``tower.bend_y<k>`` side-to-side (world −y). Its
  geometric stiffening includes the RNA's weight on the top node (P-delta, docs/formulation.md).
  Damping ratios from the file (``TwrFADmp``, ``TwrSSDmp``).
- ``nacelle``: a point mass (``NacMass`` at ``NacCMxn``, ``NacCMzn``) fixed on the tower's top
  node; the yaw bearing is held (no yaw degree of freedom, as the report's Table 9-1).
- ``generator``: the gearbox output reflected to the low-speed shaft, a massless frame on a
  revolute joint about the shaft axis (tilted ``ShftTilt``, ``Twr2Shft`` above the tower top,
  ``OverHang`` upwind) with the generator's inertia ``GenIner·GBRatio²`` as armature;
  coordinate ``generator`` [rad], held (prescribed at 0: the high-speed shaft brake) when
  ``generator_locked``, else driven by ``drive_torque·(1 − Ω/rated_speed)`` on it.
- ``hub``: ``HubMass`` at ``HubCM`` with the polar inertia ``HubIner`` (a thin disc), on a
  revolute joint relative to the generator: coordinate ``drivetrain`` [rad], the low-speed
  shaft's torsion, with ``DTTorSpr`` and ``DTTorDmp``. The rotor azimuth is ``generator +
  drivetrain``.
- ``blade1`` … ``blade3``: flexible blades from the 49-station table (mass with ``AdjBlMs``,
  principal flap and edge EI, structural twist), clamped to the hub at ``HubRad`` with
  ``PreCone``, blade 1 up at azimuth 0 and the others at equal azimuths in the sense of
  rotation (+x); modes ``blade<k>.bend_z<j>`` (flapwise, ``blade_flap_modes``) and
  ``bend_y<j>`` (edgewise, ``blade_edge_modes``), named by the family holding most of their
  energy; centrifugal and gravity stiffening on; damping from the file.

Ground: ``add_ground_motion`` puts every scenario on a base with ``ground.x``, ``ground.y``
(one moved by the earthquake, the other held) and the tilts ``ground.rx``, ``ground.ry``
held, so their reactions are the base shear [N] and the overturning moment [N·m].

Scenarios: ``decay`` (tower top displaced ``decay_top`` fore–aft from the static equilibrium,
parked), ``runup`` (free rotor from rest under the drive torque), ``earthquake`` (the seed
paper's ``0.2·G·π·cos(π t)`` side-to-side for 5 s, parked) and ``accelerogram`` (a record
file). Parked scenarios start at the static equilibrium under gravity (the hook
``initial_state``).

Linear analysis (``mbs analytic nrel_5mw``, :mod:`.linear`): the standstill modes at the
static equilibrium under gravity labelled as Table 9-1 (energy shares and multi-blade
coordinates, :mod:`mbs.analysis.labels`), the tower with the RNA as one rigid body, the clamped
blade, and a Campbell diagram 0–15 rpm. ``docs/nrel_5mw.md`` has the comparison.
"""

from __future__ import annotations

from .assembly import build, compiled, initial_state, prepare, replay_model
from .linear import (
    TABLE_9_1,
    analytic,
    blade,
    campbell,
    format_analytic,
    standstill,
    table_modes,
    tower_rna,
)
from .outputs import plot_campbell, plots, sensors, summary
from .parameters import FIGURES, PARAMETERS, RULES, SCENARIOS, check_params

#: The figure a sweep maps by default.
SUMMARY_KEYS = ("max_tower_top_side_side",)

__all__ = [
    "FIGURES", "PARAMETERS", "RULES", "SCENARIOS", "SUMMARY_KEYS", "TABLE_9_1", "analytic",
    "blade", "build", "campbell", "check_params", "compiled", "format_analytic",
    "initial_state", "plot_campbell", "plots", "prepare", "replay_model", "sensors",
    "standstill", "summary", "table_modes", "tower_rna",
]
