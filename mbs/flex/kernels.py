"""Numba kernels of a modal flexible body, and the packed layout of its inertia invariants.

The body, its equations and the node kinematics are described in :mod:`mbs.flexible`
(:mod:`mbs.flex.flexible`); the invariants are computed by :func:`mbs.flex.body.flexible_body`.

Invariants in closed form
-------------------------
With the second-moment tensor of the deformed body ``P(η) = Σ m_k u_k u_kᵀ`` and, per mode,
``T_i(η) = Σ m_k Φ_k,i u_kᵀ = P1_iᵀ + Σ_j η_j P2_ij`` (``Φ_k,i`` the column ``i`` of ``Φ_k``):

- ``S(η) = Σ m u_k = c0 + C1·η``;  ``P(η) = P0 + Σ_i η_i (P1_i + T_i)``
- ``M_RR = m·I``, ``M_Rω = −A·S̃``, ``M_Rη = A·C1``
- ``M_ωω = tr(P)·I − P + Jr`` (``Σ m ũᵀũ + Σ J``),
  ``M_ωη[:, j] = Ct[:, j] + Σ_i η_i X_ij + JPsi[:, j]``
- ``M_ηη = Me``
- ``h_R = A·(ω × (ω × S) + 2·ω × (C1·η̇))``
- ``h_ω = −ω × (P·ω) + 2·(tr(Q)·ω − Q·ω) + ω × (Jr·ω + JPsi·η̇)`` with ``Q = Σ_i η̇_i T_i``
  (``Σ m u × (ω × (ω × u)) = −ω × (P·ω)`` and ``Σ m u × (ω × v) = tr(Q)·ω − Q·ω``, ``v = Φη̇``)
- ``h_η,i = ωᵀ·T_i·ω − |ω|²·tr(T_i) + 2·ω·Σ_j η̇_j X_ji``
- gravity: ``f_R = m·g``, ``f_ω = S × (Aᵀg)``, ``f_η = C1ᵀ·Aᵀg``

Packed layout
-------------
The invariants of one body are one contiguous float64 vector
(:attr:`mbs.flexible.FlexibleBodyData.packed`), so that an engine concatenates several bodies
with one pointer array. The fields, in this order (offsets from :func:`invariant_layout`; all
sums over the nodes ``k``; C order):

==========  ================  =====================================================  =========
field       shape             meaning                                                unit
==========  ================  =====================================================  =========
mass        (1,)              ``m = Σ m_k``                                          kg
c0          (3,)              ``Σ m_k s_k``                                          kg·m
C1          (3, ne)           ``Σ m_k Φ_k``                                          kg·m/η
Ct          (3, ne)           ``Σ m_k s̃_k Φ_k`` (columns ``Σ m s × Φ_i``)            kg·m²/η
X           (3, ne, ne)       ``X[:, i, j] = Σ m_k Φ_k,i × Φ_k,j`` (``Σ m Φ̃_i Φ_j``)  kg·m²/η²
P0          (3, 3)            ``Σ m_k s_k s_kᵀ``                                     kg·m²
P1          (ne, 3, 3)        ``P1_i = Σ m_k s_k Φ_k,iᵀ``                            kg·m²/η
P2s         (6, ne, ne)       the symmetric half of ``P2[:, :, i, j] = Σ m_k Φ_k,i    kg·m²/η²
                              Φ_k,jᵀ``, ``½(P2[a, b] + P2[b, a])`` for ``ab`` = 00,
                              11, 22, 01, 02, 12 (each symmetric in ``i, j``)
Jr          (3, 3)            ``Σ J_k`` (rotary inertias)                            kg·m²
JPsi        (3, ne)           ``Σ J_k Ψ_k``                                          kg·m²/η
Me          (ne, ne)          modal mass ``Σ m_k Φ_kᵀΦ_k + Ψ_kᵀ J_k Ψ_k``            kg·m²/η²
Ke          (ne, ne)          modal stiffness                                        N·m/η²
De          (ne, ne)          modal damping                                          N·m·s/η²
Ka          (3, ne, ne)       stiffening per unit ``a0`` (``a0 = Aᵀ(R̈ − g)``)         Ke/(m/s²)
Kalpha      (3, ne, ne)       stiffening per unit ``ω̇``                              Ke·s²
Komega      (3, 3, ne, ne)    stiffening per unit ``ω_i·ω_j`` (symmetric in i, j)    Ke·s²
Kw          (15,)             weights of the 15 stiffening tensors in the force      1
                              kernel (:func:`~mbs.flex.invariants.stiffening_weights`)
==========  ================  =====================================================  =========

(``η`` carries the unit its mode shapes give it: with mass-normalized modes ``Me = I`` and η is
in √kg·m.) ``X_ij`` and ``P2_ij`` are ``X[:, i, j]`` and ``P2[:, :, i, j]``; ``X`` is stored
exactly antisymmetric in ``i, j`` (``X_ji = −X_ij``). ``P2`` itself is not stored: its
antisymmetric half in ``a, b`` is ``X``, ``½(P2[a, b] − P2[b, a]) = ½ ε_abc X[c]``. The
engine's compiled kernels hold these kernels compiled in; numba's own cache would not see a
change of this module, the engine's cache directory does (``mbs/_kernel_cache.py``).

Cost per call
-------------
The ``O(ne²)`` work of a call is a set of products of ``ne × ne`` matrices with ``η`` or ``η̇``,
each one pass over contiguous rows (the modal index contracted with the state is the last
index of every field it touches):

- the symmetric half of ``T_i[a, b] = P1_i[b, a] + Σ_j P2[a, b, i, j]·η_j``: six
  matrix–vector products with ``P2s``, the six rows ``i`` in one pass over ``j``, from which
  ``P`` and ``h_η`` follow in ``O(ne)`` each (the quadratic form ``ηᵀ·P2[a, b]·η`` and
  ``h_η,i = Σ_ab W_ab T_i[a, b]``, ``W = ωωᵀ − |ω|² I`` symmetric, see only that half), and
  ``Q`` but for its antisymmetric part, ``½ ε_abc Σ_ij η̇_i η_j X[c, i, j]``;
- ``M_ωη[a, j] = Ct[a, j] + JPsi[a, j] − Σ_i X[a, j, i]·η_i`` and the Coriolis part of ``h_η``,
  ``−2 Σ_a ω_a Σ_i X[a, j, i]·η̇_i`` (antisymmetry of ``X``): six, in one pass over ``X``,
  which also gives the ``Σ_ij η̇_i η_j X[c, i, j]`` of ``Q``;
- ``K_e·η``, ``D_e·η̇``: two; ``K_g·η = Σ_t Kw[t]·c_t·(K_t·η)``: one per stiffening tensor of
  non-zero weight (three for a straight beam along body ``x``, of the 15).

That is ``(6 + 6 + 2)·ne²`` multiply–adds over ``(6 + 3 + 2)·ne²`` stored numbers, and
``ne²`` more per stiffening tensor of non-zero weight: about ``(14 + 3)·ne²`` for a beam.
(With the full ``P2``, nine products, and two passes over ``X``, a call took 3.1 µs at 32
modes against 2.1 µs.) These kernels are compiled with reassociation allowed
(``fastmath={"reassoc", "contract"}``, no assumption on NaN or infinity), so that the compiler
vectorizes the products; their results differ from the sums in sequential order by round-off.

Kernels
-------
All are numba functions of arrays; ``inv`` is the packed vector, ``ne`` the number of modes,
``A`` (3, 3) body → world, ``omega`` (3,) body axes. Outputs are preallocated by the caller;
``flexible_*`` kernels overwrite theirs, ``add_*`` kernels add into a generalized force ``f`` of
size ``6 + ne`` (rows ``[Ṙ; ω; η̇]``). The ones on the engine's hot path
(:func:`flexible_body_terms`, :func:`add_gravity_force`, :func:`add_elastic_force`,
:func:`add_stiffening_force`) allocate nothing (``mbs.base.jit.hot``): they take a scratch vector
``work`` of at least :data:`WORK_SIZE` entries.

- :func:`flexible_body_terms` — ``M_b`` and ``h_b`` in one pass; :func:`add_modal_mass` — its
  constant block ``Me`` into an engine's M;
  :func:`flexible_mass_matrix`, :func:`flexible_quadratic_velocity` — one of them.
- :func:`add_gravity_force` — ``Σ L_kᵀ m_k g``; :func:`add_elastic_force` — ``−K_e η − D_e η̇``;
  :func:`add_applied_forces` — these two and :func:`add_stiffening_force` in one call.
- :func:`stiffening_matrix` — ``K_g(a0, ω̇, ω)``; :func:`add_stiffening_force` — ``−K_g η``;
  :func:`stiffening_coupling` — the acceleration part of ``K_g η`` as a matrix on ``[R̈; ω̇]``.
- :func:`node_point` — position, velocity, ``L_k``, ``G_k``, ``L̇_k w``, elastic rotation
  ``Ψ_k η`` and angular velocity ``ω_k`` of node ``k`` (for joints on a flexible parent and force
  elements at nodes); :func:`add_node_force` — ``L_kᵀ F + G_kᵀ T``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit
from numpy.typing import NDArray

from ..base.jit import REASSOCIATE, dot, hot
from ..base.views import flat_view

__all__ = [
    "INVARIANT_FIELDS",
    "WORK_SIZE",
    "Invariants",
    "add_applied_forces",
    "add_elastic_force",
    "add_gravity_force",
    "add_modal_mass",
    "add_node_force",
    "add_stiffening_force",
    "flexible_body_terms",
    "flexible_mass_matrix",
    "flexible_quadratic_velocity",
    "invariant_layout",
    "node_point",
    "stiffening_coupling",
    "stiffening_matrix",
    "unpack_invariants",
]

#: Names of the packed invariant fields, in storage order (see the module docstring).
INVARIANT_FIELDS = ("mass", "c0", "C1", "Ct", "X", "P0", "P1", "P2s", "Jr", "JPsi", "Me", "Ke",
                    "De", "Ka", "Kalpha", "Komega", "Kw")


def _field_shapes(ne: int) -> tuple[tuple[int, ...], ...]:
    return ((1,), (3,), (3, ne), (3, ne), (3, ne, ne), (3, 3), (ne, 3, 3), (6, ne, ne),
            (3, 3), (3, ne), (ne, ne), (ne, ne), (ne, ne), (3, ne, ne), (3, ne, ne),
            (3, 3, ne, ne), (15,))


#: Entries of the scratch vector ``work`` the hot-path kernels need.
WORK_SIZE = 48

@hot(inline="always")
def _offsets(ne):
    """Start offsets of the 17 packed fields and the total size (an 18-tuple)."""
    n2 = ne * ne
    o2 = 4
    o3 = o2 + 3 * ne
    o4 = o3 + 3 * ne
    o5 = o4 + 3 * n2
    o6 = o5 + 9
    o7 = o6 + 9 * ne
    o8 = o7 + 6 * n2
    o9 = o8 + 9
    o10 = o9 + 3 * ne
    o11 = o10 + n2
    o12 = o11 + n2
    o13 = o12 + n2
    o14 = o13 + 3 * n2
    o15 = o14 + 3 * n2
    o16 = o15 + 9 * n2
    return (0, 1, o2, o3, o4, o5, o6, o7, o8, o9, o10, o11, o12, o13, o14, o15, o16, o16 + 15)


def invariant_layout(ne: int) -> dict[str, tuple[int, tuple[int, ...]]]:
    """``{field: (offset, shape)}`` of the packed invariants of a body with ``ne`` modes, and
    ``"size"``: ``(total size, ())``."""
    off = _offsets(int(ne))
    layout = {name: (int(off[i]), shape)
              for i, (name, shape) in enumerate(zip(INVARIANT_FIELDS, _field_shapes(ne),
                                                    strict=True))}
    layout["size"] = (int(off[17]), ())
    return layout


class Invariants(NamedTuple):
    """Views of the packed invariants, one per field (shapes and meaning: module docstring)."""

    mass: NDArray
    c0: NDArray
    C1: NDArray
    Ct: NDArray
    X: NDArray
    P0: NDArray
    P1: NDArray
    P2s: NDArray
    Jr: NDArray
    JPsi: NDArray
    Me: NDArray
    Ke: NDArray
    De: NDArray
    Ka: NDArray
    Kalpha: NDArray
    Komega: NDArray
    Kw: NDArray


def unpack_invariants(packed: NDArray, ne: int) -> Invariants:
    """Named views (no copies) of a packed invariant vector for ``ne`` modes."""
    layout = invariant_layout(ne)
    if packed.shape != (layout["size"][0],):
        raise ValueError(f"packed invariants for ne = {ne} must have shape "
                         f"({layout['size'][0]},), got {packed.shape}")
    return Invariants(*(packed[o:o + int(np.prod(s))].reshape(s)
                        for o, s in (layout[n] for n in INVARIANT_FIELDS)))


# --------------------------------------------------------------------------------------------
# Numba kernels
# --------------------------------------------------------------------------------------------
@hot(inline="always")
def _views(inv, ne):
    o = _offsets(ne)
    c0 = inv[o[1]:o[1] + 3]
    C1 = flat_view(inv, o[2], (3, ne))
    Ct = flat_view(inv, o[3], (3, ne))
    X = flat_view(inv, o[4], (3, ne, ne))
    P0 = flat_view(inv, o[5], (3, 3))
    P1 = flat_view(inv, o[6], (ne, 3, 3))
    P2s = flat_view(inv, o[7], (6, ne, ne))
    Jr = flat_view(inv, o[8], (3, 3))
    JPsi = flat_view(inv, o[9], (3, ne))
    Me = flat_view(inv, o[10], (ne, ne))
    return inv[0], c0, C1, Ct, X, P0, P1, P2s, Jr, JPsi, Me


@hot(inline="always")
def _cross_into(a, b, out):
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@hot(fastmath=REASSOCIATE)
def flexible_body_terms(inv, ne, A, omega, eta, etad, Mb, hb, work, want_mass=True,
                        want_h=True, want_modal=True):
    """``M_b(η)`` into ``Mb`` ((6+ne)²) and ``h_b(w, η)`` into ``hb`` (6+ne) from the packed
    invariants (:mod:`mbs.flex.flexible`, closed forms in the module docstring); ``O(ne²)`` per
    call: 15 matrix–vector products ("Cost per call" in the module docstring).

    Rows and columns ``[Ṙ (world); ω (body axes); η̇]``. ``want_mass`` / ``want_h`` skip the
    writing of either output (the skipped one is left untouched); ``want_modal`` False leaves
    out the constant block ``M_ηη = Me`` of ``Mb`` (an engine that adds it itself,
    :func:`add_modal_mass`). ``work``: scratch of
    :data:`WORK_SIZE` entries.
    """
    mass, c0, C1, Ct, X, P0, P1, P2s, Jr, JPsi, Me = _views(inv, ne)
    # S = c0 + C1·η;  T_i = P1_iᵀ + Σ_j η_j P2_ij;  P = P0 + Σ_i η_i (P1_i + T_i);  Q = Σ η̇_i T_i
    S = work[0:3]
    P = flat_view(work, 3, (3, 3))
    Q = flat_view(work, 12, (3, 3))
    W = flat_view(work, 21, (3, 3))  # ωωᵀ − |ω|² I: h_η,i = ωᵀ T_i ω − |ω|² tr T_i + …
    Ti = flat_view(work, 30, (3, 3))  # Σ_j P2s[ab, i, j]·η_j, the symmetric half of Σ_j P2_ij η_j
    v = work[39:42]  # C1·η̇
    t1 = work[42:45]
    t2 = work[45:48]
    y = work[30:33]  # in the place of Ti, free after the pass over P2s
    d = work[33:36]  # d_c = Σ_ij η̇_i η_j X[c, i, j], in the place of Ti too
    om2 = omega[0] * omega[0] + omega[1] * omega[1] + omega[2] * omega[2]
    for a in range(3):
        S[a] = c0[a] + dot(C1[a], eta, ne)
        for b in range(3):
            W[a, b] = omega[a] * omega[b] - (om2 if a == b else 0.0)
    for a in range(3):
        for b in range(3):
            P[a, b] = P0[a, b]
            Q[a, b] = 0.0
    for i in range(ne):
        # the symmetric part of Σ_j P2[a, b, i, j]·η_j: Σ_j P2s[ab, i, j]·η_j, six rows i in
        # one pass over j (its antisymmetric part, from X, enters Q only: after the pass over X)
        r00, r11, r22 = P2s[0, i], P2s[1, i], P2s[2, i]
        r01, r02, r12 = P2s[3, i], P2s[4, i], P2s[5, i]
        s00 = s11 = s22 = s01 = s02 = s12 = 0.0
        for j in range(ne):
            e = eta[j]
            s00 += r00[j] * e
            s11 += r11[j] * e
            s22 += r22[j] * e
            s01 += r01[j] * e
            s02 += r02[j] * e
            s12 += r12[j] * e
        Ti[0, 0], Ti[0, 1], Ti[0, 2] = s00, s01, s02
        Ti[1, 0], Ti[1, 1], Ti[1, 2] = s01, s11, s12
        Ti[2, 0], Ti[2, 1], Ti[2, 2] = s02, s12, s22
        acc = 0.0
        for a in range(3):
            for b in range(3):
                t = P1[i, b, a] + Ti[a, b]
                P[a, b] += eta[i] * (P1[i, a, b] + t)
                Q[a, b] += etad[i] * t
                acc += W[a, b] * t
        if want_h:
            hb[6 + i] = acc
    for a in range(3):  # P is symmetric: make it exactly so (Mb symmetric to the last bit)
        for b in range(a + 1, 3):
            pab = 0.5 * (P[a, b] + P[b, a])
            P[a, b] = pab
            P[b, a] = pab
    if want_mass:
        trP = P[0, 0] + P[1, 1] + P[2, 2]
        for a in range(3):
            for b in range(3):
                Mb[a, b] = mass if a == b else 0.0
            # −A·S̃: (A S̃)[a, b] = Σ_c A[a, c] S̃[c, b]
            as0 = A[a, 1] * S[2] - A[a, 2] * S[1]      # column 0 of S̃ is (0, S2, −S1)
            as1 = -A[a, 0] * S[2] + A[a, 2] * S[0]     # column 1: (−S2, 0, S0)
            as2 = A[a, 0] * S[1] - A[a, 1] * S[0]      # column 2: (S1, −S0, 0)
            Mb[a, 3] = -as0
            Mb[a, 4] = -as1
            Mb[a, 5] = -as2
            Mb[3, a] = -as0
            Mb[4, a] = -as1
            Mb[5, a] = -as2
            for b in range(3):
                Mb[3 + a, 3 + b] = (trP if a == b else 0.0) - P[a, b] + Jr[a, b]
            for j in range(ne):
                acc = A[a, 0] * C1[0, j] + A[a, 1] * C1[1, j] + A[a, 2] * C1[2, j]
                Mb[a, 6 + j] = acc
                Mb[6 + j, a] = acc
        if want_modal:
            for i in range(ne):
                for j in range(ne):
                    Mb[6 + i, 6 + j] = Me[i, j]
    # one pass over X for M_ωη[a, j] = Ct + JPsi + Σ_i η_i X_ij[a] = Ct + JPsi − Σ_i X[a, j, i] η_i
    # and h_η,j += 2 ω·Σ_i η̇_i X_ij = −2 Σ_a ω_a Σ_i X[a, j, i] η̇_i
    for a in range(3):
        d[a] = 0.0
    for a in range(3):
        for j in range(ne):
            row = X[a, j]
            xe = 0.0
            xd = 0.0
            for i in range(ne):
                xe += row[i] * eta[i]
                xd += row[i] * etad[i]
            if want_mass:
                acc = Ct[a, j] + JPsi[a, j] - xe
                Mb[3 + a, 6 + j] = acc
                Mb[6 + j, 3 + a] = acc
            if want_h:
                hb[6 + j] -= 2.0 * omega[a] * xd
                d[a] += etad[j] * xe
    if want_h:
        # Q's part from the antisymmetric half of P2, ½(P2[a, b] − P2[b, a]) = ½ ε_abc X[c]:
        # Σ_ij η̇_i η_j ½ ε_abc X[c, i, j] = ½ ε_abc d_c
        Q[1, 2] += 0.5 * d[0]
        Q[2, 1] -= 0.5 * d[0]
        Q[2, 0] += 0.5 * d[1]
        Q[0, 2] -= 0.5 * d[1]
        Q[0, 1] += 0.5 * d[2]
        Q[1, 0] -= 0.5 * d[2]
        for a in range(3):
            v[a] = dot(C1[a], etad, ne)
        _cross_into(omega, S, t1)
        _cross_into(omega, t1, t2)            # ω × (ω × S)
        _cross_into(omega, v, t1)             # ω × (C1 η̇)
        for a in range(3):
            t2[a] += 2.0 * t1[a]
        for a in range(3):
            hb[a] = A[a, 0] * t2[0] + A[a, 1] * t2[1] + A[a, 2] * t2[2]
        # h_ω = −ω × (Pω) + 2 (tr Q ω − Q ω) + ω × (Jr ω + JPsi η̇)
        for a in range(3):
            acc = dot(JPsi[a], etad, ne)
            for b in range(3):
                acc += (Jr[a, b] - P[a, b]) * omega[b]
            y[a] = acc
        _cross_into(omega, y, t1)
        trQ = Q[0, 0] + Q[1, 1] + Q[2, 2]
        for a in range(3):
            qw = Q[a, 0] * omega[0] + Q[a, 1] * omega[1] + Q[a, 2] * omega[2]
            hb[3 + a] = t1[a] + 2.0 * (trQ * omega[a] - qw)


@hot(fastmath=REASSOCIATE)
def add_modal_mass(inv, ne, M, ev):
    """Add the modal mass ``Me`` (the constant block ``M_ηη`` of ``M_b``) into
    ``M[ev:ev+ne, ev:ev+ne]`` (C-contiguous rows: contiguous reads and writes)."""
    Me = flat_view(inv, _offsets(ne)[10], (ne, ne))
    for i in range(ne):
        row = M[ev + i]
        for j in range(ne):
            row[ev + j] += Me[i, j]


@njit(cache=True)
def flexible_mass_matrix(inv, ne, A, eta, Mb):
    """``M_b(η) = Σ m_k L_kᵀL_k + G_kᵀJ_kG_k`` into ``Mb`` ((6+ne) × (6+ne)),
    :mod:`mbs.flex.flexible`."""
    zero = np.zeros(3)
    flexible_body_terms(inv, ne, A, zero, eta, np.zeros(ne), Mb, np.empty(6 + ne),
                        np.empty(WORK_SIZE), True, False)


@njit(cache=True)
def flexible_quadratic_velocity(inv, ne, A, omega, eta, etad, hb):
    """``h_b = Σ m_k L_kᵀ(L̇_k w) + [0; Σ ω × (J_k ω_k); 0]`` into ``hb`` (6+ne),
    :mod:`mbs.flex.flexible`."""
    flexible_body_terms(inv, ne, A, omega, eta, etad, np.empty((0, 0)), hb, np.empty(WORK_SIZE),
                        False, True)


@hot(inline="always")
def _gravity_force(inv, ne, A, eta, g, f, work):
    """Add gravity's generalized force ``Σ_k L_kᵀ m_k g`` (world ``g`` [m/s²]) into ``f``:
    ``[m g; S(η) × (Aᵀg); C1ᵀ Aᵀg]`` with ``S(η) = c0 + C1 η`` (``work``: scratch)."""
    mass, c0, C1, Ct, X, P0, P1, P2s, Jr, JPsi, Me = _views(inv, ne)
    gb = work[0:3]
    S = work[3:6]
    t = work[6:9]
    for a in range(3):
        gb[a] = A[0, a] * g[0] + A[1, a] * g[1] + A[2, a] * g[2]
        acc = c0[a]
        for i in range(ne):
            acc += C1[a, i] * eta[i]
        S[a] = acc
    _cross_into(S, gb, t)
    for a in range(3):
        f[a] += mass * g[a]
        f[3 + a] += t[a]
    for i in range(ne):
        f[6 + i] += C1[0, i] * gb[0] + C1[1, i] * gb[1] + C1[2, i] * gb[2]


@hot()
def add_gravity_force(inv, ne, A, eta, g, f, work):
    """Add gravity's generalized force into ``f`` (:func:`_gravity_force`)."""
    _gravity_force(inv, ne, A, eta, g, f, work)


