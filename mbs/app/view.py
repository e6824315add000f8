"""``mbs view``: replay a run's result in the browser, or export its page."""

from __future__ import annotations

import sys
import time
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from ..base.errors import ModelError
from ..core.prescribed import Constant, MotionLaw, Table
from ..solve.result import Result
from ..viz.scene import _prepare_view, export_result_html, finite_samples
from ..viz.viewer import serve_forever
from .registry import (
    MODEL_PACKAGE,
    ModelImportError,
    UnknownModelError,
    is_model_path,
    list_models,
    load_model,
    model_label,
    resolve_parameters,
)
from .runner import PARTIAL_FILE
from .usage import UsageError

#: The model hook by which ``mbs view`` rebuilds a model from a result alone (see
#: :func:`stored_motion` and :func:`_rebuild`).
REPLAY_HOOK = "replay_model"


def stored_motion(result: Result) -> dict[str, MotionLaw]:
    """The stored-samples excitation of ``result``: for each of its prescribed coordinates (its
    ``reaction_names`` that are coordinates and velocities), a law that replays the stored
    motion — a :class:`mbs.core.prescribed.Table` of the stored acceleration q̈ [m/s² or
    rad/s²] over the leading samples where t, q, q̇ and q̈ are finite, integrated from the first
    sample's q and q̇ (a :class:`Constant` at the first q when fewer than two samples are
    finite). A model's :data:`REPLAY_HOOK` puts its base on these laws instead of the input
    files (accelerogram records) that drove the run."""
    q_index = {name: k for k, name in enumerate(result.coord_names)}
    v_index = {name: k for k, name in enumerate(result.velocity_names)}
    t = np.asarray(result.t, dtype=float)
    motion: dict[str, MotionLaw] = {}
    for name in result.reaction_names:
        if name not in q_index or name not in v_index:
            continue
        iq, iv = q_index[name], v_index[name]
        rows = np.column_stack([t, result.q[:, iq], result.qd[:, iv], result.qdd[:, iv]])
        bad = ~np.all(np.isfinite(rows), axis=1)
        n = int(np.argmax(bad)) if bad.any() else rows.shape[0]
        if n >= 2:
            motion[name] = Table(t[:n].copy(), rows[:n, 3].copy(), v0=float(rows[0, 2]),
                                 d0=float(rows[0, 1]))
        elif n == 1:
            motion[name] = Constant(float(rows[0, 1]))
    return motion


def _rebuild(module, scenario: str | None, params: dict, result: Result):
    """The builder of the model of ``result``: the model's :data:`REPLAY_HOOK`
    ``replay_model(params, scenario, motion)`` when it has one, given the stored-samples
    excitation (:func:`stored_motion`), so that no input file of the run is read again; else
    ``build(**params)`` and the ``prepare`` hook of the scenario."""
    hook = getattr(module, REPLAY_HOOK, None)
    if hook is not None:
        return hook(params, scenario, stored_motion(result))
    model = module.build(**params)
    if scenario is not None and hasattr(module, "prepare"):
        module.prepare(model, scenario, params)
    return model


def _result_file(p: Path, target: str) -> Path:
    """The result file of ``target``: the file itself, or of a run directory its
    ``result.partial.npz`` (the checkpoint of a run that did not finish, newer than any
    ``result.npz`` beside it, since a finished run replaces the whole directory), else its
    ``result.npz``."""
    if not p.is_dir():
        return p
    partial = p / PARTIAL_FILE
    if partial.is_file():
        earlier = (" (result.npz there holds an earlier finished run)"
                   if (p / "result.npz").is_file() else "")
        print(f"mbs view: showing {partial}, the checkpoint of a run that did not "
              f"finish{earlier}", file=sys.stderr)
        return partial
    file = p / "result.npz"
    if not file.is_file():
        raise UsageError(f"no result.npz in directory {target}")
    return file


def _trusted_source(file: Path, meta: Mapping, model: str | None) -> str:
    """What to load the model of the result ``file`` from: ``model``, the model the user
    passed (``--model``), else the built-in model (of the installed ``mbs.models``) that the
    result's metadata names by plain name. A result that records a module or a file, which
    the user did not pass, is a usage error and nothing is imported: a result file does not
    choose the code that runs."""
    if model:
        if is_model_path(model):
            print(f"mbs view: loading the model file {model}", file=sys.stderr)
        return model
    source = str(meta.get("model_source") or meta.get("model"))
    builtin = source.removeprefix(f"{MODEL_PACKAGE}.")
    if builtin.isidentifier() and not builtin.startswith("_"):
        return builtin
    raise UsageError(f"{file} comes from model {source!r}, not a built-in model; mbs view "
                     f"imports only the built-in models unless told: pass --model {source} "
                     f"if you trust that code")


