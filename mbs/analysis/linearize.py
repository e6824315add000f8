"""Linearization about an operating point: state matrices, modes, MAC, multi-blade coordinates.

For a compiled model with free coordinates ``q_F`` (velocities ``v_F``, with ``q̇_F = v_F``) and
prescribed coordinates ``q_P`` whose motion is an input, the equations of motion (Eq. 13)

    M_FF·q̈_F = S_F − B_F − M_FP·q̈_P,     S_P,react = M_PF·q̈_F + M_PP·q̈_P + B_P − S_P

define ``q̈_F = f(t, q_F, v_F; q_P, q̇_P, q̈_P)``. :func:`linearize` differentiates it by central
differences about ``(t, q, v)`` and returns the state-space model of ``x = [q_F; v_F]``,

    ẋ = A·x + B·u + B_q·u_q + B_v·u_v,     A = [[0, I], [∂f/∂q_F, ∂f/∂v_F]],

with ``u = q̈_P`` (the input matrix from the prescribed accelerations, e.g. a ground
acceleration), ``u_q = q_P`` and ``u_v = q̇_P``; and the linearized reactions
``S_P,react ≈ C_reaction·x + D_reaction·u + D_reaction_q·u_q + D_reaction_v·u_v`` (e.g. base shear
from ground acceleration). The second-order form is ``q̈ + G·q̇ + K·q = …`` with the
*mass-normalized* ``K = −∂f/∂q_F`` and ``G = −∂f/∂v_F`` (:attr:`LinearModel.stiffness`,
:attr:`LinearModel.damping`); ``M_FF`` is kept as :attr:`LinearModel.mass`.

The right-hand side is the engine's compiled one: ``M``, ``B``, ``S`` from the numba kernel
:func:`mbs.core.kernels.equation_terms` (user forces added), the partitioned solve of Eq. 13 as in
the integrators; at the operating point it equals :func:`mbs.core.entry.evaluate` to round-off. The
geometric stiffening of flexible bodies is evaluated with the prescribed accelerations of the
operating point (as in the integrators), so the input matrices include its dependence on them.

:func:`modes` gives the eigenvalues ``λ`` of ``A`` as natural frequencies ``ω = |λ|`` [rad/s] and
``f = ω/2π`` [Hz], damping ratios ``ζ = −Re λ/|λ|`` and mode shapes; :func:`mac` the modal
assurance criterion, :func:`track_modes` orders modes along a parameter sweep by MAC;
:func:`frequency_response` evaluates ``H(iω) = C·(iωI − A)⁻¹·B + D``.

Rotors: :func:`mbc_transform` applies the multi-blade coordinate (Coleman) transformation of
Bir (2008) to a state matrix linearized in blade (rotating) coordinates at a rotor azimuth and
speed, and :func:`mbc_average` averages it over azimuth. For ``N ≥ 3`` identical blades at
azimuths ``ψ_k = ψ + 2π(k−1)/N`` the blade coordinate ``q_k`` becomes

    q_k = q_0 + Σ_{n=1}^{⌊(N−1)/2⌋} (q_nc·cos nψ_k + q_ns·sin nψ_k) [+ q_d·(−1)^k for even N],

i.e. ``q = T(ψ)·z``. With the rotor spinning at constant ``Ω`` (``ψ̇ = Ω``),
``q̇ = T·ż + Ω·T'·z`` and ``q̈ = T·z̈ + 2Ω·T'·ż + Ω²·T''·z``, so ``q̈ = K_q·q + K_v·q̇`` becomes

    z̈ = T⁻¹·[(K_q·T + Ω·K_v·T' − Ω²·T'')·z + (K_v·T − 2Ω·T')·ż].

When the blades are identical and couple to the fixed system through first harmonics of their
azimuth (a linear structural model of a rotor on a tower, isotropic or not) the result does not
depend on ``ψ``: the system is time-invariant in these coordinates. Unequal blades, or
couplings with higher harmonics (gravity, wind shear, large deflections), leave periodic terms
(multiples of NP for an isotropic rotor), which the azimuth average removes (Bir,
*Multi-blade coordinate transformation and its application to wind turbine analysis*, AIAA
2008-1300; Coleman & Feingold, NACA TR-1351, 1958).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import null_space
from scipy.optimize import linear_sum_assignment

from ..base.checks import state_vector
from ..base.codes import OK
from ..base.errors import ModelError
from ..core.compiled import CompiledModel
from ..core.entry import evaluate

__all__ = [
    "LinearModel",
    "MBCModel",
    "Modes",
    "frequency_response",
    "linearize",
    "mac",
    "mbc_average",
    "mbc_transform",
    "modes",
    "rigid_body_shapes",
    "track_modes",
]


@dataclass(frozen=True)
class LinearModel:
    """A model linearized about an operating point (see the module docstring).

    Attributes:
        A: (2n, 2n) state matrix of ``x = [q_F; v_F]`` (n free coordinates).
        B: (2n, nP) input matrix from the prescribed accelerations ``q̈_P``.
        B_q: (2n, nP) input matrix from the prescribed positions ``q_P``.
        B_v: (2n, nP) input matrix from the prescribed rates ``q̇_P``.
        C_reaction: (nP, 2n) reactions of the prescribed coordinates per unit state.
        D_reaction: (nP, nP) reactions per unit ``q̈_P``.
        D_reaction_q: (nP, nP) reactions per unit ``q_P``.
        D_reaction_v: (nP, nP) reactions per unit ``q̇_P``.
        mass: (n, n) ``M_FF`` at the operating point.
        coord_names: the n free (velocity) coordinate names, the order of ``q_F`` and ``v_F``.
        input_names: the nP prescribed coordinate names, the order of ``u``.
        t: time of the operating point [s].
        q: (nq,) positions of the operating point (prescribed entries from their laws).
        v: (nv,) velocities of the operating point (prescribed entries from their laws).
        u: (nP,) prescribed accelerations of the operating point.
        qdd: (n,) free accelerations at the operating point (zero at an equilibrium).
        reaction: (nP,) reactions at the operating point.
        eps: the relative finite-difference step used.
    """

    A: NDArray
    B: NDArray
    B_q: NDArray
    B_v: NDArray
    C_reaction: NDArray
    D_reaction: NDArray
    D_reaction_q: NDArray
    D_reaction_v: NDArray
    mass: NDArray
    coord_names: list[str]
    input_names: list[str]
    t: float
    q: NDArray
    v: NDArray
    u: NDArray
    qdd: NDArray
    reaction: NDArray
    eps: float

    @property
    def n(self) -> int:
        """Number of free coordinates."""
        return len(self.coord_names)

    @property
    def state_names(self) -> list[str]:
        """Names of the 2n states: the coordinates, then their rates (suffix ``'``)."""
        return list(self.coord_names) + [f"{c}'" for c in self.coord_names]

    @property
    def stiffness(self) -> NDArray:
        """Mass-normalized stiffness ``K = −∂q̈_F/∂q_F`` (n × n) [1/s²]."""
        return -self.A[self.n:, :self.n]

    @property
    def damping(self) -> NDArray:
        """Mass-normalized damping and gyroscopic matrix ``G = −∂q̈_F/∂v_F`` (n × n) [1/s]."""
        return -self.A[self.n:, self.n:]

    def coordinate_index(self, name: str) -> int:
        """Index of free coordinate ``name`` in ``q_F``."""
        if name not in self.coord_names:
            raise KeyError(f"Invalid free coordinate {name!r}. Valid names: {self.coord_names}")
        return self.coord_names.index(name)

    def input_index(self, name: str) -> int:
        """Index of prescribed coordinate ``name`` in ``u``."""
        if name not in self.input_names:
            raise KeyError(f"Invalid prescribed coordinate {name!r}. "
                           f"Valid names: {self.input_names}")
        return self.input_names.index(name)

    def output_matrix(self, weights: Mapping[str, float], derivative: int = 0) -> NDArray:
        """A (1, 2n) output row ``y = Σ w_c·q_c`` (``derivative=0``) or ``Σ w_c·q̇_c`` (1)."""
        if derivative not in (0, 1):
            raise ValueError(f"derivative must be 0 or 1, got {derivative!r}")
        C = np.zeros((1, 2 * self.n))
        for name, w in weights.items():
            C[0, derivative * self.n + self.coordinate_index(name)] += float(w)
        return C


@dataclass(frozen=True)
class Modes:
    """Eigen-solution of a state matrix (:func:`modes`), one entry per mode, by ascending ``ω``.

    Attributes:
        eigenvalues: (k,) complex ``λ`` with ``Im λ ≥ 0`` (one of each conjugate pair).
        omega: (k,) natural frequencies ``|λ|`` [rad/s].
        frequency: (k,) natural frequencies ``|λ|/2π`` [Hz].
        damped_omega: (k,) damped frequencies ``Im λ`` [rad/s] (0 for a real eigenvalue).
        damping_ratio: (k,) ``−Re λ/|λ|`` (1 or more for real eigenvalues; negative: unstable).
        shapes: (n, k) complex mode shapes (the coordinate part of the eigenvectors), each
            scaled so that its largest component is 1.
        names: the n coordinate names of the shape rows.
        rigid_shapes: (n, r) real shapes of the rigid-body (zero-stiffness) motions, a basis of
            the null space of ``K`` (each scaled so that its largest component is 1); they are
            not among the k modes. (n, 0) when there is none.
        rigid_eigenvalues: (r,) the eigenvalues ``λ`` [1/s] of the rigid-body velocities: 0
            when nothing damps them, ``−c/J`` for a rotor with a speed-proportional torque
            ``−c·ψ̇``. Each rigid motion accounts for the eigenvalue 0 of its position and this
            one of its velocity.
    """

    eigenvalues: NDArray
    omega: NDArray
    frequency: NDArray
    damped_omega: NDArray
    damping_ratio: NDArray
    shapes: NDArray
    names: list[str]
    rigid_shapes: NDArray = field(default_factory=lambda: np.zeros((0, 0)))
    rigid_eigenvalues: NDArray = field(default_factory=lambda: np.zeros(0, dtype=complex))

    def __len__(self) -> int:
        return int(self.omega.size)

    @property
    def rigid(self) -> int:
        """Number r of rigid-body (zero-stiffness) modes, frequency 0, not counted in ``len``."""
        return int(self.rigid_shapes.shape[1]) if self.rigid_shapes.ndim == 2 else 0


@dataclass(frozen=True)
class MBCModel:
    """A state matrix in multi-blade coordinates (:func:`mbc_transform`, :func:`mbc_average`).

    Attributes:
        A: (2n, 2n) state matrix of ``[z; ż]``.
        B: (2n, nu) input matrix (acceleration inputs), or an empty (2n, 0) array.
        names: the n coordinate names: the non-blade coordinates in their order, then for each
            blade coordinate ``j`` (named after blade 1's) ``j@0`` (collective), ``j@1c``,
            ``j@1s`` (first cyclic, cosine and sine), … and ``j@d`` (differential, even N).
        T: (n, n) the transformation ``q = T·z`` at the azimuth used (for an average: ψ = 0).
        mass: (n, n) ``Tᵀ·M·T``, the mass matrix in the new coordinates (to weigh shapes).
    """

    A: NDArray
    B: NDArray
    names: list[str]
    T: NDArray
    mass: NDArray


# --------------------------------------------------------------------------------------------
# Linearization
# --------------------------------------------------------------------------------------------
def _accelerations(cm: CompiledModel, ws, t: float, q: NDArray, v: NDArray,
                   u: NDArray) -> tuple[NDArray, NDArray]:
    """``q̈_F`` and the reactions at ``(t, q, v)`` with prescribed accelerations ``u`` (Eq. 13):
    the compiled ``M``, ``B``, ``S`` plus user forces, then the partitioned solve."""
    a = cm.arrays
    fv, pv = a.free_v, a.presc_v
    for k in range(pv.size):
        ws.qdd[pv[k]] = u[k]  # the flexible bodies' stiffening reads the prescribed q̈
    evaluate(cm, ws, t, q, v, terms_only=True)
    S = ws.S.copy()
    if cm.user_force is not None:
        cm.user_force(float(t), ws.q, ws.v, S)
    M = ws.M
    rhs = S[fv] - ws.B[fv] - M[np.ix_(fv, pv)] @ u
    try:
        L = np.linalg.cholesky(M[np.ix_(fv, fv)])
    except np.linalg.LinAlgError:
        raise ModelError(f"linearize: the mass matrix of the free coordinates of model "
                         f"'{cm.name}' is not positive definite at t = {t} s") from None
    qdd = np.linalg.solve(L.T, np.linalg.solve(L, rhs))
    reaction = M[np.ix_(pv, fv)] @ qdd + M[np.ix_(pv, pv)] @ u + ws.B[pv] - S[pv]
    return qdd, reaction


def _operating_point(cm: CompiledModel, q: ArrayLike | None, v: ArrayLike | None, t: float,
                     prescribed: Mapping[str, Sequence[float]] | None, eps: float, who: str):
    """Check ``cm``, the relative step ``eps`` and the state, evaluate the prescribed laws at
    ``t`` and apply the ``prescribed`` overrides: returns ``(workspace, q, v, u, fq, eps)``,
    ``fq`` the position index of each free velocity coordinate. Errors start with ``who``."""
    if not isinstance(cm, CompiledModel):
        raise ModelError(f"{who}: cm must be a compiled model (Model.compile()), "
                         f"got {type(cm).__name__}")
    eps = float(eps)
    if not (np.isfinite(eps) and 0.0 < eps < 1e-1):
        raise ModelError(f"{who}: eps must be a relative step in (0, 0.1), got {eps}")
    a = cm.arrays
    fv, pv, pq = a.free_v, a.presc_v, a.presc_q
    q_of_v = {int(sv): int(sq) for sq, sv in zip(a.scal_q, a.scal_v)}
    quaternion_free = [cm.v_names[i] for i in fv if int(i) not in q_of_v]
    if quaternion_free:
        raise ModelError(f"{who}: free coordinates {quaternion_free} belong to a free joint "
                         f"(unit quaternion); {who} supports scalar coordinates only — "
                         "describe that body with prismatic and revolute joints")
    q = cm.q0.copy() if q is None else state_vector(q, cm.q_names, f"{who}: q")
    v = cm.v0.copy() if v is None else state_vector(v, cm.v_names, f"{who}: v")
    ws = cm.new_workspace()
    status = evaluate(cm, ws, t, q, v)
    if status != OK:
        raise ModelError(f"{who}: model '{cm.name}' cannot be evaluated at t = {t} s "
                         f"(status {status}: singular mass matrix or non-finite state)")
    q = ws.q.copy()  # prescribed entries now on their laws
    v = ws.v.copy()
    u = ws.qdd[pv].copy()
    for name, value in (prescribed or {}).items():
        if name not in cm.prescribed_names:
            raise ModelError(f"{who}: prescribed={{{name!r}: …}} is not a prescribed "
                             f"coordinate. Valid names: {cm.prescribed_names}")
        vals = np.asarray(value, dtype=float)
        if vals.shape != (3,) or not np.all(np.isfinite(vals)):
            raise ModelError(f"{who}: prescribed[{name!r}] must be 3 finite numbers "
                             f"(q, q̇, q̈), got {value!r}")
        k = cm.prescribed_names.index(name)
        q[pq[k]], v[pv[k]], u[k] = vals
    fq = np.array([q_of_v[int(i)] for i in fv], dtype=np.int64)
    return ws, q, v, u, fq, eps


def _differences(cm: CompiledModel, ws, t: float, q: NDArray, v: NDArray, u: NDArray,
                 kind: str, indices: NDArray, eps: float) -> tuple[NDArray, NDArray]:
    """Central differences of ``q̈_F`` and of the reactions with respect to the entries
    ``indices`` of ``q``, ``v`` or ``u`` (``kind``), each perturbed by ``±eps·max(1, |x|)``."""
    a = cm.arrays
    dq = np.zeros((a.free_v.size, indices.size))
    dr = np.zeros((a.presc_v.size, indices.size))
    for j, idx in enumerate(indices):
        base = {"q": q, "v": v, "u": u}[kind]
        h = eps * max(1.0, abs(base[idx]))
        out = []
        for sign in (1.0, -1.0):
            qq, vv, uu = q.copy(), v.copy(), u.copy()
            {"q": qq, "v": vv, "u": uu}[kind][idx] += sign * h
            out.append(_accelerations(cm, ws, t, qq, vv, uu))
        dq[:, j] = (out[0][0] - out[1][0]) / (2.0 * h)
        dr[:, j] = (out[0][1] - out[1][1]) / (2.0 * h)
    return dq, dr


def linearize(cm: CompiledModel, q: ArrayLike | None = None, v: ArrayLike | None = None,
              t: float = 0.0, eps: float = 1e-6, *,
              prescribed: Mapping[str, Sequence[float]] | None = None) -> LinearModel:
    """Linearize compiled model ``cm`` about ``(t, q, v)`` by central differences.

    Args:
        cm: a compiled model (``Model.compile()``) whose free coordinates are scalar (no free
            joint among them: their quaternions have no additive perturbation).
        q: (nq,) positions; default ``cm.q0``. Entries of prescribed coordinates are replaced
            by their laws at ``t`` (or by ``prescribed``).
        v: (nv,) velocities; default ``cm.v0``; prescribed entries likewise.
        t: time of the operating point [s] (the laws and time-dependent forces are taken there).
        eps: relative step: coordinate ``x_j`` is perturbed by ``±eps·max(1, |x_j|)``.
        prescribed: optional ``{name: (q, q̇, q̈)}`` overriding the laws of prescribed
            coordinates at the operating point (e.g. a rotor azimuth and speed).

    Returns:
        The :class:`LinearModel`. Its ``qdd`` is the free acceleration at the operating point:
        zero at an equilibrium; otherwise the linearization is about a non-equilibrium state.
        :func:`mbs.analysis.equilibrium.linearize_at_equilibrium` finds the static equilibrium
        first.
    """
    t = float(t)
    ws, q, v, u, fq, eps = _operating_point(cm, q, v, t, prescribed, eps, "linearize")
    a = cm.arrays
    fv, pv, pq = a.free_v, a.presc_v, a.presc_q
    qdd0, reac0 = _accelerations(cm, ws, t, q, v, u)
    mass = ws.M[np.ix_(fv, fv)].copy()
    n, npr = fv.size, pv.size

    def columns(kind: str, indices: NDArray) -> tuple[NDArray, NDArray]:
        return _differences(cm, ws, t, q, v, u, kind, indices, eps)

    Kq, Rq = columns("q", fq)
    Kv, Rv = columns("v", fv)
    Bu, Du = columns("u", np.arange(npr))
    Bq, Dq = columns("q", pq)
    Bv, Dv = columns("v", pv)
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = Kq
    A[n:, n:] = Kv

    def lower(X: NDArray) -> NDArray:
        return np.vstack([np.zeros((n, X.shape[1])), X])

    return LinearModel(
        A=A, B=lower(Bu), B_q=lower(Bq), B_v=lower(Bv), C_reaction=np.hstack([Rq, Rv]),
        D_reaction=Du, D_reaction_q=Dq, D_reaction_v=Dv, mass=mass,
        coord_names=[cm.v_names[i] for i in fv], input_names=list(cm.prescribed_names),
        t=t, q=q, v=v, u=u, qdd=qdd0, reaction=reac0, eps=eps)


# --------------------------------------------------------------------------------------------
# Modes, MAC, frequency response
# --------------------------------------------------------------------------------------------
def _state_matrix(system: LinearModel | MBCModel | ArrayLike
                  ) -> tuple[NDArray, list[str], NDArray]:
    """The state matrix, the coordinate names and the mass matrix (the identity for a bare
    matrix) of ``system``."""
    if isinstance(system, (LinearModel, MBCModel)):
        A = system.A
        names = list(system.coord_names if isinstance(system, LinearModel) else system.names)
        mass = np.asarray(system.mass, dtype=float)
    else:
        A = np.asarray(system, dtype=float)
        names = []
        mass = None
    if A.ndim != 2 or A.shape[0] != A.shape[1] or A.shape[0] % 2:
        raise ModelError(f"modes: the state matrix must be square of even size 2n, "
                         f"got shape {A.shape}")
    if not np.all(np.isfinite(A)):
        raise ModelError("modes: the state matrix must be finite")
    n = A.shape[0] // 2
    if not names:
        names = [f"q{i + 1}" for i in range(n)]
    if mass is None or mass.shape != (n, n):
        mass = np.eye(n)
    return A, names, mass


def rigid_body_shapes(stiffness: ArrayLike, rtol: float = 1e-9,
                      mass: ArrayLike | None = None) -> NDArray:
    """An orthonormal basis (n × r) of the rigid-body (zero-stiffness) motions of the
    mass-normalized stiffness ``K`` (n × n, ``M⁻¹·K``): its right singular vectors whose
    singular value is at most ``rtol·σ_max`` (all of them when ``K = 0``).

    With the mass matrix ``mass`` given, the test is made on the symmetric form
    ``Lᵀ·K·L⁻ᵀ = L⁻¹·K_phys·L⁻ᵀ`` (``M = L·Lᵀ``), whose singular values are the ``ω²``
    themselves: ``M⁻¹·K`` of a model that mixes coordinates of very different inertia (a
    drivetrain of 4·10⁷ kg·m² beside mass-normalized modes) is far from normal, and its
    smallest singular value can lie orders of magnitude below its smallest ``ω²``.

    A direction ``r`` is rigid when ``‖K·r‖ ≤ rtol·‖K‖₂·‖r‖``: its ``ω²`` is below ``rtol``
    times the largest. The default ``1e-9`` is five times the worst-case central-difference
    noise of :func:`linearize` with its default step (``ε_mach/eps ≈ 2e-10`` relative to
    ``‖K‖``; the noise is usually far smaller) and puts the threshold at ``3e-5·ω_max``
    (1.6 mHz for modes up to 50 Hz): a slower elastic mode counts as rigid.
    """
    K = np.asarray(stiffness, dtype=float)
    if K.ndim != 2 or K.shape[0] != K.shape[1]:
        raise ValueError(f"rigid_body_shapes: the stiffness must be square, got shape {K.shape}")
    rtol = float(rtol)
    if not (np.isfinite(rtol) and 0.0 <= rtol < 1.0):
        raise ValueError(f"rigid_body_shapes: rtol must lie in [0, 1), got {rtol}")
    if K.shape[0] == 0:
        return np.zeros((0, 0))
    if mass is None:
        _, sv, Vt = np.linalg.svd(K)
        return Vt[sv <= rtol * sv[0]].T.copy()
    L = np.linalg.cholesky(np.asarray(mass, dtype=float))
    Ks = L.T @ K @ np.linalg.inv(L).T  # similar to K; = L⁻¹·K_phys·L⁻ᵀ (symmetric if it is)
    _, sv, Vt = np.linalg.svd(Ks)
    Y = Vt[sv <= rtol * sv[0]].T  # null vectors of the symmetric form
    if Y.shape[1] == 0:
        return np.zeros((K.shape[0], 0))
    Q, _ = np.linalg.qr(np.linalg.solve(L.T, Y))  # back to coordinates: q = L⁻ᵀ·y
    return Q


def _deflated_eig(A: NDArray, R: NDArray, mass: NDArray
                  ) -> tuple[NDArray, NDArray, NDArray]:
    """Eigen-solution of ``A = [[0, I], [−K, −G]]`` with the rigid positions ``R`` (n × r,
    orthonormal, ``K·R ≈ 0``) taken out: returns the elastic eigenvalues, their coordinate
    shapes (n × k) and the r eigenvalues of the rigid velocities.

    With ``q = R·a + E·b`` (``E`` spanning the mass-orthogonal complement, ``Rᵀ·M·E = 0``) and
    ``K·R`` set to 0, the positions ``a`` drop out of the equations: the state ``[b; ȧ; ḃ]``
    (dimension 2n − r) holds the remaining roots. Of these, the r whose eigenvectors carry the
    largest share of energy in ``ȧ`` (kinetic ``ȧᴴ·RᵀMR·ȧ`` against that plus ``ḃᴴ·EᵀME·ḃ``
    and ``|bᴴ·EᵀMKE·b|``) are the rigid velocities; without damping on them they are exactly 0
    and decoupled. An elastic shape is ``x = R·ȧ/λ + E·b``."""
    n = A.shape[0] // 2
    r = R.shape[1]
    m = n - r
    K = -A[n:, :n]
    K = K - (K @ R) @ R.T
    G = -A[n:, n:]
    E = null_space(R.T @ mass)
    Q = np.hstack([R, E])
    Qi = np.linalg.inv(Q)
    Kz = Qi @ K @ Q
    Gz = Qi @ G @ Q
    Ar = np.zeros((m + n, m + n))
    Ar[:m, m + r:] = np.eye(m)
    Ar[m:, :m] = -Kz[:, r:]
    Ar[m:, m:] = -Gz
    mu, Y = np.linalg.eig(Ar)
    b, adot, bdot = Y[:m], Y[m:m + r], Y[m + r:]
    Maa, Mbb, Kbb = R.T @ mass @ R, E.T @ mass @ E, E.T @ mass @ K @ E
    ta = np.einsum("ik,ij,jk->k", adot.conj(), Maa, adot).real
    tb = (np.einsum("ik,ij,jk->k", bdot.conj(), Mbb, bdot).real
          + np.abs(np.einsum("ik,ij,jk->k", b.conj(), Kbb, b)))
    share = ta / np.maximum(ta + tb, np.finfo(float).tiny)
    rigid = np.sort(np.argsort(-share, kind="stable")[:r])
    rest = np.setdiff1d(np.arange(mu.size), rigid)
    lam = mu[rest]
    safe = np.where(np.abs(lam) > 0, lam, 1.0)
    X = R @ (adot[:, rest] / safe) + E @ b[:, rest]
    return lam, X, mu[rigid]


def modes(system: LinearModel | MBCModel | ArrayLike, *, min_omega: float = 1e-6,
          rigid_tol: float = 1e-9) -> Modes:
    """Modes of a linear model (or a 2n × 2n state matrix ``[[0, I], [−K, −G]]``).

    Rigid-body motions come first: the null space of the stiffness ``K`` to the relative
    tolerance ``rigid_tol`` (:func:`rigid_body_shapes`: ``ω² ≤ rigid_tol·‖K‖₂``, by default
    well above the finite-difference noise and below any elastic mode) — a free rotor azimuth,
    a body on a joint without a spring. Each is reported once, in
    :attr:`Modes.rigid_shapes` with the eigenvalue of its velocity in
    :attr:`Modes.rigid_eigenvalues`, and not among the modes: both of its roots (the position's
    0 and the velocity's, e.g. ``−c/J`` of a speed-damped rotor) are taken out of the
    eigenproblem (the deflation of ``_deflated_eig``, mass-orthogonal to the rigid shapes), so
    that the noise of a nearly zero column of ``K`` gives no spurious low root. Without
    rigid-body motions the eigenproblem is that of ``A`` as it stands.

    Each conjugate pair ``λ, λ̄`` gives one mode (``Im λ > 0``); real eigenvalues (overdamped
    motion) are kept as modes of their own with ``damped_omega = 0``, except those with
    ``|λ| < min_omega`` [rad/s], which are dropped. The natural frequency is ``ω = |λ|``, the
    damping ratio ``ζ = −Re λ/ω``; for a lightly damped structure ``Im λ = ω·√(1 − ζ²)``.
    Shapes are the coordinate rows of the eigenvectors, each scaled so that its largest
    component is 1.
    """
    A, names, mass = _state_matrix(system)
    n = A.shape[0] // 2
    R = rigid_body_shapes(-A[n:, :n], rigid_tol,
                          mass if isinstance(system, (LinearModel, MBCModel)) else None)
    if R.shape[1]:
        lam, X, rigid_lam = _deflated_eig(A, R, mass)
    else:
        lam, X = np.linalg.eig(A)
        X = X[:n]
        rigid_lam = np.zeros(0, dtype=complex)
    scale = max(np.abs(lam).max(initial=0.0), 1.0)
    tol = 1e-9 * scale
    keep = []
    for i, li in enumerate(lam):
        if abs(li) < min_omega:
            continue
        if li.imag > -tol:  # one of each conjugate pair, and the real eigenvalues
            keep.append(i)
    keep = np.array(keep, dtype=int)
    lam, X = lam[keep], X[:, keep]
    lam = np.where(np.abs(lam.imag) <= tol, lam.real + 0j, lam)
    order = np.argsort(np.abs(lam), kind="stable")
    lam, X = lam[order], X[:, order]
    for k in range(X.shape[1]):
        j = int(np.argmax(np.abs(X[:, k])))
        if abs(X[j, k]) > 0:
            X[:, k] = X[:, k] / X[j, k]
    for k in range(R.shape[1]):
        R[:, k] /= R[int(np.argmax(np.abs(R[:, k]))), k]
    rigid_lam = np.where(np.abs(rigid_lam.imag) <= tol, rigid_lam.real + 0j, rigid_lam)
    omega = np.abs(lam)
    return Modes(eigenvalues=lam, omega=omega, frequency=omega / (2.0 * np.pi),
                 damped_omega=np.abs(lam.imag), damping_ratio=-lam.real / omega,
                 shapes=X, names=names, rigid_shapes=R,
                 rigid_eigenvalues=rigid_lam.astype(complex))


def mac(a: ArrayLike, b: ArrayLike, weight: ArrayLike | None = None) -> NDArray:
    """Modal assurance criterion between the columns of ``a`` (n × k) and ``b`` (n × l):
    ``MAC_ij = |a_iᴴ·W·b_j|² / ((a_iᴴ·W·a_i)·(b_jᴴ·W·b_j))`` with ``W`` = ``weight`` (an
    n × n matrix, or an n-vector for a diagonal; default the identity). 1 for parallel shapes,
    0 for orthogonal ones."""
    a = np.asarray(a, dtype=complex)
    b = np.asarray(b, dtype=complex)
    a = a[:, None] if a.ndim == 1 else a
    b = b[:, None] if b.ndim == 1 else b
    if a.ndim != 2 or b.ndim != 2 or a.shape[0] != b.shape[0]:
        raise ValueError(f"mac: shapes must have the same number of rows, got {a.shape} and "
                         f"{b.shape}")
    if weight is None:
        W = np.eye(a.shape[0])
    else:
        W = np.asarray(weight, dtype=float)
        W = np.diag(W) if W.ndim == 1 else W
    ab = a.conj().T @ W @ b
    aa = np.einsum("ik,ij,jk->k", a.conj(), W, a).real
    bb = np.einsum("ik,ij,jk->k", b.conj(), W, b).real
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.abs(ab) ** 2 / np.outer(aa, bb)
    return np.nan_to_num(out, nan=0.0)


def track_modes(shapes: Sequence[ArrayLike], weight: ArrayLike | None = None) -> list[NDArray]:
    """Order the modes of each step of a sweep so that mode ``j`` follows the same shape.

    ``shapes[s]`` is the (n, k) shape matrix of step ``s`` (same n and k at every step).
    Step 0 keeps its order; each next step is permuted to maximize the sum of MAC values with
    the previous (reordered) step (Hungarian assignment, ``scipy.optimize.linear_sum_assignment``).
    Returns the permutation of each step: ``shapes[s][:, perm[s]]`` is the tracked order.
    """
    perms: list[NDArray] = []
    prev = None
    for s, X in enumerate(shapes):
        X = np.asarray(X)
        if prev is None:
            perm = np.arange(X.shape[1])
        else:
            if X.shape != prev.shape:
                raise ValueError(f"track_modes: step {s} has shapes {X.shape}, step {s - 1} "
                                 f"{prev.shape}")
            m = mac(prev, X, weight)
            _, perm = linear_sum_assignment(-m)
        perms.append(np.asarray(perm))
        prev = X[:, perm]
    return perms


def frequency_response(A: ArrayLike, B: ArrayLike, C: ArrayLike, D: ArrayLike | None,
                       omega: ArrayLike) -> NDArray:
    """``H(iω) = C·(iωI − A)⁻¹·B + D`` at the angular frequencies ``omega`` [rad/s]: an array of
    shape (nω, ny, nu) (complex). ``D`` may be ``None`` (zero)."""
    A = np.asarray(A, dtype=float)
    B = np.atleast_2d(np.asarray(B, dtype=float))
    C = np.atleast_2d(np.asarray(C, dtype=float))
    if B.shape[0] != A.shape[0]:
        B = B.T
    if C.shape[1] != A.shape[0] or B.shape[0] != A.shape[0]:
        raise ValueError(f"frequency_response: shapes do not fit: A {A.shape}, B {B.shape}, "
                         f"C {C.shape}")
    D = np.zeros((C.shape[0], B.shape[1])) if D is None else np.atleast_2d(D)
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    eye = np.eye(A.shape[0])
    out = np.empty((w.size, C.shape[0], B.shape[1]), dtype=complex)
    for k, wk in enumerate(w):
        out[k] = C @ np.linalg.solve(1j * wk * eye - A, B) + D
    return out


# --------------------------------------------------------------------------------------------
# Multi-blade coordinates
# --------------------------------------------------------------------------------------------
def _mbc_columns(n_blades: int) -> list[str]:
    cols = ["0"]
    for h in range(1, (n_blades - 1) // 2 + 1):
        cols += [f"{h}c", f"{h}s"]
    if n_blades % 2 == 0:
        cols.append("d")
    return cols


def _mbc_blocks(azimuths: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    """T1, dT1/dψ, d²T1/dψ² (N × N) for blade azimuths ψ_k (rows: blades)."""
    N = azimuths.size
    T = np.zeros((N, N))
    T2 = np.zeros((N, N))
    T3 = np.zeros((N, N))
    T[:, 0] = 1.0
    col = 1
    for h in range(1, (N - 1) // 2 + 1):
        c, s = np.cos(h * azimuths), np.sin(h * azimuths)
        T[:, col], T[:, col + 1] = c, s
        T2[:, col], T2[:, col + 1] = -h * s, h * c
        T3[:, col], T3[:, col + 1] = -h * h * c, -h * h * s
        col += 2
    if N % 2 == 0:
        T[:, col] = (-1.0) ** np.arange(N)
    return T, T2, T3


def _mbc_layout(n: int, blade_coords: Sequence[Sequence[int]]) -> tuple[list[int], NDArray]:
    N = len(blade_coords)
    if N < 3:
        raise ModelError(f"mbc_transform: needs at least 3 blades, got {N}")
    per = {len(b) for b in blade_coords}
    if len(per) != 1 or 0 in per:
        raise ModelError("mbc_transform: every blade must list the same, non-zero number of "
                         f"coordinates; got {[len(b) for b in blade_coords]}")
    idx = np.array(blade_coords, dtype=int)  # (N, nb)
    if idx.min() < 0 or idx.max() >= n or np.unique(idx).size != idx.size:
        raise ModelError(f"mbc_transform: blade coordinate indices must be distinct, in "
                         f"0..{n - 1}; got {idx.tolist()}")
    fixed = [i for i in range(n) if i not in set(idx.ravel().tolist())]
    return fixed, idx


def _mbc_T(n: int, fixed: list[int], idx: NDArray, azimuths: NDArray
           ) -> tuple[NDArray, NDArray, NDArray]:
    """q = T·z with z = [fixed coordinates; for each blade DOF j: its N MBC coordinates]."""
    N, nb = idx.shape
    T1, T2b, T3b = _mbc_blocks(azimuths)
    T = np.zeros((n, n))
    T2 = np.zeros((n, n))
    T3 = np.zeros((n, n))
    for col, i in enumerate(fixed):
        T[i, col] = 1.0
    col0 = len(fixed)
    for j in range(nb):
        rows = idx[:, j]
        cols = np.arange(col0 + j * N, col0 + (j + 1) * N)
        T[np.ix_(rows, cols)] = T1
        T2[np.ix_(rows, cols)] = T2b
        T3[np.ix_(rows, cols)] = T3b
    return T, T2, T3


def mbc_transform(system: LinearModel | ArrayLike, blade_coords: Sequence[Sequence[int]],
                  azimuth: float, omega: float, *, names: Sequence[str] | None = None,
                  B: ArrayLike | None = None, mass: ArrayLike | None = None) -> MBCModel:
    """The state matrix in multi-blade coordinates at rotor azimuth ``azimuth`` [rad] and speed
    ``omega`` [rad/s] (module docstring).

    Args:
        system: a :class:`LinearModel` (its ``A``, ``B``, ``mass``, names) or a state matrix
            ``[[0, I], [K_q, K_v]]`` of n coordinates.
        blade_coords: for each blade k = 1..N (N ≥ 3, equally spaced, in the sense of
            rotation), the indices of its coordinates among the n, the same DOFs in the same
            order for every blade.
        azimuth: azimuth ψ of blade 1 [rad]; blade k sits at ψ + 2π(k − 1)/N.
        omega: rotor speed Ω [rad/s], constant.
        names: coordinate names (default from ``system`` or ``q1…``).
        B: acceleration input matrix (2n × nu) to transform alongside (default from
            ``system``).
        mass: (n × n) mass matrix for :attr:`MBCModel.mass` (default from ``system``).
    """
    if isinstance(system, LinearModel):
        A = system.A
        names = list(system.coord_names) if names is None else list(names)
        B = system.B if B is None else B
        mass = system.mass if mass is None else mass
    else:
        A = np.asarray(system, dtype=float)
    n2 = A.shape[0]
    if A.shape != (n2, n2) or n2 % 2:
        raise ModelError(f"mbc_transform: the state matrix must be square of even size, got "
                         f"{A.shape}")
    n = n2 // 2
    names = [f"q{i + 1}" for i in range(n)] if names is None else list(names)
    fixed, idx = _mbc_layout(n, blade_coords)
    N = idx.shape[0]
    az = float(azimuth) + 2.0 * np.pi * np.arange(N) / N
    T, T2, T3 = _mbc_T(n, fixed, idx, az)
    Ti = np.linalg.inv(T)
    Om = float(omega)
    Kq, Kv = A[n:, :n], A[n:, n:]
    Anr = np.zeros_like(A)
    Anr[:n, n:] = np.eye(n)
    Anr[n:, :n] = Ti @ (Kq @ T + Om * Kv @ T2 - Om**2 * T3)
    Anr[n:, n:] = Ti @ (Kv @ T - 2.0 * Om * T2)
    if B is None:
        Bnr = np.zeros((n2, 0))
    else:
        B = np.asarray(B, dtype=float)
        Bnr = np.vstack([Ti @ B[:n], Ti @ B[n:]])
    M = np.eye(n) if mass is None else np.asarray(mass, dtype=float)
    cols = _mbc_columns(N)
    new_names = [names[i] for i in fixed]
    for j in range(idx.shape[1]):
        new_names += [f"{names[idx[0, j]]}@{c}" for c in cols]
    return MBCModel(A=Anr, B=Bnr, names=new_names, T=T, mass=T.T @ M @ T)


def mbc_average(models: Sequence[MBCModel]) -> MBCModel:
    """The azimuth average of MBC state matrices computed at equally spaced azimuths (Bir 2008):
    the time-invariant approximation whose eigenvalues give the Campbell diagram."""
    if not models:
        raise ModelError("mbc_average: give at least one MBC model")
    names = models[0].names
    for m in models:
        if m.names != names or m.A.shape != models[0].A.shape:
            raise ModelError("mbc_average: the models differ in coordinates or size")
    A = np.mean([m.A for m in models], axis=0)
    B = np.mean([m.B for m in models], axis=0)
    mass = np.mean([m.mass for m in models], axis=0)
    return MBCModel(A=A, B=B, names=list(names), T=models[0].T, mass=mass)
