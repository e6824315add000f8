"""The turbine geometry helpers on the NREL 5-MW data: ElastoDyn's signs of overhang, shaft
tilt and precone (an upwind rotor tilted up, coned away from the tower), the frames' axes and
their use in ``mbs.Model.add_body``."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

import mbs
from mbs.base.errors import ModelError
from mbs.io import read_elastodyn
from mbs.turbine import Frame, TurbineGeometry

DATA = Path(__file__).resolve().parents[1] / "models" / "data" / "nrel5mw"
TILT = math.radians(-5.0)
CONE = math.radians(-2.5)
OVERHANG = -5.0191
TWR2SHFT = 1.96256
TIP_RADIUS = 63.0
HUB_RADIUS = 1.5
#: NREL/TP-500-38060, Table 1-1: tower base diameter 6 m.
TOWER_BASE_RADIUS = 3.0


@pytest.fixture(scope="module")
def geometry() -> TurbineGeometry:
    return TurbineGeometry.from_elastodyn(read_elastodyn(DATA / "NREL5MW_ED_Onshore.dat"))


def _proper(rotation: np.ndarray) -> None:
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-14)
    assert np.linalg.det(rotation) == pytest.approx(1.0, abs=1e-14)


def test_from_elastodyn(geometry):
    assert geometry.tower_height == 87.6 and geometry.tower_to_shaft == TWR2SHFT
    assert geometry.overhang == OVERHANG and geometry.shaft_tilt == pytest.approx(TILT)
    assert geometry.precone == pytest.approx((CONE,) * 3)
    assert geometry.num_blades == 3 and geometry.hub_cm == 0.0
    assert (geometry.hub_radius, geometry.tip_radius) == (HUB_RADIUS, TIP_RADIUS)
    assert geometry.nacelle_cm == (1.9, 0.0, 1.75) and geometry.azimuth_b1_up == 0.0


def test_the_apex_is_upwind_and_raised_by_the_tilt(geometry):
    """The apex: OverHang along the tilted shaft from the yaw axis at Twr2Shft above the tower
    top. With ElastoDyn's signs (OverHang < 0, ShftTilt < 0) it is upwind and above the point
    where the shaft axis crosses the yaw axis; the hub height is the report's 90 m."""
    apex, axes = geometry.shaft_frame()
    assert apex[0] == pytest.approx(OVERHANG * math.cos(TILT), rel=1e-14) and apex[0] < -4.9
    assert apex[1] == 0.0
    assert apex[2] == pytest.approx(TWR2SHFT + OVERHANG * math.sin(TILT), rel=1e-14)
    assert apex[2] - TWR2SHFT == pytest.approx(0.43744, abs=1e-5)
    assert geometry.hub_height == pytest.approx(87.6 + apex[2], rel=1e-14)
    assert geometry.hub_height == pytest.approx(90.0, abs=1e-5)
    _proper(axes)
    # x along the shaft, downwind, its downwind end lower (the upwind rotor tilted up)
    np.testing.assert_allclose(axes[:, 0], [math.cos(TILT), 0.0, math.sin(TILT)], atol=1e-15)
    assert axes[2, 0] < 0.0
    np.testing.assert_array_equal(axes[:, 1], [0.0, 1.0, 0.0])
    assert axes[2, 2] > 0.99
    # the apex lies on the shaft axis through (0, 0, Twr2Shft)
    offset = apex - np.array([0.0, 0.0, TWR2SHFT])
    np.testing.assert_allclose(np.cross(offset, axes[:, 0]), 0.0, atol=1e-14)


