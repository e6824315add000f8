"""Static equilibrium of a compiled model, and its linearization there.

With the free velocities ``v_F = 0`` (or some free coordinates turning at given ``speeds``) and
the prescribed coordinates on their laws (or at the values of ``prescribed``), an equilibrium is
a position ``q_F*`` of the free coordinates at which the free accelerations vanish,

    q̈_F(q_F*) = M_FF⁻¹·(S_F − B_F − M_FP·q̈_P) = 0   ⇔   S_F − B_F − M_FP·q̈_P = 0,

the generalized forces in balance (``M_FF`` is regular). With a prescribed rotor azimuth and
speed ``{"rotor_angle": (ψ, Ω, 0)}`` the centrifugal loads are in ``B_F``: the equilibrium at a
constant rotor speed, the blades deflected by them.

:func:`static_equilibrium` solves it by Newton's method, ``J·Δq = −q̈_F`` with the Jacobian
``J = ∂q̈_F/∂q_F`` by the central differences of :func:`mbs.analysis.linearize.linearize`, each
step a least-squares, minimum-norm solution (singular directions are not followed) shortened
by a backtracking line search until ``‖q̈_F‖₂`` decreases (Armijo). A coordinate without a
restoring stiffness — its column of ``J`` is zero to ``cyclic_tol·max|J|`` at the start, a free
rotor azimuth for one — has no equilibrium position: it is held at its initial value and
reported in :attr:`Equilibrium.held` (it still has to be in balance: a free rotor with a net
torque has no equilibrium). So are the coordinates given a speed in ``speeds``.
:func:`linearize_at_equilibrium` solves, then linearizes at the equilibrium.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..base.errors import ModelError
from ..core.compiled import CompiledModel
from .linearize import LinearModel, _accelerations, _differences, _operating_point, linearize

__all__ = ["Equilibrium", "linearize_at_equilibrium", "static_equilibrium"]

#: :attr:`Equilibrium.status` codes.
CONVERGED, MAX_ITERATIONS, STALLED = 0, 1, 2


@dataclass(frozen=True)
class Equilibrium:
    """Result of :func:`static_equilibrium`, in the manner of ``scipy.optimize.OptimizeResult``.

    Attributes:
        q: (nq,) positions at the equilibrium (prescribed entries from their laws or
            ``prescribed``; held coordinates at their initial value).
        v: (nv,) velocities there: 0 for the free coordinates except those of ``speeds``,
            the prescribed ones from their laws.
        success: whether ``residual ≤ tol``.
        status: 0 converged, 1 ``max_iter`` reached, 2 no step decreased the residual.
        message: what happened, in words.
        iterations: Newton iterations done.
        residual: ``max |q̈_F|`` at ``q`` [1/s² in the coordinates' units: m/s², rad/s², …].
        held: names of the free coordinates held at their initial value (no restoring
            stiffness, or a speed of ``speeds``).
        worst: name of the free coordinate with the largest ``|q̈|``.
        qdd: (n,) free accelerations at ``q``, in the order of ``coord_names``.
        coord_names: the n free coordinate names.
    """

    q: NDArray
    v: NDArray
    success: bool
    status: int
    message: str
    iterations: int
    residual: float
    held: list[str]
    worst: str
    qdd: NDArray
    coord_names: list[str]


def _speeds(cm: CompiledModel, v: NDArray, speeds: Mapping[str, float] | None) -> list[int]:
    """Set the free velocities to zero, then those of ``speeds``; their free indices."""
    fv = cm.arrays.free_v
    names = [cm.v_names[i] for i in fv]
    v[fv] = 0.0
    turning = []
    for name, value in (speeds or {}).items():
        if name not in names:
            raise ModelError(f"static_equilibrium: speeds={{{name!r}: …}} is not a free "
                             f"coordinate. Valid names: {names}")
        w = float(value)
        if not np.isfinite(w):
            raise ModelError(f"static_equilibrium: speeds[{name!r}] must be finite, got {value!r}")
        v[fv[names.index(name)]] = w
        turning.append(names.index(name))
    return turning


def static_equilibrium(cm: CompiledModel, q0: ArrayLike | None = None, *, t: float = 0.0,
                       prescribed: Mapping[str, Sequence[float]] | None = None,
                       speeds: Mapping[str, float] | None = None, tol: float = 1e-8,
                       max_iter: int = 50, eps: float = 1e-6, cyclic_tol: float = 1e-9,
                       raise_on_failure: bool = True) -> Equilibrium:
    """The positions of the free coordinates at which their accelerations vanish (module
    docstring).

    Args:
        cm: a compiled model with scalar free coordinates (as :func:`linearize`).
        q0: (nq,) initial guess; default ``cm.q0``. It selects the equilibrium found (an
            inverted pendulum has several) and the values of the held coordinates.
        t: time [s] at which the laws and time-dependent forces are taken.
        prescribed: optional ``{name: (q, q̇, q̈)}`` overriding the laws of prescribed
            coordinates (e.g. a rotor azimuth and constant speed ``(ψ, Ω, 0)``).
        speeds: optional ``{free coordinate: q̇}``: free coordinates turning at a constant
            rate (a free rotor at speed Ω; its drive must balance the resistance there); held
            at their initial position. The other free velocities are 0.
        tol: convergence: ``max |q̈_F| ≤ tol`` [1/s², the coordinates' units].
        max_iter: the most Newton iterations.
        eps: relative finite-difference step of the Jacobian (as in :func:`linearize`).
        cyclic_tol: a coordinate whose column of ``∂q̈_F/∂q_F`` is at most ``cyclic_tol`` times
            the largest entry at ``q0`` is cyclic and held.
        raise_on_failure: raise a ``ModelError`` when it does not converge (default); with
            ``False`` the :class:`Equilibrium` says so (``success``, ``status``, ``message``).

    Returns:
        The :class:`Equilibrium`.
    """
    t = float(t)
    tol = float(tol)
    if not (np.isfinite(tol) and tol > 0.0):
        raise ModelError(f"static_equilibrium: tol must be a positive number, got {tol}")
    if isinstance(max_iter, bool) or not isinstance(max_iter, (int, np.integer)) or max_iter < 1:
        raise ModelError(f"static_equilibrium: max_iter must be an integer ≥ 1, got {max_iter!r}")
    cyclic_tol = float(cyclic_tol)
    if not (np.isfinite(cyclic_tol) and 0.0 <= cyclic_tol < 1.0):
        raise ModelError(f"static_equilibrium: cyclic_tol must lie in [0, 1), got {cyclic_tol}")
    ws, q, v, u, fq, eps = _operating_point(cm, q0, None, t, prescribed, eps,
                                            "static_equilibrium")
    names = [cm.v_names[i] for i in cm.arrays.free_v]
    turning = _speeds(cm, v, speeds)

    def residual(x: NDArray) -> NDArray:
        return _accelerations(cm, ws, t, x, v, u)[0]

    r = residual(q)
    held = sorted(set(turning))
    moving = np.array([j for j in range(len(names)) if j not in held], dtype=np.int64)
    status, iterations = MAX_ITERATIONS, 0
    for iterations in range(1, int(max_iter) + 1):
        if np.abs(r).max(initial=0.0) <= tol:
            status, iterations = CONVERGED, iterations - 1
            break
        J = _differences(cm, ws, t, q, v, u, "q", fq[moving], eps)[0]
        if iterations == 1:
            scale = np.abs(J).max(initial=0.0)
            cyclic = [j for j in range(moving.size)
                      if np.abs(J[:, j]).max(initial=0.0) <= cyclic_tol * scale]
            held = sorted(held + [int(moving[j]) for j in cyclic])
            J = np.delete(J, cyclic, axis=1)
            moving = np.delete(moving, cyclic)
            if moving.size == 0:
                status = STALLED
                break
        step = np.linalg.lstsq(J, -r, rcond=None)[0]
        norm0 = float(np.linalg.norm(r))
        alpha = 1.0
        for _ in range(30):  # backtracking: halve the step until ‖q̈‖ decreases (Armijo)
            trial = q.copy()
            trial[fq[moving]] += alpha * step
            r_trial = residual(trial)
            if np.all(np.isfinite(r_trial)) and \
                    np.linalg.norm(r_trial) <= (1.0 - 1e-4 * alpha) * norm0:
                break
            alpha *= 0.5
        else:
            status = STALLED
            break
        q, r = trial, r_trial
    else:
        if np.abs(r).max(initial=0.0) <= tol:
            status = CONVERGED
    res = float(np.abs(r).max(initial=0.0))
    worst = names[int(np.argmax(np.abs(r)))] if names else ""
    held_names = [names[j] for j in held]
    if status == CONVERGED:
        message = (f"converged in {iterations} iterations: max |q̈| = {res:.3g} ≤ tol = {tol:g}"
                   + (f"; held: {held_names}" if held_names else ""))
    else:
        why = (f"max_iter = {max_iter} iterations reached" if status == MAX_ITERATIONS
               else "every free coordinate is held" if len(held) == len(names)
               else "no Newton step decreased the residual")
        message = (f"static_equilibrium: model '{cm.name}' did not converge ({why}; "
                   f"{iterations} iterations): max |q̈| = {res:.3g} > tol = {tol:g}, largest "
                   f"on '{worst}'; held (no restoring stiffness or a given speed): "
                   f"{held_names}. Try a closer initial guess q0, more iterations (max_iter), "
                   f"a larger tol; a coordinate that cannot be in balance (a free rotor under a "
                   f"net torque) must be prescribed or given a speed at which it balances")
    result = Equilibrium(q=q, v=v, success=status == CONVERGED, status=status, message=message,
                         iterations=iterations, residual=res, held=held_names, worst=worst,
                         qdd=r, coord_names=names)
    if raise_on_failure and not result.success:
        raise ModelError(message)
    return result


def linearize_at_equilibrium(cm: CompiledModel, q0: ArrayLike | None = None, *,
                             t: float = 0.0,
                             prescribed: Mapping[str, Sequence[float]] | None = None,
                             speeds: Mapping[str, float] | None = None, tol: float = 1e-8,
                             max_iter: int = 50, eps: float = 1e-6) -> LinearModel:
    """:func:`static_equilibrium` (it raises when that does not converge), then
    :func:`linearize` at the equilibrium found, with the same ``t``, ``prescribed`` and
    ``eps``: the :class:`LinearModel` there (its ``qdd`` at most ``tol``). Its modes report
    held cyclic coordinates as rigid-body modes (:func:`mbs.analysis.linearize.modes`)."""
    eq = static_equilibrium(cm, q0, t=t, prescribed=prescribed, speeds=speeds, tol=tol,
                            max_iter=max_iter, eps=eps)
    return linearize(cm, eq.q, eq.v, t, eps, prescribed=prescribed)
