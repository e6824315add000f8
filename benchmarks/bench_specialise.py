"""The rotor_column 20 s run-up in the engine's own dop853 loop: the hand-coded numba Eq. 3
against the engine's generic and specialised right-hand sides.

All three run through :func:`mbs.simulate`'s dop853 chunks; the hand-coded Eq. 3 (below, the
numba twin of ``rotor_column.eq3_rhs``) and the specialised right-hand side
(:mod:`mbs.core.specialise`) are both called there through the same function-pointer argument
(``simulate(..., specialise=True)``), the generic one is the inlined
:func:`mbs.core.kernels.state_derivative`. Same tolerance for all (the loosest rtol of
:mod:`benchmarks.bench_rotor_column`'s ladder at which the generic dop853 keeps |ΔΩ(20 s)| <
1e-3 rad/s), so the steps and evaluations are equal and the ratios are those of the
evaluations with the integrator's own work around them; at that loose tolerance a run takes
only ~1600 evaluations, and the fixed cost of a ``simulate`` call (its set-up, the two samples'
evaluations) weighs in, so the rows are repeated at :data:`TIGHT` (rtol 1e-10), where the
evaluations dominate. One process, after the JIT warm-up, best of ``repeat`` rounds that time
every row in turn.

    python -m benchmarks.bench_specialise [--quick]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from numba import njit

import mbs
from mbs.base.signatures import SPECIALISED_RHS_SIGNATURE, FunctionPointer
from mbs.core.compiled import CompiledModel
from mbs.core.specialise import SpecialisedRHS, specialise
from mbs.models import rotor_column as rc
from mbs.models.rotor_column.parameters import M0_PER_TAU
from mbs.models.rotor_column.parameters import check_model_params as _check

from . import bench_rotor_column as brc
from .common import loosest, machine, table, time_rows

COLUMNS = ["right-hand side", "setting", "wall [s]", "steps", "rhs evals", "µs per eval",
           "ΔΩ error [rad/s]", "÷ hand-coded"]
HAND = "hand-coded Eq. 3 (numba)"
GENERIC = "mbs generic state_derivative"
SPECIALISED = "mbs specialised (generated)"
TIGHT = 1e-10  # rtol of the second set of rows


@njit(SPECIALISED_RHS_SIGNATURE, cache=True, error_model="numpy")
def eq3(t, y, dy, p):  # pragma: no cover - compiled
    """Eq. 3 (ξ = η = 0) as the integrators' right-hand side; p = (m1, m2, J_C, c1, c2, e, b1,
    b2, b3, M0, k_d, k_c) (:func:`eq3_params`)."""
    m1, m2, J, c1, c2, e, b1, b2, b3, M0, kd, kc = (p[0], p[1], p[2], p[3], p[4], p[5], p[6],
                                                    p[7], p[8], p[9], p[10], p[11])
    q1, q2, q3, q4, d1, d2, d3, om = y[0], y[1], y[2], y[3], y[4], y[5], y[6], y[7]
    c4 = np.cos(q4)
    s4 = np.sin(q4)
    dy[0] = d1
    dy[1] = d2
    dy[2] = d3
    dy[3] = om
    dy[4] = (-(c1 + c2) * q1 - b1 * d1 + c2 * q2 - c2 * e * c4) / m1
    dy[5] = (c2 * q1 - c2 * q2 - b2 * d2 + c2 * e * c4) / m2
    dy[6] = (-c2 * q3 - b3 * d3 + c2 * e * s4) / m2
    dy[7] = (M0 - kd * om - kc * om * om - c2 * e * (q2 - q1) * s4 + c2 * e * q3 * c4) / J
    return 0


def eq3_params(params: dict | None = None) -> np.ndarray:
    """The numbers p of :func:`eq3` for the model's parameters."""
    p = _check(params or {})
    return np.array([p["m1"], p["m2"], p["J_C"], p["c1"], p["c2"], p["e"], p["b1"], p["b2"],
                     p["b3"], M0_PER_TAU * p["tau"], p["k_d"], p["k_c"]])


