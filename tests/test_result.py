"""Results: named access, save/load round trip, atomic writes."""

from __future__ import annotations

import numpy as np
import pytest

import mbs
from mbs.solve.result import write_atomic


def small_result():
    m = mbs.Model("osc")
    m.add_body("mass", mass=1.0, joint=mbs.Prismatic(q0=0.1, names=("x",)))
    m.add_coordinate_spring("k", "x", stiffness=4.0)
    return mbs.simulate(m, 1.0, dt_out=0.1)


def test_coord_access_and_errors():
    r = small_result()
    assert r.coord("x").shape == (11,)
    assert np.allclose(r.coord("x", 2), -4.0 * r.coord("x"), atol=1e-9)  # q̈ = −k/m·q
    with pytest.raises(KeyError, match=r"Invalid coordinate name 'y'. Valid names: \['x'\]"):
        r.coord("y")
    with pytest.raises(ValueError, match="derivative must be 0, 1 or 2"):
        r.coord("x", 3)


def test_save_load_round_trip(tmp_path):
    r = small_result()
    r.sensors["energy"] = np.arange(r.t.size, dtype=float)
    path = r.save(tmp_path / "r.npz")
    back = mbs.Result.load(path)
    for k in ("t", "q", "qd", "qdd"):
        assert np.array_equal(getattr(back, k), getattr(r, k))
    assert back.coord_names == r.coord_names and back.status == r.status
    assert np.array_equal(back.sensors["energy"], r.sensors["energy"])
    assert back.meta["model"] == "osc"
    assert [p.name for p in tmp_path.iterdir()] == ["r.npz"]  # no temporary left behind


def test_interrupted_write_leaves_the_old_file(tmp_path):
    path = tmp_path / "f.bin"
    path.write_bytes(b"old")

    def failing(f):
        f.write(b"half")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_atomic(path, failing)
    assert path.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["f.bin"]
