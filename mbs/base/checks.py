"""Checks of scalar inputs, shared by every layer: one rule each, one message format.

Each check returns the converted value (``float`` or ``int``) or raises an error whose message
names the item and the rule it breaks, e.g. ``"point_masses[1] must be >= 0 kg, got -5.0"``.
The caller picks the exception classes: :class:`~mbs.base.errors.ModelError` (a ValueError)
by default; the numerical helpers raise TypeError for a wrong type and ValueError for a bad
value.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from .errors import ModelError

__all__ = ["finite_scalar", "positive_int"]


def _is_real(value: object) -> bool:
    """A real number that is not a bool: int, float, numpy integer or floating, or a 0-d
    numpy array of one of those."""
    if isinstance(value, (bool, np.bool_)):
        return False
    if isinstance(value, numbers.Real):
        return True
    return isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf"


def finite_scalar(value: object, what: str, *, minimum: float | None = None,
                  strict: bool = False, unit: str = "", error: type[Exception] = ModelError,
                  type_error: type[Exception] | None = None) -> float:
    """``value`` as a float: a finite real number (not a bool), ``>= minimum`` (``> minimum``
    with ``strict``) when a minimum is given.

    Args:
        value: the number to check.
        what: the item as the message names it, e.g. ``"body 'arm': mass"``.
        minimum: the lower bound, or None for none.
        strict: the bound is exclusive (``> minimum``).
        unit: the unit of the bound in the message, e.g. ``"kg"`` (none by default).
        error: the exception class for a value that is not finite or breaks the bound.
        type_error: the exception class for a value that is not a real number (default:
            ``error``).

    Raises:
        type_error: ``"<what> must be a real number, got <type> <value>"``.
        error: ``"<what> must be finite (no NaN or inf), got <v>"`` or
            ``"<what> must be > <minimum> [unit], got <v>"`` (``>=`` unless ``strict``).
    """
    if not _is_real(value):
        raise (type_error or error)(
            f"{what} must be a real number, got {type(value).__name__} {value!r}")
    try:
        v = float(value)
    except OverflowError:  # an int beyond the float range
        v = math.inf if value > 0 else -math.inf
    if not math.isfinite(v):
        raise error(f"{what} must be finite (no NaN or inf), got {v}")
    if minimum is not None and (v <= minimum if strict else v < minimum):
        bound = f"{'>' if strict else '>='} {minimum:g}{' ' + unit if unit else ''}"
        raise error(f"{what} must be {bound}, got {v}")
    return v


def positive_int(value: object, what: str, *, minimum: int = 1,
                 error: type[Exception] = ModelError,
                 type_error: type[Exception] | None = None) -> int:
    """``value`` as an int: an integer (Python or numpy, not a bool) ``>= minimum`` (1 by
    default).

    Raises:
        type_error: ``"<what> must be an int, got <type> <value>"`` (default class: ``error``).
        error: ``"<what> must be >= <minimum>, got <value>"``.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise (type_error or error)(
            f"{what} must be an int, got {type(value).__name__} {value!r}")
    if value < minimum:
        raise error(f"{what} must be >= {minimum}, got {value}")
    return int(value)


def state_vector(value: object, names: list[str], what: str,
                 kind: str = "coordinates") -> np.ndarray:
    """``value`` as a float array with one finite entry per name of ``names`` (a model's
    ``kind``: coordinates or velocities); a ``ModelError`` names ``what`` and, for a
    non-finite entry, the coordinate."""
    n = len(names)
    try:
        x = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ModelError(f"{what} must be numeric, got {value!r:.60}") from None
    if x.shape != (n,):
        raise ModelError(f"{what} must have shape ({n},) — {kind} {list(names)}; "
                         f"got {x.shape}")
    if not np.all(np.isfinite(x)):
        k = int(np.flatnonzero(~np.isfinite(x))[0])
        raise ModelError(f"{what} must be finite (no NaN or inf); '{names[k]}' is {x[k]}")
    return x
