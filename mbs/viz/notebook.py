"""Jupyter display: results and models shown inline, the viewer playing in the notebook.

In a notebook, ``import mbs`` registers the HTML formatters of this module with IPython
(:func:`register`), so that the last expression of a cell displays

* a :class:`~mbs.solve.result.Result` as a summary (model, status and message, n_dof, time
  range, samples, evaluations) and a plot of its coordinates (an inline PNG, when matplotlib
  is installed);
* a :class:`~mbs.core.compiled.CompiledModel` or an :class:`~mbs.core.model.Model` (compiled
  first) as tables of its bodies and coordinates and its scene at rest, in the viewer.

A result does not know the compiled model it came from (it keeps names and parameters only), so
its playback is asked for explicitly: ``mbs.viz.notebook.show(cm, result)`` returns an object
that displays the summary and the viewer's self-contained page
(:func:`mbs.viz.scene.export_result_html`) in an ``<iframe srcdoc=...>``, which works offline:
the page inlines meshcat's JavaScript (about 1 MB per viewer in the saved notebook).

Nothing here is imported by ``import mbs`` outside IPython; the viewer (trimesh, meshcat) and
matplotlib are imported when a display needs them.
"""

from __future__ import annotations

import base64
import html
import io
import os
import tempfile
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..base.codes import FIXED, FREE, PRISMATIC, REVOLUTE
from ..base.errors import ModelError
from ..core.compiled import CompiledModel
from ..core.model import Model
from ..solve.result import Result

__all__ = [
    "MAX_PLOTTED",
    "NotebookView",
    "coordinate_plot_png",
    "model_html",
    "register",
    "result_html",
    "show",
    "viewer_iframe",
    "viewer_page",
]

#: Coordinates drawn at most in a result's plot (the first ones, in the model's order).
MAX_PLOTTED = 6
#: Height of the inline viewer [CSS px].
VIEWER_HEIGHT = 420

_JOINTS = {FIXED: "fixed", REVOLUTE: "revolute", PRISMATIC: "prismatic", FREE: "free"}
_STATUS = {0: ("finished", "#1a7f37"), 1: ("interrupted", "#9a6700"), -1: ("failed", "#cf222e")}
_STYLE = ("<style>.mbs-nb table{border-collapse:collapse;margin:0.3em 0 0.6em 0;}"
          ".mbs-nb th,.mbs-nb td{padding:2px 8px;text-align:left;"
          "border-bottom:1px solid #ddd;}.mbs-nb caption{text-align:left;font-weight:bold;}"
          "</style>")


class NotebookView:
    """A piece of HTML that Jupyter displays (``_repr_html_``); see :func:`show`.

    Attributes
    ----------
    html : str
        The fragment: summary or tables, and the viewer in an ``<iframe srcdoc=...>``.
    title : str
        What it shows, for the plain-text representation.
    """

    def __init__(self, html_text: str, title: str) -> None:
        self.html = html_text
        self.title = title

    def _repr_html_(self) -> str:
        return self.html

    def __repr__(self) -> str:
        return f"NotebookView({self.title!r})"


# ----------------------------------------------------------------------------------------------
# Results
# ----------------------------------------------------------------------------------------------


def _esc(value: Any) -> str:
    return html.escape(str(value), quote=True)


def _rows(pairs: list[tuple[str, str]]) -> str:
    """Table rows of (header, already escaped HTML) pairs."""
    return "".join(f"<tr><th>{_esc(k)}</th><td>{v}</td></tr>" for k, v in pairs)


def _summary_table(result: Result) -> str:
    meta = result.meta if isinstance(result.meta, Mapping) else {}
    word, color = _STATUS.get(int(result.status), (f"code {result.status}", "#cf222e"))
    status = (f"<span style='color:{color};font-weight:bold'>{_esc(result.status)} "
              f"({_esc(word)})</span> — {_esc(result.message)}")
    t = np.asarray(result.t, dtype=float)
    t_range = f"{t[0]:.6g} … {t[-1]:.6g} s" if t.size else "no samples"
    pairs = [("model", _esc(meta.get("model", "—")))]
    if meta.get("scenario"):
        pairs.append(("scenario", _esc(meta["scenario"])))
    if meta.get("method"):
        pairs.append(("method", _esc(meta["method"])))
    prescribed = ", ".join(map(str, result.reaction_names)) or "none"
    pairs += [
        ("status", status),
        ("n_dof", f"{len(result.velocity_names)} (positions nq = {len(result.coord_names)}; "
                  f"prescribed: {_esc(prescribed)})"),
        ("t", t_range),
        ("samples", _esc(t.size)),
        ("nfev", f"{_esc(result.nfev)} (steps {_esc(result.nsteps)}, rejected "
                 f"{_esc(result.nrejected)})"),
        ("wall time", f"{result.wall_time:.3g} s"),
    ]
    return f"<table><caption>mbs.Result</caption>{_rows(pairs)}</table>"


