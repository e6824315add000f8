"""Time a parameter sweep of rotor_column run-ups serially, on 2 local worker processes and on
a dask LocalCluster, side by side in one process, and the same sweep through ``mbs sweep``.

    python -m benchmarks.bench_sweep [--t-end 30] [--grid tau=1.7:17:8 --grid e=0.002:0.02:8]
                                     [--workers 2] [--no-dask] [--no-cli] [--repeat 3] [--check]

Each sweep runs from scratch (a fresh output directory, so nothing is resumed; the cases file,
the table and, but in the "no map plot" rows, the map ``sweep.png``) after a warm-up sweep of
each runner (the pool's workers and the cluster's are started, their numba caches
loaded and their compiled models kept); the best of ``--repeat`` rounds is printed with the
wall time per case and the mean cost of one case inside its worker. ``mbs sweep --workers N``
is timed as a whole command from a fresh interpreter (process start, imports and the workers'
start-up included). The batched path is timed apart, in this process: the 64 cases compiled
beforehand, integrated by a loop of ``mbs.simulate`` calls against one ``mbs.simulate_many``
call (cases per second; the same samples). ``--check`` also compares the final speeds of the
sweep settings against a tight reference (DOP853 at rtol 1e-12) and against the scenario's
own accuracy.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from mbs.app.sweep import STATUS_OK, parse_grid, sweep


def _time_sweep(grid, t_end, repeat, **kw) -> tuple[float, list[dict]]:
    best, records = float("inf"), []
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            records = sweep("rotor_column", grid, scenario="runup", t_end=t_end, out=Path(tmp),
                            progress=False, **kw)
            best = min(best, time.perf_counter() - t0)
    return best, records


def _time_cli(items, t_end, workers, repeat, plot=True) -> float:
    best = float("inf")
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as tmp:
            argv = [sys.executable, "-m", "mbs", "sweep", "rotor_column", "--t-end", str(t_end),
                    "--workers", str(workers), "--out", tmp, "--no-progress"]
            if not plot:
                argv.append("--no-plot")
            for item in items:
                argv += ["--grid", item]
            t0 = time.perf_counter()
            subprocess.run(argv, check=True, stdout=subprocess.DEVNULL)
            best = min(best, time.perf_counter() - t0)
    return best


def _batched(grid, t_end, repeat) -> None:
    """The integrations alone: a loop of single runs against one ``simulate_many`` call over
    the grid's compiled cases, at the sweep settings."""
    import mbs
    from mbs.app.runner import simulation_settings
    from mbs.models import rotor_column as rc

    keys = list(grid)
    combos = np.array(np.meshgrid(*[grid[k] for k in keys], indexing="ij")).reshape(
        len(keys), -1).T
    cms = [rc.build(**dict(zip(keys, c, strict=True)), visuals=False).compile() for c in combos]
    kw = simulation_settings(rc, "runup", sweep=True)
    kw.pop("accelerations", None)
    runs = {
        "loop of mbs.simulate": lambda: [mbs.simulate(cm, t_end, progress=False,
                                                      accelerations=False, **kw) for cm in cms],
        "mbs.simulate_many": lambda: mbs.simulate_many(cms, t_end, progress=False,
                                                       accelerations=False, **kw),
    }
    out = {}
    for label, run in runs.items():
        run()  # warm-up
        best = float("inf")
        for _ in range(repeat):
            t0 = time.perf_counter()
            out[label] = run()
            best = min(best, time.perf_counter() - t0)
        print(f"{label:<30} {best:9.3f} s  {len(cms) / best:8.1f} cases/s")
    same = all(np.array_equal(a.q, b.q) for a, b in zip(*out.values(), strict=True))
    print(f"the integrations of {len(cms)} cases alone; samples "
          f"{'identical' if same else 'DIFFER'}")


