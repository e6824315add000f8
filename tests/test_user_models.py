"""A user's own models: loaded by file path or by module name, run, swept and viewed; import
errors inside them shown with their file and line; the built-in models found whatever the
current directory holds (a user's own ``models`` package included)."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import matplotlib.figure
import pytest

import mbs
from mbs.app.registry import (
    ModelImportError,
    UnknownModelError,
    load_model,
    model_label,
    model_source,
    summary_keys,
)
from mbs.app.sweep import TABLE_FILE, cases, run_case, sweep

#: A pendulum whose length is a parameter; the summary reports two numbers and a flag.
PENDULUM = '''
"""A pendulum of a user's own."""

import numpy as np

import mbs

PARAMETERS = {
    "length": (0.5, "m", "distance from the pivot to the mass centre"),
    "theta0": (0.3, "rad", "initial angle"),
}
SCENARIOS = {"swing": {"description": "free swing", "t_end": 0.5, "dt_out": 0.01}}
# SUMMARY_KEYS

def build(**params):
    m = mbs.Model("pendulum", gravity=(0, 0, -9.81))
    m.add_body("link", mass=1.0, com=(0, 0, -params["length"]), inertia=(0.01, 0.01, 0.01),
               joint=mbs.Revolute(axis=(0, 1, 0), q0=params["theta0"], names=("theta",)))
    return m


def summary(result, params, scenario=None):
    theta = result.coord("theta")
    return {"label": "text first", "theta_final": float(theta[-1]),
            "max_abs_theta": float(np.max(np.abs(theta))),
            "crossed": bool(np.any(np.sign(theta) != np.sign(theta[0])))}
