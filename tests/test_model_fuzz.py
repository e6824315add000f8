"""Property tests on random model trees (hypothesis, fixed seed): a valid tree of 1–6 rigid bodies
compiles to a symmetric positive-definite mass matrix equal to the numpy reference
(:func:`mbs.core.reference.reference_terms`); an invalid one raises ModelError naming the item,
never another exception."""

from __future__ import annotations

import math

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import mbs  # noqa: E402
from mbs.core.entry import evaluate  # noqa: E402
from mbs.core.reference import reference_terms  # noqa: E402

FUZZ = settings(derandomize=True, max_examples=40, deadline=None)
JOINTS = ("fixed", "revolute", "prismatic", "free")

unit = st.floats(-1.0, 1.0, allow_nan=False)
vec3 = st.tuples(unit, unit, unit)
# an axis or quaternion component list of norm ≥ 0.1 (normalized by the joint or here)
axis3 = vec3.filter(lambda a: math.hypot(*a) > 0.1)
quat4 = st.tuples(unit, unit, unit, unit).filter(lambda a: math.hypot(*a) > 0.1)


def rotation(qu) -> np.ndarray:
    """The rotation matrix of the (not necessarily unit) quaternion ``qu`` = (w, x, y, z)."""
    w, x, y, z = np.asarray(qu, dtype=float) / np.linalg.norm(qu)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


@st.composite
def body_specs(draw, n_min: int = 1, n_max: int = 6) -> list[dict]:
    """Specs of a valid tree: parent index (-1: world) before the body, joint, mass [kg] and an
    inertia [kg·m²] from positive second moments (so the triangle inequality holds), rotated."""
    n = draw(st.integers(n_min, n_max))
    specs = []
    for i in range(n):
        kind = draw(st.sampled_from(JOINTS))
        if i == n - 1 and all(s["kind"] == "fixed" for s in specs) and kind == "fixed":
            kind = "revolute"  # at least one degree of freedom
        a, b, c = (draw(st.floats(0.01, 1.0)) for _ in range(3))
        R = rotation(draw(quat4))
        specs.append({
            "name": f"b{i}", "parent": draw(st.integers(-1, i - 1)), "kind": kind,
            "mass": draw(st.floats(0.1, 10.0)), "com": draw(vec3),
            "inertia": R @ np.diag([b + c, a + c, a + b]) @ R.T,
            "at": draw(vec3), "orientation": rotation(draw(quat4)),
            "axis": draw(axis3), "q0": draw(unit), "qd0": draw(unit),
            "position": draw(vec3), "quaternion": draw(quat4), "velocity": draw(vec3),
            "omega": draw(vec3), "points": draw(st.lists(vec3, max_size=2)),
        })
    return specs


def make_joint(s: dict):
    if s["kind"] == "fixed":
        return mbs.Fixed()
    if s["kind"] == "revolute":
        return mbs.Revolute(axis=s["axis"], q0=s["q0"], qd0=s["qd0"])
    if s["kind"] == "prismatic":
        return mbs.Prismatic(axis=s["axis"], q0=s["q0"], qd0=s["qd0"])
    qu = np.asarray(s["quaternion"]) / np.linalg.norm(s["quaternion"])
    return mbs.Free(position=s["position"], quaternion=tuple(qu), velocity=s["velocity"],
                    angular_velocity=s["omega"])


def add(m: mbs.Model, s: dict, **changes) -> None:
    """Add the body of spec ``s`` (and its marker points) to ``m``, ``changes`` overriding."""
    s = {**s, **changes}
    parent = s.get("parent_name") or ("world" if s["parent"] < 0 else f"b{s['parent']}")
    m.add_body(s["name"], mass=s["mass"], com=s["com"], inertia=s["inertia"], parent=parent,
               joint=make_joint(s), at=s["at"], orientation=s["orientation"])
    for k, pos in enumerate(s["points"]):
        m.add_point(f"{s['name']}.p{k}", s["name"], pos)


def build(specs: list[dict], gravity=(0.0, 0.0, -9.81)) -> mbs.Model:
    m = mbs.Model("fuzz", gravity=gravity)
    for s in specs:
        add(m, s)
    return m


