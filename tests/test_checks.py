"""Tests of mbs.base.checks: the shared scalar rules and their messages."""

from __future__ import annotations

import numpy as np
import pytest

from mbs.base.checks import finite_scalar, positive_int
from mbs.base.errors import ModelError


@pytest.mark.parametrize("value", [2, 2.0, np.float32(2.0), np.int64(2), np.array(2.0)])
def test_finite_scalar_accepts_real_numbers(value):
    v = finite_scalar(value, "x")
    assert type(v) is float and v == 2.0


@pytest.mark.parametrize("value", [True, np.bool_(False), "2", None, 1j, np.array([2.0])])
def test_finite_scalar_rejects_what_is_not_a_real_number(value):
    with pytest.raises(ModelError, match=r"body 'arm': mass must be a real number, got "):
        finite_scalar(value, "body 'arm': mass")


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf, 10**400])
def test_finite_scalar_rejects_non_finite(value):
    with pytest.raises(ModelError, match=r"x must be finite \(no NaN or inf\)"):
        finite_scalar(value, "x")


def test_finite_scalar_bounds_and_error_classes():
    assert finite_scalar(0.0, "x", minimum=0.0) == 0.0
    with pytest.raises(ModelError, match=r"^x must be > 0, got 0.0$"):
        finite_scalar(0.0, "x", minimum=0.0, strict=True)
    with pytest.raises(ValueError, match=r"^m must be >= 0 kg, got -5.0$"):
        finite_scalar(-5, "m", minimum=0.0, unit="kg", error=ValueError)
    with pytest.raises(TypeError, match="must be a real number"):
        finite_scalar("a", "x", error=ValueError, type_error=TypeError)
    with pytest.raises(ValueError, match="must be finite") as info:
        finite_scalar(np.nan, "x", error=ValueError, type_error=TypeError)
    assert not isinstance(info.value, ModelError)


def test_positive_int():
    assert positive_int(np.int32(3), "n") == 3
    assert positive_int(0, "n", minimum=0) == 0
    with pytest.raises(ModelError, match=r"^n must be >= 1, got 0$"):
        positive_int(0, "n")
    for bad in (True, 2.0, "2", None):
        with pytest.raises(TypeError, match=r"^n must be an int, got "):
            positive_int(bad, "n", error=ValueError, type_error=TypeError)
    with pytest.raises(ValueError, match=r"^n must be >= 3, got 2$"):
        positive_int(2, "n", minimum=3, error=ValueError)
