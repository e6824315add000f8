"""The ``mbs`` command line: list models, run scenarios, print analytical results, view runs.

    mbs models
    mbs run MODEL [--scenario NAME] [--set KEY=VALUE ...] [--t-end T] [--out DIR]
    mbs analytic MODEL [--set KEY=VALUE ...] [--json]
    mbs view DIR_OR_RESULT [--html FILE] [--scale S] [--speed V]
    mbs sweep MODEL --grid KEY=START:STOP:N ... [--workers N] [--scheduler ADDRESS] [--out DIR]

MODEL is a built-in model's name (``mbs models`` lists them), a module name
(``mypkg.my_model``) or a model file (``./my_model.py``); see :mod:`mbs.app.registry`.

Usage errors (unknown model, scenario or parameter, a value that does not parse, a model
module that raises while it is imported) print one line and exit with code 2; a simulation
that fails exits with code 1 after writing what it has.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from types import ModuleType

import numpy as np

from ..base.errors import ModelError
from ..base.files import write_json_atomic
from ..excitation.ground import base_loads
from ..solve.simulate import METHODS
from .registry import ModelLoadError, list_models, load_model, model_label, resolve_parameters
from .runner import run_scenario
from .sweep import add_sweep_parser, cmd_sweep
from .usage import EXIT_FAILED, EXIT_USAGE, UsageError, parse_value


def _parse_sets(module, items: list[str]) -> dict:
    out = {}
    for item in items or []:
        if "=" not in item:
            raise UsageError(f"--set expects KEY=VALUE, got {item!r}")
        key, text = item.split("=", 1)
        key = key.strip()
        if key not in module.PARAMETERS:
            raise UsageError(f"unknown parameter {key!r} for model {model_label(module)!r}. "
                             f"Valid parameters: {', '.join(module.PARAMETERS)}")
        default = module.PARAMETERS[key][0]
        value = parse_value(text)
        if isinstance(default, (int, float)) and not isinstance(value, float):
            raise UsageError(f"parameter {key!r} needs a number ({module.PARAMETERS[key][1]}), "
                             f"got {text!r}")
        out[key] = value
    return out


def _load(name: str) -> ModuleType:
    """The model ``name`` (see :func:`mbs.app.registry.load_model`); an unknown model or one
    that raises at import is a usage error."""
    try:
        return load_model(name)
    except ModelLoadError as exc:
        raise UsageError(str(exc)) from None


def cmd_models(args) -> int:
    for name in list_models():
        mod = load_model(name)
        doc = (mod.__doc__ or "").strip().splitlines()[0] if mod.__doc__ else ""
        print(f"{name}: {doc}")
        for sname, sc in mod.SCENARIOS.items():
            print(f"    {sname:<16} {sc.get('description', '')} (t_end = {sc.get('t_end')} s)")
    return 0


def cmd_run(args) -> int:
    module = _load(args.model)
    model_name = model_label(module)
    scenario = args.scenario or next(iter(module.SCENARIOS))
    if scenario not in module.SCENARIOS:
        raise UsageError(f"unknown scenario {scenario!r} for model {model_name!r}. "
                         f"Valid scenarios: {', '.join(module.SCENARIOS)}")
    sc = module.SCENARIOS[scenario]
    params = resolve_parameters(module, _parse_sets(module, args.set), scenario)
    t_end = args.t_end if args.t_end is not None else sc["t_end"]
    if not t_end > 0:
        raise UsageError(f"--t-end must be > 0 s, got {t_end}")
    out = Path(args.out) if args.out else Path("out") / model_name / scenario
    t_start = time.perf_counter()
    progress = False if args.no_progress else None
    cm, result, figures = run_scenario(module, scenario, params, t_end, progress=progress,
                                       method=args.method)
    out.mkdir(parents=True, exist_ok=True)
    result.save(out / "result.npz")
    reactions = {}
    for k, name in enumerate(result.reaction_names):
        reactions[name] = float(np.nanmax(np.abs(result.reactions[:, k])))
    if any(n.startswith("ground_") for n in cm.body_names) and result.t.size > 1:
        loads = base_loads(cm, result)
        figures = {**figures,
                   "peak_base_shear": np.abs(loads["shear"]).max(axis=0).tolist(),
                   "peak_overturning_moment": np.abs(loads["moment"]).max(axis=0).tolist()}
    summary = {
        "model": model_name, "scenario": scenario, "parameters": params,
        "n_dof": cm.n_dof, "coordinates": cm.q_names, "t_end": float(result.t[-1]),
        "status": result.status, "message": result.message, "steps": result.nsteps,
        "rhs_evaluations": result.nfev, "rejected_steps": result.nrejected,
        "wall_time": result.wall_time, "total_time": time.perf_counter() - t_start,
        "peak_reactions": reactions, **figures,
    }
    files = ["result.npz", "summary.json"]
    if not args.no_plots and hasattr(module, "plots") and result.t.size > 1:
        try:
            import matplotlib  # noqa: F401 (optional dependency)
        except ImportError:
            print("mbs: matplotlib is not installed; skipping plots "
                  "(pip install 'mbs[plot]')", file=sys.stderr)
        else:
            files += [Path(p).name for p in module.plots(result, params, scenario, out)]
    if not args.no_viewer:
        # Imported here: the scene (trimesh, meshcat) adds 0.3-0.45 s to the 1.0-1.4 s of
        # `mbs --help` (measured with python -X importtime); without it, no page is written.
        try:
            from ..viz.scene import export_result_html
        except ImportError:
            pass
        else:
            export_result_html(cm, result, out / "viewer.html")
            files.append("viewer.html")
    summary["files"] = files
    write_json_atomic(out / "summary.json", summary)
    print(f"{model_name}/{scenario}: {result.message}")
    for k, v in figures.items():
        if isinstance(v, (int, float, bool)) or v is None:
            print(f"  {k} = {v}")
    print(f"  wrote {', '.join(files)} to {out}")
    return 0 if result.success else EXIT_FAILED


def cmd_analytic(args) -> int:
    module = _load(args.model)
    if not hasattr(module, "analytic"):
        raise UsageError(f"model {args.model!r} has no analytical model")
    params = resolve_parameters(module, _parse_sets(module, args.set))
    res = module.analytic(params)
    if args.json:
        print(json.dumps(res, indent=2))
    elif hasattr(module, "format_analytic"):
        print(module.format_analytic(res))
    else:
        print(json.dumps(res, indent=2))
    return 0


def cmd_view(args) -> int:
    try:  # imported here: the viewer imports the scene (see cmd_run)
        from .view import view_command
    except ImportError:
        raise UsageError("the viewer is not available in this installation") from None
    return view_command(args)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="mbs", description="Flexible-multibody dynamics engine.")
    sub = p.add_subparsers(dest="command", required=True)
    sub.add_parser("models", help="list the models and their scenarios")
    r = sub.add_parser("run", help="simulate a model scenario and write its outputs")
    r.add_argument("model", help="a model name, a module name or a model file (.py)")
    r.add_argument("--scenario")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    r.add_argument("--t-end", type=float)
    r.add_argument("--out")
    r.add_argument("--method", choices=list(METHODS))
    r.add_argument("--no-progress", action="store_true")
    r.add_argument("--no-plots", action="store_true")
    r.add_argument("--no-viewer", action="store_true")
    a = sub.add_parser("analytic", help="analytical results of a model")
    a.add_argument("model", help="a model name, a module name or a model file (.py)")
    a.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    a.add_argument("--json", action="store_true")
    v = sub.add_parser("view", help="play a result in the browser (meshcat)")
    v.add_argument("path")
    v.add_argument("--html")
    v.add_argument("--scale", type=float, default=None, help="deformation scale factor")
    v.add_argument("--speed", type=float, default=1.0)
    add_sweep_parser(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    handler = {"models": cmd_models, "run": cmd_run, "analytic": cmd_analytic,
               "view": cmd_view, "sweep": cmd_sweep}[args.command]
    try:
        return handler(args)
    except UsageError as exc:
        print(f"mbs: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except ModelError as exc:
        print(f"mbs: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("mbs: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
