"""The documented failure paths finish: a diverged run still writes its result, summary and
replay page, ``mbs view`` plays the finite part of a result that turns non-finite, and the run
of an accelerogram whose record has gone since.

The command-line cases run ``mbs`` in a subprocess, as a user would; the rest checks the pieces
that make them finish (finite, bounded scene extents) in process.
"""

from __future__ import annotations

import base64
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh
import umsgpack

import mbs
from mbs.app.usage import EXIT_FAILED, EXIT_USAGE
from mbs.models import rotor_column, wind_turbine
from mbs.viz import objects as vo
from mbs.viz import scene
from mbs.viz.animation import Animation, VisualObject, animated_bounds

# The replay page inlines meshcat's JavaScript (about 1 MB) and the keyframes; a diverged run's
# page has the frames of a sane one, so it stays well below this.
SMALL_PAGE = 8_000_000  # bytes


def run_cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    # The timeout only keeps a hang from blocking the suite; nothing here is timed.
    return subprocess.run([sys.executable, "-m", "mbs", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=900)


def page_animation(path: Path) -> list[dict]:
    """The ``set_animation`` commands of a replay page: every keyframe of every object (the
    page's other commands carry random object ids)."""
    block = re.search(r"var commands = \[(.*?)\];", path.read_text(encoding="utf-8"),
                      re.DOTALL)
    assert block is not None, f"{path} has no embedded command list"
    commands = [umsgpack.unpackb(base64.b64decode(s))
                for s in re.findall(r'"([^"]+)"', block[1])]
    return [c for c in commands if c.get("type") == "set_animation"]


def page_title(path: Path) -> str:
    match = re.search(r"<title>(.*?)</title>", path.read_text(encoding="utf-8"), re.DOTALL)
    assert match is not None, f"{path} has no title"
    return match[1]


def assert_finished(p: subprocess.CompletedProcess, out: Path, code: int,
                    listed: bool = True) -> dict:
    """The command exited with ``code``, without a traceback, and the run directory holds its
    three files (``listed``: the summary lists the page, as ``mbs run`` writes it)."""
    assert "Traceback" not in p.stderr, p.stderr
    assert p.returncode == code, p.stderr
    for name in ("result.npz", "summary.json", "viewer.html"):
        assert (out / name).is_file(), f"{name} missing; stderr: {p.stderr}"
    summary = json.loads((out / "summary.json").read_text())
    assert ("viewer.html" in summary["files"]) == listed
    assert (out / "viewer.html").stat().st_size < SMALL_PAGE
    return summary


# ---------------------------------------------------------------------------------------------
# The command line
# ---------------------------------------------------------------------------------------------


def test_spinup_without_stiffening_writes_its_page(tmp_path):
    """The README's diverging spin-up: the tip runs off to absurd distances (finite ones)."""
    out = tmp_path / "linear"
    p = run_cli("run", "rotating_beam", "--scenario", "spinup6_linear", "--out", str(out),
                "--no-progress", "--no-plots", cwd=tmp_path)
    assert_finished(p, out, 0)
    r = mbs.Result.load(out / "result.npz")
    assert np.all(np.isfinite(r.q)) and np.abs(r.q).max() > 1e20  # absurd, not non-finite
    assert "× the model size" in page_title(out / "viewer.html")
    assert "clipped" in page_title(out / "viewer.html")


def test_diverged_explicit_run_writes_its_page(tmp_path):
    """A stiff column with a fixed-step explicit integrator: the state blows up; the samples
    before it are kept and shown, with the ground sized without hanging."""
    out = tmp_path / "stiff"
    p = run_cli("run", "rotor_column", "--set", "c1=5e11", "--method", "rk4", "--t-end", "2",
                "--out", str(out), "--no-progress", "--no-plots", cwd=tmp_path)
    summary = assert_finished(p, out, EXIT_FAILED)
    assert summary["status"] < 0
    assert "non-finite" in summary["message"]


def nan_run(tmp_path: Path, first_bad: float | None) -> tuple[Path, mbs.Result]:
    """A short rotor_column run directory whose result turns NaN from ``first_bad`` (a
    fraction of the samples; None: none)."""
    out = tmp_path / "run"
    p = run_cli("run", "rotor_column", "--t-end", "0.5", "--out", str(out), "--no-progress",
                "--no-plots", "--no-viewer", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    r = mbs.Result.load(out / "result.npz")
    if first_bad is not None:
        r.q[int(first_bad * r.t.size):, 0] = np.nan
        r.save(out / "result.npz")
    return out, r


def test_view_plays_the_finite_part_of_a_result_with_nan(tmp_path):
    out, r = nan_run(tmp_path, 0.5)
    n = r.t.size // 2
    p = run_cli("view", str(out), "--html", str(out / "viewer.html"), cwd=tmp_path)
    assert_finished(p, out, 0, listed=False)
    title = page_title(out / "viewer.html")
    assert f"not finite from t = {r.t[n]:.4g} s on" in title
    assert f"shown to t = {r.t[n - 1]:.4g} s" in title


def test_view_of_an_accelerogram_run_needs_no_record(tmp_path):
    """The viewer replays the base motion stored in the result: the record moved away, the
    page is the one of the run, keyframe for keyframe."""
    from mbs.excitation.accelerogram import Accelerogram

    rec = Accelerogram.paper_cosine(dt=0.01)
    record = tmp_path / "paper.txt"
    record.write_text("time acceleration\n" + "\n".join(f"{t:.6f} {a:.12e}"
                                                         for t, a in zip(rec.t, rec.a)))
    out = tmp_path / "run"
    p = run_cli("run", "wind_turbine", "--scenario", "accelerogram", "--set",
                f"record={record}", "--set", "rigid_blades=1", "--t-end", "1", "--no-plots",
                "--no-progress", "--out", str(out), cwd=tmp_path)
    assert_finished(p, out, 0)
    p = run_cli("view", str(out), "--out", "before.html", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    (tmp_path / "moved").mkdir()
    shutil.move(record, tmp_path / "moved" / record.name)
    p = run_cli("view", str(out), "--out", "after.html", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "Traceback" not in p.stderr
    after = page_animation(tmp_path / "after.html")
    assert after and after == page_animation(tmp_path / "before.html")
    assert after == page_animation(out / "viewer.html")
    assert page_title(tmp_path / "after.html") == page_title(out / "viewer.html")


def test_stored_motion_replays_the_base_of_a_result():
    """The stored-samples excitation reproduces the prescribed coordinate it was taken from."""
    from mbs.app.view import stored_motion
    from mbs.core.prescribed import Table

    params = {"rigid_blades": 1, "quake_g": 0.2}
    r = mbs.simulate(wind_turbine.compiled(params, "earthquake"), 1.0, dt_out=0.002)
    motion = stored_motion(r)
    assert set(motion) == set(r.reaction_names)
    law = motion["ground.x"]
    assert isinstance(law, Table)
    model = wind_turbine.replay_model(params, "accelerogram", motion)
    replay = mbs.simulate(model.compile(), 1.0, dt_out=0.002)
    assert replay.coord_names == r.coord_names
    x, y = r.coord("ground.x"), replay.coord("ground.x")
    assert np.abs(y - x).max() < 1e-3 * np.abs(x).max()


def test_view_refuses_a_result_with_no_finite_sample(tmp_path):
    out, _ = nan_run(tmp_path, 0.0)
    p = run_cli("view", str(out), "--html", str(tmp_path / "page.html"), cwd=tmp_path)
    assert "Traceback" not in p.stderr, p.stderr
    assert p.returncode == EXIT_USAGE
    assert "no finite sample to show" in p.stderr
    assert not (tmp_path / "page.html").exists()


# ---------------------------------------------------------------------------------------------
# Finite, bounded extents
# ---------------------------------------------------------------------------------------------


def checker_cells(ground: VisualObject) -> tuple[int, int]:
    """Cells of the ground checkerboard along x and y (its grid lines, less one)."""
    v = ground.mesh.vertices
    nx, ny = (np.unique(np.round(v[:, k], 6)).size - 1 for k in (0, 1))
    assert 2 * nx * ny == len(ground.mesh.faces)
    return nx, ny


def test_ground_caps_its_cells_and_covers_the_bounds():
    size = 2.0
    lo, hi = np.array([-3.0, -1.0, -2.0]), np.array([1.24e6, 2.0, 5.0])
    ground, axes = vo.ground_objects(lo, hi, size)
    nx, ny = checker_cells(ground)
    assert max(nx, ny) <= vo.MAX_GROUND_CELLS
    assert nx > vo.MAX_GROUND_CELLS / 2.5  # the cells grow by 1-2-5 steps, no more than needed
    assert np.all(ground.mesh.bounds[0, :2] <= lo[:2])
    assert np.all(ground.mesh.bounds[1, :2] >= hi[:2])
    assert ground.mesh.bounds[0, 2] == pytest.approx(lo[2] - 0.15 * size)
    # A model-sized footprint keeps the cells of a quarter of the model size.
    small, _ = vo.ground_objects(np.array([-0.3, -0.3, 0.0]), np.array([0.3, 0.3, 0.5]), size)
    nx, _ = checker_cells(small)
    assert np.ptp(small.mesh.bounds[:, 0]) / nx == pytest.approx(vo.nice_floor(size / 4.0))


@pytest.mark.parametrize("value", [1e300, np.inf, np.nan])
def test_ground_stays_bounded_for_absurd_bounds(value):
    size = 2.0
    lo, hi = np.array([-1.0, -1.0, -1.0]), np.array([value, 1.0, 1.0])
    ground, _ = vo.ground_objects(lo, hi, size)
    assert np.all(np.isfinite(ground.mesh.vertices))
    assert np.abs(ground.mesh.bounds).max() <= 1.5 * vo.MAX_EXTENT * size
    assert max(checker_cells(ground)) <= vo.MAX_GROUND_CELLS


def test_animated_bounds_leave_out_far_points():
    box = trimesh.creation.box(extents=[2.0, 2.0, 2.0])
    T = np.tile(np.eye(4), (3, 1, 1))
    T[1, :3, 3] = [10.0, 0.0, 0.0]
    T[2, :3, 3] = [1e9, 0.0, 0.0]  # beyond the limit below
    trace = np.array([[0.0, -5.0, 0.0], [-1e12, 0.0, 0.0], [0.0, 0.0, 3.0]])
    anim = Animation(np.arange(3.0), {"b": T}, {"p": trace})
    objs = [VisualObject("b", box), VisualObject("ground", box)]
    lo, hi = animated_bounds(objs, anim, exclude=("ground",), limit=1e6)
    np.testing.assert_allclose(lo, [-1.0, -5.0, -1.0])
    np.testing.assert_allclose(hi, [11.0, 1.0, 3.0])
    lo, hi = animated_bounds(objs, anim, frames=np.array([0]), exclude=("ground",), limit=1e6)
    np.testing.assert_allclose(hi, [1.0, 1.0, 3.0])
    lo, hi = animated_bounds(objs, anim)
    assert lo[0] == -1e12 and hi[0] == 1e9 + 1.0
    lo, hi = animated_bounds([], Animation(np.arange(1.0), {}))
    assert np.all(lo == np.inf) and np.all(hi == -np.inf)


@pytest.fixture(scope="module")
def column():
    model = rotor_column.build()
    return model.compile()


def fabricated(cm, q1: np.ndarray) -> mbs.Result:
    """A result of the rotor column with the stator displacement q1 (n,) [m], the rest at q0."""
    n = q1.size
    a = cm.arrays
    q = np.tile(cm.q0, (n, 1))
    q[:, cm.q_names.index("q1")] = q1
    return mbs.Result(t=np.linspace(0.0, 1.0, n), q=q, qd=np.zeros((n, a.nv)),
                      qdd=np.zeros((n, a.nv)), coord_names=list(cm.q_names),
                      velocity_names=list(cm.v_names), reactions=np.zeros((n, a.presc_v.size)),
                      reaction_names=list(cm.prescribed_names), meta={"model": cm.name})


def test_absurd_positions_are_clipped_and_noted(column):
    cm = column
    q1 = np.concatenate([np.linspace(0.0, 0.1, 40), np.geomspace(1.0, 1e30, 61)])
    r = fabricated(cm, q1)
    objects, anim, title, _ = scene._prepare_view(cm, r, 1.0, 1.0, 30.0, "auto")
    reach = vo.MAX_EXTENT * scene.build_scene(cm).size
    assert "clipped" in title and f"±{reach:.3g} m" in title
    assert anim.times[-1] == r.t[-1]  # nothing dropped: clipped, not cut
    for T in anim.poses.values():
        assert np.abs(T[:, :3, 3]).max() <= reach
    for p in anim.traces.values():
        assert np.abs(p).max() <= reach
    assert anim.traces  # the traces are kept, clipped
    ground = next(o for o in objects if o.name == "ground")
    assert np.abs(ground.mesh.bounds).max() <= 1.5 * reach
    assert max(checker_cells(ground)) <= vo.MAX_GROUND_CELLS
    # A sane result gets no note.
    _, _, sane, _ = scene._prepare_view(cm, fabricated(cm, q1[:40]), 1.0, 1.0, 30.0, "auto")
    assert sane.split(" — ")[0] == "rotor_column" and "clipped" not in sane


def test_non_finite_samples_are_left_out(column):
    cm = column
    q1 = np.linspace(0.0, 0.1, 100)
    q1[70] = np.inf
    r = fabricated(cm, q1)
    assert scene.finite_samples(r) == 70
    anim = scene.result_animation(cm, r, traces={"rotor": "world"})
    assert anim.times[-1] == r.t[69]
    assert anim.traces["rotor/world"].shape[0] == 70
    _, anim, title, _ = scene._prepare_view(cm, r, None, 1.0, 30.0, "auto")
    assert anim.times[-1] <= r.t[69]
    assert f"not finite from t = {r.t[70]:.4g} s on" in title
    assert scene.auto_scale(cm, r) == scene.auto_scale(cm, fabricated(cm, q1[:70]))
    r.q[0, 0] = np.nan
    with pytest.raises(ValueError, match="no finite sample to animate"):
        scene.result_animation(cm, r)
