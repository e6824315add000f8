"""The ``mbs`` command line: list models, run scenarios, print analytical results, view runs.

    mbs models
    mbs run MODEL [--scenario NAME] [--set KEY=VALUE ...] [--t-end T] [--out DIR]
            [--checkpoint SECONDS]
    mbs analytic MODEL [--set KEY=VALUE ...] [--json]
    mbs view DIR_OR_RESULT [--model MODEL] [--html FILE | --out FILE] [--scale S] [--speed V]
    mbs sweep MODEL --grid KEY=START:STOP:N ... [--workers N] [--scheduler ADDRESS] [--out DIR]

MODEL is a built-in model's name (``mbs models`` lists them), a module name
(``mypkg.my_model``) or a model file (``./my_model.py``); see :mod:`mbs.app.registry`.
``mbs run MODEL --help`` (likewise ``analytic`` and ``sweep``) lists that model's parameters
(name, default, unit, valid range, meaning) and its scenarios.

Usage errors (unknown model, scenario or parameter, a value that does not parse or breaks the
parameter's rule, a model module that raises while it is imported, an output directory that
cannot be written) print one line and exit with code 2 before anything is built or
simulated; a simulation that fails exits with code 1 after writing what it has. Key figures
print with their units (the model's ``FIGURES``), to 5 significant digits.
"""

from __future__ import annotations

import argparse
import json
import sys
import textwrap
import time
from pathlib import Path
from types import ModuleType

import numpy as np

from ..base.errors import ModelError
from ..base.files import staged_directory, write_json_atomic
from ..base.parameters import has_unit, is_flag, is_integer
from ..solve.defaults import ATOL, METHODS, RTOL
from .registry import (
    ModelLoadError,
    load_model,
    model_catalog,
    model_label,
    resolve_parameters,
)
from .runner import (
    INTERRUPTED,
    PARTIAL_FILE,
    Checkpoint,
    run_directory_problem,
    run_scenario,
)
from .sweep import add_sweep_parser, cmd_sweep
from .usage import (
    EXIT_FAILED,
    EXIT_USAGE,
    UsageError,
    check_setting,
    format_figure,
    format_number,
)

#: The exit code of a command interrupted by Ctrl-C (128 + SIGINT, as a shell reports it).
EXIT_INTERRUPTED = 130
#: Figures that ``mbs run`` adds for a model on a moving base (the base loads from the motion
#: of every body, :func:`mbs.excitation.ground.base_loads`): unit and meaning.
BASE_FIGURES = {
    "peak_base_shear": ("N", "peak |base shear| along X, Y, Z"),
    "peak_overturning_moment": ("N·m", "peak |overturning moment| about X, Y, Z at the base"),
}
#: The default wall-time interval of ``mbs run --checkpoint`` [s].
CHECKPOINT_INTERVAL = 30.0
#: The default frame rate of viewer.html [frames per second of simulated time].
VIEWER_FPS = 30.0
#: The commands that take a MODEL, whose ``--help`` lists the model's parameters.
_MODEL_COMMANDS = ("run", "analytic", "sweep")
_MODEL_HELP = ("a built-in model's name (mbs models lists them), a module name (mypkg.my_model) "
               "or a model file (./my_model.py); `%(prog)s MODEL --help` lists the model's "
               "parameters and scenarios")
_SET_HELP = ("set a parameter of the model, in the unit of its table (repeatable; flags take "
             "0/1, true/false, on/off; default: the model's values, then the scenario's)")


def _bound(module: ModuleType, key: str, analytic: bool):
    """(bound, note) of parameter ``key`` in the model's ``RULES``: the bound
    (``mbs.base.parameters.Bound``) is the analytical model's when ``analytic`` and it states one,
    else the engine model's, None for any finite value; the note a remark on the range."""
    rule = (getattr(module, "RULES", None) or {}).get(key)
    if rule is None:
        return None, ""
    bound = getattr(rule, "analysis", None) if analytic else None
    return bound or getattr(rule, "model", None), getattr(rule, "note", "")


