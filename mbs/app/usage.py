"""What the command line shares: its exit codes, its one-line usage error, the check of a
``--set`` value against the model's parameter rules (:mod:`mbs.base.parameters`), and how a key
figure prints. The CLI, the sweeps and the viewer command import it.
"""

from __future__ import annotations

import math
from typing import Any

from ..base.parameters import Bound, has_unit, is_flag, is_integer

EXIT_USAGE = 2
EXIT_FAILED = 1

class UsageError(Exception):
    """A one-line user error (exit code 2)."""


def parse_value(text: str):
    """A command-line value: true/yes/on → 1.0, false/no/off → 0.0, a number, or the text."""
    low = text.strip().lower()
    if low in ("true", "yes", "on"):
        return 1.0
    if low in ("false", "no", "off"):
        return 0.0
    try:
        return float(text)
    except ValueError:
        pass
    return text


def check_setting(name: str, text: str, default: Any, unit: str, bound: Bound | None = None,
                  note: str = "") -> Any:
    """The value of ``--set name=text`` for a parameter of default ``default`` and ``unit``.

    A text default takes the text as it is. Otherwise the value must be a number (true/false,
    yes/no, on/off read as 1/0), finite, 0 or 1 for a flag (see :func:`is_flag`), a whole
    number for an integer (see :func:`is_integer`), and meet ``bound``; it is returned as the
    default's type (bool, int or float). Raises :class:`UsageError` naming the parameter, its
    unit and the valid range.
    """
    if isinstance(default, str):
        return text.strip()
    shown = text.strip()
    value = parse_value(text)
    real_unit = has_unit(unit)
    if not isinstance(value, float):
        where = f" in {unit}" if real_unit else ""
        raise UsageError(f"parameter {name} needs a number{where}, got {shown!r}")
    extra = f" ({note})" if note else ""
    if is_flag(default, unit):
        if value not in (0.0, 1.0):
            raise UsageError(f"parameter {name} must be 0 or 1 (also true/false, on/off, "
                             f"yes/no){extra}, got {shown}")
        return type(default)(value)
    limit = f" {bound.text}" if bound is not None else ""
    if is_integer(default, unit):
        if not (math.isfinite(value) and value.is_integer()):
            raise UsageError(f"parameter {name} must be an integer{limit}{extra}, got {shown}")
    elif not math.isfinite(value):
        if bound is not None:
            what = f"{limit} {unit}" if real_unit else limit
        else:
            what = f" (in {unit})" if real_unit else ""
        raise UsageError(f"parameter {name} must be a finite number{what}{extra}, got {shown}")
    if bound is not None and not bound.holds(value):
        kind = "an integer " if is_integer(default, unit) else ""
        what = f"{bound.text} {unit}" if real_unit else bound.text
        raise UsageError(f"parameter {name} must be {kind}{what}{extra}, got {shown}")
    return int(value) if is_integer(default, unit) else float(value)


def format_number(value: float) -> str:
    """A number to 5 significant digits (an int as it is; 10000 to 999999 to the unit, without
    an exponent); nan and inf in words."""
    if isinstance(value, int) and not isinstance(value, bool):
        return str(value)
    value = float(value)
    if math.isnan(value):
        return "not a number"
    if math.isinf(value):
        return "infinite" if value > 0 else "-infinite"
    if 1e4 <= abs(value) < 1e6:
        return f"{value:.0f}"
    return f"{value:.5g}"


def format_figure(value: Any, unit: str = "", absent: str = "not reached") -> str | None:
    """A key figure as it prints: a number to 5 significant digits with its unit, a short list
    of numbers in brackets, a boolean as yes/no, None as ``absent``; None for a value that
    does not print on one line (an array, a table)."""
    if hasattr(value, "item") and getattr(value, "ndim", None) == 0:
        value = value.item()
    suffix = f" {unit}" if has_unit(unit) else ""
    if value is None:
        return absent
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (int, float)):
        return format_number(value) + suffix
    if isinstance(value, str):
        return value
    if isinstance(value, (list, tuple)) and 0 < len(value) <= 6 and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        return "(" + ", ".join(format_number(v) for v in value) + ")" + suffix
    return None
