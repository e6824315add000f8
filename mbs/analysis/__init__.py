"""Analysis of a compiled model: static equilibrium, linearization, modes (rigid-body motions
reported as such), multi-blade coordinates, MAC, mode labels from energy shares, energy and
momentum."""

from .energy import mechanical_energy, momentum
from .equilibrium import Equilibrium, linearize_at_equilibrium, static_equilibrium
from .labels import BladeCoordinates, ModeLabel, energy_shares, label_modes, ordinal
from .linearize import (
    LinearModel,
    MBCModel,
    Modes,
    frequency_response,
    linearize,
    mac,
    mbc_average,
    mbc_transform,
    modes,
    rigid_body_shapes,
    track_modes,
)

__all__ = [
    "BladeCoordinates",
    "Equilibrium",
    "LinearModel",
    "MBCModel",
    "ModeLabel",
    "Modes",
    "energy_shares",
    "frequency_response",
    "label_modes",
    "linearize",
    "linearize_at_equilibrium",
    "mac",
    "mbc_average",
    "mbc_transform",
    "mechanical_energy",
    "modes",
    "momentum",
    "ordinal",
    "rigid_body_shapes",
    "static_equilibrium",
    "track_modes",
]
