"""The numbers of a sweep's cases for the specialised right-hand side: generated per case
(:func:`mbs.core.specialise.generate`, the whole program built to get p) against gathered
from a structure generated before (:func:`mbs.core.specialise.reuse`), and the serial
rotor_column sweep with each.

One process, after a warm-up: the 64 compiled cases of the default grid, ``generate`` and
``reuse`` timed over all of them in alternated rounds (best of ``repeat``), then the serial
sweep (``workers=0``, nothing resumed) with every case generating again (``reuse`` replaced
by a refusal: the path before it existed) and with reuse, alternated, best of ``repeat``.

    python -m benchmarks.bench_specialise_reuse [--t-end 30] [--repeat 3]
"""

from __future__ import annotations

import argparse
import itertools
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from mbs.app.sweep import parse_grid, sweep
from mbs.core import specialise as sp
from mbs.models import rotor_column as rc

GRID = ["tau=1.7:17:8", "e=0.002:0.02:8"]


def _per_case(function, models) -> float:
    """The mean seconds of ``function`` per model, one round over all."""
    t0 = time.perf_counter()
    for cm in models:
        function(cm)
    return (time.perf_counter() - t0) / len(models)


def _serial_sweep(grid, t_end: float, generate_each: bool) -> tuple[float, float]:
    """(wall seconds, mean in-worker seconds per case) of one serial sweep."""
    reuse = sp.reuse
    if generate_each:
        sp.reuse = lambda cm: None
    try:
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            records = sweep("rotor_column", grid, t_end=t_end, workers=0, progress=False,
                            out=Path(tmp))
            wall = time.perf_counter() - t0
    finally:
        sp.reuse = reuse
    return wall, float(np.mean([r["wall_time"] for r in records]))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--t-end", type=float, default=30.0, help="run-up duration [s]")
    p.add_argument("--repeat", type=int, default=3, help="rounds; the best is printed")
    args = p.parse_args(argv)
    grid = parse_grid(GRID)
    keys = list(grid)
    models = [rc.build(visuals=False, **dict(zip(keys, combo, strict=True))).compile()
              for combo in itertools.product(*grid.values())]
    first = sp.generate(models[0])  # records the structure
    for cm in models:  # the check: the same numbers either way
        assert sp.reuse(cm).params.tobytes() == sp.generate(cm).params.tobytes()
    gen = reuse = float("inf")
    for _ in range(args.repeat):
        gen = min(gen, _per_case(sp.generate, models))
        reuse = min(reuse, _per_case(sp.reuse, models))
    print(f"rotor_column: {len(models)} cases, {first.params.size} numbers, "
          f"{first.source.count(chr(10))} lines of source")
    print(f"{'numbers of a case':<28} {'ms':>8}")
    print(f"{'generate':<28} {1e3 * gen:8.3f}")
    print(f"{'reuse':<28} {1e3 * reuse:8.3f}   ({gen / reuse:.0f}× less)")
    _serial_sweep(grid, args.t_end, False)  # warm-up: kernels loaded, pool-free
    rows = {True: (float("inf"), 0.0), False: (float("inf"), 0.0)}
    for _ in range(args.repeat):
        for generate_each in (True, False):
            wall, case = _serial_sweep(grid, args.t_end, generate_each)
            if wall < rows[generate_each][0]:
                rows[generate_each] = (wall, case)
    print(f"{'serial sweep':<28} {'wall [s]':>8} {'in worker [ms]':>15}")
    for generate_each, label in ((True, "every case generated"), (False, "reuse")):
        wall, case = rows[generate_each]
        print(f"{label:<28} {wall:8.3f} {1e3 * case:15.2f}")
    print(f"ratio (generated ÷ reuse)    {rows[True][0] / rows[False][0]:8.2f} "
          f"{rows[True][1] / rows[False][1]:15.2f}")
    print(f"load average (1 min) {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
