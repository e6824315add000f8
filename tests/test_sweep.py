"""Parameter sweeps: grid parsing, case ids, the process pool against a dask LocalCluster,
resuming an interrupted sweep, failing cases, and the ``sweep`` command."""

from __future__ import annotations

import argparse
import csv
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from mbs.app.cli import UsageError
from mbs.app.sweep import (
    CASES_FILE,
    PLOT_FILE,
    TABLE_FILE,
    add_sweep_parser,
    case_id,
    cases,
    cmd_sweep,
    parse_grid,
    run_case,
    run_scenario,
    sweep,
)

# The 64 run-ups: drive level tau × eccentricity e, 3 s each (short, to keep the suite fast).
GRID_ITEMS = ["tau=1.7:17:8", "e=0.002:0.02:8"]
T_END = 3.0


def read_table(path: Path) -> list[dict]:
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def read_log(path: Path) -> list[dict]:
    out = []
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            out.append(json.loads(line))
        except json.JSONDecodeError:
            pass
    return out


def assert_same_table(rows_a: list[dict], rows_b: list[dict]) -> None:
    """Same columns, same rows in the same order, the same values (floats to round-off);
    the wall time differs from run to run and is left out."""
    assert len(rows_a) == len(rows_b)
    assert list(rows_a[0]) == list(rows_b[0])
    for ra, rb in zip(rows_a, rows_b, strict=True):
        for col in ra:
            if col == "wall_time":
                continue
            a, b = ra[col], rb[col]
            try:
                fa, fb = float(a), float(b)
            except ValueError:
                assert a == b, (col, ra["case"])
            else:
                assert np.isclose(fa, fb, rtol=1e-12, atol=0.0), (col, ra["case"], a, b)


