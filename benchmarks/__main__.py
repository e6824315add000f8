"""The benchmark suite: ``python -m benchmarks [--quick] [--out benchmarks/results.md]``.

Everything runs in one process, each engine after its JIT warm-up, side by side:

1. ``rotor_column`` 20 s run-up (τ = 1.7): mbs (dopri5, dop853, generalized-α) against scipy's
   LSODA and DOP853 on the hand-coded numpy Eq. 3 (:mod:`benchmarks.bench_rotor_column`) and against
   Exudyn built from its own items (:mod:`benchmarks.bench_peers`), every method at the loosest
   setting that keeps |ΔΩ(20 s)| < 1e-3 rad/s against DOP853 at rtol 1e-12; and in mbs's own
   dop853 loop, the hand-coded numba Eq. 3 beside the engine's generic and specialised
   right-hand sides (:mod:`benchmarks.bench_specialise`);
2. ``wind_turbine`` earthquake (10 s), when that model imports: explicit dopri5 and dop853
   against implicit generalized-α at the accuracy of :mod:`benchmarks.bench_wind_turbine`;
3. forward dynamics of N-link chains, mbs against Pinocchio (:mod:`benchmarks.bench_chain`);
4. start-up: import, JIT compile cold and warm, a whole job (:mod:`benchmarks.bench_startup`);
5. the export of the offline viewer page of a 20 s, 200 Hz run (:mod:`benchmarks.bench_viewer`).

The Markdown report (machine, versions, the tables and each target stated as reached or not)
is printed and, with ``--out``, written. ``--quick`` shortens everything (one timing repeat, a
2 s turbine run, no cold-cache compile) for a smoke run. A peer that is not installed is
skipped with a line saying so.
"""

from __future__ import annotations

import argparse
import datetime
from pathlib import Path

import numpy as np

import mbs

from . import (
    bench_chain,
    bench_peers,
    bench_rotor_column,
    bench_specialise,
    bench_startup,
    bench_viewer,
)
from .common import machine, peer_versions, table, time_rows

COLUMNS = ["model", "integrator", "setting", "wall [s]", "× real time", "steps", "rhs evals",
           "µs per eval", "ΔΩ error [rad/s]", "speed-up vs LSODA"]
TARGETS = {"lsoda": 30.0, "exudyn": 1.5, "chain16": 1.0, "chain128": 1.5, "turbine": 100.0}
MBS_EXPLICIT = ("mbs dopri5 (numba)", "mbs dop853 (numba)", "mbs dop853, specialised (numba)")
TURBINE_STEPS = [2e-3, 1e-3, 5e-4, 2.5e-4, 1e-4]  # generalized-α step sizes [s]


