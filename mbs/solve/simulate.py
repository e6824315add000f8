"""``simulate``: the public entry point that integrates a model in time."""

from __future__ import annotations

import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

from ..base.codes import (
    MAX_STEPS,
    NEWTON_FAILED,
    NON_FINITE,
    OK,
    SINGULAR_MASS,
    STEP_TOO_SMALL,
)
from ..base.errors import ModelError
from ..core.compiled import CompiledModel
from ..core.entry import EVALUATE, RHS, entry_point, user_functions
from .chunk import (
    I_BAD,
    I_H,
    I_JAC,
    I_NFEV,
    I_NOUT,
    I_NREJ,
    I_STATUS,
    I_STEPS,
    I_T,
    INFO_SIZE,
)
from .explicit import DOP853, DOPRI5, RK4, START
from .genalpha import GENALPHA
from .result import Result

METHODS = ("dopri5", "dop853", "rk4", "genalpha", "RK45", "DOP853", "LSODA", "Radau", "BDF")


class _Progress:
    """A one-line progress bar on stderr, shown only for runs longer than ``after`` seconds."""

    def __init__(self, enabled: bool | None, label: str, t_end: float, after: float = 2.0):
        if enabled is None:
            enabled = sys.stderr.isatty()
        self.enabled = enabled
        self.label = label
        self.t_end = t_end
        self.after = after
        self.start = time.perf_counter()
        self.shown = False

    def update(self, t: float) -> None:
        elapsed = time.perf_counter() - self.start
        if not self.enabled or elapsed < self.after:
            return
        frac = min(max(t / self.t_end, 0.0), 1.0) if self.t_end > 0 else 1.0
        bar = "#" * int(30 * frac)
        sys.stderr.write(f"\r{self.label} [{bar:<30}] t = {t:.3f}/{self.t_end:g} s "
                         f"({elapsed:.1f} s)")
        sys.stderr.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown:
            sys.stderr.write("\n")
            sys.stderr.flush()


def _as_compiled(model) -> CompiledModel:
    if isinstance(model, CompiledModel):
        return model
    if hasattr(model, "compile"):
        return model.compile()
    raise TypeError(f"simulate() needs an mbs.Model or CompiledModel, got {type(model).__name__}")


def _initial_state(cm: CompiledModel, q0, v0) -> np.ndarray:
    a = cm.arrays
    q = cm.q0.copy() if q0 is None else np.array(q0, dtype=float)
    v = cm.v0.copy() if v0 is None else np.array(v0, dtype=float)
    if q.shape != (a.nq,):
        raise ValueError(f"q0 must have shape ({a.nq},) — coordinates {cm.q_names}; "
                         f"got {q.shape}")
    if v.shape != (a.nv,):
        raise ValueError(f"v0 must have shape ({a.nv},) — velocities {cm.v_names}; "
                         f"got {v.shape}")
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
        raise ValueError("initial state must be finite")
    return np.concatenate([q, v])


