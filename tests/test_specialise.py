"""The model-specialised right-hand side (generated straight-line code, real numba compiles)
against the generic kernels, the numpy reference and the hand-coded Eq. 3."""

from __future__ import annotations

import os
import subprocess
import sys
from types import SimpleNamespace

import numba
import numpy as np
import pytest
from conftest import random_state, random_tree

import mbs
from mbs.base.codes import LAW_POLYNOMIAL, PRISMATIC, REVOLUTE
from mbs.core.base_motion import mounted
from mbs.core.entry import RHS, entry_point, user_functions
from mbs.core.prescribed import Constant, HarmonicPulse, Polynomial, Spinup, Table
from mbs.core.reference import reference_terms
from mbs.core.specialise import MAX_COORDINATES, generate, reuse, scope_reason, specialise
from mbs.excitation.ground import add_ground_motion
from mbs.models import rotor_column as rc

TOL = 1e-12
LAWS = (Constant(0.3), Polynomial((0.1, -0.4, 0.25, 0.05)),
        HarmonicPulse(2.0, 3.0, 0.5, 1.5, 0.2), Spinup(4.0, 2.0))


def _rel(a, b):
    return np.abs(a - b).max() / max(np.abs(b).max(), 1e-300)


def _generic(cm, t, y):
    ws = cm.new_workspace()
    uf, um = user_functions(cm)
    dy = np.empty_like(y)
    status = entry_point(cm, RHS)(cm.arrays, ws, uf, um, float(t), y, dy)
    return status, dy, ws


def _specialised(cm, t, y):
    rhs, reason = specialise(cm)
    assert rhs is not None, reason
    dy = np.full_like(y, np.nan)
    return rhs.function(float(t), y, dy, rhs.params), dy


def _reference_accelerations(model, cm, q, v, qdd_p):
    """q̈_F from the numpy reference's M, B, S (Eq. 13), the prescribed q̈_P given. A moving
    base is given to the reference as the bodies it is compiled into (its frames in the tree)."""
    if model.ground_motion is not None:
        bodies, points = mounted(model)
        model = SimpleNamespace(bodies=bodies, points=points, forces=model.forces,
                                gravity=model.gravity, compile=lambda: cm)
    M, B, S = reference_terms(model, q, v)
    f, p = cm.arrays.free_v, cm.arrays.presc_v
    rhs = S[f] - B[f] - M[np.ix_(f, p)] @ qdd_p
    return np.linalg.solve(M[np.ix_(f, f)], rhs)


def _check_model(model, rng, states=3):
    cm = model.compile(solver="dense")
    assert scope_reason(cm) is None
    a = cm.arrays
    for _ in range(states):
        q, v = random_state(rng, cm)
        y = np.concatenate([q, v])
        t = rng.uniform(0.0, 3.0)
        status, dy_generic, ws = _generic(cm, t, y)
        status_s, dy = _specialised(cm, t, y)
        assert status == status_s == 0
        assert _rel(dy, dy_generic) < TOL
        # the numpy reference at the generic kernel's state on the laws
        qdd_f = _reference_accelerations(model, cm, ws.q.copy(), ws.v.copy(),
                                         ws.qdd[a.presc_v].copy())
        assert _rel(dy[a.nq + a.free_v], qdd_f) < TOL * 10
    return cm


# (bodies, joints): 1–12 bodies, every joint type in scope; coordinates stay within the limit
TREES = [(1, ("revolute",)), (2, ("fixed", "revolute", "prismatic", "free")),
         (3, ("fixed", "revolute", "prismatic", "free")), (5, ("fixed", "revolute", "prismatic")),
         (8, ("fixed", "revolute", "prismatic")), (12, ("fixed", "revolute"))]


@pytest.mark.parametrize("case", range(len(TREES)))
def test_rhs_equals_generic_and_reference_on_random_trees(case):
    n_bodies, joints = TREES[case]
    rng = np.random.default_rng(300 + case)
    model = random_tree(rng, n_bodies, joints=joints)
    cm = model.compile(solver="dense")
    scalar = [cm.q_names[i] for i in cm.arrays.scal_q]
    if len(scalar) > 1:  # a prescribed coordinate, each law in turn
        model.prescribe(scalar[0], LAWS[case % len(LAWS)])
    _check_model(model, rng)


