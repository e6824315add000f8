"""The vocabulary of a model's parameter table: units, kinds and the rules values must meet.

A model module states ``PARAMETERS`` (name → default, unit, meaning) and may state ``RULES``
(name → :class:`Rule`): what the quantity is, and the :class:`Bound` its value must meet in the
engine model (and, when stricter, in the analytical model). Whether a value must be an integer
or a flag follows from the parameter's default and unit (:func:`is_integer`, :func:`is_flag`).
The command line checks ``--set`` values by these rules (:mod:`mbs.app.usage`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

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
