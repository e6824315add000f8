"""The files and the progress bar of a parameter sweep (:mod:`mbs.app.sweep`): the cases file
(``cases.jsonl``), the table of all cases (``sweep.csv``) and the map of one key figure over the
grid (``sweep.png``), written from records given one at a time, so that a sweep of any size
writes them in bounded memory."""

from __future__ import annotations

import csv
import io
import json
import math
import os
import sys
import time
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np

from ..base.files import write_atomic

#: Case status values: the end was reached; the simulation stopped early (non-finite state,
#: singular mass matrix, too many steps); it was interrupted (never stored, so it runs again on
#: resume); building, preparing, simulating or summarizing raised.
STATUS_OK, STATUS_FAILED, STATUS_INTERRUPTED, STATUS_ERROR = "ok", "failed", "interrupted", "error"

# Record keys written by run_case besides the parameters and the model's figures.
HEAD_KEYS = ("id", "model", "scenario", "t_end")
OUTCOME_KEYS = ("status", "message", "wall_time", "steps")
RESERVED = frozenset(HEAD_KEYS + OUTCOME_KEYS + ("case",))

#: The cases file is flushed at every record (a killed sweep loses none) and synced to disk at
#: most this often [s] (a power cut loses at most the cases of the last interval).
SYNC_INTERVAL = 1.0


class CasesLog:
    """Appends records to the cases file, one flushed line each (synced to disk at most every
    :data:`SYNC_INTERVAL` seconds and at the end); :meth:`write` returns where the line
    starts."""

    def __init__(self, path: Path):
        path.parent.mkdir(parents=True, exist_ok=True)
        ends_cleanly = True
        if path.exists() and path.stat().st_size > 0:
            with open(path, "rb") as f:
                f.seek(-1, os.SEEK_END)
                ends_cleanly = f.read(1) == b"\n"
        self.f = open(path, "ab")
        if not ends_cleanly:
            self.f.write(b"\n")
        self.synced = time.monotonic()

    def write(self, record: dict) -> int:
        offset = self.f.tell()
        self.f.write((json.dumps(record, separators=(",", ":")) + "\n").encode("utf-8"))
        self.f.flush()
        if time.monotonic() - self.synced >= SYNC_INTERVAL:
            os.fsync(self.f.fileno())
            self.synced = time.monotonic()
        return offset

    def close(self) -> None:
        self.f.flush()
        os.fsync(self.f.fileno())
        self.f.close()


def stored_offsets(path: Path, index: Mapping[str, int]) -> dict[str, int]:
    """Where the record of each case of ``index`` starts in the cases file, for the cases
    stored there (the first record of an id; interrupted ones and a last line cut short by an
    interruption are skipped)."""
    found: dict[str, int] = {}
    if not path.exists():
        return found
    with open(path, "rb") as f:
        offset = 0
        for line in f:
            start, offset = offset, offset + len(line)
            try:
                rec = json.loads(line)
            except (json.JSONDecodeError, UnicodeDecodeError):
                continue
            if (isinstance(rec, dict) and rec.get("id") in index
                    and rec.get("status") != STATUS_INTERRUPTED):
                found.setdefault(rec["id"], start)
    return found


class Progress:
    """A progress bar on stderr ("[####    ] 12/64 cases done, 25 cases/s, ~2 s left"), at
    most one update a second and the last; redrawn in place on a terminal, one line each
    otherwise."""

    def __init__(self, enabled: bool, total: int, done: int):
        self.enabled, self.total, self.done, self.failed = enabled, total, done, 0
        self.done0, self.start, self.last = done, time.perf_counter(), 0.0
        self.tty = enabled and sys.stderr.isatty()

    def update(self, record: dict | None) -> None:
        if record is not None:
            self.done += 1
            self.failed += record.get("status") != STATUS_OK
        now = time.perf_counter()
        if not self.enabled or (now - self.last < 1.0 and self.done != self.total):
            return
        extra = f" ({self.failed} failed)" if self.failed else ""
        frac = self.done / self.total if self.total else 1.0
        line = f"[mbs] sweep: [{'#' * int(20 * frac):<20}] {self.done}/{self.total} cases done"
        rate = (self.done - self.done0) / max(now - self.start, 1e-9)
        if self.done < self.total and rate > 0:
            line += f", {rate:.3g} cases/s, ~{(self.total - self.done) / rate:.0f} s left"
        end = "\n" if not self.tty or self.done == self.total else ""
        sys.stderr.write(("\r" if self.tty else "") + line + extra + end)
        sys.stderr.flush()
        self.last = now


class FigureNames:
    """The key-figure names of records seen one at a time (:meth:`add`): ``names`` in order of
    first appearance (everything that is neither a grid key nor a record field of
    :func:`mbs.app.sweep.run_case`), ``numeric`` those that some record gives as a number."""

    def __init__(self, keys: Sequence[str]):
        self.skip = RESERVED | set(keys)
        self._names: dict[str, None] = {}
        self.numeric: set[str] = set()

    def add(self, record: Mapping) -> None:
        for k, v in record.items():
            if k in self.skip:
                continue
            self._names.setdefault(k, None)
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                self.numeric.add(k)

    @property
    def names(self) -> list[str]:
        return list(self._names)


def _scan(records: Iterable[Mapping], keys: Sequence[str]) -> FigureNames:
    found = FigureNames(keys)
    for rec in records:
        found.add(rec)
    return found


def figure_names(records: Sequence[Mapping], keys: Sequence[str]) -> list[str]:
    """The key-figure names of ``records`` in order of first appearance (everything that is
    neither a grid key nor a record field of :func:`mbs.app.sweep.run_case`)."""
    return _scan(records, keys).names


