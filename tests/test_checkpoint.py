"""The periodic checkpoint of ``mbs run``: a run killed with ``kill -9`` leaves the samples of
its last checkpoint in ``DIR/result.partial.npz``, a result that ``Result.load`` and ``mbs view``
read; a finished run leaves none, and a new run into the same directory starts clean.

The hook behind it, ``simulate(..., on_samples=...)``, is checked in process: the samples it
hands out are those of the finished run."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import mbs
from mbs.app.registry import resolve_parameters
from mbs.app.runner import PARTIAL_FILE, Checkpoint, run_directory_problem, run_scenario
from mbs.models import rotor_column
from mbs.solve.result import Result

#: Hang check [s]: a checkpoint that has not appeared by then is a failure (the first run of
#: a changed kernel compiles it, which takes minutes on a loaded machine); nothing is timed.
HANG = 900.0


def run_cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mbs", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=HANG)


def _wait_for(path: Path, p: subprocess.Popen) -> None:
    """Poll until ``path`` exists (the process must still be running); a hang guard, not a
    timing: after :data:`HANG` seconds the test gives up rather than wait forever."""
    deadline = time.monotonic() + HANG
    while not path.is_file():
        assert p.poll() is None, p.stderr.read()
        if time.monotonic() > deadline:
            p.kill()
            pytest.fail(f"hung: no {path.name} after {HANG} s")
        time.sleep(0.2)


def test_a_killed_run_leaves_a_checkpoint_that_loads_and_views(tmp_path):
    out = tmp_path / "run"
    p = subprocess.Popen([sys.executable, "-m", "mbs", "run", "rotor_column", "--t-end", "2000",
                          "--checkpoint", "0.5", "--no-progress", "--out", str(out),
                          "--rtol", "1e-8", "--atol", "1e-10"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                         cwd=tmp_path)
    try:
        _wait_for(out / PARTIAL_FILE, p)
    finally:
        p.kill()  # SIGKILL: nothing of the run's own clean-up runs
        p.wait(timeout=60)
    assert p.returncode == -9
    assert sorted(f.name for f in out.iterdir()) == [PARTIAL_FILE]  # no temporary files
    part = Result.load(out / PARTIAL_FILE)
    assert part.status == 1 and part.meta["partial"] is True
    assert part.message.startswith("Partial result: the run was at t = ")
    assert part.meta["model"] == "rotor_column" and part.meta["scenario"] == "runup"
    n = part.t.size
    assert n >= 2 and part.t[-1] > 0.0
    assert np.all(np.isfinite(part.q)) and np.all(np.isfinite(part.qd))
    # The same case run afresh to the checkpoint's last sample: the same output grid and,
    # to the integrator's tolerance, the same motion.
    _, fresh, _ = run_scenario(rotor_column, "runup", part.meta["params"], t_end=part.t[-1],
                               rtol=1e-8, atol=1e-10)
    assert fresh.success and fresh.t.size == n
    np.testing.assert_allclose(part.t, fresh.t, rtol=0, atol=1e-9)
    scale = np.abs(fresh.q).max(axis=0) + 1e-12
    assert np.all(np.abs(part.q - fresh.q).max(axis=0) <= 1e-6 * scale)
    # mbs view reads the run directory (the checkpoint) and the file itself.
    view = run_cli("view", str(out), "--out", "page.html", cwd=tmp_path)
    assert view.returncode == 0, view.stderr
    assert (tmp_path / "page.html").stat().st_size > 0
    assert "did not finish" in view.stderr and "Partial result" in view.stderr
    view = run_cli("view", str(out / PARTIAL_FILE), "--html", "file.html", cwd=tmp_path)
    assert view.returncode == 0, view.stderr
    # A new run into the same directory replaces the partial result and says so.
    again = run_cli("run", "rotor_column", "--t-end", "0.5", "--no-plots", "--no-viewer",
                    "--out", str(out), cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    assert "replacing the partial result of an earlier run" in again.stderr
    assert sorted(f.name for f in out.iterdir()) == ["result.npz", "summary.json"]
    assert Result.load(out / "result.npz").success


def test_a_directory_holding_only_a_checkpoint_is_a_run_directory(tmp_path):
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / PARTIAL_FILE).write_bytes(b"")
    assert run_directory_problem(tmp_path / "run") is None
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "notes.txt").write_text("mine")
    assert run_directory_problem(tmp_path / "other") is not None


def _runup_model():
    """The compiled rotor on the column of the run-up scenario."""
    params = resolve_parameters(rotor_column, {}, "runup")
    model = rotor_column.build(**params)
    rotor_column.prepare(model, "runup", params)
    return model.compile()


def test_on_samples_hands_out_the_samples_of_the_run():
    cm = _runup_model()
    seen = []

    def hook(t, samples):
        seen.append((t, samples() if len(seen) % 7 == 3 else None))

    full = mbs.simulate(cm, 2.0, dt_out=0.005, on_samples=hook)
    assert full.success and len(seen) >= 2
    times = [t for t, _ in seen]
    assert times == sorted(times) and times[-1] == full.t[-1]
    partials = [r for _, r in seen if r is not None]
    assert partials
    for part in partials:
        n = part.t.size
        assert part.status == 1 and part.meta["partial"] and "Partial result" in part.message
        assert part.coord_names == full.coord_names
        for name in ("t", "q", "qd", "qdd", "reactions"):
            np.testing.assert_array_equal(getattr(part, name), getattr(full, name)[:n])
    # The hook changes no step: the run without it is the same.
    plain = mbs.simulate(cm, 2.0, dt_out=0.005)
    np.testing.assert_array_equal(plain.q, full.q)
    assert plain.nsteps == full.nsteps


def test_on_samples_must_be_a_function():
    cm = _runup_model()
    with pytest.raises(mbs.ModelError, match="on_samples must be a function"):
        mbs.simulate(cm, 0.1, on_samples=3)


def test_a_run_shorter_than_the_interval_writes_no_checkpoint(tmp_path):
    path = tmp_path / "run" / PARTIAL_FILE
    checkpoint = Checkpoint(path, 1e6)
    _, result, _ = run_scenario(rotor_column, "runup", {}, t_end=1.0, checkpoint=checkpoint)
    assert result.success and checkpoint.saves == 0 and not path.exists()


def test_a_checkpoint_of_an_earlier_run_is_removed_when_a_run_starts(tmp_path, capsys):
    path = tmp_path / PARTIAL_FILE
    t = np.linspace(0.0, 1.0, 3)
    Result(t=t, q=np.zeros((3, 1)), qd=np.zeros((3, 1)), qdd=np.zeros((3, 1)),
           coord_names=["x"], velocity_names=["x"], reactions=np.zeros((3, 0)),
           reaction_names=[]).save(path)
    checkpoint = Checkpoint(path, 0.0)
    assert not checkpoint.active
    checkpoint.start({"model": "m"})
    assert not path.exists()
    assert "replacing the partial result" in capsys.readouterr().err


@pytest.mark.parametrize("value", ["-1", "nan", "inf"])
def test_cli_refuses_a_bad_checkpoint_interval(tmp_path, value):
    p = run_cli("run", "rotor_column", "--checkpoint", value, "--out", str(tmp_path / "r"),
                cwd=tmp_path)
    assert p.returncode == 2 and "--checkpoint" in p.stderr, p.stderr
    assert not (tmp_path / "r").exists()
