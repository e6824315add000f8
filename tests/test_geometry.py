"""Mesh generators and mass properties against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh
from conftest import axis_rotation

from mbs.viz import geometry as g

RHO = 7850.0  # steel [kg/m³]


def _polygon_prism(R: float, n: int, L: float, rho: float) -> tuple[float, float, float]:
    """Mass, axial and transverse central moments of a regular n-gon prism.

    Circumradius R, length L along the axis. Area A = (n/2) R² sin(2π/n); polar second moment
    of area J = A R² (2 + cos(2π/n)) / 6 (sum over the n centre triangles of
    A_t/6 (|P|² + |Q|² + P·Q)); in-plane moments J/2 each (regular polygon, n >= 3).
    """
    alpha = 2.0 * math.pi / n
    area = 0.5 * n * R**2 * math.sin(alpha)
    m = rho * area * L
    k2 = R**2 * (2.0 + math.cos(alpha)) / 6.0  # J / A
    return m, m * k2, m * (k2 / 2.0 + L**2 / 12.0)


def test_box_mass_properties_closed_form() -> None:
    a, b, c = 0.3, 0.5, 1.1
    m, centre, inertia = g.mass_properties(g.box([a, b, c]), RHO)
    m_ref = RHO * a * b * c
    assert m == pytest.approx(m_ref, rel=1e-12)
    np.testing.assert_allclose(centre, 0.0, atol=1e-12)
    ref = m_ref / 12.0 * np.diag([b**2 + c**2, a**2 + c**2, a**2 + b**2])
    np.testing.assert_allclose(inertia, ref, rtol=1e-12, atol=1e-12 * ref.max())


def test_moved_box_centre_and_rotated_tensor() -> None:
    """Rigidly moved box: centre at the offset, central tensor R·I0·Rᵀ (no parallel-axis term)."""
    a, b, c = 0.2, 0.4, 0.9
    R = axis_rotation("z", 0.7) @ axis_rotation("x", -0.4)
    p = np.array([1.5, -2.0, 0.25])
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    mesh = g.box([a, b, c])
    mesh.apply_transform(T)
    m, centre, inertia = g.mass_properties(mesh, RHO)
    m_ref = RHO * a * b * c
    I0 = m_ref / 12.0 * np.diag([b**2 + c**2, a**2 + c**2, a**2 + b**2])
    assert m == pytest.approx(m_ref, rel=1e-12)
    np.testing.assert_allclose(centre, p, atol=1e-12)
    np.testing.assert_allclose(inertia, R @ I0 @ R.T, atol=1e-12 * I0.max())


@pytest.mark.parametrize("n", [7, 64])
def test_cylinder_equals_polygonal_prism(n: int) -> None:
    R, L = 0.35, 1.7
    m, centre, inertia = g.mass_properties(g.cylinder(R, L, sections=n), RHO)
    m_ref, i_axial, i_trans = _polygon_prism(R, n, L, RHO)
    assert m == pytest.approx(m_ref, rel=1e-12)
    np.testing.assert_allclose(centre, 0.0, atol=1e-12)
    np.testing.assert_allclose(
        inertia, np.diag([i_trans, i_trans, i_axial]), rtol=1e-11, atol=1e-12 * i_trans
    )


def test_fine_cylinder_approaches_circular_closed_form() -> None:
    """With 512 sides the polygon's area deficit, (2π/n)²/6 = 2.5e-5, is below the tolerance."""
    R, L, n = 0.35, 1.7, 512
    m, _, inertia = g.mass_properties(g.cylinder(R, L, axis="x", sections=n), RHO)
    m_ref = RHO * math.pi * R**2 * L
    tol = 2.0 * (2.0 * math.pi / n) ** 2 / 6.0
    assert m == pytest.approx(m_ref, rel=tol)
    # Axis along x: axial moment in the xx slot.
    ref = np.diag([m_ref * R**2 / 2.0, *(2 * [m_ref * (3 * R**2 + L**2) / 12.0])])
    np.testing.assert_allclose(inertia, ref, rtol=tol, atol=tol * ref.max())


