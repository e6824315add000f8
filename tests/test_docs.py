"""The documentation site: ``mkdocs build --strict`` passes and writes the API reference and the
gallery; the docstrings' reStructuredText markup is rendered as Markdown; the snippets of
"Building a model" run and say what they claim."""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"


def _missing(*modules: str) -> list[str]:
    return [m for m in modules if importlib.util.find_spec(m) is None]


needs_mkdocs = pytest.mark.skipif(
    bool(_missing("mkdocs", "material", "mkdocstrings", "mkdocstrings_handlers")),
    reason="mkdocs, mkdocs-material or mkdocstrings[python] is not installed "
           "(pip install -e '.[docs]')",
)


@needs_mkdocs
def test_mkdocs_build_strict(tmp_path):
    site = tmp_path / "site"
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    proc = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-d", str(site)],
                          cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, f"mkdocs build --strict failed:\n{proc.stdout}\n{proc.stderr}"
    api = (site / "api" / "model" / "index.html").read_text(encoding="utf-8")
    assert (site / "api" / "index.html").is_file()
    # The reference is rendered from the docstrings: a method and its documented units.
    assert "add_spring_damper" in api and "N·s/m" in api
    # The joints' table of the module docstring became an HTML table.
    assert "<table>" in api and "Prismatic" in api
    assert ":func:" not in api and ":class:" not in api
    gallery = (site / "gallery" / "index.html").read_text(encoding="utf-8")
    for image in re.findall(r'src="\.\./(img/[^"]+\.png)"', gallery):
        assert (site / image).is_file(), image
    assert "img/spring_double_pendulum.png" in gallery
    # The example scripts are included from examples/ as they are.
    assert "def build() -&gt; mbs.Model:" in re.sub(r"<[^>]+>", "", gallery)
    # The README sections are put in by the hook, not left as markers.
    for page in ("index.html", "tour/index.html", "getting-started/index.html"):
        html = (site / page).read_text(encoding="utf-8")
        assert "readme:" not in html and "readme-intro:" not in html, page
    tour = re.sub(r"<[^>]+>", "", (site / "tour" / "index.html").read_text(encoding="utf-8"))
    assert "mbs.simulate(" in tour


def _load(name: str):
    spec = importlib.util.spec_from_file_location(name, DOCS / "_ext" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _extension():
    pytest.importorskip("griffe", reason="griffe (from mkdocstrings[python]) is not installed")
    return _load("rst_markup")


@needs_mkdocs
def test_readme_sections_of_the_hook():
    hook = _load("readme")
    readme = ("# Title\n\nIntro [a script](examples/x.py), ![a figure](docs/img/p.png).\n\n"
              "## Tour\n\ntext\n\n```bash\n# a comment, not a heading\n```\n\n### Python\n\n"
              "more\n\n## Next\n")
    assert hook.readme_section(readme, "Title", 1, intro=True) == (
        "Intro a script (`examples/x.py`), ![a figure](img/p.png).")
    assert hook.readme_section(readme, "Tour", 1).split("\n") == [
        "text", "", "```bash", "# a comment, not a heading", "```", "", "## Python", "", "more"]
    with pytest.raises(Exception, match="README.md has no section 'Missing'"):
        hook.readme_section(readme, "Missing", 1)


def test_rst_markup_roles_tables_literals():
    md = _extension().rst_to_markdown(
        "See :func:`beam_modes` and :class:`~mbs.core.compiled.CompiledModel`.\n"
        "\n"
        "=====  ======\n"
        "joint  coords\n"
        "=====  ======\n"
        "Fixed  –\n"
        "Free   x, y, z\n"
        "       and a quaternion\n"
        "=====  ======\n"
        "\n"
        "Example::\n"
        "\n"
        "    m = mbs.Model()\n")
    lines = md.split("\n")
    assert lines[0] == "See `beam_modes` and `CompiledModel`."
    assert "| joint | coords |" in lines
    assert "| Free | x, y, z and a quaternion |" in lines
    assert "Example:" in lines and "    m = mbs.Model()" in lines


def test_numpy_section_followed_by_a_paragraph_becomes_notes():
    md = _extension().rst_to_markdown(
        "Parameters\n----------\na : float\n    The value.\n\nAttributes ``t`` are read-only.\n")
    assert md.split("\n")[-4:] == ["Notes", "-----", "Attributes ``t`` are read-only.", ""]


def _python_blocks(page: str) -> list[str]:
    text = (DOCS / page).read_text(encoding="utf-8")
    return re.findall(r"^```python\n(.*?)^```", text, flags=re.S | re.M)


def test_building_a_model_snippets_run(tmp_path, monkeypatch):
    page = "building-models.md"
    monkeypatch.chdir(tmp_path)
    blocks = _python_blocks(page)
    assert blocks, f"{page} has no Python snippets"
    namespace: dict = {"__name__": "docs_snippets"}
    for k, block in enumerate(blocks):
        exec(compile(block, f"{page}, snippet {k + 1}", "exec"), namespace)
        if "bob on a spring" in block:
            # The spring–damper's rest offset holds the bob 0.5 m below the anchor; gravity
            # sags it by m·g/k_z.
            assert namespace["r"].coord("bob.z")[-1] == pytest.approx(-0.5 - 9.81 / 400, abs=1e-4)
        if "blade on a hub" in block:
            assert namespace["cm"].q_names == ["hub", "blade.bend_z1", "blade.bend_y1",
                                               "blade.bend_z2"]
        if "cart and pendulum" in block:
            # HarmonicPulse's amplitude A is an acceleration: the cart moves by 2·A/ω².
            assert namespace["r"].coord("x").max() == pytest.approx(2 * 2.0 / (2 * np.pi) ** 2,
                                                                     rel=1e-6)