def _parse_sets(module: ModuleType, items: list[str], analytic: bool = False) -> dict:
    """The ``--set KEY=VALUE`` items as parameter values, each checked (a number, finite, a
    whole number or a flag as its default says, within the model's rule) before anything is
    built; a :class:`UsageError` names the item, its unit and its valid range."""
    out = {}
    label = model_label(module)
    paper = getattr(module, "PAPER_DATA", None) or {}
    for item in items or []:
        if "=" not in item:
            raise UsageError(f"--set expects KEY=VALUE, got {item!r}")
        key, text = item.split("=", 1)
        key = key.strip()
        if key not in module.PARAMETERS:
            fixed = ""
            if key in paper:
                value, unit = paper[key][0], paper[key][1]
                fixed = (f": {key} = {format_figure(value, unit)} is fixed paper data of the "
                         f"model ({paper[key][2]}), not a parameter")
            raise UsageError(f"unknown parameter {key!r} for model {label!r}{fixed}. "
                             f"Valid parameters: {', '.join(module.PARAMETERS)}")
        default, unit = module.PARAMETERS[key][0], module.PARAMETERS[key][1]
        bound, note = _bound(module, key, analytic)
        out[key] = check_setting(key, text, default, unit, bound, note)
    return out


def _load(name: str) -> ModuleType:
    """The model ``name`` (see :func:`mbs.app.registry.load_model`); an unknown model or one
    that raises at import is a usage error."""
    try:
        return load_model(name)
    except ModelLoadError as exc:
        raise UsageError(str(exc)) from None


def _scenario(module: ModuleType, name: str | None) -> str:
    """The scenario ``name`` (default: the model's first); an unknown one is a usage error."""
    scenario = name or next(iter(module.SCENARIOS))
    if scenario not in module.SCENARIOS:
        raise UsageError(f"unknown scenario {scenario!r} for model {model_label(module)!r}. "
                         f"Valid scenarios: {', '.join(module.SCENARIOS)}")
    return scenario


def model_help(module: ModuleType, analytic: bool = False, width: int = 100) -> str:
    """The text that ``mbs run MODEL --help`` adds: the model's parameters (name, default and
    unit, meaning, valid range: the analytical model's when ``analytic``), its fixed paper data
    (``PAPER_DATA``) and, unless ``analytic``, its scenarios (name, end time, description)."""
    label = model_label(module)
    lines = [f"parameters of {label} (--set NAME=VALUE; default and unit, then the meaning):"]
    rows = []
    for name, entry in module.PARAMETERS.items():
        default, unit, what = entry[0], entry[1], entry[2]
        value = repr(default) if isinstance(default, str) else format_number(default)
        shown = f"{value} {unit}" if has_unit(unit) else value
        bound, note = _bound(module, name, analytic)
        kind = ("flag 0/1" if is_flag(default, unit) else
                "integer" if is_integer(default, unit) else "")
        limits = " ".join(s for s in (kind, bound.text if bound else "") if s)
        if note and note not in what:
            limits = f"{limits}, {note}" if limits else note
        rows.append((name, shown, what, f"[{limits}]" if limits else ""))
    paper = getattr(module, "PAPER_DATA", None) or {}
    scen = [(name, f"t_end = {format_number(sc['t_end'])} s", sc.get("description", ""), "")
            for name, sc in module.SCENARIOS.items()]
    fixed = [(name, format_figure(e[0], e[1]), e[2], "") for name, e in paper.items()]
    w1 = max(len(r[0]) for r in rows + scen + fixed) + 2
    w2 = max(len(r[1]) for r in rows + scen + fixed) + 2

    def table(entries):
        for name, middle, text, tail in entries:
            head = f"  {name:<{w1}}{middle:<{w2}}"
            indent = " " * len(head)
            block = textwrap.wrap(text, width, initial_indent=head,
                                  subsequent_indent=indent) or [head.rstrip()]
            if tail and len(block[-1]) + 1 + len(tail) <= width:
                block[-1] += " " + tail
            elif tail:
                block.append(indent + tail)
            lines.extend(block)

    table(rows)
    if fixed:
        lines.append(f"paper data of {label} (fixed: not parameters, --set does not take them):")
        table(fixed)
    first = next(iter(module.SCENARIOS))
    if not analytic:
        lines.append(f"scenarios of {label} (--scenario NAME; default: {first}):")
        table(scen)
    return "\n".join(lines)


