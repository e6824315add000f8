"""Readers of accelerogram files: PEER NGA ``.AT2`` and two-column text/CSV records.

The readers refuse what they cannot read exactly: every breach of the format raises
:class:`AccelerogramFormatError` naming the file, the line (1-based) and the field. In detail:

* a number is ``[-+]digits[.digits][(E|D)[-+]digits]`` in ASCII digits, nothing else — no
  underscores (``1_00``), no blanks inside, no ``nan``/``inf``; a value that overflows a float
  (``1e999``) is an error;
* ``NPTS`` is a strict integer (``400.5`` is refused), ``DT`` [s] a finite number > 0;
* values that run together without a blank are read as Fortran E fields with a point, at most
  one digit before it, an exponent letter, its sign and exactly two digits
  (``0.0000000E+002.5052163E-03`` is 0.0 and 2.5052163E-03, as fixed-width columns print); a run
  that does not split so is refused;
* a text file's first non-comment line is a header only if none of its fields looks like a
  number (``nan`` and ``1_00`` count as numbers here), so a data row is never taken for a header;
* the record, converted to m/s², and its integrated velocity [m/s] and displacement [m] must be
  finite;
* at most ``max_bytes`` bytes are read (:data:`MAX_RECORD_BYTES` by default).

Lines end at ``\\n``, ``\\r\\n`` or ``\\r``; the text is decoded as Latin-1, which accepts any byte.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..core.motion import piecewise_linear_integrals

__all__ = [
    "STANDARD_GRAVITY",
    "UNIT_FACTORS",
    "MAX_RECORD_BYTES",
    "MAX_RESAMPLED_SAMPLES",
    "AccelerogramFormatError",
    "units_factor",
    "read_at2",
    "read_text",
]

#: Standard gravity [m/s²], the value of the unit "g" (used to convert records given in g and in
#: the Arias intensity).
STANDARD_GRAVITY = 9.80665

#: Factors that convert a record's units to m/s².
UNIT_FACTORS: dict[str, float] = {
    "m/s2": 1.0,
    "m/s^2": 1.0,
    "g": STANDARD_GRAVITY,
    "cm/s2": 0.01,
    "cm/s^2": 0.01,
    "gal": 0.01,
}

#: Largest record file read [bytes] (64 MiB; a long PEER record is a few MB).
MAX_RECORD_BYTES = 64 * 2**20

#: Largest number of samples a text record may be resampled to.
MAX_RESAMPLED_SAMPLES = 2**24


class AccelerogramFormatError(ValueError):
    """A record file breaks its format; ``path`` and ``line`` (1-based) say where."""

    def __init__(self, path: str | Path, line: int, message: str):
        self.path = str(path)
        self.line = int(line)
        super().__init__(f"{self.path}, line {self.line}: {message}")


def units_factor(units: str, where: str) -> float:
    """The factor of ``units`` to m/s² (a key of :data:`UNIT_FACTORS`); ValueError otherwise."""
    key = units.strip().lower().replace(" ", "")
    if key not in UNIT_FACTORS:
        raise ValueError(f"{where}: units must be one of {sorted(UNIT_FACTORS)}; got {units!r}")
    return UNIT_FACTORS[key]


# --------------------------------------------------------------------------------------------
# numbers
# --------------------------------------------------------------------------------------------

_NUMBER_RE = re.compile(r"[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eEdD][-+]?[0-9]+)?")
_INTEGER_RE = re.compile(r"\+?[0-9]+")
_NON_FINITE_RE = re.compile(r"[-+]?(?:nan|inf|infinity)", re.IGNORECASE)
_FORTRAN_FIELD = r"[-+]?(?:[0-9]\.[0-9]*|\.[0-9]+)[eEdD][-+][0-9]{2}"
_FORTRAN_FIELD_RE = re.compile(_FORTRAN_FIELD)
_FORTRAN_RUN_RE = re.compile(f"(?:{_FORTRAN_FIELD}){{2,}}")
_NUMBER_CHARS_RE = re.compile(r"[-+.0-9eEdD]+")
_SPLIT_RE = re.compile(r"[\s,]+")
_NPTS_RE = re.compile(r"NPTS\s*=\s*([^\s,]*)", re.IGNORECASE)
_DT_RE = re.compile(r"(?<![A-Z])DT\s*=\s*([^\s,]*)", re.IGNORECASE)
_OLD_FORM_RE = re.compile(r"\s*([^\s,]+)[\s,]+([^\s,]+)(.*)")


def _number(token: str, path: Path, line: int, field: str) -> float:
    """The finite float written as ``token`` (``D`` exponents allowed), or the format error."""
    if _NUMBER_RE.fullmatch(token):
        value = float(token.replace("D", "E").replace("d", "e"))
        if np.isfinite(value):
            return value
        raise AccelerogramFormatError(
            path, line, f"{field} = {token!r} overflows a float (|x| > 1.8e308)"
        )
    if _NON_FINITE_RE.fullmatch(token):
        raise AccelerogramFormatError(path, line, f"{field} must be finite; got {token!r}")
    raise AccelerogramFormatError(path, line, f"{field} must be a number; got {token!r}")


def _looks_numeric(token: str) -> bool:
    """Whether ``token`` reads as a number to anyone (Python's float included: nan, 1_00)."""
    if _NUMBER_RE.fullmatch(token) or _NON_FINITE_RE.fullmatch(token):
        return True
    try:
        float(token)
    except ValueError:
        return False
    return True


def _read_lines(path: Path, max_bytes: int) -> list[str]:
    """The lines of ``path`` (at most ``max_bytes`` bytes, Latin-1, without line ends)."""
    max_bytes = int(max_bytes)
    if max_bytes < 1:
        raise ValueError(f"reading {path}: max_bytes must be >= 1; got {max_bytes}")
    with open(path, "rb") as fh:
        data = fh.read(max_bytes + 1)
    if len(data) > max_bytes:
        raise AccelerogramFormatError(
            path, data.count(b"\n") + 1, f"the file is larger than max_bytes={max_bytes} bytes"
        )
    lines = re.split(r"\r\n|\r|\n", data.decode("latin-1"))
    if lines[-1] == "":
        lines.pop()
    return lines


def _check_motion(
    a: np.ndarray, dt: float, t0: float, path: Path, line_of, value_name, dt_at: tuple[int, str]
) -> None:
    """Raise the format error if ``a``, the sample times or the integrated motion overflow.

    ``line_of(k)`` is the line and ``value_name(k)`` the field of sample ``k``; ``dt_at`` is the
    line and the field the step ``dt`` [s] comes from.
    """
    dt = float(dt)
    bad = np.flatnonzero(~np.isfinite(a))
    if bad.size:
        k = int(bad[0])
        raise AccelerogramFormatError(
            path, line_of(k), f"{value_name(k)} overflows a float when converted to m/s²"
        )
    with np.errstate(over="ignore", invalid="ignore"):
        t_end = t0 + dt * (a.size - 1)
        v, d = piecewise_linear_integrals(a, dt)
    if not np.isfinite(t_end):
        raise AccelerogramFormatError(
            path, dt_at[0], f"{dt_at[1]}: the time of sample {a.size} (line "
            f"{line_of(a.size - 1)}) overflows a float with dt = {dt!r} s"
        )
    bad = np.flatnonzero(~(np.isfinite(v) & np.isfinite(d)))
    if bad.size:
        k = int(bad[0])
        raise AccelerogramFormatError(
            path, dt_at[0], f"{dt_at[1]}: with dt = {dt!r} s the integrated ground motion "
            f"overflows a float at sample {k + 1} (line {line_of(k)}: velocity {float(v[k])!r} "
            f"m/s, displacement {float(d[k])!r} m); the time step or the values are out of range"
        )


# --------------------------------------------------------------------------------------------
# PEER .AT2
# --------------------------------------------------------------------------------------------


def _npts_dt(line: str, path: Path) -> tuple[int, float]:
    """NPTS and DT [s] of AT2 header line 4, in the ``NPTS=, DT=`` or the older form."""
    m_n, m_d = _NPTS_RE.search(line), _DT_RE.search(line)
    if m_n and m_d:
        npts_text, dt_text = m_n.group(1), m_d.group(1)
        if dt_text.upper().endswith("SEC") and len(dt_text) > 3:
            dt_text = dt_text[:-3]
    elif m_n or m_d:
        missing = "DT" if m_n else "NPTS"
        raise AccelerogramFormatError(
            path, 4, f"header line 4 has no {missing}= entry; got {line.strip()!r}"
        )
    else:
        m_old = _OLD_FORM_RE.match(line)
        labelled = m_old is not None and "NPTS" in m_old.group(3).upper()
        if not m_old or not labelled and not (
            _INTEGER_RE.fullmatch(m_old.group(1)) and _NUMBER_RE.fullmatch(m_old.group(2))
        ):
            raise AccelerogramFormatError(
                path, 4, "header line 4 must give NPTS and DT, as 'NPTS=  nnnn, DT=  .0050 "
                f"SEC' or '  nnnn  .0050  NPTS, DT'; got {line.strip()!r}"
            )
        npts_text, dt_text = m_old.group(1), m_old.group(2)
    if not _INTEGER_RE.fullmatch(npts_text):
        raise AccelerogramFormatError(
            path, 4, f"field NPTS must be an integer; got {npts_text!r}"
        )
    npts = int(npts_text)
    dt = _number(dt_text, path, 4, "field DT")
    if npts < 2:
        raise AccelerogramFormatError(path, 4, f"field NPTS must be at least 2; got {npts}")
    if not dt > 0.0:
        raise AccelerogramFormatError(path, 4, f"field DT must be > 0 s; got {dt_text!r}")
    return npts, dt


def _at2_row(text: str, path: Path, line: int, first: int) -> list[float]:
    """The values of one AT2 data line; ``first`` is the 1-based index of its first value."""
    out: list[float] = []
    for token in _SPLIT_RE.split(text):
        if _NUMBER_RE.fullmatch(token) or _NON_FINITE_RE.fullmatch(token):
            out.append(_number(token, path, line, f"value {first + len(out)}"))
        elif _FORTRAN_RUN_RE.fullmatch(token):
            for part in _FORTRAN_FIELD_RE.findall(token):
                out.append(_number(part, path, line, f"value {first + len(out)}"))
        elif _NUMBER_CHARS_RE.fullmatch(token) and len(_NUMBER_RE.findall(token)) > 1:
            raise AccelerogramFormatError(
                path, line, f"value {first + len(out)}: the numbers in {token!r} run together "
                "and do not split as Fortran E fields (d.ddddE+dd); separate them by blanks"
            )
        else:
            out.append(_number(token, path, line, f"value {first + len(out)}"))
    return out


def read_at2(
    path: str | Path, strict: bool = True, max_bytes: int = MAX_RECORD_BYTES
) -> tuple[np.ndarray, float, str, str]:
    """``(a [m/s²], dt [s], name, units)`` of a PEER ``.AT2`` file; see ``Accelerogram.from_at2``.

    Raises :class:`AccelerogramFormatError` (file, line, field) on any breach of the format.
    """
    path = Path(path)
    lines = _read_lines(path, max_bytes)
    what = ("title", "event/date/station", "units", "NPTS/DT")
    if len(lines) < 4:
        n = len(lines) + 1
        raise AccelerogramFormatError(
            path, n, f"missing header line {n} of 4 ({what[n - 1]}); the file has "
            f"{len(lines)} line(s)"
        )
    units_line = lines[2].upper()
    if "ACCELERATION" not in units_line:
        raise AccelerogramFormatError(
            path, 3, "header line 3 must state 'ACCELERATION TIME SERIES IN UNITS OF G'; "
            f"got {lines[2].strip()!r}"
        )
    if re.search(r"CM/S", units_line):
        units = "cm/s2"
    elif re.search(r"(?<![A-Z/])M/S", units_line):
        units = "m/s2"
    elif re.search(r"\bG\b|\bG'S\b", units_line):
        units = "g"
    else:
        raise AccelerogramFormatError(
            path, 3, f"no units (G, CM/S/S or M/S/S) found in header line 3; "
            f"got {lines[2].strip()!r}"
        )
    npts, dt = _npts_dt(lines[3], path)

    values: list[float] = []
    value_lines: list[int] = []
    last_line = 4
    for line_no, line in enumerate(lines[4:], start=5):
        text = line.strip()
        if not text:
            continue
        row = _at2_row(text, path, line_no, len(values) + 1)
        last_line = line_no
        if len(values) + len(row) > npts:
            if strict:
                raise AccelerogramFormatError(
                    path, line_no, f"more values than NPTS={npts} (header line 4): value "
                    f"{npts + 1} is on this line"
                )
            row = row[: npts - len(values)]
        values.extend(row)
        value_lines.extend([line_no] * len(row))
        if len(values) == npts and not strict:
            break
    if len(values) < npts:
        raise AccelerogramFormatError(
            path, last_line, f"the data end after {len(values)} values but header line 4 "
            f"says NPTS={npts}"
        )
    with np.errstate(over="ignore"):
        a = np.asarray(values) * UNIT_FACTORS[units]
    _check_motion(a, dt, 0.0, path, value_lines.__getitem__, "value {}".format,
                  (4, "field DT"))
    return a, dt, lines[1].strip() or path.stem, units


# --------------------------------------------------------------------------------------------
# two-column text
# --------------------------------------------------------------------------------------------


def read_text(
    path: str | Path,
    units: str = "m/s2",
    delimiter: str | None = None,
    columns: tuple[int, int] = (0, 1),
    time_tol: float = 1e-3,
    resample_dt: float | None = None,
    max_bytes: int = MAX_RECORD_BYTES,
) -> tuple[np.ndarray, float, float]:
    """``(a [m/s²], dt [s], t0 [s])`` of a two-column text file; see ``Accelerogram.from_text``.

    Raises :class:`AccelerogramFormatError` (file, line, column) on any breach of the format and
    ValueError on a bad argument.
    """
    path = Path(path)
    where = f"Accelerogram.from_text({path})"
    factor = units_factor(units, where)
    if len(columns) != 2 or min(columns) < 0:
        raise ValueError(f"{where}: columns must be two indices >= 0; got {columns!r}")
    if delimiter is not None and not delimiter:
        raise ValueError(f"{where}: delimiter must be None or a non-empty string")
    if not (np.isfinite(time_tol) and time_tol >= 0.0):
        raise ValueError(f"{where}: time_tol must be finite and >= 0; got {time_tol!r}")
    ti, ai = int(columns[0]), int(columns[1])
    times: list[float] = []
    accs: list[float] = []
    line_nos: list[int] = []
    header_allowed = True
    for line_no, line in enumerate(_read_lines(path, max_bytes), 1):
        text = line.strip()
        if not text or text.startswith("#"):
            continue
        tokens = (
            _SPLIT_RE.split(text)
            if delimiter is None
            else [tok.strip() for tok in text.split(delimiter)]
        )
        if header_allowed:
            header_allowed = False
            if not any(_looks_numeric(tok) for tok in tokens):
                continue  # the one header line
        if len(tokens) <= max(ti, ai):
            raise AccelerogramFormatError(
                path, line_no, f"expected at least {max(ti, ai) + 1} columns; got "
                f"{len(tokens)} in {text!r}"
            )
        times.append(_number(tokens[ti], path, line_no, f"column {ti}"))
        accs.append(_number(tokens[ai], path, line_no, f"column {ai}"))
        line_nos.append(line_no)
    if len(times) < 2:
        raise AccelerogramFormatError(
            path, line_nos[-1] if line_nos else 1,
            f"need at least 2 data rows; got {len(times)}",
        )
    t = np.asarray(times)
    with np.errstate(over="ignore", invalid="ignore"):
        a = np.asarray(accs) * factor
        steps = np.diff(t)
        span = float(t[-1] - t[0])
    if np.any(steps <= 0.0):
        j = int(np.flatnonzero(steps <= 0.0)[0]) + 1
        raise AccelerogramFormatError(
            path, line_nos[j], f"times must increase strictly; t = {times[j]!r} s follows "
            f"t = {times[j - 1]!r} s"
        )
    if not np.isfinite(span):
        raise AccelerogramFormatError(
            path, line_nos[-1], f"column {ti}: the time span {times[0]!r} s to {times[-1]!r} s "
            "overflows a float"
        )
    if resample_dt is not None:
        rdt = float(resample_dt)
        if not (np.isfinite(rdt) and rdt > 0.0):
            raise ValueError(f"{where}: resample_dt must be > 0 s; got {resample_dt!r}")
        n_float = np.floor(span / rdt * (1.0 + 1e-12)) + 1
        if not n_float <= MAX_RESAMPLED_SAMPLES:
            raise AccelerogramFormatError(
                path, line_nos[-1], f"column {ti}: resampling {times[0]!r} s to {times[-1]!r} s at "
                f"resample_dt = {rdt!r} s gives {n_float:.3g} samples > "
                f"{MAX_RESAMPLED_SAMPLES}"
            )
        grid = t[0] + rdt * np.arange(int(n_float))
        a_new = np.interp(grid, t, a)
        _check_motion(a_new, rdt, float(t[0]), path, lambda k: line_nos[-1],
                      f"resampled column {ai}, sample {{}}".format,
                      (line_nos[-1], "argument resample_dt"))
        return a_new, rdt, float(t[0])
    n = t.size - 1
    dt = float(span / n)
    dev = np.abs(t - (t[0] + dt * np.arange(t.size)))
    j = int(np.argmax(dev))
    if dev[j] > time_tol * dt:
        raise AccelerogramFormatError(
            path, line_nos[j], f"time step not uniform: t = {times[j]!r} s, expected "
            f"{float(t[0] + dt * j)!r} s for dt = {dt!r} s (deviation {dev[j]:.3g} s > time_tol·dt "
            f"= {time_tol * dt:.3g} s); pass resample_dt to resample"
        )
    if not dt > 0.0:  # the span underflows n steps
        raise AccelerogramFormatError(
            path, line_nos[-1], f"column {ti}: the time step {span!r} s / {n} is not > 0 s"
        )
    _check_motion(a, dt, float(t[0]), path, line_nos.__getitem__, lambda k: f"column {ai}",
                  (line_nos[-1], f"column {ti} (the time step)"))
    return a, dt, float(t[0])
