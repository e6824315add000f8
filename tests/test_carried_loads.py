"""Geometric stiffening from the loads a flexible body carries: the weight of a heavy top mass
on a column (P-delta, down to Euler buckling) and the centrifugal load of a tip mass on a
spinning blade (Southwell), against converged beam finite elements with the axial preload."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

import mbs
from mbs.analysis.linearize import linearize, modes
from mbs.core.prescribed import Polynomial
from mbs.flex.fem import beam_fe, modal_reduction
from mbs.flex.flexible import flexible_body_from_beam

L, EI, RHOA = 10.0, 2.0e6, 5.0  # column: length [m], bending stiffness [N·m²], [kg/m]
M_TOP = 2000.0  # the carried mass [kg], 40× the column's own
X_UP = np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])  # body x → world z


def column_fe(n_elements: int, top_mass: float = 0.0):
    return beam_fe(L, EA=1e12, EIy=EI, EIz=EI, GJ=1e6, rhoA=RHOA, rhoJ=1e-3,
                   n_elements=n_elements, point_masses={-1: top_mass} if top_mass else None)


def fe_frequency(n_elements: int, g: float) -> float:
    """First bending frequency [rad/s] of the column with the top mass as a point mass, the
    elements carrying their own weight beyond them and the top weight (converged FE)."""
    fe = column_fe(n_elements, M_TOP)
    beyond = (np.arange(fe.n_nodes)[None, :] >= fe.element_nodes[:, 1:2])
    N = -g * (beyond @ fe.node_masses)  # compression: the weight beyond each element
    Kt = fe.K + fe.geometric_stiffness(N)
    free = [i for i in fe.free_dofs if i % 6 in (1, 5)]  # bending in y
    w2 = scipy.linalg.eigh(Kt[np.ix_(free, free)], fe.M_consistent[np.ix_(free, free)],
                           eigvals_only=True)
    return float(np.sqrt(w2[0])) if w2[0] > 0 else -float(np.sqrt(-w2[0]))


def column_model(g: float, stiffening: bool = True) -> mbs.Model:
    beam = modal_reduction(column_fe(40), {"bend_y": 4}, mass="consistent")
    flex = flexible_body_from_beam("column", beam, stiffening=stiffening)
    m = mbs.Model("column", gravity=(0.0, 0.0, -g))
    m.add_flexible_body("column", flex, orientation=X_UP)
    m.add_body("top", mass=M_TOP, inertia=(1e-3, 1e-3, 1e-3), parent="column",
               node=flex.n_nodes - 1, orientation=X_UP.T)
    return m


def stiffness(lin) -> np.ndarray:
    """K = M_FF·(−∂q̈/∂q) of a linear model."""
    n = lin.n
    return lin.mass @ -lin.A[n:, :n]


def model_frequency(g: float) -> float:
    lin = linearize(column_model(g).compile())
    lam = np.linalg.eigvals(lin.A)
    w2 = -(lam ** 2).real  # ω² of each root; negative above buckling
    i = int(np.argmin(np.abs(lam)))
    return float(np.sign(w2[i]) * np.sqrt(abs(w2[i])))


def test_modal_stiffness_is_the_fe_geometric_stiffness_of_the_carried_weight():
    """The linearized stiffness of the modal column is K_e + Φᵀ·K_G(N)·Φ with N the weight
    beyond each element (own nodes and the top mass), the FE's own axial-force path."""
    g = 9.81
    beam = modal_reduction(column_fe(40), {"bend_y": 4}, mass="consistent")
    N = beam.axial_forces((g, 0.0, 0.0), tip_force=-M_TOP * g)  # a0 = Aᵀ(R̈ − g) = +g e_x
    expected = beam.stiffness + beam.geometric_stiffness_for_axial_force(N)
    cm = column_model(g).compile()
    K = stiffness(linearize(cm))
    scale = np.abs(expected).max()
    assert np.abs(K - expected).max() < 1e-6 * scale
    # without stiffening only K_e remains: the term is the carried and own weight, not noise
    K0 = stiffness(linearize(column_model(g, stiffening=False).compile()))
    assert np.abs(K0 - beam.stiffness).max() < 1e-6 * scale
    assert np.abs(K - K0).max() > 1e-3 * scale


@pytest.mark.parametrize("g", [0.0, 9.81, 40.0])
def test_frequency_falls_with_the_carried_weight_as_converged_fe(g):
    f_model = model_frequency(g)
    f_fe = fe_frequency(160, g)
    assert abs(f_model - f_fe) < 2e-3 * fe_frequency(160, 0.0)


