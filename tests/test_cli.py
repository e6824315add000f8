"""The ``mbs`` command line, run as a user would (a real subprocess)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import mbs


def run_cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "mbs", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=600)


def test_models_lists_rotor_column():
    p = run_cli("models")
    assert p.returncode == 0
    assert "rotor_column" in p.stdout and "runup" in p.stdout


def test_run_writes_result_summary_and_plot(tmp_path):
    out = tmp_path / "run"
    p = run_cli("run", "rotor_column", "--scenario", "runup", "--t-end", "3", "--set", "tau=2",
                "--out", str(out), "--no-progress")
    assert p.returncode == 0, p.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["model"] == "rotor_column" and summary["scenario"] == "runup"
    assert summary["parameters"]["tau"] == 2.0
    assert summary["n_dof"] == 4
    r = mbs.Result.load(out / "result.npz")
    assert summary["omega_final"] == pytest.approx(r.coord("q4", 1)[-1])
    assert r.t[-1] == pytest.approx(3.0)
    assert (out / "rotor_column.png").stat().st_size > 10_000
    with np.load(out / "result.npz") as z:
        for key in ("t", "q", "qd", "qdd", "coord_names"):
            assert key in z.files
    # figures print with units, to 5 significant digits; Ω stays below ω1 for 3 s at tau = 2
    lines = {line.split("=")[0].strip(): line.split("=", 1)[1].split()
             for line in p.stdout.splitlines() if " = " in line}
    assert lines["omega_final"][:2] == [f"{summary['omega_final']:.5g}", "rad/s"]
    assert summary["time_to_pass_omega1"] is None
    assert lines["time_to_pass_omega1"][:2] == ["not", "reached"]
    assert "None" not in p.stdout


def test_earthquake_run_prints_the_base_loads(tmp_path):
    out = tmp_path / "quake"
    p = run_cli("run", "rotor_column", "--scenario", "earthquake", "--t-end", "1", "--out",
                str(out), "--no-progress", "--no-plots", "--no-viewer")
    assert p.returncode == 0, p.stderr
    summary = json.loads((out / "summary.json").read_text())
    shear = next(line for line in p.stdout.splitlines() if "peak_base_shear" in line)
    moment = next(line for line in p.stdout.splitlines() if "peak_overturning_moment" in line)
    assert f"({summary['peak_base_shear'][0]:.0f}, " in shear and ") N " in shear
    assert summary["peak_base_shear"][0] > 1e5
    assert ") N·m " in moment


@pytest.mark.parametrize("args, needle", [
    (("run", "no_such_model"), "Valid models: "),
    (("run", "rotor_column", "--scenario", "walk"), "Valid scenarios: runup"),
    (("run", "rotor_column", "--set", "mass=3"), "Valid parameters: m1, m2"),
    (("run", "rotor_column", "--set", "tau=fast"), "needs a number"),
    (("run", "rotor_column", "--set", "tau"), "KEY=VALUE"),
    (("run", "rotor_column", "--set", "m2=-5"), "m2 must be > 0"),
])
def test_usage_errors_are_one_line_with_exit_code_2(args, needle):
    p = run_cli(*args)
    assert p.returncode == 2
    assert needle in p.stderr
    assert "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1


def test_example_script_runs(tmp_path):
    p = subprocess.run([sys.executable, "examples/spring_double_pendulum.py", "--t-end", "2",
                        "--out", str(tmp_path / "ex.png")], capture_output=True, text=True,
                       timeout=600)
    assert p.returncode == 0, p.stderr
    assert "energy drift" in p.stdout
    drift = float(p.stdout.split("energy drift over 2 s: ")[1].split(" J")[0])
    assert drift < 1e-6
    assert (tmp_path / "ex.png").exists()
