"""Joint types of the kinematic tree.

A joint places a child body's frame relative to a marker on its parent (docs/formulation.md,
"Kinematics"): the marker has a fixed offset and orientation in the parent's frame; the joint adds
a relative translation ``d(q)`` (marker axes) and rotation ``R(q)`` (marker → child).

=========  ==========  ==========  ==============================================
joint      positions   velocities  coordinates
=========  ==========  ==========  ==============================================
Fixed      0           0           –
Revolute   1           1           angle [rad] about ``axis``
Prismatic  1           1           displacement [m] along ``axis``
Free       7           6           x, y, z [m] (marker axes), unit quaternion
                                   (w, x, y, z); velocities vx, vy, vz [m/s]
                                   (marker axes) and wx, wy, wz [rad/s] (child axes)
=========  ==========  ==========  ==============================================

The free joint uses a unit quaternion, so it has no singular orientation; its quaternion is
re-normalized after every integration step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..base.checks import finite_scalar
from ..base.codes import FIXED, FREE, PRISMATIC, REVOLUTE
from ..base.errors import ModelError


def _real_vector(value, n: int, what: str, also: str = "") -> np.ndarray:
    """``value`` as a float array of ``n`` finite real numbers, or a ModelError naming
    ``what`` (e.g. ``"revolute joint of body 'arm': axis"``) and the rule (``also`` adds to
    it, e.g. ``", not all zero"``)."""
    rule = f"{what} must be {n} finite numbers{also}"
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError):  # e.g. a ragged sequence
        raise ModelError(f"{rule}, got {value!r}") from None
    if raw.dtype.kind not in "iuf":
        raise ModelError(f"{rule}, got {value!r}")
    a = raw.astype(float)
    if a.shape != (n,):
        raise ModelError(f"{rule}, got shape {a.shape}: {value!r}")
    if not np.all(np.isfinite(a)):
        raise ModelError(f"{rule} (no NaN or inf), got {a.tolist()}")
    return a


def _unit_axis(axis, owner: str) -> np.ndarray:
    """``axis`` scaled to unit length: 3 finite numbers, not all zero."""
    a = _real_vector(axis, 3, f"{owner}: axis", ", not all zero")
    n = np.linalg.norm(a)
    if n < 1e-12:
        raise ModelError(f"{owner}: axis has zero length (3 finite numbers, not all zero), "
                         f"got {a.tolist()}")
    return a / n


def _armature(value, owner: str, unit: str) -> float:
    a = finite_scalar(value, f"{owner}: armature [{unit}]")
    if a < 0.0:
        raise ModelError(f"{owner}: armature must be ≥ 0 {unit}, got {a}")
    return a


def reflected_inertia(inertia: float, ratio: float) -> float:
    """The inertia ``J·n²`` [kg·m²] of a rotor of inertia ``J`` [kg·m²] geared to spin ``n``
    times as fast as the joint it is reflected to (``n`` = the gearbox ratio: 97 for the NREL
    5-MW generator on the low-speed shaft); use it as a :class:`Revolute` ``armature``."""
    j = finite_scalar(inertia, "reflected_inertia: inertia [kg·m²]")
    n = finite_scalar(ratio, "reflected_inertia: ratio")
    if j < 0.0 or n == 0.0:
        raise ModelError(f"reflected_inertia: needs inertia ≥ 0 kg·m² and a nonzero ratio, "
                         f"got {j} and {n}")
    return j * n * n


@dataclass
class Joint:
    """Base of all joints; ``names`` overrides the default coordinate names."""

    names: tuple[str, ...] | None = None

    type_code = FIXED
    nq = 0
    nv = 0

    def default_names(self, body: str) -> tuple[list[str], list[str]]:
        """Position and velocity coordinate names for a joint whose child is ``body``."""
        return [], []

    def coordinate_names(self, body: str) -> tuple[list[str], list[str]]:
        qn, vn = self.default_names(body)
        if self.names is None:
            return qn, vn
        if isinstance(self.names, str) or not isinstance(self.names, (tuple, list)):
            raise ModelError(f"joint of body '{body}': names must be a tuple of {self.nq} "
                             f"coordinate names, got {self.names!r}")
        names = list(self.names)
        if len(names) != self.nq:
            raise ModelError(
                f"joint of body '{body}': names must give {self.nq} coordinate names, "
                f"got {len(names)}: {names}"
            )
        for k, n in enumerate(names):
            if not isinstance(n, str) or not n:
                raise ModelError(f"joint of body '{body}': names[{k}] must be a non-empty "
                                 f"string, got {n!r}")
        if self.nq == self.nv:
            return names, list(names)
        return names, vn

    def axis_vector(self, body: str) -> np.ndarray:
        return np.zeros(3)

    def armature_value(self, body: str) -> float:
        """The rotor inertia on the joint's coordinate (0 for joints without one)."""
        return 0.0

    def initial(self, body: str) -> tuple[np.ndarray, np.ndarray]:
        """Initial positions (nq,) and velocities (nv,)."""
        return np.zeros(self.nq), np.zeros(self.nv)


