"""The elements of a model: bodies, points and force elements, with the checks of their data.

Plain records that :class:`~mbs.core.model.Model` creates and
:func:`~mbs.core.compiled.compile_model` reads. Units are SI: kg, m, s, N, N·m, rad.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..base.errors import ModelError
from .joints import Joint

WORLD = "world"


def as_vector(value, n: int, what: str) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ModelError(f"{what} must be numeric, got {value!r}") from None
    if a.shape == () and n > 1:
        a = np.full(n, float(a))
    if a.shape != (n,):
        raise ModelError(f"{what} must have {n} components, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ModelError(f"{what} must be finite (no NaN or inf), got {a.tolist()}")
    return a


def as_rotation(value, what: str) -> np.ndarray:
    if value is None:
        return np.eye(3)
    r = np.asarray(value, dtype=float)
    if r.shape != (3, 3) or not np.all(np.isfinite(r)):
        raise ModelError(f"{what} must be a finite 3×3 rotation matrix, got shape {r.shape}")
    if np.abs(r.T @ r - np.eye(3)).max() > 1e-9 or np.linalg.det(r) < 0:
        raise ModelError(f"{what} is not a proper rotation matrix (Rᵀ·R = I, det R = +1)")
    return r


def check_inertia(inertia: np.ndarray, what: str) -> np.ndarray:
    """Validate a 3×3 inertia tensor: finite, symmetric, positive semi-definite, and its
    principal moments satisfying the triangle inequality (I1 + I2 ≥ I3 and permutations)."""
    j = np.asarray(inertia, dtype=float)
    if j.shape == (3,):
        j = np.diag(j)
    if j.shape != (3, 3):
        raise ModelError(f"{what}: inertia must be 3×3 (or 3 principal moments), got {j.shape}")
    if not np.all(np.isfinite(j)):
        raise ModelError(f"{what}: inertia must be finite, got {j.tolist()}")
    scale = max(np.abs(j).max(), 1e-300)
    if np.abs(j - j.T).max() > 1e-9 * scale:
        raise ModelError(f"{what}: inertia must be symmetric, got {j.tolist()}")
    j = 0.5 * (j + j.T)
    p = np.linalg.eigvalsh(j)
    if p[0] < -1e-12 * scale:
        raise ModelError(
            f"{what}: inertia is not positive semi-definite (principal moments {p.tolist()})"
        )
    if p[0] + p[1] < p[2] * (1.0 - 1e-9) - 1e-12 * scale:
        raise ModelError(
            f"{what}: principal moments {p.tolist()} violate the triangle inequality "
            "I1 + I2 ≥ I3 (no real mass distribution has them; a thin disc of polar moment J "
            "has J/2 about its diameters, and a rotor inertia about a joint axis alone is the "
            "joint's armature=...)"
        )
    return j


@dataclass
class Body:
    """A rigid body. ``com`` is the mass centre in the body frame [m]; ``inertia`` is about the
    mass centre in body axes [kg·m²]. The body frame is placed by ``joint`` relative to a marker
    on ``parent`` at ``at`` [m] (parent frame) with orientation ``orientation`` (marker → parent).
    """

    name: str
    mass: float
    com: np.ndarray
    inertia: np.ndarray
    parent: str
    joint: Joint
    at: np.ndarray
    orientation: np.ndarray
    parent_node: int | None = None
    flex: object = None  # mbs.flexible.FlexibleBodyData for a flexible body

    @property
    def n_modes(self) -> int:
        return 0 if self.flex is None else self.flex.n_modes


@dataclass
class Point:
    """A named point fixed on a body (body-frame position [m])."""

    name: str
    body: str
    position: np.ndarray


@dataclass
class SpringDamper:
    """Linear 3-D spring–damper from point ``a`` to point ``b``.

    With Δ = r_b − r_a expressed in ``frame`` axes ("world", or "a": the axes of the body of
    point a), the force on b is −(K·(Δ − Δ0) + D·Δ̇) (K, D diagonal, per axis) and the opposite
    force acts on a; in frame "a" the reaction torque Δ × f keeps the element conservative.
    """

    name: str
    point_a: str
    point_b: str
    stiffness: np.ndarray
    damping: np.ndarray
    rest: np.ndarray
    frame: str


@dataclass
class CoordinateSpring:
    """Spring–damper on one coordinate: Q = −k·(q − q0) − d·q̇ [N or N·m]."""

    name: str
    coord: str
    stiffness: float
    damping: float
    rest: float


@dataclass
class CoordinateForce:
    """A force law on one coordinate, polynomial in its rate: Q = Σ c_i·q̇^i.

    The paper's drive M_d(Ω) − M_c(Ω) = M0 − 12·Ω − 0.5·Ω² (Eq. 9) is ``coeffs=(M0, -12, -0.5)``.
    """

    name: str
    coord: str
    coeffs: np.ndarray