@FUZZ
@given(specs=body_specs())
def test_valid_trees_compile_to_the_reference_mass_matrix(specs):
    model = build(specs)
    cm = model.compile()
    ws = cm.new_workspace()
    q = cm.q0.copy()
    for k in cm.arrays.quat_q:
        q[k + 3:k + 7] /= np.linalg.norm(q[k + 3:k + 7])
    evaluate(cm, ws, 0.0, q, cm.v0, terms_only=True)
    M_ref, _, _ = reference_terms(model, q, cm.v0)
    M = ws.M
    assert M.shape == (cm.arrays.nv, cm.arrays.nv)
    assert np.abs(M - M.T).max() <= 1e-12 * np.abs(M).max()
    assert np.linalg.eigvalsh(0.5 * (M + M.T)).min() > 0.0
    assert np.abs(M - M_ref).max() <= 1e-10 * np.abs(M_ref).max()


def _raises_naming(make, name: str) -> None:
    with pytest.raises(mbs.ModelError) as info:
        make()
    assert name in str(info.value)


BAD_INERTIAS = {
    "negative moment": np.diag([-0.1, 1.0, 1.0]),
    "triangle": np.diag([0.1, 0.1, 1.0]),
    "asymmetric": np.array([[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
}


@FUZZ
@given(specs=body_specs(), which=st.integers(0, 5), mass=st.floats(-1e6, -1e-9),
       bad_inertia=st.sampled_from(sorted(BAD_INERTIAS)))
def test_bad_body_data_raise_model_error_naming_the_body(specs, which, mass, bad_inertia):
    """A negative mass or a non-physical inertia on any body raises ModelError naming it."""
    which = which % len(specs)
    target = specs[which]["name"]
    for changes in ({"mass": mass}, {"inertia": BAD_INERTIAS[bad_inertia]}):
        def make(changes=changes):
            m = mbs.Model("fuzz")
            for s in specs:
                add(m, s, **(changes if s["name"] == target else {}))
            m.compile()
        _raises_naming(make, f"body '{target}'")


@FUZZ
@given(specs=body_specs(), which=st.integers(0, 5),
       field=st.sampled_from(("com", "at", "axis", "position", "point")),
       slot=st.integers(0, 2), value=st.sampled_from((math.nan, math.inf, -math.inf)))
def test_non_finite_vectors_raise_model_error_naming_the_item(specs, which, field, slot, value):
    """NaN or inf in a body's mass centre, marker, joint axis, free-joint position or in a
    marker point raises ModelError naming the body (the point for a point)."""
    which = which % len(specs)
    s = dict(specs[which])
    if field in ("axis", "position"):
        s["kind"] = "revolute" if field == "axis" else "free"
    vec = list(s["points"][0] if s["points"] else (0.0, 0.0, 0.0)) if field == "point" \
        else list(s[field])
    vec[slot] = value
    if field == "point":
        s["points"] = [tuple(vec)]
        name = f"point '{s['name']}.p0'"
    else:
        s[field] = tuple(vec)
        name = f"body '{s['name']}'"

    def make():
        m = mbs.Model("fuzz")
        for t in specs:
            add(m, s if t["name"] == s["name"] else t)
        m.compile()
    _raises_naming(make, name)


@FUZZ
@given(specs=body_specs(), which=st.integers(0, 5), kind=st.sampled_from(("unknown", "cycle",
                                                                         "self", "duplicate")))
def test_bad_topology_raises_model_error_naming_the_body(specs, which, kind):
    """An unknown parent, a cycle of two bodies, a body its own parent and a duplicate name
    raise ModelError naming the body, at ``add_body`` or at ``compile``."""
    which = which % len(specs)
    target = specs[which]["name"]

    def make():
        m = build(specs)
        base = {**specs[which], "points": []}
        if kind == "unknown":
            add(m, base, name="extra", parent_name="nowhere")
        elif kind == "cycle":
            add(m, base, name="ring_a", parent_name="ring_b")
            add(m, base, name="ring_b", parent_name="ring_a")
        elif kind == "self":
            add(m, base, name="loop", parent_name="loop")
        else:
            add(m, base)
        m.compile()
    expected = {"unknown": "body 'extra'", "cycle": "ring_a", "self": "body 'loop'",
                "duplicate": f"body '{target}'"}[kind]
    _raises_naming(make, expected)
