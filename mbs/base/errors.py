"""Exceptions raised by mbs: each names the item and the rule it breaks."""

from __future__ import annotations


class ModelError(ValueError):
    """A model definition or a simulation setting breaks a rule (raised when the model is built
    or compiled, or when ``simulate()`` checks its arguments, before any work)."""


class SimulationError(RuntimeError):
    """A simulation could not continue; what was computed before is kept in ``result``."""

    def __init__(self, message: str, result=None):
        super().__init__(message)
        self.result = result