@dataclass
class Fixed(Joint):
    """Welds the child to the marker (no coordinates)."""


@dataclass
class Revolute(Joint):
    """Rotation about ``axis`` (marker axes = child axes); coordinate: angle [rad].

    ``armature`` [kg·m²] ≥ 0 is a rotor inertia on the coordinate (a motor or generator rotor
    driven through the joint, a hub's polar inertia): it adds ``armature·q̈`` to the joint's
    equation and ``½·armature·q̇²`` to the kinetic energy. A rotor geared at ratio ``n`` (it spins
    ``n`` times faster than the joint) has the reflected inertia ``J·n²``
    (:func:`reflected_inertia`). The rotor's coupling with the rotation of the parent
    (``J·n·ω_p·axis``, of relative size ``1/n``) and its gyroscopic moment are neglected, as in
    MuJoCo's armature; model the rotor as a body of its own where they matter.
    """

    axis: tuple = (0.0, 0.0, 1.0)
    q0: float = 0.0
    qd0: float = 0.0
    names: tuple[str, ...] | None = None
    armature: float = 0.0

    type_code = REVOLUTE
    nq = 1
    nv = 1

    def default_names(self, body):
        return [f"{body}.angle"], [f"{body}.angle"]

    def axis_vector(self, body):
        return _unit_axis(self.axis, f"revolute joint of body '{body}'")

    def armature_value(self, body):
        return _armature(self.armature, f"revolute joint of body '{body}'", "kg·m²")

    def initial(self, body):
        return (
            np.array([finite_scalar(self.q0, f"revolute joint of body '{body}': q0")]),
            np.array([finite_scalar(self.qd0, f"revolute joint of body '{body}': qd0")]),
        )


@dataclass
class Prismatic(Joint):
    """Translation along ``axis`` (marker axes); coordinate: displacement [m].

    ``armature`` [kg] ≥ 0: a mass on the coordinate (e.g. a ball-screw drive's rotor reflected
    to the slide), adding ``armature·q̈`` to the joint's equation (see :class:`Revolute`).
    """

    axis: tuple = (1.0, 0.0, 0.0)
    q0: float = 0.0
    qd0: float = 0.0
    names: tuple[str, ...] | None = None
    armature: float = 0.0

    type_code = PRISMATIC
    nq = 1
    nv = 1

    def default_names(self, body):
        return [f"{body}.s"], [f"{body}.s"]

    def axis_vector(self, body):
        return _unit_axis(self.axis, f"prismatic joint of body '{body}'")

    def armature_value(self, body):
        return _armature(self.armature, f"prismatic joint of body '{body}'", "kg")

    def initial(self, body):
        return (
            np.array([finite_scalar(self.q0, f"prismatic joint of body '{body}': q0")]),
            np.array([finite_scalar(self.qd0, f"prismatic joint of body '{body}': qd0")]),
        )


@dataclass
class Free(Joint):
    """Six degrees of freedom: translation (marker axes) and a unit quaternion.

    ``position`` [m] and ``quaternion`` (w, x, y, z) are the initial pose relative to the marker;
    ``velocity`` [m/s] is ḋ in marker axes, ``angular_velocity`` [rad/s] is in child axes.
    """

    position: tuple = (0.0, 0.0, 0.0)
    quaternion: tuple = (1.0, 0.0, 0.0, 0.0)
    velocity: tuple = (0.0, 0.0, 0.0)
    angular_velocity: tuple = (0.0, 0.0, 0.0)
    names: tuple[str, ...] | None = None

    type_code = FREE
    nq = 7
    nv = 6

    def default_names(self, body):
        qn = [f"{body}.{c}" for c in ("x", "y", "z", "qw", "qx", "qy", "qz")]
        vn = [f"{body}.{c}" for c in ("vx", "vy", "vz", "wx", "wy", "wz")]
        return qn, vn

    def initial(self, body):
        owner = f"free joint of body '{body}'"
        arrays = {}
        for key, n in (("position", 3), ("quaternion", 4), ("velocity", 3),
                       ("angular_velocity", 3)):
            arrays[key] = _real_vector(getattr(self, key), n, f"{owner}: {key}")
        qn = np.linalg.norm(arrays["quaternion"])
        if qn < 1e-12:
            raise ModelError(f"{owner}: quaternion has zero length")
        q = np.concatenate([arrays["position"], arrays["quaternion"] / qn])
        v = np.concatenate([arrays["velocity"], arrays["angular_velocity"]])
        return q, v