def _check(grid, t_end) -> None:
    """|ΔΩ(t_end)| of the sweep settings and of the scenario's against DOP853 at rtol 1e-12."""
    import mbs
    from mbs.models import rotor_column as rc

    sweep_om = [r["omega_final"] for r in sweep("rotor_column", grid, t_end=t_end, workers=0,
                                                progress=False)]
    full_om = [r["omega_final"] for r in sweep("rotor_column", grid, t_end=t_end, workers=0,
                                               progress=False, accuracy="scenario")]
    keys = list(grid)
    ref = []
    for combo in np.array(np.meshgrid(*[grid[k] for k in keys], indexing="ij")).reshape(
            len(keys), -1).T:
        cm = rc.build(**dict(zip(keys, combo, strict=True)), visuals=False).compile()
        r = mbs.simulate(cm, t_end, method="dop853", rtol=1e-12, atol=1e-14, dt_out=t_end,
                         progress=False)
        ref.append(r.coord("q4", 1)[-1])
    ref = np.array(ref)
    print(f"|ΔΩ({t_end:g} s)| against DOP853 at rtol 1e-12: sweep settings at most "
          f"{np.max(np.abs(np.array(sweep_om) - ref)):.2e} rad/s (target 1e-3), the "
          f"scenario's {np.max(np.abs(np.array(full_om) - ref)):.2e} rad/s")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--t-end", type=float, default=30.0, help="run-up duration [s]")
    p.add_argument("--grid", action="append", default=None,
                   help="grid items (default tau=1.7:17:8 and e=0.002:0.02:8)")
    p.add_argument("--workers", type=int, default=2, help="local worker processes")
    p.add_argument("--repeat", type=int, default=3, help="rounds; the best is printed")
    p.add_argument("--no-dask", action="store_true", help="leave out the dask LocalCluster")
    p.add_argument("--no-cli", action="store_true", help="leave out the mbs sweep command")
    p.add_argument("--check", action="store_true", help="also check the accuracy")
    args = p.parse_args(argv)
    items = args.grid or ["tau=1.7:17:8", "e=0.002:0.02:8"]
    grid = parse_grid(items)
    n_cases = int(np.prod([len(v) for v in grid.values()]))
    n = args.workers
    print(f"rotor_column/runup sweep: {n_cases} cases "
          f"({' × '.join(f'{k}: {len(v)}' for k, v in grid.items())}), t_end = {args.t_end} s")
    load0 = os.getloadavg()[0]
    rows = []
    for label, kw in (("serial (workers=0)", {"workers": 0}),
                      ("serial, no map plot", {"workers": 0, "plot": False}),
                      (f"pool, {n} workers", {"workers": n}),
                      (f"pool, {n} workers, no map plot", {"workers": n, "plot": False})):
        _time_sweep(grid, args.t_end, 1, **kw)  # warm-up
        rows.append((label, *_time_sweep(grid, args.t_end, args.repeat, **kw)))
    if not args.no_dask:
        from distributed import Client, LocalCluster

        with LocalCluster(host="127.0.0.1", processes=True, n_workers=n, threads_per_worker=1,
                          dashboard_address=None) as cluster, Client(cluster) as client:
            _time_sweep(grid, args.t_end, 1, scheduler=client)
            rows.append((f"dask LocalCluster, {n} workers",
                         *_time_sweep(grid, args.t_end, args.repeat, scheduler=client)))
    print(f"{'runner':<30} {'wall [s]':>9} {'per case [ms]':>14} {'in worker [ms]':>15}")
    for label, wall, records in rows:
        case_cost = float(np.mean([r["wall_time"] for r in records]))
        print(f"{label:<30} {wall:9.3f} {1e3 * wall / n_cases:14.2f} {1e3 * case_cost:15.2f}")
    if not args.no_cli:
        for plot, label in ((True, f"mbs sweep --workers {n}"), (False, "  the same, --no-plot")):
            wall = _time_cli(items, args.t_end, n, args.repeat, plot=plot)
            print(f"{label:<30} {wall:9.3f} {1e3 * wall / n_cases:14.2f} "
                  f"{'(whole command)':>15}")
    print(f"load average (1 min) {load0:.2f} at the start, {os.getloadavg()[0]:.2f} at the end, "
          f"on {os.cpu_count()} CPUs")
    last = rows[-1][2]
    ok = sum(r["status"] == STATUS_OK for r in last)
    same = all(np.array_equal([r["omega_final"] for r in rows[0][2]],
                              [r["omega_final"] for r in other]) for _, _, other in rows[1:])
    captured = sum(bool(r.get("captured")) for r in last)
    steps = int(np.mean([r["steps"] for r in last]))
    print(f"{ok}/{n_cases} cases ok; {captured} captured at the first resonance; mean {steps} "
          f"steps per run-up; the runners' figures {'identical' if same else 'DIFFER'}")
    _batched(grid, args.t_end, args.repeat)
    if args.check:
        _check(grid, args.t_end)
    return 0 if ok == n_cases and same else 1


if __name__ == "__main__":
    sys.exit(main())