def test_tower_top_nacelle_and_hub(geometry):
    top = geometry.tower_top_frame()
    np.testing.assert_array_equal(top.position, [0.0, 0.0, 87.6])
    np.testing.assert_array_equal(top.rotation, np.eye(3))
    nacelle = geometry.nacelle_com()
    np.testing.assert_array_equal(nacelle.position, [1.9, 0.0, 1.75])
    apex, axes = geometry.shaft_frame()
    hub = geometry.hub_com()
    np.testing.assert_array_equal(hub.position, apex)
    np.testing.assert_array_equal(hub.rotation, axes)
    shifted = dataclasses.replace(geometry, hub_cm=1.25)
    np.testing.assert_allclose(shifted.hub_com().position, apex + 1.25 * axes[:, 0], atol=1e-14)
    np.testing.assert_array_equal(shifted.hub_com("shaft").position, [1.25, 0.0, 0.0])


def test_blade_roots_are_at_equal_azimuths_and_coned_upwind(geometry):
    roots = geometry.blade_root_frames(frame="shaft")
    assert len(roots) == 3
    for k, (root, axes) in enumerate(roots):
        _proper(axes)
        span = axes[:, 0]
        assert np.linalg.norm(root) == pytest.approx(HUB_RADIUS, rel=1e-14)
        np.testing.assert_allclose(root, HUB_RADIUS * span, atol=1e-15)
        # the cone: the span axis makes PreCone with the rotor plane, tip upwind (x < 0)
        assert span[0] == pytest.approx(math.sin(CONE), rel=1e-14) and span[0] < 0.0
        psi = 2.0 * math.pi * k / 3
        radial = np.array([0.0, -math.sin(psi), math.cos(psi)])
        np.testing.assert_allclose(span[1:] / math.cos(CONE), radial[1:], atol=1e-14)
        tip = root + (TIP_RADIUS - HUB_RADIUS) * span
        assert tip[0] < root[0]
        # flapwise z: normal to the span, downwind; edgewise y: the way the blade moves
        # when the rotor turns positively about the shaft x (clockwise looking downwind)
        assert axes[0, 2] == pytest.approx(math.cos(CONE), rel=1e-14)
        velocity = np.cross([1.0, 0.0, 0.0], tip)
        assert velocity @ axes[:, 1] == pytest.approx(np.linalg.norm(velocity), rel=1e-12)
    # blade 1 points up at azimuth 0; blade 2 is 120° on in the direction of rotation
    assert roots[0].rotation[2, 0] == pytest.approx(math.cos(CONE), rel=1e-14)
    assert roots[1].rotation[1, 0] < 0.0 < roots[2].rotation[1, 0]


def test_the_tips_clear_the_tower(geometry):
    """Undeflected tips below the tower top stay upwind of the tower at every azimuth (a blade
    pointing up leans downwind of its root, since the tilt exceeds the cone, but there is no
    tower there); the blade pointing down has its tip at OverHang·cos τ + TipRad·sin(β + τ) =
    −13.22 m, 10 m clear of the tower's widest radius."""
    apex = geometry.shaft_frame().position
    lowest = None
    for psi in np.linspace(0.0, 2.0 * math.pi, 73):
        for root, axes in geometry.blade_root_frames(psi):
            tip = root + (TIP_RADIUS - HUB_RADIUS) * axes[:, 0]
            assert np.linalg.norm(tip - apex) == pytest.approx(TIP_RADIUS, rel=1e-14)
            assert root[0] < -TOWER_BASE_RADIUS
            if tip[2] < 0.0:  # beside the tower, below its top
                assert tip[0] < -TOWER_BASE_RADIUS
            if lowest is None or tip[2] < lowest[2]:
                lowest = tip
    down = geometry.blade_root_frames(math.pi)[0]
    tip = down.position + (TIP_RADIUS - HUB_RADIUS) * down.rotation[:, 0]
    assert tip[0] == pytest.approx(OVERHANG * math.cos(TILT) + TIP_RADIUS * math.sin(CONE + TILT),
                                   rel=1e-13)
    assert tip[0] == pytest.approx(-13.223, abs=1e-3)
    assert tip[2] == pytest.approx(TWR2SHFT + OVERHANG * math.sin(TILT)
                                   - TIP_RADIUS * math.cos(CONE + TILT), rel=1e-13)
    np.testing.assert_allclose(lowest, tip, atol=1e-12)


