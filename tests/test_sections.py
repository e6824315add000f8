"""Tests of mbs.flex.sections: beams from station tables (twist, taper, offsets, factors).

References: :func:`beam_fe` for a uniform table (round-off); the rotation of axes for a
constant twist; for the pretwisted and the tapered cantilevers, the exact solution of the
Euler–Bernoulli equations ``(C(x) u″)″ = ρA ω² u`` in fixed axes (``u = (v, w)``,
``C = EI_edge e_edge e_edgeᵀ + EI_flap e_flap e_flapᵀ``) by shooting with a 8th-order
Runge–Kutta integrator (rtol 1e-12), independent of the finite elements; the rigid-body mass
of a beam with an offset mass centre; a statically loaded offset elastic axis; and the NREL
5-MW blade (Jonkman et al., NREL/TP-500-38060, 2009).
"""

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from mbs.base.errors import ModelError
from mbs.flex.fem import SectionTable, beam_fe, beam_fe_from_sections, modal_reduction

NREL5MW = Path(__file__).resolve().parents[1] / "models" / "data" / "nrel5mw"


def eigs(fe, mass="consistent", n=8):
    """Lowest eigenvalues ω² [1/s²] of the full model on its free DOFs."""
    f = fe.free_dofs
    M = fe.M_consistent if mass == "consistent" else fe.M_lumped
    return scipy.linalg.eigh(fe.K[np.ix_(f, f)], M[np.ix_(f, f)], eigvals_only=True,
                             subset_by_index=[0, n - 1])


def shooting_frequencies(length, rhoA, Cinv, estimates, rel=2e-3):
    """Exact cantilever frequencies ω [rad/s] of ``(C u″)″ = ρA ω² u`` near ``estimates``.

    State ``(u, u′, m, m′)`` with ``m = C u″``; clamped root (u = u′ = 0), free tip
    (m = m′ = 0): the roots of the determinant of the tip moments and shears of the four
    root solutions, bracketed within ``rel`` of each estimate.
    """
    def det(omega):
        def rhs(x, y):
            Y = y.reshape(8, 4)
            u, p, m, q = Y[0:2], Y[2:4], Y[4:6], Y[6:8]
            return np.concatenate([p, Cinv(x) @ m, q, rhoA(x) * omega**2 * u]).ravel()
        y0 = np.zeros((8, 4))
        y0[4:8] = np.eye(4)
        sol = solve_ivp(rhs, (0.0, length), y0.ravel(), method="DOP853", rtol=1e-12,
                        atol=1e-14)
        return np.linalg.det(sol.y[:, -1].reshape(8, 4)[4:8])

    return np.array([brentq(det, w * (1 - rel), w * (1 + rel), xtol=1e-14 * w)
                     for w in estimates])


def principal_inverse(theta_of_x, EI_flap, EI_edge):
    """``C(x)⁻¹`` on ``(v″, w″)`` for principal axes turned by ``θ(x)`` about +x."""
    def Cinv(x):
        th = theta_of_x(x)
        e_edge = np.array([np.cos(th), np.sin(th)])
        e_flap = np.array([-np.sin(th), np.cos(th)])
        return np.outer(e_edge, e_edge) / EI_edge(x) + np.outer(e_flap, e_flap) / EI_flap(x)
    return Cinv


def read_table(path, marker, n_rows):
    """The numeric rows after the two header lines that follow ``marker`` in an ElastoDyn
    file (a local parser of the table only)."""
    lines = path.read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if marker in line) + 3
    return np.array([[float(v) for v in line.split()] for line in lines[start:start + n_rows]])


def read_value(path, name):
    """The value of the ElastoDyn parameter ``name`` (first token of its line)."""
    for line in path.read_text().splitlines():
        tokens = line.split()
        if len(tokens) > 1 and tokens[1] == name:
            return float(tokens[0])
    raise KeyError(name)


