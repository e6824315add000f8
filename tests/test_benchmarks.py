"""The benchmark code runs on tiny cases (short end times, a 2-link chain); peers are skipped
when absent. Benchmarks are not timed tests: only that they run and that their checks hold.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

# the benchmarks package lives beside the installed ones, at the project root
ROOT = str(Path(__file__).resolve().parents[1])
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

from benchmarks import bench_chain, bench_peers, bench_rotor_column, bench_startup  # noqa: E402
from benchmarks.__main__ import targets, turbine  # noqa: E402
from benchmarks.common import loosest, peer, skipped, table  # noqa: E402

HAVE_EXUDYN = importlib.util.find_spec("exudyn") is not None
HAVE_PIN = importlib.util.find_spec("pinocchio") is not None
T = 1.0  # s: a short run-up


@pytest.fixture(scope="module")
def rotor():
    return bench_rotor_column.run(quick=True, t_end=T, repeat=1)


def test_loosest_takes_the_first_setting_within_the_accuracy():
    assert loosest(lambda s: s, lambda o: o, [1e-1, 1e-2, 1e-3], 5e-2)[0] == 1e-2
    with pytest.raises(RuntimeError, match="no setting of the ladder"):
        loosest(lambda s: s, lambda o: o, [1e-1], 1e-3)


def test_peer_missing_is_a_skip_line():
    assert peer("no_such_module_for_mbs") is None
    assert "pip install pin" in skipped("pinocchio")
    assert table([{"a": 1.0}], ["a", "b"]).splitlines()[-1] == "| 1 |  |"


def test_rotor_column_rows_reach_the_accuracy(rotor):
    rows = {r["integrator"]: r for r in rotor["rows"]}
    assert set(rows) == {"mbs dopri5 (numba)", "mbs dop853 (numba)",
                         "mbs dop853, specialised (numba)",
                         "mbs generalized-α (numba)", "scipy LSODA on numpy Eq. 3",
                         "scipy DOP853 on numpy Eq. 3"}
    for r in rows.values():
        assert r["ΔΩ error [rad/s]"] < bench_rotor_column.ACCURACY
        assert r["steps"] > 0 and r["rhs evals"] >= r["steps"]
    assert rows["scipy LSODA on numpy Eq. 3"]["speed-up vs LSODA"] == 1.0
    # the engine's run-up is the hand-coded Eq. 3 at a tight tolerance
    assert rotor["agreement"]["omega"] < 1e-8
    assert rotor["agreement"]["q123_relative"] < 1e-6


@pytest.mark.skipif(not HAVE_EXUDYN, reason="exudyn is not installed")
def test_exudyn_rotor_runs_and_agrees_with_eq3(rotor):
    out = bench_peers.run(rotor["reference_state"], quick=True, t_end=T, repeat=1)
    labels = [r["integrator"] for r in out["rows"]]
    assert "Exudyn DOPRI5, python drive" in labels
    assert "Exudyn generalized-α, symbolic drive" in labels
    for r in out["rows"]:
        assert r["ΔΩ error [rad/s]"] < bench_rotor_column.ACCURACY
    python = next(r for r in out["rows"] if r["integrator"] == "Exudyn DOPRI5, python drive")
    assert python["rhs evals"] > python["steps"]
    assert out["agreement"]["omega"] < 1e-5


def test_specialised_rows_run_the_same_steps_as_the_hand_coded_eq3():
    from benchmarks import bench_specialise

    out = bench_specialise.run(quick=True, t_end=T, repeat=1)
    assert [r["right-hand side"] for r in out["rows"]] == [
        bench_specialise.HAND, bench_specialise.GENERIC, bench_specialise.SPECIALISED] * 2
    for k in (0, 3):  # per tolerance: the same steps and evaluations, the same answer
        rows = out["rows"][k:k + 3]
        assert len({(r["steps"], r["rhs evals"]) for r in rows}) == 1
        assert all(r["ΔΩ error [rad/s]"] < bench_rotor_column.ACCURACY for r in rows)
    assert set(out["ratios"]) == {out["rows"][0]["setting"], out["rows"][3]["setting"]}


def test_peers_skip_cleanly_when_absent(monkeypatch):
    monkeypatch.setattr(bench_peers, "peer", lambda name: None)
    assert bench_peers.run(np.zeros(8), quick=True, t_end=T)["skipped"].startswith("Exudyn")
    monkeypatch.setattr(bench_chain, "peer", lambda name: None)
    out = bench_chain.run((2,), quick=True, repeat=1, budget=1e-3)
    assert out["skipped"].startswith("Pinocchio")
    assert out["rows"][0]["mbs dense [µs/call]"] > 0
    assert out["rows"][0]["mbs ABA [µs/call]"] > 0


@pytest.mark.skipif(not HAVE_PIN, reason="pinocchio is not installed")
@pytest.mark.parametrize("n", [2, 5])
def test_chain_accelerations_agree_with_pinocchio(n):
    assert bench_chain.compare(n, seed=n) < bench_chain.AGREEMENT


@pytest.mark.skipif(not HAVE_PIN, reason="pinocchio is not installed")
def test_chain_benchmark_runs():
    out = bench_chain.run((2, 4), quick=True, repeat=1, budget=1e-3)
    assert [r["N"] for r in out["rows"]] == [2, 4]
    assert out["rows"][1]["ABA growth"].startswith("N^")
    assert out["rows"][0]["q̈ rel. difference"] < bench_chain.AGREEMENT


def test_startup_runs_with_a_warm_cache():
    out = bench_startup.run(quick=True, cold=False, t_end=0.1, repeat=1)
    assert 0 < out["import"] < out["job_total"]
    assert "jit_cold" not in out
    assert any("whole job" in r["start-up"] for r in bench_startup.rows(out))


def test_turbine_runs_or_skips():
    out = turbine(quick=True, t_end=0.1, repeat=1)
    if "skipped" in out:
        assert "wind_turbine" in out["skipped"]
        return
    assert [r["integrator"] for r in out["rows"]] == ["mbs dopri5 (explicit)",
                                                      "mbs dop853 (explicit)",
                                                      "mbs generalized-α (implicit)"]
    assert all(r["× real time"] > 0 for r in out["rows"])


def test_targets_state_reached_or_not(rotor):
    rows = [dict(r) for r in rotor["rows"]]
    for r in rows:
        r["µs per eval"] = r["wall [s]"] / r["rhs evals"] * 1e6
    chain = {"rows": [{"N": 16, "mbs dense [µs/call]": 4.0, "mbs ABA [µs/call]": 1.6,
                       "Pinocchio aba [µs/call]": 2.0, "dense / Pinocchio": 2.0,
                       "ABA / Pinocchio": 0.8}]}
    startup = {"job_total": 1.0, "import": 0.5, "jit_warm": 0.3}
    lines = targets(rows, {"skipped": skipped("exudyn")}, {"skipped": "no turbine"}, chain,
                    startup)
    assert len(lines) == 5
    assert "not measured" in lines[1] and "**reached**" in lines[2]
    assert all("reached" in line or "not measured" in line for line in lines)
