"""The scenario runner: from a model module and one of its scenarios to a simulated, summarized
result. ``mbs run``, every case of a sweep and the models' own scripts go through
:func:`run_scenario`."""

from __future__ import annotations

import inspect
import os
import sys
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from ..base.files import output_directory_problem
from ..solve.result import Result
from .registry import model_label, model_source, resolve_parameters

if TYPE_CHECKING:  # the engine loads on the first run, not with the command line
    from ..core.compiled import CompiledModel

#: The status of a :class:`mbs.Result` whose simulation was interrupted (Ctrl-C), or of the
#: partial result of a checkpoint (its ``meta["partial"]`` is True).
INTERRUPTED = 1
#: The checkpoint of a run in progress, in its output directory (see :class:`Checkpoint`).
PARTIAL_FILE = "result.partial.npz"
#: The files by which a directory is known as the output of a run, which a new run may replace.
RUN_MARKERS = ("summary.json", "result.npz", PARTIAL_FILE)
#: The simulation settings a scenario may give (besides ``t_end``), and that its ``"sweep"``
#: entry may override for the runs of a parameter sweep (see :func:`simulation_settings`).
SETTINGS = ("dt_out", "method", "rtol", "atol", "h", "max_step", "chunks", "accelerations",
            "specialise")
#: A checkpoint waits at least this many times as long as its last save took [-], so that
#: saving the samples of a long run takes at most about 1/10 of its time.
CHECKPOINT_COST_RATIO = 10.0


class Checkpoint:
    """The periodic checkpoint of a run: ``simulate(..., on_samples=checkpoint)`` saves the
    samples computed so far to ``path`` (a partial :class:`mbs.Result`, status 1 and
    ``meta["partial"]`` True, with the run's metadata) every ``interval`` seconds of wall time
    [s], the first once ``interval`` has passed since :meth:`start` (a shorter run saves none),
    each written atomically (a temporary file, fsynced, renamed:
    :func:`mbs.base.files.write_atomic`). So a run that is killed (``kill -9``, a power cut)
    leaves the samples of its last checkpoint, which ``Result.load`` and ``mbs view`` read.
    ``interval`` 0 saves none; :meth:`start` still removes the checkpoint of an earlier run.

    The next save waits at least :data:`CHECKPOINT_COST_RATIO` times as long as the last one
    took. A save that fails (``OSError``: disk full, directory gone) is reported on stderr once
    and ends the checkpoints of the run, not the run.
    """

    def __init__(self, path: str | os.PathLike, interval: float):
        self.path = Path(path)
        self.interval = float(interval)
        if not 0.0 <= self.interval < float("inf"):
            raise ValueError(f"checkpoint interval must be ≥ 0 s and finite, got {interval}")
        self.meta: dict = {}
        self.saves = 0
        self.t: float | None = None
        self.failed = False
        self._next = float("inf")

    @property
    def active(self) -> bool:
        """Whether it saves at all (``interval`` > 0)."""
        return self.interval > 0.0

    def start(self, meta: Mapping) -> None:
        """Start a run with metadata ``meta`` (model, scenario, parameters), which every partial
        result records: the first save once ``interval`` has passed from now. A checkpoint that
        an earlier run left at ``path`` (it was killed) is removed first, and stderr says so:
        the run starts clean."""
        self._remove_earlier()
        self.meta = dict(meta)
        self.saves, self.t, self.failed = 0, None, False
        self._next = time.monotonic() + self.interval if self.active else float("inf")

    def _remove_earlier(self) -> None:
        if not self.path.is_file():
            return
        try:
            with np.load(self.path, allow_pickle=False) as z:
                reached = f"its samples up to t = {float(z['t'][-1]):.6g} s"
        except Exception:  # numpy/zip raise many types for a damaged file; it goes anyway
            reached = "unreadable"
        try:
            self.path.unlink()
        except OSError as exc:
            print(f"mbs: cannot remove the partial result of an earlier run "
                  f"{str(self.path)!r}: {exc}", file=sys.stderr)
            return
        print(f"mbs: replacing the partial result of an earlier run that did not finish "
              f"({self.path}, {reached})", file=sys.stderr)

    def __call__(self, t: float, samples: Callable[[], Result]) -> None:
        """The ``on_samples`` hook of :func:`mbs.simulate`: save ``samples()`` when due."""
        if self.failed or time.monotonic() < self._next:
            return
        began = time.monotonic()
        result = samples()
        result.meta.update(self.meta)
        try:
            result.save(self.path)
        except OSError as exc:
            self.failed = True
            print(f"mbs: cannot write the checkpoint {str(self.path)!r}: {exc}; no more "
                  f"checkpoints in this run", file=sys.stderr)
            return
        self.saves += 1
        self.t = float(result.t[-1])
        took = time.monotonic() - began
        self._next = time.monotonic() + max(self.interval, CHECKPOINT_COST_RATIO * took)

    def remove(self) -> None:
        """Delete the checkpoint file, if there is one."""
        self.path.unlink(missing_ok=True)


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


