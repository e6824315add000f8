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

from collections.abc import Callable
from typing import NamedTuple

import numba
import numpy as np
from numba import njit, types

from ..base.codes import OK
from ..base.signatures import (
    USER_FORCE_SIGNATURE,
    USER_FORCE_TYPE,
    USER_MOTION_SIGNATURE,
    USER_MOTION_TYPE,
    FunctionPointer,
    no_user_force,
    no_user_motion,
)
from .kernels import accelerations, equation_terms, state_derivative

F1 = types.float64[::1]
F2 = types.float64[:, ::1]


class Kernel(NamedTuple):
    """A kernel that Python calls: ``function(m, ws, user_force, user_motion, ...)`` and
    ``signature(M, W)``, its numba signature for model-array type M and workspace type W."""

    name: str
    function: Callable
    signature: Callable


_COMPILED: dict = {}


def compiled_kernel(kernel: Kernel, argument_types: tuple):
    """The entry point of ``kernel`` for ``(numba.typeof(arrays), numba.typeof(workspace))``,
    compiled (or loaded from numba's cache) once per process."""
    key = (kernel.name, kernel.function.__module__, *argument_types)
    if key not in _COMPILED:
        dispatcher = njit(cache=True)(kernel.function)
        signature = kernel.signature(*argument_types)
        dispatcher.compile(signature)
        dispatcher.disable_compile()
        _COMPILED[key] = dispatcher.get_overload(signature.args)
    return _COMPILED[key]


def entry_point(cm, kernel: Kernel):
    """The compiled entry point of ``kernel`` for the compiled model ``cm``, looked up once."""
    if kernel.name not in cm._kernels:
        types_ = (numba.typeof(cm.arrays), numba.typeof(cm.new_workspace()))
        cm._kernels[kernel.name] = compiled_kernel(kernel, types_)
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


def _evaluate(m, ws, uf, um, t, y):
    return accelerations(m, ws, t, y, uf, um)


def _rhs(m, ws, uf, um, t, y, dy):
    return state_derivative(m, ws, t, y, dy, uf, um)


#: Accelerations and reactions at state y = (q, v) into the workspace; returns the status.
EVALUATE = Kernel("evaluate", _evaluate, lambda M, W: types.int64(
    M, W, USER_FORCE_TYPE, USER_MOTION_TYPE, types.float64, F1))
#: The state derivative dy = (q̇, v̇) of the free coordinates at y; returns the status.
RHS = Kernel("rhs", _rhs, lambda M, W: types.int64(
    M, W, USER_FORCE_TYPE, USER_MOTION_TYPE, types.float64, F1, F1))


def evaluate_kernel(cm, ws, t: float, y: np.ndarray) -> int:
    """Accelerations and reactions at state y = (q, v) into ``ws`` (status code)."""
    uf, um = user_functions(cm)
    return int(entry_point(cm, EVALUATE)(cm.arrays, ws, uf, um, float(t),
                                         np.ascontiguousarray(y, dtype=float)))


def evaluate(cm, ws, t: float, q: np.ndarray, v: np.ndarray, terms_only: bool = False) -> int:
    """Evaluate the model at (t, q, v) into ``ws``: M, B, S and, unless ``terms_only``, the
    accelerations ``ws.qdd`` and reactions ``ws.reaction`` (user forces and laws included).
    Returns a status code (0 = OK)."""
    q = np.ascontiguousarray(q, dtype=float)
    v = np.ascontiguousarray(v, dtype=float)
    if terms_only:
        ws.q[:] = q
        ws.v[:] = v
        equation_terms(cm.arrays, ws, ws.q, ws.v)
        return OK
    return evaluate_kernel(cm, ws, t, np.concatenate([q, v]))
