"""Mode labels from energy shares (``mbs.analysis.labels``): shares against hand-computed
quadratic forms, the multi-blade patterns and their pitch/yaw convention, ordinals, and the
wind turbine's standstill modes relabelled like its own model-specific labeller."""

from __future__ import annotations

import numpy as np
import pytest
from test_linearize import lag_rotor

import mbs
from mbs.analysis import (
    BladeCoordinates,
    Modes,
    label_modes,
    linearize,
    mbc_transform,
    modes,
    ordinal,
)


def three_carriages():
    """c1 along X (x1), c2 riding on c1 (relative coordinate y), c3 along X (x3); springs
    x1–world, c1–c2 (y), c3–world and c2–c3 between points. The mass matrix couples x1 and y:
    M = [[m1 + m2, m2, 0], [m2, m2, 0], [0, 0, m3]]."""
    m1, m2, m3 = 2.0, 1.0, 6.0
    m = mbs.Model("three carriages")
    m.add_body("c1", mass=m1, joint=mbs.Prismatic(axis=(1, 0, 0), names=("x1",)))
    m.add_body("c2", mass=m2, parent="c1", joint=mbs.Prismatic(axis=(1, 0, 0), names=("y",)))
    m.add_body("c3", mass=m3, joint=mbs.Prismatic(axis=(1, 0, 0), names=("x3",)))
    m.add_coordinate_spring("k1", "x1", stiffness=500.0)
    m.add_coordinate_spring("k2", "y", stiffness=300.0)
    m.add_coordinate_spring("k3", "x3", stiffness=200.0)
    m.add_point("p2", "c2")
    m.add_point("p3", "c3")
    m.add_spring_damper("k23", "p2", "p3", stiffness=(150.0, 0, 0))
    return linearize(m.compile())


def test_shares_are_the_full_mass_and_stiffness_blocks_of_each_group():
    lin = three_carriages()
    md = modes(lin)
    groups = {"front pair": ["x1", "y"], "rear": ["x3"]}
    labels = label_modes(lin, md, groups)
    K = lin.mass @ lin.stiffness
    assert abs(lin.mass[0, 1]) > 0.5  # the coupled mass block
    for k, lab in enumerate(labels):
        x = md.shapes[:, k]
        pair = (x[:2].conj() @ lin.mass[:2, :2] @ x[:2]).real
        rear = (x[2].conj() * lin.mass[2, 2] * x[2]).real
        assert lab.shares["front pair"] == pytest.approx(pair / (pair + rear), rel=1e-12)
        assert sum(lab.shares.values()) == pytest.approx(1.0, rel=1e-12)
        diagonal = np.sum(np.abs(x[:2]) ** 2 * np.diag(lin.mass)[:2])
        assert abs(diagonal / (diagonal + rear) - lab.shares["front pair"]) > 1e-3
        assert lab.group == max(lab.shares, key=lab.shares.get) and lab.share <= 1.0
        assert lab.frequency == pytest.approx(md.frequency[k])
        Ks = 0.5 * (K + K.T)
        pot = label_modes(lin, md, groups, energy="potential")[k]
        vp = abs((x[:2].conj() @ Ks[:2, :2] @ x[:2]).real)
        vr = abs((x[2].conj() * Ks[2, 2] * x[2]).real)
        assert pot.shares["front pair"] == pytest.approx(vp / (vp + vr), rel=1e-10)
    # ordinals by frequency within a stem
    stems = [lab.stem for lab in labels]
    for stem in set(stems):
        orders = [lab.order for lab in labels if lab.stem == stem]
        assert orders == list(range(1, len(orders) + 1))
    assert labels[0].label == f"1st {labels[0].stem}"
    # an unnamed coordinate falls into "other"
    assert "other" in label_modes(lin, md, {"rear": ["x3"]})[0].shares


def test_two_masses_with_known_groups():
    """A heavy, soft carriage and a light, stiff one, weakly coupled: the low mode is the heavy
    one's, the high mode the light one's, each with almost all the kinetic energy."""
    m = mbs.Model("two masses")
    m.add_body("heavy", mass=50.0, joint=mbs.Prismatic(axis=(1, 0, 0), names=("xh",)))
    m.add_body("light", mass=1.0, joint=mbs.Prismatic(axis=(1, 0, 0), names=("xl",)))
    m.add_coordinate_spring("kh", "xh", stiffness=5000.0)
    m.add_coordinate_spring("kl", "xl", stiffness=4000.0)
    m.add_point("a", "heavy")
    m.add_point("b", "light")
    m.add_spring_damper("c", "a", "b", stiffness=(20.0, 0, 0))
    lin = linearize(m.compile())
    md = modes(lin)
    labels = label_modes(lin, md, {"tower": ["xh"], "blade": ["xl"]})
    assert [lab.label for lab in labels] == ["1st tower", "1st blade"]
    assert labels[0].share > 0.999 and labels[1].share > 0.999


def fake_modes(names, shapes):
    """Modes of the coordinates ``names`` with the given shape columns (frequencies 1, 2, …
    Hz)."""
    shapes = np.asarray(shapes, dtype=complex)
    k = shapes.shape[1]
    w = 2 * np.pi * np.arange(1, k + 1, dtype=float)
    return Modes(eigenvalues=1j * w, omega=w, frequency=w / (2 * np.pi), damped_omega=w,
                 damping_ratio=np.zeros(k), shapes=shapes, names=list(names))


