"""Modal flexible bodies: inertia invariants, numba body-term kernels, geometric stiffening.

A flexible body is described by lumped nodes (FLEXIBLE_BODY.md): node ``k`` is a point mass
``m_k`` with rotary inertia ``J_k`` (body axes) at the undeformed position ``s_k``; its elastic
displacement is ``Φ_k·η`` and its small elastic rotation ``Ψ_k·η`` for the modal coordinates
``η`` (size ``ne``). With the body velocity ``w = [Ṙ (world); ω (body axes); η̇]`` and the node
kinematics

- ``u_k = s_k + Φ_k·η``, ``ṙ_k = L_k·w``, ``L_k = [I, −A·ũ_k, A·Φ_k]``,
- ``L̇_k·w = A·(ω × (ω × u_k) + 2·ω × (Φ_k·η̇))``, ``ω_k = G_k·w = ω + Ψ_k·η̇``, ``G_k = [0, I, Ψ_k]``,

the body's equations are ``M_b(η)·ẇ + h_b(w, η) = f_b`` with (FLEXIBLE_BODY.md)

- ``M_b = Σ_k m_k·L_kᵀ·L_k + G_kᵀ·J_k·G_k``,
- ``h_b = Σ_k m_k·L_kᵀ·(L̇_k·w) + [0; Σ_k ω × (J_k·ω_k); 0]`` (rotary term in the rotation rows
  only: the Boltzmann–Hamel form that conserves angular momentum),
- ``f_b = Σ_k L_kᵀ·F_k + G_kᵀ·T_k + [0; 0; −K_e·η − D_e·η̇ − K_g·η]``, gravity ``F_k = m_k·g``.

Every sum is a polynomial of degree ≤ 2 in ``η`` and linear in ``η̇`` whose coefficients are
sums over the nodes — the inertia shape integrals of the floating frame of reference formulation
(Shabana, *Dynamics of Multibody Systems*, ch. 5; the SID data of SIMPACK and welib's YAMS).
They are computed once by :func:`flexible_body`; the kernels then cost ``O(ne²)`` per call,
independent of the number of nodes.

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
The invariants of one body are one contiguous float64 vector (:attr:`FlexibleBodyData.packed`),
so that an engine concatenates several bodies with one pointer array. The fields, in this order
(offsets from :func:`invariant_layout`; all sums over the nodes ``k``; C order):

==========  ================  =====================================================  =========
field       shape             meaning                                                unit
==========  ================  =====================================================  =========
mass        (1,)              ``m = Σ m_k``                                          kg
c0          (3,)              ``Σ m_k s_k``                                          kg·m
C1          (3, ne)           ``Σ m_k Φ_k``                                          kg·m/η
Ct          (3, ne)           ``Σ m_k s̃_k Φ_k`` (columns ``Σ m s × Φ_i``)            kg·m²/η
X           (ne, ne, 3)       ``X_ij = Σ m_k Φ_k,i × Φ_k,j`` (``Σ m Φ̃_i Φ_j``)       kg·m²/η²
P0          (3, 3)            ``Σ m_k s_k s_kᵀ``                                     kg·m²
P1          (ne, 3, 3)        ``P1_i = Σ m_k s_k Φ_k,iᵀ``                            kg·m²/η
P2          (ne, ne, 3, 3)    ``P2_ij = Σ m_k Φ_k,i Φ_k,jᵀ``                         kg·m²/η²
Jr          (3, 3)            ``Σ J_k`` (rotary inertias)                            kg·m²
JPsi        (3, ne)           ``Σ J_k Ψ_k``                                          kg·m²/η
Me          (ne, ne)          modal mass ``Σ m_k Φ_kᵀΦ_k + Ψ_kᵀ J_k Ψ_k``            kg·m²/η²
Ke          (ne, ne)          modal stiffness                                        N·m/η²
De          (ne, ne)          modal damping                                          N·m·s/η²
Ka          (3, ne, ne)       stiffening per unit ``a0`` (``a0 = Aᵀ(R̈ − g)``)         Ke/(m/s²)
Kalpha      (3, ne, ne)       stiffening per unit ``ω̇``                              Ke·s²
Komega      (3, 3, ne, ne)    stiffening per unit ``ω_i·ω_j`` (symmetric in i, j)    Ke·s²
==========  ================  =====================================================  =========

(``η`` carries the unit its mode shapes give it: with mass-normalized modes ``Me = I`` and η is
in √kg·m.)

Kernels
-------
All are numba functions of arrays; ``inv`` is the packed vector, ``ne`` the number of modes,
``A`` (3, 3) body → world, ``omega`` (3,) body axes. Outputs are preallocated by the caller;
``flexible_*`` kernels overwrite theirs, ``add_*`` kernels add into a generalized force ``f`` of
size ``6 + ne`` (rows ``[Ṙ; ω; η̇]``). The ones on the engine's hot path
(:func:`flexible_body_terms`, :func:`add_gravity_force`, :func:`add_elastic_force`,
:func:`add_stiffening_force`) allocate nothing (``mbs.jit.hot``): they take a scratch vector
``work`` of at least :data:`WORK_SIZE` entries.

- :func:`flexible_body_terms` — ``M_b`` and ``h_b`` in one pass;
  :func:`flexible_mass_matrix`, :func:`flexible_quadratic_velocity` — one of them.
- :func:`add_gravity_force` — ``Σ L_kᵀ m_k g``; :func:`add_elastic_force` — ``−K_e η − D_e η̇``.
- :func:`stiffening_matrix` — ``K_g(a0, ω̇, ω)``; :func:`add_stiffening_force` — ``−K_g η``;
  :func:`stiffening_coupling` — the acceleration part of ``K_g η`` as a matrix on ``[R̈; ω̇]``.
- :func:`node_point` — position, velocity, ``L_k``, ``G_k``, ``L̇_k w``, elastic rotation
  ``Ψ_k η`` and angular velocity ``ω_k`` of node ``k`` (for joints on a flexible parent and force
  elements at nodes); :func:`add_node_force` — ``L_kᵀ F + G_kᵀ T``.

Geometric stiffening and accelerations
--------------------------------------
``K_g = Σ_i a0_i Ka[i] + Σ_i ω̇_i Kalpha[i] + Σ_ij ω_i ω_j Komega[i, j]`` with
``a0 = Aᵀ(R̈ − g)`` (FLEXIBLE_BODY.md, last section) depends on the frame's accelerations, which
in an engine are ``[R̈; ω̇] = J_b·q̈ + γ_b``. Recommended engine choice: evaluate ``K_g`` with the
part that is known before the solve exactly — gravity ``−Aᵀg``, the centrifugal ``ω ωᵀ`` part,
and the velocity-product accelerations ``γ_b`` (a hub offset's centripetal ``R̈``) — and the
part proportional to ``q̈`` explicitly, from the previous accepted step's ``q̈`` (or neglect it).
Only the axial component ``a0_x`` enters (``Ka[1] = Ka[2] = 0``), and for a straight beam along
body ``x`` with ``s_y = s_z = 0`` the ``ω̇`` tensors vanish identically; for a radial blade on a
spinning hub ``a0_x`` is the root's centripetal acceleration (in ``γ_b``) and gravity. So the
rotating-beam benchmarks (spin-up included) do not feel the lag. Where the acceleration part
must be exact, :func:`stiffening_coupling` gives ``C_g`` (ne × 6) with
``K_g(Aᵀ(R̈ − g), ω̇, ω)·η = K_g(−Aᵀg, 0, ω)·η + C_g·[R̈; ω̇]``; adding ``C_g·J_b`` to the modal
rows of the mass matrix makes it exact (and non-symmetric: solve by LU, not Cholesky).
The tensors hold for a beam clamped at node 0 (the axial force at a section is carried towards
node 0); with ``stiffening=False`` they are zero and the same kernels give ``K_g = 0``.

Reference
---------
``reference_*`` functions are the brute-force lumped-node sums of FLEXIBLE_BODY.md written
literally in numpy, node by node; they are the test oracle and are slow on purpose.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from ..base.errors import ModelError
from ..base.jit import hot
from .fem import ModalBeam

__all__ = [
    "INVARIANT_FIELDS",
    "WORK_SIZE",
    "FlexibleBodyData",
    "Invariants",
    "NodePoint",
    "add_elastic_force",
    "add_gravity_force",
    "add_node_force",
    "add_stiffening_force",
    "beam_stiffening_tensors",
    "flexible_body",
    "flexible_body_from_beam",
    "flexible_body_terms",
    "flexible_mass_matrix",
    "flexible_quadratic_velocity",
    "invariant_layout",
    "node_point",
    "reference_gravity_force",
    "reference_mass_matrix",
    "reference_node_jacobians",
    "reference_quadratic_velocity",
    "reference_stiffening_matrix",
    "segment_geometric_stiffness",
    "stiffening_coupling",
    "stiffening_matrix",
    "unpack_invariants",
]

#: Names of the packed invariant fields, in storage order (see the module docstring).
INVARIANT_FIELDS = ("mass", "c0", "C1", "Ct", "X", "P0", "P1", "P2", "Jr", "JPsi", "Me", "Ke",
                    "De", "Ka", "Kalpha", "Komega")


def _field_shapes(ne: int) -> tuple[tuple[int, ...], ...]:
    return ((1,), (3,), (3, ne), (3, ne), (ne, ne, 3), (3, 3), (ne, 3, 3), (ne, ne, 3, 3),
            (3, 3), (3, ne), (ne, ne), (ne, ne), (ne, ne), (3, ne, ne), (3, ne, ne),
            (3, 3, ne, ne))


#: Entries of the scratch vector ``work`` the hot-path kernels need.
WORK_SIZE = 48


@hot(inline="always")
def _offsets(ne):
    """Start offsets of the 16 packed fields and the total size (a 17-tuple)."""
    n2 = ne * ne
    o2 = 4
    o3 = o2 + 3 * ne
    o4 = o3 + 3 * ne
    o5 = o4 + 3 * n2
    o6 = o5 + 9
    o7 = o6 + 9 * ne
    o8 = o7 + 9 * n2
    o9 = o8 + 9
    o10 = o9 + 3 * ne
    o11 = o10 + n2
    o12 = o11 + n2
    o13 = o12 + n2
    o14 = o13 + 3 * n2
    o15 = o14 + 3 * n2
    return (0, 1, o2, o3, o4, o5, o6, o7, o8, o9, o10, o11, o12, o13, o14, o15, o15 + 9 * n2)


def invariant_layout(ne: int) -> dict[str, tuple[int, tuple[int, ...]]]:
    """``{field: (offset, shape)}`` of the packed invariants of a body with ``ne`` modes, and
    ``"size"``: ``(total size, ())``."""
    off = _offsets(int(ne))
    layout = {name: (int(off[i]), shape)
              for i, (name, shape) in enumerate(zip(INVARIANT_FIELDS, _field_shapes(ne),
                                                    strict=True))}
    layout["size"] = (int(off[16]), ())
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
    P2: NDArray
    Jr: NDArray
    JPsi: NDArray
    Me: NDArray
    Ke: NDArray
    De: NDArray
    Ka: NDArray
    Kalpha: NDArray
    Komega: NDArray


def unpack_invariants(packed: NDArray, ne: int) -> Invariants:
    """Named views (no copies) of a packed invariant vector for ``ne`` modes."""
    layout = invariant_layout(ne)
    if packed.shape != (layout["size"][0],):
        raise ValueError(f"packed invariants for ne = {ne} must have shape "
                         f"({layout['size'][0]},), got {packed.shape}")
    return Invariants(*(packed[o:o + int(np.prod(s))].reshape(s)
                        for o, s in (layout[n] for n in INVARIANT_FIELDS)))


# --------------------------------------------------------------------------------------------
# The body data and its builders
# --------------------------------------------------------------------------------------------
class NodePoint(NamedTuple):
    """Kinematics of node ``k`` (:func:`node_point`); ``w = [Ṙ; ω; η̇]``.

    Attributes:
        position: (3,) world position ``R + A·u_k`` [m].
        velocity: (3,) world velocity ``L_k·w`` [m/s].
        L: (3, 6+ne) velocity Jacobian ``L_k = [I, −A·ũ_k, A·Φ_k]`` (world rows).
        G: (3, 6+ne) angular-velocity Jacobian ``G_k = [0, I, Ψ_k]`` (body-axes rows).
        acceleration_vp: (3,) velocity-product acceleration ``L̇_k·w`` (world) [m/s²];
            ``r̈_k = L_k·ẇ + L̇_k·w``.
        rotation: (3,) small elastic rotation ``θ_k = Ψ_k·η`` (body axes) [rad]; the node frame
            is ``A·(I + θ̃_k)`` to first order.
        angular_velocity: (3,) ``ω_k = ω + Ψ_k·η̇`` (body axes) [rad/s]; ``Ġ_k = 0``, so the
            node's angular acceleration in body axes is ``G_k·ẇ``.
    """

    position: NDArray
    velocity: NDArray
    L: NDArray
    G: NDArray
    acceleration_vp: NDArray
    rotation: NDArray
    angular_velocity: NDArray


@dataclass(frozen=True, eq=False)
class FlexibleBodyData:
    """A modal flexible body: its nodal description, modal stiffness and damping, stiffening
    tensors and packed inertia invariants (build it with :func:`flexible_body` or
    :func:`flexible_body_from_beam`).

    Attributes:
        name: the body's name (used in error messages).
        positions: (N, 3) undeformed node positions ``s_k``, body axes [m].
        masses: (N,) node masses ``m_k`` [kg].
        inertias: (N, 3, 3) node rotary inertias ``J_k`` about the node, body axes [kg·m²].
        phi: (N, 3, ne) translational mode shapes ``Φ_k`` [m per unit η].
        psi: (N, 3, ne) rotational mode shapes ``Ψ_k`` [rad per unit η].
        stiffness: (ne, ne) modal stiffness ``K_e``.
        damping: (ne, ne) modal damping ``D_e``.
        mode_names: ne mode names.
        stiffening: whether geometric stiffening is on (off: the tensors are zero).
        packed: the packed invariants (layout: :func:`invariant_layout`).
    """

    name: str
    positions: NDArray
    masses: NDArray
    inertias: NDArray
    phi: NDArray
    psi: NDArray
    stiffness: NDArray
    damping: NDArray
    mode_names: tuple[str, ...]
    stiffening: bool
    packed: NDArray

    @property
    def n_nodes(self) -> int:
        """Number of nodes N."""
        return int(self.masses.size)

    @property
    def n_modes(self) -> int:
        """Number of modes ne."""
        return len(self.mode_names)

    @property
    def invariants(self) -> Invariants:
        """Named views of :attr:`packed`."""
        return unpack_invariants(self.packed, self.n_modes)

    @property
    def mass(self) -> float:
        """Total mass ``Σ m_k`` [kg]."""
        return float(self.packed[0])

    @property
    def modal_mass(self) -> NDArray:
        """Modal mass ``Me`` (ne × ne)."""
        return self.invariants.Me.copy()

    def mode_index(self, name: str) -> int:
        """Index of the mode called ``name``."""
        if name not in self.mode_names:
            raise ModelError(f"flexible body '{self.name}': no mode {name!r}; "
                             f"valid names: {list(self.mode_names)}")
        return self.mode_names.index(name)

    def node_index(self, node: object) -> int:
        """Validated node index in ``0..N−1`` (negative indices count from the last node)."""
        n = self.n_nodes
        if isinstance(node, bool) or not isinstance(node, (int, np.integer)):
            raise ModelError(f"flexible body '{self.name}': node index must be an int, "
                             f"got {node!r}")
        if not -n <= node < n:
            raise ModelError(f"flexible body '{self.name}': node {node} does not exist; the "
                             f"body has {n} nodes (valid indices {-n}..{n - 1})")
        return int(node) % n

    # Python conveniences over the kernels (validate, allocate, call) ------------------------
    def _state(self, A: ArrayLike, eta: ArrayLike) -> tuple[NDArray, NDArray]:
        return (_state_array(self.name, "A", A, (3, 3)),
                _state_array(self.name, "eta", eta, (self.n_modes,)))

    def mass_matrix(self, A: ArrayLike, eta: ArrayLike) -> NDArray:
        """``M_b(η)`` ((6+ne) × (6+ne)) at rotation ``A`` and modal coordinates ``η``."""
        A, eta = self._state(A, eta)
        out = np.empty((6 + self.n_modes, 6 + self.n_modes))
        flexible_mass_matrix(self.packed, self.n_modes, A, eta, out)
        return out

    def quadratic_velocity(self, A: ArrayLike, omega: ArrayLike, eta: ArrayLike,
                           etad: ArrayLike) -> NDArray:
        """``h_b(w, η)`` (6+ne) at ``A``, ``ω`` (body axes), ``η`` and ``η̇``."""
        A, eta = self._state(A, eta)
        omega = _state_array(self.name, "omega", omega, (3,))
        etad = _state_array(self.name, "etad", etad, (self.n_modes,))
        out = np.empty(6 + self.n_modes)
        flexible_quadratic_velocity(self.packed, self.n_modes, A, omega, eta, etad, out)
        return out

    def gravity_force(self, A: ArrayLike, eta: ArrayLike, g: ArrayLike) -> NDArray:
        """Generalized gravity force ``Σ L_kᵀ m_k g`` (6+ne) for world gravity ``g`` [m/s²]."""
        A, eta = self._state(A, eta)
        g = _state_array(self.name, "g", g, (3,))
        out = np.zeros(6 + self.n_modes)
        add_gravity_force(self.packed, self.n_modes, A, eta, g, out, np.empty(WORK_SIZE))
        return out

    def stiffening_matrix(self, a0: ArrayLike, alpha: ArrayLike, omega: ArrayLike) -> NDArray:
        """``K_g`` (ne × ne) for ``a0 = Aᵀ(R̈ − g)``, ``ω̇`` and ``ω`` (body axes)."""
        a0 = _state_array(self.name, "a0", a0, (3,))
        alpha = _state_array(self.name, "alpha", alpha, (3,))
        omega = _state_array(self.name, "omega", omega, (3,))
        out = np.empty((self.n_modes, self.n_modes))
        stiffening_matrix(self.packed, self.n_modes, a0, alpha, omega, out)
        return out

    def node_point(self, node: int, R: ArrayLike, A: ArrayLike, Rdot: ArrayLike,
                   omega: ArrayLike, eta: ArrayLike, etad: ArrayLike) -> NodePoint:
        """Kinematics of ``node`` (:class:`NodePoint`) at the body state."""
        k = self.node_index(node)
        A, eta = self._state(A, eta)
        R = _state_array(self.name, "R", R, (3,))
        Rdot = _state_array(self.name, "Rdot", Rdot, (3,))
        omega = _state_array(self.name, "omega", omega, (3,))
        etad = _state_array(self.name, "etad", etad, (self.n_modes,))
        n = 6 + self.n_modes
        out = NodePoint(np.empty(3), np.empty(3), np.empty((3, n)), np.empty((3, n)),
                        np.empty(3), np.empty(3), np.empty(3))
        node_point(self.positions, self.phi, self.psi, k, R, A, Rdot, omega, eta, etad, *out)
        return out


def _state_array(body: str, what: str, value: ArrayLike, shape: tuple[int, ...]) -> NDArray:
    a = np.ascontiguousarray(value, dtype=float)
    if a.shape != shape:
        raise ModelError(f"flexible body '{body}': {what} must have shape {shape}, "
                         f"got {a.shape}")
    return a


def _numeric(body: str, what: str, value: ArrayLike) -> NDArray:
    """A float64 copy of ``value``, or a ModelError naming it."""
    try:
        return np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ModelError(f"flexible body '{body}': {what} must be numeric, "
                         f"got {type(value).__name__} {value!r:.60}") from None


def _array(body: str, what: str, value: ArrayLike, shape: tuple[int, ...],
           symbolic: str) -> NDArray:
    """A finite float64 C-contiguous array of the given shape, or a ModelError naming it."""
    a = _numeric(body, what, value)
    if a.shape != shape:
        raise ModelError(f"flexible body '{body}': {what} must have shape {symbolic} = "
                         f"{shape}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        bad = tuple(int(i) for i in np.argwhere(~np.isfinite(a))[0])
        raise ModelError(f"flexible body '{body}': {what} must be finite (no NaN or inf), "
                         f"got {a[bad]} at index {bad}")
    return np.ascontiguousarray(a)


def _symmetric_psd(body: str, what: str, K: NDArray, definite: bool = False) -> NDArray:
    """Check symmetry and positive semi-definiteness (definiteness) of a modal matrix."""
    scale = float(np.abs(K).max())
    asym = np.abs(K - K.T)
    if asym.max() > 1e-10 * scale:
        i, j = np.unravel_index(np.argmax(asym), K.shape)
        raise ModelError(f"flexible body '{body}': {what} must be symmetric; "
                         f"[{i}, {j}] = {K[i, j]!r} but [{j}, {i}] = {K[j, i]!r}")
    K = 0.5 * (K + K.T)
    lam = np.linalg.eigvalsh(K) if K.size else np.zeros(0)
    if lam.size and lam[0] < -1e-10 * max(scale, 1e-300):
        raise ModelError(f"flexible body '{body}': {what} must be positive semi-definite; its "
                         f"smallest eigenvalue is {lam[0]:.6g}")
    if definite and lam.size and lam[0] <= 1e-12 * lam[-1]:
        raise ModelError(f"flexible body '{body}': {what} is singular (eigenvalues "
                         f"{lam[0]:.3g} .. {lam[-1]:.3g}): the mode shapes are linearly "
                         "dependent")
    return K


def _skew_stack(v: NDArray) -> NDArray:
    """(N, 3, 3) skew matrices of the rows of ``v`` (N, 3)."""
    s = np.zeros((v.shape[0], 3, 3))
    s[:, 0, 1], s[:, 0, 2] = -v[:, 2], v[:, 1]
    s[:, 1, 0], s[:, 1, 2] = v[:, 2], -v[:, 0]
    s[:, 2, 0], s[:, 2, 1] = -v[:, 1], v[:, 0]
    return s


_EPS = np.zeros((3, 3, 3))
_EPS[0, 1, 2] = _EPS[1, 2, 0] = _EPS[2, 0, 1] = 1.0
_EPS[0, 2, 1] = _EPS[2, 1, 0] = _EPS[1, 0, 2] = -1.0


def _compute_invariants(masses: NDArray, positions: NDArray, inertias: NDArray, phi: NDArray,
                        psi: NDArray) -> dict[str, NDArray]:
    """The inertia shape integrals (module docstring), vectorized over the nodes."""
    m, s = masses, positions
    Me = (np.einsum("k,kai,kaj->ij", m, phi, phi)
          + np.einsum("kai,kab,kbj->ij", psi, inertias, psi))
    return {
        "mass": np.array([m.sum()]),
        "c0": m @ s,
        "C1": np.einsum("k,kai->ai", m, phi),
        "Ct": np.einsum("k,kab,kbj->aj", m, _skew_stack(s), phi),
        "X": np.einsum("k,abc,kbi,kcj->ija", m, _EPS, phi, phi),
        "P0": np.einsum("k,ka,kb->ab", m, s, s),
        "P1": np.einsum("k,ka,kbi->iab", m, s, phi),
        "P2": np.einsum("k,kai,kbj->ijab", m, phi, phi),
        "Jr": inertias.sum(axis=0),
        "JPsi": np.einsum("kab,kbj->aj", inertias, psi),
        "Me": 0.5 * (Me + Me.T),
    }


def segment_geometric_stiffness(positions: ArrayLike, phi: ArrayLike) -> NDArray:
    """Geometric stiffness per unit tension of the segments between consecutive nodes.

    For segment ``e`` from node ``e`` to ``e+1`` of a beam along body ``x``, with the transverse
    slopes ``Φ'_e = (Φ_{e+1} − Φ_e)_{y,z} / Δx``: ``G_e = Φ'_eᵀ·Φ'_e·Δx`` (ne × ne), so that
    ``K_g = Σ_e N_e·G_e`` is the slope formula of FLEXIBLE_BODY.md. Returns (N−1, ne, ne).
    """
    s = np.asarray(positions, dtype=float)
    f = np.asarray(phi, dtype=float)
    dx = np.diff(s[:, 0])
    slope = np.diff(f[:, 1:3, :], axis=0) / dx[:, None, None]  # (N−1, 2, ne)
    return np.einsum("eci,ecj,e->eij", slope, slope, dx)


def beam_stiffening_tensors(name: str, positions: ArrayLike, masses: ArrayLike,
                            phi: ArrayLike, segment_stiffness: ArrayLike | None = None
                            ) -> tuple[NDArray, NDArray, NDArray]:
    """Stiffening tensors ``(Ka, Kalpha, Komega)`` of a beam along body ``x`` clamped at node 0.

    The axial force of segment ``e`` (nodes ``e``, ``e+1``) carries the inertial load of the
    nodes beyond it, ``N_e = −Σ_{j>e} m_j e_xᵀ(a0 + ω̇ × s_j + ω × (ω × s_j))`` (FLEXIBLE_BODY.md),
    split into its parts: ``e_xᵀ(ω̇ × s) = ω̇_y s_z − ω̇_z s_y`` and
    ``e_xᵀ(ω × (ω × s)) = ω_x (ω·s) − |ω|² s_x``; then ``K_g = Σ_e N_e G_e`` with ``G_e`` from
    :func:`segment_geometric_stiffness` unless given as ``segment_stiffness`` (N−1, ne, ne).
    Shapes: (3, ne, ne), (3, ne, ne), (3, 3, ne, ne).

    Raises:
        ModelError: the node stations ``x`` are not strictly increasing from node 0.
    """
    s = np.asarray(positions, dtype=float)
    m = np.asarray(masses, dtype=float)
    x = s[:, 0]
    if s.shape[0] < 2 or np.any(np.diff(x) <= 0.0):
        raise ModelError(
            f"flexible body '{name}': geometric stiffening from the nodes needs a beam along "
            f"body x with node 0 at the root and strictly increasing x, got x = {x.tolist()}; "
            "give stiffening_tensors or set stiffening=False")
    Ge = (segment_geometric_stiffness(s, phi) if segment_stiffness is None
          else np.asarray(segment_stiffness, dtype=float))
    # Σ_{j>e} of node quantities: reversed cumulative sums, shifted by one node.
    def beyond(values: NDArray) -> NDArray:
        return np.cumsum(values[::-1])[::-1][1:]

    n_a = np.zeros((3, x.size - 1))
    n_a[0] = -beyond(m)
    n_alpha = np.zeros((3, x.size - 1))
    n_alpha[1] = -beyond(m * s[:, 2])
    n_alpha[2] = beyond(m * s[:, 1])
    n_omega = np.zeros((3, 3, x.size - 1))
    for i in range(3):
        for j in range(3):
            c = (s[:, j] if i == 0 else 0.0) - (s[:, 0] if i == j else 0.0)
            n_omega[i, j] = -beyond(m * c)
    n_omega = 0.5 * (n_omega + n_omega.transpose(1, 0, 2))
    return (np.einsum("ie,epq->ipq", n_a, Ge), np.einsum("ie,epq->ipq", n_alpha, Ge),
            np.einsum("ije,epq->ijpq", n_omega, Ge))


def flexible_body(name: str, *, positions: ArrayLike, masses: ArrayLike, inertias: ArrayLike,
                  phi: ArrayLike, psi: ArrayLike, stiffness: ArrayLike,
                  damping: ArrayLike | None = None,
                  damping_ratios: ArrayLike | None = None,
                  rayleigh: tuple[float, float] | None = None,
                  mode_names: Sequence[str] | None = None, stiffening: bool = True,
                  stiffening_tensors: tuple[ArrayLike, ArrayLike, ArrayLike] | None = None
                  ) -> FlexibleBodyData:
    """Validate a lumped-node description and compute its inertia invariants.

    Args:
        name: the body's name (non-empty).
        positions: (N, 3) undeformed node positions ``s_k``, body axes [m].
        masses: (N,) node masses ``m_k`` [kg], ≥ 0, total > 0.
        inertias: (N, 3, 3) node rotary inertias ``J_k`` (body axes) [kg·m²], or (N, 3)
            diagonals; symmetric positive semi-definite.
        phi: (N, 3, ne) translational mode shapes ``Φ_k``.
        psi: (N, 3, ne) rotational mode shapes ``Ψ_k``.
        stiffness: (ne, ne) modal stiffness ``K_e``, symmetric positive semi-definite.
        damping: (ne, ne) modal damping ``D_e``, symmetric positive semi-definite.
        damping_ratios: (ne,) modal damping ratios ``ζ_i`` ≥ 0:
            ``D = diag(2 ζ_i ω_i Me_ii)``, ``ω_i² = K_ii / Me_ii`` (needs diagonal ``K_e`` and
            ``Me``: orthogonal modes).
        rayleigh: ``(α [1/s], β [s])``: ``D = α·Me + β·K_e``.
        mode_names: ne distinct names (default ``mode1``, ``mode2``, …).
        stiffening: geometric stiffening on (default) or off (zero tensors).
        stiffening_tensors: ``(Ka, Kalpha, Komega)`` of shapes (3, ne, ne), (3, ne, ne),
            (3, 3, ne, ne) (e.g. ``ModalBeam.stiffening_tensors()``); default: computed from the
            nodes by :func:`beam_stiffening_tensors` (a beam along body x, clamped at node 0).

    At most one of ``damping``, ``damping_ratios``, ``rayleigh`` may be given (none: no
    damping).

    Raises:
        ModelError: naming the body and the rule: wrong shapes, non-finite values, negative
            node masses, zero total mass, inertias not symmetric positive semi-definite, a mode
            with zero modal mass, linearly dependent modes, stiffness or damping not symmetric
            positive semi-definite, bad names, or stiffening impossible from the nodes.
    """
    if not isinstance(name, str) or not name:
        raise ModelError(f"flexible body name must be a non-empty string, got {name!r}")
    m = _numeric(name, "masses", masses)
    if m.ndim != 1 or m.size < 1:
        raise ModelError(f"flexible body '{name}': masses must have shape (N,) with N ≥ 1 "
                         f"nodes, got shape {m.shape}")
    n = m.size
    K = _numeric(name, "stiffness", stiffness)
    if K.ndim != 2 or K.shape[0] != K.shape[1] or K.shape[0] < 1:
        raise ModelError(f"flexible body '{name}': stiffness must be a square (ne, ne) matrix "
                         f"with ne ≥ 1 modes, got shape {K.shape}")
    ne = K.shape[0]
    m = _array(name, "masses", m, (n,), "(N,)")
    s = _array(name, "positions", positions, (n, 3), "(N, 3)")
    J = _numeric(name, "inertias", inertias)
    if J.shape == (n, 3):
        J = np.einsum("ka,ab->kab", J, np.eye(3))
    J = _array(name, "inertias", J, (n, 3, 3), "(N, 3, 3)")
    phi = _array(name, "phi", phi, (n, 3, ne), "(N, 3, ne)")
    psi = _array(name, "psi", psi, (n, 3, ne), "(N, 3, ne)")
    K = _array(name, "stiffness", K, (ne, ne), "(ne, ne)")

    if np.any(m < 0.0):
        k = int(np.argmax(m < 0.0))
        raise ModelError(f"flexible body '{name}': node {k} has negative mass {m[k]} kg "
                         "(node masses must be ≥ 0)")
    if m.sum() <= 0.0:
        raise ModelError(f"flexible body '{name}': total mass must be > 0 kg, got {m.sum()}")
    for k in range(n):
        scale = max(float(np.abs(J[k]).max()), 1e-300)
        if np.abs(J[k] - J[k].T).max() > 1e-9 * scale:
            raise ModelError(f"flexible body '{name}': inertia of node {k} must be symmetric, "
                             f"got {J[k].tolist()}")
        J[k] = 0.5 * (J[k] + J[k].T)
        if np.linalg.eigvalsh(J[k])[0] < -1e-12 * scale:
            raise ModelError(f"flexible body '{name}': inertia of node {k} must be positive "
                             f"semi-definite, principal moments "
                             f"{np.linalg.eigvalsh(J[k]).tolist()}")

    if mode_names is None:
        names = tuple(f"mode{i + 1}" for i in range(ne))
    else:
        if isinstance(mode_names, str):
            raise ModelError(f"flexible body '{name}': mode_names must be a sequence of "
                             f"{ne} names, got the string {mode_names!r}")
        names = tuple(mode_names)
        if len(names) != ne or not all(isinstance(x, str) and x for x in names):
            raise ModelError(f"flexible body '{name}': mode_names must be {ne} non-empty "
                             f"strings (one per mode), got {list(names)!r}")
        if len(set(names)) != ne:
            dup = sorted({x for x in names if names.count(x) > 1})
            raise ModelError(f"flexible body '{name}': duplicate mode names {dup}")

    inv = _compute_invariants(m, s, J, phi, psi)
    Me = inv["Me"]
    me_scale = float(np.abs(np.diag(Me)).max())
    for i in range(ne):
        if Me[i, i] <= 1e-12 * me_scale:
            raise ModelError(
                f"flexible body '{name}': mode {i} ({names[i]!r}) has modal mass "
                f"Σ m Φᵀ Φ + Ψᵀ J Ψ = {Me[i, i]:.6g} (must be > 0: the mode must move mass)")
    _symmetric_psd(name, "modal mass Me", Me, definite=True)
    K = _symmetric_psd(name, "stiffness", K)

    given = [x is not None for x in (damping, damping_ratios, rayleigh)]
    if sum(given) > 1:
        raise ModelError(f"flexible body '{name}': give at most one of damping, "
                         "damping_ratios and rayleigh")
    if damping is not None:
        D = _symmetric_psd(name, "damping", _array(name, "damping", damping, (ne, ne),
                                                   "(ne, ne)"))
    elif damping_ratios is not None:
        zeta = _array(name, "damping_ratios", damping_ratios, (ne,), "(ne,)")
        if np.any(zeta < 0.0):
            i = int(np.argmax(zeta < 0.0))
            raise ModelError(f"flexible body '{name}': damping_ratios[{i}] = {zeta[i]} "
                             "must be ≥ 0")
        for what, mat in (("stiffness", K), ("modal mass Me", Me)):
            off = mat - np.diag(np.diag(mat))
            if np.abs(off).max() > 1e-8 * np.abs(np.diag(mat)).max():
                raise ModelError(f"flexible body '{name}': damping_ratios need orthogonal "
                                 f"modes but the {what} is not diagonal; give rayleigh or "
                                 "damping instead")
        D = np.diag(2.0 * zeta * np.sqrt(np.diag(K) * np.diag(Me)))
    elif rayleigh is not None:
        ab = _array(name, "rayleigh (alpha, beta)", rayleigh, (2,), "(2,)")
        if np.any(ab < 0.0):
            raise ModelError(f"flexible body '{name}': rayleigh coefficients (alpha, beta) "
                             f"must be ≥ 0, got {tuple(ab.tolist())}")
        D = ab[0] * Me + ab[1] * K
    else:
        D = np.zeros((ne, ne))

    if not isinstance(stiffening, (bool, np.bool_)):
        raise ModelError(f"flexible body '{name}': stiffening must be True or False, "
                         f"got {stiffening!r}")
    if not stiffening:
        tensors = (np.zeros((3, ne, ne)), np.zeros((3, ne, ne)), np.zeros((3, 3, ne, ne)))
    elif stiffening_tensors is None:
        tensors = beam_stiffening_tensors(name, s, m, phi)
    else:
        if len(stiffening_tensors) != 3:
            raise ModelError(f"flexible body '{name}': stiffening_tensors must be "
                             "(Ka, Kalpha, Komega)")
        tensors = tuple(
            _array(name, f"stiffening_tensors[{i}] ({label})", t, shape, sym)
            for i, (t, label, shape, sym) in enumerate(zip(
                stiffening_tensors, ("Ka", "Kalpha", "Komega"),
                ((3, ne, ne), (3, ne, ne), (3, 3, ne, ne)),
                ("(3, ne, ne)", "(3, ne, ne)", "(3, 3, ne, ne)"), strict=True)))
    inv.update(Ke=K, De=D, Ka=tensors[0], Kalpha=tensors[1], Komega=tensors[2])
    layout = invariant_layout(ne)
    packed = np.empty(layout["size"][0])
    for field in INVARIANT_FIELDS:
        o, shape = layout[field]
        packed[o:o + int(np.prod(shape))] = np.asarray(inv[field], dtype=float).ravel()
    for a in (s, m, J, phi, psi, K, D, packed):
        a.setflags(write=False)
    return FlexibleBodyData(name=name, positions=s, masses=m, inertias=J, phi=phi, psi=psi,
                            stiffness=K, damping=D, mode_names=names,
                            stiffening=bool(stiffening), packed=packed)


def flexible_body_from_beam(name: str, beam: ModalBeam, *,
                            damping_ratios: ArrayLike | None = None,
                            rayleigh: tuple[float, float] | None = None,
                            damping: ArrayLike | None = None,
                            stiffening: bool = True) -> FlexibleBodyData:
    """A flexible body from a :class:`mbs.fem.ModalBeam` (nodes, shapes, ``diag(ω²)``,
    mode names, and the FE stiffening tensors ``ModalBeam.stiffening_tensors()``)."""
    if not isinstance(beam, ModalBeam):
        raise ModelError(f"flexible body '{name}': beam must be an mbs.fem.ModalBeam, "
                         f"got {type(beam).__name__}")
    return flexible_body(
        name, positions=beam.positions, masses=beam.masses, inertias=beam.inertias,
        phi=beam.phi, psi=beam.psi, stiffness=beam.stiffness, damping=damping,
        damping_ratios=damping_ratios, rayleigh=rayleigh, mode_names=beam.mode_names,
        stiffening=stiffening,
        stiffening_tensors=beam.stiffening_tensors() if stiffening else None)


# --------------------------------------------------------------------------------------------
# Numba kernels
# --------------------------------------------------------------------------------------------
@hot(inline="always")
def _views(inv, ne):
    o = _offsets(ne)
    n2 = ne * ne
    c0 = inv[o[1]:o[1] + 3]
    C1 = inv[o[2]:o[2] + 3 * ne].reshape((3, ne))
    Ct = inv[o[3]:o[3] + 3 * ne].reshape((3, ne))
    X = inv[o[4]:o[4] + 3 * n2].reshape((ne, ne, 3))
    P0 = inv[o[5]:o[5] + 9].reshape((3, 3))
    P1 = inv[o[6]:o[6] + 9 * ne].reshape((ne, 3, 3))
    P2 = inv[o[7]:o[7] + 9 * n2].reshape((ne, ne, 3, 3))
    Jr = inv[o[8]:o[8] + 9].reshape((3, 3))
    JPsi = inv[o[9]:o[9] + 3 * ne].reshape((3, ne))
    Me = inv[o[10]:o[10] + n2].reshape((ne, ne))
    return inv[0], c0, C1, Ct, X, P0, P1, P2, Jr, JPsi, Me


@hot(inline="always")
def _cross_into(a, b, out):
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@hot()
def flexible_body_terms(inv, ne, A, omega, eta, etad, Mb, hb, work, want_mass=True,
                        want_h=True):
    """``M_b(η)`` into ``Mb`` ((6+ne)²) and ``h_b(w, η)`` into ``hb`` (6+ne) from the packed
    invariants (FLEXIBLE_BODY.md, closed forms in the module docstring); ``O(ne²)`` per call.

    Rows and columns ``[Ṙ (world); ω (body axes); η̇]``. ``want_mass`` / ``want_h`` skip the
    writing of either output (the skipped one is left untouched). ``work``: scratch of
    :data:`WORK_SIZE` entries.
    """
    mass, c0, C1, Ct, X, P0, P1, P2, Jr, JPsi, Me = _views(inv, ne)
    # S = c0 + C1·η;  T_i = P1_iᵀ + Σ_j η_j P2_ij;  P = P0 + Σ_i η_i (P1_i + T_i);  Q = Σ η̇_i T_i
    S = work[0:3]
    P = work[3:12].reshape((3, 3))
    Q = work[12:21].reshape((3, 3))
    Ti = work[21:30].reshape((3, 3))
    v = work[30:33]  # C1·η̇
    t1 = work[33:36]
    t2 = work[36:39]
    y = work[39:42]
    for a in range(3):
        acc = c0[a]
        for i in range(ne):
            acc += C1[a, i] * eta[i]
        S[a] = acc
    for a in range(3):
        for b in range(3):
            P[a, b] = P0[a, b]
            Q[a, b] = 0.0
    om2 = omega[0] * omega[0] + omega[1] * omega[1] + omega[2] * omega[2]
    for i in range(ne):
        for a in range(3):
            for b in range(3):
                acc = P1[i, b, a]
                for j in range(ne):
                    acc += eta[j] * P2[i, j, a, b]
                Ti[a, b] = acc
        for a in range(3):
            for b in range(3):
                P[a, b] += eta[i] * (P1[i, a, b] + Ti[a, b])
                Q[a, b] += etad[i] * Ti[a, b]
        if want_h:
            # h_η,i = ωᵀ T_i ω − |ω|² tr T_i + 2 ω·Σ_j η̇_j X_ji
            acc = -om2 * (Ti[0, 0] + Ti[1, 1] + Ti[2, 2])
            for a in range(3):
                for b in range(3):
                    acc += omega[a] * Ti[a, b] * omega[b]
            for j in range(ne):
                acc += 2.0 * etad[j] * (omega[0] * X[j, i, 0] + omega[1] * X[j, i, 1]
                                        + omega[2] * X[j, i, 2])
            hb[6 + i] = acc
    for a in range(3):  # P is symmetric: make it exactly so (Mb symmetric to the last bit)
        for b in range(a + 1, 3):
            pab = 0.5 * (P[a, b] + P[b, a])
            P[a, b] = pab
            P[b, a] = pab
    if want_mass:
        n = 6 + ne
        trP = P[0, 0] + P[1, 1] + P[2, 2]
        for r in range(n):
            for c in range(n):
                Mb[r, c] = 0.0
        for a in range(3):
            Mb[a, a] = mass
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
                acc = 0.0
                for c in range(3):
                    acc += A[a, c] * C1[c, j]
                Mb[a, 6 + j] = acc
                Mb[6 + j, a] = acc
                acc = Ct[a, j] + JPsi[a, j]
                for i in range(ne):
                    acc += eta[i] * X[i, j, a]
                Mb[3 + a, 6 + j] = acc
                Mb[6 + j, 3 + a] = acc
        for i in range(ne):
            for j in range(ne):
                Mb[6 + i, 6 + j] = Me[i, j]
    if want_h:
        for a in range(3):
            acc = 0.0
            for i in range(ne):
                acc += C1[a, i] * etad[i]
            v[a] = acc
        _cross_into(omega, S, t1)
        _cross_into(omega, t1, t2)            # ω × (ω × S)
        _cross_into(omega, v, t1)             # ω × (C1 η̇)
        for a in range(3):
            t2[a] += 2.0 * t1[a]
        for a in range(3):
            hb[a] = A[a, 0] * t2[0] + A[a, 1] * t2[1] + A[a, 2] * t2[2]
        # h_ω = −ω × (Pω) + 2 (tr Q ω − Q ω) + ω × (Jr ω + JPsi η̇)
        for a in range(3):
            acc = 0.0
            for b in range(3):
                acc += (Jr[a, b] - P[a, b]) * omega[b]
            for i in range(ne):
                acc += JPsi[a, i] * etad[i]
            y[a] = acc
        _cross_into(omega, y, t1)
        trQ = Q[0, 0] + Q[1, 1] + Q[2, 2]
        for a in range(3):
            qw = Q[a, 0] * omega[0] + Q[a, 1] * omega[1] + Q[a, 2] * omega[2]
            hb[3 + a] = t1[a] + 2.0 * (trQ * omega[a] - qw)


@njit(cache=True)
def flexible_mass_matrix(inv, ne, A, eta, Mb):
    """``M_b(η) = Σ m_k L_kᵀL_k + G_kᵀJ_kG_k`` into ``Mb`` ((6+ne) × (6+ne)), FLEXIBLE_BODY.md."""
    zero = np.zeros(3)
    flexible_body_terms(inv, ne, A, zero, eta, np.zeros(ne), Mb, np.empty(6 + ne),
                        np.empty(WORK_SIZE), True, False)


@njit(cache=True)
def flexible_quadratic_velocity(inv, ne, A, omega, eta, etad, hb):
    """``h_b = Σ m_k L_kᵀ(L̇_k w) + [0; Σ ω × (J_k ω_k); 0]`` into ``hb`` (6+ne),
    FLEXIBLE_BODY.md."""
    flexible_body_terms(inv, ne, A, omega, eta, etad, np.empty((0, 0)), hb, np.empty(WORK_SIZE),
                        False, True)


@hot()
def add_gravity_force(inv, ne, A, eta, g, f, work):
    """Add gravity's generalized force ``Σ_k L_kᵀ m_k g`` (world ``g`` [m/s²]) into ``f``:
    ``[m g; S(η) × (Aᵀg); C1ᵀ Aᵀg]`` with ``S(η) = c0 + C1 η`` (``work``: scratch)."""
    mass, c0, C1, Ct, X, P0, P1, P2, Jr, JPsi, Me = _views(inv, ne)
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
def add_elastic_force(inv, ne, eta, etad, f):
    """Add the elastic and damping force ``−K_e η − D_e η̇`` into the modal rows ``f[6:]``."""
    o = _offsets(ne)
    K = inv[o[11]:o[11] + ne * ne].reshape((ne, ne))
    D = inv[o[12]:o[12] + ne * ne].reshape((ne, ne))
    for i in range(ne):
        acc = 0.0
        for j in range(ne):
            acc += K[i, j] * eta[j] + D[i, j] * etad[j]
        f[6 + i] -= acc


@hot(inline="always")
def _stiffening_views(inv, ne):
    o = _offsets(ne)
    n2 = ne * ne
    Ka = inv[o[13]:o[13] + 3 * n2].reshape((3, ne, ne))
    Kal = inv[o[14]:o[14] + 3 * n2].reshape((3, ne, ne))
    Kom = inv[o[15]:o[15] + 9 * n2].reshape((3, 3, ne, ne))
    return Ka, Kal, Kom


@njit(cache=True)
def stiffening_matrix(inv, ne, a0, alpha, omega, Kg):
    """``K_g = Σ_i a0_i Ka[i] + Σ_i ω̇_i Kalpha[i] + Σ_ij ω_i ω_j Komega[i, j]`` into ``Kg``
    (ne × ne), with ``a0 = Aᵀ(R̈ − g)``, ``alpha = ω̇``, ``omega = ω`` (body axes);
    FLEXIBLE_BODY.md, "Geometric stiffening"."""
    Ka, Kal, Kom = _stiffening_views(inv, ne)
    for p in range(ne):
        for q in range(ne):
            acc = 0.0
            for i in range(3):
                acc += a0[i] * Ka[i, p, q] + alpha[i] * Kal[i, p, q]
                for j in range(3):
                    acc += omega[i] * omega[j] * Kom[i, j, p, q]
            Kg[p, q] = acc


@hot()
def add_stiffening_force(inv, ne, a0, alpha, omega, eta, f, work):
    """Add the geometric-stiffening force ``−K_g(a0, ω̇, ω)·η`` into the modal rows ``f[6:]``
    (arguments as :func:`stiffening_matrix`; ``work``: scratch)."""
    Ka, Kal, Kom = _stiffening_views(inv, ne)
    c = work[0:9]
    for i in range(3):
        for j in range(3):
            c[3 * i + j] = omega[i] * omega[j]
    for p in range(ne):
        acc = 0.0
        for q in range(ne):
            k = 0.0
            for i in range(3):
                k += a0[i] * Ka[i, p, q] + alpha[i] * Kal[i, p, q]
                for j in range(3):
                    k += c[3 * i + j] * Kom[i, j, p, q]
            acc += k * eta[q]
        f[6 + p] -= acc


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
    """Kinematics of node ``k`` of a flexible body (FLEXIBLE_BODY.md, "Kinematics of a node").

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