# ---------------------------------------------------------------------------------------------
# (a) a uniform table is beam_fe
# ---------------------------------------------------------------------------------------------
def test_uniform_untwisted_table_equals_beam_fe():
    """K, both masses, K_G, node masses and inertias, frequencies: equal to round-off."""
    L = 3.0
    props = {"EA": 3.0e8, "GJ": 1.5e6, "rhoA": 12.0, "rhoJ": 0.7}
    table = SectionTable(s=[0.0, 1.0, L], EI_flap=2.0e6, EI_edge=5.0e6, rhoI_flap=0.2,
                         rhoI_edge=0.5, **props)
    a = beam_fe_from_sections(table, 10)
    b = beam_fe(L, EIy=2.0e6, EIz=5.0e6, rhoIy=0.2, rhoIz=0.5, n_elements=10, **props)
    for name in ("x", "K", "M_consistent", "M_lumped", "KG_elements", "node_masses",
                 "node_inertias", "free_dofs", "element_nodes"):
        A, B = getattr(a, name), getattr(b, name)
        np.testing.assert_allclose(A, B, rtol=0, atol=1e-14 * np.abs(B).max(), err_msg=name)
    for mass in ("lumped", "consistent"):
        ma, mb = modal_reduction(a, 6, mass=mass), modal_reduction(b, 6, mass=mass)
        assert ma.mode_names == mb.mode_names
        np.testing.assert_allclose(ma.frequencies, mb.frequencies, rtol=1e-12)


# ---------------------------------------------------------------------------------------------
# (b) a constant twist rotates the axes
# ---------------------------------------------------------------------------------------------
def test_constant_twist_rotates_the_modes():
    """θ0 = 0.4 rad: the frequencies of the untwisted beam (1e-9), the mode shapes turned by
    θ0 about x (1e-8), and the lumped nodal description still has unit modal mass."""
    theta0 = 0.4
    cols = {"rhoA": 8.0, "EI_flap": 1.0e5, "EI_edge": 4.0e5, "EA": 1.0e8, "GJ": 5.0e4,
            "rhoI_flap": 0.01, "rhoI_edge": 0.04, "rhoJ": 0.05}
    straight = beam_fe_from_sections(SectionTable(s=[0.0, 5.0], **cols), 16)
    twisted = beam_fe_from_sections(SectionTable(s=[0.0, 5.0], twist=theta0, **cols), 16)
    for mass in ("lumped", "consistent"):
        np.testing.assert_allclose(eigs(twisted, mass), eigs(straight, mass), rtol=1e-9)
    m0 = modal_reduction(straight, {"bend_y": 2, "bend_z": 2})
    m1 = modal_reduction(twisted, {"bend_y": 2, "bend_z": 2})
    assert m1.mode_names == m0.mode_names
    np.testing.assert_allclose(m1.frequencies, m0.frequencies, rtol=1e-9)
    c, s = np.cos(theta0), np.sin(theta0)
    R = np.array([[c, -s], [s, c]])
    for i in range(m0.n_modes):
        for shapes in ("phi", "psi"):
            expected = np.einsum("ab,jb->ja", R, getattr(m0, shapes)[:, 1:, i])
            got = getattr(m1, shapes)[:, 1:, i]
            sign = np.sign(np.sum(expected * got))
            np.testing.assert_allclose(sign * got, expected,
                                       atol=1e-8 * np.abs(expected).max())
    np.testing.assert_allclose(m1.modal_mass(), np.eye(m1.n_modes), atol=1e-12)


def test_geometric_stiffness_is_isotropic_under_twist():
    """K_G per unit tension does not depend on the twist (to round-off)."""
    cols = {"rhoA": 8.0, "EI_flap": 1.0e5, "EI_edge": 4.0e5, "EA": 1.0e8, "GJ": 5.0e4}
    a = beam_fe_from_sections(SectionTable(s=[0.0, 5.0], **cols), 6)
    b = beam_fe_from_sections(SectionTable(s=[0.0, 5.0], twist=[0.0, 1.3], **cols), 6)
    np.testing.assert_allclose(b.KG_elements, a.KG_elements, atol=1e-14)


# ---------------------------------------------------------------------------------------------
# (c) the pretwisted cantilever, (d) tapered beams
# ---------------------------------------------------------------------------------------------
PRETWISTED = {"L": 1.0, "EI_flap": 1.0, "EI_edge": 10.0, "rhoA": 1.0, "twist": 0.5 * np.pi}


