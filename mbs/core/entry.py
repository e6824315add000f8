"""Compiled entry points: the kernels that Python calls, compiled once per array types.

A kernel called from Python (an integrator's chunk, one evaluation, the right-hand side for
scipy) is described by a :class:`Kernel`: a name, its Python function and its numba signature
for the types of the model arrays and the workspace. :func:`entry_point` compiles it (or loads it
from numba's cache) on first use and returns the compiled entry point itself, not the
dispatcher: a call then unboxes the arguments for the one signature instead of typing ~90 arrays
anew (~0.2 ms a call). The entry points and the user-function addresses of a model are kept in
its per-process cache (``CompiledModel._kernels``, ``_user_pointers``), dropped on pickling.
"""

from __future__ import annotations

import sys
import threading
from collections.abc import Callable
from typing import NamedTuple

import numba
import numpy as np
from numba import njit, types

from ..base.codes import OK
from ..base.jit import hot
from ..base.signatures import (
    USER_FORCE_SIGNATURE,
    USER_FORCE_TYPE,
    USER_MOTION_SIGNATURE,
    USER_MOTION_TYPE,
    FunctionPointer,
    no_user_force,
    no_user_motion,
)
from .kernels import accelerations, equation_terms, project_state, state_derivative

F1 = types.float64[::1]
F2 = types.float64[:, ::1]


class Kernel(NamedTuple):
    """A kernel that Python calls: ``function(m, ws, user_force, user_motion, ...)`` and
    ``signature(M, W)``, its numba signature for model-array type M and workspace type W.
    ``hot``: compiled as a ``hot`` kernel (:mod:`mbs.base.jit`: no reference counting, so it
    allocates nothing), as the integrators' chunks are, so that the hot functions it calls
    may be inlined into it at no cost."""

    name: str
    function: Callable
    signature: Callable
    hot: bool = False


_COMPILED: dict = {}
#: A kernel that takes longer than this to load [s] is being compiled (a load from numba's
#: cache takes a fraction of it): stderr then says so, once per process.
COMPILE_NOTICE_AFTER = 1.0
#: The line stderr shows while numba compiles the kernels on their first use.
COMPILE_NOTICE = ("[mbs] compiling the engine's numba kernels on their first use, once (30-60 s "
                  "on 2 cores, 50-90 s with flexible bodies; cached for later runs) ...")
_NOTICE = {"shown": False}


def _compile_notice() -> None:
    """Write :data:`COMPILE_NOTICE` to stderr, the first time only."""
    if not _NOTICE["shown"]:
        _NOTICE["shown"] = True
        sys.stderr.write(COMPILE_NOTICE + "\n")
        sys.stderr.flush()


def compiled_kernel(kernel: Kernel, argument_types: tuple):
    """The entry point of ``kernel`` for ``(numba.typeof(arrays), numba.typeof(workspace))``,
    compiled (or loaded from numba's cache) once per process. When that takes longer than
    :data:`COMPILE_NOTICE_AFTER` (numba compiles), stderr says so once per process."""
    key = (kernel.name, kernel.function.__module__, *argument_types)
    if key not in _COMPILED:
        dispatcher = (hot() if kernel.hot else njit(cache=True))(kernel.function)
        signature = kernel.signature(*argument_types)
        notice = threading.Timer(COMPILE_NOTICE_AFTER, _compile_notice)
        notice.daemon = True
        notice.start()
        try:
            dispatcher.compile(signature)
        finally:
            notice.cancel()
        dispatcher.disable_compile()
        _COMPILED[key] = dispatcher.get_overload(signature.args)
    return _COMPILED[key]


def kernel_for(kernel: Kernel, arrays, workspace):
    """The entry point of ``kernel`` for model arrays and a workspace of the types of
    ``arrays`` and ``workspace`` (e.g. the stacked arrays of an ensemble,
    :mod:`mbs.solve.batch`)."""
    return compiled_kernel(kernel, (numba.typeof(arrays), numba.typeof(workspace)))


def entry_point(cm, kernel: Kernel):
    """The compiled entry point of ``kernel`` for the compiled model ``cm``, looked up once."""
    if kernel.name not in cm._kernels:
        cm._kernels[kernel.name] = kernel_for(kernel, cm.arrays, cm.new_workspace())
    return cm._kernels[kernel.name]


