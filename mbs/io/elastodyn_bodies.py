"""The ElastoDyn tower and blade files: distributed properties at stations along the span,
damping ratios, adjustment factors and the polynomial mode shapes ElastoDyn uses.

The station tables are kept as the file gives them; ElastoDyn multiplies the mass density by
``AdjTwMa`` (``AdjBlMs``) and the stiffnesses by ``AdjFASt``/``AdjSSSt`` (``AdjFlSt``/``AdjEdSt``)
before use, and the ``mass`` methods here apply the mass factor.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

import numpy as np

from .text import InputText, Table

__all__ = ["ElastoDynBlade", "ElastoDynTower", "polynomial_mode_shape", "read_elastodyn_blade",
           "read_elastodyn_tower"]

_TOWER_COLUMNS = ("HtFract", "TMassDen", "TwFAStif", "TwSSStif")
_BLADE_COLUMNS = ("BlFract", "PitchAxis", "StrcTwst", "BMassDen", "FlpStff", "EdgStff")


def polynomial_mode_shape(coefficients, eta) -> np.ndarray:
    """ElastoDyn's polynomial mode shape φ(η) = Σₖ cₖ·η^(k+2) for the coefficients of η² … η⁶
    (``coefficients[0]`` is that of η²) at the span fractions ``eta`` [-]; φ(1) = Σ cₖ = 1."""
    c = np.asarray(coefficients, dtype=float)
    x = np.asarray(eta, dtype=float)
    return sum(ck * x ** (k + 2) for k, ck in enumerate(c))


def _trapezoid(values: np.ndarray, fractions: np.ndarray) -> float:
    """The trapezoidal integral of ``values`` over ``fractions`` (numpy < 2 has no
    ``np.trapezoid``)."""
    return float(0.5 * np.sum((values[1:] + values[:-1]) * np.diff(fractions)))


def _fractions(src: InputText, table: Table, name: str) -> np.ndarray:
    """The fraction column ``name``: 0 at the first row, 1 at the last, increasing."""
    f = table.column(name)
    if f[0] != 0.0:
        raise src.error(table.first_line, name, f"the fractions must start at 0, got {f[0]:g}")
    if f[-1] != 1.0:
        raise src.error(table.first_line + len(f) - 1, name,
                        f"the fractions must end at 1, got {f[-1]:g}")
    for k in range(1, len(f)):
        if f[k] <= f[k - 1]:
            raise src.error(table.first_line + k, name,
                            f"the fractions must increase, got {f[k]:g} after {f[k - 1]:g}")
    return f


def _positive(src: InputText, table: Table, name: str, unit: str) -> np.ndarray:
    """The column ``name``, every value > 0."""
    v = table.column(name)
    bad = np.flatnonzero(v <= 0.0)
    if bad.size:
        k = int(bad[0])
        raise src.error(table.first_line + k, name, f"must be > 0 {unit}, got {v[k]:g}")
    return v


def _extra(table: Table, required: tuple[str, ...]) -> Mapping[str, np.ndarray]:
    """The columns beyond ``required``, by their names in the file."""
    return MappingProxyType({name: table.column(name) for name in table.columns[len(required):]})


def _mode_shapes(src: InputText, stems: tuple[str, ...]) -> np.ndarray:
    """The coefficients of η² … η⁶ of the mode shapes named ``<stem>(2)`` … ``<stem>(6)``,
    one row per stem, shape (len(stems), 5). ElastoDyn only warns when a shape's coefficients
    do not add up to 1, so the reader takes them as given."""
    out = np.array([[src.number(f"{stem}({power})")[0] for power in range(2, 7)]
                    for stem in stems])
    out.flags.writeable = False
    return out


def _numbers(src: InputText, fields: tuple[str, ...], *, minimum: float, strict: bool,
             unit: str = "") -> tuple[float, ...]:
    return tuple(src.number(f, minimum=minimum, strict=strict, unit=unit)[0] for f in fields)


@dataclass(frozen=True, eq=False)
class ElastoDynTower:
    """An ElastoDyn tower file.

    Attributes:
        path: the file read.
        n_stations: ``NTwInpSt``, the number of stations of the table.
        fa_damping_percent: ``TwrFADmp(1..2)``, fore–aft modes' damping ratios [% of critical].
        ss_damping_percent: ``TwrSSDmp(1..2)``, side–side modes' damping ratios [%].
        fa_stiffness_tuner: ``FAStTunr(1..2)``, fore–aft modal stiffness tuners [-].
        ss_stiffness_tuner: ``SSStTunr(1..2)``, side–side modal stiffness tuners [-].
        mass_adjust: ``AdjTwMa``, the factor on the mass density [-].
        fa_stiffness_adjust: ``AdjFASt``, the factor on the fore–aft stiffness [-].
        ss_stiffness_adjust: ``AdjSSSt``, the factor on the side–side stiffness [-].
        height_fraction: ``HtFract``, station height over the tower's flexible length
            (``TowerHt − TowerBsHt``), 0 at the base to 1 at the top [-].
        mass_density: ``TMassDen`` [kg/m], as given (before ``AdjTwMa``).
        fa_stiffness: ``TwFAStif``, fore–aft bending stiffness EI [N·m²].
        ss_stiffness: ``TwSSStif``, side–side bending stiffness EI [N·m²].
        extra_columns: further columns by their names in the file (older files add
            ``TwGJStif`` [N·m²], ``TwEAStif`` [N], ``TwFAIner``, ``TwSSIner`` [kg·m],
            ``TwFAcgOf``, ``TwSScgOf`` [m]).
        fa_mode_shapes: ``TwFAM1Sh(2..6)``, ``TwFAM2Sh(2..6)``, shape (2, 5): coefficients of
            η² … η⁶ (see :func:`polynomial_mode_shape`).
        ss_mode_shapes: ``TwSSM1Sh(2..6)``, ``TwSSM2Sh(2..6)``, shape (2, 5).
    """

    path: Path
    n_stations: int
    fa_damping_percent: tuple[float, float]
    ss_damping_percent: tuple[float, float]
    fa_stiffness_tuner: tuple[float, float]
    ss_stiffness_tuner: tuple[float, float]
    mass_adjust: float
    fa_stiffness_adjust: float
    ss_stiffness_adjust: float
    height_fraction: np.ndarray
    mass_density: np.ndarray
    fa_stiffness: np.ndarray
    ss_stiffness: np.ndarray
    extra_columns: Mapping[str, np.ndarray]
    fa_mode_shapes: np.ndarray
    ss_mode_shapes: np.ndarray

    @property
    def torsion_stiffness(self) -> np.ndarray | None:
        """``TwGJStif`` [N·m²] when the file has the column, else None."""
        return self.extra_columns.get("TwGJStif")

    @property
    def axial_stiffness(self) -> np.ndarray | None:
        """``TwEAStif`` [N] when the file has the column, else None."""
        return self.extra_columns.get("TwEAStif")

    def mass(self, length: float) -> float:
        """The tower mass [kg] over a flexible ``length`` [m] (``TowerHt − TowerBsHt``): the
        trapezoidal integral of ``AdjTwMa · TMassDen`` over the stations."""
        return self.mass_adjust * length * _trapezoid(self.mass_density, self.height_fraction)


@dataclass(frozen=True, eq=False)
class ElastoDynBlade:
    """An ElastoDyn blade file.

    Attributes:
        path: the file read.
        n_stations: ``NBlInpSt``, the number of stations of the table.
        flap_damping_percent: ``BldFlDmp(1..2)``, flap modes' damping ratios [% of critical].
        edge_damping_percent: ``BldEdDmp(1)``, the edge mode's damping ratio [%], a 1-tuple.
        flap_stiffness_tuner: ``FlStTunr(1..2)``, flap modal stiffness tuners [-].
        mass_adjust: ``AdjBlMs``, the factor on the mass density [-].
        flap_stiffness_adjust: ``AdjFlSt``, the factor on the flap stiffness [-].
        edge_stiffness_adjust: ``AdjEdSt``, the factor on the edge stiffness [-].
        span_fraction: ``BlFract``, station distance from the root over the blade's flexible
            length (``TipRad − HubRad``), 0 at the root to 1 at the tip [-].
        pitch_axis: ``PitchAxis``, the pitch axis from the leading edge, a fraction of the
            chord [-].
        structural_twist_deg: ``StrcTwst``, the structural twist [deg].
        mass_density: ``BMassDen`` [kg/m], as given (before ``AdjBlMs``).
        flap_stiffness: ``FlpStff``, flapwise bending stiffness EI [N·m²].
        edge_stiffness: ``EdgStff``, edgewise bending stiffness EI [N·m²].
        extra_columns: further columns by their names in the file (older files add
            ``GJStff`` [N·m²], ``EAStff`` [N], ``Alpha``, ``FlpIner``, ``EdgIner``,
            ``PrecrvRef``, ``PreswpRef``, ``FlpcgOf``, ``EdgcgOf``, ``FlpEAOf``, ``EdgEAOf``).
        flap_mode_shapes: ``BldFl1Sh(2..6)``, ``BldFl2Sh(2..6)``, shape (2, 5): coefficients
            of η² … η⁶ (see :func:`polynomial_mode_shape`).
        edge_mode_shapes: ``BldEdgSh(2..6)``, shape (1, 5).
    """

    path: Path
    n_stations: int
    flap_damping_percent: tuple[float, float]
    edge_damping_percent: tuple[float]
    flap_stiffness_tuner: tuple[float, float]
    mass_adjust: float
    flap_stiffness_adjust: float
    edge_stiffness_adjust: float
    span_fraction: np.ndarray
    pitch_axis: np.ndarray
    structural_twist_deg: np.ndarray
    mass_density: np.ndarray
    flap_stiffness: np.ndarray
    edge_stiffness: np.ndarray
    extra_columns: Mapping[str, np.ndarray]
    flap_mode_shapes: np.ndarray
    edge_mode_shapes: np.ndarray

    @property
    def torsion_stiffness(self) -> np.ndarray | None:
        """``GJStff`` [N·m²] when the file has the column, else None."""
        return self.extra_columns.get("GJStff")

    @property
    def axial_stiffness(self) -> np.ndarray | None:
        """``EAStff`` [N] when the file has the column, else None."""
        return self.extra_columns.get("EAStff")

    def mass(self, length: float) -> float:
        """The blade mass [kg] over a flexible ``length`` [m] (``TipRad − HubRad``): the
        trapezoidal integral of ``AdjBlMs · BMassDen`` over the stations."""
        return self.mass_adjust * length * _trapezoid(self.mass_density, self.span_fraction)


def read_elastodyn_tower(path: str | os.PathLike) -> ElastoDynTower:
    """Read an ElastoDyn tower file (fields located by name, the table by its header).

    Raises:
        InputFileError: a field missing or malformed, a count that is not a whole number,
            a table shorter than ``NTwInpSt`` or a row of the wrong width, height fractions
            that do not run from 0 to 1 increasing, a mass density or stiffness ≤ 0; the
            message names the file, the line and the field or column.
    """
    src = InputText(path)
    n, _ = src.integer("NTwInpSt", minimum=2)
    table = src.table(_TOWER_COLUMNS, n, "NTwInpSt")
    return ElastoDynTower(
        path=src.path.resolve(),
        n_stations=n,
        fa_damping_percent=_numbers(src, ("TwrFADmp(1)", "TwrFADmp(2)"), minimum=0.0,
                                    strict=False, unit="%"),
        ss_damping_percent=_numbers(src, ("TwrSSDmp(1)", "TwrSSDmp(2)"), minimum=0.0,
                                    strict=False, unit="%"),
        fa_stiffness_tuner=_numbers(src, ("FAStTunr(1)", "FAStTunr(2)"), minimum=0.0,
                                    strict=True),
        ss_stiffness_tuner=_numbers(src, ("SSStTunr(1)", "SSStTunr(2)"), minimum=0.0,
                                    strict=True),
        mass_adjust=src.number("AdjTwMa", minimum=0.0, strict=True)[0],
        fa_stiffness_adjust=src.number("AdjFASt", minimum=0.0, strict=True)[0],
        ss_stiffness_adjust=src.number("AdjSSSt", minimum=0.0, strict=True)[0],
        height_fraction=_fractions(src, table, "HtFract"),
        mass_density=_positive(src, table, "TMassDen", "kg/m"),
        fa_stiffness=_positive(src, table, "TwFAStif", "N·m²"),
        ss_stiffness=_positive(src, table, "TwSSStif", "N·m²"),
        extra_columns=_extra(table, _TOWER_COLUMNS),
        fa_mode_shapes=_mode_shapes(src, ("TwFAM1Sh", "TwFAM2Sh")),
        ss_mode_shapes=_mode_shapes(src, ("TwSSM1Sh", "TwSSM2Sh")),
    )


def read_elastodyn_blade(path: str | os.PathLike) -> ElastoDynBlade:
    """Read an ElastoDyn blade file (fields located by name, the table by its header).

    Raises:
        InputFileError: a field missing or malformed, a count that is not a whole number,
            a table shorter than ``NBlInpSt`` or a row of the wrong width, span fractions
            that do not run from 0 to 1 increasing, a pitch axis outside [0, 1], a mass
            density or stiffness ≤ 0; the message names the file, the line and the field or column.
    """
    src = InputText(path)
    n, _ = src.integer("NBlInpSt", minimum=2)
    table = src.table(_BLADE_COLUMNS, n, "NBlInpSt")
    pitch_axis = table.column("PitchAxis")
    bad = np.flatnonzero((pitch_axis < 0.0) | (pitch_axis > 1.0))
    if bad.size:
        k = int(bad[0])
        raise src.error(table.first_line + k, "PitchAxis",
                        f"must lie in [0, 1] (a fraction of the chord), got {pitch_axis[k]:g}")
    return ElastoDynBlade(
        path=src.path.resolve(),
        n_stations=n,
        flap_damping_percent=_numbers(src, ("BldFlDmp(1)", "BldFlDmp(2)"), minimum=0.0,
                                      strict=False, unit="%"),
        edge_damping_percent=_numbers(src, ("BldEdDmp(1)",), minimum=0.0, strict=False,
                                      unit="%"),
        flap_stiffness_tuner=_numbers(src, ("FlStTunr(1)", "FlStTunr(2)"), minimum=0.0,
                                      strict=True),
        mass_adjust=src.number("AdjBlMs", minimum=0.0, strict=True)[0],
        flap_stiffness_adjust=src.number("AdjFlSt", minimum=0.0, strict=True)[0],
        edge_stiffness_adjust=src.number("AdjEdSt", minimum=0.0, strict=True)[0],
        span_fraction=_fractions(src, table, "BlFract"),
        pitch_axis=pitch_axis,
        structural_twist_deg=table.column("StrcTwst"),
        mass_density=_positive(src, table, "BMassDen", "kg/m"),
        flap_stiffness=_positive(src, table, "FlpStff", "N·m²"),
        edge_stiffness=_positive(src, table, "EdgStff", "N·m²"),
        extra_columns=_extra(table, _BLADE_COLUMNS),
        flap_mode_shapes=_mode_shapes(src, ("BldFl1Sh", "BldFl2Sh")),
        edge_mode_shapes=_mode_shapes(src, ("BldEdgSh",)),
    )
