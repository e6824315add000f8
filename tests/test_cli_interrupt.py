"""Ctrl-C at any phase of ``mbs``: exit code 130, one line, no traceback; an interrupted run
writes its result and summary (status 1) and skips the long post-processing."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import pytest

#: Hang check [s]: an interrupted command that has not ended by then is a failure.
HANG = 60.0
#: Runs ``mbs`` with Ctrl-C handled as at a terminal (a child inherits an ignored SIGINT from a
#: background job) and says on stderr when the simulation starts.
WRAPPER = """
import signal, sys
signal.signal(signal.SIGINT, signal.default_int_handler)
import mbs.solve.simulate as engine
_simulate = engine.simulate
def simulate(*args, **kwargs):
    print("test: simulating", file=sys.stderr, flush=True)
    return _simulate(*args, **kwargs)
engine.simulate = simulate
from mbs.__main__ import main
sys.exit(main())
"""


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _interrupted_lines(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if "interrupted" in line.lower()]


def test_ctrl_c_during_a_run_writes_the_result_and_exits_130(tmp_path):
    out = tmp_path / "run"
    p = subprocess.Popen([sys.executable, "-c", WRAPPER, "run", "rotor_column", "--set",
                          "m1=1e-6", "--t-end", "2000", "--no-progress", "--out", str(out)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         cwd=tmp_path, preexec_fn=_default_sigint)
    try:
        first = p.stderr.readline()
        assert first.strip() == "test: simulating", first
        time.sleep(1.0)  # into the integration loop (a wait, not a measured figure)
        p.send_signal(signal.SIGINT)
        stdout, rest = p.communicate(timeout=HANG)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 130, rest
    assert "Traceback" not in rest
    assert len(_interrupted_lines(rest)) == 1, rest
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == 1 and "nterrupted" in summary["message"]
    assert sorted(summary["files"]) == ["result.npz", "summary.json"]
    assert sorted(f.name for f in out.iterdir()) == ["result.npz", "summary.json"]
    assert "rotor_column/runup: Interrupted" in stdout


@pytest.mark.parametrize("delay", [0.2, 0.6])
def test_ctrl_c_during_start_up_prints_one_line(tmp_path, delay):
    p = subprocess.Popen([sys.executable, "-m", "mbs", "models"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, cwd=tmp_path,
                         preexec_fn=_default_sigint)
    try:
        time.sleep(delay)
        p.send_signal(signal.SIGINT)
        _, stderr = p.communicate(timeout=HANG)
    finally:
        if p.poll() is None:
            p.kill()
    assert "Traceback" not in stderr, stderr
    # -SIGINT: the signal came before the interpreter had installed its handler (a loaded
    # machine can take that long to start Python); the process then ends silently
    assert p.returncode in (0, 130, -signal.SIGINT), stderr
    if p.returncode == -signal.SIGINT:
        assert stderr == "", stderr
    if p.returncode == 130:
        assert stderr.strip() == "mbs: interrupted", stderr
