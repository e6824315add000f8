"""Analysis of a compiled model: linearization, modes, multi-blade coordinates, MAC, energy and
momentum."""
