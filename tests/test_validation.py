"""Bad input gets a clear error naming the item and the rule it breaks."""

from __future__ import annotations

import numba
import numpy as np
import pytest

import mbs
from mbs.base.errors import ModelError
from mbs.core.entry import evaluate


def one_body(**kw):
    m = mbs.Model("t")
    args = dict(mass=1.0, inertia=(1, 1, 1), joint=mbs.Revolute(axis=(0, 0, 1)))
    args.update(kw)
    m.add_body("arm", **args)
    return m


def test_negative_mass():
    with pytest.raises(ModelError, match=r"body 'arm': mass must be ≥ 0"):
        one_body(mass=-2.0)


def test_inertia_not_positive_definite():
    with pytest.raises(ModelError, match=r"body 'arm'.*not positive semi-definite"):
        one_body(inertia=np.diag([1.0, 1.0, -0.5]))


def test_inertia_triangle_inequality():
    with pytest.raises(ModelError, match=r"body 'arm'.*triangle inequality"):
        one_body(inertia=(1.0, 1.0, 3.0))


def test_inertia_not_symmetric():
    with pytest.raises(ModelError, match=r"body 'arm'.*symmetric"):
        one_body(inertia=[[1, 0.5, 0], [0, 1, 0], [0, 0, 1]])


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_non_finite_parameters(bad):
    with pytest.raises(ModelError, match=r"body 'arm': mass must be finite"):
        one_body(mass=bad)
    with pytest.raises(ModelError, match=r"body 'arm': com must be finite"):
        one_body(com=(0, bad, 0))
    m = one_body()
    with pytest.raises(ModelError, match=r"spring-damper 'sd': stiffness must be finite"):
        m.add_point("a", "arm")
        m.add_spring_damper("sd", "a", "a", stiffness=bad)


def test_zero_length_axis():
    with pytest.raises(ModelError, match=r"revolute joint of body 'arm': axis has zero length"):
        one_body(joint=mbs.Revolute(axis=(0, 0, 0)))
    with pytest.raises(ModelError, match=r"prismatic joint of body 'arm': axis has zero length"):
        one_body(joint=mbs.Prismatic(axis=(0, 0, 0)))


def test_unknown_parent():
    m = one_body()
    m.add_body("hand", mass=1.0, inertia=(1, 1, 1), parent="forearm",
               joint=mbs.Revolute(axis=(1, 0, 0)))
    with pytest.raises(ModelError, match=r"body 'hand': unknown parent 'forearm'"):
        m.compile()


def test_cycle():
    m = mbs.Model("cycle")
    m.add_body("a", mass=1.0, inertia=(1, 1, 1), parent="b", joint=mbs.Revolute())
    m.add_body("b", mass=1.0, inertia=(1, 1, 1), parent="a", joint=mbs.Revolute())
    with pytest.raises(ModelError, match=r"cycle in the kinematic tree: .*a.*b"):
        m.compile()


def test_duplicate_names():
    m = one_body()
    with pytest.raises(ModelError, match=r"duplicate name: body 'arm'"):
        m.add_body("arm", mass=1.0)
    m.add_point("tip", "arm")
    with pytest.raises(ModelError, match=r"duplicate name: point 'tip'"):
        m.add_point("tip", "arm")
    m.add_body("arm2", mass=1.0, inertia=(1, 1, 1), joint=mbs.Revolute(names=("phi",)))
    m.add_body("arm3", mass=1.0, inertia=(1, 1, 1), joint=mbs.Revolute(names=("phi",)))
    with pytest.raises(ModelError, match=r"duplicate coordinate name 'phi'"):
        m.compile()


def test_unknown_point_and_coordinate():
    m = one_body()
    m.add_point("a", "arm")
    m.add_spring_damper("sd", "a", "nowhere", stiffness=1.0)
    with pytest.raises(ModelError, match=r"spring-damper 'sd': unknown point 'nowhere'"):
        m.compile()
    m = one_body()
    m.add_coordinate_spring("cs", "theta", stiffness=1.0)
    with pytest.raises(ModelError, match=r"coordinate spring 'cs': unknown coordinate 'theta'"):
        m.compile()


def test_singular_mass_matrix_names_the_coordinate():
    m = mbs.Model("massless")
    m.add_body("slider", mass=0.0, joint=mbs.Prismatic(names=("s",)))
    with pytest.raises(ModelError, match=r"coordinate 's' moves no mass"):
        m.compile()


def test_user_force_needs_the_signature():
    def plain(t, q, qd, Q):
        Q[0] += 1.0

    with pytest.raises(TypeError, match="USER_FORCE_SIGNATURE"):
        one_body().add_user_force(plain)


