"""Find model definitions by name.

A model module (in the ``mbs.models`` package, installed from the repository's ``models/``
folder, or any importable module given by dotted path)
exposes:

- ``PARAMETERS``: name → (default, unit, description)
- ``SCENARIOS``: name → dict with ``description``, ``t_end`` [s], optional ``params``
  (overrides), ``dt_out`` [s], ``method``, and whatever the module's own hooks use
- ``build(**params) -> mbs.Model``
- optional hooks: ``prepare(model, scenario, params)`` (e.g. prescribe ground motion),
  ``summary(result, params, scenario) -> dict`` (key figures),
  ``plots(result, params, scenario, outdir) -> list[path]``, ``analytic(params) -> dict``.
"""

from __future__ import annotations

import importlib
import pkgutil
from types import ModuleType

MODEL_PACKAGE = "mbs.models"


def list_models() -> list[str]:
    """Names of the modules in the ``models`` package that define a model."""
    try:
        pkg = importlib.import_module(MODEL_PACKAGE)
    except ImportError:
        return []
    names = []
    for info in pkgutil.iter_modules(pkg.__path__):
        if info.name.startswith("_"):
            continue
        mod = importlib.import_module(f"{MODEL_PACKAGE}.{info.name}")
        if hasattr(mod, "build") and hasattr(mod, "SCENARIOS"):
            names.append(info.name)
    return sorted(names)


def load_model(name: str) -> ModuleType:
    """The model module called ``name`` (e.g. "rotor_column", or a dotted module path)."""
    if "." in name:
        try:
            return importlib.import_module(name)
        except ImportError as exc:
            raise KeyError(f"cannot import model module {name!r}: {exc}") from None
    valid = list_models()
    if name not in valid:
        raise KeyError(f"Invalid model name {name!r}. Valid names: {valid}")
    return importlib.import_module(f"{MODEL_PACKAGE}.{name}")


def resolve_parameters(module: ModuleType, overrides: dict, scenario: str | None = None) -> dict:
    """Defaults, then the scenario's parameters, then ``overrides`` (unknown names raise)."""
    params = {k: v[0] for k, v in module.PARAMETERS.items()}
    if scenario is not None:
        if scenario not in module.SCENARIOS:
            raise KeyError(f"Invalid scenario {scenario!r}. Valid scenarios: "
                           f"{list(module.SCENARIOS)}")
        params.update(module.SCENARIOS[scenario].get("params", {}))
    for k, v in overrides.items():
        if k not in module.PARAMETERS:
            raise KeyError(f"Invalid parameter {k!r}. Valid parameters: "
                           f"{list(module.PARAMETERS)}")
        params[k] = v
    return params