def turbine(quick: bool = False, t_end: float | None = None, repeat: int | None = None,
            timed: bool = True) -> dict:
    """The ``wind_turbine`` earthquake scenario: explicit dopri5 and dop853 against implicit
    generalized-α, each at the loosest setting of its ladder that meets the accuracy of
    :mod:`benchmarks.bench_wind_turbine` (|ΔΩ(t_end)| < 1e-4 rad/s, tower-top displacement
    within 1e-3 of its peak over the run, against dopri5 at rtol 1e-11); rows in the format
    of the main table. ``{"skipped": line}`` when the model does not import."""
    try:
        from mbs.models import wind_turbine as wt

        from . import bench_wind_turbine as bw
    except ImportError as exc:
        return {"skipped": f"wind_turbine: the model does not import ({exc}): skipped"}
    t_end = t_end or (2.0 if quick else bw.T_END)
    repeat = repeat or (1 if quick else 3)
    cm = wt.compiled({}, "earthquake")

    def sim(method: str, setting: float) -> mbs.Result:
        kw = {"h": setting} if method == "genalpha" else {"rtol": setting,
                                                            "atol": setting * 1e-3}
        return mbs.simulate(cm, t_end, method=method, dt_out=bw.DT_OUT, progress=False, **kw)

    sim("dopri5", 1e-4)  # warm-up (JIT or cache load)
    sim("dop853", 1e-4)
    mbs.simulate(cm, 0.05, method="genalpha", h=1e-3, dt_out=bw.DT_OUT, progress=False)
    ref = mbs.simulate(cm, t_end, dt_out=bw.DT_OUT, rtol=1e-11, atol=1e-14, progress=False)
    rows = []
    for method, ladder, label, key in (
            ("dopri5", bw.RTOLS, "mbs dopri5 (explicit)", "rtol"),
            ("dop853", bw.RTOLS, "mbs dop853 (explicit)", "rtol"),
            ("genalpha", TURBINE_STEPS, "mbs generalized-α (implicit)", "h")):
        for setting in ladder:
            res = sim(method, setting)
            d_omega, d_top = bw.errors(cm, res, ref) if res.success else (np.inf, np.inf)
            if d_omega < bw.OMEGA_TOL and d_top < bw.TOP_TOL:
                note = f"tower top within {d_top:.2g}"
                break
        else:
            note = "accuracy not reached on the ladder"
        rows.append({"model": f"wind_turbine earthquake ({cm.arrays.nv} dof)",
                     "integrator": label, "setting": f"{key} {setting:g} ({note})",
                     "steps": res.nsteps, "rhs evals": res.nfev, "ΔΩ error [rad/s]": d_omega,
                     "run": lambda s=setting, m=method: sim(m, s)})
    if timed:
        time_rows(rows, repeat)
        _per_eval(rows, t_end)
    return {"rows": rows, "t_end": t_end}


def _per_eval(rows: list[dict], t_end: float) -> None:
    for r in rows:
        r.setdefault("× real time", t_end / r["wall [s]"])
        if isinstance(r.get("rhs evals"), int) and r["rhs evals"] > 0:
            r["µs per eval"] = r["wall [s]"] / r["rhs evals"] * 1e6


def _row(rows: list[dict], integrator: str) -> dict | None:
    return next((r for r in rows if r["integrator"] == integrator), None)


def _verdict(ok: bool) -> str:
    return "**reached**" if ok else "**not reached**"


