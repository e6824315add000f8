"""Find model definitions: by name, by module name, or by file path.

A model is a module that exposes:

- ``PARAMETERS``: name → (default, unit, description)
- ``SCENARIOS``: name → dict with ``description``, ``t_end`` [s], optional ``params``
  (overrides), ``dt_out`` [s], ``method``, and whatever the module's own hooks use
- ``build(**params) -> mbs.Model``
- optional hooks: ``prepare(model, scenario, params)`` (e.g. prescribe ground motion),
  ``initial_state(compiled, params, scenario) -> (q0, v0)`` (where a run starts, e.g. at the
  static equilibrium), ``replay_model(params, scenario, motion) -> mbs.Model`` (the model
  rebuilt for ``mbs view`` from the base motion the result stores, without the files that drove
  it), ``sensors(result, params, scenario, compiled) -> dict`` (time histories),
  ``summary(result, params, scenario) -> dict`` (key figures),
  ``plots(result, params, scenario, outdir) -> list[path]``, ``analytic(params) -> dict``
- optional ``RULES``: name → :class:`mbs.base.parameters.Rule` (what the parameter is, the bound of
  its value in the engine model and, when stricter, in the analytical model); ``mbs run`` and
  ``mbs analytic`` check every ``--set`` value against it before building anything, and also
  check, from the parameter's default, that it is finite, a whole number when the default is
  an int, 0 or 1 when the default is a bool or the unit is "1/0"
- optional ``FIGURES``: summary key → (unit, description[, what None means]); ``mbs run``
  prints the summary's figures with them (a figure without an entry prints without a unit)
- optional ``PAPER_DATA``: name → (value, unit, description) of fixed data that the analytical
  model takes but ``--set`` does not (``mbs`` says so when one is set)
- optional ``SUMMARY_KEYS``: a tuple of summary keys; the first names the numeric figure that
  a sweep maps by default (``mbs sweep`` without ``--figure``), the second a boolean figure
  that the map marks with a cross (e.g. ``("omega_final", "captured")``). Without it a sweep
  maps the first numeric figure of the summary and marks nothing.

:func:`load_model` takes three spellings of a model:

- a plain name ("rotor_column"): a module of the built-in models, the package ``mbs.models``
  (installed from the repository's ``models/`` folder, so that a user's own ``models``
  package does not hide it);
- a dotted module name ("mypkg.my_model"): any importable module;
- a file path ("./my_model.py", any text ending in ``.py`` or containing a path separator):
  the file is executed as a module of its own, registered in ``sys.modules`` under a name made
  from its resolved path (see :func:`model_source`), without touching ``sys.path``.

A name that finds no module raises :class:`UnknownModelError` (a ``KeyError``); a module that
is found but raises while it is imported (a syntax error, an exception at import, a missing
dependency) raises :class:`ModelImportError` (an ``ImportError``) naming the file, the line
and the exception.
"""

from __future__ import annotations

import ast
import hashlib
import importlib
import importlib.util
import os
import pkgutil
import re
import sys
import traceback
from pathlib import Path
from types import ModuleType

MODEL_PACKAGE = "mbs.models"
# Prefix of the ``sys.modules`` name of a model loaded from a file.
_FILE_MODULE_PREFIX = "_mbs_model_file_"


class ModelLoadError(Exception):
    """A model could not be loaded; the message is one line."""


class UnknownModelError(ModelLoadError, KeyError):
    """No model goes by this name (its message lists the built-in models)."""

    def __init__(self, name: str, reason: str = ""):
        super().__init__(name)
        self.name, self.reason = name, reason

    def __str__(self) -> str:
        why = f": {self.reason}" if self.reason else ""
        return f"unknown model {self.name!r}{why}. Valid models: {', '.join(list_models())}"


class ModelImportError(ModelLoadError, ImportError):
    """A model module was found, but importing it raised."""


def is_model_path(name: str) -> bool:
    """Whether ``name`` spells a model file (ends in ``.py`` or has a path separator)."""
    seps = [s for s in (os.sep, os.altsep, "/") if s]
    return name.endswith(".py") or any(s in name for s in seps)


