"""Ctrl-C inside a long integrator chunk, and calls bounded in steps that change no step."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import mbs
from mbs.models import rotor_column as rc
from mbs.solve import simulate as simulate_module
from mbs.solve.chunk import I_BUDGET

# A run whose one chunk takes minutes (m1 = 1e-6 kg: tiny steps over 2000 s); it reports
# "running" just before simulate(), then the partial result's status and message.
CHILD = textwrap.dedent("""
    import signal
    import sys

    signal.signal(signal.SIGINT, signal.default_int_handler)
    import mbs
    from mbs.models import rotor_column as rc

    cm = rc.build(m1=1e-6).compile()
    mbs.simulate(cm, 1e-6, method=sys.argv[1], h=1e-4, progress=False)  # compiled beforehand
    print("running", flush=True)
    r = mbs.simulate(cm, 2000.0, method=sys.argv[1], h=1e-4, chunks=1, progress=False)
    print(f"status {r.status}", flush=True)
    print(r.message, flush=True)
""")


@pytest.mark.parametrize("method", ["dopri5", "genalpha"])
def test_sigint_inside_a_long_chunk_returns_the_partial_result(method):
    """SIGINT 2 s into a single chunk of minutes: simulate() returns status 1 with the samples
    so far, the process exits cleanly (a hang check: 10 s is far more than the call bound)."""
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([sys.executable, "-c", CHILD, method], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)
    try:
        assert proc.stdout.readline().strip() == "running"
        try:
            proc.wait(timeout=2.0)
        except subprocess.TimeoutExpired:
            pass
        assert proc.poll() is None, "the run ended before the signal: not a long chunk"
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=10.0)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 0, err
    assert "Traceback" not in err
    lines = out.splitlines()
    assert lines[0] == "status 1"
    assert lines[1].startswith("Interrupted at t = ")


class _TinyBudget(simulate_module._CallBudget):
    """Calls of at most 7 steps, whatever they cost."""

    def __init__(self, info: np.ndarray):
        super().__init__(info, first=7)

    def update(self) -> None:
        self.info[I_BUDGET] = 7.0


@pytest.mark.parametrize("method, kw", [
    ("dopri5", {"rtol": 1e-8, "atol": 1e-10}),
    ("dop853", {"rtol": 1e-8, "atol": 1e-10}),
    ("rk4", {"h": 2e-3}),
    ("genalpha", {"h": 2e-3}),
])
def test_calls_of_a_few_steps_take_the_same_steps(monkeypatch, method, kw):
    """A chunk split into calls of 7 steps: the same samples to the bit, the same counts."""
    cm = rc.build().compile()
    runs = []
    for budget in (None, _TinyBudget):
        if budget is not None:
            monkeypatch.setattr(simulate_module, "_CallBudget", budget)
        runs.append(mbs.simulate(cm, 2.0, method=method, dt_out=0.01, chunks=3,
                                 progress=False, **kw))
    whole, split = runs
    assert whole.success and split.success
    assert (split.nfev, split.nsteps, split.nrejected) == (whole.nfev, whole.nsteps,
                                                           whole.nrejected)
    for name in ("t", "q", "qd", "qdd", "reactions"):
        assert np.array_equal(getattr(split, name), getattr(whole, name)), name