def simulation_settings(module: ModuleType, scenario: str, sweep: bool = False) -> dict:
    """The keyword arguments of :func:`mbs.simulate` for a run of ``scenario``: its ``dt_out``
    [s], ``method`` (default "dopri5"), and ``rtol``, ``atol``, ``h`` [s], ``max_step`` [s],
    ``chunks``, ``accelerations`` (False: the samples' q̈ and reactions are not evaluated,
    for runs whose figures do not need them), ``specialise`` (True: the model's specialised
    right-hand side, :mod:`mbs.core.specialise`) when it gives them. With ``sweep`` the scenario's
    ``"sweep"`` entry, when there is one (a dict of the same keys), overrides them: the
    accuracy and the output sampling that the figures of a parameter sweep need (e.g. a
    looser ``rtol`` and a sparser ``dt_out`` than a run that is looked at). An unknown key in
    that entry raises ``ValueError`` naming it."""
    sc = module.SCENARIOS[scenario]
    kw = {"dt_out": sc.get("dt_out"), "method": sc.get("method", "dopri5")}
    kw.update({k: sc[k] for k in SETTINGS[2:] if k in sc})
    if sweep and sc.get("sweep") is not None:
        extra = sc["sweep"]
        unknown = sorted(set(extra) - set(SETTINGS))
        if unknown:
            raise ValueError(f"scenario {scenario!r}: unknown sweep settings {unknown}. "
                             f"Valid settings: {list(SETTINGS)}")
        kw.update(extra)
    return kw


def _takes_visuals(module: ModuleType) -> bool:
    """Whether the model's ``build`` takes the keyword ``visuals`` (False: build no visuals)."""
    try:
        return "visuals" in inspect.signature(module.build).parameters
    except (TypeError, ValueError):  # a builtin or a callable without a signature
        return False


def run_scenario(module: ModuleType, scenario: str, params: Mapping, t_end: float | None = None,
                 progress: bool | None = False, method: str | None = None,
                 checkpoint: Checkpoint | None = None, settings: Mapping | None = None,
                 visuals: bool = True, previous: CompiledModel | None = None,
                 rtol: float | None = None, atol: float | None = None,
                 specialise: bool = False) -> tuple[CompiledModel, Result, dict]:
    """Build, prepare, compile and simulate one scenario of a model module; summarize it.

    ``params`` are parameter overrides (resolved over the defaults and the scenario's own
    parameters; fully resolved parameters pass through unchanged). The simulation uses the
    scenario's ``t_end`` [s] unless ``t_end`` is given, and its settings
    (:func:`simulation_settings`: ``dt_out``, ``method``, ``rtol``, ``atol``, ``h``,
    ``max_step``; without them :func:`mbs.simulate`'s defaults), each overridden by
    ``settings`` (a dict of those keys, e.g. ``simulation_settings(module, scenario,
    sweep=True)``) and then by ``method``, ``rtol`` and ``atol`` when given; ``specialise``
    runs the model's specialised right-hand side (``simulate(..., specialise=True)``). The
    module's hooks
    ``prepare(model, scenario, params)``, ``initial_state(compiled, params, scenario) -> (q0,
    v0)``, ``sensors(result, params, scenario, compiled)`` and
    ``summary(result, params, scenario)`` are called when present. A ``checkpoint``
    (:class:`Checkpoint`) saves the samples of the simulation periodically while it runs, with
    the metadata below (no sensors).

    ``visuals=False`` builds the model without its visual geometry when the model's ``build``
    takes the keyword ``visuals`` (a run that is not looked at, e.g. a sweep's case; the
    results are the same). ``previous``, a compiled model of an earlier run of the same model
    in this process, lets the new one reuse its compiled entry points when the arrays have the
    same layout (:func:`mbs.core.compiled.recompile`; the results are the same).

    Returns ``(compiled, result, figures)``: the compiled model, the :class:`mbs.Result` (its
    ``meta`` holds the model's short name ``model``, how it was loaded ``model_source`` (what
    :func:`mbs.load_model` takes to load it again: the resolved file of a model loaded from a
    file), the scenario and the parameters) and the summary's key figures (a dict, empty when
    the module has no summary, the result has a single sample or its simulation was
    interrupted: status :data:`INTERRUPTED`, when what is left of the run should end soon).
    """
    from ..solve.simulate import simulate  # here: `mbs --help` answers before numba loads

    case = prepare_scenario(module, scenario, params, t_end, method=method, settings=settings,
                            visuals=visuals, previous=previous, rtol=rtol, atol=atol,
                            specialise=specialise)
    if checkpoint is not None:
        checkpoint.start(case.meta)
    hook = checkpoint if checkpoint is not None and checkpoint.active else None
    result = simulate(case.compiled, case.t_end, progress=progress, on_samples=hook,
                      **case.settings)
    return case.compiled, result, finish_scenario(module, case, result)