def hand_coded_model() -> CompiledModel:
    """rotor_column compiled, its specialised right-hand side replaced by the hand-coded
    :func:`eq3`: ``simulate(..., specialise=True)`` then runs Eq. 3 through the very
    function-pointer path of the generated code."""
    cm = rc.build(visuals=False).compile()
    cm._specialised = SpecialisedRHS(eq3, FunctionPointer(eq3, SPECIALISED_RHS_SIGNATURE),
                                     eq3_params(), "hand-coded", None, 0.0)
    return cm


def run(quick: bool = False, t_end: float = brc.T_END, repeat: int | None = None) -> dict:
    """The three rows (hand-coded, generic, specialised) of the run-up at one tolerance,
    timed side by side; also the specialised kernel's first load in this process [s]."""
    repeat = repeat or (1 if quick else 5)
    ref_omega = float(brc.reference_state(t_end)[7])
    generic_cm = rc.build(visuals=False).compile()
    hand_cm = hand_coded_model()
    start = time.perf_counter()
    spec, reason = specialise(generic_cm)
    load = time.perf_counter() - start
    if spec is None:
        raise RuntimeError(f"rotor_column has no specialised right-hand side: {reason}")

    def sim(cm, rtol, fast):
        return mbs.simulate(cm, t_end, method="dop853", rtol=rtol, atol=rtol * 1e-2,
                            dt_out=t_end, progress=False, specialise=fast)

    def omega_error(res):
        return abs(res.coord("q4", 1)[-1] - ref_omega)

    for cm, fast in ((generic_cm, False), (generic_cm, True), (hand_cm, True)):
        sim(cm, 1e-6, fast)  # JIT warm-up (or numba cache load)
    rtol, _, _ = loosest(lambda s: sim(generic_cm, s, False), omega_error, brc.TOLS,
                         brc.ACCURACY)
    rows = []
    for setting in (rtol, TIGHT):
        for label, cm, fast in ((HAND, hand_cm, True), (GENERIC, generic_cm, False),
                                (SPECIALISED, generic_cm, True)):
            res = sim(cm, setting, fast)
            assert res.meta["specialised"] == fast
            rows.append({"right-hand side": label, "setting": f"rtol {setting:g}",
                         "steps": res.nsteps, "rhs evals": res.nfev,
                         "ΔΩ error [rad/s]": omega_error(res),
                         "run": lambda cm=cm, fast=fast, s=setting: sim(cm, s, fast)})
    time_rows(rows, repeat)
    ratios = {}
    for k in (0, 3):  # each setting's hand-coded row first
        hand = rows[k]["wall [s]"]
        for r in rows[k:k + 3]:
            r["µs per eval"] = r["wall [s]"] / r["rhs evals"] * 1e6
            r["÷ hand-coded"] = r["wall [s]"] / hand
        generic, special = rows[k + 1]["wall [s]"], rows[k + 2]["wall [s]"]
        ratios[rows[k]["setting"]] = {"specialised_over_hand": special / hand,
                                      "generic_over_specialised": generic / special}
    return {"rows": rows, "t_end": t_end, "reference_omega": ref_omega, "ratios": ratios,
            "specialised_load_s": load, "key": spec.key}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one timing repeat instead of five")
    args = ap.parse_args(argv)
    out = run(args.quick)
    print(f"rotor_column {out['t_end']:g} s run-up in mbs's dop853 loop (reference Ω = "
          f"{out['reference_omega']:.6f} rad/s); {machine()}")
    print(table(out["rows"], COLUMNS))
    for setting, r in out["ratios"].items():
        print(f"{setting}: specialised ÷ hand-coded {r['specialised_over_hand']:.2f}, "
              f"generic ÷ specialised {r['generic_over_specialised']:.1f}")
    print(f"the specialised kernel's first load in this process: "
          f"{out['specialised_load_s']:.2f} s (structure {out['key']})")
    return out


if __name__ == "__main__":
    main()
