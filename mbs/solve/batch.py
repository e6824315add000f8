"""The batched integrator kernel: many independent cases of one model in one numba call.

The cases share the model's structure — their :class:`~mbs.core.compiled.ModelArrays` have the
same numba types and the same shapes — and differ in their numbers (masses, stiffnesses, drive
levels, law parameters, records of one length) and their initial states. Their arrays are
stacked field by field along a new first axis (:func:`stack_arrays`); inside the kernel,
:func:`case_arrays` takes case c's views of them, a :class:`ModelArrays` of exactly the type
of one case's own arrays, so that each case runs the single-run chunk of
:mod:`mbs.solve.explicit` (its steps, its step size control, its dense output) from its own
state with its own step size, chunk by chunk as :func:`mbs.simulate` runs it: a case gives
the samples ``simulate`` gives it on its own. :func:`mbs.solve.ensemble.simulate_many` is
the Python side.
"""

from __future__ import annotations

import numpy as np
from numba import types
from numba.extending import overload

from ..base.codes import OK
from ..base.jit import hot
from ..base.signatures import SPECIALISED_RHS_TYPE, USER_FORCE_TYPE, USER_MOTION_TYPE
from ..core.compiled import ModelArrays
from ..core.entry import F1, F2, Kernel
from .chunk import I_BUDGET, I_NOUT, I_OUT_STOP, I_STATUS, I_STEPS, I_T
from .explicit import _dop853_chunk, _dopri5_chunk

F3 = types.float64[:, :, ::1]
I1 = types.int64[::1]

#: The method codes of :data:`MANY`.
METHOD_DOPRI5 = 0
METHOD_DOP853 = 1

_dopri5 = hot()(_dopri5_chunk)
_dop853 = hot()(_dop853_chunk)


def stack_arrays(arrays: list[ModelArrays]) -> ModelArrays:
    """The cases' arrays stacked field by field along a new first axis (C-contiguous, so that
    case c's view of each is C-contiguous as its own array is); the scalar fields, equal in
    all cases, as they are. The caller checks that the cases have equal layouts and shapes."""
    first = arrays[0]
    fields = {}
    for k, name in enumerate(ModelArrays._fields):
        if isinstance(first[k], np.ndarray):
            fields[name] = np.ascontiguousarray(np.stack([a[k] for a in arrays]))
        else:
            fields[name] = first[k]
    return ModelArrays(**fields)


def case_arrays(stacked, c):
    """Case ``c``'s :class:`ModelArrays` from the stacked arrays (views; in the kernels)."""
    values = [f[c] if isinstance(f, np.ndarray) else f for f in stacked]
    return ModelArrays(*values)


@overload(case_arrays, inline="always", jit_options={"_nrt": False})
def _case_arrays_kernel(stacked, c):
    """Compiled :func:`case_arrays`: one tuple construction, its source made from the field
    types (an array field is indexed, a scalar one passed through)."""
    parts = [f"stacked[{k}][c]" if isinstance(t, types.Array) else f"stacked[{k}]"
             for k, t in enumerate(stacked.types)]
    namespace = {"ModelArrays": ModelArrays}
    exec(f"def impl(stacked, c):\n    return ModelArrays({', '.join(parts)})\n", namespace)
    return namespace["impl"]


def integrate_cases(stacked, ws, uf, um, sf, sp, use_sf, y, K, W, t_grid, bounds, rtol, atol,
                    hmax, max_steps, out_y, info, first, stop, method):
    """Integrate cases ``first`` … ``stop`` − 1 one after another over the output times
    ``t_grid`` [s]: case c from its state ``y[c]`` at ``t_grid[0]`` (on its laws, its sample
    0 written already; its state at the end left there) into its samples ``out_y[c]`` (nt,
    ny), with its own ``info[c]`` (the slots of :mod:`mbs.solve.chunk`: ``I_H`` its first
    step, set by the caller; ``I_STATUS`` not OK: the case is skipped; ``I_NOUT`` at the end:
    its samples, sample 0 included). The samples are integrated chunk by chunk between the
    indices ``bounds`` as :func:`mbs.simulate` does (a chunk's call returns after the step
    that passes its last sample), each chunk in one call of the single-run chunk kernel, so
    that the steps are those of ``simulate``. ``method``: :data:`METHOD_DOPRI5` or
    :data:`METHOD_DOP853`; ``K`` and ``W`` are the chunk's stages and scratch, shared. With
    ``use_sf`` the cases' specialised right-hand side ``sf`` (one structure) runs, case c with
    its numbers ``sp[c]`` (:mod:`mbs.core.specialise`)."""
    for c in range(first, stop):
        m = case_arrays(stacked, c)
        case_info = info[c]
        if case_info[I_STATUS] != OK:
            continue
        filled = 1
        t_call = t_grid[0]
        for k in range(bounds.size - 1):
            c1 = bounds[k + 1]
            if filled >= c1:  # a step has written this chunk's samples, as in simulate
                continue
            remaining = max_steps - int(case_info[I_STEPS])
            # one call per chunk: a budget past the steps left, so that the chunk stops at
            # max_steps with MAX_STEPS, as simulate's next call would
            case_info[I_BUDGET] = remaining + 1.0
            case_info[I_OUT_STOP] = c1 - filled
            if method == METHOD_DOP853:
                _dop853(m, ws, uf, um, sf, sp[c], use_sf, y[c], K, W, t_call, t_grid[filled:],
                        rtol, atol, hmax, remaining, out_y[c, filled:], case_info)
            else:
                _dopri5(m, ws, uf, um, sf, sp[c], use_sf, y[c], K, W, t_call, t_grid[filled:],
                        rtol, atol, hmax, remaining, out_y[c, filled:], case_info)
            filled += int(case_info[I_NOUT])
            t_call = case_info[I_T]
            if case_info[I_STATUS] != OK:
                break
        case_info[I_NOUT] = filled


#: The batched adaptive integrators (:func:`integrate_cases`).
MANY = Kernel("many", integrate_cases, lambda M, W: types.void(
    M, W, USER_FORCE_TYPE, USER_MOTION_TYPE, SPECIALISED_RHS_TYPE, F2, types.boolean, F2, F2,
    F2, F1, I1, types.float64,
    types.float64, types.float64, types.int64, F3, F2, types.int64, types.int64,
    types.int64), hot=True)