def cmd_models(args) -> int:
    for name, doc, scenarios in model_catalog():
        print(f"{name}: {doc}")
        for sname, sc in scenarios.items():
            print(f"    {sname:<16} {sc.get('description', '')} "
                  f"(t_end = {format_number(sc.get('t_end'))} s)")
    print("`mbs run MODEL --help` lists a model's parameters; `mbs run MODEL --scenario NAME` "
          "runs a scenario.")
    return 0


def print_figures(module: ModuleType, figures: dict) -> None:
    """Print the key figures that fit one line, with the unit and meaning of the model's
    ``FIGURES`` (and :data:`BASE_FIGURES`), numbers to 5 significant digits, None in words."""
    table = {**BASE_FIGURES, **(getattr(module, "FIGURES", None) or {})}
    rows = []
    for key, value in figures.items():
        entry = tuple(table.get(key, ()))
        unit = entry[0] if entry else ""
        absent = entry[2] if len(entry) > 2 else "not reached"
        text = format_figure(value, unit, absent)
        if text is not None:
            rows.append((key, text, entry[1] if len(entry) > 1 else ""))
    if not rows:
        return
    w1 = max(len(r[0]) for r in rows)
    w2 = max(len(r[1]) for r in rows)
    for key, text, what in rows:
        print(f"  {key:<{w1}} = {text:<{w2}}  {what}".rstrip())


