"""Cost of a right-hand-side evaluation of a free-floating modal flexible body.

The inertia invariants make the cost independent of the node count: compare 10 and 1000 nodes
at equal modes, and report 4, 8 and 16 modes. Each figure is the wall time of a fixed-step RK4
run divided by its evaluations (after JIT warm-up), best of 3.

    python -m benchmarks.bench_flexible
"""

from __future__ import annotations

import numpy as np

import mbs
from mbs.flex.flexible import flexible_body

from .common import best_of, machine, table


def body(n_nodes: int, ne: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    positions = np.zeros((n_nodes, 3))
    positions[:, 0] = np.linspace(0.0, 10.0, n_nodes)  # a beam along x: stiffening applies
    return flexible_body(
        "body", positions=positions,
        masses=rng.uniform(0.5, 2.0, n_nodes),
        inertias=np.tile(np.eye(3) * 0.01, (n_nodes, 1, 1)),
        phi=0.1 * rng.normal(size=(n_nodes, 3, ne)), psi=0.1 * rng.normal(size=(n_nodes, 3, ne)),
        stiffness=np.diag(rng.uniform(50.0, 100.0, ne)), rayleigh=(0.0, 1e-3))


def cost_per_evaluation(n_nodes: int, ne: int) -> tuple[float, int]:
    m = mbs.Model("floating")
    m.add_flexible_body("body", body(n_nodes, ne), joint=mbs.Free(angular_velocity=(0.3, 0.2, 1)))
    cm = m.compile()
    run = lambda: mbs.simulate(cm, 1.0, method="rk4", h=1e-3, dt_out=0.1, progress=False)  # noqa: E731
    r = run()
    wall = best_of(run)
    return wall / r.nfev * 1e6, r.nfev


def main():
    rows = []
    for n_nodes, ne in ((10, 8), (1000, 8), (50, 4), (50, 16)):
        us, nfev = cost_per_evaluation(n_nodes, ne)
        rows.append({"nodes": n_nodes, "modes": ne, "µs per evaluation": us, "evaluations": nfev})
    print(f"free-floating flexible body, RK4 h = 1 ms for 1 s; {machine()}")
    print(table(rows, ["nodes", "modes", "µs per evaluation", "evaluations"]))
    return rows


if __name__ == "__main__":
    main()
