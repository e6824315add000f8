"""Horizontal-axis turbine geometry helpers: frames of the shaft, the nacelle and hub mass
centres and the blade roots in ElastoDyn's conventions, for ``mbs.Model.add_body``."""

from .geometry import Frame, TurbineGeometry

__all__ = ["Frame", "TurbineGeometry"]