def cmd_run(args) -> int:
    module = _load(args.model)
    model_name = model_label(module)
    scenario = _scenario(module, args.scenario)
    sc = module.SCENARIOS[scenario]
    params = resolve_parameters(module, _parse_sets(module, args.set), scenario)
    t_end = args.t_end if args.t_end is not None else sc["t_end"]
    if not np.isfinite(t_end) or not t_end > 0:
        raise UsageError(f"--t-end must be > 0 s and finite, got {t_end}")
    out = Path(args.out) if args.out else Path("out") / model_name / scenario
    problem = run_directory_problem(out)
    if problem is not None:
        raise UsageError(f"cannot write the output directory {str(out)!r}: {problem}")
    interval = args.checkpoint
    if not np.isfinite(interval) or interval < 0:
        raise UsageError(f"--checkpoint must be ≥ 0 s and finite (0: no checkpoints), "
                         f"got {interval}")
    checkpoint = Checkpoint(out / PARTIAL_FILE, interval)
    t_start = time.perf_counter()
    progress = False if args.no_progress else None
    for name, value in (("--rtol", args.rtol), ("--atol", args.atol)):
        if value is not None and not (np.isfinite(value) and value >= 0):
            raise UsageError(f"{name} must be ≥ 0 and finite, got {value}")
    if args.atol is not None and not args.atol > 0:
        raise UsageError(f"--atol must be > 0, got {args.atol}")
    if not (np.isfinite(args.fps) and args.fps > 0):
        raise UsageError(f"--fps must be > 0 and finite, got {args.fps}")
    cm, result, figures = run_scenario(module, scenario, params, t_end, progress=progress,
                                       method=args.method, checkpoint=checkpoint,
                                       rtol=args.rtol, atol=args.atol,
                                       specialise=args.specialise)
    if args.specialise and not result.meta.get("specialised"):
        print(f"[mbs] --specialise: the generic kernels ran instead: "
              f"{result.meta.get('specialise_reason')}", file=sys.stderr)
    interrupted = result.status == INTERRUPTED
    reactions = {}
    for k, name in enumerate(result.reaction_names):
        reactions[name] = float(np.nanmax(np.abs(result.reactions[:, k])))
    moving_base = any(n.startswith("ground_") for n in cm.body_names)
    if moving_base and result.t.size > 1 and not interrupted:
        from ..excitation.ground import base_loads  # the engine is loaded by now

        loads = base_loads(cm, result)
        figures = {**figures,
                   "peak_base_shear": np.abs(loads["shear"]).max(axis=0).tolist(),
                   "peak_overturning_moment": np.abs(loads["moment"]).max(axis=0).tolist()}
    summary = {
        "model": model_name, "scenario": scenario, "parameters": params,
        "n_dof": cm.n_dof, "coordinates": cm.q_names, "t_end": float(result.t[-1]),
        "status": result.status, "message": result.message, "steps": result.nsteps,
        "rhs_evaluations": result.nfev, "rejected_steps": result.nrejected,
        "wall_time": result.wall_time, "total_time": None,
        "peak_reactions": reactions, **figures,
    }
    try:
        # Written into a new directory beside out, which replaces out once all is written.
        with staged_directory(out) as work:
            result.save(work / "result.npz")
            summary["total_time"] = time.perf_counter() - t_start
            files = ["result.npz", "summary.json"]
            if not interrupted:
                files += _extras(module, cm, result, params, scenario, work, args)
            summary["files"] = files
            write_json_atomic(work / "summary.json", summary)
    except OSError as exc:
        kept = (f"; the checkpoint {PARTIAL_FILE} there holds the samples up to "
                f"t = {checkpoint.t:.6g} s" if checkpoint.saves else "")
        print(f"mbs: error: cannot write the output directory {str(out)!r}: {exc}{kept}",
              file=sys.stderr)
        return EXIT_FAILED
    checkpoint.remove()  # gone with the directory that the run's files replaced
    print(f"{model_name}/{scenario}: {result.message}")
    print_figures(module, figures)
    print(f"  wrote {', '.join(files)} to {out}")
    if interrupted:
        skipped = [what for what, skip in (
            ("the key figures", hasattr(module, "summary")),
            ("the base loads", moving_base),
            ("the plots", not args.no_plots and hasattr(module, "plots")),
            ("the viewer", not args.no_viewer)) if skip]
        print(f"mbs: interrupted at t = {result.t[-1]:.6g} s; wrote {', '.join(files)} of the "
              f"samples so far" + (f", skipped {', '.join(skipped)}" if skipped else ""),
              file=sys.stderr)
        return EXIT_INTERRUPTED
    return 0 if result.success else EXIT_FAILED


def _extras(module: ModuleType, cm, result, params: dict, scenario: str, work: Path,
            args) -> list[str]:
    """Write the model's plots and viewer.html of a run into ``work`` (unless ``args`` says
    ``--no-plots``, ``--no-viewer``, or their libraries are missing); their file names."""
    files = []
    if not args.no_plots and hasattr(module, "plots") and result.t.size > 1:
        try:
            import matplotlib  # noqa: F401 (optional dependency)
        except ImportError:
            print("mbs: matplotlib is not installed; skipping plots "
                  "(pip install 'mbs[plot]')", file=sys.stderr)
        else:
            files += [Path(p).name for p in module.plots(result, params, scenario, work)]
    if not args.no_viewer:
        # Imported here: the scene (trimesh, meshcat) adds 0.3-0.45 s to the 1.0-1.4 s
        # of `mbs --help` (measured with python -X importtime); without it, no page.
        try:
            from ..viz.scene import export_result_html
        except ImportError:
            pass
        else:
            export_result_html(cm, result, work / "viewer.html", max_fps=args.fps)
            files.append("viewer.html")
    return files


