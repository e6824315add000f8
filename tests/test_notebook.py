"""Jupyter display (:mod:`mbs.viz.notebook`): the HTML of results and models, the viewer in an
escaped ``<iframe srcdoc>`` that loads nothing from elsewhere, the registration that
``import mbs`` does inside IPython (and only there), and ``examples/tour.ipynb`` executed in a
real kernel."""

from __future__ import annotations

import base64
import html
import re
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import mbs
from mbs.viz import notebook
from mbs.viz.html_export import find_external_urls

ROOT = Path(__file__).resolve().parents[1]
TOUR = ROOT / "examples" / "tour.ipynb"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def spring_pendulum() -> mbs.Model:
    """The README tour's model: a pendulum on a carriage that rides a vertical spring."""
    m = mbs.Model("pendulum on a spring", gravity=(0, 0, -9.81))
    m.add_body("carriage", mass=2.0, inertia=(0.01, 0.01, 0.01),
               joint=mbs.Prismatic(axis=(0, 0, 1), names=("z",)))
    m.add_coordinate_spring("spring", "z", stiffness=400.0)
    m.add_body("link", mass=1.0, com=(0, 0, -0.3), inertia=(0.03, 0.03, 0.001),
               parent="carriage", joint=mbs.Revolute(axis=(1, 0, 0), q0=0.8, names=("theta",)))
    return m


@pytest.fixture(scope="module")
def run():
    cm = spring_pendulum().compile()
    return cm, mbs.simulate(cm, t_end=1.0, dt_out=0.01)