def _is_model(module: ModuleType) -> bool:
    return hasattr(module, "build") and hasattr(module, "SCENARIOS")


def list_models() -> list[str]:
    """Names of the modules in the built-in ``mbs.models`` package that define a model."""
    try:
        pkg = importlib.import_module(MODEL_PACKAGE)
    except ImportError:
        return []
    names = []
    for info in pkgutil.iter_modules(pkg.__path__):
        if info.name.startswith("_"):
            continue
        if _is_model(importlib.import_module(f"{MODEL_PACKAGE}.{info.name}")):
            names.append(info.name)
    return sorted(names)


def _literal(node: ast.AST, names: dict) -> object:
    """The value of a literal expression whose names are top-level literals of its module."""
    class Names(ast.NodeTransformer):
        def visit_Name(self, n: ast.Name) -> ast.AST:
            if n.id not in names:
                raise ValueError(n.id)
            return ast.copy_location(ast.Constant(names[n.id]), n)

    return ast.literal_eval(Names().visit(node))


def _source_tables(path: Path) -> tuple[str, dict, set]:
    """The docstring, the literal top-level assignments and the bound names of a module's
    source (``SCENARIOS = {...}``, ``from .parameters import SCENARIOS``, ``def build``)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    values: dict = {}
    bound: set = set()
    for stmt in tree.body:
        if isinstance(stmt, ast.Assign) and len(stmt.targets) == 1 and \
                isinstance(stmt.targets[0], ast.Name):
            bound.add(stmt.targets[0].id)
            try:
                values[stmt.targets[0].id] = _literal(stmt.value, values)
            except (ValueError, TypeError, SyntaxError):
                pass
        elif isinstance(stmt, (ast.FunctionDef, ast.ClassDef)):
            bound.add(stmt.name)
        elif isinstance(stmt, ast.ImportFrom):
            for alias in stmt.names:
                bound.add(alias.asname or alias.name)
                if stmt.level == 1 and stmt.module and alias.name == "SCENARIOS":
                    other = path.parent / f"{stmt.module.replace('.', '/')}.py"
                    if other.is_file():
                        scen = _source_tables(other)[1].get("SCENARIOS")
                        if scen is not None:
                            values["SCENARIOS"] = scen
    return ast.get_docstring(tree) or "", values, bound


def model_catalog() -> list[tuple[str, str, dict]]:
    """``(name, first line of its docstring, SCENARIOS)`` of every built-in model, sorted by
    name. Read from the models' source without importing them where their scenarios are
    literals (``mbs models`` then answers before the engine loads); a model whose source
    does not state them so is imported."""
    spec = importlib.util.find_spec(MODEL_PACKAGE)
    if spec is None or not spec.submodule_search_locations:
        return []
    out = []
    for info in pkgutil.iter_modules(spec.submodule_search_locations):
        if info.name.startswith("_"):
            continue
        folder = Path(info.module_finder.path)
        path = folder / info.name / "__init__.py" if info.ispkg else folder / f"{info.name}.py"
        try:
            doc, values, bound = _source_tables(path)
        except (OSError, SyntaxError, UnicodeError):
            doc, values, bound = "", {}, set()
        if "SCENARIOS" in values and isinstance(values["SCENARIOS"], dict) and "build" in bound:
            out.append((info.name, doc.strip().splitlines()[0] if doc.strip() else "",
                        values["SCENARIOS"]))
            continue
        try:
            module = importlib.import_module(f"{MODEL_PACKAGE}.{info.name}")
        except Exception:  # a model that does not import is not listed, as in list_models
            continue
        if _is_model(module):
            first = (module.__doc__ or "").strip().splitlines()
            out.append((info.name, first[0] if first else "", module.SCENARIOS))
    return sorted(out, key=lambda entry: entry[0])


def _failure(name: str, exc: Exception) -> ModelImportError:
    """The one-line error of a model module that raised while it was imported: the file and
    line of the model's own statement that raised (of the bad text, for a syntax error)."""
    if isinstance(exc, SyntaxError) and exc.filename:
        file, line, what = exc.filename, exc.lineno, f"{type(exc).__name__}: {exc.msg}"
    else:
        machinery = {os.path.realpath(__file__), os.path.realpath(importlib.__file__)}
        frames = [f for f in traceback.extract_tb(exc.__traceback__)
                  if not f.filename.startswith("<frozen")
                  and os.path.realpath(f.filename) not in machinery]
        file, line = (frames[0].filename, frames[0].lineno) if frames else ("?", "?")
        what = f"{type(exc).__name__}: {exc}"
    what = " ".join(what.split())
    return ModelImportError(f"cannot import model {name!r}: {file}, line {line}: {what}",
                            name=name, path=str(file))


