"""Start-up costs: importing mbs, compiling the kernels, and a whole job from a cold interpreter.

Each figure comes from fresh interpreters (subprocesses), best of ``repeat``:

- interpreter start (``python -c pass``) and ``import mbs`` (after it);
- JIT compile of the kernels a ``rotor_column`` run-up needs (the samples entry point, which
  also serves the model's compile check, and the dopri5 chunk; per function:
  :mod:`benchmarks.bench_compile`): the first build–compile–simulate(10 ms) of a
  process minus the second; *cold* with an empty numba cache (a temporary ``NUMBA_CACHE_DIR``),
  *warm* when that cache is filled (the job below uses the same cache);
- the cold start of a whole job with a warm cache: start the interpreter, import, load the
  model, compile, simulate the 20 s run-up (output every 10 ms) and write the result file;
- the commands that only answer: ``mbs --help``, ``mbs models`` and ``mbs run --help``, each
  a whole process (the ``mbs`` script beside this interpreter, else ``python -m mbs``).

    python -m benchmarks.bench_startup [--quick]
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time

from .common import machine, table

TARGET_COLD_START = 3.0  # s
TARGET_ANSWER = 0.5  # s, a command that parses its arguments and answers
#: The commands timed as whole processes: they import neither numba nor scipy.
ANSWERS = (("--help",), ("models",), ("run", "--help"))

_IMPORT = ("import time; t0 = time.perf_counter()\n"
           "import mbs\n"
           "print(time.perf_counter() - t0)\n")

_JIT = ("import time\n"
        "import mbs\n"
        "from models import rotor_column as rc\n"
        "def once():\n"
        "    t0 = time.perf_counter()\n"
        "    cm = rc.build().compile()\n"
        "    mbs.simulate(cm, 0.01, progress=False)\n"
        "    return time.perf_counter() - t0\n"
        "first = once()\n"
        "print(first - once())\n")

_JOB = ("import time; t0 = time.perf_counter()\n"
        "import os, sys, mbs\n"
        "cm = mbs.load_model('rotor_column').build().compile()\n"
        "r = mbs.simulate(cm, {t_end!r}, dt_out=0.01, progress=False)\n"
        "r.save(os.path.join(sys.argv[1], 'result.npz'))\n"
        "print(time.perf_counter() - t0)\n")


def _python(code: str, env: dict | None = None, args: tuple = ()) -> tuple[float, float]:
    """Run ``code`` in a fresh interpreter from the project root: (wall time of the whole
    process [s], the float it prints)."""
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    full_env = dict(os.environ)
    full_env.update(env or {})
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code, *args], check=True, capture_output=True,
                         text=True, cwd=root, env=full_env)
    wall = time.perf_counter() - t0
    return wall, float(out.stdout.strip().splitlines()[-1])


def _mbs_command() -> list[str]:
    """The ``mbs`` script installed beside this interpreter, else ``python -m mbs``."""
    script = shutil.which("mbs", path=os.path.dirname(sys.executable))
    return [script] if script else [sys.executable, "-m", "mbs"]


def _answer(args: tuple) -> tuple[float, float]:
    """Wall time [s] of the whole process of ``mbs *args`` (twice, for :func:`_best`)."""
    t0 = time.perf_counter()
    subprocess.run([*_mbs_command(), *args], check=True, capture_output=True)
    wall = time.perf_counter() - t0
    return wall, wall


def _best(fn, repeat: int) -> tuple[float, float]:
    results = [fn() for _ in range(repeat)]
    return min(r[0] for r in results), min(r[1] for r in results)


def run(quick: bool = False, cold: bool = True, t_end: float = 20.0,
        repeat: int | None = None) -> dict:
    """The start-up figures [s]. ``cold=False`` leaves out the cold-cache compile (~1 min) and
    uses numba's usual cache (filled first if need be) instead of a temporary one."""
    repeat = repeat or (1 if quick else 3)
    out = {"interpreter": _best(lambda: _python("pass\nprint(0)"), repeat)[0],
           "import": _best(lambda: _python(_IMPORT), repeat)[1]}
    with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as work:
        env = {"NUMBA_CACHE_DIR": cache} if cold else {}
        first = _python(_JIT, env)[1]  # fills the cache
        if cold:
            out["jit_cold"] = first
        out["jit_warm"] = _best(lambda: _python(_JIT, env), repeat)[1]
        job = _JOB.format(t_end=float(t_end))
        out["job_total"], out["job_inside"] = _best(lambda: _python(job, env, (work,)), repeat)
    out["t_end"] = t_end
    out["answers"] = {" ".join(a): _best(lambda a=a: _answer(a), repeat)[0] for a in ANSWERS}
    return out


def rows(out: dict) -> list[dict]:
    """Table rows of :func:`run`'s figures."""
    r = [{"start-up": "interpreter start (python -c pass)", "wall [s]": out["interpreter"]},
         {"start-up": "import mbs", "wall [s]": out["import"]}]
    if "jit_cold" in out:
        r.append({"start-up": "JIT compile of the rotor_column kernels, empty cache",
                  "wall [s]": out["jit_cold"]})
    r.append({"start-up": "JIT of the rotor_column kernels, warm cache (loaded from it)",
              "wall [s]": out["jit_warm"]})
    r.append({"start-up": f"whole job, warm cache: start, import, load, compile, simulate "
                          f"{out['t_end']:g} s, write",
              "wall [s]": out["job_total"],
              "target": f"< {TARGET_COLD_START:g} s: "
                        f"{'reached' if out['job_total'] < TARGET_COLD_START else 'not reached'}"})
    r.append({"start-up": "of which after the interpreter started", "wall [s]": out["job_inside"]})
    for command, wall in out.get("answers", {}).items():
        r.append({"start-up": f"`mbs {command}`, whole process", "wall [s]": wall,
                  "target": f"< {TARGET_ANSWER:g} s: "
                            f"{'reached' if wall < TARGET_ANSWER else 'not reached'}"})
    return r


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one repeat; no cold-cache compile")
    args = ap.parse_args(argv)
    out = run(args.quick, cold=not args.quick)
    print(f"start-up; {machine()}")
    print(table(rows(out), ["start-up", "wall [s]", "target"]))
    return out


if __name__ == "__main__":
    main()
