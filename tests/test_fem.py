"""Tests of mbs.fem: beam elements and modal reduction against closed forms.

References: Euler–Bernoulli cantilever eigenvalues (β_n L = 1.8751, 4.6941, 7.8548), the
tip-mass cantilever frequency equation, bars and shafts ((2n−1)π/2L), the discrete spectra of
lumped and consistent bars, the tensioned cantilever, Euler buckling, Southwell's rotating beam
coefficient 1.193, Timoshenko's simply supported beam, and the textbook element matrices.
"""

import numpy as np
import pytest
import scipy.linalg
from scipy.optimize import brentq

from mbs.flex.fem import beam_fe, beam_modes, modal_reduction, tube_section
from mbs.models.rotor_column.column import PAPER_COLUMN, column_figures, paper_column

# Exact Euler–Bernoulli cantilever eigenvalues β_n L (roots of 1 + cos λ cosh λ = 0).
LAMBDA_CF = (1.8751040687, 4.6940911330, 7.8547574382)
# Free-free (roots of 1 − cos λ cosh λ = 0, λ > 0).
LAMBDA_FF = (4.7300407449, 7.8532046241)

STEEL = {"E": 2.1e11, "rho": 7850.0}


def uniform(length=2.0, n_elements=20, **options):
    """A uniform slender steel rod (D = 40 mm): EA, EI, GJ, ρA, ρJ from its section."""
    sec = tube_section(0.04, 0.0, STEEL["E"], STEEL["rho"])
    props = {"EA": sec.EA, "EIy": sec.EI, "EIz": sec.EI, "GJ": sec.GJ, "rhoA": sec.rhoA,
             "rhoJ": sec.rhoJ}
    props.update(options)
    return sec, beam_fe(length, n_elements=n_elements, **props)


def lowest_eigs(fe, mass="lumped", n=6, extra=None, dofs=None):
    """Lowest eigenvalues ω² of the full FE model (free DOFs, optional K + extra)."""
    free = fe.free_dofs if dofs is None else dofs
    K = fe.K if extra is None else fe.K + extra
    M = fe.M_lumped if mass == "lumped" else fe.M_consistent
    lam = scipy.linalg.eigh(K[np.ix_(free, free)], M[np.ix_(free, free)], eigvals_only=True)
    return lam[:n]


# ---------------------------------------------------------------------------------------------
# Section and element matrices
# ---------------------------------------------------------------------------------------------
def test_tube_section_paper_values():
    """A, I, ρA, m_col of the paper's tube (recomputed by hand in PAPER.md, 5 digits)."""
    sec = tube_section(2.0, 1.96, 2.1e11, 8100.0)
    assert sec.A == pytest.approx(0.12441, rel=1e-4)
    assert sec.I == pytest.approx(0.060972, rel=1e-4)
    assert sec.rhoA == pytest.approx(1007.7, rel=1e-4)
    assert sec.rhoA * 20.0 == pytest.approx(20154.0, rel=1e-4)
    assert sec.J == pytest.approx(2 * sec.I, rel=1e-14)
    assert sec.G == pytest.approx(2.1e11 / 2.6, rel=1e-14)


def test_tube_section_cowper_limits():
    """Cowper's κ: solid circle 6(1+ν)/(7+6ν); thin tube → 2(1+ν)/(4+3ν) (Cowper 1966)."""
    E, G = 2.0e11, 0.8e11
    nu = E / (2 * G) - 1
    assert tube_section(1.0, 0.0, E, 1.0, G).kappa == pytest.approx(
        6 * (1 + nu) / (7 + 6 * nu), rel=1e-14)
    # D_i/D_o = 0.9999: κ differs from the thin limit by O(1 − m²) = 2e-4.
    assert tube_section(1.0, 0.9999, E, 1.0, G).kappa == pytest.approx(
        2 * (1 + nu) / (4 + 3 * nu), rel=1e-3)


