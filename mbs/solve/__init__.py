"""Time integration: RK4, Dormand–Prince 5(4) and 8(5,3), generalized-α, ``simulate()`` and
``Result``."""