# --------------------------------------------------------------------------------------------
# Brute-force lumped-node reference (FLEXIBLE_BODY.md written literally; the test oracle)
# --------------------------------------------------------------------------------------------
def _skew(v: NDArray) -> NDArray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def reference_node_jacobians(positions: NDArray, phi: NDArray, psi: NDArray, A: NDArray,
                             eta: NDArray) -> tuple[list[NDArray], list[NDArray]]:
    """Per node ``L_k = [I, −A ũ_k, A Φ_k]`` and ``G_k = [0, I, Ψ_k]`` (lists of 3 × (6+ne))."""
    Ls, Gs = [], []
    for k in range(positions.shape[0]):
        u = positions[k] + phi[k] @ eta
        Ls.append(np.hstack([np.eye(3), -A @ _skew(u), A @ phi[k]]))
        Gs.append(np.hstack([np.zeros((3, 3)), np.eye(3), psi[k]]))
    return Ls, Gs


def reference_mass_matrix(body: FlexibleBodyData, A: NDArray, eta: NDArray) -> NDArray:
    """``M_b = Σ_k m_k L_kᵀ L_k + G_kᵀ J_k G_k``, node by node."""
    Ls, Gs = reference_node_jacobians(body.positions, body.phi, body.psi, A, eta)
    M = np.zeros((6 + body.n_modes, 6 + body.n_modes))
    for k in range(body.n_nodes):
        M += body.masses[k] * Ls[k].T @ Ls[k] + Gs[k].T @ body.inertias[k] @ Gs[k]
    return M


