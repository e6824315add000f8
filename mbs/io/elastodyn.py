"""The ElastoDyn main input file (OpenFAST's structural module): the degrees of freedom, the
turbine's geometry, masses and inertias, the drivetrain, and the tower and blade files it names,
read and checked into :class:`ElastoDynMain`.

Each field is located by its name (the second word of its line), not by its line number.
Lengths are in m, masses in kg, inertias in kg·m², angles in degrees as in the file (fields
``*_deg``; the geometry helpers of :mod:`mbs.turbine` convert them to radians).

The file names ``BldFile(k)`` and ``TwrFile`` are resolved relative to the main file's folder;
when that path does not exist, the bare file name (its last part, after ``/`` or ``\\``) is
looked up in the main file's folder (data sets often ship the files together although the
names point to another folder, e.g. ``../5MW_Baseline/NAME``).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from .elastodyn_bodies import (
    ElastoDynBlade,
    ElastoDynTower,
    read_elastodyn_blade,
    read_elastodyn_tower,
)
from .text import InputText

__all__ = ["ElastoDynMain", "read_elastodyn"]

#: The degrees of freedom read: attribute → ElastoDyn flag.
_DOFS = {
    "flap_dof1": "FlapDOF1", "flap_dof2": "FlapDOF2", "edge_dof": "EdgeDOF",
    "drivetrain_dof": "DrTrDOF", "generator_dof": "GenDOF", "yaw_dof": "YawDOF",
    "tower_fa_dof1": "TwFADOF1", "tower_fa_dof2": "TwFADOF2",
    "tower_ss_dof1": "TwSSDOF1", "tower_ss_dof2": "TwSSDOF2",
}
#: Plain numbers read: attribute → (ElastoDyn name, minimum or None, strict bound, unit).
_NUMBERS = {
    "tip_radius": ("TipRad", 0.0, True, "m"),
    "hub_radius": ("HubRad", 0.0, False, "m"),
    "hub_cm": ("HubCM", None, False, "m"),
    "undersling": ("UndSling", None, False, "m"),
    "delta3_deg": ("Delta3", None, False, "deg"),
    "azimuth_b1_up_deg": ("AzimB1Up", None, False, "deg"),
    "overhang": ("OverHang", None, False, "m"),
    "shaft_gage_length": ("ShftGagL", None, False, "m"),
    "shaft_tilt_deg": ("ShftTilt", None, False, "deg"),
    "tower_to_shaft": ("Twr2Shft", None, False, "m"),
    "tower_height": ("TowerHt", None, False, "m"),
    "tower_base_height": ("TowerBsHt", None, False, "m"),
    "platform_cm_zt": ("PtfmCMzt", None, False, "m"),
    "platform_ref_zt": ("PtfmRefzt", None, False, "m"),
    "hub_mass": ("HubMass", 0.0, False, "kg"),
    "hub_inertia": ("HubIner", 0.0, False, "kg·m²"),
    "generator_inertia": ("GenIner", 0.0, False, "kg·m²"),
    "nacelle_mass": ("NacMass", 0.0, False, "kg"),
    "nacelle_yaw_inertia": ("NacYIner", 0.0, False, "kg·m²"),
    "yaw_bearing_mass": ("YawBrMass", 0.0, False, "kg"),
    "gearbox_efficiency_percent": ("GBoxEff", 0.0, False, "%"),
    "gearbox_ratio": ("GBRatio", 0.0, True, ""),
    "drivetrain_stiffness": ("DTTorSpr", 0.0, False, "N·m/rad"),
    "drivetrain_damping": ("DTTorDmp", 0.0, False, "N·m·s/rad"),
}


@dataclass(frozen=True, eq=False)
class ElastoDynMain:
    """An ElastoDyn main input file, with the tower and blade files it names.

    Attributes:
        path: the main file read.
        dt: ``DT``, the integration step [s], None for ``"default"``.
        gravity: ``Gravity`` [m/s²] in the older files that have it, else None.
        flap_dof1, flap_dof2, edge_dof: ``FlapDOF1``, ``FlapDOF2``, ``EdgeDOF`` flags.
        drivetrain_dof, generator_dof, yaw_dof: ``DrTrDOF``, ``GenDOF``, ``YawDOF`` flags.
        tower_fa_dof1, tower_fa_dof2, tower_ss_dof1, tower_ss_dof2: ``TwFADOF1``,
            ``TwFADOF2``, ``TwSSDOF1``, ``TwSSDOF2`` flags.
        num_blades: ``NumBl``, 1 to 3.
        tip_radius: ``TipRad``, rotor apex to blade tip along the coned blade axis [m].
        hub_radius: ``HubRad``, rotor apex to blade root along the coned blade axis [m].
        precone_deg: ``PreCone(1..NumBl)``, cone angles [deg], positive tips downwind.
        hub_cm: ``HubCM``, rotor apex to hub mass centre along the shaft, positive downwind [m].
        undersling: ``UndSling`` [m] (two-bladed teetering rotors).
        delta3_deg: ``Delta3`` [deg] (two-bladed teetering rotors).
        azimuth_b1_up_deg: ``AzimB1Up``, the azimuth reported when blade 1 points up [deg].
        overhang: ``OverHang``, yaw axis to rotor apex along the tilted shaft, positive
            downwind (negative for an upwind rotor) [m].
        shaft_gage_length: ``ShftGagL``, rotor apex to the shaft strain gauges [m].
        shaft_tilt_deg: ``ShftTilt``, shaft tilt [deg]; negative raises the upwind end of the
            shaft (an upwind rotor tilted up).
        nacelle_cm: ``(NacCMxn, NacCMyn, NacCMzn)``, tower top to nacelle mass centre: downwind,
            lateral (to the left looking downwind), vertical [m].
        nacelle_imu: ``(NcIMUxn, NcIMUyn, NcIMUzn)``, tower top to the nacelle IMU [m].
        tower_to_shaft: ``Twr2Shft``, vertical distance tower top to rotor shaft [m].
        tower_height: ``TowerHt``, tower top above ground (or sea level) [m].
        tower_base_height: ``TowerBsHt``, tower base above ground [m].
        platform_cm_zt: ``PtfmCMzt`` [m]; platform_ref_zt: ``PtfmRefzt`` [m].
        tip_mass: ``TipMass(1..NumBl)``, tip-brake masses [kg].
        hub_mass: ``HubMass`` [kg]; hub_inertia: ``HubIner``, about the shaft [kg·m²].
        generator_inertia: ``GenIner``, about the high-speed shaft [kg·m²].
        nacelle_mass: ``NacMass`` [kg]; nacelle_yaw_inertia: ``NacYIner`` [kg·m²].
        yaw_bearing_mass: ``YawBrMass`` [kg].
        gearbox_efficiency_percent: ``GBoxEff`` [%]; gearbox_ratio: ``GBRatio`` [-].
        drivetrain_stiffness: ``DTTorSpr``, torsional spring, low-speed side [N·m/rad].
        drivetrain_damping: ``DTTorDmp``, torsional damper [N·m·s/rad].
        tower_nodes: ``TwrNodes``; blade_nodes: ``BldNodes`` (None when absent).
        blade_files: the resolved paths of ``BldFile(1..NumBl)``.
        tower_file: the resolved path of ``TwrFile``.
        blades: the parsed blade files, one per blade (the same object for equal files).
        tower: the parsed tower file.
    """

    path: Path
    dt: float | None
    gravity: float | None
    flap_dof1: bool
    flap_dof2: bool
    edge_dof: bool
    drivetrain_dof: bool
    generator_dof: bool
    yaw_dof: bool
    tower_fa_dof1: bool
    tower_fa_dof2: bool
    tower_ss_dof1: bool
    tower_ss_dof2: bool
    num_blades: int
    tip_radius: float
    hub_radius: float
    precone_deg: tuple[float, ...]
    hub_cm: float
    undersling: float
    delta3_deg: float
    azimuth_b1_up_deg: float
    overhang: float
    shaft_gage_length: float
    shaft_tilt_deg: float
    nacelle_cm: tuple[float, float, float]
    nacelle_imu: tuple[float, float, float]
    tower_to_shaft: float
    tower_height: float
    tower_base_height: float
    platform_cm_zt: float
    platform_ref_zt: float
    tip_mass: tuple[float, ...]
    hub_mass: float
    hub_inertia: float
    generator_inertia: float
    nacelle_mass: float
    nacelle_yaw_inertia: float
    yaw_bearing_mass: float
    gearbox_efficiency_percent: float
    gearbox_ratio: float
    drivetrain_stiffness: float
    drivetrain_damping: float
    tower_nodes: int
    blade_nodes: int | None
    blade_files: tuple[Path, ...]
    tower_file: Path
    blades: tuple[ElastoDynBlade, ...]
    tower: ElastoDynTower

    @property
    def tower_length(self) -> float:
        """The tower's flexible length ``TowerHt − TowerBsHt`` [m]."""
        return self.tower_height - self.tower_base_height

    @property
    def blade_length(self) -> float:
        """The blades' flexible length ``TipRad − HubRad`` [m]."""
        return self.tip_radius - self.hub_radius


