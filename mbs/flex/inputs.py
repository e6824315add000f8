"""Checks of the inputs of the beam finite-element model (:mod:`mbs.flex.beam`,
:mod:`mbs.flex.modal`, :mod:`mbs.flex.section`).

The scalar rules are those of :mod:`mbs.base.checks`; here they raise TypeError for a value of
the wrong type and ValueError for a bad value, naming the argument. Element properties may be a
scalar, one value per element or a function of ``x`` (:data:`PropertyLike`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..base.checks import finite_scalar, positive_int

#: A beam property: a scalar, an array of one value per element, or a function of ``x`` [m].
PropertyLike = float | ArrayLike | Callable[[float], float]


def _finite_scalar(name: str, value: object) -> float:
    """``value`` as a finite float (TypeError: not a real number; ValueError: not finite)."""
    return finite_scalar(value, name, error=ValueError, type_error=TypeError)


def _positive_scalar(name: str, value: object) -> float:
    """``value`` as a finite float > 0 (TypeError / ValueError naming ``name``)."""
    return finite_scalar(value, name, minimum=0.0, strict=True, error=ValueError,
                         type_error=TypeError)


def _positive_int(name: str, value: object) -> int:
    """``value`` as an int >= 1 (TypeError: not an int; ValueError: < 1)."""
    return positive_int(value, name, error=ValueError, type_error=TypeError)


def _element_property(name: str, value: PropertyLike, xm: NDArray, minimum: str) -> NDArray:
    """Per-element values of a property given as a scalar, an array or a function of x."""
    n = xm.size
    if callable(value):
        try:
            values = np.array([float(value(float(x))) for x in xm])
        except (TypeError, ValueError) as exc:
            raise ValueError(
                f"{name}: the function of x must return a real number, failed with: {exc}"
            ) from exc
    else:
        values = np.asarray(value, dtype=float)
        if values.ndim == 0:
            values = np.full(n, float(values))
        elif values.shape != (n,):
            raise ValueError(
                f"{name} must be a scalar, a function of x or an array of {n} values "
                f"(one per element), got shape {values.shape}")
    if not np.all(np.isfinite(values)):
        raise ValueError(f"{name} must be finite, got {values}")
    if minimum == "positive" and np.any(values <= 0.0):
        e = int(np.argmax(values <= 0.0))
        raise ValueError(f"{name} must be > 0, got {values[e]} in element {e}")
    if minimum == "non-negative" and np.any(values < 0.0):
        e = int(np.argmax(values < 0.0))
        raise ValueError(f"{name} must be >= 0, got {values[e]} in element {e}")
    return values


def _element_vector(name: str, value: ArrayLike, n: int) -> NDArray:
    values = np.asarray(value, dtype=float)
    if values.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},) (one per element), got {values.shape}")
    if not np.all(np.isfinite(values)):
        raise ValueError(f"{name} must be finite")
    return values


def _node_index(name: str, node: object, n_nodes: int) -> int:
    if isinstance(node, bool) or not isinstance(node, (int, np.integer)):
        raise TypeError(f"{name}: node index must be an int, got {node!r}")
    if not -n_nodes <= node < n_nodes:
        raise ValueError(f"{name}: node index must lie in -{n_nodes}..{n_nodes - 1}, got {node}")
    return int(node) % n_nodes


def _point_masses(point_masses: Mapping[int, float] | None, n_nodes: int) -> NDArray:
    out = np.zeros(n_nodes)
    if point_masses is None:
        return out
    if not isinstance(point_masses, Mapping):
        raise TypeError(
            f"point_masses must be a mapping {{node: mass}}, got {type(point_masses).__name__}")
    for node, m in point_masses.items():
        j = _node_index("point_masses", node, n_nodes)
        m = finite_scalar(m, f"point_masses[{node}]", minimum=0.0, unit="kg",
                          error=ValueError, type_error=TypeError)
        out[j] += m
    return out


def _point_inertias(point_inertias: Mapping[int, ArrayLike] | None, n_nodes: int) -> NDArray:
    out = np.zeros((n_nodes, 3, 3))
    if point_inertias is None:
        return out
    if not isinstance(point_inertias, Mapping):
        raise TypeError("point_inertias must be a mapping {node: (3,) or (3, 3)}, got "
                        f"{type(point_inertias).__name__}")
    for node, value in point_inertias.items():
        j = _node_index("point_inertias", node, n_nodes)
        J = np.asarray(value, dtype=float)
        if J.shape == (3,):
            J = np.diag(J)
        if J.shape != (3, 3) or not np.all(np.isfinite(J)):
            raise ValueError(
                f"point_inertias[{node}] must be a finite (3,) diagonal or (3, 3) matrix, "
                f"got shape {J.shape}")
        if not np.allclose(J, J.T, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(J).max())):
            raise ValueError(f"point_inertias[{node}] must be symmetric, got {J.tolist()}")
        if np.linalg.eigvalsh(J).min() < -1e-12 * max(1.0, np.abs(J).max()):
            raise ValueError(
                f"point_inertias[{node}] must be positive semi-definite, got {J.tolist()}")
        out[j] += J
    return out
