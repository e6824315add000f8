"""mbs — a general flexible-multibody dynamics engine.

Build a model with :class:`Model`, compile it, and integrate it with :func:`simulate`::

    import mbs
    m = mbs.Model("pendulum", gravity=(0, 0, -9.81))
    m.add_body("link", mass=1.0, com=(0, 0, -1.0), joint=mbs.Revolute(axis=(0, 1, 0), q0=0.2))
    result = mbs.simulate(m, t_end=5.0)
    result.coord("link.angle")

The engine is in layers, each importing only from those before it: ``base`` (errors, codes,
signatures) → ``flex`` (flexible bodies) → ``core`` (builder, compile, kernels) → ``solve``
(integrators, ``simulate``, ``Result``) → ``excitation``, ``analysis`` → ``viz`` → ``app``
(CLI, registry, sweeps). ``docs/architecture.md`` has the picture.
"""

import importlib
import sys

from . import _kernel_cache

_kernel_cache.configure()  # before numba loads: a cache directory per version of the kernels

#: The public names and the modules that define them, imported on first use, so that
#: ``import mbs`` is quick (the command line answers Ctrl-C and ``--help`` before numba loads).
_EXPORTS = {
    "CompiledModel": "core.compiled",
    "Fixed": "core.joints", "Free": "core.joints", "Prismatic": "core.joints",
    "Revolute": "core.joints",
    "Model": "core.model",
    "ModelError": "base.errors", "SimulationError": "base.errors",
    "USER_FORCE_SIGNATURE": "base.signatures", "USER_MOTION_SIGNATURE": "base.signatures",
    "Result": "solve.result",
    "simulate": "solve.simulate", "simulate_many": "solve.ensemble",
    "list_models": "app.registry", "load_model": "app.registry",
}
#: The public modules with short import paths (``from mbs.fem import beam_modes``,
#: ``mbs.prescribed.HarmonicPulse``): ``mbs/fem.py`` and the others stand for them.
_MODULES = ("fem", "flexible", "ground", "prescribed")


def __getattr__(name: str):
    if name in _MODULES:
        return importlib.import_module(f"{__name__}.{name}")
    if name in _EXPORTS:
        value = getattr(importlib.import_module(f"{__name__}.{_EXPORTS[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS) | set(_MODULES))


__version__ = "0.1.0"


def load_ipython_extension(ipython) -> None:
    """``%load_ext mbs``: display results and models inline (:mod:`mbs.viz.notebook`)."""
    from .viz.notebook import register

    register(ipython)


# Inside IPython (a Jupyter kernel), results and models display as HTML. IPython is looked up
# among the modules already imported, never imported here: plain Python pays nothing.
_ipython = sys.modules.get("IPython")
_shell = _ipython.get_ipython() if hasattr(_ipython, "get_ipython") else None
if _shell is not None:
    load_ipython_extension(_shell)
del _ipython, _shell

__all__ = sorted([*_EXPORTS, *_MODULES, "__version__"])
