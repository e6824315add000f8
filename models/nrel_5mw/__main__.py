"""``python -m mbs.models.nrel_5mw --out DIR``: the figures of ``docs/nrel_5mw.md``."""

from __future__ import annotations

import argparse
from pathlib import Path

from mbs.app.runner import run_scenario
from mbs.models import nrel_5mw


def main(argv: list[str] | None = None) -> int:
    """Write the figures of ``docs/nrel_5mw.md`` into ``--out``: the time histories of the
    earthquake scenario and the Campbell diagram 0–15 rpm."""
    ap = argparse.ArgumentParser(prog="python -m mbs.models.nrel_5mw", description=main.__doc__)
    ap.add_argument("--out", default="docs/img")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    _, result, _ = run_scenario(nrel_5mw, "earthquake", {}, progress=False)
    files = nrel_5mw.plots(result, result.meta["params"], "earthquake", out)
    files.append(nrel_5mw.plot_campbell(nrel_5mw.campbell(), out / "nrel_5mw_campbell.png"))
    for f in files:
        print(f)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