@hot(inline="always")
def _elastic_force(inv, ne, eta, etad, f):
    """Add the elastic and damping force ``−K_e η − D_e η̇`` into the modal rows ``f[6:]``."""
    o = _offsets(ne)
    K = flat_view(inv, o[11], (ne, ne))
    D = flat_view(inv, o[12], (ne, ne))
    for i in range(ne):
        f[6 + i] -= dot(K[i], eta, ne) + dot(D[i], etad, ne)


@hot(fastmath=REASSOCIATE)
def add_elastic_force(inv, ne, eta, etad, f):
    """Add ``−K_e η − D_e η̇`` into ``f[6:]`` (:func:`_elastic_force`)."""
    _elastic_force(inv, ne, eta, etad, f)


@hot(inline="always")
def _stiffening_views(inv, ne):
    o = _offsets(ne)
    Ka = flat_view(inv, o[13], (3, ne, ne))
    Kal = flat_view(inv, o[14], (3, ne, ne))
    Kom = flat_view(inv, o[15], (3, 3, ne, ne))
    return Ka, Kal, Kom


@njit(cache=True)
def stiffening_matrix(inv, ne, a0, alpha, omega, Kg):
    """``K_g = Σ_i a0_i Ka[i] + Σ_i ω̇_i Kalpha[i] + Σ_ij ω_i ω_j Komega[i, j]`` into ``Kg``
    (ne × ne), with ``a0 = Aᵀ(R̈ − g)``, ``alpha = ω̇``, ``omega = ω`` (body axes);
    :mod:`mbs.flex.flexible`, "Geometric stiffening"."""
    Ka, Kal, Kom = _stiffening_views(inv, ne)
    for p in range(ne):
        for q in range(ne):
            acc = 0.0
            for i in range(3):
                acc += a0[i] * Ka[i, p, q] + alpha[i] * Kal[i, p, q]
                for j in range(3):
                    acc += omega[i] * omega[j] * Kom[i, j, p, q]
            Kg[p, q] = acc