def table_columns(records: Sequence[Mapping], keys: Sequence[str]) -> list[str]:
    """Columns of the sweep table: ``case``, ``id``, the grid keys, ``status``, ``message``,
    ``wall_time``, ``steps``, then the key figures in order of first appearance."""
    return columns_of(keys, figure_names(records, keys))


def columns_of(keys: Sequence[str], names: Sequence[str]) -> list[str]:
    """The table's columns for the grid ``keys`` and the figure ``names`` (see
    :func:`table_columns`)."""
    return ["case", "id", *keys, *OUTCOME_KEYS, *names]


def write_rows(rows: Iterable[tuple[int, Mapping]], columns: Sequence[str],
               path: str | os.PathLike) -> Path:
    """Write the table of ``rows`` (pairs of the case number and its record, taken one at a
    time) with ``columns`` as CSV to ``path`` atomically. Empty cells for missing values and
    None; floats in full precision."""
    cols = list(columns)

    def write(f) -> None:
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(cols)
        for case, rec in rows:
            row = dict(rec, case=case)
            w.writerow(["" if row.get(c) is None else row[c] for c in cols])
            if buf.tell() > 1 << 16:
                f.write(buf.getvalue().encode("utf-8"))
                buf.seek(0)
                buf.truncate()
        f.write(buf.getvalue().encode("utf-8"))

    return write_atomic(path, write)


def write_table(records: Sequence[Mapping], keys: Sequence[str], path: str | os.PathLike,
                index: Sequence[int] | None = None) -> Path:
    """Write ``records`` (in the given order) as CSV to ``path`` atomically; see
    :func:`table_columns`. Empty cells for missing values and None; floats in full precision."""
    cols = table_columns(records, keys)
    cases = index if index is not None else range(len(records))
    return write_rows(zip(cases, records, strict=True), cols, path)


def have_matplotlib() -> bool:
    """Whether matplotlib (the ``plot`` extra) is installed."""
    try:
        import matplotlib  # noqa: F401 (optional dependency)
    except ImportError:
        return False
    return True


def numeric(v) -> float:
    """A figure's value as a float, NaN when it is not a number."""
    if isinstance(v, (bool, int, float)):
        return float(v)
    return math.nan


def pick_figure(found: FigureNames, figure: str | None, default_figure: str | None) -> str | None:
    """The figure to map: ``figure`` (``ValueError`` listing the valid ones when no record has
    it), else ``default_figure`` when some record gives it as a number, else the first numeric
    figure, else None."""
    names = found.names
    if figure is not None:
        if figure not in names:
            raise ValueError(f"Invalid figure {figure!r}. Valid figures: {names}")
        return figure
    numbers = [n for n in names if n in found.numeric]
    if default_figure in numbers:
        return default_figure
    return numbers[0] if numbers else None


def map_axes(grid: Mapping[str, Sequence]) -> tuple[list[int], list[int]] | None:
    """The grid's shape and the indices of the keys a map spans (one or two that take more than
    one value; the last key when none does), or None when more than two keys vary."""
    keys = list(grid)
    shape = [len(np.asarray(grid[k])) for k in keys]
    varying = [i for i, n in enumerate(shape) if n > 1] or [len(keys) - 1]
    if len(varying) > 2 or not keys:
        return None
    return shape, varying


def map_point(record: Mapping, figure: str, mark: str | None) -> tuple[float, bool, bool]:
    """One grid point of the map: the figure's value (NaN unless the case is ok), whether the
    point is marked, whether the case did not finish."""
    ok = record.get("status") == STATUS_OK
    value = numeric(record.get(figure)) if ok else math.nan
    return value, bool(ok and mark is not None and record.get(mark) is True), not ok


def plot_sweep(records: Sequence[Mapping], grid: Mapping[str, Sequence],
               path: str | os.PathLike, figure: str | None = None, mark: str | None = None,
               title: str = "", default_figure: str | None = None) -> Path | None:
    """Plot one key figure of a sweep over its grid into a PNG file at ``path`` (atomically).

    ``records`` are in case order (as :func:`mbs.app.sweep.sweep` returns them). With two grid
    keys that take more than one value: a colour map of ``figure`` (default ``default_figure``
    when reported, else the first numeric figure) over the two keys, cases where the boolean
    figure ``mark`` (if any) is true drawn with a cross, cases that did not finish grey. With
    one such key: a line plot.
    Returns the path, or None (nothing drawn) when the grid has more than two varying keys or,
    with no ``figure`` named, no case reports a numeric figure. An unknown ``figure`` raises
    ``ValueError`` listing the valid ones.
    """
    if map_axes(grid) is None:
        return None
    figure = pick_figure(_scan(records, list(grid)), figure, default_figure)
    if figure is None:
        return None
    points = np.array([map_point(r, figure, mark) for r in records], dtype=float).reshape(-1, 3)
    return plot_map(points[:, 0], points[:, 1] > 0, points[:, 2] > 0, grid, path, figure,
                    mark, title)


def plot_map(values: np.ndarray, marked: np.ndarray, failed: np.ndarray,
             grid: Mapping[str, Sequence], path: str | os.PathLike, figure: str,
             mark: str | None = None, title: str = "") -> Path | None:
    """Draw the map of :func:`plot_sweep` from the points of all cases in case order (see
    :func:`map_point`): ``values`` of the figure, ``marked`` and ``failed`` flags."""
    axes = map_axes(grid)
    if axes is None:
        return None
    shape, varying = axes
    keys = list(grid)
    import matplotlib  # optional dependency

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    values = np.asarray(values, dtype=float).reshape(shape)
    marked = np.asarray(marked, dtype=bool).reshape(shape)
    failed = np.asarray(failed, dtype=bool).reshape(shape)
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