def pretwisted_table():
    p = PRETWISTED
    return SectionTable(s=[0.0, p["L"]], rhoA=p["rhoA"], EI_flap=p["EI_flap"],
                        EI_edge=p["EI_edge"], EA=1.0e4, GJ=1.0e3, twist=[0.0, p["twist"]])


def test_pretwisted_cantilever_against_the_exact_solution():
    """Linear twist 0 → 90°, EI_edge/EI_flap = 10, no rotary inertia: the first four
    frequencies against the shooting solution. Consistent mass: 4th-order convergence, within
    1e-4 at 20 elements, 5e-6 at 40; lumped: 2nd order (observed orders within 0.1)."""
    p = PRETWISTED
    table = pretwisted_table()
    omega = {(n, mass): np.sqrt(eigs(beam_fe_from_sections(table, n, rotary_inertia=False),
                                     mass, n=4))
             for n in (10, 20, 40) for mass in ("consistent", "lumped")}
    omega[80, "lumped"] = np.sqrt(eigs(beam_fe_from_sections(table, 80, rotary_inertia=False),
                                       "lumped", n=4))
    exact = shooting_frequencies(
        p["L"], lambda x: p["rhoA"],
        principal_inverse(lambda x: p["twist"] * x / p["L"], lambda x: p["EI_flap"],
                          lambda x: p["EI_edge"]),
        omega[40, "consistent"])
    # Untwisted the first two would be 1.8751² and 1.8751²·√10; the twist couples them.
    assert exact[0] == pytest.approx(3.6050023, rel=1e-7)
    assert exact[1] == pytest.approx(8.8750403, rel=1e-7)
    err = {key: value / exact - 1.0 for key, value in omega.items()}
    assert np.all(np.abs(err[20, "consistent"]) < 1e-4)
    assert np.all(np.abs(err[40, "consistent"]) < 5e-6)
    order_consistent = np.log2(np.abs(err[10, "consistent"] / err[20, "consistent"]))
    np.testing.assert_allclose(order_consistent, 4.0, atol=0.1)
    for coarse, fine in ((20, 40), (40, 80)):
        order = np.log2(err[coarse, "lumped"] / err[fine, "lumped"])
        np.testing.assert_allclose(order, 2.0, atol=0.1)
    assert np.all(err[80, "lumped"] < 0) and np.all(np.abs(err[80, "lumped"]) < 1e-3)


def test_tapered_beam_against_the_exact_solution_and_the_fine_mesh():
    """ρA and EI falling linearly to 40 % and 20 % at the tip, given at 11 stations, on a
    9-element mesh that does not meet the stations: within 1e-4 of the exact frequencies and
    of a 40-element mesh; a 2-station table gives the same matrices as the 11-station one."""
    L = 2.0

    def rhoA(x):
        return 5.0 * (1.0 - 0.6 * x / L)

    def EI(x):
        return 3.0e3 * (1.0 - 0.8 * x / L)

    s = np.linspace(0.0, L, 11)
    ends = np.array([0.0, L])
    table = SectionTable(s=s, rhoA=rhoA(s), EI_flap=EI(s), EI_edge=2.5 * EI(s), EA=1.0e7,
                         GJ=1.0e5, rhoJ=0.002 * rhoA(s))
    two = SectionTable(s=ends, rhoA=rhoA(ends), EI_flap=EI(ends), EI_edge=2.5 * EI(ends),
                       EA=1.0e7, GJ=1.0e5, rhoJ=0.002 * rhoA(ends))
    coarse = beam_fe_from_sections(table, 9, rotary_inertia=False)
    same = beam_fe_from_sections(two, 9, rotary_inertia=False)
    np.testing.assert_allclose(coarse.K, same.K, atol=1e-12 * np.abs(same.K).max())
    np.testing.assert_allclose(coarse.M_consistent, same.M_consistent,
                               atol=1e-12 * np.abs(same.M_consistent).max())
    w9 = np.sqrt(eigs(coarse, n=4))
    w40 = np.sqrt(eigs(beam_fe_from_sections(table, 40, rotary_inertia=False), n=4))
    exact = shooting_frequencies(L, rhoA, principal_inverse(lambda x: 0.0, EI,
                                                            lambda x: 2.5 * EI(x)), w40)
    np.testing.assert_allclose(w9, w40, rtol=1e-4)
    np.testing.assert_allclose(w9, exact, rtol=1e-4)
    np.testing.assert_allclose(w40, exact, rtol=2e-7)