@pytest.mark.parametrize("n_blades", [3, 4])
def test_blade_patterns_collective_pitch_yaw_and_differential(n_blades):
    """Blade k at ψ_k = 2π(k − 1)/N (blade 1 up): the pattern 1 is collective, cos ψ_k is
    pitch, sin ψ_k is yaw, (−1)^(k−1) (even N) differential; with ``up = π/2`` (a blade points
    up at ψ = π/2) cos ψ = −sin(ψ − π/2) is yaw."""
    cm, _ = lag_rotor(0.0, None, n_blades=n_blades)
    lin = linearize(cm)
    psi = 2 * np.pi * np.arange(n_blades) / n_blades
    cols = [np.ones(n_blades), np.cos(psi), np.sin(psi)]
    if n_blades == 4:
        cols.append((-1.0) ** np.arange(4))
    md = fake_modes(lin.coord_names, np.column_stack(cols))
    names = [[f"lag{k + 1}"] for k in range(n_blades)]
    blades = BladeCoordinates(names=names, families=[("edge", 1)])
    labels = label_modes(lin, md, {}, blades=blades)
    expected = ["1st blade collective edge", "1st blade asymmetric edge pitch",
                "1st blade asymmetric edge yaw", "1st blade differential edge"][:len(cols)]
    assert [lab.label for lab in labels] == expected
    assert labels[1].kind_shares["1c"] == pytest.approx(1.0, abs=1e-12)
    assert labels[1].kind == "asymmetric" and labels[1].direction == "pitch"
    assert labels[0].group == "blade edge 1" and labels[0].share == pytest.approx(1.0)
    turned = BladeCoordinates(names=names, families=[("edge", 1)], up=np.pi / 2)
    assert label_modes(lin, md, {}, blades=turned)[1].direction == "yaw"
    named = BladeCoordinates(names=names, families=[("edge", 1)], cyclic_names=("tilt", "yaw"))
    assert label_modes(lin, md, {}, blades=named)[1].label == "1st blade asymmetric edge tilt"
    if n_blades == 3:  # the same patterns in multi-blade coordinates (MBC azimuth 0: up)
        mbc = mbc_transform(lin, [[0], [1], [2]], 0.0, 0.0)
        md_z = fake_modes(mbc.names, np.linalg.solve(mbc.T, np.column_stack(cols)))
        assert [lab.label for lab in label_modes(mbc, md_z, {}, blades=blades)] == expected


def test_standstill_modes_of_the_wind_turbine_agree_with_its_own_labels():
    """The generic labeller on the turbine's standstill modes (in multi-blade coordinates, and
    in blade coordinates transformed by the labeller) names the same tower direction, blade
    family and order, and collective or cyclic pattern as ``wind_turbine.label_modes``."""
    from mbs.models.wind_turbine.linear import _blade_coordinate_indices, standstill

    cm, lin, md, own = standstill()
    groups = {"tower side-to-side": ["tower.bend_y*"], "tower fore-aft": ["tower.bend_z*"],
              "rotor X": ["shaft_x"], "rotor Z": ["shaft_z"]}
    blades = BladeCoordinates(
        names=[[f"blade{k}.bend_z1", f"blade{k}.bend_y1", f"blade{k}.bend_z2"] for k in (1, 2, 3)],
        families=[("flap", 1), ("edge", 1), ("flap", 2)])
    mbc = mbc_transform(lin, _blade_coordinate_indices(lin, 3), 0.0, 0.0)
    md_blade = modes(lin)
    assert np.allclose(md_blade.frequency, md.frequency, rtol=1e-9)
    results = {"mbc": label_modes(mbc, md, groups, blades=blades),
               "blade": label_modes(lin, md_blade, groups, blades=blades)}
    tower = {"tower SS": "tower side-to-side", "tower FA": "tower fore-aft"}
    compared = 0
    for name, labels in results.items():
        for old, new in zip(own, labels):
            words = old.split()
            if old.startswith("tower"):
                assert new.group == tower[" ".join(words[:2])], (name, old, new.label)
            elif words[0] in ("flap", "edge"):
                assert new.group == f"blade {words[0]} {words[1]}", (name, old, new.label)
                assert new.kind == {"collective": "collective", "cyclic": "asymmetric"}[words[2]]
            else:
                continue
            compared += 1
    assert compared == 2 * 13  # 4 tower and 9 blade modes, both ways
    # a pitch and a yaw mode in each asymmetric pair
    dirs = [lab.direction for lab in results["mbc"] if lab.kind == "asymmetric"]
    assert sorted(dirs) == ["pitch"] * 3 + ["yaw"] * 3
    assert ordinal(1) == "1st" and ordinal(2) == "2nd" and ordinal(3) == "3rd"
    assert ordinal(11) == "11th" and ordinal(12) == "12th" and ordinal(22) == "22nd"


def test_label_errors_name_the_item():
    lin = three_carriages()
    md = modes(lin)
    with pytest.raises(mbs.ModelError, match=r"groups\['tower'\].*matches no coordinate"):
        label_modes(lin, md, {"tower": ["tower.*"]})
    with pytest.raises(mbs.ModelError, match="coordinate 'y' is in groups 'a' and 'b'"):
        label_modes(lin, md, {"a": ["y"], "b": ["y", "x3"]})
    with pytest.raises(mbs.ModelError, match="energy must be"):
        label_modes(lin, md, {}, energy="strain")
    with pytest.raises(mbs.ModelError, match="list of names or patterns"):
        label_modes(lin, md, {"a": "x1"})
    with pytest.raises(mbs.ModelError, match="not among the system's coordinates"):
        label_modes(lin, md, {}, blades=BladeCoordinates(names=[["b1"], ["b2"], ["b3"]],
                                                          families=[("flap", 1)]))
    with pytest.raises(mbs.ModelError, match="not of this system"):
        label_modes(lin, modes(lin.A), {})
    with pytest.raises(mbs.ModelError, match="same, non-zero number"):
        BladeCoordinates(names=[["a"], ["b", "c"]], families=[("flap", 1)])
