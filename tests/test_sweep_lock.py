"""A sweep owns its output directory while it runs (a lock file), and its worker processes end
with it, even when it is killed."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from mbs.app.sweep import LOCK_FILE, sweep
from mbs.base.files import DirectoryLock, DirectoryLockedError

psutil = pytest.importorskip("psutil")

#: A sweep slow enough to be caught while it runs (8 cases of a 3000 s run-up).
SLOW = ("sweep", "rotor_column", "--grid", "tau=1.7:17:8", "--t-end", "3000", "--no-progress")
#: How long [s] a condition that the tests wait for may take at most.
PATIENCE = 300.0


def start_cli(*args, cwd=None) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "mbs", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, cwd=cwd)


def wait_for(condition, what: str, timeout: float = PATIENCE, proc=None):
    """Poll ``condition()`` until it is true; fail naming ``what`` after ``timeout`` [s] or
    when ``proc`` ended first."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        if proc is not None and proc.poll() is not None:
            pytest.fail(f"the process ended (code {proc.returncode}) before {what}: "
                        f"{proc.stderr.read()[-2000:]}")
        time.sleep(0.1)
    pytest.fail(f"no {what} within {timeout} s")


def dead_pid() -> int:
    """The process id of a process that has ended (and been reaped)."""
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.kill()
    proc.communicate(timeout=PATIENCE)


def test_a_second_sweep_into_the_same_directory_is_refused(tmp_path):
    out = tmp_path / "sweep"
    lock = out / LOCK_FILE
    first = start_cli(*SLOW, "--workers", "1", "--out", str(out))
    try:
        wait_for(lambda: lock.is_file() and lock.read_text().strip() == str(first.pid),
                 "lock file of the first sweep", proc=first)
        second = subprocess.run([sys.executable, "-m", "mbs", *SLOW, "--workers", "1",
                                 "--out", str(out)], capture_output=True, text=True,
                                timeout=PATIENCE)
        assert first.poll() is None  # refused while the first one still runs
        assert second.returncode == 2, second.stderr
        assert "Traceback" not in second.stderr
        lines = second.stderr.strip().splitlines()
        assert len(lines) == 1, second.stderr
        assert str(first.pid) in lines[0] and LOCK_FILE in lines[0], lines[0]
        assert second.stdout == ""
        assert lock.read_text().strip() == str(first.pid)  # the first still holds it
        first.send_signal(signal.SIGINT)  # Ctrl-C
        first.communicate(timeout=PATIENCE)
        assert first.returncode == 130
        assert not lock.exists()  # released on Ctrl-C
    finally:
        stop(first)
    ids = [json.loads(line)["id"] for line in (out / "cases.jsonl").read_text().splitlines()
           if line.strip()]
    assert len(ids) == len(set(ids))  # no case ran twice


def test_the_python_api_raises_for_a_live_lock(tmp_path):
    holder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(600)"])
    try:
        (tmp_path / LOCK_FILE).write_text(f"{holder.pid}\n")
        with pytest.raises(DirectoryLockedError, match=str(holder.pid)) as info:
            sweep("rotor_column", {"tau": [5.0]}, t_end=0.5, workers=0, out=tmp_path,
                  progress=False)
        assert isinstance(info.value, RuntimeError)
        assert info.value.pid == holder.pid
        assert sorted(os.listdir(tmp_path)) == [LOCK_FILE]  # nothing ran
        assert (tmp_path / LOCK_FILE).read_text().strip() == str(holder.pid)
    finally:
        holder.kill()
        holder.wait()


def test_a_stale_lock_is_taken_over_and_released(tmp_path):
    (tmp_path / LOCK_FILE).write_text(f"{dead_pid()}\n")
    records = sweep("rotor_column", {"tau": [5.0, 8.0]}, t_end=0.5, workers=0, out=tmp_path,
                    progress=False)
    assert [r["status"] for r in records] == ["ok", "ok"]
    assert not (tmp_path / LOCK_FILE).exists()


def test_the_lock_is_released_when_the_sweep_raises(tmp_path):
    with pytest.raises(ValueError, match="Invalid figure"):
        sweep("rotor_column", {"tau": [5.0, 8.0]}, t_end=0.5, workers=0, out=tmp_path,
              progress=False, figure="no_such_figure")
    assert (tmp_path / "cases.jsonl").is_file()
    assert not (tmp_path / LOCK_FILE).exists()


def test_directory_lock_rules(tmp_path):
    lock = DirectoryLock(tmp_path / "d", "x.lock", stale_after=0.2)
    with lock:
        assert lock.path.read_text().strip() == str(os.getpid())
        with pytest.raises(DirectoryLockedError):  # this process holds it: still refused
            DirectoryLock(tmp_path / "d", "x.lock").acquire()
    assert not lock.path.exists()
    lock.path.write_text("garbled")  # never became a process id
    with lock:
        assert lock.path.read_text().strip() == str(os.getpid())
    assert not lock.path.exists()
    with lock:
        lock.path.write_text(f"{dead_pid()}\n")  # taken over by another process meanwhile
        taken = lock.path.read_text()
    assert lock.path.read_text() == taken  # not removed: it is not this process's any more


def _workers(proc: psutil.Process) -> list:
    try:
        return [c for c in proc.children(recursive=True)
                if "spawn_main" in " ".join(c.cmdline())]
    except psutil.Error:
        return []


def _gone(p) -> bool:
    try:
        return p.status() == psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return True


def test_workers_end_when_the_sweep_is_killed(tmp_path):
    main = start_cli(*SLOW, "--workers", "2", "--out", str(tmp_path / "sweep"))
    workers = []
    try:
        parent = psutil.Process(main.pid)
        workers = wait_for(lambda: len(_workers(parent)) == 2 and _workers(parent),
                           "two worker processes", proc=main)
        main.send_signal(signal.SIGKILL)
        main.wait(timeout=PATIENCE)
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline and not all(_gone(w) for w in workers):
            time.sleep(0.1)
        alive = [w.pid for w in workers if not _gone(w)]
        assert alive == [], f"workers {alive} outlived the killed sweep"
    finally:
        stop(main)
        for w in workers:
            if not _gone(w):
                w.kill()