def test_element_matrices_are_the_textbook_ones():
    """One Euler–Bernoulli element against Przemieniecki's closed-form matrices (to 1e-12).

    Stiffness EI/l³[12, 6l, 4l², …], consistent mass ρAl/420[156, 22l, 54, −13l, 4l², …],
    rotary inertia ρI/30l[36, 3l, 4l², −l², …], geometric (1/30l)[36, 3l, 4l², −l², …]; in the
    x–z plane the coupling terms change sign (θy = −w').
    """
    L, EA, EIy, EIz, GJ, rhoA, rhoJ = 1.3, 3.0e8, 2.0e6, 5.0e6, 1.5e6, 12.0, 0.7
    rhoIy, rhoIz = 0.2, 0.5
    fe = beam_fe(L, EA=EA, EIy=EIy, EIz=EIz, GJ=GJ, rhoA=rhoA, rhoJ=rhoJ, rhoIy=rhoIy,
                 rhoIz=rhoIz, n_elements=1, boundary="free-free")
    el = L
    kb = np.array([[12, 6 * el, -12, 6 * el], [6 * el, 4 * el**2, -6 * el, 2 * el**2],
                   [-12, -6 * el, 12, -6 * el], [6 * el, 2 * el**2, -6 * el, 4 * el**2]]) / el**3
    mb = rhoA * el / 420 * np.array(
        [[156, 22 * el, 54, -13 * el], [22 * el, 4 * el**2, 13 * el, -3 * el**2],
         [54, 13 * el, 156, -22 * el], [-13 * el, -3 * el**2, -22 * el, 4 * el**2]])
    g = np.array([[36, 3 * el, -36, 3 * el], [3 * el, 4 * el**2, -3 * el, -el**2],
                  [-36, -3 * el, 36, -3 * el], [3 * el, -el**2, -3 * el, 4 * el**2]]) / (30 * el)
    y = [1, 5, 7, 11]
    z = [2, 4, 8, 10]
    s = np.outer([1, -1, 1, -1], [1, -1, 1, -1])
    scale = np.abs(fe.K).max()
    np.testing.assert_allclose(fe.K[np.ix_(y, y)], EIz * kb, atol=1e-12 * scale)
    np.testing.assert_allclose(fe.K[np.ix_(z, z)], EIy * s * kb, atol=1e-12 * scale)
    np.testing.assert_allclose(fe.K[np.ix_([0, 6], [0, 6])], EA / el * np.array([[1, -1], [-1, 1]]),
                               atol=1e-12 * scale)
    np.testing.assert_allclose(fe.K[np.ix_([3, 9], [3, 9])], GJ / el * np.array([[1, -1], [-1, 1]]),
                               atol=1e-12 * scale)
    mscale = np.abs(fe.M_consistent).max()
    np.testing.assert_allclose(fe.M_consistent[np.ix_(y, y)], mb + rhoIz * g, atol=1e-12 * mscale)
    np.testing.assert_allclose(fe.M_consistent[np.ix_(z, z)], s * (mb + rhoIy * g),
                               atol=1e-12 * mscale)
    np.testing.assert_allclose(fe.M_consistent[np.ix_([0, 6], [0, 6])],
                               rhoA * el / 6 * np.array([[2, 1], [1, 2]]), atol=1e-12 * mscale)
    np.testing.assert_allclose(fe.KG_elements[0][np.ix_(y, y)], g, atol=1e-12 * np.abs(g).max())
    np.testing.assert_allclose(fe.KG_elements[0][np.ix_(z, z)], s * g,
                               atol=1e-12 * np.abs(g).max())
    # No coupling between families, axial/torsion carry no geometric stiffness here.
    for a in ([0, 6], [3, 9], y):
        for b in ([0, 6], [3, 9], y, z):
            if a != b:
                assert np.abs(fe.K[np.ix_(a, b)]).max() == 0.0


def test_lumped_mass_rule():
    """Node masses and inertias: half an element each, ρJ l/2, ρA l³/24 + ρI l/2 per half."""
    L, n, rhoA, rhoJ, rhoIy, rhoIz = 3.0, 3, 10.0, 0.4, 0.15, 0.25
    fe = beam_fe(L, EA=1.0, EIy=1.0, EIz=1.0, GJ=1.0, rhoA=rhoA, rhoJ=rhoJ, rhoIy=rhoIy,
                 rhoIz=rhoIz, n_elements=n, point_masses={-1: 7.0},
                 point_inertias={-1: [1.0, 2.0, 3.0]})
    el = L / n
    expected = rhoA * el * np.array([0.5, 1, 1, 0.5]) + [0, 0, 0, 7]
    np.testing.assert_allclose(fe.node_masses, expected, rtol=1e-14)
    interior = np.diag([rhoJ * el, rhoA * el**3 / 12 + rhoIy * el, rhoA * el**3 / 12 + rhoIz * el])
    np.testing.assert_allclose(fe.node_inertias[1], interior, rtol=1e-14)
    np.testing.assert_allclose(fe.node_inertias[-1], interior / 2 + np.diag([1.0, 2.0, 3.0]),
                               rtol=1e-14)


# ---------------------------------------------------------------------------------------------
# Statics: exactness of the elements
# ---------------------------------------------------------------------------------------------
def test_timoshenko_cantilever_tip_load_is_exact():
    """Tip load P: δ = PL³/3EI + PL/κGA, θ = PL²/2EI (exact for this element, to 1e-10)."""
    L, EI, kGA, P = 2.0, 3.0e5, 4.0e6, 1.0e3
    fe = beam_fe(L, EA=1e9, EIy=EI, EIz=EI, GJ=1e5, rhoA=1.0, rhoJ=1.0, kGA_y=kGA, kGA_z=kGA,
                 n_elements=3)
    f = np.zeros(fe.K.shape[0])
    f[-6 + 1] = P  # tip force along y
    f[-6 + 2] = P  # tip force along z
    free = fe.free_dofs
    u = np.zeros_like(f)
    u[free] = np.linalg.solve(fe.K[np.ix_(free, free)], f[free])
    delta = P * L**3 / (3 * EI) + P * L / kGA
    assert u[-6 + 1] == pytest.approx(delta, rel=1e-10)
    assert u[-6 + 2] == pytest.approx(delta, rel=1e-10)
    assert u[-6 + 5] == pytest.approx(P * L**2 / (2 * EI), rel=1e-10)   # θz = +v'
    assert u[-6 + 4] == pytest.approx(-P * L**2 / (2 * EI), rel=1e-10)  # θy = −w'


