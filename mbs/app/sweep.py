"""Parameter sweeps: run one scenario of a model over a grid of parameter values, in parallel.

    mbs sweep MODEL --grid KEY=START:STOP:N [--grid KEY=v1,v2,...] [--scenario NAME]
              [--t-end T] [--workers N] [--scheduler ADDRESS] [--out DIR] [--figure NAME]
              [--accuracy sweep|scenario]

The grid is full factorial (the last key varies fastest). Every case has a stable id, a hash of
the model, the scenario, the resolved parameters and the end time, so that a sweep interrupted
part-way resumes where it stopped: the finished cases are appended, one JSON line each, to
``DIR/cases.jsonl`` as they come in, and a re-run with the same ``DIR`` runs only the ids that
are not there. One sweep at a time runs in a ``DIR``: it holds the lock file
``DIR/sweep.lock`` (its process id) while it runs, and a second one is refused at once. At the
end ``DIR/sweep.csv`` holds one row per case (in case order) and ``DIR/sweep.png`` a map of one
key figure over the grid (:mod:`mbs.app.sweep_table`).

A sweep streams: the cases are made as they are handed out, a record is written to the cases
file as it arrives and is not kept, and the table and the map are written from the cases file
at the end, so that its memory does not grow with the number of cases (beyond about a hundred
bytes a case for its id). :func:`run_sweep` is that; :func:`sweep` also returns all records.

Accuracy: each case runs with the settings of the scenario's ``"sweep"`` entry, when it has
one (``accuracy="sweep"``, the default: e.g. a looser ``rtol`` and a sparser ``dt_out``, what
the figures of a sweep need; see :func:`mbs.app.runner.simulation_settings`), or with the
scenario's own (``accuracy="scenario"``: what ``mbs run`` computes). The case id does not hash
the accuracy: a directory resumed with the other one mixes the two.

Cases run locally in a :class:`concurrent.futures.ProcessPoolExecutor` (spawn start method,
kept for the next sweep of the process and ended with it, see :mod:`mbs.app.workers`), or on a
``dask.distributed`` cluster given by its scheduler address or a ``distributed.Client``, in
batches of a few cases, a bounded number in flight. A batch runs through
:func:`~mbs.app.sweep_cases.run_cases` (:mod:`mbs.app.sweep_cases`: each case prepared as
``mbs run`` prepares it, :func:`mbs.app.runner.prepare_scenario`, reusing the compiled model of
the case before; the batch integrated in one :func:`mbs.simulate_many` call; the results those
of cases run on their own; a case that raises or fails is a record with its message and never
stops the sweep). The map plots the figure that the model's ``SUMMARY_KEYS`` names (see
:mod:`mbs.app.registry`).
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import sys
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType

import numpy as np

from ..base.files import (
    DirectoryLock,
    DirectoryLockedError,
    output_directory_problem,
)
from .registry import (
    ModelLoadError,
    load_model,
    model_label,
    model_source,
    resolve_parameters,
    summary_keys,
)
from .runner import (
    end_time,
    run_scenario,
    scenario_name,
    simulation_settings,
)
from .sweep_cases import (
    ACCURACIES,
    canonical_value,
    case_id,
    check_accuracy,
    id_name,
    run_case,
    run_cases,
)
from .sweep_table import (
    STATUS_ERROR,
    STATUS_FAILED,
    STATUS_INTERRUPTED,
    STATUS_OK,
    CasesLog,
    FigureNames,
    Progress,
    columns_of,
    figure_names,
    have_matplotlib,
    map_axes,
    map_point,
    pick_figure,
    plot_map,
    plot_sweep,
    stored_offsets,
    table_columns,
    write_rows,
    write_table,
)
from .usage import EXIT_FAILED, UsageError, parse_value
from .workers import stream_dask, stream_pool

__all__ = ["ACCURACIES", "CASES_FILE", "LOCK_FILE", "MAX_CASES", "PLOT_FILE", "STATUS_ERROR",
           "STATUS_FAILED", "STATUS_INTERRUPTED", "STATUS_OK", "TABLE_FILE", "SweepReport",
           "add_sweep_parser", "case_id", "cases", "cmd_sweep", "figure_names", "parse_grid",
           "plot_sweep", "run_case", "run_cases", "run_scenario", "run_sweep", "sweep",
           "table_columns", "write_table"]

#: The file of finished cases (one JSON record per line) inside a sweep's output directory.
CASES_FILE = "cases.jsonl"
#: The table of all cases, one row per case, in case order.
TABLE_FILE = "sweep.csv"
#: The map plot of one key figure over the grid.
PLOT_FILE = "sweep.png"
#: The lock file of a running sweep (its process id): one sweep at a time in a directory.
LOCK_FILE = "sweep.lock"
#: The most cases in a batch handed to a worker (fewer when the sweep is small: about eight
#: batches per worker); the cases of a batch whose worker dies are all retried on resume.
MAX_BATCH = 16
#: The most failed cases a :class:`SweepReport` lists.
MAX_LISTED = 20


# ------------------------------------------------------------------------------------------
# grid and cases


def _parse_scalar(text: str):
    """A grid value: true/false as 1/0, a number, or the stripped text (as ``--set`` parses)."""

    value = parse_value(text)
    return value.strip() if isinstance(value, str) else value


#: The most cases a sweep takes (the product of the grid's sizes), checked before any case is
#: made; a larger study is several sweeps, or this constant raised.
MAX_CASES = 1_000_000


def parse_grid(items: Sequence[str]) -> dict[str, np.ndarray]:
    """Parse grid items ``KEY=START:STOP:N`` (N values by ``numpy.linspace``, ends included) or
    ``KEY=v1,v2,...`` (a list; numbers, true/false, or text) into name → 1-D array of values.

    Keys keep the order of ``items``. Raises ``ValueError`` naming the item that does not parse,
    repeats a key, gives a value twice (two cases would be the same case), or makes the grid
    larger than :data:`MAX_CASES` cases.
    """
    grid: dict[str, np.ndarray] = {}
    for item in items:
        if not isinstance(item, str) or "=" not in item:
            raise ValueError(f"grid item {item!r}: expected KEY=START:STOP:N or KEY=v1,v2,...")
        key, text = (s.strip() for s in item.split("=", 1))
        if not key:
            raise ValueError(f"grid item {item!r}: the parameter name is empty")
        if key in grid:
            raise ValueError(f"grid item {item!r}: parameter {key!r} is already in the grid")
        if ":" in text:
            parts = text.split(":")
            if len(parts) != 3:
                raise ValueError(f"grid item {item!r}: a range is START:STOP:N, got {text!r}")
            try:
                start, stop = float(parts[0]), float(parts[1])
            except ValueError:
                raise ValueError(f"grid item {item!r}: START and STOP must be numbers, "
                                 f"got {parts[0]!r} and {parts[1]!r}") from None
            try:
                n = int(parts[2])
            except ValueError:
                raise ValueError(f"grid item {item!r}: N must be a whole number, "
                                 f"got {parts[2]!r}") from None
            if not (math.isfinite(start) and math.isfinite(stop)):
                raise ValueError(f"grid item {item!r}: START and STOP must be finite")
            if n < 1:
                raise ValueError(f"grid item {item!r}: N must be ≥ 1, got {n}")
            if n > MAX_CASES:
                raise ValueError(f"grid item {item!r}: N = {n} is more than the {MAX_CASES} cases "
                                 "a sweep takes (mbs.app.sweep.MAX_CASES)")
            values = np.linspace(start, stop, n)
        else:
            texts = [s.strip() for s in text.split(",")]
            if any(not s for s in texts):
                raise ValueError(f"grid item {item!r}: empty value in the list {text!r}")
            parsed = [_parse_scalar(s) for s in texts]
            numeric = [isinstance(v, float) for v in parsed]
            if any(numeric) and not all(numeric):
                raise ValueError(f"grid item {item!r}: the list mixes numbers and text")
            if all(numeric) and not all(math.isfinite(v) for v in parsed):
                raise ValueError(f"grid item {item!r}: values must be finite")
            values = np.array(parsed, dtype=float if all(numeric) else str)
        if len(set(values.tolist())) != values.size:
            raise ValueError(f"grid item {item!r}: a value appears more than once")
        grid[key] = values
        size = math.prod(v.size for v in grid.values())
        if size > MAX_CASES:
            raise ValueError(f"the grid up to {key!r} has {size} cases, more than the {MAX_CASES} "
                             "a sweep takes (mbs.app.sweep.MAX_CASES); split the study")
    return grid


def _module(model: str | ModuleType) -> ModuleType:
    return load_model(model) if isinstance(model, str) else model


def cases(model: str | ModuleType, grid: Mapping[str, Sequence], scenario: str | None = None,
          t_end: float | None = None) -> list[dict]:
    """The full-factorial cases of ``grid`` for ``model`` (a name or module), last key fastest.

    Each case is a dict with ``index`` (its place in the sweep), ``id`` (see :func:`case_id`),
    ``model`` (what loads the model in a worker: see :func:`mbs.app.registry.model_source`;
    a model file must be at that path on every worker), ``scenario`` (default: the model's
    first), ``t_end`` [s] (default: the scenario's) and ``params`` (the grid values of this
    case). Raises ``KeyError`` for an unknown scenario and ``ValueError`` for an unknown
    parameter, an empty or non 1-D list of values, two cases that would be the same, or more
    than :data:`MAX_CASES` cases.
    """
    module = _module(model)
    scenario = scenario_name(module, scenario)
    t_end = end_time(module, scenario, t_end)
    out = []
    seen = set()
    for case in _iter_cases(module, grid, scenario, t_end):
        if case["id"] in seen:
            raise ValueError(f"grid gives the case {case['params']} more than once")
        seen.add(case["id"])
        out.append(case)
    return out


def _iter_cases(module: ModuleType, grid: Mapping[str, Sequence], scenario: str,
                t_end: float) -> Iterator[dict]:
    """The cases of :func:`cases` one at a time (the grid checked before the first), without
    the check that no two are the same."""
    keys = list(grid)
    columns = []
    for key in keys:
        if key not in module.PARAMETERS:
            raise ValueError(f"Invalid grid parameter {key!r}. Valid parameters: "
                             f"{list(module.PARAMETERS)}")
        values = np.asarray(grid[key])
        if values.ndim != 1 or values.size == 0:
            raise ValueError(f"grid values of {key!r} must be a non-empty 1-D list, "
                             f"got shape {values.shape}")
        columns.append([canonical_value(v) for v in values.tolist()])
    size = math.prod(len(c) for c in columns)
    if size > MAX_CASES:
        raise ValueError(f"the grid has {size} cases, more than the {MAX_CASES} a sweep takes "
                         "(mbs.app.sweep.MAX_CASES); split the study")
    return _generate(module, keys, columns, scenario, t_end)


def _generate(module: ModuleType, keys: list, columns: list, scenario: str,
              t_end: float) -> Iterator[dict]:
    name, source = id_name(module), model_source(module)
    for index, combo in enumerate(itertools.product(*columns)):
        params = dict(zip(keys, combo, strict=True))
        resolved = resolve_parameters(module, params, scenario)
        yield {"index": index, "id": case_id(name, scenario, resolved, t_end),
               "model": source, "scenario": scenario, "t_end": t_end, "params": params}


# ------------------------------------------------------------------------------------------
# the sweep


def _lost(case: dict, exc: BaseException | None) -> dict:
    """The record of a case whose worker did not return (not stored: it runs again on resume)."""
    why = f"{type(exc).__name__}: {exc}" if exc is not None else "unknown cause"
    if isinstance(exc, BrokenProcessPool):
        why += (" (a case crashed its worker process, or, with the spawn start method, the "
                "main script is not importable or does not guard its code with "
                "`if __name__ == \"__main__\":`)")
    return {"id": case["id"], "model": case["model"], "scenario": case["scenario"],
            "t_end": case["t_end"], **case["params"], "status": STATUS_ERROR,
            "message": f"the worker did not return a result: {why}",
            "wall_time": 0.0, "steps": 0, "_lost": True}


def _default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover (not Linux)
        return os.cpu_count() or 1


def _batches(pending: Iterator[dict], size: int, accuracy: str) -> Iterator[tuple]:
    """Tasks of :func:`run_cases`: ``(cases, (arguments, accuracy))`` of up to ``size`` cases."""
    while True:
        batch = list(itertools.islice(pending, size))
        if not batch:
            return
        args = [(c["model"], c["scenario"], c["params"], c["t_end"]) for c in batch]
        yield batch, (args, accuracy)


def _batch_size(n_pending: int, slots: int) -> int:
    return max(1, min(MAX_BATCH, math.ceil(n_pending / (8 * max(1, slots)))))


@dataclass
class SweepReport:
    """What a sweep did: ``n_cases``, ``n_ok`` (cases with status "ok"), ``n_resumed`` (found
    in the cases file), ``n_lost`` (whose worker did not return: not stored, run again on
    resume), ``failures`` (the records of the first :data:`MAX_LISTED` cases that are not ok,
    in case order with an output directory, else in the order they came), ``figure`` (the
    figure mapped, or None) and ``out`` (the output directory, or None). :meth:`records`
    reads all records back in case order."""

    n_cases: int
    n_ok: int = 0
    n_resumed: int = 0
    n_lost: int = 0
    failures: list = field(default_factory=list)
    figure: str | None = None
    out: Path | None = None
    _index: dict = field(default_factory=dict, repr=False)
    _stored: dict = field(default_factory=dict, repr=False)
    _lost: dict = field(default_factory=dict, repr=False)

    def records(self) -> Iterator[dict]:
        """All records in case order, read one at a time from the cases file (and, for cases
        whose worker did not return, from memory); needs an output directory."""
        if self.out is None:
            raise ValueError("the sweep had no output directory: its records were not kept")
        path = self.out / CASES_FILE
        with open(path, "rb") if self._stored else _NoFile() as f:
            for cid in self._index:
                if cid in self._stored:
                    f.seek(self._stored[cid])
                    yield json.loads(f.readline())
                else:
                    yield self._lost[cid]


class _NoFile:
    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        return None


def _index_cases(module: ModuleType, grid: Mapping[str, Sequence], scenario: str,
                 t_end: float) -> dict[str, int]:
    """Case id → case number, in case order; ``ValueError`` as :func:`cases` raises."""
    index: dict[str, int] = {}
    for case in _iter_cases(module, grid, scenario, t_end):
        if case["id"] in index:
            raise ValueError(f"grid gives the case {case['params']} more than once")
        index[case["id"]] = case["index"]
    return index


def run_sweep(model: str | ModuleType, grid: Mapping[str, Sequence], scenario: str | None = None,
              t_end: float | None = None, workers: int | None = None, scheduler=None,
              out: str | os.PathLike | None = None, progress: bool = True,
              figure: str | None = None, accuracy: str = "sweep",
              on_record: Callable[[dict], None] | None = None,
              plot: bool = True) -> SweepReport:
    """Run ``scenario`` of ``model`` for every case of ``grid`` (see :func:`cases`), streaming:
    each record goes to ``out/cases.jsonl`` and to ``on_record(record)`` as it arrives, and is
    not kept; returns a :class:`SweepReport`. The arguments are those of :func:`sweep`."""
    module = _module(model)
    scenario = scenario_name(module, scenario)
    t_end = end_time(module, scenario, t_end)
    check_accuracy(accuracy)
    if workers is not None and workers < 0:
        raise ValueError(f"workers must be ≥ 0, got {workers}")
    simulation_settings(module, scenario, sweep=True)  # an unknown setting: before any case
    index = _index_cases(module, grid, scenario, t_end)
    report = SweepReport(n_cases=len(index), out=None if out is None else Path(out),
                         _index=index)
    if out is None:
        _run(module, grid, scenario, t_end, workers, scheduler, progress, accuracy, on_record,
             report)
        return report
    with DirectoryLock(out, LOCK_FILE):
        _run(module, grid, scenario, t_end, workers, scheduler, progress, accuracy, on_record,
             report)
        _write_outputs(module, grid, scenario, figure, progress, report, plot)
    return report


def _run(module: ModuleType, grid: Mapping[str, Sequence], scenario: str, t_end: float,
         workers: int | None, scheduler, progress: bool, accuracy: str, on_record,
         report: SweepReport) -> None:
    """Run the cases not in the cases file; fill ``report``."""
    outdir = report.out
    if outdir is not None:
        report._stored = stored_offsets(outdir / CASES_FILE, report._index)
    stored, lost = report._stored, report._lost
    report.n_resumed = len(stored)
    n_pending = report.n_cases - report.n_resumed
    if progress and report.n_resumed:
        sys.stderr.write(f"[mbs] sweep: resuming, {report.n_resumed} of {report.n_cases} cases "
                         f"already in {outdir / CASES_FILE}\n")
    pending = (c for c in _iter_cases(module, grid, scenario, t_end) if c["id"] not in stored)
    bar = Progress(progress, report.n_cases, report.n_resumed)
    log = CasesLog(outdir / CASES_FILE) if outdir is not None and n_pending else None

    def finish(case: dict, rec: dict) -> None:
        rec["id"] = case["id"]
        if rec.pop("_lost", False) or rec.get("status") == STATUS_INTERRUPTED:
            report.n_lost += 1
            lost[case["id"]] = rec
        elif log is not None:
            stored[case["id"]] = log.write(rec)
        if outdir is None:
            report.n_ok += rec.get("status") == STATUS_OK
            if rec.get("status") != STATUS_OK and len(report.failures) < MAX_LISTED:
                report.failures.append(rec)
        if on_record is not None:
            on_record(rec)
        bar.update(rec)

    def on_result(batch, records, exc) -> None:
        if exc is not None:
            records = [_lost(c, exc) for c in batch]
        for c, rec in zip(batch, records, strict=True):
            finish(c, rec)

    try:
        if not n_pending:
            bar.update(None)
        elif scheduler is not None:
            _run_dask(pending, scheduler, accuracy, n_pending, on_result)
        elif workers == 0:  # in this process, a batch of cases at a time (run_cases)
            for batch, args in _batches(pending, _batch_size(n_pending, 1), accuracy):
                records = run_cases(*args)
                on_result(batch, records, None)
                if any(r.get("status") == STATUS_INTERRUPTED for r in records):
                    raise KeyboardInterrupt  # Ctrl-C reached a simulation: end the sweep
        else:
            n = min(workers or _default_workers(), n_pending)
            stream_pool(run_cases, _batches(pending, _batch_size(n_pending, n), accuracy), n,
                        on_result)
    finally:
        if log is not None:
            log.close()
    if report.n_lost and progress:
        sys.stderr.write(f"[mbs] sweep: {report.n_lost} cases did not complete; run the sweep "
                         f"again with the same output directory to retry them\n")


def _run_dask(pending: Iterator[dict], scheduler, accuracy: str, n_pending: int,
              on_result) -> None:
    try:  # dask is an optional dependency
        from distributed import Client
    except ImportError:
        raise ImportError("a dask scheduler needs dask.distributed: "
                          "pip install 'mbs[dask]'") from None
    own = not isinstance(scheduler, Client)
    client = Client(scheduler) if own else scheduler
    try:
        slots = sum(client.nthreads().values())
        stream_dask(client, run_cases, _batches(pending, _batch_size(n_pending, slots),
                                                accuracy), on_result)
    finally:
        if own:
            client.close()


def _write_outputs(module: ModuleType, grid: Mapping[str, Sequence], scenario: str,
                   figure: str | None, progress: bool, report: SweepReport,
                   plot: bool = True) -> None:
    """The table and (with ``plot``) the map, from the cases file in case order (two passes);
    the counts and failures of ``report``. An unknown ``figure`` raises ``ValueError`` once
    the table is written."""
    outdir, keys = report.out, list(grid)
    found = FigureNames(keys)
    report.n_ok, report.failures = 0, []
    for rec in report.records():
        found.add(rec)
        if rec.get("status") == STATUS_OK:
            report.n_ok += 1
        elif len(report.failures) < MAX_LISTED:
            report.failures.append(rec)
    mapped = plot and have_matplotlib() and map_axes(grid) is not None
    preferred, mark = summary_keys(module)
    problem = None
    if mapped:
        try:
            report.figure = pick_figure(found, figure, preferred)
        except ValueError as exc:
            problem = exc
    points = np.full((report.n_cases if report.figure else 0, 3), np.nan)

    def rows() -> Iterator[tuple[int, dict]]:
        for n, rec in enumerate(report.records()):
            if report.figure:
                points[n] = map_point(rec, report.figure, mark)
            yield n, rec

    write_rows(rows(), columns_of(keys, found.names), outdir / TABLE_FILE)
    if problem is not None:
        raise problem
    drawn = None
    if report.figure:
        drawn = plot_map(points[:, 0], points[:, 1] > 0, points[:, 2] > 0, grid,
                         outdir / PLOT_FILE, report.figure, mark,
                         title=f"{model_label(module)}/{scenario}")
    if drawn is None:
        (outdir / PLOT_FILE).unlink(missing_ok=True)
    if not have_matplotlib():
        if progress:
            sys.stderr.write(f"[mbs] sweep: matplotlib is not installed; no {PLOT_FILE} "
                             f"(pip install 'mbs[plot]')\n")
    elif drawn is None and progress:
        sys.stderr.write(f"[mbs] sweep: no {PLOT_FILE} (it maps one or two varying "
                         f"grid keys with a numeric figure)\n")


def sweep(model: str | ModuleType, grid: Mapping[str, Sequence], scenario: str | None = None,
          t_end: float | None = None, workers: int | None = None, scheduler=None,
          out: str | os.PathLike | None = None, progress: bool = True,
          figure: str | None = None, accuracy: str = "sweep", plot: bool = True) -> list[dict]:
    """Run ``scenario`` of ``model`` for every case of ``grid`` (see :func:`cases`) and return
    the records of all cases (see :func:`run_case`) in case order (read back from the cases
    file when there is ``out``; a sweep of very many cases that needs no list of them runs
    with :func:`run_sweep`).

    Cases run in a spawn process pool of ``workers`` processes (default: the usable CPUs;
    ``0`` runs them one after another in this process; the pool is kept for the next sweep of
    this process, see :func:`mbs.app.workers.shared_pool`), or, when ``scheduler`` is given (an
    address "tcp://host:port" or a ``distributed.Client``), as tasks on that dask cluster
    (``workers`` is then unused). ``accuracy`` "sweep" runs each case with the scenario's
    sweep settings, "scenario" with its own (see the module docstring). With ``out``, each
    finished case is appended to ``out/cases.jsonl`` as it arrives; cases whose id is already
    there are not run again; at the end ``out/sweep.csv`` is written and, when matplotlib is
    installed and ``plot`` is true, ``out/sweep.png`` (see :func:`plot_sweep`; ``figure``
    names the figure to map, by default the first of the model's ``SUMMARY_KEYS``, whose
    second it marks). Cases whose
    worker died are reported as errors but not stored, so a re-run retries them. ``progress``
    prints a progress bar ("12/64 cases done") on stderr.

    A sweep owns its ``out`` while it runs: it holds the lock file ``out/sweep.lock`` (see
    :class:`mbs.base.files.DirectoryLock`), released at the end, also on an error or Ctrl-C; a
    second sweep into the same ``out`` raises :class:`mbs.base.files.DirectoryLockedError` (a
    ``RuntimeError``) before it runs a case. A lock left by a killed sweep is taken over. The
    worker processes end when this process does, even when it is killed.
    """
    held: dict[str, dict] = {}
    keep = None if out is not None else (lambda rec: held.__setitem__(rec["id"], rec))
    report = run_sweep(model, grid, scenario, t_end, workers, scheduler, out, progress, figure,
                       accuracy, on_record=keep, plot=plot)
    if out is not None:
        return list(report.records())
    return [held[cid] for cid in report._index]


# ------------------------------------------------------------------------------------------
# command line


def add_sweep_parser(subparsers) -> argparse.ArgumentParser:
    """Add the ``sweep`` command to an ``argparse`` sub-parser set and return its parser."""
    p = subparsers.add_parser(
        "sweep", help="run a scenario over a grid of parameter values, in parallel",
        description="Run a scenario for every combination of grid values (full factorial);\n"
                    "resumes from DIR/cases.jsonl; writes DIR/sweep.csv and DIR/sweep.png.")
    p.add_argument("model", metavar="MODEL",
                   help="a built-in model's name (mbs models lists them), a module name or a "
                        "model file (./my_model.py); `%(prog)s MODEL --help` lists the model's "
                        "parameters and scenarios")
    p.add_argument("--grid", action="append", default=[], required=True,
                   metavar="KEY=START:STOP:N|KEY=v1,v2,...",
                   help="a grid key: N values from START to STOP (ends included), or a list, "
                        "in the parameter's unit (repeatable, at least one; the last varies "
                        "fastest)")
    p.add_argument("--scenario", metavar="NAME",
                   help="the scenario of every case (default: the model's first)")
    p.add_argument("--t-end", type=float, metavar="T",
                   help="end time of every case [s] (default: the scenario's t_end)")
    p.add_argument("--workers", type=int, metavar="N",
                   help="local worker processes (default: the usable CPUs; 0: run in this "
                        "process)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run the cases on this dask.distributed scheduler, e.g. "
                        "tcp://127.0.0.1:8786 (default: local processes)")
    p.add_argument("--out", metavar="DIR",
                   help="output directory, also where an interrupted sweep resumes "
                        "(default: out/MODEL/sweep-SCENARIO)")
    p.add_argument("--figure", metavar="NAME",
                   help="key figure to map (default: the first of the model's SUMMARY_KEYS "
                        "when reported, else the first numeric figure)")
    p.add_argument("--accuracy", choices=ACCURACIES, default="sweep",
                   help="the cases' integration accuracy and output sampling: the scenario's "
                        "sweep settings (default), or its own, as mbs run has them")
    p.add_argument("--no-progress", action="store_true",
                   help="no progress lines on stderr (default: printed)")
    p.add_argument("--no-plot", action="store_true",
                   help="no map plot DIR/sweep.png (the table only)")
    return p


def cmd_sweep(args) -> int:
    """``mbs sweep``: run the sweep; exit 0 when every case succeeded, 1 when some failed."""
    try:
        module = load_model(args.model)
    except ModelLoadError as exc:
        raise UsageError(str(exc)) from None
    model_name = model_label(module)
    scenario = args.scenario or next(iter(module.SCENARIOS))
    if scenario not in module.SCENARIOS:
        raise UsageError(f"unknown scenario {scenario!r} for model {model_name!r}. "
                         f"Valid scenarios: {', '.join(module.SCENARIOS)}")
    if args.t_end is not None and not args.t_end > 0:
        raise UsageError(f"--t-end must be > 0 s, got {args.t_end}")
    if args.workers is not None and args.workers < 0:
        raise UsageError(f"--workers must be ≥ 0, got {args.workers}")
    try:
        grid = parse_grid(args.grid)
        _index_cases(module, grid, scenario, end_time(module, scenario, args.t_end))
    except ValueError as exc:
        raise UsageError(f"--grid: {exc}") from None
    out = Path(args.out) if args.out else Path("out") / model_name / f"sweep-{scenario}"
    problem = output_directory_problem(out)  # before any case runs; a used one is resumed
    if problem is not None:
        raise UsageError(f"cannot write the sweep directory {str(out)!r}: {problem}")
    figure = args.figure
    if figure is not None and figure in grid:
        raise UsageError(f"--figure {figure!r} is a grid key, not a key figure")
    client = None
    if args.scheduler is not None:
        try:  # dask is an optional dependency
            from distributed import Client
        except ImportError:
            raise UsageError("--scheduler needs dask.distributed: "
                             "pip install 'mbs[dask]'") from None
        try:
            client = Client(args.scheduler, timeout=10)
        except (OSError, ValueError, TypeError) as exc:
            raise UsageError(f"cannot connect to the scheduler {args.scheduler!r}: "
                             f"{exc}") from None
    try:
        report = run_sweep(module, grid, scenario=scenario, t_end=args.t_end,
                           workers=args.workers, scheduler=client, out=out,
                           progress=not args.no_progress, figure=figure,
                           accuracy=args.accuracy, plot=not args.no_plot)
    except DirectoryLockedError as exc:
        raise UsageError(f"another sweep is running in this directory: {exc}") from None
    except ValueError as exc:
        if figure is not None and "Invalid figure" in str(exc):
            raise UsageError(f"--figure: {exc} (the table is written to {out})") from None
        raise
    finally:
        if client is not None:
            client.close()
    n_cases, n_ok = report.n_cases, report.n_ok
    files = [f for f in (CASES_FILE, TABLE_FILE, PLOT_FILE) if (out / f).exists()]
    print(f"{model_name}/{scenario}: {n_cases} cases, {n_ok} ok, {n_cases - n_ok} not")
    for r in report.failures:
        params = ", ".join(f"{k}={r.get(k)}" for k in grid)
        print(f"  {r['status']}: {params}: {r['message']}")
    if n_cases - n_ok > len(report.failures):
        print(f"  ... and {n_cases - n_ok - len(report.failures)} more (see {TABLE_FILE})")
    print(f"  wrote {', '.join(files)} to {out}")
    return 0 if n_ok == n_cases else EXIT_FAILED
