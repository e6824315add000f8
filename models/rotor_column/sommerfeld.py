"""The Sommerfeld effect in the time domain: engine runs of ``rotor_column`` against the analysis.

The exact analysis (:mod:`.equations`, ``docs/analytic.md``) averages the rotor equation over a
revolution, ``J_C Ω' = M_d(Ω) − M_c(Ω) − ΔL(Ω)``, and predicts from the stationary curve
``h(Ω) = k_d Ω + k_c Ω² + ΔL(Ω) = M0``: the speed where a run-up from rest ends (the lowest
stationary regime, captured when it lies below ω1) and the jumps of the speed when the drive
level τ (``M0 = 300 τ``) is swept quasi-statically up and down. This module checks both with the
engine, which integrates the full nonlinear four-body model (``models/rotor_column/``) and knows
nothing of averaging. Its pieces, gathered here:

- :mod:`.runups`: :func:`runup_table`, run-ups from rest for a grid of τ and e, each classified
  from the simulated speed (settled or not; captured below ω1 or passed) and set beside the
  analysis; the per-revolution measurements (:func:`revolutions`, :func:`mean_speed`).
- :mod:`.drive_sweeps`: :func:`drive_sweep`, a quasi-static sweep, τ(t) held, then rising and
  falling at a constant rate (:class:`TriangularRamp`), the constant part of the drive
  ``300 τ(t)`` a numba user force on ``q4`` and the rest, ``−k_d Ω − k_c Ω²``, the model's own
  coordinate force with ``M0 = 0``; :func:`detect_jumps`, :func:`jump_comparison`: the jumps
  found in the simulated speed, extrapolated to zero ramp rate, against
  :func:`.equations.jump_points`.
- :mod:`.sommerfeld_plots`: :func:`plot_fig5`, :func:`plot_fig3`, :func:`plot_runups`, figures
  in the manner of the paper's Figs. 5 and 3, the simulation over the analytical curves.
- here: the Markdown tables and the command line.

Speeds are measured per revolution of the rotor, ``Ω̄_k = 2π / (t_{k+1} − t_k)`` with ``t_k`` the
time at which ``q4 = 2πk``: the mean over a revolution removes the ripple that the 2Ω part of the
vibration torque puts on the speed, so that the simulated speed is comparable with the averaged
one of the analysis.

``python -m mbs.models.rotor_column.sommerfeld --out DIR`` writes the tables (Markdown and JSON)
and the figures.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mbs.solve.result import write_atomic, write_json_atomic

from .drive_sweeps import (
    DEFAULT_SWEEP,
    FOLD_HALFWIDTH,
    DriveSweep,
    TriangularRamp,
    analysis_jumps,
    demand,
    detect_fold,
    detect_jump,
    detect_jumps,
    drive_sweep,
    extrapolate_to_zero_rate,
    jump_comparison,
    leg_speed,
)
from .parameters import M0_PER_TAU, SHARED_KEYS
from .runups import (
    SETTLE_TOL,
    SETTLE_WINDOW,
    Revolutions,
    analysis_params,
    classify_runup,
    mean_speed,
    model_params,
    omega_1,
    revolution_times,
    revolutions,
    runup,
    runup_table,
)
from .sommerfeld_plots import plot_fig3, plot_fig5, plot_runups

__all__ = [
    "DEFAULT_RATES",
    "DEFAULT_SWEEP",
    "FOLD_HALFWIDTH",
    "JUMP_COLUMNS",
    "M0_PER_TAU",
    "RUNUP_COLUMNS",
    "RUNUP_TAUS",
    "SETTLE_TOL",
    "SETTLE_WINDOW",
    "SHARED_KEYS",
    "DriveSweep",
    "Revolutions",
    "TriangularRamp",
    "analysis_jumps",
    "analysis_params",
    "classify_runup",
    "demand",
    "detect_fold",
    "detect_jump",
    "detect_jumps",
    "drive_sweep",
    "extrapolate_to_zero_rate",
    "jump_comparison",
    "jump_markdown",
    "jump_rows",
    "leg_speed",
    "main",
    "markdown_table",
    "mean_speed",
    "model_params",
    "omega_1",
    "plot_fig3",
    "plot_fig5",
    "plot_runups",
    "revolution_times",
    "revolutions",
    "runup",
    "runup_markdown",
    "runup_table",
]

#: Default ramp rates of the drive sweeps [1/s] (τ per second).
DEFAULT_RATES = (0.01, 0.005, 0.0025)
#: τ grids of the run-up tables of :func:`main`, by e [m]: the paper's range 1.7…17 in ten steps,
#: and for e = 0.02 m also the two coexistence ranges, (1.854, 2.199) at the first resonance and
#: (2.902, 3.238) at ω2, and around them.
RUNUP_TAUS = {
    0.002: tuple(float(x) for x in np.linspace(1.7, 17.0, 10)),
    0.02: tuple(sorted({*(round(float(x), 6) for x in np.linspace(1.7, 17.0, 10)),
                        1.8, 1.9, 2.0, 2.1, 2.15, 2.19, 2.25, 2.5, 2.8, 2.95, 3.05, 3.1, 3.11,
                        3.12, 3.15, 3.2, 3.3})),
}


# ---------------------------------------------------------------------------------------------
# Tables
# ---------------------------------------------------------------------------------------------


def _cell(v: Any, fmt: str | None) -> str:
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if fmt is not None and isinstance(v, (int, float)):
        return format(v, fmt)
    return str(v)


def markdown_table(rows: Sequence[Mapping[str, Any]], columns: Sequence[tuple[str, str, str]]
                   ) -> str:
    """A Markdown table of ``rows``; ``columns`` are (key, header, format spec or "")."""
    head = "| " + " | ".join(h for _, h, _ in columns) + " |"
    rule = "|" + "|".join("---" for _ in columns) + "|"
    body = ["| " + " | ".join(_cell(r.get(k), f or None) for k, _, f in columns) + " |"
            for r in rows]
    return "\n".join([head, rule, *body])


RUNUP_COLUMNS = (
    ("tau", "τ", "g"), ("omega_sim", "Ω_sim [rad/s]", ".4f"), ("drift", "drift [rad/s]", ".1e"),
    ("state", "simulation", ""), ("regime_of", "ends on regime", ""),
    ("omega_analysis", "lowest Ω* analysis [rad/s]", ".4f"), ("state_analysis", "analysis", ""),
    ("rel_error", "rel. error", "+.2e"), ("agree", "agree", ""),
)


def runup_markdown(rows: Sequence[Mapping[str, Any]]) -> str:
    """The run-up table (:func:`runup_table`) as Markdown, τ per row; "ends on regime" is
    "k of n", the regime nearest the simulated speed counted from the slowest."""
    rows = [{**r, "regime_of": f"{r['regime_sim']} of {r['regimes']}"} for r in rows]
    return markdown_table(rows, RUNUP_COLUMNS)


def jump_rows(comparison: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Rows of the jump table: per direction, one per rate, then r -> 0, analysis, error."""
    rows = []
    labels = {"up": "τ up (A → B)", "down": "τ down (D → C)"}
    keys = ("tau_jump", "tau_fold", "omega_before", "omega_after")
    for d in ("up", "down"):
        c = comparison[d]
        for k, r in enumerate(comparison["rates"]):
            rows.append({"sweep": labels[d], "source": f"engine, r = {r:g} /s",
                         **{key: c[key][k] for key in keys}})
        rows.append({"sweep": labels[d], "source": "engine, r → 0", **c["extrapolated"]})
        if "analysis" in c:
            an, er = c["analysis"], c["rel_error"]
            rows.append({"sweep": labels[d], "source": "exact analysis", "tau_jump": an["tau"],
                         "tau_fold": an["tau"], "omega_before": an["omega_before"],
                         "omega_after": an["omega_after"]})
            rows.append({"sweep": labels[d], "source": "rel. error (r → 0)",
                         **{key: f"{er[key]:+.2%}" for key in keys}})
    return rows