def _resolve(src: InputText, field: str) -> Path:
    """The file named by ``field``: beside the main file as written, else its bare name in
    the main file's folder."""
    name, line = src.string(field)
    folder = src.path.parent
    written = folder / name.replace("\\", "/")
    if written.is_file():
        return written.resolve()
    bare = folder / name.replace("\\", "/").rsplit("/", 1)[-1]
    if bare.is_file():
        return bare.resolve()
    raise src.error(line, field, f"the file {name!r} does not exist: looked for {written} "
                                 f"and for {bare}")


def read_elastodyn(path: str | os.PathLike) -> ElastoDynMain:
    """Read an ElastoDyn main input file and the tower and blade files it names.

    Args:
        path: the main file.

    Returns:
        The checked contents; see :class:`ElastoDynMain`.

    Raises:
        InputFileError: a field missing or malformed (a number that does not parse or is not
            finite, a count that is not a whole number, a flag that is not True/False), a
            value out of range (``NumBl`` not 1–3, ``TipRad ≤ HubRad``, ``TowerHt ≤
            TowerBsHt``, a negative mass or inertia), a named file that exists neither as
            written nor by its bare name beside the main file, or an error of the tower or a
            blade file; the message names the file, the line and the field.
    """
    src = InputText(path)
    values: dict = {}
    for attr, field in _DOFS.items():
        values[attr] = src.flag(field)[0]
    for attr, (field, minimum, strict, unit) in _NUMBERS.items():
        values[attr] = src.number(field, minimum=minimum, strict=strict, unit=unit)[0]
    n, _ = src.integer("NumBl", minimum=1, maximum=3)
    if values["tip_radius"] <= values["hub_radius"]:
        line = src.find("TipRad")[0]
        raise src.error(line, "TipRad", f"must exceed HubRad = {values['hub_radius']:g} m, got "
                                        f"{values['tip_radius']:g} m")
    if values["tower_height"] <= values["tower_base_height"]:
        line = src.find("TowerHt")[0]
        raise src.error(line, "TowerHt", f"must exceed TowerBsHt = "
                                         f"{values['tower_base_height']:g} m, got "
                                         f"{values['tower_height']:g} m")
    values["precone_deg"] = tuple(src.number(f"PreCone({k})", unit="deg")[0]
                                  for k in range(1, n + 1))
    values["tip_mass"] = tuple(src.number(f"TipMass({k})", minimum=0.0, unit="kg")[0]
                               for k in range(1, n + 1))
    values["nacelle_cm"] = tuple(src.number(f"NacCM{a}n", unit="m")[0] for a in "xyz")
    values["nacelle_imu"] = tuple(src.number(f"NcIMU{a}n", unit="m")[0] for a in "xyz")
    values["dt"] = src.number("DT", minimum=0.0, strict=True, unit="s", allow_default=True)[0]
    values["gravity"] = src.number("Gravity", minimum=0.0, unit="m/s²", required=False)[0]
    values["tower_nodes"] = src.integer("TwrNodes", minimum=1)[0]
    values["blade_nodes"] = src.integer("BldNodes", minimum=1, required=False)[0]
    blade_files = tuple(_resolve(src, f"BldFile({k})") for k in range(1, n + 1))
    tower_file = _resolve(src, "TwrFile")
    parsed: dict[Path, ElastoDynBlade] = {}
    for file in blade_files:
        if file not in parsed:
            parsed[file] = read_elastodyn_blade(file)
    return ElastoDynMain(
        path=src.path.resolve(), num_blades=n, blade_files=blade_files, tower_file=tower_file,
        blades=tuple(parsed[file] for file in blade_files),
        tower=read_elastodyn_tower(tower_file), **values)
