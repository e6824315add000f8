"""User functions that the compiled kernels call: their signatures, defaults and checks.

A user generalized force ``f(t, q, qd, Q)`` adds into ``Q``; a user motion law ``f(t, i, out)``
writes q, q̇, q̈ of prescribed coordinate ``i`` into ``out[0:3]``. The kernels take them as
*function pointers* (``numba.types.FunctionType``), so one cached compilation of a kernel
serves every model and every user function.
"""

from __future__ import annotations

from numba import njit, types
from numba.experimental.function_type import _get_wrapper_address

#: Signature of a user generalized force ``f(t, q, qd, Q)`` adding into ``Q``.
USER_FORCE_SIGNATURE = types.void(
    types.float64, types.float64[::1], types.float64[::1], types.float64[::1]
)
#: Signature of a user motion law ``f(t, i, out)`` writing q, q̇, q̈ into ``out[0:3]``.
USER_MOTION_SIGNATURE = types.void(types.float64, types.int64, types.float64[::1])
USER_FORCE_TYPE = types.FunctionType(USER_FORCE_SIGNATURE)
USER_MOTION_TYPE = types.FunctionType(USER_MOTION_SIGNATURE)
#: Signature of a model-specialised state derivative ``rhs(t, y, dy, p)`` writing dy and
#: returning a status code (:mod:`mbs.core.specialise`; p holds the model's numbers).
SPECIALISED_RHS_SIGNATURE = types.int64(
    types.float64, types.float64[::1], types.float64[::1], types.float64[::1]
)
SPECIALISED_RHS_TYPE = types.FunctionType(SPECIALISED_RHS_SIGNATURE)


@njit(USER_FORCE_SIGNATURE, cache=True)
def no_user_force(t, q, qd, Q):  # pragma: no cover - trivial
    """The default user force: adds nothing."""
    return


@njit(USER_MOTION_SIGNATURE, cache=True)
def no_user_motion(t, i, out):  # pragma: no cover - trivial
    """The default user motion law: at rest at zero."""
    out[0] = 0.0
    out[1] = 0.0
    out[2] = 0.0


@njit(SPECIALISED_RHS_SIGNATURE, cache=True)
def no_specialised_rhs(t, y, dy, p):  # pragma: no cover - never called
    """The placeholder of the integrators' specialised right-hand side when the generic one
    runs (its flag off): writes nothing."""
    return 0


def _is_signature_compiled(function, signature) -> bool:
    try:
        return any(s == signature.args for s in function.signatures)
    except AttributeError:
        return False


def check_user_force(function) -> None:
    """A user force must be a numba function compiled for :data:`USER_FORCE_SIGNATURE`."""
    if not _is_signature_compiled(function, USER_FORCE_SIGNATURE):
        raise TypeError(
            f"user force {function!r} must be declared "
            "@numba.njit(mbs.USER_FORCE_SIGNATURE) — f(t, q, qd, Q) adding into Q"
        )


def check_user_motion(function) -> None:
    """A user motion law must be a numba function compiled for :data:`USER_MOTION_SIGNATURE`."""
    if not _is_signature_compiled(function, USER_MOTION_SIGNATURE):
        raise TypeError(
            f"user motion {function!r} must be declared "
            "@numba.njit(mbs.USER_MOTION_SIGNATURE) — f(t, i, out) writing q, q̇, q̈"
        )


def combine_user_forces(functions: list):
    """One user-force function calling each of ``functions`` in turn."""
    if len(functions) == 1:
        return functions[0]
    first = functions[0]
    rest = combine_user_forces(functions[1:])

    @njit(USER_FORCE_SIGNATURE)
    def combined(t, q, qd, Q):
        first(t, q, qd, Q)
        rest(t, q, qd, Q)

    return combined


class FunctionPointer:
    """A compiled numba function as a kernel's function-pointer argument, its address looked
    up once: numba's own lookup, repeated at each call of a kernel from Python, costs ~20 µs
    per pointer (the wrapper-address protocol of ``numba.experimental.function_type``).
    """

    def __init__(self, function, signature):
        self.function = function
        self.address = _get_wrapper_address(function, signature)

    def __wrapper_address__(self) -> int:
        return self.address