def test_tube_equals_polygonal_annulus_and_circular_tube() -> None:
    Do, Di, L = 0.8, 0.6, 2.5
    for n in (9, 64):
        m, centre, inertia = g.mass_properties(g.tube(Do, Di, L, axis="z", sections=n), RHO)
        mo, ao, to = _polygon_prism(Do / 2, n, L, RHO)
        mi, ai, ti = _polygon_prism(Di / 2, n, L, RHO)
        assert m == pytest.approx(mo - mi, rel=1e-12)
        np.testing.assert_allclose(centre, 0.0, atol=1e-12)
        ref = np.diag([to - ti, to - ti, ao - ai])
        np.testing.assert_allclose(inertia, ref, rtol=1e-11, atol=1e-12 * ref.max())
    # Circular tube, with the polygon error bound as tolerance.
    n = 512
    m, _, inertia = g.mass_properties(g.tube(Do, Di, L, axis="y", sections=n), RHO)
    ro, ri = Do / 2, Di / 2
    m_ref = RHO * math.pi * (ro**2 - ri**2) * L
    tol = 2.0 * (2.0 * math.pi / n) ** 2 / 6.0
    i_ax = m_ref * (ro**2 + ri**2) / 2.0
    i_tr = m_ref * (3 * (ro**2 + ri**2) + L**2) / 12.0
    assert m == pytest.approx(m_ref, rel=tol)
    np.testing.assert_allclose(inertia, np.diag([i_tr, i_ax, i_tr]), rtol=tol, atol=tol * i_tr)


def test_disc_is_thin_cylinder_and_tube_without_bore_is_cylinder() -> None:
    R, t, n = 0.5, 0.02, 32
    m, _, inertia = g.mass_properties(g.disc(R, t, sections=n), RHO)
    m_ref, i_axial, i_trans = _polygon_prism(R, n, t, RHO)
    assert m == pytest.approx(m_ref, rel=1e-12)
    np.testing.assert_allclose(np.diag(inertia), [i_trans, i_trans, i_axial], rtol=1e-11)
    m2, _, _ = g.mass_properties(g.tube(2 * R, 0.0, t, sections=n), RHO)
    assert m2 == pytest.approx(m_ref, rel=1e-12)


def test_untwisted_blade_is_trapezoidal_prism() -> None:
    L, c0, c1, t = 12.0, 2.0, 0.6, 0.15
    mesh = g.tapered_blade(L, c0, c1, t)
    assert mesh.is_watertight
    m, centre, _ = g.mass_properties(mesh, RHO)
    assert m == pytest.approx(RHO * t * L * (c0 + c1) / 2.0, rel=1e-12)
    # Centroid of a trapezoid of parallel sides c0 (z = 0) and c1 (z = L).
    z_ref = L * (c0 + 2.0 * c1) / (3.0 * (c0 + c1))
    np.testing.assert_allclose(centre, [0.0, 0.0, z_ref], atol=1e-12)
    np.testing.assert_allclose(mesh.bounds[:, 2], [0.0, L])


def test_twisted_blade_keeps_section_area() -> None:
    """Twist rotates each section in its plane, so the volume stays t·L·(c0 + c1)/2."""
    L, c0, c1, t, twist = 10.0, 2.0, 1.0, 0.2, 0.5
    v_ref = t * L * (c0 + c1) / 2.0
    errors = []
    for n in (24, 48):
        mesh = g.tapered_blade(L, c0, c1, t, twist=twist, n_sections=n)
        assert mesh.is_watertight and mesh.is_winding_consistent
        errors.append(abs(mesh.volume - v_ref) / v_ref)
    assert errors[0] < 1e-3
    assert errors[1] < 0.3 * errors[0]  # second-order convergence of the loft
    # The tip section is rotated by the twist: its chord direction makes angle `twist` with x.
    tip = g.tapered_blade(L, c0, c1, t, twist=twist).vertices
    tip = tip[np.isclose(tip[:, 2], L)]
    chord = tip[np.argmax(tip[:, 0])] - tip[np.argmin(tip[:, 0])]
    corner_angles = np.arctan2(tip[:, 1], tip[:, 0])
    assert np.linalg.norm(chord[:2]) == pytest.approx(math.hypot(c1, t), rel=1e-9)
    assert np.min(np.abs(corner_angles - (twist + math.atan2(t, c1)))) < 1e-9