def targets(rotor_rows, peers, turbine_out, chain, startup, viewer=None) -> list[str]:
    """One line per target: the figure, reached or not, and the figures that explain it
    (the viewer export's line when ``viewer``, :func:`benchmarks.bench_viewer.run`'s output, is
    given)."""
    lines = []
    explicit = [r for r in rotor_rows if r["integrator"] in MBS_EXPLICIT]
    m = min(explicit, key=lambda r: r["wall [s]"])
    lsoda = _row(rotor_rows, "scipy LSODA on numpy Eq. 3")
    s = m["speed-up vs LSODA"]
    lines.append(
        f"- rotor_column, mbs ≥ {TARGETS['lsoda']:g}× LSODA: {s:.2f}× with "
        f"{m['integrator'].replace(' (numba)', '')} — {_verdict(s >= TARGETS['lsoda'])}. At "
        f"equal accuracy mbs takes {m['rhs evals']} evaluations at {m['µs per eval']:.2f} µs "
        f"each (inside numba, integrator and call from Python included), LSODA "
        f"{lsoda['rhs evals']} evaluations of the 8-line numpy Eq. 3 at "
        f"{lsoda['µs per eval']:.1f} µs each: a {TARGETS['lsoda']:g}× lead needs ≤ "
        f"{lsoda['wall [s]'] / TARGETS['lsoda'] / m['rhs evals'] * 1e6:.2f} µs per evaluation.")
    if "skipped" in peers:
        lines.append(f"- faster than Exudyn: not measured — {peers['skipped']}.")
    else:
        pairs = [("Exudyn DOPRI5, python drive", "mbs dopri5 (numba)"),
                 ("Exudyn DOPRI5, symbolic drive", "mbs dopri5 (numba)"),
                 ("Exudyn DOPRI5, python drive", "mbs dop853 (numba)"),
                 ("Exudyn DOPRI5, symbolic drive", "mbs dop853 (numba)"),
                 ("Exudyn DOPRI5, python drive", "mbs dop853, specialised (numba)"),
                 ("Exudyn DOPRI5, symbolic drive", "mbs dop853, specialised (numba)"),
                 ("Exudyn generalized-α, python drive", "mbs generalized-α (numba)"),
                 ("Exudyn generalized-α, symbolic drive", "mbs generalized-α (numba)")]
        parts = []
        ok = True
        for exu_label, mbs_label in pairs:
            e, mm = _row(peers["rows"], exu_label), _row(rotor_rows, mbs_label)
            ratio = e["wall [s]"] / mm["wall [s]"]
            ok = ok and ratio > 1.0
            parts.append(f"{exu_label} / {mbs_label.replace(' (numba)', '')}: {ratio:.2f}")
        e = _row(peers["rows"], "Exudyn DOPRI5, python drive")
        es = _row(peers["rows"], "Exudyn DOPRI5, symbolic drive")
        lead = es["wall [s]"] / m["wall [s]"]
        lines.append(
            f"- rotor_column, ≥ {TARGETS['exudyn']:g}× faster than Exudyn's C++ build with a "
            f"symbolic drive: {lead:.2f}× with {m['integrator'].replace(' (numba)', '')} — "
            f"{_verdict(lead >= TARGETS['exudyn'])}.")
        lines.append(
            f"- rotor_column, faster than Exudyn (wall-time ratio Exudyn / mbs, > 1 means mbs "
            f"is faster): {'; '.join(parts)} — {_verdict(ok)}. Exudyn's DOPRI5 costs "
            f"{e['µs per eval']:.1f} µs per evaluation with the drive in Python, "
            f"{es['µs per eval']:.2f} µs with it as a symbolic (C++) function; mbs "
            f"{m['µs per eval']:.2f} µs.")
    rows = {r["N"]: r for r in chain["rows"]}
    if "skipped" in chain or 16 not in rows:
        lines.append(f"- 16-link chain within {TARGETS['chain16']:g}× of Pinocchio: not "
                     f"measured — {chain.get('skipped', 'N = 16 not in the run')}.")
    else:
        r = rows[16]
        lines.append(
            f"- 16-link chain within {TARGETS['chain16']:g}× of Pinocchio: "
            f"{r['ABA / Pinocchio']:.2f}× with the articulated-body algorithm "
            f"({r['mbs ABA [µs/call]']:.1f} µs against {r['Pinocchio aba [µs/call]']:.1f} µs "
            f"per call; the dense path {r['dense / Pinocchio']:.2f}×) — "
            f"{_verdict(r['ABA / Pinocchio'] <= TARGETS['chain16'])}. Both ABAs are O(N); "
            "the dense path forms the full mass matrix by virtual work and factors it.")
        if 128 in rows:
            r = rows[128]
            lines.append(
                f"- 128-link chain within {TARGETS['chain128']:g}× of Pinocchio: "
                f"{r['ABA / Pinocchio']:.2f}× ({r['mbs ABA [µs/call]']:.1f} µs against "
                f"{r['Pinocchio aba [µs/call]']:.1f} µs) — "
                f"{_verdict(r['ABA / Pinocchio'] <= TARGETS['chain128'])}.")
    if "skipped" in turbine_out:
        lines.append(f"- wind turbine ≥ {TARGETS['turbine']:g}× real time: not measured — "
                     f"{turbine_out['skipped']}.")
    else:
        best = max(turbine_out["rows"], key=lambda r: r["× real time"])
        lines.append(
            f"- wind turbine earthquake ≥ {TARGETS['turbine']:g}× real time: best "
            f"{best['× real time']:.1f}× ({best['integrator']}, {best['setting']}) — "
            f"{_verdict(best['× real time'] >= TARGETS['turbine'])}. "
            + "; ".join(f"{r['integrator']}: {r['steps']} steps (mean "
                        f"{turbine_out['t_end'] / r['steps'] * 1e3:.2g} ms), {r['rhs evals']} "
                        f"evaluations at {r['µs per eval']:.0f} µs"
                        for r in turbine_out["rows"]) + ".")
    lines.append(
        f"- whole job from a cold interpreter (warm cache) < "
        f"{bench_startup.TARGET_COLD_START:g} s: {startup['job_total']:.2f} s — "
        f"{_verdict(startup['job_total'] < bench_startup.TARGET_COLD_START)} (import mbs "
        f"{startup['import']:.2f} s, kernels from the cache {startup['jit_warm']:.2f} s"
        + (f"; a cold cache costs {startup['jit_cold']:.0f} s of compilation once"
           if "jit_cold" in startup else "") + ").")
    if viewer is not None:
        (v,) = viewer["rows"]
        lines.append(
            f"- viewer page of the {v['export']} < {bench_viewer.TARGET_EXPORT:g} s: "
            f"{v['wall [s]']:.2f} s — {_verdict(v['wall [s]'] < bench_viewer.TARGET_EXPORT)} "
            f"({v['samples']} samples, {v['keyframes']} keyframes, a "
            f"{v['page [MB]']:.1f} MB page).")
    return lines


