"""Time a parameter sweep of rotor_column run-ups on 1 and 2 local worker processes.

    python benchmarks/bench_sweep.py [--t-end 30] [--grid tau=1.7:17:8 --grid e=0.002:0.02:8]
                                     [--workers 1,2] [--dask] [--out DIR]

Each sweep runs from scratch (a fresh output directory, so nothing is resumed). Printed per
worker count: the wall time of the sweep (pool start-up included), the wall time per case,
the mean cost of one case inside its worker, the speed-up over the first worker count and the
parallel efficiency. With ``--dask`` the sweep is also timed on a dask.distributed LocalCluster
of the largest worker count. The sweep outputs (sweep.csv, sweep.png) of the last run are kept
in ``--out`` when it is given.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from mbs.app.sweep import STATUS_OK, parse_grid, sweep


def _time_sweep(grid, t_end, out, **kw) -> tuple[float, list[dict]]:
    t0 = time.perf_counter()
    records = sweep("rotor_column", grid, scenario="runup", t_end=t_end, out=out,
                    progress=False, **kw)
    return time.perf_counter() - t0, records


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--t-end", type=float, default=30.0, help="run-up duration [s]")
    p.add_argument("--grid", action="append", default=None,
                   help="grid items (default tau=1.7:17:8 and e=0.002:0.02:8)")
    p.add_argument("--workers", default="1,2", help="comma-separated worker counts")
    p.add_argument("--dask", action="store_true", help="also time a dask LocalCluster")
    p.add_argument("--out", help="keep the last sweep's outputs here")
    args = p.parse_args(argv)
    grid = parse_grid(args.grid or ["tau=1.7:17:8", "e=0.002:0.02:8"])
    counts = [int(s) for s in args.workers.split(",")]
    n_cases = int(np.prod([len(v) for v in grid.values()]))
    print(f"rotor_column/runup sweep: {n_cases} cases "
          f"({' × '.join(f'{k}: {len(v)}' for k, v in grid.items())}), t_end = {args.t_end} s")
    load0 = os.getloadavg()[0]
    rows = []
    last = None
    for n in counts:
        with tempfile.TemporaryDirectory() as tmp:
            wall, records = _time_sweep(grid, args.t_end, Path(tmp), workers=n)
        rows.append((f"pool, {n} worker{'s' if n > 1 else ''}", n, wall, records))
        last = records
        print(f"  done: pool of {n} in {wall:.1f} s", file=sys.stderr)
    if args.dask:
        from distributed import Client, LocalCluster

        n = max(counts)
        with LocalCluster(host="127.0.0.1", processes=True, n_workers=n, threads_per_worker=1,
                          dashboard_address=None) as cluster, Client(cluster) as client:
            with tempfile.TemporaryDirectory() as tmp:
                wall, records = _time_sweep(grid, args.t_end, Path(tmp), scheduler=client)
        rows.append((f"dask LocalCluster, {n} workers", n, wall, records))
    if args.out:
        _time_sweep(grid, args.t_end, Path(args.out), workers=max(counts))
    base = rows[0][2] * rows[0][1]
    print(f"{'runner':<28} {'wall [s]':>9} {'per case [s]':>13} {'in worker [s]':>14} "
          f"{'speed-up':>9} {'efficiency':>11}")
    for label, n, wall, records in rows:
        case_cost = float(np.mean([r["wall_time"] for r in records]))
        speedup = rows[0][2] / wall
        eff = base / (wall * n)
        print(f"{label:<28} {wall:9.2f} {wall / n_cases:13.3f} {case_cost:14.3f} "
              f"{speedup:9.2f} {eff:11.2f}")
    print(f"load average (1 min) {load0:.2f} at the start, {os.getloadavg()[0]:.2f} at the end, "
          f"on {os.cpu_count()} CPUs")
    ok = sum(r["status"] == STATUS_OK for r in last)
    captured = sum(bool(r.get("captured")) for r in last)
    steps = int(np.mean([r["steps"] for r in last]))
    print(f"{ok}/{n_cases} cases ok; {captured} captured at the first resonance; "
          f"mean {steps} steps per run-up")
    return 0 if ok == n_cases else 1


if __name__ == "__main__":
    sys.exit(main())
