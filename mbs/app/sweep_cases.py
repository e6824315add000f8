"""The cases of a parameter sweep: their ids, and running one case or a worker's batch of
cases, from parameters to a flat record (:func:`run_case`, :func:`run_cases`).

A process, worker or not, builds a case's model without its visuals and compiles it reusing
what it found for the previous case of the same model and scenario
(:func:`mbs.core.compiled.recompile`: the compiled entry points when the arrays have the same
layout); a worker's batch of cases of one model, scenario, end time and settings then
integrates in one :func:`mbs.simulate_many` call. The records are those of cases run on their
own. A case that raises, or whose simulation fails, is recorded with its error message; it
never stops the sweep. :mod:`mbs.app.sweep` runs the grid.
"""

from __future__ import annotations

import hashlib
import json
import time
from collections.abc import Mapping, Sequence
from types import ModuleType

import numpy as np

from .registry import MODEL_PACKAGE, load_model, model_source, resolve_parameters
from .runner import (
    end_time,
    finish_scenario,
    prepare_scenario,
    scenario_name,
    simulation_settings,
)
from .sweep_table import (
    RESERVED,
    STATUS_ERROR,
    STATUS_FAILED,
    STATUS_INTERRUPTED,
    STATUS_OK,
)

__all__ = ["ACCURACIES", "canonical_value", "case_id", "check_accuracy", "id_name", "run_case",
           "run_cases"]

#: The accuracy of a sweep's cases: the scenario's ``"sweep"`` settings, or its own.
ACCURACIES = ("sweep", "scenario")


def id_name(module: ModuleType) -> str:
    """The model's name in its case ids: how it is loaded (:func:`model_source`), except that
    a built-in model keeps the name ``models.NAME`` it had before it was installed as
    ``mbs.models.NAME``, so that the sweep directories written then still resume."""
    source = model_source(module)
    if source.startswith(MODEL_PACKAGE + "."):
        return source.split(".", 1)[1]
    return source


def canonical_value(value):
    """A value as it enters the case id and the records: floats for numbers, text otherwise."""
    if isinstance(value, (bool, np.bool_)):
        return float(value)
    if isinstance(value, (int, float, np.integer, np.floating)):
        return float(value)
    if isinstance(value, np.generic):
        return value.item()
    return value if isinstance(value, str) else str(value)


