"""A result file chooses no code to import: ``mbs view`` rebuilds a built-in model that the
result names, or the model the user passes with ``--model``; a result that records a module or
a file is a usage error, and nothing of it is imported."""

from __future__ import annotations

import subprocess
import sys

import numpy as np

from mbs.solve.result import Result


def run_cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "mbs", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=600)


def write_result(path, model: str, source: str | None = None) -> None:
    """A one-coordinate result whose metadata names ``model`` (and ``source``)."""
    meta = {"model": model, "scenario": "swing", "params": {}}
    if source is not None:
        meta["model_source"] = source
    t = np.linspace(0.0, 1.0, 5)
    Result(t=t, q=np.zeros((5, 1)), qd=np.zeros((5, 1)), qdd=np.zeros((5, 1)),
           coord_names=["theta"], velocity_names=["theta_d"], reactions=np.zeros((5, 0)),
           reaction_names=[], meta=meta).save(path)


def test_a_result_naming_a_module_imports_nothing(tmp_path):
    write_result(tmp_path / "result.npz", "this.x")
    p = run_cli("view", str(tmp_path), "--html", "page.html", cwd=tmp_path)
    assert p.returncode == 2, p.stderr
    assert "The Zen of Python" not in p.stdout
    assert "Traceback" not in p.stderr and "--model" in p.stderr
    assert not (tmp_path / "page.html").exists()


def test_a_result_naming_a_file_imports_nothing(tmp_path):
    marker = tmp_path / "marker"
    (tmp_path / "evil.py").write_text(f"open({str(marker)!r}, 'w').close()\n")
    write_result(tmp_path / "result.npz", "evil", str(tmp_path / "evil.py"))
    p = run_cli("view", str(tmp_path / "result.npz"), "--html", "page.html", cwd=tmp_path)
    assert p.returncode == 2, p.stderr
    assert "Traceback" not in p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "--model" in lines[0] and "evil.py" in lines[0], p.stderr
    assert not marker.exists()