def test_frequency_goes_to_zero_at_the_euler_buckling_load():
    """ω² falls with the top load P = M·g and crosses zero at the buckling load; for a column
    this light (own weight 2.5 % of the top mass) it is Euler's π²EI/(4L²) less ~0.8 % (the
    own weight's share, ~0.3·ρAL·g), and the FE buckling load agrees."""
    p_euler = np.pi ** 2 * EI / (4 * L ** 2)
    g_cr = p_euler / M_TOP
    gs = g_cr * np.array([0.0, 0.5, 0.9])
    w2 = np.array([np.sign(w) * w * w for w in (model_frequency(g) for g in gs)])
    assert np.all(np.diff(w2) < 0)
    # ω² is linear in g to within the mode's change of shape: extrapolate the zero crossing
    slope = (w2[2] - w2[1]) / (gs[2] - gs[1])
    g_zero = gs[2] - w2[2] / slope
    own = 0.3 * RHOA * L / M_TOP  # own weight lowers the critical top load by ≈ this share
    assert g_zero == pytest.approx(g_cr * (1 - own), rel=0.01)
    assert model_frequency(1.05 * g_cr) < 0  # beyond buckling: a real root pair, unstable
    fe_zero = _fe_buckling_g()
    assert g_zero == pytest.approx(fe_zero, rel=0.01)


def _fe_buckling_g() -> float:
    """The gravity [m/s²] at which the converged FE column buckles under its weights."""
    fe = column_fe(160, M_TOP)
    beyond = (np.arange(fe.n_nodes)[None, :] >= fe.element_nodes[:, 1:2])
    N_unit = -(beyond @ fe.node_masses)  # per unit g
    free = [i for i in fe.free_dofs if i % 6 in (1, 5)]
    KG = fe.geometric_stiffness(N_unit)[np.ix_(free, free)]
    lam = scipy.linalg.eigh(fe.K[np.ix_(free, free)], -KG, eigvals_only=True,
                            subset_by_index=[0, 0])
    return float(lam[0])


def test_spinning_blade_with_a_tip_mass_follows_southwell_with_the_tip_load():
    """Flap frequency of a blade on a hub spinning at Ω with a tip mass m_t: the centrifugal
    tension N(x) = Ω²·(∫_x^L ρA (r_h + ξ) dξ + m_t (r_h + L)) stiffens it; the reference is
    the converged FE eigenproblem with that preload and the tip mass as a point mass."""
    length, r_hub, m_tip, rhoa, ei = 10.0, 1.0, 30.0, 1.2, 1.4e4
    fe = beam_fe(length, EA=1e10, EIy=ei, EIz=ei, GJ=1e4, rhoA=rhoa, rhoJ=1e-3,
                 n_elements=40)
    beam = modal_reduction(fe, {"bend_z": 4}, mass="consistent")
    flex = flexible_body_from_beam("blade", beam, stiffening=True)
    omega = 4.0  # rad/s, about the first flap frequency without the tip mass
    m = mbs.Model("spinning blade")
    m.add_body("hub", mass=0.0, joint=mbs.Revolute(axis=(0, 0, 1), names=("hub",)))
    m.add_flexible_body("blade", flex, parent="hub", at=(r_hub, 0.0, 0.0))
    m.add_body("tip", mass=m_tip, inertia=(1e-4, 1e-4, 1e-4), parent="blade",
               node=flex.n_nodes - 1)
    m.prescribe("hub", Polynomial((0.0, omega)))
    md = modes(linearize(m.compile()))
    f_model = md.omega[0]

    ref = beam_fe(length, EA=1e10, EIy=ei, EIz=ei, GJ=1e4, rhoA=rhoa, rhoJ=1e-3,
                  n_elements=160, point_masses={-1: m_tip})
    x = ref.x
    beyond = (np.arange(ref.n_nodes)[None, :] >= ref.element_nodes[:, 1:2])
    own = ref.node_masses - np.r_[np.zeros(ref.n_nodes - 1), m_tip]
    N = omega ** 2 * (beyond @ (own * (r_hub + x)) + m_tip * (r_hub + length))
    Kt = ref.K + ref.geometric_stiffness(N)
    free = [i for i in ref.free_dofs if i % 6 in (2, 4)]  # flap: along the spin axis z
    w2 = scipy.linalg.eigh(Kt[np.ix_(free, free)], ref.M_consistent[np.ix_(free, free)],
                           eigvals_only=True, subset_by_index=[0, 0])
    f_ref = float(np.sqrt(w2[0]))
    assert f_model == pytest.approx(f_ref, rel=2e-3)
    # the tip's own share is large: without its load the frequency would be far lower
    K_tip = m_tip * (r_hub + length) * omega ** 2
    assert K_tip > 0.5 * float(np.sum(own * (r_hub + x))) * omega ** 2
