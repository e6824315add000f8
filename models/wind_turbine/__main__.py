"""``python -m mbs.models.wind_turbine --out DIR``: the figures of ``docs/wind_turbine.md``."""

from __future__ import annotations

import argparse
from pathlib import Path

from mbs.app.runner import run_scenario
from mbs.models import wind_turbine


def main(argv: list[str] | None = None) -> int:
    """Write the figures of ``docs/wind_turbine.md`` into ``--out``: the Fig. 6 plot and the
    time histories of the earthquake scenario, the Campbell diagram and the frequency
    responses."""
    ap = argparse.ArgumentParser(prog="python -m mbs.models.wind_turbine", description=main.__doc__)
    ap.add_argument("--out", default="docs/img")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    _, result, _ = run_scenario(wind_turbine, "earthquake", {}, progress=False)
    files = wind_turbine.plots(result, result.meta["params"], "earthquake", out)
    files.append(wind_turbine.plot_campbell(wind_turbine.campbell(),
                                            out / "wind_turbine_campbell.png"))
    files.append(wind_turbine.plot_frf(wind_turbine.ground_frf(), out / "wind_turbine_frf.png"))
    for f in files:
        print(f)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