def report(quick: bool = False) -> str:
    """Run the suite and return its Markdown report."""
    rotor = bench_rotor_column.run(quick, timed=False)
    peers = bench_peers.run(rotor["reference_state"], quick, timed=False)
    rotor_rows = rotor["rows"] + peers.get("rows", [])
    time_rows(rotor_rows, 1 if quick else 5)  # mbs, scipy and Exudyn in turn, each round
    bench_rotor_column.add_speedups(rotor_rows)
    _per_eval(rotor_rows, rotor["t_end"])
    special = bench_specialise.run(quick)
    turbine_out = turbine(quick)
    chain = bench_chain.run(quick=quick)
    startup = bench_startup.run(quick, cold=not quick)
    viewer = bench_viewer.run(quick)

    a = rotor["agreement"]
    out = [
        "# Benchmarks",
        "",
        f"`python -m benchmarks{' --quick' if quick else ''}` on "
        f"{datetime.date.today().isoformat()}: {machine()}; {peer_versions()}. "
        "All engines in one process after JIT warm-up; wall times are "
        f"{'single runs' if quick else 'the best of 5 (rotor_column, chain) or 3 (turbine)'}"
        f"{'' if quick else ' rounds'}"
        ", a round timing every method of a table in turn, on a machine shared with other work.",
        "",
        "## Targets",
        "",
        *targets(rotor_rows, peers, turbine_out, chain, startup, viewer),
        "",
        "## Time integration at equal accuracy",
        "",
        f"rotor_column: {rotor['t_end']:g} s run-up from rest, τ = 1.7, e = 2 mm; reference "
        f"Ω({rotor['t_end']:g} s) = {rotor['reference_omega']:.6f} rad/s (scipy DOP853 on Eq. 3, "
        "rtol 1e-12). Each method at the loosest setting of its ladder (rtol 1e-2 … 1e-10, "
        "atol = rtol·1e-2; generalized-α h 20 ms … 0.5 ms) that keeps |ΔΩ| < 1e-3 rad/s. "
        "Exudyn: the same system from Exudyn's items (point mass, 2-D rigid body, Cartesian "
        "spring–damper to a marker at the eccentricity, coordinate spring–dampers), the drive "
        "torque either a Python user function or a symbolic (C++) one; its wall time is that "
        "of `SolveDynamic`.",
    ]
    if "skipped" in turbine_out:
        out += ["", turbine_out["skipped"]]
    else:
        out += ["", f"wind_turbine: the earthquake scenario (0.2·G·π·cos πt for 5 s during the "
                f"run-up), {turbine_out['t_end']:g} s, each integrator at the loosest setting "
                "(dopri5 and dop853 rtol 1e-3 … 1e-9, atol = rtol·1e-3; generalized-α h 2 ms … "
                "0.1 ms) with "
                "|ΔΩ(t_end)| < 1e-4 rad/s and the side–side tower-top displacement within 1e-3 "
                "of its peak over the run, against dopri5 at rtol 1e-11 (the accuracy of "
                "`python -m benchmarks.bench_wind_turbine`)."]
    out += ["", table(rotor_rows + turbine_out.get("rows", []), COLUMNS), ""]
    out.append(f"Agreement with Eq. 3 (final state of the {rotor['t_end']:g} s run-up): mbs "
               f"dopri5 at rtol {bench_rotor_column.TIGHT:g}: |ΔΩ| = {a['omega']:.2g} rad/s, "
               f"|Δq4| = {a['angle']:.2g} rad, q1–q3 within {a['q123_relative']:.2g} "
               "relative.")
    out += ["", "## Specialised right-hand side", "",
            f"rotor_column {special['t_end']:g} s run-up in mbs's dop853 loop: the hand-coded "
            "numba Eq. 3 and the specialised right-hand side (generated for the model's "
            "structure, `simulate(..., specialise=True)`) through the same function pointer, "
            "the generic `state_derivative` inlined; equal steps at each tolerance.", "",
            table(special["rows"], bench_specialise.COLUMNS), "",
            "; ".join(f"{s}: specialised ÷ hand-coded {r['specialised_over_hand']:.2f}, "
                      f"generic ÷ specialised {r['generic_over_specialised']:.1f}"
                      for s, r in special["ratios"].items()) + "."]
    if "skipped" in peers:
        out += ["", peers["skipped"]]
    else:
        e = peers["agreement"]
        out.append(f"Exudyn DOPRI5 at rtol {bench_rotor_column.TIGHT:g}: |ΔΩ| = "
                   f"{e['omega']:.2g} rad/s, |Δq4| = {e['angle']:.2g} rad, q1–q3 within "
                   f"{e['q123_relative']:.2g} relative.")
    out += ["", "## Forward dynamics of an N-link chain", "",
            "q̈ = FD(q, q̇, τ = 0) of a chain of N rigid links (revolute joints, axes "
            "alternating Z/Y, random masses and full inertia tensors, gravity). mbs: "
            "`mbs.core.kernels.accelerations` called in a numba loop, the chain compiled with "
            "`solver=\"dense\"` (M factored) and with `solver=\"aba\"` (the articulated-body "
            "algorithm); Pinocchio: `pin.aba` called "
            "in a Python loop (its figure includes Python's call overhead). Growth: log–log "
            "slope from the previous N. The last column is the largest |q̈_mbs − q̈_Pinocchio| "
            "over max |q̈| at a random state (required < 1e-9)."]
    if "skipped" in chain:
        out += ["", chain["skipped"]]
    out += ["", table(chain["rows"], bench_chain.COLUMNS), "",
            "## Start-up", "",
            "Fresh interpreters (subprocesses). JIT: the first build–compile–simulate of the "
            "rotor_column model in a process minus the second.", "",
            table(bench_startup.rows(startup), ["start-up", "wall [s]", "target"]), "",
            "## Viewer export", "",
            "`mbs.viz.scene.export_result_html` of the rotor_column run-up (the page `mbs run` "
            "writes; keyframes at 30 frames per second of playback), simulation excluded, "
            f"{'one export' if quick else 'the best of 3'}.", "",
            table(viewer["rows"], bench_viewer.COLUMNS), ""]
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks",
                                 description="the mbs benchmark suite (Markdown report)")
    ap.add_argument("--quick", action="store_true",
                    help="a short smoke run: one repeat, 2 s turbine, no cold-cache compile")
    ap.add_argument("--out", help="also write the report to this file, e.g. "
                                  "benchmarks/results.md")
    args = ap.parse_args(argv)
    text = report(args.quick)
    print(text)
    if args.out:
        Path(args.out).write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
