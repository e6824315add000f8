"""The house rules of the package, read from its source with ``ast``: the layers import only
downwards, no module imports another in a cycle (imports inside functions count), the engine
never imports a model, no module is over 800 lines, and the installed package list names every
package folder."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

tomllib = pytest.importorskip("tomllib")  # Python ≥ 3.11

ROOT = Path(__file__).resolve().parents[1]
#: The layers of ``mbs``, lowest first: a module may import its own layer and those before it.
LAYERS = ("base", "flex", "core", "solve", "excitation", "io", "analysis", "turbine", "viz",
          "app")
MAX_LINES = 800


def _sources() -> dict[str, Path]:
    """Dotted module name → file, for ``mbs`` and for the models (installed as ``mbs.models``)."""
    out = {}
    for top, prefix in ((ROOT / "mbs", ("mbs",)), (ROOT / "models", ("mbs", "models"))):
        for path in sorted(top.rglob("*.py")):
            parts = prefix + path.relative_to(top).with_suffix("").parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = path
    return out


def _imports(name: str, path: Path, known: set[str]) -> set[str]:
    """The modules of ``known`` that module ``name`` imports, anywhere in its source."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            targets = [module] + [f"{module}.{alias.name}" for alias in node.names]
        else:
            continue
        for target in targets:
            if target.split(".")[0] == "models":
                found.add("mbs.models")  # the uninstalled name of the models
            # a submodule import also imports its packages
            parts = target.split(".")
            for k in range(len(parts), 0, -1):
                candidate = ".".join(parts[:k])
                if candidate in known and candidate != name:
                    found.add(candidate)
                    break
    return found


SOURCES = _sources()
GRAPH = {name: _imports(name, path, set(SOURCES)) for name, path in SOURCES.items()}


def _layer(name: str) -> str | None:
    parts = name.split(".")
    if len(parts) >= 2 and parts[1] in LAYERS:
        return parts[1]
    return None


def test_the_source_is_found():
    assert "mbs.core.model" in SOURCES and "mbs.solve.simulate" in SOURCES
    assert "mbs.models.rotor_column" in SOURCES
    assert GRAPH["mbs.solve.simulate"] >= {"mbs.core.entry", "mbs.solve.explicit"}


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The cycles that a depth-first search meets as back edges."""
    state: dict[str, int] = {}
    cycles = []

    def visit(node: str, path: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                cycles.append(path[path.index(nxt):] + [nxt])
            elif nxt not in state:
                visit(nxt, [*path, nxt])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    return cycles


def _layer_violations(graph: dict[str, set[str]]) -> list[str]:
    bad = []
    for name, targets in graph.items():
        mine = _layer(name)
        if mine is None:
            continue
        for target in targets:
            theirs = _layer(target)
            if target == "mbs" or target.startswith("mbs.models"):
                bad.append(f"{name} imports {target}")
            elif theirs is not None and LAYERS.index(theirs) > LAYERS.index(mine):
                bad.append(f"{name} ({mine}) imports {target} ({theirs})")
    return bad


def test_no_import_cycles():
    """Packages (``__init__``) count as nodes; the top-level ``mbs`` facade is left out, since
    every module is below it."""
    graph = {k: {v for v in vs if v != "mbs"} for k, vs in GRAPH.items() if k != "mbs"}
    cycles = _cycles(graph)
    assert not cycles, "import cycles: " + "; ".join(" -> ".join(c) for c in cycles)


def test_layers_import_only_downwards():
    bad = _layer_violations(GRAPH)
    assert not bad, "\n".join(bad)


def test_the_engine_never_imports_a_model():
    bad = [f"{name} imports {t}" for name, targets in GRAPH.items()
           if not name.startswith("mbs.models") for t in targets if t.startswith("mbs.models")]
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("name", sorted(SOURCES))
def test_no_module_over_800_lines(name):
    n = len(SOURCES[name].read_text(encoding="utf-8").splitlines())
    assert n <= MAX_LINES, f"{SOURCES[name].relative_to(ROOT)} has {n} lines (at most {MAX_LINES})"


def test_installed_packages_are_every_package_folder():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    listed = set(config["tool"]["setuptools"]["packages"])
    folders = {name for name, path in SOURCES.items() if path.name == "__init__.py"}
    assert listed == folders
    assert config["tool"]["setuptools"]["package-dir"]["mbs.models"] == "models"


def test_the_checks_catch_what_they_are_for(tmp_path):
    """On made-up sources: a function-local import is found, relative and absolute; a cycle
    through three modules and an upward import are reported."""
    fake = tmp_path / "fake.py"
    fake.write_text("def f():\n    from ..solve import simulate\n    import models.rotor_column\n",
                    encoding="utf-8")
    got = _imports("mbs.core.fake", fake, {"mbs.solve", "mbs.solve.simulate", "mbs.models"})
    assert got == {"mbs.solve", "mbs.solve.simulate", "mbs.models"}
    ring = {"mbs.core.a": {"mbs.core.b"}, "mbs.core.b": {"mbs.core.c"},
            "mbs.core.c": {"mbs.core.a"}}
    assert _cycles(ring) == [["mbs.core.a", "mbs.core.b", "mbs.core.c", "mbs.core.a"]]
    assert _cycles({"mbs.core.a": {"mbs.base.b"}, "mbs.base.b": set()}) == []
    assert _layer_violations({"mbs.core.a": {"mbs.solve.b"}}) == [
        "mbs.core.a (core) imports mbs.solve.b (solve)"]
    assert _layer_violations({"mbs.solve.b": {"mbs.core.a"}}) == []
