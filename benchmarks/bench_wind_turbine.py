"""The wind_turbine earthquake scenario, 10 s simulated: wall time, ratio to real time, steps and
right-hand-side evaluations of the explicit integrators (dopri5, dop853, rk4).

Accuracy is measured against a tight reference (dopri5 at rtol 1e-11): the rotor speed at
10 s and the tower-top displacement (side–side, relative to the base) over the run. Each
integrator runs at the loosest setting of a ladder (rtol for dopri5, the step h for rk4) that
keeps |ΔΩ(10 s)| < 1e-4 rad/s and the tower-top error below 1e-3 of its peak. Timings in one
process after JIT warm-up, best of 3; the cold start (a fresh interpreter running
``mbs run wind_turbine --scenario earthquake --t-end 10`` with a warm numba cache) separately.

    python -m benchmarks.bench_wind_turbine [--quick]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time

import numpy as np

import mbs
from mbs.models import wind_turbine as wt

from .common import best_of, machine, table

T_END = 10.0
DT_OUT = 0.005
RTOLS = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9]
STEPS = [8e-3, 4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4]
OMEGA_TOL = 1e-4  # rad/s
TOP_TOL = 1e-3  # of the peak tower-top displacement


def tower_top(cm, r) -> np.ndarray:
    tower = cm.flexible["tower"]
    top = (wt.R_TOWER @ tower.phi[-1])[0]
    return np.column_stack([r.coord(f"tower.{m}") for m in tower.mode_names]) @ top


def run_method(cm, method: str, setting: float):
    kw = {"h": setting} if method == "rk4" else {"rtol": setting, "atol": setting * 1e-3}
    return mbs.simulate(cm, T_END, method=method, dt_out=DT_OUT, progress=False, **kw)


def errors(cm, r, ref) -> tuple[float, float]:
    d_om = abs(r.coord("rotor_angle", 1)[-1] - ref.coord("rotor_angle", 1)[-1])
    top_ref = tower_top(cm, ref)
    d_top = np.abs(tower_top(cm, r) - top_ref).max() / np.abs(top_ref).max()
    return float(d_om), float(d_top)


def loosest(cm, method: str, ladder, ref):
    for setting in ladder:
        r = run_method(cm, method, setting)
        if not r.success:
            continue
        d_om, d_top = errors(cm, r, ref)
        if d_om < OMEGA_TOL and d_top < TOP_TOL:
            return setting, r, d_om, d_top
    raise RuntimeError(f"{method}: no setting of {ladder} reached the accuracy")


def cold_start_seconds() -> float:
    """Wall time of ``mbs run wind_turbine --scenario earthquake --t-end 10`` in a fresh
    interpreter (import, build, compile with a warm numba cache, simulate, sensors, summary,
    plots, viewer)."""
    out = tempfile.mkdtemp()
    cmd = [sys.executable, "-m", "mbs", "run", "wind_turbine", "--scenario", "earthquake",
           "--t-end", str(T_END), "--out", out, "--no-progress"]
    subprocess.run(cmd, check=True, capture_output=True)  # warm the cache
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True)
    return time.perf_counter() - t0


def run(quick: bool = False) -> dict:
    cm = wt.compiled({}, "earthquake")
    run_method(cm, "dopri5", 1e-6)  # JIT warm-up
    run_method(cm, "dop853", 1e-6)
    run_method(cm, "rk4", 1e-2)
    ref = mbs.simulate(cm, T_END, dt_out=DT_OUT, rtol=1e-11, atol=1e-14, progress=False)
    rows = []
    for method, ladder, key in (("dopri5", RTOLS, "rtol"), ("dop853", RTOLS, "rtol"),
                                ("rk4", STEPS, "h [s]")):
        setting, r, d_om, d_top = loosest(cm, method, ladder, ref)
        wall = best_of(lambda m=method, s=setting: run_method(cm, m, s), 1 if quick else 3)
        rows.append({"integrator": f"mbs {method} (numba)", "setting": f"{key} = {setting:g}",
                     "wall [s]": wall, "wall / simulated": wall / T_END, "steps": r.nsteps,
                     "rhs evals": r.nfev, "µs per eval": wall / r.nfev * 1e6,
                     "|ΔΩ(10 s)| [rad/s]": d_om, "tower-top error": d_top})
    out = {"rows": rows, "n_dof": cm.n_dof, "n_free": int(cm.arrays.free_v.size),
           "reference_omega": float(ref.coord("rotor_angle", 1)[-1])}
    if not quick:
        out["cold_start"] = cold_start_seconds()
    return out


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    out = run(args.quick)
    print(f"wind_turbine earthquake, {T_END:g} s simulated, {out['n_dof']} coordinates "
          f"({out['n_free']} free); reference Ω({T_END:g} s) = {out['reference_omega']:.6f} "
          f"rad/s; {machine()}")
    print(table(out["rows"], ["integrator", "setting", "wall [s]", "wall / simulated", "steps",
                              "rhs evals", "µs per eval", "|ΔΩ(10 s)| [rad/s]",
                              "tower-top error"]))
    if "cold_start" in out:
        print(f"cold start, mbs run wind_turbine --scenario earthquake --t-end {T_END:g} "
              f"(warm numba cache, all outputs): {out['cold_start']:.2f} s")
    return out


if __name__ == "__main__":
    main()
