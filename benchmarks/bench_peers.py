"""The ``rotor_column`` run-up in Exudyn, built from Exudyn's own items, against mbs.

The system of Eq. 3 as an Exudyn user would build it:

- stator: a point mass m1 (``NodePoint2D`` + ``ObjectMassPoint2D``), its Y coordinate held by a
  ``CoordinateConstraint`` to ground, the column as a ``CoordinateSpringDamper`` (c1, b1) on X;
- rotor: a 2-D rigid body (``NodeRigidBody2D`` + ``ObjectRigidBody2D``, mass m2, inertia J_C)
  whose node is the mass centre, dampers b2, b3 as ``CoordinateSpringDamper`` on its X and Y;
- shaft: an ``ObjectConnectorCartesianSpringDamper`` (c2 along X and Y) from the stator to a
  ``MarkerBodyPosition`` on the rotor at the eccentricity, local position (−e, 0, 0);
- drive M0 − 12·Ω − 0.5·Ω²: either a ``LoadTorqueVector`` with a Python
  ``loadVectorUserFunction`` that reads Ω from the rotor node ("python"), or the same law as the
  force of a ``CoordinateSpringDamper`` on the rotor angle whose ``springForceUserFunction`` is
  turned into an Exudyn symbolic user function, evaluated in C++ ("symbolic").

Integrated by ``SolveDynamic`` with Exudyn's DOPRI5 (error control; ``numberOfSteps`` set so
that the largest step, t_end / numberOfSteps = 1 s, does not bind) and its implicit
generalized-α (fixed step), each at the loosest setting of the ladders of
:mod:`benchmarks.bench_rotor_column` that keeps |ΔΩ(t_end)| < 1e-3 rad/s against DOP853 on Eq. 3
at rtol 1e-12. The wall time is that of ``SolveDynamic`` alone (the system is built and
assembled once), best of ``repeat`` rounds. Right-hand-side evaluations are counted as calls of the
Python drive function; the symbolic variant takes the count of the Python run with the same
steps.

    python -m benchmarks.bench_peers [--quick]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from mbs.models import rotor_column as rc

from .bench_rotor_column import (
    ACCURACY,
    STEPS,
    T_END,
    TIGHT,
    TOLS,
    agreement,
    reference_state,
)
from .common import loosest, machine, peer, peer_versions, skipped, table, time_rows

MAX_STEP = 1.0  # s: the largest step Exudyn's DOPRI5 may take (t_end / numberOfSteps)


class ExudynRotor:
    """The rotor_column system assembled in an Exudyn ``MainSystem`` (see the module doc)."""

    def __init__(self, params: dict | None = None, drive: str = "python"):
        import exudyn as exu
        from exudyn.itemInterface import (
            CartesianSpringDamper,
            CoordinateConstraint,
            CoordinateSpringDamper,
            LoadTorqueVector,
            MarkerBodyPosition,
            MarkerBodyRigid,
            MarkerNodeCoordinate,
            NodePoint2D,
            NodePointGround,
            NodeRigidBody2D,
            ObjectMassPoint2D,
            ObjectRigidBody2D,
        )

        if drive not in ("python", "symbolic"):
            raise ValueError(f"drive must be 'python' or 'symbolic', got {drive!r}")
        p = {k: v[0] for k, v in rc.PARAMETERS.items()}
        p.update(params or {})
        self.exu = exu
        self.drive = drive
        self.calls = 0
        self.sc = exu.SystemContainer()
        mbs = self.mbs = self.sc.AddSystem()

        def coordinate(node, i):
            return mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=i))

        ground = coordinate(mbs.AddNode(NodePointGround()), 0)
        self.stator_node = mbs.AddNode(NodePoint2D())
        stator = mbs.AddObject(ObjectMassPoint2D(mass=p["m1"], nodeNumber=self.stator_node))
        self.rotor_node = mbs.AddNode(NodeRigidBody2D())
        rotor = mbs.AddObject(ObjectRigidBody2D(mass=p["m2"], inertia=p["J_C"],
                                                nodeNumber=self.rotor_node))
        mbs.AddObject(CoordinateConstraint(markerNumbers=[ground,
                                                          coordinate(self.stator_node, 1)]))
        mbs.AddObject(CoordinateSpringDamper(markerNumbers=[ground,
                                                            coordinate(self.stator_node, 0)],
                                             stiffness=p["c1"], damping=p["b1"]))
        for axis, b in ((0, p["b2"]), (1, p["b3"])):
            mbs.AddObject(CoordinateSpringDamper(
                markerNumbers=[ground, coordinate(self.rotor_node, axis)], damping=b))
        shaft_stator = mbs.AddMarker(MarkerBodyPosition(bodyNumber=stator))
        shaft_rotor = mbs.AddMarker(MarkerBodyPosition(bodyNumber=rotor,
                                                       localPosition=[-p["e"], 0.0, 0.0]))
        mbs.AddObject(CartesianSpringDamper(markerNumbers=[shaft_stator, shaft_rotor],
                                            stiffness=[p["c2"], p["c2"], 0.0]))
        m0, kd, kc = 300.0 * p["tau"], p["k_d"], p["k_c"]
        node = self.rotor_node
        angular_velocity = exu.OutputVariableType.AngularVelocity
        if drive == "python":
            def torque(mbs_, t, load):
                self.calls += 1
                om = mbs_.GetNodeOutput(node, angular_velocity)[2]
                return [0.0, 0.0, m0 - kd * om - kc * om * om]

            mbs.AddLoad(LoadTorqueVector(markerNumber=mbs.AddMarker(
                MarkerBodyRigid(bodyNumber=rotor)), loadVectorUserFunction=torque))
        else:
            from exudyn.utilities import CreateSymbolicUserFunction

            # the connector's force f acts as −f on the rotor angle: f = −(M0 − kd·Ω − kc·Ω²)
            def resisting(mbs_, t, item, u, v, k, d, offset):
                return -m0 + kd * v + kc * v * v

            co = mbs.AddObject(CoordinateSpringDamper(
                markerNumbers=[ground, coordinate(self.rotor_node, 2)],
                springForceUserFunction=resisting))
            # keep the symbolic function alive as long as the system
            self.symbolic = CreateSymbolicUserFunction(mbs, resisting,
                                                       "springForceUserFunction", co)
            mbs.SetObjectParameter(co, "springForceUserFunction", self.symbolic)
        mbs.Assemble()

    def settings(self, solver: str, setting: float, t_end: float):
        """Simulation settings of a run: "DOPRI5" at rtol ``setting`` (atol = rtol·1e-2) or
        "GeneralizedAlpha" at the step ``setting`` [s]; no files, no console output."""
        s = self.exu.SimulationSettings()
        ti = s.timeIntegration
        ti.startTime = 0.0
        ti.endTime = t_end
        ti.verboseMode = 0
        s.solution.file.write = False
        s.solution.sensors.active = False
        s.show.computationTime = False
        s.show.statistics = False
        if solver == "DOPRI5":
            ti.automaticStepSize = True
            ti.numberOfSteps = max(1, int(np.ceil(t_end / MAX_STEP)))
            ti.relativeTolerance = setting
            ti.absoluteTolerance = setting * 1e-2
        else:
            ti.numberOfSteps = max(1, int(round(t_end / setting)))
        return s

    def solve(self, solver: str, setting: float, t_end: float = T_END) -> dict:
        """Integrate from rest; the state (q1…q4, q1'…q4') at ``t_end``, steps, evaluations."""
        exu = self.exu
        s = self.settings(solver, setting, t_end)
        self.calls = 0
        t0 = time.perf_counter()
        ok = self.mbs.SolveDynamic(s, solverType=getattr(exu.DynamicSolverType, solver),
                                   storeSolver=True)
        wall = time.perf_counter() - t0
        if not ok:
            raise RuntimeError(f"Exudyn {solver} failed at setting {setting:g}")
        it = self.mbs.sys["dynamicSolver"].it
        out = exu.OutputVariableType
        xs = self.mbs.GetNodeOutput(self.stator_node, out.Coordinates)
        vs = self.mbs.GetNodeOutput(self.stator_node, out.Coordinates_t)
        xr = self.mbs.GetNodeOutput(self.rotor_node, out.Coordinates)
        vr = self.mbs.GetNodeOutput(self.rotor_node, out.Coordinates_t)
        y = np.array([xs[0], xr[0], xr[1], xr[2], vs[0], vr[0], vr[1], vr[2]])
        return {"y": y, "wall": wall, "steps": int(it.currentStepIndex) - 1,
                "rejected": int(it.rejectedAutomaticStepSizeSteps),
                "nfev": self.calls if self.drive == "python" else None}


SOLVERS = {"DOPRI5": ("DOPRI5", TOLS, "rtol"), "GeneralizedAlpha": ("generalized-α", STEPS, "h")}


def run(reference: np.ndarray | None = None, quick: bool = False, t_end: float = T_END,
        repeat: int | None = None, timed: bool = True) -> dict:
    """Exudyn rows in the format of :mod:`benchmarks.bench_rotor_column`, and Exudyn's own
    agreement with Eq. 3 at rtol 1e-12; ``{"skipped": line}`` when Exudyn is not installed.
    ``timed=False`` leaves the timing of the rows (their ``"run"``) to the caller."""
    if peer("exudyn") is None:
        return {"skipped": skipped("exudyn")}
    repeat = repeat or (1 if quick else 5)
    if reference is None:
        reference = reference_state(t_end)
    systems = {d: ExudynRotor(drive=d) for d in ("python", "symbolic")}
    rows = []
    for solver, (label, ladder, key) in SOLVERS.items():
        counted = None
        for drive, system in systems.items():
            setting, res, err = loosest(lambda s, sy=system, so=solver: sy.solve(so, s, t_end),
                                        lambda o: abs(o["y"][7] - reference[7]), ladder,
                                        ACCURACY)
            nfev = res["nfev"]
            if drive == "python":
                counted = (setting, res["steps"], nfev)
            elif counted is not None and counted[:2] == (setting, res["steps"]):
                nfev = counted[2]
            rows.append({"model": "rotor_column",
                         "integrator": f"Exudyn {label}, {drive} drive",
                         "setting": f"{key} {setting:g}", "steps": res["steps"],
                         "rhs evals": nfev if nfev else "", "ΔΩ error [rad/s]": err,
                         "run": lambda sy=system, so=solver, s=setting:
                             sy.solve(so, s, t_end)["wall"]})
    if timed:
        time_rows(rows, repeat)
    tight = systems["symbolic"].solve("DOPRI5", TIGHT, t_end)
    return {"rows": rows, "agreement": agreement(reference, tight["y"]), "t_end": t_end}


def main(argv=None):
    from .bench_rotor_column import COLUMNS

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one timing repeat instead of five")
    args = ap.parse_args(argv)
    out = run(quick=args.quick)
    if "skipped" in out:
        print(out["skipped"])
        return out
    print(f"rotor_column {out['t_end']:g} s run-up in Exudyn; {machine()}; {peer_versions()}")
    print(table(out["rows"], [c for c in COLUMNS if c != "speed-up vs LSODA"]))
    a = out["agreement"]
    print(f"Exudyn DOPRI5 at rtol {TIGHT:g} against Eq. 3: |ΔΩ| = {a['omega']:.2g} rad/s, "
          f"|Δq4| = {a['angle']:.2g} rad, q1–q3 within {a['q123_relative']:.2g} relative")
    return out


if __name__ == "__main__":
    main()