def cmd_analytic(args) -> int:
    module = _load(args.model)
    if not hasattr(module, "analytic"):
        raise UsageError(f"model {args.model!r} has no analytical model")
    params = resolve_parameters(module, _parse_sets(module, args.set, analytic=True))
    try:
        res = module.analytic(params)
    except ValueError as exc:  # the analytical model's own rules (e.g. a drive with no slope)
        raise UsageError(f"the analytical model of {model_label(module)!r}: {exc}") from None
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


def _formatter(prog: str) -> argparse.HelpFormatter:
    return argparse.RawDescriptionHelpFormatter(prog, max_help_position=30, width=100)


def _text(text: str) -> str:
    """``text`` wrapped to 100 columns (descriptions and epilogs keep their line breaks)."""
    return textwrap.fill(text, 100)


def _build(epilogs: dict[str, str] | None = None):
    """The parser and its sub-parsers by command; ``epilogs`` adds text after a command's
    help (the model's parameters, see :func:`model_help`)."""
    epilogs = epilogs or {}
    p = argparse.ArgumentParser(
        prog="mbs", formatter_class=_formatter,
        description=_text("Flexible-multibody dynamics engine: run the scenarios of a model, "
                          "its analytical results, parameter sweeps, and replay runs in the "
                          "browser."),
        epilog=_text("`mbs models` lists the models and their scenarios; `mbs run MODEL "
                     "--help` lists a model's parameters."))
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    sub.add_parser("models", help="list the models and their scenarios",
                   formatter_class=_formatter)
    run_epilog = epilogs.get("run", _text("`mbs models` lists the models; `mbs run MODEL "
                                          "--help` lists a model's parameters and scenarios."))
    r = sub.add_parser("run", help="simulate a model scenario and write its outputs",
                       formatter_class=_formatter, epilog=run_epilog,
                       description=_text("Simulate one scenario of a model; write "
                                         "result.npz, summary.json, the model's plots and "
                                         "viewer.html to DIR, and print the key figures."))
    r.add_argument("model", metavar="MODEL", help=_MODEL_HELP)
    r.add_argument("--scenario", metavar="NAME",
                   help="the scenario to run (default: the model's first)")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help=_SET_HELP)
    r.add_argument("--t-end", type=float, metavar="T",
                   help="end time of the simulation [s] (default: the scenario's t_end)")
    r.add_argument("--out", metavar="DIR",
                   help="output directory, replaced whole by the run's files once they are "
                        "all written (default: out/MODEL/SCENARIO)")
    r.add_argument("--checkpoint", type=float, default=CHECKPOINT_INTERVAL, metavar="SECONDS",
                   help=f"save the samples so far to DIR/{PARTIAL_FILE} every SECONDS of wall "
                        f"time while the run integrates, so that a killed run leaves them "
                        f"(removed when the run ends; 0: never; default: "
                        f"{CHECKPOINT_INTERVAL:g})")
    r.add_argument("--method", choices=list(METHODS), metavar="METHOD",
                   help=f"the integrator, one of {', '.join(METHODS)} (default: the "
                        f"scenario's, else dopri5)")
    r.add_argument("--rtol", type=float, metavar="R",
                   help=f"relative tolerance of the adaptive methods (default: the scenario's, "
                        f"else {RTOL:g}: engineering accuracy)")
    r.add_argument("--atol", type=float, metavar="A",
                   help=f"absolute tolerance of the adaptive methods (default: the scenario's, "
                        f"else {ATOL:g})")
    r.add_argument("--specialise", action="store_true",
                   help="integrate with the model's specialised right-hand side: straight-line "
                        "code generated for its structure (rigid bodies, closed-form laws; "
                        "dopri5, dop853, rk4), an order of magnitude faster per evaluation on "
                        "small models, compiled once per structure (seconds; cached) on top of "
                        "the generic kernels (default: the generic kernels; a model out of "
                        "scope runs them with a note why)")
    r.add_argument("--no-progress", action="store_true",
                   help="no progress bar on stderr (default: shown on a terminal for runs "
                        "over 2 s)")
    r.add_argument("--no-plots", action="store_true",
                   help="do not write the model's PNG plots (default: written when "
                        "matplotlib is installed)")
    r.add_argument("--no-viewer", action="store_true",
                   help="do not write viewer.html, the replay page (default: written)")
    r.add_argument("--fps", type=float, default=VIEWER_FPS, metavar="F",
                   help=f"frames per second of simulated time in viewer.html: the result is "
                        f"decimated to this rate for the page (default: {VIEWER_FPS:g})")
    a = sub.add_parser("analytic", help="analytical results of a model",
                       formatter_class=_formatter, epilog=epilogs.get("analytic"),
                       description="Print the analytical results of a model for its "
                                   "parameters.")
    a.add_argument("model", metavar="MODEL", help=_MODEL_HELP)
    a.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="set a parameter of the model, in the unit of its table (repeatable; "
                        "default: the model's values)")
    a.add_argument("--json", action="store_true",
                   help="print the results as JSON (default: a text report)")
    v = sub.add_parser("view", help="play a result in the browser (meshcat)",
                       formatter_class=_formatter,
                       description="Replay a run in the browser, or write its page.")
    v.add_argument("path", metavar="DIR_OR_RESULT",
                   help="a run directory (written by mbs run) or its result.npz")
    v.add_argument("--model", metavar="MODEL",
                   help="rebuild the run's model from MODEL: a built-in model's name, a module "
                        "name or a model file, whose code runs (default: the built-in model "
                        "that the result names; a result of another model needs --model)")
    v.add_argument("--html", "--out", dest="html", metavar="FILE",
                   help="write the page to FILE and exit (default: serve it live on "
                        "loopback until Ctrl-C)")
    v.add_argument("--scale", type=float, default=None, metavar="S",
                   help="deformation scale factor [-] (default: automatic, enough to see "
                        "small displacements)")
    v.add_argument("--speed", type=float, default=1.0, metavar="V",
                   help="playback speed [-], 1 = real time (default: 1)")
    s = add_sweep_parser(sub)
    s.formatter_class = _formatter
    s.epilog = epilogs.get("sweep")
    return p, {"run": r, "analytic": a, "sweep": s, "view": v}


