"""Straight 3-D beam finite elements and modal reduction to a lumped-node flexible body.

A beam lies along the body ``x`` axis, node 0 at the body origin. Each node carries six degrees
of freedom, in this order::

    0 ux   1 uy   2 uz   3 θx   4 θy   5 θz        (translations [m], small rotations [rad])

and each two-node element twelve (node 1, then node 2). The element decouples into four
families, which also name the modes:

=========  ==========================  ===============  ===============================
family     motion                      element DOFs     stiffness / inertia per length
=========  ==========================  ===============  ===============================
axial      ux                          ux               EA [N], ρA [kg/m]
bend_y     displacement along y        uy, θz = v'      EIz [N·m²], ρA, ρIz [kg·m]
bend_z     displacement along z        uz, θy = −w'     EIy [N·m²], ρA, ρIy [kg·m]
torsion    rotation about x            θx               GJ [N·m²], ρJ [kg·m]
=========  ==========================  ===============  ===============================

``EIy`` is the bending stiffness about the body ``y`` axis, so it governs displacements along
``z`` (family ``bend_z``), and ``EIz`` governs displacements along ``y`` (``bend_y``).

Bending uses the two-node element with interdependent interpolation of Friedman & Kosmatka
(1993): cubic displacement, quadratic rotation, constant shear strain, with the shear parameter
``Φ = 12 EI / (κGA l²)``. With no shear stiffness given ``Φ = 0`` and the element is the
Euler–Bernoulli (Hermite) element of Przemieniecki, *Theory of Matrix Structural Analysis* (1968),
with its consistent mass and its geometric ("stability") matrix for an axial force.

The flexible body downstream is described by lumped nodes (a point mass ``m_k`` with a 3×3 rotary
inertia ``J_k`` at each node, translational shape ``Φ_k`` and rotational shape ``Ψ_k``).
:func:`modal_reduction` solves ``K v = ω² M v`` with the lumped mass (default; then the nodal
description's modal mass is exactly the identity and its frequencies are the body's) or with the
consistent mass, and returns a :class:`ModalBeam`.

Geometric stiffening: for an element ``e`` carrying the axial force ``N_e`` (tension positive),
the reduced geometric stiffness is ``K_g = Σ_e N_e · ModalBeam.geometric_stiffness[e]``. The
force ``N_e`` follows from the inertial load of the lumped nodes beyond the element,
``N_e = −Σ_{j beyond e} m_j · a_j,x + F_tip`` (see :meth:`ModalBeam.axial_forces`).

The model is built in four modules, re-exported here: :mod:`mbs.flex.section` (tube section
properties), :mod:`mbs.flex.beam` (element matrices and assembly, :func:`beam_fe`),
:mod:`mbs.flex.sections` (beams from station tables with structural twist, offsets and
adjustment factors: :class:`SectionTable`, :func:`beam_fe_from_sections`) and
:mod:`mbs.flex.modal` (:func:`modal_reduction`, :class:`ModalBeam`, :func:`beam_modes`).
"""

from __future__ import annotations

from .beam import BOUNDARY_CONDITIONS, MODE_FAMILIES, BeamFE, beam_fe
from .modal import MASS_MODELS, ModalBeam, beam_modes, modal_reduction
from .section import TubeSection, tube_section
from .sections import SectionTable, beam_fe_from_sections

__all__ = [
    "BOUNDARY_CONDITIONS",
    "MASS_MODELS",
    "MODE_FAMILIES",
    "BeamFE",
    "ModalBeam",
    "SectionTable",
    "TubeSection",
    "beam_fe",
    "beam_fe_from_sections",
    "beam_modes",
    "modal_reduction",
    "tube_section",
]