def test_span_varying_stiffness_static_deflection():
    """Stepped EI given as a function of x: δ = P∫(L−x)²/EI dx = 0.375 PL³/EI0 (to 1e-10).

    EI = EI0 on the inner half, EI0/2 on the outer half; with an even element count the step
    falls on a node, so the Hermite element is exact.
    """
    L, EI0, P = 4.0, 2.0e6, 5.0e2

    def EI(x):
        return EI0 if x < L / 2 else EI0 / 2

    fe = beam_fe(L, EA=1e9, EIy=EI, EIz=EI, GJ=1e5, rhoA=lambda x: 3.0 + x, rhoJ=1.0,
                 n_elements=8)
    f = np.zeros(fe.K.shape[0])
    f[-6 + 1] = P
    free = fe.free_dofs
    u = np.zeros_like(f)
    u[free] = np.linalg.solve(fe.K[np.ix_(free, free)], f[free])
    assert u[-6 + 1] == pytest.approx(0.375 * P * L**3 / EI0, rel=1e-10)
    # ρA = 3 + x sampled at the element midpoints integrates exactly: m = 3L + L²/2.
    assert fe.node_masses.sum() == pytest.approx(3 * L + L**2 / 2, rel=1e-13)


# ---------------------------------------------------------------------------------------------
# The paper's column
# ---------------------------------------------------------------------------------------------
def test_paper_column_eq1_frequencies():
    """ω_col1, ω_col2 within 0.5 % of 1.875², 4.694² × √(EI/(m0 L⁴)) = 31.33, 196.4 rad/s."""
    fig = column_figures()
    assert fig["omega_col1_closed"] == pytest.approx(31.33, abs=0.005)
    assert fig["omega_col2_closed"] == pytest.approx(196.35, abs=0.05)
    assert fig["omega_col1_fe"] == pytest.approx(31.33, rel=5e-3)
    assert fig["omega_col2_fe"] == pytest.approx(196.4, rel=5e-3)
    assert fig["omega_col1_paper"] == 31.44 and fig["m_r_paper"] == 9.7e3
    # Eq. 1 as printed (no square) is off by the factor 1.875.
    assert fig["omega_col1_eq1_unsquared"] == pytest.approx(fig["omega_col1_closed"] / 1.875,
                                                            rel=1e-12)


def test_paper_column_reduced_mass_eq2():
    """Eq. 2 with the first mode: m_r = 0.25·m_col = 5038 kg within 0.5 %.

    ∫φ₁² dx = L φ₁(L)²/4 holds exactly for every cantilever mode.
    """
    fig = column_figures()
    assert fig["m_col"] == pytest.approx(20154.0, rel=1e-4)
    assert fig["m_r_fe"] == pytest.approx(0.25 * fig["m_col"], rel=5e-3)
    assert fig["m_r_closed"] == pytest.approx(5038.0, abs=1.0)
    assert fig["c1_static"] == pytest.approx(4.80e6, rel=1e-3)


def test_paper_column_convergence():
    """FE error against the exact Eq. 1 eigenvalues decreases with refinement.

    Lumped mass: second order (error ratio ≈ 4 per halving, > 3 required). Consistent mass:
    fourth order and from above (Rayleigh–Ritz upper bound), ratio > 12.
    """
    sec = tube_section(2.0, 1.96, 2.1e11, 8100.0)
    scale = np.sqrt(sec.EI / (sec.rhoA * 20.0**4))
    exact = np.array(LAMBDA_CF[:2]) ** 2 * scale
    for mass, ratio in (("lumped", 3.0), ("consistent", 12.0)):
        errors = []
        for n in (5, 10, 20, 40):
            col = paper_column(n_elements=n, modes={"bend_y": 2}, mass=mass)
            errors.append(col.frequencies / exact - 1)
        errors = np.abs(np.array(errors))
        assert np.all(errors[1:] * ratio < errors[:-1]), (mass, errors)
        if mass == "consistent":
            col = paper_column(n_elements=5, modes={"bend_y": 2}, mass=mass)
            assert np.all(col.frequencies > exact)