def reference_quadratic_velocity(body: FlexibleBodyData, A: NDArray, omega: NDArray,
                                 eta: NDArray, etad: NDArray) -> NDArray:
    """``h_b = Σ_k m_k L_kᵀ (L̇_k w) + [0; Σ_k ω × (J_k ω_k); 0]``, node by node."""
    Ls, _ = reference_node_jacobians(body.positions, body.phi, body.psi, A, eta)
    h = np.zeros(6 + body.n_modes)
    for k in range(body.n_nodes):
        u = body.positions[k] + body.phi[k] @ eta
        Ldw = A @ (np.cross(omega, np.cross(omega, u)) + 2.0 * np.cross(omega, body.phi[k] @ etad))
        h += body.masses[k] * Ls[k].T @ Ldw
        omega_k = omega + body.psi[k] @ etad
        h[3:6] += np.cross(omega, body.inertias[k] @ omega_k)
    return h


def reference_gravity_force(body: FlexibleBodyData, A: NDArray, eta: NDArray,
                            g: NDArray) -> NDArray:
    """``Σ_k L_kᵀ m_k g``, node by node."""
    Ls, _ = reference_node_jacobians(body.positions, body.phi, body.psi, A, eta)
    return sum(Ls[k].T @ (body.masses[k] * g) for k in range(body.n_nodes))


def reference_stiffening_matrix(positions: NDArray, masses: NDArray, element_outer: NDArray,
                                element_stiffness: NDArray, a0: NDArray, alpha: NDArray,
                                omega: NDArray) -> NDArray:
    """``K_g = Σ_e N_e G_e`` with ``N_e = −Σ_{j ≥ outer node of e} m_j e_xᵀ a_j`` and
    ``a_j = a0 + ω̇ × s_j + ω × (ω × s_j)``, computed node by node (FLEXIBLE_BODY.md).

    Args:
        element_outer: (n_elem,) outer node of each element (nodes ``j ≥`` it lie beyond).
        element_stiffness: (n_elem, ne, ne) geometric stiffness per unit tension ``G_e``.
    """
    Kg = np.zeros(element_stiffness.shape[1:])
    for e in range(element_stiffness.shape[0]):
        N = 0.0
        for j in range(positions.shape[0]):
            if j >= element_outer[e]:
                s = positions[j]
                a = a0 + np.cross(alpha, s) + np.cross(omega, np.cross(omega, s))
                N -= masses[j] * a[0]
        Kg += N * element_stiffness[e]
    return Kg
