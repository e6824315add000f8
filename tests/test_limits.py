"""Size and range limits: ``--set`` values far outside a model's range are refused at once (exit
2, the parameter, its cap and where to raise it named, no traceback), and the engine refuses
beams of too many elements and models of too many bodies with a ModelError naming the limit."""

from __future__ import annotations

import argparse
import subprocess
import sys

import numpy as np
import pytest

import mbs
from mbs.base.parameters import at_most, between
from mbs.core import compiled
from mbs.flex import beam
from mbs.flex.beam import beam_fe
from mbs.models.rotor_column import parameters as rc
from mbs.models.wind_turbine import parameters as wt

BEAM = {"EA": 1e8, "EIy": 1e5, "EIz": 1e5, "GJ": 1e5, "rhoA": 10.0, "rhoJ": 0.1}


def run_cli(*args: str, cwd) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mbs", *args], capture_output=True, text=True,
                          timeout=120, cwd=cwd)


@pytest.mark.parametrize("args, named", [
    (["run", "wind_turbine", "--set", "tower_elements=1e6"],
     ["tower_elements", "≤ 200", "MAX_ELEMENTS"]),
    (["run", "wind_turbine", "--set", "blade_elements=201"],
     ["blade_elements", "≤ 200", "MAX_ELEMENTS"]),
    (["run", "wind_turbine", "--set", "blades=1e6"], ["blades", "MAX_BLADES = 12", "1000000"]),
    (["run", "wind_turbine", "--set", "blades=13"], ["blades", "MAX_BLADES = 12"]),
    (["run", "wind_turbine", "--set", "tau=1e300"], ["tau", "≤ 100", "MAX_TAU"]),
    (["analytic", "rotor_column", "--set", "tau=1e300"], ["tau", "> 0 and ≤ 100", "MAX_TAU"]),
    (["run", "rotor_column", "--set", "tau=1e300"], ["tau", "≤ 100", "MAX_TAU"]),
    (["run", "rotating_beam", "--set", "n_elements=1e6"], ["n_elements", "≤ 200", "RULES"]),
])
def test_cli_refuses_values_past_a_cap(tmp_path, args, named):
    out = ["--out", str(tmp_path / "out")] if args[0] == "run" else []
    p = run_cli(*args, *out, cwd=tmp_path)
    assert p.returncode == 2, p.stderr
    assert "Traceback" not in p.stderr and p.stdout == ""
    for text in named:
        assert text in p.stderr, (text, p.stderr)
    assert not (tmp_path / "out").exists()


def test_model_checks_apply_the_caps_without_the_cli():
    with pytest.raises(mbs.ModelError, match=r"tower_elements must be an integer ≥ 1 and ≤ 200"):
        wt.check_params({"tower_elements": wt.MAX_ELEMENTS + 1})
    with pytest.raises(mbs.ModelError, match=r"blades must be at most MAX_BLADES = 12"):
        wt.check_params({"blades": wt.MAX_BLADES + 1})
    assert wt.check_params({"blades": wt.MAX_BLADES, "tower_elements": wt.MAX_ELEMENTS})[
        "blades"] == 12
    with pytest.raises(mbs.ModelError, match=r"rotor_column: parameter tau must be ≤ 100"):
        rc.check_model_params({"tau": 101.0})
    with pytest.raises(ValueError, match=r"parameter 'tau' .* must be > 0 and <= 100"):
        rc.rotor_params(tau=1e300)
    assert rc.rotor_params(tau=rc.MAX_TAU).tau == rc.MAX_TAU


def test_bounds_of_a_range():
    b = between(1, 200)
    assert (b.text, b.ascii) == ("≥ 1 and ≤ 200", ">= 1 and <= 200")
    assert [b.holds(v) for v in (0.0, 1.0, 200.0, 200.5)] == [False, True, True, False]
    open_low = between(0.0, 100.0, above=True)
    assert open_low.text == "> 0 and ≤ 100"
    assert [open_low.holds(v) for v in (0.0, 1e-9, 100.0, 1e300)] == [False, True, True, False]
    assert at_most(5).text == "≤ 5" and at_most(5).holds(5.0) and not at_most(5).holds(5.1)
    with pytest.raises(ValueError, match="low = 3 must be smaller than high = 2"):
        between(3, 2)


def test_beam_fe_refuses_more_elements_than_its_limit():
    with pytest.raises(mbs.ModelError,
                       match=r"n_elements = 1001 exceeds the limit of 1000 elements .*"
                             r"max_elements=.*mbs\.flex\.beam\.MAX_ELEMENTS"):
        beam_fe(1.0, n_elements=beam.MAX_ELEMENTS + 1, **BEAM)
    with pytest.raises(mbs.ModelError, match=r"n_elements = 1000000 exceeds the limit of 10 "):
        beam_fe(1.0, n_elements=10**6, max_elements=10, **BEAM)
    assert beam_fe(1.0, n_elements=12, max_elements=12, **BEAM).n_elements == 12


def _chain(n: int) -> mbs.Model:
    m = mbs.Model("chain")
    parent = "world"
    for i in range(n):
        m.add_body(f"b{i}", mass=1.0, inertia=(0.1, 0.1, 0.1), parent=parent,
                   joint=mbs.Revolute(axis=(0.0, 0.0, 1.0)), at=(0.1, 0.0, 0.0))
        parent = f"b{i}"
    return m


def test_compile_refuses_more_bodies_than_its_limit(monkeypatch):
    m = _chain(6)
    with pytest.raises(mbs.ModelError,
                       match=r"model 'chain' has 6 bodies, more than the limit of 5 .*"
                             r"max_bodies=.*mbs\.core\.compiled\.MAX_BODIES"):
        compiled.compile_model(m, max_bodies=5)
    monkeypatch.setattr(compiled, "MAX_BODIES", 5)
    with pytest.raises(mbs.ModelError, match=r"has 6 bodies, more than the limit of 5"):
        m.compile()
    monkeypatch.setattr(compiled, "MAX_BODIES", 6)
    assert np.all(m.compile().arrays.parent[1:] == np.arange(5))


@pytest.mark.parametrize("grid", [["tau=1:2:1000000000"],
                                  ["tau=1:2:100000", "e=0.001:0.01:100000"]])
def test_a_grid_beyond_the_case_limit_is_refused_at_once(grid, tmp_path):
    """A billion-point range used to raise MemoryError, a 1e5 × 1e5 grid to hang."""
    argv = ["sweep", "rotor_column", "--out", str(tmp_path / "sweep")]
    for g in grid:
        argv += ["--grid", g]
    p = subprocess.run([sys.executable, "-m", "mbs", *argv], capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 2, p.stderr
    assert "Traceback" not in p.stderr and "MAX_CASES" in p.stderr
    assert not (tmp_path / "sweep").exists()


def test_the_python_sweep_refuses_a_grid_beyond_the_case_limit():
    from mbs.app.sweep import MAX_CASES, cases

    with pytest.raises(ValueError, match="MAX_CASES"):
        cases("rotor_column", {"tau": np.linspace(1.7, 2, 2000), "e": np.linspace(0, 0.02, 1000)})
    assert MAX_CASES == 1_000_000


def test_view_refuses_a_playback_speed_of_zero(tmp_path):
    """--speed 0 used to play at speed 1 (0 read as 'not given')."""
    from mbs.app.usage import UsageError
    from mbs.app.view import view_command

    with pytest.raises(UsageError, match="--speed must be > 0"):
        view_command(argparse.Namespace(path=str(tmp_path), html=None, scale=None, speed=0.0,
                                        model=None))
