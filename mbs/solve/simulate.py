"""``simulate``: the public entry point that integrates a model in time."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable

import numpy as np

from ..base.checks import finite_scalar, positive_int, state_vector
from ..base.codes import (
    MAX_STEPS,
    NEWTON_FAILED,
    NON_FINITE,
    OK,
    SINGULAR_MASS,
    STEP_TOO_SMALL,
)
from ..base.errors import ModelError
from ..base.signatures import SPECIALISED_RHS_SIGNATURE, FunctionPointer, no_specialised_rhs
from ..core.compiled import CompiledModel
from ..core.entry import PROJECT_SOLVE, RHS, SAMPLES, SOLVE, entry_point, user_functions
from ..core.specialise import specialise as specialised_rhs
from .chunk import (
    I_BAD,
    I_BUDGET,
    I_DONE,
    I_H,
    I_JAC,
    I_NFEV,
    I_NOUT,
    I_NREJ,
    I_OUT_STOP,
    I_STATUS,
    I_STEPS,
    I_T,
    INFO_SIZE,
)
from .defaults import ATOL, MAX_SAMPLES, METHODS, RTOL
from .explicit import DOP853, DOPRI5, RK4, SCRATCH_ROWS, STAGE_ROWS
from .genalpha import GENALPHA
from .result import Result


class _Progress:
    """A one-line progress bar on stderr, shown only for runs longer than ``after`` seconds."""

    def __init__(self, enabled: bool | None, label: str, t_end: float, after: float = 2.0,
                 unit: str = "s"):
        if enabled is None:
            enabled = sys.stderr.isatty()
        self.enabled = enabled
        self.label = label
        self.t_end = t_end
        self.after = after
        self.unit = unit  # "s": the progress is a time; else a count of that unit
        self.start = time.perf_counter()
        self.shown = False

    def update(self, t: float) -> None:
        elapsed = time.perf_counter() - self.start
        if not self.enabled or elapsed < self.after:
            return
        frac = min(max(t / self.t_end, 0.0), 1.0) if self.t_end > 0 else 1.0
        bar = "#" * int(30 * frac)
        where = (f"t = {t:.3f}/{self.t_end:g} s" if self.unit == "s"
                 else f"{t:.0f}/{self.t_end:g} {self.unit}")
        sys.stderr.write(f"\r{self.label} [{bar:<30}] {where} ({elapsed:.1f} s)")
        sys.stderr.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown:
            sys.stderr.write("\n")
            sys.stderr.flush()


class _CallBudget:
    """The step budget ``info[I_BUDGET]`` of the integrator calls, adapted to the measured cost
    of the steps so that one call lasts about ``target`` seconds: long enough that the call
    overhead does not show, short enough that Ctrl-C (handled between calls) answers at once.
    The first call may take ``first`` steps; each later budget is the step rate of the previous
    call times ``target``, at most ``growth`` times the previous budget."""

    def __init__(self, info: np.ndarray, target: float = 0.15, first: int = 2000,
                 growth: float = 8.0):
        self.info = info
        self.target = target
        self.growth = growth
        self.info[I_BUDGET] = first
        self._steps0 = 0.0
        self._wall0 = 0.0

    def start(self) -> None:
        """Note the step count and the time before a call."""
        self._steps0 = self.info[I_STEPS]
        self._wall0 = time.perf_counter()

    def update(self) -> None:
        """Set the budget of the next call from the steps and the wall time of the last."""
        steps = self.info[I_STEPS] - self._steps0
        wall = time.perf_counter() - self._wall0
        if steps > 0 and wall > 0:
            self.info[I_BUDGET] = float(max(1, min(int(steps / wall * self.target),
                                                   int(self.growth * self.info[I_BUDGET]))))


def as_compiled(model) -> CompiledModel:
    if isinstance(model, CompiledModel):
        return model
    if hasattr(model, "compile"):
        return model.compile()
    raise TypeError(f"simulate() needs an mbs.Model or CompiledModel, got {type(model).__name__}")


def _positive(value: object, name: str, unit: str) -> float:
    """``value`` as a finite float > 0, or a ModelError naming the argument ``name``."""
    return finite_scalar(value, f"simulate: {name}", minimum=0.0, strict=True, unit=unit)


def _max_step(value: object, who: str = "simulate") -> float:
    """``max_step`` [s] as a float > 0; inf (no bound) is allowed, NaN is not."""
    if isinstance(value, (float, np.floating)) and not np.isfinite(value):
        if value == np.inf:
            return np.inf
        raise ModelError(f"{who}: max_step must be > 0 s (inf: no bound), got {value}")
    return finite_scalar(value, f"{who}: max_step", minimum=0.0, strict=True, unit="s")


def run_arguments(who: str, t0, t_end, dt_out, rtol, atol, max_step, max_steps,
                  max_samples) -> tuple:
    """The checked arguments that :func:`simulate` and
    :func:`mbs.solve.ensemble.simulate_many` share: ``(t0, t_end, span, dt_out, rtol, atol,
    max_step, max_steps, max_samples)``, ``dt_out`` defaulting to span/1000; a ModelError
    naming the argument (prefixed ``who``) and its rule otherwise."""
    t0 = finite_scalar(t0, f"{who}: t0", unit="s")
    t_end = finite_scalar(t_end, f"{who}: t_end", unit="s")
    if not t_end > t0:
        raise ModelError(f"{who}: t_end must be greater than t0 = {t0} s, got {t_end}")
    span = t_end - t0
    if not np.isfinite(span):
        raise ModelError(f"{who}: t_end − t0 must be finite, got {t_end} − {t0} s")
    dt_out = span / 1000.0 if dt_out is None else finite_scalar(
        dt_out, f"{who}: dt_out", minimum=0.0, strict=True, unit="s")
    rtol = finite_scalar(rtol, f"{who}: rtol", minimum=0.0)
    atol = finite_scalar(atol, f"{who}: atol", minimum=0.0, strict=True, unit="")
    max_step = _max_step(max_step, who)
    max_steps = positive_int(max_steps, f"{who}: max_steps")
    max_samples = positive_int(max_samples, f"{who}: max_samples")
    return t0, t_end, span, dt_out, rtol, atol, max_step, max_steps, max_samples


def check_max_step(who: str, method: str, span: float, max_step: float, max_steps: int) -> None:
    """A ModelError when an adaptive run over ``span`` [s] would need more than ``max_steps``
    steps of at most ``max_step`` [s]."""
    if np.isfinite(max_step) and span / max_step > max_steps:
        raise ModelError(f"{who}: {method} with max_step = {max_step:g} s needs at least "
                         f"{span / max_step:.4g} steps over {span:g} s, more than max_steps = "
                         f"{max_steps}; raise max_step, or max_steps")


def output_intervals(who: str, span: float, dt_out: float, max_samples: int) -> int:
    """The number of output intervals over ``span`` [s] at ``dt_out`` [s] (≥ 1); a
    ModelError when the samples (intervals + 1) would exceed ``max_samples``."""
    ratio = span / dt_out
    n_out = max(1, round(ratio)) if ratio < max_samples else None
    if n_out is None or n_out + 1 > max_samples:
        raise ModelError(f"{who}: (t_end − t0)/dt_out = {span:g} s / {dt_out:g} s gives "
                         f"{ratio + 1:.4g} output samples, more than max_samples = "
                         f"{max_samples}; raise dt_out, or max_samples")
    return n_out


def chunk_bounds(nt: int, chunks: int) -> np.ndarray:
    """The sample indices at which the ``chunks`` chunks of a run of ``nt`` samples start
    (the last: nt); a chunk's integration ends exactly on its last sample."""
    if nt - 1 <= chunks:  # a chunk per sample: what linspace gives, without its cost
        return np.arange(1, nt + 1, dtype=np.int64)
    return np.unique(np.linspace(1, nt, chunks + 1).astype(np.int64))


