"""The strict line reader of keyword–value input files (the format of OpenFAST's ElastoDyn):
``value  Name  - description`` lines located by the name in their second word, and tables
introduced by a line of column names and a line of units.

Every error is an :class:`InputFileError` whose message names the file, the 1-based line and
the field (or table column) and says what was expected, e.g.
``"Tower.dat, line 4, NTwInpSt: expected a whole number (a count), got '11.5'"``.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..base.errors import ModelError

__all__ = ["InputFileError", "InputText", "Table"]

#: A decimal number as Fortran writes it: digits with an optional point and an optional
#: exponent (``E`` or ``D``). No digit separators (``1_00``), no ``nan`` or ``inf``.
_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eEdD][+-]?\d+)?")
_INTEGER = re.compile(r"[+-]?\d+")
_TRUE = {"true", "t"}
_FALSE = {"false", "f"}


class InputFileError(ModelError):
    """An input file breaks the format it is read in; the message names the file, the line
    (1-based) and the field or table column, and what was expected."""


@dataclass(frozen=True)
class Table:
    """A table of numbers read from an input file.

    Attributes:
        columns: the column names as the header line gives them.
        units: the units line's words (e.g. ``("(-)", "(kg/m)")``).
        data: the rows, shape (number of rows, number of columns), read-only.
        first_line: the 1-based line number of the first row.
    """

    columns: tuple[str, ...]
    units: tuple[str, ...]
    data: np.ndarray
    first_line: int

    def column(self, name: str) -> np.ndarray:
        """The column called ``name`` (case-insensitive), read-only."""
        index = [c.lower() for c in self.columns].index(name.lower())
        out = np.array(self.data[:, index])
        out.flags.writeable = False
        return out


def _split_value(line: str) -> tuple[str, str] | None:
    """The first word of ``line`` (a quoted string kept whole, with its quotes) and the rest;
    None for a blank line."""
    text = line.strip()
    if not text:
        return None
    if text[0] in "\"'":
        end = text.find(text[0], 1)
        if end >= 0:
            return text[: end + 1], text[end + 1:]
        # an unterminated quote: the first word, which the string reader rejects
    parts = text.split(None, 1)
    return parts[0], parts[1] if len(parts) > 1 else ""


def _is_number(word: str) -> bool:
    return _NUMBER.fullmatch(word) is not None


class InputText:
    """The lines of one input file and the strict readers of its fields.

    Args:
        path: the file to read (text; any line ending).

    Raises:
        InputFileError: the file does not exist or is not text.
    """

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        self.name = self.path.name
        try:
            text = self.path.read_text(encoding="utf-8", errors="strict")
        except FileNotFoundError:
            raise InputFileError(f"{self.name}: the file does not exist ({self.path})") from None
        except (OSError, UnicodeDecodeError) as exc:
            raise InputFileError(f"{self.name}: cannot be read as text: {exc}") from None
        self.lines = text.splitlines()

    def error(self, line: int, field: str, what: str) -> InputFileError:
        """The error of ``field`` at 1-based ``line``: ``"<file>, line <n>, <field>: <what>"``."""
        return InputFileError(f"{self.name}, line {line}, {field}: {what}")

    # -- keyword-value lines --------------------------------------------------------------

    def find(self, field: str, *, required: bool = True) -> tuple[int, str] | None:
        """The 1-based line and the value word of the line whose second word is ``field``
        (case-insensitive); None when the field is absent and not ``required``.

        Raises:
            InputFileError: the field is missing (a line that starts with the name, with no
                value before it, is pointed at), or two lines name it.
        """
        key = field.lower()
        found = []
        bare = None
        for number, line in enumerate(self.lines, start=1):
            split = _split_value(line)
            if split is None:
                continue
            value, rest = split
            words = rest.split()
            if words and words[0].lower() == key:
                found.append((number, value))
            elif value.lower() == key and bare is None:
                bare = number
        if len(found) > 1:
            raise self.error(found[1][0], field,
                             f"named twice (lines {found[0][0]} and {found[1][0]}); "
                             "expected one line 'value  " + field + "  - description'")
        if found:
            return found[0]
        if bare is not None:
            raise self.error(bare, field, "the line has no value before the name; expected "
                             f"'value  {field}  - description'")
        if required:
            raise self.error(len(self.lines), field,
                             f"missing: no line of lines 1–{len(self.lines)} names it as its "
                             f"second word; expected a line 'value  {field}  - description'")
        return None

    def number(self, field: str, *, minimum: float | None = None, strict: bool = False,
               unit: str = "", allow_default: bool = False,
               required: bool = True) -> tuple[float | None, int]:
        """The finite number of ``field`` and its line; None for ``"default"`` where
        ``allow_default``, and for an absent field that is not ``required`` (line 0).

        Raises:
            InputFileError: missing, not a decimal number, not finite, or below ``minimum``
                (at or below it with ``strict``).
        """
        hit = self.find(field, required=required)
        if hit is None:
            return None, 0
        line, word = hit
        if allow_default and word.strip("\"'").lower() == "default":
            return None, line
        return self.parse_number(word, line, field, minimum=minimum, strict=strict,
                                 unit=unit), line

    def parse_number(self, word: str, line: int, field: str, *, minimum: float | None = None,
                     strict: bool = False, unit: str = "") -> float:
        """``word`` as a finite float, checked against ``minimum``; errors name ``line`` and
        ``field``."""
        if not _is_number(word):
            raise self.error(line, field, f"expected a decimal number, got {word!r}")
        value = float(word.replace("d", "e").replace("D", "e"))
        if not math.isfinite(value):
            raise self.error(line, field, f"expected a finite number, got {word!r}")
        if minimum is not None and (value <= minimum if strict else value < minimum):
            sign = ">" if strict else "≥"
            suffix = f" {unit}" if unit else ""
            raise self.error(line, field, f"must be {sign} {minimum:g}{suffix}, got {word}")
        return value

    def integer(self, field: str, *, minimum: int | None = None, maximum: int | None = None,
                required: bool = True) -> tuple[int | None, int]:
        """The whole number of ``field`` and its line (None, 0 when absent and not
        ``required``).

        Raises:
            InputFileError: missing, not a whole number (``11.5``, ``1e1``), or out of
                ``minimum``…``maximum``.
        """
        hit = self.find(field, required=required)
        if hit is None:
            return None, 0
        line, word = hit
        if _INTEGER.fullmatch(word) is None:
            raise self.error(line, field, f"expected a whole number (a count), got {word!r}")
        value = int(word)
        if (minimum is not None and value < minimum) or (maximum is not None
                                                         and value > maximum):
            low = "" if minimum is None else f"≥ {minimum}"
            high = "" if maximum is None else f"≤ {maximum}"
            bound = " and ".join(b for b in (low, high) if b)
            raise self.error(line, field, f"must be {bound}, got {value}")
        return value, line

    def flag(self, field: str) -> tuple[bool, int]:
        """The flag of ``field`` (``True``/``False``, also ``T``/``F``, any case) and its
        line.

        Raises:
            InputFileError: missing, or not True/False.
        """
        line, word = self.find(field)
        key = word.strip("\"'").lower()
        if key in _TRUE:
            return True, line
        if key in _FALSE:
            return False, line
        raise self.error(line, field, f"expected a flag True or False, got {word!r}")

    def string(self, field: str) -> tuple[str, int]:
        """The text of ``field`` (a quoted string without its quotes, or one bare word) and
        its line.

        Raises:
            InputFileError: missing, an unterminated quote, or empty.
        """
        line, word = self.find(field)
        if word[0] in "\"'":
            if len(word) < 2 or word[-1] != word[0]:
                raise self.error(line, field, f"the quoted string {word} has no closing quote")
            word = word[1:-1]
        if not word.strip():
            raise self.error(line, field, "expected a non-empty quoted string")
        return word, line

    # -- tables ---------------------------------------------------------------------------

    def table(self, required: tuple[str, ...], count: int, count_field: str) -> Table:
        """The table whose header line starts with the column names ``required``
        (case-insensitive), then a line of units, then ``count`` rows of as many numbers as
        the header has names.

        Raises:
            InputFileError: no header line; a required column missing from the header; no
                units line; fewer rows than ``count`` (the line where a row was expected is
                named); a row with too few or too many numbers; a number that does not parse.
        """
        first = required[0].lower()
        header_line = next((n for n, text in enumerate(self.lines, start=1)
                            if text.split()[:1] and text.split()[0].lower() == first), None)
        if header_line is None:
            raise self.error(len(self.lines), required[0],
                             "missing table: no line starts with the column names "
                             + " ".join(required))
        columns = tuple(self.lines[header_line - 1].split())
        names = [c.lower() for c in columns]
        for k, name in enumerate(required):
            if k >= len(names) or names[k] != name.lower():
                raise self.error(header_line, name,
                                 f"expected the table's columns to start with "
                                 f"{' '.join(required)}, got {' '.join(columns)}")
        if len(set(names)) != len(names):
            raise self.error(header_line, required[0], "a column name appears twice in "
                             + " ".join(columns))
        units_line = header_line + 1
        units = tuple(self.lines[units_line - 1].split()) if units_line <= len(self.lines) else ()
        if not units or _is_number(units[0]):
            raise self.error(units_line, required[0],
                             "expected a line of units, e.g. (-) (kg/m), below the column names")
        data = np.empty((count, len(columns)))
        for row in range(count):
            line = units_line + 1 + row
            words = self.lines[line - 1].split() if line <= len(self.lines) else []
            if not words or not _is_number(words[0]):
                raise self.error(line, required[0],
                                 f"the table has {row} rows, {count_field} = {count} asks for "
                                 f"{count}; expected a row of {len(columns)} numbers here")
            if len(words) != len(columns):
                raise self.error(line, required[0],
                                 f"row {row + 1} has {len(words)} numbers, expected "
                                 f"{len(columns)} (one per column: {' '.join(columns)})")
            for k, word in enumerate(words):
                data[row, k] = self.parse_number(word, line, columns[k])
        data.flags.writeable = False
        return Table(columns, units, data, units_line + 1)
