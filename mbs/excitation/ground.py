"""Ground motion for any model: base translations as prescribed root joints (Eqs. 11–13).

``add_ground_motion(model, x=law, y=law, z=law)`` inserts a moving base — a chain of massless
frames on prismatic joints along world X, Y, Z named ``ground.x``, ``ground.y``, ``ground.z`` —
between the world and every body (and world point) that hangs from the world, and prescribes its
coordinates by the given motion laws. The base is recorded on the builder
(``Model.ground_motion``) and inserted when the model is compiled; the builder's bodies and
points keep their parents. The reactions of these coordinates are the forces the base
must apply to impose the motion: the base shear along X and Y and the vertical force along Z,
``result.reaction("ground.x")`` [N].
"""

from __future__ import annotations

import numpy as np

from ..base.errors import ModelError
from ..core.base_motion import MovingBase
from ..core.entry import evaluate
from ..core.joints import Prismatic, Revolute
from ..core.prescribed import MotionLaw, Table

AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def _as_law(value, axis: str) -> MotionLaw:
    if isinstance(value, MotionLaw):
        return value
    if hasattr(value, "t") and hasattr(value, "a"):  # an mbs.excitation.accelerogram.Accelerogram
        return Table(value.t, value.a)
    raise ModelError(f"ground motion along {axis}: expected an mbs.prescribed law or an "
                     f"Accelerogram, got {value!r}")


def add_ground_motion(model, x=None, y=None, z=None, *, rx=None, ry=None, rz=None) -> list[str]:
    """Put ``model`` on a base that moves by the given laws; returns the ground coordinates.

    Each of ``x``, ``y``, ``z`` (translations along world axes [m]) and ``rx``, ``ry``, ``rz``
    (rotations about the base's axes [rad], applied after the translations) is an
    ``mbs.core.prescribed`` law or, for translations, an
    ``mbs.excitation.accelerogram.Accelerogram`` (sampled
    acceleration [m/s²], integrated exactly); an axis not given gets no coordinate. A rotation
    held at zero (``mbs.core.prescribed.Constant(0.0)``) makes its reaction the overturning moment
    about that axis through the base origin [N·m].
    """
    laws = {k: v for k, v in (("x", x), ("y", y), ("z", z), ("rx", rx), ("ry", ry), ("rz", rz))
            if v is not None}
    if not laws:
        raise ModelError("add_ground_motion: give at least one of x, y, z, rx, ry, rz")
    if any(b.startswith("ground") for b in model.bodies):
        raise ModelError(f"model '{model.name}' already has a body named ground*; "
                         "add_ground_motion can be applied once")
    frames = []
    prescriptions = []
    for axis, law in laws.items():
        body = f"ground_{axis}"
        coord = f"ground.{axis}"
        if axis.startswith("r"):
            if not isinstance(law, MotionLaw):
                raise ModelError(f"ground rotation {axis}: expected an mbs.prescribed law, "
                                 f"got {law!r}")
            joint = Revolute(axis=AXES[axis[1]], names=(coord,))
        else:
            joint = Prismatic(axis=AXES[axis], names=(coord,))
        frames.append((body, joint))
        prescriptions.append((coord, _as_law(law, axis)))
    model.set_ground_motion(MovingBase(tuple(frames)))
    for coord, law in prescriptions:
        model.prescribe(coord, law)
    return [coord for coord, _ in prescriptions]


def base_loads(cm, result, base: str | None = None) -> dict:
    """Base shear and overturning moment from the motion of every body [N, N·m, world axes].

    Newton–Euler for the whole structure above the base point O (the origin of the body
    ``base``, by default the innermost ground frame): the base applies
    F = Σ_b m_b·(a_b − g) and M_O = Σ_b [(r_b − r_O) × m_b·(a_b − g) + A_b·(J_b·ω̇_b +
    ω_b × J_b·ω_b)], with r_b, a_b the mass centre's position and absolute acceleration and J_b
    the inertia about it. Returns {"shear": (nt,3), "moment": (nt,3)}.
    """
    a = cm.arrays
    names = cm.body_names
    if base is None:
        grounds = [n for n in names if n.startswith("ground_")]
        if not grounds:
            raise ModelError("base_loads: the model has no ground frames; call "
                             "add_ground_motion or name the base body")
        base = grounds[-1]
    ib = cm.body_index(base)
    ws = cm.new_workspace()
    nt = result.t.size
    shear = np.zeros((nt, 3))
    moment = np.zeros((nt, 3))
    for k in range(nt):
        evaluate(cm, ws, result.t[k], result.q[k], result.qd[k], terms_only=True)
        rO = ws.r[ib].copy()
        for b in range(a.nb):
            m = a.mass[b]
            jo = a.inertia_o[b]
            flex = cm.flexible.get(names[b])
            if flex is not None:
                _flexible_body_loads(a, ws, b, flex, result, k, rO, shear, moment)
                continue
            if m == 0.0 and not np.any(jo):
                continue
            acc = ws.J[b] @ result.qdd[k] + ws.gam[b]
            A = ws.A[b]
            om, al = ws.w[b, 3:6], acc[3:6]
            c = a.com[b]
            rc = ws.r[b] + A @ c
            ac = acc[:3] + A @ (np.cross(al, c) + np.cross(om, np.cross(om, c)))
            jc = jo - m * (c @ c * np.eye(3) - np.outer(c, c))
            f = m * (ac - a.gravity)
            shear[k] += f
            moment[k] += np.cross(rc - rO, f) + A @ (jc @ al + np.cross(om, jc @ om))
    return {"shear": shear, "moment": moment}


def _flexible_body_loads(a, ws, b, flex, result, k, rO, shear, moment) -> None:
    """Add flexible body b's share of the base loads, all its nodes at once
    (:mod:`mbs.flex.flexible`):
    r̈_k = L_k·ẇ + L̇_k·w = R̈ + A·(ω̇ × u_k + Φ_k·η̈ + ω × (ω × u_k) + 2·ω × Φ_k·η̇), and the
    rotary term A·(J_k·(ω̇ + Ψ_k·η̈) + ω × J_k·ω_k), ω_k = ω + Ψ_k·η̇, u_k = s_k + Φ_k·η."""
    ne, eq, ev = a.body_ne[b], a.body_eq[b], a.body_ev[b]
    eta, etad = result.q[k, eq:eq + ne], result.qd[k, ev:ev + ne]
    etadd = result.qdd[k, ev:ev + ne]
    acc = ws.J[b] @ result.qdd[k] + ws.gam[b]
    A, om, omd = ws.A[b], ws.w[b, 3:6], acc[3:6]
    u = flex.positions + flex.phi @ eta  # (N, 3) body axes
    rel = (np.cross(omd, u) + flex.phi @ etadd + np.cross(om, np.cross(om, u))
           + 2.0 * np.cross(om, flex.phi @ etad))
    f = flex.masses[:, None] * (acc[:3] + rel @ A.T - a.gravity)  # (N, 3) world
    position = ws.r[b] + u @ A.T
    omega_k = om + flex.psi @ etad
    spin = (np.einsum("nij,nj->ni", flex.inertias, omd + flex.psi @ etadd)
            + np.cross(om, np.einsum("nij,nj->ni", flex.inertias, omega_k)))
    shear[k] += f.sum(axis=0)
    moment[k] += np.cross(position - rO, f).sum(axis=0) + A @ spin.sum(axis=0)
