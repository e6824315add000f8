"""Sweep throughput without changing results: cases that reuse the compiled model of the case
before give the figures of independent runs, and a sweep of 10 000 cases streams (its memory
does not grow with the number of cases)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import mbs.models.rotor_column as rc
from mbs.app.runner import run_scenario, simulation_settings
from mbs.app.sweep import CASES_FILE, TABLE_FILE, cases, parse_grid, run_sweep, sweep
from mbs.core.compiled import array_layout, recompile

GRID = ["tau=1.7:17:4", "e=0.002:0.02:3"]
T_END = 3.0
FIGURES = ("omega_final", "max_abs_q1", "max_abs_q2", "max_abs_q3",
           "max_rotor_relative_displacement")


def independent(params: dict, accuracy: str) -> dict:
    """The figures of one case built, compiled and simulated on its own (visuals and all)."""
    settings = simulation_settings(rc, "runup", sweep=accuracy == "sweep")
    _, result, figures = run_scenario(rc, "runup", params, T_END, settings=settings)
    assert result.status == 0
    return figures


@pytest.mark.parametrize("accuracy", ["sweep", "scenario"])
def test_sweep_with_reuse_gives_the_figures_of_independent_runs(accuracy):
    grid = parse_grid(GRID)
    records = sweep("rotor_column", grid, t_end=T_END, workers=0, progress=False,
                    accuracy=accuracy)
    assert len(records) == 12 and all(r["status"] == "ok" for r in records)
    for case, rec in zip(cases("rotor_column", grid, t_end=T_END), records, strict=True):
        ref = independent(case["params"], accuracy)
        for name in FIGURES:
            assert rec[name] == pytest.approx(ref[name], rel=1e-12, abs=0.0), (case, name)
        assert rec["captured"] == ref["captured"]


def test_the_sweep_accuracy_is_looser_than_the_scenario_and_within_its_target():
    """The sweep settings: Ω(t_end) within 1e-3 rad/s of the scenario's rtol 1e-8 run (whose
    own error is ~1e-7), with fewer steps."""
    sweep_rec = sweep("rotor_column", {"tau": [17.0], "e": [0.02]}, t_end=T_END, workers=0,
                      progress=False)[0]
    full = sweep("rotor_column", {"tau": [17.0], "e": [0.02]}, t_end=T_END, workers=0,
                 progress=False, accuracy="scenario")[0]
    assert abs(sweep_rec["omega_final"] - full["omega_final"]) < 1e-3
    assert sweep_rec["steps"] < full["steps"]
    assert sweep_rec["captured"] == full["captured"]


def test_recompile_shares_entry_points_only_for_the_same_layout():
    a = rc.build(tau=2.0).compile()
    a_kernels = a._kernels
    b = recompile(a, rc.build(tau=5.0, e=0.01, visuals=False))
    assert b._kernels is a_kernels and b.arrays.cf_coeff[0, 0] != a.arrays.cf_coeff[0, 0]
    # the array types do not depend on the sizes: one more body and coordinate share them
    model = rc.build(tau=5.0)
    rc.prepare(model, "earthquake", {"quake_start": 1.0})
    assert recompile(a, model)._kernels is a_kernels
    # a second spring-damper makes sd_k (2, 3) C- but not F-contiguous: another layout
    model = rc.build(tau=5.0)
    model.add_spring_damper("extra", "shaft_stator", "shaft_rotor", stiffness=(1.0, 0.0, 0.0))
    c = recompile(a, model)
    assert array_layout(c.arrays) != array_layout(a.arrays)
    # its own table of entry points (compile() made its initial check through one; numba may
    # still hand it the same compiled function when its own types of the arrays agree)
    assert c._kernels is not a_kernels


def test_an_unknown_sweep_setting_is_named(monkeypatch):
    monkeypatch.setitem(rc.SCENARIOS, "runup", {**rc.SCENARIOS["runup"], "sweep": {"rtl": 1}})
    with pytest.raises(ValueError, match=r"unknown sweep settings \['rtl'\]"):
        sweep("rotor_column", {"tau": [2.0]}, t_end=0.1, workers=0, progress=False)
    with pytest.raises(ValueError, match="Invalid accuracy 'fast'"):
        sweep("rotor_column", {"tau": [2.0]}, t_end=0.1, workers=0, accuracy="fast")


# ------------------------------------------------------------------------------------------
# 10 000 cases in bounded memory


@pytest.mark.parametrize("workers", [0, 2])
def test_ten_thousand_cases_stream_in_bounded_memory(workers, tmp_path, capfd):
    """10 000 cases of 10 ms: the resident memory of the sweep's process, sampled as records
    arrive, grows by less than 3 MB from the 2 000th to the last case (it grows by ~0.8 MB:
    the ids and where their records are; keeping the records too takes ~6 MB)."""
    psutil = pytest.importorskip("psutil")
    proc = psutil.Process()
    grid = {"tau": np.linspace(1.7, 17.0, 100), "e": np.linspace(0.002, 0.02, 100)}
    rss: list[int] = []

    def on_record(rec: dict) -> None:
        if len(rss) < 1 or on_record.n % 500 == 0:
            rss.append(proc.memory_info().rss)
        on_record.n += 1

    on_record.n = 0
    report = run_sweep("rotor_column", grid, t_end=0.01, workers=workers, out=tmp_path,
                       progress=True, on_record=on_record)
    assert report.n_cases == 10_000 and report.n_ok == 10_000 and not report.failures
    assert "10000/10000 cases done" in capfd.readouterr().err
    growth = max(rss) - rss[4]  # from the 2 000th record on
    assert growth < 3 * 2**20, f"memory grew by {growth / 2**20:.1f} MB"
    with open(tmp_path / CASES_FILE, encoding="utf-8") as f:
        ids = {json.loads(line)["id"] for line in f}
    assert len(ids) == 10_000
    with open(tmp_path / TABLE_FILE, encoding="utf-8") as f:
        assert sum(1 for _ in f) == 10_001
    first = next(report.records())
    assert first["tau"] == 1.7 and first["e"] == 0.002 and first["status"] == "ok"


@pytest.mark.parametrize("accuracy", ["sweep", "scenario"])
def test_a_batch_integrated_together_gives_the_records_of_single_cases(accuracy):
    """``run_cases`` integrates a worker's batch in one ``simulate_many`` call: each record
    equals the one ``run_case`` gives the case on its own (but its wall time), a case that
    raises is an error record beside them, and a scenario of another end time or settings
    runs apart."""
    from mbs.app.sweep import run_case, run_cases

    batch = [("rotor_column", "runup", {"tau": 3.0, "e": 0.01}, T_END),
             ("rotor_column", "runup", {"tau": 9.0}, T_END),
             ("rotor_column", "runup", {"no_such": 1.0}, T_END),  # an unknown parameter: an error
             ("rotor_column", "runup", {"tau": 5.0}, 2.0),  # another end time
             ("rotor_column", "earthquake", {"tau": 5.0}, T_END)]
    together = run_cases(batch, accuracy=accuracy)
    for case, rec in zip(batch, together, strict=True):
        alone = run_case(*case, accuracy=accuracy)
        rec.pop("wall_time"), alone.pop("wall_time")  # each record has its own time of run
        assert rec == alone, case
    assert [r["status"] for r in together] == ["ok", "ok", "error", "ok", "ok"]


def test_no_plot_writes_the_table_only(tmp_path):
    """``plot=False`` (``mbs sweep --no-plot``): the cases file and the table, no map."""
    from mbs.app.sweep import PLOT_FILE

    sweep("rotor_column", {"tau": [2.0, 4.0]}, t_end=0.5, workers=0, out=tmp_path,
          progress=False, plot=False)
    assert (tmp_path / CASES_FILE).exists() and (tmp_path / TABLE_FILE).exists()
    assert not (tmp_path / PLOT_FILE).exists()