def build_parser() -> argparse.ArgumentParser:
    """The ``mbs`` argument parser."""
    return _build()[0]


def _help_epilogs(argv: list[str]) -> dict[str, str]:
    """For ``mbs run MODEL --help`` (also ``analytic``, ``sweep``): the command's epilog
    listing the model's parameters and scenarios (see :func:`model_help`); empty otherwise."""
    if not argv or argv[0] not in _MODEL_COMMANDS or not {"-h", "--help"} & set(argv[1:]):
        return {}
    parser = _build()[1][argv[0]]
    takes_value = {opt for action in parser._actions
                   if action.option_strings and action.nargs != 0
                   for opt in action.option_strings}
    rest = iter(argv[1:])
    for token in rest:
        if token in takes_value:
            next(rest, None)
        elif not token.startswith("-"):
            try:
                return {argv[0]: model_help(load_model(token), argv[0] == "analytic")}
            except ModelLoadError as exc:
                return {argv[0]: _text(f"(cannot list the parameters of {token!r}: {exc})")}
    return {}


def main(argv: list[str] | None = None) -> int:
    """Run the ``mbs`` command ``argv`` (default: the process's arguments); returns the exit
    code: 0, 1 (a failed run), 2 (a usage error) or 130 (interrupted by Ctrl-C, at any phase:
    one line, no traceback)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        parser = _build(_help_epilogs(argv))[0]
        args = parser.parse_args(argv)
        handler = {"models": cmd_models, "run": cmd_run, "analytic": cmd_analytic,
                   "view": cmd_view, "sweep": cmd_sweep}[args.command]
        return handler(args)
    except (UsageError, ModelError) as exc:
        print(f"mbs: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("mbs: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
