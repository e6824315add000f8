"""Export of the offline viewer page for a long, finely sampled run.

The ``rotor_column`` run-up (20 s, output every 5 ms: 4001 samples) is exported with
:func:`mbs.viz.scene.export_result_html` (the generated shapes, points, spring coils and traces;
572 keyframes at 30 frames per second of playback). The figure is the best of ``repeat`` exports
[s], simulation excluded, against the target of 2 s; the page's size and keyframe count are
reported beside it.

    python -m benchmarks.bench_viewer [--quick]
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import mbs
from mbs.models import rotor_column
from mbs.viz import scene
from mbs.viz.viewer import keyframe_indices

from .common import best_of, machine, table

TARGET_EXPORT = 2.0  # s
COLUMNS = ["export", "samples", "keyframes", "page [MB]", "wall [s]", "target"]


def run(quick: bool = False, t_end: float = 20.0, dt_out: float = 0.005,
        repeat: int | None = None) -> dict:
    """Time the export of the ``rotor_column`` run-up of ``t_end`` [s] sampled every
    ``dt_out`` [s]: ``{"rows": [row], "wall": best wall time [s]}``."""
    repeat = repeat or (1 if quick else 3)
    model = rotor_column.build()
    model.visuals.clear()
    cm = model.compile()
    result = mbs.simulate(cm, t_end, dt_out=dt_out, progress=False)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "viewer.html"
        wall = best_of(lambda: scene.export_result_html(cm, result, path), repeat)
        size = path.stat().st_size
    keys = keyframe_indices(result.t, speed=1.0, max_fps=30.0)
    row = {"export": f"rotor_column run-up {t_end:g} s at {1.0 / dt_out:g} Hz output",
           "samples": result.t.size, "keyframes": keys.indices.size,
           "page [MB]": size / 1e6, "wall [s]": wall,
           "target": f"< {TARGET_EXPORT:g} s: "
                     f"{'reached' if wall < TARGET_EXPORT else 'not reached'}"}
    return {"rows": [row], "wall": wall}


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one export instead of the best of 3")
    args = ap.parse_args(argv)
    out = run(args.quick)
    print(f"viewer export; {machine()}")
    print(table(out["rows"], COLUMNS))
    return out


if __name__ == "__main__":
    main()
