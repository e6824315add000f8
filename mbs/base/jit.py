"""The numba decorator of the hot path.

The kernels that run once or more per right-hand-side evaluation (kinematics, forces,
assembly, the solve, the flexible-body terms) are compiled *without numba's reference
counting* (``_nrt=False``). With it on, every read of an array field of the compiled model or
of the workspace costs an atomic increment and decrement of the array's reference count; a
profile of the forward dynamics of a 4-link chain put ~85 % of its time there, and turning it
off took it from 5.3 to 1.5 µs.

Beside it: :data:`REASSOCIATE`, the floating-point freedom the kernels' dot products are
compiled with, and :func:`dot`, the one dot product of contiguous runs they share.

The rule it brings: a hot kernel never allocates (``np.empty`` and friends do not compile in
it); its scratch memory comes from the :class:`~mbs.core.compiled.Workspace`. Functions it calls
inherit the setting.
"""

from __future__ import annotations

from numba import njit


def hot(**options):
    """``numba.njit(cache=True, _nrt=False, **options)``: a cached, allocation-free kernel."""
    return njit(cache=True, _nrt=False, **options)


#: Floating-point freedom of the kernels' dot products and matrix–vector products
#: (``hot(fastmath=REASSOCIATE)``): reassociation and contraction, so that the compiler
#: vectorizes them, their results differing from sequential sums by round-off; no assumption
#: on NaN or infinity, so that a non-finite value still fails the checks.
REASSOCIATE = {"reassoc", "contract"}


@hot(inline="always")
def dot(x, y, n):
    """``Σ_k x[k]·y[k]`` over ``k < n`` (vectorized where the caller allows reassociation)."""
    acc = 0.0
    for k in range(n):
        acc += x[k] * y[k]
    return acc
