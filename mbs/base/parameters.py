"""The vocabulary of a model's parameter table: units, kinds and the rules values must meet.

A model module states ``PARAMETERS`` (name → default, unit, meaning) and may state ``RULES``
(name → :class:`Rule`): what the quantity is, and the :class:`Bound` its value must meet in the
engine model (and, when stricter, in the analytical model). Whether a value must be an integer
or a flag follows from the parameter's default and unit (:func:`is_integer`, :func:`is_flag`).
The command line checks ``--set`` values by these rules (:mod:`mbs.app.usage`).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping
from typing import Any, NamedTuple

from .errors import ModelError

#: The unit of a flag parameter (0 or 1) in a model's ``PARAMETERS`` table.
FLAG_UNIT = "1/0"
#: Units that name no physical unit (a dimensionless number, a flag, a file path, text).
NO_UNITS = frozenset({"", "-", FLAG_UNIT, "path"})


class Bound(NamedTuple):
    """A bound on a value: its text in messages (ASCII and as the engine writes it) and test."""

    ascii: str
    text: str
    holds: Callable[[float], bool]


POSITIVE = Bound("> 0", "> 0", lambda v: v > 0.0)
NON_NEGATIVE = Bound(">= 0", "≥ 0", lambda v: not v < 0.0)


def at_least(low: float) -> Bound:
    """The bound value ≥ ``low`` (e.g. the smallest count of elements or modes)."""
    return Bound(f">= {low:g}", f"≥ {low:g}", lambda v: not v < low)


def at_most(high: float) -> Bound:
    """The bound value ≤ ``high`` (e.g. a cap on a count that keeps a run within memory)."""
    return Bound(f"<= {high:g}", f"≤ {high:g}", lambda v: not v > high)


def between(low: float, high: float, *, above: bool = False) -> Bound:
    """The bound ``low`` ≤ value ≤ ``high`` (``above``: value > ``low``), e.g. a count from 1 to
    a cap, or a physical range."""
    if not low < high:
        raise ValueError(f"between: low = {low:g} must be smaller than high = {high:g}")
    first = Bound(f"> {low:g}", f"> {low:g}", lambda v: v > low) if above else at_least(low)
    return Bound(f"{first.ascii} and <= {high:g}", f"{first.text} and ≤ {high:g}",
                 lambda v: first.holds(v) and not v > high)


class Rule(NamedTuple):
    """What a quantity is and the bound its value meets (None: any finite number).

    ``model`` is the bound in the engine model (``build``); ``analysis`` the bound in the
    analytical model when it differs (None: the engine model's); ``note`` a remark that error
    messages add after the bound (e.g. "0: the rotor is a rigid disc").
    """

    what: str
    model: Bound | None
    analysis: Bound | None = None
    note: str = ""


def has_unit(unit: str) -> bool:
    """Whether ``unit`` is a physical unit worth printing (not "-", "1/0", "path" or empty)."""
    return unit not in NO_UNITS


def is_flag(default: Any, unit: str) -> bool:
    """Whether a parameter is a flag (0 or 1): its default is a bool or its unit is "1/0"."""
    return isinstance(default, bool) or unit == FLAG_UNIT


def is_integer(default: Any, unit: str) -> bool:
    """Whether a parameter takes whole numbers: its default is an int (and it is no flag)."""
    return isinstance(default, int) and not is_flag(default, unit)


def checked_parameters(model: str, table: Mapping[str, tuple], rules: Mapping[str, Rule],
                       params: Mapping[str, Any]) -> dict:
    """A model's parameters: the defaults of ``table`` (name → default, unit, meaning) updated
    by ``params``, each converted and checked against ``rules`` (an int for integers and
    flags, text for text parameters); a :class:`~mbs.base.errors.ModelError` naming the model,
    the parameter and the rule it breaks otherwise (an unknown name lists the valid ones)."""
    p = {k: v[0] for k, v in table.items()}
    for k, v in params.items():
        if k not in table:
            raise ModelError(f"{model}: unknown parameter {k!r}. Valid parameters: "
                             f"{list(table)}")
        p[k] = v
    for k, (default, unit, _) in table.items():
        if isinstance(default, str):
            if not isinstance(p[k], (str, os.PathLike)):
                raise ModelError(f"{model}: parameter {k} must be text, got {p[k]!r}")
            p[k] = str(p[k])
            continue
        p[k] = _checked_number(model, k, p[k], default, unit, rules.get(k))
    return p


def _checked_number(model: str, name: str, v: Any, default: Any, unit: str,
                    rule: Rule | None) -> float | int:
    if isinstance(v, bool):
        v = int(v)
    try:
        x = float(v)
    except (TypeError, ValueError):
        where = f" in {unit}" if has_unit(unit) else ""
        raise ModelError(f"{model}: parameter {name} must be a number{where}, got {v!r}"
                         ) from None
    if not math.isfinite(x):
        raise ModelError(f"{model}: parameter {name} must be finite, got {x}")
    whole = is_integer(default, unit)
    if is_flag(default, unit):
        if x not in (0.0, 1.0):
            raise ModelError(f"{model}: parameter {name} must be 0 or 1, got {v!r}")
        return int(x)
    if whole and not x.is_integer():
        raise ModelError(f"{model}: parameter {name} must be an integer, got {v!r}")
    if rule is not None and rule.model is not None and not rule.model.holds(x):
        note = f" ({rule.note})" if rule.note else ""
        kind = "an integer " if whole else ""
        shown = f"{rule.model.text} {unit}" if has_unit(unit) else rule.model.text
        raise ModelError(f"{model}: parameter {name} must be {kind}{shown}{note}, got "
                         f"{int(x) if whole else x}")
    return int(x) if whole else x
