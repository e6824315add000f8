"""The scenario runner: from a model module and one of its scenarios to a simulated, summarized
result. ``mbs run``, every case of a sweep and the models' own scripts go through
:func:`run_scenario`."""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from types import ModuleType

from ..base.files import output_directory_problem
from ..core.compiled import CompiledModel
from ..solve.result import Result
from ..solve.simulate import simulate
from .registry import model_label, model_source, resolve_parameters

#: The status of a :class:`mbs.Result` whose simulation was interrupted (Ctrl-C).
INTERRUPTED = 1
#: The files by which a directory is known as the output of a run, which a new run may replace.
RUN_MARKERS = ("summary.json", "result.npz")


def run_directory_problem(path: str | os.PathLike) -> str | None:
    """Why a run cannot write its output directory ``path``, or None when it can; checked
    before the simulation, so that a run is never lost to its output directory.

    The run is written into a new directory beside ``path`` and then replaces it (see
    :func:`mbs.base.files.staged_directory`), so ``path`` must be writable or creatable (see
    :func:`mbs.base.files.output_directory_problem`) and, when it exists, be empty or hold the
    output of an earlier run (one of :data:`RUN_MARKERS` and no sub-directories): a directory
    of other files is not replaced.
    """
    problem = output_directory_problem(path)
    if problem is not None:
        return problem
    target = Path(path)
    if target.is_dir():
        entries = list(target.iterdir())
        if entries and (any(e.is_dir() for e in entries)
                        or not any((target / m).is_file() for m in RUN_MARKERS)):
            return (f"the directory holds files that are not the output of a run (a run "
                    f"replaces the whole directory; none of {', '.join(RUN_MARKERS)} is "
                    f"there, or it has sub-directories)")
    return None


def scenario_name(module: ModuleType, scenario: str | None) -> str:
    """``scenario``, or the model's first scenario when None; an unknown one raises
    ``KeyError`` listing the valid ones."""
    if scenario is None:
        return next(iter(module.SCENARIOS))
    if scenario not in module.SCENARIOS:
        raise KeyError(f"Invalid scenario {scenario!r}. Valid scenarios: "
                       f"{list(module.SCENARIOS)}")
    return scenario


def end_time(module: ModuleType, scenario: str, t_end: float | None) -> float:
    """The end time [s]: ``t_end``, or the scenario's when None; raises ``ValueError`` unless
    it is > 0."""
    t = float(module.SCENARIOS[scenario]["t_end"] if t_end is None else t_end)
    if not t > 0:
        raise ValueError(f"t_end must be > 0 s, got {t}")
    return t


def run_scenario(module: ModuleType, scenario: str, params: Mapping, t_end: float | None = None,
                 progress: bool | None = False,
                 method: str | None = None) -> tuple[CompiledModel, Result, dict]:
    """Build, prepare, compile and simulate one scenario of a model module; summarize it.

    ``params`` are parameter overrides (resolved over the defaults and the scenario's own
    parameters; fully resolved parameters pass through unchanged). The simulation uses the
    scenario's ``t_end`` [s] unless ``t_end`` is given, its ``dt_out``, ``method`` (unless
    ``method`` is given), ``rtol``, ``atol``, ``h`` and ``max_step``. The module's hooks
    ``prepare(model, scenario, params)``, ``sensors(result, params, scenario, compiled)`` and
    ``summary(result, params, scenario)`` are called when present.

    Returns ``(compiled, result, figures)``: the compiled model, the :class:`mbs.Result` (its
    ``meta`` holds the model's short name ``model``, how it was loaded ``model_source`` (what
    :func:`mbs.load_model` takes to load it again: the resolved file of a model loaded from a
    file), the scenario and the parameters) and the summary's key figures (a dict, empty when
    the module has no summary, the result has a single sample or its simulation was
    interrupted: status :data:`INTERRUPTED`, when what is left of the run should end soon).
    """
    scenario = scenario_name(module, scenario)
    sc = module.SCENARIOS[scenario]
    params = resolve_parameters(module, dict(params), scenario)
    t_end = end_time(module, scenario, t_end)
    model = module.build(**params)
    if hasattr(module, "prepare"):
        module.prepare(model, scenario, params)
    compiled = model.compile()
    kw = {"dt_out": sc.get("dt_out"), "method": method or sc.get("method", "dopri5")}
    for key in ("rtol", "atol", "h", "max_step"):
        if key in sc:
            kw[key] = sc[key]
    result = simulate(compiled, t_end, progress=progress, **kw)
    result.meta.update({"model": model_label(module), "model_source": model_source(module),
                        "scenario": scenario, "params": params})
    if hasattr(module, "sensors"):
        result.sensors.update(module.sensors(result, params, scenario, compiled))
    figures = {}
    if hasattr(module, "summary") and result.t.size > 1 and result.status != INTERRUPTED:
        figures = module.summary(result, params, scenario)
    return compiled, result, figures