def test_tower_top_frames_compose_the_shaft_frames(geometry):
    shaft = geometry.shaft_frame()
    for psi in (0.0, 0.7, -2.0):
        for a, b in zip(geometry.blade_root_frames(psi),
                        geometry.blade_root_frames(psi, frame="shaft"), strict=True):
            c = shaft.compose(b)
            np.testing.assert_allclose(a.position, c.position, atol=1e-13)
            np.testing.assert_allclose(a.rotation, c.rotation, atol=1e-15)
    # a hub turned by ψ about the shaft x carries the azimuth-0 blades to azimuth ψ
    psi = 0.7
    turn = Frame(np.zeros(3), np.array([[1.0, 0.0, 0.0],
                                        [0.0, math.cos(psi), -math.sin(psi)],
                                        [0.0, math.sin(psi), math.cos(psi)]]))
    for a, b in zip(geometry.blade_root_frames(psi, frame="shaft"),
                    geometry.blade_root_frames(0.0, frame="shaft"), strict=True):
        c = turn.compose(b)
        np.testing.assert_allclose(a.position, c.position, atol=1e-14)
        np.testing.assert_allclose(a.rotation, c.rotation, atol=1e-14)


def test_two_blades_and_the_reported_azimuth(geometry):
    two = dataclasses.replace(geometry, num_blades=2, precone=(0.0, 0.0),
                              azimuth_b1_up=math.radians(90.0))
    (r1, a1), (r2, a2) = two.blade_root_frames(frame="shaft")
    np.testing.assert_allclose(r2, -r1, atol=1e-15)
    np.testing.assert_allclose(a1[:, 0], [0.0, 0.0, 1.0], atol=1e-15)
    assert two.rotor_azimuth(math.radians(90.0)) == 0.0
    assert two.rotor_azimuth(math.radians(180.0)) == pytest.approx(0.5 * math.pi)


def test_the_frames_place_bodies(geometry):
    model = mbs.Model("placed")
    top = geometry.tower_top_frame()
    model.add_body("nacelle", 240_000.0, parent="world", at=top.position)
    apex, axes = geometry.shaft_frame()
    model.add_body("hub", 56_780.0, parent="nacelle", at=apex, orientation=axes,
                   joint=mbs.Revolute(axis=(1, 0, 0), names=("rotor",)))
    for k, (root, blade_axes) in enumerate(geometry.blade_root_frames(frame="shaft")):
        model.add_body(f"blade{k + 1}", 17_740.0, com=(20.0, 0.0, 0.0), parent="hub",
                       at=root, orientation=blade_axes)
    assert list(model.bodies) == ["nacelle", "hub", "blade1", "blade2", "blade3"]


@pytest.mark.parametrize("change, fragment", [
    ({"precone": (0.0, 0.0)}, "precone must give one angle per blade (3), got 2"),
    ({"tip_radius": 1.5}, "tip_radius must be > 1.5"),
    ({"tower_height": 0.0}, "tower_height must be > 0"),
    ({"shaft_tilt": 2.0}, "shaft_tilt must lie within ±π/2"),
    ({"overhang": math.nan}, "overhang must be finite"),
    ({"num_blades": 0}, "num_blades must be >= 1"),
    ({"nacelle_cm": (1.0, 2.0)}, "nacelle_cm must be (x, y, z)"),
])
def test_bad_geometry_is_named(geometry, change, fragment):
    with pytest.raises(ModelError, match=r"^TurbineGeometry: ") as info:
        dataclasses.replace(geometry, **change)
    assert fragment in str(info.value)


def test_bad_arguments(geometry):
    with pytest.raises(ModelError, match="frame must be 'tower_top' or 'shaft', got 'hub'"):
        geometry.blade_root_frames(frame="hub")
    with pytest.raises(ModelError, match="expected an ElastoDynMain"):
        TurbineGeometry.from_elastodyn({"TowerHt": 87.6})
    with pytest.raises(ModelError, match="azimuth must be finite"):
        geometry.blade_root_frames(math.inf)