# ---------------------------------------------------------------------------------------------
# (e) the NREL 5-MW blade
# ---------------------------------------------------------------------------------------------
def test_nrel_5mw_blade_frequencies():
    """Clamped, non-rotating, AdjBlMs applied: 1st flap 0.678 Hz, 1st edge 1.086 Hz, 2nd flap
    1.954 Hz (references ≈ 0.68, 1.08, 1.9–2.0 Hz); the stations mesh within 1e-3 of the
    160-element one; the blade mass within 1 % of the report's 17 740 kg."""
    blade_file = NREL5MW / "NRELOffshrBsline5MW_Blade.dat"
    main_file = NREL5MW / "NREL5MW_ED_Onshore.dat"
    if not blade_file.exists() or not main_file.exists():
        pytest.skip("the NREL 5-MW ElastoDyn files are not in models/data/nrel5mw")
    n = int(read_value(blade_file, "NBlInpSt"))
    rows = read_table(blade_file, "DISTRIBUTED BLADE PROPERTIES", n)
    length = read_value(main_file, "TipRad") - read_value(main_file, "HubRad")
    # EA and GJ are not in the ElastoDyn table; without offsets they do not touch bending.
    table = SectionTable.from_fractions(
        length, rows[:, 0], twist=np.radians(rows[:, 2]), rhoA=rows[:, 3],
        EI_flap=rows[:, 4], EI_edge=rows[:, 5], EA=1.0e10, GJ=1.0e9,
    ).adjusted(mass=read_value(blade_file, "AdjBlMs"), flap=read_value(blade_file, "AdjFlSt"),
               edge=read_value(blade_file, "AdjEdSt"))
    assert table.mass_properties()[0] == pytest.approx(17740.0, rel=1e-2)
    modes = {"bend_z": 2, "bend_y": 1}
    fine = modal_reduction(beam_fe_from_sections(table, 160), modes, mass="consistent")
    stations = modal_reduction(beam_fe_from_sections(table), modes, mass="consistent")
    hz = dict(zip(fine.mode_names, fine.frequencies / (2 * np.pi), strict=True))
    np.testing.assert_allclose(stations.frequencies, fine.frequencies, rtol=1e-3)
    assert fine.mode_names == ["bend_z1", "bend_y1", "bend_z2"]
    assert hz["bend_z1"] == pytest.approx(0.68, rel=1e-2)
    assert hz["bend_y1"] == pytest.approx(1.08, rel=1e-2)
    assert 1.90 <= hz["bend_z2"] <= 2.00


# ---------------------------------------------------------------------------------------------
# Offsets
# ---------------------------------------------------------------------------------------------
def test_beam_on_an_offset_axis_is_the_same_beam():
    """Elastic axis and mass centre both at the same constant offset: the same frequencies
    as the beam on its axis (clamped and free-free, both masses, 1e-9)."""
    cols = {"rhoA": 8.0, "EI_flap": 1.0e5, "EI_edge": 4.0e5, "EA": 1.0e7, "GJ": 5.0e4,
            "rhoJ": 0.05, "twist": [0.2, 0.9]}
    on_axis = SectionTable(s=[0.0, 5.0], **cols)
    shifted = SectionTable(s=[0.0, 5.0], mass_offset=(0.3, -0.2), elastic_offset=(0.3, -0.2),
                           **cols)
    for boundary in ("clamped-free", "free-free"):
        a = beam_fe_from_sections(on_axis, 8, boundary=boundary)
        b = beam_fe_from_sections(shifted, 8, boundary=boundary)
        for mass in ("lumped", "consistent"):
            la, lb = eigs(a, mass, n=14), eigs(b, mass, n=14)
            if boundary == "free-free":
                la, lb = la[6:], lb[6:]
            np.testing.assert_allclose(lb, la, rtol=1e-9)