def test_paper_column_with_tip_mass():
    """Stator + rotor (3900 kg) on top: first frequency against the tip-mass cantilever root.

    1 + cos λ cosh λ + μλ(cos λ sinh λ − sin λ cosh λ) = 0, μ = M/(ρA L), ω = λ²√(EI/ρA L⁴);
    within 0.5 %.
    """
    M = PAPER_COLUMN["stator_mass"] + PAPER_COLUMN["rotor_mass"]
    sec = tube_section(2.0, 1.96, 2.1e11, 8100.0)
    L = 20.0
    mu = M / (sec.rhoA * L)

    def f(lam):
        return (1 + np.cos(lam) * np.cosh(lam)
                + mu * lam * (np.cos(lam) * np.sinh(lam) - np.sin(lam) * np.cosh(lam)))

    assert brentq(lambda lam: 1 + np.cos(lam) * np.cosh(lam), 1.0, 2.5) == pytest.approx(
        LAMBDA_CF[0], rel=1e-9)  # the oracle with μ = 0
    lam = brentq(f, 0.5, LAMBDA_CF[0])
    omega = lam**2 * np.sqrt(sec.EI / (sec.rhoA * L**4))
    col = paper_column(tip_mass=M, modes=["bend_y1", "bend_z1"])
    np.testing.assert_allclose(col.frequencies, omega, rtol=5e-3)
    assert col.masses.sum() == pytest.approx(sec.rhoA * L + M, rel=1e-12)


# ---------------------------------------------------------------------------------------------
# Bars and shafts
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("mass", ["lumped", "consistent"])
def test_axial_and_torsion_frequencies(mass):
    """Clamped-free bar and shaft: ω_n = (2n−1)π/2L·√(EA/ρA) and √(GJ/ρJ).

    Continuum: within 1.1× the bars' leading dispersion error (kh)²/24 (−, lumped; +,
    consistent), 20 elements. Discrete: the lumped chain's ω = (2/h)c·sin(kh/2) and the
    consistent bar's ω² = (6c²/h²)(1 − cos kh)/(2 + cos kh), with kL = (2n−1)π/2, exactly
    (1e-9: eigen-solver round-off).
    """
    L, n = 2.0, 20
    sec, fe = uniform(L, n)
    beam = modal_reduction(fe, modes={"axial": 3, "torsion": 3}, mass=mass)
    h = L / n
    k = (2 * np.arange(1, 4) - 1) * np.pi / (2 * L)
    for family, c in (("axial", np.sqrt(sec.EA / sec.rhoA)), ("torsion",
                                                               np.sqrt(sec.GJ / sec.rhoJ))):
        w = np.array([beam.frequencies[beam.mode_index(f"{family}{i}")] for i in (1, 2, 3)])
        assert np.all(np.abs(w / (k * c) - 1) <= 1.1 * (k * h) ** 2 / 24)
        if mass == "lumped":
            discrete = 2 * c / h * np.sin(k * h / 2)
        else:
            discrete = np.sqrt(6 * c**2 / h**2 * (1 - np.cos(k * h)) / (2 + np.cos(k * h)))
        np.testing.assert_allclose(w, discrete, rtol=1e-9)


def test_torsion_with_tip_disk():
    """Shaft with a tip rotary inertia J_t: kL·tan(kL) = ρJ L/J_t, ω = k√(GJ/ρJ); 0.1 %.

    The point inertia enters only through ``point_inertias``; 40 lumped elements.
    """
    L = 2.0
    sec = tube_section(0.04, 0.0, STEEL["E"], STEEL["rho"])
    Jt = 0.5 * sec.rhoJ * L  # half the shaft's polar inertia
    beam = beam_modes(L, EA=sec.EA, EIy=sec.EI, EIz=sec.EI, GJ=sec.GJ, rhoA=sec.rhoA,
                      rhoJ=sec.rhoJ, n_elements=40, point_inertias={-1: [Jt, 0.0, 0.0]},
                      modes=["torsion1"])
    kL = brentq(lambda z: z * np.tan(z) - sec.rhoJ * L / Jt, 1e-6, np.pi / 2 - 1e-9)
    assert beam.frequencies[0] == pytest.approx(kL / L * np.sqrt(sec.GJ / sec.rhoJ), rel=1e-3)


# ---------------------------------------------------------------------------------------------
# Other boundary conditions and Timoshenko shear
# ---------------------------------------------------------------------------------------------
def test_free_free_beam():
    """Free-free: the 6 rigid modes are dropped; bending λ = 4.7300, 7.8532; axial nπ/L.

    Consistent mass, 20 elements: bending within 1e-4 (fourth-order convergence); axial within
    the consistent bar's dispersion (kh)²/24 ≈ 1e-3 → 1.5e-3 for n = 1.
    """
    L = 2.0
    sec, fe = uniform(L, 20, boundary="free-free", rotary_inertia=False)
    beam = modal_reduction(fe, modes={"bend_y": 2, "bend_z": 2, "axial": 1}, mass="consistent")
    scale = np.sqrt(sec.EI / (sec.rhoA * L**4))
    for name, lam in (("bend_y1", LAMBDA_FF[0]), ("bend_z1", LAMBDA_FF[0]),
                      ("bend_y2", LAMBDA_FF[1]), ("bend_z2", LAMBDA_FF[1])):
        assert beam.frequencies[beam.mode_index(name)] == pytest.approx(lam**2 * scale, rel=1e-4)
    assert beam.frequencies[beam.mode_index("axial1")] == pytest.approx(
        np.pi / L * np.sqrt(sec.EA / sec.rhoA), rel=1.5e-3)
    # the dropped rigid modes: the full spectrum starts with six (near) zeros
    lam = lowest_eigs(fe, "consistent", n=7)
    assert np.all(np.abs(lam[:6]) < 1e-8 * lam[6])


