"""Shared test helpers: random kinematic trees, rotations, live-server processes."""

from __future__ import annotations

import math
import signal
import socket
import sys
import time

import numpy as np
import pytest

import mbs


def random_rotation(rng) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q


def random_inertia(rng, scale=1.0) -> np.ndarray:
    """A physical inertia tensor: principal moments from positive second moments a, b, c."""
    a, b, c = rng.uniform(0.05, 1.0, size=3) * scale
    p = np.array([b + c, a + c, a + b])
    rot = random_rotation(rng)
    return rot @ np.diag(p) @ rot.T


def random_tree(rng, n_bodies: int, joints=("fixed", "revolute", "prismatic", "free"),
                forces: bool = True, armature: bool = False) -> mbs.Model:
    """A random tree of rigid bodies with random joints, offsets, inertias and force elements;
    with ``armature``, every revolute and prismatic joint gets a random rotor inertia."""
    m = mbs.Model("random", gravity=tuple(rng.normal(size=3) * 5.0))
    names = []
    has_dof = False
    for i in range(n_bodies):
        kind = rng.choice(joints)
        if i == n_bodies - 1 and not has_dof:
            kind = "revolute"
        axis = rng.normal(size=3)
        if kind == "fixed":
            joint = mbs.Fixed()
        elif kind == "revolute":
            joint = mbs.Revolute(axis=tuple(axis), q0=rng.normal(), qd0=rng.normal())
        elif kind == "prismatic":
            joint = mbs.Prismatic(axis=tuple(axis), q0=rng.normal(), qd0=rng.normal())
        else:
            qu = rng.normal(size=4)
            joint = mbs.Free(position=tuple(rng.normal(size=3)),
                             quaternion=tuple(qu / np.linalg.norm(qu)),
                             velocity=tuple(rng.normal(size=3)),
                             angular_velocity=tuple(rng.normal(size=3)))
        if armature and kind in ("revolute", "prismatic"):
            joint.armature = rng.uniform(0.0, 0.5)
        has_dof = has_dof or kind != "fixed"
        parent = "world" if not names or rng.random() < 0.2 else names[rng.integers(len(names))]
        name = f"b{i}"
        m.add_body(name, mass=rng.uniform(0.5, 3.0), com=tuple(rng.normal(size=3) * 0.5),
                   inertia=random_inertia(rng), parent=parent, joint=joint,
                   at=tuple(rng.normal(size=3)), orientation=random_rotation(rng))
        names.append(name)
        m.add_point(f"p{i}", name, tuple(rng.normal(size=3) * 0.5))
    if forces:
        m.add_point("ground", "world", tuple(rng.normal(size=3)))
        pts = list(m.points)
        for k in range(min(4, n_bodies)):
            a, b = rng.choice(len(pts), size=2, replace=False)
            m.add_spring_damper(f"sd{k}", pts[a], pts[b],
                                stiffness=tuple(rng.uniform(1, 20, size=3)),
                                damping=tuple(rng.uniform(0, 2, size=3)),
                                rest=tuple(rng.normal(size=3) * 0.1),
                                frame=str(rng.choice(["world", "a"])))
        cm = m.compile()
        scalar = [cm.q_names[i] for i in cm.arrays.scal_q]
        for k, c in enumerate(scalar[:3]):
            m.add_coordinate_spring(f"cs{k}", c, stiffness=rng.uniform(1, 10),
                                    damping=rng.uniform(0, 1), rest=rng.normal())
        if scalar:
            m.add_coordinate_force("law", scalar[-1], tuple(rng.normal(size=3)))
    return m


def random_state(rng, cm):
    q = rng.normal(size=cm.arrays.nq)
    for k in cm.arrays.quat_q:
        q[k + 3:k + 7] /= np.linalg.norm(q[k + 3:k + 7])
    return q, rng.normal(size=cm.arrays.nv)


def christoffel_velocity_terms(cm, q, v, h: float = 1e-6) -> np.ndarray:
    """B from Lagrange's equations, B_i = Σ_jk (∂M_ij/∂q_k − ½·∂M_jk/∂q_i)·q̇_j·q̇_k, with ∂M/∂q
    by central differences of the mass matrix alone (valid where q̇ = v: no quaternions)."""
    from mbs.core.entry import evaluate

    ws = cm.new_workspace()
    n = cm.arrays.nv
    dM = np.zeros((n, n, n))
    for k in range(n):
        e = np.zeros(n)
        e[k] = h
        evaluate(cm, ws, 0.0, q + e, v, terms_only=True)
        Mp = ws.M.copy()
        evaluate(cm, ws, 0.0, q - e, v, terms_only=True)
        dM[:, :, k] = (Mp - ws.M) / (2 * h)
    return np.einsum("ijk,j,k->i", dM, v, v) - 0.5 * np.einsum("jki,j,k->i", dM, v, v)


@pytest.fixture
def rng():
    return np.random.default_rng(20161)


def axis_rotation(axis: str, angle: float) -> np.ndarray:
    """The rotation matrix by ``angle`` [rad] about the world axis "x", "y" or "z"."""
    c, s = math.cos(angle), math.sin(angle)
    return {
        "x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
        "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
        "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]),
    }[axis]


def port_open(port: int, host: str = "127.0.0.1") -> bool:
    """Whether something accepts TCP connections on ``host:port``."""
    with socket.socket() as s:
        s.settimeout(1.0)
        return s.connect_ex((host, port)) == 0


#: Starts the command that follows with SIGINT ignored (inherited through exec), as a launcher
#: such as ``nohup`` or a CI runner may: Python then installs no KeyboardInterrupt handler.
SIGINT_IGNORED = [sys.executable, "-c",
                  "import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_IGN); "
                  "os.execv(sys.argv[1], sys.argv[1:])"]


def launched(cmd: list[str], inherited: str) -> list[str]:
    """``cmd`` as started with SIGINT's handling ``"default"`` or ``"ignored"``."""
    return {"default": list(cmd), "ignored": [*SIGINT_IGNORED, *cmd]}[inherited]


def stop_live_server(proc, port: int, sig: int = signal.SIGINT) -> None:
    """Ctrl-C (or ``sig``) a live viewer process: it must exit with 0 and close ``port`` within
    5 s."""
    proc.send_signal(sig)
    assert proc.wait(timeout=20) == 0, proc.stderr.read()[-2000:]
    deadline = time.monotonic() + 5.0
    while port_open(port) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not port_open(port)


def reap(proc) -> None:
    """Kill ``proc`` if it still runs and close its pipes."""
    if proc.poll() is None:
        proc.kill()
        proc.wait()
    proc.stdout.close()
    proc.stderr.close()
