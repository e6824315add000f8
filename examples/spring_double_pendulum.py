"""A 3-D double pendulum hanging from a vertical spring, built from scratch with the public API.

Run:  python examples/spring_double_pendulum.py [--t-end 10] [--out spring_double_pendulum.png]

A carriage slides vertically on a spring (prismatic joint with a coordinate spring); two links
hang from it on hinges whose axes are not parallel, so the motion is fully three-dimensional.
Without damping the mechanical energy must stay constant: the script prints its drift.
"""

from __future__ import annotations

import argparse

import numpy as np

import mbs
from mbs.analysis.energy import mechanical_energy


def build() -> mbs.Model:
    m = mbs.Model("spring double pendulum", gravity=(0.0, 0.0, -9.81))
    # Carriage: 2 kg on a vertical slider from the fixed ground frame "world", held by a
    # 400 N/m spring.
    m.add_body("carriage", mass=2.0, inertia=(0.01, 0.01, 0.01), parent="world",
               joint=mbs.Prismatic(axis=(0, 0, 1), names=("z",)))
    m.add_coordinate_spring("spring", "z", stiffness=400.0, rest=0.0)
    # Upper link: 1 kg, 0.6 m, hinge about X.
    m.add_body("upper", mass=1.0, com=(0, 0, -0.3), inertia=(0.03, 0.03, 0.001),
               parent="carriage", joint=mbs.Revolute(axis=(1, 0, 0), q0=0.8, names=("theta1",)))
    # Lower link: 0.5 kg, 0.4 m, hinge about an oblique axis at the upper link's tip.
    m.add_body("lower", mass=0.5, com=(0, 0, -0.2), inertia=(0.007, 0.007, 0.0005),
               parent="upper", at=(0, 0, -0.6),
               joint=mbs.Revolute(axis=(0, 1, 1), q0=-0.4, qd0=3.0, names=("theta2",)))
    m.add_point("tip", "lower", (0, 0, -0.4))
    return m


def main(argv=None) -> mbs.Result:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=10.0)
    ap.add_argument("--out", default="spring_double_pendulum.png")
    args = ap.parse_args(argv)

    model = build()
    cm = model.compile()
    result = mbs.simulate(cm, args.t_end, dt_out=0.01, rtol=1e-10, atol=1e-12)
    print(result.message)
    energy = np.array([mechanical_energy(cm, q, v)["total"] for q, v in zip(result.q, result.qd)])
    print(f"energy drift over {args.t_end:g} s: {np.ptp(energy):.3e} J "
          f"(of {abs(energy[0]):.3f} J)")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return result
    fig, axs = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for name in ("z", "theta1", "theta2"):
        axs[0].plot(result.t, result.coord(name), label=name)
    axs[0].set(xlabel="t [s]", ylabel="coordinate [m or rad]", title="coordinates")
    axs[0].legend()
    axs[1].plot(result.t, energy - energy[0])
    axs[1].set(xlabel="t [s]", ylabel="E − E(0) [J]", title="energy error")
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}")
    return result


if __name__ == "__main__":
    main()
