"""The description of a modal flexible body (:class:`FlexibleBodyData`) and its builders.

:func:`flexible_body` validates a lumped-node description (:mod:`mbs.flex.flexible`) and
computes its packed inertia invariants; :func:`flexible_body_from_beam` takes the nodes and
modes of a :class:`~mbs.flex.modal.ModalBeam`. The equations are described in :mod:`mbs.flexible`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..base.errors import ModelError
from .invariants import (
    beam_stiffening_tensors,
    compute_invariants,
    node_load_stiffening,
    segment_geometric_stiffness,
    stiffening_weights,
)
from .kernels import (
    INVARIANT_FIELDS,
    WORK_SIZE,
    Invariants,
    add_gravity_force,
    flexible_mass_matrix,
    flexible_quadratic_velocity,
    invariant_layout,
    node_point,
    stiffening_matrix,
    unpack_invariants,
)
from .modal import ModalBeam

__all__ = ["FlexibleBodyData", "NodePoint", "flexible_body", "flexible_body_from_beam"]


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
        load_stiffening: (N, ne, ne) geometric stiffness per unit axial load (body ``x``,
            tension positive) applied at each node, ``G_j``: the loads of bodies attached at
            node ``j`` stiffen the body by ``F_x·G_j`` (zero when stiffening is off).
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
    load_stiffening: NDArray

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


def flexible_body(name: str, *, positions: ArrayLike, masses: ArrayLike, inertias: ArrayLike,
                  phi: ArrayLike, psi: ArrayLike, stiffness: ArrayLike,
                  damping: ArrayLike | None = None,
                  damping_ratios: ArrayLike | None = None,
                  rayleigh: tuple[float, float] | None = None,
                  mode_names: Sequence[str] | None = None, stiffening: bool = True,
                  stiffening_tensors: tuple[ArrayLike, ArrayLike, ArrayLike] | None = None,
                  load_stiffening: ArrayLike | None = None) -> FlexibleBodyData:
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
        load_stiffening: (N, ne, ne) geometric stiffness per unit axial load at each node
            (e.g. ``ModalBeam.load_stiffening()``), scaled in a run by the loads of the bodies
            attached at the nodes; default: from the nodes by :func:`node_load_stiffening`
            when the tensors are computed from the nodes too, else zero (given tensors without
            load stiffening: the carried loads do not stiffen the body).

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

    inv = compute_invariants(m, s, J, phi, psi)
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
    loads = np.zeros((n, ne, ne))
    if not stiffening:
        tensors = (np.zeros((3, ne, ne)), np.zeros((3, ne, ne)), np.zeros((3, 3, ne, ne)))
    elif stiffening_tensors is None:
        tensors = beam_stiffening_tensors(name, s, m, phi)
        loads = node_load_stiffening(segment_geometric_stiffness(s, phi))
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
    if stiffening and load_stiffening is not None:
        loads = _array(name, "load_stiffening", load_stiffening, (n, ne, ne), "(N, ne, ne)")
        if np.abs(loads - loads.transpose(0, 2, 1)).max() > 1e-9 * max(np.abs(loads).max(),
                                                                        1e-300):
            raise ModelError(f"flexible body '{name}': load_stiffening must be symmetric in "
                             "its last two axes")
    inv.update(Ke=K, De=D, Ka=tensors[0], Kalpha=tensors[1], Komega=tensors[2],
               Kw=stiffening_weights(*tensors))
    layout = invariant_layout(ne)
    packed = np.empty(layout["size"][0])
    for field in INVARIANT_FIELDS:
        o, shape = layout[field]
        packed[o:o + int(np.prod(shape))] = np.asarray(inv[field], dtype=float).ravel()
    loads = np.ascontiguousarray(loads, dtype=float)
    for a in (s, m, J, phi, psi, K, D, packed, loads):
        a.setflags(write=False)
    return FlexibleBodyData(name=name, positions=s, masses=m, inertias=J, phi=phi, psi=psi,
                            stiffness=K, damping=D, mode_names=names,
                            stiffening=bool(stiffening), packed=packed,
                            load_stiffening=loads)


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
        stiffening_tensors=beam.stiffening_tensors() if stiffening else None,
        load_stiffening=beam.load_stiffening() if stiffening else None)