def make_result(cm: CompiledModel, method: str, rtol: float, atol: float, t: np.ndarray,
                y: np.ndarray, qdd: np.ndarray, reactions: np.ndarray, status: int,
                message: str, info: np.ndarray, wall_time: float, sample_evaluations: int,
                partial: bool = False, specialised: bool = False,
                specialise_reason: str | None = None) -> Result:
    """A :class:`Result` of the samples ``t`` (nt,) [s], states ``y`` (nt, nq + nv), ``qdd``
    and ``reactions`` (copies), with the counters of ``info`` (:mod:`mbs.solve.chunk`);
    ``meta["specialised"]``: whether the specialised right-hand side ran, and, when it was
    asked for but could not, ``meta["specialise_reason"]``."""
    nq = cm.arrays.nq
    meta = {"model": cm.name, "method": method, "rtol": rtol, "atol": atol,
            "params": _jsonable(cm.params), "sample_evaluations": sample_evaluations,
            "specialised": specialised}
    if specialise_reason is not None:
        meta["specialise_reason"] = specialise_reason
    if partial:
        meta["partial"] = True
    return Result(
        t=t.copy(), q=y[:, :nq].copy(), qd=y[:, nq:].copy(), qdd=qdd.copy(),
        coord_names=list(cm.q_names), velocity_names=list(cm.v_names),
        reactions=reactions.copy(), reaction_names=list(cm.prescribed_names), meta=meta,
        status=status, message=message, nfev=int(info[I_NFEV]), nsteps=int(info[I_STEPS]),
        nrejected=int(info[I_NREJ]), wall_time=wall_time,
    )