class PreparedCase(NamedTuple):
    """A scenario ready to simulate (:func:`prepare_scenario`): the compiled model, the end
    time [s], the keyword arguments of :func:`mbs.simulate` (its initial state ``q0``, ``v0``
    among them when the model's ``initial_state`` hook gives one), the resolved parameters,
    the scenario's name and the result's metadata."""

    compiled: CompiledModel
    t_end: float
    settings: dict
    params: dict
    scenario: str
    meta: dict


def prepare_scenario(module: ModuleType, scenario: str | None, params: Mapping,
                     t_end: float | None = None, *, method: str | None = None,
                     settings: Mapping | None = None, visuals: bool = True,
                     previous: CompiledModel | None = None, rtol: float | None = None,
                     atol: float | None = None, specialise: bool = False) -> PreparedCase:
    """The first half of :func:`run_scenario` (same arguments): build, prepare and compile the
    model, and find its simulation settings and initial state; nothing is simulated."""
    # imported here: `mbs --help` and the argument checks answer before numba loads
    from ..core.compiled import recompile

    scenario = scenario_name(module, scenario)
    params = resolve_parameters(module, dict(params), scenario)
    t_end = end_time(module, scenario, t_end)
    kw = simulation_settings(module, scenario)
    if settings:
        unknown = sorted(set(settings) - set(SETTINGS))
        if unknown:
            raise ValueError(f"unknown simulation settings {unknown}. "
                             f"Valid settings: {list(SETTINGS)}")
        kw.update(settings)
    if method:
        kw["method"] = method
    for key, value in (("rtol", rtol), ("atol", atol)):
        if value is not None:
            kw[key] = value
    if specialise:
        kw["specialise"] = True
    if visuals or not _takes_visuals(module):
        model = module.build(**params)
    else:
        model = module.build(**params, visuals=False)
    if hasattr(module, "prepare"):
        module.prepare(model, scenario, params)
    compiled = model.compile() if previous is None else recompile(previous, model)
    meta = {"model": model_label(module), "model_source": model_source(module),
            "scenario": scenario, "params": params}
    if hasattr(module, "initial_state"):  # e.g. a static equilibrium to start from
        kw["q0"], kw["v0"] = module.initial_state(compiled, params, scenario)
    return PreparedCase(compiled, t_end, kw, params, scenario, meta)


def finish_scenario(module: ModuleType, case: PreparedCase, result: Result) -> dict:
    """The second half of :func:`run_scenario`: the case's metadata, the module's ``sensors``
    into ``result``, and the key figures of its ``summary`` (returned; empty when the module
    has none, the result has a single sample or its simulation was interrupted)."""
    result.meta.update(case.meta)
    if hasattr(module, "sensors"):
        result.sensors.update(module.sensors(result, case.params, case.scenario,
                                             case.compiled))
    if hasattr(module, "summary") and result.t.size > 1 and result.status != INTERRUPTED:
        return module.summary(result, case.params, case.scenario)
    return {}
