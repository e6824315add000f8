"""Forward dynamics q̈ = FD(q, q̇, τ) of a serial chain of N rigid links: mbs's two solvers
against Pinocchio.

The chain: N links of length 0.3 m hanging from the world by revolute joints whose axes
alternate between Z and Y, each link with its own mass (0.5…2 kg), a mass centre near its
middle and a full (rotated) inertia tensor, under gravity −9.81 m/s² along Z; the same links
in mbs (``Model.add_body`` with ``Revolute``) and in Pinocchio (``Model.addJoint`` /
``appendBodyToJoint``). At a random state all must give the same q̈ to 1e-9 relative: an
independent check of the engine's kinematics, virtual-work assembly and solves.

Timing, after JIT warm-up, cycling through 16 random states, the three in turn in one process,
best of ``repeat`` rounds:

- mbs dense and mbs ABA: many calls of ``mbs.core.kernels.accelerations`` inside one numba loop,
  the chain compiled with ``solver="dense"`` (assemble M, B, S by virtual work, then a Cholesky
  solve) and with ``solver="aba"`` (the articulated-body algorithm, O(N),
  ``mbs.core.kernels_aba``), with the default user functions passed as function pointers as the
  integrators pass them, so that Python's dispatch (~100 µs per call from Python) does not count;
- Pinocchio: many calls of ``pin.aba`` (articulated-body algorithm, O(N)) in a Python loop;
  its per-call time includes Python's call overhead (about a microsecond).

The growth of the cost with N is the log–log slope between consecutive N.

    python -m benchmarks.bench_chain [--quick] [--n 2,4,8,16,32,64,128]
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np

import mbs
from mbs.base.signatures import USER_FORCE_TYPE, USER_MOTION_TYPE, no_user_force, no_user_motion
from mbs.core.kernels import accelerations

from .common import machine, peer, peer_versions, skipped, table, time_rows

LINK = 0.3  # m
GRAVITY = (0.0, 0.0, -9.81)  # m/s²
N_LINKS = (2, 4, 8, 16, 32, 64, 128)
AGREEMENT = 1e-9  # relative
#: the timed columns: mbs's solvers (``compile(solver=...)``) and Pinocchio
SOLVERS = {"mbs dense [µs/call]": "dense", "mbs ABA [µs/call]": "aba"}
PINOCCHIO = "Pinocchio aba [µs/call]"
COLUMNS = ["N", *SOLVERS, PINOCCHIO, "dense / Pinocchio", "ABA / Pinocchio", "ABA / dense",
           "dense growth", "ABA growth", "Pinocchio growth", "q̈ rel. difference"]


def links(n: int, seed: int = 0) -> list[dict]:
    """Random link data: mass [kg], mass centre [m] (link frame), inertia about the mass centre
    [kg·m²] (link axes), joint axis."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        q, r = np.linalg.qr(rng.normal(size=(3, 3)))
        rot = q * np.sign(np.diag(r))
        moments = rng.uniform(0.02, 0.04, 3)  # any three in [a, 2a] are physical
        out.append({"mass": rng.uniform(0.5, 2.0),
                    "com": np.array([LINK / 2, 0.0, 0.0]) + rng.uniform(-0.02, 0.02, 3),
                    "inertia": rot @ np.diag(moments) @ rot.T,
                    "axis": (0.0, 0.0, 1.0) if k % 2 == 0 else (0.0, 1.0, 0.0)})
    return out


def mbs_chain(data: list[dict], solver: str = "auto") -> mbs.CompiledModel:
    m = mbs.Model(f"chain{len(data)}", gravity=GRAVITY)
    parent = "world"
    for k, link in enumerate(data):
        name = f"link{k}"
        m.add_body(name, mass=link["mass"], com=link["com"], inertia=link["inertia"],
                   parent=parent, joint=mbs.Revolute(axis=link["axis"]),
                   at=(0.0, 0.0, 0.0) if k == 0 else (LINK, 0.0, 0.0))
        parent = name
    return m.compile(solver=solver)


def pinocchio_chain(data: list[dict]):
    import pinocchio as pin

    model = pin.Model()
    model.gravity = pin.Motion(np.array(GRAVITY), np.zeros(3))
    parent = 0
    for k, link in enumerate(data):
        joint = pin.JointModelRZ() if link["axis"][2] else pin.JointModelRY()
        placement = pin.SE3(np.eye(3), np.array([0.0 if k == 0 else LINK, 0.0, 0.0]))
        jid = model.addJoint(parent, joint, placement, f"joint{k}")
        model.appendBodyToJoint(jid, pin.Inertia(link["mass"], link["com"], link["inertia"]),
                                pin.SE3.Identity())
        parent = jid
    return model


def _fd_loop(m, ws, states, n_calls, uf, um):
    """``n_calls`` evaluations of q̈ cycling through ``states`` (rows y = (q, v))."""
    check = 0.0
    for i in range(n_calls):
        accelerations(m, ws, 0.0, states[i % states.shape[0]], uf, um)
        check += ws.qdd[0]
    return check


_LOOPS: dict = {}