@hot(inline="always")
def _stiffening_force(inv, ne, a0, alpha, omega, eta, f, work):
    """Add the geometric-stiffening force ``−K_g(a0, ω̇, ω)·η`` into the modal rows ``f[6:]``
    (arguments as :func:`stiffening_matrix`; ``work``: scratch).

    ``K_g·η = Σ_t c_t·(K_t·η)`` over the 15 tensors ``K_t`` (``Ka[i]``, ``Kalpha[i]``,
    ``Komega[i, j]``, stored one after the other) with ``c_t = Kw[t]·(a0_i, ω̇_i, ω_i ω_j)``: a
    tensor of weight 0 (identically zero, or the transposed twin of a symmetric pair) costs
    nothing ("Cost per call" in the module docstring).
    """
    o = _offsets(ne)
    K = flat_view(inv, o[13], (15, ne, ne))
    w = inv[o[16]:o[16] + 15]
    c = work[0:15]
    for i in range(3):
        c[i] = w[i] * a0[i]
        c[3 + i] = w[3 + i] * alpha[i]
        for j in range(3):
            c[6 + 3 * i + j] = w[6 + 3 * i + j] * (omega[i] * omega[j])
    for t in range(15):
        ct = c[t]
        if ct == 0.0:
            continue
        for p in range(ne):
            f[6 + p] -= ct * dot(K[t, p], eta, ne)


