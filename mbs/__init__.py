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

import sys

from .app.registry import list_models, load_model
from .base.errors import ModelError, SimulationError
from .base.signatures import USER_FORCE_SIGNATURE, USER_MOTION_SIGNATURE
from .core import prescribed
from .core.compiled import CompiledModel
from .core.joints import Fixed, Free, Prismatic, Revolute
from .core.model import Model
from .excitation import ground
from .flex import fem, flexible
from .solve.result import Result
from .solve.simulate import simulate

# The public modules keep their short import paths (``from mbs.fem import beam_modes``,
# ``mbs.prescribed.HarmonicPulse``, ``mbs.ground.add_ground_motion``).
for _module in (fem, flexible, ground, prescribed):
    sys.modules[f"{__name__}.{_module.__name__.rsplit('.', 1)[1]}"] = _module
del _module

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

__all__ = [
    "CompiledModel", "Fixed", "Free", "Model", "ModelError", "Prismatic", "Result", "Revolute",
    "SimulationError", "USER_FORCE_SIGNATURE", "USER_MOTION_SIGNATURE", "fem", "flexible",
    "ground", "list_models", "load_model", "prescribed", "simulate", "__version__",
]