def test_rhs_equals_generic_reference_and_eq3_on_rotor_column():
    rng = np.random.default_rng(11)
    cm = _check_model(rc.build(visuals=False), rng)
    source = generate(cm).source
    # straight-line code: no loops, one cos and one sin, the massless frames and the zero
    # entries gone (Eq. 3 itself is 8 lines)
    assert "for " not in source and "while " not in source
    assert source.count("np.cos(") == source.count("np.sin(") == 1
    assert source.count("\n") < 100
    eq3 = rc.eq3_rhs()
    for _ in range(3):
        y = rng.normal(size=8) * [1e-3, 1e-3, 1e-3, 3.0, 1e-2, 1e-2, 1e-2, 30.0]
        _, dy = _specialised(cm, 0.0, y)
        assert _rel(dy, eq3(0.0, y)) < TOL


@pytest.mark.parametrize("law", [HarmonicPulse(0.2 * 9.81 * np.pi, np.pi, 0.5, 5.0),
                                 Polynomial((0.0, 0.01, -0.02))])
def test_rhs_equals_generic_and_reference_with_ground_motion(law):
    model = rc.build(visuals=False)
    add_ground_motion(model, x=law)
    _check_model(model, np.random.default_rng(12), states=4)


def _specialised_run(cm, method, **kw):
    """The specialised run against the generic one. With fixed steps they agree to 1e-10. An
    adaptive run takes the generic run's steps only as far as round-off lets it: the two
    right-hand sides agree to ~1e-15 (the tests above hold them to 1e-12), and the step control,
    carried across the whole run, can turn such a difference into one more or one fewer
    rejected trial, after which each run takes its own steps; so their trial steps agree to
    one and their samples to the accuracy both were asked for, 10·rtol (1.5e-8 seen at rtol
    1e-8; what a wrong term would leave is far above it)."""
    generic = mbs.simulate(cm, 1.0, method=method, dt_out=0.05, progress=False, **kw)
    fast = mbs.simulate(cm, 1.0, method=method, dt_out=0.05, progress=False, specialise=True,
                        **kw)
    assert fast.meta["specialised"] and not generic.meta["specialised"]
    assert fast.success and generic.success
    if method == "rk4":
        assert fast.nsteps == generic.nsteps and fast.nfev == generic.nfev
        tol = 1e-10
    else:
        assert abs(fast.nsteps - generic.nsteps) <= 1
        assert abs(fast.nfev - generic.nfev) <= 16  # one trial step's stages
        tol = 10.0 * kw["rtol"]
    for a, b in ((fast.q, generic.q), (fast.qd, generic.qd), (fast.qdd, generic.qdd),
                 (fast.reactions, generic.reactions)):
        if b.size:
            assert _rel(a, b) < tol


@pytest.mark.parametrize("method", ["dopri5", "dop853", "rk4"])
def test_simulate_specialised_equals_generic(method):
    model = rc.build(visuals=False)
    add_ground_motion(model, x=HarmonicPulse(0.2 * 9.81 * np.pi, np.pi, 0.2, 5.0))
    kw = {"h": 1e-4} if method == "rk4" else {"rtol": 1e-8, "atol": 1e-10}
    _specialised_run(model.compile(), method, **kw)


def test_simulate_specialised_equals_generic_with_a_free_body():
    rng = np.random.default_rng(5)
    model = random_tree(rng, 2, joints=("free",))
    _specialised_run(model.compile(solver="dense"), "dop853", rtol=1e-8, atol=1e-10)


@numba.njit(mbs.USER_FORCE_SIGNATURE)
def _push(t, q, qd, Q):
    Q[0] += 1.0