def _steps_per_output(method: str, span: float, n_out: int, h: float, max_steps: int) -> int:
    """Fixed steps per output interval for step ``h`` [s] (≥ 1); a ModelError when the run
    would take more than ``max_steps`` steps."""
    ratio = (span / n_out) / h
    per_out = max(1, round(ratio)) if ratio * n_out <= max_steps else None
    if per_out is None or n_out * per_out > max_steps:
        raise ModelError(f"simulate: {method} with h = {h:g} s needs "
                         f"{n_out * max(1.0, ratio):.4g} steps over {span:g} s, more than "
                         f"max_steps = {max_steps}; raise h, or max_steps")
    return per_out


def initial_state_vector(cm: CompiledModel, q0, v0) -> np.ndarray:
    """The initial state [q0, v0]: the model's own, or ``q0`` (nq,) and ``v0`` (nv,) given."""
    state = []
    for name, given, default, names, kind in (
            ("q0", q0, cm.q0, cm.q_names, "coordinates"),
            ("v0", v0, cm.v0, cm.v_names, "velocities")):
        state.append(default.copy() if given is None
                     else state_vector(given, names, f"simulate: {name}", kind))
    return np.concatenate(state)


def simulate(
    model,
    t_end: float,
    *,
    method: str = "dopri5",
    dt_out: float | None = None,
    rtol: float = RTOL,
    atol: float = ATOL,
    h: float | None = None,
    max_step: float = np.inf,
    max_steps: int = 50_000_000,
    max_samples: int = MAX_SAMPLES,
    t0: float = 0.0,
    q0=None,
    v0=None,
    progress: bool | None = None,
    chunks: int = 50,
    rho_inf: float = 0.8,
    newton_tol: float = 1e-10,
    max_newton: int = 8,
    accelerations: bool = True,
    on_samples: Callable[[float, Callable[[], Result]], None] | None = None,
    specialise: bool = False,
) -> Result:
    """Integrate ``model`` (an :class:`mbs.Model` or compiled model) from ``t0`` to ``t_end`` [s].

    ``method``: "dopri5" (adaptive Dormand–Prince 5(4), numba; ``rtol``/``atol``, ``max_step``),
    "dop853" (adaptive Dormand–Prince 8(5,3), numba, same options: fewer evaluations at
    moderate to tight tolerances),
    "rk4" (fixed step ``h`` [s], numba), or a ``scipy.integrate.solve_ivp`` method ("RK45",
    "DOP853", "LSODA", "Radau", "BDF") on the same compiled right-hand side, for cross-checks,
    or "genalpha" (implicit generalized-α, fixed step ``h``, spectral radius ``rho_inf``,
    Newton tolerance ``newton_tol`` on q̈ relative to 1 + |q̈|, at most ``max_newton``
    iterations per step) for stiff models.
    Tolerances of the adaptive methods: ``rtol`` (default 1e-6) and ``atol`` (default 1e-8),
    engineering accuracy (the rotor_column run-up's rotor speed at 20 s within 1e-4 rad/s of
    a tight-tolerance run); pass tighter ones for reference solutions.
    Output every ``dt_out`` [s] (default (t_end − t0)/1000). The samples' q and q̇ come from
    the integrator's dense output (dopri5: its 4th-order interpolant, dop853: its 7th-order
    one; the fixed-step methods sample at their steps), at no cost in evaluations; with
    ``accelerations`` (the default) their q̈ and the reactions of the prescribed coordinates
    are evaluated after the integration, one evaluation per sample (counted in
    ``result.meta["sample_evaluations"]``, not in ``result.nfev``, which counts the
    integrator's own); ``accelerations=False`` leaves them NaN but at the initial sample.
    The result's ``status`` is 0 when the end was reached, 1 when interrupted (Ctrl-C), −1 on
    failure (non-finite state, singular mass matrix, too many steps); all samples computed
    before a stop are kept. The numba
    methods run in ``chunks`` chunks of output samples, each in calls of a step budget set so
    that a call lasts ~0.15 s: Ctrl-C, acting between calls, answers within about that time;
    neither the budget nor, for dopri5 and dop853, the chunks change a step or a result (a
    call returns after the step that passes its chunk's last sample; only t_end ends a step
    early).

    ``specialise=True`` (opt-in) makes the numba methods dopri5, dop853 and rk4 evaluate the
    model's specialised right-hand side (:mod:`mbs.core.specialise`: straight-line code
    generated for the model's structure, its numbers read from an array) in place of the
    generic kernels; the samples' accelerations and reactions still come from the generic
    ones, and the steps are those of the generic path as far as round-off lets them (a
    borderline trial step can go the other way, and the runs then agree to their tolerance,
    not bit for bit). The trade-off: the
    rotor_column run-up with dop853 costs what the hand-coded Eq. 3 costs in the same loop
    (within 1.2×; 15–20× less than the generic path per evaluation at tight tolerances,
    ``python -m benchmarks.bench_specialise``), but the generated function is compiled once per
    *structure* (0.6 s for rotor_column, 8–11 s for random trees of 9–12 coordinates, the limit
    :data:`~mbs.core.specialise.MAX_COORDINATES`; cached on disk beside numba's cache, so later
    processes and models of equal structure load it), on top of the generic kernels, which a
    run compiles anyway. It pays for long runs and sweeps of one model, not for a single short
    run. A model out of its scope (flexible bodies, user forces, user or
    sampled laws, too many coordinates) and the other methods run the generic path;
    ``result.meta["specialised"]`` says which ran and, when not the specialised one, why.

    ``on_samples(t, samples)``, when given, is called after each of those calls (at the
    progress update, every ~0.15 s of integration) with the time t [s] of the last sample
    computed and ``samples()``, which returns a :class:`Result` of the samples so far (status 1,
    a message starting "Partial result", ``meta["partial"]`` True) and is only worth calling
    when the caller wants them (it copies the samples); a periodic checkpoint of a long run
    (``mbs run --checkpoint``) decides there whether to save them. An exception it raises ends
    the run as it would end the integration (``KeyboardInterrupt``: status 1). The scipy
    methods integrate in one call and do not call it.

    Limits, checked before anything is allocated or integrated: at most ``max_samples`` output
    samples ((t_end − t0)/dt_out + 1); at most ``max_steps`` steps — the adaptive numba
    methods stop there with status −1, and a run that needs more is refused up front: the
    fixed-step methods take (t_end − t0)/h steps, the adaptive ones at least
    (t_end − t0)/max_step.

    Raises:
        ModelError: (a ValueError) an argument breaks its rule; the message names the argument
            and the rule: ``t0``, ``t_end`` finite with t_end > t0; ``dt_out``, ``h``,
            ``newton_tol`` finite and > 0; ``rtol`` finite and ≥ 0; ``atol`` finite and > 0
            (the error scale atol + rtol·|y| must not vanish where a state component is
            zero); ``max_step`` > 0 (inf allowed); ``rho_inf`` in [0, 1]; ``chunks``,
            ``max_steps``, ``max_samples``, ``max_newton`` integers ≥ 1; a limit above
            exceeded; ``q0``/``v0`` of the wrong shape or not finite; ``on_samples`` not a
            function.
    """
    if method not in METHODS:
        raise ModelError(f"simulate: method must be one of {list(METHODS)}, got {method!r}")
    t0, t_end, span, dt_out, rtol, atol, max_step, max_steps, max_samples = run_arguments(
        "simulate", t0, t_end, dt_out, rtol, atol, max_step, max_steps, max_samples)
    if h is not None:
        h = _positive(h, "h", "s")
    chunks = positive_int(chunks, "simulate: chunks")
    rho_inf = finite_scalar(rho_inf, "simulate: rho_inf")
    if not 0.0 <= rho_inf <= 1.0:
        raise ModelError(f"simulate: rho_inf must be in [0, 1], got {rho_inf}")
    newton_tol = _positive(newton_tol, "newton_tol", "")
    max_newton = positive_int(max_newton, "simulate: max_newton")
    if not isinstance(specialise, (bool, np.bool_)):
        raise ModelError(f"simulate: specialise must be True or False, got {specialise!r}")
    if on_samples is not None and not callable(on_samples):
        raise ModelError(f"simulate: on_samples must be a function (t, samples), got "
                         f"{type(on_samples).__name__}")
    n_out = output_intervals("simulate", span, dt_out, max_samples)
    if method in ("rk4", "genalpha"):
        h = dt_out / 10.0 if h is None else h
        per_out = _steps_per_output(method, span, n_out, h, max_steps)
    else:
        check_max_step("simulate", method, span, max_step, max_steps)
    cm = as_compiled(model)
    t_grid = t0 + span * np.arange(n_out + 1) / n_out
    y = initial_state_vector(cm, q0, v0)
    a = cm.arrays
    ws = cm.borrow_workspace()
    uf, um = user_functions(cm)
    sf, sp, use_sf, why = _specialised(cm, method, specialise)
    ny = y.size
    nt = t_grid.size
    out_y = np.full((nt, ny), np.nan)
    out_qdd = np.full((nt, a.nv), np.nan)
    out_reac = np.full((nt, a.presc_v.size), np.nan)
    samples_kernel = entry_point(cm, SAMPLES)
    # prescribed laws and unit quaternions imposed on y, and its sample into row 0
    out_y[0] = y
    status0 = samples_kernel(a, ws, uf, um, t_grid, out_y, out_qdd, out_reac, 0, 1,
                             PROJECT_SOLVE)
    y[:] = out_y[0]
    evaluated = [1]  # samples whose accelerations and reactions are in out_qdd, out_reac

    def evaluate_up_to(n: int) -> None:
        """The accelerations and reactions of the samples before n, one evaluation each."""
        if accelerations and n > evaluated[0]:
            samples_kernel(a, ws, uf, um, t_grid, out_y, out_qdd, out_reac, evaluated[0], n,
                           SOLVE)
            evaluated[0] = n
    info = np.zeros(INFO_SIZE)
    wall0 = time.perf_counter()
    prog = _Progress(progress, f"[mbs] {cm.name}", t_end)
    filled = 1
    status, message = 0, "The solver successfully reached the end of the integration interval."

    def result(n: int, status: int, message: str, partial: bool = False) -> Result:
        """The first ``n`` samples as a Result (copies)."""
        evaluate_up_to(n)
        return make_result(cm, method, rtol, atol, t_grid[:n], out_y[:n], out_qdd[:n],
                           out_reac[:n], status, message, info, time.perf_counter() - wall0,
                           evaluated[0], partial, specialised=use_sf,
                           specialise_reason=why if specialise and not use_sf else None)

    def samples_so_far() -> Result:
        """The samples computed so far, as a partial Result (see ``on_samples``)."""
        t = t_grid[filled - 1]
        return result(filled, 1, f"Partial result: the run was at t = {t:.6g} s of t_end = "
                                 f"{t_end:g} s ({filled} samples) and had not finished.",
                      partial=True)
    if status0 != OK:
        status, message = -1, failure_message(cm, status0, t0, info)
    elif method in ("dopri5", "dop853", "rk4", "genalpha"):
        if method in ("rk4", "genalpha"):
            h_step = (span / n_out) / per_out
            chunk_kernel = entry_point(cm, RK4 if method == "rk4" else GENALPHA)
            if method == "genalpha":
                if a.quat_q.size:
                    raise ModelError("simulate: genalpha does not support free joints "
                                     "(quaternions) yet; use dopri5 or rk4")
                ga_qdd = ws.qdd.copy()
                ga_acc = ws.qdd.copy()
                ga_jac = np.zeros((a.free_v.size, a.free_v.size))
                info[I_JAC] = 0.0  # no iteration matrix yet
        else:
            info[I_H] = min(1e-3 * span, max_step, span / n_out)
            chunk_kernel = entry_point(cm, DOP853 if method == "dop853" else DOPRI5)
        bounds = chunk_bounds(nt, chunks)
        if method in ("dopri5", "dop853", "rk4"):
            stages = np.empty((STAGE_ROWS[method], ny))
            scratch = np.empty((SCRATCH_ROWS[method], ny))
        budget = _CallBudget(info)
        try:
            t_call = t_grid[0]  # the adaptive methods: the time a call starts from
            for c0, c1 in zip(bounds[:-1], bounds[1:], strict=False):
                info[I_DONE] = 0.0  # fixed-step methods: the steps of this chunk taken
                if filled >= c1:  # an adaptive step has written this chunk's samples
                    continue
                while True:  # calls of at most info[I_BUDGET] steps until the chunk is done
                    budget.start()
                    if method == "rk4":
                        nsteps = (c1 - c0) * per_out
                        chunk_kernel(a, ws, uf, um, sf, sp, use_sf, y, stages, scratch,
                                     t_grid[c0 - 1], h_step, nsteps, per_out, out_y[c0:c1],
                                     info)
                        filled = c0 + int(info[I_NOUT])
                        done = info[I_DONE] >= nsteps
                    elif method == "genalpha":
                        nsteps = (c1 - c0) * per_out
                        chunk_kernel(a, ws, uf, um, y, ga_qdd, ga_acc, t_grid[c0 - 1], h_step,
                                     nsteps, per_out, float(rho_inf), float(newton_tol),
                                     int(max_newton), out_y[c0:c1], info, ga_jac)
                        filled = c0 + int(info[I_NOUT])
                        done = info[I_DONE] >= nsteps
                    else:
                        # from the time reached, through the chunk's last sample: the last
                        # step ends past it, and writes the samples it spans (the steps do
                        # not depend on the chunks)
                        k = filled  # the first sample this call writes
                        info[I_OUT_STOP] = c1 - k
                        chunk_kernel(a, ws, uf, um, sf, sp, use_sf, y, stages, scratch, t_call,
                                     t_grid[k:], rtol, atol, float(max_step),
                                     int(max_steps - info[I_STEPS]), out_y[k:], info)
                        filled = k + int(info[I_NOUT])
                        t_call = float(info[I_T])
                        done = filled >= c1
                    budget.update()
                    prog.update(t_grid[filled - 1])
                    if on_samples is not None:
                        on_samples(float(t_grid[filled - 1]), samples_so_far)
                    if done or int(info[I_STATUS]) != OK:
                        break
                if int(info[I_STATUS]) != OK:
                    status = -1
                    message = failure_message(cm, int(info[I_STATUS]), float(info[I_T]),
                                               info)
                    break
        except KeyboardInterrupt:
            status, message = 1, (f"Interrupted at t = {t_grid[filled - 1]:.6g} s; the "
                                  f"{filled} samples computed so far are kept.")
    else:
        status, message, filled, nfev = _solve_ivp(cm, ws, uf, um, y, t_grid, method, rtol,
                                                   atol, max_step, out_y)
        info[I_NFEV] = nfev
    prog.close()
    out = result(filled, status, message)
    cm.return_workspace(ws)
    return out


