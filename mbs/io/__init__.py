"""Readers of turbine input files: OpenFAST's ElastoDyn main, tower and blade files, strict
(every error an :class:`InputFileError` naming the file, the line and the field). Imports only
``mbs.base``."""

from .elastodyn import ElastoDynMain, read_elastodyn
from .elastodyn_bodies import (
    ElastoDynBlade,
    ElastoDynTower,
    polynomial_mode_shape,
    read_elastodyn_blade,
    read_elastodyn_tower,
)
from .text import InputFileError

__all__ = [
    "ElastoDynBlade",
    "ElastoDynMain",
    "ElastoDynTower",
    "InputFileError",
    "polynomial_mode_shape",
    "read_elastodyn",
    "read_elastodyn_blade",
    "read_elastodyn_tower",
]
