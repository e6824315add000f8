"""The NREL 5-MW earthquake scenario (20 s simulated, parked, from the static equilibrium):
wall time, ratio to real time, steps and right-hand-side evaluations of the explicit
integrators, and the standstill linear analysis (``mbs analytic nrel_5mw``).

Accuracy is measured against a tight reference (dop853 at rtol 1e-11): the tower-top
side-to-side displacement and the blade-1 flapwise tip deflection over the run. Each integrator
runs at the loosest rtol of a ladder that keeps both errors below 1e-3 of their peaks. Timings
in one process after JIT warm-up, best of 3.

    python -m benchmarks.bench_nrel_5mw [--quick]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import mbs
from mbs.models import nrel_5mw

from .common import best_of, machine, table

T_END = 20.0
DT_OUT = 0.02
RTOLS = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9]
TOL = 1e-3  # of the peak


def histories(cm, r) -> np.ndarray:
    s = nrel_5mw.sensors(r, nrel_5mw.check_params({}), "earthquake", cm)
    return np.column_stack([s["tower_top"][:, 1], s["blade_tip"][:, 0, 0]])


def run_method(cm, q0, v0, method: str, rtol: float, t_end: float):
    return mbs.simulate(cm, t_end, q0=q0, v0=v0, method=method, dt_out=DT_OUT, rtol=rtol,
                        atol=rtol * 1e-3, progress=False)


def run(quick: bool = False) -> dict:
    t_end = 2.0 if quick else T_END
    p = nrel_5mw.check_params({})
    t0 = time.perf_counter()
    cm = nrel_5mw.compiled(p, "earthquake")
    q0, v0 = nrel_5mw.initial_state(cm, p, "earthquake")
    build = time.perf_counter() - t0
    for method in ("dopri5", "dop853"):
        run_method(cm, q0, v0, method, 1e-4, 0.1)  # JIT warm-up
    ref = run_method(cm, q0, v0, "dop853", 1e-11, t_end)
    h_ref = histories(cm, ref)
    peak = np.abs(h_ref).max(axis=0)
    rows = []
    for method in ("dopri5", "dop853"):
        for rtol in RTOLS:
            r = run_method(cm, q0, v0, method, rtol, t_end)
            err = (np.abs(histories(cm, r) - h_ref).max(axis=0) / peak) if r.success else [1.0]
            if np.max(err) < TOL:
                break
        wall = best_of(lambda m=method, s=rtol: run_method(cm, q0, v0, m, s, t_end),
                       1 if quick else 3)
        rows.append({"integrator": f"mbs {method} (numba)", "setting": f"rtol = {rtol:g}",
                     "wall [s]": wall, "× real time": t_end / wall, "steps": r.nsteps,
                     "rhs evals": r.nfev, "µs per eval": wall / r.nfev * 1e6,
                     "tower-top error": float(err[0]), "blade-tip error": float(err[1])})
    t0 = time.perf_counter()
    table_rows = nrel_5mw.table_modes(p)["modes"]
    analysis = time.perf_counter() - t0
    return {"rows": rows, "n_dof": cm.n_dof, "n_free": int(cm.arrays.free_v.size),
            "t_end": t_end, "build_and_equilibrium": build, "table_9_1": table_rows,
            "analysis_seconds": analysis}


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    out = run(args.quick)
    print(f"nrel_5mw earthquake, {out['t_end']:g} s simulated, {out['n_dof']} coordinates "
          f"({out['n_free']} free), errors below {TOL:g} of the peaks against dop853 at rtol "
          f"1e-11; {machine()}")
    print(table(out["rows"], ["integrator", "setting", "wall [s]", "× real time", "steps",
                              "rhs evals", "µs per eval", "tower-top error",
                              "blade-tip error"]))
    print(f"build, compile and static equilibrium (warm cache): "
          f"{out['build_and_equilibrium']:.2f} s; standstill modes (Table 9-1): "
          f"{out['analysis_seconds']:.2f} s")
    return out


if __name__ == "__main__":
    main()