_GENERIC = {}  # the placeholder function pointer and numbers of the generic path


def _specialised(cm: CompiledModel, method: str, wanted: bool):
    """(pointer, numbers, flag, reason) of the right-hand side the explicit chunks call: the
    model's specialised one when ``wanted`` and possible, else the placeholder with the flag
    off and the reason."""
    if not _GENERIC:
        _GENERIC["args"] = (FunctionPointer(no_specialised_rhs, SPECIALISED_RHS_SIGNATURE),
                            np.zeros(1))
    if not wanted:
        return (*_GENERIC["args"], False, "")
    if method not in ("dopri5", "dop853", "rk4"):
        return (*_GENERIC["args"], False, f"method {method!r} runs the generic kernels only")
    rhs, reason = specialised_rhs(cm)
    if rhs is None:
        return (*_GENERIC["args"], False, reason)
    return rhs.pointer, rhs.params, True, ""


def _jsonable(params: dict) -> dict:
    out = {}
    for k, v in params.items():
        if isinstance(v, (int, float, str, bool)) or v is None:
            out[k] = v
        elif isinstance(v, np.generic):
            out[k] = v.item()
        else:
            out[k] = str(v)
    return out


def failure_message(cm: CompiledModel, code: int, t: float, info) -> str:
    if code == NON_FINITE:
        k = int(info[I_BAD])
        nq = cm.arrays.nq
        name = cm.q_names[k] if k < nq else cm.v_names[k - nq] + " (rate)"
        return (f"The state became non-finite at t = {t:.6g} s in coordinate '{name}'; the "
                "samples before it are kept. Check stiffness and step settings, or the model.")
    if code == SINGULAR_MASS:
        return (f"The mass matrix of the free coordinates is not positive definite at "
                f"t = {t:.6g} s; a body may have lost all mass or inertia in some direction.")
    if code == MAX_STEPS:
        return f"The maximum number of steps was reached at t = {t:.6g} s; raise max_steps."
    if code == NEWTON_FAILED:
        return (f"Newton did not converge at t = {t:.6g} s (generalized-α); reduce the step h "
                "or raise max_newton.")
    if code == STEP_TOO_SMALL:
        return f"The step size became too small at t = {t:.6g} s (a stiff or singular model?)."
    return f"Integration failed with code {code} at t = {t:.6g} s."


def _solve_ivp(cm, ws, uf, um, y0, t_grid, method, rtol, atol, max_step, out_y):
    """Bridge to ``scipy.integrate.solve_ivp`` on the same compiled right-hand side; the
    states of the samples into ``out_y`` (their accelerations come afterwards, as for the
    numba methods)."""
    from scipy.integrate import solve_ivp  # here: importing it costs a process ~0.3 s

    a = cm.arrays
    rhs = entry_point(cm, RHS)
    dy = np.empty_like(y0)

    def fun(t, y):
        if rhs(a, ws, uf, um, float(t), np.ascontiguousarray(y), dy) != OK:
            raise ModelError(f"mass matrix not positive definite at t = {t} s")
        return dy.copy()

    sol = solve_ivp(fun, (t_grid[0], t_grid[-1]), y0, method=method, t_eval=t_grid,
                    rtol=rtol, atol=atol, max_step=max_step)
    n = sol.t.size
    out_y[:n] = sol.y.T
    status = 0 if sol.status == 0 else -1
    return status, sol.message, max(n, 1), sol.nfev