def simulate(
    model,
    t_end: float,
    *,
    method: str = "dopri5",
    dt_out: float | None = None,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    h: float | None = None,
    max_step: float = np.inf,
    max_steps: int = 50_000_000,
    t0: float = 0.0,
    q0=None,
    v0=None,
    progress: bool | None = None,
    chunks: int = 50,
    rho_inf: float = 0.8,
    newton_tol: float = 1e-10,
    max_newton: int = 8,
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
    Output every ``dt_out`` [s] (default (t_end − t0)/1000). The result's ``status`` is 0 when
    the end was reached, 1 when interrupted (Ctrl-C), −1 on failure (non-finite state, singular
    mass matrix, too many steps); all samples computed before a stop are kept.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {list(METHODS)}, got {method!r}")
    cm = _as_compiled(model)
    t_end = float(t_end)
    t0 = float(t0)
    if not t_end > t0:
        raise ValueError(f"t_end must be greater than t0 = {t0} s, got {t_end}")
    span = t_end - t0
    if dt_out is None:
        dt_out = span / 1000.0
    if not dt_out > 0:
        raise ValueError(f"dt_out must be > 0 s, got {dt_out}")
    n_out = max(1, int(round(span / dt_out)))
    t_grid = t0 + span * np.arange(n_out + 1) / n_out
    y = _initial_state(cm, q0, v0)
    a = cm.arrays
    ws = cm.new_workspace()
    uf, um = user_functions(cm)
    ny = y.size
    nt = t_grid.size
    out_y = np.full((nt, ny), np.nan)
    out_qdd = np.full((nt, a.nv), np.nan)
    out_reac = np.full((nt, a.presc_v.size), np.nan)
    # prescribed laws and unit quaternions imposed on y, and its sample into row 0
    status0 = entry_point(cm, START)(a, ws, uf, um, t0, y, out_y, out_qdd, out_reac)
    info = np.zeros(INFO_SIZE)
    wall0 = time.perf_counter()
    prog = _Progress(progress, f"[mbs] {cm.name}", t_end)
    filled = 1
    status, message = 0, "The solver successfully reached the end of the integration interval."
    if status0 != OK:
        status, message = -1, _failure_message(cm, status0, t0, info)
    elif method in ("dopri5", "dop853", "rk4", "genalpha"):
        if method in ("rk4", "genalpha"):
            if h is None:
                h = dt_out / 10.0
            if not h > 0:
                raise ValueError(f"h must be > 0 s for {method}, got {h}")
            per_out = max(1, int(round((span / n_out) / h)))
            h_step = (span / n_out) / per_out
            chunk_kernel = entry_point(cm, RK4 if method == "rk4" else GENALPHA)
            if method == "genalpha":
                if a.quat_q.size:
                    raise ValueError("genalpha does not support free joints (quaternions) yet; "
                                     "use dopri5 or rk4")
                if not 0.0 <= rho_inf <= 1.0:
                    raise ValueError(f"rho_inf must be in [0, 1], got {rho_inf}")
                ga_qdd = ws.qdd.copy()
                ga_acc = ws.qdd.copy()
                ga_jac = np.zeros((a.free_v.size, a.free_v.size))
                info[I_JAC] = 0.0  # no iteration matrix yet
        else:
            info[I_H] = min(1e-3 * span, max_step, span / n_out)
            chunk_kernel = entry_point(cm, DOP853 if method == "dop853" else DOPRI5)
        bounds = np.unique(np.linspace(1, nt, min(chunks, nt - 1) + 1).astype(int))
        try:
            for c0, c1 in zip(bounds[:-1], bounds[1:], strict=False):
                t_start = t_grid[c0 - 1]
                if method == "rk4":
                    nsteps = (c1 - c0) * per_out
                    chunk_kernel(a, ws, uf, um, y, t_start, h_step, nsteps, per_out,
                                 out_y[c0:c1], out_qdd[c0:c1], out_reac[c0:c1], info)
                elif method == "genalpha":
                    nsteps = (c1 - c0) * per_out
                    chunk_kernel(a, ws, uf, um, y, ga_qdd, ga_acc, t_start, h_step, nsteps,
                                 per_out, float(rho_inf), float(newton_tol), int(max_newton),
                                 out_y[c0:c1], out_qdd[c0:c1], out_reac[c0:c1], info, ga_jac)
                else:
                    chunk_kernel(a, ws, uf, um, y, t_start, t_grid[c0:c1], rtol, atol,
                                 float(max_step), int(max_steps - info[I_STEPS]),
                                 out_y[c0:c1], out_qdd[c0:c1], out_reac[c0:c1], info)
                filled = c0 + int(info[I_NOUT])
                prog.update(t_grid[filled - 1])
                if int(info[I_STATUS]) != OK:
                    status = -1
                    message = _failure_message(cm, int(info[I_STATUS]), float(info[I_T]),
                                               info)
                    break
        except KeyboardInterrupt:
            status, message = 1, (f"Interrupted at t = {t_grid[filled - 1]:.6g} s; the "
                                  f"{filled} samples computed so far are kept.")
    else:
        status, message, filled, nfev = _solve_ivp(cm, ws, uf, um, y, t_grid, method, rtol,
                                                   atol, max_step, out_y, out_qdd, out_reac)
        info[I_NFEV] = nfev
    prog.close()
    wall = time.perf_counter() - wall0
    nq = a.nq
    return Result(
        t=t_grid[:filled].copy(), q=out_y[:filled, :nq].copy(), qd=out_y[:filled, nq:].copy(),
        qdd=out_qdd[:filled].copy(), coord_names=list(cm.q_names),
        velocity_names=list(cm.v_names), reactions=out_reac[:filled].copy(),
        reaction_names=list(cm.prescribed_names),
        meta={"model": cm.name, "method": method, "rtol": rtol, "atol": atol,
              "params": _jsonable(cm.params)},
        status=status, message=message, nfev=int(info[I_NFEV]), nsteps=int(info[I_STEPS]),
        nrejected=int(info[I_NREJ]), wall_time=wall,
    )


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


def _failure_message(cm: CompiledModel, code: int, t: float, info) -> str:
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


def _solve_ivp(cm, ws, uf, um, y0, t_grid, method, rtol, atol, max_step, out_y, out_qdd,
               out_reac):
    """Bridge to ``scipy.integrate.solve_ivp`` on the same compiled right-hand side."""
    a = cm.arrays
    ev = entry_point(cm, EVALUATE)
    rhs = entry_point(cm, RHS)
    dy = np.empty_like(y0)

    def fun(t, y):
        if rhs(a, ws, uf, um, float(t), np.ascontiguousarray(y), dy) != OK:
            raise ModelError(f"mass matrix not positive definite at t = {t} s")
        return dy.copy()

    sol = solve_ivp(fun, (t_grid[0], t_grid[-1]), y0, method=method, t_eval=t_grid,
                    rtol=rtol, atol=atol, max_step=max_step)
    n = sol.t.size
    for k in range(n):
        yk = np.ascontiguousarray(sol.y[:, k])
        ev(a, ws, uf, um, float(sol.t[k]), yk)
        out_y[k] = yk
        out_qdd[k] = ws.qdd
        out_reac[k] = ws.reaction
    status = 0 if sol.status == 0 else -1
    return status, sol.message, max(n, 1), sol.nfev