def _load_run(target: str, model: str | None = None):
    """The result at ``target`` (a run directory or a ``.npz``) and its model, rebuilt.

    The model is a built-in one that the result's metadata names (``meta["model_source"]``,
    else ``meta["model"]``), or ``model``, the one the user passed (a built-in model's name,
    a module name or a model file, see :func:`mbs.app.registry.load_model`); see
    :func:`_trusted_source`.
    """
    p = Path(target)
    if not p.exists():
        raise UsageError(f"no such file or directory: {target}")
    file = _result_file(p, target)
    if file.suffix.lower() != ".npz":
        hint = (f"; its run directory is {file.parent}"
                if (file.parent / "result.npz").is_file() else "")
        raise UsageError(f"{target} is not a result: mbs view wants a run directory (written "
                         f"by mbs run) or a result.npz{hint}")
    try:
        result = Result.load(file)
    except Exception as exc:  # numpy/zip/json raise many types for a file that is not a result
        raise UsageError(f"cannot read a result from {file}: {exc}") from None
    meta = result.meta if isinstance(result.meta, Mapping) else {}
    name = meta.get("model")
    if not name and not model:
        raise UsageError(f"{file} has no model metadata (meta['model']); it was not written by "
                         "`mbs run` — export it from Python with mbs.viz.scene.export_result_html")
    source = _trusted_source(file, meta, model)
    try:
        module = load_model(source)
    except UnknownModelError as exc:
        if model:
            raise UsageError(f"--model: {exc}") from None
        raise UsageError(f"{file} comes from model {source!r}, which is not a known model. "
                         f"Valid models: {', '.join(list_models())}") from None
    except ModelImportError as exc:
        raise UsageError(f"{file}: {exc}") from None
    name = name or model_label(module)
    scenario = meta.get("scenario")
    if scenario is not None and scenario not in module.SCENARIOS:
        raise UsageError(f"{file}: unknown scenario {scenario!r} for model {name!r}. "
                         f"Valid scenarios: {', '.join(module.SCENARIOS)}")
    try:
        params = resolve_parameters(module, dict(meta.get("params") or {}), scenario)
        cm = _rebuild(module, scenario, params, result).compile()
    except (KeyError, ModelError, TypeError) as exc:
        msg = str(exc).strip("'\"")
        raise UsageError(f"cannot rebuild model {name!r} from {file}: {msg}") from None
    if list(cm.q_names) != list(result.coord_names):
        raise UsageError(f"the model rebuilt from {file} has coordinates {cm.q_names}, the "
                         f"result {result.coord_names}")
    if result.t.size == 0:
        raise UsageError(f"{file} has no samples to show")
    if meta.get("partial"):
        print(f"mbs view: {file}: {result.message}", file=sys.stderr)
    if finite_samples(result) == 0:
        raise UsageError(f"{file} has no finite sample to show: its first sample (time and "
                         "coordinates) is not finite")
    return cm, result


def view_command(args) -> int:
    """``mbs view DIR_OR_RESULT [--model MODEL] [--html FILE] [--scale S] [--speed V]``.

    Loads ``result.npz`` (from a run directory, or the file itself), rebuilds the model from
    the result's metadata (a built-in model, or the ``--model`` the user passes; scenario,
    parameters, the module's ``prepare`` hook), and
    either writes the page to FILE (exit 0) or serves it live on loopback, printing the URL,
    until Ctrl-C (exit 0). Of a result that turns non-finite, the finite leading part plays,
    and the title says so. Usage errors raise :class:`mbs.app.usage.UsageError`.
    """
    speed = getattr(args, "speed", None)
    speed = 1.0 if speed is None else float(speed)  # 0 is refused below, not read as "unset"
    if not np.isfinite(speed) or speed <= 0.0:
        raise UsageError(f"--speed must be > 0, got {speed}")
    scale = getattr(args, "scale", None)
    if scale is not None and not (np.isfinite(scale) and scale > 0.0):
        raise UsageError(f"--scale must be > 0, got {scale}")
    cm, result = _load_run(args.path, getattr(args, "model", None))
    if getattr(args, "html", None):
        out = Path(args.html)
        if not out.parent.is_dir():
            raise UsageError(f"directory does not exist: {out.parent}")
        t0 = time.perf_counter()
        export_result_html(cm, result, out, scale=scale, speed=speed)
        print(f"wrote {out} ({time.perf_counter() - t0:.2f} s)")
        return 0
    objects, anim, title, options = _prepare_view(cm, result, scale, speed, 30.0, "auto")
    print(f"{title}: {anim.n_frames} frames, {anim.duration:g} s", file=sys.stderr)
    serve_forever(objects, anim, **options)
    return 0
