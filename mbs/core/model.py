"""The model builder: bodies in a kinematic tree, points, force elements.

``Model`` is mutable and friendly; ``Model.compile()`` checks it and produces an immutable
:class:`mbs.core.compiled.CompiledModel` of flat arrays for the kernels (the split of MuJoCo's
``mjSpec``/``mjModel`` and Pinocchio's ``Model``/``Data``). Edit the builder and compile again.

Units are SI throughout: kg, m, s, N, N·m, rad.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..base.checks import finite_scalar, positive_int
from ..base.errors import ModelError
from ..base.signatures import check_user_force
from ..flex.flexible import FlexibleBodyData
from .base_motion import MovingBase
from .compiled import compile_model
from .elements import (
    WORLD,
    Body,
    CoordinateForce,
    CoordinateSpring,
    Point,
    SpringDamper,
    as_rotation,
    as_vector,
    check_inertia,
)
from .joints import Fixed, Joint
from .prescribed import MotionLaw


@dataclass
class Model:
    """A multibody model under construction.

    Example::

        m = mbs.Model("pendulum", gravity=(0, 0, -9.81))
        m.add_body("link", mass=1.0, com=(0, 0, -0.5), inertia=np.diag([0.1, 0.1, 0.01]),
                   joint=mbs.Revolute(axis=(0, 1, 0), q0=0.3))
        cm = m.compile()
    """

    name: str = "model"
    gravity: tuple = (0.0, 0.0, 0.0)
    bodies: dict = field(default_factory=dict)
    points: dict = field(default_factory=dict)
    forces: dict = field(default_factory=dict)
    user_forces: list = field(default_factory=list)
    prescribed: dict = field(default_factory=dict)
    params: dict = field(default_factory=dict)
    visuals: dict = field(default_factory=dict)
    ground_motion: MovingBase | None = None

    # -- names -----------------------------------------------------------------------------
    def _check_new_name(self, name: str, kind: str) -> str:
        if not isinstance(name, str) or not name:
            raise ModelError(f"{kind} name must be a non-empty string, got {name!r}")
        if name == WORLD:
            raise ModelError(f"{kind} name '{WORLD}' is reserved for the fixed ground frame")
        base = [] if self.ground_motion is None else self.ground_motion.names
        taken = {**{b: "body" for b in [*self.bodies, *base]},
                 **{p: "point" for p in self.points},
                 **{f: "force element" for f in self.forces}}
        if name in taken:
            raise ModelError(f"duplicate name: {kind} '{name}' — a {taken[name]} of that "
                             "name already exists")
        return name

    # -- bodies ----------------------------------------------------------------------------
    def add_body(
        self,
        name: str,
        mass: float,
        com=(0.0, 0.0, 0.0),
        inertia=None,
        *,
        parent: str = WORLD,
        joint: Joint | None = None,
        at=(0.0, 0.0, 0.0),
        orientation=None,
        node: int | None = None,
    ) -> Body:
        """Add a rigid body with ``mass`` [kg], mass centre ``com`` [m] (body frame) and
        ``inertia`` [kg·m²] about the mass centre (3×3, or 3 principal moments; default zero).

        The body hangs from ``parent`` (a body name or "world") by ``joint`` (default
        :class:`Fixed`) whose marker is at ``at`` [m] in the parent frame with rotation
        ``orientation`` (marker → parent axes). A body of zero mass is allowed as an
        intermediate frame (e.g. to chain two prismatic joints); the compiled mass matrix must
        still be positive definite. On a flexible parent, ``node`` (an index of its nodes) puts
        the marker on that node: it follows the node's elastic displacement and rotation, and
        ``at`` is an extra offset in the parent frame.
        """
        self._check_new_name(name, "body")
        m = finite_scalar(mass, f"body '{name}': mass")
        if m < 0.0:
            raise ModelError(f"body '{name}': mass must be ≥ 0 kg, got {m}")
        c = as_vector(com, 3, f"body '{name}': com")
        j = np.zeros((3, 3)) if inertia is None else check_inertia(inertia, f"body '{name}'")
        joint = Fixed() if joint is None else joint
        if not isinstance(joint, Joint):
            raise ModelError(f"body '{name}': joint must be an mbs joint, got {joint!r}")
        if not isinstance(parent, str):
            raise ModelError(f"body '{name}': parent must be a body name, got {parent!r}")
        body = Body(
            name=name, mass=m, com=c, inertia=j, parent=parent, joint=joint,
            at=as_vector(at, 3, f"body '{name}': at"),
            orientation=as_rotation(orientation, f"body '{name}': orientation"),
            parent_node=None if node is None else positive_int(
                node, f"body '{name}': node (an index of the parent's nodes)", minimum=0),
        )
        # Validate the joint's own data now, so the error points at this call.
        joint.coordinate_names(name)
        joint.axis_vector(name)
        joint.initial(name)
        self.bodies[name] = body
        return body

    def add_flexible_body(
        self,
        name: str,
        data,
        *,
        parent: str = WORLD,
        joint: Joint | None = None,
        at=(0.0, 0.0, 0.0),
        orientation=None,
        node: int | None = None,
    ):
        """Add a modally reduced flexible body (floating frame of reference) described by
        ``data`` (:class:`mbs.flex.flexible.FlexibleBodyData`, e.g. from
        ``mbs.flex.flexible.flexible_body_from_beam``). Its frame is placed like a rigid body's; its
        modal coordinates are named ``f"{name}.{mode}"`` and follow the joint's coordinates."""
        if not isinstance(data, FlexibleBodyData):
            raise ModelError(f"flexible body '{name}': data must be an "
                             f"mbs.flexible.FlexibleBodyData, got {type(data).__name__}")
        body = self.add_body(name, mass=0.0, parent=parent, joint=joint, at=at,
                             orientation=orientation, node=node)
        body.flex = data
        body.mass = data.mass
        return body

    def add_point(self, name: str, body: str, position=(0.0, 0.0, 0.0)) -> Point:
        """Name a point fixed on ``body`` ("world" allowed) at ``position`` [m] (body frame)."""
        self._check_new_name(name, "point")
        p = Point(name, body, as_vector(position, 3, f"point '{name}': position"))
        self.points[name] = p
        return p

    # -- force elements --------------------------------------------------------------------
    def add_spring_damper(
        self,
        name: str,
        point_a: str,
        point_b: str,
        stiffness=0.0,
        damping=0.0,
        *,
        rest=(0.0, 0.0, 0.0),
        frame: str = "world",
    ) -> SpringDamper:
        """Linear 3-D spring–damper between two named points; ``stiffness`` [N/m] and
        ``damping`` [N·s/m] are scalars or per-axis 3-vectors in ``frame`` ("world" or "a")."""
        self._check_new_name(name, "force element")
        k = as_vector(stiffness, 3, f"spring-damper '{name}': stiffness")
        d = as_vector(damping, 3, f"spring-damper '{name}': damping")
        if np.any(k < 0):
            raise ModelError(f"spring-damper '{name}': stiffness must be ≥ 0, got {k.tolist()}")
        if np.any(d < 0):
            raise ModelError(f"spring-damper '{name}': damping must be ≥ 0, got {d.tolist()}")
        if frame not in ("world", "a"):
            raise ModelError(
                f"spring-damper '{name}': frame must be 'world' or 'a', got {frame!r}"
            )
        el = SpringDamper(name, point_a, point_b, k, d,
                          as_vector(rest, 3, f"spring-damper '{name}': rest"), frame)
        self.forces[name] = el
        return el

    def add_coordinate_spring(
        self, name: str, coord: str, stiffness: float = 0.0, damping: float = 0.0,
        rest: float = 0.0,
    ) -> CoordinateSpring:
        """Spring [N/m or N·m/rad] and damper [N·s/m or N·m·s/rad] on one coordinate."""
        self._check_new_name(name, "force element")
        k = finite_scalar(stiffness, f"coordinate spring '{name}': stiffness")
        d = finite_scalar(damping, f"coordinate spring '{name}': damping")
        if k < 0 or d < 0:
            raise ModelError(
                f"coordinate spring '{name}': stiffness and damping must be ≥ 0, got {k}, {d}"
            )
        rest = finite_scalar(rest, f"coordinate spring '{name}': rest")
        el = CoordinateSpring(name, coord, k, d, rest)
        self.forces[name] = el
        return el

    def add_coordinate_force(self, name: str, coord: str, coeffs) -> CoordinateForce:
        """Force/torque on ``coord`` polynomial in its rate: Q = Σ_i coeffs[i]·q̇^i."""
        self._check_new_name(name, "force element")
        c = np.atleast_1d(np.asarray(coeffs, dtype=float))
        if c.ndim != 1 or c.size == 0 or not np.all(np.isfinite(c)):
            raise ModelError(
                f"coordinate force '{name}': coeffs must be a non-empty list of finite numbers, "
                f"got {coeffs!r}"
            )
        el = CoordinateForce(name, coord, c)
        self.forces[name] = el
        return el

    def add_user_force(self, function: Callable) -> None:
        """Add generalized forces computed by a numba function ``f(t, q, qd, Q)`` that adds its
        contribution into ``Q`` (length n_dof, in velocity-coordinate order).

        Declare it with ``@numba.njit(mbs.USER_FORCE_SIGNATURE)`` (or ``cache=True`` too) so that
        the integrators, compiled once, call it through a function pointer.
        """
        check_user_force(function)
        self.user_forces.append(function)

    def prescribe(self, coord: str, law) -> None:
        """Prescribe coordinate ``coord`` by a motion ``law`` (``mbs.core.prescribed``): it leaves
        the unknowns, and its reaction — the generalized force that imposes it — comes out
        (Eq. 13).
        """
        if not isinstance(law, MotionLaw):
            raise ModelError(f"prescribe('{coord}'): law must be an mbs.prescribed law, "
                             f"got {law!r}")
        self.prescribed[coord] = law

    def set_ground_motion(self, base: MovingBase) -> None:
        """Put the model on the moving ``base`` (``mbs.excitation.ground.add_ground_motion``):
        on compiling, its frames are inserted between the world and every body and point that
        hangs from the world; the bodies and points themselves are not changed."""
        if self.ground_motion is not None:
            raise ModelError(f"model '{self.name}' already has a moving base; "
                             "add_ground_motion can be applied once")
        if not isinstance(base, MovingBase):
            raise ModelError(f"set_ground_motion: expected an mbs.core.base_motion.MovingBase, "
                             f"got {base!r}")
        for name, _ in base.frames:
            self._check_new_name(name, "body")
        self.ground_motion = base

    def add_visual(self, body: str, mesh=None, *, color=None, opacity: float = 1.0,
                   origin=None) -> None:
        """Attach visual geometry to ``body`` for the viewer: a ``trimesh.Trimesh`` (body frame,
        metres, placed by the 4×4 ``origin`` transform if given) or a path to an STL/OBJ file;
        ``color`` is rgb in 0…1. Bodies without a visual get one generated from their data."""
        if body not in self.bodies:
            raise ModelError(f"add_visual: unknown body '{body}'. Valid bodies: "
                             f"{list(self.bodies)}")
        self.visuals.setdefault(body, []).append(
            {"mesh": mesh, "color": color, "opacity": float(opacity), "origin": origin})

    # -- compile ---------------------------------------------------------------------------
    def compile(self, solver: str = "auto"):
        """Check the model and build its :class:`~mbs.core.compiled.CompiledModel`.

        ``solver``: ``"auto"`` (default), ``"dense"``, ``"condensed"``, ``"tree"`` or ``"aba"``,
        how its accelerations are solved for (:func:`~mbs.core.compiled.compile_model`)."""
        return compile_model(self, solver=solver)