class _Attributes(HTMLParser):
    """Tags and attributes of a fragment, as a browser's parser reads them."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.tags: list[tuple[str, dict]] = []

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))


def _tags(fragment: str, name: str) -> list[dict]:
    parser = _Attributes()
    parser.feed(fragment)
    return [attrs for tag, attrs in parser.tags if tag == name]


def _png_of(fragment: str) -> bytes:
    (img,) = _tags(fragment, "img")
    prefix = "data:image/png;base64,"
    assert img["src"].startswith(prefix)
    return base64.b64decode(img["src"][len(prefix):])


# ----------------------------------------------------------------------------------------------
# Results
# ----------------------------------------------------------------------------------------------


def test_result_summary_names_model_status_dof_and_counters(run):
    cm, r = run
    text = notebook.result_html(r)
    assert "mbs.Result" in text and "pendulum on a spring" in text
    assert "0 (finished)" in text and html.escape(r.message) in text
    assert re.search(r"<th>n_dof</th><td>2 \(", text)
    assert f"<th>samples</th><td>{r.t.size}</td>" in text
    assert f"<th>nfev</th><td>{r.nfev} " in text and r.nfev > 0
    assert "0 … 1 s" in text
    assert find_external_urls(text) == []


def test_result_plot_is_an_inline_png(run):
    pytest.importorskip("matplotlib")
    _, r = run
    png = _png_of(notebook.result_html(r))
    assert png.startswith(PNG_MAGIC)
    assert png == notebook.coordinate_plot_png(r)


def test_a_failed_empty_result_says_so_without_a_plot(run):
    cm, r = run
    empty = mbs.Result(t=np.zeros(0), q=np.zeros((0, 2)), qd=np.zeros((0, 2)),
                       qdd=np.zeros((0, 2)), coord_names=list(r.coord_names),
                       velocity_names=list(r.velocity_names), reactions=np.zeros((0, 0)),
                       reaction_names=[], status=-1, message="The <state> & so on",
                       meta={"model": "m"})
    text = notebook.result_html(empty)
    assert "-1 (failed)" in text and "The &lt;state&gt; &amp; so on" in text
    assert "no samples" in text and _tags(text, "img") == []
    assert notebook.coordinate_plot_png(empty) is None


def test_the_plot_draws_at_most_max_plotted_coordinates():
    pytest.importorskip("matplotlib")
    n = notebook.MAX_PLOTTED + 3
    t = np.linspace(0.0, 1.0, 11)
    r = mbs.Result(t=t, q=np.outer(t, np.arange(n)), qd=np.zeros((11, n)),
                   qdd=np.zeros((11, n)), coord_names=[f"c{k}" for k in range(n)],
                   velocity_names=[f"c{k}" for k in range(n)], reactions=np.zeros((11, 0)),
                   reaction_names=[])
    text = notebook.result_html(r)
    assert f"the first {notebook.MAX_PLOTTED} of {n}" in text
    few = notebook.coordinate_plot_png(r, max_coordinates=2)
    assert few.startswith(PNG_MAGIC) and few != notebook.coordinate_plot_png(r)


# ----------------------------------------------------------------------------------------------
# The viewer in an iframe
# ----------------------------------------------------------------------------------------------


def test_the_iframe_srcdoc_is_escaped_and_reads_back_as_the_page():
    page = '<!DOCTYPE html><p title="a">x & y</p><script>var s = "</div>" + \'q\';</script>'
    fragment = notebook.viewer_iframe(page, height=300)
    raw = re.search(r'srcdoc="([^"]*)"', fragment).group(1)
    assert "<" not in raw and ">" not in raw and "'" not in raw
    (frame,) = _tags(fragment, "iframe")
    assert frame["srcdoc"] == page
    assert "height:300px" in fragment
    with pytest.raises(ValueError, match="height"):
        notebook.viewer_iframe(page, height=10)


def test_show_embeds_the_playback_offline(run):
    cm, r = run
    view = notebook.show(cm, r)
    assert "mbs.Result" in view._repr_html_() and "0 (finished)" in view.html
    (frame,) = _tags(view.html, "iframe")
    page = frame["srcdoc"]
    assert "new MeshCat.Viewer" in page and "pendulum on a spring" in page
    assert find_external_urls(view.html) == [] and find_external_urls(page) == []
    assert repr(view) == f"NotebookView('pendulum on a spring: {r.t.size} samples')"


def test_show_rejects_a_result_of_another_model(run):
    cm, r = run
    other = mbs.Model("other")
    other.add_body("b", mass=1.0, inertia=(1, 1, 1), joint=mbs.Revolute(axis=(0, 0, 1)))
    with pytest.raises(ValueError, match="not those of model 'other'"):
        notebook.show(other, r)


# ----------------------------------------------------------------------------------------------
# Models
# ----------------------------------------------------------------------------------------------


def test_model_tables_list_bodies_joints_and_coordinates(run):
    cm, _ = run
    text = notebook.model_html(cm, scene=False)
    assert "<td>carriage</td><td>world</td><td>prismatic</td><td>2</td><td>z</td>" in text
    assert "<td>link</td><td>carriage</td><td>revolute</td><td>1</td><td>theta</td>" in text
    assert "<td>theta</td><td>free</td><td>0.8</td><td>0</td>" in text
    assert re.search(r"<th>n_dof</th><td>2 \(free 2, prescribed 0", text)
    assert _tags(text, "iframe") == []


def test_model_display_shows_the_scene_at_rest_and_a_builder_compiles_first(run):
    cm, _ = run
    text = notebook.model_html(spring_pendulum())
    (frame,) = _tags(text, "iframe")
    assert "new MeshCat.Viewer" in frame["srcdoc"] and find_external_urls(text) == []
    tables = notebook.model_html(cm, scene=False)
    assert text.startswith(tables.removesuffix("</div>"))


def test_a_model_that_does_not_compile_displays_its_error():
    text = notebook.model_html(mbs.Model("empty <one>"))
    assert "does not compile" in text and "has no bodies" in text
    assert "empty &lt;one&gt;" in text


def test_free_joint_positions_are_listed_with_their_quaternion():
    m = mbs.Model("floating")
    m.add_body("box", mass=1.0, inertia=(1, 1, 1), joint=mbs.Free())
    text = notebook.model_html(m, scene=False)
    assert "<td>box.vx</td><td>free</td><td>see below</td>" in text
    assert "box (free joint): position (0, 0, 0) m" in text
    assert "quaternion (w, x, y, z) = (1, 0, 0, 0)" in text


# ----------------------------------------------------------------------------------------------
# Registration with IPython
# ----------------------------------------------------------------------------------------------


def test_register_hooks_the_html_formatter(run):
    formatters = pytest.importorskip("IPython.core.formatters")
    cm, r = run
    display = formatters.DisplayFormatter()
    notebook.register(SimpleNamespace(display_formatter=display))
    data, _ = display.format(r)
    assert data["text/plain"] == repr(r)
    assert data["text/html"] == notebook.result_html(r)
    data, _ = display.format(cm)
    assert "<caption>Bodies</caption>" in data["text/html"]


def _python(code: str) -> str:
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=ROOT, timeout=300)
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()


def test_plain_python_import_does_not_touch_ipython():
    out = _python("import sys, mbs; "
                  "print('IPython' in sys.modules, 'mbs.viz.notebook' in sys.modules)")
    assert out == "False False"


def test_import_inside_ipython_registers_the_display():
    pytest.importorskip("IPython")
    out = _python(
        "from IPython.core.interactiveshell import InteractiveShell\n"
        "shell = InteractiveShell.instance()\n"
        "import mbs\n"
        "html = shell.display_formatter.formatters['text/html']\n"
        "print(html.lookup_by_type(mbs.Result).__name__, "
        "html.lookup_by_type(mbs.CompiledModel).__name__, "
        "html.lookup_by_type(mbs.Model).__name__)\n"
    )
    assert out == "result_html model_html model_html"


# ----------------------------------------------------------------------------------------------
# The example notebook, in a real kernel
# ----------------------------------------------------------------------------------------------


def _html_outputs(nb) -> list[str]:
    return [o["data"]["text/html"] for c in nb.cells if c.cell_type == "code"
            for o in c.outputs if "text/html" in o.get("data", {})]


def test_the_tour_notebook_runs_and_displays_inline(tmp_path):
    nbformat = pytest.importorskip("nbformat", reason="nbformat is not installed")
    nbclient = pytest.importorskip("nbclient", reason="nbclient is not installed")
    pytest.importorskip("ipykernel", reason="ipykernel is not installed (no python3 kernel)")
    pytest.importorskip("matplotlib")
    nb = nbformat.read(TOUR, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path)}})
    client.execute()  # raises CellExecutionError naming the cell if one fails
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    pages = _html_outputs(nb)
    summaries = [p for p in pages if "<caption>mbs.Result</caption>" in p]
    assert summaries and "0 (finished)" in summaries[0] and "<th>n_dof</th><td>2 (" in summaries[0]
    assert _png_of(summaries[0]).startswith(PNG_MAGIC)
    plots = [o for o in outputs if "image/png" in o.get("data", {})]
    assert plots and base64.b64decode(plots[0]["data"]["image/png"]).startswith(PNG_MAGIC)
    models = [p for p in pages if "<caption>Bodies</caption>" in p]
    assert models and _tags(models[0], "iframe")
    playback = [p for p in pages if "<iframe" in p and "<caption>mbs.Result</caption>" in p]
    assert playback
    for page in pages:
        assert find_external_urls(page) == []
        for frame in _tags(page, "iframe"):
            assert find_external_urls(frame["srcdoc"]) == []