def test_timoshenko_simply_supported():
    """Timoshenko simply supported beam against the exact dispersion relation.

    For w = W sin kx, θ = Θ cos kx, k = nπ/L: det[[κGA k² − ρAω², −κGA k],
    [−κGA k, EI k² + κGA − ρIω²]] = 0. A stubby beam (L/D = 2.5) whose first frequency lies
    ~20 % below Euler–Bernoulli; consistent mass, 40 elements, within 0.1 %. The Euler–Bernoulli
    limit (nπ/L)²√(EI/ρA) is checked too.
    """
    L = 0.1
    sec = tube_section(0.04, 0.0, STEEL["E"], STEEL["rho"])
    common = {"EA": sec.EA, "EIy": sec.EI, "EIz": sec.EI, "GJ": sec.GJ, "rhoA": sec.rhoA,
              "rhoJ": sec.rhoJ, "n_elements": 40, "boundary": "pinned-pinned",
              "mass": "consistent", "modes": {"bend_y": 2}}
    timo = beam_modes(L, kGA_y=sec.kGA, kGA_z=sec.kGA, **common)
    eb = beam_modes(L, rotary_inertia=False, **common)
    for n in (1, 2):
        k = n * np.pi / L
        a = sec.rhoA * sec.rhoI
        b = -(sec.rhoA * (sec.EI * k**2 + sec.kGA) + sec.rhoI * sec.kGA * k**2)
        c = sec.kGA * k**2 * (sec.EI * k**2 + sec.kGA) - (sec.kGA * k) ** 2
        w2 = (-b - np.sqrt(b**2 - 4 * a * c)) / (2 * a)
        assert timo.frequencies[n - 1] == pytest.approx(np.sqrt(w2), rel=1e-3)
        w_eb = k**2 * np.sqrt(sec.EI / sec.rhoA)
        assert eb.frequencies[n - 1] == pytest.approx(w_eb, rel=1e-4)
        assert timo.frequencies[n - 1] < 0.9 * w_eb  # the test discriminates


# ---------------------------------------------------------------------------------------------
# The nodal description
# ---------------------------------------------------------------------------------------------
def test_lumped_nodal_description_is_mass_normalized():
    """Σ m_k Φ_kᵀΦ_k + Ψ_kᵀJ_kΨ_k = I (1e-12) and the strain energy gives diag(ω²).

    Frequencies against a direct solve of the whole FE eigenproblem, to 1e-8 (eigen-solver
    round-off ε·λ_max/λ for the lowest modes).
    """
    sec, fe = uniform(2.0, 20, point_masses={-1: 3.0}, point_inertias={-1: [0.1, 0.2, 0.2]})
    beam = modal_reduction(fe, modes=8)
    mm = (np.einsum("j,jai,jaq->iq", beam.masses, beam.phi, beam.phi)
          + np.einsum("jai,jab,jbq->iq", beam.psi, beam.inertias, beam.psi))
    np.testing.assert_allclose(mm, np.eye(8), atol=1e-12)
    V = np.concatenate([beam.phi, beam.psi], axis=1).reshape(-1, 8)
    np.testing.assert_allclose(V.T @ fe.K @ V, np.diag(beam.frequencies**2),
                               atol=1e-9 * beam.frequencies.max() ** 2)
    np.testing.assert_allclose(beam.frequencies**2, lowest_eigs(fe, n=8), rtol=1e-8)
    assert np.all(beam.phi[0] == 0) and np.all(beam.psi[0] == 0)  # the clamp
    np.testing.assert_allclose(beam.positions[:, 0], np.linspace(0, 2.0, 21), rtol=1e-14)


def test_mode_names_separate_degenerate_planes():
    """A round rod: bend_y and bend_z have equal frequencies; each mode lies in one plane."""
    sec, fe = uniform(2.0, 20)
    beam = modal_reduction(fe, modes=4)
    assert beam.mode_names == ["bend_y1", "bend_z1", "bend_y2", "bend_z2"]
    # equal frequencies keep the family order at every level of the spectrum
    names = modal_reduction(fe, modes=10).mode_names
    for n in (1, 2, 3, 4):
        assert names.index(f"bend_y{n}") + 1 == names.index(f"bend_z{n}")
    # the planes are solved apart, on matrices of the same physics in other orders: equal to
    # the eigensolver's accuracy, ~ε·λ_max/λ_1 relative (1.2e-9 here; they differ by 4e-12)
    lam = lowest_eigs(fe, n=None)
    accuracy = 10 * np.finfo(float).eps * lam[-1] / lam[0]
    assert beam.frequencies[0] == pytest.approx(beam.frequencies[1], rel=accuracy)
    y1, z1 = beam.mode_index("bend_y1"), beam.mode_index("bend_z1")
    assert np.abs(beam.phi[:, [0, 2], y1]).max() < 1e-10 * np.abs(beam.phi[:, 1, y1]).max()
    assert np.abs(beam.phi[:, [0, 1], z1]).max() < 1e-10 * np.abs(beam.phi[:, 2, z1]).max()
    assert beam.phi[-1, 1, y1] > 0 and beam.phi[-1, 2, z1] > 0
    # θz = +v' and θy = −w' at the tip of the first modes
    assert beam.psi[-1, 2, y1] > 0 and beam.psi[-1, 1, z1] < 0
    picked = modal_reduction(fe, modes=["torsion1", "bend_z2"])
    assert picked.mode_names == ["torsion1", "bend_z2"]
    assert picked.frequencies[1] == pytest.approx(beam.frequencies[3], rel=accuracy)
    assert picked.frequencies[0] == pytest.approx(
        np.pi / 4 * np.sqrt(sec.GJ / sec.rhoJ), rel=1e-3)


