"""What every integrator chunk shares: the ``info`` layout, the samples and the after-step block.

An integrator runs as a numba loop over one chunk of output samples (:mod:`mbs.solve.explicit`,
:mod:`mbs.solve.genalpha`); :func:`mbs.simulate` calls it chunk by chunk and reads the chunk's
outcome and the run's counters from the float array ``info`` (``INFO_SIZE`` slots, named
below). Each slot holds one quantity. A call takes at most ``info[I_BUDGET]`` steps, so that it
returns within a bounded wall time (Ctrl-C acts between calls); the driver calls again, with
the state carried in y, ``info`` and the integrator's own carried arrays, until the chunk's
samples are written: the steps are the same as those of one uninterrupted call.

The helpers that take the model and the workspace are ``hot`` kernels (:mod:`mbs.base.jit`):
called from an integrator's loop they cost no reference counting of those ~130 arrays, which
an ordinary numba function (or one inlined into the loop) pays on every call, ~1 µs a step.

A chunk writes the state of its samples only (q and v from the integrator's dense output, or
the state after a step), at no cost in evaluations; the accelerations and reactions of the
samples come afterwards from :data:`mbs.core.entry.SAMPLES`, one evaluation per sample, and
only when asked for (``simulate(..., accelerations=False)`` skips them).
"""

from __future__ import annotations

import numpy as np

from ..base.codes import NON_FINITE, OK
from ..base.jit import hot
from ..core.kernels import project_state

I_STATUS = 0  # status code of the last chunk (mbs.base.codes: OK, NON_FINITE, …)
I_NOUT = 1  # output samples the last chunk wrote
I_STEPS = 2  # steps taken, rejected ones included (summed over the chunks)
I_NFEV = 3  # right-hand-side evaluations (summed over the chunks)
I_NREJ = 4  # rejected steps of the adaptive methods (summed over the chunks)
I_BAD = 5  # index in y of the first non-finite entry, after a NON_FINITE stop
I_T = 6  # time reached by the last chunk [s]
I_H = 7  # adaptive methods: the next step size, carried from chunk to chunk [s]
I_JAC = 8  # generalized-α: 1 while the inverted iteration matrix carried in ``jac`` is valid
I_BUDGET = 9  # the most steps (rejected ones included) one call may take; a call stopped there
#               leaves the status OK and its chunk unfinished, and the next call resumes it
I_DONE = 10  # fixed-step methods: the steps of the current chunk taken by the calls so far
I_FSAL = 11  # adaptive methods: 1 while K[0] of the carried stages is f(t, y) at info[I_T]
I_ERR_OLD = 12  # adaptive methods: the scaled error of the last accepted step (0: none yet)
I_REJECTED = 13  # adaptive methods: 1 when the last trial step was rejected
I_OUT_STOP = 14  # adaptive methods: the call returns after the step that writes its sample
#                 I_OUT_STOP − 1 (0: all of them), the later samples of that step written too
INFO_SIZE = 15


@hot()
def first_non_finite(y):
    """Index of the first NaN or infinite entry of ``y``, or −1."""
    for i in range(y.size):
        if not np.isfinite(y[i]):
            return i
    return -1


@hot()
def write_sample(m, ws, um, t, y, row):
    """y put on the prescribed laws at ``t`` [s] with unit quaternions, then copied into the
    sample's ``row``; no evaluation of the equations (the samples' q̈ and reactions come from
    :data:`mbs.core.entry.SAMPLES`)."""
    project_state(m, y, t, ws, um)
    for i in range(y.size):
        row[i] = y[i]


@hot()
def after_step(m, ws, um, t, y, info):
    """The block after every accepted step to time ``t`` [s]: y's prescribed coordinates put on
    their laws and its quaternions normalized, y checked (a non-finite entry: its index into
    ``info[I_BAD]``, and ``NON_FINITE`` returned). Returns ``OK`` or ``NON_FINITE``."""
    project_state(m, y, t, ws, um)
    bad = first_non_finite(y)
    if bad >= 0:
        info[I_BAD] = bad
        return NON_FINITE
    return OK


@hot()
def end_chunk(info, status, nout, steps, nfev, t):
    """The call's outcome into ``info``: its status, the samples written into its output
    arrays and the time reached [s]; its steps and evaluations added to the run's counts."""
    info[I_STATUS] = status
    info[I_NOUT] = nout
    info[I_STEPS] += steps
    info[I_NFEV] += nfev
    info[I_T] = t
