"""The output directory of ``mbs run``: checked before the simulation, written beside its place
and moved in whole, so that a rerun never mixes old and new files and a failed write loses
nothing already finished."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import mbs.app.cli as cli
from mbs.base.files import output_directory_problem, replace_directory, staged_directory

RUN = ("run", "rotor_column", "--t-end", "1", "--no-progress")


def run_cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "mbs", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=600)


def _no_simulation(*args, **kw):
    raise AssertionError("the simulation started although the output directory is unusable")


def _bad_outputs(tmp_path: Path) -> dict[str, tuple[Path, str]]:
    """Output paths that cannot be written, with a word of the reason, by kind."""
    a_file = tmp_path / "a_file"
    a_file.write_text("not a directory\n", encoding="utf-8")
    other = tmp_path / "notes"
    other.mkdir()
    (other / "notes.txt").write_text("mine\n", encoding="utf-8")
    return {
        "existing file": (a_file, "not a directory"),
        "under a file": (a_file / "run", "not a directory"),
        "deep under a file": (a_file / "a" / "b", "not a directory"),
        "under a device": (Path("/dev/full") / "run", "not a directory"),
        "a directory of other files": (other, "not the output of a run"),
    }


@pytest.mark.parametrize("kind", ["existing file", "under a file", "deep under a file",
                                  "under a device", "a directory of other files"])
def test_an_unusable_output_directory_is_refused_before_the_simulation(kind, tmp_path, capsys,
                                                                       monkeypatch):
    if kind == "under a device" and not Path("/dev/full").exists():
        pytest.skip("no /dev/full on this system")
    out, reason = _bad_outputs(tmp_path)[kind]
    before = sorted(p.name for p in tmp_path.rglob("*"))
    monkeypatch.setattr(cli, "run_scenario", _no_simulation)
    assert cli.main([*RUN, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert str(out) in err[0] and reason in err[0], err[0]
    assert sorted(p.name for p in tmp_path.rglob("*")) == before  # nothing created


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0,
                    reason="a read-only directory is still writable for root")
def test_a_read_only_directory_is_refused(tmp_path, capsys, monkeypatch):
    parent = tmp_path / "ro"
    parent.mkdir()
    parent.chmod(0o555)
    try:
        monkeypatch.setattr(cli, "run_scenario", _no_simulation)
        assert cli.main([*RUN, "--out", str(parent / "run")]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and str(parent / "run") in err[0], err
    finally:
        parent.chmod(0o755)


def test_the_command_line_says_it_in_one_line(tmp_path):
    a_file = tmp_path / "a_file"
    a_file.write_text("x", encoding="utf-8")
    p = run_cli(*RUN, "--out", str(a_file / "run"))
    assert p.returncode == 2, p.stderr
    assert "Traceback" not in p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and str(a_file / "run") in lines[0], p.stderr
    assert p.stdout == ""  # nothing was simulated


def test_a_sweep_into_an_unusable_directory_is_refused_before_any_case(tmp_path):
    a_file = tmp_path / "a_file"
    a_file.write_text("x", encoding="utf-8")
    p = run_cli("sweep", "rotor_column", "--grid", "tau=1.7:2:2", "--t-end", "1", "--out",
                str(a_file / "sweep"))
    assert p.returncode == 2, p.stderr
    assert "Traceback" not in p.stderr
    assert "is not a directory" in p.stderr and str(a_file / "sweep") in p.stderr
    assert p.stdout == ""  # no case ran


def test_the_current_directory_is_not_replaced(tmp_path, capsys, monkeypatch):
    (tmp_path / "summary.json").write_text("{}", encoding="utf-8")  # looks like a run
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(cli, "run_scenario", _no_simulation)
    assert cli.main([*RUN, "--out", "."]) == 2
    assert "current directory" in capsys.readouterr().err
    assert os.listdir(tmp_path) == ["summary.json"]


def test_a_rerun_leaves_only_its_own_files(tmp_path):
    out = tmp_path / "run"
    first = run_cli(*RUN, "--out", str(out))
    assert first.returncode == 0, first.stderr
    assert {"viewer.html", "rotor_column.png"} <= set(os.listdir(out))
    second = run_cli(*RUN, "--out", str(out), "--no-viewer", "--no-plots")
    assert second.returncode == 0, second.stderr
    assert sorted(os.listdir(out)) == ["result.npz", "summary.json"]
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["files"] == ["result.npz", "summary.json"]
    assert os.listdir(tmp_path) == ["run"]  # no staging directory left beside it


def _snapshot(directory: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(directory.iterdir())}


@pytest.mark.parametrize("error", [RuntimeError("the page failed"),
                                   OSError(28, "No space left on device")],
                         ids=["raises", "disk full"])
def test_a_failed_post_processing_keeps_the_previous_run(error, tmp_path, monkeypatch, capsys):
    import mbs.viz.scene as scene

    out = tmp_path / "run"
    assert cli.main([*RUN, "--out", str(out), "--no-plots"]) == 0
    before = _snapshot(out)
    assert "viewer.html" in before

    def broken_page(*args, **kw):
        raise error

    monkeypatch.setattr(scene, "export_result_html", broken_page)
    capsys.readouterr()
    if isinstance(error, OSError):
        assert cli.main([*RUN, "--out", str(out), "--no-plots", "--t-end", "2"]) == 1
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and str(out) in err[0] and "No space left" in err[0], err
    else:
        with pytest.raises(RuntimeError, match="the page failed"):
            cli.main([*RUN, "--out", str(out), "--no-plots", "--t-end", "2"])
    assert _snapshot(out) == before
    assert os.listdir(tmp_path) == ["run"]


def test_output_directory_problem_creates_nothing(tmp_path):
    assert output_directory_problem(tmp_path / "a" / "b" / "c") is None
    assert output_directory_problem(tmp_path) is None
    assert os.listdir(tmp_path) == []


def test_staged_directory_replaces_the_whole_directory(tmp_path):
    target = tmp_path / "deep" / "out"
    umask = os.umask(0o022)
    try:
        with staged_directory(target) as work:
            assert work.parent == target.parent and not target.exists()
            (work / "one.txt").write_text("1", encoding="utf-8")
    finally:
        os.umask(umask)
    assert os.listdir(target) == ["one.txt"]
    assert target.stat().st_mode & 0o777 == 0o755  # as mkdir makes it, not mkdtemp's 0o700
    with pytest.raises(KeyboardInterrupt):
        with staged_directory(target) as work:
            (work / "two.txt").write_text("2", encoding="utf-8")
            raise KeyboardInterrupt
    assert os.listdir(target) == ["one.txt"]
    with staged_directory(target) as work:
        (work / "two.txt").write_text("2", encoding="utf-8")
    assert os.listdir(target) == ["two.txt"]
    assert os.listdir(target.parent) == ["out"]


def test_replace_directory_puts_the_old_one_back_when_the_new_one_cannot_move(tmp_path):
    target = tmp_path / "out"
    target.mkdir()
    (target / "old.txt").write_text("old", encoding="utf-8")
    with pytest.raises(FileNotFoundError):
        replace_directory(tmp_path / "missing", target)
    assert os.listdir(target) == ["old.txt"]
    assert os.listdir(tmp_path) == ["out"]
    a_file = tmp_path / "a_file"
    a_file.write_text("x", encoding="utf-8")
    new = tmp_path / "new"
    new.mkdir()
    with pytest.raises(NotADirectoryError):
        replace_directory(new, a_file)
    assert a_file.read_text(encoding="utf-8") == "x"