def test_ground_plane_and_axes_triad() -> None:
    slab = g.ground_plane(4.0)
    assert slab.is_watertight
    np.testing.assert_allclose(slab.bounds, [[-2.0, -2.0, -0.04], [2.0, 2.0, 0.0]])
    slab = g.ground_plane([6.0, 2.0], thickness=0.1)
    np.testing.assert_allclose(slab.bounds, [[-3.0, -1.0, -0.1], [3.0, 1.0, 0.0]])
    triad = g.axes_triad(0.5)
    assert triad.visual.kind == "face"
    assert len(np.unique(triad.visual.face_colors, axis=0)) == 3
    np.testing.assert_allclose(triad.bounds[1], [0.5, 0.5, 0.5], atol=1e-12)


def test_non_watertight_mesh_raises_with_advice() -> None:
    box = g.box([1.0, 1.0, 1.0])
    holed = trimesh.Trimesh(box.vertices, box.faces[1:], process=False)
    with pytest.raises(ValueError, match="not watertight") as info:
        g.mass_properties(holed, RHO)
    assert "fill_holes" in str(info.value)


def test_inside_out_mesh_and_bad_density_raise() -> None:
    box = g.box([1.0, 2.0, 3.0])
    box.invert()
    with pytest.raises(ValueError, match="inside-out"):
        g.mass_properties(box, RHO)
    with pytest.raises(ValueError, match="density"):
        g.mass_properties(g.box([1.0, 1.0, 1.0]), -1.0)


def test_invalid_dimensions_raise() -> None:
    with pytest.raises(ValueError, match="radius"):
        g.cylinder(-0.1, 1.0)
    with pytest.raises(ValueError, match="D_inner"):
        g.tube(0.5, 0.5, 1.0)
    with pytest.raises(ValueError, match="axis"):
        g.cylinder(0.1, 1.0, axis="w")
    with pytest.raises(ValueError, match="extents"):
        g.box([1.0, 2.0])


@pytest.mark.parametrize("suffix", [".stl", ".obj"])
def test_load_mesh_round_trip(tmp_path, suffix: str) -> None:
    a, b, c = 0.3, 0.4, 0.5
    path = tmp_path / f"part{suffix}"
    g.box([a, b, c]).export(path)
    mesh = g.load_mesh(path)
    m, _, _ = g.mass_properties(mesh, RHO)
    assert m == pytest.approx(RHO * a * b * c, rel=1e-6)
    # A file in millimetres read with scale = 1e-3.
    mm = tmp_path / f"part_mm{suffix}"
    g.box([1000 * a, 1000 * b, 1000 * c]).export(mm)
    assert g.load_mesh(mm, scale=1e-3).volume == pytest.approx(a * b * c, rel=1e-6)


def test_load_mesh_errors(tmp_path) -> None:
    with pytest.raises(FileNotFoundError, match="not found"):
        g.load_mesh(tmp_path / "missing.stl")
    with pytest.raises(FileNotFoundError, match="not a file"):
        g.load_mesh(tmp_path)
    bad = tmp_path / "garbage.stl"
    bad.write_text("this is not a mesh")
    with pytest.raises(ValueError, match="could not read"):
        g.load_mesh(bad)
    other = tmp_path / "part.step"
    other.write_text("ISO-10303-21;")
    with pytest.raises(ValueError, match="unsupported mesh format"):
        g.load_mesh(other)
