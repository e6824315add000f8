"""Cost of a right-hand-side evaluation of a free-floating modal flexible body.

The inertia invariants make the cost independent of the node count (10 and 1000 nodes at equal
modes), and the body kernels are matrix–vector products in the modes (``mbs.flex.kernels``,
"Cost per call"). Rows for 1, 2, 4, 8, 16 and 32 modes on 10 and 1000 nodes run side by side
in one process: each figure is the wall time of a fixed-step RK4 run divided by its evaluations
(after JIT warm-up), the best of ``repeat`` rounds that each run every row once, in turn. The
ratio of 32 to 8 modes is printed per node count.

Then a wide tree: a hub with 4, 8 and 16 flexible spokes of 4 modes, each carrying a tip mass
(so that no spoke is a leaf whose modes the solve condenses), its M_FF factored by Cholesky
(``solver="condensed"``) and along the tree (``solver="tree"``, what ``"auto"`` takes here),
side by side in the same way.

    python -m benchmarks.bench_flexible
"""

from __future__ import annotations

import numpy as np

import mbs
from mbs.flex.flexible import flexible_body

from .common import machine, table, time_rows

MODES = (1, 2, 4, 8, 16, 32)
NODES = (10, 1000)
T_END = 0.25  # simulated time of one timed run [s]
H = 1e-3      # RK4 step [s]


def body(n_nodes: int, ne: int, seed: int = 0):
    """A random beam along body x (stiffening applies) with ``n_nodes`` nodes, ``ne`` modes."""
    rng = np.random.default_rng(seed)
    positions = np.zeros((n_nodes, 3))
    positions[:, 0] = np.linspace(0.0, 10.0, n_nodes)
    return flexible_body(
        "body", positions=positions,
        masses=rng.uniform(0.5, 2.0, n_nodes),
        inertias=np.tile(np.eye(3) * 0.01, (n_nodes, 1, 1)),
        phi=0.1 * rng.normal(size=(n_nodes, 3, ne)), psi=0.1 * rng.normal(size=(n_nodes, 3, ne)),
        stiffness=np.diag(rng.uniform(50.0, 100.0, ne)), rayleigh=(0.0, 1e-3))


def floating_model(n_nodes: int, ne: int) -> mbs.CompiledModel:
    """The body on a free joint, spinning, compiled."""
    m = mbs.Model("floating")
    m.add_flexible_body("body", body(n_nodes, ne), joint=mbs.Free(angular_velocity=(0.3, 0.2, 1)))
    return m.compile()


def spokes_model(n_spokes: int, ne: int) -> mbs.Model:
    """A hub on a revolute joint about z with ``n_spokes`` flexible beams of ``ne`` modes
    (:func:`body`, 10 nodes, 10 m) around it, each with a 20 kg tip mass fixed on its last
    node."""
    m = mbs.Model("spokes")
    m.add_body("hub", mass=500.0, inertia=(50.0, 50.0, 80.0),
               joint=mbs.Revolute(axis=(0, 0, 1), qd0=1.0))
    for k in range(n_spokes):
        c, s = np.cos(2 * np.pi * k / n_spokes), np.sin(2 * np.pi * k / n_spokes)
        rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        m.add_flexible_body(f"spoke{k}", body(10, ne, seed=k), parent="hub",
                            at=(0.5 * c, 0.5 * s, 0.0), orientation=rot, joint=mbs.Fixed())
        m.add_body(f"tip{k}", mass=20.0, inertia=(0.1, 0.1, 0.1), parent=f"spoke{k}", node=9,
                   joint=mbs.Fixed())
    return m


def spokes_rows(repeat: int = 15) -> list[dict]:
    """One timed row per (spokes, solver) with 4 modes a spoke."""
    out = []
    for n in (4, 8, 16):
        model = spokes_model(n, 4)
        for solver in ("condensed", "tree"):
            run = _runner(model.compile(solver=solver))
            out.append({"spokes": n, "free coordinates": 1 + 4 * n, "solver": solver,
                        "run": run, "evaluations": run().nfev})
    time_rows(out, repeat)
    for r in out:
        r["µs per evaluation"] = r["wall [s]"] / r["evaluations"] * 1e6
    return out


def _runner(cm: mbs.CompiledModel):
    """A call that runs the fixed-step RK4 simulation of ``cm`` and returns its Result."""
    def run() -> mbs.Result:
        return mbs.simulate(cm, T_END, method="rk4", h=H, dt_out=T_END, progress=False)
    return run


def rows(repeat: int = 15) -> list[dict]:
    """One timed row per (nodes, modes): ``"µs per evaluation"`` and ``"evaluations"``."""
    out = []
    for n_nodes in NODES:
        for ne in MODES:
            run = _runner(floating_model(n_nodes, ne))
            out.append({"nodes": n_nodes, "modes": ne, "run": run, "evaluations": run().nfev})
    time_rows(out, repeat)
    for r in out:
        r["µs per evaluation"] = r["wall [s]"] / r["evaluations"] * 1e6
    return out


def ratios(result: list[dict], high: int = 32, low: int = 8) -> dict[int, float]:
    """Per node count, the cost of ``high`` modes over that of ``low`` modes."""
    us = {(r["nodes"], r["modes"]): r["µs per evaluation"] for r in result}
    return {n: us[n, high] / us[n, low] for n in NODES}


def main(repeat: int = 15) -> list[dict]:
    result = rows(repeat)
    print(f"free-floating flexible body, RK4 h = {H * 1e3:g} ms for {T_END:g} s, best of "
          f"{repeat} rounds; {machine()}")
    print(table(result, ["nodes", "modes", "µs per evaluation", "evaluations"]))
    print("32 modes / 8 modes: " + ", ".join(f"{v:.2f} ({n} nodes)"
                                             for n, v in ratios(result).items()))
    spokes = spokes_rows(repeat)
    print("hub with flexible spokes of 4 modes, each with a tip mass: M_FF by Cholesky "
          "(condensed) or along the tree")
    print(table(spokes, ["spokes", "free coordinates", "solver", "µs per evaluation",
                         "evaluations"]))
    return result


if __name__ == "__main__":
    main()