def user_functions(cm) -> tuple[FunctionPointer, FunctionPointer]:
    """The user force and motion functions of a compiled model (defaults when absent), as
    :class:`~mbs.base.signatures.FunctionPointer` arguments for the compiled kernels; found
    once per model."""
    if cm._user_pointers is None:
        uf = cm.user_force if cm.user_force is not None else no_user_force
        um = cm.user_motion if cm.user_motion is not None else no_user_motion
        cm._user_pointers = (FunctionPointer(uf, USER_FORCE_SIGNATURE),
                             FunctionPointer(um, USER_MOTION_SIGNATURE))
    return cm._user_pointers


#: The modes of :func:`evaluate_samples`.
TERMS = 0  # M, B and S alone at the state as given (no laws, no user forces)
SOLVE = 1  # accelerations and reactions (Eq. 13) at the state, its prescribed part on the laws
PROJECT_SOLVE = 2  # the state first put on the laws with unit quaternions (kept), then SOLVE


def evaluate_samples(m, ws, uf, um, t, out_y, out_qdd, out_reac, first, stop, mode):
    """Rows ``first`` … ``stop`` − 1 of the states ``out_y`` at times ``t`` [s], one evaluation
    each: with ``mode`` SOLVE or PROJECT_SOLVE their
    accelerations and reactions into the same rows of ``out_qdd`` and ``out_reac``
    (PROJECT_SOLVE puts each state on the prescribed laws with unit quaternions first, in
    ``out_y``); with TERMS, M, B and S of the last row stay in the workspace. Returns the
    status of the first evaluation that fails, else ``OK``. The one compiled entry point of
    the equations outside the integrators: the samples of a run, its initial state, the
    compile-time check of the mass matrix and :func:`evaluate` all go through it."""
    worst = OK
    for k in range(first, stop):
        y = out_y[k]
        if mode == PROJECT_SOLVE:
            project_state(m, y, t[k], ws, um)
        if mode == TERMS:
            for i in range(m.nq):
                ws.q[i] = y[i]
            for i in range(m.nv):
                ws.v[i] = y[m.nq + i]
            equation_terms(m, ws, ws.q, ws.v)
            continue
        status = accelerations(m, ws, t[k], y, uf, um)
        if worst == OK and status != OK:
            worst = status
        for i in range(ws.qdd.size):
            out_qdd[k, i] = ws.qdd[i]
        for i in range(ws.reaction.size):
            out_reac[k, i] = ws.reaction[i]
    return worst


def _rhs(m, ws, uf, um, t, y, dy):
    return state_derivative(m, ws, t, y, dy, uf, um)


#: The accelerations and reactions of output samples, or the terms alone
#: (:func:`evaluate_samples`); returns the status.
SAMPLES = Kernel("samples", evaluate_samples, lambda M, W: types.int64(
    M, W, USER_FORCE_TYPE, USER_MOTION_TYPE, F1, F2, F2, F2, types.int64, types.int64,
    types.int64))
#: The state derivative dy = (q̇, v̇) of the free coordinates at y; returns the status.
RHS = Kernel("rhs", _rhs, lambda M, W: types.int64(
    M, W, USER_FORCE_TYPE, USER_MOTION_TYPE, types.float64, F1, F1))


def evaluate_kernel(cm, ws, t: float, y: np.ndarray, solve: bool = True) -> int:
    """Accelerations and reactions at state y = (q, v) into ``ws`` (status code); M, B and S
    alone unless ``solve``."""
    uf, um = user_functions(cm)
    rows = np.array(y, dtype=float).reshape(1, -1)
    qdd = np.empty((1, ws.qdd.size))
    reaction = np.empty((1, ws.reaction.size))
    return int(entry_point(cm, SAMPLES)(cm.arrays, ws, uf, um, np.array([float(t)]), rows,
                                        qdd, reaction, 0, 1, SOLVE if solve else TERMS))


def evaluate(cm, ws, t: float, q: np.ndarray, v: np.ndarray, terms_only: bool = False) -> int:
    """Evaluate the model at (t, q, v) into ``ws``: with ``terms_only`` M, B and S (without
    user forces, the state as given), else the accelerations ``ws.qdd`` and reactions
    ``ws.reaction`` (user forces and laws included; M, B and S too on the dense path, not on
    the articulated-body one, ``ModelArrays.tree_solver``). Returns a status code (0 = OK)."""
    y = np.concatenate([np.asarray(q, dtype=float), np.asarray(v, dtype=float)])
    return evaluate_kernel(cm, ws, t, y, solve=not terms_only)