def fd_loop(cm, ws):
    """The numba loop over ``accelerations`` for these argument types (compiled, or loaded from
    numba's cache, once)."""
    a = cm.arrays
    key = (numba.typeof(a), numba.typeof(ws))
    if key not in _LOOPS:
        disp = numba.njit(cache=True)(_fd_loop)
        disp.compile(numba.types.float64(key[0], key[1], numba.types.float64[:, ::1],
                                         numba.types.int64, USER_FORCE_TYPE, USER_MOTION_TYPE))
        disp.disable_compile()
        _LOOPS[key] = disp
    return _LOOPS[key]


def states(n: int, count: int = 16, seed: int = 1) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1.0, 1.0, (count, 2 * n))


def mbs_accelerations(cm, y: np.ndarray) -> np.ndarray:
    ws = cm.new_workspace()
    fd_loop(cm, ws)(cm.arrays, ws, np.ascontiguousarray(y[None, :]), 1, no_user_force,
                    no_user_motion)
    return ws.qdd.copy()


def compare(n: int, seed: int = 0) -> float:
    """Largest |q̈_mbs − q̈_Pinocchio| over max |q̈|, of both solvers of mbs, at a random state
    of the N-link chain."""
    import pinocchio as pin

    data = links(n, seed)
    y = states(n, 1, seed + 1)[0]
    model = pinocchio_chain(data)
    a_pin = pin.aba(model, model.createData(), y[:n].copy(), y[n:].copy(), np.zeros(n))
    return max(float(np.max(np.abs(mbs_accelerations(mbs_chain(data, solver), y) - a_pin))
                     / np.max(np.abs(a_pin))) for solver in SOLVERS.values())


def mbs_runner(n: int, calls: int, solver: str = "dense"):
    """A function that evaluates q̈ of the N-link chain ``calls`` times in a numba loop, the
    chain compiled with ``solver``."""
    cm = mbs_chain(links(n), solver)
    ws = cm.new_workspace()
    ys = states(n)
    loop = fd_loop(cm, ws)

    def run():
        loop(cm.arrays, ws, ys, calls, no_user_force, no_user_motion)

    run()  # compiles or loads the loop
    return run


def pinocchio_runner(n: int, calls: int):
    """A function that calls ``pin.aba`` on the N-link chain ``calls`` times from Python."""
    import pinocchio as pin

    model = pinocchio_chain(links(n))
    data = model.createData()
    ys = states(n)
    qs = [ys[i, :n].copy() for i in range(len(ys))]
    vs = [ys[i, n:].copy() for i in range(len(ys))]
    tau = np.zeros(n)
    aba = pin.aba

    def run():
        k = len(qs)
        for i in range(calls):
            aba(model, data, qs[i % k], vs[i % k], tau)

    return run


def _calls(make, n: int, budget: float, repeat: int) -> int:
    """Calls per timing so that ``repeat`` timings take about ``budget`` seconds."""
    probe = make(n, 16)
    probe()  # a first call: the warm-up
    t0 = time.perf_counter()
    probe()
    per_call = max((time.perf_counter() - t0) / 16, 1e-8)
    return max(16, int(budget / repeat / per_call))


def run(n_links=N_LINKS, quick: bool = False, repeat: int | None = None,
        budget: float | None = None) -> dict:
    """Rows per N: µs per call of each, their ratio, growth exponents and the q̈ difference.
    ``budget`` [s] is roughly the time spent timing each N and engine; the engines (mbs dense,
    mbs ABA, Pinocchio) are timed in turn, ``repeat`` rounds, best of."""
    repeat = repeat or (1 if quick else 5)
    budget = budget or (0.05 if quick else 0.5)
    have_pin = peer("pinocchio") is not None
    rows = []
    for n in n_links:
        engines = {column: (lambda n, calls, s=solver: mbs_runner(n, calls, s))
                   for column, solver in SOLVERS.items()}
        if have_pin:
            engines[PINOCCHIO] = pinocchio_runner
        timed = []
        for column, make in engines.items():
            calls = _calls(make, n, budget, repeat)
            timed.append({"column": column, "calls": calls, "run": make(n, calls)})
        time_rows(timed, repeat)
        row = {"N": n}
        for t in timed:
            row[t["column"]] = t["wall [s]"] / t["calls"] * 1e6
        dense, aba = (row[c] for c in SOLVERS)
        row["ABA / dense"] = aba / dense
        if have_pin:
            row["dense / Pinocchio"] = dense / row[PINOCCHIO]
            row["ABA / Pinocchio"] = aba / row[PINOCCHIO]
            row["q̈ rel. difference"] = compare(n)
        rows.append(row)
    growth = {"dense growth": "mbs dense [µs/call]", "ABA growth": "mbs ABA [µs/call]"}
    if have_pin:
        growth["Pinocchio growth"] = PINOCCHIO
    for prev, row in zip(rows[:-1], rows[1:]):
        span = np.log(row["N"] / prev["N"])
        for name, column in growth.items():
            row[name] = f"N^{np.log(row[column] / prev[column]) / span:.2f}"
    out = {"rows": rows}
    if not have_pin:
        out["skipped"] = skipped("pinocchio")
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="shorter timing loops, one repeat")
    ap.add_argument("--n", default=",".join(map(str, N_LINKS)), help="comma-separated N")
    args = ap.parse_args(argv)
    out = run(tuple(int(s) for s in args.n.split(",")), args.quick)
    print(f"forward dynamics of an N-link chain; {machine()}; {peer_versions()}")
    if "skipped" in out:
        print(out["skipped"])
    print(table(out["rows"], COLUMNS))
    return out


if __name__ == "__main__":
    main()
