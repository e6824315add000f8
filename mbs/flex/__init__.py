"""Flexible bodies: beam finite elements, modal reduction, the flexible-body description with its
inertia invariants, and its numba kernels and numpy reference (floating frame of reference)."""