@pytest.fixture(scope="module")
def grid():
    return parse_grid(GRID_ITEMS)


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(host="127.0.0.1", processes=True, n_workers=2,
                                       threads_per_worker=1, dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


@pytest.fixture(scope="module")
def pool_run(grid, tmp_path_factory):
    """The 64-case sweep through the local process pool (2 workers)."""
    out = tmp_path_factory.mktemp("pool")
    records = sweep("rotor_column", grid, t_end=T_END, workers=2, out=out, progress=True)
    return records, out


# ------------------------------------------------------------------------------------------
# grid and cases


def test_parse_grid_ranges_and_lists():
    g = parse_grid(["tau=1.7:17:8", "e=0.002,0.01,0.02", "b1 = 5e3:5e3:1", "omega0=on,off"])
    assert list(g) == ["tau", "e", "b1", "omega0"]
    np.testing.assert_array_equal(g["tau"], np.linspace(1.7, 17.0, 8))
    np.testing.assert_array_equal(g["e"], [0.002, 0.01, 0.02])
    np.testing.assert_array_equal(g["b1"], [5e3])
    np.testing.assert_array_equal(g["omega0"], [1.0, 0.0])
    assert list(parse_grid(["record=a.at2,b.at2"])["record"]) == ["a.at2", "b.at2"]


@pytest.mark.parametrize("item, words", [
    ("tau", "KEY=START:STOP:N"),
    ("=1,2", "name is empty"),
    ("tau=1:2", "START:STOP:N"),
    ("tau=1:x:3", "START and STOP must be numbers"),
    ("tau=1:2:2.5", "N must be a whole number"),
    ("tau=1:2:0", "N must be ≥ 1"),
    ("tau=1:inf:3", "finite"),
    ("tau=1,,2", "empty value"),
    ("tau=1,abc", "mixes numbers and text"),
    ("tau=1,2,1", "more than once"),
    ("tau=2:2:3", "more than once"),
])
def test_parse_grid_errors_name_the_item(item, words):
    with pytest.raises(ValueError) as err:
        parse_grid([item])
    assert repr(item) in str(err.value) and words in str(err.value)
    with pytest.raises(ValueError, match="already in the grid"):
        parse_grid(["tau=1,2", "tau=3"])


def test_cases_full_factorial_stable_ids(grid):
    cs = cases("rotor_column", grid, t_end=T_END)
    assert len(cs) == 64
    assert [c["index"] for c in cs] == list(range(64))
    # last key fastest
    assert cs[0]["params"] == {"tau": 1.7, "e": 0.002}
    assert cs[1]["params"] == {"tau": 1.7, "e": float(grid["e"][1])}
    assert cs[8]["params"]["tau"] == float(grid["tau"][1])
    assert cs[0]["scenario"] == "runup" and cs[0]["t_end"] == T_END
    assert len({c["id"] for c in cs}) == 64
    # the same case gives the same id, whatever the grid around it and however t_end is given
    again = cases("rotor_column", {"e": [grid["e"][1]], "tau": [1.7]}, "runup", 3)
    assert again[0]["id"] == cs[1]["id"]
    # a different end time, scenario or default-overriding parameter is a different case
    assert cases("rotor_column", {"tau": [1.7], "e": [0.002]}, t_end=4.0)[0]["id"] != cs[0]["id"]
    assert cases("rotor_column", {"tau": [1.7]}, "captured", T_END)[0]["id"] != \
        cases("rotor_column", {"tau": [1.7]}, "runup", T_END)[0]["id"]
    # the id hashes the resolved parameters: "captured" sets e = 0.02 over the default
    import mbs.models.rotor_column as rc
    from mbs.app.registry import resolve_parameters

    cap = cases("rotor_column", {"tau": [1.7]}, "captured", T_END)[0]
    resolved = resolve_parameters(rc, {"tau": 1.7}, "captured")
    assert resolved["e"] == 0.02
    assert cap["id"] == case_id("models.rotor_column", "captured", resolved, T_END)
    assert cap["id"] != case_id("models.rotor_column", "captured", {**resolved, "e": 0.002},
                                T_END)
    with pytest.raises(ValueError, match="Invalid grid parameter 'tua'"):
        cases("rotor_column", {"tua": [1.0]})
    with pytest.raises(KeyError, match="Invalid scenario"):
        cases("rotor_column", {"tau": [1.0]}, "nope")
    with pytest.raises(ValueError, match="t_end must be > 0"):
        cases("rotor_column", {"tau": [1.0]}, t_end=0.0)


def test_run_case_record_matches_run_scenario():
    import mbs.models.rotor_column as rc

    params = {"tau": 5.0, "e": 0.01}
    rec = run_case("rotor_column", None, params, t_end=1.0)
    _, result, figures = run_scenario(rc, "runup", params, t_end=1.0)
    assert rec["status"] == "ok" and rec["scenario"] == "runup" and rec["t_end"] == 1.0
    assert rec["tau"] == 5.0 and rec["e"] == 0.01
    assert rec["steps"] == result.nsteps > 0 and "wall_time" in rec
    assert result.t[-1] == pytest.approx(1.0) and result.meta["params"]["tau"] == 5.0
    for k, v in figures.items():
        assert rec[k] == v
    assert rec["id"] == cases("rotor_column", {"tau": [5.0], "e": [0.01]}, t_end=1.0)[0]["id"]


# ------------------------------------------------------------------------------------------
# the 64 run-ups: process pool and dask cluster


def test_pool_sweep_64_runups(pool_run):
    records, out = pool_run
    assert len(records) == 64
    assert all(r["status"] == "ok" for r in records), [r["message"] for r in records]
    log = read_log(out / CASES_FILE)
    assert len(log) == 64 and len({r["id"] for r in log}) == 64
    rows = read_table(out / TABLE_FILE)
    assert [int(r["case"]) for r in rows] == list(range(64))
    assert list(rows[0])[:8] == ["case", "id", "tau", "e", "status", "message", "wall_time",
                                 "steps"]
    assert {"omega_final", "captured", "max_abs_q1"} <= set(rows[0])
    assert (out / PLOT_FILE).stat().st_size > 0
    # physics: after 3 s from rest, a stronger drive turns the rotor faster (Ω grows with tau
    # for every e), and a larger eccentricity shakes the column more (|q1| grows with e)
    om = np.array([r["omega_final"] for r in records]).reshape(8, 8)
    q1 = np.array([r["max_abs_q1"] for r in records]).reshape(8, 8)
    assert np.all(np.diff(om, axis=0) > 0)
    assert np.all(np.diff(q1, axis=1) > 0)


def test_cluster_sweep_identical_to_pool(pool_run, grid, client, tmp_path, capfd):
    _, pool_out = pool_run
    records = sweep("rotor_column", grid, t_end=T_END, scheduler=client, out=tmp_path)
    assert len(records) == 64 and all(r["status"] == "ok" for r in records)
    assert "64/64 cases done" in capfd.readouterr().err
    assert_same_table(read_table(pool_out / TABLE_FILE), read_table(tmp_path / TABLE_FILE))


# ------------------------------------------------------------------------------------------
# resume


def test_resume_after_partial_sweep(pool_run, grid, tmp_path, capfd):
    """A sweep that stopped after the first three tau values (24 cases, run here in-process)
    is completed by the pool: only the 40 missing cases run, and the table is the full one."""
    _, pool_out = pool_run
    part = {"tau": grid["tau"][:3], "e": grid["e"]}
    first = sweep("rotor_column", part, t_end=T_END, workers=0, out=tmp_path, progress=False)
    assert len(first) == 24 and all(r["status"] == "ok" for r in first)
    done_ids = [r["id"] for r in read_log(tmp_path / CASES_FILE)]
    assert len(done_ids) == 24
    records = sweep("rotor_column", grid, t_end=T_END, workers=2, out=tmp_path)
    err = capfd.readouterr().err
    assert "resuming, 24 of 64 cases" in err and "64/64 cases done" in err
    log = read_log(tmp_path / CASES_FILE)
    assert len(log) == 64 and len({r["id"] for r in log}) == 64
    assert [r["id"] for r in log[:24]] == done_ids
    assert not {r["id"] for r in log[24:]} & set(done_ids)
    assert len(records) == 64
    assert_same_table(read_table(pool_out / TABLE_FILE), read_table(tmp_path / TABLE_FILE))
    # a third run has nothing to do: no case runs again (a rerun would log a new line), the
    # stored records come back as they are, field for field
    before = (tmp_path / CASES_FILE).read_bytes()
    third = sweep("rotor_column", grid, t_end=T_END, workers=2, out=tmp_path)
    assert "resuming, 64 of 64 cases" in capfd.readouterr().err
    assert (tmp_path / CASES_FILE).read_bytes() == before
    stored = {r["id"]: r for r in read_log(tmp_path / CASES_FILE)}
    assert {r["id"]: r for r in third} == stored


def test_resume_after_kill(pool_run, grid, tmp_path):
    """Kill a running sweep, leave a half-written line, resume. A batch of the sweep's cases
    takes milliseconds, faster than the kill can aim: in the killed process (in-process cases,
    batches of two) each batch waits 0.2 s before it runs, so the kill lands part-way."""
    records_full, _ = pool_run
    by_id = {r["id"]: r for r in records_full}
    sub = {"tau": grid["tau"][::2], "e": grid["e"][::2]}  # 16 cases, all in the 64-case grid
    script = textwrap.dedent(f"""
        import time
        import mbs.app.sweep as s
        run_cases = s.run_cases
        def slow_run_cases(*args):
            time.sleep(0.2)
            return run_cases(*args)
        s.run_cases = slow_run_cases
        if __name__ == "__main__":
            grid = {{"tau": {sub["tau"].tolist()!r}, "e": {sub["e"].tolist()!r}}}
            s.sweep("rotor_column", grid, t_end={T_END}, workers=0, out={str(tmp_path)!r},
                    progress=False)
    """)
    (tmp_path / "run.py").write_text(script)
    proc = subprocess.Popen([sys.executable, str(tmp_path / "run.py")], start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    log_path = tmp_path / CASES_FILE
    try:
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline and proc.poll() is None:
            if log_path.exists() and len(read_log(log_path)) >= 3:
                break
            time.sleep(0.05)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    n_before = len(read_log(log_path))
    assert 3 <= n_before < 16, "the sweep was not stopped part-way"
    with open(log_path, "a", encoding="utf-8") as f:
        f.write('{"id": "0123456789abcdef", "status": "o')  # cut short by the kill
    records = sweep("rotor_column", sub, t_end=T_END, workers=2, out=tmp_path, progress=False)
    log = read_log(log_path)
    assert len(log) == 16 and len({r["id"] for r in log}) == 16
    assert len(records) == 16 and all(r["status"] == "ok" for r in records)
    for r in records:
        ref = by_id[r["id"]]
        assert r["tau"] == ref["tau"] and r["e"] == ref["e"]
        assert r["omega_final"] == pytest.approx(ref["omega_final"], rel=1e-12)
        assert r["max_abs_q1"] == pytest.approx(ref["max_abs_q1"], rel=1e-12)
    assert len(read_table(tmp_path / TABLE_FILE)) == 16


# ------------------------------------------------------------------------------------------
# failing cases


@pytest.mark.parametrize("where", ["pool", "client", "address"])
def test_failing_case_recorded_others_complete(where, request, tmp_path):
    if where == "pool":
        kw = {"workers": 2}
    else:
        client = request.getfixturevalue("client")
        kw = {"scheduler": client if where == "client" else client.scheduler.address}
    grid = {"m1": [12000.0, -1.0], "tau": [1.7, 17.0]}
    records = sweep("rotor_column", grid, t_end=1.0, out=tmp_path, progress=False, **kw)
    assert [r["status"] for r in records] == ["ok", "ok", "error", "error"]
    for r in records[2:]:
        assert "ModelError" in r["message"] and "m1 must be > 0" in r["message"]
        assert "omega_final" not in r
    assert all(r["omega_final"] > 0 for r in records[:2])
    rows = read_table(tmp_path / TABLE_FILE)
    assert [row["status"] for row in rows] == ["ok", "ok", "error", "error"]
    assert rows[2]["omega_final"] == "" and rows[2]["m1"] == "-1.0"
    # the errors are stored: a re-run does not retry a case that raised
    assert len(read_log(tmp_path / CASES_FILE)) == 4
    sweep("rotor_column", grid, t_end=1.0, out=tmp_path, progress=False, workers=0)
    assert len(read_log(tmp_path / CASES_FILE)) == 4


CRASHY = """
import os

from mbs.models import rotor_column as _rc
from mbs.models.rotor_column import PARAMETERS, SCENARIOS, summary  # noqa: F401


def build(**params):
    \"\"\"rotor_column, except that a negative tau ends the worker process at once.\"\"\"
    if params["tau"] < 0:
        with open(os.environ["CRASHY_LOG"], "a") as f:
            f.write("crash\\n")
        os._exit(3)
    return _rc.build(**params)
"""


def test_worker_crash_not_stored_and_retried(tmp_path, monkeypatch):
    """A case that kills its worker process is reported but not stored, so a re-run retries
    it; the cases that finished before are kept."""
    pkg = tmp_path / "crashpkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "crashy.py").write_text(CRASHY)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setenv("CRASHY_LOG", str(tmp_path / "crashes.txt"))
    out = tmp_path / "out"
    grid = {"tau": [1.7, 5.0, -1.0]}
    for run in (1, 2):
        records = sweep("crashpkg.crashy", grid, t_end=0.5, workers=1, out=out, progress=False)
        assert [r["status"] for r in records] == ["ok", "ok", "error"]
        assert "the worker did not return a result: BrokenProcessPool" in records[2]["message"]
        assert [r["tau"] for r in read_log(out / CASES_FILE)] == [1.7, 5.0]
        assert (tmp_path / "crashes.txt").read_text().count("crash") == run
    assert [r["status"] for r in read_table(out / TABLE_FILE)] == ["ok", "ok", "error"]


# ------------------------------------------------------------------------------------------
# command line


def parse_cli(argv: list[str]):
    p = argparse.ArgumentParser(prog="mbs")
    add_sweep_parser(p.add_subparsers(dest="command", required=True))
    return p.parse_args(["sweep", *argv])


def test_cli_sweep_in_process(tmp_path, capsys):
    out = tmp_path / "s"
    args = parse_cli(["rotor_column", "--grid", "tau=2,8,16", "--t-end", "1", "--workers", "0",
                      "--out", str(out), "--figure", "max_abs_q1", "--no-progress"])
    assert cmd_sweep(args) == 0
    text = capsys.readouterr().out
    assert "rotor_column/runup: 3 cases, 3 ok" in text
    assert {CASES_FILE, TABLE_FILE, PLOT_FILE} <= {p.name for p in out.iterdir()}
    rows = read_table(out / TABLE_FILE)
    assert [float(r["tau"]) for r in rows] == [2.0, 8.0, 16.0]
    # a failing case makes the exit code 1
    args = parse_cli(["rotor_column", "--grid", "m2=1600,0", "--t-end", "0.5", "--workers",
                      "0", "--out", str(tmp_path / "f"), "--no-progress"])
    assert cmd_sweep(args) == 1
    assert "error: m2=0.0: ModelError" in capsys.readouterr().out
    # every case failing: the table is written, there is nothing to map
    out = tmp_path / "all"
    args = parse_cli(["rotor_column", "--grid", "m2=-1,0", "--t-end", "0.5", "--workers", "0",
                      "--out", str(out), "--no-progress"])
    assert cmd_sweep(args) == 1
    assert "2 cases, 0 ok" in capsys.readouterr().out
    assert [r["status"] for r in read_table(out / TABLE_FILE)] == ["error", "error"]
    assert not (out / PLOT_FILE).exists()


@pytest.mark.parametrize("argv, words", [
    (["nomodel", "--grid", "tau=1,2"], "unknown model 'nomodel'"),
    (["rotor_column", "--grid", "tau=1,2", "--scenario", "x"], "unknown scenario 'x'"),
    (["rotor_column", "--grid", "tau=1:2"], "'tau=1:2'"),
    (["rotor_column", "--grid", "tua=1,2"], "Invalid grid parameter 'tua'"),
    (["rotor_column", "--grid", "tau=1,2", "--t-end", "-1"], "--t-end must be > 0"),
    (["rotor_column", "--grid", "tau=1,2", "--workers", "-2"], "--workers must be ≥ 0"),
    (["rotor_column", "--grid", "tau=1,2", "--figure", "tau"], "is a grid key"),
])
def test_cli_usage_errors(argv, words):
    with pytest.raises(UsageError) as err:
        cmd_sweep(parse_cli(argv))
    assert words in str(err.value)


def test_cli_unknown_figure_after_table(tmp_path):
    args = parse_cli(["rotor_column", "--grid", "tau=2", "--t-end", "0.5", "--workers", "0",
                      "--out", str(tmp_path), "--figure", "nope", "--no-progress"])
    with pytest.raises(UsageError, match="Invalid figure 'nope'. Valid figures: "):
        cmd_sweep(args)
    assert len(read_table(tmp_path / TABLE_FILE)) == 1