JUMP_COLUMNS = (("sweep", "sweep", ""), ("source", "source", ""),
                ("tau_jump", "τ at max dΩ/dτ", ".4f"), ("tau_fold", "τ at the fold", ".4f"),
                ("omega_before", "Ω before [rad/s]", ".3f"),
                ("omega_after", "Ω after [rad/s]", ".3f"))


def jump_markdown(comparison: Mapping[str, Any]) -> str:
    """The jump comparison (:func:`jump_comparison`) as Markdown."""
    return markdown_table(jump_rows(comparison), JUMP_COLUMNS)


# ---------------------------------------------------------------------------------------------
# Entry point
# ---------------------------------------------------------------------------------------------


def _jsonable_rows(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    return [{k: (v.item() if isinstance(v, np.generic) else v) for k, v in r.items()}
            for r in rows]


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m mbs.models.rotor_column.sommerfeld``: the run-up tables for e = 0.002 and
    0.02 m, the jump comparison for e = 0.02 m and the figures, into ``--out``
    (``sommerfeld.md``, ``sommerfeld.json``) and ``--img`` (``sommerfeld_*.png``)."""
    ap = argparse.ArgumentParser(prog="python -m mbs.models.rotor_column.sommerfeld",
                                 description="Engine run-ups and drive sweeps of rotor_column "
                                             "against the exact analysis.")
    ap.add_argument("--out", default="out/sommerfeld", help="directory of the tables")
    ap.add_argument("--img", default=None, help="directory of the figures (default: --out)")
    ap.add_argument("--taus", default=None,
                    help="τ grid of the run-ups, START:STOP:N or v1,v2,... (default: "
                         "RUNUP_TAUS, 1.7:17:10 and for e = 0.02 m also the coexistence ranges)")
    ap.add_argument("--t-end", type=float, default=40.0, help="run-up length [s] (default 40)")
    ap.add_argument("--rates", default=",".join(f"{r:g}" for r in DEFAULT_RATES),
                    help="ramp rates of the sweeps [1/s], comma-separated")
    args = ap.parse_args(argv)
    grids = dict(RUNUP_TAUS)
    try:
        if args.taus is not None and ":" in args.taus:
            a, b, n = args.taus.split(":")
            grids = dict.fromkeys(grids, tuple(np.linspace(float(a), float(b), int(n))))
        elif args.taus is not None:
            grids = dict.fromkeys(grids, tuple(float(x) for x in args.taus.split(",")))
        rates = [float(x) for x in args.rates.split(",")]
    except ValueError:
        ap.error(f"--taus must be START:STOP:N or v1,v2,..., --rates r1,r2,...; got "
                 f"{args.taus!r}, {args.rates!r}")
    if len(rates) < 2:
        ap.error(f"--rates needs two or more rates, got {args.rates!r}")
    out = Path(args.out)
    img = Path(args.img) if args.img else out
    tables = {e: runup_table(taus, e, args.t_end) for e, taus in grids.items()}
    sweeps = [drive_sweep(r, e=0.02) for r in rates]
    comp = jump_comparison(sweeps)
    runups = [(f"e = {e:g} m, τ = 1.7", runup(args.t_end, e=e, tau=1.7)) for e in (0.002, 0.02)]
    figs = [plot_runups(tables, img / "sommerfeld_runups.png"),
            plot_fig5(runups, min(sweeps, key=lambda s: s.ramp.rate), img / "sommerfeld_fig5.png"),
            plot_fig3(sweeps, comp, img / "sommerfeld_fig3.png")]
    text = []
    for e, rows in tables.items():
        text += [f"## Run-ups from rest, e = {e:g} m ({args.t_end:g} s)", "",
                 runup_markdown(rows), ""]
    text += ["## Jumps, e = 0.02 m: quasi-static sweeps against the analysis", "",
             jump_markdown(comp), ""]
    write_atomic(out / "sommerfeld.md", lambda f: f.write("\n".join(text).encode()))
    write_json_atomic(out / "sommerfeld.json",
                      {"runups": {str(e): _jsonable_rows(r) for e, r in tables.items()},
                       "jumps": comp})
    print("\n".join(text))
    for f in figs:
        print(f"wrote {f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