def _out_of_scope_models():
    user = rc.build(visuals=False)
    user.add_user_force(_push)
    table = rc.build(visuals=False)
    add_ground_motion(table, x=Table(np.linspace(0.0, 1.0, 11), np.sin(np.arange(11.0))))
    chain = mbs.Model("chain")
    parent = "world"
    for i in range(MAX_COORDINATES + 1):
        chain.add_body(f"l{i}", mass=1.0, inertia=np.eye(3) * 0.1, parent=parent,
                       at=(0.0, 0.0, 0.0 if i == 0 else 1.0), joint=mbs.Revolute(axis=(0, 1, 0)))
        parent = f"l{i}"
    return {"user force": (user, "user generalized force"),
            "sampled law": (table, "sampled law"),
            "too many coordinates": (chain, "MAX_COORDINATES")}


@pytest.mark.parametrize("case", ["user force", "sampled law", "too many coordinates"])
def test_out_of_scope_falls_back_with_a_reason(case):
    model, words = _out_of_scope_models()[case]
    cm = model.compile()
    rhs, reason = specialise(cm)
    assert rhs is None and words in reason
    with pytest.raises(ValueError, match=words):
        generate(cm)
    res = mbs.simulate(cm, 0.01, method="dop853", dt_out=0.01, progress=False, specialise=True)
    assert res.success and not res.meta["specialised"]
    assert words in res.meta["specialise_reason"]


def test_flexible_bodies_are_out_of_scope():
    cm = rc.build(visuals=False).compile()
    # the arrays' type flag that says a model has flexible bodies (a flexible model's compile
    # takes a minute of its own): the reason, and no generation
    stand_in = SimpleNamespace(name=cm.name, arrays=cm.arrays._replace(flexible=1),
                               prescribed_names=[])
    assert "flexible" in scope_reason(stand_in)
    with pytest.raises(ValueError, match="flexible"):
        generate(stand_in)


def test_a_changed_number_reuses_the_file_and_gives_the_new_physics():
    base = rc.build(visuals=False).compile()
    other = rc.build(visuals=False, c2=2.5e5, m2=1234.0, e=0.005, tau=3.0).compile()
    g0, g1 = generate(base), generate(other)
    assert g0.key == g1.key and g0.source == g1.source
    assert not np.array_equal(g0.params, g1.params)
    r0, _ = specialise(base)
    stamp = r0.path.stat().st_mtime_ns
    r1, _ = specialise(other)
    assert r1.path == r0.path and r1.function is r0.function
    assert r1.params.tobytes() == g1.params.tobytes()  # gathered, not generated (reuse)
    assert r1.path.stat().st_mtime_ns == stamp  # not rewritten: numba's cache stays valid
    y = np.array([1e-3, -2e-3, 5e-4, 0.7, 1e-2, -3e-2, 2e-2, 25.0])
    dy = np.empty(8)
    r1.function(0.0, y, dy, r1.params)
    params = {"c2": 2.5e5, "m2": 1234.0, "e": 0.005, "tau": 3.0}
    assert _rel(dy, rc.eq3_rhs(params)(0.0, y)) < TOL
    _, dy0 = _specialised(base, 0.0, y)
    assert _rel(dy0, dy) > 1e-3  # the numbers do change the physics