@hot(fastmath=REASSOCIATE)
def add_stiffening_force(inv, ne, a0, alpha, omega, eta, f, work):
    """Add ``−K_g(a0, ω̇, ω)·η`` into ``f[6:]`` (:func:`_stiffening_force`)."""
    _stiffening_force(inv, ne, a0, alpha, omega, eta, f, work)


@hot(fastmath=REASSOCIATE)
def add_applied_forces(inv, ne, A, g, a0, alpha, omega, eta, etad, f, work):
    """Gravity, the elastic and damping force and the geometric stiffening into ``f`` in one
    call (:func:`add_gravity_force`, :func:`add_elastic_force`, :func:`add_stiffening_force`
    with the same arguments): the engine's per-body call, three calls' worth of arguments
    handed over once."""
    _gravity_force(inv, ne, A, eta, g, f, work)
    _elastic_force(inv, ne, eta, etad, f)
    _stiffening_force(inv, ne, a0, alpha, omega, eta, f, work)


@njit(cache=True)
def stiffening_coupling(inv, ne, A, eta, Cg):
    """The acceleration part of ``K_g·η`` as a matrix ``Cg`` (ne × 6) on ``[R̈ (world); ω̇]``:
    ``K_g(Aᵀ(R̈ − g), ω̇, ω)·η = K_g(−Aᵀg, 0, ω)·η + Cg·[R̈; ω̇]``, i.e.
    ``Cg[:, c] = Σ_i A[c, i]·Ka[i]·η`` and ``Cg[:, 3+i] = Kalpha[i]·η``."""
    Ka, Kal, Kom = _stiffening_views(inv, ne)
    kae = np.empty(3)
    for p in range(ne):
        for i in range(3):
            acc_a = 0.0
            acc_al = 0.0
            for q in range(ne):
                acc_a += Ka[i, p, q] * eta[q]
                acc_al += Kal[i, p, q] * eta[q]
            kae[i] = acc_a
            Cg[p, 3 + i] = acc_al
        for c in range(3):
            Cg[p, c] = A[c, 0] * kae[0] + A[c, 1] * kae[1] + A[c, 2] * kae[2]


