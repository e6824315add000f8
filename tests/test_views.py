"""flat_view (mbs.base.views) against numpy's slice-and-reshape."""

from __future__ import annotations

import numpy as np
from numba import njit

from mbs.base.views import flat_view


@njit(cache=True)
def _views(a, start, n):
    """Copies of four views of ``a`` from ``start``: (n,), (3, n), (n, 3, 3), (3, 3, n, n)."""
    return (flat_view(a, start, (n,)).copy(), flat_view(a, start, (3, n)).copy(),
            flat_view(a, start, (n, 3, 3)).copy(), flat_view(a, start, (3, 3, n, n)).copy())


@njit(cache=True)
def _write(a, start, n):
    v = flat_view(a, start, (n, 2))
    v[n - 1, 1] = -1.0


def test_flat_view_equals_numpy_reshape_and_shares_the_data():
    rng = np.random.default_rng(0)
    for n in (1, 2, 4):
        a = rng.normal(size=200)
        a.flags.writeable = False  # the compiled model's arrays are read-only
        for start in (0, 7, 200 - 9 * n * n):
            got = _views(a, start, n)
            for view, shape in zip(got, ((n,), (3, n), (n, 3, 3), (3, 3, n, n)), strict=True):
                size = int(np.prod(shape))
                np.testing.assert_array_equal(view, a[start:start + size].reshape(shape))
    b = np.zeros(20)
    _write(b, 4, 3)
    assert b[4 + 5] == -1.0 and np.count_nonzero(b) == 1