def coordinate_plot_png(result: Result, max_coordinates: int = MAX_PLOTTED) -> bytes | None:
    """A PNG of the first ``max_coordinates`` position coordinates of ``result`` against time
    (one panel each, in the coordinates' own units: m, rad or modal amplitude); ``None`` when
    the result has no samples or matplotlib is not installed."""
    if result.t.size == 0 or not result.coord_names:
        return None
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        return None
    names = list(result.coord_names)[:max_coordinates]
    fig = Figure(figsize=(7.0, 0.4 + 1.25 * len(names)), dpi=90, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (k, name) in zip(axes, enumerate(names)):
        ax.plot(result.t, result.q[:, k], lw=1.2)
        ax.set_ylabel(name, rotation=0, ha="right", va="center")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


def result_html(result: Result) -> str:
    """The notebook display of a result: its summary and a plot of its coordinates.

    The plot (:func:`coordinate_plot_png`) is an inline ``data:`` PNG; the note under it names
    :func:`show`, which plays the result in the viewer given its compiled model.
    """
    parts = [_STYLE, "<div class='mbs-nb'>", _summary_table(result)]
    png = coordinate_plot_png(result)
    n = len(result.coord_names)
    if png is not None:
        shown = min(n, MAX_PLOTTED)
        more = (f" (the first {shown} of {n}; all are in <code>result.coord(name)</code>)"
                if n > shown else "")
        parts.append(f"<div>Coordinates against time{more}:</div>"
                     f"<img alt='coordinates of the result against time' "
                     f"src='data:image/png;base64,{base64.b64encode(png).decode('ascii')}'/>")
    elif result.t.size:
        parts.append("<div>Install matplotlib for a plot of the coordinates.</div>")
    parts.append("<div><small>Play it: <code>mbs.viz.notebook.show(cm, result)</code> with the "
                 "compiled model it came from.</small></div></div>")
    return "".join(parts)


# ----------------------------------------------------------------------------------------------
# Models
# ----------------------------------------------------------------------------------------------


def _num(x: float) -> str:
    return f"{float(x):.6g}"


def _bodies_table(cm: CompiledModel) -> str:
    a = cm.arrays
    rows = []
    for b, name in enumerate(cm.body_names):
        parent = cm.body_names[int(a.parent[b])] if a.parent[b] >= 0 else "world"
        own = [cm.v_names[int(i)] for i in a.own_idx[a.own_ptr[b]:a.own_ptr[b + 1]]]
        kind = _JOINTS.get(int(a.jtype[b]), f"code {int(a.jtype[b])}")
        flex = f", flexible ({int(a.body_ne[b])} modes)" if name in cm.flexible else ""
        rows.append(f"<tr><td>{_esc(name)}</td><td>{_esc(parent)}</td>"
                    f"<td>{_esc(kind + flex)}</td><td>{_num(a.mass[b])}</td>"
                    f"<td>{_esc(', '.join(own) or '—')}</td></tr>")
    return ("<table><caption>Bodies</caption><tr><th>body</th><th>parent</th><th>joint</th>"
            "<th>mass [kg]</th><th>coordinates</th></tr>" + "".join(rows) + "</table>")


def _coordinates_table(cm: CompiledModel) -> str:
    """One row per velocity coordinate (the degrees of freedom): role, initial value, rate."""
    a = cm.arrays
    q_of_v = {int(v): int(q) for q, v in zip(a.scal_q, a.scal_v)}
    prescribed = {int(v) for v in a.presc_v}
    rows = []
    for v, name in enumerate(cm.v_names):
        q = q_of_v.get(v)
        q0 = _num(cm.q0[q]) if q is not None else "see below"
        role = "prescribed" if v in prescribed else "free"
        rows.append(f"<tr><td>{_esc(name)}</td><td>{role}</td><td>{q0}</td>"
                    f"<td>{_num(cm.v0[v])}</td></tr>")
    notes = []
    for i in a.quat_q:
        i = int(i)
        body = cm.q_names[i].rpartition(".")[0] or cm.q_names[i]
        pos = ", ".join(_num(x) for x in cm.q0[i:i + 3])
        quat = ", ".join(_num(x) for x in cm.q0[i + 3:i + 7])
        notes.append(f"<div><small>{_esc(body)} (free joint): position ({pos}) m, orientation "
                     f"quaternion (w, x, y, z) = ({quat})</small></div>")
    return ("<table><caption>Coordinates</caption><tr><th>coordinate</th><th>role</th>"
            "<th>initial value [m or rad]</th><th>initial rate [m/s or rad/s]</th></tr>"
            + "".join(rows) + "</table>" + "".join(notes))


def _model_header(cm: CompiledModel) -> str:
    a = cm.arrays
    pairs = [
        ("model", _esc(cm.name)),
        ("n_dof", f"{cm.n_dof} (free {a.free_v.size}, prescribed {a.presc_v.size}; "
                  f"positions nq = {a.nq})"),
        ("bodies", _esc(a.nb)),
        ("spring–dampers", _esc(", ".join(cm.spring_names) or "none")),
        ("gravity", f"({', '.join(_num(g) for g in a.gravity)}) m/s²"),
    ]
    return f"<table><caption>mbs model</caption>{_rows(pairs)}</table>"


def _compiled(model: Model | CompiledModel) -> CompiledModel:
    if isinstance(model, CompiledModel):
        return model
    if isinstance(model, Model):
        return model.compile()
    raise TypeError(f"expected an mbs.Model or CompiledModel, got {type(model).__name__}")


def model_html(model: Model | CompiledModel, *, scene: bool = True,
               height: int = VIEWER_HEIGHT) -> str:
    """The notebook display of a model: its bodies and coordinates, and (``scene``) the viewer
    showing it at rest in its initial configuration ``q0``, ``height`` CSS px tall.

    An :class:`~mbs.core.model.Model` is compiled first; if it does not compile, the display is
    the error that :meth:`~mbs.core.model.Model.compile` raised, naming the item at fault.
    """
    try:
        cm = _compiled(model)
    except ModelError as exc:
        name = getattr(model, "name", "model")
        return (f"<div class='mbs-nb'><b>mbs.Model {_esc(name)}</b>: does not compile — "
                f"{_esc(exc)}<br/>bodies so far: {_esc(', '.join(model.bodies) or 'none')}</div>")
    parts = [_STYLE, "<div class='mbs-nb'>", _model_header(cm), _bodies_table(cm),
             _coordinates_table(cm)]
    if scene:
        parts.append(viewer_iframe(viewer_page(cm), height=height))
    parts.append("</div>")
    return "".join(parts)


# ----------------------------------------------------------------------------------------------
# The viewer inline
# ----------------------------------------------------------------------------------------------


def _rest_result(cm: CompiledModel) -> Result:
    """A one-sample result at the initial configuration: the scene at rest."""
    a = cm.arrays
    return Result(t=np.zeros(1), q=cm.q0[None, :].copy(), qd=cm.v0[None, :].copy(),
                  qdd=np.zeros((1, a.nv)), coord_names=list(cm.q_names),
                  velocity_names=list(cm.v_names), reactions=np.zeros((1, a.presc_v.size)),
                  reaction_names=list(cm.prescribed_names), meta={"model": cm.name})


def viewer_page(cm: CompiledModel, result: Result | None = None, **options: Any) -> str:
    """The text of the viewer's self-contained page for ``result`` of ``cm`` (the model at
    rest when ``result`` is None), as :func:`mbs.viz.scene.export_result_html` writes it;
    ``options`` are that function's (``scale``, ``speed``, ``max_fps``, ``traces``)."""
    from .scene import export_result_html  # trimesh and meshcat: only when a viewer is shown

    shown = _rest_result(cm) if result is None else result
    with tempfile.TemporaryDirectory(prefix="mbs-notebook-") as folder:
        path = export_result_html(cm, shown, os.path.join(folder, "view.html"), **options)
        return path.read_text(encoding="utf-8")


def viewer_iframe(page: str, height: int = VIEWER_HEIGHT) -> str:
    """A page embedded as ``<iframe srcdoc=...>`` (HTML-escaped, so it runs offline, without a
    server), ``height`` CSS px tall, in a box the reader can resize."""
    if isinstance(height, bool) or not isinstance(height, int) or height < 50:
        raise ValueError(f"height must be an integer >= 50 (CSS px), got {height!r}")
    return (f"<div style='height:{height}px;width:100%;overflow:hidden;resize:both'>"
            f"<iframe srcdoc=\"{html.escape(page, quote=True)}\" "
            "style='width:100%;height:100%;border:none' "
            "title='mbs viewer'></iframe></div>")


def show(model: Model | CompiledModel, result: Result | None = None, *,
         scale: float | Mapping[str, float] | None = None, speed: float = 1.0,
         max_fps: float = 30.0, traces: Mapping[str, str] | str | None = "auto",
         height: int = VIEWER_HEIGHT) -> NotebookView:
    """A displayable view: ``result`` of ``model`` played in the viewer under its summary, or,
    without ``result``, the model's tables and its scene at rest.

    ``scale``, ``speed`` (playback relative to real time), ``max_fps`` (keyframes per second)
    and ``traces`` are those of :func:`mbs.viz.scene.export_result_html`; ``height`` is the
    viewer's height [CSS px]. The result must come from this model (same coordinates).
    """
    cm = _compiled(model)
    if result is None:
        return NotebookView(model_html(cm, height=height), f"{cm.name} at rest")
    page = viewer_page(cm, result, scale=scale, speed=speed, max_fps=max_fps, traces=traces)
    text = (_STYLE + "<div class='mbs-nb'>" + _summary_table(result)
            + viewer_iframe(page, height=height) + "</div>")
    return NotebookView(text, f"{cm.name}: {result.t.size} samples")


def register(ipython: Any) -> None:
    """Make ``ipython`` (an ``InteractiveShell``) display results and models as HTML
    (:func:`result_html`, :func:`model_html`); ``import mbs`` calls it inside IPython."""
    formatter = ipython.display_formatter.formatters["text/html"]
    formatter.for_type(Result, result_html)
    formatter.for_type(CompiledModel, model_html)
    formatter.for_type(Model, model_html)