def test_coupled_point_inertia_uses_the_whole_problem():
    """A full 3×3 tip inertia couples the families: the reduction still returns the lowest
    eigenpairs of the whole problem (1e-8), mass-normalized (1e-12), and the two first modes
    are still named as bending modes in the two planes.
    """
    J = np.array([[2e-2, 5e-3, 0.0], [5e-3, 1e-2, 3e-3], [0.0, 3e-3, 1e-2]])
    sec, fe = uniform(2.0, 20, point_masses={-1: 2.0}, point_inertias={-1: J})
    beam = modal_reduction(fe, modes=6)
    np.testing.assert_allclose(beam.frequencies**2, lowest_eigs(fe, n=6), rtol=1e-8)
    np.testing.assert_allclose(beam.modal_mass(), np.eye(6), atol=1e-12)
    assert sorted(beam.mode_names[:2]) == ["bend_y1", "bend_z1"]


def test_consistent_mass_reduction():
    """mass="consistent": vᵀM_c v = I, frequencies of the consistent eigenproblem."""
    sec, fe = uniform(2.0, 10)
    beam = modal_reduction(fe, modes=4, mass="consistent")
    V = np.concatenate([beam.phi, beam.psi], axis=1).reshape(-1, 4)
    np.testing.assert_allclose(V.T @ fe.M_consistent @ V, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(beam.frequencies**2, lowest_eigs(fe, "consistent", 4), rtol=1e-8)
    assert beam.mass_model == "consistent"


# ---------------------------------------------------------------------------------------------
# Geometric stiffness
# ---------------------------------------------------------------------------------------------
def tensioned_cantilever_lambda(p):
    """First root λ (λ⁴ = ρAω²L⁴/EI) of a cantilever under constant tension, p = PL²/EI.

    EI w'''' − P w'' = ρAω² w; w(0) = w'(0) = 0, w''(L) = 0, EI w'''(L) − P w'(L) = 0.
    """
    def det(lam):
        r = np.sqrt(p**2 / 4 + lam**4)
        a, b = np.sqrt(p / 2 + r), np.sqrt(-p / 2 + r)
        ch, sh, c, s = np.cosh(a), np.sinh(a), np.cos(b), np.sin(b)
        m_a, m_b = a**2 * ch + b**2 * c, a**2 * sh + a * b * s
        v_a = a**3 * sh - b**3 * s - p * (a * sh + b * s)
        v_b = a**3 * ch + a * b**2 * c - p * (a * ch - a * c)
        return m_a * v_b - m_b * v_a

    grid = np.linspace(0.5, 5.0, 451)
    values = np.array([det(g) for g in grid])
    i = int(np.argmax(np.sign(values[1:]) != np.sign(values[:-1])))
    return brentq(det, grid[i], grid[i + 1])


def test_tensioned_cantilever():
    """K + P·K_G against the exact tensioned cantilever, p = PL²/EI = 2 (ω up by ~28 %).

    Full FE (consistent mass, 20 elements): 1e-5. Modal K_g = Σ_e P·geometric_stiffness[e]
    with 4 bending modes per plane (lumped mass, 40 elements): 0.2 % (measured −0.03 %: the
    lumped mass's h² error, 0.04 % at 40 elements for the untensioned beam, plus truncation;
    a single mode would be +1 % off).
    """
    assert tensioned_cantilever_lambda(0.0) == pytest.approx(LAMBDA_CF[0], rel=1e-9)
    L, p = 2.0, 2.0
    sec, fe = uniform(L, 20, rotary_inertia=False)
    P = p * sec.EI / L**2
    lam = tensioned_cantilever_lambda(p)
    omega = lam**2 * np.sqrt(sec.EI / (sec.rhoA * L**4))
    assert omega > 1.2 * LAMBDA_CF[0] ** 2 * np.sqrt(sec.EI / (sec.rhoA * L**4))
    KG = fe.geometric_stiffness(np.full(fe.n_elements, P))
    y = np.array([d for d in fe.free_dofs if d % 6 in (1, 5)])
    w_full = np.sqrt(lowest_eigs(fe, "consistent", n=1, extra=KG, dofs=y)[0])
    assert w_full == pytest.approx(omega, rel=1e-5)

    sec, fe = uniform(L, 40, rotary_inertia=False)
    beam = modal_reduction(fe, modes={"bend_y": 4, "bend_z": 4})
    Kg = beam.geometric_stiffness_for_axial_force(beam.axial_forces(np.zeros(3), tip_force=P))
    w = np.sqrt(np.linalg.eigvalsh(beam.stiffness + Kg))
    np.testing.assert_allclose(w[:2], omega, rtol=2e-3)


def test_euler_buckling_load():
    """Compression: K − P·K_G singular at P_cr = π²EI/(4L²) (full FE, 20 elements, 1e-6)."""
    L = 2.0
    sec, fe = uniform(L, 20)
    y = np.array([d for d in fe.free_dofs if d % 6 in (1, 5)])
    KG = fe.geometric_stiffness(np.ones(fe.n_elements))
    mu = scipy.linalg.eigh(KG[np.ix_(y, y)], fe.K[np.ix_(y, y)], eigvals_only=True)
    P_cr = 1.0 / mu.max()  # K v = P K_G v  ⇔  K_G v = (1/P) K v
    assert P_cr == pytest.approx(np.pi**2 * sec.EI / (4 * L**2), rel=1e-6)


def test_axial_force_from_self_weight():
    """Gravity along −x on a standing column: N_e = −g(ρA(L − x_mid,e) + M_tip) (1e-12).

    The lumped masses beyond element e weigh ρA(L − x_mid) (half of the element's own mass
    is at its outer node).
    """
    L, M, g = 20.0, 3900.0, 9.81
    col = paper_column(n_elements=10, tip_mass=M)
    sec = tube_section(2.0, 1.96, 2.1e11, 8100.0)
    N = col.axial_forces(np.array([g, 0.0, 0.0]))  # a = Aᵀ(R̈ − g) = +g e_x at rest
    x_mid = col.positions[col.element_nodes].mean(axis=1)[:, 0]
    np.testing.assert_allclose(N, -g * (sec.rhoA * (L - x_mid) + M), rtol=1e-12)
    K_a, K_alpha, K_omega = col.stiffening_tensors()
    np.testing.assert_allclose(g * K_a[0], col.geometric_stiffness_for_axial_force(N),
                               rtol=1e-10, atol=1e-14 * np.abs(K_a).max())
    # Lateral acceleration, angular acceleration and spin about the beam's own axis load no
    # node of a straight beam on the x axis axially; spin about y and about z load it alike.
    assert np.all(K_a[1:] == 0) and np.all(K_alpha == 0)
    assert np.all(K_omega[0] == 0) and np.all(K_omega[:, 0] == 0)
    np.testing.assert_allclose(K_omega[1, 1], K_omega[2, 2], rtol=1e-14)
    assert np.all(K_omega[1, 2] == 0)


def southwell_beam():
    sec = tube_section(0.04, 0.0, STEEL["E"], STEEL["rho"])
    beam = beam_modes(2.0, EA=sec.EA, EIy=sec.EI, EIz=sec.EI, GJ=sec.GJ, rhoA=sec.rhoA,
                      rhoJ=sec.rhoJ, n_elements=40, rotary_inertia=False,
                      modes={"bend_y": 4, "bend_z": 4})
    return beam


@pytest.mark.parametrize("ratio", [0.05, 1 / 3.5])
def test_southwell_rotating_cantilever(ratio):
    """Uniform cantilever spinning at Ω about z through its root: ω² = ω0² + α Ω².

    Flapwise (out of the plane of rotation, along z): α = 1.193 (Southwell coefficient of the
    first mode, no hub), within 1 %. Lead–lag (in plane, along y): α = 1.193 − 1 within 0.004
    (the coefficient at finite Ω drifts from its small-Ω limit: 1.192 at Ω = ω0/3.5, and 1.193
    is rounded; without the softening α would be 1.19). The test's reduced model adds the
    rotating frame's centrifugal softening of in-plane motion, −Ω² Σ_j m_j φ_y,jᵀ φ_y,j.
    Coriolis coupling with the axial motion and the nodes' small rotary inertias are left out
    (as in Southwell's result). K_g is built from the per-element tensors and
    N_e = Σ_{j beyond} m_j Ω² x_j of the lumped nodes, and once more from the
    ``stiffening_tensors``.
    """
    beam = southwell_beam()
    y1, z1 = beam.mode_index("bend_y1"), beam.mode_index("bend_z1")
    w0 = beam.frequencies[z1]
    Omega = ratio * w0
    x = beam.positions[:, 0]
    N = beam.axial_forces(np.column_stack([-Omega**2 * x, 0 * x, 0 * x]))  # ω × (ω × s)
    outboard = x[None, :] >= x[beam.element_nodes[:, 1]][:, None]
    np.testing.assert_allclose(N, Omega**2 * (outboard * beam.masses * x).sum(axis=1), rtol=1e-12)
    # the lumped N_e follows ρAΩ²(L² − x²)/2 at the element midpoints within the lumping error
    rhoA = beam.masses.sum() / 2.0
    x_mid = x[beam.element_nodes].mean(axis=1)
    np.testing.assert_allclose(N, rhoA * Omega**2 * (2.0**2 - x_mid**2) / 2,
                               rtol=2e-3, atol=1e-3 * rhoA * Omega**2 * 2.0**2)
    Kg = beam.geometric_stiffness_for_axial_force(N)
    _, _, K_omega = beam.stiffening_tensors()
    np.testing.assert_allclose(Omega**2 * K_omega[2, 2], Kg, rtol=1e-10, atol=1e-12 * Kg.max())
    soft = Omega**2 * np.einsum("j,ji,jk->ik", beam.masses, beam.phi[:, 1, :], beam.phi[:, 1, :])

    def first(K, idx):
        return np.linalg.eigvalsh(K[np.ix_(idx, idx)])[0]

    flap = [i for i, n in enumerate(beam.mode_names) if n.startswith("bend_z")]
    lag = [i for i, n in enumerate(beam.mode_names) if n.startswith("bend_y")]
    alpha_flap = (first(beam.stiffness + Kg, flap) - w0**2) / Omega**2
    alpha_lag = (first(beam.stiffness + Kg - soft, lag) - beam.frequencies[y1] ** 2) / Omega**2
    assert alpha_flap == pytest.approx(1.193, rel=1e-2)
    assert alpha_lag == pytest.approx(0.193, abs=0.004)


# ---------------------------------------------------------------------------------------------
# Bad input
# ---------------------------------------------------------------------------------------------
GOOD = {"EA": 1e8, "EIy": 1e5, "EIz": 1e5, "GJ": 1e5, "rhoA": 10.0, "rhoJ": 0.1}


@pytest.mark.parametrize("kwargs, match", [
    ({"length": -1.0}, "length must be > 0"),
    ({"length": 0.0}, "length must be > 0"),
    ({"EA": -1.0}, "EA must be > 0"),
    ({"EIy": 0.0}, "EIy must be > 0"),
    ({"EIz": np.r_[1.0, -1.0, 1.0, 1.0]}, "EIz must be > 0, got -1.0 in element 1"),
    ({"GJ": -2.0}, "GJ must be > 0"),
    ({"rhoA": -10.0}, "rhoA must be > 0"),
    ({"rhoJ": lambda x: -1.0}, "rhoJ must be > 0"),
    ({"rhoIy": -0.1}, "rhoIy must be >= 0"),
    ({"kGA_y": 0.0}, "kGA_y must be > 0"),
    ({"EA": np.ones(3)}, r"EA must be .* array of 4 values .* got shape \(3,\)"),
    ({"rhoA": np.ones((4, 2))}, r"rhoA must be .* got shape \(4, 2\)"),
    ({"boundary": "clamped-clamped"}, "boundary must be one of"),
    ({"n_elements": 0}, "n_elements must be >= 1"),
    ({"point_masses": {1: -5.0}}, r"point_masses\[1\] must be >= 0"),
    ({"point_masses": {9: 5.0}}, "point_masses: node index must lie in"),
    ({"point_inertias": {-1: np.ones(2)}}, r"point_inertias\[-1\] must be a finite \(3,\)"),
    ({"point_inertias": {-1: np.diag([1.0, -1.0, 1.0])}}, "positive semi-definite"),
    ({"EA": np.nan}, "EA must be finite"),
])
def test_bad_input_raises(kwargs, match):
    args = {"length": 1.0, "n_elements": 4, **GOOD, **kwargs}
    with pytest.raises(ValueError, match=match):
        beam_fe(args.pop("length"), **args)


def test_bad_input_types_and_modes():
    with pytest.raises(TypeError, match="n_elements must be an int"):
        beam_fe(1.0, n_elements=2.5, **GOOD)
    fe = beam_fe(1.0, n_elements=4, **GOOD)
    with pytest.raises(ValueError, match="mass must be one of"):
        modal_reduction(fe, mass="diagonal")
    with pytest.raises(ValueError, match="modes must lie in 1..24"):
        modal_reduction(fe, modes=25)
    with pytest.raises(ValueError, match="unknown mode name 'bend_x1'"):
        modal_reduction(fe, modes=["bend_x1"])
    with pytest.raises(ValueError, match="unknown family 'flap'"):
        modal_reduction(fe, modes={"flap": 1})
    with pytest.raises(ValueError, match="exceeds the 4 axial modes"):
        modal_reduction(fe, modes={"axial": 5})
    beam = modal_reduction(fe, modes=2)
    with pytest.raises(ValueError, match="axial_forces must have shape"):
        beam.geometric_stiffness_for_axial_force(np.ones(3))
    with pytest.raises(ValueError, match="acceleration must be finite with shape"):
        beam.axial_forces(np.ones(2))
    with pytest.raises(ValueError, match="unknown mode 'torsion9'"):
        beam.mode_index("torsion9")
    with pytest.raises(ValueError, match="D_inner must satisfy"):
        tube_section(1.0, 1.0, 2e11, 7850.0)
    with pytest.raises(ValueError, match="tip_mass must be >= 0"):
        paper_column(tip_mass=-1.0)