def case_id(model_name: str, scenario: str, params: Mapping, t_end: float) -> str:
    """The stable id of a case: 16 hex digits of the SHA-256 of the model's name (the module
    name, ``models.NAME`` for a built-in model, the resolved path for a model file), the
    scenario, the resolved parameters (numbers as floats) and the end time [s]."""
    key = {
        "model": model_name, "scenario": scenario, "t_end": float(t_end),
        "params": {k: canonical_value(v) for k, v in params.items()},
    }
    text = json.dumps(key, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _scalar_figures(figures: Mapping, taken: set) -> dict:
    """The scalar entries of a summary (numbers, booleans, text, None) as plain Python values;
    a name that clashes with a record key is prefixed with ``summary.``."""
    out = {}
    for k, v in figures.items():
        if isinstance(v, np.generic):
            v = v.item()
        if not (v is None or isinstance(v, (bool, int, float, str))):
            continue
        name = str(k)
        if name in taken:
            name = f"summary.{name}"
        out[name] = v
    return out


#: The compiled model of the last case of each (model, scenario) run in this process, which
#: the next one reuses (:func:`mbs.core.compiled.recompile`); at most ``_REMEMBERED`` kept.
_PREVIOUS: dict = {}
_REMEMBERED = 8


def check_accuracy(accuracy: str) -> None:
    if accuracy not in ACCURACIES:
        raise ValueError(f"Invalid accuracy {accuracy!r}. Valid accuracies: {list(ACCURACIES)}")


def _remember(key: tuple, compiled) -> None:
    """Keep ``compiled`` as the model the next case of ``key`` (model, scenario) reuses."""
    _PREVIOUS[key] = compiled
    while len(_PREVIOUS) > _REMEMBERED:
        _PREVIOUS.pop(next(iter(_PREVIOUS)))


class _Case:
    """One case on its way: its record so far, its module and prepared scenario (None when
    preparing it raised), and when it started (:func:`time.perf_counter`)."""

    def __init__(self, model_name: str, scenario: str | None, params: Mapping,
                 t_end: float | None, accuracy: str):
        self.start = time.perf_counter()
        params = {str(k): canonical_value(v) for k, v in params.items()}
        self.record = {"id": None, "model": model_name, "scenario": scenario, "t_end": t_end,
                       **params}
        self.outcome = {"status": STATUS_ERROR, "message": "", "wall_time": 0.0, "steps": 0}
        self.figures: dict = {}
        self.module = self.prepared = None
        self.wall = 0.0  # time spent on this case outside its own preparation [s]
        try:
            check_accuracy(accuracy)
            module = load_model(model_name)
            scenario = scenario_name(module, scenario)
            t_end = end_time(module, scenario, t_end)
            resolved = resolve_parameters(module, params, scenario)
            source = model_source(module)
            self.record.update(id=case_id(id_name(module), scenario, resolved, t_end),
                               model=source, scenario=scenario, t_end=t_end)
            settings = simulation_settings(module, scenario, sweep=accuracy == "sweep")
            self.key = (source, scenario)
            self.prepared = prepare_scenario(module, scenario, params, t_end,
                                             settings=settings, visuals=False,
                                             previous=_PREVIOUS.pop(self.key, None))
            _remember(self.key, self.prepared.compiled)
            self.module = module
        except Exception as exc:  # a failing case is data, not the end of the sweep
            self.fail(exc)
        self.wall = time.perf_counter() - self.start

    def fail(self, exc: BaseException) -> None:
        self.outcome["status"] = STATUS_ERROR
        self.outcome["message"] = f"{type(exc).__name__}: {exc}"
        self.prepared = None

    def finish(self, result, wall: float) -> None:
        """The case's outcome and figures from its ``result``, simulated in ``wall`` [s]."""
        t0 = time.perf_counter()
        try:
            summary = finish_scenario(self.module, self.prepared, result)
            self.outcome["status"] = {0: STATUS_OK, 1: STATUS_INTERRUPTED}.get(result.status,
                                                                               STATUS_FAILED)
            self.outcome["message"] = str(result.message)
            self.outcome["steps"] = int(result.nsteps)
            self.figures = _scalar_figures(summary, set(self.record) | RESERVED)
        except Exception as exc:
            self.fail(exc)
        self.wall += wall + time.perf_counter() - t0

    def simulate(self) -> None:
        """Simulate the case on its own (:func:`mbs.simulate`)."""
        from ..solve.simulate import simulate  # here: the command line loads numba later

        t0 = time.perf_counter()
        try:
            result = simulate(self.prepared.compiled, self.prepared.t_end, progress=False,
                              **self.prepared.settings)
        except Exception as exc:
            self.fail(exc)
            self.wall += time.perf_counter() - t0
            return
        self.finish(result, time.perf_counter() - t0)

    def as_record(self) -> dict:
        self.outcome["wall_time"] = self.wall
        return {**self.record, **self.outcome, **self.figures}


def run_case(model_name: str, scenario: str | None, params: Mapping,
             t_end: float | None = None, accuracy: str = "scenario") -> dict:
    """Run one case and return its flat record; never raises for a failing case.

    ``accuracy`` "scenario" simulates with the scenario's own settings (what ``mbs run``
    computes), "sweep" with those of its ``"sweep"`` entry (see :mod:`mbs.app.sweep`). The
    model is built without visuals and compiled reusing what the previous case of the same
    model and scenario found in this process; the figures are those of a run on its own.

    The record holds ``id``, ``model``, ``scenario``, ``t_end`` [s], the parameters of
    ``params`` (one key each), ``status`` ("ok", "failed" when the simulation stopped early,
    "interrupted", or "error" when something raised), ``message``, ``wall_time`` [s] (the whole
    case: build, compile, simulate, summarize), ``steps``, and the scalar key figures of the
    module's ``summary()``.
    """
    case = _Case(model_name, scenario, params, t_end, accuracy)
    if case.prepared is not None:
        case.simulate()
    return case.as_record()


#: The settings with which cases run together through :func:`mbs.simulate_many`.
_ENSEMBLE_SETTINGS = {"dt_out", "method", "rtol", "atol", "max_step", "chunks", "accelerations",
                      "specialise", "q0", "v0"}


def _ensemble_key(case: _Case):
    """Cases of equal keys integrate in one :func:`mbs.simulate_many` call; None: on its own
    (a method or setting that only :func:`mbs.simulate` has)."""
    from ..solve.ensemble import ENSEMBLE_METHODS

    kw = case.prepared.settings
    if kw.get("method") not in ENSEMBLE_METHODS or set(kw) - _ENSEMBLE_SETTINGS:
        return None
    fixed = tuple(sorted((k, v) for k, v in kw.items() if k not in ("q0", "v0")))
    return case.key, case.prepared.t_end, fixed


def run_cases(batch: Sequence[tuple], accuracy: str = "scenario") -> list[dict]:
    """Run the cases of ``batch`` (tuples ``(model, scenario, params, t_end)``, the arguments
    of :func:`run_case`) in this process; their records, in order, each as :func:`run_case`
    gives it. The task that a sweep hands to a worker process or a dask worker. Cases of one
    model, scenario, end time and settings, integrated by dopri5 or dop853, run together in
    one :func:`mbs.simulate_many` call (one numba call for all of them, the same steps as
    their single runs); the others one by one."""
    from ..solve.ensemble import simulate_many

    cases = [_Case(*args, accuracy=accuracy) for args in batch]
    together: dict = {}
    for case in cases:
        if case.prepared is None:
            continue
        key = _ensemble_key(case)
        if key is None:
            case.simulate()
        else:
            together.setdefault(key, []).append(case)
    for members in together.values():
        kw = {k: v for k, v in members[0].prepared.settings.items() if k not in ("q0", "v0")}
        states = {k: [c.prepared.settings.get(k) for c in members] for k in ("q0", "v0")}
        try:
            results = simulate_many([c.prepared.compiled for c in members],
                                    members[0].prepared.t_end, progress=False,
                                    **{k: v for k, v in states.items()
                                       if any(s is not None for s in v)}, **kw)
        except Exception as exc:
            for case in members:
                case.fail(exc)
            continue
        for case, result in zip(members, results, strict=True):
            case.finish(result, result.wall_time)
    return [case.as_record() for case in cases]
