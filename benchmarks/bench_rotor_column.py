"""The 20 s run-up of ``rotor_column`` (τ = 1.7): mbs against scipy on the hand-coded Eq. 3.

mbs runs dopri5, dop853 (generic and specialised: ``simulate(specialise=True)``) and
generalized-α. Accuracy is the final rotor speed against a
tight-tolerance reference (DOP853 on Eq. 3, rtol 1e-12); each method runs at the loosest
setting of a ladder (rtol 1e-2 … 1e-10 for the adaptive methods, h 20 ms … 0.5 ms for
generalized-α) that keeps |ΔΩ(20 s)| < 1e-3 rad/s. All timings in one process, after JIT
warm-up, best of ``repeat`` rounds that time every method in turn. The scipy methods are
stepped through their solver classes (what ``solve_ivp`` does) so that their steps can be
counted.

    python -m benchmarks.bench_rotor_column [--quick]
"""

from __future__ import annotations

import argparse

import numpy as np
from scipy.integrate import DOP853, LSODA, solve_ivp

import mbs
from mbs.models import rotor_column as rc

from .common import loosest, machine, table, time_rows

T_END = 20.0
TOLS = [1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10]
STEPS = [2e-2, 1e-2, 5e-3, 2e-3, 1e-3, 5e-4]  # generalized-α step sizes [s]
ACCURACY = 1e-3  # rad/s
TIGHT = 1e-12  # rtol of the runs that check an integrator against Eq. 3
COLUMNS = ["model", "integrator", "setting", "wall [s]", "steps", "rhs evals", "ΔΩ error [rad/s]",
           "speed-up vs LSODA"]


def reference_state(t_end: float = T_END) -> np.ndarray:
    """The state (q1…q4, q1'…q4') at ``t_end`` of DOP853 on Eq. 3 at rtol 1e-12."""
    sol = solve_ivp(rc.eq3_rhs(), (0, t_end), np.zeros(8), method="DOP853", rtol=1e-12,
                    atol=1e-14)
    return sol.y[:, -1].copy()


def agreement(reference: np.ndarray, y: np.ndarray) -> dict:
    """Differences of a final state from the reference: Ω [rad/s], q4 [rad], q1…q3 relative."""
    return {"omega": abs(y[7] - reference[7]), "angle": abs(y[3] - reference[3]),
            "q123_relative": float(np.max(np.abs(y[:3] - reference[:3])
                                          / np.abs(reference[:3])))}


def mbs_run(cm, setting: float, method: str = "dopri5", t_end: float = T_END,
            specialise: bool = False) -> mbs.Result:
    """One run-up; ``setting`` is rtol (atol = rtol·1e-2) or, for "genalpha", the step h;
    ``specialise``: the model's specialised right-hand side (``simulate(specialise=True)``)."""
    kw = {"h": setting} if method == "genalpha" else {"rtol": setting, "atol": setting * 1e-2}
    return mbs.simulate(cm, t_end, method=method, dt_out=t_end, progress=False,
                        specialise=specialise, **kw)


def scipy_run(method: str, rtol: float, t_end: float = T_END) -> dict:
    """Step scipy's ``method`` ("LSODA", "DOP853") on the numpy Eq. 3 to ``t_end``."""
    solver = {"LSODA": LSODA, "DOP853": DOP853}[method](
        rc.eq3_rhs(), 0.0, np.zeros(8), t_end, rtol=rtol, atol=rtol * 1e-2)
    steps = 0
    while solver.status == "running":
        message = solver.step()
        steps += 1
    if solver.status != "finished":
        raise RuntimeError(f"scipy {method} failed: {message}")
    return {"y": solver.y.copy(), "nfev": solver.nfev, "steps": steps}


def run(quick: bool = False, t_end: float = T_END, repeat: int | None = None,
        timed: bool = True) -> dict:
    """mbs (dopri5, genalpha) and scipy (LSODA, DOP853) at equal accuracy: rows and reference.
    Each row's ``"run"`` repeats its run; ``timed=False`` leaves the timing (and the speed-ups)
    to the caller, e.g. to time these rows together with others."""
    repeat = repeat or (1 if quick else 5)
    ref = reference_state(t_end)
    ref_omega = float(ref[7])
    cm = rc.build().compile()
    mbs_run(cm, 1e-6, t_end=min(t_end, 0.1))  # JIT warm-up (or numba cache load)
    mbs_run(cm, 1e-6, "dop853", t_end=min(t_end, 0.1))
    mbs_run(cm, 1e-2, "genalpha", t_end=min(t_end, 0.1))
    mbs_run(cm, 1e-6, "dop853", t_end=min(t_end, 0.1), specialise=True)
    rows = []

    def omega_error(r):
        return abs(r.coord("q4", 1)[-1] - ref_omega)

    for method, ladder, label, key, sp in (
            ("dopri5", TOLS, "mbs dopri5 (numba)", "rtol", False),
            ("dop853", TOLS, "mbs dop853 (numba)", "rtol", False),
            ("dop853", TOLS, "mbs dop853, specialised (numba)", "rtol", True),
            ("genalpha", STEPS, "mbs generalized-α (numba)", "h", False)):
        setting, res, err = loosest(lambda s, m=method, x=sp: mbs_run(cm, s, m, t_end, x),
                                    omega_error, ladder, ACCURACY)
        rows.append({"model": "rotor_column", "integrator": label,
                     "setting": f"{key} {setting:g}", "steps": res.nsteps,
                     "rhs evals": res.nfev, "ΔΩ error [rad/s]": err,
                     "run": lambda s=setting, m=method, x=sp: mbs_run(cm, s, m, t_end, x)})
    for method in ("LSODA", "DOP853"):
        tol, out, err = loosest(lambda t, m=method: scipy_run(m, t, t_end),
                                lambda o: abs(o["y"][7] - ref_omega), TOLS, ACCURACY)
        rows.append({"model": "rotor_column", "integrator": f"scipy {method} on numpy Eq. 3",
                     "setting": f"rtol {tol:g}", "steps": out["steps"],
                     "rhs evals": out["nfev"], "ΔΩ error [rad/s]": err,
                     "run": lambda m=method, t=tol: scipy_run(m, t, t_end)})
    if timed:
        time_rows(rows, repeat)
        add_speedups(rows)
    tight = mbs_run(cm, TIGHT, t_end=t_end)
    y = np.concatenate([tight.q[-1], tight.qd[-1]])
    return {"rows": rows, "reference_omega": ref_omega, "reference_state": ref, "t_end": t_end,
            "agreement": agreement(ref, y)}


def add_speedups(rows: list[dict], base: str = "scipy LSODA on numpy Eq. 3") -> None:
    """Set "speed-up vs LSODA" of every row: wall time of the ``base`` row over its own."""
    t_base = next(r["wall [s]"] for r in rows if r["integrator"] == base)
    for r in rows:
        r["speed-up vs LSODA"] = t_base / r["wall [s]"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one timing repeat instead of five")
    args = ap.parse_args(argv)
    out = run(args.quick)
    print(f"rotor_column {out['t_end']:g} s run-up, τ = 1.7 (reference Ω = "
          f"{out['reference_omega']:.6f} rad/s); {machine()}")
    print(table(out["rows"], COLUMNS))
    a = out["agreement"]
    print(f"mbs dopri5 at rtol {TIGHT:g} against Eq. 3: |ΔΩ| = {a['omega']:.2g} rad/s, "
          f"|Δq4| = {a['angle']:.2g} rad, q1–q3 within {a['q123_relative']:.2g} relative")
    return out


if __name__ == "__main__":
    main()
