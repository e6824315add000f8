"""Wind power generator: flexible tower, gondola, eccentric rotor on an elastic shaft, blades.

The numerical example of the seed paper (Section 4): the column of Section 3 as a modal flexible
body, the gondola with the stator on its top, the generator rotor with eccentricity ``e`` on an
elastic shaft, three flexible blades on the rotor, and ground shaking as prescribed (reonomic)
coordinates (Eqs. 11–13).

World axes (the paper's axes in brackets): **Z up** (the paper's Y: the column's axis, stiff);
**X horizontal in the rotor plane** (the paper's X: the soft direction of Fig. 1c, the direction
of the earthquake; "side–side" for the tower); **Y horizontal along the rotor axis** (normal to
the paper's XY plane; "fore–aft"). The rotor spins about +Y; a blade at azimuth ψ points along
``e_r = (sin ψ, 0, cos ψ)`` (ψ = 0: up), so the spin turns Z towards X.

Bodies and coordinates:

- ``tower``: the steel tube (L, D0, D1, ρ, E) from the beam finite elements (``mbs.flex.fem``), its
  body x axis turned to world Z by the root joint's orientation, clamped to the (moving) base.
  Modes ``tower.bend_y<k>`` displace the top along world X (side–side), ``tower.bend_z<k>``
  along world Y (fore–aft); ``tower_modes`` of each. The mode shapes are the cantilever modes of
  the tube carrying the top mass (gondola and rotor, with their rotary inertia) rigidly at its top
  node (a Ritz basis); the tower body's nodes carry the tube's own mass only.
- ``gondola``: the gondola with the stator (m* = 2.3 t), a rigid body fixed on the tower's top
  node (it follows the node's elastic displacement and rotation); its axes are the world axes.
- ``shaft_frame_x`` → ``shaft_frame_z``: massless frames on prismatic joints along the gondola's
  X and Z (coordinates ``shaft_x``, ``shaft_z`` [m]: the rotor centre relative to the gondola
  point on the shaft axis, at ``overhang`` ahead of the tower axis along +Y).
- ``hub``: the generator rotor and hub on a revolute joint about Y (``rotor_angle`` [rad]); the
  lateral shaft stiffness c2 and damping b2 are a spring–damper (gondola axes) between the
  gondola point ``shaft_stator`` and the rotor point ``shaft_rotor`` at distance ``e`` from the
  rotor's centre (the eccentricity, as in ``rotor_column``); the drive M_d − M_c of Eq. 9,
  ``M0 − k_d·Ω − k_c·Ω²`` with M0 = 300·τ N·m, acts on ``rotor_angle`` (its reaction on the
  gondola).
- ``blade1`` … ``blade<N>``: flexible blades (beam finite elements, geometric stiffening on),
  clamped to the hub at ``hub_radius`` and azimuths 2π(k−1)/N. A blade's body x axis is radial,
  its y axis in the rotor plane (edgewise: modes ``blade<k>.bend_y<j>``, stiffness EI_edge) and
  its z axis along +Y (flapwise: ``blade<k>.bend_z<j>``, EI_flap). ``rigid_blades=1`` makes them
  rigid bodies of the same mass and inertia; ``blades=0`` makes the rotor a rigid disc.

The rotor (hub plus blades) keeps the paper's mass m2 = 1.6 t and polar inertia J_C =
100 kg·m²: the hub gets ``m2 − N·m_blade`` and ``J_C − N·J_blade`` (J_blade the blade's moment
about the shaft axis), so the full model stays comparable with Eq. 3. The blade data (a small
glass-fibre blade, 2 m, 12 kg) are this model's own choice: the paper gives none.

Ground: the base moves by prescribed coordinates ``ground.x`` (the earthquake or the record),
``ground.y`` (held at 0) and the base rotations ``ground.rx``, ``ground.ry`` (held at 0): their
reactions are the base shear [N] along X, Y and the overturning moment [N·m] about X, Y through
the tower root. Gravity is left out, as in Eq. 3.

Scenarios: ``runup`` (from rest under M_d − M_c), ``earthquake`` (the paper's
``0.2·G·π·cos(π t)`` along X for 5 s from ``quake_start``; default 0 s, with the run-up, as in
``rotor_column``), ``accelerogram`` (the PEER ``.AT2`` or two-column text file ``record`` along
X from ``quake_start``). Linear analysis (``mbs analytic wind_turbine``): standstill modes against
the component finite-element frequencies, the reduction to ``rotor_column``, a Campbell diagram
in multi-blade coordinates, frequency responses from ground acceleration. ``docs/wind_turbine.md``
has the parameters, the checks and the figures; ``python -m mbs.models.wind_turbine --out DIR``
writes the figures.

The package: ``parameters`` (PARAMETERS with their RULES, SCENARIOS, the FIGURES of the
summary, the checks, the record), ``components`` (blade and tower from beam finite elements, the
rotor's mass budget), ``assembly`` (``build``, ``prepare``, ``compiled``), ``outputs``
(``sensors``, ``summary``), ``reduction`` (the Fig. 1c equivalent), ``linear`` (modes, Campbell
diagram, frequency responses, ``analytic``) and ``figures`` (``plots`` and the figures of the
linear analysis). This module is the model of the registry (``mbs.app.registry``): it exposes
``build``, ``PARAMETERS``, ``RULES``, ``SCENARIOS``, ``FIGURES`` and the hooks ``prepare``,
``replay_model`` (``mbs view`` of an accelerogram run needs no record file: the base motion is
replayed from the result), ``summary``, ``plots`` and ``analytic``.
"""

from __future__ import annotations

from .assembly import build, compiled, prepare, replay_model
from .components import blade_axes, blade_beam, rotor_properties, tower_beam, tower_body
from .figures import plot_campbell, plot_frf, plots, steady_speed
from .linear import (
    analytic,
    campbell,
    component_frequencies,
    format_analytic,
    ground_frf,
    label_modes,
    standstill,
)
from .outputs import sensors, summary
from .parameters import (
    FIGURES,
    G_PAPER,
    PARAMETERS,
    R_TOWER,
    RULES,
    SCENARIOS,
    check_params,
    load_record,
)
from .reduction import equivalent_rotor_column, reduced_model

__all__ = [
    "FIGURES", "G_PAPER", "PARAMETERS", "RULES", "R_TOWER", "SCENARIOS", "analytic",
    "blade_axes", "blade_beam", "build", "campbell", "check_params", "compiled",
    "component_frequencies", "equivalent_rotor_column", "format_analytic", "ground_frf",
    "label_modes", "load_record", "plot_campbell", "plot_frf", "plots", "prepare",
    "reduced_model", "replay_model", "rotor_properties", "sensors", "standstill",
    "steady_speed", "summary", "tower_beam", "tower_body",
]