def test_mass_offset_rigid_body_mass():
    """Mass centre at c(s) (varying), ρA varying: the rigid-body 6×6 mass matrix of the
    consistent model is the exact ∫ρA [[I, −[r]×], [[r]×, |r|²I − rrᵀ]] + ∫J, r = (s, c)."""
    L = 4.0
    s = np.array([0.0, L])
    table = SectionTable(s=s, rhoA=[10.0, 4.0], EI_flap=1.0e5, EI_edge=3.0e5, EA=1.0e7,
                         GJ=1.0e4, rhoJ=0.3, mass_offset=[[0.1, -0.2], [0.1, -0.2]])
    fe = beam_fe_from_sections(table, 5, boundary="free-free")
    rigid = np.zeros((fe.K.shape[0], 6))
    for j, xj in enumerate(fe.x):
        r = np.array([xj, 0.0, 0.0])
        rigid[6 * j:6 * j + 3, :3] = np.eye(3)
        rigid[6 * j:6 * j + 3, 3:] = -np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]],
                                                [-r[1], r[0], 0]])
        rigid[6 * j + 3:6 * j + 6, 3:] = np.eye(3)
    got = rigid.T @ fe.M_consistent @ rigid
    x, w = np.polynomial.legendre.leggauss(6)
    x, w = 0.5 * L * (x + 1), 0.5 * L * w
    rho = np.interp(x, s, [10.0, 4.0])
    expected = np.zeros((6, 6))
    for xq, wq, rq in zip(x, w, rho, strict=True):
        r = np.array([xq, 0.1, -0.2])
        X = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
        block = np.block([[np.eye(3), -X], [X, r @ r * np.eye(3) - np.outer(r, r)]])
        expected += wq * rq * block
        expected[3, 3] += wq * 0.3
    np.testing.assert_allclose(got, expected, atol=1e-12 * np.abs(expected).max())
    assert np.abs(rigid.T @ fe.K @ rigid).max() < 1e-6
    # The lumped model carries the same mass and static moment (the mass at the nodes).
    lumped = rigid.T @ fe.M_lumped @ rigid
    np.testing.assert_allclose(lumped[:3, :3], expected[:3, :3], rtol=1e-12)
    np.testing.assert_allclose(lumped[0, 4:], expected[0, 4:], rtol=1e-12)


def test_mass_offset_couples_bending_and_torsion():
    """A mass-centre offset along z couples bend_y and torsion: modal_reduction solves the
    whole problem and names the modes by energy share; its frequencies are the full model's
    (1e-7: the two eigen-solvers' round-off). The lumped nodes carry the offset."""
    table = SectionTable(s=[0.0, 5.0], rhoA=8.0, EI_flap=1.0e5, EI_edge=4.0e5, EA=1.0e8,
                         GJ=2.0e4, rhoJ=0.5, mass_offset=(0.0, 0.15))
    fe = beam_fe_from_sections(table, 20)
    plain = beam_fe_from_sections(dataclasses.replace(table, mass_offset=(0.0, 0.0)), 20)
    assert plain.node_offsets is None
    np.testing.assert_allclose(fe.node_offsets, np.tile([0.0, 0.0, 0.15], (21, 1)))
    reduced = modal_reduction(fe, 3, mass="consistent")
    np.testing.assert_allclose(reduced.frequencies**2, eigs(fe, n=3), rtol=1e-7)
    assert reduced.mode_names == ["bend_z1", "bend_y1", "torsion1"]
    base = modal_reduction(plain, 3, mass="consistent")
    assert base.mode_names == reduced.mode_names
    # Coupling: the edge mode falls by 5 %, the torsion mode rises by 3.5 %.
    ratio = reduced.frequencies / base.frequencies
    np.testing.assert_allclose(ratio, [0.9979, 0.9498, 1.0347], atol=2e-4)


