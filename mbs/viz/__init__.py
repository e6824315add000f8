"""Visualization: generated and loaded geometry, the scene of a model and result, and the
meshcat viewer (self-contained HTML export, live server)."""
