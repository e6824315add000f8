"""Parameter sweeps: run one scenario of a model over a grid of parameter values, in parallel.

    mbs sweep MODEL --grid KEY=START:STOP:N [--grid KEY=v1,v2,...] [--scenario NAME]
              [--t-end T] [--workers N] [--scheduler ADDRESS] [--out DIR] [--figure NAME]

The grid is full factorial (the last key varies fastest). Every case has a stable id, a hash of
the model, the scenario, the resolved parameters and the end time, so that a sweep interrupted
part-way resumes where it stopped: the finished cases are appended, one JSON line each, to
``DIR/cases.jsonl`` as they come in, and a re-run with the same ``DIR`` runs only the ids that
are not there. One sweep at a time runs in a ``DIR``: it holds the lock file
``DIR/sweep.lock`` (its process id) while it runs, and a second one is refused at once. At the
end ``DIR/sweep.csv`` holds one row per case (in case order) and ``DIR/sweep.png`` a map of one
key figure over the grid.

Cases run locally in a :class:`concurrent.futures.ProcessPoolExecutor` (spawn start method;
the numba kernels are loaded from their on-disk cache, so workers start in a few seconds; they
end when the sweep's process does, see :mod:`mbs.app.workers`), or on a ``dask.distributed``
cluster given by its scheduler address or a ``distributed.Client``. A case that raises, or
whose simulation fails, is recorded with its error message; it never stops the sweep.

Every case goes through :func:`mbs.app.runner.run_scenario`, the path from a scenario to a
simulated result that ``mbs run`` takes too (importable from here as well). The map plots the
figure that the model's ``SUMMARY_KEYS`` names (see :mod:`mbs.app.registry`).
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import io
import itertools
import json
import math
import os
import sys
import time
from collections.abc import Mapping, Sequence
from concurrent.futures import as_completed
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from types import ModuleType

import numpy as np

from ..base.files import (
    DirectoryLock,
    DirectoryLockedError,
    output_directory_problem,
    write_atomic,
)
from .registry import (
    MODEL_PACKAGE,
    ModelLoadError,
    load_model,
    model_label,
    model_source,
    resolve_parameters,
    summary_keys,
)
from .runner import end_time, run_scenario, scenario_name
from .usage import EXIT_FAILED, UsageError, parse_value
from .workers import process_pool

#: The file of finished cases (one JSON record per line) inside a sweep's output directory.
CASES_FILE = "cases.jsonl"
#: The table of all cases, one row per case, in case order.
TABLE_FILE = "sweep.csv"
#: The map plot of one key figure over the grid.
PLOT_FILE = "sweep.png"
#: The lock file of a running sweep (its process id): one sweep at a time in a directory.
LOCK_FILE = "sweep.lock"

#: Case status values: the end was reached; the simulation stopped early (non-finite state,
#: singular mass matrix, too many steps); it was interrupted (never stored, so it runs again on
#: resume); building, preparing, simulating or summarizing raised.
STATUS_OK, STATUS_FAILED, STATUS_INTERRUPTED, STATUS_ERROR = "ok", "failed", "interrupted", "error"

# Record keys written by run_case besides the parameters and the model's figures.
_HEAD_KEYS = ("id", "model", "scenario", "t_end")
_OUTCOME_KEYS = ("status", "message", "wall_time", "steps")
_RESERVED = frozenset(_HEAD_KEYS + _OUTCOME_KEYS + ("case",))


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


def _id_name(module: ModuleType) -> str:
    """The model's name in its case ids: how it is loaded (:func:`model_source`), except that
    a built-in model keeps the name ``models.NAME`` it had before it was installed as
    ``mbs.models.NAME``, so that the sweep directories written then still resume."""
    source = model_source(module)
    if source.startswith(MODEL_PACKAGE + "."):
        return source.split(".", 1)[1]
    return source


def _canonical(value):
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
        "params": {k: _canonical(v) for k, v in params.items()},
    }
    text = json.dumps(key, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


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
        columns.append([_canonical(v) for v in values.tolist()])
    size = math.prod(len(c) for c in columns)
    if size > MAX_CASES:
        raise ValueError(f"the grid has {size} cases, more than the {MAX_CASES} a sweep takes "
                         "(mbs.app.sweep.MAX_CASES); split the study")
    out = []
    seen = set()
    for index, combo in enumerate(itertools.product(*columns)):
        params = dict(zip(keys, combo, strict=True))
        resolved = resolve_parameters(module, params, scenario)
        cid = case_id(_id_name(module), scenario, resolved, t_end)
        if cid in seen:
            raise ValueError(f"grid gives the case {params} more than once")
        seen.add(cid)
        out.append({"index": index, "id": cid, "model": model_source(module),
                    "scenario": scenario, "t_end": t_end, "params": params})
    return out


# ------------------------------------------------------------------------------------------
# one case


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


def run_case(model_name: str, scenario: str | None, params: Mapping,
             t_end: float | None = None) -> dict:
    """Run one case and return its flat record; never raises for a failing case.

    The record holds ``id``, ``model``, ``scenario``, ``t_end`` [s], the parameters of
    ``params`` (one key each), ``status`` ("ok", "failed" when the simulation stopped early,
    "interrupted", or "error" when something raised), ``message``, ``wall_time`` [s] (the whole
    case: build, compile, simulate, summarize), ``steps``, and the scalar key figures of the
    module's ``summary()``.
    """
    t0 = time.perf_counter()
    params = {str(k): _canonical(v) for k, v in params.items()}
    record = {"id": None, "model": model_name, "scenario": scenario, "t_end": t_end, **params}
    outcome = {"status": STATUS_ERROR, "message": "", "wall_time": 0.0, "steps": 0}
    figures = {}
    try:
        module = load_model(model_name)
        scenario = scenario_name(module, scenario)
        t_end = end_time(module, scenario, t_end)
        resolved = resolve_parameters(module, params, scenario)
        record.update(id=case_id(_id_name(module), scenario, resolved, t_end),
                      model=model_source(module), scenario=scenario, t_end=t_end)
        _, result, summary = run_scenario(module, scenario, params, t_end, progress=False)
        outcome["status"] = {0: STATUS_OK, 1: STATUS_INTERRUPTED}.get(result.status,
                                                                      STATUS_FAILED)
        outcome["message"] = str(result.message)
        outcome["steps"] = int(result.nsteps)
        figures = _scalar_figures(summary, set(record) | _RESERVED)
    except Exception as exc:  # a failing case is data, not the end of the sweep
        outcome["status"] = STATUS_ERROR
        outcome["message"] = f"{type(exc).__name__}: {exc}"
    outcome["wall_time"] = time.perf_counter() - t0
    return {**record, **outcome, **figures}


# ------------------------------------------------------------------------------------------
# the sweep


def _read_cases_file(path: Path) -> dict[str, dict]:
    """Records of a cases file by id; a last line cut short by an interruption is skipped."""
    done: dict[str, dict] = {}
    if not path.exists():
        return done
    with open(path, encoding="utf-8") as f:
        for line in f:
            line = line.strip()
            if not line:
                continue
            try:
                rec = json.loads(line)
            except json.JSONDecodeError:
                continue
            if isinstance(rec, dict) and rec.get("id") and rec.get("status") != STATUS_INTERRUPTED:
                done.setdefault(rec["id"], rec)
    return done


class _CasesLog:
    """Appends records to the cases file, one flushed and synced line each."""

    def __init__(self, path: Path):
        path.parent.mkdir(parents=True, exist_ok=True)
        ends_cleanly = True
        if path.exists() and path.stat().st_size > 0:
            with open(path, "rb") as f:
                f.seek(-1, os.SEEK_END)
                ends_cleanly = f.read(1) == b"\n"
        self.f = open(path, "a", encoding="utf-8")
        if not ends_cleanly:
            self.f.write("\n")

    def write(self, record: dict) -> None:
        self.f.write(json.dumps(record, separators=(",", ":")) + "\n")
        self.f.flush()
        os.fsync(self.f.fileno())

    def close(self) -> None:
        self.f.close()


class _Progress:
    """Progress lines on stderr ("12/64 cases done"), at most one a second, and the last."""

    def __init__(self, enabled: bool, total: int, done: int):
        self.enabled, self.total, self.done, self.failed = enabled, total, done, 0
        self.last = 0.0

    def update(self, record: dict | None) -> None:
        if record is not None:
            self.done += 1
            self.failed += record.get("status") != STATUS_OK
        now = time.perf_counter()
        if self.enabled and (now - self.last >= 1.0 or self.done == self.total):
            extra = f" ({self.failed} failed)" if self.failed else ""
            sys.stderr.write(f"[mbs] sweep: {self.done}/{self.total} cases done{extra}\n")
            sys.stderr.flush()
            self.last = now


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


def _run_pool(pending: list[dict], workers: int, finish) -> None:
    ex = process_pool(workers)  # its workers end when this process does, even by kill -9
    futures: dict = {}
    broken: BaseException | None = None
    try:
        for c in pending:
            try:
                futures[ex.submit(run_case, c["model"], c["scenario"], c["params"],
                                  c["t_end"])] = c
            except BrokenProcessPool as exc:
                broken = exc
                break
        for fut in as_completed(futures):
            try:
                rec = fut.result()
            except Exception as exc:  # a worker process died or a result did not pickle
                broken = broken or exc
                rec = _lost(futures[fut], exc)
            finish(futures[fut], rec)
    except BaseException:
        ex.shutdown(wait=False, cancel_futures=True)
        raise
    ex.shutdown(wait=True)
    submitted = {id(c) for c in futures.values()}
    for c in pending:
        if id(c) not in submitted:
            finish(c, _lost(c, broken))


def _run_dask(pending: list[dict], scheduler, finish) -> None:
    try:  # dask is an optional dependency
        from distributed import Client
        from distributed import as_completed as dask_completed
    except ImportError:
        raise ImportError("a dask scheduler needs dask.distributed: "
                          "pip install 'mbs[dask]'") from None
    own = not isinstance(scheduler, Client)
    client = Client(scheduler) if own else scheduler
    futures = {}
    try:
        for c in pending:
            fut = client.submit(run_case, c["model"], c["scenario"], c["params"], c["t_end"],
                                pure=False)
            futures[fut] = c
        for fut in dask_completed(list(futures)):
            try:
                rec = fut.result()
            except Exception as exc:  # a worker was lost too often, or the task failed
                rec = _lost(futures[fut], exc)
            finish(futures[fut], rec)
            fut.release()
    except BaseException:
        client.cancel(list(futures))
        raise
    finally:
        if own:
            client.close()


def _default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover (not Linux)
        return os.cpu_count() or 1


def sweep(model: str | ModuleType, grid: Mapping[str, Sequence], scenario: str | None = None,
          t_end: float | None = None, workers: int | None = None, scheduler=None,
          out: str | os.PathLike | None = None, progress: bool = True,
          figure: str | None = None) -> list[dict]:
    """Run ``scenario`` of ``model`` for every case of ``grid`` (see :func:`cases`) and return
    the records of all cases (see :func:`run_case`) in case order.

    Cases run in a spawn process pool of ``workers`` processes (default: the usable CPUs;
    ``0`` runs them one after another in this process), or, when ``scheduler`` is given (an
    address "tcp://host:port" or a ``distributed.Client``), as tasks on that dask cluster
    (``workers`` is then unused). With ``out``, each finished case is appended to
    ``out/cases.jsonl`` as it arrives; cases whose id is already there are not run again; at the
    end ``out/sweep.csv`` is written and, when matplotlib is installed, ``out/sweep.png`` (see
    :func:`plot_sweep`; ``figure`` names the figure to map, by default the first of the model's
    ``SUMMARY_KEYS``, whose second it marks). Cases whose worker died are
    reported as errors but not stored, so a re-run retries them. ``progress`` prints
    "12/64 cases done" lines on stderr.

    A sweep owns its ``out`` while it runs: it holds the lock file ``out/sweep.lock`` (see
    :class:`mbs.base.files.DirectoryLock`), released at the end, also on an error or Ctrl-C; a
    second sweep into the same ``out`` raises :class:`mbs.base.files.DirectoryLockedError` (a
    ``RuntimeError``) before it runs a case. A lock left by a killed sweep is taken over. The
    worker processes end when this process does, even when it is killed.
    """
    module = _module(model)
    all_cases = cases(module, grid, scenario, t_end)
    if workers is not None and workers < 0:
        raise ValueError(f"workers must be ≥ 0, got {workers}")
    if out is None:
        return _sweep(module, grid, all_cases, workers, scheduler, None, progress, figure)
    with DirectoryLock(out, LOCK_FILE):
        return _sweep(module, grid, all_cases, workers, scheduler, Path(out), progress, figure)


def _sweep(module: ModuleType, grid: Mapping[str, Sequence], all_cases: list[dict],
           workers: int | None, scheduler, outdir: Path | None, progress: bool,
           figure: str | None) -> list[dict]:
    """The body of :func:`sweep`, once ``outdir`` (if any) is locked."""
    records: dict[str, dict] = {}
    if outdir is not None:
        stored = _read_cases_file(outdir / CASES_FILE)
        records = {c["id"]: stored[c["id"]] for c in all_cases if c["id"] in stored}
    pending = [c for c in all_cases if c["id"] not in records]
    if progress and records:
        sys.stderr.write(f"[mbs] sweep: resuming, {len(records)} of {len(all_cases)} cases "
                         f"already in {outdir / CASES_FILE}\n")
    bar = _Progress(progress, len(all_cases), len(records))
    log = _CasesLog(outdir / CASES_FILE) if outdir is not None and pending else None
    lost = 0

    def finish(case: dict, rec: dict) -> None:
        nonlocal lost
        rec["id"] = case["id"]
        if rec.pop("_lost", False) or rec.get("status") == STATUS_INTERRUPTED:
            lost += 1
        elif log is not None:
            log.write(rec)
        records[case["id"]] = rec
        bar.update(rec)

    try:
        if not pending:
            bar.update(None)
        elif scheduler is not None:
            _run_dask(pending, scheduler, finish)
        elif workers == 0:
            for c in pending:
                finish(c, run_case(c["model"], c["scenario"], c["params"], c["t_end"]))
        else:
            n = min(workers or _default_workers(), len(pending))
            _run_pool(pending, n, finish)
    finally:
        if log is not None:
            log.close()
    if lost and progress:
        sys.stderr.write(f"[mbs] sweep: {lost} cases did not complete; run the sweep again "
                         f"with the same output directory to retry them\n")
    result = [records[c["id"]] for c in all_cases]
    if outdir is not None:
        write_table(result, list(grid), outdir / TABLE_FILE, [c["index"] for c in all_cases])
        if _have_matplotlib():
            preferred, mark = summary_keys(module)
            drawn = plot_sweep(result, grid, outdir / PLOT_FILE, figure=figure, mark=mark,
                               title=f"{model_label(module)}/{all_cases[0]['scenario']}",
                               default_figure=preferred)
            if drawn is None:
                (outdir / PLOT_FILE).unlink(missing_ok=True)
            if drawn is None and progress:
                sys.stderr.write(f"[mbs] sweep: no {PLOT_FILE} (it maps one or two varying "
                                 f"grid keys with a numeric figure)\n")
        elif progress:
            sys.stderr.write(f"[mbs] sweep: matplotlib is not installed; no {PLOT_FILE} "
                             f"(pip install 'mbs[plot]')\n")
    return result


# ------------------------------------------------------------------------------------------
# outputs


def figure_names(records: Sequence[Mapping], keys: Sequence[str]) -> list[str]:
    """The key-figure names of ``records`` in order of first appearance (everything that is
    neither a grid key nor a record field of :func:`run_case`)."""
    names: dict[str, None] = {}
    skip = _RESERVED | set(keys)
    for rec in records:
        for k in rec:
            if k not in skip:
                names.setdefault(k, None)
    return list(names)


def table_columns(records: Sequence[Mapping], keys: Sequence[str]) -> list[str]:
    """Columns of the sweep table: ``case``, ``id``, the grid keys, ``status``, ``message``,
    ``wall_time``, ``steps``, then the key figures in order of first appearance."""
    return ["case", "id", *keys, *_OUTCOME_KEYS, *figure_names(records, keys)]


def write_table(records: Sequence[Mapping], keys: Sequence[str], path: str | os.PathLike,
                index: Sequence[int] | None = None) -> Path:
    """Write ``records`` (in the given order) as CSV to ``path`` atomically; see
    :func:`table_columns`. Empty cells for missing values and None; floats in full precision."""
    cols = table_columns(records, keys)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for i, rec in enumerate(records):
        row = dict(rec, case=index[i] if index is not None else i)
        w.writerow(["" if row.get(c) is None else row[c] for c in cols])
    text = buf.getvalue()
    return write_atomic(path, lambda f: f.write(text.encode("utf-8")))


def _have_matplotlib() -> bool:
    try:
        import matplotlib  # noqa: F401 (optional dependency)
    except ImportError:
        return False
    return True


def _numeric(v) -> float:
    if isinstance(v, (bool, int, float)):
        return float(v)
    return math.nan


def _pick_figure(records: Sequence[Mapping], keys: Sequence[str], figure: str | None,
                 default_figure: str | None) -> str | None:
    names = figure_names(records, keys)
    numeric = [n for n in names
               if any(isinstance(r.get(n), (int, float)) and not isinstance(r.get(n), bool)
                      for r in records)]
    if figure is not None:
        if figure not in names:
            raise ValueError(f"Invalid figure {figure!r}. Valid figures: {names}")
        return figure
    if default_figure in numeric:
        return default_figure
    return numeric[0] if numeric else None


def plot_sweep(records: Sequence[Mapping], grid: Mapping[str, Sequence],
               path: str | os.PathLike, figure: str | None = None, mark: str | None = None,
               title: str = "", default_figure: str | None = None) -> Path | None:
    """Plot one key figure of a sweep over its grid into a PNG file at ``path`` (atomically).

    ``records`` are in case order (as :func:`sweep` returns them). With two grid keys that take
    more than one value: a colour map of ``figure`` (default ``default_figure`` when reported,
    else the first numeric figure) over the two keys, cases where the boolean figure ``mark``
    (if any) is true drawn with a cross, cases that did not finish grey. With one such key: a
    line plot.
    Returns the path, or None (nothing drawn) when the grid has more than two varying keys or,
    with no ``figure`` named, no case reports a numeric figure. An unknown ``figure`` raises
    ``ValueError`` listing the valid ones.
    """
    import matplotlib  # optional dependency

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = list(grid)
    shape = [len(np.asarray(grid[k])) for k in keys]
    varying = [i for i, n in enumerate(shape) if n > 1] or [len(keys) - 1]
    if len(varying) > 2 or not keys:
        return None
    figure = _pick_figure(records, keys, figure, default_figure)
    if figure is None:
        return None
    values = np.array([_numeric(r.get(figure)) if r.get("status") == STATUS_OK else math.nan
                       for r in records]).reshape(shape)
    marked = np.array([mark is not None and r.get(mark) is True and r.get("status") == STATUS_OK
                       for r in records]).reshape(shape)
    failed = np.array([r.get("status") != STATUS_OK for r in records]).reshape(shape)
    squeeze = tuple(i for i in range(len(keys)) if i not in varying)
    values, marked, failed = (np.squeeze(a, axis=squeeze) for a in (values, marked, failed))

    def labels(key):
        return [f"{v:.4g}" if isinstance(v, float) else str(v) for v in np.asarray(grid[key])
                .tolist()]

    def ticks(n):
        return np.arange(n)[::max(1, int(math.ceil(n / 12)))]

    if len(varying) == 2:
        kx, ky = keys[varying[1]], keys[varying[0]]
        fig, ax = plt.subplots(figsize=(7.5, 6), constrained_layout=True)
        cmap = plt.get_cmap("viridis").with_extremes(bad="0.75")
        im = ax.imshow(np.ma.masked_invalid(values), origin="lower", aspect="auto", cmap=cmap,
                       interpolation="nearest")
        fig.colorbar(im, ax=ax, label=figure)
        iy, ix = np.nonzero(marked)
        if iy.size:
            ax.plot(ix, iy, "x", color="w", mec="k", ms=9, mew=2.0, label=f"{mark} = True")
            ax.legend(loc="upper right", framealpha=0.8)
        fy, fx = np.nonzero(failed)
        for x, y in zip(fx, fy, strict=True):
            ax.text(x, y, "failed", ha="center", va="center", fontsize=7, color="k")
        tx, ty = ticks(values.shape[1]), ticks(values.shape[0])
        ax.set_xticks(tx, [labels(kx)[i] for i in tx], rotation=45)
        ax.set_yticks(ty, [labels(ky)[i] for i in ty])
        ax.set(xlabel=kx, ylabel=ky)
    else:
        k = keys[varying[0]]
        x = np.asarray(grid[k])
        numeric_x = x.dtype.kind in "fiu"
        xs = x.astype(float) if numeric_x else np.arange(x.size)
        fig, ax = plt.subplots(figsize=(7.5, 4.5), constrained_layout=True)
        ax.plot(xs, values, "o-", color="C0", ms=4)
        if marked.any():
            ax.plot(xs[marked], values[marked], "x", color="C3", ms=9, mew=2.0,
                    label=f"{mark} = True")
            ax.legend()
        if not numeric_x:
            ax.set_xticks(xs, labels(k), rotation=45)
        ax.set(xlabel=k, ylabel=figure)
        ax.grid(alpha=0.3)
    ax.set_title(f"{title}: {figure}" if title else figure)
    path = Path(path)
    write_atomic(path, lambda f: fig.savefig(f, format="png", dpi=110))
    plt.close(fig)
    return path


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
    p.add_argument("--no-progress", action="store_true",
                   help="no progress lines on stderr (default: printed)")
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
        n_cases = len(cases(module, grid, scenario, args.t_end))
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
        records = sweep(module, grid, scenario=scenario, t_end=args.t_end,
                        workers=args.workers, scheduler=client, out=out,
                        progress=not args.no_progress, figure=figure)
    except DirectoryLockedError as exc:
        raise UsageError(f"another sweep is running in this directory: {exc}") from None
    except ValueError as exc:
        if figure is not None and "Invalid figure" in str(exc):
            raise UsageError(f"--figure: {exc} (the table is written to {out})") from None
        raise
    finally:
        if client is not None:
            client.close()
    n_ok = sum(r["status"] == STATUS_OK for r in records)
    files = [f for f in (CASES_FILE, TABLE_FILE, PLOT_FILE) if (out / f).exists()]
    print(f"{model_name}/{scenario}: {n_cases} cases, {n_ok} ok, {n_cases - n_ok} not")
    bad = [r for r in records if r["status"] != STATUS_OK]
    for r in bad[:20]:
        params = ", ".join(f"{k}={r.get(k)}" for k in grid)
        print(f"  {r['status']}: {params}: {r['message']}")
    if len(bad) > 20:
        print(f"  ... and {len(bad) - 20} more (see {TABLE_FILE})")
    print(f"  wrote {', '.join(files)} to {out}")
    return 0 if n_ok == n_cases else EXIT_FAILED
