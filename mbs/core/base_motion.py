"""A moving base, recorded on the builder and inserted when the model is compiled.

:func:`mbs.excitation.ground.add_ground_motion` records a :class:`MovingBase` — a chain of
massless frames, each on one joint (prismatic along a world axis, or revolute about one), whose
coordinates it prescribes. :func:`mounted` gives the bodies and points that
:func:`~mbs.core.compiled.compile_model` compiles: the frames hang in chain order from the world,
and every body and point that the builder hangs from the world hangs from the last frame instead.
The builder's own records are left as they are.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .elements import WORLD, Body
from .joints import Joint


@dataclass(frozen=True)
class MovingBase:
    """The base frames, innermost first: (body name, joint) pairs; each frame is massless, its
    marker at the origin of its parent (the world or the previous frame) with no rotation."""

    frames: tuple[tuple[str, Joint], ...]

    @property
    def names(self) -> list[str]:
        """The frames' body names, innermost first."""
        return [name for name, _ in self.frames]


def mounted(model) -> tuple[dict, dict]:
    """(bodies, points) of ``model`` as compiled: name → record, in the builder's order with the
    base frames after its bodies (where ``Model.add_body`` would have put them), the bodies and
    points on the world moved onto the last frame. Without a base, the builder's own dicts."""
    base = model.ground_motion
    if base is None:
        return model.bodies, model.points
    top = base.names[-1]
    bodies = {name: replace(b, parent=top) if b.parent == WORLD else b
              for name, b in model.bodies.items()}
    parent = WORLD
    for name, joint in base.frames:
        bodies[name] = Body(name=name, mass=0.0, com=np.zeros(3), inertia=np.zeros((3, 3)),
                            parent=parent, joint=joint, at=np.zeros(3), orientation=np.eye(3))
        parent = name
    points = {name: replace(p, body=top) if p.body == WORLD else p
              for name, p in model.points.items()}
    return bodies, points


__all__ = ["MovingBase", "mounted"]