def _import(module_name: str, name: str) -> ModuleType:
    """Import ``module_name`` (the model ``name``); a module that is not there is unknown."""
    try:
        return importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        missing = exc.name or ""
        if missing and (module_name == missing or module_name.startswith(missing + ".")):
            raise UnknownModelError(name, f"no module named {missing!r}") from None
        raise _failure(name, exc) from exc
    except Exception as exc:  # anything a module raises at import is the model's error
        raise _failure(name, exc) from exc


def _load_file(text: str) -> ModuleType:
    """The model module in the file ``text``, executed once per resolved path."""
    path = Path(text).expanduser().resolve()
    if not path.is_file():
        raise UnknownModelError(text, f"no such file {str(path)!r}")
    if path.suffix != ".py":
        raise UnknownModelError(text, f"{str(path)!r} is not a .py file")
    digest = hashlib.sha256(str(path).encode()).hexdigest()[:12]
    stem = re.sub(r"\W", "_", path.stem)
    module_name = f"{_FILE_MODULE_PREFIX}{stem}_{digest}"
    if module_name in sys.modules:
        return sys.modules[module_name]
    spec = importlib.util.spec_from_file_location(module_name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[module_name] = module  # as an import does: dataclasses and pickle look it up
    try:
        spec.loader.exec_module(module)
    except Exception as exc:  # anything a module raises at import is the model's error
        del sys.modules[module_name]
        raise _failure(text, exc) from exc
    return module


def load_model(name: str) -> ModuleType:
    """The model module ``name``: a built-in model ("rotor_column"), a dotted module name
    ("mypkg.my_model") or a file path ("./my_model.py"); see the module docstring.

    Raises :class:`UnknownModelError` (a ``KeyError``) when no such module exists or it
    defines no ``build`` and ``SCENARIOS``, and :class:`ModelImportError` (an ``ImportError``)
    when importing it raised.
    """
    if is_model_path(name):
        module = _load_file(name)
    elif "." in name:
        module = _import(name, name)
    else:
        if not name.isidentifier() or name.startswith("_") or \
                importlib.util.find_spec(f"{MODEL_PACKAGE}.{name}") is None:
            raise UnknownModelError(name)
        module = _import(f"{MODEL_PACKAGE}.{name}", name)
    if not _is_model(module):
        raise UnknownModelError(name, f"{model_source(module)} defines no build and SCENARIOS")
    return module


def model_source(module: ModuleType) -> str:
    """What :func:`load_model` takes to load ``module`` again the same way: the resolved file
    of a model loaded from a file, else the module's name."""
    if module.__name__.startswith(_FILE_MODULE_PREFIX):
        return str(module.__file__)
    return module.__name__


def model_label(module: ModuleType) -> str:
    """The model's short name, as ``mbs`` prints it and names output folders: the file's stem
    for a model loaded from a file, else the last part of the module name."""
    if module.__name__.startswith(_FILE_MODULE_PREFIX):
        return Path(module.__file__).stem
    return module.__name__.rsplit(".", 1)[-1]


def summary_keys(module: ModuleType) -> tuple[str | None, str | None]:
    """The model's ``SUMMARY_KEYS``: (figure a sweep maps by default, boolean figure it marks);
    None for what the model does not name."""
    keys = tuple(getattr(module, "SUMMARY_KEYS", ()) or ())
    return (keys[0] if keys else None), (keys[1] if len(keys) > 1 else None)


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