def test_elastic_axis_offset_static_axial_load():
    """A tip axial force P on the reference axis, elastic axis at z = a: moment P·a, exact
    (1e-10) w_tip = P a L²/2EI_y, θy = −P a L/EI_y, u_tip = PL/EA + P a² L/EI_y."""
    L, EA, EI, a, P = 3.0, 2.0e7, 4.0e5, 0.12, 1.0e4
    table = SectionTable(s=[0.0, L], rhoA=1.0, EI_flap=EI, EI_edge=2 * EI, EA=EA, GJ=1.0e5,
                         elastic_offset=(0.0, a))
    fe = beam_fe_from_sections(table, 4)
    f = np.zeros(fe.K.shape[0])
    f[-6] = P
    free = fe.free_dofs
    u = np.zeros_like(f)
    u[free] = np.linalg.solve(fe.K[np.ix_(free, free)], f[free])
    assert u[-6 + 2] == pytest.approx(P * a * L**2 / (2 * EI), rel=1e-10)
    assert u[-6 + 4] == pytest.approx(-P * a * L / EI, rel=1e-10)
    assert u[-6] == pytest.approx(P * L / EA + P * a**2 * L / EI, rel=1e-10)
    assert abs(u[-6 + 1]) < 1e-14


# ---------------------------------------------------------------------------------------------
# Table helpers, adjustment factors, meshes
# ---------------------------------------------------------------------------------------------
def test_from_fractions_adjusted_and_defaults():
    """Stations from fractions; the factors scale rhoA (and the rotary inertias), EI_flap,
    EI_edge only; the defaults: rhoI 0, rhoJ = rhoA (EI_flap + EI_edge)/EA, twist 0."""
    t = SectionTable.from_fractions(10.0, [0.0, 0.25, 1.0], rhoA=[3.0, 2.0, 1.0],
                                    EI_flap=[4.0, 2.0, 1.0], EI_edge=8.0, EA=100.0, GJ=5.0)
    np.testing.assert_allclose(t.s, [0.0, 2.5, 10.0])
    assert t.length == 10.0 and t.n_stations == 3
    np.testing.assert_allclose(t.rhoJ, np.array([3.0, 2.0, 1.0]) * (np.array([4.0, 2.0, 1.0])
                                                                      + 8.0) / 100.0)
    assert np.all(t.rhoI_flap == 0.0) and np.all(t.twist == 0.0)
    assert t.mass_offset.shape == (3, 2) and np.all(t.elastic_offset == 0.0)
    adj = t.adjusted(mass=1.1, flap=0.9, edge=1.2)
    np.testing.assert_allclose(adj.rhoA, 1.1 * t.rhoA)
    np.testing.assert_allclose(adj.rhoJ, 1.1 * t.rhoJ)
    np.testing.assert_allclose(adj.EI_flap, 0.9 * t.EI_flap)
    np.testing.assert_allclose(adj.EI_edge, 1.2 * t.EI_edge)
    np.testing.assert_array_equal(adj.EA, t.EA)
    np.testing.assert_array_equal(adj.GJ, t.GJ)
    m, m1, m2 = t.mass_properties()
    assert m == pytest.approx(2.5 * 2.5 + 7.5 * 1.5, rel=1e-14)
    assert m1 == pytest.approx(2.5**2 * (3 / 6 + 2 / 3) + 7.5 * (2.5 * 1.5 + 7.5 * (2 / 6 + 1 / 3)),
                               rel=1e-13)
    assert m2 > 0 and adj.mass_properties()[0] == pytest.approx(1.1 * m, rel=1e-14)
    with pytest.raises(ValueError):
        t.rhoA[0] = 1.0


def test_meshes():
    """The stations mesh, a uniform mesh and given nodes; the element mass sums to ∫ρA."""
    t = SectionTable(s=[0.0, 1.0, 3.0], rhoA=[2.0, 1.0, 4.0], EI_flap=1.0, EI_edge=1.0,
                     EA=10.0, GJ=1.0)
    np.testing.assert_array_equal(beam_fe_from_sections(t).x, t.s)
    np.testing.assert_allclose(beam_fe_from_sections(t, 3).x, [0.0, 1.0, 2.0, 3.0])
    fe = beam_fe_from_sections(t, nodes=[0.0, 0.4, 2.2, 3.0], point_masses={-1: 2.0})
    assert fe.n_elements == 3
    assert fe.node_masses.sum() == pytest.approx(t.mass_properties()[0] + 2.0, rel=1e-14)


