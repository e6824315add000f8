"""Cold JIT compile of a first ``mbs run``: where numba's compile time goes, function by function.

Each job runs in a fresh interpreter with an empty temporary ``NUMBA_CACHE_DIR`` (a fresh
install), ``mbs run MODEL --scenario S --no-plots --no-viewer`` in process, with a listener on
numba's ``numba:compile`` events: for every function numba compiles, how often (one count per
signature) and for how long — *inclusive* (its own typing and code generation and that of the
functions it compiles on the way) and *self* (without those). Functions declared
``inline="always"`` are typed into their callers and show in their callers' self time. Then the
same job again on the now filled cache (warm).

    python -m benchmarks.bench_compile [--top 12] [--model rotor_column] [--model wind_turbine]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

from .common import machine, table

#: The jobs measured: (model, scenario).
JOBS = (("rotor_column", "runup"), ("wind_turbine", "earthquake"))
#: Targets of a cold first run [s].
TARGETS = {"rotor_column": 30.0, "wind_turbine": 60.0}

_CHILD = r"""
import json, sys, tempfile, time
t_start = time.perf_counter()
import mbs  # first, as `mbs run` does: it sets numba's cache directory and optimization level
from numba.core import event
from mbs.app.cli import main

spans, stack = {}, []

class Listener(event.Listener):
    def on_start(self, ev):
        stack.append([time.perf_counter(), 0.0])

    def on_end(self, ev):
        t0, children = stack.pop()
        wall = time.perf_counter() - t0
        if stack:
            stack[-1][1] += wall
        fn = ev.data["dispatcher"].py_func
        name = f"{fn.__module__}.{fn.__qualname__}"
        row = spans.setdefault(name, [0, 0.0, 0.0])
        row[0] += 1
        row[1] += wall
        row[2] += wall - children

listener = Listener()
event.register("numba:compile", listener)
with tempfile.TemporaryDirectory() as out:
    t0 = time.perf_counter()
    code = main(["run", sys.argv[1], "--scenario", sys.argv[2], "--out", out, "--no-plots",
                 "--no-viewer", "--no-progress"])
    job = time.perf_counter() - t0
event.unregister("numba:compile", listener)
total = sum(row[2] for row in spans.values())
print(json.dumps({"code": code, "job": job, "process": time.perf_counter() - t_start,
                  "compile": total, "functions": spans}))
"""


def measure(model: str, scenario: str, cache: str) -> dict:
    """One ``mbs run`` job in a fresh interpreter on the numba cache directory ``cache``: its
    wall times [s] (``job``: the command in process; ``wall``: the whole process), the compile
    time summed over the functions [s] and, per function, [count, inclusive, self] [s]."""
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env = dict(os.environ, NUMBA_CACHE_DIR=cache, MPLBACKEND="Agg")
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", _CHILD, model, scenario], check=True,
                         capture_output=True, text=True, cwd=root, env=env)
    wall = time.perf_counter() - t0
    data = json.loads(out.stdout.strip().splitlines()[-1])
    data["wall"] = wall
    data["stderr"] = out.stderr
    return data


def run(models: tuple[str, ...] | None = None) -> dict:
    """Cold and warm measurements of the jobs of ``models`` (default: all of :data:`JOBS`)."""
    results = {}
    for model, scenario in JOBS:
        if models and model not in models:
            continue
        with tempfile.TemporaryDirectory() as cache:
            cold = measure(model, scenario, cache)
            warm = measure(model, scenario, cache)
        results[model] = {"scenario": scenario, "cold": cold, "warm": warm}
    return results


def function_rows(data: dict, top: int) -> list[dict]:
    """The ``top`` functions of a cold job by self compile time."""
    total = data["compile"] or 1.0
    ranked = sorted(data["functions"].items(), key=lambda kv: -kv[1][2])
    return [{"function": name.removeprefix("mbs."), "compiles": count, "self [s]": own,
             "inclusive [s]": incl, "share": f"{100 * own / total:.0f} %"}
            for name, (count, incl, own) in ranked[:top]]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--top", type=int, default=12, help="functions listed per job")
    ap.add_argument("--model", action="append", choices=[m for m, _ in JOBS],
                    help="measure only this model (repeatable)")
    args = ap.parse_args(argv)
    results = run(tuple(args.model) if args.model else None)
    print(f"cold compile; {machine()}")
    summary = []
    for model, res in results.items():
        cold, warm = res["cold"], res["warm"]
        target = TARGETS[model]
        summary.append({"job": f"mbs run {model} --scenario {res['scenario']}",
                        "cold process [s]": cold["wall"], "of which compile [s]": cold["compile"],
                        "functions compiled": sum(c for c, _, _ in cold["functions"].values()),
                        "warm process [s]": warm["wall"],
                        "target": f"< {target:g} s: "
                                  f"{'reached' if cold['wall'] < target else 'not reached'}"})
    print(table(summary, ["job", "cold process [s]", "of which compile [s]",
                          "functions compiled", "warm process [s]", "target"]))
    for model, res in results.items():
        print(f"\n{model}: top functions by compile time (cold)")
        print(table(function_rows(res["cold"], args.top),
                    ["function", "compiles", "self [s]", "inclusive [s]", "share"]))
    return results


if __name__ == "__main__":
    main()
