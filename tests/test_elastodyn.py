"""The ElastoDyn readers on the shipped NREL 5-MW files (values against the files' text and the
report's masses), the resolution of the named files, and malformed copies: each a strict
``InputFileError`` naming the file, the line and the field."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from mbs.base.errors import ModelError
from mbs.io import (
    InputFileError,
    polynomial_mode_shape,
    read_elastodyn,
    read_elastodyn_blade,
    read_elastodyn_tower,
)

DATA = Path(__file__).resolve().parents[1] / "models" / "data" / "nrel5mw"
MAIN = "NREL5MW_ED_Onshore.dat"
TOWER = "NRELOffshrBsline5MW_Onshore_ElastoDyn_Tower.dat"
BLADE = "NRELOffshrBsline5MW_Blade.dat"


@pytest.fixture(scope="module")
def main():
    return read_elastodyn(DATA / MAIN)


def _text_value(file: str, name: str) -> str:
    """The value word of the line ``value  name  - ...`` of a shipped file, found by a plain
    regular expression (independently of the reader)."""
    text = (DATA / file).read_text(encoding="utf-8")
    hit = re.search(rf"^\s*(\S+)\s+{re.escape(name)}\s", text, flags=re.MULTILINE)
    assert hit, name
    return hit.group(1)


NUMBERS = {
    "tip_radius": "TipRad", "hub_radius": "HubRad", "hub_cm": "HubCM", "overhang": "OverHang",
    "shaft_gage_length": "ShftGagL", "shaft_tilt_deg": "ShftTilt", "tower_to_shaft": "Twr2Shft",
    "tower_height": "TowerHt", "tower_base_height": "TowerBsHt", "hub_mass": "HubMass",
    "hub_inertia": "HubIner", "generator_inertia": "GenIner", "nacelle_mass": "NacMass",
    "nacelle_yaw_inertia": "NacYIner", "yaw_bearing_mass": "YawBrMass",
    "gearbox_efficiency_percent": "GBoxEff", "gearbox_ratio": "GBRatio",
    "drivetrain_stiffness": "DTTorSpr", "drivetrain_damping": "DTTorDmp",
    "azimuth_b1_up_deg": "AzimB1Up", "undersling": "UndSling", "delta3_deg": "Delta3",
    "platform_cm_zt": "PtfmCMzt", "platform_ref_zt": "PtfmRefzt",
}


@pytest.mark.parametrize("attr", sorted(NUMBERS))
def test_main_numbers_match_the_file_text(main, attr):
    assert getattr(main, attr) == float(_text_value(MAIN, NUMBERS[attr]))


def test_main_values(main):
    assert main.tower_height == 87.6 and main.overhang == -5.0191
    assert main.shaft_tilt_deg == -5.0 and main.precone_deg == (-2.5, -2.5, -2.5)
    assert main.num_blades == 3 and main.tip_radius == 63.0 and main.hub_radius == 1.5
    assert main.nacelle_cm == (1.9, 0.0, 1.75)
    assert main.nacelle_imu == (-3.09528, 0.0, 2.23336)
    assert main.tip_mass == (0.0, 0.0, 0.0)
    assert main.nacelle_yaw_inertia == 2.60789e6 and main.drivetrain_stiffness == 8.67637e8
    assert main.tower_nodes == 20 and main.blade_nodes == 17
    assert main.dt is None and main.gravity is None
    assert main.tower_length == 87.6 and main.blade_length == 61.5
    flags = (main.flap_dof1, main.flap_dof2, main.edge_dof, main.drivetrain_dof,
             main.generator_dof, main.yaw_dof, main.tower_fa_dof1, main.tower_fa_dof2,
             main.tower_ss_dof1, main.tower_ss_dof2)
    assert all(flags)


def test_the_named_files_fall_back_to_the_bare_name_beside_the_main_file(main):
    assert not (DATA / "../5MW_Baseline" / BLADE).exists()
    assert main.blade_files == (DATA.resolve() / BLADE,) * 3
    assert main.tower_file == DATA.resolve() / TOWER
    assert main.blades[0] is main.blades[1] is main.blades[2]


def test_tower(main):
    tower = main.tower
    assert tower.n_stations == 11 and tower.height_fraction.shape == (11,)
    assert tower.fa_damping_percent == (1.0, 1.0) and tower.ss_damping_percent == (1.0, 1.0)
    assert tower.mass_adjust == 1.0 and tower.fa_stiffness_tuner == (1.0, 1.0)
    np.testing.assert_array_equal(tower.height_fraction,
                                  [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0])
    assert tower.mass_density[0] == 5590.87 and tower.mass_density[-1] == 2536.27
    assert tower.fa_stiffness[0] == 6.14343e11 and tower.ss_stiffness[-1] == 1.1582e11
    assert tower.extra_columns == {} and tower.torsion_stiffness is None
    np.testing.assert_array_equal(tower.fa_mode_shapes[0],
                                  [0.7004, 2.1963, -5.6202, 6.2275, -2.504])
    np.testing.assert_array_equal(tower.ss_mode_shapes[1],
                                  [-121.21, 184.415, -224.904, 298.536, -135.838])
    # NREL/TP-500-38060, Table 6-1: tower mass 347 460 kg.
    assert tower.mass(main.tower_length) == pytest.approx(347_460.0, rel=1e-5)
    with pytest.raises(ValueError):
        tower.mass_density[0] = 1.0


def test_blade(main):
    blade = main.blades[0]
    assert blade.n_stations == 49 and blade.span_fraction.shape == (49,)
    assert blade.flap_damping_percent == (0.477465, 0.477465)
    assert blade.edge_damping_percent == (0.477465,)
    assert blade.mass_adjust == 1.04536 and blade.flap_stiffness_adjust == 1.0
    assert blade.span_fraction[1] == 3.25e-3 and blade.pitch_axis[-1] == 0.375
    assert blade.structural_twist_deg[0] == 13.308 and blade.mass_density[-1] == 10.319
    assert blade.flap_stiffness[0] == 1.811e10 and blade.edge_stiffness[-1] == 5.01e6
    np.testing.assert_array_equal(blade.edge_mode_shapes,
                                  [[0.3627, 2.5337, -3.5772, 2.376, -0.6952]])
    assert polynomial_mode_shape(blade.flap_mode_shapes[0], 1.0) == pytest.approx(1.0,
                                                                                abs=1e-3)
    # NREL/TP-500-38060, Table 2-1: 17 740 kg per blade. ElastoDyn integrates on its own
    # nodes; the trapezoidal integral of the 49 stations (× AdjBlMs) is 17 609 kg, 0.74 % less.
    mass = blade.mass(main.blade_length)
    assert mass == pytest.approx(17_608.83, rel=1e-6)
    assert abs(mass - 17_740.0) / 17_740.0 < 0.01


def _copy(tmp_path: Path) -> Path:
    tmp_path.mkdir(parents=True, exist_ok=True)
    for name in (MAIN, TOWER, BLADE):
        shutil.copy(DATA / name, tmp_path / name)
    return tmp_path


def _set_value(path: Path, name: str, value: str) -> int:
    """Write ``value`` as the value of field ``name``; the 1-based line edited."""
    lines = path.read_text(encoding="utf-8").splitlines()
    for k, line in enumerate(lines):
        words = line.split()
        if len(words) > 1 and words[1] == name:
            lines[k] = f"{value}   {name}   - edited"
            path.write_text("\n".join(lines) + "\n", encoding="utf-8")
            return k + 1
    raise AssertionError(name)


def _set_row(path: Path, header: str, row: int, words: str) -> int:
    """Replace row ``row`` (0-based) of the table headed by ``header``; the line edited."""
    lines = path.read_text(encoding="utf-8").splitlines()
    start = next(k for k, line in enumerate(lines) if line.split()[:1] == [header])
    k = start + 2 + row
    lines[k] = words
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return k + 1


def _raises(read, path: Path, line: int, field: str, *fragments: str) -> str:
    with pytest.raises(InputFileError) as info:
        read(path)
    message = str(info.value)
    assert message.startswith(f"{path.name}, line {line}, {field}: "), message
    for fragment in fragments:
        assert fragment in message, message
    return message


@pytest.mark.parametrize("name, value, fragment", [
    ("TowerHt", "8_7.6", "expected a decimal number, got '8_7.6'"),
    ("TowerHt", "nan", "expected a decimal number"),
    ("HubMass", "inf", "expected a decimal number"),
    ("NacMass", "1e999", "expected a finite number"),
    ("NumBl", "3.0", "expected a whole number"),
    ("NumBl", "4", "must be ≥ 1 and ≤ 3, got 4"),
    ("TwrNodes", "11.5", "expected a whole number (a count), got '11.5'"),
    ("YawDOF", "Yes", "expected a flag True or False, got 'Yes'"),
    ("HubMass", "-1", "must be ≥ 0 kg"),
    ("TipRad", "1.0", "must exceed HubRad = 1.5 m"),
    ("TowerHt", "0", "must exceed TowerBsHt = 0 m"),
    ("BldFile(2)", '"../5MW_Baseline/unknown_blade.dat"', "does not exist"),
    ("TwrFile", '"unterminated.dat', "no closing quote"),
])
def test_malformed_main_file(tmp_path, name, value, fragment):
    folder = _copy(tmp_path)
    line = _set_value(folder / MAIN, name, value)
    _raises(read_elastodyn, folder / MAIN, line, name, fragment)


def test_a_missing_file_names_both_places_looked(tmp_path):
    folder = _copy(tmp_path)
    line = _set_value(folder / MAIN, "TwrFile", '"../elsewhere/none.dat"')
    message = _raises(read_elastodyn, folder / MAIN, line, "TwrFile", "'../elsewhere/none.dat'")
    assert str(folder / "../elsewhere/none.dat") in message
    assert str(folder / "none.dat") in message


def test_a_missing_field_is_named(tmp_path):
    folder = _copy(tmp_path)
    path = folder / MAIN
    lines = [ln for ln in path.read_text(encoding="utf-8").splitlines()
             if "ShftTilt" not in ln.split()[1:2]]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    _raises(read_elastodyn, path, len(lines), "ShftTilt", "missing", f"lines 1–{len(lines)}")


def test_a_field_named_twice_and_a_value_missing(tmp_path):
    folder = _copy(tmp_path)
    path = folder / MAIN
    text = path.read_text(encoding="utf-8")
    path.write_text(text + "  5  OverHang  - again\n", encoding="utf-8")
    lines = text.splitlines()
    _raises(read_elastodyn, path, len(lines) + 1, "OverHang", "named twice")
    path.write_text(text.replace("    -5.0191   OverHang", "OverHang"), encoding="utf-8")
    line = next(k + 1 for k, ln in enumerate(lines) if "OverHang " in ln)
    _raises(read_elastodyn, path, line, "OverHang", "no value before the name")


def test_tower_errors_surface_through_the_main_file(tmp_path):
    folder = _copy(tmp_path)
    line = _set_value(folder / TOWER, "NTwInpSt", "11.5")
    _raises(read_elastodyn_tower, folder / TOWER, line, "NTwInpSt", "whole number")
    with pytest.raises(InputFileError, match=rf"^{TOWER}, line {line}, NTwInpSt"):
        read_elastodyn(folder / MAIN)


@pytest.mark.parametrize("row, words, field, fragment", [
    (2, "2.0E-01  4.8857600E+03  4.6326700E+11", "HtFract", "has 3 numbers, expected 4"),
    (2, "2.0E-01  4.88E+03  4.63E+11  4.63E+11  1.0", "HtFract", "has 5 numbers, expected 4"),
    (3, "1.5E-01  4.55E+03  3.99E+11  3.99E+11", "HtFract", "must increase, got 0.15 after 0.2"),
    (0, "1.0E-02  5.59E+03  6.14E+11  6.14E+11", "HtFract", "must start at 0"),
    (10, "9.9E-01  2.53E+03  1.15E+11  1.15E+11", "HtFract", "must end at 1"),
    (4, "4.0E-01  -4.2E+03  3.41E+11  3.41E+11", "TMassDen", "must be > 0 kg/m"),
    (5, "5.0E-01  3.91E+03  2.91E+11  0", "TwSSStif", "must be > 0 N·m²"),
    (6, "6.0E-01  3.6E+03  nan  2.46E+11", "TwFAStif", "expected a decimal number"),
])
def test_malformed_tower_table(tmp_path, row, words, field, fragment):
    folder = _copy(tmp_path)
    line = _set_row(folder / TOWER, "HtFract", row, words)
    _raises(read_elastodyn_tower, folder / TOWER, line, field, fragment)


def test_a_table_shorter_than_its_count(tmp_path):
    folder = _copy(tmp_path)
    _set_value(folder / TOWER, "NTwInpSt", "12")
    lines = (folder / TOWER).read_text(encoding="utf-8").splitlines()
    header = next(k for k, ln in enumerate(lines) if ln.split()[:1] == ["HtFract"])
    _raises(read_elastodyn_tower, folder / TOWER, header + 1 + 2 + 11, "HtFract",
            "the table has 11 rows, NTwInpSt = 12 asks for 12")


def test_tower_fields(tmp_path):
    folder = _copy(tmp_path)
    line = _set_value(folder / TOWER, "TwrSSDmp(2)", "-0.5")
    _raises(read_elastodyn_tower, folder / TOWER, line, "TwrSSDmp(2)", "must be ≥ 0 %")
    folder = _copy(tmp_path)
    line = _set_value(folder / TOWER, "TwFAM2Sh(4)", "2,5")
    _raises(read_elastodyn_tower, folder / TOWER, line, "TwFAM2Sh(4)", "decimal number")


@pytest.mark.parametrize("edit, field, fragment", [
    (("NBlInpSt", "49.0"), "NBlInpSt", "whole number"),
    (("AdjBlMs", "0"), "AdjBlMs", "must be > 0"),
    (("BldEdgSh(6)", "1e400"), "BldEdgSh(6)", "finite"),
    ((7, "1.0081E-01  3.0E-01  1.33E+01  4.24E+02  0.0  9.14E+09"), "FlpStff", "must be > 0"),
    ((8, "1.1707E-01  1.3E+00  1.33E+01  4.00E+02  5.5E+09  8.0E+09"), "PitchAxis",
     "must lie in [0, 1]"),
])
def test_malformed_blade(tmp_path, edit, field, fragment):
    folder = _copy(tmp_path)
    key, value = edit
    if isinstance(key, int):
        line = _set_row(folder / BLADE, "BlFract", key, value)
    else:
        line = _set_value(folder / BLADE, key, value)
    _raises(read_elastodyn_blade, folder / BLADE, line, field, fragment)


def test_a_table_without_its_header(tmp_path):
    folder = _copy(tmp_path)
    path = folder / BLADE
    path.write_text(path.read_text(encoding="utf-8").replace("BlFract", "BlFrac"),
                    encoding="utf-8")
    lines = path.read_text(encoding="utf-8").splitlines()
    _raises(read_elastodyn_blade, path, len(lines), "BlFract", "missing table")


def test_extra_columns_are_kept(tmp_path):
    folder = _copy(tmp_path)
    path = folder / TOWER
    lines = path.read_text(encoding="utf-8").splitlines()
    header = next(k for k, ln in enumerate(lines) if ln.split()[:1] == ["HtFract"])
    lines[header] += "  TwGJStif  TwEAStif"
    lines[header + 1] += "  (Nm^2)  (N)"
    for k in range(11):
        lines[header + 2 + k] += f"  {5e11 - k * 1e10:.6E}  {1e11:.6E}"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    tower = read_elastodyn_tower(path)
    assert tower.torsion_stiffness[1] == 4.9e11 and tower.axial_stiffness[10] == 1e11
    assert list(tower.extra_columns) == ["TwGJStif", "TwEAStif"]


def test_defaults_gravity_and_the_path_as_written(tmp_path):
    """``DT "default"`` is None and a number is read; an older file's ``Gravity`` is read; a
    named file that exists as written is preferred over the one beside the main file; blade
    files that differ give different objects."""
    folder = _copy(tmp_path / "main")
    main_file = folder / MAIN
    _set_value(main_file, "DT", "0.0125")
    text = main_file.read_text(encoding="utf-8")
    main_file.write_text(text.replace("---------------------- DEGREES OF FREEDOM",
                                      "    9.80665   Gravity     - Gravity (m/s^2)\n"
                                      "---------------------- DEGREES OF FREEDOM"),
                         encoding="utf-8")
    baseline = tmp_path / "5MW_Baseline"
    baseline.mkdir()
    shutil.copy(DATA / BLADE, baseline / BLADE)
    _set_value(baseline / BLADE, "AdjBlMs", "1.057344")
    _set_value(main_file, "BldFile(3)", f'"{BLADE}"')
    main = read_elastodyn(main_file)
    assert main.dt == 0.0125 and main.gravity == 9.80665
    assert main.blade_files[0] == (baseline / BLADE).resolve()
    assert main.blade_files[2] == (folder / BLADE).resolve()
    assert main.blades[0] is main.blades[1] and main.blades[0] is not main.blades[2]
    assert main.blades[0].mass_adjust == 1.057344 and main.blades[2].mass_adjust == 1.04536


def test_the_error_is_a_model_error(tmp_path):
    assert issubclass(InputFileError, ModelError)
    with pytest.raises(InputFileError, match="none.dat: the file does not exist"):
        read_elastodyn(tmp_path / "none.dat")
