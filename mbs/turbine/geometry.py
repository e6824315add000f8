"""Horizontal-axis turbine geometry as frames for :meth:`mbs.Model.add_body`: where the shaft,
the nacelle and hub mass centres and the blade roots are, and how their axes point, following
ElastoDyn's conventions.

Frames (all right-handed, lengths in m, angles in rad):

- **tower base** (ElastoDyn's tower-base system): origin at the tower base on its axis, z up
  along the tower, x downwind, y to the left looking downwind.
- **tower top** (yaw bearing): the tower-base axes moved up by the tower height (undeflected
  tower, zero yaw).
- **shaft**: origin at the rotor apex; x downwind along the tilted shaft, y = the tower-top y
  (to the left looking downwind), z up, perpendicular to the shaft. In the tower-top frame the
  apex is at ``(OverHang·cos τ, 0, Twr2Shft + OverHang·sin τ)`` with τ = ``ShftTilt`` and
  x = ``(cos τ, 0, sin τ)``. ElastoDyn's signs: ``OverHang`` < 0 puts the apex upwind of the
  yaw axis; τ < 0 lowers the downwind end of the shaft, so an upwind rotor is tilted up.
- **blade root** k (k = 0 … N−1): at rotor azimuth ψ_k = ψ + 2πk/N, measured about the shaft x
  (the rotor turns clockwise looking downwind, positive about +x) from the shaft z (ψ = 0:
  blade 1 points up). The radial direction in the rotor plane is r = cos ψ_k·z − sin ψ_k·y;
  the coned blade axis b = cos β·r + sin β·x, with β = ``PreCone`` (ElastoDyn's sign: β > 0
  moves the tip downwind, β < 0 upwind, away from the tower of an upwind rotor). The root is at
  ``HubRad·b`` from the apex and the tip at ``TipRad·b`` (both measured along the coned axis).
  The blade's body axes: **x = b** along the span from root to tip; **z = −sin β·r + cos β·x**,
  the flapwise direction (normal to the coned rotor surface, downwind: ElastoDyn's xb); **y =
  z × x**, the edgewise direction in the rotor plane pointing the way the blade moves (towards
  the leading edge at zero pitch: −yb of ElastoDyn). Structural twist and pitch are not applied.

ElastoDyn reports an azimuth ``AzimB1Up`` [deg] when blade 1 points up: its azimuth output is
ψ + ``AzimB1Up`` (see :meth:`TurbineGeometry.rotor_azimuth`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, NamedTuple

import numpy as np

from ..base.checks import finite_scalar, positive_int
from ..base.errors import ModelError
from ..io import ElastoDynMain

__all__ = ["Frame", "TurbineGeometry"]


class Frame(NamedTuple):
    """A frame placed in another: ``position`` [m] of its origin and ``rotation`` (its axes →
    the outer frame's axes, columns = its axes in the outer frame), as ``add_body`` takes them
    (``at=frame.position, orientation=frame.rotation``)."""

    position: np.ndarray
    rotation: np.ndarray

    def compose(self, inner: Frame) -> Frame:
        """``inner`` (given in this frame) expressed in this frame's outer frame."""
        return Frame(self.position + self.rotation @ inner.position,
                     self.rotation @ inner.rotation)


def _frame(position, rotation=None) -> Frame:
    p = np.array(position, dtype=float)
    r = np.eye(3) if rotation is None else np.array(rotation, dtype=float)
    p.flags.writeable = False
    r.flags.writeable = False
    return Frame(p, r)


@dataclass(frozen=True)
class TurbineGeometry:
    """The geometry of a horizontal-axis turbine in ElastoDyn's conventions (see the module
    docstring for the frames).

    Attributes:
        tower_height: tower top above the tower base, ``TowerHt − TowerBsHt`` [m].
        tower_to_shaft: ``Twr2Shft``, vertical distance tower top to the shaft axis [m].
        overhang: ``OverHang``, yaw axis to rotor apex along the tilted shaft, positive
            downwind (negative for an upwind rotor) [m].
        shaft_tilt: ``ShftTilt`` [rad]; negative raises the upwind end of the shaft.
        precone: ``PreCone`` of each blade [rad]; positive moves the tip downwind.
        hub_radius: ``HubRad``, apex to blade root along the coned axis [m].
        tip_radius: ``TipRad``, apex to blade tip along the coned axis [m].
        hub_cm: ``HubCM``, apex to hub mass centre along the shaft, positive downwind [m].
        nacelle_cm: ``(NacCMxn, NacCMyn, NacCMzn)``, the nacelle mass centre in the tower-top
            frame [m].
        num_blades: the number of blades N (the length of ``precone``).
        azimuth_b1_up: ``AzimB1Up``, ElastoDyn's reported azimuth when blade 1 is up [rad].
        tower_base_height: ``TowerBsHt``, the tower base above ground [m].
    """

    tower_height: float
    tower_to_shaft: float
    overhang: float
    shaft_tilt: float
    precone: tuple[float, ...]
    hub_radius: float
    tip_radius: float
    hub_cm: float
    nacelle_cm: tuple[float, float, float]
    num_blades: int
    azimuth_b1_up: float = 0.0
    tower_base_height: float = 0.0

    def __post_init__(self) -> None:
        what = "TurbineGeometry"
        for name in ("tower_to_shaft", "overhang", "shaft_tilt", "hub_cm", "azimuth_b1_up",
                     "tower_base_height"):
            finite_scalar(getattr(self, name), f"{what}: {name}")
        finite_scalar(self.tower_height, f"{what}: tower_height", minimum=0.0, strict=True,
                      unit="m")
        hub = finite_scalar(self.hub_radius, f"{what}: hub_radius", minimum=0.0, unit="m")
        finite_scalar(self.tip_radius, f"{what}: tip_radius", minimum=hub, strict=True,
                      unit="m (hub_radius)")
        if abs(self.shaft_tilt) >= 0.5 * math.pi:
            raise ModelError(f"{what}: shaft_tilt must lie within ±π/2 rad, got "
                             f"{self.shaft_tilt}")
        n = positive_int(self.num_blades, f"{what}: num_blades")
        cone = tuple(self.precone)
        if len(cone) != n:
            raise ModelError(f"{what}: precone must give one angle per blade ({n}), got "
                             f"{len(cone)}")
        for k, beta in enumerate(cone):
            if abs(finite_scalar(beta, f"{what}: precone[{k}]")) >= 0.5 * math.pi:
                raise ModelError(f"{what}: precone[{k}] must lie within ±π/2 rad, got {beta}")
        object.__setattr__(self, "precone", tuple(float(b) for b in cone))
        centre = tuple(self.nacelle_cm)
        if len(centre) != 3:
            raise ModelError(f"{what}: nacelle_cm must be (x, y, z), got {centre!r}")
        object.__setattr__(self, "nacelle_cm", tuple(
            finite_scalar(c, f"{what}: nacelle_cm[{k}]") for k, c in enumerate(centre)))

    @classmethod
    def from_elastodyn(cls, main: ElastoDynMain) -> TurbineGeometry:
        """The geometry of an ElastoDyn main file (angles converted from degrees)."""
        if not isinstance(main, ElastoDynMain):
            raise ModelError("TurbineGeometry.from_elastodyn: expected an ElastoDynMain (from "
                             f"mbs.io.read_elastodyn), got {type(main).__name__}")
        return cls(
            tower_height=main.tower_length, tower_to_shaft=main.tower_to_shaft,
            overhang=main.overhang, shaft_tilt=math.radians(main.shaft_tilt_deg),
            precone=tuple(math.radians(b) for b in main.precone_deg),
            hub_radius=main.hub_radius, tip_radius=main.tip_radius, hub_cm=main.hub_cm,
            nacelle_cm=main.nacelle_cm, num_blades=main.num_blades,
            azimuth_b1_up=math.radians(main.azimuth_b1_up_deg),
            tower_base_height=main.tower_base_height)

    # -- frames ---------------------------------------------------------------------------

    def tower_top_frame(self) -> Frame:
        """The tower top (yaw bearing) in the tower-base frame: ``(0, 0, tower_height)``,
        the same axes."""
        return _frame((0.0, 0.0, self.tower_height))

    def shaft_frame(self) -> Frame:
        """The shaft frame in the tower-top frame: the rotor apex and the shaft axes (x
        downwind along the tilted shaft, y to the left, z up)."""
        c, s = math.cos(self.shaft_tilt), math.sin(self.shaft_tilt)
        rotation = np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])
        apex = (self.overhang * c, 0.0, self.tower_to_shaft + self.overhang * s)
        return _frame(apex, rotation)

    @property
    def hub_height(self) -> float:
        """The rotor apex above ground, ``TowerBsHt + tower_height + Twr2Shft + OverHang·sin
        ShftTilt`` [m]."""
        return (self.tower_base_height + self.tower_height + self.tower_to_shaft
                + self.overhang * math.sin(self.shaft_tilt))

    def nacelle_com(self) -> Frame:
        """The nacelle mass centre in the tower-top frame, with the tower-top axes."""
        return _frame(self.nacelle_cm)

    def hub_com(self, frame: Literal["tower_top", "shaft"] = "tower_top") -> Frame:
        """The hub mass centre, ``HubCM`` along the shaft from the apex, with the shaft axes:
        in the tower-top frame, or in the shaft frame (``(HubCM, 0, 0)``, identity)."""
        local = _frame((self.hub_cm, 0.0, 0.0))
        return self._placed(local, frame, "hub_com")

    def blade_root_frames(self, azimuth: float = 0.0,
                          frame: Literal["tower_top", "shaft"] = "tower_top"
                          ) -> tuple[Frame, ...]:
        """The blade roots at rotor azimuth ``azimuth`` [rad] of blade 1 (blade k + 1 at
        ``azimuth + 2πk/N``): each root at ``HubRad`` along its coned axis from the apex, with
        the blade axes (x span, y edgewise, z flapwise; see the module docstring), in the
        tower-top frame or in the shaft frame. The shaft frame is also the body frame of a hub
        on a revolute joint about the shaft x at joint angle 0: blades built there with
        ``azimuth=0`` make the joint angle the rotor azimuth ψ."""
        psi0 = finite_scalar(azimuth, "blade_root_frames: azimuth")
        out = []
        for k, beta in enumerate(self.precone):
            psi = psi0 + 2.0 * math.pi * k / self.num_blades
            radial = np.array([0.0, -math.sin(psi), math.cos(psi)])
            along = np.array([1.0, 0.0, 0.0])
            span = math.cos(beta) * radial + math.sin(beta) * along
            flap = -math.sin(beta) * radial + math.cos(beta) * along
            edge = np.cross(flap, span)
            local = _frame(self.hub_radius * span, np.column_stack([span, edge, flap]))
            out.append(self._placed(local, frame, "blade_root_frames"))
        return tuple(out)

    def rotor_azimuth(self, elastodyn_azimuth: float) -> float:
        """The azimuth ψ of blade 1 from up [rad] for an azimuth as ElastoDyn reports it
        (e.g. its ``Azimuth`` initial condition), in rad: ψ = that − ``AzimB1Up``."""
        return finite_scalar(elastodyn_azimuth, "rotor_azimuth: elastodyn_azimuth") \
            - self.azimuth_b1_up

    def _placed(self, local: Frame, frame: str, what: str) -> Frame:
        if frame == "shaft":
            return local
        if frame == "tower_top":
            placed = self.shaft_frame().compose(local)
            return _frame(placed.position, placed.rotation)
        raise ModelError(f"{what}: frame must be 'tower_top' or 'shaft', got {frame!r}")