@njit(cache=True)
def node_point(positions, phi, psi, k, R, A, Rdot, omega, eta, etad, pos, vel, L, G, acc_vp,
               theta, omega_k):
    """Kinematics of node ``k`` of a flexible body (:mod:`mbs.flex.flexible`, "Kinematics of a
    node").

    Inputs: the nodal arrays ``positions`` (N, 3), ``phi``, ``psi`` (N, 3, ne); the body state
    ``R``, ``A``, ``Rdot`` (world), ``omega`` (body axes), ``eta``, ``etad``. Writes
    ``pos = R + A·u_k``, ``vel = L_k·w``, ``L = L_k = [I, −A·ũ_k, A·Φ_k]`` (3 × (6+ne)),
    ``G = G_k = [0, I, Ψ_k]``, ``acc_vp = L̇_k·w = A·(ω × (ω × u_k) + 2·ω × (Φ_k·η̇))``,
    ``theta = Ψ_k·η`` (the node frame is ``A·(I + θ̃)`` to first order) and
    ``omega_k = ω + Ψ_k·η̇`` (body axes; ``Ġ_k = 0``). Cost independent of N.

    Returns False (writing nothing) when ``k`` is not in ``0..N−1``.
    """
    n = positions.shape[0]
    ne = eta.size
    if k < 0 or k >= n:
        return False
    u = np.empty(3)
    fe = np.empty(3)   # Φ_k η̇
    for a in range(3):
        ua = positions[k, a]
        va = 0.0
        th = 0.0
        wa = omega[a]
        for i in range(ne):
            ua += phi[k, a, i] * eta[i]
            va += phi[k, a, i] * etad[i]
            th += psi[k, a, i] * eta[i]
            wa += psi[k, a, i] * etad[i]
        u[a] = ua
        fe[a] = va
        theta[a] = th
        omega_k[a] = wa
    t1 = np.empty(3)
    t2 = np.empty(3)
    _cross_into(omega, u, t1)       # ω × u
    for a in range(3):
        t2[a] = t1[a] + fe[a]       # body-axes velocity relative to R
    for a in range(3):
        pos[a] = R[a] + A[a, 0] * u[0] + A[a, 1] * u[1] + A[a, 2] * u[2]
        vel[a] = Rdot[a] + A[a, 0] * t2[0] + A[a, 1] * t2[1] + A[a, 2] * t2[2]
    _cross_into(omega, t1, t2)      # ω × (ω × u)
    _cross_into(omega, fe, t1)      # ω × Φη̇
    for a in range(3):
        t2[a] += 2.0 * t1[a]
    for a in range(3):
        acc_vp[a] = A[a, 0] * t2[0] + A[a, 1] * t2[1] + A[a, 2] * t2[2]
    for r in range(3):
        for c in range(6 + ne):
            L[r, c] = 0.0
            G[r, c] = 0.0
        L[r, r] = 1.0
        G[r, 3 + r] = 1.0
        # −A ũ: (A ũ)[r, b] = Σ_c A[r, c] ũ[c, b]
        L[r, 3] = -(A[r, 1] * u[2] - A[r, 2] * u[1])
        L[r, 4] = -(-A[r, 0] * u[2] + A[r, 2] * u[0])
        L[r, 5] = -(A[r, 0] * u[1] - A[r, 1] * u[0])
        for i in range(ne):
            L[r, 6 + i] = A[r, 0] * phi[k, 0, i] + A[r, 1] * phi[k, 1, i] + A[r, 2] * phi[k, 2, i]
            G[r, 6 + i] = psi[k, r, i]
    return True


@njit(cache=True)
def add_node_force(positions, phi, psi, k, A, eta, F, T, f):
    """Add ``L_kᵀ·F + G_kᵀ·T`` into ``f`` (6+ne) for a force ``F`` (world) and torque ``T``
    (body axes) at node ``k``: ``[F; u_k × (AᵀF) + T; Φ_kᵀAᵀF + Ψ_kᵀT]``.

    Returns False (adding nothing) when ``k`` is not in ``0..N−1``.
    """
    n = positions.shape[0]
    ne = eta.size
    if k < 0 or k >= n:
        return False
    u = np.empty(3)
    Fb = np.empty(3)
    for a in range(3):
        ua = positions[k, a]
        for i in range(ne):
            ua += phi[k, a, i] * eta[i]
        u[a] = ua
        Fb[a] = A[0, a] * F[0] + A[1, a] * F[1] + A[2, a] * F[2]
    t = np.empty(3)
    _cross_into(u, Fb, t)
    for a in range(3):
        f[a] += F[a]
        f[3 + a] += t[a] + T[a]
    for i in range(ne):
        acc = 0.0
        for a in range(3):
            acc += phi[k, a, i] * Fb[a] + psi[k, a, i] * T[a]
        f[6 + i] += acc
    return True