def test_a_second_process_loads_the_kernel_from_numbas_cache():
    specialise(rc.build(visuals=False).compile())  # compiled and cached in this process
    code = ("import mbs; from mbs.models import rotor_column as rc; "
            "from mbs.core.specialise import specialise; "
            "r, _ = specialise(rc.build(visuals=False).compile()); "
            "print(sum(r.function.stats.cache_hits.values()), "
            "sum(r.function.stats.cache_misses.values()))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=dict(os.environ), check=True)
    hits, misses = map(int, out.stdout.split())
    assert hits == 1 and misses == 0


def test_mbs_run_specialise_equals_the_generic_run(tmp_path):
    def run(*extra):
        out = tmp_path / ("fast" if extra else "generic")
        p = subprocess.run([sys.executable, "-m", "mbs", "run", "rotor_column", "--scenario",
                            "earthquake", "--t-end", "1", "--set", "quake_start=0.2", "--out",
                            str(out), "--no-progress", "--no-plots", "--no-viewer", *extra],
                           capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stderr
        return mbs.Result.load(out / "result.npz")

    fast, generic = run("--specialise"), run()
    assert fast.meta["specialised"] and not generic.meta["specialised"]
    # equal to the accuracy both were asked for (see _specialised_run)
    tol = 10.0 * generic.meta["rtol"]
    assert abs(fast.nsteps - generic.nsteps) <= 1
    assert _rel(fast.q, generic.q) < tol and _rel(fast.reactions, generic.reactions) < tol
    help_text = subprocess.run([sys.executable, "-m", "mbs", "run", "--help"],
                               capture_output=True, text=True, timeout=600).stdout
    assert "--specialise" in help_text


def test_specialise_must_be_a_flag():
    with pytest.raises(mbs.ModelError, match="specialise must be True or False"):
        mbs.simulate(rc.build(visuals=False), 0.1, specialise="yes")


# -- the numbers of a structure generated before, gathered without generating (reuse) ---------

def _stand_in(cm, **arrays):
    """``cm`` with some of its arrays replaced (what generate and reuse read of a model)."""
    return SimpleNamespace(name=cm.name, arrays=cm.arrays._replace(**arrays),
                           prescribed_names=cm.prescribed_names)


def _other_numbers(cm, rng):
    """``cm`` with every number of its arrays scaled by its own factor in [1.05, 1.5): the zero
    pattern, the signs and the identity markers kept, every value new."""
    a = cm.arrays
    new = {}
    for name, x in zip(a._fields, a, strict=True):
        if isinstance(x, np.ndarray) and x.dtype.kind == "f":
            new[name] = x * rng.uniform(1.05, 1.5, size=x.shape)
    identity = np.all(a.mrot == np.eye(3), axis=(1, 2))
    new["mrot"][identity] = np.eye(3)
    return _stand_in(cm, **new)


def _rotor_column_with_laws():
    model = rc.build(visuals=False)
    add_ground_motion(model, x=HarmonicPulse(2.0, 3.0, 0.5, 1.5, 0.2),
                      y=Polynomial((0.0, 0.01, -0.02)))
    return model


def _reuse_equals_generate(cm, other):
    base = generate(cm)  # recorded
    reused = reuse(other)
    assert reused is not None
    fresh = generate(other)
    assert reused.key == fresh.key == base.key and reused.source == fresh.source
    assert reused.params.dtype == fresh.params.dtype
    assert reused.params.tobytes() == fresh.params.tobytes()  # bitwise
    assert not np.array_equal(fresh.params, base.params)  # other numbers, read from `other`


@pytest.mark.parametrize("case", range(len(TREES)))
def test_reuse_gives_generates_numbers_on_random_trees(case):
    n_bodies, joints = TREES[case]
    rng = np.random.default_rng(700 + case)
    model = random_tree(rng, n_bodies, joints=joints)
    cm = model.compile(solver="dense")
    scalar = [cm.q_names[i] for i in cm.arrays.scal_q]
    if len(scalar) > 1:  # a prescribed coordinate, each law in turn
        model.prescribe(scalar[0], LAWS[case % len(LAWS)])
        cm = model.compile(solver="dense")
    _reuse_equals_generate(cm, _other_numbers(cm, rng))


def test_reuse_gives_generates_numbers_on_rotor_column_cases():
    cm = _rotor_column_with_laws().compile()
    _reuse_equals_generate(cm, _other_numbers(cm, np.random.default_rng(8)))
    for numbers in ({"tau": 3.0, "e": 0.005}, {"c2": 2.5e5, "m2": 1234.0, "b1": 7.0e3}):
        other = rc.build(visuals=False, **numbers).compile()
        _reuse_equals_generate(rc.build(visuals=False).compile(), other)


def _changed(cm, field, index, value):
    x = getattr(cm.arrays, field).copy()
    x[index] = value
    if field == "inertia_o":  # symmetric
        x[(index[0], index[2], index[1])] = value
    return _stand_in(cm, **{field: x})


def _structural_changes():
    """(model, the same model with one structural feature changed): each kind of decision
    of the generator on the arrays."""
    rotor = _rotor_column_with_laws().compile()
    tree_model = random_tree(np.random.default_rng(41), 3, joints=("revolute", "prismatic"))
    tree = tree_model.compile()
    a, t = rotor.arrays, tree.arrays
    turned = np.array([[np.cos(0.3), -np.sin(0.3), 0.0], [np.sin(0.3), np.cos(0.3), 0.0],
                       [0.0, 0.0, 1.0]])
    massless = int(np.flatnonzero(a.mass == 0.0)[0])
    frame = t.sd_frame.copy()  # world ↔ a's body axes, for an element whose a is a body
    on_body = int(np.flatnonzero(t.pt_body[t.sd_a] >= 0)[0])
    frame[on_body] = 1 - frame[on_body]
    joint = t.jtype.copy()  # revolute ↔ prismatic
    joint[0] = PRISMATIC if joint[0] == REVOLUTE else REVOLUTE
    kind = a.presc_kind.copy()
    kind[0] = LAW_POLYNOMIAL
    return {
        "a zero offset becomes nonzero": (rotor, _changed(rotor, "pt_pos", (0, 1), 0.1)),
        "an offset becomes zero": (tree, _changed(tree, "offset", (1, 0), 0.0)),
        "a mass centre becomes zero": (tree, _changed(tree, "com", (2, 1), 0.0)),
        "an off-diagonal inertia becomes zero": (tree, _changed(tree, "inertia_o", (0, 0, 1),
                                                                0.0)),
        "a gravity component becomes zero": (tree, _changed(tree, "gravity", 2, 0.0)),
        "a stiffness becomes zero": (tree, _changed(tree, "sd_k", (0, 1), 0.0)),
        "a drive coefficient becomes zero": (rotor, _changed(rotor, "cf_coeff", (0, 2), 0.0)),
        "a damping becomes zero": (rotor, _changed(rotor, "cs_d", 1, 0.0)),
        "an armature becomes nonzero": (rotor, _changed(rotor, "armature", 3, 0.01)),
        "a law parameter becomes zero": (rotor, _changed(rotor, "presc_par", (1, 1), 0.0)),
        "an identity marker turns": (rotor, _changed(rotor, "mrot", 1, turned)),
        "an identity marker turns half a turn (its zeros kept)": (rotor, _changed(
            rotor, "mrot", 1, np.diag([1.0, -1.0, -1.0]))),
        "a marker becomes the identity": (tree, _changed(tree, "mrot", 1, np.eye(3))),
        "a general axis goes onto a coordinate axis": (tree, _changed(
            tree, "axis", 0, (0.0, 0.0, 1.7))),
        "an axis along a coordinate axis flips": (rotor, _changed(rotor, "axis", 0,
                                                                  (-1.0, 0.0, 0.0))),
        "a massless frame gets a mass": (rotor, _changed(rotor, "mass", massless, 2.0)),
        "a mass becomes negative": (tree, _changed(tree, "mass", 0, -1.0)),
        "an element's axes change": (tree, _stand_in(tree, sd_frame=frame)),
        "a law kind changes": (rotor, _stand_in(rotor, presc_kind=kind)),
        "a joint type changes": (tree, _stand_in(tree, jtype=joint)),
    }


@pytest.mark.parametrize("change", list(_structural_changes()))
def test_a_changed_structure_does_not_take_the_fast_path(change):
    cm, changed = _structural_changes()[change]
    base = generate(cm)
    assert reuse(changed) is None  # refused: its own structure
    fresh = generate(changed)
    assert fresh.key != base.key  # the change was structural: the source differs
    again = reuse(changed)  # recorded now, beside the first
    assert again.key == fresh.key and again.params.tobytes() == fresh.params.tobytes()
    assert reuse(cm).key == base.key