@numba.njit(mbs.USER_FORCE_SIGNATURE)
def _blow_up(t, q, qd, Q):
    if t > 0.5:
        Q[0] += np.inf


def test_diverging_run_keeps_samples_and_names_time_and_coordinate():
    m = one_body(joint=mbs.Revolute(axis=(0, 0, 1), names=("theta",)))
    m.add_user_force(_blow_up)
    r = mbs.simulate(m, 2.0, dt_out=0.01)
    assert r.status == -1 and not r.success
    assert "theta" in r.message and "t = 0.5" in r.message
    assert r.t[-1] == pytest.approx(0.5, abs=0.011)
    assert np.all(np.isfinite(r.q))


@numba.njit(mbs.USER_FORCE_SIGNATURE)
def _constant_push(t, q, qd, Q):
    Q[0] += 3.0


def test_user_force_closed_form():
    m = mbs.Model("push")
    m.add_body("cart", mass=2.0, joint=mbs.Prismatic(names=("x",)))
    m.add_user_force(_constant_push)
    r = mbs.simulate(m, 2.0, dt_out=0.1)
    assert np.allclose(r.coord("x"), 0.5 * 1.5 * r.t**2, atol=1e-10)


def test_simulate_argument_errors():
    m = one_body()
    with pytest.raises(ValueError, match="method must be one of"):
        mbs.simulate(m, 1.0, method="euler")
    with pytest.raises(ValueError, match="t_end must be greater"):
        mbs.simulate(m, -1.0)
    with pytest.raises(ValueError, match=r"q0 must have shape \(1,\)"):
        mbs.simulate(m, 1.0, q0=[0.0, 1.0])


@pytest.mark.parametrize("axis", ["x", (1.0, 0.0), (True, False, False), [1, [0], 0],
                                  (0.0, np.nan, 1.0)])
def test_axis_must_be_three_finite_numbers(axis):
    with pytest.raises(ModelError, match=r"revolute joint of body 'arm': axis must be 3 finite "
                                         r"numbers, not all zero"):
        one_body(joint=mbs.Revolute(axis=axis))
    with pytest.raises(ModelError, match=r"prismatic joint of body 'arm': axis must be 3 finite "
                                         r"numbers, not all zero"):
        one_body(joint=mbs.Prismatic(axis=axis))


def test_a_free_body_turned_half_round_compiles():
    """The compile-time mass-matrix check normalizes the free joint's quaternion, which starts
    at the joint's fourth position (it used to normalize x, y, z, w: a body at the origin with
    quaternion (0, 1, 0, 0) then failed with numpy's LinAlgError)."""
    m = one_body(joint=mbs.Free(quaternion=(0.0, 2.0, 0.0, 0.0)))
    cm = m.compile()
    ws = cm.new_workspace()
    q = cm.q0.copy()
    q[3:7] /= np.linalg.norm(q[3:7])
    evaluate(cm, ws, 0.0, q, cm.v0, terms_only=True)
    assert np.allclose(np.diag(ws.M)[:3], 1.0) and np.allclose(ws.M[3:, 3:], np.eye(3))


def test_free_joint_vectors_must_be_finite_numbers():
    with pytest.raises(ModelError, match=r"free joint of body 'arm': position must be 3 finite "
                                         r"numbers, got 'abc'"):
        one_body(joint=mbs.Free(position="abc"))
    with pytest.raises(ModelError, match=r"free joint of body 'arm': quaternion must be 4 finite "
                                         r"numbers"):
        one_body(joint=mbs.Free(quaternion=(1.0, 0.0, 0.0)))


@pytest.mark.parametrize("names", [(7,), ("",), (None,)])
def test_coordinate_names_must_be_non_empty_strings(names):
    with pytest.raises(ModelError, match=r"joint of body 'arm': names\[0\] must be a non-empty "
                                         r"string"):
        one_body(joint=mbs.Revolute(names=names))


def test_coordinate_names_must_be_a_tuple_not_a_string():
    with pytest.raises(ModelError, match=r"joint of body 'arm': names must be a tuple of 1 "
                                         r"coordinate names, got 'phi'"):
        one_body(joint=mbs.Revolute(names="phi"))


@pytest.mark.parametrize("node, rule", [("tip", "must be an int"), (1.5, "must be an int"),
                                        (True, "must be an int"), (-1, "must be >= 0")])
def test_node_must_be_an_integer_index(node, rule):
    with pytest.raises(ModelError, match=rf"body 'arm': node \(an index of the parent's nodes\) "
                                         rf"{rule}"):
        one_body(node=node)


def test_node_given_as_a_numpy_integer_is_kept_as_an_int():
    body = one_body().add_body("hand", mass=1.0, parent="arm", node=np.int64(2))
    assert body.parent_node == 2 and type(body.parent_node) is int