def test_errors_name_the_item():
    good = {"s": [0.0, 1.0, 2.0], "rhoA": 1.0, "EI_flap": 1.0, "EI_edge": 1.0, "EA": 1.0,
            "GJ": 1.0}

    def table(**changes):
        return SectionTable(**{**good, **changes})

    with pytest.raises(ModelError, match=r"column s must start at 0"):
        table(s=[0.5, 1.0, 2.0])
    with pytest.raises(ModelError, match=r"column s must be strictly increasing, got 1.0 at "
                                         r"station 2"):
        table(s=[0.0, 1.0, 1.0])
    with pytest.raises(ModelError, match=r"column s must be 1-D with at least 2 stations"):
        table(s=[0.0])
    with pytest.raises(ModelError, match=r"column EI_flap must be > 0 N·m², got -1.0 at "
                                         r"station 1 \(s = 1 m\)"):
        table(EI_flap=[1.0, -1.0, 1.0])
    with pytest.raises(ModelError, match=r"column rhoA must be > 0 kg/m, got 0.0 at station 2"):
        table(rhoA=[1.0, 1.0, 0.0])
    with pytest.raises(ModelError, match=r"column GJ is not finite at station 0"):
        table(GJ=[np.nan, 1.0, 1.0])
    with pytest.raises(ModelError, match=r"column rhoI_edge must be >= 0"):
        table(rhoI_edge=-0.1)
    with pytest.raises(ModelError, match=r"column rhoJ must be > 0"):
        table(rhoJ=[1.0, 0.0, 1.0])
    with pytest.raises(ModelError, match=r"column twist must be a scalar or \(3,\)"):
        table(twist=[0.0, 0.1])
    with pytest.raises(ModelError, match=r"column mass_offset must be \(2,\) or \(3, 2\)"):
        table(mass_offset=[0.0, 0.1, 0.2])
    with pytest.raises(ModelError, match=r"column EA must be numeric"):
        table(EA="stiff")
    with pytest.raises(ModelError, match=r"fractions must run from 0 to 1"):
        SectionTable.from_fractions(10.0, [0.0, 0.9], **{k: v for k, v in good.items()
                                                         if k != "s"})
    with pytest.raises(ModelError, match=r"length must be > 0 m"):
        SectionTable.from_fractions(-1.0, [0.0, 1.0], **{k: v for k, v in good.items()
                                                         if k != "s"})
    with pytest.raises(ModelError, match=r"factor flap must be a finite number > 0"):
        table().adjusted(flap=0.0)
    with pytest.raises(ModelError, match=r"factor mass must be a finite number > 0"):
        table().adjusted(mass=float("nan"))
    t = table()
    with pytest.raises(ModelError, match=r"give n_elements or nodes, not both"):
        beam_fe_from_sections(t, 4, nodes=[0.0, 2.0])
    with pytest.raises(ModelError, match=r"nodes must run from 0 to the table's length 2.0 m"):
        beam_fe_from_sections(t, nodes=[0.0, 1.5])
    with pytest.raises(ModelError, match=r"nodes must be strictly increasing, got 1.0 at node 2"):
        beam_fe_from_sections(t, nodes=[0.0, 1.0, 1.0, 2.0])
    with pytest.raises(ModelError, match=r"beam_fe_from_sections: n_elements = 11 exceeds the "
                                         r"limit of 10"):
        beam_fe_from_sections(t, 11, max_elements=10)
    with pytest.raises(ValueError, match=r"n_elements must be >= 1"):
        beam_fe_from_sections(t, 0)
    with pytest.raises(ValueError, match=r"boundary must be one of"):
        beam_fe_from_sections(t, 2, boundary="hinged")
    with pytest.raises(TypeError, match=r"table must be a SectionTable, got dict"):
        beam_fe_from_sections(good, 2)