'''


def pendulum(keys: str = "") -> str:
    """The pendulum model's source, with ``keys`` in place of its SUMMARY_KEYS line."""
    return PENDULUM.replace("# SUMMARY_KEYS\n", keys)


def run_cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "mbs", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=600)


def one_line_error(p: subprocess.CompletedProcess) -> str:
    assert p.returncode == 2, p.stderr
    assert "Traceback" not in p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    return lines[0]


# ------------------------------------------------------------------------------------------
# the built-in models, whatever the current directory holds


def test_builtin_models_beside_a_users_models_package(tmp_path):
    (tmp_path / "models").mkdir()
    (tmp_path / "models" / "__init__.py").write_text('raise RuntimeError("the user\'s own")\n')
    (tmp_path / "models" / "rotor_column.py").write_text('raise RuntimeError("not this one")\n')
    p = run_cli("models", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "rotor_column" in p.stdout and "runup" in p.stdout
    q = subprocess.run([sys.executable, "-c", "import mbs; print(mbs.list_models())"],
                       capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert q.returncode == 0, q.stderr
    assert "rotor_column" in q.stdout
    one = run_cli("analytic", "rotor_column", "--json", cwd=tmp_path)
    assert one.returncode == 0, one.stderr


# ------------------------------------------------------------------------------------------
# a model file: run, view


def test_run_a_model_file_by_path_and_view_it(tmp_path):
    (tmp_path / "my_model.py").write_text(pendulum())
    p = run_cli("run", "./my_model.py", "--no-progress", "--no-viewer", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    out = tmp_path / "out" / "my_model" / "swing"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["model"] == "my_model" and summary["scenario"] == "swing"
    assert summary["parameters"] == {"length": 0.5, "theta0": 0.3}
    result = mbs.Result.load(out / "result.npz")
    assert result.meta["model"] == "my_model"
    assert result.meta["model_source"] == str((tmp_path / "my_model.py").resolve())
    assert summary["theta_final"] == pytest.approx(float(result.coord("theta")[-1]))
    # `mbs view` loads the model from the file passed with --model, from any directory
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    v = run_cli("view", str(out), "--model", str(tmp_path / "my_model.py"), "--html",
                "page.html", cwd=elsewhere)
    assert v.returncode == 0, v.stderr
    assert "my_model.py" in v.stderr
    assert (elsewhere / "page.html").stat().st_size > 10_000


def test_run_a_model_module_by_name(tmp_path):
    (tmp_path / "mypkg").mkdir()
    (tmp_path / "mypkg" / "__init__.py").write_text("")
    (tmp_path / "mypkg" / "pend.py").write_text(pendulum())
    p = run_cli("run", "mypkg.pend", "--set", "length=0.8", "--out", "o", "--no-progress",
                "--no-viewer", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    result = mbs.Result.load(tmp_path / "o" / "result.npz")
    assert result.meta["model"] == "pend" and result.meta["model_source"] == "mypkg.pend"
    assert result.meta["params"]["length"] == 0.8


# ------------------------------------------------------------------------------------------
# import errors inside a user's model


BROKEN = {
    "raises.py": ("import math\n\nSCENARIOS = {}\nx = 1 / 0\n", 4, "ZeroDivisionError"),
    "syntax.py": ("PARAMETERS = {}\n\ndef build(:\n    pass\n", 3, "SyntaxError"),
    "needs.py": ("import json\nimport no_such_dependency_xyz\n", 2,
                 "ModuleNotFoundError: No module named 'no_such_dependency_xyz'"),
}


@pytest.mark.parametrize("file", sorted(BROKEN))
def test_import_error_in_a_model_file_shows_file_and_line(tmp_path, file):
    text, line, words = BROKEN[file]
    (tmp_path / file).write_text(text)
    err = one_line_error(run_cli("run", f"./{file}", cwd=tmp_path))
    assert str((tmp_path / file).resolve()) in err and f"line {line}" in err and words in err
    assert "unknown model" not in err
    with pytest.raises(ModelImportError, match=f"line {line}: {words}"):
        load_model(str(tmp_path / file))


def test_import_error_in_a_model_module_shows_file_and_line(tmp_path):
    (tmp_path / "mypkg").mkdir()
    (tmp_path / "mypkg" / "__init__.py").write_text("")
    (tmp_path / "mypkg" / "broken.py").write_text("A = 1\nraise ValueError('bad setting')\n")
    for command in ("run", "analytic"):
        err = one_line_error(run_cli(command, "mypkg.broken", cwd=tmp_path))
        assert str(tmp_path / "mypkg" / "broken.py") in err and "line 2" in err
        assert "ValueError: bad setting" in err
    # a module that is not there is an unknown model, and the message says which part
    err = one_line_error(run_cli("run", "mypkg.nothing", cwd=tmp_path))
    assert "unknown model 'mypkg.nothing'" in err and "Valid models: " in err


def test_unknown_names_and_files(tmp_path):
    err = one_line_error(run_cli("run", "no_such_model", cwd=tmp_path))
    assert "unknown model 'no_such_model'. Valid models: " in err and "rotor_column" in err
    err = one_line_error(run_cli("run", "./missing.py", cwd=tmp_path))
    assert "no such file" in err and "missing.py" in err
    (tmp_path / "plain.py").write_text("A = 1\n")
    err = one_line_error(run_cli("sweep", "plain.py", "--grid", "A=1,2", cwd=tmp_path))
    assert "defines no build and SCENARIOS" in err
    with pytest.raises(KeyError):
        mbs.load_model("no_such_model")
    with pytest.raises(UnknownModelError, match="no module named 'nopkg_xyz'"):
        load_model("nopkg_xyz.model")


# ------------------------------------------------------------------------------------------
# in process: the registry and the sweep


def test_load_model_by_path_once_per_file(tmp_path, monkeypatch):
    (tmp_path / "my_model.py").write_text(pendulum())
    monkeypatch.chdir(tmp_path)
    a = load_model("my_model.py")
    b = load_model(str(tmp_path / "my_model.py"))
    assert a is b and sys.modules[a.__name__] is a
    assert model_label(a) == "my_model"
    assert model_source(a) == str((tmp_path / "my_model.py").resolve())
    assert load_model(model_source(a)) is a
    rc = load_model("rotor_column")
    assert model_label(rc) == "rotor_column" and model_source(rc) == "mbs.models.rotor_column"
    assert summary_keys(a) == (None, None)


def _plotted(monkeypatch) -> list[tuple[str, list[str]]]:
    """Record (title, legend texts) of every figure that is saved."""
    seen = []
    save = matplotlib.figure.Figure.savefig

    def spy(fig, *args, **kwargs):
        ax = fig.axes[0]
        legend = ax.get_legend()
        seen.append((ax.get_title(), [t.get_text() for t in legend.get_texts()]
                     if legend is not None else []))
        return save(fig, *args, **kwargs)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", spy)
    return seen


@pytest.mark.parametrize("keys, title, legend", [
    ("", "my_model/swing: theta_final", []),
    ('SUMMARY_KEYS = ("max_abs_theta", "crossed")\n', "my_model/swing: max_abs_theta",
     ["crossed = True"]),
])
def test_sweep_of_a_model_file_maps_the_models_figure(tmp_path, monkeypatch, keys, title,
                                                        legend):
    """The map shows the model's SUMMARY_KEYS figure and mark; without them, the first numeric
    figure and no mark. The cases load the model from its file."""
    tag = "keys" if keys else "plain"
    file = tmp_path / tag / "my_model.py"
    file.parent.mkdir()
    file.write_text(pendulum(keys))
    seen = _plotted(monkeypatch)
    grid = {"theta0": [0.1, 0.2, 0.3]}
    records = sweep(str(file), grid, t_end=0.5, workers=0, out=tmp_path / "out",
                    progress=False)
    assert [r["status"] for r in records] == ["ok"] * 3
    assert {r["model"] for r in records} == {str(file.resolve())}
    assert seen == [(title, legend)]
    assert len((tmp_path / "out" / TABLE_FILE).read_text().splitlines()) == 4
    # a case run on its own (as a worker runs it) loads the file and gives the same record
    case = cases(str(file), grid, t_end=0.5)[1]
    rec = run_case(case["model"], case["scenario"], case["params"], case["t_end"])
    assert rec["id"] == case["id"] == records[1]["id"]
    assert rec["theta_final"] == records[1]["theta_final"]


def test_a_broken_model_file_in_a_sweep_case_is_an_error_record(tmp_path):
    (tmp_path / "broken.py").write_text("\n\nraise RuntimeError('boom')\n")
    rec = run_case(str(tmp_path / "broken.py"), None, {"x": 1.0})
    assert rec["status"] == "error"
    assert "ModelImportError" in rec["message"] and "line 3: RuntimeError: boom" in rec["message"]
    assert str((tmp_path / "broken.py").resolve()) in rec["message"]


def test_view_names_the_model_file_that_raises(tmp_path):
    """A result whose recorded model file now fails to import: one line naming the file."""
    (tmp_path / "m.py").write_text(pendulum())
    out = tmp_path / "run"
    p = run_cli("run", "m.py", "--out", str(out), "--no-progress", "--no-viewer", "--no-plots",
                cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    (tmp_path / "m.py").write_text(textwrap.dedent("""
        import mbs

        raise ImportError("edited since")
    """))
    v = run_cli("view", str(out), "--model", "m.py", "--html", str(tmp_path / "x.html"),
                cwd=tmp_path)
    err = v.stderr.strip().splitlines()[-1]
    assert v.returncode == 2 and "Traceback" not in v.stderr
    assert str((tmp_path / "m.py").resolve()) in err and "line 4: ImportError: edited since" in err
