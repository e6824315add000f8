"""``simulate_many``: many independent cases of one model integrated in one numba call.

An ensemble — the same structure with other numbers (a parameter grid: masses, stiffnesses,
drive levels; ground-motion records of one length) or other initial states — runs through
:mod:`mbs.solve.batch`: the cases' arrays stacked, one call of the compiled kernel integrating
case after case, each from its own state with its own step size, so that the Python cost of a
run (checks, allocation, the entry point's unboxing of the model's ~70 arrays, the chunk
calls) is paid once per call instead of once per case. A case gives the samples
:func:`mbs.simulate` gives it on its own (the same steps: ``tests/test_ensemble.py``).
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np

from ..base.checks import positive_int, state_vector
from ..base.codes import OK
from ..base.errors import ModelError
from ..core.compiled import CompiledModel, array_layout
from ..core.entry import (
    PROJECT_SOLVE,
    SAMPLES,
    SOLVE,
    entry_point,
    kernel_for,
    user_functions,
)
from .batch import MANY, METHOD_DOP853, METHOD_DOPRI5, stack_arrays
from .chunk import I_H, I_NOUT, I_STATUS, I_T, INFO_SIZE
from .defaults import ATOL, MAX_SAMPLES, RTOL
from .explicit import SCRATCH_ROWS, STAGE_ROWS
from .result import Result
from .simulate import (
    _Progress,
    _specialised,
    as_compiled,
    check_max_step,
    chunk_bounds,
    failure_message,
    make_result,
    output_intervals,
    run_arguments,
)

#: The methods of :func:`simulate_many` and their codes in :data:`mbs.solve.batch.MANY`.
ENSEMBLE_METHODS = {"dopri5": METHOD_DOPRI5, "dop853": METHOD_DOP853}
#: A kernel call integrates as many cases as take about this long [s] (measured on the
#: previous call), so that Ctrl-C, acting between calls, answers within about that time.
CALL_SECONDS = 0.15


def _cases(models, q0, v0) -> tuple[list[CompiledModel], list[np.ndarray]]:
    """One compiled model and one initial state [q0, v0] per case."""
    single = isinstance(models, CompiledModel) or hasattr(models, "compile")
    if single:
        n = next((len(s) for s in (q0, v0) if s is not None), 1)
        compiled = [as_compiled(models)] * n
    else:
        if not isinstance(models, Sequence) or len(models) == 0:
            raise ModelError("simulate_many: models must be a Model or CompiledModel, or a "
                             "non-empty sequence of them (one per case)")
        compiled = [as_compiled(m) for m in models]
        n = len(compiled)
    states = []
    for name, given in (("q0", q0), ("v0", v0)):
        if given is not None and len(given) != n:
            raise ModelError(f"simulate_many: {name} must have one row per case ({n}), got "
                             f"{len(given)}")
    for c, cm in enumerate(compiled):
        parts = []
        for name, given, default, names, kind in (
                ("q0", q0, cm.q0, cm.q_names, "coordinates"),
                ("v0", v0, cm.v0, cm.v_names, "velocities")):
            row = None if given is None else given[c]
            parts.append(default.copy() if row is None else
                         state_vector(row, names, f"simulate_many: {name}[{c}]", kind))
        states.append(np.concatenate(parts))
    return compiled, states


def _group_key(cm: CompiledModel, rhs: tuple) -> tuple:
    """Cases with equal keys run in one stacked call: equal array types and shapes, equal
    scalar fields, the same user functions, and, with ``specialise``, the same specialised
    right-hand side (``rhs`` of :func:`mbs.solve.simulate._specialised`: one structure)."""
    shapes = tuple(a.shape if isinstance(a, np.ndarray) else a for a in cm.arrays)
    pointer, numbers, use_sf, _ = rhs
    specialised = (pointer.address if use_sf else None, numbers.shape)
    return (array_layout(cm.arrays), shapes, id(cm.user_force), id(cm.user_motion),
            specialised)


def simulate_many(
    models,
    t_end: float,
    *,
    q0=None,
    v0=None,
    method: str = "dop853",
    dt_out: float | None = None,
    rtol: float = RTOL,
    atol: float = ATOL,
    max_step: float = np.inf,
    max_steps: int = 50_000_000,
    max_samples: int = MAX_SAMPLES,
    t0: float = 0.0,
    chunks: int = 50,
    accelerations: bool = True,
    specialise: bool = False,
    progress: bool | None = None,
) -> list[Result]:
    """Integrate many independent cases of one model from ``t0`` to ``t_end`` [s]; one
    :class:`Result` per case, in order.

    The cases: ``models`` a :class:`mbs.Model` or compiled model with initial states ``q0``
    (n, nq) and/or ``v0`` (n, nv), one row per case (a row None: the model's own); or a
    sequence of models of one structure, one per case (e.g. compiled with other parameters),
    with ``q0``/``v0`` None (their own states) or one row per case. Cases whose arrays have
    equal numba types and shapes and the same user functions are stacked and integrated in
    one numba call (:mod:`mbs.solve.batch`), case after case, each with its own step size;
    others form groups of their own. ``method`` "dop853" (the default) or "dopri5", with
    ``rtol``, ``atol``, ``max_step`` [s], ``dt_out`` [s], ``max_steps`` (per case),
    ``max_samples``, ``chunks`` and ``accelerations`` as in :func:`mbs.simulate`: each case's
    samples are those ``simulate(model, t_end, method=method, ...)`` with the same arguments
    gives it on its own (the same steps, chunk ends included; ``nfev`` too), its
    ``wall_time`` its share of the call that integrated it. ``specialise`` as in
    :func:`mbs.simulate`: the cases' specialised right-hand side (one per structure, each case
    with its own numbers).

    A call integrates the cases that take about :data:`CALL_SECONDS`; Ctrl-C between calls
    ends the ensemble: the cases integrated so far are complete, the others have status 1
    and their initial sample only. A case that fails (non-finite state, singular mass matrix,
    too many steps) has status −1 and its samples up to the failure; it does not stop the
    others. ``progress`` (default: when stderr is a terminal) shows a bar over the cases for
    ensembles that take longer than 2 s.

    Raises:
        ModelError: an argument breaks its rule (as in :func:`mbs.simulate`; ``method`` not
            one of :data:`ENSEMBLE_METHODS`; ``q0``/``v0`` not one row per case).
    """
    if method not in ENSEMBLE_METHODS:
        raise ModelError(f"simulate_many: method must be one of {list(ENSEMBLE_METHODS)}, "
                         f"got {method!r}")
    t0, t_end, span, dt_out, rtol, atol, max_step, max_steps, max_samples = run_arguments(
        "simulate_many", t0, t_end, dt_out, rtol, atol, max_step, max_steps, max_samples)
    n_out = output_intervals("simulate_many", span, dt_out, max_samples)
    check_max_step("simulate_many", method, span, max_step, max_steps)
    chunks = positive_int(chunks, "simulate_many: chunks")
    if not isinstance(specialise, (bool, np.bool_)):
        raise ModelError(f"simulate_many: specialise must be True or False, got "
                         f"{specialise!r}")
    compiled, states = _cases(models, q0, v0)
    t_grid = t0 + span * np.arange(n_out + 1) / n_out
    groups: dict[tuple, list[int]] = {}
    rhs = [_specialised(cm, method, bool(specialise)) for cm in compiled]
    for c, cm in enumerate(compiled):
        groups.setdefault(_group_key(cm, rhs[c]), []).append(c)
    results: list[Result | None] = [None] * len(compiled)
    prog = _Progress(progress, "[mbs] simulate_many", float(len(compiled)), unit="cases")
    done = [0]
    interrupted = False
    try:
        for members in groups.values():
            interrupted = _run_group([compiled[c] for c in members],
                                     [states[c] for c in members], [rhs[c] for c in members],
                                     bool(specialise), t_grid, method, rtol, atol,
                                     max_step, max_steps, chunks, accelerations, results,
                                     members, prog, done, interrupted)
    finally:
        prog.close()
    return results


def _run_group(cms: list[CompiledModel], states: list[np.ndarray], rhs: list[tuple],
               specialise: bool, t_grid: np.ndarray,
               method: str, rtol: float, atol: float, max_step: float, max_steps: int,
               chunks: int, accelerations: bool, results: list, where: list[int], prog: _Progress,
               done: list[int], interrupted: bool) -> bool:
    """Integrate one group of stacked cases (none when ``interrupted`` already); their Results
    into ``results[where[k]]``. Returns whether the ensemble is interrupted (Ctrl-C)."""
    n = len(cms)
    first_cm = cms[0]
    ws = first_cm.new_workspace()
    uf, um = user_functions(first_cm)
    samples = entry_point(first_cm, SAMPLES)
    ny = states[0].size
    nt = t_grid.size
    span = t_grid[-1] - t_grid[0]
    y = np.ascontiguousarray(np.stack(states))
    out = np.full((n, nt, ny), np.nan)
    out_qdd = np.full((n, nt, first_cm.arrays.nv), np.nan)
    out_reac = np.full((n, nt, first_cm.arrays.presc_v.size), np.nan)
    info = np.zeros((n, INFO_SIZE))
    for c, cm in enumerate(cms):  # the initial samples: on the laws, with their q̈
        out[c, 0] = y[c]
        info[c, I_STATUS] = samples(cm.arrays, ws, uf, um, t_grid, out[c], out_qdd[c],
                                    out_reac[c], 0, 1, PROJECT_SOLVE)
        y[c] = out[c, 0]
        info[c, I_H] = min(1e-3 * span, max_step, span / (nt - 1))
    status0 = info[:, I_STATUS].astype(int)
    stacked = stack_arrays([cm.arrays for cm in cms])
    kernel = kernel_for(MANY, stacked, ws)
    sf, _, use_sf, why = rhs[0]
    sp = np.ascontiguousarray(np.stack([r[1] for r in rhs]))
    stages = np.empty((STAGE_ROWS[method], ny))
    scratch = np.empty((SCRATCH_ROWS[method], ny))
    bounds = chunk_bounds(nt, chunks)
    wall = np.zeros(n)
    integrated = 0
    per_call = 1
    try:
        while integrated < n and not interrupted:
            stop = min(n, integrated + per_call)
            w0 = time.perf_counter()
            kernel(stacked, ws, uf, um, sf, sp, use_sf, y, stages, scratch, t_grid, bounds,
                   float(rtol), float(atol), float(max_step), int(max_steps), out, info,
                   integrated, stop, ENSEMBLE_METHODS[method])
            elapsed = time.perf_counter() - w0
            wall[integrated:stop] = elapsed / (stop - integrated)
            per_call = max(1, min(8 * per_call, int((stop - integrated) * CALL_SECONDS
                                                    / max(elapsed, 1e-9))))
            done[0] += stop - integrated
            integrated = stop
            prog.update(float(done[0]))
    except KeyboardInterrupt:
        interrupted = True
    for c, cm in enumerate(cms):
        if c >= integrated:
            filled = 1
            status, message = 1, ("Interrupted before this case ran; its initial sample "
                                  "is kept.")
        elif status0[c] != OK:
            filled = 1
            status, message = -1, failure_message(cm, int(status0[c]), float(t_grid[0]),
                                                  info[c])
        else:
            filled = int(info[c, I_NOUT])
            code = int(info[c, I_STATUS])
            status, message = (0, "The solver successfully reached the end of the "
                                  "integration interval.") if code == OK else (
                -1, failure_message(cm, code, float(info[c, I_T]), info[c]))
        evaluated = 1
        if accelerations and filled > 1:
            samples(cm.arrays, ws, uf, um, t_grid, out[c], out_qdd[c], out_reac[c], 1,
                    filled, SOLVE)
            evaluated = filled
        results[where[c]] = make_result(cm, method, rtol, atol, t_grid[:filled],
                                        out[c, :filled], out_qdd[c, :filled],
                                        out_reac[c, :filled], status, message, info[c],
                                        float(wall[c]), evaluated, specialised=use_sf,
                                        specialise_reason=why if specialise and not use_sf
                                        else None)
    return interrupted
